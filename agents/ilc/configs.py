"""The settings of the ILC learners: P- and Q-ILC, norm-optimal ILC, the WILC law eq.(5) and its
time-frequency variant, the GA of the fuzzy rules. One frozen, validated group per learner
(:mod:`agents.core.settings`); the loop's own settings are composed with them per row."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import pywt

from agents.controllers.configs import ZNConfig
from agents.core.settings import MethodConfig, setting

__all__ = [
    "PAD_MODES",
    "WAVELET_MODES",
    "WILC_MODE",
    "ILCConfig",
    "NOILCConfig",
    "PILCConfig",
    "QILCConfig",
    "TFWILCConfig",
    "WILCConfig",
    "WILCGAConfig",
    "WStarConfig",
]

#: W*'s boundary handling in the learning loop: the wavelet module's default, also measured in
#: closed loop (the reflecting extensions on the stationary transform were best; 'smooth' makes
#: the learned profile drift at the trial ends). The table is in docs/design.md.
WILC_MODE = "slope-reflect"
#: W*'s boundary extensions: the two made by :mod:`agents.ilc.wavelet` itself, then every
#: PyWavelets mode
PAD_MODES: tuple[str, ...] = ("slope-reflect", "odd-pad")
WAVELET_MODES: tuple[str, ...] = PAD_MODES + tuple(pywt.Modes.modes)
_WAVELETS = tuple(pywt.wavelist(kind="discrete"))


@dataclass(frozen=True)
class ILCConfig(MethodConfig):
    """Grid tuning of a classical ILC on the loop it runs on: every grid point runs
    ``tune_trials`` trials; the lowest measured RMS of the last trial (the mean of the last
    ``ilc_select_trials`` trials) wins. The gains γ are in the loop's units
    per metre (valve command / m on the fuzzy PD, N/m on the force loop); a loop may state its
    own defaults (:func:`agents.core.registry.register_loop`, ``learner_defaults``).

    Attributes:
        ilc_gammas: learning gains γ of the ILC grid [1/m] (the loop's units per metre), each
            ≥ 0.
        ilc_leads: leads δ of the ILC grid [samples], each in [0, 10000].
        tune_trials: trials per grid point of the ILC tuning, in [2, 1000].
        ilc_select_trials: the last trials of the tuning whose mean measured RMS ranks the grid's
            points, in [1, tune_trials] (1, the default: the last trial alone; more averages
            out the trial-to-trial part of the error the choice would otherwise read, at no
            extra env step).
        first_trial: controller of trial 1, ``"pid"`` (the loop's start-up law: the ZN-PID of
            the fuzzy-PD loop) or ``"loop"`` (the loop's own feedback law).

    Raises:
        ValueError: ``ilc_select_trials`` above ``tune_trials``.
    """

    ilc_gammas: tuple[float, ...] = setting(
        (5.0, 10.0, 20.0, 40.0, 80.0),
        "learning gains γ of the ILC grid, in the loop's units per metre",
        unit="1/m on fuzzy-pd, N/m on force-pd",
        low=0.0,
    )
    ilc_leads: tuple[int, ...] = setting(
        (1, 10), "leads δ of the ILC grid", unit="samples", low=0, high=10_000
    )
    tune_trials: int = setting(8, "trials per grid point of the ILC tuning", low=2, high=1000)
    ilc_select_trials: int = setting(
        1,
        "the last tuning trials whose mean measured RMS ranks the grid's points (at most "
        "tune_trials)",
        low=1,
        high=1000,
    )
    first_trial: str = setting(
        "pid",
        "controller of trial 1: the loop's start-up law (the ZN-PID of the fuzzy-PD loop) or the "
        "loop's own feedback law",
        choices=("pid", "loop"),
    )

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.ilc_select_trials > self.tune_trials:
            raise ValueError(
                f"{type(self).__name__}.ilc_select_trials = {self.ilc_select_trials} must not "
                f"exceed tune_trials = {self.tune_trials}"
            )


@dataclass(frozen=True)
class NOILCConfig(MethodConfig):
    """``noilc``: norm-optimal ILC with the loop's impulse response identified from two trials;
    the relative weight r is grid-tuned. Trial 1 runs the loop's own feedback law by default
    (the identified model is of that loop).

    Attributes:
        noilc_weights: relative weights r of the NOILC grid [-], each > 0.
        noilc_taps: impulse-response taps of the identified model [samples], ≥ 2.
        noilc_probe: amplitude of the identification PRBS, in the loop's units (valve command,
            or newtons on the force and observer loops), > 0 and at most the loop's bound.
        noilc_hold: samples each PRBS level is held [samples], ≥ 1.
        noilc_cutoff: Q-filter cut-off of the NOILC update [Hz], ≥ 0 (0: none).
        noilc_decay: k₀ of the decreasing gain min(1, k₀/k) on the update after trial k
            [trials], ≥ 0 (0: a constant gain).
        noilc_decay_on: what the decreasing gain scales: ``"step"`` (the learning step, inside
            the Q-filter) or ``"update"`` (the whole constant-gain update, Q-filter included,
            so the profile settles where the constant-gain law does).
        noilc_model: the model G: ``"checked"`` (identified, replaced by the loop's own
            model when its static gain is outside [0.5, 2]× the model's), ``"identified"``
            (identified, used as it comes) or ``"loop"`` (the loop's own model, no
            identification trials; only on a loop that has one).
        tune_trials: trials per grid point of the tuning, in [2, 1000].
        first_trial: controller of trial 1, ``"pid"`` (the loop's start-up law: the ZN-PID of
            the fuzzy-PD loop) or ``"loop"`` (the loop's own feedback law).
    """

    noilc_weights: tuple[float, ...] = setting(
        (1e-3, 1e-2, 1e-1, 1.0), "relative weights r of the NOILC grid", low=0.0, low_open=True
    )
    noilc_taps: int = setting(400, "impulse-response taps of the identified model", low=2)
    noilc_probe: float = setting(
        0.05, "amplitude of the identification PRBS (the loop's units)", low=0.0, low_open=True
    )
    noilc_hold: int = setting(10, "samples each PRBS level is held", unit="samples", low=1)
    noilc_cutoff: float = setting(
        20.0, "Q-filter cut-off of the NOILC update (0: none)", unit="Hz", low=0.0
    )
    noilc_decay: int = setting(
        0,
        "k0 of the decreasing gain min(1, k0/k) of the update (0: constant)",
        unit="trials",
        low=0,
    )
    noilc_decay_on: str = setting(
        "step",
        "what the decreasing gain scales: the learning step inside the Q-filter, or the whole "
        "update",
        choices=("step", "update"),
    )
    noilc_model: str = setting(
        "checked",
        "the model G: identified and checked on the loop's own, identified, or the loop's own",
        choices=("checked", "identified", "loop"),
    )
    tune_trials: int = setting(8, "trials per grid point of the ILC tuning", low=2, high=1000)
    first_trial: str = setting(
        "loop",
        "controller of trial 1: the loop's start-up law (the ZN-PID of the fuzzy-PD loop) or the "
        "loop's own feedback law",
        choices=("pid", "loop"),
    )

    def loop_model_needed(self) -> str | None:
        """``"noilc_model"`` when it is ``"loop"`` (no identification), else None."""
        return "noilc_model" if self.noilc_model == "loop" else None


@dataclass(frozen=True)
class PILCConfig(ILCConfig):
    """``p-ilc``: P-type (Arimoto) ILC, u^l += γ e(t + δ), grid over γ × δ."""


@dataclass(frozen=True)
class QILCConfig(ILCConfig):
    """``q-ilc``: Q-filtered ILC, u^l = Q[u^l + γ e(t + δ)], grid over γ × cut-off × δ.

    Attributes:
        ilc_cutoffs: Q-filter cut-offs of the ILC grid [Hz], each > 0.
        ilc_order: Butterworth order of the Q-filter, in [1, 10].

    The other settings are :class:`ILCConfig`'s.
    """

    ilc_cutoffs: tuple[float, ...] = setting(
        (1.0, 2.0, 5.0, 10.0),
        "Q-filter cut-offs of the ILC grid",
        unit="Hz",
        low=0.0,
        low_open=True,
    )
    ilc_order: int = setting(2, "Butterworth order of the Q-filter", low=1, high=10)


@dataclass(frozen=True)
class WStarConfig(MethodConfig):
    """The learning law eq.(5) of every WILC: the gain α and the wavelet filter W*.

    Attributes:
        alpha: WILC learning gain α of eq.(5) [-], in (0, 2).
        wavelet: wavelet of W*, a discrete PyWavelets wavelet (``pywt.wavelist(kind=
            "discrete")``).
        level: decomposition levels of W* (eq.(8)), in [1, 30]; the trial length limits it
            further (9 for db4 and 4000 samples).
        mode: boundary extension of W*, one of :data:`WAVELET_MODES`.
    """

    alpha: float = setting(
        1.0, "WILC learning gain α of eq.(5)", low=0.0, high=2.0, low_open=True, high_open=True
    )
    wavelet: str = setting("db4", "wavelet of W*", choices=_WAVELETS)
    level: int = setting(
        8,
        "decomposition levels of W* (eq.(8)); the trial length limits it further (9 for db4 and "
        "4000 samples)",
        low=1,
        high=30,
    )
    mode: str = setting(WILC_MODE, "boundary extension of W*", choices=WAVELET_MODES)

    def wstar_kwargs(self) -> dict[str, Any]:
        """α and W*'s settings, keyword arguments of :class:`agents.ilc.wilc.WaveletILCAgent`."""
        return {
            "alpha": self.alpha,
            "wavelet": self.wavelet,
            "level": self.level,
            "mode": self.mode,
        }


@dataclass(frozen=True)
class WILCConfig(WStarConfig):
    """``wilc``: the paper's learning law eq.(5), u^l += α W*(u^f), on the loop it runs on
    (``wilc-paper`` is ``wilc@fuzzy-pd``: eq.(4)-(6) with the paper's chromosome eq.(24)).

    Attributes:
        first_trial: controller of trial 1, ``"pid"`` (the loop's start-up law: the ZN-PID of
            the fuzzy-PD loop) or ``"loop"`` (the loop's own feedback law).

    The other settings are :class:`WStarConfig`'s.
    """

    first_trial: str = setting(
        "pid",
        "controller of trial 1: the loop's start-up law (the ZN-PID of the fuzzy-PD loop) or the "
        "loop's own feedback law",
        choices=("pid", "loop"),
    )

    def wilc_kwargs(self) -> dict[str, Any]:
        """Keyword arguments of :meth:`agents.ilc.wilc.WILCSpec.from_zn`."""
        return self.wstar_kwargs() | {
            "first_trial": "pid" if self.first_trial == "pid" else "fuzzy"
        }


@dataclass(frozen=True)
class WILCGAConfig(ZNConfig, WILCConfig):
    """``wilc-ga``: WILC whose fuzzy rules the GA tunes (eq.(22)-(23)) with the same α and W*.

    Attributes:
        ga_generations: GA generations after the first, in [0, 1000].
        ga_population: GA population, in [4, 10000].
        ga_trials: trials per GA fitness evaluation (k of eq.(22)), in [2, 1000].

    The other settings are :class:`WILCConfig`'s and the ZN scan's
    (:class:`~agents.controllers.configs.ZNConfig`).
    """

    ga_generations: int = setting(5, "GA generations after the first", low=0, high=1000)
    ga_population: int = setting(20, "GA population", low=4, high=10_000)
    ga_trials: int = setting(8, "trials per GA fitness evaluation (k of eq.(22))", low=2, high=1000)


@dataclass(frozen=True)
class TFWILCConfig(WILCConfig):
    """``wilc-tf``: the time-frequency-selective WILC (:class:`agents.ilc.wilc.TFWILCAgent`), on
    the force loop by default: the paper's A_L plus the detail bands J…L where they are
    consistent over the two latest trials. J = 7 was chosen on the default (dev) task: J = 5
    diverges, J = 6 and 7 converge over 30 trials, 7 lowest; the lifted-operator check is in
    docs/precision.md. The gain decay from trial 3 was chosen there too: with a constant α the
    RMS crept from 0.11 mm up to 0.14 mm by trial 100 (the slow growth the check's ρ = 1.017
    predicts), with the decay from trial 3 or 5 it stayed at 0.11 mm.

    Attributes:
        tf_detail_from: finest detail band J of the time-frequency W*, in [1, 30] and ≤
            ``level``.
        tf_alpha_decay: trial k0 from which the gain falls as α k0 / k [trials], in
            [0, 100000] (0: constant α).

    The other settings are :class:`WILCConfig`'s.
    """

    tf_detail_from: int = setting(
        7, "finest detail band J of the time-frequency W* (J ≤ level)", low=1, high=30
    )
    tf_alpha_decay: int = setting(
        3,
        "trial k0 from which the gain falls as α k0 / k (0: constant α)",
        unit="trials",
        low=0,
        high=100_000,
    )
