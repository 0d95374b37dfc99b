"""Range keeper: dynamic inversion of the speed equation through the throttle (method.md).

Common to every law: the engine runs it after the law, on the same observation. The
chaser's speed command follows a braking profile on the range error so that the F-16's weak
idle deceleration (about 1-1.6 m/s^2) never carries it into the target.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from smigc import units
from smigc.f16 import kernels
from smigc.f16.numerics import INLINE
from smigc.laws.observation import OBS
from smigc.layouts import Layout, Slot

_CACHE = True


PARAMS = Layout(
    "RangeKeeperParams",
    (
        Slot("desired_range_ft", "ft", "R_d"),
        Slot("range_gain_per_s", "1/s", "k_R"),
        Slot("speed_gain_per_s", "1/s", "k_V"),
        Slot("braking_decel_fps2", "ft/s^2", "a_d of the braking profile sqrt(2 a_d |e|)"),
        Slot("min_delta_speed_fps", "ft/s", "lower limit of the speed offset from the target's"),
        Slot("max_delta_speed_fps", "ft/s", "upper limit of the speed offset from the target's"),
    ),
    "the range keeper's parameters (:func:`range_keeper_throttle`'s arguments after obs)",
)
RK = PARAMS.index


@dataclass(frozen=True)
class RangeKeeper:
    """Parameters of the range keeper (SI).

    desired_range_m: R_d. range_gain_per_s: k_R. speed_gain_per_s: k_V.
    braking_decel_mps2: a_d of the braking profile sqrt(2 a_d |e|).
    min_delta_speed_mps, max_delta_speed_mps: limits of the speed offset from the target's.
    """

    desired_range_m: float = 200.0
    range_gain_per_s: float = 0.1
    speed_gain_per_s: float = 0.5
    braking_decel_mps2: float = 0.8
    min_delta_speed_mps: float = -40.0
    max_delta_speed_mps: float = 60.0

    tuning_parameters = 0

    def pack(self) -> np.ndarray:
        """The block's parameter vector :data:`PARAMS` (model units: ft, ft/s, ft/s^2)."""
        return PARAMS.pack(
            {
                "desired_range_ft": units.m_to_ft(self.desired_range_m),
                "range_gain_per_s": self.range_gain_per_s,
                "speed_gain_per_s": self.speed_gain_per_s,
                "braking_decel_fps2": units.m_to_ft(self.braking_decel_mps2),
                "min_delta_speed_fps": units.m_to_ft(self.min_delta_speed_mps),
                "max_delta_speed_fps": units.m_to_ft(self.max_delta_speed_mps),
            }
        )


@njit(cache=_CACHE)
def throttle_for_thrust(thrust_req, alt, mach, T):
    """Throttle 0..1 whose steady engine power gives ``thrust_req`` lbf (thrust tables inverted)."""
    t_idle, t_mil, t_max = kernels.thrust_levels(alt, mach, T)
    if thrust_req <= t_mil:
        power = 50.0 * (thrust_req - t_idle) / (t_mil - t_idle)
        power = max(power, 0.0)
    else:
        power = 50.0 + 50.0 * (thrust_req - t_mil) / (t_max - t_mil)
        power = min(power, 100.0)
    if power <= 64.94 * 0.77:
        throttle = power / 64.94
    else:
        throttle = (power + 117.38) / 217.38
    return min(max(throttle, 0.0), 1.0)


@njit(cache=_CACHE, **INLINE)
def range_keeper_throttle(obs, rd, k_r, k_v, a_d, dv_min, dv_max, T):
    """Throttle command from the range error (method.md, range keeping); model units.

    e = R - R_d; dV = sign(e) min(k_R |e|, sqrt(2 a_d |e|)) in [dv_min, dv_max];
    V_c = (v_target . R_hat) + dV; Vdot_c = k_V (V_c - V);
    F_T = (m Vdot_c + D + m g sin(gamma)) / (cos(alpha) cos(beta)).
    """
    e = obs[OBS.range_ft] - rd
    ae = abs(e)
    dv = min(k_r * ae, math.sqrt(2.0 * a_d * ae))
    if e < 0.0:
        dv = -dv
    dv = min(max(dv, dv_min), dv_max)
    v_cmd = obs[OBS.target_speed_along_los_fps] + dv
    vdot_cmd = k_v * (v_cmd - obs[OBS.speed_fps])
    m = kernels.MASS_SLUG
    thrust_req = (m * vdot_cmd + obs[OBS.drag_lbf] + m * kernels.G_FTPS2 * obs[OBS.sin_gamma]) / (
        obs[OBS.cos_alpha] * obs[OBS.cos_beta]
    )
    return throttle_for_thrust(thrust_req, obs[OBS.altitude_ft], obs[OBS.mach], T)


@njit(cache=_CACHE, **INLINE)
def throttle_command(obs, RP, T):
    """The block's step: :func:`range_keeper_throttle` with the parameters ``RP`` (:data:`PARAMS`)."""
    return range_keeper_throttle(
        obs,
        RP[RK.desired_range_ft],
        RP[RK.range_gain_per_s],
        RP[RK.speed_gain_per_s],
        RP[RK.braking_decel_fps2],
        RP[RK.min_delta_speed_fps],
        RP[RK.max_delta_speed_fps],
        T,
    )
