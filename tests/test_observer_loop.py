"""The Kalman filter, the observer loop on it, its accuracy check and the noise-aware oracle."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from scipy.signal import butter, sosfiltfilt

from agents import methods
from agents.analysis.oracle import oracle_feedforward
from agents.bench.estimator import estimator_accuracy
from agents.cli import main
from agents.controllers.configs import ObserverLoopConfig, ZNConfig
from agents.controllers.estimator import KalmanFilter, kalman_design
from agents.controllers.fuzzy_pd import PAPER_CHROMOSOME, fuzzy_loop
from agents.controllers.identify import IdentifiedPlant, identify_flow_schedule, identify_valve
from agents.controllers.observer_loop import LAG_REF, VALVE_LAG_REF, adapted_bandwidths
from agents.core.agent import rollout, trial_seeds
from agents.core.registry import Context
from agents.core.settings import SettingError
from agents.ilc.law import FixedFeedforward
from pneumatic_gym import TrialConfig
from pneumatic_gym import tasks as suite

SHORT = suite.get("default").config.replace(duration=2.0)  # the default task, one period
MODEL = IdentifiedPlant(2.0, 100.0, 30.0, 10.0, 1.0e4, 0.05, 0.0, 0)


def test_the_filter_recovers_velocity_and_a_held_force_of_a_simulated_mass() -> None:
    """A mass driven by a known force against an unknown constant drag, measured with 10 µm
    noise: the filter's velocity is far better than the raw difference, and d̂ finds the drag."""
    dt, n, drag = 1.0e-3, 3000, 25.0
    design = kalman_design(MODEL, dt, sigma_y=1e-5, sigma_f=1.0, q_d=30.0)
    rng = np.random.default_rng(0)
    t = np.arange(n) * dt
    force = 40.0 * np.sin(2 * np.pi * 1.5 * t) + drag + 0.5  # [N]
    x, v = np.zeros(n), np.zeros(n)
    for k in range(n - 1):  # the same rigid-body model, finely sub-stepped
        xk, vk = x[k], v[k]
        for _ in range(20):
            a = (force[k] - MODEL.viscous * vk - drag) / MODEL.mass
            xk, vk = xk + vk * dt / 20, vk + a * dt / 20
        x[k + 1], v[k + 1] = xk, vk
    y = x + 1e-5 * rng.standard_normal(n)
    kf = KalmanFilter(design)
    z = [kf.start(y[:1], force[:1])[0]]
    for k in range(1, n):
        z.append(kf.update(y[k : k + 1], force[k - 1 : k])[0])
    z = np.array(z)[500:]  # past the start-up transient
    v_err = np.sqrt(np.mean((z[:, 1] - v[500:]) ** 2))
    raw = np.sqrt(np.mean((np.diff(y) / dt - np.diff(x) / dt) ** 2))  # ≈ 14 mm/s
    assert v_err < 0.25 * raw  # measured: 2.2 against 14 mm/s
    assert np.mean(z[:, 2]) == pytest.approx(drag, abs=1.0)
    assert np.sqrt(np.mean((z[:, 0] - x[500:]) ** 2)) < 1e-5  # below the sensor's noise


def test_the_gain_is_the_riccati_steady_state() -> None:
    """Iterating the time-varying filter's covariance converges to the gain the design uses."""
    design = kalman_design(MODEL, 1e-3, sigma_y=1e-5, sigma_f=1.0, q_d=10.0)
    a, b = design.a, design.b
    q = np.outer(b, b) * 1.0
    q[2, 2] += 10.0**2 * 1e-3
    p = np.eye(3)
    for _ in range(20000):
        s = p[0, 0] + 1e-10
        k = p[:, 0] / s
        p = a @ (p - np.outer(k, p[0, :])) @ a.T + q
    np.testing.assert_allclose(k, design.gain, rtol=1e-4)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [({"q_d": 0.0}, "q_d"), ({"dt": -1.0}, "dt"), ({"sigma_y": -1.0}, "sigma_y")],
)
def test_bad_filter_arguments_name_the_argument(kwargs: dict, name: str) -> None:
    args = {"dt": 1e-3, "sigma_y": 1e-5, "sigma_f": 1.0, "q_d": 10.0} | kwargs
    dt = args.pop("dt")
    with pytest.raises(ValueError, match=name):
        kalman_design(MODEL, dt, **args)


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("observer_q_d", 0.0),
        ("observer_compensation", 1.5),
        ("observer_reversal_zeta", -0.1),
        ("observer_reversal_speed", 0.0),
    ],
)
def test_bad_observer_settings_name_the_field(field: str, value: float) -> None:
    with pytest.raises((ValueError, SettingError), match=field):
        ObserverLoopConfig(**{field: value})


