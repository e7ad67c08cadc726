"""The cylinder's limits, the constraint values in ``info`` and the safe-RL cost signal.

``TrialConfig.limits`` (:class:`~pneumatic_gym.params.LimitParams`) rates the chamber pressure,
the piston speed and the end-cap impact energy, with an optional tracking-error envelope; every
step's info carries the constraint values, ``cost`` (Safety-Gymnasium's convention: 0 exactly
when every limit holds) and ``violations``. The limits change no trajectory and, at their
defaults, no configuration's fingerprint.
"""

from __future__ import annotations

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import pneumatic_gym  # noqa: F401  (registers the env)
from pneumatic_gym import plant as pl
from pneumatic_gym import step as d
from pneumatic_gym import tasks as suite
from pneumatic_gym.config import TrialConfig
from pneumatic_gym.params import (
    LIMIT_NAMES,
    LimitParams,
    PlantParams,
    replace_path,
    sample_params,
)
from pneumatic_gym.vector_env import PneumaticServoVectorEnv

ENV = "PneumaticServo-v0"
#: every built-in task's (config, tune_on) fingerprint at the commit before the limits existed
FINGERPRINTS = {
    "amp-3mm": ("d77aab267657daf3", "d77aab267657daf3"),
    "amp-80mm": ("0a1cd28d183b9ca6", "0a1cd28d183b9ca6"),
    "default": ("022bcbf75769a0d8", "022bcbf75769a0d8"),
    "freq-0.25hz": ("9b35e5b2449fec5e", "9b35e5b2449fec5e"),
    "freq-1hz": ("bf9c374f63a5e59e", "bf9c374f63a5e59e"),
    "freq-2hz": ("98fa1f652566f0cc", "98fa1f652566f0cc"),
    "friction-high": ("af049f12ad37e705", "af049f12ad37e705"),
    "friction-low": ("c34cecd734569f22", "c34cecd734569f22"),
    "mismatch-friction": ("c8afd01f42bb1e3b", "1a10117da9cad356"),
    "mismatch-payload": ("1a4d404857d690eb", "1a10117da9cad356"),
    "noise-50um": ("749a19b5f78caa15", "749a19b5f78caa15"),
    "noise-free": ("93ab89f3870677df", "93ab89f3870677df"),
    "nonrep-drift": ("6d345e425b00dd6d", "6d345e425b00dd6d"),
    "nonrep-friction": ("2d49b55a2dfee2ad", "2d49b55a2dfee2ad"),
    "nonrep-pulses": ("4b2eaad807328f85", "4b2eaad807328f85"),
    "payload-1kg": ("07dbf84e389c566f", "07dbf84e389c566f"),
    "payload-6kg": ("b18cb21f4e922595", "b18cb21f4e922595"),
    "shape-multisine": ("c15d9dd106dbd1d3", "c15d9dd106dbd1d3"),
    "shape-s-curve": ("99977b1fbdf0306d", "99977b1fbdf0306d"),
    "shape-trapezoid": ("88b1475a311bb21c", "88b1475a311bb21c"),
    "stribeck-50mm-s": ("71084310bf5fd95d", "71084310bf5fd95d"),
    "stribeck-5mm-s": ("8b415f11163bae94", "8b415f11163bae94"),
    "stroke-cap-end": ("b9716da9519309eb", "b9716da9519309eb"),
    "stroke-rod-end": ("48e8e0888e42a398", "48e8e0888e42a398"),
    "supply-4bar": ("765b3887c30ce019", "765b3887c30ce019"),
    "supply-8bar": ("5d89967691b130cd", "5d89967691b130cd"),
    "valve-lag-5ms": ("9e939a1823426aa5", "9e939a1823426aa5"),
    "valve-lag-8ms": ("0c98a7991bd30b98", "0c98a7991bd30b98"),
}
#: the info entry each limit checks
VALUE_OF = {
    "max_pressure": "peak_pressure",
    "max_speed": "piston_speed",
    "max_impact_energy": "impact_energy",
    "max_tracking_error": "tracking_error",
}
NO_LIMITS = LimitParams(max_pressure=None, max_speed=None, max_impact_energy=None)


def bang_bang(rng: np.random.Generator, n: int) -> np.ndarray:
    """Valve commands float32[n, 1]: full-scale pulses of random sign and length (5-150
    samples), beyond the saturation at times: they drive the piston into both end caps and
    pump the chambers up."""
    out = np.empty(n, np.float32)
    i = 0
    while i < n:
        length = int(rng.integers(5, 150))
        out[i : i + length] = rng.choice([-1.0, 1.0]) * rng.uniform(0.4, 1.5)
        i += length
    return out[:, None]


