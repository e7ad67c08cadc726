"""stable-baselines3 SAC on PneumaticServo-v0 (the ``rl`` extra), on the shared trainer
:func:`agents.rl.sb3.train_sb3`: the off-policy row beside PPO.

Hyperparameters are :class:`~agents.rl.configs.SACConfig`'s: SB3's SAC defaults but for the
updates per sample, the action repeat and the plants side by side, set by reasoning (not
searched). The discount is a horizon in seconds, as PPO's.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from agents.core.agent import EpisodicAgent
from agents.rl.configs import SACConfig
from agents.rl.sb3 import TrainResult, train_off_policy
from pneumatic_gym.config import TrialConfig

__all__ = ["train_sac"]


def train_sac(
    task: TrialConfig | None = None,
    config: SACConfig | None = None,
    *,
    total_steps: int | None = None,
    seed: int = 0,
    base: Callable[[], EpisodicAgent] | None = None,
    tensorboard_log: str | None = None,
    progress: bool = False,
    on_eval: Callable[[int, float], bool] | None = None,
    tasks: Sequence[TrialConfig] | None = None,
) -> TrainResult:
    """Train SAC with ``config`` (see :func:`agents.rl.sb3.train_sb3`).

    Args:
        task: the task (default: the default task).
        config: SAC's settings (default :class:`~agents.rl.configs.SACConfig`).
        total_steps: training env steps (default ``config.sac_steps``).
        seed: the training seed.
        base: a factory of the residual's feedback law (None: no residual); given one,
            ``config.sac_stagger`` must be False.
        tensorboard_log: a TensorBoard log folder (None: none).
        progress: show a progress bar.
        on_eval: called with (env steps, RMS [m]) after each evaluation; False stops.
        tasks: several tasks at once instead of ``task`` (domain randomization).

    Returns:
        The :class:`~agents.rl.sb3.TrainResult`.
    """
    return train_off_policy(
        "SAC",
        SACConfig() if config is None else config,
        total_steps=total_steps,
        seed=seed,
        task=task,
        tasks=tasks,
        base=base,
        tensorboard_log=tensorboard_log,
        progress=progress,
        on_eval=on_eval,
    )
