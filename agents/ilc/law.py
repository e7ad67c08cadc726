"""Feedback ILC: a learned feedforward profile plus a feedback loop, updated between trials.

One mechanism serves the paper's WILC and the classical baselines (eq.(4)):

    u_k(t) = u_k^l(t) + u_k^f(t),    u^f = feedback(e),    u_{k+1}^l = update(u_k^l, u_k^f, e_k)

* :class:`PILCAgent`, P-type (Arimoto) ILC: u^l_{k+1}(t) = u^l_k(t) + γ e_k(t + δ).
* :class:`QILCAgent`, Q-filtered ILC: u^l_{k+1} = Q[u^l_k + γ e_k(· + δ)] with Q a zero-phase
  Butterworth low-pass (``scipy.signal.filtfilt``).
* :class:`agents.ilc.wilc.WILCAgent`: u^l_{k+1} = u^l_k + α W*(u^f_k) (eq.(5)).

e = y_d − y_meas is the measured error (what a controller sees); δ ≥ 0 samples of lead
compensates the plant's delay from command to position. The learned profile is kept inside
[-u_max, u_max], by default the command range [-1, 1] (a saturated valve cannot use more). All
arrays are batch-first.
"""

from __future__ import annotations

from abc import abstractmethod
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
from scipy.signal import butter, filtfilt

from agents.core.agent import Actuator, EpisodicAgent, Feedback, TrialRecord, rollout
from agents.core.rig import Rig, as_rig
from agents.ilc.configs import QILCConfig
from pneumatic_gym.config import TrialConfig

__all__ = [
    "FeedbackILCAgent",
    "FixedFeedforward",
    "PILCAgent",
    "QILCAgent",
    "ilc_agent",
    "lead_shift",
    "tune_ilc",
]


def lead_shift(e: np.ndarray, lead: int, n: int) -> np.ndarray:
    """e(t + lead) for t = 0…n-1 from e float[B, n+1] (held at its last value past the end).

    Args:
        e: float[B, n+1] errors [m] at samples 0…n.
        lead: the lead δ [samples], ≥ 0.
        n: the number of samples of the result.

    Returns:
        float[B, n] shifted errors [m].
    """
    idx = np.minimum(np.arange(n) + lead, e.shape[1] - 1)
    return e[:, idx]


