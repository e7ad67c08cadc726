"""The one physics kernel of the plant: eq.(2) flow, eq.(1) derivatives, a fixed-step RK4
integrator with stick-slip friction and hard end stops; batched over a leading axis.

Everything that moves the plant goes through :func:`advance` (one sample of ``dt`` seconds in
``substeps`` RK4 sub-steps): the single env, the vector env and :func:`simulate` (fast rollouts
for agents and tests). The env-level functions at the bottom fuse one env step (physics, sensor
noise, observation and reward) into one compiled call so that a Python ``env.step`` costs a few
microseconds.

State vector (float64, ``N_STATE``; the first five are the paper's states):

===  ==========  =====  ==========================================================
idx  name        unit   meaning
===  ==========  =====  ==========================================================
0    x_p         m      piston position, 0 = fully retracted, L = fully extended
1    v_p         m/s    piston velocity
2    P_a         Pa     cap-side chamber pressure (absolute)
3    P_b         Pa     rod-side chamber pressure (absolute)
4    x_v         m      valve spool position
5    held        –      1.0 while the piston sticks (stiction) or rests on an end stop
===  ==========  =====  ==========================================================

Why a hand-written RK4 rather than ``scipy.integrate``: the plant is integrated at a fixed
rate inside ``env.step`` (hundreds of thousands of calls per second, batched over thousands of
plants) with a discrete stick/slip switch and end-stop impacts between sub-steps; SciPy's
solvers are adaptive, Python-level per call and know no such switching. The tests check this
integrator against ``scipy.integrate.solve_ivp`` (Radau) on the smooth-friction variant.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

# ---- parameter vector layout (PlantParams.pack fills 0..N_PARAMS-1) -------------------------
P_GAMMA, P_RT, P_SQRT_T, P_C1, P_PATM, P_PS, P_PCR, P_BETA = range(8)
P_AA, P_AB, P_L, P_M, P_V0A, P_V0B, P_REST = range(8, 15)
P_TAU, P_KV, P_CDW, P_OVERLAP, P_LEAK = range(15, 20)
P_FC, P_FS, P_VS, P_B, P_SMOOTH, P_VSMOOTH = range(20, 26)
N_PARAMS = 26
# (Precomputed reciprocals in place of the divisions below were measured 2.4x *slower* with
# numba 0.68 on this kernel - the generated code, not the arithmetic - so the divisions stay.)

# ---- state layout -----------------------------------------------------------------------------
S_X, S_V, S_PA, S_PB, S_XV, S_HELD = range(6)
N_STATE = 6

_jit = nb.njit(cache=True, fastmath=False, error_model="numpy")


# ---- eq.(2): orifice mass flow ------------------------------------------------------------------
@_jit
def mass_flow(p_u: float, p_d: float, area: float, p: np.ndarray) -> float:
    """eq.(2): mass flow [kg/s] through an orifice of effective area C_d·w·x_v [m^2] from
    upstream ``p_u`` to downstream ``p_d`` [Pa abs], both positive.

    Signed: if ``p_d > p_u`` the flow reverses and the result is negative, so air always flows
    from the higher to the lower pressure (a chamber compressed above supply pushes air back).
    Choked (independent of ``p_d``) for p_d/p_u ≤ P_cr, the ellipse of eq.(2) above it; continuous
    at P_cr and zero at equal pressures.
    """
    sgn = 1.0
    if p_d > p_u:
        p_u, p_d = p_d, p_u
        sgn = -1.0
    if area <= 0.0 or p_u <= 0.0:
        return 0.0
    m = p[P_C1] * area * p_u / p[P_SQRT_T]  # C1 / sqrt(T) precomputed
    r = p_d / p_u
    pcr = p[P_PCR]
    if r > pcr:
        z = (r - pcr) / (1.0 - pcr)
        m *= math.sqrt(max(1.0 - z * z, 0.0))
    return sgn * m


@_jit
def piston_force(x: float, pa: float, pb: float, f_load: float, p: np.ndarray) -> float:
    """Net pneumatic force on the piston [N], eq.(1) second line without friction:
    A_a P_a - A_b P_b - P_atm (A_a - A_b) - F_L (the atmosphere acts on the rod's cross-section)."""
    return p[P_AA] * pa - p[P_AB] * pb - p[P_PATM] * (p[P_AA] - p[P_AB]) - f_load


@_jit
def derivatives(
    x: float,
    v: float,
    pa: float,
    pb: float,
    xv: float,
    u: float,
    f_load: float,
    held: bool,
    p: np.ndarray,
) -> tuple[float, float, float, float, float]:
    """eq.(1): time derivatives (ẋ_p, v̇_p, Ṗ_a, Ṗ_b, ẋ_v) for a saturated command u ∈ [-1, 1].

    While ``held`` the piston does not move (stiction or end stop): ẋ_p = v̇_p = 0, v = 0.
    """
    # valve spool, eq.(1) last line
    dxv = -(xv - p[P_KV] * u) / p[P_TAU]
    # orifice areas: overlapped spool (dead band) + constant leakage
    opening = abs(xv) - p[P_OVERLAP]
    area = p[P_CDW] * opening if opening > 0.0 else 0.0
    leak = p[P_LEAK]
    if xv >= 0.0:  # supply -> a, b -> exhaust
        a_sa, a_ae, a_sb, a_be = area + leak, leak, leak, area + leak
    else:  # supply -> b, a -> exhaust
        a_sa, a_ae, a_sb, a_be = leak, area + leak, area + leak, leak
    ps, patm = p[P_PS], p[P_PATM]
    # eq.(2): net mass flow into a, net mass flow out of b (the paper's sign convention)
    m_a = mass_flow(ps, pa, a_sa, p) - mass_flow(pa, patm, a_ae, p)
    m_b = mass_flow(pb, patm, a_be, p) - mass_flow(ps, pb, a_sb, p)

    if held:
        v = 0.0
    L = p[P_L]
    xc = min(max(x, 0.0), L)
    va = p[P_V0A] + p[P_AA] * xc
    vb = p[P_V0B] + p[P_AB] * (L - xc)
    grt = p[P_GAMMA] * p[P_RT]  # γ R T
    bg = p[P_BETA] * p[P_GAMMA]  # β γ
    dpa = (grt * m_a - bg * pa * p[P_AA] * v) / va  # eq.(1) third line
    dpb = (-grt * m_b + bg * pb * p[P_AB] * v) / vb  # eq.(1) fourth line

    if held:
        return 0.0, 0.0, dpa, dpb, dxv
    fp = piston_force(x, pa, pb, f_load, p)
    # dry friction F_f: Stribeck + Coulomb; at v = 0 (just broken away) it opposes the net force
    fc, fs = p[P_FC], p[P_FS]
    vs = v / p[P_VS]
    mag = fc + (fs - fc) * math.exp(-vs * vs)
    if p[P_SMOOTH] != 0.0:
        ff = math.tanh(v / p[P_VSMOOTH]) * mag
    elif v > 0.0:
        ff = mag
    elif v < 0.0:
        ff = -mag
    else:
        ff = math.copysign(fs, fp) if fp != 0.0 else 0.0
    dv = (-p[P_B] * v + fp - ff) / p[P_M]  # eq.(1) second line
    return v, dv, dpa, dpb, dxv


@_jit
def _holds(x: float, fp: float, p: np.ndarray) -> bool:
    """Whether a piston at rest stays at rest under the net pneumatic force ``fp``: stiction
    (|fp| ≤ F_s) or an end stop that takes the force."""
    fs = p[P_FS]
    if x <= 0.0:
        return fp <= fs
    if x >= p[P_L]:
        return fp >= -fs
    return abs(fp) <= fs


@_jit
def _substep(s: np.ndarray, u: float, f_load: float, h: float, p: np.ndarray) -> None:
    """One RK4 sub-step of ``h`` seconds on state ``s`` (in place), then the stick/slip switch
    and the end-stop impacts."""
    x, v, pa, pb, xv = s[S_X], s[S_V], s[S_PA], s[S_PB], s[S_XV]
    smooth = p[P_SMOOTH] != 0.0
    held = s[S_HELD] != 0.0
    if held and not _holds(x, piston_force(x, pa, pb, f_load, p), p):
        held = False  # break-away
    k1 = derivatives(x, v, pa, pb, xv, u, f_load, held, p)
    h2 = 0.5 * h
    k2 = derivatives(
        x + h2 * k1[0],
        v + h2 * k1[1],
        pa + h2 * k1[2],
        pb + h2 * k1[3],
        xv + h2 * k1[4],
        u,
        f_load,
        held,
        p,
    )
    k3 = derivatives(
        x + h2 * k2[0],
        v + h2 * k2[1],
        pa + h2 * k2[2],
        pb + h2 * k2[3],
        xv + h2 * k2[4],
        u,
        f_load,
        held,
        p,
    )
    k4 = derivatives(
        x + h * k3[0],
        v + h * k3[1],
        pa + h * k3[2],
        pb + h * k3[3],
        xv + h * k3[4],
        u,
        f_load,
        held,
        p,
    )
    h6 = h / 6.0
    xn = x + h6 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0])
    vn = v + h6 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1])
    pan = pa + h6 * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2])
    pbn = pb + h6 * (k1[3] + 2.0 * k2[3] + 2.0 * k3[3] + k4[3])
    xvn = xv + h6 * (k1[4] + 2.0 * k2[4] + 2.0 * k3[4] + k4[4])
    if held:
        vn = 0.0
    else:
        # hard end stops: inelastic (or partly elastic) impact, never penetrated
        bounced = False
        L = p[P_L]
        if xn <= 0.0:
            xn = 0.0
            if vn < 0.0:
                vn = -p[P_REST] * vn
                bounced = vn != 0.0
        elif xn >= L:
            xn = L
            if vn > 0.0:
                vn = -p[P_REST] * vn
                bounced = vn != 0.0
        # stick (Karnopp): the velocity crossed zero, or came within the change that static
        # friction makes in one sub-step (h F_s / M), and the force cannot break the seal free.
        # The band keeps a fixed-step RK4 from chattering across v = 0, where F_f jumps.
        if not smooth and not bounced:
            crossed = (v > 0.0 and vn <= 0.0) or (v < 0.0 and vn >= 0.0)
            near = False
            if not crossed and abs(vn) <= h * p[P_FS] / p[P_M]:
                # only if friction is decelerating the piston fast enough to stop it within
                # one sub-step (an accelerating piston must not be caught by the band)
                fpn = piston_force(xn, pan, pbn, f_load, p)
                vs = vn / p[P_VS]
                ff = p[P_FC] + (p[P_FS] - p[P_FC]) * math.exp(-vs * vs)
                dec = ff + p[P_B] * abs(vn) - math.copysign(1.0, vn) * fpn
                near = dec > 0.0 and abs(vn) <= h * dec / p[P_M]
            if (crossed or near) and _holds(xn, piston_force(xn, pan, pbn, f_load, p), p):
                held = True
                vn = 0.0
    s[S_X], s[S_V], s[S_PA], s[S_PB], s[S_XV] = xn, vn, pan, pbn, xvn
    s[S_HELD] = 1.0 if held else 0.0


