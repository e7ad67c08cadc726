"""The run's report: ``results.md`` (settings, the headline, the results table with its columns
defined) and the plots, made from ``results.json`` and the saved trials alone."""

from __future__ import annotations

import shlex
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from agents.bench.aggregate import CONSTRAINT_HEADER, constraint_cells, suite_markdown
from agents.bench.plots import bench_plots, suite_plots
from agents.bench.results import load_record, summarize_run, upgrade
from agents.core.diagnosis import HIGH_HZ
from agents.core.io import write_text

__all__ = ["column_notes", "headline_line", "record_task", "report", "table", "write_report"]


def _median(values: list[int | None]) -> int | None:
    """Median over seeds; a seed that never reached the target counts as infinitely many."""
    v = sorted(np.inf if x is None else x for x in values)
    m = float(np.median(v))
    return None if not np.isfinite(m) else int(m)


def table(summary: Mapping[str, Any], target: float) -> str:
    """The results table (markdown); a row with model access (an oracle) is marked so.

    Lengths are shown in mm; below the table, one note per RL row (its training budget, its
    hyperparameter search and its residual base).

    Args:
        summary: one task's summary (:func:`agents.bench.results.summarize`; its
            ``"headline"`` key is skipped).
        target: the RMS target of the steps-to-target column [m].

    Returns:
        The markdown table (its header only when ``summary`` has no rows).
    """
    shown = any(s.get("constraints") for m, s in summary.items() if m != "headline")
    cons_head = f"| {CONSTRAINT_HEADER} " if shown else ""
    lines = [
        "| method | final RMS [mm] (mean ± std over seeds) | repeatable / non-rep. [mm] "
        f"| IAE [mm s] | max abs e [mm] | u RMS / above 50 Hz {cons_head}"
        f"| env steps total (incl. tuning) | steps to RMS ≤ {target * 1e3:g} mm, median of seeds "
        "(w/o / with tuning) | wall [s] |",
        "|---|" + "---:|" * (12 if shown else 8),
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
        safety = f"{constraint_cells(s.get('constraints'))} | " if shown else ""
        name = f"{m} (model access)" if s.get("model_access") else m
        lines.append(
            f"| {name} | {1e3 * s['final_rms_m'][0]:.3f}{spread} | {split} "
            f"| {1e3 * s['iae_m_s'][0]:.3f} | {1e3 * s['max_abs_e_m'][0]:.2f} | {effort} | {safety}"
            f"{s['total_steps'][0]:,.0f} | {fmt(reach['without_tuning'])} / "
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
            f", its hyperparameters from a design-time search of {rl['search_steps']:,} steps "
            "(beside the budget, not in it: docs/ledger.md)"
            if rl["search_steps"]
            else ""
        )
        notes.append(
            f"* {m}: trained {rl['train_steps']:,} env steps per seed{search}{where}; "
            f"{1e3 * rl['start_rms_m']:.3f} mm before training"
        )
    return "\n".join(lines + (["", *notes] if notes else []))


def headline_line(h: Mapping[str, Any], seeds: int) -> str:
    """The headline of :func:`agents.bench.results.headline` as one markdown line: the best
    wavelet-ILC row against the best RL row with the ratio of their final RMS, and the best row
    overall; rows with model access are named as left out.

    Args:
        h: one task's headline (:func:`agents.bench.results.headline`, not None).
        seeds: the run's number of seeds (above 1 the line says the values are means).

    Returns:
        The markdown line (lengths in mm).
    """

    def row(e: Mapping[str, Any]) -> str:
        return f"`{e['method']}` {1e3 * e['final_rms_m']:.3f} mm"

    w, r = h["best_wilc"], h["best_rl"]
    if w is not None and r is not None:
        ratio = h["rl_over_wilc"]
        steps = r["total_steps"] / w["total_steps"]
        vs = (
            f"best wavelet ILC {row(w)} against best RL {row(r)}: the RL row's final RMS is "
            f"{ratio:.3g}× the WILC row's, with {steps:.3g}× its env steps "
            f"({r['total_steps']:,.0f} against {w['total_steps']:,.0f}, tuning included)"
        )
    elif w is not None:
        vs = f"best wavelet ILC {row(w)}; no RL row ran"
    elif r is not None:
        vs = f"best RL {row(r)}; no wavelet-ILC row ran"
    else:
        vs = "no wavelet-ILC and no RL row ran"
    b = h["best"]
    best = f"**Best row:** {row(b)} ({b['family']})"
    left = ""
    if h["model_access"]:
        left = (
            " Left out, with model access (it reads the true plant): "
            + ", ".join(f"`{m}` {1e3 * v:.3f} mm" for m, v in h["model_access"].items())
            + "."
        )
    over = f" (means over {seeds} seeds)" if seeds > 1 else ""
    return f"**WILC vs RL{over}:** {vs}. {best}.{left}"


def column_notes(
    summary: Mapping[str, Any], target: float, trials: int, pooled: Sequence[int]
) -> str:
    """What each column of :func:`table` is (markdown): ``trials`` evaluation trials per seed, the
    split and the effort pooled over the last ``pooled`` of them (one count per row).

    Args:
        summary: one task's summary (:func:`agents.bench.results.summarize`): a note on model
            access is added when a row has it.
        target: the RMS target of the steps-to-target column [m].
        trials: evaluation trials per (method, seed).
        pooled: per row, how many of the last trials its diagnostics pooled (shown as one
            number, a range, or ``K`` when empty).

    Returns:
        The markdown list, one item per column.
    """
    ks = sorted(set(pooled))
    k = "K" if not ks else str(ks[0]) if len(ks) == 1 else f"{ks[0]}–{ks[-1]}"
    lines = [
        "Columns:",
        "",
        f"* **final RMS**: RMS of the true tracking error y_d − x_p (eq.(22)) over evaluation "
        f"trial {trials}, the last; mean ± std over seeds (± only with two seeds or more).",
        f"* **repeatable / non-rep.**: a split of the last {k} evaluation trials pooled: the "
        f"repeatable part is their mean error (what learning could still remove), the "
        f"non-repeatable part the rest (noise, disturbances, the learner's changes between "
        f"trials). They add in quadrature to the RMS of those {k} trials pooled "
        f"(repeatable² + non-rep.² = pooled RMS²), so they do not add up to the final RMS, "
        f"which is of one trial.",
        "* **IAE**, **max abs e**: of the true error over the last evaluation trial.",
        f"* **u RMS / above {HIGH_HZ:g} Hz**: the applied valve command u (dimensionless, in "
        f"[-1, 1]) over the same {k} trials: its RMS, and the RMS of its part above "
        f"{HIGH_HZ:g} Hz (chatter). On the force loop too it is the valve command, not the force "
        f"demand in N.",
        "* **env steps total (incl. tuning)**: every env step of the row per seed: its tuning "
        "(ZN scans, model identification, grid or GA search, PPO's training, a residual "
        f"policy's base loop) and its {trials} evaluation trials; design-time searches are "
        "beside it (docs/ledger.md).",
        f"* **steps to RMS ≤ {target * 1e3:g} mm**: env steps until a trial first has RMS at or "
        "below the target; without tuning: the evaluation trials up to and including it (an RL "
        "row: its training env steps up to the first evaluation that reached it, plus that "
        "trial), with tuning: plus the tuning budget (an RL row: its hyperparameter search and "
        "base loop). Median over seeds; a seed that never reaches it counts as never.",
        "* **wall**: wall-clock time of the row per seed (tuning and evaluation), mean over seeds.",
    ]
    if any(s.get("constraints") for m, s in summary.items() if m != "headline"):
        lines.insert(
            -3,
            "* **violations / impacts per trial**, **max impact**, **peak speed**, **peak "
            "pressure**: how the row treats the hardware, from the env's constraint values of "
            f"the true state (docs/env.md) over all {trials} evaluation trials: the steps with a "
            "limit exceeded (cost > 0) and the steps with an end-cap contact, per trial (mean "
            "over seeds); the hardest end-cap contact's kinetic energy ½·M·v², the highest "
            "piston speed and chamber pressure at the samples (maxima over the seeds). The "
            "limits are the env's defaults unless the run set others (--limits): 10 bar g, "
            "1 m/s, 0.1 J. – where the row's run did not record them.",
        )
    if any(s.get("model_access") for m, s in summary.items() if m != "headline"):
        lines.append(
            "* **(model access)**: the row reads the true plant (an oracle): a bound, not a "
            "competitor; the headline never picks it."
        )
    return "\n".join(lines)


# ---- the run ----------------------------------------------------------------------------------


def record_task(tasks: Sequence[str]) -> str:
    """The task whose seed-0 evaluation trials are saved (``trial_<method>.npz``, the tracking
    plots): ``default`` when it runs, else the first.

    Args:
        tasks: the run's task names.

    Returns:
        The task name.
    """
    return "default" if "default" in tasks else tasks[0]


def write_report(results: Mapping[str, Any], out: Path) -> None:
    """``results.md`` and the plots of a run folder from its results (and saved trials).

    Writes ``results.md`` (:func:`report`); ``learning_curves.png`` and a
    ``tracking_<method>.png`` per saved ``trial_<method>.npz`` for the :func:`record_task`
    (:func:`agents.bench.plots.bench_plots`), when it has rows; and, for a run over several
    tasks, the suite plots (:func:`agents.bench.plots.suite_plots`).

    Args:
        results: the run's results (``results.json``, any schema).
        out: the run folder, holding the saved trials; the files are written there.

    Raises:
        ValueError: a saved trial cannot be read (nothing is written then).
    """
    results = upgrade(results)
    meta = results["meta"]
    st = meta["settings"]
    target = st["target_mm"] * 1e-3
    records = {  # read first: a corrupt record stops the report before anything is written
        m: load_record(out / f"trial_{m}.npz")
        for m in st["methods"]
        if (out / f"trial_{m}.npz").is_file()
    }
    write_text(out / "results.md", report(results) + "\n")
    keep = record_task(list(meta["tasks"]))
    rows = [r for r in results["runs"] if r["task"] == keep]
    if rows:
        bench_plots(rows, records, out, st["methods"], target)
    if len(meta["tasks"]) > 1 and results["runs"]:
        suite_plots(results, out)


def report(results: Mapping[str, Any]) -> str:
    """The run's ``results.md``: what ran (settings, seeds, commit), the suite tables when it
    ran several tasks, then per task its headline and table.

    Args:
        results: the run's results (``results.json``, any schema: upgraded first), finished
            or not (the status line says complete, interrupted, failed or running).

    Returns:
        The markdown text, without a final newline.
    """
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
    first = int(st.get("seed_start", 0))  # runs stored before the setting: seeds from 0
    lines = [
        "# Benchmark run",
        "",
        f"* status: {state}; {len(results['runs'])} (task, method, seed) units finished",
        f"* command: `{shlex.join(['pneumatic-servo', 'bench', *meta['argv']])}`",
        f"* methods: {', '.join(st['methods'])}; seeds {first}..{first + st['seeds'] - 1}; "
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
            lines += [headline_line(task_summary["headline"], st["seeds"]), ""]
        lines += [table(task_summary, target), ""]
        if any(m != "headline" for m in task_summary):
            pooled = [r["diagnostics"]["trials"] for r in rows if r.get("diagnostics")]
            lines += [column_notes(task_summary, target, st["trials"], pooled), ""]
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
