"""The identified model, the force loop and ILC through an actuator (the inner loop)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from conftest import PoisonedConfig

from agents import methods
from agents.controllers.configs import ForceLoopConfig
from agents.controllers.identify import identify, pressure_force
from agents.controllers.pid import PID
from agents.core.agent import run_trials
from agents.core.rig import TruthAccessError
from agents.ilc.law import FixedFeedforward, QILCAgent
from agents.methods.loops import build_force_loop
from pneumatic_gym import PneumaticServoVectorEnv
from pneumatic_gym import tasks as suite

SHORT = suite.get("default").config.replace(duration=2.0)  # the default task, one period


def _zn_loop(task):
    zn = methods.zn_for(task, ForceLoopConfig(), 0)
    return lambda b: PID(zn.kp, zn.ki, zn.kd, dt=task.dt)


@pytest.mark.parametrize("name", ["default", "friction-high"])
def test_identification_recovers_the_plant_from_env_runs(name: str) -> None:
    """Mass, friction, offset and dead band come out of the experiments close to the plant's,
    which the identification cannot read: it runs on a configuration whose plant raises when
    anything but the simulator (or the datasheet) reads it."""
    task = suite.get(name).config
    fields = {f.name: getattr(task, f.name) for f in dataclasses.fields(task) if f.init}
    poisoned = PoisonedConfig(**fields)
    with pytest.raises(TruthAccessError):
        _ = poisoned.params  # the trap is set
    model = identify(poisoned, _zn_loop(poisoned))
    p = task.params
    assert model.mass == pytest.approx(p.cylinder.mass, rel=0.15)
    assert model.coulomb == pytest.approx(p.friction.coulomb, rel=0.1)
    assert model.viscous == pytest.approx(p.friction.viscous, rel=0.2)
    offset = p.gas.P_atm * (p.cylinder.A_a - p.cylinder.A_b)
    assert model.offset == pytest.approx(offset, abs=1.0)
    assert model.dead_band == pytest.approx(p.valve.overlap / p.valve.k_v, abs=0.015)
    assert model.flow_gain > 0 and model.env_steps > 0


def test_pressure_force_uses_the_datasheet_areas() -> None:
    task = SHORT
    c = task.params.cylinder
    assert pressure_force(task, 2e5, 1e5) == pytest.approx(c.A_a * 2e5 - c.A_b * 1e5)


def test_the_actuator_makes_the_command_and_the_profile_lives_in_newtons() -> None:
    """With an actuator, the agent's command is the actuator's output (within [-1, 1]) and the
    learned profile is in the actuator's units, clipped to its u_max."""
    built = methods.get("force-pd").build(SHORT)
    agent = built.agent
    assert built.info["model_based"] and built.tuning_steps > 0
    assert agent.u_max > 100.0  # newtons: the cylinder's force range
    venv = PneumaticServoVectorEnv(1, config=SHORT)
    hist = run_trials(venv, agent, 1, seed=0, keep="all")
    rec = hist.records[0]
    assert np.all(np.abs(rec.u) <= 1.0)
    # the feedback effort is a force, of the size of the friction and inertia forces
    assert 1.0 < np.sqrt(np.mean(rec.efforts["u_f"] ** 2)) < 200.0
    loop = build_force_loop(SHORT, ForceLoopConfig(), 0)
    outer, inner, f_max = loop.feedback, loop.actuator, loop.u_max
    q = QILCAgent(outer(1), gamma=1e9, cutoff=20.0, lead=5, actuator=inner(1), u_max=f_max)
    run_trials(PneumaticServoVectorEnv(1, config=SHORT), q, 1, seed=0, keep="none")
    assert np.max(np.abs(q.u_l)) <= f_max + 1e-9


def test_the_force_loop_tracks_better_than_the_zn_pid_with_a_valve_friendly_command() -> None:
    zn = methods.get("zn-pid").build(SHORT)
    fl = methods.get("force-pd").build(SHORT)
    out = {}
    for name, b in (("zn", zn), ("force", fl)):
        hist = run_trials(PneumaticServoVectorEnv(1, config=SHORT), b.agent, 1, seed=3)
        out[name] = hist
    assert out["force"].rms_true[0, 0] < 0.5 * out["zn"].rms_true[0, 0]
    from scipy.signal import butter, sosfiltfilt

    u = out["force"].records[0].u[0]
    high = sosfiltfilt(butter(4, 50.0, "high", fs=1.0 / SHORT.dt, output="sos"), u)
    assert np.sqrt(np.mean(high**2)) < 0.05


def test_q_ilc_on_the_force_loop_learns() -> None:
    row = methods.get("q-ilc-force")
    cfg = row.config(ilc_gammas=(4000.0,), ilc_cutoffs=(20.0,), ilc_leads=(10,))
    built = row.build(SHORT, cfg)
    hist = run_trials(PneumaticServoVectorEnv(1, config=SHORT), built.agent, 6, seed=5)
    assert hist.rms_true[-1, 0] < 0.6 * hist.rms_true[0, 0]


