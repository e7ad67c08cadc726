"""The registry's contract, over every registered row (as Gymnasium tests every registered env):
each named row and each METHOD@LOOP composition builds on a short task with a small budget,
runs two trials, counts its steps (the rig's count is the env steps taken), never reads the
true plant nor shows its agents a truth field, and round-trips its configuration; names resolve with
did-you-mean errors; ``--loop`` composes; outside code registers rows."""

from __future__ import annotations

import dataclasses
import importlib.util
import pickle

import numpy as np
import pytest
from conftest import PoisonedConfig, Watching, count_env_steps

from agents import methods
from agents.core import registry
from agents.core.evaluate import evaluate
from agents.core.rig import TRUTH_KEYS
from agents.methods.loops import clear_caches
from pneumatic_gym.config import TrialConfig

#: 512 samples, one period of a 2 Hz sine (both directions: the force loop identifies on it)
SHORT = TrialConfig(duration=0.512, reference_kwargs={"frequency": 2.0, "amplitude": 0.02})
#: SHORT, its plant readable by the simulator only
POISONED = PoisonedConfig(duration=0.512, reference_kwargs={"frequency": 2.0, "amplitude": 0.02})
#: small budgets for the contract runs, applied to every row that has the field
SMALL = {
    "zn_gains": 8,
    "zn_duration": 1.0,
    "grid_kp": (20.0, 40.0),
    "grid_ki": (1000.0,),
    "grid_kd": (1.5,),
    "ilc_gammas": (10.0,),
    "ilc_cutoffs": (5.0,),
    "ilc_leads": (1,),
    "tune_trials": 2,
    "noilc_weights": (0.1,),
    "noilc_taps": 100,
    "level": 5,
    "tf_detail_from": 4,
    "ga_generations": 0,
    "ga_population": 4,
    "ga_trials": 2,
    "ppo_steps": 1024,
    "ppo_envs": 2,
    "ppo_rollout": 256,
    "ppo_batch": 256,
    "ppo_search_steps": 777,
    "rl_base_ilc_trials": 2,
    "sac_steps": 1024,
    "sac_envs": 2,
    "sac_learning_starts": 256,
    "sac_buffer": 10_000,
    "sac_search_steps": 777,
    "sac_stagger": False,  # SHORT's 512 samples are no whole number of SAC's 5-sample steps
    "td3_steps": 1024,
    "td3_envs": 2,
    "td3_learning_starts": 256,
    "td3_buffer": 10_000,
    "td3_search_steps": 777,
    "td3_stagger": False,
    "oracle_iterations": 1,
    "oracle_spacing": 64,
}
HAS_SB3 = importlib.util.find_spec("stable_baselines3") is not None


def _rows() -> list[str]:
    """Every named row and every composition the registry can build."""
    out = list(methods.names())
    for m in methods.method_names():
        if methods.get_method(m).takes_loop:
            for lp in methods.loop_names():
                name = f"{m}@{lp}"
                try:
                    methods.get(name)
                except ValueError:
                    continue  # refused by units (checked below)
                out.append(name)
    return out


def _small(row: registry.Row) -> object:
    names = {f.name for f in dataclasses.fields(row.config_cls)}
    return row.config(**{k: v for k, v in SMALL.items() if k in names})


@pytest.mark.parametrize("name", _rows())
def test_every_row_builds_runs_two_trials_counts_and_round_trips(name: str) -> None:
    row = methods.get(name)
    if row.family == "rl" and not HAS_SB3:
        pytest.skip("needs the rl extra")
    cfg = _small(row)
    # the configuration round-trips: as data, through pickle (a process pool), and it validates
    again = row.config_cls(**{k: tuple(v) if isinstance(v, list) else v
                              for k, v in cfg.to_dict().items()})  # fmt: skip
    assert again == cfg
    assert pickle.loads(pickle.dumps(cfg)) == cfg
    row.check(SHORT, cfg)
    clear_caches()  # every tuning runs here, so every step is one the envs really took
    # a row without model access is built on a configuration whose plant raises when read
    # by anything but the simulator (and its datasheet): no builder reads the truth
    task = SHORT if row.model_access else POISONED
    with count_env_steps() as taken:
        built = row.build(task, cfg, seed=0)
    # the budget is the steps the envs took; a design-time search is recorded beside it
    assert built.tuning_steps == taken.steps
    for search in ("ppo_search_steps", "sac_search_steps", "td3_search_steps"):
        if hasattr(cfg, search):
            assert built.info["search_steps"] == getattr(cfg, search) == 777
    if row.loop is not None:  # the loop's tuning is in the row's budget
        part = registry.config_part(cfg, row.loop.config_cls)
        alone = registry.get(row.loop.name).build(SHORT, part, seed=0)  # memoized: charged
        assert alone.tuning_steps > 0
        assert built.tuning_steps >= alone.tuning_steps
    watch = Watching(built.agent)
    hist, out = evaluate(SHORT, watch, 2, seed=0)
    assert out["eval_steps"] == 2 * SHORT.n_steps == hist.env_steps
    assert np.all(np.isfinite(hist.rms_true)) and len(out["rms_per_trial_m"]) == 2
    # the benchmark sees the truth; the agent is never shown it, per step or per trial
    assert watch.keys and not watch.keys & TRUTH_KEYS
    assert all(r.y_true is None and r.rms_true is None for r in watch.records)


