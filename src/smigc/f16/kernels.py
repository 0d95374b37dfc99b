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
# Only "nsz": results must not depend on how a kernel was inlined or whether its callees came
# from numba's cache, so that a batch member reproduces the same engagement flown alone and a
# seed the same flight on every machine, bit for bit. "reassoc"/"contract" reorder or fuse
# arithmetic; "arcp" turned divisions into reciprocal products only where inlining exposed
# them (a run that compiled the kernels differed from later runs loading them, at 1e-16
# growing to 1e-10 over 130 s); "afn" bought nothing. Divisions by constants are written as
# products by the constant's reciprocal instead.
_FASTMATH = {"nsz"}


@njit(cache=_CACHE, fastmath=_FASTMATH, inline="always")
def _cell(x, x0, dx, n):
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


@njit(cache=_CACHE, fastmath=_FASTMATH, inline="always")
def _interp1(T, off, ncols, col, k, t):
    """Linear interpolation/extrapolation in column ``col`` of a row-major table."""
    return (1.0 - t) * T[off + k * ncols + col] + t * T[off + (k + 1) * ncols + col]


@njit(cache=_CACHE, fastmath=_FASTMATH, inline="always")
def _interp2(T, off, ncols, k, t, j, u):
    """Bilinear interpolation/extrapolation of a row-major table at cell (k, j)."""
    i0 = off + k * ncols + j
    i1 = i0 + ncols
    return (1.0 - t) * (1.0 - u) * T[i0] + t * (1.0 - u) * T[i1] + (1.0 - t) * u * T[i0 + 1] + t * u * T[i1 + 1]


@njit(cache=_CACHE, fastmath=_FASTMATH, inline="always")
def air_data(vt, alt):
    """Mach number and dynamic pressure (lbf/ft^2) at speed ``vt`` ft/s, altitude ``alt`` ft."""
    return air_data_density(vt, alt, density_factor(alt))


@njit(cache=_CACHE, fastmath=_FASTMATH, inline="always")
def density_factor(alt):
    """rho / rho_0 = tfac**4.14 at altitude ``alt`` ft (tfac = 1 - 0.703e-5 alt)."""
    return (1.0 - 0.703e-5 * alt) ** 4.14


@njit(cache=_CACHE, fastmath=_FASTMATH, inline="always")
def air_data_density(vt, alt, sigma):
    """:func:`air_data` given the density factor ``sigma`` = :func:`density_factor` (alt)."""
    tfac = 1.0 - 0.703e-5 * alt
    temp = 519.0 * tfac if alt < 35000.0 else 390.0
    rho = 2.377e-3 * sigma
    mach = vt / math.sqrt(1.4 * 1716.3 * temp)
    qbar = 0.5 * rho * vt * vt
    return mach, qbar


@njit(cache=_CACHE, fastmath=_FASTMATH, inline="always")
def shifted_density_factor(sigma0, alt0, alt):
    """:func:`density_factor` at ``alt`` from its value ``sigma0`` at ``alt0``: (tfac/tfac0)**4.14
    = (1 + e)**4.14 by its binomial series through e^5 (|e| <= 1e-3, a climb of ~140 ft: the
    first term left out is below 1e-18), libm's pow beyond."""
    sigma, beyond = shifted_density_series(sigma0, alt0, alt)
    if beyond:
        return density_factor(alt)
    return sigma


@njit(cache=_CACHE, fastmath=_FASTMATH, inline="always")
def shifted_density_series(sigma0, alt0, alt):
    """(:func:`shifted_density_factor` by its series, whether the series is out of its range):
    branch-free, so that the lane-block engine can evaluate it in every lane at once and
    redo the few lanes out of range with :func:`shifted_density_factor`."""
    tfac0 = 1.0 - 0.703e-5 * alt0
    e = (0.703e-5 * (alt0 - alt)) / tfac0
    p = 4.14
    c2 = p * (p - 1.0) / 2.0
    c3 = p * (p - 1.0) * (p - 2.0) / 6.0
    c4 = p * (p - 1.0) * (p - 2.0) * (p - 3.0) / 24.0
    c5 = p * (p - 1.0) * (p - 2.0) * (p - 3.0) * (p - 4.0) / 120.0
    return sigma0 * (1.0 + e * (p + e * (c2 + e * (c3 + e * (c4 + e * c5))))), abs(e) > 1e-3


