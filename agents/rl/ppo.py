"""stable-baselines3 PPO on PneumaticServo-v0 (the ``rl`` extra), on the shared trainer
:func:`agents.rl.sb3.train_sb3`.

Hyperparameters are :class:`~agents.rl.configs.PPOConfig`'s; its defaults come from the Optuna
search of ``benchmarks/ppo_search.py`` on a dev task, whose env steps every PPO row counts
(``ppo_search_steps``). The discount is set as a horizon in seconds (γ = 1 − policy step /
horizon), so it keeps its meaning under action repeat.

A new SB3 algorithm is a module like this one: its configuration (the policy IO's settings and
its own), a training call on :func:`~agents.rl.sb3.train_sb3`, and one ``register_method``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from agents.core.agent import EpisodicAgent
from agents.rl.configs import PPOConfig
from agents.rl.safety import Lagrangian
from agents.rl.sb3 import MixtureVecEnv, PolicyAgent, PolicyVecEnv, TrainResult, train_sb3
from pneumatic_gym.config import TrialConfig

__all__ = [
    "PPO_DEFAULTS",
    "MixtureVecEnv",
    "PPOAgent",
    "PPOResult",
    "PolicyVecEnv",
    "train_ppo",
]

#: SB3 keyword arguments of the default :class:`~agents.rl.configs.PPOConfig` (its fields are
#: the one place the defaults are written)
PPO_DEFAULTS: dict[str, Any] = PPOConfig().sb3_kwargs()
#: a trained PPO policy is a :class:`~agents.rl.sb3.PolicyAgent` (the name saved files and
#: scripts use)
PPOAgent = PolicyAgent
PPOResult = TrainResult


def train_ppo(
    task: TrialConfig | None = None,
    config: PPOConfig | None = None,
    *,
    total_steps: int | None = None,
    n_envs: int | None = None,
    seed: int = 0,
    eval_every_trials: int | None = None,
    base: Callable[[], EpisodicAgent] | None = None,
    tensorboard_log: str | None = None,
    progress: bool = False,
    on_eval: Callable[[int, float], bool] | None = None,
    tasks: Sequence[TrialConfig] | None = None,
    cost: Lagrangian | None = None,
) -> TrainResult:
    """Train PPO with ``config`` (see :func:`agents.rl.sb3.train_sb3`).

    Args:
        task: the task (default: the default task).
        config: PPO's settings (default :class:`~agents.rl.configs.PPOConfig`).
        total_steps: training env steps (default ``config.ppo_steps``).
        n_envs: plants trained side by side (default ``config.ppo_envs``).
        seed: the training seed.
        eval_every_trials: evaluation interval in trials (default ``config.ppo_eval_trials``).
        base: a factory of the residual's feedback law (None: no residual).
        tensorboard_log: a TensorBoard log folder (None: none).
        progress: show a progress bar.
        on_eval: called with (env steps, RMS [m]) after each evaluation; False stops.
        tasks: several tasks at once instead of ``task`` (domain randomization).
        cost: a safe-RL training's Lagrange multiplier (None: none; see
            :func:`agents.rl.sb3.train_sb3`).

    Returns:
        The :class:`~agents.rl.sb3.TrainResult`.
    """
    cfg = PPOConfig() if config is None else config
    dt = (tasks[0] if tasks else task or TrialConfig()).dt
    hp = cfg.sb3_kwargs(dt)
    return train_sb3(
        "PPO",
        hp,
        cfg,
        total_steps=cfg.ppo_steps if total_steps is None else total_steps,
        n_envs=cfg.ppo_envs if n_envs is None else n_envs,
        eval_every_trials=cfg.ppo_eval_trials if eval_every_trials is None else eval_every_trials,
        task=task,
        tasks=tasks,
        seed=seed,
        base=base,
        tensorboard_log=tensorboard_log,
        progress=progress,
        on_eval=on_eval,
        policy_steps_per_update=int(hp["n_steps"]),
        desc="PPO",
        cost=cost,
        stagger=(cfg.ppo_envs if n_envs is None else n_envs) if cfg.ppo_stagger else 1,
    )
