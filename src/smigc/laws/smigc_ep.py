"""SMIGC-EP: envelope-protected sliding-mode integrated guidance and autopilot (docs/smigc-ep.md).

The paper's second-order surface sigma = s'' + 2 zeta omega_n s' + omega_n^2 s (eq. 17) is
rewritten as s'' + 2 zeta omega_n (s' - s'_c) with the turn-rate command
s'_c = -(omega_n / 2 zeta) s. Three changes make it defined for any LOS error and keep it in
the envelope:

* the guidance surface is the LOS rotation vector epsilon e_phi (angle-based; the paper's
  (s1, s2) to first order), so the turn-rate command points at the target for any error;
* the command is a normal acceleration limited by the load-factor limit and by the normal
  force the tables give at the alpha limit, so alpha <= alpha_max and n <= n_max;
* the surfaces are resolved in the lift frame: the pull (alpha) channel tracks the part of
  the command along the lift vector, the roll channel turns the lift vector onto the command
  ("roll, then pull"), and sigma_3 regulates sideslip as in the paper; the alpha-rate
  command inside sigma_1 is capped so that alpha approaches its limit without overshoot.

Energy protections act on the command: a climb limit that protects a minimum speed, |gamma|
<= 60 deg, and a closure limit that raises the aim above the target (a yo-yo) when pure
pursuit would close faster than the aircraft can brake. The control is the paper's eq. (26)
with tanh reaching (eq. 29), through the full control Jacobian: a cascaded pursuit autopilot
on SMIGC's inversion. Three tuning parameters: omega_n, k and the bank gain; six limits. Some
values were set from the capture grid (k, the roll-rate limit, the climb limit's gain):
docs/smigc-ep.md section 7 gives each constant's origin.
"""

from __future__ import annotations

import math

import numpy as np
from numba import carray, njit
from pydantic import Field

from smigc import status as st
from smigc.f16 import control_derivatives as derivatives
from smigc.f16 import kernels
from smigc.f16.numerics import INLINE
from smigc.laws.helpers import solve3, stack_buffer
from smigc.laws.interface import Law, LawParams
from smigc.laws.observation import OBS
from smigc.laws.smigc import STEP_BOUND, ZETA, equivalent_control
from smigc.units import FT_TO_M

_CACHE = True
DEG_PER_RAD = 180.0 / math.pi
M_TO_FT = 1.0 / FT_TO_M

BEHIND_BIAS = 0.05
"""Weight of the lift direction in the error direction when the target is behind (e_phi stays
defined when the LOS is exactly behind: the law then pulls where the lift already points)."""

SIGMA3_SCALE_RPS = 0.05
"""sigma_3,max of the reaching term (the paper's floor, method.md)."""

ROLL_AT_ALPHA_MAX = 0.4
"""Fraction of the roll-rate limit left at the alpha limit (FLCS-style roll-rate schedule)."""

GAMMA_MAX_RAD = math.radians(60.0)
"""Steepest climb or dive the guidance commands (the bank angle mu is singular at +-90 deg)."""

GAMMA_DIVE_RAD = math.radians(30.0)
"""Steepest dive the low-speed protection asks for to regain speed."""

PUSH_G = 1.0
"""Largest push (negative load factor, g) the law flies instead of rolling inverted."""

ALPHA_MIN_RAD = math.radians(-5.0)
"""Lower angle-of-attack limit of the pull channel (the F-16 FLCS negative limit)."""

RHO0_SLUG_FT3 = 2.377e-3
"""Sea-level density of the model's atmosphere (Stevens & Lewis), slug/ft^3."""

MIN_LIFT_SLOPE_LBF = 1.0
"""Lower bound of F_a = qbar S C_L,alpha + F_T cos alpha (G_s stays invertible past C_L,max)."""


class SMIGCEPParams(LawParams):
    """SMIGC-EP parameters: three tuning gains and six limits (each one's origin: docs/smigc-ep.md section 7)."""

    omega_n_rps: float = Field(
        math.pi / 3.0, gt=0.0, description="natural frequency of the sliding surface (eq. 17), tuning"
    )
    k_per_s: float = Field(
        10.0, gt=0.0, description="reaching gain k, eta_i = k sigma_i,max (eq. 28), tuning (set from the capture grid)"
    )
    bank_gain_rps: float = Field(3.0, gt=0.0, description="bank-angle error to roll-rate gain, tuning")
    alpha_max_deg: float = Field(25.0, gt=0.0, le=40.0, description="angle-of-attack limit (F-16 FLCS), aircraft data")
    load_factor_max_g: float = Field(9.0, gt=1.0, le=15.0, description="load-factor limit, aircraft data")
    roll_rate_max_dps: float = Field(
        90.0,
        gt=0.0,
        le=720.0,
        description="wind-axis roll-rate command limit at alpha = 0, set from the capture grid (not the F-16's)",
    )
    min_speed_mps: float = Field(100.0, gt=0.0, description="speed the climb limit protects, design choice")
    min_equivalent_airspeed_mps: float = Field(
        90.0,
        ge=0.0,
        le=300.0,
        description="equivalent airspeed the climb limit also protects (high altitude), set from smigc falsify",
    )
    closure_decel_mps2: float = Field(
        1.5, gt=0.0, description="deceleration the closure limit counts on (F-16 idle drag), aircraft data"
    )
    separation_m: float = Field(
        100.0, gt=0.0, description="range at which the closure limit wants zero closure, design choice"
    )


