"""The base of every validated settings model (scenario sections, the air block's sections)."""

from __future__ import annotations

from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field

Finite = Annotated[float, Field(strict=True, allow_inf_nan=False)]
"""A finite number. ``strict``: a quoted ``"0.01"`` is text, not a number (ints are fine)."""
Positive = Annotated[float, Field(strict=True, gt=0.0, allow_inf_nan=False)]
NonNegative = Annotated[float, Field(strict=True, ge=0.0, allow_inf_nan=False)]

MAX_ANGLE_DEG = 360.0
Angle = Annotated[float, Field(strict=True, ge=-MAX_ANGLE_DEG, le=MAX_ANGLE_DEG, allow_inf_nan=False)]
"""A direction (heading, bearing, wind direction), deg: within one turn either way, so that
both -180..180 and 0..360 are accepted and nothing is normalised behind the user's back."""
MAX_DISTANCE_M = 1.0e6
Position = Annotated[float, Field(strict=True, ge=-MAX_DISTANCE_M, le=MAX_DISTANCE_M, allow_inf_nan=False)]
"""A horizontal position on the flat earth, m: within 1,000 km of the origin."""
MAX_ALTITUDE_M = 15240.0
"""The top of the F-16's thrust tables (50,000 ft); altitudes and heights are bounded by it."""


def between(*, gt: float | None = None, ge: float | None = None, lt: float | None = None, le: float | None = None):
    """A finite number within these bounds (``strict``, like :data:`Finite`)."""
    return Annotated[float, Field(strict=True, allow_inf_nan=False, gt=gt, ge=ge, lt=lt, le=le)]


class _Strict(BaseModel):
    """Frozen, unknown keys rejected, every value strictly what it is: ``"30"`` or ``true`` is
    not a number, ``7.0`` or ``"7"`` not an integer, ``1`` or ``"yes"`` not a boolean (an int is
    a number). A field that must accept a TOML list for a tuple says ``strict=False`` itself."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)
