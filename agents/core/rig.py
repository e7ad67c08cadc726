"""The rig: what a method meets the plant through, as a user meets a real cylinder.

A builder (a tuner, an identification, an RL training) gets a :class:`Rig`, never the
:class:`~pneumatic_gym.config.TrialConfig` itself. The rig gives

* the trial as the user sets it up: the reference y_d, the sample time, the trial length, the
  error scale of the observation and reward;
* a **datasheet** (:class:`Datasheet`): what a catalogue and the sensors' data sheets state
  (bore, rod, stroke, supply and atmospheric pressure, the sensors' stated noise and
  resolution, the valve's command range) and nothing else — no mass, friction, valve gain;
* env factories (:meth:`Rig.vector_env`, :meth:`Rig.env`) whose steps it **counts itself**
  and whose ``info`` withholds what no sensor measures (:data:`TRUTH_KEYS`: the true position
  and pressures, the true RMS);
* :meth:`Rig.replace`, another experiment on the same rig (a different reference, length or
  initial error; the same plant, the same step counter).

The true configuration is :attr:`Rig.truth`, which raises :class:`TruthAccessError` unless
the row declared model access (the oracle). Reading a plant field of the configuration
through the rig (``rig.params``, ``rig.sensor``, ``rig.randomize`` ...) raises the same error.
The rule is held by the types, not by a reviewer: Python cannot stop a determined reader of
private attributes, which is what the contract tests are for.

Written by hand: Gymnasium's wrappers forward ``unwrapped`` to the plant itself (its
parameters included), which is exactly what must not be reachable here.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass, field, fields
from typing import Any, TypeVar

import gymnasium as gym
import numpy as np

from pneumatic_gym.config import TrialConfig, field_names
from pneumatic_gym.env import PneumaticServoEnv
from pneumatic_gym.params import LimitParams
from pneumatic_gym.vector_env import PneumaticServoVectorEnv

__all__ = [
    "EXPERIMENT_FIELDS",
    "TRUTH_KEYS",
    "Datasheet",
    "MeasuredEnv",
    "MeasuredVectorEnv",
    "Rig",
    "TruthAccessError",
    "as_rig",
    "withhold_truth",
]

#: ``info`` keys no sensor measures: withheld by the rig's envs (their ``_key`` masks too). The
#: constraint values and the safe-RL cost are computed from the true state (true pressures,
#: speed, contact speed, position), so they are withheld as well: a method that wants a cost
#: computes one from what it measures
TRUTH_KEYS: frozenset[str] = frozenset(
    {
        "y_true",
        "p_a",
        "p_b",
        "rms_true",
        "peak_pressure",
        "piston_speed",
        "impact_energy",
        "tracking_error",
        "cost",
        "violations",
        "violation",
    }
)

#: the fields of a trial an experimenter changes on a real rig (everything else is the plant,
#: the sensors or the simulation, which a method does not choose)
EXPERIMENT_FIELDS: tuple[str, ...] = ("reference", "reference_kwargs", "duration", "init_error_std")

#: the configuration's fields that describe the trial as the user set it up (readable)
_PUBLIC_FIELDS: frozenset[str] = frozenset(
    {"reference", "reference_kwargs", "duration", "dt", "error_scale", "init_error_std"}
)


T = TypeVar("T")


class TruthAccessError(RuntimeError):
    """A method asked for what only the simulator knows (the true plant, position or RMS)."""


def withhold_truth(info: dict[str, Any]) -> dict[str, Any]:
    """Remove the :data:`TRUTH_KEYS` (and their ``_key`` masks) from an env's ``info``, in place.

    Args:
        info: a step's or reset's ``info`` dict (single or vector env).

    Returns:
        The same dict.
    """
    for key in TRUTH_KEYS:
        info.pop(key, None)
        info.pop("_" + key, None)
    return info


@dataclass(frozen=True)
class Datasheet:
    """What a catalogue and the sensors' data sheets state about the rig (SI units).

    Attributes:
        bore: piston diameter [m].
        rod: rod diameter [m].
        stroke: stroke L [m].
        supply_pressure: regulated supply pressure [Pa abs].
        atmospheric_pressure: exhaust pressure [Pa abs].
        position_noise_std: the position sensor's stated noise (RMS) [m].
        position_resolution: its quantization step [m] (0: none stated).
        pressure_noise_std: the pressure sensors' stated noise (RMS) [Pa].
        pressure_resolution: their quantization step [Pa] (0: none stated).
        command_range: the valve command's range (low, high) [-].
        ratings: the cylinder's ratings and the user's envelope, the env's ``limits``
            (:class:`~pneumatic_gym.params.LimitParams`: maximum pressure [Pa abs], speed
            [m/s], impact energy [J], tracking error [m]; None where not rated): a catalogue
            states them, so a method may read them.
    """

    bore: float
    rod: float
    stroke: float
    supply_pressure: float
    atmospheric_pressure: float
    position_noise_std: float
    position_resolution: float
    pressure_noise_std: float
    pressure_resolution: float
    command_range: tuple[float, float] = (-1.0, 1.0)
    ratings: LimitParams = field(default_factory=LimitParams)

    @classmethod
    def of(cls, task: TrialConfig) -> Datasheet:
        """The datasheet of ``task``'s nominal plant and sensors.

        Args:
            task: the trial configuration.

        Returns:
            Its datasheet.
        """
        c, g, s = task.params.cylinder, task.params.gas, task.sensor
        return cls(
            bore=float(c.bore),
            rod=float(c.rod),
            stroke=float(c.stroke),
            supply_pressure=float(g.P_s),
            atmospheric_pressure=float(g.P_atm),
            position_noise_std=float(s.noise_std),
            position_resolution=float(s.resolution),
            pressure_noise_std=float(s.pressure_noise_std),
            pressure_resolution=float(s.pressure_resolution),
            ratings=task.limits,
        )

    @property
    def area_a(self) -> float:
        """Piston area of chamber A (cap side) [m²]."""
        return math.pi / 4.0 * self.bore**2

    @property
    def area_b(self) -> float:
        """Annulus area of chamber B (rod side) [m²]."""
        return math.pi / 4.0 * (self.bore**2 - self.rod**2)

    @property
    def force_max(self) -> float:
        """The largest pneumatic force the supply gives, A_a·(P_s − P_atm) [N]."""
        return self.area_a * (self.supply_pressure - self.atmospheric_pressure)

    def pressure_force(self, p_a: np.ndarray, p_b: np.ndarray) -> np.ndarray:
        """The pressure force A_a·p_a − A_b·p_b of two measured pressures [N].

        Args:
            p_a: chamber A pressure(s) [Pa abs].
            p_b: chamber B pressure(s) [Pa abs], the same shape.

        Returns:
            The force [N], the shape of the inputs.
        """
        return self.area_a * np.asarray(p_a) - self.area_b * np.asarray(p_b)

    def to_dict(self) -> dict[str, Any]:
        """Plain data (JSON-able; the ratings as a dict of their fields)."""
        out = {f.name: getattr(self, f.name) for f in fields(self)}
        out["ratings"] = asdict(self.ratings)
        return out


class _Meter:
    """The env-step counter one rig and its experiments share, with its explicit charges."""

    def __init__(self) -> None:
        self.stepped = 0
        self.charges: list[tuple[str, int]] = []
        self.paid: set[Any] = set()

    @property
    def total(self) -> int:
        return self.stepped + sum(n for _, n in self.charges)


class _Measured:
    """What the measured envs share: the trial's attributes, ``unwrapped`` (themselves), a
    reset that withholds the truth, and close."""

    _inner: Any
    _meter: _Meter
    _truth: bool

    @property
    def dt(self) -> float:
        """The sample time [s]."""
        return float(self._inner.dt)

    @property
    def n_steps(self) -> int:
        """Steps per trial N."""
        return int(self._inner.n_steps)

    @property
    def reference(self) -> np.ndarray:
        """The trial's reference y_d float64[N+1] [m]."""
        return self._inner.reference  # type: ignore[no-any-return]

    @property
    def unwrapped(self) -> Any:
        """The wrapper itself: the plant behind it is not reachable."""
        return self

    def reset(
        self, *, seed: Any = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """As the native env's ``reset``; ``info`` without the truth.

        Args:
            seed: the native env's seed (an int, or one per plant of a vector env).
            options: the native env's reset options.

        Returns:
            (observations, info).
        """
        obs, info = self._inner.reset(seed=seed, options=options)
        return obs, info if self._truth else withhold_truth(info)

    def _stepped(self, out: tuple[Any, ...], steps: int) -> Any:
        self._meter.stepped += steps
        if not self._truth:
            withhold_truth(out[4])
        return out

    def close(self, **kwargs: Any) -> None:
        """Close the native env.

        Args:
            kwargs: ignored (Gymnasium's signature).
        """
        self._inner.close()


class MeasuredVectorEnv(_Measured, gym.vector.VectorEnv):  # type: ignore[misc]
    """A vector env of a rig: counts its steps into the rig and withholds the truth.

    The native vector env's API (``reset``, ``step``, ``close``, spaces, ``dt``, ``n_steps``,
    ``reference``), with ``info`` stripped of :data:`TRUTH_KEYS` unless the rig has model
    access. ``unwrapped`` is the wrapper itself: the plant behind it is not reachable.

    Args:
        venv: the native vector env.
        meter: the rig's counter.
        truth: keep the truth in ``info`` (model access).
    """

    def __init__(self, venv: PneumaticServoVectorEnv, meter: _Meter, truth: bool) -> None:
        self._inner, self._meter, self._truth = venv, meter, truth
        self.num_envs = venv.num_envs
        self.single_observation_space = venv.single_observation_space
        self.single_action_space = venv.single_action_space
        self.observation_space = venv.observation_space
        self.action_space = venv.action_space
        self.metadata = venv.metadata
        self.render_mode = None

    def step(
        self, actions: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """As the native vector env's ``step`` (counted: ``num_envs`` env steps).

        Args:
            actions: float[num_envs, 1] valve commands.

        Returns:
            (observations, rewards, terminated, truncated, info).
        """
        return self._stepped(self._inner.step(actions), self.num_envs)  # type: ignore[no-any-return]


class MeasuredEnv(_Measured, gym.Env):  # type: ignore[misc]
    """A single env of a rig: counts its steps into the rig and withholds the truth.

    Args:
        env: the native single env.
        meter: the rig's counter.
        truth: keep the truth in ``info`` (model access).
    """

    def __init__(self, env: PneumaticServoEnv, meter: _Meter, truth: bool) -> None:
        self._inner, self._meter, self._truth = env, meter, truth
        self.observation_space = env.observation_space
        self.action_space = env.action_space
        self.metadata = env.metadata
        self.render_mode = None

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """As the native env's ``step`` (counted: one env step).

        Args:
            action: the valve command.

        Returns:
            (observation, reward, terminated, truncated, info).
        """
        return self._stepped(self._inner.step(action), 1)  # type: ignore[no-any-return]


class Rig:
    """A method's only way to the plant: the trial, a datasheet and counted, measured envs.

    Args:
        task: the true trial configuration (kept private).
        model_access: the row declared model access (the oracle): :attr:`truth` and the truth
            keys of ``info`` are then available.
        name: the task's name (for messages and labels).

    Raises:
        TypeError: ``task`` is not a TrialConfig.
    """

    def __init__(
        self, task: TrialConfig, *, model_access: bool = False, name: str | None = None
    ) -> None:
        if not isinstance(task, TrialConfig):
            raise TypeError(f"task must be a TrialConfig, got {type(task).__name__}")
        self._task = task
        self._model_access = bool(model_access)
        self.name = name
        self._meter = _Meter()

    @classmethod
    def _sharing(cls, other: Rig, task: TrialConfig) -> Rig:
        rig = cls(task, model_access=other._model_access, name=other.name)
        rig._meter = other._meter
        return rig

    def __reduce__(self) -> tuple[Any, ...]:
        # a copy in a worker process counts afresh: what it runs is returned and charged
        return (_rebuild, (self._task, self._model_access, self.name))

    def __repr__(self) -> str:
        who = "" if self.name is None else f" {self.name!r}"
        access = ", model access" if self._model_access else ""
        return f"Rig({who.strip() or 'task'}, N = {self.n_steps}, dt = {self.dt:g} s{access})"

    def __getattr__(self, name: str) -> Any:
        # only called when normal lookup fails: a configuration field that is not public
        if name in field_names() or name in ("params", "sensor", "disturbance", "randomize"):
            raise TruthAccessError(
                f"Rig.{name} is the true plant: a method reads the datasheet (rig.datasheet) "
                "and measures; only a row with model access reads rig.truth"
            )
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    # ---- the trial as the user set it up -------------------------------------------------
    @property
    def dt(self) -> float:
        """The sample time [s]."""
        return self._task.dt

    @property
    def n_steps(self) -> int:
        """Steps per trial N."""
        return self._task.n_steps

    @property
    def duration(self) -> float:
        """The trial length N·dt [s]."""
        return self._task.n_steps * self._task.dt

    @property
    def reference_array(self) -> np.ndarray:
        """The reference y_d of every trial, float64[N+1] [m] (read-only)."""
        return self._task.reference_array

    @property
    def reference(self) -> Any:
        """The reference as configured (a name or an array)."""
        return self._task.reference

    @property
    def reference_kwargs(self) -> Any:
        """The named reference's keyword arguments."""
        return self._task.reference_kwargs

    @property
    def error_scale(self) -> float:
        """The error normalization E of the observation and reward [m]."""
        return self._task.error_scale

    @property
    def init_error_std(self) -> float:
        """The std of the initial position error the experimenter sets [m]."""
        return self._task.init_error_std

    @property
    def stroke(self) -> float:
        """The stroke L [m] (datasheet)."""
        return self.datasheet.stroke

    @property
    def datasheet(self) -> Datasheet:
        """What the catalogue and the sensors' data sheets state (:class:`Datasheet`)."""
        return Datasheet.of(self._task)

    def fingerprint(self) -> str:
        """The task's fingerprint: identifies the rig for caches (reveals nothing else)."""
        return self._task.fingerprint()

    # ---- the truth ---------------------------------------------------------------------------
    @property
    def model_access(self) -> bool:
        """The row declared model access."""
        return self._model_access

    @property
    def truth(self) -> TrialConfig:
        """The true trial configuration (plant, sensors, disturbance, randomization).

        Raises:
            TruthAccessError: the row did not declare model access.
        """
        if not self._model_access:
            raise TruthAccessError(
                "this row has no model access: the true plant is not reachable through its rig "
                "(declare model_access=True in register_method to build an oracle)"
            )
        return self._task

    # ---- experiments and envs ----------------------------------------------------------------
    def replace(self, **changes: Any) -> Rig:
        """Another experiment on the same rig: the same plant and step counter, the trial
        changed in :data:`EXPERIMENT_FIELDS` only.

        Args:
            changes: ``reference``, ``reference_kwargs``, ``duration``, ``init_error_std``.

        Returns:
            The rig of the changed trial.

        Raises:
            TruthAccessError: a change of anything else (the plant, the sensors, ...).
            ValueError: a new value is invalid.
        """
        bad = sorted(set(changes) - set(EXPERIMENT_FIELDS))
        if bad:
            raise TruthAccessError(
                f"an experiment changes only {', '.join(EXPERIMENT_FIELDS)}; "
                f"{', '.join(bad)} belong to the plant, its sensors or the simulation"
            )
        return Rig._sharing(self, self._task.replace(**changes))

    def vector_env(self, num_envs: int, **kwargs: Any) -> MeasuredVectorEnv:
        """A vector env of ``num_envs`` plants of this rig (counted; truth withheld).

        Args:
            num_envs: plants B, ≥ 1.
            kwargs: the native vector env's ``num_threads``.

        Returns:
            The :class:`MeasuredVectorEnv`.

        Raises:
            TruthAccessError: a keyword other than ``num_threads``.
        """
        bad = sorted(set(kwargs) - {"num_threads"})
        if bad:
            raise TruthAccessError(f"a rig's vector env takes num_threads only, got {bad}")
        venv = PneumaticServoVectorEnv(num_envs, config=self._task, **kwargs)
        return MeasuredVectorEnv(venv, self._meter, self._model_access)

    def env(self) -> MeasuredEnv:
        """A single env of this rig (counted; truth withheld).

        Returns:
            The :class:`MeasuredEnv`.
        """
        return MeasuredEnv(PneumaticServoEnv(config=self._task), self._meter, self._model_access)

    # ---- the counter -------------------------------------------------------------------------
    @property
    def env_steps(self) -> int:
        """Every env step this rig's envs took, plus the explicit charges."""
        return self._meter.total

    @property
    def stepped(self) -> int:
        """The env steps this process's envs of this rig took (no charges)."""
        return self._meter.stepped

    @property
    def charges(self) -> list[tuple[str, int]]:
        """The explicit charges: (what, env steps), in order (a copy)."""
        return list(self._meter.charges)

    def charge(self, steps: int, what: str) -> None:
        """Charge env steps this process's envs did not take: a worker's runs, a memoized
        tuning another row paid for, a design-time search charged to the row.

        Args:
            steps: env steps, ≥ 0.
            what: what they were (recorded with them).

        Raises:
            ValueError: negative or non-integer steps.
        """
        if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 0:
            raise ValueError(f"steps must be an integer ≥ 0, got {steps!r}")
        if steps:
            self._meter.charges.append((str(what), int(steps)))

    def memoized(
        self,
        cache: dict[Any, tuple[Any, int]],
        key: tuple[Any, ...],
        compute: Callable[[Rig], T],
        what: str,
    ) -> T:
        """``compute(self)``, memoized in ``cache`` by (this rig's task, ``key``), its env steps
        counted either way: run here, or charged once per rig when another rig paid for it.

        Args:
            cache: the memo (value, env steps) by key, owned by the caller.
            key: what besides the task decides the value (settings, seed).
            compute: runs the experiment on a rig.
            what: names the charge.

        Returns:
            The value.
        """
        full = (self.fingerprint(), self._model_access, *key)
        if full in cache:
            value, steps = cache[full]
            if full not in self._meter.paid:
                self.charge(steps, f"{what} (memoized)")
        else:
            before = self.env_steps
            value = compute(self)
            cache[full] = (value, self.env_steps - before)
        self._meter.paid.add(full)
        return value  # type: ignore[no-any-return]


def _rebuild(task: TrialConfig, model_access: bool, name: str | None) -> Rig:
    return Rig(task, model_access=model_access, name=name)


def as_rig(task: Rig | TrialConfig | None, *, model_access: bool = False) -> Rig:
    """``task`` as a rig: a rig itself, or a fresh rig (its own counter) of a configuration.

    Args:
        task: a rig, a trial configuration, or None (the default task).
        model_access: for a configuration: the new rig's model access.

    Returns:
        The :class:`Rig`.
    """
    if isinstance(task, Rig):
        return task
    return Rig(TrialConfig() if task is None else task, model_access=model_access)


def public_trial(rig: Rig) -> Mapping[str, Any]:
    """The trial as the user set it up, as plain data (no plant): dt, N, y_d, error scale.

    Args:
        rig: the rig.

    Returns:
        ``{"dt", "n_steps", "reference", "error_scale"}``.
    """
    return {
        "dt": rig.dt,
        "n_steps": rig.n_steps,
        "reference": rig.reference_array.tolist(),
        "error_scale": rig.error_scale,
    }
