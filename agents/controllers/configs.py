"""The settings of the feedback loops: the Ziegler-Nichols scan, the PID grid, the fuzzy PD and
the force loop. One frozen, validated group per loop (:mod:`agents.core.settings`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from agents.core.settings import MethodConfig, setting

__all__ = [
    "ForceInnerConfig",
    "ForceLoopConfig",
    "FuzzyPDConfig",
    "GridPIDConfig",
    "ObserverLoopConfig",
    "ZNConfig",
    "ZNPIDConfig",
]


@dataclass(frozen=True)
class ZNConfig(MethodConfig):
    """The Ziegler-Nichols scan (eq.(3)) that tunes the trial-1 PID and the fuzzy normalization.

    Attributes:
        zn_k_min: lowest gain of the ZN P-control scan [1/m], > 0, below ``zn_k_max``.
        zn_k_max: highest gain of the ZN scan [1/m], > 0.
        zn_gains: gains of the ZN scan's geometric grid, in [4, 1000].
        zn_step: reference step of the ZN scan [m], in (0, 0.1].
        zn_duration: length of each ZN scan run [s], in (0.5, 60].

    Raises:
        ValueError: a setting outside its range, or ``zn_k_min`` ≥ ``zn_k_max``.
    """

    zn_k_min: float = setting(
        1.0, "lowest gain of the ZN P-control scan", unit="1/m", low=0.0, low_open=True
    )
    zn_k_max: float = setting(
        3000.0, "highest gain of the ZN scan", unit="1/m", low=0.0, low_open=True
    )
    zn_gains: int = setting(24, "gains of the ZN scan's geometric grid", low=4, high=1000)
    zn_step: float = setting(
        0.01, "reference step of the ZN scan", unit="m", low=0.0, low_open=True, high=0.1
    )
    zn_duration: float = setting(
        3.0, "length of each ZN scan run", unit="s", low=0.5, low_open=True, high=60.0
    )

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.zn_k_min >= self.zn_k_max:
            raise ValueError(
                f"{type(self).__name__}.zn_k_min = {self.zn_k_min} must be below zn_k_max = "
                f"{self.zn_k_max}"
            )

    def zn_kwargs(self) -> dict[str, Any]:
        """Keyword arguments of :func:`agents.controllers.pid.ziegler_nichols`."""
        return {
            "k_range": (self.zn_k_min, self.zn_k_max),
            "n_gains": self.zn_gains,
            "step": self.zn_step,
            "duration": self.zn_duration,
        }

    def zn_key(self) -> tuple[float, ...]:
        """What makes two ZN tunings of one task and seed equal."""
        return (self.zn_k_min, self.zn_k_max, self.zn_gains, self.zn_step, self.zn_duration)


@dataclass(frozen=True)
class ZNPIDConfig(ZNConfig):
    """``zn-pid``: the Ziegler-Nichols PID (eq.(3)) alone; learns nothing."""


@dataclass(frozen=True)
class GridPIDConfig(MethodConfig):
    """``grid-pid``: the best PID of a gain grid, one trial per point on the task itself.

    Attributes:
        grid_kp: proportional gains of the PID grid [1/m], each ≥ 0.
        grid_ki: integral gains of the PID grid [1/(m s)], each ≥ 0.
        grid_kd: derivative gains of the PID grid [s/m], each ≥ 0.
    """

    grid_kp: tuple[float, ...] = setting(
        (10.0, 20.0, 40.0, 80.0), "proportional gains of the PID grid", unit="1/m", low=0.0
    )
    grid_ki: tuple[float, ...] = setting(
        (500.0, 1000.0, 2000.0, 4000.0), "integral gains of the PID grid", unit="1/(m s)", low=0.0
    )
    grid_kd: tuple[float, ...] = setting(
        (0.75, 1.5, 3.0, 6.0), "derivative gains of the PID grid", unit="s/m", low=0.0
    )


@dataclass(frozen=True)
class FuzzyPDConfig(ZNConfig):
    """``fuzzy-pd``: the paper's fuzzy PD (Table 1's rules, the chromosome eq.(24),
    ZN-normalized) alone; learns nothing.
    The feedback law under every fuzzy-PD learner, and the residual RL's default base."""


