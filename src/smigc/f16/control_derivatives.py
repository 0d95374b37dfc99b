"""The F-16's lift and control derivatives that the laws invert: wind-axis forces, the moment
control Jacobian (the paper's B_f) and the lift coefficient with its slope in alpha.

Model units (ft, slug, lbf, rad; surfaces in deg), as :mod:`smigc.f16.kernels`.
"""

from __future__ import annotations

import math

from numba import njit

from smigc.f16.kernels import (
    B_FT,
    C3,
    C4,
    C7,
    C9,
    CBAR_FT,
    G_FTPS2,
    RTOD,
    S_FT2,
    XCG_REF,
    air_data,
    interp1,
    interp2,
    table_cell,
)
from smigc.f16.numerics import FASTMATH, INLINE, sincos
from smigc.f16.tables import (
    ALPHA0_DEG,
    BETA0_DEG,
    DALPHA_DEG,
    DBETA_DEG,
    DDE_DEG,
    DE0_DEG,
    N_ALPHA,
    N_BETA,
    N_DE,
    OFF_CM,
    OFF_CX,
    OFF_CZ,
    OFF_DAMP,
    OFF_DLDA,
    OFF_DLDR,
    OFF_DNDA,
    OFF_DNDR,
)

_CACHE = True
_FASTMATH = FASTMATH


@njit(cache=_CACHE, fastmath=_FASTMATH, **INLINE)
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


@njit(cache=_CACHE, fastmath=_FASTMATH, **INLINE)
def moment_control_jacobian(x, el, xcg, T, B, off):
    """Jacobian of (p, q, r)-dot (rad/s^2) w.r.t. (aileron, elevator, rudder) in deg.

    Written row-major into the flat array ``B`` from index ``off`` (rows p, q, r).

    Exact for the tabulated model: Cl and Cn are linear in aileron and rudder, Cm is
    piecewise linear in elevator, so the slope is the one of the cell the look-up uses.
    """
    moment_control_jacobian_qbar(x, el, xcg, T, B, off, air_data(x[0], x[11])[1])


@njit(cache=_CACHE, fastmath=_FASTMATH, **INLINE)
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


@njit(cache=_CACHE, fastmath=_FASTMATH, **INLINE)
def moment_control_jacobian_values(alpha, beta, el, xcg, T, qbar):
    """The five entries of B_f that are not zero by structure (row-major 0, 2, 4, 6, 8:
    dpdot/daileron, dpdot/drudder, dqdot/delevator, drdot/daileron, drdot/drudder) at angles
    ``alpha``, ``beta`` (rad), elevator ``el`` (deg) and dynamic pressure ``qbar``; a pure
    function."""
    a = alpha * RTOD
    b = beta * RTOD
    ka, ta = table_cell(a, ALPHA0_DEG, DALPHA_DEG, N_ALPHA)
    ke, _ = table_cell(el, DE0_DEG, DDE_DEG, N_DE)
    ks, ts = table_cell(b, BETA0_DEG, DBETA_DEG, N_BETA)
    dcg = (XCG_REF - xcg) * CBAR_FT / B_FT
    dcl_da = interp2(T, OFF_DLDA, N_BETA, ka, ta, ks, ts) / 20.0
    dcl_dr = interp2(T, OFF_DLDR, N_BETA, ka, ta, ks, ts) / 30.0
    dcn_da = interp2(T, OFF_DNDA, N_BETA, ka, ta, ks, ts) / 20.0 - 0.021 / 20.0 * dcg
    dcn_dr = interp2(T, OFF_DNDR, N_BETA, ka, ta, ks, ts) / 30.0 - 0.086 / 30.0 * dcg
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


@njit(cache=_CACHE, fastmath=_FASTMATH, **INLINE)
def lift_coefficient(vt, alpha, beta, q, el, T):
    """Lift coefficient C_L = -CZ cos(alpha) + CX sin(alpha) (method.md), q-damping included.

    Looks up only the CX, CZ and their damping tables (the same values as
    :func:`aero_coefficients` gives for CX and CZ).
    """
    sa, ca = sincos(alpha)
    return lift_coefficient_trig(vt, alpha, beta, q, el, T, ca, sa)


@njit(cache=_CACHE, fastmath=_FASTMATH, **INLINE)
def lift_coefficient_trig(vt, alpha, beta, q, el, T, ca, sa):
    """:func:`lift_coefficient` given ``ca``, ``sa`` = cos(alpha), sin(alpha)."""
    a = alpha * RTOD
    b = beta * RTOD
    ka, ta = table_cell(a, ALPHA0_DEG, DALPHA_DEG, N_ALPHA)
    ke, te = table_cell(el, DE0_DEG, DDE_DEG, N_DE)
    cq = CBAR_FT * q * (0.5 / vt)
    cxt = interp2(T, OFF_CX, N_DE, ka, ta, ke, te) + cq * interp1(T, OFF_DAMP, 9, 0, ka, ta)
    czt = (
        interp1(T, OFF_CZ, 1, 0, ka, ta) * (1.0 - (b / 57.3) ** 2)
        - 0.19 * (el / 25.0)
        + cq * interp1(T, OFF_DAMP, 9, 3, ka, ta)
    )
    return -czt * ca + cxt * sa


SLOPE_STEP_RAD = 0.01 / RTOD
"""The half-width of :func:`lift_curve_slope`'s central difference (0.01 deg)."""
_COS_STEP = math.cos(SLOPE_STEP_RAD)
_SIN_STEP = math.sin(SLOPE_STEP_RAD)


@njit(cache=_CACHE, fastmath=_FASTMATH, **INLINE)
def lift_curve_slope(vt, alpha, beta, q, el, T):
    """dC_L/dalpha per rad by a central difference (0.01 deg steps) on the tables."""
    sa, ca = sincos(alpha)
    return lift_curve_slope_trig(vt, alpha, beta, q, el, T, ca, sa)


@njit(cache=_CACHE, fastmath=_FASTMATH, **INLINE)
def lift_curve_slope_trig(vt, alpha, beta, q, el, T, ca, sa):
    """:func:`lift_curve_slope` given ``ca``, ``sa`` = cos(alpha), sin(alpha): the cosines and
    sines at alpha +- h by the angle-addition formulas (no further trigonometry)."""
    h = SLOPE_STEP_RAD
    c, s = _COS_STEP, _SIN_STEP
    up = lift_coefficient_trig(vt, alpha + h, beta, q, el, T, ca * c - sa * s, sa * c + ca * s)
    down = lift_coefficient_trig(vt, alpha - h, beta, q, el, T, ca * c + sa * s, sa * c - ca * s)
    return (up - down) / (2.0 * h)
