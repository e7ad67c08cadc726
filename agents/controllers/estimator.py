"""A state estimator for the cylinder: a steady-state Kalman filter with a disturbance state.

The filter fuses the measured position y [m] with the pressure force F̂ = A_a p̂_a − A_b p̂_b [N]
(the measured pressures, the datasheet's areas) on the identified rigid-body model

    ẋ = v,    m̂ v̇ = F − b̂ v − d,    ḋ = w_d    (d: the lumped friction and load [N], a
                                                  random walk of intensity q_d [N/√s])

sampled with a zero-order hold on F (``scipy.linalg.expm`` of the augmented matrix). The force
enters as a known input with the pressure sensors' noise (datasheet) as process noise; the
position sensor's noise (datasheet) is the measurement noise. The steady-state gain comes from the
discrete algebraic Riccati equation (``scipy.linalg.solve_discrete_are``): the plant's model
matrices are constant, so the time-varying filter converges to it (a test iterates the
covariance to the same gain), and a constant gain costs nothing per step. d is the
disturbance observer: when the seals hold the piston it takes the force they hold, when it
slides it tracks the friction as fast as q_d allows. q_d sets the filter's bandwidth: a larger
q_d follows the friction faster at the reversals and hands more of the position noise to v̂
and d̂.

Everything is batch-first (B independent plants) and costs a 3 × 3 matrix product per step.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import linalg

from agents.controllers.identify import IdentifiedPlant

__all__ = ["KalmanDesign", "KalmanFilter", "kalman_design"]

#: the smallest position noise the filter assumes [m]: a noise-free task (σ_y = 0) would give a
#: singular innovation covariance; 0.1 µm is far below any real sensor and keeps the gain finite
SIGMA_Y_FLOOR = 1.0e-7
#: the smallest force noise the filter assumes [N] (likewise, for noise-free pressures)
SIGMA_F_FLOOR = 1.0e-3


@dataclass(frozen=True)
class KalmanDesign:
    """The discrete model and the steady-state gain of :class:`KalmanFilter`.

    Attributes:
        a: float64[3, 3] state transition over one sample (z = [x, v, d]).
        b: float64[3] input vector of the force F [N] (zero-order hold).
        gain: float64[3] the steady-state Kalman gain K (posterior form: z⁺ = z⁻ + K (y − x⁻)).
        dt: the sample time [s].
    """

    a: np.ndarray
    b: np.ndarray
    gain: np.ndarray
    dt: float


def kalman_design(
    model: IdentifiedPlant,
    dt: float,
    *,
    sigma_y: float,
    sigma_f: float,
    q_d: float,
) -> KalmanDesign:
    """The sampled model and steady-state gain of the filter on ``model``.

    Args:
        model: the identified plant (mass m̂ [kg] and viscous b̂ [N s/m] are used).
        dt: the sample time [s], > 0.
        sigma_y: the position sensor's noise [m] (RMS), ≥ 0 (floored at
            :data:`SIGMA_Y_FLOOR`).
        sigma_f: the noise of the measured pressure force [N] (RMS), ≥ 0 (floored at
            :data:`SIGMA_F_FLOOR`).
        q_d: intensity of the disturbance's random walk [N/√s], > 0.

    Returns:
        The :class:`KalmanDesign`.

    Raises:
        ValueError: a non-positive ``dt`` or ``q_d``, or a negative noise.
    """
    if not (dt > 0 and np.isfinite(dt)):
        raise ValueError(f"dt must be > 0 s, got {dt!r}")
    if not (q_d > 0 and np.isfinite(q_d)):
        raise ValueError(f"q_d must be > 0 N/√s, got {q_d!r}")
    for name, v in (("sigma_y", sigma_y), ("sigma_f", sigma_f)):
        if not (v >= 0 and np.isfinite(v)):
            raise ValueError(f"{name} must be ≥ 0, got {v!r}")
    m, b = model.mass, model.viscous
    a_c = np.array([[0.0, 1.0, 0.0], [0.0, -b / m, -1.0 / m], [0.0, 0.0, 0.0]])
    b_c = np.array([0.0, 1.0 / m, 0.0])
    aug = np.zeros((4, 4))
    aug[:3, :3], aug[:3, 3] = a_c, b_c
    phi = linalg.expm(aug * dt)
    a, bd = phi[:3, :3], phi[:3, 3]
    s_f = max(float(sigma_f), SIGMA_F_FLOOR)
    s_y = max(float(sigma_y), SIGMA_Y_FLOOR)
    q = s_f**2 * np.outer(bd, bd)
    q[2, 2] += q_d**2 * dt
    c = np.array([[1.0, 0.0, 0.0]])
    p = linalg.solve_discrete_are(a.T, c.T, q, np.array([[s_y**2]]))  # prior covariance
    gain = (p @ c.T / (c @ p @ c.T + s_y**2)).ravel()
    return KalmanDesign(a, bd, gain, float(dt))


class KalmanFilter:
    """The steady-state filter of :func:`kalman_design`, batch-first.

    Call :meth:`start` with the first measurements of a trial, then :meth:`update` once per
    sample with the new position and the force of the sample before.

    Args:
        design: the filter's model and gain.

    Attributes:
        z: float64[B, 3] the posterior estimate [x [m], v [m/s], d [N]].
    """

    def __init__(self, design: KalmanDesign) -> None:
        self.design = design
        self.z = np.zeros((1, 3))

    def start(self, y: np.ndarray, force: np.ndarray) -> np.ndarray:
        """Start at rest: x̂ = y, v̂ = 0, d̂ = F̂ (the seals hold whatever force acts).

        Args:
            y: float[B] the first measured positions [m].
            force: float[B] the first measured pressure forces [N].

        Returns:
            float64[B, 3] the estimate.
        """
        y = np.asarray(y, dtype=float)
        self.z = np.stack([y, np.zeros_like(y), np.asarray(force, dtype=float)], axis=1)
        return self.z

    def update(self, y: np.ndarray, force_prev: np.ndarray) -> np.ndarray:
        """Predict over one sample with the force of the sample before, correct with y.

        Args:
            y: float[B] the measured positions [m].
            force_prev: float[B] the pressure force measured one sample earlier [N].

        Returns:
            float64[B, 3] the posterior estimate [x, v, d].
        """
        d = self.design
        z = self.z @ d.a.T + np.asarray(force_prev, dtype=float)[:, None] * d.b
        z += (np.asarray(y, dtype=float) - z[:, 0])[:, None] * d.gain
        self.z = z
        return z
