"""The paper's Figures 2-5 for one run, or side by side for several (a) PPG/DI, b) SMIGC).

Every function takes a list of ``(label, Result)`` pairs and returns a matplotlib figure
with one column per result; :func:`write_figures` saves all four as PNG, and a sixth, the
disturbance the aircraft flew through (:func:`figure_disturbance`), when a run was not in
still air.
"""

from __future__ import annotations

import math
import textwrap
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.text import Text  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402
from matplotlib.transforms import Bbox  # noqa: E402
from mpl_toolkits.mplot3d import proj3d  # noqa: E402

from smigc.f16.actuators import POSITION_LIMIT_DEG, SURFACES  # noqa: E402
from smigc.outputs import atomic  # noqa: E402

FIGURE_FILES = {
    "trajectory": "fig2_trajectory.png",
    "range_los": "fig3_range_los.png",
    "attitude": "fig4_alpha_roll_beta.png",
    "surfaces": "fig5_surface_commands.png",
}

DISTURBANCE_FILE = "fig6_disturbance.png"
"""Written beside Figures 2-5 only when a run met wind, turbulence or a gust."""

DISTURBANCE_ROWS = (
    (("wind_north_mps", "north"), ("wind_east_mps", "east"), ("wind_down_mps", "down")),
    (("gust_u_mps", "u"), ("gust_v_mps", "v"), ("gust_w_mps", "w")),
    (("gust_p_rps", "p"), ("gust_q_rps", "q"), ("gust_r_rps", "r")),
)
"""The disturbance channels, by row of :func:`figure_disturbance` (channel, legend label)."""

_DISTURBANCE_UNITS = ("steady wind, NED [m/s]", "gust velocity, body [m/s]", "gust rates, body [deg/s]")

_LAW_TITLES = {"smigc": "SMIGC", "ppg-di": "PPG/DI", "smigc-sta": "SMIGC-STA", "smigc-ep": "SMIGC-EP"}


def law_title(name: str) -> str:
    """How figures and tables name a law (a user's law by its own name)."""
    return _LAW_TITLES.get(name, name)


def _title(label: str, result) -> str:
    law = law_title(result.controller)
    tail = "" if result.completed else f"  [stopped: {result.status.label}]"
    return f"{label}{law}{tail}"


def _labels(runs):
    if len(runs) == 1:
        return [""]
    return [f"{chr(ord('a') + i)}) " for i in range(len(runs))]


def _flew(res) -> bool:
    return len(res.time_s) > 0


def _nothing_flew(res) -> str:
    return "nothing flew:\n" + textwrap.fill(res.message, 48)


def _blank_column(axes_column, res, say: bool = True) -> None:
    """A column for a run that stopped before its first step: the reason (unless ``say`` is
    False: a zoomed column beside the one that says it), not empty axes."""
    for ax in axes_column:
        ax.tick_params(left=False, bottom=False, labelleft=False, labelbottom=False)
        for spine in ax.spines.values():
            spine.set_visible(False)
    if not say:
        return
    axes_column[0].text(
        0.5, 0.5, _nothing_flew(res), transform=axes_column[0].transAxes, ha="center", va="center", fontsize="small"
    )


def _initial_points(res):
    """Initial (east, north, altitude) of the chaser and the target from the scenario, m."""
    c = res.scenario.chaser
    tn, te, th = res.scenario.target_position_m()
    return (c.east_m, c.north_m, c.altitude_m), (te, tn, th)


def _draw_initial_geometry(ax, res, span: float) -> None:
    """The chaser and target where they started, their headings and the LOS, in 3-D."""
    chaser, target = _initial_points(res)
    arrow = 0.15 * span
    for (e, n, h), heading, color, name in (
        (chaser, res.scenario.chaser.heading_deg, "tab:blue", "chase UAV (start, heading)"),
        (target, res.scenario.target.heading_deg, "tab:red", "target (start, heading)"),
    ):
        psi = np.radians(heading)
        ax.scatter([e], [n], [h], color=color, s=25, label=name)
        ax.plot([e, e + arrow * np.sin(psi)], [n, n + arrow * np.cos(psi)], [h, h], color=color, lw=2)
    ax.plot(*zip(chaser, target, strict=True), ":", color="grey", label="line of sight")


