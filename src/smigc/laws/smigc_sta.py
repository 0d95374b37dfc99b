"""Super-twisting SMIGC: SMIGC's surfaces and inversion with a second-order sliding reaching law.

SMIGC (:mod:`smigc.laws.smigc`) drives sigma (eq. 17) to zero with the first-order reaching law
sigma-dot = -eta tanh(omega_n sigma / sigma_max) (eqs 26-30). Here, axis by axis, the reaching
law is the super-twisting algorithm (Levant 1993) on the normalised variable
z_i = sigma_i / sigma_i,max::

    z-dot = -k1 |z|^(1/2) sign(z) + v,    v-dot = -k2 sign(z),

with Levant's gains from one bound L (1/s^2) on the rate of change of the normalised
perturbation: k1 = 1.5 sqrt(L), k2 = 1.1 L (L is tuned, not measured). Each controller step
uses the rate of an implicit (backward) Euler step of the STA's closed loop (after Brogliato,
Polyakov & Efimov 2020) over a horizon H of about four actuator lags, 20 steps: a saturated
super-twisting law, a linear PI loop inside |z| <= H^2 k2 (0.88 at the defaults), with H a
design parameter; not a discretisation of the exact STA. It has no discretisation chattering
and keeps v's compensation of the perturbation; explicit Euler is an option for comparison.
The method note is ``docs/smigc-sta.md``. Two tuning parameters: omega_n and L.
"""

from __future__ import annotations

import math

import numpy as np
from numba import carray, njit
from pydantic import Field

from smigc import status as st
from smigc.f16.actuators import BANDWIDTH_RPS, POSITION_LIMIT_DEG, RATE_LIMIT_DPS
from smigc.laws.helpers import solve3, stack_buffer
from smigc.laws.interface import Law, LawParams
from smigc.laws.observation import OBS
from smigc.laws.smigc import MIN_COS_LOS, ZETA, sliding_and_inversion

K1_PER_SQRT_L = 1.5
"""Levant's k1 = 1.5 sqrt(L)."""
K2_PER_L = 1.1
"""Levant's k2 = 1.1 L."""
IMPLICIT_HORIZON_S = 0.2
"""Default horizon H of the implicit step, s: about four actuator lags (1/20.2 s). Inside the layer
|z| <= H^2 k2 the step is a PI loop of natural frequency 1/H; with the first-order actuators it
is unstable at H = 1/20.2 s, damped 0.15 at 0.1 s and 0.36 at 0.2 s (docs/smigc-sta.md)."""

SURFACE_OF_COMMAND = np.array([1, 0, 2])
"""Index into the actuator arrays (elevator, aileron, rudder) of each command (aileron, elevator, rudder)."""
POSITION_OF_COMMAND = np.array([int(OBS.aileron_deg), int(OBS.elevator_deg), int(OBS.rudder_deg)])
"""Observation index of the surface position of each command."""

_CACHE = True


class SMIGCSTAParams(LawParams):
    """Super-twisting SMIGC parameters: omega_n of the surface and the bound L of the STA."""

    omega_n_rps: float = Field(math.pi / 3.0, gt=0.0, description="natural frequency of the sliding surface (eq. 17)")
    lipschitz_bound_per_s2: float = Field(
        20.0,
        gt=0.0,
        description="L, bound of |d/dt| of the normalised perturbation of sigma_i/sigma_i,max; k1 = 1.5 sqrt(L), "
        "k2 = 1.1 L",
    )
    sigma_floor: float = Field(0.05, gt=0.0, description="lower bound of sigma_i,max (sigma_3 is 0 at trim)")
    full_jacobian: bool = Field(
        True,
        description="B_f as the full 3x3 Jacobian; false: the paper's B_f = I^-1 qbar S diag(b Cl_da, cbar Cm_de, "
        "b Cn_dr) (eq. 22: cross-control derivatives dropped, the I_xz roll-yaw coupling kept)",
    )
    implicit_discretisation: bool = Field(
        True, description="implicit Euler step of the STA closed loop (docs/smigc-sta.md); false: explicit Euler"
    )
    implicit_horizon_s: float = Field(
        IMPLICIT_HORIZON_S,
        gt=0.0,
        description="horizon H of the implicit step, s (used as max(H, step)); see docs/smigc-sta.md",
    )
    commands_in_rate_band: bool = Field(
        True,
        description="hold each command within position +- rate limit / bandwidth of its actuator (beyond it the "
        "actuator moves at its rate limit anyway)",
    )
    hold_v_when_saturated: bool = Field(
        True, description="hold the STA integral v while a surface command is beyond its limit (anti-windup)"
    )


