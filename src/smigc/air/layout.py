"""The air block's vectors and their indices: parameters ``AP`` (``P_*``), outputs (``OUT_*``)
and state ``AS`` (``S_*``, the filter chains' blocks ``C_*``), with the constants their sizes
and refresh rules depend on (model units: ft, s)."""

from __future__ import annotations

from smigc.air.discretise import MAX_ORDER

# ---- parameter vector ------------------------------------------------------------------------
(
    P_ON,
    P_STEP_S,
    P_WIND_ON,
    P_WIND_N_FPS,
    P_WIND_E_FPS,
    P_WIND_D_FPS,
    P_SHEAR_KIND,
    P_SHEAR_REF_FT,
    P_SHEAR_EXPONENT,
    P_SHEAR_Z0_FT,
    P_SHEAR_CEILING_FT,
    P_TURB_MODEL,
    P_TURB_INTENSITY,
    P_TURB_SIGMA_FPS,
    P_TURB_LENGTH_FT,
    P_TURB_ANGULAR,
    P_TURB_SEED,
    P_WINGSPAN_FT,
    P_REFRESH_TOL,
    P_GUST_ON,
    P_GUST_START_S,
    P_GUST_LENGTH_FT,
    P_GUST_AMPLITUDE_FPS,
    P_GUST_DIR_X,
    P_GUST_DIR_Y,
    P_GUST_DIR_Z,
    P_GUST_SHAPE,
    P_SPACING_FT,
    P_SIZE,
) = range(29)
"""Parameter indices. Codes: shear 0 none, 1 power, 2 log; turbulence model 0 none, 1 Dryden,
2 von Kármán; intensity 0 explicit σ/L, 1 light, 2 moderate, 3 severe; gust shape 0
one-minus-cosine, 1 ramp. ``P_STEP_S`` is the interval between calls (s), ``P_SPACING_FT`` the
distance between the frozen turbulence field's samples (ft)."""

# ---- outputs -----------------------------------------------------------------------------------
(
    OUT_WIND_N_FPS,
    OUT_WIND_E_FPS,
    OUT_WIND_D_FPS,
    OUT_GUST_U_FPS,
    OUT_GUST_V_FPS,
    OUT_GUST_W_FPS,
    OUT_GUST_P_RPS,
    OUT_GUST_Q_RPS,
    OUT_GUST_R_RPS,
    AIR_OUT_SIZE,
) = range(10)

# ---- state vector ------------------------------------------------------------------------------
S_FRESH = 0
"""1 until the first step has drawn the filters' stationary start."""
S_GRID0_FT = 1
"""Distance flown at the first call, ft: the turbulence field's sample j lies at S_GRID0_FT + j
spacing."""
S_ALT_FT = 2
"""Altitude at which σ and L were last compared with those of the coefficients, ft."""
S_GUST_STARTED = 3
S_GUST_X0_FT = 4
"""Distance flown when the gust started, ft."""
S_REFRESHES = 5
"""How many times the coefficients were recomputed (diagnostic)."""
S_SIGMA_LENGTH = 6
"""σ_u, σ_v, σ_w (ft/s), L_u, L_v, L_w (ft) the coefficients were computed with (6 slots)."""
S_SIGMA_LENGTH_NOW = 12
"""Work slots: σ and L at the current altitude (6 slots)."""
S_GRID_J = 18
"""Index j of the field sample the filter states hold (the last one the aircraft has passed)."""
S_NEXT_FT = 19
"""Distance at which sample j + 1 is passed (less the slack :data:`GRID_SLACK`), ft."""
S_FIELD = 20
"""The turbulence at sample j: u_g, v_g, w_g (ft/s), p_g, q_g, r_g (rad/s), body axes (6 slots)."""
S_CHAIN0 = 26
# Inside one chain's block: order, filter state x, transition Φ, noise factor G (Q_d = G Gᵀ),
# output rows of the linear (or p) gust and of the angular gust the chain also drives.
C_ORDER = 0
C_X = 1
C_PHI = C_X + MAX_ORDER
C_G = C_PHI + MAX_ORDER * MAX_ORDER
C_LIN = C_G + MAX_ORDER * MAX_ORDER
C_ANG = C_LIN + MAX_ORDER
CHAIN_STRIDE = C_ANG + MAX_ORDER
CHAIN_U, CHAIN_V, CHAIN_W, CHAIN_P = 0, 1, 2, 3
N_CHAINS = 4
S_SCRATCH = S_CHAIN0 + N_CHAINS * CHAIN_STRIDE
"""Work space of one step (the draws and the new filter state), so that a step allocates nothing.
Only draws are written to its first DRAWS_MAX slots (zero beyond the step's draws): the step's
4-wide loops multiply the slots past a chain's order by the zero padding of G."""
DRAWS_MAX = N_CHAINS * MAX_ORDER
S_SIZE = S_SCRATCH + DRAWS_MAX + MAX_ORDER
START_CHANNEL_OFFSET = 32
"""Sample j's draws are the stream :func:`smigc.rng.stream_normal` keyed by ``draw_key(seed, j, 0)``,
draws 0, 1, ... (one per filter state, across the chains in order u, v, w, p); the stationary
start (sample 0) uses the stream keyed at channel 32. The seed is not the sensors'
(:func:`smigc.air.turbulence_seed`)."""

V_MIN_FPS = 1.0
"""Airspeed floor of the filters (the spectra are functions of ω / V)."""
GRID_SLACK = 1e-9
"""A sample is passed once the distance is within this fraction of a spacing of it (round-off
in the distance must not move a sample by a call)."""
ALT_REFRESH_FLOOR_FT = 100.0
"""The altitude change that refreshes σ, L is ``tol * max(alt, this)``."""
