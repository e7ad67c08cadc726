"""``pneumatic-servo oracle``: the model-access oracle feedforward of one task and loop."""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from agents import methods
from agents.analysis.oracle import oracle_feedforward, replay
from agents.cli.common import Stem, differs_from_file, row_configs
from agents.controllers.fuzzy_pd import PAPER_CHROMOSOME, fuzzy_loop
from agents.core.evaluate import evaluate
from agents.core.io import write_json
from agents.core.registry import Context, config_part
from agents.core.settings import describe
from pneumatic_gym import tasks as suite

__all__ = [
    "ORACLE_LOOPS",
    "loop_of",
    "oracle_cmd",
    "oracle_configs",
    "oracle_refusal",
    "oracle_stem",
    "start_matches",
]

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


def oracle_configs(ns: argparse.Namespace, loop: str, start: str | None) -> tuple[Any, Any]:
    """The oracle loop's and its start row's configurations from the setting options in ``ns``.

    The shared form (``--observer-zeta 1.2``) sets the loop and the start row alike; the start
    must then run on the loop the oracle searches on, so its loop settings must be the loop's.

    Args:
        ns: the parsed command line (options declared over
            :func:`agents.cli.common.setting_groups`).
        loop: the oracle's ``--loop`` name (:func:`loop_of`).
        start: the ``--start`` row, or None.

    Returns:
        (the loop's configuration, for ``ga`` wilc-ga's; the start row's or None).

    Raises:
        ValueError: an option that applies to neither, a value one refuses, or a start whose
            loop settings differ from the loop's (naming the fields).
    """
    target = loop_of(loop)
    # the GA-rules loop is wilc-ga's: its settings (the ZN scan, the GA) are the loop's
    owner = "wilc-ga" if target is None else target
    rows = list(dict.fromkeys(r for r in (owner, start) if r is not None))
    configs = row_configs(ns, rows)
    loop_cfg = configs[owner]
    start_cfg = None if start is None else configs[start]
    if target is None:
        return loop_cfg, start_cfg
    if loop_cfg is not None and start_cfg is not None:
        mine = config_part(start_cfg, type(loop_cfg))
        theirs = describe(mine)
        diff = [k.replace("_", "-") for k, v in describe(loop_cfg).items() if theirs[k] != v]
        if diff:
            raise ValueError(
                f"--start {start} would run on {target} with other settings than the oracle's "
                f"loop ({', '.join(diff)}); set them with the shared form (--{diff[0]} …)"
            )
    return loop_cfg, start_cfg


def _request(args: argparse.Namespace) -> dict[str, Any]:
    """The stored fields that identify an oracle run (:func:`differs_from_file`)."""
    loop_cfg = getattr(args, "loop_config", None)
    start_cfg = getattr(args, "start_config", None)
    return {
        "task": args.task,
        "loop": args.loop,
        "seed": args.seed,
        "spacing": args.spacing,
        "iterations": args.iterations,
        "trials": args.trials,
        "delta": args.delta,
        "tol": args.tol,
        "draws": args.draws or 0,
        "resample": bool(getattr(args, "resample", False)),
        "start": args.start,
        "start_trials": args.start_trials if args.start else None,
        "loop_config": None if loop_cfg is None else describe(loop_cfg),
        "start_config": None if start_cfg is None else describe(start_cfg),
    }


def oracle_stem(args: argparse.Namespace) -> Stem:
    """The output files' stem of an oracle run (``oracle_<task>_<loop>[_draws<K>][_resampled]``).

    Args:
        args: the parsed options (``out``, ``task``, ``loop``, ``draws``, ``resample``).

    Returns:
        The stem in ``args.out``.
    """
    suffix = f"_draws{args.draws}" if args.draws else ""
    suffix += "_resampled" if getattr(args, "resample", False) else ""
    return Stem(args.out, f"oracle_{args.task}_{args.loop}{suffix}")


def oracle_refusal(args: argparse.Namespace) -> str | None:
    """Why this oracle run would overwrite a stored one made with other settings, or None.

    Args:
        args: the parsed options, with ``loop_config`` and ``start_config`` set.

    Returns:
        The message, or None.
    """
    return differs_from_file(oracle_stem(args).with_suffix(".json"), _request(args))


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
    loop_cfg = getattr(args, "loop_config", None)
    start_cfg = getattr(args, "start_config", None)
    actuator = None
    chromosome = None
    if target is None:  # the GA-tuned rules of wilc-ga, tuned with the same seed
        ga_cfg = methods.get("wilc-ga").config() if loop_cfg is None else loop_cfg
        zn = methods.zn_for(cfg, ga_cfg, args.seed)  # the scan its rules were tuned on
        built = methods.get("wilc-ga").build(cfg, ga_cfg, seed=args.seed)
        chromosome = np.asarray(built.info["chromosome"], dtype=float).reshape(6)
        steps = built.tuning_steps
        loop = fuzzy_loop(zn, chromosome, cfg.dt)
    else:
        spec = methods.get_loop(target)
        ctx = Context(cfg, args.seed)
        built_loop = spec.build(ctx, spec.config_cls() if loop_cfg is None else loop_cfg)
        # the loop's tuning steps are counted by its rig (a loop reports env_steps=None then)
        steps = built_loop.env_steps if built_loop.env_steps is not None else ctx.rig.env_steps
        loop, actuator = built_loop.feedback, built_loop.actuator
        if target == "fuzzy-pd":
            chromosome = PAPER_CHROMOSOME
    start = None
    if args.start is not None:  # a learner's profile after its trials: the oracle's start
        built = methods.get(args.start).build(cfg, start_cfg, seed=args.seed)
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
        **_request(args),
        "task": task.name,
        "chromosome": None if chromosome is None else [float(x) for x in chromosome],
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
    stem = oracle_stem(args)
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