_CHASER_XYZ = ("east_m", "north_m", "altitude_m")
_TARGET_XYZ = ("target_east_m", "target_north_m", "target_altitude_m")


TRAJECTORY_WIDTH_IN = 11.0
TRAJECTORY_ROW_IN = 3.0
"""Figure 2's size: one full-width row per run, since an engagement at true scale is long and flat."""
MIN_SPAN_FRACTION = 0.1
"""Figure 2's shortest axis spans at least this fraction of its longest (a level flight's
altitude axis then has room for its tick labels)."""
TICK_SPACING = 1.3
"""Figure 2's neighbouring tick labels are this many times farther apart than where they would touch."""


def _trajectory_limits(runs):
    """Common (east, north, altitude) limits of every panel, so that they compare: the paths
    with a margin, each axis widened about its centre to :data:`MIN_SPAN_FRACTION` of the
    longest."""
    lo = np.full(3, np.inf)
    hi = np.full(3, -np.inf)
    for _, res in runs:
        if _flew(res):
            for names in (_CHASER_XYZ, _TARGET_XYZ):
                pts = np.column_stack([res[n] for n in names])
                lo, hi = np.minimum(lo, pts.min(axis=0)), np.maximum(hi, pts.max(axis=0))
        elif res.scenario is not None:
            for pt in _initial_points(res):
                lo, hi = np.minimum(lo, pt), np.maximum(hi, pt)
    pad = np.maximum(0.05 * (hi - lo), 10.0)
    lo, hi = lo - pad, hi + pad
    widen = np.maximum(MIN_SPAN_FRACTION * np.max(hi - lo) - (hi - lo), 0.0)
    return lo - widen / 2, hi + widen / 2


def _trajectory_view(lo, hi) -> tuple[float, float]:
    """(elevation, azimuth) in deg that lays the longer horizontal axis across the panel."""
    east, north = hi[0] - lo[0], hi[1] - lo[1]
    return (28.0, -18.0) if north >= east else (28.0, -72.0)


def _equal_axes(ax, lo, hi) -> None:
    """Limits ``lo``..``hi`` with one metre the same length on every axis (the box's sides in
    the ratio of the limits' spans)."""
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    ax.set_box_aspect(tuple(hi - lo))
    ax.view_init(*_trajectory_view(lo, hi))


def _box_extent(ax, renderer) -> Bbox:
    """Display extent of a 3-D axes' box (its eight corners: the panes reach past the axes
    lines), ticks and axis labels."""
    corners = np.array(np.meshgrid(ax.get_xlim(), ax.get_ylim(), ax.get_zlim())).reshape(3, -1)
    x, y, _ = proj3d.proj_transform(*corners, ax.get_proj())
    xy = ax.transData.transform(np.column_stack([x, y]))
    box = Bbox.from_extents(*xy.min(axis=0), *xy.max(axis=0))
    return Bbox.union([box, *(a.get_tightbbox(renderer) for a in (ax.xaxis, ax.yaxis, ax.zaxis))])


def _label_clearance(axis, renderer, ticks, ux: float, uy: float) -> float:
    """How far apart along an axis of direction (ux, uy) on screen two of its tick labels must
    be not to overlap (the longest of ``ticks``' labels): their boxes must clear either across
    or up, px."""
    text = max((f"{t:g}".replace("-", "\u2212") for t in ticks), key=len)
    label = Text(text=text, fontproperties=axis.get_major_ticks()[0].label1.get_fontproperties(), figure=axis.figure)
    size = label.get_window_extent(renderer)
    return min(size.width / ux if ux > 1e-9 else math.inf, size.height / uy if uy > 1e-9 else math.inf)


