"""The design-time ledger (docs/ledger.md, ``python -m benchmarks.ledger``) agrees with its data
and with the committed records it cites: every recorded figure is read back from its JSON,
every computed figure is the product of its factors, every task it names is a dev task or a
listed exception, and the PPO searches' recount is recomputed here from the search records.
The one budget rule is checked on the records: no row's budget holds its design-time search."""

from __future__ import annotations

import copy
import json
import subprocess
from pathlib import Path
from types import SimpleNamespace

import pytest

from benchmarks import ledger
from benchmarks import ledger_data as data

ROOT = Path(__file__).resolve().parents[1]


def test_check_passes_on_the_committed_page(capsys: pytest.CaptureFixture[str]) -> None:
    assert ledger.main(["--check"]) == 0
    assert "agrees" in capsys.readouterr().out


def test_check_fails_on_a_stale_page(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    page = tmp_path / "ledger.md"
    page.write_text(ledger.PAGE.read_text().replace("9,364,872", "9,364,873", 1))
    monkeypatch.setattr(ledger, "PAGE", page)
    assert ledger.main(["--check"]) == 1
    assert "differs" in capsys.readouterr().out
    page.write_text("# no block\n")
    assert ledger.main(["--check"]) == 1
    ledger.main([])  # writing restores the block, and --check passes again
    assert ledger.main(["--check"]) == 0


def test_every_cited_record_agrees() -> None:
    bad, skipped = ledger.problems()
    assert bad == []
    # only records that a later commit replaced may go unchecked (a clone without history)
    assert all("at " in s for s in skipped)
    assert sum(1 for _ in ledger.sources()) > 60


@pytest.mark.parametrize(
    ("method", "label", "field"),
    [
        ("ppo", "training, first rung", "steps"),  # a recorded figure
        ("ppo-residual", "evaluation episodes", "factor"),  # a factor with a record
        ("grid-pid", "one trial", "steps"),  # a computed figure's product
        ("force-pd", "the loop alone", "samples"),  # a factor of trial lengths
    ],
)
def test_a_wrong_number_fails(
    method: str, label: str, field: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    methods = copy.deepcopy(data.METHODS)
    (m,) = [x for x in methods if x["method"] == method]
    fig = next(f for r in m["runs"] for f in r["figures"] if f["label"].startswith(label))
    if field == "steps":
        fig["steps"] += 1
    elif field == "factor":
        fig["factors"][0]["n"] += 1
        fig["steps"] = fig["factors"][0]["n"] * fig["factors"][2]["n"]  # product kept right
    else:
        fig["factors"][1]["n"] += 1000
        fig["factors"][0]["n"] = fig["steps"] // fig["factors"][1]["n"]
    monkeypatch.setattr(data, "METHODS", methods)
    bad, _ = ledger.problems()
    assert bad and all(method in b for b in bad), bad


def test_a_wrong_budget_or_command_fails(monkeypatch: pytest.MonkeyPatch) -> None:
    methods = copy.deepcopy(data.METHODS)
    (zn,) = [x for x in methods if x["method"] == "zn-pid"]
    zn["budgets"][0]["steps"] = 107_999
    (ppo,) = [x for x in methods if x["method"] == "ppo"]
    ppo["runs"][0]["command"] = ppo["runs"][0]["command"].replace("--trials 12", "--trials 13")
    monkeypatch.setattr(data, "METHODS", methods)
    bad, _ = ledger.problems()
    assert len(bad) == 2
    assert any("zn-pid budget" in b for b in bad) and any("command" in b for b in bad)


def _ppo(methods: list[dict], name: str) -> dict:
    (m,) = [x for x in methods if x["method"] == name]
    return m


def _part(b: dict, label: str) -> dict:
    (p,) = [p for p in b["parts"] if p["label"] == label]
    return p


@pytest.mark.parametrize(
    ("change", "expect"),
    [
        # a part off by one: its record disagrees, the parts no longer sum to the budget, and
        # the row before the rule, less its search, is no longer its training
        ("training", ["budget ppo training", "parts sum", "not its training and base"]),
        # the search's recorded total put beside the row: its record and the recount disagree
        ("search", ["budget ppo search", "corrected total"]),
        # one evaluation more: its record (the curve's length) and the evaluation part disagree
        ("evaluations", ["budget ppo evaluations", "evaluations of 1"]),
        # the row as committed before the rule, off by one: its record and the sum disagree
        ("before", ["before the rule", "not its training and base"]),
    ],
)
def test_a_wrong_ppo_budget_fails(
    change: str, expect: list[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    methods = copy.deepcopy(data.METHODS)
    b = _ppo(methods, "ppo")["budgets"][0]
    if change == "training":
        _part(b, "training")["steps"] += 1
    elif change == "search":
        b["search"]["steps"] = 8_388_872
    elif change == "evaluations":
        b["evaluations"]["n"] += 1
    else:
        b["before"]["steps"] += 1
    monkeypatch.setattr(data, "METHODS", methods)
    bad, skipped = ledger.problems()
    if skipped:  # a clone without the replaced record: its record line is not there
        expect = [e for e in expect if e != "before the rule"]
    assert len(bad) == len(expect), bad
    for want, line in zip(expect, bad, strict=True):
        assert want in line and "ppo budget" in line, (want, line)


def test_a_config_off_its_recount_fails(monkeypatch: pytest.MonkeyPatch) -> None:
    """``ppo_search_steps`` must be the corrected total, not the search's recorded one."""
    from agents.rl import configs

    monkeypatch.setattr(configs, "PPOConfig", lambda: SimpleNamespace(ppo_search_steps=8_388_872))
    bad, _ = ledger.problems()
    assert len(bad) == 1 and "PPOConfig.ppo_search_steps 8,388,872" in bad[0], bad


def test_every_task_named_is_a_dev_task_or_a_listed_exception() -> None:
    from pneumatic_gym import tasks

    suite = set(tasks.names())
    named = ledger.tasks_named()
    for name in named:
        if name in data.NOT_DEV:
            assert name not in suite or tasks.get(name).split != "dev", name
        else:
            assert tasks.get(name).split == "dev", f"{name} is not a dev task: {named[name]}"
    # the exceptions are real ones, each named by a run and flagged on the page
    page = ledger.PAGE.read_text()
    for name in data.NOT_DEV:
        assert name in named, f"{name} is listed as an exception but no run names it"
        assert f"⚠ {name}" in page
    assert all(tasks.get(t).split == "dev" for t in data.DEV)
    for t in data.DEV:
        assert tasks.get(t).repeatable == (t in data.REPEATABLE_DEV), t


def test_the_rule_heads_the_page_one_rule_no_exception() -> None:
    page = ledger.PAGE.read_text()
    block = ledger.PATTERN.search(page)
    assert block is not None
    assert block.group(2).startswith("**The rule.**")
    rule = block.group(2).split("\n")[0]
    assert "no exception" in rule and "exception is" not in rule
    assert "ppo_search_steps" in rule and "schema 4" in rule and "upgrade" in rule
    # no column or cell says design-time spend is in a row's env steps
    assert "in the row's env steps?" not in page and "| yes," not in page


def test_every_method_is_a_registered_row() -> None:
    from agents import methods

    names = set(methods.names())
    for m in data.METHODS:
        assert m["method"] in names
        for b in m["budgets"]:
            row = b["row"].split(" ")[0]
            assert row in names or "@" in row, row
            methods.get(row)  # a composed row resolves (its method and loop are registered)


def _search(path: str) -> dict:
    return json.loads((ROOT / path).read_text())


def test_the_ppo_searches_recount_from_their_records() -> None:
    """Recomputed here from search.json alone: training steps as recorded, one default-task
    trial per evaluation (the curve's points), one force-pd build per worker."""
    from agents.rl.configs import PPOConfig, PPOResidualConfig
    from pneumatic_gym import tasks

    n = tasks.get("default").config.n_steps
    plain = _search(data.SEARCH)
    evals = sum(len(t["curve"]) for t in plain["trials"])
    evals += sum(len(r["curve"]) for r in plain["refine"]["runs"])
    plain_true = plain["total_env_steps"] + evals * n
    res = _search(data.SEARCH_RES)
    workers = int(res["argv"][res["argv"].index("--workers") + 1])
    quick = json.loads((ROOT / data.QUICK).read_text())["runs"]
    (base,) = [r for r in quick if r["method"] == "force-pd" and r["seed"] == 0]
    res_true = (
        res["total_env_steps"]
        + sum(len(t["curve"]) for t in res["trials"]) * n
        + workers * base["tuning_steps"]
    )
    assert (evals, plain_true) == (244, 9_364_872)
    assert res_true == 2_486_656
    got = {m["method"]: ledger.recount(r) for m, r in ledger.runs() if "recorded_total" in r}
    assert got["ppo"]["recorded"] == plain["total_env_steps"] == 8_388_872
    assert got["ppo-residual"]["recorded"] == res["total_env_steps"] == 1_958_496
    # ppo_search_steps holds the corrected totals, and the PPO rows record them beside
    assert got["ppo"]["corrected"] == plain_true == PPOConfig().ppo_search_steps
    assert got["ppo-residual"]["corrected"] == res_true == PPOResidualConfig().ppo_search_steps
    searches = {r["method"]: r["info"].get("search_steps") for r in quick if r["seed"] == 0}
    assert searches.get("ppo") == plain_true and searches.get("ppo-residual") == res_true
    assert round(100 * got["ppo"]["share"]) == 12
    assert round(100 * got["ppo-residual"]["share"]) == 27
    page = ledger.PAGE.read_text()
    assert "**9,364,872** (+11.6 %)" in page and "**2,486,656** (+27.0 %)" in page


def _rl_parts(row: dict) -> tuple[int, int, int]:
    """(training, base, evaluation) of an RL row: the curve's last training step, its base's
    tuning, its evaluation trials."""
    info = row["info"]
    return int(info["curve"][-1][0]), int(info.get("base_steps", 0)), int(info["eval_steps"])


def test_no_quick_row_budget_holds_its_search() -> None:
    """The one rule on the committed quick run: an RL row's budget is its training, its base's
    tuning and its evaluation trials, nothing else (its search is beside it); no other row
    records a search."""
    from pneumatic_gym import tasks

    res = json.loads((ROOT / data.QUICK).read_text())
    assert res["schema"] == data.QUICK_SCHEMA == 4
    rl = [r for r in res["runs"] if "curve" in r["info"]]
    assert {r["method"] for r in rl} == {"ppo", "ppo-residual"}
    for r in res["runs"]:
        if "curve" not in r["info"]:
            assert "search_steps" not in r["info"], r["method"]
            continue
        training, base, evaluation = _rl_parts(r)
        n = tasks.get(r["task"]).config.n_steps
        assert evaluation == len(r["info"]["curve"]) * n, r["method"]  # one trial each
        assert r["tuning_steps"] == training + base + evaluation, r["method"]
        assert r["info"]["search_steps"] > r["tuning_steps"], r["method"]  # not a part of it
    budgets = {
        b["row"]: b for m in data.METHODS for b in m["budgets"] if b["row"].startswith("ppo")
    }
    assert budgets["ppo"]["steps"] == 301_056 + 20_000 == 321_056
    assert budgets["ppo-residual"]["steps"] == 307_200 + 128_080 + 20_000 == 455_280


def test_results_before_the_rule_held_the_search_and_upgrade_moves_it() -> None:
    """The page says results made before the rule carried the recorded search in the RL rows'
    budget (without their evaluation trials), and that reading them moves it beside."""
    from agents.bench.results import upgrade

    docs = {run: f"benchmarks/figures/{run}/results.json" for run in data.RL_BEFORE_RULE}
    stored = {run: json.loads((ROOT / f).read_text()) for run, f in docs.items()}
    proc = subprocess.run(
        ["git", "-C", str(ROOT), "show", f"{data.BEFORE_RULE}:{data.QUICK}"],
        capture_output=True,
        text=True,
        check=False,
    )
    if proc.returncode == 0:  # a clone without history has only the runs above
        stored["quick before the rule"] = json.loads(proc.stdout)
    checked = 0
    for run, doc in stored.items():
        assert doc["schema"] < 4, run
        now = {(r["method"], r["task"], r["seed"]): r for r in upgrade(doc)["runs"]}
        for r in doc["runs"]:
            if "curve" not in r["info"]:
                continue
            training, base = int(r["info"]["curve"][-1][0]), int(r["info"].get("base_steps", 0))
            search = int(r["info"]["search_steps"])
            assert search in (8_388_872, 1_958_496), run  # the searches' recorded totals
            assert r["tuning_steps"] == training + base + search, run
            up = now[(r["method"], r["task"], r["seed"])]
            trials = 3 if r["config"].get("rl_memory", 0) > 0 else 1
            evals = len(r["info"]["curve"]) * trials * r["n_steps_per_trial"]
            assert up["info"]["eval_steps"] == evals, run
            assert up["tuning_steps"] == training + base + evals, run
            assert up["total_steps"] == r["total_steps"] - search + evals, run
            checked += 1
    assert checked >= 16
