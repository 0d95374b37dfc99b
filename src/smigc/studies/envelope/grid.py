"""The envelope's grid: axes over dotted scenario paths, the base scenario and its overrides, the cells.

A **cell** is one point of the grid: the base scenario with each axis's dotted path set to
that cell's value (the same paths ``[dispersions]`` use, ``controller.<law>.<param>``
included). Every cell is flown by every law. On the grid ``geometry.los_bearing_deg`` is
measured from the chaser's heading (bearing 0 is on the nose, 90 is off the right wing),
unlike in ``[dispersions]``, where it is from north.
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from smigc.config_base import MAX_ANGLE_DEG
from smigc.scenario import Scenario
from smigc.studies.dispersions import set_path

PARQUET_FILE = "envelope.parquet"


SUMMARY_FILE = "summary.json"


BIG_GRID_CELLS = 2000
"""Grids with more cells than this run in chunks through :mod:`smigc.studies.montecarlo`."""


DEFAULT_CHUNK_CELLS = 100
"""Cells per chunk (each chunk flies them with every law)."""


MAX_AXES = 2


MAX_CELLS = 1_000_000
"""Most cells in one envelope (a million cells of 90 s are days on two cores)."""


BEARING_PATH = "geometry.los_bearing_deg"


ELEVATION_PATH = "geometry.los_elevation_deg"


DEFAULT_BEARING = "0:180:15"


DEFAULT_ELEVATION = "-60:60:15"


DEFAULT_LAWS = ("ppg-di", "smigc")


DEFAULT_SETUP = {
    "chaser.altitude_m": 4000.0,
    "chaser.speed_mps": 154.0,
    "geometry.range_m": 3000.0,
    "target.maneuver.kind": "straight",
    "simulation.duration_s": 90.0,
}
"""The envelope's default base (issue 8): the paper's engagement with a straight target at
3 km, the chaser at 4,000 m and 154 m/s, 90 s. Off the grid's axes the LOS keeps the paper's
initial bearing and elevation."""


def describe_default_setup(base: Scenario) -> str:
    """How figures and the summary name the default setup (with ``--range-m``/``--duration-s`` applied)."""
    rng, _, _ = base.initial_geometry()
    return (
        f"paper, envelope default setup: straight target at {rng / 1000:g} km, chaser at "
        f"{base.chaser.altitude_m:g} m and {base.chaser.speed_mps:g} m/s, {base.simulation.duration_s:g} s"
    )


@dataclass(frozen=True)
class Axis:
    """One grid axis: a dotted scenario path and its values, in order.

    ``values`` are floats, or strings for a text field (``target.maneuver.kind``).
    """

    path: str
    values: tuple

    def __post_init__(self):
        if not self.values:
            raise ValueError(f"axis {self.path}: no values")

    @property
    def numeric(self) -> bool:
        """True when every value is a number."""
        return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in self.values)

    def to_dict(self) -> dict:
        return {"path": self.path, "values": list(self.values)}


def _axis_error(label: str, text: str) -> ValueError:
    return ValueError(f"{label}: {text}")


def _float(text: str, label: str, what: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise _axis_error(label, f"{what} {text.strip()!r} is not a number") from None
    if not math.isfinite(value):
        raise _axis_error(label, f"{what} must be finite, got {text.strip()!r}")
    return value


def range_values(start: float, stop: float, step: float, label: str = "axis") -> tuple[float, ...]:
    """``start, start + step, ...`` up to ``stop`` inclusive (within rounding).

    Values are ``start + i * step`` rounded to 10 decimals, so that ``0:1:0.1`` ends at
    exactly 1.0 and holds no 0.30000000000000004.
    """
    if step <= 0.0:
        raise _axis_error(label, f"step must be > 0, got {step:g}")
    if start > stop:
        raise _axis_error(label, f"start {start:g} is greater than stop {stop:g}")
    count = (stop - start) / step + 1e-9
    if not count < 1_000_000:  # (also infinite or NaN: a span or a step beyond the floats)
        raise _axis_error(label, f"{count:.6g} values from {start:g} to {stop:g} by {step:g}; at most 1,000,000")
    n = math.floor(count) + 1
    values = [round(start + i * step, 10) for i in range(n)]
    if abs(values[-1] - stop) <= 1e-9 * max(1.0, abs(stop)):
        values[-1] = float(stop)
    return tuple(values)


def parse_values(spec: str, label: str) -> tuple:
    """Values of ``start:stop:step`` or ``v1,v2,...`` (numbers, or text for a text field)."""
    spec = spec.strip()
    if not spec:
        raise _axis_error(label, "empty list of values (expected start:stop:step or v1,v2,...)")
    if ":" in spec:
        parts = spec.split(":")
        if len(parts) != 3:
            raise _axis_error(label, f"expected start:stop:step, got {spec!r}")
        start, stop, step = (_float(p, label, w) for p, w in zip(parts, ("start", "stop", "step"), strict=True))
        return range_values(start, stop, step, label)
    items = [item.strip() for item in spec.split(",")]
    if not any(items):
        raise _axis_error(label, "empty list of values (expected start:stop:step or v1,v2,...)")
    if not all(items):
        raise _axis_error(label, f"empty value in the list {spec!r}")
    values = []
    for item in items:
        try:
            number = float(item)
        except ValueError:
            values.append(item)
            continue
        if not math.isfinite(number):
            raise _axis_error(label, f"value {item!r} must be finite")
        values.append(number)
    if len(set(values)) != len(values):
        raise _axis_error(label, f"a value is listed twice in {spec!r}")
    return tuple(values)


def canonical_path(path: str) -> str:
    """``controller.ppg_di.x`` -> ``controller.ppg-di.x`` (the spelling scenarios store)."""
    from smigc.laws.registry import canonical_name

    parts = path.split(".")
    if len(parts) >= 2 and parts[0] == "controller":
        parts[1] = canonical_name(parts[1])
    return ".".join(parts)


def check_path(path: str, label: str) -> str:
    """The canonical path, or ``ValueError`` naming the axis when no scenario field has it."""
    from smigc.studies.dispersions import field_exists

    if not path:
        raise _axis_error(label, "no path (expected PATH=start:stop:step or PATH=v1,v2,...)")
    if path == "controller.kind":
        raise _axis_error(label, "the law is not an axis; name the laws with --controllers")
    if path == "name" or not field_exists(path):
        raise _axis_error(label, f"no such scenario parameter {path!r} (the dotted paths [dispersions] use)")
    return canonical_path(path)


def parse_axis(text: str, label: str | None = None) -> Axis:
    """``PATH=start:stop:step`` or ``PATH=v1,v2,...`` -> :class:`Axis` (path checked, values not yet)."""
    path, sep, spec = text.partition("=")
    path = path.strip()
    label = label or f"--axis {path or text}"
    if not sep:
        raise _axis_error(label, f"expected PATH=start:stop:step or PATH=v1,v2,..., got {text!r}")
    path = check_path(path, label)
    return Axis(path, parse_values(spec, label))


def axes_from(axes) -> list[Axis]:
    """Axes from :class:`Axis` objects, ``"PATH=spec"`` strings or a ``{path: values | spec}`` mapping."""
    if isinstance(axes, (Axis, str)):
        axes = [axes]
    out: list[Axis] = []
    if isinstance(axes, Mapping):
        for path, values in axes.items():
            if isinstance(values, str):
                out.append(parse_axis(f"{path}={values}"))
            else:
                label = f"axis {path}"
                out.append(Axis(check_path(str(path), label), _checked_list(values, label)))
    else:
        for a in axes:
            if isinstance(a, Axis):
                out.append(Axis(check_path(a.path, f"axis {a.path}"), _checked_list(a.values, f"axis {a.path}")))
            elif isinstance(a, str):
                out.append(parse_axis(a))
            else:
                raise ValueError(f"an axis is an Axis, 'PATH=spec' or a {{path: values}} mapping, got {a!r}")
    if not out:
        raise ValueError("no axis: give one or two (e.g. --bearing 0:180:15 --elevation -60:60:15)")
    if len(out) > MAX_AXES:
        raise ValueError(
            f"{len(out)} axes ({', '.join(a.path for a in out)}): at most {MAX_AXES} (the third is "
            f"{out[MAX_AXES].path})"
        )
    seen = set()
    for a in out:
        if a.path in seen:
            raise ValueError(f"axis {a.path}: given twice")
        seen.add(a.path)
    return out


def _checked_list(values, label: str) -> tuple:
    values = tuple(values)
    if not values:
        raise _axis_error(label, "empty list of values")
    out = []
    for v in values:
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            if not math.isfinite(v):
                raise _axis_error(label, f"value {v!r} must be finite")
            out.append(float(v))
        else:
            out.append(v)
    return tuple(out)


def default_base() -> Scenario:
    """The envelope's default base: :data:`DEFAULT_SETUP` applied to the paper's engagement."""
    from smigc.scenario import load_scenario

    paper = load_scenario("paper")
    _, bearing, elevation = paper.initial_geometry()
    setup = dict(DEFAULT_SETUP)
    setup.setdefault("geometry.los_bearing_deg", round(bearing, 6))
    setup.setdefault("geometry.los_elevation_deg", round(elevation, 6))
    return _with(paper, setup, source="envelope default setup")


def load_base(spec: str | Path | Scenario = "paper") -> tuple[Scenario, str]:
    """(base scenario, how the summary describes it): ``"paper"`` is the default setup."""
    from smigc.scenario import load_scenario

    if isinstance(spec, Scenario):
        return spec, f"scenario {spec.name!r}"
    if str(spec) == "paper":
        return default_base(), "paper"
    scenario = load_scenario(spec)
    return scenario, f"{spec} as written"


def _with(base: Scenario, values: Mapping[str, object], *, source: str) -> Scenario:
    """``base`` with each dotted path set; the bearing from the chaser's heading."""
    from smigc.scenario import scenario_from_dict

    data = base.model_dump(mode="python")
    for path, value in values.items():
        if path != BEARING_PATH:
            set_path(data, path, value)
    if BEARING_PATH in values:
        heading = data["chaser"]["heading_deg"]
        bearing = round(heading + float(values[BEARING_PATH]), 10)
        if abs(bearing) > MAX_ANGLE_DEG:  # (exact: the same direction within the field's bounds)
            bearing = math.remainder(bearing, 360.0)
        set_path(data, BEARING_PATH, bearing)
    return scenario_from_dict(data, source=source)


