"""Where a method's tracking error sits: repeatable or not, which frequencies, which moments.

For a run's trials k = 1…K (the same learning state or consecutive ones) with true-position
errors e_k(t) = y_d(t) − x_p(t) over samples 1…N:

* **repeatable part** r(t) = mean_k e_k(t), what a learner could still remove by learning;
  **non-repeatable part** e_k − r (noise, disturbances, trial-to-trial changes of the learner and
  of the plant). Pooled over the K trials, RMS² = RMS²(r) + mean_k RMS²(e_k − r); r keeps 1/K of
  the non-repeatable variance (K = 5: a fifth).
* **trial-to-trial variation**: the RMS of e_k − e_{k−1} over consecutive trials, / √2 (the
  spread of one trial about the next while learning goes on).
* **replica spread** (:func:`replica_spread`): R copies of the *same* learning state run one
  more trial with different noise; the RMS over time of the standard deviation across replicas.
  It is what a trial varies by when nothing about the learner changes (noise, and the plant's
  sensitivity to it at stick-slip bifurcations).
* **band split** of the repeatable energy: below :data:`BAND_EDGES_HZ` [0] (2 Hz: the passband of
  W* at level 8 and 1 kHz, fs/2⁹), between the edges (2–10 Hz: up to about the ZN loop's learning
  bandwidth, 8.6 Hz on the default plant) and above (> 10 Hz: the closed-loop resonance, ~11 Hz);
* **time windows**: the start-up (first 0.5 s), the reference's velocity reversals (50 ms before
  to 250 ms after each: the piston sticks, then rings) and the rest; the share of the repeatable
  energy in each;
* **command effort**: the RMS of u and its RMS above 50 Hz (where a chattering loop shows).

:func:`diagnose` computes these; ``pneumatic-servo diagnose`` (:mod:`agents.bench.diagnose`)
runs a method on a task and writes them with a plot; the benchmark table carries the
repeatable / non-repeatable split and the effort of its last trials.
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from agents.core.agent import EpisodicAgent, TrialRecord, rollout, trial_seeds

__all__ = [
    "BAND_EDGES_HZ",
    "HIGH_HZ",
    "Diagnosis",
    "command_above_high",
    "diagnose",
    "diagnose_records",
    "replica_spread",
    "reversal_times",
    "reversal_windows",
]

#: edges of the band split [Hz] (see the module docstring)
BAND_EDGES_HZ = (2.0, 10.0)
#: the effort's high-frequency part starts here [Hz]
HIGH_HZ = 50.0
#: start-up window [s]; reversal window: this long before and after a reversal [s]
STARTUP_S = 0.5
REVERSAL_BEFORE_S, REVERSAL_AFTER_S = 0.05, 0.25


@dataclass(frozen=True)
class Diagnosis:
    """What :func:`diagnose` finds; RMS values in m (command: unitless), fractions sum to 1.

    Attributes:
        trials: how many trials K were pooled.
        rms_m: RMS of all K errors pooled.
        repeatable_rms_m, nonrepeatable_rms_m: the split (see the module docstring).
        trial_to_trial_rms_m: RMS(e_k − e_{k−1}) / √2 (None for K = 1).
        bands: share of the repeatable energy below, between and above the band edges.
        windows: share of the repeatable energy in the start-up, reversal and other samples.
        u_rms, u_rms_above_high: the command's RMS, and its RMS above :data:`HIGH_HZ`.
        replica_spread_rms_m: from :func:`replica_spread`, when it was run (else None).
    """

    trials: int
    rms_m: float
    repeatable_rms_m: float
    nonrepeatable_rms_m: float
    trial_to_trial_rms_m: float | None
    bands: dict[str, float]
    windows: dict[str, float]
    u_rms: float
    u_rms_above_high: float
    replica_spread_rms_m: float | None = None

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def _band_names(edges: Sequence[float]) -> list[str]:
    lo, hi = edges
    return [f"below {lo:g} Hz", f"{lo:g}-{hi:g} Hz", f"above {hi:g} Hz"]


def command_above_high(u: np.ndarray, dt: float) -> float:
    """The RMS of the command's part above :data:`HIGH_HZ` (its chatter), pooled over trials.

    Args:
        u: float[k, n] (or float[n]) the commands of k trials of n samples [-].
        dt: the sample time [s].

    Returns:
        The RMS [-] of the spectrum above :data:`HIGH_HZ` (Parseval, per trial's FFT).
    """
    u = np.atleast_2d(np.asarray(u, dtype=float))
    k, n = u.shape
    uspec = np.abs(np.fft.rfft(u, axis=1)) ** 2
    fu = np.fft.rfftfreq(n, dt)
    # Parseval for the one-sided spectrum: bins other than DC and Nyquist count twice
    weight = np.full(fu.size, 2.0)
    weight[0] = 1.0
    if n % 2 == 0:
        weight[-1] = 1.0
    return float(np.sqrt(np.sum(uspec[:, fu > HIGH_HZ] * weight[fu > HIGH_HZ]) / (k * n * n)))


def reversal_windows(y_ref: np.ndarray, dt: float) -> np.ndarray:
    """bool[N] over samples 1…N: within the start-up or a reversal window of ``y_ref``
    (float64[N+1]); reversals are sign changes of the reference velocity (holds skipped).

    Args:
        y_ref: float64[N+1] reference [m].
        dt: sample time [s].

    Returns:
        bool[N], True for the samples 1…N within a reversal window (the start-up window is
        the caller's: it is not marked here).
    """
    n = y_ref.size - 1
    t = np.arange(1, n + 1) * dt
    mask = np.zeros(n, dtype=bool)
    for tr in reversal_times(y_ref, dt):
        mask |= (t >= tr - REVERSAL_BEFORE_S) & (t <= tr + REVERSAL_AFTER_S)
    return mask


def reversal_times(y_ref: np.ndarray, dt: float) -> np.ndarray:
    """The times [s] of the reference's velocity reversals: sign changes of its difference,
    holds (no motion) skipped, so a move, a hold and a move back is one reversal.

    Args:
        y_ref: float64[N+1] reference [m].
        dt: sample time [s].

    Returns:
        float64[R], the reversal times i·dt, i the first sample of the difference after the
        sign changed.
    """
    v = np.diff(np.asarray(y_ref, dtype=float))
    moving = np.flatnonzero(np.abs(v) > 1e-12)
    sign = np.sign(v[moving])
    flips = moving[1:][sign[1:] != sign[:-1]]
    return flips * dt


def diagnose(
    y_ref: np.ndarray,
    errors: np.ndarray,
    u: np.ndarray,
    dt: float,
    *,
    edges: Sequence[float] = BAND_EDGES_HZ,
) -> Diagnosis:
    """Diagnose K trials: ``y_ref`` float64[N+1] [m], ``errors`` the true errors y_d − x_p
    float64[K, N+1] [m] (sample 0 is ignored), ``u`` the commands float64[K, N], ``dt`` [s].

    Args:
        y_ref: float64[N+1] reference [m].
        errors: float64[K, N+1] true errors y_d − x_p [m] of the K trials.
        u: float64[K, N] commands [-] of the K trials.
        dt: sample time [s].
        edges: the two edges of the band split [Hz].

    Returns:
        The :class:`Diagnosis`.

    Raises:
        ValueError: the shapes of ``errors``, ``u`` and ``y_ref`` do not match.
    """
    e = np.asarray(errors, dtype=float)[:, 1:]
    u = np.asarray(u, dtype=float)
    k, n = e.shape
    if u.shape != (k, n) or y_ref.shape != (n + 1,):
        raise ValueError(
            f"shapes do not match: errors {errors.shape}, u {u.shape}, y_ref {y_ref.shape}"
        )
    r = e.mean(axis=0)
    rest = e - r
    step = None if k < 2 else float(np.sqrt(np.mean(np.diff(e, axis=0) ** 2) / 2.0))
    spec = np.abs(np.fft.rfft(r)) ** 2
    f = np.fft.rfftfreq(n, dt)
    total = float(spec.sum()) or 1.0
    lo, hi = edges
    bands = dict(
        zip(
            _band_names(edges),
            [
                float(spec[f < lo].sum() / total),
                float(spec[(f >= lo) & (f < hi)].sum() / total),
                float(spec[f >= hi].sum() / total),
            ],
            strict=True,
        )
    )
    t = np.arange(1, n + 1) * dt
    startup = t < STARTUP_S
    reversal = reversal_windows(y_ref, dt) & ~startup
    energy = r**2
    e_total = float(energy.sum()) or 1.0
    windows = {
        f"start-up (< {STARTUP_S:g} s)": float(energy[startup].sum() / e_total),
        "reversals": float(energy[reversal].sum() / e_total),
        "elsewhere": float(energy[~startup & ~reversal].sum() / e_total),
    }
    high = command_above_high(u, dt)
    return Diagnosis(
        trials=k,
        rms_m=float(np.sqrt(np.mean(e**2))),
        repeatable_rms_m=float(np.sqrt(np.mean(r**2))),
        nonrepeatable_rms_m=float(np.sqrt(np.mean(rest**2))),
        trial_to_trial_rms_m=step,
        bands=bands,
        windows=windows,
        u_rms=float(np.sqrt(np.mean(u**2))),
        u_rms_above_high=high,
    )


def diagnose_records(records: Sequence[TrialRecord], plant: int = 0) -> Diagnosis:
    """:func:`diagnose` of plant ``plant`` over the trials ``records`` (one env's trials).

    Args:
        records: the trials, at least one, of one reference and sample time.
        plant: the index of the plant in the records' batch.

    Returns:
        The :class:`Diagnosis`.

    Raises:
        ValueError: ``records`` is empty.
    """
    if not records:
        raise ValueError("diagnose_records needs at least one trial")
    y_ref = records[0].y_ref
    dt = float(records[0].t[1] - records[0].t[0])
    errors = np.stack([y_ref - rec.y_true[plant] for rec in records])
    u = np.stack([rec.u[plant] for rec in records])
    return diagnose(y_ref, errors, u, dt)


def _replicate(agent: EpisodicAgent, replicas: int) -> EpisodicAgent:
    """A copy of ``agent`` whose per-plant state (a learned profile ``u_l`` float[1, N]) is
    repeated for ``replicas`` plants."""
    twin = copy.deepcopy(agent)
    u_l = getattr(twin, "u_l", None)
    if isinstance(u_l, np.ndarray) and u_l.ndim == 2:
        if u_l.shape[0] != 1:
            raise ValueError("replica_spread needs an agent of one plant")
        twin.u_l = np.repeat(u_l, replicas, axis=0)  # type: ignore[attr-defined]
    return twin


def replica_spread(
    agent: EpisodicAgent, task: Any, replicas: int, seed: int, trial: int
) -> tuple[float, np.ndarray]:
    """Run ``replicas`` copies of ``agent``'s current learning state for one trial of ``task``
    (a TrialConfig) with different noise; returns (the RMS over time of the across-replica std
    of the true error [m], that std float64[N] [m]). Nothing is learned from these trials.

    Args:
        agent: the agent of one plant (a learned profile ``u_l`` float[1, N] is repeated for
            every replica); it is copied, not changed.
        task: the :class:`~pneumatic_gym.config.TrialConfig` to run.
        replicas: the number of copies R, ≥ 2.
        seed: the base seed of the replicas' noise.
        trial: the 1-based number the trial gets (part of the seeds' key).

    Returns:
        (RMS over time of the std [m], the std float64[N] [m]).

    Raises:
        ValueError: ``replicas`` < 2, or the agent holds a profile of more than one plant.
    """
    if replicas < 2:
        raise ValueError(f"replicas must be ≥ 2, got {replicas!r}")
    twin = _replicate(agent, replicas)
    seeds = trial_seeds(seed, 1, replicas, 0x5EED, trial)
    rec = rollout(task, twin, 1, batch=replicas, seed=seeds, keep="all", start_trial=trial)
    rec = rec.records[0]
    e = rec.y_ref[None, 1:] - rec.y_true[:, 1:]
    sd = e.std(axis=0, ddof=1)
    return float(np.sqrt(np.mean(sd**2))), sd