def _replicas(loop_name: str, task: TrialConfig, r: int = 4) -> tuple[float, float, float]:
    """(RMS, non-repeatable RMS, command RMS above 50 Hz) of r noise replicas of a loop."""
    spec = methods.get_loop(loop_name)
    lp = spec.build(Context(task, 0), spec.config_cls())
    agent = FixedFeedforward(
        lp.feedback(r), np.zeros((r, task.n_steps)), actuator=lp.actuator(r), u_max=lp.u_max
    )
    hist = rollout(task, agent, 1, batch=r, seed=trial_seeds(1, 1, r, 7), keep="all")
    rec = hist.records[0]
    e = rec.y_ref[None, 1:] - rec.y_true[:, 1:]
    nonrep = np.sqrt(np.mean((e - e.mean(0)) ** 2) * r / (r - 1))
    sos = butter(4, 50.0, "high", fs=1.0 / task.dt, output="sos")
    hf = np.sqrt(np.mean(sosfiltfilt(sos, rec.u, axis=1) ** 2))
    return float(np.sqrt(np.mean(e**2))), float(nonrep), float(hf)


def test_the_observer_loop_cuts_the_force_loops_non_repeatable_error() -> None:
    """On the default task, noise replicas of each loop alone: the observer loop's
    trial-to-trial part (stick-slip at the reversals) is well below the force loop's, with a
    command a valve takes."""
    task = suite.get("default").config
    _, nonrep_force, _ = _replicas("force-pd", task)
    rms, nonrep, hf = _replicas("observer-pd", task)
    assert nonrep < 0.6 * nonrep_force
    assert hf < 0.05
    assert rms < 2e-3  # it tracks: the repeatable part is left to the learners


def test_the_estimator_check_reports_the_filters_errors_against_the_truth() -> None:
    res = estimator_accuracy("observer-pd", suite.get("default"), trials=1)
    raw_difference = np.sqrt(2) * 1e-5 / 1e-3  # the unfiltered difference's noise [m/s]
    assert res["velocity_rms_m_s"]["trial"] < 0.6 * raw_difference
    # a plain low-pass (no prediction) on the force: less error than the raw measurement
    plain = estimator_accuracy(
        "observer-pd",
        suite.get("default"),
        trials=1,
        settings={"force_predict": False, "force_tau_f": 1e-3},
    )
    assert plain["force_rms_n"]["trial"] < plain["force_raw_rms_n"]["trial"]
    assert plain["settings"] == {"force_predict": False, "force_tau_f": 1e-3}
    # the raw force error is the pressure sensors' noise through the areas (1 kPa, datasheet)
    c = SHORT.params.cylinder
    assert res["force_raw_rms_n"]["trial"] == pytest.approx(1e3 * np.hypot(c.A_a, c.A_b), rel=0.1)
    with pytest.raises(ValueError, match="observer loop"):
        estimator_accuracy("force-pd", suite.get("default"), trials=1)


def test_the_noise_aware_oracle_is_the_noise_free_one_on_a_noise_free_task() -> None:
    """With every draw the same (no noise), the pooled objective and its Gauss-Newton steps
    are the noise-free search's, so both searches take the same steps."""
    base = TrialConfig(duration=0.4)
    task = base.replace(
        sensor=dataclasses.replace(base.sensor, noise_std=0.0, pressure_noise_std=0.0)
    )
    zn = methods.zn_for(task, ZNConfig(), 0)
    loop = fuzzy_loop(zn, PAPER_CHROMOSOME, task.dt)
    plain = oracle_feedforward(task, loop, spacing=20, max_iter=3, tol=1e-6)
    pooled = oracle_feedforward(task, loop, spacing=20, max_iter=3, tol=1e-6, draws=2)
    assert pooled.draws == 2 and plain.draws == 0
    np.testing.assert_allclose(
        [h[1] for h in pooled.history], [h[1] for h in plain.history], rtol=1e-6
    )
    # every run twice, once per draw; the noise-free search also runs its base point alone
    # once per iteration (the pooled one reads it from the Jacobian's batch)
    iterations = 3
    assert pooled.env_steps == 2 * (plain.env_steps - iterations * task.n_steps)
    with pytest.raises(ValueError, match="draws"):
        oracle_feedforward(task, loop, draws=-1)


def test_the_noise_aware_oracle_lowers_the_pooled_error_under_noise() -> None:
    task = TrialConfig(duration=0.4)
    zn = methods.zn_for(task, ZNConfig(), 0)
    loop = fuzzy_loop(zn, PAPER_CHROMOSOME, task.dt)
    res = oracle_feedforward(task, loop, spacing=20, max_iter=3, tol=1e-6, draws=3)
    rms = [h[1] for h in res.history]
    assert len(rms) >= 2 and rms[-1] < 0.7 * rms[0]