@_jit
def advance(
    s: np.ndarray, u: float, f_load: float, dt: float, substeps: int, p: np.ndarray
) -> float:
    """Advance one plant ``s`` (float64[N_STATE], in place) by one sample ``dt`` [s] with the
    command ``u`` held (zero-order hold) and the load ``f_load`` [N]. The command is saturated
    to [-1, 1] (valve saturation); returns the saturated command."""
    u = min(max(u, -1.0), 1.0)
    h = dt / substeps
    for _ in range(substeps):
        _substep(s, u, f_load, h, p)
    return u


@_jit
def simulate(
    states: np.ndarray,
    u: np.ndarray,
    f_load: np.ndarray,
    dt: float,
    substeps: int,
    params: np.ndarray,
) -> np.ndarray:
    """Batched open-loop rollout on the kernel.

    Args:
        states: float64[B, N_STATE] initial states (advanced in place to the final state).
        u: float64[B, T] commands (saturated to [-1, 1]).
        f_load: float64[B, T] external loads F_L [N].
        dt: sample time [s]; substeps: RK4 sub-steps per sample.
        params: float64[B, N_PARAMS] packed parameters (``PlantParams.pack()``), one row a plant.

    Returns:
        float64[B, T + 1, N_STATE] trajectory, the initial state first.
    """
    nb_, nt = u.shape
    out = np.empty((nb_, nt + 1, N_STATE))
    for i in range(nb_):
        out[i, 0] = states[i]
        for k in range(nt):
            advance(states[i], u[i, k], f_load[i, k], dt, substeps, params[i])
            out[i, k + 1] = states[i]
    return out


