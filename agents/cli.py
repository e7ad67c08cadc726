"""The ``pneumatic-servo`` command line.

* ``pneumatic-servo bench [...]``: every method tuned and evaluated on each selected task
  (``pneumatic-servo bench --help`` lists every option of every method, with units and defaults).
* ``pneumatic-servo tasks``: the task suite (name, family, split, purpose, protocol).
* ``pneumatic-servo report RUN_FOLDER``: rewrite a run folder's ``results.md`` and plots from
  its ``results.json`` and saved trials (no env steps).
* ``pneumatic-servo demo``: a few trials of the env under a fixed PID, per-trial RMS.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NamedTuple

from agents import methods
from agents.configs import MethodConfig
from agents.settings import SettingError, add_options, collect
from pneumatic_gym import tasks as suite
from pneumatic_gym.config import TrialConfig
from pneumatic_gym.references import REFERENCES
from pneumatic_gym.tasks import Task

__all__ = ["BenchRequest", "bench_parser", "main", "parse_bench"]

_BENCH_EPILOG = """\
Method options apply to every selected method that has them (--alpha sets wilc-paper and wilc-ga
when both are selected); --<method>.<option> sets one method only (e.g. --wilc-ga.alpha 0.5) and
wins over the shared form. An option that applies to no selected method is an error. Tuning
budgets (ILC grid trials, GA fitness trials) are options of their own and do not follow --trials.

examples:
  pneumatic-servo bench                                     # every method, small budget
  pneumatic-servo bench --methods wilc-paper,q-ilc --alpha 0.6 --level 7 --trials 30
  pneumatic-servo bench --ppo-steps 4000000 --seeds 2 --out results/full
  pneumatic-servo bench --task all --trials 30 --seeds 3 --methods zn-pid,q-ilc,wilc-ga
