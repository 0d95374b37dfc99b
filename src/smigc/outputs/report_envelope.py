"""The envelope page of ``report.html``: a capture-region study of ``smigc envelope``.

Read from the folder's files only (``envelope.parquet`` and ``summary.json``): the per-law
summary (capture fraction, failures by reason, median capture time, front hemisphere, peaks),
the capture criterion and the stop limits, then, for each of capture time, peak α and peak
load factor, one figure with the laws side by side on one shared colour scale:

- two axes: heat maps (first axis across, second up). Every cell's hover gives its values,
  status, reason and the run's message; each cell that is not captured is marked by its
  reason's letter (one trace per reason, so the legend names them and a click hides them). On
  grids with more than :data:`MAX_LETTERED` cells along an axis, the letters become small
  squares in the reason's colour (on the peak maps hidden until their legend entry is clicked,
  so that they do not cover the peaks);
- one axis: line plots, the laws on the same axes, failures marked at the bottom (capture
  time) or on the points (peaks).

A grid above :data:`MAX_MAP_CELLS` cells a law is shown with every *k*-th value along each
axis (said on the page); :data:`MAX_MESSAGE_CELLS` bounds the cells whose hover carries the
run's message (beyond, the hover gives the status and reason), so the page stays small.
"""

from __future__ import annotations

import html
import math

import numpy as np

from smigc.outputs.envelope_plots import shared_limits
from smigc.outputs.html import cell, law_color, rounded, scenario_table, table
from smigc.outputs.rundir import RunFolder, law_title

BEARING_PATH = "geometry.los_bearing_deg"
MAX_LETTERED = 40
"""Above this many cells along an axis, failures are small coloured squares, not letters."""
MAX_MAP_CELLS = 40_000
"""Most cells a law a heat map shows (larger grids keep every k-th value of each axis)."""
MAX_MESSAGE_CELLS = 5_000
"""Most cells a law whose hover carries the run's message."""

METRICS = (
    ("capture_time_s", "capture time [s]", "capture time (LOS < 1 deg for good after) [s]", True),
    ("peak_alpha_deg", "peak α [deg]", "peak angle of attack [deg] (to the stop in failing cells)", False),
    ("peak_load_factor_g", "peak load factor [g]", "peak load factor [g] (to the stop in failing cells)", False),
)
"""(column, short label, title, reversed colour scale) of each map."""

REASON_COLORS = {
    "departure": "#d62728",
    "abeam": "#7f7f7f",
    "ground": "#8c564b",
    "too_slow": "#b8860b",
    "collision": "#9467bd",
    "singular": "#17becf",
    "law_stop": "#1f77b4",
    "not_flown": "#444444",
}
FALLBACK_REASONS = {
    "departure": "D",
    "abeam": "A",
    "ground": "G",
    "too_slow": "S",
    "collision": "C",
    "singular": "X",
    "law_stop": "L",
    "not_flown": "N",
}


def _colorscale(name: str) -> list:
    import plotly.colors

    colours = getattr(plotly.colors.sequential, name)
    n = len(colours)
    return [[i / (n - 1), c] for i, c in enumerate(colours)]


def _axis_label(path: str) -> str:
    return f"{path} (deg from the chaser's nose)" if path == BEARING_PATH else path


def _reasons(summary: dict) -> dict[str, tuple[str, str]]:
    """Reason -> (letter, description), from ``summary.json`` (fallback: the letters alone)."""
    stored = summary.get("reasons") or {}
    out = {}
    for key, letter in FALLBACK_REASONS.items():
        entry = stored.get(key) or {}
        out[key] = (str(entry.get("letter") or letter), str(entry.get("description") or key))
    for key, entry in stored.items():
        if key not in out and key != "captured" and isinstance(entry, dict):
            out[key] = (str(entry.get("letter") or "?"), str(entry.get("description") or key))
    return out


def _laws(run: RunFolder) -> list[str]:
    frame = run.results
    stored = [law for law in (run.summary.get("controllers") or []) if law in set(frame["controller"])]
    return stored + [law for law in dict.fromkeys(frame["controller"]) if law not in stored]