@njit(cache=_CACHE, **INLINE)
def turn_rate_scale(V, wu, wr, g_cos_gamma, a_max):
    """Largest t in [0, 1] with |V t w + g cos(gamma) e_up| <= a_max (w = (wu, wr), the direction kept).

    The normal acceleration that flies the turn rate w is V w + g cos(gamma) e_up (paper eqs 9-10).
    """
    w2 = wu * wu + wr * wr
    if w2 <= 0.0:
        return 1.0
    aw = V * math.sqrt(w2)
    cu = wu / math.sqrt(w2)
    # |aw t e + g e_up|^2 = a_max^2  ->  aw^2 t^2 + 2 aw g cu t + g^2 - a_max^2 = 0
    disc = (g_cos_gamma * cu) ** 2 - g_cos_gamma * g_cos_gamma + a_max * a_max
    if disc <= 0.0:
        return 0.0
    t = (-g_cos_gamma * cu + math.sqrt(disc)) / aw
    return min(1.0, max(0.0, t))


@njit(cache=_CACHE)
def smigc_ep_step(obs, params, state, tables, cmd_deg, diag):
    """One SMIGC-EP step (the law interface's signature; model units).

    ``params`` = (omega_n, k, zeta, bank gain, alpha_max rad, n_max, roll-rate max rad/s,
    V_min ft/s, closure deceleration ft/s^2, separation ft, equivalent V_min ft/s); no state.
    ``diag`` receives sigma (3), the pull command along the lift (g), the bank command (deg),
    the guidance error epsilon to the aim direction (deg; the LOS error unless the closure limit
    raises the aim),
    the normal-acceleration limit (g) and 1 while the alpha limit shapes sigma_1. Returns
    SINGULAR only when G_s B_s B_f cannot be inverted (G_s cannot be singular: F_a is bounded
    below), NON_FINITE for a non-finite right-hand side.
    """
    omega_n, k, zeta, k_mu = params[0], params[1], params[2], params[3]
    alpha_max, n_max, p_max = params[4], params[5], params[6]
    v_min, a_brake, r_sep, v_min_eas = params[7], params[8], params[9], params[10]
    g = kernels.G_FTPS2
    V = obs[OBS.speed_fps]
    R = obs[OBS.range_ft]
    xr, yr, zr = obs[OBS.los_x_ft], obs[OBS.los_y_ft], obs[OBS.los_z_ft]
    m = obs[OBS.mass_slug]
    cm, sm = obs[OBS.cos_bank], obs[OBS.sin_bank]
    mu = obs[OBS.bank_rad]
    cg = obs[OBS.cos_gamma]

    # Aim direction d: the LOS, or above it when pure pursuit would close faster than the
    # closure protection allows (a yo-yo: the chaser trades speed for height, never the target).
    ux, uy, uz = xr / R, yr / R, zr / R
    vx = obs[OBS.target_vx_fps] - V
    vy = obs[OBS.target_vy_fps]
    vz = obs[OBS.target_vz_fps]
    vt_u = ux * obs[OBS.target_vx_fps] + uy * vy + uz * vz
    rdot_safe = -math.sqrt(2.0 * a_brake * max(R - r_sep, 0.0))
    c_lag = (vt_u - rdot_safe) / V
    if c_lag < 1.0:
        sg = obs[OBS.sin_gamma]
        up_x, up_z = sg, -cg
        up_u = up_x * ux + up_z * uz
        nx, ny, nz = up_x - up_u * ux, -up_u * uy, up_z - up_u * uz
        nn = math.sqrt(nx * nx + ny * ny + nz * nz)
        if nn > 1e-6:
            s_lag = math.sqrt(1.0 - max(c_lag, 0.0) ** 2)
            c_lag = max(c_lag, 0.0)
            ux, uy, uz = c_lag * ux + s_lag * nx / nn, c_lag * uy + s_lag * ny / nn, c_lag * uz + s_lag * nz / nn
    # Guidance surface: the rotation vector epsilon e_phi from the velocity to d, (up, right) plane.
    rho = math.sqrt(uy * uy + uz * uz)
    eps = math.atan2(rho, ux)
    bias = BEHIND_BIAS * max(0.0, -ux)
    du = -uz + bias * cm
    dr = uy + bias * sm
    dn = math.sqrt(du * du + dr * dr)
    if dn > 1e-12:
        eu, er = du / dn, dr / dn
    else:
        eu, er = cm, sm
    # Feed-forward: the LOS direction's inertial rate, u-dot = (v_rel - u (u . v_rel)) / R.
    lx, ly, lz = xr / R, yr / R, zr / R
    ur = lx * vx + ly * vy + lz * vz
    ff = max(0.0, lx)
    wu_ff = -ff * (vz - lz * ur) / R
    wr_ff = ff * (vy - ly * ur) / R
    # Turn-rate command s'_c = (omega_n / 2 zeta) epsilon e_phi + feed-forward, limited.
    kp = omega_n / (2.0 * zeta)
    wu = wu_ff + kp * eps * eu
    wr = wr_ff + kp * eps * er
    # Low-speed protection: climb no steeper than the energy allows, V-dot >= -(V - V_min) kp / 2.
    # V_min is the larger of a true airspeed and an equivalent airspeed: the lift at alpha_max
    # scales with qbar, so high up the true airspeed to protect rises as 1 / sqrt(rho / rho_0).
    rho_ratio = 2.0 * obs[OBS.qbar_area_lbf] / (kernels.S_FT2 * RHO0_SLUG_FT3 * V * V)
    v_min = max(v_min, v_min_eas / math.sqrt(max(rho_ratio, 1e-3)))
    sin_gmax = ((obs[OBS.thrust_lbf] * obs[OBS.cos_alpha] - obs[OBS.drag_lbf]) / m + 0.5 * kp * (V - v_min)) / g
    # Flight-path protection: |gamma| <= GAMMA_MAX (mu and the velocity axes are singular at +-90 deg).
    gmax = GAMMA_MAX_RAD
    if sin_gmax < math.sin(GAMMA_MAX_RAD):
        gmax = math.asin(max(-math.sin(GAMMA_DIVE_RAD), sin_gmax))
    gam = obs[OBS.gamma_rad]
    wu = min(max(wu, kp * (-GAMMA_MAX_RAD - gam)), kp * (gmax - gam))
    qs = obs[OBS.qbar_area_lbf]
    ft = obs[OBS.thrust_lbf]
    fn_alpha_max = qs * derivatives.lift_coefficient(
        V, alpha_max, obs[OBS.beta_rad], obs[OBS.q_rps], obs[OBS.elevator_deg], tables
    ) + ft * math.sin(alpha_max)
    a_max = max(0.0, min(n_max * g, fn_alpha_max / m))
    gcg = g * cg
    t = turn_rate_scale(V, wu, wr, gcg, a_max)
    au = V * t * wu + gcg
    ar = V * t * wr
    a_cmd = math.sqrt(au * au + ar * ar)
    if a_cmd > a_max:
        au *= a_max / a_cmd
        ar *= a_max / a_cmd
        a_cmd = a_max
    mu_c = math.atan2(ar, au) if a_cmd > 1e-9 else mu
    # Pull channel: the command along the lift vector. A small command opposite to the lift is
    # flown as a push (up to -1 g) at the opposite bank; a larger one rolls first, then pulls.
    a_along = au * cm + ar * sm
    a_floor = 0.0
    if a_along < 0.0 and a_cmd < PUSH_G * g:
        mu_c = math.atan2(-ar, -au)
        a_floor = -PUSH_G * g
    a_pull = min(max(a_along, a_floor), a_max)
    fn = obs[OBS.lift_lbf] + ft * obs[OBS.sin_alpha]
    fa = max(qs * obs[OBS.lift_slope_per_rad] + ft * obs[OBS.cos_alpha], MIN_LIFT_SLOPE_LBF)
    tz = 2.0 * zeta * omega_n
    # Roll channel: wind-axis roll rate toward the commanded bank, limited.
    dmu = math.atan2(math.sin(mu_c - mu), math.cos(mu_c - mu))
    # Roll-rate limit falls with alpha (wind-axis roll needs yaw rate p tan(alpha): rudder-limited).
    p_max = p_max * max(ROLL_AT_ALPHA_MAX, 1.0 - (1.0 - ROLL_AT_ALPHA_MAX) * max(obs[OBS.alpha_rad], 0.0) / alpha_max)
    p_c = k_mu * dmu
    p_sat = abs(p_c) >= p_max
    if p_sat:
        p_c = math.copysign(p_max, p_c)

    scratch = carray(stack_buffer(54), (6, 3, 3))
    Gs = scratch[0]
    sigma = scratch[5, 0]
    gdot = scratch[5, 1]
    rhs = scratch[5, 2]
    adot, bdot, mudot = obs[OBS.alpha_dot_rps], obs[OBS.beta_dot_rps], obs[OBS.bank_dot_rps]
    beta = obs[OBS.beta_rad]
    g11 = fa / (m * V)
    Gs[:, :] = 0.0
    Gs[0, 0] = g11
    Gs[1, 2] = 1.0
    Gs[2, 1] = 1.0
    # alpha protection inside the surface: alpha-dot <= kp_alpha (alpha_max - alpha), and the
    # same toward ALPHA_MIN, so that alpha approaches its limits exponentially, without overshoot.
    alpha = obs[OBS.alpha_rad]
    adot_c = -tz * (fn / m - a_pull) / (V * g11)
    adot_hi = omega_n * (alpha_max - alpha)
    adot_lo = omega_n * (ALPHA_MIN_RAD - alpha)
    alpha_lim = 0
    if adot_c > adot_hi:
        adot_c = adot_hi
        alpha_lim = 1
    elif adot_c < adot_lo:
        adot_c = adot_lo
        alpha_lim = 1
    sigma[0] = g11 * (adot - adot_c)
    sigma[1] = mudot - p_c
    sigma[2] = bdot + tz * beta
    gdot[0] = (omega_n if alpha_lim else tz) * g11 * adot  # d/dt of -g11 adot_c (g11, a_pull held)
    gdot[1] = 0.0 if p_sat else k_mu * mudot
    gdot[2] = tz * bdot
    equivalent_control(obs, 1.0, gdot, Gs, scratch, rhs)
    smax0 = tz * n_max * g / V
    smax1 = p_max
    smax2 = SIGMA3_SCALE_RPS
    rhs[0] -= k * smax0 * math.tanh(omega_n * sigma[0] / smax0)
    rhs[1] -= k * smax1 * math.tanh(omega_n * sigma[1] / smax1)
    rhs[2] -= k * smax2 * math.tanh(omega_n * sigma[2] / smax2)
    diag[0] = sigma[0]
    diag[1] = sigma[1]
    diag[2] = sigma[2]
    diag[3] = a_pull / g
    diag[4] = mu_c * DEG_PER_RAD
    diag[5] = eps * DEG_PER_RAD
    diag[6] = a_max / g
    diag[7] = float(alpha_lim)
    if not np.isfinite(rhs[0] + rhs[1] + rhs[2]):
        return st.NON_FINITE
    if not solve3(scratch[4], rhs, cmd_deg):
        return st.SINGULAR
    return st.OK


