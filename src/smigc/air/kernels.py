"""The disturbance block's compiled step: steady wind, Dryden / von Kármán turbulence, 1−cosine gust.

Model units inside: ft, ft/s, rad/s, s. The method, equations and sources are in
``docs/air.md``; this docstring is the contract with the engine.

Block interface
---------------
``air_params = smigc.air.pack(wind, turbulence, gust, step_s)``
    Python, once per run: the three configs (each may be None) and the plant step (s) → a 1-D
    float64 array of :data:`P_SIZE` (SI → model units here, :data:`AIR_PARAMS`).
``air_state = smigc.air.initial_state(air_params)``
    Python: a 1-D float64 array of :data:`S_SIZE` (filter states, their discretised
    coefficients, the gust's start). The engine carries it between chunks; it is the block's
    whole memory.
``air_step(air_params, air_state, k, t_s, altitude_ft, airspeed_fps, distance_ft, out)``
    Compiled; call once per update (every ``step_s`` of :func:`smigc.air.pack`), at its start, with

    - ``k`` (int): the update's index (t_s = k step_s); kept for blocks keyed by time (the
      turbulence is keyed by its field samples, below);
    - ``t_s`` (float, s): the time at the update's start (starts the gust);
    - ``altitude_ft`` (ft above the flat ground), ``airspeed_fps`` (true airspeed, ft/s, relative
      to the steady wind): where and how fast the aircraft flies at t_s (the turbulence needs
      only the altitude: its field is frozen, a function of distance);
    - ``distance_ft`` (ft): the distance flown through the air since the start, ∫ V dt. The
      1−cosine gust is a function of it (MIL-F-8785C 3.7.3), and so is the turbulence: a frozen
      field sampled every ``AIRP.spacing_ft`` of flight, sample j drawn from a counter keyed by j,
      so a seed gives the same field whatever the chunking, threads, workers or speed;
    - ``out`` (float64, at least :data:`AIR_OUT_SIZE`): written, the disturbance to hold
      (zero-order) over the step [t_s, t_s + step_s):

      ===========  =======================  ====================================================
      index        name                     meaning
      ===========  =======================  ====================================================
      0, 1, 2      OUT.wind_n/e/d_fps       steady wind (with shear) in NED, ft/s (inertial)
      3, 4, 5      OUT.gust_u/v/w_fps       air-mass velocity in body axes, ft/s: turbulence
                                            plus the discrete gust
      6, 7, 8      OUT.gust_p/q/r_rps       turbulence rotation rates p_g, q_g, r_g, body, rad/s
      ===========  =======================  ====================================================

    The turbulence written is the field's last sample at or behind ``distance_ft``: the call
    first advances the forming filters over every sample passed since the last call (none, one
    or several). It is stationary from the first call on (the filter states start from their
    stationary distribution, at the first call's distance). Call it with non-decreasing
    distances, carrying ``air_state`` across chunks: the state is what makes a call follow the
    one before.

With everything off (``air_params[AIRP.on] == 0``, tested first) ``air_step`` zeroes ``out`` and
returns; an engine may also test that flag itself and skip the call.

How the engine uses ``out`` (``docs/air.md``): the F-16 states stay relative to the steady air
mass; the aerodynamics see u_a = u − out[3], v_a = v − out[4], w_a = w − out[5] (V, α, β
recomputed from them) and p_a = p − out[6], q_a = q − out[7], r_a = r − out[8]; the position
kinematics add out[0:3] to the air-relative NED velocity (ḣ gets −out[2]).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from smigc.air.discretise import (
    MAX_ORDER,
    MAX_TERMS,
    add_congruence,
    cholesky_psd,
    discretise_filter,
    square,
)
from smigc.air.layout import (  # noqa: F401  (re-exported: the air block's names)
    AIR_OUT,
    AIR_OUT_SIZE,
    AIR_PARAMS,
    AIR_STATE,
    AIRP,
    AIRS,
    ALT_REFRESH_FLOOR_FT,
    CH,
    CHAIN,
    CHAIN_P,
    CHAIN_STRIDE,
    CHAIN_U,
    CHAIN_V,
    CHAIN_W,
    DRAWS_MAX,
    GRID_SLACK,
    N_CHAINS,
    OUT,
    P_SIZE,
    S_SIZE,
    START_CHANNEL_OFFSET,
    V_MIN_FPS,
)
from smigc.air.milspec import sigma_length_fps_ft
from smigc.f16.numerics import INLINE
from smigc.rng import draw_key, stream_normal
from smigc.stack import stack_array

_CACHE = True

# ---- forming filters in the normalised variable λ = s L / V (ascending powers) --------------
# Dryden (MIL-F-8785C 3.7.2.1): u: 1/(1+λ); v, w: (1+√3 λ)/(1+λ)².
# von Kármán, MIL-HDBK-1797's rational approximation (also MATLAB's Aerospace Blockset):
# u: (1+0.25λ)/(1+1.357λ+0.1987λ²); v, w: (1+2.7478λ+0.3398λ²)/(1+2.9958λ+1.9754λ²+0.1539λ³),
# where MIL-HDBK-1797 writes 2L_v, 2L_w for our L_v, L_w (MIL-F-8785C convention).
DRYDEN_U_NUM = np.array([1.0, 0.0, 0.0, 0.0])
DRYDEN_U_DEN = np.array([1.0, 1.0, 0.0, 0.0])
DRYDEN_VW_NUM = np.array([1.0, math.sqrt(3.0), 0.0, 0.0])
DRYDEN_VW_DEN = np.array([1.0, 2.0, 1.0, 0.0])
VK_U_NUM = np.array([1.0, 0.25, 0.0, 0.0])
VK_U_DEN = np.array([1.0, 1.357, 0.1987, 0.0])
VK_VW_NUM = np.array([1.0, 2.7478, 0.3398, 0.0])
VK_VW_DEN = np.array([1.0, 2.9958, 1.9754, 0.1539])


def chain_orders(model_code: int, angular: bool) -> tuple[int, int, int, int]:
    """Orders of the u, v, w, p chains for a model code (1 Dryden, 2 von Kármán)."""
    if model_code == 0:
        return (0, 0, 0, 0)
    base_u, base_vw = (1, 2) if model_code == 1 else (2, 3)
    extra = 1 if angular else 0
    return (base_u, base_vw + extra, base_vw + extra, extra)


# ---- white noise ---------------------------------------------------------------------------------
# ---- steady wind ---------------------------------------------------------------------------------
@njit(cache=_CACHE)
def shear_factor(params, altitude_ft):
    """W(h) / W_ref of the shear law at ``altitude_ft`` (ft above ground); 1 without shear."""
    kind = params[AIRP.shear_kind]
    if kind == 0.0:
        return 1.0
    h = min(altitude_ft, params[AIRP.shear_ceiling_ft])
    if kind == 1.0:
        if h <= 0.0:
            return 0.0
        return (h / params[AIRP.shear_ref_ft]) ** params[AIRP.shear_exponent]
    z0 = params[AIRP.shear_z0_ft]
    if h <= z0:
        return 0.0
    return math.log(h / z0) / math.log(params[AIRP.shear_ref_ft] / z0)


@njit(cache=_CACHE)
def wind_ned_fps(params, altitude_ft, out):
    """Steady wind (north, east, down) in ft/s at ``altitude_ft`` into ``out[0:3]``."""
    f = shear_factor(params, altitude_ft)
    out[0] = params[AIRP.wind_n_fps] * f
    out[1] = params[AIRP.wind_e_fps] * f
    out[2] = params[AIRP.wind_d_fps]


@njit(cache=_CACHE)
def wind_gradient_ned_per_s(params, altitude_ft, out):
    """d(wind NED)/d(altitude) in (ft/s)/ft at ``altitude_ft`` into ``out[0:3]`` (0 without shear).

    For an engine that wants the shear's inertial term: with states relative to the air, the
    wind's rate along the path, (dW/dh) ḣ, is an apparent acceleration −dW/dt.
    """
    kind = params[AIRP.shear_kind]
    g = 0.0
    h = altitude_ft
    if kind != 0.0 and h < params[AIRP.shear_ceiling_ft]:
        if kind == 1.0 and h > 0.0:
            p = params[AIRP.shear_exponent]
            g = p * (h / params[AIRP.shear_ref_ft]) ** p / h
        elif kind == 2.0 and h > params[AIRP.shear_z0_ft]:
            g = 1.0 / (h * math.log(params[AIRP.shear_ref_ft] / params[AIRP.shear_z0_ft]))
    out[0] = params[AIRP.wind_n_fps] * g
    out[1] = params[AIRP.wind_e_fps] * g
    out[2] = 0.0


# ---- discrete gust ------------------------------------------------------------------------------
@njit(cache=_CACHE)
def gust_factor(shape_code, x_ft, length_ft):
    """The 1−cosine gust's profile (0..1) at distance ``x_ft`` into a gust of ``length_ft``.

    shape 0 (the full bump): (1 − cos(2π x / L)) / 2 on [0, L], zero outside (peak 1 at L / 2);
    shape 1 (MIL-F-8785C 3.7.3, the default): (1 − cos(π x / L)) / 2 on [0, L], 1 beyond.
    """
    if x_ft <= 0.0:
        return 0.0
    if shape_code == 0.0:
        if x_ft >= length_ft:
            return 0.0
        return 0.5 * (1.0 - math.cos(2.0 * math.pi * x_ft / length_ft))
    if x_ft >= length_ft:
        return 1.0
    return 0.5 * (1.0 - math.cos(math.pi * x_ft / length_ft))


@njit(cache=_CACHE)
def _gust(params, state, t_s, distance_ft, out):
    if state[AIRS.gust_started] == 0.0:
        if t_s < params[AIRP.gust_start_s] - 1e-9 * params[AIRP.step_s]:
            return
        state[AIRS.gust_started] = 1.0
        state[AIRS.gust_x0_ft] = distance_ft
    f = gust_factor(params[AIRP.gust_shape], distance_ft - state[AIRS.gust_x0_ft], params[AIRP.gust_length_ft])
    if f == 0.0:
        return
    a = params[AIRP.gust_amplitude_fps] * f
    out[OUT.gust_u_fps] += a * params[AIRP.gust_dir]
    out[OUT.gust_v_fps] += a * params[AIRP.gust_dir + 1]
    out[OUT.gust_w_fps] += a * params[AIRP.gust_dir + 2]


@njit(cache=_CACHE)
def _companion(num, den, order, gain, tau_s, A, B, c_lin):
    """Controllable canonical form of gain · N(τ s) / D(τ s) (ascending coefficients, deg N < deg D).

    ``A`` must come zeroed; its leading ``order`` block, ``B`` and ``c_lin`` are written.
    """
    lead = den[order]
    for i in range(order):
        if i + 1 < order:
            A[i, i + 1] = 1.0 / tau_s
        A[order - 1, i] = -den[i] / lead / tau_s
        B[i] = 0.0
        c_lin[i] = num[i] / lead
    B[order - 1] = gain / tau_s


@njit(cache=_CACHE)
def _store_chain(state, chain, n, A, B, c_lin, c_ang, dt, mats, a):
    base = AIRS.chains + chain * CHAIN_STRIDE
    Phi = mats[0]
    Qd = mats[1]
    G = mats[2]
    for i in range(MAX_ORDER):
        for j in range(MAX_ORDER):
            Phi[i, j] = 0.0
            Qd[i, j] = 0.0
            G[i, j] = 0.0
    discretise_filter(A, B, n, dt, Phi, Qd, mats[3:], a)
    cholesky_psd(Qd, n, G)
    for i in range(MAX_ORDER):
        for j in range(MAX_ORDER):
            state[base + CH.phi + i * MAX_ORDER + j] = Phi[i, j]
            state[base + CH.g + i * MAX_ORDER + j] = G[i, j]
        state[base + CH.lin + i] = c_lin[i]
        state[base + CH.ang + i] = c_ang[i]


@njit(cache=_CACHE)
def filter_matrices(params, chain, airspeed_fps, altitude_ft, A, B, c_lin, c_ang):
    """Continuous forming filter of one chain: see :func:`_filter_matrices`; returns its order."""
    sl = np.empty(6)
    _sigma_length(params, altitude_ft, sl)
    return _filter_matrices(params, chain, airspeed_fps, A, B, c_lin, c_ang, sl)


@njit(cache=_CACHE, **INLINE)
def _sigma_length(params, altitude_ft, sl):
    """σ_u, σ_v, σ_w (ft/s) and L_u, L_v, L_w (ft) into ``sl``: the explicit ones, or
    MIL-HDBK-1797's at the altitude."""
    if params[AIRP.turb_intensity] == 0.0:
        for i in range(3):
            sl[i] = params[AIRP.turb_sigma_fps]
            sl[3 + i] = params[AIRP.turb_length_ft]
    else:
        sigma_length_fps_ft(altitude_ft, int(params[AIRP.turb_intensity]), int(params[AIRP.turb_model]), sl)


