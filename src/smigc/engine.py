"""The compiled engagement loop: the only code that advances time.

The loop wires blocks in a fixed order at each step: sensors -> observation -> law ->
range keeper -> actuators -> plant + target -> RK4. A law is a first-class compiled
function (:data:`smigc.laws.interface.LAW_FUNCTION`), so this one compiled loop flies
every law, and a new law compiles only its own step.

Arrays (model units; :mod:`smigc.sim` packs them):

* ``S`` (``S_SIZE``): the chaser's 13 model states, surface positions (elevator, aileron,
  rudder, deg), the target (north ft, east ft, altitude ft, heading rad);
* ``C`` (``C_SIZE``): the loop's own state (the last throttle command);
* ``P`` (``P_SIZE``, indices ``P_*``): step, stop limits, target, range keeper
  (``P_RD``..), model error (``P_AERO_SCALE``..) and sensors (``P_SENSORS``..);
* ``LP``, ``LS``: the law's parameters and state (the law's own layout);
* ``M`` (``M_SIZE``): online metrics; ``hist`` (rows, ``H_SIZE``): one row per step.

Fixed-step RK4, integer step counting (t = k dt), the law sampled at the step start and
its command held (zero-order hold) over the step.
"""

from __future__ import annotations

import math
import threading

import numpy as np
from numba import njit, types

from smigc import sensors
from smigc import status as st
from smigc.air.kernels import AIR_OUT_SIZE
from smigc.f16 import kernels
from smigc.f16.actuators import BANDWIDTH_RPS, POSITION_LIMIT_DEG, RATE_LIMIT_DPS, actuator_rate, clip
from smigc.laws.context import (
    PLANT_SIZE,
    STATE_SIZE,
    observe_from_plant,
    observe_plant,
    observe_state,
    write_derivative,
)
from smigc.laws.interface import DIAG_SIZE, LAW_FUNCTION, TABLES_TYPE
from smigc.laws.observation import OBS, OBS_SIZE
from smigc.laws.range_keeper import range_keeper_throttle
from smigc.rng import noise_normal  # noqa: F401  (re-exported for tests)
from smigc.targets import target_derivative

_CACHE = True

S_SIZE = 20
S_SURF = 13
S_TGT = 16

(
    P_DT,
    P_XCG,
    P_ACTUATORS,
    P_TGT_SPEED,
    P_TGT_GAMMA,
    P_TGT_KIND,
    P_TGT_RATE,
    P_TGT_START,
    P_TGT_PERIOD,
    P_RD,
    P_KR,
    P_KV,
    P_AD,
    P_DVMIN,
    P_DVMAX,
    P_ALPHA_MAX,
    P_ALPHA_MIN,
    P_BETA_MAX,
    P_VMIN,
    P_CHATTER_START,
    P_COLLISION,
    P_REV_RATE,
    P_N_STEPS,
    P_AERO_SCALE,
    P_CONTROL_SCALE,
    P_MASS_SCALE,
    P_INERTIA_SCALE,
    P_LATENCY_STEPS,
    P_SAMPLE_STEPS,
    P_AIR_STEPS,
    P_SENSORS,
) = range(31)
P_SIZE = P_SENSORS + sensors.N_SENSOR_PARAMS
"""The plant flies the model perturbed by P_AERO_SCALE .. P_INERTIA_SCALE (the law assumes
the nominal model); P_SENSORS .. are the sensor block's parameters (:mod:`smigc.sensors`);
the law sees the observation of P_LATENCY_STEPS steps ago and runs every P_SAMPLE_STEPS steps,
its commands (and the throttle) held in between; the disturbance block runs every
P_AIR_STEPS steps (its filters discretised at that interval), its output held in between."""
P_NOISE_SEED = P_SENSORS + sensors.SEED
P_NOISE_SPEED = P_SENSORS + sensors.SPEED
P_NOISE_AB = P_SENSORS + sensors.ALPHA_BETA
P_NOISE_ATT = P_SENSORS + sensors.ATTITUDE
P_NOISE_RATE = P_SENSORS + sensors.RATES
P_NOISE_POS = P_SENSORS + sensors.POSITION

