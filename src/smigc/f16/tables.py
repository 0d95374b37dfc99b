"""The Stevens & Lewis F-16 data, packed for the compiled kernels.

The JSON copied from the shared data folder (``data/f16_stevens_lewis.json``) is the source of
every number of the ``textbook`` and ``aerobench`` sets; ``data/f16_nasa_s119.json`` holds the 25
entries in which NASA's DAVE-ML F-16 differs from the textbook set. :func:`packed_tables`
flattens a set's tables into one contiguous float64 vector with fixed offsets (``OFF_*``), so
that a kernel takes "the tables" as one argument and a table set is just another vector.
"""

from __future__ import annotations

import json
from functools import cache, lru_cache
from importlib import resources

import numpy as np

TABLE_SETS = ("textbook", "aerobench", "nasa-s119")

# Grid definitions (data README section 5): first breakpoint, spacing, count.
ALPHA0_DEG, DALPHA_DEG, N_ALPHA = -10.0, 5.0, 12
DE0_DEG, DDE_DEG, N_DE = -24.0, 12.0, 5
ABSBETA0_DEG, DABSBETA_DEG, N_ABSBETA = 0.0, 5.0, 7
BETA0_DEG, DBETA_DEG, N_BETA = -30.0, 10.0, 7
ALT0_FT, DALT_FT, N_ALT = 0.0, 10000.0, 6
MACH0, DMACH, N_MACH = 0.0, 0.2, 6

_LAYOUT = (
    ("CX", (N_ALPHA, N_DE)),
    ("CM", (N_ALPHA, N_DE)),
    ("CL", (N_ALPHA, N_ABSBETA)),
    ("CN", (N_ALPHA, N_ABSBETA)),
    ("DLDA", (N_ALPHA, N_BETA)),
    ("DLDR", (N_ALPHA, N_BETA)),
    ("DNDA", (N_ALPHA, N_BETA)),
    ("DNDR", (N_ALPHA, N_BETA)),
    ("CZ_ALPHA", (N_ALPHA,)),
    ("DAMP", (N_ALPHA, 9)),
    ("THRUST_IDLE", (N_ALT, N_MACH)),
    ("THRUST_MIL", (N_ALT, N_MACH)),
    ("THRUST_MAX", (N_ALT, N_MACH)),
)


def _offsets() -> dict[str, int]:
    offsets, pos = {}, 0
    for name, shape in _LAYOUT:
        offsets[name] = pos
        pos += int(np.prod(shape))
    offsets["_TOTAL"] = pos
    return offsets


_OFF = _offsets()
OFF_CX = _OFF["CX"]
OFF_CM = _OFF["CM"]
OFF_CL = _OFF["CL"]
OFF_CN = _OFF["CN"]
OFF_DLDA = _OFF["DLDA"]
OFF_DLDR = _OFF["DLDR"]
OFF_DNDA = _OFF["DNDA"]
OFF_DNDR = _OFF["DNDR"]
OFF_CZ = _OFF["CZ_ALPHA"]
OFF_DAMP = _OFF["DAMP"]
OFF_T_IDLE = _OFF["THRUST_IDLE"]
OFF_T_MIL = _OFF["THRUST_MIL"]
OFF_T_MAX = _OFF["THRUST_MAX"]
PACKED_SIZE = _OFF["_TOTAL"]


@lru_cache(maxsize=1)
def raw_data() -> dict:
    """The parsed F-16 data JSON shipped with the package."""
    text = resources.files("smigc.f16").joinpath("data/f16_stevens_lewis.json").read_text()
    return json.loads(text)


@lru_cache(maxsize=1)
def nasa_s119_data() -> dict:
    """The parsed ``data/f16_nasa_s119.json``: NASA's DAVE-ML entries that differ from the textbook set."""
    text = resources.files("smigc.f16").joinpath("data/f16_nasa_s119.json").read_text()
    return json.loads(text)


def _entry_index(name: str, at: dict) -> tuple[int, ...]:
    """Row-major index of the entry of table ``name`` at breakpoints ``at`` (axis order, e.g.
    ``{"alpha_deg": 15.0, "abs_beta_deg": 5.0}``; a DAMP column by its label)."""
    axes = raw_data()["tables"][name]["axes"]
    if len(at) != len(axes):
        raise RuntimeError(f"F-16 table {name}: entry {at} names {len(at)} axes, the table has {len(axes)}")
    index = []
    for axis, (key, value) in zip(axes, at.items(), strict=True):
        points = axis.get("breakpoints") or axis["labels"]
        units = axis.get("units")
        expected = f"{axis['name']}_{units}" if units not in (None, "dimensionless") else axis["name"]
        if key != expected or value not in points:
            raise RuntimeError(f"F-16 table {name}: entry {at} does not name a breakpoint of axis {expected}")
        index.append(points.index(value))
    return tuple(index)


def _nasa_s119(tables: dict[str, np.ndarray]) -> None:
    """Replace, in the textbook ``tables``, the entries in which NASA's DAVE-ML F-16 differs."""
    for entry in nasa_s119_data()["entries"]:
        name = entry["table"]
        index = _entry_index(name, entry["at"])
        if tables[name][index] != entry["textbook"]:
            raise RuntimeError(
                f"F-16 table {name} at {entry['at']}: textbook value {tables[name][index]}, "
                f"the nasa-s119 data expects {entry['textbook']}"
            )
        tables[name][index] = entry["nasa_s119"]


@cache
def _packed(table_set: str) -> np.ndarray:
    data = raw_data()
    tables = {name: np.array(data["tables"][name]["values"], dtype=np.float64) for name, _ in _LAYOUT}
    if table_set == "aerobench":
        variant = data["known_table_variants"]["aerobench_lineage"]
        tables["CL"] = np.asarray(variant["CL_values"], dtype=np.float64)
        tables["CZ_ALPHA"] = np.asarray(variant["CZ_ALPHA_values"], dtype=np.float64)
    elif table_set == "nasa-s119":
        _nasa_s119(tables)
    packed = np.empty(PACKED_SIZE, dtype=np.float64)
    for name, shape in _LAYOUT:
        values = tables[name]
        if values.shape != shape:
            raise RuntimeError(f"F-16 table {name} has shape {values.shape}, expected {shape}")
        packed[_OFF[name] : _OFF[name] + values.size] = values.ravel()
    packed.setflags(write=False)
    return packed


def packed_tables(table_set: str = "textbook") -> np.ndarray:
    """All F-16 tables of one set as one read-only float64 vector (row-major per table).

    Parameters
    ----------
    table_set
        ``"textbook"`` (reproduces the textbook's check case and trims), ``"aerobench"``
        (the AeroBenchVVPython lineage: 18 CL and 2 CZ_ALPHA entries differ) or ``"nasa-s119"``
        (NASA's DAVE-ML F-16: the same 18 CL entries, 1 DLDR, 2 DAMP and 4 thrust entries differ;
        reproduces all 16 aerodynamic and 9 thrust static check cases of its DAVE-ML files).
    """
    if table_set not in TABLE_SETS:
        raise ValueError(f"unknown table set {table_set!r}: expected one of {', '.join(TABLE_SETS)}")
    return _packed(table_set)
