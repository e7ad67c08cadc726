"""The settings of the RL methods: what a policy observes and commands (the policy IO) and the
hyperparameters of PPO and SAC. One frozen, validated group per method
(:mod:`agents.core.settings`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

from agents.core.settings import MethodConfig, setting

__all__ = [
    "SEARCH_LAYOUT",
    "CrossTrialConfig",
    "PPOConfig",
    "PPOLagrangianConfig",
    "PPOResidualConfig",
    "PPOResidualILCConfig",
    "RLIOConfig",
    "SACConfig",
    "SACResidualConfig",
    "TD3Config",
    "TD3ResidualConfig",
]

#: the training layout of PPO's hyperparameter search (``benchmarks/ppo_search.py``): 8 plants
#: in phase, rollouts of 256 policy steps; what trains where plants must start their trials
#: together (rl_zoo3's separate envs, a residual base, a safe-RL cost)
SEARCH_LAYOUT: dict[str, Any] = {"ppo_envs": 8, "ppo_rollout": 256, "ppo_stagger": False}


@dataclass(frozen=True)
class RLIOConfig(MethodConfig):
    """What an RL policy observes and how its action becomes the command (:mod:`agents.rl.io`);
    shared by every RL method (``--rl-memory`` sets them all).

    Attributes:
        rl_repeat: env steps each policy action is held (action repeat r), ≥ 1 and below the
            trial's steps (:meth:`check`).
        rl_preview: reference preview horizon beyond the env's one step [s], ≥ 0 (0: none),
            shorter than the trial.
        rl_preview_points: samples of the reference preview, spread evenly over the horizon,
            in [1, 1000].
        rl_memory: trial-memory horizon H [s]: the previous trial's measured error over
            k … k + H and the policy's own previous-trial action at k join the features, ≥ 0
            (0: off), shorter than the trial.
        rl_memory_points: samples of the trial memory beyond k, in [1, 1000].
        rl_velocity_tau: low-pass time constant of the observed velocity estimate [s], in
            [0, 1] (the env's own is 5 ms; another value replaces the observation's ``v_est``).
        rl_residual_scale: residual policies only: the valve command range [-] of the policy's
            action a in [-1, 1], added as ``rl_residual_scale`` · a to the base's command, in
            (0, 2].
        rl_residual_into: residual policies only: where the action enters the base, ``"command"``
            (the valve command, ``rl_residual_scale`` · a after the base's inner loop) or
            ``"demand"`` (the inner loop's input, ``rl_residual_demand`` · a added to the
            outer law's demand, so the inner loop and its dead-band inverse make the valve
            command of the sum, as they do for an ILC's profile; needs a base with an inner
            loop, e.g. the force or observer loop).
        rl_residual_demand: residual policies into the demand only: the range of the action
            in the inner loop's units [N on the force and observer loops], in (0, 1e5].
        rl_du_cost: weight c of the valve command's squared change per env step in the
            training reward, r − c · (u_k − u_{k−1})², in [0, 1e6] (0: none): an effort term
            against chatter (the command, base included, is what the valve must follow);
            evaluations report the error alone.
        rl_action_tau: time constant of a first-order low-pass on the policy's action before
            it reaches the valve [s], in [0, 1] (0: none); the filter's output joins the
            features, so the policy sees what it commands. A valve-safe action: a 10 ms filter
            passes 16 Hz and takes 50 Hz down about 3.3-fold.
        rl_observe: which of the env's observation entries the policy sees: ``"all"``, or
            ``"reference"``: only the reference's entries (``y_ref``, ``y_ref_next``, ``phase``)
            and the preview, so within a trial the action is a function of the phase alone and
            no sensor noise reaches it (a feedforward; on a residual base, the base alone
            feeds back). The trial memory and the action low-pass's output still join when set.
        rl_base_ilc: residual policies only: ``"none"`` (the base is the loop alone) or an ILC
            (``"noilc"``, ``"q-ilc"``) that is built on the loop, learns for
            ``rl_base_ilc_trials`` trials (all counted) and is then frozen: the base is the loop
            plus that fixed feedforward, and the policy learns on top of a converged ILC.
        rl_base_ilc_trials: residual policies with a learned base: the ILC's trials before it
            is frozen, in [1, 1000].
    """

    rl_repeat: int = setting(1, "env steps each policy action is held (action repeat)", low=1)
    rl_preview: float = setting(
        0.0,
        "reference preview horizon beyond the env's one step (0: none)",
        unit="s",
        low=0.0,
    )
    rl_preview_points: int = setting(10, "samples of the reference preview", low=1, high=1000)
    rl_memory: float = setting(
        0.0,
        "trial memory: the previous trial's measured error over k … k + H (0: off)",
        unit="s",
        low=0.0,
    )
    rl_memory_points: int = setting(10, "samples of the trial memory beyond k", low=1, high=1000)
    rl_velocity_tau: float = setting(
        0.005,
        "low-pass constant of the observed velocity estimate (the env's own: 5 ms)",
        unit="s",
        low=0.0,
        high=1.0,
    )
    rl_residual_scale: float = setting(
        0.2,
        "residual policies: valve command range of the policy's action added to the base",
        low=0.0,
        low_open=True,
        high=2.0,
    )
    rl_residual_into: str = setting(
        "command",
        "residual policies: the action enters the valve command or the inner loop's demand",
        choices=("command", "demand"),
    )
    rl_residual_demand: float = setting(
        20.0,
        "residual policies into the demand: the demand range of the policy's action",
        unit="N",
        low=0.0,
        low_open=True,
        high=1e5,
    )
    rl_du_cost: float = setting(
        0.0,
        "training reward's weight of the command's squared change per env step (0: none)",
        low=0.0,
        high=1e6,
    )
    rl_action_tau: float = setting(
        0.0,
        "low-pass constant of the policy's action before the valve (0: none)",
        unit="s",
        low=0.0,
        high=1.0,
    )
    rl_observe: str = setting(
        "all",
        "the env's observation entries the policy sees: all, or the reference's only",
        choices=("all", "reference"),
    )
    rl_base_ilc: str = setting(
        "none",
        "residual policies: the ILC whose learned feedforward, frozen, joins the base loop",
        choices=("none", "noilc", "q-ilc"),
    )
    rl_base_ilc_trials: int = setting(
        30, "residual policies with an ILC base: its trials before it is frozen", low=1, high=1000
    )

    def check(self, task: Any) -> None:
        """Raise ValueError if a horizon does not fit in ``task``'s trial.

        Args:
            task: the trial configuration (a :class:`~pneumatic_gym.config.TrialConfig`; its
                ``n_steps`` and ``dt`` are read).

        Raises:
            ValueError: ``rl_preview`` or ``rl_memory`` is not shorter than the trial, or
                ``rl_repeat`` is not below its number of steps.
        """
        dur = task.n_steps * task.dt
        for name in ("rl_preview", "rl_memory"):
            if getattr(self, name) >= dur:
                raise ValueError(
                    f"{name} = {getattr(self, name):g} s is not shorter than the trial ({dur:g} s)"
                )
        if self.rl_repeat >= task.n_steps:
            raise ValueError(
                f"rl_repeat = {self.rl_repeat} must be below the trial's {task.n_steps} steps"
            )


@dataclass(frozen=True)
class _SB3Config(RLIOConfig):
    """An SB3 algorithm's settings: the policy IO's and its own, named ``<prefix>_*``, among
    them ``<prefix>_stagger`` and ``<prefix>_horizon``, which :meth:`check` and :meth:`gamma`
    read."""

    _prefix: ClassVar[str] = ""

    def check(self, task: Any) -> None:
        """Raise ValueError if a horizon does not fit in ``task``'s trial
        (:meth:`RLIOConfig.check`) or staggered trials are asked of a trial that is not a whole
        number of policy steps.

        Args:
            task: the trial configuration (its ``n_steps`` and ``dt`` are read).
        """
        _check_stagger(self, f"{self._prefix}_stagger", task)

    def gamma(self, dt: float) -> float:
        """The discount per policy step for sample time ``dt`` [s].

        Args:
            dt: the env's sample time [s].

        Returns:
            γ = max(0, 1 − dt · rl_repeat / horizon), the horizon ``ppo_horizon`` or
            ``sac_horizon`` [s].
        """
        return max(0.0, 1.0 - dt * self.rl_repeat / getattr(self, f"{self._prefix}_horizon"))


@dataclass(frozen=True)
class PPOConfig(_SB3Config):
    """``ppo``: stable-baselines3 PPO on the env (the ``rl`` extra). The discount is given as a
    horizon in seconds: γ = 1 − (policy step) / horizon, the policy step being dt × rl_repeat.

    The defaults are the Optuna search's choice on the default (dev) task
    (``python -m benchmarks.ppo_search --trials 12 --steps 200000 --eval-trials 10 --workers 2
    --refine 3 --refine-steps 1000000 --refine-seeds 2``, docs/rl.md): 12 settings at 200 k
    steps, the best 3 retrained on 2 fresh seeds at 1 M steps, the lowest mean final RMS kept;
    its 9,364,872 env steps are ``ppo_search_steps``: 8,388,872 of training, which the search
    recorded, and 976,000 of its 244 evaluation trials, which it did not (recounted from its
    records; docs/ledger.md). That committed search selected on the true RMS. Run again on the
    measured RMS (the same command, ``--out benchmarks/figures/ppo_search_meas``, 9,087,840 env
    steps) its two workers drew other settings, and its second rung's best reached 8.21 mm mean
    against 3.22 mm for these defaults in theirs: a new pick replaces the defaults only when it
    beats them, so they stay. SB3's own defaults (lr 3e-4, γ 0.99, [64, 64] tanh, no gSDE) were
    this class's defaults before.

    The search ran with 8 plants in phase and rollouts of its choice (256 policy steps,
    :data:`SEARCH_LAYOUT`). The training layout is chosen apart, on the same task, by
    ``python -m benchmarks.ppo_layout --out benchmarks/figures/ppo_layout`` (3 seeds, 1 M steps
    each, docs/rl.md): 128 plants with staggered trials and rollouts of 128 policy steps
    ended at 3.42 mm true RMS (2.45–4.03) against 9.53 mm (7.19–12.88) for the search's
    layout, at 2.5× its env steps per second. With every plant in phase a short rollout is
    samples from one window of the trial: 64 plants in phase × 256 ended at 15.09 mm, the same
    staggered at 5.99 mm.

    The policy-IO fields (``rl_*``) are :class:`RLIOConfig`'s.

    Attributes:
        ppo_steps: training env steps per seed, ≥ 1.
        ppo_envs: parallel envs (plants trained side by side), in [1, 4096].
        ppo_stagger: run the training plants' trials out of phase, spread evenly over the
            trial (:class:`~agents.rl.sb3.PolicyVecEnv` with one phase group per plant), so a
            rollout holds samples from the whole trial; False: every plant in phase. A plain
            policy's setting: a residual base or a safe-RL cost restarts all plants at once.
        ppo_lr: the learning rate, in (0, 1].
        ppo_rollout: rollout steps per env and update (SB3's ``n_steps``) [policy steps], ≥ 1.
        ppo_batch: the minibatch size (a rollout smaller than it is one minibatch), ≥ 1.
        ppo_epochs: epochs per update, in [1, 1000].
        ppo_horizon: the discount horizon [s], in (0, 1000]: γ = 1 − dt · rl_repeat /
            ppo_horizon (:meth:`gamma`).
        ppo_gae_lambda: the GAE λ, in [0, 1].
        ppo_clip: the clip range, in (0, 10].
        ppo_ent_coef: the entropy coefficient, in [0, 1].
        ppo_log_std_init: the initial log-std of the policy's Gaussian, in [-20, 2].
        ppo_sde: state-dependent exploration (gSDE: noise correlated over time).
        ppo_sde_freq: gSDE: policy steps between draws of the noise matrix, ≥ -1 (-1: once per
            rollout).
        ppo_net_arch: the MLP's hidden layer sizes, each in [1, 4096].
        ppo_activation: the MLP's activation, ``"tanh"`` or ``"relu"``.
        ppo_eval_trials: the evaluation interval during training, in trials' worth of training
            env steps, ≥ 1.
        ppo_search_steps: env steps of the design-time hyperparameter search behind these
            defaults, ≥ 0: recorded beside every seed's budget (``info["search_steps"]``), not
            in it, as every method's design-time spend is (docs/ledger.md).
    """

    _prefix: ClassVar[str] = "ppo"

    ppo_steps: int = setting(300_000, "PPO training env steps per seed", low=1)
    ppo_envs: int = setting(128, "PPO parallel envs", low=1, high=4096)
    ppo_stagger: bool = setting(
        True, "PPO: run the training plants' trials out of phase (plain policies only)"
    )
    ppo_lr: float = setting(
        5.570043870283553e-05, "PPO learning rate", low=0.0, low_open=True, high=1.0
    )
    ppo_rollout: int = setting(128, "PPO rollout steps per env and update", low=1)
    ppo_batch: int = setting(
        1024, "PPO minibatch size (a rollout smaller than it is one minibatch)", low=1
    )
    ppo_epochs: int = setting(5, "PPO epochs per update", low=1, high=1000)
    ppo_horizon: float = setting(
        0.2, "PPO discount horizon", unit="s", low=0.0, low_open=True, high=1000.0
    )
    ppo_gae_lambda: float = setting(0.98, "PPO GAE λ", low=0.0, high=1.0)
    ppo_clip: float = setting(0.2, "PPO clip range", low=0.0, low_open=True, high=10.0)
    ppo_ent_coef: float = setting(0.0, "PPO entropy coefficient", low=0.0, high=1.0)
    ppo_log_std_init: float = setting(
        -1.8460389489229652, "PPO initial log-std of the policy", low=-20, high=2
    )
    ppo_sde: bool = setting(
        True, "PPO state-dependent exploration (gSDE: noise correlated over time)"
    )
    ppo_sde_freq: int = setting(
        -1, "gSDE: policy steps between noise-matrix draws (-1: once per rollout)", low=-1
    )
    ppo_net_arch: tuple[int, ...] = setting(
        (64, 64), "PPO MLP hidden layer sizes", low=1, high=4096
    )
    ppo_activation: str = setting("tanh", "PPO MLP activation", choices=("tanh", "relu"))
    ppo_eval_trials: int = setting(
        25, "PPO evaluation interval in trials' worth of training steps", low=1
    )
    ppo_search_steps: int = setting(
        9_364_872,
        "env steps of the design-time hyperparameter search behind these defaults (recorded "
        "beside every seed's budget, not in it)",
        low=0,
    )

    def sb3_kwargs(self, dt: float = 1.0e-3) -> dict[str, Any]:
        """Keyword arguments of ``stable_baselines3.PPO`` (besides policy, env and seed) for
        sample time ``dt`` [s].

        Args:
            dt: the env's sample time [s] (sets ``gamma``).

        Returns:
            The keyword arguments; ``policy_kwargs["activation_fn"]`` is the activation's name
            (:func:`agents.rl.sb3.train_sb3` turns it into the torch class).
        """
        policy: dict[str, Any] = {
            "net_arch": list(self.ppo_net_arch),
            "log_std_init": self.ppo_log_std_init,
            "activation_fn": self.ppo_activation,
        }
        return {
            "learning_rate": self.ppo_lr,
            "n_steps": self.ppo_rollout,
            "batch_size": self.ppo_batch,
            "n_epochs": self.ppo_epochs,
            "gamma": self.gamma(dt),
            "gae_lambda": self.ppo_gae_lambda,
            "clip_range": self.ppo_clip,
            "ent_coef": self.ppo_ent_coef,
            "use_sde": self.ppo_sde,
            "sde_sample_freq": self.ppo_sde_freq,
            "policy_kwargs": policy,
        }


def _check_stagger(cfg: RLIOConfig, stagger: str, task: Any) -> None:
    """Refuse staggered trials on a task whose trial is not a whole number of policy steps."""
    RLIOConfig.check(cfg, task)
    if getattr(cfg, stagger) and task.n_steps % cfg.rl_repeat:
        raise ValueError(
            f"{stagger} needs a trial of whole policy steps: the task's {task.n_steps} samples "
            f"are not a multiple of rl_repeat = {cfg.rl_repeat} (set {stagger} off or another "
            "rl_repeat)"
        )


def _in_phase(cfg: PPOConfig, why: str) -> None:
    """Refuse staggered trials for a training whose plants restart together (``why``)."""
    if cfg.ppo_stagger:
        raise ValueError(f"{type(cfg).__name__}.ppo_stagger must be False: {why}")


@dataclass(frozen=True)
class PPOResidualConfig(PPOConfig):
    """``ppo-residual``: PPO whose action is added to a feedback loop's command (residual RL).
    The loop under it (the base, ``ppo-residual@LOOP``; default the force loop) is built by its
    own recipe with the row's settings, and its env steps are counted.

    The defaults are the Optuna search's choice for the residual on the force loop, on the
    default (dev) task (``python -m benchmarks.ppo_search --trials 12 --steps 200000
    --eval-trials 10 --workers 2 --residual-base force-pd --out
    benchmarks/figures/ppo_search_residual_force``: the best of 12 settings at 200 k steps;
    2,486,656 env steps, ``ppo_search_steps``: 1,958,496 of training, which the search recorded,
    and 272,000 of its 68 evaluation trials and 256,160 of its two workers' base builds, which
    it did not; recounted from its records, docs/ledger.md). It selected on the true RMS; run
    again on the measured RMS with a second rung (``... --refine 2 --refine-steps 1000000
    --refine-seeds 2 --out benchmarks/figures/ppo_search_residual_force_meas``, 7,440,296 env
    steps) it kept these settings: 0.128 mm mean on 2 fresh seeds at 1 M steps, against 0.156 mm
    for its first rung's best. The force loop is the default base because the
    search ran on it; ``ppo-residual@fuzzy-pd`` keeps these hyperparameters.

    The fields are :class:`PPOConfig`'s (and :class:`RLIOConfig`'s); these defaults differ:

    Attributes:
        ppo_lr: the learning rate, in (0, 1]; default 5.2e-4.
        ppo_rollout: rollout steps per env and update [policy steps], ≥ 1; default 512.
        ppo_horizon: the discount horizon [s], in (0, 1000]; default 0.1 s.
        ppo_gae_lambda: the GAE λ, in [0, 1]; default 0.9.
        ppo_log_std_init: the initial log-std of the policy's Gaussian, in [-20, 2]; default
            -0.62.
        ppo_net_arch: the MLP's hidden layer sizes, each in [1, 4096]; default (256, 256).
        ppo_activation: the MLP's activation, ``"tanh"`` or ``"relu"``; default ``"relu"``.
        rl_repeat: env steps each policy action is held, ≥ 1; default 5.
        rl_preview: reference preview horizon beyond the env's one step [s], ≥ 0; default
            0.05 s.
        ppo_search_steps: env steps of the search behind these defaults, ≥ 0, recorded beside
            every seed's budget, not in it; default 2,486,656.
        ppo_envs: parallel envs, in [1, 4096]; default 8, the search's.
        ppo_stagger: must stay False (the base restarts all its plants at once), as searched.
    """

    ppo_lr: float = setting(
        0.0005209246618402334, "PPO learning rate", low=0.0, low_open=True, high=1.0
    )
    ppo_rollout: int = setting(512, "PPO rollout steps per env and update", low=1)
    ppo_horizon: float = setting(
        0.1, "PPO discount horizon", unit="s", low=0.0, low_open=True, high=1000.0
    )
    ppo_gae_lambda: float = setting(0.9, "PPO GAE λ", low=0.0, high=1.0)
    ppo_log_std_init: float = setting(
        -0.619263215960429, "PPO initial log-std of the policy", low=-20, high=2
    )
    ppo_net_arch: tuple[int, ...] = setting(
        (256, 256), "PPO MLP hidden layer sizes", low=1, high=4096
    )
    ppo_activation: str = setting("relu", "PPO MLP activation", choices=("tanh", "relu"))
    rl_repeat: int = setting(5, "env steps each policy action is held (action repeat)", low=1)
    rl_preview: float = setting(
        0.05,
        "reference preview horizon beyond the env's one step (0: none)",
        unit="s",
        low=0.0,
    )
    ppo_envs: int = setting(SEARCH_LAYOUT["ppo_envs"], "PPO parallel envs", low=1, high=4096)
    ppo_stagger: bool = setting(
        False, "PPO: run the training plants' trials out of phase (plain policies only)"
    )
    ppo_search_steps: int = setting(
        2_486_656,
        "env steps of the design-time hyperparameter search behind these defaults (recorded "
        "beside every seed's budget, not in it)",
        low=0,
    )

    def __post_init__(self) -> None:
        super().__post_init__()
        _in_phase(self, "the residual's base restarts all its plants at once")


@dataclass(frozen=True)
class PPOResidualILCConfig(PPOResidualConfig):
    """``ppo-residual-ilc``: ``ppo-residual`` on the loop plus the feedforward that the loop's
    NOILC learns in 30 trials and then keeps frozen, with less exploration; the default loop is
    the observer loop (``ppo-residual-ilc@observer-pd``). The NOILC's tuning and trials are
    counted in the row's budget, as ``ppo-residual``'s loop is.

    The settings are ``ppo-residual``'s searched ones with two changes, both made on the default
    task (a dev task; docs/rl.md, docs/ledger.md): the base (``rl_base_ilc``), and the initial
    log-std −3 (a standard deviation of 0.05 of the action range, against the searched 0.54).
    With the searched log-std the training moved the policy away from the converged ILC and the
    row ended above it on both newton loops (0.129 and 0.173 mm against 0.088 and 0.104, 5 seeds);
    at −3 it improved on it on seeds 0 and 1. On 5 seeds on the observer loop every seed ended
    within 0.10 mm and 0.05 RMS of command above 50 Hz (mean 0.091 mm, seeds 2–4 fresh); on
    5 fresh seeds (5–9) one ended at 0.129 mm, and the mean (0.095) was above NOILC's (0.088).

    The fields are :class:`PPOResidualConfig`'s; these defaults differ:

    Attributes:
        rl_base_ilc: the ILC frozen into the base, ``"noilc"`` or ``"q-ilc"``; default
            ``"noilc"`` (``"none"`` is ``ppo-residual``'s and is refused here).
        ppo_log_std_init: the initial log-std of the policy's Gaussian, in [-20, 2]; default -3.
        ppo_steps: training env steps per seed, ≥ 1; default 1 M, the budget it was measured
            at.

    Raises:
        ValueError: ``rl_base_ilc`` is ``"none"``.
    """

    rl_base_ilc: str = setting(
        "noilc",
        "residual policies: the ILC whose learned feedforward, frozen, joins the base loop",
        choices=("none", "noilc", "q-ilc"),
    )
    ppo_log_std_init: float = setting(-3.0, "PPO initial log-std of the policy", low=-20, high=2)
    ppo_steps: int = setting(1_000_000, "PPO training env steps per seed", low=1)

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.rl_base_ilc == "none":
            raise ValueError(
                "rl_base_ilc='none' leaves ppo-residual-ilc without its ILC: use ppo-residual, "
                "or choose noilc or q-ilc"
            )


@dataclass(frozen=True)
class PPOLagrangianConfig(PPOConfig):
    """``ppo-lagrangian``: PPO with the constraint cost as a Lagrangian penalty (safe RL,
    :mod:`agents.rl.safety`): the reward is the env's minus λ times the cost measured from the
    sensors against the datasheet's ratings; with ``ppo_cost_lr`` > 0, λ rises by dual ascent
    while the mean cost per trial exceeds the budget. Its PPO hyperparameters are plain PPO's
    (its search; none of its own), so the row differs from ``ppo`` only by the cost.

    The defaults, a fixed λ = 2 (the cost-shaped reward), were chosen on the default task (a dev
    task) with ``--limits max_speed=0.25``, 1 M steps, 3 seeds (docs/rl.md, docs/ledger.md):
    dual ascent from λ = 0 with η = 0.05 per unit of trial cost, set by reasoning, let the
    exploring policy's first trials drive λ to 254–304, and the policy chattered (0.81 RMS above
    50 Hz) and lost to plain PPO on the error (22.7 against 9.5 mm) and barely on the violations
    (346 against 454 steps per trial); λ = 2 (a 10 % excess costs 0.2 per step, the tracking
    reward −(e/E)² of 4.5 mm of error at E = 10 mm) gave 7.4 mm and 296 violations per trial,
    none on two of the three seeds.

    The fields are :class:`PPOConfig`'s (and :class:`RLIOConfig`'s), and:

    Attributes:
        ppo_envs: parallel envs, in [1, 4096]; default 8, the search's
            (:data:`SEARCH_LAYOUT`).
        ppo_rollout: rollout steps per env and update [policy steps], ≥ 1; default 256, the
            search's.
        ppo_stagger: must stay False (the cost restarts all plants' trials at once).
        ppo_cost_penalty: λ at the start of training, in [0, 1e6].
        ppo_cost_lr: the dual step size η per update and unit of mean trial cost above the
            budget, in [0, 1e6] (0: a fixed penalty λ, cost shaping).
        ppo_cost_budget: the allowed mean cost per trial, in [0, 1e6] (0: none).
    """

    ppo_envs: int = setting(SEARCH_LAYOUT["ppo_envs"], "PPO parallel envs", low=1, high=4096)
    ppo_rollout: int = setting(
        SEARCH_LAYOUT["ppo_rollout"], "PPO rollout steps per env and update", low=1
    )
    ppo_stagger: bool = setting(
        False, "PPO: run the training plants' trials out of phase (plain policies only)"
    )
    ppo_cost_penalty: float = setting(
        2.0, "PPO-Lagrangian: the penalty λ at the start", low=0.0, high=1e6
    )
    ppo_cost_lr: float = setting(
        0.0,
        "PPO-Lagrangian: dual step size per unit of trial cost above the budget",
        low=0.0,
        high=1e6,
    )
    ppo_cost_budget: float = setting(
        0.0, "PPO-Lagrangian: the allowed mean cost per trial (0: none)", low=0.0, high=1e6
    )

    def __post_init__(self) -> None:
        super().__post_init__()
        _in_phase(self, "the safe-RL cost restarts all plants' trials at once")


@dataclass(frozen=True)
class SACConfig(_SB3Config):
    """``sac``: stable-baselines3 SAC on the env (the ``rl`` extra), off-policy with a replay
    buffer. The discount is a horizon in seconds, as PPO's (γ = 1 − dt · rl_repeat /
    sac_horizon); the entropy coefficient is tuned by SB3 towards its target entropy, from
    ``sac_ent_init``.

    SAC's cost is its gradient steps, not the env: what fits the machine is set by the updates
    per collected sample (``sac_gradient_steps`` every ``sac_train_freq`` vector steps of
    ``sac_envs`` plants, each policy step ``rl_repeat`` env steps). The defaults are set by
    reasoning, not searched: SB3's SAC defaults (lr 3e-4, batch 256, τ 0.005, (256, 256) ReLU,
    entropy tuned from 1), with 64 staggered plants, ``ppo-residual``'s 5 ms action hold and 4
    gradient steps per vector step (one per 16 transitions), at which 1 M env steps train in
    minutes on one core; ``sac_search_steps`` is 0. Their rows (2 seeds, 1 M steps, default
    task) are on docs/rl.md.

    The policy-IO fields (``rl_*``) are :class:`RLIOConfig`'s.

    Attributes:
        sac_steps: training env steps per seed, ≥ 1.
        sac_envs: parallel envs (plants trained side by side), in [1, 4096].
        sac_stagger: run the training plants' trials out of phase
            (:class:`~agents.rl.sb3.PolicyVecEnv`); a plain policy's setting (a residual base
            restarts all plants at once).
        sac_lr: the learning rate of the actor, the critics and the entropy coefficient, in
            (0, 1].
        sac_buffer: the replay buffer's size [transitions], ≥ 1.
        sac_batch: the minibatch size, ≥ 1.
        sac_learning_starts: transitions collected before the first update, ≥ 0.
        sac_train_freq: vector steps (one policy step of every plant) between updates, ≥ 1.
        sac_gradient_steps: gradient steps per update, ≥ 1.
        sac_horizon: the discount horizon [s], in (0, 1000].
        sac_tau: the target networks' soft-update coefficient, in (0, 1].
        sac_ent_init: the entropy coefficient's initial value, in (0, 100].
        sac_net_arch: the MLPs' hidden layer sizes, each in [1, 4096].
        sac_activation: the MLPs' activation, ``"tanh"`` or ``"relu"``.
        sac_eval_trials: the evaluation interval during training, in trials' worth of training
            env steps, ≥ 1.
        sac_search_steps: env steps of the design-time runs behind these defaults, ≥ 0:
            recorded beside every seed's budget (``info["search_steps"]``), not in it.
    """

    _prefix: ClassVar[str] = "sac"

    rl_repeat: int = setting(5, "env steps each policy action is held (action repeat)", low=1)
    sac_steps: int = setting(1_000_000, "SAC training env steps per seed", low=1)
    sac_envs: int = setting(64, "SAC parallel envs", low=1, high=4096)
    sac_stagger: bool = setting(
        True, "SAC: run the training plants' trials out of phase (plain policies only)"
    )
    sac_lr: float = setting(3e-4, "SAC learning rate", low=0.0, low_open=True, high=1.0)
    sac_buffer: int = setting(1_000_000, "SAC replay buffer size [transitions]", low=1)
    sac_batch: int = setting(256, "SAC minibatch size", low=1)
    sac_learning_starts: int = setting(
        10_000, "SAC transitions collected before the first update", low=0
    )
    sac_train_freq: int = setting(1, "SAC vector steps between updates", low=1)
    sac_gradient_steps: int = setting(4, "SAC gradient steps per update", low=1)
    sac_horizon: float = setting(
        0.2, "SAC discount horizon", unit="s", low=0.0, low_open=True, high=1000.0
    )
    sac_tau: float = setting(
        0.005, "SAC target networks' soft-update coefficient", low=0.0, low_open=True, high=1.0
    )
    sac_ent_init: float = setting(
        1.0, "SAC entropy coefficient's initial value", low=0.0, low_open=True, high=100.0
    )
    sac_net_arch: tuple[int, ...] = setting(
        (256, 256), "SAC MLP hidden layer sizes", low=1, high=4096
    )
    sac_activation: str = setting("relu", "SAC MLP activation", choices=("tanh", "relu"))
    sac_eval_trials: int = setting(
        25, "SAC evaluation interval in trials' worth of training steps", low=1
    )
    sac_search_steps: int = setting(
        0,
        "env steps of the design-time runs behind these defaults (recorded beside every "
        "seed's budget, not in it)",
        low=0,
    )

    def sb3_kwargs(self, dt: float = 1.0e-3) -> dict[str, Any]:
        """Keyword arguments of ``stable_baselines3.SAC`` (besides policy, env and seed) for
        sample time ``dt`` [s].

        Args:
            dt: the env's sample time [s] (sets ``gamma``).

        Returns:
            The keyword arguments (``policy_kwargs["activation_fn"]`` by name, as
            :meth:`PPOConfig.sb3_kwargs`).
        """
        return {
            "learning_rate": self.sac_lr,
            "buffer_size": self.sac_buffer,
            "batch_size": self.sac_batch,
            "learning_starts": self.sac_learning_starts,
            "train_freq": self.sac_train_freq,
            "gradient_steps": self.sac_gradient_steps,
            "gamma": self.gamma(dt),
            "tau": self.sac_tau,
            "ent_coef": f"auto_{self.sac_ent_init:g}",
            "policy_kwargs": {
                "net_arch": list(self.sac_net_arch),
                "activation_fn": self.sac_activation,
            },
        }


@dataclass(frozen=True)
class SACResidualConfig(SACConfig):
    """``sac-residual``: SAC whose action is added to a feedback loop's command (residual RL),
    the loop under it (``sac-residual@LOOP``, default the force loop) built by its own recipe
    and counted, as ``ppo-residual``'s. Its policy IO is ``ppo-residual``'s searched one (a 5 ms
    action hold and a 50 ms reference preview); its SAC settings are ``sac``'s.

    The fields are :class:`SACConfig`'s (and :class:`RLIOConfig`'s); these defaults differ:

    Attributes:
        rl_preview: reference preview horizon beyond the env's one step [s], ≥ 0; default
            0.05 s (``ppo-residual``'s).
        sac_stagger: must stay False (the base restarts all its plants at once).
    """

    rl_preview: float = setting(
        0.05,
        "reference preview horizon beyond the env's one step (0: none)",
        unit="s",
        low=0.0,
    )
    sac_stagger: bool = setting(
        False, "SAC: run the training plants' trials out of phase (plain policies only)"
    )

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.sac_stagger:
            raise ValueError(
                "SACResidualConfig.sac_stagger must be False: the residual's base restarts all "
                "its plants at once"
            )


@dataclass(frozen=True)
class TD3Config(_SB3Config):
    """``td3``: stable-baselines3 TD3 on the env (the ``rl`` extra), off-policy with a replay
    buffer, twin critics, delayed actor updates and target-policy smoothing; its exploration is
    a Gaussian action noise of ``td3_action_noise`` (SB3's TD3 explores with none unless given
    one). The discount is a horizon in seconds, as PPO's and SAC's.

    The defaults are set by reasoning, not searched: SB3's TD3 defaults (lr 1e-3, batch 256,
    τ 0.005, policy delay 2, target noise 0.2 clipped at 0.5) with ``sac``'s layout and budget
    (64 staggered plants, a 5 ms action hold, 4 gradient steps per vector step, (256, 256)
    ReLU MLPs, so the two off-policy rows differ by the algorithm only) and an exploration
    noise of 0.1 (the TD3 paper's); ``td3_search_steps`` is 0.

    The policy-IO fields (``rl_*``) are :class:`RLIOConfig`'s.

    Attributes:
        td3_steps: training env steps per seed, ≥ 1.
        td3_envs: parallel envs (plants trained side by side), in [1, 4096].
        td3_stagger: run the training plants' trials out of phase
            (:class:`~agents.rl.sb3.PolicyVecEnv`); a plain policy's setting (a residual base
            restarts all plants at once).
        td3_lr: the learning rate of the actor and the critics, in (0, 1].
        td3_buffer: the replay buffer's size [transitions], ≥ 1.
        td3_batch: the minibatch size, ≥ 1.
        td3_learning_starts: transitions collected before the first update, ≥ 0.
        td3_train_freq: vector steps (one policy step of every plant) between updates, ≥ 1.
        td3_gradient_steps: gradient steps per update, ≥ 1.
        td3_horizon: the discount horizon [s], in (0, 1000].
        td3_tau: the target networks' soft-update coefficient, in (0, 1].
        td3_policy_delay: critic updates per actor (and target) update, ≥ 1.
        td3_target_noise: the target-policy smoothing noise's standard deviation (in the
            action's units, [-1, 1]), in [0, 10].
        td3_target_noise_clip: the bound of that noise, in [0, 10].
        td3_action_noise: the exploration noise's standard deviation (action units), in
            [0, 10].
        td3_net_arch: the MLPs' hidden layer sizes, each in [1, 4096].
        td3_activation: the MLPs' activation, ``"tanh"`` or ``"relu"``.
        td3_eval_trials: the evaluation interval during training, in trials' worth of training
            env steps, ≥ 1.
        td3_search_steps: env steps of the design-time runs behind these defaults, ≥ 0:
            recorded beside every seed's budget (``info["search_steps"]``), not in it.
    """

    _prefix: ClassVar[str] = "td3"

    rl_repeat: int = setting(5, "env steps each policy action is held (action repeat)", low=1)
    td3_steps: int = setting(1_000_000, "TD3 training env steps per seed", low=1)
    td3_envs: int = setting(64, "TD3 parallel envs", low=1, high=4096)
    td3_stagger: bool = setting(
        True, "TD3: run the training plants' trials out of phase (plain policies only)"
    )
    td3_lr: float = setting(1e-3, "TD3 learning rate", low=0.0, low_open=True, high=1.0)
    td3_buffer: int = setting(1_000_000, "TD3 replay buffer size [transitions]", low=1)
    td3_batch: int = setting(256, "TD3 minibatch size", low=1)
    td3_learning_starts: int = setting(
        10_000, "TD3 transitions collected before the first update", low=0
    )
    td3_train_freq: int = setting(1, "TD3 vector steps between updates", low=1)
    td3_gradient_steps: int = setting(4, "TD3 gradient steps per update", low=1)
    td3_horizon: float = setting(
        0.2, "TD3 discount horizon", unit="s", low=0.0, low_open=True, high=1000.0
    )
    td3_tau: float = setting(
        0.005, "TD3 target networks' soft-update coefficient", low=0.0, low_open=True, high=1.0
    )
    td3_policy_delay: int = setting(2, "TD3 critic updates per actor update", low=1)
    td3_target_noise: float = setting(
        0.2, "TD3 target-policy smoothing noise (std)", low=0.0, high=10.0
    )
    td3_target_noise_clip: float = setting(
        0.5, "TD3 bound of the target-policy smoothing noise", low=0.0, high=10.0
    )
    td3_action_noise: float = setting(
        0.1, "TD3 exploration noise (std of a Gaussian on the action)", low=0.0, high=10.0
    )
    td3_net_arch: tuple[int, ...] = setting(
        (256, 256), "TD3 MLP hidden layer sizes", low=1, high=4096
    )
    td3_activation: str = setting("relu", "TD3 MLP activation", choices=("tanh", "relu"))
    td3_eval_trials: int = setting(
        25, "TD3 evaluation interval in trials' worth of training steps", low=1
    )
    td3_search_steps: int = setting(
        0,
        "env steps of the design-time runs behind these defaults (recorded beside every "
        "seed's budget, not in it)",
        low=0,
    )

    def sb3_kwargs(self, dt: float = 1.0e-3) -> dict[str, Any]:
        """Keyword arguments of ``stable_baselines3.TD3`` (besides policy, env and seed) for
        sample time ``dt`` [s].

        Args:
            dt: the env's sample time [s] (sets ``gamma``).

        Returns:
            The keyword arguments; the exploration noise as its standard deviation
            ``action_noise_std`` (:func:`agents.rl.sb3.train_sb3` makes SB3's
            ``NormalActionNoise`` of the action's shape from it), the activation by name.
        """
        return {
            "learning_rate": self.td3_lr,
            "buffer_size": self.td3_buffer,
            "batch_size": self.td3_batch,
            "learning_starts": self.td3_learning_starts,
            "train_freq": self.td3_train_freq,
            "gradient_steps": self.td3_gradient_steps,
            "gamma": self.gamma(dt),
            "tau": self.td3_tau,
            "policy_delay": self.td3_policy_delay,
            "target_policy_noise": self.td3_target_noise,
            "target_noise_clip": self.td3_target_noise_clip,
            "action_noise_std": self.td3_action_noise,
            "policy_kwargs": {
                "net_arch": list(self.td3_net_arch),
                "activation_fn": self.td3_activation,
            },
        }


@dataclass(frozen=True)
class TD3ResidualConfig(TD3Config):
    """``td3-residual``: TD3 whose action is added to a feedback loop's command (residual RL),
    the loop under it (``td3-residual@LOOP``, default the force loop) built by its own recipe
    and counted, as ``sac-residual``'s. Its policy IO is ``ppo-residual``'s searched one (a 5 ms
    action hold and a 50 ms reference preview); its TD3 settings are ``td3``'s.

    The fields are :class:`TD3Config`'s (and :class:`RLIOConfig`'s); these defaults differ:

    Attributes:
        rl_preview: reference preview horizon beyond the env's one step [s], ≥ 0; default
            0.05 s (``ppo-residual``'s).
        td3_stagger: must stay False (the base restarts all its plants at once).
    """

    rl_preview: float = setting(
        0.05,
        "reference preview horizon beyond the env's one step (0: none)",
        unit="s",
        low=0.0,
    )
    td3_stagger: bool = setting(
        False, "TD3: run the training plants' trials out of phase (plain policies only)"
    )

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.td3_stagger:
            raise ValueError(
                "TD3ResidualConfig.td3_stagger must be False: the residual's base restarts all "
                "its plants at once"
            )


@dataclass(frozen=True)
class CrossTrialConfig(MethodConfig):
    """The cross-trial learner (:mod:`agents.rl.cross_trial`): an RL policy whose step is one
    trial and whose action is the next trial's feedforward correction, local to a window and
    shared by every window, trained with stable-baselines3 PPO.

    Attributes:
        ct_window: the window length [s], in (0, 10]: the correction's knots and the
            features' resolution.
        ct_neighbours: windows w on each side a window's features span, in [0, 20].
        ct_gain: the largest correction per trial, in units of the plant's trial-1 RMS of the
            loop's feedback part, in (0, 10].
        ct_trials: trials per training episode (from u^l = 0), in [2, 1000].
        ct_plants: plants per training task, in [1, 256].
        ct_episodes: training episodes per task, ≥ 1.
        ct_episodes_per_update: episodes per PPO rollout, ≥ 1.
        ct_lr: PPO's learning rate, in (0, 1].
        ct_batch: PPO's minibatch size [transitions], ≥ 1.
        ct_epochs: PPO's epochs per update, in [1, 1000].
        ct_gamma: the discount per trial, in [0, 1].
        ct_net_arch: the MLP's hidden layer sizes, each in [1, 4096].
        ct_log_std_init: the initial log-std of the policy's Gaussian, in [-20, 2].
    """

    ct_window: float = setting(
        0.05, "cross-trial: window length", unit="s", low=0.0, low_open=True, high=10.0
    )
    ct_neighbours: int = setting(
        2, "cross-trial: windows each side a window's features span", low=0, high=20
    )
    ct_gain: float = setting(
        0.5,
        "cross-trial: largest correction per trial, in trial-1 RMS of the feedback part",
        low=0.0,
        low_open=True,
        high=10.0,
    )
    ct_trials: int = setting(20, "cross-trial: trials per training episode", low=2, high=1000)
    ct_plants: int = setting(1, "cross-trial: plants per training task", low=1, high=256)
    ct_episodes: int = setting(8, "cross-trial: training episodes per task", low=1)
    ct_episodes_per_update: int = setting(1, "cross-trial: episodes per PPO rollout", low=1)
    ct_lr: float = setting(3e-4, "cross-trial: PPO learning rate", low=0.0, low_open=True, high=1.0)
    ct_batch: int = setting(4096, "cross-trial: PPO minibatch size", low=1)
    ct_epochs: int = setting(10, "cross-trial: PPO epochs per update", low=1, high=1000)
    ct_gamma: float = setting(0.9, "cross-trial: discount per trial", low=0.0, high=1.0)
    ct_net_arch: tuple[int, ...] = setting(
        (64, 64), "cross-trial: MLP hidden layer sizes", low=1, high=4096
    )
    ct_log_std_init: float = setting(
        -1.0, "cross-trial: initial log-std of the policy", low=-20, high=2
    )
