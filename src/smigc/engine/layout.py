"""The engine's vectors and their indices (model units): the chaser's and the target's state ``S``,
the parameters ``P``, the loop's own state ``C``, the history row ``H``, the online metrics ``M``
and the loop's scratch ``W``; the status codes the loop records."""

from __future__ import annotations

from smigc import status as st
from smigc.air.kernels import AIR_OUT_SIZE
from smigc.engine import sensors
from smigc.f16 import kernels
from smigc.f16.actuators import POSITION_LIMIT_DEG, RATE_LIMIT_DPS
from smigc.laws.interface import DIAG_SIZE
from smigc.laws.observation import OBS_SIZE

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
the nominal model); P_SENSORS .. are the sensor block's parameters (:mod:`smigc.engine.sensors`);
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

W_WORK = 3 + kernels.AIR_SIZE

W_XD_TRUTH = W_WORK + 5 * S_SIZE

W_CONST = W_XD_TRUTH + 3 * 13 + 2 * OBS_SIZE

W_MEMO = W_CONST + 4

SCRATCH_SIZE = W_MEMO + 3
"""Length of the loop's scratch vector: the clipped surface commands, the disturbance, RK4's
five stage vectors (from W_WORK), the truth's derivative (W_XD_TRUTH) and the observation's,
the sensed state, the truth and the observation; from W_CONST what :func:`start_scratch`
derives from P once per flight (the target's horizontal and vertical speeds, noisy sensors,
model error), from W_MEMO the target heading last seen with its cosine and sine (the
observation's and RK4's target stages': a straight target's are computed once)."""
