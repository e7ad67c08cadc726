"""How PPO's training plants are laid out, against learning per env step and speed: the design
study behind ``PPOConfig``'s ``ppo_envs``, ``ppo_rollout`` and ``ppo_stagger`` (the other
hyperparameters are the search's, ``benchmarks/ppo_search.py``, which ran at 8 plants in phase).

A layout is ``ENVSxROLLOUT`` with a trailing ``s`` for staggered trials (each plant's trial out
of phase, :class:`~agents.rl.sb3.PolicyVecEnv`): ``8x256`` is the search's layout, ``128x128s``
128 staggered plants with rollouts of 128 policy steps. Every (layout, seed) trains
:func:`agents.rl.ppo.train_ppo` on the **default task (a dev task)** for ``--steps`` env steps,
evaluated on a fresh deterministic trial every ``--eval-trials`` trials' worth of steps (the
curve is the measured RMS, what the position sensor reports; the true RMS is recorded beside
it). Each run writes its own JSON into ``--out``; one already there is kept, so a stopped study
resumes (a folder holds one ``--ppo-epochs``: a kept run with another is refused). The speed
each run records is measured beside the other worker's training (use
``benchmarks/rl_throughput.py`` for speed).

    python -m benchmarks.ppo_layout --out benchmarks/figures/ppo_layout
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import re
import statistics
import sys
from pathlib import Path
from typing import Any

from agents.core.io import write_json

#: the layouts of the committed study (the search's first)
LAYOUTS = ("8x256", "64x256", "64x256s", "128x128s", "256x128s")
_LAYOUT = re.compile(r"^(\d+)x(\d+)(s?)$")


def parse_layout(text: str) -> tuple[int, int, bool]:
    """``ENVSxROLLOUT[s]`` → (plants, rollout [policy steps], staggered).

    Args:
        text: the layout, e.g. ``128x128s``.

    Returns:
        The plants, the rollout and whether the trials are staggered.

    Raises:
        ValueError: not of that form, or a count below 1.
    """
    m = _LAYOUT.match(text)
    if m is None or int(m[1]) < 1 or int(m[2]) < 1:
        raise ValueError(f"layout {text!r} is not ENVSxROLLOUT[s] with positive counts")
    return int(m[1]), int(m[2]), m[3] == "s"


def _run(job: tuple[str, int, int, int, int, Path]) -> str:
    """One training (in a worker process); writes its JSON and returns its path."""
    import gymnasium as gym
    import torch

    import pneumatic_gym  # noqa: F401  (registers the env)
    from agents.core.agent import run_trials, trial_seeds
    from agents.rl.configs import PPOConfig
    from agents.rl.ppo import train_ppo
    from pneumatic_gym.config import TrialConfig

    layout, seed, steps, eval_trials, epochs, path = job
    torch.set_num_threads(1)
    envs, rollout, stagger = parse_layout(layout)
    cfg = PPOConfig(
        ppo_envs=envs,
        ppo_rollout=rollout,
        ppo_stagger=stagger,
        ppo_eval_trials=eval_trials,
        ppo_epochs=epochs,
    )
    task = TrialConfig()
    res = train_ppo(task, cfg, total_steps=steps, seed=seed)
    # the trained policy's true error on fresh trials, for the report (never selected on)
    env = gym.make("PneumaticServo-v0", config=task)  # the report's env: the truth is seen
    hist = run_trials(env, res.agent, 3, seed=trial_seeds(seed, 3, 1, 0x1A7, 0), keep="none")
    write_json(
        path,
        {
            "layout": layout,
            "envs": envs,
            "rollout": rollout,
            "stagger": stagger,
            "seed": seed,
            "epochs": epochs,
            "env_steps": res.env_steps,
            "eval_steps": res.eval_steps,
            "wall_s": res.wall_time,
            "steps_per_s": res.env_steps / res.wall_time,
            "curve": res.curve,
            "final_true_rms_m": [float(v) for v in hist.rms_true[:, 0]],
        },
    )
    return str(path)


def summarize(out: Path, layouts: list[str], seeds: int) -> dict[str, Any]:
    """Per layout: the measured curve's mean over the seeds at each evaluation, the final true
    RMS's mean and range and the median speed (runs missing are left out).

    Args:
        out: the study's folder.
        layouts: the layouts.
        seeds: the seeds per layout.

    Returns:
        ``{layout: {"seeds", "curve_mean_m", "final_true_rms_m", "steps_per_s"}}``.
    """
    table: dict[str, Any] = {}
    for layout in layouts:
        runs = [
            json.loads(p.read_text())
            for s in range(seeds)
            if (p := out / f"{layout}_seed{s}.json").exists()
        ]
        if not runs:
            continue
        n = min(len(r["curve"]) for r in runs)
        curve = [
            (runs[0]["curve"][i][0], statistics.fmean(r["curve"][i][1] for r in runs))
            for i in range(n)
        ]
        finals = [statistics.fmean(r["final_true_rms_m"]) for r in runs]
        table[layout] = {
            "seeds": len(runs),
            "curve_mean_m": curve,
            "final_true_rms_m": {
                "mean": statistics.fmean(finals),
                "min": min(finals),
                "max": max(finals),
            },
            "steps_per_s": statistics.median(r["steps_per_s"] for r in runs),
        }
    return table


def spent(out: Path, layouts: list[str], seeds: int) -> dict[str, int]:
    """The study's env steps: its trainings', their evaluation trials' (on the rigs) and the
    report's fresh trials of the trained policies (3 default-task trials per run).

    Args:
        out: the study's folder.
        layouts: the layouts.
        seeds: the seeds per layout.

    Returns:
        ``training``, ``evaluation``, ``report`` and ``total``.
    """
    from pneumatic_gym.config import TrialConfig

    runs = [
        json.loads(p.read_text())
        for layout in layouts
        for s in range(seeds)
        if (p := out / f"{layout}_seed{s}.json").exists()
    ]
    res = {
        "training": sum(int(r["env_steps"]) for r in runs),
        "evaluation": sum(int(r["eval_steps"]) for r in runs),
        "report": sum(len(r["final_true_rms_m"]) for r in runs) * TrialConfig().n_steps,
    }
    return res | {"total": sum(res.values())}


def main(argv: list[str] | None = None) -> int:
    """Run the study (resumable), print its table and write ``summary.json``.

    Args:
        argv: the command line (None: ``sys.argv``).

    Returns:
        The exit code, 0.
    """
    argv = sys.argv[1:] if argv is None else argv
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--layouts", default=",".join(LAYOUTS), help="comma-separated layouts")
    ap.add_argument("--seeds", type=int, default=3, help="training seeds per layout (3)")
    ap.add_argument("--steps", type=int, default=1_000_000, help="env steps per training")
    ap.add_argument("--eval-trials", type=int, default=50, help="evaluation interval [trials]")
    ap.add_argument("--workers", type=int, default=2, help="processes (2)")
    ap.add_argument(
        "--ppo-epochs",
        type=int,
        default=None,
        help="PPO epochs per update in every training (default: PPOConfig's)",
    )
    ap.add_argument("--out", type=Path, required=True, help="the study's folder")
    args = ap.parse_args(argv)
    layouts = [s.strip() for s in args.layouts.split(",") if s.strip()]
    try:
        for layout in layouts:
            parse_layout(layout)
    except ValueError as exc:
        ap.error(f"--layouts: {exc}")
    if args.seeds < 1 or args.steps < 1 or args.eval_trials < 1 or args.workers < 1:
        ap.error("--seeds, --steps, --eval-trials and --workers must be positive")
    from agents.rl.configs import PPOConfig

    epochs = PPOConfig().ppo_epochs if args.ppo_epochs is None else args.ppo_epochs
    try:
        PPOConfig(ppo_epochs=epochs)
    except ValueError as exc:
        ap.error(f"--ppo-epochs: {exc}")
    for kept in args.out.glob("*_seed*.json"):
        was = json.loads(kept.read_text()).get("epochs", 5)  # the first study's: 5
        if was != epochs:
            ap.error(f"--out {args.out} holds {kept.name} with {was} epochs, not {epochs}")
    args.out.mkdir(parents=True, exist_ok=True)
    jobs = [
        (layout, s, args.steps, args.eval_trials, epochs, args.out / f"{layout}_seed{s}.json")
        for s in range(args.seeds)
        for layout in layouts
        if not (args.out / f"{layout}_seed{s}.json").exists()
    ]
    if jobs:
        with mp.get_context("spawn").Pool(args.workers, maxtasksperchild=1) as pool:
            for path in pool.imap_unordered(_run, jobs):
                print(f"wrote {path}", flush=True)
    table = summarize(args.out, layouts, args.seeds)
    write_json(
        args.out / "summary.json",
        {
            "argv": argv,
            "steps": args.steps,
            "eval_trials": args.eval_trials,
            "epochs": epochs,
            "layouts": table,
            "env_steps": spent(args.out, layouts, args.seeds),
        },
    )
    print(
        "| layout | seeds | measured RMS at the evaluations [mm] | final true RMS [mm] | steps/s |"
    )
    print("|---|---:|---|---:|---:|")
    for layout, row in table.items():
        curve = " / ".join(f"{1e3 * v:.2f}" for _, v in row["curve_mean_m"])
        f = row["final_true_rms_m"]
        print(
            f"| {layout} | {row['seeds']} | {curve} | {1e3 * f['mean']:.2f} "
            f"({1e3 * f['min']:.2f}–{1e3 * f['max']:.2f}) | {row['steps_per_s']:.0f} |"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
