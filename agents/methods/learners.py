"""The built-in methods: one recipe each, from a context and a configuration to a tuned agent.

The learners (P-/Q-ILC, NOILC, WILC eq.(5), TF-WILC), the residual policy and the oracle run on
any registered loop (:class:`agents.core.registry.Loop`): they learn the loop's profile in the
loop's units and pass its actuator on. ``wilc-ga`` (its GA tunes the fuzzy rules and the
learner together) and ``ppo`` (no loop) are methods of their own.
"""

from __future__ import annotations

import copy
import importlib.util
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from agents.analysis.configs import OracleConfig
from agents.analysis.frequency import analyze
from agents.analysis.oracle import check_task, oracle_feedforward
from agents.controllers.fuzzy_pd import PAPER_CHROMOSOME
from agents.controllers.pid import ZNResult
from agents.core.agent import Feedback, rollout
from agents.core.registry import Built, Context, Loop, config_part
from agents.core.registry import get as get_row
from agents.core.rig import Rig
from agents.ilc.configs import (
    ILCConfig,
    NOILCConfig,
    QILCConfig,
    TFWILCConfig,
    WILCConfig,
    WILCGAConfig,
    WStarConfig,
)
from agents.ilc.ga import tune_fuzzy_pd_ga
from agents.ilc.law import FixedFeedforward, ilc_agent, tune_ilc
from agents.ilc.noilc import NOILCAgent, identify_response
from agents.ilc.wavelet import lowpass
from agents.ilc.wilc import TFWILCAgent, WaveletILCAgent, WILCSpec
from agents.methods.loops import zn_for
from agents.rl.configs import PPOConfig, PPOLagrangianConfig, RLIOConfig, SACConfig, TD3Config
from agents.rl.safety import Lagrangian
from pneumatic_gym.config import TrialConfig

__all__ = [
    "check_ilc",
    "check_noilc",
    "check_oracle",
    "check_plain_rl",
    "check_rl",
    "check_tf",
    "check_wavelet",
    "ilc_builder",
    "noilc",
    "oracle",
    "p_ilc",
    "ppo",
    "ppo_lagrangian",
    "ppo_residual",
    "q_ilc",
    "repeatable",
    "sac",
    "sac_residual",
    "td3",
    "td3_residual",
    "warn_if_not_contracting",
    "wilc",
    "wilc_ga",
]


def _first_trial(cfg: Any, loop: Loop) -> Feedback | None:
    """The trial-1 law: the loop's start-up law if asked (``first_trial="pid"``) and it has one,
    else None (the loop's own law)."""
    if getattr(cfg, "first_trial", "loop") == "pid" and loop.first_trial is not None:
        return loop.first_trial()
    return None


def _actuator(loop: Loop, b: int) -> Any:
    return None if loop.actuator is None else loop.actuator(b)


def _nyquist(task: TrialConfig, name: str, values: Any) -> None:
    if max(np.atleast_1d(values)) >= 0.5 / task.dt:
        raise ValueError(
            f"{name} must be below the Nyquist frequency {0.5 / task.dt:g} Hz of dt = {task.dt:g} s"
        )


def _below_trial(task: TrialConfig, name: str, values: Any) -> None:
    if max(np.atleast_1d(values)) >= task.n_steps:
        raise ValueError(f"{name} must be below the trial's {task.n_steps} samples")


def repeatable(task: TrialConfig) -> bool:
    """The task is the same plant and load every trial (the oracle applies to such tasks).

    Args:
        task: the trial configuration.

    Returns:
        No per-trial randomization and no disturbance.
    """
    return not (task.randomize or task.disturbance.enabled)


# ---- checks -----------------------------------------------------------------------------------
def check_wavelet(task: TrialConfig, cfg: WStarConfig) -> None:
    """Refuse W* settings that do not fit the task's trial length.

    Args:
        task: the trial configuration.
        cfg: the W* settings.
    """
    try:
        lowpass(np.zeros(task.n_steps), wavelet=cfg.wavelet, level=cfg.level, mode=cfg.mode)
    except ValueError as exc:
        raise ValueError(
            f"W* settings do not fit the task's {task.n_steps} samples: {exc}"
        ) from None


def check_tf(task: TrialConfig, cfg: TFWILCConfig) -> None:
    """:func:`check_wavelet`, and J ≤ L for the time-frequency W*.

    Args:
        task: the trial configuration.
        cfg: the TF-WILC settings.
    """
    check_wavelet(task, cfg)
    if cfg.tf_detail_from > cfg.level:
        raise ValueError(
            f"tf_detail_from = {cfg.tf_detail_from} must not exceed level = {cfg.level}"
        )


