"""Diagnostics (repeatable / non-repeatable split, bands, windows, effort) and norm-optimal ILC."""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import numpy as np
import pytest

from agents import methods
from agents.controllers.pid import PID
from agents.core.diagnosis import diagnose, replica_spread, reversal_windows
from agents.ilc.noilc import NOILCAgent, identify_response, lifted
from pneumatic_gym import TrialConfig

DT = 1e-3
N = 4000
T = np.arange(N + 1) * DT
Y_REF = 0.1 - 0.05 * np.cos(np.pi * T)


def test_split_of_a_repeated_error_plus_noise() -> None:
    rng = np.random.default_rng(0)
    k, sigma = 5, 0.3e-3
    r = 1e-3 * np.sin(2 * np.pi * 1.0 * T)
    errors = r + sigma * rng.standard_normal((k, N + 1))
    d = diagnose(Y_REF, errors, np.zeros((k, N)), DT)
    assert d.trials == k
    # the mean keeps 1/K of the noise variance; the deviations hold the rest
    assert d.nonrepeatable_rms_m == pytest.approx(sigma * np.sqrt((k - 1) / k), rel=0.02)
    assert d.repeatable_rms_m == pytest.approx(np.sqrt(1e-6 / 2 + sigma**2 / k), rel=0.02)
    assert d.rms_m**2 == pytest.approx(d.repeatable_rms_m**2 + d.nonrepeatable_rms_m**2)
    assert d.trial_to_trial_rms_m == pytest.approx(sigma, rel=0.03)


@pytest.mark.parametrize(
    ("f_hz", "band"), [(1.0, "below 2 Hz"), (5.0, "2-10 Hz"), (20.0, "above 10 Hz")]
)
def test_band_split(f_hz: float, band: str) -> None:
    e = 1e-3 * np.sin(2 * np.pi * f_hz * T)[None]
    d = diagnose(Y_REF, e, np.zeros((1, N)), DT)
    assert d.bands[band] > 0.99
    assert sum(d.bands.values()) == pytest.approx(1.0)


def test_reversal_windows_of_the_default_reference() -> None:
    mask = reversal_windows(Y_REF, DT)
    t = T[1:]
    # velocity reversals of L/2 - 0.05 cos(pi t) at t = 1, 2, 3 s: 50 ms before to 250 ms after
    for tr in (1.0, 2.0, 3.0):
        assert mask[(t > tr - 0.04) & (t < tr + 0.24)].all()
    assert not mask[(t > 0.2) & (t < 0.9)].any() and not mask[t > 3.3].any()
    # an error only inside the windows is all "reversals"
    e = np.where(np.concatenate([[False], mask]), 1e-3, 0.0)[None]
    d = diagnose(Y_REF, e, np.zeros((1, N)), DT)
    assert d.windows["reversals"] == pytest.approx(1.0)


def test_effort_above_50_hz() -> None:
    u = np.stack([0.2 * np.sin(2 * np.pi * 100.0 * T[:-1]), 0.3 * np.sin(2 * np.pi * 3 * T[:-1])])
    d = diagnose(Y_REF, np.zeros((2, N + 1)), u, DT)
    # Parseval: the 100 Hz part is 0.2/sqrt(2) RMS in one of two trials
    assert d.u_rms_above_high == pytest.approx(np.sqrt(0.02 / 2), rel=1e-3)
    assert d.u_rms == pytest.approx(np.sqrt((0.02 + 0.045) / 2), rel=1e-3)


def test_replica_spread_is_zero_without_noise_and_positive_with() -> None:
    quiet = TrialConfig(duration=0.5, sensor="noise_free")
    agent = PID(30.0, 100.0, 0.5, dt=DT)
    from agents.core.agent import EpisodicAgent

    class P(EpisodicAgent):
        def begin_trial(self, batch: int, n_steps: int, dt: float) -> None:
            agent.reset(batch)

        def act(self, obs, info):  # type: ignore[no-untyped-def]
            return agent(np.asarray(info["y_ref"]) - np.asarray(info["y_meas"]))[:, None]

    assert replica_spread(P(), quiet, 3, seed=0, trial=1)[0] == 0.0
    assert replica_spread(P(), quiet.replace(sensor="default"), 3, seed=0, trial=1)[0] > 0.0


