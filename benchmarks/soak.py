"""Soak test of the plant: many random parameter sets, hostile commands, through the vector env.

    python -m benchmarks.soak [--envs 1000] [--steps 1000] [--seed 0]

Each sub-env gets its own plant drawn by :func:`pneumatic_gym.params.sample_params` (the
documented ranges :data:`~pneumatic_gym.params.SAMPLE_RANGES`) and one of three command patterns:
chattering bang-bang (a random ±1 every sample), random 20 ms steps, or 50 ms bang-bang; the last
half of the run holds the valve fully open one way, so the piston settles against an end stop.

Violations counted (target: 0): a non-finite state, a pressure ≤ 0, the piston outside [0, L],
and — for plants that have come to rest at an end stop by the end (the count of those that have
not is reported) — a chamber pressure outside [P_atm, P_s] over the last 20 samples. Transient
pressures above P_s or below P_atm while the piston moves are physical (momentum compresses or
expands a chamber) and are reported, not counted. A few plants are re-run with 4× finer
sub-steps to bound the integrator's error.

The env's constraints run on too (the default ratings with the tracking-error envelope of
:data:`SOAK_LIMITS` on, so every limit is checked): a step whose ``info["cost"]`` is not finite,
or is above 0 while every constraint value is within its limit, or 0 while one is not, counts as
``cost_wrong``; the constraint values are checked against the live state (the chamber pressures,
the piston speed). How many steps exceeded each limit is reported, to show the soak reached them.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

import numpy as np

from pneumatic_gym import PneumaticServoVectorEnv
from pneumatic_gym import plant as d
from pneumatic_gym.params import LIMIT_NAMES, LimitParams, sample_params

#: the soak's limits: the default ratings, and a tracking-error envelope of 50 mm
SOAK_LIMITS = LimitParams(max_tracking_error=0.05)
#: the info entry each limit checks
_VALUE_OF = {
    "max_pressure": "peak_pressure",
    "max_speed": "piston_speed",
    "max_impact_energy": "impact_energy",
    "max_tracking_error": "tracking_error",
}


def commands(rng: np.random.Generator, b: int, t: int) -> np.ndarray:
    """float32[t, b, 1] hostile command sequences (see the module docstring)."""
    u = np.empty((b, t))
    kind = rng.integers(0, 3, b)
    for i in range(b):
        if kind[i] == 0:
            u[i] = np.where(rng.random(t) < 0.5, -1.0, 1.0)
        elif kind[i] == 1:
            u[i] = np.repeat(rng.uniform(-1, 1, -(-t // 20)), 20)[:t]
        else:
            u[i] = np.repeat(np.where(rng.random(-(-t // 50)) < 0.5, -1.0, 1.0), 50)[:t]
    hold = t // 2
    u[:, t - hold :] = np.where(rng.random((b, 1)) < 0.5, -1.0, 1.0)
    return u.T[:, :, None].astype(np.float32)


def soak(envs: int, steps: int, seed: int) -> dict[str, Any]:
    rng = np.random.default_rng(seed)
    plants = [sample_params(rng) for _ in range(envs)]
    u = commands(rng, envs, steps)
    venv = PneumaticServoVectorEnv(envs, params=plants, duration=steps * 1e-3, limits=SOAK_LIMITS)
    venv.reset(seed=seed)
    L = np.array([p.cylinder.stroke for p in plants])
    ps = np.array([p.gas.P_s for p in plants])
    patm = np.array([p.gas.P_atm for p in plants])
    bad = {
        "non_finite": np.zeros(envs, bool),
        "pressure_le_0": np.zeros(envs, bool),
        "outside_stroke": np.zeros(envs, bool),
        "settled_outside_patm_ps": np.zeros(envs, bool),
        "cost_wrong": np.zeros(envs, bool),
    }
    exceeded = dict.fromkeys(LIMIT_NAMES, 0)
    p_max, p_min = np.zeros(envs), np.full(envs, np.inf)
    out_late = np.zeros(envs, bool)
    settled = np.zeros(envs, bool)
    x_before = np.zeros(envs)
    from agents.core.progress import bar

    t0 = time.perf_counter()
    for k in bar(total=steps, desc=f"soak, {envs} plants", unit="step", iterable=range(steps)):
        info = venv.step(u[k])[4]
        s = venv._s  # the live state (read-only use)
        over = np.zeros(envs, bool)
        for name in LIMIT_NAMES:
            over_i = np.asarray(info[_VALUE_OF[name]]) > getattr(SOAK_LIMITS, name)
            exceeded[name] += int(over_i.sum())
            over |= over_i
        cost = np.asarray(info["cost"])
        bad["cost_wrong"] |= ~np.isfinite(cost) | ((cost > 0.0) != over) | (cost < 0.0)
        bad["cost_wrong"] |= info["peak_pressure"] != s[:, [d.S_PA, d.S_PB]].max(axis=1)
        bad["cost_wrong"] |= info["piston_speed"] != np.abs(s[:, d.S_V])
        bad["non_finite"] |= ~np.isfinite(s[:, : d.N_STATE]).all(axis=1)
        pr = s[:, [d.S_PA, d.S_PB]]
        bad["pressure_le_0"] |= (pr <= 0).any(axis=1)
        bad["outside_stroke"] |= (s[:, d.S_X] < 0) | (s[:, d.S_X] > L)
        p_max = np.maximum(p_max, pr.max(axis=1) / ps)
        p_min = np.minimum(p_min, pr.min(axis=1) / patm)
        if k == steps - 21:
            x_before = s[:, d.S_X].copy()
        if k >= steps - 20:  # judged only where the piston has come to rest at a stop
            tol = 1e-6 * ps
            out = (pr.min(axis=1) < patm - tol) | (pr.max(axis=1) > ps + tol)
            at_rest = (s[:, d.S_X] == x_before) & ((s[:, d.S_X] == 0) | (s[:, d.S_X] == L))
            if k == steps - 1:
                settled = at_rest
            out_late |= out
    bad["settled_outside_patm_ps"] = out_late & settled
    wall = time.perf_counter() - t0
    # integrator error on a few plants: 10 vs 40 sub-steps, same commands, no noise
    idx = rng.choice(envs, size=min(8, envs), replace=False)
    err = []
    for i in idx:
        p = plants[i]
        pa, pb = p.rest_pressures()
        s0 = np.array([[0.5 * p.cylinder.stroke, 0.0, pa, pb, 0.0, 1.0]])
        ui = u[:, i, 0].astype(float)[None]
        a = d.simulate(s0.copy(), ui, np.zeros_like(ui), 1e-3, 10, p.pack()[None])
        b = d.simulate(s0.copy(), ui, np.zeros_like(ui), 1e-3, 40, p.pack()[None])
        err.append(float(np.sqrt(np.mean((a[0, :, 0] - b[0, :, 0]) ** 2))))
    return {
        "envs": envs,
        "steps_per_env": steps,
        "env_steps": envs * steps,
        "seed": seed,
        "violations": {k: int(v.sum()) for k, v in bad.items()},
        "total_violations": int(sum(v.sum() for v in bad.values())),
        "not_settled_at_a_stop": int((~settled).sum()),
        "steps_over_limit": exceeded,
        "max_pressure_over_ps": float(p_max.max()),
        "min_pressure_over_patm": float(p_min.min()),
        "position_rms_10_vs_40_substeps_m": {"max": max(err), "median": float(np.median(err))},
        "wall_s": wall,
        "env_steps_per_s": envs * steps / wall,
    }


def main(argv: list[str] | None = None) -> dict[str, Any]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--envs", type=int, default=1000, help="parameter sets (1000)")
    ap.add_argument("--steps", type=int, default=2000, help="steps per parameter set (2000)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=None, help="write the result as JSON here")
    args = ap.parse_args(argv)
    if args.envs < 1 or args.steps < 50:
        ap.error("--envs must be ≥ 1 and --steps ≥ 50")
    res = soak(args.envs, args.steps, args.seed)
    print(json.dumps(res, indent=1))
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(res, indent=1))
    return res


if __name__ == "__main__":
    main()