class FeedbackILCAgent(EpisodicAgent):
    """u = u^l + u^f with a learned profile u^l float[B, N] and a feedback law (eq.(4)).

    Args:
        feedback: the feedback law of every trial (after the first, if ``first_trial`` is set):
            a :class:`~agents.core.agent.Feedback` on e, or a
            :class:`~agents.core.agent.MeasuringFeedback` that also reads the step's ``info``.
        first_trial: an optional different feedback law for trial 1 (e.g. a ZN-PID, paper
            Remark 4); its output is u_1^f and feeds the first update like any u^f.
        u_max: the learned profile is clipped to [-u_max, u_max].
        actuator: an optional inner loop (:class:`Actuator`) that turns u^l + u^f into the
            valve command; then u^l, u^f and ``u_max`` are in the actuator's units (a force
            [N] for the force loop) and the ILC learns the inner loop's reference.

    Raises:
        ValueError: ``u_max`` ≤ 0.
    """

    name = "feedback ILC"

    def __init__(
        self,
        feedback: Feedback,
        *,
        first_trial: Feedback | None = None,
        u_max: float = 1.0,
        actuator: Actuator | None = None,
    ) -> None:
        if not u_max > 0:
            raise ValueError(f"u_max must be > 0, got {u_max!r}")
        self.feedback = feedback
        self.first_trial = first_trial
        self.actuator = actuator
        self.u_max = float(u_max)
        self.u_l: np.ndarray | None = None
        self.trials_done = 0
        self._ctrl: Feedback = feedback
        self._reads_info = False
        self._uf = np.zeros((1, 0))
        self._ul_used = np.zeros((1, 0))
        self._k = 0

    def begin_trial(self, batch: int, n_steps: int, dt: float) -> None:
        if self.u_l is None or self.u_l.shape != (batch, n_steps):
            if self.u_l is not None and self.trials_done > 0:
                raise ValueError(
                    f"the learned profile has shape {self.u_l.shape}, the trial "
                    f"needs ({batch}, {n_steps}): same batch and trial length"
                )
            self.u_l = np.zeros((batch, n_steps))
        use_first = self.trials_done == 0 and self.first_trial is not None
        self._ctrl = self.first_trial if use_first else self.feedback  # type: ignore[assignment]
        self._ctrl.reset(batch)
        self._reads_info = bool(getattr(self._ctrl, "reads_info", False))
        if hasattr(self._ctrl, "dt"):
            self._ctrl.dt = dt  # type: ignore[attr-defined]
        if self.actuator is not None:
            self.actuator.reset(batch)
        self._uf = np.zeros((batch, n_steps))
        self._ul_used = self.u_l.copy()
        self._k = 0

    def act(
        self,
        obs: np.ndarray,
        info: Mapping[str, np.ndarray],
        extra: np.ndarray | None = None,
    ) -> np.ndarray:
        """The command float[B, 1] of this step: u^l + u^f, through the actuator if any.

        Args:
            obs: float32[B, 10] the env's observation.
            info: the env's info of the step (``y_ref``, ``y_meas``, the measured pressures).
            extra: float[B] added to the demand u^l + u^f before the actuator (a residual
                policy in the actuator's units), or None.
        """
        k = self._k
        e = np.asarray(info["y_ref"]) - np.asarray(info["y_meas"])
        uf = self._ctrl(e, info) if self._reads_info else self._ctrl(e)  # type: ignore[call-arg]
        self._uf[:, k] = uf
        self._k = k + 1
        demand = self._ul_used[:, k] + uf
        if extra is not None:
            demand = demand + extra
        if self.actuator is not None:
            return np.asarray(self.actuator(demand, info))[:, None]
        return demand[:, None]

    def efforts(self) -> dict[str, np.ndarray]:
        return {"u_l": self._ul_used, "u_f": self._uf}

    def end_trial(self, record: TrialRecord) -> None:
        assert self.u_l is not None
        new = self.update(self.u_l, self._uf, record.error)
        self.u_l = np.clip(new, -self.u_max, self.u_max)
        self.trials_done += 1

    @abstractmethod
    def update(self, u_l: np.ndarray, u_f: np.ndarray, e: np.ndarray) -> np.ndarray:
        """The next profile from u^l, u^f float[B, N] and the measured error e float[B, N+1].

        Args:
            u_l: float[B, N] the learned profile of the trial just run (command, or the
                actuator's units).
            u_f: float[B, N] the feedback part of that trial's commands (same units).
            e: float[B, N+1] its measured error y_d − y_meas [m].

        Returns:
            float[B, N] the next profile (clipped to ±u_max by the caller).
        """


def _gain(value: float | np.ndarray, name: str) -> np.ndarray:
    g = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(g)) or np.any(g < 0):
        raise ValueError(f"{name} must be finite and ≥ 0, got {value!r}")
    return g


class FixedFeedforward(FeedbackILCAgent):
    """A fixed feedforward u^l plus the feedback loop (nothing is learned).

    Args:
        feedback: the feedback law.
        u_l: float[B, N] the feedforward profile of B plants, or float[N] one profile that
            every plant of any batch gets (command, or the actuator's units).
        kwargs: :class:`FeedbackILCAgent`'s keywords (``first_trial``, ``u_max``,
            ``actuator``).

    Raises:
        ValueError: ``u_l`` is neither 1-D nor 2-D, or not finite.
    """

    name = "fixed feedforward"
    feedback_law = True

    def __init__(self, feedback: Feedback, u_l: np.ndarray, **kwargs: Any) -> None:
        super().__init__(feedback, **kwargs)
        profile = np.asarray(u_l, dtype=float)
        if profile.ndim not in (1, 2) or not np.all(np.isfinite(profile)):
            raise ValueError(f"u_l must be a finite float[N] or float[B, N], got {profile.shape}")
        self._shared = profile if profile.ndim == 1 else None
        self.u_l = profile[None] if profile.ndim == 1 else profile

    def begin_trial(self, batch: int, n_steps: int, dt: float) -> None:
        if self._shared is not None:  # one profile for every plant of the batch
            if self._shared.size != n_steps:
                raise ValueError(
                    f"the profile has {self._shared.size} samples, the trial {n_steps}"
                )
            self.u_l = np.repeat(self._shared[None], batch, axis=0)
        super().begin_trial(batch, n_steps, dt)

    def update(self, u_l: np.ndarray, u_f: np.ndarray, e: np.ndarray) -> np.ndarray:
        return u_l


