"""The RL baseline: stable-baselines3 PPO on PneumaticServo-v0 (needs the ``rl`` extra).

* :class:`~pneumatic_gym.sb3.SB3VecEnv` (in the env package): the SB3 ``VecEnv`` over the
  native vector env that PPO trains on.
* :func:`train_ppo`: PPO with ``VecNormalize`` (observations and rewards), evaluated during
  training on fresh deterministic trials (RMS vs env steps); TensorBoard logs when installed.
* :class:`PPOAgent`: a trained policy as an :class:`~agents.base.EpisodicAgent`, so the same
  trial runner evaluates it (deterministic actions, frozen normalization statistics).

The observation already holds what PPO needs to anticipate the reference: the next target
y_d(k+1) and the trial phase k/N, and since the reference is the same every trial the phase
determines the whole future of y_d. Action repeat is not offered: it was not tried, and it
would coarsen the 1 ms loop every other controller here runs at.

Hyperparameters (:class:`~agents.configs.PPOConfig`, :data:`PPO_DEFAULTS`): SB3's PPO
defaults, which are the PPO paper's MuJoCo settings (Schulman et al. 2017: lr 3e-4, GAE λ 0.95,
γ 0.99, clip 0.2, 10 epochs), with the rollout split over 8 envs (8 × 512 = 4096 steps per
update), minibatch 256, a [64, 64] tanh MLP as in the paper, and log-std initialised at −1
(σ ≈ 0.37 of the [-1, 1] command) so early exploration does not slam the valve.

Saved models are SB3's own zip (it stores parts of the model with cloudpickle, so **load only
files you trust**) plus the observation-normalization statistics in a plain ``.npz`` (no pickle).
"""

from __future__ import annotations

import os
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from agents.base import EpisodicAgent, run_trials, trial_seeds
from agents.configs import PPOConfig
from pneumatic_gym.config import TrialConfig
from pneumatic_gym.sb3 import SB3VecEnv

try:  # the extra: clear message when missing
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize
except ImportError as exc:  # pragma: no cover - exercised only without the extra
    raise ImportError(
        "the RL baseline needs stable-baselines3 and torch: pip install torch==2.13.0 -e '.[rl]'"
    ) from exc

__all__ = ["PPO_DEFAULTS", "PPOAgent", "PPOResult", "SB3VecEnv", "train_ppo"]

#: SB3 keyword arguments of the default :class:`~agents.configs.PPOConfig` (its fields are the
#: one place the defaults are written)
PPO_DEFAULTS: dict[str, Any] = PPOConfig().sb3_kwargs()


class PPOAgent(EpisodicAgent):
    """A trained PPO policy as an episodic agent: deterministic actions on observations
    normalized with the frozen ``VecNormalize`` statistics (``obs_rms``, ``clip_obs``)."""

    name = "PPO"

    def __init__(
        self,
        model: PPO,
        obs_mean: np.ndarray,
        obs_var: np.ndarray,
        clip_obs: float = 10.0,
        epsilon: float = 1e-8,
    ) -> None:
        self.model = model
        self.obs_mean = np.asarray(obs_mean, dtype=np.float64)
        self.obs_var = np.asarray(obs_var, dtype=np.float64)
        self.clip_obs, self.epsilon = float(clip_obs), float(epsilon)

    @classmethod
    def from_training(cls, model: PPO, vecnorm: VecNormalize) -> PPOAgent:
        return cls(
            model,
            vecnorm.obs_rms.mean.copy(),
            vecnorm.obs_rms.var.copy(),
            vecnorm.clip_obs,
            vecnorm.epsilon,
        )

    def act(self, obs: np.ndarray, info: Mapping[str, np.ndarray]) -> np.ndarray:
        z = np.clip(
            (obs - self.obs_mean) / np.sqrt(self.obs_var + self.epsilon),
            -self.clip_obs,
            self.clip_obs,
        ).astype(np.float32)
        action, _ = self.model.predict(z, deterministic=True)
        return np.asarray(action, dtype=np.float32).reshape(len(obs), 1)

    def save(self, path: str | os.PathLike[str]) -> None:
        """``path``.zip (SB3 format) and ``path``.norm.npz (normalization statistics, no
        pickle); the directory is created."""
        p = Path(path)
        p.parent.mkdir(parents=True, exist_ok=True)
        self.model.save(str(p.with_suffix(".zip")))
        tmp = p.with_suffix(".norm.tmp.npz")
        np.savez(
            tmp,
            mean=self.obs_mean,
            var=self.obs_var,
            clip_obs=self.clip_obs,
            epsilon=self.epsilon,
            version=1,
        )
        os.replace(tmp, p.with_suffix(".norm.npz"))

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> PPOAgent:
        """Load what :meth:`save` wrote. The zip is SB3's (it uses pickle: trusted files only)."""
        p = Path(path)
        for f in (p.with_suffix(".zip"), p.with_suffix(".norm.npz")):
            if not f.is_file():
                raise FileNotFoundError(f"no saved PPO file {f}")
        with np.load(p.with_suffix(".norm.npz"), allow_pickle=False) as z:
            if int(z["version"]) != 1:
                raise ValueError(f"unknown PPO normalization file version {int(z['version'])}")
            mean, var = z["mean"], z["var"]
            clip_obs, eps = float(z["clip_obs"]), float(z["epsilon"])
        model = PPO.load(str(p.with_suffix(".zip")), device="cpu")
        if mean.shape != model.observation_space.shape:
            raise ValueError(
                f"normalization shape {mean.shape} does not match the model's "
                f"observation space {model.observation_space.shape}"
            )
        return cls(model, mean, var, clip_obs, eps)


