"""Validated settings of the disturbance block: steady wind, turbulence, discrete gust (SI).

Three optional sections of a scenario (issue 9): ``[wind]``, ``[turbulence]``, ``[gust]``.
Every model is frozen, rejects unknown keys and non-finite numbers, and every bad value gives
a pydantic ``ValidationError`` whose location names the field (``speed_mps``,
``turbulence.intensity``, ...). Rules that need the run (its duration and the aircraft's
speed) are in :func:`check_against_run`, which raises ``ValueError`` with the field's name.

Conventions: ``from_deg`` is meteorological (the direction the wind blows *from*, clockwise
from north); ``vertical_mps`` is positive *up*; gust and turbulence velocities are those of the
air mass in body axes (a positive ``w`` gust is air moving towards the belly, which lowers α).
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import ConfigDict, Field, field_validator, model_validator

from smigc.config_base import MAX_ALTITUDE_M, Angle, NonNegative, Positive, StrictModel, between

Seed = Annotated[int, Field(strict=True, ge=0, lt=2**52)]

F16_WINGSPAN_M = 9.144
"""The Stevens & Lewis F-16's span, b = 30 ft, used by the angular gust filters."""

MIN_SAMPLE_SPACING_M = 0.3048
"""Shortest turbulence sample spacing, m (1 ft, b/30 for the F-16): 29 samples on the shortest
scale the standard's filters model, the rotary gusts' 3b/π = 8.7 m, ten times the default's
density. The field is sampled at the c.g. of a 9 m airframe, so a finer field resolves nothing
the model represents, while the filter work grows as 1 / spacing (docs/air.md §5)."""
MAX_WIND_MPS = 100.0
"""Steady horizontal wind bound (about 200 kt, beyond any hurricane's)."""
MAX_VERTICAL_WIND_MPS = 50.0
"""Steady vertical wind bound (the strongest thunderstorm updrafts)."""
MAX_ROUGHNESS_M = 10.0
"""Log-law roughness length bound (z0 of the roughest terrain is about 3 m)."""
MAX_SIGMA_MPS = 30.0
"""Explicit turbulence intensity bound (MIL-HDBK-1797's severe sigma stays below 10 m/s)."""
MAX_SCALE_LENGTH_M = 10_000.0
"""Explicit turbulence scale length bound (the standard's lengths stay below 800 m)."""
MAX_WINGSPAN_M = 100.0
"""Span bound for the rotary gust filters."""
MAX_GUST_MPS = 50.0
"""Discrete gust amplitude bound, either sign."""
Component = Annotated[float, Field(strict=True, ge=-1e6, le=1e6, allow_inf_nan=False)]
"""A component of a direction vector (normalised; bounded so that its norm cannot overflow)."""


class WindConfig(StrictModel):
    """Steady wind in the local NED frame, optionally sheared with altitude above the ground.

    ``speed_mps`` is the horizontal speed everywhere (``shear = "none"``) or at
    ``reference_altitude_m`` (power or log law, see ``docs/air.md``). The vertical component is
    not sheared.
    """

    speed_mps: between(ge=0.0, le=MAX_WIND_MPS) = 0.0
    from_deg: Angle = 0.0
    """Refused beyond one turn either way (-360..360 deg), never normalised."""
    vertical_mps: between(ge=-MAX_VERTICAL_WIND_MPS, le=MAX_VERTICAL_WIND_MPS) = 0.0
    """Positive up (an updraft); the block reports it as ``wind_down = -vertical``."""
    shear: Literal["none", "power", "log"] = "none"
    reference_altitude_m: between(gt=0.0, le=MAX_ALTITUDE_M) = 6.096
    """Altitude at which ``speed_mps`` holds under shear: 20 ft, MIL-F-8785C's W20 height."""
    shear_exponent: between(gt=0.0, le=1.0) = 1.0 / 7.0
    """Power law W(h) = W_ref (h / h_ref)^exponent; 1/7 is the neutral-stability value."""
    roughness_length_m: between(gt=0.0, le=MAX_ROUGHNESS_M) = 0.6096
    """Log law W(h) = W_ref ln(h / z0) / ln(h_ref / z0); MIL-F-8785C: z0 = 2 ft (0.15 ft in
    flight phase C)."""
    shear_ceiling_m: between(gt=0.0, le=MAX_ALTITUDE_M) | None = None
    """Above this altitude the sheared wind stays at its value there (none: no ceiling)."""

    @model_validator(mode="after")
    def _roughness_below_reference(self):
        if self.shear == "log" and self.roughness_length_m >= self.reference_altitude_m:
            raise ValueError(
                f"roughness_length_m ({self.roughness_length_m:g} m) must be below reference_altitude_m "
                f"({self.reference_altitude_m:g} m) for the log law"
            )
        return self


