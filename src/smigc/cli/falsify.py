"""``smigc falsify``: its arguments and the command (the search itself is :mod:`smigc.studies.falsify`)."""

from __future__ import annotations

import re
import sys
from pathlib import Path

from smigc.studies.falsify import SPECS
from smigc.studies.search import SAMPLERS


def add_falsify_parser(sub) -> None:
    """Add ``smigc falsify`` to the CLI's subparsers."""
    p = sub.add_parser(
        "falsify",
        help="search a box of scenario parameters for where a law fails a specification",
        description=(
            "Search the box of scenario parameters (dotted paths, as [dispersions] takes them) for the engagement "
            "where the law does worst against a specification, whose margin is negative when violated: "
            + "; ".join(f"{name}: {text}" for name, text in SPECS.items())
            + ". The same budget on uniform random sampling is flown beside it for comparison. Writes OUT/worst.toml "
            "(runnable: `smigc run OUT/worst.toml` reproduces the worst case), OUT/worst/ (its run and figures), "
            "trials.parquet and summary.json. Method: docs/falsify.md."
        ),
    )
    p._negative_number_matcher = re.compile(r"^-\.?\d")
    p.add_argument(
        "scenario", nargs="?", default="paper", help="'paper' or a TOML file (its [dispersions] are ignored)"
    )
    p.add_argument("--controller", help="the law (default: the scenario's)")
    p.add_argument(
        "--range",
        action="append",
        default=[],
        metavar="PATH=LO:HI|PATH=a,b",
        help="a side of the box (repeat), e.g. geometry.los_bearing_deg=0:180 or target.maneuver.kind=turn,weave",
    )
    p.add_argument("--space", help="a TOML file with a [space] table of path = [lo, hi] or { choice = [...] }")
    p.add_argument("--spec", default="capture", choices=tuple(SPECS), help="specification (default capture)")
    p.add_argument("--budget", type=int, required=True, help="runs the search may fly")
    p.add_argument("--sampler", default="cmaes", choices=SAMPLERS, help="Optuna sampler (default cmaes)")
    p.add_argument("--seed", type=int, default=0, help="sampler seed (default 0)")
    p.add_argument("--generation", type=int, help="runs flown as one batch (default: CMA-ES's population, else 8)")
    p.add_argument("--no-random", action="store_true", help="skip the random-sampling comparison")
    p.add_argument("--out", help="output folder (default out/<scenario>-falsify-<law>)")
    from smigc.cli.outputs import add_output_arguments

    add_output_arguments(p, acmi=True, report=False)  # --acmi: the worst case's run, OUT/worst/<scenario>.acmi
    p.set_defaults(func=cmd_falsify)


def cmd_falsify(args) -> int:
    """``smigc falsify``: read the scenario and the box, search, write the worst case and its run."""
    from smigc.cli.common import law_title, prepare, progress, write_run
    from smigc.outputs.rundir import safe_folder_name
    from smigc.scenario import load_scenario
    from smigc.sim import simulate
    from smigc.studies import falsify as F

    if args.budget < 1:
        raise ValueError(f"--budget must be >= 1, got {args.budget}")
    if args.generation is not None and args.generation < 1:
        raise ValueError(f"--generation must be >= 1, got {args.generation}")
    base = load_scenario(args.scenario)
    law_spec = args.controller or base.controller.kind
    law = base.law(law_spec)
    if args.range and args.space:
        raise ValueError("give the box as --range ... or as --space FILE, not both")
    if args.space:
        table, source = F.read_space(args.space), f"--space {args.space}"
    else:
        table, source = dict(F.parse_range(text) for text in args.range), "--range"
        if len(table) != len(args.range):
            raise ValueError("--range: a path is given twice")
    box = F.build_box(base, table, source)
    name = "paper" if str(args.scenario) == "paper" else base.name
    out = Path(args.out) if args.out else Path("out") / f"{safe_folder_name(name)}-falsify-{safe_folder_name(law.name)}"
    prepare([law], base, batch=True)
    print(
        f"falsify: {law_title(law.name)}, spec {args.spec}, {args.budget} runs over {len(box)} paths ({args.sampler})"
    )
    try:
        summary = F.falsify(
            base,
            law_spec,
            box,
            spec=args.spec,
            budget=args.budget,
            out=out,
            sampler=args.sampler,
            seed=args.seed,
            generation=args.generation,
            compare_random=not args.no_random,
            progress=progress(),
        )
    except KeyboardInterrupt:
        print("smigc: interrupted (a search is not resumable: run it again)", file=sys.stderr)
        return 130
    worst_scenario = load_scenario(out / F.WORST_FILE)
    result = simulate(worst_scenario)
    write_run(result, out / "worst")
    from smigc.cli.outputs import write_requested

    write_requested(args, out / "worst")
    verdict = "FALSIFIED" if summary["falsified"] else "not falsified"
    first = summary["first_falsified_trial"]
    print(
        f"  {verdict}: minimum margin {summary['min_margin']:+.4f}"
        + (f", first falsified at run {first + 1}" if first is not None else "")
        + f"; {summary['falsifying_trials']} of {args.budget} runs violate it"
    )
    values = ", ".join(
        f"{k} = {v:.4g}" if isinstance(v, float) else f"{k} = {v}"
        for k, v in summary["worst"].items()
        if k in summary["box"]
    )
    print(f"  worst: {values}: {result.status} ({result.message})")
    if summary["random"] is not None:
        r = summary["random"]
        rf = r["first_falsified_trial"]
        print(
            f"  random sampling, same budget: minimum margin {r['min_margin']:+.4f}"
            + (f", first falsified at run {rf + 1}" if rf is not None else ", not falsified")
        )
    print(f"  {summary['wall_time_s']:.1f} s wall; wrote {out}/ (reproduce: smigc run {out / F.WORST_FILE})")
    return 0
