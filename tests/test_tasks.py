"""The task suite: names, the split rule, refusals, the env keyword, and the suite's figures."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import pneumatic_gym  # noqa: F401
from agents.cli import main, select_tasks
from agents.suite import diverged, suite_markdown, suite_summary
from pneumatic_gym import TrialConfig
from pneumatic_gym import tasks as suite
from pneumatic_gym.tasks import Task, max_piston_speed


def test_the_split_alternates_within_each_family_starting_with_dev() -> None:
    for family in suite.FAMILIES:
        members = [t for t in suite.TASKS.values() if t.family == family]
        assert [t.split for t in members] == [("dev", "test")[i % 2] for i in range(len(members))]
    assert suite.get("default").split == "dev"  # every design choice so far was made on it
    assert set(suite.names("dev")) | set(suite.names("test")) == set(suite.TASKS)
    assert len(suite.names("test")) >= 9


def test_the_suite_covers_what_it_promises() -> None:
    families = set(suite.FAMILIES)
    assert {"shape", "frequency", "amplitude", "payload", "supply", "friction", "noise"} <= families
    assert {"non-repeatable", "mismatch"} <= families
    nonrep = [t for t in suite.TASKS.values() if t.family == "non-repeatable"]
    assert nonrep and not any(t.repeatable for t in nonrep)
    for t in suite.TASKS.values():
        if t.family == "mismatch":
            assert t.tune_config is not None and t.tune_on != t.config
            assert t.tune_on.n_steps == t.config.n_steps
        else:
            assert t.tune_config is None and t.tune_on is t.config
    assert suite.get("default").config == TrialConfig()


def test_unknown_task_lists_the_known_ones() -> None:
    with pytest.raises(ValueError, match="unknown task 'payload'; known: default, shape-s-curve"):
        suite.get("payload")
    with pytest.raises(ValueError, match="unknown task"):
        gym.make("PneumaticServo-v0", task="nope")


def test_a_reference_faster_than_the_valve_can_feed_is_refused() -> None:
    ext, _ = max_piston_speed(TrialConfig().params)
    assert 1.0 < ext < 20.0  # m/s: a loose bound, far above any suite task
    fast = TrialConfig(reference_kwargs={"frequency": 20.0, "amplitude": 0.05}, duration=0.5)
    with pytest.raises(ValueError, match="valve can feed"):
        Task("fast", "custom", "too fast", "dev", fast)
    with pytest.raises(ValueError, match="leaves the stroke"):
        Task("far", "custom", "too far", "dev", TrialConfig(reference_kwargs={"amplitude": 0.15}))


def test_env_makes_a_task_and_refuses_config_with_task() -> None:
    env = gym.make("PneumaticServo-v0", task="payload-6kg")
    assert env.unwrapped.config == suite.get("payload-6kg").config
    assert env.unwrapped.config.params.cylinder.mass == 6.0
    with pytest.raises(ValueError, match="config or task"):
        gym.make("PneumaticServo-v0", task="payload-6kg", config=TrialConfig())


def test_select_tasks() -> None:
    assert list(select_tasks("all", {})) == list(suite.TASKS)
    assert list(select_tasks("test", {})) == suite.names("test")
    picked = select_tasks("noise-free,default,noise-free", {"duration": 1.0})
    assert list(picked) == ["noise-free", "default"]
    assert all(t.config.duration == 1.0 for t in picked.values())
    assert "changed: duration=1.0" in picked["default"].purpose


def test_tasks_command_lists_every_task(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["tasks"]) == 0
    out = capsys.readouterr().out
    for name in suite.TASKS:
        assert f"\n{name} " in out
    assert "dev and test alternate" in out


# ---- the suite's figures ---------------------------------------------------------------------
def test_divergence_flag() -> None:
    flat = np.full(30, 1e-3)
    assert diverged(flat) is False
    grows = np.concatenate([np.full(10, 1e-3), np.linspace(1e-3, 5e-3, 20)])
    assert diverged(grows) is True
    assert diverged(flat[:29]) is None  # needs trials 26-30


def _results(curves: dict[tuple[str, str], list[list[float]]], tasks: dict[str, dict]) -> dict:
    methods = list(dict.fromkeys(m for _, m in curves))
    runs = [
        {"task": t, "method": m, "seed": s, "rms_per_trial_m": c}
        for (t, m), cs in curves.items()
        for s, c in enumerate(cs)
    ]
    return {
        "meta": {"settings": {"methods": methods, "trials": 30}, "tasks": tasks},
        "runs": runs,
    }


def test_suite_summary_aggregates_per_split() -> None:
    def task(split: str, repeatable: bool = True) -> dict:
        return {"split": split, "repeatable": repeatable}

    flat = [1e-3] * 30
    half = [0.5e-3] * 30
    up = [1e-3] * 10 + [5e-3] * 20
    res = _results(
        {
            ("a", "zn-pid"): [flat, flat],
            ("a", "ilc"): [half, up],  # one seed diverges
            ("b", "zn-pid"): [flat],
            ("b", "ilc"): [[0.25e-3] * 30],
            ("c", "zn-pid"): [flat],
            ("c", "ilc"): [half],
            ("d", "zn-pid"): [flat],
            ("d", "ilc"): [[2e-3] * 30],
        },
        {"a": task("dev"), "b": task("dev"), "c": task("dev", False), "d": task("test")},
    )
    s = suite_summary(res)
    assert s["trial"] == 30
    a = s["tasks"]["a"]["ilc"]
    assert a["diverged_seeds"] == 1 and a["rms_m"]["30"] == pytest.approx(2.75e-3)
    dev = s["splits"]["dev"]["ilc"]
    # repeatable dev tasks a, b: ratios 2.75 and 0.25 -> median 1.5; c is non-repeatable
    assert dev["median_ratio_to_zn_pid"] == pytest.approx(1.5)
    assert dev["repeatable_tasks"] == 2
    assert dev["diverged_tasks"] == 1 and dev["wins"] == ["b", "c"]
    test = s["splits"]["test"]
    assert test["zn-pid"]["wins"] == ["d"] and test["ilc"]["median_ratio_to_zn_pid"] == 2.0
    md = suite_markdown(res)
    assert "**dev tasks**" in md and "**test aggregate**" in md
    assert "| a | **1.00 / 1.00 / 1.00** | 0.75 / 0.75 / 2.75 ↑1 |" in md
    assert "| c (non-rep.) |" in md
