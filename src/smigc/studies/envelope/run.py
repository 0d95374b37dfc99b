"""Flying an envelope: small grids with one :func:`smigc.studies.batch.run` per law (all cells at
once, on numba's threads); big grids (more than :data:`BIG_GRID_CELLS` cells, or when Dask
workers, a scheduler or ``resume`` are asked for) through the Monte Carlo machinery
(:func:`smigc.studies.montecarlo.execute`): chunks of cells written to ``DIR/chunks/`` as they
finish, local or remote Dask workers, ``--resume`` and a progress bar.

Outputs (:func:`write_envelope`): ``envelope.parquet`` (one row per cell and law),
``summary.json`` and the figures of :mod:`smigc.outputs.envelope_plots`.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from smigc.outputs import atomic
from smigc.scenario import Scenario
from smigc.studies.envelope.grid import (
    BEARING_PATH,
    BIG_GRID_CELLS,
    DEFAULT_BEARING,
    DEFAULT_CHUNK_CELLS,
    DEFAULT_ELEVATION,
    DEFAULT_LAWS,
    ELEVATION_PATH,
    PARQUET_FILE,
    SUMMARY_FILE,
    Grid,
    build_grid,
    law_name,
)
from smigc.studies.envelope.summary import CAPTURE_METRIC, reason_of, summarize


def _relative_bearing(bearing_deg: float, heading_deg: float) -> float:
    """Bearing from the chaser's heading in (-180, 180] deg (behind is +180)."""
    rel = round(((bearing_deg - heading_deg + 180.0) % 360.0) - 180.0, 9)
    return 180.0 if rel <= -180.0 else rel


def _cells_frame(grid: Grid, cells: Sequence[int], law: str, scenarios: Sequence, flown):
    """Rows of ``cells`` flown by ``law``: ``scenarios[k]`` a Scenario or why it is invalid;
    ``flown`` the :class:`~smigc.studies.batch.BatchResult` of the valid ones, in order."""
    import pandas as pd

    from smigc.engine.metrics import METRIC_NAMES
    from smigc.result import status_from_code

    records: dict[str, list] = {"cell": list(cells)}
    for a in grid.axes:
        records[a.path] = [grid.values(c)[a.path] for c in cells]
    records["controller"] = [law_name(law)] * len(cells)
    status, reason, message, capture = [], [], [], []
    geometry = {
        k: []
        for k in (
            "initial_range_m",
            "initial_los_bearing_deg",
            "initial_los_bearing_rel_deg",
            "initial_los_elevation_deg",
            "initial_los_angle_deg",
            "initial_chaser_heading_deg",
        )
    }
    metrics = {name: [] for name in METRIC_NAMES}
    j = 0
    for s in scenarios:
        if isinstance(s, Scenario):
            rng, bearing, elevation = s.initial_geometry()
            heading = s.chaser.heading_deg
            rel = _relative_bearing(bearing, heading)
            off = math.degrees(
                math.acos(max(-1.0, min(1.0, math.cos(math.radians(elevation)) * math.cos(math.radians(rel)))))
            )
            values = (rng, bearing, rel, elevation, off, heading)
            if j in flown.errors:
                label = "untrimmable"
            else:
                label = status_from_code(flown.status[j]).label
            msg = flown.messages[j]
            row = {name: float(flown.metrics[name][j]) for name in METRIC_NAMES}
            j += 1
        else:
            values = (math.nan,) * 6
            label, msg = "invalid_cell", s
            row = dict.fromkeys(METRIC_NAMES, math.nan)
        t = row[CAPTURE_METRIC] if label == "completed" else math.nan
        status.append(label)
        reason.append(reason_of(label, t))
        message.append(msg)
        capture.append(t)
        for key, v in zip(geometry, values, strict=True):
            geometry[key].append(v)
        for name in METRIC_NAMES:
            metrics[name].append(row[name])
    records["status"] = status
    records["reason"] = reason
    records["captured"] = [r == "captured" for r in reason]
    records["capture_time_s"] = capture
    records["message"] = message
    records.update(geometry)
    records.update(metrics)
    return pd.DataFrame(records)


