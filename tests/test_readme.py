"""The figures of the README and the docs pages agree with the committed results they come
from: the generated tables are what ``python -m benchmarks.readme`` builds, and every figure the
prose quotes is recomputed here from the committed JSON."""

from __future__ import annotations

import itertools
import json
import re
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]


class Page:
    """A page of the checkout whose figures are checked."""

    def __init__(self, path: str) -> None:
        self.path = path
        self.text = (ROOT / path).read_text()
        #: the page with every run of whitespace made one space (claims may wrap anywhere)
        self.flat = " ".join(self.text.split())

    def claim(self, text: str) -> bool:
        """``text`` (whitespace-normalized) is on this page."""
        return " ".join(text.split()) in self.flat

    def between(self, name: str) -> str:
        """The text of the page's ``<!-- claims: NAME -->`` block."""
        start = self.text.index(f"<!-- claims: {name} -->")
        return self.text[start : self.text.index(f"<!-- end claims: {name} -->")]


README = Page("README.md")
ENV = Page("docs/env.md")
RESULTS = Page("docs/results.md")
PRECISION = Page("docs/precision.md")
RL = Page("docs/rl.md")
FIGURES_RL = ROOT / "benchmarks/figures"
KERNEL = Page("docs/kernel.md")
PAPER = Page("docs/paper.md")
BENCH = Page("docs/bench.md")
#: every page written here (docs/architecture.md and docs/extending.md are not)
PAGES = {p.path: p for p in (README, ENV, RESULTS, PRECISION, RL, KERNEL, PAPER, BENCH)}


def render_figures() -> dict[str, str]:
    """The render and video figures as docs/env.md prints them, from the committed run of
    ``python -m benchmarks.render --out benchmarks/figures/render/render.json``."""
    res = json.loads((ROOT / "benchmarks/figures/render/render.json").read_text())
    v = res["video"]
    return {
        "render_ms": f"{res['servo_ms']:.1f}",
        "rebuilt_ms": f"{res['rebuilt_ms']:.0f}",
        "pendulum_ms": f"{res['pendulum_ms']:.1f}",
        "video_s": f"{v['wall_s']:.0f}",
        "video_mib": f"{v['peak_rss_mib']:.0f}",
        "video_len": f"{v['video_length_s']:.0f}",
        "video_base_mib": f"{v['rss_before_mib']:.0f}",
    }


def test_readme_render_figures_match_the_committed_run() -> None:
    f = render_figures()
    assert ENV.claim(
        f"({f['render_ms']} ms per frame against {f['rebuilt_ms']} ms for a figure rebuilt each "
        f"frame, and {f['pendulum_ms']} ms for Pendulum-v1, in one run of"
    )
    assert ENV.claim(
        f"one default trial took {f['video_s']} s and peaked at {f['video_mib']} MiB "
        f"resident ({f['video_base_mib']} MiB before recording), for a {f['video_len']} s video."
    )


def test_pages_tables_are_the_committed_results() -> None:
    """Every generated block of every page is what ``python -m benchmarks.readme`` builds from
    the committed JSON (regenerate with that command after committing new results), and every
    block is on exactly one page."""
    from benchmarks.readme import PAGES, available, blocks_in, page_of, render

    texts = {p: (ROOT / p).read_text() for p in PAGES}
    where = page_of(texts)  # raises when a block is missing or on two pages
    assert set(available()) <= set(where)
    for page, text in texts.items():
        now, fresh = blocks_in(text), blocks_in(render(text))
        for name in now:
            assert now[name] == fresh[name], f"{page}: block {name!r} differs from its results"


def test_readme_ppo_statement_matches_the_full_run() -> None:
    """The sentence on PPO's best evaluations: each seed's best RMS and when it was reached."""
    res = json.loads((ROOT / "benchmarks/figures/full/results.json").read_text())
    best = {}
    for row in res["runs"]:
        if row["method"] == "ppo":
            steps, rms = min(row["info"]["curve"], key=lambda p: p[1])
            best[row["seed"]] = (rms, steps)
    reached = [s for s, (rms, _) in best.items() if rms <= 1e-3]
    assert not reached, "a PPO seed reached 1 mm: docs/results.md says none did"
    assert RESULTS.claim("PPO did not reach 1 mm RMS in 4 M steps")
    for seed, (rms, steps) in best.items():
        assert RESULTS.claim(f"{1e3 * rms:.2f} mm (seed {seed}, {steps / 1e6:.1f} M steps)")


def test_readme_ppo_chatter_statement_matches_the_full_run() -> None:
    from agents.bench.results import summarize_run, upgrade

    res = upgrade(json.loads((ROOT / "benchmarks/figures/full/results.json").read_text()))
    rows = summarize_run(res)["default"]
    high = {
        m: r["diagnostics"]["u_rms_above_high"] for m, r in rows.items() if r.get("diagnostics")
    }
    others = max(v for m, v in high.items() if m != "ppo")
    assert RESULTS.claim(f"its RMS above 50 Hz is {high['ppo']:.3f} of the valve's range")
    assert RESULTS.claim(f"every other row stays at or below {others:.3f}")


def test_readme_suite_claims_match_the_suite_run() -> None:
    from agents.bench.aggregate import suite_summary

    res = json.loads((ROOT / "benchmarks/figures/suite/results.json").read_text())
    s = suite_summary(res)
    tasks, splits = s["tasks"], s["splits"]

    def at(task: str, method: str, trial: int) -> str:
        return f"{1e3 * tasks[task][method]['rms_m'][str(trial)]:.2f}"

    wins = {sp: len(splits[sp]["wilc-ga"]["wins"]) for sp in splits}
    n = {sp: sum(t["split"] == sp for t in res["meta"]["tasks"].values()) for sp in splits}
    assert RESULTS.claim(
        f"lowest trial-30 RMS on {wins['dev'] + wins['test']} of {len(tasks)} tasks** "
        f"({wins['dev']} of {n['dev']} dev, {wins['test']} of {n['test']} test)"
    )
    assert all(v["wilc-ga"]["diverged_seeds"] == 0 for v in tasks.values())
    agg = {sp: splits[sp]["wilc-ga"]["median_ratio_to_zn_pid"] for sp in splits}
    assert RESULTS.claim(f"aggregate is {agg['dev']:.3f} (dev) and {agg['test']:.3f} (test)")
    lost = [
        t
        for t, v in tasks.items()
        if t not in splits["dev"]["wilc-ga"]["wins"] and t not in splits["test"]["wilc-ga"]["wins"]
    ]
    assert lost == ["freq-1hz", "amp-3mm"]

    def winner(task: str) -> str:
        return min(tasks[task], key=lambda m: tasks[task][m]["rms_m"]["30"])

    assert winner("amp-3mm") == "grid-pid" and winner("freq-1hz") == "noilc"
    assert RESULTS.claim(f"grid-tuned PID is best ({at('amp-3mm', 'grid-pid', 30)} mm)")
    assert RESULTS.claim(
        f"`freq-1hz` the norm-optimal ILC reaches {at('freq-1hz', 'noilc', 30)} mm"
    )
    seeds = sorted(
        r["rms_per_trial_m"][-1]
        for r in res["runs"]
        if r["task"] == "default" and r["method"] == "noilc"
    )
    assert RESULTS.claim(
        f"its seeds end at {1e3 * seeds[0]:.2f}, {1e3 * seeds[1]:.2f} and {1e3 * seeds[2]:.2f} mm"
    )
    n_div = sum(v["noilc"]["diverged_seeds"] > 0 for v in tasks.values())
    agg_n = {sp: splits[sp]["noilc"]["median_ratio_to_zn_pid"] for sp in splits}
    assert RESULTS.claim(f"it diverges on {n_div} of {len(tasks)} tasks")
    assert RESULTS.claim(f"aggregate (dev {agg_n['dev']:.3f}, test {agg_n['test']:.3f})")
    best = min(tasks, key=lambda t: tasks[t]["wilc-ga"]["rms_m"]["30"])
    assert RESULTS.claim(f"best figure anywhere is {at(best, 'wilc-ga', 30)} mm (`{best}`)")
    p_div = sum(v["p-ilc"]["diverged_seeds"] > 0 for v in tasks.values())
    assert RESULTS.claim(f"P-ILC diverges by trial 30 on {p_div} of {len(tasks)} tasks")
    assert RESULTS.claim(
        f"task {at('default', 'p-ilc', 8)} mm at trial 8, {at('default', 'p-ilc', 30)} mm at trial"
    )
    assert tasks["mismatch-payload"]["q-ilc"]["diverged_seeds"] > 0
    assert RESULTS.claim(
        f"goes from {at('mismatch-payload', 'q-ilc', 8)} mm at trial 8 to "
        f"{at('mismatch-payload', 'q-ilc', 30)} mm"
    )
    q_better = sum(
        v["q-ilc"]["rms_m"]["30"] < v["wilc-paper"]["rms_m"]["30"] for v in tasks.values()
    )
    assert RESULTS.claim(
        f"Q-ILC beats WILC with the paper's rules on {q_better} of {len(tasks)} tasks"
    )
    q, w = (
        {sp: splits[sp][m]["median_ratio_to_zn_pid"] for sp in splits}
        for m in ("q-ilc", "wilc-paper")
    )
    assert RESULTS.claim(
        f"(dev {q['dev']:.3f} vs {w['dev']:.3f}, test {q['test']:.3f} vs {w['test']:.3f})"
    )


def test_readme_diagnostics_claims_quote_the_generated_table() -> None:
    """Every figure the diagnostics discussion quotes (x.xxx mm, n %, 0.0xx) is in its table."""

    from benchmarks.readme import blocks_in

    table = blocks_in(RESULTS.text)["diagnostics"]
    start = RESULTS.text.index("<!-- claims: diagnostics -->")
    text = RESULTS.text[start : RESULTS.text.index("<!-- end claims: diagnostics -->")]
    figures = re.findall(r"\b\d+\.\d{3}\b|\b\d+ %", text)
    assert len(figures) >= 12
    missing = [f for f in figures if f not in table]
    assert not missing, f"quoted but not in the table: {missing}"
    from benchmarks.readme import DIAGNOSED

    folder = ROOT / "benchmarks/figures/diagnostics"
    high = {
        m: json.loads((folder / f"diagnosis_default_{m}.json").read_text())["diagnosis"][
            "u_rms_above_high"
        ]
        for m in DIAGNOSED
    }
    top = max(high, key=high.get)
    fuzzy = [m for m in high if "force" not in m and m != "wilc-tf" and m != "zn-pid"]
    top_fuzzy = max(fuzzy, key=high.get)
    assert RESULTS.claim(f"at most {high[top]:.3f} ({top};")
    assert RESULTS.claim(f"at most {high[top_fuzzy]:.3f} on the fuzzy-PD loops")


def test_readme_oracle_claims_quote_the_generated_table() -> None:

    from benchmarks.readme import blocks_in

    table = blocks_in(RESULTS.text)["oracle"]
    start = RESULTS.text.index("<!-- claims: oracle -->")
    text = RESULTS.text[start : RESULTS.text.index("<!-- end claims: oracle -->")]
    for fig in re.findall(r"\b\d+\.\d{4}\b|\b\d+\.\d×", text):
        assert fig.rstrip("×") in table, fig
    res = json.loads((ROOT / "benchmarks/figures/suite/results.json").read_text())
    noilc = [
        r["rms_per_trial_m"][-1]
        for r in res["runs"]
        if r["task"] == "default" and r["method"] == "noilc"
    ]
    paper = json.loads((ROOT / "benchmarks/figures/oracle/oracle_default_paper.json").read_text())
    assert min(noilc) < paper["replayed_mean_rms_m"]  # "NOILC's best seed ends below it"
    assert all(r > paper["noise_free_rms_m"] for r in noilc)


def test_readme_quick_run_figures_match_its_committed_results() -> None:
    res = json.loads((ROOT / "benchmarks/figures/quick/results.json").read_text())
    # the default main job, only the output folder named
    assert res["meta"]["argv"] == [
        "--out",
        "benchmarks/figures",
        "--name",
        "quick",
        "--no-progress",
    ]
    rows = {r["method"]: r for r in res["runs"]}
    f = {m: 1e3 * r["final_rms_m"] for m, r in rows.items()}
    assert RESULTS.claim(f"at 300 k steps the tuned PPO is at {f['ppo']:.1f} mm**")
    assert RESULTS.claim(f"against the grid PID's {f['grid-pid']:.2f} mm")
    assert RESULTS.claim(
        f"the **residual PPO is at {f['ppo-residual']:.3f} mm against its force loop's "
        f"{f['force-pd']:.3f} mm**"
    )
    best = min(
        (r for m, r in rows.items() if not m.startswith("ppo")), key=lambda r: r["final_rms_m"]
    )
    assert RESULTS.claim(
        f"the best learner is {1e3 * best['final_rms_m']:.3f} mm (`{best['method']}`)"
    )
    assert f["ppo-residual"] < f["force-pd"]


def _curves(name: str) -> dict:
    res = json.loads((ROOT / f"benchmarks/figures/{name}/results.json").read_text())
    out: dict = {}
    for row in res["runs"]:
        out.setdefault((row["task"], row["method"]), []).append(row["rms_per_trial_m"])
    return {k: np.array(v) for k, v in out.items()}


def _worst_force_ratio(new: dict, zn_of: dict) -> tuple[float, str, int]:
    """(worst best-force-learner / ZN-PID ratio at trial 30 over the repeatable tasks of
    ``new``, its task, seeds diverged by the suite's rule) of suite runs' curves."""
    from agents.bench.aggregate import diverged
    from pneumatic_gym import tasks as suite

    worst, worst_task = 0.0, ""
    n_div = sum(bool(diverged(r)) for x in new.values() for r in x)
    for task in {t for t, _ in new}:
        if not suite.get(task).repeatable:
            continue
        zn = zn_of[(task, "zn-pid")].mean(axis=0)[29]
        best = min(
            new[(task, m)].mean(axis=0)[29] for m in ("q-ilc-force", "wilc-force", "wilc-tf")
        )
        if best / zn > worst:
            worst, worst_task = best / zn, task
    return worst, worst_task, n_div


def test_readme_precision_claims_match_the_precision_run() -> None:
    from agents.bench.results import summarize_run, upgrade

    c = _curves("precision")
    mean = {m: x.mean(axis=0) for (_, m), x in c.items()}
    learners = [m for m in mean if m not in ("zn-pid", "force-pd")]
    best10 = min(learners, key=lambda m: mean[m][9])
    assert best10 == "q-ilc-force"
    q = c[("default", "q-ilc-force")]
    assert PRECISION.claim(
        f"{1e3 * mean[best10][9]:.3f} mm at trial 10 ({1e3 * q[:, 9].min():.3f}–"
        f"{1e3 * q[:, 9].max():.3f} mm over the seeds)** and {1e3 * mean[best10][99]:.3f} mm at "
        "trial 100"
    )
    # "met by the mean of the 3 seeds, not by every seed"
    assert mean[best10][9] <= 1e-4 < q[:, 9].max()
    for m in ("q-ilc-force", "wilc-tf"):
        assert not any(np.median(x[95:100]) > 2 * np.median(x[5:10]) for x in c[("default", m)])
    ga, best100 = mean["wilc-ga"][99], min(mean[m][99] for m in learners)
    assert PRECISION.claim(f"from {1e3 * ga:.3f} mm (WILC-GA on the")
    assert PRECISION.claim(f"to {1e3 * best100:.3f} mm, {ga / best100:.1f}× lower")
    assert PRECISION.claim(f"to {1e3 * best100:.3f} mm, {ga / best100:.1f}× lower.**")
    rows = summarize_run(
        upgrade(json.loads((ROOT / "benchmarks/figures/precision/results.json").read_text()))
    )["default"]
    high = rows["q-ilc-force"]["diagnostics"]["u_rms_above_high"]
    assert high <= 0.05 and PRECISION.claim(f"above 50 Hz {high:.3f} of full range")
    tf = c[("default", "wilc-tf")]
    assert PRECISION.claim(
        f"`wilc-tf`, is at {1e3 * mean['wilc-tf'][9]:.3f} mm at trial 10 "
        f"({1e3 * tf[:, 9].min():.3f}–{1e3 * tf[:, 9].max():.3f} mm) and "
        f"{1e3 * mean['wilc-tf'][99]:.3f} mm at trial"
    )
    behind = mean["wilc-tf"][9] / mean["q-ilc-force"][9] - 1
    assert PRECISION.claim(f"{100 * behind:.0f} % behind `q-ilc-force` at trial 10")
    assert abs(mean["wilc-tf"][99] - mean["q-ilc-force"][99]) < 0.5e-5  # "level with it"
    paper = [mean[m][99] for m in ("q-ilc", "wilc-paper", "wilc-ga")]
    assert PRECISION.claim(
        f"leaves the learners at {1e3 * min(paper):.2f}–{1e3 * max(paper):.2f} mm"
    )
    tune = {r["method"]: r["tuning_steps"] for r in _rows("precision")}
    assert PRECISION.claim(
        f"{round((tune['force-pd'] - tune['zn-pid']) / 1e3)} k env steps, counted"
    )
    assert PRECISION.claim(f"the identification, {round(tune['wilc-tf'] / 1e3)} k env steps")
    more = tune["q-ilc-force"] - tune["wilc-tf"]
    assert PRECISION.claim(f"`q-ilc-force` spends {more / 1e6:.2f} M more on its grid")
    qd = rows["q-ilc-force"]["diagnostics"]
    assert PRECISION.claim(
        f"Q-ILC keeps {1e3 * qd['repeatable_rms_m']:.3f} mm of repeatable error beside "
        f"{1e3 * qd['nonrepeatable_rms_m']:.3f} mm"
    )
    assert PRECISION.claim(
        f"ends at {1e3 * mean['wilc-force'][99]:.3f} mm at trial 100, the time-frequency W* at "
        f"{1e3 * mean['wilc-tf'][99]:.3f} mm"
    )
    limits = json.loads((ROOT / "benchmarks/figures/force_loop/force_loop.json").read_text())
    stiffer = next(r for r in limits["limits"] if r["variant"] == "exact pressures, stiffer")
    assert PRECISION.claim(
        f"a stiffer loop gets {1e3 * stiffer['rms_trial10_m']:.3f} mm at trial 10"
    )
    damped = next(r for r in limits["limits"] if r["variant"] == "more damping")
    assert damped["u_above_50hz"] > 0.05  # "ζ = 1.5 chatters"


def _rows(name: str) -> list:
    return json.loads((ROOT / f"benchmarks/figures/{name}/results.json").read_text())["runs"]


def _by_seed(runs: list[dict], method: str) -> list[dict]:
    """The rows of ``method`` in ``runs``, in seed order."""
    return sorted((r for r in runs if r["method"] == method), key=lambda r: r["seed"])


def _listed(xs: list[float], scale: float = 1e3) -> str:
    """Figures as the claims list them: ``a, b, c, d and e`` (scaled, 3 decimals)."""
    v = [f"{scale * x:.3f}" for x in xs]
    return ", ".join(v[:-1]) + f" and {v[-1]}"


def test_readme_force_suite_claims_match_the_dev_runs() -> None:
    new = _curves("force_dev") | _curves("tf_dev")
    worst, worst_task, diverged = _worst_force_ratio(new, _curves("suite"))
    assert PRECISION.claim(f"at most {worst:.3f} of its ZN-PID** ({worst_task})")
    assert diverged == 0


def test_readme_ga_oracle_time_claim() -> None:
    o = json.loads((ROOT / "benchmarks/figures/oracle/oracle_default_ga.json").read_text())
    assert o["wall_s"] <= 600  # the 10-minute target
    assert RESULTS.claim(f"in {o['wall_s']:.0f} s on the idle machine")


def test_readme_force_oracle_claim() -> None:
    o = json.loads((ROOT / "benchmarks/figures/oracle/oracle_default_force.json").read_text())
    assert PRECISION.claim(
        f"({1e3 * o['noise_free_rms_m']:.4f} mm noise-free, {1e3 * o['replayed_mean_rms_m']:.4f} "
        "mm with the noise replayed)"
    )
    c = _curves("precision")
    for m in ("q-ilc-force", "wilc-tf"):
        rms = c[("default", m)].mean(axis=0)[29]
        assert f"{rms / o['replayed_mean_rms_m']:.1f}" == "1.0"  # "at the replayed figure"
        assert f"{rms / o['noise_free_rms_m']:.1f}" in ("1.5", "1.6")  # "1.5–1.6×"
    assert PRECISION.claim("1.5–1.6× the noise-free one")


def test_readme_wilc_tf_diagnosis_claim() -> None:
    d = json.loads(
        (ROOT / "benchmarks/figures/diagnostics/diagnosis_default_wilc-tf.json").read_text()
    )["diagnosis"]
    above = list(d["bands"].values())[-1]
    rev = d["windows"]["reversals"]
    assert PRECISION.claim(
        f"{1e3 * d['repeatable_rms_m']:.3f} mm repeatable, {100 * above:.0f} % of its energy "
        f"above 10 Hz and {100 * rev:.0f} % at the reversals"
    )
    assert PRECISION.claim(f"a replica spread of {1e3 * d['replica_spread_rms_m']:.3f} mm")


def test_readme_lifted_claim() -> None:
    lifted = json.loads((ROOT / "benchmarks/figures/lifted/lifted.json").read_text())
    rows = {r["level"]: r for r in lifted["rows"]}
    assert rows[8]["spectral_radius"] > 1 and PRECISION.claim(
        f"even for the paper's A_8 ({rows[8]['spectral_radius']:.4f})"
    )
    assert all(r["norm"] > 1 for r in rows.values())
    assert rows[4]["spectral_radius"] > 1 and rows[4]["diverged"]
    assert not any(r["diverged"] for lv, r in rows.items() if lv > 4 and r["diverged"] is not None)


def test_readme_ppo_parallel_claim() -> None:
    r = json.loads((ROOT / "benchmarks/figures/speed/ppo_parallel.json").read_text())
    a, b = r["pair_steps_per_s"]
    assert KERNEL.claim(
        f"now {r['alone_steps_per_s']:,.0f} env steps/s alone and {a:,.0f} / {b:,.0f} with two at "
        f"once ({r['ratio']:.2f}×)"
    )
    old = json.loads((ROOT / "benchmarks/figures/speed/ppo_parallel_before.json").read_text())
    c, d = old["pair_steps_per_s"]
    assert KERNEL.claim(
        f"{old['alone_steps_per_s']:,.0f} env steps/s alone and {c:,.0f} / {d:,.0f} with two at "
        f"once ({old['ratio']:.2f}×) on the commit before the change"
    )


def test_readme_force_oracle_suite_claims() -> None:

    from benchmarks.readme import blocks_in

    table = blocks_in(PRECISION.text)["force_oracles"]
    rows = [r.split("|")[1:-1] for r in table.strip().splitlines()[2:]]
    ratio = {r[0].strip(): float(r[5]) for r in rows}
    replayed = {r[0].strip(): float(r[4]) for r in rows}
    within = [t for t, x in ratio.items() if x <= 3.0]
    assert PRECISION.claim(f"noise-free oracle on {len(within)} of the {len(ratio)}")
    for t in set(ratio) - set(within):
        assert PRECISION.claim(f"{t} ({ratio[t]:.1f}×)")
    out = [t for t in ratio if t not in within]
    nf = [
        json.loads((ROOT / f"benchmarks/figures/oracle/oracle_{t}_force.json").read_text())
        for t in out
    ]
    lo, hi = min(o["noise_free_rms_m"] for o in nf), max(o["noise_free_rms_m"] for o in nf)
    assert PRECISION.claim(f"the noise-free oracle gets to {1e6 * lo:.0f}–{1e6 * hi:.0f} µm")
    rlo = min(o["replayed_mean_rms_m"] for o in nf)
    rhi = max(o["replayed_mean_rms_m"] for o in nf)
    assert PRECISION.claim(f"replayed takes it to {1e6 * rlo:.0f}–{1e6 * rhi:.0f} µm")
    others = [replayed[t] for t in ratio]
    assert PRECISION.claim(f"the learners are at {min(others):.1f}–{max(others):.1f}×")
    o = json.loads((ROOT / "benchmarks/figures/oracle/oracle_amp-3mm_force.json").read_text())
    best = re.search(r"\| amp-3mm \| [^|]+\| [^|]+\| ([0-9.]+) \((\S+)\)", table)
    assert best is not None and float(best.group(1)) < 1e3 * o["noise_free_rms_m"]
    assert PRECISION.claim(
        f"(`{best.group(2)}`, {best.group(1)} mm) ends **below** the noise-free oracle"
    )
    assert PRECISION.claim(f"({1e3 * o['noise_free_rms_m']:.4f} mm)")
    assert o["start"] == "q-ilc-force" and len(o["history"]) - 1 == 1


def test_readme_force_test_split_claims() -> None:
    from pneumatic_gym import tasks as suite

    new = _curves("force_test")
    assert all(suite.get(t).split == "test" for t, _ in new)
    worst, worst_task, diverged = _worst_force_ratio(new, new)
    assert worst <= 0.1
    assert PRECISION.claim(f"at most {worst:.3f} of its ZN-PID** ({worst_task})")
    assert diverged == 0
    tf = 1e3 * new[("shape-trapezoid", "wilc-tf")].mean(axis=0)[29]
    q = 1e3 * new[("shape-trapezoid", "q-ilc-force")].mean(axis=0)[29]
    assert PRECISION.claim(f"stays at {tf:.2f} mm against `q-ilc-force`'s {q:.2f} mm")


def test_docs_rl_search_tables_and_ppo_defaults_match_the_committed_searches() -> None:
    from agents.rl.configs import SEARCH_LAYOUT, PPOConfig, PPOResidualConfig
    from benchmarks import ledger
    from benchmarks.ppo_search import fields_of, report

    text = (ROOT / "docs/rl.md").read_text()
    for name, cls in (("ppo_search", PPOConfig), ("ppo_search_residual_force", PPOResidualConfig)):
        search = json.loads((ROOT / f"benchmarks/figures/{name}/search.json").read_text())
        block = text.split(f"<!-- generated: {name} -->\n")[1].split(f"\n<!-- end: {name} -->")[0]
        assert block == report(search)
        chosen = (
            fields_of(search["refine"]["best"]["params"])
            if "refine" in search
            else fields_of(search["best"]["params"])
        )
        cfg = cls()
        # plain PPO's training layout is the layout study's (test_ppo_layout_claims_...); the
        # search's own rollout is the search layout's
        layout = {"ppo_rollout"} if cls is PPOConfig else set()
        for k, v in chosen.items():
            if k in layout:
                assert SEARCH_LAYOUT[k] == v, (name, k)
                continue
            assert getattr(cfg, k) == (tuple(v) if isinstance(v, list) else v), (name, k)
        # the search's own total plus what it did not count (its evaluation trials, the
        # residual's base builds): the design-time ledger's recount of the same records
        method = "ppo" if cls is PPOConfig else "ppo-residual"
        recount = {
            m["method"]: ledger.recount(r) for m, r in ledger.runs() if "recorded_total" in r
        }
        assert recount[method]["recorded"] == search["total_env_steps"]
        assert cfg.ppo_search_steps == recount[method]["corrected"] > search["total_env_steps"]


def rl_figures() -> dict[str, str]:
    """The RL results' figures, from the committed runs (formatted as docs/rl.md prints them)."""
    from benchmarks.readme import rl_rows, steps_to

    rows = {r["label"]: r for r in rl_rows()}
    res = rows["residual PPO on the force loop"]
    ppo = rows["PPO, tuned"]
    stag = rows["PPO, tuned, 128 staggered plants"]
    mem = rows["residual PPO on the force loop + trial memory"]
    fz = rows["residual PPO on the fuzzy PD"]
    runs = {
        name: json.loads((ROOT / f"benchmarks/figures/{name}/results.json").read_text())["runs"]
        for name in ("rl_residual", "rl_ppo", "rl_memory", "rl_residual_fuzzy")
    }

    def u_high(run: str, method: str) -> float:
        return float(
            np.mean(
                [r["diagnostics"]["u_rms_above_high"] for r in runs[run] if r["method"] == method]
            )
        )

    def t30(run: str, method: str) -> float:
        return float(
            np.mean([r["rms_per_trial_m"][29] for r in runs[run] if r["method"] == method])
        )

    qf = t30("rl_residual", "q-ilc-force")
    r = 1e3 * np.array(res["rms30_m"])
    p = 1e3 * np.array(ppo["rms30_m"])
    q = 1e3 * np.array(stag["rms30_m"])
    from benchmarks.readme import curve_at

    at1m = [1e3 * np.mean([curve_at(c, 1_000_000) for c in r["curves"]]) for r in (stag, ppo)]
    mem_t1 = np.mean([x["rms_per_trial_m"][0] for x in runs["rl_memory"]])
    return {
        "RES_M": f"{r.mean():.3f}",
        "RES_LO": f"{r.min():.3f}",
        "RES_HI": f"{r.max():.3f}",
        "BASE_M": f"{1e3 * res['base_rms30_m']:.3f}",
        "RES_REACH": f"{steps_to(res, 5e-4) / 1e6:.2f}",
        "QF_M": f"{1e3 * qf:.3f}",
        "RATIO": f"{r.mean() / (1e3 * qf):.1f}",
        "RES_U": f"{res['u_high']:.3f}",
        "BASE_U": f"{u_high('rl_residual', 'force-pd'):.3f}",
        "PPO_M": f"{p.mean():.3f}",
        "PPO_LO": f"{p.min():.3f}",
        "PPO_HI": f"{p.max():.3f}",
        "PPO_U": f"{ppo['u_high']:.3f}",
        "STAG_M": f"{q.mean():.3f}",
        "STAG_LO": f"{q.min():.3f}",
        "STAG_HI": f"{q.max():.3f}",
        "STAG_U": f"{stag['u_high']:.3f}",
        "STAG_1M": f"{at1m[0]:.2f} against {at1m[1]:.2f} mm at 1 M",
        "STAG_BELOW": str(bool(q.max() < p.mean())),
        "MEM_M": f"{1e3 * np.mean(mem['rms30_m']):.3f}",
        "MEM_T1": f"{1e3 * mem_t1:.3f}",
        "FZ_BASE": f"{1e3 * fz['base_rms30_m']:.3f}",
        "FZ_M": f"{1e3 * np.mean(fz['rms30_m']):.3f}",
    }


