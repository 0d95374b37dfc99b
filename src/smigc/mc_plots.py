"""Campaign figures: settling-time histograms, LOS error vs settling, departed geometries."""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
from matplotlib import colormaps
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

# Figures are drawn through matplotlib's object interface on the Agg canvas: no pyplot (its
# backend machinery is 0.1 s more to import), nothing registered with a figure manager, and
# the same figures in any thread.

CAMPAIGN_FIGURES = {
    "settling": "mc_settling_histograms.png",
    "los_vs_settling": "mc_los_error_vs_settling.png",
    "departures": "mc_departed_geometries.png",
}
_TITLES = {"smigc": "SMIGC", "ppg-di": "PPG/DI"}

TITLE_LINE_IN = 0.16
"""Height of a title line in small type (8.3 pt at 1.2 line spacing, plus the title's pad share)."""

PNG_OPTIONS = {"compress_level": 1}
"""zlib level of the PNGs: level 1 encodes the three figures in a third of the default's time
(level 6) for files ~20 % larger."""


def _figure(rows: int, cols: int, width_in: float, height_in: float, *, top_in: float, hspace_in: float):
    """A figure and a rows x cols grid of axes with margins fixed in inches.

    The margins hold what the figures put around their axes (a 3-line title in small type, tick
    labels and an axis label), so no layout pass (``tight_layout``, a quarter of the drawing
    time, measuring every tick label twice) is needed.
    """
    fig = Figure(figsize=(width_in, height_in))
    FigureCanvasAgg(fig)
    left_in, right_in, bottom_in, wspace_in = 0.75, 0.2, 0.55, 0.85
    axes_w = (width_in - left_in - right_in - (cols - 1) * wspace_in) / cols
    axes_h = (height_in - top_in - bottom_in - (rows - 1) * hspace_in) / rows
    fig.subplots_adjust(
        left=left_in / width_in,
        right=1.0 - right_in / width_in,
        bottom=bottom_in / height_in,
        top=1.0 - top_in / height_in,
        wspace=wspace_in / axes_w,
        hspace=hspace_in / axes_h,
    )
    axes = fig.subplots(rows, cols, squeeze=False)
    return fig, axes


def _laws(frame):
    return list(dict.fromkeys(frame["controller"]))


def _count_phrase(counts: dict) -> str:
    return ", ".join(f"{n} {reason}" for reason, n in sorted(counts.items(), key=lambda kv: (-kv[1], kv[0])))


def settling_title(law: str, frame, name: str) -> str:
    """A histogram title that counts every member of the law's campaign.

    ``"SMIGC: 240 settled, 0 never, 60 departed (43 alpha_out_of_tables, ...)"``, plus
    the members that were not flown (invalid samples, untrimmable chasers).
    """
    completed = frame["status"] == "completed"
    settled = int((completed & frame[name].notna()).sum())
    never = int((completed & frame[name].isna()).sum())
    not_flown = frame["status"].isin(NOT_FLOWN)
    departed = frame.loc[~completed & ~not_flown, "status"].value_counts().to_dict()
    skipped = frame.loc[not_flown, "status"].value_counts().to_dict()
    title = f"{_TITLES.get(law, law)}: {settled} settled, {never} never"
    title += f", {sum(departed.values())} departed" + (f" ({_count_phrase(departed)})" if departed else "")
    if skipped:
        title += f", {sum(skipped.values())} not flown ({_count_phrase(skipped)})"
    return title