@njit(cache=_CACHE, fastmath=_FASTMATH, inline="always")
def throttle_gearing(throttle):
    """Commanded power in percent from throttle 0..1 (data README section 4)."""
    if throttle <= 0.77:
        return 64.94 * throttle
    return 217.38 * throttle - 117.38


@njit(cache=_CACHE, fastmath=_FASTMATH, inline="always")
def _rtau(dp):
    if dp <= 25.0:
        return 1.0
    if dp >= 50.0:
        return 0.1
    return 1.9 - 0.036 * dp


@njit(cache=_CACHE, fastmath=_FASTMATH, inline="always")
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


@njit(cache=_CACHE, fastmath=_FASTMATH, inline="always")
def thrust_levels(alt, mach, T):
    """Idle, military and maximum thrust (lbf) at altitude ``alt`` ft and ``mach``."""
    h = alt if alt >= 0.0 else 0.01
    k, t = _cell(h, ALT0_FT, DALT_FT, N_ALT)
    j, u = _cell(mach, MACH0, DMACH, N_MACH)
    t_idle = _interp2(T, OFF_T_IDLE, N_MACH, k, t, j, u)
    t_mil = _interp2(T, OFF_T_MIL, N_MACH, k, t, j, u)
    t_max = _interp2(T, OFF_T_MAX, N_MACH, k, t, j, u)
    return t_idle, t_mil, t_max


@njit(cache=_CACHE, fastmath=_FASTMATH, inline="always")
def thrust(power, alt, mach, T):
    """Engine thrust in lbf along body +x at ``power`` percent (data README section 4)."""
    t_idle, t_mil, t_max = thrust_levels(alt, mach, T)
    if power < 50.0:
        return t_idle + (t_mil - t_idle) * power * 0.02
    return t_mil + (t_max - t_mil) * (power - 50.0) * 0.02


@njit(cache=_CACHE, fastmath=_FASTMATH, inline="always")
def aero_coefficients(vt, alpha, beta, p, q, r, el, ail, rdr, xcg, T):
    """Total body-axis force and moment coefficients (data README section 6).

    Angles in rad, rates in rad/s, surfaces in deg. Returns (CX, CY, CZ, Cl, Cm, Cn),
    damping and c.g. corrections included.
    """
    return aero_coefficients_scaled(vt, alpha, beta, p, q, r, el, ail, rdr, xcg, T, 1.0, 1.0)


@njit(cache=_CACHE, fastmath=_FASTMATH, inline="always")
def aero_coefficients_scaled(vt, alpha, beta, p, q, r, el, ail, rdr, xcg, T, aero_scale, control_scale):
    """:func:`aero_coefficients` of a perturbed aircraft (model-error studies).

    ``control_scale`` multiplies the moment control derivatives (the aileron and rudder
    terms of Cl, Cn and the elevator part CM(alpha, de) - CM(alpha, 0) of Cm);
    ``aero_scale`` then multiplies all six coefficients. 1.0 and 1.0 give the model.
    """
    looked_up = aero_tables(alpha, beta, el, ail, rdr, T)
    return aero_totals(looked_up, vt, p, q, r, xcg, aero_scale, control_scale)