class PILCAgent(FeedbackILCAgent):
    """P-type (Arimoto) ILC: u^l_{k+1}(t) = u^l_k(t) + γ e_k(t + δ).

    ``gamma`` [1/m] is a scalar or float[B]; ``lead`` δ in samples.

    Args:
        feedback: the feedback law.
        gamma: the learning gain γ [1/m] (command per metre of error; with an actuator, its
            units per metre), a scalar or float[B], ≥ 0.
        lead: the lead δ [samples], ≥ 0.
        first_trial: an optional different feedback law for trial 1.
        kwargs: :class:`FeedbackILCAgent`'s other keywords (``u_max``, ``actuator``).

    Raises:
        ValueError: a negative or non-finite ``gamma``, or ``lead`` < 0.
    """

    name = "P-ILC"

    def __init__(
        self,
        feedback: Feedback,
        *,
        gamma: float | np.ndarray,
        lead: int = 1,
        first_trial: Feedback | None = None,
        **kwargs: Any,
    ) -> None:
        super().__init__(feedback, first_trial=first_trial, **kwargs)
        self.gamma = _gain(gamma, "gamma")
        if lead < 0:
            raise ValueError(f"lead must be ≥ 0 samples, got {lead!r}")
        self.lead = int(lead)

    def update(self, u_l: np.ndarray, u_f: np.ndarray, e: np.ndarray) -> np.ndarray:
        g = self.gamma.reshape(-1, 1) if self.gamma.ndim else self.gamma
        return u_l + g * lead_shift(e, self.lead, u_l.shape[1])


class QILCAgent(FeedbackILCAgent):
    """Q-filtered ILC: u^l_{k+1} = Q[u^l_k + γ e_k(· + δ)], Q = zero-phase Butterworth low-pass
    of ``order`` and cut-off ``cutoff`` [Hz] (scalar or float[B]) applied with ``filtfilt``
    (Gustafsson's initial conditions, so the trial ends are not padded with made-up data).

    Args:
        feedback: the feedback law.
        gamma: the learning gain γ [1/m] (with an actuator, its units per metre), a scalar or
            float[B], ≥ 0.
        cutoff: the cut-off of Q [Hz], a scalar or float[B], in (0, 1/(2 dt)).
        dt: sample time [s]; must be the env's.
        order: the Butterworth order, ≥ 1.
        lead: the lead δ [samples], ≥ 0.
        first_trial: an optional different feedback law for trial 1.
        kwargs: :class:`FeedbackILCAgent`'s other keywords (``u_max``, ``actuator``).

    Raises:
        ValueError: a bad gain, cut-off, lead or order; at a trial, an env ``dt`` other than
            ``dt``.
    """

    name = "Q-ILC"

    def __init__(
        self,
        feedback: Feedback,
        *,
        gamma: float | np.ndarray,
        cutoff: float | np.ndarray,
        dt: float = 1.0e-3,
        order: int = 2,
        lead: int = 1,
        first_trial: Feedback | None = None,
        **kwargs: Any,
    ) -> None:
        super().__init__(feedback, first_trial=first_trial, **kwargs)
        self.gamma = _gain(gamma, "gamma")
        self.cutoff = _gain(cutoff, "cutoff")
        if np.any(self.cutoff <= 0) or np.any(self.cutoff >= 0.5 / dt):
            raise ValueError(f"cutoff must be in (0, {0.5 / dt}) Hz (Nyquist), got {cutoff!r}")
        if lead < 0 or order < 1:
            raise ValueError("lead must be ≥ 0 samples and order ≥ 1")
        self.lead, self.order, self.dt = int(lead), int(order), float(dt)

    def begin_trial(self, batch: int, n_steps: int, dt: float) -> None:
        if dt != self.dt:
            raise ValueError(
                f"QILCAgent was built for dt = {self.dt} s but the env runs at "
                f"dt = {dt} s: pass dt=env.unwrapped.dt"
            )
        super().begin_trial(batch, n_steps, dt)

    def update(self, u_l: np.ndarray, u_f: np.ndarray, e: np.ndarray) -> np.ndarray:
        b, n = u_l.shape
        g = np.broadcast_to(self.gamma, (b,))
        fc = np.broadcast_to(self.cutoff, (b,))
        raw = u_l + g[:, None] * lead_shift(e, self.lead, n)
        out = np.empty_like(raw)
        for i in range(b):
            num, den = butter(self.order, fc[i], fs=1.0 / self.dt)
            out[i] = filtfilt(num, den, raw[i], method="gust")  # Gustafsson: edge-matched
        return out


