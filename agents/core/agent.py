"""The episodic-agent interface and the trial runner, batch-first.

An ILC trial is one episode of ``PneumaticServo-v0``. An :class:`EpisodicAgent` acts at every
step (``act``) and learns between trials (``end_trial``); the leading axis of every array is
the batch of B independent plants, so one agent object drives a single env (B = 1) or a whole
vector env (a GA population, a seed sweep). :func:`run_trials` runs k trials and returns a
:class:`History`: per-trial RMS (eq.(22)), env steps, and the trajectories and split control
efforts (u, u^l, u^f) of the trials it keeps.
"""

from __future__ import annotations

import dataclasses
import time
from abc import ABC, abstractmethod
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal, Protocol

import gymnasium as gym
import numpy as np

from agents.core.progress import bar
from agents.core.rig import Rig, TruthAccessError, withhold_truth
from pneumatic_gym.vector_env import PneumaticServoVectorEnv

__all__ = [
    "SAFETY_KEYS",
    "Actuator",
    "EpisodicAgent",
    "Feedback",
    "History",
    "MeasuringFeedback",
    "TrialRecord",
    "rollout",
    "run_trials",
    "trial_seeds",
]


#: the per-trial constraint figures of :attr:`TrialRecord.safety`: counts and sums over the
#: trial's steps, then maxima
SAFETY_KEYS = (
    "violations",
    "impacts",
    "cost",
    "max_impact_energy_j",
    "peak_speed_m_s",
    "peak_pressure_pa",
)


class _Safety:
    """Accumulates :attr:`TrialRecord.safety` from the steps' ``info`` (float[B] each)."""

    def __init__(self, batch: int) -> None:
        self.v = {k: np.zeros(batch) for k in SAFETY_KEYS}

    def add(self, info: Mapping[str, np.ndarray]) -> None:
        v = self.v
        cost = np.asarray(info["cost"], dtype=np.float64)
        energy = np.asarray(info["impact_energy"], dtype=np.float64)
        v["violations"] += cost > 0.0
        v["impacts"] += energy > 0.0
        v["cost"] += cost
        np.maximum(v["max_impact_energy_j"], energy, out=v["max_impact_energy_j"])
        np.maximum(v["peak_speed_m_s"], info["piston_speed"], out=v["peak_speed_m_s"])
        np.maximum(v["peak_pressure_pa"], info["peak_pressure"], out=v["peak_pressure_pa"])


class Feedback(Protocol):
    """A per-step feedback law on the measured error e [m] (float[B]) -> command float[B]."""

    def reset(self, batch: int) -> None:
        """Clear the law's memory (integrator, filters) before a trial.

        Args:
            batch: the number of plants B it will act on.
        """
        ...

    def __call__(self, e: np.ndarray) -> np.ndarray: ...


class MeasuringFeedback(Protocol):
    """A feedback law that reads the step's measurements as well as the error (e.g. an
    estimator's loop, :mod:`agents.controllers.observer_loop`): ``reads_info`` is True, and the
    ILC calls it as ``law(e, info)`` with the env's ``info`` of the step (what the sensors
    measure: ``y_meas``, ``p_a_meas``, ``p_b_meas``, the previous command ``u``)."""

    reads_info: bool

    def reset(self, batch: int) -> None:
        """Clear the law's memory (its estimator, filters) before a trial.

        Args:
            batch: the number of plants B it will act on.
        """
        ...

    def __call__(self, e: np.ndarray, info: Mapping[str, np.ndarray]) -> np.ndarray: ...


class Actuator(Protocol):
    """An inner loop between the ILC and the valve (e.g.
    :class:`agents.controllers.force_loop.ForceActuator`):
    it turns the demand u^l + u^f (in its own units, e.g. a force [N]) into the valve command
    float[B], reading the step's measurements from the env's ``info``."""

    def reset(self, batch: int) -> None:
        """Clear the loop's memory before a trial.

        Args:
            batch: the number of plants B it will act on.
        """
        ...

    def __call__(self, demand: np.ndarray, info: Mapping[str, np.ndarray]) -> np.ndarray: ...