@njit(cache=_CACHE)
def _filter_matrices(params, chain, airspeed_fps, A, B, c_lin, c_ang, sl):
    """Continuous forming filter of one chain: dx = A x dt + B dW, gusts c_lin·x and c_ang·x.

    Chains: 0 u_g; 1 v_g (and r_g); 2 w_g (and q_g); 3 p_g. The spectra are one-sided in ω
    (rad/s), ∫_0^∞ Φ dω = σ², so the filter driven by unit white noise has |H(iω)|² = π Φ(ω).
    ``sl`` holds σ and L (:func:`_sigma_length`). Returns the order n (0 for a chain that is off).
    """
    model = params[AIRP.turb_model]
    angular = params[AIRP.turb_angular] != 0.0
    V = max(airspeed_fps, V_MIN_FPS)
    b = params[AIRP.wingspan_ft]
    for i in range(MAX_ORDER):
        c_lin[i] = 0.0
        c_ang[i] = 0.0
        B[i] = 0.0
        for j in range(MAX_ORDER):
            A[i, j] = 0.0
    if chain == CHAIN_P:
        if not angular:
            return 0
        sigma_w, L_w = sl[2], sl[5]
        tau_p = 4.0 * b / (math.pi * V)
        gain = math.sqrt(math.pi * 0.8 / V) * sigma_w * (math.pi / (4.0 * b)) ** (1.0 / 6.0) / L_w ** (1.0 / 3.0)
        A[0, 0] = -1.0 / tau_p
        B[0] = gain / tau_p
        c_lin[0] = 1.0
        return 1
    sigma, L = sl[chain], sl[3 + chain]
    tau = L / V
    if chain == CHAIN_U:
        num, den = (DRYDEN_U_NUM, DRYDEN_U_DEN) if model == 1.0 else (VK_U_NUM, VK_U_DEN)
        n = 1 if model == 1.0 else 2
        _companion(num, den, n, sigma * math.sqrt(2.0 * tau), tau, A, B, c_lin)
        return n
    num, den = (DRYDEN_VW_NUM, DRYDEN_VW_DEN) if model == 1.0 else (VK_VW_NUM, VK_VW_DEN)
    n = 2 if model == 1.0 else 3
    _companion(num, den, n, sigma * math.sqrt(tau), tau, A, B, c_lin)
    if not angular:
        return n
    # q_g = -(s/V)/(1 + (4b/πV) s) w_g and r_g = +(s/V)/(1 + (3b/πV) s) v_g (MIL-F-8785C, upper
    # signs), as (gust − lagged gust) / (V τ_a), the lagged gust one more state.
    if chain == CHAIN_W:
        tau_a, sign = 4.0 * b / (math.pi * V), -1.0
    else:
        tau_a, sign = 3.0 * b / (math.pi * V), 1.0
    for j in range(n):
        A[n, j] = c_lin[j] / tau_a
        c_ang[j] = sign * c_lin[j] / (V * tau_a)
    A[n, n] = -1.0 / tau_a
    c_ang[n] = -sign / (V * tau_a)
    return n + 1