@_jit
def state_derivative(state: np.ndarray, u: float, f_load: float, params: np.ndarray) -> np.ndarray:
    """eq.(1) derivative of the five physical states as an array (for reference solvers and
    linearization; uses the ``held`` flag in ``state[5]``)."""
    d = derivatives(
        state[0],
        state[1],
        state[2],
        state[3],
        state[4],
        min(max(u, -1.0), 1.0),
        f_load,
        state[S_HELD] != 0.0,
        params,
    )
    return np.array([d[0], d[1], d[2], d[3], d[4]])


# ==== env-level fused step ======================================================================
# Config vector = packed plant params followed by the env's settings.
C_DT, C_NSUB, C_ESCALE, C_DESCALE, C_VSCALE, C_VALPHA, C_RES, C_NSTEPS = range(
    N_PARAMS, N_PARAMS + 8
)
N_CONFIG = N_PARAMS + 8
# Env state = plant state followed by the observer's memory.
S_EPREV, S_YPREV, S_VEST, S_UPREV = range(N_STATE, N_STATE + 4)
N_ENV_STATE = N_STATE + 4
# Episode rows, each of length n_steps + 1 (sample k at t = k·dt).
E_YREF, E_NOISE, E_LOAD, E_YTRUE, E_YMEAS, E_U = range(6)
N_EPISODE_ROWS = 6
OBS_DIM = 10
# Observation bounds (the Box of the env); values are clipped into them.
OBS_LOW = np.array([-10.0, -10.0, -1.0, -1.0, -2.0, -5.0, -1.0, -1.0, 0.0, -1.0], np.float32)
OBS_HIGH = np.array([10.0, 10.0, 1.0, 1.0, 2.0, 5.0, 3.0, 3.0, 1.0, 1.0], np.float32)


