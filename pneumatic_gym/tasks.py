"""The task suite: named trial configurations, each with a purpose, a protocol and a split.

A :class:`Task` is a frozen :class:`~pneumatic_gym.config.TrialConfig` (the plant the method runs
on), optionally a second one it is tuned on (model mismatch), a one-line purpose, its family
and its split. ``gym.make("PneumaticServo-v0", task="payload-6kg")`` makes the env of a task's
run-on configuration; ``pneumatic-servo tasks`` lists the suite; ``pneumatic-servo bench
--task all`` runs it.

**The split, fixed before any method ran on a test task:** the split of every task (``"dev"``
or ``"test"``) is declared with it, next to its name in the suite's table, never derived from
its position, so adding a task changes no other task's split. The splits of the first 22
built-in tasks were fixed before any method ran on a test task (they were assigned alternating
dev, test, dev, … within each family, in the order listed, starting with dev: a record, no
longer a rule); the ``stribeck`` family was added later, its two splits declared the same way
before any method ran on either task, and so were the ``valve-lag`` and ``stroke`` families
(a slower valve; the reference near each end cap). All are pinned by a committed list,
``tests/data/task_splits.json``, that the tests check against the suite. Design choices
(defaults, grid ranges, wavelet boundary mode, level rules, the ZN oscillation rule) may use the
dev tasks only; a method runs on the test tasks only once its design and defaults are fixed, and
their results are reported apart.

Every task but ``default`` varies one thing from the *base*: the default task's reference and
plant over one period of the reference (2 s, half the default trial, so the whole suite stays
affordable). Each task is tuned on itself (its tune-on configuration, with tuning seeds) and
evaluated on other seeds; a mismatch task tunes on the base and runs on a changed plant.

**Your own tasks:** :func:`register_task` adds a :class:`Task` to :data:`TASKS`, after the
built-in tasks, so :func:`get`, :func:`names`, ``gym.make(..., task=name)`` and the CLI (run in
the same process, e.g. ``agents.cli.main([...])``) find it. :func:`load_tasks` reads tasks from
a JSON or TOML file (the format is in its docstring) and :func:`register_tasks_from` registers
them, all or none. With a file ``tasks.toml`` of one task::

    [[tasks]]
    name = "heavy-slow"
    purpose = "a 4 kg payload on a 0.25 Hz sine"
    split = "dev"
    config = { reference_kwargs = { frequency = 0.25 }, params = { "cylinder.mass" = 4.0 } }

``register_tasks_from("tasks.toml")`` returns ``["heavy-slow"]`` and
``gym.make("PneumaticServo-v0", task="heavy-slow")`` makes its env.
"""

from __future__ import annotations

import dataclasses
import difflib
import json
import os
import tomllib
import types
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from pneumatic_gym.config import TrialConfig, _did_you_mean
from pneumatic_gym.params import DisturbanceParams, PlantParams, SensorParams, replace_path

__all__ = [
    "BUILTIN_TASKS",
    "FAMILIES",
    "SPLITS",
    "TASKS",
    "TASK_KEYS",
    "Task",
    "get",
    "load_tasks",
    "max_piston_speed",
    "names",
    "register_task",
    "register_tasks_from",
    "task_from_dict",
]

SPLITS = ("dev", "test")
#: the family of a task loaded from a file that names none
CUSTOM_FAMILY = "custom"
#: names the CLI's ``--task`` reads as a selection, so no task may take them
RESERVED_NAMES = frozenset({"all", *SPLITS})


def max_piston_speed(params: PlantParams) -> tuple[float, float]:
    """Upper bounds on the piston speed the valve can feed [m/s], (extending, retracting).

    The most mass flow the valve passes is choked flow from the supply through the full opening
    (eq.(2)): ṁ = C_d·w·k_v·C1·P_s/√T. A chamber of area A filling at pressure P while the
    piston moves at v takes ṁ = P·A·v/(R·T), and a chamber is never below atmospheric while it
    fills from the supply, so v ≤ ṁ·R·T/(P_atm·A). A reference faster than this cannot be
    followed by any controller; the bound is loose (real limits are lower).

    Args:
        params: the plant.

    Returns:
        (extending speed bound, retracting speed bound) [m/s].
    """
    g, c, v = params.gas, params.cylinder, params.valve
    m_dot = v.C_d * v.w * v.k_v * g.C1 * g.P_s / np.sqrt(g.T)
    q = m_dot * g.R * g.T / g.P_atm
    return q / c.A_a, q / c.A_b


