"""Is SMIGC easier to tune than PPG/DI? Tune each law on the same training members, five study seeds each.

    python examples/tuning_study.py                                   # the README's study
    python examples/tuning_study.py --trials 30 --members 10 --seeds 2 --laws smigc,ppg-di   # a quick look

The paper's claim is that SMIGC needs 2 parameters where PPG/DI needs 7, which implies it is
easier to tune. This flies it: every law is tuned by ``smigc tune``'s machinery
(:func:`smigc.studies.tune.tune`, TPE, the default cost of docs/tune.md) on the same ``--members``
training members of ``paper-dispersed`` (campaign seed 0), once per sampler seed 0..``--seeds``-1,
and its defaults and its best are flown on the same ``--validation-members`` held-out members.
Per law it prints the tuning parameters, the defaults' and the best validation cost (median and
range over the seeds), and the trials needed to reach within 5 % of each study's best; it draws
every study's best-so-far curve in one figure (``--figure``), and it measures, for the first
seed of each law, the study's wall time against the same flights flown as one batch.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
import pandas as pd

from smigc.laws import law_class
from smigc.studies import batch
from smigc.studies import tune as T
from smigc.studies.campaign_files import read_campaign_spec

TITLES = {"smigc": "SMIGC", "ppg-di": "PPG/DI", "smigc-sta": "SMIGC-STA", "smigc-ep": "SMIGC-EP"}


def one_campaign_wall_s(base, dispersions, law_name: str, out: Path, members: int, validation: int = 0) -> float:
    """The wall time of the study's flights flown as one batch (every complete trial's law on the
    training members, then the defaults and the best on the validation members): what the study
    costs without its sampler, storage and figures."""
    frame = pd.read_parquet(out / T.TRIALS_FILE)
    done = frame[frame["state"] == "COMPLETE"]
    cls = law_class(law_name)
    table = base.law(law_name).params.model_dump()
    names = [c[len("param_") :] for c in frame.columns if c.startswith("param_")]
    laws = [T.law_with(cls, table, {n: row[f"param_{n}"] for n in names}) for _, row in done.iterrows()]
    train = T.draw_members(base, dispersions, 0, members)
    scenarios = [m for _ in laws for m in train]
    controllers = [law for law in laws for _ in train]
    if validation:
        summary = json.loads((out / T.SUMMARY_FILE).read_text())
        valid = T.draw_members(base, dispersions, 0, validation, validation=True)
        ends = [T.law_with(cls, table, summary["default_params"]), T.law_with(cls, table, summary["best_params"])]
        scenarios += [m for _ in ends for m in valid]
        controllers += [law for law in ends for _ in valid]
    start = time.perf_counter()
    batch.run(scenarios, controller=controllers)
    return time.perf_counter() - start


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--laws", default="smigc,ppg-di,smigc-sta,smigc-ep")
    ap.add_argument("--trials", type=int, default=60)
    ap.add_argument("--members", type=int, default=30)
    ap.add_argument("--validation-members", type=int, default=100)
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--out", default="out/tuning-study")
    ap.add_argument("--figure", help="write the best-so-far figure here (PNG)")
    args = ap.parse_args()
    base, dispersions, _ = read_campaign_spec("paper-dispersed")
    out = Path(args.out)
    rows, curves, overheads = [], {}, {}
    for law in args.laws.split(","):
        for seed in range(args.seeds):
            folder = out / law / f"seed-{seed}"
            if (folder / T.SUMMARY_FILE).is_file():
                summary = json.loads((folder / T.SUMMARY_FILE).read_text())
            else:
                summary = T.tune(
                    base,
                    dispersions,
                    law,
                    trials=args.trials,
                    members=args.members,
                    validation_members=args.validation_members,
                    seed=0,
                    sampler_seed=seed,
                    out=folder,
                )
                if seed == 0:
                    flights = one_campaign_wall_s(base, dispersions, law, folder, args.members, args.validation_members)
                    overheads[law] = (summary["wall_time_s"], flights)
            curves.setdefault(law, []).append(summary["best_so_far"])
            rows.append(
                {
                    "law": law,
                    "seed": seed,
                    **{
                        k: summary[k]
                        for k in (
                            "default_cost",
                            "best_cost",
                            "default_validation_cost",
                            "validation_cost",
                            "trials_to_within_5pct",
                        )
                    },
                }
            )
            print(
                f"{law} seed {seed}: best {summary['best_cost']:.2f} s, validation {summary['validation_cost']:.2f} s "
                f"(defaults {summary['default_validation_cost']:.2f} s), within 5 % after "
                f"{summary['trials_to_within_5pct']} trials",
                flush=True,
            )
    frame = pd.DataFrame(rows)
    out.mkdir(parents=True, exist_ok=True)
    frame.to_csv(out / "studies.csv", index=False)
    lines = [
        f"{args.trials} trials x {args.members} training members of paper-dispersed (campaign seed 0), "
        f"{args.validation_members} validation members, sampler seeds 0..{args.seeds - 1}, TPE, the default cost:",
        "",
        "| law | tuning parameters | defaults, validation cost [s] | best, validation cost [s] median (range) "
        "| trials to within 5 % of the best, median (range) |",
        "|---|---:|---:|---:|---:|",
    ]
    for law, g in frame.groupby("law", sort=False):
        v, n = g["validation_cost"], g["trials_to_within_5pct"]
        lines.append(
            f"| `{law}` | {law_class(law).tuning_parameters} | {g['default_validation_cost'].iloc[0]:.2f} "
            f"| {v.median():.2f} ({v.min():.2f}-{v.max():.2f}) | {n.median():.0f} ({n.min()}-{n.max()}) |"
        )
    for law, (study_s, flights_s) in overheads.items():
        lines.append(
            f"\n{law}: study {study_s:.1f} s wall, the same flights as one batch {flights_s:.1f} s "
            f"({study_s / flights_s:.2f}x)"
        )
    text = "\n".join(lines)
    (out / "table.md").write_text(text + "\n")
    print(text)
    if args.figure:
        write_figure(curves, args.figure)


def write_figure(curves: dict, path: str) -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.5, 4.5), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    for i, (law, runs) in enumerate(curves.items()):
        for j, curve in enumerate(runs):
            ax.plot(
                np.arange(1, len(curve) + 1),
                curve,
                color=f"C{i}",
                alpha=0.8,
                lw=1.2,
                label=f"{TITLES.get(law, law)} ({law_class(law).tuning_parameters} parameters)" if j == 0 else None,
            )
    from matplotlib.ticker import FuncFormatter

    ax.set_yscale("log")
    plain = FuncFormatter(lambda v, _: f"{v:g}")
    ax.yaxis.set_major_formatter(plain)
    ax.yaxis.set_minor_formatter(plain)
    ax.set_xlabel("trials (trial 1: the defaults)")
    ax.set_ylabel("best cost so far [s], training members")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="small")
    ax.set_title("tuning on paper-dispersed: each law, five sampler seeds", fontsize="medium")
    fig.savefig(path, dpi=110)


if __name__ == "__main__":
    main()