def _fmt_value(v) -> str:
    return f"{v:g}" if isinstance(v, float) else str(v)


def _axis_coords(values: list) -> list:
    """Plot coordinates of an axis's values: the numbers, or the text of a text axis."""
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
        return [float(v) for v in values]
    return [str(v) for v in values]


def _stride(nx: int, ny: int) -> int:
    k = 1
    while math.ceil(nx / k) * math.ceil(ny / k) > MAX_MAP_CELLS:
        k += 1
    return k


def _law_grid(frame, law: str, metric: str, captured_only: bool, shape: tuple[int, ...]):
    """(values, reasons, statuses, messages) of one law as arrays over the cells, C order."""
    n = int(np.prod(shape))
    sub = frame[frame["controller"] == law]
    cells = sub["cell"].to_numpy(dtype=int)
    v = np.full(n, np.nan)
    raw = sub[metric].to_numpy(dtype=float)
    reasons_sub = sub["reason"].astype(str).to_numpy()
    v[cells] = np.where(reasons_sub == "captured", raw, np.nan) if captured_only else raw
    reasons = np.full(n, "not_flown", dtype=object)
    reasons[cells] = reasons_sub
    status = np.full(n, "not in the table", dtype=object)
    status[cells] = sub["status"].astype(str).to_numpy()
    message = np.full(n, "", dtype=object)
    if "message" in sub.columns:
        message[cells] = sub["message"].fillna("").astype(str).to_numpy()
    return v, reasons, status, message


def _short(text: str, width: int = 90) -> str:
    text = html.escape(text.replace("\n", " "))
    return text if len(text) <= width else text[: width - 1] + "…"


