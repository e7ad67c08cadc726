"""The RL side: the policy IO (preview, trial memory, repeat, velocity filter, residual), its
settings' checks, PPO training through it, and saved policies."""

from __future__ import annotations

import copy
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import pneumatic_gym  # noqa: F401
from agents import methods
from agents.controllers.pid import PIDAgent
from agents.core.agent import EpisodicAgent, run_trials
from agents.rl.configs import PPOConfig, RLIOConfig
from agents.rl.io import PolicyIO, offsets
from pneumatic_gym.config import TrialConfig
from tests.conftest import requires_sb3

TASK = TrialConfig(duration=0.5)


class _Scripted(EpisodicAgent):
    """Drives a PolicyIO with a fixed action sequence a(k) (float[N]), returns the commands."""

    def __init__(self, io: PolicyIO, actions: np.ndarray) -> None:
        self.io, self.actions = io, actions
        self.features: list[np.ndarray] = []
        self.policy_steps: list[int] = []

    def begin_trial(self, batch: int, n_steps: int, dt: float) -> None:
        self.io.begin_trial(batch)
        self.features = []
        self.policy_steps = []

    def act(self, obs, info):
        self.io.record(info)
        k = int(info["k"][0])
        if self.io.due():
            self.features.append(self.io.features(obs))
            self.policy_steps.append(k)
            self.io.set_action(np.full(len(obs), self.actions[k]))
        return self.io.command(obs, info)[:, None]


def test_offsets_spread_over_the_horizon() -> None:
    assert offsets(0.0, 10, 1e-3).size == 0
    np.testing.assert_array_equal(offsets(0.05, 5, 1e-3), [10, 20, 30, 40, 50])
    np.testing.assert_array_equal(offsets(0.002, 10, 1e-3), [1, 2])  # no duplicates


def test_preview_features_are_the_reference_ahead() -> None:
    io = PolicyIO(RLIOConfig(rl_preview=0.05, rl_preview_points=5), TASK, None)
    agent = _Scripted(io, np.zeros(TASK.n_steps))
    run_trials(gym.make("PneumaticServo-v0", config=TASK), agent, 1, seed=0)
    ref = TASK.reference_array
    k = 100
    want = (ref[k + np.array([10, 20, 30, 40, 50])] - ref[k]) / TASK.error_scale
    np.testing.assert_allclose(agent.features[k][0, 10:15], want, rtol=1e-5, atol=1e-6)
    assert io.dim == 15 and io.observation_space().shape == (15,)


def test_trial_memory_holds_the_previous_trials_error_and_action() -> None:
    spec = RLIOConfig(rl_memory=0.02, rl_memory_points=2)
    io = PolicyIO(spec, TASK, None)
    acts = 0.3 * np.sin(np.arange(TASK.n_steps) / 40.0)
    agent = _Scripted(io, acts)
    env = gym.make("PneumaticServo-v0", config=TASK)
    first = run_trials(env, agent, 1, seed=0, keep="all").records[0]
    assert all(np.all(f[0, 10:] == 0) for f in agent.features)  # no memory in trial 1
    run_trials(env, agent, 1, seed=1)
    e1 = first.error[0]  # measured error of trial 1, float[N+1]
    for k in (0, 57, TASK.n_steps - 5):
        f = agent.features[k][0]
        idx = np.minimum(k + np.array([0, 10, 20]), TASK.n_steps - 1)
        np.testing.assert_allclose(f[10:13], e1[idx] / TASK.error_scale, rtol=1e-5, atol=1e-6)
        assert f[13] == pytest.approx(acts[k], rel=1e-6)


def test_action_repeat_holds_the_action_and_asks_every_r_steps() -> None:
    io = PolicyIO(RLIOConfig(rl_repeat=5), TASK, None)
    acts = np.linspace(-0.5, 0.5, TASK.n_steps)
    agent = _Scripted(io, acts)
    rec = run_trials(gym.make("PneumaticServo-v0", config=TASK), agent, 1, seed=0).records[0]
    assert agent.policy_steps == list(range(0, TASK.n_steps, 5))
    held = np.repeat(acts[::5], 5)[: TASK.n_steps]
    np.testing.assert_allclose(rec.u[0], held, rtol=1e-6)