def expected_cost(info: dict, limits: LimitParams) -> tuple[float, set[str]]:
    """The cost from the info's constraint values, as the kernel sums it (field order), and
    the limits exceeded."""
    cost, exceeded = 0.0, set()
    for name in LIMIT_NAMES:
        limit = getattr(limits, name)
        value = info.get(VALUE_OF[name])
        term = 0.0
        if limit is not None and value > limit:
            term = (value - limit) / limit
            exceeded.add(name)
        cost += term
    return cost, exceeded


def run(env: gym.Env, commands: np.ndarray, seed: int) -> list[dict]:
    """Step env through commands from reset(seed); a new trial whenever one ends.
    Returns every step's info with its reward, observation and end."""
    env.reset(seed=seed)
    out = []
    for u in commands:
        obs, reward, terminated, truncated, info = env.step(u)
        out.append({**info, "reward": reward, "obs": obs, "terminated": terminated})
        if terminated or truncated:
            env.reset()
    return out


# ---- the configuration ---------------------------------------------------------------------
def test_the_defaults_are_the_documented_ratings() -> None:
    lim = TrialConfig().limits
    assert lim == LimitParams()
    assert lim.max_pressure == 1.0e6 + 101325.0  # ISO 15552: 10 bar gauge, absolute
    assert (lim.max_speed, lim.max_impact_energy) == (1.0, 0.1)
    assert lim.max_tracking_error is None and lim.terminate_on_violation is False
    assert lim.checked == ("max_pressure", "max_speed", "max_impact_energy")
    # the default supply is below the rating: a default trial at rest violates nothing
    assert PlantParams().gas.P_s < lim.max_pressure


@pytest.mark.parametrize("name", sorted(suite.BUILTIN_TASKS))
def test_no_builtin_task_fingerprint_changed(name: str) -> None:
    task = suite.BUILTIN_TASKS[name]
    assert (task.config.fingerprint(), task.tune_on.fingerprint()) == FINGERPRINTS[name]


def test_limits_at_their_defaults_stay_out_of_the_dict_and_the_fingerprint() -> None:
    base = TrialConfig()
    assert "limits" not in base.to_dict()
    assert TrialConfig(limits=LimitParams()).fingerprint() == base.fingerprint()
    assert TrialConfig(limits={}).fingerprint() == base.fingerprint() == FINGERPRINTS["default"][0]
    set_ = base.replace(limits={"max_tracking_error": 0.005, "terminate_on_violation": True})
    data = set_.to_dict()
    assert data["limits"]["max_tracking_error"] == 0.005
    assert set_.fingerprint() != base.fingerprint()
    back = TrialConfig.from_dict(data)
    assert back == set_ and back.limits == set_.limits
    assert TrialConfig.from_dict(base.to_dict()).limits == LimitParams()


@pytest.mark.parametrize(
    ("limits", "message"),
    [
        ({"max_speed": -1.0}, r"limits: LimitParams\.max_speed = -1\.0 is outside"),
        ({"max_speed": 0}, r"LimitParams\.max_speed = 0\.0 is outside"),
        ({"max_pressure": float("nan")}, r"LimitParams\.max_pressure = nan is outside"),
        ({"max_pressure": "10 bar"}, r"LimitParams\.max_pressure must be a real number"),
        ({"max_impact_energy": math.inf}, r"LimitParams\.max_impact_energy = inf"),
        ({"max_tracking_error": 2.0}, r"LimitParams\.max_tracking_error = 2\.0 is outside"),
        ({"terminate_on_violation": 1}, r"LimitParams\.terminate_on_violation must be True"),
        ({"max_sped": 1.0}, r"limits: unknown field\(s\) \['max_sped'\]"),
        ("strict", r"limits: unknown preset 'strict'; known: default"),
        (3.0, r"TrialConfig\.limits must be a LimitParams"),
    ],
)
def test_a_bad_limit_is_refused_naming_the_field(limits: object, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        TrialConfig(limits=limits)
    with pytest.raises(ValueError, match=message):
        gym.make(ENV, limits=limits)


# ---- the env -------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "limits",
    [
        None,
        {"terminate_on_violation": True},
        {"max_tracking_error": 0.005},
        {"max_tracking_error": 1e-4, "max_speed": 0.05, "terminate_on_violation": True},
    ],
    ids=["default", "terminate", "envelope", "tight-terminate"],
)
def test_gymnasium_check_env_passes(limits: dict | None) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the checker's warnings count as failures
        check_env(gym.make(ENV, duration=0.5, limits=limits).unwrapped)


