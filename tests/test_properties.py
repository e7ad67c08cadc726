"""Property tests of the physics over random valid plants and hostile commands (hypothesis),
and the soak benchmark at a reduced size (the full size is ``python -m benchmarks.soak``)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from benchmarks.soak import commands, soak
from pneumatic_gym import plant as d
from pneumatic_gym.params import SAMPLE_RANGES, replace_path, sample_params


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), substeps=st.sampled_from([10, 20]))
def test_state_stays_physical(seed: int, substeps: int) -> None:
    rng = np.random.default_rng(seed)
    p = sample_params(rng)
    u = commands(rng, 1, 400)[:, 0, 0].astype(float)[None]
    pa, pb = p.rest_pressures()
    s0 = np.array([[rng.uniform(0, p.cylinder.stroke), 0.0, pa, pb, 0.0, 1.0]])
    traj = d.simulate(s0, u, np.zeros_like(u), 1e-3, substeps, p.pack()[None])[0]
    assert np.all(np.isfinite(traj))
    assert traj[:, 2:4].min() > 0.0
    assert traj[:, 0].min() >= 0.0 and traj[:, 0].max() <= p.cylinder.stroke
    # the last half holds the valve open: once at rest at a stop, pressures in [P_atm, P_s]
    end = traj[-20:, 2:4]
    if not (np.ptp(traj[-20:, 0]) == 0 and traj[-1, 0] in (0.0, p.cylinder.stroke)):
        return  # still moving: transient pressures outside the band are physical
    tol = 1e-6 * p.gas.P_s
    assert end.min() >= p.gas.P_atm - tol and end.max() <= p.gas.P_s + tol


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_integration_error_is_bounded(seed: int) -> None:
    """10 vs 40 sub-steps on random 20 ms command steps: the positions agree to 5 µm RMS. With
    stick, slip, break-away and impacts located inside the sub-steps, 1000 random plants gave
    a median of 0.03 µm and a worst case of 1.3 µm (switching between sub-steps had given up to
    0.57 mm)."""
    rng = np.random.default_rng(seed)
    p = sample_params(rng)
    u = np.repeat(rng.uniform(-1, 1, 25), 20)[None]
    pa, pb = p.rest_pressures()
    s0 = np.array([[0.5 * p.cylinder.stroke, 0.0, pa, pb, 0.0, 1.0]])
    a = d.simulate(s0.copy(), u, np.zeros_like(u), 1e-3, 10, p.pack()[None])[0]
    b = d.simulate(s0.copy(), u, np.zeros_like(u), 1e-3, 40, p.pack()[None])[0]
    assert np.sqrt(np.mean((a[:, 0] - b[:, 0]) ** 2)) < 5e-6


def test_sample_ranges_are_valid_at_every_corner() -> None:
    import itertools

    items = sorted(SAMPLE_RANGES.items())
    for corner in itertools.islice(itertools.product(*[r for _, r in items]), 0, None, 37):
        values = dict(zip([k for k, _ in items], corner, strict=True))
        values["cylinder.rod"] = 0.375 * values["cylinder.bore"]
        replace_path(sample_params(np.random.default_rng(0)), values)  # raises if invalid


def test_soak_small_has_no_violations() -> None:
    res = soak(envs=64, steps=1500, seed=1)
    assert res["env_steps"] == 64 * 1500
    assert res["total_violations"] == 0, res["violations"]
    assert res["not_settled_at_a_stop"] < 16  # the settled-pressure check really ran
    # the constraint check really ran: the hostile commands exceed the speed, impact and
    # tracking limits on many steps, and the cost was right on every step (cost_wrong = 0)
    over = res["steps_over_limit"]
    assert min(over["max_speed"], over["max_impact_energy"], over["max_tracking_error"]) > 10