def _check_feasible(cfg: TrialConfig) -> None:
    """Raise ValueError (without the task's name) if the reference of ``cfg`` is faster than
    the valve can feed (:func:`max_piston_speed`)."""
    y = cfg.reference_array
    vel = np.diff(y) / cfg.dt
    ext, ret = max_piston_speed(cfg.params)
    if vel.max() > ext or -vel.min() > ret:
        need = max(vel.max(), -vel.min())
        raise ValueError(
            f"the reference needs {need:.3g} m/s, more than the "
            f"valve can feed ({ext:.3g} m/s extending, {ret:.3g} m/s retracting)"
        )


@dataclass(frozen=True)
class Task:
    """One task of the suite (see the module docstring).

    Attributes:
        name: the task's name (``pneumatic-servo bench --task NAME``).
        family: what it varies (``shape``, ``frequency``, ...).
        purpose: one line: what it tests.
        split: ``"dev"`` or ``"test"``, declared with the task (see the module docstring).
        config: the trial configuration the methods are evaluated on.
        tune_config: the one they are tuned on (None: ``config`` itself).
    """

    name: str
    family: str
    purpose: str
    split: str
    config: TrialConfig
    tune_config: TrialConfig | None = None

    def __post_init__(self) -> None:
        if self.split not in SPLITS:
            raise ValueError(f"Task {self.name!r}: split must be one of {SPLITS}")
        for cfg in (self.config, self.tune_config):
            if cfg is None:
                continue
            try:
                _check_feasible(cfg)
            except ValueError as exc:
                raise ValueError(f"Task {self.name!r}: {exc}") from None
        if self.tune_config is not None and self.tune_config.n_steps != self.config.n_steps:
            raise ValueError(
                f"Task {self.name!r}: the tune-on and run-on trials must have the same length"
            )

    @property
    def tune_on(self) -> TrialConfig:
        """The configuration the methods are tuned on."""
        return self.config if self.tune_config is None else self.tune_config

    @property
    def repeatable(self) -> bool:
        """True when every trial is the same plant and load (only the sensor noise differs):
        no per-trial randomization and no disturbance."""
        return not self.config.randomize and not self.config.disturbance.enabled

    @property
    def protocol(self) -> str:
        """How the task is run, in one line."""
        if self.tune_config is None:
            return "tuned on itself (tuning seeds), evaluated on fresh seeds"
        return "tuned on the base plant, evaluated on the changed plant (fresh seeds)"

    def to_dict(self) -> dict[str, Any]:
        """Plain data: the name, family, purpose, split, protocol and both configurations."""
        return {
            "name": self.name,
            "family": self.family,
            "purpose": self.purpose,
            "split": self.split,
            "protocol": self.protocol,
            "repeatable": self.repeatable,
            "config": self.config.to_dict(),
            "fingerprint": self.config.fingerprint(),
            "tune_config": None if self.tune_config is None else self.tune_config.to_dict(),
        }


def _plant(**changes: float) -> PlantParams:
    return replace_path(PlantParams(), {k.replace("__", "."): v for k, v in changes.items()})


#: the base of every task but ``default``: one 2 s period of the default reference
BASE = TrialConfig(duration=2.0)


