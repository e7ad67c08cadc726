"""One frozen, validated configuration per method: every knob, its unit and its default.

Each class is a setting group of :mod:`agents.settings`: built with keyword arguments (checked at
once, ``ValueError`` naming the field), changed with ``replace``, declared once as command-line
options by ``pneumatic-servo bench``. Fields shared by several methods carry one name (``alpha``,
``level``, the ``zn_*`` scan): ``--alpha`` sets every selected method that has it.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import pywt

from agents.settings import describe, setting, validate
from agents.wavelet import MODES
from agents.wilc import WILC_MODE

__all__ = [
    "RESIDUAL_BASES",
    "ForceLoopConfig",
    "FuzzyPDConfig",
    "GridPIDConfig",
    "MethodConfig",
    "NOILCConfig",
    "OracleConfig",
    "PILCConfig",
    "PPOConfig",
    "PPOResidualConfig",
    "QILCConfig",
    "QILCForceConfig",
    "RLIOConfig",
    "TFWILCConfig",
    "WILCConfig",
    "WILCForceConfig",
    "WILCGAConfig",
    "WStarConfig",
    "ZNConfig",
    "ZNPIDConfig",
]

_WAVELETS = tuple(pywt.wavelist(kind="discrete"))


@dataclass(frozen=True)
class MethodConfig:
    """Base of every method's configuration: validation, ``replace``, ``to_dict``."""

    def __post_init__(self) -> None:
        validate(self)

    def replace(self, **changes: Any) -> MethodConfig:
        """A validated copy with ``changes``."""
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        """JSON-able field values."""
        return describe(self)


@dataclass(frozen=True)
class ZNConfig(MethodConfig):
    """The Ziegler-Nichols scan (eq.(3)) that tunes the trial-1 PID and the fuzzy normalization."""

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
        """Keyword arguments of :func:`agents.pid.ziegler_nichols`."""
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
    """``grid-pid``: the best PID of a gain grid, one trial per point on the task itself."""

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
class ILCConfig(ZNConfig):
    """Grid tuning of a classical ILC on the fuzzy PD loop (paper chromosome, ZN-normalized,
    ZN-PID in trial 1): every grid point runs ``tune_trials`` trials; the lowest last-trial RMS
    wins."""

    ilc_gammas: tuple[float, ...] = setting(
        (5.0, 10.0, 20.0, 40.0, 80.0), "learning gains γ of the ILC grid", unit="1/m", low=0.0
    )
    ilc_leads: tuple[int, ...] = setting(
        (1, 10), "leads δ of the ILC grid", unit="samples", low=0, high=10_000
    )
    tune_trials: int = setting(8, "trials per grid point of the ILC tuning", low=2, high=1000)


@dataclass(frozen=True)
class NOILCConfig(ZNConfig):
    """``noilc``: norm-optimal ILC on the fuzzy PD loop (paper chromosome, ZN-normalized) with an
    impulse response identified from two trials; the relative weight r is grid-tuned."""

    noilc_weights: tuple[float, ...] = setting(
        (1e-3, 1e-2, 1e-1, 1.0), "relative weights r of the NOILC grid", low=0.0, low_open=True
    )
    noilc_taps: int = setting(400, "impulse-response taps of the identified model", low=2)
    noilc_probe: float = setting(
        0.05, "amplitude of the identification PRBS", low=0.0, low_open=True, high=1.0
    )
    noilc_hold: int = setting(10, "samples each PRBS level is held", unit="samples", low=1)
    noilc_cutoff: float = setting(
        20.0, "Q-filter cut-off of the NOILC update (0: none)", unit="Hz", low=0.0
    )
    tune_trials: int = setting(8, "trials per grid point of the ILC tuning", low=2, high=1000)


@dataclass(frozen=True)
class OracleConfig(ZNConfig):
    """``oracle``: the model-access oracle feedforward of the paper-rules fuzzy-PD loop (a local
    optimum found with the noise-free plant: an upper bound of that loop's floor)."""

    oracle_spacing: int = setting(5, "samples between the oracle's basis knots", low=1)
    oracle_delta: float = setting(
        0.01, "finite-difference step of a basis coefficient", low=0.0, low_open=True, high=0.5
    )
    oracle_iterations: int = setting(30, "most Levenberg-Marquardt iterations", low=1)
    oracle_tol: float = setting(
        0.01, "stop when an iteration improves the RMS by less (relative)", low=0.0, high=1.0
    )


@dataclass(frozen=True)
class PILCConfig(ILCConfig):
    """``p-ilc``: P-type (Arimoto) ILC, u^l += γ e(t + δ), grid over γ × δ."""


@dataclass(frozen=True)
class QILCConfig(ILCConfig):
    """``q-ilc``: Q-filtered ILC, u^l = Q[u^l + γ e(t + δ)], grid over γ × cut-off × δ."""

    ilc_cutoffs: tuple[float, ...] = setting(
        (1.0, 2.0, 5.0, 10.0),
        "Q-filter cut-offs of the ILC grid",
        unit="Hz",
        low=0.0,
        low_open=True,
    )
    ilc_order: int = setting(2, "Butterworth order of the Q-filter", low=1, high=10)