DISTANCE_SPEED = 1.0
"""The filters are stepped in distance: their "airspeed" is 1 ft per ft (:func:`refresh`)."""

_MAT = MAX_ORDER * MAX_ORDER
_MATS_8 = 8 * _MAT
_VECS_4 = 4 * MAX_ORDER
_SERIES = MAX_TERMS * MAX_ORDER
_START_DRAWS = N_CHAINS * MAX_ORDER + 1
"""Sizes of the refreshes' stack scratch (:func:`smigc.stack.stack_array`): the block runs without
numba's reference counting, so nothing in it allocates."""


@njit(cache=_CACHE, **INLINE)
def _zeroed(a):
    """``a`` filled with zeros (returns it, for stack arrays)."""
    for i in range(a.shape[0]):
        a[i] = 0.0
    return a


@njit(cache=_CACHE, _nrt=False)
def refresh(params, state, altitude_ft):
    """Recompute every chain's exact discrete coefficients over one sample spacing at this
    altitude (ft): the filters in distance, i.e. at V = 1 ft/s over a "step" of the spacing in ft
    (Φ and Q_d depend on V Δt alone, docs/air.md §5)."""
    mats = stack_array(_MATS_8).reshape((8, MAX_ORDER, MAX_ORDER))
    vecs = stack_array(_VECS_4).reshape((4, MAX_ORDER))
    a = stack_array(_SERIES).reshape((MAX_TERMS, MAX_ORDER))
    sl = stack_array(6)
    A = mats[0]
    B, c_lin, c_ang = vecs[0], vecs[1], vecs[2]
    spacing_ft = params[AIRP.spacing_ft]
    _sigma_length(params, altitude_ft, sl)
    for chain in range(N_CHAINS):
        n = _filter_matrices(params, chain, DISTANCE_SPEED, A, B, c_lin, c_ang, sl)
        state[AIRS.chains + chain * CHAIN_STRIDE + CH.order] = n
        if n > 0:
            _store_chain(state, chain, n, A, B, c_lin, c_ang, spacing_ft, mats[1:], a)
    for i in range(6):
        state[AIRS.sigma_length + i] = sl[i]
    state[AIRS.alt_ft] = altitude_ft
    state[AIRS.refreshes] += 1.0


