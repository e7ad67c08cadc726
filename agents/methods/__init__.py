"""The built-in rows of the benchmark: every loop, method and alias, registered in one table.

    from agents import methods
    row = methods.get("q-ilc@force-pd")          # or "q-ilc-force", its alias
    built = row.build(task, row.config(ilc_order=3), seed=0)   # task: a TrialConfig
    built.agent, built.tuning_steps, built.info

The order below is the benchmark's order. A row is a loop alone (``force-pd``), a method on its
default loop (``q-ilc`` runs on ``fuzzy-pd``), ``METHOD@LOOP`` or an alias of one; the registry
itself (:mod:`agents.core.registry`) is public, and outside packages add to it.
"""

from __future__ import annotations

from agents.analysis.configs import OracleConfig
from agents.controllers.configs import (
    ForceLoopConfig,
    FuzzyPDConfig,
    GridPIDConfig,
    ObserverLoopConfig,
    ZNPIDConfig,
)
from agents.core.registry import (
    Built,
    Row,
    default_names,
    get,
    get_loop,
    get_method,
    loop_names,
    method_names,
    names,
    register_alias,
    register_loop,
    register_method,
)
from agents.ilc.configs import (
    NOILCConfig,
    PILCConfig,
    QILCConfig,
    TFWILCConfig,
    WILCConfig,
    WILCGAConfig,
)
from agents.methods import learners, loops
from agents.methods.loops import force_model_for, zn_for
from agents.rl.configs import (
    PPOConfig,
    PPOLagrangianConfig,
    PPOResidualConfig,
    PPOResidualILCConfig,
    SACConfig,
    SACResidualConfig,
    TD3Config,
    TD3ResidualConfig,
)

__all__ = [
    "FORCE_LOOP_DEFAULTS",
    "FORCE_PD_DEFAULTS",
    "Built",
    "Row",
    "default_names",
    "force_model_for",
    "get",
    "get_loop",
    "get_method",
    "loop_names",
    "method_names",
    "names",
    "zn_for",
]

#: the learners' defaults on the force loop, where gains are in newtons per metre: the grid and
#: the oracle's step chosen on the default (dev) task when the force loop was added; NOILC's
#: model is the loop's own (chosen on the dev suite against the checked identification)
FORCE_LOOP_DEFAULTS = {
    "p-ilc": {"ilc_gammas": (2000.0, 4000.0, 8000.0, 16000.0), "ilc_leads": (5, 10, 20)},
    "q-ilc": {
        "ilc_gammas": (2000.0, 4000.0, 8000.0, 16000.0),
        "ilc_cutoffs": (10.0, 20.0, 40.0),
        "ilc_leads": (5, 10, 20),
    },
    "noilc": {"noilc_probe": 20.0, "noilc_hold": 40, "noilc_decay": 5, "noilc_model": "loop"},
    "oracle": {"oracle_delta": 0.5},
}
#: the force loop's own: the frozen-ILC residual with half the action's range and a 10 ms
#: action low-pass, chosen on seeds 0-1 of the default (dev) task by a rule set before the
#: runs (within 0.047 above 50 Hz, then the lowest RMS) and checked on seeds 2-9 (docs/rl.md)
FORCE_PD_DEFAULTS = FORCE_LOOP_DEFAULTS | {
    "ppo-residual-ilc": {"rl_residual_scale": 0.1, "rl_action_tau": 0.01},
}