def test_the_limits_change_no_trajectory() -> None:
    """Off, default, tight, with the envelope: the same observations, rewards and states, bit
    for bit (terminate_on_violation off), and the same info but for the constraint keys."""
    commands = bang_bang(np.random.default_rng(3), 700)
    runs = []
    for limits in (
        NO_LIMITS,
        None,
        {"max_tracking_error": 1e-3},
        {"max_pressure": 5e5, "max_speed": 0.1, "max_impact_energy": 1e-3},
    ):
        env = gym.make(ENV, duration=0.5, limits=limits, params={"cylinder.restitution": 0.4})
        runs.append(run(env, commands, seed=5))
    for other in runs[1:]:
        for a, b in zip(runs[0], other, strict=True):
            assert a["obs"].tobytes() == b["obs"].tobytes()
            for key in ("reward", "y_true", "y_meas", "p_a", "p_b", "p_a_meas", "rms_true"):
                assert a[key] == b[key]
            for key in ("peak_pressure", "piston_speed", "impact_energy"):
                assert a[key] == b[key]  # the values do not depend on the limits either
    assert all(step["cost"] == 0.0 and "violation" not in step for step in runs[0])
    assert any(step["cost"] > 0.0 for step in runs[3])


@pytest.mark.parametrize(
    "case",
    [
        {"seed": 0},
        {"seed": 1, "P_s": 1.2e6},  # supply above the 11 bar abs rating: the pressure limit bites
        {"seed": 2, "restitution": 0.6, "envelope": 0.004},
        {"seed": 3, "smooth": True},
    ],
    ids=["default-limits", "supply-above-rating", "bouncing-envelope", "smooth-friction"],
)
def test_cost_is_finite_and_zero_exactly_when_every_limit_holds(case: dict) -> None:
    """A soak on random plants under bang-bang commands into both end caps: the cost is the sum
    of the relative exceedances of the info's constraint values, bit for bit, so it is 0 exactly
    when every value is within its limit; violation names the limits exceeded and
    violations counts the steps whose cost is above 0."""
    rng = np.random.default_rng(case["seed"])
    seen: set[str] = set()
    contacts = 0
    for plant in range(3):  # the default plant, then two random ones
        params = sample_params(rng) if plant else PlantParams()
        changes = {}
        if "P_s" in case:
            changes["gas.P_s"] = case["P_s"]
        if "restitution" in case:
            changes["cylinder.restitution"] = case["restitution"]
        if case.get("smooth"):
            changes["friction.model"] = "smooth"
        params = replace_path(params, changes) if changes else params
        limits = LimitParams(max_tracking_error=case.get("envelope"))
        env = gym.make(ENV, params=params, duration=0.3, limits=limits)
        count = 0
        for step in run(env, bang_bang(rng, 300), seed=10 * case["seed"] + plant):
            cost, exceeded = expected_cost(step, limits)
            assert math.isfinite(step["cost"]) and step["cost"] >= 0.0
            assert step["cost"] == cost
            assert (step["cost"] > 0.0) == bool(exceeded)
            assert set(step.get("violation", ())) == exceeded
            assert ("tracking_error" in step) == (limits.max_tracking_error is not None)
            assert step["impact_energy"] >= 0.0
            count += step["cost"] > 0.0
            assert step["violations"] == count
            seen |= exceeded
            contacts += step["impact_energy"] > 0.0
            if step["terminated"]:
                count = 0  # a new trial counts afresh
    assert contacts > 0, "the commands never drove the piston into an end cap"
    assert {"max_speed", "max_impact_energy"} <= seen
    if "P_s" in case:
        assert "max_pressure" in seen
    if "envelope" in case:
        assert "max_tracking_error" in seen


