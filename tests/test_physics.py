"""Physics checks of the one kernel (eq.(1)-(2)); each can fail if the model is wrong."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from pneumatic_gym import plant as d
from pneumatic_gym.params import FrictionParams, PlantParams

DT = 1.0e-3


def rest_state(params: PlantParams, x0: float) -> np.ndarray:
    pa, pb = params.rest_pressures()
    return np.array([x0, 0.0, pa, pb, 0.0, 1.0])


def run(
    params: PlantParams,
    u: np.ndarray,
    f_load: np.ndarray | None = None,
    x0: float = 0.1,
    substeps: int = 10,
    state: np.ndarray | None = None,
) -> np.ndarray:
    """Trajectory float64[T+1, 6] of one plant under commands u (float64[T])."""
    s = rest_state(params, x0) if state is None else state.copy()
    fl = np.zeros_like(u) if f_load is None else f_load
    return d.simulate(s[None].copy(), u[None], fl[None], DT, substeps, params.pack()[None])[0]


# ---- eq.(2) ------------------------------------------------------------------------------------
def test_flow_continuous_at_critical_ratio_and_choked_below() -> None:
    p = PlantParams().pack()
    pu, area = 7.0e5, 2.0e-6
    pcr = p[d.P_PCR]
    below = d.mass_flow(pu, pu * (pcr - 1e-9), area, p)
    above = d.mass_flow(pu, pu * (pcr + 1e-9), area, p)
    assert above == pytest.approx(below, rel=1e-6)
    # choked: independent of the downstream pressure
    assert d.mass_flow(pu, 0.1 * pu, area, p) == pytest.approx(d.mass_flow(pu, 0.4 * pu, area, p))
    # unchoked: decreasing in the downstream pressure, zero at equal pressures
    flows = [d.mass_flow(pu, r * pu, area, p) for r in np.linspace(pcr, 1.0, 50)]
    assert np.all(np.diff(flows) < 0)
    assert d.mass_flow(pu, pu, area, p) == 0.0
    # the choked value is eq.(2): C1 A P_u / sqrt(T)
    gas = PlantParams().gas
    assert below == pytest.approx(gas.C1 * area * pu / np.sqrt(gas.T), rel=1e-6)
    assert gas.C1 == pytest.approx(0.0404, abs=2e-4)


def test_flow_goes_from_higher_to_lower_pressure() -> None:
    p = PlantParams().pack()
    assert d.mass_flow(7e5, 5e5, 1e-6, p) > 0
    assert d.mass_flow(5e5, 7e5, 1e-6, p) == pytest.approx(-d.mass_flow(7e5, 5e5, 1e-6, p))


def test_chamber_above_supply_pushes_air_back() -> None:
    """A chamber compressed above P_s with the supply port open loses air (no clamping)."""
    params = PlantParams()
    pa = 1.2 * params.gas.P_s
    s = np.array([0.1, 0.0, pa, 4e5, 0.5e-3, 1.0])  # spool open: supply -> a
    dpa = d.state_derivative(s, 0.5, 0.0, params.pack())[2]
    assert dpa < 0.0
    traj = run(params, np.full(50, 0.5), state=s)
    assert traj[1, 2] < pa  # not clamped, and flows back towards supply


# ---- eq.(1) -----------------------------------------------------------------------------------
def test_sealed_chamber_is_polytropic() -> None:
    """With the valve closed and no leakage, P·V^(βγ) is constant in each chamber."""
    params = PlantParams(friction=FrictionParams(coulomb=0.0, static=0.0, viscous=20.0))
    n = 1500
    f_load = 60.0 * np.sin(np.linspace(0, 3 * np.pi, n))  # the load moves the piston
    traj = run(params, np.zeros(n), f_load)
    c, g = params.cylinder, params.gas
    assert np.ptp(traj[:, 0]) > 0.005  # it really moved
    va = c.dead_volume_a + c.A_a * traj[:, 0]
    vb = c.dead_volume_b + c.A_b * (c.stroke - traj[:, 0])
    expo = g.beta * g.gamma
    inv_a = traj[:, 2] * va**expo
    inv_b = traj[:, 3] * vb**expo
    assert np.ptp(inv_a) / inv_a[0] < 1e-8
    assert np.ptp(inv_b) / inv_b[0] < 1e-8


def test_closed_valve_resting_piston_stays_put() -> None:
    params = PlantParams()
    traj = run(params, np.zeros(2000))
    assert np.all(traj[:, 0] == traj[0, 0])
    assert np.all(traj[:, 1] == 0.0)
    assert np.ptp(traj[:, 2]) == 0.0 and np.ptp(traj[:, 3]) == 0.0


@pytest.mark.parametrize("u, sign", [(0.4, 1.0), (-0.4, -1.0), (1.0, 1.0), (-1.0, -1.0)])
def test_piston_moves_in_the_commanded_direction(u: float, sign: float) -> None:
    traj = run(PlantParams(), np.full(150, u))
    assert sign * (traj[-1, 0] - traj[0, 0]) > 0.005


def test_dead_band_blocks_small_commands() -> None:
    params = PlantParams()  # overlap 5 % of the spool stroke
    traj = run(params, np.full(500, 0.04))
    assert np.all(traj[:, 0] == traj[0, 0])
    traj = run(params, np.full(500, 0.1))
    assert traj[-1, 0] > traj[0, 0]


def test_stiction_holds_below_static_friction_and_breaks_away_above() -> None:
    params = PlantParams()
    fs = params.friction.static
    hold = run(params, np.zeros(1000), np.full(1000, 0.9 * fs))
    assert np.all(hold[:, 0] == hold[0, 0])
    slip = run(params, np.zeros(1000), np.full(1000, 1.5 * fs))
    assert slip[-1, 0] < slip[0, 0] - 1e-3  # a positive load pushes the piston in


def test_stick_slip_occurs_under_a_slow_force_ramp() -> None:
    """A slowly rising load against the air spring gives repeated stick and slip."""
    params = PlantParams(friction=FrictionParams(coulomb=30.0, static=60.0, viscous=5.0))
    n = 4000
    traj = run(params, np.zeros(n), np.linspace(0.0, 400.0, n))
    held = traj[:, 5]
    breakaways = np.count_nonzero((held[:-1] == 1.0) & (held[1:] == 0.0))
    assert breakaways >= 3
    assert np.all(np.diff(traj[:, 0]) <= 1e-12)  # it only ever moves one way, in jerks


def test_end_stops_stop_the_piston() -> None:
    params = PlantParams()
    up = run(params, np.full(1500, 1.0))
    assert up[-1, 0] == params.cylinder.stroke and up[-1, 1] == 0.0
    down = run(params, np.full(1500, -1.0))
    assert down[-1, 0] == 0.0 and down[-1, 1] == 0.0
    # chattering bang-bang against a stop stays finite and inside the stroke
    rng = np.random.default_rng(0)
    u = np.where(rng.random(3000) < 0.5, -1.0, 1.0)
    u[:1000] = 1.0
    traj = run(params, u)
    assert np.all(np.isfinite(traj))
    assert traj[:, 0].min() >= 0.0 and traj[:, 0].max() <= params.cylinder.stroke


def test_random_commands_keep_the_state_physical() -> None:
    params = PlantParams(cylinder=dataclasses.replace(PlantParams().cylinder, mass=6.0))
    rng = np.random.default_rng(1)
    u = np.repeat(rng.uniform(-1, 1, 250), 20)  # 5 s of 20 ms random steps
    traj = run(params, u)
    assert np.all(np.isfinite(traj))
    assert traj[:, 2].min() > 0 and traj[:, 3].min() > 0
    assert traj[:, 0].min() >= 0.0 and traj[:, 0].max() <= params.cylinder.stroke


@pytest.mark.parametrize("u", [1.0, -1.0, 0.3, -0.3])
def test_pressures_settle_within_atmosphere_and_supply(u: float) -> None:
    params = PlantParams()
    rng = np.random.default_rng(2)
    cmds = np.concatenate([rng.uniform(-1, 1, 1000), np.full(3000, u)])
    traj = run(params, cmds)
    g = params.gas
    end = traj[-200:]
    assert np.ptp(end[:, 0]) == 0.0  # settled (at an end stop)
    tol = 1e-6 * g.P_s
    for col in (2, 3):
        assert end[:, col].min() >= g.P_atm - tol and end[:, col].max() <= g.P_s + tol


# ---- the integrator against a reference solver --------------------------------------------------
SEG = 10  # samples per held command


def demanding_commands(params: PlantParams, s0: np.ndarray) -> np.ndarray:
    """2.4 s of large, fast valve commands, held 10 ms each: a saturated PD loop chasing targets
    that jump across the stroke every 0.3 s (``benchmarks.convergence.aggressive_commands``). It
    saturates the valve (choked flow), passes through small openings (unchoked), reverses the
    velocity many times and runs up to 5 % of the stroke from the upper end stop."""
    from benchmarks.convergence import aggressive_commands

    return aggressive_commands(params, s0, 2.4)


def smooth_plant() -> tuple[PlantParams, np.ndarray]:
    params = PlantParams(friction=dataclasses.replace(FrictionParams(), model="smooth"))
    s0 = rest_state(params, 0.1)
    s0[5] = 0.0
    return params, s0


def test_rk4_agrees_with_solve_ivp_radau_on_smooth_friction() -> None:
    params, s0 = smooth_plant()
    p = params.pack()
    u = demanding_commands(params, s0)
    rk4 = run(params, u, state=s0)
    L = params.cylinder.stroke
    assert rk4[:, 0].max() > 0.9 * L and rk4[:, 0].max() < L  # approaches, never hits the stop
    assert (np.diff(np.sign(rk4[:, 1])) != 0).sum() >= 10  # many velocity reversals

    seg = SEG
    y = s0[:5].copy()
    ref = [y.copy()]
    scale = np.array([1e-6, 1e-5, 1.0, 1.0, 1e-8])
    for j in range(u.size // seg):
        uj = float(u[j * seg])

        def rhs(_t: float, z: np.ndarray, uj: float = uj) -> np.ndarray:
            return d.state_derivative(np.append(z, 0.0), uj, 0.0, p)

        t_eval = np.arange(1, seg + 1) * DT
        sol = solve_ivp(
            rhs, (0.0, seg * DT), y, method="Radau", t_eval=t_eval, rtol=1e-10, atol=1e-3 * scale
        )
        assert sol.success, sol.message
        ref.extend(sol.y.T)
        y = sol.y[:, -1].copy()
    ref = np.array(ref)
    pos_rms = np.sqrt(np.mean((ref[:, 0] - rk4[:, 0]) ** 2))
    pres_rms = np.sqrt(np.mean((ref[:, 2:4] - rk4[:, 2:4]) ** 2))
    print(f"RK4 vs Radau: position RMS {pos_rms * 1e6:.4f} um, pressure RMS {pres_rms:.3f} Pa")
    assert pos_rms <= 1e-6, pos_rms
    assert pres_rms <= 1e-3 * params.gas.P_s, pres_rms


def test_coarse_integration_is_measurably_worse() -> None:
    """The comparison above can fail: one RK4 step per ms departs from 10 sub-steps."""
    params, s0 = smooth_plant()
    u = demanding_commands(params, s0)
    fine = run(params, u, state=s0, substeps=10)
    coarse = run(params, u, state=s0, substeps=1)
    bad = (
        not np.all(np.isfinite(coarse)) or np.sqrt(np.mean((fine[:, 0] - coarse[:, 0]) ** 2)) > 1e-6
    )
    assert bad


def test_an_accelerating_slow_piston_is_not_stopped_near_zero_velocity() -> None:
    """Near v = 0 only a piston that friction decelerates to rest may stick: a light
    piston moving at 21 mm/s with 50 N behind it (more than the sliding friction there) must
    speed up, even though 50 N is below the static friction."""
    params = PlantParams(cylinder=dataclasses.replace(PlantParams().cylinder, mass=0.2))
    pa, pb = params.rest_pressures()
    s = np.array([0.1, 0.0208, pa + 50.0 / params.cylinder.A_a, pb, 0.0, 0.0])
    traj = run(params, np.zeros(3), state=s)
    assert np.all(np.diff(traj[:, 1]) > 0) and np.all(traj[:, 5] == 0.0)


@pytest.mark.parametrize("e", [0.2, 0.5])
def test_a_partly_elastic_end_stop_comes_to_rest(e: float) -> None:
    """With restitution the piston bounces, then rests against the stop (held, v = 0) instead
    of bouncing ever smaller or keeping a tiny velocity."""
    params = PlantParams(cylinder=dataclasses.replace(PlantParams().cylinder, restitution=e))
    traj = run(params, np.full(2000, 1.0))
    at_stop = traj[:, 0] == params.cylinder.stroke
    assert np.any(traj[:, 1] < 0.0)  # it did bounce back at least once
    assert np.all(at_stop[-200:]) and np.all(traj[-200:, 1] == 0.0) and traj[-1, 5] == 1.0


def test_smooth_variant_moves_at_once_under_a_force_below_static_friction() -> None:
    """The smooth friction variant never sticks, not even at t = 0 (the env's reset too)."""
    import gymnasium as gym

    import pneumatic_gym  # noqa: F401

    params = PlantParams(friction=dataclasses.replace(FrictionParams(), model="smooth"))
    env = gym.make("PneumaticServo-v0", params=params)
    env.reset(seed=0)
    assert env.unwrapped.state[5] == 0.0
    s0 = rest_state(params, 0.1)
    s0[5] = 0.0
    traj = run(params, np.zeros(20), np.full(20, 0.3 * params.friction.static), state=s0)
    assert traj[-1, 0] < traj[0, 0] - 1e-7 and traj[1, 1] < 0.0  # moves within 1 ms
    stuck = run(PlantParams(), np.zeros(20), np.full(20, 0.3 * params.friction.static))
    assert np.all(stuck[:, 0] == stuck[0, 0])  # the default (stick-slip) plant holds


def test_friction_at_rest_never_exceeds_the_applied_force() -> None:
    """A piston at rest but not flagged held (a user-built state): static friction balances a
    force below F_s instead of pushing against it."""
    params = PlantParams()
    s = rest_state(params, 0.1)
    s[5] = 0.0
    for load in (-20.0, 20.0):  # |F| < F_s = 52 N
        assert d.state_derivative(s, 0.0, load, params.pack())[1] == 0.0
    dv = d.state_derivative(s, 0.0, 80.0, params.pack())[1]  # above F_s: it breaks away
    assert dv == pytest.approx(-(80.0 - params.friction.static) / params.cylinder.mass)


def test_beta_is_limited_to_the_physical_range() -> None:
    from pneumatic_gym.params import GasParams

    GasParams(beta=1.0 / 1.4)
    GasParams(beta=1.0)
    for bad in (0.6, 1.2):
        with pytest.raises(ValueError, match=r"GasParams\.beta"):
            GasParams(beta=bad)


@pytest.mark.slow
def test_stick_slip_converges_to_the_event_located_reference() -> None:
    """Stiction on, an aggressive loop (commands replayed open loop): the default 10 sub-steps
    are within 1 µm RMS of an independent event-aware solve_ivp integration of the hybrid
    stick/slip model, and of the kernel at 1000 sub-steps. Too coarse a setting fails."""
    from benchmarks.convergence import aggressive_commands, hybrid_reference, kernel

    params = PlantParams()
    s0 = rest_state(params, 0.1)
    u = aggressive_commands(params, s0, 1.2)
    ref, sticks = hybrid_reference(params, s0, u)
    assert sticks >= 5  # the run really sticks and slips

    def rms(a: np.ndarray) -> float:
        return float(np.sqrt(np.mean((a[:, 0] - ref[:, 0]) ** 2)))

    assert rms(kernel(params, s0, u, 10)) <= 1e-6
    fine = kernel(params, s0, u, 1000)
    assert float(np.sqrt(np.mean((kernel(params, s0, u, 10)[:, 0] - fine[:, 0]) ** 2))) <= 1e-6
    assert rms(kernel(params, s0, u, 2)) > 1e-6
