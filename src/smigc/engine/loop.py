"""The compiled engagement loop: the only code that advances time."""

from __future__ import annotations

import math

import numpy as np
from numba import njit, types

from smigc import status as st
from smigc.air.kernels import AIR_OUT_SIZE
from smigc.engine import sensors
from smigc.engine.accumulate import update_metrics
from smigc.engine.layout import (
    C_CMD,
    C_DIAG,
    C_DISTANCE,
    C_THROTTLE,
    H_AIL,
    H_AIL_CMD,
    H_AIR,
    H_ALPHA,
    H_ALT,
    H_BANK,
    H_BETA,
    H_DIAG,
    H_EAST,
    H_EL,
    H_EL_CMD,
    H_GAMMA,
    H_GROUND_SPEED,
    H_HEADING,
    H_LOAD,
    H_LOS,
    H_NORTH,
    H_P,
    H_PITCH,
    H_POWER,
    H_Q,
    H_R,
    H_RANGE,
    H_ROLL,
    H_RUD,
    H_RUD_CMD,
    H_SPEED,
    H_TALT,
    H_TEAST,
    H_TGT_HEADING,
    H_THROTTLE,
    H_THRUST,
    H_TIME,
    H_TNORTH,
    H_YAW,
    M_LAW_CODE,
    M_LAW_RAISE,
    M_STATUS,
    M_STOP_LOS,
    M_STOP_TIME,
    P_ACTUATORS,
    P_AERO_SCALE,
    P_AIR_STEPS,
    P_ALPHA_MAX,
    P_ALPHA_MIN,
    P_BETA_MAX,
    P_CONTROL_SCALE,
    P_DT,
    P_DVMAX,
    P_INERTIA_SCALE,
    P_LATENCY_STEPS,
    P_MASS_SCALE,
    P_N_STEPS,
    P_RD,
    P_SAMPLE_STEPS,
    P_SENSORS,
    P_VMIN,
    POSITION_LIMITS,
    S_SIZE,
    S_SURF,
    S_TGT,
    SCRATCH_SIZE,
    STATUS_ALPHA,
    STATUS_BETA,
    STATUS_COMPLETED,
    STATUS_GROUND,
    STATUS_LAW_ERROR,
    STATUS_NONFINITE,
    STATUS_PITCH,
    STATUS_RUNNING,
    STATUS_SPEED,
    W_CONST,
    W_MEMO,
    W_WORK,
    W_XD_TRUTH,
)
from smigc.engine.observe import all_finite, delayed_observation, observe_engagement
from smigc.engine.rk4 import rk4_advance, target_speeds
from smigc.f16 import kernels
from smigc.f16.actuators import clip
from smigc.f16.numerics import INLINE
from smigc.laws.interface import DIAG_SIZE, LAW_FUNCTION, TABLES_TYPE
from smigc.laws.observation import OBS, OBS_SIZE
from smigc.laws.range_keeper import range_keeper_throttle

_CACHE = True


_V1 = types.float64[::1]

AIR_SIGNATURE = types.int64(_V1, _V1, types.int64, types.float64, types.float64, types.float64, types.float64, _V1)
"""``air(AP, AS, k, t_s, altitude_ft, airspeed_fps, distance_ft, out)``: the disturbance block's step."""

AIR_FUNCTION = types.FunctionType(AIR_SIGNATURE)

RUN_SIGNATURE = types.int64(
    LAW_FUNCTION,
    AIR_FUNCTION,
    _V1,
    _V1,
    _V1,
    TABLES_TYPE,
    _V1,
    _V1,
    _V1,
    _V1,
    _V1,
    types.int64,
    types.int64,
    types.float64[:, ::1],
)
"""``run_steps(law, air, S, C, P, T, LP, LS, AP, AS, M, k0, k1, hist)``."""

ROWS_SIGNATURE = types.void(
    LAW_FUNCTION,
    AIR_FUNCTION,
    types.float64[:, ::1],
    types.float64[:, ::1],
    types.float64[:, ::1],
    TABLES_TYPE,
    types.float64[:, ::1],
    types.float64[:, ::1],
    types.float64[:, ::1],
    types.float64[:, ::1],
    types.float64[:, ::1],
    types.int64[::1],
    types.float64[:, :, ::1],
)
"""``run_rows(law, air, S, C, P, T, LP, LS, AP, AS, M, rows, hist)``: stacked engagements."""