STATUS_RUNNING = st.RUNNING
STATUS_COMPLETED = st.COMPLETED
STATUS_ALPHA = st.ALPHA
STATUS_BETA = st.BETA
STATUS_SPEED = st.SPEED
STATUS_GROUND = st.GROUND
STATUS_SINGULAR = st.SINGULAR
STATUS_NONFINITE = st.NON_FINITE
STATUS_PITCH = st.PITCH
STATUS_COLLISION = st.COLLISION
STATUS_TARGET_ABEAM = st.TARGET_ABEAM
STATUS_LAW_ERROR = st.LAW_ERROR

(
    H_TIME,
    H_NORTH,
    H_EAST,
    H_ALT,
    H_TNORTH,
    H_TEAST,
    H_TALT,
    H_SPEED,
    H_RANGE,
    H_LOS,
    H_ALPHA,
    H_BETA,
    H_ROLL,
    H_PITCH,
    H_YAW,
    H_BANK,
    H_GAMMA,
    H_HEADING,
    H_P,
    H_Q,
    H_R,
    H_LOAD,
    H_EL,
    H_AIL,
    H_RUD,
    H_EL_CMD,
    H_AIL_CMD,
    H_RUD_CMD,
    H_THROTTLE,
    H_POWER,
    H_THRUST,
    H_TGT_HEADING,
    H_GROUND_SPEED,
    H_AIR,
) = range(34)
H_DIAG = H_AIR + AIR_OUT_SIZE
H_SIZE = H_DIAG + DIAG_SIZE
"""History row: the common channels, the disturbance (wind NED, gust u/v/w, gust p/q/r, model
units, :mod:`smigc.air.kernels`), then the law's DIAG_SIZE diagnostics (its own units)."""

(
    M_LAST_BAD_LOS5,
    M_LAST_BAD_LOS1,
    M_LAST_BAD_RANGE,
    M_MIN_RANGE,
    M_MAX_ALPHA,
    M_MIN_ALPHA,
    M_MAX_ABS_BETA,
    M_MAX_LOAD,
    M_MIN_LOAD,
    M_STEPS_AT_LIMIT,
    M_REVERSALS,
    M_LATE_REVERSALS,
    M_ROWS,
    M_STATUS,
    M_INITIAL_LOS,
    M_MAX_LATE_LOS,
    M_FINAL_LOS,
    M_FINAL_RANGE,
    M_STOP_TIME,
    M_SIGN_EL,
    M_SIGN_AIL,
    M_SIGN_RUD,
    M_PREV_EL,
    M_PREV_AIL,
    M_PREV_RUD,
    M_LAST_BAD_LOS02,
    M_STOP_LOS,
    M_LAW_CODE,
    M_LAW_RAISE,
) = range(29)
M_SIZE = 29
"""Online metrics, then what a law error was: M_LAW_CODE is 0, or after a LAW_ERROR stop the code
the law returned (NaN: its step raised); M_LAW_RAISE, 0 unless set before a flight, lets the step's
exception out of the loop (for :func:`smigc.sim.law_error_detail`'s replay, which reads it)."""

(C_THROTTLE, C_DISTANCE, C_CMD) = range(3)
C_DIAG = C_CMD + 3
C_RING = C_DIAG + DIAG_SIZE
"""The loop's own state: the throttle and surface commands (and diagnostics) held between law
samples, the distance flown through the air (ft, for discrete gusts), then the ring of the
last P_LATENCY_STEPS + 1 observations (OBS_SIZE each) for sensor latency."""


def loop_state_size(latency_steps: int) -> int:
    """Length of the loop-state vector ``C`` for a latency of ``latency_steps`` steps (no ring
    without latency: the law then sees the observation itself)."""
    return C_RING + (latency_steps + 1) * OBS_SIZE if latency_steps > 0 else C_RING


POSITION_LIMITS = POSITION_LIMIT_DEG
RATE_LIMITS = RATE_LIMIT_DPS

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


@njit(cache=_CACHE)
def still_air(AP, AS, k, t_s, altitude_ft, airspeed_fps, distance_ft, out):
    """The disturbance block of still air: nothing (so that still-air runs compile no air model)."""
    for i in range(AIR_OUT_SIZE):
        out[i] = 0.0
    return 0


