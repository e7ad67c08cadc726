"""The RL side's shared part: any stable-baselines3 algorithm on PneumaticServo-v0 (the ``rl``
extra).

* :class:`PolicyVecEnv`: the SB3 ``VecEnv`` over the native vector env, seen through a
  :class:`~agents.rl.io.PolicyIO` (reference preview, trial memory, action repeat, velocity
  filter, residual on a feedback law); any SB3 algorithm trains on it.
* :func:`train_sb3`: an SB3 algorithm with ``VecNormalize`` (observations and rewards),
  evaluated during training on fresh deterministic trials (RMS vs env steps); TensorBoard logs
  when installed. :mod:`agents.rl.ppo` is PPO on it; a new algorithm is a module like it.
* :class:`PolicyAgent`: a trained policy as an :class:`~agents.core.agent.EpisodicAgent`
  (deterministic actions, frozen normalization statistics, the same IO), so the same trial
  runner evaluates it.

Saved models are SB3's own zip (it stores parts of the model with cloudpickle, so **load only
files you trust**) plus the observation-normalization statistics, the IO settings and the task
in a plain ``.npz`` (no pickle).
"""

from __future__ import annotations

import copy
import dataclasses
import importlib
import json
import os
import time
import zipfile
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from agents.core.agent import EpisodicAgent, run_trials, trial_seeds
from agents.core.diagnosis import command_above_high
from agents.core.io import save_npz
from agents.core.progress import bar as progress_bar
from agents.core.rig import Rig, as_rig
from agents.rl.configs import RLIOConfig
from agents.rl.io import PolicyIO
from agents.rl.safety import Lagrangian, measured_cost
from pneumatic_gym.config import TrialConfig
from pneumatic_gym.observation import OBS_DIM
from pneumatic_gym.sb3 import SB3VecEnv

try:  # the extra: clear message when missing
    import stable_baselines3
    import torch
    from stable_baselines3.common.base_class import BaseAlgorithm
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.distributions import (
        DiagGaussianDistribution,
        StateDependentNoiseDistribution,
    )
    from stable_baselines3.common.policies import ActorCriticPolicy, BasePolicy
    from stable_baselines3.common.torch_layers import FlattenExtractor
    from stable_baselines3.common.vec_env import VecEnv, VecMonitor, VecNormalize
except ImportError as exc:  # pragma: no cover - exercised only without the extra
    raise ImportError(
        "the RL baseline needs stable-baselines3 and torch: pip install torch==2.13.0 -e '.[rl]'"
    ) from exc

__all__ = [
    "MixtureVecEnv",
    "PolicyAgent",
    "PolicyVecEnv",
    "SB3VecEnv",
    "TrainResult",
    "algorithm",
    "train_off_policy",
    "train_sb3",
]


def algorithm(name: str) -> type[BaseAlgorithm]:
    """The stable-baselines3 algorithm class of ``name``.

    Args:
        name: a class name in ``stable_baselines3`` (``"PPO"``, ``"SAC"``, ...) or
            ``"module:Class"`` (e.g. ``"sb3_contrib.tqc.tqc:TQC"``, as saved policies record).

    Returns:
        The class.

    Raises:
        ValueError: no such algorithm.
    """
    if ":" in name:
        module, _, qual = name.partition(":")
        try:
            cls = getattr(importlib.import_module(module), qual, None)
        except ImportError:
            cls = None
    else:
        cls = getattr(stable_baselines3, name, None)
    if not (isinstance(cls, type) and issubclass(cls, BaseAlgorithm)):
        raise ValueError(f"stable_baselines3 has no algorithm {name!r}")
    return cls