@njit(cache=_CACHE)
def still_air(AP, AS, k, t_s, altitude_ft, airspeed_fps, distance_ft, out):
    """The disturbance block of still air: nothing (so that still-air runs compile no air model)."""
    for i in range(AIR_OUT_SIZE):
        out[i] = 0.0
    return 0


@njit(cache=_CACHE)
def state_status(S, P):
    if not all_finite(S):
        return STATUS_NONFINITE
    if S[1] > P[P_ALPHA_MAX] or S[1] < P[P_ALPHA_MIN]:
        return STATUS_ALPHA
    if abs(S[2]) > P[P_BETA_MAX]:
        return STATUS_BETA
    if S[0] < P[P_VMIN]:
        return STATUS_SPEED
    if S[11] < 0.0:
        return STATUS_GROUND
    if abs(S[4]) > 1.5 and abs(math.cos(S[4])) < 1e-6:  # |cos| >= 0.07 below 1.5 rad
        return STATUS_PITCH
    return STATUS_RUNNING


@njit(cache=_CACHE, **INLINE)
def law_status(law, seen, LP, LS, T, cmd, diag, M):
    """Call the law's step; the run's status after it: RUNNING, NON_FINITE for a NaN command, a
    stop code a law may return (``st.LAW_RETURNABLE``, or its own from ``st.LAW_CUSTOM`` up), or
    LAW_ERROR when the step raised (M_LAW_CODE NaN) or returned any other code (in M_LAW_CODE)."""
    if M[M_LAW_RAISE] != 0.0:
        code = law(seen, LP, LS, T, cmd, diag)
    else:
        try:
            code = law(seen, LP, LS, T, cmd, diag)
        except Exception:
            M[M_LAW_CODE] = np.nan
            return STATUS_LAW_ERROR
    if code == st.OK:
        for i in range(3):
            if not math.isfinite(cmd[i]):
                return STATUS_NONFINITE
        return STATUS_RUNNING
    if code >= st.LAW_CUSTOM or code == st.SINGULAR or code == st.NON_FINITE or code == st.TARGET_ABEAM:
        return code
    M[M_LAW_CODE] = code
    return STATUS_LAW_ERROR


@njit(cache=_CACHE)
def record_row(h, t, S, truth, xd_truth, surf_cmd, throttle, diag, air):
    """One history row (model units; :mod:`smigc.result` names and converts them)."""
    h[H_TIME] = t
    h[H_NORTH] = S[9]
    h[H_EAST] = S[10]
    h[H_ALT] = S[11]
    h[H_TNORTH] = S[S_TGT]
    h[H_TEAST] = S[S_TGT + 1]
    h[H_TALT] = S[S_TGT + 2]
    h[H_TGT_HEADING] = S[S_TGT + 3]
    h[H_SPEED] = S[0]
    h[H_RANGE] = truth[OBS.range_ft]
    h[H_LOS] = truth[OBS.los_error_rad]
    h[H_ALPHA] = S[1]
    h[H_BETA] = S[2]
    h[H_ROLL] = S[3]
    h[H_PITCH] = S[4]
    h[H_YAW] = S[5]
    h[H_BANK] = truth[OBS.bank_rad]
    h[H_GAMMA] = truth[OBS.gamma_rad]
    h[H_HEADING] = truth[OBS.heading_rad]
    h[H_P] = S[6]
    h[H_Q] = S[7]
    h[H_R] = S[8]
    h[H_LOAD] = truth[OBS.load_factor_g]
    h[H_EL] = S[S_SURF]
    h[H_AIL] = S[S_SURF + 1]
    h[H_RUD] = S[S_SURF + 2]
    h[H_EL_CMD] = surf_cmd[0]
    h[H_AIL_CMD] = surf_cmd[1]
    h[H_RUD_CMD] = surf_cmd[2]
    h[H_THROTTLE] = throttle
    h[H_POWER] = S[12]
    h[H_THRUST] = truth[OBS.thrust_lbf]
    vn, ve = xd_truth[9] + air[0], xd_truth[10] + air[1]
    h[H_GROUND_SPEED] = math.sqrt(vn * vn + ve * ve)
    for i in range(AIR_OUT_SIZE):
        h[H_AIR + i] = air[i]
    for i in range(DIAG_SIZE):
        h[H_DIAG + i] = diag[i]


