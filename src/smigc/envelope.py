"""Capture-region study: fly a law (or several) over a grid of one or two scenario parameters.

A **cell** is one point of the grid: the base scenario with each axis's dotted path set to
that cell's value (the same paths ``[dispersions]`` use, ``controller.<law>.<param>``
included). Every cell is flown by every law. A cell is **captured** when the run completes
(flies its whole duration) and the LOS error stays below 1 deg to the end
(``los_below_1deg_after_s`` is finite); its capture time is that metric. A cell that is not
captured has one **reason** (:data:`REASONS`), from the run's status.

Small grids are flown with one :func:`smigc.batch.run` per law (all cells at once, on
numba's threads). Big grids (more than :data:`BIG_GRID_CELLS` cells, or when Dask workers, a
scheduler or ``resume`` are asked for) go through the Monte Carlo machinery
(:func:`smigc.montecarlo.execute`): chunks of cells written to ``DIR/chunks/`` as they
finish, local or remote Dask workers, ``--resume`` and a progress bar.

On the grid ``geometry.los_bearing_deg`` is measured from the chaser's heading (bearing 0
is on the nose, 90 is off the right wing), unlike in ``[dispersions]``, where it is from
north; the absolute bearing is in the table too (``initial_los_bearing_deg``).

Outputs (:func:`write_envelope`): ``envelope.parquet`` (one row per cell and law),
``summary.json`` and the figures of :mod:`smigc.envelope_plots`.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from smigc.config_base import MAX_ANGLE_DEG
from smigc.scenario import Scenario

PARQUET_FILE = "envelope.parquet"
SUMMARY_FILE = "summary.json"
BIG_GRID_CELLS = 2000
"""Grids with more cells than this run in chunks through :mod:`smigc.montecarlo`."""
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

CAPTURE_LOS_DEG = 1.0
CAPTURE_METRIC = "los_below_1deg_after_s"
CAPTURE_CRITERION = {
    "definition": (
        "the run completes (flies the whole duration) and the LOS error (angle between the chaser's "
        "velocity and the line of sight) stays below 1 deg from some time to the end"
    ),
    "los_error_below_deg": CAPTURE_LOS_DEG,
    "held_to_end": True,
    "capture_time": f"{CAPTURE_METRIC}: the time after which the LOS error stayed below 1 deg",
}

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


REASONS = {
    "captured": ("", "captured"),
    "departure": (
        "D",
        "departure (alpha or beta beyond the stop limits, speed below the minimum, pitch +-90 deg, non-finite)",
    ),
    "abeam": ("A", "target abeam or behind: the law is undefined (target_abeam)"),
    "ground": ("G", "hit the ground"),
    "too_slow": ("S", "completed but never captured (LOS error not below 1 deg for good)"),
    "collision": ("C", "collision (range below the collision limit)"),
    "singular": ("X", "control matrix singular"),
    "law_stop": ("L", "the law stopped: for a reason of its own (law_stop), or its step failed (law_error)"),
    "not_flown": ("N", "not flown: invalid cell (e.g. target below ground) or untrimmable chaser"),
}
"""Reason of each cell -> (letter marked on the maps, description)."""

_REASON_OF_STATUS = {
    "alpha_out_of_tables": "departure",
    "beta_out_of_tables": "departure",
    "speed_too_low": "departure",
    "pitch_singular": "departure",
    "non_finite": "departure",
    "target_abeam": "abeam",
    "ground": "ground",
    "collision": "collision",
    "singular_control": "singular",
    "law_stop": "law_stop",
    "law_error": "law_stop",
    "invalid_cell": "not_flown",
    "untrimmable": "not_flown",
}


def reason_of(status: str, capture_time_s: float) -> str:
    """The reason (a key of :data:`REASONS`) of a cell's status and capture time."""
    if status == "completed":
        return "captured" if math.isfinite(capture_time_s) else "too_slow"
    return _REASON_OF_STATUS.get(status, "not_flown")


# --------------------------------------------------------------------------------------
# Axes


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
    from smigc.dispersions import _field_exists

    if not path:
        raise _axis_error(label, "no path (expected PATH=start:stop:step or PATH=v1,v2,...)")
    if path == "controller.kind":
        raise _axis_error(label, "the law is not an axis; name the laws with --controllers")
    if path == "name" or not _field_exists(path):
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


# --------------------------------------------------------------------------------------
# Base scenario and cells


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