@dataclass
class TrialRecord:
    """One trial of B plants. Times t_j = j·dt, j = 0…N; commands at j = 0…N-1.

    Attributes:
        trial: 1-based trial index k.
        t: float64[N+1] sample times [s].
        y_ref: float64[N+1] reference [m] (the same every trial).
        y_true, y_meas: float64[B, N+1] true and measured positions [m]; ``y_true`` is None
            in the record an agent gets, and where the env withheld the truth (a rig's env).
        u: float64[B, N] commands applied (after the env's clipping to [-1, 1]).
        efforts: the agent's split of its command, e.g. ``{"u_l": …, "u_f": …}``, float64[B, N].
        rms_true, rms_meas: float64[B] eq.(22) over samples 1…N [m]; ``rms_true`` None as
            ``y_true``.
        safety: what the env's constraint values (the true state) gave over the trial's N
            steps, float64[B] each (:data:`SAFETY_KEYS`): ``violations`` (steps with cost > 0),
            ``impacts`` (steps with an end-cap contact), ``cost`` (the sum of the step costs),
            ``max_impact_energy_j`` [J], ``peak_speed_m_s`` [m/s], ``peak_pressure_pa``
            [Pa abs]; None as ``y_true``.
    """

    trial: int
    t: np.ndarray
    y_ref: np.ndarray
    y_true: np.ndarray | None
    y_meas: np.ndarray
    u: np.ndarray
    efforts: dict[str, np.ndarray]
    rms_true: np.ndarray | None
    rms_meas: np.ndarray
    safety: dict[str, np.ndarray] | None = None

    def measured(self) -> TrialRecord:
        """This record without what no sensor measures (what an agent's ``end_trial`` gets)."""
        return dataclasses.replace(self, y_true=None, rms_true=None, safety=None)

    @property
    def error(self) -> np.ndarray:
        """Measured tracking error e = y_d − y_meas, float64[B, N+1] [m] (what the agent saw)."""
        return self.y_ref[None, :] - self.y_meas


class EpisodicAgent(ABC):
    """A controller that acts per step and may learn between trials (batch-first)."""

    #: shown in tables and plots
    name: str = "agent"
    #: a fixed feedback law: acts on the current trial only, learns nothing between trials and
    #: holds no trained policy (what a residual policy may sit on)
    feedback_law: bool = False

    def begin_trial(self, batch: int, n_steps: int, dt: float) -> None:  # noqa: B027
        """Called before each trial with the batch size B, steps N and sample time [s].

        Args:
            batch: the number of plants B of the trial.
            n_steps: steps N of the trial.
            dt: sample time [s].
        """

    @abstractmethod
    def act(self, obs: np.ndarray, info: Mapping[str, np.ndarray]) -> np.ndarray:
        """Commands float[B, 1] for observations float32[B, obs_dim] and per-plant ``info``
        arrays (``y_ref``, ``y_meas``, … [m], each float[B]; ``k`` the sample index).

        Args:
            obs: float32[B, obs_dim] observations of the step.
            info: the env's info of the step, each entry float[B] (positions [m], pressures
                [Pa], ``k`` the sample index, ``t`` [s]).

        Returns:
            float[B, 1] valve commands [-] (the env clips them to [-1, 1]).
        """

    def end_trial(self, record: TrialRecord) -> None:  # noqa: B027
        """Learn from the finished trial (default: nothing).

        Args:
            record: the trial just run.
        """

    def efforts(self) -> dict[str, np.ndarray]:
        """The split of this trial's commands, float64[B, N] each (default: none)."""
        return {}


@dataclass
class History:
    """What :func:`run_trials` measured.

    Attributes:
        rms_true, rms_meas: float64[n_trials, B] per-trial RMS [m] (eq.(22)); ``rms_true`` is
            None when the env withheld the truth (a rig's env: select on ``rms_meas``).
        env_steps: env steps taken (B · N · n_trials).
        wall_time: seconds.
        records: the kept :class:`TrialRecord` objects (see ``keep``).
    """

    rms_true: np.ndarray | None
    rms_meas: np.ndarray
    env_steps: int
    wall_time: float
    records: list[TrialRecord] = field(default_factory=list)

    def _truth(self) -> np.ndarray:
        if self.rms_true is None:
            raise TruthAccessError(
                "these trials ran through a rig that withholds the truth: select on rms_meas"
            )
        return self.rms_true

    @property
    def final_rms(self) -> np.ndarray:
        """True RMS of the last trial, float64[B] [m] (raises where the truth was withheld)."""
        return self._truth()[-1]

    @property
    def best_rms(self) -> np.ndarray:
        """Minimum true RMS over the trials, float64[B] [m] (raises as :attr:`final_rms`)."""
        return self._truth().min(axis=0)