def _families() -> dict[str, list[tuple[str, str, str, dict[str, Any], dict[str, Any] | None]]]:
    """The built-in suite: family -> [(name, split, purpose, run-on changes to BASE, tune-on
    changes to BASE or None)], in suite order. Every entry declares its split; the committed
    list ``tests/data/task_splits.json`` pins them (change a split only for a task added
    before any method has run on it)."""
    fc, fs = PlantParams().friction.coulomb, PlantParams().friction.static
    return {
        "default": [
            (
                "default",
                "dev",
                "the pinned default task (4 s, two periods)",
                {"duration": 4.0},
                None,
            )
        ],
        "shape": [
            (
                "shape-s-curve",
                "dev",
                "a smooth point-to-point move (minimum jerk) and rest",
                {"reference": "s_curve", "duration": 3.0},
                None,
            ),
            (
                "shape-trapezoid",
                "test",
                "sharp corners: velocity steps at every ramp start and end",
                {"reference": "trapezoid"},
                None,
            ),
            (
                "shape-multisine",
                "dev",
                "three harmonics (0.25, 0.75, 1.5 Hz) over one 4 s period",
                {"reference": "multisine", "duration": 4.0},
                None,
            ),
        ],
        "frequency": [
            (
                "freq-0.25hz",
                "dev",
                "a slow sine (0.25 Hz, ±50 mm), one 4 s period: long sticking phases",
                {"reference_kwargs": {"frequency": 0.25}, "duration": 4.0},
                None,
            ),
            (
                "freq-1hz",
                "test",
                "a 1 Hz sine (±50 mm), two periods",
                {"reference_kwargs": {"frequency": 1.0}},
                None,
            ),
            (
                "freq-2hz",
                "dev",
                "a 2 Hz sine (±20 mm), four periods: near the loop's bandwidth",
                {"reference_kwargs": {"frequency": 2.0, "amplitude": 0.02}},
                None,
            ),
        ],
        "amplitude": [
            (
                "amp-3mm",
                "dev",
                "±3 mm: stick-slip dominates the motion",
                {"reference_kwargs": {"amplitude": 0.003}},
                None,
            ),
            (
                "amp-80mm",
                "test",
                "±80 mm: most of the 200 mm stroke",
                {"reference_kwargs": {"amplitude": 0.08}},
                None,
            ),
        ],
        "payload": [
            (
                "payload-6kg",
                "dev",
                "3× the moving mass (6 kg)",
                {"params": _plant(cylinder__mass=6.0)},
                None,
            ),
            (
                "payload-1kg",
                "test",
                "half the moving mass (1 kg)",
                {"params": _plant(cylinder__mass=1.0)},
                None,
            ),
        ],
        "supply": [
            (
                "supply-4bar",
                "dev",
                "4 bar gauge supply (5e5 Pa abs): less force, slower",
                {"params": _plant(gas__P_s=5.0e5)},
                None,
            ),
            (
                "supply-8bar",
                "test",
                "8 bar gauge supply (9e5 Pa abs): stiffer, faster",
                {"params": _plant(gas__P_s=9.0e5)},
                None,
            ),
        ],
        "friction": [
            (
                "friction-high",
                "dev",
                "worn seals: Coulomb 60 N, static 85 N",
                {"params": _plant(friction__coulomb=60.0, friction__static=85.0)},
                None,
            ),
            (
                "friction-low",
                "test",
                "low-friction seals: Coulomb 15 N, static 25 N",
                {"params": _plant(friction__coulomb=15.0, friction__static=25.0)},
                None,
            ),
        ],
        "stribeck": [
            (
                "stribeck-5mm-s",
                "dev",
                "seals with a 5 mm/s Stribeck velocity (base 20 mm/s): a sharper breakaway",
                {"params": _plant(friction__stribeck_velocity=0.005)},
                None,
            ),
            (
                "stribeck-50mm-s",
                "test",
                "seals with a 50 mm/s Stribeck velocity (base 20 mm/s): 13 N above Coulomb "
                "still at 30 mm/s",
                {"params": _plant(friction__stribeck_velocity=0.05)},
                None,
            ),
        ],
        "valve-lag": [
            (
                "valve-lag-8ms",
                "dev",
                "a slow proportional valve: 8 ms spool time constant (base 2.5 ms)",
                {"params": _plant(valve__tau=8.0e-3)},
                None,
            ),
            (
                "valve-lag-5ms",
                "test",
                "a slower proportional valve: 5 ms spool time constant (base 2.5 ms)",
                {"params": _plant(valve__tau=5.0e-3)},
                None,
            ),
        ],
        "stroke": [
            (
                "stroke-cap-end",
                "dev",
                "the base sine centred 60 mm from the cap end (10-110 mm): small cap-side volume",
                {"reference_kwargs": {"center": 0.06}},
                None,
            ),
            (
                "stroke-rod-end",
                "test",
                "the base sine centred 60 mm from the rod end (90-190 mm): small rod-side volume",
                {"reference_kwargs": {"center": 0.14}},
                None,
            ),
        ],
        "noise": [
            ("noise-free", "dev", "no sensor noise", {"sensor": SensorParams.noise_free()}, None),
            (
                "noise-50um",
                "test",
                "a 50 µm RMS position sensor (5× the default)",
                {"sensor": SensorParams(noise_std=50e-6)},
                None,
            ),
        ],
        "non-repeatable": [
            (
                "nonrep-friction",
                "dev",
                "friction varies ±5 % from trial to trial (Coulomb and static, uniform)",
                {
                    "randomize": {
                        "friction.coulomb": (0.95 * fc, 1.05 * fc),
                        "friction.static": (0.95 * fs, 1.05 * fs),
                    }
                },
                None,
            ),
            (
                "nonrep-pulses",
                "test",
                "load pulses up to ±50 N, 1 per second on average, new every trial",
                {"disturbance": DisturbanceParams(pulse_rate=1.0)},
                None,
            ),
            (
                "nonrep-drift",
                "dev",
                "a slow ±20 N load drift (0.1 Hz), new amplitude and phase every trial",
                {"disturbance": DisturbanceParams(drift_force=20.0)},
                None,
            ),
        ],
        "mismatch": [
            (
                "mismatch-payload",
                "dev",
                "tuned on the base plant, run with 4 kg moving mass",
                {"params": _plant(cylinder__mass=4.0)},
                {},
            ),
            (
                "mismatch-friction",
                "test",
                "tuned on the base plant, run with 1.5× Coulomb and static friction",
                {"params": _plant(friction__coulomb=1.5 * fc, friction__static=1.5 * fs)},
                {},
            ),
        ],
    }