"""


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {value}")
    return value


def _positive_float(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}") from None
    if not (v > 0 and v < float("inf")):
        raise argparse.ArgumentTypeError(f"expected a positive number, got {v}")
    return v


def _method_groups() -> dict[str, type[MethodConfig]]:
    return {name: methods.get(name).config_cls for name in methods.names()}


#: the trial-configuration fields the bench exposes as options (the others are structured:
#: plant, sensor, disturbance, randomization)
_TASK_FIELDS = ("reference", "duration", "dt", "substeps", "init_error_std", "error_scale")


def bench_parser() -> argparse.ArgumentParser:
    """The parser of ``pneumatic-servo bench``."""
    p = argparse.ArgumentParser(
        prog="pneumatic-servo bench",
        usage="pneumatic-servo bench [options]   (pneumatic-servo bench --help lists them)",
        description="Every method tuned with its stated budget, then evaluated on fresh trials "
        "of the same task. Writes results.json, results.md and plots into --out.",
        epilog=_BENCH_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    run = p.add_argument_group("run")
    run.add_argument(
        "--methods",
        default=",".join(methods.default_names()),
        help=f"comma-separated subset of {','.join(methods.names())} (default: all but "
        f"{', '.join(sorted(set(methods.names()) - set(methods.default_names())))})",
    )
    run.add_argument("--seeds", type=_positive_int, default=1, help="seeds 0..n-1 (default 1)")
    run.add_argument(
        "--trials", type=_positive_int, default=8, help="evaluation trials, ≥ 2 (default 8)"
    )
    run.add_argument(
        "--target-mm",
        type=_positive_float,
        default=1.0,
        help="RMS target of the steps-to-target columns [mm] (default 1.0)",
    )
    run.add_argument(
        "--out",
        type=Path,
        default=Path("results"),
        help="parent folder of the run folders (default results): each run writes into a new "
        "folder OUT/NAME and never into an existing one",
    )
    run.add_argument(
        "--name",
        default=None,
        help="the run folder's name (default: the start time, YYYYMMDD-HHMMSS)",
    )
    run.add_argument(
        "--resume",
        type=Path,
        default=None,
        metavar="RUN_FOLDER",
        help="continue the interrupted run in RUN_FOLDER (give the same options as the first "
        "time: a run whose stored settings or commit differ is refused, naming what differs)",
    )
    run.add_argument("--no-progress", action="store_true", help="no progress bars")
    run.add_argument(
        "--backend",
        choices=("local", "ray"),
        default="local",
        help="where the (method, seed) units run: local (default) or ray",
    )
    run.add_argument(
        "--address", default=None, help="an existing Ray cluster (host:port or 'auto')"
    )
    run.add_argument(
        "--workers",
        type=_positive_int,
        default=None,
        help="parallel units: local process pool size (default 1: in this process) or Ray "
        "CPUs of a local instance (default: all)",
    )
    task = p.add_argument_group(
        "tasks (default: the default task; the options below change every selected task)"
    )
    task.add_argument(
        "--task",
        default="default",
        help="a task of the suite (pneumatic-servo tasks lists them), a comma-separated list, "
        "or all / dev / test (default: default)",
    )
    by_name = {f.name: f for f in dataclasses.fields(TrialConfig)}
    for name in _TASK_FIELDS:
        f = by_name[name]
        unit = f" [{f.metadata['unit']}]" if f.metadata.get("unit") else ""
        kw: dict[str, Any] = {"type": type(f.default)}
        if name == "reference":
            kw = {"choices": sorted(REFERENCES)}
        task.add_argument(
            f"--{name.replace('_', '-')}",
            dest=f"task:{name}",
            metavar=name.upper() if name != "reference" else None,
            default=argparse.SUPPRESS,
            help=f"{f.metadata['help']}{unit} (default {f.default:g})"
            if not isinstance(f.default, str)
            else f"{f.metadata['help']} (default {f.default})",
            **kw,
        )
    add_options(
        p.add_argument_group(
            "methods (each option names the methods it applies to; --<method>.<option> for one)"
        ),
        _method_groups(),
    )
    return p


def _check_writable(out: Path) -> str | None:
    """Why ``out`` cannot be written, or None; creates nothing."""
    probe = out.resolve()
    while not probe.exists():
        probe = probe.parent
    if not probe.is_dir():
        return f"{probe} is not a folder"
    if not os.access(probe, os.W_OK | os.X_OK):
        return f"{probe} is not writable"
    return None


class BenchRequest(NamedTuple):
    """A parsed and checked ``pneumatic-servo bench`` command."""

    settings: Any  # agents.bench.BenchSettings
    tasks: dict[str, Task]
    configs: dict[str, MethodConfig]
    resume: bool


def select_tasks(spec: str, changes: dict[str, Any]) -> dict[str, Task]:
    """The tasks ``--task`` names (``all``, ``dev``, ``test`` or names, comma-separated) with
    ``changes`` (trial-configuration fields) applied to both their configurations."""
    picked: list[str] = []
    for part in (p.strip() for p in spec.split(",")):
        if not part:
            continue
        if part == "all":
            picked += suite.names()
        elif part in ("dev", "test"):
            picked += suite.names(part)
        else:
            picked.append(suite.get(part).name)
    if not picked:
        raise ValueError("name at least one task")
    if "reference" in changes and "reference_kwargs" not in changes:
        changes = {**changes, "reference_kwargs": None}  # a new reference: its own defaults
    out: dict[str, Task] = {}
    for name in dict.fromkeys(picked):
        t = suite.get(name)
        if changes:
            changed = ", ".join(f"{k}={v}" for k, v in changes.items() if v is not None)
            t = dataclasses.replace(
                t,
                purpose=f"{t.purpose} (changed: {changed})",
                config=t.config.replace(**changes),
                tune_config=None if t.tune_config is None else t.tune_config.replace(**changes),
            )
        out[name] = t
    return out


def parse_bench(argv: Sequence[str] | None) -> BenchRequest:
    """Parse and check everything before any work starts (nothing is created). Every error
    exits through argparse with a message naming the option."""
    from agents.bench import BenchSettings

    ap = bench_parser()
    ns = ap.parse_args(argv)
    names = [m.strip() for m in ns.methods.split(",") if m.strip()]
    unknown = [m for m in names if m not in methods.names()]
    if unknown or not names:
        known = ", ".join(methods.names())
        ap.error(f"--methods: unknown method(s) {unknown}; choose from {known}")
    if ns.trials < 2:
        ap.error("--trials must be ≥ 2 (trial 1 of a learner is its first-trial controller)")
    task_kw = {k.split(":", 1)[1]: v for k, v in vars(ns).items() if k.startswith("task:")}
    try:
        tasks = select_tasks(ns.task, task_kw)
    except ValueError as exc:
        ap.error(f"--task: {exc}")
    try:
        configs = collect(ns, _method_groups(), names)
    except SettingError as exc:
        ap.error(str(exc))
    for m in names:
        recipe = methods.get(m)
        runs_on = [n for n, t in tasks.items() if recipe.applies(t.config)]
        if not runs_on:
            ap.error(f"method {m} applies to none of the selected tasks ({', '.join(tasks)})")
        for tname in runs_on:
            t = tasks[tname]
            for cfg in {id(c): c for c in (t.config, t.tune_on)}.values():
                try:
                    recipe.check(cfg, configs[m])
                except ValueError as exc:
                    ap.error(f"method {m} on task {tname}: {exc}")
    if ns.resume is not None:
        if ns.name is not None:
            ap.error("--resume continues an existing run folder: leave --name out")
        run_dir = ns.resume
        if not (run_dir / "results.json").is_file():
            ap.error(f"--resume {str(run_dir)!r}: no results.json there (not a run folder)")
        why = _check_writable(run_dir)
    else:
        why = _check_writable(ns.out)
        if ns.name is not None:
            if not ns.name.strip() or Path(ns.name).name != ns.name:
                ap.error(f"--name must be a plain folder name, got {ns.name!r}")
            run_dir = ns.out / ns.name
            if run_dir.exists() and any(run_dir.iterdir()):
                ap.error(
                    f"--name: the run folder {str(run_dir)!r} exists and is not empty; choose "
                    f"another name, or continue it with --resume {run_dir}"
                )
        else:
            run_dir = _fresh_run_dir(ns.out)
    if why is not None:
        where = "--resume" if ns.resume is not None else "--out"
        ap.error(f"{where} {str(run_dir)!r} cannot be written: {why}")
    if ns.address is not None and ns.backend != "ray":
        ap.error("--address needs --backend ray")
    if ns.backend == "ray":
        try:
            import ray  # noqa: F401
        except ImportError:
            ap.error("--backend ray needs Ray: pip install torch==2.13.0 -e '.[distributed]'")
        if ns.address is not None:
            from agents.executor import check_address

            try:
                check_address(ns.address)
            except (ConnectionError, ValueError) as exc:
                ap.error(str(exc))
    settings = BenchSettings(
        methods=tuple(names),
        seeds=ns.seeds,
        trials=ns.trials,
        target_mm=ns.target_mm,
        out=str(run_dir),
        progress=not ns.no_progress,
        backend=ns.backend,
        address=ns.address,
        workers=ns.workers,
    )
    if ns.resume is not None:
        import json

        from agents.bench import resume_mismatches

        try:
            stored = json.loads((run_dir / "results.json").read_text())
        except (OSError, ValueError) as exc:
            ap.error(f"--resume: {run_dir / 'results.json'} cannot be read: {exc}")
        diff = resume_mismatches(stored, settings, tasks, configs)
        if diff:
            ap.error(
                f"--resume {str(run_dir)!r}: the stored run differs from these settings: "
                + "; ".join(diff)
            )
    return BenchRequest(settings, tasks, configs, ns.resume is not None)


def _fresh_run_dir(parent: Path) -> Path:
    """``parent``/YYYYMMDD-HHMMSS, with -2, -3, ... if that is taken (not created here)."""
    stamp = time.strftime("%Y%m%d-%H%M%S")
    cand, k = parent / stamp, 2
    while cand.exists():
        cand, k = parent / f"{stamp}-{k}", k + 1
    return cand


def bench(argv: Sequence[str] | None = None) -> int:
    """``pneumatic-servo bench``: exit 0 when every unit finished, 130 otherwise."""
    from agents.bench import report, run_benchmark

    settings, tasks, configs, resume = parse_bench(argv)
    try:
        res = run_benchmark(settings, tasks, configs, argv=argv, resume=resume)
    except KeyboardInterrupt:  # outside the units (e.g. while plotting): results.json is saved
        print(f"interrupted; the run folder is {settings.out}", file=sys.stderr)
        return 130
    print()
    print(report(res))
    print(f"\nwrote {settings.out}")
    if res.get("interrupted"):
        return 130
    return 0 if res["complete"] else 1


def demo(trials: int, seed: int) -> int:
    """Run ``trials`` episodes of PneumaticServo-v0 under a fixed PID; print per-trial RMS."""
    import gymnasium as gym
    import numpy as np

    import pneumatic_gym  # noqa: F401
    from agents.pid import PID

    env = gym.make("PneumaticServo-v0")
    u = env.unwrapped
    # gains from a small grid on the default plant (kp 30..240, ki 0..1000, kd 0..3)
    pid = PID(kp=30.0, ki=1000.0, kd=3.0, dt=u.dt)
    print(
        f"PneumaticServo-v0: {u.n_steps} steps of {u.dt * 1e3:g} ms per trial, "
        f"PID kp=30 /m, ki=1000 /(m s), kd=3 s/m"
    )
    print(f"{'trial':>5}  {'rms_true [mm]':>13}  {'rms_meas [mm]':>13}  {'wall [s]':>8}")
    for k in range(trials):
        _, info = env.reset(seed=seed + k)
        pid.reset(1)
        t0 = time.perf_counter()
        while True:
            e = np.array([info["y_ref"] - info["y_meas"]])
            _obs, _, terminated, truncated, info = env.step(pid(e).astype(np.float32))
            if terminated or truncated:
                break
        print(
            f"{k + 1:>5}  {info['rms_true'] * 1e3:>13.4f}  {info['rms_meas'] * 1e3:>13.4f}  "
            f"{time.perf_counter() - t0:>8.2f}"
        )
    env.close()
    return 0


def diagnose_cmd(args: argparse.Namespace) -> int:
    """``pneumatic-servo diagnose``: one method on one task, where its error sits."""
    import json

    from agents.diagnostics import diagnose_method
    from agents.plots import diagnosis_plot

    task = suite.get(args.task)
    res = diagnose_method(
        args.method,
        task,
        trials=args.trials,
        replicas=args.replicas,
        seed=args.seed,
        pooled=min(args.pooled, args.trials),
    )
    args.out.mkdir(parents=True, exist_ok=True)
    stem = _Stem(args.out, f"diagnosis_{args.task}_{args.method}")
    tmp = stem.with_suffix(".tmp")
    tmp.write_text(json.dumps(res))
    os.replace(tmp, stem.with_suffix(".json"))
    diagnosis_plot(res, stem.with_suffix(".png"))
    d = res["diagnosis"]
    mm = 1e3
    print(
        f"{args.method} on {args.task}: RMS per trial [mm] "
        + " ".join(f"{mm * v:.3f}" for v in res["rms_per_trial_m"])
    )
    print(
        f"last {res['pooled']} trials: RMS {mm * d['rms_m']:.3f} mm = repeatable "
        f"{mm * d['repeatable_rms_m']:.3f} (+) non-repeatable {mm * d['nonrepeatable_rms_m']:.3f}"
        f" mm; trial-to-trial {mm * (d['trial_to_trial_rms_m'] or 0.0):.3f} mm; replica spread "
        f"{mm * d['replica_spread_rms_m']:.3f} mm ({res['replicas']} replicas)"
    )
    print(
        "repeatable energy by band: "
        + ", ".join(f"{k} {100 * v:.1f} %" for k, v in d["bands"].items())
    )
    print(
        "repeatable energy by time: "
        + ", ".join(f"{k} {100 * v:.1f} %" for k, v in d["windows"].items())
    )
    print(f"command: RMS {d['u_rms']:.3f}, above 50 Hz {d['u_rms_above_high']:.3f}")
    print(f"wrote {stem.with_suffix('.json')} and {stem.with_suffix('.png')}")
    return 0


#: the oracle's feedback loops and the learners that run on each (the possible --start)
ORACLE_LOOPS = {
    "paper": ("p-ilc", "q-ilc", "noilc", "wilc-paper"),
    "ga": ("wilc-ga",),
    "force": ("q-ilc-force", "wilc-force"),
}


class _Stem:
    """An output file name without its extension; ``with_suffix`` appends, unlike
    ``Path.with_suffix``, which would cut a task name such as ``freq-0.25hz`` at its dot."""

    def __init__(self, folder: Path, name: str) -> None:
        self.folder, self.name = folder, name

    def with_suffix(self, suffix: str) -> Path:
        return self.folder / f"{self.name}{suffix}"


def oracle_cmd(args: argparse.Namespace) -> int:
    """``pneumatic-servo oracle``: the oracle feedforward of one task and feedback loop."""
    import json

    import numpy as np

    from agents.configs import ZNConfig
    from agents.fuzzy_pd import PAPER_CHROMOSOME
    from agents.oracle import oracle_feedforward, replay
    from agents.wilc import fuzzy_loop

    task = suite.get(args.task)
    if args.start is not None and args.start not in ORACLE_LOOPS[args.loop]:
        raise SystemExit(
            f"--start {args.start} runs on another loop than --loop {args.loop} (that loop's "
            f"learners: {', '.join(ORACLE_LOOPS[args.loop])})"
        )
    cfg = task.tune_on
    zn = methods.zn_for(cfg, ZNConfig(), args.seed)
    steps = zn.env_steps
    actuator = None
    chromosome = None
    if args.loop == "force":
        from agents.configs import ForceLoopConfig

        _, steps, loop, actuator, _, _ = methods._force_parts(cfg, ForceLoopConfig(), args.seed)
    else:
        if args.loop == "paper":
            chromosome = PAPER_CHROMOSOME
        else:  # the GA-tuned rules of wilc-ga, tuned with the same seed
            built = methods.get("wilc-ga").build(cfg, seed=args.seed)
            chromosome = np.asarray(built.info["chromosome"], dtype=float).reshape(6)
            steps = built.tuning_steps
        loop = fuzzy_loop(zn, chromosome, cfg.dt)
    start = None
    if args.start is not None:  # a learner's profile after its trials: the oracle's start
        from agents.bench import evaluate

        built = methods.get(args.start).build(cfg, seed=args.seed)
        _, row = evaluate(task.config, built.agent, args.start_trials, args.seed)
        # the profile the last trial ran with (u_l is already the next trial's, updated)
        start = np.asarray(built.agent.efforts()["u_l"], dtype=float)[0]
        steps += built.tuning_steps + row["eval_steps"]
        print(
            f"start: {args.start}'s learned profile after {args.start_trials} trials "
            f"(trial {args.start_trials}: {1e3 * row['final_rms_m']:.3f} mm)"
        )
    res = oracle_feedforward(
        task.config,
        loop,
        spacing=args.spacing,
        delta=args.delta,
        max_iter=args.iterations,
        tol=args.tol,
        start=start,
        progress=print,
        actuator=actuator,
    )
    replayed = replay(task.config, loop, res.u_ff, args.trials, args.seed, actuator=actuator)
    out = {
        "task": task.name,
        "loop": args.loop,
        "chromosome": None if chromosome is None else [float(x) for x in chromosome],
        "seed": args.seed,
        "spacing": args.spacing,
        "delta": args.delta,
        "tol": args.tol,
        "start": args.start,
        "start_trials": args.start_trials if args.start else None,
        "basis": int(res.coefficients.size),
        "noise_free_rms_m": res.rms_m,
        "replayed_rms_m": replayed,
        "replayed_mean_rms_m": float(np.mean(replayed)),
        "history": res.history,
        "stopped": res.stopped,
        "search_env_steps": res.env_steps,
        "loop_tuning_steps": steps,
        "wall_s": res.wall_s,
    }
    args.out.mkdir(parents=True, exist_ok=True)
    stem = _Stem(args.out, f"oracle_{task.name}_{args.loop}")
    tmp = stem.with_suffix(".tmp")
    tmp.write_text(json.dumps(out, indent=1))
    os.replace(tmp, stem.with_suffix(".json"))
    np.save(stem.with_suffix(".npy"), res.u_ff)
    print(
        f"oracle of {task.name}, {args.loop} loop: noise-free {1e3 * res.rms_m:.4f} mm, with the "
        f"task's noise replayed {1e3 * out['replayed_mean_rms_m']:.4f} mm (mean of "
        f"{args.trials} trials); {len(res.history) - 1} iterations ({res.stopped}), "
        f"{res.env_steps:,} env steps, {res.wall_s:.0f} s"
    )
    print(f"wrote {stem.with_suffix('.json')} and {stem.with_suffix('.npy')}")
    return 0


def list_tasks() -> int:
    """``pneumatic-servo tasks``: the suite, one line per task, then the split rule."""
    print(f"{'task':<18} {'family':<15} {'split':<5} {'steps':>5}  purpose; protocol")
    for name, t in suite.TASKS.items():
        rep = "" if t.repeatable else " [non-repeatable]"
        print(
            f"{name:<18} {t.family:<15} {t.split:<5} {t.config.n_steps:>5}  {t.purpose}{rep}; "
            f"{t.protocol}"
        )
    n_dev, n_test = len(suite.names("dev")), len(suite.names("test"))
    print(
        f"\n{len(suite.TASKS)} tasks: {n_dev} dev, {n_test} test. Split rule (fixed before any "
        "method ran on a test task): within each family, in this order, dev and test alternate, "
        "starting with dev. Design choices use dev tasks only."
    )
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="pneumatic-servo",
        description="Commands: bench (every method on the selected tasks; see pneumatic-servo "
        "bench --help), tasks (the task suite), report (rewrite a run's results.md and "
        "plots) and demo (the env under a fixed PID).",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    p_demo = sub.add_parser("demo", help="a few trials of the env under a PID, per-trial RMS")
    p_demo.add_argument("--trials", type=_positive_int, default=3, help="number of trials (3)")
    p_demo.add_argument("--seed", type=int, default=0, help="seed of the first trial (0)")
    sub.add_parser(
        "bench",
        add_help=False,
        help="every method tuned and evaluated on one task (see: pneumatic-servo bench --help)",
    )
    sub.add_parser("tasks", help="the task suite: name, family, split, purpose, protocol")
    p_diag = sub.add_parser(
        "diagnose",
        help="one method on one task: repeatable / non-repeatable error, bands, time windows",
    )
    p_diag.add_argument("--method", required=True, choices=methods.names())
    p_diag.add_argument("--task", default="default", help="a task of the suite (default)")
    p_diag.add_argument("--trials", type=_positive_int, default=8, help="evaluation trials (8)")
    p_diag.add_argument(
        "--pooled", type=_positive_int, default=5, help="last trials pooled for the split (5)"
    )
    p_diag.add_argument(
        "--replicas", type=_positive_int, default=8, help="replicas of the final state (8)"
    )
    p_diag.add_argument("--seed", type=int, default=0, help="tuning and evaluation seed (0)")
    p_diag.add_argument(
        "--out", type=Path, default=Path("results"), help="output folder (default results)"
    )
    p_or = sub.add_parser(
        "oracle", help="the model-access oracle feedforward of one task and feedback loop"
    )
    p_or.add_argument("--task", default="default", help="a task of the suite (default)")
    p_or.add_argument(
        "--loop",
        choices=tuple(ORACLE_LOOPS),
        default="paper",
        help="the fuzzy PD with the paper's rules (wilc-paper, p-/q-ILC, noilc), wilc-ga's "
        "GA-tuned rules (tuned here with --seed) or the force loop (force-pd, q-ilc-force, "
        "wilc-force; the feedforward is then a force [N], and --delta is in newtons)",
    )
    p_or.add_argument("--spacing", type=_positive_int, default=5, help="samples per knot (5)")
    p_or.add_argument("--iterations", type=_positive_int, default=30, help="at most (30)")
    p_or.add_argument(
        "--tol", type=_positive_float, default=0.01, help="relative improvement to stop (0.01)"
    )
    p_or.add_argument("--trials", type=_positive_int, default=8, help="replayed trials (8)")
    p_or.add_argument(
        "--delta", type=_positive_float, default=0.01, help="finite-difference step (0.01)"
    )
    p_or.add_argument(
        "--start",
        choices=tuple(m for ms in ORACLE_LOOPS.values() for m in ms),
        default=None,
        help="start from the profile this learner ran its last of --start-trials trials with (its "
        "loop must be --loop's); default: zero",
    )
    p_or.add_argument(
        "--start-trials", type=_positive_int, default=30, help="trials of --start (30)"
    )
    p_or.add_argument("--seed", type=int, default=0, help="ZN / GA and evaluation seed (0)")
    p_or.add_argument("--out", type=Path, default=Path("results"), help="output folder")
    p_rep = sub.add_parser("report", help="rewrite a run folder's results.md and plots")
    p_rep.add_argument("run_folder", type=Path, help="a folder written by pneumatic-servo bench")
    args, rest = parser.parse_known_args(argv)
    if args.command == "bench":
        return bench(rest)
    if args.command == "report" and not rest:
        import json

        from agents.bench import write_report

        path = args.run_folder / "results.json"
        if not path.is_file():
            p_rep.error(f"{str(args.run_folder)!r} has no results.json (not a run folder)")
        write_report(json.loads(path.read_text()), args.run_folder)
        print(f"wrote {args.run_folder / 'results.md'} and its plots")
        return 0
    if rest:
        parser.error(f"unrecognized arguments: {' '.join(rest)}")
    if args.command == "demo":
        return demo(args.trials, args.seed)
    if args.command == "tasks":
        return list_tasks()
    if args.command == "oracle":
        if args.task not in suite.TASKS:
            p_or.error(f"--task: unknown task {args.task!r}; known: {', '.join(suite.TASKS)}")
        from agents.oracle import check_task

        try:
            check_task(suite.get(args.task).config)
        except ValueError as exc:
            p_or.error(f"--task {args.task}: {exc}")
        if args.start is not None and (args.start == "wilc-ga") != (args.loop == "ga"):
            p_or.error(f"--start {args.start} learns on another loop than --loop {args.loop}")
        return oracle_cmd(args)
    if args.command == "diagnose":
        if args.task not in suite.TASKS:
            p_diag.error(f"--task: unknown task {args.task!r}; known: {', '.join(suite.TASKS)}")
        if args.replicas < 2:
            p_diag.error("--replicas must be ≥ 2")
        return diagnose_cmd(args)
    return 2  # pragma: no cover - argparse rejects unknown commands


if __name__ == "__main__":
    sys.exit(main())
