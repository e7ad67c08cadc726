"""Convergence of the kernel at the switching events, against an event-aware reference.

    python -m benchmarks.convergence [--seconds 2.4] [--out results/convergence.json]

The run: an aggressive loop (a saturated PD chasing targets across the stroke, commands held
10 ms; they are computed once on the kernel and then replayed open loop, so every solver sees
the same inputs), with stiction on (the default plant: many stick events and velocity
reversals) and off (the smooth-friction variant). Position RMS differences [µm] of the kernel at
each sub-step count against

* the **hybrid reference**: ``scipy.integrate.solve_ivp`` (DOP853, rtol 1e-11) on the hybrid
  stick/slip model, the stick and slip phases integrated separately and switched at events the
  solver locates (v = 0 in a slip phase, break-away F_s − |F| = 0 in a stick phase, the end
  stops): an independent integrator of the same equations, not the kernel's own event logic;
* the kernel at 1000 sub-steps per sample (self-convergence).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time
from pathlib import Path
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

from pneumatic_gym import plant as pl
from pneumatic_gym.params import FrictionParams, PlantParams

DT = 1.0e-3
SEG = 10  # samples per held command
TARGETS = (0.19, 0.02, 0.17, 0.05, 0.185, 0.1, 0.03, 0.18)


def rest_state(params: PlantParams, x0: float, held: bool) -> np.ndarray:
    pa, pb = params.rest_pressures()
    return np.array([x0, 0.0, pa, pb, 0.0, 1.0 if held else 0.0])


def aggressive_commands(params: PlantParams, s0: np.ndarray, seconds: float) -> np.ndarray:
    """Commands float64[T] of a saturated PD loop (40 /m, 2 s/m) chasing targets that jump
    across the stroke every 0.3 s, computed on the kernel at 10 sub-steps, held 10 ms each."""
    p = params.pack()
    st = s0.copy()
    u: list[float] = []
    for j in range(round(seconds / DT) // SEG):
        xt = TARGETS[(j * SEG) // 300 % len(TARGETS)]
        uj = float(np.clip(40.0 * (xt - st[0]) - 2.0 * st[1], -1.0, 1.0))
        u += [uj] * SEG
        st = pl.simulate(
            st[None].copy(), np.full((1, SEG), uj), np.zeros((1, SEG)), DT, 10, p[None]
        )[0, -1].copy()
    return np.array(u)


def kernel(params: PlantParams, s0: np.ndarray, u: np.ndarray, substeps: int) -> np.ndarray:
    """The kernel's trajectory float64[T+1, 6]."""
    return pl.simulate(
        s0[None].copy(), u[None], np.zeros((1, u.size)), DT, substeps, params.pack()[None]
    )[0]


def hybrid_reference(params: PlantParams, s0: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, int]:
    """The hybrid stick/slip model integrated by solve_ivp with located events: positions and
    states float64[T+1, 5] at the samples, and the number of stick events."""
    p = params.pack()
    smooth = params.friction.model == "smooth"
    L = params.cylinder.stroke
    x, v, pa, pb, xv = (float(c) for c in s0[:5])
    held = bool(s0[5]) and not smooth
    out = [[x, v, pa, pb, xv]]
    sticks = 0
    broke = False
    tol = {"rtol": 1e-11, "atol": np.array([1e-11, 1e-10, 1e-4, 1e-4, 1e-13])}
    for uk in u:
        t = 0.0
        for _ in range(50):  # phases within one sample
            if t >= DT * (1 - 1e-12):
                break
            if held:
                x_h = x

                def rhs_h(_t: float, z: np.ndarray, x_h: float = x_h, uk: float = uk) -> np.ndarray:
                    d = pl.state_derivative(np.array([x_h, 0.0, z[0], z[1], z[2], 1.0]), uk, 0.0, p)
                    return d[2:5]

                def breakaway(_t: float, z: np.ndarray, x_h: float = x_h) -> float:
                    return pl._margin(x_h, pl.piston_force(x_h, z[0], z[1], 0.0, p), p)

                breakaway.terminal, breakaway.direction = True, -1
                sol = solve_ivp(
                    rhs_h,
                    (t, DT),
                    [pa, pb, xv],
                    method="DOP853",
                    events=breakaway,
                    rtol=tol["rtol"],
                    atol=tol["atol"][2:],
                )
                pa, pb, xv = (float(c) for c in sol.y[:, -1])
                t = float(sol.t[-1])
                if sol.status == 1:
                    held, v, broke = False, 0.0, True
                continue
            if v != 0.0:
                direction = 1.0 if v > 0.0 else -1.0
            else:
                fp = pl.piston_force(x, pa, pb, 0.0, p)
                if not smooth and not broke and pl._margin(x, fp, p) >= 0.0:
                    held = True
                    continue
                direction = 1.0 if fp > 0.0 else -1.0
            broke = False
            d_arg = 0.0 if smooth else direction

            def rhs_s(_t: float, z: np.ndarray, uk: float = uk, d_arg: float = d_arg) -> np.ndarray:
                return pl.state_derivative(np.append(z, 0.0), uk, 0.0, p, d_arg)

            def reverse(_t: float, z: np.ndarray) -> float:
                return z[1]

            def low(_t: float, z: np.ndarray) -> float:
                return z[0]

            def high(_t: float, z: np.ndarray) -> float:
                return z[0] - L

            reverse.terminal, reverse.direction = True, -direction
            low.terminal, low.direction = True, -1
            high.terminal, high.direction = True, 1
            events = [low, high] if smooth else [reverse, low, high]
            sol = solve_ivp(
                rhs_s, (t, DT), [x, v, pa, pb, xv], method="DOP853", events=events, **tol
            )
            x, v, pa, pb, xv = (float(c) for c in sol.y[:, -1])
            t = float(sol.t[-1])
            if sol.status == 1:
                hit = [len(e) > 0 for e in sol.t_events]
                fp = pl.piston_force(min(max(x, 0.0), L), pa, pb, 0.0, p)
                if not smooth and hit[0]:  # reversal
                    v = 0.0
                    held = pl._margin(x, fp, p) >= 0.0
                    sticks += held
                else:  # end stop (inelastic: restitution 0 in these runs)
                    x = 0.0 if x < 0.5 * L else L
                    v = 0.0
                    held = not smooth and pl._margin(x, fp, p) >= 0.0
        out.append([x, 0.0 if held else v, pa, pb, xv])
    return np.array(out), sticks


