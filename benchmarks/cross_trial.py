"""The cross-trial learner against the hand-made ILC laws: an RL policy whose step is one trial
(:mod:`agents.rl.cross_trial`) trained on the dev tasks and run, unchanged, on the test tasks.

    python -m benchmarks.cross_trial --split test --seeds 3 --workers 2 \\
        --out benchmarks/figures/cross_trial_test

Every seed (a worker each): the force loop (``force-pd``) is built on each dev task through its
own counted rig, the law is trained with PPO on all of them at once
(:func:`agents.rl.cross_trial.train_cross_trial`, ``--ct-*`` its settings), then on each task of
``--split`` the force loop is built afresh (counted) and the trained law runs ``--trials``
trials from u^l = 0 on a fresh env (the report's: its true RMS is what the tables show; the law
sees what the sensors measure). ``--split dev`` runs it on the tasks it trained on, the design
check; ``--split test`` on the held-out tasks. Beside each task: Q-ILC, WILC and TF-WILC on the
same loop from the committed runs ``force_dev`` / ``force_test`` (their mean over 3 seeds; NOILC
learns in valve-command units and does not run on the force loop). The force loop's own
settings (``--force-*``, e.g. ``--force-adapt on``) apply to every task's loop, in training and
in the runs; the peers are the committed runs with the loop's defaults. Each seed writes its own
JSON into ``--out``, one already there is kept (a stopped run resumes; a folder holds one set of
settings: a kept seed with other settings is refused); ``summary.json`` holds the table.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import statistics
import sys
from pathlib import Path
from typing import Any

import numpy as np

from agents.core.io import write_json
from agents.core.settings import SettingError, add_options, collect

FIGURES = Path(__file__).resolve().parent / "figures"
#: the hand-made laws on the same loop, and the committed run of each split they come from
PEERS = ("q-ilc-force", "wilc-force", "wilc-tf")
PEER_RUNS = {"dev": "force_dev", "test": "force_test"}
#: the trials the table reads
READ = (1, 10, 30)


#: the force loop's settings of a seed written before they were recorded: its defaults then,
#: without the valve-lag adaptation; a setting a seed's record lacks had this value when it ran
UNRECORDED_LOOP = {
    "force_adapt": False,
    "force_adapt_below": 1.0,
    "force_adapt_rule": "delay",
    "force_hf_target": 0.0,
}
#: the settings that act only with ``force_adapt`` on
_ADAPT_ONLY = ("force_adapt_below", "force_adapt_rule")


def same_loop(was: dict[str, Any] | None, now: dict[str, Any]) -> bool:
    """Whether a kept seed's recorded loop settings (``was``; None: not recorded) run the same
    force loop as ``now``: a setting the record lacks had its :data:`UNRECORDED_LOOP` value
    (the defaults of the time), and the adaptation's own settings count only with it on."""

    def loop(d: dict[str, Any]) -> dict[str, Any]:
        then = json.loads(json.dumps(_loop_config_cls()(**UNRECORDED_LOOP).to_dict()))
        full = then | d
        if not full["force_adapt"]:
            for k in _ADAPT_ONLY:
                full.pop(k)
        return full

    return loop(was or {}) == loop(json.loads(json.dumps(now)))


def _config_cls() -> type:
    from agents.rl.configs import CrossTrialConfig

    return CrossTrialConfig


#: the loop every task's learner runs on
LOOP = "force-pd"


def _loop_config_cls() -> type:
    from agents import methods

    return methods.get_loop(LOOP).config_cls


