"""Lead pursuit with a two-loop dynamic-inversion autopilot: a complete law of your own.

Fly it: ``smigc run paper --controller examples/laws/lead_pursuit.py:LeadPursuit``.
Guidance turns the velocity toward the point the target reaches in ``lead_time_s``; the
autopilot inverts the point-mass turn equations for (alpha, mu), then eq. (19) for the body
rates and eq. (22) for the surfaces.
"""

import math

import numpy as np
from numba import njit
from pydantic import Field

from smigc.f16.kernels import G_FTPS2
from smigc.laws import OBS, OK, SINGULAR, Law, LawParams
from smigc.laws.helpers import control_jacobian, solve3, stability_to_rates_trig, wrap_angle


class LeadPursuitParams(LawParams):
    lead_time_s: float = Field(1.0, ge=0.0, description="aim at the target's position this far ahead")
    pursuit_gain_per_s: float = Field(0.6, gt=0.0, description="turn rate per rad of aim error")
    attitude_gain_rps: float = Field(2.0, gt=0.0, description="alpha, beta, mu loop bandwidth")
    rate_gain_rps: float = Field(10.0, gt=0.0, description="p, q, r loop bandwidth")


@njit(cache=True)
def lead_pursuit_step(obs, params, state, tables, cmd_deg, diag):
    lead, k_aim, k_att, k_rate = params[0], params[1], params[2], params[3]
    ax = obs[OBS.los_x_ft] + lead * obs[OBS.target_vx_fps]  # the target's position in lead_time_s,
    ay = obs[OBS.los_y_ft] + lead * obs[OBS.target_vy_fps]  # in the chaser's velocity axes, ft
    az = obs[OBS.los_z_ft] + lead * obs[OBS.target_vz_fps]
    aim = math.sqrt(ax * ax + ay * ay + az * az)
    V, m = obs[OBS.speed_fps], obs[OBS.mass_slug]
    vert = V * k_aim * (-az / aim) + G_FTPS2 * obs[OBS.cos_gamma]  # V gamma-dot_c + g cos(gamma)
    horiz = V * k_aim * (ay / aim)  # V lambda-dot_c cos(gamma)
    mu_c = math.atan2(horiz, vert)
    alpha, ft = obs[OBS.alpha_rad], obs[OBS.thrust_lbf]
    fn = obs[OBS.lift_lbf] + ft * obs[OBS.sin_alpha]  # one Newton step on (L + F_T sin a)(alpha) = m hypot
    slope = obs[OBS.qbar_area_lbf] * obs[OBS.lift_slope_per_rad] + ft * obs[OBS.cos_alpha]
    alpha_c = min(max(alpha + (m * math.hypot(vert, horiz) - fn) / slope, -0.09), 0.35)
    diag[0], diag[1] = math.degrees(alpha_c), math.degrees(mu_c)
    diag[2] = math.degrees(math.acos(min(1.0, ax / aim)))

    Bs, Bf, rhs, rates = np.empty((3, 3)), np.empty((3, 3)), np.empty(3), np.empty(3)
    stability_to_rates_trig(obs[OBS.cos_alpha], obs[OBS.sin_alpha], obs[OBS.cos_beta], obs[OBS.sin_beta], Bs)
    w = (obs[OBS.p_rps], obs[OBS.q_rps], obs[OBS.r_rps])
    err = (alpha_c - alpha, -obs[OBS.beta_rad], wrap_angle(mu_c - obs[OBS.bank_rad]))
    actual = (obs[OBS.alpha_dot_rps], obs[OBS.beta_dot_rps], obs[OBS.bank_dot_rps])
    for i in range(3):  # (alpha, beta, mu)-dot = B_s omega + d_s, eq. (19)
        rhs[i] = k_att * err[i] - (actual[i] - (Bs[i, 0] * w[0] + Bs[i, 1] * w[1] + Bs[i, 2] * w[2]))
    if not solve3(Bs, rhs, rates):
        return SINGULAR
    control_jacobian(obs, Bf)
    d = (obs[OBS.aileron_deg], obs[OBS.elevator_deg], obs[OBS.rudder_deg])
    wdot = (obs[OBS.p_dot_rps2], obs[OBS.q_dot_rps2], obs[OBS.r_dot_rps2])
    for i in range(3):  # omega-dot = B_f delta + d_f, eq. (22)
        rhs[i] = k_rate * (rates[i] - w[i]) - (wdot[i] - (Bf[i, 0] * d[0] + Bf[i, 1] * d[1] + Bf[i, 2] * d[2]))
    return OK if solve3(Bf, rhs, cmd_deg) else SINGULAR


class LeadPursuit(Law):
    """Lead pursuit guidance + dynamic-inversion autopilot (an example of a user's law)."""

    name = "lead-pursuit"
    description = "lead pursuit + two-loop dynamic inversion (examples/laws/lead_pursuit.py)"
    Params = LeadPursuitParams
    tuning_parameters = 4
    diagnostics = ("alpha_cmd_deg", "bank_cmd_deg", "lead_aim_error_deg")
    diagnostic_units = ("deg", "deg", "deg")
    step = lead_pursuit_step
