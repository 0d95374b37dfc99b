"""``report.html``: one self-contained, offline, interactive page for a run, a compare, a campaign
or an envelope.

plotly.js is embedded inline (from the ``plotly`` package, ``pip install smigc[viz]``), the
figures are plain plotly JSON written here (no figure objects, so no validation cost), and
the page makes no network request. Builders are chosen by the folder's kind
(:data:`BUILDERS`; the campaign and envelope pages are in :mod:`~smigc.outputs.report_campaign`
and :mod:`~smigc.outputs.report_envelope`).

Decimation: each time series keeps, in each of :data:`BUCKETS` equal slices of its rows, the
row of its minimum and the row of its maximum (in time order), so peaks and chattering
envelopes survive; 3-D paths keep every k-th row (at most :data:`PATH_POINTS`). Values are
rounded to five significant digits of the series' largest magnitude.
"""

from __future__ import annotations

import html
import json
from collections.abc import Callable
from pathlib import Path

import numpy as np

from smigc.engine.metrics import METRIC_TABLE, MORE_METRICS, metric_cell
from smigc.outputs import atomic
from smigc.outputs.html import COLORS, cell, flatten, law_color, rounded, scenario_table, table  # noqa: F401
from smigc.outputs.rundir import Flight, RunFolder

BUCKETS = 700
"""Slices per time series; each gives at most two points."""
PATH_POINTS = 2500
"""Most points of a 3-D path."""
TARGET_COLOR = "#d62728"
PLOT_CONFIG = {"displaylogo": False, "responsive": True}

TIME_SERIES: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("LOS error [deg]", ("los_error_deg",)),
    ("range [m]", ("range_m",)),
    ("α [deg]", ("alpha_deg",)),
    ("β [deg]", ("beta_deg",)),
    ("roll, bank [deg]", ("roll_deg", "bank_deg")),
    ("load factor [g]", ("load_factor_g",)),
    ("elevator [deg]", ("elevator_deg", "elevator_cmd_deg")),
    ("aileron [deg]", ("aileron_deg", "aileron_cmd_deg")),
    ("rudder [deg]", ("rudder_deg", "rudder_cmd_deg")),
    ("throttle [-]", ("throttle",)),
    ("speed [m/s]", ("speed_mps", "ground_speed_mps")),
)
AIR_SERIES = (
    ("wind [m/s]", ("wind_north_mps", "wind_east_mps", "wind_down_mps")),
    ("gust, body axes [m/s]", ("gust_u_mps", "gust_v_mps", "gust_w_mps")),
    ("angular gust [rad/s]", ("gust_p_rps", "gust_q_rps", "gust_r_rps")),
)
"""The disturbance's panels, drawn only when the run flew in real air (not all zero)."""
STANDARD_COLUMNS = frozenset(
    {c for _, cols in AIR_SERIES for c in cols}
    | {c for _, cols in TIME_SERIES for c in cols}
    | {
        "time_s",
        "north_m",
        "east_m",
        "altitude_m",
        "target_north_m",
        "target_east_m",
        "target_altitude_m",
        "target_heading_deg",
        "pitch_deg",
        "yaw_deg",
        "gamma_deg",
        "heading_deg",
        "p_dps",
        "q_dps",
        "r_dps",
        "power_pct",
        "thrust_n",
    }
)
"""History columns every law writes; any other column is a law diagnostic and gets its own panel."""

UNIT_SUFFIXES = {"_deg": "deg", "_m": "m", "_s": "s", "_mps": "m/s", "_dps": "deg/s", "_g": "g", "_n": "N", "_pct": "%"}


def _unit(name: str) -> str:
    for suffix, unit in sorted(UNIT_SUFFIXES.items(), key=lambda kv: -len(kv[0])):
        if name.endswith(suffix):
            return unit
    return ""


