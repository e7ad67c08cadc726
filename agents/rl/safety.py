"""Safe RL on the rig: a constraint cost from what the sensors measure, and the Lagrange
multiplier that prices it into PPO's reward (PPO with a Lagrangian penalty).

The env's own ``info["cost"]`` comes from the true state, which a rig withholds; a real rig has
its sensors and the cylinder's ratings (the datasheet). :func:`measured_cost` is the env's
Safety-Gymnasium cost, Σ over the limits of max(0, v/v_max − 1), on the measured counterparts of
the constraint values. :class:`Lagrangian` updates the multiplier as the Lagrangian baselines of
Ray et al. 2019 ("Benchmarking safe exploration in deep reinforcement learning") do, by dual
ascent: at a rollout's end, λ ← max(0, λ + η·(C̄ − d)), C̄ the mean cost of the trials that ended
since the last update (each trial's summed step costs), d the budget per trial. The policy side
is simpler than theirs: the penalty is folded into the reward, r − λ·c per env step, and PPO's one
critic learns the penalized return (no separate cost critic).

Written here, not taken from a library: SB3 has no constrained algorithm, and the safe-RL
libraries (OmniSafe, safety-starter-agents) bring their own PPO and training loop, which would
leave this benchmark's PPO recipe and its step counting.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from pneumatic_gym.params import LimitParams

__all__ = ["MEASURED_LIMITS", "Lagrangian", "measured_cost"]

#: the limits :func:`measured_cost` can check from the sensors; ``max_impact_energy`` is not
#: among them: its kinetic energy needs the moving mass, which no datasheet of the cylinder
#: states (the payload is the user's)
MEASURED_LIMITS = ("max_pressure", "max_speed", "max_tracking_error")


def measured_cost(
    info: Mapping[str, np.ndarray], velocity: np.ndarray, ratings: LimitParams
) -> np.ndarray:
    """The constraint cost of one step from measured signals, float64[B] ≥ 0.

    Σ over :data:`MEASURED_LIMITS` that ``ratings`` sets of max(0, v/v_max − 1), with v: the
    higher measured chamber pressure (``p_a_meas``, ``p_b_meas`` [Pa abs]), the speed estimate
    abs(``velocity``) [m/s], and the measured tracking error abs(``y_ref`` − ``y_meas``) [m].

    Args:
        info: the step's info (the measured entries above, float[B] each).
        velocity: float[B] the policy IO's velocity estimate [m/s].
        ratings: the datasheet's ratings (:attr:`agents.core.rig.Datasheet.ratings`).

    Returns:
        float64[B] the cost [-], 0 where every measured value is within its limit.
    """
    values = {
        "max_pressure": np.maximum(
            np.asarray(info["p_a_meas"], np.float64), np.asarray(info["p_b_meas"], np.float64)
        ),
        "max_speed": np.abs(np.asarray(velocity, np.float64)),
        "max_tracking_error": np.abs(
            np.asarray(info["y_ref"], np.float64) - np.asarray(info["y_meas"], np.float64)
        ),
    }
    cost = np.zeros_like(values["max_speed"])
    for name in MEASURED_LIMITS:
        limit = getattr(ratings, name)
        if limit is not None:
            cost += np.maximum(0.0, values[name] / limit - 1.0)
    return cost


@dataclass
class Lagrangian:
    """The Lagrange multiplier λ ≥ 0 of the cost constraint, updated by dual ascent.

    Args:
        penalty: λ at the start [-].
        lr: the step size η, per unit of mean cost per trial above the budget.
        budget: the allowed mean cost per trial d [-] (0: no violation allowed).

    Attributes:
        history: (env steps trained, λ after the update, the mean cost of the trials that ended
            since the previous update) after every update that had such trials.
    """

    penalty: float
    lr: float
    budget: float
    history: list[tuple[int, float, float]] = field(default_factory=list)

    def __post_init__(self) -> None:
        if not (np.isfinite(self.penalty) and self.penalty >= 0.0):
            raise ValueError(f"penalty must be finite and ≥ 0, got {self.penalty!r}")
        if not (np.isfinite(self.lr) and self.lr >= 0.0):
            raise ValueError(f"lr must be finite and ≥ 0, got {self.lr!r}")
        if not (np.isfinite(self.budget) and self.budget >= 0.0):
            raise ValueError(f"budget must be finite and ≥ 0, got {self.budget!r}")
        self._running = np.zeros(0)
        self._ended: list[float] = []

    def add(self, cost: np.ndarray) -> None:
        """Take in the costs float[B] of one env step of B plants (each plant's trial so far).

        Args:
            cost: float[B] the step's costs.
        """
        cost = np.asarray(cost, dtype=np.float64).ravel()
        if self._running.shape != cost.shape:
            self._running = np.zeros_like(cost)
        self._running += cost

    def end_trials(self, done: np.ndarray) -> None:
        """The trials of the plants ``done`` (bool[B]) ended: their summed costs are kept for
        the next :meth:`update`, and those plants start a new trial's sum.

        Args:
            done: bool[B] the plants whose trial ended at this step.
        """
        done = np.asarray(done, dtype=bool).ravel()
        if self._running.shape != done.shape:
            return  # no cost taken in yet
        self._ended.extend(self._running[done].tolist())
        self._running[done] = 0.0

    def update(self, env_steps: int) -> float:
        """The dual step at a rollout's end, when trials ended since the last one:
        λ ← max(0, λ + η·(C̄ − d)), C̄ their mean summed cost; else λ stays.

        Args:
            env_steps: env steps trained so far (for :attr:`history`).

        Returns:
            The new λ.
        """
        if self._ended:
            mean = float(np.mean(self._ended))
            self.penalty = max(0.0, self.penalty + self.lr * (mean - self.budget))
            self.history.append((int(env_steps), self.penalty, mean))
            self._ended = []
        return self.penalty