def _build() -> dict[str, Task]:
    """The built-in tasks, by name, in family order, each with the split its entry declares."""
    out: dict[str, Task] = {}
    for family, entries in _families().items():
        for name, split, purpose, run, tune in entries:
            config = dataclasses.replace(BASE, **run)
            tune_config = None if tune is None else dataclasses.replace(BASE, **tune)
            out[name] = Task(name, family, purpose, split, config, tune_config)
    return out


#: the built-in tasks of the suite, by name, in family order (read-only)
BUILTIN_TASKS: Mapping[str, Task] = types.MappingProxyType(_build())
#: the families of the built-in tasks, in order (a registered task may name another)
FAMILIES: tuple[str, ...] = tuple(dict.fromkeys(t.family for t in BUILTIN_TASKS.values()))
#: the registry behind :data:`TASKS`; change it only through :func:`register_task`
_TASKS: dict[str, Task] = dict(BUILTIN_TASKS)
#: every task, by name: the built-in ones in family order, then the registered ones in
#: registration order (a read-only view that follows :func:`register_task`)
TASKS: Mapping[str, Task] = types.MappingProxyType(_TASKS)
#: the keys of a task table in a task file (:func:`task_from_dict`)
TASK_KEYS = ("name", "purpose", "split", "family", "config", "tune_config")


def get(name: str) -> Task:
    """The task called ``name``: a built-in task or a registered one.

    Args:
        name: the task's name, e.g. ``"payload-6kg"`` (:func:`names` lists them).

    Returns:
        The :class:`Task`.

    Raises:
        ValueError: ``name`` is no task; the message suggests the nearest name and lists the
            known ones.
    """
    try:
        return _TASKS[name]
    except (KeyError, TypeError):
        close = difflib.get_close_matches(str(name), list(_TASKS), n=1)
        hint = f" did you mean {close[0]!r}?" if close else ""
        raise ValueError(f"unknown task {name!r};{hint} known: {', '.join(_TASKS)}") from None


