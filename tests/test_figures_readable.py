"""Figures a newcomer can read (issue 23, item 9): Figure 2 at true scale with tick labels apart,
Figures 4 and 5 with a zoomed panel of the first seconds and the limits dashed, one status
colour map in every campaign figure and page, envelope heat maps whose x labels stay apart.

Expected limits are the aircraft's (F-16 angle-of-attack limit 25 deg; surface position limits
21.5 / 25 / 30 deg, data README section 8), not read from the code under test.
"""

from __future__ import annotations

import dataclasses
import itertools

import matplotlib.colors as mcolors
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest

from smigc import load_scenario, simulate
from smigc.outputs import mc_plots, plots, report_campaign, status_colors
from smigc.outputs.envelope_plots import figure_map
from smigc.studies.envelope import BEARING_PATH, ELEVATION_PATH, Axis, Grid

F16_ALPHA_LIMIT_DEG = 25.0
F16_SURFACE_LIMITS_DEG = {"aileron": 21.5, "elevator": 25.0, "rudder": 30.0}


@pytest.fixture(scope="module")
def paper_runs():
    scenario = load_scenario("paper")
    return [("a) ", simulate(scenario, "ppg-di")), ("b) ", simulate(scenario, "smigc"))]


def _overlap(a, b) -> bool:
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


def _shown_tick_labels(axis, renderer):
    lo, hi = sorted(axis.get_view_interval())
    ticks = [t for t in axis.get_major_ticks() if lo <= t.get_loc() <= hi and t.label1.get_text()]
    return [t.label1.get_window_extent(renderer) for t in ticks]


# --------------------------------------------------------------------------- Figure 2


def test_trajectory_box_has_the_aspect_of_its_limits(paper_runs):
    fig = plots.figure_trajectory(paper_runs)
    for ax in fig.axes:
        spans = np.array([np.ptp(ax.get_xlim()), np.ptp(ax.get_ylim()), np.ptp(ax.get_zlim())])
        box = np.asarray(ax._box_aspect)  # the box's (x, y, z) side lengths as drawn (z is up)
        np.testing.assert_allclose(box / box[1], spans / spans[1], rtol=0.05)
        assert spans[1] > 8 * spans[0], "the paper engagement is long: north must not be squeezed to east"
    plt.close(fig)


def test_trajectory_limits_hold_every_path(paper_runs):
    fig = plots.figure_trajectory(paper_runs)
    for ax, (_, res) in zip(fig.axes, paper_runs, strict=True):
        for lims, names in zip(
            (ax.get_xlim(), ax.get_ylim(), ax.get_zlim()),
            (("east_m", "target_east_m"), ("north_m", "target_north_m"), ("altitude_m", "target_altitude_m")),
            strict=True,
        ):
            values = np.concatenate([res[n] for n in names])
            assert lims[0] <= values.min() and values.max() <= lims[1]
    plt.close(fig)


@pytest.mark.parametrize("case", ["paper", "turning target"])
def test_trajectory_tick_labels_do_not_run_together(paper_runs, case):
    runs = paper_runs
    if case == "turning target":
        turn = load_scenario("paper").model_dump()
        turn["target"]["maneuver"] = {"kind": "turn", "turn_rate_dps": 3.0}
        turn["simulation"]["duration_s"] = 60.0
        from smigc.scenario import scenario_from_dict

        runs = [("", simulate(scenario_from_dict(turn), "ppg-di"))]
    fig = plots.figure_trajectory(runs)
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
            boxes = _shown_tick_labels(axis, renderer)
            assert boxes, "every axis keeps at least one labelled tick"
            for a, b in itertools.combinations(boxes, 2):
                assert not _overlap(a, b), (axis.axis_name, a, b)
        assert len(_shown_tick_labels(ax.yaxis if case == "paper" else ax.xaxis, renderer)) >= 3
    plt.close(fig)


def test_trajectory_panels_fit_the_figure_and_each_other(paper_runs):
    fig = plots.figure_trajectory(paper_runs)
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    extents = []
    for ax in fig.axes:
        extent = plots._box_extent(ax, renderer)
        title = ax.title.get_window_extent(renderer)
        assert fig.bbox.x0 <= extent.x0 and extent.x1 <= fig.bbox.x1
        assert fig.bbox.y0 <= extent.y0 and extent.y1 <= fig.bbox.y1
        assert title.y0 >= extent.y1 - 1.0, "the title sits above its panel's box"
        extents.append(extent)
    assert not _overlap(*extents)
    plt.close(fig)


