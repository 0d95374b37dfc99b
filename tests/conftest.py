"""Shared fixtures of the F-16 tests. Golden values come from the data README (section 11.8)
or from the independent reference in ``reference_f16.py``, never from ``smigc`` itself."""

from __future__ import annotations

import os
import sys

import pytest

sys.path.insert(0, os.path.dirname(__file__))

from reference_f16 import TEXTBOOK_SPEED_MPS, TEXTBOOK_TURN_DPS  # noqa: E402


@pytest.fixture(scope="session")
def ref():
    import reference_f16

    return reference_f16


@pytest.fixture(scope="session")
def textbook_trims():
    """Wings-level textbook trims (502 ft/s, sea level) at the three c.g. positions."""
    from smigc.f16 import trim

    return {xcg: trim(TEXTBOOK_SPEED_MPS, 0.0, xcg=xcg) for xcg in (0.35, 0.30, 0.38)}


@pytest.fixture(scope="session")
def textbook_turn():
    """Textbook coordinated turn: 502 ft/s, sea level, 0.3 rad/s, xcg 0.30."""
    from smigc.f16 import trim

    return trim(TEXTBOOK_SPEED_MPS, 0.0, turn_rate_dps=TEXTBOOK_TURN_DPS, xcg=0.30)
