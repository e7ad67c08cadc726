"""Generalization: one policy trained on all dev tasks, evaluated on the test tasks at trial 1.

    python -m benchmarks.generalization --steps 3000000 --seeds 3 --workers 2 \\
        --out benchmarks/figures/generalization

The training distribution is the mixture of the suite's dev tasks as they run (their references
and plants; :class:`~agents.rl.sb3.MixtureVecEnv`, one plant per task). Rows, on each test task's
first trial (3 evaluation seeds per trained seed):

* ``ppo-dr``: PPO with ``PPOConfig``'s defaults trained on the mixture for ``--steps`` env steps
  (``--seeds`` seeds); without memory trial 1 is every trial; with ``--memory H`` it observes
  the previous trial's error (:mod:`agents.rl.io`) and runs ``--trials`` trials in a row on each
  test task, so whether it learns across trials on a task it has not seen is measured;
* ``pid-dr`` / ``fuzzy-pd-dr``: a fixed PID and the paper's fuzzy PD (six genes free, ZN-
  normalized on the default task) tuned on the same mixture with the same env-step budget
  (:func:`agents.bench.distribution.tune_on_tasks`);
* for reference, the learners that relearn on each test task (from the committed test-split runs
  ``force_test`` and ``suite``): their RMS at trials 1 and 10 and their env steps on that task
  (tuning + 10 trials).

Each test task is marked inside or outside the training ranges (reference shape, amplitude,
frequency, mass, supply, Coulomb friction, sensor noise, disturbance kind), computed from the
configurations.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from agents.core.io import write_json

FIGURES = Path(__file__).resolve().parent / "figures"
#: learners that relearn on each test task, and the committed run each comes from
RELEARNERS = {"q-ilc-force": "force_test", "wilc-tf": "force_test", "wilc-ga": "suite"}
EVAL_SEEDS = 3


def descriptors(cfg: Any) -> dict[str, Any]:
    """What a task varies, as comparable values (numbers and categories)."""
    from pneumatic_gym import references

    kw = dict(cfg.reference_kwargs)
    gen = getattr(references, cfg.reference) if isinstance(cfg.reference, str) else None
    defaults = {}
    if gen is not None:
        import inspect

        defaults = {
            k: v.default
            for k, v in inspect.signature(gen).parameters.items()
            if v.default is not inspect.Parameter.empty
        }
    d = cfg.disturbance
    out: dict[str, Any] = {
        "reference": cfg.reference if isinstance(cfg.reference, str) else "array",
        "mass_kg": cfg.params.cylinder.mass,
        "supply_pa": cfg.params.gas.P_s,
        "coulomb_n": cfg.params.friction.coulomb,
        "noise_m": cfg.sensor.noise_std,
        "disturbance": ("pulses" if d.pulse_rate > 0 else "")
        + ("drift" if d.drift_force > 0 else ""),
    }
    if cfg.reference == "sine":
        out["amplitude_m"] = kw.get("amplitude", defaults.get("amplitude"))
        out["frequency_hz"] = kw.get("frequency", defaults.get("frequency"))
    return out


def outside(test: dict[str, Any], train: list[dict[str, Any]]) -> list[str]:
    """The descriptors of ``test`` outside the training ranges (numbers: the dev min-max;
    categories: the dev set)."""
    out = []
    for k, v in test.items():
        seen = [t[k] for t in train if k in t]
        if isinstance(v, str):
            if v and v not in seen:
                out.append(f"{k} {v}")
        elif seen and not (min(seen) - 1e-12 <= v <= max(seen) + 1e-12):
            out.append(f"{k} {v:g} (dev {min(seen):g}–{max(seen):g})")
    return out


def _on_test_tasks(agent_for: Any, seed: int, trials: int = 1) -> dict[str, list[list[float]]]:
    """RMS [m] of trials 1…``trials`` on every test task, ``EVAL_SEEDS`` evaluation seeds each
    ({task: [[trial 1, …] per evaluation seed]}); ``agent_for(task)`` gives a fresh agent for a
    task's configuration, which then runs the trials in a row (a policy with trial memory
    carries its memory from one to the next)."""
    import gymnasium as gym

    from agents.core.agent import run_trials, trial_seeds
    from pneumatic_gym import tasks

    out = {}
    seeds = trial_seeds(seed, trials, EVAL_SEEDS, 0x6E4)
    for name in tasks.names("test"):
        task = tasks.get(name).config
        env = gym.make("PneumaticServo-v0", config=task)
        out[name] = [
            run_trials(env, agent_for(task), trials, seed=seeds[:, [i]], keep="none")
            .rms_true[:, 0]
            .tolist()
            for i in range(EVAL_SEEDS)
        ]
    return out


def _train(job: tuple[int, int, int]) -> dict[str, Any]:
    """One seed of the randomized policy: train, then evaluate on every test task."""
    from agents.rl.configs import SEARCH_LAYOUT, PPOConfig
    from agents.rl.ppo import train_ppo
    from pneumatic_gym import tasks

    seed, steps, eval_every, memory, trials = job
    dev = [tasks.get(n).config for n in tasks.names("dev")]
    # the layout it was run with (one plant per task: the in-phase rollout of the search)
    cfg = PPOConfig(**SEARCH_LAYOUT, ppo_steps=steps, ppo_eval_trials=eval_every, rl_memory=memory)
    t0 = time.perf_counter()
    res = train_ppo(tasks=dev, config=cfg, n_envs=1, seed=seed)
    out: dict[str, Any] = {
        "seed": seed,
        "env_steps": res.env_steps,
        "wall_s": time.perf_counter() - t0,
        "curve": res.curve,
    }
    per = _on_test_tasks(res.agent.retarget, seed, trials)
    out["test"] = {t: [x[0] for x in v] for t, v in per.items()}
    if trials > 1:
        out["test_trials"] = per
    return out


def _fixed(budget: int, seed: int) -> dict[str, Any]:
    """The PID and the fuzzy PD tuned on the dev mixture with ``budget`` env steps each, and
    their trial-1 RMS on every test task."""
    from agents.bench.distribution import fuzzy_law, pid_law, tune_on_tasks
    from pneumatic_gym import tasks

    dev = [tasks.get(n).config for n in tasks.names("dev")]
    out: dict[str, Any] = {}
    for name, law in (
        ("pid-dr", pid_law()),
        ("fuzzy-pd-dr", fuzzy_law(tasks.get("default").config, seed)),
    ):
        t0 = time.perf_counter()
        tuned = tune_on_tasks(law, dev, budget, seed=seed)
        row: dict[str, Any] = {
            "params": tuned.params,
            "dev_geomean_rms_m": tuned.score_m,
            "env_steps": tuned.env_steps,
            "wall_s": time.perf_counter() - t0,
            "history": tuned.history,
        }
        per = _on_test_tasks(lambda _t, tuned=tuned: tuned.agent(), seed)
        row["test"] = {t: [x[0] for x in v] for t, v in per.items()}
        out[name] = row
    return out


def _relearners() -> dict[str, Any]:
    """Trials 1 and 10 (mean over seeds) and env steps on each test task of the learners that
    relearn there, from the committed test-split runs."""
    import json

    out: dict[str, Any] = {}
    for method, run in RELEARNERS.items():
        rows = json.loads((FIGURES / run / "results.json").read_text())["runs"]
        per: dict[str, Any] = {}
        for r in rows:
            if r["method"] != method:
                continue
            per.setdefault(r["task"], []).append(r)
        out[method] = {
            t: {
                "trial1_m": float(np.mean([r["rms_per_trial_m"][0] for r in rs])),
                "trial10_m": float(np.mean([r["rms_per_trial_m"][9] for r in rs])),
                "steps_to_trial10": int(
                    np.mean([r["tuning_steps"] + 10 * r["n_steps_per_trial"] for r in rs])
                ),
            }
            for t, rs in per.items()
        }
    return out


def markdown(res: dict[str, Any]) -> str:
    """The generalization table [mm]: trial-1 RMS per test task (mean over seeds × evaluation
    seeds; PPO with its seed range), the relearners' trials 1 / 10 (read from their committed
    runs now, not the copy the run stored: a re-run of those shows here), inside or outside."""
    rl = res["ppo"]
    relearners = _relearners()
    k = len(next(iter(rl[0]["test_trials"].values()))[0]) if "test_trials" in rl[0] else 1
    last = f" | ppo-dr, trial {k}" if k > 1 else ""
    lines = [
        f"| test task | inside dev ranges? | ppo-dr, trial 1 (seed range){last} | pid-dr "
        "| fuzzy-pd-dr | q-ilc-force, trial 1 / 10 | wilc-tf, trial 1 / 10 "
        "| wilc-ga, trial 1 / 10 |",
        "|---|---|---:|" + ("---:|" if k > 1 else "") + "---:|---:|---:|---:|---:|",
    ]
    for t, why in res["outside"].items():
        per_seed = [1e3 * float(np.mean(r["test"][t])) for r in rl]
        fixed = [
            1e3 * float(np.mean(res["fixed"][m]["test"][t])) for m in ("pid-dr", "fuzzy-pd-dr")
        ]
        rel = []
        for m in RELEARNERS:
            v = relearners[m].get(t)
            rel.append(
                "–" if v is None else f"{1e3 * v['trial1_m']:.2f} / {1e3 * v['trial10_m']:.2f}"
            )
        inside = "inside" if not why else "outside: " + "; ".join(why)
        extra = ""
        if k > 1:
            lastk = [1e3 * float(np.mean([x[-1] for x in r["test_trials"][t]])) for r in rl]
            extra = f" {np.mean(lastk):.2f} |"
        lines.append(
            f"| {t} | {inside} | {np.mean(per_seed):.2f} ({min(per_seed):.2f}–{max(per_seed):.2f}) "
            f"|{extra} {fixed[0]:.2f} | {fixed[1]:.2f} | " + " | ".join(rel) + " |"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=3_000_000, help="env steps per PPO seed")
    ap.add_argument("--seeds", type=int, default=3, help="PPO seeds")
    ap.add_argument("--eval-every", type=int, default=100, help="training-curve interval [trials]")
    ap.add_argument("--workers", type=int, default=2, help="PPO seeds trained at once")
    ap.add_argument(
        "--memory", type=float, default=0.0, help="the policy's trial memory horizon [s] (0: off)"
    )
    ap.add_argument("--trials", type=int, default=1, help="trials in a row on each test task (PPO)")
    ap.add_argument("--out", type=Path, default=FIGURES / "generalization")
    args = ap.parse_args(argv)
    if min(args.steps, args.seeds, args.workers, args.eval_every, args.trials) < 1:
        ap.error("--steps, --seeds, --eval-every, --trials and --workers must be positive")
    if args.memory < 0:
        ap.error("--memory must be ≥ 0 s")
    if (args.out / "generalization.json").exists():
        ap.error(f"{args.out} already holds a run; choose another --out")
    from pneumatic_gym import tasks

    args.out.mkdir(parents=True, exist_ok=True)
    train = [descriptors(tasks.get(n).config) for n in tasks.names("dev")]
    res: dict[str, Any] = {
        "argv": argv if argv is not None else sys.argv[1:],
        "outside": {
            n: outside(descriptors(tasks.get(n).config), train) for n in tasks.names("test")
        },
        "relearners": _relearners(),
    }
    ctx = mp.get_context("spawn")
    with ctx.Pool(args.workers) as pool:
        pending = pool.map_async(
            _train,
            [(s, args.steps, args.eval_every, args.memory, args.trials) for s in range(args.seeds)],
            chunksize=1,
        )
        res["fixed"] = _fixed(args.steps, seed=0)
        res["ppo"] = pending.get()
    write_json(args.out / "generalization.json", res)
    (args.out / "generalization.md").write_text(
        "# Generalization to the test tasks (trial 1)\n\n"
        f"`python -m benchmarks.generalization {' '.join(res['argv'])}`\n\n" + markdown(res) + "\n"
    )
    print(markdown(res))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