@njit(cache=_CACHE, nogil=True)
def run_steps(law, air_fn, S, C, P, T, LP, LS, AP, AS, M, k0, k1, hist):
    """Fly steps ``k0`` .. ``k1 - 1`` with ``law`` (step ``n_steps`` only records); returns the status.

    ``air_fn`` is the disturbance block (:func:`still_air`, or :func:`smigc.air.kernels.air_block`
    for a run in real air), ``AP``, ``AS`` its parameters and state (:mod:`smigc.air`).
    ``hist`` is (rows, H_SIZE); row k is written when it has more than k rows. The
    metrics ``M`` record the status and stop time when a stop condition is met.
    """
    if S.shape[0] != S_SIZE:
        raise ValueError("run_steps: the state vector S must have S_SIZE elements")
    return fly(law, air_fn, S, C, P, T, LP, LS, AP, AS, M, k0, k1, hist, np.empty(SCRATCH_SIZE))


@njit(cache=_CACHE, nogil=True)
def run_rows(law, air_fn, S, C, P, T, LP, LS, AP, AS, M, rows, hist):
    """Fly each engagement ``j`` in ``rows`` of the stacked arrays (one engagement per row) from
    its first step to its end, through the single run's loop (:func:`fly`): a batch member is
    the same scenario flown alone, bit for bit. Releases the GIL, so that threads fly
    disjoint ``rows`` at once; one scratch serves the rows in turn."""
    W = np.empty(SCRATCH_SIZE)
    k0 = np.int64(0)  # a literal 0 would be typed Literal[int](0): a second compile of fly
    for j in rows:
        n_steps = int(P[j, P_N_STEPS])
        fly(law, air_fn, S[j], C[j], P[j], T, LP[j], LS[j], AP[j], AS[j], M[j], k0, n_steps + 1, hist[j], W)


@njit(cache=_CACHE, nogil=True, _nrt=False)
def fly(law, air_fn, S, C, P, T, LP, LS, AP, AS, M, k0, k1, hist, W):
    """:func:`run_steps` given its scratch ``W`` (:data:`SCRATCH_SIZE`).

    Compiled without numba's reference counting (``_nrt=False``): every array the loop
    touches is an argument or a view of one, alive for the whole call, so the atomic
    increments and decrements numba would wrap around each view (about 110 pairs a step,
    13 % of the step) are pure cost. Allocation is impossible here, which is why the scratch
    comes from the caller. Callees compiled on their own (the law, the air block, the
    metrics) keep their own reference counting.
    """
    n_steps, dt = int(P[P_N_STEPS]), P[P_DT]
    air_every, sample = int(P[P_AIR_STEPS]), int(P[P_SAMPLE_STEPS])
    actuators = P[P_ACTUATORS] > 0.5
    work = W[W_WORK:W_XD_TRUTH].reshape((5, S_SIZE))
    surf_cmd, air = W[0:3], W[3 : 3 + kernels.AIR_SIZE]
    xd_truth = W[W_XD_TRUTH : W_XD_TRUTH + 13]
    # RK4's first stage reuses the truth's derivative of the flown aircraft at the step
    # start (the surfaces do not jump there when the actuators are on).
    first_stage = xd_truth if actuators else xd_truth[:0]
    start_scratch(W, P)
    vh, vv = W[W_CONST], W[W_CONST + 1]
    memo = W[W_MEMO : W_MEMO + 3]
    air_phase, sample_phase = k0 % air_every, k0 % sample
    k_end = min(k1, n_steps + 1)
    for k in range(k0, k_end):
        trig = kernels.state_trig(S)  # the observation's, RK4's and the gust angles'
        status = step_front(
            law, air_fn, S, C, P, T, LP, LS, AP, AS, M, k, hist, W, air_phase == 0, sample_phase == 0, trig
        )
        if status != STATUS_RUNNING:
            return status
        if k < n_steps:
            rk4_advance(S, surf_cmd, C[C_THROTTLE], P, T, k * dt, dt, work, first_stage, air, vh, vv, trig, memo)
        air_phase = 0 if air_phase + 1 == air_every else air_phase + 1
        sample_phase = 0 if sample_phase + 1 == sample else sample_phase + 1
    if k_end == n_steps + 1:
        M[M_STATUS] = STATUS_COMPLETED
        return STATUS_COMPLETED
    return STATUS_RUNNING


@njit(cache=_CACHE, **INLINE)
def start_scratch(W, P):
    """Start a flight's scratch ``W``: the disturbance zero (still air until the block first
    runs), what the step reads of ``P`` that never changes (at W_CONST) and no target heading
    remembered."""
    for i in range(kernels.AIR_SIZE):
        W[3 + i] = 0.0
    scratch_constants(W, P)


