"""A run's results: the ``results.json`` schema, its upgrade, the per-method summary, the resume
check and the saved evaluation trials.

Per method and seed a row holds the RMS per trial (eq.(22), true position), final RMS, IAE and
max |e| of the final trial, env steps (evaluation trials; and the total with all tuning), trials
and wall time; :func:`summarize` takes the mean and std over seeds and makes the headline: the
best wavelet-ILC row against the best RL row, and the best row overall (a row with model access,
an oracle, is never one of them).
"""

from __future__ import annotations

import copy
import dataclasses
import json
import os
import platform
import sys
import zipfile
from collections.abc import Mapping, Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from agents import methods
from agents.core.agent import TrialRecord
from agents.core.io import save_npz
from agents.core.provenance import git_commit, versions
from agents.core.settings import MethodConfig
from pneumatic_gym import tasks as suite
from pneumatic_gym.config import TrialConfig
from pneumatic_gym.params import SensorParams
from pneumatic_gym.tasks import Task

__all__ = [
    "CONSTRAINT_MAXIMA",
    "CONSTRAINT_MEANS",
    "RESUME_KEYS",
    "SCHEMA",
    "as_tasks",
    "constraint_summary",
    "custom_task",
    "headline",
    "load_record",
    "read_results",
    "resume_mismatches",
    "row_family",
    "run_meta",
    "save_record",
    "steps_to_target",
    "summarize",
    "summarize_run",
    "upgrade",
]

#: the results.json schema: 2 = several tasks (``meta.tasks``, a ``task`` per row); 3 = the
#: sensor block has pressure noise (older runs were made with exact pressures); 4 = a row's
#: budget is what its envs took, a design-time search beside it (older RL rows had their
#: search, ``info["search_steps"]``, in ``tuning_steps``)
SCHEMA = 4


# ---- summary ----------------------------------------------------------------------------------
def row_family(row: Mapping[str, Any]) -> tuple[str, bool]:
    """A result row's family and whether it has model access (an oracle).

    Rows of newer runs carry ``family`` and ``model_access``; for older ones they come from the
    registry by the row's method name, and a name no longer registered is family ``other``
    without model access.

    Args:
        row: a row of ``results.json``'s ``runs``.

    Returns:
        ``(family, model_access)``.
    """
    family, access = row.get("family"), row.get("model_access")
    if family is None or access is None:
        try:
            spec = methods.get(row["method"])
        except ValueError:
            family, access = family or "other", bool(access)
        else:
            family = spec.family if family is None else family
            access = spec.model_access if access is None else access
    return str(family), bool(access)


def steps_to_target(row: Mapping[str, Any], target: float) -> dict[str, int | None]:
    """Env steps to first reach RMS ≤ target [m], without and with the tuning budget.

    A trial-based row reaches it in its k-th evaluation trial (the first at or below the target
    if it learns between trials, else the first trial if any is): k trials' steps, and with
    tuning those plus its tuning steps. An RL row reaches it at the first point of its training
    curve at or below the target, after s training env steps; that RMS is measured on a trial, so
    without tuning it is s plus one trial's steps, and with tuning that plus its base loop's
    tuning (``info["base_steps"]``; a design-time search is not a row's tuning). An RL
    row whose curve never reaches the target but whose evaluation trials do reaches it there: its
    whole training plus those trials' steps (with tuning: its tuning steps plus those).

    Args:
        row: a row of ``results.json``'s ``runs`` (its ``rms_per_trial_m`` [m],
            ``n_steps_per_trial``, ``tuning_steps``, ``learns_between_trials`` and ``info``,
            with an RL row's training ``curve`` of (training env steps, RMS [m]) pairs).
        target: the RMS to reach [m].

    Returns:
        ``{"without_tuning", "with_tuning"}``: env steps, both None when neither the curve nor
        any evaluation trial reaches the target.
    """
    n = row["n_steps_per_trial"]
    rms = np.asarray(row["rms_per_trial_m"])
    k = None
    if np.any(rms <= target):
        k = int(np.argmax(rms <= target)) + 1 if row["learns_between_trials"] else 1
    if "curve" in row["info"]:  # an RL row: its training curve (training env steps, RMS)
        info = row["info"]
        extra = int(info.get("base_steps", 0))
        hits = [s for s, r in info["curve"] if r <= target]
        if hits:
            first = int(hits[0]) + n
            return {"without_tuning": first, "with_tuning": first + extra}
        if k is not None:
            trained = row["tuning_steps"] - extra
            return {"without_tuning": trained + k * n, "with_tuning": row["tuning_steps"] + k * n}
        return {"without_tuning": None, "with_tuning": None}
    if k is None:
        return {"without_tuning": None, "with_tuning": None}
    return {"without_tuning": k * n, "with_tuning": k * n + row["tuning_steps"]}


