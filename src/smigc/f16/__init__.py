"""The Stevens & Lewis F-16: 13-state model, SI plant, actuators, trim and linearisation."""

from smigc.f16.actuators import ActuatorModel
from smigc.f16.linearize import Linearization, linearize
from smigc.f16.model import CONTROL_NAMES, STATE_NAMES, stevens_lewis_xdot
from smigc.f16.plant import Derived, PlantState, derived
from smigc.f16.trim import TrimResult, trim, trim_level, trim_turn

__all__ = [
    "CONTROL_NAMES",
    "STATE_NAMES",
    "ActuatorModel",
    "Derived",
    "Linearization",
    "PlantState",
    "TrimResult",
    "derived",
    "linearize",
    "stevens_lewis_xdot",
    "trim",
    "trim_level",
    "trim_turn",
]
