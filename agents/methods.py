"""The method registry: one named recipe per method, from a task and a config to a tuned agent.

    from agents import methods
    recipe = methods.get("wilc-ga")
    built = recipe.build(task, recipe.config(alpha=0.6), seed=0)   # task: a TrialConfig
    built.agent, built.tuning_steps, built.info

A :class:`Recipe` pairs a frozen configuration class (:mod:`agents.configs`) with the one
function that tunes (counting every env step) and builds the agent; the benchmark, the paper
figures, the robustness benchmark and a user's script all build agents here, so a method is
tuned and run the same way everywhere. :meth:`Recipe.check` refuses settings that cannot work on
a task (a W* level deeper than the trial allows, a Q-filter cut-off above Nyquist, a missing
extra) before any work starts.

The Ziegler-Nichols tuning that several methods share is memoized per process by (task, ZN
settings, seed): it is deterministic, so every method and every worker that needs it gets the
same result; each method still counts its env steps in its own tuning budget.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from agents.base import EpisodicAgent
from agents.configs import (
    ForceLoopConfig,
    FuzzyPDConfig,
    GridPIDConfig,
    ILCConfig,
    MethodConfig,
    NOILCConfig,
    OracleConfig,
    PILCConfig,
    PPOConfig,
    PPOResidualConfig,
    QILCConfig,
    QILCForceConfig,
    TFWILCConfig,
    WILCConfig,
    WILCForceConfig,
    WILCGAConfig,
    WStarConfig,
    ZNConfig,
    ZNPIDConfig,
)
from agents.pid import ZNResult
from pneumatic_gym.config import TrialConfig

__all__ = ["Built", "Recipe", "get", "names", "zn_for"]


@dataclass
class Built:
    """What a recipe returns.

    Attributes:
        agent: the tuned agent, its learning state fresh (trial 1 next).
        tuning_steps: env steps of every tuning run (ZN scans, grids, GA, PPO training).
        info: JSON-able tuned values (gains, hyperparameters, fitness, curves).
        tuned: the tuning results themselves (e.g. ``"zn"`` a ZNResult, ``"ga"`` a
            FuzzyGAResult) for scripts that plot them.
    """

    agent: EpisodicAgent
    tuning_steps: int
    info: dict[str, Any] = field(default_factory=dict)
    tuned: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Recipe:
    """One method: its name, configuration class and builder."""

    name: str
    summary: str
    config_cls: type[MethodConfig]
    learns: bool
    _build: Callable[..., Built] = field(repr=False)
    _check: Callable[[TrialConfig, Any], None] | None = field(default=None, repr=False)
    #: run by ``pneumatic-servo bench`` without ``--methods`` (the oracle is not: minutes, and
    #: it uses model access)
    default: bool = True
    #: the tasks the method applies to (None: all); the benchmark skips the others
    _applies: Callable[[TrialConfig], bool] | None = field(default=None, repr=False)

    def applies(self, task: TrialConfig) -> bool:
        """Whether the method can run on ``task`` at all (the oracle: repeatable tasks only)."""
        return self._applies is None or self._applies(task)

    def config(self, **changes: Any) -> Any:
        """The method's configuration: the defaults with ``changes`` (validated)."""
        return self.config_cls(**changes)

    def check(self, task: TrialConfig, config: MethodConfig | None = None) -> None:
        """Raise ValueError if ``config`` cannot run on ``task`` (no work is done)."""
        cfg = self._config(config)
        if self._check is not None:
            self._check(task, cfg)

    def build(
        self,
        task: TrialConfig | None = None,
        config: MethodConfig | None = None,
        *,
        seed: int = 0,
        progress: bool = False,
        executor: Any = None,
        log_dir: str | None = None,
    ) -> Built:
        """Tune on ``task`` (default: the default task) with tuning seed ``seed`` and return
        the agent with its tuning budget. ``executor`` spreads a GA's population over workers;
        ``log_dir`` receives training logs (PPO's TensorBoard logs, when installed)."""
        task = TrialConfig() if task is None else task
        cfg = self._config(config)
        self.check(task, cfg)
        return self._build(
            task, cfg, seed=seed, progress=progress, executor=executor, log_dir=log_dir
        )

    def _config(self, config: MethodConfig | None) -> Any:
        if config is None:
            return self.config_cls()
        if not isinstance(config, self.config_cls):
            raise ValueError(
                f"method {self.name!r} takes a {self.config_cls.__name__}, "
                f"got {type(config).__name__}"
            )
        return config