def test_the_resampled_oracle_takes_new_draws_every_iteration() -> None:
    """Its first iteration is the fixed-draw search's (the same K draws); after it the draws
    differ, so the two searches part; without draws it is refused before any run."""
    task = TrialConfig(duration=0.4)
    zn = methods.zn_for(task, ZNConfig(), 0)
    loop = fuzzy_loop(zn, PAPER_CHROMOSOME, task.dt)
    fixed = oracle_feedforward(task, loop, spacing=20, max_iter=3, tol=1e-6, draws=2)
    fresh = oracle_feedforward(task, loop, spacing=20, max_iter=3, tol=1e-6, draws=2, resample=True)
    assert fresh.history[:2] == fixed.history[:2]
    assert [h[1] for h in fresh.history[2:]] != [h[1] for h in fixed.history[2:]]
    # its pooled RMS still falls: each step is judged on the draws its Jacobian was taken on
    assert fresh.history[-1][1] < 0.8 * fresh.history[0][1]
    with pytest.raises(ValueError, match="resample needs draws"):
        oracle_feedforward(task, loop, resample=True)


def test_the_oracle_command_runs_on_a_registered_loop_from_a_learners_profile(tmp_path) -> None:
    """``pneumatic-servo oracle --loop observer-pd --start …`` writes its result with the
    loop's tuning steps (counted by the rig) and the draws it used."""
    code = main(
        [
            "oracle",
            "--task",
            "default",
            "--loop",
            "observer-pd",
            "--start",
            "wilc-tf@observer-pd",
            "--start-trials",
            "1",
            "--iterations",
            "1",
            "--spacing",
            "500",
            "--delta",
            "0.5",
            "--trials",
            "1",
            "--draws",
            "2",
            "--out",
            str(tmp_path),
        ]
    )
    assert code == 0
    out = json.loads((tmp_path / "oracle_default_observer-pd_draws2.json").read_text())
    assert out["draws"] == 2 and out["loop_tuning_steps"] > 0
    assert out["search_env_steps"] > 0 and len(out["replayed_rms_m"]) == 1
    assert out["resample"] is False


def test_the_oracle_command_refuses_resample_without_draws(capsys) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["oracle", "--task", "default", "--resample"])
    assert exc.value.code == 2
    assert "--resample needs --draws" in capsys.readouterr().err


@pytest.mark.parametrize("name", ["default", "valve-lag-8ms"])
def test_the_valve_lag_is_identified_from_the_pulse_experiment(name: str) -> None:
    """The spool's time constant comes out of the valve experiment within 15 % (plus the
    sampling, which the fit lumps in), on the base valve and on a valve three times slower."""
    task = suite.get(name)
    _, _, lag, steps = identify_valve(task.tune_on)
    assert lag == pytest.approx(task.config.params.valve.tau, rel=0.15)
    assert steps > 0


def test_the_flow_schedule_finds_the_dead_volume_near_an_end_cap() -> None:
    """Held at two positions of a reference near the cap end, the two flow gains give the
    chambers' dead volume (10 cm³ in the plant, which the experiment cannot read)."""
    task = suite.get("stroke-cap-end")
    model, _ = methods.force_model_for(task.tune_on, ObserverLoopConfig(), 0)
    sched = identify_flow_schedule(task.tune_on, model)
    assert sched.dead_volume == pytest.approx(task.config.params.cylinder.dead_volume_a, rel=0.3)
    assert sched(sched.position) == pytest.approx(model.flow_gain)
    assert sched(0.1) < 0.5 * sched(0.01)  # mid-stroke, the larger volume: a smaller gain


def test_the_bandwidths_follow_the_valve_lag() -> None:
    fast = dataclasses.replace(MODEL, valve_lag=1.0e-3)
    slow = dataclasses.replace(MODEL, valve_lag=LAG_REF * 3 - 1e-3)
    assert adapted_bandwidths(fast, 1e-3, wn=60.0, wf=350.0, tau_f=1e-3) == (60.0, 350.0)
    wn, wf = adapted_bandwidths(slow, 1e-3, wn=60.0, wf=350.0, tau_f=1e-3)
    assert wn == pytest.approx(20.0) and wf == pytest.approx(350.0 / 3)
    assert adapted_bandwidths(MODEL, 1e-3, wn=60.0, wf=350.0, tau_f=1e-3) == (60.0, 350.0)