def ilc_agent(
    kind: str,
    feedback: Feedback,
    *,
    gamma: float | np.ndarray,
    lead: int,
    cutoff: float | np.ndarray = 0.0,
    dt: float = 1.0e-3,
    order: int = 2,
    first_trial: Feedback | None = None,
    **kwargs: Any,
) -> FeedbackILCAgent:
    """A P-ILC (``kind="p"``) or Q-ILC (``kind="q"``, with ``cutoff`` [Hz], ``dt`` [s] and
    ``order``): the one builder of :func:`tune_ilc`'s grid points and of the tuned agent.
    ``kwargs`` go to :class:`FeedbackILCAgent` (``actuator``, ``u_max``).

    Args:
        kind: ``"p"`` or ``"q"``.
        feedback: the feedback law.
        gamma: the learning gain γ [1/m], a scalar or float[B].
        lead: the lead δ [samples].
        cutoff: the Q-ILC's cut-off [Hz], a scalar or float[B] (not used by a P-ILC).
        dt: sample time [s] (the Q-ILC's filter).
        order: the Q-ILC's Butterworth order.
        first_trial: an optional different feedback law for trial 1.
        kwargs: :class:`FeedbackILCAgent`'s other keywords.

    Returns:
        The :class:`PILCAgent` or :class:`QILCAgent`.

    Raises:
        ValueError: an unknown ``kind``, or a bad setting.
    """
    if kind == "p":
        return PILCAgent(feedback, gamma=gamma, lead=lead, first_trial=first_trial, **kwargs)
    if kind == "q":
        return QILCAgent(
            feedback,
            gamma=gamma,
            cutoff=cutoff,
            lead=lead,
            dt=dt,
            order=order,
            first_trial=first_trial,
            **kwargs,
        )
    raise ValueError(f"kind must be 'p' or 'q', got {kind!r}")


