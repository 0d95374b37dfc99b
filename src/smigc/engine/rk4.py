"""One fixed RK4 step of the chaser (13 model states and three surface actuators) and the target:
the only integrator. The law's command is held over the step (zero-order hold)."""

from __future__ import annotations

import math

from numba import njit

from smigc.engine.layout import (
    PAR,
    POSITION_LIMITS,
    RATE_LIMITS,
    ST,
    ST_END,
)
from smigc.engine.targets import target_derivative
from smigc.f16 import kernels
from smigc.f16.actuators import BANDWIDTH_RPS, actuator_rate, clip
from smigc.f16.numerics import INLINE

_CACHE = True


@njit(cache=_CACHE, **INLINE)
def plant_xdot(S, throttle, P, T, xd, air, trig):
    """The derivative of the aircraft actually flown (the model perturbed by P's scales) in
    the disturbance ``air``, given the state's sines, cosines and density factor ``trig``
    (``kernels.state_trig`` or ``stage_trig``); the position rates include the steady wind."""
    r = kernels.xdot_scaled_trig(
        S[:13],
        throttle,
        S[ST.surfaces_elevator_deg],
        S[ST.surfaces_aileron_deg],
        S[ST.surfaces_rudder_deg],
        P[PAR.xcg],
        T,
        xd,
        P[PAR.aero_scale],
        P[PAR.control_scale],
        P[PAR.mass_scale],
        P[PAR.inertia_scale],
        air,
        trig,
    )
    add_wind(xd, air)
    return r


@njit(cache=_CACHE, **INLINE)
def add_wind(xd, air):
    """Position rates relative to the ground: the air-relative ones plus the steady wind (NED)."""
    xd[9] += air[0]
    xd[10] += air[1]
    xd[11] -= air[2]


@njit(cache=_CACHE, **INLINE)
def surface_rates(S, cmd_surf, actuators, dS):
    """The actuator lags (zero when the surfaces follow their commands)."""
    for i in range(3):
        if actuators:
            dS[ST.surfaces + i] = actuator_rate(
                S[ST.surfaces + i], cmd_surf[i], BANDWIDTH_RPS, RATE_LIMITS[i], POSITION_LIMITS[i]
            )
        else:
            dS[ST.surfaces + i] = 0.0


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
    vh, vv = target_speeds(P)
    memo = work[4][ST.target : ST.target + 3]  # the stage state's target part is unused: no allocation here
    memo[0] = math.nan
    rk4_advance(S, cmd_surf, throttle, P, T, t, dt, work, xd0, air, vh, vv, kernels.state_trig(S), memo)


@njit(cache=_CACHE, **INLINE)
def target_speeds(P):
    """The target's horizontal and vertical speeds V cos(gamma), V sin(gamma) (ft/s)."""
    return P[PAR.target_speed_fps] * math.cos(P[PAR.target_flight_path_rad]), P[PAR.target_speed_fps] * math.sin(
        P[PAR.target_flight_path_rad]
    )


@njit(cache=_CACHE, **INLINE)
def rk4_advance(S, cmd_surf, throttle, P, T, t, dt, work, xd0, air, vh, vv, trig0, memo):
    """:func:`rk4_step` given the target's horizontal and vertical speeds ``vh``, ``vv`` (ft/s),
    the sines and cosines of the state's angles ``trig0`` (``kernels.state_trig(S)``; the
    stages take theirs by angle addition from them, ``kernels.stage_trig``) and the target
    heading's last cosine and sine ``memo`` (heading, cos, sin).

    One loop over the four stages with one plant call site, so that the plant derivative is
    compiled once."""
    tmp = work[4]
    active = t + 0.5 * dt >= P[PAR.target_start_s]
    actuators = P[PAR.actuators] > 0.5
    kind, rate, start, period = (
        int(P[PAR.target_kind]),
        P[PAR.target_turn_rate_rps],
        P[PAR.target_start_s],
        P[PAR.target_period_s],
    )
    heading, c_head, s_head = memo[0], memo[1], memo[2]
    for stage in range(4):
        k = work[stage]
        h = 0.0 if stage == 0 else (dt if stage == 3 else 0.5 * dt)
        if stage == 0:
            for i in range(ST.target):
                tmp[i] = S[i]
            now = S[ST.target_heading_rad]
        else:
            prev = work[stage - 1]
            for i in range(ST.target):
                tmp[i] = S[i] + h * prev[i]
            now = S[ST.target_heading_rad] + h * prev[ST.target_heading_rad]
        if stage == 0 and xd0.shape[0] == 13:
            for i in range(12):
                k[i] = xd0[i]
            k[12] = kernels.power_dot(S[12], kernels.throttle_gearing(throttle))
            add_wind(k, air)
        else:
            trig = kernels.stage_trig(S, trig0, tmp)  # at stage 0: trig0 itself, bit for bit
            plant_xdot(tmp, throttle, P, T, k[:13], air, trig)
        surface_rates(tmp, cmd_surf, actuators, k)
        if now != heading:
            heading = now
            c_head, s_head = math.cos(heading), math.sin(heading)
        target_derivative(
            c_head, s_head, vh, vv, kind, rate, start, period, t + h, active, k[ST.target : ST_END.target]
        )
    memo[0], memo[1], memo[2] = heading, c_head, s_head
    rk4_finish(S, dt, work, actuators)


@njit(cache=_CACHE, **INLINE)
def rk4_finish(S, dt, work, actuators):
    """RK4's weighted sum of the four stages ``work[0..3]`` into ``S``, the surfaces held inside
    their limits."""
    k1, k2, k3, k4 = work[0], work[1], work[2], work[3]
    for i in range(S.shape[0]):
        S[i] += rk4_increment(dt, k1[i], k2[i], k3[i], k4[i])
    if actuators:
        clip_surfaces(S)


@njit(cache=_CACHE, **INLINE)
def rk4_increment(dt, k1, k2, k3, k4):
    """RK4's weighted sum of one element's four stage derivatives over the step ``dt``."""
    return dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


@njit(cache=_CACHE, **INLINE)
def clip_surfaces(S):
    """The surface positions held inside their limits (after a step with the actuators on)."""
    for i in range(3):
        S[ST.surfaces + i] = clip(S[ST.surfaces + i], -POSITION_LIMITS[i], POSITION_LIMITS[i])