@njit(cache=_CACHE, fastmath=_FASTMATH, inline="always")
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
    ka, ta = _cell(a, ALPHA0_DEG, DALPHA_DEG, N_ALPHA)
    ke, te = _cell(el, DE0_DEG, DDE_DEG, N_DE)
    absb = abs(b)
    kb, tb = _cell(absb, ABSBETA0_DEG, DABSBETA_DEG, N_ABSBETA)
    ks, ts = _cell(b, BETA0_DEG, DBETA_DEG, N_BETA)
    if b > 0.0:
        sgn = 1.0
    elif b < 0.0:
        sgn = -1.0
    else:
        sgn = 0.0
    dail = ail / 20.0
    drdr = rdr / 30.0
    return (
        _interp2(T, OFF_CX, N_DE, ka, ta, ke, te),
        -0.02 * b + 0.021 * dail + 0.086 * drdr,
        _interp1(T, OFF_CZ, 1, 0, ka, ta) * (1.0 - (b / 57.3) ** 2) - 0.19 * (el / 25.0),
        sgn * _interp2(T, OFF_CL, N_ABSBETA, ka, ta, kb, tb),
        _interp2(T, OFF_DLDA, N_BETA, ka, ta, ks, ts) * dail + _interp2(T, OFF_DLDR, N_BETA, ka, ta, ks, ts) * drdr,
        sgn * _interp2(T, OFF_CN, N_ABSBETA, ka, ta, kb, tb),
        _interp2(T, OFF_DNDA, N_BETA, ka, ta, ks, ts) * dail + _interp2(T, OFF_DNDR, N_BETA, ka, ta, ks, ts) * drdr,
        _interp2(T, OFF_CM, N_DE, ka, ta, ke, te),
        _interp1(T, OFF_CM, N_DE, 2, ka, ta),
        _interp1(T, OFF_DAMP, 9, 0, ka, ta),
        _interp1(T, OFF_DAMP, 9, 1, ka, ta),
        _interp1(T, OFF_DAMP, 9, 2, ka, ta),
        _interp1(T, OFF_DAMP, 9, 3, ka, ta),
        _interp1(T, OFF_DAMP, 9, 4, ka, ta),
        _interp1(T, OFF_DAMP, 9, 5, ka, ta),
        _interp1(T, OFF_DAMP, 9, 6, ka, ta),
        _interp1(T, OFF_DAMP, 9, 7, ka, ta),
        _interp1(T, OFF_DAMP, 9, 8, ka, ta),
    )


@njit(cache=_CACHE, fastmath=_FASTMATH, inline="always")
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


@njit(cache=_CACHE, fastmath=_FASTMATH, inline="always")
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


@njit(cache=_CACHE, fastmath=_FASTMATH, inline="always")
def xdot_scaled_trig(
    x, throttle, el, ail, rdr, xcg, T, xd, aero_scale, control_scale, mass_scale, inertia_scale, air, trig
):
    """:func:`xdot_scaled` given the state's sines and cosines ``trig`` (:func:`state_trig`,
    or :func:`stage_trig` in an RK4 stage)."""
    terms = plant_terms_trig(x, throttle, el, ail, rdr, T, air, trig)
    return plant_dynamics(x, terms, xcg, xd, aero_scale, control_scale, mass_scale, inertia_scale)


_INV_PIO2 = 6.36619772367581382433e-01
_PIO2_1 = 1.57079632673412561417e00
_PIO2_2 = 6.07710050630396597660e-11
_PIO2_2T = 2.02226624879595063154e-21
"""2/pi, and pi/2 in 33-bit parts (pi/2 = _PIO2_1 + _PIO2_2 + _PIO2_2T to 118 bits) for
:func:`sincos`'s reduction: n times a part is exact for |n| < 2^20."""
_S1, _S2, _S3 = -1.66666666666666324348e-01, 8.33333333332248946124e-03, -1.98412698298579493134e-04
_S4, _S5, _S6 = 2.75573137070700676789e-06, -2.50507602534068634195e-08, 1.58969099521155010221e-10
_C1, _C2, _C3 = 4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05
_C4, _C5, _C6 = -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11
"""The minimax polynomials of sin and cos on [-pi/4, pi/4] (fdlibm, Sun Microsystems 1993),
error below 2^-58 of the result."""


