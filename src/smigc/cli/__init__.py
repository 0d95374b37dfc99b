"""Command-line interface: thin layer that parses, calls the API and writes files."""

from __future__ import annotations

import argparse
import gc
import json
import os
import sys
from pathlib import Path

from smigc import __version__
from smigc.cli import common
from smigc.cli import outputs as outputs_cli
from smigc.cli.common import law_title, paper_order  # noqa: F401  (public, as in 0.5)
from smigc.engine.metrics import METRIC_TABLE, metric_cell
from smigc.laws.registry import BUILTIN
from smigc.outputs import atomic


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2, no usage dump on stdout
        self.exit(2, f"smigc: error: {message}\n")


def _cmd_trim(args) -> int:
    from smigc.f16.trim import trim

    result = trim(
        args.speed, args.altitude, gamma_deg=args.gamma, turn_rate_dps=args.turn_rate, xcg=args.xcg, tables=args.tables
    )
    if args.json:
        print(json.dumps(result.to_dict(), indent=2))
        return 0
    kind = "coordinated turn" if result.turn_rate_dps else "wings-level flight"
    rows = [
        ("speed", f"{result.speed_mps:.3f}", "m/s"),
        ("altitude", f"{result.altitude_m:.3f}", "m"),
        ("flight-path angle", f"{result.gamma_deg:.4f}", "deg"),
        ("turn rate", f"{result.turn_rate_dps:.4f}", "deg/s"),
        ("c.g.", f"{result.xcg:.3f}", "cbar"),
        ("throttle", f"{result.throttle:.6f}", "-"),
        ("engine power", f"{result.power_pct:.4f}", "%"),
        ("elevator", f"{result.elevator_deg:.6f}", "deg"),
        ("aileron", f"{result.aileron_deg:.6f}", "deg"),
        ("rudder", f"{result.rudder_deg:.6f}", "deg"),
        ("angle of attack", f"{result.alpha_deg:.6f}", "deg"),
        ("sideslip", f"{result.beta_deg:.6f}", "deg"),
        ("roll", f"{result.roll_deg:.6f}", "deg"),
        ("pitch", f"{result.pitch_deg:.6f}", "deg"),
        ("residual", f"{result.residual_norm:.2e}", "max |xdot|"),
    ]
    print(f"F-16 trim, {kind} ({result.tables} tables)")
    width = max(len(r[0]) for r in rows)
    for name, value, unit in rows:
        print(f"  {name:<{width}}  {value:>14}  {unit}")
    return 0


def _default_out(scenario, suffix: str) -> Path:
    """``out/<scenario name>-<suffix>``, both made safe as one folder name (never outside ``out/``)."""
    from smigc.outputs.rundir import safe_folder_name

    return Path("out") / safe_folder_name(f"{safe_folder_name(scenario.name)}-{safe_folder_name(suffix)}")


def _print_warnings(result) -> None:
    for warning in result.extra.get("warnings", []):
        print(f"smigc: warning: {warning}", file=sys.stderr)


def _print_result(result, out: Path) -> None:
    _print_warnings(result)
    print("\n".join(_result_lines(result, out)))


def _result_lines(result, out: Path) -> list[str]:
    """What ``run`` prints about one result (settling times that never came read "never")."""
    m = result.metrics
    law = law_title(result.controller)
    after, fmt = common.after, common.fmt
    return [
        f"{law} on {result.scenario.name!r}: {result.status.label} - {result.message}",
        f"  LOS < 5 deg {after(m['los_below_5deg_after_s'])}, < 1 deg {after(m['los_below_1deg_after_s'])}; "
        f"range within 10 m of R_d {after(m['range_within_10m_after_s'])} (min {fmt(m['min_range_m'], ' m')})",
        f"  peak alpha {fmt(m['peak_alpha_deg'], ' deg')}, |beta| {fmt(m['peak_abs_beta_deg'], ' deg')}, "
        f"load {fmt(m['peak_load_factor_g'], ' g')}; simulated in {result.wall_time_s * 1e3:.1f} ms",
        f"  wrote {out}/",
    ]


def _warn_scenario(scenario) -> None:
    from smigc.scenario import scenario_warnings

    for warning in scenario_warnings(scenario):
        print(f"smigc: warning: {warning}", file=sys.stderr)


