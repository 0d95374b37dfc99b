"""Engagement metrics from the engine's online accumulators (SI and degrees).

The same accumulators run in single and batch runs, so a batch member's metrics equal
the metrics of the same scenario flown alone.
"""

from __future__ import annotations

import math

import numpy as np

from smigc import units
from smigc.engine import layout as E

METRIC_NAMES = (
    "initial_los_error_deg",
    "los_below_5deg_after_s",
    "los_below_1deg_after_s",
    "los_below_0p2deg_after_s",
    "range_within_10m_after_s",
    "min_range_m",
    "final_range_m",
    "final_los_error_deg",
    "max_los_error_after_20s_deg",
    "peak_alpha_deg",
    "min_alpha_deg",
    "peak_abs_beta_deg",
    "peak_load_factor_g",
    "min_load_factor_g",
    "time_at_command_limits_s",
    "command_reversals_per_s",
    "command_reversals_per_s_after_20s",
    "flown_s",
    "stop_time_s",
    "los_error_at_stop_deg",
)


METRIC_TABLE = (
    ("initial LOS error [deg]", "initial_los_error_deg"),
    ("LOS < 5 deg after [s]", "los_below_5deg_after_s"),
    ("LOS < 1 deg after [s]", "los_below_1deg_after_s"),
    ("LOS < 0.2 deg after [s]", "los_below_0p2deg_after_s"),
    ("range within R_d +- 10 m after [s]", "range_within_10m_after_s"),
    ("minimum range [m]", "min_range_m"),
    ("peak alpha [deg]", "peak_alpha_deg"),
    ("peak abs beta [deg]", "peak_abs_beta_deg"),
    ("peak load factor [g]", "peak_load_factor_g"),
    ("time with a command at its surface limit [s]", "time_at_command_limits_s"),
    ("command reversals [1/s]", "command_reversals_per_s"),
    ("command reversals after 20 s [1/s]", "command_reversals_per_s_after_20s"),
    ("max LOS error after 20 s [deg]", "max_los_error_after_20s_deg"),
)
"""(label, metric) of the rows of a compare's ``metrics.md``, in order; ``report.html``'s metric
table shows the same rows, then :data:`MORE_METRICS`."""

MORE_METRICS = (
    ("final range [m]", "final_range_m"),
    ("final LOS error [deg]", "final_los_error_deg"),
    ("minimum alpha [deg]", "min_alpha_deg"),
    ("minimum load factor [g]", "min_load_factor_g"),
    ("flown [s]", "flown_s"),
    ("stop time [s]", "stop_time_s"),
    ("LOS error at the stop [deg]", "los_error_at_stop_deg"),
)
"""(label, metric) of the metrics ``metrics.md`` leaves out: with :data:`METRIC_TABLE`, every
one of :data:`METRIC_NAMES`."""


def metric_cell(name: str, value) -> str:
    """A metric as the tables print it: to two decimals; a missing settling time
    (``..._after_s``) as "never", any other missing value (None, NaN) as "n/a"."""
    if value is None or value != value:
        return "never" if name.endswith("_after_s") else "n/a"
    return f"{value:.2f}"


SETTLING_WINDOW_MIN_S = 5.0
"""Shortest time a condition must hold after its settling time for the time to count, s."""
SETTLING_WINDOW_FRACTION = 0.05
"""... or this fraction of the run, whichever is longer."""
SETTLING_RULE = (
    "a settling time ('..._after_s') is the time after which the condition held to the end of a completed run; "
    f"it counts only if the run then continued for at least max({SETTLING_WINDOW_MIN_S:g} s, "
    f"{SETTLING_WINDOW_FRACTION:.0%} of the run), otherwise it is 'never' (null in files)"
)
"""The settling rule in words, written into summary.json files."""


def settling_window_s(duration_s: float) -> float:
    """The minimum hold after a settling time: max(5 s, 5 % of the run), s.

    Parameters
    ----------
    duration_s
        Flown duration of the run, s.
    """
    return max(SETTLING_WINDOW_MIN_S, SETTLING_WINDOW_FRACTION * duration_s)


def _settle(last_bad: float, final_t: float, dt: float, completed: bool) -> float:
    """Time after which a condition held to the end, s, or NaN ("never").

    Parameters
    ----------
    last_bad
        Time of the last step at which the condition was violated, s (negative: never).
    final_t
        Time of the last recorded step, s.
    dt
        Step, s.
    completed
        Whether the run flew its whole duration (a stopped run has no "end" to hold to).

    Returns
    -------
    float
        The settling time (0 if the condition always held), or NaN when the run stopped
        early or the condition did not then hold for :func:`settling_window_s` (the rule
        in :data:`SETTLING_RULE`).
    """
    if not completed:
        return math.nan
    settled = 0.0 if last_bad < 0.0 else round(last_bad + dt, 9)
    if final_t - settled < settling_window_s(final_t) - 0.5 * dt:
        return math.nan
    return settled


