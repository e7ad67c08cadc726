"""The benchmark: every method tuned and evaluated on each task, the same way for all of them.

Each method (:mod:`agents.methods`) is tuned with its stated budget on tuning seeds, then
*evaluated on fresh trials* (other seeds, :func:`evaluate`), so selection does not flatter it.
Per method and seed: RMS per trial (eq.(22), true position), final RMS, IAE and max |e| of the
final trial, env steps (evaluation trials; and the total with all tuning), trials, wall time.
PPO does not learn between trials: its "learning curve" is RMS vs training env steps.

The work units (:func:`bench_unit`, :func:`fresh_agents_unit`) live here, in the installed
package, so a process-pool or Ray worker needs nothing else. ``pneumatic-servo bench``
(:mod:`agents.cli`) is the command line.
"""

from __future__ import annotations

import copy
import dataclasses
import json
import os
import platform
import subprocess
import sys
import time
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from agents.base import EpisodicAgent, History, TrialRecord, run_trials, trial_seeds
from agents.configs import MethodConfig
from pneumatic_gym import tasks as suite
from pneumatic_gym.config import TrialConfig
from pneumatic_gym.params import SensorParams
from pneumatic_gym.tasks import Task

__all__ = [
    "EVAL_SEED_KEY",
    "BenchSettings",
    "BenchUnit",
    "bench_unit",
    "evaluate",
    "fresh_agents_unit",
    "run_benchmark",
    "summarize",
    "table",
    "write_json",
]

#: extra key of the evaluation trials' seeds: distinct from every tuning run's
EVAL_SEED_KEY = 0xE7A1
#: the last evaluation trials the table's repeatable / non-repeatable split pools
DIAGNOSED_TRIALS = 5
#: the results.json schema: 2 = several tasks (``meta.tasks``, a ``task`` per row); 3 = the
#: sensor block has pressure noise (older runs were made with exact pressures)
SCHEMA = 3


@dataclass(frozen=True)
class BenchSettings:
    """How the benchmark runs (not what a method does: that is its config).

    Attributes:
        methods: names of :func:`agents.methods.names`, in order.
        seeds: seeds 0…seeds-1 (tuning and evaluation seeds derive from each).
        trials: evaluation trials per (method, seed), ≥ 2.
        target_mm: RMS target of the sample-efficiency columns [mm].
        out: output folder; progress: progress bars.
        backend, address, workers: where the (method, seed) units run (:mod:`agents.executor`).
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

    def __post_init__(self) -> None:
        from agents import methods

        if not self.methods:
            raise ValueError("BenchSettings.methods must name at least one method")
        for m in self.methods:
            methods.get(m)
        if len(set(self.methods)) != len(self.methods):
            raise ValueError(f"BenchSettings.methods has duplicates: {self.methods}")
        for name, low in (("seeds", 1), ("trials", 2)):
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
    on (None: ``task``; a model-mismatch task differs)."""

    method: str
    seed: int
    task: TrialConfig
    config: MethodConfig
    trials: int
    save_dir: str | None = None
    progress: bool = False
    task_name: str = "default"
    tune_task: TrialConfig | None = None


def artifact_name(task: str, method: str, seed: int) -> str:
    """The file stem of a saved agent in a run folder (the default task keeps the short form)."""
    return f"{method}_seed{seed}" if task == "default" else f"{task}_{method}_seed{seed}"


def _trial_metrics(rec: TrialRecord) -> dict[str, float]:
    e = rec.y_ref[1:] - rec.y_true[0, 1:]
    dt = float(rec.t[1] - rec.t[0])
    return {"iae_m_s": float(np.sum(np.abs(e)) * dt), "max_abs_e_m": float(np.max(np.abs(e)))}


