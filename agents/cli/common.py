"""What every ``pneumatic-servo`` command shares: argument types, output-folder checks, file
names."""

from __future__ import annotations

import argparse
import os
import shutil
from pathlib import Path

__all__ = [
    "MIN_FREE_BYTES",
    "Stem",
    "check_writable",
    "non_negative_int",
    "positive_float",
    "positive_int",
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
