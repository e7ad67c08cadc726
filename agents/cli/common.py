"""What every ``pneumatic-servo`` command shares: argument types, output-folder checks, file
names, and the rows' setting options."""

from __future__ import annotations

import argparse
import json
import os
import shutil
from collections.abc import Sequence
from pathlib import Path

from agents import methods
from agents.core.settings import MethodConfig, collect

__all__ = [
    "MIN_FREE_BYTES",
    "Stem",
    "check_writable",
    "differs_from_file",
    "non_negative_int",
    "positive_float",
    "positive_int",
    "row_configs",
    "setting_groups",
]

#: the free disk space a run needs before it starts [bytes]: its results, records, plots and
#: saved policies (the quick run writes about 7 MiB; a suite run with PPO models tens of MiB)
MIN_FREE_BYTES = 64 * 2**20


def _int_at_least(text: str, low: int, what: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}") from None
    if value < low:
        raise argparse.ArgumentTypeError(f"expected {what}, got {value}")
    return value


def positive_int(text: str) -> int:
    """An argparse type: an integer ≥ 1.

    Args:
        text: the option's value as typed.

    Returns:
        The integer.

    Raises:
        argparse.ArgumentTypeError: not an integer, or < 1.
    """
    return _int_at_least(text, 1, "a positive integer")


def non_negative_int(text: str) -> int:
    """An argparse type: an integer ≥ 0.

    Args:
        text: the option's value as typed.

    Returns:
        The integer.

    Raises:
        argparse.ArgumentTypeError: not an integer, or < 0.
    """
    return _int_at_least(text, 0, "an integer ≥ 0")


def positive_float(text: str) -> float:
    """An argparse type: a finite number > 0.

    Args:
        text: the option's value as typed.

    Returns:
        The number.

    Raises:
        argparse.ArgumentTypeError: not a number, ≤ 0, infinite or NaN.
    """
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}") from None
    if not (v > 0 and v < float("inf")):
        raise argparse.ArgumentTypeError(f"expected a positive number, got {v}")
    return v


def check_writable(out: Path) -> str | None:
    """Why ``out`` cannot be written, or None; creates nothing.

    Args:
        out: the folder to write into; it need not exist yet (its nearest existing ancestor is
            checked).

    Returns:
        The reason (that ancestor is not a folder, not writable, or on a disk with less than
        :data:`MIN_FREE_BYTES` free), or None.
    """
    probe = out.resolve()
    while not probe.exists():
        probe = probe.parent
    if not probe.is_dir():
        return f"{probe} is not a folder"
    if not os.access(probe, os.W_OK | os.X_OK):
        return f"{probe} is not writable"
    free = shutil.disk_usage(probe).free
    if free < MIN_FREE_BYTES:
        return (
            f"the disk of {probe} has {free / 2**20:.1f} MiB free, less than the "
            f"{MIN_FREE_BYTES / 2**20:.0f} MiB a run may write"
        )
    return None


class Stem:
    """An output file name without its extension; ``with_suffix`` appends, unlike
    ``Path.with_suffix``, which would cut a task name such as ``freq-0.25hz`` at its dot.

    Args:
        folder: the folder of the file.
        name: the file name without its extension (it may contain dots).
    """

    def __init__(self, folder: Path, name: str) -> None:
        self.folder, self.name = folder, name

    def with_suffix(self, suffix: str) -> Path:
        """The file ``folder``/``name`` + ``suffix``.

        Args:
            suffix: the extension to append, with its dot (``".json"``).

        Returns:
            The path.
        """
        return self.folder / f"{self.name}{suffix}"


def setting_groups(
    extra: Sequence[str] = (), *, skip: Sequence[str] = ()
) -> dict[str, type[MethodConfig]]:
    """The setting groups a command declares as options: every named row (each method's and
    loop's own settings) and the rows ``extra`` (compositions such as ``q-ilc@force-pd``).

    Args:
        extra: row names beyond the named ones.
        skip: named rows whose settings the command cannot take (``oracle`` leaves out the
            ``oracle`` row, whose search it runs with its own options).

    Returns:
        group name → its configuration class.
    """
    groups: dict[str, type[MethodConfig]] = {}
    for name in (*methods.names(), *extra):
        if name not in skip:
            groups.setdefault(name, methods.get(name).config_cls)
    return groups


def row_configs(ns: argparse.Namespace, rows: Sequence[str]) -> dict[str, MethodConfig]:
    """Each of ``rows``' validated configuration from the setting options parsed into ``ns``
    (declared by :func:`agents.core.settings.add_options` over :func:`setting_groups`).

    A field whose default a row's loop restates for its learner (its unit is the loop's: the
    force loop's gains in N/m) is set on that row by the scoped form ``--ROW.field`` only.

    Args:
        ns: the parsed command line.
        rows: the selected row names.

    Returns:
        row name → its configuration.

    Raises:
        agents.core.settings.SettingError: an option that applies to none of ``rows``, or a
            value a row refuses (naming the option).
    """
    only = {
        n: set(r.loop.learner_defaults.get(r.method.name, {}))
        for n in rows
        if (r := methods.get(n)).loop is not None and r.method is not None
    }
    return collect(ns, setting_groups(rows), rows, only)


def differs_from_file(path: Path, request: dict[str, object]) -> str | None:
    """Why writing a result of ``request`` to ``path`` would overwrite another one, or None.

    A command that names its output file by task and row only (``oracle``, ``diagnose``) calls
    this before any work, so a run with other settings never replaces a stored result; the same
    request again may rewrite its own (the runs are deterministic in their seed).

    Args:
        path: the JSON file the command will write.
        request: the stored fields that identify the run (its settings), as the file holds them.

    Returns:
        None when ``path`` does not exist or holds the same values; else a message naming the
        fields that differ.
    """
    if not path.exists():
        return None
    try:
        stored = json.loads(path.read_text())
    except (OSError, ValueError):
        stored = None
    if not isinstance(stored, dict):
        return f"{path} exists and is not a readable result; move it away or give another --out"
    missing = [k for k in request if k not in stored]
    if missing:
        return (
            f"{path} holds a result that does not store its settings ({', '.join(missing)}: "
            "made before results stored them), so it cannot be told apart from this run's; "
            "give another --out to keep it"
        )
    diff = [k for k, v in request.items() if stored[k] != v]
    if not diff:
        return None
    return (
        f"{path} holds a run with other settings ({', '.join(diff)}); give another --out to "
        "keep both"
    )