def _set_path(data: dict, path: str, value) -> None:
    from smigc.dispersions import _set_path as set_path

    set_path(data, path, value)


def _with(base: Scenario, values: Mapping[str, object], *, source: str) -> Scenario:
    """``base`` with each dotted path set; the bearing from the chaser's heading."""
    from smigc.scenario import scenario_from_dict

    data = base.model_dump(mode="python")
    for path, value in values.items():
        if path != BEARING_PATH:
            _set_path(data, path, value)
    if BEARING_PATH in values:
        heading = data["chaser"]["heading_deg"]
        bearing = round(heading + float(values[BEARING_PATH]), 10)
        if abs(bearing) > MAX_ANGLE_DEG:  # (exact: the same direction within the field's bounds)
            bearing = math.remainder(bearing, 360.0)
        _set_path(data, BEARING_PATH, bearing)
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
    The interface of :class:`smigc.montecarlo.Campaign` that :func:`smigc.montecarlo.execute`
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


# --------------------------------------------------------------------------------------
# Flying


def law_name(spec: str) -> str:
    """A law's own ``name`` from how it was given (``path/file.py:Class`` -> its name)."""
    from smigc.laws.registry import law_class

    return law_class(spec).name


def _relative_bearing(bearing_deg: float, heading_deg: float) -> float:
    """Bearing from the chaser's heading in (-180, 180] deg (behind is +180)."""
    rel = round(((bearing_deg - heading_deg + 180.0) % 360.0) - 180.0, 9)
    return 180.0 if rel <= -180.0 else rel


def _cells_frame(grid: Grid, cells: Sequence[int], law: str, scenarios: Sequence, flown):
    """Rows of ``cells`` flown by ``law``: ``scenarios[k]`` a Scenario or why it is invalid;
    ``flown`` the :class:`~smigc.batch.BatchResult` of the valid ones, in order."""
    import pandas as pd

    from smigc.metrics import METRIC_NAMES
    from smigc.result import status_from_code

    records: dict[str, list] = {"cell": list(cells)}
    for a in grid.axes:
        records[a.path] = [grid.values(c)[a.path] for c in cells]
    records["controller"] = [law_name(law)] * len(cells)
    status, reason, message, capture = [], [], [], []
    geometry = {
        k: []
        for k in (
            "initial_range_m",
            "initial_los_bearing_deg",
            "initial_los_bearing_rel_deg",
            "initial_los_elevation_deg",
            "initial_los_angle_deg",
            "initial_chaser_heading_deg",
        )
    }
    metrics = {name: [] for name in METRIC_NAMES}
    j = 0
    for s in scenarios:
        if isinstance(s, Scenario):
            rng, bearing, elevation = s.initial_geometry()
            heading = s.chaser.heading_deg
            rel = _relative_bearing(bearing, heading)
            off = math.degrees(
                math.acos(max(-1.0, min(1.0, math.cos(math.radians(elevation)) * math.cos(math.radians(rel)))))
            )
            values = (rng, bearing, rel, elevation, off, heading)
            if j in flown.errors:
                label = "untrimmable"
            else:
                label = status_from_code(flown.status[j]).label
            msg = flown.messages[j]
            row = {name: float(flown.metrics[name][j]) for name in METRIC_NAMES}
            j += 1
        else:
            values = (math.nan,) * 6
            label, msg = "invalid_cell", s
            row = dict.fromkeys(METRIC_NAMES, math.nan)
        t = row[CAPTURE_METRIC] if label == "completed" else math.nan
        status.append(label)
        reason.append(reason_of(label, t))
        message.append(msg)
        capture.append(t)
        for key, v in zip(geometry, values, strict=True):
            geometry[key].append(v)
        for name in METRIC_NAMES:
            metrics[name].append(row[name])
    records["status"] = status
    records["reason"] = reason
    records["captured"] = [r == "captured" for r in reason]
    records["capture_time_s"] = capture
    records["message"] = message
    records.update(geometry)
    records.update(metrics)
    return pd.DataFrame(records)


def fly_cells(grid: Grid, cells: Sequence[int], *, progress: bool = False):
    """Fly ``cells`` with every law of the grid, one :func:`smigc.batch.run` per law; a DataFrame."""
    import pandas as pd

    from smigc import batch

    frames = []
    for law in grid.controllers:
        scenarios = [grid.scenario(c, law) for c in cells]
        valid = [s for s in scenarios if isinstance(s, Scenario)]
        flown = batch.run(valid, progress=progress)
        frames.append(_cells_frame(grid, cells, law, scenarios, flown))
    return pd.concat(frames, ignore_index=True)


