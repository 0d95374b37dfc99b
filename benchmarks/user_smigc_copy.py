"""A user's law with the built-in SMIGC's arithmetic, for the ``law_plugin`` benchmark (issue 7 section 7).

Loaded by path, as a user would: ``benchmarks/user_smigc_copy.py:UserSMIGC``. Its step and
the two functions it calls are verbatim copies of :func:`smigc.laws.smigc.smigc_step`,
:func:`~smigc.laws.smigc.sliding_variables` and :func:`~smigc.laws.smigc.equivalent_control`
(``bench_laws.py`` checks that they still are), compiled here, in the user's module, not
imported from the built-in: the benchmark times a user's law against the built-in with the
same arithmetic. The parameters and their packing are the built-in's.
"""

from __future__ import annotations

import math

from numba import carray, njit

from smigc import status as st
from smigc.f16.numerics import INLINE
from smigc.laws.helpers import control_jacobian, matmul3, solve3, stability_to_rates_trig, stack_buffer
from smigc.laws.interface import Law
from smigc.laws.observation import OBS
from smigc.laws.smigc import MIN_COS_LOS, SMIGC, paper_control_jacobian

_CACHE = True


@njit(cache=_CACHE)
def sliding_variables(obs, omega_n, zeta, sigma, gdot, Gs):
    """sigma (eq. 17), its known-part derivative g_s-dot and G_s (eq. 18) from the observation.

    ``sigma`` and ``gdot`` (3) and ``Gs`` (3, 3) are written; returns (s1, s2, s1', s2').
    """
    R = obs[OBS.range_ft]
    V = obs[OBS.speed_fps]
    xr, yr, zr = obs[OBS.los_x_ft], obs[OBS.los_y_ft], obs[OBS.los_z_ft]
    vtx, vty, vtz = obs[OBS.target_vx_fps], obs[OBS.target_vy_fps], obs[OBS.target_vz_fps]
    sg, cg = obs[OBS.sin_gamma], obs[OBS.cos_gamma]
    lam_dot = obs[OBS.heading_dot_cos_gamma_rps] / cg
    beta = obs[OBS.beta_rad]

    a = -xr / R
    K = xr * (vtx - V) + yr * vty + zr * vtz
    R3 = R * R * R
    s1 = -zr / R
    s2 = yr / R
    b1 = -yr * lam_dot * sg / R - vtz / R + zr * K / R3
    b2 = -zr * lam_dot * sg / R + vty / R - yr * K / R3
    s1p = a * obs[OBS.gamma_dot_rps] + b1  # eq. (7)
    s2p = a * obs[OBS.heading_dot_cos_gamma_rps] + b2  # eq. (8)

    mV = obs[OBS.mass_slug] * V
    Fn = obs[OBS.lift_lbf] + obs[OBS.thrust_lbf] * obs[OBS.sin_alpha]
    Fa = obs[OBS.qbar_area_lbf] * obs[OBS.lift_slope_per_rad] + obs[OBS.thrust_lbf] * obs[OBS.cos_alpha]
    cm, sm = obs[OBS.cos_bank], obs[OBS.sin_bank]
    Gs[:, :] = 0.0  # eq. (18)
    Gs[0, 0] = a * Fa * cm / mV
    Gs[0, 2] = -a * Fn * sm / mV
    Gs[1, 0] = a * Fa * sm / mV
    Gs[1, 2] = a * Fn * cm / mV
    Gs[2, 1] = 1.0

    adot, bdot, mudot = obs[OBS.alpha_dot_rps], obs[OBS.beta_dot_rps], obs[OBS.bank_dot_rps]
    s1pp = Gs[0, 0] * adot + Gs[0, 2] * mudot  # eq. (15), with the actual rates
    s2pp = Gs[1, 0] * adot + Gs[1, 2] * mudot  # eq. (16)
    w2 = omega_n * omega_n
    tz = 2.0 * zeta * omega_n
    sigma[0] = s1pp + tz * s1p + w2 * s1  # eq. (17)
    sigma[1] = s2pp + tz * s2p + w2 * s2
    sigma[2] = bdot + tz * beta
    gdot[0] = tz * s1pp + w2 * s1p
    gdot[1] = tz * s2pp + w2 * s2p
    gdot[2] = tz * bdot
    return s1, s2, s1p, s2p