def _map_figure(run: RunFolder, laws: list[str], metric: str, label: str, title: str, reverse: bool) -> dict:
    frame = run.results
    axes = run.extra["axes"]
    ax_x, ax_y = axes
    nx, ny = len(ax_x["values"]), len(ax_y["values"])
    k = _stride(nx, ny)
    ix, iy = np.arange(0, nx, k), np.arange(0, ny, k)
    xs = [_axis_coords(ax_x["values"])[i] for i in ix]
    ys = [_axis_coords(ax_y["values"])[j] for j in iy]
    captured_only = metric == "capture_time_s"
    lo, hi = shared_limits(frame, metric, captured_only)
    reasons_info = _reasons(run.summary)
    lettered = max(len(ix), len(iy)) <= MAX_LETTERED
    with_message = len(ix) * len(iy) <= MAX_MESSAGE_CELLS
    gap = 0.06
    width = (1.0 - gap * (len(laws) - 1)) / len(laws)
    data, layout, seen = [], {}, set()
    for n_law, law in enumerate(laws):
        v, reasons, status, message = _law_grid(frame, law, metric, captured_only, (nx, ny))
        V = v.reshape(nx, ny)[np.ix_(ix, iy)].T  # rows: second axis (up), columns: first axis (across)
        R = reasons.reshape(nx, ny)[np.ix_(ix, iy)].T
        S = status.reshape(nx, ny)[np.ix_(ix, iy)].T
        M = message.reshape(nx, ny)[np.ix_(ix, iy)].T
        cell_index = np.arange(nx * ny).reshape(nx, ny)[np.ix_(ix, iy)].T
        suffix = "" if n_law == 0 else str(n_law + 1)
        xaxis, yaxis = f"x{suffix}", f"y{suffix}"
        custom = [
            [
                [
                    int(cell_index[j, i]),
                    str(R[j, i]).replace("_", " "),
                    str(S[j, i]),
                    _short(str(M[j, i])) if with_message else "",
                ]
                for i in range(len(ix))
            ]
            for j in range(len(iy))
        ]
        z = [rounded(row) for row in V]
        data.append(
            {
                "type": "heatmap",
                "x": xs,
                "y": ys,
                "z": z,
                "customdata": custom,
                "coloraxis": "coloraxis",
                "xaxis": xaxis,
                "yaxis": yaxis,
                "hoverongaps": True,
                "name": law_title(law),
                "hovertemplate": (
                    f"{html.escape(ax_x['path'])} %{{x}}<br>{html.escape(ax_y['path'])} %{{y}}<br>"
                    f"cell %{{customdata[0]}}<br>{html.escape(label)} %{{z}}<br>"
                    "reason: %{customdata[1]} (%{customdata[2]})<br>%{customdata[3]}"
                    f"<extra>{html.escape(law_title(law))}</extra>"
                ),
            }
        )
        for reason, (letter, description) in reasons_info.items():
            jj, ii = np.nonzero(R == reason)
            if not len(ii):
                continue
            first = reason not in seen
            seen.add(reason)
            trace = {
                "type": "scatter",
                "x": [xs[i] for i in ii],
                "y": [ys[j] for j in jj],
                "xaxis": xaxis,
                "yaxis": yaxis,
                "name": f"{letter}: {reason.replace('_', ' ')}",
                "legendgroup": reason,
                "showlegend": first,
                "customdata": [[int(cell_index[j, i]), str(S[j, i])] for j, i in zip(jj, ii, strict=True)],
                "hovertemplate": (
                    f"cell %{{customdata[0]}}: {html.escape(reason.replace('_', ' '))} (%{{customdata[1]}})<br>"
                    f"{html.escape(_short(description))}<extra>{html.escape(law_title(law))}</extra>"
                ),
            }
            if lettered:
                trace.update(
                    mode="markers+text",
                    text=[letter] * len(ii),
                    textfont={"color": "#000", "size": 11, "family": "sans-serif"},
                    marker={
                        "symbol": "square",
                        "size": 15,
                        "color": "rgba(255,255,255,0.75)",
                        "line": {"color": REASON_COLORS.get(reason, "#000"), "width": 2},
                    },
                )
            else:
                trace.update(
                    mode="markers",
                    marker={"symbol": "square", "size": 4, "color": REASON_COLORS.get(reason, "#000")},
                )
                if not captured_only:  # on a big peak map the marks would hide the peaks: a click shows them
                    trace["visible"] = "legendonly"
            data.append(trace)
        captured = int((reasons == "captured").sum())
        lo_x = n_law * (width + gap)
        layout[f"xaxis{suffix}"] = {
            "domain": [lo_x, lo_x + width],
            "title": {"text": _axis_label(ax_x["path"])},
            "anchor": yaxis,
            "showgrid": False,
            "zeroline": False,
            **({"type": "category"} if isinstance(xs[0], str) else {}),
        }
        layout[f"yaxis{suffix}"] = {
            "title": {"text": _axis_label(ax_y["path"]) if n_law == 0 else ""},
            "anchor": xaxis,
            "showgrid": False,
            "zeroline": False,
            **({"type": "category"} if isinstance(ys[0], str) else {}),
        }
        n_flown = int((frame["controller"] == law).sum())
        layout.setdefault("annotations", []).append(
            {
                "text": f"<b>{html.escape(law_title(law))}</b>: {captured}/{n_flown} captured",
                "xref": "paper",
                "yref": "paper",
                "x": lo_x + width / 2,
                "y": 1.0,
                "yanchor": "bottom",
                "showarrow": False,
            }
        )
    note = f" (every {k}th value of each axis shown)" if k > 1 else ""
    layout.update(
        {
            "height": 560,
            "margin": {"l": 80, "r": 20, "t": 80, "b": 120},
            "title": {"text": html.escape(title) + note, "font": {"size": 15}},
            "coloraxis": {
                "colorscale": _colorscale("Viridis" if metric == "capture_time_s" else "Magma"),
                "reversescale": reverse,
                "cmin": lo,
                "cmax": hi,
                "colorbar": {"title": {"text": html.escape(label)}},
            },
            "legend": {"orientation": "h", "x": 0.0, "y": -0.18, "yanchor": "top", "title": {"text": "not captured:"}},
            "hovermode": "closest",
            "plot_bgcolor": "#e0e0e0",
        }
    )
    return {"data": data, "layout": layout}