def run_grid_chunk(grid_json: dict, c: int, out_dir: str, threads: int | None = None) -> tuple[int, int]:
    """Fly chunk ``c`` of a grid and write ``out_dir/chunks/chunk-c.parquet`` atomically.

    The chunk function :func:`smigc.montecarlo.execute` calls for an envelope (in-process or
    on a Dask worker); returns (chunk, cells flown).
    """
    from smigc.montecarlo import CHUNK_DIR

    if threads is not None:
        import numba

        numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))
    grid = Grid.from_json(grid_json)
    lo, hi = grid.chunk_bounds(c)
    frame = fly_cells(grid, range(lo, hi))
    path = Path(out_dir) / CHUNK_DIR / f"chunk-{c:06d}.parquet"
    tmp = path.with_suffix(".tmp")
    frame.to_parquet(tmp, index=False)
    os.replace(tmp, path)
    return c, hi - lo


def _gather_chunks(grid: Grid, out: Path, *, wall_time_s: float | None = None):
    import pandas as pd

    from smigc.montecarlo import CHUNK_DIR

    files = sorted((out / CHUNK_DIR).glob("chunk-*.parquet"))
    if len(files) != grid.n_chunks:
        raise RuntimeError(f"{len(files)} of {grid.n_chunks} chunks are on disk; resume with --resume")
    return pd.concat([pd.read_parquet(f) for f in files], ignore_index=True)


# --------------------------------------------------------------------------------------
# Summary


def _stop_limits() -> dict:
    from smigc.sim import STOP_LIMITS

    return {k: float(v) for k, v in STOP_LIMITS.items()}


def _stats(values) -> dict:
    import numpy as np

    values = np.asarray(values, dtype=float)
    values = values[np.isfinite(values)]
    if not len(values):
        return {"median": None, "p25": None, "p75": None, "max": None}
    p25, p50, p75 = np.percentile(values, (25, 50, 75))
    return {"median": float(p50), "p25": float(p25), "p75": float(p75), "max": float(values.max())}


def summarize_law(frame) -> dict:
    """Capture statistics of one law's rows."""
    n = len(frame)
    captured = frame["reason"] == "captured"
    completed = frame["status"] == "completed"
    front = frame["initial_los_angle_deg"] <= 90.0 + 1e-9
    failures = frame.loc[~captured, "reason"].value_counts()
    statuses = frame["status"].value_counts()
    capture = _stats(frame.loc[captured, "capture_time_s"])
    return {
        "cells": n,
        "captured": int(captured.sum()),
        "capture_fraction": float(captured.mean()) if n else None,
        "median_capture_time_s": capture["median"],
        "capture_time_s": capture,
        "failures_by_reason": {k: int(v) for k, v in failures.items()},
        "statuses": {k: int(v) for k, v in statuses.items()},
        "front_hemisphere": {
            "definition": "initial LOS angle off the chaser's velocity <= 90 deg",
            "cells": int(front.sum()),
            "captured": int((front & captured).sum()),
            "capture_fraction": float((front & captured).sum() / front.sum()) if front.any() else None,
        },
        "peak_alpha_deg": {
            "max_all_cells": _stats(frame["peak_alpha_deg"])["max"],
            "max_completed": _stats(frame.loc[completed, "peak_alpha_deg"])["max"],
            "max_captured": _stats(frame.loc[captured, "peak_alpha_deg"])["max"],
        },
        "peak_load_factor_g": {
            "max_all_cells": _stats(frame["peak_load_factor_g"])["max"],
            "max_completed": _stats(frame.loc[completed, "peak_load_factor_g"])["max"],
            "max_captured": _stats(frame.loc[captured, "peak_load_factor_g"])["max"],
        },
    }


