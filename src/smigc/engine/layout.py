"""The engine's vectors, assembled from the blocks' declared layouts (:mod:`smigc.layouts`).

* ``S`` (:data:`STATE`): the chaser's 13 model states, its surface positions, the target's state;
* ``P`` (:data:`PARAMS`): the loop's own parameters, then the target's, the range keeper's, the
  metrics' and the sensors' blocks;
* ``C`` (:data:`LOOP_STATE`): what the loop holds between steps;
* ``hist`` rows (:data:`HISTORY`): the recorded channels, the air block's outputs, the law's
  diagnostics; each slot names its public channel (:data:`smigc.result.CHANNELS`);
* ``M`` (:data:`METRICS`, :mod:`smigc.engine.accumulate`): the online metrics;
* ``W`` (:data:`SCRATCH`): the loop's scratch.

Compiled code reads them by name (``P[PAR.dt_s]``, ``S[ST.target_heading_rad]``) and takes views
by a slot's first index and end (``W[SCR.air : SCR_END.air]``); every index is the declaration's.
Model units (ft, rad, s) inside; the slot names say which.
"""

from __future__ import annotations

from smigc import status as st
from smigc import units
from smigc.air.layout import AIR_OUT
from smigc.engine import accumulate, sensors, targets
from smigc.f16 import kernels
from smigc.f16 import model as f16_model
from smigc.f16.actuators import POSITION_LIMIT_DEG, RATE_LIMIT_DPS
from smigc.laws import range_keeper
from smigc.laws.interface import DIAG_SIZE
from smigc.laws.observation import OBS_SIZE
from smigc.layouts import Layout, Slot

__all__ = [
    "DIAG_SIZE",
    "OBS_SIZE",
    "SURFACES",
    "STATE",
    "ST",
    "ST_END",
    "S_SIZE",
    "CHASER_SIZE",
    "PARAMS",
    "PAR",
    "PAR_END",
    "P_SIZE",
    "LOOP_STATE",
    "LOOP",
    "LOOP_END",
    "HISTORY",
    "HIS",
    "H_SIZE",
    "METRICS",
    "MET",
    "M_SIZE",
    "SCRATCH",
    "SCR",
    "SCR_END",
    "SCRATCH_SIZE",
    "POSITION_LIMITS",
    "RATE_LIMITS",
    "STATUS_RUNNING",
    "STATUS_COMPLETED",
    "STATUS_ALPHA",
    "STATUS_BETA",
    "STATUS_SPEED",
    "STATUS_GROUND",
    "STATUS_SINGULAR",
    "STATUS_NONFINITE",
    "STATUS_PITCH",
    "STATUS_COLLISION",
    "STATUS_TARGET_ABEAM",
    "STATUS_LAW_ERROR",
    "loop_state_size",
]

SURFACES = Layout(
    "Surfaces",
    (
        Slot("elevator_deg", "deg", "elevator position"),
        Slot("aileron_deg", "deg", "aileron position"),
        Slot("rudder_deg", "deg", "rudder position"),
    ),
    "the surface actuators' positions",
)

STATE = Layout(
    "EngineState",
    (
        Slot.of("chaser", f16_model.STATE),
        Slot.of("surfaces", SURFACES),
        Slot.of("target", targets.STATE),
    ),
    "the engagement's state: chaser, surfaces, target",
)
ST = STATE.index
ST_END = STATE.end
S_SIZE = STATE.size
CHASER_SIZE = f16_model.STATE.size