# ---- shared pieces ----------------------------------------------------------------------------
_ZN_CACHE: dict[tuple[Any, ...], ZNResult] = {}


def zn_for(task: TrialConfig, config: ZNConfig, seed: int) -> ZNResult:
    """The Ziegler-Nichols tuning of ``task`` with ``config``'s scan and ``seed`` (memoized)."""
    from agents.pid import ziegler_nichols

    key = (task.fingerprint(), config.zn_key(), int(seed))
    if key not in _ZN_CACHE:
        _ZN_CACHE[key] = ziegler_nichols(task, seed=seed, **config.zn_kwargs())
    return _ZN_CACHE[key]


def _zn_info(zn: ZNResult) -> dict[str, float]:
    return {"kp": zn.kp, "ki": zn.ki, "kd": zn.kd, "K_u": zn.K_u, "T_u": zn.T_u}


def _check_wavelet(task: TrialConfig, cfg: WStarConfig) -> None:
    from agents.wavelet import lowpass

    try:
        lowpass(np.zeros(task.n_steps), wavelet=cfg.wavelet, level=cfg.level, mode=cfg.mode)
    except ValueError as exc:
        raise ValueError(
            f"W* settings do not fit the task's {task.n_steps} samples: {exc}"
        ) from None


def _check_ilc(task: TrialConfig, cfg: ILCConfig) -> None:
    if max(cfg.ilc_leads) >= task.n_steps:
        raise ValueError(f"ilc_leads must be below the trial's {task.n_steps} samples")
    if isinstance(cfg, QILCConfig) and max(cfg.ilc_cutoffs) >= 0.5 / task.dt:
        raise ValueError(
            f"ilc_cutoffs must be below the Nyquist frequency {0.5 / task.dt:g} Hz of dt = "
            f"{task.dt:g} s"
        )


def _check_ppo(task: TrialConfig, cfg: PPOConfig) -> None:
    import importlib.util

    if importlib.util.find_spec("stable_baselines3") is None:
        raise ValueError("the PPO methods need the rl extra: pip install torch==2.13.0 -e '.[rl]'")
    cfg.check(task)


# ---- builders ---------------------------------------------------------------------------------
def _zn_pid(task: TrialConfig, cfg: ZNPIDConfig, *, seed: int, **_: Any) -> Built:
    zn = zn_for(task, cfg, seed)
    return Built(zn.agent(), zn.env_steps, _zn_info(zn), {"zn": zn})


def _grid_pid(task: TrialConfig, cfg: GridPIDConfig, *, seed: int, **_: Any) -> Built:
    from agents.pid import grid_search_pid

    g = grid_search_pid(task, kp=cfg.grid_kp, ki=cfg.grid_ki, kd=cfg.grid_kd, seed=seed)
    info = {"kp": g.kp, "ki": g.ki, "kd": g.kd, "grid_points": len(g.table)}
    return Built(g.agent(), g.env_steps, info, {"grid": g})


def _ilc(kind: str) -> Callable[..., Built]:
    def build(task: TrialConfig, cfg: ILCConfig, *, seed: int, **_: Any) -> Built:
        from agents.fuzzy_pd import PAPER_CHROMOSOME
        from agents.ilc import ilc_agent, tune_ilc
        from agents.pid import PID
        from agents.wilc import FuzzyFeedback, fuzzy_for_plant, fuzzy_loop

        zn = zn_for(task, cfg, seed)
        fz = fuzzy_for_plant(zn, dt=task.dt)
        loop = fuzzy_loop(zn, PAPER_CHROMOSOME, task.dt)

        def first() -> PID:
            return PID(zn.kp, zn.ki, zn.kd, dt=task.dt)

        q = isinstance(cfg, QILCConfig)
        r = tune_ilc(
            kind,
            loop,
            task,
            gammas=cfg.ilc_gammas,
            cutoffs=cfg.ilc_cutoffs if q else (0.0,),
            leads=cfg.ilc_leads,
            order=cfg.ilc_order if q else 2,
            trials=cfg.tune_trials,
            first_trial=first(),
            seed=seed,
        )
        b = r["best"]
        agent = ilc_agent(
            kind,
            FuzzyFeedback(fz),
            gamma=b["gamma"],
            lead=int(b["lead"]),
            cutoff=b["cutoff"],
            dt=task.dt,
            order=cfg.ilc_order if q else 2,
            first_trial=first(),
        )
        info = {"hyperparameters": b, "grid_points": len(r["table"])}
        return Built(agent, zn.env_steps + r["env_steps"], info, {"zn": zn, "grid": r})

    return build


