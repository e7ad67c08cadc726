"""The benchmark CLI on a tiny budget, settings that travel to the law, input checks, PPO."""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from conftest import requires_sb3

import pneumatic_gym  # noqa: F401
from agents import methods
from agents.cli import main
from agents.cli.bench import parse_bench
from agents.core.agent import run_trials
from agents.ilc.wavelet import lowpass
from pneumatic_gym import TrialConfig

TINY = ["--trials", "2", "--duration", "0.512", "--no-progress"]
PPO_TINY = ["--ppo-steps", "2048", "--ppo-envs", "2"]


@requires_sb3
def test_bench_cli_tiny_run(tmp_path: Path) -> None:
    argv = ["bench", "--methods", "zn-pid,wilc-paper,ppo", "--level", "5", *PPO_TINY, *TINY]
    rc = main([*argv, "--out", str(tmp_path), "--name", "tiny"])
    assert rc == 0
    run = tmp_path / "tiny"
    res = json.loads((run / "results.json").read_text())
    assert res["complete"] and len(res["runs"]) == 3
    assert res["meta"]["versions"]["gymnasium"] == gym.__version__
    assert res["meta"]["configs"]["wilc-paper"]["level"] == 5
    assert res["meta"]["tasks"]["default"]["config"]["duration"] == 0.512
    for row in res["runs"]:
        assert len(row["rms_per_trial_m"]) == 2 and row["final_rms_m"] > 0
        assert row["total_steps"] >= row["eval_steps"] == 2 * 512
    ppo = next(r for r in res["runs"] if r["method"] == "ppo")
    assert ppo["tuning_steps"] >= 2048 and len(ppo["info"]["curve"]) >= 2
    assert ppo["config"]["ppo_steps"] == 2048
    md = (run / "results.md").read_text()
    assert "| wilc-paper |" in md and "status: complete" in md
    # the headline answers the project's question with the rows that ran: best WILC vs best RL
    assert "**WILC vs RL:**" in md and "`wilc-paper`" in md and "`ppo`" in md
    rows = [ln for ln in md.splitlines() if ln.startswith(("| zn-pid", "| wilc-paper"))]
    assert len(rows) == 2 and not any(" ± " in ln for ln in rows)  # one seed: no spread
    for name in ("learning_curves", "tracking_ppo", "tracking_wilc-paper"):
        assert (run / f"{name}.png").stat().st_size > 3000
    assert (run / "ppo_seed0.zip").is_file() and (run / "trial_wilc-paper.npz").is_file()
    (run / "learning_curves.png").unlink()
    assert main(["report", str(run)]) == 0  # plots again from the folder, no env steps
    assert (run / "learning_curves.png").stat().st_size > 3000


def test_cli_alpha_and_level_reach_the_learning_law() -> None:
    """``--alpha 0.6 --level 7`` from the command line: the learned profile's increment between
    trials is α·W*(u^f) of the previous trial with W* at level 7 (the law, measured on a run)."""
    _, tasks, configs, _ = parse_bench(
        ["--methods", "wilc-paper", "--alpha", "0.6", "--level", "7", "--duration", "1.024"]
    )
    task = tasks["default"].config
    built = methods.get("wilc-paper").build(task, configs["wilc-paper"])
    env = gym.make("PneumaticServo-v0", config=task)
    r1, r2, r3 = run_trials(env, built.agent, 3, seed=5).records
    for before, after in ((r1, r2), (r2, r3)):
        step = 0.6 * lowpass(before.efforts["u_f"], level=7, mode="slope-reflect")
        expected = np.clip(before.efforts["u_l"] + step, -1.0, 1.0)
        np.testing.assert_allclose(after.efforts["u_l"], expected, rtol=0, atol=1e-15)
    assert np.abs(r2.efforts["u_l"]).max() > 0.01  # it did learn something
    # the same run at α = 1 differs: the option is not ignored
    base = parse_bench(["--methods", "wilc-paper", "--level", "7", "--duration", "1.024"]).configs
    other = methods.get("wilc-paper").build(task, base["wilc-paper"]).agent
    r2b = run_trials(env, other, 2, seed=5).records[1]
    assert not np.allclose(r2b.efforts["u_l"], r2.efforts["u_l"])


def test_shared_and_scoped_options() -> None:
    cfg = parse_bench(
        ["--methods", "wilc-paper,wilc-ga", "--alpha", "0.6", "--wilc-ga.alpha", "0.5"]
    ).configs
    assert cfg["wilc-paper"].alpha == 0.6 and cfg["wilc-ga"].alpha == 0.5
    cfg = parse_bench(
        ["--methods", "q-ilc,p-ilc", "--ilc-gammas", "5,10", "--zn-gains", "8"]
    ).configs
    assert cfg["q-ilc"].ilc_gammas == (5.0, 10.0) == cfg["p-ilc"].ilc_gammas
    assert cfg["q-ilc"].zn_gains == 8


@pytest.mark.parametrize(
    "args, match",
    [
        (["--methods", "wilc,ddpg-x"], "unknown method"),
        (["--ppo-steps", "0"], "ppo_steps"),
        (["--seeds", "-1"], "positive integer"),
        (["--target-mm", "nan"], "positive number"),
        (["--trials", "1"], "trials"),
        (["--methods", "zn-pid", "--alpha", "0.6"], "--alpha applies to wilc, wilc-paper, wilc-ga"),
        (["--methods", "zn-pid", "--wilc-ga.level", "6"], "wilc-ga is not selected"),
        (["--methods", "wilc-paper", "--alpha", "2.5"], "alpha"),
        (["--methods", "wilc-paper", "--level", "30"], "too deep"),
        (["--methods", "q-ilc", "--ilc-cutoffs", "600"], "Nyquist"),
        (["--methods", "wilc-paper", "--mode", "mirror-ish"], "mode"),
        (["--methods", "zn-pid", "--duration", "1e9"], "GiB"),
        (["--methods", "zn-pid", "--dt", "0.01", "--substeps", "5"], "substeps"),
        (["--methods", "zn-pid", "--name", "a/b"], "plain folder name"),
        (["--methods", "zn-pid", "--resume", "nowhere"], "no results.json"),
    ],
)
def test_bench_rejects_bad_input_before_work(
    args: list[str], match: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit):
        main(["bench", "--out", str(tmp_path / "o"), *args])
    assert match in capsys.readouterr().err
    assert not (tmp_path / "o").exists()  # refused before any folder was made


