"""Compiled kernels of the Stevens & Lewis F-16 model (data README sections 3-8).

Everything here is a numba ``njit`` function on plain floats and arrays, in the model's
own units: ft, slug, lbf, s; state angles and rates in rad and rad/s, surface deflections
in deg, engine power in percent. ``T`` is always the packed table vector from
:func:`smigc.f16.tables.packed_tables`. No validation happens here; the Python fronts
(:mod:`smigc.f16.model`) check their inputs, and the simulator checks every step.

State ``x`` (13): VT ft/s, alpha rad, beta rad, phi, theta, psi rad, p, q, r rad/s,
north ft, east ft, altitude ft, power %. Control ``u`` (4): throttle 0..1, elevator deg,
aileron deg, rudder deg.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from smigc.f16.numerics import FASTMATH, INLINE, SMALL_ANGLE_RAD, angle_change, shifted_trig, sincos  # noqa: F401
from smigc.f16.tables import (
    ABSBETA0_DEG,
    ALPHA0_DEG,
    ALT0_FT,
    BETA0_DEG,
    DABSBETA_DEG,
    DALPHA_DEG,
    DALT_FT,
    DBETA_DEG,
    DDE_DEG,
    DE0_DEG,
    DMACH,
    MACH0,
    N_ABSBETA,
    N_ALPHA,
    N_ALT,
    N_BETA,
    N_DE,
    N_MACH,
    OFF_CL,
    OFF_CM,
    OFF_CN,
    OFF_CX,
    OFF_CZ,
    OFF_DAMP,
    OFF_DLDA,
    OFF_DLDR,
    OFF_DNDA,
    OFF_DNDR,
    OFF_T_IDLE,
    OFF_T_MAX,
    OFF_T_MIL,
)

RTOD = 57.29578
S_FT2 = 300.0
B_FT = 30.0
CBAR_FT = 11.32
RM_PER_SLUG = 1.57e-3
MASS_SLUG = 1.0 / RM_PER_SLUG
XCG_REF = 0.35
HE = 160.0
G_FTPS2 = 32.17
C1, C2, C3 = -0.770, 0.02755, 1.055e-4
C4, C5, C6 = 1.642e-6, 0.9604, 1.759e-2
C7, C8, C9 = 1.792e-5, -0.7336, 1.587e-5

N_STATES = 13
N_CONTROLS = 4

_CACHE = True
_FASTMATH = FASTMATH  # the one recipe (smigc.f16.numerics)


@njit(cache=_CACHE, fastmath=_FASTMATH, **INLINE)
def table_cell(x, x0, dx, n):
    """Cell index (clamped to the edge cells) and unclamped fraction (data README 5).

    Written so that NaN or inf inputs select cell 0 instead of an out-of-range index.
    """
    s = (x - x0) / dx
    if s >= n - 2:
        k = n - 2
    elif s >= 0.0:
        k = int(s)
    else:
        k = 0
    return k, s - k


@njit(cache=_CACHE, fastmath=_FASTMATH, **INLINE)
def interp1(T, off, ncols, col, k, t):
    """Linear interpolation/extrapolation in column ``col`` of a row-major table."""
    return (1.0 - t) * T[off + k * ncols + col] + t * T[off + (k + 1) * ncols + col]


@njit(cache=_CACHE, fastmath=_FASTMATH, **INLINE)
def interp2(T, off, ncols, k, t, j, u):
    """Bilinear interpolation/extrapolation of a row-major table at cell (k, j)."""
    i0 = off + k * ncols + j
    i1 = i0 + ncols
    return (1.0 - t) * (1.0 - u) * T[i0] + t * (1.0 - u) * T[i1] + (1.0 - t) * u * T[i0 + 1] + t * u * T[i1 + 1]


@njit(cache=_CACHE, fastmath=_FASTMATH, **INLINE)
def air_data(vt, alt):
    """Mach number and dynamic pressure (lbf/ft^2) at speed ``vt`` ft/s, altitude ``alt`` ft."""
    return air_data_density(vt, alt, density_factor(alt))


@njit(cache=_CACHE, fastmath=_FASTMATH, **INLINE)
def density_factor(alt):
    """rho / rho_0 = tfac**4.14 at altitude ``alt`` ft (tfac = 1 - 0.703e-5 alt)."""
    return (1.0 - 0.703e-5 * alt) ** 4.14


@njit(cache=_CACHE, fastmath=_FASTMATH, **INLINE)
def air_data_density(vt, alt, sigma):
    """:func:`air_data` given the density factor ``sigma`` = :func:`density_factor` (alt)."""
    tfac = 1.0 - 0.703e-5 * alt
    temp = 519.0 * tfac if alt < 35000.0 else 390.0
    rho = 2.377e-3 * sigma
    mach = vt / math.sqrt(1.4 * 1716.3 * temp)
    qbar = 0.5 * rho * vt * vt
    return mach, qbar


@njit(cache=_CACHE, fastmath=_FASTMATH, **INLINE)
def shifted_density_factor(sigma0, alt0, alt):
    """:func:`density_factor` at ``alt`` from its value ``sigma0`` at ``alt0``: (tfac/tfac0)**4.14
    = (1 + e)**4.14 by its binomial series through e^5 (|e| <= 1e-3, a climb of ~140 ft: the
    first term left out is below 1e-18), libm's pow beyond."""
    sigma, beyond = shifted_density_series(sigma0, alt0, alt)
    if beyond:
        return density_factor(alt)
    return sigma


