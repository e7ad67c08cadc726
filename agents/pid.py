"""Discrete PID feedback, batch-first (leading axis = independent plants).

u = K_P e + K_I ∫e dt + K_D de/dt, with the derivative taken on the error through a first-order
low-pass (time constant ``derivative_tau``) and conditional-integration anti-windup: the
integrator stops while the output saturates in the direction the error pushes it.
Gains are in command units per metre (the command is normalized to [-1, 1]).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class PID:
    """Batch-first PID. ``kp`` [1/m], ``ki`` [1/(m s)], ``kd`` [s/m]: scalars or float[B]."""

    kp: float | np.ndarray
    ki: float | np.ndarray = 0.0
    kd: float | np.ndarray = 0.0
    dt: float = 1.0e-3  # [s] sample time
    derivative_tau: float = 5.0e-3  # [s] low-pass on the derivative term
    u_max: float = 1.0  # command saturation
    _integral: np.ndarray = field(default_factory=lambda: np.zeros(1), repr=False)
    _e_prev: np.ndarray = field(default_factory=lambda: np.zeros(1), repr=False)
    _d: np.ndarray = field(default_factory=lambda: np.zeros(1), repr=False)
    _first: bool = field(default=True, repr=False)

    def __post_init__(self) -> None:
        for name in ("kp", "ki", "kd"):
            v = np.asarray(getattr(self, name), dtype=float)
            if not np.all(np.isfinite(v)):
                raise ValueError(f"PID.{name} must be finite, got {getattr(self, name)!r}")
        if not (self.dt > 0 and np.isfinite(self.dt)):
            raise ValueError(f"PID.dt must be a positive number of seconds, got {self.dt!r}")
        if not (self.derivative_tau >= 0 and np.isfinite(self.derivative_tau)):
            raise ValueError(f"PID.derivative_tau must be ≥ 0 s, got {self.derivative_tau!r}")
        if not self.u_max > 0:
            raise ValueError(f"PID.u_max must be > 0, got {self.u_max!r}")

    def reset(self, batch: int = 1) -> None:
        """Clear the integrator and the derivative filter for ``batch`` plants."""
        self._integral = np.zeros(batch)
        self._e_prev = np.zeros(batch)
        self._d = np.zeros(batch)
        self._first = True

    def __call__(self, e: np.ndarray) -> np.ndarray:
        """Command float[B] for the errors e = y_d − y [m], float[B] (saturated to ±u_max)."""
        e = np.asarray(e, dtype=float)
        if self._integral.shape != e.shape:
            self.reset(e.shape[0])
        if self._first:
            self._e_prev = e.copy()
            self._first = False
        a = self.derivative_tau / (self.derivative_tau + self.dt)
        self._d = a * self._d + (1.0 - a) * (e - self._e_prev) / self.dt
        self._e_prev = e.copy()
        u_unsat = self.kp * e + self.ki * (self._integral + e * self.dt) + self.kd * self._d
        u = np.clip(u_unsat, -self.u_max, self.u_max)
        # anti-windup: integrate unless saturated and the error drives further into saturation
        wind = (u != u_unsat) & (np.sign(e) == np.sign(u_unsat))
        self._integral = np.where(wind, self._integral, self._integral + e * self.dt)
        return u
