"""The compiled engagement loop: the only code that advances time."""

from __future__ import annotations

import math

import numpy as np
from numba import njit, types

from smigc import status as st
from smigc.air.layout import AIR_OUT_SIZE
from smigc.engine import sensors
from smigc.engine.accumulate import update_metrics
from smigc.engine.layout import (
    HIS,
    LOOP,
    LOOP_END,
    MET,
    PAR,
    PAR_END,
    POSITION_LIMITS,
    S_SIZE,
    SCR,
    SCR_END,
    SCRATCH_SIZE,
    ST,
    STATUS_ALPHA,
    STATUS_BETA,
    STATUS_COMPLETED,
    STATUS_GROUND,
    STATUS_LAW_ERROR,
    STATUS_NONFINITE,
    STATUS_PITCH,
    STATUS_RUNNING,
    STATUS_SPEED,
)
from smigc.engine.observe import all_finite, delayed_observation, observe_engagement
from smigc.engine.rk4 import rk4_advance, target_speeds
from smigc.f16 import kernels
from smigc.f16.actuators import clip
from smigc.f16.numerics import INLINE
from smigc.laws.interface import DIAG_SIZE, LAW_FUNCTION, TABLES_TYPE
from smigc.laws.observation import OBS
from smigc.laws.range_keeper import throttle_command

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
    if S[ST.chaser_alpha_rad] > P[PAR.alpha_max_rad] or S[ST.chaser_alpha_rad] < P[PAR.alpha_min_rad]:
        return STATUS_ALPHA
    if abs(S[ST.chaser_beta_rad]) > P[PAR.beta_max_rad]:
        return STATUS_BETA
    if S[ST.chaser_speed_fps] < P[PAR.min_speed_fps]:
        return STATUS_SPEED
    if S[ST.chaser_altitude_ft] < 0.0:
        return STATUS_GROUND
    if (
        abs(S[ST.chaser_pitch_rad]) > 1.5 and abs(math.cos(S[ST.chaser_pitch_rad])) < 1e-6
    ):  # |cos| >= 0.07 below 1.5 rad
        return STATUS_PITCH
    return STATUS_RUNNING


@njit(cache=_CACHE, **INLINE)
def law_status(law, seen, LP, LS, T, cmd, diag, M):
    """Call the law's step; the run's status after it: RUNNING, NON_FINITE for a NaN command, a
    stop code a law may return (``st.LAW_RETURNABLE``, or its own from ``st.LAW_CUSTOM`` up), or
    LAW_ERROR when the step raised (MET.law_code NaN) or returned any other code (in MET.law_code)."""
    if M[MET.law_raise] != 0.0:
        code = law(seen, LP, LS, T, cmd, diag)
    else:
        try:
            code = law(seen, LP, LS, T, cmd, diag)
        except Exception:
            M[MET.law_code] = np.nan
            return STATUS_LAW_ERROR
    if code == st.OK:
        for i in range(3):
            if not math.isfinite(cmd[i]):
                return STATUS_NONFINITE
        return STATUS_RUNNING
    if code >= st.LAW_CUSTOM or code == st.SINGULAR or code == st.NON_FINITE or code == st.TARGET_ABEAM:
        return code
    M[MET.law_code] = code
    return STATUS_LAW_ERROR