def test_residual_command_is_the_base_plus_the_scaled_action() -> None:
    spec = RLIOConfig(rl_residual_scale=0.1)
    io = PolicyIO(spec, TASK, PIDAgent(20.0, 0.0, 0.0))
    agent = _Scripted(io, np.full(TASK.n_steps, 0.5))
    rec = run_trials(gym.make("PneumaticServo-v0", config=TASK), agent, 1, seed=0).records[0]
    pid = 20.0 * rec.error[0, :-1]
    np.testing.assert_allclose(rec.u[0], np.clip(pid + 0.05, -1, 1), rtol=1e-6, atol=1e-7)


def test_velocity_filter_replaces_the_envs_estimate() -> None:
    env = gym.make("PneumaticServo-v0", config=TASK)
    tau = 0.05
    same = _Scripted(PolicyIO(RLIOConfig(), TASK, None), np.full(TASK.n_steps, 0.3))
    slow = _Scripted(PolicyIO(RLIOConfig(rl_velocity_tau=tau), TASK, None), same.actions)
    rec = run_trials(env, same, 1, seed=0).records[0]
    run_trials(env, slow, 1, seed=0)
    v_env = np.array([f[0, 5] for f in same.features])
    v_slow = np.array([f[0, 5] for f in slow.features])
    # the first-order low-pass of the measured position's difference quotient, by hand
    dy = np.diff(rec.y_meas[0, : TASK.n_steps]) / TASK.dt
    want = np.zeros(TASK.n_steps)
    for k in range(1, TASK.n_steps):
        want[k] = want[k - 1] + TASK.dt / (tau + TASK.dt) * (dy[k - 1] - want[k - 1])
    np.testing.assert_allclose(v_slow, want, rtol=1e-4, atol=1e-5)
    assert np.abs(v_env - v_slow).max() > 0.05  # it replaced the env's 5 ms estimate


def test_io_settings_refuse_what_cannot_work() -> None:
    with pytest.raises(ValueError, match="rl_preview"):
        PolicyIO(RLIOConfig(rl_preview=0.5), TASK, None)
    with pytest.raises(ValueError, match="rl_memory"):
        PolicyIO(RLIOConfig(rl_memory=1.0), TASK, None)
    with pytest.raises(ValueError, match="rl_repeat"):
        PolicyIO(RLIOConfig(rl_repeat=500), TASK, None)
    learner = methods.get("q-ilc-force")  # a learner is not a feedback law
    from agents.controllers.pid import PID
    from agents.ilc.law import QILCAgent

    ilc = QILCAgent(PID(1.0, 0.0, 0.0), gamma=1.0, cutoff=5.0, dt=TASK.dt)
    assert learner.learns
    with pytest.raises(ValueError, match="feedback law"):
        PolicyIO(RLIOConfig(), TASK, ilc)
    with pytest.raises(ValueError, match="unknown loop 'wilc-ga'"):
        methods.get("ppo-residual@wilc-ga")  # a learner is no loop: it cannot be a base
    with pytest.raises(ValueError, match="ppo_sde"):
        PPOConfig(ppo_sde=1)  # type: ignore[arg-type]


def test_discount_is_a_horizon_in_seconds() -> None:
    assert PPOConfig(ppo_horizon=0.1).gamma(1e-3) == pytest.approx(0.99)
    assert PPOConfig(ppo_horizon=0.1, rl_repeat=5).gamma(1e-3) == pytest.approx(0.95)