@dataclass(frozen=True)
class WStarConfig(MethodConfig):
    """The learning law eq.(5) of every WILC: the gain α and the wavelet filter W*."""

    alpha: float = setting(
        1.0, "WILC learning gain α of eq.(5)", low=0.0, high=2.0, low_open=True, high_open=True
    )
    wavelet: str = setting("db4", "wavelet of W*", choices=_WAVELETS)
    level: int = setting(
        8,
        "decomposition levels of W* (eq.(8)); the trial length limits it further (9 for db4 and "
        "4000 samples)",
        low=1,
        high=30,
    )
    mode: str = setting(WILC_MODE, "boundary extension of W*", choices=MODES)

    def wstar_kwargs(self) -> dict[str, Any]:
        """α and W*'s settings, keyword arguments of :class:`agents.wilc.WaveletILCAgent`."""
        return {
            "alpha": self.alpha,
            "wavelet": self.wavelet,
            "level": self.level,
            "mode": self.mode,
        }


@dataclass(frozen=True)
class WILCConfig(ZNConfig, WStarConfig):
    """``wilc-paper``: the paper's WILC (eq.(4)-(6)) with its own fuzzy rules eq.(24)."""

    first_trial: str = setting(
        "pid", "controller of trial 1: the ZN-PID or the fuzzy PD", choices=("pid", "fuzzy")
    )

    def wilc_kwargs(self) -> dict[str, Any]:
        """Keyword arguments of :meth:`agents.wilc.WILCSpec.from_zn`."""
        return self.wstar_kwargs() | {"first_trial": self.first_trial}


@dataclass(frozen=True)
class WILCGAConfig(WILCConfig):
    """``wilc-ga``: WILC whose fuzzy rules the GA tunes (eq.(22)-(23)) with the same α and W*."""

    ga_generations: int = setting(5, "GA generations after the first", low=0, high=1000)
    ga_population: int = setting(20, "GA population", low=4, high=10_000)
    ga_trials: int = setting(8, "trials per GA fitness evaluation (k of eq.(22))", low=2, high=1000)