def summarize(grid: Grid, frame, *, wall_time_s: float | None, runner: str) -> dict:
    """``summary.json``: per law capture fraction, failures by reason, median capture time;
    the axes, the base, the capture criterion and the stop limits."""
    from smigc import __version__
    from smigc.sim import LATE_WINDOW_START_S

    return {
        "smigc_version": __version__,
        "base": grid.base_description,
        "base_scenario": grid.base.model_dump(mode="json"),
        "axes": [
            {
                **a.to_dict(),
                "count": len(a.values),
                **({"measured_from": "the chaser's heading (0 = on the nose)"} if a.path == BEARING_PATH else {}),
            }
            for a in grid.axes
        ],
        "cells": grid.n,
        "controllers": list(grid.law_names),
        "controller_specs": list(grid.controllers),
        "capture_criterion": CAPTURE_CRITERION,
        "stop_limits": _stop_limits(),
        "late_window_start_s": LATE_WINDOW_START_S,
        "reasons": {k: {"letter": v[0], "description": v[1]} for k, v in REASONS.items()},
        "runner": runner,
        "wall_time_s": wall_time_s,
        "by_controller": {law: summarize_law(frame[frame["controller"] == law]) for law in grid.law_names},
    }


# --------------------------------------------------------------------------------------
# API


@dataclass
class EnvelopeResult:
    """An envelope: one row per cell and law (``frame``), the summary, and the grid."""

    frame: object
    summary: dict
    grid: Grid
    wall_time_s: float
    out: Path | None = None
    figures: list[Path] = field(default_factory=list)

    def captured(self, law: str) -> int:
        """Cells ``law`` captured."""
        return int(self.summary["by_controller"][law]["captured"])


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
    check_axes(base, axes)
    return Grid(base, tuple(axes), tuple(names), chunk_size, description)


def run_envelope(
    scenario: str | Path | Scenario = "paper",
    laws: Sequence[str] | str = DEFAULT_LAWS,
    axes=None,
    *,
    range_m: float | None = None,
    duration_s: float | None = None,
    out: str | Path | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    resume: bool = False,
    chunk_size: int = DEFAULT_CHUNK_CELLS,
    progress: bool = False,
    figures: bool = True,
) -> EnvelopeResult:
    """Fly an envelope: every cell of the grid with every law.

    Parameters
    ----------
    scenario
        ``"paper"`` (the default setup, :data:`DEFAULT_SETUP`), a preset name, a TOML file or
        a :class:`~smigc.scenario.Scenario`.
    laws
        Law names (or ``module:Class``), flown on the same cells.
    axes
        One or two axes: :class:`Axis` objects, ``"PATH=start:stop:step"`` / ``"PATH=v1,v2"``
        strings, or a ``{path: values}`` mapping. ``None``: the default bearing x elevation grid.
    range_m, duration_s
        Override ``geometry.range_m`` / ``simulation.duration_s`` of the base.
    out
        Folder for ``envelope.parquet``, ``summary.json`` and the figures (nothing is
        written when ``None``; a chunked run needs it).
    workers, scheduler, resume, chunk_size
        Chunked runs through :func:`smigc.montecarlo.execute`: local Dask workers
        (``0``: chunks in this process), an existing scheduler, continue an interrupted run.
        Grids above :data:`BIG_GRID_CELLS` cells are chunked (in this process unless
        ``workers``/``scheduler`` say otherwise).
    progress
        Progress bar on stderr.
    figures
        Write the figures too (when ``out`` is given).

    Returns
    -------
    EnvelopeResult
        ``.frame`` (pandas, one row per cell and law) and ``.summary``.
    """
    if axes is None:
        axes = [f"{BEARING_PATH}={DEFAULT_BEARING}", f"{ELEVATION_PATH}={DEFAULT_ELEVATION}"]
    grid = build_grid(scenario, laws, axes, range_m=range_m, duration_s=duration_s, chunk_size=chunk_size)
    return fly_grid(
        grid, out=out, workers=workers, scheduler=scheduler, resume=resume, progress=progress, figures=figures
    )


def chunked(grid: Grid, *, workers: int | None, scheduler: str | None, resume: bool) -> bool:
    """True when the grid runs through the Monte Carlo machinery."""
    return grid.n > BIG_GRID_CELLS or workers is not None or scheduler is not None or resume