@requires_sb3
def test_ppo_trains_through_the_io_and_round_trips(tmp_path: Path) -> None:
    from agents.rl.ppo import PPOAgent, train_ppo

    cfg = PPOConfig(
        rl_repeat=2, rl_preview=0.02, rl_memory=0.02, ppo_sde=True, ppo_activation="relu"
    )
    res = train_ppo(TASK, cfg, total_steps=2048, n_envs=2, seed=0)
    assert res.env_steps >= 2048 and res.curve[-1][0] == res.env_steps
    assert res.agent.io is not None and res.agent.io.dim == 10 + 10 + (1 + 10 + 1)
    res.agent.save(tmp_path / "m")
    loaded = PPOAgent.load(tmp_path / "m")
    env = gym.make("PneumaticServo-v0", config=TASK)
    a = run_trials(env, res.agent, 2, seed=3, keep="none").rms_true
    b = run_trials(env, loaded, 2, seed=3, keep="none").rms_true
    np.testing.assert_array_equal(a, b)
    # the last evaluation's command above 50 Hz is the trained agent's on the same seeds
    from agents.core.agent import trial_seeds
    from agents.core.diagnosis import command_above_high

    assert len(res.effort) == len(res.curve)
    seeds = trial_seeds(0, 3, 1, 0xE7A1, len(res.curve) - 1)  # 3 trials: it has trial memory
    from agents.core.rig import as_rig

    rig_env = as_rig(TASK).env()  # the evaluation's env
    last = run_trials(rig_env, res.agent, 3, seed=seeds, keep="last").records[-1]
    # (approx: the last evaluation may run before the final update's last minibatch)
    assert res.effort[-1] == pytest.approx(command_above_high(last.u, TASK.dt), rel=1e-3)
    assert res.effort[-1] > 0


def test_a_fixed_feedforward_of_one_profile_serves_any_batch() -> None:
    from agents.ilc.law import FixedFeedforward

    class Zero:
        def reset(self, batch: int) -> None:
            pass

        def __call__(self, e: np.ndarray) -> np.ndarray:
            return 0.0 * e

    profile = np.linspace(-1.0, 1.0, 5)
    ff = FixedFeedforward(Zero(), profile)
    ff.begin_trial(3, 5, 1e-3)
    assert ff.u_l is not None and ff.u_l.shape == (3, 5)
    np.testing.assert_array_equal(ff.u_l, np.repeat(profile[None], 3, axis=0))
    with pytest.raises(ValueError, match="5 samples, the trial 6"):
        ff.begin_trial(1, 6, 1e-3)
    with pytest.raises(ValueError, match="u_l"):
        FixedFeedforward(Zero(), np.full(4, np.nan))


@requires_sb3
def test_a_residual_on_a_frozen_ilc_counts_the_ilc_and_keeps_its_profile() -> None:
    """``rl_base_ilc``: the ILC learns on the loop for its trials (counted in the row's budget),
    then its profile is frozen under the policy: evaluation trials do not change it."""
    task = TrialConfig(duration=2.0)
    row = methods.get("ppo-residual@force-pd")
    cfg = row.config(ppo_steps=2048, ppo_envs=2, rl_base_ilc="noilc", rl_base_ilc_trials=2)
    built = row.build(task, cfg, seed=0)
    info = built.info
    ilc = methods.get("noilc@force-pd").build(task, seed=0)
    loop_steps = info["base_steps"]  # the loop's own build, counted once
    assert info["base_ilc_steps"] == ilc.tuning_steps - loop_steps + 2 * task.n_steps
    assert built.tuning_steps >= loop_steps + info["base_ilc_steps"] + 2048
    assert len(info["base_ilc_rms_meas_m"]) == 2
    base = copy.deepcopy(built.agent.io.base)  # type: ignore[attr-defined]
    env = gym.make("PneumaticServo-v0", config=task)
    before = np.array(base.u_l[0])
    assert np.abs(before).max() > 1.0  # a learned force profile [N], not zeros
    run_trials(env, base, 2, seed=5, keep="none")  # the base alone, two trials
    np.testing.assert_array_equal(base.u_l[0], before)  # nothing learned between them
    run_trials(env, built.agent, 1, seed=5, keep="none")
    with pytest.raises(ValueError, match="rl_base_ilc"):
        row.config(rl_base_ilc="wilc")
    plain = methods.get("ppo")
    with pytest.raises(ValueError, match="rl_base_ilc='noilc' is for residual rows"):
        plain.check(task, plain.config(rl_base_ilc="noilc"))


