"""The ``pneumatic-servo`` command line (``agents.cli:main``), one module per command.

* ``pneumatic-servo bench [...]``: every row tuned and evaluated on each selected task
  (``pneumatic-servo bench --help`` lists every option of every method, with units and defaults).
* ``pneumatic-servo methods``: the registered methods, loops and aliases with their summaries.
* ``pneumatic-servo tasks``: the task suite (name, family, split, purpose, protocol).
* ``pneumatic-servo report RUN_FOLDER``: rewrite a run folder's ``results.md`` and plots from
  its ``results.json`` and saved trials (no env steps).
* ``pneumatic-servo diagnose`` and ``pneumatic-servo oracle``: one row's error analysis, and
  the model-access oracle of a loop.
* ``pneumatic-servo demo``: a few trials of the env under a fixed PID, per-trial RMS.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from agents import methods
from agents.analysis.oracle import check_task
from agents.bench.report import write_report
from agents.bench.results import read_results
from agents.cli.bench import bench
from agents.cli.common import positive_float, positive_int, row_configs, setting_groups
from agents.cli.demo import demo
from agents.cli.diagnose import diagnose_cmd, diagnose_refusal
from agents.cli.listing import list_methods
from agents.cli.oracle import loop_of, oracle_cmd, oracle_configs, oracle_refusal, start_matches
from agents.cli.tasks import list_tasks
from agents.core.registry import load_plugins
from agents.core.settings import add_options
from pneumatic_gym import tasks as suite

__all__ = ["main"]


def _row_name(text: str) -> str:
    """An argparse type: a row name the registry resolves (else a did-you-mean error)."""
    try:
        methods.get(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return text


def _loop_name(text: str) -> str:
    """An argparse type: an oracle loop name (``paper``, ``force``, ``ga`` or a registered
    loop)."""
    try:
        loop_of(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return text


def main(argv: Sequence[str] | None = None) -> int:
    """The ``pneumatic-servo`` console script.

    Args:
        argv: the arguments (default: ``sys.argv[1:]``).

    Returns:
        The exit code (0: done; 1: a unit failed; 2: bad arguments; 130: interrupted).
    """
    load_plugins()  # plugins' rows and tasks, for every command
    # the rows oracle and diagnose name, so their scoped options (--ROW.field) are declared
    pre = argparse.ArgumentParser(add_help=False, exit_on_error=False)
    pre.add_argument("--start", default=None)
    pre.add_argument("--method", default=None)
    try:
        named, _ = pre.parse_known_args(argv)
    except argparse.ArgumentError:  # e.g. --start without a value: the main parser says so
        named = argparse.Namespace(start=None, method=None)
    extra = []
    for name in (named.start, named.method):
        try:
            if name is not None:
                methods.get(name)
                extra.append(name)
        except ValueError:
            pass  # the main parser reports the unknown name
    parser = argparse.ArgumentParser(
        prog="pneumatic-servo",
        description="Commands: bench (every method on the selected tasks; see pneumatic-servo "
        "bench --help), methods (the registered methods and loops), tasks (the task suite), "
        "report (rewrite a run's results.md and plots), diagnose, oracle and demo (the env "
        "under a fixed PID).",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    p_demo = sub.add_parser("demo", help="a few trials of the env under a PID, per-trial RMS")
    p_demo.add_argument("--trials", type=positive_int, default=3, help="number of trials (3)")
    p_demo.add_argument("--seed", type=int, default=0, help="seed of the first trial (0)")
    sub.add_parser(
        "bench",
        add_help=False,
        help="every method tuned and evaluated on one task (see: pneumatic-servo bench --help)",
    )
    sub.add_parser("methods", help="the registered methods, loops and aliases, one line each")
    p_tasks = sub.add_parser("tasks", help="the task suite: name, family, split, purpose, protocol")
    p_tasks.add_argument(
        "--task-file",
        type=Path,
        action="append",
        default=[],
        help="also list the tasks of this JSON or TOML file (repeatable)",
    )
    p_diag = sub.add_parser(
        "diagnose",
        help="one method on one task: repeatable / non-repeatable error, bands, time windows",
    )
    p_diag.add_argument(
        "--method", required=True, type=_row_name, help="a row (pneumatic-servo methods)"
    )
    p_diag.add_argument("--task", default="default", help="a task of the suite (default)")
    p_diag.add_argument("--trials", type=positive_int, default=8, help="evaluation trials (8)")
    p_diag.add_argument(
        "--pooled", type=positive_int, default=5, help="last trials pooled for the split (5)"
    )
    p_diag.add_argument(
        "--replicas", type=positive_int, default=8, help="replicas of the final state (8)"
    )
    p_diag.add_argument("--seed", type=int, default=0, help="tuning and evaluation seed (0)")
    p_diag.add_argument(
        "--out", type=Path, default=Path("results"), help="output folder (default results)"
    )
    add_options(
        p_diag.add_argument_group("the row's settings (as in pneumatic-servo bench)"),
        setting_groups(extra),
    )
    p_or = sub.add_parser(
        "oracle", help="the model-access oracle feedforward of one task and feedback loop"
    )
    p_or.add_argument("--task", default="default", help="a task of the suite (default)")
    p_or.add_argument(
        "--loop",
        type=_loop_name,
        default="paper",
        help="paper: the fuzzy PD with the paper's rules (fuzzy-pd: wilc-paper, p-/q-ILC, "
        "noilc); ga: wilc-ga's GA-tuned rules (tuned here with --seed); force: the force loop "
        "(force-pd: q-ilc-force, wilc-force, wilc-tf; the feedforward is then a force [N], and "
        "--delta is in newtons); or any registered loop's name",
    )
    p_or.add_argument("--spacing", type=positive_int, default=5, help="samples per knot (5)")
    p_or.add_argument("--iterations", type=positive_int, default=30, help="at most (30)")
    p_or.add_argument(
        "--tol", type=positive_float, default=0.01, help="relative improvement to stop (0.01)"
    )
    p_or.add_argument("--trials", type=positive_int, default=8, help="replayed trials (8)")
    p_or.add_argument(
        "--draws",
        type=positive_int,
        default=None,
        help="noise-aware: minimize the error pooled over this many fixed draws of the task's "
        "noise (default: the noise-free search)",
    )
    p_or.add_argument(
        "--resample",
        action="store_true",
        help="with --draws: every iteration takes new draws, so the search cannot fit one "
        "draw's noise (default: the same draws throughout)",
    )
    p_or.add_argument(
        "--delta", type=positive_float, default=0.01, help="finite-difference step (0.01)"
    )
    p_or.add_argument(
        "--start",
        type=_row_name,
        default=None,
        help="start from the profile this learner ran its last of --start-trials trials with (its "
        "loop must be --loop's); default: zero",
    )
    p_or.add_argument(
        "--start-trials", type=positive_int, default=30, help="trials of --start (30)"
    )
    p_or.add_argument("--seed", type=int, default=0, help="ZN / GA and evaluation seed (0)")
    p_or.add_argument("--out", type=Path, default=Path("results"), help="output folder")
    add_options(
        p_or.add_argument_group(
            "the loop's and --start's settings (as in pneumatic-servo bench; the shared form "
            "sets both)"
        ),
        setting_groups(extra, skip=("oracle",)),
    )
    p_rep = sub.add_parser("report", help="rewrite a run folder's results.md and plots")
    p_rep.add_argument("run_folder", type=Path, help="a folder written by pneumatic-servo bench")
    args, rest = parser.parse_known_args(argv)
    if args.command == "bench":
        return bench(rest)
    if args.command == "report" and not rest:
        try:
            results = read_results(args.run_folder)
            write_report(results, args.run_folder)
        except ValueError as exc:
            p_rep.error(str(exc))
        print(f"wrote {args.run_folder / 'results.md'} and its plots")
        return 0
    if rest:
        parser.error(f"unrecognized arguments: {' '.join(rest)}")
    if args.command == "demo":
        return demo(args.trials, args.seed)
    if args.command == "methods":
        return list_methods()
    if args.command == "tasks":
        for path in args.task_file:
            try:
                suite.register_tasks_from(path)
            except (OSError, ValueError) as exc:
                p_tasks.error(f"--task-file: {exc}")
        return list_tasks()
    if args.command == "oracle":
        if args.task not in suite.TASKS:
            p_or.error(f"--task: {_unknown_task(args.task)}")

        try:
            check_task(suite.get(args.task).config)
        except ValueError as exc:
            p_or.error(f"--task {args.task}: {exc}")
        if args.resample and not args.draws:
            p_or.error("--resample needs --draws K (the noise-free search has no draws)")
        if args.start is not None and not start_matches(args.start, args.loop):
            p_or.error(f"--start {args.start} learns on another loop than --loop {args.loop}")
        try:
            args.loop_config, args.start_config = oracle_configs(args, args.loop, args.start)
            if args.start is not None:
                methods.get(args.start).check(suite.get(args.task).tune_on, args.start_config)
        except ValueError as exc:
            p_or.error(str(exc))
        refusal = oracle_refusal(args)
        if refusal is not None:
            p_or.error(f"--out: {refusal}")
        return oracle_cmd(args)
    if args.command == "diagnose":
        if args.task not in suite.TASKS:
            p_diag.error(f"--task: {_unknown_task(args.task)}")
        if args.replicas < 2:
            p_diag.error("--replicas must be ≥ 2")
        try:
            args.config = row_configs(args, [args.method])[args.method]
            methods.get(args.method).check(suite.get(args.task).tune_on, args.config)
        except ValueError as exc:
            p_diag.error(str(exc))
        refusal = diagnose_refusal(args)
        if refusal is not None:
            p_diag.error(f"--out: {refusal}")
        return diagnose_cmd(args)
    return 2  # pragma: no cover - argparse rejects unknown commands


def _unknown_task(name: str) -> str:
    try:
        suite.get(name)
    except ValueError as exc:
        return str(exc)
    return f"unknown task {name!r}"  # pragma: no cover


if __name__ == "__main__":
    sys.exit(main())
