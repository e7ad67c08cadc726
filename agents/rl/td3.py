"""stable-baselines3 TD3 on PneumaticServo-v0 (the ``rl`` extra), on the shared trainer
:func:`agents.rl.sb3.train_sb3`: the second off-policy row, beside SAC.

Hyperparameters are :class:`~agents.rl.configs.TD3Config`'s: SB3's TD3 defaults with SAC's
layout (plants side by side, action hold, updates per sample) and a Gaussian exploration noise,
set by reasoning (not searched). The discount is a horizon in seconds, as PPO's.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from agents.core.agent import EpisodicAgent
from agents.rl.configs import TD3Config
from agents.rl.sb3 import TrainResult, train_off_policy
from pneumatic_gym.config import TrialConfig

__all__ = ["train_td3"]


def train_td3(
    task: TrialConfig | None = None,
    config: TD3Config | None = None,
    *,
    total_steps: int | None = None,
    seed: int = 0,
    base: Callable[[], EpisodicAgent] | None = None,
    tensorboard_log: str | None = None,
    progress: bool = False,
    on_eval: Callable[[int, float], bool] | None = None,
    tasks: Sequence[TrialConfig] | None = None,
) -> TrainResult:
    """Train TD3 with ``config`` (see :func:`agents.rl.sb3.train_sb3`).

    Args:
        task: the task (default: the default task).
        config: TD3's settings (default :class:`~agents.rl.configs.TD3Config`).
        total_steps: training env steps (default ``config.td3_steps``).
        seed: the training seed.
        base: a factory of the residual's feedback law (None: no residual); given one,
            ``config.td3_stagger`` must be False.
        tensorboard_log: a TensorBoard log folder (None: none).
        progress: show a progress bar.
        on_eval: called with (env steps, RMS [m]) after each evaluation; False stops.
        tasks: several tasks at once instead of ``task`` (domain randomization).

    Returns:
        The :class:`~agents.rl.sb3.TrainResult`.
    """
    return train_off_policy(
        "TD3",
        TD3Config() if config is None else config,
        total_steps=total_steps,
        seed=seed,
        task=task,
        tasks=tasks,
        base=base,
        tensorboard_log=tensorboard_log,
        progress=progress,
        on_eval=on_eval,
    )