# ---- norm-optimal ILC
def test_noilc_update_decreases_the_model_error_monotonically() -> None:
    rng = np.random.default_rng(1)
    n = 300
    h = np.exp(-np.arange(60) / 10.0) * 1e-3
    g = lifted(h, n)
    for w in (1e-3, 1e-1, 1.0):
        agent = NOILCAgent(lambda e: 0 * e, h=h, weight=w, cutoff=0.0)  # type: ignore[arg-type]
        e = rng.standard_normal(n)
        norms = [np.linalg.norm(e)]
        u = np.zeros((1, n))
        for _ in range(5):
            new = agent.update(u, u, np.concatenate([[0.0], e])[None])
            e = e - g @ (new - u)[0]  # the model's error after the update
            u = new
            norms.append(np.linalg.norm(e))
        assert all(b < a for a, b in itertools.pairwise(norms)), (w, norms)


def test_identified_model_predicts_a_new_perturbation() -> None:
    from agents.controllers.fuzzy_pd import PAPER_CHROMOSOME, fuzzy_loop
    from agents.controllers.pid import ziegler_nichols
    from agents.core.agent import run_trials
    from agents.ilc.law import FixedFeedforward
    from pneumatic_gym import PneumaticServoVectorEnv

    task = TrialConfig(duration=1.0, sensor="noise_free")
    loop = fuzzy_loop(ziegler_nichols(task), PAPER_CHROMOSOME, task.dt)

    h, steps = identify_response(task, loop(2), taps=200, probe=0.05, hold=10, seed=0)
    assert steps == 2 * task.n_steps
    # a new, smoother perturbation: the model's prediction explains most of the response
    du = 0.03 * np.sin(2 * np.pi * 3.0 * np.arange(task.n_steps) * task.dt)
    venv = PneumaticServoVectorEnv(2, config=task)
    rec = run_trials(
        venv, FixedFeedforward(loop(2), np.stack([np.zeros_like(du), du])), 1, seed=3
    ).records[0]
    dy = rec.y_true[1, 1:] - rec.y_true[0, 1:]
    pred = lifted(h, task.n_steps) @ du
    # a linear model catches the shape (correlation 0.81 measured) but not the stick: the
    # piston does not move until the perturbation breaks it away (residual 0.60 measured)
    corr = float(dy @ pred / (np.linalg.norm(dy) * np.linalg.norm(pred)))
    assert corr > 0.7
    assert np.linalg.norm(dy - pred) < 0.75 * np.linalg.norm(dy)


def test_noilc_recipe_learns_and_counts_its_steps() -> None:
    task = TrialConfig(duration=1.0)
    recipe = methods.get("noilc")
    cfg = recipe.config(noilc_taps=200, noilc_weights=(0.1, 1.0), tune_trials=3)
    built = recipe.build(task, cfg, seed=0)
    assert built.info["identification_steps"] == 2 * task.n_steps
    zn_steps = built.tuned["zn"].env_steps
    assert built.tuning_steps == zn_steps + 2 * task.n_steps + 2 * 3 * task.n_steps
    from agents.core.evaluate import evaluate

    _, row = evaluate(task, built.agent, 6, 0)
    rms = row["rms_per_trial_m"]
    assert rms[-1] < 0.6 * rms[0]
    with pytest.raises(ValueError, match="noilc_taps"):
        recipe.check(task, recipe.config(noilc_taps=1000))


def test_noilc_on_the_force_loop_learns_a_force_through_its_inner_loop() -> None:
    """The model is identified and the profile learned in newtons, through the inner loop."""
    task = TrialConfig(duration=2.0)  # one period: the loop's identification needs both ways
    recipe = methods.get("noilc@force-pd")
    assert recipe.config().noilc_model == "loop"  # the loop's default: its own model
    cfg = recipe.config(noilc_taps=200, noilc_weights=(1.0,), tune_trials=2, noilc_model="checked")
    assert cfg.noilc_probe == 20.0  # the loop's default, in newtons
    built = recipe.build(task, cfg, seed=0)
    agent = built.agent
    assert agent.actuator is not None and agent.u_max > 100.0  # a force bound, not ±1
    from agents.core.evaluate import evaluate

    _, row = evaluate(task, agent, 6, 0)
    rms = row["rms_per_trial_m"]
    assert rms[-1] < 0.6 * rms[0]
    # the profile is a force: far outside the valve's ±1
    assert np.abs(agent.u_l).max() > 1.0
    with pytest.raises(ValueError, match="noilc_probe"):
        recipe.build(task, cfg.replace(noilc_probe=1e6), seed=0)


