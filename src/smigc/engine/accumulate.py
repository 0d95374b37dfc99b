"""The loop's online metrics: accumulated at every recorded step, so that a batch keeps no history
(:func:`smigc.engine.metrics.metrics_from_accumulators` turns them into the named metrics)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from smigc.f16.actuators import POSITION_LIMIT_DEG
from smigc.f16.model import STATE as CHASER_STATE
from smigc.laws.observation import OBS
from smigc.layouts import Layout, Slot
from smigc.status import RUNNING

_CACHE = True
CHASER = CHASER_STATE.index

PARAMS = Layout(
    "MetricParams",
    (
        Slot("late_window_start_s", "s", "start of the late window (reversals and LOS error after it)"),
        Slot("reversal_deadband_dps", "deg/s", "a command change slower than this is no reversal"),
    ),
    "the metrics' parameters",
)
MP = PARAMS.index

METRICS = Layout(
    "Metrics",
    (
        Slot("last_bad_los5_s", "s", "last time the LOS error was 5 deg or more (-1: never)"),
        Slot("last_bad_los1_s", "s", "last time the LOS error was 1 deg or more (-1: never)"),
        Slot("last_bad_range_s", "s", "last time the range was more than 10 m from R_d (-1: never)"),
        Slot("min_range_ft", "ft", "smallest range recorded"),
        Slot("max_alpha_rad", "rad", "largest angle of attack"),
        Slot("min_alpha_rad", "rad", "smallest angle of attack"),
        Slot("max_abs_beta_rad", "rad", "largest |sideslip|"),
        Slot("max_load_g", "g", "largest load factor"),
        Slot("min_load_g", "g", "smallest load factor"),
        Slot("steps_at_limit", "-", "steps with a surface command at its position limit"),
        Slot("reversals", "-", "surface command reversals"),
        Slot("late_reversals", "-", "reversals in the late window"),
        Slot("rows", "-", "steps recorded"),
        Slot("status", "-", "the run's status code (smigc.status)"),
        Slot("initial_los_rad", "rad", "LOS error at the first step"),
        Slot("max_late_los_rad", "rad", "largest LOS error in the late window"),
        Slot("final_los_rad", "rad", "LOS error at the last recorded step"),
        Slot("final_range_ft", "ft", "range at the last recorded step"),
        Slot("stop_time_s", "s", "time of the stop (NaN: none)"),
        Slot("command_sign", "-", "sign of each surface command's last change (elevator, aileron, rudder)", 3),
        Slot("previous_command_deg", "deg", "each surface command at the previous step", 3),
        Slot("last_bad_los02_s", "s", "last time the LOS error was 0.2 deg or more (-1: never)"),
        Slot("stop_los_rad", "rad", "LOS error at the stop (NaN: none)"),
        Slot(
            "law_code",
            "-",
            "0, or after a LAW_ERROR stop the code the law returned (NaN: its step raised)",
        ),
        Slot(
            "law_raise",
            "-",
            "0 unless set before a flight: the law's exception leaves the loop (for the replay of "
            ":func:`smigc.sim.law_error_detail`, which reads it)",
        ),
    ),
    "the online metrics (:func:`smigc.engine.metrics.metrics_from_accumulators` names them in SI)",
)
MET = METRICS.index


@njit(cache=_CACHE)
def init_metrics(M):
    """Reset the online metrics."""
    M[:] = 0.0
    M[MET.last_bad_los5_s] = -1.0
    M[MET.last_bad_los1_s] = -1.0
    M[MET.last_bad_los02_s] = -1.0
    M[MET.last_bad_range_s] = -1.0
    M[MET.min_range_ft] = np.inf
    M[MET.max_alpha_rad] = -np.inf
    M[MET.min_alpha_rad] = np.inf
    M[MET.max_load_g] = -np.inf
    M[MET.min_load_g] = np.inf
    M[MET.max_abs_beta_rad] = 0.0
    M[MET.status] = RUNNING
    M[MET.stop_time_s] = np.nan
    M[MET.stop_los_rad] = np.nan


@njit(cache=_CACHE)
def update_metrics(M, t, truth, S, cmd, MPV, desired_range_ft, dt):
    """Fold one recorded step into the online metrics ``M`` (:data:`METRICS`); ``cmd`` are the
    surface commands (deg), ``MPV`` the metrics' parameters (:data:`PARAMS`), ``dt`` the step (s)."""
    d2r = math.pi / 180.0
    los = truth[OBS.los_error_rad]
    rng = truth[OBS.range_ft]
    load = truth[OBS.load_factor_g]
    if los >= 5.0 * d2r:
        M[MET.last_bad_los5_s] = t
    if los >= 1.0 * d2r:
        M[MET.last_bad_los1_s] = t
    if los >= 0.2 * d2r:
        M[MET.last_bad_los02_s] = t
    if abs(rng - desired_range_ft) > 10.0 / 0.3048:
        M[MET.last_bad_range_s] = t
    M[MET.min_range_ft] = min(M[MET.min_range_ft], rng)
    M[MET.max_alpha_rad] = max(M[MET.max_alpha_rad], S[CHASER.alpha_rad])
    M[MET.min_alpha_rad] = min(M[MET.min_alpha_rad], S[CHASER.alpha_rad])
    M[MET.max_abs_beta_rad] = max(M[MET.max_abs_beta_rad], abs(S[CHASER.beta_rad]))
    M[MET.max_load_g] = max(M[MET.max_load_g], load)
    M[MET.min_load_g] = min(M[MET.min_load_g], load)
    at_limit = False
    for i in range(3):
        if abs(cmd[i]) >= POSITION_LIMIT_DEG[i] - 1e-9:
            at_limit = True
    if at_limit:
        M[MET.steps_at_limit] += 1.0
    late = t >= MPV[MP.late_window_start_s]
    if late:
        M[MET.max_late_los_rad] = max(M[MET.max_late_los_rad], los)
    if M[MET.rows] == 0:
        M[MET.initial_los_rad] = los
    else:
        threshold = MPV[MP.reversal_deadband_dps] * dt
        for i in range(3):
            d = cmd[i] - M[MET.previous_command_deg + i]
            if abs(d) > threshold:
                s = 1.0 if d > 0.0 else -1.0
                if M[MET.command_sign + i] != 0.0 and s != M[MET.command_sign + i]:
                    M[MET.reversals] += 1.0
                    if late:
                        M[MET.late_reversals] += 1.0
                M[MET.command_sign + i] = s
    for i in range(3):
        M[MET.previous_command_deg + i] = cmd[i]
    M[MET.final_los_rad] = los
    M[MET.final_range_ft] = rng
    M[MET.rows] += 1.0
