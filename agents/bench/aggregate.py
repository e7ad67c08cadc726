"""The benchmark over the task suite: per-task figures, divergence, the split-wise aggregate.

From a run's ``results.json`` (any number of tasks of :mod:`pneumatic_gym.tasks`):

* per (task, method): the mean over seeds of the RMS at trials 8, 10 and 30 (those the run has)
  and the seeds whose learning curve **diverged**: median(RMS of trials 26–30) > 2 × median(RMS
  of trials 6–10) (undefined below 30 trials);
* per split (dev, test) and method: the **aggregate**, the median over the split's repeatable
  tasks of RMS / ZN-PID RMS at the last reported trial; the number of tasks with a diverged seed;
  the tasks it wins (lowest mean RMS at the last reported trial).

:func:`suite_markdown` renders the tables ``results.md`` and the README show.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from agents.bench.results import constraint_summary

__all__ = [
    "CONSTRAINT_HEADER",
    "REPORTED_TRIALS",
    "constraint_cells",
    "diverged",
    "suite_markdown",
    "suite_summary",
]

#: the trials the suite reports
REPORTED_TRIALS = (8, 10, 30)


def diverged(curve: Sequence[float], at: int = 30) -> bool | None:
    """median(trials at−4…at) > 2 × median(trials 6–10) (the suite's rule: ``at`` = 30), or
    None with fewer than ``at`` trials.

    Args:
        curve: RMS per trial [m], trial 1 first.
        at: the last trial (1-based) of the late window at−4…at; the early window stays
            trials 6–10.

    Returns:
        Whether the curve diverged, or None when it has fewer than ``at`` trials.
    """
    c = np.asarray(curve, dtype=float)
    if c.size < at:
        return None
    return bool(np.median(c[at - 5 : at]) > 2.0 * np.median(c[5:10]))


def last_trial(results: Mapping[str, Any]) -> int:
    """The trial the aggregate uses: 30 when the run has it, else its last."""
    n = int(results["meta"]["settings"]["trials"])
    return 30 if n >= 30 else n


def suite_summary(results: Mapping[str, Any]) -> dict[str, Any]:
    """``{"tasks": {task: {method: {...}}}, "splits": {split: {method: {...}}}, "trial": T}``.

    Args:
        results: a run's results (``results.json``: its ``meta`` and ``runs``).

    Returns:
        ``trial``: the last reported trial T (:func:`last_trial`); ``trials``: the reported
        trials; ``tasks``: per task and method ``seeds``, ``rms_m`` and ``spread_m`` (mean and
        std over seeds [m] per reported trial) and ``diverged_seeds`` (None below 30 trials);
        ``splits``: per split (dev, test) with tasks in the run and per method
        ``median_ratio_to_zn_pid`` (the median over the repeatable tasks of its mean RMS / that
        of ZN-PID at trial T; None when no such task ran both), ``repeatable_tasks`` (how many
        entered it), ``diverged_tasks`` (tasks with a diverged seed; None below 30 trials) and
        ``wins`` (the tasks where its mean RMS at T is the lowest); per task and per split
        ``constraints`` (:func:`~agents.bench.results.constraint_summary` of its rows, None
        where a row has none).
    """
    meta = results["meta"]
    methods = list(meta["settings"]["methods"])
    trials = [t for t in REPORTED_TRIALS if t <= meta["settings"]["trials"]]
    t_last = last_trial(results)
    if t_last not in trials:
        trials.append(t_last)
    per_task: dict[str, dict[str, Any]] = {}
    for name in meta["tasks"]:
        per_task[name] = {}
        for m in methods:
            rows = [r for r in results["runs"] if r["task"] == name and r["method"] == m]
            if not rows:
                continue
            curves = np.array([r["rms_per_trial_m"] for r in rows])
            flags = [diverged(c) for c in curves]
            cons = [r.get("constraints") for r in rows]
            per_task[name][m] = {
                "seeds": len(rows),
                "constraints": None if any(c is None for c in cons) else constraint_summary(cons),
                "rms_m": {str(t): float(curves[:, t - 1].mean()) for t in trials},
                "spread_m": {str(t): float(curves[:, t - 1].std()) for t in trials},
                "diverged_seeds": None if flags[0] is None else int(sum(flags)),
            }
    splits: dict[str, dict[str, Any]] = {}
    for split in ("dev", "test"):
        names = [n for n, t in meta["tasks"].items() if t["split"] == split and n in per_task]
        if not names:
            continue
        out: dict[str, Any] = {}
        for m in methods:
            ratios = [
                per_task[n][m]["rms_m"][str(t_last)] / per_task[n]["zn-pid"]["rms_m"][str(t_last)]
                for n in names
                if meta["tasks"][n]["repeatable"] and m in per_task[n] and "zn-pid" in per_task[n]
            ]
            div = [per_task[n][m]["diverged_seeds"] for n in names if m in per_task[n]]
            wins = [
                n
                for n in names
                if m in per_task[n]
                and per_task[n][m]["rms_m"][str(t_last)]
                == min(v["rms_m"][str(t_last)] for v in per_task[n].values())
            ]
            cons = [per_task[n][m]["constraints"] for n in names if m in per_task[n]]
            out[m] = {
                "constraints": None
                if not cons or any(c is None for c in cons)
                else constraint_summary(cons),
                "median_ratio_to_zn_pid": float(np.median(ratios)) if ratios else None,
                "repeatable_tasks": len(ratios),
                "diverged_tasks": None if any(d is None for d in div) else sum(d > 0 for d in div),
                "wins": wins,
            }
        splits[split] = out
    return {"trial": t_last, "trials": trials, "tasks": per_task, "splits": splits}


#: the header cells of :func:`constraint_cells` (no outer bars), one per column
CONSTRAINT_HEADER = (
    "violations / impacts per trial | max impact [mJ] | peak speed [m/s] | peak pressure [bar abs]"
)


def constraint_cells(c: Mapping[str, float] | None) -> str:
    """Four markdown cells of constraint figures
    (:func:`agents.bench.results.constraint_summary`): violations / impacts per trial, the
    largest impact energy [mJ], the peak speed [m/s] and pressure [bar abs]; "–" each for None.

    Args:
        c: the constraint figures, or None (not recorded).

    Returns:
        The cells joined by `` | `` (no outer bars).
    """
    if c is None:
        return "– | – | – | –"
    return (
        f"{c['violations_per_trial']:.1f} / {c['impacts_per_trial']:.1f} "
        f"| {1e3 * c['max_impact_energy_j']:.2f} | {c['peak_speed_m_s']:.3f} "
        f"| {1e-5 * c['peak_pressure_pa']:.2f}"
    )


def suite_markdown(results: Mapping[str, Any], split: str | None = None) -> str:
    """The suite's tables (markdown): per task RMS at the reported trials (↑: a seed diverged)
    and the aggregate, for ``split`` (None: both, dev first).

    Args:
        results: a run's results (``results.json``), as for :func:`suite_summary`.
        split: ``"dev"`` or ``"test"`` (None: both); a split without tasks in the run is left
            out.

    Returns:
        The markdown text, ending in one newline.
    """
    s = suite_summary(results)
    meta = results["meta"]
    methods = [m for m in meta["settings"]["methods"]]
    t_last = s["trial"]
    trials = s["trials"]
    lines: list[str] = []
    for sp in ("dev", "test") if split is None else (split,):
        names = [n for n, t in meta["tasks"].items() if t["split"] == sp and n in s["tasks"]]
        if not names:
            continue
        cols = " / ".join(str(t) for t in trials)
        lines += [
            f"**{sp} tasks**: RMS [mm] at trials {cols}, mean over seeds (↑ k: k seeds "
            "diverged, median RMS of trials 26–30 > 2 × that of trials 6–10)",
            "",
            "| task | " + " | ".join(methods) + " |",
            "|---|" + "---:|" * len(methods),
        ]
        for n in names:
            cells = []
            for m in methods:
                v = s["tasks"][n].get(m)
                if v is None:
                    cells.append("–")
                    continue
                text = " / ".join(f"{1e3 * v['rms_m'][str(t)]:.2f}" for t in trials)
                if v["diverged_seeds"]:
                    text += f" ↑{v['diverged_seeds']}"
                best = min(w["rms_m"][str(t_last)] for w in s["tasks"][n].values())
                if v["rms_m"][str(t_last)] == best:
                    text = f"**{text}**"
                cells.append(text)
            rep = "" if meta["tasks"][n]["repeatable"] else " (non-rep.)"
            lines.append(f"| {n}{rep} | " + " | ".join(cells) + " |")
        agg = s["splits"][sp]
        lines += [
            "",
            f"**{sp} aggregate** (trial {t_last}): median over the repeatable tasks of "
            "RMS / ZN-PID RMS; tasks with a diverged seed; tasks won (lowest RMS)",
            "",
            "| method | median RMS / ZN-PID | diverged | wins |",
            "|---|---:|---:|---:|",
        ]
        for m in methods:
            a = agg[m]
            ratio = (
                "–" if a["median_ratio_to_zn_pid"] is None else f"{a['median_ratio_to_zn_pid']:.3f}"
            )
            div = "–" if a["diverged_tasks"] is None else f"{a['diverged_tasks']} / {len(names)}"
            lines.append(f"| {m} | {ratio} | {div} | {len(a['wins'])} / {len(names)} |")
        lines.append("")
        if any(agg[m]["constraints"] is not None for m in methods):
            lines += [
                f"**{sp} constraints** over the split's tasks and seeds, every evaluation trial: "
                "steps with a limit exceeded and steps with an end-cap contact per trial (means); "
                "the hardest end-cap contact, the highest piston speed and chamber pressure at "
                "the samples (maxima); – where a row did not record them",
                "",
                f"| method | {CONSTRAINT_HEADER} |",
                "|---|---:|---:|---:|---:|",
            ]
            for m in methods:
                lines.append(f"| {m} | {constraint_cells(agg[m]['constraints'])} |")
            lines.append("")
    return "\n".join(lines).rstrip() + "\n"
