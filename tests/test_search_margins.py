"""``benchmarks.search_margins``: a close call is found where the committed searches have one,
and a margin is not where they have none."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from benchmarks.search_margins import NOISE_BOUND, margins

FIGURES = Path(__file__).resolve().parents[1] / "benchmarks" / "figures"


def test_the_committed_searches_have_close_calls_and_widening_them_clears_them() -> None:
    """The plain search's pruner met an exact tie (trial 8's best so far, the untrained
    policy's RMS, equals completed trial 4's value at a later step): on the measured RMS, whose
    noise differs between the two, it may have pruned. Its other decisions have margins above
    the bound; spread the tied values apart and nothing is left."""
    search = json.loads((FIGURES / "ppo_search" / "search.json").read_text())
    m = margins(search)
    assert m["pruning_m"] == 0.0 and not m["unchanged"]
    assert min(m["ranking_m"], m["rung_m"], m["choice_m"]) > 2 * NOISE_BOUND
    residual = json.loads((FIGURES / "ppo_search_residual_force" / "search.json").read_text())
    assert margins(residual)["ranking_m"] < 2 * NOISE_BOUND  # its trials end µm apart

    # a search whose values are millimetres apart everywhere has no close call; one tie has
    def trial(n: int, values: list[float], state: str = "COMPLETE") -> dict:
        curve = [[40_000 * i, v] for i, v in enumerate(values)]
        return {"number": n, "state": state, "value_m": values[-1], "curve": curve}

    apart = {
        "argv": ["--steps", "80000"],
        "trials": [trial(0, [0.05, 0.03, 0.01]), trial(1, [0.06, 0.04, 0.02]),
                   trial(2, [0.07, 0.065, 0.06], "PRUNED")],
    }  # fmt: skip
    got = margins(apart)
    assert got["unchanged"] and got["pruning_m"] == pytest.approx(0.01)
    tie = copy.deepcopy(apart)
    tie["trials"][2]["curve"][1][1] = 0.03  # trial 2's best meets trial 0's value at a step
    assert margins(tie)["pruning_m"] == 0.0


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
