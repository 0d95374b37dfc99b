"""Envelope figures: capture time, peak alpha and peak load factor over the grid, laws side by side.

Two axes give heat maps (first axis across, second up), one per law on a shared colour
scale, with the reason of every cell that is not captured marked by its letter
(:data:`smigc.studies.envelope.REASONS`). One axis gives line plots, the laws on the same axes.
"""

from __future__ import annotations

import math
import textwrap
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.patheffects as pe  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402
from matplotlib.font_manager import FontProperties  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

from smigc.outputs import atomic  # noqa: E402
from smigc.studies.envelope.grid import BEARING_PATH  # noqa: E402
from smigc.studies.envelope.summary import REASONS  # noqa: E402

ENVELOPE_FIGURES = {
    "capture_time_s": ("envelope_capture_time.png", "capture time (LOS < 1 deg for good after) [s]", "viridis_r"),
    "peak_alpha_deg": ("envelope_peak_alpha.png", "peak angle of attack [deg]", "magma"),
    "peak_load_factor_g": ("envelope_peak_load_factor.png", "peak load factor [g]", "magma"),
}
"""Metric -> (file name, colour-bar label, colour map)."""

LEGEND = {
    "departure": "departure (alpha, beta, min speed, pitch, non-finite)",
    "abeam": "target abeam/behind: law undefined",
    "ground": "hit the ground",
    "too_slow": "too slow: completed, never captured",
    "collision": "collision",
    "singular": "control matrix singular",
    "law_stop": "the law's own stop",
    "not_flown": "not flown (invalid cell, untrimmable)",
}
"""Short legend text of each reason."""

LABEL_CHAR_EM = 0.62
"""Width of an average label character (DejaVu Sans, mixed case and punctuation), em: the
wrapping width of the heat maps' x labels."""

MAX_LETTERED = 40
"""Above this many cells along an axis, letters would not be legible: the capture-time map
paints the failing cells by reason instead, and the peak maps outline the captured region."""

REASON_COLORS = {
    "departure": "#f2a3a3",
    "abeam": "#c2c2c2",
    "ground": "#c9a77c",
    "too_slow": "#f5dd84",
    "collision": "#b7a2dc",
    "singular": "#86cfc6",
    "law_stop": "#95c6f2",
    "not_flown": "#ffffff",
}
"""Fill of a failing cell by reason on big capture-time maps."""


def _law_title(name: str) -> str:
    from smigc.outputs.plots import law_title

    return law_title(name)


def _axis_label(path: str, width_in: float | None = None) -> str:
    """An axis's label, wrapped (at spaces) to ``width_in`` inches of label type when given, so
    that heat maps side by side do not run their x labels into one another."""
    label = f"{path} (from the chaser's nose)" if path == BEARING_PATH else path
    if width_in is None:
        return label
    size_pt = FontProperties(size=plt.rcParams["axes.labelsize"]).get_size_in_points()
    return textwrap.fill(label, max(12, int(width_in * 72.0 / (LABEL_CHAR_EM * size_pt))), break_long_words=False)


def _fmt_value(v) -> str:
    if isinstance(v, float):
        return f"{v:g}"
    return str(v)


def _ticks(ax, which: str, values) -> None:
    n = len(values)
    step = max(1, math.ceil(n / 13))
    idx = list(range(0, n, step))
    labels = [_fmt_value(values[i]) for i in idx]
    if which == "x":
        ax.set_xticks(idx, labels, rotation=45 if step > 1 or n > 9 else 0)
    else:
        ax.set_yticks(idx, labels)


def _legend_handles(reasons) -> list:
    handles = []
    for key in REASONS:
        if key == "captured" or key not in reasons:
            continue
        letter = REASONS[key][0]
        handles.append(
            Line2D([], [], marker=f"${letter}$", linestyle="none", color="k", markersize=8, label=LEGEND.get(key, key))
        )
    return handles


