"""The loop's online metrics: accumulated at every recorded step, so that a batch keeps no history
(:func:`smigc.engine.metrics.metrics_from_accumulators` turns them into the named metrics)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from smigc.engine.layout import (
    M_FINAL_LOS,
    M_FINAL_RANGE,
    M_INITIAL_LOS,
    M_LAST_BAD_LOS02,
    M_LAST_BAD_LOS1,
    M_LAST_BAD_LOS5,
    M_LAST_BAD_RANGE,
    M_LATE_REVERSALS,
    M_MAX_ABS_BETA,
    M_MAX_ALPHA,
    M_MAX_LATE_LOS,
    M_MAX_LOAD,
    M_MIN_ALPHA,
    M_MIN_LOAD,
    M_MIN_RANGE,
    M_PREV_EL,
    M_REVERSALS,
    M_ROWS,
    M_SIGN_EL,
    M_STATUS,
    M_STEPS_AT_LIMIT,
    M_STOP_LOS,
    M_STOP_TIME,
    P_CHATTER_START,
    P_DT,
    P_RD,
    P_REV_RATE,
    POSITION_LIMITS,
    STATUS_RUNNING,
)
from smigc.laws.observation import OBS

_CACHE = True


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


@njit(cache=_CACHE)
def update_metrics(M, t, truth, S, cmd, P):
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
