"""Plots of the benchmark's results (matplotlib, Agg backend: no display needed)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from agents.base import TrialRecord

__all__ = ["bench_plots"]


def bench_plots(
    rows: Sequence[Mapping[str, Any]],
    records: Mapping[str, TrialRecord],
    out: Path,
    order: Sequence[str],
) -> None:
    """``rms_vs_trial.png``, ``rms_vs_steps.png`` and ``tracking_<method>.png`` (the last
    evaluation trial of seed 0, the trial the table reports) in ``out``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.5, 4))
    for m in order:
        rs = [r for r in rows if r["method"] == m]
        if rs:
            curve = np.mean([r["rms_per_trial_m"] for r in rs], axis=0)
            ax.semilogy(np.arange(1, len(curve) + 1), 1e3 * curve, "o-", ms=3, label=m)
    ax.set(xlabel="evaluation trial", ylabel="RMS error [mm]", title="RMS vs trial")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "rms_vs_trial.png", dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6.5, 4))
    for m in order:
        for j, r in enumerate(r for r in rows if r["method"] == m):
            n = r["n_steps_per_trial"]
            if m == "ppo":
                s, v = zip(*r["info"]["curve"], strict=True)
                xs, ys = np.maximum(np.array(s), 1), np.array(v)
            else:
                ys = np.asarray(r["rms_per_trial_m"])
                xs = r["tuning_steps"] + n * np.arange(1, len(ys) + 1)
            ax.loglog(
                xs,
                1e3 * ys,
                "o-" if m != "ppo" else "-",
                ms=3,
                color=f"C{list(order).index(m)}",
                label=m if j == 0 else None,
            )
    ax.set(
        xlabel="env steps (incl. tuning; PPO: training)",
        ylabel="RMS error [mm]",
        title="RMS vs env steps",
    )
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "rms_vs_steps.png", dpi=110)
    plt.close(fig)

    for m, rec in records.items():
        fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 4.5), sharex=True)
        a1.plot(rec.t, 1e3 * rec.y_ref, "k--", lw=1, label="y_d")
        a1.plot(rec.t, 1e3 * rec.y_true[0], lw=1, label="x_p")
        a1.plot(
            rec.t,
            1e3 * (rec.y_ref - rec.y_true[0]) + 1e3 * rec.y_ref.min(),
            "r",
            lw=0.6,
            label="error (offset)",
        )
        a1.set(ylabel="position [mm]", title=f"{m}: last evaluation trial, seed 0")
        a1.legend(fontsize=7)
        a2.plot(rec.t[:-1], rec.u[0], lw=0.8, label="u")
        for key, v in rec.efforts.items():
            a2.plot(rec.t[:-1], v[0], lw=0.8, label=key)
        a2.set(xlabel="time [s]", ylabel="command [-]")
        a2.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(out / f"tracking_{m}.png", dpi=100)
        plt.close(fig)
