"""What the loop observes at a step: the truth (stops, metrics, RK4's first stage), what the law
sees (the nominal model at the sensed state, through sensor latency), and the collision check."""

from __future__ import annotations

import math

from numba import njit

from smigc.engine import sensors
from smigc.engine.layout import (
    LOOP,
    PAR,
    PAR_END,
    SCR,
    SCR_END,
    ST,
    ST_END,
    STATUS_COLLISION,
    STATUS_NONFINITE,
    STATUS_RUNNING,
)
from smigc.f16 import kernels
from smigc.f16.numerics import INLINE
from smigc.laws.context import observe_from_plant, observe_plant, observe_state, write_derivative
from smigc.laws.observation import OBS, OBS_SIZE

_CACHE = True


@njit(cache=_CACHE, **INLINE)
def closest_approach(S, xd, truth, dt):
    """Smallest chaser-target distance (ft) over the coming step, both flying straight.

    Sampling the range only at the steps would miss a fly-through: head-on, the two
    close by several metres per step.
    """
    rn = S[ST.target_north_ft] - S[ST.chaser_north_ft]
    re = S[ST.target_east_ft] - S[ST.chaser_east_ft]
    rh = S[ST.target_altitude_ft] - S[ST.chaser_altitude_ft]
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


@njit(cache=_CACHE, **INLINE)
def observe_engagement(S, C, P, T, W, obs, k, t, trig0):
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
    heading is the one last seen, and are left there for RK4's first target stage.

    ``W`` is the loop's scratch (:data:`SCRATCH`): the truth, the derivatives, the sensed
    state, the disturbance and the memo are its slots; ``obs`` is its ``obs`` slot, or the
    truth's when the two coincide. ``trig0`` is ``kernels.state_trig(S)``.
    """
    noisy, perturbed = W[SCR.noisy] != 0.0, W[SCR.perturbed] != 0.0
    truth, air = W[SCR.truth : SCR_END.truth], W[SCR.air : SCR_END.air]
    xd_truth, xd_obs = W[SCR.xd_truth : SCR_END.xd_truth], W[SCR.xd_obs : SCR_END.xd_obs]
    x_meas, memo = W[SCR.x_meas : SCR_END.x_meas], W[SCR.memo : SCR_END.memo]
    vh, vv = W[SCR.target_vh_fps], W[SCR.target_vv_fps]
    surfaces = S[ST.surfaces : ST_END.surfaces]
    heading = S[ST.target_heading_rad]
    if heading != memo[0]:
        memo[0], memo[1], memo[2] = heading, math.cos(heading), math.sin(heading)
    flown = (P[PAR.aero_scale], P[PAR.control_scale], P[PAR.mass_scale], P[PAR.inertia_scale])
    nominal = (1.0, 1.0, 1.0, 1.0)
    if noisy:
        sensors.measure(S, P[PAR.sensors : PAR_END.sensors], k, x_meas)
    pair = perturbed and not noisy
    for sensed in range(2 if noisy else 1):
        x = x_meas if sensed == 1 else S[:13]
        xd = xd_obs if sensed == 1 else xd_truth
        scales = nominal if sensed == 1 else flown
        trig = kernels.state_trig(x_meas) if sensed == 1 else trig0
        d, d2, plant = observe_plant(x, C[LOOP.throttle], surfaces, P[PAR.xcg], T, air, trig, scales, nominal, pair)
        write_derivative(xd, d)
        if pair:
            write_derivative(xd_obs, d2)
        ws = observe_state(x, d, d2, surfaces[0], P[PAR.xcg], T, trig, plant, pair)
        observe_from_plant(
            x, surfaces, S[ST.target : ST_END.target], vh, vv, memo[1], memo[2], xd, obs if sensed == 1 else truth,
            scales, air, xd_obs, obs, nominal, pair, trig, plant, ws,
        )  # fmt: skip
    obs[OBS.time_s] = t
    obs[OBS.step_s] = P[PAR.dt_s] * P[PAR.sample_steps]
    obs[OBS.throttle] = C[LOOP.throttle]
    obs[OBS.mass_slug] = kernels.MASS_SLUG
    if closest_approach(S, xd_truth, truth, P[PAR.dt_s]) < P[PAR.collision_range_ft]:
        return STATUS_COLLISION
    if not all_finite(obs):
        return STATUS_NONFINITE
    return STATUS_RUNNING


@njit(cache=_CACHE, **INLINE)
def all_finite(a):
    """True when every element of ``a`` is finite (one pass, no early exit: it vectorises)."""
    ok = True
    for i in range(a.shape[0]):
        ok &= math.isfinite(a[i])
    return ok


@njit(cache=_CACHE, inline="always")
def delayed_observation(C, obs, k, latency):
    """The observation the law sees at step ``k``: ``obs`` itself, or the one of ``latency``
    steps ago from the ring in ``C`` (the oldest one while fewer have been made)."""
    if latency == 0:
        return obs
    n = latency + 1
    ring = C[LOOP.ring : LOOP.ring + n * OBS_SIZE]
    slot = (k % n) * OBS_SIZE
    for i in range(OBS_SIZE):
        ring[slot + i] = obs[i]
    old = (max(k - latency, 0) % n) * OBS_SIZE
    return ring[old : old + OBS_SIZE]