def _cmd_run(args) -> int:
    from smigc.scenario import load_scenario
    from smigc.sim import pack, simulate

    scenario = load_scenario(args.scenario)
    if args.controller:
        scenario = scenario.with_controller(args.controller)
    law = scenario.law()
    pack(scenario, law)  # bad input (an untrimmable chaser) fails before any compile
    out = Path(args.out) if args.out else _default_out(scenario, law.name)
    out.mkdir(parents=True, exist_ok=True)
    _warn_scenario(scenario)
    common.prepare([law], scenario)
    result = simulate(scenario, law, progress=common.progress())
    common.write_run(result, out)
    outputs_cli.write_requested(args, out)
    _print_result(result, out)
    return 0


METRIC_ROWS = (("status", None), ("tuning parameters", None), *METRIC_TABLE)


def metrics_table(results) -> str:
    """Markdown table of the metrics of several results, one column per law."""
    names = [law_title(r.controller) for r in results]
    lines = ["| metric | " + " | ".join(names) + " |", "|---|" + "---:|" * len(results)]
    for title, key in METRIC_ROWS:
        if key is None:
            cells = [r.status.label if title == "status" else str(r.tuning_parameters) for r in results]
        else:
            cells = [metric_cell(key, r.metrics[key]) for r in results]
        lines.append(f"| {title} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _cmd_compare(args) -> int:
    import json

    from smigc.outputs.plots import write_figures
    from smigc.outputs.rundir import safe_folder_name
    from smigc.result import jsonable
    from smigc.scenario import load_scenario
    from smigc.sim import pack, simulate

    scenario = load_scenario(args.scenario)
    specs = paper_order(common.split_laws(args.controllers))
    laws = [scenario.law(spec) for spec in specs]
    if len({law.name for law in laws}) != len(laws):
        raise ValueError(f"--controllers: two of {', '.join(specs)} are the same law")
    if len({safe_folder_name(law.name) for law in laws}) != len(laws):
        raise ValueError(
            f"--controllers: two of {', '.join(specs)} would write one folder (names alike but for symbols)"
        )
    for law in laws:
        pack(scenario, law)
    out = Path(args.out) if args.out else _default_out(scenario, "compare")
    out.mkdir(parents=True, exist_ok=True)
    _warn_scenario(scenario)
    common.prepare(laws, scenario)
    results = []
    lines = []
    for law in laws:
        result = simulate(scenario, law, progress=common.progress())
        sub = out / safe_folder_name(law.name)
        sub.mkdir(parents=True, exist_ok=True)
        result.write_csv(sub / "history.csv")
        result.write_summary(sub / "summary.json")
        results.append(result)
        _print_warnings(result)
        lines += _result_lines(result, sub)
    # Every file first, then stdout: a reader that stops early (| head) loses no output file.
    write_figures([(f"{chr(ord('a') + i)}) ", r) for i, r in enumerate(results)], out)
    table = metrics_table(results)
    title = " vs ".join(law_title(r.controller) for r in results)
    atomic.write_text(out / "metrics.md", f"# {scenario.name}: {title}\n\n" + table)
    atomic.write_text(
        out / "summary.json", json.dumps(jsonable({r.controller: r.summary() for r in results}), indent=2) + "\n"
    )
    outputs_cli.write_requested(args, out)
    print("\n".join(lines))
    print(table)
    print(f"wrote {out}/")
    return 0


def departures_table(counts: dict, indent: str = "    ") -> list[str]:
    """Departures by reason as aligned rows (largest first), or one "none" row."""
    if not counts:
        return [f"{indent}none"]
    width = max(len(k) for k in counts)
    rows = sorted(counts.items(), key=lambda kv: (-kv[1], kv[0]))
    return [f"{indent}{reason:<{width}}  {count:>6}" for reason, count in rows]


def _cmd_montecarlo(args) -> int:
    if not args.workers and args.scheduler is None:  # (a Dask client in this process makes cycles)
        collector_off()
    from smigc.studies import montecarlo as mc

    if args.n < 1:
        raise ValueError(f"--n must be >= 1, got {args.n}")
    if args.chunk_size < 1:
        raise ValueError(f"--chunk-size must be >= 1, got {args.chunk_size}")
    if args.seed < 0:
        raise ValueError(f"--seed must be >= 0, got {args.seed}")
    if args.workers is not None and args.workers < 0:
        raise ValueError(f"--workers must be >= 0, got {args.workers}")
    base, dispersions, notes = mc.read_campaign_spec(args.scenario)
    if args.controllers:
        laws = tuple(paper_order(common.split_laws(args.controllers)))
    elif args.compare:
        laws = ("ppg-di", "smigc")
    else:
        laws = (args.controller or base.controller.kind,)
    campaign = mc.Campaign(base, dispersions, args.n, args.seed, laws, args.chunk_size)
    mc.check_fits(campaign)  # before any compile
    flown = [base.law(spec) for spec in laws]
    if len({law.name for law in flown}) != len(flown):
        raise ValueError(f"--controllers: two of {', '.join(laws)} are the same law")
    common.prepare(flown, base, batch=True)
    settle_heap()
    out = Path(args.out) if args.out else _default_out(base, "montecarlo")
    for note in notes:
        print(f"smigc: {note}", file=sys.stderr)
    if not dispersions:
        print("smigc: warning: no [dispersions] table: every engagement is the same scenario", file=sys.stderr)

    def report(message: str) -> None:
        print(f"smigc: {message}", file=sys.stderr)

    try:
        summary = mc.execute(
            campaign,
            out,
            workers=args.workers,
            scheduler=args.scheduler,
            resume=args.resume,
            progress=common.progress(),
            report=report,
        )
    except KeyboardInterrupt:
        print(f"smigc: interrupted; finished chunks are in {out}/chunks; continue with --resume", file=sys.stderr)
        return 130
    for law, stats in summary["by_controller"].items():
        name = law_title(law)
        p50 = stats["los_below_1deg_after_s"]["p50"]
        median = "never" if common.missing(p50) else f"{p50:.2f} s"
        print(
            f"{name}: {stats['engagements']} engagements, {stats['completed']} completed, "
            f"convergence rate {stats['convergence_rate']:.3f}, median LOS < 1 deg after {median}"
        )
        print("  departures:")
        print("\n".join(departures_table(stats["departures_by_reason"])))
        if stats["not_flown_by_reason"]:
            print("  not flown:")
            print("\n".join(departures_table(stats["not_flown_by_reason"])))
    for law, by in (summary.get("by_turbulence_intensity") or {}).items():
        print(f"{law_title(law)} by turbulence intensity:")
        for intensity, stats in by.items():
            print(
                f"    {intensity:<9} {stats['engagements']:>6} engagements, convergence rate "
                f"{stats['convergence_rate']:.3f}, departures {sum(stats['departures_by_reason'].values())}"
            )
    print(f"  {summary['wall_time_s']:.1f} s wall; wrote {out}/")
    outputs_cli.write_requested(args, out)
    return 0


def _announce_law_code(campaign_json: dict, meta: Path) -> None:
    """Say which law code a campaign file names before reading it imports (and runs) that code."""
    from smigc.laws.registry import law_code

    base = campaign_json.get("base") if isinstance(campaign_json, dict) else None
    controller = base.get("controller") if isinstance(base, dict) else None
    specs = [controller.get("kind")] if isinstance(controller, dict) else []
    laws = campaign_json.get("controllers") if isinstance(campaign_json, dict) else None
    specs += laws if isinstance(laws, list) else []
    for code in dict.fromkeys(filter(None, map(law_code, specs))):
        print(f"smigc: {meta} names the law in {code}: loading it runs its code", file=sys.stderr)


def _cmd_replay(args) -> int:
    from smigc.outputs.rundir import safe_folder_name
    from smigc.scenario import Scenario
    from smigc.sim import simulate
    from smigc.studies import montecarlo as mc

    src = Path(args.campaign)
    meta = src / mc.CAMPAIGN_FILE
    if not meta.is_file():
        raise ValueError(f"{src}: not a campaign folder ({mc.CAMPAIGN_FILE} missing)")
    try:
        data = json.loads(meta.read_text())
        _announce_law_code(data, meta)
        campaign = mc.Campaign.from_json(data)
    except (KeyError, TypeError, AttributeError, json.JSONDecodeError) as exc:
        what = f"it has no {exc.args[0]!r}" if isinstance(exc, KeyError) else str(exc).splitlines()[0]
        raise ValueError(f"{meta}: not a campaign file smigc wrote ({what})") from None
    law = args.controller or campaign.controllers[0]
    if law not in campaign.controllers:
        by_name = {campaign.law_name(spec): spec for spec in campaign.controllers}  # results name laws so
        if law not in by_name:
            raise ValueError(f"--controller {law}: the campaign flew {', '.join(by_name)}")
        law = by_name[law]
    values, scenario = campaign.member(args.engagement, law)
    if not isinstance(scenario, Scenario):
        raise ValueError(f"engagement {args.engagement} has no valid scenario: {scenario}")
    common.prepare([scenario.law()], scenario)
    result = simulate(scenario, progress=common.progress())
    result.seed = mc.engagement_seed(campaign.seed, args.engagement)
    result.extra["engagement"] = args.engagement
    result.extra["sampled"] = values
    out = Path(args.out) if args.out else src / f"replay-{args.engagement}-{safe_folder_name(scenario.law().name)}"
    common.write_run(result, out)
    _print_result(result, out)
    outputs_cli.write_requested(args, out)
    return 0


def _cmd_laws(args) -> int:
    from smigc.laws import known_laws, law_class
    from smigc.laws.observation import describe

    if args.observation:
        print("The observation a law's step reads as obs[OBS.<name>] (model units):")
        for index, name, unit, text in describe():
            print(f"  {index:2d}  {name:<28} {unit:<12} {text}")
        return 0
    specs = list(dict.fromkeys(args.laws)) or list(known_laws())  # the laws asked for, else every law found
    rows = []
    for spec in specs:
        cls = law_class(spec)
        rows.append(
            {
                "name": cls.name,
                "source": known_laws().get(spec, spec),
                "tuning_parameters": cls.tuning_parameters,
                "description": cls.description,
                "diagnostics": list(cls.diagnostics),
                "parameters": [{"name": n, "default": d, "description": t} for n, d, t in cls.parameter_table()],
                "search_space": {
                    n: {"low": lo, "high": hi, "log": log} for n, (lo, hi, log) in cls.search_space.items()
                },
            }
        )
    if args.json:
        print(json.dumps(rows, indent=2))
        return 0
    for row in rows:
        print(f"{row['name']}  ({row['source']}; {row['tuning_parameters']} tuning parameters)")
        if row["description"]:
            print(f"  {row['description']}")
        width = max((len(p["name"]) for p in row["parameters"]), default=0)
        for p in row["parameters"]:
            print(f"    {p['name']:<{width}} = {p['default']:<18} {p['description']}")
        if row["diagnostics"]:
            print(f"  diagnostics: {', '.join(row['diagnostics'])}")
        if row["search_space"]:
            ranges = [
                f"{n} {r['low']:g}..{r['high']:g}{' (log)' if r['log'] else ''}" for n, r in row["search_space"].items()
            ]
            print(f"  smigc tune varies: {', '.join(ranges)}")
    return 0


_LAW_HELP = (
    f"law: {', '.join(BUILTIN)}, an installed law's name, module:Class or path/to/file.py:Class "
    "(`smigc laws` lists them)"
)


RUN_DESCRIPTION = """\
Fly one engagement and write its files. Without SCENARIO it flies the preset `paper` (the
paper's Table 1 engagement) with the scenario's law (SMIGC for `paper`), and writes to
out/<scenario>-<controller>/ (out/paper-smigc/ for `smigc run`): history.csv (one row per
step), summary.json (status, message, metrics) and the paper's Figures 2-5 as PNG."""

TRIM_DESCRIPTION = """\
Trim the F-16 for steady wings-level, climbing or turning flight and print the controls and
attitude (SI and degrees; --json for a machine-readable copy)."""

TABLES_HELP = (
    "aerodynamic table set: 'textbook' (default; Stevens & Lewis as printed, reproduces the book's check case "
    "and trims), 'aerobench' (the AeroBenchVVPython transcription: 18 roll-moment CL and 2 CZ_ALPHA entries "
    "differ; use it to compare with AeroBench's F-16) or 'nasa-s119' (NASA's DAVE-ML F-16: the same 18 CL, "
    "1 DLDR, 2 damping and 4 thrust entries differ; reproduces NASA's check cases)"
)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="smigc",
        description="Integrated guidance and control of a chasing F-16: fly SMIGC, PPG/DI, SMIGC-STA, SMIGC-EP "
        "or your own law.",
        epilog="Run `smigc COMMAND --help` for a command's options; `smigc run` flies the paper's engagement.",
    )
    parser.add_argument("--version", action="version", version=f"smigc {__version__}")
    sub = parser.add_subparsers(dest="command", title="commands", metavar="COMMAND", parser_class=_Parser)

    p = sub.add_parser(
        "trim", help="trim the F-16 for steady level, climbing or turning flight", description=TRIM_DESCRIPTION
    )
    p.add_argument("--speed", type=float, required=True, help="true airspeed, m/s")
    p.add_argument("--altitude", type=float, required=True, help="altitude, m")
    p.add_argument("--turn-rate", type=float, default=0.0, help="turn rate, deg/s, positive right (default 0)")
    p.add_argument("--gamma", type=float, default=0.0, help="flight-path angle, deg (default 0)")
    p.add_argument("--xcg", type=float, default=0.35, help="c.g. as a fraction of the mean chord (default 0.35)")
    p.add_argument("--tables", choices=("textbook", "aerobench", "nasa-s119"), default="textbook", help=TABLES_HELP)
    p.add_argument("--json", action="store_true", help="print JSON (every field named with its SI unit)")
    p.set_defaults(func=_cmd_trim)

    p = sub.add_parser(
        "run",
        help="fly one engagement (default: the paper's) and write history.csv, summary.json and Figures 2-5",
        description=RUN_DESCRIPTION,
    )
    p.add_argument(
        "scenario", nargs="?", default="paper", help="preset (paper, paper-dispersed) or a TOML file (default: paper)"
    )
    p.add_argument("--controller", metavar="LAW", help="override the scenario's " + _LAW_HELP)
    p.add_argument("--out", help="output folder (default out/<scenario>-<law>, e.g. out/paper-smigc)")
    outputs_cli.add_output_arguments(p)
    p.set_defaults(func=_cmd_run)

    p = sub.add_parser(
        "compare",
        help="fly several laws on one scenario (default: PPG/DI and SMIGC on the paper's), figures side by side",
        description="Fly several laws on one scenario (default: PPG/DI and SMIGC on the preset `paper`) and write "
        "each run, the figures side by side (a) PPG/DI, b) SMIGC, ...) and metrics.md to out/<scenario>-compare/.",
    )
    p.add_argument("scenario", nargs="?", default="paper", help="preset name or a TOML file (default: paper)")
    p.add_argument(
        "--controllers",
        default="ppg-di,smigc",
        metavar="LAW[,LAW...]",
        help="the laws, comma-separated (default ppg-di,smigc; PPG/DI is drawn before SMIGC, as in the paper)",
    )
    p.add_argument("--out", help="output folder (default out/<scenario>-compare)")
    outputs_cli.add_output_arguments(p)
    p.set_defaults(func=_cmd_compare)

    p = sub.add_parser("montecarlo", help="fly a dispersed campaign (chunks on this machine's cores or Dask workers)")
    p.add_argument("scenario", nargs="?", default="paper", help="preset or TOML file with a [dispersions] table")
    p.add_argument("--n", type=int, default=1000, help="number of engagements (default 1000)")
    p.add_argument("--controller", metavar="LAW", help="override the scenario's " + _LAW_HELP)
    p.add_argument("--compare", action="store_true", help="fly the same samples with PPG/DI and SMIGC")
    p.add_argument("--controllers", metavar="LAW[,LAW...]", help="fly the same samples with each of these laws")
    p.add_argument("--seed", type=int, default=0, help="campaign seed (default 0)")
    where = p.add_mutually_exclusive_group()
    where.add_argument(
        "--workers",
        type=int,
        help="local Dask worker processes (default, and 0: none, this process flies the chunks, one per core)",
    )
    where.add_argument("--scheduler", help="address of an existing Dask scheduler, e.g. tcp://host:8786")
    p.add_argument("--chunk-size", type=int, default=100, help="engagements per chunk (default 100)")
    p.add_argument("--resume", action="store_true", help="continue an interrupted campaign in --out")
    p.add_argument("--out", help="output folder (default out/<scenario>-montecarlo)")
    outputs_cli.add_output_arguments(p, acmi=False)
    p.set_defaults(func=_cmd_montecarlo)

    p = sub.add_parser("replay", help="fly one campaign member again, exactly as `smigc run` would")
    p.add_argument("campaign", help="campaign folder (written by `smigc montecarlo`)")
    p.add_argument("--engagement", type=int, required=True, help="engagement index")
    p.add_argument("--controller", metavar="LAW", help="which law's flight (default: the campaign's first)")
    p.add_argument("--out", help="output folder (default CAMPAIGN/replay-K-<law>)")
    outputs_cli.add_output_arguments(p)
    p.set_defaults(func=_cmd_replay)

    p = sub.add_parser("laws", help="list every law smigc finds, with its parameters, defaults and units")
    p.add_argument(
        "laws", nargs="*", metavar="LAW", help="describe only these laws (names, module:Class or file.py:Class)"
    )
    p.add_argument("--json", action="store_true", help="print JSON instead of text")
    p.add_argument("--observation", action="store_true", help="list the observation vector a law reads instead")
    p.set_defaults(func=_cmd_laws)

    outputs_cli.register_subcommands(sub)

    from smigc.cli.envelope import add_envelope_parser  # smigc envelope: capture-region maps

    add_envelope_parser(sub)
    from smigc.cli.tune import add_tune_parser  # smigc tune: Optuna studies of a law's parameters

    add_tune_parser(sub)
    from smigc.cli.falsify import add_falsify_parser  # smigc falsify: where a law breaks

    add_falsify_parser(sub)
    return parser