def names(split: str | None = None) -> list[str]:
    """Task names in suite order (the built-in tasks, then the registered ones).

    Args:
        split: ``"dev"`` or ``"test"`` for the tasks of one split; None for every task.

    Returns:
        The names, in the order of :data:`TASKS`.

    Raises:
        ValueError: ``split`` is neither None nor a split.
    """
    if split is not None and split not in SPLITS:
        raise ValueError(f"split must be one of {SPLITS} or None, got {split!r}")
    return [n for n, t in _TASKS.items() if split is None or t.split == split]


# ---- your own tasks ----------------------------------------------------------------------------
def _name_problem(name: Any) -> str | None:
    """What is wrong with ``name`` as a task name (None: nothing)."""
    if not isinstance(name, str) or not name:
        return f"a task name must be a non-empty string, got {name!r}"
    if "," in name or any(c.isspace() for c in name):
        return (
            f"a task name may not hold commas or whitespace (the CLI's --task takes a "
            f"comma-separated list), got {name!r}"
        )
    if name in RESERVED_NAMES:
        return (
            f"{name!r} is reserved: the CLI's --task reads {', '.join(sorted(RESERVED_NAMES))} "
            "as selections of the suite"
        )
    return None


def _clash(name: str, replace: bool) -> str | None:
    """Why ``name`` cannot be registered now (None: it can)."""
    if name in BUILTIN_TASKS:
        return (
            f"{name!r} is a built-in task of the suite and cannot be replaced; choose another name"
        )
    if name in _TASKS and not replace:
        return f"a task {name!r} is already registered; pass replace=True to replace it"
    return None


def register_task(task: Task, *, replace: bool = False) -> Task:
    """Add ``task`` to the suite's mapping :data:`TASKS`, so :func:`get`, :func:`names`,
    ``gym.make("PneumaticServo-v0", task=task.name)`` and the CLI (in this process) find it.

    Registered tasks follow the built-in ones in :data:`TASKS`, in registration order (a
    replaced task keeps its place). The task was validated when it was built (its split, a
    reference the valve can feed, tune-on and run-on trials of one length).

    Args:
        task: the task to register; its name must be a non-empty string without commas or
            whitespace, and not ``all``, ``dev`` or ``test`` (the CLI's selections).
        replace: True to replace a task registered earlier under the same name. A built-in
            task is never replaced.

    Returns:
        ``task`` itself.

    Raises:
        ValueError: ``task`` is not a :class:`Task`, its name is invalid, it is the name of a
            built-in task, or it is already registered and ``replace`` is False.
    """
    if not isinstance(task, Task):
        raise ValueError(f"register_task takes a Task, got {type(task).__name__}")
    problem = _name_problem(task.name) or _clash(task.name, replace)
    if problem:
        raise ValueError(f"cannot register task {task.name!r}: {problem}")
    _TASKS[task.name] = task
    return task


def _trial_config(value: Any, who: str, key: str) -> TrialConfig:
    """The :class:`TrialConfig` of a ``config`` / ``tune_config`` table of a task file."""
    if not isinstance(value, Mapping):
        raise ValueError(
            f"{who}: field {key!r}: must be a table of TrialConfig fields, got "
            f"{type(value).__name__}"
        )
    try:
        return TrialConfig.from_dict(value)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{who}: field {key!r}: {exc}") from None


def _text(data: Mapping[str, Any], key: str, who: str, default: str | None = None) -> str:
    """The non-empty string ``data[key]`` (``default`` when absent; None: required)."""
    if key not in data:
        if default is None:
            raise ValueError(f"{who}: field {key!r}: missing (every task needs one)")
        return default
    value = data[key]
    if not isinstance(value, str) or not value.strip():
        raise ValueError(f"{who}: field {key!r}: must be a non-empty string, got {value!r}")
    return value