def test_the_phase_rule_keeps_the_inner_loops_phase_margin() -> None:
    """With the valve a first-order lag, the phase rule's crossover has the design's phase lag
    (so its margin); it scales less than the pure-delay rule on a slow valve, leaves a valve
    as fast as the design's alone, and refuses an unknown rule by name."""
    dt, wf = 1e-3, 350.0
    slow = dataclasses.replace(MODEL, valve_lag=7e-3)

    def phase(w: float, lag: float) -> float:
        return float(np.arctan(w * lag) + 1.5 * dt * w)

    wn_p, wf_p = adapted_bandwidths(slow, dt, wn=90.0, wf=wf, tau_f=1e-3, rule="phase")
    assert phase(wf_p, 7e-3) == pytest.approx(phase(wf, VALVE_LAG_REF), abs=1e-9)
    assert wn_p / 90.0 == pytest.approx(wf_p / wf)  # one factor on both
    wn_d, _ = adapted_bandwidths(slow, dt, wn=90.0, wf=wf, tau_f=1e-3, rule="delay")
    assert wn_d < wn_p < 90.0
    assert 0.5 < wf_p / wf < 0.6  # 7 ms: about 0.53 of the design (0.41 by the delay rule)
    fast = dataclasses.replace(MODEL, valve_lag=VALVE_LAG_REF)
    assert adapted_bandwidths(fast, dt, wn=90.0, wf=wf, tau_f=1e-3, rule="phase") == (90.0, wf)
    with pytest.raises(ValueError, match="rule"):
        adapted_bandwidths(slow, dt, wn=90.0, wf=wf, tau_f=1e-3, rule="margin")
    with pytest.raises(ValueError, match="valve_lag"):
        adapted_bandwidths(
            dataclasses.replace(MODEL, valve_lag=float("inf")), dt, wn=90.0, wf=wf, tau_f=0.0
        )
    # a very slow valve: the scale falls towards 0 and stays a solution
    _, wf_s = adapted_bandwidths(
        dataclasses.replace(MODEL, valve_lag=10.0), dt, wn=90.0, wf=wf, tau_f=0.0, rule="phase"
    )
    assert 0 < wf_s < 1.0 and phase(wf_s, 10.0) == pytest.approx(phase(wf, VALVE_LAG_REF))


def test_the_force_loop_adapts_to_a_slow_valve_by_default() -> None:
    """The force loop's defaults scale its bandwidths to the identified lag of a slow valve
    (by the phase rule); ``force_adapt`` off keeps the design. On the default task the dead
    zone keeps it too."""
    from agents.controllers.configs import ForceLoopConfig
    from agents.methods.loops import build_force_loop

    task = suite.get("valve-lag-8ms").tune_on
    cfg = ForceLoopConfig()
    plain = build_force_loop(task, ForceLoopConfig(force_adapt=False), 0)
    adapted = build_force_loop(task, cfg, 0)
    assert "bandwidths" not in plain.info
    model = adapted.tuned["model"]
    assert model.valve_lag > LAG_REF  # the slow valve is seen
    want = adapted_bandwidths(
        model, task.dt, wn=cfg.force_wn, wf=cfg.force_wf, tau_f=0.0, rule="phase"
    )
    assert adapted.info["bandwidths"] == {"wn": want[0], "wf": want[1]}
    assert 0.45 * cfg.force_wn < want[0] < 0.6 * cfg.force_wn
    assert adapted.info["loop"] == plain.info["loop"]  # the settings as given
    # the loop's own model (NOILC's on this loop) follows the bandwidths it runs at
    assert not np.allclose(adapted.response(200), plain.response(200))
    # seed 2's identified lag (2.75 ms) is longer than the reference: the dead zone keeps it
    on_default = build_force_loop(suite.get("default").tune_on, cfg, 2)
    lag = on_default.tuned["model"].valve_lag
    assert lag > VALVE_LAG_REF
    wn_rule, _ = adapted_bandwidths(
        on_default.tuned["model"], 1e-3, wn=cfg.force_wn, wf=cfg.force_wf, tau_f=0.0, rule="phase"
    )
    assert cfg.force_adapt_below * cfg.force_wn < wn_rule < cfg.force_wn
    assert on_default.info["bandwidths"] == {"wn": cfg.force_wn, "wf": cfg.force_wf}


