"""One colour per engagement status, the same in every figure and page.

The Monte Carlo figures (:mod:`smigc.outputs.mc_plots`) and the campaign page of ``report.html``
(:mod:`smigc.outputs.report_campaign`) both colour by status from :data:`STATUS_COLORS`, so a
status looks the same in a PNG and in the browser. Colours are hex strings, which matplotlib
and plotly both read.
"""

from __future__ import annotations

STATUS_ORDER = (
    "completed",
    "alpha_out_of_tables",
    "beta_out_of_tables",
    "speed_too_low",
    "ground",
    "singular_control",
    "non_finite",
    "pitch_singular",
    "collision",
    "target_abeam",
    "law_stop",
    "law_error",
    "running",
    "invalid_sample",
    "untrimmable",
)
"""Every status a campaign can record, in the order legends list them."""

_PALETTE = (
    "#2ca02c",  # green
    "#d62728",  # red
    "#ff7f0e",  # orange
    "#9467bd",  # purple
    "#8c564b",  # brown
    "#e377c2",  # pink
    "#000000",  # black
    "#bcbd22",  # olive
    "#17becf",  # cyan
    "#1f77b4",  # blue
    "#7f7f7f",  # grey
    "#800000",  # maroon
    "#ffd700",  # gold
    "#000080",  # navy
    "#f08080",  # light coral
)
STATUS_COLORS = dict(zip(STATUS_ORDER, _PALETTE, strict=True))
"""One fixed colour per status, the same in every figure and campaign."""

SPARE_COLORS = (
    "#8dd3c7",
    "#ffffb3",
    "#bebada",
    "#fb8072",
    "#80b1d3",
    "#fdb462",
    "#b3de69",
    "#fccde5",
    "#d9d9d9",
    "#bc80bd",
    "#ccebc5",
    "#ffed6f",
)
"""Colours for statuses not in :data:`STATUS_ORDER` (a law's own stop reasons), in order of
appearance; none of them is a status's colour."""


def status_rank(status: str) -> tuple[int, str]:
    """Sort key: the statuses of :data:`STATUS_ORDER` in that order, then any other by name."""
    return (STATUS_ORDER.index(status) if status in STATUS_ORDER else len(STATUS_ORDER), status)


def status_colors(statuses) -> dict[str, str]:
    """A distinct colour for every status present, sorted by :func:`status_rank`: the fixed one
    of :data:`STATUS_COLORS`, or a spare one for a status it does not know."""
    present = statuses.unique() if hasattr(statuses, "unique") else set(statuses)  # (a column: no Python loop)
    spare = iter(SPARE_COLORS * (1 + len(present) // len(SPARE_COLORS)))
    return {s: STATUS_COLORS[s] if s in STATUS_COLORS else next(spare) for s in sorted(set(present), key=status_rank)}
