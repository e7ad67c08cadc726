"""Plots of the benchmark's results (matplotlib, Agg backend: no display needed).

* ``learning_curves.png``: RMS per evaluation trial (left) and RMS against env steps with every
  tuning run counted (right; a learner's tuning is drawn as a thin segment from its first
  trial's cost to where its trials start, PPO's curve is its training evaluations); the target
  RMS as a dashed line; mean over seeds with the min-max band when there are several.
* ``tracking_<method>.png``: the reported evaluation trial (the table's, seed 0): reference and
  position, the error on its own axis in mm, and the command with its learned / feedback split.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from agents.base import TrialRecord

__all__ = ["bench_plots"]


def _plt() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def bench_plots(
    rows: Sequence[Mapping[str, Any]],
    records: Mapping[str, TrialRecord],
    out: Path,
    order: Sequence[str],
    target: float,
) -> None:
    """Write the run's plots into ``out`` (see the module docstring); ``target`` in m."""
    plt = _plt()
    colors = {m: f"C{i}" for i, m in enumerate(order)}
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 4.6))
    for m in order:
        rs = [r for r in rows if r["method"] == m]
        if not rs:
            continue
        curves = 1e3 * np.array([r["rms_per_trial_m"] for r in rs])
        k = np.arange(1, curves.shape[1] + 1)
        a1.semilogy(k, curves.mean(0), "o-", ms=3, color=colors[m], label=m)
        if len(rs) > 1:
            a1.fill_between(k, curves.min(0), curves.max(0), color=colors[m], alpha=0.15)
        for j, r in enumerate(rs):
            label = m if j == 0 else None
            if m == "ppo":
                s, v = zip(*r["info"]["curve"], strict=True)
                a2.loglog(np.maximum(s, 1), 1e3 * np.array(v), "-", color=colors[m], label=label)
                continue
            n, tune = r["n_steps_per_trial"], r["tuning_steps"]
            ys = 1e3 * np.asarray(r["rms_per_trial_m"])
            xs = tune + n * np.arange(1, len(ys) + 1)
            if tune > 0:
                a2.plot([n, tune + n], [ys[0], ys[0]], ":", lw=1, color=colors[m])
            a2.loglog(xs, ys, "o-", ms=3, color=colors[m], label=label)
    from matplotlib.ticker import FormatStrFormatter

    for ax in (a1, a2):
        ax.axhline(1e3 * target, color="k", ls="--", lw=0.8)
        ax.grid(True, which="both", alpha=0.25)
        ax.yaxis.set_major_formatter(FormatStrFormatter("%g"))
        ax.yaxis.set_minor_formatter(FormatStrFormatter("%g"))
        ax.tick_params(axis="y", which="minor", labelsize=7)
    a1.text(1, 1e3 * target, f" target {1e3 * target:g} mm", va="bottom", fontsize=8)
    a1.set(xlabel="evaluation trial", ylabel="RMS error of x_p [mm]", title="RMS per trial")
    a2.set(
        xlabel="env steps, tuning included (dotted: tuning; PPO: training)",
        ylabel="RMS error of x_p [mm]",
        title="RMS vs env steps",
    )
    handles, labels = a1.get_legend_handles_labels()
    fig.legend(handles, labels, loc="center right", fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0, 0.9, 1))
    fig.savefig(out / "learning_curves.png", dpi=110)
    plt.close(fig)

    for m, rec in records.items():
        t = rec.t
        e_mm = 1e3 * (rec.y_ref - rec.y_true[0])
        fig, (p1, p2, p3) = plt.subplots(3, 1, figsize=(8, 6.4), sharex=True)
        p1.plot(t, 1e3 * rec.y_ref, "k--", lw=1, label="reference y_d")
        p1.plot(t, 1e3 * rec.y_true[0], lw=1, color="C0", label="position x_p")
        p1.set(ylabel="position [mm]")
        p1.set_title(
            f"{m}: evaluation trial {rec.trial} (the table's), seed 0, "
            f"RMS {float(np.sqrt(np.mean(e_mm[1:] ** 2))):.3f} mm",
            fontsize=10,
        )
        p1.legend(fontsize=8, loc="lower right")
        p2.plot(t, e_mm, color="C3", lw=0.7)
        p2.axhline(0.0, color="k", lw=0.5)
        p2.set(ylabel="error y_d − x_p [mm]")
        p3.plot(t[:-1], rec.u[0], lw=0.8, color="k", label="u (applied)")
        for i, (key, v) in enumerate(rec.efforts.items()):
            if np.allclose(v[0], rec.u[0]):
                continue  # a pure feedback law: its effort is u itself
            p3.plot(t[:-1], v[0], lw=0.7, color=f"C{i + 1}", label=key)
        p3.set(xlabel="time [s]", ylabel="valve command [-]")
        p3.legend(fontsize=8, loc="lower right", ncol=3)
        for ax in (p1, p2, p3):
            ax.grid(True, alpha=0.25)
        fig.tight_layout()
        fig.savefig(out / f"tracking_{m}.png", dpi=100)
        plt.close(fig)