def _line_figure(run: RunFolder, laws: list[str], metric: str, label: str, title: str) -> dict:
    frame = run.results
    (axis,) = run.extra["axes"]
    xs_all = _axis_coords(axis["values"])
    captured_only = metric == "capture_time_s"
    lo, hi = shared_limits(frame, metric, captured_only)
    span = hi - lo
    reasons_info = _reasons(run.summary)
    data = []
    for n_law, law in enumerate(laws):
        v, reasons, status, message = _law_grid(frame, law, metric, captured_only, (len(xs_all),))
        raw = _law_grid(frame, law, metric, False, (len(xs_all),))[0]
        color = law_color(n_law)
        captured = int((reasons == "captured").sum())
        data.append(
            {
                "type": "scatter",
                "mode": "lines+markers",
                "x": xs_all,
                "y": rounded(v),
                "name": f"{law_title(law)} ({captured}/{int((frame['controller'] == law).sum())} captured)",
                "legendgroup": law,
                "line": {"color": color, "width": 2},
                "marker": {"size": 6},
                "customdata": [
                    [c, str(r).replace("_", " "), str(s), _short(str(m))]
                    for c, (r, s, m) in enumerate(zip(reasons, status, message, strict=True))
                ],
                "hovertemplate": (
                    f"{html.escape(axis['path'])} %{{x}}<br>{html.escape(label)} %{{y}}<br>cell %{{customdata[0]}}: "
                    "%{customdata[1]} (%{customdata[2]})<br>%{customdata[3]}"
                    f"<extra>{html.escape(law_title(law))}</extra>"
                ),
            }
        )
        failing = [i for i, r in enumerate(reasons) if r != "captured"]
        if not failing:
            continue
        base_y = lo - 0.07 * span * (n_law + 1)
        ys = [base_y if captured_only or not math.isfinite(raw[i]) else float(raw[i]) + 0.03 * span for i in failing]
        data.append(
            {
                "type": "scatter",
                "mode": "text",
                "x": [xs_all[i] for i in failing],
                "y": rounded(np.array(ys)),
                "text": [reasons_info.get(reasons[i], ("?", ""))[0] for i in failing],
                "textfont": {"color": color, "size": 13},
                "name": f"{law_title(law)} not captured",
                "legendgroup": law,
                "showlegend": False,
                "customdata": [[i, str(reasons[i]).replace("_", " "), str(status[i])] for i in failing],
                "hovertemplate": (
                    "cell %{customdata[0]}: not captured, %{customdata[1]} (%{customdata[2]})"
                    f"<extra>{html.escape(law_title(law))}</extra>"
                ),
            }
        )
    letters = ", ".join(
        f"{letter} {key.replace('_', ' ')}"
        for key, (letter, _) in reasons_info.items()
        if (frame["reason"] == key).any()
    )
    layout = {
        "height": 420,
        "margin": {"l": 80, "r": 20, "t": 60, "b": 90},
        "title": {"text": html.escape(title), "font": {"size": 15}},
        "xaxis": {
            "title": {"text": _axis_label(axis["path"])},
            **({"type": "category"} if isinstance(xs_all[0], str) else {}),
        },
        "yaxis": {
            "title": {"text": html.escape(label)},
            "range": [lo - 0.07 * span * (len(laws) + 1) - 0.04 * span, hi + 0.1 * span],
        },
        "hovermode": "closest",
        "legend": {"orientation": "h", "y": -0.25},
        "annotations": [
            {
                "text": "letters: why a cell is not captured" + (f" ({html.escape(letters)})" if letters else ""),
                "xref": "paper",
                "yref": "paper",
                "x": 0.0,
                "y": 1.0,
                "yanchor": "bottom",
                "showarrow": False,
                "font": {"size": 11},
            }
        ],
    }
    return {"data": data, "layout": layout}