def evaluate(
    task: TrialConfig, agent: EpisodicAgent, trials: int, seed: int
) -> tuple[History, dict[str, Any]]:
    """``trials`` fresh evaluation trials of ``agent`` on ``task`` (seed key
    :data:`EVAL_SEED_KEY`, distinct from every tuning run): the history and the row metrics."""
    import gymnasium as gym

    import pneumatic_gym  # noqa: F401

    env = gym.make("PneumaticServo-v0", config=task)
    seeds = trial_seeds(seed, trials, 1, EVAL_SEED_KEY)
    hist = run_trials(env, agent, trials, seed=seeds, keep="all")
    env.close()
    rms = hist.rms_true[:, 0]
    from agents.diagnostics import diagnose_records

    out = {
        "rms_per_trial_m": rms.tolist(),
        "final_rms_m": float(rms[-1]),
        **_trial_metrics(hist.records[-1]),
        "eval_steps": hist.env_steps,
        "best_trial": int(np.argmin(rms)) + 1,
        "diagnostics": diagnose_records(hist.records[-DIAGNOSED_TRIALS:]).to_dict(),
    }
    return hist, out


def bench_unit(unit: BenchUnit) -> tuple[dict[str, Any], TrialRecord]:
    """Tune and evaluate one (method, seed): (result row, the last evaluation trial)."""
    from agents import methods

    recipe = methods.get(unit.method)
    t0 = time.perf_counter()
    tune = unit.task if unit.tune_task is None else unit.tune_task
    built = recipe.build(
        tune, unit.config, seed=unit.seed, progress=unit.progress, log_dir=unit.save_dir
    )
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
        "total_steps": built.tuning_steps + out["eval_steps"],
        "wall_s": time.perf_counter() - t0,
        "learns_between_trials": recipe.learns,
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
    is the path of a saved PPO model (loaded here; SB3 zips use pickle: trusted files only).
    """
    import gymnasium as gym

    import pneumatic_gym  # noqa: F401

    task, agents, seed, key, trials = unit
    env = gym.make("PneumaticServo-v0", config=task)
    seeds = trial_seeds(seed, trials, 1, key)
    out: dict[str, list[float]] = {}
    for name, agent in agents.items():
        if isinstance(agent, str):
            from agents.rl import PPOAgent

            a: EpisodicAgent = PPOAgent.load(agent)
        else:
            a = copy.deepcopy(agent)
        out[name] = run_trials(env, a, trials, seed=seeds, keep="none").rms_true[:, 0].tolist()
    return out


# ---- summary ----------------------------------------------------------------------------------
def steps_to_target(row: Mapping[str, Any], target: float) -> dict[str, int | None]:
    """Env steps to first reach RMS ≤ target [m], without and with the tuning budget."""
    n = row["n_steps_per_trial"]
    if "curve" in row["info"]:  # an RL row: its training curve (env steps, RMS)
        hits = [s for s, r in row["info"]["curve"] if r <= target]
        first = hits[0] if hits else None
        extra = row["info"].get("search_steps", 0) + row["info"].get("base_steps", 0)
        return {"without_tuning": first, "with_tuning": None if first is None else first + extra}
    rms = np.asarray(row["rms_per_trial_m"])
    if not np.any(rms <= target):
        return {"without_tuning": None, "with_tuning": None}
    k = int(np.argmax(rms <= target)) + 1 if row["learns_between_trials"] else 1
    return {"without_tuning": k * n, "with_tuning": k * n + row["tuning_steps"]}


def summarize(
    rows: Sequence[Mapping[str, Any]], target: float, order: Sequence[str]
) -> dict[str, Any]:
    """Mean and std over seeds per method (in ``order``), and the WILC-vs-PPO headline."""
    out: dict[str, Any] = {}
    for m in order:
        rs = [r for r in rows if r["method"] == m]
        if not rs:
            continue

        def stat(key: str, rs: list[Mapping[str, Any]] = rs) -> list[float]:
            v = np.array([r[key] for r in rs], dtype=float)
            return [float(v.mean()), float(v.std())]

        diag = [r.get("diagnostics") for r in rs]
        out[m] = {
            "diagnostics": None
            if any(d is None for d in diag)
            else {
                key: float(np.mean([d[key] for d in diag]))
                for key in ("repeatable_rms_m", "nonrepeatable_rms_m", "u_rms", "u_rms_above_high")
            },
            "seeds": len(rs),
            "final_rms_m": stat("final_rms_m"),
            "iae_m_s": stat("iae_m_s"),
            "max_abs_e_m": stat("max_abs_e_m"),
            "total_steps": stat("total_steps"),
            "eval_steps": stat("eval_steps"),
            "wall_s": stat("wall_s"),
            "rms_curve_mean_m": np.mean([r["rms_per_trial_m"] for r in rs], 0).tolist(),
            "steps_to_target": [steps_to_target(r, target) for r in rs],
        }
        if "curve" in rs[0]["info"]:  # an RL row: its budget and (residual) base
            info = rs[0]["info"]
            curves = [r["info"]["curve"] for r in rs]
            out[m]["rl"] = {
                "train_steps": int(np.mean([c[-1][0] for c in curves])),
                "search_steps": int(info.get("search_steps", 0)),
                "base": info.get("base"),
                "start_rms_m": float(np.mean([c[0][1] for c in curves])),
            }
    if "ppo" in out and "wilc-ga" in out:
        w, p = out["wilc-ga"], out["ppo"]
        out["headline"] = {
            "wilc_ga_final_rms_m": w["final_rms_m"][0],
            "ppo_final_rms_m": p["final_rms_m"][0],
            "wilc_eval_steps": w["eval_steps"][0],
            "ppo_train_steps": p["total_steps"][0],
            "ppo_steps_over_wilc_trial_steps": p["total_steps"][0] / w["eval_steps"][0],
            "ppo_steps_over_wilc_total_steps": p["total_steps"][0] / w["total_steps"][0],
            "wilc_beats_ppo": w["final_rms_m"][0] < p["final_rms_m"][0],
        }
    return out


def _median(values: list[int | None]) -> int | None:
    """Median over seeds; a seed that never reached the target counts as infinitely many."""
    v = sorted(np.inf if x is None else x for x in values)
    m = float(np.median(v))
    return None if not np.isfinite(m) else int(m)


def table(summary: Mapping[str, Any], target: float) -> str:
    """The results table (markdown)."""
    lines = [
        "| method | final RMS [mm] (mean ± std over seeds) | repeatable / non-rep. [mm] "
        "| IAE [mm s] | max abs e [mm] | u RMS / above 50 Hz "
        f"| env steps total (incl. tuning) | steps to RMS ≤ {target * 1e3:g} mm, median of seeds "
        "(w/o / with tuning) | wall [s] |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for m, s in summary.items():
        if m == "headline":
            continue
        reach = {
            k: _median([r[k] for r in s["steps_to_target"]])
            for k in ("without_tuning", "with_tuning")
        }

        def fmt(v: int | None) -> str:
            return f"{v:,}" if v is not None else "not reached"

        spread = f" ± {1e3 * s['final_rms_m'][1]:.3f}" if s["seeds"] >= 2 else ""
        d = s.get("diagnostics")
        split = (
            "–"
            if d is None
            else f"{1e3 * d['repeatable_rms_m']:.3f} / {1e3 * d['nonrepeatable_rms_m']:.3f}"
        )
        effort = "–" if d is None else f"{d['u_rms']:.3f} / {d['u_rms_above_high']:.3f}"
        lines.append(
            f"| {m} | {1e3 * s['final_rms_m'][0]:.3f}{spread} | {split} "
            f"| {1e3 * s['iae_m_s'][0]:.3f} | {1e3 * s['max_abs_e_m'][0]:.2f} | {effort} "
            f"| {s['total_steps'][0]:,.0f} | {fmt(reach['without_tuning'])} / "
            f"{fmt(reach['with_tuning'])} | {s['wall_s'][0]:.1f} |"
        )
    notes = []
    for m, s in summary.items():
        rl = s.get("rl") if m != "headline" else None
        if rl is None:
            continue
        base = rl["base"]
        where = ""
        if base is not None:
            alone = summary.get(base)
            where = f", residual on {base} (" + (
                f"{base} alone: {1e3 * alone['final_rms_m'][0]:.3f} mm)"
                if alone is not None
                else f"{base} alone not run here)"
            )
        search = (
            f", hyperparameter search {rl['search_steps']:,} steps (counted in the total)"
            if rl["search_steps"]
            else ""
        )
        notes.append(
            f"* {m}: trained {rl['train_steps']:,} env steps per seed{search}{where}; "
            f"{1e3 * rl['start_rms_m']:.3f} mm before training"
        )
    return "\n".join(lines + (["", *notes] if notes else []))


# ---- the run ----------------------------------------------------------------------------------
def write_json(path: Path, data: Mapping[str, Any]) -> None:
    """Write ``data`` as JSON atomically (a temporary file, then a rename): an interrupted
    write never leaves a half file behind."""
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(data, indent=1, default=_jsonable))
    os.replace(tmp, path)


def _jsonable(o: Any) -> Any:
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    return str(o)


def versions() -> dict[str, str]:
    """Versions of the packages a result depends on."""
    import gymnasium
    import numba
    import pywt
    import scipy

    out = {
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "gymnasium": gymnasium.__version__,
        "numba": numba.__version__,
        "pywavelets": pywt.__version__,
    }
    try:
        import stable_baselines3
        import torch

        out |= {"stable_baselines3": stable_baselines3.__version__, "torch": torch.__version__}
    except ImportError:
        pass
    return out


def git_commit() -> str | None:
    """The commit of the source tree, if it is a git checkout."""
    try:
        return (
            subprocess.run(
                ["git", "rev-parse", "HEAD"],
                capture_output=True,
                text=True,
                cwd=Path(__file__).resolve().parent,
                timeout=10,
                check=False,
            ).stdout.strip()
            or None
        )
    except (OSError, subprocess.SubprocessError):
        return None


#: what must match for ``--resume`` to continue a run (the rest - backend, workers, progress,
#: the output folder - does not change results)
RESUME_KEYS = ("methods", "seeds", "trials", "target_mm")


def as_tasks(tasks: Mapping[str, Task] | TrialConfig) -> dict[str, Task]:
    """The tasks of a run: a mapping name -> :class:`~pneumatic_gym.tasks.Task`, or one trial
    configuration (then named ``default`` if it is the default task, else ``custom``)."""
    if isinstance(tasks, TrialConfig):
        if tasks == TrialConfig():
            return {"default": suite.get("default")}
        return {"custom": custom_task(tasks)}
    out = dict(tasks)
    if not out:
        raise ValueError("a benchmark needs at least one task")
    for name, t in out.items():
        if not isinstance(t, Task):
            raise ValueError(f"task {name!r} must be a Task, got {type(t).__name__}")
    return out


def custom_task(config: TrialConfig, name: str = "custom") -> Task:
    """A user's trial configuration as a (dev) task of its own."""
    return Task(name, "custom", "a user's trial configuration", "dev", config)