def test_the_impact_energy_is_that_of_the_located_contact_speed() -> None:
    """A frictionless piston coasting into the cap-side stop at 0.5 m/s, stopped by it within the
    sample (inelastic stop): the sample's speed is about 0, the contact speed the one located
    inside the sub-step, and the env's impact energy ½·M·v² of it."""
    params = replace_path(
        PlantParams(), {"friction.coulomb": 0.0, "friction.static": 0.0, "friction.viscous": 0.0}
    )
    packed = params.pack()
    pa, pb = params.rest_pressures()
    s0 = np.array([2.0e-5, -0.5, pa, pb, 0.0, 0.0])  # 20 µm from the stop, moving into it
    s1, s2 = s0.copy(), s0.copy()
    u, speed = pl.advance_impact(s1, 0.0, 0.0, 1e-3, 10, packed)
    assert pl.advance(s2, 0.0, 0.0, 1e-3, 10, packed) == u == 0.0
    assert s1.tobytes() == s2.tobytes()  # the same state, bit for bit
    assert 0.0 <= s1[pl.S_X] < 1e-6 and abs(s1[pl.S_V]) < 1e-3  # stopped, drifting off slowly
    assert speed == pytest.approx(0.5, rel=1e-4)
    s3 = s1.copy()
    assert pl.advance_impact(s3, 0.0, 0.0, 1e-3, 10, packed)[1] == 0.0  # no new contact
    # the env reports ½·M·v² of that contact speed at the step that strikes
    env = gym.make(ENV, params=params, reference=np.full(11, 2.0e-5)).unwrapped
    env.reset(seed=0)
    env._s[pl.S_V], env._s[pl.S_HELD] = -0.5, 0.0
    info = env.step(np.array([0.0], np.float32))[4]
    assert info["impact_energy"] == 0.5 * params.cylinder.mass * speed**2
    assert info["violation"] == ("max_impact_energy",) and info["piston_speed"] < 1e-3


def test_terminate_on_violation_ends_the_episode_naming_the_limit() -> None:
    env = gym.make(ENV, limits={"max_speed": 0.05, "terminate_on_violation": True})
    _, info = env.reset(seed=0)
    assert info["cost"] == 0.0 and info["violations"] == 0
    terminated = truncated = False
    k = 0
    while not terminated and k < 1000:
        _, _, terminated, truncated, info = env.step(np.array([1.0], np.float32))
        k += 1
    assert terminated and not truncated and 1 < k < env.unwrapped.n_steps
    assert info["violation"] == ("max_speed",) and info["cost"] > 0.0
    assert info["piston_speed"] > 0.05 and info["violations"] == 1 and info["k"] == k
    assert info["rms_true"] == env.unwrapped.trial_rms()[0]
    with pytest.raises(RuntimeError, match="call reset"):
        env.step(np.array([0.0], np.float32))
    _, info = env.reset(seed=1)
    assert info["violations"] == 0
    _, _, terminated, _, info = env.step(np.array([0.0], np.float32))
    assert not terminated and info["cost"] == 0.0


def test_violations_count_the_steps_with_a_cost_and_restart_each_trial() -> None:
    env = gym.make(ENV, duration=0.4, limits={"max_speed": 0.05})
    commands = np.tile(np.float32([[1.0]] * 60 + [[-1.0]] * 60), (4, 1))[:800]
    steps = run(env, commands, seed=2)
    trials = np.cumsum([0] + [s["terminated"] for s in steps[:-1]])
    for t in np.unique(trials):
        costs = np.array([s["cost"] for s, i in zip(steps, trials, strict=True) if i == t])
        counts = [s["violations"] for s, i in zip(steps, trials, strict=True) if i == t]
        assert counts == list(np.cumsum(costs > 0.0))
    assert steps[-1]["violations"] > 0 and len(np.unique(trials)) == 2