def figure_settling(frame):
    """Histograms of the LOS (5 deg, 1 deg) and range settling times, one row per law.

    Each title counts every engagement of the law: settled, never settled, departed (by
    reason) and not flown, so that the histogram's members are seen against the whole.
    """
    laws = _laws(frame)
    cols = (
        ("los_below_5deg_after_s", "LOS < 5 deg after [s]"),
        ("los_below_1deg_after_s", "LOS < 1 deg after [s]"),
        ("range_within_10m_after_s", "range within 10 m after [s]"),
    )
    titles = {
        law: [textwrap.fill(settling_title(law, frame[frame["controller"] == law], name), 60) for name, _ in cols]
        for law in laws
    }
    title_in = TITLE_LINE_IN * max(t.count("\n") + 1 for row in titles.values() for t in row) + 0.1
    fig, axes = _figure(len(laws), 3, 15.0, 3.4 * len(laws), top_in=title_in, hspace_in=title_in + 0.65)
    for i, law in enumerate(laws):
        members = frame[frame["controller"] == law]
        sub = members[members["status"] == "completed"]
        for j, (name, label) in enumerate(cols):
            values = sub[name].dropna().to_numpy()
            ax = axes[i, j]
            if len(values):
                bins = min(50, max(5, len(values) // 20))
                ax.hist(values, bins=bins, histtype="stepfilled", color="tab:blue", alpha=0.8)  # one patch, not 50
            ax.set_title(titles[law][j], fontsize="small")
            ax.set_xlabel(label)
            ax.set_ylabel("engagements")
    return fig


NOT_FLOWN = ("invalid_sample", "untrimmable")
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
_STATUS_PALETTE = (
    "tab:green",
    "tab:red",
    "tab:orange",
    "tab:purple",
    "tab:brown",
    "tab:pink",
    "black",
    "tab:olive",
    "tab:cyan",
    "tab:blue",
    "tab:gray",
    "maroon",
    "gold",
    "navy",
    "lightcoral",
)
STATUS_COLORS = dict(zip(STATUS_ORDER, _STATUS_PALETTE, strict=True))
"""One fixed colour per status, the same in every figure and campaign."""


def _status_rank(status: str) -> tuple[int, str]:
    return (STATUS_ORDER.index(status) if status in STATUS_ORDER else len(STATUS_ORDER), status)


def _status_colors(statuses):
    """A distinct colour for every status present (unknown labels get colours no status uses)."""
    spare = iter(colormaps["Set3"].colors)
    present = statuses.unique() if hasattr(statuses, "unique") else set(statuses)  # (a column: no Python loop)
    return {s: STATUS_COLORS[s] if s in STATUS_COLORS else next(spare) for s in sorted(set(present), key=_status_rank)}


def figure_los_vs_settling(frame):
    """Initial LOS error against LOS (1 deg) settling time, coloured by status.

    Engagements that never settled (or stopped) are drawn at the top edge.
    """
    laws = _laws(frame)
    fig, axes = _figure(1, len(laws), 6.5 * len(laws), 4.8, top_in=0.4, hspace_in=0.0)
    colors = _status_colors(frame["status"])
    for j, law in enumerate(laws):
        sub = frame[frame["controller"] == law]
        ax = axes[0, j]
        settle = sub["los_below_1deg_after_s"].to_numpy(dtype=float)
        top = np.nanmax(settle) * 1.08 if np.isfinite(settle).any() else 1.0
        for status, color in colors.items():
            part = sub[sub["status"] == status]
            if part.empty:
                continue
            y = part["los_below_1deg_after_s"].to_numpy(dtype=float)
            never = ~np.isfinite(y)
            y = np.where(never, top, y)
            ax.scatter(part["initial_los_error_deg"], y, s=8, color=color, label=f"{status} ({len(part)})", alpha=0.7)
        ax.axhline(top, color="grey", lw=0.5, ls=":")
        ax.set_xlabel("initial LOS error [deg]")
        ax.set_ylabel("LOS < 1 deg after [s] (top line: never)")
        ax.set_title(_TITLES.get(law, law))
        ax.legend(fontsize="small")
    return fig


def figure_departures(frame):
    """Initial LOS bearing (relative to the chaser's heading) and elevation of every
    engagement; the ones that did not complete are coloured by reason."""
    laws = _laws(frame)
    fig, axes = _figure(1, len(laws), 6.5 * len(laws), 4.8, top_in=0.4, hspace_in=0.0)
    colors = _status_colors(frame["status"])
    for j, law in enumerate(laws):
        sub = frame[frame["controller"] == law]
        ax = axes[0, j]
        heading = sub["initial_chaser_heading_deg"]
        rel = ((sub["initial_los_bearing_deg"] - heading + 180.0) % 360.0) - 180.0
        ok = sub["status"] == "completed"
        ax.scatter(
            rel[ok],
            sub.loc[ok, "initial_los_elevation_deg"],
            s=6,
            color="lightgrey",
            label=f"completed ({int(ok.sum())})",
        )
        for status, color in colors.items():
            if status == "completed":
                continue
            part = sub["status"] == status
            if part.any():
                ax.scatter(
                    rel[part],
                    sub.loc[part, "initial_los_elevation_deg"],
                    s=14,
                    color=color,
                    label=f"{status} ({int(part.sum())})",
                )
        ax.set_xlabel("initial LOS bearing relative to chaser heading [deg]")
        ax.set_ylabel("initial LOS elevation [deg]")
        ax.set_title(f"{_TITLES.get(law, law)}: initial geometries")
        ax.legend(fontsize="small")
    return fig


def write_campaign_figures(frame, out_dir: str | Path, dpi: int = 100) -> list[Path]:
    """Save the three campaign figures as PNG; returns the paths.

    Each figure is drawn and saved on a thread of its own: they share nothing but the
    read-only frame (matplotlib's font cache is per thread), and the PNG encoding and parts
    of Agg's drawing release the GIL, so the three take ~20 % less wall time than one after
    another (0.46 -> 0.37 s for 2,000 engagements), byte for byte the same files.
    """
    from concurrent.futures import ThreadPoolExecutor

    out = Path(out_dir)
    makers = (
        ("settling", figure_settling),
        ("los_vs_settling", figure_los_vs_settling),
        ("departures", figure_departures),
    )

    def save(key, maker) -> Path:
        path = out / CAMPAIGN_FIGURES[key]
        maker(frame).savefig(path, dpi=dpi, pil_kwargs=PNG_OPTIONS)
        return path

    with ThreadPoolExecutor(max_workers=len(makers), thread_name_prefix="smigc-figure") as pool:
        return list(pool.map(lambda km: save(*km), makers))
