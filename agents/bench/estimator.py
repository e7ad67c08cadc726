"""How well the observer loop's Kalman filter estimates the state: its errors against the truth.

**Labelled as using model access**: the check reads the simulator's true position and chamber
pressures, which no method sees (the run's agent gets the measured ``info`` only, as always);
nothing of it is fed back. For one trial of a row on the observer loop (``observer-pd``, alone
or under a learner after its trials) it compares, sample by sample:

* the filter's velocity v̂ with the true velocity (the central difference of the noise-free
  true position, ``numpy.gradient``: exact to O(dt²) where the piston slides; it rounds the
  corners of a stick-slip transition over one sample), and beside it the force loop's velocity
  signal, the first-order-filtered difference of the measured position (the derivative filter
  of ``force-pd``'s outer PD, ``force_tau_v``);
* the inner loop's force, the filtered measured pressure force it fed back (``force_tau_f``,
  with ``force_predict`` the command's prediction), with the true pressure force
  A_a p_a − A_b p_b.

Each as an RMS over the trial and within the reference's reversal windows
(:func:`agents.core.diagnosis.reversal_windows`), where stick-slip happens.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from agents import methods
from agents.controllers.configs import ForceLoopConfig
from agents.controllers.observer_loop import ObserverPD
from agents.controllers.pid import PID
from agents.core.agent import run_trials, trial_seeds
from agents.core.diagnosis import reversal_windows
from agents.core.rig import Datasheet
from pneumatic_gym.vector_env import PneumaticServoVectorEnv

__all__ = ["estimator_accuracy"]

_TAPPED = ("y_true", "y_meas", "p_a", "p_b", "p_a_meas", "p_b_meas")


class _Tap(gym.vector.VectorWrapper):
    """Keeps the :data:`_TAPPED` values of every step of the latest trial (float[B] each)."""

    def __init__(self, env: gym.vector.VectorEnv) -> None:
        super().__init__(env)
        self.steps: list[dict[str, np.ndarray]] = []

    def _keep(self, info: dict[str, Any]) -> None:
        self.steps.append({k: np.array(info[k], dtype=float) for k in _TAPPED})

    def reset(self, **kwargs: Any) -> Any:
        obs, info = self.env.reset(**kwargs)
        self.steps = []
        self._keep(info)
        return obs, info

    def step(self, actions: Any) -> Any:
        out = self.env.step(actions)
        self._keep(out[4])
        return out


class _ForceTap:
    """Delegates to the inner loop and keeps the force it fed back at every step (float[B])."""

    def __init__(self, inner: Any) -> None:
        self.inner = inner
        self.forces: list[np.ndarray] = []

    def reset(self, batch: int) -> None:
        self.inner.reset(batch)
        self.forces = []

    def __call__(self, demand: np.ndarray, info: Any) -> np.ndarray:
        u = self.inner(demand, info)
        self.forces.append(np.array(self.inner._f, dtype=float))
        return u


def _filtered_difference(y: np.ndarray, dt: float, tau: float) -> np.ndarray:
    """The force loop's velocity signal at samples 0…N−1 of y float[N+1]: its outer PID's
    filtered difference (:class:`~agents.controllers.pid.PID`, a pure derivative term)."""
    pid = PID(0.0, 0.0, 1.0, dt=dt, derivative_tau=tau, u_max=np.inf)
    pid.reset(1)
    return np.array([pid(y[k : k + 1])[0] for k in range(y.size - 1)])


def estimator_accuracy(
    method: str,
    task: Any,
    *,
    trials: int = 10,
    seed: int = 0,
    settings: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """The filter's errors in the last of ``trials`` trials of ``method`` on ``task``.

    Args:
        method: a row on the observer loop (``observer-pd``, ``q-ilc@observer-pd``, …).
        task: a :class:`~pneumatic_gym.tasks.Task` (built on ``tune_on``, run on ``config``).
        trials: trials to run (the row learns during them), ≥ 1.
        seed: the tuning and evaluation seed.
        settings: the row's settings that differ from its defaults (None: none).

    Returns:
        JSON-able data [SI units]: ``velocity_rms_m_s`` (the filter's v̂), ``difference_rms_m_s``
        (the filtered difference the force loop uses), ``force_rms_n`` (the inner loop's
        filtered measured force), each as ``{"trial": …, "reversals": …}``, and the trial's
        true-position RMS ``rms_true_m``.

    Raises:
        ValueError: ``trials`` < 1, or a row that does not run on the observer loop.
    """
    if trials < 1:
        raise ValueError(f"trials must be ≥ 1, got {trials!r}")
    row = methods.get(method)
    loop_cfg = row.config(**(settings or {}))
    built = row.build(task.tune_on, loop_cfg, seed=seed)
    law = getattr(built.agent, "feedback", None)
    if not isinstance(law, ObserverPD):
        raise ValueError(f"{method!r} does not run on the observer loop (observer-pd)")
    law.keep = True
    tap_force = _ForceTap(built.agent.actuator)
    built.agent.actuator = tap_force
    cfg = task.config
    tap = _Tap(PneumaticServoVectorEnv(1, config=cfg))
    try:
        hist = run_trials(tap, built.agent, trials, seed=trial_seeds(seed, trials, 1), keep="last")
    finally:
        tap.close()
    got = {k: np.array([s[k][0] for s in tap.steps]) for k in _TAPPED}  # float[N+1] each
    dt, n = cfg.dt, cfg.n_steps
    z = np.stack(law.trace)[:, 0, :]  # float[N, 3]: the estimate at samples 0…N−1
    v_true = np.gradient(got["y_true"], dt)[:n]
    sheet = Datasheet.of(cfg)
    f_true = sheet.pressure_force(got["p_a"], got["p_b"])[:n]
    f_meas = sheet.pressure_force(got["p_a_meas"], got["p_b_meas"])[:n]
    f_filt = np.array([f[0] for f in tap_force.forces])  # what the inner loop fed back
    v_diff = _filtered_difference(got["y_meas"], dt, ForceLoopConfig().force_tau_v)
    window = np.concatenate([[False], reversal_windows(cfg.reference_array, dt)])[:n]

    def split(err: np.ndarray) -> dict[str, float]:
        return {
            "trial": float(np.sqrt(np.mean(err**2))),
            "reversals": float(np.sqrt(np.mean(err[window] ** 2))) if window.any() else 0.0,
        }

    assert hist.rms_true is not None
    return {
        "method": method,
        "task": task.name,
        "trials": trials,
        "seed": seed,
        "settings": dict(settings or {}),
        "rms_true_m": float(hist.rms_true[-1, 0]),
        "velocity_rms_m_s": split(z[:, 1] - v_true),
        "difference_rms_m_s": split(v_diff - v_true),
        "force_rms_n": split(f_filt - f_true),
        "force_raw_rms_n": split(f_meas - f_true),
    }