@njit(cache=_CACHE, fastmath=_FASTMATH, **INLINE)
def shifted_density_series(sigma0, alt0, alt):
    """(:func:`shifted_density_factor` by its series, whether the series is out of its range):
    branch-free."""
    tfac0 = 1.0 - 0.703e-5 * alt0
    e = (0.703e-5 * (alt0 - alt)) / tfac0
    p = 4.14
    c2 = p * (p - 1.0) / 2.0
    c3 = p * (p - 1.0) * (p - 2.0) / 6.0
    c4 = p * (p - 1.0) * (p - 2.0) * (p - 3.0) / 24.0
    c5 = p * (p - 1.0) * (p - 2.0) * (p - 3.0) * (p - 4.0) / 120.0
    return sigma0 * (1.0 + e * (p + e * (c2 + e * (c3 + e * (c4 + e * c5))))), abs(e) > 1e-3


@njit(cache=_CACHE, fastmath=_FASTMATH, **INLINE)
def throttle_gearing(throttle):
    """Commanded power in percent from throttle 0..1 (data README section 4)."""
    if throttle <= 0.77:
        return 64.94 * throttle
    return 217.38 * throttle - 117.38


@njit(cache=_CACHE, fastmath=_FASTMATH, **INLINE)
def _rtau(dp):
    if dp <= 25.0:
        return 1.0
    if dp >= 50.0:
        return 0.1
    return 1.9 - 0.036 * dp


@njit(cache=_CACHE, fastmath=_FASTMATH, **INLINE)
def power_dot(power, power_cmd):
    """Engine power-lag derivative, %/s, from actual and commanded power in percent."""
    if power_cmd >= 50.0:
        if power >= 50.0:
            target, rate = power_cmd, 5.0
        else:
            target = 60.0
            rate = _rtau(target - power)
    else:
        if power >= 50.0:
            target, rate = 40.0, 5.0
        else:
            target = power_cmd
            rate = _rtau(target - power)
    return rate * (target - power)


@njit(cache=_CACHE, fastmath=_FASTMATH, **INLINE)
def thrust_levels(alt, mach, T):
    """Idle, military and maximum thrust (lbf) at altitude ``alt`` ft and ``mach``."""
    h = alt if alt >= 0.0 else 0.01
    k, t = table_cell(h, ALT0_FT, DALT_FT, N_ALT)
    j, u = table_cell(mach, MACH0, DMACH, N_MACH)
    t_idle = interp2(T, OFF_T_IDLE, N_MACH, k, t, j, u)
    t_mil = interp2(T, OFF_T_MIL, N_MACH, k, t, j, u)
    t_max = interp2(T, OFF_T_MAX, N_MACH, k, t, j, u)
    return t_idle, t_mil, t_max


@njit(cache=_CACHE, fastmath=_FASTMATH, **INLINE)
def thrust(power, alt, mach, T):
    """Engine thrust in lbf along body +x at ``power`` percent (data README section 4)."""
    t_idle, t_mil, t_max = thrust_levels(alt, mach, T)
    if power < 50.0:
        return t_idle + (t_mil - t_idle) * power * 0.02
    return t_mil + (t_max - t_mil) * (power - 50.0) * 0.02


