"""The facts of the design-time ledger (``python -m benchmarks.ledger`` writes docs/ledger.md).

Every method's entry: the rows it covers, each row's per-row budget on the default task, the
defaults that no sweep chose (and where they came from), and the design-time runs behind the
others. A run's env steps are a list of *figures*, each either

* **recorded**: a number read from a committed JSON file, named by ``source`` (``file``, a
  ``path`` into it, how its values are combined: ``agg``; ``commit`` for a record that a later
  commit replaced); ``tests/test_ledger.py`` reads every one back, or
* **computed**: the product of its ``factors`` (points × trials × samples per trial); a factor
  may cite a record of its own (``source``) or the trial lengths of suite tasks
  (``samples_of``), which the tests check too. ``at_least`` marks a lower bound (a count the
  records do not give, taken at its smallest).

A row's budget (:func:`budget`, :func:`ppo_budget`) is its ``tuning_steps`` in the quick run,
with what the rig was charged rather than stepped (``charged``) and, for a PPO row, its parts
(training, its base's tuning, the training's evaluation trials: they must sum to the budget),
the search recorded beside it (``search``) and the row as committed before the one budget rule
(``before``).

A run with no figure is *not recorded*. ``kind`` is ``"sweep"`` for a run that chose a default
and ``"check"`` for a design-time run that chose nothing (a dev-split check, a re-run, a
measurement of what limits a loop). Tasks are suite task names; a name that is not a dev task
must be in :data:`NOT_DEV` with the reason.

Path syntax (``source["path"]``): keys joined by dots; ``*`` is every value of a dict or item
of a list; ``key[*]`` the same below ``key``; ``key[a=x,b=y|z]`` the items of the list ``key``
whose fields match; a number indexes a list. ``agg``: ``one`` (exactly one value), ``sum``,
``count`` (how many values), ``len`` (the length of the one value), ``len_sum`` (the lengths of
the values, summed), ``keys`` (the keys of the one value, a dict), ``value`` (the one value as
it is, e.g. a list). A negative number indexes a list from its end.
"""

from __future__ import annotations

from typing import Any

#: the commit whose records the force-loop re-run (90/350 rad/s) replaced: the first runs on
#: the 80/250 rad/s loop
FIRST_FORCE_LOOP = "50ab8e9"
#: the commit that first committed TF-WILC on the dev tasks (the 80/250 rad/s loop)
FIRST_TF_DEV = "49e1bb9"

QUICK = "benchmarks/figures/quick/results.json"
#: the results schema of the quick run the budgets are read from (4: one budget rule, a
#: design-time search beside a row's budget, never in it)
QUICK_SCHEMA = 4
#: the commit whose quick run is the last made before the one budget rule (the PPO rows'
#: search in their ``tuning_steps``, their training-time evaluations not counted)
BEFORE_RULE = "66ccc30"
#: the last commit with the design-time force-loop dev and test runs, before the rig's re-run of
#: both (selection on the measured RMS)
BEFORE_RIG_RERUN = "3b96087"
SEARCH = "benchmarks/figures/ppo_search/search.json"
SEARCH_RES = "benchmarks/figures/ppo_search_residual_force/search.json"
SEARCH_RES_MEAS = "benchmarks/figures/ppo_search_residual_force_meas/search.json"
SEARCH_MEAS = "benchmarks/figures/ppo_search_meas/search.json"
LAYOUT = "benchmarks/figures/ppo_layout/summary.json"
SAFE_RL = "benchmarks/figures/safe_rl/results.json"
SAFE_RL_SHAPED = "benchmarks/figures/safe_rl_shaped/results.json"
FORCE_LOOP = "benchmarks/figures/force_loop/force_loop.json"
LIFTED = "benchmarks/figures/lifted/lifted.json"
PAPER_FIGURES = "benchmarks/figures/paper/paper_figures.json"
ORACLE_PAPER = "benchmarks/figures/oracle/oracle_default_paper.json"

#: the 13 dev tasks the dev-split runs used (the whole dev split when they ran), in the
#: suite's order
DEV = (
    "default",
    "shape-s-curve",
    "shape-multisine",
    "freq-0.25hz",
    "freq-2hz",
    "amp-3mm",
    "payload-6kg",
    "supply-4bar",
    "friction-high",
    "noise-free",
    "nonrep-friction",
    "nonrep-drift",
    "mismatch-payload",
)
#: the commit of the first committed NOILC dev-suite run on the newton loops (before the check
#: of the identification on the loop's own model)
NOILC_DEV_BEFORE = "113e7af"
#: today's 16 dev tasks (the 13 above, the Stribeck task and the two new families'), in the
#: suite's order: the dev split of the NOILC runs on the newton loops
DEV_16 = (
    *DEV[:9],
    "stribeck-5mm-s",
    "valve-lag-8ms",
    "stroke-cap-end",
    *DEV[9:],
)
#: the repeatable dev tasks (``benchmarks.force_loop.dev_tasks``)
REPEATABLE_DEV = tuple(t for t in DEV if not t.startswith("nonrep-"))

#: the configurations named in the ledger that are not dev tasks of the suite, and why each
#: was used; the page flags them
NOT_DEV: dict[str, str] = {
    "valve-lag-3.5ms": (
        "a plant of benchmarks/tasks/valve_between.toml, not a suite task (the default task "
        "with a 3.5 ms spool time constant), declared dev in that file before any method ran on "
        "it; used only for the force loop's dead zone (it chose no default)"
    ),
    "valve-lag-4ms": (
        "the same file's plant with a 4 ms spool time constant, declared dev there; used only "
        "for the force loop's dead zone (it chose no default)"
    ),
    "default, exact pressures": (
        "a what-if variant of the default task with the pressure noise off, not a suite task; "
        "used only to measure what limits the force loop (it chose no default)"
    ),
    "smooth kernel, 1 mm sine": (
        "the smooth-friction kernel with a 1 mm sine about mid-stroke, not a suite task; a "
        "time-domain check of the linear analysis's level (it chose no default: level 8 is the "
        "paper's)"
    ),
}


def rec(label: str, steps: int, file: str, path: str, agg: str = "one", commit: str = "") -> dict:
    """A recorded figure."""
    src: dict[str, Any] = {"file": file, "path": path, "agg": agg}
    if commit:
        src["commit"] = commit
    return {"label": label, "steps": steps, "kind": "recorded", "source": src}


def comp(label: str, steps: int, *factors: dict, at_least: bool = False) -> dict:
    """A computed figure: ``steps`` is the product of ``factors``."""
    return {
        "label": label,
        "steps": steps,
        "kind": "computed",
        "factors": list(factors),
        "at_least": at_least,
    }


def f(n: int, what: str, **source: Any) -> dict:
    """A factor of a computed figure; ``samples_of=[tasks]`` (their trial lengths, summed) or a
    ``file``/``path``/``agg`` (``commit``) record it must equal."""
    out: dict[str, Any] = {"n": n, "what": what}
    if "samples_of" in source:
        out["samples_of"] = list(source.pop("samples_of"))
    if source:
        source.setdefault("agg", "one")
        out["source"] = source
    return out


def _charged(q: str, charged: list[list[Any]]) -> dict:
    return {
        "items": charged,
        "source": {"file": QUICK, "path": f"{q}.charged_steps", "agg": "value"},
    }


def budget(row: str, steps: int, charged: list[list[Any]] | None = None) -> dict:
    """A row's per-row budget: its tuning steps on the default task, seed 0, in the committed
    quick run (every row at its defaults), and what of it the rig was charged rather than
    stepped (``[label, steps]`` as ``charged_steps`` records them: a tuning memoized in the run
    and stepped by an earlier row)."""
    q = f"runs[method={row},task=default,seed=0]"
    return {
        "row": row,
        "steps": steps,
        "sources": [{"file": QUICK, "path": f"{q}.tuning_steps", "agg": "one"}],
        "charged": _charged(q, charged or []),
    }


def ppo_budget(
    row: str,
    steps: int,
    *,
    training: int,
    evaluation: int,
    evaluations: int,
    search: int,
    before: tuple[int, int],
    base: int = 0,
    charged: list[list[Any]] | None = None,
) -> dict:
    """A PPO row's budget: its tuning steps and their parts (training, the curve's last point;
    its base's tuning; the training's evaluation trials, ``evaluations`` of one default-task
    trial each), the search recorded beside it, and ``before``: (its tuning steps, the search in
    them) in the quick run committed before the one budget rule."""
    out = budget(row, steps, charged)
    q = f"runs[method={row},task=default,seed=0]"
    parts = [
        {
            "label": "training",
            "what": "the training curve's last point",
            "steps": training,
            "source": {"file": QUICK, "path": f"{q}.info.curve.-1.0", "agg": "one"},
        }
    ]
    if base:
        parts.append(
            {
                "label": "base",
                "what": "its base's tuning",
                "steps": base,
                "source": {"file": QUICK, "path": f"{q}.info.base_steps", "agg": "one"},
            }
        )
    parts.append(
        {
            "label": "evaluation",
            "what": "the training's evaluation trials",
            "steps": evaluation,
            "source": {"file": QUICK, "path": f"{q}.info.eval_steps", "agg": "one"},
        }
    )
    out["parts"] = parts
    out["evaluations"] = {
        "n": evaluations,
        "trials_each": 1,
        "source": {"file": QUICK, "path": f"{q}.info.curve", "agg": "len"},
    }
    out["search"] = {
        "steps": search,
        "source": {"file": QUICK, "path": f"{q}.info.search_steps", "agg": "one"},
    }
    old = {"file": QUICK, "commit": BEFORE_RULE, "agg": "one"}
    out["before"] = {
        "steps": before[0],
        "search": before[1],
        "commit": BEFORE_RULE,
        "source": {**old, "path": f"{q}.tuning_steps"},
        "search_source": {**old, "path": f"{q}.info.search_steps"},
    }
    return out


def _samples_default() -> dict:
    return f(4000, "samples per trial of the default task", samples_of=["default"])


def _force_loop_models(commit: str = "") -> list[dict]:
    """The models ``benchmarks.force_loop`` identifies (memoized, once per task per run): the
    ZN scan and the identification of each repeatable dev task, then the exact-pressure variant
    of the default task (limits table)."""
    c = {"commit": commit} if commit else {}
    return [
        rec(
            "identification runs of the 11 tasks' models",
            160_880,
            FORCE_LOOP,
            "identification[*].identified.env_steps",
            "sum",
            commit,
        ),
        comp(
            "ZN scans under those identifications",
            1_188_000,
            f(11, "tasks", file=FORCE_LOOP, path="identification", agg="len", **c),
            f(
                108_000,
                "env steps per ZN scan (zn-pid's tuning steps, the same on every suite task)",
                file=QUICK,
                path="runs[method=zn-pid,task=default,seed=0].tuning_steps",
            ),
        ),
    ]


def _filter_sweep(commit: str = "") -> list[dict]:
    c = {"commit": commit} if commit else {}
    return [
        comp(
            "the loop alone, one trial per setting and task",
            145_000,
            f(5, "settings (τ_v, τ_f, w)", file=FORCE_LOOP, path="sweep", agg="len", **c),
            f(
                29_000,
                "samples: one trial of each of the 11 tasks",
                samples_of=list(REPEATABLE_DEV),
            ),
        ),
        *_force_loop_models(commit),
    ]


def _limits(commit: str = "") -> list[dict]:
    c = {"commit": commit} if commit else {}
    return [
        comp(
            "fixed Q-ILC, 4 replicas × 15 trials per variant",
            1_200_000,
            f(5, "variants", file=FORCE_LOOP, path="limits", agg="len", **c),
            f(4, "replicas"),
            f(15, "trials"),
            _samples_default(),
        ),
        comp(
            "ZN scan and identification of the exact-pressure variant (taken at the default "
            "task's figure; the variant's own is not recorded)",
            128_080,
            f(1, "variant"),
            f(
                128_080,
                "force-pd's tuning steps on the default task",
                file=QUICK,
                path="runs[method=force-pd,task=default,seed=0].tuning_steps",
            ),
        ),
    ]


def _lifted(commit: str = "") -> list[dict]:
    c = {"commit": commit} if commit else {}
    return [
        rec(
            "finite-difference Jacobian (802 closed-loop trials in one batch)",
            3_208_000,
            LIFTED,
            "jacobian_env_steps",
            commit=commit,
        ),
        comp(
            "wilc-force built (ZN scan and identification) for the starting profile",
            128_080,
            f(1, "build"),
            f(
                128_080,
                "force-pd's tuning steps on the default task",
                file=QUICK,
                path="runs[method=force-pd,task=default,seed=0].tuning_steps",
            ),
        ),
        comp(
            "wilc-force's 30 trials to the starting profile",
            120_000,
            f(30, "trials"),
            _samples_default(),
        ),
        comp(
            "TF-WILC runs, J = 5…8 with a constant α",
            480_000,
            f(
                4,
                "values of J",
                file=LIFTED,
                path="rows[*].tf_detail_from",
                agg="count",
                **c,
            ),
            f(30, "trials"),
            _samples_default(),
        ),
    ]


def _dev_check(run: str, steps: int, rows: str, commit: str = "") -> list[dict]:
    return [
        rec(
            f"the rows' counted env steps (tuning + evaluation), summed: {rows}",
            steps,
            f"benchmarks/figures/{run}/results.json",
            "runs[*].total_steps",
            "sum",
            commit,
        )
    ]


def _bench_argv(run: str, commit: str = "") -> dict:
    out = {
        "file": f"benchmarks/figures/{run}/results.json",
        "path": "meta.argv",
        "prefix": "pneumatic-servo bench",
    }
    if commit:
        out["commit"] = commit
    return out


def _tasks_of(run: str, commit: str = "") -> dict:
    out = {"file": f"benchmarks/figures/{run}/results.json", "path": "meta.tasks", "agg": "keys"}
    if commit:
        out["commit"] = commit
    return out


#: the last commit with NOILC's default-task design runs made with the identified (checked)
#: model on the newton loops, before the loop's own model became their default
NOILC_IDENTIFIED = "1042dd2"

#: the seed-0 diagnoses of the observer loop's filter settings under its NOILC (folders under
#: ``benchmarks/figures/diagnostics_filter``; their settings in benchmarks/readme.py)
_FILTER_PROBES = (
    "zeta12",
    "zeta12_cutoff40",
    "zeta12_qd30",
    "zeta12_qd60",
    "zeta12_qd100",
    "qd30",
    "zeta12_qd30_comp025",
    "zeta12_qd30_comp05",
    "zeta12_comp1",
    "zeta12_qd30_comp1",
    "zeta12_revqd100",
    "zeta12_revqd60",
    "zeta12_revqd300",
    "zeta12_revqd100_w16",
    "zeta12_qd30_demand15",
    "zeta12_qd30_demand3",
    "zeta12_qd30_comp05_demand3",
    "zeta12_demand3",
)

#: the memoized tunings the force loop's NOILC row was charged for in ``noilc_force``
_MEMO_FORCE = [
    ["Ziegler-Nichols scan (memoized)", 108_000],
    ["identification experiments (memoized)", 20_080],
]