@dataclass(frozen=True)
class ForceLoopConfig(ZNConfig):
    """``force-pd``: the force loop alone (:mod:`agents.force_loop`), model-based: its model is
    identified from env runs (:mod:`agents.identify`; the mechanics run uses the ZN-PID). The
    defaults were chosen on dev tasks (docs/precision.md): the derivative filter and the
    dead-band inverse's width on the repeatable dev tasks (what cut the chatter most without
    losing tracking), then ω_n, ω_f on the default task: the lowest loop-alone RMS among the
    pairs whose command stays at most 0.045 RMS above 50 Hz (a margin under 0.05 for what the
    learned profile adds)."""

    force_wn: float = setting(
        90.0, "outer position-loop bandwidth ω_n", unit="rad/s", low=0.0, low_open=True
    )
    force_zeta: float = setting(
        0.8, "outer position-loop damping ζ", low=0.0, low_open=True, high=5.0
    )
    force_wf: float = setting(
        350.0, "inner force-loop bandwidth ω_f", unit="rad/s", low=0.0, low_open=True
    )
    force_tau_v: float = setting(
        6.0e-3, "outer loop's derivative filter", unit="s", low=0.0, high=0.1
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

    def loop_kwargs(self) -> dict[str, float]:
        """Keyword arguments of :func:`agents.force_loop.force_loop`."""
        return {
            "dead_band_width": self.force_dead_band_width,
            "wn": self.force_wn,
            "zeta": self.force_zeta,
            "wf": self.force_wf,
            "tau_v": self.force_tau_v,
            "tau_f": self.force_tau_f,
            "friction_eps": self.force_friction_eps,
        }


@dataclass(frozen=True)
class QILCForceConfig(ForceLoopConfig):
    """``q-ilc-force``: Q-filtered ILC of the force loop's reference force, F^l = Q[F^l + γ e(t +
    δ)], grid over γ × cut-off × δ (every point ``tune_trials`` trials; lowest last-trial RMS)."""

    force_gammas: tuple[float, ...] = setting(
        (2000.0, 4000.0, 8000.0, 16000.0),
        "learning gains γ of the force ILC grid",
        unit="N/m",
        low=0.0,
    )
    force_cutoffs: tuple[float, ...] = setting(
        (10.0, 20.0, 40.0),
        "Q-filter cut-offs of the force ILC grid",
        unit="Hz",
        low=0.0,
        low_open=True,
    )
    force_leads: tuple[int, ...] = setting(
        (5, 10, 20), "leads δ of the force ILC grid", unit="samples", low=0, high=10_000
    )
    ilc_order: int = setting(2, "Butterworth order of the Q-filter", low=1, high=10)
    tune_trials: int = setting(8, "trials per grid point of the ILC tuning", low=2, high=1000)


@dataclass(frozen=True)
class WILCForceConfig(ForceLoopConfig, WStarConfig):
    """``wilc-force``: the paper's learning law eq.(5), F^l += α W*(F^f), on the force loop (the
    outer loop's force demand F^f is what W* filters)."""


@dataclass(frozen=True)
class TFWILCConfig(ForceLoopConfig, WStarConfig):
    """``wilc-tf``: the time-frequency-selective WILC (:class:`agents.wilc.TFWILCAgent`) on the
    force loop: the paper's A_L plus the detail bands J…L where they are consistent over the two
    latest trials. J = 7 was chosen on the default (dev) task: J = 5 diverges, J = 6 and 7
    converge over 30 trials, 7 lowest; the lifted-operator check is in docs/precision.md. The
    gain decay from trial 3 was chosen there too: with a constant α the RMS crept from 0.11 mm
    up to 0.14 mm by trial 100 (the slow growth the check's ρ = 1.017 predicts), with the decay
    from trial 3 or 5 it stayed at 0.11 mm."""

    tf_detail_from: int = setting(
        7, "finest detail band J of the time-frequency W* (J ≤ level)", low=1, high=30
    )
    tf_alpha_decay: int = setting(
        3,
        "trial k0 from which the gain falls as α k0 / k (0: constant α)",
        unit="trials",
        low=0,
        high=100_000,
    )


@dataclass(frozen=True)
class FuzzyPDConfig(ZNConfig):
    """``fuzzy-pd``: the paper's fuzzy PD (rules eq.(24), ZN-normalized) alone; learns nothing.
    The feedback law under every fuzzy-PD learner, and the residual RL's default base."""


#: feedback laws a residual policy can sit on (methods that learn nothing)
RESIDUAL_BASES = ("fuzzy-pd", "zn-pid", "force-pd")


@dataclass(frozen=True)
class RLIOConfig(MethodConfig):
    """What an RL policy observes and how its action becomes the command (:mod:`agents.rl_io`);
    shared by every RL method (``--rl-memory`` sets them all)."""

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

    def check(self, task: Any) -> None:
        """Raise ValueError if a horizon does not fit in ``task``'s trial."""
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
class PPOConfig(RLIOConfig):
    """``ppo``: stable-baselines3 PPO on the env (the ``rl`` extra). The discount is given as a
    horizon in seconds: γ = 1 − (policy step) / horizon, the policy step being dt × rl_repeat.

    The defaults are the Optuna search's choice on the default (dev) task
    (``python -m benchmarks.ppo_search --trials 12 --steps 200000 --eval-trials 10 --workers 2
    --refine 3 --refine-steps 1000000 --refine-seeds 2``, docs/rl.md): 12 settings at 200 k
    steps, the best 3 retrained on 2 fresh seeds at 1 M steps, the lowest mean final RMS kept;
    its 8,388,872 env steps are ``ppo_search_steps``. SB3's own defaults (lr 3e-4, γ 0.99,
    [64, 64] tanh, no gSDE) were this class's defaults before."""

    ppo_steps: int = setting(300_000, "PPO training env steps per seed", low=1)
    ppo_envs: int = setting(8, "PPO parallel envs", low=1, high=4096)
    ppo_lr: float = setting(
        5.570043870283553e-05, "PPO learning rate", low=0.0, low_open=True, high=1.0
    )
    ppo_rollout: int = setting(256, "PPO rollout steps per env and update", low=1)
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
        8_388_872,
        "env steps of the design-time hyperparameter search behind these defaults, added to "
        "every seed's tuning budget",
        low=0,
    )

    def gamma(self, dt: float) -> float:
        """The discount per policy step for sample time ``dt`` [s]."""
        return max(0.0, 1.0 - dt * self.rl_repeat / self.ppo_horizon)

    def sb3_kwargs(self, dt: float = 1.0e-3) -> dict[str, Any]:
        """Keyword arguments of ``stable_baselines3.PPO`` (besides policy, env and seed) for
        sample time ``dt`` [s]."""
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


@dataclass(frozen=True)
class PPOResidualConfig(PPOConfig, ForceLoopConfig):
    """``ppo-residual``: PPO whose action is added to a feedback law's command (residual RL).
    The base is built by its own method with these settings (its ZN scan, its force loop) and
    its env steps are counted.

    The defaults are the Optuna search's choice for the residual on the force loop, on the
    default (dev) task (``python -m benchmarks.ppo_search --trials 12 --steps 200000
    --eval-trials 10 --workers 2 --residual-base force-pd --out
    benchmarks/figures/ppo_search_residual_force``: the best of 12 settings at 200 k steps;
    1,958,496 env steps, ``ppo_search_steps``). The force loop is the default base because the
    search ran on it; ``--residual-base fuzzy-pd`` keeps these hyperparameters."""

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
    ppo_search_steps: int = setting(
        1_958_496,
        "env steps of the design-time hyperparameter search behind these defaults, added to "
        "every seed's tuning budget",
        low=0,
    )
    residual_base: str = setting(
        "force-pd", "feedback law under the residual policy", choices=RESIDUAL_BASES
    )
