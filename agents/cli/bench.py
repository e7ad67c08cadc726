"""``pneumatic-servo bench``: its parser, the checks made before any work, and the run."""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NamedTuple

from agents import methods
from agents.bench.executor import check_address
from agents.bench.report import report
from agents.bench.results import load_record, read_results, resume_mismatches
from agents.bench.runner import BenchSettings, run_benchmark
from agents.cli.common import (
    check_writable,
    non_negative_int,
    positive_float,
    positive_int,
    row_configs,
    setting_groups,
)
from agents.core.settings import MethodConfig, SettingError, add_options
from pneumatic_gym import tasks as suite
from pneumatic_gym.config import TrialConfig
from pneumatic_gym.params import LimitParams
from pneumatic_gym.references import REFERENCES
from pneumatic_gym.tasks import Task

__all__ = ["BenchRequest", "bench", "bench_parser", "parse_bench", "select_tasks"]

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


def expand_methods(spec: str, loop: str | None) -> list[str]:
    """The row names ``--methods`` and ``--loop`` select.

    Args:
        spec: comma-separated row names.
        loop: with ``--loop L``, each method that takes a loop and is named without one runs
            on L (``q-ilc`` becomes ``q-ilc@L``); None keeps every name as given.

    Returns:
        The row names, in order.

    Raises:
        ValueError: an unknown name (with the nearest one), a ``--loop`` that applies to none of
            the named methods, or a duplicate.
    """
    names = [m.strip() for m in spec.split(",") if m.strip()]
    if not names:
        raise ValueError("--methods: name at least one method")
    rows = []
    expanded = False
    for n in names:
        row = methods.get(n)  # ValueError with a did-you-mean
        if loop is not None:
            methods.get_loop(loop)
            if n in methods.method_names() and methods.get_method(n).takes_loop:
                n = f"{n}@{loop}"
                methods.get(n)
                expanded = True
            elif row.method is not None and row.loop is not None:
                raise ValueError(
                    f"--loop {loop}: {n} names its loop already ({row.canonical}); name the "
                    f"method ({row.method.name}) to run it on {loop}"
                )
        rows.append(n)
    if loop is not None and not expanded:
        raise ValueError(f"--loop {loop}: none of the methods named takes a loop")
    canonical = [methods.get(r).canonical for r in rows]
    dup = sorted({c for c in canonical if canonical.count(c) > 1})
    if dup:
        raise ValueError(f"--methods: {', '.join(dup)} named twice (under two names)")
    return rows


#: the trial-configuration fields the bench exposes as options (the others are structured:
#: plant, sensor, disturbance, randomization)
_TASK_FIELDS = ("reference", "duration", "dt", "substeps", "init_error_std", "error_scale")


#: the limits ``--limits`` sets, with their units
_LIMIT_UNITS = {
    "max_pressure": "Pa abs",
    "max_speed": "m/s",
    "max_impact_energy": "J",
    "max_tracking_error": "m",
}


def parse_limits(spec: str) -> dict[str, Any]:
    """The ``--limits`` value as :class:`~pneumatic_gym.params.LimitParams` fields.

    Args:
        spec: comma-separated ``LIMIT=VALUE`` (a number, or ``none``).

    Returns:
        The fields given, checked by building the :class:`LimitParams` they make.

    Raises:
        ValueError: an unknown name, a malformed or out-of-range value (naming it).
    """
    out: dict[str, Any] = {}
    for part in (p.strip() for p in spec.split(",")):
        if not part:
            continue
        name, eq, value = part.partition("=")
        name, value = name.strip(), value.strip().lower()
        if not eq:
            raise ValueError(f"{part!r} is not LIMIT=VALUE")
        if name == "terminate_on_violation":
            raise ValueError(
                "terminate_on_violation is not a benchmark setting: every benchmark trial runs "
                "to its end, so that every row is measured over the same samples"
            )
        if name in _LIMIT_UNITS:
            try:
                out[name] = None if value == "none" else float(value)
            except ValueError:
                raise ValueError(f"{name} must be a number or none, got {value!r}") from None
        else:
            raise ValueError(f"unknown limit {name!r} (known: {', '.join(_LIMIT_UNITS)})")
    if not out:
        raise ValueError("name at least one LIMIT=VALUE")
    LimitParams(**out)  # raises naming a bad value
    return out


