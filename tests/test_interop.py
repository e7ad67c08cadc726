"""The env with the tools RL users run: Gymnasium wrappers, video, SB3, rl_zoo3, spawn workers,
plain-data configuration, and one episode-end convention everywhere."""

from __future__ import annotations

import functools
import re
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from conftest import requires_moviepy, requires_sb3, requires_zoo

import pneumatic_gym  # noqa: F401
from pneumatic_gym import DisturbanceParams, SensorParams, TrialConfig

SHORT = {"duration": 0.05}  # 50 steps per trial


def run_trial(env: gym.Env, seed: int = 0) -> tuple[int, bool, bool, dict]:
    """Step ``env`` with a fixed P law until the episode ends; (steps, terminated, truncated,
    last info)."""
    obs, _ = env.reset(seed=seed)
    k = 0
    while True:
        u = np.clip(np.asarray(obs, np.float64).reshape(-1)[:1] * 0.5, -1, 1)
        obs, _, term, trunc, info = env.step(u.astype(np.float32))
        k += 1
        if term or trunc:
            return k, term, trunc, info


# ---- episode end and max_episode_steps
@pytest.mark.parametrize(("duration", "dt"), [(0.05, 1e-3), (4.0, 1e-3), (8.0, 1e-3), (1.0, 5e-4)])
def test_spec_max_episode_steps_is_the_trial_length(duration: float, dt: float) -> None:
    env = gym.make("PneumaticServo-v0", duration=duration, dt=dt)
    assert env.spec is not None
    assert env.spec.max_episode_steps == env.unwrapped.n_steps == round(duration / dt)
    assert env.unwrapped.metadata["render_fps"] == pytest.approx(1.0 / dt)


def test_trial_end_is_terminated_not_truncated_and_time_aware_observation_works() -> None:
    env = gym.wrappers.TimeAwareObservation(gym.make("PneumaticServo-v0", **SHORT))
    obs, _ = env.reset(seed=0)
    assert obs.shape == (11,) and obs[-1] == 0.0
    k, term, trunc, info = run_trial(env)
    assert (k, term, trunc) == (50, True, False)
    assert "rms_true" in info and info["rms_true"] > 0


def test_wrapper_chain_runs_whole_trials() -> None:
    env = gym.make("PneumaticServo-v0", **SHORT)
    env = gym.wrappers.ClipAction(env)
    env = gym.wrappers.NormalizeObservation(env)
    env = gym.wrappers.TimeAwareObservation(env)
    env = gym.wrappers.FrameStackObservation(env, 4)
    env = gym.wrappers.RecordEpisodeStatistics(env)
    for seed in (0, 1):
        k, term, _, info = run_trial(env, seed)
        assert term and k == 50
        assert info["episode"]["l"] == 50


def test_a_shorter_time_limit_truncates_and_reports_the_partial_rms() -> None:
    env = gym.make("PneumaticServo-v0", max_episode_steps=30, **SHORT)
    k, term, trunc, info = run_trial(env)
    assert (k, term, trunc) == (30, False, True)
    traj = env.unwrapped.trajectory()
    e = traj["y_ref"][1:] - traj["y_true"][1:]
    assert e.size == 30
    assert info["rms_true"] == pytest.approx(np.sqrt(np.mean(e**2)), rel=1e-9)


# ---- rendering
def test_render_redraws_every_render_every_steps_and_reuses_the_frame_between() -> None:
    env = gym.make("PneumaticServo-v0", render_mode="rgb_array", render_every=5, duration=0.012)
    env.reset(seed=0)
    first = env.render()
    assert first.shape == (384, 512, 3) and first.dtype == np.uint8
    assert not first.flags.writeable
    frames = [first]
    for _ in range(12):
        env.step(np.array([1.0], np.float32))  # full valve: the error grows past the axis range
        frames.append(env.render())
    same_as_previous = [frames[k] is frames[k - 1] for k in range(1, 13)]
    # redraws at k = 5, 10 and at the end of the trial (k = 12)
    assert same_as_previous == [True] * 4 + [False] + [True] * 4 + [False] + [True, False]
    assert not np.array_equal(frames[0], frames[-1])  # the lines moved
    env.close()


