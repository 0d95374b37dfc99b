"""Target aircraft: point mass at constant speed with a scheduled turn rate.

Kinds: ``straight`` (constant heading and flight-path angle), ``turn`` (constant turn rate,
positive right, from ``start_s``) and ``weave`` (turn rate
``turn_rate_dps * sin(2 pi (t - start_s) / period_s)`` from ``start_s``).
"""

from __future__ import annotations

import math

from numba import njit

from smigc.f16.numerics import INLINE
from smigc.layouts import Layout, Slot

MANEUVER_KINDS = ("straight", "turn", "weave")

STATE = Layout(
    "TargetState",
    (
        Slot("north_ft", "ft", "target position, north"),
        Slot("east_ft", "ft", "target position, east"),
        Slot("altitude_ft", "ft", "target altitude"),
        Slot("heading_rad", "rad", "target heading (flight-path azimuth)"),
    ),
    "the target's state",
)

PARAMS = Layout(
    "TargetParams",
    (
        Slot("speed_fps", "ft/s", "target speed (constant)"),
        Slot("flight_path_rad", "rad", "target flight-path angle (constant)"),
        Slot("kind", "-", "manoeuvre, an index into MANEUVER_KINDS"),
        Slot("turn_rate_rps", "rad/s", "turn rate (turn) or its amplitude (weave), positive right"),
        Slot("start_s", "s", "time the manoeuvre starts"),
        Slot("period_s", "s", "period of the weave"),
    ),
    "the target's parameters",
)

_CACHE = True


@njit(cache=_CACHE, **INLINE)
def target_turn_rate(kind, turn_rate, start_s, period_s, t, active):
    """Target heading rate (rad/s) at time ``t`` s; ``kind`` indexes ``MANEUVER_KINDS``.

    ``active`` says whether the manoeuvre has started; the integrator decides it once per
    step (at the step's midpoint) so that a turn starting on a step boundary is exact.
    """
    if kind == 0 or not active:
        return 0.0
    if kind == 1:
        return turn_rate
    return turn_rate * math.sin(2.0 * math.pi * (t - start_s) / period_s)


@njit(cache=_CACHE, **INLINE)
def target_derivative(
    cos_heading, sin_heading, speed_horizontal, speed_vertical, kind, turn_rate, start_s, period_s, t, active, out
):
    """d/dt of the target state (north, east, altitude, heading) into ``out``.

    ``cos_heading``, ``sin_heading`` are those of the state's heading (the integrator reuses
    them between stages that share it); ``speed_horizontal`` = V cos(gamma) and
    ``speed_vertical`` = V sin(gamma) in the state's length unit per second (the flight-path
    angle is constant, so they are evaluated once per run); angles in rad.
    """
    out[0] = speed_horizontal * cos_heading
    out[1] = speed_horizontal * sin_heading
    out[2] = speed_vertical
    out[3] = target_turn_rate(kind, turn_rate, start_s, period_s, t, active)