def test_the_row_names_of_today_keep_working() -> None:
    """The names results were committed under resolve to the same composition."""
    expect = {
        "zn-pid": "zn-pid",
        "grid-pid": "grid-pid",
        "fuzzy-pd": "fuzzy-pd",
        "p-ilc": "p-ilc@fuzzy-pd",
        "q-ilc": "q-ilc@fuzzy-pd",
        "noilc": "noilc@fuzzy-pd",
        "wilc-paper": "wilc@fuzzy-pd",
        "wilc-ga": "wilc-ga",
        "force-pd": "force-pd",
        "q-ilc-force": "q-ilc@force-pd",
        "wilc-force": "wilc@force-pd",
        "wilc-tf": "wilc-tf@force-pd",
        "ppo": "ppo",
        "ppo-residual": "ppo-residual@force-pd",
        "oracle": "oracle@fuzzy-pd",
    }
    assert {n: methods.get(n).canonical for n in expect} == expect
    assert set(expect) <= set(methods.names())
    assert "oracle" not in methods.default_names()  # minutes, and model access: only when asked
    assert methods.get("oracle").model_access


def test_a_loop_states_its_learners_defaults_in_its_units() -> None:
    fuzzy, force = methods.get("q-ilc").config(), methods.get("q-ilc@force-pd").config()
    assert max(fuzzy.ilc_gammas) <= 100.0 < min(force.ilc_gammas)  # 1/m vs N/m
    assert force.ilc_cutoffs == (10.0, 20.0, 40.0) and force.force_wn == 90.0


def test_unknown_names_suggest_the_nearest() -> None:
    with pytest.raises(ValueError, match="did you mean 'q-ilc'"):
        methods.get("q-ilcc")
    with pytest.raises(ValueError, match="did you mean 'force-pd'"):
        methods.get("q-ilc@forcepd")
    with pytest.raises(ValueError, match="runs on no feedback loop"):
        methods.get("wilc-ga@force-pd")


def test_a_method_that_learns_in_one_unit_is_refused_on_a_loop_in_another() -> None:
    registry.register_method(
        "x-valve-only",
        summary="a learner whose model is in valve-command units",
        config_cls=methods.get("noilc").method.config_cls,  # type: ignore[union-attr]
        build=lambda ctx, cfg, loop: None,  # type: ignore[arg-type,return-value]
        takes_loop=True,
        default_loop="fuzzy-pd",
        units=("valve command",),
    )
    try:
        assert methods.get("x-valve-only@fuzzy-pd").loop.name == "fuzzy-pd"  # type: ignore[union-attr]
        with pytest.raises(ValueError, match="learns in valve command"):
            methods.get("x-valve-only@force-pd")
    finally:
        registry._METHODS.pop("x-valve-only")
        registry._NAMED.pop("x-valve-only")


def test_the_named_frozen_ilc_residual_is_the_committed_runs_configuration() -> None:
    """``ppo-residual-ilc@observer-pd`` is exactly the configuration the 5-seed run measured as
    ``ppo-residual@observer-pd`` with the base and log-std flags (docs/rl.md), and it refuses to
    run without its ILC."""
    import json
    from pathlib import Path

    res = Path(__file__).resolve().parents[1] / "benchmarks/figures/rl_residual_ilc_observer"
    runs = json.loads((res / "results.json").read_text())["runs"]
    measured = next(r for r in runs if r["method"] == "ppo-residual@observer-pd")["config"]
    row = methods.get("ppo-residual-ilc")
    assert row.canonical == "ppo-residual-ilc@observer-pd"

    def data(cfg: dict) -> dict:
        return {k: tuple(v) if isinstance(v, list) else v for k, v in cfg.items()}

    mine = data(row.config().to_dict())
    # settings added after the run, at the values that run the loop it measured
    added = {
        "observer_adapt_rule": "delay",
        "observer_reversal_zeta": 0.0,
        "observer_reversal_speed": 0.02,
        "observer_reversal_window": 0.0,
        "observer_reversal_q_d": 0.0,
        "observer_reversal_q_window": 0.08,
        "observer_demand_tau": 0.0,
        "observer_fast_q_d": 0.0,
        "observer_hf_target": 0.045,
    }
    assert not set(added) & set(measured)
    assert mine == data(measured) | added
    plain = data(methods.get("ppo-residual@observer-pd").config().to_dict())
    changed = {k for k in mine if mine[k] != plain[k]}
    assert changed == {"rl_base_ilc", "ppo_log_std_init", "ppo_steps"}
    with pytest.raises(ValueError, match="rl_base_ilc='none' leaves ppo-residual-ilc"):
        row.config(rl_base_ilc="none")