@njit(cache=_CACHE)
def equivalent_control(obs, full_jacobian, gdot, Gs, scratch, rhs):
    """The inversion shared by SMIGC and its variants (eq. 26 without the reaching term).

    Leaves M = G_s B_s B_f in ``scratch[4]`` and writes into ``rhs`` (3) the known part
    -(G_s B_s d_f + g_s-dot), d_f = omega-dot - B_f delta (eq. 22), so that the command
    solves M delta = rhs - eta sw. ``scratch`` is (6, 3, 3) work space.
    """
    Bs = scratch[1]
    stability_to_rates_trig(obs[OBS.cos_alpha], obs[OBS.sin_alpha], obs[OBS.cos_beta], obs[OBS.sin_beta], Bs)
    Bfu = scratch[2]
    control_jacobian(obs, Bfu)
    if full_jacobian <= 0.5:
        paper_control_jacobian(Bfu)
    GB = scratch[3]
    matmul3(Gs, Bs, GB)
    matmul3(GB, Bfu, scratch[4])
    da, de, dr = obs[OBS.aileron_deg], obs[OBS.elevator_deg], obs[OBS.rudder_deg]
    df0 = obs[OBS.p_dot_rps2] - (Bfu[0, 0] * da + Bfu[0, 1] * de + Bfu[0, 2] * dr)
    df1 = obs[OBS.q_dot_rps2] - (Bfu[1, 0] * da + Bfu[1, 1] * de + Bfu[1, 2] * dr)
    df2 = obs[OBS.r_dot_rps2] - (Bfu[2, 0] * da + Bfu[2, 1] * de + Bfu[2, 2] * dr)
    for i in range(3):
        rhs[i] = -(GB[i, 0] * df0 + GB[i, 1] * df1 + GB[i, 2] * df2 + gdot[i])


@njit(cache=_CACHE, **INLINE)
def sliding_and_inversion(obs, omega_n, zeta, floor, full_jacobian, state, scratch):
    """What SMIGC and its variants share before the reaching term: sigma (eq. 17) into
    ``scratch[5, 0]``, g_s-dot into ``scratch[5, 1]``, the known right-hand side of eq. (26)
    into ``scratch[5, 2]`` and M = G_s B_s B_f into ``scratch[4]``; on the first step
    (``state[3]`` 0) it fixes sigma_i,max = max(|sigma_i|, floor) in ``state[0:3]`` (eq. 28).
    Returns True on that first step.
    """
    sigma, gdot, rhs = scratch[5, 0], scratch[5, 1], scratch[5, 2]
    sliding_variables(obs, omega_n, zeta, sigma, gdot, scratch[0])
    first = state[3] == 0.0
    if first:
        for i in range(3):
            state[i] = max(abs(sigma[i]), floor)
        state[3] = 1.0
    equivalent_control(obs, full_jacobian, gdot, scratch[0], scratch, rhs)
    return first


@njit(cache=_CACHE)
def smigc_step(obs, params, state, tables, cmd_deg, diag):
    """One SMIGC step (the law interface's signature; model units).

    ``params`` = (omega_n, k, zeta, sigma_floor, full_jacobian); ``state`` = (sigma_max (3),
    initialised flag): sigma_i,max is |sigma_i(0)| (at least the floor), fixed at the first
    step (eq. 28). ``diag`` receives sigma (eq. 17). Returns TARGET_ABEAM when the target is
    abeam or behind (G_s singular), SINGULAR when G_s B_s B_f is.
    """
    if obs[OBS.los_x_ft] < MIN_COS_LOS * obs[OBS.range_ft]:
        return st.TARGET_ABEAM
    omega_n, k, zeta, floor, full_jacobian = params[0], params[1], params[2], params[3], params[4]
    scratch = carray(stack_buffer(54), (6, 3, 3))
    sigma, rhs = scratch[5, 0], scratch[5, 2]
    sliding_and_inversion(obs, omega_n, zeta, floor, full_jacobian, state, scratch)
    for i in range(3):
        eta = k * state[i]  # eq. (28)
        sw = math.tanh(omega_n * sigma[i] / state[i])  # eq. (29), chi = 2 omega_n
        rhs[i] -= eta * sw
        diag[i] = sigma[i]
    if not solve3(scratch[4], rhs, cmd_deg):  # eq. (26)
        return st.SINGULAR
    return st.OK


class UserSMIGC(Law):
    """SMIGC as a user's law: the built-in's parameters, this file's step."""

    name = "user-smigc-copy"
    description = "verbatim copy of the built-in SMIGC step, compiled as a user's law (benchmark)"
    Params = SMIGC.Params
    tuning_parameters = SMIGC.tuning_parameters
    diagnostics = SMIGC.diagnostics
    diagnostic_units = SMIGC.diagnostic_units
    state_size = SMIGC.state_size
    step = smigc_step
    pack = SMIGC.pack