def test_noilc_decreasing_gain_scales_the_step_as_k0_over_k() -> None:
    n = 100
    h = np.exp(-np.arange(30) / 5.0) * 1e-3
    e = np.concatenate([[0.0], np.sin(np.arange(n) / 7.0)])[None] * 1e-3
    u = np.zeros((1, n))
    full = NOILCAgent(lambda e: 0 * e, h=h, weight=0.1, decay=0)  # type: ignore[arg-type]
    slow = NOILCAgent(lambda e: 0 * e, h=h, weight=0.1, decay=4)  # type: ignore[arg-type]
    assert [slow.step_scale(k) for k in (1, 4, 8, 16)] == [1.0, 1.0, 0.5, 0.25]
    step = full.update(u, u, e)
    for done, beta in ((0, 1.0), (3, 1.0), (7, 0.5), (15, 0.25)):
        slow.trials_done = done
        np.testing.assert_allclose(slow.update(u, u, e), beta * step, rtol=1e-12)
    with pytest.raises(ValueError, match="decay"):
        NOILCAgent(lambda e: 0 * e, h=h, weight=0.1, decay=-1)  # type: ignore[arg-type]


def test_noilc_decay_on_update_relaxes_the_whole_filtered_update() -> None:
    """β_k scales Q[u + Δu] − u: at β = 1 the two forms are the same law; below it the
    profile moves a fraction β toward the constant-gain update, Q-filter included."""
    n = 200
    h = np.exp(-np.arange(30) / 5.0) * 1e-3
    e = np.concatenate([[0.0], np.sin(np.arange(n) / 7.0)])[None] * 1e-3
    u = 1e-2 * np.cos(np.arange(n) / 3.0)[None]  # a profile the 20 Hz filter shrinks
    kw = {"h": h, "weight": 0.1, "cutoff": 20.0, "dt": 1e-3, "decay": 4}
    step = NOILCAgent(lambda e: 0 * e, decay_on="step", **kw)  # type: ignore[arg-type]
    upd = NOILCAgent(lambda e: 0 * e, decay_on="update", **kw)  # type: ignore[arg-type]
    full = upd.update(u, u, e)  # trial 1: β = 1
    np.testing.assert_allclose(full, step.update(u, u, e), rtol=1e-12)
    upd.trials_done = step.trials_done = 15  # β = 0.25
    np.testing.assert_allclose(upd.update(u, u, e), u + 0.25 * (full - u), rtol=1e-12)
    # the step form still shrinks the whole profile by the filter: it differs
    assert np.abs(step.update(u, u, e) - upd.update(u, u, e)).max() > 1e-4
    with pytest.raises(ValueError, match="decay_on"):
        NOILCAgent(lambda e: 0 * e, decay_on="profile", **kw)  # type: ignore[arg-type]


def test_diagnose_command_names_its_files_after_a_dotted_task(tmp_path: Path) -> None:
    """freq-0.25hz keeps its whole name in the output files (not cut at the dot)."""
    from agents.cli import main

    rc = main(
        [
            "diagnose",
            "--method",
            "zn-pid",
            "--task",
            "freq-0.25hz",
            "--trials",
            "2",
            "--pooled",
            "1",
            "--replicas",
            "2",
            "--out",
            str(tmp_path),
        ]
    )
    assert rc == 0
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["diagnosis_freq-0.25hz_zn-pid.json", "diagnosis_freq-0.25hz_zn-pid.png"]


def test_diagnose_command_takes_the_rows_settings_and_keeps_other_runs(tmp_path: Path) -> None:
    """A row's setting (``--force-wf``) reaches the diagnosed row and is stored with the result;
    the same diagnosis at other settings into the same folder is refused before any work."""
    from agents.cli import main

    args = ["diagnose", "--method", "force-pd", "--trials", "2", "--pooled", "1"]
    args += ["--replicas", "2", "--out", str(tmp_path)]
    assert main([*args, "--force-wf", "300"]) == 0
    path = tmp_path / "diagnosis_default_force-pd.json"
    stored = json.loads(path.read_text())
    assert stored["config"]["force_wf"] == 300.0
    before = path.read_text()
    with pytest.raises(SystemExit) as exc:
        main(args)
    assert exc.value.code == 2
    assert path.read_text() == before
    assert main([*args, "--force-wf", "300"]) == 0  # the same request may rewrite its own
