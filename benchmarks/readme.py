"""The generated tables of the README and the docs pages, from the committed results (no env
steps).

    python -m benchmarks.readme           # rewrite the generated blocks of every page
    python -m benchmarks.readme --check   # exit 1 if a page differs from the results

Each block sits between ``<!-- generated: NAME -->`` and ``<!-- end: NAME -->`` in one of
:data:`PAGES` (README.md and the docs pages) and is rebuilt from the JSON its benchmark committed
(:data:`SOURCES`); every block is on exactly one page. ``tests/test_readme.py`` checks that the
pages and the JSON agree.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import re
import statistics
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from agents.core.io import write_text
from pneumatic_gym import tasks as suite

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
DOCS = ROOT / "docs"
FIGURES = ROOT / "benchmarks" / "figures"
#: the pages whose generated blocks this module writes (relative to the checkout)
PAGES = (
    "README.md",
    "docs/results.md",
    "docs/precision.md",
    "docs/rl.md",
    "docs/kernel.md",
    "docs/observer.md",
)

#: block name -> the committed result it is built from
SOURCES = {
    "convergence": FIGURES / "convergence" / "convergence.json",
    "speed": FIGURES / "speed" / "speed.json",
    "rl_throughput": FIGURES / "speed" / "rl_throughput.json",
    "rl_update_ceiling": FIGURES / "speed" / "rl_update_ceiling.json",
    "force_adapt": FIGURES / "force_adapt_valve8" / "results.json",
    "force_adapt_dev": FIGURES / "noilc_dev_force_adapt" / "results.json",
    "force_adapt_dz": FIGURES / "noilc_dev_force_adapt_dz" / "results.json",
    "force_phase": FIGURES / "force_adapt_phase_valve5" / "results.json",
    "force_hf": FIGURES / "noilc_dev_force_hf" / "results.json",
    "valve_between": FIGURES / "valve_between_adapt" / "results.json",
    "observer_phase": FIGURES / "observer_phase_valve8" / "results.json",
    "observer_qilc_leads": FIGURES / "observer_qilc_leads40" / "results.json",
    "observer_qilc_select": FIGURES / "observer_qilc_select3" / "results.json",
    "ppo_layout": FIGURES / "ppo_layout" / "summary.json",
    "rl_valve": FIGURES / "rl_residual_tau10ms" / "results.json",
    "cross_trial_dev": FIGURES / "cross_trial_dev" / "summary.json",
    "cross_trial_test": FIGURES / "cross_trial_test" / "summary.json",
    "cross_trial_dev_adapt": FIGURES / "cross_trial_dev_adapt" / "summary.json",
    "cross_trial_dev_phase": FIGURES / "cross_trial_dev_phase" / "summary.json",
    "cross_trial_dev_fine": FIGURES / "cross_trial_dev_fine" / "summary.json",
    "cross_trial_test_adapt": FIGURES / "cross_trial_test_adapt" / "summary.json",
    "bench": FIGURES / "full" / "results.json",
    "suite": FIGURES / "suite" / "results.json",
    "stribeck": FIGURES / "stribeck" / "results.json",
    "robustness": FIGURES / "robustness" / "robustness.json",
    "oracle": FIGURES / "oracle" / "oracle_default_ga.json",
    "diagnostics": FIGURES / "diagnostics" / "diagnosis_default_wilc-ga.json",
    "observer_dev_zeta": FIGURES / "observer_dev_zeta12" / "results.json",
    "observer_reversal": FIGURES / "noilc_observer_window_fresh" / "results.json",
    "observer_reversal_dev": FIGURES / "noilc_dev_observer_reversal" / "results.json",
    "observer_zeta12": FIGURES / "observer_zeta12" / "results.json",
    "observer_zeta_dev": FIGURES / "noilc_dev_observer_zeta12" / "results.json",
    "observer_damping": FIGURES / "noilc_observer_comp05_zeta12" / "results.json",
    "observer_cutoff": FIGURES / "noilc_observer_zeta12_cutoff40" / "results.json",
    "observer_qd": FIGURES / "noilc_observer_zeta12_qd30" / "results.json",
    "observer_qd_dev": FIGURES / "noilc_dev_observer_zeta12_qd30" / "results.json",
    "observer_qd_fresh": FIGURES / "noilc_observer_zeta12_qd30_fresh6" / "results.json",
    "observer_fast_dev": FIGURES / "noilc_dev_observer_zeta12_fast" / "results.json",
    "filter_probes": FIGURES
    / "diagnostics_filter"
    / "zeta12_demand3"
    / "diagnosis_default_noilc@observer-pd.json",
    "newton_diagnostics": FIGURES
    / "diagnostics_newton"
    / "seed2"
    / "diagnosis_default_wilc-tf@observer-pd.json",
    "precision": FIGURES / "precision" / "results.json",
    "safe_rl": FIGURES / "safe_rl" / "results.json",
    "force_suite": FIGURES / "tf_dev" / "results.json",
    "force_test": FIGURES / "force_test" / "results.json",
    "force_loop": FIGURES / "force_loop" / "force_loop.json",
    "lifted": FIGURES / "lifted" / "lifted.json",
    "observer_lifted": FIGURES / "lifted" / "lifted_observer.json",
    "force_oracles": FIGURES / "oracle" / "oracle_mismatch-payload_force.json",
    "rl": FIGURES / "rl_memory" / "results.json",
    "generalization": FIGURES / "generalization" / "generalization.json",
    "ppo_search": FIGURES / "ppo_search" / "search.json",
    "ppo_search_residual_force": FIGURES / "ppo_search_residual_force" / "search.json",
    "ppo_search_residual_valve": FIGURES / "ppo_search_residual_valve" / "search.json",
    "headline": FIGURES / "rl_residual" / "results.json",
    "observer": FIGURES / "observer" / "results.json",
    "noilc_force": FIGURES / "noilc_force" / "results.json",
    "noilc_design": FIGURES / "noilc_force_cutoff40" / "results.json",
    "noilc_dev": FIGURES / "noilc_dev_loop_model" / "results.json",
    "noilc_test": FIGURES / "noilc_test" / "results.json",
    "noilc_model": FIGURES / "noilc_dev_loop_model" / "results.json",
    "noilc_decay_on": FIGURES / "noilc_dev_decay_update" / "results.json",
    "observer_families_dev": FIGURES / "families_dev" / "results.json",
    "observer_families_test": FIGURES / "families_test" / "results.json",
    "observer_estimator": FIGURES / "estimator" / "estimator.json",
    "observer_estimator_friction_model": FIGURES / "estimator" / "estimator_friction_model.json",
    "observer_sweep": FIGURES / "observer_sweep" / "sweep.json",
    "observer_dev": FIGURES / "observer_dev" / "results.json",
    "observer_oracles": FIGURES / "oracle_noise" / "oracle_default_force_draws4.json",
    "observer_test": FIGURES / "observer_test" / "results.json",
    "observer_suite_oracles": FIGURES
    / "oracle_suite"
    / "spacing10"
    / "oracle_default_force_draws4_resampled.json",
}
#: per split of the observer loop's suite table: (the runs whose trial-30 figures it reads, later
#: ones overriding earlier ones; the runs whose tasks are its rows)
OBSERVER_SPLITS = {
    "dev": (
        (
            "suite",
            "force_dev",
            "tf_dev",
            "families_dev",
            "force_adapt_phase_valve8",
            "stribeck_dev",
            "observer_dev",
        ),
        ("observer_dev",),
    ),
    "test": (
        ("suite", "force_test", "families_test", "force_adapt_phase_valve5", "observer_test"),
        ("observer_test", "families_test"),
    ),
}
#: per split, the run of the force loop's rows at today's defaults on its valve-lag task: the
#: force loop adapts to a slow valve since then, so on that task these rows stand in for the
#: earlier runs' force-loop rows (on every other task the defaults leave the loop as it was)
FORCE_ADAPTED = {"dev": "force_adapt_phase_valve8", "test": "force_adapt_phase_valve5"}
#: the folders of the noise-aware oracles, later ones standing in for earlier ones: the force
#: loop's on the valve-lag tasks again at today's defaults
ORACLE_FOLDERS = ("oracle_suite", "oracle_suite_adapted")
#: the learners of each loop in the suite tables, and the oracle loop they are measured against
SUITE_LEARNERS = {
    "force": ("q-ilc-force", "wilc-force", "wilc-tf"),
    "observer-pd": ("q-ilc@observer-pd", "wilc-tf@observer-pd"),
}
#: the rows of the observer run's table, in order
OBSERVER_ROWS = (
    "zn-pid",
    "force-pd",
    "observer-pd",
    "q-ilc-force",
    "wilc-tf",
    "q-ilc@observer-pd",
    "wilc-tf@observer-pd",
    "wilc@observer-pd",
)
#: the rows of the norm-optimal ILC's run on the force and observer loops, in order
NOILC_ROWS = ("force-pd", "q-ilc-force", "noilc@force-pd", "noilc@observer-pd")
#: the RL rows of the README: (label, committed run, method)
RL_ROWS = (
    ("PPO, tuned", "rl_ppo", "ppo"),
    ("PPO, tuned, 128 staggered plants", "rl_ppo_staggered", "ppo"),
    ("PPO, tuned, 128 staggered plants, 16 M steps", "rl_ppo_16m", "ppo"),
    ("residual PPO on the force loop", "rl_residual", "ppo-residual"),
    ("residual PPO on the force loop + trial memory", "rl_memory", "ppo-residual"),
    ("residual PPO on the fuzzy PD", "rl_residual_fuzzy", "ppo-residual"),
    ("residual PPO on the observer loop", "rl_residual_observer", "ppo-residual@observer-pd"),
    ("SAC, 64 staggered plants", "sac_dev_g4", "sac"),
    ("SAC, 64 staggered plants, 4 M steps", "rl_sac_4m", "sac"),
    ("residual SAC on the force loop", "sac_dev_g4", "sac-residual"),
    ("TD3, 64 staggered plants", "td3_dev", "td3"),
    ("residual TD3 on the force loop", "td3_dev", "td3-residual"),
    ("residual PPO on the force loop + frozen NOILC", "rl_residual_ilc", "ppo-residual"),
    (
        "residual PPO on the observer loop + frozen NOILC",
        "rl_residual_ilc",
        "ppo-residual@observer-pd",
    ),
    (
        "residual PPO on the observer loop + frozen NOILC, log-std −3",
        "rl_residual_ilc_observer",
        "ppo-residual@observer-pd",
    ),
    (
        "residual PPO on the force loop + frozen NOILC, log-std −3, range 0.1",
        "rl_residual_ilc_force",
        "ppo-residual",
    ),
    (
        "`ppo-residual-ilc` (the observer loop's row above), fresh seeds 5–9",
        "rl_residual_ilc_fresh",
        "ppo-residual-ilc",
    ),
    (
        "residual PPO on the force loop + frozen NOILC, log-std −3, range 0.1, fresh seeds 5–9",
        "rl_residual_ilc_force_fresh",
        "ppo-residual",
    ),
    (
        "the same with a 10 ms action low-pass, seeds 2–9",
        "rl_residual_ilc_force_tau10_fresh",
        "ppo-residual",
    ),
)
#: the valve-safe residual's runs on the default task: (committed run, what it changes)
VALVE_RUNS = (
    ("rl_residual", "none (the residual row)"),
    ("rl_residual_tau10ms", "`--rl-action-tau 0.01`"),
    ("rl_residual_tau20ms", "`--rl-action-tau 0.02`"),
    ("rl_residual_du002", "`--rl-du-cost 0.02`"),
    ("rl_residual_du01", "`--rl-du-cost 0.1`"),
    ("rl_residual_du05", "`--rl-du-cost 0.5`"),
    ("rl_residual_scale01", "`--rl-residual-scale 0.1`"),
    ("rl_residual_scale005", "`--rl-residual-scale 0.05`"),
    ("rl_residual_logstd2", "`--ppo-log-std-init -2`"),
    ("rl_residual_reference", "`--rl-observe reference`"),
    ("rl_residual_reference_logstd2", "`--rl-observe reference --ppo-log-std-init -2`"),
    ("rl_residual_demand10", "`--rl-residual-into demand --rl-residual-demand 10`"),
    ("rl_residual_demand20", "`--rl-residual-into demand` (20 N)"),
    ("rl_residual_dbw015", "`--force-dead-band-width 0.15`"),
    ("rl_residual_dbw03", "`--force-dead-band-width 0.3`"),
    ("rl_residual_dbw1", "`--force-dead-band-width 1.0`"),
    ("rl_residual_dbw03_scale01", "`--force-dead-band-width 0.3 --rl-residual-scale 0.1`"),
)
#: the feedback law each RL row is judged against, per (run, method): its base (plain rows: none)
RL_BASE = {
    ("rl_residual", "ppo-residual"): "force-pd",
    ("rl_memory", "ppo-residual"): "force-pd",
    ("rl_residual_fuzzy", "ppo-residual"): "fuzzy-pd",
    ("rl_residual_observer", "ppo-residual@observer-pd"): "observer-pd",
    ("sac_dev_g4", "sac-residual"): "force-pd",
    ("td3_dev", "td3-residual"): "force-pd",
    # on a frozen ILC: judged against the ILC itself at trial 30, in the same run
    ("rl_residual_ilc", "ppo-residual"): "noilc@force-pd",
    ("rl_residual_ilc", "ppo-residual@observer-pd"): "noilc@observer-pd",
    ("rl_residual_ilc_observer", "ppo-residual@observer-pd"): "noilc@observer-pd",
    ("rl_residual_ilc_force", "ppo-residual"): "noilc@force-pd",
    ("rl_residual_ilc_fresh", "ppo-residual-ilc"): "noilc@observer-pd",
    ("rl_residual_ilc_force_fresh", "ppo-residual"): "noilc@force-pd",
    ("rl_residual_ilc_force_tau10_fresh", "ppo-residual"): "noilc@force-pd",
}
#: training budgets at which the RL rows' curves are read [env steps]
RL_BUDGETS = (500_000, 1_000_000, 2_000_000, 4_000_000, 8_000_000, 16_000_000)
#: the methods whose diagnosis of the default task the README shows, in table order
DIAGNOSED = (
    "zn-pid",
    "grid-pid",
    "p-ilc",
    "q-ilc",
    "noilc",
    "wilc-paper",
    "wilc-ga",
    "force-pd",
    "q-ilc-force",
    "wilc-force",
    "wilc-tf",
)
#: which oracle loop each method's feedforward sits on
ORACLE_LOOP = {
    "p-ilc": "paper",
    "q-ilc": "paper",
    "noilc": "paper",
    "wilc-paper": "paper",
    "wilc-ga": "ga",
    "q-ilc-force": "force",
    "wilc-force": "force",
    "wilc-tf": "force",
}
#: the feedback loop of every method of the precision run
LOOP = {
    "zn-pid": "ZN-PID",
    "q-ilc": "fuzzy PD, paper rules",
    "wilc-paper": "fuzzy PD, paper rules",
    "wilc-ga": "fuzzy PD, GA rules",
    "force-pd": "force loop",
    "q-ilc-force": "force loop",
    "wilc-force": "force loop",
    "wilc-tf": "force loop",
}


def _load(name: str) -> Any:
    return _load_path(SOURCES[name])


def _convergence() -> str:
    from benchmarks.convergence import tables

    return tables(_load("convergence"))


def _speed() -> str:
    from benchmarks.speed import print_table

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        print_table(_load("speed"))
    return buf.getvalue().strip()


def _bench() -> str:
    from agents.bench.report import table
    from agents.bench.results import summarize_run, upgrade

    res = upgrade(_load("bench"))
    target = res["meta"]["settings"]["target_mm"] * 1e-3
    return table(summarize_run(res)["default"], target)


def _suite() -> str:
    from agents.bench.aggregate import suite_markdown

    return suite_markdown(_load("suite")).strip()


def _stribeck() -> str:
    """Every default row on the two Stribeck tasks, beside the same rows of the quick run on
    the default task (20 mm/s): final RMS [mm] at trial 8, seed 0."""
    res = _load("stribeck")
    quick = {r["method"]: r for r in _load_path(FIGURES / "quick" / "results.json")["runs"]}
    by: dict[str, dict[str, float]] = {}
    for r in res["runs"]:
        by.setdefault(r["method"], {})[r["task"]] = r["final_rms_m"]
    lines = [
        "| row | `default`, 20 mm/s (quick run) [mm] | `stribeck-5mm-s` (dev) [mm] | "
        "`stribeck-50mm-s` (test) [mm] | 50 mm/s / 20 mm/s |",
        "|---|---:|---:|---:|---:|",
    ]
    for m, v in by.items():
        d = quick[m]["final_rms_m"]
        lines.append(
            f"| `{m}` | {1e3 * d:.3f} | {1e3 * v['stribeck-5mm-s']:.3f} | "
            f"{1e3 * v['stribeck-50mm-s']:.3f} | {v['stribeck-50mm-s'] / d:.2f} |"
        )
    return "\n".join(lines)


def _robustness() -> str:
    res = _load("robustness")
    table = res["rms_true_m"]
    methods = list(table)
    variants = list(res["variants"])
    trials = res["settings"]["trials"]
    lines = [
        f"RMS at trial {trials} [mm], tuned on the default plant:",
        "",
        "| variant (suite task) | " + " | ".join(methods) + " |",
        "|---|" + "---:|" * len(methods),
    ]
    for v in variants:
        lines.append(
            f"| {v} | " + " | ".join(f"{1e3 * table[m][v][-1]:.3f}" for m in methods) + " |"
        )
    steps = res.get("tuning_steps", {})
    cells = [f"{steps[m] / 1e6:.2f} M" if m in steps else "–" for m in methods]
    lines.append("| tuning env steps (default plant) | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _oracle() -> str:
    from agents.bench.aggregate import suite_summary

    folder = SOURCES["oracle"].parent
    loops = {
        loop: json.loads((folder / f"oracle_default_{loop}.json").read_text())
        for loop in ("paper", "ga", "force")
        if (folder / f"oracle_default_{loop}.json").exists()
    }
    lines = [
        "| oracle (model access) on loop | started from | noise-free RMS [mm] | with the noise "
        "replayed [mm] | iterations "
        "| stopped | search env steps | search wall [s] |",
        "|---|---|---:|---:|---:|---|---:|---:|",
    ]
    for loop, o in loops.items():
        start = "zero" if o["start"] is None else f"{o['start']}, trial {o['start_trials']}"
        lines.append(
            f"| {loop} | {start} | {1e3 * o['noise_free_rms_m']:.4f} "
            f"| {1e3 * o['replayed_mean_rms_m']:.4f} | {len(o['history']) - 1} | {o['stopped']} "
            f"| {o['search_env_steps']:,} | {o['wall_s']:.0f} |"
        )
    s = suite_summary(_load("suite"))["tasks"]["default"]
    prec = _curves("precision") if SOURCES["precision"].exists() else {}
    lines += [
        "",
        "Each learner on the default task against the oracle of its own loop (trial-30 RMS, mean "
        "over 3 seeds, over the oracle's RMS with the noise replayed; the fuzzy-PD learners from "
        "the suite run, the force-loop learners from the precision run):",
        "",
        "| method | loop | RMS at trial 30 [mm] | × the oracle (model access) |",
        "|---|---|---:|---:|",
    ]
    for m, loop in ORACLE_LOOP.items():
        if m in s:
            rms = s[m]["rms_m"]["30"]
        elif m in prec:
            rms = float(prec[m].mean(axis=0)[29])
        else:
            continue
        if loop not in loops:
            continue
        ratio = rms / loops[loop]["replayed_mean_rms_m"]
        lines.append(f"| {m} | {loop} | {1e3 * rms:.3f} | {ratio:.1f} |")
    return "\n".join(lines)


def _curves(name: str) -> dict[str, Any]:
    """{method: RMS per trial float[seeds, trials] [m]} of a committed single-task run."""
    import numpy as np

    res = _load(name)
    out: dict[str, list] = {}
    for row in res["runs"]:
        out.setdefault(row["method"], []).append(row["rms_per_trial_m"])
    return {m: np.array(v) for m, v in out.items()}


def _precision() -> str:
    from agents.bench.aggregate import CONSTRAINT_HEADER, constraint_cells, diverged
    from agents.bench.results import summarize_run, upgrade

    curves = _curves("precision")
    rows = summarize_run(upgrade(_load("precision")))["default"]
    shown = any(rows[m].get("constraints") for m in curves)
    lines = [
        "| method | loop | trial 1 | trial 10 (min–max) | trial 30 | trial 100 | repeatable / "
        "non-rep. | u > 50 Hz | diverged by 100 |" + (f" {CONSTRAINT_HEADER} |" if shown else ""),
        "|---|---|" + "---:|" * (11 if shown else 7),
    ]
    for m, c in curves.items():
        mean = c.mean(axis=0)
        d = rows[m].get("diagnostics") or {}
        split = (
            f"{1e3 * d['repeatable_rms_m']:.3f} / {1e3 * d['nonrepeatable_rms_m']:.3f}"
            if d
            else "–"
        )
        high = f"{d['u_rms_above_high']:.3f}" if d else "–"
        div = sum(bool(diverged(x, at=100)) for x in c)
        lines.append(
            f"| {m} | {LOOP.get(m, '?')} | {1e3 * mean[0]:.3f} | {1e3 * mean[9]:.3f} "
            f"({1e3 * c[:, 9].min():.3f}–{1e3 * c[:, 9].max():.3f}) | {1e3 * mean[29]:.3f} | "
            f"{1e3 * mean[99]:.3f} | {split} | {high} | {div} / {len(c)} |"
            + (f" {constraint_cells(rows[m].get('constraints'))} |" if shown else "")
        )
    return "\n".join(lines)


def _safe_rl() -> str:
    """The safe-RL runs' tables: the dual-ascent run (its rows under its ``--limits``), then the
    cost-shaped run (a fixed λ) when committed, and PPO-Lagrangian's λ per seed."""
    from agents.bench.report import table
    from agents.bench.results import summarize_run, upgrade

    lines: list[str] = []
    for name in ("safe_rl", "safe_rl_shaped"):
        path = FIGURES / name / "results.json"
        if not path.exists():
            continue
        res = upgrade(_load_path(path))
        target = res["meta"]["settings"]["target_mm"] * 1e-3
        c = res["meta"]["configs"]["ppo-lagrangian"]
        how = (
            f"dual ascent, η = {c['ppo_cost_lr']:g} from λ = {c['ppo_cost_penalty']:g}"
            if c["ppo_cost_lr"] > 0
            else f"a fixed penalty λ = {c['ppo_cost_penalty']:g} (the cost-shaped reward)"
        )
        lines += [
            f"`{name}`, `ppo-lagrangian` with {how}: "
            f"`pneumatic-servo bench {' '.join(res['meta']['argv'])}`",
            "",
        ]
        lines += [table(summarize_run(res)["default"], target), ""]
        lag = sorted(
            (r for r in res["runs"] if r["method"] == "ppo-lagrangian"), key=lambda r: r["seed"]
        )
        cells = []
        for r in lag:
            h = r["info"]["lagrangian"]
            if h and c["ppo_cost_lr"] > 0:
                cells.append(
                    f"seed {r['seed']}: {h[-1][1]:.3g} (largest {max(x[1] for x in h):.3g})"
                )
        if cells:
            lines += ["λ at the end of training: " + "; ".join(cells) + ".", ""]
    return "\n".join(lines).rstrip()


