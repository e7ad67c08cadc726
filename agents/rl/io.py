"""What an RL policy sees and commands: one batch-first definition for training and evaluation.

:class:`PolicyIO` turns the env's observation and info into the policy's features, and the
policy's action into the valve command, for B plants at once (leading axis = plant):

* **reference preview**: y_d(k + j) − y_d(k) over a horizon (the env itself observes one step);
* **trial memory**: the previous trial's measured error e_{j−1}(k … k + H) and the policy's own
  previous-trial action at k: the information every ILC uses (ILC works because trial j − 1
  at the same phase predicts trial j);
* a **velocity estimate** with a chosen low-pass constant in place of the env's 5 ms one;
* **action repeat**: each policy action is held for r env steps;
* an **action low-pass**: a first-order filter between the policy's action and the valve, its
  output a feature (a command a valve takes);
* **residual**: the command is a feedback law's u_fb(k) plus ``rl_residual_scale`` · a(k),
  or (``rl_residual_into="demand"``) the law's inner loop makes the command from its outer
  demand plus ``rl_residual_demand`` · a(k);
* **what is observed**: every entry of the env's observation, or only the reference's
  (``rl_observe="reference"``: the action is then a feedforward in the phase).

:class:`~agents.rl.sb3.PolicyVecEnv` is the SB3 ``VecEnv`` that trains through it (any SB3
algorithm), and :class:`~agents.rl.sb3.PolicyAgent` evaluates through a fresh
:class:`PolicyIO` of the same settings, so a policy is evaluated on exactly the features it
was trained on. This module needs no RL library.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from gymnasium import spaces

from agents.core.agent import EpisodicAgent
from agents.ilc.law import FeedbackILCAgent
from agents.rl.configs import RLIOConfig
from pneumatic_gym.config import TrialConfig
from pneumatic_gym.observation import INDEX, OBS_DIM, OBS_HIGH, OBS_LOW

__all__ = ["ENV_VELOCITY_TAU", "FEATURE_BOUND", "REFERENCE_ENTRIES", "PolicyIO", "offsets"]

#: bound of every added feature after normalization (the env's error entry uses ±10 as well)
FEATURE_BOUND = 10.0
#: the env's own velocity low-pass constant [s] (its observation's ``v_est``)
ENV_VELOCITY_TAU = 0.005
#: the observation's entries made from the reference and the clock alone (``rl_observe``)
REFERENCE_ENTRIES = ("y_ref", "y_ref_next", "phase")


def offsets(horizon: float, points: int, dt: float) -> np.ndarray:
    """Sample offsets int[≤ points] spread evenly over (0, horizon] (at least one sample);
    empty for ``horizon`` = 0.

    Args:
        horizon: the horizon [s], ≥ 0 (≤ 0: no offsets).
        points: the number of offsets asked for, ≥ 1 (fewer when the horizon has fewer
            samples: duplicates are dropped).
        dt: the sample time [s].

    Returns:
        int64[≤ points] increasing offsets [samples], each in [1, max(1, round(horizon / dt))].
    """
    if horizon <= 0:
        return np.zeros(0, dtype=np.int64)
    last = max(1, round(horizon / dt))
    return np.unique(np.maximum(1, np.round(np.linspace(0, last, points + 1)[1:]))).astype(np.int64)


class PolicyIO:
    """Features and command of an RL policy for B plants (see the module docstring).

    Args:
        spec: the settings (:class:`~agents.rl.configs.RLIOConfig`).
        task: the task (its reference, dt, error scale); the preview must fit in the trial.
        base: the residual's feedback law (an agent that learns nothing), or None.

    Call order per env step: :meth:`record` (every step, from the reset's info on), then at a
    policy step (:meth:`due`) :meth:`features` and :meth:`set_action`, then :meth:`command`.
    :meth:`begin_trial` starts a trial for every plant (they share one reference and length).

    Raises:
        ValueError: a horizon of ``spec`` does not fit in ``task``'s trial, or ``base`` is not a
            feedback law that learns nothing.
    """

    def __init__(self, spec: RLIOConfig, task: TrialConfig, base: EpisodicAgent | None) -> None:
        spec.check(task)
        if base is not None and not (isinstance(base, EpisodicAgent) and base.feedback_law):
            raise ValueError(
                f"the residual base must be a feedback law that learns nothing (a PID, the fuzzy "
                f"PD, the force loop), got {type(base).__name__}"
            )
        self.into_demand = base is not None and spec.rl_residual_into == "demand"
        if self.into_demand and not (
            isinstance(base, FeedbackILCAgent) and base.actuator is not None
        ):
            raise ValueError(
                "rl_residual_into='demand' needs a residual base with an inner loop (the force "
                f"or observer loop), got {type(base).__name__} without one"
            )
        self.spec, self.task, self.base = spec, task, base
        self.dt, self.n = task.dt, task.n_steps
        self.scale = float(task.error_scale)
        self.reference = np.asarray(task.reference_array, dtype=np.float64)
        self.preview = offsets(spec.rl_preview, spec.rl_preview_points, self.dt)
        self.memory = offsets(spec.rl_memory, spec.rl_memory_points, self.dt)
        if spec.rl_memory > 0:
            self.memory = np.concatenate([[0], self.memory])
        #: the env's observation entries the policy sees, in order
        self.keep = (
            np.arange(OBS_DIM)
            if spec.rl_observe == "all"
            else np.array([INDEX[name] for name in REFERENCE_ENTRIES])
        )
        self.dim = (
            self.keep.size + self.preview.size + (self.memory.size + 1 if spec.rl_memory else 0)
        )
        self.dim += 1 if spec.rl_action_tau > 0 else 0
        self.batch = 0
        self._prev_e = self._cur_e = np.zeros((0, self.n + 1))
        self._prev_a = self._cur_a = np.zeros((0, self.n))
        self._held = self._lp = np.zeros(0)
        self._v = self._y = np.zeros(0)
        self._k = np.zeros(0, dtype=np.int64)
        self._rows = np.zeros(0, dtype=np.int64)

    # ---- spaces ---------------------------------------------------------------------------
    def observation_space(self) -> spaces.Box:
        """The features' Box: the observed entries, then preview, memory and action filter."""
        extra = self.dim - self.keep.size
        low = np.concatenate([OBS_LOW[self.keep], np.full(extra, -FEATURE_BOUND, np.float32)])
        high = np.concatenate([OBS_HIGH[self.keep], np.full(extra, FEATURE_BOUND, np.float32)])
        return spaces.Box(low.astype(np.float32), high.astype(np.float32), dtype=np.float32)

    # ---- trial ------------------------------------------------------------------------------
    def begin_trial(self, batch: int) -> None:
        """A new trial for all ``batch`` plants: the finished trial becomes the memory (zeros
        before the first trial, or when the batch changes).

        Args:
            batch: the number of plants B of the trial (a residual base starts its trial too).
        """
        if batch != self.batch:
            self._cur_e = np.zeros((batch, self.n + 1))
            self._cur_a = np.zeros((batch, self.n))
        self.batch = batch
        self._prev_e, self._prev_a = self._cur_e, self._cur_a
        self._cur_e = np.zeros((batch, self.n + 1))
        self._cur_a = np.zeros((batch, self.n))
        self._held = np.zeros(batch)
        self._lp = np.zeros(batch)
        self._v = np.zeros(batch)
        self._y = np.full(batch, np.nan)
        self._k = np.zeros(batch, dtype=np.int64)
        self._rows = np.arange(batch)
        if self.base is not None:
            self.base.begin_trial(batch, self.n, self.dt)

    def restart(self, mask: np.ndarray) -> None:
        """A new trial for the plants of ``mask`` only (the others go on): their finished trial
        becomes their memory, as :meth:`begin_trial` does for all. Plants whose trials are out
        of phase (staggered training) restart one by one this way; a residual base cannot (a
        feedback law restarts all its plants at once).

        Args:
            mask: bool[B] the plants that start a new trial.

        Raises:
            ValueError: the IO has a residual base, or ``mask`` is not bool[B].
        """
        mask = np.asarray(mask)
        if mask.shape != (self.batch,) or mask.dtype != np.bool_:
            raise ValueError(f"mask must be a bool array of shape ({self.batch},)")
        if self.base is not None:
            raise ValueError("a residual base restarts all its plants at once: use begin_trial")
        r = np.flatnonzero(mask)
        self._prev_e[r], self._prev_a[r] = self._cur_e[r], self._cur_a[r]
        self._cur_e[r], self._cur_a[r] = 0.0, 0.0
        self._held[r], self._lp[r], self._v[r], self._y[r], self._k[r] = 0.0, 0.0, 0.0, np.nan, 0

    def record(self, info: Mapping[str, np.ndarray], mask: np.ndarray | None = None) -> None:
        """Take in one step's info (``k``, ``y_ref``, ``y_meas``): error and velocity.

        Args:
            info: the env's info of the step: ``k`` int[B] the sample index, ``y_ref`` and
                ``y_meas`` float[B] [m].
            mask: bool[B] the plants whose info this is (None: all), e.g. the plants a reset
                restarted while the others' step was already recorded.
        """
        k = np.asarray(info["k"], dtype=np.int64)
        y = np.asarray(info["y_meas"], dtype=np.float64)
        e = np.asarray(info["y_ref"], dtype=np.float64) - y
        if mask is not None:
            r = np.flatnonzero(mask)
            self._cur_e[r, k[r]] = e[r]
            self._v[r] = 0.0  # a restarted plant's first sample: no difference yet
            self._y[r], self._k[r] = y[r], k[r]
            return
        self._cur_e[self._rows, k] = e
        tau = self.spec.rl_velocity_tau
        dy = np.where(np.isnan(self._y), 0.0, y - self._y) / self.dt
        self._v += (self.dt / (tau + self.dt)) * (dy - self._v)
        self._y, self._k = y, k

    @property
    def velocity(self) -> np.ndarray:
        """float64[B] the velocity estimate of the last recorded step [m/s]: the differenced
        measured position through the ``rl_velocity_tau`` low-pass."""
        return self._v

    def due(self) -> bool:
        """Whether the policy acts at this step (every ``rl_repeat`` steps from k = 0)."""
        return int(self._k[0]) % self.spec.rl_repeat == 0

    def features(self, obs: np.ndarray) -> np.ndarray:
        """float32[B, dim] from the env's observation float32[B, 10] and the recorded steps.

        Args:
            obs: float32[B, 10] the env's observation of the step.

        Returns:
            float32[B, dim] features: the observed entries of the observation (all, or the
            reference's; ``v_est`` replaced when ``rl_velocity_tau`` is not the env's), then
            the reference preview, then the trial
            memory and the previous trial's action at k (the preview and memory errors
            divided by the task's error scale and clipped to ±:data:`FEATURE_BOUND`), then
            the action low-pass's output (with ``rl_action_tau`` > 0).
        """
        f = np.empty((self.batch, self.dim), np.float32)
        col = self.keep.size
        f[:, :col] = obs[:, self.keep]
        i = INDEX["v_est"]
        if self.spec.rl_velocity_tau != ENV_VELOCITY_TAU and self.spec.rl_observe == "all":
            f[:, i] = np.clip(self._v, OBS_LOW[i], OBS_HIGH[i])  # per 1 m/s, as the env's
        k = self._k
        if self.preview.size:
            idx = np.minimum(k[:, None] + self.preview[None], self.n)
            f[:, col : col + self.preview.size] = np.clip(
                (self.reference[idx] - self.reference[k][:, None]) / self.scale,
                -FEATURE_BOUND,
                FEATURE_BOUND,
            )
            col += self.preview.size
        if self.memory.size:
            rows = self._rows[:, None]
            # k + δ past the last acting step holds that step's error (an evaluation run
            # never sees the info after the trial's last command)
            idx = np.minimum(k[:, None] + self.memory[None], self.n - 1)
            f[:, col : col + self.memory.size] = np.clip(
                self._prev_e[rows, idx] / self.scale, -FEATURE_BOUND, FEATURE_BOUND
            )
            f[:, col + self.memory.size] = self._prev_a[self._rows, np.minimum(k, self.n - 1)]
            col += self.memory.size + 1
        if self.spec.rl_action_tau > 0:
            f[:, col] = self._lp
        return f

    def set_action(self, action: np.ndarray) -> None:
        """The policy's action float[B] or [B, 1] in [-1, 1] (clipped), held until the next.

        Args:
            action: float[B] or float[B, 1] the policy's action [-].
        """
        self._held = np.clip(np.asarray(action, dtype=np.float64).reshape(self.batch), -1, 1)

    def command(self, obs: np.ndarray, info: Mapping[str, np.ndarray]) -> np.ndarray:
        """The valve command float64[B] of this step (call once per env step).

        Args:
            obs: float32[B, 10] the env's observation of the step (for a residual base).
            info: the env's info of the step (for a residual base).

        Returns:
            float64[B] valve commands [-]: the held action (through the action low-pass with
            ``rl_action_tau`` > 0: ā ← ā + dt / (τ + dt) · (a − ā) per env step), or, on a
            residual base, its command plus ``rl_residual_scale`` · that, or its inner loop's
            command for its demand plus ``rl_residual_demand`` · that; clipped to [-1, 1].
        """
        k = np.minimum(self._k, self.n - 1)
        self._cur_a[self._rows, k] = self._held
        a = self._held
        tau = self.spec.rl_action_tau
        if tau > 0:
            self._lp += (self.dt / (tau + self.dt)) * (self._held - self._lp)
            a = self._lp
        if self.base is None:
            return a.copy()
        if self.into_demand:
            assert isinstance(self.base, FeedbackILCAgent)
            u = self.base.act(obs, info, extra=self.spec.rl_residual_demand * a)
            return np.clip(np.asarray(u, dtype=np.float64).reshape(self.batch), -1.0, 1.0)
        u_fb = np.asarray(self.base.act(obs, info), dtype=np.float64).reshape(self.batch)
        return np.clip(u_fb + self.spec.rl_residual_scale * a, -1.0, 1.0)
