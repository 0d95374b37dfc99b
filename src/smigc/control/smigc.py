"""SMIGC: sliding-mode integrated guidance and autopilot (paper eqs 2-30, method.md).

Pure-pursuit surfaces s1 = -z_R/R, s2 = y_R/R in velocity axes and s3 = beta are lifted to
the second-order surface sigma (eq. 17), which the body-rate dynamics drive to zero through
the surfaces (eq. 26, with the time derivative of g_s and sigmoid switching, eq. 29 with
chi = 2 omega_n). Two tuning parameters: omega_n and k.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from smigc.control.common import (
    I_ADOT,
    I_AIL,
    I_BDOT,
    I_BETA,
    I_CA,
    I_CB,
    I_CG,
    I_CLA,
    I_CMU,
    I_EL,
    I_GDOT,
    I_LDOTCG,
    I_LIFT,
    I_MUDOT,
    I_PDOT,
    I_QDOT,
    I_QS,
    I_RANGE,
    I_RDOT,
    I_RUD,
    I_SA,
    I_SB,
    I_SG,
    I_SMU,
    I_THRUST,
    I_V,
    I_VTX,
    I_VTY,
    I_VTZ,
    I_XR,
    I_YR,
    I_ZR,
    matmul3,
    solve3,
    stability_to_rates_trig,
)
from smigc.control.output import ControlOutput
from smigc.f16 import kernels

ZETA = math.sqrt(2.0) / 2.0
_CACHE = True


@dataclass(frozen=True)
class SMIGC:
    """SMIGC parameters: natural frequency of the sliding surface and reaching gain.

    omega_n_rps: omega_n (rad/s) of eq. (17); also sets chi = 2 omega_n (eq. 30).
    k_per_s: k of eq. (28), eta_i = k |sigma_i,max|.
    sigma_floor: lower bound of sigma_i,max (sigma_3 is 0 at trim), method.md.
    full_jacobian: B_f as the full 3x3 Jacobian (True) or the paper's diagonal.
    """

    omega_n_rps: float = math.pi / 3.0
    k_per_s: float = 20.0
    sigma_floor: float = 0.05
    full_jacobian: bool = True

    name = "smigc"
    tuning_parameters = 2

    def __post_init__(self):
        for field in ("omega_n_rps", "k_per_s", "sigma_floor"):
            value = getattr(self, field)
            if not math.isfinite(value) or value <= 0.0:
                raise ValueError(f"controller.smigc.{field} must be > 0, got {value}")

    def pack(self) -> tuple[float, ...]:
        """Kernel parameters (omega_n, k, zeta, floor, full_jacobian)."""
        return (self.omega_n_rps, self.k_per_s, ZETA, self.sigma_floor, 1.0 if self.full_jacobian else 0.0)

    def init(self) -> SMIGCState:
        """The state before the first step (sigma_max is set on the first step)."""
        return SMIGCState(sigma_max=(0.0, 0.0, 0.0), initialized=False)

    def step(self, ctx: np.ndarray, Bf: np.ndarray, state: SMIGCState) -> tuple[ControlOutput, SMIGCState]:
        """One step on an observation ``(ctx, Bf)`` from :func:`smigc.control.common.observe`.

        Returns the surface commands and the new state; the inputs are not modified.
        Raises ``ValueError`` when G_s B_s B_f is singular.
        """
        sigma_max = np.array(state.sigma_max, dtype=np.float64)
        cmd = np.empty(3)
        sigma = np.empty(3)
        ok = smigc_step(
            np.array(ctx, dtype=np.float64),
            np.array(Bf, dtype=np.float64),
            *self.pack(),
            sigma_max,
            state.initialized,
            cmd,
            sigma,
            np.empty((6, 3, 3)),
        )
        if not ok:
            raise ValueError("SMIGC: the control matrix G_s B_s B_f is singular")
        out = ControlOutput(float(cmd[0]), float(cmd[1]), float(cmd[2]), tuple(float(v) for v in sigma))
        return out, SMIGCState(sigma_max=tuple(float(v) for v in sigma_max), initialized=True)


@dataclass(frozen=True)
class SMIGCState:
    """SMIGC's own state: the sigma_i,max of eq. (28), fixed at the first step."""

    sigma_max: tuple[float, float, float]
    initialized: bool