def trial_seeds(
    seed: int, n_trials: int, batch: int, *extra: int, indices: Sequence[int] | None = None
) -> np.ndarray:
    """Seeds int64[n_trials, B]: plant i of trial j gets SeedSequence((seed, *extra, j, idx_i))
    with idx_i = ``indices[i]`` (default i).

    Independent of how plants are batched: a plant's noise depends only on its own key, e.g.
    (seed, generation, index) for a GA individual.

    Args:
        seed: the base seed.
        n_trials: the number of trials.
        batch: the number of plants B.
        extra: further integers of the key between the seed and the trial index (e.g. a GA
            generation).
        indices: each plant's own index in the key, ``batch`` of them; None: 0…B-1.

    Returns:
        int64[n_trials, B] seeds.

    Raises:
        ValueError: ``indices`` does not have ``batch`` entries.
    """
    idx = list(range(batch)) if indices is None else [int(i) for i in indices]
    if len(idx) != batch:
        raise ValueError(f"indices has {len(idx)} entries, expected batch = {batch}")
    out = np.empty((n_trials, batch), dtype=np.int64)
    for j in range(n_trials):
        for i, key_i in enumerate(idx):
            key = [int(seed), *map(int, extra), j, key_i]
            out[j, i] = np.random.SeedSequence(key).generate_state(1, np.uint32)[0]
    return out


class _Batched:
    """A single env or a vector env seen through batched arrays (leading axis = plant)."""

    def __init__(self, env: gym.Env | gym.vector.VectorEnv) -> None:
        self.env = env
        self.vector = isinstance(env, gym.vector.VectorEnv)
        base = env.unwrapped
        if not all(hasattr(base, a) for a in ("dt", "n_steps", "reference")):
            raise ValueError(
                "env must be PneumaticServo-v0 (single or vector): it needs the "
                "dt, n_steps and reference attributes"
            )
        self.batch = env.num_envs if self.vector else 1
        self.dt = float(base.dt)
        self.n_steps = int(base.n_steps)

    def reset(self, seeds: Sequence[int]) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        if self.vector:
            obs, info = self.env.reset(seed=[int(s) for s in seeds])
            return obs, info
        obs, info = self.env.reset(seed=int(seeds[0]))
        return obs[None], {k: np.asarray([v]) for k, v in info.items()}

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, dict[str, np.ndarray], bool]:
        if self.vector:
            obs, _, term, trunc, info = self.env.step(actions)
            return obs, info, bool(np.all(term | trunc))
        obs, _, term, trunc, info = self.env.step(actions[0])
        return obs[None], {k: np.asarray([v]) for k, v in info.items()}, bool(term or trunc)