def gen_figures() -> dict[str, str]:
    """The generalization claims' figures from the committed run."""
    d = json.loads((ROOT / "benchmarks/figures/generalization/generalization.json").read_text())
    tests = list(d["outside"])
    ppo = {t: np.mean([np.mean(r["test"][t]) for r in d["ppo"]]) for t in tests}
    pid = {t: np.mean(d["fixed"]["pid-dr"]["test"][t]) for t in tests}
    fz = {t: np.mean(d["fixed"]["fuzzy-pd-dr"]["test"][t]) for t in tests}

    def geo(x: dict) -> str:
        return f"{1e3 * np.exp(np.mean([np.log(x[t]) for t in tests])):.2f}"

    seeds = sorted(sum(np.mean(r["test"][t]) <= pid[t] for t in tests) for r in d["ppo"])
    return {
        "GEN_PID": str(sum(ppo[t] <= pid[t] for t in tests)),
        "GEN_FZ": str(sum(ppo[t] < fz[t] for t in tests)),
        "GEO_PPO": geo(ppo),
        "GEO_PID": geo(pid),
        "GEO_FZ": geo(fz),
        "SEEDS": ", ".join(map(str, seeds[:-1])) + f" and {seeds[-1]}",
        "_losses": ",".join(sorted(t for t in tests if ppo[t] > pid[t])),
    }


def _claims_block(name: str) -> str:
    """The text between ``<!-- claims: NAME -->`` and its end marker, on the page that has it."""
    pages = [p for p in PAGES.values() if f"<!-- claims: {name} -->" in p.text]
    assert len(pages) == 1, f"claims block {name!r} on {len(pages)} pages"
    return pages[0].between(name)


def test_readme_rl_claims_match_the_rl_runs() -> None:
    from benchmarks.readme import RL_ROWS, curve_at

    f = rl_figures()
    block = " ".join(_claims_block("rl").split())
    for key, text in (
        (
            "RES",
            f"RL row is the residual PPO on the force loop: {f['RES_M']} mm at trial 30 "
            f"({f['RES_LO']}–{f['RES_HI']}, 5 seeds), below its base's {f['BASE_M']} mm",
        ),
        ("REACH", f"reached 0.5 mm at {f['RES_REACH']} M env steps"),
        ("QF", f"`q-ilc-force`, at {f['QF_M']} mm in the same run"),
        ("RATIO", f"by {f['RATIO']}×"),
        (
            "U",
            f"chatters: {f['RES_U']} RMS above 50 Hz**, above the 0.05 a real valve takes "
            f"and its base's {f['BASE_U']}",
        ),
        ("PPO", f"ends at {f['PPO_M']} mm ({f['PPO_LO']}–{f['PPO_HI']}, 3 seeds)"),
        ("PPOU", f"bang-bang ({f['PPO_U']} RMS above 50 Hz)"),
        ("STAG", f"ends at {f['STAG_M']} mm ({f['STAG_LO']}–{f['STAG_HI']}, 3 seeds)"),
        ("STAG1M", f["STAG_1M"]),
        ("STAGU", f"still bang-bang ({f['STAG_U']} above 50 Hz)"),
        ("MEM", f"{f['MEM_M']} mm (3 seeds) against {f['RES_M']} mm without"),
        ("MEMT1", f"trial-30 level ({f['MEM_T1']} mm, mean of seeds)"),
        ("FZ", f"goes from {f['FZ_BASE']} mm"),
        ("FZ2", f"to {f['FZ_M']} mm, not below the grid PID"),
    ):
        assert text in block, key
    assert f["STAG_BELOW"] == "True"  # "every seed below the 8-plant row's mean"
    rows = {r[0] for r in RL_ROWS}
    assert len(rows) == 19
    from benchmarks.readme import rl_rows

    by = {r["label"]: r for r in rl_rows()}
    res = by["residual PPO on the force loop"]
    assert res["seeds"] >= 5 and all(x < min(res["grid_rms30_m"]) for x in res["rms30_m"])
    assert all(x < res["base_rms30_m"] for x in res["rms30_m"])
    assert not all(x < min(res["grid_rms30_m"]) for x in by["PPO, tuned"]["rms30_m"])
    stag = by["PPO, tuned, 128 staggered plants"]
    assert not all(x < min(res["grid_rms30_m"]) for x in stag["rms30_m"])
    assert all(curve_at(c, b) is not None for c in stag["curves"] for b in (500_000, 4_000_000))
    assert all(r["seeds"] >= 3 for r in by.values() if r["method"].startswith("ppo"))


def test_the_sac_rows_are_as_docs_rl_says() -> None:
    from benchmarks.readme import curve_at, rl_rows

    by = {r["label"]: r for r in rl_rows()}
    plain, res = by["SAC, 64 staggered plants"], by["residual SAC on the force loop"]
    stag = by["PPO, tuned, 128 staggered plants"]
    ppo_res = by["residual PPO on the force loop"]
    flat = " ".join(RL.between("sac").split())

    def mm(r: dict) -> str:
        v = 1e3 * np.array(r["rms30_m"])
        return f"{v.mean():.3f} mm ({v.min():.3f}–{v.max():.3f})"

    assert plain["seeds"] == res["seeds"] == 2
    assert all(abs(c[-1][0] - 1e6) < 2e4 for c in plain["curves"] + res["curves"])
    half = 1e3 * np.mean([curve_at(c, 500_000) for c in plain["curves"]])
    ppo1 = 1e3 * np.mean([curve_at(c, 1_000_000) for c in stag["curves"]])
    assert f"Plain SAC is at {mm(plain)} after 1 M steps" in flat
    assert f"({half:.2f} mm at 0.5 M); plain PPO was at {ppo1:.2f} mm at 1 M" in flat
    assert (
        f"smooth, {plain['u_high']:.3f} RMS above 50 Hz against PPO's {stag['u_high']:.3f}" in flat
    )
    assert f"ends at {mm(res)}**, below its base's {1e3 * res['base_rms30_m']:.3f} mm" in flat
    assert f"above residual PPO's {1e3 * np.mean(ppo_res['rms30_m']):.3f} mm" in flat
    assert np.mean(res["rms30_m"]) > np.mean(ppo_res["rms30_m"])
    assert f"({res['u_high']:.3f} above 50 Hz)" in flat and res["u_high"] > 0.05
    runs = [
        r
        for r in json.loads((ROOT / "benchmarks/figures/sac_dev_g4/results.json").read_text())[
            "runs"
        ]
    ]
    speed = [r["info"]["train_steps_per_s"] for r in runs]
    assert f"{min(speed):,.0f}–{max(speed):,.0f} env steps per second" in flat
    from agents.rl.configs import SACConfig

    assert SACConfig().sac_search_steps == 0  # "not searched"
    long = by["SAC, 64 staggered plants, 4 M steps"]
    v = 1e3 * np.array(long["rms30_m"])
    at = [1e3 * np.mean([curve_at(c, b) for c in long["curves"]]) for b in (2e6, 4e6)]
    assert (
        f"plain SAC ends at {v.mean():.3f} mm ({v.min():.3f}–{v.max():.3f}, 2 seeds)**, against "
        f"plain PPO's {1e3 * np.mean(stag['rms30_m']):.3f} mm at the same budget" in flat
    )
    assert f"its curve {at[0]:.2f} / {at[1]:.2f} mm (mean of seeds) after 2 / 4 M" in flat
    assert f"{long['u_high']:.3f} above 50 Hz" in flat and long["u_high"] > 10 * plain["u_high"]


def test_the_16m_ppo_curve_levels_off_as_docs_rl_says() -> None:
    from benchmarks.readme import curve_at, rl_rows

    by = {r["label"]: r for r in rl_rows()}
    long, short = (
        by["PPO, tuned, 128 staggered plants, 16 M steps"],
        by["PPO, tuned, 128 staggered plants"],
    )
    v = 1e3 * np.array(long["rms30_m"])
    at = [1e3 * np.mean([curve_at(c, b) for c in long["curves"]]) for b in (4e6, 8e6, 16e6)]
    flat = " ".join(RL.between("rl").split())
    assert (
        f"levels off: {v.mean():.3f} mm ({v.min():.3f}–{v.max():.3f}, 3 seeds) at trial 30" in flat
    )
    assert f"curve {at[0]:.2f} / {at[1]:.2f} / {at[2]:.2f} mm (mean of seeds)" in flat
    # "its first 4 M steps are the 4 M row's": the same curve points
    for a, b in zip(long["curves"], short["curves"], strict=True):
        assert a[: len(b) - 1] == b[: len(b) - 1]
    assert sorted(v)[0] < 1.0 < sorted(v)[1] and f"one falls to {v.min():.3f} mm" in flat
    grid = 1e3 * min(long["grid_rms30_m"])
    assert v.mean() < grid and sum(x < grid for x in v) == 1  # "two of the three are not"
    assert f"bang-bang ({long['u_high']:.3f} above 50 Hz)" in flat


def test_readme_generalization_claims_match_the_run() -> None:
    f = gen_figures()
    block = " ".join(_claims_block("generalization").split())
    assert f"PID tuned on the same mixture on {f['GEN_PID']} of 9 test tasks" in block
    assert f"below the tuned fuzzy PD on {f['GEN_FZ']} of 9" in block
    assert f["_losses"] == "mismatch-friction,payload-1kg"
    assert (
        f"geometric means are {f['GEO_PPO']} mm (PPO), {f['GEO_PID']} mm (PID), "
        f"{f['GEO_FZ']} mm (fuzzy PD)" in block
    )
    assert f"at or below the PID on {f['SEEDS']} of 9 tasks" in block


def test_readme_generalization_relearner_claims() -> None:
    d = json.loads((ROOT / "benchmarks/figures/generalization/generalization.json").read_text())
    tests = list(d["outside"])
    q = d["relearners"]["q-ilc-force"]
    t1 = [1e3 * q[t]["trial1_m"] for t in tests]
    t10 = [1e3 * q[t]["trial10_m"] for t in tests]
    block = " ".join(_claims_block("generalization").split())
    assert f"feedforward, {min(t1):.2f}–{max(t1):.2f} mm" in block
    assert f"`q-ilc-force` is at {min(t10):.2f}–{max(t10):.2f} mm" in block
    steps = {q[t]["steps_to_trial10"] for t in tests}
    tf = {d["relearners"]["wilc-tf"][t]["steps_to_trial10"] for t in tests}
    assert len(steps) == 1 and len(tf) == 1
    assert f"for {steps.pop() / 1e6:.2f} M env steps on each task" in block
    assert f"`wilc-tf` {tf.pop() / 1e6:.2f} M" in block
    for i, t in enumerate(tests):  # the force loop's trial 1 beats every fixed controller
        fixed = [np.mean(d["fixed"][m]["test"][t]) for m in ("pid-dr", "fuzzy-pd-dr")]
        ppo = np.mean([np.mean(r["test"][t]) for r in d["ppo"]])
        assert t1[i] < 1e3 * min([*fixed, ppo]), t
    rl = " ".join(_claims_block("rl").split())
    runs = json.loads((ROOT / "benchmarks/figures/rl_residual/results.json").read_text())["runs"]
    qf = [r["total_steps"] for r in runs if r["method"] == "q-ilc-force"]
    assert f"({np.mean(qf) / 1e6:.2f} M env steps in all" in rl
    from benchmarks.readme import rl_rows

    mem = next(r for r in rl_rows() if "memory" in r["label"])
    assert all(x < min(mem["grid_rms30_m"]) for x in mem["rms30_m"])


def test_readme_rl_repeat_diagnostic_claim() -> None:
    res = json.loads((ROOT / "benchmarks/figures/rl_residual_repeat1/results.json").read_text())
    assert res["meta"]["settings"]["methods"] == ["ppo-residual"]
    rs = [r for r in res["runs"] if r["method"] == "ppo-residual"]
    assert all(r["config"]["rl_repeat"] == 1 for r in rs) and len(rs) == 2
    u = np.mean([r["diagnostics"]["u_rms_above_high"] for r in rs])
    m = 1e3 * np.mean([r["rms_per_trial_m"][29] for r in rs])
    block = " ".join(_claims_block("rl").split())
    assert f"the command has {u:.3f} above 50 Hz and the RMS is {m:.3f} mm" in block
    assert u > 0.05  # it still chatters: the hold is not the cause


def test_readme_rl_search_figures() -> None:
    s1 = json.loads((ROOT / "benchmarks/figures/ppo_search/search.json").read_text())
    s2 = json.loads((ROOT / "benchmarks/figures/ppo_search_residual_force/search.json").read_text())
    from agents.rl.configs import PPOConfig, PPOResidualConfig

    assert RL.claim(f"({s1['total_env_steps'] / 1e6:.2f} M training steps as the search")
    assert RL.claim(f"{PPOConfig().ppo_search_steps / 1e6:.2f} M with its 244 evaluation trials")
    assert 244 == sum(len(t["curve"]) for t in s1["trials"]) + sum(
        len(r["curve"]) for r in s1["refine"]["runs"]
    )
    assert RL.claim(f"12 settings at 200 k steps ({s2['total_env_steps'] / 1e6:.2f} M recorded;")
    assert RL.claim(f"{PPOResidualConfig().ppo_search_steps / 1e6:.2f} M with its evaluation")
    twins = {t["number"]: t for t in s1["trials"]}
    assert twins[2]["params"] == twins[3]["params"]  # the same settings, two seeds
    lo, hi = sorted(1e3 * twins[n]["value_m"] for n in (2, 3))
    assert RL.claim(f"the same settings ended at {lo:.1f} and {hi:.1f} mm on two seeds")
    runs = json.loads((ROOT / "benchmarks/figures/rl_residual/results.json").read_text())["runs"]
    grid = np.mean([r["rms_per_trial_m"][29] for r in runs if r["method"] == "grid-pid"])
    assert RL.claim(f"grid PID of the `rl_residual` run ({1e3 * grid:.3f} mm)")


def test_readme_generalization_memory_claims() -> None:
    d = json.loads(
        (ROOT / "benchmarks/figures/generalization_memory/generalization.json").read_text()
    )
    assert "--memory" in d["argv"] and "--trials" in d["argv"]
    tests = list(d["outside"])

    def mean_at(t: str, k: int) -> float:
        return float(np.mean([np.mean([x[k] for x in r["test_trials"][t]]) for r in d["ppo"]]))

    def geo(k: int) -> str:
        return f"{1e3 * np.exp(np.mean([np.log(mean_at(t, k)) for t in tests])):.2f}"

    block = " ".join(_claims_block("generalization").split())
    assert f"its first trial is at {geo(0)} mm" in block
    assert f"{gen_figures()['GEO_PPO']} mm without memory" in block
    assert f"to {geo(9)} mm by trial 10" in block
    assert all(mean_at(t, 9) > mean_at(t, 0) for t in tests)  # "rises on every test task"


def test_readme_generalization_budget_claim() -> None:
    d = json.loads((ROOT / "benchmarks/figures/generalization/generalization.json").read_text())
    pid, fz = (d["fixed"][m]["env_steps"] for m in ("pid-dr", "fuzzy-pd-dr"))
    rl = {r["env_steps"] for r in d["ppo"]}
    assert max(pid, fz) <= min(rl)  # up to the same budget
    assert RL.claim(f"16 candidates: {pid / 1e6:.2f} M and {fz / 1e6:.2f} M of the 3 M")


# --- the README: size, quick start, the headline table ---------------------------------------

#: the headline's families, as the README names them
FAMILIES = {
    "feedback": ("zn-pid", "grid-pid", "fuzzy-pd", "force-pd"),
    "ILC": ("p-ilc", "q-ilc", "noilc", "q-ilc-force", "noilc@force-pd", "noilc@observer-pd"),
    "wavelet ILC": ("wilc-paper", "wilc-ga", "wilc-force", "wilc-tf"),
    "RL": ("ppo", "ppo-residual"),
}
#: the default-task runs a headline row may come from, in the README's tie order
DEFAULT_RUNS = ("rl_residual", "suite", "precision", "noilc_force", "rl_ppo_staggered", "rl_ppo")


def test_readme_is_short_and_starts_with_the_quick_start() -> None:
    assert len(README.text.encode()) <= 15_000
    ci = (ROOT / ".ci/run").read_text().strip().splitlines()[-1]
    first_screen = "\n".join(README.text.splitlines()[:40])
    main_job = (
        'python3 -m venv .venv && .venv/bin/pip install torch==2.13.0 -e ".[rl]" && '
        ".venv/bin/pneumatic-servo bench"
    )
    assert main_job in first_screen.splitlines()
    assert ci in first_screen.splitlines()  # the test command is CI's, verbatim


def _default_rows() -> dict[str, tuple[str, list]]:
    """{method: (run, its default-task rows)}: the run with the most seeds that has the method
    at 30 trials or more, ties in :data:`DEFAULT_RUNS` order."""
    out: dict[str, tuple[str, list]] = {}
    for run in DEFAULT_RUNS:
        by: dict[str, list] = {}
        for r in _rows(run):
            if r["task"] == "default" and len(r["rms_per_trial_m"]) >= 30:
                by.setdefault(r["method"], []).append(r)
        for m, rs in by.items():
            if m not in out or len(rs) > len(out[m][1]):
                out[m] = (run, rs)
    return out


def _test_ratios(run: str) -> dict[str, float]:
    """{method: median over the repeatable test tasks of RMS / ZN-PID at trial 30} of a suite
    run, each mean over seeds."""
    res = json.loads((ROOT / f"benchmarks/figures/{run}/results.json").read_text())
    tasks = [t for t, v in res["meta"]["tasks"].items() if v["split"] == "test" and v["repeatable"]]

    def t30(task: str, m: str) -> float:
        return float(
            np.mean(
                [
                    r["rms_per_trial_m"][29]
                    for r in res["runs"]
                    if (r["task"], r["method"]) == (task, m)
                ]
            )
        )

    methods = {r["method"] for r in res["runs"]}
    return {m: float(np.median([t30(t, m) / t30(t, "zn-pid") for t in tasks])) for m in methods}


def _headline_cells() -> dict[str, list[str]]:
    from benchmarks.readme import blocks_in

    table = blocks_in(README.text)["headline"]
    rows = [line for line in table.splitlines() if line.startswith("| ")][1:]
    return {cells[0]: cells for cells in ([c.strip() for c in r.split("|")[1:-1]] for r in rows)}


def _own_budget(r: dict) -> int:
    """A row's budget under the one rule, from its stored figures: an RL row of a run made
    before the rule stored its search inside and did not count its evaluation trials (one per
    curve point, three with trial memory)."""
    info = r["info"]
    if "curve" not in info or "eval_steps" in info:
        return int(r["tuning_steps"])
    trials = 3 if r["config"].get("rl_memory", 0) > 0 else 1
    evals = len(info["curve"]) * trials * r["n_steps_per_trial"]
    return int(r["tuning_steps"] - info["search_steps"] + evals)


def test_readme_headline_cells_match_the_committed_runs() -> None:
    cells = _headline_cells()
    rows = _default_rows()
    test = _test_ratios("suite") | _test_ratios("force_test")

    def mean30(m: str) -> float:
        return float(np.mean([r["rms_per_trial_m"][29] for r in rows[m][1]]))

    best = {}
    for family, members in FAMILIES.items():
        c = cells[family]
        m = min((x for x in members if x in rows), key=mean30)
        best[family] = m
        run, rs = rows[m]
        v = 1e3 * np.array([r["rms_per_trial_m"][29] for r in rs])
        assert c[1] == f"`{m}`", family
        assert c[2] == f"{v.mean():.3f} ({v.min():.3f}–{v.max():.3f}, {len(rs)} seeds)", family
        assert c[3] == f"{np.mean([r['diagnostics']['u_rms_above_high'] for r in rs]):.3f}"
        # a row's own budget: a design-time search (recorded in older runs' budgets) is beside
        own = [_own_budget(r) for r in rs]
        steps = np.mean([o + 30 * r["n_steps_per_trial"] for o, r in zip(own, rs, strict=True)])
        assert c[4] == f"{steps / 1e6:.2f} M" and c[5] == f"`{run}`", family
        on_test = [x for x in members if x in test]
        if on_test:
            t = min(on_test, key=test.get)
            assert (c[6], c[7]) == (f"`{t}`", f"{test[t]:.3f}"), family
        else:
            assert (c[6], c[7]) == ("not run", "–"), family
    oracles = {
        lp: json.loads((ROOT / f"benchmarks/figures/oracle/oracle_default_{lp}.json").read_text())
        for lp in ("paper", "ga", "force")
    }
    lp = min(oracles, key=lambda k: oracles[k]["replayed_mean_rms_m"])
    o = oracles[lp]
    c = cells["oracle (model access, not a learner)"]
    assert c[1] == f"`oracle`, {lp} loop"
    from benchmarks.readme import suite_oracles

    aware = suite_oracles()[("default", lp)]
    assert c[2] == (
        f"{1e3 * o['replayed_mean_rms_m']:.3f} with the noise replayed "
        f"({1e3 * o['noise_free_rms_m']:.3f} noise-free); {1e3 * aware:.3f} searched under the "
        "noise"
    )
    assert c[4] == f"{(o['search_env_steps'] + o['loop_tuning_steps']) / 1e6:.2f} M"
    assert "best" not in " ".join(c).lower()
    # the line under the table: the best WILC against the best RL row, and the lowest of all
    w, r = best["wavelet ILC"], best["RL"]
    top = min(best.values(), key=mean30)
    top_test = min(test, key=test.get)
    assert README.claim(
        f"the best WILC row, `{w}`, ends trial 30 at {1e3 * mean30(w):.3f} mm, the best RL row, "
        f"`{r}`, at {1e3 * mean30(r):.3f} mm: RL's error is {mean30(r) / mean30(w):.2f}× the "
        f"WILC's. Lowest of all learners and loops: `{top}`, {1e3 * mean30(top):.3f} mm on the "
        f"default task; on the test split `{top_test}`, {test[top_test]:.3f} of ZN-PID."
    )
    # every run a row comes from is listed with the command it recorded
    for run in {rows[best[f]][0] for f in FAMILIES}:
        argv = json.loads((ROOT / f"benchmarks/figures/{run}/results.json").read_text())
        assert README.claim(f"`{run}`: `pneumatic-servo bench {' '.join(argv['meta']['argv'])}`")


def test_readme_paper_law_claim() -> None:
    rows = [r for r in _rows("suite") if (r["task"], r["method"]) == ("default", "wilc-paper")]
    m = 1e3 * np.mean([r["rms_per_trial_m"][29] for r in rows])
    assert README.claim(f"(`wilc-paper`) ends at {m:.2f} mm")


# --- robustness ---------------------------------------------------------------------------


def test_results_robustness_claims_match_the_run() -> None:
    res = json.loads((ROOT / "benchmarks/figures/robustness/robustness.json").read_text())
    t = {m: {v: 1e3 * c[-1] for v, c in row.items()} for m, row in res["rms_true_m"].items()}
    variants = list(res["variants"])
    block = " ".join(_claims_block("robustness").split())
    force = ("q-ilc-force", "wilc-tf")
    for m in ("force-pd", "q-ilc-force", "wilc-tf", "ppo-residual"):
        assert m in t and set(t[m]) == set(variants), m
    assert res["settings"]["ppo_steps"] == 300_000 and not res["settings"]["no_residual"]
    best = {v: min(t, key=lambda m: t[m][v]) for v in variants}
    won = [v for v in variants if best[v] in force]
    assert f"lowest on {len(won)} of {len(variants)} variants" in block
    for v in variants:
        if v not in won:
            assert f"{v} ({best[v]}, {t[best[v]][v]:.3f} mm)" in block, v
    worst = max(variants, key=lambda v: min(t[m][v] for m in force))
    assert f"at most {min(t[m][worst] for m in force):.3f} mm ({worst})" in block
    fp = {v: t["force-pd"][v] for v in variants}
    hi = max(fp, key=fp.get)
    assert (
        f"`force-pd` alone from {fp['nominal']:.3f} mm nominal to {fp[hi]:.3f} mm ({hi})" in block
    )
    r = t["ppo-residual"]
    below = [v for v in variants if r[v] < fp[v]]
    assert f"below its base on {len(below)} of {len(variants)}" in block
    assert f"{r['nominal']:.3f} mm nominal" in block
    ga = t["wilc-ga"]
    assert f"`wilc-ga` {ga['payload-6kg']:.3f} mm" in block
    assert (
        f"PPO is {t['ppo']['nominal']:.1f} mm nominal and degrades most off-nominal: "
        f"{t['ppo']['supply-4bar']:.1f} mm at 4 bar, {t['ppo']['friction-high']:.1f} mm with worn"
    ) in block
    assert max(t["ppo"], key=lambda v: t["ppo"][v]) == "friction-high"
    low = [v for v in variants if r[v] >= fp[v]]
    assert low == ["friction-low"] and f"{r['friction-low']:.3f} mm with low-friction" in block
    fuzzy = ("zn-pid", "grid-pid", "p-ilc", "q-ilc", "wilc-paper", "wilc-ga")
    lost = [v for v in variants if min(fuzzy, key=lambda m: t[m][v]) != "wilc-ga"]
    assert lost == ["payload-1kg"] and min(fuzzy, key=lambda m: t[m]["payload-1kg"]) == "q-ilc"
    assert (
        f"diverge ({t['p-ilc']['payload-6kg']:.3f} and {t['q-ilc']['payload-6kg']:.3f} mm)" in block
    )
    # every figure the claims quote is in the generated table
    from benchmarks.readme import blocks_in

    table = blocks_in(RESULTS.text)["robustness"]
    quoted = re.findall(r"\b\d+\.\d{3}\b", block)
    assert len(quoted) >= 15 and not [x for x in quoted if x not in table]
    assert RESULTS.claim(f"{res['wall_s'] / 60:.0f} min here")


# --- links and attributions -----------------------------------------------------------------


def _slug(heading: str) -> str:
    """GitHub's anchor of a markdown heading."""
    s = heading.strip().lower()
    s = re.sub(r"[^\w\- ]", "", s)
    return s.replace(" ", "-")


def test_pages_links_resolve() -> None:
    """Every relative link of the README and the docs pages names a file that exists, and an
    anchor names a heading of that file."""
    for page in PAGES.values():
        base = (ROOT / page.path).parent
        for target in re.findall(r"\]\(([^)\s]+)\)", page.text):
            if target.startswith(("http://", "https://")):
                continue
            path, _, anchor = target.partition("#")
            file = (base / path).resolve() if path else ROOT / page.path
            assert file.exists(), f"{page.path}: {target}"
            if anchor:
                heads = re.findall(r"(?m)^#+ (.+)$", file.read_text())
                assert anchor in {_slug(h) for h in heads}, f"{page.path}: {target}"


def test_pages_attribute_no_error_figure_to_the_paper() -> None:
    """The paper's only error figure is its GA fitness, 3.9736e-5 without a unit: no page
    converts it into a length and attributes that to the paper."""
    for page in PAGES.values():
        for bad in ("39.7 µm", "0.040 mm", "paper's 2 Hz", "paper reports"):
            assert bad not in page.text, (page.path, bad)
    assert PAPER.claim("3.9736 × 10⁻⁵, without a unit")


def test_readme_status_claims() -> None:
    """The README's one-line results, of NOILC and of the RL side, from the committed runs."""
    from benchmarks.readme import headline_rows, noilc_dev_figures, observer_figures, rl_rows

    rows = [f["default"] for f in headline_rows()["families"]]
    low = min(rows, key=lambda r: float(np.mean(r["rms_m"])))
    assert low["method"] == "noilc@force-pd" and low["run"] == "noilc_force"
    nf = observer_figures("noilc_force", ("noilc@force-pd",))["noilc@force-pd"]
    assert max(nf["t10"]) <= 1e-4
    assert README.claim(
        "is the headline table's lowest row on the default task "
        f"({1e3 * float(np.mean(low['rms_m'])):.3f} mm at trial 30, every seed within 0.10 mm "
        "at trial 10) but fails on the held-out trapezoid"
    )
    tr = noilc_dev_figures("test")["shape-trapezoid"]
    assert tr["noilc@force-pd"] > 2 * tr["force"]  # "fails"

    by = {r["label"]: r for r in rl_rows()}
    res = by["residual PPO on the force loop"]
    ratio = np.mean(res["rms30_m"]) / res["base_rms30_m"]
    assert 0.4 <= ratio <= 0.6 and README.claim("halves its base's error but trails the best ILC")
    qf = [r for r in _rows("rl_residual") if r["method"] == "q-ilc-force"]
    assert np.mean(res["rms30_m"]) > np.mean([r["rms_per_trial_m"][29] for r in qf])
    assert res["u_high"] > 0.05  # "chatters"
    ppo = by["PPO, tuned"]
    assert min(ppo["rms30_m"]) > max(ppo["grid_rms30_m"])
    assert README.claim("plain PPO stays above the grid-tuned PID after 4 M steps")
    frozen = by["residual PPO on the observer loop + frozen NOILC, log-std −3"]
    assert max(frozen["rms30_m"]) <= 1e-4 and frozen["seeds"] == 5
    runs = json.loads((FIGURES_RL / "rl_residual_ilc_observer/results.json").read_text())["runs"]
    hf = [r["diagnostics"]["u_rms_above_high"] for r in runs if r["method"].startswith("ppo")]
    assert len(hf) == 5 and max(hf) <= 0.05
    assert README.claim(
        "with less exploration, it ends within 0.10 mm and the valve's 0.05 on every seed "
        f"({1e3 * np.mean(frozen['rms30_m']):.3f} mm"
    )
    force = by["residual PPO on the force loop + frozen NOILC, log-std −3, range 0.1"]
    runs = json.loads((FIGURES_RL / "rl_residual_ilc_force/results.json").read_text())["runs"]
    hf = [r["diagnostics"]["u_rms_above_high"] for r in _by_seed(runs, "ppo-residual")]
    ilc = [r["rms_per_trial_m"][29] for r in _by_seed(runs, "noilc@force-pd")]
    assert np.mean(force["rms30_m"]) < np.mean(frozen["rms30_m"])  # "lower still"
    assert all(x < y for x, y in zip(force["rms30_m"], ilc, strict=True))
    over = [h for h in hf if h > 0.05]
    assert len(hf) == 5 and len(over) == 2 and f"{max(over) - 0.05:.3f}" == "0.001"
    assert README.claim(
        f"lower still ({1e3 * np.mean(force['rms30_m']):.3f} mm, below that ILC on every seed) "
        "but 0.001 over the 0.05 on two of five seeds"
    )
    tau = by["the same with a 10 ms action low-pass, seeds 2–9"]
    runs = json.loads((FIGURES_RL / "rl_residual_ilc_force_tau10_fresh/results.json").read_text())
    ilc = [r["rms_per_trial_m"][29] for r in _by_seed(runs["runs"], "noilc@force-pd")]
    assert tau["seeds"] == 8 and abs(np.mean(tau["rms30_m"]) - np.mean(ilc)) < 2e-6  # "level"
    assert README.claim(
        "and with a 10 ms low-pass on its action too within both lines on all ten seeds "
        f"({1e3 * np.mean(tau['rms30_m']):.3f} mm on eight fresh ones, level with that ILC)"
    )
    d = json.loads((ROOT / "benchmarks/figures/generalization/generalization.json").read_text())
    tests = list(d["outside"])
    ppo_t1 = {t: np.mean([np.mean(r["test"][t]) for r in d["ppo"]]) for t in tests}
    fixed = {
        t: min(np.mean(d["fixed"][m]["test"][t]) for m in ("pid-dr", "fuzzy-pd-dr")) for t in tests
    }
    assert sum(ppo_t1[t] <= fixed[t] for t in tests) > len(tests) / 2  # "most test tasks"
    for m, per in d["relearners"].items():  # "beat all three by their tenth trial"
        for t in tests:
            assert per[t]["trial10_m"] < min(ppo_t1[t], fixed[t]), (m, t)
    assert README.claim(
        "the learners that relearn on each task beat all three by their tenth trial"
    )


