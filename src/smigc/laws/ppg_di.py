"""PPG/DI baseline: pure pursuit guidance feeding a time-scale-separated dynamic inversion.

Guidance (method.md): gamma_dot_c = N (V/R) s1, lambda_dot_c cos(gamma) = N (V/R) s2. The
outer inversion of eqs (9)-(10) turns them into a bank command mu_c and a normal force,
hence alpha_c (Newton on the tables); beta_c = 0. The slow loop inverts eq. (19) for body
rate commands, the fast loop eq. (22) for the surfaces. Seven gains: N, K_s (3), K_f (3).
"""

from __future__ import annotations

import math

import numpy as np
from numba import carray, njit
from pydantic import Field, model_validator

from smigc import status as st
from smigc.f16 import control_derivatives as derivatives
from smigc.f16 import kernels
from smigc.laws.helpers import control_jacobian, solve3, stability_to_rates_trig, stack_buffer, wrap_angle
from smigc.laws.interface import Law, LawParams
from smigc.laws.observation import OBS

_CACHE = True
DEG_PER_RAD = 180.0 / math.pi


class PPGDIParams(LawParams):
    """PPG/DI parameters: navigation constant, slow and fast loop gains, alpha command limits."""

    navigation_constant: float = Field(2.0, gt=0.0, description="N of the pure pursuit law")
    slow_gains_rps: tuple[float, float, float] = Field(
        (2.0, 2.0, 2.0), description="K_s for the (alpha, beta, mu) errors, rad/s"
    )
    fast_gains_rps: tuple[float, float, float] = Field(
        (10.0, 10.0, 10.0), description="K_f for the (p, q, r) errors, rad/s"
    )
    alpha_cmd_limits_deg: tuple[float, float] = Field((-5.0, 25.0), description="limits of the alpha command")

    @model_validator(mode="after")
    def _positive_gains(self):
        for field in ("slow_gains_rps", "fast_gains_rps"):
            gains = getattr(self, field)
            if not all(g > 0.0 for g in gains):
                raise ValueError(f"{field} must be three gains > 0, got {list(gains)}")
        lo, hi = self.alpha_cmd_limits_deg
        if not lo < hi:
            raise ValueError(f"alpha_cmd_limits_deg must be [low, high], got {[lo, hi]}")
        return self


NEWTON_DONE_RAD = 1e-7
"""Newton's last step size below which alpha_c is taken as found: the error after a step of
size s is about |f''/2f'| s^2, so 1e-7 rad leaves ~1e-13 rad (C_L is smooth within a cell), one
evaluation fewer than iterating until the step itself is round-off."""


@njit(cache=_CACHE)
def alpha_for_normal_force(obs, fn_req, alpha_lo, alpha_hi, T):
    """alpha solving qbar S C_L(alpha) + F_T sin(alpha) = fn_req (Newton on the tables), within limits.

    Newton starts from the observed alpha (clipped to the limits). There, unless clipped, the
    observation already holds cos, sin and the lift-curve slope at that alpha (the same
    functions of the same arguments, ``kernels.sincos`` for the state's trigonometry, so the
    same bits): the first iterate costs one C_L."""
    qs = obs[OBS.qbar_area_lbf]
    ft = obs[OBS.thrust_lbf]
    vt, beta, q, el = obs[OBS.speed_fps], obs[OBS.beta_rad], obs[OBS.q_rps], obs[OBS.elevator_deg]
    a = min(max(obs[OBS.alpha_rad], alpha_lo), alpha_hi)
    for i in range(8):
        if i == 0 and a == obs[OBS.alpha_rad]:
            ca, sa = obs[OBS.cos_alpha], obs[OBS.sin_alpha]
            slope = obs[OBS.lift_slope_per_rad]
        else:
            sa, ca = kernels.sincos(a)
            slope = derivatives.lift_curve_slope_trig(vt, a, beta, q, el, T, ca, sa)
        f = qs * derivatives.lift_coefficient_trig(vt, a, beta, q, el, T, ca, sa) + ft * sa - fn_req
        df = qs * slope + ft * ca
        if not df > 1e-9:
            break
        step = f / df
        a_new = min(max(a - step, alpha_lo), alpha_hi)
        if abs(a_new - a) < NEWTON_DONE_RAD:
            a = a_new
            break
        a = a_new
    return a