class TurbulenceConfig(StrictModel):
    """Continuous turbulence: Dryden or von Kármán forming filters (MIL-F-8785C, MIL-HDBK-1797).

    Either ``intensity`` (σ and scale lengths from altitude, the standard's low-altitude
    formulas and its probability-of-exceedance table; ``"light"`` when nothing is given), or an
    explicit, altitude-independent isotropic ``sigma_mps`` with ``length_m`` (both, or neither).
    """

    model: Literal["dryden", "von-karman", "none"] = "dryden"
    intensity: Literal["light", "moderate", "severe"] | None = None
    sigma_mps: between(ge=0.0, le=MAX_SIGMA_MPS) | None = None
    length_m: between(gt=0.0, le=MAX_SCALE_LENGTH_M) | None = None
    angular: bool = True
    """The rotary gusts p_g, q_g, r_g (MIL-F-8785C 3.7.2.2)."""
    seed: Seed = 0
    wingspan_m: between(gt=0.0, le=MAX_WINGSPAN_M) = F16_WINGSPAN_M
    update_every_steps: Annotated[int, Field(strict=True, ge=1, le=10)] = 2
    """The disturbance block runs every this many plant steps, its output held in between: 2 at
    the plant's 100 Hz updates the disturbance at 50 Hz (content to 25 Hz, far above the F-16's
    rigid-body modes and the angular gusts' corner near 2 Hz)."""
    sample_spacing_m: Annotated[float, Field(gt=0.0, allow_inf_nan=False)] | None = None
    """Distance flown between two samples of the frozen turbulence field, m (none: a third of
    ``wingspan_m``, 3.05 m for the F-16: about three samples over the shortest gust scale, the
    rotary gusts' 3b/π, whatever the speed; at 152 m/s and ``update_every_steps = 2`` one sample
    an update). The forming filters are discretised exactly over it, so no airspeed change ever
    recomputes them."""

    @model_validator(mode="after")
    def _one_way_to_size(self):
        explicit = (self.sigma_mps is not None, self.length_m is not None)
        if explicit == (True, False):
            raise ValueError("length_m: required with sigma_mps (explicit turbulence needs both)")
        if explicit == (False, True):
            raise ValueError("sigma_mps: required with length_m (explicit turbulence needs both)")
        if explicit == (True, True) and self.intensity is not None:
            raise ValueError("intensity: give either intensity or sigma_mps with length_m, not both")
        return self

    @field_validator("sample_spacing_m")
    @classmethod
    def _spacing_within_the_wingspan(cls, spacing, info):
        wingspan = info.data.get("wingspan_m")
        if spacing is not None and spacing < MIN_SAMPLE_SPACING_M:
            raise ValueError(
                f"{spacing:.6g} m is below {MIN_SAMPLE_SPACING_M} m (1 ft, 29 samples on the rotary gusts' "
                "shortest scale 3b/π): the field is sampled at the aircraft's c.g., so a finer one resolves "
                "nothing more, and the filter work grows as 1 / spacing"
            )
        if spacing is not None and wingspan is not None and spacing > wingspan:
            raise ValueError(
                f"{spacing:g} m is longer than wingspan_m ({wingspan:g} m): the rotary gusts' shortest "
                "scale, 3b/π, would span less than one sample"
            )
        return spacing

    @model_validator(mode="after")
    def _default_spacing_above_the_floor(self):
        if self.sample_spacing_m is None and self.effective_spacing_m < MIN_SAMPLE_SPACING_M:
            raise ValueError(
                f"wingspan_m: {self.wingspan_m:.6g} m makes the default sample spacing (a third of it) "
                f"shorter than {MIN_SAMPLE_SPACING_M} m; give sample_spacing_m >= {MIN_SAMPLE_SPACING_M}"
            )
        return self

    @property
    def effective_spacing_m(self) -> float:
        """The frozen field's sample spacing, m (``sample_spacing_m``, or a third of the wingspan)."""
        return self.sample_spacing_m if self.sample_spacing_m is not None else self.wingspan_m / 3.0

    @property
    def effective_intensity(self) -> str | None:
        """The intensity the standard's tables are read at (None when σ and L are explicit)."""
        if self.sigma_mps is not None:
            return None
        return self.intensity or "light"


