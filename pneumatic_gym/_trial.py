"""What one ILC trial is made of, shared by the single and the vector env.

:class:`TrialSetup` checks the env's keyword arguments once and then, per trial, draws from a
``numpy.random.Generator`` (the env's ``np_random``) everything that is random: the plant
parameters (if randomized), the initial-position error, the sensor noise sequence and the load
disturbance. The draws happen in one fixed order, so a sub-env of the vector env reset with seed
``s`` sees exactly the numbers a single env reset with seed ``s`` sees.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from pneumatic_gym import dynamics as d
from pneumatic_gym.params import DisturbanceParams, PlantParams, SensorParams, replace_path
from pneumatic_gym.references import make_reference

#: Δe normalization of the observation: a velocity error of 0.1 m/s over one sample.
DE_SCALE_VELOCITY = 0.1  # [m/s]
#: velocity-estimate normalization of the observation
V_SCALE = 1.0  # [m/s]
#: time constant of the first-order filter on the differenced measured position
VELOCITY_FILTER_TAU = 5.0e-3  # [s]

#: the longest RK4 sub-step allowed [s]: 1 ms stayed finite under bang-bang commands on the
#: default plant; the default is 0.1 ms (10 sub-steps of a 1 ms sample)
MAX_SUBSTEP = 1.0e-3
#: fields that cannot be randomized per trial (the reference and the observation scaling
#: depend on them)
FIXED_FIELDS = frozenset({"cylinder.stroke"})

RESET_OPTION_KEYS = frozenset({"reference", "reference_kwargs", "duration"})


def _positive(name: str, value: Any, *, integer: bool = False) -> Any:
    ok = (
        isinstance(value, (int, np.integer))
        if integer
        else isinstance(value, (int, float, np.number))
    )
    if isinstance(value, bool) or not ok or not math.isfinite(float(value)) or value <= 0:
        kind = "a positive integer" if integer else "a positive finite number"
        raise ValueError(f"{name} must be {kind}, got {value!r}")
    return int(value) if integer else float(value)


class TrialSetup:
    """Validated trial settings; ``draw`` fills one sub-env's arrays for a new trial.

    Args: see :class:`pneumatic_gym.env.PneumaticServoEnv` (same names).
    """

    def __init__(
        self,
        *,
        sensor: SensorParams | None = None,
        disturbance: DisturbanceParams | None = None,
        randomize: Mapping[str, tuple[float, float]] | None = None,
        reference: str | np.ndarray | Sequence[float] = "sine",
        reference_kwargs: Mapping[str, Any] | None = None,
        duration: float = 4.0,
        dt: float = 1.0e-3,
        substeps: int = 10,
        init_error_std: float = 0.0,
        error_scale: float = 0.01,
        stroke: float,
    ) -> None:
        self.sensor = SensorParams() if sensor is None else sensor
        if not isinstance(self.sensor, SensorParams):
            raise ValueError(f"sensor must be a SensorParams, got {type(sensor).__name__}")
        self.disturbance = DisturbanceParams() if disturbance is None else disturbance
        if not isinstance(self.disturbance, DisturbanceParams):
            raise ValueError(
                f"disturbance must be a DisturbanceParams, got {type(disturbance).__name__}"
            )
        self.dt = _positive("dt", dt)
        if self.dt > 0.1:
            raise ValueError(f"dt = {dt!r} s is too coarse for this plant (allowed up to 0.1 s)")
        self.substeps = _positive("substeps", substeps, integer=True)
        if self.substeps > 1000:
            raise ValueError(f"substeps = {substeps!r} is outside the allowed range [1, 1000]")
        if self.dt / self.substeps > MAX_SUBSTEP:
            raise ValueError(
                f"dt / substeps = {self.dt / self.substeps:.3g} s is too coarse for RK4 on this "
                f"plant (at most {MAX_SUBSTEP:g} s): raise substeps to at least "
                f"{math.ceil(self.dt / MAX_SUBSTEP)}"
            )
        self.error_scale = _positive("error_scale", error_scale)
        if (
            isinstance(init_error_std, bool)
            or not isinstance(init_error_std, (int, float, np.number))
            or not math.isfinite(float(init_error_std))
            or not 0.0 <= init_error_std <= 0.1 * stroke
        ):
            raise ValueError(
                f"init_error_std must be in [0, {0.1 * stroke}] m, got {init_error_std!r}"
            )
        self.init_error_std = float(init_error_std)
        self.randomize: dict[str, tuple[float, float]] = {}
        for path, rng in sorted(dict(randomize or {}).items()):
            try:
                lo, hi = (float(v) for v in rng)
            except (TypeError, ValueError):
                raise ValueError(
                    f"randomize[{path!r}] must be a (low, high) pair, got {rng!r}"
                ) from None
            if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
                raise ValueError(
                    f"randomize[{path!r}] = {rng!r} must satisfy low ≤ high, both finite"
                )
            self.randomize[path] = (lo, hi)
        self.stroke = stroke
        self.set_reference(reference, reference_kwargs, duration)

    def set_reference(
        self, reference: Any, reference_kwargs: Mapping[str, Any] | None, duration: float
    ) -> None:
        """Select the reference of this and all later trials (checked against the stroke)."""
        self.reference = make_reference(
            reference, L=self.stroke, dt=self.dt, duration=duration, kwargs=reference_kwargs
        )
        self.reference_spec = reference if isinstance(reference, str) else "array"
        self._reference_source = reference if isinstance(reference, str) else self.reference
        self.reference_kwargs = dict(reference_kwargs or {})
        self.duration = float(duration)
        self.n_steps = self.reference.size - 1

    def apply_options(self, options: Mapping[str, Any] | None) -> None:
        """Handle ``reset(options=...)``: ``reference``, ``reference_kwargs``, ``duration``."""
        if options is None:
            return
        if not isinstance(options, Mapping):
            raise ValueError(f"reset options must be a dict, got {type(options).__name__}")
        unknown = set(options) - RESET_OPTION_KEYS - {"reset_mask"}
        if unknown:
            raise ValueError(
                f"unknown reset option(s) {sorted(unknown)}; allowed: {sorted(RESET_OPTION_KEYS)}"
            )
        if RESET_OPTION_KEYS & set(options):
            new_ref = "reference" in options
            ref = options["reference"] if new_ref else self._reference_source
            kwargs = options.get("reference_kwargs", None if new_ref else self.reference_kwargs)
            self.set_reference(ref, kwargs, options.get("duration", self.duration))

    def check_randomize(self, base: PlantParams) -> None:
        """Raise ValueError if a ``randomize`` path is unknown or fixed, or if any corner of the
        box of ranges is an invalid plant. The cross-field constraints (static ≥ coulomb,
        rod < bore, overlap < k_v, P_s > P_atm) are linear, so checking the corners checks
        every draw."""
        import itertools

        for path in self.randomize:
            if path in FIXED_FIELDS:
                raise ValueError(f"randomize[{path!r}]: {path} cannot vary between trials")
            replace_path(base, {path: self.randomize[path][0]})  # unknown path -> error
        items = list(self.randomize.items())
        if len(items) > 12:
            raise ValueError("randomize at most 12 fields at once")
        for corner in itertools.product(*[(lo, hi) for _, (lo, hi) in items]):
            try:
                replace_path(base, {k: v for (k, _), v in zip(items, corner, strict=True)})
            except ValueError as exc:
                desc = ", ".join(f"{k}={v:g}" for (k, _), v in zip(items, corner, strict=True))
                raise ValueError(
                    f"randomize ranges admit an invalid plant at {desc}: {exc}"
                ) from None

    def config(self, params: PlantParams) -> np.ndarray:
        """Kernel config vector float64[N_CONFIG]: packed params + env settings."""
        c = np.empty(d.N_CONFIG)
        c[: d.N_PARAMS] = params.pack()
        c[d.C_DT] = self.dt
        c[d.C_NSUB] = self.substeps
        c[d.C_ESCALE] = self.error_scale
        c[d.C_DESCALE] = DE_SCALE_VELOCITY * self.dt
        c[d.C_VSCALE] = V_SCALE
        c[d.C_VALPHA] = math.exp(-self.dt / VELOCITY_FILTER_TAU)
        c[d.C_RES] = self.sensor.resolution
        c[d.C_NSTEPS] = self.n_steps
        return c

    def draw(
        self,
        rng: np.random.Generator,
        base: PlantParams,
        s: np.ndarray,
        ep: np.ndarray,
        c: np.ndarray,
        cached: np.ndarray | None,
    ) -> PlantParams:
        """Draw a new trial into ``s`` (float64[N_ENV_STATE]), ``ep`` (float64[ROWS, N+1]) and
        ``c`` (float64[N_CONFIG]); returns the plant parameters of this trial.

        Draw order (fixed): randomized parameters (sorted by name), initial error, sensor noise,
        load pulses, load drift; each only when enabled.
        """
        params = base
        if self.randomize:
            values = {k: float(rng.uniform(lo, hi)) for k, (lo, hi) in self.randomize.items()}
            params = replace_path(base, values)
            c[:] = self.config(params)
        else:
            c[:] = self.config(params) if cached is None else cached
        n = self.n_steps
        ref = self.reference
        ep[d.E_YREF] = ref
        x0 = ref[0]
        if self.init_error_std > 0.0:
            x0 = min(max(x0 + self.init_error_std * rng.standard_normal(), 0.0), self.stroke)
        sigma = self.sensor.noise_std
        ep[d.E_NOISE] = sigma * rng.standard_normal(n + 1) if sigma > 0.0 else 0.0
        ep[d.E_LOAD] = 0.0
        ep[d.E_YTRUE :] = 0.0
        dist = self.disturbance
        t = np.arange(n + 1) * self.dt
        if dist.pulse_rate > 0.0 and dist.pulse_force > 0.0:
            count = rng.poisson(dist.pulse_rate * n * self.dt)
            starts = rng.uniform(0.0, n * self.dt, count)
            amps = rng.uniform(-dist.pulse_force, dist.pulse_force, count)
            lengths = rng.uniform(dist.pulse_min_duration, dist.pulse_max_duration, count)
            for t0, a, w in zip(starts, amps, lengths, strict=True):
                ep[d.E_LOAD, (t >= t0) & (t < t0 + w)] += a
        if dist.drift_force > 0.0:
            a = rng.uniform(-1.0, 1.0)
            phi = rng.uniform(0.0, 2.0 * np.pi)
            ep[d.E_LOAD] += (
                dist.drift_force * a * np.sin(2.0 * np.pi * dist.drift_frequency * t + phi)
            )
        pa, pb = params.rest_pressures(float(ep[d.E_LOAD, 0]))
        s[:] = 0.0
        s[d.S_X], s[d.S_PA], s[d.S_PB], s[d.S_HELD] = x0, pa, pb, 1.0
        return params


class TrialProperties:
    """The trial's timing and reference, shared by the single and the vector env."""

    setup: TrialSetup

    @property
    def dt(self) -> float:
        """Sample time [s]."""
        return self.setup.dt

    @property
    def n_steps(self) -> int:
        """Steps per trial N."""
        return self.setup.n_steps

    @property
    def reference(self) -> np.ndarray:
        """The reference y_d of every trial, float64[N+1] [m] (a copy)."""
        return self.setup.reference.copy()


def trial_rms(ep: np.ndarray, k: int) -> tuple[float, float]:
    """eq.(22): RMS of y_d − y over samples 1…k of the episode rows ``ep``, for the true and
    the measured position [m]; NaN before the first step."""
    if k < 1:
        return float("nan"), float("nan")
    ref = ep[d.E_YREF, 1 : k + 1]
    rms_true = math.sqrt(float(np.mean((ref - ep[d.E_YTRUE, 1 : k + 1]) ** 2)))
    rms_meas = math.sqrt(float(np.mean((ref - ep[d.E_YMEAS, 1 : k + 1]) ** 2)))
    return rms_true, rms_meas
