"""The campaign page of ``report.html``: per-law summary, convergence rates, departures by reason,
and histograms of the settling times and peaks (bins computed here, so the page does not grow
with the number of engagements)."""

from __future__ import annotations

import numpy as np

from smigc.outputs.html import cell, law_color, rounded, scenario_table, table
from smigc.outputs.rundir import RunFolder, law_title
from smigc.outputs.status_colors import status_colors

CAMPAIGN_METRICS = (
    ("los_below_5deg_after_s", "LOS < 5 deg after [s]"),
    ("los_below_1deg_after_s", "LOS < 1 deg after [s]"),
    ("range_within_10m_after_s", "range within 10 m of R_d after [s]"),
    ("min_range_m", "minimum range [m]"),
    ("peak_alpha_deg", "peak α [deg]"),
    ("peak_abs_beta_deg", "peak |β| [deg]"),
    ("peak_load_factor_g", "peak load factor [g]"),
    ("max_los_error_after_20s_deg", "max LOS error after 20 s [deg]"),
)


def _histogram_figure(frame, laws: list[str], column: str, title: str) -> dict:
    completed = frame["status"] == "completed"
    values = {law: frame.loc[completed & (frame["controller"] == law), column].dropna().to_numpy() for law in laws}
    allv = np.concatenate([v for v in values.values() if len(v)] or [np.zeros(0)])
    data = []
    if len(allv):
        lo, hi = float(np.min(allv)), float(np.max(allv))
        edges = np.linspace(lo, hi if hi > lo else lo + 1.0, 41)
        centers = 0.5 * (edges[1:] + edges[:-1])
        for i, law in enumerate(laws):
            counts, _ = np.histogram(values[law], bins=edges)
            never = int((completed & (frame["controller"] == law) & frame[column].isna()).sum())
            data.append(
                {
                    "type": "bar",
                    "x": rounded(centers),
                    "y": counts.tolist(),
                    "width": float(edges[1] - edges[0]),
                    "name": f"{law_title(law)} ({len(values[law])} settled, {never} never)",
                    "marker": {"color": law_color(i)},
                    "opacity": 0.65,
                }
            )
    layout = {
        "height": 320,
        "barmode": "overlay",
        "margin": {"l": 60, "r": 20, "t": 40, "b": 50},
        "title": {"text": title + " (completed engagements)", "font": {"size": 14}},
        "xaxis": {"title": {"text": title}},
        "yaxis": {"title": {"text": "engagements"}},
        "legend": {"orientation": "h", "y": -0.3},
    }
    return {"data": data, "layout": layout}


def _rates_figure(summary: dict, laws: list[str]) -> dict:
    by = summary.get("by_controller") or {}
    data = []
    for key, label in (("convergence_rate_5deg", "LOS < 5 deg for good"), ("convergence_rate", "LOS < 1 deg for good")):
        data.append(
            {
                "type": "bar",
                "x": [law_title(law) for law in laws],
                "y": [by.get(law, {}).get(key) for law in laws],
                "name": label,
                "text": [cell(by.get(law, {}).get(key)) for law in laws],
                "textposition": "auto",
            }
        )
    layout = {
        "height": 340,
        "barmode": "group",
        "title": {"text": "Convergence rates"},
        "yaxis": {"title": {"text": "fraction of engagements"}, "range": [0, 1.05]},
        "margin": {"l": 60, "r": 20, "t": 40, "b": 40},
    }
    return {"data": data, "layout": layout}


def _departures_figure(frame, laws: list[str]) -> dict:
    """Stacked bars of the engagements that did not complete, per law, one colour per reason
    (:data:`smigc.outputs.status_colors.STATUS_COLORS`, as in the PNG figures); each bar names its
    reason in the legend (shown even for a single reason), on the bar and on hover."""
    colors = status_colors(frame["status"])
    reasons = [s for s in colors if s != "completed"]
    x = [law_title(law) for law in laws]
    data = []
    for reason in reasons:
        counts = [int(((frame["controller"] == law) & (frame["status"] == reason)).sum()) for law in laws]
        data.append(
            {
                "type": "bar",
                "x": x,
                "y": counts,
                "name": reason,
                "marker": {"color": colors[reason]},
                "text": [f"{reason}: {n}" if n else "" for n in counts],
                "textposition": "inside",
                "insidetextanchor": "middle",
                "hovertemplate": f"{reason}: %{{y}}<extra>%{{x}}</extra>",
            }
        )
    if not reasons:
        data.append({"type": "bar", "x": x, "y": [0] * len(laws), "name": "none"})
    layout = {
        "height": 340,
        "barmode": "stack",
        "showlegend": True,
        "legend": {"title": {"text": "reason"}},
        "uniformtext": {"minsize": 9, "mode": "hide"},
        "title": {"text": "Departures and other stops, by reason" + ("" if reasons else " (none)")},
        "yaxis": {"title": {"text": "engagements"}},
        "margin": {"l": 60, "r": 20, "t": 40, "b": 40},
    }
    return {"data": data, "layout": layout}


def campaign_sections(run: RunFolder) -> tuple[str, list[tuple[str, str, dict]]]:
    """Title and page sections of a campaign folder (``results.parquet`` + ``summary.json``)."""
    frame = run.results
    laws = list(dict.fromkeys(frame["controller"])) if len(frame) else []
    summary = run.summary
    by = summary.get("by_controller") or {}
    rows = []
    for law in laws:
        s = by.get(law, {})
        rows.append(
            [
                law_title(law),
                cell(s.get("engagements", int((frame["controller"] == law).sum()))),
                cell(s.get("completed")),
                cell(s.get("convergence_rate")),
                cell(s.get("convergence_rate_5deg")),
                cell(s.get("departures_by_reason") or "none"),
                cell(s.get("not_flown_by_reason") or "none"),
            ]
        )
    summary_table = table(
        ["law", "engagements", "completed", "rate LOS < 1 deg", "rate LOS < 5 deg", "departures", "not flown"],
        rows,
        "metrics",
    )
    disp = summary.get("dispersions") or (run.extra.get("campaign") or {}).get("dispersions") or {}
    disp_table = table(["dispersed parameter", "distribution"], [[k, cell(v)] for k, v in disp.items()], "scenario")
    title = f"{run.name}: Monte Carlo campaign, {len(frame)} flights, seed {summary.get('seed', 'n/a')}"
    body: list[tuple[str, str, dict]] = [
        ("html", "Campaign summary", summary_table),
        ("plot", "rates", _rates_figure(summary, laws)),
        ("plot", "departures", _departures_figure(frame, laws)),
    ]
    for column, label in CAMPAIGN_METRICS:
        if column in frame.columns:
            body.append(("plot", f"hist-{column}", _histogram_figure(frame, laws, column, label)))
    body.append(("html", "Dispersions", disp_table if disp else "<p>no dispersions</p>"))
    body.append(("html", "Base scenario", scenario_table([("base", run.scenario)]) if run.scenario else "<p>n/a</p>"))
    return title, body