def test_the_named_frozen_ilc_residual_on_the_force_loop_is_its_checked_configuration() -> None:
    """``ppo-residual-ilc@force-pd`` is the configuration run on seeds 2-9 as ``ppo-residual``
    with the base, log-std, range and action low-pass flags (docs/rl.md)."""
    import json
    from pathlib import Path

    res = Path(__file__).resolve().parents[1] / "benchmarks/figures"
    runs = json.loads((res / "rl_residual_ilc_force_tau10_fresh/results.json").read_text())["runs"]
    measured = next(r for r in runs if r["method"] == "ppo-residual")["config"]

    def data(cfg: dict) -> dict:
        return {k: tuple(v) if isinstance(v, list) else v for k, v in cfg.items()}

    mine = data(methods.get("ppo-residual-ilc@force-pd").config().to_dict())
    # settings added after the run; on the default task the dead zone keeps the loop's design
    # on every seed (scale 0.91-1 for seeds 0-9), so they are neutral here
    assert (mine.pop("force_adapt"), measured.pop("force_adapt")) == (True, False)
    assert mine.pop("force_adapt_below") == 0.7
    assert mine.pop("force_adapt_rule") == "phase"
    assert mine.pop("force_hf_target") == 0.0
    assert mine == data(measured)
    on_observer = methods.get("ppo-residual-ilc@observer-pd").config()
    assert on_observer.rl_residual_scale == 0.2 and on_observer.rl_action_tau == 0.0


def test_a_row_refuses_another_rows_configuration() -> None:
    with pytest.raises(ValueError, match="takes a"):
        methods.get("wilc-paper").build(SHORT, methods.get("q-ilc").config())


def test_loop_option_composes_every_method_that_takes_a_loop() -> None:
    from agents.cli.bench import expand_methods

    assert expand_methods("zn-pid,q-ilc,wilc", "force-pd") == [
        "zn-pid",
        "q-ilc@force-pd",
        "wilc@force-pd",
    ]
    assert expand_methods("q-ilc@zn-pid,wilc-paper", None) == ["q-ilc@zn-pid", "wilc-paper"]
    with pytest.raises(ValueError, match="none of the methods"):
        expand_methods("zn-pid,wilc-ga", "force-pd")
    with pytest.raises(ValueError, match="named twice"):  # one row under two names
        expand_methods("q-ilc,q-ilc@fuzzy-pd", None)
    with pytest.raises(ValueError, match="named twice"):
        expand_methods("wilc-force,wilc@force-pd", None)
    with pytest.raises(ValueError, match="names its loop already"):  # --loop would be ignored
        expand_methods("q-ilc,q-ilc-force", "force-pd")
    with pytest.raises(ValueError, match="names its loop already"):
        expand_methods("wilc-paper", "force-pd")


def test_bench_cli_runs_a_composed_row_and_names_it(tmp_path) -> None:
    import json

    from agents.cli import main

    argv = ["bench", "--methods", "wilc", "--loop", "zn-pid", "--level", "5", "--trials", "2"]
    argv += ["--duration", "0.512", "--no-progress", "--out", str(tmp_path), "--name", "r"]
    assert main(argv) == 0
    res = json.loads((tmp_path / "r" / "results.json").read_text())
    (row,) = res["runs"]
    assert row["method"] == "wilc@zn-pid" and row["row"] == "wilc@zn-pid"
    assert row["family"] == "wilc" and not row["model_access"]
    assert row["config"]["level"] == 5 and "zn_gains" in row["config"]


def test_registering_a_name_twice_or_a_bad_spec_is_refused() -> None:
    with pytest.raises(ValueError, match="already registered"):
        registry.register_loop(
            "zn-pid",
            summary="again",
            config_cls=methods.get("zn-pid").config_cls,
            build=lambda ctx, cfg: None,
        )
    with pytest.raises(TypeError, match="MethodConfig"):
        registry.register_method("x-bad", summary="", config_cls=dict, build=lambda c, g: None)
    with pytest.raises(ValueError, match="default_loop"):
        registry.register_method(
            "x-bad2",
            summary="",
            config_cls=methods.get("zn-pid").config_cls,
            build=lambda c, g: None,
            takes_loop=True,
        )


def test_a_gain_in_the_loops_own_unit_is_set_by_the_scoped_form_only(capsys) -> None:
    """--ilc-gammas in 1/m must not land on the force loop's Q-ILC, whose gains are in N/m."""
    from agents.cli.bench import parse_bench

    req = parse_bench(
        ["--methods", "q-ilc,q-ilc-force", "--ilc-gammas", "5,10", "--ilc-order", "3"]
    )
    assert req.configs["q-ilc"].ilc_gammas == (5.0, 10.0)
    force = req.configs["q-ilc-force"]
    assert force.ilc_gammas == (2000.0, 4000.0, 8000.0, 16000.0) and force.ilc_order == 3
    req = parse_bench(["--methods", "q-ilc-force", "--q-ilc-force.ilc-gammas", "4000"])
    assert req.configs["q-ilc-force"].ilc_gammas == (4000.0,)
    with pytest.raises(SystemExit):
        parse_bench(["--methods", "q-ilc-force", "--ilc-gammas", "5"])
    assert "--q-ilc-force.ilc-gammas" in capsys.readouterr().err