@njit(cache=_CACHE)
def init_metrics(M):
    """Reset the online metrics."""
    M[:] = 0.0
    M[M_LAST_BAD_LOS5] = -1.0
    M[M_LAST_BAD_LOS1] = -1.0
    M[M_LAST_BAD_LOS02] = -1.0
    M[M_LAST_BAD_RANGE] = -1.0
    M[M_MIN_RANGE] = np.inf
    M[M_MAX_ALPHA] = -np.inf
    M[M_MIN_ALPHA] = np.inf
    M[M_MAX_LOAD] = -np.inf
    M[M_MIN_LOAD] = np.inf
    M[M_MAX_ABS_BETA] = 0.0
    M[M_STATUS] = STATUS_RUNNING
    M[M_STOP_TIME] = np.nan
    M[M_STOP_LOS] = np.nan


@njit(cache=_CACHE, inline="always")
def _plant_xdot(S, throttle, P, T, xd, air, trig):
    """The derivative of the aircraft actually flown (the model perturbed by P's scales) in
    the disturbance ``air``, given the state's sines, cosines and density factor ``trig``
    (``kernels.state_trig`` or ``stage_trig``); the position rates include the steady wind."""
    r = kernels.xdot_scaled_trig(
        S[:13],
        throttle,
        S[S_SURF],
        S[S_SURF + 1],
        S[S_SURF + 2],
        P[P_XCG],
        T,
        xd,
        P[P_AERO_SCALE],
        P[P_CONTROL_SCALE],
        P[P_MASS_SCALE],
        P[P_INERTIA_SCALE],
        air,
        trig,
    )
    _add_wind(xd, air)
    return r


@njit(cache=_CACHE, inline="always")
def _add_wind(xd, air):
    """Position rates relative to the ground: the air-relative ones plus the steady wind (NED)."""
    xd[9] += air[0]
    xd[10] += air[1]
    xd[11] -= air[2]


@njit(cache=_CACHE, inline="always")
def _surface_rates(S, cmd_surf, actuators, dS):
    """The actuator lags (zero when the surfaces follow their commands)."""
    for i in range(3):
        if actuators:
            dS[S_SURF + i] = actuator_rate(
                S[S_SURF + i], cmd_surf[i], BANDWIDTH_RPS, RATE_LIMITS[i], POSITION_LIMITS[i]
            )
        else:
            dS[S_SURF + i] = 0.0


@njit(cache=_CACHE)
def rk4_step(S, cmd_surf, throttle, P, T, t, dt, work, xd0, air):
    """Advance ``S`` in place by one RK4 step; ``work`` is (5, S_SIZE) scratch.

    ``xd0`` may hold the plant derivative (air-relative positions rates) already evaluated
    at ``S`` with the current surfaces, so that the first stage reuses it (only the power
    lag, the one part that depends on the new throttle, is evaluated again); an empty array
    means "evaluate it". ``air`` is the disturbance, held over the step.

    The target's stages depend on nothing of the chaser's; a stage whose target heading
    equals the previous stage's (every stage of a straight flight, the two midpoint stages
    of a steady turn) reuses its cosine and sine.
    """
    vh, vv = _target_speeds(P)
    memo = work[4][S_TGT : S_TGT + 3]  # the stage state's target part is unused: no allocation here
    memo[0] = math.nan
    _rk4_step(S, cmd_surf, throttle, P, T, t, dt, work, xd0, air, vh, vv, kernels.state_trig(S), memo)


@njit(cache=_CACHE, inline="always")
def _target_speeds(P):
    """The target's horizontal and vertical speeds V cos(gamma), V sin(gamma) (ft/s)."""
    return P[P_TGT_SPEED] * math.cos(P[P_TGT_GAMMA]), P[P_TGT_SPEED] * math.sin(P[P_TGT_GAMMA])


