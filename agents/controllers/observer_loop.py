"""The observer loop: the force loop's cascade with its outer loop on a Kalman filter's estimate.

    estimate:          [x̂, v̂, d̂] from y_meas and F̂ (:mod:`agents.controllers.estimator`)
    outer (position):  F^f = m̂ (ω_n² (y_d − x̂) + 2 ζ ω_n (ẏ_d − v̂)) + α (d̂ − d_ff)      [N]
    inner (force):     :class:`~agents.controllers.force_loop.ForceActuator` (unchanged)

d_ff = F̂_c tanh(ẏ_d / ε) + F̂_0 is the friction and offset the inner loop's feedforward already
applies, so α (d̂ − d_ff) compensates on-line only what the estimate says the model misses (the
Stribeck hump, a held piston's break-away, a load); α = 0 is the force loop with the estimator's
velocity in place of a filtered difference. The break-away at a reversal is handled in two parts:
the feedforward's tanh swings the force through the Coulomb band as the reference velocity
passes zero, and d̂ takes up what the seals still hold.

Why: the force loop's damping is limited by its velocity signal (a filtered difference of a
noisy position); the filter's v̂ uses the measured force as well, so for the same noise on the
command it can carry more damping through the seals' negative-damping (Stribeck) region.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np
from scipy.optimize import brentq

from agents.controllers.estimator import (
    KalmanDesign,
    KalmanFilter,
    kalman_design,
    scheduled_gains,
)
from agents.controllers.force_loop import ForceActuator, actuator_factory
from agents.controllers.identify import IdentifiedPlant
from agents.core.diagnosis import reversal_times
from agents.core.rig import Rig, as_rig
from pneumatic_gym.config import TrialConfig

__all__ = [
    "ADAPT_RULES",
    "LAG_REF",
    "VALVE_LAG_REF",
    "ObserverPD",
    "adapted_bandwidths",
    "observer_design",
    "observer_loop",
    "reversal_gate",
]

#: the delay the loop's bandwidths were chosen for [s]: on the default (dev) task, the
#: identified valve lag (2.27 ms) plus one sample
LAG_REF = 3.3e-3
#: the identified valve lag the bandwidths were chosen for [s] (default task, tuning seed 0)
VALVE_LAG_REF = 2.27e-3
#: the rules :func:`adapted_bandwidths` knows
ADAPT_RULES = ("delay", "phase")


def _inner_phase(w: float, lag: float, dt: float) -> float:
    """The inner loop's phase lag [rad] at ω [rad/s]: a first-order valve of time constant
    ``lag`` [s] and 1.5 samples of delay (one of computation, half of the hold)."""
    return float(np.arctan(w * lag) + 1.5 * dt * w)


def adapted_bandwidths(
    model: IdentifiedPlant,
    dt: float,
    *,
    wn: float,
    wf: float,
    tau_f: float,
    rule: str = "delay",
) -> tuple[float, float]:
    """(ω_n, ω_f) [rad/s] for the plant's identified valve lag τ̂: both scaled by one factor
    s ≤ 1, so the outer loop keeps its distance from the inner one; a valve as fast as the
    design's, or faster, leaves both as set. The inner loop is a proportional loop on an
    integrator (the valve is a flow source), whose phase margin is what its crossover ω_f
    leaves of π/2 after the valve and the sampling.

    * ``"delay"``: s = min(1, :data:`LAG_REF` / T) with T = τ̂ + dt, the valve taken as a pure
      delay: ω_f T is kept. A first-order lag has less phase than a delay of its time
      constant, so on a slow valve this scales further down than the margin asks.
    * ``"phase"``: s = ω / ω_f with ω the crossover at which the inner loop's phase lag,
      arctan(ω τ̂) + 1.5 ω dt, is the design's at ω_f with τ̂ = :data:`VALVE_LAG_REF`: the
      phase margin is kept with the valve as a first-order lag. The phase lag rises with ω,
      so the root is unique; it is found by :func:`scipy.optimize.brentq`.

    Args:
        model: the identified plant (its ``valve_lag`` [s]; 0: not identified, no change).
        dt: the sample time [s].
        wn: the outer bandwidth as set [rad/s].
        wf: the inner bandwidth as set [rad/s].
        tau_f: the inner loop's force filter [s] (not counted: the filter's own lag is part of
            the design, and with ``predict`` it has next to none).
        rule: ``"delay"`` or ``"phase"`` (:data:`ADAPT_RULES`).

    Returns:
        (ω_n, ω_f) [rad/s].

    Raises:
        ValueError: an unknown ``rule``, or a model whose ``valve_lag`` is not finite.
    """
    if rule not in ADAPT_RULES:
        raise ValueError(f"rule must be one of {ADAPT_RULES}, got {rule!r}")
    if not np.isfinite(model.valve_lag):
        raise ValueError(f"the model's valve_lag must be finite, got {model.valve_lag!r}")
    if not model.valve_lag > 0:
        return wn, wf
    if rule == "delay":
        scale = min(1.0, LAG_REF / (model.valve_lag + dt))
        return wn * scale, wf * scale
    target = _inner_phase(wf, VALVE_LAG_REF, dt)
    if _inner_phase(wf, model.valve_lag, dt) <= target:
        return wn, wf
    # the crossover in (0, ω_f): the phase lag rises with ω and is below the target at 0
    w = brentq(lambda w: _inner_phase(w, model.valve_lag, dt) - target, 0.0, wf)
    scale = w / wf
    return wn * scale, wf * scale


def observer_design(task: Rig | TrialConfig, model: IdentifiedPlant, q_d: float) -> KalmanDesign:
    """The Kalman filter of ``task`` on ``model``: noises from the datasheet's sensors.

    Args:
        task: the rig (its datasheet: sensor noises, piston areas; its dt).
        model: the identified plant.
        q_d: the disturbance's random-walk intensity [N/√s], > 0.

    Returns:
        The :class:`~agents.controllers.estimator.KalmanDesign`.
    """
    sheet = as_rig(task).datasheet
    sigma_f = sheet.pressure_noise_std * float(np.hypot(sheet.area_a, sheet.area_b))
    return kalman_design(model, task.dt, sigma_y=sheet.position_noise_std, sigma_f=sigma_f, q_d=q_d)


def reversal_gate(yd: np.ndarray, dt: float, window: float) -> np.ndarray:
    """The window max_r exp(−((t − t_r) / T_w)²) around the reference's reversals t_r
    (:func:`~agents.core.diagnosis.reversal_times`) at every sample.

    Args:
        yd: float[N+1] the reference [m].
        dt: the sample time [s].
        window: T_w [s], > 0.

    Returns:
        float64[N+1] in [0, 1]: 1 at each reversal, 0 far from every one.
    """
    t = np.arange(yd.size) * dt
    gate = np.zeros(yd.size)
    for t_r in reversal_times(yd, dt):
        gate = np.maximum(gate, np.exp(-(((t - t_r) / window) ** 2)))
    return gate


class ObserverPD:
    """The outer position law on the filter's estimate, in newtons (batch-first).

    A :class:`~agents.core.agent.MeasuringFeedback`: it reads the step's measured position and
    pressures from ``info``.

    Args:
        task: the trial (its reference float[N+1] [m], dt, the datasheet).
        model: the identified plant.
        design: the filter's design (:func:`observer_design`).
        wn: bandwidth ω_n [rad/s].
        zeta: damping ζ [-].
        compensation: the share α of the estimated friction residual compensated [-].
        friction_eps: velocity scale ε of the feedforward friction's tanh [m/s] (the inner
            loop's).
        friction_model: the filter's model includes the identified Coulomb friction
            F̂_c tanh(v̂ / ε) as a known input, so d̂ carries only what it misses.
        reversal_zeta: damping Δζ [-] added where the reference is slow, ≥ 0: the damping at
            sample k is ζ + Δζ exp(−(ẏ_d[k] / v_r)²), so the loop damps the seals' Stribeck
            region (its negative damping) around each reversal; elsewhere the gain, and the
            noise it feeds to the valve, stay as they were. It depends on the reference only.
        reversal_speed: the reference speed v_r [m/s] of that bump, > 0.
        reversal_window: if > 0, the bump is also gated to a window around each reversal of
            the reference (:func:`~agents.core.diagnosis.reversal_times`), by the factor
            max_r exp(−((t − t_r) / T_w)²) with T_w this [s]: a reference that is slow all along
            (a small amplitude, a hold) gets the bump at its reversals only; 0: no gate.
        gains: float[N, 3] the filter's gain at each update (samples 1…N), a time-varying
            filter (:func:`~agents.controllers.estimator.scheduled_gains`); None: the
            design's steady-state gain.
        demand_tau: if > 0, the time constant [s] of a first-order low-pass on the law's force
            (the feedback part of the demand; a learner's feedforward is added after it), so
            less of the estimate's noise reaches the valve at the cost of that lag in the
            position loop; 0: none. NOILC's model of the loop (``noilc_model="loop"``) leaves
            this lag out, as it leaves out the reversal bump.
        keep: keep every step's estimate in :attr:`trace` (for a diagnostic).

    Attributes:
        trace: the estimates float64[B, 3] of every step of the current trial, when ``keep``.
    """

    reads_info = True

    def __init__(
        self,
        task: Rig | TrialConfig,
        model: IdentifiedPlant,
        design: KalmanDesign,
        *,
        wn: float,
        zeta: float,
        compensation: float,
        friction_eps: float,
        friction_model: bool = False,
        reversal_zeta: float = 0.0,
        reversal_speed: float = 0.02,
        reversal_window: float = 0.0,
        gains: np.ndarray | None = None,
        demand_tau: float = 0.0,
        keep: bool = False,
    ) -> None:
        if reversal_zeta < 0 or not np.isfinite(reversal_zeta):
            raise ValueError(f"reversal_zeta must be ≥ 0, got {reversal_zeta!r}")
        if not reversal_speed > 0 or not np.isfinite(reversal_speed):
            raise ValueError(f"reversal_speed must be > 0 m/s, got {reversal_speed!r}")
        if not reversal_window >= 0 or not np.isfinite(reversal_window):
            raise ValueError(f"reversal_window must be ≥ 0 s, got {reversal_window!r}")
        if not demand_tau >= 0 or not np.isfinite(demand_tau):
            raise ValueError(f"demand_tau must be ≥ 0 s, got {demand_tau!r}")
        #: the demand filter's pole per sample (0: no filter)
        self._a_d = float(np.exp(-task.dt / demand_tau)) if demand_tau > 0 else 0.0
        self._u = np.zeros(1)
        rig = as_rig(task)
        sheet = rig.datasheet
        self._areas = (sheet.area_a, sheet.area_b)
        self.f_max = sheet.force_max
        self.dt = task.dt
        yd = task.reference_array
        self._vd = np.gradient(yd, task.dt)
        self._d_ff = model.coulomb * np.tanh(self._vd / friction_eps) + model.offset
        self.kp = model.mass * wn**2  # [N/m]
        #: the damping gain at every sample k = 0…N [N s/m], ζ + Δζ exp(−(ẏ_d / v_r)²)
        bump = reversal_zeta * np.exp(-((self._vd / reversal_speed) ** 2))
        if reversal_window > 0:
            bump = bump * reversal_gate(yd, task.dt, reversal_window)
        # (the same product as a constant ζ's, 2 ζ ω_n m̂, so Δζ = 0 changes no bit)
        self.kd = 2.0 * (zeta + bump) * wn * model.mass
        self.compensation = float(compensation)
        #: the Coulomb friction the filter's model applies at v̂ [N] (0: d̂ carries it all)
        self._coulomb = model.coulomb if friction_model else 0.0
        self._eps = float(friction_eps)
        self.filter = KalmanFilter(design, gains)
        self.keep = keep
        self.trace: list[np.ndarray] = []
        self._k = 0
        self._f_prev = np.zeros(1)

    def reset(self, batch: int) -> None:
        """Restart at sample 0: the filter restarts from the first measurements.

        Args:
            batch: the number of plants B.
        """
        self._k = 0
        self._f_prev = np.zeros(batch)
        self.trace = []

    def __call__(self, e: np.ndarray, info: Mapping[str, np.ndarray]) -> np.ndarray:
        """The force float[B] [N] for the measured error e float[B] [m] and the step's info."""
        a_a, a_b = self._areas
        y = np.asarray(info["y_meas"], dtype=float)
        f = a_a * np.asarray(info["p_a_meas"]) - a_b * np.asarray(info["p_b_meas"])
        k = min(self._k, self._vd.size - 1)
        if self._k == 0:
            z = self.filter.start(y, f)
        else:
            # the model's Coulomb friction at the predicted velocity is a known input, so d̂
            # carries only what that model misses (Stribeck, stiction, load)
            v_prior = self.filter.z[:, 1]
            z = self.filter.update(y, self._f_prev - self._coulomb * np.tanh(v_prior / self._eps))
        self._f_prev = f
        self._k += 1
        if self.keep:
            self.trace.append(z.copy())
        y_d = np.asarray(e, dtype=float) + y
        out = self.kp * (y_d - z[:, 0]) + self.kd[k] * (self._vd[k] - z[:, 1])
        friction = z[:, 2] + self._coulomb * np.tanh(z[:, 1] / self._eps)  # the estimate's
        out = out + self.compensation * (friction - self._d_ff[k])
        if self._a_d > 0:
            # the first sample starts the filter at the law's force (no step from zero)
            self._u = out if k == 0 else self._a_d * self._u + (1.0 - self._a_d) * out
            out = self._u
        return np.clip(out, -self.f_max, self.f_max)


def observer_loop(
    task: Rig | TrialConfig,
    model: IdentifiedPlant,
    *,
    wn: float,
    zeta: float,
    wf: float,
    tau_f: float,
    friction_eps: float,
    dead_band_width: float,
    q_d: float,
    compensation: float,
    friction_model: bool = False,
    reversal_zeta: float = 0.0,
    reversal_speed: float = 0.02,
    reversal_window: float = 0.0,
    reversal_q_d: float = 0.0,
    reversal_q_window: float = 0.08,
    demand_tau: float = 0.0,
    predict: bool = False,
    adapt: bool = False,
    adapt_rule: str = "delay",
    schedule: Callable[[np.ndarray], np.ndarray] | None = None,
) -> tuple[Callable[[int], ObserverPD], Callable[[int], ForceActuator]]:
    """(outer, inner) factories of the observer loop for B plants.

    Args:
        task: the trial (its reference, dt, the datasheet).
        model: the identified plant.
        wn: outer position-loop bandwidth ω_n [rad/s].
        zeta: outer position-loop damping ζ [-].
        wf: inner force-loop bandwidth ω_f [rad/s].
        tau_f: time constant of the inner loop's filter on the measured force [s].
        friction_eps: velocity scale ε of the friction feedforward's tanh [m/s].
        dead_band_width: command scale w of the dead-band inverse [command].
        q_d: the disturbance's random-walk intensity [N/√s].
        compensation: the share α of the estimated friction residual compensated [-].
        friction_model: the filter's model includes the identified Coulomb friction.
        reversal_zeta: damping Δζ [-] added where the reference is slow (:class:`ObserverPD`).
        reversal_speed: the reference speed v_r [m/s] of that bump (:class:`ObserverPD`).
        reversal_window: the bump's window T_w [s] around each reversal (:class:`ObserverPD`;
            0: none).
        reversal_q_d: if > 0, the filter's disturbance intensity at the reversals [N/√s]:
            q_d[k] = q_d + (this − q_d) g(t_k), with g the window of width
            ``reversal_q_window`` around each reversal (:func:`reversal_gate`), a time-varying
            filter (:func:`~agents.controllers.estimator.scheduled_gains`), so d̂ follows the
            friction's flip at the reversals fast and stays quiet elsewhere; 0: the
            steady-state filter at q_d throughout.
        reversal_q_window: that window's width T_w [s], > 0.
        demand_tau: the low-pass on the outer law's force [s] (:class:`ObserverPD`; 0: none).
        predict: the inner loop's force filter predicts from the previous command.
        adapt: scale ω_n and ω_f to the identified valve lag (:func:`adapted_bandwidths`).
        adapt_rule: :func:`adapted_bandwidths`'s ``rule`` (:data:`ADAPT_RULES`).
        schedule: the inner loop's flow gain over the stroke (None: the identified one).

    Returns:
        (``outer(B)`` the :class:`ObserverPD`, ``inner(B)`` the
        :class:`~agents.controllers.force_loop.ForceActuator`).
    """
    design = observer_design(task, model, q_d)
    gains = None
    if reversal_q_d < 0 or not np.isfinite(reversal_q_d):
        raise ValueError(f"reversal_q_d must be ≥ 0 N/√s, got {reversal_q_d!r}")
    if reversal_q_d > 0:
        if not reversal_q_window > 0 or not np.isfinite(reversal_q_window):
            raise ValueError(f"reversal_q_window must be > 0 s, got {reversal_q_window!r}")
        gate = reversal_gate(task.reference_array, task.dt, reversal_q_window)
        gains = scheduled_gains(design, q_d + (reversal_q_d - q_d) * gate[1:])
    if adapt:
        wn, wf = adapted_bandwidths(model, task.dt, wn=wn, wf=wf, tau_f=tau_f, rule=adapt_rule)

    def outer(b: int) -> ObserverPD:
        return ObserverPD(
            task,
            model,
            design,
            wn=wn,
            zeta=zeta,
            compensation=compensation,
            friction_eps=friction_eps,
            friction_model=friction_model,
            reversal_zeta=reversal_zeta,
            reversal_speed=reversal_speed,
            reversal_window=reversal_window,
            gains=gains,
            demand_tau=demand_tau,
        )

    inner = actuator_factory(
        task,
        model,
        wf=wf,
        tau_f=tau_f,
        friction_eps=friction_eps,
        dead_band_width=dead_band_width,
        predict=predict,
        schedule=schedule,
    )
    return outer, inner
