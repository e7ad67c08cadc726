"""The force loop: a cascade feedback law for the cylinder built from an identified model.

    outer (position):  F^f = m̂ (ω_n² e + 2 ζ ω_n ė)                        [N]  (a PD on e)
    reference force:   F_ref = m̂ ÿ_d + b̂ ẏ_d + F̂_c tanh(ẏ_d / ε) + F̂_0 + F^l + F^f
    inner (force):     u = (ω_f / ĝ) (F_ref − F̂) + d̂ tanh(u / w)          (dead-band inverse)

F̂ = A_a p̂_a − A_b p̂_b is the force from the measured pressures, m̂, b̂, F̂_c, F̂_0, ĝ, d̂ are
identified from env runs (:mod:`agents.controllers.identify`), e = y_d − y_meas, ė its filtered
difference; F^l is a learned force profile (any ILC of :mod:`agents.ilc` with this loop's
:class:`ForceActuator` as its actuator learns the inner loop's reference, in newtons).

Why this loop: with the pressure difference fed back, the inner loop closes around the air
columns' compliance, which with a position PD alone rings at the closed-loop resonance (≈ 11 Hz at
the ZN gains); the outer loop then sees a force source driving a mass and places its poles at
ω_n. The friction term in the reference swings the pressure force through the seals' Coulomb band
while the reference velocity passes zero, before the piston would stick at a reversal.
The valve is a flow source, so the pressure force integrates the command (rate ĝ per unit): a
proportional force loop of gain ω_f/ĝ has the bandwidth ω_f.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
from scipy.signal import cont2discrete, tf2ss

from agents.controllers.identify import IdentifiedPlant
from agents.controllers.pid import PID
from agents.core.rig import Rig, as_rig
from pneumatic_gym.config import TrialConfig

__all__ = ["ForceActuator", "actuator_factory", "closed_loop_response", "force_loop"]


class ForceActuator:
    """The inner force loop with the model's feedforward on the reference (batch-first).

    Args:
        task: the trial (its reference y_d float[N+1] [m], dt, the piston areas).
        model: the identified plant.
        wf: force-loop bandwidth ω_f [rad/s].
        tau_f: time constant of a first-order filter on the measured force [s] (0: none).
        friction_eps: velocity scale ε of the friction feedforward's tanh [m/s].
        dead_band_width: command scale w of the dead-band inverse d̂ tanh(u / w): below w the
            inverse fades out, so sensor noise around u = 0 is not turned into ±d̂ jumps.
        predict: before filtering, move the filtered force by the flow the previous command
            makes, ĝ dt (u − d̂ beyond the dead band): a complementary filter, the command
            model at high frequency and the measurement at low, so a longer ``tau_f`` cuts the
            pressure noise without the lag a plain low-pass adds. The piston's motion also
            moves the force (the air's stiffness times its speed); that part is left to the
            measurement.
        schedule: the flow gain g(x) [N/s] at measured positions x [m] (e.g. an
            :class:`~agents.controllers.identify.FlowSchedule`): the loop's gain is then
            ω_f / g(x), so its bandwidth stays ω_f over the stroke; None: ω_f / ĝ everywhere.
    """

    def __init__(
        self,
        task: Rig | TrialConfig,
        model: IdentifiedPlant,
        *,
        wf: float,
        tau_f: float = 1.0e-3,
        friction_eps: float = 5.0e-3,
        dead_band_width: float = 0.03,
        predict: bool = False,
        schedule: Callable[[np.ndarray], np.ndarray] | None = None,
    ) -> None:
        dt = task.dt
        #: the flow gain at the measured position [N/s] (None: the identified one everywhere)
        self.schedule = schedule
        self.wf = float(wf)
        self.dt = dt
        #: predict the force filter's next value from the previous command (flow gain ĝ)
        self.predict = bool(predict)
        yd = task.reference_array
        vd = np.gradient(yd, dt)
        ad = np.gradient(vd, dt)
        self.task = task
        self.model = model
        sheet = as_rig(task).datasheet
        self._areas = (sheet.area_a, sheet.area_b)  # [m²] (datasheet), once: __call__ runs often
        self.kf = float(wf) / model.flow_gain  # [command / N]
        self.a_f = float(np.exp(-dt / tau_f)) if tau_f > 0 else 0.0
        self.dead_band_width = float(dead_band_width)
        #: the model's part of the force reference at every sample k = 0…N [N]
        self.f_model = (
            model.mass * ad
            + model.viscous * vd
            + model.coulomb * np.tanh(vd / friction_eps)
            + model.offset
        )
        self._k = 0
        self._f = np.zeros(1)
        self._first = True

    def reset(self, batch: int) -> None:
        """Restart at sample 0 of the reference and forget the force filter.

        Args:
            batch: the number of plants B.
        """
        self._k = 0
        self._f = np.zeros(batch)
        self._first = True

    def __call__(self, demand: np.ndarray, info: Mapping[str, np.ndarray]) -> np.ndarray:
        """The valve command float[B] for the force demand F^l + F^f float[B] [N]."""
        a_a, a_b = self._areas
        f = a_a * np.asarray(info["p_a_meas"]) - a_b * np.asarray(info["p_b_meas"])  # F̂
        if self._first:
            self._f = np.array(f, dtype=float)
            self._first = False
        elif self.predict:
            # the valve is a flow source: over one sample the force moves by ĝ dt (u − dead band)
            u_prev = np.asarray(info["u"], dtype=float)
            flow = np.sign(u_prev) * np.maximum(np.abs(u_prev) - self.model.dead_band, 0.0)
            g = self.model.flow_gain if self.schedule is None else self.schedule(info["y_meas"])
            self._f = self._f + self.dt * g * flow
        self._f = self.a_f * self._f + (1.0 - self.a_f) * f
        k = min(self._k, self.f_model.size - 1)
        self._k += 1
        kf = self.kf if self.schedule is None else self.wf / self.schedule(info["y_meas"])
        # (with ``predict`` and a schedule, the same g(x) predicts the force and sets the gain)
        u = kf * (self.f_model[k] + demand - self._f)
        u = u + self.model.dead_band * np.tanh(u / self.dead_band_width)
        return np.clip(u, -1.0, 1.0)


def actuator_factory(
    task: Rig | TrialConfig, model: IdentifiedPlant, **kwargs: Any
) -> Callable[[int], ForceActuator]:
    """``inner(B)``: a fresh :class:`ForceActuator` of ``task`` and ``model`` (its state is per
    trial and batch-first, so one object serves any B; the factory form is what a loop gives).

    Args:
        task: the trial.
        model: the identified plant.
        kwargs: :class:`ForceActuator`'s keywords (``wf``, ``tau_f``, …).

    Returns:
        The factory.
    """

    def inner(b: int) -> ForceActuator:
        return ForceActuator(task, model, **kwargs)

    return inner


def force_loop(
    task: Rig | TrialConfig,
    model: IdentifiedPlant,
    *,
    wn: float,
    zeta: float,
    wf: float,
    tau_v: float,
    tau_f: float,
    friction_eps: float,
    dead_band_width: float = 0.03,
    predict: bool = False,
) -> tuple[Callable[[int], PID], Callable[[int], ForceActuator]]:
    """(outer, inner) factories of the force loop for B plants: the outer position PD in
    newtons (gains m̂ ω_n² [N/m] and 2 ζ ω_n m̂ [N s/m], derivative filter ``tau_v`` [s],
    output within the cylinder's force range) and the inner :class:`ForceActuator`.

    Args:
        task: the trial (its reference, dt, the piston areas and the supply pressure).
        model: the identified plant.
        wn: outer position-loop bandwidth ω_n [rad/s].
        zeta: outer position-loop damping ζ [-].
        wf: inner force-loop bandwidth ω_f [rad/s].
        tau_v: time constant of the outer loop's derivative filter [s].
        tau_f: time constant of the filter on the measured force [s] (0: none).
        friction_eps: velocity scale ε of the friction feedforward's tanh [m/s].
        dead_band_width: command scale w of the dead-band inverse [command].
        predict: the force filter predicts from the previous command (:class:`ForceActuator`).

    Returns:
        (``outer(B)`` the position PD :class:`~agents.controllers.pid.PID` on e [m] with its
        output in [N], ``inner(B)`` the :class:`ForceActuator`).
    """
    f_max = as_rig(task).datasheet.force_max  # the largest force the supply can make [N]

    def outer(b: int) -> PID:
        return PID(
            kp=model.mass * wn**2,
            kd=2.0 * zeta * wn * model.mass,
            dt=task.dt,
            derivative_tau=tau_v,
            u_max=f_max,
        )

    inner = actuator_factory(
        task,
        model,
        wf=wf,
        tau_f=tau_f,
        friction_eps=friction_eps,
        dead_band_width=dead_band_width,
        predict=predict,
    )
    return outer, inner


def closed_loop_response(
    model: IdentifiedPlant, *, wn: float, zeta: float, wf: float, dt: float, taps: int
) -> np.ndarray:
    """The force loop's modelled impulse response float64[taps] from a learned force [N]
    added to the outer PD's demand to the position [m], for a profile held one sample:
    h[j] is the position at sample t + 1 + j per newton at sample t.

    The model is the identified rigid body m̂ ẍ + b̂ ẋ = F under the outer PD
    m̂ (ω_n² e + 2 ζ ω_n ė) and an inner loop that tracks the demand as a first-order lag
    ω_f / (s + ω_f); the friction, the dead band and the derivative filter are left out:

        X / F^l = ω_f / (m̂ s³ + (b̂ + m̂ ω_f) s² + ω_f (b̂ + 2 ζ ω_n m̂) s + ω_f m̂ ω_n²),

    whose static gain is 1 / (m̂ ω_n²). Discretized with a zero-order hold
    (``scipy.signal.cont2discrete``).

    Args:
        model: the identified plant (``mass`` [kg], ``viscous`` [N s/m]).
        wn: outer position-loop bandwidth ω_n [rad/s].
        zeta: outer position-loop damping ζ [-].
        wf: inner force-loop bandwidth ω_f [rad/s].
        dt: sample time [s].
        taps: the length of h [samples], ≥ 1.

    Returns:
        float64[taps] [m/N].
    """
    m, b = model.mass, model.viscous
    den = [m, b + m * wf, wf * (b + 2.0 * zeta * wn * m), wf * m * wn**2]
    a, bb, c, _, _ = cont2discrete(tf2ss([wf], den), dt, method="zoh")
    out = np.empty(taps)
    x = bb[:, 0].copy()  # the state one sample after a unit pulse held one sample
    for j in range(taps):
        out[j] = float(c[0] @ x)
        x = a @ x
    return out