@njit(cache=_CACHE, inline="always")
def smigc_step(ctx, Bf, omega_n, k, zeta, floor, full_jacobian, sigma_max, initialized, cmd, sigma, scratch):
    """One SMIGC step (model units); surface commands (aileron, elevator, rudder) deg into ``cmd``.

    ``scratch`` is (6, 3, 3) work space. ``sigma_max`` (3) is the controller state: set
    from |sigma(0)| (at least ``floor``) on the first step (``initialized`` False). ``sigma`` receives sigma (eq. 17).
    Returns False when G_s B_s B_f is singular.
    """
    R = ctx[I_RANGE]
    V = ctx[I_V]
    xr, yr, zr = ctx[I_XR], ctx[I_YR], ctx[I_ZR]
    vtx, vty, vtz = ctx[I_VTX], ctx[I_VTY], ctx[I_VTZ]
    sg, cg = ctx[I_SG], ctx[I_CG]
    lam_dot = ctx[I_LDOTCG] / cg
    beta = ctx[I_BETA]

    a = -xr / R
    K = xr * (vtx - V) + yr * vty + zr * vtz
    R3 = R * R * R
    s1 = -zr / R
    s2 = yr / R
    b1 = -yr * lam_dot * sg / R - vtz / R + zr * K / R3
    b2 = -zr * lam_dot * sg / R + vty / R - yr * K / R3
    s1p = a * ctx[I_GDOT] + b1  # eq. (7)
    s2p = a * ctx[I_LDOTCG] + b2  # eq. (8)

    mV = kernels.MASS_SLUG * V
    Fn = ctx[I_LIFT] + ctx[I_THRUST] * ctx[I_SA]
    Fa = ctx[I_QS] * ctx[I_CLA] + ctx[I_THRUST] * ctx[I_CA]
    cm, sm = ctx[I_CMU], ctx[I_SMU]
    Gs = scratch[0]  # eq. (18)
    Gs[:, :] = 0.0
    Gs[0, 0] = a * Fa * cm / mV
    Gs[0, 2] = -a * Fn * sm / mV
    Gs[1, 0] = a * Fa * sm / mV
    Gs[1, 2] = a * Fn * cm / mV
    Gs[2, 1] = 1.0

    adot, bdot, mudot = ctx[I_ADOT], ctx[I_BDOT], ctx[I_MUDOT]
    s1pp = Gs[0, 0] * adot + Gs[0, 2] * mudot  # eq. (15), with the actual rates
    s2pp = Gs[1, 0] * adot + Gs[1, 2] * mudot  # eq. (16)
    w2 = omega_n * omega_n
    tz = 2.0 * zeta * omega_n
    sigma[0] = s1pp + tz * s1p + w2 * s1  # eq. (17)
    sigma[1] = s2pp + tz * s2p + w2 * s2
    sigma[2] = bdot + tz * beta
    gdot0 = tz * s1pp + w2 * s1p
    gdot1 = tz * s2pp + w2 * s2p
    gdot2 = tz * bdot

    if not initialized:
        for i in range(3):
            sigma_max[i] = max(abs(sigma[i]), floor)

    Bs = scratch[1]
    stability_to_rates_trig(ctx[I_CA], ctx[I_SA], ctx[I_CB], ctx[I_SB], Bs)
    Bfu = scratch[2]
    if full_jacobian > 0.5:
        Bfu[:, :] = Bf
    else:
        Bfu[:, :] = 0.0
        for i in range(3):
            Bfu[i, i] = Bf[i, i]
    GB = scratch[3]
    matmul3(Gs, Bs, GB)
    M = scratch[4]
    matmul3(GB, Bfu, M)

    # d_f = omega_dot - B_f delta, delta = (aileron, elevator, rudder) positions (eq. 22)
    da, de, dr = ctx[I_AIL], ctx[I_EL], ctx[I_RUD]
    df0 = ctx[I_PDOT] - (Bfu[0, 0] * da + Bfu[0, 1] * de + Bfu[0, 2] * dr)
    df1 = ctx[I_QDOT] - (Bfu[1, 0] * da + Bfu[1, 1] * de + Bfu[1, 2] * dr)
    df2 = ctx[I_RDOT] - (Bfu[2, 0] * da + Bfu[2, 1] * de + Bfu[2, 2] * dr)
    rhs = scratch[5, 0]
    gdot = (gdot0, gdot1, gdot2)
    for i in range(3):
        eta = k * sigma_max[i]  # eq. (28)
        sw = math.tanh(omega_n * sigma[i] / sigma_max[i])  # eq. (29), chi = 2 omega_n
        rhs[i] = -(GB[i, 0] * df0 + GB[i, 1] * df1 + GB[i, 2] * df2 + gdot[i] + eta * sw)
    return solve3(M, rhs, cmd)  # eq. (26)
