"""Same seed -> bitwise-identical results across two fresh processes: single env, vector env,
the WILC learning curve and the GA result."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

PROBE = r"""
import hashlib, numpy as np, gymnasium as gym
import pneumatic_gym
from pneumatic_gym import DisturbanceParams, PneumaticServoVectorEnv
from agents import WILCAgent, run_trials, tune_fuzzy_pd_ga

kw = dict(duration=0.512, disturbance=DisturbanceParams.typical(), init_error_std=5e-4,
          randomize={"cylinder.mass": (1.5, 3.0)})
h = hashlib.sha256()
rng = np.random.default_rng(0)
acts = rng.uniform(-1, 1, (512, 3, 1)).astype(np.float32)
env = gym.make("PneumaticServo-v0", **kw)
obs, _ = env.reset(seed=11)
h.update(obs.tobytes())
for a in acts[:, 0]:
    obs, r, *_ = env.step(a)
    h.update(obs.tobytes()); h.update(np.float64(r).tobytes())
venv = PneumaticServoVectorEnv(3, **kw)
obs, _ = venv.reset(seed=11)
for a in acts:
    obs, r, *_ = venv.step(a)
    h.update(obs.tobytes()); h.update(r.tobytes())
env = gym.make("PneumaticServo-v0", duration=0.512)
agent = WILCAgent.from_env(env, level=5)
h.update(run_trials(env, agent, 3, seed=4).rms_true.tobytes())
ga = tune_fuzzy_pd_ga(pneumatic_gym.TrialConfig(duration=0.512), generations=1, population=4,
                      k_trials=2, level=5, seed=2)
h.update(ga.chromosome.tobytes()); h.update(np.float64(ga.fitness).tobytes())
print(h.hexdigest())
"""


def _run() -> str:
    env = {**os.environ, "PYTHONHASHSEED": "random", "PYTHONPATH": str(ROOT)}
    proc = subprocess.run(
        [sys.executable, "-c", PROBE],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
        env=env,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    return proc.stdout.strip().splitlines()[-1]


@pytest.mark.slow
def test_two_processes_agree_bitwise() -> None:
    a, b = _run(), _run()
    assert len(a) == 64 and a == b
