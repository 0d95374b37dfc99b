"""The Stevens & Lewis F-16 data, packed for the compiled kernels.

The JSON copied from the shared data folder (``data/f16_stevens_lewis.json``) is the single
source of every number. :func:`packed_tables` flattens its tables into one contiguous
float64 vector with fixed offsets (``OFF_*``), so that a kernel takes "the tables" as one
argument and a table set (textbook or AeroBench lineage) is just another vector.
"""

from __future__ import annotations

import json
from functools import cache, lru_cache
from importlib import resources

import numpy as np

TABLE_SETS = ("textbook", "aerobench")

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


@cache
def _packed(table_set: str) -> np.ndarray:
    data = raw_data()
    tables = {name: np.asarray(data["tables"][name]["values"], dtype=np.float64) for name, _ in _LAYOUT}
    if table_set == "aerobench":
        variant = data["known_table_variants"]["aerobench_lineage"]
        tables["CL"] = np.asarray(variant["CL_values"], dtype=np.float64)
        tables["CZ_ALPHA"] = np.asarray(variant["CZ_ALPHA_values"], dtype=np.float64)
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
        ``"textbook"`` (reproduces the textbook's check case and trims) or ``"aerobench"``
        (the AeroBenchVVPython lineage: 18 CL and 2 CZ_ALPHA entries differ).
    """
    if table_set not in TABLE_SETS:
        raise ValueError(f"unknown table set {table_set!r}: expected one of {', '.join(TABLE_SETS)}")
    return _packed(table_set)