@njit(cache=_CACHE, **INLINE)
def _load_chain(state, base, n, Phi, Q):
    """A chain's stored Φ and its step-noise covariance Q_d = G Gᵀ (from the stored Cholesky
    factor G) into the leading n×n blocks of ``Phi`` and ``Q``."""
    for i in range(n):
        for j in range(n):
            Phi[i, j] = state[base + CH.phi + i * MAX_ORDER + j]
            acc = 0.0
            for m in range(n):
                acc += state[base + CH.g + i * MAX_ORDER + m] * state[base + CH.g + j * MAX_ORDER + m]
            Q[i, j] = acc


@njit(cache=_CACHE, _nrt=False)
def _stationary_start(params, state):
    """Draw every chain's state from its stationary covariance P = Σ_m Φ^m Q_d Φ^mᵀ (by doubling)."""
    F = _zeroed(stack_array(_MAT)).reshape((MAX_ORDER, MAX_ORDER))
    P = _zeroed(stack_array(_MAT)).reshape((MAX_ORDER, MAX_ORDER))
    W = stack_array(_MAT).reshape((MAX_ORDER, MAX_ORDER))
    Z = stack_array(_MAT).reshape((MAX_ORDER, MAX_ORDER))
    Gs = _zeroed(stack_array(_MAT)).reshape((MAX_ORDER, MAX_ORDER))
    draws = stack_array(_START_DRAWS)
    _draws(np.int64(params[AIRP.turb_seed]), 0, START_CHANNEL_OFFSET, state, draws)
    j0 = 0
    for chain in range(N_CHAINS):
        base = AIRS.chains + chain * CHAIN_STRIDE
        n = int(state[base + CH.order])
        _load_chain(state, base, n, F, P)
        for _ in range(80):
            add_congruence(F, P, n, W, Z)
            square(F, n, W)
            biggest = 0.0
            for i in range(n):
                for j in range(n):
                    biggest = max(biggest, abs(F[i, j]))
            if biggest < 1e-30:
                break
        cholesky_psd(P, n, Gs)
        for i in range(n):
            acc = 0.0
            for j in range(i + 1):
                acc += Gs[i, j] * draws[j0 + j]
            state[base + CH.x + i] = acc
        j0 += n