def apply_overrides(base: Scenario, *, range_m: float | None = None, duration_s: float | None = None) -> Scenario:
    """``--range-m`` and ``--duration-s``: ``geometry.range_m`` and ``simulation.duration_s``."""
    from smigc.scenario import scenario_from_dict

    for flag, value in (("--range-m", range_m), ("--duration-s", duration_s)):
        if value is not None and not (math.isfinite(value) and value > 0.0):
            raise ValueError(f"{flag} must be a finite number > 0, got {value:g}")
    data = base.model_dump(mode="python")
    if range_m is not None:
        data["geometry"]["range_m"] = float(range_m)
        if data["geometry"]["los_bearing_deg"] is None or data["geometry"]["los_elevation_deg"] is None:
            _, bearing, elevation = base.initial_geometry()
            data["geometry"]["los_bearing_deg"] = bearing
            data["geometry"]["los_elevation_deg"] = elevation
    if duration_s is not None:
        data["simulation"]["duration_s"] = float(duration_s)
    try:
        return scenario_from_dict(data, source="envelope base")
    except ValueError as exc:
        flag = "--duration-s" if duration_s is not None and "duration_s" in str(exc) else "--range-m"
        raise ValueError(f"{flag}: {str(exc).split(': ', 1)[-1]}") from None