@njit(cache=_CACHE, inline="always")
def _rk4_step(S, cmd_surf, throttle, P, T, t, dt, work, xd0, air, vh, vv, trig0, memo):
    """:func:`rk4_step` given the target's horizontal and vertical speeds ``vh``, ``vv`` (ft/s),
    the sines and cosines of the state's angles ``trig0`` (``kernels.state_trig(S)``; the
    stages take theirs by angle addition from them, ``kernels.stage_trig``) and the target
    heading's last cosine and sine ``memo`` (heading, cos, sin).

    One loop over the four stages with one plant call site: written so, the step is ~50 ns
    cheaper than the same arithmetic through the stage helpers below (which the lane engine
    uses, and which tests/test_block.py holds to these bits)."""
    tmp = work[4]
    active = t + 0.5 * dt >= P[P_TGT_START]
    actuators = P[P_ACTUATORS] > 0.5
    kind, rate, start, period = int(P[P_TGT_KIND]), P[P_TGT_RATE], P[P_TGT_START], P[P_TGT_PERIOD]
    heading, c_head, s_head = memo[0], memo[1], memo[2]
    for stage in range(4):
        k = work[stage]
        h = 0.0 if stage == 0 else (dt if stage == 3 else 0.5 * dt)
        if stage == 0:
            for i in range(S_TGT):
                tmp[i] = S[i]
            now = S[S_TGT + 3]
        else:
            prev = work[stage - 1]
            for i in range(S_TGT):
                tmp[i] = S[i] + h * prev[i]
            now = S[S_TGT + 3] + h * prev[S_TGT + 3]
        if stage == 0 and xd0.shape[0] == 13:
            for i in range(12):
                k[i] = xd0[i]
            k[12] = kernels.power_dot(S[12], kernels.throttle_gearing(throttle))
            _add_wind(k, air)
        else:
            trig = kernels.stage_trig(S, trig0, tmp)  # at stage 0: trig0 itself, bit for bit
            _plant_xdot(tmp, throttle, P, T, k[:13], air, trig)
        _surface_rates(tmp, cmd_surf, actuators, k)
        if now != heading:
            heading = now
            c_head, s_head = math.cos(heading), math.sin(heading)
        target_derivative(c_head, s_head, vh, vv, kind, rate, start, period, t + h, active, k[S_TGT:])
    memo[0], memo[1], memo[2] = heading, c_head, s_head
    rk4_finish(S, dt, work, actuators)


@njit(cache=_CACHE, inline="always")
def rk4_first_stage(S, cmd_surf, throttle, actuators, k, xd0, air):
    """RK4's first stage of the chaser (model states and surfaces) into ``k`` from the plant
    derivative ``xd0`` (13) at ``S``: only the power lag, the one part that depends on the new
    throttle, is evaluated again (the surfaces do not jump when the actuators are on)."""
    for i in range(12):
        k[i] = xd0[i]
    k[12] = kernels.power_dot(S[12], kernels.throttle_gearing(throttle))
    _add_wind(k, air)
    _surface_rates(S, cmd_surf, actuators, k)


@njit(cache=_CACHE, inline="always")
def rk4_chaser_stage(S, cmd_surf, throttle, P, T, h, prev, k, tmp, air, trig0, actuators):
    """One RK4 stage of the chaser: ``k`` (its first S_TGT elements) at ``S + h prev``, using
    ``tmp`` as the stage state; ``h`` = 0 is the first stage, at ``S`` itself (``prev`` unread)."""
    for i in range(S_TGT):
        tmp[i] = S[i] if h == 0.0 else S[i] + h * prev[i]
    trig = kernels.stage_trig(S, trig0, tmp)  # at S itself: trig0, bit for bit
    _plant_xdot(tmp, throttle, P, T, k[:13], air, trig)
    _surface_rates(tmp, cmd_surf, actuators, k)


@njit(cache=_CACHE, inline="always")
def rk4_target_stages(S, P, t, dt, work, vh, vv, memo):
    """The target's four RK4 stages (elements S_TGT.. of ``work[0..3]``). They depend on
    nothing of the chaser's; a stage whose target heading equals the last one's, kept with
    its cosine and sine in ``memo`` (heading, cos, sin: every stage of a straight flight, the
    two midpoint stages of a steady turn), reuses them."""
    active = t + 0.5 * dt >= P[P_TGT_START]
    heading, c_head, s_head = memo[0], memo[1], memo[2]
    for stage in range(4):
        h = 0.0 if stage == 0 else (dt if stage == 3 else 0.5 * dt)
        heading, c_head, s_head = rk4_target_stage(S, P, stage, h, t, active, work, vh, vv, heading, c_head, s_head)
    memo[0], memo[1], memo[2] = heading, c_head, s_head


