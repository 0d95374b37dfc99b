"""The air block's declared vectors (:mod:`smigc.layouts`): parameters :data:`AIR_PARAMS`
(``AIRP``), outputs :data:`AIR_OUT` (``OUT``), state :data:`AIR_STATE` (``AIRS``) with the filter
chains' blocks :data:`CHAIN` (``CH``), and the constants their sizes and refresh rules depend on
(model units: ft, s)."""

from __future__ import annotations

from smigc.air.discretise import MAX_ORDER
from smigc.layouts import Layout, Slot
from smigc.units import FT_TO_M

AIR_PARAMS = Layout(
    "AirParams",
    (
        Slot("on", "-", "1 when any of wind, turbulence or gust is on"),
        Slot("step_s", "s", "interval between the block's calls"),
        Slot("wind_on", "-", "1: steady wind"),
        Slot("wind_n_fps", "ft/s", "steady wind (the air mass's velocity) at the reference altitude, north"),
        Slot("wind_e_fps", "ft/s", "steady wind, east"),
        Slot("wind_d_fps", "ft/s", "steady wind, down"),
        Slot("shear_kind", "-", "shear: 0 none, 1 power law, 2 logarithmic"),
        Slot("shear_ref_ft", "ft", "altitude of the stated wind"),
        Slot("shear_exponent", "-", "power-law exponent"),
        Slot("shear_z0_ft", "ft", "roughness length of the log law"),
        Slot("shear_ceiling_ft", "ft", "altitude above which the shear stops"),
        Slot("turb_model", "-", "turbulence: 0 none, 1 Dryden, 2 von Karman"),
        Slot("turb_intensity", "-", "0 explicit sigma and L, 1 light, 2 moderate, 3 severe"),
        Slot("turb_sigma_fps", "ft/s", "explicit sigma (intensity 0)"),
        Slot("turb_length_ft", "ft", "explicit scale length (intensity 0)"),
        Slot("turb_angular", "-", "1: the angular gusts p_g, q_g, r_g too"),
        Slot("turb_seed", "-", "the turbulence stream's seed (smigc.air.turbulence_seed)"),
        Slot("wingspan_ft", "ft", "wingspan b of the angular gusts"),
        Slot("refresh_tol", "-", "relative altitude change that recomputes sigma and L"),
        Slot("gust_on", "-", "1: a discrete gust"),
        Slot("gust_start_s", "s", "time the gust starts"),
        Slot("gust_length_ft", "ft", "the gust's length d_m"),
        Slot("gust_amplitude_fps", "ft/s", "the gust's amplitude v_m"),
        Slot("gust_dir", "-", "unit direction of the gust, body x, y, z", 3),
        Slot("gust_shape", "-", "0 the full one-minus-cosine bump, 1 one-minus-cosine rise to a plateau"),
        Slot("spacing_ft", "ft", "distance between the frozen turbulence field's samples"),
    ),
    "the air block's parameters",
)
AIRP = AIR_PARAMS.index
P_SIZE = AIR_PARAMS.size

AIR_OUT = Layout(
    "AirOut",
    (
        Slot.recorded("wind_n_fps", "ft/s", "steady wind (with shear), north", "wind_north_mps", "m/s", FT_TO_M),
        Slot.recorded("wind_e_fps", "ft/s", "steady wind, east", "wind_east_mps", "m/s", FT_TO_M),
        Slot.recorded("wind_d_fps", "ft/s", "steady wind, down", "wind_down_mps", "m/s", FT_TO_M),
        Slot.recorded(
            "gust_u_fps", "ft/s", "air-mass velocity, body x (turbulence and gust)", "gust_u_mps", "m/s", FT_TO_M
        ),
        Slot.recorded("gust_v_fps", "ft/s", "air-mass velocity, body y", "gust_v_mps", "m/s", FT_TO_M),
        Slot.recorded("gust_w_fps", "ft/s", "air-mass velocity, body z", "gust_w_mps", "m/s", FT_TO_M),
        Slot.recorded("gust_p_rps", "rad/s", "turbulence rotation rate p_g, body", "gust_p_rps", "rad/s", 1.0),
        Slot.recorded("gust_q_rps", "rad/s", "turbulence rotation rate q_g, body", "gust_q_rps", "rad/s", 1.0),
        Slot.recorded("gust_r_rps", "rad/s", "turbulence rotation rate r_g, body", "gust_r_rps", "rad/s", 1.0),
    ),
    "the disturbance the block outputs (held between its calls; the history records it)",
)
OUT = AIR_OUT.index
AIR_OUT_SIZE = AIR_OUT.size

CHAIN = Layout(
    "AirChain",
    (
        Slot("order", "-", "the filter's order n (0: chain unused)"),
        Slot("x", "-", "the filter state", MAX_ORDER),
        Slot("phi", "-", "the transition matrix, row-major", MAX_ORDER * MAX_ORDER),
        Slot("g", "-", "the noise factor G (Q_d = G G^T), row-major", MAX_ORDER * MAX_ORDER),
        Slot("lin", "-", "output row of the linear (or p) gust", MAX_ORDER),
        Slot("ang", "-", "output row of the angular gust the chain also drives", MAX_ORDER),
    ),
    "one turbulence filter chain: its order, state, discretised matrices and output rows",
)
CH = CHAIN.index
CHAIN_STRIDE = CHAIN.size
CHAIN_U, CHAIN_V, CHAIN_W, CHAIN_P = 0, 1, 2, 3
N_CHAINS = 4
DRAWS_MAX = N_CHAINS * MAX_ORDER

AIR_STATE = Layout(
    "AirState",
    (
        Slot("fresh", "-", "1 until the first step has drawn the filters' stationary start"),
        Slot("grid0_ft", "ft", "distance flown at the first call: sample j lies at grid0 + j spacing"),
        Slot("alt_ft", "ft", "altitude at which sigma and L were last compared with the coefficients'"),
        Slot("gust_started", "-", "1 once the gust has started"),
        Slot("gust_x0_ft", "ft", "distance flown when the gust started"),
        Slot("refreshes", "-", "how many times the coefficients were recomputed (diagnostic)"),
        Slot("sigma_length", "-", "sigma_u, v, w (ft/s), L_u, v, w (ft) the coefficients were computed with", 6),
        Slot("sigma_length_now", "-", "work: sigma and L at the current altitude", 6),
        Slot("grid_j", "-", "index j of the field sample the filter states hold (the last one passed)"),
        Slot("next_ft", "ft", "distance at which sample j + 1 is passed (less GRID_SLACK)"),
        Slot("field", "-", "the turbulence at sample j: u_g, v_g, w_g (ft/s), p_g, q_g, r_g (rad/s), body", 6),
        Slot("chains", "-", "the filter chains u, v, w, p (CHAIN each)", N_CHAINS * CHAIN_STRIDE),
        Slot(
            "scratch",
            "-",
            "a step's work space: the draws (first DRAWS_MAX, zero beyond the step's draws: the 4-wide "
            "loops multiply the slots past a chain's order by G's zero padding), the new filter state",
            DRAWS_MAX + MAX_ORDER,
        ),
    ),
    "the air block's state",
)
AIRS = AIR_STATE.index
S_SIZE = AIR_STATE.size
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