def _meta(
    settings: BenchSettings,
    tasks: Mapping[str, Task],
    configs: Mapping[str, MethodConfig],
    argv: Sequence[str] | None,
) -> dict[str, Any]:
    return {
        "argv": list(argv if argv is not None else sys.argv[1:]),
        "settings": asdict(settings),
        "env_id": "PneumaticServo-v0",
        "tasks": {name: t.to_dict() for name, t in tasks.items()},
        "configs": {m: configs[m].to_dict() for m in settings.methods},
        "versions": versions(),
        "git_commit": git_commit(),
        "machine": platform.platform(),
        "cpus": os.cpu_count(),
    }


def upgrade(results: Mapping[str, Any]) -> dict[str, Any]:
    """A ``results.json`` of any schema in the current one (schema 1: one task, stored as
    ``meta.task``; its rows get that task's name; schemas 1-2: the stored sensors get the
    pressure fields at 0, the exact pressures those runs observed)."""
    res = copy.deepcopy(dict(results))
    schema = res.get("schema", 1)
    if schema >= SCHEMA:
        return res
    meta = res["meta"]
    if schema < 3:  # what those runs measured with: exact pressures (the fields are new)
        stored = [meta["task"]] if "task" in meta else []
        for t in meta.get("tasks", {}).values():
            stored += [c for c in (t["config"], t.get("tune_config")) if c is not None]
        for cfg in stored:
            cfg["sensor"].setdefault("pressure_noise_std", 0.0)
            cfg["sensor"].setdefault("pressure_resolution", 0.0)
        for t in meta.get("tasks", {}).values():
            t["fingerprint"] = TrialConfig.from_dict(t["config"]).fingerprint()
    if schema < 2:
        cfg = TrialConfig.from_dict(meta.pop("task"))
        meta.pop("task_fingerprint", None)
        # the default task of then had exact pressures: it keeps its name and its own config
        then = TrialConfig(sensor=dataclasses.replace(SensorParams(), pressure_noise_std=0.0))
        name = "default" if cfg == then else "custom"
        task = dataclasses.replace(suite.get("default"), config=cfg) if cfg == then else None
        meta["tasks"] = {name: (task or custom_task(cfg)).to_dict()}
        for row in res["runs"]:
            row.setdefault("task", name)
    res["schema"] = SCHEMA
    return res