@njit(cache=_CACHE)
def sta_implicit(z, v, h, H, k1, k2):
    """One implicit (backward) Euler step over the horizon H of the super-twisting closed loop.

    With x2 = v + phi (phi the perturbation of z-dot), the STA's closed loop is
    z-dot = -k1 |z|^(1/2) sign(z) + x2, x2-dot = -k2 sign(z) + phi-dot. One backward Euler
    step over H from x2 = 0 (v compensates phi, the STA's own sliding condition) and
    phi-dot = 0 predicts z_H from

        z_H + H k1 |z_H|^(1/2) sign(z_H) + H^2 k2 s = z,   s in Sign(z_H)

    (Sign the set-valued sign), solved in closed form (Brogliato, Polyakov & Efimov 2020):

    * |z| <= H^2 k2: z_H = 0 and s = z / (H^2 k2) in [-1, 1];
    * otherwise s = sign(z), z_H = s r^2 with r^2 + H k1 r + H^2 k2 = |z|, r > 0.

    The rate held over the step is u = v + (z_H - z) / H and the integral advances by the
    step, v+ = v - h k2 s. Inside the layer this is u = v - z/H, v+ = v - h z / H^2: a PI
    loop with natural frequency 1/H and damping 1/2 that keeps v's compensation of phi.

    Parameters
    ----------
    z : float
        Normalised sliding variable now (sigma_i / sigma_i,max), -.
    v : float
        The STA's integral state now, 1/s.
    h : float
        Controller step, s.
    H : float
        Horizon of the implicit step, s (several steps h; docs/smigc-sta.md).
    k1, k2 : float
        STA gains, 1/s and 1/s^2 (for normalised z).

    Returns
    -------
    (u, v_next) : (float, float)
        The rate of z to hold over the step (1/s) and v+ (1/s).
    """
    boundary = H * H * k2
    if abs(z) <= boundary:
        return v - z / H, v - h * k2 * (z / boundary)
    sgn = 1.0 if z > 0.0 else -1.0
    r = 0.5 * (-H * k1 + math.sqrt(H * H * k1 * k1 + 4.0 * (abs(z) - boundary)))
    return v + (sgn * r * r - z) / H, v - h * k2 * sgn


@njit(cache=_CACHE)
def sta_explicit(z, v, h, k1, k2):
    """One explicit (forward) Euler step of the super-twisting algorithm (for comparison).

    u = -k1 |z|^(1/2) sign(z) + v, v+ = v - h k2 sign(z); arguments and returns as
    :func:`sta_implicit`. Near z = 0 it chatters with an amplitude of order h^2 k2 in z.
    """
    sgn = 1.0 if z > 0.0 else (-1.0 if z < 0.0 else 0.0)
    return -k1 * math.sqrt(abs(z)) * sgn + v, v - h * k2 * sgn


@njit(cache=_CACHE)
def sta_update(z, v, h, H, k1, k2, implicit):
    """:func:`sta_implicit` if ``implicit`` > 0.5, else :func:`sta_explicit`."""
    if implicit > 0.5:
        return sta_implicit(z, v, h, H, k1, k2)
    return sta_explicit(z, v, h, k1, k2)


