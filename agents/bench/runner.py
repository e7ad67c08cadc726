"""The benchmark runner: every (task, method, seed) unit tuned and evaluated the same way.

Each row (:mod:`agents.methods`) is tuned with its stated budget on tuning seeds, then
*evaluated on fresh trials* (other seeds, :func:`agents.core.evaluate.evaluate`), so selection
does not flatter it. PPO does not learn between trials: its "learning curve" is RMS vs training
env steps.

The work units (:func:`bench_unit`, :func:`fresh_agents_unit`) are plain functions of the
installed package, so a process-pool or Ray worker needs nothing else. ``pneumatic-servo bench``
(:mod:`agents.cli.bench`) is the command line.
"""

from __future__ import annotations

import copy
import signal
import sys
import threading
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from agents import methods
from agents.bench.executor import UnitFailed, caused_by_interrupt, make_executor
from agents.bench.report import record_task, write_report
from agents.bench.results import (
    SCHEMA,
    as_tasks,
    read_results,
    run_meta,
    save_record,
    summarize_run,
)
from agents.core.agent import EpisodicAgent, TrialRecord, run_trials, trial_seeds
from agents.core.evaluate import evaluate
from agents.core.io import write_json
from agents.core.registry import Row
from agents.core.settings import MethodConfig
from agents.ilc.wilc import WILCAgent
from agents.methods.learners import warn_if_not_contracting
from pneumatic_gym.config import TrialConfig
from pneumatic_gym.tasks import Task

__all__ = [
    "BenchSettings",
    "BenchUnit",
    "artifact_name",
    "bench_unit",
    "fresh_agents_unit",
    "run_benchmark",
]