def test_the_stribeck_claims_match_the_stribeck_run() -> None:
    page = " ".join((ROOT / "docs/results.md").read_text().split())
    quick = {r["method"]: r["final_rms_m"] for r in _rows("quick")}
    by: dict = {}
    for r in _rows("stribeck"):
        by.setdefault(r["method"], {})[r["task"]] = r["final_rms_m"]
    assert set(by) == set(quick)  # every default row, on both tasks
    slow = [m for m in by if by[m]["stribeck-5mm-s"] < quick[m]]
    fast = [m for m in by if by[m]["stribeck-50mm-s"] > quick[m]]
    assert f"At 5 mm/s {len(slow)} of the {len(by)} rows end lower" in page
    assert f"at 50 mm/s {len(fast)} of {len(by)} end higher" in page
    force = [by[m]["stribeck-50mm-s"] / quick[m] for m in by if "force" in m or m == "wilc-tf"]
    force.append(by["ppo-residual"]["stribeck-50mm-s"] / quick["ppo-residual"])
    assert f"force-loop rows by {min(force):.2f}–{max(force):.2f}×" in page
    r = [by[m]["stribeck-50mm-s"] / quick[m] for m in ("q-ilc", "noilc")]
    assert f"by {r[0]:.2f}× and {r[1]:.2f}×" in page


def test_precision_constraint_claims_match_the_precision_run() -> None:
    """The constraint paragraph of docs/precision.md: every figure from the precision run, and
    ZN-PID's peak speed where the paragraph says (one trial of it, re-run)."""
    import gymnasium as gym

    from agents import methods
    from pneumatic_gym.config import TrialConfig

    text = _claims_block("precision_constraints")
    rows = _rows("precision")
    cons = [r["constraints"] for r in rows]
    assert all(c["violations_per_trial"] == 0 and c["impacts_per_trial"] == 0 for c in cons)
    peak_p = max(c["peak_pressure_pa"] for c in cons)
    assert peak_p < TrialConfig().params.gas.P_s and f"at most {peak_p / 1e5:.2f} bar abs" in text
    fuzzy = [r for r in rows if r["method"] in ("zn-pid", "q-ilc", "wilc-paper", "wilc-ga")]
    force = [r for r in rows if r["method"] in ("force-pd", "q-ilc-force", "wilc-force", "wilc-tf")]
    v_fuzzy = max(r["constraints"]["peak_speed_m_s"] for r in fuzzy)
    v_force = max(r["constraints"]["peak_speed_m_s"] for r in force)
    ref = TrialConfig().reference_array
    v_ref = float(np.max(np.abs(np.diff(ref)))) / TrialConfig().dt
    stroke = TrialConfig().params.cylinder.stroke
    gap = min(ref.min(), stroke - ref.max())
    assert f"the reference stays {round(1e3 * gap)} mm from both caps" in text
    assert f"one peak speed, {v_fuzzy:.3f} m/s" in text and f"reference's {v_ref:.3f} m/s" in text
    assert round(v_fuzzy / v_ref) == 3 and f"within {v_force:.3f} m/s" in text
    # ZN-PID's peak: near 0.53 s of its trial
    built = methods.get("zn-pid").build(TrialConfig(), seed=0)
    env = gym.make("PneumaticServo-v0")
    obs, info = env.reset(seed=1)
    agent = built.agent
    agent.begin_trial(1, 4000, 1e-3)
    speed = []
    for _ in range(4000):
        seen = {k: np.asarray([v]) for k, v in info.items() if k not in ("y_true", "p_a", "p_b")}
        obs, _, _, _, info = env.step(np.asarray(agent.act(obs[None], seen)).reshape(1))
        speed.append(info["piston_speed"])
    assert abs(int(np.argmax(speed)) * 1e-3 - 0.53) < 0.01 and "near 0.53 s" in text


def test_safe_rl_claims_match_the_safe_rl_runs() -> None:
    """docs/rl.md's safe-RL paragraph: every figure from the two committed runs."""
    from agents.bench.results import summarize_run, upgrade

    text = " ".join(_claims_block("safe_rl").split())

    def summary(name: str) -> dict:
        res = json.loads((ROOT / f"benchmarks/figures/{name}/results.json").read_text())
        return summarize_run(upgrade(res))["default"]

    dual, shaped = summary("safe_rl"), summary("safe_rl_shaped")
    lam = [
        r["info"]["lagrangian"][-1][1] for r in _rows("safe_rl") if r["method"] == "ppo-lagrangian"
    ]
    assert f"drove λ to {min(lam):.0f}–{max(lam):.0f}" in text
    d, p, s = dual["ppo-lagrangian"], dual["ppo"], shaped["ppo-lagrangian"]
    assert f"chattered ({d['diagnostics']['u_rms_above_high']:.3f} of" in text
    assert f"ended at {1e3 * d['final_rms_m'][0]:.3f} mm" in text
    assert f"with {d['constraints']['violations_per_trial']:.1f} violating steps" in text
    assert f"PPO's {1e3 * p['final_rms_m'][0]:.3f} mm and" in text
    assert f"{p['constraints']['violations_per_trial']:.1f}. **A fixed" in text
    assert d["final_rms_m"][0] > p["final_rms_m"][0]  # "dual ascent lost"
    assert f"ended at {1e3 * s['final_rms_m'][0]:.3f} mm with" in text
    assert f"{s['constraints']['violations_per_trial']:.1f} violating steps per trial, none" in text
    per_seed = sorted(
        r["constraints"]["violations_per_trial"]
        for r in _rows("safe_rl_shaped")
        if r["method"] == "ppo-lagrangian"
    )
    assert per_seed[:2] == [0.0, 0.0] and f"on {per_seed[2]:.1f} steps" in text
    for m in ("q-ilc-force", "wilc-tf"):
        c = dual[m]["constraints"]
        assert c["violations_per_trial"] == 0 and f"{c['peak_speed_m_s']:.3f}" in text
    assert f"({dual['zn-pid']['constraints']['violations_per_trial']:.1f} steps" in text


def test_suite_constraint_claims_match_the_suite_run() -> None:
    """docs/results.md's paragraph on the suite's constraint figures."""
    text = " ".join(_claims_block("suite_constraints").split())
    rows = _rows("suite")
    tasks = {r["task"] for r in rows}
    broke: dict[str, set[str]] = {}
    hardest: dict[str, tuple[float, str]] = {}
    for r in rows:
        c = r["constraints"]
        if c["violations_per_trial"] > 0:
            broke.setdefault(r["method"], set()).add(r["task"])
        if c["max_impact_energy_j"] > hardest.get(r["method"], (0.0, ""))[0]:
            hardest[r["method"]] = (c["max_impact_energy_j"], r["task"])
    assert f"on {len(broke['p-ilc'])} of the {len(tasks)} tasks" in text
    assert f"NOILC on {len(broke['noilc'])}," in text and f"Q-ILC on {len(broke['q-ilc'])}," in text
    assert broke["q-ilc"] == {"mismatch-payload"}
    e, task = hardest["noilc"]
    assert f"{1e3 * e:.0f} mJ on `{task}`" in text
    assert f"up to {1e3 * hardest['q-ilc'][0]:.0f} mJ" in text
    assert set(broke) == {"p-ilc", "noilc", "q-ilc"}  # the others keep every rating
    assert all(
        r["constraints"]["max_impact_energy_j"] <= 0.1
        for r in rows
        if r["method"] in ("zn-pid", "grid-pid", "wilc-paper", "wilc-ga")
    )


OBSERVER = Page("docs/observer.md")


def test_observer_sweep_claims_match_the_sweep() -> None:
    """docs/observer.md's design claims, from ``python -m benchmarks.observer_sweep``."""
    res = json.loads((ROOT / "benchmarks/figures/observer_sweep/sweep.json").read_text())
    row = {(r["task"], r["case"]): r for r in res["rows"]}
    flat = " ".join(OBSERVER.between("observer_sweep").split())

    def mm(task: str, case: str, key: str = "rms_m") -> str:
        return f"{1e3 * row[(task, case)][key]:.3f}"

    def hf(task: str, case: str) -> str:
        return f"{row[(task, case)]['u_above_50hz']:.3f}"

    d, p = ("default", "defaults"), ("default", "plain 1 ms force filter")
    assert f"{hf(*d)} against {hf(*p)} for a plain 1 ms filter" in flat
    assert f"({mm(*d, 'nonrepeatable_m')} against {mm(*p, 'nonrepeatable_m')} mm)" in flat
    assert f"({mm(*d)} against {mm(*p)} mm)" in flat
    v, va = ("valve-lag-8ms", "defaults"), ("valve-lag-8ms", "no adaptation to the valve's lag")
    assert (
        f"chatters ({hf(*va)}) and its non-repeatable error is {mm(*va, 'nonrepeatable_m')}" in flat
    )
    assert f"these are {hf(*v)} and {mm(*v, 'nonrepeatable_m')} mm" in flat
    assert f"({mm(*v)} against {mm(*va)} mm)" in flat
    c, cs = ("stroke-cap-end", "defaults"), ("stroke-cap-end", "no flow-gain schedule")
    assert f"({mm(*c)} against {mm(*cs)} mm)" in flat
    w90, z12 = ("default", "ω_n 90 rad/s"), ("default", "ζ 1.2")
    assert f"({mm(*w90, 'nonrepeatable_m')}, {mm(*z12, 'nonrepeatable_m')} mm)" in flat
    assert f"α = 0.5 gives {mm('default', 'α 0.5', 'nonrepeatable_m')} mm" in flat
    base = row[d]["nonrepeatable_m"]
    assert row[w90]["nonrepeatable_m"] > base and row[z12]["nonrepeatable_m"] > base
    assert row[("default", "α 0.5")]["nonrepeatable_m"] > base


def test_observer_family_claims_match_the_families_run() -> None:
    from benchmarks.readme import (
        FAMILY_FORCE,
        FAMILY_FUZZY,
        FAMILY_OBSERVER,
        family_figures,
        rows_with,
        suite_oracles,
    )

    dev, test = family_figures("observer_families_dev"), family_figures("observer_families_test")
    flat = " ".join(OBSERVER.between("observer_families").split())

    def best(r: dict, rows: tuple[str, ...]) -> float:
        return min(r[m] for m in rows)

    zn, fz = [], []
    for f, tasks in ((dev, ("valve-lag-8ms", "stroke-cap-end")),
                     (test, ("valve-lag-5ms", "stroke-rod-end"))):  # fmt: skip
        for t in tasks:
            b = best(f[t], (*FAMILY_FORCE, *FAMILY_OBSERVER))
            zn.append(b / f[t]["zn-pid"])
            fz.append(b / best(f[t], FAMILY_FUZZY))
    assert max(zn) < 0.1 and max(fz) < 1
    assert f"at {zn[0]:.3f} and {zn[1]:.3f} of ZN-PID on the dev tasks" in flat
    assert f"{zn[2]:.3f} and {zn[3]:.3f} on the test tasks" in flat
    assert f"and {min(fz):.2f}–{max(fz):.2f} of the best fuzzy-loop learner" in flat
    cap, v8, v5, rod = (dev["stroke-cap-end"], dev["valve-lag-8ms"], test["valve-lag-5ms"],
                        test["stroke-rod-end"])  # fmt: skip
    mm = lambda x: f"{1e3 * x:.3f}"  # noqa: E731
    assert best(cap, FAMILY_OBSERVER) < best(cap, FAMILY_FORCE)
    assert (
        f"{mm(best(cap, FAMILY_OBSERVER))} mm against the force loop's "
        f"{mm(best(cap, FAMILY_FORCE))} mm" in flat
    )
    for r in (v8, v5):
        assert min(FAMILY_FORCE, key=lambda m: r[m]) == "wilc-tf"
        assert min(FAMILY_OBSERVER, key=lambda m: r[m]) == "wilc-tf@observer-pd"
        assert r["wilc-tf"] < r["wilc-tf@observer-pd"]
    assert f"`wilc-tf` at {mm(v8['wilc-tf'])} mm against `wilc-tf@observer-pd`'s" in flat
    assert f"{mm(v8['wilc-tf@observer-pd'])} mm" in flat
    design = _rows("families_dev")
    t30 = lambda rs, m, t: np.mean([r["rms_per_trial_m"][29] for r in rs  # noqa: E731
                                    if r["method"] == m and r["task"] == t])  # fmt: skip
    was = min(t30(design, m, "valve-lag-8ms") for m in FAMILY_FORCE)
    assert f"at the design bandwidths the force loop's best was {mm(was)} mm" in flat
    assert f"diverges on {v8['diverged']['q-ilc@observer-pd']} of {v8['seeds']} seeds" in flat
    assert v5["diverged"]["q-ilc@observer-pd"] == 2
    o = suite_oracles()
    obs, frc = o[("valve-lag-8ms", "observer-pd")], o[("valve-lag-8ms", "force")]
    assert obs > 0.1 * v8["zn-pid"] > frc
    assert f"oracle on `valve-lag-8ms` is {mm(obs)} mm, {obs / v8['zn-pid']:.3f} of" in flat
    assert f"The adapted force loop's is {mm(frc)} mm" in flat
    assert f"`wilc-tf` is at {mm(v5['wilc-tf'])} mm against" in flat
    assert f"observer loop's {mm(v5['wilc-tf@observer-pd'])} mm" in flat
    assert f"better too, {mm(rod['wilc-tf'])} against {mm(rod['wilc-tf@observer-pd'])} mm" in flat
    rows = [r for r in rows_with("families_test", "test") if r["task"] == "stroke-rod-end"]
    hf = {
        loop: max(r["diagnostics"]["u_rms_above_high"] for r in rows if r["method"] in ms)
        for loop, ms in (("force", FAMILY_FORCE), ("observer", FAMILY_OBSERVER))
    }
    assert f"have {hf['force']:.3f} above 50 Hz on their worst seed" in flat
    assert f"(the observer loop's rows {hf['observer']:.3f})" in flat


def test_observer_claims_match_the_observer_run() -> None:
    from benchmarks.readme import observer_figures

    f = observer_figures()
    flat = " ".join(OBSERVER.between("observer").split())

    def mm(row: str, key: str) -> str:
        return f"{1e3 * f[row][key]:.3f}"

    o, fp = "observer-pd", "force-pd"
    assert f"{mm(o, 'nonrepeatable')} against {mm(fp, 'nonrepeatable')} mm" in flat
    assert f"({mm(o, 'repeatable')} against {mm(fp, 'repeatable')} mm)" in flat
    assert f[o]["repeatable"] > 2.5 * f[fp]["repeatable"]  # "three times"
    assert f"is at {mm('q-ilc@observer-pd', 't100')} mm at trial 100" in flat
    assert f"against {mm('q-ilc-force', 't100')} mm for `q-ilc-force`" in flat
    assert f["q-ilc@observer-pd"]["t100"] > f["q-ilc-force"]["t100"]
    assert f"repeatable part stays at {mm('q-ilc@observer-pd', 'repeatable')} mm" in flat
    obs = [f[m]["hf"] for m in f if m.endswith("observer-pd")]
    force = [f[m]["hf"] for m in ("force-pd", "q-ilc-force", "wilc-tf")]
    assert max(f[m]["hf"] for m in f) <= 0.05  # "every row's command is within the 0.05 line"
    assert f"observer rows are at {min(obs):.3f}–{max(obs):.3f}" in flat
    assert f"force-loop rows at {min(force):.3f}–{max(force):.3f}" in flat
    assert not any(r["diverged"] for r in f.values())
    assert all(r["pooled"] == 5 for r in f.values())


def test_noilc_claims_match_the_noilc_force_run() -> None:
    from benchmarks.readme import NOILC_ROWS, observer_figures

    f = observer_figures("noilc_force", NOILC_ROWS)
    obs = observer_figures()
    flat = " ".join(OBSERVER.between("noilc_force").split())

    def mm(r: dict[str, object], key: str) -> str:
        return f"{1e3 * r[key]:.3f}"  # type: ignore[operator]

    nf, no, q = f["noilc@force-pd"], f["noilc@observer-pd"], f["q-ilc-force"]
    assert f"trial 30**: {mm(nf, 't30')} mm (mean of 3 seeds) against {mm(q, 't30')}" in flat
    assert min(f[m]["t30"] for m in f) == nf["t30"]  # "the most accurate row at trial 30"
    assert f"At trial 100 it is at {mm(nf, 't100')} against {mm(q, 't100')}" in flat
    a, b, c = nf["t10"]
    assert (
        f"every seed is within 0.10 mm: {1e3 * a:.3f}, {1e3 * b:.3f} and {1e3 * c:.3f} mm" in flat
    )
    assert max(nf["t10"]) <= 1e-4
    assert f"creeps up by {1e6 * (nf['t100'] - nf['t30']):.0f} µm from trial 30" in flat
    qa, qb, qc = q["t10"]
    assert f"`q-ilc-force`'s are {1e3 * qa:.3f}, {1e3 * qb:.3f} and {1e3 * qc:.3f}." in flat
    assert f"at {mm(nf, 'repeatable')} / {mm(nf, 'nonrepeatable')} mm" in flat
    assert f"against {mm(q, 'repeatable')} / {mm(q, 'nonrepeatable')} for `q-ilc-force`" in flat
    assert f"`noilc@observer-pd` at {mm(no, 'repeatable')} / {mm(no, 'nonrepeatable')}." in flat
    assert nf["nonrepeatable"] < q["nonrepeatable"] and nf["repeatable"] > q["repeatable"]
    assert no["nonrepeatable"] < q["nonrepeatable"]
    assert f"NOILC ends at {mm(no, 't100')} mm at trial 100" in flat
    assert f"against {mm(obs['q-ilc@observer-pd'], 't100')} for `q-ilc@observer-pd`" in flat
    assert no["t100"] > nf["t100"]  # "still behind the force loop"
    assert f"{nf['hf']:.3f} for `noilc@force-pd`, {no['hf']:.3f}" in flat
    assert max(r["hf"] for r in f.values()) <= 0.05
    assert not any(r["diverged"] for r in f.values())


def test_noilc_force_claims_of_the_identified_model_match_its_record() -> None:
    """The trial-10 figures with the identified model, from the design run as committed
    before the loop's own model became the default (git history; skipped without it)."""
    from benchmarks import ledger, ledger_data

    try:
        old = ledger.load(
            "benchmarks/figures/noilc_default30/results.json", ledger_data.NOILC_IDENTIFIED
        )
    except ledger.Unavailable:
        pytest.skip("a clone without the history of the identified model's record")
    rows = sorted(
        (r for r in old["runs"] if r["method"] == "noilc@force-pd"), key=lambda r: r["seed"]
    )
    assert all(r["info"]["identification_steps"] > 0 < r["info"]["dc_gain"] for r in rows)
    t10 = [r["rms_per_trial_m"][9] for r in rows]
    flat = " ".join(OBSERVER.between("noilc_force").split())
    over = [v for v in t10 if v > 1e-4]
    assert len(over) == 1 and f"one seed was {1e6 * (over[0] - 1e-4):.2f} µm above" in flat
    assert ", ".join(f"{1e3 * v:.3f}" for v in t10[:2]) + f" and {1e3 * t10[2]:.3f} mm" in flat
    assert f"committed at {ledger_data.NOILC_IDENTIFIED}" in flat


def test_noilc_design_claims_match_the_design_runs() -> None:
    from benchmarks.readme import noilc_design_figures

    rows = {(r["run"], r["row"]): r for r in noilc_design_figures()}
    flat = " ".join(OBSERVER.between("noilc_design").split())
    nf, no, d = "noilc@force-pd", "noilc@observer-pd", "noilc_default30"

    def mm(run: str, row: str, key: str = "last5") -> str:
        return f"{1e3 * rows[(run, row)][key]:.3f}"

    def t10(run: str) -> str:
        return ", ".join(f"{1e3 * v:.3f}" for v in rows[(run, nf)]["t10"])

    assert f"creeps up: {mm('noilc_decay0', no)} mm over" in flat
    assert f"against {mm(d, no)} with the default, its non-repeatable part" in flat
    assert f"part {mm('noilc_decay0', no, 'nonrepeatable')} mm." in flat
    assert f"it is at {mm('noilc_decay0', nf)} against {mm(d, nf)}." in flat
    k0 = [rows[(r, nf)]["last5"] for r in ("noilc_decay3", d, "noilc_decay10")]
    assert f"({1e3 * min(k0):.3f}–{1e3 * max(k0):.3f} mm over" in flat
    obs = {r: rows[(r, no)]["last5"] for r in ("noilc_decay3", d, "noilc_decay10")}
    assert min(obs, key=obs.__getitem__) == d  # "the default ends lowest"
    assert (
        f"lowest ({mm(d, no)}, against {mm('noilc_decay3', no)} for 3 and "
        f"{mm('noilc_decay10', no)} for 10)" in flat
    )
    assert max(rows[(d, nf)]["t10"]) <= 1e-4 and f"every seed** ({t10(d)})" in flat
    for run in ("noilc_decay3", "noilc_force_cutoff10", "noilc_force_cutoff40"):
        assert max(rows[(run, nf)]["t10"]) <= 1e-4, run
    assert rows[("noilc_decay0", nf)]["t10"] == rows[("noilc_decay10", nf)]["t10"]
    over = [v for v in rows[("noilc_decay0", nf)]["t10"] if v > 1e-4]
    assert len(over) == 1 and f"by {1e6 * (over[0] - 1e-4):.2f} µm ({t10('noilc_decay0')})" in flat
    nr5, nro = mm(d, nf, "nonrepeatable"), mm(d, no, "nonrepeatable")
    assert f"is {nr5} mm (force loop) and {nro} (observer" in flat
    assert not [k for k, r in rows.items() if r["nonrepeatable"] <= 4e-5]  # "none is within"
    low = min(rows, key=lambda k: rows[k]["nonrepeatable"])
    assert low == ("noilc_decay3", no)
    assert f"at {mm('noilc_decay3', no, 'nonrepeatable')}, with a repeatable part of" in flat
    assert f"part of {mm('noilc_decay3', no, 'repeatable')}." in flat
    c40 = "noilc_force_cutoff40"
    assert (
        f"{mm(c40, nf)} mm over trials 26–30, {mm(c40, nf, 'repeatable')} repeatable and "
        f"{mm(c40, nf, 'nonrepeatable')} non-repeatable, against the default's "
        f"{mm(d, nf, 'repeatable')} / {nr5}" in flat
    )
    assert f"too high**: {mm('noilc_force_cutoff10', nf)} mm" in flat


def test_noilc_dev_claims_match_the_noilc_dev_run() -> None:
    from agents.bench.aggregate import diverged
    from benchmarks.readme import NOILC_LEARNERS, NOILC_SPLIT_RUNS, noilc_dev_figures

    f = noilc_dev_figures()
    flat = " ".join(OBSERVER.between("noilc_dev").split())
    rep = [t for t, r in f.items() if r["repeatable"]]
    best = {t: min(f[t][m] for m in NOILC_LEARNERS) / f[t]["zn"] for t in rep}
    b20 = [t for t in rep if best[t] <= 0.05]
    assert f"1/20 of ZN-PID on {len(b20)} of the {len(rep)} repeatable dev tasks**" in flat
    assert ", ".join(f"`{t}`" for t in b20) + "." in flat
    worst = max(rep, key=best.__getitem__)
    assert best[worst] <= 0.1 and f"1/10 on all {len(rep)}: the worst is `{worst}` at" in flat
    assert f"at {best[worst]:.3f}, and `valve-lag-8ms` is at {best['valve-lag-8ms']:.3f}" in flat
    design = [r for r in _rows(NOILC_SPLIT_RUNS["dev"]) if r["task"] == "valve-lag-8ms"]
    was = min(
        np.mean([r["rms_per_trial_m"][29] for r in design if r["method"] == m])
        for m in NOILC_LEARNERS
    )
    assert f"({was / f['valve-lag-8ms']['zn']:.3f} at the design bandwidths)" in flat
    miss = [t for t in rep if t not in b20]
    assert f"On the other {len(miss)} tasks" in flat
    for m, name in (("noilc@force-pd", "force"), ("noilc@observer-pd", "observer")):
        r = [f[t]["oracles"][m] / f[t]["zn"] for t in miss]
        assert min(r) > 0.05  # every missed task's oracle misses too
        assert f"the {name} loop's oracle is at {min(r):.3f}–{max(r):.3f} of ZN-PID" in flat or (
            f"the {name} loop's at {min(r):.3f}–{max(r):.3f}" in flat
        )
    below = sum(f[t][m] < f[t]["oracles"][m] for t in rep for m in NOILC_LEARNERS)
    assert f"on {below} of the {2 * len(rep)} (task, row) pairs above" in flat
    within = {m: [t for t in rep if f[t][m] <= 1.5 * f[t]["oracles"][m]] for m in NOILC_LEARNERS}
    out = ", ".join(f"`{t}`" for t in rep if t not in within["noilc@force-pd"])
    assert f"`noilc@force-pd` on {len(within['noilc@force-pd'])} of the 14 (not {out})" in flat
    assert f"`noilc@observer-pd` on {len(within['noilc@observer-pd'])}." in flat
    run = FIGURES_RL / NOILC_SPLIT_RUNS["dev"] / "results.json"
    runs = json.loads(run.read_text())["runs"]
    assert not any(diverged(np.array(r["rms_per_trial_m"])) for r in runs)  # "no seed"
    assert {r["info"]["model_source"] for r in runs} == {"loop model"}  # the defaults' model
    nf = sum(r["noilc@force-pd"] < r["force"] for r in f.values())
    no = sum(r["noilc@observer-pd"] < r["observer"] for r in f.values())
    assert (
        f"on {nf} of the {len(f)} dev tasks" in flat and f"`wilc-tf@observer-pd` on {no}." in flat
    )
    hf = {t: r["hf"] for t, r in f.items() if r["hf"] > 0.05}
    worst = max(hf, key=hf.__getitem__)
    assert f"above the 0.05 line on {len(hf)} tasks**, worst `{worst}` at {hf[worst]:.3f}" in flat
    alone: dict[str, float] = {}
    for r in json.loads((FIGURES_RL / "force_dev" / "results.json").read_text())["runs"]:
        if r["method"] == "force-pd":
            u = r["diagnostics"]["u_rms_above_high"]
            alone[r["task"]] = max(alone.get(r["task"], 0.0), u)
    assert all(alone[t] > 0.05 for t in hf)  # "force-pd alone is above 0.05 on each of the 7"
    assert f"`force-pd` alone is above 0.05 on each of the {len(hf)}" in flat
    v8 = f["valve-lag-8ms"]["hf"]
    was_hf = max(r["diagnostics"]["u_rms_above_high"] for r in design)
    assert f"rows are at {v8:.3f} ({was_hf:.3f} at the design bandwidths)" in flat
    obs = {}
    for r in runs:
        if r["method"] == "noilc@observer-pd":
            u = r["diagnostics"]["u_rms_above_high"]
            obs[r["task"]] = max(obs.get(r["task"], 0.0), u)
    above = {t: u for t, u in obs.items() if u > 0.05}
    assert list(above) == ["freq-2hz", "amp-3mm"]
    assert f"above it on 2: `freq-2hz` ({above['freq-2hz']:.3f}) and `amp-3mm`" in flat
    assert f"`amp-3mm` ({above['amp-3mm']:.3f})." in flat


def test_the_residual_on_a_frozen_ilc_claims() -> None:
    runs = json.loads((FIGURES_RL / "rl_residual_ilc/results.json").read_text())["runs"]
    flat = " ".join(RL.between("rl_residual_ilc").split())

    def mm(x: float) -> str:
        return f"{1e3 * x:.3f}"

    for res, ilc in (
        ("ppo-residual", "noilc@force-pd"),
        ("ppo-residual@observer-pd", "noilc@observer-pd"),
    ):
        mine, base = _by_seed(runs, res), _by_seed(runs, ilc)
        assert len(mine) == 5 and all(r["config"]["rl_base_ilc"] == "noilc" for r in mine)
        v = [r["rms_per_trial_m"][29] for r in mine]
        b = float(np.mean([r["rms_per_trial_m"][29] for r in base]))
        assert f"{mm(np.mean(v))} mm (" in flat or f"at {mm(np.mean(v))} (" in flat
        assert f"({mm(min(v))}–{mm(max(v))}" in flat and f"against {mm(b)} for `{ilc}`" in flat
        assert min(v) > b  # "every seed ends above its ILC row's mean"
        hf = np.mean([r["diagnostics"]["u_rms_above_high"] for r in mine])
        hb = np.mean([r["diagnostics"]["u_rms_above_high"] for r in base])
        assert f"{hf:.3f}" in flat and f"{hb:.3f}" in flat and hf > 0.05
        curves = [r["info"]["curve"] for r in mine]
        first = [c[0][1] for c in curves]
        at400 = [[v for s, v in c if s <= 400_040 * 1.001][-1] for c in curves]
        last = [c[-1][1] for c in curves]
        for xs in (first, at400, last):
            assert f"{mm(min(xs))}–{mm(max(xs))}" in flat
        assert min(last) > max(first)  # "does not come back in 1 M steps"
        assert max(first) < min(at400)  # "moves it away"
        assert all(c[-1][0] >= 1_000_000 for c in curves)