def fly_cells(grid: Grid, cells: Sequence[int], *, progress: bool = False):
    """Fly ``cells`` with every law of the grid, one :func:`smigc.studies.batch.run` per law; a DataFrame."""
    import pandas as pd

    from smigc.studies import batch

    frames = []
    for law in grid.controllers:
        scenarios = [grid.scenario(c, law) for c in cells]
        valid = [s for s in scenarios if isinstance(s, Scenario)]
        flown = batch.run(valid, progress=progress)
        frames.append(_cells_frame(grid, cells, law, scenarios, flown))
    return pd.concat(frames, ignore_index=True)


def run_grid_chunk(grid_json: dict, c: int, out_dir: str, threads: int | None = None) -> tuple[int, int]:
    """Fly chunk ``c`` of a grid and write ``out_dir/chunks/chunk-c.parquet`` atomically.

    The chunk function :func:`smigc.studies.montecarlo.execute` calls for an envelope (in-process or
    on a Dask worker); returns (chunk, cells flown).
    """
    from smigc.studies.montecarlo import chunk_identity, chunk_path, write_chunk

    if threads is not None:
        import numba

        numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))
    grid = Grid.from_json(grid_json)
    lo, hi = grid.chunk_bounds(c)
    frame = fly_cells(grid, range(lo, hi))
    write_chunk(frame, chunk_path(Path(out_dir), c), chunk_identity(grid, c))
    return c, hi - lo


def _gather_chunks(grid: Grid, out: Path, *, wall_time_s: float | None = None):
    import pandas as pd

    from smigc.studies.montecarlo import read_chunks

    return pd.concat(read_chunks(grid, out), ignore_index=True)


@dataclass
class EnvelopeResult:
    """An envelope: one row per cell and law (``frame``), the summary, and the grid."""

    frame: object
    summary: dict
    grid: Grid
    wall_time_s: float
    out: Path | None = None
    figures: list[Path] = field(default_factory=list)

    def captured(self, law: str) -> int:
        """Cells ``law`` captured."""
        return int(self.summary["by_controller"][law]["captured"])


def run_envelope(
    scenario: str | Path | Scenario = "paper",
    laws: Sequence[str] | str = DEFAULT_LAWS,
    axes=None,
    *,
    range_m: float | None = None,
    duration_s: float | None = None,
    out: str | Path | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    resume: bool = False,
    chunk_size: int = DEFAULT_CHUNK_CELLS,
    progress: bool = False,
    figures: bool = True,
) -> EnvelopeResult:
    """Fly an envelope: every cell of the grid with every law.

    Parameters
    ----------
    scenario
        ``"paper"`` (the default setup, :data:`DEFAULT_SETUP`), a preset name, a TOML file or
        a :class:`~smigc.scenario.Scenario`.
    laws
        Law names (or ``module:Class``), flown on the same cells.
    axes
        One or two axes: :class:`Axis` objects, ``"PATH=start:stop:step"`` / ``"PATH=v1,v2"``
        strings, or a ``{path: values}`` mapping. ``None``: the default bearing x elevation grid.
    range_m, duration_s
        Override ``geometry.range_m`` / ``simulation.duration_s`` of the base.
    out
        Folder for ``envelope.parquet``, ``summary.json`` and the figures (nothing is
        written when ``None``; a chunked run needs it).
    workers, scheduler, resume, chunk_size
        Chunked runs through :func:`smigc.studies.montecarlo.execute`: local Dask workers
        (``0``: chunks in this process), an existing scheduler, continue an interrupted run.
        Grids above :data:`BIG_GRID_CELLS` cells are chunked (in this process unless
        ``workers``/``scheduler`` say otherwise).
    progress
        Progress bar on stderr.
    figures
        Write the figures too (when ``out`` is given).

    Returns
    -------
    EnvelopeResult
        ``.frame`` (pandas, one row per cell and law) and ``.summary``.
    """
    if axes is None:
        axes = [f"{BEARING_PATH}={DEFAULT_BEARING}", f"{ELEVATION_PATH}={DEFAULT_ELEVATION}"]
    grid = build_grid(scenario, laws, axes, range_m=range_m, duration_s=duration_s, chunk_size=chunk_size)
    return fly_grid(
        grid, out=out, workers=workers, scheduler=scheduler, resume=resume, progress=progress, figures=figures
    )