@njit(cache=_CACHE, fastmath=_FASTMATH, inline="always")
def sincos(x):
    """(sin x, cos x) in plain arithmetic: within 1 ulp (libm's are within 0.5; 3 % of the
    results differ from glibc's, by one ulp), for |x| up to 2^19 pi/2 (8e5 rad).

    Written so that a loop over lanes vectorises (no call, no branch: the quadrant is a
    select), and so that the lane-block engine computes its state's sines and cosines eight
    at a time with the bits the scalar code gives (docs/throughput.md). The reduction is Cody
    and Waite's, x = n pi/2 + y with y in two doubles (y0 + y1) from a 118-bit pi/2, then
    fdlibm's kernels on |y| <= pi/4 and the quadrant n mod 4 picks and signs them.
    """
    fn = np.floor(x * _INV_PIO2 + 0.5)
    r = x - fn * _PIO2_1
    t = r
    w2 = fn * _PIO2_2
    r = t - w2
    w = fn * _PIO2_2T - ((t - r) - w2)
    y0 = r - w
    y1 = (r - y0) - w
    z = y0 * y0
    zz = z * z
    rs = _S2 + z * (_S3 + z * _S4) + z * zz * (_S5 + z * _S6)
    v = z * y0
    ks = y0 - ((z * (0.5 * y1 - v * rs) - y1) - v * _S1)
    rc = z * (_C1 + z * (_C2 + z * _C3)) + zz * zz * (_C4 + z * (_C5 + z * _C6))
    hz = 0.5 * z
    one_hz = 1.0 - hz
    kc = one_hz + (((1.0 - one_hz) - hz) + (z * rc - y0 * y1))
    q = np.int64(fn) & 3
    s = kc if q & 1 else ks
    c = ks if q & 1 else kc
    s = -s if q & 2 else s
    c = -c if (q + 1) & 2 else c
    return s, c


_ATAN_HI = (
    4.63647609000806093515e-01,
    7.85398163397448278999e-01,
    9.82793723247329054082e-01,
    1.57079632679489655800e00,
)
_ATAN_LO = (
    2.26987774529616870924e-17,
    3.06161699786838301793e-17,
    1.39033110312309984516e-17,
    6.12323399573676603587e-17,
)
"""atan(0.5), atan(1), atan(1.5), atan(inf) = pi/2, each as a double and the rest (fdlibm)."""
_AT = (
    3.33333333333329318027e-01,
    -1.99999999998764832476e-01,
    1.42857142725034663711e-01,
    -1.11111104054623557880e-01,
    9.09088713343650656196e-02,
    -7.69187620504482999495e-02,
    6.66107313738753120669e-02,
    -5.83357013379057348645e-02,
    4.97687799461593236017e-02,
    -3.65315727442169155270e-02,
    1.62858201153657823623e-02,
)
"""fdlibm's minimax polynomial of (atan(x) - x) / x^3 on |x| <= 7/16."""
_PI_HI = 3.1415926535897931160e00
_PI_LO = 1.2246467991473531772e-16
_ATAN_VERTICAL = 2.0**60
"""|y / x| above which atan2 is pi/2 to the last bit, whatever the sign of x (as glibc's and
FreeBSD's; Sun's fdlibm of 1993 gives the double above pi/2 there when x < 0)."""