def run_trials(
    env: gym.Env | gym.vector.VectorEnv,
    agent: EpisodicAgent,
    n_trials: int,
    *,
    seed: int | np.ndarray = 0,
    keep: Literal["all", "last", "none"] = "all",
    progress: bool = False,
    desc: str | None = None,
    start_trial: int = 0,
) -> History:
    """Run ``n_trials`` ILC trials of ``agent`` on ``env`` (a single env or a vector env).

    Args:
        env: ``gym.make("PneumaticServo-v0", ...)`` or its vector env (B = num_envs).
        agent: an :class:`EpisodicAgent`; ``end_trial`` is called after every trial.
        n_trials: k ≥ 1.
        seed: an int (trial j, plant i is reset with ``trial_seeds(seed, …)[j, i]``) or an
            int array [n_trials, B] of explicit seeds.
        keep: which :class:`TrialRecord` objects to return (memory: ≈ 40·B·N bytes each).
        progress: show a tqdm progress bar over trials.
        desc: the progress bar's label; None: the agent's name.
        start_trial: trials already done (a resumed run: with an int ``seed`` the trials get
            the seeds they would have had in an uninterrupted run, and 1-based numbers from
            ``start_trial + 1``).

    Returns:
        A :class:`History`.

    Raises:
        ValueError: ``n_trials`` < 1, ``start_trial`` < 0, an unknown ``keep``, a seed array
            of the wrong shape, or an env that is not PneumaticServo-v0.
        RuntimeError: the env did not end a trial after its N steps.
    """
    if isinstance(n_trials, bool) or not isinstance(n_trials, (int, np.integer)) or n_trials < 1:
        raise ValueError(f"n_trials must be a positive integer, got {n_trials!r}")
    if (
        isinstance(start_trial, bool)
        or not isinstance(start_trial, (int, np.integer))
        or start_trial < 0
    ):
        raise ValueError(f"start_trial must be an integer ≥ 0, got {start_trial!r}")
    if keep not in ("all", "last", "none"):
        raise ValueError(f"keep must be 'all', 'last' or 'none', got {keep!r}")
    be = _Batched(env)
    b, n = be.batch, be.n_steps
    if isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
        seeds = trial_seeds(int(seed), start_trial + int(n_trials), b)[start_trial:]
    else:
        seeds = np.asarray(seed)
        if seeds.shape != (n_trials, b):
            raise ValueError(f"seed array must have shape ({n_trials}, {b}), got {seeds.shape}")
    rms_t = np.empty((n_trials, b))
    rms_m = np.empty((n_trials, b))
    records: list[TrialRecord] = []
    t_axis = np.arange(n + 1) * be.dt
    trials: Any = range(n_trials)
    if progress:
        trials = bar(total=n_trials, desc=desc or agent.name, unit="trial", iterable=trials)
    truth = True
    t0 = time.perf_counter()
    for j in trials:
        y_true = np.empty((b, n + 1))
        y_meas = np.empty((b, n + 1))
        u = np.empty((b, n))
        agent.begin_trial(b, n, be.dt)
        obs, info = be.reset(seeds[j])
        y_ref = np.asarray(be.env.unwrapped.reference, dtype=np.float64)
        truth = "y_true" in info
        safety = _Safety(b) if truth and "cost" in info else None
        if truth:
            y_true[:, 0] = info["y_true"]
        y_meas[:, 0] = info["y_meas"]
        done = False
        for k in range(n):
            # the agent sees what the sensors report, never the truth
            action = np.asarray(agent.act(obs, withhold_truth(info)), dtype=np.float32)
            obs, info, done = be.step(action.reshape(b, 1))
            if truth:
                y_true[:, k + 1] = info["y_true"]
                if safety is not None:
                    safety.add(info)
            y_meas[:, k + 1], u[:, k] = info["y_meas"], info["u"]
        if not done:
            raise RuntimeError("the env did not end the trial after n_steps steps")
        if truth:
            rms_t[j] = info["rms_true"]
        rms_m[j] = info["rms_meas"]
        rec = TrialRecord(
            start_trial + j + 1,
            t_axis,
            y_ref,
            y_true if truth else None,
            y_meas,
            u,
            {k: v.copy() for k, v in agent.efforts().items()},
            rms_t[j].copy() if truth else None,
            rms_m[j].copy(),
            None if safety is None else safety.v,
        )
        agent.end_trial(rec.measured())
        if keep == "all" or (keep == "last" and j == n_trials - 1):
            records.append(rec)
    return History(
        rms_t if truth else None, rms_m, b * n * n_trials, time.perf_counter() - t0, records
    )


def rollout(
    task: Any,
    agent: EpisodicAgent,
    n_trials: int,
    *,
    batch: int = 1,
    seed: int | np.ndarray = 0,
    keep: Literal["all", "last", "none"] = "none",
    **kwargs: Any,
) -> History:
    """Run ``n_trials`` trials of ``agent`` on ``batch`` plants of ``task`` in one vector env.

    The one place a vector env is made for a trial configuration and closed again (every
    tuner, identification and sweep goes through it).

    Args:
        task: a :class:`~agents.core.rig.Rig` (its counted env, the truth withheld unless it
            has model access) or a :class:`~pneumatic_gym.config.TrialConfig` (the plain env,
            for evaluation and analysis code that holds the true task).
        agent: the agent, built for ``batch`` plants.
        n_trials: trials to run, ≥ 1.
        batch: plants B of the vector env, ≥ 1.
        seed: as :func:`run_trials`.
        keep: as :func:`run_trials`.
        **kwargs: further :func:`run_trials` arguments (``progress``, ``start_trial``, ...).

    Returns:
        The :class:`History` of the trials.
    """

    if isinstance(task, Rig):
        venv: Any = task.vector_env(batch)
    else:
        venv = PneumaticServoVectorEnv(batch, config=task)
    try:
        return run_trials(venv, agent, n_trials, seed=seed, keep=keep, **kwargs)
    finally:
        venv.close()