def _check_noilc(task: TrialConfig, cfg: NOILCConfig) -> None:
    if cfg.noilc_taps >= task.n_steps:
        raise ValueError(f"noilc_taps must be below the trial's {task.n_steps} samples")
    if cfg.noilc_cutoff >= 0.5 / task.dt:
        raise ValueError(f"noilc_cutoff must be below the Nyquist frequency {0.5 / task.dt:g} Hz")


def _noilc(task: TrialConfig, cfg: NOILCConfig, *, seed: int, **_: Any) -> Built:
    from agents.base import run_trials
    from agents.fuzzy_pd import PAPER_CHROMOSOME
    from agents.noilc import NOILCAgent, identify
    from agents.wilc import FuzzyFeedback, fuzzy_for_plant, fuzzy_loop
    from pneumatic_gym import PneumaticServoVectorEnv

    zn = zn_for(task, cfg, seed)
    fz = fuzzy_for_plant(zn, dt=task.dt)
    loop = fuzzy_loop(zn, PAPER_CHROMOSOME, task.dt)

    h, id_steps = identify(
        task, loop(2), taps=cfg.noilc_taps, probe=cfg.noilc_probe, hold=cfg.noilc_hold, seed=seed
    )
    weights = np.array(cfg.noilc_weights, dtype=float)
    grid = NOILCAgent(loop(weights.size), h=h, weight=weights, cutoff=cfg.noilc_cutoff, dt=task.dt)
    venv = PneumaticServoVectorEnv(weights.size, config=task)
    hist = run_trials(venv, grid, cfg.tune_trials, seed=seed, keep="none")
    venv.close()
    best = int(np.argmin(hist.rms_true[-1]))
    agent = NOILCAgent(
        FuzzyFeedback(fz), h=h, weight=float(weights[best]), cutoff=cfg.noilc_cutoff, dt=task.dt
    )
    agent._gt, agent._gtg = grid._gt, grid._gtg  # the same model: reuse its lifted matrices
    table = [
        {"weight": float(w), "rms_final": float(r)}
        for w, r in zip(weights, hist.rms_true[-1], strict=True)
    ]
    info = {
        "weight": float(weights[best]),
        "sigma": agent.sigma,
        "taps": int(h.size),
        "identification_steps": id_steps,
        "grid": table,
    }
    steps = zn.env_steps + id_steps + hist.env_steps
    return Built(agent, steps, info, {"zn": zn, "h": h})


def _check_oracle(task: TrialConfig, cfg: OracleConfig) -> None:
    from agents.oracle import check_task

    check_task(task)
    if cfg.oracle_spacing >= task.n_steps:
        raise ValueError(f"oracle_spacing must be below the trial's {task.n_steps} samples")


def _oracle(task: TrialConfig, cfg: OracleConfig, *, seed: int, progress: bool, **_: Any) -> Built:
    from agents.fuzzy_pd import PAPER_CHROMOSOME
    from agents.ilc import FixedFeedforward
    from agents.oracle import oracle_feedforward
    from agents.wilc import fuzzy_loop

    zn = zn_for(task, cfg, seed)
    loop = fuzzy_loop(zn, PAPER_CHROMOSOME, task.dt)
    res = oracle_feedforward(
        task,
        loop,
        spacing=cfg.oracle_spacing,
        delta=cfg.oracle_delta,
        max_iter=cfg.oracle_iterations,
        tol=cfg.oracle_tol,
        progress=print if progress else None,
    )
    agent = FixedFeedforward(loop(1), res.u_ff[None])
    agent.name = "oracle"
    info = {
        "noise_free_rms_m": res.rms_m,
        "iterations": len(res.history) - 1,
        "history": res.history,
        "stopped": res.stopped,
        "basis": int(res.coefficients.size),
        "search_wall_s": res.wall_s,
    }
    return Built(agent, zn.env_steps + res.env_steps, info, {"zn": zn, "oracle": res})


# ---- the force loop (model-based: its model is identified from env runs) ----------------------
_MODEL_CACHE: dict[tuple[Any, ...], Any] = {}