def study(seconds: float, substeps: tuple[int, ...]) -> dict[str, Any]:
    res: dict[str, Any] = {}
    for name, params in (
        ("stiction on", PlantParams()),
        (
            "stiction off (smooth)",
            PlantParams(friction=dataclasses.replace(FrictionParams(), model="smooth")),
        ),
    ):
        s0 = rest_state(params, 0.1, params.friction.model == "stick_slip")
        u = aggressive_commands(params, s0, seconds)
        t0 = time.perf_counter()
        ref, sticks = hybrid_reference(params, s0, u)
        t_ref = time.perf_counter() - t0
        fine = kernel(params, s0, u, 1000)
        rows = {}
        for n in substeps:
            k = kernel(params, s0, u, n)
            rows[str(n)] = {
                "vs_reference_um": float(1e6 * np.sqrt(np.mean((k[:, 0] - ref[:, 0]) ** 2))),
                "vs_reference_max_um": float(1e6 * np.max(np.abs(k[:, 0] - ref[:, 0]))),
                "vs_kernel_1000_um": float(1e6 * np.sqrt(np.mean((k[:, 0] - fine[:, 0]) ** 2))),
            }
        res[name] = {
            "stick_events_in_reference": sticks,
            "reference_wall_s": t_ref,
            "kernel_1000_vs_reference_um": float(
                1e6 * np.sqrt(np.mean((fine[:, 0] - ref[:, 0]) ** 2))
            ),
            "substeps": rows,
        }
    return res


def tables(res: dict[str, Any]) -> str:
    """The study's tables (markdown), one per friction model, as the README shows them."""
    lines = []
    for name, r in res.items():
        lines += [
            f"{name[0].upper()}{name[1:]}: {r['stick_events_in_reference']} stick events in the "
            f"reference; the kernel at 1000 sub-steps is {r['kernel_1000_vs_reference_um']:.3f} "
            "µm RMS from it.",
            "",
            "| sub-steps | vs hybrid reference, RMS [µm] | max [µm] | vs kernel at 1000 [µm] |",
            "|---:|---:|---:|---:|",
        ]
        for n, row in r["substeps"].items():
            lines.append(
                f"| {n} | {row['vs_reference_um']:.3f} | {row['vs_reference_max_um']:.2f} | "
                f"{row['vs_kernel_1000_um']:.3f} |"
            )
        lines.append("")
    return "\n".join(lines).rstrip()


def main(argv: list[str] | None = None) -> dict[str, Any]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=2.4, help="length of the run [s] (2.4)")
    ap.add_argument("--out", type=Path, default=Path("results/convergence.json"))
    args = ap.parse_args(argv)
    if not args.seconds > 0.1:
        ap.error("--seconds must be > 0.1")
    res = study(args.seconds, (2, 5, 10, 20, 40, 100))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(res, indent=1))
    print(tables(res))
    print(f"\nwrote {args.out}")
    return res


if __name__ == "__main__":
    main()