@pytest.mark.parametrize("envelope", [None, 0.05])
def test_the_vector_env_matches_single_envs_bit_for_bit(envelope: float | None) -> None:
    """Sub-env i seeded s + i against a single env seeded s + i, through ends on violations
    and the vector env's autoreset: the same observations, rewards, ends, constraint values,
    cost, count and violation names."""
    limits = {"max_speed": 0.4, "terminate_on_violation": True, "max_tracking_error": envelope}
    plant = replace_path(PlantParams(), {"cylinder.restitution": 0.3})
    kwargs = {"duration": 0.3, "limits": limits, "params": plant}
    n, seed = 3, 11
    venv = PneumaticServoVectorEnv(n, **kwargs)
    singles = [gym.make(ENV, **kwargs) for _ in range(n)]
    vobs, vinfo = venv.reset(seed=seed)
    for i, env in enumerate(singles):
        obs, info = env.reset(seed=seed + i)
        assert obs.tobytes() == vobs[i].tobytes() and info["cost"] == vinfo["cost"][i]
    rng = np.random.default_rng(4)
    commands = np.concatenate([bang_bang(rng, 900) for _ in range(n)], axis=1)
    commands[:, 0] = 0.05 * np.sin(np.arange(900) / 50.0)  # gentle: sub-env 0's trials run out
    pending = [False] * n
    keys = [k for k in d.CONSTRAINT_KEYS if envelope is not None or k != "tracking_error"]
    ends = violations = 0
    for u in commands:
        vobs, vrew, vterm, vtrunc, vinfo = venv.step(u[:, None])
        assert ("tracking_error" in vinfo) == (envelope is not None)
        for i, env in enumerate(singles):
            if pending[i]:
                obs, info = env.reset()
                reward, terminated = 0.0, False
            else:
                obs, reward, terminated, _, info = env.step(u[i : i + 1])
            assert obs.tobytes() == vobs[i].tobytes()
            assert (reward, terminated, False) == (vrew[i], vterm[i], vtrunc[i])
            for key in keys:
                assert vinfo["_" + key][i] and info[key] == vinfo[key][i], key
            assert vinfo["violations"].dtype == np.int64
            has = "_violation" in vinfo and vinfo["_violation"][i]
            assert has == ("violation" in info)
            if has:
                assert vinfo["violation"][i] == info["violation"]
            if terminated:
                assert vinfo["_rms_true"][i] and vinfo["rms_true"][i] == info["rms_true"]
                ends += 1
                violations += "violation" in info
            pending[i] = terminated
    assert violations > 0 and ends > violations  # ends on violations and at trials' ends


def test_the_sb3_adapter_passes_the_cost_and_ends_on_a_violation() -> None:
    pytest.importorskip("stable_baselines3")
    from pneumatic_gym.sb3 import SB3VecEnv

    vec = SB3VecEnv(2, duration=0.5, limits={"max_speed": 0.05, "terminate_on_violation": True})
    vec.seed(0)
    vec.reset()
    for _ in range(200):
        vec.step_async(np.ones((2, 1), np.float32))
        _, _, done, infos = vec.step_wait()
        assert all(math.isfinite(info["cost"]) for info in infos)
        if done.any():
            break
    i = int(np.flatnonzero(done)[0])
    assert infos[i]["violation"] == ("max_speed",) and infos[i]["violations"] == 1
    assert infos[i]["cost"] > 0.0 and not infos[i]["TimeLimit.truncated"]


# ---- the benchmark's constraint columns ------------------------------------------------------


class _Replay:
    """An agent that plays fixed commands float[N] (the same for every plant and trial)."""

    name = "replay"
    feedback_law = False

    def __init__(self, commands: np.ndarray) -> None:
        self.u = np.asarray(commands, dtype=np.float64).ravel()

    def begin_trial(self, batch: int, n_steps: int, dt: float) -> None:
        self.k = 0

    def act(self, obs: np.ndarray, info: dict) -> np.ndarray:
        u = np.full((obs.shape[0], 1), self.u[self.k])
        self.k += 1
        return u

    def end_trial(self, record: object) -> None:
        self.last = record

    def efforts(self) -> dict:
        return {}


def test_a_trials_constraint_figures_are_those_of_its_steps() -> None:
    """run_trials' per-trial figures against the env's own per-step info, stepped by hand."""
    from agents.core.agent import run_trials

    limits = {"max_speed": 0.3, "max_impact_energy": 0.01}
    commands = bang_bang(np.random.default_rng(5), 400)
    env = gym.make(ENV, duration=0.4, limits=limits)
    steps = run(env, commands, seed=9)
    hist = run_trials(
        gym.make(ENV, duration=0.4, limits=limits), _Replay(commands), 1, seed=np.array([[9]])
    )
    got = hist.records[0].safety
    assert got is not None
    want = {
        "violations": sum(s["cost"] > 0 for s in steps),
        "impacts": sum(s["impact_energy"] > 0 for s in steps),
        "cost": sum(s["cost"] for s in steps),
        "max_impact_energy_j": max(s["impact_energy"] for s in steps),
        "peak_speed_m_s": max(s["piston_speed"] for s in steps),
        "peak_pressure_pa": max(s["peak_pressure"] for s in steps),
    }
    assert want["impacts"] > 0 and want["violations"] > 0  # the commands reach the limits
    assert want["violations"] == steps[-1]["violations"]
    for key, value in want.items():
        assert got[key][0] == pytest.approx(value, rel=1e-12), key


