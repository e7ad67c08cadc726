"""Safe RL: the cost measured from the sensors, the Lagrange multiplier, the ``--limits``
option, and a PPO-Lagrangian training that prices the cost into its reward."""

from __future__ import annotations

import numpy as np
import pytest

from agents.cli.bench import parse_bench, parse_limits
from agents.rl.safety import Lagrangian, measured_cost
from pneumatic_gym.params import LimitParams
from tests.conftest import requires_sb3


def _info(p_a: float, p_b: float, y_ref: float, y_meas: float) -> dict[str, np.ndarray]:
    return {
        "p_a_meas": np.array([p_a]),
        "p_b_meas": np.array([p_b]),
        "y_ref": np.array([y_ref]),
        "y_meas": np.array([y_meas]),
    }


def test_the_measured_cost_is_zero_within_the_ratings_and_relative_above() -> None:
    ratings = LimitParams(max_pressure=8e5, max_speed=0.5, max_tracking_error=0.01)
    safe = _info(6e5, 4e5, 0.10, 0.105)
    assert measured_cost(safe, np.array([0.49]), ratings)[0] == 0.0
    # each limit by its relative exceedance, summed: pressure 10 %, speed 20 %, envelope 50 %
    over = _info(4e5, 8.8e5, 0.10, 0.085)
    assert measured_cost(over, np.array([-0.6]), ratings)[0] == pytest.approx(0.1 + 0.2 + 0.5)
    # a limit switched off is not checked; the impact energy is never (no mass is rated)
    off = LimitParams(max_pressure=None, max_speed=None, max_impact_energy=1e-9)
    assert measured_cost(over, np.array([-0.6]), off)[0] == 0.0


def test_the_multiplier_rises_with_the_trial_cost_above_the_budget_and_never_below_zero() -> None:
    lag = Lagrangian(penalty=0.0, lr=0.5, budget=1.0)
    for _ in range(100):  # two plants, one trial each: 3 and 1 summed cost
        lag.add(np.array([0.03, 0.01]))
    assert lag.update(500) == 0.0 and not lag.history  # no trial ended yet: λ stays
    lag.end_trials(np.array([True, True]))
    assert lag.update(1000) == pytest.approx(0.5 * (2.0 - 1.0))
    lag.add(np.zeros(2))
    lag.end_trials(np.array([True, False]))  # a trial without cost: λ falls by η·d, to 0
    assert lag.update(2000) == 0.0
    assert [h[0] for h in lag.history] == [1000, 2000] and lag.history[1][2] == 0.0
    with pytest.raises(ValueError, match="lr"):
        Lagrangian(penalty=0.0, lr=float("nan"), budget=0.0)


def test_the_limits_option_sets_every_task_and_refuses_bad_input() -> None:
    assert parse_limits("max_tracking_error=0.005, max_speed=none") == {
        "max_tracking_error": 0.005,
        "max_speed": None,
    }
    req = parse_bench(["--methods", "zn-pid", "--limits", "max_tracking_error=0.005"])
    for task in req.tasks.values():
        assert task.config.limits == LimitParams(max_tracking_error=0.005)
    for bad, words in [
        ("max_sped=1", "unknown limit"),
        ("max_speed=-1", "max_speed"),
        ("max_speed=fast", "max_speed"),
        ("terminate_on_violation=on", "runs to its end"),
        ("", "at least one"),
    ]:
        with pytest.raises(ValueError, match=words):
            parse_limits(bad)


@requires_sb3
def test_ppo_lagrangian_prices_the_measured_cost_into_its_reward() -> None:
    """On a tight speed rating the first rollouts exceed it: λ rises from 0, and the training
    reward is the env's minus λ times the cost (checked against a plain PolicyVecEnv)."""
    from agents.core.rig import Rig
    from agents.rl.configs import PPOLagrangianConfig
    from agents.rl.sb3 import PolicyVecEnv
    from pneumatic_gym.config import TrialConfig

    task = TrialConfig(duration=0.2, limits={"max_speed": 0.02})
    spec = PPOLagrangianConfig()
    lag = Lagrangian(2.0, 0.0, 0.0)
    costly, plain = PolicyVecEnv(2, task, spec, cost=lag), PolicyVecEnv(2, task, spec)
    for venv in (costly, plain):
        venv.seed(3)
        venv.reset()
    actions = np.array([[1.0], [-1.0]], np.float32)
    ratings = Rig(task).datasheet.ratings
    for _ in range(60):
        r_cost = costly.step(actions)[1]
        r_plain = plain.step(actions)[1]
        # the same plants, the same noise: the rewards differ by λ times the measured cost
        c = measured_cost(costly._info, costly.io.velocity, ratings)
        assert np.allclose(r_plain - r_cost, 2.0 * c, rtol=1e-5, atol=1e-7)
    assert lag._running.sum() > 0  # the piston went faster than the rating

    from agents import methods

    recipe = methods.get("ppo-lagrangian")
    dual = PPOLagrangianConfig(
        ppo_steps=4096, ppo_rollout=128, ppo_cost_lr=0.05, ppo_cost_penalty=0.0
    )
    history = recipe.build(task, seed=0, config=dual).info["lagrangian"]
    # a trial is 200 steps, shorter than a rollout: trials end in every rollout, and λ rises
    assert len(history) == 2 and history[0][2] > 0 and history[-1][1] > history[0][1] > 0
    # the default: a fixed λ = 2, the cost-shaped reward
    fixed = recipe.build(task, seed=0, config=PPOLagrangianConfig(ppo_steps=4096))
    assert [h[1] for h in fixed.info["lagrangian"]] == [2.0] * len(fixed.info["lagrangian"])


@requires_sb3
def test_the_measured_cost_sees_less_than_the_true_one_on_the_committed_policies() -> None:
    """docs/rl.md: the 5 ms speed estimate lags a fast stroke, so a trial's measured cost is
    below its true cost (one trial of each committed seed-0 policy of the dual-ascent run)."""
    from pathlib import Path

    import gymnasium as gym

    from agents.rl.sb3 import PolicyAgent
    from pneumatic_gym.config import TrialConfig

    run = Path(__file__).resolve().parents[1] / "benchmarks" / "figures" / "safe_rl"
    task = TrialConfig(limits={"max_speed": 0.25})
    ratings = task.limits
    for name in ("ppo_seed0", "ppo-lagrangian_seed0"):
        agent = PolicyAgent.load(run / name)
        env = gym.make("PneumaticServo-v0", config=task)
        obs, info = env.reset(seed=5)
        agent.begin_trial(1, task.n_steps, task.dt)
        v, y, true, meas = 0.0, info["y_meas"], 0.0, 0.0
        for _ in range(task.n_steps):
            seen = {k: np.asarray([x]) for k, x in info.items()}
            obs, _, _, _, info = env.step(np.asarray(agent.act(obs[None], seen), np.float32)[0])
            v += task.dt / (0.005 + task.dt) * ((info["y_meas"] - y) / task.dt - v)
            y = info["y_meas"]
            true += info["cost"]
            meas += measured_cost({k: np.asarray([x]) for k, x in info.items()}, [v], ratings)[0]
        assert 0 < meas < true, name
