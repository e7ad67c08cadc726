"""The project's command-line entry points and scripts, run as a user would (small budgets)."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from agents.cli import main

ROOT = Path(__file__).resolve().parents[1]


def test_demo_prints_per_trial_rms(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["demo", "--trials", "2"]) == 0
    lines = [ln for ln in capsys.readouterr().out.splitlines() if ln.strip()[:1].isdigit()]
    assert len(lines) == 2
    rms = [float(ln.split()[1]) for ln in lines]
    assert all(0.05 < r < 20.0 for r in rms)  # mm: a working loop, not a diverged one


def test_demo_rejects_bad_trials() -> None:
    with pytest.raises(SystemExit):
        main(["demo", "--trials", "0"])


@pytest.mark.slow
def test_speed_benchmark_smoke(tmp_path: Path) -> None:
    out = tmp_path / "speed.json"
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "benchmarks.speed",
            "--scale",
            "0.01",
            "--repeats",
            "1",
            "--out",
            str(out),
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    res = json.loads(out.read_text())
    assert res["single"]["pneumatic_make"] > 0 and res["single"]["pendulum_make"] > 0
    assert set(res["vector"]) == {"1", "16", "256", "1024"}
    assert len(res["threads"]) == 4 and all(v["serial"] > 0 for v in res["threads"].values())
    assert "targets" in res and "| N " in proc.stdout


def test_ruff_clean() -> None:
    ruff = shutil.which("ruff") or shutil.which("ruff", path=str(Path(sys.executable).parent))
    if ruff is None:
        pytest.skip("ruff is not installed (it is in the test extra)")
    proc = subprocess.run(
        [ruff, "check", "."], cwd=ROOT, capture_output=True, text=True, check=False
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_paper_figures_smoke(tmp_path: Path) -> None:
    from benchmarks.paper_figures import main as figures

    res = figures(
        [
            "--out",
            str(tmp_path),
            "--generations",
            "1",
            "--population",
            "4",
            "--k-trials",
            "2",
            "--trials",
            "8",
            "--duration",
            "1.024",
            "--level",
            "6",
        ]
    )
    for name in (
        "ga_history",
        "fig6_membership",
        "fig7_learning_curves",
        "fig8_response",
        "fig9_efforts",
    ):
        assert (tmp_path / f"{name}.png").stat().st_size > 5000
    saved = json.loads((tmp_path / "paper_figures.json").read_text())
    assert len(saved["rms_true_m"]["ga_best"]) == 6 and len(saved["rms_true_m"]["ga_best"][0]) == 8
    assert saved["ga"]["fitness_m"] == res["ga"]["fitness_m"] > 0
    assert "alpha1_converged_by_trial6" in saved["claims_ga_best"]


@pytest.mark.slow
def test_robustness_smoke(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import benchmarks.robustness as rob
    from pneumatic_gym import SensorParams, TrialConfig

    monkeypatch.setattr(
        rob,
        "VARIANTS",
        {"nominal": TrialConfig(), "noisy": TrialConfig(sensor=SensorParams(noise_std=30e-6))},
    )
    args = ["--out", str(tmp_path), "--trials", "2", "--ga-generations", "0"]
    res = rob.main([*args, "--ga-population", "4", "--no-residual"])
    assert set(res["rms_true_m"]) == {
        "zn-pid",
        "grid-pid",
        "p-ilc",
        "q-ilc",
        "wilc-paper",
        "wilc-ga",
        "force-pd",
        "q-ilc-force",
        "wilc-tf",
    }
    assert all(len(v["noisy"]) == 2 for v in res["rms_true_m"].values())
    assert "| wilc-ga |" in (tmp_path / "robustness.md").read_text()
    assert (tmp_path / "robustness.png").stat().st_size > 5000


def test_package_direction() -> None:
    """``pneumatic_gym`` loads nothing of ``agents`` or ``benchmarks``; no library module
    imports ``benchmarks`` (scripts and committed results, not an installed package)."""
    import ast

    code = (
        "import sys, gymnasium as gym, pneumatic_gym\n"
        "env = gym.make('PneumaticServo-v0'); env.reset(seed=0)\n"
        "env.step(env.action_space.sample())\n"
        "print(sorted(m for m in sys.modules if m.split('.')[0] in ('agents', 'benchmarks')))\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=False
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "[]"
    forbidden = {"pneumatic_gym": ("agents", "benchmarks"), "agents": ("benchmarks",)}
    for package, banned in forbidden.items():
        for path in (ROOT / package).rglob("*.py"):
            for node in ast.walk(ast.parse(path.read_text())):
                names = (
                    [a.name for a in node.names]
                    if isinstance(node, ast.Import)
                    else [node.module or ""]
                    if isinstance(node, ast.ImportFrom)
                    else []
                )
                for name in names:
                    assert name.split(".")[0] not in banned, f"{path.name} imports {name}"


def test_generalization_marks_test_tasks_inside_or_outside_the_dev_ranges() -> None:
    from benchmarks.generalization import descriptors, outside
    from pneumatic_gym import tasks

    train = [descriptors(tasks.get(n).config) for n in tasks.names("dev")]
    why = {n: outside(descriptors(tasks.get(n).config), train) for n in tasks.names("test")}
    assert why["freq-1hz"] == [] and why["mismatch-friction"] == []  # 1 Hz in 0.25–2; 51 N in 34–60
    assert why["shape-trapezoid"] == ["reference trapezoid"]
    assert why["payload-1kg"] == ["mass_kg 1 (dev 2–6)"]
    assert why["nonrep-pulses"] == ["disturbance pulses"]  # drift is in dev, pulses are not
    assert all(outside(d, train) == [] for d in train)  # every dev task lies inside


def test_reproduce_compares_rows_bit_for_bit_as_prefixes() -> None:
    from benchmarks.reproduce import compare

    def row(method: str, rms: list[float], steps: int = 10) -> dict:
        return {"task": "default", "method": method, "seed": 0, "rms_per_trial_m": rms,
                "tuning_steps": steps}  # fmt: skip

    committed = {"runs": [row("a", [3.0, 2.0, 1.0]), row("b", [3.0, 2.0, 1.0])]}
    new = {"runs": [row("a", [3.0, 2.0]), row("b", [3.0, 2.0 + 1e-12]), row("c", [1.0])]}
    out = {r["key"][1]: r for r in compare(new, committed)}
    assert out["a"]["equal"] and out["a"]["trials"] == 2
    assert not out["b"]["equal"] and 0 < out["b"]["max_rel"] < 1e-11
    assert not out["c"]["found"]
    moved = compare({"runs": [row("a", [3.0, 2.0], steps=11)]}, committed)
    assert not moved[0]["equal"]  # the same curve with another budget is not the same row


def test_estimator_check_refuses_a_bad_setting_before_any_run(
    capsys: pytest.CaptureFixture[str],
) -> None:
    """``benchmarks.estimator --observer-…`` names the option it refuses, with argparse's
    exit status, and an option of another loop is not one of its options at all."""
    from benchmarks.estimator import main as estimator

    with pytest.raises(SystemExit) as exc:
        estimator(["--observer-wn", "-3"])
    assert exc.value.code == 2
    assert "--observer-wn" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        estimator(["--force-wn", "80"])
    assert exc.value.code == 2


def test_rl_throughput_refuses_a_budget_below_one_rollout(
    capsys: pytest.CaptureFixture[str],
) -> None:
    from benchmarks.rl_throughput import main as throughput

    with pytest.raises(SystemExit) as exc:
        throughput(["--steps", "100"])
    assert exc.value.code == 2
    assert "--steps must be ≥ 2048" in capsys.readouterr().err


def test_rl_throughput_refuses_an_unknown_case(capsys: pytest.CaptureFixture[str]) -> None:
    from benchmarks.rl_throughput import main as throughput

    with pytest.raises(SystemExit) as exc:
        throughput(["--cases", "sb3-pendulum,sb3-cartpole"])
    assert exc.value.code == 2
    assert "--cases: unknown ['sb3-cartpole']" in capsys.readouterr().err


def test_rl_throughput_refuses_a_foreign_baseline_tree_and_an_existing_out_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from benchmarks.rl_throughput import main as throughput

    with pytest.raises(SystemExit) as exc:
        throughput(["--baseline-src", str(tmp_path)])
    assert exc.value.code == 2
    assert "holds no agents/rl/ppo.py" in capsys.readouterr().err
    kept = tmp_path / "done.json"
    kept.write_text("{}")
    with pytest.raises(SystemExit) as exc:
        throughput(["--out", str(kept)])
    assert exc.value.code == 2
    assert "exists" in capsys.readouterr().err
    assert kept.read_text() == "{}"


@pytest.mark.parametrize(
    ("args", "why"),
    [
        (["--loops", "fuzzy-pd"], "--loops: 'fuzzy-pd' is not one of"),
        (["--tasks", "nonrep-drift"], "'nonrep-drift' is not a repeatable task of --split all"),
        (["--split", "dev", "--tasks", "freq-1hz"], "is not a repeatable task of --split dev"),
        (["--spacings", "5"], "--spacings: each one of 10, 20"),
        (["--spacings", "ten"], "--spacings: not integers"),
    ],
)
def test_oracle_suite_refuses_bad_input_before_any_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], args: list[str], why: str
) -> None:
    from benchmarks.oracle_suite import main as oracle_suite

    with pytest.raises(SystemExit) as exc:
        oracle_suite(["--out", str(tmp_path / "o"), *args])
    assert exc.value.code == 2
    assert why in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_oracle_suite_lists_every_repeatable_task_of_a_split() -> None:
    from benchmarks.oracle_suite import repeatable_tasks
    from pneumatic_gym import tasks as suite

    dev, test = repeatable_tasks("dev"), repeatable_tasks("test")
    assert set(dev) | set(test) == set(repeatable_tasks("all"))
    assert all(suite.get(t).split == "dev" for t in dev)
    assert all(suite.get(t).split == "test" for t in test)
    # a task that changes from trial to trial has no single oracle
    assert not {t for t in suite.TASKS if t.startswith("nonrep-")} & set(dev + test)
    assert "default" in dev and "noise-free" in dev and "mismatch-friction" in test


def test_rl_throughput_scrub_drops_the_machines_folders() -> None:
    from benchmarks.rl_throughput import scrub

    text = (
        f"  1 0.1 {Path.cwd()}/agents/rl/io.py:131(record)\n"
        "  2 0.2 /opt/x/lib/python3.11/site-packages/torch/nn/modules/module.py:1(train)\n"
        "  3 0.3 /usr/lib/python3.11/functools.py:35(update_wrapper)\n"
        "  4 0.4 {built-in method torch.tanh}\n"
    )
    out = scrub(text)
    assert "agents/rl/io.py:131(record)" in out and str(Path.cwd()) not in out
    assert " torch/nn/modules/module.py:1(train)" in out and "/opt" not in out
    assert " functools.py:35(update_wrapper)" in out and "/usr" not in out
    assert "{built-in method torch.tanh}" in out


def test_ppo_layout_refuses_bad_layouts_and_a_folder_of_other_epochs(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from benchmarks.ppo_layout import main as layout
    from benchmarks.ppo_layout import parse_layout

    assert parse_layout("128x128s") == (128, 128, True)
    assert parse_layout("8x256") == (8, 256, False)
    with pytest.raises(SystemExit) as exc:
        layout(["--layouts", "8x25x", "--out", str(tmp_path)])
    assert exc.value.code == 2
    assert "--layouts: layout '8x25x' is not ENVSxROLLOUT[s]" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        layout(["--layouts", "0x256", "--out", str(tmp_path)])
    with pytest.raises(SystemExit):
        layout(["--ppo-epochs", "0", "--out", str(tmp_path)])
    assert "--ppo-epochs: PPOConfig.ppo_epochs" in capsys.readouterr().err
    (tmp_path / "8x256_seed0.json").write_text(json.dumps({"epochs": 5}))
    with pytest.raises(SystemExit):
        layout(["--ppo-epochs", "3", "--out", str(tmp_path)])
    assert "with 5 epochs, not 3" in capsys.readouterr().err


def test_valve_safe_ppo_search_records_the_command_and_refuses_a_mixed_resume(
    tmp_path: Path,
) -> None:
    pytest.importorskip("stable_baselines3")
    pytest.importorskip("optuna")
    from benchmarks import ppo_search

    out = tmp_path / "s"
    args = ["--trials", "2", "--steps", "2048", "--eval-trials", "1", "--workers", "1"]
    assert ppo_search.main([*args, "--max-u-high", "0.05", "--out", str(out)]) == 0
    d = json.loads((out / "search.json").read_text())
    assert d["max_u_high"] == 0.05 and len(d["trials"]) == 2
    for t in d["trials"]:
        assert t["u_high"] > 0 and {"rl_residual_scale", "rl_action_tau"} <= set(t["params"])
    feasible = [t for t in d["trials"] if t["state"] == "COMPLETE" and t["u_high"] <= 0.05]
    if feasible:
        assert d["best"]["value_m"] == min(t["value_m"] for t in feasible)
    else:
        assert d["best"] is None and "chosen" not in d
    import optuna
    from optuna.storages import JournalStorage
    from optuna.storages.journal import JournalFileBackend

    storage = JournalStorage(JournalFileBackend(str(out / "study.log")))
    study = optuna.load_study(study_name="ppo", storage=storage)
    for t in study.trials:  # the sampler's constraint: u_high - 0.05 <= 0
        assert t.constraints["u_high"] == pytest.approx(t.user_attrs["u_high"] - 0.05)
    with pytest.raises(SystemExit):  # the journal holds a search of another limit
        ppo_search.main([*args, "--max-u-high", "0.1", "--out", str(out)])
    with pytest.raises(SystemExit):
        ppo_search.main([*args, "--max-u-high", "0", "--out", str(tmp_path / "t")])
    held = ppo_search._lock(out)  # a search running in the folder: a second one is refused
    with pytest.raises(SystemExit):
        ppo_search.main([*args, "--max-u-high", "0.05", "--out", str(out)])
    held.close()