def test_the_force_loops_dead_zone_leaves_a_near_design_valve_as_designed() -> None:
    """``force_adapt_below`` scales only a lag whose scale falls below it: the slow valve
    (scale under 0.6) still adapts at 0.7, and a threshold under its scale keeps the design."""
    from agents.controllers.configs import ForceLoopConfig
    from agents.methods.loops import build_force_loop

    task = suite.get("valve-lag-8ms").tune_on
    always = build_force_loop(task, ForceLoopConfig(force_adapt_below=1.0), 0)
    zone = build_force_loop(task, ForceLoopConfig(force_adapt_below=0.7), 0)
    assert zone.info["bandwidths"] == always.info["bandwidths"]  # scale < 0.6 < 0.7
    scale = always.info["bandwidths"]["wn"] / ForceLoopConfig().force_wn
    kept = build_force_loop(task, ForceLoopConfig(force_adapt_below=0.9 * scale), 0)
    assert kept.info["bandwidths"] == {"wn": 90.0, "wf": 350.0}  # inside the zone: the design
    with pytest.raises(ValueError, match="force_adapt_below"):
        ForceLoopConfig(force_adapt_below=0.0)


def test_the_force_loops_command_target_scales_down_a_chattering_loop_and_counts_its_trial() -> (
    None
):
    """With ``force_hf_target`` the loop pays one trial of itself on the rig (counted), and
    scales both bandwidths by √(target / measured) only when its command is above the target;
    off (the default) it runs no trial."""
    from agents.controllers.configs import ForceLoopConfig
    from agents.core.rig import Rig
    from agents.methods.loops import build_force_loop

    task = suite.get("payload-6kg")
    plain_rig, rig = Rig(task.tune_on), Rig(task.tune_on)
    plain = build_force_loop(plain_rig, ForceLoopConfig(), 0)
    cfg = ForceLoopConfig(force_hf_target=0.045)
    tuned = build_force_loop(rig, cfg, 0)
    assert "loop_alone_hf" not in plain.info
    hf = tuned.info["loop_alone_hf"]
    assert hf > cfg.force_hf_target  # the heavy payload's loop chatters at the design
    s = np.sqrt(cfg.force_hf_target / hf)
    assert tuned.info["bandwidths"] == pytest.approx({"wn": 90.0 * s, "wf": 350.0 * s})
    assert tuned.info["bandwidths_measured"] == {"wn": 90.0, "wf": 350.0}
    assert rig.env_steps == plain_rig.env_steps + task.tune_on.n_steps  # one trial, counted
    loose = build_force_loop(Rig(task.tune_on), ForceLoopConfig(force_hf_target=0.9), 0)
    assert loose.info["bandwidths"] == {"wn": 90.0, "wf": 350.0}
    with pytest.raises(ValueError, match="force_hf_target"):
        ForceLoopConfig(force_hf_target=-0.1)


def test_the_observer_loop_takes_the_phase_rule_as_an_option() -> None:
    """``observer_adapt_rule`` picks :func:`adapted_bandwidths`'s rule for the observer loop:
    the default is the pure-delay rule as before; ``"phase"`` scales a slow valve less, by the
    phase rule's own figure; an unknown rule is refused by its field's name."""
    from agents.controllers.configs import ObserverLoopConfig
    from agents.methods.loops import build_observer_loop

    task = suite.get("valve-lag-8ms").tune_on
    cfg = ObserverLoopConfig()
    assert cfg.observer_adapt_rule == "delay"
    delay = build_observer_loop(task, cfg, 0)
    phase = build_observer_loop(task, ObserverLoopConfig(observer_adapt_rule="phase"), 0)
    model = phase.tuned["model"]
    kw = dict(wn=cfg.observer_wn, wf=cfg.force_wf, tau_f=cfg.force_tau_f)
    want_d = adapted_bandwidths(model, task.dt, **kw, rule="delay")
    want_p = adapted_bandwidths(model, task.dt, **kw, rule="phase")
    assert delay.info["bandwidths"] == {"wn": want_d[0], "wf": want_d[1]}
    assert phase.info["bandwidths"] == {"wn": want_p[0], "wf": want_p[1]}
    assert want_d[0] < want_p[0] < cfg.observer_wn
    with pytest.raises(ValueError, match="observer_adapt_rule"):
        ObserverLoopConfig(observer_adapt_rule="margin")