def test_the_less_exploring_residual_on_a_frozen_ilc_claims() -> None:
    check = json.loads((FIGURES_RL / "rl_residual_ilc_logstd3/results.json").read_text())
    ref = json.loads((FIGURES_RL / "rl_residual_ilc/results.json").read_text())["runs"]
    flat = " ".join(RL.between("rl_residual_ilc_logstd3").split())
    assert check["meta"]["configs"]["ppo-residual"]["ppo_log_std_init"] == -3.0

    def cells(rows: list[dict], key: str = "rms") -> str:
        if key == "rms":
            a, b = (f"{1e3 * r['rms_per_trial_m'][29]:.3f}" for r in rows)
        else:
            a, b = (f"{r['diagnostics']['u_rms_above_high']:.3f}" for r in rows)
        return f"{a} and {b}"

    for res, ilc in (
        ("ppo-residual", "noilc@force-pd"),
        ("ppo-residual@observer-pd", "noilc@observer-pd"),
    ):
        mine = _by_seed(check["runs"], res)
        base = [r for r in _by_seed(ref, ilc) if r["seed"] in (0, 1)]
        assert [r["seed"] for r in mine] == [0, 1]
        assert f"{cells(mine)}" in flat and f"against {cells(base)}" in flat
        for m, b in zip(mine, base, strict=True):  # "improves on the frozen ILC"
            assert m["rms_per_trial_m"][29] < b["rms_per_trial_m"][29]
        hf = [r["diagnostics"]["u_rms_above_high"] for r in mine]
        assert cells(mine, "hf") in flat
        assert (max(hf) <= 0.05) == (res == "ppo-residual@observer-pd")
    ilc_hf = cells([r for r in _by_seed(ref, "noilc@force-pd") if r["seed"] < 2], "hf")
    assert f"against the ILC row's {ilc_hf}" in flat


def test_the_residual_on_a_frozen_ilc_five_seed_claims() -> None:
    res = json.loads((FIGURES_RL / "rl_residual_ilc_observer/results.json").read_text())
    force = json.loads((FIGURES_RL / "rl_residual_ilc/results.json").read_text())["runs"]
    flat = " ".join(RL.between("rl_residual_ilc_observer").split())
    assert res["meta"]["configs"]["ppo-residual@observer-pd"]["ppo_log_std_init"] == -3.0

    mine = _by_seed(res["runs"], "ppo-residual@observer-pd")
    ilc = _by_seed(res["runs"], "noilc@observer-pd")
    v = [r["rms_per_trial_m"][29] for r in mine]
    b = [r["rms_per_trial_m"][29] for r in ilc]
    hf = [r["diagnostics"]["u_rms_above_high"] for r in mine]
    assert len(v) == 5 and max(v) <= 1e-4 and max(hf) <= 0.05  # "every seed within"
    listed = f"{_listed(v)} mm"
    assert listed in flat and f"(mean {1e3 * np.mean(v):.3f})" in flat
    assert f"with {min(hf):.3f}–{max(hf):.3f} above 50 Hz" in flat
    assert f"Seed 2 is {1e6 * (1e-4 - v[2]):.1f} µm under the line" in flat
    assert f"{1e3 * np.mean(v):.3f} against {1e3 * np.mean(b):.3f} mm" in flat
    lower = sum(x < y for x, y in zip(v, b, strict=True))
    assert f"lower on {lower} of 5" in flat and v[2] > b[2]
    assert f"on seed 2 it is at {1e3 * v[2]:.3f} against the ILC's {1e3 * b[2]:.3f}" in flat
    nf = _by_seed(force, "noilc@force-pd")
    nfm = np.mean([r["rms_per_trial_m"][29] for r in nf])
    nfh = np.mean([r["diagnostics"]["u_rms_above_high"] for r in nf])
    assert nfm < np.mean(v) and f"ends at {1e3 * nfm:.3f} mm (5 seeds" in flat
    assert f"with {nfh:.3f} above 50 Hz" in flat
    ih = np.mean([r["diagnostics"]["u_rms_above_high"] for r in ilc])
    assert f"{np.mean(hf):.3f} above 50 Hz on the mean, against the observer ILC's {ih:.3f}" in flat
    assert f"{mine[0]['tuning_steps'] / 1e6:.2f} M env steps per seed" in flat
    assert f"against NOILC's {ilc[0]['tuning_steps'] / 1e6:.2f} M" in flat


def test_the_valve_safe_residual_on_the_force_loops_frozen_ilc_claims() -> None:
    from agents.rl.configs import PPOResidualConfig
    from benchmarks.readme import suite_oracles

    text = RL.flat
    flat = " ".join(RL.between("rl_residual_ilc_force").split())
    # the design runs and the rule set before them: within 0.05 on both seeds, lowest mean
    design = {}
    for name, opt in (("tau5", "rl_action_tau"), ("tau10", "rl_action_tau"),
                      ("scale01", "rl_residual_scale")):  # fmt: skip
        res = json.loads((FIGURES_RL / f"rl_residual_ilc_force_{name}/results.json").read_text())
        cfg = res["meta"]["configs"]["ppo-residual"]
        assert cfg["ppo_log_std_init"] == -3.0 and cfg["rl_base_ilc"] == "noilc"
        assert cfg[opt] != getattr(PPOResidualConfig(), opt)  # the setting changed
        rows = _by_seed(res["runs"], "ppo-residual")
        assert [r["seed"] for r in rows] == [0, 1]
        design[name] = (
            np.mean([r["rms_per_trial_m"][29] for r in rows]),
            [r["diagnostics"]["u_rms_above_high"] for r in rows],
        )
    hf = [h for _, hs in design.values() for h in hs]
    assert max(hf) <= 0.05 and f"within 0.05 ({min(hf):.3f}–{max(hf):.3f})" in text
    chosen = min((m, n) for n, (m, hs) in design.items() if max(hs) <= 0.05)[1]
    assert chosen == "scale01"  # "so the range 0.1 ran on 5 seeds"
    m = {n: f"{1e3 * v[0]:.3f}" for n, v in design.items()}
    assert f"at {m['tau5']} mm (5 ms), {m['tau10']} mm (10 ms) and {m['scale01']} mm (range" in text

    res = json.loads((FIGURES_RL / "rl_residual_ilc_force/results.json").read_text())
    cfg = res["meta"]["configs"]["ppo-residual"]
    assert cfg["rl_residual_scale"] == 0.1 and cfg["ppo_log_std_init"] == -3.0
    mine = _by_seed(res["runs"], "ppo-residual")
    ilc = _by_seed(res["runs"], "noilc@force-pd")
    v = [r["rms_per_trial_m"][29] for r in mine]
    b = [r["rms_per_trial_m"][29] for r in ilc]
    assert len(v) == 5 and max(v) <= 1e-4 and all(x < y for x, y in zip(v, b, strict=True))

    assert f"{_listed(v)} mm at trial 30 (mean {1e3 * np.mean(v):.3f})" in flat
    assert f"`noilc@force-pd`'s {_listed(b)} (mean {1e3 * np.mean(b):.3f})" in flat
    from benchmarks.readme import rl_rows

    means = {r["label"]: np.mean(r["rms30_m"]) for r in rl_rows()}
    label = "residual PPO on the force loop + frozen NOILC, log-std −3, range 0.1"
    two = sorted(means, key=means.get)[:2]  # "the two lowest means of the table"
    assert set(two) == {label, f"{label}, fresh seeds 5–9"}
    assert "and its check on fresh seeds (below) are the two lowest means of the table" in flat
    oracle = suite_oracles()[("default", "force")]
    assert np.mean(v) < oracle and f"noise-aware oracle ({1e3 * oracle:.3f} mm)" in flat
    hf = [r["diagnostics"]["u_rms_above_high"] for r in mine]
    assert f"{_listed(hf, 1)} above 50 Hz" in flat
    over = [r["seed"] for r, h in zip(mine, hf, strict=True) if h > 0.05]
    assert over == [2, 4] and max(hf) - 0.05 < 0.002  # "by about a thousandth"
    ih = [r["diagnostics"]["u_rms_above_high"] for r in ilc]
    assert f"the ILC row is at {min(ih):.3f}–{max(ih):.3f}" in flat

    def span(rows: list[dict], key: str) -> str:
        xs = [1e3 * r["diagnostics"][key] for r in rows]
        return f"{min(xs):.3f}–{max(xs):.3f}"

    assert f"last 5 trials is {span(mine, 'nonrepeatable_rms_m')} mm, against " in flat
    assert f"against {span(ilc, 'nonrepeatable_rms_m')} for the ILC row" in flat
    rep = (
        f"repeatable part {span(mine, 'repeatable_rms_m')} against {span(ilc, 'repeatable_rms_m')}"
    )
    assert rep in flat
    assert f"{mine[0]['tuning_steps'] / 1e6:.2f} M env steps per seed" in flat
    assert f"against NOILC's {ilc[0]['tuning_steps'] / 1e6:.2f} M" in flat


def test_the_force_loops_valve_lag_adaptation_claims() -> None:
    from benchmarks.readme import force_adapt_figures

    f = force_adapt_figures()
    flat = " ".join(OBSERVER.between("force_adapt").split())
    res = json.loads((ROOT / "benchmarks/figures/force_adapt_valve8/results.json").read_text())
    assert all(c["force_adapt"] for c in res["meta"]["configs"].values())
    without = [v["without"]["hf"] for v in f.values()]
    adapted = [v["with"]["hf"] for v in f.values()]
    assert max(adapted) <= 0.05 < min(without)
    assert f"falls from {min(without):.3f}–{max(without):.3f} to " in flat
    assert f"to {min(adapted):.3f}–{max(adapted):.3f} on every" in flat
    bw = next(r for r in res["runs"] if r["seed"] == 0)["info"]["bandwidths"]
    assert f"to {bw['wn']:.1f} and {bw['wf']:.1f} rad/s" in flat

    def mm(row: str, side: str) -> str:
        return f"{1e3 * np.mean(f[row][side]['rms30_m']):.3f}"

    for row in ("q-ilc-force", "noilc@force-pd", "wilc-tf"):
        assert f"`{row}` from {mm(row, 'without')} to {mm(row, 'with')}" in flat
        ratio = np.mean(f[row]["without"]["rms30_m"]) / np.mean(f[row]["with"]["rms30_m"])
        assert 2.5 < ratio < 4  # "about threefold"
    assert f"alone gains nothing ({mm('force-pd', 'without')} against {mm('force-pd', 'with')}" in (
        flat
    )
    best = min(("q-ilc-force", "noilc@force-pd", "wilc-tf"), key=lambda r: mm(r, "with"))
    assert best == "wilc-tf"
    zn = [
        r for r in _rows("families_dev") if r["method"] == "zn-pid" and r["task"] == "valve-lag-8ms"
    ]
    zn_m = float(np.mean([r["rms_per_trial_m"][29] for r in zn]))
    b = np.mean(f[best]["with"]["rms30_m"])
    assert b / zn_m > 0.1 and f"at {b / zn_m:.3f} of ZN-PID's {1e3 * zn_m:.3f}" in flat
    obs = [r for r in _rows("families_dev") if r["method"] == "wilc-tf@observer-pd"
           and r["task"] == "valve-lag-8ms"]  # fmt: skip
    assert (
        f"`wilc-tf@observer-pd` ({1e3 * np.mean([r['rms_per_trial_m'][29] for r in obs]):.3f})"
        in flat
    )
    w = [1e3 * x for x in f["wilc-tf"]["with"]["rms30_m"]]
    assert f"(`wilc-tf` {min(w):.3f}–{max(w):.3f} mm)" in flat


def test_the_force_loops_adaptation_on_the_dev_suite_claims() -> None:
    from benchmarks.readme import force_adapt_dev_figures, force_adapt_dev_summary

    f, s = force_adapt_dev_figures(), force_adapt_dev_summary()
    flat = " ".join(OBSERVER.between("force_adapt_dev").split())
    a, b = s["without"], s["with"]
    assert b["within"] < a["within"]  # "it does not qualify, on the oracle count"
    assert f"{b['within']} of the {b['tasks']} repeatable dev tasks" in flat
    assert f"with it, {a['within']} without" in flat
    sc = f["shape-s-curve"]
    assert f"goes from {1e3 * sc['without']['t30']:.3f} to {1e3 * sc['with']['t30']:.3f} mm" in flat
    assert f"({sc['with']['oracle_ratio']:.2f}×)" in flat
    assert a["diverged"] == b["diverged"] == 0  # "no seed diverges"
    assert (
        b["above"] < a["above"]
        and f"{b['above']} tasks have a command above 0.05 against {a['above']}" in flat
    )
    assert b["geomean"] <= a["geomean"]
    assert f"geometric mean is {1e3 * b['geomean']:.3f} against {1e3 * a['geomean']:.3f} mm" in flat
    v = f["valve-lag-8ms"]
    assert (
        f"(1.175 to {1e3 * v['with']['t30']:.3f} mm)" in flat
        and f"{1e3 * v['without']['t30']:.3f}" == "1.175"
    )
    runs = [r for r in _rows("noilc_dev_force_adapt") if r["method"] == "noilc@force-pd"]
    old = {(r["task"], r["seed"]): r for r in _rows("noilc_dev_loop_model")
           if r["method"] == "noilc@force-pd"}  # fmt: skip
    other = [r for r in runs if r["task"] != "valve-lag-8ms"]
    lags = [1e3 * r["info"]["model"]["valve_lag"] for r in other]
    assert f"({min(lags):.2f}–{max(lags):.2f} ms over the other dev tasks" in flat
    scale = min(r["info"]["bandwidths"]["wn"] / 90.0 for r in other)
    assert f"down to {scale:.2f} of the design" in flat
    s2 = next(r for r in runs if r["task"] == "shape-s-curve" and r["seed"] == 2)
    o2 = old[("shape-s-curve", 2)]
    assert f"({s2['info']['bandwidths']['wn'] / 90.0:.2f} of the bandwidths)" in flat
    assert (
        f"from {1e3 * o2['rms_per_trial_m'][29]:.3f} to {1e3 * s2['rms_per_trial_m'][29]:.3f} mm"
        in flat
    )
    for r in runs:  # "where the scale is 1 the run reproduces the committed figure exactly"
        if r["info"]["bandwidths"]["wn"] == 90.0:
            assert r["rms_per_trial_m"] == old[(r["task"], r["seed"])]["rms_per_trial_m"]
    same = [r for r in other if r["info"]["bandwidths"]["wn"] == 90.0]
    assert f"({len(same)} of the {len(other)} runs on the other tasks)" in flat
    fast = {
        t: r["with"]["hf"] for t, r in f.items() if t != "valve-lag-8ms" and r["with"]["hf"] > 0.05
    }
    worst = max(fast, key=fast.get)
    assert len(fast) == 7 and f"worst `{worst}`, {fast[worst]:.3f}" in flat


def test_the_named_frozen_ilc_residual_on_fresh_seeds_claims() -> None:
    res = json.loads((FIGURES_RL / "rl_residual_ilc_fresh/results.json").read_text())
    old = json.loads((FIGURES_RL / "rl_residual_ilc_observer/results.json").read_text())["runs"]
    flat = " ".join(RL.between("rl_residual_ilc_fresh").split())
    assert res["meta"]["settings"]["seed_start"] == 5
    mine = _by_seed(res["runs"], "ppo-residual-ilc")
    ilc = _by_seed(res["runs"], "noilc@observer-pd")
    assert [r["seed"] for r in mine] == [5, 6, 7, 8, 9]
    v = [r["rms_per_trial_m"][29] for r in mine]
    b = [r["rms_per_trial_m"][29] for r in ilc]
    hf = [r["diagnostics"]["u_rms_above_high"] for r in mine]
    listed = f"{_listed(v)} mm"
    assert f"{listed} at trial 30 (mean {1e3 * np.mean(v):.3f})" in flat
    assert f"with {min(hf):.3f}–{max(hf):.3f} above 50 Hz" in flat and max(hf) <= 0.05
    over = [r["seed"] for r, x in zip(mine, v, strict=True) if x > 1e-4]
    assert over == [9] and "Seed 9 is over 0.10 mm" in flat
    before = _by_seed(old, "ppo-residual@observer-pd")
    ten = v + [r["rms_per_trial_m"][29] for r in before]
    ten_hf = hf + [r["diagnostics"]["u_rms_above_high"] for r in before]
    within = sum(x <= 1e-4 and h <= 0.05 for x, h in zip(ten, ten_hf, strict=True))
    assert f"Over all ten seeds, {within} are within both lines" in flat
    assert f"ends at {1e3 * np.mean(b):.3f} mm in the same run" in flat and np.mean(v) > np.mean(b)
    lower = sum(x < y for x, y in zip(v, b, strict=True))
    assert f"the residual is lower on {lower} of the 5 seeds" in flat
    ilc_ten = b + [r["rms_per_trial_m"][29] for r in _by_seed(old, "noilc@observer-pd")]
    assert (
        f"means are {1e3 * np.mean(ten):.3f} mm for the residual and {1e3 * np.mean(ilc_ten):.3f}"
        in flat
    )
    x = 1e3 * np.array(mine[4]["rms_per_trial_m"])
    assert f"range from {x.min():.3f} to {x.max():.3f} mm (mean {x.mean():.3f})" in flat
    assert README.claim(f"but not on five fresh ones (seed 9: {1e3 * v[4]:.3f} mm)")


def test_the_force_loops_frozen_ilc_residual_on_fresh_seeds_claims() -> None:
    res = json.loads((FIGURES_RL / "rl_residual_ilc_force_fresh/results.json").read_text())
    old = json.loads((FIGURES_RL / "rl_residual_ilc_force/results.json").read_text())
    flat = " ".join(RL.between("rl_residual_ilc_force_fresh").split())
    assert res["meta"]["settings"]["seed_start"] == 5
    now, before = res["meta"]["configs"]["ppo-residual"], old["meta"]["configs"]["ppo-residual"]
    assert now.pop("force_adapt") is False  # a setting added between the runs, off
    assert now == before  # nothing in the row changed
    mine = _by_seed(res["runs"], "ppo-residual")
    ilc = _by_seed(res["runs"], "noilc@force-pd")
    assert [r["seed"] for r in mine] == [5, 6, 7, 8, 9]

    v = [r["rms_per_trial_m"][29] for r in mine]
    b = [r["rms_per_trial_m"][29] for r in ilc]
    assert f"{_listed(v)} mm at trial 30 (mean {1e3 * np.mean(v):.3f})" in flat
    assert f"`noilc@force-pd`'s {_listed(b)} (mean {1e3 * np.mean(b):.3f})" in flat
    both = [(r, i) for run in (res["runs"], old["runs"])
            for r, i in zip(_by_seed(run, "ppo-residual"), _by_seed(run, "noilc@force-pd"),
                            strict=True)]  # fmt: skip
    assert len(both) == 10
    assert all(r["rms_per_trial_m"][29] < i["rms_per_trial_m"][29] for r, i in both)
    hf = [r["diagnostics"]["u_rms_above_high"] for r in mine]
    assert f"{_listed(hf, 1)} above 50 Hz" in flat and sum(h > 0.05 for h in hf) == 1
    ten = [r["diagnostics"]["u_rms_above_high"] for r, _ in both]
    over = [h for h in ten if h > 0.05]
    assert f"Over the ten seeds, {len(over)} are over 0.05" in flat and max(over) - 0.05 < 0.002


def test_the_force_loops_frozen_ilc_residual_with_an_action_low_pass_claims() -> None:
    flat = " ".join(RL.between("rl_residual_ilc_force_tau").split())
    base = json.loads((FIGURES_RL / "rl_residual_ilc_force/results.json").read_text())
    base_cfg = base["meta"]["configs"]["ppo-residual"]
    design = {}
    for ms in (10, 20):
        res = json.loads(
            (FIGURES_RL / f"rl_residual_ilc_force_scale01_tau{ms}/results.json").read_text()
        )
        cfg = res["meta"]["configs"]["ppo-residual"]
        assert cfg.pop("rl_action_tau") == ms / 1000 and cfg.pop("force_adapt") is False
        assert cfg == {k: v for k, v in base_cfg.items() if k != "rl_action_tau"}  # only τ
        rows = _by_seed(res["runs"], "ppo-residual")
        assert [r["seed"] for r in rows] == [0, 1]
        hf = [r["diagnostics"]["u_rms_above_high"] for r in rows]
        design[ms] = (np.mean([r["rms_per_trial_m"][29] for r in rows]), hf)
        assert (
            f"{ms} ms at {1e3 * design[ms][0]:.3f} mm with {_listed(hf, 1)}" in flat
            or f"{ms} ms ended at {1e3 * design[ms][0]:.3f} mm with {_listed(hf, 1)}" in flat
        )
    ok = [ms for ms, (_, hf) in design.items() if max(hf) <= 0.047]
    assert ok == [10, 20] and min(ok, key=lambda ms: design[ms][0]) == 10  # the rule's choice

    res = json.loads((FIGURES_RL / "rl_residual_ilc_force_tau10_fresh/results.json").read_text())
    assert res["meta"]["settings"]["seed_start"] == 2
    cfg = res["meta"]["configs"]["ppo-residual"]
    design_cfg = json.loads(
        (FIGURES_RL / "rl_residual_ilc_force_scale01_tau10/results.json").read_text()
    )["meta"]["configs"]["ppo-residual"]
    assert cfg == design_cfg  # nothing changed after the choice
    mine = _by_seed(res["runs"], "ppo-residual")
    ilc = _by_seed(res["runs"], "noilc@force-pd")
    assert [r["seed"] for r in mine] == list(range(2, 10))
    flat = " ".join(RL.between("rl_residual_ilc_force_tau10_fresh").split())
    v = [r["rms_per_trial_m"][29] for r in mine]
    b = [r["rms_per_trial_m"][29] for r in ilc]
    hf = [r["diagnostics"]["u_rms_above_high"] for r in mine]
    assert max(v) <= 1e-4 and max(hf) <= 0.05
    assert f"{_listed(v)} mm at trial 30 (mean {1e3 * np.mean(v):.3f})" in flat
    assert f"with {min(hf):.3f}–{max(hf):.3f} above 50 Hz" in flat
    design_rows = json.loads(
        (FIGURES_RL / "rl_residual_ilc_force_scale01_tau10/results.json").read_text()
    )["runs"]
    ten = mine + _by_seed(design_rows, "ppo-residual")
    assert len(ten) == 10 and all(
        r["rms_per_trial_m"][29] <= 1e-4 and r["diagnostics"]["u_rms_above_high"] <= 0.05
        for r in ten
    )  # "all ten seeds are within 0.10 mm and 0.05"
    below = sum(x < y for x, y in zip(v, b, strict=True))
    assert f"ends at {1e3 * np.mean(b):.3f} mm on the same seeds" in flat
    assert f"the residual is lower on {below} of the 8" in flat
    m30 = [np.mean(r["rms_per_trial_m"]) for r in mine]
    i30 = [np.mean(r["rms_per_trial_m"]) for r in ilc]
    assert f"{1e3 * np.mean(m30):.3f} against {1e3 * np.mean(i30):.3f} mm" in flat
    assert np.mean(m30) < np.mean(i30)
    alone = json.loads((FIGURES_RL / "rl_residual_ilc_force_fresh/results.json").read_text())
    a = [r["rms_per_trial_m"][29] for r in _by_seed(alone["runs"], "ppo-residual")]
    assert f"Range 0.1 alone was at {1e3 * np.mean(a):.3f} mm" in flat


def test_the_decay_on_choice_claims_match_its_dev_runs() -> None:
    from benchmarks.readme import NOILC_DECAY_ON, decay_on_summary, dev_choice_figures

    res = json.loads((FIGURES_RL / "noilc_dev_decay_update/results.json").read_text())
    old = json.loads((FIGURES_RL / "noilc_dev_loop_model/results.json").read_text())
    for m in ("noilc@force-pd", "noilc@observer-pd"):
        new_cfg, old_cfg = dict(res["meta"]["configs"][m]), old["meta"]["configs"][m]
        assert new_cfg.pop("noilc_decay_on") == "update"
        new_cfg.pop("force_adapt", None)
        assert new_cfg == {k: v for k, v in old_cfg.items() if k != "force_adapt"}  # only that
    assert res["meta"]["tasks"].keys() == old["meta"]["tasks"].keys()
    s = decay_on_summary()
    f = dev_choice_figures(NOILC_DECAY_ON)
    flat = " ".join(OBSERVER.between("noilc_decay_on").split())

    def qualifies(m: str) -> bool:
        a, b = s[(m, "step")], s[(m, "update")]
        return (
            b["diverged"] == 0
            and b["above"] <= a["above"]
            and b["within"] >= a["within"]
            and b["geomean"] <= a["geomean"]
        )

    fp, ob = ("noilc@force-pd", "step"), ("noilc@observer-pd", "step")
    fu, ou = ("noilc@force-pd", "update"), ("noilc@observer-pd", "update")
    assert not qualifies("noilc@force-pd") and qualifies("noilc@observer-pd")
    assert (
        f"{s[fu]['within']} of 14 within 1.5× of the oracle against {s[fp]['within']}, and "
        f"{s[fu]['above']} tasks above 0.05 against {s[fp]['above']}, at a geometric mean of "
        f"{1e3 * s[fu]['geomean']:.3f} against {1e3 * s[fp]['geomean']:.3f} mm" in flat
    )
    assert (
        f"{s[ou]['within']} of 14 within 1.5× on both sides, {s[ou]['above']} tasks above 0.05 "
        f"on both"
        in flat
        and s[ou]["within"] == s[ob]["within"]
        and s[ou]["above"] == s[ob]["above"]
    )
    assert f"{1e3 * s[ou]['geomean']:.3f} against {1e3 * s[ob]['geomean']:.3f} mm" in flat

    def mm(t: str, k: tuple[str, str]) -> str:
        return f"{1e3 * f[t][k]['t30']:.3f}"

    sc = f["shape-s-curve"]
    assert f"from {mm('shape-s-curve', fp)} to {mm('shape-s-curve', fu)} mm" in flat
    assert f"({sc[fu]['oracle_ratio']:.2f}× the oracle)" in flat
    f2 = f["freq-2hz"]
    assert f"from {f2[fp]['oracle_ratio']:.2f}× to {f2[fu]['oracle_ratio']:.2f}× the" in flat
    assert f2[fu]["oracle_ratio"] > 1.5
    lower = [t for t, r in f.items() if r[ou]["t30"] < r[ob]["t30"]]
    assert f"lower on {len(lower)} of the 16" in flat
    for t in ("freq-2hz", "valve-lag-8ms"):
        assert t in lower and f"`{t}` {mm(t, ob)} to {mm(t, ou)}" in flat
    for t in ("friction-high", "shape-s-curve", "stroke-cap-end"):
        assert t not in lower and f"`{t}` {mm(t, ob)} to {mm(t, ou)}" in flat
    from agents.ilc.configs import NOILCConfig

    assert NOILCConfig().noilc_decay_on == "step"  # "is `step` on every loop"
    from agents import methods

    for m in ("noilc", "noilc@force-pd", "noilc@observer-pd"):
        assert methods.get(m).config().noilc_decay_on == "step"


def test_the_force_loops_dead_zone_claims_match_its_dev_run() -> None:
    from benchmarks.readme import FORCE_ADAPT_DZ, force_adapt_dev_figures, force_adapt_dev_summary

    res = json.loads(
        (ROOT / "benchmarks/figures/noilc_dev_force_adapt_dz/results.json").read_text()
    )
    old = json.loads((ROOT / "benchmarks/figures/noilc_dev_loop_model/results.json").read_text())
    for c in res["meta"]["configs"].values():
        assert c["force_adapt"] is True and c["force_adapt_below"] == 0.7
    s = force_adapt_dev_summary(FORCE_ADAPT_DZ)
    a, b = s["without"], s["with"]
    assert b["diverged"] == 0 and b["above"] < a["above"]  # the rule
    assert b["within"] >= a["within"] and b["geomean"] <= a["geomean"]
    flat = " ".join(OBSERVER.between("force_adapt_dz").split())
    assert (
        f"{b['within']} of {b['tasks']} repeatable tasks within 1.5× of the oracle on both sides, "
        f"{b['above']} tasks above 0.05 against {a['above']}, a geometric mean of "
        f"{1e3 * b['geomean']:.3f} against {1e3 * a['geomean']:.3f} mm"
        in flat
        and a["within"] == b["within"]
    )
    mine = {(r["task"], r["seed"]): r["rms_per_trial_m"] for r in res["runs"]
            if r["method"] == "noilc@force-pd"}  # fmt: skip
    base = {(r["task"], r["seed"]): r["rms_per_trial_m"] for r in old["runs"]
            if r["method"] == "noilc@force-pd"}  # fmt: skip
    assert mine.keys() == base.keys()
    changed = {t for (t, _), v in mine.items() if v != base[(t, _)]}
    assert changed == {"valve-lag-8ms"} and len({t for t, _ in mine}) == 16  # "bit for bit"
    v8 = force_adapt_dev_figures(FORCE_ADAPT_DZ)["valve-lag-8ms"]
    full = force_adapt_dev_figures()["valve-lag-8ms"]
    assert v8["with"]["t30"] == full["with"]["t30"]  # "the adaptation's figure above"
    assert (
        f"({1e3 * v8['without']['t30']:.3f} to {1e3 * v8['with']['t30']:.3f} mm, "
        f"{v8['without']['hf']:.3f} to {v8['with']['hf']:.3f} above 50 Hz)" in flat
    )
    from agents.controllers.configs import ForceLoopConfig

    now = ForceLoopConfig()
    assert now.force_adapt is True and now.force_adapt_below == 0.7  # "in the default since"