def _noilc_budget(row: str, steps: int, charged: list[list[Any]]) -> dict:
    """A NOILC row's per-row budget on a newton loop: its tuning steps on the default task,
    seed 0, in the committed ``noilc_force`` run (the quick run has no such row)."""
    file = "benchmarks/figures/noilc_force/results.json"
    q = f"runs[method={row},task=default,seed=0]"
    return {
        "row": row,
        "steps": steps,
        "sources": [{"file": file, "path": f"{q}.tuning_steps", "agg": "one"}],
        "charged": {
            "items": charged,
            "source": {"file": file, "path": f"{q}.charged_steps", "agg": "value"},
        },
    }


def _noilc_check(
    run: str, label: str, steps: int, setting: tuple[str, str] | None, commit: str = ""
) -> dict:
    """A committed design run of NOILC on the newton loops (default task, 3 seeds × 30 trials):
    the defaults (``setting`` None), or one setting (``noilc_<name>``, value) changed on both
    rows (``decay``) or on the force loop's only (``cutoff``). With ``commit``: the record as
    committed there, made with the identified (checked) model, before the loop's own model
    became the default."""
    name, value = setting or ("decay", "")
    rows = ("noilc@force-pd", "noilc@observer-pd") if name == "decay" else ("noilc@force-pd",)
    scoped = "".join(f" --{r}.noilc-{name} {value}" for r in rows) if setting else ""
    cmd = (
        "pneumatic-servo bench --task default --trials 30 --seeds 3 --workers 2 --out "
        f"benchmarks/figures --no-progress --methods {','.join(rows)}{scoped} --name {run}"
    )
    out = {
        "kind": "check",
        "name": f"{label} on the benchmark's seeds" + (", identified model" if commit else ""),
        "what": ("one setting changed from the defaults" if setting else "the defaults")
        + ", 3 seeds × 30 trials"
        + (", the model identified and checked (then the default)" if commit else ""),
        "chose": "nothing: the defaults were fixed before (docs/observer.md, the design table)",
        "command": cmd,
        "command_source": _bench_argv(run, commit),
        "tasks": ["default"],
        "tasks_source": _tasks_of(run, commit),
        "figures": _dev_check(run, steps, f"{3 * len(rows)} rows", commit),
    }
    if commit:
        out["record"] = f"`benchmarks/figures/{run}/results.json` as committed in {commit}"
    return out


FORCE_LOOP_CMD = (
    "python -m benchmarks.force_loop --out benchmarks/figures/force_loop/force_loop.json"
)
LIFTED_CMD = f"python -m benchmarks.lifted --out {LIFTED}"

#: the rule of the page, stated at its top
RULE = (
    "One budget rule for every method, no exception. A row's per-row budget (`tuning_steps` "
    "in `results.json`) is exactly what its envs took, counted by its rig "
    "(`agents/core/rig.py`): its loop's tuning, its grids, its GA, its training and the "
    "training's evaluation trials (a tuning memoized in the run and stepped by another row is "
    "charged to it: `charged_steps`). The design-time runs that chose any method's defaults, "
    "the PPO hyperparameter searches among them, are shown **beside** a row's budget, never in "
    'it: a PPO row records its search in `info["search_steps"]` (its configuration\'s '
    "`ppo_search_steps`, `agents/rl/configs.py`, the corrected totals below). Results made "
    "before this rule (`results.json` schema < 4) carried the PPO search inside the RL rows' "
    "`tuning_steps` and `total_steps`; reading them (`agents.bench.results.upgrade`, schema 4) "
    "moves it beside."
)