PARAMS = Layout(
    "EngineParams",
    (
        Slot("dt_s", "s", "integration step"),
        Slot("xcg", "-", "centre of gravity, fraction of the mean chord"),
        Slot("actuators", "-", "1: surfaces follow first-order actuators, 0: their commands"),
        Slot.of("target", targets.PARAMS),
        Slot.of("range_keeper", range_keeper.PARAMS),
        Slot("alpha_max_rad", "rad", "stop: angle of attack above"),
        Slot("alpha_min_rad", "rad", "stop: angle of attack below"),
        Slot("beta_max_rad", "rad", "stop: |sideslip| above"),
        Slot("min_speed_fps", "ft/s", "stop: airspeed below"),
        Slot.of("metrics", accumulate.PARAMS),
        Slot("collision_range_ft", "ft", "stop: closest approach over a step below"),
        Slot("n_steps", "-", "steps of the run (step n_steps only records)"),
        Slot("aero_scale", "-", "model error of the flown aircraft: aerodynamic coefficients"),
        Slot("control_scale", "-", "model error: control derivatives"),
        Slot("mass_scale", "-", "model error: mass"),
        Slot("inertia_scale", "-", "model error: inertias"),
        Slot("latency_steps", "-", "the law sees the observation of this many steps ago"),
        Slot("sample_steps", "-", "the law runs every this many steps, its commands held between"),
        Slot("air_steps", "-", "the air block runs every this many steps, its output held between"),
        Slot.of("sensors", sensors.PARAMS),
    ),
    "the engagement's parameters. The plant flies the model perturbed by the scales (the law "
    "assumes the nominal model); the air block's filters are discretised at air_steps steps",
)
PAR = PARAMS.index
PAR_END = PARAMS.end
P_SIZE = PARAMS.size

LOOP_STATE = Layout(
    "LoopState",
    (
        Slot("throttle", "-", "throttle command held between law samples (0..1)"),
        Slot("distance_ft", "ft", "distance flown through the air (for discrete gusts)"),
        Slot("command_deg", "deg", "the law's last command (aileron, elevator, rudder)", 3),
        Slot("diag", "-", "the law's last diagnostics (the law's own units)", DIAG_SIZE),
        Slot("ring", "-", "ring of the last latency_steps + 1 observations (see loop_state_size)", 0),
    ),
    "the loop's own state, held between steps",
)
LOOP = LOOP_STATE.index
LOOP_END = LOOP_STATE.end

_FT, _R2D = units.FT_TO_M, units.DEG_PER_RAD


HISTORY = Layout(
    "History",
    (
        Slot.recorded("time_s", "s", "time since the start", "time_s", "s", 1.0),
        Slot.recorded("north_ft", "ft", "chaser north", "north_m", "m", _FT),
        Slot.recorded("east_ft", "ft", "chaser east", "east_m", "m", _FT),
        Slot.recorded("altitude_ft", "ft", "chaser altitude", "altitude_m", "m", _FT),
        Slot.recorded("target_north_ft", "ft", "target north", "target_north_m", "m", _FT),
        Slot.recorded("target_east_ft", "ft", "target east", "target_east_m", "m", _FT),
        Slot.recorded("target_altitude_ft", "ft", "target altitude", "target_altitude_m", "m", _FT),
        Slot.recorded("target_heading_rad", "rad", "target heading", "target_heading_deg", "deg", _R2D),
        Slot.recorded("speed_fps", "ft/s", "true airspeed", "speed_mps", "m/s", _FT),
        Slot.recorded("ground_speed_fps", "ft/s", "horizontal ground speed", "ground_speed_mps", "m/s", _FT),
        Slot.recorded("range_ft", "ft", "range to the target", "range_m", "m", _FT),
        Slot.recorded("los_error_rad", "rad", "angle between velocity and LOS", "los_error_deg", "deg", _R2D),
        Slot.recorded("alpha_rad", "rad", "angle of attack", "alpha_deg", "deg", _R2D),
        Slot.recorded("beta_rad", "rad", "sideslip", "beta_deg", "deg", _R2D),
        Slot.recorded("roll_rad", "rad", "Euler roll", "roll_deg", "deg", _R2D),
        Slot.recorded("pitch_rad", "rad", "Euler pitch", "pitch_deg", "deg", _R2D),
        Slot.recorded("yaw_rad", "rad", "Euler yaw", "yaw_deg", "deg", _R2D),
        Slot.recorded("bank_rad", "rad", "wind-axis bank mu", "bank_deg", "deg", _R2D),
        Slot.recorded("gamma_rad", "rad", "flight-path angle", "gamma_deg", "deg", _R2D),
        Slot.recorded("heading_rad", "rad", "flight-path heading", "heading_deg", "deg", _R2D),
        Slot.recorded("p_rps", "rad/s", "body roll rate", "p_dps", "deg/s", _R2D),
        Slot.recorded("q_rps", "rad/s", "body pitch rate", "q_dps", "deg/s", _R2D),
        Slot.recorded("r_rps", "rad/s", "body yaw rate", "r_dps", "deg/s", _R2D),
        Slot.recorded("load_factor_g", "g", "load factor", "load_factor_g", "g", 1.0),
        Slot.recorded("elevator_deg", "deg", "elevator position", "elevator_deg", "deg", 1.0),
        Slot.recorded("aileron_deg", "deg", "aileron position", "aileron_deg", "deg", 1.0),
        Slot.recorded("rudder_deg", "deg", "rudder position", "rudder_deg", "deg", 1.0),
        Slot.recorded("elevator_cmd_deg", "deg", "elevator command (clipped)", "elevator_cmd_deg", "deg", 1.0),
        Slot.recorded("aileron_cmd_deg", "deg", "aileron command (clipped)", "aileron_cmd_deg", "deg", 1.0),
        Slot.recorded("rudder_cmd_deg", "deg", "rudder command (clipped)", "rudder_cmd_deg", "deg", 1.0),
        Slot.recorded("throttle", "-", "throttle command", "throttle", "-", 1.0),
        Slot.recorded("power_pct", "%", "engine power", "power_pct", "%", 1.0),
        Slot.recorded("thrust_lbf", "lbf", "engine thrust", "thrust_n", "N", units.LBF_TO_N),
        Slot.of("air", AIR_OUT),
        Slot("diag", "-", "the law's diagnostics, under the law's own names and units", DIAG_SIZE),
    ),
    "one history row: the channels every run records (model units), the air block's outputs, "
    "then the law's diagnostics",
)
HIS = HISTORY.index
H_SIZE = HISTORY.size

