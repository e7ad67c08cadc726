"""The native vector env against N single envs, Gymnasium's own vectorizers, autoreset, input."""

from __future__ import annotations

import dataclasses

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import pneumatic_gym  # noqa: F401
from pneumatic_gym import (
    CylinderParams,
    DisturbanceParams,
    PlantParams,
    PneumaticServoEnv,
    PneumaticServoVectorEnv,
)

KW = {
    "duration": 0.25,
    "disturbance": DisturbanceParams(pulse_rate=8.0, drift_force=20.0),
    "init_error_std": 5e-4,
    "randomize": {"cylinder.mass": (1.5, 3.0), "gas.P_s": (6.0e5, 7.0e5)},
}


def test_make_vec_vector_entry_point() -> None:
    venv = gym.make_vec("PneumaticServo-v0", num_envs=64, vectorization_mode="vector_entry_point")
    assert isinstance(venv.unwrapped, PneumaticServoVectorEnv)
    assert venv.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    obs, info = venv.reset(seed=0)
    assert obs.shape == (64, 10) and obs.dtype == np.float32
    assert venv.observation_space.contains(obs)
    obs, rew, term, trunc, info = venv.step(venv.action_space.sample())
    assert rew.shape == (64,) and term.shape == (64,) and trunc.shape == (64,)
    assert info["y_true"].shape == (64,) and info["_y_true"].all()
    venv.close()


@pytest.mark.parametrize(
    "num_envs, threads", [(1, 1), (5, 1), (40, 1), (40, 2)]
)  # threads = 2: the threaded kernel
def test_sub_envs_are_bitwise_single_envs(num_envs: int, threads: int) -> None:
    """Sub-env i == a single env seeded 7 + i, step by step, across an autoreset."""
    venv = PneumaticServoVectorEnv(num_envs, num_threads=threads, **KW)
    singles = [PneumaticServoEnv(**KW) for _ in range(num_envs)]
    n = venv.n_steps
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1.2, 1.2, (2 * n + 1, num_envs, 1)).astype(np.float32)
    vobs, _ = venv.reset(seed=7)
    for i, env in enumerate(singles):
        obs, _ = env.reset(seed=7 + i)
        np.testing.assert_array_equal(vobs[i], obs)
    for t in range(2 * n + 1):
        vobs, vrew, vterm, vtrunc, vinfo = venv.step(actions[t])
        for i, env in enumerate(singles):
            if t == n:  # NEXT_STEP autoreset: this step resets, the action is ignored
                obs, _ = env.reset()
                rew, term, info = 0.0, False, None
                assert vinfo["k"][i] == 0
            else:
                obs, rew, term, _, info = env.step(actions[t, i])
                assert vinfo["y_true"][i] == info["y_true"]
                assert vinfo["p_a"][i] == info["p_a"]
                if term:
                    assert vinfo["_rms_true"][i]
                    assert vinfo["rms_true"][i] == info["rms_true"]
            np.testing.assert_array_equal(vobs[i], obs)
            assert vrew[i] == rew
            assert vterm[i] == term and not vtrunc[i]
            assert env.params == venv.params[i]


def test_seed_list_and_own_parameters_per_sub_env() -> None:
    heavy = PlantParams(cylinder=CylinderParams(mass=5.0))
    venv = PneumaticServoVectorEnv(2, params=[PlantParams(), heavy], duration=0.2)
    venv.reset(seed=[3, 3])
    for _ in range(100):
        _obs, *_ = venv.step(np.full((2, 1), 0.6, np.float32))
    assert venv.params[1].cylinder.mass == 5.0
    assert venv.states[0, 0] > venv.states[1, 0]  # the heavier piston lags behind


def test_reset_mask_resets_only_those() -> None:
    venv = PneumaticServoVectorEnv(3, duration=0.2)
    venv.reset(seed=0)
    for _ in range(10):
        venv.step(np.full((3, 1), 0.5, np.float32))
    before = venv.states
    venv.reset(options={"reset_mask": np.array([False, True, False])})
    after = venv.states
    np.testing.assert_array_equal(before[[0, 2]], after[[0, 2]])
    assert after[1, 0] == venv.reference[0]