@njit(cache=_CACHE, inline="always")
def rk4_target_stage(S, P, stage, h, t, active, work, vh, vv, heading, c_head, s_head):
    """The target's RK4 stage ``stage`` (at ``S + h work[stage - 1]``) into ``work[stage]``,
    reusing the cosine and sine of the last ``heading`` when its heading is the same;
    returns the heading with its cosine and sine."""
    if stage == 0:
        now = S[S_TGT + 3]
    else:
        now = S[S_TGT + 3] + h * work[stage - 1][S_TGT + 3]
    if now != heading:
        heading = now
        c_head, s_head = math.cos(heading), math.sin(heading)
    kind, rate, start, period = int(P[P_TGT_KIND]), P[P_TGT_RATE], P[P_TGT_START], P[P_TGT_PERIOD]
    target_derivative(c_head, s_head, vh, vv, kind, rate, start, period, t + h, active, work[stage][S_TGT:])
    return heading, c_head, s_head


@njit(cache=_CACHE, inline="always")
def rk4_finish(S, dt, work, actuators):
    """RK4's weighted sum of the four stages ``work[0..3]`` into ``S``, the surfaces held inside
    their limits."""
    k1, k2, k3, k4 = work[0], work[1], work[2], work[3]
    for i in range(S.shape[0]):
        S[i] += rk4_increment(dt, k1[i], k2[i], k3[i], k4[i])
    if actuators:
        clip_surfaces(S)


@njit(cache=_CACHE, inline="always")
def rk4_increment(dt, k1, k2, k3, k4):
    """RK4's weighted sum of one element's four stage derivatives over the step ``dt``."""
    return dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


@njit(cache=_CACHE, inline="always")
def clip_surfaces(S):
    """The surface positions held inside their limits (after a step with the actuators on)."""
    for i in range(3):
        S[S_SURF + i] = clip(S[S_SURF + i], -POSITION_LIMITS[i], POSITION_LIMITS[i])


@njit(cache=_CACHE)
def _state_status(S, P):
    if not _all_finite(S):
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


@njit(cache=_CACHE)
def _update_metrics(M, t, truth, S, cmd, P):
    """Fold one recorded step into the online metrics; ``cmd`` are the surface commands (deg)."""
    d2r = math.pi / 180.0
    los = truth[OBS.los_error_rad]
    rng = truth[OBS.range_ft]
    load = truth[OBS.load_factor_g]
    if los >= 5.0 * d2r:
        M[M_LAST_BAD_LOS5] = t
    if los >= 1.0 * d2r:
        M[M_LAST_BAD_LOS1] = t
    if los >= 0.2 * d2r:
        M[M_LAST_BAD_LOS02] = t
    if abs(rng - P[P_RD]) > 10.0 / 0.3048:
        M[M_LAST_BAD_RANGE] = t
    M[M_MIN_RANGE] = min(M[M_MIN_RANGE], rng)
    M[M_MAX_ALPHA] = max(M[M_MAX_ALPHA], S[1])
    M[M_MIN_ALPHA] = min(M[M_MIN_ALPHA], S[1])
    M[M_MAX_ABS_BETA] = max(M[M_MAX_ABS_BETA], abs(S[2]))
    M[M_MAX_LOAD] = max(M[M_MAX_LOAD], load)
    M[M_MIN_LOAD] = min(M[M_MIN_LOAD], load)
    at_limit = False
    for i in range(3):
        if abs(cmd[i]) >= POSITION_LIMITS[i] - 1e-9:
            at_limit = True
    if at_limit:
        M[M_STEPS_AT_LIMIT] += 1.0
    late = t >= P[P_CHATTER_START]
    if late:
        M[M_MAX_LATE_LOS] = max(M[M_MAX_LATE_LOS], los)
    if M[M_ROWS] == 0:
        M[M_INITIAL_LOS] = los
    else:
        threshold = P[P_REV_RATE] * P[P_DT]
        for i in range(3):
            d = cmd[i] - M[M_PREV_EL + i]
            if abs(d) > threshold:
                s = 1.0 if d > 0.0 else -1.0
                if M[M_SIGN_EL + i] != 0.0 and s != M[M_SIGN_EL + i]:
                    M[M_REVERSALS] += 1.0
                    if late:
                        M[M_LATE_REVERSALS] += 1.0
                M[M_SIGN_EL + i] = s
    for i in range(3):
        M[M_PREV_EL + i] = cmd[i]
    M[M_FINAL_LOS] = los
    M[M_FINAL_RANGE] = rng
    M[M_ROWS] += 1.0