def force_model_for(task: TrialConfig, config: ForceLoopConfig, seed: int) -> tuple[Any, int]:
    """(the identified plant of ``task``, env steps incl. the ZN scan whose PID drives the
    mechanics experiment), memoized like :func:`zn_for`."""
    from agents.identify import identify
    from agents.pid import PID

    zn = zn_for(task, config, seed)
    key = (task.fingerprint(), config.zn_key(), int(seed))
    if key not in _MODEL_CACHE:
        _MODEL_CACHE[key] = identify(
            task, lambda b: PID(zn.kp, zn.ki, zn.kd, dt=task.dt), seed=seed
        )
    model = _MODEL_CACHE[key]
    return model, zn.env_steps + model.env_steps


def _force_parts(task: TrialConfig, cfg: ForceLoopConfig, seed: int) -> tuple[Any, ...]:
    from agents.force_loop import force_loop

    model, steps = force_model_for(task, cfg, seed)
    outer, inner = force_loop(task, model, **cfg.loop_kwargs())
    c, g = task.params.cylinder, task.params.gas
    f_max = c.A_a * (g.P_s - g.P_atm)
    info = {"model": model.to_dict(), "loop": cfg.loop_kwargs(), "model_based": True}
    return model, steps, outer, inner, f_max, info


def _force_pd(task: TrialConfig, cfg: ForceLoopConfig, *, seed: int, **_: Any) -> Built:
    from agents.ilc import FixedFeedforward

    model, steps, outer, inner, f_max, info = _force_parts(task, cfg, seed)
    agent = FixedFeedforward(outer(1), np.zeros((1, task.n_steps)), actuator=inner(1), u_max=f_max)
    agent.name = "force loop"
    return Built(agent, steps, info, {"model": model})


def _q_ilc_force(task: TrialConfig, cfg: QILCForceConfig, *, seed: int, **_: Any) -> Built:
    from agents.ilc import ilc_agent, tune_ilc

    model, steps, outer, inner, f_max, info = _force_parts(task, cfg, seed)
    r = tune_ilc(
        "q",
        outer,
        task,
        gammas=cfg.force_gammas,
        cutoffs=cfg.force_cutoffs,
        leads=cfg.force_leads,
        order=cfg.ilc_order,
        trials=cfg.tune_trials,
        seed=seed,
        actuator_factory=inner,
        u_max=f_max,
    )
    b = r["best"]
    agent = ilc_agent(
        "q",
        outer(1),
        gamma=b["gamma"],
        lead=int(b["lead"]),
        cutoff=b["cutoff"],
        dt=task.dt,
        order=cfg.ilc_order,
        actuator=inner(1),
        u_max=f_max,
    )
    info |= {"hyperparameters": b, "grid_points": len(r["table"])}
    return Built(agent, steps + r["env_steps"], info, {"model": model, "grid": r})


def _wilc_force(task: TrialConfig, cfg: WILCForceConfig | TFWILCConfig, **kw: Any) -> Built:
    """``wilc-force`` (eq.(5) with the paper's W*) and ``wilc-tf`` (the time-frequency W*) on
    the force loop: one builder, the learning law picked by the configuration."""
    from agents.wilc import TFWILCAgent, WaveletILCAgent

    model, steps, outer, inner, f_max, info = _force_parts(task, cfg, kw["seed"])
    law = cfg.wstar_kwargs()
    common = {"actuator": inner(1), "u_max": f_max, **law}
    if isinstance(cfg, TFWILCConfig):
        extra = {"detail_from": cfg.tf_detail_from, "alpha_decay": cfg.tf_alpha_decay}
        agent: WaveletILCAgent = TFWILCAgent(outer(1), **extra, **common)
        agent.name = "TF-WILC + force loop"
        info |= law | extra
    else:
        agent = WaveletILCAgent(outer(1), **common)
        agent.name = "WILC + force loop"
        info |= law
    return Built(agent, steps, info, {"model": model})


def _check_tf(task: TrialConfig, cfg: TFWILCConfig) -> None:
    _check_wavelet(task, cfg)
    if cfg.tf_detail_from > cfg.level:
        raise ValueError(
            f"tf_detail_from = {cfg.tf_detail_from} must not exceed level = {cfg.level}"
        )