@requires_sb3
def test_residual_ppo_row_counts_its_base_and_starts_at_the_base() -> None:
    task = TrialConfig(duration=2.0)
    rec = methods.get("ppo-residual@zn-pid")
    cfg = rec.config(ppo_steps=2048, ppo_envs=2)
    built = rec.build(task, cfg, seed=0)
    base = methods.get("zn-pid").build(task, seed=0)
    assert built.tuning_steps >= base.tuning_steps + 2048
    assert built.info["base_steps"] == base.tuning_steps
    env = gym.make("PneumaticServo-v0", config=task)
    r_res = run_trials(env, built.agent, 1, seed=5, keep="none").rms_true[0, 0]
    r_base = run_trials(env, base.agent, 1, seed=5, keep="none").rms_true[0, 0]
    # an untrained policy's mean action is near 0: the residual row starts near its base
    assert abs(r_res - r_base) < 0.5 * r_base
    with pytest.raises(ValueError, match="residual"):
        from agents.rl.ppo import PPOAgent

        d = Path(__file__).parent / "_tmp_residual"
        try:
            built.agent.save(d / "m")
            PPOAgent.load(d / "m")
        finally:
            for f in d.glob("*"):
                f.unlink()
            d.rmdir()


@requires_sb3
def test_bench_refuses_a_preview_longer_than_the_trial() -> None:
    from agents.cli import main

    with pytest.raises(SystemExit) as exc:
        main(["bench", "--methods", "ppo", "--rl-preview", "10", "--trials", "1"])
    assert exc.value.code == 2


@requires_sb3
def test_any_sb3_algorithm_trains_on_the_policy_env() -> None:
    from stable_baselines3 import SAC

    from agents.rl.ppo import MixtureVecEnv, PolicyVecEnv

    env = PolicyVecEnv(2, TASK, RLIOConfig(rl_memory=0.02, rl_preview=0.02))
    model = SAC("MlpPolicy", env, learning_starts=50, seed=0).learn(200)
    assert model.num_timesteps >= 200
    assert env.observation_space.shape == (PolicyIO(env.io.spec, TASK, None).dim,)
    mix = MixtureVecEnv([TASK, TrialConfig(duration=0.3)], 1, RLIOConfig())
    obs = mix.reset()
    assert obs.shape == (2, 10)
    ended = 0
    for _ in range(500):  # the 0.3 s part ends its trials apart from the 0.5 s part
        obs, _, done, infos = mix.step(np.zeros((2, 1), np.float32))
        ended += int(done[1])
        assert not done[0] or infos[0]["terminal_observation"].shape == (10,)
    assert ended == 1


def test_fixed_laws_tuned_on_a_task_mixture_count_steps_and_score_the_geometric_mean() -> None:
    pytest.importorskip("optuna")
    from agents.bench.distribution import pid_law, tune_on_tasks

    tasks = [
        TrialConfig(duration=0.5),
        TrialConfig(duration=0.3, reference_kwargs={"frequency": 2.0, "amplitude": 0.02}),
    ]
    per_round = 4 * (500 + 300)
    start = [{"kp": 20.0, "ki": 2000.0, "kd": 3.0}]
    tuned = tune_on_tasks(pid_law(), tasks, 2 * per_round + 10, batch=4, seed=0, start=start)
    assert tuned.env_steps == 2 * per_round  # whole rounds within the budget
    assert len(tuned.history) == 2
    # the score is the geometric mean of one trial per task, re-measurable with the same seeds
    agent = tuned.agent()
    assert all(lo <= tuned.params[n] <= hi for n, lo, hi, _ in pid_law().space)
    rms = []
    for t in tasks:
        env = gym.make("PneumaticServo-v0", config=t)
        rms.append(run_trials(env, agent, 1, seed=123, keep="none").rms_true[0, 0])
    assert np.exp(np.mean(np.log(rms))) == pytest.approx(tuned.score_m, rel=0.05)
    with pytest.raises(ValueError, match="budget"):
        tune_on_tasks(pid_law(), tasks, per_round - 1, batch=4)


