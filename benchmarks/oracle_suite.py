"""The noise-aware oracle of every repeatable suite task, dev and test, on the force loop and
the observer loop: ``pneumatic-servo oracle`` with one fixed setting (below), started from the
loop's Q-ILC profile after 30 trials. Each (task, loop) writes its own JSON and ``.npy`` into
``--out``; one already there is kept and not run again, so an interrupted run resumes.

The setting was chosen on dev tasks: K = 4 draws, new ones every iteration (``--resample``),
knots every 10 samples (on the default task, ``freq-2hz`` and ``payload-6kg`` the force loop's
oracle replays lower with them than with knots every 20: ``benchmarks/figures/oracle_spacing``),
at most 6 iterations. The suite tables compare every
learner with its own loop's figure here, replayed with the task's noise on fresh seeds.

    python -m benchmarks.oracle_suite --out benchmarks/figures/oracle_suite
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from agents.analysis.oracle import check_task
from agents.cli import main as cli
from pneumatic_gym import tasks as suite

#: the oracle's ``--loop`` name → the learner whose profile starts it
LOOPS = {"force": "q-ilc-force", "observer-pd": "q-ilc@observer-pd"}
#: the fixed setting of every run (``pneumatic-servo oracle`` options)
SETTING = (
    "--draws", "4", "--resample", "--spacing", "10", "--iterations", "6",
    "--tol", "0.002", "--delta", "0.5", "--trials", "8", "--seed", "0",
)  # fmt: skip
STEM = "oracle_{task}_{loop}_draws4_resampled"


def repeatable_tasks(split: str) -> list[str]:
    """The suite's tasks with a single oracle (no per-trial randomization), in suite order.

    Args:
        split: ``dev``, ``test`` or ``all``.

    Returns:
        Their names.
    """
    names = []
    for name in suite.TASKS:
        task = suite.get(name)
        if split != "all" and task.split != split:
            continue
        try:
            check_task(task.config)
        except ValueError:
            continue
        names.append(name)
    return names


def main(argv: list[str] | None = None) -> int:
    """Run every missing (task, loop) oracle of ``--split``, then print the table.

    Args:
        argv: the command line (None: ``sys.argv``).

    Returns:
        The exit code, 0.
    """
    argv = sys.argv[1:] if argv is None else argv
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, required=True, help="folder of the per-task files")
    ap.add_argument("--split", choices=("dev", "test", "all"), default="all")
    ap.add_argument("--loops", default=",".join(LOOPS), help="comma-separated oracle loops")
    ap.add_argument(
        "--tasks", default=None, help="comma-separated tasks of --split (default: all of them)"
    )
    args = ap.parse_args(argv)
    loops = [x for x in args.loops.split(",") if x]
    for loop in loops:
        if loop not in LOOPS:
            ap.error(f"--loops: {loop!r} is not one of {', '.join(LOOPS)}")
    tasks = repeatable_tasks(args.split)
    if args.tasks is not None:
        chosen = [x for x in args.tasks.split(",") if x]
        for name in chosen:
            if name not in tasks:
                ap.error(f"--tasks: {name!r} is not a repeatable {args.split} task")
        tasks = [t for t in tasks if t in chosen]
    for name in tasks:
        for loop in loops:
            path = args.out / (STEM.format(task=name, loop=loop) + ".json")
            if path.exists():
                continue
            print(f"== {name}, {loop}", flush=True)
            run = ["oracle", "--task", name, "--loop", loop, "--start", LOOPS[loop]]
            cli([*run, *SETTING, "--out", str(args.out)])
    print("| task | loop | replayed [mm] | search [mm] | iterations | env steps |")
    for name in tasks:
        for loop in loops:
            path = args.out / (STEM.format(task=name, loop=loop) + ".json")
            if not path.exists():
                continue
            d = json.loads(path.read_text())
            print(
                f"| {name} | {loop} | {1e3 * d['replayed_mean_rms_m']:.3f} | "
                f"{1e3 * d['search_rms_m']:.3f} | {len(d['history']) - 1} | "
                f"{d['search_env_steps']:,} |"
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