def shared_limits(frame, metric: str, captured_only: bool | None = None) -> tuple[float, float]:
    """One colour scale for every law: (min, max) of ``metric`` over the cells (the captured
    ones only for capture times, or when ``captured_only``), widened when flat."""
    if captured_only is None:
        captured_only = metric == "capture_time_s"
    values = frame[metric].to_numpy(dtype=float)
    if captured_only:
        values = values[frame["reason"].to_numpy() == "captured"]
    values = values[np.isfinite(values)]
    if not len(values):
        return 0.0, 1.0
    lo, hi = float(values.min()), float(values.max())
    if hi - lo < 1e-9:
        lo, hi = lo - 0.5, hi + 0.5
    return lo, hi


def figure_map(frame, grid, metric: str):
    """Heat maps of ``metric`` over a two-axis grid, one per law, shared colour scale."""
    _, label, cmap_name = ENVELOPE_FIGURES[metric]
    ax_x, ax_y = grid.axes
    nx, ny = len(ax_x.values), len(ax_y.values)
    laws = list(grid.law_names)
    vmin, vmax = shared_limits(frame, metric)
    width = min(5.2, max(3.4, 0.36 * nx + 1.6))
    height = min(5.5, max(3.0, 0.34 * ny + 1.6))
    fig, axes = plt.subplots(
        1, len(laws), figsize=(width * len(laws) + 1.4, height + 1.6), squeeze=False, layout="constrained"
    )
    cmap = plt.get_cmap(cmap_name).with_extremes(bad="0.88")
    mesh = None
    seen = set()
    lettered = max(nx, ny) <= MAX_LETTERED
    letter_size = max(4, min(8, int(110 / max(nx, ny))))
    order = [k for k in REASON_COLORS]
    reason_cmap = ListedColormap([REASON_COLORS[k] for k in order])
    for k, law in enumerate(laws):
        sub = frame[frame["controller"] == law].sort_values("cell")
        ax = axes[0, k]
        values = sub[metric].to_numpy(dtype=float)
        reasons = sub["reason"].to_numpy()
        if metric == "capture_time_s":
            values = np.where(reasons == "captured", values, np.nan)
        z = np.full(nx * ny, np.nan)
        z[sub["cell"].to_numpy()] = values
        r = np.full(nx * ny, "not_flown", dtype=object)
        r[sub["cell"].to_numpy()] = reasons
        Z = z.reshape(nx, ny).T
        Rs = r.reshape(nx, ny).T
        mesh = ax.pcolormesh(
            np.arange(nx + 1) - 0.5,
            np.arange(ny + 1) - 0.5,
            np.ma.masked_invalid(Z),
            cmap=cmap,
            vmin=vmin,
            vmax=vmax,
            shading="flat",
        )
        seen.update(set(Rs.ravel()) - {"captured"})
        if not lettered:
            if metric == "capture_time_s":
                codes = np.array([order.index(x) if x in order else np.nan for x in Rs.ravel()], dtype=float)
                ax.pcolormesh(
                    np.arange(nx + 1) - 0.5,
                    np.arange(ny + 1) - 0.5,
                    np.ma.masked_invalid(codes.reshape(ny, nx)),
                    cmap=reason_cmap,
                    vmin=-0.5,
                    vmax=len(order) - 0.5,
                    shading="flat",
                )
            elif (Rs == "captured").any():
                ax.contour(np.arange(nx), np.arange(ny), (Rs == "captured").astype(float), levels=[0.5], colors="c")
        for j in range(ny if lettered else 0):
            for i in range(nx):
                reason = Rs[j, i]
                if reason == "captured":
                    continue
                ax.text(
                    i,
                    j,
                    REASONS.get(reason, ("?", ""))[0],
                    ha="center",
                    va="center",
                    fontsize=letter_size,
                    fontweight="bold",
                    color="k",
                    path_effects=[pe.withStroke(linewidth=1.5, foreground="w")],
                )
        _ticks(ax, "x", ax_x.values)
        _ticks(ax, "y", ax_y.values)
        ax.set_xlim(-0.5, nx - 0.5)
        ax.set_ylim(-0.5, ny - 0.5)
        ax.set_xlabel(_axis_label(ax_x.path, 0.85 * width))
        if k == 0:
            ax.set_ylabel(_axis_label(ax_y.path))
        captured = int((reasons == "captured").sum())
        ax.set_title(f"{_law_title(law)}: {captured}/{len(sub)} captured", fontsize="medium")
    fig.colorbar(mesh, ax=axes[0, :].tolist(), label=label, shrink=0.9)
    if lettered:
        handles = _legend_handles(seen)
    elif metric == "capture_time_s":
        handles = [Patch(facecolor=REASON_COLORS[k], edgecolor="0.5", label=LEGEND[k]) for k in order if k in seen]
    else:
        handles = [Line2D([], [], color="c", label="edge of the captured region")]
    if handles:
        fig.legend(handles=handles, loc="outside lower center", ncol=min(2, len(handles)), fontsize="small")
    fig.suptitle(_suptitle(grid, metric), fontsize="medium")
    return fig


