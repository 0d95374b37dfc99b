"""What an envelope's cells mean: capture, the reason a cell is not captured, and the summary.

A cell is **captured** when the run completes (flies its whole duration) and the LOS error
stays below 1 deg to the end (``los_below_1deg_after_s`` is finite); its capture time is that
metric. A cell that is not captured has one **reason** (:data:`REASONS`), from the run's status.
"""

from __future__ import annotations

import math

from smigc.studies.envelope.grid import BEARING_PATH, Grid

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