def test_the_reversal_damping_adds_damping_only_where_the_reference_is_slow() -> None:
    """``observer_reversal_zeta`` Δζ: the outer law's damping gain is 2 m̂ ω_n (ζ + Δζ
    exp(−(ẏ_d / v_r)²)), so it is ζ's at full speed and ζ + Δζ at a reversal; Δζ = 0 is the
    constant-ζ law to the bit; the same state and error give a larger force at a reversal
    sample than at a fast one only through that gain."""
    from agents.controllers.observer_loop import ObserverPD, observer_design

    design = observer_design(SHORT, MODEL, 10.0)
    kw = dict(wn=60.0, zeta=1.2, compensation=0.0, friction_eps=5e-3)
    plain = ObserverPD(SHORT, MODEL, design, **kw)
    bumped = ObserverPD(SHORT, MODEL, design, **kw, reversal_zeta=0.8, reversal_speed=0.02)
    vd = np.gradient(SHORT.reference_array, SHORT.dt)
    k_fast, k_rev = int(np.argmax(np.abs(vd))), int(np.argmin(np.abs(vd[100:-100]))) + 100
    base = 2.0 * 1.2 * 60.0 * MODEL.mass
    assert np.all(plain.kd == base)  # Δζ = 0: the constant gain, bit for bit
    assert bumped.kd[k_fast] == pytest.approx(base, rel=1e-6)
    assert bumped.kd[k_rev] == pytest.approx(2.0 * 2.0 * 60.0 * MODEL.mass, rel=1e-3)
    assert np.all(bumped.kd >= plain.kd)
    with pytest.raises(ValueError, match="reversal_zeta"):
        ObserverPD(SHORT, MODEL, design, **kw, reversal_zeta=np.nan)
    with pytest.raises(ValueError, match="reversal_speed"):
        ObserverPD(SHORT, MODEL, design, **kw, reversal_speed=-1.0)
    cfg = ObserverLoopConfig(observer_reversal_zeta=0.8)
    assert cfg.loop_kwargs()["reversal_zeta"] == 0.8
    assert ObserverLoopConfig().loop_kwargs()["reversal_zeta"] == 0.0


def test_the_reversal_damping_window_keeps_a_slow_reference_at_its_base_damping() -> None:
    """``observer_reversal_window`` T_w gates the bump to the reference's reversals: on a 3 mm
    sine (never faster than 10 mm/s, so the speed bump alone is on all trial) the gated gain
    is back at ζ's half a second from its reversal and at ζ + Δζ at one; on the default task
    the gate leaves the bump at a reversal as it was; a negative window is refused."""
    from agents.controllers.observer_loop import ObserverPD, observer_design
    from agents.core.diagnosis import reversal_times

    slow = suite.get("amp-3mm").config
    design = observer_design(slow, MODEL, 10.0)
    kw = dict(wn=60.0, zeta=1.2, compensation=0.0, friction_eps=5e-3, reversal_zeta=0.8)
    speed = ObserverPD(slow, MODEL, design, **kw)
    gated = ObserverPD(slow, MODEL, design, **kw, reversal_window=0.08)
    base = 2.0 * 1.2 * 60.0 * MODEL.mass
    t_r = reversal_times(slow.reference_array, slow.dt)
    assert t_r.size >= 1
    k_rev = round(float(t_r[0]) / slow.dt)
    k_mid = k_rev - round(0.5 / slow.dt)  # half a second from the reversal
    assert speed.kd[k_mid] > base * 1.2  # the speed bump alone: on between the reversals
    assert gated.kd[k_mid] == pytest.approx(base, rel=1e-6)
    assert gated.kd[k_rev] == pytest.approx(speed.kd[k_rev], rel=1e-3)
    assert np.all(gated.kd <= speed.kd + 1e-9)
    design0 = observer_design(SHORT, MODEL, 10.0)
    plain = ObserverPD(SHORT, MODEL, design0, **kw)
    win = ObserverPD(SHORT, MODEL, design0, **kw, reversal_window=0.08)
    k0 = round(float(reversal_times(SHORT.reference_array, SHORT.dt)[0]) / SHORT.dt)
    assert win.kd[k0] == pytest.approx(plain.kd[k0], rel=1e-3)
    with pytest.raises(ValueError, match="reversal_window"):
        ObserverPD(SHORT, MODEL, design0, **kw, reversal_window=-0.01)
    with pytest.raises((ValueError, SettingError), match="observer_reversal_window"):
        ObserverLoopConfig(observer_reversal_window=-1.0)


