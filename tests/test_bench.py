"""The WILC-vs-PPO benchmark CLI on a tiny budget, its input checks, and the PPO wrapper."""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import pneumatic_gym  # noqa: F401
from pneumatic_gym.cli import main

pytest.importorskip("stable_baselines3")

TINY = [
    "--trials",
    "2",
    "--duration",
    "0.512",
    "--level",
    "5",
    "--no-progress",
    "--ppo-steps",
    "2048",
    "--ppo-envs",
    "2",
]


def test_bench_cli_tiny_run(tmp_path: Path) -> None:
    rc = main(["bench", "--methods", "zn-pid,wilc-paper,ppo", "--out", str(tmp_path), *TINY])
    assert rc == 0
    res = json.loads((tmp_path / "results.json").read_text())
    assert res["complete"] and len(res["runs"]) == 3
    assert res["meta"]["versions"]["gymnasium"] == gym.__version__
    for row in res["runs"]:
        assert len(row["rms_per_trial_m"]) == 2 and row["final_rms_m"] > 0
        assert row["total_steps"] >= row["eval_steps"] == 2 * 512
    ppo = next(r for r in res["runs"] if r["method"] == "ppo")
    assert ppo["tuning_steps"] >= 2048 and len(ppo["info"]["curve"]) >= 2
    assert "| wilc-paper |" in (tmp_path / "results.md").read_text()
    for name in ("rms_vs_trial", "rms_vs_steps", "tracking_ppo", "tracking_wilc-paper"):
        assert (tmp_path / f"{name}.png").stat().st_size > 3000


@pytest.mark.parametrize(
    "args, match",
    [
        (["--methods", "wilc,sac"], "unknown method"),
        (["--ppo-steps", "0"], "positive integer"),
        (["--seeds", "-1"], "positive integer"),
        (["--target-mm", "nan"], "positive number"),
        (["--trials", "1"], "trials"),
    ],
)
def test_bench_rejects_bad_input_before_work(
    args: list[str], match: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit):
        main(["bench", "--out", str(tmp_path / "o"), *args])
    assert match in capsys.readouterr().err
    assert not (tmp_path / "o" / "results.json").exists()


def test_bench_rejects_unwritable_out(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    with pytest.raises(SystemExit):
        main(["bench", "--out", str(blocker / "sub")])
    assert "cannot be written" in capsys.readouterr().err


def test_interrupted_bench_keeps_finished_runs(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import benchmarks.wilc_vs_ppo as bench

    real = bench.run_method
    calls = []

    def flaky(method, *a, **k):  # type: ignore[no-untyped-def]
        calls.append(method)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(method, *a, **k)

    monkeypatch.setattr(bench, "run_method", flaky)
    rc = bench.main(["--methods", "zn-pid,grid-pid", "--out", str(tmp_path), *TINY])
    assert rc == 130
    res = json.loads((tmp_path / "results.json").read_text())
    assert not res["complete"] and [r["method"] for r in res["runs"]] == ["zn-pid"]


def test_ppo_agent_save_load_round_trip(tmp_path: Path) -> None:
    from agents.base import run_trials
    from agents.rl import PPOAgent, train_ppo

    res = train_ppo({"duration": 0.256}, total_steps=1024, n_envs=2, seed=0)
    res.agent.save(tmp_path / "m")
    loaded = PPOAgent.load(tmp_path / "m")
    np.testing.assert_array_equal(loaded.obs_mean, res.agent.obs_mean)
    env = gym.make("PneumaticServo-v0", duration=0.256)
    a = run_trials(env, res.agent, 1, seed=3, keep="none").rms_true
    b = run_trials(env, loaded, 1, seed=3, keep="none").rms_true
    np.testing.assert_array_equal(a, b)
    with pytest.raises(FileNotFoundError):
        PPOAgent.load(tmp_path / "missing")
    np.savez(
        tmp_path / "m.norm.npz",
        mean=loaded.obs_mean,
        var=loaded.obs_var,
        clip_obs=10.0,
        epsilon=1e-8,
        version=99,
    )
    with pytest.raises(ValueError, match="version"):
        PPOAgent.load(tmp_path / "m")


def test_sb3_adapter_resets_finished_envs_at_once() -> None:
    from agents.rl import SB3VecEnv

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