@requires_sb3
def test_a_saved_policy_keeps_a_dotted_name_whole(tmp_path: Path) -> None:
    """A run saves agents as TASK_METHOD_seedN: freq-0.25hz's must not be cut at its dot (every
    seed would overwrite one freq-0.zip)."""
    from agents.rl.ppo import PPOAgent, train_ppo

    res = train_ppo(TrialConfig(duration=0.256), total_steps=512, n_envs=2, seed=0)
    for seed in (0, 1):
        res.agent.save(tmp_path / f"freq-0.25hz_ppo_seed{seed}")
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == [
        f"freq-0.25hz_ppo_seed{s}{ext}" for s in (0, 1) for ext in (".norm.npz", ".zip")
    ]
    loaded = PPOAgent.load(tmp_path / "freq-0.25hz_ppo_seed1")
    np.testing.assert_array_equal(loaded.obs_mean, res.agent.obs_mean)


@requires_sb3
def test_staggered_plants_restart_one_by_one_and_run_whole_trials_out_of_phase() -> None:
    from agents.rl.sb3 import PolicyVecEnv

    quiet = TrialConfig(duration=0.5, sensor="noise_free")  # a zero command gives one trial
    env = PolicyVecEnv(4, quiet, RLIOConfig(rl_memory=0.02), stagger=4)
    np.testing.assert_array_equal(env.cuts, [0, 125, 250, 375])
    first = env.reset()
    ends: list[tuple[int, int, bool]] = []  # (policy step, plant, truncated)
    trials: dict[int, list[np.ndarray]] = {i: [] for i in range(4)}
    for t in range(1, 1126):
        obs, _, done, infos = env.step(np.zeros((4, 1), np.float32))
        for i in np.flatnonzero(done):
            ends.append((t, int(i), infos[i]["TimeLimit.truncated"]))
            assert infos[i]["terminal_observation"].shape == obs[i].shape
            np.testing.assert_array_equal(obs[i, :10], first[0, :10])  # a fresh trial's start
            trials[int(i)].append(env.io._prev_e[i].copy())
    # group g's first trial is cut after g·125 samples, then every trial runs its 500 samples
    assert ends == [
        (125, 1, True), (250, 2, True), (375, 3, True), (500, 0, False), (625, 1, False),
        (750, 2, False), (875, 3, False), (1000, 0, False), (1125, 1, False),
    ]  # fmt: skip
    # a whole trial is the same in every phase group (no noise: the same errors)
    np.testing.assert_allclose(trials[1][1], trials[0][0], atol=1e-12)
    np.testing.assert_allclose(trials[3][1], trials[0][1], atol=1e-12)
    assert np.count_nonzero(trials[1][0]) <= 126  # the cut trial holds its 125 samples


@requires_sb3
def test_staggering_is_refused_where_plants_must_restart_together() -> None:
    from agents.rl.safety import Lagrangian
    from agents.rl.sb3 import PolicyVecEnv

    with pytest.raises(ValueError, match="stagger = 5 must be in"):
        PolicyVecEnv(4, TASK, RLIOConfig(), stagger=5)
    with pytest.raises(ValueError, match="residual base"):
        PolicyVecEnv(4, TASK, RLIOConfig(), base=lambda: PIDAgent(1, 0, 0), stagger=2)
    with pytest.raises(ValueError, match="safe-RL cost"):
        PolicyVecEnv(4, TASK, RLIOConfig(), cost=Lagrangian(1.0, 0.0, 0.0), stagger=2)
    with pytest.raises(ValueError, match="multiple of rl_repeat = 3"):
        PolicyVecEnv(4, TASK, RLIOConfig(rl_repeat=3), stagger=2)
    with pytest.raises(ValueError, match=r"PPOConfig\.ppo_stagger must be True or False"):
        PPOConfig(ppo_stagger=9)
    io = PolicyIO(RLIOConfig(), TASK, PIDAgent(1, 0, 0))
    io.begin_trial(2)
    with pytest.raises(ValueError, match="residual base restarts all"):
        io.restart(np.array([True, False]))