class GustConfig(StrictModel):
    """The MIL-F-8785C discrete gust, a 1−cosine in distance flown through the air.

    ``shape = "one-minus-cosine"`` (default): MIL-F-8785C 3.7.3's 1−cosine gust (MATLAB's
    Discrete Wind Gust Model is the same), v(x) = A/2 (1 − cos(π x / length_m)) for
    0 ≤ x ≤ length_m, then A held (length_m is the standard's gust length d_m).
    ``"ramp"`` is the same shape under its former name. ``shape = "one-minus-cosine-bump"``:
    the full 1−cosine bump, v(x) = A/2 (1 − cos(2π x / length_m)) for 0 ≤ x ≤ length_m, zero
    beyond (peak A at x = length_m / 2; the default up to smigc 0.5.2). x is the distance
    flown since ``start_s``. ``direction`` is a body axis or a body-axes vector (normalised; the
    amplitude carries the sign).
    """

    model_config = ConfigDict(strict=False)
    """Lax only so that a TOML list is a ``direction`` tuple: every field is strict on its own."""

    start_s: NonNegative = 0.0
    length_m: Positive = 120.0
    amplitude_mps: between(ge=-MAX_GUST_MPS, le=MAX_GUST_MPS) = 5.0
    direction: Literal["u", "v", "w"] | tuple[Component, Component, Component] = "w"
    shape: Literal["one-minus-cosine", "one-minus-cosine-bump", "ramp"] = "one-minus-cosine"

    @model_validator(mode="after")
    def _direction_not_zero(self):
        if not isinstance(self.direction, str) and math.hypot(*self.direction) == 0.0:
            raise ValueError("direction: the gust's direction vector must not be zero")
        return self

    def unit_direction(self) -> tuple[float, float, float]:
        """The gust's direction as a unit vector in body axes (x forward, y right, z down)."""
        if isinstance(self.direction, str):
            return {"u": (1.0, 0.0, 0.0), "v": (0.0, 1.0, 0.0), "w": (0.0, 0.0, 1.0)}[self.direction]
        norm = math.hypot(*self.direction)
        return tuple(c / norm for c in self.direction)


def check_against_run(
    gust: GustConfig | None,
    duration_s: float,
    airspeed_mps: float,
    *,
    wind: WindConfig | None = None,
) -> None:
    """Check the rules that depend on the run: the gust must start and end inside it.

    Parameters
    ----------
    gust : GustConfig or None
        The discrete gust (nothing to check when None).
    duration_s : float
        The run's duration, s.
    airspeed_mps : float
        The speed through the air at which the gust's length is flown (the initial airspeed), m/s.
    wind : WindConfig, optional
        With ``shear_ceiling_m``, checked to lie above ``reference_altitude_m``.

    Raises
    ------
    ValueError
        ``"gust.start_s: ..."`` or ``"gust.length_m: ..."`` (one line naming the field).
    """
    if wind is not None and wind.shear != "none" and wind.shear_ceiling_m is not None:
        if wind.shear_ceiling_m <= wind.reference_altitude_m:
            raise ValueError(
                f"wind.shear_ceiling_m: {wind.shear_ceiling_m:g} m must be above reference_altitude_m "
                f"({wind.reference_altitude_m:g} m)"
            )
    if gust is None:
        return
    if not (duration_s > 0.0 and math.isfinite(duration_s)):
        raise ValueError(f"simulation.duration_s: {duration_s:g} s must be positive and finite")
    if not (airspeed_mps > 0.0 and math.isfinite(airspeed_mps)):
        raise ValueError(f"chaser.speed_mps: {airspeed_mps:g} m/s must be positive and finite")
    if gust.start_s >= duration_s:
        raise ValueError(f"gust.start_s: {gust.start_s:g} s is not before the end of the run ({duration_s:g} s)")
    flown_m = (duration_s - gust.start_s) * airspeed_mps
    if gust.length_m > flown_m:
        raise ValueError(
            f"gust.length_m: {gust.length_m:g} m is longer than the {flown_m:.0f} m flown between start_s "
            f"({gust.start_s:g} s) and the end of the run ({duration_s:g} s) at {airspeed_mps:g} m/s"
        )