#: the constraint figures a row's ``constraints`` holds: per-trial means (averaged over
#: seeds), then maxima (the worst seed)
CONSTRAINT_MEANS = ("violations_per_trial", "impacts_per_trial", "cost_per_trial")
CONSTRAINT_MAXIMA = ("max_impact_energy_j", "peak_speed_m_s", "peak_pressure_pa")


def constraint_summary(rows: Sequence[Mapping[str, float]]) -> dict[str, float]:
    """The constraint figures of several rows (seeds, or a split's tasks and seeds): the mean of
    the per-trial counts and costs, the maximum of the peaks (a rating is broken by the worst
    case, not the mean).

    Args:
        rows: each a row's ``constraints`` (:func:`agents.core.evaluate.constraint_metrics`),
            at least one.

    Returns:
        :data:`CONSTRAINT_MEANS` as means and :data:`CONSTRAINT_MAXIMA` as maxima over ``rows``.
    """
    out = {k: float(np.mean([r[k] for r in rows])) for k in CONSTRAINT_MEANS}
    out.update({k: float(np.max([r[k] for r in rows])) for k in CONSTRAINT_MAXIMA})
    return out


def summarize(
    rows: Sequence[Mapping[str, Any]], target: float, order: Sequence[str]
) -> dict[str, Any]:
    """Mean and std over seeds per method (in ``order``), with its family and model access
    (:func:`row_family`), and the rows' ``"headline"`` (:func:`headline`) when a row without
    model access ran.

    Args:
        rows: the rows of one task (``results.json``'s ``runs``), one per (method, seed); the
            seeds of a method must have run the same number of trials.
        target: the RMS target of :func:`steps_to_target` [m].
        order: the method names, in the summary's order; a method without rows is left out, a
            row of a method not named is ignored.

    Returns:
        Per method: ``family``, ``model_access``, ``seeds``, ``[mean, std]`` over seeds of
        ``final_rms_m`` [m], ``iae_m_s`` [m s], ``max_abs_e_m`` [m], ``total_steps``,
        ``eval_steps`` and ``wall_s`` [s]; ``diagnostics`` (the seeds' mean of the repeatable /
        non-repeatable RMS [m] and the effort RMS [-]; None when a seed has none),
        ``constraints`` (:func:`constraint_summary` of the seeds; None when a seed has none),
        ``rms_curve_mean_m`` (mean RMS per trial [m]), ``steps_to_target`` (one entry per
        seed) and, for an RL row, ``rl`` (``train_steps``, ``search_steps``, ``base``,
        ``start_rms_m`` [m]). Then ``"headline"`` when :func:`headline` finds one.
    """
    out: dict[str, Any] = {}
    for m in order:
        rs = [r for r in rows if r["method"] == m]
        if not rs:
            continue

        def stat(key: str, rs: list[Mapping[str, Any]] = rs) -> list[float]:
            v = np.array([r[key] for r in rs], dtype=float)
            return [float(v.mean()), float(v.std())]

        diag = [r.get("diagnostics") for r in rs]
        cons = [r.get("constraints") for r in rs]
        family, access = row_family(rs[0])
        out[m] = {
            "family": family,
            "model_access": access,
            "diagnostics": None
            if any(d is None for d in diag)
            else {
                key: float(np.mean([d[key] for d in diag]))
                for key in ("repeatable_rms_m", "nonrepeatable_rms_m", "u_rms", "u_rms_above_high")
            },
            "constraints": None if any(c is None for c in cons) else constraint_summary(cons),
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
    head = headline(out)
    if head is not None:
        out["headline"] = head
    return out


def headline(summary: Mapping[str, Any]) -> dict[str, Any] | None:
    """The project's question on one task's summary: the best wavelet-ILC row (family ``wilc``)
    against the best RL row (family ``rl``), the ratio of their final RMS, and the best row
    overall; rows with model access (an oracle) are never picked, only listed.

    Args:
        summary: per method, what :func:`summarize` makes of its rows (a ``"headline"`` key in it
            is ignored).

    Returns:
        ``best_wilc``, ``best_rl``, ``best`` (each ``{"method", "family", "final_rms_m",
        "total_steps"}`` or None), ``rl_over_wilc`` (the best RL row's final RMS over the best
        WILC row's, or None), ``model_access`` (``{method: final RMS [m]}`` of the rows left out);
        and, when ``wilc-ga`` and ``ppo`` both ran, the older WILC-GA-vs-PPO keys. None when no row
        without model access ran.
    """
    rows = {m: s for m, s in summary.items() if m != "headline"}
    fair = {m: s for m, s in rows.items() if not s["model_access"]}
    if not fair:
        return None

    def rms(m: str) -> float:
        v = float(fair[m]["final_rms_m"][0])
        return v if np.isfinite(v) else np.inf  # a diverged row is never the best

    def best(family: str | None) -> dict[str, Any] | None:
        names = [m for m, s in fair.items() if family is None or s["family"] == family]
        if not names:
            return None
        m = min(names, key=rms)
        s = fair[m]
        return {
            "method": m,
            "family": s["family"],
            "final_rms_m": s["final_rms_m"][0],
            "total_steps": s["total_steps"][0],
        }

    w, r = best("wilc"), best("rl")
    out: dict[str, Any] = {
        "best_wilc": w,
        "best_rl": r,
        "rl_over_wilc": None if w is None or r is None else r["final_rms_m"] / w["final_rms_m"],
        "best": best(None),
        "model_access": {m: s["final_rms_m"][0] for m, s in rows.items() if s["model_access"]},
    }
    if "ppo" in fair and "wilc-ga" in fair:  # the paper's pair, as older summaries had it
        wg, p = fair["wilc-ga"], fair["ppo"]
        out |= {
            "wilc_ga_final_rms_m": wg["final_rms_m"][0],
            "ppo_final_rms_m": p["final_rms_m"][0],
            "wilc_eval_steps": wg["eval_steps"][0],
            "ppo_train_steps": p["total_steps"][0],
            "ppo_steps_over_wilc_trial_steps": p["total_steps"][0] / wg["eval_steps"][0],
            "ppo_steps_over_wilc_total_steps": p["total_steps"][0] / wg["total_steps"][0],
            "wilc_beats_ppo": wg["final_rms_m"][0] < p["final_rms_m"][0],
        }
    return out


#: what must match for ``--resume`` to continue a run (the rest - backend, workers, progress,
#: the output folder - does not change results)
RESUME_KEYS = ("methods", "seeds", "seed_start", "trials", "target_mm")
#: the value of a resume key that runs stored before the key existed had
RESUME_DEFAULTS = {"seed_start": 0}


def as_tasks(tasks: Mapping[str, Task] | TrialConfig) -> dict[str, Task]:
    """The tasks of a run: a mapping name -> :class:`~pneumatic_gym.tasks.Task`, or one trial
    configuration (then named ``default`` if it is the default task, else ``custom``).

    Args:
        tasks: name -> task, or one trial configuration: the default one gives the suite's
            ``default`` task, any other a :func:`custom_task`.

    Returns:
        A new dict name -> :class:`~pneumatic_gym.tasks.Task`.

    Raises:
        ValueError: an empty mapping, a value that is not a
            :class:`~pneumatic_gym.tasks.Task`, or a custom configuration whose reference the
            valve cannot follow.
    """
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
    """A user's trial configuration as a (dev) task of its own.

    Args:
        config: the trial configuration, tuned and evaluated on (no separate tuning one).
        name: the task's name.

    Returns:
        The :class:`~pneumatic_gym.tasks.Task`, family ``custom``, split ``dev``.

    Raises:
        ValueError: the reference of ``config`` is faster than the valve can feed.
    """
    return Task(name, "custom", "a user's trial configuration", "dev", config)


def run_meta(
    settings: Any,
    tasks: Mapping[str, Task],
    configs: Mapping[str, MethodConfig],
    argv: Sequence[str] | None,
) -> dict[str, Any]:
    """The ``meta`` block of a run's ``results.json``: what ran and where.

    Args:
        settings: the run's :class:`~agents.bench.runner.BenchSettings` (a dataclass with
            ``methods``), stored as a dict.
        tasks: the run's tasks by name (as :func:`as_tasks` makes them).
        configs: each method's configuration, at least those of ``settings.methods``.
        argv: the command line to store (None: ``sys.argv[1:]``).

    Returns:
        ``argv``, ``settings``, ``env_id``, ``tasks`` (each task as plain data), ``configs``
        (those of ``settings.methods``), ``versions``, ``git_commit`` (None outside a git
        checkout), ``machine`` and ``cpus``.

    Raises:
        TypeError: ``settings`` is not a dataclass instance.
        KeyError: ``configs`` lacks a method of ``settings.methods``.
    """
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
    pressure fields at 0, the exact pressures those runs observed; schemas 1-3: an RL row's
    design-time search, ``info["search_steps"]``, leaves its ``tuning_steps`` and
    ``total_steps``, and its training's evaluation trials, which those runs did not count,
    join them: one trial per point of its curve, three with trial memory, as the rig counts
    them now, recorded as ``info["eval_steps"]``).

    Args:
        results: a run's results as read from ``results.json``; not modified. One of the
            current schema (or a newer one) is returned as a copy, unchanged.

    Returns:
        A deep copy in schema :data:`SCHEMA` (from an older one: the tasks' fingerprints
            recomputed).

    Raises:
        KeyError: an older schema's results without the parts it upgrades (``meta``, its task
            or tasks, ``runs``).
        ValueError: a stored configuration that
            :meth:`~pneumatic_gym.config.TrialConfig.from_dict` rejects (:func:`read_results`
            turns both into a ValueError naming the file).
    """
    res = copy.deepcopy(dict(results))
    schema = res.get("schema", 1)
    if schema >= SCHEMA:
        return res
    if schema < 4:  # the rig's rule: the search beside the budget, the evaluations in it
        for row in res.get("runs", []):
            info = row.get("info", {})
            search = int(info.get("search_steps", 0) or 0)
            evals = 0
            if "curve" in info and "eval_steps" not in info:  # one trial per curve point
                trials = 3 if row.get("config", {}).get("rl_memory", 0) > 0 else 1
                evals = len(info["curve"]) * trials * int(row["n_steps_per_trial"])
                info["eval_steps"] = evals
            for key in ("tuning_steps", "total_steps"):
                if key in row:
                    row[key] += evals - search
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
    settings: Any,
    tasks: Mapping[str, Task] | TrialConfig,
    configs: Mapping[str, MethodConfig],
) -> list[str]:
    """What differs between a stored run's ``results.json`` and the current settings (empty:
    the run can be resumed). Compares the run settings of :data:`RESUME_KEYS`, the tasks (names
    and both configurations), every method's configuration and the git commit.

    Args:
        stored: the run folder's results (``results.json``, any schema: :func:`upgrade`).
        settings: the current :class:`~agents.bench.runner.BenchSettings`.
        tasks: the current tasks, as :func:`as_tasks` takes them.
        configs: the current configuration of each method of ``settings.methods``.

    Returns:
        One line per difference (e.g. ``"trials: stored 8, now 10"``); empty when none.

    Raises:
        ValueError: ``tasks`` is no valid set of tasks (:func:`as_tasks`).
    """
    meta = upgrade(stored).get("meta", {})
    now = run_meta(settings, as_tasks(tasks), configs, None)
    out = []
    for key in RESUME_KEYS:
        a, b = meta.get("settings", {}).get(key, RESUME_DEFAULTS.get(key)), now["settings"][key]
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


def save_record(out: Path, method: str, rec: TrialRecord) -> None:
    """The reported evaluation trial of seed 0 as ``trial_<method>.npz`` (for the plots and for
    users; no pickle).

    Only its plant 0 is saved: ``t``, ``y_ref``, ``y_true``, ``y_meas`` (float64[N+1] [m]),
    ``u`` (float64[N]), ``trial`` and each effort as ``effort_<name>`` (float64[N]).

    Args:
        out: the run folder (it must exist).
        method: the row's name, in the file name.
        rec: the trial to save (the caller picks seed 0's last evaluation trial).
    """
    arrays = {
        "t": rec.t,
        "y_ref": rec.y_ref,
        "y_true": rec.y_true[0],
        "y_meas": rec.y_meas[0],
        "u": rec.u[0],
        "trial": np.array(rec.trial),
        **{f"effort_{k}": v[0] for k, v in rec.efforts.items()},
    }
    save_npz(out / f"trial_{method}.npz", arrays)


def load_record(path: Path) -> TrialRecord:
    """A trial saved by the benchmark (``trial_<method>.npz``) as a one-plant TrialRecord.

    The file holds no RMS: it is recomputed from the true position (eq.(22), samples 1…N), and
    that value is stored as both ``rms_true`` and ``rms_meas``.

    Args:
        path: the ``.npz`` file written by :func:`save_record`.

    Returns:
        The :class:`~agents.core.agent.TrialRecord` with B = 1.

    Raises:
        ValueError: the file is missing, truncated, not an ``.npz`` or lacks one of the arrays
            :func:`save_record` writes (the message names the file).
    """
    try:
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
    except (OSError, EOFError, KeyError, ValueError, zipfile.BadZipFile) as exc:
        raise ValueError(
            f"{path} is not a readable saved trial ({type(exc).__name__}: {exc})"
        ) from None


def summarize_run(results: Mapping[str, Any]) -> dict[str, Any]:
    """Per task, :func:`summarize` of its rows: ``{task: {method: ...}}``.

    Args:
        results: a run's results in the current schema (:func:`upgrade`): the target
            (``target_mm`` [mm]) and the method order come from ``meta.settings``.

    Returns:
        Per task of ``meta.tasks``: the :func:`summarize` of its rows (with a ``"headline"``
            when it has one).
    """
    meta = results["meta"]
    st = meta["settings"]
    target = st["target_mm"] * 1e-3
    return {
        name: summarize([r for r in results["runs"] if r["task"] == name], target, st["methods"])
        for name in meta["tasks"]
    }


def read_results(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Read a run's ``results.json`` in the current schema.

    Args:
        path: the ``results.json`` file, or the run folder holding it.

    Returns:
        The upgraded results.

    Raises:
        ValueError: the file is missing, not JSON, or not a benchmark's results (the message
            names the file).
    """
    p = Path(path)
    if p.is_dir():
        p = p / "results.json"
    try:
        data = json.loads(p.read_text())
    except FileNotFoundError:
        raise ValueError(f"{p} does not exist (not a run folder)") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(f"{p} cannot be read as JSON: {exc}") from None
    if not isinstance(data, dict) or "meta" not in data or "runs" not in data:
        raise ValueError(f"{p} is not a benchmark's results.json (no meta and runs)")
    try:
        return upgrade(data)
    except (KeyError, TypeError, ValueError) as exc:
        raise ValueError(f"{p} is not a readable benchmark results file: {exc!r}") from None
