"""What the loop observes at a step: the truth (stops, metrics, RK4's first stage), what the law
sees (the nominal model at the sensed state, through sensor latency), and the collision check."""

from __future__ import annotations

import math

from numba import njit

from smigc.engine import sensors
from smigc.engine.layout import (
    C_RING,
    C_THROTTLE,
    P_AERO_SCALE,
    P_COLLISION,
    P_CONTROL_SCALE,
    P_DT,
    P_INERTIA_SCALE,
    P_MASS_SCALE,
    P_SAMPLE_STEPS,
    P_SENSORS,
    P_XCG,
    S_SURF,
    S_TGT,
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


@njit(cache=_CACHE, **INLINE)
def observe_engagement(
    S, C, P, T, k, t, truth, xd_truth, obs, xd_obs, x_meas, noisy, perturbed, air, vh, vv, trig0, memo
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
    heading is the one last seen, and are left there for RK4's first target stage.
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
    if closest_approach(S, xd_truth, truth, P[P_DT]) < P[P_COLLISION]:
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
    ring = C[C_RING : C_RING + n * OBS_SIZE]
    slot = (k % n) * OBS_SIZE
    for i in range(OBS_SIZE):
        ring[slot + i] = obs[i]
    old = (max(k - latency, 0) % n) * OBS_SIZE
    return ring[old : old + OBS_SIZE]
