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

:func:`scheduled_gains` is the time-varying filter for an intensity q_d[k] that changes over the
trial by a schedule known beforehand (a larger one around the reference's reversals, where the
friction flips): its gains come from the covariance recursion, started at the steady state of
the base intensity, once per trial design.

Everything is batch-first (B independent plants) and costs a 3 × 3 matrix product per step.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import linalg

from agents.controllers.identify import IdentifiedPlant

__all__ = ["KalmanDesign", "KalmanFilter", "kalman_design", "scheduled_gains"]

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
        q: float64[3, 3] the process noise covariance per sample (the force noise through
            ``b`` and the disturbance's walk).
        r: the position noise variance [m²] (floored).
        prior: float64[3, 3] the steady-state prior covariance.
    """

    a: np.ndarray
    b: np.ndarray
    gain: np.ndarray
    dt: float
    q: np.ndarray | None = None
    r: float = 0.0
    prior: np.ndarray | None = None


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
    return KalmanDesign(a, bd, gain, float(dt), q, s_y**2, p)


def scheduled_gains(design: KalmanDesign, q_d: np.ndarray) -> np.ndarray:
    """The time-varying filter's gains for the disturbance intensity q_d[k] at every sample.

    The covariance recursion of the Kalman filter on ``design``'s model, started at its
    steady-state prior (the filter's state at rest before the trial), with the disturbance's
    walk q_d[k]² dt over the step from update k to update k + 1 in place of the design's. The
    schedule is known before the trial (it depends on the reference only), so the gains are
    computed once.

    Args:
        design: the steady-state design (:func:`kalman_design`), whose intensity the
            schedule replaces.
        q_d: float[K] the intensity over each step [N/√s], each > 0: q_d[k] is the walk from
            update k to update k + 1. It reaches the gains from update k + 2 on (the walk
            enters d, and the position's innovation sees d through v one step later).

    Returns:
        float64[K, 3] the posterior-form gain of each update (row 0 is the design's
        steady-state gain; :class:`KalmanFilter` applies row k at its update k).

    Raises:
        ValueError: a non-positive or non-finite intensity, or a design without its
            covariances.
    """
    q_d = np.asarray(q_d, dtype=float)
    if q_d.ndim != 1 or not np.all(np.isfinite(q_d) & (q_d > 0)):
        raise ValueError("q_d must be a 1-D schedule of intensities > 0 N/√s")
    if design.q is None or design.prior is None:
        raise ValueError("the design has no covariances (build it with kalman_design)")
    a, r = design.a, design.r
    q0 = design.q.copy()
    q0[2, 2] = 0.0  # the force noise part; the walk is the schedule's
    p = design.prior.copy()
    gains = np.empty((q_d.size, 3))
    for k in range(q_d.size):
        # the prior of update k, then its gain and posterior (the filter's own order)
        gain = p[:, 0] / (p[0, 0] + r)
        gains[k] = gain
        post = p - np.outer(gain, p[0, :])
        q = q0.copy()
        q[2, 2] += q_d[k] ** 2 * design.dt
        p = a @ post @ a.T + q
    return gains


class KalmanFilter:
    """The steady-state filter of :func:`kalman_design`, batch-first.

    Call :meth:`start` with the first measurements of a trial, then :meth:`update` once per
    sample with the new position and the force of the sample before.

    Args:
        design: the filter's model and gain.
        gains: float[K, 3] a gain per update (:func:`scheduled_gains`; update k uses row
            min(k, K − 1)), or None: the design's steady-state gain at every update.

    Attributes:
        z: float64[B, 3] the posterior estimate [x [m], v [m/s], d [N]].
    """

    def __init__(self, design: KalmanDesign, gains: np.ndarray | None = None) -> None:
        self.design = design
        self.gains = None if gains is None else np.asarray(gains, dtype=float)
        self.z = np.zeros((1, 3))
        self._k = 0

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
        self._k = 0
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
        if self.gains is None:
            gain = d.gain
        else:
            gain = self.gains[min(self._k, self.gains.shape[0] - 1)]
        self._k += 1
        z = self.z @ d.a.T + np.asarray(force_prev, dtype=float)[:, None] * d.b
        z += (np.asarray(y, dtype=float) - z[:, 0])[:, None] * gain
        self.z = z
        return z