def fly_grid(
    grid: Grid,
    *,
    out: str | Path | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    resume: bool = False,
    progress: bool = False,
    figures: bool = True,
) -> EnvelopeResult:
    """Fly a validated :class:`Grid` (see :func:`run_envelope`)."""
    from smigc import batch

    if workers is not None and workers < 0:
        raise ValueError(f"--workers must be >= 0, got {workers}")
    out = Path(out) if out is not None else None
    start = time.perf_counter()
    if chunked(grid, workers=workers, scheduler=scheduler, resume=resume):
        from smigc import montecarlo as mc

        if out is None:
            raise ValueError(f"a grid of {grid.n} cells runs in chunks and needs an output folder (--out)")
        try:
            frame = mc.execute(
                grid,
                out,
                workers=0 if workers is None and scheduler is None else workers,
                scheduler=scheduler,
                resume=resume,
                progress=progress,
                chunk_fn=run_grid_chunk,
                finish=_gather_chunks,
            )
        except ValueError as exc:  # montecarlo.prepare speaks of campaigns
            text = str(exc).replace("(scenario, dispersions, n, seed or laws)", "(scenario, axes or laws)")
            raise ValueError(text.replace("a campaign", "an envelope")) from None
        runner = "chunks " + (
            f"on {scheduler}" if scheduler else f"on {workers} Dask workers" if workers else "in this process"
        )
    else:
        frame = fly_cells(grid, range(grid.n), progress=progress)
        runner = f"batch ({batch.threads()} threads)"
    frame = frame.sort_values(["controller", "cell"], kind="stable", key=_law_key(grid)).reset_index(drop=True)
    wall = time.perf_counter() - start
    summary = summarize(grid, frame, wall_time_s=wall, runner=runner)
    result = EnvelopeResult(frame, summary, grid, wall, out)
    if out is not None:
        write_envelope(result, out, figures=figures)
    return result


def _law_key(grid: Grid):
    order = {law: i for i, law in enumerate(grid.law_names)}

    def key(column):
        return column.map(order) if column.name == "controller" else column

    return key


def write_envelope(result: EnvelopeResult, out: str | Path, *, figures: bool = True) -> list[Path]:
    """Write ``envelope.parquet``, ``summary.json`` and (optionally) the figures into ``out``."""
    from smigc.result import _jsonable

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    frame = result.frame
    tmp = out / (PARQUET_FILE + ".tmp")
    frame.to_parquet(tmp, index=False)
    os.replace(tmp, out / PARQUET_FILE)
    paths = []
    if figures:
        from smigc.envelope_plots import write_envelope_figures

        paths = write_envelope_figures(frame, result.grid, out)
        result.summary["figures"] = [p.name for p in paths]
    (out / SUMMARY_FILE).write_text(json.dumps(_jsonable(result.summary), indent=2) + "\n")
    result.out = out
    result.figures = paths
    return paths


# --------------------------------------------------------------------------------------
# Command line