def check_ilc(task: TrialConfig, cfg: ILCConfig) -> None:
    """Leads shorter than the trial, Q-filter cut-offs below Nyquist.

    Args:
        task: the trial configuration.
        cfg: the ILC grid's settings.
    """
    _below_trial(task, "ilc_leads", cfg.ilc_leads)
    if isinstance(cfg, QILCConfig):
        _nyquist(task, "ilc_cutoffs", cfg.ilc_cutoffs)


def check_noilc(task: TrialConfig, cfg: NOILCConfig) -> None:
    """Model taps shorter than the trial, the Q-filter cut-off below Nyquist.

    Args:
        task: the trial configuration.
        cfg: the NOILC settings.
    """
    _below_trial(task, "noilc_taps", cfg.noilc_taps)
    _nyquist(task, "noilc_cutoff", cfg.noilc_cutoff)


def check_oracle(task: TrialConfig, cfg: OracleConfig) -> None:
    """A repeatable task and a knot spacing shorter than the trial.

    Args:
        task: the trial configuration.
        cfg: the oracle's settings.
    """
    check_task(task.truth if isinstance(task, Rig) else task)
    _below_trial(task, "oracle_spacing", cfg.oracle_spacing)


def check_rl(task: TrialConfig, cfg: RLIOConfig) -> None:
    """The rl extra is installed and the policy IO's horizons fit the trial.

    Args:
        task: the trial configuration.
        cfg: the RL method's settings.
    """
    if importlib.util.find_spec("stable_baselines3") is None:
        raise ValueError("the RL methods need the rl extra: pip install torch==2.13.0 -e '.[rl]'")
    cfg.check(task)


def check_plain_rl(task: TrialConfig, cfg: RLIOConfig) -> None:
    """:func:`check_rl`, and no residual-only setting that would change nothing: a plain policy
    has no base for ``rl_base_ilc`` to freeze an ILC into.

    Args:
        task: the trial configuration.
        cfg: the RL method's settings.

    Raises:
        ValueError: the rl extra is missing, a horizon does not fit, or ``rl_base_ilc`` is set.
    """
    check_rl(task, cfg)
    if cfg.rl_base_ilc != "none":
        raise ValueError(
            f"rl_base_ilc={cfg.rl_base_ilc!r} is for residual rows (e.g. ppo-residual@force-pd): "
            "a plain policy has no base"
        )


# ---- learners on a loop -----------------------------------------------------------------------
def ilc_builder(kind: str) -> Any:
    """The recipe of a P-ILC (``kind="p"``) or Q-ILC (``"q"``) on a loop: grid-tuned by
    :func:`agents.ilc.law.tune_ilc` on the task (counted), then built at the best point.

    Args:
        kind: ``"p"`` or ``"q"``.

    Returns:
        ``build(ctx, config, loop) -> Built``.
    """

    def build(ctx: Context, cfg: ILCConfig, loop: Loop) -> Built:
        task = ctx.rig
        q = isinstance(cfg, QILCConfig)
        order = cfg.ilc_order if q else 2
        r = tune_ilc(
            kind,
            loop.feedback,
            task,
            gammas=cfg.ilc_gammas,
            cutoffs=cfg.ilc_cutoffs if q else (0.0,),
            leads=cfg.ilc_leads,
            order=order,
            trials=cfg.tune_trials,
            first_trial=_first_trial(cfg, loop),
            seed=ctx.seed,
            actuator_factory=loop.actuator,
            u_max=loop.u_max,
            select=cfg.ilc_select_trials,
        )
        b = r["best"]
        agent = ilc_agent(
            kind,
            loop.feedback(1),
            gamma=b["gamma"],
            lead=int(b["lead"]),
            cutoff=b["cutoff"],
            dt=task.dt,
            order=order,
            first_trial=_first_trial(cfg, loop),
            actuator=_actuator(loop, 1),
            u_max=loop.u_max,
        )
        info = {"hyperparameters": b, "grid_points": len(r["table"])}
        return Built(agent, None, info, {"grid": r})

    build.__name__ = f"{kind}_ilc"
    build.__qualname__ = f"{kind}_ilc"  # pickled by reference: the module's p_ilc / q_ilc
    build.__doc__ = f"""``{kind}-ilc`` on a loop (see :func:`ilc_builder`).

    Args:
        ctx: the build context.
        cfg: its settings.
        loop: the loop it runs on.

    Returns:
        The built agent.
    """
    return build