#: the methods, in the benchmark's order
METHODS: list[dict[str, Any]] = [
    {
        "method": "zn-pid",
        "budgets": [budget("zn-pid", 108_000)],
        "defaults": [
            ("K_P = 0.6 K_u, K_I = 1.2 K_u/T_u, K_D = 0.075 K_u T_u", "from the paper, eq.(3)"),
            (
                "K_u: the first gain of the phase-crossover oscillation, not of the low-gain "
                "hunting cycle",
                "chosen on the default task (docs/design.md, Ziegler-Nichols on this plant); no "
                "sweep recorded",
            ),
            (
                "the scan: 24 gains 1–3000 /m, a 12-gain refinement, a 10 mm step, 3 s runs",
                "hand-chosen, no sweep recorded",
            ),
        ],
        "runs": [],
    },
    {
        "method": "grid-pid",
        "budgets": [budget("grid-pid", 256_000)],
        "defaults": [("one trial per grid point, the lowest RMS wins", "hand-chosen")],
        "runs": [
            {
                "kind": "sweep",
                "name": "the wider PID scan",
                "what": "kp 5–80 /m × ki 500–8000 /(m s) × kd 0.5–12 s/m, 5 values each, one "
                "trial per point",
                "chose": "the 64-point default grid (kp 10–80, ki 500–4000, kd 0.75–6), centred "
                "on the scan's best point (kp 20, ki 2000, kd 3: 1.38 mm)",
                "command": None,
                "where": "agents/controllers/pid.py, grid_search_pid's docstring; a one-off "
                "run, its command not kept",
                "tasks": ["default"],
                "figures": [
                    comp(
                        "one trial of the default task per point",
                        500_000,
                        f(125, "grid points (5 × 5 × 5)"),
                        f(1, "trial"),
                        _samples_default(),
                    )
                ],
            }
        ],
    },
    {
        "method": "fuzzy-pd",
        "budgets": [budget("fuzzy-pd", 108_000, [["Ziegler-Nichols scan (memoized)", 108_000]])],
        "defaults": [
            ("the rules (Table 1) and the chromosome", "from the paper, eq.(24)"),
            (
                "E_max, ΔE_max set so that eq.(24) has the ZN PD gains at the origin",
                "derived (docs/design.md, The fuzzy PD); no sweep",
            ),
            (
                "interpretation (a) of the deforming coefficients",
                "reasoned (agents/controllers/fuzzy_pd.py); no sweep recorded",
            ),
        ],
        "runs": [],
    },
    {
        "method": "force-pd",
        "budgets": [budget("force-pd", 128_080, [["Ziegler-Nichols scan (memoized)", 108_000]])],
        "defaults": [
            (
                "ζ = 0.8, ε = 5 mm/s (friction feedforward), τ_f = 1 ms",
                "hand-chosen; τ_f = 3 ms was tried in the filter sweep and destabilizes "
                "almost every task",
            ),
            (
                "force_adapt on, force_adapt_rule phase, force_adapt_below 0.7",
                "the dead zone's threshold named before its dev-suite check; the phase rule "
                "written after a by-hand probe on valve-lag-8ms and adopted by the rule set "
                "before its run (force_adapt_phase_valve8, docs/observer.md)",
            ),
        ],
        "runs": [
            {
                "kind": "sweep",
                "name": "ω_n, ω_f, first pass (τ_v = 3 ms)",
                "what": "a few (ω_n, ω_f) pairs, the loop alone on the default task",
                "chose": "80/250 rad/s, the stiffest pair under 0.05 RMS above 50 Hz (100/400: "
                "0.075)",
                "command": None,
                "where": "docs/precision.md, Choosing the loop's filters and gains; no table or "
                "command kept",
                "tasks": ["default"],
                "figures": [],
            },
            {
                "kind": "sweep",
                "name": "filters τ_v, τ_f and the dead-band width w",
                "what": "5 settings, the loop alone for one trial at 80/250 rad/s on each "
                "repeatable dev task",
                "chose": "τ_v = 6 ms, w = 0.03 (τ_f = 1 ms kept)",
                "command": FORCE_LOOP_CMD,
                "command_source": {
                    "file": FORCE_LOOP,
                    "path": "command",
                    "commit": FIRST_FORCE_LOOP,
                },
                "record": f"`{FORCE_LOOP}` as committed in {FIRST_FORCE_LOOP} (the sweep's rows "
                "are unchanged in the re-run)",
                "tasks": list(REPEATABLE_DEV),
                "tasks_source": {
                    "file": FORCE_LOOP,
                    "path": "sweep.0.tasks",
                    "agg": "keys",
                    "commit": FIRST_FORCE_LOOP,
                },
                "figures": _filter_sweep(FIRST_FORCE_LOOP),
            },
            {
                "kind": "check",
                "name": "what limits the loop (same command, first run)",
                "what": "a fixed Q-ILC (γ 8000 N/m, 20 Hz, lead 10) with more damping, exact "
                "pressures, stiffer loops",
                "chose": "nothing (it explains the floor)",
                "command": FORCE_LOOP_CMD,
                "tasks": ["default", "default, exact pressures"],
                "figures": _limits(FIRST_FORCE_LOOP),
            },
            {
                "kind": "sweep",
                "name": "ω_n, ω_f gains table",
                "what": "ω_n ∈ {80, 90, 100} × ω_f ∈ {250, 300, 350, 400} rad/s, the loop "
                "alone, 3 replicas, one trial",
                "chose": "90/350 rad/s: the lowest RMS whose command stays at most 0.045 RMS "
                "above 50 Hz",
                "command": FORCE_LOOP_CMD,
                "where": "the choice was committed with the code (0860da9) before the re-run "
                "below, whose record holds the committed `gains`; the choosing run's own record "
                "was not committed (its model identification not counted here)",
                "tasks": ["default"],
                "figures": [
                    comp(
                        "12 pairs × 3 replicas × one trial",
                        144_000,
                        f(12, "pairs", file=FORCE_LOOP, path="gains", agg="len"),
                        f(3, "replicas"),
                        f(1, "trial"),
                        _samples_default(),
                        at_least=True,
                    )
                ],
            },
            {
                "kind": "check",
                "name": "re-run of the whole command on the 90/350 rad/s loop",
                "what": "the filter sweep, the gains table and the limits again (the current "
                "record)",
                "chose": "nothing (the filter sweep reproduced; the gains table is the record "
                "of the choice above)",
                "command": FORCE_LOOP_CMD,
                "command_source": {"file": FORCE_LOOP, "path": "command"},
                "tasks": [*REPEATABLE_DEV, "default, exact pressures"],
                "figures": [
                    *_filter_sweep(),
                    comp(
                        "gains table: 12 pairs × 3 replicas × one trial",
                        144_000,
                        f(12, "pairs", file=FORCE_LOOP, path="gains", agg="len"),
                        f(3, "replicas"),
                        f(1, "trial"),
                        _samples_default(),
                    ),
                    *_limits(),
                ],
            },
            {
                "kind": "check",
                "name": "dev-split check, 80/250 rad/s loop",
                "what": "force-pd, q-ilc-force, wilc-force on every dev task, 3 seeds × 30 trials",
                "chose": "nothing directly (the loop was re-tuned after it)",
                "command": "pneumatic-servo bench --task dev --trials 30 --seeds 3 --methods "
                "force-pd,q-ilc-force,wilc-force --workers 1 --out benchmarks/figures --name "
                "force_dev --no-progress",
                "command_source": _bench_argv("force_dev", FIRST_FORCE_LOOP),
                "record": "`benchmarks/figures/force_dev/results.json` as committed in "
                f"{FIRST_FORCE_LOOP}",
                "tasks": list(DEV),
                "tasks_source": _tasks_of("force_dev", FIRST_FORCE_LOOP),
                "figures": _dev_check("force_dev", 51_723_360, "117 rows", commit=FIRST_FORCE_LOOP),
            },
            {
                "kind": "check",
                "name": "dev-split check, 90/350 rad/s loop",
                "what": "the same, on the final loop (the record before the rig's re-run)",
                "chose": "nothing: the defaults were fixed before the test split ran",
                "command": "pneumatic-servo bench --task dev --trials 30 --seeds 3 --methods "
                "force-pd,q-ilc-force,wilc-force --workers 1 --out benchmarks/figures --name "
                "force_dev --no-progress",
                "command_source": _bench_argv("force_dev", BEFORE_RIG_RERUN),
                "tasks": list(DEV),
                "tasks_source": _tasks_of("force_dev", BEFORE_RIG_RERUN),
                "figures": _dev_check("force_dev", 51_723_360, "117 rows", commit=BEFORE_RIG_RERUN),
            },
            {
                "kind": "check",
                "name": "the valve-lag adaptation on the slow valve",
                "what": "force-pd, q-ilc-force, noilc@force-pd and wilc-tf with --force-adapt "
                "on, on valve-lag-8ms, 3 seeds × 30 trials",
                "chose": "nothing (force_adapt stays off): the command fell from 0.28 to 0.03 "
                "above 50 Hz and the learners' error about threefold (docs/observer.md)",
                "command": "pneumatic-servo bench --task valve-lag-8ms --methods "
                "force-pd,q-ilc-force,noilc@force-pd,wilc-tf --force-adapt on --trials 30 "
                "--seeds 3 --workers 2 --out benchmarks/figures --name force_adapt_valve8 "
                "--no-progress",
                "command_source": _bench_argv("force_adapt_valve8"),
                "tasks": ["valve-lag-8ms"],
                "tasks_source": _tasks_of("force_adapt_valve8"),
                "figures": _dev_check("force_adapt_valve8", 4_080_960, "12 rows"),
            },
            {
                "kind": "check",
                "name": "the valve-lag adaptation on every dev task",
                "what": "force-pd and noilc@force-pd with --force-adapt on, every dev task, "
                "3 seeds × 30 trials, against noilc_dev_loop_model",
                "chose": "nothing (force_adapt stays off): by the rule set before the run it "
                "does not qualify, 12 of 14 repeatable tasks within 1.5x of the oracle "
                "against 13 (docs/observer.md)",
                "command": "pneumatic-servo bench --task dev --methods force-pd,noilc@force-pd "
                "--force-adapt on --trials 30 --seeds 3 --workers 2 --out benchmarks/figures "
                "--name noilc_dev_force_adapt --no-progress",
                "command_source": _bench_argv("noilc_dev_force_adapt"),
                "tasks": list(DEV_16),
                "tasks_source": _tasks_of("noilc_dev_force_adapt"),
                "figures": _dev_check("noilc_dev_force_adapt", 22_459_680, "96 rows"),
            },
            {
                "kind": "check",
                "name": "the valve-lag adaptation with a dead zone, on every dev task",
                "what": "force-pd and noilc@force-pd with --force-adapt on --force-adapt-below "
                "0.7 (the threshold named before any run with it), every dev task, 3 seeds × "
                "30 trials, against noilc_dev_loop_model",
                "chose": "the dead zone: by the rule set before the run it qualifies as the "
                "force loop's default (13 and 13 within 1.5x of the oracle, 7 against 8 tasks "
                "above 0.05, geometric mean 0.119 against 0.129 mm; only valve-lag-8ms "
                "changes); adopted later with the phase rule (docs/observer.md)",
                "command": "pneumatic-servo bench --task dev --methods force-pd,noilc@force-pd "
                "--force-adapt on --force-adapt-below 0.7 --trials 30 --seeds 3 --workers 2 "
                "--out benchmarks/figures --name noilc_dev_force_adapt_dz --no-progress",
                "command_source": _bench_argv("noilc_dev_force_adapt_dz"),
                "tasks": list(DEV_16),
                "tasks_source": _tasks_of("noilc_dev_force_adapt_dz"),
                "figures": _dev_check("noilc_dev_force_adapt_dz", 22_459_680, "96 rows"),
            },
            {
                "kind": "sweep",
                "name": "the bandwidths' scale on the slow valve, by hand",
                "what": "noilc@force-pd and wilc-tf on valve-lag-8ms with ω_n, ω_f set to 0.55 "
                "and 0.7 of the design (--force-wn/--force-wf), 3 seeds × 30 trials; and "
                "noilc@force-pd with the delay rule and other NOILC weights or noilc_decay_on "
                "update, which left the non-repeatable error as it was",
                "chose": "the phase rule's form (it gives 0.51-0.57 there): 0.55 kept every "
                "seed at 0.035-0.038 above 50 Hz, 0.7 went to 0.082-0.096",
                "command": None,
                "where": "docs/observer.md, The force loop on a slow valve; the two by-hand "
                "settings in benchmarks/figures/valve8_scale_probe, the rest not kept",
                "tasks": ["valve-lag-8ms"],
                "figures": [],
            },
            {
                "kind": "check",
                "name": "the phase rule on the slow valve",
                "what": "force-pd, q-ilc-force, noilc@force-pd and wilc-tf with --force-adapt "
                "on --force-adapt-rule phase --force-adapt-below 0.7, valve-lag-8ms, 3 seeds × "
                "30 trials, against force_adapt_valve8",
                "chose": "the force loop's defaults: by the rule set before the run it "
                "qualifies (no seed diverges, every row at most 0.039 above 50 Hz, best row "
                "0.173 mm against the delay rule's 0.344); on every other suite task the dead "
                "zone leaves the loop as it was (docs/observer.md)",
                "command": "pneumatic-servo bench --task valve-lag-8ms --methods "
                "force-pd,q-ilc-force,noilc@force-pd,wilc-tf --force-adapt on "
                "--force-adapt-rule phase --force-adapt-below 0.7 --trials 30 --seeds 3 "
                "--workers 2 --out benchmarks/figures --name force_adapt_phase_valve8 "
                "--no-progress",
                "command_source": _bench_argv("force_adapt_phase_valve8"),
                "tasks": ["valve-lag-8ms"],
                "tasks_source": _tasks_of("force_adapt_phase_valve8"),
                "figures": _dev_check("force_adapt_phase_valve8", 4_080_960, "12 rows"),
            },
            {
                "kind": "check",
                "name": "a command target for the loop, on every dev task",
                "what": "force-pd and noilc@force-pd with --force-hf-target 0.045 (named before "
                "the run), every dev task, 3 seeds × 30 trials, against today's defaults",
                "chose": "nothing (force_hf_target stays 0): by the rule set before the run it "
                "does not qualify, 12 against 13 of 14 within 1.5x of the oracle and a "
                "geometric mean of 0.119 against 0.113 mm, though 2 against 7 tasks are above "
                "0.05 (docs/observer.md)",
                "command": "pneumatic-servo bench --task dev --methods force-pd,noilc@force-pd "
                "--force-hf-target 0.045 --trials 30 --seeds 3 --workers 2 --out "
                "benchmarks/figures --name noilc_dev_force_hf --no-progress",
                "command_source": _bench_argv("noilc_dev_force_hf"),
                "tasks": list(DEV_16),
                "tasks_source": _tasks_of("noilc_dev_force_hf"),
                "figures": _dev_check("noilc_dev_force_hf", 22_693_680, "96 rows"),
            },
            {
                "kind": "check",
                "name": "the dead zone on valves between the default and the slow ones",
                "what": "force-pd, noilc@force-pd and wilc-tf on two off-suite dev plants (3.5 "
                "and 4 ms spool time constants), 3 seeds × 30 trials, at the defaults (dead zone "
                "0.7) and always adapting (--force-adapt-below 1, named valve_between_adapt)",
                "chose": "nothing (force_adapt_below stays 0.7): by the rule set before the runs "
                "a dead zone at 0.85 does not qualify, the better learner always adapting on "
                "valve-lag-3.5ms at 0.104 against 0.099 mm; at the defaults every learner row "
                "is above 0.05 above 50 Hz on both plants, always adapting at most 0.034 "
                "(docs/observer.md)",
                "command": "pneumatic-servo bench --task-file "
                "benchmarks/tasks/valve_between.toml --task valve-lag-3.5ms,valve-lag-4ms "
                "--methods force-pd,noilc@force-pd,wilc-tf --trials 30 --seeds 3 --workers 1 "
                "--out benchmarks/figures --name valve_between --no-progress",
                "command_source": _bench_argv("valve_between"),
                "tasks": ["valve-lag-3.5ms", "valve-lag-4ms"],
                "tasks_source": _tasks_of("valve_between"),
                "figures": _dev_check("valve_between", 5_233_440, "18 rows")
                + _dev_check("valve_between_adapt", 5_233_440, "18 rows, always adapting"),
            },
        ],
    },
    {
        "method": "p-ilc",
        "budgets": [budget("p-ilc", 428_000, [["Ziegler-Nichols scan (memoized)", 108_000]])],
        "defaults": [
            (
                "γ ∈ {5, 10, 20, 40, 80} /m × lead ∈ {1, 10}, 8 trials per point",
                "hand-chosen, no sweep recorded (the grid itself is tuned per row and counted)",
            ),
            (
                "on the force loop: γ ∈ {2000, 4000, 8000, 16000} N/m × lead ∈ {5, 10, 20}",
                "chosen on the default task when the force loop was added "
                "(agents/methods/__init__.py, FORCE_LOOP_DEFAULTS); no sweep recorded",
            ),
            ("trial 1 on the ZN-PID", "from the paper (its Remark 4)"),
        ],
        "runs": [],
    },
    {
        "method": "q-ilc",
        "budgets": [
            budget("q-ilc", 1_388_000, [["Ziegler-Nichols scan (memoized)", 108_000]]),
            budget(
                "q-ilc-force",
                1_280_080,
                [
                    ["Ziegler-Nichols scan (memoized)", 108_000],
                    ["identification experiments (memoized)", 20_080],
                ],
            ),
        ],
        "defaults": [
            (
                "γ ∈ {5, 10, 20, 40, 80} /m × cut-off ∈ {1, 2, 5, 10} Hz × lead ∈ {1, 10}, "
                "order 2, 8 trials per point",
                "hand-chosen, no sweep recorded (the grid itself is tuned per row and counted)",
            ),
            (
                "q-ilc-force: γ ∈ {2000, …, 16000} N/m × cut-off ∈ {10, 20, 40} Hz × lead ∈ "
                "{5, 10, 20}",
                "chosen on the default task when the force loop was added "
                "(FORCE_LOOP_DEFAULTS); no sweep recorded",
            ),
        ],
        "runs": [
            {
                "kind": "check",
                "name": "a longer lead grid on the observer loop",
                "what": "q-ilc@observer-pd with ilc_leads 10, 20, 40 (the same 36 points), every "
                "dev task, 3 seeds × 30 trials, against observer_dev's rows (leads 5, 10, 20: "
                "lead 20, the grid's edge, picked in 38 of 48 runs)",
                "chose": "nothing (the grid stays): by the rule set before the run it does not "
                "qualify, a geometric mean of 0.189 against 0.186 mm and seeds diverging on "
                "noise-free and valve-lag-8ms as before, though 6 against 4 of 14 tasks are "
                "within 1.5x of the oracle (docs/observer.md)",
                "command": "pneumatic-servo bench --task dev --methods q-ilc@observer-pd "
                "--q-ilc@observer-pd.ilc-leads 10,20,40 --trials 30 --seeds 3 --workers 2 "
                "--out benchmarks/figures --name observer_qilc_leads40 --no-progress",
                "command_source": _bench_argv("observer_qilc_leads40"),
                "tasks": list(DEV_16),
                "tasks_source": _tasks_of("observer_qilc_leads40"),
                "figures": _dev_check("observer_qilc_leads40", 43_249_680, "48 rows"),
            },
            {
                "kind": "check",
                "name": "ranking the grid on the last 3 tuning trials, observer loop",
                "what": "q-ilc@observer-pd with ilc_select_trials 3 (the mean measured RMS of "
                "tuning trials 6-8 ranks the points; the same trials), every dev task, 3 seeds "
                "× 30 trials, against observer_dev's rows",
                "chose": "nothing (ilc_select_trials stays 1): by the rule set before the run it "
                "does not qualify, seeds diverging on three tasks as before and 2 tasks above "
                "0.05 against 1, though a geometric mean of 0.179 against 0.186 mm and 5 "
                "against 4 of 14 tasks within 1.5x of the oracle (docs/observer.md)",
                "command": "pneumatic-servo bench --task dev --methods q-ilc@observer-pd "
                "--q-ilc@observer-pd.ilc-select-trials 3 --trials 30 --seeds 3 --workers 2 "
                "--out benchmarks/figures --name observer_qilc_select3 --no-progress",
                "command_source": _bench_argv("observer_qilc_select3"),
                "tasks": list(DEV_16),
                "tasks_source": _tasks_of("observer_qilc_select3"),
                "figures": _dev_check("observer_qilc_select3", 43_249_680, "48 rows"),
            },
        ],
    },
    {
        "method": "noilc",
        "rows": "noilc (noilc@fuzzy-pd), noilc@force-pd, noilc@observer-pd",
        "budgets": [
            budget("noilc", 244_000, [["Ziegler-Nichols scan (memoized)", 108_000]]),
            _noilc_budget("noilc@force-pd", 256_080, _MEMO_FORCE),
            _noilc_budget("noilc@observer-pd", 260_160, []),
        ],
        "defaults": [
            (
                "weights r ∈ {1e-3, 1e-2, 0.1, 1}, 400 taps, PRBS 0.05 held 10 samples, trial 1 "
                "on the loop",
                "hand-chosen, no sweep recorded",
            ),
            (
                "on the force and observer loops: PRBS 20 N held 40 samples, decreasing gain "
                "k0 = 5 (constant elsewhere), the same weights, taps and 20 Hz cut-off",
                "the newton loops' scratch sweep below (the probe by hand; the hold from the "
                "identification check on freq-0.25hz)",
            ),
            (
                "on the force and observer loops: the loop's own model (noilc_model loop, no "
                "identification; checked elsewhere)",
                "the model sweep below, on the dev suite",
            ),
        ],
        "runs": [
            {
                "kind": "sweep",
                "name": "the Q-filter cut-off",
                "what": "cut-off 0 (none), 5, 10, 20 Hz, each with its grid-tuned weight, one "
                "seed, 30 trials; judged by the median RMS of trials 26–30",
                "chose": "20 Hz (0.31 mm)",
                "command": "pneumatic-servo bench --methods noilc --noilc-cutoff C --trials 30 "
                "(C = 0, 5, 10, 20)",
                "where": "docs/design.md, Norm-optimal ILC: the Q-filter cut-off (the table is "
                "kept there, the runs' results.json not)",
                "tasks": ["default"],
                "figures": [
                    comp(
                        "tuning of each run (the loop's ZN scan, the identification, the weight "
                        "grid: it does not depend on the cut-off)",
                        976_000,
                        f(4, "cut-offs"),
                        f(
                            244_000,
                            "noilc's tuning steps on the default task",
                            file=QUICK,
                            path="runs[method=noilc,task=default,seed=0].tuning_steps",
                        ),
                    ),
                    comp(
                        "30 evaluation trials of each run",
                        480_000,
                        f(4, "cut-offs"),
                        f(30, "trials"),
                        _samples_default(),
                    ),
                ],
            },
            {
                "kind": "sweep",
                "name": "the identification's hold on the newton loops, scratch runs",
                "what": "the force loop's identified static gain on freq-0.25hz, 6 tuning seeds, "
                "PRBS 20 N held 10 and 40 samples and 50 N held 10; then noilc@force-pd at "
                "hold 40 on the default task (3 seeds) and on freq-0.25hz (seed 2), 30 trials",
                "chose": "hold 40: at hold 10 the static gain came out negative on one seed in "
                "6 (-27 µm/N against 12-71), and that seed's noilc@force-pd diverged in the "
                "first dev-suite run (stopped, not kept); at hold 40 it is 37-65 µm/N on all "
                "6, and that seed ends at 0.15 mm",
                "command": None,
                "where": "scratch scripts; not kept",
                "tasks": ["freq-0.25hz", "default"],
                "figures": [
                    comp(
                        "the identification trials: 6 seeds × 3 settings × 2 trials",
                        144_000,
                        f(36, "trials"),
                        f(4000, "samples per trial of freq-0.25hz", samples_of=["freq-0.25hz"]),
                        at_least=True,
                    ),
                    comp(
                        "the NOILC units' 30 trials (3 on default, 1 on freq-0.25hz)",
                        480_000,
                        f(1, "runs of 3 units and 1 unit"),
                        f(30, "trials"),
                        f(
                            16_000,
                            "samples of 3 default trials and 1 freq-0.25hz trial",
                            samples_of=["default", "default", "default", "freq-0.25hz"],
                        ),
                        at_least=True,
                    ),
                ],
            },
            {
                "kind": "sweep",
                "name": "the decreasing gain and the cut-off on the newton loops, scratch runs",
                "what": "noilc@force-pd and noilc@observer-pd with k0 ∈ {0, 3, 5, 10}, the "
                "cut-off 10, 20, 40 Hz and one-weight grids (0.1, 0.3, 1, 3, 10), 30 trials, "
                "one or 3 seeds, the identification's PRBS held 10 samples (before the hold "
                "became 40), "
                "evaluation seeds other than the benchmark's; judged by the true RMS at trial 10 "
                "and over trials 26–30",
                "chose": "k0 = 5 and 20 Hz on both loops; the probe 20 N was set by hand (the "
                "Q-ILC grid's forces are of that order)",
                "command": None,
                "where": "a scratch script building the rows through the registry and running "
                "30 trials; not kept (the committed runs below repeat its alternatives on the "
                "benchmark's seeds)",
                "tasks": ["default"],
                "figures": [
                    comp(
                        "52 (row, setting, seed) units × 30 trials",
                        6_240_000,
                        f(52, "units"),
                        f(30, "trials"),
                        _samples_default(),
                    ),
                    comp(
                        "their tuning, at least the force loop's with a one-weight grid",
                        8_740_160,
                        f(52, "units"),
                        f(168_080, "env steps of the smallest tuning"),
                        at_least=True,
                    ),
                ],
            },
            {
                "kind": "check",
                "name": "the first dev-suite run, the PRBS held 10 samples (stopped)",
                "what": "noilc@force-pd and noilc@observer-pd on every dev task, 3 seeds × 30 "
                "trials; stopped after 46 of 96 units when freq-0.25hz seed 2 diverged",
                "chose": "the hold 40 (the identification's hold sweep above)",
                "command": "pneumatic-servo bench --task dev --methods "
                "noilc@force-pd,noilc@observer-pd --trials 30 --seeds 3 --workers 2 --out "
                "benchmarks/figures --name noilc_dev --no-progress (at the commit before the "
                "hold became 40)",
                "where": "its log; its folder was not kept",
                "tasks": list(DEV_16),
                "figures": [
                    comp(
                        "the finished units' counted env steps, summed from its log",
                        8_786_800,
                        f(8_786_800, "env steps its 46 finished units counted (its log)"),
                        at_least=True,
                    )
                ],
            },
            {
                "kind": "check",
                "name": "dev-split check, before the check on the loop's model",
                "what": "noilc@force-pd and noilc@observer-pd on every dev task, 3 seeds × 30 "
                "trials, the identified model used as it came",
                "chose": "the check on the loop's own model: the five diverging seeds were "
                "those whose identified static gain was negative",
                "command": "pneumatic-servo bench --task dev --methods "
                "noilc@force-pd,noilc@observer-pd --trials 30 --seeds 3 --workers 2 --out "
                "benchmarks/figures --name noilc_dev --no-progress",
                "command_source": _bench_argv("noilc_dev", NOILC_DEV_BEFORE),
                "record": "`benchmarks/figures/noilc_dev/results.json` as committed in "
                f"{NOILC_DEV_BEFORE}",
                "tasks": list(DEV_16),
                "tasks_source": _tasks_of("noilc_dev", NOILC_DEV_BEFORE),
                "figures": _dev_check("noilc_dev", 26_867_520, "96 rows", NOILC_DEV_BEFORE),
            },
            {
                "kind": "check",
                "name": "dev-split check",
                "what": "noilc@force-pd and noilc@observer-pd on every dev task, 3 seeds × 30 "
                "trials (docs/observer.md's NOILC dev table)",
                "chose": "nothing: the defaults were fixed before it ran",
                "command": "pneumatic-servo bench --task dev --methods "
                "noilc@force-pd,noilc@observer-pd --trials 30 --seeds 3 --workers 2 --out "
                "benchmarks/figures --name noilc_dev --no-progress",
                "command_source": _bench_argv("noilc_dev"),
                "tasks": list(DEV_16),
                "tasks_source": _tasks_of("noilc_dev"),
                "figures": _dev_check("noilc_dev", 26_867_520, "96 rows"),
            },
            {
                "kind": "sweep",
                "name": "the model: the loop's own against the checked identification",
                "what": "noilc@force-pd and noilc@observer-pd on every dev task, 3 seeds × 30 "
                "trials, with the loop's own model (the other side: the dev-split check above)",
                "chose": "the loop's own model on both newton loops, by the rule set before "
                "the run: no divergence, at least as many repeatable dev tasks within 1.5x of "
                "the oracle (13 against 12, 9 against 8), a geometric-mean trial-30 RMS no "
                "higher (docs/observer.md)",
                "command": "pneumatic-servo bench --task dev --methods "
                "noilc@force-pd,noilc@observer-pd --trials 30 --seeds 3 --workers 2 --out "
                "benchmarks/figures --name noilc_dev_loop_model --no-progress "
                "--noilc@force-pd.noilc-model loop --noilc@observer-pd.noilc-model loop",
                "command_source": _bench_argv("noilc_dev_loop_model"),
                "tasks": list(DEV_16),
                "tasks_source": _tasks_of("noilc_dev_loop_model"),
                "figures": _dev_check("noilc_dev_loop_model", 26_399_520, "96 rows"),
            },
            {
                "kind": "check",
                "name": "where the decreasing gain acts: the step or the whole update",
                "what": "noilc@force-pd and noilc@observer-pd on every dev task, 3 seeds × 30 "
                "trials, with --noilc-decay-on update, against noilc_dev_loop_model (two "
                "scratch runs on the default task, seeds 0 and 10, came first)",
                "chose": "nothing (noilc_decay_on stays step): by the rule set before the run "
                "it does not qualify on the force loop (12 against 13 tasks within 1.5x of the "
                "oracle, 9 against 8 above 0.05) and qualifies on the observer loop (9 and 9, "
                "2 and 2, geometric mean 0.140 against 0.142 mm), not adopted there until the "
                "observer loop's NOILC tables and RL rows are re-run (docs/observer.md)",
                "command": "pneumatic-servo bench --task dev --methods "
                "noilc@force-pd,noilc@observer-pd --noilc@force-pd.noilc-decay-on update "
                "--noilc@observer-pd.noilc-decay-on update --trials 30 --seeds 3 --workers 1 "
                "--out benchmarks/figures --name noilc_dev_decay_update --no-progress",
                "command_source": _bench_argv("noilc_dev_decay_update"),
                "tasks": list(DEV_16),
                "tasks_source": _tasks_of("noilc_dev_decay_update"),
                "figures": _dev_check("noilc_dev_decay_update", 26_399_520, "96 rows"),
            },
            _noilc_check("noilc_default30", "the defaults", 2_268_720, None),
            _noilc_check("noilc_decay0", "k0 = 0", 2_268_720, ("decay", "0")),
            _noilc_check("noilc_decay3", "k0 = 3", 2_268_720, ("decay", "3")),
            _noilc_check("noilc_decay10", "k0 = 10", 2_268_720, ("decay", "10")),
            _noilc_check("noilc_force_cutoff10", "a 10 Hz cut-off", 1_128_240, ("cutoff", "10")),
            _noilc_check("noilc_force_cutoff40", "a 40 Hz cut-off", 1_128_240, ("cutoff", "40")),
            {
                "kind": "check",
                "name": "a higher cut-off on the observer loop",
                "what": "noilc@observer-pd with noilc_cutoff 40 or 80 Hz, 3 seeds × 30 trials, "
                "to learn more of the reversals' repeatable error on the loop with the least "
                "non-repeatable error of its own",
                "chose": "nothing: the non-repeatable part rose to 0.109-0.165 mm over trials "
                "26-30 (0.056 mm with the 20 Hz default) and trial 30 to 0.120-0.153 mm",
                "command": "pneumatic-servo bench --task default --trials 30 --seeds 3 "
                "--workers 1 --out benchmarks/figures --no-progress --methods noilc@observer-pd "
                "--noilc@observer-pd.noilc-cutoff C --name noilc_observer_cutoffC",
                "tasks": ["default"],
                "figures": [
                    rec(
                        f"--noilc@observer-pd.noilc-cutoff {c}: 3 seeds",
                        1_140_480,
                        f"benchmarks/figures/noilc_observer_cutoff{c}/results.json",
                        "runs[*].total_steps",
                        agg="sum",
                    )
                    for c in (40, 80)
                ],
            },
            {
                "kind": "check",
                "name": "the observer loop's bandwidths by the phase rule, on the slow valve",
                "what": "observer-pd, noilc@observer-pd and wilc-tf@observer-pd with "
                "--observer-adapt-rule phase on valve-lag-8ms, 3 seeds × 30 trials, against the "
                "committed delay-rule rows (observer_dev, noilc_dev_loop_model)",
                "chose": "nothing (set up to report; observer_adapt_rule stays delay): the loop "
                "alone 3.566 to 1.858 mm, noilc@observer-pd 0.677 to 0.420, wilc-tf@observer-pd "
                "0.343 against 0.347, every row at most 0.035 above 50 Hz (docs/observer.md)",
                "command": "pneumatic-servo bench --task valve-lag-8ms --methods "
                "observer-pd,noilc@observer-pd,wilc-tf@observer-pd --observer-adapt-rule phase "
                "--trials 30 --seeds 3 --workers 1 --out benchmarks/figures --name "
                "observer_phase_valve8 --no-progress",
                "command_source": _bench_argv("observer_phase_valve8"),
                "tasks": ["valve-lag-8ms"],
                "tasks_source": _tasks_of("observer_phase_valve8"),
                "figures": _dev_check("observer_phase_valve8", 1_849_440, "9 rows"),
            },
            {
                "kind": "check",
                "name": "the observer loop's other learners with ζ 1.2, every dev task",
                "what": "observer_dev's rows (observer-pd, q-ilc@observer-pd, "
                "wilc-tf@observer-pd) with --observer-zeta 1.2, 3 seeds × 30 trials, against "
                "observer_dev",
                "chose": "nothing (set up to report): q-ilc@observer-pd 8 against 4 of 14 tasks "
                "within 1.5x of the oracle, geometric mean 0.139 against 0.186 mm, diverged seeds "
                "1 against 6; wilc-tf@observer-pd 5 against 4, 0.182 against 0.209 mm; both "
                "over 0.05 above 50 Hz on more tasks (docs/observer.md)",
                "command": "pneumatic-servo bench --task dev --methods "
                "observer-pd,q-ilc@observer-pd,wilc-tf@observer-pd --observer-zeta 1.2 --trials "
                "30 --seeds 3 --workers 2 --out benchmarks/figures --name observer_dev_zeta12 "
                "--no-progress",
                "command_source": _bench_argv("observer_dev_zeta12"),
                "tasks": list(DEV_16),
                "tasks_source": _tasks_of("observer_dev_zeta12"),
                "figures": _dev_check("observer_dev_zeta12", 62_357_040, "144 rows"),
            },
            {
                "kind": "check",
                "name": "the damping bump at the reversals under the observer loop's NOILC, "
                "every dev task",
                "what": "noilc@observer-pd with --observer-zeta 1.2 --observer-reversal-zeta 0.8, "
                "every dev task, 3 seeds × 30 trials, against noilc_dev_observer_zeta12 (the "
                "rule, set before the run: no seed diverges, at least 11 of 14 repeatable tasks "
                "within 1.5x of the oracle, a geometric mean of at most 0.117 mm and at most 4 "
                "tasks above 0.05 above 50 Hz)",
                "chose": "nothing: it does not qualify, 9 tasks above 0.05 against 4 (amp-3mm "
                "0.127), though a geometric mean of 0.103 mm against 0.117 and 11 of 14 within "
                "1.5x on both sides (docs/observer.md)",
                "command": "pneumatic-servo bench --task dev --methods noilc@observer-pd "
                "--observer-zeta 1.2 --observer-reversal-zeta 0.8 --trials 30 --seeds 3 "
                "--workers 2 --out benchmarks/figures --name noilc_dev_observer_reversal "
                "--no-progress",
                "command_source": _bench_argv("noilc_dev_observer_reversal"),
                "tasks": list(DEV_16),
                "tasks_source": _tasks_of("noilc_dev_observer_reversal"),
                "figures": _dev_check("noilc_dev_observer_reversal", 13_297_680, "48 rows"),
            },
            *(
                {
                    "kind": "check",
                    "name": f"{label} under the observer loop's NOILC, default task, fresh seeds",
                    "what": "noilc@observer-pd with --observer-zeta 1.2"
                    f"{flags}, seeds 3-5 × 30 trials: the damping bump at the reversals "
                    "against ζ 1.2 alone on the same seeds (the rule, set before the runs: the "
                    "bump goes to a dev-suite check if its non-repeatable part over trials "
                    "26-30 and its trial-30 mean are at most ζ 1.2's and every seed at most "
                    "0.05 above 50 Hz)",
                    "chose": chose,
                    "command": "pneumatic-servo bench --task default --methods "
                    "noilc@observer-pd --trials 30 --seed-start 3 --seeds 3 --workers 1 --out "
                    f"benchmarks/figures --no-progress --observer-zeta 1.2{flags} --name {run}",
                    "command_source": _bench_argv(run),
                    "tasks": ["default"],
                    "tasks_source": _tasks_of(run),
                    "figures": _dev_check(run, 1_140_480, "3 rows"),
                }
                for run, label, flags, chose in (
                    (
                        "noilc_observer_zeta12_fresh",
                        "ζ 1.2 alone",
                        "",
                        "nothing (the bump's reference): non-repeatable 0.039 mm, trial 30 0.086",
                    ),
                    (
                        "noilc_observer_reversal_fresh",
                        "the damping bump at the reversals (Δζ 0.8)",
                        " --observer-reversal-zeta 0.8",
                        "the dev-suite check of the bump: non-repeatable 0.036 mm, trial 30 "
                        "0.085, at most 0.043 above 50 Hz",
                    ),
                    (
                        "noilc_observer_window_fresh",
                        "the damping bump gated to 80 ms around each reversal",
                        " --observer-reversal-zeta 0.8 --observer-reversal-window 0.08",
                        "nothing: it fails the rule, trial 30 0.0864 mm against 0.0862 for ζ 1.2 "
                        "alone (non-repeatable 0.0386 against 0.0390); no other window tried",
                    ),
                )
            ),
            {
                "kind": "check",
                "name": "every row of the observer loop with ζ 1.2, default task, 100 trials",
                "what": "observer-pd, q-ilc@observer-pd, noilc@observer-pd and "
                "wilc-tf@observer-pd with --observer-zeta 1.2, 3 seeds × 100 trials, against "
                "the committed observer and noilc_force rows",
                "chose": "nothing (set up to report): every learner lower at trials 30 and 100, "
                "none diverging, NOILC's non-repeatable part over trials 96-100 0.033 mm, every "
                "row at most 0.044 above 50 Hz (docs/observer.md)",
                "command": "pneumatic-servo bench --task default --methods "
                "observer-pd,q-ilc@observer-pd,noilc@observer-pd,wilc-tf@observer-pd "
                "--observer-zeta 1.2 --trials 100 --seeds 3 --workers 2 --out benchmarks/figures "
                "--name observer_zeta12 --no-progress",
                "command_source": _bench_argv("observer_zeta12"),
                "tasks": ["default"],
                "tasks_source": _tasks_of("observer_zeta12"),
                "figures": _dev_check("observer_zeta12", 10_225_920, "12 rows"),
            },
            {
                "kind": "check",
                "name": "the observer loop's damping ζ 1.2 under its NOILC, every dev task",
                "what": "noilc@observer-pd with --observer-zeta 1.2, every dev task, 3 seeds × 30 "
                "trials, against noilc_dev_loop_model's observer rows (the rule, set before the "
                "run: no seed diverges, at least 9 of the 14 repeatable tasks within 1.5x of the "
                "observer loop's noise-aware oracle, a geometric mean of trial 30 over them of at "
                "most 0.142 mm)",
                "chose": "nothing yet: ζ 1.2 qualifies (no seed diverges, 11 of 14 within 1.5x, "
                "a geometric mean of 0.117 mm; 4 tasks above 0.05 above 50 Hz against 2, which "
                "the rule did not read), but the default stays 0.8 until every committed table "
                "of the observer loop is re-run with it (docs/observer.md)",
                "command": "pneumatic-servo bench --task dev --methods noilc@observer-pd "
                "--observer-zeta 1.2 --trials 30 --seeds 3 --workers 2 --out benchmarks/figures "
                "--name noilc_dev_observer_zeta12 --no-progress",
                "command_source": _bench_argv("noilc_dev_observer_zeta12"),
                "tasks": list(DEV_16),
                "tasks_source": _tasks_of("noilc_dev_observer_zeta12"),
                "figures": _dev_check("noilc_dev_observer_zeta12", 13_297_680, "48 rows"),
            },
            *(
                {
                    "kind": "check",
                    "name": f"the observer loop's {label} under its NOILC, default task",
                    "what": f"noilc@observer-pd with {flags}, 3 seeds × 30 trials, against "
                    "noilc_default30's row: can a loop setting lower the non-repeatable error "
                    "the learned profile leaves (the rule, set before the run: a setting goes "
                    "to a dev-suite check if its trials 26-30 non-repeatable part is at most "
                    "0.045 mm, its trial-30 mean at most 0.113 and every seed at most 0.05 "
                    "above 50 Hz; of two that pass, the lower trial-30 mean)",
                    "chose": chose,
                    "command": "pneumatic-servo bench --task default --methods "
                    "noilc@observer-pd --trials 30 --seeds 3 --workers 1 --out "
                    f"benchmarks/figures --no-progress {flags} --name {run}",
                    "command_source": _bench_argv(run),
                    "tasks": ["default"],
                    "tasks_source": _tasks_of(run),
                    "figures": _dev_check(run, 1_140_480, "3 rows"),
                }
                for run, label, flags, chose in (
                    (
                        "noilc_observer_comp05",
                        "friction compensation α 0.5",
                        "--observer-compensation 0.5",
                        "nothing: it passes (non-repeatable 0.044 mm, trial 30 0.093) but ζ 1.2 "
                        "has the lower trial-30 mean",
                    ),
                    (
                        "noilc_observer_zeta12",
                        "damping ζ 1.2",
                        "--observer-zeta 1.2",
                        "the dev-suite check of ζ 1.2 (non-repeatable 0.043 mm, trial 30 0.091)",
                    ),
                    (
                        "noilc_observer_comp05_zeta12",
                        "α 0.5 with ζ 1.2",
                        "--observer-compensation 0.5 --observer-zeta 1.2",
                        "nothing: non-repeatable 0.056 mm, over the rule's 0.045",
                    ),
                )
            ),
            {
                "kind": "sweep",
                "name": "the observer loop's filter settings under its NOILC, seed-0 probes",
                "what": "pneumatic-servo diagnose of noilc@observer-pd on the default task, seed "
                "0, 30 trials and 8 replicas, at ζ 1.2 and other settings of the filter (q_d, the "
                "friction compensation α, the time-varying filter, the demand filter; the cases "
                "of FILTER_PROBES in benchmarks/readme.py, at 35590a0 and b9a977f)",
                "chose": "q_d 30 for the default-task check below, the largest value whose seed 0 "
                "stayed within 0.05 above 50 Hz (docs/observer.md)",
                "command": "pneumatic-servo diagnose --method noilc@observer-pd --task default "
                "--trials 30 --seed 0 --observer-zeta 1.2 SETTINGS --out "
                "benchmarks/figures/diagnostics_filter/CASE",
                "where": "benchmarks/readme.py, FILTER_PROBES: each case's settings",
                "tasks": ["default"],
                "figures": [
                    rec(
                        f"{case}: {part.replace('_', ' ')}",
                        steps,
                        f"benchmarks/figures/diagnostics_filter/{case}/"
                        "diagnosis_default_noilc@observer-pd.json",
                        part,
                    )
                    for case in _FILTER_PROBES
                    for part, steps in (
                        ("tuning_steps", 260_160),
                        ("eval_steps", 120_000),
                        ("replica_steps", 32_000),
                    )
                ],
            },
            {
                "kind": "check",
                "name": "the filter's intensity q_d 30 with ζ 1.2 under the observer loop's "
                "NOILC, default task",
                "what": "noilc@observer-pd with --observer-zeta 1.2 --observer-q-d 30, 3 seeds × "
                "30 trials, against noilc_observer_zeta12 (the rule, set before the run: it goes "
                "to a dev-suite check if its trial-30 mean is at most 0.091 mm, its trials 26-30 "
                "non-repeatable part at most 0.043 mm and every seed at most 0.05 above 50 Hz)",
                "chose": "the dev-suite check of q_d 30: trial 30 0.081 mm, non-repeatable 0.039, "
                "at most 0.047 above 50 Hz",
                "command": "pneumatic-servo bench --task default --methods noilc@observer-pd "
                "--trials 30 --seeds 3 --workers 1 --out benchmarks/figures --no-progress "
                "--observer-zeta 1.2 --observer-q-d 30 --name noilc_observer_zeta12_qd30",
                "command_source": _bench_argv("noilc_observer_zeta12_qd30"),
                "tasks": ["default"],
                "tasks_source": _tasks_of("noilc_observer_zeta12_qd30"),
                "figures": _dev_check("noilc_observer_zeta12_qd30", 1_140_480, "3 rows"),
            },
            {
                "kind": "check",
                "name": "the filter's intensity q_d 30 with ζ 1.2 under the observer loop's "
                "NOILC, every dev task",
                "what": "noilc@observer-pd with --observer-zeta 1.2 --observer-q-d 30, every dev "
                "task, 3 seeds × 30 trials, against noilc_dev_observer_zeta12 (the rule, set "
                "before the run: no seed diverges, at least 11 of 14 repeatable tasks within "
                "1.5x of the oracle, a geometric mean of at most 0.117 mm and at most 4 tasks "
                "above 0.05 above 50 Hz)",
                "chose": "nothing: it does not qualify, 9 tasks above 0.05 against 4 and 10 of 14 "
                "within 1.5x against 11, at a geometric mean of 0.113 mm against 0.117 "
                "(docs/observer.md)",
                "command": "pneumatic-servo bench --task dev --methods noilc@observer-pd "
                "--observer-zeta 1.2 --observer-q-d 30 --trials 30 --seeds 3 --workers 2 --out "
                "benchmarks/figures --name noilc_dev_observer_zeta12_qd30 --no-progress",
                "command_source": _bench_argv("noilc_dev_observer_zeta12_qd30"),
                "tasks": list(DEV_16),
                "tasks_source": _tasks_of("noilc_dev_observer_zeta12_qd30"),
                "figures": _dev_check("noilc_dev_observer_zeta12_qd30", 13_297_680, "48 rows"),
            },
            {
                "kind": "check",
                "name": "the faster filter where the valve and the command allow it, under the "
                "observer loop's NOILC at ζ 1.2, every dev task",
                "what": "noilc@observer-pd with --observer-zeta 1.2 --observer-fast-q-d 30 (the "
                "hf target 0.045, the option's default), every dev task, 3 seeds × 30 trials, "
                "against noilc_dev_observer_zeta12; stopped part-way and resumed",
                "chose": "nothing: the rule picked q_d 30 on none of the 48 units (31 had their "
                "bandwidths scaled by the lag identification, the other 17 paid one loop-alone "
                "trial and were at 0.046-0.105 above 50 Hz), so every learning curve is ζ 1.2's "
                "bit for bit (docs/observer.md)",
                "command": "pneumatic-servo bench --task dev --methods noilc@observer-pd "
                "--observer-zeta 1.2 --observer-fast-q-d 30 --trials 30 --seeds 3 --workers 2 "
                "--out benchmarks/figures --name noilc_dev_observer_zeta12_fast --no-progress",
                "command_source": {
                    "file": "benchmarks/figures/noilc_dev_observer_zeta12_fast/results.json",
                    "path": "meta.resumed_from_argv",
                    "prefix": "pneumatic-servo bench",
                },
                "tasks": list(DEV_16),
                "tasks_source": _tasks_of("noilc_dev_observer_zeta12_fast"),
                "figures": _dev_check("noilc_dev_observer_zeta12_fast", 13_338_680, "48 rows"),
            },
            *(
                {
                    "kind": "check",
                    "name": f"the observer loop's NOILC {label}, default task, fresh seeds 6-11",
                    "what": f"noilc@observer-pd{' with ' + flags.strip() if flags else ''}, "
                    "seeds 6-11 × 30 trials, set up to report only, beside the defaults and ζ 1.2 "
                    "alone on the same seeds",
                    "chose": chose,
                    "command": "pneumatic-servo bench --task default --methods "
                    "noilc@observer-pd --trials 30 --seed-start 6 --seeds 6 --workers 2 --out "
                    f"benchmarks/figures --no-progress{flags} --name {run}",
                    "command_source": _bench_argv(run),
                    "tasks": ["default"],
                    "tasks_source": _tasks_of(run),
                    "figures": _dev_check(run, 2_280_960, "6 rows"),
                }
                for run, label, flags, chose in (
                    (
                        "noilc_observer_fresh6",
                        "at the defaults",
                        "",
                        "nothing (a report): trial 30 0.088 mm, non-repeatable 0.042",
                    ),
                    (
                        "noilc_observer_zeta12_fresh6",
                        "at ζ 1.2",
                        " --observer-zeta 1.2",
                        "nothing (a report): trial 30 0.087 mm, non-repeatable 0.044, level with "
                        "the defaults",
                    ),
                    (
                        "noilc_observer_zeta12_qd30_fresh6",
                        "at ζ 1.2 and q_d 30",
                        " --observer-zeta 1.2 --observer-q-d 30",
                        "nothing (a report): trial 30 0.077 mm, non-repeatable 0.038, every seed "
                        "at most 0.088 at trial 10 and 0.048 above 50 Hz",
                    ),
                )
            ),
            *(
                {
                    "kind": "check",
                    "name": f"NOILC's Q-filter cut-off {cut} Hz on the observer loop at ζ 1.2, "
                    "default task",
                    "what": f"noilc@observer-pd with --observer-zeta 1.2 and a {cut} Hz "
                    "cut-off, 3 seeds × 30 trials, against noilc_observer_zeta12 (the rule, set "
                    "before the runs: a cut-off goes to a dev-suite check if its trial-30 mean "
                    "is at most 0.091 mm, its trials 26-30 non-repeatable part at most 0.045 mm "
                    "and every seed at most 0.05 above 50 Hz; of two that pass, the lower "
                    "trial-30 mean)",
                    "chose": chose,
                    "command": "pneumatic-servo bench --task default --methods "
                    "noilc@observer-pd --trials 30 --seeds 3 --workers 1 --out "
                    "benchmarks/figures --no-progress --observer-zeta 1.2 "
                    f"--noilc@observer-pd.noilc-cutoff {cut} --name "
                    f"noilc_observer_zeta12_cutoff{cut}",
                    "command_source": _bench_argv(f"noilc_observer_zeta12_cutoff{cut}"),
                    "tasks": ["default"],
                    "tasks_source": _tasks_of(f"noilc_observer_zeta12_cutoff{cut}"),
                    "figures": _dev_check(
                        f"noilc_observer_zeta12_cutoff{cut}", 1_140_480, "3 rows"
                    ),
                }
                for cut, chose in (
                    (
                        "30",
                        "nothing: non-repeatable 0.067 mm, over the rule's 0.045 (repeatable "
                        "0.065, trial 30 0.088)",
                    ),
                    (
                        "40",
                        "nothing: non-repeatable 0.083 mm and trial 30 0.103, over the rule",
                    ),
                )
            ),
            *(
                _noilc_check(run, label, steps, setting, NOILC_IDENTIFIED)
                for run, label, steps, setting in (
                    ("noilc_default30", "the defaults", 2_316_720, None),
                    ("noilc_decay0", "k0 = 0", 2_316_720, ("decay", "0")),
                    ("noilc_decay3", "k0 = 3", 2_316_720, ("decay", "3")),
                    ("noilc_decay10", "k0 = 10", 2_316_720, ("decay", "10")),
                    ("noilc_force_cutoff10", "a 10 Hz cut-off", 1_152_240, ("cutoff", "10")),
                    ("noilc_force_cutoff40", "a 40 Hz cut-off", 1_152_240, ("cutoff", "40")),
                )
            ),
        ],
    },
    {
        "method": "wilc",
        "rows": "wilc-paper (wilc@fuzzy-pd), wilc-force (wilc@force-pd)",
        "budgets": [
            budget("wilc-paper", 108_000, [["Ziegler-Nichols scan (memoized)", 108_000]]),
            budget(
                "wilc-force",
                128_080,
                [
                    ["Ziegler-Nichols scan (memoized)", 108_000],
                    ["identification experiments (memoized)", 20_080],
                ],
            ),
        ],
        "defaults": [
            ("the learning law u^l += α W*(u^f)", "from the paper, eq.(5)"),
            ("α = 1", "from the paper, eq.(18) (fastest at α = 1)"),
            (
                "W* keeps A_8 (eight levels)",
                "from the paper, §4; the linear analysis (python -m agents.analysis.frequency, "
                "no env steps) gives 8 as the shallowest safe level at 1 kHz",
            ),
            ("db4", "hand-chosen, no sweep recorded"),
            ("trial 1 on the ZN-PID", "from the paper (its Remark 4)"),
            (
                "swt, slope-reflect: besides the closed-loop run below, the open-loop table",
                "measured on signals alone, no env steps (docs/design.md, Open loop)",
            ),
        ],
        "runs": [
            {
                "kind": "sweep",
                "name": "W*'s boundary mode, closed loop",
                "what": "2 transforms × 5 modes, WILC with the paper's rules, 3 seeds, best "
                "trial and trials 9–12",
                "chose": "swt, slope-reflect (with the open-loop table)",
                "command": None,
                "where": "docs/design.md, Closed loop (WILC); one-off scripts, not kept; the "
                "ZN scans are not counted here",
                "tasks": ["default"],
                "figures": [
                    comp(
                        "10 settings × 3 seeds × 12 trials",
                        1_440_000,
                        f(10, "settings (2 transforms × 5 modes)"),
                        f(3, "seeds"),
                        f(12, "trials"),
                        _samples_default(),
                        at_least=True,
                    )
                ],
            },
            {
                "kind": "check",
                "name": "the level in the time domain",
                "what": "WILC at levels 6, 7, 8, α = 1, one seed, 25 trials",
                "chose": "nothing: level 6 diverges, 7 and 8 converge (8 is the paper's)",
                "command": None,
                "where": "docs/design.md, Choosing the wavelet level from the plant; not kept",
                "tasks": ["default"],
                "figures": [
                    comp(
                        "3 levels × 25 trials",
                        300_000,
                        f(3, "levels"),
                        f(25, "trials"),
                        _samples_default(),
                        at_least=True,
                    )
                ],
            },
            {
                "kind": "check",
                "name": "the level on the smooth kernel",
                "what": "WILC at levels 6, 7, 8 on a 1 mm sine about mid-stroke",
                "chose": "nothing (level 6 grows again after trial 4, 7 creeps up, 8 converges)",
                "command": None,
                "where": "docs/design.md, Choosing the wavelet level from the plant; trial "
                "count not recorded",
                "tasks": ["smooth kernel, 1 mm sine"],
                "figures": [],
            },
            {
                "kind": "check",
                "name": "the paper's α sweep",
                "what": "α ∈ {0.1, 0.3, 0.6, 1, 1.4, 1.8} × the GA's rules and the paper's "
                "rules, 10 trials",
                "chose": "nothing: α = 1 (the paper's) learns fastest here too",
                "command": "python -m benchmarks.paper_figures --out benchmarks/figures/paper",
                "record": f"`{PAPER_FIGURES}`",
                "tasks": ["default"],
                "figures": [
                    comp(
                        "2 rule sets × 6 values of α × 10 trials",
                        480_000,
                        f(2, "rule sets"),
                        f(6, "values of α", file=PAPER_FIGURES, path="alphas", agg="len"),
                        f(10, "trials", file=PAPER_FIGURES, path="settings.trials"),
                        _samples_default(),
                    )
                ],
            },
        ],
    },
    {
        "method": "wilc-ga",
        "budgets": [budget("wilc-ga", 3_628_000, [["Ziegler-Nichols scan (memoized)", 108_000]])],
        "defaults": [
            (
                "the GA: fitness the minimum RMS over k trials, 3 scaling factors and 3 "
                "deforming coefficients, SF ∈ [0.1, 1], DC ∈ [0.5, 0.999]",
                "from the paper, eq.(22)–(23)",
            ),
            ("5 generations", "from the paper, §4 (eq.(24) after 5 generations)"),
            ("population 20, k = 8 trials", "hand-chosen, no sweep recorded"),
            ("α, W*, trial 1", "as wilc"),
        ],
        "runs": [
            {
                "kind": "check",
                "name": "the paper's GA, regenerated",
                "what": "5 generations × 20 × 8 trials, with its ZN scan",
                "chose": "nothing (a reproduction of the paper's §4)",
                "command": "python -m benchmarks.paper_figures --out benchmarks/figures/paper",
                "record": f"`{PAPER_FIGURES}`",
                "tasks": ["default"],
                "figures": [
                    rec("the GA's env steps", 3_520_000, PAPER_FIGURES, "ga.env_steps"),
                    rec("its ZN scan", 108_000, PAPER_FIGURES, "zn.env_steps"),
                ],
            }
        ],
    },
    {
        "method": "wilc-tf",
        "budgets": [
            budget(
                "wilc-tf",
                128_080,
                [
                    ["Ziegler-Nichols scan (memoized)", 108_000],
                    ["identification experiments (memoized)", 20_080],
                ],
            )
        ],
        "defaults": [("α = 1, A_8, db4, trial 1 on the loop's start-up law", "as wilc")],
        "runs": [
            {
                "kind": "sweep",
                "name": "the finest band J, choosing runs",
                "what": "TF-WILC on the force loop with J = 5, 6, 7, 30 trials",
                "chose": "J = 7 (J = 5 diverges, 6 and 7 converge, 7 lowest)",
                "command": None,
                "where": "agents/ilc/configs.py, TFWILCConfig's docstring; the runs were not "
                "kept (the lifted check below is their record)",
                "tasks": ["default"],
                "figures": [
                    comp(
                        "3 values of J × 30 trials",
                        360_000,
                        f(3, "values of J"),
                        f(30, "trials"),
                        _samples_default(),
                        at_least=True,
                    )
                ],
            },
            {
                "kind": "check",
                "name": "J and the lifted learning operator, 80/250 rad/s loop",
                "what": "ρ and ‖E‖ of W* = A_4…A_8, TF-WILC with J = 5…8 for 30 trials",
                "chose": "nothing new (J = 7 confirmed)",
                "command": LIFTED_CMD,
                "command_source": {"file": LIFTED, "path": "command", "commit": FIRST_FORCE_LOOP},
                "record": f"`{LIFTED}` as committed in {FIRST_FORCE_LOOP}",
                "tasks": ["default"],
                "figures": _lifted(FIRST_FORCE_LOOP),
            },
            {
                "kind": "check",
                "name": "J and the lifted learning operator, 90/350 rad/s loop",
                "what": "the same on the final loop (the current record)",
                "chose": "nothing: J = 7 still the lowest of the converging bands; the operator "
                "check is inconclusive on this loop",
                "command": LIFTED_CMD,
                "command_source": {"file": LIFTED, "path": "command"},
                "tasks": ["default"],
                "figures": _lifted(),
            },
            {
                "kind": "sweep",
                "name": "the gain decay",
                "what": "k0 ∈ {0 (constant α), 3, 5}, 100 trials, on the 80/250 rad/s loop",
                "chose": "decay from trial 3 (constant α crept from 0.11 to 0.14 mm by trial "
                "100; 3 and 5 stayed at 0.11 mm)",
                "command": "pneumatic-servo bench --task default --methods wilc-tf --trials 100 "
                "--tf-alpha-decay K (the seed count not recorded)",
                "where": "TFWILCConfig's docstring and docs/precision.md; the runs were not kept",
                "tasks": ["default"],
                "figures": [
                    comp(
                        "tuning of each run (ZN scan and identification), one seed each",
                        384_240,
                        f(3, "values of k0"),
                        f(
                            128_080,
                            "wilc-tf's tuning steps on the default task",
                            file=QUICK,
                            path="runs[method=wilc-tf,task=default,seed=0].tuning_steps",
                        ),
                        at_least=True,
                    ),
                    comp(
                        "100 trials of each run, one seed each",
                        1_200_000,
                        f(3, "values of k0"),
                        f(100, "trials"),
                        _samples_default(),
                        at_least=True,
                    ),
                ],
            },
            {
                "kind": "check",
                "name": "dev-split check, 80/250 rad/s loop",
                "what": "wilc-tf on every dev task, 3 seeds × 30 trials",
                "chose": "nothing directly",
                "command": "pneumatic-servo bench --task dev --trials 30 --seeds 3 --methods "
                "wilc-tf --workers 1 --out benchmarks/figures --name tf_dev --no-progress",
                "command_source": _bench_argv("tf_dev", FIRST_TF_DEV),
                "record": "`benchmarks/figures/tf_dev/results.json` as committed in "
                f"{FIRST_TF_DEV}",
                "tasks": list(DEV),
                "tasks_source": _tasks_of("tf_dev", FIRST_TF_DEV),
                "figures": _dev_check("tf_dev", 7_737_120, "39 rows", commit=FIRST_TF_DEV),
            },
            {
                "kind": "check",
                "name": "dev-split check, 90/350 rad/s loop",
                "what": "the same on the final loop (the current record)",
                "chose": "nothing: the defaults were fixed before the test split ran",
                "command": "pneumatic-servo bench --task dev --trials 30 --seeds 3 --methods "
                "wilc-tf --workers 1 --out benchmarks/figures --name tf_dev --no-progress",
                "command_source": _bench_argv("tf_dev"),
                "tasks": list(DEV),
                "tasks_source": _tasks_of("tf_dev"),
                "figures": _dev_check("tf_dev", 7_737_120, "39 rows"),
            },
        ],
    },
    {
        "method": "ppo",
        "budgets": [
            ppo_budget(
                "ppo",
                321_056,
                training=301_056,
                evaluation=20_000,
                evaluations=5,
                search=9_364_872,
                before=(8_689_928, 8_388_872),
            )
        ],
        "defaults": [
            (
                "ppo_steps 300 k, an evaluation every 25 trials' worth of steps (the "
                "evaluations are counted in the row's budget; the plants and rollout: the "
                "layout study below)",
                "hand-chosen, no sweep recorded",
            ),
            ("clip 0.2, entropy coefficient 0", "stable-baselines3's defaults, not searched"),
        ],
        "runs": [
            {
                "kind": "sweep",
                "search": "plain",
                "name": "Optuna search, two rungs",
                "what": "lr, horizon, GAE λ, log-std, gSDE, width, activation, rollout, "
                "minibatch, epochs, action repeat, preview: 12 settings × 200 k steps, then the "
                "best 3 × 2 fresh seeds × 1 M steps",
                "chose": "every searched field of PPOConfig (lr 5.57e-5, horizon 0.2 s, GAE "
                "0.98, gSDE, log-std -1.85, 64 × 64 tanh, rollout 256, minibatch 1024, 5 epochs, "
                "no repeat, no preview)",
                "command": "python -m benchmarks.ppo_search --trials 12 --steps 200000 "
                "--eval-trials 10 --workers 2 --refine 3 --refine-steps 1000000 --refine-seeds "
                "2 --out benchmarks/figures/ppo_search",
                "command_source": {
                    "file": SEARCH,
                    "path": "argv",
                    "prefix": "python -m benchmarks.ppo_search",
                },
                "tasks": ["default"],
                "tasks_source": {"file": SEARCH, "path": "task"},
                "config": "PPOConfig",
                "recorded_total": rec(
                    "the search's own total (search.json, training only)",
                    8_388_872,
                    SEARCH,
                    "total_env_steps",
                ),
                "figures": [
                    rec(
                        "training, first rung (12 trials, the pruned one to its stop)",
                        2_375_944,
                        SEARCH,
                        "search_env_steps",
                    ),
                    rec(
                        "training, second rung (3 settings × 2 seeds)",
                        6_012_928,
                        SEARCH,
                        "refine.env_steps",
                    ),
                    comp(
                        "evaluation episodes, first rung (not counted by the committed search)",
                        328_000,
                        f(82, "evaluations", file=SEARCH, path="trials[*].curve", agg="len_sum"),
                        f(1, "trial each (no trial memory)"),
                        _samples_default(),
                    ),
                    comp(
                        "evaluation episodes, second rung (not counted by the committed search)",
                        648_000,
                        f(
                            162,
                            "evaluations",
                            file=SEARCH,
                            path="refine.runs[*].curve",
                            agg="len_sum",
                        ),
                        f(1, "trial each (no trial memory)"),
                        _samples_default(),
                    ),
                ],
            },
            {
                "kind": "check",
                "name": "the search again, on the measured RMS",
                "what": "the same command selecting on the measured RMS: 12 settings × 200 k "
                "steps, the best 3 retrained on 2 fresh seeds × 1 M steps; its two workers drew "
                "other settings than the committed search",
                "chose": "nothing: its second rung's best (lr 8.5e-5, log-std -2.30, relu, "
                "rollout 512, minibatch 256, preview 0.05 s) reached 8.21 mm mean, the "
                "defaults 3.22 mm in theirs; a pick replaces the defaults only when it beats them",
                "command": "python -m benchmarks.ppo_search --trials 12 --steps 200000 "
                "--eval-trials 10 --workers 2 --refine 3 --refine-steps 1000000 --refine-seeds "
                "2 --out benchmarks/figures/ppo_search_meas",
                "command_source": {
                    "file": SEARCH_MEAS,
                    "path": "argv",
                    "prefix": "python -m benchmarks.ppo_search",
                },
                "tasks": ["default"],
                "tasks_source": {"file": SEARCH_MEAS, "path": "task"},
                "figures": [
                    rec(
                        "first rung: 12 trials with their evaluation trials",
                        2_398_240,
                        SEARCH_MEAS,
                        "search_env_steps",
                    ),
                    rec(
                        "second rung: 3 settings × 2 seeds × 1 M steps with their evaluation "
                        "trials",
                        6_689_600,
                        SEARCH_MEAS,
                        "refine.env_steps",
                    ),
                ],
            },
            {
                "kind": "sweep",
                "name": "training layout study",
                "what": "plants, rollout and staggered trials with the searched settings "
                "otherwise: 5 layouts × 3 seeds × 1 M steps",
                "chose": "ppo_envs 128, ppo_rollout 128, ppo_stagger on: 3.42 mm true RMS after "
                "1 M steps against 9.53 mm for the search's 8 plants in phase",
                "command": "python -m benchmarks.ppo_layout --layouts "
                "8x256,64x256,64x256s,128x128s,256x128s --seeds 3 --steps 1000000 "
                "--eval-trials 50 --workers 2 --out benchmarks/figures/ppo_layout",
                "command_source": {
                    "file": LAYOUT,
                    "path": "argv",
                    "prefix": "python -m benchmarks.ppo_layout",
                },
                "tasks": ["default"],
                "figures": [
                    rec("training, 15 runs", 15_194_112, LAYOUT, "env_steps.training"),
                    rec("their evaluation trials", 420_000, LAYOUT, "env_steps.evaluation"),
                    rec(
                        "the report's fresh trials of each trained policy (3 each)",
                        180_000,
                        LAYOUT,
                        "env_steps.report",
                    ),
                ],
            },
        ],
    },
    {
        "method": "ppo-lagrangian",
        "budgets": [
            {
                "row": "ppo-lagrangian (safe_rl_shaped, seed 0)",
                "steps": 1_049_472,
                "note": "not a default row (no quick-run figure): its run on the default task "
                "with --limits max_speed=0.25 and --ppo-steps 1000000",
                "sources": [
                    {
                        "file": SAFE_RL_SHAPED,
                        "path": "runs[method=ppo-lagrangian,task=default,seed=0].tuning_steps",
                        "agg": "one",
                    }
                ],
            }
        ],
        "defaults": [
            ("its PPO hyperparameters", "plain PPO's (its search); none of its own"),
            (
                "the limits of the measured cost",
                "the datasheet's ratings; the impact energy left out (no mass is rated)",
            ),
        ],
        "runs": [
            {
                "kind": "sweep",
                "name": "dual ascent, η = 0.05 from λ = 0",
                "what": "PPO-Lagrangian with dual ascent beside plain PPO and three loops, "
                "--limits max_speed=0.25, 1 M steps, 3 seeds",
                "chose": "away from dual ascent: λ rose to 254–304, the policy chattered (0.81 "
                "above 50 Hz) and ended at 22.7 mm against plain PPO's 9.5 mm",
                "command": "pneumatic-servo bench --methods zn-pid,q-ilc-force,wilc-tf,ppo,"
                "ppo-lagrangian --limits max_speed=0.25 --ppo-steps 1000000 --seeds 3 "
                "--trials 10 --workers 2 --out benchmarks/figures --name safe_rl --no-progress",
                "tasks": ["default"],
                "figures": [
                    rec(
                        "the ppo-lagrangian rows, 3 seeds (training, evaluation trials and the "
                        "10 evaluation trials of the benchmark)",
                        3_268_416,
                        SAFE_RL,
                        "runs[method=ppo-lagrangian].total_steps",
                        "sum",
                    )
                ],
            },
            {
                "kind": "sweep",
                "name": "a fixed penalty, λ = 2",
                "what": "PPO-Lagrangian with η = 0 and λ = 2 (the cost-shaped reward), the same "
                "limits, steps and seeds",
                "chose": "the defaults (η = 0, λ = 2): 7.4 mm and 296 violations per trial "
                "against dual ascent's 22.7 mm and 346",
                "command": "pneumatic-servo bench --methods ppo-lagrangian --ppo-cost-lr 0 "
                "--ppo-cost-penalty 2 --limits max_speed=0.25 --ppo-steps 1000000 --seeds 3 "
                "--trials 10 --workers 1 --out benchmarks/figures --name safe_rl_shaped "
                "--no-progress",
                "tasks": ["default"],
                "figures": [
                    rec(
                        "the ppo-lagrangian rows, 3 seeds",
                        3_268_416,
                        SAFE_RL_SHAPED,
                        "runs[method=ppo-lagrangian].total_steps",
                        "sum",
                    )
                ],
            },
        ],
    },
    {
        "method": "ppo-residual",
        "budgets": [
            ppo_budget(
                "ppo-residual",
                455_280,
                training=307_200,
                evaluation=20_000,
                evaluations=5,
                search=2_486_656,
                before=(2_393_776, 1_958_496),
                base=128_080,
                charged=[
                    ["Ziegler-Nichols scan (memoized)", 108_000],
                    ["identification experiments (memoized)", 20_080],
                ],
            )
        ],
        "defaults": [
            (
                "residual scale 0.2, the force loop as the base",
                "hand-chosen (the base: the search ran on it); not searched",
            ),
            ("ppo-residual@fuzzy-pd", "keeps these settings; not searched on that base"),
            ("the fields the search did not cover", "as ppo"),
        ],
        "runs": [
            {
                "kind": "sweep",
                "search": "residual",
                "name": "Optuna search on the force loop, one rung",
                "what": "the same space, 12 settings × 200 k steps, the residual on force-pd",
                "chose": "PPOResidualConfig's defaults (lr 5.2e-4, horizon 0.1 s, GAE 0.9, "
                "log-std -0.62, 256 × 256 relu, rollout 512, repeat 5, preview 0.05 s)",
                "command": "python -m benchmarks.ppo_search --trials 12 --steps 200000 "
                "--eval-trials 10 --workers 2 --residual-base force-pd --out "
                "benchmarks/figures/ppo_search_residual_force",
                "command_source": {
                    "file": SEARCH_RES,
                    "path": "argv",
                    "prefix": "python -m benchmarks.ppo_search",
                },
                "tasks": ["default"],
                "tasks_source": {"file": SEARCH_RES, "path": "task"},
                "config": "PPOResidualConfig",
                "recorded_total": rec(
                    "the search's own total (search.json, training only)",
                    1_958_496,
                    SEARCH_RES,
                    "total_env_steps",
                ),
                "figures": [
                    rec(
                        "training (12 trials, the 4 pruned ones to their stop)",
                        1_958_496,
                        SEARCH_RES,
                        "trials[*].env_steps",
                        "sum",
                    ),
                    comp(
                        "evaluation episodes (not counted by the committed search)",
                        272_000,
                        f(
                            68,
                            "evaluations",
                            file=SEARCH_RES,
                            path="trials[*].curve",
                            agg="len_sum",
                        ),
                        f(1, "trial each (no trial memory)"),
                        _samples_default(),
                    ),
                    comp(
                        "force-pd base builds, one per worker process (not counted by the "
                        "committed search)",
                        256_160,
                        f(2, "worker processes", file=SEARCH_RES, path="argv.7"),
                        f(
                            128_080,
                            "force-pd's tuning steps on the default task, seed 0",
                            file=QUICK,
                            path="runs[method=force-pd,task=default,seed=0].tuning_steps",
                        ),
                    ),
                ],
            },
            {
                "kind": "check",
                "name": "the search again, on the measured RMS, with a second rung",
                "what": "the same 12 settings × 200 k steps selecting on the measured RMS (its "
                "best: lr 1.6e-4, horizon 0.5 s, log-std -1.68, repeat 1, at 0.146 mm), then "
                "its 2 best distinct settings retrained on 2 fresh seeds × 1 M steps",
                "chose": "the defaults again: mean 0.128 mm (0.127, 0.129) in the second rung "
                "against 0.156 mm (0.161, 0.151) for the first rung's best",
                "command": "python -m benchmarks.ppo_search --trials 12 --steps 200000 "
                "--eval-trials 10 --workers 2 --residual-base force-pd --refine 2 "
                "--refine-steps 1000000 --refine-seeds 2 --out "
                "benchmarks/figures/ppo_search_residual_force_meas",
                "command_source": {
                    "file": SEARCH_RES_MEAS,
                    "path": "argv",
                    "prefix": "python -m benchmarks.ppo_search",
                },
                "tasks": ["default"],
                "tasks_source": {"file": SEARCH_RES_MEAS, "path": "task"},
                "figures": [
                    rec(
                        "first rung: 12 trials with their evaluation trials and base builds",
                        2_481_896,
                        SEARCH_RES_MEAS,
                        "search_env_steps",
                    ),
                    rec(
                        "second rung: 2 settings × 2 seeds × 1 M steps with their evaluation "
                        "trials and base builds",
                        4_958_400,
                        SEARCH_RES_MEAS,
                        "refine.env_steps",
                    ),
                ],
            },
            {
                "kind": "check",
                "name": "a residual on a frozen ILC",
                "what": "the residual row's settings with --rl-base-ilc noilc (the loop plus "
                "the feedforward noilc learns on it in 30 trials, frozen), on the force and "
                "observer loops, 5 seeds × 1 M steps, beside each loop and each ILC row",
                "chose": "nothing: both end above their ILC rows (0.129 against 0.088 mm, 0.173 "
                "against 0.104) and chatter (0.156, 0.112 above 50 Hz); rl_base_ilc stays none",
                "command": "pneumatic-servo bench --task default --methods "
                "observer-pd,noilc@observer-pd,ppo-residual@observer-pd,force-pd,noilc@force-pd,"
                "ppo-residual --ppo-residual@observer-pd.rl-base-ilc noilc --ppo-residual.rl-base-"
                "ilc noilc --ppo-steps 1000000 --trials 30 --seeds 5 --workers 2 --out "
                "benchmarks/figures --name rl_residual_ilc --no-progress",
                "command_source": _bench_argv("rl_residual_ilc"),
                "tasks": ["default"],
                "tasks_source": _tasks_of("rl_residual_ilc"),
                "figures": _dev_check("rl_residual_ilc", 21_778_800, "30 rows"),
            },
            {
                "kind": "check",
                "name": "a residual on a frozen ILC, less exploration",
                "what": "the same two residual rows with --ppo-log-std-init -3, 2 seeds × 1 M "
                "steps",
                "chose": "the log-std of the 5-seed observer-loop run rl_residual_ilc_observer "
                "(no default changed): both loops end below their ILC rows (0.070/0.073 against "
                "0.094/0.094 mm, 0.099/0.095 against 0.117/0.130), the observer loop's command "
                "within 0.05 above 50 Hz",
                "command": "pneumatic-servo bench --task default --methods "
                "ppo-residual@observer-pd,ppo-residual --ppo-residual@observer-pd.rl-base-ilc "
                "noilc --ppo-residual.rl-base-ilc noilc --ppo-log-std-init -3 --ppo-steps "
                "1000000 --trials 30 --seeds 2 --workers 2 --out benchmarks/figures --name "
                "rl_residual_ilc_logstd3 --no-progress",
                "command_source": _bench_argv("rl_residual_ilc_logstd3"),
                "tasks": ["default"],
                "tasks_source": _tasks_of("rl_residual_ilc_logstd3"),
                "figures": _dev_check("rl_residual_ilc_logstd3", 6_198_560, "4 rows"),
            },
            {
                "kind": "check",
                "name": "a residual on a frozen ILC, less exploration, 5 seeds",
                "what": "ppo-residual@observer-pd on a frozen noilc with --ppo-log-std-init -3, "
                "5 seeds × 1 M steps, beside observer-pd and noilc@observer-pd",
                "chose": "nothing: no default changed (rl_base_ilc stays none, the log-std as "
                "searched); every seed within 0.10 mm and 0.05 above 50 Hz (docs/rl.md)",
                "command": "pneumatic-servo bench --task default --methods "
                "observer-pd,noilc@observer-pd,ppo-residual@observer-pd "
                "--ppo-residual@observer-pd.rl-base-ilc noilc --ppo-log-std-init -3 --ppo-steps "
                "1000000 --trials 30 --seeds 5 --workers 2 --out benchmarks/figures --name "
                "rl_residual_ilc_observer --no-progress",
                "command_source": _bench_argv("rl_residual_ilc_observer"),
                "tasks": ["default"],
                "tasks_source": _tasks_of("rl_residual_ilc_observer"),
                "figures": _dev_check("rl_residual_ilc_observer", 10_920_000, "15 rows"),
            },
            {
                "kind": "sweep",
                "name": "a valve-safe residual on a frozen ILC, force loop",
                "what": "ppo-residual on a frozen noilc with --ppo-log-std-init -3 (0.070 and "
                "0.073 mm with 0.062 and 0.058 above 50 Hz) and one of --rl-action-tau 0.005, "
                "--rl-action-tau 0.01 or --rl-residual-scale 0.1: 2 seeds × 1 M steps each",
                "chose": "--rl-residual-scale 0.1 for the 5-seed check below, by the rule set "
                "before the runs: of the settings within 0.05 above 50 Hz on both seeds, the "
                "lowest mean trial-30 RMS (0.081 mm, at 0.049; the filters 0.102 and 0.090 mm)",
                "command": "pneumatic-servo bench --task default --methods ppo-residual "
                "--ppo-residual.rl-base-ilc noilc OPTION --ppo-log-std-init -3 --ppo-steps "
                "1000000 --trials 30 --seeds 2 --workers 2 --out benchmarks/figures --name RUN "
                "--no-progress",
                "tasks": ["default"],
                "figures": [
                    rec(
                        f"{opt}: 2 seeds",
                        3_095_200,
                        f"benchmarks/figures/rl_residual_ilc_force_{run}/results.json",
                        "runs[*].total_steps",
                        agg="sum",
                    )
                    for opt, run in (
                        ("--ppo-residual.rl-action-tau 0.005", "tau5"),
                        ("--ppo-residual.rl-action-tau 0.01", "tau10"),
                        ("--ppo-residual.rl-residual-scale 0.1", "scale01"),
                    )
                ],
            },
            {
                "kind": "check",
                "name": "a valve-safe residual on a frozen ILC, force loop, 5 seeds",
                "what": "ppo-residual on a frozen noilc with --ppo-log-std-init -3 and "
                "--ppo-residual.rl-residual-scale 0.1, 5 seeds × 1 M steps, beside force-pd "
                "and noilc@force-pd",
                "chose": "nothing: no default changed; every seed within 0.10 mm and below the "
                "ILC, two seeds 0.001 over 0.05 above 50 Hz (docs/rl.md)",
                "command": "pneumatic-servo bench --task default --methods "
                "force-pd,noilc@force-pd,ppo-residual --ppo-residual.rl-base-ilc noilc "
                "--ppo-residual.rl-residual-scale 0.1 --ppo-log-std-init -3 --ppo-steps 1000000 "
                "--trials 30 --seeds 5 --workers 2 --out benchmarks/figures --name "
                "rl_residual_ilc_force --no-progress",
                "command_source": _bench_argv("rl_residual_ilc_force"),
                "tasks": ["default"],
                "tasks_source": _tasks_of("rl_residual_ilc_force"),
                "figures": _dev_check("rl_residual_ilc_force", 10_858_800, "15 rows"),
            },
            {
                "kind": "check",
                "name": "a valve-safe residual on a frozen ILC, force loop, fresh seeds 5-9",
                "what": "the same rows and settings on seeds 5-9 (--seed-start 5)",
                "chose": "nothing: below the ILC on every seed (mean 0.075 against 0.089 mm); "
                "seed 9 at 0.051 above 50 Hz (docs/rl.md)",
                "command": "pneumatic-servo bench --task default --methods "
                "force-pd,noilc@force-pd,ppo-residual --ppo-residual.rl-base-ilc noilc "
                "--ppo-residual.rl-residual-scale 0.1 --ppo-log-std-init -3 --ppo-steps 1000000 "
                "--seed-start 5 --seeds 5 --trials 30 --workers 2 --out benchmarks/figures "
                "--name rl_residual_ilc_force_fresh --no-progress",
                "command_source": _bench_argv("rl_residual_ilc_force_fresh"),
                "tasks": ["default"],
                "tasks_source": _tasks_of("rl_residual_ilc_force_fresh"),
                "figures": _dev_check("rl_residual_ilc_force_fresh", 10_858_800, "15 rows"),
            },
            {
                "kind": "sweep",
                "name": "a valve-safe residual on a frozen ILC, force loop, with a margin",
                "what": "ppo-residual on a frozen noilc with --ppo-log-std-init -3 and "
                "--ppo-residual.rl-residual-scale 0.1 (3 of 10 seeds 0.0008-0.0015 over 0.05 "
                "above 50 Hz) and one of --ppo-residual.rl-action-tau 0.01 or 0.02: 2 seeds × "
                "1 M steps each",
                "chose": "--ppo-residual.rl-action-tau 0.01 for the check on seeds 2-9 below, by "
                "the rule set before the runs: of the settings at most 0.047 above 50 Hz on "
                "both seeds, the lowest mean trial-30 RMS (0.087 mm, at 0.047 and 0.045; "
                "20 ms 0.100 mm)",
                "command": "pneumatic-servo bench --task default --methods ppo-residual "
                "--ppo-residual.rl-base-ilc noilc --ppo-residual.rl-residual-scale 0.1 "
                "--ppo-residual.rl-action-tau TAU --ppo-log-std-init -3 --ppo-steps 1000000 "
                "--trials 30 --seeds 2 --workers 2 --out benchmarks/figures --name RUN "
                "--no-progress",
                "tasks": ["default"],
                "figures": [
                    rec(
                        f"--ppo-residual.rl-action-tau {tau}: 2 seeds",
                        3_095_200,
                        f"benchmarks/figures/rl_residual_ilc_force_scale01_tau{ms}/results.json",
                        "runs[*].total_steps",
                        agg="sum",
                    )
                    for tau, ms in (("0.01", 10), ("0.02", 20))
                ],
            },
            {
                "kind": "check",
                "name": "a valve-safe residual on a frozen ILC, force loop, action low-pass, "
                "seeds 2-9",
                "what": "the chosen settings (range 0.1, a 10 ms action low-pass) on seeds 2-9 "
                "(--seed-start 2), beside force-pd and noilc@force-pd",
                "chose": "nothing: no default changed; every seed within 0.10 mm and 0.05 above "
                "50 Hz (0.079-0.097 mm, 0.044-0.048), 10 of 10 with the design seeds; level "
                "with the ILC (0.086 against 0.087 mm) (docs/rl.md)",
                "command": "pneumatic-servo bench --task default --methods "
                "force-pd,noilc@force-pd,ppo-residual --ppo-residual.rl-base-ilc noilc "
                "--ppo-residual.rl-residual-scale 0.1 --ppo-residual.rl-action-tau 0.01 "
                "--ppo-log-std-init -3 --ppo-steps 1000000 --seed-start 2 --seeds 8 --trials 30 "
                "--workers 2 --out benchmarks/figures --name rl_residual_ilc_force_tau10_fresh "
                "--no-progress",
                "command_source": _bench_argv("rl_residual_ilc_force_tau10_fresh"),
                "tasks": ["default"],
                "tasks_source": _tasks_of("rl_residual_ilc_force_tau10_fresh"),
                "figures": _dev_check("rl_residual_ilc_force_tau10_fresh", 17_374_080, "24 rows"),
            },
            {
                "kind": "check",
                "name": "a valve-safe residual: action low-pass and effort term",
                "what": "the residual row's settings with --rl-action-tau 0.01 or 0.02, or "
                "--rl-du-cost 0.02, 0.1 or 0.5: 2 seeds × 1 M steps each, beside force-pd",
                "chose": "nothing: the command stayed at 0.070-0.077 above 50 Hz (a valve "
                "takes 0.05) and the error rose to 0.140-0.151 mm against 0.128 mm",
                "command": "pneumatic-servo bench --task default --methods force-pd,ppo-residual "
                "OPTION --ppo-steps 1000000 --trials 30 --seeds 2 --workers 2 --out "
                "benchmarks/figures --name RUN --no-progress",
                "tasks": ["default"],
                "figures": [
                    rec(
                        "--rl-action-tau 0.01: the residual and its base, 2 seeds each",
                        3_095_360,
                        "benchmarks/figures/rl_residual_tau10ms/results.json",
                        "runs[*].total_steps",
                        agg="sum",
                    ),
                    rec(
                        "--rl-action-tau 0.02: the residual and its base, 2 seeds each",
                        3_095_360,
                        "benchmarks/figures/rl_residual_tau20ms/results.json",
                        "runs[*].total_steps",
                        agg="sum",
                    ),
                    rec(
                        "--rl-du-cost 0.02: the residual and its base, 2 seeds each",
                        3_095_360,
                        "benchmarks/figures/rl_residual_du002/results.json",
                        "runs[*].total_steps",
                        agg="sum",
                    ),
                    rec(
                        "--rl-du-cost 0.1: the residual and its base, 2 seeds each",
                        3_095_360,
                        "benchmarks/figures/rl_residual_du01/results.json",
                        "runs[*].total_steps",
                        agg="sum",
                    ),
                    rec(
                        "--rl-du-cost 0.5: the residual and its base, 2 seeds each",
                        3_095_360,
                        "benchmarks/figures/rl_residual_du05/results.json",
                        "runs[*].total_steps",
                        agg="sum",
                    ),
                ],
            },
            {
                "kind": "check",
                "name": "a valve-safe residual: range, log-std, a feedforward policy, the demand, "
                "the dead-band fade",
                "what": "the residual row's settings with --rl-residual-scale 0.05 or 0.1, "
                "--ppo-log-std-init -2, --rl-observe reference (alone and with log-std -2), "
                "--rl-residual-into demand at 10 or 20 N, or --force-dead-band-width 0.15, 0.3 "
                "or 1.0 (and 0.3 with range 0.1): 2 seeds × 1 M steps each, beside force-pd",
                "chose": "nothing: the quietest command (0.053 above 50 Hz, range 0.05) lost "
                "most of the accuracy (0.214 mm); the most accurate (0.121 mm, log-std -2) "
                "had 0.077; a wider dead-band fade kept 0.130-0.139 mm at 0.055-0.061, and "
                "with range 0.1 met 0.05 (0.045) at 0.175 mm",
                "command": "pneumatic-servo bench --task default --methods force-pd,ppo-residual "
                "OPTION --ppo-steps 1000000 --trials 30 --seeds 2 --workers 2 --out "
                "benchmarks/figures --name RUN --no-progress",
                "tasks": ["default"],
                "figures": [
                    rec(
                        "--rl-residual-scale 0.05: the residual and its base, 2 seeds each",
                        3_095_360,
                        "benchmarks/figures/rl_residual_scale005/results.json",
                        "runs[*].total_steps",
                        agg="sum",
                    ),
                    rec(
                        "--rl-residual-scale 0.1: the residual and its base, 2 seeds each",
                        3_095_360,
                        "benchmarks/figures/rl_residual_scale01/results.json",
                        "runs[*].total_steps",
                        agg="sum",
                    ),
                    rec(
                        "--ppo-log-std-init -2: the residual and its base, 2 seeds each",
                        3_095_360,
                        "benchmarks/figures/rl_residual_logstd2/results.json",
                        "runs[*].total_steps",
                        agg="sum",
                    ),
                    rec(
                        "--rl-observe reference: the residual and its base, 2 seeds each",
                        3_095_360,
                        "benchmarks/figures/rl_residual_reference/results.json",
                        "runs[*].total_steps",
                        agg="sum",
                    ),
                    rec(
                        "--rl-observe reference --ppo-log-std-init -2: the residual and its "
                        "base, 2 seeds each",
                        3_095_360,
                        "benchmarks/figures/rl_residual_reference_logstd2/results.json",
                        "runs[*].total_steps",
                        agg="sum",
                    ),
                    rec(
                        "--rl-residual-into demand --rl-residual-demand 10: the residual and "
                        "its base, 2 seeds each",
                        3_095_360,
                        "benchmarks/figures/rl_residual_demand10/results.json",
                        "runs[*].total_steps",
                        agg="sum",
                    ),
                    rec(
                        "--rl-residual-into demand (20 N): the residual and its base, 2 seeds each",
                        3_095_360,
                        "benchmarks/figures/rl_residual_demand20/results.json",
                        "runs[*].total_steps",
                        agg="sum",
                    ),
                    rec(
                        "--force-dead-band-width 0.15: the residual and its base, 2 seeds each",
                        3_095_360,
                        "benchmarks/figures/rl_residual_dbw015/results.json",
                        "runs[*].total_steps",
                        agg="sum",
                    ),
                    rec(
                        "--force-dead-band-width 0.3: the residual and its base, 2 seeds each",
                        3_095_360,
                        "benchmarks/figures/rl_residual_dbw03/results.json",
                        "runs[*].total_steps",
                        agg="sum",
                    ),
                    rec(
                        "--force-dead-band-width 1.0: the residual and its base, 2 seeds each",
                        3_095_360,
                        "benchmarks/figures/rl_residual_dbw1/results.json",
                        "runs[*].total_steps",
                        agg="sum",
                    ),
                    rec(
                        "--force-dead-band-width 0.3 --rl-residual-scale 0.1: the residual and "
                        "its base, 2 seeds each",
                        3_095_360,
                        "benchmarks/figures/rl_residual_dbw03_scale01/results.json",
                        "runs[*].total_steps",
                        agg="sum",
                    ),
                ],
            },
            {
                "kind": "check",
                "name": "a valve-safe residual: a search with the command as a constraint",
                "what": "24 settings × 300 k steps (the residual's space plus rl_residual_scale "
                "and rl_action_tau), u_high <= 0.05 a constraint of Optuna's TPE, no pruning; "
                "the two best that met it × 2 seeds × 1 M steps",
                "chose": "nothing: 12 of 24 met 0.05 at 300 k steps (the best of them 0.202 mm); "
                "at 1 M steps neither of the two did (0.064 and 0.051)",
                "command": "python -m benchmarks.ppo_search --trials 24 --steps 300000 "
                "--eval-trials 10 --workers 2 --residual-base force-pd --max-u-high 0.05 "
                "--refine 2 --refine-steps 1000000 --refine-seeds 2 --out "
                "benchmarks/figures/ppo_search_residual_valve",
                "tasks": ["default"],
                "figures": [
                    rec(
                        "first rung: 24 settings with their evaluation trials and base builds",
                        8_488_768,
                        "benchmarks/figures/ppo_search_residual_valve/search.json",
                        "search_env_steps",
                    ),
                    rec(
                        "second rung: 2 settings × 2 seeds × 1 M steps with their evaluation "
                        "trials and base builds",
                        4_958_400,
                        "benchmarks/figures/ppo_search_residual_valve/search.json",
                        "refine.env_steps",
                    ),
                ],
            },
        ],
    },
    {
        "method": "ppo-residual-ilc",
        "budgets": [
            {
                "row": "ppo-residual-ilc@observer-pd (rl_residual_ilc_observer, seed 0)",
                "steps": 1_431_680,
                "note": "not a default row (no quick-run figure): its settings' run on the "
                "default task, made as ppo-residual@observer-pd with --rl-base-ilc noilc "
                "--ppo-log-std-init -3 --ppo-steps 1000000 before the row was named (the same "
                "configuration, checked by tests/test_registry.py): its training, evaluation "
                "trials, the observer loop's tuning and NOILC's tuning and 30 trials",
                "sources": [
                    {
                        "file": "benchmarks/figures/rl_residual_ilc_observer/results.json",
                        "path": "runs[method=ppo-residual@observer-pd,task=default,seed=0]"
                        ".tuning_steps",
                        "agg": "one",
                    }
                ],
            },
        ],
        "defaults": [
            ("the hyperparameters and policy IO", "ppo-residual's search (above); not searched"),
            (
                "rl_base_ilc noilc, log-std -3, 1 M steps",
                "ppo-residual's runs above: 'a residual on a frozen ILC', 'less exploration' "
                "(seeds 0 and 1) and its 5-seed check",
            ),
            (
                "the observer loop as the default loop",
                "the loop on which every seed met 0.10 mm and 0.05 above 50 Hz in that check; "
                "on the force loop the row is more accurate and above 0.05 (docs/rl.md)",
            ),
        ],
        "runs": [
            {
                "kind": "check",
                "name": "the named row on five fresh seeds",
                "what": "ppo-residual-ilc beside observer-pd and noilc@observer-pd, seeds 5-9 "
                "(--seed-start 5), 30 trials",
                "chose": "nothing: seed 9 ends at 0.129 mm (over 0.10), the mean 0.095 against "
                "NOILC's 0.088 (docs/rl.md)",
                "command": "pneumatic-servo bench --task default --methods "
                "observer-pd,noilc@observer-pd,ppo-residual-ilc --seed-start 5 --seeds 5 "
                "--trials 30 --workers 2 --out benchmarks/figures --name rl_residual_ilc_fresh "
                "--no-progress",
                "command_source": _bench_argv("rl_residual_ilc_fresh"),
                "tasks": ["default"],
                "tasks_source": _tasks_of("rl_residual_ilc_fresh"),
                "figures": _dev_check("rl_residual_ilc_fresh", 10_920_000, "15 rows"),
            },
        ],
    },
    {
        "method": "sac",
        "budgets": [
            {
                "row": "sac (sac_dev_g4, seed 0)",
                "steps": 1_044_000,
                "note": "not a default row (no quick-run figure): its run on the default task "
                "with --sac-steps 1000000",
                "sources": [
                    {
                        "file": "benchmarks/figures/sac_dev_g4/results.json",
                        "path": "runs[method=sac,task=default,seed=0].tuning_steps",
                        "agg": "one",
                    }
                ],
            },
            {
                "row": "sac-residual (sac_dev_g4, seed 0)",
                "steps": 1_172_080,
                "note": "its training, evaluation trials and its force-pd base's tuning",
                "sources": [
                    {
                        "file": "benchmarks/figures/sac_dev_g4/results.json",
                        "path": "runs[method=sac-residual,task=default,seed=0].tuning_steps",
                        "agg": "one",
                    }
                ],
            },
        ],
        "defaults": [
            (
                "its hyperparameters",
                "SB3's SAC defaults, with 64 staggered plants, a 5 ms action hold and 4 gradient "
                "steps per vector step, set by reasoning; no search (sac_search_steps 0)",
            ),
        ],
        "runs": [],
    },
    {
        "method": "td3",
        "budgets": [
            {
                "row": "td3 (td3_dev, seed 0)",
                "steps": 1_044_000,
                "note": "not a default row (no quick-run figure): its run on the default task "
                "with --td3-steps 1000000",
                "sources": [
                    {
                        "file": "benchmarks/figures/td3_dev/results.json",
                        "path": "runs[method=td3,task=default,seed=0].tuning_steps",
                        "agg": "one",
                    }
                ],
            },
            {
                "row": "td3-residual (td3_dev, seed 0)",
                "steps": 1_172_080,
                "note": "its training, evaluation trials and its force-pd base's tuning",
                "sources": [
                    {
                        "file": "benchmarks/figures/td3_dev/results.json",
                        "path": "runs[method=td3-residual,task=default,seed=0].tuning_steps",
                        "agg": "one",
                    }
                ],
            },
        ],
        "defaults": [
            (
                "its hyperparameters",
                "SB3's TD3 defaults with sac's layout and budget (64 staggered plants, a 5 ms "
                "action hold, 4 gradient steps per vector step, (256, 256) ReLU) and a Gaussian "
                "exploration noise of 0.1, set by reasoning; no search (td3_search_steps 0)",
            ),
        ],
        "runs": [],
    },
    {
        "method": "oracle",
        "budgets": [
            {
                "row": "oracle (paper loop, default task)",
                "steps": 29_716_000,
                "note": "the committed run, with --delta 0.002 --tol 0.002 --iterations 40 "
                "(not the defaults): search 29,244,000 + the loop's tuning 472,000",
                "sources": [
                    {"file": ORACLE_PAPER, "path": "search_env_steps", "agg": "one"},
                    {"file": ORACLE_PAPER, "path": "loop_tuning_steps", "agg": "one"},
                ],
            }
        ],
        "defaults": [
            (
                "knots every 5 samples, δ = 0.01, at most 30 Levenberg-Marquardt iterations, "
                "stop below 1 % improvement",
                "hand-chosen, no sweep recorded",
            ),
            (
                "δ = 0.5 N on the force loop",
                "chosen on the default task when the force loop was added "
                "(FORCE_LOOP_DEFAULTS); no sweep recorded",
            ),
        ],
        "runs": [],
    },
]