def _run(job: tuple[int, dict[str, Any], dict[str, Any], str, int, Path]) -> str:
    """One seed (in a worker process): train on the dev tasks, run on the split's; writes its
    JSON and returns its path."""
    import gymnasium as gym

    import pneumatic_gym  # noqa: F401  (registers the env)
    from agents import methods  # noqa: F401  (registers the loops)
    from agents.core import registry
    from agents.core.agent import run_trials, trial_seeds
    from agents.core.registry import Context
    from agents.core.rig import Rig
    from agents.rl.cross_trial import CrossTrialAgent, LoopParts, train_cross_trial
    from pneumatic_gym import tasks

    seed, settings, loop_settings, split, trials, path = job
    cfg = _config_cls()(**settings)
    spec = registry.get_loop(LOOP)
    loop_cfg = spec.config_cls(**loop_settings)

    def loop_on(name: str, s: int) -> tuple[Rig, Any]:
        rig = Rig(tasks.get(name).config, name=name)
        return rig, spec.build(Context(rig, s), loop_cfg)

    train = [n for n in tasks.names() if tasks.get(n).split == "dev"]
    built = [loop_on(n, seed) for n in train]
    rigs = [r for r, _ in built]
    loop_steps = sum(r.env_steps for r in rigs)
    res = train_cross_trial(
        rigs, [LoopParts(lp.feedback, lp.actuator, lp.u_max) for _, lp in built], cfg, seed=seed
    )
    res.model.save(str(path.with_suffix(".zip")))
    runs = {}
    for name in [n for n in tasks.names() if tasks.get(n).split == split]:
        task = tasks.get(name).config
        rig, lp = loop_on(name, seed)
        agent = CrossTrialAgent(
            res.policy, cfg, lp.feedback(1), n_steps=task.n_steps, dt=task.dt,
            actuator=None if lp.actuator is None else lp.actuator(1), u_max=lp.u_max,
        )  # fmt: skip
        env = gym.make("PneumaticServo-v0", config=task)  # the report's env: the truth is seen
        hist = run_trials(env, agent, trials, seed=trial_seeds(seed, trials, 1, 0xC75), keep="none")
        runs[name] = {
            "rms_true_m": [float(v) for v in hist.rms_true[:, 0]],
            "rms_meas_m": [float(v) for v in hist.rms_meas[:, 0]],
            "loop_steps": rig.env_steps,
            "trial_steps": hist.env_steps,
        }
    write_json(
        path,
        {
            "seed": seed,
            "split": split,
            "settings": cfg.to_dict(),
            "loop_settings": loop_cfg.to_dict(),
            "train_tasks": train,
            "train_steps": res.env_steps,
            "train_loop_steps": loop_steps,
            "train_wall_s": res.wall_time,
            "curve": res.curve,
            "tasks": runs,
        },
    )
    return str(path)


def peers(split: str) -> dict[str, dict[str, list[float]]]:
    """The hand-made laws' mean true RMS per trial over their seeds, per task, from the split's
    committed run (``{task: {method: [m per trial]}}``; empty where the run is missing)."""
    path = FIGURES / PEER_RUNS[split] / "results.json"
    if not path.exists():
        return {}
    out: dict[str, dict[str, list[float]]] = {}
    rows: dict[tuple[str, str], list[list[float]]] = {}
    for r in json.loads(path.read_text())["runs"]:
        if r["method"] in PEERS:
            rows.setdefault((r["task"], r["method"]), []).append(r["rms_per_trial_m"])
    for (task, method), v in rows.items():
        out.setdefault(task, {})[method] = [float(x) for x in np.mean(v, axis=0)]
    return out


def summarize(out: Path, seeds: int, split: str) -> dict[str, Any]:
    """Per task: the law's true RMS at the trials of :data:`READ` (mean, min, max over the
    seeds), its trial-10-over-trial-1 ratio (every seed's), and the peers' at the same trials.

    Args:
        out: the run's folder.
        seeds: the seeds.
        split: the split run.

    Returns:
        ``{"tasks": {task: {...}}, "env_steps": {...}, "seeds": n}``.
    """
    runs = [
        json.loads(p.read_text()) for s in range(seeds) if (p := out / f"seed{s}.json").exists()
    ]
    if not runs:
        return {"tasks": {}, "env_steps": {}, "seeds": 0}
    ref = peers(split)
    table: dict[str, Any] = {}
    for task in runs[0]["tasks"]:
        curves = [r["tasks"][task]["rms_true_m"] for r in runs]
        row: dict[str, Any] = {}
        for k in READ:
            if k <= len(curves[0]):
                v = [c[k - 1] for c in curves]
                row[f"trial{k}_m"] = {"mean": statistics.fmean(v), "min": min(v), "max": max(v)}
        row["ratio10"] = [c[9] / c[0] for c in curves] if len(curves[0]) >= 10 else []
        row["peers"] = {
            m: {f"trial{k}_m": c[k - 1] for k in READ if k <= len(c)}
            for m, c in ref.get(task, {}).items()
        }
        table[task] = row
    steps = {
        "training": sum(r["train_steps"] for r in runs),
        "training_loops": sum(r["train_loop_steps"] for r in runs),
        "loops": sum(t["loop_steps"] for r in runs for t in r["tasks"].values()),
        "trials": sum(t["trial_steps"] for r in runs for t in r["tasks"].values()),
    }
    return {"tasks": table, "env_steps": steps | {"total": sum(steps.values())}, "seeds": len(runs)}


