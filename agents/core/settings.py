"""Frozen, validated setting groups and the command-line options made from them.

A setting group is a frozen dataclass whose fields are declared with :func:`setting` (default,
help, unit, range or choices). :func:`validate` checks an instance field by field (``ValueError``
naming the class, the field and the allowed range); :func:`add_options` declares each field once
as a command-line option and :func:`collect` turns the parsed options back into instances, so a
value typed on the command line reaches the algorithm through exactly one validated object.

Why not a config library (Hydra, OmegaConf, Pydantic settings): they bring their own command-line
syntax or a runtime dependency for what is here ~150 lines over ``dataclasses`` and ``argparse``,
and none scopes one option over several groups the way the benchmark needs (``--alpha`` for
every selected method with an α, ``--wilc-ga.alpha`` for one).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = [
    "MethodConfig",
    "SettingError",
    "add_options",
    "collect",
    "describe",
    "given",
    "setting",
    "validate",
]

_KINDS = ("bool", "float", "int", "str", "floats", "ints")
_TRUE = ("true", "on", "yes", "1")
_FALSE = ("false", "off", "no", "0")


class SettingError(ValueError):
    """An option given on the command line that no selected group has, or a bad value."""


def setting(
    default: Any,
    help: str,
    *,
    unit: str = "",
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
    high_open: bool = False,
    choices: Sequence[str] | None = None,
) -> Any:
    """A dataclass field with the metadata :func:`validate` and :func:`add_options` read.

    The kind (``bool``, ``float``, ``int``, ``str``, or a tuple of floats / ints) follows the
    default. ``low``/``high`` bound numbers (each element of a tuple); ``choices`` lists allowed
    strings. A bool option takes a value on the command line (``on``/``off``, ``true``/``false``).

    Args:
        default: the default value; its type sets the kind.
        help: what the setting is, for ``--help``.
        unit: its unit, shown in brackets in ``--help`` (``""``: none).
        low: the lower bound of a number (None: unbounded).
        high: the upper bound of a number (None: unbounded).
        low_open: True to exclude ``low`` itself.
        high_open: True to exclude ``high`` itself.
        choices: the allowed strings of a ``str`` setting (None: any).

    Returns:
        A :func:`dataclasses.field` carrying the metadata.

    Raises:
        TypeError: the default is of no supported kind.
    """
    if isinstance(default, bool):
        kind = "bool"
    elif isinstance(default, tuple):
        kind = "ints" if all(isinstance(v, int) for v in default) else "floats"
    elif isinstance(default, int):
        kind = "int"
    elif isinstance(default, float):
        kind = "float"
    elif isinstance(default, str):
        kind = "str"
    else:
        raise TypeError(f"unsupported setting default {default!r}")
    meta = {
        "help": help,
        "unit": unit,
        "kind": kind,
        "low": low,
        "high": high,
        "low_open": low_open,
        "high_open": high_open,
        "choices": tuple(choices) if choices is not None else None,
    }
    return dataclasses.field(default=default, metadata=meta)


def _settings(cls_or_obj: Any) -> list[dataclasses.Field[Any]]:
    return [f for f in dataclasses.fields(cls_or_obj) if "kind" in f.metadata]


def _range_text(m: Mapping[str, Any]) -> str:
    lo, hi = m["low"], m["high"]
    left = "(" if m["low_open"] else "["
    right = ")" if m["high_open"] else "]"
    return f"{left}{'-inf' if lo is None else lo}, {'inf' if hi is None else hi}{right}"


def _check_number(owner: str, name: str, value: Any, m: Mapping[str, Any], integer: bool) -> Any:
    ok = isinstance(value, (int, np.integer)) if integer else isinstance(value, (int, float))
    if isinstance(value, bool) or not ok or not math.isfinite(float(value)):
        kind = "an integer" if integer else "a finite number"
        raise ValueError(f"{owner}.{name} must be {kind}, got {value!r}")
    v = int(value) if integer else float(value)
    lo, hi = m["low"], m["high"]
    bad = (lo is not None and (v <= lo if m["low_open"] else v < lo)) or (
        hi is not None and (v >= hi if m["high_open"] else v > hi)
    )
    if bad:
        raise ValueError(f"{owner}.{name} = {v!r} is outside the allowed range {_range_text(m)}")
    return v


def validate(obj: Any) -> None:
    """Check every :func:`setting` field of the frozen dataclass ``obj`` (and normalize it:
    ints stay ints, sequences become tuples). Raises ValueError naming the field.

    Args:
        obj: the setting group to check, normalized in place.

    Raises:
        ValueError: a field of the wrong type, outside its range, not one of its choices, or
            an empty sequence.
    """
    owner = type(obj).__name__
    for f in _settings(obj):
        m, value = f.metadata, getattr(obj, f.name)
        kind = m["kind"]
        if kind == "bool":
            if not isinstance(value, (bool, np.bool_)):
                raise ValueError(f"{owner}.{f.name} must be True or False, got {value!r}")
            value = bool(value)
        elif kind in ("float", "int"):
            value = _check_number(owner, f.name, value, m, kind == "int")
        elif kind == "str":
            if not isinstance(value, str):
                raise ValueError(f"{owner}.{f.name} must be a string, got {value!r}")
            if m["choices"] is not None and value not in m["choices"]:
                raise ValueError(
                    f"{owner}.{f.name} = {value!r} is not one of {', '.join(m['choices'])}"
                )
        else:
            if isinstance(value, (str, bytes)) or not isinstance(value, Iterable):
                raise ValueError(f"{owner}.{f.name} must be a sequence, got {value!r}")
            items = tuple(value)
            if not items:
                raise ValueError(f"{owner}.{f.name} must not be empty")
            value = tuple(
                _check_number(owner, f"{f.name}[{i}]", v, m, kind == "ints")
                for i, v in enumerate(items)
            )
        object.__setattr__(obj, f.name, value)


def describe(obj: Any) -> dict[str, Any]:
    """The settings of ``obj`` as plain JSON-able data.

    Args:
        obj: a setting group (an instance or its class).

    Returns:
        field name → value (tuples as lists).
    """
    return {f.name: _plain(getattr(obj, f.name)) for f in _settings(obj)}


def _plain(v: Any) -> Any:
    return list(v) if isinstance(v, tuple) else v


# ---- command line -----------------------------------------------------------------------------
def _parse(kind: str) -> Any:
    def parse(text: str) -> Any:
        try:
            if kind == "bool":
                if text.lower() in _TRUE:
                    return True
                if text.lower() in _FALSE:
                    return False
                raise ValueError(text)
            if kind == "float":
                return float(text)
            if kind == "int":
                return int(text)
            if kind == "str":
                return text
            conv = int if kind == "ints" else float
            return tuple(conv(t) for t in text.split(",") if t.strip())
        except ValueError:
            what = {
                "bool": "on or off",
                "float": "a number",
                "int": "an integer",
            }.get(kind, f"comma-separated {kind}")
            raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}") from None

    parse.__name__ = kind  # argparse names the type in its error messages
    return parse


def _flag(name: str) -> str:
    return name.replace("_", "-")


def _fmt_default(v: Any) -> str:
    if isinstance(v, bool):
        return "on" if v else "off"
    if isinstance(v, tuple):
        return ",".join(f"{x:g}" for x in v)
    return f"{v:g}" if isinstance(v, float) else str(v)


def add_options(
    parser: argparse.ArgumentParser | Any,
    groups: Mapping[str, type],
    *,
    scoped: bool = True,
) -> None:
    """Declare every :func:`setting` field of the dataclasses ``groups`` (name -> class) once.

    A field shared by several groups (the same name) is one option ``--field`` that applies to
    every selected group that has it; with ``scoped``, ``--<group>.<field>`` sets it for one
    group (hidden from ``--help``, which says so once). Defaults are not filled in by argparse:
    :func:`collect` applies only what was given.

    Args:
        parser: the parser (or argument group) to add the options to.
        groups: group name → setting dataclass.
        scoped: also declare the per-group form ``--<group>.<field>``.

    Raises:
        TypeError: one field name has two kinds across the groups.
    """
    owners: dict[str, list[str]] = {}
    first: dict[str, dataclasses.Field[Any]] = {}
    for gname, cls in groups.items():
        for f in _settings(cls):
            if f.name in first and first[f.name].metadata["kind"] != f.metadata["kind"]:
                raise TypeError(f"setting {f.name} has two kinds across groups")
            first.setdefault(f.name, f)
            owners.setdefault(f.name, []).append(gname)
    for name, f in first.items():
        m = f.metadata
        defaults = {_fmt_default(_default(groups[g], name)) for g in owners[name]}
        unit = f" [{m['unit']}]" if m["unit"] else ""
        rng = f", in {_range_text(m)}" if m["low"] is not None or m["high"] is not None else ""
        if m["choices"]:
            rng = f", one of {', '.join(m['choices'])}"
        default = "/".join(sorted(defaults))
        help_ = f"{m['help']}{unit} (default {default}{rng}; for {', '.join(owners[name])})"
        meta = {"metavar": _flag(name).upper().replace("-", "_")}
        parser.add_argument(
            f"--{_flag(name)}",
            dest=f"setting:{name}",
            type=_parse(m["kind"]),
            default=argparse.SUPPRESS,
            help=help_.replace("%", "%%"),
            **meta,
        )
        if scoped:
            for g in owners[name]:
                parser.add_argument(
                    f"--{g}.{_flag(name)}",
                    dest=f"scoped:{g}:{name}",
                    type=_parse(m["kind"]),
                    default=argparse.SUPPRESS,
                    help=argparse.SUPPRESS,
                )


def _default(cls: type, name: str) -> Any:
    for f in dataclasses.fields(cls):
        if f.name == name:
            if f.default is not dataclasses.MISSING:
                return f.default
            return f.default_factory()  # type: ignore[misc]
    raise KeyError(name)


def given(ns: argparse.Namespace) -> dict[str, Any]:
    """The settings given on the command line in their shared form ``--field`` (see
    :func:`add_options`): field name → parsed value, only those given.

    Args:
        ns: the parsed command line.

    Returns:
        The given values, unvalidated (:func:`collect` validates them).
    """
    return {k.split(":", 1)[1]: v for k, v in vars(ns).items() if k.startswith("setting:")}


def collect(
    ns: argparse.Namespace,
    groups: Mapping[str, type],
    selected: Sequence[str],
    scoped_only: Mapping[str, set[str]] | None = None,
) -> dict[str, Any]:
    """Build the ``selected`` groups from the parsed options ``ns`` (see :func:`add_options`).

    The scoped form wins over the shared one. Raises :class:`SettingError` for an option that
    applies to none of the selected groups and for a value a group refuses (naming the option).

    Args:
        ns: the parsed command line.
        groups: group name → setting dataclass, as given to :func:`add_options`.
        selected: the names of the groups to build.
        scoped_only: group name → the fields the shared form does not set for that group
            (values in other units there, e.g. a force loop's gains in N/m): only
            ``--<group>.<field>`` sets them.

    Returns:
        group name → the validated instance, for each selected group.

    Raises:
        SettingError: an option of no selected group, or a value a group refuses.
    """
    shared = given(ns)
    scoped: dict[tuple[str, str], Any] = {}
    for key, value in vars(ns).items():
        if key.startswith("scoped:"):
            _, g, name = key.split(":", 2)
            scoped[(g, name)] = value
    for (g, name), _ in scoped.items():
        if g not in selected:
            raise SettingError(f"--{g}.{_flag(name)} is given but {g} is not selected")
    only = {g: set(v) for g, v in (scoped_only or {}).items()}
    for name in shared:
        has = [g for g in selected if name in {f.name for f in _settings(groups[g])}]
        if not has:
            owners = [g for g, cls in groups.items() if name in {f.name for f in _settings(cls)}]
            raise SettingError(
                f"--{_flag(name)} applies to {', '.join(owners)}, none of which is selected"
            )
        if all(name in only.get(g, ()) for g in has):
            forms = ", ".join(f"--{g}.{_flag(name)}" for g in has)
            raise SettingError(
                f"--{_flag(name)}: on {', '.join(has)} its unit is the loop's own; set it with "
                f"{forms}"
            )
    out: dict[str, Any] = {}
    for g in selected:
        cls = groups[g]
        names = {f.name for f in _settings(cls)} - only.get(g, set())
        kw = {n: v for n, v in shared.items() if n in names}
        kw |= {n: v for (gg, n), v in scoped.items() if gg == g}
        try:
            out[g] = cls(**kw)
        except ValueError as exc:
            bad = next((n for n in kw if f".{n}" in str(exc)), None)
            where = f"--{_flag(bad)}" if bad else g
            raise SettingError(f"{where}: {exc}") from None
    return out


@dataclass(frozen=True)
class MethodConfig:
    """Base of every method's and loop's configuration: validation, ``replace``, ``to_dict``."""

    def __post_init__(self) -> None:
        validate(self)

    def replace(self, **changes: Any) -> MethodConfig:
        """A validated copy with ``changes``.

        Args:
            **changes: field values to change.

        Returns:
            The new configuration.
        """
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        """JSON-able field values."""
        return describe(self)

    def loop_model_needed(self) -> str | None:
        """The setting that asks for the loop's own model (``Loop.response``), or None.

        A row whose loop is not registered with ``modelled=True`` refuses such a configuration
        before any work (:meth:`agents.core.registry.Row.check`).

        Returns:
            The setting's name, or None (the base: nothing asks for it).
        """
        return None