def add_envelope_parser(sub) -> None:
    """Add ``smigc envelope`` to the CLI's subparsers."""
    p = sub.add_parser(
        "envelope",
        help="map where each law captures: a grid of initial LOS bearing x elevation (or any 1-2 scenario paths)",
        description=(
            "Fly every cell of a grid with every law and map capture (the run completes and the LOS error stays "
            "below 1 deg to the end), capture time and why the other cells fail. Scenario 'paper' (the default) "
            "is the envelope's default setup: the paper's engagement with a straight target at 3 km, the chaser "
            "at 4000 m and 154 m/s, 90 s. A FILE.toml is used as written (plus --range-m/--duration-s). "
            "Without axes: --bearing 0:180:15 --elevation -60:60:15 (117 cells). Writes envelope.parquet, "
            f"summary.json and envelope_*.png. Grids above {BIG_GRID_CELLS} cells (or with --workers, --scheduler "
            "or --resume) fly in chunks written to OUT/chunks, through the Monte Carlo machinery. Method: "
            "docs/envelope.md. --report writes OUT/report.html (interactive heat maps); --acmi --cell K flies "
            "one cell again with its history and writes OUT/cell-K.acmi for Tacview (docs/outputs.md)."
        ),
    )
    # values such as -60:60:15 or -15,15 are values, not options (argparse takes only -60 or -1.5 so)
    p._negative_number_matcher = re.compile(r"^-\.?\d")
    p.add_argument("scenario", nargs="?", default="paper", help="'paper' (the default setup, see above) or a TOML file")
    p.add_argument(
        "--controllers",
        default=",".join(DEFAULT_LAWS),
        metavar="LAW[,LAW...]",
        help=f"laws, comma-separated (default {','.join(DEFAULT_LAWS)})",
    )
    p.add_argument(
        "--bearing",
        metavar="SPEC",
        help=f"initial LOS bearing from the chaser's nose (0 on the nose, 90 off the right wing, 180 behind), deg, "
        f"start:stop:step or v1,v2,... ({BEARING_PATH})",
    )
    p.add_argument(
        "--elevation", metavar="SPEC", help=f"initial LOS elevation, deg, start:stop:step or list ({ELEVATION_PATH})"
    )
    p.add_argument(
        "--axis",
        action="append",
        default=[],
        metavar="PATH=SPEC",
        help="any dotted scenario path (as in [dispersions], controller.<law>.<param> too) with start:stop:step "
        "or v1,v2,...; one or two axes in total",
    )
    p.add_argument("--range-m", type=float, help="initial range, m (geometry.range_m; default setup: 3000)")
    p.add_argument("--duration-s", type=float, help="simulated time, s (simulation.duration_s; default setup: 90)")
    p.add_argument("--out", help="output folder (default out/<scenario>-envelope)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, help="fly in chunks on this many local Dask workers (0: in-process)")
    where.add_argument("--scheduler", help="fly in chunks on an existing Dask scheduler, e.g. tcp://host:8786")
    p.add_argument("--chunk-size", type=int, default=DEFAULT_CHUNK_CELLS, help="cells per chunk (default 100)")
    p.add_argument("--resume", action="store_true", help="continue an interrupted chunked envelope in --out")
    from smigc.outputs.cli import add_envelope_output_arguments

    add_envelope_output_arguments(p)  # --report; --acmi --cell K (one cell flown again); --zip, --acmi-rate
    p.set_defaults(func=cmd_envelope)


def _cli_axes(args) -> list[str]:
    axes = []
    if args.bearing is not None:
        axes.append(("--bearing", BEARING_PATH, args.bearing))
    if args.elevation is not None:
        axes.append(("--elevation", ELEVATION_PATH, args.elevation))
    out = []
    for flag, path, spec in axes:
        out.append(Axis(path, parse_values(spec, f"{flag} {spec}")))
    for text in args.axis:
        out.append(parse_axis(text))
    if not out:
        out = [
            Axis(BEARING_PATH, parse_values(DEFAULT_BEARING, "--bearing")),
            Axis(ELEVATION_PATH, parse_values(DEFAULT_ELEVATION, "--elevation")),
        ]
    return out


def cmd_envelope(args) -> int:
    """``smigc envelope``: parse, fly, write, print the capture counts."""
    import sys

    from smigc.cli import _fmt, _prepare, _progress, _split_laws, law_title, paper_order

    laws = paper_order(_split_laws(args.controllers))
    axes = _cli_axes(args)
    grid = build_grid(
        args.scenario, laws, axes, range_m=args.range_m, duration_s=args.duration_s, chunk_size=args.chunk_size
    )
    from smigc.outputs.cli import check_envelope_request, write_envelope_requested

    cell_choice = check_envelope_request(args, grid)  # a bad --cell stops before anything is flown
    for a in grid.axes:
        parts = a.path.split(".")
        if parts[0] == "controller" and len(parts) == 3:
            others = [law for law in grid.law_names if law != parts[1]]
            if others:
                print(f"smigc: warning: axis {a.path} does not change {', '.join(others)}", file=sys.stderr)
    name = "paper" if str(args.scenario) == "paper" else grid.base.name
    out = Path(args.out) if args.out else Path("out") / f"{name}-envelope"
    _prepare([grid.base.law(law) for law in grid.controllers])
    shape = " x ".join(f"{len(a.values)} {a.path}" for a in grid.axes)
    print(f"envelope: {grid.n} cells ({shape}) x {len(grid.controllers)} laws on {grid.base_description}")
    try:
        result = fly_grid(
            grid, out=out, workers=args.workers, scheduler=args.scheduler, resume=args.resume, progress=_progress()
        )
    except KeyboardInterrupt:
        if chunked(grid, workers=args.workers, scheduler=args.scheduler, resume=args.resume):
            print(f"smigc: interrupted; finished chunks are in {out}/chunks; continue with --resume", file=sys.stderr)
        else:
            print("smigc: interrupted", file=sys.stderr)
        return 130
    for law, stats in result.summary["by_controller"].items():
        failures = ", ".join(f"{k} {v}" for k, v in stats["failures_by_reason"].items()) or "none"
        print(
            f"  {law_title(law)}: captured {stats['captured']}/{stats['cells']} "
            f"({100 * stats['capture_fraction']:.1f} %), median capture time {_fmt(stats['median_capture_time_s'])} s; "
            f"failures: {failures}"
        )
    print(f"  {result.wall_time_s:.1f} s wall ({result.summary['runner']}); wrote {out}/")
    write_envelope_requested(args, result, out, cell_choice)
    return 0