@njit(cache=_CACHE)
def record_row(h, t, S, truth, xd_truth, surf_cmd, throttle, diag, air):
    """One history row (model units; :mod:`smigc.result` names and converts them)."""
    h[HIS.time_s] = t
    h[HIS.north_ft] = S[ST.chaser_north_ft]
    h[HIS.east_ft] = S[ST.chaser_east_ft]
    h[HIS.altitude_ft] = S[ST.chaser_altitude_ft]
    h[HIS.target_north_ft] = S[ST.target_north_ft]
    h[HIS.target_east_ft] = S[ST.target_east_ft]
    h[HIS.target_altitude_ft] = S[ST.target_altitude_ft]
    h[HIS.target_heading_rad] = S[ST.target_heading_rad]
    h[HIS.speed_fps] = S[ST.chaser_speed_fps]
    h[HIS.range_ft] = truth[OBS.range_ft]
    h[HIS.los_error_rad] = truth[OBS.los_error_rad]
    h[HIS.alpha_rad] = S[ST.chaser_alpha_rad]
    h[HIS.beta_rad] = S[ST.chaser_beta_rad]
    h[HIS.roll_rad] = S[ST.chaser_roll_rad]
    h[HIS.pitch_rad] = S[ST.chaser_pitch_rad]
    h[HIS.yaw_rad] = S[ST.chaser_yaw_rad]
    h[HIS.bank_rad] = truth[OBS.bank_rad]
    h[HIS.gamma_rad] = truth[OBS.gamma_rad]
    h[HIS.heading_rad] = truth[OBS.heading_rad]
    h[HIS.p_rps] = S[ST.chaser_p_rps]
    h[HIS.q_rps] = S[ST.chaser_q_rps]
    h[HIS.r_rps] = S[ST.chaser_r_rps]
    h[HIS.load_factor_g] = truth[OBS.load_factor_g]
    h[HIS.elevator_deg] = S[ST.surfaces_elevator_deg]
    h[HIS.aileron_deg] = S[ST.surfaces_aileron_deg]
    h[HIS.rudder_deg] = S[ST.surfaces_rudder_deg]
    h[HIS.elevator_cmd_deg] = surf_cmd[0]
    h[HIS.aileron_cmd_deg] = surf_cmd[1]
    h[HIS.rudder_cmd_deg] = surf_cmd[2]
    h[HIS.throttle] = throttle
    h[HIS.power_pct] = S[ST.chaser_power_pct]
    h[HIS.thrust_lbf] = truth[OBS.thrust_lbf]
    vn, ve = xd_truth[9] + air[0], xd_truth[10] + air[1]
    h[HIS.ground_speed_fps] = math.sqrt(vn * vn + ve * ve)
    for i in range(AIR_OUT_SIZE):
        h[HIS.air + i] = air[i]
    for i in range(DIAG_SIZE):
        h[HIS.diag + i] = diag[i]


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
        n_steps = int(P[j, PAR.n_steps])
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
    n_steps, dt = int(P[PAR.n_steps]), P[PAR.dt_s]
    air_every, sample = int(P[PAR.air_steps]), int(P[PAR.sample_steps])
    actuators = P[PAR.actuators] > 0.5
    work = W[SCR.work : SCR_END.work].reshape((5, S_SIZE))
    surf_cmd, air = W[SCR.surface_cmd_deg : SCR_END.surface_cmd_deg], W[SCR.air : SCR_END.air]
    xd_truth = W[SCR.xd_truth : SCR_END.xd_truth]
    # RK4's first stage reuses the truth's derivative of the flown aircraft at the step
    # start (the surfaces do not jump there when the actuators are on).
    first_stage = xd_truth if actuators else xd_truth[:0]
    start_scratch(W, P)
    vh, vv = W[SCR.target_vh_fps], W[SCR.target_vv_fps]
    memo = W[SCR.memo : SCR_END.memo]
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
            rk4_advance(S, surf_cmd, C[LOOP.throttle], P, T, k * dt, dt, work, first_stage, air, vh, vv, trig, memo)
        air_phase = 0 if air_phase + 1 == air_every else air_phase + 1
        sample_phase = 0 if sample_phase + 1 == sample else sample_phase + 1
    if k_end == n_steps + 1:
        M[MET.status] = STATUS_COMPLETED
        return STATUS_COMPLETED
    return STATUS_RUNNING


@njit(cache=_CACHE, **INLINE)
def start_scratch(W, P):
    """Start a flight's scratch ``W``: the disturbance zero (still air until the block first
    runs), what the step reads of ``P`` that never changes and no target heading remembered."""
    for i in range(SCR.air, SCR_END.air):
        W[i] = 0.0
    scratch_constants(W, P)


