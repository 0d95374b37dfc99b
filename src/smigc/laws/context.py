"""Compiled kernels that build the observation a law sees.

:func:`observe_into` evaluates the nominal plant once per controller step and fills the
observation vector (:class:`smigc.laws.observation.OBS`, model units): wind-axis angles
and their exact rates, body rates and accelerations, the LOS in velocity axes, forces, air
data and the control Jacobian B_f. The helpers a law calls are in :mod:`smigc.laws.helpers`
(re-exported here, where laws written for 0.5 import them from).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from smigc.f16 import control_derivatives as derivatives
from smigc.f16 import kernels
from smigc.f16.numerics import INLINE
from smigc.frames import to_velocity_axes, wind_axis_angles_trig, wind_axis_rates
from smigc.laws.helpers import (  # noqa: F401  (re-exported: laws written for 0.5 import them from here)
    SINGULAR_TOL,
    control_jacobian,
    matmul3,
    solve3,
    stability_to_rates,
    stability_to_rates_trig,
    stack_buffer,
    wrap_angle,
)
from smigc.laws.observation import BF, OBS, OBS_SIZE

NOMINAL = (1.0, 1.0, 1.0, 1.0)
"""The scales of the nominal model (aero, control, mass, inertia)."""

_CACHE = True


@njit(cache=_CACHE, **INLINE)
def observe_into(x, surfaces, throttle, target, target_speed, target_gamma, xcg, T, xd, obs, scales, air):
    """Fill the observation ``obs`` (except time, step and throttle) for a chaser and target.

    Parameters
    ----------
    x : (13,) chaser model state. surfaces : (3,) elevator, aileron, rudder positions, deg.
    throttle : last throttle command (affects only the power-lag derivative).
    target : (4,) target north ft, east ft, altitude ft, heading rad.
    target_speed : ft/s. target_gamma : target flight-path angle, rad.
    xd : (13,) scratch, receives the chaser's state derivative.
    obs : (OBS_SIZE,) receives the observation, B_f included.
    scales : (aero, control, mass, inertia) scales of the aircraft evaluated: all 1.0 for the
        nominal model (what laws observe); the flown aircraft's for the engine's truth. Only
        the derivative, the forces and the load factor use them; B_f and the lift-curve slope
        are always the nominal model's.
    air : (9,) the disturbance (:mod:`smigc.air.kernels`): gusts enter the derivative; the
        steady wind ``air[0:3]`` (NED ft/s) makes the target's velocity relative to the air
        mass. ``xd`` keeps the air-relative position rates.
    """
    vh = target_speed * math.cos(target_gamma)
    vv = target_speed * math.sin(target_gamma)
    observe_pair_into(
        x,
        surfaces,
        throttle,
        target,
        vh,
        vv,
        math.cos(target[3]),
        math.sin(target[3]),
        xcg,
        T,
        xd,
        obs,
        scales,
        air,
        xd,
        obs,
        scales,
        False,
        kernels.state_trig(x),
    )


@njit(cache=_CACHE, **INLINE)
def observe_pair_into(
    x,
    surfaces,
    throttle,
    target,
    target_vh,
    target_vv,
    cos_heading,
    sin_heading,
    xcg,
    T,
    xd,
    obs,
    scales,
    air,
    xd2,
    obs2,
    scales2,
    pair,
    trig,
):
    """:func:`observe_into` for the aircraft of ``scales`` into ``xd``, ``obs`` and, when
    ``pair``, also for the aircraft of ``scales2`` at the same state into ``xd2``, ``obs2``.
    The target's speed comes as its horizontal and vertical components ``target_vh`` =
    V cos(gamma), ``target_vv`` = V sin(gamma) (ft/s), constant over a run, and
    ``cos_heading``, ``sin_heading`` are the cosine and sine of the target's heading
    ``target[3]`` (the engine keeps them across steps: a straight target's never change).

    The two observations differ only where the scales enter (the state derivative, its
    wind-axis rates, the forces and the load factor), so the second costs one evaluation of
    :func:`smigc.f16.kernels.plant_dynamics`: the trigonometry, the table look-ups, the LOS,
    B_f and the lift-curve slope are computed once. Each observation equals, bit for bit,
    the one :func:`observe_into` gives alone. ``trig`` is :func:`smigc.f16.kernels.state_trig`
    of ``x`` (the engine has it already; one branch-free call site keeps the compile short).
    """
    d, d2, plant = observe_plant(x, throttle, surfaces, xcg, T, air, trig, scales, scales2, pair)
    write_derivative(xd, d)
    if pair:
        write_derivative(xd2, d2)
    ws = observe_state(x, d, d2, surfaces[0], xcg, T, trig, plant, pair)
    observe_from_plant(
        x, surfaces, target, target_vh, target_vv, cos_heading, sin_heading, xd, obs, scales, air, xd2, obs2,
        scales2, pair, trig, plant, ws,
    )  # fmt: skip


PLANT_SIZE = 10
"""Length of :func:`observe_plant`'s third result: (qbar, Mach, thrust, CX, CY, CZ) of the
first aircraft, (CX, CY, CZ) of the second, the air-relative speed."""


@njit(cache=_CACHE, **INLINE)
def observe_plant(x, throttle, surfaces, xcg, T, air, trig, scales, scales2, pair):
    """The plant evaluation of an observation: the derivative (13-tuple) of the aircraft of
    ``scales`` at ``x``, the one of ``scales2`` when ``pair`` (else the first again) and the
    :data:`PLANT_SIZE` values :func:`observe_from_plant` needs. The table look-ups are made
    once for both aircraft. A pure function of its arguments (tuples in, tuples out)."""
    terms = kernels.plant_terms_trig(x, throttle, surfaces[0], surfaces[1], surfaces[2], T, air, trig)
    d, aux = kernels.plant_derivative(x, terms, xcg, scales[0], scales[1], scales[2], scales[3])
    if pair:
        d2, aux2 = kernels.plant_derivative(x, terms, xcg, scales2[0], scales2[1], scales2[2], scales2[3])
    else:
        d2, aux2 = d, aux
    return d, d2, (aux[0], aux[1], aux[2], aux[3], aux[4], aux[5], aux2[3], aux2[4], aux2[5], terms[0][8])


STATE_SIZE = 21
"""Length of :func:`observe_state`'s result."""


@njit(cache=_CACHE, **INLINE)
def observe_state(x, d, d2, elevator, xcg, T, trig, plant, pair):
    """The part of an observation that depends on the chaser alone, after its plant
    evaluation (:func:`observe_plant`'s ``d``, ``d2`` and ``plant``): the wind-axis angles,
    rates, cosines and sines of :func:`smigc.frames.wind_axis_angles_trig` from ``d`` (12
    values), the wind-axis rates from ``d2`` when ``pair`` (else zeros, 3), the nominal
    lift-curve slope (1) and the five entries of B_f that are not zero (5), at the still-air
    dynamic pressure. A pure function, like :func:`observe_plant`."""
    qbar, vt_a = plant[0], plant[9]
    cb, sb, ca, sa, st, ct, sf, cf = trig[0], trig[1], trig[2], trig[3], trig[4], trig[5], trig[6], trig[7]
    w = wind_axis_angles_trig(x, d, ca, sa, cb, sb, cf, sf, ct, st)
    if pair:
        r2 = wind_axis_rates(x, d2, ca, sa, cb, sb, w[6], w[7], w[10], w[11])
    else:
        r2 = (0.0, 0.0, 0.0)
    vt, alpha = x[0], x[1]
    slope = derivatives.lift_curve_slope_trig(vt, alpha, x[2], x[7], elevator, T, ca, sa)
    qbar_still = qbar if vt_a == vt else qbar * ((vt / vt_a) * (vt / vt_a))
    bf = derivatives.moment_control_jacobian_values(alpha, x[2], elevator, xcg, T, qbar_still)
    return (
        w[0], w[1], w[2], w[3], w[4], w[5], w[6], w[7], w[8], w[9], w[10], w[11], r2[0], r2[1], r2[2], slope,
        bf[0], bf[1], bf[2], bf[3], bf[4],
    )  # fmt: skip


@njit(cache=_CACHE, **INLINE)
def write_derivative(xd, d):
    """The 13-tuple ``d`` into the array ``xd``."""
    xd[0], xd[1], xd[2], xd[3], xd[4], xd[5], xd[6] = d[0], d[1], d[2], d[3], d[4], d[5], d[6]
    xd[7], xd[8], xd[9], xd[10], xd[11], xd[12] = d[7], d[8], d[9], d[10], d[11], d[12]


@njit(cache=_CACHE, **INLINE)
def observe_from_plant(
    x, surfaces, target, target_vh, target_vv, cos_heading, sin_heading, xd, obs, scales, air, xd2, obs2, scales2,
    pair, trig, plant, ws,
):  # fmt: skip
    """:func:`observe_pair_into` after its plant evaluation: ``xd`` (and ``xd2`` when
    ``pair``) hold the derivatives, ``plant`` the other values of :func:`observe_plant` and
    ``ws`` those of :func:`observe_state`."""
    qbar, mach, thrust, cx, cy, cz, cx2, cy2, cz2, vt_a = plant
    cb, sb, ca, sa = trig[0], trig[1], trig[2], trig[3]
    gamma, lam, mu, gdot, ldot_cg, mudot, cg, sg, cl, sl, cm, sm = (
        ws[0], ws[1], ws[2], ws[3], ws[4], ws[5], ws[6], ws[7], ws[8], ws[9], ws[10], ws[11],
    )  # fmt: skip
    vt = x[0]
    alpha = x[1]
    beta = x[2]
    qs = qbar * kernels.S_FT2
    obs[OBS.speed_fps] = vt
    obs[OBS.alpha_rad] = alpha
    obs[OBS.beta_rad] = beta
    obs[OBS.bank_rad] = mu
    obs[OBS.gamma_rad] = gamma
    obs[OBS.heading_rad] = lam
    _scaled_part(obs, x, xd, gdot, ldot_cg, mudot, qbar, thrust, cx, cy, cz, ca, sa, cb, sb, scales[2])
    obs[OBS.p_rps] = x[6]
    obs[OBS.q_rps] = x[7]
    obs[OBS.r_rps] = x[8]
    obs[OBS.thrust_lbf] = thrust
    obs[OBS.qbar_area_lbf] = qs
    obs[OBS.lift_slope_per_rad] = ws[15]
    obs[OBS.altitude_ft] = x[11]
    obs[OBS.mach] = mach
    obs[OBS.elevator_deg] = surfaces[0]
    obs[OBS.aileron_deg] = surfaces[1]
    obs[OBS.rudder_deg] = surfaces[2]
    obs[OBS.cos_gamma] = cg
    obs[OBS.sin_gamma] = sg
    obs[OBS.cos_bank] = cm
    obs[OBS.sin_bank] = sm
    obs[OBS.cos_alpha] = ca
    obs[OBS.sin_alpha] = sa
    obs[OBS.cos_beta] = cb
    obs[OBS.sin_beta] = sb

    dn = target[0] - x[9]
    de = target[1] - x[10]
    dd = -(target[2] - x[11])
    rng = math.sqrt(dn * dn + de * de + dd * dd)
    xr, yr, zr = to_velocity_axes(cg, sg, cl, sl, dn, de, dd)
    vtn = target_vh * cos_heading - air[0]
    vte = target_vh * sin_heading - air[1]
    vtd = -target_vv - air[2]
    obs[OBS.wind_n_fps] = air[0]
    obs[OBS.wind_e_fps] = air[1]
    obs[OBS.wind_d_fps] = air[2]
    vtx, vty, vtz = to_velocity_axes(cg, sg, cl, sl, vtn, vte, vtd)
    obs[OBS.target_vn_fps] = vtn
    obs[OBS.target_ve_fps] = vte
    obs[OBS.target_vd_fps] = vtd
    obs[OBS.los_x_ft] = xr
    obs[OBS.los_y_ft] = yr
    obs[OBS.los_z_ft] = zr
    obs[OBS.range_ft] = rng
    obs[OBS.target_vx_fps] = vtx
    obs[OBS.target_vy_fps] = vty
    obs[OBS.target_vz_fps] = vtz
    obs[OBS.target_speed_along_los_fps] = (vtn * dn + vte * de + vtd * dd) / rng if rng > 0.0 else 0.0
    # atan2 of the LOS's off-axis and along-axis parts: exact near zero, where acos(x_r / R)
    # loses half the digits (its resolution there is sqrt(eps), 1.5e-8 rad)
    obs[OBS.los_error_rad] = math.atan2(math.sqrt(yr * yr + zr * zr), xr)
    obs[BF + 0], obs[BF + 1], obs[BF + 2] = ws[16], 0.0, ws[17]
    obs[BF + 3], obs[BF + 4], obs[BF + 5] = 0.0, ws[18], 0.0
    obs[BF + 6], obs[BF + 7], obs[BF + 8] = ws[19], 0.0, ws[20]
    if pair:
        for i in range(OBS_SIZE):
            obs2[i] = obs[i]
        _scaled_part(obs2, x, xd2, ws[12], ws[13], ws[14], qbar, thrust, cx2, cy2, cz2, ca, sa, cb, sb, scales2[2])


@njit(cache=_CACHE, **INLINE)
def _scaled_part(obs, x, xd, gdot, ldot_cg, mudot, qbar, thrust, cx, cy, cz, ca, sa, cb, sb, mass_scale):
    """The observation's fields that depend on the aircraft's scales (the derivative and the forces)."""
    lift, drag, side, load = derivatives.wind_axis_forces(
        qbar, thrust, cx, cy, cz, ca, sa, cb, sb, kernels.MASS_SLUG * mass_scale
    )
    obs[OBS.gamma_dot_rps] = gdot
    obs[OBS.heading_dot_cos_gamma_rps] = ldot_cg
    obs[OBS.bank_dot_rps] = mudot
    obs[OBS.alpha_dot_rps] = xd[1]
    obs[OBS.beta_dot_rps] = xd[2]
    obs[OBS.p_dot_rps2] = xd[6]
    obs[OBS.q_dot_rps2] = xd[7]
    obs[OBS.r_dot_rps2] = xd[8]
    obs[OBS.lift_lbf] = lift
    obs[OBS.drag_lbf] = drag
    obs[OBS.side_force_lbf] = side
    obs[OBS.load_factor_g] = load


@njit(cache=_CACHE)
def observe_call(x, surfaces, throttle, target, target_speed, target_gamma, xcg, T, xd, obs):
    """:func:`observe_into` of the nominal model as a separately compiled function (for Python and tests)."""
    observe_into(
        x, surfaces, throttle, target, target_speed, target_gamma, xcg, T, xd, obs, NOMINAL, np.zeros(kernels.AIR_SIZE)
    )


def observe(
    S: np.ndarray,
    throttle: float,
    target_speed_ftps: float,
    target_gamma_rad: float,
    xcg: float,
    T,
    *,
    time_s: float = 0.0,
    step_s: float = 0.01,
):
    """Python front of :func:`observe_into` on an engine state vector ``S``.

    ``S`` is the engine's engagement state (:mod:`smigc.engine`, model units). Returns
    fresh arrays ``(obs, xd)``; nothing passed in is modified.
    """
    S = np.asarray(S, dtype=np.float64)
    xd = np.empty(13)
    obs = np.empty(OBS_SIZE)
    observe_call(
        S[:13].copy(),
        S[13:16].copy(),
        float(throttle),
        S[16:20].copy(),
        target_speed_ftps,
        target_gamma_rad,
        xcg,
        T,
        xd,
        obs,
    )
    obs[OBS.time_s] = time_s
    obs[OBS.step_s] = step_s
    obs[OBS.throttle] = throttle
    obs[OBS.mass_slug] = kernels.MASS_SLUG
    return obs, xd