@requires_sb3
@pytest.mark.parametrize("algo", ["ppo-gsde", "ppo-gaussian", "sac"])
def test_the_evaluation_acts_as_the_models_own_deterministic_predict(algo: str) -> None:
    from agents.rl.ppo import train_ppo
    from agents.rl.sb3 import PolicyAgent, PolicyVecEnv

    if algo == "sac":  # any other policy: its own _predict
        from stable_baselines3 import SAC

        vec = PolicyVecEnv(2, TASK, RLIOConfig())
        model = SAC("MlpPolicy", vec, learning_starts=50, seed=0).learn(100)
        agent = PolicyAgent(model, np.zeros(10), np.ones(10), io=PolicyIO(RLIOConfig(), TASK, None))
    else:
        cfg = PPOConfig(ppo_rollout=32, ppo_batch=64, ppo_sde=algo == "ppo-gsde")
        agent = train_ppo(TASK, cfg, total_steps=256, n_envs=2).agent
    env = gym.make("PneumaticServo-v0", config=TASK)
    obs, info = env.reset(seed=3)
    agent.begin_trial(1, TASK.n_steps, TASK.dt)
    batch = {k: np.asarray([v]) for k, v in info.items() if not k.startswith("_")}
    u = agent.act(obs[None], batch)
    z = np.clip(
        (agent.io.features(obs[None]) - agent.obs_mean) / np.sqrt(agent.obs_var + agent.epsilon),
        -agent.clip_obs,
        agent.clip_obs,
    ).astype(np.float32)
    want, _ = agent.model.predict(z, deterministic=True)
    np.testing.assert_allclose(u[:, 0], np.clip(want[:, 0], -1, 1), rtol=1e-6)
    # PPO's MLP actor runs as plain torch functions, bitwise the modules' own forward pass
    assert (agent._ops is not None) == (algo != "sac")
    if algo != "sac":
        import torch

        policy = agent.model.policy
        zs = np.random.default_rng(0).normal(size=(64, 1, z.shape[1])).astype(np.float32)
        for zi in zs:
            with torch.no_grad():
                mod = policy.action_net(policy.mlp_extractor.forward_actor(torch.as_tensor(zi)))
            np.testing.assert_array_equal(agent._deterministic(zi), mod.numpy())


def test_the_action_low_pass_is_a_first_order_filter_and_a_feature() -> None:
    tau = 0.01
    io = PolicyIO(RLIOConfig(rl_action_tau=tau), TASK, None)
    assert io.dim == 11
    agent = _Scripted(io, np.ones(TASK.n_steps))
    hist = run_trials(gym.make("PneumaticServo-v0", config=TASK), agent, 1, seed=0, keep="all")
    u = hist.records[0].u[0]
    a = TASK.dt / (tau + TASK.dt)
    k = np.arange(1, 51)
    np.testing.assert_allclose(u[:50], 1 - (1 - a) ** k, rtol=1e-6)  # the step response
    # the feature at step k is the filter's output after the commands before k
    np.testing.assert_allclose([f[0, 10] for f in agent.features[1:51]], u[:50], rtol=1e-6)
    with pytest.raises(ValueError, match="rl_action_tau"):
        RLIOConfig(rl_action_tau=-0.1)


def test_a_reference_only_policy_sees_no_measurement() -> None:
    spec = RLIOConfig(rl_observe="reference", rl_preview=0.02, rl_preview_points=2)
    io = PolicyIO(spec, TASK, None)
    assert io.dim == 3 + 2 and io.observation_space().shape == (5,)
    # the same actions on two noise draws: different measurements, identical features
    feats = []
    for seed in (0, 1):
        agent = _Scripted(PolicyIO(spec, TASK, None), np.linspace(-0.3, 0.3, TASK.n_steps))
        run_trials(gym.make("PneumaticServo-v0", config=TASK), agent, 1, seed=seed)
        feats.append(np.concatenate(agent.features))
    np.testing.assert_array_equal(feats[0], feats[1])
    k = np.arange(TASK.n_steps)
    np.testing.assert_allclose(feats[0][:, 2], k / TASK.n_steps, atol=1e-6)  # the phase
    full = _Scripted(PolicyIO(RLIOConfig(), TASK, None), np.zeros(TASK.n_steps))
    run_trials(gym.make("PneumaticServo-v0", config=TASK), full, 1, seed=0)
    np.testing.assert_allclose(np.concatenate(full.features)[:, [2, 3, 8]], feats[0][:, :3])
    with pytest.raises(ValueError, match="rl_observe"):
        RLIOConfig(rl_observe="pressures")


