"""The task suite: named trial configurations, each with a purpose, a protocol and a split.

A :class:`Task` is a frozen :class:`~pneumatic_gym.config.TrialConfig` (the plant the method runs
on), optionally a second one it is tuned on (model mismatch), a one-line purpose, its family
and its split. ``gym.make("PneumaticServo-v0", task="payload-6kg")`` makes the env of a task's
run-on configuration; ``pneumatic-servo tasks`` lists the suite; ``pneumatic-servo bench
--task all`` runs it.

**The split, fixed before any method ran on a test task:** within each family, in the order
listed here, the tasks alternate dev, test, dev, … (the family's first task is dev). Design
choices (defaults, grid ranges, wavelet boundary mode, level rules, the ZN oscillation rule)
may use the dev tasks only; the test tasks are run once, at the end, and reported apart.

Every task but ``default`` varies one thing from the *base*: the default task's reference and
plant over one period of the reference (2 s, half the default trial, so the whole suite stays
affordable). Each task is tuned on itself (its tune-on configuration, with tuning seeds) and
evaluated on other seeds; a mismatch task tunes on the base and runs on a changed plant.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from pneumatic_gym.config import TrialConfig
from pneumatic_gym.params import DisturbanceParams, PlantParams, SensorParams, replace_path

__all__ = ["FAMILIES", "SPLITS", "TASKS", "Task", "get", "max_piston_speed", "names"]

SPLITS = ("dev", "test")


def max_piston_speed(params: PlantParams) -> tuple[float, float]:
    """Upper bounds on the piston speed the valve can feed [m/s], (extending, retracting).

    The most mass flow the valve passes is choked flow from the supply through the full opening
    (eq.(2)): ṁ = C_d·w·k_v·C1·P_s/√T. A chamber of area A filling at pressure P while the
    piston moves at v takes ṁ = P·A·v/(R·T), and a chamber is never below atmospheric while it
    fills from the supply, so v ≤ ṁ·R·T/(P_atm·A). A reference faster than this cannot be
    followed by any controller; the bound is loose (real limits are lower)."""
    g, c, v = params.gas, params.cylinder, params.valve
    m_dot = v.C_d * v.w * v.k_v * g.C1 * g.P_s / np.sqrt(g.T)
    q = m_dot * g.R * g.T / g.P_atm
    return q / c.A_a, q / c.A_b


@dataclass(frozen=True)
class Task:
    """One task of the suite (see the module docstring).

    Attributes:
        name: the task's name (``pneumatic-servo bench --task NAME``).
        family: what it varies (``shape``, ``frequency``, ...).
        purpose: one line: what it tests.
        split: ``"dev"`` or ``"test"`` (set by the suite's rule, not by hand).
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
            y = cfg.reference_array
            vel = np.diff(y) / cfg.dt
            ext, ret = max_piston_speed(cfg.params)
            if vel.max() > ext or -vel.min() > ret:
                need = max(vel.max(), -vel.min())
                raise ValueError(
                    f"Task {self.name!r}: the reference needs {need:.3g} m/s, more than the "
                    f"valve can feed ({ext:.3g} m/s extending, {ret:.3g} m/s retracting)"
                )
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


def _families() -> dict[str, list[tuple[str, str, dict[str, Any], dict[str, Any] | None]]]:
    """family -> [(name, purpose, run-on changes to BASE, tune-on changes or None)], in the
    order the split alternates over."""
    fc, fs = PlantParams().friction.coulomb, PlantParams().friction.static
    return {
        "default": [
            ("default", "the pinned default task (4 s, two periods)", {"duration": 4.0}, None)
        ],
        "shape": [
            (
                "shape-s-curve",
                "a smooth point-to-point move (minimum jerk) and rest",
                {"reference": "s_curve", "duration": 3.0},
                None,
            ),
            (
                "shape-trapezoid",
                "sharp corners: velocity steps at every ramp start and end",
                {"reference": "trapezoid"},
                None,
            ),
            (
                "shape-multisine",
                "three harmonics (0.25, 0.75, 1.5 Hz) over one 4 s period",
                {"reference": "multisine", "duration": 4.0},
                None,
            ),
        ],
        "frequency": [
            (
                "freq-0.25hz",
                "a slow sine (0.25 Hz, ±50 mm), one 4 s period: long sticking phases",
                {"reference_kwargs": {"frequency": 0.25}, "duration": 4.0},
                None,
            ),
            (
                "freq-1hz",
                "a 1 Hz sine (±50 mm), two periods",
                {"reference_kwargs": {"frequency": 1.0}},
                None,
            ),
            (
                "freq-2hz",
                "a 2 Hz sine (±20 mm), four periods: near the loop's bandwidth",
                {"reference_kwargs": {"frequency": 2.0, "amplitude": 0.02}},
                None,
            ),
        ],
        "amplitude": [
            (
                "amp-3mm",
                "±3 mm: stick-slip dominates the motion",
                {"reference_kwargs": {"amplitude": 0.003}},
                None,
            ),
            (
                "amp-80mm",
                "±80 mm: most of the 200 mm stroke",
                {"reference_kwargs": {"amplitude": 0.08}},
                None,
            ),
        ],
        "payload": [
            (
                "payload-6kg",
                "3× the moving mass (6 kg)",
                {"params": _plant(cylinder__mass=6.0)},
                None,
            ),
            (
                "payload-1kg",
                "half the moving mass (1 kg)",
                {"params": _plant(cylinder__mass=1.0)},
                None,
            ),
        ],
        "supply": [
            (
                "supply-4bar",
                "4 bar gauge supply (5e5 Pa abs): less force, slower",
                {"params": _plant(gas__P_s=5.0e5)},
                None,
            ),
            (
                "supply-8bar",
                "8 bar gauge supply (9e5 Pa abs): stiffer, faster",
                {"params": _plant(gas__P_s=9.0e5)},
                None,
            ),
        ],
        "friction": [
            (
                "friction-high",
                "worn seals: Coulomb 60 N, static 85 N",
                {"params": _plant(friction__coulomb=60.0, friction__static=85.0)},
                None,
            ),
            (
                "friction-low",
                "low-friction seals: Coulomb 15 N, static 25 N",
                {"params": _plant(friction__coulomb=15.0, friction__static=25.0)},
                None,
            ),
        ],
        "noise": [
            ("noise-free", "no sensor noise", {"sensor": SensorParams.noise_free()}, None),
            (
                "noise-50um",
                "a 50 µm RMS position sensor (5× the default)",
                {"sensor": SensorParams(noise_std=50e-6)},
                None,
            ),
        ],
        "non-repeatable": [
            (
                "nonrep-friction",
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
                "load pulses up to ±50 N, 1 per second on average, new every trial",
                {"disturbance": DisturbanceParams(pulse_rate=1.0)},
                None,
            ),
            (
                "nonrep-drift",
                "a slow ±20 N load drift (0.1 Hz), new amplitude and phase every trial",
                {"disturbance": DisturbanceParams(drift_force=20.0)},
                None,
            ),
        ],
        "mismatch": [
            (
                "mismatch-payload",
                "tuned on the base plant, run with 4 kg moving mass",
                {"params": _plant(cylinder__mass=4.0)},
                {},
            ),
            (
                "mismatch-friction",
                "tuned on the base plant, run with 1.5× Coulomb and static friction",
                {"params": _plant(friction__coulomb=1.5 * fc, friction__static=1.5 * fs)},
                {},
            ),
        ],
    }


def _build() -> dict[str, Task]:
    out: dict[str, Task] = {}
    for family, entries in _families().items():
        for i, (name, purpose, run, tune) in enumerate(entries):
            split = SPLITS[i % 2]
            config = dataclasses.replace(BASE, **run)
            tune_config = None if tune is None else dataclasses.replace(BASE, **tune)
            out[name] = Task(name, family, purpose, split, config, tune_config)
    return out


#: every task of the suite, by name, in family order
TASKS: Mapping[str, Task] = _build()
#: the families, in order
FAMILIES: tuple[str, ...] = tuple(dict.fromkeys(t.family for t in TASKS.values()))


def get(name: str) -> Task:
    """The task ``name``; an unknown name raises ValueError listing the known ones."""
    try:
        return TASKS[name]
    except KeyError:
        raise ValueError(f"unknown task {name!r}; known: {', '.join(TASKS)}") from None


def names(split: str | None = None) -> list[str]:
    """Task names in suite order; ``split`` = "dev" or "test" for one split."""
    if split is not None and split not in SPLITS:
        raise ValueError(f"split must be one of {SPLITS} or None, got {split!r}")
    return [n for n, t in TASKS.items() if split is None or t.split == split]