def check_axes(base: Scenario, axes: Sequence[Axis]) -> None:
    """Every value of every axis must fit its field on the base; the error names the axis.

    A value may still make some cells invalid together with the other axis (a target
    below the ground); those cells are reported as ``invalid_cell``, not rejected.
    """
    for a in axes:
        label = f"axis {a.path}"
        for value in a.values:
            try:
                _with(base, {a.path: value}, source=label)
            except ValueError as exc:
                msg = str(exc).split(": ", 1)[-1]
                if "below the ground" in msg or "on top of the chaser" in msg:
                    continue  # geometry of this value alone; judged per cell
                raise ValueError(f"{label}: value {value!r} does not fit: {msg}") from None


@dataclass(frozen=True)
class Grid:
    """What an envelope flies: a base scenario, its axes, the laws, and how it is chunked.

    Cell ``i`` is the product of the axes' values in C order (the last axis varies fastest).
    The interface of :class:`smigc.studies.montecarlo.Campaign` that :func:`smigc.studies.montecarlo.execute`
    uses (``n``, ``controllers``, ``chunk_size``, ``n_chunks``, ``chunk_bounds``, ``to_json``,
    ``from_json``, ``identity``), so that big grids run on its machinery.
    """

    base: Scenario
    axes: tuple[Axis, ...]
    controllers: tuple[str, ...]
    chunk_size: int = DEFAULT_CHUNK_CELLS
    base_description: str = ""

    @property
    def law_names(self) -> tuple[str, ...]:
        """The laws' own names (the table's ``controller`` column), in the order of ``controllers``."""
        return tuple(law_name(spec) for spec in self.controllers)

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(a.values) for a in self.axes)

    @property
    def n(self) -> int:
        """Number of cells."""
        return math.prod(self.shape)

    @property
    def n_chunks(self) -> int:
        return math.ceil(self.n / self.chunk_size)

    def chunk_bounds(self, c: int) -> tuple[int, int]:
        return c * self.chunk_size, min((c + 1) * self.chunk_size, self.n)

    def values(self, cell: int) -> dict:
        """``{path: value}`` of a cell."""
        index = []
        for size in reversed(self.shape):
            index.append(cell % size)
            cell //= size
        return {a.path: a.values[i] for a, i in zip(self.axes, reversed(index), strict=True)}

    def scenario(self, cell: int, law: str | None = None) -> Scenario | str:
        """The scenario of a cell (flown by ``law``), or why the cell is invalid."""
        try:
            s = _with(self.base, self.values(cell), source=f"cell {cell}")
        except ValueError as exc:
            return str(exc)
        return s.with_controller(law) if law is not None else s

    def to_json(self) -> dict:
        from smigc import __version__

        return {
            "kind": "envelope",
            "smigc_version": __version__,
            "base": self.base.model_dump(mode="json"),
            "base_description": self.base_description,
            "axes": [a.to_dict() for a in self.axes],
            "n": self.n,
            "controllers": list(self.controllers),
            "chunk_size": self.chunk_size,
        }

    @classmethod
    def from_json(cls, data: dict) -> Grid:
        from smigc.scenario import scenario_from_dict

        if data.get("kind") != "envelope":
            raise ValueError("not an envelope grid (campaign.json of a Monte Carlo campaign?)")
        return cls(
            base=scenario_from_dict(data["base"], source="campaign.json"),
            axes=tuple(Axis(a["path"], tuple(a["values"])) for a in data["axes"]),
            controllers=tuple(data["controllers"]),
            chunk_size=int(data["chunk_size"]),
            base_description=data.get("base_description", ""),
        )

    def identity(self) -> str:
        """Hash of what determines the results (not the chunking): resume must match it."""
        d = self.to_json()
        for key in ("chunk_size", "smigc_version", "base_description"):
            d.pop(key)
        return hashlib.sha256(json.dumps(d, sort_keys=True).encode()).hexdigest()[:16]