def test_a_residual_into_the_demand_is_a_feedforward_through_the_inner_loop() -> None:
    from agents.controllers.configs import ForceLoopConfig
    from agents.ilc.law import FixedFeedforward
    from agents.methods.loops import build_force_loop
    from pneumatic_gym import tasks as suite

    task = suite.get("default").config.replace(duration=2.0)  # long enough to identify
    loop = build_force_loop(task, ForceLoopConfig(), 0)

    def base(u_l: np.ndarray) -> FixedFeedforward:
        return FixedFeedforward(loop.feedback(1), u_l, actuator=loop.actuator(1), u_max=loop.u_max)

    a = np.where(np.arange(task.n_steps) < 700, 0.5, -0.25)
    spec = RLIOConfig(rl_residual_into="demand", rl_residual_demand=12.0)
    policy = _Scripted(PolicyIO(spec, task, base(np.zeros((1, task.n_steps)))), a)
    got = run_trials(gym.make("PneumaticServo-v0", config=task), policy, 1, seed=4, keep="all")
    # the same profile 12 N · a(k) as a fixed feedforward of the same loop: the same commands
    same = base(12.0 * a[None])
    want = run_trials(gym.make("PneumaticServo-v0", config=task), same, 1, seed=4, keep="all")
    np.testing.assert_allclose(got.records[0].u, want.records[0].u, rtol=0, atol=1e-12)
    # into the command instead, the commands differ: the inner loop is not in between
    plain = RLIOConfig(rl_residual_scale=0.2)
    policy = _Scripted(PolicyIO(plain, task, base(np.zeros((1, task.n_steps)))), a)
    other = run_trials(gym.make("PneumaticServo-v0", config=task), policy, 1, seed=4, keep="all")
    assert np.max(np.abs(other.records[0].u - want.records[0].u)) > 0.05
    with pytest.raises(ValueError, match="rl_residual_into='demand' needs a residual base"):
        PolicyIO(spec, task, PIDAgent(kp=20.0, ki=0.0, kd=0.0))


@requires_sb3
def test_the_effort_term_charges_the_commands_squared_change() -> None:
    from agents.rl.sb3 import PolicyVecEnv

    quiet = TrialConfig(duration=0.5, sensor="noise_free")
    costly = PolicyVecEnv(1, quiet, RLIOConfig(rl_du_cost=2.0))
    plain = PolicyVecEnv(1, quiet, RLIOConfig())
    costly.reset(), plain.reset()
    gaps = []
    for a in (0.5, -0.5, -0.5, 0.25):
        act = np.full((1, 1), a, np.float32)
        gaps.append(float(plain.step(act)[1][0] - costly.step(act)[1][0]))
    np.testing.assert_allclose(gaps, [2 * 0.25, 2 * 1.0, 0.0, 2 * 0.5625], rtol=1e-5)
    with pytest.raises(ValueError, match="rl_du_cost"):
        RLIOConfig(rl_du_cost=-1.0)


def test_sac_settings_map_to_sb3_and_a_residual_refuses_staggering() -> None:
    from agents.rl.configs import SACConfig, SACResidualConfig

    hp = SACConfig(sac_horizon=0.1, sac_gradient_steps=8, sac_ent_init=0.1).sb3_kwargs(1e-3)
    assert hp["gamma"] == pytest.approx(0.95)  # rl_repeat 5 by default: 5 ms per policy step
    assert hp["gradient_steps"] == 8 and hp["ent_coef"] == "auto_0.1"
    assert hp["policy_kwargs"] == {"net_arch": [256, 256], "activation_fn": "relu"}
    assert not SACResidualConfig().sac_stagger and SACResidualConfig().rl_preview == 0.05
    with pytest.raises(ValueError, match="sac_stagger must be False"):
        SACResidualConfig(sac_stagger=True)
    with pytest.raises(ValueError, match="sac_gradient_steps"):
        SACConfig(sac_gradient_steps=0)
    with pytest.raises(ValueError, match="sac_stagger needs a trial of whole policy steps"):
        SACConfig().check(TrialConfig(duration=0.512))  # before any env is built
    SACConfig(sac_stagger=False).check(TrialConfig(duration=0.512))
    with pytest.raises(ValueError, match="ppo_stagger needs"):
        PPOConfig(rl_repeat=5).check(TrialConfig(duration=0.512))


