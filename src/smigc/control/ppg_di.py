"""PPG/DI baseline: pure pursuit guidance feeding a time-scale-separated dynamic inversion.

Guidance (method.md): gamma_dot_c = N (V/R) s1, lambda_dot_c cos(gamma) = N (V/R) s2. The
outer inversion of eqs (9)-(10) turns them into a bank command mu_c and a normal force,
hence alpha_c (Newton on the tables); beta_c = 0. The slow loop inverts eq. (19) for body
rate commands, the fast loop eq. (22) for the surfaces. Seven gains: N, K_s (3), K_f (3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from smigc.control.common import (
    I_ADOT,
    I_AIL,
    I_ALPHA,
    I_BDOT,
    I_BETA,
    I_CA,
    I_CB,
    I_CG,
    I_EL,
    I_MU,
    I_MUDOT,
    I_P,
    I_PDOT,
    I_Q,
    I_QDOT,
    I_QS,
    I_R,
    I_RANGE,
    I_RDOT,
    I_RUD,
    I_SA,
    I_SB,
    I_THRUST,
    I_V,
    I_YR,
    I_ZR,
    solve3,
    stability_to_rates_trig,
    wrap_angle,
)
from smigc.control.output import ControlOutput
from smigc.f16 import kernels

_CACHE = True


@dataclass(frozen=True)
class PPGDI:
    """PPG/DI parameters.

    navigation_constant: N of the pure pursuit law (dimensionless).
    slow_gains_rps: K_s for (alpha, beta, mu) errors, rad/s.
    fast_gains_rps: K_f for (p, q, r) errors, rad/s.
    alpha_cmd_limits_deg: limits of the commanded angle of attack.
    """

    navigation_constant: float = 2.0
    slow_gains_rps: tuple[float, float, float] = (2.0, 2.0, 2.0)
    fast_gains_rps: tuple[float, float, float] = (10.0, 10.0, 10.0)
    alpha_cmd_limits_deg: tuple[float, float] = (-5.0, 25.0)

    name = "ppg-di"
    tuning_parameters = 7

    def __post_init__(self):
        if not math.isfinite(self.navigation_constant) or self.navigation_constant <= 0.0:
            raise ValueError(f"controller.ppg_di.navigation_constant must be > 0, got {self.navigation_constant}")
        for field in ("slow_gains_rps", "fast_gains_rps"):
            gains = getattr(self, field)
            if len(gains) != 3 or not all(math.isfinite(g) and g > 0.0 for g in gains):
                raise ValueError(f"controller.ppg_di.{field} must be three gains > 0, got {list(gains)}")
        lo, hi = self.alpha_cmd_limits_deg
        if not lo < hi:
            raise ValueError(f"controller.ppg_di.alpha_cmd_limits_deg must be [low, high], got {[lo, hi]}")

    def pack(self) -> tuple[float, ...]:
        """Kernel parameters: N, K_s (3), K_f (3), alpha_c limits (rad)."""
        lo, hi = self.alpha_cmd_limits_deg
        return (
            self.navigation_constant,
            *self.slow_gains_rps,
            *self.fast_gains_rps,
            math.radians(lo),
            math.radians(hi),
        )

    def init(self) -> PPGDIState:
        """PPG/DI keeps no state between steps (an empty record, for a uniform interface)."""
        return PPGDIState()

    def step(self, ctx: np.ndarray, Bf: np.ndarray, state: PPGDIState, T) -> tuple[ControlOutput, PPGDIState]:
        """One step on an observation ``(ctx, Bf)`` from :func:`smigc.control.common.observe`.

        ``T`` is the packed table vector (the alpha command is found on the tables).
        ``diagnostics`` holds (alpha_c, beta_c, mu_c) in rad. Raises ``ValueError`` on a
        singular inversion.
        """
        cmd = np.empty(3)
        guide = np.empty(3)
        ok = ppg_di_step(
            np.array(ctx, dtype=np.float64),
            np.array(Bf, dtype=np.float64),
            *self.pack(),
            T,
            cmd,
            guide,
            np.empty((6, 3, 3)),
        )
        if not ok:
            raise ValueError("PPG/DI: singular inversion (B_s or B_f)")
        out = ControlOutput(float(cmd[0]), float(cmd[1]), float(cmd[2]), tuple(float(v) for v in guide))
        return out, state


@dataclass(frozen=True)
class PPGDIState:
    """PPG/DI is memoryless: pure pursuit and the two inversions use only the current state."""


@njit(cache=_CACHE)
def alpha_for_normal_force(ctx, fn_req, alpha_lo, alpha_hi, vt, beta, q, el, T):
    """alpha solving qbar S C_L(alpha) + F_T sin(alpha) = fn_req (Newton), within limits."""
    qs = ctx[I_QS]
    ft = ctx[I_THRUST]
    a = min(max(ctx[I_ALPHA], alpha_lo), alpha_hi)
    for _ in range(8):
        f = qs * kernels.lift_coefficient(vt, a, beta, q, el, T) + ft * math.sin(a) - fn_req
        df = qs * kernels.lift_curve_slope(vt, a, beta, q, el, T) + ft * math.cos(a)
        if not df > 1e-9:
            break
        step = f / df
        a_new = min(max(a - step, alpha_lo), alpha_hi)
        if abs(a_new - a) < 1e-10:
            a = a_new
            break
        a = a_new
    return a


@njit(cache=_CACHE, inline="always")
def ppg_di_step(ctx, Bf, nav, ks0, ks1, ks2, kf0, kf1, kf2, alpha_lo, alpha_hi, T, cmd, guide, scratch):
    """One PPG/DI step (model units); surfaces (aileron, elevator, rudder) deg into ``cmd``.

    ``scratch`` is (6, 3, 3) work space. ``guide`` receives (alpha_c, beta_c, mu_c) in rad.
    Returns False on a singular inversion.
    """
    R = ctx[I_RANGE]
    V = ctx[I_V]
    g = kernels.G_FTPS2
    cg = ctx[I_CG]
    s1 = -ctx[I_ZR] / R
    s2 = ctx[I_YR] / R
    gdot_c = nav * (V / R) * s1
    ldot_cg_c = nav * (V / R) * s2
    vert = V * gdot_c + g * cg
    horiz = V * ldot_cg_c
    mu_c = math.atan2(horiz, vert)
    fn_req = kernels.MASS_SLUG * math.hypot(vert, horiz)
    alpha, beta = ctx[I_ALPHA], ctx[I_BETA]
    alpha_c = alpha_for_normal_force(ctx, fn_req, alpha_lo, alpha_hi, V, beta, ctx[I_Q], ctx[I_EL], T)
    guide[0] = alpha_c
    guide[1] = 0.0
    guide[2] = mu_c

    Bs = scratch[1]
    stability_to_rates_trig(ctx[I_CA], ctx[I_SA], ctx[I_CB], ctx[I_SB], Bs)
    p, q, r = ctx[I_P], ctx[I_Q], ctx[I_R]
    rhs = scratch[5, 0]
    # d_s = actual (alpha, beta, mu)-dot - B_s omega (eq. 19)
    rhs[0] = ks0 * (alpha_c - alpha) - (ctx[I_ADOT] - (Bs[0, 0] * p + Bs[0, 1] * q + Bs[0, 2] * r))
    rhs[1] = ks1 * (0.0 - beta) - (ctx[I_BDOT] - (Bs[1, 0] * p + Bs[1, 1] * q + Bs[1, 2] * r))
    rhs[2] = ks2 * wrap_angle(mu_c - ctx[I_MU]) - (ctx[I_MUDOT] - (Bs[2, 0] * p + Bs[2, 1] * q + Bs[2, 2] * r))
    omega_c = scratch[5, 1]
    if not solve3(Bs, rhs, omega_c):
        return False
    da, de, dr = ctx[I_AIL], ctx[I_EL], ctx[I_RUD]
    rhs[0] = kf0 * (omega_c[0] - p) - (ctx[I_PDOT] - (Bf[0, 0] * da + Bf[0, 1] * de + Bf[0, 2] * dr))
    rhs[1] = kf1 * (omega_c[1] - q) - (ctx[I_QDOT] - (Bf[1, 0] * da + Bf[1, 1] * de + Bf[1, 2] * dr))
    rhs[2] = kf2 * (omega_c[2] - r) - (ctx[I_RDOT] - (Bf[2, 0] * da + Bf[2, 1] * de + Bf[2, 2] * dr))
    return solve3(Bf, rhs, cmd)
