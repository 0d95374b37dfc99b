"""MIL-F-8785C / MIL-HDBK-1797 turbulence intensities σ and scale lengths L against altitude.

Compiled kernels (feet, ft/s) with a thin SI front, :func:`sigma_and_length`. Scale lengths
are in MIL-F-8785C's convention, the one both spectra in :mod:`smigc.air.kernels` use: the
lateral and vertical spectra carry L_v and L_w (MIL-HDBK-1797 writes 2 L_v and 2 L_w for the
same numbers in its von Kármán form).

- Low altitude, h ≤ 1000 ft (MIL-F-8785C 3.7.2.3, figs. 10-11; h clipped at 10 ft as in
  JSBSim): σ_w = 0.1 W20, σ_u = σ_v = σ_w / (0.177 + 0.000823 h)^0.4, L_w = h,
  L_u = L_v = h / (0.177 + 0.000823 h)^1.2, with W20 (the wind at 20 ft) 15, 30, 45 kt for
  light, moderate, severe (MIL-HDBK-1797 fig. 264).
- Medium/high altitude, h ≥ 2000 ft (MIL-F-8785C 3.7.2.1, fig. 7): σ_u = σ_v = σ_w from the
  probability-of-exceedance table (light 1e-2, moderate 1e-3, severe 1e-5), linear in
  altitude between its points; L = 1750 ft (Dryden) or 2500 ft (von Kármán) on all axes.
- 1000 < h < 2000 ft: σ and L linear in h between their values at 1000 ft and at 2000 ft
  (MATLAB's Aerospace Blockset interpolates its outputs between the same two altitudes; JSBSim
  blends σ towards the table read at the current altitude instead: docs/air.md section 3).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from smigc.stack import stack_array
from smigc.units import FT_TO_M, M_TO_FT

_CACHE = True

KT_TO_FPS = 1852.0 / 3600.0 * M_TO_FT
"""One knot in ft/s."""

INTENSITIES = ("light", "moderate", "severe")
INTENSITY_CODE = {"light": 1, "moderate": 2, "severe": 3}
"""Codes the kernels take; 0 means explicit σ and L."""
MODEL_CODE = {"none": 0, "dryden": 1, "von-karman": 2}

W20_KT = np.array([15.0, 30.0, 45.0])
"""Wind speed at 20 ft for light, moderate, severe turbulence, kt (MIL-HDBK-1797 fig. 264)."""

LOW_ALTITUDE_FT = 1000.0
HIGH_ALTITUDE_FT = 2000.0
MIN_ALTITUDE_FT = 10.0
DRYDEN_LENGTH_FT = 1750.0
VON_KARMAN_LENGTH_FT = 2500.0

POE_ALTITUDE_FT = np.array(
    [500.0, 1750.0, 3750.0, 7500.0, 15000.0, 25000.0, 35000.0, 45000.0, 55000.0, 65000.0, 75000.0, 80000.0]
)
POE_PROBABILITY = np.array([2e-1, 1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6])
POE_SIGMA_FPS = np.array(
    [
        [3.2, 2.2, 1.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [4.2, 3.6, 3.3, 1.6, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [6.6, 6.9, 7.4, 6.7, 4.6, 2.7, 0.4, 0.0, 0.0, 0.0, 0.0, 0.0],
        [8.6, 9.6, 10.6, 10.1, 8.0, 6.6, 5.0, 4.2, 2.7, 0.0, 0.0, 0.0],
        [11.8, 13.0, 16.0, 15.1, 11.6, 9.7, 8.1, 8.2, 7.9, 4.9, 3.2, 2.1],
        [15.6, 17.6, 23.0, 23.6, 22.1, 20.0, 16.0, 15.1, 12.1, 7.9, 6.2, 5.1],
        [18.7, 21.5, 28.4, 30.2, 30.7, 31.0, 25.2, 23.1, 17.5, 10.7, 8.4, 7.2],
    ]
)
"""RMS turbulence σ (ft/s) against altitude for each probability of exceedance (rows as in
:data:`POE_PROBABILITY`): MIL-F-8785C fig. 7 (= MIL-HDBK-1797 fig. 265), as tabulated in
JSBSim's ``FGWinds.cpp``. Light, moderate, severe are the rows of 1e-2, 1e-3, 1e-5."""
POE_ROW = np.array([2, 3, 5])
"""Row of :data:`POE_SIGMA_FPS` for light, moderate, severe."""