def test_noilc_test_claims_match_the_noilc_test_run() -> None:
    from agents.bench.aggregate import diverged
    from benchmarks.readme import NOILC_LEARNERS, noilc_dev_figures

    f = noilc_dev_figures("test")
    flat = " ".join(OBSERVER.between("noilc_test").split())
    nf, no = NOILC_LEARNERS
    rep = [t for t, r in f.items() if r["repeatable"]]
    tr = f["shape-trapezoid"]
    ratio = tr[nf] / tr["oracles"][nf]
    assert ratio == max(f[t][nf] / f[t]["oracles"][nf] for t in rep)  # the worst task
    assert f"ends at {1e3 * tr[nf]:.3f} mm, {ratio:.2f}× its loop's oracle" in flat
    assert f"against {1e3 * tr['force']:.3f} for the best earlier force-loop learner" in flat
    assert f"`{no}` at {1e3 * tr[no]:.3f} against {1e3 * tr['observer']:.3f}." in flat

    def t30(run: str, method: str, task: str = "shape-trapezoid") -> float:
        rs = [r for r in _rows(run) if r["method"] == method and r["task"] == task]
        return float(np.mean([r["rms_per_trial_m"][29] for r in rs]))

    assert tr["force"] == t30("force_test", "q-ilc-force")  # "both of those are Q-ILC"
    assert tr["observer"] == t30("observer_test", "q-ilc@observer-pd")
    assert f"`wilc-tf` is at {1e3 * t30('force_test', 'wilc-tf'):.3f}" in flat
    assert f"`noilc` at {1e3 * t30('suite', 'noilc'):.3f} mm in the `suite` run" in flat
    behind = [
        t
        for t in rep
        if f[t]["force"] is not None and f[t][nf] > f[t]["force"] and f[t][no] > f[t]["observer"]
    ]
    assert behind == ["shape-trapezoid", "freq-1hz"]
    fr = f["freq-1hz"]
    assert f"({1e3 * fr[nf]:.3f} against {1e3 * fr['force']:.3f} mm, force loop)" in flat
    zn = [t for t in rep if f[t]["zn"] is not None]
    best = {t: min(f[t][m] for m in NOILC_LEARNERS) / f[t]["zn"] for t in zn}
    b20 = [t for t in zn if best[t] <= 0.05]
    worst = max(best, key=best.__getitem__)
    assert f"1/20 of ZN-PID on {len(b20)} of the {len(zn)} repeatable test tasks**" in flat
    assert max(best.values()) <= 0.1 and f"1/10 on all {len(zn)}" in flat
    assert f"the worst is `{worst}` at {best[worst]:.3f}." in flat
    within = {m: [t for t in rep if f[t][m] <= 1.5 * f[t]["oracles"][m]] for m in NOILC_LEARNERS}
    out = ", ".join(f"`{t}`" for t in rep if t not in within[nf])
    assert (
        f"`{nf}` on {len(within[nf])} of the {len(rep)} repeatable test tasks (not {out})" in flat
    )
    assert f"`{no}` on {len(within[no])}. On the dev split" in flat
    below_f = sum(r["force"] is not None and r[nf] < r["force"] for r in f.values())
    below_o = sum(r["observer"] is not None and r[no] < r["observer"] for r in f.values())
    assert (
        f"below the best of them on {below_f} of the {len(f)} test tasks, `{no}` on {below_o}"
        in flat
    )
    from benchmarks.readme import FAMILY_FORCE, FAMILY_FUZZY, family_figures

    fam = family_figures("observer_families_test")["valve-lag-5ms"]
    vl = f["valve-lag-5ms"]
    fuzzy = min(fam[m] for m in FAMILY_FUZZY)
    assert fuzzy == fam["wilc-ga"] and f"({1e3 * fuzzy:.3f}, `wilc-ga`)" in flat
    others = [fuzzy, *(fam[m] for m in FAMILY_FORCE), vl["observer"], vl[no]]
    assert vl[nf] < min(others)  # "the best learner of any loop"
    assert (
        f"at {1e3 * vl[nf]:.3f} mm, {vl[nf] / vl['zn']:.3f} of ZN-PID and {vl[nf] / fuzzy:.2f}"
        in flat
    )
    sr = f["stroke-rod-end"]
    assert f"the better NOILC row is at {min(sr[m] for m in NOILC_LEARNERS) / sr['zn']:.3f}" in flat
    assert f"`{no}` is at {1e3 * vl[no]:.3f} mm there" in flat
    runs = json.loads((FIGURES_RL / "noilc_test" / "results.json").read_text())["runs"]
    adapted = _rows("force_adapt_phase_valve5")
    assert not any(diverged(np.array(r["rms_per_trial_m"])) for r in runs + adapted)
    hf = {t: r["hf"] for t, r in f.items() if r["hf"] > 0.05}
    w = max(hf, key=hf.__getitem__)
    assert f"above the 0.05 line on {len(hf)} test tasks, worst `{w}` at {hf[w]:.3f}" in flat
    obs: dict[str, float] = {}
    for r in runs:
        if r["method"] == no:
            obs[r["task"]] = max(obs.get(r["task"], 0.0), r["diagnostics"]["u_rms_above_high"])
    above = {t: u for t, u in obs.items() if u > 0.05}
    cells = ", ".join(f"`{t}` {u:.3f}" for t, u in above.items())
    assert f"above it on {len(above)} ({cells})" in flat


def test_noilc_model_claims_match_the_two_dev_runs() -> None:
    from agents.bench.aggregate import diverged
    from benchmarks.readme import NOILC_LEARNERS, noilc_model_figures, noilc_model_summary

    flat = " ".join(OBSERVER.between("noilc_model").split())
    s = noilc_model_summary()
    nf, no = NOILC_LEARNERS
    for m, label in ((nf, "force"), (no, "observer")):
        loop, ident = s[(m, "loop")], s[(m, "checked")]
        # the rule, as set before the run
        assert loop["diverged"] == 0 and ident["diverged"] == 0
        assert loop["within"] >= ident["within"] and loop["geomean"] <= ident["geomean"]
        g = f"{1e3 * loop['geomean']:.3f} mm against {1e3 * ident['geomean']:.3f} ({label} loop)"
        assert g.replace(" mm", "") in flat or g in flat
        steps = f"{loop['tuning_steps']:,} against {ident['tuning_steps']:,} ({label} loop)"
        assert steps in flat
    assert (
        f"on {s[(nf, 'loop')]['within']} of the 14 repeatable dev tasks on the force loop "
        f"({s[(nf, 'checked')]['within']} identified) and on {s[(no, 'loop')]['within']} on "
        f"the observer loop ({s[(no, 'checked')]['within']})" in flat
    )
    f = noilc_model_figures()

    def mm(t: str, m: str, c: str) -> str:
        return f"{1e3 * f[t][(m, c)]['t30']:.3f}"

    sc = "shape-s-curve"
    assert f"goes from {mm(sc, nf, 'checked')} to {mm(sc, nf, 'loop')} mm on the force" in flat
    assert f"from {mm(sc, no, 'checked')} to {mm(sc, no, 'loop')} on the observer" in flat
    worse = {m: [t for t in f if f[t][(m, "loop")]["t30"] > f[t][(m, "checked")]["t30"]]
             for m in NOILC_LEARNERS}  # fmt: skip
    assert f"worse on {len(worse[no])} of the 16 dev tasks on the observer loop" in flat
    assert f"and on {len(worse[nf])} on the force loop" in flat
    for t in ("valve-lag-8ms", "freq-0.25hz"):
        assert f"`{t}` ({mm(t, no, 'loop')} against {mm(t, no, 'checked')}" in flat
    runs = json.loads((FIGURES_RL / "noilc_dev" / "results.json").read_text())["runs"]
    assert not any(diverged(np.array(r["rms_per_trial_m"])) for r in runs)
    swapped = {
        (r["task"], r["method"], r["seed"])
        for r in runs
        if r["info"]["model_source"] != "identified"
    }
    expect = {
        (t, m, sd)
        for t in ("shape-s-curve", "amp-3mm")
        for m in NOILC_LEARNERS
        for sd in ((1, 2) if t == "shape-s-curve" else (0, 2))
    } | {("payload-6kg", "noilc@force-pd", 0)}
    assert swapped == expect and f"on {len(swapped)} of its {len(runs)} units" in flat
    for r in runs:  # the model is used exactly where the identified gain is off the band
        ratio = r["info"]["dc_gain"] / r["info"]["loop_model_dc_gain"]
        assert (r["info"]["model_source"] == "identified") == (0.5 <= ratio <= 2.0)


def test_observer_lifted_and_oracle_claims() -> None:
    from benchmarks.readme import observer_figures

    lifted = json.loads((ROOT / "benchmarks/figures/lifted/lifted_observer.json").read_text())
    force = json.loads((ROOT / "benchmarks/figures/lifted/lifted.json").read_text())
    rho = {r["level"]: r for r in lifted["rows"]}
    flat = " ".join(OBSERVER.between("observer_lifted").split())
    assert all(abs(rho[j]["spectral_radius"] - 1.0) < 0.005 for j in (5, 6, 7, 8))
    assert "(" + ", ".join(f"{rho[j]['spectral_radius']:.4f}" for j in (5, 6, 7, 8)) + ")" in flat
    a4 = rho[4]
    assert f"A_4's is {a4['spectral_radius']:.4f}" in flat
    assert (
        f"from {1e3 * a4['rms_trial10_m']:.3f} mm at trial 10 to {1e3 * a4['rms_trial30_m']:.3f}"
        in flat
    )
    assert not a4["diverged"] and a4["rms_trial30_m"] > a4["rms_trial10_m"]
    f_rho = {r["level"]: r["spectral_radius"] for r in force["rows"]}
    assert f"(ρ {f_rho[4]:.2f}, {f_rho[5]:.2f}, {f_rho[6]:.2f})" in flat
    assert f"J = 8, is at {1e3 * rho[7]['rms_trial30_m']:.3f} mm at trial 30" in flat

    def oracle(loop: str) -> dict:
        path = ROOT / f"benchmarks/figures/oracle_noise/oracle_default_{loop}_draws4.json"
        return json.loads(path.read_text())

    o, fo = oracle("observer-pd"), oracle("force")
    flat = " ".join(OBSERVER.between("observer_oracles").split())
    assert (
        f"from {1e3 * o['history'][0][1]:.4f} to {1e3 * o['search_rms_m']:.4f} mm, but fresh "
        f"draws see {1e3 * o['replayed_mean_rms_m']:.4f} mm" in flat
    )
    assert o["replayed_mean_rms_m"] > 1.2 * o["search_rms_m"]
    assert f"after {fo['history'][-1][0]} iteration ({1e3 * fo['search_rms_m']:.4f} mm" in flat
    t100 = observer_figures()["q-ilc-force"]["t100"]
    assert (
        f"gives {1e3 * fo['replayed_mean_rms_m']:.4f} mm, above `q-ilc-force`'s {1e3 * t100:.3f}"
        in flat
    )
    assert fo["replayed_mean_rms_m"] > t100


def test_observer_identified_figures_match_the_runs() -> None:
    """The identified valve lags, dead volumes and adapted bandwidths docs/observer.md quotes,
    from the loop's info in the committed runs."""
    info: dict = {}
    for run in ("observer", "families_dev"):
        res = json.loads((ROOT / f"benchmarks/figures/{run}/results.json").read_text())
        for r in res["runs"]:
            if r["method"] == "observer-pd":
                info[(r["task"], r["seed"])] = r["info"]
    flat = OBSERVER.flat

    def span(task: str, key, scale: float, fmt: str) -> str:
        v = [scale * key(info[(task, s)]) for s in range(3)]
        return f"{min(v):{fmt}}–{max(v):{fmt}}"

    lag = lambda i: i["model"]["valve_lag"]  # noqa: E731
    assert f"{span('default', lag, 1e3, '.2f')} ms on the default task" in flat
    assert f"On `valve-lag-8ms` it is {span('valve-lag-8ms', lag, 1e3, '.2f')} ms" in flat
    dv = lambda i: i["dead_volume_m3"]  # noqa: E731
    assert f"found {span('stroke-cap-end', dv, 1e6, '.1f')} cm³ over the 3 seeds" in flat
    assert f"{1e3 * lag(info[('default', 0)]) + 1.0:.1f} ms is seed 0's delay" in flat
    b = info[("default", 2)]["bandwidths"]
    assert f"scaled its bandwidths to {b['wf'] / 350.0:.2f} of the design" in flat
    assert f"(ω_n {b['wn']:.1f}, ω_f {b['wf']:.0f} rad/s)" in flat


def test_observer_estimator_claims_match_the_check() -> None:
    res = json.loads((ROOT / "benchmarks/figures/estimator/estimator.json").read_text())
    rows = res["rows"]
    flat = " ".join(OBSERVER.between("observer_estimator").split())

    def span(key: str, part: str, scale: float, fmt: str) -> str:
        v = [scale * r[key][part] for r in rows]
        return f"{min(v):{fmt}}–{max(v):{fmt}}"

    assert (
        f"{span('velocity_rms_m_s', 'trial', 1e3, '.2f')} mm/s against "
        f"{span('difference_rms_m_s', 'trial', 1e3, '.2f')} mm/s" in flat
    )
    assert (
        f"{span('velocity_rms_m_s', 'reversals', 1e3, '.2f')} against "
        f"{span('difference_rms_m_s', 'reversals', 1e3, '.2f')} mm/s at the reversals" in flat
    )
    assert all(r["velocity_rms_m_s"]["trial"] > r["difference_rms_m_s"]["trial"] for r in rows)
    assert f"a force {span('force_rms_n', 'trial', 1.0, '.2f')} N from the truth" in flat
    assert f"against {span('force_raw_rms_n', 'trial', 1.0, '.2f')} N for the raw" in flat
    assert all(r["force_rms_n"]["trial"] > r["force_raw_rms_n"]["trial"] for r in rows)


def test_observer_estimator_friction_model_claims_match_the_check() -> None:
    fig = ROOT / "benchmarks/figures/estimator"
    res = json.loads((fig / "estimator_friction_model.json").read_text())
    base = json.loads((fig / "estimator.json").read_text())
    assert res["settings"] == {"observer_friction_model": True}
    rows, plain = res["rows"], base["rows"]
    flat = " ".join(OBSERVER.between("observer_estimator_friction_model").split())

    def span(rs: list, key: str, part: str = "trial", scale: float = 1e3) -> str:
        v = [scale * r[key][part] if part else scale * r[key] for r in rs]
        return f"{min(v):.{2 if part else 3}f}–{max(v):.{2 if part else 3}f}"

    assert (
        f"{span(rows, 'velocity_rms_m_s')} mm/s against "
        f"{span(rows, 'difference_rms_m_s')} mm/s for the filtered difference" in flat
    )
    assert (
        f"{span(rows, 'velocity_rms_m_s', 'reversals')} against "
        f"{span(rows, 'difference_rms_m_s', 'reversals')} mm/s at the reversals" in flat
    )
    assert all(r["velocity_rms_m_s"]["trial"] < r["difference_rms_m_s"]["trial"] for r in rows)
    assert f"Without it the filter's error was {span(plain, 'velocity_rms_m_s')} mm/s" in flat
    alone = [r for r in rows if r["method"] == "observer-pd"]
    alone0 = [r for r in plain if r["method"] == "observer-pd"]
    assert (
        f"at {span(alone, 'rms_true_m', '')} mm, as without the model "
        f"({span(alone0, 'rms_true_m', '')})" in flat
    )
    q = sorted((r for r in rows if r["method"] == "q-ilc@observer-pd"), key=lambda r: r["seed"])
    q0 = sorted((r for r in plain if r["method"] == "q-ilc@observer-pd"), key=lambda r: r["seed"])

    def seeds(rs: list) -> str:
        v = [f"{1e3 * r['rms_true_m']:.3f}" for r in rs]
        return f"{v[0]}, {v[1]} and {v[2]}"

    assert f"{seeds(q)} mm against {seeds(q0)}" in flat
    up = [a["rms_true_m"] > b["rms_true_m"] for a, b in zip(q, q0, strict=True)]
    assert any(up) and not all(up)  # "both ways"


def test_observer_dev_claims_match_the_dev_run() -> None:
    from benchmarks.readme import observer_dev_figures

    f = observer_dev_figures()
    flat = " ".join(OBSERVER.between("observer_dev").split())
    obs = ("q-ilc@observer-pd", "wilc-tf@observer-pd")
    rep = {t: r for t, r in f.items() if r["repeatable"] and r["zn"] is not None}
    ratio = {t: min(r[m] for m in obs) / r["zn"] for t, r in rep.items()}
    under = [t for t, x in ratio.items() if x <= 0.05]
    assert f"on {len(under)} of the {len(rep)} repeatable dev tasks" in flat
    assert "(" + ", ".join(f"`{t}`" for t in sorted(under, key=ratio.get)) + ")" in flat
    worst = max(ratio, key=ratio.get)
    assert f"The worst is `{worst}` at {ratio[worst]:.3f}" in flat
    new = ("valve-lag-8ms", "stroke-cap-end")
    force = {
        t: min(r[m] for m in obs) / r["force"]
        for t, r in rep.items()
        if r["force"] is not None and t not in new
    }
    assert min(force.values()) > 1.0  # "better on every dev task of the original suite"
    assert f"at {min(force.values()):.2f}–{max(force.values()):.2f}× the best" in flat
    for t in new:
        assert f"{min(f[t][m] for m in obs) / f[t]['force']:.2f}× on `{t}`" in flat
    design = [r for r in _rows("families_dev") if r["task"] == "valve-lag-8ms"]
    was = min(
        np.mean([r["rms_per_trial_m"][29] for r in design if r["method"] == m])
        for m in ("q-ilc-force", "wilc-tf")
    )
    v8 = f["valve-lag-8ms"]
    assert f"at its design bandwidths ({min(v8[m] for m in obs) / was:.2f}×)" in flat
    div = sorted(t for t, r in f.items() if "q-ilc@observer-pd" in r["diverged"])
    assert ", ".join(f"`{t}`" for t in div[:-1]) + f" and `{div[-1]}`" in flat
    assert not any("wilc-tf@observer-pd" in r["diverged"] for r in f.values())
    assert "mismatch-payload" not in div and not f["mismatch-payload"]["diverged"]
    assert f"does not diverge: {ratio['mismatch-payload']:.3f} of ZN-PID" in flat


def test_observer_test_claims_match_the_test_run() -> None:
    from benchmarks.readme import observer_dev_figures

    f = observer_dev_figures("test")
    dev = observer_dev_figures("dev")
    flat = " ".join(OBSERVER.between("observer_test").split())
    obs = ("q-ilc@observer-pd", "wilc-tf@observer-pd")

    def ratios(figs: dict) -> dict[str, float]:
        rep = {t: r for t, r in figs.items() if r["repeatable"] and r["zn"] is not None}
        return {t: min(r[m] for m in obs) / r["zn"] for t, r in rep.items()}

    ratio, dev_ratio = ratios(f), ratios(dev)
    under = [t for t, x in ratio.items() if x <= 0.05]
    assert f"on {len(under)} of the {len(ratio)} repeatable test tasks" in flat
    assert "(" + ", ".join(f"`{t}`" for t in sorted(under, key=ratio.get)) + ")" in flat
    worst = max(ratio, key=ratio.get)
    assert f"The worst is `{worst}` at {ratio[worst]:.3f}" in flat
    dev_under = sum(x <= 0.05 for x in dev_ratio.values())
    assert f"On the dev split it was {dev_under} of {len(dev_ratio)}" in flat
    force = {
        t: min(f[t][m] for m in obs) / f[t]["force"] for t in ratio if f[t]["force"] is not None
    }
    ahead = sorted((t for t, x in force.items() if x < 1.0), key=force.get)
    assert ahead == ["shape-trapezoid"]
    assert all(f"`{t}` ({force[t]:.2f}×)" in flat for t in ahead)
    design = [r for r in _rows("families_test") if r["task"] == "valve-lag-5ms"]
    was = min(
        np.mean([r["rms_per_trial_m"][29] for r in design if r["method"] == m])
        for m in ("q-ilc-force", "wilc-tf")
    )
    v5 = min(f["valve-lag-5ms"][m] for m in obs) / was
    assert f"({v5:.2f}× against the force loop at its design bandwidths)" in flat
    behind = [x for t, x in force.items() if x >= 1.0]
    assert f"On the other {len(behind)} it is at {min(behind):.2f}–{max(behind):.2f}×" in flat
    div = sorted(t for t, r in f.items() if r["diverged"])
    assert div == ["valve-lag-5ms"] and f["valve-lag-5ms"]["diverged"] == ["q-ilc@observer-pd"]
    assert not f["mismatch-friction"]["diverged"]
    assert f"1.5× its friction: {ratio['mismatch-friction']:.3f} of ZN-PID" in flat


@pytest.mark.parametrize("split", ["dev", "test"])
def test_observer_suite_command_claims_match_the_runs(split: str) -> None:
    """The tasks where the observer rows' command is above 0.05 above 50 Hz, and the force
    loop's rows above it on the same tasks, as the page says."""
    from benchmarks.readme import FIGURES, observer_dev_figures

    f = observer_dev_figures(split)
    flat = " ".join(OBSERVER.between(f"observer_{split}").split())
    over = sorted((t for t, r in f.items() if r["hf"] > 0.05), key=lambda t: -f[t]["hf"])
    assert f"above the 0.05 line on {len(over)} {split} tasks" in flat
    assert all(f"`{t}` ({f[t]['hf']:.3f})" in flat for t in over)
    runs = ("force_dev", "tf_dev") if split == "dev" else ("force_test",)
    force: dict[str, float] = {}
    for name in runs:
        for row in json.loads((FIGURES / name / "results.json").read_text())["runs"]:
            if row["method"] in ("q-ilc-force", "wilc-force", "wilc-tf"):
                u = row["diagnostics"]["u_rms_above_high"]
                force[row["task"]] = max(force.get(row["task"], 0.0), u)
    assert all(force[t] > 0.05 for t in over)


def _oracle_ratios(split: str) -> dict[str, dict[str, dict[str, float]]]:
    """{loop: {task: {learner: trial-30 RMS / its loop's oracle}}} of the repeatable tasks of
    ``split`` that have both figures."""
    from benchmarks.readme import SUITE_LEARNERS, observer_dev_figures

    f = observer_dev_figures(split)
    out: dict[str, dict[str, dict[str, float]]] = {loop: {} for loop in SUITE_LEARNERS}
    for t, r in f.items():
        for loop in SUITE_LEARNERS:
            o, mine = r["oracles"][loop], r["learners"][loop]
            if r["repeatable"] and o is not None and mine:
                out[loop][t] = {m: v / o for m, v in mine.items()}
    return out


@pytest.mark.parametrize("split", ["dev", "test"])
def test_observer_suite_oracle_claims_match_the_runs(split: str) -> None:
    """The 1.5× counts, the learners below their loop's oracle and the loops' oracles against
    each other, as the page says for each split."""
    from benchmarks.readme import suite_oracles

    flat = " ".join(OBSERVER.between("observer_suite_oracles").split())
    ratios = _oracle_ratios(split)
    for loop, label in (("force", "force loop"), ("observer-pd", "observer loop")):
        by = ratios[loop]
        every = sum(max(r.values()) <= 1.5 for r in by.values())
        best = sum(min(r.values()) <= 1.5 for r in by.values())
        assert f"{split}: the {label} on {every} of {len(by)}, its best learner on {best}" in flat
        below = sorted(
            f"`{m}` on `{t}` ({x:.2f}×)" for t, r in by.items() for m, x in r.items() if x < 1.0
        )
        for item in below:
            assert item in flat
    n_below = sum(
        x < 1.0
        for sp in ("dev", "test")
        for by in _oracle_ratios(sp).values()
        for r in by.values()
        for x in r.values()
    )
    assert n_below == 1 and "That happens once among these learners" in flat
    from benchmarks.readme import noilc_dev_figures

    v8 = noilc_dev_figures("dev")["valve-lag-8ms"]
    x = v8["noilc@force-pd"] / v8["oracles"]["noilc@force-pd"]
    assert x < 1 and f"below too on `valve-lag-8ms`: {x:.2f}×" in flat
    o = suite_oracles()
    both = sorted({t for t, _ in o if (t, "force") in o and (t, "observer-pd") in o})
    lower = [t for t in both if o[(t, "observer-pd")] < o[(t, "force")]]
    assert f"below the force loop's on {len(lower)} of the {len(both)} tasks" in flat
    gap = sorted(lower, key=lambda t: o[(t, "observer-pd")] / o[(t, "force")])[:3]
    for i, t in enumerate(gap):
        unit = " mm" if i == 0 else ""
        assert (
            f"`{t}` ({1e3 * o[(t, 'observer-pd')]:.3f} against {1e3 * o[(t, 'force')]:.3f}{unit})"
            in flat
        )
    from benchmarks.readme import ORACLE_FOLDERS

    first = suite_oracles(ORACLE_FOLDERS[:1])
    for t in ("valve-lag-8ms", "valve-lag-5ms"):
        assert o[(t, "force")] < o[(t, "observer-pd")] < first[(t, "force")]
    cells = [(1e3 * o[(t, "force")], 1e3 * o[(t, "observer-pd")]) for t in
             ("valve-lag-8ms", "valve-lag-5ms")]  # fmt: skip
    assert f"({cells[0][0]:.3f} against {cells[0][1]:.3f} mm on `valve-lag-8ms`" in flat
    assert f"{cells[1][0]:.3f} against {cells[1][1]:.3f} on `valve-lag-5ms`)" in flat
    was = [1e3 * first[(t, "force")] for t in ("valve-lag-8ms", "valve-lag-5ms")]
    assert f"it was {was[0]:.3f} and {was[1]:.3f} mm" in flat
    d = ("default", "observer-pd"), ("default", "force")
    assert o[d[0]] > o[d[1]]
    assert f"it is not ({1e3 * o[d[0]]:.3f} against {1e3 * o[d[1]]:.3f} mm)" in flat


def test_rl_update_ceiling_claims_match_the_run() -> None:
    import statistics

    res = json.loads((ROOT / "benchmarks/figures/speed/rl_update_ceiling.json").read_text())
    assert res["argv"][:6] == [
        "--steps",
        "163840",
        "--repeats",
        "3",
        "--cases",
        "sb3-pendulum,project",
    ]
    med, ceil = res["median"], res["update_ceiling"]
    flat = " ".join(RL.between("rl_update_ceiling").split())
    pend, proj = med["sb3-pendulum"], med["project"]

    def m(case: str, key: str) -> float:
        return statistics.median(r[key] for r in res["runs"][case])

    assert ceil["project"] / pend < 2  # "out of reach"
    assert f"would run at {ceil['project']:.0f} env steps/s, {ceil['project'] / pend:.2f}×" in flat
    assert f"in the same run ({pend:.0f})" in flat
    share = statistics.median(r["update_s"] / r["wall_s"] for r in res["runs"]["project"])
    assert f"takes {m('project', 'update_s'):.2f} s of the 163,840 steps' " in flat
    assert f"{m('project', 'wall_s'):.2f} s ({100 * share:.0f} %, medians)" in flat
    assert f"trains at {proj:.0f} env steps/s, {proj / pend:.2f}× plain SB3" in flat
    table = json.loads((ROOT / "benchmarks/figures/speed/rl_throughput.json").read_text())
    tp = table["median"]["sb3-pendulum"]
    assert pend < tp and f"(plain SB3 at {pend:.0f} against {tp:.0f} there)" in flat
    assert m("project", "update_s") > m("sb3-pendulum", "update_s")
    assert (
        f"{m('project', 'update_s'):.2f} against {m('sb3-pendulum', 'update_s'):.2f} s (medians)"
        in flat
    )


def test_rl_throughput_claims_match_the_run() -> None:
    res = json.loads((ROOT / "benchmarks/figures/speed/rl_throughput.json").read_text())
    med = res["median"]
    flat = " ".join(RL.between("rl_throughput").split())
    p, b, ne = med["project"], med["baseline"], med["project-no-eval"]
    pend, search, servo = med["sb3-pendulum"], med["sb3-pendulum-search"], med["sb3-servo"]
    assert f"{p / b:.2f}× as fast as before per process** ({p:.0f} against {b:.0f} env" in flat
    assert p / b >= 3  # "the 3× asked"
    assert f"at {ne:.0f} ({ne / b:.2f}×)" in flat
    assert f"at the same settings: {p / pend:.2f}×** ({pend:.0f} env steps/s" in flat
    assert p / pend < 2 and f"it is at {p / search:.2f}×" in flat
    assert f"settings, runs at {servo:.0f} (the project {p / servo:.2f}×)" in flat
    old = json.loads((ROOT / "benchmarks/figures/speed/rl_throughput_33c2d92.json").read_text())
    om = old["median"]
    assert old["argv"] == res["argv"]  # the same command
    assert f"gave {om['project'] / om['baseline']:.2f}× ({om['project']:.0f}" in flat
    assert f"against {om['baseline']:.0f}): every case ran slower there" in flat
    assert f"at {om['sb3-pendulum']:.0f} against {pend:.0f})" in flat
    assert all(om[k] < med[k] for k in med)
    assert om["project"] / med["project"] < om["baseline"] / med["baseline"]  # "more than"
    runs = [r["steps_per_s"] for r in res["runs"]["project"]]
    assert f"(`project` from {min(runs):.0f} to {max(runs):.0f})" in flat
    assert res["runs"]["sb3-pendulum"][0]["n_envs"] == 128  # the project's layout
    assert res["runs"]["sb3-pendulum-search"][0]["n_envs"] == 8
    assert res["baseline"].startswith("322699a")
    profile = res["runs"]["project-no-eval"][0]["profile"]
    rows = [ln for ln in profile.splitlines() if re.match(r"\s*\d+(/\d+)?\s+\d+\.\d+", ln)]
    assert "run_backward" in rows[0]
    train = next(ln for ln in rows if "ppo.py" in ln and "(train)" in ln)
    act = next(ln for ln in rows if "sb3.py" in ln and "(act)" in ln)
    mean = next(ln for ln in rows if "sb3.py" in ln and "(_deterministic)" in ln)
    total = float(re.search(r"in (\d+\.\d+) seconds", profile)[1])
    assert f"{float(train.split()[3]):.1f} of the {total:.1f} s profiled" in flat
    assert f"(batch 1) take {float(act.split()[3]):.1f} s" in flat
    assert f"mean action {float(mean.split()[3]):.1f} s of it" in flat
    assert act.split()[0] == "8000" and "8,000 evaluation steps" in flat
    assert not any("pneumatic_gym/" in ln and "/work" in ln for ln in rows)