@njit(cache=_CACHE)
def smigc_sta_step(obs, params, state, tables, cmd_deg, diag):
    """One super-twisting SMIGC step (the law interface's signature; model units).

    ``params`` = (omega_n rad/s, k1 1/s, k2 1/s^2, zeta, sigma_floor, full_jacobian, implicit,
    hold_v, H s, rate_band) (:meth:`SMIGCSTA.pack`); ``state`` = (sigma_max (3), initialised
    flag, v (3)): sigma_i,max = max(|sigma_i(0)|, floor) is fixed at the first step as in SMIGC
    (eq. 28). sigma (eq. 17) and the inversion M = G_s B_s B_f with its known right-hand side
    (eq. 26 without the reaching term) are SMIGC's; the reaching term of axis i is
    sigma_i,max u_i, u_i from one STA step on z_i = sigma_i / sigma_i,max, so that
    M delta = rhs + sigma_max * u. Each command is then held within its actuator's
    rate-saturation band (position +- rate limit / bandwidth), and while any command is
    beyond that band or its position limit v is held (conditioning against wind-up).
    ``diag`` receives sigma (1/s^2, 1/s^2, rad/s) and v (1/s). Returns TARGET_ABEAM when the
    target is abeam or behind (G_s singular), SINGULAR when G_s B_s B_f is.
    """
    if obs[OBS.los_x_ft] < MIN_COS_LOS * obs[OBS.range_ft]:
        return st.TARGET_ABEAM
    omega_n, k1, k2, zeta, floor = params[0], params[1], params[2], params[3], params[4]
    full_jacobian, implicit, anti_windup, horizon, band = params[5], params[6], params[7], params[8], params[9]
    h = obs[OBS.step_s]
    scratch = carray(stack_buffer(54), (6, 3, 3))
    sigma, rhs = scratch[5, 0], scratch[5, 2]
    if sliding_and_inversion(obs, omega_n, zeta, floor, full_jacobian, state, scratch):
        for i in range(3):
            state[4 + i] = 0.0
    v_next = carray(stack_buffer(3), 3)
    for i in range(3):
        u, v_next[i] = sta_update(sigma[i] / state[i], state[4 + i], h, max(h, horizon), k1, k2, implicit)
        rhs[i] += state[i] * u  # sigma_i-dot = sigma_i,max u_i
        diag[i] = sigma[i]
    if not solve3(scratch[4], rhs, cmd_deg):  # eq. (26)
        return st.SINGULAR
    # conditioning: a command beyond the rate-saturation band or the position limit of its
    # surface is not followed, so sigma cannot follow the STA; then v is held (no wind-up)
    saturated = False
    for j in range(3):
        s = SURFACE_OF_COMMAND[j]
        pos = obs[POSITION_OF_COMMAND[j]]
        if band > 0.5:
            lo = pos - RATE_LIMIT_DPS[s] / BANDWIDTH_RPS
            hi = pos + RATE_LIMIT_DPS[s] / BANDWIDTH_RPS
            if cmd_deg[j] < lo or cmd_deg[j] > hi:
                saturated = True
                cmd_deg[j] = min(max(cmd_deg[j], lo), hi)
        if abs(cmd_deg[j]) > POSITION_LIMIT_DEG[s]:
            saturated = True
    for i in range(3):
        if not saturated or anti_windup < 0.5:
            state[4 + i] = v_next[i]
        diag[3 + i] = state[4 + i]
    return st.OK


class SMIGCSTA(Law):
    """SMIGC with a saturated super-twisting reaching law (docs/smigc-sta.md)."""

    name = "smigc-sta"
    description = "SMIGC's surfaces and inversion with a super-twisting (2nd-order sliding) reaching law"
    Params = SMIGCSTAParams
    tuning_parameters = 2
    search_space = {"omega_n_rps": (0.2, 5.0, True), "lipschitz_bound_per_s2": (1.0, 200.0, True)}
    diagnostics = ("sigma1", "sigma2", "sigma3", "sta_v1", "sta_v2", "sta_v3")
    diagnostic_units = ("1/s^2", "1/s^2", "rad/s", "1/s", "1/s", "1/s")
    state_size = 7
    step = smigc_sta_step

    def gains(self) -> tuple[float, float]:
        """(k1 in 1/s, k2 in 1/s^2) from L: Levant's k1 = 1.5 sqrt(L), k2 = 1.1 L."""
        L = self.params.lipschitz_bound_per_s2
        return K1_PER_SQRT_L * math.sqrt(L), K2_PER_L * L

    def pack(self) -> np.ndarray:
        """(omega_n, k1, k2, zeta, sigma_floor, full_jacobian, implicit, hold_v, H, rate_band)."""
        p = self.params
        k1, k2 = self.gains()
        return np.array(
            [
                p.omega_n_rps,
                k1,
                k2,
                ZETA,
                p.sigma_floor,
                1.0 if p.full_jacobian else 0.0,
                1.0 if p.implicit_discretisation else 0.0,
                1.0 if p.hold_v_when_saturated else 0.0,
                p.implicit_horizon_s,
                1.0 if p.commands_in_rate_band else 0.0,
            ]
        )

    def warnings(self, step_s: float) -> list[str]:
        """Explicit Euler STA chatters at any step (docs/smigc-sta.md)."""
        if not self.params.implicit_discretisation:
            return ["implicit_discretisation = false: the explicit Euler super-twisting step chatters near sigma = 0"]
        return []