# --------------------------------------------------------------------------- Figures 4 and 5


def _grid(fig):
    """{(row, column): axes} of a figure of subplots."""
    return {(ax.get_subplotspec().rowspan.start, ax.get_subplotspec().colspan.start): ax for ax in fig.axes}


def _dashed_levels(ax) -> set[float]:
    return {round(float(line.get_ydata()[0]), 6) for line in ax.lines if line.get_linestyle() == "--"}


def test_attitude_has_a_zoomed_panel_and_the_alpha_limit(paper_runs):
    fig = plots.figure_attitude(paper_runs)
    grid = _grid(fig)
    assert max(c for _, c in grid) == 3  # a) full, a) zoom, b) full, b) zoom
    for run in (0, 1):
        full, zoom = 2 * run, 2 * run + 1
        assert grid[(0, zoom)].get_xlim() == (0.0, plots.ZOOM_S) == (0.0, 5.0)
        assert grid[(0, full)].get_xlim()[1] >= 130.0
        for row in range(3):
            assert grid[(row, zoom)].get_ylim() == grid[(row, full)].get_ylim()
        for col in (full, zoom):
            assert F16_ALPHA_LIMIT_DEG in _dashed_levels(grid[(0, col)])
        res = paper_runs[run][1]
        shown = grid[(0, zoom)].lines[0]
        assert shown.get_xdata()[0] == 0.0 and shown.get_xdata()[-1] >= 5.0  # the whole window, drawn
        np.testing.assert_array_equal(shown.get_ydata(), res["alpha_deg"][: len(shown.get_ydata())])
    labels = [t.get_text() for t in grid[(0, 2)].get_legend().get_texts()]
    assert "alpha limit 25 deg" in labels
    plt.close(fig)


def test_surfaces_have_a_zoomed_panel_and_the_position_limits(paper_runs):
    fig = plots.figure_surfaces(paper_runs)
    grid = _grid(fig)
    for row, surface in enumerate(("aileron", "elevator", "rudder")):
        limit = F16_SURFACE_LIMITS_DEG[surface]
        for col in range(4):
            assert {limit, -limit} <= _dashed_levels(grid[(row, col)]), (surface, col)
        assert grid[(row, 1)].get_xlim() == (0.0, 5.0)
    plt.close(fig)


@pytest.mark.parametrize("maker", [plots.figure_attitude, plots.figure_surfaces])
@pytest.mark.parametrize("n", [1, 2])
def test_fixed_margins_hold_every_panel_of_figures_4_and_5(paper_runs, maker, n):
    """No layout pass: each axes with its title, ticks and labels inside the figure, clear of the others."""
    fig = maker(paper_runs[-n:])
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    boxes = [ax.get_tightbbox(renderer) for ax in fig.axes]
    for box in boxes:
        assert fig.bbox.x0 - 1 <= box.x0 and box.x1 <= fig.bbox.x1 + 1
        assert fig.bbox.y0 - 1 <= box.y0 and box.y1 <= fig.bbox.y1 + 1
    for a, b in itertools.combinations(boxes, 2):
        assert min(a.x1, b.x1) - max(a.x0, b.x0) <= 1 or min(a.y1, b.y1) - max(a.y0, b.y0) <= 1
    plt.close(fig)


class _Short:
    time_s = np.arange(0.0, 3.01, 0.01)


def test_the_zoom_of_a_short_run_is_the_whole_run():
    assert plots._zoom_window(_Short()) == (0.0, 3.0)


# --------------------------------------------------------------------------- status colours


def _campaign_frame() -> pd.DataFrame:
    statuses = ["completed"] * 6 + ["alpha_out_of_tables"] * 3 + ["ground", "untrimmable"]
    n = len(statuses)
    return pd.DataFrame(
        {
            "controller": ["smigc"] * n,
            "status": statuses,
            "los_below_1deg_after_s": [5.0, 6.0, 7.0, 8.0, np.nan, np.nan] + [np.nan] * 5,
            "initial_los_error_deg": np.linspace(30.0, 60.0, n),
            "initial_chaser_heading_deg": np.zeros(n),
            "initial_los_bearing_deg": np.linspace(-40.0, 40.0, n),
            "initial_los_elevation_deg": np.linspace(-10.0, 10.0, n),
        }
    )