@dataclass(frozen=True)
class ForceInnerConfig(ZNConfig):
    """The inner force loop's settings (:class:`~agents.controllers.force_loop.ForceActuator`),
    shared by every loop built on it (``force-pd``, ``observer-pd``); its model is identified
    from env runs (:mod:`agents.controllers.identify`; the mechanics run uses the ZN-PID).

    Attributes:
        force_wf: inner force-loop bandwidth ω_f [rad/s], > 0.
        force_tau_f: time constant of the filter on the measured pressure force [s], in
            [0, 0.1].
        force_friction_eps: velocity scale of the friction feedforward's tanh [m/s], in (0, 1].
        force_dead_band_width: command scale below which the dead-band inverse fades out
            [command], in (0, 1].
        force_predict: the force filter predicts each sample from the previous command and
            the identified flow gain (then filters only what the prediction missed).

    The ``zn_*`` settings are :class:`ZNConfig`'s (the ZN-PID of the mechanics run).
    """

    force_wf: float = setting(
        350.0, "inner force-loop bandwidth ω_f", unit="rad/s", low=0.0, low_open=True
    )
    force_tau_f: float = setting(
        1.0e-3, "filter on the measured pressure force", unit="s", low=0.0, high=0.1
    )
    force_friction_eps: float = setting(
        5.0e-3,
        "velocity scale of the friction feedforward's tanh",
        unit="m/s",
        low=0.0,
        low_open=True,
        high=1.0,
    )

    force_dead_band_width: float = setting(
        0.03,
        "command scale below which the dead-band inverse fades out",
        low=0.0,
        low_open=True,
        high=1.0,
    )

    force_predict: bool = setting(
        False, "the force filter predicts from the previous command (identified flow gain)"
    )

    def inner_kwargs(self) -> dict[str, Any]:
        """The inner loop's keyword arguments (of :func:`~agents.controllers.force_loop.force_loop`
        and :func:`~agents.controllers.observer_loop.observer_loop`)."""
        return {
            "predict": self.force_predict,
            "dead_band_width": self.force_dead_band_width,
            "wf": self.force_wf,
            "tau_f": self.force_tau_f,
            "friction_eps": self.force_friction_eps,
        }


@dataclass(frozen=True)
class ForceLoopConfig(ForceInnerConfig):
    """``force-pd``: the force loop alone (:mod:`agents.controllers.force_loop`), model-based. The
    defaults were chosen on dev tasks (docs/precision.md): the derivative filter and the
    dead-band inverse's width on the repeatable dev tasks (what cut the chatter most without
    losing tracking), then ω_n, ω_f on the default task: the lowest loop-alone RMS among the
    pairs whose command stays at most 0.045 RMS above 50 Hz (a margin under 0.05 for what the
    learned profile adds).

    Attributes:
        force_wn: outer position-loop bandwidth ω_n [rad/s], > 0.
        force_zeta: outer position-loop damping ζ [-], in (0, 5].
        force_tau_v: time constant of the outer loop's derivative filter [s], in [0, 0.1].
        force_adapt: scale ω_n and ω_f to the valve lag identified from the rig
            (:func:`agents.controllers.observer_loop.adapted_bandwidths`). On by default,
            with the ``"phase"`` rule and a dead zone at 0.7: chosen on the dev task
            ``valve-lag-8ms`` by a rule set before the run (docs/observer.md). On every other
            suite task the identified lag leaves a scale of 0.89 or more, inside the dead
            zone, so the loop keeps its design there.
        force_adapt_below: with ``force_adapt``, scale only when the lag's scale is below this,
            in (0, 1] (1: whenever the lag is longer than the reference). A dead zone: below
            1 it leaves a valve near the design's as designed, where the identified lag
            spreads from seed to seed (0.89-1 over the suite's fast-valve tasks).
        force_adapt_rule: how ``force_adapt`` scales: ``"delay"`` (the valve lag as a pure
            delay, as the observer loop does) or ``"phase"`` (the inner loop's phase margin
            kept with the valve as a first-order lag); see
            :func:`agents.controllers.observer_loop.adapted_bandwidths`.
        force_hf_target: with a value > 0, one trial of the loop alone on the rig (counted,
            after the valve-lag adaptation) measures its command's RMS above 50 Hz; above
            this, both bandwidths are scaled by √(target / measured), the command's noise
            being about proportional to ω_n ω_f. 0 (the default): no such trial.

    The inner loop's settings are :class:`ForceInnerConfig`'s.
    """

    force_wn: float = setting(
        90.0, "outer position-loop bandwidth ω_n", unit="rad/s", low=0.0, low_open=True
    )
    force_zeta: float = setting(
        0.8, "outer position-loop damping ζ", low=0.0, low_open=True, high=5.0
    )
    force_tau_v: float = setting(
        6.0e-3, "outer loop's derivative filter", unit="s", low=0.0, high=0.1
    )
    force_adapt: bool = setting(True, "scale both bandwidths to the identified valve lag")
    force_adapt_below: float = setting(
        0.7,
        "with force_adapt, scale only when the lag's scale is below this (1: always)",
        low=0.0,
        low_open=True,
        high=1.0,
    )
    force_adapt_rule: str = setting(
        "phase",
        "how force_adapt scales: the valve lag as a pure delay, or the inner loop's phase "
        "margin kept with the valve as a first-order lag",
        choices=("delay", "phase"),
    )
    force_hf_target: float = setting(
        0.0,
        "the loop alone's command RMS above 50 Hz on a measured trial above which both "
        "bandwidths scale down (0: no trial)",
        low=0.0,
        high=1.0,
    )

    def loop_kwargs(self) -> dict[str, Any]:
        """Keyword arguments of :func:`agents.controllers.force_loop.force_loop`."""
        return {
            "predict": self.force_predict,
            "dead_band_width": self.force_dead_band_width,
            "wn": self.force_wn,
            "zeta": self.force_zeta,
            "wf": self.force_wf,
            "tau_v": self.force_tau_v,
            "tau_f": self.force_tau_f,
            "friction_eps": self.force_friction_eps,
        }


