"""``pneumatic-servo diagnose``'s work: build one row on one task, run its evaluation trials and
diagnose where its error sits (:mod:`agents.core.diagnosis`)."""

from __future__ import annotations

from typing import Any

import numpy as np

from agents import methods
from agents.core.diagnosis import Diagnosis, diagnose_records, replica_spread
from agents.core.evaluate import evaluate
from agents.core.settings import describe

__all__ = ["diagnose_method"]


def diagnose_method(
    method: str,
    task: Any,
    *,
    trials: int = 8,
    replicas: int = 8,
    seed: int = 0,
    pooled: int = 5,
    config: Any = None,
) -> dict[str, Any]:
    """Build ``method`` (a registry name) on ``task`` (a :class:`~pneumatic_gym.tasks.Task`),
    run ``trials`` evaluation trials (the benchmark's seeds), diagnose the last ``pooled`` and
    the replica spread of the final learning state. Returns plain data: the diagnosis, the
    per-trial RMS, the repeatable error r float[N] and the replica std float[N] (lists).

    Args:
        method: the row's name (:func:`agents.methods.get`).
        task: the :class:`~pneumatic_gym.tasks.Task`: built on its tuning configuration
            (``tune_on``), evaluated on its run-on one (``config``).
        trials: evaluation trials, ≥ 1.
        replicas: copies of the final learning state run for one more trial with different
            noise (the replica spread), ≥ 2.
        seed: the tuning and evaluation seed.
        pooled: the last trials the diagnosis pools, in [1, ``trials``].
        config: the row's configuration (None: its defaults).

    Returns:
        JSON-able data: the settings (``config``: the row's, every field),
        ``tuning_steps``, ``eval_steps``, ``replica_steps``,
        ``rms_per_trial_m`` [m], ``diagnosis`` (:class:`~agents.core.diagnosis.Diagnosis` as a
        dict, with ``replica_spread_rms_m`` [m]), ``dt`` [s], ``y_ref`` float[N+1] [m],
        ``repeatable_m`` float[N] (the pooled trials' mean true error at samples 1…N [m]) and
        ``replica_std_m`` float[N] [m].

    Raises:
        ValueError: ``trials`` < 1, ``pooled`` outside [1, ``trials``], or ``replicas`` < 2.
    """
    if trials < 1 or not 1 <= pooled <= trials:
        raise ValueError(f"need trials ≥ 1 and 1 ≤ pooled ≤ trials, got {trials}, {pooled}")
    row_spec = methods.get(method)
    config = row_spec.config_cls() if config is None else config
    built = row_spec.build(task.tune_on, config, seed=seed)
    hist, row = evaluate(task.config, built.agent, trials, seed)
    records = hist.records[-pooled:]
    d = diagnose_records(records)
    spread, sd = replica_spread(built.agent, task.config, replicas, seed, trials)
    d = Diagnosis(**{**d.to_dict(), "replica_spread_rms_m": spread})
    y_ref = records[0].y_ref
    r = np.mean([y_ref[1:] - rec.y_true[0, 1:] for rec in records], axis=0)
    return {
        "method": method,
        "task": task.name,
        "trials": trials,
        "pooled": pooled,
        "replicas": replicas,
        "seed": seed,
        "config": describe(config),
        "tuning_steps": built.tuning_steps,
        "eval_steps": row["eval_steps"],
        "replica_steps": replicas * task.config.n_steps,
        "rms_per_trial_m": row["rms_per_trial_m"],
        "diagnosis": d.to_dict(),
        "dt": task.config.dt,
        "y_ref": y_ref.tolist(),
        "repeatable_m": r.tolist(),
        "replica_std_m": sd.tolist(),
    }
