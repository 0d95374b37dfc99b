"""The base of every validated settings model (scenario sections, the air block's sections, laws'
parameters), and its errors as lines a user can act on.

Validation errors as lines a user can act on: what a field takes, and the value given.

pydantic says "Input should be greater than 0"; a user needs "must be > 0; got -3", and one
line for a field that takes either of two kinds of value instead of one line per kind (with
pydantic's internal names of the kinds). Scenario sections and laws' parameters share this.
"""

from __future__ import annotations

import re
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


class StrictModel(BaseModel):
    """Frozen, unknown keys rejected, every value strictly what it is: ``"30"`` or ``true`` is
    not a number, ``7.0`` or ``"7"`` not an integer, ``1`` or ``"yes"`` not a boolean (an int is
    a number). A field that must accept a TOML list for a tuple says ``strict=False`` itself."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)


_BOUNDS = {
    "greater_than": (">", "gt"),
    "greater_than_equal": (">=", "ge"),
    "less_than": ("<", "lt"),
    "less_than_equal": ("<=", "le"),
}
_VALUE_ERROR = "Value error, "


def unknown_key_text(valid: list[str], where: str, key: str) -> str:
    """Why ``key`` is not valid in the table ``where``: its valid keys, and the nearest one."""
    import difflib

    msg = f"unknown key; valid keys of {where}: {', '.join(valid)}"
    near = difflib.get_close_matches(str(key), valid, n=1, cutoff=0.5)
    if near:
        msg += f" (did you mean `{near[0]}`?)"
    return msg


def show_value(value) -> str:
    """A value as a user wrote it: numbers to at most 6 significant digits, text quoted, TOML booleans."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value) if abs(value) < 10**15 else f"{value:.6g}"
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(show_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k} = {show_value(v)}" for k, v in value.items()) + "}"
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def error_text(err: dict) -> str:
    """The message of one pydantic error (its location aside), echoing the value given where it helps."""
    kind, msg, ctx = err["type"], err["msg"], err.get("ctx") or {}
    if kind in _BOUNDS and _BOUNDS[kind][1] in ctx:
        op, key = _BOUNDS[kind]
        return f"must be {op} {show_value(ctx[key])}; got {show_value(err.get('input'))}"
    if kind == "literal_error" and "expected" in ctx:
        return f"must be {ctx['expected']}; got {show_value(err.get('input'))}"
    if kind == "missing":
        return "missing"
    if kind == "finite_number":
        return f"must be a finite number; got {show_value(err.get('input'))}"
    if kind in ("model_type", "model_attributes_type", "dict_type"):
        return f"must be a table; got {show_value(err.get('input'))}"
    if kind == "too_long" and "max_length" in ctx:
        return f"takes at most {ctx['max_length']} values; got {show_value(err.get('input'))}"
    if kind == "too_short" and "min_length" in ctx:
        return f"takes at least {ctx['min_length']} values; got {show_value(err.get('input'))}"
    return msg[len(_VALUE_ERROR) :] if msg.startswith(_VALUE_ERROR) else msg


_TUPLE_TAG = re.compile(r"tuple\[(.*)\]")


def _is_member_tag(part) -> bool:
    """Whether a location part is pydantic's name of one kind of a union (``literal['u','v','w']``)."""
    return isinstance(part, str) and "[" in part


def _member_text(tag: str, errors: list[dict]) -> str:
    """What one kind of a union takes, in words."""
    for err in errors:
        if err["type"] == "literal_error" and "expected" in (err.get("ctx") or {}):
            return err["ctx"]["expected"]
    match = _TUPLE_TAG.fullmatch(tag)
    if match:
        items = [t.strip() for t in match.group(1).split(",")]
        if all(t in ("float", "int") for t in items):
            return f"a list of {len(items)} numbers"
    return tag


def merge_union_errors(errors: list[dict], expected: dict[tuple, str] | None = None) -> list[dict]:
    """One error for each field whose value fits none of the kinds it may take.

    pydantic reports a union field once per kind (``gust.direction.literal['u','v','w']: ...;
    gust.direction.tuple[float, float, float]: ...``). They become one error at the field,
    whose message says what the field takes (``expected[loc]`` when given, else the kinds in
    words) and the value given. Other errors pass unchanged, in order.
    """
    out: list[dict] = []
    groups: dict[tuple, list[tuple[str, dict]]] = {}
    for err in errors:
        loc = tuple(err["loc"])
        cut = next((i for i, part in enumerate(loc) if _is_member_tag(part)), None)
        if cut is None:
            out.append(err)
            continue
        field = loc[:cut]
        if field not in groups:
            groups[field] = []
            out.append({"loc": field, "type": "union_merged", "msg": "", "input": None})
        groups[field].append((loc[cut], err))
    for merged in out:
        if merged["type"] != "union_merged":
            continue
        members = groups[merged["loc"]]
        whole = min(members, key=lambda m: len(m[1]["loc"]))[1]  # the error at the kind itself holds the value
        if expected and merged["loc"] in expected:
            takes = expected[merged["loc"]]
        else:
            tags = list(dict.fromkeys(tag for tag, _ in members))
            texts = [_member_text(tag, [e for t, e in members if t == tag]) for tag in tags]
            takes = " or ".join(texts)
        given = whole.get("input")
        merged["msg"] = f"{takes}; got {show_value(given)}"
        if isinstance(given, (list, tuple)):  # the list form was meant: say what is wrong in it
            field_depth = len(merged["loc"]) + 1
            inner = [e for _, e in members if len(e["loc"]) > field_depth]
            if inner:
                where = inner[0]["loc"][field_depth]
                what = f"element {where}" if isinstance(where, int) else str(where)
                merged["msg"] += f" ({what}: {error_text(inner[0])})"
        merged["input"] = given
    return out
