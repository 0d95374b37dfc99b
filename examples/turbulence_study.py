"""Issue 9's study: every built-in law on the paper scenario in rough air, with sensor latency.

    python examples/turbulence_study.py
    python examples/turbulence_study.py --figure docs/turbulence-study.png --table study.md
    python examples/turbulence_study.py --laws smigc,ppg-di --seeds 1 --duration-s 40

Each law (``smigc.known_laws()``) flies the paper scenario (130 s, 10 ms steps, actuators on)
in still air and in Dryden turbulence of intensity light, moderate and severe (MIL-HDBK-1797's
low-altitude σ and scale lengths at the chaser's altitude, angular gusts on, the block's
default update every second step), for turbulence seeds 1..``--seeds`` (10), with a sensor
latency of 0, 20 and 50 ms (the law sees the state of 0, 2 and 5 steps ago; it still runs at
every step). Per cell (law, intensity, latency), over the
seeds whose run completed:

- ``LOS RMS``: the root mean square of the true LOS error after 20 s, deg;
- ``rev/s``: command reversals per second after 20 s (the metric
  ``command_reversals_per_s_after_20s``: a surface command changing direction while moving
  faster than the reversal threshold);
- ``surf. rate RMS``: surface activity after 20 s, the root of the summed mean squares of
  the elevator, aileron and rudder rates (deg/s, from the actuator positions);

and ``departed``: how many of the seeds stopped early, and why (status). Writes the markdown
table to stdout (and ``--table``): one row per law and turbulence, each column giving the
three latencies (``--long``: one row per latency, with the seeds' min–max); with ``--figure``,
a grid of the three measures against latency, one column per intensity, one line per law
(× where seeds departed), and a last row counting the departed runs.
"""

from __future__ import annotations

import argparse
import math
from collections import Counter
from pathlib import Path

import numpy as np

import smigc
from smigc.outputs.plots import law_title
from smigc.studies import batch

INTENSITIES = ("none", "light", "moderate", "severe")
LATENCIES_S = (0.0, 0.02, 0.05)
AFTER_S = 20.0


def scenario(base: smigc.Scenario, law: str, intensity: str, seed: int, latency_s: float, duration_s: float):
    """The paper scenario flown by ``law`` in ``intensity`` turbulence (``none``: still air)."""
    d = base.model_dump()
    d["controller"]["kind"] = law
    d["simulation"]["duration_s"] = duration_s
    d["sensors"]["latency_s"] = latency_s
    d["turbulence"] = None if intensity == "none" else {"model": "dryden", "intensity": intensity, "seed": seed}
    return type(base).model_validate(d)


def measures(h: dict, dt: float) -> tuple[float, float]:
    """(LOS-error RMS after 20 s, deg; surface-rate RMS after 20 s, deg/s) of one history."""
    t = h["time_s"]
    late = t >= AFTER_S
    if late.sum() < 2:
        return math.nan, math.nan
    los = h["los_error_deg"][late]
    ms = 0.0
    for name in ("elevator_deg", "aileron_deg", "rudder_deg"):
        rate = np.diff(h[name][late]) / dt
        ms += float(np.mean(rate**2))
    return float(np.sqrt(np.mean(los**2))), math.sqrt(ms)


def fly(laws, seeds: int, duration_s: float) -> list[dict]:
    """Every cell of the study: one dict per (law, intensity, latency) with per-seed lists."""
    base = smigc.load_scenario("paper")
    cells = []
    for law in laws:
        for intensity in INTENSITIES:
            seed_list = [0] if intensity == "none" else list(range(1, seeds + 1))
            runs = [(lat, s) for lat in LATENCIES_S for s in seed_list]
            flown = batch.run([scenario(base, law, intensity, s, lat, duration_s) for lat, s in runs], histories=True)
            for lat in LATENCIES_S:
                idx = [i for i, (la, _) in enumerate(runs) if la == lat]
                cell = {
                    "law": law,
                    "intensity": intensity,
                    "latency_ms": round(lat * 1000),
                    "los": [],
                    "surf": [],
                    "rev": [],
                    "status": [],
                }
                for i in idx:
                    status = smigc.Status(flown.status[i]) if flown.status[i] >= 0 else None
                    label = status.label if status is not None else "not_flown"
                    cell["status"].append(label)
                    if label == "completed":
                        los, surf = measures(flown.histories[i], base.simulation.step_s)
                        cell["los"].append(los)
                        cell["surf"].append(surf)
                        cell["rev"].append(float(flown.metrics["command_reversals_per_s_after_20s"][i]))
                cells.append(cell)
            del flown
    return cells


def _mean(values) -> float:
    return float(np.mean(values)) if values else math.nan


def _cell_text(values, fmt: str) -> str:
    if not values:
        return "—"
    if len(values) == 1:
        return format(values[0], fmt)
    return f"{format(np.mean(values), fmt)} ({format(min(values), fmt)}–{format(max(values), fmt)})"


def _departed(statuses) -> str:
    gone = Counter(s for s in statuses if s != "completed")
    if not gone:
        return f"0/{len(statuses)}"
    return f"{sum(gone.values())}/{len(statuses)} " + ", ".join(
        f"{k}" + (f" ×{n}" if n > 1 else "") for k, n in gone.items()
    )


def table(cells) -> str:
    """The study as a markdown table (mean over completed seeds, with min–max)."""
    lines = [
        "| law | turbulence | latency | LOS RMS after 20 s [deg] | rev/s after 20 s | surf. rate RMS [deg/s] "
        "| departed |",
        "|---|---|---:|---:|---:|---:|---|",
    ]
    for c in cells:
        lines.append(
            f"| {law_title(c['law'])} | {'still air' if c['intensity'] == 'none' else c['intensity']} | "
            f"{c['latency_ms']} ms | {_cell_text(c['los'], '.3f')} | {_cell_text(c['rev'], '.2f')} | "
            f"{_cell_text(c['surf'], '.1f')} | {_departed(c['status'])} |"
        )
    return "\n".join(lines) + "\n"


