"""``smigc envelope``: its arguments, parsing the axes given on the command line, and the command."""

from __future__ import annotations

import re
from pathlib import Path

from smigc.studies.envelope.grid import (
    BEARING_PATH,
    BIG_GRID_CELLS,
    DEFAULT_BEARING,
    DEFAULT_CHUNK_CELLS,
    DEFAULT_ELEVATION,
    DEFAULT_LAWS,
    ELEVATION_PATH,
    Axis,
    build_grid,
    parse_axis,
    parse_values,
)
from smigc.studies.envelope.run import chunked, fly_grid


def add_envelope_parser(sub) -> None:
    """Add ``smigc envelope`` to the CLI's subparsers."""
    p = sub.add_parser(
        "envelope",
        help="map where each law captures: a grid of initial LOS bearing x elevation (or any 1-2 scenario paths)",
        description=(
            "Fly every cell of a grid with every law and map capture (the run completes and the LOS error stays "
            "below 1 deg to the end), capture time and why the other cells fail. Scenario 'paper' (the default) "
            "is the envelope's default setup: the paper's engagement with a straight target at 3 km, the chaser "
            "at 4000 m and 154 m/s, 90 s. A FILE.toml is used as written (plus --range-m/--duration-s). "
            "Without axes: --bearing 0:180:15 --elevation -60:60:15 (117 cells). Writes envelope.parquet, "
            f"summary.json and envelope_*.png. Grids above {BIG_GRID_CELLS} cells (or with --workers, --scheduler "
            "or --resume) fly in chunks written to OUT/chunks, through the Monte Carlo machinery. Method: "
            "docs/envelope.md. --report writes OUT/report.html (interactive heat maps); --acmi --cell K flies "
            "one cell again with its history and writes OUT/cell-K.acmi for Tacview (docs/outputs.md)."
        ),
    )
    # values such as -60:60:15 or -15,15 are values, not options (argparse takes only -60 or -1.5 so)
    p._negative_number_matcher = re.compile(r"^-\.?\d")
    p.add_argument("scenario", nargs="?", default="paper", help="'paper' (the default setup, see above) or a TOML file")
    p.add_argument(
        "--controllers",
        default=",".join(DEFAULT_LAWS),
        metavar="LAW[,LAW...]",
        help=f"laws, comma-separated (default {','.join(DEFAULT_LAWS)})",
    )
    p.add_argument(
        "--bearing",
        metavar="SPEC",
        help=f"initial LOS bearing from the chaser's nose (0 on the nose, 90 off the right wing, 180 behind), deg, "
        f"start:stop:step or v1,v2,... ({BEARING_PATH})",
    )
    p.add_argument(
        "--elevation", metavar="SPEC", help=f"initial LOS elevation, deg, start:stop:step or list ({ELEVATION_PATH})"
    )
    p.add_argument(
        "--axis",
        action="append",
        default=[],
        metavar="PATH=SPEC",
        help="any dotted scenario path (as in [dispersions], controller.<law>.<param> too) with start:stop:step "
        "or v1,v2,...; one or two axes in total",
    )
    p.add_argument("--range-m", type=float, help="initial range, m (geometry.range_m; default setup: 3000)")
    p.add_argument("--duration-s", type=float, help="simulated time, s (simulation.duration_s; default setup: 90)")
    p.add_argument("--out", help="output folder (default out/<scenario>-envelope)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, help="fly in chunks on this many local Dask workers (0: in-process)")
    where.add_argument("--scheduler", help="fly in chunks on an existing Dask scheduler, e.g. tcp://host:8786")
    p.add_argument("--chunk-size", type=int, default=DEFAULT_CHUNK_CELLS, help="cells per chunk (default 100)")
    p.add_argument("--resume", action="store_true", help="continue an interrupted chunked envelope in --out")
    from smigc.cli.outputs import add_envelope_output_arguments

    add_envelope_output_arguments(p)  # --report; --acmi --cell K (one cell flown again); --zip, --acmi-rate
    p.set_defaults(func=cmd_envelope)


def _cli_axes(args) -> list[str]:
    axes = []
    if args.bearing is not None:
        axes.append(("--bearing", BEARING_PATH, args.bearing))
    if args.elevation is not None:
        axes.append(("--elevation", ELEVATION_PATH, args.elevation))
    out = []
    for flag, path, spec in axes:
        out.append(Axis(path, parse_values(spec, f"{flag} {spec}")))
    for text in args.axis:
        out.append(parse_axis(text))
    if not out:
        out = [
            Axis(BEARING_PATH, parse_values(DEFAULT_BEARING, "--bearing")),
            Axis(ELEVATION_PATH, parse_values(DEFAULT_ELEVATION, "--elevation")),
        ]
    return out


def cmd_envelope(args) -> int:
    """``smigc envelope``: parse, fly, write, print the capture counts."""
    import sys

    from smigc.cli.common import fmt, law_title, paper_order, prepare, progress, split_laws

    laws = paper_order(split_laws(args.controllers))
    axes = _cli_axes(args)
    grid = build_grid(
        args.scenario, laws, axes, range_m=args.range_m, duration_s=args.duration_s, chunk_size=args.chunk_size
    )
    from smigc.cli.outputs import check_envelope_request, write_envelope_requested
    from smigc.outputs.rundir import safe_folder_name

    cell_choice = check_envelope_request(args, grid)  # a bad --cell stops before anything is flown
    for a in grid.axes:
        parts = a.path.split(".")
        if parts[0] == "controller" and len(parts) == 3:
            others = [law for law in grid.law_names if law != parts[1]]
            if others:
                print(f"smigc: warning: axis {a.path} does not change {', '.join(others)}", file=sys.stderr)
    name = "paper" if str(args.scenario) == "paper" else grid.base.name
    out = Path(args.out) if args.out else Path("out") / f"{safe_folder_name(name)}-envelope"
    prepare([grid.base.law(law) for law in grid.controllers], grid.base, batch=True)
    shape = " x ".join(f"{len(a.values)} {a.path}" for a in grid.axes)
    print(f"envelope: {grid.n} cells ({shape}) x {len(grid.controllers)} laws on {grid.base_description}")
    try:
        result = fly_grid(
            grid,
            out=out,
            workers=args.workers,
            scheduler=args.scheduler,
            resume=args.resume,
            progress=progress(),
            report=lambda line: print(f"smigc: {line}", file=sys.stderr),
        )
    except KeyboardInterrupt:
        if chunked(grid, workers=args.workers, scheduler=args.scheduler, resume=args.resume):
            print(f"smigc: interrupted; finished chunks are in {out}/chunks; continue with --resume", file=sys.stderr)
        else:
            print("smigc: interrupted", file=sys.stderr)
        return 130
    for law, stats in result.summary["by_controller"].items():
        failures = ", ".join(f"{k} {v}" for k, v in stats["failures_by_reason"].items()) or "none"
        print(
            f"  {law_title(law)}: captured {stats['captured']}/{stats['cells']} "
            f"({100 * stats['capture_fraction']:.1f} %), median capture time {fmt(stats['median_capture_time_s'])} s; "
            f"failures: {failures}"
        )
    print(f"  {result.wall_time_s:.1f} s wall ({result.summary['runner']}); wrote {out}/")
    write_envelope_requested(args, result, out, cell_choice)
    return 0
