"""The evaluation protocol every table uses: fresh trials on seeds no tuning run used.

:func:`evaluate` runs a tuned agent for ``trials`` trials on a task's run-on configuration with
the seed key :data:`EVAL_SEED_KEY` (distinct from every tuning run's), and returns the history
and the row metrics: RMS per trial (eq.(22), true position), final RMS, IAE and max |e| of the
final trial, env steps, the diagnosis of the last :data:`DIAGNOSED_TRIALS` trials, and the
constraint figures over every evaluation trial (:func:`constraint_metrics`: how the row treats the
hardware, from the env's constraint values of the true state).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

import pneumatic_gym  # noqa: F401  (registers the env)
from agents.core.agent import (
    SAFETY_KEYS,
    EpisodicAgent,
    History,
    TrialRecord,
    run_trials,
    trial_seeds,
)
from agents.core.diagnosis import diagnose_records
from pneumatic_gym.config import TrialConfig

__all__ = ["DIAGNOSED_TRIALS", "EVAL_SEED_KEY", "constraint_metrics", "evaluate", "trial_metrics"]

#: extra key of the evaluation trials' seeds: distinct from every tuning run's
EVAL_SEED_KEY = 0xE7A1
#: the last evaluation trials the table's repeatable / non-repeatable split pools
DIAGNOSED_TRIALS = 5


def trial_metrics(rec: TrialRecord) -> dict[str, float]:
    """IAE [m s] and max |e| [m] of the true error of plant 0 of ``rec`` over samples 1…N.

    Args:
        rec: a trial record.

    Returns:
        ``{"iae_m_s", "max_abs_e_m"}``.
    """
    e = rec.y_ref[1:] - rec.y_true[0, 1:]
    dt = float(rec.t[1] - rec.t[0])
    return {"iae_m_s": float(np.sum(np.abs(e)) * dt), "max_abs_e_m": float(np.max(np.abs(e)))}


def constraint_metrics(records: list[TrialRecord]) -> dict[str, float] | None:
    """The constraint columns of plant 0 over ``records`` (every evaluation trial: an ILC's
    first trials treat the hardware as it does, not only its last).

    Args:
        records: trial records with :attr:`~agents.core.agent.TrialRecord.safety`.

    Returns:
        ``violations_per_trial`` and ``impacts_per_trial`` (means over the trials of the steps
        with cost > 0 and of the steps with an end-cap contact), ``cost_per_trial`` (mean of the
        trials' summed cost), and the maxima over the trials of ``max_impact_energy_j`` [J],
        ``peak_speed_m_s`` [m/s] and ``peak_pressure_pa`` [Pa abs]; None when a record has no
        safety figures (an env without constraint values, or the truth withheld).
    """
    if not records or any(r.safety is None for r in records):
        return None
    s = {k: np.array([r.safety[k][0] for r in records]) for k in SAFETY_KEYS}  # type: ignore[index]
    return {
        "violations_per_trial": float(s["violations"].mean()),
        "impacts_per_trial": float(s["impacts"].mean()),
        "cost_per_trial": float(s["cost"].mean()),
        "max_impact_energy_j": float(s["max_impact_energy_j"].max()),
        "peak_speed_m_s": float(s["peak_speed_m_s"].max()),
        "peak_pressure_pa": float(s["peak_pressure_pa"].max()),
    }


def evaluate(
    task: TrialConfig, agent: EpisodicAgent, trials: int, seed: int
) -> tuple[History, dict[str, Any]]:
    """``trials`` fresh evaluation trials of ``agent`` on ``task`` (seed key
    :data:`EVAL_SEED_KEY`, distinct from every tuning run): the history and the row metrics.

    Args:
        task: the trial configuration (a task's run-on configuration).
        agent: the tuned agent, for one plant; it keeps learning over the trials.
        trials: the number of evaluation trials, ≥ 1.
        seed: the base seed.

    Returns:
        (the :class:`History`, every trial kept; the metrics: ``rms_per_trial_m``,
        ``final_rms_m`` [m], ``iae_m_s`` [m s], ``max_abs_e_m`` [m], ``eval_steps``,
        ``best_trial`` (1-based), ``diagnostics`` (:class:`Diagnosis` as a dict),
        ``constraints`` (:func:`constraint_metrics` over every trial)).
    """
    env = gym.make("PneumaticServo-v0", config=task)
    seeds = trial_seeds(seed, trials, 1, EVAL_SEED_KEY)
    hist = run_trials(env, agent, trials, seed=seeds, keep="all")
    env.close()
    rms = hist.rms_true[:, 0]
    out = {
        "rms_per_trial_m": rms.tolist(),
        "final_rms_m": float(rms[-1]),
        **trial_metrics(hist.records[-1]),
        "eval_steps": hist.env_steps,
        "best_trial": int(np.argmin(rms)) + 1,
        "diagnostics": diagnose_records(hist.records[-DIAGNOSED_TRIALS:]).to_dict(),
        "constraints": constraint_metrics(hist.records),
    }
    return hist, out