@njit(cache=_CACHE, inline="always")
def _closest_approach(S, xd, truth, dt):
    """Smallest chaser-target distance (ft) over the coming step, both flying straight.

    Sampling the range only at the steps would miss a fly-through: head-on, the two
    close by several metres per step.
    """
    rn = S[S_TGT] - S[9]
    re = S[S_TGT + 1] - S[10]
    rh = S[S_TGT + 2] - S[11]
    vn = truth[OBS.target_vn_fps] - xd[9]
    ve = truth[OBS.target_ve_fps] - xd[10]
    vu = -truth[OBS.target_vd_fps] - xd[11]
    vv = vn * vn + ve * ve + vu * vu
    tau = 0.0
    if vv > 0.0:
        tau = min(max(-(rn * vn + re * ve + rh * vu) / vv, 0.0), dt)
    dn = rn + vn * tau
    de = re + ve * tau
    du = rh + vu * tau
    return math.sqrt(dn * dn + de * de + du * du)


@njit(cache=_CACHE, inline="always")
def _observe(
    S, C, P, T, k, t, truth, xd_truth, obs, xd_obs, x_meas, noisy, perturbed, air, vh, vv, trig0, memo, given, R
):
    """The truth (for stops, metrics and RK4's first stage) and what the law observes.

    The truth is the flown aircraft (the model perturbed by P's scales) at the true state;
    the law observes the nominal model at the sensed state. When the two coincide (no noise,
    no model error) ``obs`` is ``truth`` and one evaluation serves both; with model error
    but no noise one pass fills both (they share the state: only the scaled part differs);
    with noise, two passes at two states. One call site in a loop of one or two passes, so
    that the observation is compiled once. Returns a stop
    status or RUNNING. Both see the disturbance ``air``; the LOS and the target's velocity are
    taken relative to the steady air mass, the frame of the velocity axes (docs/air.md).
    The target heading's cosine and sine come from ``memo`` (heading, cos, sin) when the
    heading is the one last seen, and are left there for RK4's first target stage. With
    ``given``, the truth's plant evaluation (:func:`smigc.laws.context.observe_plant`) is
    already in ``xd_truth``, in ``xd_obs`` when the pass is a pair, and in ``R`` with its
    chaser-only part (:func:`smigc.laws.context.observe_state`): the lane-block engine
    evaluates both for eight engagements at once at the end of their last step.
    """
    surfaces = S[S_SURF : S_SURF + 3]
    heading = S[S_TGT + 3]
    if heading != memo[0]:
        memo[0], memo[1], memo[2] = heading, math.cos(heading), math.sin(heading)
    flown = (P[P_AERO_SCALE], P[P_CONTROL_SCALE], P[P_MASS_SCALE], P[P_INERTIA_SCALE])
    nominal = (1.0, 1.0, 1.0, 1.0)
    if noisy:
        sensors.measure(S, P[P_SENSORS:], k, x_meas)
    pair = perturbed and not noisy
    for sensed in range(2 if noisy else 1):
        x = x_meas if sensed == 1 else S[:13]
        xd = xd_obs if sensed == 1 else xd_truth
        scales = nominal if sensed == 1 else flown
        trig = kernels.state_trig(x_meas) if sensed == 1 else trig0
        if sensed == 0 and given:
            plant = (R[0], R[1], R[2], R[3], R[4], R[5], R[6], R[7], R[8], R[9])
            g = PLANT_SIZE
            ws = (
                R[g], R[g + 1], R[g + 2], R[g + 3], R[g + 4], R[g + 5], R[g + 6], R[g + 7], R[g + 8], R[g + 9],
                R[g + 10], R[g + 11], R[g + 12], R[g + 13], R[g + 14], R[g + 15], R[g + 16], R[g + 17], R[g + 18],
                R[g + 19], R[g + 20],
            )  # fmt: skip
        else:
            d, d2, plant = observe_plant(x, C[C_THROTTLE], surfaces, P[P_XCG], T, air, trig, scales, nominal, pair)
            write_derivative(xd, d)
            if pair:
                write_derivative(xd_obs, d2)
            ws = observe_state(x, d, d2, surfaces[0], P[P_XCG], T, trig, plant, pair)
        observe_from_plant(
            x, surfaces, S[S_TGT:], vh, vv, memo[1], memo[2], xd, obs if sensed == 1 else truth, scales, air, xd_obs,
            obs, nominal, pair, trig, plant, ws,
        )  # fmt: skip
    obs[OBS.time_s] = t
    obs[OBS.step_s] = P[P_DT] * P[P_SAMPLE_STEPS]
    obs[OBS.throttle] = C[C_THROTTLE]
    obs[OBS.mass_slug] = kernels.MASS_SLUG
    if _closest_approach(S, xd_truth, truth, P[P_DT]) < P[P_COLLISION]:
        return STATUS_COLLISION
    if not _all_finite(obs):
        return STATUS_NONFINITE
    return STATUS_RUNNING


