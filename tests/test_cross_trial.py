"""The cross-trial learner (agents.rl.cross_trial): its window basis, its local features, its
training env's transitions and counting, and the trained law as an ILC agent on a loop."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import pneumatic_gym  # noqa: F401
from agents.core.agent import run_trials
from agents.core.rig import Rig
from agents.rl.configs import CrossTrialConfig
from pneumatic_gym.config import TrialConfig
from tests.conftest import requires_sb3

TASK = TrialConfig(duration=0.5)


@requires_sb3
def test_windows_average_and_interpolate_back() -> None:
    from agents.rl.cross_trial import WindowBasis

    b = WindowBasis(500, 1e-3, 0.05)
    assert b.m == 10 and b.edges[0] == 0 and b.edges[-1] == 500
    x = np.arange(1000.0).reshape(2, 500)
    np.testing.assert_allclose(b.means(x)[0], [24.5 + 50 * j for j in range(10)])
    # a linear profile is its own interpolation between the window centres
    np.testing.assert_allclose(b.expand(b.means(x))[:, 25:475], x[:, 25:475])
    np.testing.assert_allclose(b.expand(np.ones((1, 10))), 1.0)


@requires_sb3
def test_a_windows_features_are_its_neighbourhood_edge_padded_and_clipped() -> None:
    from agents.rl.cross_trial import local_features

    e = np.array([[1.0, 2.0, 3.0]])
    f = local_features([e, 100 * e], 1)
    assert f.shape == (3, 6)
    np.testing.assert_array_equal(f[0], [1, 1, 2, 10, 10, 10])  # 100, 200 clipped to 10
    np.testing.assert_array_equal(f[2, :3], [2, 3, 3])


def test_cross_trial_settings_are_validated() -> None:
    with pytest.raises(ValueError, match="ct_trials"):
        CrossTrialConfig(ct_trials=1)
    with pytest.raises(ValueError, match="ct_gain"):
        CrossTrialConfig(ct_gain=0.0)


@requires_sb3
def test_the_env_counts_every_trial_and_restarts_after_the_episode() -> None:
    from agents.controllers.pid import PID
    from agents.rl.cross_trial import CrossTrialVecEnv, LoopParts

    cfg = CrossTrialConfig(ct_trials=3, ct_plants=2)
    rig = Rig(TASK)
    loop = LoopParts(lambda b: PID(20.0, 0.0, 0.5), None, 1.0)
    env = CrossTrialVecEnv([rig], [loop], cfg, seed=0)
    assert env.num_envs == 2 * 10
    obs = env.reset()
    assert obs.shape == (20, 15) and rig.env_steps == 2 * TASK.n_steps
    g = env.groups[0]
    _, r, done, _ = env.step(np.zeros((20, 1)))
    assert not done.any() and r.shape == (20,) and np.all(r <= 0)
    np.testing.assert_array_equal(g.agent.u_l, 0.0)  # zero actions: no correction
    _, _, done, infos = env.step(np.ones((20, 1)))
    # the episode's third trial ended it: a time limit, with the terminal features; restarted
    assert done.all() and infos[0]["TimeLimit.truncated"]
    assert infos[0]["terminal_observation"].shape == (15,)
    np.testing.assert_array_equal(g.agent.u_l, 0.0)
    assert g.last_ratio is not None and g.last_ratio.shape == (2,)
    assert rig.env_steps == 4 * 2 * TASK.n_steps  # 3 trials and the next episode's first
    env.close()


@requires_sb3
def test_a_trained_law_runs_as_an_ilc_agent_and_its_gain_bounds_the_step(tmp_path: Path) -> None:
    from agents.controllers.pid import PID
    from agents.rl.cross_trial import CrossTrialAgent, LoopParts, train_cross_trial

    cfg = CrossTrialConfig(ct_trials=3, ct_episodes=2, ct_batch=64, ct_epochs=1)
    rig = Rig(TASK)
    loop = LoopParts(lambda b: PID(20.0, 0.0, 0.5), None, 1.0)
    res = train_cross_trial([rig], [loop], cfg, seed=0)
    assert res.env_steps == rig.env_steps == 2 * 3 * TASK.n_steps + TASK.n_steps
    assert len(res.curve) >= 1
    full = CrossTrialAgent(
        lambda f: np.ones(len(f)), cfg, PID(20.0, 0.0, 0.5), n_steps=TASK.n_steps,
        dt=TASK.dt,
    )  # fmt: skip
    env = gym.make("PneumaticServo-v0", config=TASK)
    run_trials(env, full, 2, seed=1, keep="none")
    # after trial 1 the profile moved by at most ct_gain x the trial-1 RMS of u^f per trial
    step = np.abs(full.u_l).max()
    assert 0 < step <= 2 * cfg.ct_gain * full._law.u_scale[0] + 1e-12
    agent = CrossTrialAgent(res.policy, cfg, PID(20.0, 0.0, 0.5), n_steps=TASK.n_steps, dt=TASK.dt)
    h = run_trials(env, agent, 3, seed=1, keep="none")
    assert np.all(np.isfinite(h.rms_true))
    # saved and loaded, the law acts the same
    res.model.save(str(tmp_path / "law.zip"))
    again = CrossTrialAgent.load(
        str(tmp_path / "law.zip"), cfg, PID(20.0, 0.0, 0.5), n_steps=TASK.n_steps, dt=TASK.dt
    )
    np.testing.assert_array_equal(
        run_trials(env, again, 3, seed=1, keep="none").rms_true, h.rms_true
    )
    with pytest.raises(ValueError, match="ct_neighbours = 1"):
        CrossTrialAgent.load(
            str(tmp_path / "law.zip"), CrossTrialConfig(ct_neighbours=1), PID(20.0, 0.0, 0.5),
            n_steps=TASK.n_steps, dt=TASK.dt,
        )  # fmt: skip


def test_the_benchmark_refuses_to_resume_a_seed_of_another_loop_setting(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import json

    from benchmarks import cross_trial

    # a seed kept from a run with the loop's defaults then (no valve-lag adaptation), written
    # before they were recorded: today's defaults adapt, and so does --force-adapt on
    kept = {"seed": 0, "split": "dev", "settings": CrossTrialConfig().to_dict()}
    (tmp_path / "seed0.json").write_text(json.dumps(kept))
    for flags in ([], ["--force-adapt", "on"]):
        with pytest.raises(SystemExit) as exc:
            cross_trial.main(["--split", "dev", "--seeds", "1", *flags, "--out", str(tmp_path)])
        assert exc.value.code == 2
        assert "seed0.json with other settings" in capsys.readouterr().err
    # the same loop settings, another split: refused too
    with pytest.raises(SystemExit):
        cross_trial.main(["--split", "test", "--seeds", "1", "--force-adapt", "off", "--out",
                          str(tmp_path)])  # fmt: skip
    assert "seed0.json with other settings or split" in capsys.readouterr().err


def test_a_kept_seeds_loop_settings_are_read_with_the_defaults_of_their_time() -> None:
    """A record without loop settings ran without the adaptation; one without the settings
    added later ran them at their values of the time; the adaptation's own settings count only
    with it on."""
    import json

    from benchmarks.cross_trial import UNRECORDED_LOOP, _loop_config_cls, same_loop

    cfg = _loop_config_cls()
    off = cfg(force_adapt=False).to_dict()
    assert same_loop(None, off)  # --force-adapt off: the loop of a seed written before
    assert not same_loop(None, cfg().to_dict())  # today's defaults adapt
    old_adapted = json.loads(json.dumps(cfg(**UNRECORDED_LOOP).to_dict()))
    for k in ("force_adapt_below", "force_adapt_rule", "force_hf_target"):
        old_adapted.pop(k)  # recorded before these settings existed
    old_adapted["force_adapt"] = True
    delay = cfg(force_adapt=True, force_adapt_rule="delay", force_adapt_below=1.0).to_dict()
    assert same_loop(old_adapted, delay)
    assert not same_loop(old_adapted, cfg().to_dict())  # the phase rule and a dead zone
    assert not same_loop(None, cfg(force_adapt=False, force_hf_target=0.045).to_dict())
