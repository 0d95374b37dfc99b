"""The disturbance block's Python side: configs (SI) → parameter and state vectors (model units).

See :mod:`smigc.air.kernels` for the compiled ``air_step`` and the contract with the engine.
"""

from __future__ import annotations

import math

import numpy as np

from smigc.air import kernels as ak
from smigc.air.config import GustConfig, TurbulenceConfig, WindConfig
from smigc.air.milspec import INTENSITY_CODE, MODEL_CODE
from smigc.units import M_TO_FT

SHEAR_CODE = {"none": 0, "power": 1, "log": 2}
GUST_SHAPE_CODE = {"one-minus-cosine-bump": 0, "one-minus-cosine": 1, "ramp": 1}
_MASK64 = (1 << 64) - 1
_TURBULENCE_SALT = 0x7475726275_6C656E  # "turbulen": keeps the stream apart from sensor noise

HISTORY_CHANNELS = tuple((slot.channel, int(ak.OUT[slot.name]), slot.scale) for slot in ak.AIR_OUT.slots)
"""(history name in SI, index into ``out``, factor from model units to SI)."""


def _splitmix64(z: int) -> int:
    z = (z + 0x9E3779B97F4A7C15) & _MASK64
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & _MASK64
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & _MASK64
    return z ^ (z >> 31)


def turbulence_seed(seed: int) -> int:
    """The seed the turbulence draws use, derived from the configured one.

    A hash of ``seed`` with a salt, cut to 52 bits so that it travels exactly in the float64
    parameter vector: the same configured seed for the sensors and the turbulence then gives
    unrelated draws (the sensor noise keys ``noise_normal`` with the seed itself).
    """
    return _splitmix64(_splitmix64(int(seed) ^ _TURBULENCE_SALT)) & ((1 << 52) - 1)


def pack(
    wind: WindConfig | None,
    turbulence: TurbulenceConfig | None,
    gust: GustConfig | None,
    step_s: float,
    *,
    refresh_tolerance: float = 0.01,
) -> np.ndarray:
    """The block's parameter vector (model units) from its configs (SI).

    Parameters
    ----------
    wind, turbulence, gust : config or None
        None (or a zero wind, ``model = "none"``) switches a part off.
    step_s : float
        The interval between the block's calls, s (the discrete gust starts on it). The
        turbulence does not depend on it: its forming filters are discretised exactly over the
        turbulence config's sample spacing, in distance.
    refresh_tolerance : float
        Relative change of σ or L (checked once the altitude has moved by this fraction, floor
        100 ft) after which the filters' discrete coefficients are recomputed; 0 recomputes them
        every call.

    Returns
    -------
    ndarray of float64, shape (P_SIZE,)
    """
    if not (step_s > 0.0 and math.isfinite(step_s)):
        raise ValueError(f"step_s: {step_s} must be positive and finite")
    if not (refresh_tolerance >= 0.0 and math.isfinite(refresh_tolerance)):
        raise ValueError(f"refresh_tolerance: {refresh_tolerance} must be >= 0 and finite")
    p = np.zeros(ak.P_SIZE)
    p[ak.AIRP.step_s] = step_s
    p[ak.AIRP.refresh_tol] = refresh_tolerance
    p[ak.AIRP.shear_ceiling_ft] = math.inf
    p[ak.AIRP.shear_ref_ft] = 20.0
    if wind is not None and (wind.speed_mps != 0.0 or wind.vertical_mps != 0.0):
        to_rad = math.radians(wind.from_deg)
        speed_fps = wind.speed_mps * M_TO_FT
        p[ak.AIRP.wind_on] = 1.0
        p[ak.AIRP.wind_n_fps] = -speed_fps * math.cos(to_rad)
        p[ak.AIRP.wind_e_fps] = -speed_fps * math.sin(to_rad)
        p[ak.AIRP.wind_d_fps] = -wind.vertical_mps * M_TO_FT
        p[ak.AIRP.shear_kind] = SHEAR_CODE[wind.shear]
        p[ak.AIRP.shear_ref_ft] = wind.reference_altitude_m * M_TO_FT
        p[ak.AIRP.shear_exponent] = wind.shear_exponent
        p[ak.AIRP.shear_z0_ft] = wind.roughness_length_m * M_TO_FT
        if wind.shear_ceiling_m is not None:
            p[ak.AIRP.shear_ceiling_ft] = wind.shear_ceiling_m * M_TO_FT
    if turbulence is not None and turbulence.model != "none":
        p[ak.AIRP.turb_model] = MODEL_CODE[turbulence.model]
        intensity = turbulence.effective_intensity
        if intensity is None:
            p[ak.AIRP.turb_intensity] = 0.0
            p[ak.AIRP.turb_sigma_fps] = turbulence.sigma_mps * M_TO_FT
            p[ak.AIRP.turb_length_ft] = turbulence.length_m * M_TO_FT
        else:
            p[ak.AIRP.turb_intensity] = INTENSITY_CODE[intensity]
        p[ak.AIRP.turb_angular] = 1.0 if turbulence.angular else 0.0
        p[ak.AIRP.turb_seed] = float(turbulence_seed(turbulence.seed))
        p[ak.AIRP.wingspan_ft] = turbulence.wingspan_m * M_TO_FT
        p[ak.AIRP.spacing_ft] = turbulence.effective_spacing_m * M_TO_FT
    if gust is not None and gust.amplitude_mps != 0.0:
        p[ak.AIRP.gust_on] = 1.0
        p[ak.AIRP.gust_start_s] = gust.start_s
        p[ak.AIRP.gust_length_ft] = gust.length_m * M_TO_FT
        p[ak.AIRP.gust_amplitude_fps] = gust.amplitude_mps * M_TO_FT
        p[ak.AIR_PARAMS.span("gust_dir")] = gust.unit_direction()
        p[ak.AIRP.gust_shape] = GUST_SHAPE_CODE[gust.shape]
    p[ak.AIRP.on] = 1.0 if (p[ak.AIRP.wind_on] or p[ak.AIRP.turb_model] or p[ak.AIRP.gust_on]) else 0.0
    return p


def initial_state(air_params: np.ndarray) -> np.ndarray:
    """The block's state at the start of a run (filters to be drawn stationary at the first step).

    Returns
    -------
    ndarray of float64, shape (S_SIZE,)
    """
    air_params = np.asarray(air_params, dtype=np.float64)
    if air_params.shape != (ak.P_SIZE,):
        raise ValueError(f"air_params: expected shape ({ak.P_SIZE},), got {air_params.shape}")
    s = np.zeros(ak.S_SIZE)
    s[ak.AIRS.fresh] = 1.0
    orders = ak.chain_orders(int(air_params[ak.AIRP.turb_model]), bool(air_params[ak.AIRP.turb_angular]))
    for chain, n in enumerate(orders):
        s[ak.AIRS.chains + chain * ak.CHAIN_STRIDE + ak.CH.order] = n
    return s