def bench_parser(rows: Sequence[str] = ()) -> argparse.ArgumentParser:
    """The parser of ``pneumatic-servo bench``.

    Args:
        rows: rows beyond the named ones whose scoped options (``--ROW.option``) it accepts.

    Returns:
        The parser.
    """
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
        help="comma-separated rows: a loop, a method on its default loop, METHOD@LOOP or an "
        "alias (pneumatic-servo methods lists them; default: "
        f"{','.join(methods.default_names())})",
    )
    run.add_argument(
        "--loop",
        default=None,
        help="run every method named in --methods that takes a loop on this loop instead of "
        f"its default ({', '.join(methods.loop_names())})",
    )
    run.add_argument(
        "--seeds", type=positive_int, default=1, help="how many seeds, from --seed-start (1)"
    )
    run.add_argument(
        "--seed-start",
        type=non_negative_int,
        default=0,
        help="the first seed (default 0): --seed-start 5 --seeds 3 runs seeds 5, 6, 7, which "
        "a run with --seeds 5 has not seen",
    )
    run.add_argument(
        "--trials", type=positive_int, default=8, help="evaluation trials, ≥ 2 (default 8)"
    )
    run.add_argument(
        "--target-mm",
        type=positive_float,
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
        type=positive_int,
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
    task.add_argument(
        "--task-file",
        type=Path,
        action="append",
        default=[],
        metavar="FILE",
        help="register the tasks of this JSON or TOML file (name, purpose, split, config; "
        "see docs/extending.md) so --task can name them (repeatable)",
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
    task.add_argument(
        "--limits",
        default=None,
        metavar="LIMIT=VALUE,...",
        help="the env's constraint limits on every task, the others at their defaults (e.g. "
        "max_tracking_error=0.005,max_speed=0.5; none switches one off): "
        + ", ".join(f"{n} [{u}]" for n, u in _LIMIT_UNITS.items()),
    )
    add_options(
        p.add_argument_group(
            "methods (each option names the methods it applies to; --<method>.<option> for one)"
        ),
        setting_groups(rows),
    )
    return p


class BenchRequest(NamedTuple):
    """A parsed and checked ``pneumatic-servo bench`` command.

    Attributes:
        settings: how the run goes (:class:`~agents.bench.runner.BenchSettings`; ``out`` is
            the run folder itself).
        tasks: the selected tasks by name, the task options applied.
        configs: each selected row's validated configuration, by row name.
        resume: True to continue the run folder ``settings.out`` (``--resume``).
    """

    settings: Any  # agents.bench.BenchSettings
    tasks: dict[str, Task]
    configs: dict[str, MethodConfig]
    resume: bool


def select_tasks(spec: str, changes: dict[str, Any]) -> dict[str, Task]:
    """The tasks ``--task`` names (``all``, ``dev``, ``test`` or names, comma-separated) with
    ``changes`` (trial-configuration fields) applied to both their configurations.

    Args:
        spec: the ``--task`` value: task names and the groups ``all``, ``dev``, ``test``,
            comma-separated (duplicates kept once, in order).
        changes: trial-configuration fields to set on every selected task's run-on and tuning
            configurations (a new ``reference`` without ``reference_kwargs`` gets its own
            defaults); the purpose says what changed.

    Returns:
        The tasks by name.

    Raises:
        ValueError: an unknown task (with the nearest name), none named, or a change the
            configuration rejects.
    """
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
    exits through argparse with a message naming the option.

    Args:
        argv: the arguments after ``bench`` (None: ``sys.argv[1:]``).

    Returns:
        The :class:`BenchRequest`; without ``--resume`` and ``--name`` its run folder is a new
        ``OUT/YYYYMMDD-HHMMSS``.

    Raises:
        SystemExit: bad arguments (argparse's exit, status 2), or ``--help``.
    """

    pre = argparse.ArgumentParser(add_help=False)
    pre.add_argument("--methods", default=",".join(methods.default_names()))
    pre.add_argument("--loop", default=None)
    pre.add_argument("--task-file", type=Path, action="append", default=[])
    first, _ = pre.parse_known_args(argv)
    try:
        names = expand_methods(first.methods, first.loop)
    except ValueError as exc:
        names = None
        why = str(exc)
    ap = bench_parser(names or ())
    ns = ap.parse_args(argv)
    if names is None:
        ap.error(why if why.startswith("--") else f"--methods: {why}")
    for path in ns.task_file:
        try:
            suite.register_tasks_from(path)
        except (OSError, ValueError) as exc:
            ap.error(f"--task-file: {exc}")
    if ns.trials < 2:
        ap.error("--trials must be ≥ 2 (trial 1 of a learner is its first-trial controller)")
    task_kw = {k.split(":", 1)[1]: v for k, v in vars(ns).items() if k.startswith("task:")}
    if ns.limits is not None:
        try:
            task_kw["limits"] = parse_limits(ns.limits)
        except ValueError as exc:
            ap.error(f"--limits: {exc}")
    try:
        tasks = select_tasks(ns.task, task_kw)
    except ValueError as exc:
        ap.error(f"--task: {exc}")
    try:
        configs = row_configs(ns, names)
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
        why = check_writable(run_dir)
    else:
        why = check_writable(ns.out)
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
            try:
                check_address(ns.address)
            except (ConnectionError, ValueError) as exc:
                ap.error(str(exc))
    settings = BenchSettings(
        methods=tuple(names),
        seeds=ns.seeds,
        seed_start=ns.seed_start,
        trials=ns.trials,
        target_mm=ns.target_mm,
        out=str(run_dir),
        progress=not ns.no_progress,
        backend=ns.backend,
        address=ns.address,
        workers=ns.workers,
    )
    if ns.resume is not None:
        try:
            stored = read_results(run_dir)
            for saved in sorted(run_dir.glob("trial_*.npz")):  # read now, not after the work
                load_record(saved)
        except ValueError as exc:
            ap.error(f"--resume: {exc}")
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
    """``pneumatic-servo bench``: parse and check the options, run, print the report.

    Args:
        argv: the arguments after ``bench`` (None: ``sys.argv[1:]``).

    Returns:
        The exit code: 0 when every unit finished, 1 when a unit failed, 130 when interrupted.

    Raises:
        SystemExit: bad arguments (argparse's exit, status 2), or ``--help``.
    """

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