METRICS = accumulate.METRICS
MET = accumulate.MET
M_SIZE = METRICS.size

SCRATCH = Layout(
    "Scratch",
    (
        Slot("surface_cmd_deg", "deg", "the clipped surface commands (elevator, aileron, rudder)", 3),
        Slot("air", "-", "the disturbance the plant takes (kernels.AIR_SIZE)", kernels.AIR_SIZE),
        Slot("work", "-", "RK4's five stage vectors", 5 * S_SIZE),
        Slot("xd_truth", "-", "the flown aircraft's derivative at the step start", CHASER_SIZE),
        Slot("xd_obs", "-", "the derivative of the aircraft the law observes", CHASER_SIZE),
        Slot("x_meas", "-", "the sensed chaser state", CHASER_SIZE),
        Slot("truth", "-", "the true observation", OBS_SIZE),
        Slot("obs", "-", "the observation the law sees (with noise or model error)", OBS_SIZE),
        Slot("target_vh_fps", "ft/s", "target's horizontal speed V cos(gamma), once per flight"),
        Slot("target_vv_fps", "ft/s", "target's vertical speed V sin(gamma), once per flight"),
        Slot("noisy", "-", "1 when any sensor noise is on"),
        Slot("perturbed", "-", "1 when the flown model differs from the nominal one"),
        Slot("memo", "-", "the target heading last seen, its cosine and sine", 3),
    ),
    "the loop's scratch: a step allocates nothing",
)
SCR = SCRATCH.index
SCR_END = SCRATCH.end
SCRATCH_SIZE = SCRATCH.size


def loop_state_size(latency_steps: int) -> int:
    """Length of the loop-state vector ``C`` for a latency of ``latency_steps`` steps (no ring
    without latency: the law then sees the observation itself)."""
    return LOOP_STATE.size + (latency_steps + 1) * OBS_SIZE if latency_steps > 0 else LOOP_STATE.size


POSITION_LIMITS = POSITION_LIMIT_DEG

RATE_LIMITS = RATE_LIMIT_DPS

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