def test_the_scheduled_filter_follows_its_intensity_and_is_the_steady_one_at_a_constant() -> None:
    """The time-varying filter: a constant schedule at the design's q_d keeps the steady-state
    gain at every update; a step to a larger q_d settles, within 0.1 s, on that intensity's
    steady-state gain (a faster filter: a larger position gain); bad schedules are refused."""
    from agents.controllers.estimator import scheduled_gains

    design = kalman_design(MODEL, 1e-3, sigma_y=1e-5, sigma_f=1.0, q_d=10.0)
    same = scheduled_gains(design, np.full(500, 10.0))
    np.testing.assert_allclose(same, np.broadcast_to(design.gain, same.shape), rtol=1e-6)
    fast = kalman_design(MODEL, 1e-3, sigma_y=1e-5, sigma_f=1.0, q_d=100.0)
    step = scheduled_gains(design, np.r_[np.full(100, 10.0), np.full(200, 100.0)])
    # q_d[k] is the walk from update k to k + 1, and the walk reaches the position's gain
    # through v over one more step: gains 0…101 are the design's, 102 is the first faster one
    np.testing.assert_allclose(step[:102], np.broadcast_to(design.gain, (102, 3)), rtol=1e-6)
    assert abs(step[102, 2]) > abs(design.gain[2]) * 1.1
    np.testing.assert_allclose(step[-1], fast.gain, rtol=1e-6)
    assert fast.gain[0] > design.gain[0]
    for bad in (np.array([10.0, 0.0]), np.array([np.nan]), np.ones((2, 2))):
        with pytest.raises(ValueError, match="q_d"):
            scheduled_gains(design, bad)


def test_the_reversal_intensity_runs_the_filter_faster_at_the_reversals_only() -> None:
    """``observer_reversal_q_d``: the loop's filter takes the larger intensity's gain at a
    reversal of the reference and keeps the base one far from every reversal; 0 (the default)
    leaves the steady-state filter, so it changes no bit; a bad window is refused."""
    from agents.controllers.observer_loop import observer_loop
    from agents.core.diagnosis import reversal_times

    kw = dict(ObserverLoopConfig().loop_kwargs(), adapt=False, schedule=None)
    outer, _ = observer_loop(SHORT, MODEL, **kw)
    assert outer(1).filter.gains is None
    outer, _ = observer_loop(SHORT, MODEL, **{**kw, "reversal_q_d": 100.0})
    gains = outer(1).filter.gains
    assert gains.shape == (SHORT.reference_array.size - 1, 3)
    k_rev = round(float(reversal_times(SHORT.reference_array, SHORT.dt)[0]) / SHORT.dt)
    base = gains[0]  # far from every reversal: the base intensity's steady-state gain
    assert gains[k_rev - 1, 0] > 1.3 * base[0]
    far = k_rev - 400  # 0.4 s from the reversal
    assert gains[far - 1, 0] == pytest.approx(gains[0, 0], rel=1e-3)
    with pytest.raises(ValueError, match="reversal_q_window"):
        observer_loop(SHORT, MODEL, **{**kw, "reversal_q_d": 100.0, "reversal_q_window": 0.0})
    with pytest.raises((ValueError, SettingError), match="observer_reversal_q_d"):
        ObserverLoopConfig(observer_reversal_q_d=-1.0)


def test_the_demand_filter_low_passes_the_laws_force_and_is_off_by_default() -> None:
    """``observer_demand_tau``: with τ_d > 0 the law's force is its first-order low-pass,
    started at the first sample's force (no step from zero); 0 (the default) returns the law's
    force as it was, bit for bit; a negative τ_d is refused."""
    from agents.controllers.observer_loop import ObserverPD, observer_design

    design = observer_design(SHORT, MODEL, 10.0)
    kw = dict(wn=60.0, zeta=1.2, compensation=0.0, friction_eps=5e-3)
    rng = np.random.default_rng(3)
    steps = [
        (
            rng.normal(0, 1e-4, 2),
            {
                "y_meas": rng.normal(0, 1e-5, 2),
                "p_a_meas": 3e5 + rng.normal(0, 1e3, 2),
                "p_b_meas": 3e5 + rng.normal(0, 1e3, 2),
            },
        )
        for _ in range(50)
    ]

    def forces(law: ObserverPD) -> np.ndarray:
        law.reset(2)
        return np.array([law(e, info) for e, info in steps])

    plain = forces(ObserverPD(SHORT, MODEL, design, **kw))
    again = forces(ObserverPD(SHORT, MODEL, design, **kw, demand_tau=0.0))
    np.testing.assert_array_equal(plain, again)
    a = float(np.exp(-SHORT.dt / 0.003))
    want = np.empty_like(plain)
    want[0] = plain[0]
    for k in range(1, len(plain)):
        want[k] = a * want[k - 1] + (1.0 - a) * plain[k]
    got = forces(ObserverPD(SHORT, MODEL, design, **kw, demand_tau=0.003))
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-9)
    assert np.std(np.diff(got, axis=0)) < 0.5 * np.std(np.diff(plain, axis=0))
    with pytest.raises(ValueError, match="demand_tau"):
        ObserverPD(SHORT, MODEL, design, **kw, demand_tau=-1e-3)
    assert ObserverLoopConfig().loop_kwargs()["demand_tau"] == 0.0


