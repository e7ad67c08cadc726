"""``pneumatic-servo diagnose``: one row on one task, where its error sits."""

from __future__ import annotations

import argparse

from agents.bench.diagnose import diagnose_method
from agents.bench.plots import diagnosis_plot
from agents.cli.common import Stem, differs_from_file
from agents.core.io import write_json
from agents.core.settings import describe
from pneumatic_gym import tasks as suite

__all__ = ["diagnose_cmd", "diagnose_refusal"]


def _stem(args: argparse.Namespace) -> Stem:
    return Stem(args.out, f"diagnosis_{args.task}_{args.method}")


def diagnose_refusal(args: argparse.Namespace) -> str | None:
    """Why this diagnosis would overwrite a stored one made with other settings, or None.

    Args:
        args: the parsed options, with ``config`` set (the row's configuration).

    Returns:
        The message, or None.
    """
    request = {
        "method": args.method,
        "task": args.task,
        "trials": args.trials,
        "pooled": min(args.pooled, args.trials),
        "replicas": args.replicas,
        "seed": args.seed,
        "config": describe(args.config),
    }
    return differs_from_file(_stem(args).with_suffix(".json"), request)


def diagnose_cmd(args: argparse.Namespace) -> int:
    """``pneumatic-servo diagnose``: one method on one task, where its error sits.

    Writes ``diagnosis_<task>_<method>.json`` and ``.png`` into ``args.out`` (created) and
    prints the split of the error.

    Args:
        args: the parsed options: ``method`` (a row name), ``task`` (a task of the suite),
            ``trials``, ``pooled`` (capped at ``trials``), ``replicas`` (≥ 2), ``seed``,
            ``out`` (a folder) and ``config`` (the row's configuration; absent or None: its
            defaults); see :func:`agents.bench.diagnose.diagnose_method`.

    Returns:
        The exit code, 0.
    """
    task = suite.get(args.task)
    res = diagnose_method(
        args.method,
        task,
        trials=args.trials,
        replicas=args.replicas,
        seed=args.seed,
        pooled=min(args.pooled, args.trials),
        config=getattr(args, "config", None),
    )
    args.out.mkdir(parents=True, exist_ok=True)
    stem = _stem(args)
    write_json(stem.with_suffix(".json"), res, indent=None)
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
