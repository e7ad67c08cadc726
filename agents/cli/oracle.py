"""``pneumatic-servo oracle``: the model-access oracle feedforward of one task and loop."""

from __future__ import annotations

import argparse

import numpy as np

from agents import methods
from agents.analysis.oracle import oracle_feedforward, replay
from agents.cli.common import Stem
from agents.controllers.configs import ZNConfig
from agents.controllers.fuzzy_pd import PAPER_CHROMOSOME, fuzzy_loop
from agents.core.evaluate import evaluate
from agents.core.io import write_json
from agents.core.registry import Context
from pneumatic_gym import tasks as suite

__all__ = ["ORACLE_LOOPS", "loop_of", "oracle_cmd", "start_matches"]

#: the oracle's own names of registered loops (any registered loop's name works too); ``ga`` is
#: the fuzzy PD with wilc-ga's GA-tuned rules, tuned here with the same seed
ORACLE_LOOPS = {"paper": "fuzzy-pd", "force": "force-pd", "ga": None}


def loop_of(name: str) -> str | None:
    """The registered loop an oracle ``--loop`` name stands for (None: the GA-rules loop).

    Args:
        name: ``paper``, ``force``, ``ga`` or a registered loop's name.

    Returns:
        The registered loop's name, or None for ``ga``.
    """
    if name in ORACLE_LOOPS:
        return ORACLE_LOOPS[name]
    return methods.get_loop(name).name


def start_matches(start: str, loop: str) -> bool:
    """Whether the row ``start`` learns on the oracle's ``--loop`` (its profile can start it).

    Args:
        start: a row name.
        loop: the oracle's ``--loop`` name.

    Returns:
        True when the row runs on that loop.
    """
    target = loop_of(loop)
    if target is None:
        return start == "wilc-ga"
    row = methods.get(start)
    return row.loop is not None and row.loop.name == target and row.learns


def oracle_cmd(args: argparse.Namespace) -> int:
    """``pneumatic-servo oracle``: the oracle feedforward of one task and feedback loop.

    Writes ``oracle_<task>_<loop>.json`` (the result and its env steps) and ``.npy`` (the
    feedforward) into ``args.out`` (created) and prints a summary.

    Args:
        args: the parsed options: ``task`` (a task of the suite), ``loop`` (an oracle loop name,
            :func:`loop_of`), ``spacing`` (samples per knot), ``iterations``, ``tol``
            (relative improvement to stop), ``delta`` (the finite-difference step, in the
            loop's units), ``trials`` (replayed with the task's noise), ``draws`` (None: the
            noise-free search; K: the noise-aware search over K noise draws), ``resample`` (new
            draws every iteration), ``start`` (a row whose
            learned profile starts the search, or None) with ``start_trials``, ``seed`` and
            ``out`` (a folder).

    Returns:
        The exit code, 0.
    """
    task = suite.get(args.task)
    cfg = task.tune_on
    target = loop_of(args.loop)
    actuator = None
    chromosome = None
    if target is None:  # the GA-tuned rules of wilc-ga, tuned with the same seed
        zn = methods.zn_for(cfg, ZNConfig(), args.seed)
        built = methods.get("wilc-ga").build(cfg, seed=args.seed)
        chromosome = np.asarray(built.info["chromosome"], dtype=float).reshape(6)
        steps = built.tuning_steps
        loop = fuzzy_loop(zn, chromosome, cfg.dt)
    else:
        spec = methods.get_loop(target)
        ctx = Context(cfg, args.seed)
        built_loop = spec.build(ctx, spec.config_cls())
        # the loop's tuning steps are counted by its rig (a loop reports env_steps=None then)
        steps = built_loop.env_steps if built_loop.env_steps is not None else ctx.rig.env_steps
        loop, actuator = built_loop.feedback, built_loop.actuator
        if target == "fuzzy-pd":
            chromosome = PAPER_CHROMOSOME
    start = None
    if args.start is not None:  # a learner's profile after its trials: the oracle's start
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
        draws=args.draws or 0,
        draw_seed=args.seed,
        resample=bool(getattr(args, "resample", False)),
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
        "draws": args.draws or 0,
        "resample": bool(getattr(args, "resample", False)),
        "start": args.start,
        "start_trials": args.start_trials if args.start else None,
        "basis": int(res.coefficients.size),
        # the search's RMS: noise-free, or pooled over its draws (then under "search_rms_m")
        ("search_rms_m" if args.draws else "noise_free_rms_m"): res.rms_m,
        "replayed_rms_m": replayed,
        "replayed_mean_rms_m": float(np.mean(replayed)),
        "history": res.history,
        "stopped": res.stopped,
        "search_env_steps": res.env_steps,
        "loop_tuning_steps": steps,
        "wall_s": res.wall_s,
    }
    args.out.mkdir(parents=True, exist_ok=True)
    suffix = f"_draws{args.draws}" if args.draws else ""
    suffix += "_resampled" if getattr(args, "resample", False) else ""
    stem = Stem(args.out, f"oracle_{task.name}_{args.loop}{suffix}")
    write_json(stem.with_suffix(".json"), out)
    np.save(stem.with_suffix(".npy"), res.u_ff)
    print(
        f"oracle of {task.name}, {args.loop} loop: "
        + (f"over its {args.draws} draws" if args.draws else "noise-free")
        + f" {1e3 * res.rms_m:.4f} mm, with the "
        f"task's noise replayed {1e3 * out['replayed_mean_rms_m']:.4f} mm (mean of "
        f"{args.trials} trials); {len(res.history) - 1} iterations ({res.stopped}), "
        f"{res.env_steps:,} env steps, {res.wall_s:.0f} s"
    )
    print(f"wrote {stem.with_suffix('.json')} and {stem.with_suffix('.npy')}")
    return 0