def test_the_oracle_takes_wilc_gas_settings_for_its_ga_loop_and_refuses_an_old_file(
    tmp_path, capsys
) -> None:
    """``--loop ga``'s loop is wilc-ga's (its ZN scan and GA): its settings are the loop's; a
    result file from before results stored their settings is refused, not overwritten."""
    import argparse

    from agents.cli.common import setting_groups
    from agents.cli.oracle import oracle_configs
    from agents.core.settings import add_options

    p = argparse.ArgumentParser()
    add_options(p, setting_groups(skip=("oracle",)))
    loop_cfg, start_cfg = oracle_configs(p.parse_args(["--zn-gains", "12"]), "ga", None)
    assert loop_cfg.zn_gains == 12 and start_cfg is None
    loop_cfg, start_cfg = oracle_configs(p.parse_args([]), "ga", "wilc-ga")
    assert start_cfg == loop_cfg == methods.get("wilc-ga").config()
    old = tmp_path / "oracle_default_paper.json"
    old.write_text(json.dumps({"task": "default", "loop": "paper", "replayed_mean_rms_m": 1e-4}))
    with pytest.raises(SystemExit) as exc:
        main(["oracle", "--task", "default", "--loop", "paper", "--out", str(tmp_path)])
    assert exc.value.code == 2
    assert "does not store its settings" in capsys.readouterr().err
    assert json.loads(old.read_text())["replayed_mean_rms_m"] == 1e-4


def test_the_faster_filter_is_used_only_where_the_valve_and_the_command_allow_it() -> None:
    """``observer_fast_q_d``: at the design's bandwidths one loop-alone trial with the faster
    filter is run on the rig (counted) and decides by its command above 50 Hz against
    ``observer_hf_target``; on a slow valve (the bandwidths scaled down) no trial is run and
    the base filter stays; 0 (the default) runs nothing."""
    spec = methods.get_loop("observer-pd")

    def build(task: str, **kw):
        ctx = Context(suite.get(task).tune_on, 0)
        loop = spec.build(ctx, spec.config_cls(observer_zeta=1.2, **kw))
        return loop, ctx.rig.env_steps

    plain, steps = build("default")
    assert "fast_filter" not in plain.info and plain.info["loop"]["q_d"] == 10.0
    wide, wide_steps = build("default", observer_fast_q_d=30.0, observer_hf_target=1.0)
    hf = wide.info["fast_filter"]["loop_alone_hf"]
    assert 0 < hf < 1.0 and wide.info["loop"]["q_d"] == 30.0
    assert wide_steps == steps + suite.get("default").tune_on.n_steps  # the trial, counted
    tight, _ = build("default", observer_fast_q_d=30.0, observer_hf_target=0.5 * hf)
    assert tight.info["loop"]["q_d"] == 10.0
    assert tight.info["fast_filter"]["loop_alone_hf"] == pytest.approx(hf)
    slow, slow_steps = build("valve-lag-8ms", observer_fast_q_d=30.0, observer_hf_target=1.0)
    assert slow.info["fast_filter"] == {"loop_alone_hf": None, "q_d": 10.0}
    assert slow_steps == build("valve-lag-8ms")[1]
    with pytest.raises((ValueError, SettingError), match="observer_hf_target"):
        ObserverLoopConfig(observer_hf_target=0.0)


def test_the_oracle_command_takes_the_loops_settings_and_keeps_other_runs(tmp_path, capsys) -> None:
    """``--observer-zeta 1.2`` reaches the oracle's loop and its start row alike and is stored;
    a second run with other settings into the same folder is refused before any work, so the
    first result is kept; a start whose loop settings differ from the loop's is refused."""
    base = ["oracle", "--task", "default", "--loop", "observer-pd", "--start", "q-ilc@observer-pd"]
    small = ["--start-trials", "1", "--iterations", "1", "--spacing", "500", "--trials", "1"]
    small += ["--delta", "0.5", "--out", str(tmp_path)]
    assert main([*base, *small, "--observer-zeta", "1.2"]) == 0
    path = tmp_path / "oracle_default_observer-pd.json"
    out = json.loads(path.read_text())
    assert out["loop_config"]["observer_zeta"] == 1.2
    assert out["start_config"]["observer_zeta"] == 1.2
    before = path.read_text()
    with pytest.raises(SystemExit) as exc:
        main([*base, *small])  # the defaults: ζ 0.8
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "--out" in err and "other settings (loop_config, start_config)" in err
    assert path.read_text() == before
    with pytest.raises(SystemExit) as exc:
        main([*base, *small, "--q-ilc@observer-pd.observer-zeta", "1.0"])
    assert exc.value.code == 2
    assert "other settings than the oracle's loop (observer-zeta)" in capsys.readouterr().err
