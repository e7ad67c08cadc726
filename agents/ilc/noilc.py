"""Norm-optimal ILC (Amann, Owens & Rogers 1996) on an identified lifted model of the loop.

The textbook model-based ILC, as an anchor for the model-free learners. No maintained Python
library provides it, so it is written here (about fifty lines of linear algebra on scipy).

**Model.** The closed loop from the learned feedforward u^l to the position, around the trial's
trajectory, as a finite impulse response h (M taps) identified from two trials of the loop: one
with u^l = 0 and one with a small pseudo-random binary feedforward (amplitude ``probe``, held
for ``hold`` samples), with their own noise (:func:`identify_response`; both trials count as
env steps).
Lifted over a trial of N samples, G[i, j] = h[i − j] (i ≥ j) maps u^l(0…N−1) to y(1…N).

**Update.** With the measured error e_k(1…N) and a relative weight r,

    u^l_{k+1} = Q[u^l_k + (GᵀG + w I)⁻¹ Gᵀ e_k],   w = r·σ̂²,  σ̂ = max_f |H(f)|,

the minimizer of ‖e_{k+1}‖² + w‖u^l_{k+1} − u^l_k‖² for the model e_{k+1} = e_k − G Δu; Q is
an optional zero-phase Butterworth low-pass (``cutoff`` > 0 Hz), else the identity.

**Units.** u^l is in the loop's feedforward units: the valve command on a loop without an inner
loop, the actuator's units (a force [N]) on one with (the force and observer loops); the
identification probes in the same units, through the same inner loop.

**Decreasing gain** (``decay`` = k₀ > 0): the step of trial k is scaled by β_k = min(1, k₀/k),

    u^l_{k+1} = Q[u^l_k + β_k (GᵀG + w I)⁻¹ Gᵀ e_k],

the stochastic-approximation schedule of ILC under trial-varying noise (Σβ_k diverges, Σβ_k²
converges): the first k₀ trials learn at full step, then each trial's measurement noise enters
the profile with a shrinking weight, so the profile averages the noise of many trials instead
of replaying the last one.

That form scales the step but not the Q-filter, which still shrinks the whole profile every
trial: the profile it settles on carries a band-edge error that grows as 1/β_k. With
``decay_on`` ``"update"`` the schedule relaxes the whole constant-gain update instead,

    u^l_{k+1} = u^l_k + β_k (Q[u^l_k + (GᵀG + w I)⁻¹ Gᵀ e_k] − u^l_k),

so the profile settles where the constant-gain law does (β_k = 1 is the same law) while each
trial's noise still enters with weight β_k. Filtering only the step (u^l_k + Q[β_k Δu]) is
not offered: without the filter's shrinking, the bands where the model is wrong grow
(scratch runs on the default task).

**Convergence.** For the model itself, e_{k+1} = (I − G L) e_k with L = (GᵀG + wI)⁻¹Gᵀ; the
eigenvalues of I − G L are w/(σ_i² + w) ∈ (0, 1], so ‖e‖ decreases monotonically in every
trial (strictly where σ_i > 0), faster for small r. For the true plant G₀ the same holds if
‖I − G₀ L‖₂ < 1, which a model error (and the stick-slip, which no linear lifted model can
represent) may violate: larger r and a Q-filter trade speed for that margin. The nonlinear
plant is expected to stall where stick dominates (the reversals): ``pneumatic-servo diagnose
--method noilc`` measures where.
"""

from __future__ import annotations

import copy
from typing import Any

import numpy as np
from scipy import linalg
from scipy.signal import butter, filtfilt

from agents.core.agent import Actuator, Feedback, rollout, trial_seeds
from agents.core.rig import as_rig
from agents.ilc.law import FeedbackILCAgent, FixedFeedforward

__all__ = ["NOILCAgent", "identify_response", "lifted"]

#: trial-seed key of the identification trials (distinct from tuning and evaluation keys)
ID_SEED_KEY = 0x1D


def lifted(h: np.ndarray, n: int) -> np.ndarray:
    """The lower-triangular Toeplitz matrix float64[n, n] of the impulse response h.

    Args:
        h: float[M] impulse response (taps beyond n are dropped).
        n: the size n of the matrix (the samples of a trial).

    Returns:
        float64[n, n] with [i, j] = h[i − j] for i ≥ j, else 0.
    """
    col = np.zeros(n)
    m = min(h.size, n)
    col[:m] = h[:m]
    return linalg.toeplitz(col, np.zeros(n))