@_jit
def _clip(a: float, lo: float, hi: float) -> float:
    return min(max(a, lo), hi)


@_jit
def _observe(
    s: np.ndarray, ep: np.ndarray, c: np.ndarray, k: int, e: float, de: float, obs: np.ndarray
) -> None:
    """Fill ``obs`` (float32[OBS_DIM]) for sample k; see the env's observation table."""
    half = 0.5 * c[P_L]
    n = int(c[C_NSTEPS])
    k1 = k + 1 if k < n else n
    patm, span = c[P_PATM], c[P_PS] - c[P_PATM]
    obs[0] = _clip(e / c[C_ESCALE], -10.0, 10.0)
    obs[1] = _clip(de / c[C_DESCALE], -10.0, 10.0)
    obs[2] = _clip((ep[E_YREF, k] - half) / half, -1.0, 1.0)
    obs[3] = _clip((ep[E_YREF, k1] - half) / half, -1.0, 1.0)
    obs[4] = _clip((ep[E_YMEAS, k] - half) / half, -2.0, 2.0)
    obs[5] = _clip(s[S_VEST] / c[C_VSCALE], -5.0, 5.0)
    obs[6] = _clip((s[S_PA] - patm) / span, -1.0, 3.0)
    obs[7] = _clip((s[S_PB] - patm) / span, -1.0, 3.0)
    obs[8] = k / n
    obs[9] = s[S_UPREV]


