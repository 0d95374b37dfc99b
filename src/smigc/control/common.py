"""Shared compiled pieces of the guidance and control laws (method.md, model units).

:func:`engagement_context` evaluates the plant once per controller step and fills a flat
context vector ``ctx`` (indices ``I_*``) with everything the laws need: wind-axis angles
and their exact rates, body rates and accelerations, the LOS in velocity axes, forces and
air data. Lengths in ft, speeds in ft/s, forces in lbf, angles in rad.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from smigc.f16 import kernels
from smigc.frames import to_velocity_axes, wind_axis_angles_trig

(
    I_V,
    I_ALPHA,
    I_BETA,
    I_MU,
    I_GAMMA,
    I_LAM,
    I_GDOT,
    I_LDOTCG,
    I_MUDOT,
    I_ADOT,
    I_BDOT,
    I_P,
    I_Q,
    I_R,
    I_PDOT,
    I_QDOT,
    I_RDOT,
    I_XR,
    I_YR,
    I_ZR,
    I_RANGE,
    I_VTX,
    I_VTY,
    I_VTZ,
    I_LIFT,
    I_DRAG,
    I_SIDE,
    I_THRUST,
    I_QS,
    I_CLA,
    I_ALT,
    I_MACH,
    I_VT_ALONG_LOS,
    I_EL,
    I_AIL,
    I_RUD,
    I_LOS_ERR,
    I_LOAD,
    I_CG,
    I_SG,
    I_CMU,
    I_SMU,
    I_CA,
    I_SA,
    I_CB,
    I_SB,
    I_TVN,
    I_TVE,
    I_TVD,
) = range(49)
CTX_SIZE = 49

SINGULAR_TOL = 1e-9

_CACHE = True


@njit(cache=_CACHE, inline="always")
def engagement_context(x, surfaces, throttle, target, target_speed, target_gamma, xcg, T, xd, ctx, Bf):
    """Fill ``ctx`` and the control Jacobian ``Bf`` for the current chaser and target.

    Parameters
    ----------
    x : (13,) chaser model state. surfaces : (3,) elevator, aileron, rudder positions, deg.
    throttle : last throttle command (affects only the power-lag derivative).
    target : (4,) target north ft, east ft, altitude ft, heading rad.
    target_speed : ft/s. target_gamma : target flight-path angle, rad.
    xd : (13,) scratch, receives the chaser's state derivative.
    Bf : (3, 3) receives d(p, q, r)-dot / d(aileron, elevator, rudder), rad/s^2 per deg.
    """
    qbar, mach, thrust, cx, cy, cz, ca, sa, cb, sb, cf, sf, ct, st = kernels.xdot_with_trig(
        x, throttle, surfaces[0], surfaces[1], surfaces[2], xcg, T, xd, 1.0, 1.0, 1.0, 1.0
    )
    gamma, lam, mu, gdot, ldot_cg, mudot, cg, sg, cl, sl, cm, sm = wind_axis_angles_trig(
        x, xd, ca, sa, cb, sb, cf, sf, ct, st
    )
    vt = x[0]
    alpha = x[1]
    beta = x[2]
    qs = qbar * kernels.S_FT2
    cxw = cx * ca + cz * sa
    lift = qs * (-cz * ca + cx * sa)
    ctx[I_V] = vt
    ctx[I_ALPHA] = alpha
    ctx[I_BETA] = beta
    ctx[I_MU] = mu
    ctx[I_GAMMA] = gamma
    ctx[I_LAM] = lam
    ctx[I_GDOT] = gdot
    ctx[I_LDOTCG] = ldot_cg
    ctx[I_MUDOT] = mudot
    ctx[I_ADOT] = xd[1]
    ctx[I_BDOT] = xd[2]
    ctx[I_P] = x[6]
    ctx[I_Q] = x[7]
    ctx[I_R] = x[8]
    ctx[I_PDOT] = xd[6]
    ctx[I_QDOT] = xd[7]
    ctx[I_RDOT] = xd[8]
    ctx[I_LIFT] = lift
    ctx[I_DRAG] = -qs * (cb * cxw + sb * cy)
    ctx[I_SIDE] = qs * (-sb * cxw + cb * cy)
    ctx[I_THRUST] = thrust
    ctx[I_QS] = qs
    ctx[I_CLA] = kernels.lift_curve_slope(vt, alpha, beta, x[7], surfaces[0], T)
    ctx[I_ALT] = x[11]
    ctx[I_MACH] = mach
    ctx[I_EL] = surfaces[0]
    ctx[I_AIL] = surfaces[1]
    ctx[I_RUD] = surfaces[2]
    ctx[I_LOAD] = (lift + thrust * sa) / (kernels.MASS_SLUG * kernels.G_FTPS2)
    ctx[I_CG] = cg
    ctx[I_SG] = sg
    ctx[I_CMU] = cm
    ctx[I_SMU] = sm
    ctx[I_CA] = ca
    ctx[I_SA] = sa
    ctx[I_CB] = cb
    ctx[I_SB] = sb

    dn = target[0] - x[9]
    de = target[1] - x[10]
    dd = -(target[2] - x[11])
    rng = math.sqrt(dn * dn + de * de + dd * dd)
    xr, yr, zr = to_velocity_axes(cg, sg, cl, sl, dn, de, dd)
    ctg = math.cos(target_gamma)
    vtn = target_speed * ctg * math.cos(target[3])
    vte = target_speed * ctg * math.sin(target[3])
    vtd = -target_speed * math.sin(target_gamma)
    vtx, vty, vtz = to_velocity_axes(cg, sg, cl, sl, vtn, vte, vtd)
    ctx[I_TVN] = vtn
    ctx[I_TVE] = vte
    ctx[I_TVD] = vtd
    ctx[I_XR] = xr
    ctx[I_YR] = yr
    ctx[I_ZR] = zr
    ctx[I_RANGE] = rng
    ctx[I_VTX] = vtx
    ctx[I_VTY] = vty
    ctx[I_VTZ] = vtz
    ctx[I_VT_ALONG_LOS] = (vtn * dn + vte * de + vtd * dd) / rng if rng > 0.0 else 0.0
    c = xr / rng if rng > 0.0 else 1.0
    ctx[I_LOS_ERR] = math.acos(min(1.0, max(-1.0, c)))
    kernels.moment_control_jacobian(x, surfaces[0], xcg, T, Bf)


@njit(cache=_CACHE, inline="always")
def stability_to_rates(alpha, beta, Bs):
    """B_s of eq. (19): (alpha, beta, mu)-dot = B_s (p, q, r) + d_s."""
    stability_to_rates_trig(math.cos(alpha), math.sin(alpha), math.cos(beta), math.sin(beta), Bs)


@njit(cache=_CACHE, inline="always")
def stability_to_rates_trig(ca, sa, cb, sb, Bs):
    """:func:`stability_to_rates` from the cosines and sines of alpha and beta."""
    tb = sb / cb
    Bs[0, 0] = -ca * tb
    Bs[0, 1] = 1.0
    Bs[0, 2] = -sa * tb
    Bs[1, 0] = sa
    Bs[1, 1] = 0.0
    Bs[1, 2] = -ca
    Bs[2, 0] = ca / cb
    Bs[2, 1] = 0.0
    Bs[2, 2] = sa / cb


@njit(cache=_CACHE, inline="always")
def solve3(M, rhs, out):
    """Solve the 3x3 system M out = rhs by Cramer's rule; False when M is singular.

    Singular means |det M| below ``SINGULAR_TOL`` times the product of its row norms
    (Hadamard's bound), a scale-free test that is 1 for orthogonal rows.
    """
    a, b, c = M[0, 0], M[0, 1], M[0, 2]
    d, e, f = M[1, 0], M[1, 1], M[1, 2]
    g, h, i = M[2, 0], M[2, 1], M[2, 2]
    A = e * i - f * h
    B = -(d * i - f * g)
    C = d * h - e * g
    det = a * A + b * B + c * C
    n0 = math.sqrt(a * a + b * b + c * c)
    n1 = math.sqrt(d * d + e * e + f * f)
    n2 = math.sqrt(g * g + h * h + i * i)
    scale = n0 * n1 * n2
    if not (abs(det) > SINGULAR_TOL * scale) or not math.isfinite(det):
        return False
    D = -(b * i - c * h)
    E = a * i - c * g
    F = -(a * h - b * g)
    G = b * f - c * e
    H = -(a * f - c * d)
    K = a * e - b * d
    r0, r1, r2 = rhs[0], rhs[1], rhs[2]
    out[0] = (A * r0 + D * r1 + G * r2) / det
    out[1] = (B * r0 + E * r1 + H * r2) / det
    out[2] = (C * r0 + F * r1 + K * r2) / det
    return True


@njit(cache=_CACHE, inline="always")
def matmul3(A, B, out):
    """out = A @ B for 3x3 arrays (no temporaries)."""
    for i in range(3):
        for j in range(3):
            out[i, j] = A[i, 0] * B[0, j] + A[i, 1] * B[1, j] + A[i, 2] * B[2, j]


@njit(cache=_CACHE, inline="always")
def wrap_angle(a):
    """Angle wrapped to (-pi, pi]."""
    return math.atan2(math.sin(a), math.cos(a))


@njit(cache=_CACHE)
def engagement_context_call(x, surfaces, throttle, target, target_speed, target_gamma, xcg, T, xd, ctx, Bf):
    """:func:`engagement_context` as a separately compiled function (for cold paths)."""
    engagement_context(x, surfaces, throttle, target, target_speed, target_gamma, xcg, T, xd, ctx, Bf)


def observe(S: np.ndarray, throttle: float, target_speed_ftps: float, target_gamma_rad: float, xcg: float, T):
    """Python front of :func:`engagement_context` on an engine state vector ``S``.

    ``S`` is the engine's engagement state (:mod:`smigc.engine`, model units). Returns
    fresh arrays ``(ctx, Bf, xd)``; nothing passed in is modified.
    """
    S = np.asarray(S, dtype=np.float64)
    xd = np.empty(13)
    ctx = np.empty(CTX_SIZE)
    Bf = np.empty((3, 3))
    engagement_context(
        S[:13].copy(),
        S[13:16].copy(),
        float(throttle),
        S[16:20].copy(),
        target_speed_ftps,
        target_gamma_rad,
        xcg,
        T,
        xd,
        ctx,
        Bf,
    )
    return ctx, Bf, xd