def resume_mismatches(
    stored: Mapping[str, Any],
    settings: BenchSettings,
    tasks: Mapping[str, Task] | TrialConfig,
    configs: Mapping[str, MethodConfig],
) -> list[str]:
    """What differs between a stored run's ``results.json`` and the current settings (empty:
    the run can be resumed). Compares the run settings of :data:`RESUME_KEYS`, the tasks (names
    and both configurations), every method's configuration and the git commit."""
    meta = upgrade(stored).get("meta", {})
    now = _meta(settings, as_tasks(tasks), configs, None)
    out = []
    for key in RESUME_KEYS:
        a, b = meta.get("settings", {}).get(key), now["settings"][key]
        if (list(a) if isinstance(a, (list, tuple)) else a) != (
            list(b) if isinstance(b, (list, tuple)) else b
        ):
            out.append(f"{key}: stored {a!r}, now {b!r}")
    old_tasks = meta.get("tasks", {})
    if list(old_tasks) != list(now["tasks"]):
        out.append(f"tasks: stored {list(old_tasks)}, now {list(now['tasks'])}")
    for name, t in now["tasks"].items():
        old = old_tasks.get(name)
        if old is None:
            continue
        for part in ("config", "tune_config"):
            new_part = json.loads(json.dumps(t[part]))
            if old.get(part) != new_part:
                diff = sorted(
                    k for k in (new_part or {}) if (old.get(part) or {}).get(k) != new_part[k]
                )
                out.append(f"task {name} {part}: differs in {', '.join(diff) or 'its fields'}")
    for m, cfg in now["configs"].items():
        old = meta.get("configs", {}).get(m)
        if old != cfg:
            fields = sorted(k for k in cfg if old is None or old.get(k) != cfg[k])
            out.append(f"{m} configuration: differs in {', '.join(fields)}")
    if meta.get("git_commit") != now["git_commit"]:
        out.append(f"git commit: stored {meta.get('git_commit')}, now {now['git_commit']}")
    return out