@_jit
def _measure(y: float, noise: float, c: np.ndarray) -> float:
    ym = y + noise
    res = c[C_RES]
    if res > 0.0:
        ym = res * math.floor(ym / res + 0.5)
    return ym


@_jit
def env_reset_one(s: np.ndarray, ep: np.ndarray, c: np.ndarray, obs: np.ndarray) -> None:
    """Start a trial: the plant state ``s[:N_STATE]`` and the episode rows E_YREF, E_NOISE,
    E_LOAD are set by the caller; this records sample 0, resets the observer, fills ``obs``."""
    y = s[S_X]
    ym = _measure(y, ep[E_NOISE, 0], c)
    ep[E_YTRUE, 0] = y
    ep[E_YMEAS, 0] = ym
    e = ep[E_YREF, 0] - ym
    s[S_EPREV], s[S_YPREV], s[S_VEST], s[S_UPREV] = e, ym, 0.0, 0.0
    _observe(s, ep, c, 0, e, 0.0, obs)


@_jit
def env_step_one(
    s: np.ndarray, ep: np.ndarray, c: np.ndarray, k: int, u: float, obs: np.ndarray
) -> float:
    """One env step from sample k to k+1: physics, sensor, observer, observation (into ``obs``).

    Returns the reward −(e_meas / e_scale)² of the measured error at k+1, or NaN if the state
    became non-finite (too coarse a sub-step for the parameters).
    """
    dt = c[C_DT]
    u = advance(s, u, ep[E_LOAD, k], dt, int(c[C_NSUB]), c)
    k1 = k + 1
    y = s[S_X]
    ym = _measure(y, ep[E_NOISE, k1], c)
    ep[E_YTRUE, k1] = y
    ep[E_YMEAS, k1] = ym
    ep[E_U, k] = u
    e = ep[E_YREF, k1] - ym
    a = c[C_VALPHA]
    s[S_VEST] = a * s[S_VEST] + (1.0 - a) * (ym - s[S_YPREV]) / dt
    de = e - s[S_EPREV]
    s[S_EPREV], s[S_YPREV], s[S_UPREV] = e, ym, u
    _observe(s, ep, c, k1, e, de, obs)
    if not (
        math.isfinite(s[S_X])
        and math.isfinite(s[S_V])
        and math.isfinite(s[S_PA])
        and math.isfinite(s[S_PB])
    ):
        return math.nan  # the caller raises: the integration diverged
    r = e / c[C_ESCALE]
    return -r * r


@_jit
def env_step(
    s: np.ndarray, ep: np.ndarray, c: np.ndarray, k: int, u: float
) -> tuple[np.ndarray, float]:
    """Single-env step: returns a fresh float32 observation and the reward."""
    obs = np.empty(OBS_DIM, np.float32)
    r = env_step_one(s, ep, c, k, u, obs)
    return obs, r


#: columns of the per-step info array of the batched step
INFO_KEYS = ("k", "t", "y_ref", "y_true", "y_meas", "p_a", "p_b", "u")


@_jit
def _batch_prologue(u: np.ndarray) -> int:
    """Index of the first non-finite command, or -1."""
    for i in range(u.shape[0]):
        if not math.isfinite(u[i]):
            return i
    return -1