def _check_force_ilc(task: TrialConfig, cfg: QILCForceConfig) -> None:
    if max(cfg.force_leads) >= task.n_steps:
        raise ValueError(f"force_leads must be below the trial's {task.n_steps} samples")
    if max(cfg.force_cutoffs) >= 0.5 / task.dt:
        raise ValueError(
            f"force_cutoffs must be below the Nyquist frequency {0.5 / task.dt:g} Hz of dt = "
            f"{task.dt:g} s"
        )


def warn_if_not_contracting(task: TrialConfig, cfg: WILCConfig, zn: ZNResult) -> str | None:
    """Warn (and return the message) when ``cfg.level`` is shallower than the safe level of
    :func:`agents.analysis.analyze` for ``cfg.alpha`` on the task's plant linearized with the
    ZN-normalized paper loop: outside the range where the analysis shows contraction. Only a
    warning: the nonlinear plant may still converge (level 7 does on the default task)."""
    import warnings

    from agents.analysis import analyze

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
        f"(agents.analysis: learning bandwidth {row['f_c']:.1f} Hz); the nonlinear plant may "
        "still converge"
    )
    warnings.warn(msg, UserWarning, stacklevel=3)
    return msg


def _wilc_paper(task: TrialConfig, cfg: WILCConfig, *, seed: int, **_: Any) -> Built:
    from agents.fuzzy_pd import PAPER_CHROMOSOME
    from agents.wilc import WILCSpec

    zn = zn_for(task, cfg, seed)
    warn_if_not_contracting(task, cfg, zn)
    spec = WILCSpec.from_zn(zn, dt=task.dt, **cfg.wilc_kwargs())
    agent = spec.agent(PAPER_CHROMOSOME)
    agent.zn = zn
    return Built(agent, zn.env_steps, dict(agent.describe()), {"zn": zn, "spec": spec})


def _wilc_ga(
    task: TrialConfig, cfg: WILCGAConfig, *, seed: int, progress: bool, executor: Any, **_: Any
) -> Built:
    from agents.ga import tune_fuzzy_pd_ga

    zn = zn_for(task, cfg, seed)
    warn_if_not_contracting(task, cfg, zn)
    ga = tune_fuzzy_pd_ga(
        task,
        generations=cfg.ga_generations,
        population=cfg.ga_population,
        k_trials=cfg.ga_trials,
        seed=seed,
        zn=zn,
        progress=progress,
        executor=executor,
        **cfg.wilc_kwargs(),
    )
    agent = ga.agent()
    agent.zn = zn
    info = dict(agent.describe()) | {
        "ga_fitness_m": ga.fitness,
        "ga_history": ga.history,
        "ga_best_origin": list(ga.best_origin),
    }
    return Built(agent, zn.env_steps + ga.env_steps, info, {"zn": zn, "ga": ga})


def _fuzzy_pd(task: TrialConfig, cfg: FuzzyPDConfig, *, seed: int, **_: Any) -> Built:
    from agents.ilc import FixedFeedforward
    from agents.wilc import FuzzyFeedback, fuzzy_for_plant

    zn = zn_for(task, cfg, seed)
    fz = fuzzy_for_plant(zn, dt=task.dt)
    agent = FixedFeedforward(FuzzyFeedback(fz), np.zeros((1, task.n_steps)))
    agent.name = "fuzzy PD"
    info = {"e_max": fz.e_max, "de_max": fz.de_max} | _zn_info(zn)
    return Built(agent, zn.env_steps, info, {"zn": zn})


def _residual_base(task: TrialConfig, cfg: PPOResidualConfig, seed: int) -> Built:
    """The residual's feedback law, built by its own recipe with ``cfg``'s settings."""
    import dataclasses

    recipe = get(cfg.residual_base)
    names = {f.name for f in dataclasses.fields(recipe.config_cls)}
    base_cfg = recipe.config_cls(**{n: getattr(cfg, n) for n in names})
    return recipe.build(task, base_cfg, seed=seed)