@njit(cache=_CACHE, **INLINE)
def _draws(seed, k, channel0, state, out):
    """All of field sample ``k``'s standard normal draws, state by state across the chains.

    Draw j (chains u, v, w, p in turn, each state in order) is draw j of the stream
    :func:`smigc.rng.stream_normal` keyed by ``draw_key(seed, k, channel0)``. Returns how many
    were made.
    """
    total = 0
    for chain in range(N_CHAINS):
        total += int(state[AIRS.chains + chain * CHAIN_STRIDE + CH.order])
    key = draw_key(seed, k, channel0)
    for j in range(total):
        out[j] = stream_normal(key, j)
    return total


@njit(cache=_CACHE, **INLINE)
def _refresh_needed(params, state, altitude_ft):
    """Whether σ or L moved by the tolerance since the coefficients were computed.

    σ and L are only recomputed (about 10 ns, :func:`_sigma_length_moved`) once the altitude
    has moved by ``tol`` of itself (floor 100 ft) since the last comparison, so steady flight
    costs a few comparisons a call, inlined into the block. The airspeed never refreshes
    them: the filters are stepped in distance. A tolerance of 0 refreshes at every call.
    """
    tol = params[AIRP.refresh_tol]
    if tol == 0.0:
        return True
    if params[AIRP.turb_intensity] == 0.0:
        return False
    h0 = state[AIRS.alt_ft]
    if abs(altitude_ft - h0) < tol * max(h0, ALT_REFRESH_FLOOR_FT):
        return False
    return _sigma_length_moved(params, state, altitude_ft)


