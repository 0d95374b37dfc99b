"""The paper's Figures 2-5 for one run, or side by side for several (a) PPG/DI, b) SMIGC).

Every function takes a list of ``(label, Result)`` pairs and returns a matplotlib figure
with one column per result; :func:`write_figures` saves all four as PNG, and a sixth, the
disturbance the aircraft flew through (:func:`figure_disturbance`), when a run was not in
still air.
"""

from __future__ import annotations

import textwrap
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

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


def _blank_column(axes_column, res) -> None:
    """A column for a run that stopped before its first step: the reason, not empty axes."""
    for ax in axes_column:
        ax.tick_params(left=False, bottom=False, labelleft=False, labelbottom=False)
        for spine in ax.spines.values():
            spine.set_visible(False)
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


def _trajectory_limits(runs):
    """Common (east, north, altitude) limits of every panel, so that they compare."""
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
    return lo - pad, hi + pad


def figure_trajectory(runs):
    """Figure 2: 3-D flight paths of the target and the chaser (same scales in every panel).

    A run that stopped before its first step shows where the two aircraft started, their
    headings, the line of sight and why nothing flew.
    """
    fig = plt.figure(figsize=(6.0 * len(runs), 5.0))
    lo, hi = _trajectory_limits(runs)
    for i, ((_, res), lab) in enumerate(zip(runs, _labels(runs), strict=True)):
        ax = fig.add_subplot(1, len(runs), i + 1, projection="3d")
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
        if np.all(np.isfinite(lo)):
            ax.set_xlim(lo[0], hi[0])
            ax.set_ylim(lo[1], hi[1])
            ax.set_zlim(lo[2], hi[2])
        ax.set_xlabel("east [m]")
        ax.set_ylabel("north [m]")
        ax.set_zlabel("altitude [m]")
        ax.set_title(_title(lab, res) + ("" if _flew(res) else "\n" + _nothing_flew(res)), fontsize="medium")
        ax.legend(loc="upper left", fontsize="small")
    fig.tight_layout()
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


def figure_attitude(runs):
    """Figure 4: angle of attack, roll angle and sideslip (with PPG/DI's commands)."""
    fig, axes = _columns(runs, 3, 8.0)
    for j, ((_, res), lab) in enumerate(zip(runs, _labels(runs), strict=True)):
        if not _flew(res):
            axes[0, j].set_title(_title(lab, res))
            _blank_column(axes[:, j], res)
            continue
        t = res.time_s
        axes[0, j].plot(t, res["alpha_deg"], label="alpha")
        if "alpha_cmd_deg" in res.channels:
            axes[0, j].plot(t, res["alpha_cmd_deg"], "--", label="alpha command")
        axes[1, j].plot(t, res["roll_deg"], label="roll (Euler)")
        if "bank_cmd_deg" in res.channels:
            axes[1, j].plot(t, res["bank_deg"], ":", label="bank (wind axes)")
            axes[1, j].plot(t, res["bank_cmd_deg"], "--", label="bank command")
        axes[2, j].plot(t, res["beta_deg"], label="beta")
        axes[0, j].set_ylabel("alpha [deg]")
        axes[1, j].set_ylabel("roll [deg]")
        axes[2, j].set_ylabel("beta [deg]")
        axes[2, j].set_xlabel("time [s]")
        axes[0, j].set_title(_title(lab, res))
        for ax in axes[:, j]:
            ax.grid(True, alpha=0.3)
            ax.legend(loc="upper right", fontsize="small")
    fig.tight_layout()
    return fig


def figure_surfaces(runs):
    """Figure 5: aileron, elevator and rudder commands."""
    fig, axes = _columns(runs, 3, 8.0)
    rows = (("aileron_cmd_deg", "aileron"), ("elevator_cmd_deg", "elevator"), ("rudder_cmd_deg", "rudder"))
    for j, ((_, res), lab) in enumerate(zip(runs, _labels(runs), strict=True)):
        if not _flew(res):
            axes[0, j].set_title(_title(lab, res))
            _blank_column(axes[:, j], res)
            continue
        t = res.time_s
        for i, (name, title) in enumerate(rows):
            axes[i, j].plot(t, res[name], color="tab:blue")
            axes[i, j].set_ylabel(f"{title} cmd [deg]")
            axes[i, j].grid(True, alpha=0.3)
        axes[2, j].set_xlabel("time [s]")
        axes[0, j].set_title(_title(lab, res))
    fig.tight_layout()
    return fig


def has_disturbance(res) -> bool:
    """True when ``res`` recorded wind, turbulence or a gust (any disturbance channel not zero)."""
    return any(name in res.channels and np.any(res[name] != 0.0) for row in DISTURBANCE_ROWS for name, _ in row)


def figure_disturbance(runs):
    """Figure 6: the disturbance flown through: steady wind (NED), gust velocity and rates (body).

    One column per run, each row sharing its y axis; the angular gusts in deg/s.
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
            axes[i, j].legend(loc="upper right", fontsize="small", ncol=3)
        axes[2, j].set_xlabel("time [s]")
        axes[0, j].set_title(_title(lab, res))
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