#: ``p-ilc``: P-type ILC on a loop, grid-tuned; ``q-ilc``: Q-filtered ILC (:func:`ilc_builder`)
p_ilc = ilc_builder("p")
q_ilc = ilc_builder("q")


def noilc(ctx: Context, cfg: NOILCConfig, loop: Loop) -> Built:
    """``noilc``: norm-optimal ILC with the loop's impulse response identified from two trials
    (counted), its weight r grid-tuned over ``tune_trials`` trials (counted).

    A loop that has a model of itself (``loop.response``: the force and observer loops) checks
    the identification on it (``noilc_model="checked"``): an identified static gain outside
    [0.5, 2]× the model's (of the wrong sign, or near zero, when stick-slip dominates the
    identification trials) is replaced by the loop's modelled response. ``"loop"`` uses that
    model without identifying (no identification trials), ``"identified"`` the identification
    unchecked; ``info["model_source"]`` says which was used.

    Args:
        ctx: the build context.
        cfg: its settings.
        loop: the loop it runs on (its model and profile in the loop's units, through its
            inner loop if it has one).

    Returns:
        The built agent.

    Raises:
        ValueError: ``noilc_probe`` above the loop's bound (before any env run).
    """

    task, seed = ctx.rig, ctx.seed
    h_model = model_gain = None
    if loop.response is not None:
        h_model = np.asarray(loop.response(cfg.noilc_taps), dtype=float)
        model_gain = float(h_model.sum())
    if cfg.noilc_model == "loop":
        if h_model is None:  # the registry refuses this row before any work; a direct call
            raise ValueError(f"noilc_model='loop' needs a loop with a model; {loop.name} has none")
        h, id_steps, dc_gain, source = h_model, 0, None, "loop model"
    else:
        h, id_steps = identify_response(
            task, loop.feedback(2), taps=cfg.noilc_taps, probe=cfg.noilc_probe,
            hold=cfg.noilc_hold, seed=seed, actuator=_actuator(loop, 2), u_max=loop.u_max,
        )  # fmt: skip
        dc_gain, source = float(h.sum()), "identified"
        # the loop knows its model: check the identified one on it
        checked = cfg.noilc_model == "checked" and model_gain is not None
        if checked and not 0.5 <= dc_gain / model_gain <= 2.0:  # type: ignore[operator]
            h, source = h_model, "loop model"  # stick-slip spoiled the identification
    weights = np.array(cfg.noilc_weights, dtype=float)
    first = _first_trial(cfg, loop)
    common = {"cutoff": cfg.noilc_cutoff, "dt": task.dt, "decay": cfg.noilc_decay,
              "decay_on": cfg.noilc_decay_on, "u_max": loop.u_max}  # fmt: skip
    grid = NOILCAgent(
        loop.feedback(weights.size),
        h=h,
        weight=weights,
        first_trial=first,
        actuator=_actuator(loop, weights.size),
        **common,
    )
    hist = rollout(task, grid, cfg.tune_trials, batch=weights.size, seed=seed)
    best = int(np.argmin(hist.rms_meas[-1]))  # what the position sensor reports
    agent = NOILCAgent(
        loop.feedback(1),
        h=h,
        weight=float(weights[best]),
        first_trial=_first_trial(cfg, loop),
        actuator=_actuator(loop, 1),
        **common,
    )
    agent.share_model(grid)
    table = [
        {"weight": float(w), "rms_meas_final": float(r)}
        for w, r in zip(weights, hist.rms_meas[-1], strict=True)
    ]
    info = {
        "weight": float(weights[best]),
        "sigma": agent.sigma,
        "dc_gain": dc_gain,  # the identified static gain [m per unit] (None: not identified)
        "loop_model_dc_gain": model_gain,  # the loop's own model's, or None
        "model_source": source,
        "taps": int(h.size),
        "identification_steps": id_steps,
        "grid": table,
    }
    return Built(agent, None, info, {"h": h})