def test_bench_rejects_unwritable_out(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    with pytest.raises(SystemExit):
        main(["bench", "--out", str(blocker / "sub")])
    assert "cannot be written" in capsys.readouterr().err


def test_interrupted_bench_keeps_finished_runs(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import agents.bench.runner as bench

    real = bench.bench_unit
    calls = []

    def flaky(unit):  # type: ignore[no-untyped-def]
        calls.append(unit.method)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(unit)

    monkeypatch.setattr(bench, "bench_unit", flaky)
    argv = ["bench", "--methods", "zn-pid,grid-pid", "--seeds", "2", *TINY]
    rc = main([*argv, "--out", str(tmp_path), "--name", "a"])
    assert rc == 130
    res = json.loads((tmp_path / "a" / "results.json").read_text())
    assert not res["complete"] and res["interrupted"] and "failed" not in res
    assert [r["method"] for r in res["runs"]] == ["zn-pid"]
    assert "INTERRUPTED" in (tmp_path / "a" / "results.md").read_text()
    monkeypatch.setattr(bench, "bench_unit", real)
    # a changed setting is refused, naming it; the same options continue the run
    with pytest.raises(SystemExit):
        main([*argv, "--trials", "3", "--resume", str(tmp_path / "a")])
    assert main([*argv, "--resume", str(tmp_path / "a")]) == 0
    resumed = json.loads((tmp_path / "a" / "results.json").read_text())
    assert resumed["complete"] and len(resumed["runs"]) == 4
    assert main([*argv, "--out", str(tmp_path), "--name", "b"]) == 0
    whole = json.loads((tmp_path / "b" / "results.json").read_text())
    key = [(r["method"], r["seed"], r["rms_per_trial_m"]) for r in whole["runs"]]
    assert [(r["method"], r["seed"], r["rms_per_trial_m"]) for r in resumed["runs"]] == key


def test_resume_refusal_names_what_differs(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["bench", "--methods", "zn-pid", *TINY]
    assert main([*argv, "--out", str(tmp_path), "--name", "r"]) == 0
    capsys.readouterr()
    for extra, says in (
        (["--trials", "3"], "trials: stored 2, now 3"),
        (["--zn-gains", "8"], "zn-pid configuration: differs in zn_gains"),
        (["--duration", "0.256"], "task default config: differs in duration"),
        (["--task", "noise-free"], "tasks: stored ['default'], now ['noise-free']"),
        (["--methods", "zn-pid,grid-pid"], "methods: stored"),
        (["--seed-start", "1"], "seed_start: stored 0, now 1"),
    ):
        with pytest.raises(SystemExit):
            main([*argv, *extra, "--resume", str(tmp_path / "r")])
        assert says in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main([*argv, "--out", str(tmp_path), "--name", "r"])  # never into a used folder
    assert "--resume" in capsys.readouterr().err


def test_a_later_seed_start_runs_the_same_seeds_as_a_longer_run(tmp_path: Path) -> None:
    """``--seed-start 1 --seeds 1`` is seed 1 of ``--seeds 2``, figure for figure; its report
    names the seeds it ran; a negative start is refused before any work."""
    argv = ["bench", "--methods", "zn-pid", *TINY, "--out", str(tmp_path)]
    assert main([*argv, "--seeds", "2", "--name", "both"]) == 0
    assert main([*argv, "--seed-start", "1", "--name", "later"]) == 0
    both = json.loads((tmp_path / "both" / "results.json").read_text())["runs"]
    later = json.loads((tmp_path / "later" / "results.json").read_text())
    assert [r["seed"] for r in later["runs"]] == [1]
    one = next(r for r in both if r["seed"] == 1)
    assert later["runs"][0]["rms_per_trial_m"] == one["rms_per_trial_m"]
    assert later["meta"]["settings"]["seed_start"] == 1
    assert "seeds 1..1;" in (tmp_path / "later" / "results.md").read_text()
    assert "seeds 0..1;" in (tmp_path / "both" / "results.md").read_text()
    with pytest.raises(SystemExit) as exc:
        main([*argv, "--seed-start", "-1", "--name", "bad"])
    assert exc.value.code == 2 and not (tmp_path / "bad").exists()


def test_every_run_gets_its_own_folder(tmp_path: Path) -> None:
    argv = ["bench", "--methods", "zn-pid", *TINY, "--out", str(tmp_path)]
    assert main(argv) == 0
    assert main(argv) == 0
    runs = sorted(p for p in tmp_path.iterdir() if p.is_dir())
    assert len(runs) == 2 and all((p / "results.json").is_file() for p in runs)


@requires_sb3
def test_ppo_agent_save_load_round_trip(tmp_path: Path) -> None:
    from agents.rl.ppo import PPOAgent, train_ppo

    res = train_ppo(TrialConfig(duration=0.256), total_steps=1024, n_envs=2, seed=0)
    assert len(res.curve) == 2  # evaluated at the start and the end: the interval is in trials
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
