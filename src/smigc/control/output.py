"""The command a law returns from its Python ``step``."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class ControlOutput:
    """Surface commands in deg (before the actuators' limits) and law-specific diagnostics.

    diagnostics: sigma (eq. 17) for SMIGC; (alpha_c, beta_c, mu_c) in rad for PPG/DI.
    """

    aileron_deg: float
    elevator_deg: float
    rudder_deg: float
    diagnostics: tuple[float, ...] = ()
