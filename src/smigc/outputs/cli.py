"""Command-line pieces of the outputs: the ``acmi``, ``report`` and ``animate`` subcommands, and the
``--acmi``, ``--zip``, ``--acmi-rate``, ``--report`` flags of the commands that write a run folder.

:mod:`smigc.cli` only calls :func:`register_subcommands`, :func:`add_output_arguments` and
:func:`write_requested`; ``smigc envelope`` calls :func:`add_envelope_output_arguments`,
:func:`check_envelope_request` (before it flies) and :func:`write_envelope_requested`.
Errors are ``ValueError`` with a one-line message (exit 2).
"""

from __future__ import annotations

import argparse
import importlib.util
import math
from pathlib import Path

VIZ_HINT = "pip install smigc[viz]"
ACMI_SUFFIXES = (".zip.acmi", ".acmi")


class MissingDependencyError(ValueError):
    """An optional dependency is not installed (a ``ValueError`` so the CLI exits 2 with one line)."""


def require(module: str, what: str) -> None:
    """Raise :class:`MissingDependencyError` naming the extra when ``module`` cannot be imported."""
    if importlib.util.find_spec(module) is None:
        raise MissingDependencyError(f"{what} needs {module}: {VIZ_HINT}")


def _rate_hz(text: str) -> float:
    from smigc.outputs.acmi import MAX_RATE_HZ

    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of Hz, got {text!r}") from None
    if not (0.0 < value <= MAX_RATE_HZ):
        raise argparse.ArgumentTypeError(f"must be above 0 and at most {MAX_RATE_HZ:g} Hz, got {text}")
    return value


class _ReportFlag(argparse.Action):
    """``--report``: checked at parse time, so a missing plotly stops before the simulation."""

    def __init__(self, option_strings, dest, **kwargs):
        super().__init__(option_strings, dest, nargs=0, default=False, **kwargs)

    def __call__(self, parser, namespace, values, option_string=None):
        if importlib.util.find_spec("plotly") is None:
            parser.error(f"--report needs plotly: {VIZ_HINT}")
        setattr(namespace, self.dest, True)


def add_output_arguments(parser: argparse.ArgumentParser, *, acmi: bool = True, report: bool = True) -> None:
    """Add ``--acmi``, ``--zip``, ``--acmi-rate`` (when ``acmi``) and ``--report`` (when ``report``)."""
    if acmi:
        parser.add_argument(
            "--acmi", action="store_true", help="also write a Tacview ACMI 2.2 file, DIR/<scenario>.acmi"
        )
        parser.add_argument("--zip", action="store_true", help="with --acmi: write it zipped, DIR/<scenario>.zip.acmi")
        parser.add_argument(
            "--acmi-rate", type=_rate_hz, default=20.0, metavar="HZ", help="ACMI frames per second (default 20)"
        )
    if report:
        parser.add_argument("--report", action=_ReportFlag, help="also write a self-contained DIR/report.html")


def write_requested(args: argparse.Namespace, out: str | Path) -> None:
    """After a command wrote its folder ``out``: the ACMI file and the report its flags asked for."""
    want_acmi, want_report = getattr(args, "acmi", False), getattr(args, "report", False)
    if not (want_acmi or want_report):
        return
    from smigc.outputs.rundir import read_run_folder

    run = read_run_folder(out)
    if want_acmi:
        from smigc.outputs.acmi import default_acmi_path, write_acmi

        print(f"  wrote {write_acmi(run, default_acmi_path(run, args.zip), args.acmi_rate)}")
    if want_report:
        from smigc.outputs.report import write_report

        print(f"  wrote {write_report(run)}")


CELL_HELP = (
    "the envelope cell to fly again for --acmi: K, a row of envelope.parquet (rows go law by law, then cell by "
    "cell: row K is cell K mod n of the (K div n)-th law, n cells), or LAW:I[,J], the law and the index of the "
    "value along each axis (smigc:3,0). The file is cell-K.acmi, K the row"
)