@dataclass(frozen=True)
class ObserverLoopConfig(ForceInnerConfig):
    """``observer-pd``: the force loop's inner loop under an outer PD on a Kalman filter's
    estimate (:mod:`agents.controllers.observer_loop`), model-based like ``force-pd`` (the same
    identified model). Defaults chosen on the default (dev) task (docs/precision.md).

    Attributes:
        observer_wn: outer position-loop bandwidth ω_n [rad/s], > 0.
        observer_zeta: outer position-loop damping ζ [-], in (0, 5].
        observer_q_d: intensity of the filter's disturbance random walk [N/√s], > 0.
        observer_compensation: share α of the estimated friction residual compensated [-], in
            [0, 1].
        observer_friction_model: the filter's model includes the identified Coulomb friction
            at its velocity estimate (d̂ then carries only what that model misses).
        observer_reversal_zeta: damping Δζ [-] added where the reference is slow, ≥ 0 (0:
            none): ζ + Δζ exp(−(ẏ_d / v_r)²) at every sample, to damp the seals' Stribeck
            region around each reversal. An option checked on the default task and the dev
            suite (docs/observer.md).
        observer_reversal_speed: the reference speed v_r [m/s] of that bump, > 0.
        observer_reversal_window: if > 0, the bump is gated to a window of this width T_w [s]
            around each reversal of the reference, max_r exp(−((t − t_r) / T_w)²); 0: no gate.
        observer_reversal_q_d: if > 0, the filter's disturbance intensity at the reversals
            [N/√s], a time-varying filter whose q_d moves to this within a window around each
            reversal; 0: none (the steady-state filter).
        observer_reversal_q_window: that window's width T_w [s], > 0.
        observer_demand_tau: if > 0, the time constant [s] of a first-order low-pass on the
            outer law's force (its feedback part), to keep the estimate's noise from the
            valve, in [0, 0.1]; 0: none. NOILC's loop model leaves the lag out.
        observer_fast_q_d: if > 0, a faster filter's intensity [N/√s]: the loop uses it in place
            of ``observer_q_d`` where its bandwidths are the design's (the valve-lag adaptation
            scaled nothing) and one trial of the loop alone with it on the rig (counted) keeps
            the command's RMS above 50 Hz at most ``observer_hf_target``; 0: none.
        observer_hf_target: that trial's largest command RMS above 50 Hz [-], in (0, 1].
        observer_adapt: scale both bandwidths to the identified valve lag
            (:func:`~agents.controllers.observer_loop.adapted_bandwidths`).
        observer_adapt_rule: how ``observer_adapt`` scales, ``"delay"`` (the default, the
            valve lag as a pure delay) or ``"phase"`` (the inner loop's phase margin kept with
            the valve as a first-order lag, the force loop's default rule); no dead zone.
            ``"phase"`` is an option checked on the dev task ``valve-lag-8ms`` only
            (docs/observer.md).
        observer_schedule: schedule the inner loop's flow gain on the chamber volumes over the
            stroke (:func:`~agents.controllers.identify.identify_flow_schedule`: one more
            valve experiment, counted).

    The inner loop's settings are :class:`ForceInnerConfig`'s, with two defaults of its own:
    the force filter predicts from the command (``force_predict``) over 2 ms (``force_tau_f``),
    which halved the command's chatter above 50 Hz on the default task at the same
    non-repeatable error (docs/observer.md).
    """

    force_tau_f: float = setting(
        2.0e-3, "filter on the measured pressure force", unit="s", low=0.0, high=0.1
    )
    force_predict: bool = setting(
        True, "the force filter predicts from the previous command (identified flow gain)"
    )
    observer_wn: float = setting(
        60.0, "outer position-loop bandwidth ω_n", unit="rad/s", low=0.0, low_open=True
    )
    observer_zeta: float = setting(
        0.8, "outer position-loop damping ζ", low=0.0, low_open=True, high=5.0
    )
    observer_q_d: float = setting(
        10.0, "the filter's disturbance random walk", unit="N/√s", low=0.0, low_open=True
    )
    observer_compensation: float = setting(
        0.0, "share of the estimated friction residual compensated", low=0.0, high=1.0
    )

    observer_friction_model: bool = setting(
        False, "the filter's model includes the identified Coulomb friction"
    )
    observer_reversal_zeta: float = setting(
        0.0, "damping Δζ added where the reference is slow (the reversals)", low=0.0, high=5.0
    )
    observer_reversal_speed: float = setting(
        0.02,
        "the reference speed v_r of the reversal damping's bump",
        unit="m/s",
        low=0.0,
        low_open=True,
    )
    observer_reversal_window: float = setting(
        0.0, "the reversal damping's window around each reversal (0: none)", unit="s", low=0.0
    )
    observer_reversal_q_d: float = setting(
        0.0,
        "the filter's disturbance intensity at the reversals (0: none)",
        unit="N/√s",
        low=0.0,
    )
    observer_reversal_q_window: float = setting(
        0.08,
        "the window around each reversal where the filter's intensity moves",
        unit="s",
        low=0.0,
        low_open=True,
    )
    observer_demand_tau: float = setting(
        0.0, "low-pass on the outer law's force (0: none)", unit="s", low=0.0, high=0.1
    )
    observer_fast_q_d: float = setting(
        0.0,
        "a faster filter's intensity, used where the valve and the command allow it (0: none)",
        unit="N/√s",
        low=0.0,
    )
    observer_hf_target: float = setting(
        0.045,
        "with observer_fast_q_d: the loop alone's largest command RMS above 50 Hz with it",
        low=0.0,
        low_open=True,
        high=1.0,
    )
    observer_adapt: bool = setting(True, "scale both bandwidths to the identified valve lag")
    observer_adapt_rule: str = setting(
        "delay",
        "how observer_adapt scales: the valve lag as a pure delay, or the inner loop's phase "
        "margin kept with the valve as a first-order lag",
        choices=("delay", "phase"),
    )
    observer_schedule: bool = setting(
        True, "schedule the flow gain on the chamber volumes over the stroke"
    )

    def loop_kwargs(self) -> dict[str, Any]:
        """Keyword arguments of :func:`agents.controllers.observer_loop.observer_loop`."""
        return self.inner_kwargs() | {
            "friction_model": self.observer_friction_model,
            "adapt": self.observer_adapt,
            "adapt_rule": self.observer_adapt_rule,
            "wn": self.observer_wn,
            "zeta": self.observer_zeta,
            "q_d": self.observer_q_d,
            "compensation": self.observer_compensation,
            "reversal_zeta": self.observer_reversal_zeta,
            "reversal_speed": self.observer_reversal_speed,
            "reversal_window": self.observer_reversal_window,
            "reversal_q_d": self.observer_reversal_q_d,
            "reversal_q_window": self.observer_reversal_q_window,
            "demand_tau": self.observer_demand_tau,
        }