@njit(cache=_CACHE, **INLINE)
def scratch_constants(W, P):
    """The part of :func:`start_scratch` that reads ``P`` (W_CONST), and no target heading or
    remembered (W_MEMO)."""
    W[W_CONST], W[W_CONST + 1] = target_speeds(P)
    W[W_CONST + 2] = 1.0 if sensors.has_noise(P[P_SENSORS:]) else 0.0
    perturbed = not (P[P_AERO_SCALE] == P[P_CONTROL_SCALE] == P[P_MASS_SCALE] == P[P_INERTIA_SCALE] == 1.0)
    W[W_CONST + 3] = 1.0 if perturbed else 0.0
    W[W_MEMO] = math.nan


@njit(cache=_CACHE, **INLINE)
def step_front(law, air_fn, S, C, P, T, LP, LS, AP, AS, M, k, hist, W, air_now, law_now, trig):
    """Everything of step ``k`` before the integration, for one engagement: the stop checks,
    the disturbance block (when ``air_now``), the observation, the law and range keeper
    (when ``law_now``), the clipped commands into ``W[0:3]``, the metrics and the history row.
    ``trig`` is ``kernels.state_trig(S)``.

    Returns the status: one other than RUNNING has been recorded in ``M`` and ends the flight.
    ``W`` is the engagement's scratch (:data:`SCRATCH_SIZE`).
    """
    n_steps, dt = int(P[P_N_STEPS]), P[P_DT]
    latency = int(P[P_LATENCY_STEPS])
    actuators = P[P_ACTUATORS] > 0.5
    noisy = W[W_CONST + 2] != 0.0
    perturbed = W[W_CONST + 3] != 0.0
    surf_cmd, air = W[0:3], W[3 : 3 + kernels.AIR_SIZE]
    cmd, diag = C[C_CMD : C_CMD + 3], C[C_DIAG : C_DIAG + DIAG_SIZE]
    o = W_XD_TRUTH
    xd_truth, xd_obs, x_meas = W[o : o + 13], W[o + 13 : o + 26], W[o + 26 : o + 39]
    o += 39
    truth = W[o : o + OBS_SIZE]
    obs = W[o + OBS_SIZE : o + 2 * OBS_SIZE] if (noisy or perturbed) else truth
    vh, vv = W[W_CONST], W[W_CONST + 1]
    air_on = AP.shape[0] > 1  # still air: the disturbance stays zero and the block never runs
    t = k * dt
    status = state_status(S, P)
    observed = status == STATUS_RUNNING
    if observed:
        if air_on and air_now:
            air_fn(AP, AS, k // int(P[P_AIR_STEPS]), t, S[11], S[0], C[C_DISTANCE], air)
            kernels.gust_angles_trig(S, air, trig[0], trig[1], trig[2], trig[3])
        memo = W[W_MEMO : W_MEMO + 3]
        status = observe_engagement(
            S, C, P, T, k, t, truth, xd_truth, obs, xd_obs, x_meas, noisy, perturbed, air, vh, vv, trig, memo
        )  # fmt: skip
    seen = delayed_observation(C, obs, k, latency)
    if status == STATUS_RUNNING and law_now:
        status = law_status(law, seen, LP, LS, T, cmd, diag, M)
        if status == STATUS_RUNNING:
            rk = P[P_RD : P_DVMAX + 1]
            C[C_THROTTLE] = range_keeper_throttle(seen, rk[0], rk[1], rk[2], rk[3], rk[4], rk[5], T)
    if status != STATUS_RUNNING:
        M[M_STATUS] = status
        M[M_STOP_TIME] = t
        if observed:
            M[M_STOP_LOS] = truth[OBS.los_error_rad]
        return status
    throttle = C[C_THROTTLE]
    surf_cmd[0] = clip(cmd[1], -POSITION_LIMITS[0], POSITION_LIMITS[0])
    surf_cmd[1] = clip(cmd[0], -POSITION_LIMITS[1], POSITION_LIMITS[1])
    surf_cmd[2] = clip(cmd[2], -POSITION_LIMITS[2], POSITION_LIMITS[2])
    if not actuators:
        for i in range(3):
            S[S_SURF + i] = surf_cmd[i]
    update_metrics(M, t, truth, S, surf_cmd, P)
    if k < hist.shape[0]:
        record_row(hist[k], t, S, truth, xd_truth, surf_cmd, throttle, diag, air)
    if k < n_steps:
        C[C_DISTANCE] += S[0] * dt
    return STATUS_RUNNING