def _save_record(out: Path, method: str, rec: TrialRecord) -> None:
    """The reported evaluation trial of seed 0 as ``trial_<method>.npz`` (for the plots and for
    users; no pickle)."""
    arrays = {
        "t": rec.t,
        "y_ref": rec.y_ref,
        "y_true": rec.y_true[0],
        "y_meas": rec.y_meas[0],
        "u": rec.u[0],
        "trial": np.array(rec.trial),
        **{f"effort_{k}": v[0] for k, v in rec.efforts.items()},
    }
    tmp = out / f".trial_{method}.tmp.npz"
    np.savez(tmp, **arrays)
    os.replace(tmp, out / f"trial_{method}.npz")


def load_record(path: Path) -> TrialRecord:
    """A trial saved by the benchmark (``trial_<method>.npz``) as a one-plant TrialRecord."""
    with np.load(path, allow_pickle=False) as z:
        efforts = {k[len("effort_") :]: z[k][None] for k in z.files if k.startswith("effort_")}
        y_ref, y_true = z["y_ref"], z["y_true"][None]
        e = y_ref[1:] - y_true[0, 1:]
        rms = np.array([np.sqrt(np.mean(e**2))])
        return TrialRecord(
            int(z["trial"]),
            z["t"],
            y_ref,
            y_true,
            z["y_meas"][None],
            z["u"][None],
            efforts,
            rms,
            rms,
        )


