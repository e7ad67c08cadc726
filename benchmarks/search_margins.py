"""Could selecting on the measured RMS have changed a PPO search's decisions? Its margins.

    python -m benchmarks.search_margins benchmarks/figures/ppo_search/search.json [...]

A search that ran on the true RMS is replayed on its own records: every decision it made is a
comparison of RMS values (TPE's split of the trials into good and bad ones ranks them; Optuna's
median pruner compares the best value a trial has reported so far, over all its reports, with
the median of the completed trials' values at the same step, and prunes when it is worse; the
second rung takes the best settings of the first and picks the lowest mean over its seeds).
The measured RMS of a trial differs from its true RMS by at most the RMS of that trial's sensor
noise (the triangle inequality: | ‖e + n‖ − ‖e‖ | ≤ ‖n‖ over the same samples), so no comparison
whose margin exceeds twice that bound can come out otherwise on the measured RMS, and a search
whose every margin does would have proposed, pruned and chosen the same settings.

The bound taken is :data:`NOISE_BOUND`: the default sensor's 10 µm noise, with 5 % for the
sample RMS of a 4000-sample trial (its spread is 1.1 %: 5 % is ≈ 4.5 standard deviations, a
bound in probability). Every margin is conservative: a pruning decision is checked against every
value and every midpoint of two values the completed trials reported at the same step (any
median of any subset of them), not only the median the pruner saw. A tie is a margin of 0: on
the true RMS it does not prune, on the measured one it may.
"""

from __future__ import annotations

import argparse
import itertools
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["NOISE_BOUND", "main", "margins"]

#: the most a trial's measured RMS differs from its true RMS on the default task [m]: the
#: sensor's 10 µm noise RMS, +5 % for a trial's sample RMS
NOISE_BOUND = 10.5e-6


def _min_gap(values: list[float]) -> float:
    v = np.sort(np.asarray(values, float))
    return float(np.min(np.diff(v))) if v.size > 1 else float("inf")


def margins(search: dict[str, Any], warmup: int | None = None) -> dict[str, Any]:
    """The decision margins of one search (``search.json`` of ``benchmarks.ppo_search``).

    Args:
        search: the search's record.
        warmup: the pruner's warm-up in env steps (reports before it never prune); None:
            a quarter of the first rung's steps (the search's setting), read from ``argv``.

    Returns:
        ``ranking_m`` (the smallest gap between two trials' values, the completed ones' final
        and the pruned ones' last), ``pruning_m`` (the smallest distance of a trial's best value
        so far, at a step after the warm-up, from any value or midpoint of two values other
        completed trials reported at that step), ``rung_m`` (between the last setting taken
        into the second rung and the next one), ``choice_m`` (between the second rung's best
        mean and the next), each [m]
        (inf where there is no such comparison); ``smallest_m`` the least of them and
        ``unchanged`` whether it exceeds 2 × :data:`NOISE_BOUND`.
    """
    argv = search.get("argv", [])
    if warmup is None:
        steps = int(argv[argv.index("--steps") + 1]) if "--steps" in argv else 0
        warmup = steps // 4
    trials = search["trials"]
    last = [t["value_m"] if t["state"] == "COMPLETE" else t["curve"][-1][1] for t in trials]
    out: dict[str, Any] = {"ranking_m": _min_gap(last)}
    completed: dict[int, dict[int, float]] = {}  # step -> {trial: value}, completed trials
    for t in trials:
        if t["state"] == "COMPLETE":
            for step, value in t["curve"]:
                completed.setdefault(int(step), {})[t["number"]] = float(value)
    prune = float("inf")
    for t in trials:
        best = float("inf")
        for step, value in t["curve"]:
            best = min(best, float(value))  # the pruner's best so far, every report counted
            if step < warmup:
                continue
            others = [w for m, w in completed.get(int(step), {}).items() if m != t["number"]]
            refs = others + [(a + b) / 2 for a, b in itertools.combinations(others, 2)]
            if refs:
                prune = min(prune, min(abs(best - r) for r in refs))
    out["pruning_m"] = prune
    rung = choice = float("inf")
    if "refine" in search:
        done = sorted((t for t in trials if t["state"] == "COMPLETE"), key=lambda t: t["value_m"])
        distinct: list[tuple[dict[str, Any], float]] = []
        for t in done:
            if all(t["params"] != p for p, _ in distinct):
                distinct.append((t["params"], t["value_m"]))
        k = len(search["refine"]["table"])
        if len(distinct) > k:
            rung = distinct[k][1] - distinct[k - 1][1]
        means = sorted(r["mean_final_rms_m"] for r in search["refine"]["table"])
        if len(means) > 1:
            choice = means[1] - means[0]
    out["rung_m"], out["choice_m"] = rung, choice
    out["smallest_m"] = min(out["ranking_m"], prune, rung, choice)
    out["unchanged"] = out["smallest_m"] > 2 * NOISE_BOUND
    return out


def main(argv: list[str] | None = None) -> int:
    """The command line (see the module docstring).

    Args:
        argv: the arguments (default: ``sys.argv[1:]``).

    Returns:
        0 when every search's decisions stand on the measured RMS, 1 otherwise.
    """
    ap = argparse.ArgumentParser(prog="python -m benchmarks.search_margins", description=__doc__)
    ap.add_argument("search", type=Path, nargs="+", help="search.json files")
    args = ap.parse_args(argv)
    ok = True
    for path in args.search:
        try:
            m = margins(json.loads(path.read_text()))
        except (OSError, ValueError, KeyError) as exc:
            ap.error(f"{path}: {exc}")
        print(
            f"{path}: smallest margin {1e6 * m['smallest_m']:.1f} µm (ranking "
            f"{1e6 * m['ranking_m']:.1f}, pruning {1e6 * m['pruning_m']:.1f}, second rung "
            f"{1e6 * m['rung_m']:.1f}, choice {1e6 * m['choice_m']:.1f}) against "
            f"{2e6 * NOISE_BOUND:.1f} µm: "
            + ("no decision can change" if m["unchanged"] else "a decision may change")
        )
        ok &= m["unchanged"]
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
