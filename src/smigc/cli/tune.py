"""``smigc tune``: its arguments and the command (the study itself is :mod:`smigc.studies.tune`)."""

from __future__ import annotations

import sys
from pathlib import Path

from smigc.studies.search import SAMPLERS, make_sampler


def add_tune_parser(sub) -> None:
    """Add ``smigc tune`` to the CLI's subparsers."""
    p = sub.add_parser(
        "tune",
        help="tune a law's parameters on a campaign's members (Optuna), and check the result on held-out members",
        description=(
            "Improve a law's parameters on M engagements of a campaign (common random numbers: every trial "
            "flies the same members), then fly the defaults and the best on V validation members drawn from a "
            "disjoint stream. Trial 0 is the law's defaults. Each generation of candidates flies as one batch. "
            "The cost (seconds, lower is better; a [tune] table in the campaign file changes it) is the mean over "
            "members of the time after which the LOS error stays below 1 deg, more for a run that never settles "
            "and more again for one that stops, plus a penalty for alpha and load factor beyond the limits. "
            "Writes OUT/study.db (Optuna; optuna-dashboard opens it), trials.parquet, best.toml (runnable with "
            "`smigc run`), summary.json and tune_*.png. Method: docs/tune.md."
        ),
    )
    p.add_argument("campaign", help="a campaign: 'paper-dispersed' or a TOML file with [dispersions]")
    p.add_argument("--controller", required=True, help="the law to tune (`smigc laws` shows its search space)")
    p.add_argument("--trials", type=int, required=True, help="complete trials in all, trial 0 (the defaults) included")
    p.add_argument("--members", type=int, required=True, help="training members every trial flies")
    p.add_argument(
        "--validation-members", type=int, default=0, help="held-out members the defaults and the best fly at the end"
    )
    p.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="NAME=LO:HI[:log]",
        help="tune this parameter over this range (repeat; replaces the law's declared search space)",
    )
    p.add_argument("--sampler", default="tpe", choices=SAMPLERS, help="Optuna sampler (default tpe)")
    p.add_argument("--seed", type=int, default=0, help="seed of the members (and of the sampler; default 0)")
    p.add_argument("--sampler-seed", type=int, help="seed of the sampler alone (default: --seed)")
    p.add_argument("--generation", type=int, help="candidates flown as one batch (default: 8; CMA-ES: its population)")
    dask = p.add_mutually_exclusive_group()
    dask.add_argument(
        "--workers", type=int, help="fly the generations on a local Dask cluster of W processes (0: one per core)"
    )
    dask.add_argument("--scheduler", metavar="ADDRESS", help="fly the generations on this Dask scheduler's workers")
    p.add_argument("--storage", help="Optuna storage URL (default sqlite:///OUT/study.db), e.g. postgresql://...")
    p.add_argument("--resume", action="store_true", help="continue the study in OUT up to --trials")
    p.add_argument("--out", help="output folder (default out/<campaign>-tune-<law>)")
    p.set_defaults(func=cmd_tune)


def cmd_tune(args) -> int:
    """``smigc tune``: read the campaign, compile, run the study, print the result."""
    from smigc.cli.common import law_title, prepare, progress
    from smigc.outputs.rundir import safe_folder_name
    from smigc.studies import tune as T
    from smigc.studies.campaign_files import read_campaign_spec

    for flag, value, least in (("--trials", args.trials, 1), ("--members", args.members, 1)):
        if value < least:
            raise ValueError(f"{flag} must be >= {least}, got {value}")
    sections: dict = {"tune": {}}
    base, dispersions, notes = read_campaign_spec(args.campaign, sections=sections)
    cost = _cost(sections["tune"], args.campaign)
    law = base.law(args.controller)
    T.search_space(type(law), args.param)  # a bad --param stops before anything compiles
    make_sampler(args.sampler, args.seed, cost.constraints)
    name = "paper-dispersed" if str(args.campaign) == "paper-dispersed" else base.name
    out = Path(args.out) if args.out else Path("out") / f"{safe_folder_name(name)}-tune-{safe_folder_name(law.name)}"
    for note in notes:
        print(f"smigc: {note}", file=sys.stderr)
    prepare([law], base, batch=True)
    print(
        f"tune: {law_title(law.name)} on {args.members} members of {name}"
        + (f" (+{args.validation_members} validation)" if args.validation_members else "")
        + f", {args.trials} trials, {args.sampler} sampler, seed {args.seed}"
    )
    try:
        summary = T.tune(
            base,
            dispersions,
            args.controller,
            trials=args.trials,
            members=args.members,
            validation_members=args.validation_members,
            params=args.param,
            sampler=args.sampler,
            seed=args.seed,
            sampler_seed=args.sampler_seed,
            cost=cost,
            out=out,
            storage=args.storage,
            resume=args.resume,
            generation=args.generation,
            workers=args.workers,
            scheduler=args.scheduler,
            source=str(args.campaign),
            progress=progress(),
            report=lambda line: print(f"smigc: {line}", file=sys.stderr),
        )
    except KeyboardInterrupt:
        print(f"smigc: interrupted; the study is in {out}; continue with --resume", file=sys.stderr)
        return 130
    best = ", ".join(f"{k} = {v:.4g}" for k, v in summary["best_params"].items())
    print(f"  best trial {summary['best_trial']} of {summary['trials']}: cost {summary['best_cost']:.3f} s ({best})")
    print(f"  the defaults (trial 0): cost {summary['default_cost']:.3f} s")
    if summary["validation_cost"] is not None:
        print(
            f"  validation ({args.validation_members} members): best {summary['validation_cost']:.3f} s, "
            f"defaults {summary['default_validation_cost']:.3f} s"
        )
    print(f"  within 5 % of the best after {summary['trials_to_within_5pct']} trials")
    for name in summary["best_at_range_edge"]:
        r = summary["setup"]["space"][name]
        print(
            f"smigc: warning: the best {name} sits on an edge of its range {r['low']:g}..{r['high']:g}: "
            "the optimum may lie beyond it (widen it with --param)",
            file=sys.stderr,
        )
    print(
        f"  {summary['wall_time_s']:.1f} s wall ({summary['flights_wall_time_s']:.1f} s of flights); wrote {out}/ "
        f"(run the best with `smigc run {out / T.BEST_FILE}`)"
    )
    return 0


def _cost(table: dict, source) -> object:
    """The ``[tune]`` table as a :class:`~smigc.studies.tune.CostConfig`; one line naming the key at fault."""
    from pydantic import ValidationError

    from smigc.config_base import error_text, unknown_key_text
    from smigc.studies.tune import CostConfig

    if not isinstance(table, dict):
        raise ValueError(f"{source}: [tune] must be a table")
    for key in table:
        if key not in CostConfig.model_fields:
            text = unknown_key_text(list(CostConfig.model_fields), "[tune]", key)
            raise ValueError(f"{source}: [tune] {key}: {text}")
    try:
        return CostConfig(**table)
    except ValidationError as exc:
        err = exc.errors()[0]
        where = ".".join(str(part) for part in err["loc"])
        raise ValueError(f"{source}: [tune] {where}: {error_text(err)}") from None
