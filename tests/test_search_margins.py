"""``benchmarks.search_margins``: a margin below the noise bound is found, and the committed
plain PPO search's decisions stand on the measured RMS (what the ledger states)."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import gymnasium as gym
import numpy as np

from benchmarks.search_margins import NOISE_BOUND, margins

FIGURES = Path(__file__).resolve().parents[1] / "benchmarks" / "figures"


def test_the_plain_search_stands_and_a_close_call_is_found() -> None:
    search = json.loads((FIGURES / "ppo_search" / "search.json").read_text())
    m = margins(search)
    assert m["unchanged"] and m["smallest_m"] > 2 * NOISE_BOUND
    close = copy.deepcopy(search)
    a, b = [t for t in close["trials"] if t["state"] == "COMPLETE"][:2]
    b["value_m"] = a["value_m"] + 5e-6  # two trials 5 µm apart: the ranking may flip
    got = margins(close)
    assert got["ranking_m"] <= 5e-6 + 1e-12 and not got["unchanged"]


def test_the_noise_bound_holds_on_the_default_task() -> None:
    """| measured RMS − true RMS | of a trial stays below the bound (the triangle inequality
    with the trial's sample RMS of the noise), here over 16 trials of two commands."""
    env = gym.make("PneumaticServo-v0")
    worst = 0.0
    for seed in range(16):
        env.reset(seed=seed)
        u = np.float32([0.2 * np.sin(seed + 0.01 * k) for k in range(4000)])
        for k in range(4000):
            *_, term, _, info = env.step(u[k : k + 1])
        assert term
        worst = max(worst, abs(info["rms_meas"] - info["rms_true"]))
    assert 0 < worst < NOISE_BOUND