def _trial30(names: tuple[str, ...]) -> dict[str, dict[str, float]]:
    """{task: {method: RMS at trial 30 [m], mean over seeds}} of committed suite runs
    (``agents.bench.aggregate.suite_summary``), merged."""
    from agents.bench.aggregate import suite_summary
    from agents.bench.results import upgrade

    out: dict[str, dict[str, float]] = {}
    for name in names:
        tasks = suite_summary(upgrade(_load_path(FIGURES / name / "results.json")))["tasks"]
        for t, rows in tasks.items():
            out.setdefault(t, {}).update({m: v["rms_m"]["30"] for m, v in rows.items()})
    return out


def _force_suite(
    runs: tuple[str, ...] = ("suite", "force_dev", "tf_dev"), meta_of: str = "force_suite"
) -> str:
    """The force-loop learners at trial 30 beside ZN-PID and the best fuzzy-PD learner, one row
    per task of ``meta_of``'s run; later runs in ``runs`` override earlier ones."""
    t30 = _trial30(runs)
    meta = _load(meta_of)["meta"]["tasks"]
    paper = ("q-ilc", "noilc", "wilc-paper", "wilc-ga")
    force = ("force-pd", "q-ilc-force", "wilc-force", "wilc-tf")
    lines = [
        "| task | ZN-PID | best fuzzy-PD learner | force-pd | q-ilc-force | wilc-force | wilc-tf "
        "| best force learner / ZN-PID |",
        "|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for t in meta:
        r = t30[t]
        best_p = min(paper, key=lambda m: r[m])
        best = min(r[m] for m in force[1:])
        rep = "" if meta[t]["repeatable"] else " (non-rep.)"
        lines.append(
            f"| {t}{rep} | {1e3 * r['zn-pid']:.2f} | {1e3 * r[best_p]:.2f} ({best_p}) | "
            + " | ".join(f"{1e3 * r[m]:.2f}" for m in force)
            + f" | {best / r['zn-pid']:.3f} |"
        )
    return "\n".join(lines)


def _force_oracles() -> str:
    """The force loop's oracle on each repeatable dev task that has one, beside the best
    force-loop learner at trial 30 (mean of 3 seeds) of the dev runs."""
    t30 = _trial30(("force_dev", "tf_dev"))
    learners = ("q-ilc-force", "wilc-force", "wilc-tf")
    lines = [
        "| task | oracle (model access) noise-free [mm] | replayed [mm] | best force learner, "
        "trial 30 [mm] "
        "| × replayed | × noise-free |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for t, rows in t30.items():
        path = FIGURES / "oracle" / f"oracle_{t}_force.json"
        if not path.exists():
            continue
        o = _load_path(path)
        best_m = min(learners, key=lambda m: rows[m])
        best = rows[best_m]
        nf, rep = o["noise_free_rms_m"], o["replayed_mean_rms_m"]
        lines.append(
            f"| {t} | {1e3 * nf:.4f} | {1e3 * rep:.4f} | {1e3 * best:.3f} ({best_m}) | "
            f"{best / rep:.1f} | {best / nf:.1f} |"
        )
    return "\n".join(lines)


def _load_path(path: Path) -> Any:
    """A committed JSON file; a run's ``results.json`` in the current schema (its budgets
    under the current rule: a design-time search beside a row, not in it)."""
    from agents.bench.results import upgrade

    data = json.loads(path.read_text())
    if path.name == "results.json" and isinstance(data, dict) and "runs" in data:
        return upgrade(data)
    return data


def _force_loop() -> str:
    res = _load("force_loop")
    lines = [
        "| variant (default task, Q-ILC γ 8000 N/m, 20 Hz) | ω_n [rad/s] | ω_f [rad/s] | ζ | "
        "RMS trial 10 [mm] | trials 11–15 [mm] | u > 50 Hz |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for r in res["limits"]:
        lines.append(
            f"| {r['variant']} | {r['wn']:g} | {r['wf']:g} | {r['zeta']:g} | "
            f"{1e3 * r['rms_trial10_m']:.3f} | {1e3 * r['rms_last5_m']:.3f} | "
            f"{r['u_above_50hz']:.3f} |"
        )
    return "\n".join(lines)


def _lifted(name: str = "lifted") -> str:
    res = _load(name)
    lines = [
        "| W* | ρ(E) | ‖E‖₂ | TF-WILC J (constant α) | RMS trial 10 [mm] | trial 30 [mm] "
        "| diverged |",
        "|---|---:|---:|---:|---:|---:|---|",
    ]
    for r in res["rows"]:
        if r["tf_detail_from"] is None:
            cells = "– | – | – | –"
        else:
            cells = (
                f"{r['tf_detail_from']} | {1e3 * r['rms_trial10_m']:.3f} | "
                f"{1e3 * r['rms_trial30_m']:.3f} | {'yes' if r['diverged'] else 'no'}"
            )
        lines.append(f"| A_{r['level']} | {r['spectral_radius']:.4f} | {r['norm']:.2f} | {cells} |")
    return "\n".join(lines)


def _diagnostics() -> str:
    folder = SOURCES["diagnostics"].parent
    lines = [
        "| method | RMS [mm] | repeatable | non-rep. | replica spread | < 2 Hz | 2–10 Hz "
        "| > 10 Hz | start-up | reversals | elsewhere | u RMS | u > 50 Hz |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for m in DIAGNOSED:
        res = json.loads((folder / f"diagnosis_default_{m}.json").read_text())
        d = res["diagnosis"]
        b = list(d["bands"].values())
        w = list(d["windows"].values())
        lines.append(
            f"| {m} | {1e3 * d['rms_m']:.3f} | {1e3 * d['repeatable_rms_m']:.3f} "
            f"| {1e3 * d['nonrepeatable_rms_m']:.3f} | {1e3 * d['replica_spread_rms_m']:.3f} | "
            + " | ".join(f"{100 * x:.0f} %" for x in (*b, *w))
            + f" | {d['u_rms']:.3f} | {d['u_rms_above_high']:.3f} |"
        )
    return "\n".join(lines)


#: the rows of the force and observer loops diagnosed on the default task, 3 seeds
#: (``benchmarks/figures/diagnostics_newton/seed<S>``)
NEWTON_DIAGNOSED = (
    "force-pd",
    "q-ilc-force",
    "noilc@force-pd",
    "wilc-tf",
    "observer-pd",
    "q-ilc@observer-pd",
    "noilc@observer-pd",
    "wilc-tf@observer-pd",
)


#: the seed-0 diagnoses of NOILC on the observer loop at other filter settings (folder under
#: ``benchmarks/figures/diagnostics_filter``, the setting as the table says it)
FILTER_PROBES = (
    ("zeta12", "q_d 10 (ζ 1.2 alone)"),
    ("zeta12_cutoff40", "q_d 10, NOILC's cut-off 40 Hz"),
    ("zeta12_qd30", "q_d 30"),
    ("zeta12_qd60", "q_d 60"),
    ("zeta12_qd100", "q_d 100"),
    ("qd30", "q_d 30 at ζ 0.8"),
    ("zeta12_qd30_comp025", "q_d 30, α 0.25"),
    ("zeta12_qd30_comp05", "q_d 30, α 0.5"),
    ("zeta12_comp1", "α 1.0"),
    ("zeta12_qd30_comp1", "α 1.0, q_d 30"),
    ("zeta12_revqd100", "q_d 100 at the reversals only (80 ms)"),
    ("zeta12_revqd60", "q_d 60 at the reversals only (80 ms)"),
    ("zeta12_revqd300", "q_d 300 at the reversals only (80 ms)"),
    ("zeta12_revqd100_w16", "q_d 100 at the reversals only (160 ms)"),
    ("zeta12_qd30_demand15", "q_d 30, the law's force low-passed over 1.5 ms"),
    ("zeta12_qd30_demand3", "q_d 30, the law's force low-passed over 3 ms"),
    ("zeta12_qd30_comp05_demand3", "q_d 30, α 0.5, the law's force low-passed over 3 ms"),
    ("zeta12_demand3", "q_d 10, the law's force low-passed over 3 ms"),
)


def filter_probe(case: str) -> dict[str, Any]:
    """The committed diagnosis of one :data:`FILTER_PROBES` case (``pneumatic-servo
    diagnose``'s JSON)."""
    folder = SOURCES["filter_probes"].parents[1]
    return _load_path(folder / case / "diagnosis_default_noilc@observer-pd.json")


def _filter_probes() -> str:
    lines = [
        "| setting (with ζ 1.2 unless said) | RMS [mm] | repeatable / non-repeatable [mm] | "
        "replica spread [mm] | command above 50 Hz |",
        "|---|---:|---|---:|---:|",
    ]
    for case, label in FILTER_PROBES:
        d = filter_probe(case)["diagnosis"]
        lines.append(
            f"| {label} | {1e3 * d['rms_m']:.3f} | {1e3 * d['repeatable_rms_m']:.3f} / "
            f"{1e3 * d['nonrepeatable_rms_m']:.3f} | {1e3 * d['replica_spread_rms_m']:.3f} | "
            f"{d['u_rms_above_high']:.3f} |"
        )
    return "\n".join(lines)


def spread_at_reversals(case: str = "zeta12", window: float = 0.08) -> dict[str, Any]:
    """Where the replica spread of a :data:`FILTER_PROBES` case sits: the share of its energy
    and of the trial's samples within ``window`` [s] of the reference's reversals, and around
    the second reversal the spread's peak [m] and the span [s, relative to the reversal] over
    which it stays within 1 % of that peak."""
    from agents.core.diagnosis import reversal_times

    res = filter_probe(case)
    sd = np.asarray(res["replica_std_m"])
    y_ref = np.asarray(res["y_ref"])
    dt = float(res["dt"])
    t = np.arange(1, sd.size + 1) * dt
    t_r = reversal_times(y_ref, dt)
    near = np.zeros(sd.size, dtype=bool)
    for tr in t_r:
        near |= np.abs(t - tr) <= window
    around = np.abs(t - t_r[1]) <= window
    peak = float(sd[around].max())
    held = around & (sd >= 0.99 * peak)
    return {
        "energy": float(np.sum(sd[near] ** 2) / np.sum(sd**2)),
        "time": float(near.mean()),
        "reversals": int(t_r.size),
        "peak_m": peak,
        "from_s": float(t[held].min() - t_r[1]),
        "to_s": float(t[held].max() - t_r[1]),
    }


def fast_filter_use(
    run: str = "noilc_dev_observer_zeta12_fast", base: str = "noilc_dev_observer_zeta12"
) -> dict[str, list[dict[str, Any]]]:
    """What ``observer_fast_q_d``'s rule did on each task of a committed run.

    Returns:
        {task: one dict per seed (0, 1, 2): ``q_d`` the filter intensity the loop ran with
        [N/√s], ``hf`` the loop-alone trial's command RMS above 50 Hz (None: no trial ran, the
        bandwidths were scaled), ``extra_steps`` the env steps paid beyond ``base``'s same unit,
        ``same`` whether its per-trial RMS equals ``base``'s}.
    """
    res = _load_path(FIGURES / run / "results.json")
    ref = {(r["task"], r["seed"]): r for r in _load_path(FIGURES / base / "results.json")["runs"]}
    out: dict[str, list[dict[str, Any]]] = {}
    for r in sorted(res["runs"], key=lambda r: (r["task"], r["seed"])):
        ff, b = r["info"]["fast_filter"], ref[(r["task"], r["seed"])]
        out.setdefault(r["task"], []).append(
            {
                "q_d": ff["q_d"],
                "hf": ff["loop_alone_hf"],
                "extra_steps": r["total_steps"] - b["total_steps"],
                "same": r["rms_per_trial_m"] == b["rms_per_trial_m"],
            }
        )
    return out


def _fast_filter_use() -> str:
    lines = [
        "| task | q_d used, seeds 0 / 1 / 2 [N/√s] | loop-alone trial, command above 50 Hz, "
        "seeds 0 / 1 / 2 | env steps paid for it | every trial's RMS the same as ζ 1.2 alone |",
        "|---|---|---|---:|---|",
    ]
    for task, seeds in fast_filter_use().items():
        hf = " / ".join("scaled" if s["hf"] is None else f"{s['hf']:.3f}" for s in seeds)
        q_d = " / ".join(f"{s['q_d']:.0f}" for s in seeds)
        lines.append(
            f"| {task} | {q_d} | {hf} | "
            f"{sum(s['extra_steps'] for s in seeds):,} | "
            f"{'yes' if all(s['same'] for s in seeds) else 'no'} |"
        )
    return "\n".join(lines)


def newton_diagnoses() -> dict[str, list[dict[str, Any]]]:
    """{row: its diagnoses on the default task, seeds 0, 1, 2} (``pneumatic-servo diagnose``'s
    ``diagnosis`` dicts, RMS in metres) of :data:`NEWTON_DIAGNOSED`."""
    folder = SOURCES["newton_diagnostics"].parents[1]
    return {
        m: [
            _load_path(folder / f"seed{s}" / f"diagnosis_default_{m}.json")["diagnosis"]
            for s in range(3)
        ]
        for m in NEWTON_DIAGNOSED
    }


def _newton_diagnostics() -> str:
    lines = [
        "| row | RMS, trials 26-30 [mm] | repeatable [mm] | non-repeatable [mm] | replica spread "
        "[mm] | trial-to-trial [mm] | repeatable energy at the reversals | command above 50 Hz, "
        "worst seed |",
        "|---|---:|---:|---|---|---:|---:|---:|",
    ]

    def mm(ds: list[dict[str, Any]], key: str) -> float:
        return 1e3 * float(np.mean([d[key] for d in ds]))

    def spread(ds: list[dict[str, Any]], key: str) -> str:
        v = [1e3 * d[key] for d in ds]
        return f"{np.mean(v):.3f} ({min(v):.3f}–{max(v):.3f})"

    for m, ds in newton_diagnoses().items():
        rev = 100 * float(np.mean([d["windows"]["reversals"] for d in ds]))
        lines.append(
            f"| {m} | {mm(ds, 'rms_m'):.3f} | {mm(ds, 'repeatable_rms_m'):.3f} | "
            f"{spread(ds, 'nonrepeatable_rms_m')} | {spread(ds, 'replica_spread_rms_m')} | "
            f"{mm(ds, 'trial_to_trial_rms_m'):.3f} | {rev:.0f} % | "
            f"{max(d['u_rms_above_high'] for d in ds):.3f} |"
        )
    return "\n".join(lines)


def rl_rows() -> list[dict[str, Any]]:
    """The RL rows' figures from their committed runs (see :data:`RL_ROWS`): per seed the RMS
    at trial 30 [m], the training curve, the budget; the row's base and the grid PID."""
    reference = _load_path(FIGURES / "rl_residual" / "results.json")["runs"]
    grid = [r for r in reference if r["method"] == "grid-pid"]
    out = []
    for label, run, method in RL_ROWS:
        rows = (
            reference
            if run == "rl_residual"
            else _load_path(FIGURES / run / "results.json")["runs"]
        )

        def of(m: str, rows: list[dict[str, Any]] = rows) -> list[dict[str, Any]]:
            return sorted((r for r in rows if r["method"] == m), key=lambda r: r["seed"])

        mine = of(method)
        base = RL_BASE.get((run, method))
        # the base ran in the same run, or else in the residual run
        base_rows = (of(base) or [r for r in reference if r["method"] == base]) if base else []
        info = mine[0]["info"]
        out.append(
            {
                "label": label,
                "run": run,
                "method": method,
                "seeds": len(mine),
                "rms30_m": [r["rms_per_trial_m"][29] for r in mine],
                "curves": [r["info"]["curve"] for r in mine],
                # the base loop's tuning, and a frozen ILC's tuning and trials
                "extra_steps": info.get("base_steps", 0) + info.get("base_ilc_steps", 0),
                "search_steps": info.get("search_steps", 0),
                "u_high": float(np.mean([r["diagnostics"]["u_rms_above_high"] for r in mine])),
                "base": base,
                "base_rms30_m": float(np.mean([r["rms_per_trial_m"][29] for r in base_rows]))
                if base_rows
                else None,
                "grid_rms30_m": [r["rms_per_trial_m"][29] for r in grid],
            }
        )
    return out


def curve_at(curve: list[list[float]], steps: int) -> float | None:
    """The last evaluation at or before ``steps`` env steps (None past the curve's end)."""
    if curve[-1][0] < steps * 0.999:
        return None
    return float([v for s, v in curve if s <= steps * 1.001][-1])


def steps_to(row: dict[str, Any], target: float) -> int | None:
    """Median over seeds of the env steps (the base loop's tuning counted; a design-time search
    is beside the budget, not in it) to the first evaluation
    at ≤ ``target`` [m]; None when the median seed never got there."""
    hits = []
    for c in row["curves"]:
        first = next((s for s, v in c if v <= target), None)
        hits.append(np.inf if first is None else first + row["extra_steps"])
    m = float(np.median(hits))
    return None if not np.isfinite(m) else int(m)


def _rl() -> str:
    lines = [
        "| RL row | seeds | RMS at trial 30 [mm], mean (min–max) | its base alone | below the grid "
        f"PID in every seed | RMS after {' / '.join(f'{b / 1e6:g}' for b in RL_BUDGETS)} M "
        "training steps [mm] | env steps to 1 / 0.5 mm (base counted, search beside) | "
        "u > 50 Hz |",
        "|---|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rl_rows():
        v = 1e3 * np.array(r["rms30_m"])
        base = "–" if r["base_rms30_m"] is None else f"{1e3 * r['base_rms30_m']:.3f} ({r['base']})"
        below = all(a < min(r["grid_rms30_m"]) for a in r["rms30_m"])
        at = []
        for b in RL_BUDGETS:
            vals = [curve_at(c, b) for c in r["curves"]]
            mm = None if None in vals else 1e3 * float(np.mean(vals))
            at.append("–" if mm is None else f"{mm:.3f}" if mm < 1 else f"{mm:.2f}")
        reach = [steps_to(r, t) for t in (1e-3, 5e-4)]
        reach_s = " / ".join("not reached" if x is None else f"{x / 1e6:.2f} M" for x in reach)
        lines.append(
            f"| {r['label']} | {r['seeds']} | {v.mean():.3f} ({v.min():.3f}–{v.max():.3f}) | "
            f"{base} | {'yes' if below else 'no'} | {' / '.join(at)} | {reach_s} | "
            f"{r['u_high']:.3f} |"
        )
    return "\n".join(lines)


def valve_rows() -> list[dict[str, Any]]:
    """The valve-safe residual's runs (:data:`VALVE_RUNS`) that are committed: per run the
    residual's RMS at trial 30 and its command above 50 Hz per seed, its training steps, and
    its base's RMS in the same run."""
    out = []
    for run, what in VALVE_RUNS:
        path = FIGURES / run / "results.json"
        if not path.exists():
            continue
        rows = _load_path(path)["runs"]
        mine = sorted((r for r in rows if r["method"] == "ppo-residual"), key=lambda r: r["seed"])
        base = [r for r in rows if r["method"] == "force-pd"]
        out.append(
            {
                "run": run,
                "what": what,
                "seeds": len(mine),
                "train_steps": mine[0]["info"]["curve"][-1][0],
                "rms30_m": [r["rms_per_trial_m"][29] for r in mine],
                "u_high": [r["diagnostics"]["u_rms_above_high"] for r in mine],
                "base_rms30_m": float(np.mean([r["rms_per_trial_m"][29] for r in base])),
                "base_u_high": float(np.mean([r["diagnostics"]["u_rms_above_high"] for r in base])),
            }
        )
    return out


def _rl_valve() -> str:
    lines = [
        "| run | change to the residual row | seeds | training steps | RMS at trial 30 [mm], "
        "mean (min–max) | u > 50 Hz, mean (max) | its base alone: RMS [mm] / u > 50 Hz |",
        "|---|---|---:|---:|---:|---:|---:|",
    ]
    for r in valve_rows():
        v, u = 1e3 * np.array(r["rms30_m"]), np.array(r["u_high"])
        lines.append(
            f"| `{r['run']}` | {r['what']} | {r['seeds']} | {r['train_steps'] / 1e6:.2f} M | "
            f"{v.mean():.3f} ({v.min():.3f}–{v.max():.3f}) | {u.mean():.3f} ({u.max():.3f}) | "
            f"{1e3 * r['base_rms30_m']:.3f} / {r['base_u_high']:.3f} |"
        )
    return "\n".join(lines)


def _cross_trial(name: str) -> str:
    from benchmarks.cross_trial import markdown

    return markdown(_load(name))


def _cross_trial_pair(before: str, after: str) -> str:
    from benchmarks.cross_trial import markdown_pair

    return markdown_pair(_load(before), _load(after))


def _generalization() -> str:
    from benchmarks.generalization import markdown

    return markdown(_load("generalization"))


def _ppo_search(name: str) -> str:
    from benchmarks.ppo_search import report

    return report(_load(name))


#: the headline table's families: (label, rows); the oracle is listed apart (model access)
FAMILIES = (
    ("feedback", ("zn-pid", "grid-pid", "fuzzy-pd", "force-pd")),
    ("ILC", ("p-ilc", "q-ilc", "noilc", "q-ilc-force", "noilc@force-pd", "noilc@observer-pd")),
    ("wavelet ILC", ("wilc-paper", "wilc-ga", "wilc-force", "wilc-tf")),
    ("RL", ("ppo", "ppo-residual")),
)
#: the committed multi-seed runs of the default task a headline row may come from: a row comes
#: from the one with the most seeds that has it at :data:`HEADLINE_TRIAL` (ties: the earlier)
HEADLINE_RUNS = ("rl_residual", "suite", "precision", "noilc_force", "rl_ppo_staggered", "rl_ppo")
#: the trial whose RMS the headline compares
HEADLINE_TRIAL = 30
#: the committed suite runs of the test split (each row's ratio is to its own run's ZN-PID)
TEST_RUNS = ("suite", "force_test")
#: the oracle searches of the default task, one per loop
ORACLE_LOOPS = ("paper", "ga", "force")


def headline_rows() -> dict[str, Any]:
    """The headline's figures: per family the default-task row with the lowest mean RMS at
    :data:`HEADLINE_TRIAL` and the test-split row with the lowest median RMS / ZN-PID, the
    oracle of the default task, and the runs they come from."""
    from agents.bench.aggregate import suite_summary
    from agents.bench.results import upgrade

    runs = {n: _load_path(FIGURES / n / "results.json") for n in HEADLINE_RUNS}
    candidates: dict[str, dict[str, Any]] = {}  # method -> its figures from its run
    for name, res in runs.items():
        by: dict[str, list[dict[str, Any]]] = {}
        for r in res["runs"]:
            if r["task"] == "default" and len(r["rms_per_trial_m"]) >= HEADLINE_TRIAL:
                by.setdefault(r["method"], []).append(r)
        for m, rows in by.items():
            if m in candidates and candidates[m]["seeds"] >= len(rows):
                continue
            rms = np.array([r["rms_per_trial_m"][HEADLINE_TRIAL - 1] for r in rows])
            candidates[m] = {
                "method": m,
                "run": name,
                "seeds": len(rows),
                "rms_m": rms.tolist(),
                "u_high": float(np.mean([r["diagnostics"]["u_rms_above_high"] for r in rows])),
                "steps": float(
                    np.mean(
                        [r["tuning_steps"] + HEADLINE_TRIAL * r["n_steps_per_trial"] for r in rows]
                    )
                ),
            }
    test: dict[str, dict[str, Any]] = {}
    for name in TEST_RUNS:
        split = suite_summary(upgrade(_load_path(FIGURES / name / "results.json")))["splits"]
        for m, v in split["test"].items():
            test.setdefault(m, {"method": m, "run": name, "ratio": v["median_ratio_to_zn_pid"]})
    families = []
    for label, members in FAMILIES:
        mine = [candidates[m] for m in members if m in candidates]
        on_test = [test[m] for m in members if m in test]
        families.append(
            {
                "family": label,
                "default": min(mine, key=lambda c: float(np.mean(c["rms_m"]))),
                "test": min(on_test, key=lambda c: c["ratio"]) if on_test else None,
            }
        )
    oracles = {
        lp: _load_path(FIGURES / "oracle" / f"oracle_default_{lp}.json") for lp in ORACLE_LOOPS
    }
    loop, o = min(oracles.items(), key=lambda kv: kv[1]["replayed_mean_rms_m"])
    return {
        "families": families,
        "oracle": {"loop": loop, **o},
        "argv": {n: res["meta"]["argv"] for n, res in runs.items()}
        | {n: _load_path(FIGURES / n / "results.json")["meta"]["argv"] for n in TEST_RUNS},
    }


def _mm(x: float) -> str:
    return f"{1e3 * x:.3f}"


def _headline() -> str:
    h = headline_rows()
    lines = [
        f"| family | default task: lowest row | RMS at trial {HEADLINE_TRIAL} [mm], mean "
        "(min–max over seeds) | u > 50 Hz | env steps, tuning included (design-time beside) | run "
        f"| test split: lowest row | median RMS / ZN-PID at trial {HEADLINE_TRIAL} |",
        "|---|---|---:|---:|---:|---|---|---:|",
    ]
    used = []
    for f in h["families"]:
        d, t = f["default"], f["test"]
        v = np.array(d["rms_m"])
        used += [d["run"]] + ([t["run"]] if t else [])
        test = "not run | –" if t is None else f"`{t['method']}` | {t['ratio']:.3f}"
        lines.append(
            f"| {f['family']} | `{d['method']}` | {_mm(v.mean())} ({_mm(v.min())}–{_mm(v.max())}, "
            f"{d['seeds']} seeds) | {d['u_high']:.3f} | {d['steps'] / 1e6:.2f} M | "
            f"`{d['run']}` | {test} |"
        )
    o = h["oracle"]
    steps = o["search_env_steps"] + o["loop_tuning_steps"]
    aware = suite_oracles().get(("default", o["loop"]))
    searched = "" if aware is None else f"; {_mm(aware)} searched under the noise"
    lines.append(
        f"| oracle (model access, not a learner) | `oracle`, {o['loop']} loop | "
        f"{_mm(o['replayed_mean_rms_m'])} with the noise replayed ({_mm(o['noise_free_rms_m'])} "
        f"noise-free){searched} | – | {steps / 1e6:.2f} M | `oracle` | not run | – |"
    )
    fam = {f["family"]: f["default"] for f in h["families"]}
    w, r = fam["wavelet ILC"], fam["RL"]
    wm, rm = float(np.mean(w["rms_m"])), float(np.mean(r["rms_m"]))
    best = min(fam.values(), key=lambda c: float(np.mean(c["rms_m"])))
    tests = [f["test"] for f in h["families"] if f["test"]]
    best_t = min(tests, key=lambda c: c["ratio"])
    lines += [
        "",
        f"**Wavelet ILC against RL:** the best WILC row, `{w['method']}`, ends trial "
        f"{HEADLINE_TRIAL} at {_mm(wm)} mm, the best RL row, `{r['method']}`, at {_mm(rm)} mm: "
        f"RL's error is {rm / wm:.2f}× the WILC's. Lowest of all learners and loops: "
        f"`{best['method']}`, {_mm(float(np.mean(best['rms_m'])))} mm on the default task; on "
        f"the test split `{best_t['method']}`, {best_t['ratio']:.3f} of ZN-PID.",
        "",
        "Runs (committed in `benchmarks/figures/<run>/`, each row its run's seeds):",
        "",
    ]
    for n in dict.fromkeys(used):
        lines.append(f"* `{n}`: `pneumatic-servo bench {' '.join(h['argv'][n])}`")
    lines.append(
        f"* `oracle`: `pneumatic-servo oracle --task {o['task']} --loop {o['loop']} --start "
        f"{o['start']} --delta {o['delta']:g} --tol {o['tol']:g} --iterations 40 --out "
        "benchmarks/figures/oracle`"
    )
    if aware is not None:
        lines.append(
            "* searched under the noise (new noise draws every iteration, the lower of two knot "
            "spacings, replayed on the evaluation's seeds): `python -m benchmarks.oracle_suite "
            "--out benchmarks/figures/oracle_suite` ([docs/observer.md](docs/observer.md))"
        )
    return "\n".join(lines)


def observer_figures(
    name: str = "observer", rows: tuple[str, ...] = OBSERVER_ROWS
) -> dict[str, dict[str, Any]]:
    """Per row of a committed 100-trial run on the default task (``observer``, or
    ``noilc_force``): the RMS at trial 10 per seed, the means at trials 30 and 100 [m], the
    pooled repeatable / non-repeatable parts of the last 5 trials (mean over seeds) [m], the
    worst seed's command RMS above 50 Hz and whether a seed diverged (the suite's rule)."""
    from agents.bench.aggregate import diverged

    by: dict[str, list[dict[str, Any]]] = {}
    for row in _load(name)["runs"]:
        by.setdefault(row["method"], []).append(row)
    out = {}
    for m in rows:
        rs = sorted(by[m], key=lambda r: r["seed"])
        c = np.array([r["rms_per_trial_m"] for r in rs])
        d = [r["diagnostics"] for r in rs]
        out[m] = {
            "t10": list(c[:, 9]),
            "t30": float(c[:, 29].mean()),
            "t100": float(c[:, -1].mean()),
            "repeatable": float(np.mean([x["repeatable_rms_m"] for x in d])),
            "nonrepeatable": float(np.mean([x["nonrepeatable_rms_m"] for x in d])),
            "hf": float(max(x["u_rms_above_high"] for x in d)),
            "diverged": any(bool(diverged(r)) for r in c),
            "pooled": int(d[0]["trials"]),
        }
    return out


#: the observer loop's rows run again on the default task with ζ 1.2 (``observer_zeta12``)
OBSERVER_ZETA_ROWS = (
    "observer-pd",
    "q-ilc@observer-pd",
    "noilc@observer-pd",
    "wilc-tf@observer-pd",
)


def observer_zeta_figures() -> dict[tuple[str, str], dict[str, Any]]:
    """{(row, "ζ 0.8" or "ζ 1.2"): :func:`observer_figures`' figures} of the observer loop's
    rows (:data:`OBSERVER_ZETA_ROWS`): at the defaults from the committed ``observer`` run
    (``noilc_force`` for NOILC), with ζ 1.2 from ``observer_zeta12``."""
    out = {}
    for m in OBSERVER_ZETA_ROWS:
        before = "noilc_force" if m.startswith("noilc@") else "observer"
        out[(m, "ζ 0.8")] = observer_figures(before, (m,))[m]
        out[(m, "ζ 1.2")] = observer_figures("observer_zeta12", (m,))[m]
    return out


def _observer_zeta() -> str:
    lines = [
        "| row | ζ | trial 10 per seed [mm] | trial 30, mean [mm] | trial 100, mean [mm] | "
        "repeatable / non-repeatable, last 5 trials [mm] | command above 50 Hz, worst seed | "
        "diverged |",
        "|---|---|---|---:|---:|---|---:|---|",
    ]
    for (m, z), r in observer_zeta_figures().items():
        lines.append(f"| {m} | {z.split()[1]} | {_observer_cells(r)} |")
    return "\n".join(lines)


def _observer_cells(r: dict[str, Any]) -> str:
    """The cells of one row of a 100-trial table (:func:`observer_figures`' figures ``r``),
    from trial 10 per seed to the diverged flag."""
    return (
        f"{', '.join(f'{1e3 * v:.3f}' for v in r['t10'])} | {1e3 * r['t30']:.3f} | "
        f"{1e3 * r['t100']:.3f} | {1e3 * r['repeatable']:.3f} / {1e3 * r['nonrepeatable']:.3f} | "
        f"{r['hf']:.3f} | {'yes' if r['diverged'] else 'no'}"
    )


def _observer(name: str = "observer", rows: tuple[str, ...] = OBSERVER_ROWS) -> str:
    f = observer_figures(name, rows)
    lines = [
        "| row | trial 10 per seed [mm] | trial 30, mean [mm] | trial 100, mean [mm] | "
        "repeatable / non-repeatable, last 5 trials [mm] | command above 50 Hz, worst seed | "
        "diverged |",
        "|---|---|---:|---:|---|---:|---|",
    ]
    for m, r in f.items():
        lines.append(f"| {m} | {_observer_cells(r)} |")
    return "\n".join(lines)


#: the rows of the families' table, by loop
FAMILY_FUZZY = ("q-ilc", "wilc-ga")
#: the split of each families block's run
FAMILY_SPLITS = {"observer_families_dev": "dev", "observer_families_test": "test"}
FAMILY_FORCE = ("q-ilc-force", "wilc-tf")
FAMILY_OBSERVER = ("q-ilc@observer-pd", "wilc-tf@observer-pd")


def rows_with(name: str, split: str) -> list[dict[str, Any]]:
    """The rows of the committed run ``name``, with each (task, method, seed) that
    :data:`FORCE_ADAPTED`'s run of ``split`` has taken from that run instead.

    Raises:
        ValueError: the two runs differ in trials, or on a task they share the stand-in
            replaces no row, or not every seed of a method it replaces.
    """
    over = _load_path(FIGURES / FORCE_ADAPTED[split] / "results.json")["runs"]
    new = {(r["task"], r["method"], r["seed"]): r for r in over}
    rows = _load_path(FIGURES / name / "results.json")["runs"]
    tasks = {t for t, _, _ in new}
    out, replaced = [], set()
    for r in rows:
        key = (r["task"], r["method"], r["seed"])
        if key in new:
            if len(new[key]["rms_per_trial_m"]) != len(r["rms_per_trial_m"]):
                raise ValueError(f"{FORCE_ADAPTED[split]} and {name} differ in trials at {key}")
            replaced.add(key)
        out.append(new.get(key, r))
    for t in tasks & {r["task"] for r in rows}:
        methods = {m for tt, m, _ in replaced if tt == t}
        mine = {(m, s) for tt, m, s in new if tt == t and m in methods}
        if not methods or mine != {(m, s) for tt, m, s in replaced if tt == t}:
            raise ValueError(f"{FORCE_ADAPTED[split]} does not stand in for {name} on {t}")
    return out


def family_figures(name: str, split: str | None = None) -> dict[str, dict[str, Any]]:
    """{task: {row: RMS at trial 30 [m], mean over seeds}, plus the worst command above 50 Hz
    of the force-loop and observer learners ("hf"), the seeds each of them diverged on by the
    suite's rule ("diverged": {row: count}), and the number of seeds ("seeds")} of a committed
    families run, its force-loop rows on the valve-lag task at today's defaults
    (:func:`rows_with`)."""
    from agents.bench.aggregate import diverged

    split = split or FAMILY_SPLITS[name]
    runs = rows_with(SOURCES[name].parent.name, split)
    out: dict[str, dict[str, Any]] = {}
    for row in runs:
        t = out.setdefault(row["task"], {"_curves": {}, "hf": 0.0, "diverged": {}, "seeds": 0})
        t["_curves"].setdefault(row["method"], []).append(row["rms_per_trial_m"])
        if row["method"] in (*FAMILY_FORCE, *FAMILY_OBSERVER):
            t["hf"] = max(t["hf"], row["diagnostics"]["u_rms_above_high"])
            if diverged(np.array(row["rms_per_trial_m"])):
                t["diverged"][row["method"]] = t["diverged"].get(row["method"], 0) + 1
    for t in out.values():
        for m, cs in t.pop("_curves").items():
            t[m] = float(np.mean([c[29] for c in cs]))
            t["seeds"] = max(t["seeds"], len(cs))
    return out


def _families(name: str) -> str:
    f = family_figures(name)
    lines = [
        "| task | ZN-PID | best fuzzy-loop learner | best force-loop learner | observer-pd | "
        "q-ilc@observer-pd | wilc-tf@observer-pd | best learner / ZN-PID | best learner / best "
        "fuzzy | force and observer learners above 50 Hz | diverged |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|",
    ]
    for t, r in f.items():
        bf = min(FAMILY_FUZZY, key=lambda m: r[m])
        bo = min(FAMILY_FORCE, key=lambda m: r[m])
        best = min(r[m] for m in (*FAMILY_FORCE, *FAMILY_OBSERVER))
        div = ", ".join(f"{m} ({k} of {r['seeds']} seeds)" for m, k in r["diverged"].items())
        lines.append(
            f"| {t} | {1e3 * r['zn-pid']:.3f} | {1e3 * r[bf]:.3f} ({bf}) | {1e3 * r[bo]:.3f} "
            f"({bo}) | {1e3 * r['observer-pd']:.3f} | "
            + " | ".join(f"{1e3 * r[m]:.3f}" for m in FAMILY_OBSERVER)
            + f" | {best / r['zn-pid']:.3f} | {best / r[bf]:.2f} | {r['hf']:.3f} | "
            f"{div or 'none'} |"
        )
    return "\n".join(lines)


def _observer_estimator(name: str = "observer_estimator") -> str:
    res = _load(name)
    lines = [
        "| row | seed | RMS, that trial [mm] | v̂ error [mm/s] | at reversals [mm/s] | filtered "
        "difference [mm/s] | at reversals [mm/s] | inner loop's force error [N] | raw measured "
        "force error [N] |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in res["rows"]:
        v, d = r["velocity_rms_m_s"], r["difference_rms_m_s"]
        lines.append(
            f"| {r['method']} | {r['seed']} | {1e3 * r['rms_true_m']:.3f} | "
            f"{1e3 * v['trial']:.2f} | {1e3 * v['reversals']:.2f} | {1e3 * d['trial']:.2f} | "
            f"{1e3 * d['reversals']:.2f} | {r['force_rms_n']['trial']:.2f} | "
            f"{r['force_raw_rms_n']['trial']:.2f} |"
        )
    return "\n".join(lines)


def suite_oracle_runs(
    folders: tuple[str, ...] = ORACLE_FOLDERS,
) -> dict[tuple[str, str], dict[int, Any]]:
    """{(task, oracle loop): {knot spacing [samples]: the oracle's JSON}} of the committed
    noise-aware, resampled oracles (``python -m benchmarks.oracle_suite``) in ``folders``
    (under ``benchmarks/figures``; a later one's (task, loop) stands in for an earlier one's)."""
    out: dict[tuple[str, str], dict[int, Any]] = {}
    for folder in folders:
        found: dict[tuple[str, str], dict[int, Any]] = {}
        for path in sorted((FIGURES / folder).glob("spacing*/oracle_*_resampled.json")):
            o = _load_path(path)
            found.setdefault((o["task"], o["loop"]), {})[int(o["spacing"])] = o
        out.update(found)  # a later folder's (task, loop) stands in for an earlier one's
    return out


def suite_oracles(folders: tuple[str, ...] = ORACLE_FOLDERS) -> dict[tuple[str, str], float]:
    """{(task, oracle loop): the oracle [m]}: the lower replayed mean RMS of its searches
    (:func:`suite_oracle_runs` of ``folders``; each search's feedforward is one a user could
    apply)."""
    return {
        k: min(float(o["replayed_mean_rms_m"]) for o in v.values())
        for k, v in suite_oracle_runs(folders).items()
    }


def observer_dev_figures(split: str = "dev") -> dict[str, dict[str, Any]]:
    """Per task of the committed observer runs of ``split`` (:data:`OBSERVER_SPLITS`): the
    trial-30 RMS (mean of 3 seeds) [m] of ZN-PID, the best fuzzy-loop and force-loop learners
    and the observer rows, every suite learner's figure ("learners"), each loop's noise-aware
    oracle ("oracles", None where not run), whether the task is repeatable, the worst command
    RMS above 50 Hz of the observer rows ("hf"), and the observer learners that diverged on a
    seed (the suite's rule)."""
    from agents.bench.aggregate import diverged

    runs, own = OBSERVER_SPLITS[split]
    t30 = _trial30(runs)
    meta: dict[str, Any] = {}
    div: dict[str, set[str]] = {}
    hf: dict[str, float] = {}
    for name in own:
        res = _load_path(FIGURES / name / "results.json")
        meta.update(res["meta"]["tasks"])
        for row in res["runs"]:
            if row["method"] == "observer-pd" or row["method"] in SUITE_LEARNERS["observer-pd"]:
                u = row["diagnostics"]["u_rms_above_high"]
                hf[row["task"]] = max(hf.get(row["task"], 0.0), u)
            if row["method"] in SUITE_LEARNERS["observer-pd"] and diverged(
                np.array(row["rms_per_trial_m"])
            ):
                div.setdefault(row["task"], set()).add(row["method"])
    oracles = suite_oracles()
    order = list(suite.TASKS)
    out = {}
    for t in sorted(meta, key=order.index):
        r = t30[t]

        def best(names: tuple[str, ...], r: dict[str, float] = r) -> float | None:
            have = [r[m] for m in names if m in r]
            return min(have) if have else None

        out[t] = {
            "repeatable": bool(meta[t]["repeatable"]),
            "zn": r.get("zn-pid"),
            "fuzzy": best(("q-ilc", "wilc-ga")),
            "force": best(SUITE_LEARNERS["force"]),
            "alone": r["observer-pd"],
            "q-ilc@observer-pd": r["q-ilc@observer-pd"],
            "wilc-tf@observer-pd": r["wilc-tf@observer-pd"],
            "learners": {
                loop: {m: r[m] for m in names if m in r} for loop, names in SUITE_LEARNERS.items()
            },
            "oracles": {loop: oracles.get((t, loop)) for loop in SUITE_LEARNERS},
            "hf": hf[t],
            "diverged": sorted(div.get(t, ())),
        }
    return out


#: the design runs of NOILC on the force and observer loops (default task, 30 trials, 3 seeds):
#: (committed run, the setting it changes from the default)
NOILC_DESIGN = (
    ("noilc_decay0", "noilc_decay 0"),
    ("noilc_decay3", "noilc_decay 3"),
    ("noilc_default30", "defaults (noilc_decay 5, noilc_cutoff 20 Hz)"),
    ("noilc_decay10", "noilc_decay 10"),
    ("noilc_force_cutoff10", "noilc_cutoff 10 Hz"),
    ("noilc_force_cutoff40", "noilc_cutoff 40 Hz"),
)
#: the NOILC rows of the suite tables
NOILC_LEARNERS = ("noilc@force-pd", "noilc@observer-pd")
#: the observer loop's damping and friction compensation under its NOILC, default task, 3 seeds
#: (run, setting): a dev check; the defaults' row is the design table's
OBSERVER_DAMPING = (
    ("noilc_default30", "defaults (ζ 0.8, α 0)"),
    ("noilc_observer_comp05", "α 0.5 (--observer-compensation 0.5)"),
    ("noilc_observer_zeta12", "ζ 1.2 (--observer-zeta 1.2)"),
    ("noilc_observer_comp05_zeta12", "α 0.5 and ζ 1.2"),
)

#: NOILC's Q-filter cut-off on the observer loop at ζ 1.2, default task, seeds 0-2 (run,
#: setting): dev checks against the default cut-off at ζ 1.2
OBSERVER_CUTOFF = (
    ("noilc_observer_zeta12", "ζ 1.2, cut-off 20 Hz (the default)"),
    ("noilc_observer_zeta12_cutoff30", "ζ 1.2, cut-off 30 Hz"),
    ("noilc_observer_zeta12_cutoff40", "ζ 1.2, cut-off 40 Hz"),
)

#: the filter's intensity q_d 30 N/√s with ζ 1.2 under the observer loop's NOILC (run, setting):
#: the default task, seeds 0-2, against ζ 1.2 alone
OBSERVER_QD = (
    ("noilc_observer_zeta12", "ζ 1.2"),
    ("noilc_observer_zeta12_qd30", "ζ 1.2 and q_d 30 N/√s (--observer-q-d 30)"),
)
#: the same on every dev task (seeds 0-2), against ζ 1.2 alone: (committed run, label)
OBSERVER_QD_DEV = (
    ("noilc_dev_observer_zeta12", "ζ 1.2"),
    ("noilc_dev_observer_zeta12_qd30", "ζ 1.2, q_d 30"),
)
#: fresh seeds 6-11 on the default task: the defaults, ζ 1.2, ζ 1.2 and q_d 30 (run, setting)
OBSERVER_QD_FRESH = (
    ("noilc_observer_fresh6", "the defaults (ζ 0.8, q_d 10)"),
    ("noilc_observer_zeta12_fresh6", "ζ 1.2"),
    ("noilc_observer_zeta12_qd30_fresh6", "ζ 1.2 and q_d 30"),
)


#: the damping bump at the reversals under the observer loop's NOILC, default task, fresh seeds
#: 3-5 (run, setting): dev checks against ζ 1.2 alone on the same seeds (the bump, then the bump
#: gated to a window around each reversal)
OBSERVER_REVERSAL = (
    ("noilc_observer_zeta12_fresh", "ζ 1.2"),
    ("noilc_observer_reversal_fresh", "ζ 1.2 and Δζ 0.8 at the reversals"),
    ("noilc_observer_window_fresh", "the same, gated to 80 ms around each reversal"),
)
#: the same on every dev task (seeds 0-2), against ζ 1.2 alone: (committed run, label)
OBSERVER_REVERSAL_DEV = (
    ("noilc_dev_observer_zeta12", "ζ 1.2"),
    ("noilc_dev_observer_reversal", "ζ 1.2, Δζ 0.8"),
)


def noilc_design_figures(
    design: tuple[tuple[str, str], ...] = NOILC_DESIGN,
    learners: tuple[str, ...] = NOILC_LEARNERS,
) -> list[dict[str, Any]]:
    """Per design run and NOILC row (``design``, (run, setting) pairs; ``learners``, the rows):
    the RMS at trial 10 per seed, the means at trial 30 and over trials 26-30 [m], the
    repeatable and non-repeatable parts of trials 26-30 (means over seeds) [m] and the worst
    seed's command RMS above 50 Hz."""
    out = []
    for name, label in design:
        by: dict[str, list[dict[str, Any]]] = {}
        for row in _load_path(FIGURES / name / "results.json")["runs"]:
            if row["method"] in learners:
                by.setdefault(row["method"], []).append(row)
        for m in learners:
            if m not in by:
                continue
            rs = sorted(by[m], key=lambda r: r["seed"])
            c = np.array([r["rms_per_trial_m"] for r in rs])
            d = [r["diagnostics"] for r in rs]
            out.append({
                "run": name, "setting": label, "row": m, "t10": list(c[:, 9]),
                "t30": float(c[:, 29].mean()), "last5": float(c[:, 25:30].mean()),
                "repeatable": float(np.mean([x["repeatable_rms_m"] for x in d])),
                "nonrepeatable": float(np.mean([x["nonrepeatable_rms_m"] for x in d])),
                "hf": float(max(x["u_rms_above_high"] for x in d)),
            })  # fmt: skip
    return out


def _noilc_design(
    design: tuple[tuple[str, str], ...] = NOILC_DESIGN,
    learners: tuple[str, ...] = NOILC_LEARNERS,
) -> str:
    lines = [
        "| setting | row | trial 10 per seed [mm] | trial 30, mean [mm] | "
        "trials 26-30, mean [mm] | repeatable / non-repeatable, trials 26-30 [mm] | "
        "command above 50 Hz, worst seed |",
        "|---|---|---|---:|---:|---|---:|",
    ]
    for r in noilc_design_figures(design, learners):
        lines.append(
            f"| {r['setting']} | {r['row']} | {', '.join(f'{1e3 * v:.3f}' for v in r['t10'])} | "
            f"{1e3 * r['t30']:.3f} | {1e3 * r['last5']:.3f} | {1e3 * r['repeatable']:.3f} / "
            f"{1e3 * r['nonrepeatable']:.3f} | {r['hf']:.3f} |"
        )
    return "\n".join(lines)


#: the NOILC suite run of each split, at the defaults (the newton loops' own model)
NOILC_SPLIT_RUNS = {"dev": "noilc_dev_loop_model", "test": "noilc_test"}


def noilc_dev_figures(split: str = "dev") -> dict[str, dict[str, Any]]:
    """Per task of the committed NOILC suite run of ``split`` (:data:`NOILC_SPLIT_RUNS`, its
    force-loop rows on the valve-lag task at today's defaults, :data:`FORCE_ADAPTED`): the
    trial-30 RMS (mean of 3 seeds) [m] of
    ZN-PID, the best earlier force-loop and observer-loop learners (:data:`SUITE_LEARNERS`),
    the two NOILC rows, each loop's noise-aware oracle (None where not run), whether the task is
    repeatable, the NOILC rows' worst command above 50 Hz and the NOILC rows that diverged on a
    seed (the suite's rule)."""
    from agents.bench.aggregate import diverged

    runs, _ = OBSERVER_SPLITS[split]
    t30 = _trial30((*runs, NOILC_SPLIT_RUNS[split], FORCE_ADAPTED[split]))
    res = _load_path(FIGURES / NOILC_SPLIT_RUNS[split] / "results.json")
    meta = res["meta"]["tasks"]
    hf: dict[str, float] = {}
    div: dict[str, set[str]] = {}
    for row in rows_with(NOILC_SPLIT_RUNS[split], split):
        t = row["task"]
        hf[t] = max(hf.get(t, 0.0), row["diagnostics"]["u_rms_above_high"])
        if diverged(np.array(row["rms_per_trial_m"])):
            div.setdefault(t, set()).add(row["method"])
    oracles = suite_oracles()
    out = {}
    for t in sorted(meta, key=list(suite.TASKS).index):
        r = t30[t]
        out[t] = {
            "repeatable": bool(meta[t]["repeatable"]),
            "zn": r.get("zn-pid"),
            "force": min((r[m] for m in SUITE_LEARNERS["force"] if m in r), default=None),
            "observer": min((r[m] for m in SUITE_LEARNERS["observer-pd"] if m in r), default=None),
            **{m: r[m] for m in NOILC_LEARNERS},
            "oracles": {
                "noilc@force-pd": oracles.get((t, "force")),
                "noilc@observer-pd": oracles.get((t, "observer-pd")),
            },
            "hf": hf[t],
            "diverged": sorted(div.get(t, ())),
        }
    return out


def _mm_or_dash(x: float | None) -> str:
    """x [m] in mm to 3 decimals, or a dash when there is no figure."""
    return "–" if x is None else f"{1e3 * x:.3f}"


def _ratio_or_dash(a: float | None, b: float | None, fmt: str) -> str:
    """a / b in ``fmt``, or a dash when either figure is missing."""
    return "–" if a is None or b is None else f"{a / b:{fmt}}"


def _noilc_dev(split: str = "dev") -> str:
    lines = [
        "| task | ZN-PID | best earlier force-loop learner | noilc@force-pd | best earlier "
        "observer learner | noilc@observer-pd | best NOILC / ZN-PID | noilc@force-pd / force "
        "oracle | noilc@observer-pd / observer oracle | NOILC rows above 50 Hz | diverged |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|",
    ]

    for t, r in noilc_dev_figures(split).items():
        best = min(r[m] for m in NOILC_LEARNERS)
        rep = "" if r["repeatable"] else " (non-rep.)"
        mm = [_mm_or_dash(r[k]) for k in ("zn", "force", "noilc@force-pd", "observer")]
        cells = [
            f"{t}{rep}",
            *mm,
            _mm_or_dash(r["noilc@observer-pd"]),
            _ratio_or_dash(best, r["zn"], ".3f"),
            *(_ratio_or_dash(r[m], r["oracles"][m], ".2f") for m in NOILC_LEARNERS),
            f"{r['hf']:.3f}",
            ", ".join(r["diverged"]) or "none",
        ]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


#: the dev-suite runs of NOILC's model choice: (run, its ``noilc_model``)
NOILC_MODELS = (("noilc_dev", "checked"), ("noilc_dev_loop_model", "loop"))


#: the oracle loop of each NOILC row (:func:`suite_oracles`' keys)
NOILC_ORACLE_LOOP = {"noilc@force-pd": "force", "noilc@observer-pd": "observer-pd"}


def dev_choice_figures(
    runs: tuple[tuple[str, str], ...],
    *,
    today: tuple[str, ...] = (),
    oracle_folders: tuple[str, ...] = ORACLE_FOLDERS[:1],
    rows: dict[str, str] | None = None,
) -> dict[str, dict[Any, Any]]:
    """Per dev task, per (NOILC row, label) of the committed ``runs`` ((run, label) pairs, each
    one side of a design choice): the trial-30 RMS (mean of 3 seeds) [m], its ratio to the
    row's loop's noise-aware oracle (None without one), the seeds that diverged (the suite's
    rule), the worst seed's command RMS above 50 Hz, the mean over trials 26-30 [m] and the
    tuning env steps (summed over seeds); and the task's ``repeatable`` flag. Rows other than
    ``rows``' ({row: its loop's oracle key}; None: :data:`NOILC_ORACLE_LOOP`) are left out.
    The runs named in ``today`` have their force-loop
    rows on the valve-lag task at today's defaults (:func:`rows_with`). The oracles are
    ``oracle_folders``' (by default the first: the design runs before the force loop adapted
    to a slow valve were made, and their choices read, at its design bandwidths)."""
    from agents.bench.aggregate import diverged

    loops = NOILC_ORACLE_LOOP if rows is None else rows
    oracles = suite_oracles(oracle_folders)
    out: dict[str, dict[Any, Any]] = {}
    for name, label in runs:
        res = _load_path(FIGURES / name / "results.json")
        meta = res["meta"]["tasks"]
        for row in rows_with(name, "dev") if name in today else res["runs"]:
            t, m = row["task"], row["method"]
            if m not in loops:
                continue
            c = np.asarray(row["rms_per_trial_m"])
            r = out.setdefault(t, {"repeatable": bool(meta[t]["repeatable"])})
            d = r.setdefault((m, label), {"t30": [], "last5": [], "diverged": [], "hf": 0.0,
                                          "tuning_steps": 0})  # fmt: skip
            d["t30"].append(float(c[29]))
            d["last5"].append(float(c[25:30].mean()))
            d["hf"] = max(d["hf"], float(row["diagnostics"]["u_rms_above_high"]))
            d["tuning_steps"] += int(row["tuning_steps"])
            if diverged(c):
                d["diverged"].append(int(row["seed"]))
    for t, r in out.items():
        for key, d in list(r.items()):
            if key == "repeatable":
                continue
            d["t30"], d["last5"] = float(np.mean(d["t30"])), float(np.mean(d["last5"]))
            o = oracles.get((t, loops[key[0]]))
            d["oracle_ratio"] = None if o is None else d["t30"] / o
    order = list(suite.TASKS)
    return dict(sorted(out.items(), key=lambda kv: order.index(kv[0])))


def dev_choice_summary(
    f: dict[str, dict[Any, Any]], keys: list[tuple[str, str]]
) -> dict[tuple[str, str], dict[str, Any]]:
    """Per (row, label) of ``keys``, over the repeatable tasks of ``f``
    (:func:`dev_choice_figures`): how many are within 1.5× of the loop's noise-aware oracle
    (``within`` of ``tasks``) and the geometric mean of their trial-30 RMS [m]; over every
    task, how many have a worst-seed command above 0.05 above 50 Hz (``above``), the seeds that
    diverged and the tuning env steps (summed)."""
    rep = [t for t, r in f.items() if r["repeatable"]]
    out = {}
    for k in keys:
        ratios = [f[t][k]["oracle_ratio"] for t in rep]
        out[k] = {
            "within": sum(x is not None and x <= 1.5 for x in ratios),
            "tasks": len(rep),
            "geomean": float(np.exp(np.mean([np.log(f[t][k]["t30"]) for t in rep]))),
            "above": sum(r[k]["hf"] > 0.05 for r in f.values()),
            "diverged": sum(len(r[k]["diverged"]) for r in f.values()),
            "tuning_steps": sum(r[k]["tuning_steps"] for r in f.values()),
        }
    return out


def noilc_model_figures() -> dict[str, dict[str, Any]]:
    """:func:`dev_choice_figures` of the model choice (:data:`NOILC_MODELS`), keyed by (NOILC
    row, model)."""
    return dev_choice_figures(NOILC_MODELS)


def noilc_model_summary() -> dict[tuple[str, str], dict[str, Any]]:
    """:func:`dev_choice_summary` of :func:`noilc_model_figures`, per (NOILC row, model)."""
    keys = [(m, c) for m in NOILC_LEARNERS for _, c in NOILC_MODELS]
    return dev_choice_summary(noilc_model_figures(), keys)


def _two_loop_choice(choices: tuple[tuple[str, str], ...]) -> str:
    """The table of a dev-suite design choice of both NOILC rows: per task each (row, side)'s
    trial-30 RMS and its ratio to the loop's oracle, and the seeds that diverged.

    Args:
        choices: (committed run, label of its side) pairs.
    """
    labels = [c for _, c in choices]
    head = [f"{m.split('@')[1]}: {c}" for m in NOILC_LEARNERS for c in labels]
    lines = [
        "| task | " + " | ".join(f"{h} [mm]" for h in head) + " | "
        + " | ".join(f"{h} / oracle" for h in head) + " | diverged seeds |",
        "|---|" + "---:|" * (2 * len(head)) + "---|",
    ]  # fmt: skip
    for t, r in dev_choice_figures(choices).items():
        keys = [(m, c) for m in NOILC_LEARNERS for c in labels]
        rep = "" if r["repeatable"] else " (non-rep.)"
        div = [f"{m.split('@')[1]} {c}: {', '.join(map(str, r[(m, c)]['diverged']))}"
               for m, c in keys if r[(m, c)]["diverged"]]  # fmt: skip
        cells = [f"{t}{rep}", *(f"{1e3 * r[k]['t30']:.3f}" for k in keys)]
        cells += ["–" if r[k]["oracle_ratio"] is None else f"{r[k]['oracle_ratio']:.2f}"
                  for k in keys]  # fmt: skip
        cells.append("; ".join(div) or "none")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _noilc_model() -> str:
    return _two_loop_choice(NOILC_MODELS)


#: the dev-suite runs of where NOILC's decreasing gain acts: (run, its ``noilc_decay_on``)
NOILC_DECAY_ON = (("noilc_dev_loop_model", "step"), ("noilc_dev_decay_update", "update"))


def decay_on_summary() -> dict[tuple[str, str], dict[str, Any]]:
    """:func:`dev_choice_summary` of the ``noilc_decay_on`` choice, per (NOILC row, side)."""
    keys = [(m, c) for m in NOILC_LEARNERS for _, c in NOILC_DECAY_ON]
    return dev_choice_summary(dev_choice_figures(NOILC_DECAY_ON), keys)


def _decay_on() -> str:
    table = _two_loop_choice(NOILC_DECAY_ON)
    s = decay_on_summary()
    cells = [f"{s[k]['within']} of {s[k]['tasks']} within 1.5×; {1e3 * s[k]['geomean']:.3f}; "
             f"{s[k]['above']} above 0.05" for k in s]  # fmt: skip
    n = len(s)
    return table + (
        "\n| **repeatable tasks within 1.5× of the oracle; geometric mean [mm]; tasks above "
        "0.05 above 50 Hz** | "
        + " | ".join(cells)
        + " |"
        + " |" * n
        + f" {sum(v['diverged'] for v in s.values())} seeds |"
    )


def _observer_dev(split: str = "dev") -> str:
    lines = [
        "| task | ZN-PID | best fuzzy-loop learner | best force-loop learner | observer-pd | "
        "q-ilc@observer-pd | wilc-tf@observer-pd | best observer / ZN-PID | best observer / best "
        "force | force oracle | worst force learner / oracle | observer oracle | worst "
        "observer learner / oracle | observer rows above 50 Hz | diverged |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|",
    ]

    for t, r in observer_dev_figures(split).items():
        best = min(r["q-ilc@observer-pd"], r["wilc-tf@observer-pd"])
        rep = "" if r["repeatable"] else " (non-rep.)"
        cells = []
        for loop in SUITE_LEARNERS:
            o, mine = r["oracles"][loop], r["learners"][loop]
            worst = max(mine.values()) if mine else None
            cells += [_mm_or_dash(o), _ratio_or_dash(worst, o, ".2f")]
        keys = ("zn", "fuzzy", "force", "alone", "q-ilc@observer-pd", "wilc-tf@observer-pd")
        head = [f"{t}{rep}", *(_mm_or_dash(r[k]) for k in keys)]
        head += [_ratio_or_dash(best, r["zn"], ".3f"), _ratio_or_dash(best, r["force"], ".2f")]
        tail = [f"{r['hf']:.3f}", ", ".join(r["diverged"]) or "none"]
        lines.append("| " + " | ".join(head + cells + tail) + " |")
    return "\n".join(lines)


def _suite_oracles() -> str:
    lines = [
        "| task | split | loop | started from | knots every 10: replayed [mm] | "
        "knots every 20: replayed [mm] | the oracle [mm] | env steps |",
        "|---|---|---|---|---:|---:|---:|---:|",
    ]
    order = list(suite.TASKS)
    runs = suite_oracle_runs()
    for (t, loop), by in sorted(runs.items(), key=lambda kv: (order.index(kv[0][0]), kv[0][1])):
        first = next(iter(by.values()))

        def rep(s: int, by: dict[int, Any] = by) -> str:
            return f"{1e3 * by[s]['replayed_mean_rms_m']:.3f}" if s in by else "–"

        best = min(float(o["replayed_mean_rms_m"]) for o in by.values())
        steps = sum(int(o["search_env_steps"]) for o in by.values())
        lines.append(
            f"| {t} | {suite.get(t).split} | {loop} | {first['start']} | "
            f"{rep(10)} | {rep(20)} | {1e3 * best:.3f} | "
            f"{steps:,} |"
        )
    return "\n".join(lines)


def _observer_sweep() -> str:
    lines = [
        "| task | case | RMS [mm] | non-repeatable [mm] | command above 50 Hz |",
        "|---|---|---:|---:|---:|",
    ]
    for r in _load("observer_sweep")["rows"]:
        lines.append(
            f"| {r['task']} | {r['case']} | {1e3 * r['rms_m']:.3f} | "
            f"{1e3 * r['nonrepeatable_m']:.3f} | {r['u_above_50hz']:.3f} |"
        )
    return "\n".join(lines)


def _observer_oracles() -> str:
    lines = [
        "| task | loop | draws | started from | its RMS over the draws [mm] | search RMS over "
        "its draws [mm] | replayed on fresh draws [mm] | iterations | env steps |",
        "|---|---|---:|---|---:|---:|---:|---:|---:|",
    ]
    for path in sorted((FIGURES / "oracle_noise").glob("oracle_*_draws*.json")):
        o = _load_path(path)
        lines.append(
            f"| {o['task']} | {o['loop']} | {o['draws']} | {o['start']} | "
            f"{1e3 * o['history'][0][1]:.4f} | {1e3 * o['search_rms_m']:.4f} | "
            f"{1e3 * o['replayed_mean_rms_m']:.4f} | {o['history'][-1][0]} | "
            f"{o['search_env_steps']:,} |"
        )
    return "\n".join(lines)


#: what each throughput case trains (benchmarks/rl_throughput.py)
THROUGHPUT_CASES = {
    "sb3-pendulum": "plain SB3 PPO, `Pendulum-v1`, the project's plants and rollout",
    "sb3-pendulum-search": "plain SB3 PPO, `Pendulum-v1`, 8 envs × 256 (the search's layout)",
    "sb3-servo": "plain SB3 PPO, `PneumaticServo-v0`, the project's plants and rollout",
    "project": "`train_ppo` as the `ppo` row trains, evaluations included",
    "project-no-eval": "the same without the evaluations during training",
    "baseline": "`train_ppo` of the source tree before this layout (8 plants in phase × 256)",
}


def _rl_throughput() -> str:
    res = _load("rl_throughput")
    med = res["median"]
    ref = [c for c in ("baseline", "sb3-pendulum", "sb3-pendulum-search") if c in med]
    lines = [
        "| case | what it trains | env steps/s, median | runs | "
        + " | ".join(f"against `{c}`" for c in ref)
        + " |",
        "|---|---|---:|---|" + "---:|" * len(ref),
    ]
    for case, rs in res["runs"].items():
        each = ", ".join(f"{r['steps_per_s']:.0f}" for r in rs)
        ratios = " | ".join(f"{med[case] / med[c]:.2f}" for c in ref)
        lines.append(
            f"| `{case}` | {THROUGHPUT_CASES.get(case, '')} | {med[case]:.0f} | {each} | {ratios} |"
        )
    return "\n".join(lines)


#: the force loop's learners on ``valve-lag-8ms`` with ``--force-adapt on`` and the committed
#: runs of the same rows without it: (row, run without)
FORCE_ADAPT_ROWS = (
    ("force-pd", "families_dev"),
    ("q-ilc-force", "families_dev"),
    ("noilc@force-pd", "noilc_dev_loop_model"),
    ("wilc-tf", "families_dev"),
)


def _row_figures(run: str, row: str, task: str) -> dict[str, Any] | None:
    """``row``'s trial-30 RMS per seed [m] ("rms30_m", in seed order) and its worst seed's
    command RMS above 50 Hz ("hf") on ``task`` in the committed ``run``; None if it has none."""
    res = _load_path(FIGURES / run / "results.json")
    rs = sorted(
        (r for r in res["runs"] if r["method"] == row and r["task"] == task),
        key=lambda r: r["seed"],
    )
    if not rs:
        return None
    return {
        "rms30_m": [r["rms_per_trial_m"][29] for r in rs],
        "hf": max(r["diagnostics"]["u_rms_above_high"] for r in rs),
    }


def force_adapt_figures(task: str = "valve-lag-8ms") -> dict[str, dict[str, Any]]:
    """Per row of :data:`FORCE_ADAPT_ROWS`: :func:`_row_figures` ``without`` and ``with`` the
    force loop's valve-lag adaptation."""
    return {
        row: {"without": _row_figures(run, row, task), "with": _row_figures(
            "force_adapt_valve8", row, task)}
        for row, run in FORCE_ADAPT_ROWS
    }  # fmt: skip


def _force_adapt() -> str:
    f = force_adapt_figures()
    lines = [
        "| row | trial 30 without, mean [mm] | trial 30 with `--force-adapt on`, per seed "
        "[mm] | with, mean [mm] | command above 50 Hz without / with, worst seed |",
        "|---|---:|---|---:|---:|",
    ]
    for row, v in f.items():
        w, a = v["without"], v["with"]
        each = ", ".join(f"{1e3 * x:.3f}" for x in a["rms30_m"])
        lines.append(
            f"| {row} | {1e3 * np.mean(w['rms30_m']):.3f} | {each} | "
            f"{1e3 * np.mean(a['rms30_m']):.3f} | {w['hf']:.3f} / {a['hf']:.3f} |"
        )
    return "\n".join(lines)


#: per valve-lag task: (its split, the runs of its rows at the design bandwidths: the
#: families run and NOILC's suite run, the run with the delay rule or None)
FORCE_PHASE_TASKS = {
    "valve-lag-8ms": ("dev", ("families_dev", "noilc_dev_loop_model"), "force_adapt_valve8"),
    "valve-lag-5ms": ("test", ("families_test", "noilc_test"), None),
}


def force_phase_figures() -> dict[str, dict[str, Any]]:
    """Per valve-lag task (:data:`FORCE_PHASE_TASKS`): ZN-PID's trial-30 RMS ("zn", mean of
    the seeds [m]) and, per row of :data:`FORCE_ADAPT_ROWS`, its trial-30 RMS per seed [m]
    and worst seed's command RMS above 50 Hz at the design bandwidths ("design"), with the
    delay rule ("delay", None where not run) and with today's defaults, the phase rule
    ("phase", :data:`FORCE_ADAPTED`)."""

    def of(runs: tuple[str, ...], row: str, task: str) -> dict[str, Any] | None:
        """The first of ``runs`` that has ``row`` on ``task``: :func:`_row_figures`."""
        return next((f for run in runs if (f := _row_figures(run, row, task))), None)

    out: dict[str, dict[str, Any]] = {}
    for task, (split, design, delay) in FORCE_PHASE_TASKS.items():
        zn = of(design[:1], "zn-pid", task)
        if zn is None:
            raise ValueError(f"{design[0]} has no zn-pid row on {task}")
        out[task] = {"zn": float(np.mean(zn["rms30_m"]))}
        for row, _ in FORCE_ADAPT_ROWS:
            out[task][row] = {
                "design": of(design, row, task),
                "delay": None if delay is None else of((delay,), row, task),
                "phase": of((FORCE_ADAPTED[split],), row, task),
            }
    return out


def _force_phase() -> str:
    lines = [
        "| task | row | design bandwidths [mm] | delay rule [mm] | phase rule (default), per "
        "seed [mm] | phase rule, mean [mm] | phase rule / ZN-PID | above 50 Hz, worst seed: "
        "design / delay / phase |",
        "|---|---|---:|---:|---|---:|---:|---:|",
    ]
    for task, f in force_phase_figures().items():
        for row, _ in FORCE_ADAPT_ROWS:
            v = f[row]
            d, g, p = v["design"], v["delay"], v["phase"]
            each = ", ".join(f"{1e3 * x:.3f}" for x in p["rms30_m"])
            hf = " / ".join("–" if x is None else f"{x['hf']:.3f}" for x in (d, g, p))
            lines.append(
                f"| {task} | {row} | {1e3 * np.mean(d['rms30_m']):.3f} | "
                + ("–" if g is None else f"{1e3 * np.mean(g['rms30_m']):.3f}")
                + f" | {each} | {1e3 * np.mean(p['rms30_m']):.3f} | "
                f"{np.mean(p['rms30_m']) / f['zn']:.3f} | {hf} |"
            )
    return "\n".join(lines)


#: the valves between the default task's and ``valve-lag-5ms`` (off-suite dev plants of
#: ``benchmarks/tasks/valve_between.toml``): the run at the defaults (the dead zone at 0.7)
#: and the run that always adapts (``--force-adapt-below 1``)
VALVE_BETWEEN = {"dead zone": "valve_between", "always": "valve_between_adapt"}
VALVE_BETWEEN_ROWS = ("force-pd", "noilc@force-pd", "wilc-tf")


def valve_between_figures() -> dict[str, dict[str, dict[str, Any]]]:
    """Per task and row of the :data:`VALVE_BETWEEN` runs: per side, the trial-30 RMS per
    seed [m] ("rms30_m"), the worst seed's command RMS above 50 Hz ("hf"), the bandwidths'
    scale per seed ("scale", ω_n over the design's 90 rad/s) and the seeds whose curve
    diverged ("diverged", :func:`agents.bench.aggregate.diverged`)."""
    from agents.bench.aggregate import diverged

    out: dict[str, dict[str, dict[str, Any]]] = {}
    for side, run in VALVE_BETWEEN.items():
        res = _load_path(FIGURES / run / "results.json")
        for r in sorted(res["runs"], key=lambda r: (r["task"], r["method"], r["seed"])):
            c = r["rms_per_trial_m"]
            v = (
                out.setdefault(r["task"], {})
                .setdefault(r["method"], {})
                .setdefault(side, {"rms30_m": [], "hf": 0.0, "scale": [], "diverged": []})
            )
            v["rms30_m"].append(c[29])
            v["hf"] = max(v["hf"], r["diagnostics"]["u_rms_above_high"])
            bw = (r.get("info") or {}).get("bandwidths")
            v["scale"].append(1.0 if bw is None else bw["wn"] / r["config"]["force_wn"])
            if diverged(c):
                v["diverged"].append(r["seed"])
    return out


def _valve_between() -> str:
    lines = [
        "| task | row | bandwidth scale per seed, always adapting | dead zone 0.7 (default), "
        "per seed [mm] | mean [mm] | always adapting, per seed [mm] | mean [mm] | above 50 Hz, "
        "worst seed: dead zone / always | diverged seeds |",
        "|---|---|---|---|---:|---|---:|---:|---|",
    ]
    for task, rows in valve_between_figures().items():
        for row in VALVE_BETWEEN_ROWS:
            d, a = rows[row]["dead zone"], rows[row]["always"]
            each = [", ".join(f"{1e3 * x:.3f}" for x in v["rms30_m"]) for v in (d, a)]
            scale = ", ".join(f"{x:.2f}" for x in a["scale"])
            div = len(d["diverged"]) + len(a["diverged"])
            lines.append(
                f"| {task} | {row} | {scale} | {each[0]} | {1e3 * np.mean(d['rms30_m']):.3f} | "
                f"{each[1]} | {1e3 * np.mean(a['rms30_m']):.3f} | "
                f"{d['hf']:.3f} / {a['hf']:.3f} | {div or 'none'} |"
            )
    return "\n".join(lines)


#: the observer loop's rows on ``valve-lag-8ms`` by the pure-delay rule (its default: the
#: committed run of each) and by the phase rule (``--observer-adapt-rule phase``)
OBSERVER_PHASE_ROWS = (
    ("observer-pd", "observer_dev"),
    ("noilc@observer-pd", "noilc_dev_loop_model"),
    ("wilc-tf@observer-pd", "observer_dev"),
)


def observer_phase_figures() -> dict[str, dict[str, Any]]:
    """Per row of :data:`OBSERVER_PHASE_ROWS` on ``valve-lag-8ms``: :func:`_row_figures` by
    the delay rule ("delay") and the phase rule ("phase"), the phase rule's mean bandwidth
    scale over the seeds ("scale", ω_n over the design's) and its non-repeatable RMS of
    trials 26–30 per seed [m] ("nr_m"); ``"zn"``: ZN-PID's trial-30 mean [m]."""
    task = "valve-lag-8ms"
    res = _load_path(FIGURES / "observer_phase_valve8" / "results.json")
    zn = _row_figures("families_dev", "zn-pid", task)
    if zn is None:
        raise ValueError(f"families_dev has no zn-pid row on {task}")
    out: dict[str, Any] = {"zn": float(np.mean(zn["rms30_m"]))}
    for row, run in OBSERVER_PHASE_ROWS:
        rs = sorted((r for r in res["runs"] if r["method"] == row), key=lambda r: r["seed"])
        out[row] = {
            "delay": _row_figures(run, row, task),
            "phase": _row_figures("observer_phase_valve8", row, task),
            "scale": float(
                np.mean([r["info"]["bandwidths"]["wn"] / r["config"]["observer_wn"] for r in rs])
            ),
            "nr_m": [r["diagnostics"]["nonrepeatable_rms_m"] for r in rs],
        }
    return out


def _observer_phase() -> str:
    f = observer_phase_figures()
    lines = [
        "| row | delay rule (default), per seed [mm] | mean [mm] | phase rule, per seed [mm] | "
        "mean [mm] | phase rule / ZN-PID | non-repeatable, trials 26–30, phase rule [mm] | "
        "above 50 Hz, worst seed: delay / phase |",
        "|---|---|---:|---|---:|---:|---|---:|",
    ]
    for row, _ in OBSERVER_PHASE_ROWS:
        v = f[row]
        d, p = v["delay"], v["phase"]
        each = [", ".join(f"{1e3 * x:.3f}" for x in w["rms30_m"]) for w in (d, p)]
        nr = ", ".join(f"{1e3 * x:.3f}" for x in v["nr_m"])
        lines.append(
            f"| {row} | {each[0]} | {1e3 * np.mean(d['rms30_m']):.3f} | {each[1]} | "
            f"{1e3 * np.mean(p['rms30_m']):.3f} | {np.mean(p['rms30_m']) / f['zn']:.3f} | {nr} | "
            f"{d['hf']:.3f} / {p['hf']:.3f} |"
        )
    return "\n".join(lines)


#: Q-ILC's lead grid on the observer loop: the dev-suite run at the defaults (leads 5, 10,
#: 20) and the run with leads 10, 20, 40: (committed run, label)
OBSERVER_QILC_LEADS = (("observer_dev", "leads 5-20"), ("observer_qilc_leads40", "leads 10-40"))
#: the same row ranking its grid on the mean of its last 3 tuning trials
OBSERVER_QILC_SELECT = (("observer_dev", "last trial"), ("observer_qilc_select3", "last 3 trials"))
OBSERVER_QILC_ROW = {"q-ilc@observer-pd": "observer-pd"}


#: the observer loop's suite rows at its defaults and with ζ 1.2 (``--observer-zeta 1.2``),
#: every dev task: (committed run, label)
OBSERVER_DEV_ZETA = (("observer_dev", "ζ 0.8"), ("observer_dev_zeta12", "ζ 1.2"))
#: its learners, each with its loop's oracle key
OBSERVER_DEV_ZETA_ROWS = {"q-ilc@observer-pd": "observer-pd", "wilc-tf@observer-pd": "observer-pd"}


def observer_dev_zeta_summary() -> dict[tuple[str, str], dict[str, Any]]:
    """:func:`dev_choice_summary` of the observer loop's learners at ζ 0.8 and 1.2
    (:data:`OBSERVER_DEV_ZETA`), per (row, side)."""
    f = dev_choice_figures(OBSERVER_DEV_ZETA, rows=OBSERVER_DEV_ZETA_ROWS)
    keys = [(m, c) for m in OBSERVER_DEV_ZETA_ROWS for _, c in OBSERVER_DEV_ZETA]
    return dev_choice_summary(f, keys)


def _rows_choice_table(
    f: dict[str, dict[Any, Any]],
    keys: list[tuple[str, str]],
    heads: list[str],
    *,
    leads: bool = False,
    diverged: str = "diverged seeds",
    pad: int,
) -> str:
    """The table of a dev-suite choice per (row, side) of ``keys`` (:func:`dev_choice_figures`'
    ``f``, its columns headed by ``heads``): per task each key's trial-30 RMS and its ratio to
    the oracle, with ``leads`` the lead each seed's grid picked, the worst seed's command above
    50 Hz and the diverged seeds; then the :func:`dev_choice_summary` row, ``pad`` empty cells
    after it."""
    lines = [
        "| task | " + " | ".join(f"{h} [mm]" for h in heads) + " | "
        + " | ".join(f"{h} / oracle" for h in heads) + " | "
        + ("".join(f"lead picked, {h} | " for h in heads) if leads else "")
        + f"above 50 Hz, worst seed | {diverged} |",
        "|---|" + "---:|" * (2 * len(keys)) + ("---|" * len(keys) if leads else "")
        + ("---:|---|" if leads else "---|---|"),
    ]  # fmt: skip
    for t, r in f.items():
        rep = "" if r["repeatable"] else " (non-rep.)"
        cells = [f"{t}{rep}", *(f"{1e3 * r[k]['t30']:.3f}" for k in keys)]
        cells += ["–" if r[k]["oracle_ratio"] is None else f"{r[k]['oracle_ratio']:.2f}"
                  for k in keys]  # fmt: skip
        if leads:
            cells += [", ".join(map(str, r[k]["leads"])) for k in keys]
        cells.append(" / ".join(f"{r[k]['hf']:.3f}" for k in keys))
        div = [len(r[k]["diverged"]) for k in keys]
        cells.append(" / ".join(map(str, div)) if any(div) else "none")
        lines.append("| " + " | ".join(cells) + " |")
    s = dev_choice_summary(f, keys)
    cells = [
        f"{s[k]['within']} of {s[k]['tasks']} within 1.5×; {1e3 * s[k]['geomean']:.3f}; "
        f"{s[k]['above']} above 0.05"
        for k in keys
    ]
    lines.append(
        "| **repeatable tasks within 1.5× of the oracle; geometric mean [mm]; tasks above 0.05 "
        "above 50 Hz** | " + " | ".join(cells) + " |" + " |" * pad
    )
    return "\n".join(lines)


def _observer_dev_zeta() -> str:
    f = dev_choice_figures(OBSERVER_DEV_ZETA, rows=OBSERVER_DEV_ZETA_ROWS)
    keys = [(m, c) for m in OBSERVER_DEV_ZETA_ROWS for _, c in OBSERVER_DEV_ZETA]
    heads = [f"{m.split('@')[0]}, {c}" for m, c in keys]
    return _rows_choice_table(f, keys, heads, pad=len(keys) + 2)


def observer_qilc_figures(
    runs: tuple[tuple[str, str], ...] = OBSERVER_QILC_LEADS,
) -> dict[str, dict[Any, Any]]:
    """:func:`dev_choice_figures` of ``q-ilc@observer-pd`` on both sides of ``runs``
    (:data:`OBSERVER_QILC_LEADS` or :data:`OBSERVER_QILC_SELECT`), with the lead each seed's
    grid picked ("leads")."""
    f = dev_choice_figures(runs, rows=OBSERVER_QILC_ROW)
    for name, label in runs:
        res = _load_path(FIGURES / name / "results.json")
        for r in sorted(res["runs"], key=lambda r: r["seed"]):
            if r["method"] in OBSERVER_QILC_ROW:
                d = f[r["task"]][(r["method"], label)]
                d.setdefault("leads", []).append(int(r["info"]["hyperparameters"]["lead"]))
    return f


def _observer_qilc(runs: tuple[tuple[str, str], ...] = OBSERVER_QILC_LEADS) -> str:
    (row,) = OBSERVER_QILC_ROW
    keys = [(row, label) for _, label in runs]
    return _rows_choice_table(
        observer_qilc_figures(runs),
        keys,
        [c for _, c in keys],
        leads=True,
        diverged="diverged seeds (each side)",
        pad=2 * len(keys) + 1,
    )


#: the dev-suite runs of ``noilc@force-pd`` without and with the force loop's valve-lag
#: adaptation: (committed run, label)
FORCE_ADAPT_DEV = (("noilc_dev_loop_model", "without"), ("noilc_dev_force_adapt", "with"))


#: the same with the adaptation's dead zone (``--force-adapt-below 0.7``)
FORCE_ADAPT_DZ = (("noilc_dev_loop_model", "without"), ("noilc_dev_force_adapt_dz", "with"))
#: the dev-suite runs of ``noilc@force-pd`` at today's defaults and with the force loop's
#: command target (``force_hf_target``): (committed run, label)
FORCE_HF = (("noilc_dev_loop_model", "defaults"), ("noilc_dev_force_hf", "target"))
#: how :data:`FORCE_HF`'s table reads them: the defaults' valve-lag rows and oracles as today
FORCE_HF_KW: dict[str, Any] = {
    "today": ("noilc_dev_loop_model",),
    "oracle_folders": ORACLE_FOLDERS,
}


#: the dev-suite runs of ``noilc@observer-pd`` at the observer loop's defaults and with
#: ζ = 1.2 (``--observer-zeta 1.2``): (committed run, label)
OBSERVER_ZETA_DEV = (("noilc_dev_loop_model", "ζ 0.8"), ("noilc_dev_observer_zeta12", "ζ 1.2"))
#: how :data:`OBSERVER_ZETA_DEV`'s table reads them: the observer loop's NOILC row
OBSERVER_ZETA_KW: dict[str, Any] = {"row": "noilc@observer-pd"}


def force_adapt_dev_figures(
    runs: tuple[tuple[str, str], ...] = FORCE_ADAPT_DEV, row: str = "noilc@force-pd", **kw: Any
) -> dict[str, dict[str, Any]]:
    """Per dev task: ``row``'s :func:`dev_choice_figures` (``kw`` passed on) for both sides of
    ``runs`` (:data:`FORCE_ADAPT_DEV`, :data:`FORCE_ADAPT_DZ`, :data:`FORCE_HF` or, with
    ``row`` ``noilc@observer-pd``, :data:`OBSERVER_ZETA_DEV`), and the task's ``repeatable``
    flag."""
    return {
        t: {"repeatable": r["repeatable"]} | {label: r[(row, label)] for _, label in runs}
        for t, r in dev_choice_figures(runs, **kw).items()
    }


def force_adapt_dev_summary(
    runs: tuple[tuple[str, str], ...] = FORCE_ADAPT_DEV, row: str = "noilc@force-pd", **kw: Any
) -> dict[str, dict[str, Any]]:
    """Per side of ``runs``: :func:`dev_choice_summary` of ``row`` (``kw`` passed on to
    :func:`dev_choice_figures`)."""
    f = dev_choice_figures(runs, **kw)
    s = dev_choice_summary(f, [(row, label) for _, label in runs])
    return {label: v for (_, label), v in s.items()}


def _force_adapt_dev(
    runs: tuple[tuple[str, str], ...] = FORCE_ADAPT_DEV, row: str = "noilc@force-pd", **kw: Any
) -> str:
    (_, a_label), (_, b_label) = runs
    lines = [
        f"| task | {a_label} [mm] | {b_label} [mm] | {a_label} / oracle | {b_label} / oracle | "
        f"above 50 Hz {a_label} / {b_label}, worst seed | diverged seeds {a_label} / "
        f"{b_label} |",
        "|---|---:|---:|---:|---:|---:|---|",
    ]

    def ratio(x: float | None) -> str:
        return "–" if x is None else f"{x:.2f}"

    for t, r in force_adapt_dev_figures(runs, row, **kw).items():
        a, b = r[a_label], r[b_label]
        lines.append(
            f"| {t} | {1e3 * a['t30']:.3f} | {1e3 * b['t30']:.3f} | {ratio(a['oracle_ratio'])} | "
            f"{ratio(b['oracle_ratio'])} | {a['hf']:.3f} / {b['hf']:.3f} | "
            f"{len(a['diverged'])} / {len(b['diverged'])} |"
        )
    s = force_adapt_dev_summary(runs, row, **kw)
    a, b = s[a_label], s[b_label]
    lines.append(
        f"| **repeatable tasks within 1.5× of the oracle; geometric mean** | "
        f"{a['within']} of {a['tasks']}; {1e3 * a['geomean']:.3f} | "
        f"{b['within']} of {b['tasks']}; {1e3 * b['geomean']:.3f} | | | "
        f"{a['above']} / {b['above']} tasks above 0.05 | {a['diverged']} / {b['diverged']} |"
    )
    return "\n".join(lines)


def _rl_update_ceiling() -> str:
    res = _load("rl_update_ceiling")
    med, ceil, pend = res["median"], res["update_ceiling"], res["median"]["sb3-pendulum"]
    lines = [
        "| case | what it trains | env steps/s, median | inside `PPO.train`, median [s] | "
        "update's share of the wall time | update-only ceiling, median [env steps/s] | "
        "ceiling against `sb3-pendulum` |",
        "|---|---|---:|---:|---:|---:|---:|",
    ]
    for case, rs in res["runs"].items():
        upd = statistics.median(r["update_s"] for r in rs)
        share = statistics.median(r["update_s"] / r["wall_s"] for r in rs)
        lines.append(
            f"| `{case}` | {THROUGHPUT_CASES.get(case, '')} | {med[case]:.0f} | {upd:.2f} | "
            f"{100 * share:.0f} % | {ceil[case]:.0f} | {ceil[case] / pend:.2f} |"
        )
    return "\n".join(lines)


#: the training env steps the layout table reads the curves at
LAYOUT_AT = (200_000, 600_000, 1_000_000)


def layout_point(curve: list[list[float]], at: int) -> float:
    """The curve's value at the evaluation nearest ``at`` env steps.

    Args:
        curve: (env steps, value) pairs.
        at: the env steps asked for.

    Returns:
        The value.
    """
    return min(curve, key=lambda p: abs(p[0] - at))[1]


def _ppo_layout() -> str:
    res = _load("ppo_layout")
    at = " / ".join(f"{a / 1e6:g}" for a in LAYOUT_AT)
    lines = [
        f"| layout | plants | rollout | trials | seeds | measured RMS after {at} M steps, mean "
        "[mm] | true RMS after training, mean (min–max) [mm] | env steps/s beside a second "
        "training |",
        "|---|---:|---:|---|---:|---:|---:|---:|",
    ]
    for name, row in res["layouts"].items():
        envs, rollout = name.rstrip("s").split("x")
        stagger = name.endswith("s")
        curve = " / ".join(f"{1e3 * layout_point(row['curve_mean_m'], a):.2f}" for a in LAYOUT_AT)
        f = row["final_true_rms_m"]
        lines.append(
            f"| `{name}` | {envs} | {rollout} | {'staggered' if stagger else 'in phase'} | "
            f"{row['seeds']} | {curve} | {1e3 * f['mean']:.2f} ({1e3 * f['min']:.2f}–"
            f"{1e3 * f['max']:.2f}) | {row['steps_per_s']:.0f} |"
        )
    return "\n".join(lines)


BLOCKS: dict[str, Callable[[], str]] = {
    "convergence": _convergence,
    "speed": _speed,
    "rl_throughput": _rl_throughput,
    "rl_update_ceiling": _rl_update_ceiling,
    "force_adapt": _force_adapt,
    "force_adapt_dev": _force_adapt_dev,
    "force_adapt_dz": lambda: _force_adapt_dev(FORCE_ADAPT_DZ),
    "force_hf": lambda: _force_adapt_dev(FORCE_HF, **FORCE_HF_KW),
    "observer_zeta12": _observer_zeta,
    "observer_dev_zeta": _observer_dev_zeta,
    "observer_reversal": lambda: _noilc_design(OBSERVER_REVERSAL, ("noilc@observer-pd",)),
    "observer_reversal_dev": lambda: _force_adapt_dev(OBSERVER_REVERSAL_DEV, **OBSERVER_ZETA_KW),
    "observer_zeta_dev": lambda: _force_adapt_dev(OBSERVER_ZETA_DEV, **OBSERVER_ZETA_KW),
    "ppo_layout": _ppo_layout,
    "rl_valve": _rl_valve,
    "cross_trial_dev": lambda: _cross_trial("cross_trial_dev"),
    "cross_trial_test": lambda: _cross_trial("cross_trial_test"),
    "cross_trial_dev_adapt": lambda: _cross_trial_pair("cross_trial_dev", "cross_trial_dev_adapt"),
    "cross_trial_dev_phase": lambda: _cross_trial_pair(
        "cross_trial_dev_adapt", "cross_trial_dev_phase"
    ),
    "cross_trial_dev_fine": lambda: _cross_trial_pair(
        "cross_trial_dev_phase", "cross_trial_dev_fine"
    ),
    "cross_trial_test_adapt": lambda: _cross_trial_pair(
        "cross_trial_test", "cross_trial_test_adapt"
    ),
    "bench": _bench,
    "suite": _suite,
    "stribeck": _stribeck,
    "robustness": _robustness,
    "oracle": _oracle,
    "diagnostics": _diagnostics,
    "newton_diagnostics": _newton_diagnostics,
    "precision": _precision,
    "safe_rl": _safe_rl,
    "force_suite": _force_suite,
    "force_test": lambda: _force_suite(("suite", "force_test"), "force_test"),
    "force_loop": _force_loop,
    "lifted": _lifted,
    "observer_lifted": lambda: _lifted("observer_lifted"),
    "force_oracles": _force_oracles,
    "rl": _rl,
    "generalization": _generalization,
    "ppo_search": lambda: _ppo_search("ppo_search"),
    "ppo_search_residual_force": lambda: _ppo_search("ppo_search_residual_force"),
    "ppo_search_residual_valve": lambda: _ppo_search("ppo_search_residual_valve"),
    "headline": _headline,
    "observer": _observer,
    "noilc_force": lambda: _observer("noilc_force", NOILC_ROWS),
    "noilc_design": _noilc_design,
    "observer_damping": lambda: _noilc_design(OBSERVER_DAMPING, ("noilc@observer-pd",)),
    "observer_cutoff": lambda: _noilc_design(OBSERVER_CUTOFF, ("noilc@observer-pd",)),
    "filter_probes": _filter_probes,
    "observer_qd": lambda: _noilc_design(OBSERVER_QD, ("noilc@observer-pd",)),
    "observer_qd_dev": lambda: _force_adapt_dev(OBSERVER_QD_DEV, **OBSERVER_ZETA_KW),
    "observer_qd_fresh": lambda: _noilc_design(OBSERVER_QD_FRESH, ("noilc@observer-pd",)),
    "observer_fast_dev": _fast_filter_use,
    "noilc_dev": _noilc_dev,
    "noilc_test": lambda: _noilc_dev("test"),
    "noilc_model": _noilc_model,
    "noilc_decay_on": _decay_on,
    "observer_families_dev": lambda: _families("observer_families_dev"),
    "force_phase": _force_phase,
    "valve_between": _valve_between,
    "observer_phase": _observer_phase,
    "observer_qilc_leads": _observer_qilc,
    "observer_qilc_select": lambda: _observer_qilc(OBSERVER_QILC_SELECT),
    "observer_families_test": lambda: _families("observer_families_test"),
    "observer_estimator": _observer_estimator,
    "observer_estimator_friction_model": lambda: _observer_estimator(
        "observer_estimator_friction_model"
    ),
    "observer_sweep": _observer_sweep,
    "observer_dev": _observer_dev,
    "observer_oracles": _observer_oracles,
    "observer_test": lambda: _observer_dev("test"),
    "observer_suite_oracles": _suite_oracles,
}


def _pattern(name: str) -> re.Pattern[str]:
    return re.compile(
        rf"(<!-- generated: {re.escape(name)} -->\n)(.*?)(<!-- end: {re.escape(name)} -->)",
        re.DOTALL,
    )


def blocks_in(text: str) -> dict[str, str]:
    """The generated blocks of a page's text: {name: content}."""
    out = {}
    for name in BLOCKS:
        m = _pattern(name).search(text)
        if m is not None:
            out[name] = m.group(2)
    return out


def available() -> list[str]:
    """The blocks whose committed results exist (a new benchmark's block appears with them)."""
    return [n for n in BLOCKS if SOURCES[n].exists()]


def render(text: str) -> str:
    """``text`` (one page) with every available generated block it holds rebuilt."""
    for name in available():
        build = BLOCKS[name]
        pat = _pattern(name)
        if pat.search(text):
            text = pat.sub(lambda m, b=build: m.group(1) + b() + "\n" + m.group(3), text)
    return text


def pages() -> dict[str, str]:
    """{page: its text} of :data:`PAGES` (relative paths)."""
    return {p: (ROOT / p).read_text() for p in PAGES}


def page_of(texts: dict[str, str]) -> dict[str, str]:
    """{block: the page that holds it}; every available block must be on exactly one page."""
    where: dict[str, list[str]] = {}
    for page, text in texts.items():
        for name in blocks_in(text):
            where.setdefault(name, []).append(page)
    missing = [n for n in available() if n not in where]
    twice = {n: ps for n, ps in where.items() if len(ps) > 1}
    if missing:
        raise ValueError(f"no page has the block(s) {', '.join(missing)} ({', '.join(PAGES)})")
    if twice:
        raise ValueError(f"blocks on more than one page: {twice}")
    return {n: ps[0] for n, ps in where.items()}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="only compare; exit 1 on a difference")
    args = ap.parse_args(argv)
    old = pages()
    where = page_of(old)
    new = {p: render(t) for p, t in old.items()}
    if args.check:
        differ = [
            f"{n} ({where[n]})"
            for p in PAGES
            for n, c in blocks_in(new[p]).items()
            if blocks_in(old[p]).get(n) != c
        ]
        if differ:
            print(f"generated blocks differ from the committed results: {', '.join(differ)}")
            return 1
        print(
            f"{len(where)} generated blocks on {len(PAGES)} pages agree with the committed results"
        )
        return 0
    for p in PAGES:
        if new[p] != old[p]:
            write_text(ROOT / p, new[p])
    print(f"rewrote {len(available())} blocks on {len(PAGES)} pages ({', '.join(PAGES)})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
