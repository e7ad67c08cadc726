"""WILC vs PPO (and the classical baselines) on the same PneumaticServo-v0 task.

    pneumatic-servo bench                                  # the default small budget
    pneumatic-servo bench --ppo-steps 3000000 --seeds 2 --out results/
    python -m benchmarks.wilc_vs_ppo ...                   # the same, as a module

Methods: ``zn-pid``, ``grid-pid``, ``p-ilc``, ``q-ilc``, ``wilc-paper`` (WILC with the paper's
rules eq.(24)), ``wilc-ga`` (rules tuned by the GA), ``ppo``. Every method is tuned with a stated
budget on seed-specific tuning runs and then *evaluated on fresh trials* (other seeds), so
selection does not flatter it. Per method and seed: RMS per trial (eq.(22), true position),
final RMS, IAE and max |e| of the final trial, env steps (evaluation trials; and the total with
all tuning: ZN, grids, GA, PPO training), trials, wall time. PPO does not learn between trials:
its "learning curve" is RMS vs training env steps, measured on fresh deterministic trials.

Outputs in ``--out``: ``results.json`` (written after every finished method, atomically; an
interrupted run keeps what it finished), ``results.md`` (the table), ``rms_vs_trial.png``,
``rms_vs_steps.png`` and ``tracking_<method>.png`` (the best trial of each method).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np

from pneumatic_gym.cli import _positive_int

METHODS = ("zn-pid", "grid-pid", "p-ilc", "q-ilc", "wilc-paper", "wilc-ga", "ppo")


def _positive_float(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}") from None
    if not (v > 0 and np.isfinite(v)):
        raise argparse.ArgumentTypeError(f"expected a positive number, got {v}")
    return v


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="pneumatic-servo bench", description=__doc__.splitlines()[0])
    p.add_argument(
        "--methods",
        default=",".join(METHODS),
        help=f"comma-separated subset of {','.join(METHODS)} (default: all)",
    )
    p.add_argument("--seeds", type=_positive_int, default=1, help="seeds 0..n-1 (1)")
    p.add_argument("--trials", type=_positive_int, default=8, help="evaluation trials (8)")
    p.add_argument(
        "--ppo-steps",
        type=_positive_int,
        default=300_000,
        help="PPO training env steps per seed (300000)",
    )
    p.add_argument("--ppo-envs", type=_positive_int, default=8, help="PPO parallel envs (8)")
    p.add_argument("--ga-generations", type=_positive_int, default=5)
    p.add_argument("--ga-population", type=_positive_int, default=20)
    p.add_argument(
        "--target-mm",
        type=_positive_float,
        default=1.0,
        help="RMS target of the sample-efficiency headline [mm] (1.0)",
    )
    p.add_argument(
        "--duration",
        type=_positive_float,
        default=4.0,
        help="trial length [s] (4 = the pinned default task)",
    )
    p.add_argument("--level", type=_positive_int, default=8, help="W* levels of WILC (8)")
    p.add_argument("--out", type=Path, default=Path("results"), help="output folder (results/)")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    p.add_argument(
        "--backend",
        choices=("local", "ray"),
        default="local",
        help="where the (method, seed) units run: local (default) or ray",
    )
    p.add_argument(
        "--address",
        default=None,
        help="an existing Ray cluster (host:port or 'auto'); with --backend ray",
    )
    p.add_argument(
        "--workers",
        type=_positive_int,
        default=None,
        help="parallel units: local process pool size (default 1: in this "
        "process) or Ray CPUs of a local instance (default: all)",
    )
    return p


def parse(argv: list[str] | None) -> argparse.Namespace:
    """Parse and check everything before any work starts."""
    ap = parser()
    args = ap.parse_args(argv)
    methods = [m.strip() for m in args.methods.split(",") if m.strip()]
    unknown = [m for m in methods if m not in METHODS]
    if unknown or not methods:
        ap.error(f"unknown method(s) {unknown}; choose from {', '.join(METHODS)}")
    args.methods = methods
    if args.trials < 2:
        ap.error("--trials must be ≥ 2 (trial 1 of a learner is its first-trial controller)")
    if args.ga_population < 4:
        ap.error("--ga-population must be ≥ 4")
    try:
        args.out.mkdir(parents=True, exist_ok=True)
        probe = args.out / ".write-test"
        probe.write_text("ok")
        probe.unlink()
    except OSError as exc:
        ap.error(f"--out {str(args.out)!r} cannot be written: {exc}")
    if args.address is not None and args.backend != "ray":
        ap.error("--address needs --backend ray")
    if args.backend == "ray":
        try:
            import ray  # noqa: F401
        except ImportError:
            ap.error("--backend ray needs Ray: pip install torch==2.13.0 -e '.[distributed]'")
        if args.address is not None:
            from agents.executor import _check_address

            try:
                _check_address(args.address)
            except (ConnectionError, ValueError) as exc:
                ap.error(str(exc))
    if "ppo" in methods:
        try:
            import stable_baselines3  # noqa: F401
        except ImportError:
            ap.error("method 'ppo' needs the rl extra: pip install torch==2.13.0 -e '.[rl]'")
    return args


def _write_json(path: Path, data: dict[str, Any]) -> None:
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(data, indent=1, default=_jsonable))
    os.replace(tmp, path)


def _jsonable(o: Any) -> Any:
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    return str(o)


def _meta(args: argparse.Namespace, env_kwargs: dict[str, Any]) -> dict[str, Any]:
    import gymnasium
    import numba
    import pywt
    import scipy

    from pneumatic_gym import PlantParams, SensorParams

    versions = {
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "gymnasium": gymnasium.__version__,
        "numba": numba.__version__,
        "pywavelets": pywt.__version__,
    }
    try:
        import stable_baselines3
        import torch

        versions |= {"stable_baselines3": stable_baselines3.__version__, "torch": torch.__version__}
    except ImportError:
        pass
    try:
        commit = (
            subprocess.run(
                ["git", "rev-parse", "HEAD"],
                capture_output=True,
                text=True,
                cwd=Path(__file__).resolve().parent,
                timeout=10,
                check=False,
            ).stdout.strip()
            or None
        )
    except (OSError, subprocess.SubprocessError):
        commit = None
    return {
        "argv": sys.argv[1:],
        "settings": vars(args) | {"out": str(args.out)},
        "env_id": "PneumaticServo-v0",
        "env_kwargs": env_kwargs,
        "plant": asdict(PlantParams()),
        "sensor": asdict(SensorParams()),
        "versions": versions,
        "git_commit": commit,
        "machine": platform.platform(),
        "cpus": os.cpu_count(),
    }


def _trial_metrics(rec: Any) -> dict[str, float]:
    e = rec.y_ref[1:] - rec.y_true[0, 1:]
    dt = float(rec.t[1] - rec.t[0])
    return {"iae_m_s": float(np.sum(np.abs(e)) * dt), "max_abs_e_m": float(np.max(np.abs(e)))}


def evaluate(env: Any, agent: Any, trials: int, seed: int) -> tuple[Any, dict[str, Any]]:
    """Fresh evaluation trials (seed key distinct from every tuning run)."""
    from agents.base import run_trials, trial_seeds

    hist = run_trials(env, agent, trials, seed=trial_seeds(seed, trials, 1, 0xE7A1), keep="all")
    rms = hist.rms_true[:, 0]
    best = int(np.argmin(rms))
    out = {
        "rms_per_trial_m": rms.tolist(),
        "final_rms_m": float(rms[-1]),
        **_trial_metrics(hist.records[-1]),
        "eval_steps": hist.env_steps,
        "best_trial": best + 1,
    }
    return hist.records[best], out


def run_method(
    method: str,
    seed: int,
    args: argparse.Namespace,
    env_kwargs: dict[str, Any],
    cache: dict[str, Any],
) -> tuple[dict[str, Any], Any]:
    """Tune (budget counted) and evaluate one method for one seed."""
    import gymnasium as gym

    import pneumatic_gym  # noqa: F401
    from agents.fuzzy_pd import PAPER_CHROMOSOME, FuzzyPD
    from agents.ga import tune_fuzzy_pd_ga
    from agents.ilc import PILCAgent, QILCAgent, tune_ilc
    from agents.pid import PID, grid_search_pid, ziegler_nichols
    from agents.wilc import FuzzyFeedback, WILCAgent, fuzzy_for_plant

    env = gym.make("PneumaticServo-v0", **env_kwargs)
    n = env.unwrapped.n_steps
    t0 = time.perf_counter()
    if "zn" not in cache:
        cache["zn"] = ziegler_nichols(
            {k: v for k, v in env_kwargs.items() if k != "duration"}, seed=seed
        )
    zn = cache["zn"]
    dt = env.unwrapped.dt
    zn_pid = PID(zn.kp, zn.ki, zn.kd, dt=dt)
    tuning, info = zn.env_steps, {}
    if method == "zn-pid":
        agent = zn.agent()
        info = {"kp": zn.kp, "ki": zn.ki, "kd": zn.kd, "K_u": zn.K_u, "T_u": zn.T_u}
    elif method == "grid-pid":
        g = grid_search_pid(env_kwargs, seed=seed)
        agent, tuning = g.agent(), g.env_steps
        info = {"kp": g.kp, "ki": g.ki, "kd": g.kd}
    elif method in ("p-ilc", "q-ilc"):
        fz = fuzzy_for_plant(zn, dt=dt)

        def loop(b: int) -> FuzzyFeedback:
            return FuzzyFeedback(
                FuzzyPD(np.tile(PAPER_CHROMOSOME, (b, 1)), e_max=fz.e_max, de_max=fz.de_max)
            )

        r = tune_ilc(method[0], loop, env_kwargs, trials=args.trials, seed=seed, first_trial=zn_pid)
        b = r["best"]
        cls = PILCAgent if method == "p-ilc" else QILCAgent
        kw = {"cutoff": b["cutoff"], "dt": dt} if method == "q-ilc" else {}
        agent = cls(
            FuzzyFeedback(fz),
            gamma=b["gamma"],
            lead=int(b["lead"]),
            first_trial=PID(zn.kp, zn.ki, zn.kd, dt=dt),
            **kw,
        )
        tuning += r["env_steps"]
        info = {"hyperparameters": b, "grid_points": len(r["table"])}
    elif method == "wilc-paper":
        agent = WILCAgent.from_env(env, zn=zn, level=args.level)
        info = dict(agent.describe())
    elif method == "wilc-ga":
        ga = tune_fuzzy_pd_ga(
            env_kwargs=env_kwargs,
            generations=args.ga_generations,
            population=args.ga_population,
            k_trials=args.trials,
            level=args.level,
            seed=seed,
            zn=zn,
            progress=not args.no_progress,
        )
        fz = FuzzyPD(ga.chromosome, e_max=ga.e_max, de_max=ga.de_max)
        agent = WILCAgent(fz, first_trial=PID(zn.kp, zn.ki, zn.kd, dt=dt), level=args.level)
        tuning += ga.env_steps
        info = dict(agent.describe()) | {"ga_fitness_m": ga.fitness, "ga_history": ga.history}
    elif method == "ppo":
        from agents.rl import train_ppo

        tb = str(args.out / "tensorboard")
        res = train_ppo(
            env_kwargs,
            total_steps=args.ppo_steps,
            n_envs=args.ppo_envs,
            seed=seed,
            tensorboard_log=tb,
            progress=not args.no_progress,
        )
        agent, tuning = res.agent, res.env_steps
        res.agent.save(args.out / f"ppo_seed{seed}")
        info = {
            "curve": res.curve,
            "hyperparameters": res.hyperparameters,
            "train_wall_s": res.wall_time,
            "train_steps_per_s": res.env_steps / res.wall_time,
        }
    else:  # pragma: no cover - parse() rejects it
        raise ValueError(method)
    rec, out = evaluate(env, agent, args.trials, seed)
    learns = method not in ("zn-pid", "grid-pid", "ppo")
    out |= {
        "method": method,
        "seed": seed,
        "trials": args.trials,
        "tuning_steps": tuning,
        "total_steps": tuning + out["eval_steps"],
        "wall_s": time.perf_counter() - t0,
        "learns_between_trials": learns,
        "n_steps_per_trial": n,
        "info": info,
    }
    return out, rec


_ZN_CACHE: dict[tuple[int, str], Any] = {}


def bench_unit(unit: tuple[str, int, argparse.Namespace, dict[str, Any]]) -> tuple[Any, Any]:
    """One work unit: (method, seed, args, env_kwargs) -> (result row, best trial record).

    The ZN tuning of a seed is cached per process (it is deterministic, so every worker that
    recomputes it gets the same numbers)."""
    method, seed, args, env_kwargs = unit
    key = (seed, json.dumps(env_kwargs, sort_keys=True, default=str))
    cache: dict[str, Any] = {}
    if key in _ZN_CACHE:
        cache["zn"] = _ZN_CACHE[key]
    out = run_method(method, seed, args, env_kwargs, cache)
    _ZN_CACHE[key] = cache["zn"]
    return out


def steps_to_target(row: dict[str, Any], target: float) -> dict[str, int | None]:
    """Env steps to first reach RMS ≤ target, without and with the tuning budget."""
    n = row["n_steps_per_trial"]
    if row["method"] == "ppo":
        hits = [s for s, r in row["info"]["curve"] if r <= target]
        return {
            "without_tuning": hits[0] if hits else None,
            "with_tuning": hits[0] if hits else None,
        }
    rms = np.asarray(row["rms_per_trial_m"])
    k = int(np.argmax(rms <= target)) + 1 if np.any(rms <= target) else None
    if k is None:
        return {"without_tuning": None, "with_tuning": None}
    if not row["learns_between_trials"]:
        k = 1
    return {"without_tuning": k * n, "with_tuning": k * n + row["tuning_steps"]}


def summarize(rows: list[dict[str, Any]], target: float) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for m in METHODS:
        rs = [r for r in rows if r["method"] == m]
        if not rs:
            continue

        def stat(key: str, rs: list[dict[str, Any]] = rs) -> list[float]:
            v = np.array([r[key] for r in rs], dtype=float)
            return [float(v.mean()), float(v.std())]

        reach = [steps_to_target(r, target) for r in rs]
        out[m] = {
            "seeds": len(rs),
            "final_rms_m": stat("final_rms_m"),
            "iae_m_s": stat("iae_m_s"),
            "max_abs_e_m": stat("max_abs_e_m"),
            "total_steps": stat("total_steps"),
            "eval_steps": stat("eval_steps"),
            "wall_s": stat("wall_s"),
            "rms_curve_mean_m": np.mean([r["rms_per_trial_m"] for r in rs], 0).tolist(),
            "steps_to_target": reach,
        }
    if "ppo" in out and "wilc-ga" in out:
        w, p = out["wilc-ga"], out["ppo"]
        out["headline"] = {
            "wilc_ga_final_rms_m": w["final_rms_m"][0],
            "ppo_final_rms_m": p["final_rms_m"][0],
            "wilc_eval_steps": w["eval_steps"][0],
            "ppo_train_steps": p["total_steps"][0],
            "ppo_steps_over_wilc_trial_steps": p["total_steps"][0] / w["eval_steps"][0],
            "ppo_steps_over_wilc_total_steps": p["total_steps"][0] / w["total_steps"][0],
            "wilc_beats_ppo": w["final_rms_m"][0] < p["final_rms_m"][0],
        }
    return out


def _median(values: list[int | None]) -> int | None:
    """Median over seeds; a seed that never reached the target counts as infinitely many."""
    v = sorted(np.inf if x is None else x for x in values)
    m = float(np.median(v))
    return None if not np.isfinite(m) else int(m)


def table(summary: dict[str, Any], target: float) -> str:
    lines = [
        f"| method | final RMS [mm] | IAE [mm s] | max abs e [mm] | env steps total "
        f"(incl. tuning) | steps to RMS ≤ {target * 1e3:g} mm, median of seeds "
        "(w/o / with tuning) | wall [s] |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for m, s in summary.items():
        if m == "headline":
            continue
        reach = {
            k: _median([r[k] for r in s["steps_to_target"]])
            for k in ("without_tuning", "with_tuning")
        }

        def fmt(v: int | None) -> str:
            return f"{v:,}" if v is not None else "not reached"

        lines.append(
            f"| {m} | {1e3 * s['final_rms_m'][0]:.3f} ± {1e3 * s['final_rms_m'][1]:.3f} "
            f"| {1e3 * s['iae_m_s'][0]:.3f} | {1e3 * s['max_abs_e_m'][0]:.2f} "
            f"| {s['total_steps'][0]:,.0f} | {fmt(reach['without_tuning'])} / "
            f"{fmt(reach['with_tuning'])} | {s['wall_s'][0]:.1f} |"
        )
    return "\n".join(lines)


def plots(rows: list[dict[str, Any]], records: dict[str, Any], out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.5, 4))
    for m in METHODS:
        rs = [r for r in rows if r["method"] == m]
        if rs:
            curve = np.mean([r["rms_per_trial_m"] for r in rs], axis=0)
            ax.semilogy(np.arange(1, len(curve) + 1), 1e3 * curve, "o-", ms=3, label=m)
    ax.set(xlabel="evaluation trial", ylabel="RMS error [mm]", title="RMS vs trial")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "rms_vs_trial.png", dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6.5, 4))
    for m in METHODS:
        for j, r in enumerate(r for r in rows if r["method"] == m):
            n = r["n_steps_per_trial"]
            if m == "ppo":
                s, v = zip(*r["info"]["curve"], strict=True)
                xs, ys = np.maximum(np.array(s), 1), np.array(v)
            else:
                ys = np.asarray(r["rms_per_trial_m"])
                xs = r["tuning_steps"] + n * np.arange(1, len(ys) + 1)
            ax.loglog(
                xs,
                1e3 * ys,
                "o-" if m != "ppo" else "-",
                ms=3,
                color=f"C{METHODS.index(m)}",
                label=m if j == 0 else None,
            )
    ax.set(
        xlabel="env steps (incl. tuning; PPO: training)",
        ylabel="RMS error [mm]",
        title="RMS vs env steps",
    )
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "rms_vs_steps.png", dpi=110)
    plt.close(fig)

    for m, rec in records.items():
        fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 4.5), sharex=True)
        a1.plot(rec.t, 1e3 * rec.y_ref, "k--", lw=1, label="y_d")
        a1.plot(rec.t, 1e3 * rec.y_true[0], lw=1, label="x_p")
        a1.plot(
            rec.t,
            1e3 * (rec.y_ref - rec.y_true[0]) + 1e3 * rec.y_ref.min(),
            "r",
            lw=0.6,
            label="error (offset)",
        )
        a1.set(ylabel="position [mm]", title=f"{m}: best evaluation trial")
        a1.legend(fontsize=7)
        a2.plot(rec.t[:-1], rec.u[0], lw=0.8, label="u")
        for key, v in rec.efforts.items():
            a2.plot(rec.t[:-1], v[0], lw=0.8, label=key)
        a2.set(xlabel="time [s]", ylabel="command [-]")
        a2.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(out / f"tracking_{m}.png", dpi=100)
        plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    args = parse(argv)
    env_kwargs: dict[str, Any] = {} if args.duration == 4.0 else {"duration": args.duration}
    target = args.target_mm * 1e-3
    results: dict[str, Any] = {"meta": _meta(args, env_kwargs), "runs": [], "complete": False}
    path = args.out / "results.json"
    records: dict[str, Any] = {}
    best_rms: dict[str, float] = {}
    from agents.executor import UnitFailed, make_executor

    units = [(m, seed, args, env_kwargs) for seed in range(args.seeds) for m in args.methods]
    order = {(m, seed): i for i, (m, seed, _, _) in enumerate(units)}
    executor = make_executor(args.backend, address=args.address, workers=args.workers)
    try:
        for _, (row, rec) in executor.imap(bench_unit, units):
            results["runs"].append(row)
            results["runs"].sort(key=lambda r: order[(r["method"], r["seed"])])
            m = row["method"]
            rms_best = min(row["rms_per_trial_m"])
            if rms_best < best_rms.get(m, np.inf):
                best_rms[m], records[m] = rms_best, rec
            results["summary"] = summarize(results["runs"], target)
            _write_json(path, results)
            print(
                f"[seed {row['seed']}] {m}: final RMS {1e3 * row['final_rms_m']:.3f} mm, "
                f"{row['total_steps']:,} env steps, {row['wall_s']:.1f} s",
                flush=True,
            )
        results["complete"] = True
    except KeyboardInterrupt:
        print("interrupted: keeping the finished runs", file=sys.stderr)
    except UnitFailed as exc:
        m, seed = units[exc.index][:2]
        results["failed"] = {"method": m, "seed": seed, "error": str(exc)}
        print(f"method {m!r}, seed {seed} failed after a retry: {exc}", file=sys.stderr)
    finally:
        executor.close()
    results["summary"] = summarize(results["runs"], target)
    _write_json(path, results)
    md = table(results["summary"], target)
    (args.out / "results.md").write_text(md + "\n")
    if results["runs"]:
        plots(results["runs"], records, args.out)
    print()
    print(md)
    if "headline" in results["summary"]:
        h = results["summary"]["headline"]
        print(
            f"\nheadline: WILC (GA) after {args.trials} trials {1e3 * h['wilc_ga_final_rms_m']:.3f}"
            f" mm vs PPO after {h['ppo_train_steps']:,.0f} training steps "
            f"{1e3 * h['ppo_final_rms_m']:.3f} mm ({h['ppo_steps_over_wilc_trial_steps']:.0f}× "
            f"WILC's trial steps, {h['ppo_steps_over_wilc_total_steps']:.2f}× its total)"
        )
    print(f"wrote {args.out}")
    return 0 if results["complete"] else 130


if __name__ == "__main__":
    sys.exit(main())
