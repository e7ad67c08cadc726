"""Robustness: controllers tuned on the default plant, run on plant variants.

    python -m benchmarks.robustness [--out results/robustness] [--ppo-model PATH] [--seed 0]

Every method is tuned once on the default plant with the budgets of ``benchmarks.wilc_vs_ppo``
(ZN, the PID grid, the P-/Q-ILC grids, the GA), then run for 8 fresh trials on each variant:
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
from pathlib import Path
from typing import Any

import numpy as np

from pneumatic_gym import DisturbanceParams, PlantParams, SensorParams

VARIANTS: dict[str, dict[str, Any]] = {
    "nominal": {},
    "payload 6 kg": {
        "params": dataclasses.replace(
            PlantParams(), cylinder=dataclasses.replace(PlantParams().cylinder, mass=6.0)
        )
    },
    "supply 5 bar abs": {
        "params": dataclasses.replace(
            PlantParams(), gas=dataclasses.replace(PlantParams().gas, P_s=5.0e5)
        )
    },
    "friction 1.8x": {
        "params": dataclasses.replace(
            PlantParams(),
            friction=dataclasses.replace(PlantParams().friction, coulomb=61.0, static=94.0),
        )
    },
    "noise 30 um": {"sensor": SensorParams(noise_std=30e-6)},
    "load pulses": {"disturbance": DisturbanceParams(pulse_rate=2.0, pulse_force=80.0)},
    "load drift": {"disturbance": DisturbanceParams(drift_force=40.0)},
}


def tune(seed: int, generations: int, population: int) -> dict[str, Any]:
    """Everything tuned on the default plant."""
    from agents.fuzzy_pd import PAPER_CHROMOSOME, FuzzyPD
    from agents.ga import tune_fuzzy_pd_ga
    from agents.ilc import tune_ilc
    from agents.pid import PID, grid_search_pid, ziegler_nichols
    from agents.wilc import FuzzyFeedback, fuzzy_for_plant

    zn = ziegler_nichols(seed=seed)
    fz = fuzzy_for_plant(zn)

    def loop(b: int) -> FuzzyFeedback:
        return FuzzyFeedback(
            FuzzyPD(np.tile(PAPER_CHROMOSOME, (b, 1)), e_max=fz.e_max, de_max=fz.de_max)
        )

    first = PID(zn.kp, zn.ki, zn.kd)
    return {
        "zn": zn,
        "fuzzy": fz,
        "grid": grid_search_pid(seed=seed),
        "p": tune_ilc("p", loop, trials=8, seed=seed, first_trial=first)["best"],
        "q": tune_ilc("q", loop, trials=8, seed=seed, first_trial=first)["best"],
        "ga": tune_fuzzy_pd_ga(generations=generations, population=population, seed=seed, zn=zn),
    }


def agents_for(t: dict[str, Any], ppo: Any) -> dict[str, Any]:
    """Fresh agents with the tuned parameters (learners start with an empty profile)."""
    from agents.fuzzy_pd import FuzzyPD
    from agents.ilc import PILCAgent, QILCAgent
    from agents.pid import PID
    from agents.wilc import FuzzyFeedback, WILCAgent

    zn, fz = t["zn"], t["fuzzy"]

    def first() -> PID:
        return PID(zn.kp, zn.ki, zn.kd)

    out: dict[str, Any] = {
        "zn-pid": zn.agent(),
        "grid-pid": t["grid"].agent(),
        "p-ilc": PILCAgent(
            FuzzyFeedback(fz), gamma=t["p"]["gamma"], lead=int(t["p"]["lead"]), first_trial=first()
        ),
        "q-ilc": QILCAgent(
            FuzzyFeedback(fz),
            gamma=t["q"]["gamma"],
            cutoff=t["q"]["cutoff"],
            lead=int(t["q"]["lead"]),
            first_trial=first(),
        ),
        "wilc-paper": WILCAgent(fz, first_trial=first()),
        "wilc-ga": WILCAgent(
            FuzzyPD(t["ga"].chromosome, e_max=t["ga"].e_max, de_max=t["ga"].de_max),
            first_trial=first(),
        ),
    }
    if ppo is not None:
        out["ppo"] = ppo
    return out


def variant_unit(unit: tuple[Any, ...]) -> dict[str, list[float]]:
    """One work unit: every method on one plant variant -> {method: RMS per trial [m]}."""
    import gymnasium as gym

    import pneumatic_gym  # noqa: F401
    from agents.base import run_trials, trial_seeds

    _, kw, t, ppo_model, seed, trials = unit
    ppo = None
    if ppo_model is not None:
        from agents.rl import PPOAgent

        ppo = PPOAgent.load(ppo_model)
    env = gym.make("PneumaticServo-v0", **kw)
    seeds = trial_seeds(seed, trials, 1, 0xB0B)
    return {
        m: run_trials(env, a, trials, seed=seeds, keep="none").rms_true[:, 0].tolist()
        for m, a in agents_for(t, ppo).items()
    }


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

    from agents.executor import make_executor

    t = tune(args.seed, args.ga_generations, args.ga_population)
    units = [
        (vname, kw, t, args.ppo_model, args.seed, args.trials) for vname, kw in VARIANTS.items()
    ]
    table: dict[str, dict[str, list[float]]] = {}
    executor = make_executor(args.backend, address=args.address, workers=args.workers)
    try:
        for i, rows in executor.imap(variant_unit, units):
            vname = units[i][0]
            for mname, curve in rows.items():
                table.setdefault(mname, {})[vname] = curve
            print(
                f"{vname}: " + ", ".join(f"{m} {1e3 * c[-1]:.3f}" for m, c in rows.items()),
                flush=True,
            )
    finally:
        executor.close()
    table = {m: {v: row[v] for v in VARIANTS if v in row} for m, row in table.items()}
    names = list(VARIANTS)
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
        "variants": {k: {kk: str(vv) for kk, vv in v.items()} for k, v in VARIANTS.items()},
        "rms_true_m": table,
        "tuned": {
            "zn": [t["zn"].K_u, t["zn"].T_u],
            "grid": [t["grid"].kp, t["grid"].ki, t["grid"].kd],
            "p_ilc": t["p"],
            "q_ilc": t["q"],
            "ga": t["ga"].chromosome.tolist(),
        },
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