@njit(cache=_CACHE, _nrt=False)
def _sigma_length_moved(params, state, altitude_ft):
    """σ and L at ``altitude_ft`` (recorded as the altitude last compared): whether any moved
    by the refresh tolerance from those of the coefficients."""
    tol = params[AIRP.refresh_tol]
    state[AIRS.alt_ft] = altitude_ft
    sl = state[AIRS.sigma_length_now : AIRS.sigma_length_now + 6]
    sigma_length_fps_ft(altitude_ft, int(params[AIRP.turb_intensity]), int(params[AIRP.turb_model]), sl)
    for i in range(6):
        cached = state[AIRS.sigma_length + i]
        if abs(sl[i] - cached) >= tol * max(cached, 1e-3):
            return True
    return False


@njit(cache=_CACHE, **INLINE)
def _turbulence(params, state, altitude_ft, distance_ft, out):
    """Advance the frozen field to the last sample at or behind ``distance_ft``, then write it.

    The field's outputs are recomputed once, after whatever changed the states (the stationary
    start, the advances) or the output rows (a refresh of σ and L)."""
    changed = False
    if state[AIRS.fresh] != 0.0:
        refresh(params, state, altitude_ft)
        _stationary_start(params, state)
        state[AIRS.grid0_ft] = distance_ft
        state[AIRS.grid_j] = 0.0
        state[AIRS.next_ft] = distance_ft + (1.0 - GRID_SLACK) * params[AIRP.spacing_ft]
        state[AIRS.fresh] = 0.0
        changed = True
    elif _refresh_needed(params, state, altitude_ft):
        refresh(params, state, altitude_ft)
        changed = True
    following = state[AIRS.next_ft]
    if distance_ft >= following:
        spacing, grid0 = params[AIRP.spacing_ft], state[AIRS.grid0_ft]
        j = state[AIRS.grid_j]
        seed = np.int64(params[AIRP.turb_seed])
        while distance_ft >= following:
            j += 1.0
            _advance(seed, np.int64(j), state)
            following = grid0 + (j + 1.0 - GRID_SLACK) * spacing
        state[AIRS.grid_j] = j
        state[AIRS.next_ft] = following
        changed = True
    if changed:
        _field(state)
    out[OUT.gust_u_fps] = state[AIRS.field]
    out[OUT.gust_v_fps] = state[AIRS.field + 1]
    out[OUT.gust_w_fps] = state[AIRS.field + 2]
    out[OUT.gust_p_rps] = state[AIRS.field + 3]
    out[OUT.gust_q_rps] = state[AIRS.field + 4]
    out[OUT.gust_r_rps] = state[AIRS.field + 5]


