"""Faults as a run meets them: SIGKILL at several points (the OOM killer, a scheduler's hard
stop), then ``--resume``; the final results equal an uninterrupted run's bit for bit and no
process of the killed run is left. Linux only (``/proc``)."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import alive, descendants

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")

#: a small multi-unit run: 6 units of about a second each
RUN = ["--methods", "zn-pid,grid-pid", "--seeds", "3", "--trials", "2", "--duration", "0.512"]
RUN += ["--grid-kp", "20,40", "--grid-ki", "1000", "--grid-kd", "1.5", "--no-progress"]
#: fields that differ between two runs of the same work (timings)
TIMINGS = ("wall_s", "train_wall_s", "train_steps_per_s", "search_wall_s")


def _bench(args: list[str]) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, "-m", "agents.cli", "bench", *args],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )


def _rows(folder: Path) -> list[dict]:
    res = json.loads((folder / "results.json").read_text())
    assert res["complete"], res.get("failed")
    rows = []
    for r in res["runs"]:
        r = {k: v for k, v in r.items() if k not in TIMINGS}
        r["info"] = {k: v for k, v in r["info"].items() if k not in TIMINGS}
        rows.append(r)
    return rows


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory: pytest.TempPathFactory) -> list[dict]:
    out = tmp_path_factory.mktemp("clean")
    proc = _bench([*RUN, "--out", str(out), "--name", "r"])
    proc.communicate(timeout=300)
    assert proc.returncode == 0
    return _rows(out / "r")


@pytest.mark.slow
@pytest.mark.parametrize(
    ("workers", "after"),
    [(1, 1), (2, 0), (2, 2)],
    ids=["in-process, after 1 unit", "pool, in the first units", "pool, after 2"],
)  # fmt: skip
def test_sigkill_then_resume_equals_an_uninterrupted_run(
    workers: int, after: int, uninterrupted: list[dict], tmp_path: Path
) -> None:
    args = [*RUN, "--workers", str(workers), "--out", str(tmp_path), "--name", "r"]
    proc = _bench(args)
    assert proc.stdout is not None
    seen, t0 = 0, time.monotonic()
    while seen < after or (after == 0 and time.monotonic() - t0 < 1.5):
        line = proc.stdout.readline()
        assert line or proc.poll() is None, "the run ended before the kill point"
        seen += line.startswith("[seed")
        if after == 0 and line.startswith("run folder"):
            time.sleep(1.5)  # inside the first units
            break
    family = descendants(proc.pid)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=60)
    deadline = time.monotonic() + 10.0
    while time.monotonic() < deadline and any(alive(p) for p in family):
        time.sleep(0.2)
    left = [p for p in family if alive(p)]
    for p in left:  # do not leave them to the next test
        os.kill(p, signal.SIGKILL)
    assert not left, f"processes of the killed run left running: {left}"
    stored = json.loads((tmp_path / "r" / "results.json").read_text())
    assert not stored["complete"] and len(stored["runs"]) >= (after if workers == 1 else 0)
    resumed = _bench([*RUN, "--workers", str(workers), "--resume", str(tmp_path / "r")])
    out, _ = resumed.communicate(timeout=300)
    assert resumed.returncode == 0, out[-2000:]
    assert _rows(tmp_path / "r") == uninterrupted


@pytest.mark.slow
def test_a_killed_ray_run_leaves_no_ray_process(tmp_path: Path) -> None:
    pytest.importorskip("ray")
    proc = _bench([*RUN, "--backend", "ray", "--workers", "2", "--out", str(tmp_path)])
    assert proc.stdout is not None
    t0 = time.monotonic()
    while time.monotonic() - t0 < 180:
        line = proc.stdout.readline()
        if line.startswith("[seed") or (not line and proc.poll() is not None):
            break
    family = descendants(proc.pid)
    assert len(family) > 2, "the local Ray instance should be running"
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=60)
    deadline = time.monotonic() + 20.0
    while time.monotonic() < deadline and any(alive(p) for p in family):
        time.sleep(0.3)
    left = [p for p in family if alive(p)]
    for p in left:
        os.kill(p, signal.SIGKILL)
    assert not left, f"Ray processes of the killed run left running: {left}"


# ---- corrupt files: a clear error naming the file, before any work, nothing overwritten ----
@pytest.fixture(scope="module")
def small_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    from agents.cli import main

    out = tmp_path_factory.mktemp("small")
    assert (
        main(["bench", *RUN[:2], "--seeds", "2", *RUN[6:], "--out", str(out), "--name", "r"]) == 0
    )
    return out / "r"


def _copy(folder: Path, tmp_path: Path) -> Path:
    import shutil

    dst = tmp_path / "r"
    shutil.copytree(folder, dst)
    return dst


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir()) if p.is_file()}


@pytest.mark.parametrize("damage", ["truncated", "not json", "a list"])
def test_a_corrupt_results_json_stops_resume_and_report_naming_it(
    damage: str, small_run: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from agents.cli import main

    run = _copy(small_run, tmp_path)
    text = (run / "results.json").read_text()
    bad = {"truncated": text[: len(text) // 2], "not json": "\x00\x01garbage", "a list": "[]"}
    (run / "results.json").write_text(bad[damage])
    before = _snapshot(run)
    for argv in (["bench", *RUN[:2], "--seeds", "2", *RUN[6:], "--resume", str(run)],
                 ["report", str(run)]):  # fmt: skip
        with pytest.raises(SystemExit) as exc:
            main(argv)
        assert exc.value.code == 2
        err = capsys.readouterr().err
        assert str(run / "results.json") in err and "Traceback" not in err
        assert _snapshot(run) == before


def test_a_corrupt_saved_trial_stops_resume_and_report_naming_it(
    small_run: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from agents.cli import main

    run = _copy(small_run, tmp_path)
    npz = run / "trial_zn-pid.npz"
    npz.write_bytes(npz.read_bytes()[:100])
    before = _snapshot(run)
    for argv in (["report", str(run)],
                 ["bench", *RUN[:2], "--seeds", "2", *RUN[6:], "--resume", str(run)]):  # fmt: skip
        with pytest.raises(SystemExit) as exc:
            main(argv)
        assert exc.value.code == 2
        assert str(npz) in capsys.readouterr().err
        assert _snapshot(run) == before


def test_a_read_only_output_folder_is_refused_before_any_work(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from agents.cli import main

    if os.geteuid() == 0:
        pytest.skip("root writes into read-only folders")
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        with pytest.raises(SystemExit) as exc:
            main(["bench", *RUN, "--out", str(ro / "runs")])
        assert exc.value.code == 2 and "cannot be written" in capsys.readouterr().err
        assert list(ro.iterdir()) == []
    finally:
        ro.chmod(0o700)


@pytest.mark.parametrize("damage", ["zip", "norm"])
def test_a_corrupt_saved_policy_is_a_clear_error(damage: str, tmp_path: Path) -> None:
    pytest.importorskip("stable_baselines3")
    from agents.rl.ppo import PPOAgent, train_ppo
    from pneumatic_gym import TrialConfig

    res = train_ppo(TrialConfig(duration=0.256), total_steps=512, n_envs=2, seed=0)
    res.agent.save(tmp_path / "m")
    f = tmp_path / ("m.zip" if damage == "zip" else "m.norm.npz")
    f.write_bytes(f.read_bytes()[:64])
    with pytest.raises(ValueError, match=re.escape(str(f))):
        PPOAgent.load(tmp_path / "m")


def test_a_full_disk_is_refused_before_any_work(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import shutil as sh

    from agents.cli import common, main

    real = sh.disk_usage

    def almost_full(path: object) -> object:
        usage = real(path)
        return type(usage)(usage.total, usage.total - 1024, 1024)

    monkeypatch.setattr(common.shutil, "disk_usage", almost_full)
    with pytest.raises(SystemExit) as exc:
        main(["bench", *RUN, "--out", str(tmp_path / "runs")])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "MiB free" in err and "cannot be written" in err
    assert not (tmp_path / "runs").exists()
