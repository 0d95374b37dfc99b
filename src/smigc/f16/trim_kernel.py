"""Compiled Newton solver for wings-level trim (the fast path of :mod:`smigc.f16.trim`).

In wings-level flight beta = aileron = rudder = 0 satisfy the three lateral equations
exactly (data README section 9), which leaves (throttle, elevator, alpha) against
(VT-dot, alpha-dot, q-dot). This solves those in a few microseconds so that a Monte Carlo
campaign can trim every dispersed chaser; :func:`smigc.f16.trim.trim` still checks all
six residuals before accepting the result.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from smigc.f16 import control_derivatives as derivatives
from smigc.f16 import kernels

_CACHE = True


@njit(cache=_CACHE)
def _level_state(z, vt, alt, gamma, x):
    x[:] = 0.0
    x[0] = vt
    x[1] = z[2]
    x[4] = z[2] + gamma
    x[11] = alt
    x[12] = kernels.throttle_gearing(z[0])


@njit(cache=_CACHE)
def _residual(z, vt, alt, gamma, xcg, T, x, xd, r):
    _level_state(z, vt, alt, gamma, x)
    u = np.empty(4)
    u[0] = z[0]
    u[1] = z[1]
    u[2] = 0.0
    u[3] = 0.0
    kernels.xdot(x, u, xcg, T, xd)
    r[0] = xd[0]
    r[1] = 100.0 * xd[1]
    r[2] = 100.0 * xd[7]


@njit(cache=_CACHE)
def trim_level_newton(vt, alt, gamma, xcg, T, alpha0, z):
    """Solve level (or climbing, ``gamma`` rad) trim; returns True on convergence.

    ``z`` receives (throttle, elevator deg, alpha rad); ``alpha0`` is the start value.
    Convergence: every scaled residual below 1e-12 within 40 Newton steps.
    """
    x = np.empty(13)
    xd = np.empty(13)
    r = np.empty(3)
    r2 = np.empty(3)
    J = np.empty((3, 3))
    zt = np.empty(3)
    for start in range(4):
        z[0] = (0.3, 0.7, 0.1, 0.95)[start]
        z[1] = -2.0
        z[2] = alpha0
        for _ in range(40):
            _residual(z, vt, alt, gamma, xcg, T, x, xd, r)
            norm = max(abs(r[0]), abs(r[1]), abs(r[2]))
            if not math.isfinite(norm):
                break
            if norm < 1e-12:
                return True
            steps = (1e-7, 1e-6, 1e-8)
            for j in range(3):
                for i in range(3):
                    zt[i] = z[i]
                zt[j] += steps[j]
                _residual(zt, vt, alt, gamma, xcg, T, x, xd, r2)
                for i in range(3):
                    J[i, j] = (r2[i] - r[i]) / steps[j]
            dz = np.linalg.solve(J, r)
            if not np.all(np.isfinite(dz)):
                break
            for i in range(3):
                z[i] -= dz[i]
            if abs(z[2]) > 1.0 or abs(z[1]) > 60.0 or abs(z[0]) > 3.0:
                break
    return False


@njit(cache=_CACHE)
def alpha_for_weight(vt, alt, load_factor, T):
    """Smallest alpha (rad, scanned in 0.5 deg steps from -5 to 45 deg) whose lift carries
    ``load_factor`` times the weight at zero elevator; NaN when none does."""
    _, qbar = kernels.air_data(vt, alt)
    weight = kernels.MASS_SLUG * kernels.G_FTPS2 * load_factor
    for i in range(100):
        alpha = (-5.0 + 0.5 * i) / kernels.RTOD
        if qbar * kernels.S_FT2 * derivatives.lift_coefficient(vt, alpha, 0.0, 0.0, 0.0, T) >= weight:
            return alpha
    return math.nan