def task_from_dict(data: Mapping[str, Any], *, where: str = "task") -> Task:
    """A :class:`Task` from one task table of plain data (as a task file holds it).

    The keys (:data:`TASK_KEYS`):

    * ``name`` (required): the task's name, no commas or whitespace.
    * ``purpose`` (required): one line: what the task tests.
    * ``split``: ``"dev"`` (the default) or ``"test"``.
    * ``family``: what the task varies (default ``"custom"``).
    * ``config``: the run-on trial, a table of :class:`~pneumatic_gym.config.TrialConfig`
      fields as :meth:`TrialConfig.from_dict <pneumatic_gym.config.TrialConfig.from_dict>`
      takes them; fields not given keep the TrialConfig defaults (the default task: a 4 s
      sine of ±50 mm at 0.5 Hz, dt 1 ms). ``params`` takes dotted plant paths
      (``{"cylinder.mass": 4.0}``, SI units) or nested tables (``{"cylinder": {"mass": 4.0}}``);
      ``sensor`` and ``disturbance`` take tables of their fields or a preset name; e.g.
      ``{"reference": "sine", "reference_kwargs": {"frequency": 1.0}, "duration": 2.0}``.
      Default: ``{}``, the default task.
    * ``tune_config``: the trial the methods are tuned on, for a mismatch task, in the same
      format (``{}``: the default configuration); it must have as many samples as ``config``.
      Absent: the task is tuned on ``config`` itself.

    Args:
        data: the task table.
        where: how error messages name the task before its name, e.g. ``"tasks.toml:
            tasks[1]"``.

    Returns:
        The task (not registered: see :func:`register_task`).

    Raises:
        ValueError: a key is unknown (the valid keys are listed), a required key is missing, a
            value is invalid, or the task itself is (a reference the valve cannot feed, tune-on
            and run-on trials of different lengths); the message names ``where``, the task's
            name if known and the field.
    """
    if not isinstance(data, Mapping):
        raise ValueError(
            f"{where}: a task must be a table with keys {', '.join(TASK_KEYS)}, got "
            f"{type(data).__name__}"
        )
    name = data.get("name")
    who = f"{where} {name!r}" if isinstance(name, str) and name else where
    unknown = [str(k) for k in data if k not in TASK_KEYS]
    if unknown:
        raise ValueError(
            f"{who}: unknown key(s) {unknown}{_did_you_mean(unknown, TASK_KEYS)}; valid keys: "
            f"{', '.join(TASK_KEYS)}"
        )
    if "name" not in data:
        raise ValueError(f"{who}: field 'name': missing (every task needs one)")
    problem = _name_problem(name)
    if problem:
        raise ValueError(f"{who}: field 'name': {problem}")
    purpose = _text(data, "purpose", who)
    split = data.get("split", "dev")
    if split not in SPLITS:
        raise ValueError(f"{who}: field 'split': must be 'dev' or 'test', got {split!r}")
    family = _text(data, "family", who, default=CUSTOM_FAMILY)
    config = _trial_config(data.get("config", {}), who, "config")
    tune = data.get("tune_config")
    tune_config = None if tune is None else _trial_config(tune, who, "tune_config")
    for key, cfg in (("config", config), ("tune_config", tune_config)):
        if cfg is not None:
            try:
                _check_feasible(cfg)
            except ValueError as exc:
                raise ValueError(f"{who}: field {key!r}: {exc}") from None
    if tune_config is not None and tune_config.n_steps != config.n_steps:
        raise ValueError(
            f"{who}: field 'tune_config': {tune_config.n_steps} samples per trial, but 'config' "
            f"has {config.n_steps}: the tune-on and run-on trials must have the same length "
            "(give both the same duration and dt; fields not given keep the TrialConfig "
            f"defaults, duration {TrialConfig().duration:g} s and dt {TrialConfig().dt:g} s)"
        )
    try:
        return Task(name, family, purpose, split, config, tune_config)
    except ValueError as exc:
        raise ValueError(f"{who}: {exc}") from None


def _read(path: Path) -> Any:
    """The plain data of a ``.json`` or ``.toml`` file."""
    suffix = path.suffix.lower()
    if suffix not in (".json", ".toml"):
        raise ValueError(
            f"{path}: unknown task file type {path.suffix or '(no suffix)'!r}: a task file "
            "ends in .json or .toml"
        )
    try:
        if suffix == ".toml":
            with path.open("rb") as f:
                return tomllib.load(f)
        return json.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{path}: not valid TOML: {exc}") from None
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: not valid JSON: {exc}") from None
    except UnicodeDecodeError as exc:
        raise ValueError(f"{path}: not UTF-8 text: {exc}") from None