@njit(cache=_CACHE, fastmath=_FASTMATH, **INLINE)
def aero_coefficients(vt, alpha, beta, p, q, r, el, ail, rdr, xcg, T):
    """Total body-axis force and moment coefficients (data README section 6).

    Angles in rad, rates in rad/s, surfaces in deg. Returns (CX, CY, CZ, Cl, Cm, Cn),
    damping and c.g. corrections included.
    """
    return aero_coefficients_scaled(vt, alpha, beta, p, q, r, el, ail, rdr, xcg, T, 1.0, 1.0)


@njit(cache=_CACHE, fastmath=_FASTMATH, **INLINE)
def aero_coefficients_scaled(vt, alpha, beta, p, q, r, el, ail, rdr, xcg, T, aero_scale, control_scale):
    """:func:`aero_coefficients` of a perturbed aircraft (model-error studies).

    ``control_scale`` multiplies the moment control derivatives (the aileron and rudder
    terms of Cl, Cn and the elevator part CM(alpha, de) - CM(alpha, 0) of Cm);
    ``aero_scale`` then multiplies all six coefficients. 1.0 and 1.0 give the model.
    """
    looked_up = aero_tables(alpha, beta, el, ail, rdr, T)
    return aero_totals(looked_up, vt, p, q, r, xcg, aero_scale, control_scale)


@njit(cache=_CACHE, fastmath=_FASTMATH, **INLINE)
def aero_tables(alpha, beta, el, ail, rdr, T):
    """Every table look-up of the coefficients (data README section 6), before any scaling.

    Returns (cx0, cy0, cz0, cl_basic, cl_control, cn_basic, cn_control, cm0, cm_de0, then the
    nine damping derivatives CXq, CYr, CYp, CZq, Clr, Clp, Cmq, Cnr, Cnp): what
    :func:`aero_totals` combines with the rates and the scales. Split off so that two
    aircraft that differ only in their scales (the flown one and the law's nominal model)
    share one look-up.
    """
    a = alpha * RTOD
    b = beta * RTOD
    ka, ta = table_cell(a, ALPHA0_DEG, DALPHA_DEG, N_ALPHA)
    ke, te = table_cell(el, DE0_DEG, DDE_DEG, N_DE)
    absb = abs(b)
    kb, tb = table_cell(absb, ABSBETA0_DEG, DABSBETA_DEG, N_ABSBETA)
    ks, ts = table_cell(b, BETA0_DEG, DBETA_DEG, N_BETA)
    if b > 0.0:
        sgn = 1.0
    elif b < 0.0:
        sgn = -1.0
    else:
        sgn = 0.0
    dail = ail / 20.0
    drdr = rdr / 30.0
    return (
        interp2(T, OFF_CX, N_DE, ka, ta, ke, te),
        -0.02 * b + 0.021 * dail + 0.086 * drdr,
        interp1(T, OFF_CZ, 1, 0, ka, ta) * (1.0 - (b / 57.3) ** 2) - 0.19 * (el / 25.0),
        sgn * interp2(T, OFF_CL, N_ABSBETA, ka, ta, kb, tb),
        interp2(T, OFF_DLDA, N_BETA, ka, ta, ks, ts) * dail + interp2(T, OFF_DLDR, N_BETA, ka, ta, ks, ts) * drdr,
        sgn * interp2(T, OFF_CN, N_ABSBETA, ka, ta, kb, tb),
        interp2(T, OFF_DNDA, N_BETA, ka, ta, ks, ts) * dail + interp2(T, OFF_DNDR, N_BETA, ka, ta, ks, ts) * drdr,
        interp2(T, OFF_CM, N_DE, ka, ta, ke, te),
        interp1(T, OFF_CM, N_DE, 2, ka, ta),
        interp1(T, OFF_DAMP, 9, 0, ka, ta),
        interp1(T, OFF_DAMP, 9, 1, ka, ta),
        interp1(T, OFF_DAMP, 9, 2, ka, ta),
        interp1(T, OFF_DAMP, 9, 3, ka, ta),
        interp1(T, OFF_DAMP, 9, 4, ka, ta),
        interp1(T, OFF_DAMP, 9, 5, ka, ta),
        interp1(T, OFF_DAMP, 9, 6, ka, ta),
        interp1(T, OFF_DAMP, 9, 7, ka, ta),
        interp1(T, OFF_DAMP, 9, 8, ka, ta),
    )


