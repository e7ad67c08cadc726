"""The observer loop's Kalman filter against the truth on the default (dev) task: velocity and
force error RMS over the trial and in the reversal windows, for the loop alone and under Q-ILC
after its trials (:func:`agents.bench.estimator.estimator_accuracy`, model access, never fed
back), beside the force loop's velocity signal (the filtered difference of the position).

    python -m benchmarks.estimator --out benchmarks/figures/estimator/estimator.json

Any observer-loop setting can be changed for the check, e.g. ``--observer-friction-model true``
(``--help`` lists them); the JSON records what was changed.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from agents.bench.estimator import estimator_accuracy
from agents.controllers.configs import ObserverLoopConfig
from agents.core.io import write_json
from agents.core.settings import SettingError, add_options, collect, given
from pneumatic_gym import tasks as suite

ROWS = ("observer-pd", "q-ilc@observer-pd")


def main(argv: list[str] | None = None) -> int:
    """Run the check for :data:`ROWS` and print (and optionally write) the table.

    Args:
        argv: the command line (None: ``sys.argv``).

    Returns:
        The exit code, 0.
    """
    argv = sys.argv[1:] if argv is None else argv
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=None, help="JSON file to write")
    ap.add_argument("--trials", type=int, default=30, help="trials before the checked one (30)")
    ap.add_argument("--seeds", type=int, default=3, help="seeds 0..n-1 (3)")
    groups = {"observer-pd": ObserverLoopConfig}
    add_options(ap, groups, scoped=False)
    args = ap.parse_args(argv)
    try:
        collect(args, groups, list(groups))  # every given value checked before any run
    except SettingError as exc:
        ap.error(str(exc))
    settings = given(args)
    task = suite.get("default")
    rows = [
        estimator_accuracy(m, task, trials=args.trials, seed=s, settings=settings or None)
        for m in ROWS
        for s in range(args.seeds)
    ]
    print(
        "| row | seed | RMS [mm] | v̂ error [mm/s] (reversals) | filtered difference [mm/s] "
        "(reversals) | inner force error [N] (raw) |"
    )
    for r in rows:
        v, d, f = r["velocity_rms_m_s"], r["difference_rms_m_s"], r["force_rms_n"]
        print(
            f"| {r['method']} | {r['seed']} | {1e3 * r['rms_true_m']:.3f} | "
            f"{1e3 * v['trial']:.2f} ({1e3 * v['reversals']:.2f}) | "
            f"{1e3 * d['trial']:.2f} ({1e3 * d['reversals']:.2f}) | "
            f"{f['trial']:.2f} ({r['force_raw_rms_n']['trial']:.2f}) |"
        )
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        write_json(
            args.out, {"argv": argv, "trials": args.trials, "settings": settings, "rows": rows}
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