@dataclass
class PPOResult:
    """Outcome of :func:`train_ppo`: the agent, env steps trained, wall time, and the
    evaluation curve (env steps, RMS [m] of a fresh deterministic trial)."""

    agent: PPOAgent
    env_steps: int
    wall_time: float
    curve: list[tuple[int, float]] = field(default_factory=list)
    hyperparameters: dict[str, Any] = field(default_factory=dict)


class _EvalCallback(BaseCallback):
    """Every ``every`` env steps: one deterministic trial on a fresh env, RMS recorded."""

    def __init__(
        self,
        vecnorm: VecNormalize,
        task: TrialConfig,
        every: int,
        seed: int,
        progress: Any,
    ) -> None:
        super().__init__()
        self.vecnorm, self.every = vecnorm, every
        self.seed, self.progress = (
            seed,
            progress if progress is not None and not progress.disable else None,
        )
        self.curve: list[tuple[int, float]] = []
        self._next = 0
        self._eval_env = gym.make("PneumaticServo-v0", config=task)

    def evaluate(self) -> float:
        agent = PPOAgent.from_training(self.model, self.vecnorm)  # type: ignore[arg-type]
        seeds = trial_seeds(self.seed, 1, 1, 0xE7A1, len(self.curve))
        hist = run_trials(self._eval_env, agent, 1, seed=seeds, keep="none")
        return float(hist.rms_true[0, 0])

    def _on_step(self) -> bool:
        t = self.num_timesteps
        if self.progress is not None:
            self.progress.update(t - self.progress.n)  # rate-limited by the bar itself
        if t >= self._next:
            self.curve.append((t, self.evaluate()))
            self._next = t + self.every
            if self.progress is not None:
                self.progress.set_postfix(rms_mm=f"{1e3 * self.curve[-1][1]:.2f}", refresh=False)
        return True


def train_ppo(
    task: TrialConfig | None = None,
    *,
    total_steps: int = 200_000,
    n_envs: int = 8,
    seed: int = 0,
    eval_every_trials: int = 25,
    hyperparameters: Mapping[str, Any] | None = None,
    tensorboard_log: str | None = None,
    progress: bool = False,
) -> PPOResult:
    """Train PPO on ``task`` (default: the default task) for ``total_steps`` env steps.

    Every ``eval_every_trials`` trials' worth of training env steps (and once at the start and
    the end) the policy runs one fresh deterministic trial (not counted in ``env_steps``:
    evaluation, not training); the interval does not depend on the budget, so a tiny budget is
    evaluated twice, not hundreds of times. TensorBoard logs go to
    ``tensorboard_log`` when given and tensorboard is installed. One torch thread (MLP
    policies run best on CPU that way).
    """
    import torch

    if total_steps < 1 or n_envs < 1 or eval_every_trials < 1:
        raise ValueError("total_steps, n_envs and eval_every_trials must be positive")
    torch.set_num_threads(1)
    hp = {**PPO_DEFAULTS, **dict(hyperparameters or {})}
    task = TrialConfig() if task is None else task
    vec = SB3VecEnv(n_envs, config=task)
    vec.seed(seed)
    vecnorm = VecNormalize(
        VecMonitor(vec), norm_obs=True, norm_reward=True, clip_obs=10.0, gamma=hp["gamma"]
    )
    if tensorboard_log is not None:
        try:
            import tensorboard  # noqa: F401
        except ImportError:
            tensorboard_log = None
    model = PPO(
        "MlpPolicy",
        vecnorm,
        seed=seed,
        device="cpu",
        verbose=0,
        tensorboard_log=tensorboard_log,
        **hp,
    )
    from agents.progress import bar as progress_bar

    per_update = n_envs * int(hp["n_steps"])  # SB3 learns in whole rollouts
    bar = progress_bar(
        total=-(-total_steps // per_update) * per_update, desc="PPO", unit="step", enabled=progress
    )
    cb = _EvalCallback(vecnorm, task, eval_every_trials * task.n_steps, seed, bar)
    t0 = time.perf_counter()
    model.learn(total_timesteps=total_steps, callback=cb)
    wall = time.perf_counter() - t0
    cb.curve.append((int(model.num_timesteps), cb.evaluate()))
    bar.close()
    return PPOResult(
        PPOAgent.from_training(model, vecnorm), int(model.num_timesteps), wall, cb.curve, hp
    )