def _set_ticks(ax, renderer, stretch: float) -> None:
    """As many ticks on each axis as its drawn length (once the box is zoomed by ``stretch``)
    holds with their labels apart: neighbouring labels at least :data:`TICK_SPACING` times
    the distance at which they would touch."""
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        line = axis.line.get_window_extent(renderer)
        drawn = math.hypot(line.width, line.height)
        if drawn <= 0:
            continue
        length, ux, uy = stretch * drawn, line.width / drawn, line.height / drawn
        lo, hi = sorted(axis.get_view_interval())
        for nbins in range(10, 0, -1):
            locator = MaxNLocator(nbins=nbins, steps=[1, 2, 2.5, 5, 10], min_n_ticks=1)
            ticks = locator.tick_values(lo, hi)
            shown = ticks[(ticks >= lo) & (ticks <= hi)]
            if len(shown) < 2:
                break
            step = length * (ticks[1] - ticks[0]) / (hi - lo)
            if step >= TICK_SPACING * _label_clearance(axis, renderer, shown, ux, uy):
                break
        axis.set_major_locator(locator)


def _fit_to_panels(fig, axes, aspect) -> None:
    """Zoom each 3-D box (keeping its aspect) until it fills its panel with its ticks and
    labels, centred in it, with the title at the panel's top.

    A 3-D axes draws into a square; a long, flat engagement at true scale fills a fraction of
    it, so the box is zoomed past the square, measured from a draw, twice (the tick labels do
    not scale with the zoom; the second pass also sets the ticks for the drawn lengths). The
    data are drawn unclipped, since they reach past the square.
    """
    zoom = [1.0] * len(axes)
    renderer = fig.canvas.get_renderer()
    for fit in range(2):
        fig.draw_without_rendering()
        for k, (ax, panel) in enumerate(axes):
            box = _box_extent(ax, renderer)
            room = panel.transformed(fig.transFigure)
            scale = 0.93 * min(room.width / box.width, room.height / box.height)
            if fit:
                _set_ticks(ax, renderer, scale)
            zoom[k] *= scale
            ax.set_box_aspect(tuple(aspect), zoom=zoom[k])
            # the box scales about the axes' centre: move that so the scaled box is centred
            centre = np.array([ax.bbox.x0 + ax.bbox.x1, ax.bbox.y0 + ax.bbox.y1]) / 2
            offset = np.array([box.x0 + box.x1, box.y0 + box.y1]) / 2 - centre
            target = np.array([room.x0 + room.x1, room.y0 + room.y1]) / 2
            shift = (target - offset * scale - centre) / np.array([fig.bbox.width, fig.bbox.height])
            pos = ax.get_position(original=True)
            ax.set_position([pos.x0 + shift[0], pos.y0 + shift[1], pos.width, pos.height])
    for ax, panel in axes:
        ax.apply_aspect()
        active = ax.get_position()
        ax.set_title(ax.get_title(), fontsize="medium", y=(panel.y1 - active.y0) / active.height, va="bottom")
        for artist in (*ax.lines, *ax.collections):
            artist.set_clip_on(False)


def figure_trajectory(runs):
    """Figure 2: 3-D flight paths of the target and the chaser, at true scale (one metre the
    same length on every axis), with the same limits in every panel; a row per run.

    A run that stopped before its first step shows where the two aircraft started, their
    headings, the line of sight and why nothing flew.
    """
    n = len(runs)
    fig = plt.figure(figsize=(TRAJECTORY_WIDTH_IN, TRAJECTORY_ROW_IN * n))
    lo, hi = _trajectory_limits(runs)
    finite = bool(np.all(np.isfinite(lo)))
    axes = []
    for i, ((_, res), lab) in enumerate(zip(runs, _labels(runs), strict=True)):
        title = _title(lab, res) + ("" if _flew(res) else "\n" + _nothing_flew(res))
        top = 1.0 - i / n
        title_h = (0.25 * (title.count("\n") + 1) + 0.15) / (TRAJECTORY_ROW_IN * n)
        panel = Bbox.from_extents(0.0, top - 1.0 / n, 1.0, top - title_h)
        ax = fig.add_axes(panel.bounds, projection="3d")
        if _flew(res):
            ax.plot(res["east_m"], res["north_m"], res["altitude_m"], label="chase UAV", color="tab:blue")
            ax.plot(
                res["target_east_m"],
                res["target_north_m"],
                res["target_altitude_m"],
                "--",
                label="target",
                color="tab:red",
            )
            ax.scatter([res["east_m"][0]], [res["north_m"][0]], [res["altitude_m"][0]], color="tab:blue", s=15)
            ax.scatter(
                [res["target_east_m"][0]],
                [res["target_north_m"][0]],
                [res["target_altitude_m"][0]],
                color="tab:red",
                s=15,
            )
        elif res.scenario is not None:
            _draw_initial_geometry(ax, res, float(np.max(hi[:2] - lo[:2])))
        if finite:
            _equal_axes(ax, lo, hi)
        ax.set_xlabel("east [m]")
        ax.set_ylabel("north [m]", labelpad=18)
        ax.set_zlabel("altitude [m]")
        ax.set_title(title, fontsize="medium")
        ax.legend(loc="upper left", fontsize="small", bbox_to_anchor=(0.01, panel.y1), bbox_transform=fig.transFigure)
        axes.append((ax, panel))
    if finite:
        _fit_to_panels(fig, axes, hi - lo)
    return fig