def add_envelope_output_arguments(parser: argparse.ArgumentParser) -> None:
    """``smigc envelope``'s ``--acmi``, ``--cell``, ``--zip``, ``--acmi-rate`` and ``--report``."""
    parser.add_argument(
        "--acmi",
        action="store_true",
        help="also fly the --cell again with its history, as the envelope flew it, and write its Tacview ACMI 2.2 "
        "file, OUT/cell-K.acmi",
    )
    parser.add_argument("--cell", metavar="K|LAW:I[,J]", help=CELL_HELP)
    parser.add_argument("--zip", action="store_true", help="with --acmi: write it zipped, OUT/cell-K.zip.acmi")
    parser.add_argument(
        "--acmi-rate", type=_rate_hz, default=20.0, metavar="HZ", help="ACMI frames per second (default 20)"
    )
    parser.add_argument(
        "--report",
        action=_ReportFlag,
        help="also write a self-contained OUT/report.html: the summary and interactive heat maps of every law",
    )


def check_envelope_request(args: argparse.Namespace, grid):
    """Check ``--acmi``/``--cell`` against the grid before anything is flown; the chosen cell or None."""
    acmi, cell = getattr(args, "acmi", False), getattr(args, "cell", None)
    if cell is not None and not acmi:
        raise ValueError(f"--cell {cell}: give --acmi too (the cell is the one whose ACMI file is written)")
    if acmi and cell is None:
        raise ValueError("--acmi needs --cell K (a row of envelope.parquet) or --cell LAW:I[,J]")
    if not acmi:
        return None
    from smigc.outputs.envelope_cell import parse_cell

    return parse_cell(cell, grid)


def write_envelope_requested(args: argparse.Namespace, result, out: str | Path, choice=None) -> None:
    """After ``smigc envelope`` wrote ``out``: the chosen cell's ACMI file and the report its flags asked for."""
    if choice is not None:
        from smigc.outputs.envelope_cell import describe_cell, write_cell_acmi

        path = write_cell_acmi(
            result.grid, choice, out, rate_hz=args.acmi_rate, zipped=args.zip, frame=result.frame, compile_first=False
        )
        print(f"  wrote {path} ({describe_cell(result.grid, choice)}, flown again)")
    if getattr(args, "report", False):
        from smigc.outputs.report import write_report
        from smigc.outputs.rundir import read_envelope_folder

        print(f"  wrote {write_report(read_envelope_folder(out))}")


def _write_acmi_of(run, args, path: Path | None = None) -> Path:
    """The ACMI file of a run or compare folder, or of ``--cell`` of an envelope folder."""
    from smigc.outputs.acmi import default_acmi_path, write_acmi

    cell = getattr(args, "cell", None)
    if run.kind == "envelope":
        if cell is None:
            raise ValueError(
                f"{run.path}: an envelope folder holds no flight; choose one with --cell K (a row of "
                "envelope.parquet) or --cell LAW:I[,J], and it is flown again"
            )
        from smigc.outputs.envelope_cell import grid_of_folder, parse_cell, write_cell_acmi

        grid = grid_of_folder(run)
        choice = parse_cell(cell, grid)
        zipped = args.zip or (path is not None and path.name.endswith(".zip.acmi"))
        return write_cell_acmi(
            grid, choice, run.path, rate_hz=args.acmi_rate, zipped=zipped, path=path, frame=run.results
        )
    if cell is not None:
        raise ValueError(f"--cell {cell}: only an envelope folder has cells; {run.path} is a {run.kind} folder")
    return write_acmi(run, path if path is not None else default_acmi_path(run, args.zip), args.acmi_rate)


def _cmd_acmi(args) -> int:
    from smigc.outputs.rundir import read_run_folder

    if args.out is not None and not any(args.out.endswith(s) for s in ACMI_SUFFIXES):
        raise ValueError(f"--out {args.out}: unknown format (expected .acmi or .zip.acmi)")
    if args.zip and args.out is not None and not args.out.endswith(".zip.acmi"):
        raise ValueError(f"--zip: the output must end in .zip.acmi, got {Path(args.out).name}")
    run = read_run_folder(args.dir)
    print(f"wrote {_write_acmi_of(run, args, Path(args.out) if args.out else None)}")
    return 0