def _short(value: float, digits: int) -> str:
    return "—" if value != value else f"{value:.{digits}f}"


def compact_table(cells) -> str:
    """One row per (law, turbulence); each column gives the three latencies, 0 / 20 / 50 ms
    (means over the completed seeds; — where none completed), then the reasons of the departures."""
    lat = [round(x * 1000) for x in LATENCIES_S]
    head = " / ".join(f"{m}" for m in lat) + " ms"
    lines = [
        f"| law | turbulence | LOS RMS after 20 s [deg], {head} | rev/s after 20 s, {head} | "
        f"surface-rate RMS [deg/s], {head} | departed, {head} |",
        "|---|---|---:|---:|---:|---:|",
    ]
    keys = []
    for c in cells:
        if (c["law"], c["intensity"]) not in keys:
            keys.append((c["law"], c["intensity"]))
    reasons = Counter()
    for law, intensity in keys:
        row = {c["latency_ms"]: c for c in cells if c["law"] == law and c["intensity"] == intensity}
        los = " / ".join(_short(_mean(row[m]["los"]), 2) for m in lat)
        rev = " / ".join(_short(_mean(row[m]["rev"]), 0) for m in lat)
        surf = " / ".join(_short(_mean(row[m]["surf"]), 1) for m in lat)
        gone = []
        for m in lat:
            bad = [s for s in row[m]["status"] if s != "completed"]
            reasons.update(bad)
            gone.append(f"{len(bad)}/{len(row[m]['status'])}" if bad else "–")
        name = "still air" if intensity == "none" else intensity
        lines.append(f"| {law_title(law)} | {name} | {los} | {rev} | {surf} | {' · '.join(gone)} |")
    note = ", ".join(f"{k} ({n})" for k, n in reasons.items()) or "none"
    return "\n".join(lines) + f"\n\nDepartures by status: {note}.\n"


def figure(cells, path: Path, laws) -> None:
    """The measures (rows) against latency, one column per intensity, one line per law; the last
    row counts the departed seeds (the lines above are means over the completed ones, × where
    some departed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = (
        ("los", "LOS error RMS\nafter 20 s [deg]", "log"),
        ("surf", "surface-rate RMS\nafter 20 s [deg/s]", "log"),
        ("rev", "command reversals / s\nafter 20 s", "linear"),
        ("gone", "departed runs\n(of the seeds)", "linear"),
    )
    fig, axes = plt.subplots(
        len(rows), len(INTENSITIES), figsize=(4.0 * len(INTENSITIES), 11.0), sharex=True, sharey="row", squeeze=False
    )
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    lat_ms = [round(x * 1000) for x in LATENCIES_S]
    width = 0.8 * (lat_ms[1] - lat_ms[0]) / max(len(laws), 1)
    for j, intensity in enumerate(INTENSITIES):
        for k, law in enumerate(laws):
            color = colors[k % len(colors)]
            mine = {c["latency_ms"]: c for c in cells if c["law"] == law and c["intensity"] == intensity}
            gone = [sum(s != "completed" for s in mine[m]["status"]) for m in lat_ms]
            for i, (key, _, _) in enumerate(rows[:-1]):
                y = [_mean(mine[m][key]) for m in lat_ms]
                axes[i, j].plot(lat_ms, y, "o-", color=color, label=law_title(law))
                hit = [(m, v) for m, v, g in zip(lat_ms, y, gone, strict=True) if g and v == v]
                if hit:
                    axes[i, j].plot(*zip(*hit, strict=True), "x", ms=11, mew=2.5, color=color)
            offset = (k - (len(laws) - 1) / 2) * width
            axes[-1, j].bar([m + offset for m in lat_ms], gone, width=width, color=color, label=law_title(law))
        axes[0, j].set_title("still air (one run per latency)" if intensity == "none" else f"Dryden, {intensity}")
        axes[-1, j].set_xlabel("sensor latency [ms]")
        axes[-1, j].set_xticks(lat_ms)
    for i, (_, label, scale) in enumerate(rows):
        axes[i, 0].set_ylabel(label)
        for ax in axes[i]:
            ax.set_yscale(scale)
            ax.grid(True, which="both", alpha=0.3)
    most = max(len(c["status"]) for c in cells)
    axes[-1, 0].set_ylim(0, most + 0.2)
    axes[-1, 0].set_yticks(range(most + 1))
    axes[0, 0].legend(fontsize="small")
    fig.suptitle(
        "Paper scenario in rough air: means over the turbulence seeds whose run completed "
        "(× where some departed); last row: departures"
    )
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument(
        "--laws", default=",".join(smigc.known_laws()), help="comma-separated (default: every built-in law)"
    )
    ap.add_argument("--seeds", type=int, default=10, help="turbulence seeds per cell (1..N)")
    ap.add_argument("--duration-s", type=float, default=130.0)
    ap.add_argument("--table", type=Path, help="also write the markdown table here")
    ap.add_argument("--long", action="store_true", help="one row per latency, with the seeds' min-max")
    ap.add_argument("--figure", type=Path, help="write the figure here (PNG)")
    args = ap.parse_args(argv)
    laws = [s.strip() for s in args.laws.split(",") if s.strip()]
    cells = fly(laws, args.seeds, args.duration_s)
    text = table(cells) if args.long else compact_table(cells)
    print(text, end="")
    if args.table:
        args.table.write_text(text)
    if args.figure:
        figure(cells, args.figure, laws)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