@_jit
def _batch_epilogue(
    s: np.ndarray,
    ep: np.ndarray,
    c: np.ndarray,
    k: np.ndarray,
    skip: np.ndarray,
    obs: np.ndarray,
    obs0: np.ndarray,
    trunc: np.ndarray,
    info: np.ndarray,
) -> None:
    """After the batched physics: sample counters, truncation, observations of reset plants and
    the info columns ``INFO_KEYS`` into ``info`` float64[len(INFO_KEYS), B]."""
    for i in range(s.shape[0]):
        if skip[i]:
            obs[i] = obs0[i]
            trunc[i] = False
        else:
            k[i] += 1
            trunc[i] = k[i] >= int(c[i, C_NSTEPS])
        ki = k[i]
        info[0, i] = ki
        info[1, i] = ki * c[i, C_DT]
        info[2, i] = ep[i, E_YREF, ki]
        info[3, i] = s[i, S_X]
        info[4, i] = ep[i, E_YMEAS, ki]
        info[5, i] = s[i, S_PA]
        info[6, i] = s[i, S_PB]
        info[7, i] = ep[i, E_U, ki - 1] if ki > 0 else 0.0


@nb.njit(cache=True, parallel=True, error_model="numpy")
def _physics_parallel(
    s: np.ndarray,
    ep: np.ndarray,
    c: np.ndarray,
    k: np.ndarray,
    u: np.ndarray,
    skip: np.ndarray,
    obs: np.ndarray,
    rew: np.ndarray,
) -> None:
    for i in nb.prange(s.shape[0]):
        if not skip[i]:
            rew[i] = env_step_one(s[i], ep[i], c[i], k[i], u[i], obs[i])


@_jit
def _physics_serial(
    s: np.ndarray,
    ep: np.ndarray,
    c: np.ndarray,
    k: np.ndarray,
    u: np.ndarray,
    skip: np.ndarray,
    obs: np.ndarray,
    rew: np.ndarray,
) -> None:
    # A separate function, not a second compilation of _physics_parallel: numba's on-disk cache
    # keys on the Python function, so two compilations of one function would share one entry.
    for i in range(s.shape[0]):
        if not skip[i]:
            rew[i] = env_step_one(s[i], ep[i], c[i], k[i], u[i], obs[i])


@_jit
def env_step_batch(
    s: np.ndarray,
    ep: np.ndarray,
    c: np.ndarray,
    k: np.ndarray,
    u: np.ndarray,
    skip: np.ndarray,
    obs0: np.ndarray,
    parallel: bool,
) -> tuple[int, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Batched env step over the leading axis (B plants); per-plant arithmetic is exactly that
    of the single env.

    Args:
        s: float64[B, N_ENV_STATE]; ep: float64[B, ROWS, N+1]; c: float64[B, N_CONFIG];
        k: int64[B] sample counters (advanced in place); u: float64[B] commands;
        skip: bool[B] plants not stepped (just reset: their observation is ``obs0[i]``);
        parallel: thread the physics over the cores (numba prange) - worth it for large B.

    Returns:
        (bad, obs float32[B, OBS_DIM], reward float64[B], truncated bool[B],
        info float64[len(INFO_KEYS), B]); ``bad`` ≥ 0 is the index of a non-finite command, in
        which case nothing was stepped.
    """
    bad = _batch_prologue(u)
    b = s.shape[0]
    obs = np.empty((b, OBS_DIM), np.float32)
    rew = np.zeros(b)
    trunc = np.zeros(b, np.bool_)
    info = np.empty((8, b))  # len(INFO_KEYS)
    if bad >= 0:
        return bad, obs, rew, trunc, info
    if parallel:
        _physics_parallel(s, ep, c, k, u, skip, obs, rew)
    else:
        _physics_serial(s, ep, c, k, u, skip, obs, rew)
    _batch_epilogue(s, ep, c, k, skip, obs, obs0, trunc, info)
    return bad, obs, rew, trunc, info
