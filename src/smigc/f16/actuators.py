"""Surface actuators: first-order lags with rate and position limits (data README 8).

Order of the three surfaces everywhere in the compiled layer: elevator, aileron, rudder
(the model's control order after the throttle). Deflections in deg, rates in deg/s.
The engine's own power lag lives in the model; the throttle has no actuator.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from smigc.f16.numerics import INLINE

BANDWIDTH_RPS = 20.2
RATE_LIMIT_DPS = np.array([60.0, 80.0, 120.0])
POSITION_LIMIT_DEG = np.array([25.0, 21.5, 30.0])
RATE_LIMIT_DPS.setflags(write=False)
POSITION_LIMIT_DEG.setflags(write=False)
SURFACES = ("elevator", "aileron", "rudder")

_CACHE = True


@njit(cache=_CACHE, **INLINE)
def clip(value, lo, hi):
    """``value`` held inside [lo, hi]."""
    if value < lo:
        return lo
    if value > hi:
        return hi
    return value


@njit(cache=_CACHE, **INLINE)
def actuator_rate(delta, cmd, bandwidth, rate_limit, position_limit):
    """d(delta)/dt in deg/s of one surface at ``delta`` deg chasing command ``cmd`` deg.

    The command is first held inside the position limit, so a lag that starts inside the
    limits never leaves them; the rate is then clipped to +-``rate_limit``.
    """
    target = clip(cmd, -position_limit, position_limit)
    return clip(bandwidth * (target - delta), -rate_limit, rate_limit)


@dataclass(frozen=True)
class ActuatorModel:
    """Actuator settings, evaluated from Python (e.g. to study a surface's response).

    With ``enabled=False`` surfaces follow the clipped command at once. The engagement
    engine flies this module's constants (the defaults here); a scenario switches its
    actuators on or off with ``simulation.actuators``.
    """

    enabled: bool = True
    bandwidth_rps: float = BANDWIDTH_RPS
    rate_limit_dps: tuple[float, float, float] = (60.0, 80.0, 120.0)
    position_limit_deg: tuple[float, float, float] = (25.0, 21.5, 30.0)

    def rates(self, delta_deg, cmd_deg) -> np.ndarray:
        """Surface rates (deg/s) for positions and commands (elevator, aileron, rudder), deg."""
        delta = np.asarray(delta_deg, dtype=float)
        cmd = np.asarray(cmd_deg, dtype=float)
        if delta.shape != (3,) or cmd.shape != (3,):
            raise ValueError("delta_deg and cmd_deg must each hold (elevator, aileron, rudder)")
        return np.array(
            [
                actuator_rate(delta[i], cmd[i], self.bandwidth_rps, self.rate_limit_dps[i], self.position_limit_deg[i])
                for i in range(3)
            ]
        )
