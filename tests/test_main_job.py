"""The main job as a person runs it: Ctrl-C in a real process, a redirected log's size."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import alive, descendants, requires_sb3

ROOT = Path(__file__).resolve().parents[1]


def _start(args: list[str], stderr: object) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, "-m", "agents.cli", "bench", *args],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=stderr,
        text=True,
    )


def _wait_for(proc: subprocess.Popen[str], prefix: str, timeout: float = 120.0) -> None:
    t0 = time.monotonic()
    assert proc.stdout is not None
    while time.monotonic() - t0 < timeout:
        line = proc.stdout.readline()
        if not line and proc.poll() is not None:
            raise AssertionError(f"the run ended before printing {prefix!r}")
        if line.startswith(prefix):
            return
    raise AssertionError(f"no {prefix!r} line within {timeout} s")


@pytest.mark.slow
@pytest.mark.parametrize(
    "methods, after",
    [("wilc-ga,zn-pid", "run folder"), ("zn-pid,wilc-ga", "[seed 0] zn-pid")],
    ids=["during the first unit", "during a later unit"],
)
def test_ctrl_c_stops_cleanly_exit_130_never_a_failure(
    methods: str, after: str, tmp_path: Path
) -> None:
    err = tmp_path / "stderr.txt"
    with err.open("w") as fh:
        proc = _start(
            ["--methods", methods, "--no-progress", "--out", str(tmp_path), "--name", "run"], fh
        )
        _wait_for(proc, after)
        time.sleep(2.0)  # inside the GA: numba kernels and the fuzzy PD are running
        proc.send_signal(signal.SIGINT)
        proc.communicate(timeout=120)
    text = err.read_text()
    assert proc.returncode == 130, text
    assert "interrupted" in text and "Traceback" not in text and "failed" not in text
    res = json.loads((tmp_path / "run" / "results.json").read_text())
    assert not res["complete"] and res["interrupted"] and "failed" not in res
    assert "wilc-ga" not in [r["method"] for r in res["runs"]]


@requires_sb3
@pytest.mark.slow
def test_redirected_log_stays_small_with_progress_on(tmp_path: Path) -> None:
    """Progress stays on (no --no-progress) but writes rate-limited whole lines into a file."""
    log = tmp_path / "log.txt"
    args = ["--methods", "zn-pid,wilc-ga,ppo", "--ppo-steps", "20000", "--ppo-envs", "2"]
    args += ["--ga-generations", "1", "--ga-population", "4", "--level", "5"]
    args += ["--duration", "0.512", "--trials", "2", "--out", str(tmp_path), "--name", "run"]
    with log.open("w") as fh:
        proc = subprocess.run(
            [sys.executable, "-m", "agents.cli", "bench", *args],
            cwd=ROOT,
            stdout=fh,
            stderr=subprocess.STDOUT,
            timeout=600,
            check=False,
        )
    data = log.read_bytes()
    assert proc.returncode == 0, data[-2000:]
    assert b"\r" not in data
    assert len(data) < 20_000, f"{len(data)} bytes of log"


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs Linux /proc")
def test_kill_stops_the_run_and_its_workers(tmp_path: Path) -> None:
    """A plain ``kill`` (SIGTERM) of a run with a process pool: exit 130, the finished units kept,
    and no worker left running its unit."""
    err = tmp_path / "stderr.txt"
    # 6 units of a few seconds: the pool runs the long ones (wilc-ga) first, so when the first
    # finishes, the third GA and a ZN unit are running
    args = ["--methods", "zn-pid,wilc-ga", "--seeds", "3", "--workers", "2", "--no-progress"]
    args += ["--duration", "1.024", "--level", "6", "--ga-generations", "2"]
    args += ["--ga-population", "8"]
    with err.open("w") as fh:
        proc = _start([*args, "--out", str(tmp_path), "--name", "run"], fh)
        _wait_for(proc, "[seed")
        time.sleep(1.0)
        workers = descendants(proc.pid)
        assert workers, "the process pool should be running"
        proc.send_signal(signal.SIGTERM)
        proc.communicate(timeout=120)
    assert proc.returncode == 130, err.read_text()
    time.sleep(2.0)
    assert not [w for w in workers if alive(w)]
    res = json.loads((tmp_path / "run" / "results.json").read_text())
    assert res["interrupted"] and "failed" not in res and res["runs"]