@njit(cache=_CACHE, fastmath=_FASTMATH, **INLINE)
def aero_totals(looked_up, vt, p, q, r, xcg, aero_scale, control_scale):
    """The six total coefficients (CX, CY, CZ, Cl, Cm, Cn) from :func:`aero_tables`' values:
    the control terms times ``control_scale``, the damping and c.g. terms, all times
    ``aero_scale`` (see :func:`aero_coefficients_scaled`)."""
    cx0, cy0, cz0, cl_b, cl_c, cn_b, cn_c, cm0, cm_de0, cxq, cyr, cyp, czq, clr, clp, cmq, cnr, cnp = looked_up
    cl0 = cl_b + control_scale * cl_c
    cn0 = cn_b + control_scale * cn_c
    if control_scale != 1.0:
        cm0 = cm_de0 + control_scale * (cm0 - cm_de0)

    cq = CBAR_FT * q * (0.5 / vt)
    b2v = B_FT * (0.5 / vt)
    cxt = cx0 + cq * cxq
    cyt = cy0 + b2v * (cyr * r + cyp * p)
    czt = cz0 + cq * czq
    clt = cl0 + b2v * (clr * r + clp * p)
    cmt = cm0 + cq * cmq + czt * (XCG_REF - xcg)
    cnt = cn0 + b2v * (cnr * r + cnp * p) - cyt * (XCG_REF - xcg) * CBAR_FT / B_FT
    if aero_scale != 1.0:
        return (
            aero_scale * cxt,
            aero_scale * cyt,
            aero_scale * czt,
            aero_scale * clt,
            aero_scale * cmt,
            aero_scale * cnt,
        )
    return cxt, cyt, czt, clt, cmt, cnt


@njit(cache=_CACHE, fastmath=_FASTMATH, **INLINE)
def xdot_scaled(x, throttle, el, ail, rdr, xcg, T, xd, aero_scale, control_scale, mass_scale, inertia_scale, air=None):
    """The state derivative into ``xd`` (13): the one implementation of the model.

    The scales give an aircraft that differs from the model (model-error studies): the
    coefficients are scaled as in :func:`aero_coefficients_scaled`, mass and all inertias
    are the model's times ``mass_scale`` and ``inertia_scale``; all four 1.0 is the model.
    Returns (qbar, mach, thrust, CX, CY, CZ, cos alpha, sin alpha, cos beta, sin beta,
    cos phi, sin phi, cos theta, sin theta), so that callers which need the air data, the
    force coefficients or the same angles do not evaluate them again.

    ``air`` (optional, :data:`AIR_SIZE`) is the disturbance held over the step: the block's
    output (:mod:`smigc.air.kernels`; the angular gusts ``air[6:9]``, rad/s) and, from
    :func:`gust_angles`, the changes ``air[9:12]`` of V (ft/s), alpha and beta (rad) that
    the linear gust ``air[3:6]`` (ft/s, body axes, the air mass's velocity) makes at the
    step's start. They enter the aerodynamics only: the coefficients and the dynamic
    pressure are taken at the air-relative V, alpha, beta and the damping terms at
    p - p_g, q - q_g, r - r_g, while the states, the kinematics and the gyroscopic terms
    stay relative to the steady air mass (docs/air.md). The steady wind ``air[0:3]`` is
    not added here: the engine adds it to the position rates.

    It is :func:`plant_terms_trig` at :func:`state_trig` (everything the scales do not
    change) followed by :func:`plant_dynamics`.
    """
    terms = plant_terms_trig(x, throttle, el, ail, rdr, T, air, state_trig(x))
    return plant_dynamics(x, terms, xcg, xd, aero_scale, control_scale, mass_scale, inertia_scale)


@njit(cache=_CACHE, fastmath=_FASTMATH, **INLINE)
def xdot_scaled_trig(
    x, throttle, el, ail, rdr, xcg, T, xd, aero_scale, control_scale, mass_scale, inertia_scale, air, trig
):
    """:func:`xdot_scaled` given the state's sines and cosines ``trig`` (:func:`state_trig`,
    or :func:`stage_trig` in an RK4 stage)."""
    terms = plant_terms_trig(x, throttle, el, ail, rdr, T, air, trig)
    return plant_dynamics(x, terms, xcg, xd, aero_scale, control_scale, mass_scale, inertia_scale)