@njit(cache=_CACHE)
def poe_sigma_fps(altitude_ft, intensity_code):
    """σ (ft/s) of the medium/high-altitude model at ``altitude_ft`` (ft), intensity 1..3.

    Linear in altitude between the table's points, its end values held outside it.
    """
    row = POE_ROW[intensity_code - 1]
    alts = POE_ALTITUDE_FT
    if altitude_ft <= alts[0]:
        return POE_SIGMA_FPS[row, 0]
    n = alts.shape[0]
    if altitude_ft >= alts[n - 1]:
        return POE_SIGMA_FPS[row, n - 1]
    i = 0
    while altitude_ft > alts[i + 1]:
        i += 1
    f = (altitude_ft - alts[i]) / (alts[i + 1] - alts[i])
    return POE_SIGMA_FPS[row, i] + f * (POE_SIGMA_FPS[row, i + 1] - POE_SIGMA_FPS[row, i])


@njit(cache=_CACHE)
def _low_altitude(h_ft, intensity_code, out):
    sigma_w = 0.1 * W20_KT[intensity_code - 1] * KT_TO_FPS
    d = 0.177 + 0.000823 * h_ft
    sigma_uv = sigma_w / d**0.4
    length_uv = h_ft / d**1.2
    out[0] = sigma_uv
    out[1] = sigma_uv
    out[2] = sigma_w
    out[3] = length_uv
    out[4] = length_uv
    out[5] = h_ft


@njit(cache=_CACHE)
def _high_altitude(h_ft, intensity_code, model_code, out):
    sigma = poe_sigma_fps(h_ft, intensity_code)
    length = VON_KARMAN_LENGTH_FT if model_code == 2 else DRYDEN_LENGTH_FT
    for i in range(3):
        out[i] = sigma
        out[3 + i] = length


@njit(cache=_CACHE)
def sigma_length_fps_ft(altitude_ft, intensity_code, model_code, out):
    """σ_u, σ_v, σ_w (ft/s) and L_u, L_v, L_w (ft) at ``altitude_ft`` into ``out[0:6]``.

    Parameters
    ----------
    altitude_ft : float
        Altitude above the ground, ft (clipped below at 10 ft).
    intensity_code : int
        1 light, 2 moderate, 3 severe (:data:`INTENSITY_CODE`).
    model_code : int
        1 Dryden, 2 von Kármán (:data:`MODEL_CODE`): selects the scale length at altitude.
    out : ndarray of float64, shape (>= 6,)
        Written: σ_u, σ_v, σ_w, L_u, L_v, L_w.
    """
    h = max(altitude_ft, MIN_ALTITUDE_FT)
    if h <= LOW_ALTITUDE_FT:
        _low_altitude(h, intensity_code, out)
    elif h >= HIGH_ALTITUDE_FT:
        _high_altitude(h, intensity_code, model_code, out)
    else:
        lo = stack_array(6)
        hi = stack_array(6)
        _low_altitude(LOW_ALTITUDE_FT, intensity_code, lo)
        _high_altitude(HIGH_ALTITUDE_FT, intensity_code, model_code, hi)
        f = (h - LOW_ALTITUDE_FT) / (HIGH_ALTITUDE_FT - LOW_ALTITUDE_FT)
        for i in range(6):
            out[i] = lo[i] + f * (hi[i] - lo[i])


def sigma_and_length(
    altitude_m: float, intensity: str, model: str = "dryden"
) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """The standard's turbulence at an altitude, SI: ((σ_u, σ_v, σ_w) m/s, (L_u, L_v, L_w) m).

    Parameters
    ----------
    altitude_m : float
        Altitude above the ground, m.
    intensity : {"light", "moderate", "severe"}
    model : {"dryden", "von-karman"}
        Selects the scale length at medium/high altitude (1750 ft or 2500 ft).
    """
    if intensity not in INTENSITY_CODE:
        raise ValueError(f"intensity: unknown intensity {intensity!r} (expected one of {', '.join(INTENSITIES)})")
    if model not in ("dryden", "von-karman"):
        raise ValueError(f"model: unknown model {model!r} (expected 'dryden' or 'von-karman')")
    if not math.isfinite(altitude_m):
        raise ValueError(f"altitude_m: {altitude_m} is not finite")
    out = np.empty(6)
    sigma_length_fps_ft(altitude_m * M_TO_FT, INTENSITY_CODE[intensity], MODEL_CODE[model], out)
    sig = tuple(float(v * FT_TO_M) for v in out[:3])
    length = tuple(float(v * FT_TO_M) for v in out[3:])
    return sig, length