def _columns(runs, nrows, height):
    """One column per run; every row shares its y axis, so that panels a) and b) compare."""
    fig, axes = plt.subplots(
        nrows, len(runs), figsize=(6.0 * len(runs), height), sharex="col", sharey="row", squeeze=False
    )
    return fig, axes


def figure_range_los(runs):
    """Figure 3: relative distance and LOS error angle."""
    fig, axes = _columns(runs, 2, 6.0)
    for j, ((_, res), lab) in enumerate(zip(runs, _labels(runs), strict=True)):
        if not _flew(res):
            axes[0, j].set_title(_title(lab, res))
            _blank_column(axes[:, j], res)
            continue
        t = res.time_s
        desired = res.scenario.range_keeper.desired_range_m
        axes[0, j].plot(t, res["range_m"], color="tab:blue")
        axes[0, j].axhline(desired, color="k", ls=":", lw=1, label=f"R_d = {desired:g} m")
        axes[0, j].set_ylabel("range [m]")
        axes[0, j].legend()
        axes[0, j].set_title(_title(lab, res))
        axes[1, j].plot(t, res["los_error_deg"], color="tab:blue")
        axes[1, j].set_ylabel("LOS error [deg]")
        axes[1, j].set_xlabel("time [s]")
        for ax in axes[:, j]:
            ax.grid(True, alpha=0.3)
    fig.tight_layout()
    return fig


ZOOM_S = 5.0
"""Figures 4 and 5 draw the first this many seconds again in a panel of their own: the laws
differ most there (SMIGC's LOS error is below 5 deg after 2.7 s of the paper's 130 s)."""

ALPHA_LIMIT_DEG = 25.0
"""The F-16's angle-of-attack limit (its flight-control system's; SMIGC-EP's ``alpha_max_deg``),
dashed on Figure 4."""


def _zoomed_columns(runs, nrows, height):
    """Per run a column over the whole run and, beside it, a narrower one over its first
    :data:`ZOOM_S`; every row shares its y axis. Returns the figure and the two grids of axes
    (rows x runs)."""
    n = len(runs)
    width = 8.5 * n
    left_in, right_in, top_in, bottom_in, wspace_in, hspace_in = 0.8, 0.15, 0.35, 0.55, 0.4, 0.2
    fig, axes = plt.subplots(
        nrows,
        2 * n,
        figsize=(width, height),
        sharex="col",
        sharey="row",
        squeeze=False,
        width_ratios=[2.3, 1.0] * n,
    )
    # margins fixed in inches (only the first column has y tick labels, only the last row x
    # ones): no layout pass, which would measure every tick label of the 6 n axes twice
    mean_w = (width - left_in - right_in - (2 * n - 1) * wspace_in) / (2 * n)
    mean_h = (height - top_in - bottom_in - (nrows - 1) * hspace_in) / nrows
    fig.subplots_adjust(
        left=left_in / width,
        right=1.0 - right_in / width,
        top=1.0 - top_in / height,
        bottom=bottom_in / height,
        wspace=wspace_in / mean_w,
        hspace=hspace_in / mean_h,
    )
    return fig, axes[:, 0::2], axes[:, 1::2]


