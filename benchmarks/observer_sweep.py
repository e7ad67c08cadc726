"""The observer loop's design evidence on the dev tasks: each choice of its defaults against
its alternative, the loop alone, with noise replicas (the same learning state, different sensor
noise). Each row reports the true-position RMS, its non-repeatable part (the spread over the
replicas) and the command's RMS above 50 Hz. The rows are:

* the force filter: predicted from the command over 2 ms (default) against a plain 1 ms
  low-pass, on the default task;
* adaptation to the valve's lag: on (default) against off, on ``valve-lag-8ms``;
* the flow-gain schedule: on (default) against off, on ``stroke-cap-end``;
* the outer gains: ω_n, ζ around the defaults, on the default task.

    python -m benchmarks.observer_sweep --out benchmarks/figures/observer_sweep/sweep.json
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import numpy as np
from scipy.signal import butter, sosfiltfilt

from agents import methods
from agents.core.agent import rollout, trial_seeds
from agents.core.diagnosis import HIGH_HZ
from agents.core.io import write_json
from agents.core.registry import Context
from agents.ilc.law import FixedFeedforward
from pneumatic_gym import tasks as suite

#: (task, settings that differ from the defaults, what the row tests)
CASES: tuple[tuple[str, dict[str, Any], str], ...] = (
    ("default", {}, "defaults"),
    ("default", {"force_predict": False, "force_tau_f": 1e-3}, "plain 1 ms force filter"),
    ("valve-lag-8ms", {}, "defaults"),
    ("valve-lag-8ms", {"observer_adapt": False}, "no adaptation to the valve's lag"),
    ("stroke-cap-end", {}, "defaults"),
    ("stroke-cap-end", {"observer_schedule": False}, "no flow-gain schedule"),
    ("default", {"observer_wn": 45.0}, "ω_n 45 rad/s"),
    ("default", {"observer_wn": 90.0}, "ω_n 90 rad/s"),
    ("default", {"observer_zeta": 0.6}, "ζ 0.6"),
    ("default", {"observer_zeta": 1.2}, "ζ 1.2"),
    ("default", {"observer_q_d": 3.0}, "q_d 3 N/√s"),
    ("default", {"observer_q_d": 30.0}, "q_d 30 N/√s"),
    ("default", {"observer_compensation": 0.5}, "α 0.5"),
)


def replicas(task: Any, settings: dict[str, Any], r: int, seed: int) -> dict[str, float]:
    """The observer loop alone on ``r`` noise replicas of ``task`` (built on its tune-on
    configuration, run on its configuration).

    Args:
        task: a :class:`~pneumatic_gym.tasks.Task`.
        settings: the loop's settings that differ from the defaults.
        r: replicas, ≥ 2.
        seed: the tuning seed (the replicas' noise seeds derive from it).

    Returns:
        ``rms_m``, ``nonrepeatable_m`` [m] and ``u_above_50hz`` (RMS of the command above
        :data:`~agents.core.diagnosis.HIGH_HZ`).
    """
    spec = methods.get_loop("observer-pd")
    loop = spec.build(Context(task.tune_on, seed), spec.config_cls(**settings))
    cfg = task.config
    agent = FixedFeedforward(
        loop.feedback(r), np.zeros((r, cfg.n_steps)), actuator=loop.actuator(r), u_max=loop.u_max
    )
    rec = rollout(cfg, agent, 1, batch=r, seed=trial_seeds(seed, 1, r, 0x5EE), keep="all")
    rec = rec.records[0]
    e = rec.y_ref[None, 1:] - rec.y_true[:, 1:]
    sos = butter(4, HIGH_HZ, "high", fs=1.0 / cfg.dt, output="sos")
    return {
        "rms_m": float(np.sqrt(np.mean(e**2))),
        "nonrepeatable_m": float(np.sqrt(np.mean((e - e.mean(axis=0)) ** 2) * r / (r - 1))),
        "u_above_50hz": float(np.sqrt(np.mean(sosfiltfilt(sos, rec.u, axis=1) ** 2))),
    }


def main(argv: list[str] | None = None) -> int:
    """Run :data:`CASES`, print the table and optionally write it.

    Args:
        argv: the command line (None: ``sys.argv``).

    Returns:
        The exit code, 0.
    """
    argv = sys.argv[1:] if argv is None else argv
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=None, help="JSON file to write")
    ap.add_argument("--replicas", type=int, default=8, help="noise replicas per case (8)")
    args = ap.parse_args(argv)
    rows = []
    print("| task | case | RMS [mm] | non-repeatable [mm] | command above 50 Hz |")
    for name, settings, what in CASES:
        res = replicas(suite.get(name), settings, args.replicas, 0)
        rows.append({"task": name, "settings": settings, "case": what, **res})
        print(
            f"| {name} | {what} | {1e3 * res['rms_m']:.3f} | {1e3 * res['nonrepeatable_m']:.3f} "
            f"| {res['u_above_50hz']:.3f} |",
            flush=True,
        )
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        write_json(args.out, {"argv": argv, "replicas": args.replicas, "rows": rows})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