def wilc(ctx: Context, cfg: WILCConfig, loop: Loop) -> Built:
    """``wilc`` (eq.(5) with the paper's W*) and ``wilc-tf`` (the time-frequency W*) on a loop:
    one recipe, the law picked by the configuration. Nothing is tuned: the budget is the loop's.

    Args:
        ctx: the build context.
        cfg: a :class:`~agents.ilc.configs.WILCConfig` or
            :class:`~agents.ilc.configs.TFWILCConfig`.
        loop: the loop it runs on.

    Returns:
        The built agent.
    """
    task = ctx.rig
    zn = loop.tuned.get("zn")
    if loop.name == "fuzzy-pd" and not isinstance(cfg, TFWILCConfig) and zn is not None:
        # the paper's controller on its own loop: the WILCAgent of eq.(4)-(6), whose rules
        # describe() records and agents.ilc.checkpoint saves
        spec = WILCSpec.from_zn(zn, dt=task.dt, **cfg.wilc_kwargs())
        paper = spec.agent(PAPER_CHROMOSOME)
        paper.zn = zn
        return Built(paper, None, dict(paper.describe()), {"spec": spec})
    law = cfg.wstar_kwargs()
    first = _first_trial(cfg, loop)
    common = {"actuator": _actuator(loop, 1), "u_max": loop.u_max, "first_trial": first, **law}
    info: dict[str, Any] = law | {"first_trial": "pid" if first is not None else "loop"}
    if isinstance(cfg, TFWILCConfig):
        extra = {"detail_from": cfg.tf_detail_from, "alpha_decay": cfg.tf_alpha_decay}
        agent: WaveletILCAgent = TFWILCAgent(loop.feedback(1), **extra, **common)
        agent.name = f"TF-WILC + {loop.label}"
        info |= extra
    else:
        agent = WaveletILCAgent(loop.feedback(1), **common)
        agent.name = f"WILC + {loop.label}"
    return Built(agent, None, info)


def oracle(ctx: Context, cfg: OracleConfig, loop: Loop) -> Built:
    """``oracle``: the model-access oracle feedforward of a loop (a local optimum found with
    the noise-free plant; an upper bound of that loop's floor, not a learner).

    Args:
        ctx: the build context.
        cfg: its settings.
        loop: the loop it runs on.

    Returns:
        The built agent (a fixed feedforward on the loop).
    """
    res = oracle_feedforward(
        ctx.rig.truth,  # model access: the row says so in every table
        loop.feedback,
        spacing=cfg.oracle_spacing,
        delta=cfg.oracle_delta,
        max_iter=cfg.oracle_iterations,
        tol=cfg.oracle_tol,
        progress=print if ctx.progress else None,
        actuator=loop.actuator,
    )
    agent = FixedFeedforward(
        loop.feedback(1), res.u_ff[None], actuator=_actuator(loop, 1), u_max=loop.u_max
    )
    agent.name = "oracle"
    info = {
        "noise_free_rms_m": res.rms_m,
        "iterations": len(res.history) - 1,
        "history": res.history,
        "stopped": res.stopped,
        "basis": int(res.coefficients.size),
        "search_wall_s": res.wall_s,
    }
    ctx.rig.charge(res.env_steps, "noise-free runs of the true plant (model access)")
    return Built(agent, None, info, {"oracle": res})


def _train(ctx: Context, cfg: Any, base: Any, cost: Any = None) -> Built:
    """Train the RL method of ``cfg`` (a :class:`PPOConfig`, :class:`SACConfig` or
    :class:`TD3Config`) on the rig, its budget, curve and design-time search in ``info``."""
    tb = None if ctx.log_dir is None else str(Path(ctx.log_dir) / "tensorboard")
    if isinstance(cfg, (SACConfig, TD3Config)):
        from agents.rl.sb3 import train_off_policy

        key = cfg._prefix
        res = train_off_policy(
            key.upper(), cfg, total_steps=None, seed=ctx.seed, task=ctx.rig, tasks=None,
            base=base, tensorboard_log=tb, progress=ctx.progress, on_eval=None,
        )  # fmt: skip
        search = getattr(cfg, f"{key}_search_steps")
    else:
        from agents.rl.ppo import train_ppo

        res = train_ppo(
            ctx.rig,
            cfg,
            seed=ctx.seed,
            base=base,
            tensorboard_log=tb,
            progress=ctx.progress,
            cost=cost,
        )
        search, key = cfg.ppo_search_steps, "ppo"
    info = {
        "curve": res.curve,
        "hyperparameters": res.hyperparameters,
        "train_wall_s": res.wall_time,
        "train_steps_per_s": res.env_steps / res.wall_time,
        "search_steps": search,
        "eval_steps": res.eval_steps,
    }
    # the design-time search that chose the hyperparameters is shown beside the row's budget,
    # not in it: the rule docs/ledger.md states for every method
    return Built(res.agent, None, info, {key: res})