@requires_sb3
def test_sac_rows_train_count_their_steps_and_the_residual_starts_at_its_base() -> None:
    task = TrialConfig(duration=0.5)
    plain = methods.get("sac")
    built = plain.build(task, plain.config(sac_steps=2000, sac_envs=4, sac_learning_starts=200))
    steps, _ = built.info["curve"][-1]
    assert steps >= 2000 and built.tuning_steps == steps + built.info["eval_steps"]
    assert built.info["hyperparameters"]["gradient_steps"] == 4
    res = methods.get("sac-residual@zn-pid")
    cfg = res.config(sac_steps=1000, sac_envs=2, sac_learning_starts=10_000)  # no update yet
    b = res.build(task, cfg, seed=0)
    base = methods.get("zn-pid").build(task, seed=0)
    assert b.info["base_steps"] == base.tuning_steps
    assert b.tuning_steps == base.tuning_steps + b.info["curve"][-1][0] + b.info["eval_steps"]
    env = gym.make("PneumaticServo-v0", config=task)
    r_res = run_trials(env, b.agent, 1, seed=5, keep="none").rms_true[0, 0]
    r_base = run_trials(env, base.agent, 1, seed=5, keep="none").rms_true[0, 0]
    # SAC's deterministic action is the squashed mean, near 0 before any update
    assert abs(r_res - r_base) < 0.5 * r_base


def test_td3_settings_map_to_sb3_and_a_residual_refuses_staggering() -> None:
    from agents.rl.configs import TD3Config, TD3ResidualConfig

    hp = TD3Config(td3_horizon=0.1, td3_action_noise=0.3, td3_policy_delay=3).sb3_kwargs(1e-3)
    assert hp["gamma"] == pytest.approx(0.95)  # 5 ms per policy step
    assert hp["action_noise_std"] == 0.3 and hp["policy_delay"] == 3
    assert hp["target_policy_noise"] == 0.2 and hp["target_noise_clip"] == 0.5
    assert hp["policy_kwargs"] == {"net_arch": [256, 256], "activation_fn": "relu"}
    assert not TD3ResidualConfig().td3_stagger and TD3ResidualConfig().rl_preview == 0.05
    with pytest.raises(ValueError, match="td3_stagger must be False"):
        TD3ResidualConfig(td3_stagger=True)
    with pytest.raises(ValueError, match="td3_action_noise"):
        TD3Config(td3_action_noise=-0.1)
    with pytest.raises(ValueError, match="td3_stagger needs a trial of whole policy steps"):
        TD3Config().check(TrialConfig(duration=0.512))  # before any env is built


@requires_sb3
def test_td3_explores_with_its_gaussian_noise_and_counts_its_steps() -> None:
    from agents.rl.configs import TD3Config
    from agents.rl.td3 import train_td3

    task = TrialConfig(duration=0.5)
    cfg = TD3Config(td3_envs=2, td3_learning_starts=200, td3_action_noise=0.2)
    res = train_td3(task, cfg, total_steps=2000, seed=0)
    assert res.env_steps >= 2000 and res.curve[-1][0] == res.env_steps
    assert res.hyperparameters["action_noise_std"] == 0.2  # recorded as given (JSON-able)
    noise = res.agent.model.action_noise  # SB3 wraps it per env: one N(0, 0.2) per plant
    assert len(noise.noises) == 2 and all(n._sigma.tolist() == [0.2] for n in noise.noises)
    plain = methods.get("td3")
    built = plain.build(task, plain.config(td3_steps=2000, td3_envs=2, td3_learning_starts=200))
    steps, _ = built.info["curve"][-1]
    assert built.tuning_steps == steps + built.info["eval_steps"]
    assert built.agent.name == "TD3"