def _load(path: str | os.PathLike[str]) -> list[tuple[str, Task]]:
    """(how errors name it, task) of every task of the file ``path``, in file order."""
    p = Path(path)
    data = _read(p)
    if not isinstance(data, Mapping):
        raise ValueError(
            f"{p}: a task file holds one task table or a 'tasks' list of them, got "
            f"{type(data).__name__}"
        )
    if "tasks" in data:
        extra = [str(k) for k in data if k != "tasks"]
        if extra:
            raise ValueError(
                f"{p}: unknown top-level key(s) {extra} next to 'tasks': a task file holds "
                "one task table, or only 'tasks' (a list of task tables; [[tasks]] in TOML)"
            )
        entries = data["tasks"]
        if not isinstance(entries, list):
            raise ValueError(
                f"{p}: 'tasks' must be a list of task tables ([[tasks]] in TOML), got "
                f"{type(entries).__name__}"
            )
        if not entries:
            raise ValueError(f"{p}: 'tasks' is empty: the file defines no task")
        labels = [f"{p}: tasks[{i}]" for i in range(len(entries))]
    else:
        entries, labels = [data], [f"{p}: task"]
    out: list[tuple[str, Task]] = []
    seen: dict[str, str] = {}
    for label, entry in zip(labels, entries, strict=True):
        task = task_from_dict(entry, where=label)
        if task.name in seen:
            first = seen[task.name].removeprefix(f"{p}: ")
            raise ValueError(
                f"{label} {task.name!r}: field 'name': duplicate name, {first} has it too"
            )
        seen[task.name] = label
        out.append((label, task))
    return out


def load_tasks(path: str | os.PathLike[str]) -> list[Task]:
    """Read tasks from a JSON or TOML file (not registered: see :func:`register_tasks_from`).

    The file holds one task table, or a list of them under ``tasks`` (``[[tasks]]`` tables in
    TOML); each table is what :func:`task_from_dict` takes (its keys are :data:`TASK_KEYS`).
    A TOML file of two tasks::

        [[tasks]]
        name = "heavy-slow"
        purpose = "a 4 kg payload on a slow sine (0.25 Hz, ±50 mm), one 4 s period"
        split = "dev"
        family = "mine"
        [tasks.config]
        reference_kwargs = { frequency = 0.25 }
        params = { "cylinder.mass" = 4.0 }
        sensor = { noise_std = 20e-6 }

        [[tasks]]
        name = "mine-mismatch-supply"
        purpose = "tuned on the default plant, run on a 5 bar gauge supply"
        config = { params = { "gas.P_s" = 6.0e5 } }
        tune_config = {}

    Args:
        path: the file; its suffix (``.json`` or ``.toml``) says how to read it.

    Returns:
        The tasks, in file order.

    Raises:
        ValueError: the suffix is neither ``.json`` nor ``.toml``, the file is not valid JSON /
            TOML, or a task is invalid (an unknown or missing key, a bad value, two tasks of
            one name); the message names the file, the task (its index in ``tasks`` and its
            name, if known) and the field.
        OSError: the file cannot be read.
    """
    return [task for _, task in _load(path)]


def register_tasks_from(path: str | os.PathLike[str], *, replace: bool = False) -> list[str]:
    """Load the tasks of a JSON or TOML file (:func:`load_tasks`) and register them
    (:func:`register_task`): all of them, or, on any error, none.

    Args:
        path: the task file (``.json`` or ``.toml``; the format is in :func:`load_tasks`).
        replace: True to replace tasks registered earlier under the same names (never a
            built-in task).

    Returns:
        The names of the registered tasks, in file order.

    Raises:
        ValueError: as :func:`load_tasks`, or a task's name is that of a built-in task, or of
            a task registered earlier and ``replace`` is False; nothing is registered then.
        OSError: the file cannot be read.
    """
    loaded = _load(path)
    for label, task in loaded:
        problem = _clash(task.name, replace)
        if problem:
            raise ValueError(f"{label} {task.name!r}: field 'name': {problem}")
    for _, task in loaded:
        _TASKS[task.name] = task
    return [task.name for _, task in loaded]