@njit(cache=_CACHE, fastmath=_FASTMATH)
def state_trig(x):
    """The state's transcendental functions the plant needs: (cos beta, sin beta, cos alpha,
    sin alpha, sin theta, cos theta, sin phi, cos phi, sin psi, cos psi, and the density factor
    rho/rho_0 at its altitude, :func:`density_factor`). The sines and cosines are
    libm's (:func:`sincos`, :func:`state_trig_angles`)."""
    return state_trig_angles(x[1], x[2], x[3], x[4], x[5], density_factor(x[11]))


@njit(cache=_CACHE, fastmath=_FASTMATH, **INLINE)
def state_trig_angles(alpha, beta, phi, theta, psi, sigma):
    """:func:`state_trig` from the state's five angles and its density factor ``sigma``."""
    sb, cb = sincos(beta)
    sa, ca = sincos(alpha)
    sth, cth = sincos(theta)
    sph, cph = sincos(phi)
    sps, cps = sincos(psi)
    return (cb, sb, ca, sa, sth, cth, sph, cph, sps, cps, sigma)


@njit(cache=_CACHE, fastmath=_FASTMATH)
def stage_trig(x0, trig0, x):
    """:func:`state_trig` at ``x`` from its values ``trig0`` at a nearby state ``x0`` (an RK4
    stage from the step's start): five angle additions instead of five sine-cosine pairs, and
    the density factor by a short series instead of a ``pow``."""
    cb0, sb0, ca0, sa0, sth0, cth0, sph0, cph0, spsi0, cpsi0, sigma0 = trig0
    sb, cb = shifted_trig(sb0, cb0, x0[2], x[2])
    sa, ca = shifted_trig(sa0, ca0, x0[1], x[1])
    sth, cth = shifted_trig(sth0, cth0, x0[4], x[4])
    sph, cph = shifted_trig(sph0, cph0, x0[3], x[3])
    spsi, cpsi = shifted_trig(spsi0, cpsi0, x0[5], x[5])
    return (cb, sb, ca, sa, sth, cth, sph, cph, spsi, cpsi, shifted_density_factor(sigma0, x0[11], x[11]))


@njit(cache=_CACHE, fastmath=_FASTMATH, **INLINE)
def plant_terms_trig(x, throttle, el, ail, rdr, T, air, trig):
    """The part of :func:`xdot_scaled` that no model-error scale changes: the air data, the
    engine and every table look-up (:func:`aero_tables`), given the state's sines, cosines
    and density factor ``trig`` (:func:`state_trig`, or :func:`stage_trig` in an RK4 stage).

    Returns a flat tuple for :func:`plant_dynamics`; evaluating it once and the dynamics
    twice gives the derivatives of the flown and of the nominal aircraft at one state for
    little more than the price of one.
    """
    vt = x[0]
    alpha = x[1]
    beta = x[2]
    p = x[6]
    q = x[7]
    r = x[8]
    alt = x[11]
    power = x[12]

    cbta, sbta, calp, salp, sth, cth, sph, cph, spsi, cpsi, sigma = trig

    vt_a, alpha_a, beta_a, p_a, q_a, r_a = vt, alpha, beta, p, q, r
    if air is not None:
        if air[9] != 0.0 or air[10] != 0.0 or air[11] != 0.0:
            vt_a = vt + air[9]
            alpha_a = alpha + air[10]
            beta_a = beta + air[11]
        p_a = p - air[6]
        q_a = q - air[7]
        r_a = r - air[8]
    mach, qbar = air_data_density(vt_a, alt, sigma)
    power_cmd = throttle_gearing(throttle)
    pdot = power_dot(power, power_cmd)
    t = thrust(power, alt, mach, T)
    looked_up = aero_tables(alpha_a, beta_a, el, ail, rdr, T)
    return (
        (cbta, sbta, calp, salp, qbar, mach, pdot, t, vt_a, p_a, q_a, r_a),
        looked_up,
        (sth, cth, sph, cph, spsi, cpsi),
    )