class PolicyAgent(EpisodicAgent):
    """A trained SB3 policy as an episodic agent: it sees the env through a
    :class:`~agents.rl.io.PolicyIO` of its training settings and acts deterministically on
    features normalized with the frozen ``VecNormalize`` statistics (``obs_rms``,
    ``clip_obs``). Works for any SB3 algorithm's model (``predict``).

    Args:
        model: the trained SB3 model.
        obs_mean: the features' running mean, float[D].
        obs_var: their running variance, float[D].
        clip_obs: the normalized features' clip bound.
        epsilon: added to the variance before the square root.
        io: the policy IO of its training (None: a bare model on the env's observation).
    """

    name = "policy"

    def __init__(
        self,
        model: Any,
        obs_mean: np.ndarray,
        obs_var: np.ndarray,
        clip_obs: float = 10.0,
        epsilon: float = 1e-8,
        io: PolicyIO | None = None,
    ) -> None:
        self.model = model
        self.obs_mean = np.asarray(obs_mean, dtype=np.float64)
        self.obs_var = np.asarray(obs_var, dtype=np.float64)
        self.clip_obs, self.epsilon = float(clip_obs), float(epsilon)
        self.io = io
        self.name = type(model).__name__ if model is not None else "policy"
        self._ops: list[tuple[str, Any, Any]] | None = None

    @classmethod
    def from_training(cls, model: Any, vecnorm: VecNormalize, io: PolicyIO) -> PolicyAgent:
        """The agent of a training run, with a fresh copy of its IO (no trial memory yet).

        Args:
            model: the SB3 model being (or just) trained.
            vecnorm: the training's ``VecNormalize``: its observation statistics (copied now,
                then frozen), ``clip_obs`` and ``epsilon``.
            io: the training's policy IO: its settings, task and a deep copy of its residual
                base.

        Returns:
            The :class:`PolicyAgent`.
        """
        return cls(
            model,
            vecnorm.obs_rms.mean.copy(),
            vecnorm.obs_rms.var.copy(),
            vecnorm.clip_obs,
            vecnorm.epsilon,
            PolicyIO(io.spec, io.task, copy.deepcopy(io.base)),
        )

    def retarget(self, task: TrialConfig) -> PolicyAgent:
        """The same policy acting on ``task`` (its reference and length; a residual base keeps
        its law): how a policy trained on several tasks runs on a new one.

        Args:
            task: the trial configuration to act on (its dt should be the training's; the
                IO's horizons must fit in its trial).

        Returns:
            A new :class:`PolicyAgent` sharing the model and the normalization statistics.

        Raises:
            ValueError: a bare model (no IO settings), or a horizon that does not fit in
                ``task``'s trial.
        """
        if self.io is None:
            raise ValueError("a bare model has no IO settings to retarget")
        io = PolicyIO(self.io.spec, task, copy.deepcopy(self.io.base))
        return type(self)(self.model, self.obs_mean, self.obs_var, self.clip_obs, self.epsilon, io)

    def _io(self, n_steps: int, dt: float) -> PolicyIO:
        if self.io is None:  # a bare model: the env's observation, no repeat, no residual
            self.io = PolicyIO(RLIOConfig(), TrialConfig(duration=n_steps * dt, dt=dt), None)
        return self.io

    def begin_trial(self, batch: int, n_steps: int, dt: float) -> None:
        io = self._io(n_steps, dt)
        if io.n != n_steps or io.dt != dt:
            raise ValueError(
                f"the policy was trained on trials of {io.n} steps of {io.dt:g} s; this env's "
                f"trial has {n_steps} of {dt:g} s"
            )
        io.begin_trial(batch)
        self.model.policy.set_training_mode(False)
        self._ops = _actor_ops(self.model.policy)

    def act(self, obs: np.ndarray, info: Mapping[str, np.ndarray]) -> np.ndarray:
        io = self.io
        assert io is not None, "begin_trial first"
        io.record(info)
        if io.due():
            z = np.clip(
                (io.features(obs) - self.obs_mean) / np.sqrt(self.obs_var + self.epsilon),
                -self.clip_obs,
                self.clip_obs,
            ).astype(np.float32)
            io.set_action(self._deterministic(z))
        return io.command(obs, info)[:, None]

    def _deterministic(self, z: np.ndarray) -> np.ndarray:
        """The policy's deterministic action for normalized features z (float32[B, D]), as
        ``model.predict(z, deterministic=True)`` computes it, without predict's per-call switch
        of every module to eval mode (done once per trial in :meth:`begin_trial`) and its input
        checks. An actor-critic policy with a Gaussian or gSDE head and no squashing gives its
        mean directly (the distribution objects predict builds only to take their mode took
        most of an evaluation step); any other policy goes through its own ``_predict``. The
        action space is [-1, 1], so predict's unscaling is the identity and its clip is
        :meth:`PolicyIO.set_action`'s.
        """
        policy = self.model.policy
        obs = torch.as_tensor(z)
        with torch.no_grad():
            if self._ops is not None:  # the same operations on the same tensors, no modules
                h = obs
                for op, weight, bias in self._ops:
                    if op == "linear":
                        h = torch._C._nn.linear(h, weight, bias)
                    else:
                        h = torch.tanh(h) if op == "tanh" else torch.relu(h)
                return h.numpy()
            if _gaussian_mean(policy):
                features = BasePolicy.extract_features(policy, obs, policy.pi_features_extractor)
                action = policy.action_net(policy.mlp_extractor.forward_actor(features))
            else:
                action = policy._predict(obs, deterministic=True)
        return action.numpy()

    def save(self, path: str | os.PathLike[str]) -> None:
        """``path``.zip (SB3 format) and ``path``.norm.npz (normalization statistics, the IO
        settings and the task as JSON text; no pickle); the directory is created. A residual
        policy's base is not saved: :meth:`load` takes it.

        Args:
            path: the files' path without the extension (the extensions are appended, so a
                name with a dot such as ``freq-0.25hz_ppo_seed0`` stays whole; a path given with
                ``.zip`` keeps its stem).
        """
        p = _stem(path)
        p.parent.mkdir(parents=True, exist_ok=True)
        self.model.save(str(_with(p, ".zip")))
        io = self.io
        meta = (
            {}
            if io is None
            else {
                "spec": io.spec.to_dict(),
                # the trial as the user set it up (a rig's plant is not the policy's to keep)
                "trial": {
                    "dt": io.task.dt,
                    "error_scale": io.task.error_scale,
                    "reference": np.asarray(io.task.reference_array).tolist(),
                },
                "residual": io.base is not None,
            }
        )
        cls = type(self.model)
        meta["algo"] = f"{cls.__module__}:{cls.__qualname__}"  # sb3_contrib's too
        arrays = {
            "mean": self.obs_mean,
            "var": self.obs_var,
            "clip_obs": np.asarray(self.clip_obs),
            "epsilon": np.asarray(self.epsilon),
            "io": np.array(json.dumps(meta)),
            "version": np.asarray(2),
        }
        save_npz(_with(p, ".norm.npz"), arrays)

    @classmethod
    def load(cls, path: str | os.PathLike[str], base: EpisodicAgent | None = None) -> PolicyAgent:
        """Load what :meth:`save` wrote (a residual policy needs its ``base`` feedback law).
        The zip is SB3's (it uses pickle: trusted files only).

        Args:
            path: the path :meth:`save` was given (``.zip`` and ``.norm.npz`` appended to it, as
                there; a path ending in ``.zip`` keeps its stem).
            base: the residual policy's feedback law (an agent that learns nothing); ignored
                for a policy without one.

        Returns:
            The :class:`PolicyAgent`, its model on the CPU.

        Raises:
            FileNotFoundError: one of the two files is missing.
            ValueError: an unknown normalization file version or algorithm, a residual policy
                without ``base``, or statistics whose shape does not match the model's
                observation space.
        """
        p = _stem(path)
        for f in (_with(p, ".zip"), _with(p, ".norm.npz")):
            if not f.is_file():
                raise FileNotFoundError(f"no saved policy file {f}")
        norm = _with(p, ".norm.npz")
        try:
            with np.load(norm, allow_pickle=False) as z:
                if int(z["version"]) not in (1, 2):
                    raise ValueError(
                        f"unknown policy normalization file version {int(z['version'])}"
                    )
                mean, var = z["mean"], z["var"]
                clip_obs, eps = float(z["clip_obs"]), float(z["epsilon"])
                meta = json.loads(str(z["io"])) if "io" in z.files else {}
        except (OSError, EOFError, KeyError, zipfile.BadZipFile, json.JSONDecodeError) as exc:
            raise ValueError(
                f"{norm} is not a readable policy normalization file ({type(exc).__name__}: {exc})"
            ) from None
        io = None
        algo = algorithm(meta.pop("algo", "PPO"))  # files before the algorithm was stored: PPO
        if meta:
            if meta["residual"] and base is None:
                raise ValueError(f"{p} is a residual policy: pass its base feedback law as base=")
            spec_fields = {
                k: tuple(v) if isinstance(v, list) else v for k, v in meta["spec"].items()
            }
            trial = (
                TrialConfig(
                    reference=np.asarray(meta["trial"]["reference"], dtype=np.float64),
                    dt=meta["trial"]["dt"],
                    error_scale=meta["trial"]["error_scale"],
                )
                if "trial" in meta
                else TrialConfig.from_dict(meta["task"])  # files saved before the rig
            )
            io = PolicyIO(
                RLIOConfig(**{k: v for k, v in spec_fields.items() if k in _IO_FIELDS}),
                trial,
                base if meta["residual"] else None,
            )
        zpath = _with(p, ".zip")
        try:
            model = algo.load(str(zpath), device="cpu")
        except (OSError, EOFError, KeyError, zipfile.BadZipFile) as exc:
            raise ValueError(
                f"{zpath} is not a readable saved policy ({type(exc).__name__}: {exc})"
            ) from None
        if mean.shape != model.observation_space.shape:
            raise ValueError(
                f"normalization shape {mean.shape} does not match the model's "
                f"observation space {model.observation_space.shape}"
            )
        return cls(model, mean, var, clip_obs, eps, io)