def metrics_from_accumulators(M: np.ndarray, dt: float, chatter_start_s: float) -> dict[str, float]:
    """Named metrics from one engine metrics vector ``M`` (see :mod:`smigc.engine`)."""
    rows = int(M[E.MET.rows])
    completed = int(M[E.MET.status]) == E.STATUS_COMPLETED
    final_t = (rows - 1) * dt if rows else 0.0
    flown = rows * dt if not completed else final_t
    r2d = units.DEG_PER_RAD
    ft = units.FT_TO_M
    if rows == 0:
        return dict.fromkeys(METRIC_NAMES, math.nan) | {
            "flown_s": 0.0,
            "stop_time_s": float(M[E.MET.stop_time_s]),
            "los_error_at_stop_deg": float(M[E.MET.stop_los_rad]) * r2d,
        }
    late_window = max(final_t - chatter_start_s, 0.0)
    return {
        "initial_los_error_deg": M[E.MET.initial_los_rad] * r2d,
        "los_below_5deg_after_s": _settle(M[E.MET.last_bad_los5_s], final_t, dt, completed),
        "los_below_1deg_after_s": _settle(M[E.MET.last_bad_los1_s], final_t, dt, completed),
        "los_below_0p2deg_after_s": _settle(M[E.MET.last_bad_los02_s], final_t, dt, completed),
        "range_within_10m_after_s": _settle(M[E.MET.last_bad_range_s], final_t, dt, completed),
        "min_range_m": M[E.MET.min_range_ft] * ft,
        "final_range_m": M[E.MET.final_range_ft] * ft,
        "final_los_error_deg": M[E.MET.final_los_rad] * r2d,
        "max_los_error_after_20s_deg": M[E.MET.max_late_los_rad] * r2d if final_t >= chatter_start_s else math.nan,
        "peak_alpha_deg": M[E.MET.max_alpha_rad] * r2d,
        "min_alpha_deg": M[E.MET.min_alpha_rad] * r2d,
        "peak_abs_beta_deg": M[E.MET.max_abs_beta_rad] * r2d,
        "peak_load_factor_g": float(M[E.MET.max_load_g]),
        "min_load_factor_g": float(M[E.MET.min_load_g]),
        "time_at_command_limits_s": M[E.MET.steps_at_limit] * dt,
        "command_reversals_per_s": M[E.MET.reversals] / flown if flown > 0 else math.nan,
        "command_reversals_per_s_after_20s": M[E.MET.late_reversals] / late_window if late_window > 0 else math.nan,
        "flown_s": flown,
        "stop_time_s": float(M[E.MET.stop_time_s]),
        "los_error_at_stop_deg": float(M[E.MET.stop_los_rad]) * r2d,
    }


AIRFRAME_LOAD_FACTOR_G = 9.0
"""The F-16's structural load-factor limit, g."""
AIRFRAME_ALPHA_DEG = 25.0
"""The F-16 flight control system's angle-of-attack limit, deg."""
AIRFRAME_EXCURSION_S = 0.5
"""How long a limit may be passed without a warning, s (a moment: one overshoot of a step)."""
_AIRFRAME_LIMITS = (
    ("load_factor_g", "load factor", AIRFRAME_LOAD_FACTOR_G, "g"),
    ("alpha_deg", "alpha", AIRFRAME_ALPHA_DEG, "deg"),
)


def _longest_run(mask: np.ndarray) -> tuple[int, int]:
    """(first index, length) of the longest run of True in ``mask`` ((0, 0) when there is none)."""
    if not mask.any():
        return 0, 0
    edges = np.diff(np.concatenate(([0], mask.astype(np.int8), [0])))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    i = int(np.argmax(ends - starts))
    return int(starts[i]), int(ends[i] - starts[i])


def airframe_warnings(channels: dict[str, np.ndarray], step_s: float) -> list[str]:
    """Warnings for a flight beyond the F-16's airframe, whichever law flew it (one line each).

    The model flies any load factor and, to the tables' edge, any angle of attack; the aircraft
    is limited to :data:`AIRFRAME_LOAD_FACTOR_G` and :data:`AIRFRAME_ALPHA_DEG`. A flight whose
    history stays above either for longer than :data:`AIRFRAME_EXCURSION_S` without a break
    gets a warning naming the limit, how long and from when, and the peak. Needs the history
    (``load_factor_g``, ``alpha_deg``, ``time_s``): a run without one gets none.
    """
    time_s = channels.get("time_s")
    out = []
    for column, label, limit, unit in _AIRFRAME_LIMITS:
        values = channels.get(column)
        if time_s is None or values is None or len(values) == 0:
            continue
        start, length = _longest_run(np.asarray(values) > limit)
        held_s = length * step_s
        if held_s <= AIRFRAME_EXCURSION_S + 1e-9:
            continue
        peak = float(np.max(values[start : start + length]))
        out.append(
            f"beyond the F-16's airframe: {label} above {limit:g} {unit} for {held_s:.2f} s from "
            f"t = {float(time_s[start]):.2f} s (peak {peak:.3g} {unit}); the model flies it, the aircraft "
            f"is limited to {AIRFRAME_LOAD_FACTOR_G:g} g and {AIRFRAME_ALPHA_DEG:g} deg alpha"
        )
    return out