def minmax_decimate(n_rows: int, values: np.ndarray, buckets: int = BUCKETS) -> np.ndarray:
    """Row indices keeping each slice's minimum and maximum (sorted, unique, first and last kept).

    Parameters
    ----------
    n_rows : int
        Number of rows.
    values : numpy.ndarray
        The series (NaN rows are never chosen as extremes unless a slice is all NaN).
    buckets : int
        Number of equal slices.
    """
    if n_rows <= 2 * buckets:
        return np.arange(n_rows)
    edges = np.linspace(0, n_rows, buckets + 1).astype(int)
    v = np.where(np.isfinite(values), values, np.nan)
    size = int(np.max(np.diff(edges)))
    pad = np.full((buckets, size), np.nan)
    idx = edges[:-1, None] + np.arange(size)[None, :]
    valid = idx < edges[1:, None]
    pad[valid] = v[idx[valid]]
    all_nan = np.all(np.isnan(pad), axis=1)
    pad[all_nan, 0] = 0.0
    lo = edges[:-1] + np.nanargmin(pad, axis=1)
    hi = edges[:-1] + np.nanargmax(pad, axis=1)
    return np.unique(np.concatenate(([0, n_rows - 1], lo, hi)))


# --------------------------------------------------------------------------- tables


def _metric_cell(key: str, value) -> str:
    return metric_cell(key, value) if value is None or isinstance(value, (int, float)) else cell(value)


def metrics_table(flights: list[Flight]) -> str:
    """Status, message, tuning parameters and every metric of each flight, one column per law:
    the rows, labels and rounding of ``metrics.md`` (:data:`smigc.engine.metrics.METRIC_TABLE`,
    :func:`smigc.engine.metrics.metric_cell`), then the metrics it leaves out, then any a newer smigc
    wrote (by their keys)."""
    metrics = [f.summary.get("metrics") or {} for f in flights]
    labelled = (*METRIC_TABLE, *MORE_METRICS)
    known = {key for _, key in labelled}
    others = [(k, k) for k in dict.fromkeys(k for m in metrics for k in m) if k not in known]
    rows = [
        ["status"] + [f.status for f in flights],
        ["message"] + [f.message for f in flights],
        ["tuning parameters"] + [cell(f.summary.get("tuning_parameters")) for f in flights],
    ]
    rows += [
        [label] + [_metric_cell(key, m.get(key)) for m in metrics]
        for label, key in (*labelled, *others)
        if any(key in m for m in metrics)
    ]
    return table(["metric"] + [f.title for f in flights], rows, "metrics")


# --------------------------------------------------------------------------- run and compare figures


def _panels(flights: list[Flight]) -> list[tuple[str, tuple[str, ...]]]:
    present = {c for f in flights for c in f.columns}
    panels = [(title, cols) for title, cols in TIME_SERIES if any(c in present for c in cols)]
    for title, cols in AIR_SERIES:
        if any(c in f.columns and np.any(np.asarray(f.columns[c]) != 0.0) for f in flights for c in cols):
            panels.append((title, cols))
    extra = list(dict.fromkeys(c for f in flights for c in f.columns if c not in STANDARD_COLUMNS))
    for col in extra:
        unit = _unit(col)
        panels.append((f"{col} [{unit}] (law diagnostic)" if unit else f"{col} (law diagnostic)", (col,)))
    return panels


def time_series_figure(flights: list[Flight]) -> dict:
    """One figure, one panel per quantity stacked on a single time axis (zoom and hover are linked)."""
    panels = _panels(flights)
    n = len(panels)
    gap = 0.012
    height = (1.0 - gap * (n - 1)) / n
    data, layout = [], {}
    for k, (title, cols) in enumerate(panels):
        axis = "y" if k == 0 else f"y{k + 1}"
        top = 1.0 - k * (height + gap)
        layout["yaxis" if k == 0 else f"yaxis{k + 1}"] = {
            "domain": [max(0.0, top - height), top],
            "title": {"text": title.replace(" [", "<br>["), "font": {"size": 11}},
            "anchor": "x",
            "zeroline": False,
        }
        for i, flight in enumerate(flights):
            for j, col in enumerate(cols):
                if col not in flight.columns or len(flight) == 0:
                    continue
                values = flight.columns[col]
                rows = minmax_decimate(len(values), values)
                dash = "solid" if j == 0 else ("dot" if col.endswith("_cmd_deg") else "dash")
                data.append(
                    {
                        "type": "scatter",
                        "mode": "lines",
                        "x": rounded(flight.time_s[rows]),
                        "y": rounded(values[rows]),
                        "name": flight.title if k == 0 and j == 0 else f"{flight.title} {col}",
                        "legendgroup": flight.law,
                        "showlegend": k == 0 and j == 0,
                        "line": {"color": law_color(i), "width": 1.4, "dash": dash},
                        "yaxis": axis,
                        "hovertemplate": f"{html.escape(col)} %{{y}}<extra>{html.escape(flight.title)}</extra>",
                    }
                )
    layout.update(
        {
            "height": 170 * n + 120,
            "margin": {"l": 90, "r": 20, "t": 90, "b": 50},
            "xaxis": {
                "title": {"text": "time [s]"},
                "anchor": f"y{n}" if n > 1 else "y",
                "showspikes": True,
                "spikemode": "across",
                "spikethickness": 1,
            },
            "hovermode": "x unified",
            "hoversubplots": "axis",
            "legend": {"orientation": "h", "x": 0.0, "y": 1.0, "yanchor": "bottom"},
            "title": {"text": "Time histories (drag to zoom: every panel follows; double-click to reset)"},
        }
    )
    return {"data": data, "layout": layout}