def _gaussian_mean(policy: Any) -> bool:
    """Whether ``policy``'s deterministic action is its action net's output (an actor-critic
    policy with a diagonal-Gaussian or unsquashed gSDE head)."""
    if not isinstance(policy, ActorCriticPolicy) or policy.squash_output:
        return False
    dist = policy.action_dist
    if isinstance(dist, StateDependentNoiseDistribution):
        return dist.bijector is None
    return isinstance(dist, DiagGaussianDistribution)


def _actor_ops(policy: Any) -> list[tuple[str, Any, Any]] | None:
    """The deterministic action of an MLP actor as a list of (op, weight, bias): ``linear``
    with the layers' own parameter tensors (shared, so a training update is seen), or
    ``tanh`` / ``relu``; None where the policy is not a plain MLP with a Gaussian mean
    (:func:`_gaussian_mean`, a flattening feature extractor, Linear/Tanh/ReLU layers).

    Written here rather than calling the modules: the same ``torch`` functions the modules
    call, so the action is bitwise the modules', without ``nn.Module.__call__``'s per-layer
    overhead, which was most of an evaluation step's time at batch 1 (72 µs against 25 µs
    per action for the (64, 64) tanh actor, measured with torch on one thread).
    """
    if not _gaussian_mean(policy) or not isinstance(policy.pi_features_extractor, FlattenExtractor):
        return None
    ops: list[tuple[str, Any, Any]] = []
    for m in [*policy.mlp_extractor.policy_net, policy.action_net]:
        if isinstance(m, torch.nn.Linear):
            ops.append(("linear", m.weight, m.bias))
        elif isinstance(m, (torch.nn.Tanh, torch.nn.ReLU)):
            ops.append(("tanh" if isinstance(m, torch.nn.Tanh) else "relu", None, None))
        else:
            return None
    return ops