class _Interrupt:
    """Ctrl-C during a run: remember it (so an error it causes inside compiled code or a worker
    is not reported as a failed unit) and raise KeyboardInterrupt as usual."""

    def __init__(self) -> None:
        self.seen = False
        self._old: Any = None
        self._old_term: Any = None

    def __enter__(self) -> _Interrupt:
        import signal
        import threading

        if threading.current_thread() is threading.main_thread():
            self._old = signal.signal(signal.SIGINT, self._handle)
            # a plain `kill` stops the run the same way (results kept, workers stopped)
            self._old_term = signal.signal(signal.SIGTERM, self._handle)
        return self

    def _handle(self, signum: int, frame: Any) -> None:
        self.seen = True
        raise KeyboardInterrupt

    def __exit__(self, *exc: Any) -> None:
        import signal

        if self._old is not None:
            signal.signal(signal.SIGINT, self._old)
            signal.signal(signal.SIGTERM, self._old_term)


#: relative cost of a unit per trial sample, to start the longest units first
_COST = {
    "wilc-ga": 8.0,
    "q-ilc": 4.0,
    "p-ilc": 2.5,
    "zn-pid": 2.0,
    "grid-pid": 2.0,
    "ppo": 100.0,
    "ppo-residual": 110.0,
}


def record_task(tasks: Sequence[str]) -> str:
    """The task whose seed-0 evaluation trials are saved (``trial_<method>.npz``, the tracking
    plots): ``default`` when it runs, else the first."""
    return "default" if "default" in tasks else tasks[0]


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
    :func:`resume_mismatches` first). Returns the results; ``results["complete"]`` is False
    after Ctrl-C or a failed unit (``results["interrupted"]`` tells which)."""
    from agents import methods
    from agents.executor import UnitFailed, caused_by_interrupt, make_executor

    tasks = as_tasks(tasks)
    out = Path(settings.out)
    out.mkdir(parents=True, exist_ok=True)
    path = out / "results.json"
    results: dict[str, Any] = {
        "schema": SCHEMA,
        "meta": _meta(settings, tasks, configs, argv),
        "runs": [],
        "complete": False,
    }
    if resume:
        stored = upgrade(json.loads(path.read_text()))
        results["runs"] = list(stored.get("runs", []))
        results["meta"]["resumed_from_argv"] = stored.get("meta", {}).get("argv")
    done = {(r["task"], r["method"], r["seed"]) for r in results["runs"]}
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
        )
        for name, t in tasks.items()
        for seed in range(settings.seeds)
        for m in settings.methods
        if methods.get(m).applies(t.config)
    ]
    order = {(u.task_name, u.method, u.seed): i for i, u in enumerate(every)}
    units = [u for u in every if (u.task_name, u.method, u.seed) not in done]
    if (settings.workers or 1) > 1 or settings.backend == "ray":
        # the longest units first, so the last ones to finish are short (the pool stays busy)
        units.sort(key=lambda u: -_COST.get(u.method, 1.0) * u.task.n_steps)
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
                    _save_record(out, row["method"], rec)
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


def summarize_run(results: Mapping[str, Any]) -> dict[str, Any]:
    """Per task, :func:`summarize` of its rows: ``{task: {method: ...}}``."""
    meta = results["meta"]
    st = meta["settings"]
    target = st["target_mm"] * 1e-3
    return {
        name: summarize([r for r in results["runs"] if r["task"] == name], target, st["methods"])
        for name in meta["tasks"]
    }


def write_report(results: Mapping[str, Any], out: Path) -> None:
    """``results.md`` and the plots of a run folder from its results (and saved trials)."""
    from agents.plots import bench_plots, suite_plots

    results = upgrade(results)
    meta = results["meta"]
    st = meta["settings"]
    target = st["target_mm"] * 1e-3
    (out / "results.md").write_text(report(results) + "\n")
    records = {
        m: load_record(out / f"trial_{m}.npz")
        for m in st["methods"]
        if (out / f"trial_{m}.npz").is_file()
    }
    keep = record_task(list(meta["tasks"]))
    rows = [r for r in results["runs"] if r["task"] == keep]
    if rows:
        bench_plots(rows, records, out, st["methods"], target)
    if len(meta["tasks"]) > 1 and results["runs"]:
        suite_plots(results, out)


def report(results: Mapping[str, Any]) -> str:
    """The run's ``results.md``: what ran (settings, seeds, commit), the suite tables when it
    ran several tasks, then per task its headline and table."""
    from agents.suite import suite_markdown

    results = upgrade(results)
    meta = results["meta"]
    st = meta["settings"]
    target = st["target_mm"] * 1e-3
    summary = summarize_run(results)
    state = (
        "complete"
        if results.get("complete")
        else "INTERRUPTED (partial)"
        if results.get("interrupted")
        else "FAILED (partial)"
        if results.get("failed")
        else "running"
    )
    tasks = meta["tasks"]
    lines = [
        "# Benchmark run",
        "",
        f"* status: {state}; {len(results['runs'])} (task, method, seed) units finished",
        f"* command: `pneumatic-servo bench {' '.join(meta['argv'])}`",
        f"* methods: {', '.join(st['methods'])}; seeds 0..{st['seeds'] - 1}; "
        f"{st['trials']} evaluation trials (RMS of the true position, eq.(22))",
        f"* tasks: {', '.join(tasks)}",
        f"* commit {meta.get('git_commit') or 'unknown'}; {meta['machine']}, {meta['cpus']} CPUs",
        "",
    ]
    if len(tasks) > 1 and results["runs"]:
        lines += ["## The suite", "", suite_markdown(results), ""]
    for name, t in tasks.items():
        rows = [r for r in results["runs"] if r["task"] == name]
        if len(tasks) > 1:
            lines += [f"## {name} ({t['split']}): {t['purpose']}", ""]
        lines += [
            f"* task {name}, fingerprint {t['fingerprint']}: {_task_line(t['config'])}; "
            f"{t['protocol']}",
            "",
        ]
        task_summary = summary.get(name, {})
        if "headline" in task_summary:
            h = task_summary["headline"]
            ppo_train = next((r["tuning_steps"] for r in rows if r["method"] == "ppo"), None)
            lines += [
                f"**Headline:** WILC (GA rules) after {st['trials']} trials "
                f"{1e3 * h['wilc_ga_final_rms_m']:.3f} mm; PPO after {ppo_train:,} training env "
                f"steps {1e3 * h['ppo_final_rms_m']:.3f} mm "
                f"({h['ppo_steps_over_wilc_trial_steps']:.0f}× WILC's trial steps, "
                f"{h['ppo_steps_over_wilc_total_steps']:.2f}× its total with tuning).",
                "",
            ]
        lines += [table(task_summary, target), ""]
    return "\n".join(lines).rstrip()


def _task_line(task: Mapping[str, Any]) -> str:
    ref = task["reference"] if isinstance(task["reference"], str) else "array"
    n = task["duration"] / task["dt"] if isinstance(task["reference"], str) else None
    steps = f", {n:.0f} steps" if n is not None else ""
    kwargs = f" {task['reference_kwargs']}" if task["reference_kwargs"] else ""
    return (
        f"reference {ref}{kwargs}, {task['duration']:g} s at dt = "
        f"{task['dt']:g} s{steps}, sensor noise {1e6 * task['sensor']['noise_std']:g} µm"
        + (", randomized plant" if task["randomize"] else "")
    )