@njit(cache=_CACHE, **INLINE)
def _field(state):
    """The turbulence of the filter states into ``state[AIRS.field:AIRS.field + 6]``: each chain's
    output rows (4-wide, zero-padded) times its state."""
    for chain in range(N_CHAINS):
        base = AIRS.chains + chain * CHAIN_STRIDE
        if state[base + CH.order] == 0.0:
            continue
        lin = (
            state[base + CH.lin] * state[base + CH.x]
            + state[base + CH.lin + 1] * state[base + CH.x + 1]
            + state[base + CH.lin + 2] * state[base + CH.x + 2]
            + state[base + CH.lin + 3] * state[base + CH.x + 3]
        )
        ang = (
            state[base + CH.ang] * state[base + CH.x]
            + state[base + CH.ang + 1] * state[base + CH.x + 1]
            + state[base + CH.ang + 2] * state[base + CH.x + 2]
            + state[base + CH.ang + 3] * state[base + CH.x + 3]
        )
        if chain == CHAIN_U:
            state[AIRS.field] = lin
        elif chain == CHAIN_V:
            state[AIRS.field + 1] = lin
            state[AIRS.field + 5] = ang
        elif chain == CHAIN_W:
            state[AIRS.field + 2] = lin
            state[AIRS.field + 4] = ang
        else:
            state[AIRS.field + 3] = lin


@njit(cache=_CACHE, **INLINE)
def _advance(seed, j, state):
    """Every chain's filter state from field sample j - 1 to sample j: x ← Φ x + G e_j, the
    draws e_j those of sample j (:func:`_draws` at channel 0, into the state's scratch)."""
    e = AIRS.scratch
    _draws(seed, j, 0, state, state[AIRS.scratch : AIRS.scratch + DRAWS_MAX])
    j0 = 0
    xn = AIRS.scratch + DRAWS_MAX
    for chain in range(N_CHAINS):
        base = AIRS.chains + chain * CHAIN_STRIDE
        n = int(state[base + CH.order])
        # 4-wide inner products over all 4 rows: the zero padding of Φ and G beyond the order n
        # keeps the padded states at zero, and the loops have constant bounds (no branches).
        x0 = state[base + CH.x]
        x1 = state[base + CH.x + 1]
        x2 = state[base + CH.x + 2]
        x3 = state[base + CH.x + 3]
        e0 = state[e + j0]
        e1 = state[e + j0 + 1]
        e2 = state[e + j0 + 2]
        e3 = state[e + j0 + 3]
        for i in range(MAX_ORDER):
            row = base + i * MAX_ORDER
            state[xn + i] = (
                state[row + CH.phi] * x0
                + state[row + CH.phi + 1] * x1
                + state[row + CH.phi + 2] * x2
                + state[row + CH.phi + 3] * x3
                + state[row + CH.g] * e0
                + state[row + CH.g + 1] * e1
                + state[row + CH.g + 2] * e2
                + state[row + CH.g + 3] * e3
            )
        for i in range(MAX_ORDER):
            state[base + CH.x + i] = state[xn + i]
        j0 += n


