"""Identification of the cylinder from env runs: what a model-based loop may know of the plant.

A controller that uses a plant model gets it here, from experiments on the env with every step
counted by the :class:`~agents.core.rig.Rig` it runs on, which withholds the true plant. Only
datasheet quantities a user knows are taken as given (``rig.datasheet``): the piston areas
(bore, rod) and the stroke. Everything else is identified:

* **Valve** (one open-loop trial from rest, B replicas with independent sensor noise): pairs of
  command pulses +c, −c of 15 ms for amplitudes c up to ``pulse_max``, short enough that the
  seals hold the piston (the force change stays below the breakaway force). The rate of the
  measured pressure force F̂ = A_a p̂_a − A_b p̂_b during a pulse is fitted by least squares;
  rates against c are fitted by a line r = g (c − d) over the pulses that moved the force: g
  [N/s per unit command] is the flow gain at rest, d the dead band (spool overlap) [command].
  The same pulses give the valve's **lag**: the spool follows a pulse of amplitude c behind a
  first-order lag, x(t) = c (1 − e^(−t/τ)), and passes flow beyond the dead band, so the force
  changes as ΔF(t) = r ∫ max(x(s) − d, 0) ds; one rate r per pulse and one τ for all are
  fitted (``scipy.optimize.minimize_scalar``, bounded): τ [s] lumps the spool's time constant
  with the sampling delay, what a loop around the valve has to wait for.
* **Mechanics** (one closed-loop trial of the task's reference with a given feedback law, B
  replicas): velocity and acceleration from a Savitzky-Golay fit of the measured position, the
  force from the measured pressures (same filter, so they align), and the least-squares fit
  F̂ = m a + b v + F_c sign(v) + F_0 over the samples with |v| > ``v_min`` (past the Stribeck
  region): mass m [kg], viscous b [N s/m], Coulomb F_c [N] and the offset F_0 [N] (the
  atmosphere on the rod's cross-section, plus any constant load).

scipy's ``savgol_filter``, ``minimize_scalar`` and ``numpy.linalg.lstsq`` do the numerics; the
experiments are written here because they are the env's own.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass

import numpy as np
from scipy.optimize import brentq, minimize_scalar
from scipy.signal import savgol_filter

from agents.core.agent import Feedback, trial_seeds
from agents.core.rig import Rig, as_rig
from pneumatic_gym.config import TrialConfig

__all__ = [
    "FlowSchedule",
    "IdentifiedPlant",
    "identify",
    "identify_flow_schedule",
    "identify_mechanics",
    "identify_valve",
    "pressure_force",
]

#: length of one command pulse of the valve experiment [s]
PULSE_S = 0.015
#: rest between pulses [s]
REST_S = 0.010


def pressure_force(task: Rig | TrialConfig, p_a: np.ndarray, p_b: np.ndarray) -> np.ndarray:
    """A_a p_a − A_b p_b [N] from measured pressures [Pa] (the areas from the datasheet's bore
    and rod).

    Args:
        task: the rig (or trial configuration) whose datasheet gives the areas.
        p_a: cap-side pressures [Pa abs], any shape.
        p_b: rod-side pressures [Pa abs], the shape of ``p_a``.

    Returns:
        The pressure force [N], the shape of ``p_a``.
    """
    return as_rig(task).datasheet.pressure_force(p_a, p_b)


@dataclass(frozen=True)
class IdentifiedPlant:
    """The identified model (SI units) and what identifying it cost.

    Attributes:
        mass: moving mass m [kg].
        viscous: viscous coefficient b [N s/m].
        coulomb: Coulomb friction F_c [N].
        offset: force offset F_0 [N].
        flow_gain: g, rate of the pressure force per unit command beyond the dead band, at rest
            [N/s].
        dead_band: d [command units].
        fit_rms: RMS residual of the mechanics fit [N].
        env_steps: env steps of both experiments.
        valve_lag: τ, the lag of the force's response to the command [s] (the spool's time
            constant and the sampling delay).
    """

    mass: float
    viscous: float
    coulomb: float
    offset: float
    flow_gain: float
    dead_band: float
    fit_rms: float
    env_steps: int
    valve_lag: float = 0.0

    def to_dict(self) -> dict[str, float]:
        """JSON-able values."""
        return {k: float(v) for k, v in asdict(self).items()}


def _run(rig: Rig, batch: int, seed: int, policy: Callable[[int, dict], np.ndarray]):
    """Run one trial of ``rig`` on ``batch`` replicas; ``policy(k, info)`` -> float[B].
    Returns (y_meas, F̂) float64[B, N+1] and the env steps."""

    task = rig
    venv = rig.vector_env(batch)
    _, info = venv.reset(seed=[int(s) for s in trial_seeds(seed, 1, batch, 0x1D)[0]])
    n = task.n_steps
    y = np.empty((batch, n + 1))
    f = np.empty((batch, n + 1))
    y[:, 0] = info["y_meas"]
    f[:, 0] = pressure_force(task, info["p_a_meas"], info["p_b_meas"])
    for k in range(n):
        u = np.asarray(policy(k, info), dtype=float).reshape(batch, 1)
        _, _, _, _, info = venv.step(u)
        y[:, k + 1] = info["y_meas"]
        f[:, k + 1] = pressure_force(task, info["p_a_meas"], info["p_b_meas"])
    venv.close()
    return y, f, batch * n


def identify_valve(
    task: Rig | TrialConfig,
    *,
    batch: int = 8,
    pulses: int = 10,
    pulse_max: float = 0.2,
    seed: int = 0,
    position: float | None = None,
) -> tuple[float, float, float, int]:
    """(flow gain g [N/s], dead band d [command], lag τ [s], env steps) from the pulse
    experiment.

    Args:
        task: the rig (or trial configuration) to experiment on (the piston is held at its
            reference's start position).
        batch: the number of replicas B.
        pulses: the number of pulse amplitudes.
        pulse_max: the largest pulse amplitude [command].
        seed: the seed of the replicas' noise.
        position: where the piston is held [m]; None: the reference's start position.

    Returns:
        (g [N/s per unit command], d [command], τ [s], env steps).

    Raises:
        RuntimeError: fewer than 3 pulses moved the pressure force, or the fitted flow gain
            is not positive.
    """
    task = as_rig(task)
    dt = task.dt
    on, rest = round(PULSE_S / dt), round(REST_S / dt)
    amps = np.linspace(pulse_max / pulses, pulse_max, pulses)
    period = 2 * (on + rest)
    lead_in = rest
    n = lead_in + pulses * period
    cmd = np.zeros(n)
    windows = []  # (first sample, last sample, amplitude, sign)
    for j, c in enumerate(amps):
        k0 = lead_in + j * period
        cmd[k0 : k0 + on] = c
        cmd[k0 + on + rest : k0 + 2 * on + rest] = -c
        windows += [(k0, c, 1.0), (k0 + on + rest, c, -1.0)]
    # the piston held at the trial's start position (the chamber volumes of the task), whatever
    # the task's reference: a constant reference of the experiment's length
    y0 = float(task.reference_array[0]) if position is None else float(position)
    exp = task.replace(reference=np.full(n + 1, y0), reference_kwargs=None, duration=n * dt)
    y, f, steps = _run(exp, batch, seed, lambda k, info: np.full(batch, cmd[k]))
    del y
    # the force responds to the command of sample k from sample k+1 on; skip the spool's lag
    skip = max(1, round(0.004 / dt))
    t = np.arange(on - skip) * dt
    rates, cs = [], []
    for k0, c, sgn in windows:
        seg = f[:, k0 + 1 + skip : k0 + 1 + on]
        slope = np.polyfit(t[: seg.shape[1]], seg.mean(axis=0), 1)[0]
        rates.append(sgn * slope)
        cs.append(c)
    rates_a, cs_a = np.asarray(rates), np.asarray(cs)
    # the pulses that moved the force: a rate well above the noise of a slope estimate
    noise = np.std(np.diff(f[:, :lead_in], axis=1)) / np.sqrt(2.0 * batch)
    floor = 3.0 * noise * np.sqrt(12.0 / max(len(t), 2) ** 3) / dt
    moving = rates_a > max(floor, 0.05 * rates_a.max())
    if moving.sum() < 3:
        raise RuntimeError(
            "valve identification: fewer than 3 pulses moved the pressure force; raise pulse_max"
        )
    g, icpt = np.polyfit(cs_a[moving], rates_a[moving], 1)
    if not g > 0:
        raise RuntimeError(f"valve identification found a non-positive flow gain ({g:.3g} N/s)")
    d = float(max(-icpt / g, 0.0))
    keep = [(k0, c, sgn) for (k0, c, sgn), m in zip(windows, moving, strict=True) if m]
    segs = np.array(
        [sgn * (f[:, k0 + 1 : k0 + 1 + on].mean(axis=0) - f[:, k0].mean()) for k0, _, sgn in keep]
    )
    return float(g), d, _lag(segs, np.array([c for _, c, _ in keep]), d, dt), steps


def _lag(segs: np.ndarray, amps: np.ndarray, d: float, dt: float) -> float:
    """τ [s] of the spool-lag fit of the pulses' force changes float[P, n] (sample j of a row
    is j + 1 samples after its pulse of amplitude ``amps`` [command] began; dead band d)."""
    t = (np.arange(segs.shape[1]) + 0.5) * dt  # the middle of each sample's interval

    def sse(tau: float) -> float:
        open_ = np.maximum(amps[:, None] * (1.0 - np.exp(-t / tau)) - d, 0.0)
        phi = np.cumsum(open_, axis=1) * dt  # float[P, n]
        r = np.sum(segs * phi, axis=1) / np.maximum(np.sum(phi * phi, axis=1), 1e-300)
        return float(np.sum((segs - r[:, None] * phi) ** 2))

    res = minimize_scalar(sse, bounds=(0.1 * dt, 0.05), method="bounded")
    return float(res.x)


def identify_mechanics(
    task: Rig | TrialConfig,
    loop: Callable[[int], Feedback],
    *,
    batch: int = 4,
    v_min: float = 0.03,
    seed: int = 0,
) -> tuple[dict[str, float], int]:
    """Mass, viscous and Coulomb friction and the force offset from one closed-loop trial of
    ``task``'s reference with the feedback law ``loop(B)``; returns (values, env steps).

    Args:
        task: the rig (or trial configuration) whose trial to run.
        loop: ``loop(B)`` makes the feedback law (on the error [m]) for B plants.
        batch: the number of replicas B.
        v_min: the fit uses the samples with a speed above this [m/s].
        seed: the seed of the replicas' noise.

    Returns:
        (``{"mass" [kg], "viscous" [N s/m], "coulomb" [N], "offset" [N], "fit_rms" [N]}``,
        env steps).

    Raises:
        RuntimeError: the trial moved too little, in one direction only, or the fitted mass is
            not positive.
    """
    task = as_rig(task)
    ctrl = loop(batch)
    ctrl.reset(batch)
    if hasattr(ctrl, "dt"):
        ctrl.dt = task.dt  # type: ignore[attr-defined]
    y, f, steps = _run(task, batch, seed, lambda k, info: ctrl(info["y_ref"] - info["y_meas"]))
    dt = task.dt
    win = max(5, 2 * round(0.010 / dt) + 1)  # a 21 ms window at 1 ms
    v = savgol_filter(y, win, 3, deriv=1, delta=dt, axis=1)
    a = savgol_filter(y, win, 3, deriv=2, delta=dt, axis=1)
    fs = savgol_filter(f, win, 3, axis=1)
    start = round(0.2 / task.dt)
    sel = np.abs(v[:, start:-win]) > v_min
    vv, aa, ff = v[:, start:-win][sel], a[:, start:-win][sel], fs[:, start:-win][sel]
    if vv.size < 50 or np.all(vv > 0) or np.all(vv < 0):
        raise RuntimeError(
            f"mechanics identification: the trial moved too little (|v| > {v_min} m/s in "
            f"{vv.size} samples, both directions needed)"
        )
    x = np.column_stack([aa, vv, np.sign(vv), np.ones_like(vv)])
    coef, *_ = np.linalg.lstsq(x, ff, rcond=None)
    resid = ff - x @ coef
    m, b, fc, f0 = (float(c) for c in coef)
    if not m > 0:
        raise RuntimeError(f"mechanics identification found a non-positive mass ({m:.3g} kg)")
    return {
        "mass": m,
        "viscous": max(b, 0.0),
        "coulomb": max(fc, 0.0),
        "offset": f0,
        "fit_rms": float(np.sqrt(np.mean(resid**2))),
    }, steps


def identify(
    task: Rig | TrialConfig, loop: Callable[[int], Feedback], *, seed: int = 0
) -> IdentifiedPlant:
    """Both experiments on ``task`` (its nominal plant: on a randomized task, the draws of the
    experiment's trials); the mechanics trial runs with the feedback law ``loop``.

    Args:
        task: the rig (or trial configuration) to experiment on.
        loop: ``loop(B)`` makes the feedback law of the mechanics trial for B plants.
        seed: the seed of both experiments.

    Returns:
        The :class:`IdentifiedPlant`.

    Raises:
        RuntimeError: an experiment failed (see :func:`identify_valve`,
            :func:`identify_mechanics`).
    """
    task = as_rig(task)
    g, d, lag, s1 = identify_valve(task, seed=seed)
    mech, s2 = identify_mechanics(task, loop, seed=seed)
    return IdentifiedPlant(
        mass=mech["mass"],
        viscous=mech["viscous"],
        coulomb=mech["coulomb"],
        offset=mech["offset"],
        flow_gain=g,
        dead_band=d,
        fit_rms=mech["fit_rms"],
        env_steps=s1 + s2,
        valve_lag=lag,
    )


@dataclass(frozen=True)
class FlowSchedule:
    """The flow gain over the stroke, from the chamber volumes the datasheet's bore, rod and
    stroke give, with one identified dead volume V_0 per chamber.

    Held at x, a command's mass flow changes the pressures at rates inverse to the chamber
    volumes V_a = A_a x + V_0 and V_b = A_b (L − x) + V_0, so the force rate per unit command
    scales as h(x) = A_a² / V_a + A_b² / V_b: g(x) = g_0 h(x) / h(x_0).

    Attributes:
        flow_gain: g_0, the flow gain identified at x_0 [N/s].
        position: x_0 [m].
        dead_volume: V_0 [m³], fitted to the flow gain identified at a second position.
        area_a: A_a [m²] (datasheet).
        area_b: A_b [m²] (datasheet).
        stroke: L [m] (datasheet).
        env_steps: env steps of the second experiment.
    """

    flow_gain: float
    position: float
    dead_volume: float
    area_a: float
    area_b: float
    stroke: float
    env_steps: int = 0

    def shape(self, x: np.ndarray | float) -> np.ndarray:
        """h(x) = A_a² / V_a(x) + A_b² / V_b(x) [m] at positions x [m] (clipped to the stroke).

        Args:
            x: positions [m], any shape.

        Returns:
            h(x), the shape of ``x``.
        """
        x = np.clip(np.asarray(x, dtype=float), 0.0, self.stroke)
        v_a = self.area_a * x + self.dead_volume
        v_b = self.area_b * (self.stroke - x) + self.dead_volume
        return self.area_a**2 / v_a + self.area_b**2 / v_b

    def __call__(self, x: np.ndarray | float) -> np.ndarray:
        """g(x) [N/s per unit command] at positions x [m]."""
        return self.flow_gain * self.shape(x) / self.shape(self.position)


def identify_flow_schedule(
    task: Rig | TrialConfig, model: IdentifiedPlant, *, seed: int = 0
) -> FlowSchedule:
    """The flow gain over the stroke: the valve experiment once more with the piston held at
    the reference's point farthest from its start, and V_0 fitted so that the schedule passes
    through both identified gains (``scipy.optimize.brentq``).

    Args:
        task: the rig (or trial configuration) to experiment on.
        model: the plant identified at the reference's start (its flow gain g_0).
        seed: the seed of the experiment.

    Returns:
        The :class:`FlowSchedule` (its env steps: the second experiment's). When the two gains
        do not determine V_0 (the reference barely moves, or their ratio is outside what any
        dead volume gives), V_0 is the bound the ratio is nearest.
    """
    task = as_rig(task)
    sheet = task.datasheet
    ref = task.reference_array
    x0 = float(ref[0])
    x1 = float(ref[np.argmax(np.abs(ref - x0))])
    g1, _, _, steps = identify_valve(task, seed=seed, position=x1)
    sched = dict(
        flow_gain=model.flow_gain,
        position=x0,
        area_a=sheet.area_a,
        area_b=sheet.area_b,
        stroke=sheet.stroke,
        env_steps=steps,
    )
    swept = sheet.area_a * sheet.stroke
    lo, hi = 1e-4 * swept, 10.0 * swept  # dead volumes from 0.01 % to 10 × the swept volume

    def mismatch(v0: float) -> float:
        s = FlowSchedule(dead_volume=v0, **sched)
        return float(np.log(s(x1) / g1))

    a, b = mismatch(lo), mismatch(hi)
    if abs(x1 - x0) < 1e-3 or a * b > 0:
        v0 = lo if abs(a) < abs(b) else hi
    else:
        v0 = float(brentq(mismatch, lo, hi, xtol=1e-12))
    return FlowSchedule(dead_volume=v0, **sched)