def test_fixed_feedforward_with_an_actuator_repeats_itself() -> None:
    """No learning: two trials with the same seed give the same command."""
    loop = build_force_loop(SHORT, ForceLoopConfig(), 0)
    outer, inner, f_max = loop.feedback, loop.actuator, loop.u_max
    agent = FixedFeedforward(outer(1), np.zeros((1, SHORT.n_steps)), actuator=inner(1), u_max=f_max)
    seeds = np.array([[7], [7]])
    hist = run_trials(PneumaticServoVectorEnv(1, config=SHORT), agent, 2, seed=seeds)
    np.testing.assert_array_equal(hist.records[0].u, hist.records[1].u)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [({"force_wn": 0.0}, "force_wn"), ({"ilc_gammas": (-1.0,)}, "ilc_gammas")],
)
def test_bad_force_settings_name_the_field(kwargs: dict, field: str) -> None:
    with pytest.raises(ValueError, match=field):
        methods.get("q-ilc-force").config(**kwargs)


class _NoFeedback:
    def reset(self, batch: int) -> None:
        pass

    def __call__(self, e: np.ndarray) -> np.ndarray:
        return np.zeros_like(e)


def test_tf_wilc_learns_the_repeated_detail_and_not_the_noise() -> None:
    """A 5 Hz burst repeated in two trials' feedback effort (detail band 7 at 1 kHz) is learned;
    white noise that differs between the trials mostly is not."""
    from agents.ilc.wavelet import lowpass
    from agents.ilc.wilc import TFWILCAgent

    n = 4000
    t = np.arange(n) * 1e-3
    burst = np.where((t > 1.0) & (t < 1.6), np.sin(2 * np.pi * 5.0 * t), 0.0)[None]
    rng = np.random.default_rng(0)
    noise = [0.3 * rng.standard_normal((1, n)) for _ in range(2)]
    agent = TFWILCAgent(_NoFeedback(), detail_from=7, level=8, alpha=1.0)
    u1 = agent.update(np.zeros((1, n)), burst + noise[0], np.zeros((1, n + 1)))
    u2 = agent.update(u1, burst + noise[1], np.zeros((1, n + 1)))
    step = u2 - u1
    plain = lowpass(burst + noise[1], level=6)  # the same band, every coefficient learned
    learned = float(np.sum(step * burst) / np.sum(burst * burst))
    assert learned > 0.6  # most of the repeated burst
    resid = step - learned * burst
    resid_plain = plain - float(np.sum(plain * burst) / np.sum(burst * burst)) * burst
    # about half the noise coefficients agree in sign by chance: the noise passed is cut, not
    # removed (measured 0.72 of the open band's)
    assert np.std(resid) < 0.85 * np.std(resid_plain)
    with pytest.raises(ValueError, match="detail_from"):
        TFWILCAgent(_NoFeedback(), detail_from=9, level=8)


def test_learning_operator_of_an_ideal_loop() -> None:
    """u^f = −u^l (a loop that follows exactly): E = I − α B⁺ W B, so ρ = |1 − α| with W = I,
    and a low-pass W leaves the unlearned directions at 1 and grows nothing."""
    from agents.analysis.lifted import learning_operator
    from agents.analysis.oracle import hat_basis
    from agents.ilc.wavelet import lowpass

    basis = hat_basis(512, 8)
    for alpha in (1.0, 1.5):
        op = learning_operator(-basis, basis, lambda x: x, alpha)
        assert op.spectral_radius == pytest.approx(abs(1 - alpha), abs=1e-9)
    op = learning_operator(-basis, basis, lambda x: lowpass(x, level=4), 1.0)
    assert op.spectral_radius == pytest.approx(1.0, abs=1e-6)
    grown = learning_operator(-basis, basis, lambda x: x, 2.5)  # beyond Lemma 2's α < 2
    assert grown.spectral_radius > 1.0


def test_tf_wilc_gain_decay_halves_the_step_at_twice_k0() -> None:
    from agents.ilc.wilc import TFWILCAgent

    n = 4000
    x = np.sin(2 * np.pi * 0.5 * np.arange(n) * 1e-3)[None]  # in A_8's band: learned as is
    steps = {}
    for decay in (0, 2):
        agent = TFWILCAgent(_NoFeedback(), detail_from=8, level=8, alpha=1.0, alpha_decay=decay)
        agent.trials_done = 3  # the update after trial 4
        steps[decay] = agent.update(np.zeros((1, n)), x, np.zeros((1, n + 1)))
    np.testing.assert_allclose(steps[2], 0.5 * steps[0], rtol=1e-12)
    with pytest.raises(ValueError, match="alpha_decay"):
        TFWILCAgent(_NoFeedback(), detail_from=8, level=8, alpha_decay=-1)