def ppo(ctx: Context, cfg: PPOConfig) -> Built:
    """``ppo``: stable-baselines3 PPO on the env (the rl extra); its training and evaluation
    trials are counted, its design-time search is recorded beside (``info["search_steps"]``).

    Args:
        ctx: the build context.
        cfg: its settings.

    Returns:
        The built agent.
    """
    return _train(ctx, cfg, None)


def ppo_lagrangian(ctx: Context, cfg: PPOLagrangianConfig) -> Built:
    """``ppo-lagrangian``: PPO whose reward is penalized by λ times the constraint cost measured
    from the sensors against the datasheet's ratings; λ fixed by default, or by dual ascent
    with ``ppo_cost_lr`` > 0 (:mod:`agents.rl.safety`); ``info["lagrangian"]`` holds λ and the
    mean cost of the trials that ended after every update.

    Args:
        ctx: the build context.
        cfg: its settings.

    Returns:
        The built agent.
    """
    cost = Lagrangian(cfg.ppo_cost_penalty, cfg.ppo_cost_lr, cfg.ppo_cost_budget)
    built = _train(ctx, cfg, None, cost)
    built.agent.name = "PPO-Lagrangian"
    built.info["lagrangian"] = [list(h) for h in cost.history]
    return built


def ppo_residual(ctx: Context, cfg: PPOConfig, loop: Loop) -> Built:
    """``ppo-residual``: PPO whose action is added to the loop's command (the loop alone is its
    base; its env steps are counted by the registry, and shown as ``base_steps``).

    Args:
        ctx: the build context.
        cfg: its settings.
        loop: the loop under the policy.

    Returns:
        The built agent.
    """
    return _residual(ctx, cfg, loop, "PPO")


def sac(ctx: Context, cfg: SACConfig) -> Built:
    """``sac``: stable-baselines3 SAC on the env (the rl extra), counted as ``ppo`` is.

    Args:
        ctx: the build context.
        cfg: its settings.

    Returns:
        The built agent.
    """
    built = _train(ctx, cfg, None)
    built.agent.name = "SAC"
    return built


def sac_residual(ctx: Context, cfg: SACConfig, loop: Loop) -> Built:
    """``sac-residual``: SAC whose action is added to the loop's command, counted as
    ``ppo-residual`` is.

    Args:
        ctx: the build context.
        cfg: its settings.
        loop: the loop under the policy.

    Returns:
        The built agent.
    """
    return _residual(ctx, cfg, loop, "SAC")


def td3(ctx: Context, cfg: TD3Config) -> Built:
    """``td3``: stable-baselines3 TD3 on the env (the rl extra), counted as ``ppo`` is.

    Args:
        ctx: the build context.
        cfg: its settings.

    Returns:
        The built agent.
    """
    built = _train(ctx, cfg, None)
    built.agent.name = "TD3"
    return built


def td3_residual(ctx: Context, cfg: TD3Config, loop: Loop) -> Built:
    """``td3-residual``: TD3 whose action is added to the loop's command, counted as
    ``ppo-residual`` is.

    Args:
        ctx: the build context.
        cfg: its settings.
        loop: the loop under the policy.

    Returns:
        The built agent.
    """
    return _residual(ctx, cfg, loop, "TD3")


class _AnyBatch:
    """A loop's feedback law or inner loop (``make(B)``: for B plants) for whatever batch each
    trial has: remade when the batch changes. A residual's base runs the training's plants
    together and then the evaluation's one, and some laws (the fuzzy PD's per-plant rules) are
    built for a fixed number of plants.

    Args:
        make: ``make(B)`` the law (or inner loop) for B plants.
    """

    def __init__(self, make: Any) -> None:
        self._make, self._batch = make, 1
        self._law = make(1)
        #: a law that reads the step's measurements is called with them (MeasuringFeedback)
        self.reads_info = bool(getattr(self._law, "reads_info", False))

    def reset(self, batch: int) -> None:
        """Clear the law's memory before a trial of ``batch`` plants, remaking it for a new
        batch size.

        Args:
            batch: the number of plants B.
        """
        if batch != self._batch:
            self._law, self._batch = self._make(batch), batch
        self._law.reset(batch)

    def __call__(self, *args: Any) -> Any:
        return self._law(*args)