def test_render_every_is_checked() -> None:
    with pytest.raises(ValueError, match="render_every"):
        gym.make("PneumaticServo-v0", render_mode="rgb_array", render_every=0)


@requires_moviepy
def test_record_video_of_a_whole_trial(tmp_path: Path) -> None:
    from moviepy import VideoFileClip

    env = gym.make("PneumaticServo-v0", render_mode="rgb_array", duration=0.2)
    env = gym.wrappers.RecordVideo(env, str(tmp_path / "video"), episode_trigger=lambda _: True)
    env.reset(seed=0)
    distinct = set()
    for _ in range(200):
        env.step(np.array([0.1], np.float32))
        distinct.update(id(f) for f in env.recorded_frames)
    # 201 frames (one per step and the reset), 11 distinct images: every 20 ms and the last
    assert len(env.recorded_frames) == 201 and len(distinct) == 11
    env.close()
    videos = list((tmp_path / "video").glob("*.mp4"))
    assert len(videos) == 1
    with VideoFileClip(str(videos[0])) as clip:
        assert clip.duration == pytest.approx(0.2, abs=0.01)  # real time: render_fps = 1/dt


# ---- plain-data configuration
def test_plant_sensor_and_disturbance_from_plain_data() -> None:
    env = gym.make(
        "PneumaticServo-v0",
        params={"cylinder": {"mass": 3.0}, "friction.coulomb": 20.0},
        sensor={"noise_std": 0.0},
        disturbance="typical",
    )
    cfg = env.unwrapped.config
    assert cfg.params.cylinder.mass == 3.0 and cfg.params.friction.coulomb == 20.0
    assert cfg.sensor == SensorParams(noise_std=0.0)
    assert cfg.disturbance == DisturbanceParams.typical()
    assert TrialConfig(sensor="noise_free").sensor.noise_std == 0.0


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"sensor": {"noise": 0.0}}, r"sensor: unknown field\(s\) \['noise'\]"),
        ({"sensor": {"noise_std": -1.0}}, "sensor: SensorParams.noise_std"),
        ({"params": {"cylinder": {"mas": 3.0}}}, "params: unknown parameter 'cylinder.mas'"),
        ({"params": {"cylinder": {"mass": "3"}}}, "params: CylinderParams.mass"),
        ({"disturbance": "strong"}, "disturbance: unknown preset 'strong'; known: none, typical"),
        ({"sensor": 3}, "sensor must be a SensorParams, a preset name or a dict"),
    ],
)
def test_plain_data_is_validated_like_the_dataclasses(kwargs: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        gym.make("PneumaticServo-v0", **kwargs)


def test_config_round_trips_through_plain_data() -> None:
    cfg = TrialConfig(
        params={"friction": {"coulomb": 25.0}},
        disturbance="typical",
        randomize={"cylinder.mass": (1.5, 3.0)},
        reference=np.linspace(0.05, 0.1, 101),
        init_error_std=1e-4,
    )
    back = TrialConfig.from_dict(cfg.to_dict())
    assert back == cfg and back.fingerprint() == cfg.fingerprint()
    with pytest.raises(ValueError, match="unknown TrialConfig field"):
        TrialConfig.from_dict({"duraton": 2.0})


# ---- workers started with spawn
def test_spawn_workers_make_the_env_with_the_module_prefix() -> None:
    fn = functools.partial(gym.make, "pneumatic_gym:PneumaticServo-v0", duration=0.01)
    venv = gym.vector.AsyncVectorEnv([fn, fn], context="spawn")
    try:
        obs, _ = venv.reset(seed=0)
        assert obs.shape == (2, 10)
        for _ in range(10):
            _, _, term, trunc, _ = venv.step(np.zeros((2, 1), np.float32))
        assert term.all() and not trunc.any()
    finally:
        venv.close()


# ---- Stable-Baselines3
@requires_sb3
def test_sb3_adapter_resets_finished_envs_at_once() -> None:
    from pneumatic_gym.sb3 import SB3VecEnv

    vec = SB3VecEnv(2, duration=0.01)  # 10 steps per trial
    vec.seed(4)
    obs = vec.reset()
    assert obs.shape == (2, 10)
    for k in range(10):
        vec.step_async(np.zeros((2, 1), np.float32))
        obs, _rew, done, infos = vec.step_wait()
        assert done.all() == (k == 9)
    assert not infos[0]["TimeLimit.truncated"] and "terminal_observation" in infos[0]
    assert obs[0, 8] == 0.0  # phase of the new trial: the env was reset in the same step
    assert infos[0]["terminal_observation"][8] == 1.0


@requires_sb3
def test_sb3_through_gym_make_and_through_the_adapter_sees_the_same_transitions() -> None:
    """One PPO rollout across a trial end: observations, rewards (incl. any bootstrap SB3 adds
    at a truncation), episode starts and returns agree bitwise."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv

    from pneumatic_gym.sb3 import SB3VecEnv

    envs = {
        "make": DummyVecEnv([lambda: gym.make("PneumaticServo-v0", **SHORT)]),
        "adapter": SB3VecEnv(1, **SHORT),
    }
    buffers = {}
    for name, env in envs.items():
        model = PPO("MlpPolicy", env, n_steps=80, batch_size=80, n_epochs=1, seed=0, device="cpu")
        model.learn(80)
        buffers[name] = model.rollout_buffer
    a, b = buffers["make"], buffers["adapter"]
    assert a.episode_starts[:, 0].tolist() == b.episode_starts[:, 0].tolist()
    assert a.episode_starts[50, 0] == 1.0  # the second trial starts inside the rollout
    for field in ("observations", "actions", "rewards", "returns"):
        np.testing.assert_array_equal(getattr(a, field), getattr(b, field), err_msg=field)


# ---- rl_zoo3
@requires_zoo
def test_rl_zoo3_trains_with_the_shipped_hyperparameters(tmp_path: Path) -> None:
    import yaml

    from agents.rl.ppo import PPO_DEFAULTS
    from agents.rl.zoo import zoo_entry

    cmd = [
        sys.executable,
        "-m",
        "rl_zoo3.train",
        "--algo",
        "ppo",
        "--env",
        "PneumaticServo-v0",
        "--gym-packages",
        "pneumatic_gym",
        "-conf",
        "agents.rl.zoo",
        "-n",
        "4096",
        "--env-kwargs",
        "duration:0.5",
        "sensor:dict(noise_std=0.0)",
        "--eval-freq",
        "-1",
        "--seed",
        "0",
        "-f",
        str(tmp_path),
    ]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=300, check=False)
    assert out.returncode == 0, out.stderr[-2000:]
    assert re.search(r"total_timesteps\s*\|\s*4096", out.stdout)
    run = tmp_path / "ppo" / "PneumaticServo-v0_1"
    assert (run / "PneumaticServo-v0.zip").is_file()
    # rl_zoo3 writes an OrderedDict with a Python tag: our own file in tmp_path
    saved = dict(yaml.unsafe_load((run / "PneumaticServo-v0" / "config.yml").read_text()))
    args = dict(yaml.unsafe_load((run / "PneumaticServo-v0" / "args.yml").read_text()))
    entry = zoo_entry()
    for key in ("learning_rate", "n_steps", "batch_size", "gamma", "gae_lambda", "clip_range"):
        assert saved[key] == entry[key], key
    assert saved["n_envs"] == entry["n_envs"] == 8  # the search's in-phase layout
    assert saved["normalize"] == {**zoo_entry()["normalize"], "gamma": PPO_DEFAULTS["gamma"]}
    assert args["env_kwargs"] == {"duration": 0.5, "sensor": {"noise_std": 0.0}}