@dataclass(frozen=True)
class BenchSettings:
    """How the benchmark runs (not what a method does: that is its config).

    Attributes:
        methods: row names, in order, at least one and no duplicates: named rows
            (:func:`agents.methods.names`), ``METHOD@LOOP`` compositions or aliases
            (:func:`agents.methods.get` resolves each).
        seeds: how many seeds: ``seed_start`` … ``seed_start + seeds - 1`` (tuning and
            evaluation seeds derive from each), ≥ 1.
        trials: evaluation trials per (method, seed), ≥ 2.
        target_mm: RMS target of the sample-efficiency columns [mm], > 0.
        out: the run folder.
        progress: show progress bars.
        backend, address, workers: where the (method, seed) units run
            (:func:`agents.bench.executor.make_executor`): ``"local"`` or ``"ray"``, an
            existing Ray cluster (None: none), parallel units (None: the backend's default).
        seed_start: the first seed, ≥ 0 (default 0): a later start gives seeds no earlier
            run has seen, e.g. a fresh check of a setting chosen on seeds 0 and 1.

    Raises:
        ValueError: no methods, an unknown or duplicate one, ``seeds`` < 1, ``seed_start``
            < 0, ``trials`` < 2,
            ``target_mm`` ≤ 0 or not finite, or an unknown backend.
    """

    methods: tuple[str, ...]
    seeds: int = 1
    trials: int = 8
    target_mm: float = 1.0
    out: str = "results"
    progress: bool = True
    backend: str = "local"
    address: str | None = None
    workers: int | None = None
    seed_start: int = 0

    def __post_init__(self) -> None:
        if not self.methods:
            raise ValueError("BenchSettings.methods must name at least one method")
        for m in self.methods:
            methods.get(m)
        if len(set(self.methods)) != len(self.methods):
            raise ValueError(f"BenchSettings.methods has duplicates: {self.methods}")
        for name, low in (("seeds", 1), ("trials", 2), ("seed_start", 0)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < low:
                raise ValueError(f"BenchSettings.{name} must be an integer ≥ {low}, got {v!r}")
        if not (np.isfinite(self.target_mm) and self.target_mm > 0):
            raise ValueError(f"BenchSettings.target_mm must be > 0, got {self.target_mm!r}")
        if self.backend not in ("local", "ray"):
            raise ValueError(
                f"BenchSettings.backend must be 'local' or 'ray', got {self.backend!r}"
            )


@dataclass(frozen=True)
class BenchUnit:
    """One (task, method, seed) of the benchmark: what a worker needs to tune and evaluate it.

    ``task`` is the configuration the agent is evaluated on, ``tune_task`` the one it is tuned
    on (None: ``task``; a model-mismatch task differs).

    Attributes:
        method: the row's name.
        seed: the seed of its tuning and evaluation.
        task: the trial configuration it is evaluated on.
        config: the row's configuration.
        trials: evaluation trials, ≥ 1 (the benchmark asks ≥ 2).
        save_dir: the run folder: a trained agent that can ``save`` is saved there (named by
            :func:`artifact_name`) and the build may log there; None: nothing is written.
        progress: show the build's progress bars.
        task_name: the task's name in the results.
        tune_task: the trial configuration it is tuned on (None: ``task``).
        row: the row itself (None: looked up by ``method`` in the worker's registry).
    """

    method: str
    seed: int
    task: TrialConfig
    config: MethodConfig
    trials: int
    save_dir: str | None = None
    progress: bool = False
    task_name: str = "default"
    tune_task: TrialConfig | None = None
    #: the row itself (None: looked up by ``method`` in the worker's registry); carried so a
    #: row registered in the parent process runs in a worker process too
    row: Row | None = None


def artifact_name(task: str, method: str, seed: int) -> str:
    """The file stem of a saved agent in a run folder (the default task keeps the short form).

    Args:
        task: the task's name.
        method: the row's name.
        seed: the unit's seed.

    Returns:
        ``<method>_seed<seed>`` on the default task, else ``<task>_<method>_seed<seed>``.
    """
    return f"{method}_seed{seed}" if task == "default" else f"{task}_{method}_seed{seed}"


def bench_unit(unit: BenchUnit) -> tuple[dict[str, Any], TrialRecord]:
    """Tune and evaluate one (method, seed): (result row, the last evaluation trial).

    Args:
        unit: what to run.

    Returns:
        The result row (JSON-able) and the last evaluation trial.
    """
    recipe = unit.row if unit.row is not None else methods.get(unit.method)
    t0 = time.perf_counter()
    tune = unit.task if unit.tune_task is None else unit.tune_task
    built = recipe.build(
        tune, unit.config, seed=unit.seed, progress=unit.progress, log_dir=unit.save_dir
    )
    zn = built.tuned.get("zn")
    if zn is not None and isinstance(built.agent, WILCAgent):
        # the benchmark, which holds the true plant, tells the user when the paper's W* level
        # is shallower than the linearized loop allows; the method itself cannot see the plant
        cfg = recipe.config() if unit.config is None else unit.config
        warn_if_not_contracting(tune, cfg, zn)
    if unit.save_dir is not None and hasattr(built.agent, "save"):
        built.agent.save(
            Path(unit.save_dir) / artifact_name(unit.task_name, unit.method, unit.seed)
        )
    hist, out = evaluate(unit.task, built.agent, unit.trials, unit.seed)
    out |= {
        "task": unit.task_name,
        "method": unit.method,
        "seed": unit.seed,
        "trials": unit.trials,
        "tuning_steps": built.tuning_steps,
        "charged_steps": [[what, n] for what, n in built.charges],
        "total_steps": built.tuning_steps + out["eval_steps"],
        "wall_s": time.perf_counter() - t0,
        "learns_between_trials": recipe.learns,
        "row": recipe.canonical,
        "family": recipe.family,
        "model_access": recipe.model_access,
        "n_steps_per_trial": unit.task.n_steps,
        "config": unit.config.to_dict(),
        "info": built.info,
    }
    return out, hist.records[-1]


def fresh_agents_unit(
    unit: tuple[TrialConfig, Mapping[str, EpisodicAgent | str], int, int, int],
) -> dict[str, list[float]]:
    """Work unit: fresh copies of tuned agents on one task -> {name: RMS per trial [m]}.

    ``unit`` = (task, agents, seed, seed_key, trials). Each agent is deep-copied before it runs,
    so a learner starts from its trial-1 state whatever ran before it in this process; a string
    is the path of a saved SB3 policy (loaded here; SB3 zips use pickle: trusted files only).

    Args:
        unit: (task, agents, seed, seed_key, trials): the trial configuration; the agents by
            name (an agent for one plant, or the path
            :meth:`agents.rl.sb3.PolicyAgent.save` was given; a residual policy cannot be
            loaded this way, it needs its base); the base seed and the extra key of
            :func:`~agents.core.agent.trial_seeds` (the same trial seeds for every agent); the
            number of trials, ≥ 1.

    Returns:
        RMS per trial [m] (true position) of each agent, by name.
    """

    task, agents, seed, key, trials = unit
    env = gym.make("PneumaticServo-v0", config=task)
    seeds = trial_seeds(seed, trials, 1, key)
    out: dict[str, list[float]] = {}
    for name, agent in agents.items():
        if isinstance(agent, str):
            from agents.rl.sb3 import PolicyAgent

            a: EpisodicAgent = PolicyAgent.load(agent)
        else:
            a = copy.deepcopy(agent)
        out[name] = run_trials(env, a, trials, seed=seeds, keep="none").rms_true[:, 0].tolist()
    return out


class _Interrupt:
    """Ctrl-C during a run: remember it (so an error it causes inside compiled code or a worker
    is not reported as a failed unit) and raise KeyboardInterrupt as usual."""

    def __init__(self) -> None:
        self.seen = False
        self._old: Any = None
        self._old_term: Any = None

    def __enter__(self) -> _Interrupt:

        if threading.current_thread() is threading.main_thread():
            self._old = signal.signal(signal.SIGINT, self._handle)
            # a plain `kill` stops the run the same way (results kept, workers stopped)
            self._old_term = signal.signal(signal.SIGTERM, self._handle)
        return self

    def _handle(self, signum: int, frame: Any) -> None:
        self.seen = True
        raise KeyboardInterrupt

    def __exit__(self, *exc: Any) -> None:

        if self._old is not None:
            signal.signal(signal.SIGINT, self._old)
            signal.signal(signal.SIGTERM, self._old_term)


def run_benchmark(
    settings: BenchSettings,
    tasks: Mapping[str, Task] | TrialConfig,
    configs: Mapping[str, MethodConfig],
    *,
    argv: Sequence[str] | None = None,
    resume: bool = False,
) -> dict[str, Any]:
    """Run every (task, method, seed) unit into the run folder ``settings.out``; write
    ``results.json`` after each (atomically: an interrupted run keeps what finished), then
    ``results.md`` and the plots. ``tasks`` maps names to
    :class:`~pneumatic_gym.tasks.Task` (or is one trial configuration). With ``resume``, the
    units already in the folder's ``results.json`` are kept and only the others run (check
    :func:`~agents.bench.results.resume_mismatches` first). Returns the results;
    ``results["complete"]`` is False after Ctrl-C or a failed unit (``results["interrupted"]``
    or ``results["failed"]`` tells which).

    Args:
        settings: how the run goes; ``settings.out`` is the run folder (created).
        tasks: the tasks by name, or one trial configuration (named ``default`` if it is the
            default task, else ``custom``); a row runs on each task it applies to.
        configs: each row's configuration, by the names of ``settings.methods``.
        argv: the command line stored in the results (None: ``sys.argv[1:]``).
        resume: keep the units of the folder's ``results.json`` and run only the others.

    Returns:
        The results (what ``results.json`` holds): ``schema``, ``meta``, ``runs`` (one row per
        finished unit, in task, seed, method order), ``summary``, ``complete``, and
        ``interrupted`` or ``failed`` (the failed unit and its error) when it stopped early.

    Raises:
        ValueError: no tasks, a task that is not a :class:`~pneumatic_gym.tasks.Task`, or
            (with ``resume``) a ``results.json`` that cannot be read.
    """
    tasks = as_tasks(tasks)
    out = Path(settings.out)
    out.mkdir(parents=True, exist_ok=True)
    path = out / "results.json"
    results: dict[str, Any] = {
        "schema": SCHEMA,
        "meta": run_meta(settings, tasks, configs, argv),
        "runs": [],
        "complete": False,
    }
    if resume:
        stored = read_results(path)
        results["runs"] = list(stored.get("runs", []))
        results["meta"]["resumed_from_argv"] = stored.get("meta", {}).get("argv")
    done = {(r["task"], r["method"], r["seed"]) for r in results["runs"]}
    rows = {m: methods.get(m) for m in settings.methods}
    every = [
        BenchUnit(
            m,
            seed,
            t.config,
            configs[m],
            settings.trials,
            str(out),
            settings.progress,
            name,
            t.tune_config,
            rows[m],
        )
        for name, t in tasks.items()
        for seed in range(settings.seed_start, settings.seed_start + settings.seeds)
        for m in settings.methods
        if rows[m].applies(t.config)
    ]
    order = {(u.task_name, u.method, u.seed): i for i, u in enumerate(every)}
    units = [u for u in every if (u.task_name, u.method, u.seed) not in done]
    if (settings.workers or 1) > 1 or settings.backend == "ray":
        # the longest units first, so the last ones to finish are short (the pool stays busy)
        units.sort(key=lambda u: -rows[u.method].cost * u.task.n_steps)
    keep = record_task(list(tasks))
    print(
        f"run folder {out}: {len(units)} of {len(every)} (task, method, seed) units to run",
        flush=True,
    )
    write_json(path, results)
    executor = make_executor(settings.backend, address=settings.address, workers=settings.workers)
    with _Interrupt() as interrupt:
        try:
            for _, (row, rec) in executor.imap(bench_unit, units):
                results["runs"].append(row)
                results["runs"].sort(key=lambda r: order[(r["task"], r["method"], r["seed"])])
                if row["seed"] == 0 and row["task"] == keep:
                    save_record(out, row["method"], rec)
                results["summary"] = summarize_run(results)
                write_json(path, results)
                where = "" if len(tasks) == 1 else f"{row['task']} "
                print(
                    f"[{where}seed {row['seed']}] {row['method']}: final RMS "
                    f"{1e3 * row['final_rms_m']:.3f} mm, {row['total_steps']:,} env steps, "
                    f"{row['wall_s']:.1f} s",
                    flush=True,
                )
            results["complete"] = True
        except KeyboardInterrupt:
            results["interrupted"] = True
        except UnitFailed as exc:
            if interrupt.seen or caused_by_interrupt(exc):
                results["interrupted"] = True
            else:
                u = units[exc.index]
                results["failed"] = {
                    "task": u.task_name,
                    "method": u.method,
                    "seed": u.seed,
                    "error": str(exc),
                }
                print(
                    f"task {u.task_name}, method {u.method!r}, seed {u.seed} failed: {exc}",
                    file=sys.stderr,
                )
        finally:
            executor.close()
        if results.get("interrupted"):
            print(
                f"interrupted: keeping the {len(results['runs'])} finished units; continue "
                f"with the same options and --resume {out}",
                file=sys.stderr,
            )
        results["summary"] = summarize_run(results)
        write_json(path, results)
        write_report(results, out)
    return results
