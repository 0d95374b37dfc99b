"""One cell of an envelope, flown again with its history, for its Tacview ACMI file.

An envelope (:mod:`smigc.studies.envelope`) flies its cells on the batch engine, which keeps no
history. ``smigc envelope ... --acmi --cell K`` (and ``smigc acmi ENVELOPE_DIR --cell K``)
rebuilds the cell's scenario with the envelope's own :meth:`smigc.studies.envelope.Grid.scenario`
(the same base, axes and law, so the same bits), flies it with :func:`smigc.sim.simulate`,
and writes ``cell-K.acmi`` beside the envelope through the ACMI writer
(:func:`smigc.outputs.acmi.write_acmi`).

A cell is named either by ``K``, the row of ``envelope.parquet`` (rows are law by law, then
cell by cell: row ``K`` is cell ``K mod n`` of law ``K div n``, ``n`` cells), or by
``LAW:I[,J]``, the law and the index of the value along each axis (``smigc:3,0``: the 4th
value of the first axis and the 1st of the second). Either way the file is ``cell-K.acmi``
with ``K`` the row.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from pathlib import Path

from smigc.outputs.rundir import Flight, RunFolder


@dataclass(frozen=True)
class CellChoice:
    """A chosen cell: its row ``K`` in ``envelope.parquet``, its cell index and its law."""

    spec: str
    row: int
    cell: int
    law_index: int

    def file_name(self, zipped: bool = False) -> str:
        """``cell-K.acmi`` (``cell-K.zip.acmi`` when zipped)."""
        return f"cell-{self.row}.zip.acmi" if zipped else f"cell-{self.row}.acmi"


def _law_index(grid, name: str, spec: str) -> int:
    from smigc.laws.registry import canonical_name

    candidates = {name, name.lower()}
    try:
        candidates.add(canonical_name(name))
    except Exception:  # an unknown name: no canonical spelling
        pass
    for i, (law, given) in enumerate(zip(grid.law_names, grid.controllers, strict=True)):
        if law in candidates or given in candidates:
            return i
    raise ValueError(f"--cell {spec}: law {name!r} is not on this envelope (it flew {', '.join(grid.law_names)})")


def parse_cell(spec: str, grid) -> CellChoice:
    """``K`` (a row of ``envelope.parquet``) or ``LAW:I[,J]`` (value indices along the axes).

    Raises
    ------
    ValueError
        One line starting ``--cell SPEC:`` for anything that names no cell of ``grid``.
    """
    text = str(spec).strip()
    rows = grid.n * len(grid.controllers)
    if ":" not in text:
        try:
            row = int(text)
        except ValueError:
            raise ValueError(
                f"--cell {text}: expected K (a row of envelope.parquet, 0..{rows - 1}) or LAW:I[,J]"
            ) from None
        if not 0 <= row < rows:
            raise ValueError(
                f"--cell {text}: no such row; envelope.parquet has {rows} rows "
                f"({grid.n} cells x {len(grid.controllers)} laws), 0..{rows - 1}"
            )
        return CellChoice(text, row, row % grid.n, row // grid.n)
    name, _, index_text = text.rpartition(":")
    law_index = _law_index(grid, name.strip(), text)
    parts = [p.strip() for p in index_text.split(",")]
    if len(parts) != len(grid.axes):
        raise ValueError(
            f"--cell {text}: {len(parts)} indices for {len(grid.axes)} axes "
            f"({', '.join(a.path for a in grid.axes)}); expected LAW:" + ",".join("IJ"[: len(grid.axes)])
        )
    cell = 0
    for part, axis in zip(parts, grid.axes, strict=True):
        try:
            i = int(part)
        except ValueError:
            raise ValueError(f"--cell {text}: index {part!r} is not a whole number") from None
        if not 0 <= i < len(axis.values):
            raise ValueError(f"--cell {text}: index {i} is outside {axis.path}'s {len(axis.values)} values")
        cell = cell * len(axis.values) + i
    return CellChoice(text, law_index * grid.n + cell, cell, law_index)


def grid_of_folder(run: RunFolder):
    """The :class:`smigc.studies.envelope.Grid` an envelope folder was flown on, from its ``summary.json``
    (``base_scenario``, ``axes``, ``controller_specs``)."""
    from smigc.scenario import scenario_from_dict
    from smigc.studies.envelope import Axis, Grid

    summary = run.summary
    source = str(run.path / "summary.json")
    if not summary.get("base_scenario"):
        raise ValueError(f"{source}: no base_scenario: the cell cannot be flown again")
    specs = summary.get("controller_specs") or summary.get("controllers")
    if not specs:
        raise ValueError(f"{source}: no controller_specs: the cell cannot be flown again")
    base = scenario_from_dict(summary["base_scenario"], source=source)
    axes = tuple(
        Axis(a["path"], tuple(float(v) if isinstance(v, int) else v for v in a["values"])) for a in summary["axes"]
    )
    return Grid(base, axes, tuple(specs), base_description=str(summary.get("base", "")))


def fly_cell(grid, choice: CellChoice, *, compile_first: bool = True):
    """Fly the chosen cell again with its history; a :class:`smigc.result.Result`."""
    from smigc.scenario import Scenario
    from smigc.sim import simulate

    scenario = grid.scenario(choice.cell, grid.controllers[choice.law_index])
    if not isinstance(scenario, Scenario):
        raise ValueError(f"--cell {choice.spec}: cell {choice.cell} was not flown (invalid cell: {scenario})")
    if compile_first:
        from smigc.engine.compile import compile_with_progress

        compile_with_progress([scenario.law()])
    return simulate(scenario, progress=False)


def describe_cell(grid, choice: CellChoice) -> str:
    """``cell 5 (geometry.los_bearing_deg 30, geometry.los_elevation_deg 15), SMIGC``."""
    from smigc.outputs.rundir import law_title

    values = ", ".join(
        f"{p} {v:g}" if isinstance(v, float) else f"{p} {v}" for p, v in grid.values(choice.cell).items()
    )
    return f"cell {choice.cell} ({values}), {law_title(grid.law_names[choice.law_index])}"


def cell_run_folder(grid, choice: CellChoice, result, folder: Path) -> RunFolder:
    """The re-flown cell as a one-flight run folder (in memory) for the ACMI writer."""
    summary = result.summary()
    scenario = dict(summary.get("scenario") or {})
    scenario["name"] = f"{scenario.get('name') or 'envelope'} envelope row {choice.row}: {describe_cell(grid, choice)}"
    flight = Flight(law=result.controller, columns=dict(result.channels), summary=summary, path=folder)
    return RunFolder("run", folder, summary, scenario, (flight,))


def check_against_table(choice: CellChoice, result, frame) -> str | None:
    """A warning when the re-flown cell does not end as ``envelope.parquet``'s row says (else None)."""
    if frame is None or choice.row >= len(frame):
        return None
    row = frame.iloc[choice.row]
    if int(row["cell"]) != choice.cell:
        return f"envelope.parquet's row {choice.row} is cell {int(row['cell'])}, not {choice.cell}"
    status = result.status.label
    table_t = float(row["capture_time_s"]) if row["capture_time_s"] is not None else math.nan
    flown_t = float(result.metrics.get("los_below_1deg_after_s", math.nan)) if status == "completed" else math.nan
    same_t = (math.isnan(table_t) and math.isnan(flown_t)) or abs(table_t - flown_t) <= 1e-9
    if status != str(row["status"]) or not same_t:
        return (
            f"the re-flown cell ended {status} (capture time {flown_t:g} s) but envelope.parquet says "
            f"{row['status']} ({table_t:g} s): was the envelope flown by another smigc version?"
        )
    return None


def write_cell_acmi(
    grid,
    choice: CellChoice,
    out_dir: str | Path,
    *,
    rate_hz: float = 20.0,
    zipped: bool = False,
    path: str | Path | None = None,
    frame=None,
    compile_first: bool = True,
) -> Path:
    """Fly the chosen cell again and write its ACMI (default ``OUT_DIR/cell-K.acmi``); returns the path.

    ``frame`` (``envelope.parquet``'s table), when given, is checked against the new flight:
    a different ending is a warning on stderr.
    """
    from smigc.outputs.acmi import write_acmi

    out_dir = Path(out_dir)
    result = fly_cell(grid, choice, compile_first=compile_first)
    warning = check_against_table(choice, result, frame)
    if warning:
        print(f"smigc: warning: {warning}", file=sys.stderr)
    run = cell_run_folder(grid, choice, result, out_dir)
    target = Path(path) if path is not None else out_dir / choice.file_name(zipped)
    return write_acmi(run, target, rate_hz)