def _summary_table(run: RunFolder, laws: list[str]) -> str:
    by = run.summary.get("by_controller") or {}
    frame = run.results
    rows = []
    for law in laws:
        s = by.get(law) or {}
        sub = frame[frame["controller"] == law]
        n = int(s.get("cells", len(sub)))
        captured = int(s.get("captured", int((sub["reason"] == "captured").sum())))
        fraction = s.get("capture_fraction", captured / n if n else None)
        ct = s.get("capture_time_s") or {}
        front = s.get("front_hemisphere") or {}
        failures = s.get("failures_by_reason")
        if failures is None:
            failures = {k: int(v) for k, v in sub.loc[sub["reason"] != "captured", "reason"].value_counts().items()}
        rows.append(
            [
                law_title(law),
                str(n),
                str(captured),
                "n/a" if fraction is None else f"{100 * fraction:.1f} %",
                cell(s.get("median_capture_time_s")),
                f"{cell(ct.get('p25'))} - {cell(ct.get('p75'))}" if ct else "n/a",
                cell(failures or "none"),
                f"{front.get('captured', 'n/a')}/{front.get('cells', 'n/a')}" if front else "n/a",
                cell((s.get("peak_alpha_deg") or {}).get("max_captured")),
                cell((s.get("peak_load_factor_g") or {}).get("max_captured")),
            ]
        )
    return table(
        [
            "law",
            "cells",
            "captured",
            "capture fraction",
            "median capture time [s]",
            "quartiles [s]",
            "failures by reason",
            "front hemisphere captured",
            "max peak α captured [deg]",
            "max peak n captured [g]",
        ],
        rows,
        "metrics",
    )


def _criterion_table(run: RunFolder) -> str:
    summary = run.summary
    crit = summary.get("capture_criterion") or {}
    rows = [[f"capture: {k}", cell(v)] for k, v in crit.items()]
    rows += [[f"stop limit: {k}", cell(v)] for k, v in (summary.get("stop_limits") or {}).items()]
    for key in ("late_window_start_s", "runner", "wall_time_s", "smigc_version"):
        if key in summary:
            rows.append([key, cell(summary[key])])
    return table(["", "value"], rows, "scenario")


def _axes_table(run: RunFolder) -> str:
    rows = []
    for a in run.extra["axes"]:
        values = a["values"]
        shown = values if len(values) <= 12 else [*values[:5], "...", *values[-5:]]
        rows.append(
            [a["path"], str(len(values)), ", ".join(_fmt_value(v) for v in shown), str(a.get("measured_from", ""))]
        )
    return table(["axis", "values", "", "measured from"], rows, "scenario")


def _reasons_table(run: RunFolder) -> str:
    frame = run.results
    rows = [
        [letter, key, description, str(int((frame["reason"] == key).sum()))]
        for key, (letter, description) in _reasons(run.summary).items()
    ]
    return table(["letter", "reason", "what it means", "cells (all laws)"], rows, "scenario")


def envelope_sections(run: RunFolder) -> tuple[str, list[tuple[str, str, object]]]:
    """Title and page sections of an envelope folder (``envelope.parquet`` + ``summary.json``)."""
    laws = _laws(run)
    axes = run.extra["axes"]
    shape = " x ".join(f"{len(a['values'])} {a['path']}" for a in axes)
    cells = int(np.prod([len(a["values"]) for a in axes]))
    base = str(run.summary.get("base") or run.name)
    title = f"Capture envelope: {cells} cells ({shape}) x {len(laws)} laws"
    intro = (
        f"<p>{html.escape(base)}. Laws: {html.escape(', '.join(law_title(law) for law in laws))}. "
        "Hover a cell for its values, status and reason; the letters mark why a cell is not captured "
        "(click a legend entry to hide it). The laws share one colour scale.</p>"
    )
    body: list[tuple[str, str, object]] = [
        ("html", "Summary", intro + _summary_table(run, laws)),
        ("html", "Capture criterion and stop limits", _criterion_table(run)),
        ("html", "Axes", _axes_table(run)),
    ]
    for metric, label, fig_title, reverse in METRICS:
        if len(axes) == 2:
            fig = _map_figure(run, laws, metric, label, fig_title, reverse)
        else:
            fig = _line_figure(run, laws, metric, label, fig_title)
        body.append(("plot", f"envelope-{metric.replace('_', '-')}", fig))
    body.append(("html", "Reasons", _reasons_table(run)))
    body.append(("html", "Base scenario", scenario_table([("base", run.scenario)]) if run.scenario else "<p>n/a</p>"))
    return title, body