def law_name(spec: str) -> str:
    """A law's own ``name`` from how it was given (``path/file.py:Class`` -> its name)."""
    from smigc.laws.registry import law_class

    return law_class(spec).name


def build_grid(
    scenario: str | Path | Scenario,
    laws: Sequence[str] | str,
    axes,
    *,
    range_m: float | None = None,
    duration_s: float | None = None,
    chunk_size: int = DEFAULT_CHUNK_CELLS,
) -> Grid:
    """Validate everything an envelope needs into a :class:`Grid` (``ValueError`` naming the fault)."""
    from smigc.laws.registry import canonical_name, law_class

    if chunk_size < 1:
        raise ValueError(f"--chunk-size must be >= 1, got {chunk_size}")
    base, description = load_base(scenario)
    base = apply_overrides(base, range_m=range_m, duration_s=duration_s)
    if description == "paper":
        description = describe_default_setup(base)
    elif range_m is not None or duration_s is not None:
        extra = [f"range {range_m:g} m" if range_m is not None else "", f"{duration_s:g} s" if duration_s else ""]
        description += " with " + ", ".join(e for e in extra if e)
    laws = [laws] if isinstance(laws, str) else list(laws)
    if not laws:
        raise ValueError("--controllers: no law given")
    names = []
    for spec in laws:
        try:
            base.with_controller(spec)  # the law exists and its table fits
        except ValueError as exc:
            raise ValueError(f"--controllers: {exc}") from None
        names.append(canonical_name(spec.strip()))
    if len({law_class(n).name for n in names}) != len(names):
        raise ValueError(f"--controllers: a law is named twice in {', '.join(laws)}")
    axes = axes_from(axes)
    cells = math.prod(len(a.values) for a in axes)
    if cells > MAX_CELLS:
        shape = " x ".join(f"{len(a.values)} {a.path}" for a in axes)
        raise ValueError(f"{cells:,} cells ({shape}): at most {MAX_CELLS:,}; use coarser steps")
    from smigc.studies.montecarlo import check_memory

    check_memory(cells * len(names), f"{cells:,} cells x {len(names)} laws")
    check_axes(base, axes)
    return Grid(base, tuple(axes), tuple(names), chunk_size, description)