def figure_lines(frame, grid, metric: str):
    """``metric`` along a one-axis grid, the laws on the same axes; failures marked by letter."""
    _, label, _ = ENVELOPE_FIGURES[metric]
    (axis,) = grid.axes
    fig, ax = plt.subplots(figsize=(8.0, 4.8))
    x_numeric = axis.numeric
    xs_all = np.asarray(axis.values, dtype=float) if x_numeric else np.arange(len(axis.values), dtype=float)
    seen = set()
    colors = plt.get_cmap("tab10")
    lo, hi = shared_limits(frame, metric)
    span = hi - lo + 1e-9
    laws = list(grid.law_names)
    bottom = lo - 0.07 * span * len(laws)
    for k, law in enumerate(laws):
        base_y = lo - 0.07 * span * (k + 1)
        sub = frame[frame["controller"] == law].sort_values("cell")
        xs = xs_all[sub["cell"].to_numpy()]
        y = sub[metric].to_numpy(dtype=float)
        reasons = sub["reason"].to_numpy()
        ok = reasons == "captured"
        color = colors(k % 10)
        shown = np.where(ok, y, np.nan) if metric == "capture_time_s" else y
        ax.plot(xs, shown, "-o", color=color, ms=4, label=f"{_law_title(law)} ({int(ok.sum())}/{len(sub)} captured)")
        for x, v, reason in zip(xs, y, reasons, strict=True):
            if reason == "captured":
                continue
            seen.add(reason)
            on_point = metric != "capture_time_s" and math.isfinite(v)
            ax.annotate(
                REASONS.get(reason, ("?", ""))[0],
                (x, v if on_point else base_y),
                xytext=(0, 6 if on_point else 0),
                textcoords="offset points",
                color=color,
                ha="center",
                va="center",
                fontsize=8,
                fontweight="bold",
            )
    if not x_numeric:
        ax.set_xticks(xs_all, [str(v) for v in axis.values])
    pad = 0.04 * (xs_all.max() - xs_all.min()) if len(xs_all) > 1 else 0.5
    ax.set_xlim(xs_all.min() - pad, xs_all.max() + pad)
    ax.set_ylim(bottom - 0.04 * span, hi + 0.08 * span)
    if metric == "capture_time_s":
        ax.axhline(lo - 0.035 * span, color="0.6", lw=0.6, ls=":")
    ax.set_xlabel(_axis_label(axis.path))
    ax.set_ylabel(label)
    ax.grid(alpha=0.3)
    handles = ax.get_legend_handles_labels()[0] + _legend_handles(seen)
    ax.legend(handles=handles, fontsize="small", loc="best")
    ax.set_title(_suptitle(grid, metric), fontsize="medium")
    fig.tight_layout()
    return fig


def _suptitle(grid, metric: str) -> str:
    what = {
        "capture_time_s": "capture time (the cells not captured are marked by why)",
        "peak_alpha_deg": "peak alpha (to the stop in failing cells)",
        "peak_load_factor_g": "peak load factor (to the stop in failing cells)",
    }[metric]
    return f"{what}\n{grid.base_description}"


def write_envelope_figures(frame, grid, out_dir: str | Path, dpi: int = 100) -> list[Path]:
    """Save the capture-time, peak-alpha and peak-load maps (or lines, for one axis) as PNG."""
    out = Path(out_dir)
    paths = []
    for metric, (name, _, _) in ENVELOPE_FIGURES.items():
        fig = figure_map(frame, grid, metric) if len(grid.axes) == 2 else figure_lines(frame, grid, metric)
        path = out / name
        with atomic.replacing(path) as tmp:
            fig.savefig(tmp, dpi=dpi)
        plt.close(fig)
        paths.append(path)
    return paths
