"""Which wavelet bands a WILC may learn on the force loop, measured on the default (dev) task:
the learning operator E = I + α B⁺ W J_f B (:mod:`agents.analysis.lifted`) around the profile
WILC has after 30 trials, for W* = A_j at each level j (spectral radius and norm), beside the
time-frequency WILC with its finest band J = j + 1 run for 30 trials (RMS at trials 10 and 30,
and whether it diverged by the suite's rule: the median RMS of trials 26-30 above twice that of
trials 6-10).

    python -m benchmarks.lifted --out benchmarks/figures/lifted/lifted.json
    python -m benchmarks.lifted --loop observer-pd \
        --out benchmarks/figures/lifted/lifted_observer.json

``--loop observer-pd`` runs the same check on the observer loop (WILC and TF-WILC on it).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from agents import methods
from agents.analysis.lifted import feedback_jacobian, learning_operator
from agents.core.agent import run_trials
from agents.core.evaluate import evaluate
from agents.core.io import write_json
from agents.ilc.wavelet import lowpass
from agents.ilc.wilc import TFWILCAgent
from agents.methods.loops import build_force_loop, build_observer_loop
from pneumatic_gym import PneumaticServoVectorEnv
from pneumatic_gym import tasks as suite

LEVELS = (4, 5, 6, 7, 8)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=None, help="JSON file to write")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--delta", type=float, default=0.5, help="finite-difference step [N]")
    ap.add_argument(
        "--loop", default="force-pd", choices=("force-pd", "observer-pd"), help="the loop"
    )
    args = ap.parse_args(argv)
    task = suite.get("default")
    cfg = methods.get(f"wilc-tf@{args.loop}").config()  # W* and the loop, composed
    built = methods.get(f"wilc@{args.loop}").build(task.tune_on, seed=args.seed)
    _, row = evaluate(task.config, built.agent, 30, args.seed)
    u_l = np.asarray(built.agent.efforts()["u_l"], dtype=float)[0]
    build = build_force_loop if args.loop == "force-pd" else build_observer_loop
    loop = build(task.tune_on, cfg, args.seed)
    outer, inner, f_max = loop.feedback, loop.actuator, loop.u_max
    t0 = time.perf_counter()
    jac, basis, steps = feedback_jacobian(task.config, outer, u_l, actuator=inner, delta=args.delta)
    wall = time.perf_counter() - t0
    rows = []
    print(
        f"around wilc@{args.loop}'s trial-30 profile (trial 30: {1e3 * row['final_rms_m']:.3f} mm);"
    )
    print(f"Jacobian: {basis.shape[1]} hats, {steps:,} env steps, {wall:.0f} s")
    print()
    print("| W* | ρ(E) | ‖E‖₂ | TF-WILC J | RMS trial 10 [mm] | trial 30 [mm] | diverged |")
    print("|---|---:|---:|---:|---:|---:|---|")
    for lev in LEVELS:
        op = learning_operator(
            jac, basis, lambda x, lv=lev: lowpass(x, level=lv, mode=cfg.mode), cfg.alpha
        )
        agent = (
            TFWILCAgent(
                outer(1),
                detail_from=lev + 1,
                alpha=cfg.alpha,
                level=cfg.level,
                mode=cfg.mode,
                actuator=inner(1),
                u_max=f_max,
            )
            if lev + 1 <= cfg.level
            else None
        )
        r10 = r30 = float("nan")
        diverged = None
        if agent is not None:
            hist = run_trials(
                PneumaticServoVectorEnv(1, config=task.config),
                agent,
                30,
                seed=args.seed + 7,
                keep="none",
            )
            r = hist.rms_true[:, 0]
            r10, r30 = float(r[9]), float(r[29])
            diverged = bool(np.median(r[25:30]) > 2.0 * np.median(r[5:10]))
        rows.append(
            {
                "level": lev,
                "spectral_radius": op.spectral_radius,
                "norm": op.norm,
                "tf_detail_from": lev + 1 if agent is not None else None,
                "rms_trial10_m": r10,
                "rms_trial30_m": r30,
                "diverged": diverged,
            }
        )
        j = "–" if agent is None else str(lev + 1)
        cells = (
            "– | – | –"
            if agent is None
            else (f"{1e3 * r10:.3f} | {1e3 * r30:.3f} | {'yes' if diverged else 'no'}")
        )
        print(f"| A_{lev} | {op.spectral_radius:.4f} | {op.norm:.2f} | {j} | {cells} |")
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        out = {
            "command": "python -m benchmarks.lifted "
            + ("" if args.loop == "force-pd" else f"--loop {args.loop} ")
            + f"--out {args.out}",
            "loop": args.loop,
            "seed": args.seed,
            "delta_n": args.delta,
            "start_rms_m": row["final_rms_m"],
            "jacobian_env_steps": steps,
            "jacobian_wall_s": wall,
            "rows": rows,
        }
        write_json(args.out, out)
        print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
