"""A cross-trial learner: an RL policy whose step is one trial and whose action is the next
trial's feedforward correction, so what it learns is a learning law (an ILC) rather than a
feedback law.

The trial is cut into windows of ``ct_window`` seconds; the policy is **local and shared**: for
window j of plant b it sees the last trial's measured error, the loop's feedback part u^f and the
learned profile u^l, each as window means over windows j − w … j + w (``ct_neighbours`` = w),
and outputs one number a_j ∈ [-1, 1]. The correction is a_j · ``ct_gain`` · s_b at the window's
centre, linearly interpolated between centres, added to u^l (eq.(4)'s learned part). s_b is the
plant's own trial-1 RMS of u^f (in the loop's units), and the error features are divided by its
trial-1 measured RMS, so one policy applies to tasks of any size; every window of every plant
is a sample of the same policy (parameter sharing), which makes a trial of B plants B · M
transitions and lets a law learned on some tasks run on others. The reward of window j is
−(mean over windows j and j + 1 of the next trial's normalized measured error squared): its
correction acts on that window and, through the loop's lag, the next.

* :class:`WindowBasis`: the windows' means and the interpolation back to samples.
* :class:`CrossTrialVecEnv`: the training env (an SB3 ``VecEnv``; one transition per window and
  trial), over several tasks' rigs and loops; episodes of ``ct_trials`` trials from u^l = 0.
* :class:`CrossTrialAgent`: the trained law on a loop (a
  :class:`~agents.ilc.law.FeedbackILCAgent`), for :func:`~agents.core.agent.run_trials`.
* :func:`train_cross_trial`: PPO on that env.

Why not an SB3 multi-agent wrapper: SB3 has none; a window is one env of a ``VecEnv`` here, which
is what parameter sharing over identical agents amounts to. Needs the rl extra to import.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.vec_env import VecEnv

from agents.core.agent import Actuator, Feedback, run_trials, trial_seeds
from agents.core.rig import Rig
from agents.ilc.law import FeedbackILCAgent, FixedFeedforward
from agents.rl.configs import CrossTrialConfig

__all__ = [
    "CrossTrialAgent",
    "CrossTrialVecEnv",
    "LoopParts",
    "TrainedLaw",
    "WindowBasis",
    "local_features",
    "train_cross_trial",
]

#: features per window and signal (error, u^f, u^l) are clipped to ± this
_CLIP = 10.0


class WindowBasis:
    """Windows of ``window`` seconds over a trial of ``n_steps`` samples: their means and the
    linear interpolation of window values back to samples.

    Args:
        n_steps: the trial's command samples N, ≥ 2.
        dt: the sample time [s].
        window: the window length [s]; the trial holds M = max(2, round(N dt / window))
            windows of (nearly) equal length.
    """

    def __init__(self, n_steps: int, dt: float, window: float) -> None:
        m = max(2, round(n_steps * dt / window))
        self.n_steps, self.m = int(n_steps), m
        self.edges = np.linspace(0, n_steps, m + 1).round().astype(int)
        self.centres = 0.5 * (self.edges[:-1] + self.edges[1:] - 1)
        self._idx = np.repeat(np.arange(m), np.diff(self.edges))
        self._count = np.diff(self.edges).astype(float)

    def means(self, x: np.ndarray) -> np.ndarray:
        """Window means of a signal.

        Args:
            x: float[B, N] (or [B, N + 1]: the trailing sample is dropped), any unit.

        Returns:
            float[B, M] the windows' means, in x's unit.
        """
        x = np.asarray(x, dtype=float)[:, : self.n_steps]
        out = np.zeros((x.shape[0], self.m))
        np.add.at(out.T, self._idx, x.T)
        return out / self._count

    def expand(self, a: np.ndarray) -> np.ndarray:
        """Samples of window values: linear between the windows' centres, held beyond the
        first and last.

        Args:
            a: float[B, M] one value per window, any unit.

        Returns:
            float[B, N] the samples, in a's unit.
        """
        t = np.arange(self.n_steps)
        return np.stack([np.interp(t, self.centres, row) for row in np.asarray(a, float)])


def local_features(signals: Sequence[np.ndarray], w: int) -> np.ndarray:
    """Each window's neighbourhood as one feature row, clipped to ±10.

    Args:
        signals: S signals float[B, M] (normalized window means).
        w: windows on each side, ≥ 0 (the trial's first and last window are repeated beyond
            its ends).

    Returns:
        float32[B · M, S · (2w + 1)]: row b · M + j holds windows j − w … j + w of each
        signal in turn.
    """
    rows = []
    for s in signals:
        pad = np.pad(np.asarray(s, float), ((0, 0), (w, w)), mode="edge")
        m = s.shape[1]
        rows.append(np.stack([pad[:, i : i + m] for i in range(2 * w + 1)], axis=-1))
    feats = np.concatenate(rows, axis=-1)  # [B, M, S(2w+1)]
    return np.clip(feats.reshape(-1, feats.shape[-1]), -_CLIP, _CLIP).astype(np.float32)


@dataclass
class LoopParts:
    """What the learner needs of a built loop (:class:`agents.core.registry.Loop`'s fields).

    Attributes:
        feedback: ``feedback(B)``, the loop's feedback law for B plants.
        actuator: ``actuator(B)``, its inner loop, or None.
        u_max: bound of the learned profile in the loop's units.
    """

    feedback: Callable[[int], Feedback]
    actuator: Callable[[int], Actuator] | None
    u_max: float


class _Law:
    """The policy's side of a trial: features from a trial's window means, scales from trial 1,
    the correction from actions (shared by the env and the agent, so both see the same law)."""

    def __init__(self, basis: WindowBasis, cfg: CrossTrialConfig, batch: int) -> None:
        self.basis, self.cfg, self.batch = basis, cfg, batch
        self.e_scale = np.ones(batch)
        self.u_scale = np.ones(batch)

    def observe(self, u_l: np.ndarray, u_f: np.ndarray, e: np.ndarray, first: bool) -> np.ndarray:
        """Features of a finished trial (its u^l, u^f float[B, N], e float[B, N+1] [m]);
        ``first``: the episode's trial 1 sets the scales."""
        uf_w = self.basis.means(u_f)
        e_w = self.basis.means(e[:, 1:])  # the errors the commands 0…N-1 led to
        if first:
            self.e_scale = np.maximum(np.sqrt(np.mean(e[:, 1:] ** 2, axis=1)), 1e-6)
            self.u_scale = np.maximum(np.sqrt(np.mean(u_f**2, axis=1)), 1e-9)
        self.e_norm = e_w / self.e_scale[:, None]
        s = self.u_scale[:, None]
        return local_features(
            [self.e_norm, uf_w / s, self.basis.means(u_l) / s], self.cfg.ct_neighbours
        )

    def reward(self) -> np.ndarray:
        """float[B · M]: −(the mean of windows j and j + 1 of the normalized error squared)."""
        sq = self.e_norm**2
        nxt = np.concatenate([sq[:, 1:], sq[:, -1:]], axis=1)
        return (-0.5 * (sq + nxt)).reshape(-1).astype(np.float32)

    def correct(self, u_l: np.ndarray, actions: np.ndarray, u_max: float) -> np.ndarray:
        """The next profile: u^l + interp(a · ct_gain · s_b), clipped to ±u_max."""
        a = np.clip(np.asarray(actions, float).reshape(self.batch, self.basis.m), -1.0, 1.0)
        step = self.basis.expand(a * self.cfg.ct_gain * self.u_scale[:, None])
        return np.clip(u_l + step, -u_max, u_max)


class CrossTrialAgent(FeedbackILCAgent):
    """A trained cross-trial law on a loop: after every trial, u^l ← u^l + the policy's
    correction (deterministic). Trial 1 is the loop alone (u^l = 0), as every learner's.

    Args:
        policy: maps features float[B · M, d] to actions float[B · M] (deterministic).
        config: the law's settings (window, neighbours, gain).
        feedback: the loop's feedback law (for B plants).
        n_steps: the trial's samples N (sets the windows).
        dt: the sample time [s].
        kwargs: :class:`~agents.ilc.law.FeedbackILCAgent`'s keywords (``u_max``,
            ``actuator``).
    """

    name = "cross-trial RL"

    def __init__(
        self,
        policy: Callable[[np.ndarray], np.ndarray],
        config: CrossTrialConfig,
        feedback: Feedback,
        *,
        n_steps: int,
        dt: float,
        **kwargs: Any,
    ) -> None:
        super().__init__(feedback, **kwargs)
        self.policy, self.cfg = policy, config
        self.basis = WindowBasis(n_steps, dt, config.ct_window)
        self._law: _Law | None = None

    @classmethod
    def load(
        cls,
        path: str,
        config: CrossTrialConfig,
        feedback: Feedback,
        *,
        n_steps: int,
        dt: float,
        **kwargs: Any,
    ) -> CrossTrialAgent:
        """A law saved by :func:`train_cross_trial`'s model (``model.save``; the benchmark's
        ``seedN.zip``) as an agent on a loop.

        Args:
            path: the saved SB3 PPO model (``.zip``).
            config: the settings it was trained with (window, neighbours, gain).
            feedback: the loop's feedback law.
            n_steps: the trial's samples N.
            dt: the sample time [s].
            kwargs: :class:`~agents.ilc.law.FeedbackILCAgent`'s keywords.

        Returns:
            The agent, its profile at zero.

        Raises:
            ValueError: the model's features do not match ``config.ct_neighbours``.
        """
        from stable_baselines3 import PPO

        model = PPO.load(path, device="cpu")
        d = 3 * (2 * config.ct_neighbours + 1)
        if model.observation_space.shape != (d,):
            raise ValueError(
                f"the model at {path} takes {model.observation_space.shape} features, "
                f"ct_neighbours = {config.ct_neighbours} gives ({d},)"
            )
        return cls(_deterministic(model), config, feedback, n_steps=n_steps, dt=dt, **kwargs)

    def update(self, u_l: np.ndarray, u_f: np.ndarray, e: np.ndarray) -> np.ndarray:
        if self._law is None or self._law.batch != u_l.shape[0]:
            self._law = _Law(self.basis, self.cfg, u_l.shape[0])
        feats = self._law.observe(u_l, u_f, e, first=self.trials_done == 0)
        return self._law.correct(u_l, self.policy(feats), self.u_max)


class _Group:
    """One task's B plants in the training env: its rig's vector env, its loop, its law."""

    def __init__(self, rig: Rig, loop: LoopParts, cfg: CrossTrialConfig, seed: int) -> None:
        task = rig  # the rig answers the trial's n_steps and dt
        self.rig, self.loop, self.cfg, self.seed = rig, loop, cfg, seed
        self.b = cfg.ct_plants
        self.basis = WindowBasis(task.n_steps, task.dt, cfg.ct_window)
        self.venv = rig.vector_env(self.b)
        self.agent = FixedFeedforward(
            loop.feedback(self.b),
            np.zeros((self.b, task.n_steps)),
            actuator=None if loop.actuator is None else loop.actuator(self.b),
            u_max=loop.u_max,
        )
        self.law = _Law(self.basis, cfg, self.b)
        self.trial = 0  # trials of this episode done
        self.count = 0  # trials of this group ever run (their noise seeds)
        self.rms: list[np.ndarray] = []  # measured RMS per trial of the episode, float[B]
        self.last_ratio: np.ndarray | None = None  # the last ended episode's last/first RMS

    @property
    def n(self) -> int:
        return self.b * self.basis.m

    def run(self) -> np.ndarray:
        """Run one trial at the current profile; returns its features."""
        seeds = trial_seeds(self.seed, 1, self.b, 0xC7, self.count)
        u_l = self.agent.u_l.copy()
        hist = run_trials(self.venv, self.agent, 1, seed=seeds, keep="last")
        rec = hist.records[-1]
        self.count += 1
        self.trial += 1
        self.rms.append(rec.rms_meas.copy())
        return self.law.observe(u_l, rec.efforts["u_f"], rec.error, first=self.trial == 1)

    def restart(self) -> np.ndarray:
        """End the episode (its last-over-first measured RMS kept in ``last_ratio``) and run
        a fresh trial 1 at u^l = 0; returns its features."""
        if len(self.rms) >= 2:
            self.last_ratio = self.rms[-1] / np.maximum(self.rms[0], 1e-12)
        self.agent.u_l = np.zeros_like(self.agent.u_l)
        self.trial, self.rms = 0, []
        return self.run()


class CrossTrialVecEnv(VecEnv):
    """The training env, an SB3 ``VecEnv`` of Σ_t B · M_t windows over the tasks' groups: one
    step applies every window's action, runs one trial of every plant (counted by its task's
    rig) and returns the windows' features and rewards. After ``ct_trials`` trials every
    window's episode ends (a time limit: ``TimeLimit.truncated``) and the profiles restart at
    zero with a fresh trial 1.

    Args:
        rigs: the training tasks' rigs.
        loops: each task's built loop.
        config: the law's settings.
        seed: the noise seed of the trials.
    """

    render_mode = None

    def __init__(
        self, rigs: Sequence[Rig], loops: Sequence[LoopParts], config: CrossTrialConfig, seed: int
    ) -> None:
        if len(rigs) != len(loops) or not rigs:
            raise ValueError("give one loop per rig, and at least one rig")
        self.cfg = config
        self.groups = [
            _Group(r, lp, config, seed + 7919 * i)
            for i, (r, lp) in enumerate(zip(rigs, loops, strict=True))
        ]
        d = 3 * (2 * config.ct_neighbours + 1)
        super().__init__(
            sum(g.n for g in self.groups),
            spaces.Box(-_CLIP, _CLIP, (d,), np.float32),
            spaces.Box(-1.0, 1.0, (1,), np.float32),
        )
        self._actions = np.zeros(self.num_envs, np.float32)

    def reset(self) -> np.ndarray:
        return np.concatenate([g.restart() for g in self.groups])

    def step_async(self, actions: np.ndarray) -> None:
        """Keep the windows' actions for the next :meth:`step_wait`.

        Args:
            actions: float[num_envs] or [num_envs, 1] actions in [-1, 1], groups in task
                order, plants then windows within a group.
        """
        self._actions = np.asarray(actions, np.float32).reshape(-1)

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        obs, rew, done, infos = [], [], [], []
        i = 0
        for g in self.groups:
            a = self._actions[i : i + g.n]
            i += g.n
            g.agent.u_l = g.law.correct(g.agent.u_l, a, g.loop.u_max)
            o = g.run()
            r = g.law.reward()
            end = g.trial >= self.cfg.ct_trials
            if end:
                infos += [{"TimeLimit.truncated": True, "terminal_observation": x} for x in o]
                o = g.restart()
            else:
                infos += [{} for _ in range(g.n)]
            obs.append(o)
            rew.append(r)
            done.append(np.full(g.n, end))
        return np.concatenate(obs), np.concatenate(rew), np.concatenate(done), infos

    def close(self) -> None:
        for g in self.groups:
            g.venv.close()

    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        return [getattr(self, attr_name)] * len(list(self._get_indices(indices)))

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        raise AttributeError(f"CrossTrialVecEnv has no per-window attribute {attr_name!r}")

    def env_method(self, method_name: str, *args: Any, indices: Any = None, **kw: Any) -> list:
        """Refused: a window has no env of its own.

        Args:
            method_name: the method asked for.
            args: its arguments.
            indices: the windows.
            kw: its keyword arguments.

        Raises:
            AttributeError: always.
        """
        raise AttributeError(f"CrossTrialVecEnv has no per-window method {method_name!r}")

    def env_is_wrapped(self, wrapper_class: Any, indices: Any = None) -> list[bool]:
        """No window is wrapped.

        Args:
            wrapper_class: the wrapper asked about.
            indices: the windows (None: all).

        Returns:
            False per window.
        """
        return [False] * len(list(self._get_indices(indices)))

    def seed(self, seed: int | None = None) -> list[int | None]:  # type: ignore[override]
        return [None] * self.num_envs  # the trials' seeds are the constructor's


@dataclass
class TrainedLaw:
    """Outcome of :func:`train_cross_trial`.

    Attributes:
        policy: features float[K, d] → deterministic actions float[K].
        model: the SB3 PPO model.
        env_steps: env steps of the training trials (every plant, every sample).
        wall_time: the training's wall time [s].
        curve: per update: (training env steps so far, mean over the groups and plants of the
            measured RMS at the episode's last trial over the first trial's), from the
            episodes that ended during the update.
    """

    policy: Callable[[np.ndarray], np.ndarray]
    model: Any
    env_steps: int
    wall_time: float
    curve: list[tuple[int, float]] = field(default_factory=list)


def train_cross_trial(
    rigs: Sequence[Rig],
    loops: Sequence[LoopParts],
    config: CrossTrialConfig | None = None,
    *,
    seed: int = 0,
    progress: Callable[[str], None] | None = None,
) -> TrainedLaw:
    """Train the cross-trial law with PPO on the tasks' rigs (their env steps counted there)
    for ``config.ct_episodes`` episodes of ``ct_trials`` trials per task.

    Args:
        rigs: the training tasks' rigs.
        loops: each task's built loop (:class:`LoopParts`).
        config: the law's and PPO's settings (default :class:`CrossTrialConfig`).
        seed: the training seed (PPO's and the trials' noise).
        progress: called with a line after every update (None: silent).

    Returns:
        The :class:`TrainedLaw`.
    """
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback

    cfg = CrossTrialConfig() if config is None else config
    torch.set_num_threads(1)
    env = CrossTrialVecEnv(rigs, loops, cfg, seed)
    per_episode = cfg.ct_trials - 1  # transitions per window and episode (trial 1 acts on none)
    before = [r.env_steps for r in rigs]
    curve: list[tuple[int, float]] = []

    class _Curve(BaseCallback):
        def _on_step(self) -> bool:
            return True

        def _on_rollout_end(self) -> None:
            ratios = [float(np.mean(g.last_ratio)) for g in env.groups if g.last_ratio is not None]
            steps = sum(r.env_steps - b for r, b in zip(rigs, before, strict=True))
            if ratios:
                curve.append((steps, float(np.mean(ratios))))
                if progress is not None:
                    progress(f"{steps:,} env steps: last/first trial RMS {curve[-1][1]:.3f}")

    model = PPO(
        "MlpPolicy",
        env,
        n_steps=per_episode * cfg.ct_episodes_per_update,
        batch_size=cfg.ct_batch,
        n_epochs=cfg.ct_epochs,
        learning_rate=cfg.ct_lr,
        gamma=cfg.ct_gamma,
        gae_lambda=0.95,
        ent_coef=0.0,
        policy_kwargs={"net_arch": list(cfg.ct_net_arch), "log_std_init": cfg.ct_log_std_init},
        seed=seed,
        device="cpu",
        verbose=0,
    )
    t0 = time.perf_counter()
    model.learn(total_timesteps=per_episode * cfg.ct_episodes * env.num_envs, callback=_Curve())
    wall = time.perf_counter() - t0
    steps = sum(r.env_steps - b for r, b in zip(rigs, before, strict=True))
    env.close()

    return TrainedLaw(_deterministic(model), model, steps, wall, curve)


def _deterministic(model: Any) -> Callable[[np.ndarray], np.ndarray]:
    """The model's deterministic action per feature row, float[K]."""

    def policy(feats: np.ndarray) -> np.ndarray:
        act, _ = model.predict(feats, deterministic=True)
        return np.asarray(act, float).reshape(-1)

    return policy
