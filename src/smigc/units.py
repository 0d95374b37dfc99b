"""Unit conversion: the only module that knows feet, slugs and pounds.

The Stevens & Lewis model works in US customary units (ft, slug, lbf, s, rad inside the
state, deg for surfaces); users and the rest of ``smigc`` speak SI and degrees. Every
conversion between the two goes through the constants here (data README section 10).
"""

from __future__ import annotations

import math

FT_TO_M = 0.3048
M_TO_FT = 1.0 / FT_TO_M
SLUG_TO_KG = 14.5939
LBF_TO_N = 4.44822
PSF_TO_PA = 47.88024159381652
SLUGFT2_TO_KGM2 = SLUG_TO_KG * FT_TO_M**2

DEG_PER_RAD = 180.0 / math.pi
RAD_PER_DEG = math.pi / 180.0

G0_MPS2 = 32.17 * FT_TO_M
"""The model's constant gravity, 32.17 ft/s^2, in m/s^2."""


def m_to_ft(value_m):
    """Length in metres -> feet."""
    return value_m * M_TO_FT


def ft_to_m(value_ft):
    """Length in feet -> metres."""
    return value_ft * FT_TO_M


def deg_to_rad(value_deg):
    """Angle in degrees -> radians."""
    return value_deg * RAD_PER_DEG


def rad_to_deg(value_rad):
    """Angle in radians -> degrees."""
    return value_rad * DEG_PER_RAD
