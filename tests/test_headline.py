"""The main job's committed numbers, re-measured: every row of the committed quick run
(``benchmarks/figures/quick``, the run the README's quick start makes) is tuned again from
scratch and evaluated for its first trials, and must give the committed RMS per trial and the
committed budget.

* Bitwise when the package versions are the ones the run recorded. The rows whose tuning
  identifies a model by least squares (the force loop's) go through LAPACK, whose last bits
  depend on the CPU: on another machine than the recorded one they are compared to 1e-3
  (measured across two machines: ≤ 8e-8 over 8 trials, ≤ 3.2e-5 over 30; the stick-slip
  carries the last bits of the identified mass along the trials).
* The RL rows' training (300 k env steps each) is not re-run here: their saved policies are
  evaluated again, bitwise; the residual's on its force loop, built again.
* Other package versions: within 1 %.

The README's headline table (each family's lowest row on the default task, from the runs it
names) is re-measured too: seed 0 of each row, to trial 30.
"""

from __future__ import annotations

import json
import platform
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from conftest import HAS_SB3, requires_sb3

from agents import methods
from agents.bench.results import upgrade
from agents.bench.runner import BenchUnit, bench_unit
from agents.core.evaluate import evaluate
from agents.core.provenance import versions
from pneumatic_gym import tasks as suite

RUN = Path(__file__).resolve().parents[1] / "benchmarks" / "figures" / "quick"
#: evaluation trials re-measured per row (a prefix of the committed run's trials)
TRIALS = 3


def _committed() -> dict[str, Any]:
    return upgrade(json.loads((RUN / "results.json").read_text()))


COMMITTED = _committed()
ROWS = {r["method"]: r for r in COMMITTED["runs"] if r["task"] == "default" and r["seed"] == 0}
RL = {m for m, r in ROWS.items() if r["family"] == "rl"}


def _check(method: str, got: list[float], row: dict[str, Any]) -> None:
    _check_against(method, got, row, COMMITTED["meta"], TRIALS)


def _check_against(
    method: str, got: list[float], row: dict[str, Any], meta: dict[str, Any], trials: int
) -> None:
    expected = np.array(row["rms_per_trial_m"][:trials])
    got_a = np.array(got)
    if meta["versions"] != versions():
        np.testing.assert_allclose(got_a, expected, rtol=0.01)
    elif "force" in methods.get(method).canonical and meta["machine"] != platform.platform():
        np.testing.assert_allclose(got_a, expected, rtol=1e-3, atol=0.0)
    else:
        np.testing.assert_array_equal(got_a, expected)


#: quick-run rows whose tuning the headline test below re-runs against its own run
_IN_HEADLINE = {"force-pd", "wilc-tf"}


@pytest.mark.parametrize("method", sorted(set(ROWS) - RL - _IN_HEADLINE))
def test_a_quick_run_row_is_re_measured(method: str) -> None:
    row = ROWS[method]
    task = suite.get("default").config
    cfg = methods.get(method).config_cls(**COMMITTED["meta"]["configs"][method])
    now, _ = bench_unit(BenchUnit(method, 0, task, cfg, TRIALS, task_name="default"))
    assert now["tuning_steps"] == row["tuning_steps"]
    _check(method, now["rms_per_trial_m"], row)


@requires_sb3
@pytest.mark.parametrize("method", sorted(RL))
def test_a_quick_run_policy_is_re_evaluated(method: str) -> None:
    from agents.rl.sb3 import PolicyAgent

    row = ROWS[method]
    task = suite.get("default").config
    base = None
    if row["info"].get("base") is not None:  # the residual's loop, built again
        base = methods.get(row["info"]["base"]).build(task, seed=0).agent
        assert (
            row["info"]["base_steps"]
            == methods.get(row["info"]["base"]).build(task, seed=0).tuning_steps
        )
    agent = PolicyAgent.load(RUN / f"{method}_seed0", base=base)
    _, out = evaluate(task, agent, TRIALS, 0)
    _check(method, out["rms_per_trial_m"], row)


def test_every_quick_run_row_is_covered() -> None:
    """No row of the committed quick run escapes the re-measurement (the two force-loop rows
    of the headline are re-run to trial 30 against their own runs, with their tuning)."""
    assert set(ROWS) == set(COMMITTED["meta"]["configs"]) | RL
    assert _IN_HEADLINE <= {r["method"] for r in HEADLINE}
    assert len(ROWS) == len([r for r in COMMITTED["runs"] if r["task"] == "default"])


# ---- the README's headline table: each family's lowest default-task row, seed 0, to trial 30 --
def _headline() -> list[dict[str, Any]]:
    from benchmarks.readme import headline_rows

    return [f["default"] for f in headline_rows()["families"] if f.get("default")]


HEADLINE = _headline()
#: settings of the force loop's Q-ILC as runs before the learners were composed stored them
_RENAMED = {
    "force_gammas": "ilc_gammas",
    "force_cutoffs": "ilc_cutoffs",
    "force_leads": "ilc_leads",
}


def _run(name: str) -> dict[str, Any]:
    path = RUN.parent / name / "results.json"
    return upgrade(json.loads(path.read_text()))


@pytest.mark.parametrize("row", HEADLINE, ids=[r["method"] for r in HEADLINE])
def test_a_headline_row_is_re_measured_at_trial_30(row: dict[str, Any]) -> None:
    """The README's figure is the mean over the run's seeds at trial 30; seed 0's trials 1-30
    are re-run here (tuned again, or its saved policy evaluated again) and compared."""
    from benchmarks.readme import HEADLINE_TRIAL

    res = _run(row["run"])
    (mine,) = [
        r for r in res["runs"] if r["task"] == "default" and r["method"] == row["method"]
        and r["seed"] == 0
    ]  # fmt: skip
    assert mine["rms_per_trial_m"][HEADLINE_TRIAL - 1] == row["rms_m"][0]
    task = suite.get("default").config
    if methods.get(row["method"]).family == "rl":
        if not HAS_SB3:
            pytest.skip("needs the rl extra")
        from agents.rl.sb3 import PolicyAgent

        base_name = mine["info"].get("base")
        base = None if base_name is None else methods.get(base_name).build(task, seed=0).agent
        agent = PolicyAgent.load(RUN.parent / row["run"] / f"{row['method']}_seed0", base=base)
        _, out = evaluate(task, agent, HEADLINE_TRIAL, 0)
    else:
        stored = dict(res["meta"]["configs"][row["method"]])
        for old, new in _RENAMED.items():  # runs made before the learners were composed
            if old in stored:
                stored[new] = stored.pop(old)
        cfg = methods.get(row["method"]).config_cls(**stored)
        unit = BenchUnit(row["method"], 0, task, cfg, HEADLINE_TRIAL, task_name="default")
        out, _ = bench_unit(unit)
        assert out["tuning_steps"] == mine["tuning_steps"]
    meta = res["meta"]
    _check_against(row["method"], out["rms_per_trial_m"], mine, meta, HEADLINE_TRIAL)