#: the committed RL benchmark runs made before the one budget rule
RL_BEFORE_RULE = ("rl_ppo", "rl_residual", "rl_memory", "rl_residual_fuzzy", "rl_residual_repeat1")

#: committed runs that chose no default and are not design-time spend of any method
NOT_IN_LEDGER: list[tuple[str, str]] = [
    (
        "full, bench, quick, suite, precision",
        "benchmark results of the fixed defaults (each row counts its own budget)",
    ),
    (
        ", ".join(RL_BEFORE_RULE),
        "benchmark results of the RL rows at their defaults, made before the one budget rule "
        "(schema 3): their PPO rows store the search's recorded total in `tuning_steps` "
        "and do not count the training's evaluation trials; reading them (schema 4) moves the "
        "search beside and adds the evaluation trials, one per point of the curve",
    ),
    (
        "force_test, the suite's test tasks",
        "the test split, run after the defaults were fixed (and re-run when every tuner "
        "changed to select on the measured RMS)",
    ),
    (
        "observer_test, families_test, noilc_test",
        "the observer loop's, the new families' and NOILC's test split, each run once after "
        "its defaults were fixed",
    ),
    (
        "force_adapt_phase_valve5",
        "the force loop's rows on the valve-lag test task at its defaults once they adapt to "
        "a slow valve, run once after that choice",
    ),
    (
        "noilc_force, observer",
        "benchmark results of the newton loops' rows at their defaults on the default task, "
        "100 trials",
    ),
    (
        "generalization, generalization_memory",
        "a benchmark (trained on the dev tasks, evaluated on the test tasks); its own PID and "
        "fuzzy-PD tunings are rows of that benchmark, not defaults of a method",
    ),
    (
        "cross_trial_dev, cross_trial_test, cross_trial_dev_adapt, cross_trial_test_adapt, "
        "cross_trial_dev_phase, cross_trial_dev_fine",
        "the cross-trial learner's benchmark (not a registered method): its dev-split design "
        "checks and its test split; every run's training and loops are counted in its table "
        "(docs/rl.md)",
    ),
    ("robustness", "a view of the suite's plant variants with the defaults fixed"),
    ("oracle_*", "the oracle's results (their search steps are the oracle row's budget)"),
    ("convergence, speed, render, soak", "the kernel and the env, no method"),
]