def _stem(path: str | os.PathLike[str]) -> Path:
    """A saved policy's path without ``.zip`` (its other dots are part of its name)."""
    p = Path(path)
    return p.with_name(p.name[: -len(".zip")]) if p.name.endswith(".zip") else p


def _with(stem: Path, ext: str) -> Path:
    """``stem`` with ``ext`` appended (``Path.with_suffix`` would cut ``freq-0.25hz`` at its
    dot)."""
    return stem.with_name(stem.name + ext)


_IO_FIELDS = frozenset(f.name for f in dataclasses.fields(RLIOConfig))


class PolicyVecEnv(SB3VecEnv):
    """An SB3 ``VecEnv`` of ``num_envs`` plants seen through a :class:`PolicyIO`.

    One policy step = ``rl_repeat`` env steps with the action held (rewards summed; a trial's end
    stops the repeat). Observations are the IO's features; ``infos[i]`` as in
    :class:`~pneumatic_gym.sb3.SB3VecEnv`, with the features of the trial's last step as
    ``terminal_observation``.

    **Staggered trials** (``stagger`` = G > 1): the plants form G phase groups whose trials are
    out of phase by n / G samples, so that a short rollout of many plants holds samples from
    over the whole trial, not from one window of it (with every plant in phase, a rollout of
    32 steps of 64 plants is 2,048 samples of the same 32 ms). They start together; group g's
    first trial is cut after g · n / G samples (rounded to whole policy steps), a time-limit
    truncation (``TimeLimit.truncated``: SB3 bootstraps its value), after which it restarts and
    each plant restarts on its own at its trial's end. No env step is spent outside training.

    Args:
        num_envs: plants.
        task: the rig (counted, the truth withheld), or a trial configuration (a rig of its
            own).
        spec: the IO settings.
        base: a factory of the residual's feedback law (None: no residual); called once.
        cost: the Lagrange multiplier of a safe-RL training (None: none): each env step's
            :func:`~agents.rl.safety.measured_cost` on the rig's ratings goes to it, and the
            reward of a policy step is the env's minus λ times the summed cost.
        stagger: phase groups G of the plants' trials, in [1, num_envs] (1: every plant in
            phase). G > 1 needs no residual base and no cost (they restart all plants at
            once) and a trial of whole policy steps (its samples a multiple of ``rl_repeat``).

    Raises:
        ValueError: ``stagger`` out of range or combined with a base, a cost or a trial that is
            not a whole number of policy steps; before any env is built.
    """

    def __init__(
        self,
        num_envs: int,
        task: Rig | TrialConfig,
        spec: RLIOConfig,
        base: Callable[[], EpisodicAgent] | None = None,
        cost: Lagrangian | None = None,
        stagger: int = 1,
    ) -> None:
        task = as_rig(task)
        stagger = int(stagger)
        if not 1 <= stagger <= num_envs:
            raise ValueError(f"stagger = {stagger} must be in [1, num_envs = {num_envs}]")
        if stagger > 1:
            if base is not None or cost is not None:
                raise ValueError(
                    "stagger > 1 trains plain policies only: a residual base and a safe-RL cost "
                    "restart all plants at once"
                )
            if task.n_steps % spec.rl_repeat:
                raise ValueError(
                    f"stagger > 1 needs a trial of whole policy steps: {task.n_steps} samples "
                    f"are not a multiple of rl_repeat = {spec.rl_repeat}"
                )
        super().__init__(num_envs, venv=task.vector_env(num_envs))
        self.cost, self._ratings = cost, task.datasheet.ratings
        self.io = PolicyIO(spec, task, None if base is None else base())
        self.observation_space = self.io.observation_space()
        self._obs = np.zeros((num_envs, OBS_DIM), np.float32)
        self._info: dict[str, Any] = {}
        self._u_last = np.zeros(num_envs)  # the command of the last env step (0 at k = 0)
        r = spec.rl_repeat
        group = np.arange(num_envs) * stagger // num_envs
        #: int64[B] the sample at which each plant's first trial is cut (0: not cut)
        self.cuts = np.round(group * task.n_steps / stagger / r).astype(np.int64) * r
        self._cut = np.zeros(num_envs, np.int64)

    def reset(self) -> np.ndarray:
        seeds = self._seeds if any(s is not None for s in self._seeds) else None
        obs, info = self.venv.reset(seed=seeds)  # type: ignore[arg-type]
        self._reset_seeds()
        self._reset_options()
        f = self._start(obs, info)
        self._cut = self.cuts.copy()  # a full reset staggers the groups again
        return f

    def _start(self, obs: np.ndarray, info: dict[str, Any]) -> np.ndarray:
        self.io.begin_trial(self.num_envs)
        self._cut = np.zeros(self.num_envs, np.int64)
        self._u_last = np.zeros(self.num_envs)
        self.io.record(info)
        self._obs, self._info = obs, info
        return self.io.features(obs)

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        self.io.set_action(self._actions)
        reward = np.zeros(self.num_envs, np.float64)
        du_cost = self.io.spec.rl_du_cost
        for _ in range(self.io.spec.rl_repeat):
            u = self.io.command(self._obs, self._info)
            obs, rew, term, trunc, info = self.venv.step(u[:, None])
            reward += rew
            if du_cost > 0:  # the effort term: the command's change since the last step
                reward -= du_cost * (u - self._u_last) ** 2
            self._u_last = u
            self.io.record(info)
            if self.cost is not None:
                c = measured_cost(info, self.io.velocity, self._ratings)
                self.cost.add(c)
                reward -= self.cost.penalty * c
            self._obs, self._info = obs, info
            done = term | trunc
            if done.any():
                break
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        if self.cost is not None:
            self.cost.end_trials(done)
        cut = (self._cut > 0) & (np.asarray(info["k"]) >= self._cut) & ~done
        if cut.any() or (done.any() and not done.all()):
            return self._restart_some(obs, info, done, cut, reward, infos)
        if not done.any():
            return self.io.features(obs), reward.astype(np.float32), done, infos
        last = self.io.features(obs)
        for i in range(self.num_envs):
            infos[i] = {
                "terminal_observation": last[i].copy(),
                "TimeLimit.truncated": False,
                "rms_meas": float(info["rms_meas"][i]),
            }
        obs0, info0 = self.venv.reset(options={"reset_mask": done})
        return self._start(obs0, info0), reward.astype(np.float32), done, infos

    def _restart_some(
        self,
        obs: np.ndarray,
        info: dict[str, Any],
        done: np.ndarray,
        cut: np.ndarray,
        reward: np.ndarray,
        infos: list[dict[str, Any]],
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        """Staggered trials: the plants ``done`` (their trial ended) and ``cut`` (their first
        trial cut short) restart; the others go on."""
        ended = done | cut
        last = self.io.features(obs)
        for i in np.flatnonzero(ended):
            infos[i] = {
                "terminal_observation": last[i].copy(),
                "TimeLimit.truncated": bool(cut[i]),
            }
            if done[i]:
                infos[i]["rms_meas"] = float(info["rms_meas"][i])
        self._cut[ended] = 0
        self._u_last[ended] = 0.0
        obs0, info0 = self.venv.reset(options={"reset_mask": ended})
        self.io.restart(ended)
        self.io.record(info0, ended)
        obs = obs.copy()
        obs[ended] = obs0[ended]
        self._obs = obs
        return self.io.features(obs), reward.astype(np.float32), ended, infos


class MixtureVecEnv(VecEnv):
    """One SB3 ``VecEnv`` over several tasks: a :class:`PolicyVecEnv` of ``envs_per_task``
    plants per task, side by side (sub-env order: task by task). Each part keeps its own
    reference, trial length and plant; the features have one layout (one IO setting).
    Domain randomization over a task suite is a mixture of its tasks.

    Args:
        tasks: the tasks, at least one (they share dt; the IO's horizons must fit in each
            trial).
        envs_per_task: plants per task, ≥ 1.
        spec: the IO settings, shared by every part.
        base: a factory of the residual's feedback law (None: no residual); called once per
            task.
        stagger: phase groups of each part's trials (:class:`PolicyVecEnv`), in
            [1, envs_per_task].
    """

    def __init__(
        self,
        tasks: Sequence[Rig | TrialConfig],
        envs_per_task: int,
        spec: RLIOConfig,
        base: Callable[[], EpisodicAgent] | None = None,
        stagger: int = 1,
    ) -> None:
        self.parts = [PolicyVecEnv(envs_per_task, t, spec, base, stagger=stagger) for t in tasks]
        self._cuts = np.cumsum([0] + [p.num_envs for p in self.parts])
        first = self.parts[0]
        super().__init__(int(self._cuts[-1]), first.observation_space, first.action_space)

    def seed(self, seed: int | None = None) -> list[int | None]:  # type: ignore[override]
        out: list[int | None] = []
        for i, p in enumerate(self.parts):
            out += p.seed(None if seed is None else seed + int(self._cuts[i]))
        return out

    def reset(self) -> np.ndarray:
        return np.concatenate([p.reset() for p in self.parts])

    def step_async(self, actions: np.ndarray) -> None:
        """Hand each part its slice of the actions for the next :meth:`step_wait`.

        Args:
            actions: float[num_envs] or float[num_envs, 1] policy actions [-], sub-envs in
                task order.
        """
        a = np.asarray(actions).reshape(self.num_envs, -1)
        for i, p in enumerate(self.parts):
            p.step_async(a[self._cuts[i] : self._cuts[i + 1]])

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        outs = [p.step_wait() for p in self.parts]
        infos: list[dict[str, Any]] = []
        for o in outs:
            infos += o[3]
        return (
            np.concatenate([o[0] for o in outs]),
            np.concatenate([o[1] for o in outs]),
            np.concatenate([o[2] for o in outs]),
            infos,
        )

    def close(self) -> None:
        for p in self.parts:
            p.close()

    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        """An attribute of the first part's native vector env, once per index.

        Args:
            attr_name: the attribute's name.
            indices: the sub-envs asked (None: all; an int or a sequence of ints); the one
                value is repeated for each.

        Returns:
            The value, once per index.
        """
        return [getattr(self.parts[0].venv, attr_name)] * len(self._indices(indices))

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        """Set an attribute of every part's native vector env.

        Args:
            attr_name: the attribute's name.
            value: its new value.
            indices: ignored: every sub-env is set.
        """
        for p in self.parts:
            p.set_attr(attr_name, value)

    def env_method(self, method_name: str, *args: Any, indices: Any = None, **kw: Any) -> list[Any]:
        """Call a method of the first part's native vector env once (the other parts are not
        called).

        Args:
            method_name: the name of the method.
            args: its positional arguments.
            indices: the sub-envs asked (None: all; an int or a sequence of ints); the one
                result is repeated for each.
            kw: its keyword arguments.

        Returns:
            The method's result, once per index.
        """
        return [getattr(self.parts[0].venv, method_name)(*args, **kw)] * len(self._indices(indices))

    env_is_wrapped = SB3VecEnv.env_is_wrapped
    _indices = SB3VecEnv._indices


@dataclass
class TrainResult:
    """Outcome of :func:`train_sb3`: the agent, env steps trained, wall time, the evaluation
    curve (env steps, RMS [m] of a fresh deterministic trial) and the hyperparameters.

    Attributes:
        agent: the trained policy (acting on the first training task).
        env_steps: training env steps taken (policy steps × action repeat).
        wall_time: the training's wall time [s].
        curve: (training env steps, measured RMS [m]) after each evaluation during training,
            the last at the end (the mean over the tasks when trained on several).
        hyperparameters: the algorithm's keyword arguments as given to :func:`train_sb3`.
        eval_steps: env steps of the evaluation trials (counted by the rigs beside
            ``env_steps``).
        effort: beside each point of ``curve``, the RMS [-] of the evaluation trial's valve
            command above 50 Hz (:func:`~agents.core.diagnosis.command_above_high`; the mean
            over the tasks): what the controller itself sent, no truth.
    """

    agent: PolicyAgent
    env_steps: int
    wall_time: float
    curve: list[tuple[int, float]] = field(default_factory=list)
    hyperparameters: dict[str, Any] = field(default_factory=dict)
    eval_steps: int = 0
    effort: list[float] = field(default_factory=list)


class _EvalCallback(BaseCallback):
    """Every ``every`` env steps: fresh deterministic trials on a fresh env of each training
    task's rig (counted there); the last trial's measured RMS is recorded, averaged over the
    tasks (one trial; three with trial memory, whose first trial has none), and its command's
    RMS above 50 Hz (``effort``)."""

    def __init__(
        self,
        vecnorm: VecNormalize,
        ios: Sequence[PolicyIO],
        every: int,
        seed: int,
        progress: Any,
        repeat: int,
        on_eval: Callable[[int, float], bool] | None = None,
        cost: Lagrangian | None = None,
    ) -> None:
        super().__init__()
        self.on_eval, self.cost = on_eval, cost
        self.vecnorm, self.ios, self.every, self.repeat = vecnorm, list(ios), every, repeat
        self.seed, self.progress = (
            seed,
            progress if progress is not None and not progress.disable else None,
        )
        self.curve: list[tuple[int, float]] = []
        self.effort: list[float] = []
        self._next = 0
        self._trials = 3 if self.ios[0].spec.rl_memory > 0 else 1
        self._eval_envs = [as_rig(io.task).env() for io in self.ios]
        self.eval_steps = 0

    def evaluate(self) -> float:
        seeds = trial_seeds(self.seed, self._trials, 1, 0xE7A1, len(self.curve))
        rms, high = [], []
        for io, env in zip(self.ios, self._eval_envs, strict=True):
            agent = PolicyAgent.from_training(self.model, self.vecnorm, io)
            hist = run_trials(env, agent, self._trials, seed=seeds, keep="last")
            self.eval_steps += hist.env_steps
            rms.append(float(hist.rms_meas[-1, 0]))
            high.append(command_above_high(hist.records[-1].u, io.task.dt))
        self.effort.append(float(np.mean(high)))
        return float(np.mean(rms))

    def _on_rollout_end(self) -> None:
        if self.cost is not None:  # the dual step of a safe-RL training
            self.cost.update(self.num_timesteps * self.repeat)

    def _on_step(self) -> bool:
        t = self.num_timesteps * self.repeat  # env steps (a policy step holds ``repeat``)
        if self.progress is not None:
            self.progress.update(t - self.progress.n)  # rate-limited by the bar itself
        if t >= self._next:
            self.curve.append((t, self.evaluate()))
            self._next = t + self.every
            if self.progress is not None:
                self.progress.set_postfix(rms_mm=f"{1e3 * self.curve[-1][1]:.2f}", refresh=False)
            if self.on_eval is not None and not self.on_eval(*self.curve[-1]):
                return False  # stop training (e.g. a pruned hyperparameter trial)
        return True


def train_sb3(
    algo: str | type[BaseAlgorithm],
    hyperparameters: Mapping[str, Any],
    spec: RLIOConfig,
    *,
    total_steps: int,
    n_envs: int,
    eval_every_trials: int,
    task: Rig | TrialConfig | None = None,
    tasks: Sequence[Rig | TrialConfig] | None = None,
    seed: int = 0,
    base: Callable[[], EpisodicAgent] | None = None,
    tensorboard_log: str | None = None,
    progress: bool = False,
    on_eval: Callable[[int, float], bool] | None = None,
    policy_steps_per_update: int = 1,
    desc: str | None = None,
    cost: Lagrangian | None = None,
    stagger: int = 1,
) -> TrainResult:
    """Train an SB3 algorithm on ``task`` through the policy IO ``spec``.

    The policy sees the env through a :class:`~agents.rl.io.PolicyIO` of ``spec``; ``base`` (a
    factory of a feedback law that learns nothing) makes it a residual policy. Budgets and the
    curve are in env steps (a policy step with action repeat r is r env steps). Every
    ``eval_every_trials`` trials' worth of training (and at the start and the end) the policy
    runs fresh deterministic trials on the task's rig (counted: ``eval_steps``; the curve is
    what the position sensor reports, ``rms_meas``). Given trial configurations, each gets a
    rig of its own. TensorBoard logs go to ``tensorboard_log`` when given and tensorboard is
    installed. ``on_eval(env_steps, rms)`` is called after every evaluation; returning False
    stops the training there. One torch thread (MLP policies run best on CPU that way).

    Args:
        algo: the SB3 algorithm (its class, or its name in ``stable_baselines3``).
        hyperparameters: its keyword arguments besides policy, env, seed and device
            (``policy_kwargs["activation_fn"]`` may be ``"tanh"`` or ``"relu"``; ``gamma`` also
            discounts the reward normalization; ``action_noise_std`` σ becomes SB3's
            ``NormalActionNoise(0, σ)`` of the action's shape, an off-policy algorithm's
            exploration).
        spec: the policy IO settings.
        total_steps: training env steps, ≥ 1.
        n_envs: plants trained side by side (per task), ≥ 1.
        eval_every_trials: evaluation interval in trials' worth of training steps, ≥ 1.
        task: the task (default: the default task).
        tasks: several tasks at once instead of ``task`` (domain randomization:
            :class:`MixtureVecEnv`, ``n_envs`` plants per task); the curve is then the mean
            over the tasks and the agent acts on the first task (:meth:`PolicyAgent.retarget`
            moves it to another).
        seed: the training seed.
        base: a factory of the residual's feedback law (None: no residual).
        tensorboard_log: a TensorBoard log folder (None: none).
        progress: show a progress bar.
        on_eval: called with (env steps, RMS [m]) after each evaluation; False stops.
        policy_steps_per_update: the algorithm learns in whole chunks of this many policy
            steps per env (a PPO rollout); the progress bar's total is rounded up to them.
        desc: the progress bar's label (default: the algorithm's name).
        cost: a safe-RL training's Lagrange multiplier (:class:`~agents.rl.safety.Lagrangian`,
            one task only): the reward is penalized by λ times the measured cost, and λ is
            updated at every rollout's end (its ``history`` records it). None: no cost.
        stagger: phase groups of the training plants' trials (:class:`PolicyVecEnv`), in
            [1, n_envs]; above 1 only without ``base`` and ``cost``.

    Returns:
        The :class:`TrainResult`.
    """

    cls = algorithm(algo) if isinstance(algo, str) else algo
    if total_steps < 1 or n_envs < 1 or eval_every_trials < 1:
        raise ValueError("total_steps, n_envs and eval_every_trials must be positive")
    if tasks is not None and task is not None:
        raise ValueError("give task or tasks, not both")
    if cost is not None and tasks is not None:
        raise ValueError("a safe-RL cost trains on one task: give task, not tasks")
    tasks = [as_rig(task)] if tasks is None else [as_rig(t) for t in tasks]
    if not tasks:
        raise ValueError("tasks must not be empty")
    if len({t.dt for t in tasks}) != 1:
        raise ValueError("the tasks of one training must share dt")
    for t in tasks:
        spec.check(t)
    task = tasks[0]
    torch.set_num_threads(1)
    hp = dict(hyperparameters)
    if "policy_kwargs" in hp:
        hp["policy_kwargs"] = dict(hp["policy_kwargs"])
        act = hp["policy_kwargs"].get("activation_fn")
        if isinstance(act, str):
            hp["policy_kwargs"]["activation_fn"] = _ACTIVATIONS[act]
    vec: PolicyVecEnv | MixtureVecEnv = (
        PolicyVecEnv(n_envs, task, spec, base, cost, stagger)
        if len(tasks) == 1
        else MixtureVecEnv(tasks, n_envs, spec, base, stagger)
    )
    vec.seed(seed)
    if "action_noise_std" in hp:  # an exploration noise by its std: SB3 wants the noise object
        from stable_baselines3.common.noise import NormalActionNoise

        shape = vec.action_space.shape
        std = float(hp.pop("action_noise_std"))
        hp["action_noise"] = NormalActionNoise(np.zeros(shape), std * np.ones(shape))
    vecnorm = VecNormalize(
        VecMonitor(vec), norm_obs=True, norm_reward=True, clip_obs=10.0,
        gamma=hp.get("gamma", 0.99),
    )  # fmt: skip
    if tensorboard_log is not None:
        try:
            import tensorboard  # noqa: F401
        except ImportError:
            tensorboard_log = None
    model = cls(
        "MlpPolicy",
        vecnorm,
        seed=seed,
        device="cpu",
        verbose=0,
        tensorboard_log=tensorboard_log,
        **hp,
    )
    repeat = spec.rl_repeat
    per_update = vec.num_envs * int(policy_steps_per_update) * repeat
    bar = progress_bar(
        total=-(-total_steps // per_update) * per_update,
        desc=desc or cls.__name__,
        unit="step",
        enabled=progress,
    )
    ios = [vec.io] if isinstance(vec, PolicyVecEnv) else [p.io for p in vec.parts]
    cb = _EvalCallback(
        vecnorm, ios, eval_every_trials * task.n_steps, seed, bar, repeat, on_eval, cost
    )
    t0 = time.perf_counter()
    model.learn(total_timesteps=-(-total_steps // repeat), callback=cb)
    wall = time.perf_counter() - t0
    steps = int(model.num_timesteps) * repeat
    if cb.curve[-1][0] != steps:
        cb.curve.append((steps, cb.evaluate()))
    bar.close()
    agent = PolicyAgent.from_training(model, vecnorm, ios[0])
    return TrainResult(
        agent, steps, wall, cb.curve, dict(hyperparameters), cb.eval_steps, cb.effort
    )


_ACTIVATIONS: dict[str, Any] = {}
try:
    import torch.nn as _nn

    _ACTIVATIONS = {"tanh": _nn.Tanh, "relu": _nn.ReLU}
except ImportError:  # pragma: no cover - torch comes with SB3
    pass


def train_off_policy(
    algo: str,
    cfg: Any,
    *,
    total_steps: int | None,
    seed: int,
    task: TrialConfig | None,
    tasks: Sequence[TrialConfig] | None,
    base: Callable[[], EpisodicAgent] | None,
    tensorboard_log: str | None,
    progress: bool,
    on_eval: Callable[[int, float], bool] | None,
) -> TrainResult:
    """:func:`train_sb3` for an off-policy configuration (``SACConfig``, ``TD3Config``) whose
    settings are named ``<prefix>_*``: its steps, plants, evaluation interval, update period
    and staggering read from the fields of its prefix.

    Args:
        algo: the SB3 algorithm's name (``"SAC"``, ``"TD3"``).
        cfg: its configuration (``sb3_kwargs(dt)`` gives the algorithm's keywords).
        total_steps: training env steps (None: ``<prefix>_steps``).
        seed: the training seed.
        task: the task (None with ``tasks``: several; None and no tasks: the default task).
        tasks: several tasks at once instead of ``task``, or None.
        base: a factory of the residual's feedback law, or None.
        tensorboard_log: a TensorBoard log folder, or None.
        progress: show a progress bar.
        on_eval: called with (env steps, RMS [m]) after each evaluation; False stops.

    Returns:
        The :class:`TrainResult`.
    """
    p = cfg._prefix

    def own(name: str) -> Any:
        return getattr(cfg, f"{p}_{name}")

    dt = (tasks[0] if tasks else task or TrialConfig()).dt
    return train_sb3(
        algo,
        cfg.sb3_kwargs(dt),
        cfg,
        total_steps=own("steps") if total_steps is None else total_steps,
        n_envs=own("envs"),
        eval_every_trials=own("eval_trials"),
        task=task,
        tasks=tasks,
        seed=seed,
        base=base,
        tensorboard_log=tensorboard_log,
        progress=progress,
        on_eval=on_eval,
        policy_steps_per_update=own("train_freq"),
        desc=algo,
        stagger=own("envs") if own("stagger") else 1,
    )