@njit(cache=_CACHE, fastmath=_FASTMATH, inline="always")
def atan2(y, x):
    """atan2(y, x) in (-pi, pi] in plain arithmetic, for finite arguments: fdlibm's atan2
    (Sun Microsystems 1993) with its branches as selects, within 1 ulp of libm's.

    Written, like :func:`sincos`, so that a loop over lanes vectorises (two divisions, no
    call, no branch) and so that the lane-block engine computes the observation's wind-axis
    angles eight at a time with the scalar code's bits. t = |y / x| is reduced to |t'| <=
    7/16 around 0, 1/2, 1, 3/2 or infinity (atan t = atan c + atan((t - c) / (1 + c t))), and
    the polynomial's result goes to the quadrant of (x, y) as fdlibm does, signed zeros
    included (atan2(+-0, -0) = +-pi, atan2(+-0, +0) = +-0). Not for infinities or NaN (the
    observation's state is finite).
    """
    ax = abs(x)
    ay = abs(y)
    t = ay / (ax if ax > 0.0 else 1.0)
    big = t >= 2.4375
    mid = t >= 1.1875
    low = t >= 0.6875
    small = t < 0.4375
    num = -1.0 if big else (t - 1.5 if mid else (t - 1.0 if low else (2.0 * t - 1.0 if not small else t)))
    den = t if big else (1.0 + 1.5 * t if mid else (t + 1.0 if low else (2.0 + t if not small else 1.0)))
    r = num / den
    hi = _ATAN_HI[3] if big else (_ATAN_HI[2] if mid else (_ATAN_HI[1] if low else _ATAN_HI[0]))
    lo = _ATAN_LO[3] if big else (_ATAN_LO[2] if mid else (_ATAN_LO[1] if low else _ATAN_LO[0]))
    hi = 0.0 if small else hi
    lo = 0.0 if small else lo
    z = r * r
    w = z * z
    s1 = z * (_AT[0] + w * (_AT[2] + w * (_AT[4] + w * (_AT[6] + w * (_AT[8] + w * _AT[10])))))
    s2 = w * (_AT[1] + w * (_AT[3] + w * (_AT[5] + w * (_AT[7] + w * _AT[9]))))
    a = hi - ((r * (s1 + s2) - lo) - r)
    a = _PI_HI - (a - _PI_LO) if math.copysign(1.0, x) < 0.0 else a
    a = _ATAN_HI[3] if (ax == 0.0 and ay != 0.0) or t > _ATAN_VERTICAL else a
    return math.copysign(a, y)


@njit(cache=_CACHE, fastmath=_FASTMATH)
def state_trig(x):
    """The state's transcendental functions the plant needs: (cos beta, sin beta, cos alpha,
    sin alpha, sin theta, cos theta, sin phi, cos phi, sin psi, cos psi, and the density factor
    rho/rho_0 at its altitude, :func:`density_factor`). The sines and cosines are
    :func:`sincos`'s (:func:`state_trig_angles`), which the lane-block engine evaluates for
    eight states at once."""
    return state_trig_angles(x[1], x[2], x[3], x[4], x[5], density_factor(x[11]))


@njit(cache=_CACHE, fastmath=_FASTMATH, inline="always")
def state_trig_angles(alpha, beta, phi, theta, psi, sigma):
    """:func:`state_trig` from the state's five angles and its density factor ``sigma``."""
    sb, cb = sincos(beta)
    sa, ca = sincos(alpha)
    sth, cth = sincos(theta)
    sph, cph = sincos(phi)
    sps, cps = sincos(psi)
    return (cb, sb, ca, sa, sth, cth, sph, cph, sps, cps, sigma)


SMALL_ANGLE_RAD = 0.125
"""Largest increment :func:`shifted_trig` takes by its series (beyond it, libm at the angle)."""
_INV_FACT11 = 1.0 / 39916800.0
_INV_FACT12 = 1.0 / 479001600.0
"""1/11! and 1/12!: the series' last terms as products (a division by a constant stays a
division without "arcp", see ``_FASTMATH``)."""


@njit(cache=_CACHE, fastmath=_FASTMATH, inline="always")
def _small_sincos(d):
    """sin d, cos d for |d| <= 1/8 from their Taylor series through d^11 and d^12: the first
    term left out is below 1e-21, far under round-off."""
    d2 = d * d
    sd = d * (
        1.0 + d2 * (-1.0 / 6.0 + d2 * (1.0 / 120.0 + d2 * (-1.0 / 5040.0 + d2 * (1.0 / 362880.0 - d2 * _INV_FACT11))))
    )
    cd = 1.0 + d2 * (
        -0.5
        + d2 * (1.0 / 24.0 + d2 * (-1.0 / 720.0 + d2 * (1.0 / 40320.0 + d2 * (-1.0 / 3628800.0 + d2 * _INV_FACT12))))
    )
    return sd, cd


