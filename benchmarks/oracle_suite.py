"""The noise-aware oracle of every repeatable suite task, dev and test, on the force loop and
the observer loop: ``pneumatic-servo oracle`` with one fixed setting (below), started from the
loop's Q-ILC profile after 30 trials, run twice, with knots every 10 and every 20 samples.
Each (task, loop, spacing) writes its own JSON and ``.npy`` into ``--out``/``spacing<S>``; one
already there is kept and not run again, so an interrupted run resumes.

The setting: K = 4 draws, new ones every iteration (``--resample``), at most 6 iterations.
Each search's feedforward is one a user could apply, so the lower of the two replayed figures
is the oracle: the suite tables compare every learner with its own loop's. Neither spacing
wins everywhere (on the default task knots every 10 samples replay lower on the force loop,
every 20 on the observer loop), which is why both run.

    python -m benchmarks.oracle_suite --out benchmarks/figures/oracle_suite

``--options "--observer-zeta 1.2"`` passes loop settings to every run (give them their own
``--out``: each file stores its settings, and the oracle refuses to overwrite one made with
others).
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
from pathlib import Path

from agents.analysis.oracle import check_task
from agents.cli import main as cli
from pneumatic_gym import tasks as suite

#: the oracle's ``--loop`` name → the learner whose profile starts it
LOOPS = {"force": "q-ilc-force", "observer-pd": "q-ilc@observer-pd"}
#: the knot spacings [samples] every (task, loop) is searched with
SPACINGS = (10, 20)
#: the fixed setting of every run (``pneumatic-servo oracle`` options), beside ``--spacing``
SETTING = (
    "--draws", "4", "--resample", "--iterations", "6",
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
    """Run every missing (task, loop, spacing) oracle of ``--split``, then print the table.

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
    ap.add_argument(
        "--spacings",
        default=",".join(map(str, SPACINGS)),
        help="comma-separated knot spacings [samples] (default: 10,20)",
    )
    ap.add_argument(
        "--options",
        default="",
        help='settings passed to every oracle run, as typed (e.g. "--observer-zeta 1.2")',
    )
    args = ap.parse_args(argv)
    options = shlex.split(args.options)
    loops = [x for x in args.loops.split(",") if x]
    for loop in loops:
        if loop not in LOOPS:
            ap.error(f"--loops: {loop!r} is not one of {', '.join(LOOPS)}")
    try:
        spacings = [int(x) for x in args.spacings.split(",") if x]
    except ValueError:
        ap.error(f"--spacings: not integers: {args.spacings!r}")
    if not spacings or any(x not in SPACINGS for x in spacings):
        ap.error(f"--spacings: each one of {', '.join(map(str, SPACINGS))}")
    tasks = repeatable_tasks(args.split)
    if args.tasks is not None:
        chosen = [x for x in args.tasks.split(",") if x]
        for name in chosen:
            if name not in tasks:
                ap.error(f"--tasks: {name!r} is not a repeatable task of --split {args.split}")
        tasks = [t for t in tasks if t in chosen]
    for spacing in spacings:
        folder = args.out / f"spacing{spacing}"
        for name in tasks:
            for loop in loops:
                if (folder / (STEM.format(task=name, loop=loop) + ".json")).exists():
                    continue
                print(f"== {name}, {loop}, knots every {spacing} samples", flush=True)
                run = ["oracle", "--task", name, "--loop", loop, "--start", LOOPS[loop]]
                cli([*run, "--spacing", str(spacing), *SETTING, *options, "--out", str(folder)])
    print(
        "| task | loop | " + " | ".join(f"knots every {x}: replayed [mm]" for x in spacings) + " |"
    )
    for name in tasks:
        for loop in loops:
            cells = []
            for spacing in spacings:
                path = (
                    args.out / f"spacing{spacing}" / (STEM.format(task=name, loop=loop) + ".json")
                )
                rms = json.loads(path.read_text())["replayed_mean_rms_m"] if path.exists() else None
                cells.append("–" if rms is None else f"{1e3 * rms:.3f}")
            print(f"| {name} | {loop} | " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
