"""The paper's wavelet-based ILC with fuzzy PD feedback (section 3, eq.(4)-(6)).

    u_k = u_k^l + u_k^f                                   eq.(4)
    u_k^l = u_{k-1}^l + α W*(u_{k-1}^f)                   eq.(5)
    u_k^f = f(e_k, Δe_k)  (fuzzy PD, Table 1)             eq.(6), (19)-(21)

W* is :func:`agents.wavelet.lowpass`: it keeps the level-n approximation A_n of a wavelet
decomposition of the previous trial's feedback effort (paper §4: n = 8). eq.(8) as printed,
A_n + Σ D_j, is the identity; the paper's §4 reconstructs "the low frequency part" only, which is
what is implemented.

Trial 1 (paper §3, Remarks 4-5): the GA runs a Ziegler-Nichols PID in trial 1 so that every
individual starts from the same RMS; once the rules are chosen the paper switches to the fuzzy
PD. :meth:`WILCAgent.from_env` defaults to the ZN-PID in trial 1 (``first_trial="pid"``, the
GA's setting and the issue's example); ``first_trial="fuzzy"`` runs the fuzzy PD from trial 1.
Either way the trial-1 output is u_1^f and seeds u_2^l = α W*(u_1^f).

Normalization of the fuzzy PD (our choice; the paper does not state its universes): E_max and
ΔE_max are set so that the paper's GA-best chromosome eq.(24), linearized at the origin, has the
ZN PD gains of the plant, K_P = 0.6 K_u and K_D = 0.075 K_u T_u. The GA then searches
chromosomes relative to a loop that is known to be stable on this plant.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Literal

import gymnasium as gym
import numpy as np

from agents.fuzzy_pd import PAPER_CHROMOSOME, FuzzyPD
from agents.ilc import Feedback, FeedbackILCAgent
from agents.pid import PID, ZNResult, ziegler_nichols
from agents.wavelet import lowpass

__all__ = ["FuzzyFeedback", "WILCAgent", "fuzzy_for_plant", "plant_kwargs"]

#: W*'s boundary handling in the learning loop: the wavelet module's default. Edge errors
#: accumulate over trials, so the mode was also measured in closed loop (WILC, paper chromosome
#: with ZN normalization, ZN-PID trial 1, α = 1, level 8, default task, mean of 3 seeds; RMS of
#: the true position [mm], best trial / mean of trials 9-12):
#:
#: ===========  =============  ==========  =============  ==========  ===========
#: transform    slope-reflect  odd-pad     symmetric      periodiz.   smooth
#: ===========  =============  ==========  =============  ==========  ===========
#: swt          0.877 / 0.881  0.871/0.876 0.876 / 0.887  0.916/0.926 1.05 / 1.58
#: dwt          0.920 / 0.989  0.907/0.932 0.915 / 0.931  0.928/0.933 1.09 / 2.58
#: ===========  =============  ==========  =============  ==========  ===========
#:
#: 'smooth' (linear extrapolation at the ends) makes the learned profile drift at the trial ends
#: and the learning curve climb again; the reflecting extensions on the stationary transform are
#: best and within 1 % of each other (3 seeds cannot separate them).
WILC_MODE = "slope-reflect"


class FuzzyFeedback:
    """A :class:`FuzzyPD` on (e, Δe) as a per-step feedback law on e (Δe = e_t − e_{t−1},
    0 at the first sample of a trial)."""

    def __init__(self, fuzzy: FuzzyPD) -> None:
        self.fuzzy = fuzzy
        self._prev: np.ndarray | None = None

    def reset(self, batch: int) -> None:
        self._prev = None

    def __call__(self, e: np.ndarray) -> np.ndarray:
        e = np.asarray(e, dtype=float)
        de = np.zeros_like(e) if self._prev is None else e - self._prev
        self._prev = e.copy()
        return self.fuzzy(e, de)


def plant_kwargs(env: gym.Env | gym.vector.VectorEnv) -> dict[str, Any]:
    """Constructor kwargs of the nominal plant behind a PneumaticServo env (single or vector),
    without the reference (tuners set their own)."""
    base = env.unwrapped
    kw = dict(getattr(base, "env_kwargs", {}))
    nominal = base.nominal_params
    kw["params"] = nominal[0] if isinstance(nominal, list) else nominal
    for key in ("reference", "reference_kwargs", "duration"):
        kw.pop(key, None)
    return kw


def fuzzy_for_plant(
    zn: ZNResult, chromosome: np.ndarray = PAPER_CHROMOSOME, *, dt: float = 1.0e-3
) -> FuzzyPD:
    """A :class:`FuzzyPD` with ``chromosome`` whose normalization E_max, ΔE_max makes the paper
    chromosome eq.(24) match the ZN PD gains K_P = 0.6 K_u [1/m], K_D = 0.075 K_u T_u [s/m]
    at the origin."""
    ref = FuzzyPD(PAPER_CHROMOSOME)
    kp0, kd0 = ref.effective_gains()  # per unit normalization (e_max, de_max) of the defaults
    kd_sample = zn.kd / dt  # s/m -> per (m per sample)
    e_max = ref.e_max * float(kp0) / zn.kp
    de_max = ref.de_max * float(kd0) / kd_sample
    return FuzzyPD(chromosome, e_max=e_max, de_max=de_max)


class WILCAgent(FeedbackILCAgent):
    """WILC + fuzzy PD (eq.(4)-(6)), batch-first: ``fuzzy`` may hold one chromosome or B (a GA
    population) and ``alpha`` may be a scalar or float[B] (an α sweep in one run).

    Args:
        fuzzy: the feedback :class:`FuzzyPD`.
        alpha: learning gain α of eq.(5), 0 < α < 2 (Lemma 2).
        first_trial: feedback of trial 1 (e.g. a ZN :class:`PID`); None = the fuzzy PD.
        wavelet, level, mode: W* (paper: 8 levels; ``mode`` see :data:`WILC_MODE`).
    """

    name = "WILC+fuzzy PD"

    def __init__(
        self,
        fuzzy: FuzzyPD,
        *,
        alpha: float | np.ndarray = 1.0,
        first_trial: Feedback | None = None,
        wavelet: str = "db4",
        level: int = 8,
        mode: str = WILC_MODE,
    ) -> None:
        super().__init__(FuzzyFeedback(fuzzy), first_trial=first_trial)
        a = np.asarray(alpha, dtype=float)
        if not np.all(np.isfinite(a)) or np.any(a <= 0) or np.any(a >= 2):
            raise ValueError(f"alpha must be in (0, 2) (Lemma 2), got {alpha!r}")
        self.fuzzy = fuzzy
        self.alpha = a
        self.wavelet, self.level, self.mode = wavelet, int(level), mode

    def begin_trial(self, batch: int, n_steps: int, dt: float) -> None:
        if self.trials_done == 0:  # W* settings vs the trial length: fail before the trial
            lowpass(np.zeros(n_steps), wavelet=self.wavelet, level=self.level, mode=self.mode)
        super().begin_trial(batch, n_steps, dt)

    def update(self, u_l: np.ndarray, u_f: np.ndarray, e: np.ndarray) -> np.ndarray:
        a = self.alpha.reshape(-1, 1) if self.alpha.ndim else self.alpha
        w = lowpass(u_f, wavelet=self.wavelet, level=self.level, mode=self.mode)
        return u_l + a * w  # eq.(5)

    @classmethod
    def from_env(
        cls,
        env: gym.Env | gym.vector.VectorEnv,
        *,
        alpha: float | np.ndarray = 1.0,
        chromosome: np.ndarray = PAPER_CHROMOSOME,
        first_trial: Literal["pid", "fuzzy"] = "pid",
        zn: ZNResult | None = None,
        **kwargs: Any,
    ) -> WILCAgent:
        """Build the agent for ``env``'s plant: ZN-tune it (unless ``zn`` is given), normalize
        the fuzzy PD from the ZN gains (:func:`fuzzy_for_plant`), ZN-PID in trial 1 by default.
        The tuning's env steps are in ``agent.zn.env_steps``."""
        if first_trial not in ("pid", "fuzzy"):
            raise ValueError(f"first_trial must be 'pid' or 'fuzzy', got {first_trial!r}")
        dt = float(env.unwrapped.dt)
        zn = zn if zn is not None else ziegler_nichols(plant_kwargs(env))
        fuzzy = fuzzy_for_plant(zn, chromosome, dt=dt)
        first = PID(zn.kp, zn.ki, zn.kd, dt=dt) if first_trial == "pid" else None
        agent = cls(fuzzy, alpha=alpha, first_trial=first, **kwargs)
        agent.zn = zn
        return agent

    zn: ZNResult | None = None

    def describe(self) -> Mapping[str, Any]:
        """Parameters for results files."""
        return {
            "alpha": self.alpha.tolist(),
            "chromosome": self.fuzzy.chromosome.tolist(),
            "e_max": self.fuzzy.e_max,
            "de_max": self.fuzzy.de_max,
            "wavelet": self.wavelet,
            "level": self.level,
            "mode": self.mode,
            "first_trial": "pid" if self.first_trial is not None else "fuzzy",
        }