def chunked(grid: Grid, *, workers: int | None, scheduler: str | None, resume: bool) -> bool:
    """True when the grid runs through the Monte Carlo machinery."""
    return grid.n > BIG_GRID_CELLS or workers is not None or scheduler is not None or resume


def fly_grid(
    grid: Grid,
    *,
    out: str | Path | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    resume: bool = False,
    progress: bool = False,
    figures: bool = True,
    report=None,
) -> EnvelopeResult:
    """Fly a validated :class:`Grid` (see :func:`run_envelope`); ``report`` (a callable taking
    one line) hears what a resume found (:func:`smigc.studies.montecarlo.execute`)."""
    from smigc.studies import batch

    if workers is not None and workers < 0:
        raise ValueError(f"--workers must be >= 0, got {workers}")
    out = Path(out) if out is not None else None
    start = time.perf_counter()
    if chunked(grid, workers=workers, scheduler=scheduler, resume=resume):
        from smigc.studies import montecarlo as mc

        if out is None:
            raise ValueError(f"a grid of {grid.n} cells runs in chunks and needs an output folder (--out)")
        try:
            frame = mc.execute(
                grid,
                out,
                workers=0 if workers is None and scheduler is None else workers,
                scheduler=scheduler,
                resume=resume,
                progress=progress,
                chunk_fn=run_grid_chunk,
                finish=_gather_chunks,
                report=report,
            )
        except ValueError as exc:  # montecarlo.prepare speaks of campaigns
            text = str(exc).replace("(scenario, dispersions, n, seed or laws)", "(scenario, axes or laws)")
            raise ValueError(text.replace("a campaign", "an envelope")) from None
        runner = "chunks " + (
            f"on {scheduler}" if scheduler else f"on {workers} Dask workers" if workers else "in this process"
        )
    else:
        frame = fly_cells(grid, range(grid.n), progress=progress)
        runner = f"batch ({batch.threads()} threads)"
    frame = frame.sort_values(["controller", "cell"], kind="stable", key=_law_key(grid)).reset_index(drop=True)
    wall = time.perf_counter() - start
    summary = summarize(grid, frame, wall_time_s=wall, runner=runner)
    result = EnvelopeResult(frame, summary, grid, wall, out)
    if out is not None:
        write_envelope(result, out, figures=figures)
    return result


def _law_key(grid: Grid):
    order = {law: i for i, law in enumerate(grid.law_names)}

    def key(column):
        return column.map(order) if column.name == "controller" else column

    return key


def write_envelope(result: EnvelopeResult, out: str | Path, *, figures: bool = True) -> list[Path]:
    """Write ``envelope.parquet``, ``summary.json`` and (optionally) the figures into ``out``."""
    from smigc.result import jsonable

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    frame = result.frame
    with atomic.replacing(out / PARQUET_FILE) as tmp:
        frame.to_parquet(tmp, index=False)
    paths = []
    if figures:
        from smigc.outputs.envelope_plots import write_envelope_figures

        paths = write_envelope_figures(frame, result.grid, out)
        result.summary["figures"] = [p.name for p in paths]
    atomic.write_text(out / SUMMARY_FILE, json.dumps(jsonable(result.summary), indent=2) + "\n")
    result.out = out
    result.figures = paths
    return paths
