"""The oracle reference: the best feedforward for a given feedback loop, found with model access.

**Labelled as using model access**: the oracle runs the noise-free plant as often as it likes and
differentiates it numerically, which no learner here can. It is a *local* optimum of a
nonsmooth problem (stick-slip), so its RMS is an upper bound on the floor achievable with that
loop, not the floor itself; a learner that beats it has found a better local optimum (or a
different loop), which is worth finding out before either number is reported.

**Problem.** For a task's trial configuration with the sensor noise switched off and a feedback
law u^f = f(e), find the feedforward u_ff = B c (B: piecewise-linear hat functions on knots
every ``spacing`` samples, M ≈ N / spacing of them) minimizing the true-position error
‖y_d − x_p(c)‖² over samples 1…N, with u = u_ff + u^f applied (and clipped) as in every ILC here.

**Method.** Levenberg-Marquardt (Gauss-Newton with an adaptive damping λ): each iteration runs
M + 1 closed-loop trials in one vector env, c and c + δ·e_j for every basis function j, for a
finite-difference Jacobian J (N × M) of the true plant (``jacobian="smooth"`` takes it from the
kernel's tanh-friction variant with the same forces instead, with residuals and steps still on
the true plant: measured on the default task it stalled at 0.57 mm, worse than the true plant's
own finite differences, so it is not the default). Steps Δc = (JᵀJ + λ D)⁻¹ Jᵀ r with
D = diag(JᵀJ) plus 1 % of its mean (so a basis function the stuck piston ignores is still
damped), for
three values of λ, and the nearly undamped Gauss-Newton step at full, half and quarter length,
are tried in one more batched run, and the best is kept if it lowers the RMS (else λ grows
tenfold). **Convergence criterion**: stop when an accepted step lowers the RMS by
less than ``tol`` (relative, default 1 %), when λ exceeds 10⁸, or after ``max_iter`` iterations.
scipy's ``least_squares`` would do the same with one env run per Jacobian column; batching all
columns into one vector-env run is the point, so the (ten-line) iteration is written here.

**Noise-aware objective** (``draws`` = K ≥ 1): the search runs the task with its sensor noise
on, K fixed noise draws (their own seeds, not the evaluation's), and minimizes the error pooled
over the draws, RMS² = mean over draws of RMS²(draw). Every run of a coefficient vector repeats
the same K draws (common random numbers), so a finite difference of the Jacobian is the
response of the same noisy trial to the coefficient, not a difference of two noise draws; the
cost is K times the noise-free search's. It optimizes what a learner under the noise is scored
on: the noise-free objective can pick a feedforward that relies on the piston sliding exactly
where the noise-free plant slides, which the noise then breaks (a learner can end below such an
oracle's replayed figure); the noise-aware one cannot be beaten that way by much.

With a few fixed draws and hundreds of coefficients, the search can instead fit those draws'
noise (measured on the default task: docs/observer.md). ``resample=True`` gives every
iteration K new draws (its Jacobian and its trial steps share them), so no coefficient can
follow one draw's noise for more than one step: the sample-average search resampled per
iteration, a stochastic-approximation device. Its reported search RMS is the last
iteration's, on that iteration's draws; the replayed RMS is the one to compare.

**Reported**: the search's RMS (noise-free, or pooled over its draws), and the RMS with the
task's noise replayed (the feedforward run with the task's sensor noise on fresh evaluation
seeds). Tasks with per-trial randomized
plants or disturbances have no single oracle (it is per draw) and are refused.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy import linalg

from agents.core.agent import Actuator, Feedback, rollout, trial_seeds
from agents.core.evaluate import evaluate
from agents.ilc.law import FixedFeedforward
from pneumatic_gym.config import TrialConfig

__all__ = [
    "OracleResult",
    "check_task",
    "hat_basis",
    "oracle_feedforward",
    "replay",
    "run_feedforward",
]


def hat_basis(n: int, spacing: int) -> np.ndarray:
    """float64[n, m]: piecewise-linear hats on knots 0, s, 2s, …, n − 1 (s = ``spacing``).

    Args:
        n: the samples of a profile.
        spacing: samples between knots s [samples], in [1, n − 1].

    Returns:
        float64[n, m] the basis, one hat per column.

    Raises:
        ValueError: ``spacing`` outside [1, n − 1].
    """
    if spacing < 1 or spacing >= n:
        raise ValueError(f"spacing must be in [1, {n - 1}] samples, got {spacing!r}")
    knots = np.unique(np.append(np.arange(0, n, spacing), n - 1))
    t = np.arange(n)
    basis = np.zeros((n, knots.size))
    for j, k in enumerate(knots):
        left = knots[j - 1] if j > 0 else k
        right = knots[j + 1] if j + 1 < knots.size else k
        up = (t >= left) & (t <= k)
        down = (t > k) & (t <= right)
        if k > left:
            basis[up, j] = (t[up] - left) / (k - left)
        else:
            basis[t == k, j] = 1.0
        if right > k:
            basis[down, j] = (right - t[down]) / (right - k)
    return basis


def _fixed(
    loop: Callable[[int], Feedback],
    u_ff: np.ndarray,
    actuator: Callable[[int], Actuator] | None,
) -> FixedFeedforward:
    p = u_ff.shape[0]
    if actuator is None:
        return FixedFeedforward(loop(p), u_ff)
    return FixedFeedforward(loop(p), u_ff, actuator=actuator(p), u_max=np.inf)


def _run_seeded(
    task: TrialConfig,
    loop: Callable[[int], Feedback],
    u_ff: np.ndarray,
    seeds: np.ndarray,
    actuator: Callable[[int], Actuator] | None,
) -> tuple[np.ndarray, int]:
    """Like :func:`run_feedforward` with one noise seed per row of ``u_ff`` (int[P])."""
    hist = rollout(
        task, _fixed(loop, u_ff, actuator), 1, batch=u_ff.shape[0], seed=seeds, keep="all"
    )
    return hist.records[0].y_true, hist.env_steps


def run_feedforward(
    task: TrialConfig,
    loop: Callable[[int], Feedback],
    u_ff: np.ndarray,
    seed: int = 0,
    actuator: Callable[[int], Actuator] | None = None,
) -> tuple[np.ndarray, int]:
    """One closed-loop trial of each feedforward row of ``u_ff`` float[P, N] on ``task`` with the
    feedback law ``loop(P)`` (and the inner loop ``actuator(P)``, then ``u_ff`` is in its
    units); returns (true positions float64[P, N+1] [m], env steps).

    Args:
        task: the trial configuration.
        loop: ``loop(P)`` makes the feedback law for P plants.
        u_ff: float[P, N] feedforward profiles (command, or the actuator's units).
        seed: the seed of the trials' noise.
        actuator: ``actuator(P)`` makes the loop's inner loop for P plants; None: none.

    Returns:
        (y_true float64[P, N+1] [m], env steps).
    """

    return _run_seeded(task, loop, u_ff, trial_seeds(seed, 1, u_ff.shape[0], 0x0AC1E), actuator)


@dataclass
class OracleResult:
    """What :func:`oracle_feedforward` found.

    Attributes:
        u_ff: the feedforward float64[N] (command, or the actuator's units).
        coefficients: c float64[M], its coefficients on the hat basis.
        rms_m: the search's RMS of the true-position error [m] at u_ff: noise-free, or pooled
            over its ``draws`` noise draws.
        history: (iteration, RMS [m], λ) of every accepted step, from the start (c = 0).
        env_steps: every env step the search took.
        wall_s: wall time of the search [s].
        stopped: why the iteration ended.
        draws: the noise draws its objective pooled over (0: the noise-free search).
    """

    u_ff: np.ndarray
    coefficients: np.ndarray
    rms_m: float
    history: list[tuple[int, float, float]] = field(default_factory=list)
    env_steps: int = 0
    wall_s: float = 0.0
    stopped: str = ""
    draws: int = 0


def check_task(task: TrialConfig) -> None:
    """Refuse a task without a single oracle (per-trial randomization or disturbances).

    Args:
        task: the trial configuration.

    Raises:
        ValueError: the task randomizes its plant or has disturbances.
    """
    if task.randomize or task.disturbance.enabled:
        raise ValueError(
            "this task changes from trial to trial (randomized plant or disturbances): its best "
            "feedforward is per draw, so there is no single oracle reference"
        )


def oracle_feedforward(
    task: TrialConfig,
    loop: Callable[[int], Feedback],
    *,
    spacing: int = 5,
    delta: float = 0.01,
    max_iter: int = 30,
    tol: float = 0.01,
    start: np.ndarray | None = None,
    jacobian: str = "true",
    progress: Callable[[str], None] | None = None,
    actuator: Callable[[int], Actuator] | None = None,
    draws: int = 0,
    draw_seed: int = 0,
    resample: bool = False,
) -> OracleResult:
    """The oracle feedforward of ``task`` for the feedback law ``loop`` (see the module
    docstring): ``spacing`` samples between knots, ``delta`` the finite-difference step of a
    coefficient (command units, or the actuator's: newtons for the force loop), ``start`` an
    initial feedforward float[N] (default 0), ``actuator`` the loop's inner loop (if any).

    Args:
        task: the trial configuration (its sensor noise is switched off here).
        loop: ``loop(P)`` makes the feedback law for P plants.
        spacing: samples between the hat basis's knots [samples].
        delta: the finite-difference step of a coefficient (command, or the actuator's units).
        max_iter: the most Levenberg-Marquardt iterations.
        tol: stop when an accepted step lowers the RMS by less than this fraction [-].
        start: an initial feedforward float[N]; None: 0.
        jacobian: ``"true"`` (finite differences of the true plant) or ``"smooth"`` (of its
            tanh-friction variant).
        progress: called with a line of text after every accepted step; None: silent.
        actuator: ``actuator(P)`` makes the loop's inner loop for P plants; None: none.
        draws: 0: the noise-free search; K ≥ 1: the noise-aware search over K fixed draws of
            the task's sensor noise (see the module docstring).
        draw_seed: the seed of the K draws (apart from the evaluation's seeds).
        resample: with ``draws``: every iteration takes K new draws (the module docstring's
            resampled search); False: the same K draws throughout.

    Returns:
        The :class:`OracleResult`.

    Raises:
        ValueError: a task without a single oracle (:func:`check_task`), an unknown
            ``jacobian``, a bad ``spacing`` or a negative ``draws``.
    """
    check_task(task)
    if jacobian not in ("smooth", "true"):
        raise ValueError(f"jacobian must be 'smooth' or 'true', got {jacobian!r}")
    if not (isinstance(draws, int | np.integer) and draws >= 0):
        raise ValueError(f"draws must be an integer ≥ 0, got {draws!r}")
    if resample and not draws:
        raise ValueError("resample needs draws ≥ 1 (the noise-free search has no draws)")
    if draws:
        return _noise_aware(
            task,
            loop,
            spacing,
            delta,
            max_iter,
            tol,
            start,
            progress,
            actuator,
            draws,
            draw_seed,
            resample,
        )
    quiet = task.replace(
        sensor=dataclasses.replace(task.sensor, noise_std=0.0, pressure_noise_std=0.0)
    )
    # the Jacobian's plant: the same plant with the smooth (tanh) friction model, which has a
    # derivative where the piston sticks; every residual and step is measured on the true one
    p = quiet.params
    smooth = quiet.replace(
        params=dataclasses.replace(p, friction=dataclasses.replace(p.friction, model="smooth"))
    )
    jac_task = smooth if jacobian == "smooth" else quiet
    n = quiet.n_steps
    basis = hat_basis(n, spacing)
    m = basis.shape[1]
    y_ref = quiet.reference_array[1:]
    c = np.zeros(m) if start is None else linalg.lstsq(basis, np.asarray(start, float))[0]
    t0 = time.perf_counter()

    def linearize(u0: np.ndarray) -> tuple[np.ndarray, np.ndarray, int]:
        y0, s0 = run_feedforward(quiet, loop, u0[None], actuator=actuator)
        y, s1 = run_feedforward(
            jac_task, loop, np.vstack([u0[None], u0[None] + delta * basis.T]), actuator=actuator
        )
        return y_ref - y0[0, 1:], (y[1:, 1:] - y[0, 1:]).T / delta, s0 + s1  # jac: N x M

    def rms_of(profiles: np.ndarray) -> tuple[np.ndarray, int]:
        yc, s = run_feedforward(quiet, loop, profiles, actuator=actuator)
        return np.sqrt(np.mean((y_ref - yc[:, 1:]) ** 2, axis=1)), s

    c, current, history, steps, stopped = _levenberg_marquardt(
        basis, c, linearize, rms_of, max_iter, tol, progress, ""
    )
    return OracleResult(basis @ c, c, current, history, steps, time.perf_counter() - t0, stopped)


def _lm_candidates(
    jtj: np.ndarray, jtr: np.ndarray, d: np.ndarray, lam: float
) -> tuple[list[np.ndarray], np.ndarray]:
    """The six trial steps of one Levenberg-Marquardt iteration and the λ each one keeps."""
    lams = lam * np.array([0.1, 1.0, 10.0])
    cands = [linalg.solve(jtj + lv * np.diag(d), jtr, assume_a="pos") for lv in lams]
    gn = linalg.solve(jtj + 1e-6 * np.diag(d), jtr, assume_a="pos")
    cands += [gn, 0.5 * gn, 0.25 * gn]
    return cands, np.concatenate([lams, [lam, lam, lam]])


def _levenberg_marquardt(
    basis: np.ndarray,
    c: np.ndarray,
    linearize: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray, int]],
    rms_of: Callable[[np.ndarray], tuple[np.ndarray, int]],
    max_iter: int,
    tol: float,
    progress: Callable[[str], None] | None,
    what: str,
) -> tuple[np.ndarray, float, list[tuple[int, float, float]], int, str]:
    """The module docstring's iteration from coefficients ``c`` on ``basis``:
    ``linearize(u)`` gives the residual r, the Jacobian J and the env steps at the feedforward
    u, ``rms_of(profiles)`` the RMS of each row of float[P, N] and the env steps. Returns
    (c, its RMS [m], the history, env steps, why it stopped); ``what`` goes into the progress
    lines after "RMS"."""
    lam, history, stopped = 1e-3, [], f"max_iter = {max_iter}"
    current, steps = float("nan"), 0
    for it in range(max_iter):
        r, jac, s = linearize(basis @ c)
        steps += s
        current = float(np.sqrt(np.mean(r**2)))
        if not history:
            history.append((0, current, lam))
        jtj = jac.T @ jac
        jtr = jac.T @ r
        # Marquardt scaling, floored: a column the plant does not respond to (stuck piston)
        # is damped like an average one instead of not at all
        d = np.diag(jtj) + 0.01 * max(float(np.trace(jtj)) / basis.shape[1], 1e-30)
        accepted = False
        while lam < 1e8 and not accepted:
            # three damped steps around λ, and the (barely damped) Gauss-Newton step at full,
            # half and quarter length: the nonsmooth plant often rewards a shorter GN step
            # more than a more damped one
            cands, lams = _lm_candidates(jtj, jtr, d, lam)
            rc, s = rms_of(np.stack([basis @ (c + dc) for dc in cands]))
            steps += s
            best = int(np.argmin(rc))
            if rc[best] < current:
                c = c + cands[best]
                lam = float(lams[best])
                gain = (current - rc[best]) / current
                current = float(rc[best])
                history.append((it + 1, current, lam))
                accepted = True
                if progress is not None:
                    progress(f"iteration {it + 1}: RMS{what} {1e3 * current:.4f} mm (λ {lam:.1e})")
                if gain < tol:
                    stopped = f"relative improvement {gain:.2%} < {tol:.2%}"
            else:
                lam *= 10.0
        if not accepted:
            stopped = "λ > 1e8: no step lowers the RMS"
            break
        if stopped.startswith("relative"):
            break
    return c, current, history, steps, stopped


def _noise_aware(
    task: TrialConfig,
    loop: Callable[[int], Feedback],
    spacing: int,
    delta: float,
    max_iter: int,
    tol: float,
    start: np.ndarray | None,
    progress: Callable[[str], None] | None,
    actuator: Callable[[int], Actuator] | None,
    draws: int,
    draw_seed: int,
    resample: bool,
) -> OracleResult:
    """:func:`oracle_feedforward`'s search on the pooled error of ``draws`` noise draws: every
    run of an iteration repeats its draws with their seeds; with ``resample`` every iteration
    takes ``draws`` new ones."""
    n = task.n_steps
    basis = hat_basis(n, spacing)
    m = basis.shape[1]
    y_ref = task.reference_array[1:]
    draw = {"seeds": trial_seeds(draw_seed, 1, draws, 0x0A15E), "iteration": 0}
    c = np.zeros(m) if start is None else linalg.lstsq(basis, np.asarray(start, float))[0]
    t0 = time.perf_counter()

    def run(profiles: np.ndarray) -> tuple[np.ndarray, int]:
        """True errors float[P, K, N] of P profiles float[P, N], each on the K draws."""
        p = profiles.shape[0]
        y, s = _run_seeded(
            task, loop, np.repeat(profiles, draws, axis=0), np.tile(draw["seeds"], p), actuator
        )
        return (y_ref - y[:, 1:]).reshape(p, draws, n), s

    def linearize(u0: np.ndarray) -> tuple[np.ndarray, np.ndarray, int]:
        if resample and draw["iteration"]:  # the iteration's own draws (the first keeps K)
            draw["seeds"] = trial_seeds(draw_seed, 1, draws, 0x0A15E, draw["iteration"])
        draw["iteration"] += 1
        err, s = run(np.vstack([u0[None], u0[None] + delta * basis.T]))
        # the K·N pooled residual and its (K·N) × M Jacobian d y / d c
        return err[0].ravel(), (err[0][None] - err[1:]).reshape(m, -1).T / delta, s

    def rms_of(profiles: np.ndarray) -> tuple[np.ndarray, int]:
        ec, s = run(profiles)
        return np.sqrt(np.mean(ec**2, axis=(1, 2))), s

    c, current, history, steps, stopped = _levenberg_marquardt(
        basis, c, linearize, rms_of, max_iter, tol, progress, f" over {draws} draws"
    )
    return OracleResult(
        basis @ c, c, current, history, steps, time.perf_counter() - t0, stopped, draws
    )


def replay(
    task: TrialConfig,
    loop: Callable[[int], Feedback],
    u_ff: np.ndarray,
    trials: int,
    seed: int,
    actuator: Callable[[int], Actuator] | None = None,
) -> list[float]:
    """RMS [m] of ``trials`` trials of the feedforward ``u_ff`` float[N] with the task's noise
    (the benchmark's evaluation seeds).

    Args:
        task: the trial configuration, its noise on.
        loop: ``loop(1)`` makes the feedback law.
        u_ff: float[N] the feedforward (command, or the actuator's units).
        trials: the number of evaluation trials.
        seed: the evaluation seed (:func:`~agents.core.evaluate.evaluate`).
        actuator: ``actuator(1)`` makes the loop's inner loop; None: none.

    Returns:
        The RMS [m] of each trial.
    """

    _, row = evaluate(task, _fixed(loop, u_ff[None], actuator), trials, seed)
    return list(row["rms_per_trial_m"])