def _frozen_ilc_base(ctx: Context, cfg: Any, loop: Loop) -> tuple[FixedFeedforward, dict]:
    """The loop plus the feedforward its ILC ``cfg.rl_base_ilc`` learns in
    ``cfg.rl_base_ilc_trials`` trials from trial 1, then frozen; the ILC's tuning and trials
    are run on the row's rig (counted) with its defaults on this loop."""
    row = get_row(f"{cfg.rl_base_ilc}@{loop.name}")
    assert row.method is not None
    before = ctx.rig.env_steps
    built = row.method.build(ctx, config_part(row.config(), row.method.config_cls), loop)
    n = int(cfg.rl_base_ilc_trials)
    hist = rollout(ctx.rig, built.agent, n, batch=1, seed=ctx.seed)
    u_l = np.asarray(built.agent.u_l, dtype=float)[0]  # the profile after its n trials
    base = FixedFeedforward(
        _AnyBatch(loop.feedback),
        u_l,
        actuator=None if loop.actuator is None else _AnyBatch(loop.actuator),
        u_max=loop.u_max,
    )
    base.name = f"{loop.label} + frozen {cfg.rl_base_ilc}"
    info = {
        "base_ilc": cfg.rl_base_ilc,
        "base_ilc_trials": n,
        "base_ilc_info": built.info,
        "base_ilc_rms_meas_m": [float(x) for x in hist.rms_meas[:, 0]],
        "base_ilc_steps": ctx.rig.env_steps - before,
    }
    return base, info


def _residual(ctx: Context, cfg: Any, loop: Loop, algo: str) -> Built:
    base, frozen = loop.alone(), {}
    if cfg.rl_base_ilc != "none":
        base, frozen = _frozen_ilc_base(ctx, cfg, loop)
    built = _train(ctx, cfg, lambda: copy.deepcopy(base))
    built.agent.name = f"residual {algo} + {base.name}"
    built.info |= {"base": loop.name, "base_info": loop.info, "base_steps": loop.env_steps}
    built.info |= frozen
    return built


# ---- wilc-ga: the GA tunes the fuzzy rules with the learner on them ----------------------------
def warn_if_not_contracting(task: TrialConfig, cfg: WStarConfig, zn: ZNResult) -> str | None:
    """Warn (and return the message) when ``cfg.level`` is shallower than the safe level of
    :func:`agents.analysis.frequency.analyze` for ``cfg.alpha`` on the task's plant linearized
    with the ZN-normalized paper loop. Only a warning: the nonlinear plant may still converge.

    A design tool for a user who holds a plant model: it linearizes ``task``'s plant, which a
    method's rig does not give, so no recipe calls it.

    Args:
        task: the trial configuration.
        cfg: the W* settings.
        zn: the loop's Ziegler-Nichols tuning.

    Returns:
        The warning's text, or None when the level is safe.
    """

    row = analyze(task, alpha=cfg.alpha, dt=task.dt, zn=zn, sample_times=(task.dt,))["levels"][
        task.dt
    ]
    safe = row.get("safe_level")
    if safe is not None and cfg.level >= safe:
        return None
    where = (
        f"level = {cfg.level} is shallower than {safe}, the shallowest level at which"
        if safe is not None
        else f"no level this trial allows (level = {cfg.level} asked) is one at which"
    )
    msg = (
        f"{where} the linearized loop's learning contracts with alpha = {cfg.alpha:g} "
        f"(agents.analysis.frequency: learning bandwidth {row['f_c']:.1f} Hz); the nonlinear "
        "plant may still converge"
    )
    warnings.warn(msg, UserWarning, stacklevel=3)
    return msg


def wilc_ga(ctx: Context, cfg: WILCGAConfig) -> Built:
    """``wilc-ga``: WILC on the fuzzy PD whose rules the GA tunes (eq.(22)-(23)) with the
    learner running on them; the ZN scan and every GA trial are counted.

    Args:
        ctx: the build context.
        cfg: its settings.

    Returns:
        The built agent.
    """
    task, seed = ctx.rig, ctx.seed
    zn = zn_for(task, cfg, seed)
    ga = tune_fuzzy_pd_ga(
        task,
        generations=cfg.ga_generations,
        population=cfg.ga_population,
        k_trials=cfg.ga_trials,
        seed=seed,
        zn=zn,
        progress=ctx.progress,
        executor=ctx.executor,
        **cfg.wilc_kwargs(),
    )
    agent = ga.agent()
    agent.zn = zn
    info = dict(agent.describe()) | {
        "ga_fitness_m": ga.fitness,
        "ga_history": ga.history,
        "ga_best_origin": list(ga.best_origin),
    }
    return Built(agent, None, info, {"zn": zn, "ga": ga})