def _cmd_report(args) -> int:
    if args.out is not None and not args.out.lower().endswith((".html", ".htm")):
        raise ValueError(f"--out {args.out}: unknown format (expected .html)")
    require("plotly", "the report")
    from smigc.outputs.report import write_report
    from smigc.outputs.rundir import read_run_folder

    run = read_run_folder(args.dir)
    if args.acmi and run.kind == "envelope":  # check the cell before writing anything
        from smigc.outputs.envelope_cell import grid_of_folder, parse_cell

        if args.cell is None:
            raise ValueError("--acmi on an envelope folder needs --cell K (a row of envelope.parquet) or LAW:I[,J]")
        parse_cell(args.cell, grid_of_folder(run))
    elif args.cell is not None and not args.acmi:
        raise ValueError(f"--cell {args.cell}: give --acmi too (the cell is the one whose ACMI file is written)")
    print(f"wrote {write_report(run, args.out)}")
    if args.acmi:
        print(f"wrote {_write_acmi_of(run, args)}")
    return 0


def _cmd_animate(args) -> int:
    from smigc.outputs.animate import check_format, check_fps, write_animation
    from smigc.outputs.rundir import read_run_folder

    check_format(args.out)
    check_fps(args.fps)
    if not (args.dpi > 0 and math.isfinite(args.dpi)):
        raise ValueError(f"--dpi must be positive, got {args.dpi}")
    run = read_run_folder(args.dir)
    print(f"wrote {write_animation(run, args.out, fps=args.fps, dpi=args.dpi)}")
    return 0


def register_subcommands(sub) -> None:
    """Add the ``acmi``, ``report`` and ``animate`` subcommands to ``smigc``'s subparsers."""
    p = sub.add_parser(
        "acmi", help="convert a run or compare folder (or one envelope cell, flown again) to a Tacview ACMI 2.2 file"
    )
    p.add_argument("dir", help="folder written by smigc run, compare or replay, or an envelope folder with --cell")
    p.add_argument("--out", help="output file, .acmi or .zip.acmi (default DIR/<scenario>.acmi)")
    p.add_argument("--zip", action="store_true", help="write a zip archive (.zip.acmi)")
    p.add_argument(
        "--acmi-rate",
        "--rate",
        dest="acmi_rate",
        type=_rate_hz,
        default=20.0,
        metavar="HZ",
        help="frames per second (default 20)",
    )
    p.add_argument("--cell", metavar="K|LAW:I[,J]", help="for an envelope folder: " + CELL_HELP)
    p.set_defaults(func=_cmd_acmi)

    p = sub.add_parser("report", help="write a self-contained interactive report.html for a run folder")
    p.add_argument("dir", help="folder written by smigc run, compare, replay, montecarlo or envelope")
    p.add_argument("--out", help="output file (default DIR/report.html)")
    add_output_arguments(p, report=False)
    p.add_argument("--cell", metavar="K|LAW:I[,J]", help="with --acmi on an envelope folder: " + CELL_HELP)
    p.set_defaults(func=_cmd_report)

    p = sub.add_parser("animate", help="render a 3-D replay with LOS-error and alpha strips to MP4 or GIF")
    p.add_argument("dir", help="folder written by smigc run, compare or replay")
    p.add_argument("--out", required=True, help="output file, .mp4 (needs ffmpeg) or .gif")
    p.add_argument("--fps", type=float, default=10.0, help="frames per second, one per 1/fps s of flight (default 10)")
    p.add_argument("--dpi", type=float, default=80.0, help="resolution of the 12 x 9 in frame (default 80: 960 x 720)")
    p.set_defaults(func=_cmd_animate)