class SMIGCEP(Law):
    """Envelope-protected SMIGC: angle-based saturated surfaces, roll-then-pull, alpha/n limits."""

    name = "smigc-ep"
    description = "envelope-protected SMIGC (angle-based saturated surfaces, alpha and load-factor limits)"
    Params = SMIGCEPParams
    tuning_parameters = 3
    search_space = {"omega_n_rps": (0.2, 5.0, True), "k_per_s": (1.0, 100.0, True), "bank_gain_rps": (0.5, 10.0, True)}
    diagnostics = (
        "sigma1",
        "sigma2",
        "sigma3",
        "pull_cmd_g",
        "bank_cmd_deg",
        "aim_error_deg",
        "normal_accel_limit_g",
        "alpha_limiting",
    )
    diagnostic_units = ("1/s^2", "rad/s", "rad/s", "g", "deg", "deg", "g", "-")
    state_size = 0
    step = smigc_ep_step

    def pack(self) -> np.ndarray:
        """(omega_n, k, zeta, bank gain, alpha_max rad, n_max, roll-rate max rad/s, V_min ft/s,
        closure deceleration ft/s^2, separation ft, V_min,eas ft/s)."""
        p = self.params
        return np.array(
            [
                p.omega_n_rps,
                p.k_per_s,
                ZETA,
                p.bank_gain_rps,
                math.radians(p.alpha_max_deg),
                p.load_factor_max_g,
                math.radians(p.roll_rate_max_dps),
                p.min_speed_mps * M_TO_FT,
                p.closure_decel_mps2 * M_TO_FT,
                p.separation_m * M_TO_FT,
                p.min_equivalent_airspeed_mps * M_TO_FT,
            ]
        )

    def warnings(self, step_s: float) -> list[str]:
        """k omega_n dt above ~0.45 lets the discrete sliding loop limit-cycle (method.md)."""
        product = self.params.k_per_s * self.params.omega_n_rps * step_s
        if product > STEP_BOUND:
            return [
                f"k * omega_n * step_s = {product:.2f} exceeds ~{STEP_BOUND}: the discrete sliding loop "
                "may limit-cycle (method.md); use a smaller simulation.step_s"
            ]
        return []