@njit(cache=_CACHE, fastmath=_FASTMATH, inline="always")
def shifted_trig(s0, c0, a0, a):
    """sin a, cos a from sin a0, cos a0 by the angle-addition formulas, the increment's sine
    and cosine by series (within 2 ulp of libm); libm at ``a`` when |a - a0| > 1/8."""
    s, c, beyond = shifted_trig_series(s0, c0, a0, a)
    if beyond:
        return math.sin(a), math.cos(a)
    return s, c


@njit(cache=_CACHE, fastmath=_FASTMATH, inline="always")
def shifted_trig_series(s0, c0, a0, a):
    """(sin a, cos a by :func:`shifted_trig`'s series, whether |a - a0| is beyond its range):
    the branch-free part, for the lane-block engine (see :func:`shifted_density_series`)."""
    d = a - a0
    sd, cd = _small_sincos(d)
    return s0 * cd + c0 * sd, c0 * cd - s0 * sd, abs(d) > SMALL_ANGLE_RAD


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


@njit(cache=_CACHE, fastmath=_FASTMATH, inline="always")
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


@njit(cache=_CACHE, fastmath=_FASTMATH, inline="always")
def plant_dynamics(x, terms, xcg, xd, aero_scale, control_scale, mass_scale, inertia_scale):
    """The state derivative into ``xd`` from :func:`plant_terms_trig` for an aircraft with the
    given scales (see :func:`xdot_scaled`, which returns the same tuple)."""
    d, aux = plant_derivative(x, terms, xcg, aero_scale, control_scale, mass_scale, inertia_scale)
    xd[0], xd[1], xd[2], xd[3], xd[4], xd[5], xd[6] = d[0], d[1], d[2], d[3], d[4], d[5], d[6]
    xd[7], xd[8], xd[9], xd[10], xd[11], xd[12] = d[7], d[8], d[9], d[10], d[11], d[12]
    return aux


@njit(cache=_CACHE, fastmath=_FASTMATH, inline="always")
def plant_derivative(x, terms, xcg, aero_scale, control_scale, mass_scale, inertia_scale):
    """:func:`plant_dynamics` returning the derivative as a 13-tuple instead of writing it:
    (derivative, the 14 values :func:`xdot_scaled` returns). ``x`` may be an array or a
    tuple of the 13 states; the lane-block engine (:mod:`smigc.block`) evaluates it on
    tuples loaded from its lanes, with the same arithmetic and so the same bits."""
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


@njit(cache=_CACHE, fastmath=_FASTMATH, inline="always")
def gust_angles(x, air):
    """Fill ``air[9:12]`` with the changes of V (ft/s), alpha, beta (rad) that the linear gust
    ``air[3:6]`` (ft/s, body axes) makes at state ``x``: exact at ``x`` (u - u_g, v - v_g,
    w - w_g), then held over the step, as the gust itself is."""
    sb, cb = sincos(x[2])
    sa, ca = sincos(x[1])
    gust_angles_trig(x, air, cb, sb, ca, sa)


SMALL_TAN = 0.0625
"""Largest |tan| of a gust's angle change that :func:`_small_atan` takes by its series."""


@njit(cache=_CACHE, fastmath=_FASTMATH, inline="always")
def _small_atan(t):
    """atan t for |t| <= 1/16 from its Taylor series through t^15: the first term left out,
    t^17 / 17, is below 2e-19 |t| (under half an ulp)."""
    t2 = t * t
    return t * (
        1.0
        + t2
        * (
            -1.0 / 3.0
            + t2
            * (1.0 / 5.0 + t2 * (-1.0 / 7.0 + t2 * (1.0 / 9.0 + t2 * (-1.0 / 11.0 + t2 * (1.0 / 13.0 - t2 / 15.0)))))
        )
    )


