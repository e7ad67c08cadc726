"""The built-in feedback loops: one recipe each, from a task and a configuration to a tuned loop.

* ``zn-pid``: the Ziegler-Nichols PID (eq.(3)).
* ``grid-pid``: the best PID of a gain grid, one trial per point on the task itself.
* ``fuzzy-pd``: the paper's fuzzy PD (rules eq.(24), ZN-normalized), with the ZN-PID as its
  start-up law for trial 1 (paper Remark 4).
* ``force-pd``: the force loop, a position PD in newtons over a pressure-force loop with the
  model identified from env runs (:mod:`agents.controllers.identify`).
* ``observer-pd``: the same inner loop and model, the outer PD on a Kalman filter's estimate
  (:mod:`agents.controllers.observer_loop`).

Every recipe meets the task through its :class:`~agents.core.rig.Rig` (``ctx.rig``): the
trial, the datasheet and counted envs that report what the sensors measure. The
Ziegler-Nichols tuning several loops share is memoized per process by (task, ZN settings,
seed), and so is the force loop's identified model: both are deterministic, so every row and
every worker that needs them gets the same result; each row's rig is still charged their env
steps (:meth:`~agents.core.rig.Rig.memoized`).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from agents.controllers.configs import (
    ForceInnerConfig,
    ForceLoopConfig,
    FuzzyPDConfig,
    GridPIDConfig,
    ObserverLoopConfig,
    ZNConfig,
)
from agents.controllers.force_loop import closed_loop_response, force_loop
from agents.controllers.fuzzy_pd import (
    PAPER_CHROMOSOME,
    FuzzyFeedback,
    fuzzy_for_plant,
    fuzzy_loop,
)
from agents.controllers.identify import (
    FlowSchedule,
    IdentifiedPlant,
    identify,
    identify_flow_schedule,
)
from agents.controllers.observer_loop import adapted_bandwidths, observer_loop
from agents.controllers.pid import PID, ZNResult, grid_search_pid, ziegler_nichols
from agents.core.agent import run_trials
from agents.core.diagnosis import command_above_high
from agents.core.registry import Context, Loop
from agents.core.rig import Rig, as_rig
from agents.ilc.law import FixedFeedforward
from pneumatic_gym.config import TrialConfig

__all__ = [
    "build_force_loop",
    "build_observer_loop",
    "clear_caches",
    "force_model_for",
    "force_pd",
    "fuzzy_pd",
    "grid_pid",
    "observer_pd",
    "zn_for",
    "zn_info",
    "zn_pid",
]

_ZN_CACHE: dict[tuple[Any, ...], tuple[ZNResult, int]] = {}
_MODEL_CACHE: dict[tuple[Any, ...], tuple[IdentifiedPlant, int]] = {}
_SCHEDULE_CACHE: dict[tuple[Any, ...], tuple[FlowSchedule, int]] = {}
_HF_CACHE: dict[tuple[Any, ...], tuple[float, int]] = {}


def clear_caches() -> None:
    """Forget the memoized ZN tunings, identified models, flow schedules and loop-alone trials
    (a test counting env steps)."""
    _ZN_CACHE.clear()
    _MODEL_CACHE.clear()
    _SCHEDULE_CACHE.clear()
    _HF_CACHE.clear()


def zn_for(rig: Rig | TrialConfig, config: ZNConfig, seed: int) -> ZNResult:
    """The Ziegler-Nichols tuning of ``rig`` with ``config``'s scan and ``seed`` (memoized;
    the rig is charged the scan's steps when another rig ran it).

    Args:
        rig: the rig (or trial configuration) to tune on.
        config: the ZN scan's settings.
        seed: the tuning seed.

    Returns:
        The :class:`~agents.controllers.pid.ZNResult` (its ``env_steps`` are the scan's).
    """
    return as_rig(rig).memoized(
        _ZN_CACHE,
        ("zn", config.zn_key(), int(seed)),
        lambda r: ziegler_nichols(r, seed=seed, **config.zn_kwargs()),
        "Ziegler-Nichols scan",
    )


def zn_info(zn: ZNResult) -> dict[str, float]:
    """The ZN gains as JSON-able data (K_P [1/m], K_I [1/(m s)], K_D [s/m], K_u [1/m], T_u [s]).

    Args:
        zn: a Ziegler-Nichols result.

    Returns:
        ``{"kp", "ki", "kd", "K_u", "T_u"}``.
    """
    return {"kp": zn.kp, "ki": zn.ki, "kd": zn.kd, "K_u": zn.K_u, "T_u": zn.T_u}


def zn_pid(ctx: Context, cfg: ZNConfig) -> Loop:
    """``zn-pid``: the ZN-tuned PID (its scan counted).

    Args:
        ctx: the build context.
        cfg: the ZN scan's settings.

    Returns:
        The loop.
    """
    zn = zn_for(ctx.rig, cfg, ctx.seed)
    dt = ctx.rig.dt
    return Loop(
        "zn-pid",
        feedback=lambda b: PID(zn.kp, zn.ki, zn.kd, dt=dt),
        alone=zn.agent,
        env_steps=None,
        info=zn_info(zn),
        tuned={"zn": zn},
    )


def grid_pid(ctx: Context, cfg: GridPIDConfig) -> Loop:
    """``grid-pid``: the best PID of a gain grid, one trial per point (counted).

    Args:
        ctx: the build context.
        cfg: the grid's settings.

    Returns:
        The loop.
    """
    g = grid_search_pid(ctx.rig, kp=cfg.grid_kp, ki=cfg.grid_ki, kd=cfg.grid_kd, seed=ctx.seed)
    dt = ctx.rig.dt
    return Loop(
        "grid-pid",
        feedback=lambda b: PID(g.kp, g.ki, g.kd, dt=dt),
        alone=g.agent,
        env_steps=None,
        info={"kp": g.kp, "ki": g.ki, "kd": g.kd, "grid_points": len(g.table)},
        tuned={"grid": g},
    )


def fuzzy_pd(ctx: Context, cfg: FuzzyPDConfig) -> Loop:
    """``fuzzy-pd``: the paper's rules eq.(24), normalized by the ZN gains (scan counted), the
    ZN-PID as the start-up law of trial 1.

    Args:
        ctx: the build context.
        cfg: the loop's settings (its ZN scan).

    Returns:
        The loop.
    """
    task = ctx.rig
    zn = zn_for(task, cfg, ctx.seed)
    fz = fuzzy_for_plant(zn, dt=task.dt)

    def alone() -> FixedFeedforward:
        agent = FixedFeedforward(FuzzyFeedback(fz), np.zeros((1, task.n_steps)))
        agent.name = "fuzzy PD"
        return agent

    return Loop(
        "fuzzy-pd",
        label="fuzzy PD",
        feedback=fuzzy_loop(zn, PAPER_CHROMOSOME, task.dt),
        alone=alone,
        env_steps=None,
        first_trial=lambda: PID(zn.kp, zn.ki, zn.kd, dt=task.dt),
        info={"e_max": fz.e_max, "de_max": fz.de_max} | zn_info(zn),
        tuned={"zn": zn},
    )


def force_model_for(
    rig: Rig | TrialConfig, config: ForceInnerConfig, seed: int
) -> tuple[IdentifiedPlant, int]:
    """The identified plant of ``rig`` (memoized like :func:`zn_for`; ``force-pd`` and
    ``observer-pd`` share it).

    Args:
        rig: the rig (or trial configuration) to identify on.
        config: the loop's settings (its ZN scan drives the mechanics experiment).
        seed: the tuning seed.

    Returns:
        (the model, env steps of the ZN scan and the identification).
    """
    rig = as_rig(rig)
    zn = zn_for(rig, config, seed)
    model = rig.memoized(
        _MODEL_CACHE,
        ("model", config.zn_key(), int(seed)),
        lambda r: identify(r, lambda b: PID(zn.kp, zn.ki, zn.kd, dt=r.dt), seed=seed),
        "identification experiments",
    )
    return model, zn.env_steps + model.env_steps


def _newton_loop(
    name: str,
    label: str,
    task: Rig,
    outer: Any,
    inner: Any,
    info: dict[str, Any],
    model: IdentifiedPlant,
    gains: tuple[float, float, float],
) -> Loop:
    """A model-based loop whose learned profile is a force [N]: ``outer(B)`` and ``inner(B)``
    the feedback law and the force loop, the profile bounded by the supply's largest force;
    ``gains`` (ω_n [rad/s], ζ, ω_f [rad/s]) give its modelled response
    (:func:`agents.controllers.force_loop.closed_loop_response`)."""
    wn, zeta, wf = gains

    def response(taps: int) -> np.ndarray:
        return closed_loop_response(model, wn=wn, zeta=zeta, wf=wf, dt=task.dt, taps=taps)

    f_max = task.datasheet.force_max

    def alone() -> FixedFeedforward:
        agent = FixedFeedforward(
            outer(1), np.zeros((1, task.n_steps)), actuator=inner(1), u_max=f_max
        )
        agent.name = label
        return agent

    return Loop(
        name,
        label=label,
        feedback=outer,
        alone=alone,
        env_steps=None,
        actuator=inner,
        u_max=f_max,
        unit="N",
        info=info,
        tuned={"model": model},
        response=response,
    )


def build_force_loop(rig: Rig | TrialConfig, cfg: ForceLoopConfig, seed: int) -> Loop:
    """The force loop of ``rig``: its model identified from env runs, then the outer PD and
    the inner force loop (:func:`agents.controllers.force_loop.force_loop`).

    Args:
        rig: the rig (or trial configuration) to tune on.
        cfg: the force loop's settings.
        seed: the tuning seed.

    Returns:
        The :class:`~agents.core.registry.Loop` (profile unit: newtons).
    """
    task = as_rig(rig)
    model, _ = force_model_for(task, cfg, seed)
    kw = cfg.loop_kwargs()
    info: dict[str, Any] = {"model": model.to_dict(), "loop": dict(kw), "model_based": True}
    if cfg.force_adapt:
        wn, wf = adapted_bandwidths(
            model, task.dt, wn=kw["wn"], wf=kw["wf"], tau_f=kw["tau_f"], rule=cfg.force_adapt_rule
        )
        if wn / kw["wn"] < cfg.force_adapt_below:  # outside the dead zone
            kw["wn"], kw["wf"] = wn, wf
        info["bandwidths"] = {"wn": kw["wn"], "wf": kw["wf"]}
    if cfg.force_hf_target > 0:
        wn0, wf0 = kw["wn"], kw["wf"]
        gains = (kw["wn"], kw["zeta"], kw["wf"])
        hf = _memoized_alone_hf(
            task,
            ("hf", cfg.zn_key(), tuple(sorted(kw.items())), int(seed)),
            lambda: _newton_loop(
                "force-pd", "force loop", task, *force_loop(task, model, **kw), info, model, gains
            ),
            seed,
            "loop-alone trial (command above 50 Hz)",
        )
        if hf > cfg.force_hf_target:
            scale = float(np.sqrt(cfg.force_hf_target / hf))
            kw["wn"], kw["wf"] = wn0 * scale, wf0 * scale
        info["bandwidths_measured"] = {"wn": wn0, "wf": wf0}  # the trial's (after the lag's)
        info["bandwidths"] = {"wn": kw["wn"], "wf": kw["wf"]}
        info["loop_alone_hf"] = hf
    outer, inner = force_loop(task, model, **kw)
    return _newton_loop(
        "force-pd", "force loop", task, outer, inner, info, model, (kw["wn"], kw["zeta"], kw["wf"])
    )


def _memoized_alone_hf(
    task: Rig, key: tuple, build: Callable[[], Loop], seed: int, what: str
) -> float:
    """The command's RMS above 50 Hz [-] of one trial of the loop ``build`` gives, alone (no
    learned profile: :attr:`~agents.core.registry.Loop.alone`), on ``task``'s rig (counted),
    with the tuning seed; memoized under ``key``, so the loop is built only when the trial
    runs. The command is what the controller sent, so this reads no truth."""

    def trial(rig: Rig) -> float:
        env = rig.env()
        try:
            rec = run_trials(env, build().alone(), 1, seed=seed, keep="last").records[-1]
        finally:
            env.close()
        return command_above_high(np.asarray(rec.u), rig.dt)

    return task.memoized(_HF_CACHE, key, trial, what)


def force_pd(ctx: Context, cfg: ForceLoopConfig) -> Loop:
    """``force-pd``: :func:`build_force_loop` on the context's task and seed.

    Args:
        ctx: the build context.
        cfg: the force loop's settings.

    Returns:
        The loop.
    """
    return build_force_loop(ctx.rig, cfg, ctx.seed)


def build_observer_loop(rig: Rig | TrialConfig, cfg: ObserverLoopConfig, seed: int) -> Loop:
    """The observer loop of ``rig``: the force loop's identified model, a Kalman filter on it,
    the outer PD on the estimate and the inner force loop
    (:func:`agents.controllers.observer_loop.observer_loop`).

    Args:
        rig: the rig (or trial configuration) to tune on.
        cfg: the observer loop's settings.
        seed: the tuning seed.

    Returns:
        The :class:`~agents.core.registry.Loop` (profile unit: newtons).
    """
    task = as_rig(rig)
    model, _ = force_model_for(task, cfg, seed)
    kw = cfg.loop_kwargs()
    schedule = None
    if cfg.observer_schedule:
        schedule = task.memoized(
            _SCHEDULE_CACHE,
            ("schedule", cfg.zn_key(), int(seed)),
            lambda r: identify_flow_schedule(r, model, seed=seed),
            "flow-gain schedule experiment",
        )
    wn, wf = kw["wn"], kw["wf"]
    if kw["adapt"]:
        wn, wf = adapted_bandwidths(
            model, task.dt, wn=wn, wf=wf, tau_f=kw["tau_f"], rule=kw["adapt_rule"]
        )
    info: dict[str, Any] = {
        "model": model.to_dict(),
        "loop": kw,
        "bandwidths": {"wn": wn, "wf": wf},
        "dead_volume_m3": None if schedule is None else schedule.dead_volume,
        "model_based": True,
    }
    gains = (wn, kw["zeta"], wf)
    if cfg.observer_fast_q_d > 0:
        # the faster filter where the valve and the command allow it: at the design's
        # bandwidths only, and only if one trial of the loop alone with it (counted) keeps the
        # command under the target; the command is what the controller sent (no truth read)
        hf = None
        if wn >= kw["wn"] and wf >= kw["wf"]:
            fast = dict(kw, q_d=cfg.observer_fast_q_d)
            hf = _memoized_alone_hf(
                task,
                ("observer-hf", cfg.zn_key(), tuple(sorted(fast.items())), int(seed)),
                lambda: _newton_loop(
                    "observer-pd",
                    "observer loop",
                    task,
                    *observer_loop(task, model, **fast, schedule=schedule),
                    info,
                    model,
                    gains,
                ),
                seed,
                "loop-alone trial with the faster filter (command above 50 Hz)",
            )
            if hf <= cfg.observer_hf_target:
                kw["q_d"] = cfg.observer_fast_q_d
        info["fast_filter"] = {"loop_alone_hf": hf, "q_d": kw["q_d"]}
    outer, inner = observer_loop(task, model, **kw, schedule=schedule)
    return _newton_loop("observer-pd", "observer loop", task, outer, inner, info, model, gains)


def observer_pd(ctx: Context, cfg: ObserverLoopConfig) -> Loop:
    """``observer-pd``: :func:`build_observer_loop` on the context's task and seed.

    Args:
        ctx: the build context.
        cfg: the observer loop's settings.

    Returns:
        The loop.
    """
    return build_observer_loop(ctx.rig, cfg, ctx.seed)