def _ppo(
    task: TrialConfig,
    cfg: PPOConfig,
    *,
    seed: int,
    progress: bool,
    log_dir: str | None = None,
    **_: Any,
) -> Built:
    import copy
    from pathlib import Path

    from agents.rl import train_ppo

    base = _residual_base(task, cfg, seed) if isinstance(cfg, PPOResidualConfig) else None
    res = train_ppo(
        task,
        cfg,
        seed=seed,
        base=None if base is None else (lambda: copy.deepcopy(base.agent)),
        tensorboard_log=None if log_dir is None else str(Path(log_dir) / "tensorboard"),
        progress=progress,
    )
    info = {
        "curve": res.curve,
        "hyperparameters": res.hyperparameters,
        "train_wall_s": res.wall_time,
        "train_steps_per_s": res.env_steps / res.wall_time,
        "search_steps": cfg.ppo_search_steps,
    }
    steps = res.env_steps + cfg.ppo_search_steps
    if base is not None:
        res.agent.name = f"residual PPO + {base.agent.name}"
        info |= {"base": cfg.residual_base, "base_info": base.info, "base_steps": base.tuning_steps}
        steps += base.tuning_steps
    return Built(res.agent, steps, info, {"ppo": res})


_RECIPES: dict[str, Recipe] = {
    r.name: r
    for r in (
        Recipe("zn-pid", "Ziegler-Nichols PID (eq.(3))", ZNPIDConfig, False, _zn_pid),
        Recipe("grid-pid", "best PID of a gain grid on the task", GridPIDConfig, False, _grid_pid),
        Recipe(
            "fuzzy-pd",
            "the paper's fuzzy PD alone (eq.(24) rules)",
            FuzzyPDConfig,
            False,
            _fuzzy_pd,
        ),
        Recipe(
            "p-ilc",
            "P-type ILC on the fuzzy PD, grid-tuned",
            PILCConfig,
            True,
            _ilc("p"),
            _check_ilc,
        ),
        Recipe(
            "q-ilc",
            "Q-filtered ILC on the fuzzy PD, grid-tuned",
            QILCConfig,
            True,
            _ilc("q"),
            _check_ilc,
        ),
        Recipe(
            "noilc",
            "norm-optimal ILC on the fuzzy PD, identified lifted model",
            NOILCConfig,
            True,
            _noilc,
            _check_noilc,
        ),
        Recipe(
            "wilc-paper",
            "WILC + fuzzy PD with the paper's rules eq.(24)",
            WILCConfig,
            True,
            _wilc_paper,
            _check_wavelet,
        ),
        Recipe(
            "wilc-ga",
            "WILC + fuzzy PD with GA-tuned rules (eq.(22)-(23))",
            WILCGAConfig,
            True,
            _wilc_ga,
            _check_wavelet,
        ),
        Recipe(
            "force-pd",
            "force loop alone: position PD over a pressure-force loop, identified model",
            ForceLoopConfig,
            False,
            _force_pd,
        ),
        Recipe(
            "q-ilc-force",
            "Q-filtered ILC of the force loop's reference, grid-tuned (model-based loop)",
            QILCForceConfig,
            True,
            _q_ilc_force,
            _check_force_ilc,
        ),
        Recipe(
            "wilc-force",
            "the paper's WILC law eq.(5) on the force loop (model-based loop)",
            WILCForceConfig,
            True,
            _wilc_force,
            _check_wavelet,
        ),
        Recipe(
            "wilc-tf",
            "time-frequency-selective WILC on the force loop (model-based loop)",
            TFWILCConfig,
            True,
            _wilc_force,
            _check_tf,
        ),
        Recipe("ppo", "stable-baselines3 PPO (rl extra)", PPOConfig, False, _ppo, _check_ppo),
        Recipe(
            "ppo-residual",
            "PPO residual on a feedback law (default: the fuzzy PD; rl extra)",
            PPOResidualConfig,
            False,
            _ppo,
            _check_ppo,
        ),
        Recipe(
            "oracle",
            "model-access oracle feedforward for the paper-rules fuzzy PD loop (upper bound)",
            OracleConfig,
            False,
            _oracle,
            _check_oracle,
            default=False,
            _applies=lambda t: not (t.randomize or t.disturbance.enabled),
        ),
    )
}


def names() -> tuple[str, ...]:
    """The registered method names, in the benchmark's order."""
    return tuple(_RECIPES)


def default_names() -> tuple[str, ...]:
    """The methods ``pneumatic-servo bench`` runs when ``--methods`` is not given."""
    return tuple(n for n, r in _RECIPES.items() if r.default)


def get(name: str) -> Recipe:
    """The recipe of ``name``; an unknown name raises ValueError listing the known ones."""
    try:
        return _RECIPES[name]
    except KeyError:
        raise ValueError(f"unknown method {name!r}; choose from {', '.join(_RECIPES)}") from None