def _zoom_window(res) -> tuple[float, float]:
    """The zoomed panels' time limits: the first :data:`ZOOM_S` of the run (all of a shorter one)."""
    end = float(res.time_s[-1])
    return 0.0, (min(ZOOM_S, end) if end > 0.0 else ZOOM_S)


def _finish_zoom(full, zoom, res) -> None:
    """Shade the zoomed window on the full panels, set the zoomed panels' limits and title."""
    lo, hi = _zoom_window(res)
    for ax in full:
        ax.axvspan(lo, hi, color="0.5", alpha=0.1, lw=0)
    for ax in zoom:
        ax.set_xlim(lo, hi)
        ax.grid(True, alpha=0.3)
    zoom[0].set_title(f"first {hi - lo:g} s", fontsize="medium")
    zoom[-1].set_xlabel("time [s]")


def _rows(res, zoomed: bool) -> slice:
    """The history rows a panel draws: all, or those of the zoomed window (one past its end)."""
    if not zoomed:
        return slice(None)
    return slice(0, int(np.searchsorted(res.time_s, _zoom_window(res)[1], side="right")) + 1)


def _attitude_panels(axes, res, zoomed: bool = False) -> None:
    rows = _rows(res, zoomed)
    t = res.time_s[rows]
    axes[0].plot(t, res["alpha_deg"][rows], label="alpha")
    if "alpha_cmd_deg" in res.channels:
        axes[0].plot(t, res["alpha_cmd_deg"][rows], "--", label="alpha command")
    axes[0].axhline(ALPHA_LIMIT_DEG, color="tab:red", ls="--", lw=0.9, label=f"alpha limit {ALPHA_LIMIT_DEG:g} deg")
    axes[1].plot(t, res["roll_deg"][rows], label="roll (Euler)")
    if "bank_cmd_deg" in res.channels:
        axes[1].plot(t, res["bank_deg"][rows], ":", label="bank (wind axes)")
        axes[1].plot(t, res["bank_cmd_deg"][rows], "--", label="bank command")
    axes[2].plot(t, res["beta_deg"][rows], label="beta")


def _three_row_figure(runs, draw, label):
    """Figures 4 and 5: three rows per run, over the whole run and its first :data:`ZOOM_S`.
    ``draw(axes, res, zoomed=False)`` plots a column's three panels, ``label(axes)`` labels the
    full column's; a run that did not fly gets blank columns that say why."""
    fig, full, zoom = _zoomed_columns(runs, 3, 8.0)
    for j, ((_, res), lab) in enumerate(zip(runs, _labels(runs), strict=True)):
        full[0, j].set_title(_title(lab, res))
        if not _flew(res):
            _blank_column(full[:, j], res)
            _blank_column(zoom[:, j], res, say=False)
            continue
        draw(full[:, j], res)
        draw(zoom[:, j], res, zoomed=True)
        label(full[:, j])
        full[2, j].set_xlabel("time [s]")
        _finish_zoom(full[:, j], zoom[:, j], res)
    return fig


_ATTITUDE_LEGENDS = ("center right", "upper right", "upper right")
"""Where Figure 4's legends go, by row (alpha's clear of its limit line)."""


def figure_attitude(runs):
    """Figure 4: angle of attack (with the F-16's limit, :data:`ALPHA_LIMIT_DEG`), roll angle
    and sideslip (with PPG/DI's commands), over the whole run and its first :data:`ZOOM_S`."""

    def label(axes) -> None:
        names = ("alpha [deg]", "roll [deg]", "beta [deg]")
        for ax, name, where in zip(axes, names, _ATTITUDE_LEGENDS, strict=True):
            ax.set_ylabel(name)
            ax.grid(True, alpha=0.3)
            ax.legend(loc=where, fontsize="small")

    return _three_row_figure(runs, _attitude_panels, label)


_SURFACE_ROWS = (("aileron_cmd_deg", "aileron"), ("elevator_cmd_deg", "elevator"), ("rudder_cmd_deg", "rudder"))