def _legend_colours(ax) -> dict[str, tuple]:
    legend = ax.get_legend()
    return {
        t.get_text().split(" (")[0]: mcolors.to_rgb(h.get_facecolor()[0])
        for t, h in zip(legend.get_texts(), legend.legend_handles, strict=True)
    }


def test_one_status_colour_map_in_every_campaign_figure_and_the_report():
    assert mc_plots.STATUS_COLORS is status_colors.STATUS_COLORS
    expected = {s: mcolors.to_rgb(c) for s, c in status_colors.STATUS_COLORS.items()}
    frame = _campaign_frame()
    for maker in (mc_plots.figure_los_vs_settling, mc_plots.figure_departures):
        fig = maker(frame)
        seen = _legend_colours(fig.axes[0])
        assert set(seen) == set(frame["status"]), maker.__name__
        for status, rgb in seen.items():
            assert rgb == pytest.approx(expected[status]), (maker.__name__, status)
        plt.close(fig)
    bars = report_campaign._departures_figure(frame, ["smigc"])
    named = {trace["name"]: trace for trace in bars["data"]}
    assert set(named) == {"alpha_out_of_tables", "ground", "untrimmable"}
    for status, trace in named.items():
        assert mcolors.to_rgb(trace["marker"]["color"]) == pytest.approx(expected[status])


def test_departures_bar_names_its_reason_even_alone():
    frame = _campaign_frame()
    frame = frame[frame["status"].isin(["completed", "ground"])]
    bars = report_campaign._departures_figure(frame, ["smigc"])
    (trace,) = bars["data"]
    assert bars["layout"]["showlegend"] is True  # plotly hides a single trace's legend by default
    assert trace["name"] == "ground" and trace["text"] == ["ground: 1"]
    assert "ground" in trace["hovertemplate"]


# --------------------------------------------------------------------------- envelope heat maps


@pytest.mark.parametrize(("bearings", "elevations"), [((0.0, 90.0, 180.0), (-15.0, 15.0)), ((0.0, 45.0), (0.0,))])
def test_envelope_maps_keep_their_x_labels_apart(bearings, elevations):
    grid = Grid(
        base=load_scenario("paper"),
        axes=(Axis(BEARING_PATH, bearings), Axis(ELEVATION_PATH, elevations)),
        controllers=("smigc", "ppg-di", "smigc-ep"),
    )
    cells = range(len(bearings) * len(elevations))
    frame = pd.DataFrame(
        [
            {"controller": law, "cell": c, "reason": "captured", "capture_time_s": 10.0 + c}
            | {"peak_alpha_deg": 10.0, "peak_load_factor_g": 3.0}
            for law in grid.law_names
            for c in cells
        ]
    )
    fig = figure_map(frame, grid, "capture_time_s")
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    maps = [ax for ax in fig.axes if ax.get_xlabel()]
    assert len(maps) == 3
    for left, right in itertools.pairwise(maps):
        assert not _overlap(left.xaxis.label.get_window_extent(renderer), right.xaxis.label.get_window_extent(renderer))
        assert left.xaxis.label.get_window_extent(renderer).x1 < right.get_window_extent(renderer).x0
    plt.close(fig)


# --------------------------------------------------------------------------- Figure 6


def test_disturbance_legends_cover_no_trace(paper_runs):
    res = paper_runs[1][1]
    windy = dict(res.channels) | {"wind_east_mps": np.full(len(res.time_s), 10.0)}  # flat at its panel's top
    runs = [("a) ", dataclasses.replace(res, channels=windy)), ("b) ", dataclasses.replace(res, channels=windy))]
    fig = plots.figure_disturbance(runs)
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    legends = 0
    for ax in fig.axes:
        legend = ax.get_legend().get_window_extent(renderer)
        panel = ax.get_window_extent(renderer)
        assert legend.y0 >= panel.y1 - 1.0, "the legend sits above its panel"
        if ax.get_title(loc="left"):
            assert not _overlap(legend, ax.title.get_window_extent(renderer)) and not _overlap(
                legend, ax._left_title.get_window_extent(renderer)
            )
        legends += 1
    assert legends == 6
    plt.close(fig)