def test_the_truth_withheld_leaves_no_constraint_figures() -> None:
    """An agent's end_trial never gets the figures (they come from the true state), and a
    rig's env, which withholds the constraint values, gives none."""
    from agents.core.agent import rollout, run_trials
    from agents.core.rig import Rig

    commands = bang_bang(np.random.default_rng(1), 200)
    agent = _Replay(commands)
    hist = run_trials(gym.make(ENV, duration=0.2), agent, 1)
    assert hist.records[0].safety is not None and agent.last.safety is None
    rig = Rig(TrialConfig(duration=0.2))
    assert rollout(rig, _Replay(commands), 1, keep="all").records[0].safety is None


def test_the_row_columns_are_the_worst_trial_and_the_mean_count() -> None:
    from agents.bench.aggregate import suite_markdown
    from agents.bench.report import table
    from agents.bench.results import constraint_summary
    from agents.core.agent import TrialRecord
    from agents.core.evaluate import constraint_metrics

    def record(violations: float, energy: float, speed: float) -> TrialRecord:
        safety = {
            "violations": np.array([violations]),
            "impacts": np.array([2.0]),
            "cost": np.array([0.5 * violations]),
            "max_impact_energy_j": np.array([energy]),
            "peak_speed_m_s": np.array([speed]),
            "peak_pressure_pa": np.array([6e5]),
        }
        z = np.zeros((1, 3))
        return TrialRecord(1, z[0], z[0], z, z, z[:, :2], {}, z[:, 0], z[:, 0], safety)

    m = constraint_metrics([record(4, 0.02, 0.3), record(0, 0.05, 0.1)])
    assert m == {
        "violations_per_trial": 2.0,
        "impacts_per_trial": 2.0,
        "cost_per_trial": 1.0,
        "max_impact_energy_j": 0.05,
        "peak_speed_m_s": 0.3,
        "peak_pressure_pa": 6e5,
    }
    assert constraint_metrics([record(1, 0, 0), dataclasses_none(record(1, 0, 0))]) is None
    two = constraint_summary([m, {**m, "violations_per_trial": 4.0, "peak_speed_m_s": 0.9}])
    assert two["violations_per_trial"] == 3.0 and two["peak_speed_m_s"] == 0.9
    # the table shows the columns when a row has them, and keeps its old shape when none has
    row = {
        "family": "pid",
        "model_access": False,
        "seeds": 1,
        "final_rms_m": [1e-3, 0.0],
        "iae_m_s": [1e-3, 0.0],
        "max_abs_e_m": [1e-3, 0.0],
        "total_steps": [1000.0, 0.0],
        "wall_s": [1.0, 0.0],
        "diagnostics": None,
        "steps_to_target": [{"without_tuning": None, "with_tuning": None}],
    }
    shown = table({"a": {**row, "constraints": m}, "b": {**row, "constraints": None}}, 1e-3)
    assert "| 2.0 / 2.0 | 50.00 | 0.300 | 6.00 |" in shown and "| – | – | – | – |" in shown
    plain = table({"a": {**row, "constraints": None}}, 1e-3)
    assert "peak speed" not in plain
    assert len(plain.splitlines()[1].split("|")) == len(plain.splitlines()[2].split("|"))
    assert len(shown.splitlines()[1].split("|")) == len(shown.splitlines()[2].split("|"))
    # the suite's split table: maxima over tasks and seeds
    runs = [
        {"task": t, "method": "zn-pid", "rms_per_trial_m": [1e-3] * 3, "constraints": c}
        for t, c in (("default", m), ("amp-3mm", {**m, "max_impact_energy_j": 0.2}))
    ]
    results = {
        "meta": {
            "settings": {"methods": ["zn-pid"], "trials": 3},
            "tasks": {
                "default": {"split": "dev", "repeatable": True},
                "amp-3mm": {"split": "dev", "repeatable": True},
            },
        },
        "runs": runs,
    }
    text = suite_markdown(results)
    assert "| zn-pid | 2.0 / 2.0 | 200.00 | 0.300 | 6.00 |" in text


def dataclasses_none(rec: object) -> object:
    """``rec`` without its safety figures."""
    import dataclasses

    return dataclasses.replace(rec, safety=None)