@njit(cache=_CACHE, fastmath=_FASTMATH, **INLINE)
def plant_dynamics(x, terms, xcg, xd, aero_scale, control_scale, mass_scale, inertia_scale):
    """The state derivative into ``xd`` from :func:`plant_terms_trig` for an aircraft with the
    given scales (see :func:`xdot_scaled`, which returns the same tuple)."""
    d, aux = plant_derivative(x, terms, xcg, aero_scale, control_scale, mass_scale, inertia_scale)
    xd[0], xd[1], xd[2], xd[3], xd[4], xd[5], xd[6] = d[0], d[1], d[2], d[3], d[4], d[5], d[6]
    xd[7], xd[8], xd[9], xd[10], xd[11], xd[12] = d[7], d[8], d[9], d[10], d[11], d[12]
    return aux


@njit(cache=_CACHE, fastmath=_FASTMATH, **INLINE)
def plant_derivative(x, terms, xcg, aero_scale, control_scale, mass_scale, inertia_scale):
    """:func:`plant_dynamics` returning the derivative as a 13-tuple instead of writing it:
    (derivative, the 14 values :func:`xdot_scaled` returns). ``x`` may be an array or a
    tuple of the 13 states."""
    (cbta, sbta, calp, salp, qbar, mach, pdot, t, vt_a, p_a, q_a, r_a), looked_up, angles = terms
    sth, cth, sph, cph, spsi, cpsi = angles
    vt = x[0]
    p = x[6]
    q = x[7]
    r = x[8]
    uu = vt * calp * cbta
    vv = vt * sbta
    ww = vt * salp * cbta
    cxt, cyt, czt, clt, cmt, cnt = aero_totals(looked_up, vt_a, p_a, q_a, r_a, xcg, aero_scale, control_scale)
    rm = RM_PER_SLUG / mass_scale
    ri = 1.0 / inertia_scale
    qs = qbar * S_FT2
    gcth = G_FTPS2 * cth

    udot = r * vv - q * ww - G_FTPS2 * sth + rm * (qs * cxt + t)
    vdot = p * ww - r * uu + gcth * sph + rm * qs * cyt
    wdot = q * uu - p * vv + gcth * cph + rm * qs * czt
    dum = uu * uu + ww * ww
    vtdot = (uu * udot + vv * vdot + ww * wdot) / vt
    alphadot = (uu * wdot - ww * udot) / dum
    betadot = (vt * vdot - vv * vtdot) * cbta / dum

    qsph = q * sph
    rcph = r * cph
    phidot = p + (sth / cth) * (qsph + rcph)
    thetadot = q * cph - r * sph
    psidot = (qsph + rcph) / cth

    roll = qs * B_FT * clt
    pitch = qs * CBAR_FT * cmt
    yaw = qs * B_FT * cnt
    c3, c4, c7, c9 = C3 * ri, C4 * ri, C7 * ri, C9 * ri
    pdot_ = (C2 * p + C1 * r + c4 * HE) * q + c3 * roll + c4 * yaw
    qdot = (C5 * p - c7 * HE) * r + C6 * (r * r - p * p) + c7 * pitch
    rdot = (C8 * p - C2 * r + c9 * HE) * q + c4 * roll + c9 * yaw

    t1 = sph * cpsi
    t2 = cph * sth
    t3 = sph * spsi
    s1 = cth * cpsi
    s2 = cth * spsi
    s3 = t1 * sth - cph * spsi
    s4 = t3 * sth + cph * cpsi
    s5 = sph * cth
    s6 = t2 * cpsi + t3
    s7 = t2 * spsi - t1
    s8 = cph * cth
    north_dot = uu * s1 + vv * s3 + ww * s6
    east_dot = uu * s2 + vv * s4 + ww * s7
    alt_dot = uu * sth - vv * s5 - ww * s8
    return (
        (vtdot, alphadot, betadot, phidot, thetadot, psidot, pdot_, qdot, rdot, north_dot, east_dot, alt_dot, pdot),
        (qbar, mach, t, cxt, cyt, czt, calp, salp, cbta, sbta, cph, sph, cth, sth),
    )


AIR_SIZE = 12
"""Length of the disturbance vector the plant takes: the air block's 9 outputs, then the
gust's changes of V, alpha and beta."""