def markdown(summary: dict[str, Any]) -> str:
    """The summary's table: per task the law's true RMS at trials 1, 10 and 30 (mean over the
    seeds), every seed's trial-10-over-trial-1 ratio and the peers' trial 10.

    Args:
        summary: :func:`summarize`'s result (``summary.json``).

    Returns:
        A Markdown table.
    """
    names = {"q-ilc-force": "Q-ILC", "wilc-force": "WILC", "wilc-tf": "TF-WILC"}
    lines = [
        "| task | trial 1 [mm] | trial 10 [mm] | trial 30 [mm] | trial 10 / trial 1, per seed | "
        + " | ".join(f"{names[m]} trial 10 [mm]" for m in PEERS)
        + " |",
        "|---|---:|---:|---:|---|" + "---:|" * len(PEERS),
    ]
    for task, row in summary["tasks"].items():
        cells = [
            f"{1e3 * row[f'trial{k}_m']['mean']:.3f}" if f"trial{k}_m" in row else "–" for k in READ
        ]
        ratio = " / ".join(f"{v:.2f}" for v in row["ratio10"])
        peer = [
            f"{1e3 * row['peers'][m]['trial10_m']:.3f}" if m in row["peers"] else "–" for m in PEERS
        ]
        lines.append(f"| {task} | {' | '.join(cells)} | {ratio} | {' | '.join(peer)} |")
    return "\n".join(lines)


def markdown_pair(before: dict[str, Any], after: dict[str, Any]) -> str:
    """Two runs of the same split side by side (e.g. the loop's defaults, then a loop setting):
    per task each one's true RMS at trials 10 and 30 (mean over its seeds) and every seed's
    trial-10-over-trial-1 ratio, and Q-ILC's trial 10 from the split's committed peer run.

    Args:
        before: the first run's :func:`summarize` result.
        after: the second's, on the same tasks.

    Returns:
        A Markdown table.
    """
    lines = [
        "| task | before: trial 10 [mm] | before: trial 30 [mm] | before: trial 10 / trial 1 | "
        "after: trial 1 [mm] | after: trial 10 [mm] | after: trial 30 [mm] | "
        "after: trial 10 / trial 1 | Q-ILC trial 10 [mm] |",
        "|---|---:|---:|---|---:|---:|---:|---|---:|",
    ]

    def mm(row: dict[str, Any], k: int) -> str:
        return f"{1e3 * row[f'trial{k}_m']['mean']:.3f}"

    def ratios(row: dict[str, Any]) -> str:
        return " / ".join(f"{v:.2f}" for v in row["ratio10"])

    for task, new in after["tasks"].items():
        old = before["tasks"][task]
        q = new["peers"].get("q-ilc-force")
        peer = f"{1e3 * q['trial10_m']:.3f}" if q else "–"
        lines.append(
            f"| {task} | {mm(old, 10)} | {mm(old, 30)} | {ratios(old)} | {mm(new, 1)} | "
            f"{mm(new, 10)} | {mm(new, 30)} | {ratios(new)} | {peer} |"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Run (resumable), print the table and write ``summary.json``.

    Args:
        argv: the command line (None: ``sys.argv``).

    Returns:
        The exit code, 0.
    """
    argv = sys.argv[1:] if argv is None else argv
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--split", choices=("dev", "test"), required=True, help="tasks run on")
    ap.add_argument("--seeds", type=int, default=3, help="training seeds (3)")
    ap.add_argument("--trials", type=int, default=30, help="trials on each task (30)")
    ap.add_argument("--workers", type=int, default=2, help="processes (2)")
    ap.add_argument("--out", type=Path, required=True, help="the run's folder")
    groups = {"cross-trial": _config_cls(), "force-pd": _loop_config_cls()}
    add_options(ap, groups, scoped=False)
    args = ap.parse_args(argv)
    if args.seeds < 1 or args.workers < 1 or args.trials < 10:
        ap.error("--seeds and --workers must be positive and --trials at least 10")
    try:
        cfgs = collect(args, groups, ["cross-trial", "force-pd"])
    except SettingError as exc:
        ap.error(str(exc))
    settings, loop_settings = cfgs["cross-trial"].to_dict(), cfgs["force-pd"].to_dict()
    for kept in args.out.glob("seed*.json"):
        was = json.loads(kept.read_text())
        same = was["settings"] == json.loads(json.dumps(settings)) and same_loop(
            was.get("loop_settings"), loop_settings
        )
        if not same or was["split"] != args.split:
            ap.error(f"--out {args.out} holds {kept.name} with other settings or split")
    args.out.mkdir(parents=True, exist_ok=True)
    jobs = [
        (s, settings, loop_settings, args.split, args.trials, args.out / f"seed{s}.json")
        for s in range(args.seeds)
        if not (args.out / f"seed{s}.json").exists()
    ]
    if jobs:
        with mp.get_context("spawn").Pool(min(args.workers, len(jobs)), maxtasksperchild=1) as p:
            for path in p.imap_unordered(_run, jobs):
                print(f"wrote {path}", flush=True)
    summary = summarize(args.out, args.seeds, args.split)
    write_json(args.out / "summary.json", {"argv": argv, "split": args.split} | summary)
    print(markdown(summary))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