@njit(cache=_CACHE, _nrt=False)
def air_step(air_params, air_state, k, t_s, altitude_ft, airspeed_fps, distance_ft, out):
    """Disturbance at the start of update ``k`` into ``out[0:9]`` (the turbulence advanced first
    to the last field sample at or behind ``distance_ft``).

    Parameters
    ----------
    air_params : ndarray of float64, (P_SIZE,)
        From :func:`smigc.air.pack`.
    air_state : ndarray of float64, (S_SIZE,)
        From :func:`smigc.air.initial_state`; updated in place.
    k : int
        Update index (the turbulence does not use it: its draws are keyed by field sample).
    t_s : float
        Time at the step's start, s.
    altitude_ft : float
        Altitude above the ground, ft.
    airspeed_fps : float
        True airspeed relative to the steady wind, ft/s (not used by the blocks of this module).
    distance_ft : float
        Distance flown through the air since the start, ft (non-decreasing from call to call).
    out : ndarray of float64, (>= AIR_OUT_SIZE,)
        Written: wind N/E/D ft/s (NED), gust u/v/w ft/s (body), gust p/q/r rad/s (body).
    """
    _air_step(air_params, air_state, t_s, altitude_ft, distance_ft, out)


@njit(cache=_CACHE, **INLINE)
def _air_step(air_params, air_state, t_s, altitude_ft, distance_ft, out):
    """:func:`air_step`'s body, inlined into it and into :func:`air_block` (the engine's block
    is then one call, not a call of a call: ~7 ns a block call)."""
    for i in range(AIR_OUT_SIZE):
        out[i] = 0.0
    if air_params[AIRP.on] == 0.0:
        return
    if air_params[AIRP.wind_on] != 0.0:
        wind_ned_fps(air_params, altitude_ft, out)
    if air_params[AIRP.turb_model] != 0.0:
        _turbulence(air_params, air_state, altitude_ft, distance_ft, out)
    if air_params[AIRP.gust_on] != 0.0:
        _gust(air_params, air_state, t_s, distance_ft, out)


@njit(cache=_CACHE, _nrt=False)
def air_block(air_params, air_state, k, t_s, altitude_ft, airspeed_fps, distance_ft, out):
    """:func:`air_step` with the engine's block signature (:data:`smigc.engine.AIR_SIGNATURE`);
    returns 0. The engine receives it as a function pointer, so still-air runs never compile it."""
    _air_step(air_params, air_state, t_s, altitude_ft, distance_ft, out)
    return 0


@njit(cache=_CACHE)
def air_sequence(air_params, air_state, k0, k1, altitude_ft, airspeed_fps, out_seq):
    """Run ``air_step`` for steps k0..k1-1 at a fixed altitude and airspeed (tests, benchmarks).

    The distance flown is ``airspeed_fps * t``. ``out_seq`` has shape (k1 - k0, >= AIR_OUT_SIZE).
    """
    dt = air_params[AIRP.step_s]
    out = np.empty(AIR_OUT_SIZE)
    for k in range(k0, k1):
        t = k * dt
        air_step(air_params, air_state, k, t, altitude_ft, airspeed_fps, airspeed_fps * t, out)
        for i in range(AIR_OUT_SIZE):
            out_seq[k - k0, i] = out[i]
