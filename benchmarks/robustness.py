"""Robustness: controllers tuned on the default plant, run on plant variants.

    python -m benchmarks.robustness [--out results/robustness] [--ppo-model PATH] [--seed 0]

Every method is tuned once on the default plant by its recipe (:mod:`agents.methods`, the
budgets of ``pneumatic-servo bench``: ZN, the PID grid, the P-/Q-ILC grids, the GA), then run
for 8 fresh trials on each variant:
heavier payload, lower supply pressure, higher friction, more sensor noise, non-repeatable load
pulses, a slow load drift. The learners (ILC, WILC) keep their tuned hyperparameters but learn
their feedforward anew on each variant (that is what ILC does on a new plant); PID and PPO do
not learn. PPO is included when ``--ppo-model`` names a model saved by the benchmark
(``results/ppo_seed0``; SB3 zips use pickle: trusted files only).

Writes ``robustness.json``, ``robustness.md`` (RMS at trial 8 per variant, mm) and
``robustness.png``.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time
from pathlib import Path
from typing import Any

import numpy as np

from pneumatic_gym import DisturbanceParams, PlantParams, SensorParams, TrialConfig

_P = PlantParams()
VARIANTS: dict[str, TrialConfig] = {
    "nominal": TrialConfig(),
    "payload 6 kg": TrialConfig(
        params=dataclasses.replace(_P, cylinder=dataclasses.replace(_P.cylinder, mass=6.0))
    ),
    "supply 5 bar abs": TrialConfig(
        params=dataclasses.replace(_P, gas=dataclasses.replace(_P.gas, P_s=5.0e5))
    ),
    "friction 1.8x": TrialConfig(
        params=dataclasses.replace(
            _P, friction=dataclasses.replace(_P.friction, coulomb=61.0, static=94.0)
        )
    ),
    "noise 30 um": TrialConfig(sensor=SensorParams(noise_std=30e-6)),
    "load pulses": TrialConfig(disturbance=DisturbanceParams(pulse_rate=2.0, pulse_force=80.0)),
    "load drift": TrialConfig(disturbance=DisturbanceParams(drift_force=40.0)),
}
TUNED_ON = TrialConfig()
#: the non-RL methods, tuned on :data:`TUNED_ON`
METHODS = ("zn-pid", "grid-pid", "p-ilc", "q-ilc", "wilc-paper", "wilc-ga")
SEED_KEY = 0xB0B


def tune(seed: int, generations: int, population: int) -> dict[str, Any]:
    """Every method built by its recipe on the default plant: {name: Built}."""
    from agents import methods

    out = {}
    for m in METHODS:
        recipe = methods.get(m)
        cfg = (
            recipe.config(ga_generations=generations, ga_population=population)
            if m == "wilc-ga"
            else recipe.config()
        )
        t0 = time.perf_counter()
        out[m] = recipe.build(TUNED_ON, cfg, seed=seed)
        print(
            f"tuned {m} on the default plant: {out[m].tuning_steps:,} env steps, "
            f"{time.perf_counter() - t0:.1f} s",
            flush=True,
        )
    return out


def main(argv: list[str] | None = None) -> dict[str, Any]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("results/robustness"))
    ap.add_argument("--ppo-model", type=Path, default=None)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--trials", type=int, default=8)
    ap.add_argument("--ga-generations", type=int, default=5)
    ap.add_argument("--ga-population", type=int, default=20)
    ap.add_argument(
        "--backend",
        choices=("local", "ray"),
        default="local",
        help="where the variants run (one unit each)",
    )
    ap.add_argument("--address", default=None, help="an existing Ray cluster (host:port)")
    ap.add_argument("--workers", type=int, default=None, help="parallel variants")
    args = ap.parse_args(argv)
    if args.trials < 2 or args.ga_generations < 0 or args.ga_population < 4:
        ap.error("need --trials ≥ 2, --ga-generations ≥ 0, --ga-population ≥ 4")
    args.out.mkdir(parents=True, exist_ok=True)
    if args.ppo_model is not None:  # fail before any work if it cannot be loaded
        from agents.rl import PPOAgent

        PPOAgent.load(args.ppo_model)

    from agents.bench import fresh_agents_unit
    from agents.executor import make_executor

    built = tune(args.seed, args.ga_generations, args.ga_population)
    tuned: dict[str, Any] = {m: b.agent for m, b in built.items()}
    if args.ppo_model is not None:
        tuned["ppo"] = str(args.ppo_model)
    units = [(task, tuned, args.seed, SEED_KEY, args.trials) for task in VARIANTS.values()]
    names = list(VARIANTS)
    table: dict[str, dict[str, list[float]]] = {}
    executor = make_executor(args.backend, address=args.address, workers=args.workers)
    try:
        for i, rows in executor.imap(fresh_agents_unit, units):
            vname = names[i]
            for mname, curve in rows.items():
                table.setdefault(mname, {})[vname] = curve
            print(
                f"{vname}: " + ", ".join(f"{m} {1e3 * c[-1]:.3f}" for m, c in rows.items()),
                flush=True,
            )
    finally:
        executor.close()
    table = {m: {v: row[v] for v in VARIANTS if v in row} for m, row in table.items()}
    md = ["| method | " + " | ".join(names) + " |", "|---|" + "---:|" * len(names)]
    for m, row in table.items():
        md.append(f"| {m} | " + " | ".join(f"{1e3 * row[v][-1]:.3f}" for v in names) + " |")
    text = (
        f"RMS of the true position at trial {args.trials} [mm], controllers tuned on the "
        "default plant\n\n" + "\n".join(md)
    )
    (args.out / "robustness.md").write_text(text + "\n")
    res = {
        "settings": vars(args) | {"out": str(args.out), "ppo_model": str(args.ppo_model)},
        "variants": {k: v.to_dict() for k, v in VARIANTS.items()},
        "rms_true_m": table,
        "tuned": {m: b.info for m, b in built.items()},
        "tuning_steps": {m: b.tuning_steps for m, b in built.items()},
    }
    (args.out / "robustness.json").write_text(json.dumps(res, indent=1))
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9, 4))
    w = 0.8 / len(table)
    for j, (m, row) in enumerate(table.items()):
        ax.bar(np.arange(len(names)) + j * w, [1e3 * row[v][-1] for v in names], w, label=m)
    ax.set_xticks(np.arange(len(names)) + 0.4 - w / 2, names, rotation=15, fontsize=8)
    ax.set(
        ylabel=f"RMS at trial {args.trials} [mm]",
        yscale="log",
        title="Controllers tuned on the default plant, run on variants",
    )
    ax.legend(fontsize=7, ncol=4)
    fig.tight_layout()
    fig.savefig(args.out / "robustness.png", dpi=110)
    plt.close(fig)
    print("\n" + text)
    return res


if __name__ == "__main__":
    main()