def _silence_stdout() -> None:
    """After a reader closed stdout (``| head``): send the rest to /dev/null, so that the
    interpreter's final flush does not fail again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):  # stdout without a file descriptor (captured)
        pass


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``smigc`` console script; returns the exit status.

    Bare ``smigc`` prints the usage and the command list. Bad input exits 2 with one line
    on stderr; a closed stdout (``smigc compare | head -1``) is harmless: every file is
    written before anything is printed, and the exit status stays 0.
    """
    global _PROCESS
    _PROCESS = argv is None
    try:
        return _main(argv)
    finally:
        if _PROCESS:
            # The interpreter's last collections would walk every object numba, pandas and
            # matplotlib made (0.4 s after a campaign); the process ends now: skip them.
            gc.freeze()


_PROCESS = False
"""True while :func:`main` runs as the process's entry point (``smigc``, ``python -m smigc``),
not called from Python (tests): only then may it change the process's garbage collector."""


def settle_heap() -> None:
    """Move every object made so far (the imports, the loaded kernels) out of the collector's
    sight when smigc is the process: a campaign's full collections then walk only what it
    makes, not the ~200,000 objects of numba, pydantic and pandas (0.3 s for --n 2000)."""
    if _PROCESS:
        gc.freeze()


def collector_off() -> None:
    """Switch the cyclic garbage collector off for the rest of the process when smigc is the
    process. An in-process campaign makes no reference cycles to reclaim (after --n 1000 with the collector
    off, ``gc.collect()`` finds 0 unreachable objects, and the peak memory is the same), but its
    ~600 collections cost 0.24 s of CPU, 0.12 s of them before the first flight."""
    if _PROCESS:
        gc.disable()


def _main(argv: list[str] | None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    try:
        status = args.func(args)
        sys.stdout.flush()  # a closed stdout fails here, inside the handler, not at exit
        return status
    except BrokenPipeError:
        _silence_stdout()
        return 0
    except ValueError as exc:
        print(f"smigc: error: {exc}", file=sys.stderr)
        return 2
    except FileNotFoundError as exc:
        print(f"smigc: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"smigc: error: {exc}", file=sys.stderr)
        return 2
    except MemoryError:
        print("smigc: error: not enough memory for this run (shorten simulation.duration_s)", file=sys.stderr)
        return 2
    except KeyboardInterrupt:  # (montecarlo and envelope say more: where the chunks are)
        print("smigc: interrupted", file=sys.stderr)
        return 130