@njit(cache=_CACHE, fastmath=_FASTMATH, inline="always")
def _angle_change(y, x):
    """atan2(y, x) for the small angle between two directions (x > 0 when it is small): the
    series for |y| <= x / 16, libm beyond."""
    if x > 0.0 and abs(y) <= SMALL_TAN * x:
        return _small_atan(y / x)
    return math.atan2(y, x)


@njit(cache=_CACHE, fastmath=_FASTMATH, inline="always")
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
    air[10] = _angle_change(wa * ca - ua * sa, ua * ca + wa * sa)
    air[11] = _angle_change(va * cb - r * sb, r * cb + va * sb)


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


@njit(cache=_CACHE, fastmath=_FASTMATH, inline="always")
def wind_axis_forces(qbar, thrust, cx, cy, cz, ca, sa, cb, sb, mass_slug):
    """Lift, drag and side force (lbf) from the body-axis coefficients, and the load factor (g).

    The load factor counts the thrust's normal component: (L + F_T sin alpha) / (m g).
    """
    qs = qbar * S_FT2
    cxw = cx * ca + cz * sa
    lift = qs * (-cz * ca + cx * sa)
    drag = -qs * (cb * cxw + sb * cy)
    side = qs * (-sb * cxw + cb * cy)
    load = (lift + thrust * sa) / (mass_slug * G_FTPS2)
    return lift, drag, side, load


@njit(cache=_CACHE, fastmath=_FASTMATH, inline="always")
def moment_control_jacobian(x, el, xcg, T, B, off):
    """Jacobian of (p, q, r)-dot (rad/s^2) w.r.t. (aileron, elevator, rudder) in deg.

    Written row-major into the flat array ``B`` from index ``off`` (rows p, q, r).

    Exact for the tabulated model: Cl and Cn are linear in aileron and rudder, Cm is
    piecewise linear in elevator, so the slope is the one of the cell the look-up uses.
    """
    moment_control_jacobian_qbar(x, el, xcg, T, B, off, air_data(x[0], x[11])[1])


@njit(cache=_CACHE, fastmath=_FASTMATH, inline="always")
def moment_control_jacobian_qbar(x, el, xcg, T, B, off, qbar):
    """:func:`moment_control_jacobian` at the dynamic pressure ``qbar`` (lbf/ft^2) the caller
    already has for this state."""
    b0, b2, b4, b6, b8 = moment_control_jacobian_values(x[1], x[2], el, xcg, T, qbar)
    B[off + 0] = b0
    B[off + 1] = 0.0
    B[off + 2] = b2
    B[off + 3] = 0.0
    B[off + 4] = b4
    B[off + 5] = 0.0
    B[off + 6] = b6
    B[off + 7] = 0.0
    B[off + 8] = b8


@njit(cache=_CACHE, fastmath=_FASTMATH, inline="always")
def moment_control_jacobian_values(alpha, beta, el, xcg, T, qbar):
    """The five entries of B_f that are not zero by structure (row-major 0, 2, 4, 6, 8:
    dpdot/daileron, dpdot/drudder, dqdot/delevator, drdot/daileron, drdot/drudder) at angles
    ``alpha``, ``beta`` (rad), elevator ``el`` (deg) and dynamic pressure ``qbar``; a pure
    function, so that the lane-block engine evaluates it for eight states at once."""
    a = alpha * RTOD
    b = beta * RTOD
    ka, ta = _cell(a, ALPHA0_DEG, DALPHA_DEG, N_ALPHA)
    ke, _ = _cell(el, DE0_DEG, DDE_DEG, N_DE)
    ks, ts = _cell(b, BETA0_DEG, DBETA_DEG, N_BETA)
    dcg = (XCG_REF - xcg) * CBAR_FT / B_FT
    dcl_da = _interp2(T, OFF_DLDA, N_BETA, ka, ta, ks, ts) / 20.0
    dcl_dr = _interp2(T, OFF_DLDR, N_BETA, ka, ta, ks, ts) / 30.0
    dcn_da = _interp2(T, OFF_DNDA, N_BETA, ka, ta, ks, ts) / 20.0 - 0.021 / 20.0 * dcg
    dcn_dr = _interp2(T, OFF_DNDR, N_BETA, ka, ta, ks, ts) / 30.0 - 0.086 / 30.0 * dcg
    i0 = OFF_CM + ka * N_DE + ke
    i1 = i0 + N_DE
    dcm_de = ((1.0 - ta) * (T[i0 + 1] - T[i0]) + ta * (T[i1 + 1] - T[i1])) / DDE_DEG
    dcm_de += -0.19 / 25.0 * (XCG_REF - xcg)
    qsb = qbar * S_FT2 * B_FT
    qsc = qbar * S_FT2 * CBAR_FT
    return (
        qsb * (C3 * dcl_da + C4 * dcn_da),
        qsb * (C3 * dcl_dr + C4 * dcn_dr),
        C7 * qsc * dcm_de,
        qsb * (C4 * dcl_da + C9 * dcn_da),
        qsb * (C4 * dcl_dr + C9 * dcn_dr),
    )


