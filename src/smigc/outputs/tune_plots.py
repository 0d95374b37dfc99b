"""A tuning study's figures: best cost so far against trials, parameter importances, and the
cost over the two most important parameters."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from smigc.outputs import atomic

TUNE_FIGURES = {
    "best_so_far": "tune_best_so_far.png",
    "importances": "tune_importances.png",
    "pair": "tune_cost_over_top_pair.png",
}
PNG_OPTIONS = {"compress_level": 1}


def _figure(
    width_in: float = 6.4, height_in: float = 4.0, left_in: float = 0.8, right_in: float = 0.2
) -> tuple[Figure, object]:
    """A figure with one axes inside fixed margins (inches: room for the tick labels, the axis
    labels and the title). Fixed rather than matplotlib's constrained layout, which measures
    every text's extent: :func:`write_figures` on a 24-trial study takes 0.30 s of CPU against
    0.53 s with it (warm; docs/tune.md), drawn while the validation members fly on the same
    two cores. The left margin is capped at half the width."""
    fig = Figure(figsize=(width_in, height_in))
    FigureCanvasAgg(fig)
    left = min(left_in / width_in, 0.5)
    fig.subplots_adjust(left=left, right=1.0 - right_in / width_in, bottom=0.55 / height_in, top=1.0 - 0.35 / height_in)
    return fig, fig.add_subplot()


def figure_best_so_far(frame, title: str = "") -> Figure:
    """Every complete trial's cost (dots) and the best so far (line) against the trial number."""
    done = frame[frame["state"] == "COMPLETE"].sort_values("number")
    fig, ax = _figure()
    number, cost = done["number"].to_numpy(), done["cost"].to_numpy()
    ax.plot(number, cost, ".", color="0.6", label="trial")
    ax.step(number, np.minimum.accumulate(cost), where="post", color="C0", label="best so far")
    if len(cost):
        ax.plot(number[:1], cost[:1], "o", color="C3", label="trial 0: the defaults")
    ax.set_xlabel("trial")
    ax.set_ylabel("cost [s] (mean over the training members)")
    if len(cost) and np.nanmax(cost) > 20 * max(np.nanmin(cost), 1e-9):
        ax.set_yscale("log")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    ax.set_title(title or "best cost so far", fontsize="medium")
    return fig


def importances(study) -> dict[str, float]:
    """Optuna's parameter importances (fANOVA), or an empty dict when they cannot be computed
    (one parameter, or too few complete trials)."""
    import optuna

    complete = study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))
    names = {name for t in complete for name in t.params}
    if len(names) < 2 or len(complete) < 4:
        return {}
    try:
        return dict(optuna.importance.get_param_importances(study))
    except (RuntimeError, ValueError):
        return {}


def figure_importances(values: dict[str, float]) -> Figure:
    names = list(values)[::-1]
    longest = max((len(n) for n in names), default=4)
    fig, ax = _figure(6.4, 1.0 + 0.3 * max(len(values), 1), left_in=0.25 + 0.075 * longest)
    ax.barh(names, [values[n] for n in names], color="C0")
    ax.set_xlabel("importance (fANOVA share of the cost's variance)")
    ax.set_title("parameter importances", fontsize="medium")
    return fig


def figure_pair(frame, x: str, y: str, space: dict) -> Figure:
    """The complete trials over the two parameters ``x`` and ``y``, coloured by cost."""
    done = frame[frame["state"] == "COMPLETE"]
    fig, ax = _figure()
    cost = done["cost"].to_numpy()
    positive = cost[np.isfinite(cost) & (cost > 0)]
    norm = None
    if positive.size and positive.max() > 20 * positive.min():
        from matplotlib.colors import LogNorm

        norm = LogNorm(vmin=positive.min(), vmax=positive.max())
    dots = ax.scatter(done[f"param_{x}"], done[f"param_{y}"], c=cost, cmap="viridis_r", norm=norm, s=18)
    best = done.loc[done["cost"].idxmin()]
    ax.plot(best[f"param_{x}"], best[f"param_{y}"], "*", color="C3", markersize=14, label="best")
    fig.colorbar(dots, ax=ax, label="cost [s]")
    from matplotlib.ticker import FuncFormatter

    plain = FuncFormatter(lambda v, _: f"{v:g}")
    for set_scale, axis, name in ((ax.set_xscale, ax.xaxis, x), (ax.set_yscale, ax.yaxis, y)):
        if space[name].log:
            set_scale("log")
            axis.set_major_formatter(plain)
            axis.set_minor_formatter(plain)
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    ax.legend(fontsize="small")
    ax.set_title("cost over the two most important parameters", fontsize="medium")
    return fig


def write_figures(study, frame, space: dict, out_dir: str | Path, dpi: int = 100) -> dict:
    """Save the study's figures as PNG in ``out_dir``; returns ``{"files": [...], "importances": {...}}``.

    The importances and the pair figure need two parameters or more (and four complete trials).
    """
    out = Path(out_dir)
    values = importances(study)
    figures = [("best_so_far", figure_best_so_far(frame))]
    if values:
        figures.append(("importances", figure_importances(values)))
    ranked = list(values) or list(space)
    if len(ranked) >= 2:
        figures.append(("pair", figure_pair(frame, ranked[0], ranked[1], space)))
    files = []
    for key, fig in figures:
        path = out / TUNE_FIGURES[key]
        with atomic.replacing(path) as tmp:
            fig.savefig(tmp, dpi=dpi, pil_kwargs=PNG_OPTIONS)
        files.append(path.name)
    return {"files": files, "importances": {k: float(v) for k, v in values.items() if math.isfinite(v)}}