@pytest.mark.parametrize("mode", ["sync", "async"])
def test_gymnasium_vectorizers(mode: str) -> None:
    venv = gym.make_vec("PneumaticServo-v0", num_envs=2, vectorization_mode=mode, duration=0.05)
    native = PneumaticServoVectorEnv(2, duration=0.05)
    obs, _ = venv.reset(seed=11)
    nobs, _ = native.reset(seed=11)
    np.testing.assert_array_equal(obs, nobs)
    for _ in range(60):  # through one autoreset (50 steps per trial)
        a = np.full((2, 1), 0.3, np.float32)
        obs, rew, term, trunc, _ = venv.step(a)
        nobs, nrew, nterm, ntrunc, _ = native.step(a)
        np.testing.assert_array_equal(obs, nobs)
        np.testing.assert_array_equal(rew, nrew)
        np.testing.assert_array_equal(term, nterm)
        np.testing.assert_array_equal(trunc, ntrunc)
    venv.close()


def test_reference_option_applies_to_all() -> None:
    venv = PneumaticServoVectorEnv(2, duration=0.2)
    venv.reset(seed=0, options={"reference": "s_curve", "duration": 0.5})
    assert venv.n_steps == 500
    with pytest.raises(ValueError, match="reset_mask"):
        venv.reset(options={"reference": "sine", "reset_mask": np.array([True, False])})


@pytest.mark.parametrize(
    "actions, match",
    [
        (np.zeros((3, 1)), "shape"),
        (np.full((2, 1), np.nan), "finite"),
        ("x", "real"),
    ],
)
def test_bad_vector_actions(actions: object, match: str) -> None:
    venv = PneumaticServoVectorEnv(2, duration=0.1)
    venv.reset(seed=0)
    with pytest.raises(ValueError, match=match):
        venv.step(actions)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"num_envs": 0}, "num_envs"),
        ({"num_envs": 2, "params": [PlantParams()]}, "params"),
        (
            {
                "num_envs": 2,
                "params": [
                    PlantParams(),
                    PlantParams(cylinder=dataclasses.replace(CylinderParams(), stroke=0.3)),
                ],
            },
            "stroke",
        ),
        ({"num_envs": 2, "render_mode": "rgb_array"}, "render"),
    ],
)
def test_bad_vector_kwargs(kwargs: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        PneumaticServoVectorEnv(**kwargs)


def test_rejected_action_does_not_consume_an_autoreset() -> None:
    kw = {"duration": 0.01, "disturbance": DisturbanceParams(pulse_rate=50.0)}
    venv, ref = PneumaticServoVectorEnv(1, **kw), PneumaticServoVectorEnv(1, **kw)
    venv.reset(seed=2)
    ref.reset(seed=2)
    a = np.zeros((1, 1), np.float32)
    for _ in range(10):  # to the end of the trial: the next step autoresets
        venv.step(a)
        ref.step(a)
    with pytest.raises(ValueError, match="finite"):
        venv.step(np.full((1, 1), np.nan))
    np.testing.assert_array_equal(venv.step(a)[0], ref.step(a)[0])


def test_a_serial_vector_env_does_not_start_numba_threads() -> None:
    """Threads are opt-in all the way down: a serial vector env never links the threaded
    physics loop, whose numba thread pool (OpenMP), next to torch's, slowed a second process
    on the same cores about 100-fold. Run in a fresh interpreter: the pool is per process."""
    import subprocess
    import sys

    code = (
        "import numpy as np, numba.np.ufunc.parallel as p\n"
        "from pneumatic_gym import PneumaticServoVectorEnv\n"
        "v = PneumaticServoVectorEnv(2); v.reset(seed=0); v.step(np.zeros((2, 1)))\n"
        "serial = p._is_initialized\n"
        "w = PneumaticServoVectorEnv(2, num_threads=2); w.reset(seed=0); w.step(np.zeros((2, 1)))\n"
        "print(serial, p._is_initialized)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "True"]