def test_identification_runs_on_a_user_array_reference() -> None:
    """The valve experiment has its own length, whatever the task's reference is."""
    from pneumatic_gym.config import TrialConfig

    t = np.arange(2001) * 1e-3
    task = TrialConfig(reference=0.1 - 0.03 * np.cos(np.pi * t), duration=2.0)
    model = identify(task, _zn_loop(task))
    assert model.mass == pytest.approx(2.0, rel=0.2)


def test_the_modelled_response_has_the_outer_pds_static_gain() -> None:
    from agents.controllers.force_loop import closed_loop_response
    from agents.controllers.identify import IdentifiedPlant

    model = IdentifiedPlant(
        mass=2.0, viscous=100.0, coulomb=30.0, offset=0.0, flow_gain=9000.0, dead_band=0.05,
        fit_rms=1.0, env_steps=0,
    )  # fmt: skip
    h = closed_loop_response(model, wn=90.0, zeta=0.8, wf=350.0, dt=1e-3, taps=400)
    assert h.sum() == pytest.approx(1.0 / (2.0 * 90.0**2), rel=1e-4)  # settled within 0.4 s
    assert h[0] > 0 and np.argmax(h) > 3  # causal, through the inner loop's lag
    stiffer = closed_loop_response(model, wn=180.0, zeta=0.8, wf=350.0, dt=1e-3, taps=400)
    assert stiffer.sum() == pytest.approx(h.sum() / 4, rel=1e-3)


def test_noilc_replaces_an_identification_of_the_wrong_sign_by_the_loops_model(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """A stick-spoiled identification (here: the real one, negated) fails the check on the
    loop's own model and the model is used; a good one passes and is kept."""
    from agents.methods import learners

    real = learners.identify_response
    row = methods.get("noilc@force-pd")
    cfg = row.config(noilc_taps=200, noilc_weights=(1.0,), tune_trials=2, noilc_model="checked")
    good = row.build(SHORT, cfg, seed=0)
    assert good.info["model_source"] == "identified"
    ratio = good.info["dc_gain"] / good.info["loop_model_dc_gain"]
    assert 0.5 <= ratio <= 2.0

    def negated(*args, **kwargs):  # type: ignore[no-untyped-def]
        h, steps = real(*args, **kwargs)
        return -h, steps

    monkeypatch.setattr(learners, "identify_response", negated)
    bad = row.build(SHORT, cfg, seed=0)
    assert bad.info["model_source"] == "loop model" and bad.info["dc_gain"] < 0
    assert bad.agent.h.sum() == pytest.approx(bad.info["loop_model_dc_gain"])
    assert bad.tuning_steps == good.tuning_steps  # the model costs no env step


def test_noilc_on_the_loops_own_model_identifies_nothing() -> None:
    """``noilc_model="loop"`` takes the loop's model and spends no identification trial;
    ``"identified"`` keeps even a wrong-sign identification; a loop with no model of itself
    refuses ``"loop"`` before any work."""
    row = methods.get("noilc@force-pd")
    base = {"noilc_taps": 200, "noilc_weights": (1.0,), "tune_trials": 2}
    checked = row.build(SHORT, row.config(**base, noilc_model="checked"), seed=0)
    own = row.build(SHORT, row.config(**base), seed=0)  # the newton loops' default
    assert own.info["model_source"] == "loop model" and own.info["dc_gain"] is None
    assert own.info["identification_steps"] == 0
    assert checked.tuning_steps - own.tuning_steps == checked.info["identification_steps"] > 0
    assert own.agent.h.sum() == pytest.approx(own.info["loop_model_dc_gain"])
    from agents.core.evaluate import evaluate

    _, ran = evaluate(SHORT, own.agent, 6, 0)
    rms = ran["rms_per_trial_m"]
    assert rms[-1] < 0.6 * rms[0]  # it learns on the model alone
    with pytest.raises(ValueError, match=r"noilc_model='loop'.*fuzzy-pd has none"):
        methods.get("noilc").check(SHORT, methods.get("noilc").config(noilc_model="loop"))
    with pytest.raises(ValueError, match="noilc_model"):
        row.config(noilc_model="model")


def test_noilc_identified_keeps_the_identification_unchecked(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from agents.methods import learners

    real = learners.identify_response

    def negated(*args, **kwargs):  # type: ignore[no-untyped-def]
        h, steps = real(*args, **kwargs)
        return -h, steps

    monkeypatch.setattr(learners, "identify_response", negated)
    row = methods.get("noilc@force-pd")
    cfg = row.config(noilc_taps=200, noilc_weights=(1.0,), tune_trials=2, noilc_model="identified")
    built = row.build(SHORT, cfg, seed=0)
    assert built.info["model_source"] == "identified" and built.agent.h.sum() < 0