@njit(cache=_CACHE, inline="always")
def _all_finite(a):
    """True when every element of ``a`` is finite (one pass, no early exit: it vectorises)."""
    ok = True
    for i in range(a.shape[0]):
        ok &= math.isfinite(a[i])
    return ok


@njit(cache=_CACHE, inline="always")
def _law_status(law, seen, LP, LS, T, cmd, diag, M):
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
def _record(h, t, S, truth, xd_truth, surf_cmd, throttle, diag, air):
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
    return _fly(law, air_fn, S, C, P, T, LP, LS, AP, AS, M, k0, k1, hist, np.empty(SCRATCH_SIZE))


W_WORK = 3 + kernels.AIR_SIZE
W_XD_TRUTH = W_WORK + 5 * S_SIZE
W_CONST = W_XD_TRUTH + 3 * 13 + 2 * OBS_SIZE
W_MEMO = W_CONST + 4
W_PLANT = W_MEMO + 3
W_GIVEN = W_PLANT + PLANT_SIZE + STATE_SIZE
SCRATCH_SIZE = W_GIVEN + 1
"""Length of the loop's scratch vector: the clipped surface commands, the disturbance, RK4's
five stage vectors (from W_WORK), the truth's derivative (W_XD_TRUTH) and the observation's,
the sensed state, the truth and the observation; from W_CONST what :func:`start_scratch`
derives from P once per flight (the target's horizontal and vertical speeds, noisy sensors,
model error), from W_MEMO the target heading last seen with its cosine and sine (the
observation's and :func:`rk4_target_stages`': a straight target's are computed once); from
W_PLANT the truth's plant values for the next observation, then its chaser-only values
(:func:`smigc.laws.context.observe_state`), and at W_GIVEN whether they (and the derivatives
at W_XD_TRUTH) are there (set by the lane-block engine only)."""


@njit(cache=_CACHE, nogil=True, _nrt=False)
def _fly(law, air_fn, S, C, P, T, LP, LS, AP, AS, M, k0, k1, hist, W):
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
            _rk4_step(S, surf_cmd, C[C_THROTTLE], P, T, k * dt, dt, work, first_stage, air, vh, vv, trig, memo)
        air_phase = 0 if air_phase + 1 == air_every else air_phase + 1
        sample_phase = 0 if sample_phase + 1 == sample else sample_phase + 1
    if k_end == n_steps + 1:
        M[M_STATUS] = STATUS_COMPLETED
        return STATUS_COMPLETED
    return STATUS_RUNNING


@njit(cache=_CACHE, inline="always")
def start_scratch(W, P):
    """Start a flight's scratch ``W``: the disturbance zero (still air until the block first
    runs), what the step reads of ``P`` that never changes (at W_CONST) and no target heading
    remembered (:func:`rk4_target_stages`)."""
    for i in range(kernels.AIR_SIZE):
        W[3 + i] = 0.0
    scratch_constants(W, P)


@njit(cache=_CACHE, inline="always")
def scratch_constants(W, P):
    """The part of :func:`start_scratch` that reads ``P`` (W_CONST), and no target heading or
    plant values held (W_MEMO, W_GIVEN)."""
    W[W_CONST], W[W_CONST + 1] = _target_speeds(P)
    W[W_CONST + 2] = 1.0 if sensors.has_noise(P[P_SENSORS:]) else 0.0
    perturbed = not (P[P_AERO_SCALE] == P[P_CONTROL_SCALE] == P[P_MASS_SCALE] == P[P_INERTIA_SCALE] == 1.0)
    W[W_CONST + 3] = 1.0 if perturbed else 0.0
    W[W_MEMO] = math.nan
    W[W_GIVEN] = 0.0