def identify_response(
    task: Any,
    feedback: Feedback,
    *,
    taps: int,
    probe: float,
    hold: int,
    seed: int,
    actuator: Actuator | None = None,
    u_max: float = 1.0,
) -> tuple[np.ndarray, int]:
    """Identify the loop's impulse response h float64[taps] from u^l to the measured position
    on ``task`` (a rig): two trials in one vector env (u^l = 0 and a PRBS of amplitude
    ``probe`` held ``hold`` samples), each with its own noise; least squares with a small ridge.
    Returns (h, env steps).

    Args:
        task: the :class:`~agents.core.rig.Rig` (or trial configuration) to identify on.
        feedback: the loop's feedback law, for 2 plants.
        taps: the length M of h [samples].
        probe: the PRBS amplitude, in the loop's feedforward units (valve command, or the
            actuator's units: a force [N] for the force loop), in (0, ``u_max``].
        hold: samples each PRBS level is held [samples], ≥ 1.
        seed: the seed of the PRBS and the trials' noise.
        actuator: the loop's inner loop for 2 plants, or None (u^l is the valve command).
        u_max: the bound of the loop's feedforward (its units).

    Returns:
        (h float64[taps] [m per feedforward unit], env steps).

    Raises:
        ValueError: ``probe`` outside (0, ``u_max``].
    """
    if not 0.0 < probe <= u_max:
        raise ValueError(f"noilc_probe must be in (0, {u_max:g}] (the loop's units), got {probe!r}")

    task = as_rig(task)
    n = task.n_steps
    rng = np.random.default_rng([seed, ID_SEED_KEY])
    levels = rng.choice([-1.0, 1.0], size=-(-n // hold))
    prbs = probe * np.repeat(levels, hold)[:n]
    u_l = np.stack([np.zeros(n), prbs])
    seeds = trial_seeds(seed, 1, 2, ID_SEED_KEY)
    agent = FixedFeedforward(feedback, u_l, actuator=actuator, u_max=u_max)
    hist = rollout(task, agent, 1, batch=2, seed=seeds, keep="all")
    rec = hist.records[0]
    dy = rec.y_meas[1, 1:] - rec.y_meas[0, 1:]
    x = lifted(prbs, n)[:, :taps]  # x[t, j] = prbs[t - j]: y(t+1) from u(t - j)
    gram = x.T @ x
    ridge = 1e-6 * np.trace(gram) / taps
    h = linalg.solve(gram + ridge * np.eye(taps), x.T @ dy, assume_a="pos")
    return h, hist.env_steps


class NOILCAgent(FeedbackILCAgent):
    """Norm-optimal ILC on ``feedback`` (see the module docstring).

    Args:
        feedback: the loop's feedback law (every trial, trial 1 too unless ``first_trial``).
        h: the identified impulse response float[M] (from :func:`identify_response`).
        weight: the relative weight r (scalar, or float[B]: one per plant), > 0.
        cutoff: Q-filter cut-off [Hz] (0: no Q-filter), below 1/(2 dt).
        dt: sample time [s].
        first_trial: an optional start-up law of trial 1 (default: ``feedback``).
        decay: k₀ of the decreasing gain β_k = min(1, k₀/k) [trials], ≥ 0 (0: β_k = 1).
        decay_on: what β_k scales: ``"step"`` (the learning step, inside the Q-filter) or
            ``"update"`` (the whole constant-gain update, Q-filter included).
        kwargs: :class:`~agents.ilc.law.FeedbackILCAgent`'s other keywords (``u_max``,
            ``actuator``).

    Raises:
        ValueError: an ``h`` that is not a finite nonzero 1-D array, a ``weight`` ≤ 0, a
            ``cutoff`` outside [0, 1/(2 dt)), a ``decay`` < 0, or an unknown ``decay_on``.
    """

    name = "NOILC"

    def __init__(
        self,
        feedback: Feedback,
        *,
        h: np.ndarray,
        weight: float | np.ndarray,
        cutoff: float = 0.0,
        dt: float = 1.0e-3,
        first_trial: Feedback | None = None,
        decay: int = 0,
        decay_on: str = "step",
        **kwargs: Any,
    ) -> None:
        super().__init__(feedback, first_trial=first_trial, **kwargs)
        if decay < 0:
            raise ValueError(f"decay must be ≥ 0 trials, got {decay!r}")
        if decay_on not in ("step", "update"):
            raise ValueError(f"decay_on must be 'step' or 'update', got {decay_on!r}")
        self.decay_on = decay_on
        self.decay = int(decay)
        self.h = np.asarray(h, dtype=float)
        self.weight = np.atleast_1d(np.asarray(weight, dtype=float))
        if self.h.ndim != 1 or not np.all(np.isfinite(self.h)) or not self.h.any():
            raise ValueError("h must be a finite, nonzero 1-D impulse response")
        if np.any(~np.isfinite(self.weight)) or np.any(self.weight <= 0):
            raise ValueError(f"weight must be > 0, got {weight!r}")
        if not 0.0 <= cutoff < 0.5 / dt:
            raise ValueError(f"cutoff must be in [0, {0.5 / dt}) Hz, got {cutoff!r}")
        self.cutoff, self.dt = float(cutoff), float(dt)
        self._factors: dict[tuple[int, float], Any] = {}
        self._gt: np.ndarray | None = None
        self._gtg: np.ndarray | None = None

    def __getstate__(self) -> dict[str, Any]:  # the factorizations are rebuilt on demand
        state = self.__dict__.copy()
        state["_factors"], state["_gt"], state["_gtg"] = {}, None, None
        return state

    def __deepcopy__(self, memo: dict[int, Any]) -> NOILCAgent:

        twin = NOILCAgent.__new__(NOILCAgent)
        for k, v in self.__dict__.items():
            # the factorizations depend only on h, n and the weight: share them
            shared = k in ("_factors", "_gt", "_gtg")
            twin.__dict__[k] = v if shared else copy.deepcopy(v, memo)
        return twin

    def share_model(self, other: NOILCAgent) -> None:
        """Reuse ``other``'s lifted matrices (the same model h: they depend on nothing else).

        Args:
            other: a NOILC agent built with the same ``h``.
        """
        if other.h.shape != self.h.shape or not np.array_equal(other.h, self.h):
            raise ValueError("share_model needs an agent with the same impulse response h")
        self._gt, self._gtg = other._gt, other._gtg

    @property
    def sigma(self) -> float:
        """σ̂ = max_f |H(f)|, the model's largest gain (an upper bound of its singular values)."""
        return float(np.abs(np.fft.rfft(self.h, 8 * max(self.h.size, 1024))).max())

    def _factor(self, n: int, w_rel: float) -> tuple[Any, np.ndarray]:
        if self._gt is None or self._gt.shape[0] != n:
            self._gt = lifted(self.h, n).T
            self._gtg = self._gt @ self._gt.T
            self._factors = {}
        key = (n, w_rel)
        if key not in self._factors:
            a = self._gtg.copy()  # type: ignore[union-attr]
            a[np.diag_indices(n)] += w_rel * self.sigma**2
            self._factors[key] = linalg.cho_factor(a, overwrite_a=True)
        return self._factors[key], self._gt

    def step_scale(self, trial: int) -> float:
        """β_k of the decreasing gain for the update after trial ``trial`` (1-based).

        Args:
            trial: the trial k just run, ≥ 1.

        Returns:
            min(1, k₀/k), or 1 without a decay.
        """
        return 1.0 if self.decay == 0 else min(1.0, self.decay / max(trial, 1))

    def update(self, u_l: np.ndarray, u_f: np.ndarray, e: np.ndarray) -> np.ndarray:
        b, n = u_l.shape
        beta = self.step_scale(self.trials_done + 1)
        weights = np.broadcast_to(self.weight, (b,))
        inner = 1.0 if self.decay_on == "update" else beta  # β inside or outside Q
        out = np.empty_like(u_l)
        for w_rel in np.unique(weights):
            rows = np.flatnonzero(weights == w_rel)
            factor, gt = self._factor(n, float(w_rel))
            du = linalg.cho_solve(factor, gt @ e[rows, 1:].T).T
            out[rows] = u_l[rows] + inner * du
        if self.cutoff > 0.0:
            num, den = butter(2, self.cutoff, fs=1.0 / self.dt)
            out = filtfilt(num, den, out, axis=1, method="gust")
        if self.decay_on == "update":
            out = u_l + beta * (out - u_l)
        return out
