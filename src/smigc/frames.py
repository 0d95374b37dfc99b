"""Compiled frame kernels: body, wind and velocity axes; LOS geometry (method.md, Frames).

Angles in rad, rates in rad/s; lengths and speeds in whatever unit the caller uses
consistently (the simulator uses ft and ft/s). NED inertial frame, flat Earth.
"""

from __future__ import annotations

import math

from numba import njit

from smigc.f16 import kernels
from smigc.f16.numerics import INLINE

_CACHE = True


@njit(cache=_CACHE, **INLINE)
def wind_axis_angles(x, xd):
    """See :func:`wind_axis_angles_trig`; this evaluates the attitude sines and cosines itself,
    with the function the observation takes them from (``kernels.sincos``), so that both give
    the same bits."""
    sa, ca = kernels.sincos(x[1])
    sb, cb = kernels.sincos(x[2])
    sf, cf = kernels.sincos(x[3])
    st, ct = kernels.sincos(x[4])
    return wind_axis_angles_trig(x, xd, ca, sa, cb, sb, cf, sf, ct, st)


@njit(cache=_CACHE, **INLINE)
def wind_axis_angles_trig(x, xd, ca, sa, cb, sb, cf, sf, ct, st):
    """Flight-path angle, heading, wind bank and their rates from a state and its derivative.

    Parameters
    ----------
    x, xd
        Model state (13) and its time derivative (the model's alpha-dot and beta-dot are
        used for the exact wind-axis rates).

    Returns
    -------
    tuple
        (gamma, lam, mu, gamma_dot, lam_dot_cos_gamma, mu_dot), rad and rad/s, then
        (cos gamma, sin gamma, cos lam, sin lam, cos mu, sin mu) so that callers need
        not evaluate them again.
    ca, sa, cb, sb, cf, sf, ct, st
        Cosines and sines of alpha, beta, phi and theta (the model has them already).

    The three angles are libm's ``atan2`` (0.5 to 0.7.0 took them from a plain-arithmetic
    atan2 written for the lane engine; docs/throughput.md section 3).
    """
    v_n = xd[9]
    v_e = xd[10]
    v_up = xd[11]
    v_h = math.sqrt(v_n * v_n + v_e * v_e)
    v = math.sqrt(v_h * v_h + v_up * v_up)
    sg = v_up / v
    cg = v_h / v
    gamma = math.atan2(v_up, v_h)
    lam = math.atan2(v_e, v_n)
    if v_h > 0.0:
        cl = v_n / v_h
        sl = v_e / v_h
    else:
        cl = 1.0
        sl = 0.0

    # mu needs only the third column of C_bn (body from NED), which psi does not enter;
    # C_wb rows: [ca*cb, sb, sa*cb], [-ca*sb, cb, -sa*sb], [-sa, 0, ca].
    b13 = -st
    b23 = sf * ct
    b33 = cf * ct
    w23 = -ca * sb * b13 + cb * b23 - sa * sb * b33
    w33 = -sa * b13 + ca * b33
    mu = math.atan2(w23, w33)
    hyp = math.sqrt(w23 * w23 + w33 * w33)
    cm = w33 / hyp
    sm = w23 / hyp

    gamma_dot, lam_dot_cg, mu_dot = wind_axis_rates(x, xd, ca, sa, cb, sb, cg, sg, cm, sm)
    return gamma, lam, mu, gamma_dot, lam_dot_cg, mu_dot, cg, sg, cl, sl, cm, sm


@njit(cache=_CACHE, **INLINE)
def wind_axis_rates(x, xd, ca, sa, cb, sb, cg, sg, cm, sm):
    """(gamma_dot, lam_dot_cos_gamma, mu_dot) of :func:`wind_axis_angles_trig` from the body
    rates, the model's alpha-dot and beta-dot in ``xd``, and the cosines and sines of alpha,
    beta, gamma and mu (the angles themselves do not depend on ``xd``'s rates)."""
    p = x[6]
    q = x[7]
    r = x[8]
    alpha_dot = xd[1]
    beta_dot = xd[2]
    p_w = ca * cb * p + sb * q + sa * cb * r - alpha_dot * sb
    q_w = -ca * sb * p + cb * q - sa * sb * r - alpha_dot * cb
    r_w = -sa * p + ca * r + beta_dot
    gamma_dot = q_w * cm - r_w * sm
    lam_dot_cg = q_w * sm + r_w * cm
    mu_dot = p_w + sg / cg * lam_dot_cg
    return gamma_dot, lam_dot_cg, mu_dot


@njit(cache=_CACHE, **INLINE)
def to_velocity_axes(cg, sg, cl, sl, vn, ve, vd):
    """Rotate an NED vector into velocity axes C_vn = R2(gamma) R3(lambda) (no bank).

    Takes cos and sin of the flight-path angle gamma and heading lambda.
    """
    x = cg * cl * vn + cg * sl * ve - sg * vd
    y = -sl * vn + cl * ve
    z = sg * cl * vn + sg * sl * ve + cg * vd
    return x, y, z