def test_ppo_layout_claims_match_the_study() -> None:
    from benchmarks.readme import LAYOUT_AT, layout_point

    res = json.loads((ROOT / "benchmarks/figures/ppo_layout/summary.json").read_text())
    rows = res["layouts"]
    flat = " ".join(RL.between("ppo_layout").split())
    final = {k: v["final_true_rms_m"] for k, v in rows.items()}
    best = min(final, key=lambda k: final[k]["mean"])
    assert best == "128x128s"  # the default's layout is the study's lowest
    b, s = final["128x128s"], final["8x256"]
    assert f"3.42 mm true RMS after 1 M steps ({1e3 * b['min']:.2f}–{1e3 * b['max']:.2f}" in flat
    assert f"{1e3 * b['mean']:.2f} mm" in flat and f"against {1e3 * s['mean']:.2f} mm" in flat
    v1, v0 = rows["128x128s"]["steps_per_s"], rows["8x256"]["steps_per_s"]
    assert f"at {v1:.0f} against {v0:.0f} env steps/s ({v1 / v0:.2f}×)" in flat
    assert f"in phase ended at {1e3 * final['64x256']['mean']:.2f} mm" in flat
    assert f"staggered at {1e3 * final['64x256s']['mean']:.2f} mm" in flat
    assert f"({1e3 * final['256x128s']['mean']:.2f} mm)" in flat
    assert all(r["seeds"] == 3 for r in rows.values())
    assert res["steps"] == 1_000_000 and LAYOUT_AT[-1] == res["steps"]
    more = rows["256x128s"]["steps_per_s"] / v1 - 1
    assert f"trade learning for {100 * more:.0f} % more speed" in flat
    assert layout_point(rows["128x128s"]["curve_mean_m"], 1_000_000) < layout_point(
        rows["8x256"]["curve_mean_m"], 1_000_000
    )
    from agents.rl.configs import PPOConfig

    cfg = PPOConfig()
    assert (cfg.ppo_envs, cfg.ppo_rollout, cfg.ppo_stagger) == (128, 128, True)
    f = rl_figures()
    assert f"(Results: {f['STAG_M']} against {f['PPO_M']} mm)" in flat
    assert float(f["STAG_M"]) < float(f["PPO_M"])  # "it held"


def test_rl_valve_claims_match_the_runs() -> None:
    from scipy.signal import welch

    from benchmarks.readme import VALVE_RUNS, valve_rows

    rows = {r["run"]: r for r in valve_rows()}
    assert set(rows) == {run for run, _ in VALVE_RUNS}  # every design run is committed
    flat = " ".join(RL.between("rl_valve").split())

    def u(run: str) -> str:
        return f"{np.mean(rows[run]['u_high']):.3f}"

    def mm(run: str) -> str:
        return f"{1e3 * np.mean(rows[run]['rms30_m']):.3f}"

    designs = {name: r for name, r in rows.items() if name != "rl_residual"}
    meets = [n for n, r in designs.items() if np.mean(r["u_high"]) <= 0.05]
    assert meets == ["rl_residual_dbw03_scale01"]  # "one run meets the 0.05"
    one = designs[meets[0]]
    assert f"w = 0.3 with the range 0.1: {u(meets[0])} (at most {max(one['u_high']):.3f})" in flat
    assert f"and {mm(meets[0])} mm" in flat and np.mean(one["rms30_m"]) > 1e-4
    others = {n: r for n, r in designs.items() if n not in meets}
    quiet = min(others, key=lambda n: np.mean(others[n]["u_high"]))
    assert quiet == "rl_residual_scale005"
    assert f"`--rl-residual-scale 0.05`, at {u(quiet)}" in flat
    assert f"accuracy: {mm(quiet)} mm against its base's 0.267" in flat
    same = {n: r for n, r in designs.items() if "_dbw" not in n}  # the base as it is
    base = {f"{r['base_u_high']:.3f}" for r in same.values()}
    assert base == {"0.044"} and "The base alone, as it is, has 0.044 in these runs" in flat
    assert {f"{1e3 * r['base_rms30_m']:.3f}" for r in same.values()} == {"0.267"}
    scale = ("rl_residual_scale005", "rl_residual_scale01", "rl_residual")
    assert f"ends at {', '.join(mm(n) for n in scale[:2])} and {mm(scale[2])} mm" in flat
    assert f"with {', '.join(u(n) for n in scale[:2])} and {u(scale[2])} above" in flat
    lp = [n for n in designs if "_tau" in n or "_du0" in n]
    t30 = [1e3 * np.mean(rows[n]["rms30_m"]) for n in lp]
    hi = [np.mean(rows[n]["u_high"]) for n in lp]
    assert f"{min(t30):.3f}–{max(t30):.3f} mm with {min(hi):.3f}–{max(hi):.3f} above" in flat
    best = min(designs, key=lambda n: np.mean(designs[n]["rms30_m"]))
    assert best == "rl_residual_logstd2"
    assert f"{mm(best)} mm after 1 M steps" in flat and f"But it has {u(best)} above" in flat
    assert f"against the residual row's {mm('rl_residual')} mm after 2 M" in flat
    ref = ("rl_residual_reference", "rl_residual_reference_logstd2")
    assert f"{mm(ref[0])} mm and {u(ref[0])} above 50 Hz ({u(ref[1])} with" in flat
    # the band ratios of the reference-only policy's command against its base's (seed 0)
    folder = ROOT / "benchmarks/figures" / ref[0]
    ratio = []
    for lo, hi_hz in ((50, 100), (350, 500)):
        power = []
        for m in ("ppo-residual", "force-pd"):
            z = np.load(folder / f"trial_{m}.npz")
            assert int(z["trial"]) == 30
            f, p = welch(z["u"], fs=1.0 / float(z["t"][1] - z["t"][0]), nperseg=512)
            power.append(p[(f >= lo) & (f < hi_hz)].sum())
        ratio.append(np.sqrt(power[0] / power[1]))
    assert f"by {ratio[0]:.2f}× from 50 to 100 Hz and by {ratio[1]:.2f}× from 350" in flat
    dem = ("rl_residual_demand10", "rl_residual_demand20")
    assert f"{mm(dem[0])} mm and {u(dem[0])} at 10 N, {mm(dem[1])} mm and {u(dem[1])} at 20" in flat
    dbw = ("rl_residual_dbw015", "rl_residual_dbw03", "rl_residual_dbw1")
    assert f"ends at {', '.join(mm(n) for n in dbw[:2])} and {mm(dbw[2])} mm with" in flat
    assert f"with {', '.join(u(n) for n in dbw[:2])} and {u(dbw[2])} above 50 Hz" in flat
    bases = [f"{1e3 * rows[n]['base_rms30_m']:.3f}" for n in dbw]
    assert f"({', '.join(bases[:2])} and {bases[2]} mm)" in flat
    assert all(np.mean(rows[n]["u_high"]) > 0.05 for n in dbw)  # "a floor above 0.05"
    assert all(np.mean(rows[n]["u_high"]) < np.mean(rows["rl_residual"]["u_high"]) for n in dbw)
    spent = sum(
        r["total_steps"]
        for name in designs
        for r in json.loads((ROOT / f"benchmarks/figures/{name}/results.json").read_text())["runs"]
    )
    assert f"took {spent:,} env steps on the default task ({len(designs)} runs" in flat
    assert all(r["seeds"] == 2 and abs(r["train_steps"] - 1e6) < 2e4 for r in designs.values())
    from agents.rl.configs import PPOResidualConfig

    cfg = PPOResidualConfig()
    assert cfg.rl_action_tau == 0 and cfg.rl_du_cost == 0 and cfg.rl_residual_scale == 0.2
    assert cfg.rl_observe == "all" and cfg.rl_residual_into == "command"


def test_the_valve_safe_search_is_as_docs_rl_says() -> None:
    d = json.loads((ROOT / "benchmarks/figures/ppo_search_residual_valve/search.json").read_text())
    flat = " ".join(RL.between("ppo_search_residual_valve").split())
    trials = d["trials"]
    assert d["max_u_high"] == 0.05 and all(t["state"] == "COMPLETE" for t in trials)  # no pruning
    ok = [t for t in trials if t["u_high"] <= 0.05]
    best = min(ok, key=lambda t: t["value_m"])
    assert f"{len(ok)} of the {len(trials)} settings meet 0.05" in flat
    assert f"ends at {1e3 * best['value_m']:.3f} mm (trial {best['number']}:" in flat
    p = best["params"]
    log_std = f"{p['ppo_log_std_init']:.2f}".replace("-", "−")
    assert f"range {p['rl_residual_scale']:g}, log-std {log_std})" in flat
    top = min(trials, key=lambda t: t["value_m"])
    assert (
        f"at {1e3 * top['value_m']:.3f} mm with {top['u_high']:.3f} (trial {top['number']})" in flat
    )
    table = d["refine"]["table"]
    assert all(r["mean_u_high"] > 0.05 for r in table)  # "neither of the two best meets it"
    rung = [f"{1e3 * r['mean_final_rms_m']:.3f} mm with {r['mean_u_high']:.3f}" for r in table]
    assert f"end at {rung[0]} and at {rung[1]}" in flat
    first = [next(t for t in trials if t["params"] == r["params"])["u_high"] for r in table]
    assert {f"{u:.3f}" for u in first} == {"0.047"} and "against 0.047 each" in flat
    assert d["refine"]["best"]["mean_u_high"] == min(r["mean_u_high"] for r in table)
    res = [r for r in json.loads((FIGURES_RL / "rl_residual/results.json").read_text())["runs"]]
    mean = np.mean([r["rms_per_trial_m"][29] for r in res if r["method"] == "ppo-residual"])
    ratio = d["refine"]["best"]["mean_final_rms_m"] / mean
    assert f"that setting is {ratio:.1f}× less accurate than the residual row" in flat
    assert f"took {d['total_env_steps']:,} env steps: {d['search_env_steps']:,}" in flat
    assert f"and {d['refine']['env_steps']:,} for the" in flat
    from agents.rl.configs import PPOResidualConfig

    assert PPOResidualConfig().rl_residual_scale == 0.2  # the defaults stay as searched


def test_the_observer_loop_residual_is_as_docs_rl_says() -> None:
    runs = json.loads((FIGURES_RL / "rl_residual_observer/results.json").read_text())["runs"]
    flat = " ".join(RL.between("rl_residual_observer").split())
    mine = [r for r in runs if r["method"] == "ppo-residual@observer-pd"]
    base = [r for r in runs if r["method"] == "observer-pd"]
    v = 1e3 * np.array([r["rms_per_trial_m"][29] for r in mine])
    u = np.array([r["diagnostics"]["u_rms_above_high"] for r in mine])
    ub = np.mean([r["diagnostics"]["u_rms_above_high"] for r in base])
    vb = 1e3 * np.mean([r["rms_per_trial_m"][29] for r in base])
    assert f"{v.mean():.3f} mm ({v.min():.3f}–{v.max():.3f}, {len(mine)} seeds, 1 M steps)" in flat
    assert f"with {u.mean():.3f} above 50 Hz (at most {u.max():.3f})" in flat and u.max() <= 0.05
    assert f"from its base's {vb:.3f} mm and {ub:.3f}" in flat
    force = json.loads((FIGURES_RL / "rl_residual/results.json").read_text())["runs"]
    uf = np.mean([r["diagnostics"]["u_rms_above_high"] for r in force if r["method"] == "force-pd"])
    assert f"quieter than the force loop's ({uf:.3f})" in flat and ub < uf
    obs = json.loads((FIGURES_RL / "observer/results.json").read_text())["runs"]
    q = [r["rms_per_trial_m"][29] for r in obs if r["method"] == "q-ilc@observer-pd"]
    assert f"Q-ILC on the same loop reaches {1e3 * np.mean(q):.3f} mm at trial 30" in flat
    assert f"(the `observer` run, {len(q)} seeds)" in flat and v.min() > 0.1  # the 0.10 target
    from agents.controllers.observer_loop import LAG_REF

    lag = {r["seed"]: r["info"]["model"]["valve_lag"] for r in base}
    worst = max(lag, key=lag.get)
    vw = 1e3 * next(r["rms_per_trial_m"][29] for r in base if r["seed"] == worst)
    t = lag[worst] + 1e-3  # the delay around the inner loop: the lag and one sample
    assert f"Seed {worst}'s base is at {vw:.3f} mm" in flat
    assert f"the largest of the three ({1e3 * lag[worst]:.2f} ms)" in flat
    assert f"({1e3 * t:.2f} ms with the sample)" in flat and f"{1e3 * LAG_REF:.1f} ms" in flat
    assert f"scaled down to {LAG_REF / t:.2f}" in flat


def test_the_cross_trial_design_check_is_as_docs_rl_says() -> None:
    d = json.loads((ROOT / "benchmarks/figures/cross_trial_dev/summary.json").read_text())
    flat = " ".join(RL.between("cross_trial_dev").split())
    rows = d["tasks"]
    assert d["seeds"] == 1 and len(rows) == 16
    ratio = {t: r["ratio10"][0] for t, r in rows.items()}
    assert all(v < 1 for v in ratio.values()) and sum(v <= 0.5 for v in ratio.values()) == 10
    assert "on all 16 dev tasks, to half or less on 10 of them" in flat
    worst = sorted(ratio, key=ratio.get)[-2:]
    assert worst == ["stroke-cap-end", "valve-lag-8ms"]
    assert f"(`valve-lag-8ms`, {ratio['valve-lag-8ms']:.2f})" in flat
    assert f"cap end ({ratio['stroke-cap-end']:.2f})" in flat
    peer = {t: r for t, r in rows.items() if "q-ilc-force" in r["peers"]}
    diff = {
        t: r["trial10_m"]["mean"] - r["peers"]["q-ilc-force"]["trial10_m"] for t, r in peer.items()
    }
    below = sorted(t for t, v in diff.items() if v < 0)
    assert len(peer) == 13 and f"below Q-ILC's on {len(below)}" in flat
    assert all(f"`{t}`" in flat for t in below)
    assert max(diff.values()) <= 3e-5 and "at most 0.03 mm above it on the other 8" in flat
    nd = rows["nonrep-drift"]
    assert (
        f"{1e3 * nd['trial10_m']['mean']:.3f} against "
        f"{1e3 * nd['peers']['q-ilc-force']['trial10_m']:.3f} mm" in flat
    )
    up = sorted(t for t, r in rows.items() if r["trial30_m"]["mean"] > 1.2 * r["trial10_m"]["mean"])
    assert up == ["amp-3mm", "nonrep-drift", "shape-s-curve"] and "back up on three tasks" in flat
    sc = rows["shape-s-curve"]
    assert f"{1e3 * sc['trial10_m']['mean']:.3f} → {1e3 * sc['trial30_m']['mean']:.3f} mm" in flat
    steps = d["env_steps"]
    assert RL.claim(f"{steps['total'] / 1e6:.2f} M env steps")


def test_the_cross_trial_learner_on_the_adapted_loop_dev_check_is_as_docs_rl_says() -> None:
    from benchmarks.readme import FAMILY_FORCE, FAMILY_FUZZY, FAMILY_OBSERVER, family_figures

    fig = ROOT / "benchmarks/figures"
    d = json.loads((fig / "cross_trial_dev_adapt/summary.json").read_text())
    assert d["argv"][d["argv"].index("--force-adapt") + 1] == "on" and d["seeds"] == 3
    seeds = [
        json.loads((fig / f"cross_trial_dev_adapt/seed{i}.json").read_text()) for i in range(3)
    ]
    v1 = json.loads((fig / "cross_trial_dev/seed0.json").read_text())
    for sd in seeds:
        assert sd["loop_settings"]["force_adapt"] is True
        assert sd["settings"] == v1["settings"]  # the same law and settings
    flat = " ".join(RL.between("cross_trial_dev_adapt").split())
    # the rule, read on seed 0 as the first run's one-seed check
    s0, b = seeds[0]["tasks"], v1["tasks"]
    assert set(s0) == set(b) and len(s0) == 16
    half = sum(r["rms_true_m"][9] / r["rms_true_m"][0] <= 0.5 for r in s0.values())
    half_v1 = sum(r["rms_true_m"][9] / r["rms_true_m"][0] <= 0.5 for r in b.values())
    rise = {t: s0[t]["rms_true_m"][9] / b[t]["rms_true_m"][9] for t in s0}
    assert half > half_v1 and max(rise.values()) <= 1.2
    assert (
        f"**It qualified on seed 0**: {half} of the 16 dev tasks at half or less ({half_v1}" in flat
    )
    other = {t: v for t, v in rise.items() if t != "valve-lag-8ms"}
    w = max(other, key=other.get)
    assert (
        f"trial 10 at {min(other.values()):.2f}–{max(other.values()):.2f}× the first run's on "
        f"the other 15 tasks, the most on `{w}`" in flat
    )
    rows = d["tasks"]
    v8 = rows["valve-lag-8ms"]
    assert (
        max(v8["ratio10"]) <= 0.5
        and b["valve-lag-8ms"]["rms_true_m"][9] > 0.9 * (b["valve-lag-8ms"]["rms_true_m"][0])
    )
    assert f"trial 10 is at {min(v8['ratio10']):.2f}–{max(v8['ratio10']):.2f} of trial" in flat
    assert f"{1e3 * v8['trial10_m']['mean']:.3f} mm on the mean" in flat
    t30 = v8["trial30_m"]["mean"]
    fam = family_figures("observer_families_dev")["valve-lag-8ms"]
    zn = fam["zn-pid"]
    assert f"Trial 30 is at {1e3 * t30:.3f} mm, {t30 / zn:.3f} of ZN-PID's {1e3 * zn:.3f}" in flat
    assert t30 > 0.1 * zn  # "short of 1/10"
    at_the_time = {
        m: np.mean([r["rms_per_trial_m"][29] for r in _rows("families_dev")
                    if r["method"] == m and r["task"] == "valve-lag-8ms"])
        for m in FAMILY_FUZZY + FAMILY_FORCE + FAMILY_OBSERVER
    }  # fmt: skip
    assert all(t30 < v for v in at_the_time.values())  # "below every learner ... at the time"
    now = _rows("force_adapt_phase_valve8")
    for m in ("wilc-tf", "noilc@force-pd"):
        v = np.mean([r["rms_per_trial_m"][29] for r in now if r["method"] == m])
        assert v < t30 and f"`{m}` at {1e3 * v:.3f} mm" in flat
    nd = rows["nonrep-drift"]["ratio10"]
    assert nd[0] < 1 < min(nd[1:])
    assert f"({nd[1]:.2f} and {nd[2]:.2f}), where seed 0 is at {nd[0]:.2f}" in flat
    assert RL.claim(
        f"the folder keeps seed 0; {d['env_steps']['total'] / 1e6:.2f} M env steps in all"
    )


def test_the_cross_trial_learner_on_the_adapted_loop_test_split_is_as_docs_rl_says() -> None:
    from benchmarks.readme import family_figures

    fig = ROOT / "benchmarks/figures"
    d = json.loads((fig / "cross_trial_test_adapt/summary.json").read_text())
    dev = json.loads((fig / "cross_trial_dev_adapt/seed0.json").read_text())
    assert d["seeds"] == 3 and d["argv"][d["argv"].index("--force-adapt") + 1] == "on"
    seeds = [
        json.loads((fig / f"cross_trial_test_adapt/seed{i}.json").read_text()) for i in range(3)
    ]
    for sd in seeds:  # the dev check's law and loop settings, unchanged
        assert sd["settings"] == dev["settings"] and sd["loop_settings"] == dev["loop_settings"]
    assert RL.claim(f"(at 3add6ee, {d['env_steps']['total'] / 1e6:.2f} M env steps)")
    flat = " ".join(RL.between("cross_trial_test_adapt").split())
    rows = d["tasks"]
    before = json.loads((fig / "cross_trial_test/summary.json").read_text())["tasks"]
    ok = [t for t, r in rows.items() if max(r["ratio10"]) <= 0.5]
    ok_before = [t for t, r in before.items() if max(r["ratio10"]) <= 0.5]
    assert set(rows) - set(ok) == {"nonrep-pulses"}
    assert f"every seed on {len(ok)} of the 12 test tasks** ({len(ok_before)} before)" in flat
    v5 = rows["valve-lag-5ms"]
    zn = family_figures("observer_families_test")["valve-lag-5ms"]["zn-pid"]
    b5 = before["valve-lag-5ms"]["ratio10"]
    assert (
        f"from {min(b5):.2f}–{max(b5):.2f} to {min(v5['ratio10']):.2f}–{max(v5['ratio10']):.2f}, "
        f"trial 10 {1e3 * v5['trial10_m']['mean']:.3f} mm on the mean "
        f"({v5['trial10_m']['mean'] / zn:.3f} of ZN-PID)" in flat
    )
    assert f"drifts up to {1e3 * v5['trial30_m']['mean']:.3f} mm" in flat
    np_ = [sd["tasks"]["nonrep-pulses"]["rms_true_m"] for sd in seeds]
    bad = max(range(3), key=lambda i: np_[i][9] / np_[i][0])
    t1 = sorted(1e3 * np_[i][0] for i in range(3) if i != bad)
    assert (
        f"{np_[bad][9] / np_[bad][0]:.2f} on seed {bad}, whose trial 1 was "
        f"{1e3 * np_[bad][0]:.3f} mm against {t1[0]:.3f}–{t1[1]:.3f} mm" in flat
    )
    nr = rows["nonrep-pulses"]
    assert nr["trial30_m"]["mean"] > nr["trial10_m"]["mean"]
    assert f"({1e3 * nr['trial10_m']['mean']:.3f} to {1e3 * nr['trial30_m']['mean']:.3f} mm" in flat
    peer = {t: r for t, r in rows.items() if "q-ilc-force" in r["peers"]}
    below = sorted(
        t
        for t, r in peer.items()
        if r["trial10_m"]["mean"] < r["peers"]["q-ilc-force"]["trial10_m"]
    )
    assert len(peer) == 9 and f"below it on {len(below)} (" in flat
    assert all(f"`{t}`" in flat for t in below)


def test_the_cross_trial_test_split_is_as_docs_rl_says() -> None:
    d = json.loads((ROOT / "benchmarks/figures/cross_trial_test/summary.json").read_text())
    flat = " ".join(RL.between("cross_trial_test").split())
    rows = d["tasks"]
    assert d["seeds"] == 3 and len(rows) == 12
    assert RL.claim(f"{d['env_steps']['total'] / 1e6:.2f} M env steps: 3")
    ok = sorted(t for t, r in rows.items() if max(r["ratio10"]) <= 0.5)
    miss = sorted(set(rows) - set(ok))
    assert len(ok) == 9 and miss == ["mismatch-friction", "nonrep-pulses", "valve-lag-5ms"]
    assert "at most half of trial 1 in every seed on 9 of the 12 test tasks" in flat

    def span(t: str) -> str:
        v = rows[t]["ratio10"]
        return f"{min(v):.2f}–{max(v):.2f}"

    assert f"down to {span('freq-1hz')} of it on `freq-1hz`" in flat
    assert f"({span('valve-lag-5ms')} in every seed" in flat
    assert min(rows["valve-lag-5ms"]["ratio10"]) > 0.5
    seeds = [
        json.loads((ROOT / f"benchmarks/figures/cross_trial_test/seed{s}.json").read_text())
        for s in range(3)
    ]
    np_ = [s["tasks"]["nonrep-pulses"]["rms_true_m"] for s in seeds]
    bad = max(range(3), key=lambda i: np_[i][9] / np_[i][0])
    others = [np_[i] for i in range(3) if i != bad]
    t1 = sorted(1e3 * o[0] for o in others)
    r = sorted(o[9] / o[0] for o in others)
    assert (
        f"{np_[bad][9] / np_[bad][0]:.2f} on the seed whose trial 1 was {1e3 * np_[bad][0]:.3f} "
        f"mm against {t1[0]:.3f}–{t1[1]:.3f} mm on the others, {r[0]:.2f}–{r[1]:.2f} on those"
        in flat
    )
    mf = rows["mismatch-friction"]["ratio10"]
    assert sum(v > 0.5 for v in mf) == 1 and f"on one seed ({max(mf):.2f})" in flat
    peer = {t: r for t, r in rows.items() if r["peers"]}
    assert len(peer) == 9

    def below(m: str) -> list[str]:
        return sorted(
            t for t, r in peer.items() if r["trial10_m"]["mean"] < r["peers"][m]["trial10_m"]
        )

    assert (
        len(below("wilc-force")) == 9 and "below WILC's (eq.(5) on the force loop) on all 9" in flat
    )
    assert f"below TF-WILC's on {len(below('wilc-tf'))}" in flat
    q = below("q-ilc-force")
    assert q == ["mismatch-friction", "noise-50um", "nonrep-pulses"]
    assert f"below Q-ILC's on {len(q)}" in flat and all(f"`{t}`" in flat for t in q)
    m = rows["mismatch-friction"]
    assert (
        f"{1e3 * m['trial10_m']['mean']:.3f} against "
        f"{1e3 * m['peers']['q-ilc-force']['trial10_m']:.3f} mm" in flat
    )
    tz = rows["shape-trapezoid"]
    a, b = tz["trial10_m"]["mean"], tz["peers"]["q-ilc-force"]["trial10_m"]
    worst = max(
        (t for t in peer if t not in q),
        key=lambda t: peer[t]["trial10_m"]["mean"] / peer[t]["peers"]["q-ilc-force"]["trial10_m"],
    )
    assert (
        worst == "shape-trapezoid"
        and f"by {a / b:.1f}× on `shape-trapezoid` ({1e3 * a:.3f} against {1e3 * b:.3f} mm)" in flat
    )
    train = seeds[0]["train_steps"] + seeds[0]["train_loop_steps"]
    assert all(s["train_steps"] + s["train_loop_steps"] == train for s in seeds)
    assert f"{train / 1e6:.2f} M env steps per seed on the dev tasks" in flat
    p = rows["nonrep-pulses"]
    qp = p["peers"]["q-ilc-force"]
    assert (
        f"({1e3 * p['trial10_m']['mean']:.3f} mm at trial 10, {1e3 * p['trial30_m']['mean']:.3f} "
        f"mm at trial 30)"
        in flat
        and f"(Q-ILC {1e3 * qp['trial10_m']:.3f} → {1e3 * qp['trial30_m']:.3f} mm)" in flat
    )
    assert all(r["trial30_m"] > r["trial10_m"] for r in p["peers"].values())


def test_td3_claims_match_the_td3_run() -> None:
    from benchmarks.readme import rl_rows

    by = {r["label"]: r for r in rl_rows()}
    block = " ".join(_claims_block("td3").split())

    def spread(label: str) -> str:
        v = np.array(by[label]["rms30_m"]) * 1e3
        return f"{v.mean():.3f} mm ({v.min():.3f}–{v.max():.3f})"

    def mean(label: str) -> str:
        return f"{1e3 * np.mean(by[label]['rms30_m']):.3f}"

    plain, res = "TD3, 64 staggered plants", "residual TD3 on the force loop"
    assert f"after 1 M steps**: {spread(plain).replace(' mm', ' mm', 1)}" in block
    assert f"plain SAC's {mean('SAC, 64 staggered plants')} at the same budget" in block
    runs = json.loads((FIGURES_RL / "td3_dev" / "results.json").read_text())["runs"]
    u = sorted(r["diagnostics"]["u_rms_above_high"] for r in runs if r["method"] == "td3")
    assert f"sits still ({u[0]:.3f} above 50 Hz), the other chatters ({u[1]:.3f})" in block
    assert f"ends at {spread(res)}**" in block
    assert f"below its base's {1e3 * by[res]['base_rms30_m']:.3f} mm" in block
    assert f"near residual SAC's {mean('residual SAC on the force loop')}" in block
    assert f"above residual PPO's {mean('residual PPO on the force loop')}" in block
    assert f"as they do: {by[res]['u_high']:.3f} above 50 Hz" in block
    speed = [r["info"]["train_steps_per_s"] for r in runs]
    assert f"trained at {min(speed):,.0f}–{max(speed):,.0f} env steps per second" in block


def test_the_default_task_noilc_runs_are_at_the_defaults_model() -> None:
    """Every committed default-task NOILC run on the newton loops (the 100-trial table and the
    design runs) was made with the defaults' model, the loop's own: no identification trial."""
    from benchmarks.readme import NOILC_DESIGN

    for run in ("noilc_force", *(r for r, _ in NOILC_DESIGN)):
        res = json.loads((FIGURES_RL / run / "results.json").read_text())
        rows = [r for r in res["runs"] if r["method"].startswith("noilc@")]
        assert rows, run
        for r in rows:
            assert r["info"]["model_source"] == "loop model", (run, r["method"], r["seed"])
            assert r["info"]["identification_steps"] == 0 and r["info"]["dc_gain"] is None
            assert r["config"]["noilc_model"] == "loop"


def test_the_force_loops_phase_rule_claims_match_its_runs() -> None:
    from agents.bench.aggregate import diverged
    from agents.controllers.configs import ForceLoopConfig
    from benchmarks.readme import FORCE_ADAPT_ROWS, force_phase_figures, suite_oracles

    f = force_phase_figures()
    flat = " ".join(OBSERVER.between("force_phase").split())
    now = ForceLoopConfig()
    assert (now.force_adapt, now.force_adapt_rule, now.force_adapt_below) == (True, "phase", 0.7)
    runs = _rows("force_adapt_phase_valve8")
    cfg = json.loads((FIGURES_RL / "force_adapt_phase_valve8/results.json").read_text())
    assert all(c["force_adapt_rule"] == "phase" and c["force_adapt_below"] == 0.7
               for c in cfg["meta"]["configs"].values())  # fmt: skip
    assert not any(diverged(np.array(r["rms_per_trial_m"])) for r in runs)
    v8, v5 = f["valve-lag-8ms"], f["valve-lag-5ms"]
    hf = max(v8[row]["phase"]["hf"] for row, _ in FORCE_ADAPT_ROWS)
    assert hf <= 0.05 and f"every row is at {hf:.3f} above 50 Hz" in flat
    mean = {row: np.mean(v8[row]["phase"]["rms30_m"]) for row, _ in FORCE_ADAPT_ROWS[1:]}
    best = min(mean, key=mean.__getitem__)
    delay = {row: np.mean(v8[row]["delay"]["rms30_m"]) for row, _ in FORCE_ADAPT_ROWS[1:]}
    d_best = min(delay, key=delay.__getitem__)
    assert mean[best] < delay[d_best]  # the rule set before the run
    assert f"`{best}`, ends at {1e3 * mean[best]:.3f} mm against the delay rule's" in flat
    assert f"best, {1e3 * delay[d_best]:.3f} mm (`{d_best}`)" in flat

    def span(task: dict, key: str) -> tuple[float, float]:
        x = [np.mean(task[row][key]["rms30_m"]) / task["zn"] for row, _ in FORCE_ADAPT_ROWS[1:]]
        return min(x), max(x)

    for task in (v8, v5):
        lo, hi = span(task, "phase")
        dlo, dhi = span(task, "design")
        assert hi < 0.1 and f"{lo:.3f}–{hi:.3f}" in flat and f"({dlo:.3f}–{dhi:.3f}" in flat
    alone = {t: {k: np.mean(f[t]["force-pd"][k]["rms30_m"]) for k in ("design", "phase")}
             for t in f}  # fmt: skip
    a8 = alone["valve-lag-8ms"]
    d8 = np.mean(v8["force-pd"]["delay"]["rms30_m"])
    assert f"from {1e3 * a8['design']:.3f} to {1e3 * a8['phase']:.3f} mm on `valve-lag-8ms`" in flat
    assert f"(the delay rule's loop: {1e3 * d8:.3f})" in flat
    a5 = alone["valve-lag-5ms"]
    assert f"from {1e3 * a5['design']:.3f} to {1e3 * a5['phase']:.3f} mm on `valve-lag-5ms`" in flat
    nr = [r["diagnostics"]["nonrepeatable_rms_m"] for r in runs if r["method"] != "force-pd"]
    nr0 = [r["diagnostics"]["nonrepeatable_rms_m"] for r in runs if r["method"] == "force-pd"]
    assert f"{1e3 * min(nr):.2f}–{1e3 * max(nr):.2f} mm on `valve-lag-8ms`" in flat
    assert f"(the loop alone: {1e3 * min(nr0):.2f}–{1e3 * max(nr0):.2f} mm)" in flat
    oracle = suite_oracles()[("valve-lag-8ms", "force")]
    n = np.mean(v8["noilc@force-pd"]["phase"]["rms30_m"])
    assert n < oracle and f"({1e3 * n:.3f} against {1e3 * oracle:.3f} mm)" in flat