def _surface_panels(axes, res, zoomed: bool = False) -> None:
    rows = _rows(res, zoomed)
    for ax, (name, surface) in zip(axes, _SURFACE_ROWS, strict=True):
        limit = float(POSITION_LIMIT_DEG[SURFACES.index(surface)])
        ax.plot(res.time_s[rows], res[name][rows], color="tab:blue", label="command")
        ax.axhline(limit, color="tab:red", ls="--", lw=0.9, label=f"position limit \u00b1{limit:g} deg")
        ax.axhline(-limit, color="tab:red", ls="--", lw=0.9)


def figure_surfaces(runs):
    """Figure 5: aileron, elevator and rudder commands with the surfaces' position limits
    (:data:`smigc.f16.actuators.POSITION_LIMIT_DEG`), over the whole run and its first
    :data:`ZOOM_S`."""

    def label(axes) -> None:
        for ax, (_, surface) in zip(axes, _SURFACE_ROWS, strict=True):
            ax.set_ylabel(f"{surface} cmd [deg]")
            ax.grid(True, alpha=0.3)
            ax.legend(loc="upper right", bbox_to_anchor=(1.0, 0.92), fontsize="small")  # below the limit

    return _three_row_figure(runs, _surface_panels, label)


def has_disturbance(res) -> bool:
    """True when ``res`` recorded wind, turbulence or a gust (any disturbance channel not zero)."""
    return any(name in res.channels and np.any(res[name] != 0.0) for row in DISTURBANCE_ROWS for name, _ in row)


def figure_disturbance(runs):
    """Figure 6: the disturbance flown through: steady wind (NED), gust velocity and rates (body).

    One column per run, each row sharing its y axis; the angular gusts in deg/s. The legends
    sit above their panels, where they cover no trace.
    """
    fig, axes = _columns(runs, 3, 8.0)
    for j, ((_, res), lab) in enumerate(zip(runs, _labels(runs), strict=True)):
        if not _flew(res):
            axes[0, j].set_title(_title(lab, res))
            _blank_column(axes[:, j], res)
            continue
        t = res.time_s
        for i, row in enumerate(DISTURBANCE_ROWS):
            scale = np.degrees(1.0) if i == 2 else 1.0
            for name, label in row:
                if name in res.channels:
                    axes[i, j].plot(t, res[name] * scale, lw=0.8, label=label)
            axes[i, j].set_ylabel(_DISTURBANCE_UNITS[i])
            axes[i, j].grid(True, alpha=0.3)
            # above the panel, outside it: a steady wind is a flat line at the top of its panel
            axes[i, j].legend(
                loc="lower right", bbox_to_anchor=(1.0, 1.0), fontsize="small", ncol=3, frameon=False, borderaxespad=0.1
            )
        axes[2, j].set_xlabel("time [s]")
        axes[0, j].set_title(_title(lab, res), loc="left")  # clear of the legend on the right
    fig.tight_layout()
    return fig


_MAKERS = {
    "trajectory": figure_trajectory,
    "range_los": figure_range_los,
    "attitude": figure_attitude,
    "surfaces": figure_surfaces,
}


def write_figures(runs, out_dir: str | Path, dpi: int = 110) -> list[Path]:
    """Save Figures 2-5 for ``runs`` (list of ``(label, Result)``) as PNG; returns the paths.

    When any run met a disturbance (:func:`has_disturbance`), Figure 6 too
    (:data:`DISTURBANCE_FILE`, last in the list); in still air it is not written.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    runs = [(label, res) for label, res in runs if res.channels]
    if not runs:
        return []
    paths = []
    for key, maker in _MAKERS.items():
        fig = maker(runs)
        path = out / FIGURE_FILES[key]
        with atomic.replacing(path) as tmp:
            fig.savefig(tmp, dpi=dpi)
        plt.close(fig)
        paths.append(path)
    if any(has_disturbance(res) for _, res in runs):
        fig = figure_disturbance(runs)
        path = out / DISTURBANCE_FILE
        with atomic.replacing(path) as tmp:
            fig.savefig(tmp, dpi=dpi)
        plt.close(fig)
        paths.append(path)
    return paths
