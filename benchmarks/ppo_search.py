"""PPO hyperparameter search with Optuna on a dev task: where ``PPOConfig``'s defaults come from.

    python -m benchmarks.ppo_search --trials 12 --steps 200000 --workers 2 \\
        --out benchmarks/figures/ppo_search

Optuna's TPE sampler (the RL zoo's choice) proposes settings of
:class:`~agents.rl.configs.PPOConfig` (learning rate, discount horizon in seconds, GAE λ, initial
log-std, gSDE, network, rollout, minibatch, epochs, action repeat, reference preview); each is
trained from scratch on the **default task (a dev task)** for ``--steps`` env steps with its own
seed, evaluated on fresh deterministic trials every ``--eval-trials`` trials' worth of steps, and
pruned by Optuna's median rule against earlier trials at the same step. The objective is the last
evaluation's **measured** RMS [m] (what the position sensor reports: the training runs on the
task's rig, which withholds the true position); pruning and the refine rung read the same.

With ``--residual-base`` the search trains the residual policy on that feedback law instead
(:mod:`agents.rl.io`); the base is built once per worker process (and once per refine job) by
its own method, and those builds are counted.

With ``--max-u-high U`` the search is **valve-safe**: each trial's evaluation also measures its
valve command's RMS above 50 Hz (what the controller sent; no truth), the sampler treats
u_high ≤ U as a constraint (Optuna's ``Trial.set_constraint``, which TPE reads), the best trial and
the refine rung's choice are the lowest RMS among the settings that meet it, and the space
gains the residual's range ``rl_residual_scale`` and action low-pass ``rl_action_tau``. It
prunes nothing (the median rule reads the RMS alone).

``--workers`` processes share one Optuna journal file (``study.log``, appended: an interrupted
search resumes where it stopped). ``search.json`` records every trial, its env steps (training
and evaluation trials; a pruned trial counts the steps it used), the base builds and the total,
which the chosen defaults carry as ``ppo_search_steps``: every PPO row records it beside its
budget, as every method's design-time spend is (docs/ledger.md).
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import os
import sys
import threading
import time
from pathlib import Path
from typing import Any

from agents.core.io import write_json

#: the task the search runs on (dev split)
SEARCH_TASK = "default"


def suggest(trial: Any) -> dict[str, Any]:
    """One point of the search space as ``PPOConfig`` fields."""
    width = trial.suggest_categorical("width", [64, 256])
    return {
        "ppo_lr": trial.suggest_float("ppo_lr", 1e-5, 1e-3, log=True),
        "ppo_horizon": trial.suggest_categorical("ppo_horizon", [0.02, 0.05, 0.1, 0.2, 0.5]),
        "ppo_gae_lambda": trial.suggest_categorical("ppo_gae_lambda", [0.9, 0.95, 0.98]),
        "ppo_log_std_init": trial.suggest_float("ppo_log_std_init", -3.0, -0.5),
        "ppo_sde": trial.suggest_categorical("ppo_sde", [False, True]),
        "ppo_net_arch": (width, width),
        "ppo_activation": trial.suggest_categorical("ppo_activation", ["tanh", "relu"]),
        "ppo_rollout": trial.suggest_categorical("ppo_rollout", [256, 512, 1024]),
        "ppo_batch": trial.suggest_categorical("ppo_batch", [256, 1024]),
        "ppo_epochs": trial.suggest_categorical("ppo_epochs", [5, 10]),
        "rl_repeat": trial.suggest_categorical("rl_repeat", [1, 2, 5]),
        "rl_preview": trial.suggest_categorical("rl_preview", [0.0, 0.05, 0.2]),
    }


def suggest_valve(trial: Any) -> dict[str, Any]:
    """:func:`suggest`'s space plus the residual's valve-side settings (``--max-u-high``)."""
    return suggest(trial) | {
        "rl_residual_scale": trial.suggest_categorical("rl_residual_scale", [0.05, 0.1, 0.2]),
        "rl_action_tau": trial.suggest_categorical("rl_action_tau", [0.0, 0.01, 0.02]),
    }


def _objective(args: argparse.Namespace, index: int = 0) -> Any:
    import copy

    import optuna

    from agents import methods
    from agents.rl.configs import SEARCH_LAYOUT, PPOConfig
    from agents.rl.ppo import train_ppo
    from pneumatic_gym import tasks

    task = tasks.get(SEARCH_TASK).config
    base = None
    if args.residual_base is not None:  # built once per worker process, counted
        built = methods.get(args.residual_base).build(task, seed=0)
        base = built.agent
        _study(args, index).set_user_attr(f"base_build_steps_{index}", built.tuning_steps)

    def objective(trial: optuna.Trial) -> float:
        fields = suggest(trial) if args.max_u_high is None else suggest_valve(trial)
        cfg = PPOConfig(
            ppo_steps=args.steps, ppo_eval_trials=args.eval_trials, **(SEARCH_LAYOUT | fields)
        )
        used = [0]

        def report(steps: int, rms: float) -> bool:
            used[0] = steps
            trial.report(rms, steps)
            return not trial.should_prune()

        t0 = time.perf_counter()
        res = train_ppo(
            task,
            cfg,
            seed=1000 + trial.number,
            on_eval=report,
            base=None if base is None else (lambda: copy.deepcopy(base)),
        )
        trial.set_user_attr("train_steps", res.env_steps)
        trial.set_user_attr("eval_steps", res.eval_steps)
        trial.set_user_attr("env_steps", res.env_steps + res.eval_steps)
        trial.set_user_attr("wall_s", time.perf_counter() - t0)
        trial.set_user_attr("curve", res.curve)
        trial.set_user_attr("u_high", res.effort[-1])
        if args.max_u_high is not None:
            trial.set_constraint("u_high", res.effort[-1] - args.max_u_high)
        if trial.should_prune():
            raise optuna.TrialPruned()
        return res.curve[-1][1]

    return objective


def _watch_parent(parent: int) -> None:
    """Exit this worker when its parent process is gone (killed): an orphaned worker would
    go on writing into the journal of a search that was stopped, or started again."""

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(1.0)
        os._exit(1)

    threading.Thread(target=watch, daemon=True).start()


def _lock(out: Path) -> Any:
    """An exclusive lock on the search folder ``out`` (``search.lock``), held until this
    process ends; None if another search holds it."""
    import fcntl

    fh = (out / "search.lock").open("a")
    try:
        fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        fh.close()
        return None
    return fh


def _worker(args: argparse.Namespace, n: int, index: int, parent: int) -> None:
    import optuna

    _watch_parent(parent)
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = _study(args, index)
    study.optimize(_objective(args, index), n_trials=n)


def _study(args: argparse.Namespace, index: int = 0) -> Any:
    """The shared study; each worker's sampler has its own seed (``--seed`` + worker index)."""
    import optuna
    from optuna.storages import JournalStorage
    from optuna.storages.journal import JournalFileBackend

    storage = JournalStorage(JournalFileBackend(str(args.out / "study.log")))
    return optuna.create_study(
        study_name="ppo",
        storage=storage,
        direction="minimize",
        load_if_exists=True,
        sampler=optuna.samplers.TPESampler(seed=args.seed + index, n_startup_trials=4),
        # a valve-safe search does not prune: the median rule reads the RMS alone and would
        # stop the quiet settings that lose to chattering ones
        pruner=optuna.pruners.NopPruner()
        if args.max_u_high is not None
        else optuna.pruners.MedianPruner(n_startup_trials=4, n_warmup_steps=args.steps // 4),
    )


def fields_of(params: dict[str, Any]) -> dict[str, Any]:
    """``PPOConfig`` fields from a trial's Optuna parameters."""
    p = dict(params)
    width = p.pop("width")
    return p | {"ppo_net_arch": (width, width)}


def _refine_job(job: tuple[dict[str, Any], int, int, str | None, int]) -> dict[str, Any]:
    import copy

    from agents import methods
    from agents.rl.configs import SEARCH_LAYOUT, PPOConfig
    from agents.rl.ppo import train_ppo
    from pneumatic_gym import tasks

    params, steps, seed, residual_base, eval_trials = job
    task = tasks.get(SEARCH_TASK).config
    built = None if residual_base is None else methods.get(residual_base).build(task, seed=0)
    base = None if built is None else built.agent
    cfg = PPOConfig(
        ppo_steps=steps, ppo_eval_trials=eval_trials, **(SEARCH_LAYOUT | fields_of(params))
    )
    res = train_ppo(
        task, cfg, seed=seed, base=None if base is None else (lambda: copy.deepcopy(base))
    )
    base_steps = 0 if built is None else int(built.tuning_steps or 0)
    return {
        "params": params,
        "seed": seed,
        "train_steps": res.env_steps,
        "eval_steps": res.eval_steps,
        "base_build_steps": base_steps,
        "env_steps": res.env_steps + res.eval_steps + base_steps,
        "curve": res.curve,
        "u_high": res.effort[-1],
    }


def refine(args: argparse.Namespace, search: dict[str, Any]) -> dict[str, Any]:
    """Successive halving's second rung: the ``--refine`` best distinct settings of the search,
    each retrained for ``--refine-steps`` on ``--refine-seeds`` fresh seeds; the lowest mean
    final RMS wins (with ``--max-u-high``: among the trials and then the settings whose command
    above 50 Hz meets it, on the mean over the seeds; if none does, the lowest mean u_high)."""
    done = sorted(
        (t for t in search["trials"] if t["state"] == "COMPLETE" and _meets(t, args.max_u_high)),
        key=lambda t: t["value_m"],
    )
    if not done:  # nothing meets the limit: the quietest commands go on
        done = sorted(
            (t for t in search["trials"] if t["state"] == "COMPLETE"),
            key=lambda t: float("inf") if t.get("u_high") is None else t["u_high"],
        )
    picked: list[dict[str, Any]] = []
    for t in done:
        if t["params"] not in picked:
            picked.append(t["params"])
        if len(picked) == args.refine:
            break
    jobs = [
        (p, args.refine_steps, 2000 + 100 * i + j, args.residual_base, args.eval_trials)
        for i, p in enumerate(picked)
        for j in range(args.refine_seeds)
    ]
    ctx = mp.get_context("spawn")
    with ctx.Pool(args.workers) as pool:
        runs = pool.map(_refine_job, jobs, chunksize=1)
    table = []
    for p in picked:
        rs = [r for r in runs if r["params"] == p]
        finals = [r["curve"][-1][1] for r in rs]
        highs = [r["u_high"] for r in rs]
        table.append(
            {
                "params": p,
                "final_rms_m": finals,
                "mean_final_rms_m": float(sum(finals) / len(finals)),
                "u_high": highs,
                "mean_u_high": float(sum(highs) / len(highs)),
            }
        )
    ok = [r for r in table if args.max_u_high is None or r["mean_u_high"] <= args.max_u_high]
    if ok:
        best = min(ok, key=lambda r: r["mean_final_rms_m"])
    else:
        best = min(table, key=lambda r: r["mean_u_high"])
    return {
        "steps_per_run": args.refine_steps,
        "seeds": args.refine_seeds,
        "runs": runs,
        "table": table,
        "best": best,
        "env_steps": int(sum(r["env_steps"] for r in runs)),
    }


def _meets(trial: dict[str, Any], limit: float | None) -> bool:
    """Whether a summarized trial's command above 50 Hz meets ``limit`` (None: no limit)."""
    return limit is None or (trial.get("u_high") is not None and trial["u_high"] <= limit)


def summarize(study: Any, limit: float | None = None) -> dict[str, Any]:
    """Every finished or pruned trial, the env steps of all of them, the best trial (with
    ``limit``: the best of those whose command above 50 Hz is at most ``limit``)."""
    import optuna

    rows = []
    for t in study.trials:
        if t.state not in (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.PRUNED):
            continue
        rows.append(
            {
                "number": t.number,
                "state": t.state.name,
                "value_m": t.value,
                "params": t.params,
                "env_steps": t.user_attrs.get("env_steps", 0),
                "wall_s": t.user_attrs.get("wall_s"),
                "curve": t.user_attrs.get("curve", []),
                "u_high": t.user_attrs.get("u_high"),
            }
        )
    done = [r for r in rows if r["state"] == "COMPLETE" and _meets(r, limit)]
    best = min(done, key=lambda r: r["value_m"]) if done else None
    builds = {k: int(v) for k, v in study.user_attrs.items() if k.startswith("base_build_steps")}
    return {
        "task": SEARCH_TASK,
        "trials": rows,
        "base_builds": builds,
        "total_env_steps": int(sum(r["env_steps"] for r in rows) + sum(builds.values())),
        "best": best,
        "max_u_high": limit,
    }


def report(out: dict[str, Any]) -> str:
    """A search's tables (markdown): every trial of the first rung, then the second rung."""
    keys = [
        "ppo_lr",
        "ppo_horizon",
        "ppo_gae_lambda",
        "ppo_log_std_init",
        "ppo_sde",
        "width",
        "ppo_activation",
        "ppo_rollout",
        "ppo_batch",
        "ppo_epochs",
        "rl_repeat",
        "rl_preview",
    ]
    valve = out.get("max_u_high") is not None  # a valve-safe search: its command's column
    if valve:
        keys += ["rl_residual_scale", "rl_action_tau"]

    def cell(v: Any) -> str:
        if isinstance(v, bool):
            return "on" if v else "off"
        return f"{v:.3g}" if isinstance(v, float) else str(v)

    lines = [
        "| trial | state | RMS at the end [mm] | "
        + ("u > 50 Hz | " if valve else "")
        + "env steps | "
        + " | ".join(keys)
        + " |",
        "|---:|---|---:|" + ("---:|" if valve else "") + "---:|" + "---|" * len(keys),
    ]
    for t in out["trials"]:
        v = "–" if t["value_m"] is None else f"{1e3 * t['value_m']:.3f}"
        if t["state"] == "PRUNED" and t["curve"]:
            v = f"{1e3 * t['curve'][-1][1]:.3f} (pruned)"
        high = ""
        if valve:
            high = "– | " if t.get("u_high") is None else f"{t['u_high']:.3f} | "
        lines.append(
            f"| {t['number']} | {t['state'].lower()} | {v} | {high}{t['env_steps']:,} | "
            + " | ".join(cell(t["params"].get(k)) for k in keys)
            + " |"
        )
    if "refine" in out:
        r = out["refine"]
        lines += [
            "",
            f"Second rung: {r['seeds']} fresh seeds × {r['steps_per_run']:,} env steps each.",
            "",
            "| setting (lr, horizon, log-std, width, activation) | final RMS per seed [mm] "
            "| mean |" + (" u > 50 Hz, mean |" if valve else ""),
            "|---|---:|---:|" + ("---:|" if valve else ""),
        ]
        for row in r["table"]:
            p = row["params"]
            name = (
                f"{p['ppo_lr']:.3g}, {p['ppo_horizon']:g} s, {p['ppo_log_std_init']:.2f}, "
                f"{p['width']}, {p['ppo_activation']}"
            )
            per = ", ".join(f"{1e3 * x:.2f}" for x in row["final_rms_m"])
            high = f" {row['mean_u_high']:.3f} |" if valve else ""
            lines.append(f"| {name} | {per} | {1e3 * row['mean_final_rms_m']:.2f} |{high}")
    lines += ["", f"Env steps in all: {out['total_env_steps']:,}."]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=12, help="search trials in all")
    ap.add_argument("--steps", type=int, default=200_000, help="env steps per trial")
    ap.add_argument("--eval-trials", type=int, default=10, help="evaluation interval [trials]")
    ap.add_argument("--workers", type=int, default=2, help="processes")
    ap.add_argument("--seed", type=int, default=0, help="sampler seed")
    ap.add_argument(
        "--residual-base",
        default=None,
        help="search the residual policy on this feedback law (fuzzy-pd, zn-pid, force-pd)",
    )
    ap.add_argument(
        "--refine", type=int, default=0, help="retrain the N best distinct settings (0: no)"
    )
    ap.add_argument("--refine-steps", type=int, default=1_000_000, help="env steps per rerun")
    ap.add_argument("--refine-seeds", type=int, default=2, help="fresh seeds per setting")
    ap.add_argument(
        "--max-u-high",
        type=float,
        default=None,
        help="valve-safe search: the command's RMS above 50 Hz a setting may have (e.g. 0.05)",
    )
    ap.add_argument("--out", type=Path, default=Path("benchmarks/figures/ppo_search"))
    ap.add_argument(
        "--report", action="store_true", help="print the tables of the search in --out and stop"
    )
    args = ap.parse_args(argv)
    if args.report:
        print(report(json.loads((args.out / "search.json").read_text())))
        return 0
    if args.trials < 1 or args.steps < 1 or args.workers < 1 or args.eval_trials < 1:
        ap.error("--trials, --steps, --workers and --eval-trials must be positive")
    if args.max_u_high is not None and not args.max_u_high > 0:
        ap.error(f"--max-u-high must be > 0, got {args.max_u_high}")
    from agents import methods

    if args.residual_base is not None and args.residual_base not in methods.loop_names():
        ap.error(f"--residual-base must be a loop: one of {', '.join(methods.loop_names())}")
    try:
        import optuna  # noqa: F401
    except ImportError:
        ap.error("the search needs optuna (the rl extra): pip install -e '.[rl]'")
    args.out.mkdir(parents=True, exist_ok=True)
    lock = _lock(args.out)
    if lock is None:
        ap.error(f"--out {args.out}: another search is running in it")
    study = _study(args)
    if study.trials and study.user_attrs.get("max_u_high") != args.max_u_high:
        ap.error(
            f"--out {args.out} holds a search with --max-u-high "
            f"{study.user_attrs.get('max_u_high')}, not {args.max_u_high}"
        )
    study.set_user_attr("max_u_high", args.max_u_high)
    left = max(0, args.trials - len(study.trials))
    shares = [left // args.workers + (i < left % args.workers) for i in range(args.workers)]
    ctx = mp.get_context("spawn")
    me = os.getpid()
    procs = [ctx.Process(target=_worker, args=(args, n, i, me)) for i, n in enumerate(shares) if n]
    for p in procs:
        p.start()
    for p in procs:
        p.join()
    out = summarize(_study(args), args.max_u_high) | {"residual_base": args.residual_base}
    out["search_env_steps"] = out["total_env_steps"]
    if args.refine:
        out["refine"] = refine(args, out)
        out["total_env_steps"] += out["refine"]["env_steps"]
        out["chosen"] = fields_of(out["refine"]["best"]["params"])
    elif out["best"] is not None:
        out["chosen"] = fields_of(out["best"]["params"])
    out["argv"] = argv if argv is not None else sys.argv[1:]
    write_json(args.out / "search.json", out)
    print(f"{len(out['trials'])} trials, {out['total_env_steps']:,} env steps in all")
    if "chosen" in out:
        print(f"chosen: {out['chosen']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