@njit(cache=_CACHE, fastmath=_FASTMATH, inline="always")
def lift_coefficient(vt, alpha, beta, q, el, T):
    """Lift coefficient C_L = -CZ cos(alpha) + CX sin(alpha) (method.md), q-damping included.

    Looks up only the CX, CZ and their damping tables (the same values as
    :func:`aero_coefficients` gives for CX and CZ).
    """
    sa, ca = sincos(alpha)
    return lift_coefficient_trig(vt, alpha, beta, q, el, T, ca, sa)


@njit(cache=_CACHE, fastmath=_FASTMATH, inline="always")
def lift_coefficient_trig(vt, alpha, beta, q, el, T, ca, sa):
    """:func:`lift_coefficient` given ``ca``, ``sa`` = cos(alpha), sin(alpha)."""
    a = alpha * RTOD
    b = beta * RTOD
    ka, ta = _cell(a, ALPHA0_DEG, DALPHA_DEG, N_ALPHA)
    ke, te = _cell(el, DE0_DEG, DDE_DEG, N_DE)
    cq = CBAR_FT * q * (0.5 / vt)
    cxt = _interp2(T, OFF_CX, N_DE, ka, ta, ke, te) + cq * _interp1(T, OFF_DAMP, 9, 0, ka, ta)
    czt = (
        _interp1(T, OFF_CZ, 1, 0, ka, ta) * (1.0 - (b / 57.3) ** 2)
        - 0.19 * (el / 25.0)
        + cq * _interp1(T, OFF_DAMP, 9, 3, ka, ta)
    )
    return -czt * ca + cxt * sa


SLOPE_STEP_RAD = 0.01 / RTOD
"""The half-width of :func:`lift_curve_slope`'s central difference (0.01 deg)."""
_COS_STEP = math.cos(SLOPE_STEP_RAD)
_SIN_STEP = math.sin(SLOPE_STEP_RAD)


@njit(cache=_CACHE, fastmath=_FASTMATH, inline="always")
def lift_curve_slope(vt, alpha, beta, q, el, T):
    """dC_L/dalpha per rad by a central difference (0.01 deg steps) on the tables."""
    sa, ca = sincos(alpha)
    return lift_curve_slope_trig(vt, alpha, beta, q, el, T, ca, sa)


@njit(cache=_CACHE, fastmath=_FASTMATH, inline="always")
def lift_curve_slope_trig(vt, alpha, beta, q, el, T, ca, sa):
    """:func:`lift_curve_slope` given ``ca``, ``sa`` = cos(alpha), sin(alpha): the cosines and
    sines at alpha +- h by the angle-addition formulas (no further trigonometry)."""
    h = SLOPE_STEP_RAD
    c, s = _COS_STEP, _SIN_STEP
    up = lift_coefficient_trig(vt, alpha + h, beta, q, el, T, ca * c - sa * s, sa * c + ca * s)
    down = lift_coefficient_trig(vt, alpha - h, beta, q, el, T, ca * c + sa * s, sa * c - ca * s)
    return (up - down) / (2.0 * h)