@njit(cache=_CACHE)
def ppg_di_step(obs, params, state, tables, cmd_deg, diag):
    """One PPG/DI step (the law interface's signature; model units).

    ``params`` = (N, K_s (3), K_f (3), alpha_c limits (rad)). ``diag`` receives alpha_c and
    mu_c in deg. Returns SINGULAR when B_s or B_f cannot be inverted.
    """
    nav = params[0]
    R = obs[OBS.range_ft]
    V = obs[OBS.speed_fps]
    g = kernels.G_FTPS2
    cg = obs[OBS.cos_gamma]
    s1 = -obs[OBS.los_z_ft] / R
    s2 = obs[OBS.los_y_ft] / R
    gdot_c = nav * (V / R) * s1
    ldot_cg_c = nav * (V / R) * s2
    vert = V * gdot_c + g * cg
    horiz = V * ldot_cg_c
    mu_c = math.atan2(horiz, vert)
    fn_req = obs[OBS.mass_slug] * math.hypot(vert, horiz)
    alpha, beta = obs[OBS.alpha_rad], obs[OBS.beta_rad]
    alpha_c = alpha_for_normal_force(obs, fn_req, params[7], params[8], tables)
    diag[0] = alpha_c * DEG_PER_RAD
    diag[1] = mu_c * DEG_PER_RAD

    scratch = carray(stack_buffer(27), (3, 3, 3))
    Bs = scratch[0]
    stability_to_rates_trig(obs[OBS.cos_alpha], obs[OBS.sin_alpha], obs[OBS.cos_beta], obs[OBS.sin_beta], Bs)
    p, q, r = obs[OBS.p_rps], obs[OBS.q_rps], obs[OBS.r_rps]
    rhs = scratch[1, 0]
    # d_s = actual (alpha, beta, mu)-dot - B_s omega (eq. 19)
    rhs[0] = params[1] * (alpha_c - alpha) - (obs[OBS.alpha_dot_rps] - (Bs[0, 0] * p + Bs[0, 1] * q + Bs[0, 2] * r))
    rhs[1] = params[2] * (0.0 - beta) - (obs[OBS.beta_dot_rps] - (Bs[1, 0] * p + Bs[1, 1] * q + Bs[1, 2] * r))
    rhs[2] = params[3] * wrap_angle(mu_c - obs[OBS.bank_rad]) - (
        obs[OBS.bank_dot_rps] - (Bs[2, 0] * p + Bs[2, 1] * q + Bs[2, 2] * r)
    )
    omega_c = scratch[1, 1]
    if not solve3(Bs, rhs, omega_c):
        return st.SINGULAR
    Bf = scratch[2]
    control_jacobian(obs, Bf)
    da, de, dr = obs[OBS.aileron_deg], obs[OBS.elevator_deg], obs[OBS.rudder_deg]
    w0, w1, w2 = omega_c[0], omega_c[1], omega_c[2]
    r0 = params[4] * (w0 - p) - (obs[OBS.p_dot_rps2] - (Bf[0, 0] * da + Bf[0, 1] * de + Bf[0, 2] * dr))
    r1 = params[5] * (w1 - q) - (obs[OBS.q_dot_rps2] - (Bf[1, 0] * da + Bf[1, 1] * de + Bf[1, 2] * dr))
    r2 = params[6] * (w2 - r) - (obs[OBS.r_dot_rps2] - (Bf[2, 0] * da + Bf[2, 1] * de + Bf[2, 2] * dr))
    rhs2 = scratch[1, 2]
    rhs2[0], rhs2[1], rhs2[2] = r0, r1, r2
    if not solve3(Bf, rhs2, cmd_deg):
        return st.SINGULAR
    return st.OK


class PPGDI(Law):
    """Pure pursuit guidance (N = 2) with a two-time-scale dynamic-inversion autopilot."""

    name = "ppg-di"
    description = "pure pursuit guidance + time-scale-separated dynamic inversion (the paper's baseline)"
    Params = PPGDIParams
    tuning_parameters = 7
    search_space = {
        "navigation_constant": (1.0, 6.0, False),
        **{f"slow_gains_rps[{i}]": (0.5, 10.0, True) for i in range(3)},
        **{f"fast_gains_rps[{i}]": (2.0, 50.0, True) for i in range(3)},
    }
    diagnostics = ("alpha_cmd_deg", "bank_cmd_deg")
    diagnostic_units = ("deg", "deg")
    step = ppg_di_step

    def pack(self) -> np.ndarray:
        """N, K_s (3), K_f (3), alpha_c limits (rad)."""
        p = self.params
        lo, hi = p.alpha_cmd_limits_deg
        return np.array(
            [p.navigation_constant, *p.slow_gains_rps, *p.fast_gains_rps, math.radians(lo), math.radians(hi)]
        )