TRAJECTORY_ASPECT = {"x": 1.0, "y": 1.6, "z": 0.6}
"""The 3-D view's box (east, north, altitude), in plotly's units."""
DEFAULT_EYE = 1.25
"""plotly's default camera, at (1.25, 1.25, 1.25): it frames a box of aspect (1, 1, 1)."""


def trajectory_eye() -> dict[str, float]:
    """The 3-D view's camera: plotly's default direction, moved back by the box's longest side,
    so that the whole box stays in the frame (plotly's default eye frames a unit box and crops
    a longer one)."""
    distance = DEFAULT_EYE * max(TRAJECTORY_ASPECT.values())
    return {"x": distance, "y": distance, "z": distance}


def trajectory_figure(flights: list[Flight]) -> dict:
    """Rotatable 3-D paths: every law's chaser and the target (from the longest flight)."""
    data = []
    for i, flight in enumerate(flights):
        if len(flight) == 0:
            continue
        c = flight.columns
        rows = np.unique(np.append(np.arange(0, len(flight), max(1, len(flight) // PATH_POINTS)), len(flight) - 1))
        data.append(
            {
                "type": "scatter3d",
                "mode": "lines",
                "x": rounded(c["east_m"][rows]),
                "y": rounded(c["north_m"][rows]),
                "z": rounded(c["altitude_m"][rows]),
                "name": f"{flight.title} chaser",
                "line": {"color": law_color(i), "width": 4},
                "customdata": rounded(flight.time_s[rows]),
                "hovertemplate": "t %{customdata} s<br>east %{x} m<br>north %{y} m<br>alt %{z} m",
            }
        )
    longest = max(flights, key=len)
    if len(longest):
        c = longest.columns
        rows = np.unique(np.append(np.arange(0, len(longest), max(1, len(longest) // PATH_POINTS)), len(longest) - 1))
        data.append(
            {
                "type": "scatter3d",
                "mode": "lines",
                "x": rounded(c["target_east_m"][rows]),
                "y": rounded(c["target_north_m"][rows]),
                "z": rounded(c["target_altitude_m"][rows]),
                "name": "target",
                "line": {"color": TARGET_COLOR, "width": 4, "dash": "dash"},
            }
        )
        starts = [
            (f.columns["east_m"][0], f.columns["north_m"][0], f.columns["altitude_m"][0]) for f in flights if len(f)
        ]
        starts.append((c["target_east_m"][0], c["target_north_m"][0], c["target_altitude_m"][0]))
        data.append(
            {
                "type": "scatter3d",
                "mode": "markers",
                "x": [float(s[0]) for s in starts],
                "y": [float(s[1]) for s in starts],
                "z": [float(s[2]) for s in starts],
                "name": "start",
                "marker": {"size": 4, "color": "black"},
            }
        )
    layout = {
        "height": 650,
        "margin": {"l": 0, "r": 0, "t": 40, "b": 0},
        "title": {"text": "Trajectories (drag to rotate, scroll to zoom)"},
        "scene": {
            "xaxis": {"title": {"text": "east [m]"}},
            "yaxis": {"title": {"text": "north [m]"}},
            "zaxis": {"title": {"text": "altitude [m]"}},
            "aspectmode": "manual",
            "aspectratio": dict(TRAJECTORY_ASPECT),
            "camera": {"eye": trajectory_eye()},
        },
    }
    return {"data": data, "layout": layout}


def _run_sections(run: RunFolder) -> tuple[str, list[tuple[str, str, dict]]]:
    flights = list(run.flights)
    scen = [(f.title, dict(f.summary.get("scenario") or {})) for f in flights]
    title = f"{run.name}: " + " vs ".join(f.title for f in flights)
    body = [
        ("html", "Metrics", metrics_table(flights)),
        ("plot", "timeseries", time_series_figure(flights)),
        ("plot", "trajectory", trajectory_figure(flights)),
        ("html", "Scenario", scenario_table(scen) if any(s for _, s in scen) else "<p>no scenario stored</p>"),
    ]
    return title, body


def _campaign_sections(run: RunFolder) -> tuple[str, list[tuple[str, str, dict]]]:
    from smigc.outputs.report_campaign import campaign_sections

    return campaign_sections(run)


def _envelope_sections(run: RunFolder) -> tuple[str, list[tuple[str, str, dict]]]:
    from smigc.outputs.report_envelope import envelope_sections

    return envelope_sections(run)


def _study_sections(run: RunFolder) -> tuple[str, list[tuple[str, str, dict]]]:
    from smigc.outputs.report_study import study_sections

    return study_sections(run)


BUILDERS: dict[str, Callable[[RunFolder], tuple[str, list]]] = {
    "run": _run_sections,
    "compare": _run_sections,
    "campaign": _campaign_sections,
    "envelope": _envelope_sections,
    "tune": _study_sections,
    "falsify": _study_sections,
}
"""Page builder of each folder kind."""

# --------------------------------------------------------------------------- page

_CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Helvetica,Arial,sans-serif;margin:24px auto;max-width:1200px;
color:#222;padding:0 16px}
h1{font-size:1.5em}h2{font-size:1.2em;margin-top:1.6em;border-bottom:1px solid #ddd}
table{border-collapse:collapse;font-size:13px;margin:8px 0}
td,th{border:1px solid #ddd;padding:3px 8px;text-align:left}th{background:#f4f4f4}
table.metrics td:not(:first-child){text-align:right;font-variant-numeric:tabular-nums}
.plot{width:100%;margin:12px 0}.note{color:#666;font-size:12px}
"""


def _plotly_js() -> str:
    try:
        from plotly.offline import get_plotlyjs
    except ImportError:
        raise ImportError("the report needs plotly: pip install smigc[viz]") from None
    return get_plotlyjs()


def _script_json(obj) -> str:
    return json.dumps(obj, separators=(",", ":"), allow_nan=False).replace("</", "<\\/")


def report_html(run: RunFolder) -> str:
    """The whole page for a run folder (dispatching on its kind)."""
    builder = BUILDERS.get(run.kind)
    if builder is None:
        raise ValueError(f"{run.path}: no report for a {run.kind} folder")
    title, body = builder(run)
    parts = [f"<h1>{html.escape(title)}</h1>"]
    figures = {}
    for kind, name, content in body:
        if kind == "html":
            parts.append(f"<h2>{html.escape(name)}</h2>{content}")
        else:
            figures[name] = content
            parts.append(f'<div class="plot" id="{html.escape(name)}"></div>')
    from smigc import __version__

    decimated = "; time series decimated to each slice's minimum and maximum" if run.kind in ("run", "compare") else ""
    parts.append(
        f'<p class="note">Written by smigc {html.escape(__version__)} from {html.escape(str(run.path))}. '
        f"Works offline{decimated}.</p>"
    )
    script = (
        f"const FIGURES={_script_json(figures)};const CONFIG={_script_json(PLOT_CONFIG)};"
        "for(const [id,f] of Object.entries(FIGURES)){Plotly.newPlot(id,f.data,f.layout,CONFIG);}"
    )
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        '<meta name="viewport" content="width=device-width, initial-scale=1">'
        f"<title>{html.escape(title)}</title><style>{_CSS}</style>"
        f'<script type="text/javascript">{_plotly_js()}</script></head><body>\n'
        + "\n".join(parts)
        + f"\n<script>{script}</script>\n</body></html>\n"
    )


def write_report(run: RunFolder, path: str | Path | None = None) -> Path:
    """Write ``report.html`` (default ``DIR/report.html``); returns its path."""
    path = Path(path) if path is not None else run.path / "report.html"
    text = report_html(run)
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic.write_text(path, text)
    return path