def test_the_slow_valves_by_hand_probe_is_as_docs_say() -> None:
    flat = " ".join(OBSERVER.between("valve8_scale_probe").split())
    runs = {n: _rows(f"valve8_scale_probe/{n}") for n in ("s055", "s070")}
    cfg = json.loads((FIGURES_RL / "valve8_scale_probe/s055/results.json").read_text())
    assert cfg["meta"]["configs"]["wilc-tf"]["force_wn"] == pytest.approx(0.55 * 90)
    t30 = [r["rms_per_trial_m"][29] for r in runs["s055"] if r["method"] == "noilc@force-pd"]
    hf = {n: [r["diagnostics"]["u_rms_above_high"] for r in runs[n]] for n in runs}
    lo, hi = (f"{min(hf[n]):.3f}–{max(hf[n]):.3f}" for n in ("s055", "s070"))
    assert (
        f"At 0.55 of the design `noilc@force-pd` ends at {1e3 * min(t30):.3f}–"
        f"{1e3 * max(t30):.3f} mm and both rows stay at {lo} above 50 Hz; at 0.7 of the design "
        f"they are at {hi} above 50 Hz." in flat
    )
    # the delay rule's learners on the same task, beside the loop alone (the section's prose)
    delay = _rows("force_adapt_valve8")
    nr = [r["diagnostics"]["nonrepeatable_rms_m"] for r in delay if r["method"] != "force-pd"]
    nr0 = [r["diagnostics"]["nonrepeatable_rms_m"] for r in delay if r["method"] == "force-pd"]
    assert OBSERVER.claim(
        f"mostly not repeatable ({1e3 * min(nr):.2f}–{1e3 * max(nr):.2f} mm of it at trials "
        f"26–30, against {1e3 * min(nr0):.2f}–{1e3 * max(nr0):.2f} mm for the loop alone)"
    )


def test_the_readme_states_the_force_loops_slow_valve_figures() -> None:
    from benchmarks.readme import FORCE_ADAPT_ROWS, force_phase_figures

    f = force_phase_figures()

    def span(task: str, key: str) -> str:
        x = [np.mean(f[task][r][key]["rms30_m"]) / f[task]["zn"] for r, _ in FORCE_ADAPT_ROWS[1:]]
        return f"{min(x):.3f}–{max(x):.3f}"

    assert README.claim(f"learners end at {span('valve-lag-8ms', 'phase')} of ZN-PID at trial 30")
    assert README.claim(f"({span('valve-lag-8ms', 'design')} at the design bandwidths)")
    v5 = span("valve-lag-5ms", "phase")
    assert README.claim(f"on the held-out 5 ms valve (its second look at that task) at {v5}")


def test_the_force_loops_command_target_claims_match_its_dev_run() -> None:
    from agents.bench.aggregate import diverged
    from agents.controllers.configs import ForceLoopConfig
    from benchmarks.readme import (
        FIGURES,
        FORCE_HF,
        FORCE_HF_KW,
        _load_path,
        force_adapt_dev_figures,
        force_adapt_dev_summary,
        rows_with,
    )

    flat = " ".join(OBSERVER.between("force_hf").split())
    s = force_adapt_dev_summary(FORCE_HF, **FORCE_HF_KW)
    d, t = s["defaults"], s["target"]
    assert t["within"] < d["within"] and t["geomean"] > d["geomean"]  # "does not qualify"
    assert f"{t['within']} of the {t['tasks']} repeatable dev tasks within 1.5× of the" in flat
    assert f"oracle against {d['within']}" in flat
    assert f"{1e3 * t['geomean']:.3f} against {1e3 * d['geomean']:.3f} mm" in flat
    new = _load_path(FIGURES / "noilc_dev_force_hf" / "results.json")["runs"]
    assert not any(diverged(np.array(r["rms_per_trial_m"])) for r in new)

    def above(rows: list) -> dict[str, float]:
        hf: dict[str, float] = {}
        for r in rows:
            if r["method"] in ("force-pd", "noilc@force-pd"):
                u = r["diagnostics"]["u_rms_above_high"]
                hf[r["task"]] = max(hf.get(r["task"], 0.0), u)
        return {k: v for k, v in hf.items() if v > 0.05}

    a_old = {k: v for k, v in above(rows_with("noilc_dev_loop_model", "dev")).items()}
    noilc = {k: v for k, v in above([r for r in new if r["method"] == "noilc@force-pd"]).items()}
    alone = above([r for r in new if r["method"] == "force-pd"])
    assert t["above"] == len(noilc) == 2 and d["above"] == len(a_old)  # NOILC rows only
    assert f"on 2 dev tasks against {d['above']} (`freq-2hz` {noilc['freq-2hz']:.3f} and" in flat
    assert f"`amp-3mm` {noilc['amp-3mm']:.3f} remain" in flat
    assert alone.keys() == noilc.keys()
    assert f"the loop alone is at {alone['freq-2hz']:.3f} and {alone['amp-3mm']:.3f} there" in flat
    f = force_adapt_dev_figures(FORCE_HF, **FORCE_HF_KW)
    for task in ("shape-s-curve", "amp-3mm", "shape-multisine", "payload-6kg", "freq-0.25hz"):
        a, b = f[task]["defaults"]["t30"], f[task]["target"]["t30"]
        assert f"`{task}` {1e3 * a:.3f} to {1e3 * b:.3f} mm" in flat or (
            f"`{task}` ({1e3 * a:.3f} to {1e3 * b:.3f} mm" in flat
        )
    scale = {}
    for r in new:
        if r["method"] == "force-pd":
            scale.setdefault(r["task"], []).append(r["info"]["bandwidths"]["wn"] / 90.0)
    for task, words in (("shape-s-curve", "at only {} of the design"),
                        ("payload-6kg", "at {} of the design"),
                        ("freq-2hz", None)):  # fmt: skip
        lo, hi = min(scale[task]), max(scale[task])
        if words:
            assert words.format(f"{lo:.2f}–{hi:.2f}") in flat
    both = scale["freq-2hz"] + scale["amp-3mm"]
    assert f"scaled to {min(both):.2f}–{max(both):.2f} of the design" in flat
    assert ForceLoopConfig().force_hf_target == 0.0  # "stays 0"


def test_the_cross_trial_learner_on_todays_force_loop_dev_check_is_as_docs_rl_says() -> None:
    from benchmarks.readme import family_figures

    flat = " ".join(RL.between("cross_trial_dev_phase").split())
    after = json.loads((FIGURES_RL / "cross_trial_dev_phase/summary.json").read_text())
    before = json.loads((FIGURES_RL / "cross_trial_dev_adapt/summary.json").read_text())
    seed = json.loads((FIGURES_RL / "cross_trial_dev_phase/seed0.json").read_text())
    assert seed["loop_settings"]["force_adapt_rule"] == "phase"  # today's defaults
    assert (
        seed["loop_settings"]["force_adapt"] and seed["loop_settings"]["force_adapt_below"] == 0.7
    )
    v8 = after["tasks"]["valve-lag-8ms"]
    zn = family_figures("observer_families_dev")["valve-lag-8ms"]["zn-pid"]
    t30 = v8["trial30_m"]["mean"]
    assert t30 < 0.1 * zn
    assert f"trial 30 at {1e3 * t30:.3f} mm, {t30 / zn:.3f} of ZN-PID's {1e3 * zn:.3f} mm" in flat
    noilc = np.mean([r["rms_per_trial_m"][29] for r in _rows("force_adapt_phase_valve8")
                     if r["method"] == "noilc@force-pd"])  # fmt: skip
    assert f"on the same loop ({1e3 * noilc:.3f} mm)" in flat
    b8 = before["tasks"]["valve-lag-8ms"]
    assert f"below the delay rule's run ({1e3 * b8['trial30_m']['mean']:.3f} mm)" in flat
    assert f"Trial 10 is at {v8['ratio10'][0]:.2f} of a trial 1 of" in flat
    assert f"{1e3 * v8['trial1_m']['mean']:.3f} mm ({1e3 * b8['trial1_m']['mean']:.3f} mm" in flat
    half = [t for t, r in after["tasks"].items() if r["ratio10"][0] <= 0.5]
    was = [t for t, r in before["tasks"].items() if r["ratio10"][0] <= 0.5]
    assert len(half) == len(was) == 11 and f"{len(half)} of the {len(after['tasks'])} dev" in flat
    nd = after["tasks"]["nonrep-drift"]["ratio10"][0]
    assert f"On `nonrep-drift` this seed is at {nd:.2f}" in flat


def test_no_row_of_the_force_loop_halves_a_single_trial_on_nonrep_pulses() -> None:
    runs = json.loads((ROOT / "benchmarks/figures/force_test/results.json").read_text())["runs"]
    curves: dict[str, list[list[float]]] = {}
    for r in sorted(runs, key=lambda r: r["seed"]):
        if r["task"] == "nonrep-pulses":
            curves.setdefault(r["method"], []).append(r["rms_per_trial_m"])
    ratio = {m: [c[9] / c[0] for c in cs] for m, cs in curves.items()}
    flat = " ".join(RL.between("cross_trial_test_adapt").split())
    for m in ("force-pd", "q-ilc-force"):
        assert len(ratio[m]) == 3
        assert f"{' / '.join(f'{x:.2f}' for x in ratio[m])} for `{m}`" in flat
    learners = ("q-ilc-force", "wilc-force", "wilc-tf")
    assert all(max(ratio[m]) > 0.5 for m in learners)
    assert all(x > 0.5 for x in ratio["wilc-force"])
    alone = [x for c in curves["force-pd"] for x in c[:30]]
    assert f"anywhere from {1e3 * min(alone):.3f} to {1e3 * max(alone):.3f} mm in a trial" in flat


def test_the_valves_between_are_as_docs_observer_says() -> None:
    import numpy as np

    from benchmarks.readme import VALVE_BETWEEN, valve_between_figures

    fig = ROOT / "benchmarks/figures"
    for side, run in VALVE_BETWEEN.items():  # the commands, commit and task file as stated
        meta = json.loads((fig / run / "results.json").read_text())["meta"]
        assert meta["git_commit"].startswith("ea68ad6")
        argv = meta["argv"]
        assert argv[argv.index("--task-file") + 1] == "benchmarks/tasks/valve_between.toml"
        assert ("--force-adapt-below" in argv) == (side == "always")
        assert all(t["split"] == "dev" for t in meta["tasks"].values())
    f = valve_between_figures()
    flat = " ".join(OBSERVER.between("valve_between").split())
    mean = {
        (t, m, side): float(np.mean(f[t][m][side]["rms30_m"]))
        for t in f
        for m in f[t]
        for side in VALVE_BETWEEN
    }
    learners = ("noilc@force-pd", "wilc-tf")

    def best(t: str, side: str) -> tuple[str, float]:
        m = min(learners, key=lambda m: mean[t, m, side])
        return m, mean[t, m, side]

    # the rule: plants whose scale is below 0.85 on every seed, always adapting
    ruled = [t for t in f if max(f[t]["force-pd"]["always"]["scale"]) < 0.85]
    assert sorted(ruled) == ["valve-lag-3.5ms", "valve-lag-4ms"]
    fails = [t for t in ruled if best(t, "always")[1] > best(t, "dead zone")[1]]
    assert fails == ["valve-lag-3.5ms"]  # so not adopted
    m, a = best("valve-lag-3.5ms", "always")
    _, d = best("valve-lag-3.5ms", "dead zone")
    sc = [x for r in f["valve-lag-3.5ms"].values() for x in r["always"]["scale"]]
    assert f"always adapting ({min(sc):.2f}–{max(sc):.2f} of the design bandwidths)" in flat
    assert f"ends at {1e3 * a:.3f} mm (`{m}`) against {1e3 * d:.3f} at the defaults" in flat
    assert all(x == 1.0 for t in f for r in f[t].values() for x in r["dead zone"]["scale"])
    hf = {side: [f[t][m][side]["hf"] for t in f for m in learners] for side in VALVE_BETWEEN}
    assert min(hf["dead zone"]) > 0.05
    assert f"({min(hf['dead zone']):.3f}–{max(hf['dead zone']):.3f}, worst seed)" in flat
    rows = [f[t][m]["always"]["hf"] for t in f for m in f[t]]
    assert f"every row is at {min(rows):.3f}–{max(rows):.3f}" in flat and max(rows) <= 0.05
    for m in learners:
        t = "valve-lag-4ms"
        assert mean[t, m, "always"] < mean[t, m, "dead zone"]
        assert f"`{m}` {1e3 * mean[t, m, 'always']:.3f} against" in flat
        assert f"{1e3 * mean[t, m, 'dead zone']:.3f}" in flat
    for t in f:
        assert mean[t, "force-pd", "always"] > mean[t, "force-pd", "dead zone"]
    t = "valve-lag-4ms"
    assert (
        f"(`force-pd` {1e3 * mean[t, 'force-pd', 'always']:.3f} against "
        f"{1e3 * mean[t, 'force-pd', 'dead zone']:.3f} mm at 4 ms)" in flat
    )
    assert not any(v["diverged"] for t in f for r in f[t].values() for v in r.values())
    assert "No seed diverges." in flat


def test_the_readme_states_the_valves_between() -> None:
    from benchmarks.readme import valve_between_figures

    f = valve_between_figures()
    learners = ("noilc@force-pd", "wilc-tf")
    dz = [f[t][m]["dead zone"]["hf"] for t in f for m in learners]
    every = [f[t][m]["always"]["hf"] for t in f for m in f[t]]
    assert README.claim(f"the learners' command is {min(dz):.3f}–{max(dz):.3f} above 50 Hz")
    assert README.claim(f"`--force-adapt-below 1` it is at most {max(every):.3f}")
    assert OBSERVER.text.count("### Valves between: where the dead zone leaves the design") == 1


def test_the_observer_loops_phase_rule_check_is_as_docs_observer_says() -> None:
    from benchmarks.readme import noilc_dev_figures, observer_phase_figures

    meta = json.loads((ROOT / "benchmarks/figures/observer_phase_valve8/results.json").read_text())[
        "meta"
    ]
    argv = meta["argv"]
    assert meta["git_commit"].startswith("3657f38")
    assert argv[argv.index("--observer-adapt-rule") + 1] == "phase"
    f = observer_phase_figures()
    flat = " ".join(OBSERVER.between("observer_phase").split())
    page = " ".join(OBSERVER.text.split())

    def mean(row: str, side: str) -> float:
        return 1e3 * float(np.mean(f[row][side]["rms30_m"]))

    dev = json.loads((ROOT / "benchmarks/figures/observer_dev/results.json").read_text())["runs"]
    delay = [r["info"]["bandwidths"]["wn"] / r["config"]["observer_wn"] for r in dev
             if r["task"] == "valve-lag-8ms" and r["method"] == "observer-pd"]  # fmt: skip
    assert len(delay) == 3 and f"takes it to about {np.mean(delay):.1f} of its design" in page
    n = noilc_dev_figures()["valve-lag-8ms"]
    ratio = n["noilc@observer-pd"] / n["oracles"]["noilc@observer-pd"]
    assert f"`noilc@observer-pd` ends at {ratio:.2f}× its oracle there" in page
    for row in ("observer-pd", "noilc@observer-pd"):
        assert mean(row, "phase") < mean(row, "delay")
        assert f"{mean(row, 'delay'):.3f} to {mean(row, 'phase'):.3f} mm" in flat
    assert f"at {f['observer-pd']['scale']:.2f} of the design bandwidths" in flat
    w = "wilc-tf@observer-pd"
    assert f"({mean(w, 'delay'):.3f} against {mean(w, 'phase'):.3f} mm)" in flat
    assert abs(mean(w, "phase") - mean(w, "delay")) < 0.01  # "stays where it was"
    assert f"ends at {1e3 * n['noilc@force-pd']:.3f} mm by the same rule" in flat
    nr = [1e3 * x for r in ("noilc@observer-pd", w) for x in f[r]["nr_m"]]
    alone = [1e3 * x for x in f["observer-pd"]["nr_m"]]
    assert f"({min(nr):.2f}–{max(nr):.2f} mm at trials 26–30)" in flat
    assert f"against {min(alone):.3f}–{max(alone):.3f} mm for the loop alone" in flat
    hf = max(f[r]["phase"]["hf"] for r in f if r != "zn")
    assert hf <= 0.05 and f"(at most {hf:.3f}, worst seed)" in flat


def test_the_cross_trial_learners_finer_windows_check_is_as_docs_rl_says() -> None:
    import statistics

    from agents.rl.configs import CrossTrialConfig

    flat = " ".join(RL.between("cross_trial_dev_fine").split())
    page = " ".join(RL.text.split())
    after = json.loads((FIGURES_RL / "cross_trial_dev_fine/summary.json").read_text())
    before = json.loads((FIGURES_RL / "cross_trial_dev_phase/summary.json").read_text())
    seed = json.loads((FIGURES_RL / "cross_trial_dev_fine/seed0.json").read_text())
    was = json.loads((FIGURES_RL / "cross_trial_dev_phase/seed0.json").read_text())
    assert seed["settings"]["ct_window"] == 0.025 and seed["settings"]["ct_neighbours"] == 4
    assert seed["loop_settings"] == was["loop_settings"]  # the same loop
    changed = {k for k in seed["settings"] if seed["settings"][k] != was["settings"][k]}
    assert changed == {"ct_window", "ct_neighbours"}
    assert CrossTrialConfig().ct_window == 0.05  # not adopted
    assert f"at 558d1ea ({after['env_steps']['total'] / 1e6:.2f} M env steps)" in page
    a, b = after["tasks"], before["tasks"]

    def below(s: dict) -> list[str]:
        return [t for t, r in s.items() if r["trial10_m"]["mean"] < r["peers"].get(
            "q-ilc-force", {}).get("trial10_m", 0.0)]  # fmt: skip

    peers = [t for t, r in a.items() if "q-ilc-force" in r["peers"]]
    assert len(peers) == 13 and len(below(b)) == 5
    assert f"below Q-ILC's on more than the {len(below(b))} of 13 dev tasks above" in page
    half = [t for t, r in a.items() if max(r["ratio10"]) <= 0.5]
    ratio = {t: a[t]["trial10_m"]["mean"] / b[t]["trial10_m"]["mean"] for t in a}
    worse = sorted(t for t, x in ratio.items() if x > 1.2)
    assert f"below Q-ILC's on 8 of the 13 tasks ({len(below(b))} before)" in flat
    assert len(below(a)) == 8 and len(half) == 11
    assert f"and {len(half)} of the 16 tasks are at half" in flat
    assert worse == ["payload-6kg", "valve-lag-8ms"]  # so the rule fails
    for t in worse:
        assert f"`{t}` ({ratio[t]:.2f}×)" in flat
    f2 = (a["freq-2hz"]["trial10_m"]["mean"], b["freq-2hz"]["trial10_m"]["mean"])
    assert f"trial 10 is at {1e3 * f2[0]:.3f} mm against {1e3 * f2[1]:.3f}" in flat
    g10 = statistics.geometric_mean(ratio.values())
    g30 = statistics.geometric_mean(
        a[t]["trial30_m"]["mean"] / b[t]["trial30_m"]["mean"] for t in a
    )
    assert (
        f"(geometric mean {g10:.2f}× the run" in flat and f"trial 30 is worse ({g30:.2f}×)" in flat
    )


def _grid_point(run: dict) -> dict:
    """The grid point a committed ILC row's tuning picked (its hyperparameters, no RMS)."""
    return {k: v for k, v in run["info"]["hyperparameters"].items() if not k.startswith("rms")}


def test_the_observer_loops_qilc_lead_check_is_as_docs_observer_says() -> None:
    from agents.methods import FORCE_LOOP_DEFAULTS
    from benchmarks.readme import (
        OBSERVER_QILC_LEADS,
        OBSERVER_QILC_ROW,
        dev_choice_summary,
        observer_qilc_figures,
    )

    fig = ROOT / "benchmarks/figures"
    new = json.loads((fig / "observer_qilc_leads40/results.json").read_text())
    old = json.loads((fig / "observer_dev/results.json").read_text())
    assert new["meta"]["git_commit"].startswith("900dc9c")
    assert new["meta"]["configs"]["q-ilc@observer-pd"]["ilc_leads"] == [10, 20, 40]
    assert FORCE_LOOP_DEFAULTS["q-ilc"]["ilc_leads"] == (5, 10, 20)  # the grid stays
    flat = " ".join(OBSERVER.between("observer_qilc_leads").split())
    page = " ".join(OBSERVER.text.split())
    f = observer_qilc_figures()
    (row,) = OBSERVER_QILC_ROW
    (_, a), (_, b) = OBSERVER_QILC_LEADS
    s = dev_choice_summary(f, [(row, a), (row, b)])
    assert s[(row, b)]["geomean"] > s[(row, a)]["geomean"]  # fails the rule
    assert f"geometric mean is {1e3 * s[(row, b)]['geomean']:.3f} mm against " \
        f"{1e3 * s[(row, a)]['geomean']:.3f}" in flat  # fmt: skip
    div = sorted(t for t, r in f.items() if r[(row, b)]["diverged"])
    assert div == ["noise-free", "valve-lag-8ms"] and all(f[t][(row, a)]["diverged"] for t in div)
    assert f"({s[(row, b)]['within']} of 14 against {s[(row, a)]['within']})" in flat
    runs = {(r["task"], r["seed"]): r for r in old["runs"] if r["method"] == row}
    edge = sum(r["info"]["hyperparameters"]["lead"] == 20 for r in runs.values())
    assert f"in {edge} of its 48 runs" in page
    force = json.loads((fig / "force_dev/results.json").read_text())["runs"]
    fl = [r["info"]["hyperparameters"]["lead"] for r in force if r["method"] == "q-ilc-force"]
    assert f"(the force loop's `q-ilc-force`: {fl.count(20)} of {len(fl)} in `force_dev`)" in page
    picks = [r["info"]["hyperparameters"]["lead"] for r in new["runs"]]
    assert f"longer lead in {picks.count(40)} of the 48 runs" in flat

    same = [r for r in new["runs"] if _grid_point(r) == _grid_point(runs[(r["task"], r["seed"])])]
    assert all(
        r["rms_per_trial_m"] == runs[(r["task"], r["seed"])]["rms_per_trial_m"] for r in same
    )
    assert f"The {len(same)} runs that pick the same point" in flat
    d = {r["seed"]: r for r in new["runs"] if r["task"] == "default"}
    for sd in (0, 2):
        assert d[sd]["info"]["hyperparameters"]["lead"] == 40
        t30 = (runs[("default", sd)]["rms_per_trial_m"][29], d[sd]["rms_per_trial_m"][29])
        assert f"seed {sd} goes from {1e3 * t30[0]:.3f} to {1e3 * t30[1]:.3f}" in flat


def test_the_observer_loops_qilc_selection_check_is_as_docs_observer_says() -> None:
    from agents.ilc.configs import QILCConfig
    from benchmarks.readme import (
        OBSERVER_QILC_ROW,
        OBSERVER_QILC_SELECT,
        dev_choice_summary,
        observer_qilc_figures,
    )

    fig = ROOT / "benchmarks/figures"
    new = json.loads((fig / "observer_qilc_select3/results.json").read_text())
    old = json.loads((fig / "observer_dev/results.json").read_text())
    assert new["meta"]["git_commit"].startswith("5753e3b")
    assert new["meta"]["configs"]["q-ilc@observer-pd"]["ilc_select_trials"] == 3
    assert QILCConfig().ilc_select_trials == 1  # the default stays
    flat = " ".join(OBSERVER.between("observer_qilc_select").split())
    f = observer_qilc_figures(OBSERVER_QILC_SELECT)
    (row,) = OBSERVER_QILC_ROW
    (_, a), (_, b) = OBSERVER_QILC_SELECT
    s = dev_choice_summary(f, [(row, a), (row, b)])
    div = sorted(t for t, r in f.items() if r[(row, b)]["diverged"])
    assert div == sorted(t for t, r in f.items() if r[(row, a)]["diverged"])
    assert div == ["noise-free", "stribeck-5mm-s", "valve-lag-8ms"]
    assert all(f"`{t}`" in flat for t in div)
    assert s[(row, b)]["above"] == 2 and s[(row, a)]["above"] == 1
    amp = (f["amp-3mm"][(row, b)]["hf"], f["amp-3mm"][(row, a)]["hf"])
    assert amp[0] > 0.05 >= amp[1]
    assert f"(`amp-3mm`'s worst seed at {amp[0]:.4f}, {amp[1]:.4f} before)" in flat
    assert f"a geometric mean of {1e3 * s[(row, b)]['geomean']:.3f} against " \
        f"{1e3 * s[(row, a)]['geomean']:.3f} mm" in flat  # fmt: skip
    assert s[(row, b)]["geomean"] < s[(row, a)]["geomean"]
    assert f"{s[(row, b)]['within']} of 14 tasks within 1.5× of the oracle against " \
        f"{s[(row, a)]['within']}" in flat  # fmt: skip
    runs = {(r["task"], r["seed"]): r for r in old["runs"] if r["method"] == row}

    moved = [r for r in new["runs"] if _grid_point(r) != _grid_point(runs[(r["task"], r["seed"])])]
    assert f"{len(moved)} of the 48 runs pick another point" in flat
    for t in ("stroke-cap-end", "payload-6kg"):
        assert (
            f"`{t}` {1e3 * f[t][(row, a)]['t30']:.3f} to {1e3 * f[t][(row, b)]['t30']:.3f}" in flat
        )
    sc = {r["seed"]: r["rms_per_trial_m"][29] for r in new["runs"] if r["task"] == "shape-s-curve"}
    sc0 = {sd: runs[("shape-s-curve", sd)]["rms_per_trial_m"][29] for sd in sc}
    assert f"seed 1 goes from {1e3 * sc0[1]:.3f} to {1e3 * sc[1]:.3f} mm" in flat
    c2 = next(r["rms_per_trial_m"] for r in new["runs"]
              if r["task"] == "shape-s-curve" and r["seed"] == 2)  # fmt: skip
    assert f"seed 2 at trials 6–8: {', '.join(f'{1e3 * x:.3f}' for x in c2[5:8])} mm" in flat
    assert f"from {1e3 * sc0[0]:.3f} to {1e3 * sc[0]:.3f} and from {1e3 * sc0[2]:.3f} to " \
        f"{1e3 * sc[2]:.3f}" in flat  # fmt: skip


def test_newton_diagnostics_claims_match_the_diagnoses() -> None:
    from benchmarks.readme import newton_diagnoses

    ds = newton_diagnoses()
    flat = " ".join(OBSERVER.between("newton_diagnostics").split())

    def mm(row: str, key: str) -> str:
        return f"{1e3 * np.mean([d[key] for d in ds[row]]):.3f}"

    def span(row: str, key: str) -> str:
        v = [1e3 * d[key] for d in ds[row]]
        return f"{min(v):.3f}–{max(v):.3f}"

    nr, rs = "nonrepeatable_rms_m", "replica_spread_rms_m"
    no, nf, qo = "noilc@observer-pd", "noilc@force-pd", "q-ilc@observer-pd"
    assert f"`{no}` has {mm(no, nr)} mm non-repeatable against a replica spread of" in flat
    assert f"spread of {mm(no, rs)} mm; `{nf}` has {mm(nf, nr)} against {mm(nf, rs)}." in flat
    alone, force_alone = mm("observer-pd", rs), mm("force-pd", rs)
    assert float(alone) < float(mm(no, rs)) and float(mm(nf, rs)) < float(force_alone)
    assert f"The loop alone spreads {alone} mm, and {mm(no, rs)} under NOILC's" in flat
    assert f"({force_alone} alone, {mm(nf, rs)} under NOILC)." in flat
    rev = 100 * np.mean([d["windows"]["reversals"] for d in ds[no]])
    assert f"{rev:.0f} % of NOILC's repeatable error on the observer loop" in flat
    assert f"{mm(qo, nr)} mm, against a spread of {mm(qo, rs)}." in flat
    assert f"differ by {mm(qo, 'trial_to_trial_rms_m')} mm from one" in flat
    assert f"a spread of {mm('wilc-tf@observer-pd', rs)} mm." in flat
    assert all(d[rs] > 4e-5 for row in (no, nf) for d in ds[row])  # "over 0.04 on every seed"
    assert f"{span(no, rs)} on the observer loop, {span(nf, rs)} on the force loop" in flat