@njit(cache=_CACHE, inline="always")
def step_front(law, air_fn, S, C, P, T, LP, LS, AP, AS, M, k, hist, W, air_now, law_now, trig):
    """Everything of step ``k`` before the integration, for one engagement: the stop checks,
    the disturbance block (when ``air_now``), the observation, the law and range keeper
    (when ``law_now``), the clipped commands into ``W[0:3]``, the metrics and the history row.
    ``trig`` is ``kernels.state_trig(S)`` (the lane-block engine computes it for eight
    engagements at once, with the same bits).

    Returns the status: one other than RUNNING has been recorded in ``M`` and ends the flight. Shared by the
    single-engagement loop (:func:`_fly`) and the lane-block loop (:mod:`smigc.block`), so
    that both fly the same code; ``W`` is the engagement's scratch (:data:`SCRATCH_SIZE`).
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
    status = _state_status(S, P)
    observed = status == STATUS_RUNNING
    if observed:
        if air_on and air_now:
            air_fn(AP, AS, k // int(P[P_AIR_STEPS]), t, S[11], S[0], C[C_DISTANCE], air)
            kernels.gust_angles_trig(S, air, trig[0], trig[1], trig[2], trig[3])
        memo = W[W_MEMO : W_MEMO + 3]
        given = W[W_GIVEN] != 0.0 and not (air_on and air_now)
        status = _observe(
            S, C, P, T, k, t, truth, xd_truth, obs, xd_obs, x_meas, noisy, perturbed, air, vh, vv, trig, memo,
            given, W[W_PLANT:W_GIVEN],
        )  # fmt: skip
    W[W_GIVEN] = 0.0
    seen = _delayed(C, obs, k, latency)
    if status == STATUS_RUNNING and law_now:
        status = _law_status(law, seen, LP, LS, T, cmd, diag, M)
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
    _update_metrics(M, t, truth, S, surf_cmd, P)
    if k < hist.shape[0]:
        _record(hist[k], t, S, truth, xd_truth, surf_cmd, throttle, diag, air)
    if k < n_steps:
        C[C_DISTANCE] += S[0] * dt
    return STATUS_RUNNING


@njit(cache=_CACHE, inline="always")
def _delayed(C, obs, k, latency):
    """The observation the law sees at step ``k``: ``obs`` itself, or the one of ``latency``
    steps ago from the ring in ``C`` (the oldest one while fewer have been made)."""
    if latency == 0:
        return obs
    n = latency + 1
    ring = C[C_RING : C_RING + n * OBS_SIZE]
    slot = (k % n) * OBS_SIZE
    for i in range(OBS_SIZE):
        ring[slot + i] = obs[i]
    old = (max(k - latency, 0) % n) * OBS_SIZE
    return ring[old : old + OBS_SIZE]


_LOADED: set = set()
_LOCK = threading.Lock()


def load_once(dispatcher, signature):
    """``dispatcher`` compiled once for ``signature`` (from numba's cache after the first time),
    then closed to other signatures. Thread-safe: threads that ask at once wait for the one
    that loads it (two loading one loop at once race in numba's ``disable_compile``)."""
    if id(dispatcher) not in _LOADED:
        with _LOCK:
            if id(dispatcher) not in _LOADED:
                dispatcher.compile(signature)
                dispatcher.disable_compile()
                _LOADED.add(id(dispatcher))
    return dispatcher


def is_loaded(dispatcher) -> bool:
    """True when :func:`load_once` has loaded ``dispatcher`` in this process."""
    return id(dispatcher) in _LOADED


def kernel():
    """:func:`run_steps` compiled once for :data:`RUN_SIGNATURE` (:func:`load_once`)."""
    return load_once(run_steps, RUN_SIGNATURE)


_AIR_READY: dict = {}


def air_kernel(air_on: bool):
    """The disturbance block to fly: :func:`still_air`, or the air model compiled for
    :data:`AIR_SIGNATURE` (compiled or loaded only when a run needs it)."""
    with _LOCK:
        return _air_kernel(air_on)


def _air_kernel(air_on: bool):
    if air_on not in _AIR_READY:
        if air_on:
            from smigc.air.kernels import air_block as fn
        else:
            fn = still_air
        fn.compile(AIR_SIGNATURE)
        _AIR_READY[air_on] = fn
    return _AIR_READY[air_on]


def is_compiled() -> bool:
    """True when this process has the loop compiled or loaded (so a call will not compile)."""
    return is_loaded(run_steps)