def tune_ilc(
    kind: str,
    feedback_factory: Callable[[int], Feedback],
    task: Rig | TrialConfig | None = None,
    *,
    gammas: Sequence[float] | None = None,
    cutoffs: Sequence[float] | None = None,
    leads: Sequence[int] | None = None,
    order: int | None = None,
    trials: int | None = None,
    first_trial: Feedback | None = None,
    seed: int = 0,
    actuator_factory: Callable[[int], Actuator] | None = None,
    u_max: float = 1.0,
    select: int = 1,
) -> dict[str, Any]:
    """Grid-tune a P-ILC (``kind="p"``: γ × lead) or Q-ILC (``kind="q"``: γ × cut-off × lead)
    with a stated budget: every grid point runs ``trials`` trials of ``task`` (default: the
    default task), all points at once in one vector env; the point with the lowest RMS at the
    last trial (the mean of the last ``select`` trials) wins.

    ``feedback_factory(B)`` builds the feedback law for B plants (the same loop as the WILC's);
    ``actuator_factory(B)`` an inner loop (then γ is in the actuator's units per metre).
    Returns the best hyperparameters, its learning curve [m], the whole table and env steps.

    Args:
        kind: ``"p"`` or ``"q"``.
        feedback_factory: ``feedback_factory(B)`` makes the feedback law for B plants.
        task: the trial configuration; None: the default task.
        gammas: the learning gains γ of the grid [1/m]; None: ``QILCConfig``'s default (the
            one place the grid's defaults are written).
        cutoffs: the Q-ILC's cut-offs of the grid [Hz] (not used by a P-ILC); None: the
            configuration's default.
        leads: the leads δ of the grid [samples]; None: the configuration's default.
        order: the Q-ILC's Butterworth order; None: the configuration's default.
        trials: trials per grid point; None: the configuration's default.
        first_trial: an optional different feedback law for trial 1 of every point.
        seed: the seed of the trials.
        actuator_factory: ``actuator_factory(B)`` makes an inner loop for B plants; None: the
            profile is the valve command.
        u_max: bound of the learned profile (command, or the actuator's units).
        select: the last trials whose mean measured RMS ranks the points, in [1, trials].

    Returns:
        ``{"kind", "best"`` (``gamma``, ``cutoff``, ``lead``, ``rms_meas_final`` [m], and with
        ``select`` > 1 ``rms_meas_selected``, the ranked mean [m])``,
        "curve"`` (measured RMS [m] per trial of the best point)``, "table", "env_steps",
        "trials"}``. The grid is judged on what the position sensor reports (``rms_meas``).

    Raises:
        ValueError: an unknown ``kind``, an empty grid, or ``select`` outside [1, trials].
    """
    d = QILCConfig()
    gammas = d.ilc_gammas if gammas is None else gammas
    cutoffs = d.ilc_cutoffs if cutoffs is None else cutoffs
    leads = d.ilc_leads if leads is None else leads
    order = d.ilc_order if order is None else order
    trials = d.tune_trials if trials is None else trials

    if kind not in ("p", "q"):
        raise ValueError(f"kind must be 'p' or 'q', got {kind!r}")
    pts = (
        [(g, 0.0, ld) for g in gammas for ld in leads]
        if kind == "p"
        else [(g, c, ld) for g in gammas for c in cutoffs for ld in leads]
    )
    if not pts:
        raise ValueError("the grid is empty")
    if not 1 <= select <= trials:
        raise ValueError(f"select must be in [1, trials = {trials}], got {select!r}")
    grid = np.array(pts, dtype=float)
    rig = as_rig(task)
    venv_dt = rig.dt
    b = len(grid)
    rms = np.empty((trials, b))
    steps = 0
    for ld in sorted({int(x) for x in grid[:, 2]}):  # lead is per agent, gains per plant
        sel = np.flatnonzero(grid[:, 2] == ld)
        agent = ilc_agent(
            kind,
            feedback_factory(len(sel)),
            gamma=grid[sel, 0],
            cutoff=grid[sel, 1],
            lead=ld,
            dt=venv_dt,
            order=order,
            first_trial=first_trial,
            u_max=u_max,
            actuator=None if actuator_factory is None else actuator_factory(len(sel)),
        )
        hist = rollout(rig, agent, trials, batch=len(sel), seed=seed)
        rms[:, sel] = hist.rms_meas
        steps += hist.env_steps
    ranked = rms[-select:].mean(axis=0)
    best = int(np.argmin(ranked))
    names = ("gamma", "cutoff", "lead")
    table = [
        dict(zip(names, map(float, g), strict=True))
        | {"rms_meas_final": float(r)}
        | ({"rms_meas_selected": float(m)} if select > 1 else {})
        for g, r, m in zip(grid, rms[-1], ranked, strict=True)
    ]
    return {
        "kind": kind,
        "best": table[best],
        "curve": rms[:, best].tolist(),
        "table": table,
        "env_steps": steps,
        "trials": trials,
    }