def test_observer_damping_claims_match_the_check() -> None:
    from benchmarks.readme import OBSERVER_DAMPING, noilc_design_figures

    rows = {r["run"]: r for r in noilc_design_figures(OBSERVER_DAMPING, ("noilc@observer-pd",))}
    flat = " ".join(OBSERVER.between("observer_damping").split())
    d, a, z, both = (run for run, _ in OBSERVER_DAMPING)

    def mm(run: str, key: str) -> str:
        return f"{1e3 * rows[run][key]:.3f}"

    def passes(run: str) -> bool:  # the rule set before the runs
        r = rows[run]
        return r["nonrepeatable"] <= 4.5e-5 and r["t30"] <= 1.13e-4 and r["hf"] <= 0.05

    assert f"It is {mm(z, 'nonrepeatable')} mm with ζ 1.2 and {mm(a, 'nonrepeatable')}" in flat
    assert f"against {mm(d, 'nonrepeatable')} at the defaults." in flat
    assert f"falls from {mm(d, 't30')} to {mm(z, 't30')} and {mm(a, 't30')} mm" in flat
    assert f"at most {max(rows[z]['hf'], rows[a]['hf']):.3f} above 50 Hz" in flat
    assert passes(z) and passes(a) and not passes(both)
    assert rows[z]["t30"] < rows[a]["t30"]  # "ζ 1.2 has the lower trial-30 mean"
    assert f"give {mm(both, 't30')} mm at trial 30, but {mm(both, 'nonrepeatable')} mm" in flat
    assert f"and {rows[both]['hf']:.3f} above 50 Hz on the worst seed" in flat
    assert all(rows[r]["nonrepeatable"] > 4e-5 and rows[r]["t30"] > 6e-5 for r in (z, a, both))


def test_observer_cutoff_claims_match_the_check() -> None:
    from benchmarks.readme import OBSERVER_CUTOFF, noilc_design_figures

    rows = {r["run"]: r for r in noilc_design_figures(OBSERVER_CUTOFF, ("noilc@observer-pd",))}
    flat = " ".join(OBSERVER.between("observer_cutoff").split())
    base, c30, c40 = (run for run, _ in OBSERVER_CUTOFF)

    def mm(run: str, key: str) -> str:
        return f"{1e3 * rows[run][key]:.3f}"

    def passes(run: str) -> bool:  # the rule set before the runs
        r = rows[run]
        return r["t30"] <= 0.091e-3 and r["nonrepeatable"] <= 4.5e-5 and r["hf"] <= 0.05

    assert not passes(c30) and not passes(c40)
    assert f"{mm(base, 'repeatable')} to {mm(c30, 'repeatable')} mm" in flat
    assert mm(c30, "repeatable") == mm(c40, "repeatable")  # "both lower the repeatable part"
    assert f"{mm(c30, 'nonrepeatable')} mm at 30 Hz and {mm(c40, 'nonrepeatable')} at 40" in flat
    assert f"against {mm(base, 'nonrepeatable')}." in flat
    assert f"{mm(c30, 't30')} mm against {mm(base, 't30')}, at 40 Hz {mm(c40, 't30')}" in flat
    assert f"a repeatable part of {mm(base, 'repeatable')} mm" in " ".join(OBSERVER.text.split())


def test_filter_spread_claims_match_the_diagnosis() -> None:
    from benchmarks.readme import filter_probe, spread_at_reversals

    flat = " ".join(OBSERVER.between("filter_spread").split())
    f = spread_at_reversals()
    assert f"has {100 * f['energy']:.0f} % of its energy within 80 ms" in flat
    assert f"reference's {f['reversals']} reversals, {100 * f['time']:.0f} % of the trial" in flat
    assert f"peak, {1e3 * f['peak_m']:.3f} mm, from {-1e3 * f['from_s']:.0f} ms before" in flat
    assert f"to {1e3 * f['to_s']:.0f} ms after it" in flat
    a, b = (
        filter_probe(c)["diagnosis"]["replica_spread_rms_m"] for c in ("zeta12_cutoff40", "zeta12")
    )
    assert f"({1e3 * a:.3f} mm with NOILC's cut-off at 40 Hz, against {1e3 * b:.3f})" in flat


def test_filter_probes_claims_match_the_diagnoses() -> None:
    from benchmarks.readme import filter_probe

    flat = " ".join(OBSERVER.between("filter_probes").split())
    d = {c: filter_probe(c)["diagnosis"] for c in (
        "zeta12", "zeta12_qd30", "zeta12_qd60", "zeta12_qd100", "zeta12_qd30_comp05",
        "zeta12_revqd100", "zeta12_revqd60", "zeta12_revqd300", "zeta12_revqd100_w16",
    )}  # fmt: skip
    ladder = ["zeta12", "zeta12_qd30", "zeta12_qd60", "zeta12_qd100"]
    for lo, hi in itertools.pairwise(ladder):  # "a larger q_d lowers both parts"
        assert d[hi]["repeatable_rms_m"] <= d[lo]["repeatable_rms_m"] + 5e-7
        assert d[hi]["nonrepeatable_rms_m"] <= d[lo]["nonrepeatable_rms_m"] + 5e-7
    hf = {c: d[c]["u_rms_above_high"] for c in d}
    assert hf["zeta12_qd30"] <= 0.05 < hf["zeta12_qd60"] < hf["zeta12_qd100"]
    assert "over 0.05 above 50 Hz from q_d 60 on" in flat
    alpha = d["zeta12_qd30_comp05"]
    assert alpha["repeatable_rms_m"] < d["zeta12_qd30"]["repeatable_rms_m"]
    assert hf["zeta12_qd30_comp05"] > hf["zeta12_qd30"]
    base = d["zeta12"]["nonrepeatable_rms_m"]
    for c in ("zeta12_revqd100", "zeta12_revqd60", "zeta12_revqd300", "zeta12_revqd100_w16"):
        assert abs(d[c]["nonrepeatable_rms_m"] - base) <= 2.5e-6  # "stays at ζ 1.2's"
        assert d[c]["rms_m"] > d["zeta12_qd100"]["rms_m"]  # the whole trial's q_d buys more
    assert hf["zeta12_revqd100"] < hf["zeta12_qd100"] and hf["zeta12_revqd60"] < hf["zeta12_qd60"]
    assert "its non-repeatable part stays at ζ 1.2's" in flat
    q30 = d["zeta12_qd30"]
    for case in ("zeta12_qd30_demand15", "zeta12_qd30_demand3"):
        lp = filter_probe(case)["diagnosis"]
        assert lp["u_rms_above_high"] < q30["u_rms_above_high"]  # the chatter out ...
        assert lp["nonrepeatable_rms_m"] > q30["nonrepeatable_rms_m"]  # ... and the gain
    lp15, lp3 = (
        filter_probe(c)["diagnosis"] for c in ("zeta12_qd30_demand15", "zeta12_qd30_demand3")
    )
    assert (
        f"Over 1.5 ms q_d 30's command falls from {q30['u_rms_above_high']:.3f} to "
        f"{lp15['u_rms_above_high']:.3f} above 50 Hz and its non-repeatable part rises from "
        f"{1e3 * q30['nonrepeatable_rms_m']:.3f} to {1e3 * lp15['nonrepeatable_rms_m']:.3f} mm; "
        f"over 3 ms they are {lp3['u_rms_above_high']:.3f} and "
        f"{1e3 * lp3['nonrepeatable_rms_m']:.3f}." in flat
    )


def test_observer_qd_claims_match_the_check() -> None:
    from benchmarks.readme import OBSERVER_QD, noilc_design_figures

    rows = {r["run"]: r for r in noilc_design_figures(OBSERVER_QD, ("noilc@observer-pd",))}
    flat = " ".join(OBSERVER.between("observer_qd").split())
    base, qd = (run for run, _ in OBSERVER_QD)

    def mm(run: str, key: str) -> str:
        return f"{1e3 * rows[run][key]:.3f}"

    r = rows[qd]  # the rule set before the run
    assert r["t30"] <= 0.091e-3 and r["nonrepeatable"] <= 0.043e-3 and r["hf"] <= 0.05
    assert f"falls from {mm(base, 't30')} to {mm(qd, 't30')} mm" in flat
    assert f"from {mm(base, 'nonrepeatable')} to {mm(qd, 'nonrepeatable')} mm" in flat
    assert r["nonrepeatable"] < 4e-5 and f"the worst seed is at {r['hf']:.3f}" in flat
    assert max(r["t10"]) < 1e-4
    assert "(" + ", ".join(f"{1e3 * v:.3f}" for v in r["t10"][:2]) in flat


def test_observer_qd_dev_claims_match_the_dev_runs() -> None:
    from benchmarks.readme import OBSERVER_QD_DEV

    a, b, f, sa, sb, flat = _observer_noilc_choice(OBSERVER_QD_DEV, "observer_qd_dev")
    # the rule, set before the run: it does not qualify
    assert sb["above"] > 4 or sb["within"] < 11
    assert f"{sb['above']} tasks go over 0.05 above 50 Hz, against {sa['above']}" in flat
    assert f"{sb['within']} of the 14 repeatable tasks are within 1.5× of the oracle" in flat
    assert f"against {sa['within']}. No seed diverges" in flat and sb["diverged"] == 0
    assert f"{1e3 * sb['geomean']:.3f} mm against {1e3 * sa['geomean']:.3f}" in flat
    for t in ("freq-2hz", "amp-3mm", "valve-lag-8ms", "shape-s-curve"):
        assert f"`{t}` from {1e3 * f[t][a]['t30']:.3f} to {1e3 * f[t][b]['t30']:.3f}" in flat
    worse = sorted(f, key=lambda t: f[t][a]["t30"] - f[t][b]["t30"])[:2]
    assert worse == ["valve-lag-8ms", "shape-s-curve"]
    better = sorted(f, key=lambda t: f[t][b]["t30"] - f[t][a]["t30"])[:2]
    assert set(better) == {"amp-3mm", "freq-2hz"}


def test_observer_qd_fresh_claims_match_the_fresh_seeds() -> None:
    from benchmarks.readme import OBSERVER_QD, OBSERVER_QD_FRESH, noilc_design_figures

    rows = {r["run"]: r for r in noilc_design_figures(OBSERVER_QD_FRESH, ("noilc@observer-pd",))}
    old = {r["run"]: r for r in noilc_design_figures(OBSERVER_QD[:1], ("noilc@observer-pd",))}
    flat = " ".join(OBSERVER.between("observer_qd_fresh").split())
    d, z, q = (run for run, _ in OBSERVER_QD_FRESH)
    assert all(len(rows[r]["t10"]) == 6 for r in (d, z, q))

    def mm(run: str, key: str) -> str:
        return f"{1e3 * rows[run][key]:.3f}"

    assert f"{mm(z, 't30')} against {mm(d, 't30')} mm at trial 30" in flat
    assert f"{mm(z, 'nonrepeatable')} against {mm(d, 'nonrepeatable')} mm non-repeatable" in flat
    assert abs(rows[z]["t30"] - rows[d]["t30"]) < 2e-6  # "level"
    base = noilc_design_figures((("noilc_default30", "d"),), ("noilc@observer-pd",))[0]
    assert f"(0.113 to {1e3 * old['noilc_observer_zeta12']['t30']:.3f} mm)" in flat
    assert f"{1e3 * base['t30']:.3f}" == "0.113" and f"six fresh ones at {mm(d, 't30')}" in flat
    assert f"{mm(q, 't30')} mm at trial 30 and {mm(q, 'nonrepeatable')} mm non-repeatable" in flat
    assert rows[q]["nonrepeatable"] < 4e-5 and max(rows[q]["t10"]) < 1e-4
    assert f"at most {1e3 * max(rows[q]['t10']):.3f} mm at trial 10" in flat
    assert f"at most {rows[q]['hf']:.3f} above 50 Hz" in flat and rows[q]["hf"] <= 0.05
    assert rows[q]["t30"] > 6e-5


def test_observer_fast_dev_claims_match_the_run() -> None:
    from benchmarks.readme import fast_filter_use

    use = fast_filter_use()
    flat = " ".join(OBSERVER.between("observer_fast_dev").split())
    units = [(t, s) for t, seeds in use.items() for s in seeds]
    assert len(units) == 48 and all(s["q_d"] == 10.0 for _, s in units)  # "on none of the 48"
    assert all(s["same"] for _, s in units) and "bit for bit" in flat
    extra = sum(s["extra_steps"] for _, s in units)
    assert f"It cost {extra:,} env steps" in flat
    scaled = [s for _, s in units if s["hf"] is None]
    assert all(s["extra_steps"] == 0 for s in scaled)  # no trial where the bandwidths scaled
    assert f"On {len(scaled)} units the bandwidths were scaled" in flat
    tried = {(t, i): s["hf"] for t, seeds in use.items() for i, s in enumerate(seeds) if s["hf"]}
    assert len(tried) == 48 - len(scaled) and f"The other {len(tried)} trials" in flat
    assert min(tried.values()) > 0.045  # "all over 0.045"
    lo, hi = min(tried, key=tried.get), max(tried, key=tried.get)
    assert f"from {tried[lo]:.3f} (`{lo[0]}`) to {tried[hi]:.3f} (`{hi[0]}`)" in flat
    assert f"on the default task {tried[('default', 0)]:.3f}" in flat
    later = sum(s["hf"] is None for seeds in use.values() for s in seeds[1:])
    assert f"on {later} of the 32 units of seeds 1 and 2" in flat


def _observer_noilc_choice(runs: tuple, block: str) -> tuple:
    """(label a, label b, per-task figures, summary a, summary b, the block's claims) of a
    dev-suite choice of ``noilc@observer-pd`` between two committed runs."""
    from benchmarks.readme import OBSERVER_ZETA_KW, force_adapt_dev_figures, force_adapt_dev_summary

    (_, a), (_, b) = runs
    f = force_adapt_dev_figures(runs, **OBSERVER_ZETA_KW)
    s = force_adapt_dev_summary(runs, **OBSERVER_ZETA_KW)
    return a, b, f, s[a], s[b], " ".join(OBSERVER.between(block).split())


def test_observer_zeta_dev_claims_match_the_dev_runs() -> None:
    from benchmarks.readme import OBSERVER_ZETA_DEV

    a, b, f, sa, sb, flat = _observer_noilc_choice(OBSERVER_ZETA_DEV, "observer_zeta_dev")
    # the rule, set before the run
    assert sb["diverged"] == 0 and sb["within"] >= sa["within"] and sb["geomean"] <= sa["geomean"]
    assert f"{sb['within']} of the {sb['tasks']} repeatable tasks are within 1.5× of" in flat
    assert f"against {sa['within']}, and the geometric mean is {1e3 * sb['geomean']:.3f} mm" in flat
    assert f"against {1e3 * sa['geomean']:.3f}." in flat
    lower = [t for t, r in f.items() if r[b]["t30"] < r[a]["t30"]]
    higher = [t for t, r in f.items() if r[b]["t30"] >= r[a]["t30"]]
    assert f"lower on {len(lower)} of the {len(f)} dev tasks" in flat

    def pair(t: str) -> str:
        return f"{1e3 * f[t][a]['t30']:.3f} to {1e3 * f[t][b]['t30']:.3f}"

    gains = sorted(lower, key=lambda t: f[t][b]["t30"] - f[t][a]["t30"])[:3]
    assert gains == ["valve-lag-8ms", "amp-3mm", "freq-0.25hz"]
    for t in gains:
        assert f"`{t}` ({pair(t)}" in flat
    assert sorted(higher) == ["freq-2hz", "shape-multisine"]
    assert (
        f"`shape-multisine` ({pair('shape-multisine')}) and `freq-2hz` ({pair('freq-2hz')})" in flat
    )
    over = {t: r[b]["hf"] for t, r in f.items() if r[b]["hf"] > 0.05}
    assert len(over) == sb["above"] and sa["above"] == 2
    assert f"{sb['above']} tasks go over 0.05 above 50 Hz, against {sa['above']}" in flat
    for t, v in over.items():
        assert f"`{t}` ({v:.4f})" in flat if v < 0.0505 else f"`{t}` ({v:.3f})" in flat


def test_observer_zeta12_claims_match_the_run() -> None:
    from benchmarks.readme import OBSERVER_ZETA_ROWS, observer_figures, observer_zeta_figures

    f = observer_zeta_figures()
    flat = " ".join(OBSERVER.between("observer_zeta12").split())
    alone, q, no, w = OBSERVER_ZETA_ROWS
    a, b = "ζ 0.8", "ζ 1.2"

    def mm(row: str, z: str, key: str) -> str:
        return f"{1e3 * f[(row, z)][key]:.3f}"

    assert not any(r["diverged"] for r in f.values())
    for row in (q, no, w):
        assert f[(row, b)]["t30"] < f[(row, a)]["t30"] and f[(row, b)]["t100"] < f[(row, a)]["t100"]
    assert f"`{q}` goes from {mm(q, a, 't30')} to {mm(q, b, 't30')} mm, `{no}` from" in flat
    assert f"`{no}` from {mm(no, a, 't30')} to {mm(no, b, 't30')} and `{w}` from" in flat
    assert f"`{w}` from {mm(w, a, 't30')} to {mm(w, b, 't30')}." in flat
    t100 = (
        f"go from {mm(q, a, 't100')} to {mm(q, b, 't100')}, from {mm(no, a, 't100')} to "
        f"{mm(no, b, 't100')} and from {mm(w, a, 't100')} to {mm(w, b, 't100')}."
    )
    assert t100 in flat
    assert (
        f"trials is {mm(no, b, 'nonrepeatable')} mm**, against {mm(no, a, 'nonrepeatable')}" in flat
    )
    assert f"Its repeatable part, {mm(no, b, 'repeatable')} mm, is what" in flat
    assert f"{mm(alone, b, 't30')} against {mm(alone, a, 't30')} mm at trial 30" in flat
    assert (
        f"with {mm(alone, b, 'nonrepeatable')} non-repeatable against "
        f"{mm(alone, a, 'nonrepeatable')}." in flat
    )
    hf = {z: max(f[(m, z)]["hf"] for m in OBSERVER_ZETA_ROWS) for z in (a, b)}
    assert hf[b] <= 0.05 and f[(w, b)]["hf"] == hf[b]
    assert f"at most {hf[b]:.3f} above 50 Hz (`{w}`), against {hf[a]:.3f} at ζ 0.8." in flat
    force = observer_figures("noilc_force", ("noilc@force-pd",))["noilc@force-pd"]
    assert force["t30"] < f[(no, b)]["t30"] and force["t100"] < f[(no, b)]["t100"]
    assert f"is at {1e3 * force['t30']:.3f} mm at trial 30 and {1e3 * force['t100']:.3f}" in flat
    t10 = f[(no, b)]["t10"]
    assert sum(v > 1e-4 for v in t10) == 1
    assert "(" + ", ".join(f"{1e3 * v:.3f}" for v in t10) + ")" in flat


def test_the_readme_states_the_observer_loops_damping_check() -> None:
    from benchmarks.readme import (
        OBSERVER_ZETA_DEV,
        OBSERVER_ZETA_KW,
        force_adapt_dev_summary,
        observer_zeta_figures,
    )

    f = observer_zeta_figures()
    no = "noilc@observer-pd"
    assert README.claim(
        f"NOILC's from {1e3 * f[(no, 'ζ 0.8')]['t30']:.3f} to {1e3 * f[(no, 'ζ 1.2')]['t30']:.3f}"
        " mm at trial 30"
    )
    s = force_adapt_dev_summary(OBSERVER_ZETA_DEV, **OBSERVER_ZETA_KW)
    (_, a), (_, b) = OBSERVER_ZETA_DEV
    assert README.claim(
        f"({s[b]['within']} against {s[a]['within']} of {s[b]['tasks']} tasks within 1.5× of"
    )
    from agents.controllers.configs import ObserverLoopConfig

    zeta = ObserverLoopConfig().observer_zeta
    assert README.claim(f"(more damping than the default {zeta:g}, which was")
    title = "## What the learners leave on the default task: the loop's spread under a learned"
    assert OBSERVER.text.count(f"{title} profile") == 1
    from benchmarks.readme import OBSERVER_QD_DEV, OBSERVER_QD_FRESH, noilc_design_figures

    rows = {r["run"]: r for r in noilc_design_figures(OBSERVER_QD_FRESH, (no,))}
    d, z, q = (rows[run] for run, _ in OBSERVER_QD_FRESH)
    assert README.claim(f"({1e3 * z['t30']:.3f} against {1e3 * d['t30']:.3f} mm)")
    assert README.claim(
        f"six seeds at {1e3 * q['t30']:.3f} mm, {1e3 * q['nonrepeatable']:.3f} mm of it not"
    )
    sq = force_adapt_dev_summary(OBSERVER_QD_DEV, **OBSERVER_ZETA_KW)
    assert README.claim(f"50 Hz on {sq[OBSERVER_QD_DEV[1][1]]['above']} of the 16 dev tasks")


def test_observer_reversal_claims_match_the_fresh_seed_check() -> None:
    from benchmarks.readme import OBSERVER_REVERSAL, noilc_design_figures

    rows = {r["run"]: r for r in noilc_design_figures(OBSERVER_REVERSAL, ("noilc@observer-pd",))}
    (z, _), (b, _), _ = OBSERVER_REVERSAL
    flat = " ".join(OBSERVER.between("observer_reversal").split())
    for run, _ in OBSERVER_REVERSAL:
        argv = json.loads((ROOT / f"benchmarks/figures/{run}/results.json").read_text())["meta"][
            "argv"
        ]
        assert argv[argv.index("--seed-start") + 1] == "3"  # fresh seeds, none of the probes'

    def mm(run: str, key: str) -> str:
        return f"{1e3 * rows[run][key]:.3f}"

    r, q = rows[b], rows[z]
    assert r["nonrepeatable"] <= q["nonrepeatable"] and r["t30"] <= q["t30"] and r["hf"] <= 0.05
    assert (
        f"it has {mm(b, 'nonrepeatable')} mm non-repeatable against {mm(z, 'nonrepeatable')}"
        in flat
    )
    assert f"and {mm(b, 't30')} mm at trial 30 against {mm(z, 't30')}, with at most" in flat
    assert f"at most {r['hf']:.3f} above 50 Hz." in flat
    assert (
        q["nonrepeatable"] < 4e-5 and f"non-repeatable: {mm(z, 'nonrepeatable')}, against" in flat
    )
    from benchmarks.readme import OBSERVER_DAMPING

    zeta = {x["run"]: x for x in noilc_design_figures(OBSERVER_DAMPING, ("noilc@observer-pd",))}
    old = zeta["noilc_observer_zeta12"]["nonrepeatable"]
    assert f"against {1e3 * old:.3f} on seeds 0-2 above." in flat


def test_observer_reversal_dev_claims_match_the_dev_runs() -> None:
    from benchmarks.readme import OBSERVER_REVERSAL_DEV

    a, b, f, sa, sb, flat = _observer_noilc_choice(OBSERVER_REVERSAL_DEV, "observer_reversal_dev")
    assert sb["above"] > sa["above"]  # the rule, set before the run: it does not qualify
    assert f"{sb['above']} tasks go over 0.05 above 50 Hz, against {sa['above']}" in flat
    worst = sorted(f, key=lambda t: -f[t][b]["hf"])
    assert worst[:2] == ["amp-3mm", "freq-2hz"]
    assert f"`amp-3mm` at {f['amp-3mm'][b]['hf']:.3f} and `freq-2hz` at" in flat
    hz2 = f["freq-2hz"]
    assert f"at {hz2[b]['hf']:.3f} ({hz2[a]['hf']:.3f} without the bump)" in flat
    sc, pl = f["shape-s-curve"], f["payload-6kg"]
    assert worst[2:4] == ["shape-s-curve", "payload-6kg"] or worst[2:4] == [
        "payload-6kg",
        "shape-s-curve",
    ]
    assert (
        f"go from {sc[a]['hf']:.3f} and {pl[a]['hf']:.3f} to {sc[b]['hf']:.3f}" in flat
        and f"{sc[b]['hf']:.3f}" == f"{pl[b]['hf']:.3f}"
    )
    assert f"falls from {1e3 * sa['geomean']:.3f} to {1e3 * sb['geomean']:.3f} mm" in flat
    assert sa["within"] == sb["within"] and f"with {sb['within']} of {sb['tasks']}" in flat
    assert sb["diverged"] == 0
    gains = sorted(f, key=lambda t: f[t][b]["t30"] - f[t][a]["t30"])[:3]
    assert gains == ["amp-3mm", "valve-lag-8ms", "shape-s-curve"]
    for t in gains:
        pair = f"{1e3 * f[t][a]['t30']:.3f} to {1e3 * f[t][b]['t30']:.3f}"
        assert f"`{t}` ({pair}" in flat
    res = json.loads(
        (ROOT / "benchmarks/figures/noilc_dev_observer_reversal/results.json").read_text()
    )
    d = sorted((r for r in res["runs"] if r["task"] == "default"), key=lambda r: r["seed"])
    t30 = np.mean([r["rms_per_trial_m"][29] for r in d])
    nr = np.mean([r["diagnostics"]["nonrepeatable_rms_m"] for r in d])
    assert nr < 4e-5
    assert (
        f"it ends at {1e3 * t30:.3f} mm at trial 30 with a non-repeatable part of {1e3 * nr:.3f}"
        in flat
    )
    t10 = [r["rms_per_trial_m"][9] for r in d]
    assert sum(v > 1e-4 for v in t10) == 2
    assert (
        "(" + ", ".join(f"{1e3 * v:.4f}" for v in t10[:2]) + f" and {1e3 * t10[2]:.4f} mm)" in flat
    )
    from pneumatic_gym import tasks as suite

    for t, peak, share in (("amp-3mm", "9.4 mm/s", None), ("shape-s-curve", None, "61 %")):
        cfg = suite.get(t).config
        vd = np.gradient(cfg.reference_array, cfg.dt)
        if peak:
            assert f"never faster than {1e3 * np.abs(vd).max():.1f} mm/s" in flat
        if share:
            assert (
                f"for {100 * np.mean(np.abs(vd) < 0.02):.0f} % of the trial under 20 mm/s" in flat
            )


def test_observer_reversal_window_claims_match_the_fresh_seed_check() -> None:
    from agents.core.diagnosis import reversal_times
    from benchmarks.readme import OBSERVER_REVERSAL, noilc_design_figures
    from pneumatic_gym import tasks as suite

    rows = {r["run"]: r for r in noilc_design_figures(OBSERVER_REVERSAL, ("noilc@observer-pd",))}
    (z, _), (b, _), (w, _) = OBSERVER_REVERSAL
    flat = " ".join(OBSERVER.between("observer_reversal_window").split())
    argv = json.loads((ROOT / f"benchmarks/figures/{w}/results.json").read_text())["meta"]["argv"]
    assert argv[argv.index("--observer-reversal-window") + 1] == "0.08"
    assert argv[argv.index("--seed-start") + 1] == "3"
    rw, rz, rb = rows[w], rows[z], rows[b]
    assert rw["t30"] > rz["t30"]  # fails the rule set before the run
    assert f"{1e3 * rw['t30']:.4f} mm against {1e3 * rz['t30']:.4f} for ζ 1.2 alone" in flat
    assert rw["nonrepeatable"] <= rz["nonrepeatable"] and rw["hf"] <= 0.05
    assert (
        f"part is {1e3 * rw['nonrepeatable']:.4f} mm against {1e3 * rz['nonrepeatable']:.4f}"
        in flat
    )
    assert f"at most {rw['hf']:.3f} above 50 Hz." in flat
    assert (
        f"from {1e3 * rb['nonrepeatable']:.4f} mm (ungated) to {1e3 * rw['nonrepeatable']:.4f}"
        in flat
    )
    cfg = suite.get("default").config
    vd = np.gradient(cfg.reference_array, cfg.dt)
    t = np.arange(vd.size) * cfg.dt
    t_r = reversal_times(cfg.reference_array, cfg.dt)
    d = np.min(np.abs(t[:, None] - t_r[None, :]), axis=1)
    slow = np.abs(vd) < 0.02
    near = slow & (d <= 0.1)
    assert t_r.size == 3 and f"within {1e3 * d[near].max():.0f} ms of each of its three" in flat
    assert f"the gate is at least {np.exp(-((d[near].max() / 0.08) ** 2)):.2f}" in flat
    far = slow & (d > 0.1)
    ends = (far & (t < 0.5)).sum(), (far & (t > t[-1] - 0.5)).sum()
    assert ends[0] == ends[1] == far.sum() // 2
    assert f"({ends[0]} samples each)" in flat


def test_observer_dev_zeta_claims_match_the_dev_runs() -> None:
    from benchmarks.readme import (
        OBSERVER_DEV_ZETA,
        OBSERVER_DEV_ZETA_ROWS,
        dev_choice_figures,
        observer_dev_zeta_summary,
    )

    f = dev_choice_figures(OBSERVER_DEV_ZETA, rows=OBSERVER_DEV_ZETA_ROWS)
    s = observer_dev_zeta_summary()
    flat = " ".join(OBSERVER.between("observer_dev_zeta").split())
    q, w = OBSERVER_DEV_ZETA_ROWS
    a, b = (label for _, label in OBSERVER_DEV_ZETA)

    def lower(m: str) -> list[str]:
        return [t for t, r in f.items() if r[(m, b)]["t30"] < r[(m, a)]["t30"]]

    qa, qb, wa, wb = s[(q, a)], s[(q, b)], s[(w, a)], s[(w, b)]
    assert (
        f"within 1.5× of the oracle on {qb['within']} of 14 tasks, against {qa['within']}" in flat
    )
    assert f"mean of {1e3 * qb['geomean']:.3f} mm against {1e3 * qa['geomean']:.3f}." in flat
    assert f"diverged seeds fall from {qa['diverged']} to {qb['diverged']}:" in flat
    for t in ("noise-free", "stribeck-5mm-s", "valve-lag-8ms"):
        n = len(f[t][(q, a)]["diverged"]), len(f[t][(q, b)]["diverged"])
        assert f"`{t}` {n[0]} to {n[1]}" in flat
    assert f"lower on {len(lower(q))} of the {len(f)} tasks" in flat
    assert f"within 1.5× on {wb['within']} against {wa['within']}" in flat
    assert f"mean of {1e3 * wb['geomean']:.3f} against {1e3 * wa['geomean']:.3f} mm" in flat
    assert f"lower on {len(lower(w))} of the {len(f)} tasks. It is higher" in flat
    higher = sorted(set(f) - set(lower(w)))
    assert higher == ["freq-2hz", "payload-6kg", "stribeck-5mm-s", "valve-lag-8ms"]
    v = f["valve-lag-8ms"]
    pair = f"{1e3 * v[(w, a)]['t30']:.3f} to {1e3 * v[(w, b)]['t30']:.3f}"
    assert f"`valve-lag-8ms` ({pair} mm)" in flat
    assert f"on {qb['above']} tasks against {qa['above']} (Q-ILC)" in flat
    assert f"on {wb['above']} against {wa['above']} (TF-WILC)" in flat
    assert qb["within"] > qa["within"] and wb["within"] > wa["within"]  # "helps every learner"
    assert qb["geomean"] < qa["geomean"] and wb["geomean"] < wa["geomean"]