@njit(cache=_CACHE, **INLINE)
def scratch_constants(W, P):
    """The part of :func:`start_scratch` that reads ``P`` (the target's speeds, whether the sensors
    are noisy and the model perturbed), and no target heading remembered (``memo``)."""
    W[SCR.target_vh_fps], W[SCR.target_vv_fps] = target_speeds(P)
    W[SCR.noisy] = 1.0 if sensors.has_noise(P[PAR.sensors : PAR_END.sensors]) else 0.0
    perturbed = not (P[PAR.aero_scale] == P[PAR.control_scale] == P[PAR.mass_scale] == P[PAR.inertia_scale] == 1.0)
    W[SCR.perturbed] = 1.0 if perturbed else 0.0
    W[SCR.memo] = math.nan


@njit(cache=_CACHE, **INLINE)
def step_front(law, air_fn, S, C, P, T, LP, LS, AP, AS, M, k, hist, W, air_now, law_now, trig):
    """Everything of step ``k`` before the integration, for one engagement: the stop checks,
    the disturbance block (when ``air_now``), the observation, the law and range keeper
    (when ``law_now``), the clipped commands into ``W``'s ``surface_cmd_deg``, the metrics and the
    history row.
    ``trig`` is ``kernels.state_trig(S)``.

    Returns the status: one other than RUNNING has been recorded in ``M`` and ends the flight.
    ``W`` is the engagement's scratch (:data:`SCRATCH_SIZE`).
    """
    n_steps, dt = int(P[PAR.n_steps]), P[PAR.dt_s]
    latency = int(P[PAR.latency_steps])
    actuators = P[PAR.actuators] > 0.5
    noisy = W[SCR.noisy] != 0.0
    perturbed = W[SCR.perturbed] != 0.0
    surf_cmd, air = W[SCR.surface_cmd_deg : SCR_END.surface_cmd_deg], W[SCR.air : SCR_END.air]
    cmd, diag = C[LOOP.command_deg : LOOP_END.command_deg], C[LOOP.diag : LOOP_END.diag]
    xd_truth, truth = W[SCR.xd_truth : SCR_END.xd_truth], W[SCR.truth : SCR_END.truth]
    obs = W[SCR.obs : SCR_END.obs] if (noisy or perturbed) else truth
    air_on = AP.shape[0] > 1  # still air: the disturbance stays zero and the block never runs
    t = k * dt
    status = state_status(S, P)
    observed = status == STATUS_RUNNING
    if observed:
        if air_on and air_now:
            air_fn(
                AP,
                AS,
                k // int(P[PAR.air_steps]),
                t,
                S[ST.chaser_altitude_ft],
                S[ST.chaser_speed_fps],
                C[LOOP.distance_ft],
                air,
            )
            kernels.gust_angles_trig(S, air, trig[0], trig[1], trig[2], trig[3])
        status = observe_engagement(S, C, P, T, W, obs, k, t, trig)
    seen = delayed_observation(C, obs, k, latency)
    if status == STATUS_RUNNING and law_now:
        status = law_status(law, seen, LP, LS, T, cmd, diag, M)
        if status == STATUS_RUNNING:
            C[LOOP.throttle] = throttle_command(seen, P[PAR.range_keeper : PAR_END.range_keeper], T)
    if status != STATUS_RUNNING:
        M[MET.status] = status
        M[MET.stop_time_s] = t
        if observed:
            M[MET.stop_los_rad] = truth[OBS.los_error_rad]
        return status
    throttle = C[LOOP.throttle]
    surf_cmd[0] = clip(cmd[1], -POSITION_LIMITS[0], POSITION_LIMITS[0])
    surf_cmd[1] = clip(cmd[0], -POSITION_LIMITS[1], POSITION_LIMITS[1])
    surf_cmd[2] = clip(cmd[2], -POSITION_LIMITS[2], POSITION_LIMITS[2])
    if not actuators:
        for i in range(3):
            S[ST.surfaces + i] = surf_cmd[i]
    update_metrics(M, t, truth, S, surf_cmd, P[PAR.metrics : PAR_END.metrics], P[PAR.range_keeper_desired_range_ft], dt)
    if k < hist.shape[0]:
        record_row(hist[k], t, S, truth, xd_truth, surf_cmd, throttle, diag, air)
    if k < n_steps:
        C[LOOP.distance_ft] += S[ST.chaser_speed_fps] * dt
    return STATUS_RUNNING