register_loop(
    "zn-pid",
    summary="Ziegler-Nichols PID (eq.(3))",
    config_cls=ZNPIDConfig,
    build=loops.zn_pid,
    default=True,
    cost=2.0,
)
register_loop(
    "grid-pid",
    summary="best PID of a gain grid on the task",
    config_cls=GridPIDConfig,
    build=loops.grid_pid,
    default=True,
    cost=2.0,
)
register_loop(
    "fuzzy-pd",
    summary="the paper's fuzzy PD (eq.(24) rules, ZN-normalized; the ZN-PID is its trial-1 "
    "start-up law under a learner)",
    config_cls=FuzzyPDConfig,
    build=loops.fuzzy_pd,
    default=True,
)
register_method(
    "p-ilc",
    summary="P-type ILC, grid-tuned",
    config_cls=PILCConfig,
    build=learners.p_ilc,
    check=learners.check_ilc,
    takes_loop=True,
    default_loop="fuzzy-pd",
    default=True,
    cost=2.5,
)
register_method(
    "q-ilc",
    summary="Q-filtered ILC, grid-tuned",
    config_cls=QILCConfig,
    build=learners.q_ilc,
    check=learners.check_ilc,
    takes_loop=True,
    default_loop="fuzzy-pd",
    default=True,
    cost=4.0,
)
register_method(
    "noilc",
    summary="norm-optimal ILC, identified lifted model",
    config_cls=NOILCConfig,
    build=learners.noilc,
    check=learners.check_noilc,
    takes_loop=True,
    default_loop="fuzzy-pd",
    default=True,
)
register_method(
    "wilc",
    summary="WILC, the paper's learning law eq.(5) with W*",
    config_cls=WILCConfig,
    build=learners.wilc,
    check=learners.check_wavelet,
    takes_loop=True,
    default_loop="fuzzy-pd",
    family="wilc",
)
register_alias("wilc-paper", "wilc@fuzzy-pd", default=True)
register_method(
    "wilc-ga",
    summary="WILC + fuzzy PD with GA-tuned rules (eq.(22)-(23))",
    config_cls=WILCGAConfig,
    build=learners.wilc_ga,
    check=learners.check_wavelet,
    family="wilc",
    default=True,
    cost=8.0,
)
register_loop(
    "force-pd",
    summary="force loop: position PD over a pressure-force loop, identified model",
    config_cls=ForceLoopConfig,
    build=loops.force_pd,
    learner_defaults=FORCE_PD_DEFAULTS,
    unit="N",
    default=True,
    modelled=True,
)
register_alias("q-ilc-force", "q-ilc@force-pd", default=True)
register_loop(
    "observer-pd",
    summary="observer loop: the force loop's inner loop, its outer PD on a Kalman filter's "
    "estimate (position, velocity, friction), identified model",
    config_cls=ObserverLoopConfig,
    build=loops.observer_pd,
    learner_defaults=FORCE_LOOP_DEFAULTS,
    unit="N",
    modelled=True,
)
register_alias("wilc-force", "wilc@force-pd", default=True)
register_method(
    "wilc-tf",
    summary="time-frequency-selective WILC",
    config_cls=TFWILCConfig,
    build=learners.wilc,
    check=learners.check_tf,
    takes_loop=True,
    default_loop="force-pd",
    family="wilc",
    default=True,
)
register_method(
    "ppo",
    summary="stable-baselines3 PPO (rl extra)",
    config_cls=PPOConfig,
    build=learners.ppo,
    check=learners.check_plain_rl,
    learns=False,
    family="rl",
    default=True,
    cost=100.0,
)
register_method(
    "ppo-lagrangian",
    summary="PPO with the measured constraint cost as a Lagrangian penalty (safe RL, rl extra)",
    config_cls=PPOLagrangianConfig,
    build=learners.ppo_lagrangian,
    check=learners.check_plain_rl,
    learns=False,
    family="rl",
    cost=100.0,
)
register_method(
    "ppo-residual",
    summary="PPO residual on a feedback loop (rl extra)",
    config_cls=PPOResidualConfig,
    build=learners.ppo_residual,
    check=learners.check_rl,
    learns=False,
    takes_loop=True,
    default_loop="force-pd",
    family="rl",
    default=True,
    cost=110.0,
)
register_method(
    "ppo-residual-ilc",
    summary="PPO residual on a loop plus an ILC's feedforward, learned on it and frozen "
    "(NOILC by default; rl extra)",
    config_cls=PPOResidualILCConfig,
    build=learners.ppo_residual,
    check=learners.check_rl,
    learns=False,
    takes_loop=True,
    default_loop="observer-pd",
    family="rl",
    cost=120.0,
)
register_method(
    "sac",
    summary="stable-baselines3 SAC (rl extra)",
    config_cls=SACConfig,
    build=learners.sac,
    check=learners.check_plain_rl,
    learns=False,
    family="rl",
    cost=100.0,
)
register_method(
    "sac-residual",
    summary="SAC residual on a feedback loop (rl extra)",
    config_cls=SACResidualConfig,
    build=learners.sac_residual,
    check=learners.check_rl,
    learns=False,
    takes_loop=True,
    default_loop="force-pd",
    family="rl",
    cost=110.0,
)
register_method(
    "td3",
    summary="stable-baselines3 TD3 (rl extra)",
    config_cls=TD3Config,
    build=learners.td3,
    check=learners.check_plain_rl,
    learns=False,
    family="rl",
    cost=100.0,
)
register_method(
    "td3-residual",
    summary="TD3 residual on a feedback loop (rl extra)",
    config_cls=TD3ResidualConfig,
    build=learners.td3_residual,
    check=learners.check_rl,
    learns=False,
    takes_loop=True,
    default_loop="force-pd",
    family="rl",
    cost=110.0,
)
register_method(
    "oracle",
    summary="model-access oracle feedforward of a loop (upper bound, not a learner)",
    config_cls=OracleConfig,
    build=learners.oracle,
    check=learners.check_oracle,
    learns=False,
    takes_loop=True,
    default_loop="fuzzy-pd",
    family="oracle",
    model_access=True,
    applies=learners.repeatable,
)
