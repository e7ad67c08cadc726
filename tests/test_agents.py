"""The trial runner, PID/ZN tuning and the classical ILC baselines."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import pneumatic_gym  # noqa: F401
from agents.controllers.pid import PID, PIDAgent, _oscillation, grid_search_pid, ziegler_nichols
from agents.core.agent import rollout, run_trials, trial_seeds
from agents.ilc.law import PILCAgent, QILCAgent, ilc_agent, lead_shift, tune_ilc
from pneumatic_gym import PneumaticServoVectorEnv, SensorParams, TrialConfig

SHORT = TrialConfig(duration=0.5)


def test_run_trials_single_env_records_and_rms() -> None:
    env = gym.make("PneumaticServo-v0", config=SHORT)
    hist = run_trials(env, PIDAgent(20.0, 0.0, 0.5), 3, seed=1)
    assert hist.rms_true.shape == (3, 1) and hist.env_steps == 3 * 500
    assert len(hist.records) == 3
    rec = hist.records[-1]
    assert rec.y_true.shape == (1, 501) and rec.u.shape == (1, 500)
    assert rec.efforts["u_f"].shape == (1, 500)
    e = rec.y_ref[1:] - rec.y_true[0, 1:]
    assert hist.rms_true[-1, 0] == pytest.approx(np.sqrt(np.mean(e**2)), rel=1e-12)
    np.testing.assert_allclose(rec.u, np.clip(rec.efforts["u_f"], -1, 1), atol=1e-6)
    assert len(run_trials(env, PIDAgent(20.0), 2, keep="last").records) == 1
    assert run_trials(env, PIDAgent(20.0), 2, keep="none").records == []


def test_batch_invariance_vector_vs_single() -> None:
    """Plant i of a vector run equals a single-env run with the same seeds, bitwise."""
    seeds = trial_seeds(5, 2, 3)
    venv = PneumaticServoVectorEnv(3, config=SHORT)
    gains = np.array([10.0, 20.0, 40.0])
    hv = run_trials(venv, PIDAgent(gains, 0.0, 0.5), 2, seed=seeds)
    env = gym.make("PneumaticServo-v0", config=SHORT)
    for i in range(3):
        hs = run_trials(env, PIDAgent(gains[i], 0.0, 0.5), 2, seed=seeds[:, i : i + 1])
        np.testing.assert_array_equal(hs.rms_true[:, 0], hv.rms_true[:, i])


def test_trial_seeds_do_not_depend_on_batch_size() -> None:
    a = trial_seeds(3, 4, 2)
    b = trial_seeds(3, 4, 7)
    np.testing.assert_array_equal(a, b[:, :2])
    assert len(np.unique(b)) == b.size
    assert not np.array_equal(trial_seeds(3, 2, 2, 1), trial_seeds(3, 2, 2, 2))


def test_run_trials_bad_input() -> None:
    env = gym.make("PneumaticServo-v0", config=SHORT)
    with pytest.raises(ValueError, match="n_trials"):
        run_trials(env, PIDAgent(1.0), 0)
    with pytest.raises(ValueError, match="seed array"):
        run_trials(env, PIDAgent(1.0), 2, seed=np.zeros((3, 1), dtype=int))
    with pytest.raises(ValueError, match="keep"):
        run_trials(env, PIDAgent(1.0), 1, keep="some")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="PneumaticServo"):
        run_trials(gym.make("Pendulum-v1"), PIDAgent(1.0), 1)


def test_pid_anti_windup_and_derivative_filter() -> None:
    pid = PID(kp=1.0, ki=100.0, kd=0.0, dt=1e-3)
    pid.reset(1)
    for _ in range(1000):  # a large error saturates the output
        u = pid(np.array([2.0]))
    assert u[0] == 1.0
    assert pid._integral[0] < 0.01  # the integrator did not wind up while saturated
    pid = PID(kp=0.0, kd=1.0, dt=1e-3, derivative_tau=5e-3)
    pid.reset(1)
    out = [pid(np.array([e]))[0] for e in (0.0, 1e-3, 1e-3, 1e-3)]
    assert out[1] == pytest.approx((1e-3 / 1e-3) * (1e-3 / 6e-3))  # filtered, not a raw jump
    with pytest.raises(ValueError, match=r"PID\.kp"):
        PID(kp=float("nan"))


def test_oscillation_detector_on_synthetic_signals() -> None:
    t = np.arange(2000) * 1e-3
    rng = np.random.default_rng(0)
    steady = 1e-3 * np.sin(2 * np.pi * 9 * t)
    decaying = steady * np.exp(-3 * t)
    noise = 1e-5 * rng.standard_normal(t.size)
    sus, per = _oscillation(np.stack([steady, decaying, noise]), 1e-3, a_min=5e-5)
    assert sus.tolist() == [True, False, False]
    assert per[0] == pytest.approx(1 / 9, rel=0.02)


def test_ziegler_nichols_finds_the_ultimate_point() -> None:
    zn = ziegler_nichols()
    # the phase-crossover oscillation of the default plant: ≈ 0.104 s at high gain
    assert 60.0 < zn.K_u < 110.0
    assert 0.09 < zn.T_u < 0.13
    assert zn.kp == pytest.approx(0.6 * zn.K_u)
    assert zn.ki == pytest.approx(1.2 * zn.K_u / zn.T_u)
    assert zn.kd == pytest.approx(0.075 * zn.K_u * zn.T_u)
    assert zn.env_steps == 36 * 3000
    ks = [s["K"] for s in zn.scan if s["sustained"]]
    assert min(ks) < zn.K_u  # the friction limit cycle below K_u was seen and rejected
    with pytest.raises(RuntimeError, match="no sustained oscillation"):
        ziegler_nichols(k_range=(1.0, 10.0), n_gains=4)
    with pytest.raises(ValueError, match="k_range"):
        ziegler_nichols(k_range=(10.0, 1.0))


def test_grid_pid_picks_the_best_point() -> None:
    res = grid_search_pid(SHORT, kp=(5.0, 20.0), ki=(0.0, 500.0), kd=(0.5,))
    assert len(res.table) == 4 and res.env_steps == 4 * 500
    # the table is what the sensor reported for these gains: re-run them with the truth
    grid = np.array([(r["kp"], r["ki"], r["kd"]) for r in res.table])
    again = rollout(SHORT, PIDAgent(grid[:, 0], grid[:, 1], grid[:, 2]), 1, batch=4, seed=0)
    np.testing.assert_array_equal([r["rms_meas"] for r in res.table], again.rms_meas[0])
    best = int(np.argmin(again.rms_meas[0]))
    assert (res.kp, res.ki, res.kd) == tuple(grid[best]) and res.rms == again.rms_meas[0, best]
    with pytest.raises(ValueError, match="kp, ki, kd"):
        grid_search_pid(SHORT, kp=(-1.0,))


def test_lead_shift() -> None:
    e = np.arange(6.0)[None]
    np.testing.assert_array_equal(lead_shift(e, 0, 5), [[0, 1, 2, 3, 4]])
    np.testing.assert_array_equal(lead_shift(e, 2, 5), [[2, 3, 4, 5, 5]])


def test_q_ilc_learns_the_repeatable_error() -> None:
    """With a PD loop and a Q-filter, the repeated trials cut the RMS several-fold."""
    env = gym.make("PneumaticServo-v0", sensor=SensorParams(noise_std=10e-6))
    agent = QILCAgent(PID(20.0, 0.0, 0.5), gamma=20.0, cutoff=5.0)
    hist = run_trials(env, agent, 6)
    r = hist.rms_true[:, 0]
    assert r[-1] < 0.3 * r[0]
    assert np.all(hist.records[0].efforts["u_l"] == 0.0)
    assert np.any(hist.records[1].efforts["u_l"] != 0.0)


def test_p_ilc_without_filter_is_worse_than_q_ilc() -> None:
    venv = PneumaticServoVectorEnv(2)
    hp = run_trials(venv, PILCAgent(PID(20.0, 0.0, 0.5), gamma=20.0), 6, keep="none")
    hq = run_trials(venv, QILCAgent(PID(20.0, 0.0, 0.5), gamma=20.0, cutoff=5.0), 6, keep="none")
    assert hq.rms_true[-1].mean() < hp.rms_true[-1].mean()


def test_first_trial_controller_runs_only_once() -> None:
    env = gym.make("PneumaticServo-v0", config=SHORT)
    first = PID(0.0)  # a "controller" that does nothing: trial 1 drifts
    agent = QILCAgent(PID(20.0, 0.0, 0.5), gamma=10.0, cutoff=5.0, first_trial=first)
    hist = run_trials(env, agent, 2)
    assert np.all(hist.records[0].efforts["u_f"] == 0.0)
    assert np.any(hist.records[1].efforts["u_f"] != 0.0)


def test_ilc_bad_hyperparameters() -> None:
    with pytest.raises(ValueError, match="gamma"):
        PILCAgent(PID(1.0), gamma=-1.0)
    with pytest.raises(ValueError, match="cutoff"):
        QILCAgent(PID(1.0), gamma=1.0, cutoff=600.0)
    with pytest.raises(ValueError, match="lead"):
        PILCAgent(PID(1.0), gamma=1.0, lead=-1)


def test_tune_ilc_grid_and_budget() -> None:
    res = tune_ilc(
        "q",
        lambda b: PID(np.full(b, 20.0), 0.0, 0.5),
        SHORT,
        gammas=(5.0, 20.0),
        cutoffs=(2.0, 5.0),
        leads=(1,),
        trials=3,
    )
    assert len(res["table"]) == 4 and res["env_steps"] == 4 * 3 * 500
    # the best point's measured curve is what its agent measures when run alone again
    b = res["best"]
    alone = ilc_agent("q", PID(20.0, 0.0, 0.5), gamma=b["gamma"], cutoff=b["cutoff"],
                      lead=int(b["lead"]), dt=SHORT.dt, order=2)  # fmt: skip
    assert len(res["curve"]) == 3 and res["curve"][-1] == b["rms_meas_final"]
    assert b["rms_meas_final"] == min(r["rms_meas_final"] for r in res["table"])
    solo = rollout(SHORT, alone, 3, seed=0)
    assert solo.rms_meas[-1, 0] < solo.rms_meas[0, 0]  # it learns, measured as the tuner saw it
    p = tune_ilc("p", lambda b: PID(20.0, 0.0, 0.5), SHORT, gammas=(5.0,), leads=(1, 2), trials=2)
    assert len(p["table"]) == 2
    with pytest.raises(ValueError, match="kind"):
        tune_ilc("x", lambda b: PID(1.0), SHORT)


def test_tune_ilc_can_rank_on_the_mean_of_its_last_trials() -> None:
    """``select`` = k ranks the points on the mean measured RMS of the last k trials (the same
    runs: the same env steps and curves), and is refused outside [1, trials] by name, in the
    tuner and in the configuration."""
    from agents.ilc.configs import QILCConfig

    kw = dict(gammas=(5.0, 20.0, 80.0), cutoffs=(2.0, 5.0), leads=(1,), trials=3)
    one = tune_ilc("q", lambda b: PID(np.full(b, 20.0), 0.0, 0.5), SHORT, **kw)
    three = tune_ilc("q", lambda b: PID(np.full(b, 20.0), 0.0, 0.5), SHORT, **kw, select=3)
    assert three["env_steps"] == one["env_steps"]
    finals = [r["rms_meas_final"] for r in three["table"]]
    assert finals == [r["rms_meas_final"] for r in one["table"]]  # the same trials
    means = [r["rms_meas_selected"] for r in three["table"]]
    assert three["best"]["rms_meas_selected"] == min(means)
    assert np.mean(three["curve"]) == pytest.approx(three["best"]["rms_meas_selected"])
    assert "rms_meas_selected" not in one["best"]
    with pytest.raises(ValueError, match="select"):
        tune_ilc("q", lambda b: PID(1.0), SHORT, trials=2, select=3)
    with pytest.raises(ValueError, match="ilc_select_trials"):
        QILCConfig(tune_trials=4, ilc_select_trials=5)
    assert QILCConfig().ilc_select_trials == 1
