"""The SI-facing F-16 plant: a named state and the derived quantities the controllers use.

This is the boundary between the user's units (m, m/s, deg, N) and the model's (ft, ft/s,
rad, lbf): :meth:`PlantState.to_model` and :meth:`PlantState.from_model` are the only
conversions of a plant state, and :func:`derived` reports forces and angles in SI/deg.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from smigc import frames, units
from smigc.f16 import control_derivatives as derivatives
from smigc.f16 import kernels
from smigc.f16.model import check_xcg
from smigc.f16.tables import packed_tables


@dataclass(frozen=True)
class PlantState:
    """F-16 state in SI and degrees. Position NED (altitude up), attitude as Euler angles."""

    north_m: float
    east_m: float
    altitude_m: float
    speed_mps: float
    alpha_deg: float
    beta_deg: float
    roll_deg: float
    pitch_deg: float
    yaw_deg: float
    p_dps: float = 0.0
    q_dps: float = 0.0
    r_dps: float = 0.0
    power_pct: float = 0.0

    def to_model(self) -> np.ndarray:
        """The model's 13-state vector (ft, ft/s, rad, rad/s, %)."""
        d2r = units.RAD_PER_DEG
        return np.array(
            [
                units.m_to_ft(self.speed_mps),
                self.alpha_deg * d2r,
                self.beta_deg * d2r,
                self.roll_deg * d2r,
                self.pitch_deg * d2r,
                self.yaw_deg * d2r,
                self.p_dps * d2r,
                self.q_dps * d2r,
                self.r_dps * d2r,
                units.m_to_ft(self.north_m),
                units.m_to_ft(self.east_m),
                units.m_to_ft(self.altitude_m),
                self.power_pct,
            ]
        )

    @classmethod
    def from_model(cls, x) -> PlantState:
        """Build from the model's 13-state vector."""
        x = np.asarray(x, dtype=float)
        if x.shape != (13,):
            raise ValueError(f"a model state has 13 entries, got shape {x.shape}")
        r2d = units.DEG_PER_RAD
        return cls(
            north_m=units.ft_to_m(x[9]),
            east_m=units.ft_to_m(x[10]),
            altitude_m=units.ft_to_m(x[11]),
            speed_mps=units.ft_to_m(x[0]),
            alpha_deg=x[1] * r2d,
            beta_deg=x[2] * r2d,
            roll_deg=x[3] * r2d,
            pitch_deg=x[4] * r2d,
            yaw_deg=x[5] * r2d,
            p_dps=x[6] * r2d,
            q_dps=x[7] * r2d,
            r_dps=x[8] * r2d,
            power_pct=float(x[12]),
        )


@dataclass(frozen=True)
class Derived:
    """Quantities derived from a state and surface positions (SI, deg, deg/s)."""

    mach: float
    dynamic_pressure_pa: float
    lift_n: float
    drag_n: float
    side_force_n: float
    thrust_n: float
    lift_coefficient: float
    lift_curve_slope_per_rad: float
    gamma_deg: float
    heading_deg: float
    mu_deg: float
    gamma_rate_dps: float
    heading_rate_dps: float
    mu_rate_dps: float
    load_factor_g: float
    control_jacobian: np.ndarray
    """d(p, q, r)-dot / d(aileron, elevator, rudder): rad/s^2 per deg, rows p, q, r."""


def derived(
    state: PlantState,
    *,
    elevator_deg: float,
    aileron_deg: float,
    rudder_deg: float,
    throttle: float,
    xcg: float = 0.35,
    tables: str = "textbook",
) -> Derived:
    """Air data, wind-axis forces and angles, their rates and the control Jacobian.

    Lift, drag and side force are the aerodynamic forces in wind axes (thrust excluded);
    the load factor is (lift + thrust sin(alpha)) / weight, the normal force the
    guidance laws command (method.md eq. 9).
    """
    xcg = check_xcg(xcg)
    T = packed_tables(tables)
    x = state.to_model()
    if not np.isfinite(x).all() or x[0] <= 0.0:
        raise ValueError("state must be finite with speed_mps > 0")
    u = np.array([throttle, elevator_deg, aileron_deg, rudder_deg], dtype=float)
    if not np.isfinite(u).all():
        raise ValueError(f"controls must be finite: throttle, elevator_deg, aileron_deg, rudder_deg = {u.tolist()}")
    xd = np.empty(13)
    qbar, mach, thrust, cx, cy, cz = kernels.xdot(x, u, xcg, T, xd)
    alpha, beta = x[1], x[2]
    ca, sa, cb, sb = math.cos(alpha), math.sin(alpha), math.cos(beta), math.sin(beta)
    lift, drag, side, load_factor = derivatives.wind_axis_forces(
        qbar, thrust, cx, cy, cz, ca, sa, cb, sb, kernels.MASS_SLUG
    )
    cla = derivatives.lift_curve_slope(x[0], alpha, beta, x[7], elevator_deg, T)
    gamma, lam, mu, gdot, ldot_cg, mudot = frames.wind_axis_angles(x, xd)[:6]
    B = np.empty(9)
    derivatives.moment_control_jacobian(x, elevator_deg, xcg, T, B, 0)
    B = B.reshape(3, 3)
    r2d = units.DEG_PER_RAD
    return Derived(
        mach=float(mach),
        dynamic_pressure_pa=qbar * units.PSF_TO_PA,
        lift_n=lift * units.LBF_TO_N,
        drag_n=drag * units.LBF_TO_N,
        side_force_n=side * units.LBF_TO_N,
        thrust_n=thrust * units.LBF_TO_N,
        lift_coefficient=-cz * ca + cx * sa,
        lift_curve_slope_per_rad=float(cla),
        gamma_deg=gamma * r2d,
        heading_deg=lam * r2d,
        mu_deg=mu * r2d,
        gamma_rate_dps=gdot * r2d,
        heading_rate_dps=ldot_cg / math.cos(gamma) * r2d,
        mu_rate_dps=mudot * r2d,
        load_factor_g=load_factor,
        control_jacobian=B,
    )