@njit(cache=_CACHE, fastmath=_FASTMATH, **INLINE)
def gust_angles(x, air):
    """Fill ``air[9:12]`` with the changes of V (ft/s), alpha, beta (rad) that the linear gust
    ``air[3:6]`` (ft/s, body axes) makes at state ``x``: exact at ``x`` (u - u_g, v - v_g,
    w - w_g), then held over the step, as the gust itself is."""
    sb, cb = sincos(x[2])
    sa, ca = sincos(x[1])
    gust_angles_trig(x, air, cb, sb, ca, sa)


@njit(cache=_CACHE, fastmath=_FASTMATH, **INLINE)
def gust_angles_trig(x, air, cb, sb, ca, sa):
    """:func:`gust_angles` given cos beta, sin beta, cos alpha, sin alpha of ``x`` (the engine
    has them from :func:`state_trig`).

    The changes come straight from the air-relative velocity (u_a, v_a, w_a) rotated into the
    inertial velocity's own axes, not as differences of two large angles: with r = |(u_a, w_a)|,
    d_alpha = atan2(w_a cos a - u_a sin a, u_a cos a + w_a sin a) (the angle of (u_a, w_a) less
    alpha), d_beta = atan2(v_a cos b - r sin b, r cos b + v_a sin b) (beta_a = atan2(v_a, r)
    less beta), and dV = (V_a^2 - V^2) / (V_a + V) = (|g|^2 - 2 V e.g) / (V_a + V) with e the
    velocity's unit vector. The gust's angles are small, so their arctangents are short series.
    """
    gu, gv, gw = air[3], air[4], air[5]
    if gu == 0.0 and gv == 0.0 and gw == 0.0:
        air[9] = 0.0
        air[10] = 0.0
        air[11] = 0.0
        return
    vt = x[0]
    eu = ca * cb
    ew = sa * cb
    ua = vt * eu - gu
    va = vt * sb - gv
    wa = vt * ew - gw
    r2 = ua * ua + wa * wa
    r = math.sqrt(r2)
    vt_a = math.sqrt(r2 + va * va)
    air[9] = (gu * gu + gv * gv + gw * gw - 2.0 * vt * (eu * gu + sb * gv + ew * gw)) / (vt_a + vt)
    air[10] = angle_change(wa * ca - ua * sa, ua * ca + wa * sa)
    air[11] = angle_change(va * cb - r * sb, r * cb + va * sb)


@njit(cache=_CACHE, fastmath=_FASTMATH)
def xdot(x, u, xcg, T, xd):
    """State derivative of one state ``x`` (13) under control ``u`` (4), written to ``xd``.

    Returns (qbar, mach, thrust, CX, CY, CZ) for callers that need the air data or forces.
    """
    r = xdot_scaled(x, u[0], u[1], u[2], u[3], xcg, T, xd, 1.0, 1.0, 1.0, 1.0)
    return r[0], r[1], r[2], r[3], r[4], r[5]


@njit(cache=_CACHE, parallel=True)
def check_inputs(X, U):
    """First problem in a batch of states and controls, as (code, row); code 0 means none.

    Codes: 1 non-finite state, 2 non-finite control, 3 airspeed <= 0, 4 pitch at +-90 deg.
    One parallel pass (the Python front calls it before every batch evaluation).
    """
    n = X.shape[0]
    codes = np.zeros(n, dtype=np.int8)
    for i in prange(n):
        c = 0
        for j in range(X.shape[1]):
            if not math.isfinite(X[i, j]):
                c = 1
        if c == 0:
            for j in range(U.shape[1]):
                if not math.isfinite(U[i, j]):
                    c = 2
        if c == 0 and X[i, 0] <= 0.0:
            c = 3
        if c == 0 and abs(math.cos(X[i, 4])) < 1e-9:
            c = 4
        codes[i] = c
    for i in range(n):
        if codes[i] != 0:
            return int(codes[i]), i
    return 0, -1


@njit(cache=_CACHE, fastmath=_FASTMATH, parallel=True)
def xdot_batch(X, U, xcg, T, XD):
    """Row-wise :func:`xdot` over ``X`` (N, 13) and ``U`` (N, 4) into ``XD`` (N, 13)."""
    for i in prange(X.shape[0]):
        xdot(X[i], U[i], xcg, T, XD[i])
