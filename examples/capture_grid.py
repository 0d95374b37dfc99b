"""Capture grid of issue 8 for one or more laws (a small script; `smigc envelope` is the tool).

    python examples/capture_grid.py smigc-ep,ppg-di,smigc
    python examples/capture_grid.py smigc-ep --range-m 6000 --altitude-m 8000 --speed-mps 220
    python examples/capture_grid.py smigc-ep --turn-dps 3
    python examples/capture_grid.py smigc-ep --altitude-m 8000 --range-keeper max_delta_speed_mps=200 \
        --range-keeper braking_decel_mps2=100 --range-keeper range_gain_per_s=1
    python examples/capture_grid.py smigc-ep,ppg-di,smigc --figure docs/capture-maps.png

Straight (or turning) target at ``--range-m``, chaser at ``--altitude-m`` and ``--speed-mps``
(the target flies at the same speed), ``--duration-s`` 90; LOS bearing 0-180 deg off the
chaser's nose in 15 deg steps by LOS elevation -60..60 deg in 15 deg steps (cells whose target
would start below the ground are left out). Capture = the run completes and the LOS error
settles below 1 deg. Prints, per law, the captured cells (all and front hemisphere, initial
LOS error <= 90 deg), the median capture time, the peak alpha and load factor over the grid
and a map of capture times (``Sn``: stopped with status n, ``-``: not captured).
"""

from __future__ import annotations

import argparse
import math
from collections import Counter

import numpy as np

import smigc
from smigc.studies import batch

BEARINGS_DEG = range(0, 181, 15)
ELEVATIONS_DEG = range(-60, 61, 15)


def grid(range_m: float, altitude_m: float, speed_mps: float, duration_s: float, turn_dps: float, range_keeper=None):
    """The grid's scenarios and their (bearing, elevation) keys (``range_keeper``: values of the
    scenario's ``[range_keeper]`` table, when given)."""
    base = smigc.load_scenario("paper")
    scenarios, keys = [], []
    for b in BEARINGS_DEG:
        for e in ELEVATIONS_DEG:
            if altitude_m + range_m * math.sin(math.radians(e)) < 0.0:
                continue
            d = base.model_dump()
            d["geometry"] = {"range_m": range_m, "los_bearing_deg": float(b), "los_elevation_deg": float(e)}
            d["chaser"].update(altitude_m=altitude_m, speed_mps=speed_mps)
            d["target"]["speed_mps"] = speed_mps
            if turn_dps:
                d["target"]["maneuver"].update(kind="turn", turn_rate_dps=turn_dps, start_s=0.0)
            d["simulation"]["duration_s"] = duration_s
            d["range_keeper"].update(range_keeper or {})
            scenarios.append(type(base).model_validate(d))
            keys.append((b, e))
    return scenarios, keys


def captured_cells(res) -> tuple[np.ndarray, np.ndarray]:
    """(captured mask, capture time s) of a batch."""
    status = np.asarray(res.status)
    t1 = np.asarray(res.metrics["los_below_1deg_after_s"])
    return (status == 0) & np.isfinite(t1), t1


def report(law: str, res, keys) -> None:
    """Print one law's figures and map."""
    status = np.asarray(res.status)
    captured, t1 = captured_cells(res)
    front = np.array([math.cos(math.radians(b)) * math.cos(math.radians(e)) >= -1e-9 for b, e in keys])
    alpha = np.asarray(res.metrics["peak_alpha_deg"])
    load = np.asarray(res.metrics["peak_load_factor_g"])
    median = float(np.median(t1[captured])) if captured.any() else math.nan
    print(
        f"{law}: captured {captured.sum()}/{len(keys)}, front hemisphere {captured[front].sum()}/{front.sum()}, "
        f"median capture {median:.1f} s, peak alpha {np.nanmax(alpha):.2f} deg, peak n {np.nanmax(load):.2f} g, "
        f"stops {dict(Counter(int(s) for s in status if s != 0))}"
    )
    print("  elev\\brg " + " ".join(f"{b:>4d}" for b in BEARINGS_DEG))
    for e in reversed(ELEVATIONS_DEG):
        cells = []
        for b in BEARINGS_DEG:
            if (b, e) not in keys:
                cells.append("    ")
                continue
            i = keys.index((b, e))
            cells.append(f"{t1[i]:4.0f}" if captured[i] else (f"  S{status[i]}" if status[i] else "   -"))
        print(f"  {e:>8d} " + " ".join(cells))


def figure(results: dict, keys, path: str, title: str) -> None:
    """Capture-time maps of the laws side by side on one colour scale (failed cells: reason)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    short = {1: "α", 2: "β", 3: "V", 4: "G", 5: "J", 8: "C", 9: "A"}
    bearings, elevations = list(BEARINGS_DEG), list(ELEVATIONS_DEG)
    fig, axes = plt.subplots(1, len(results), figsize=(5.2 * len(results), 4.4), sharey=True, squeeze=False)
    vmax = 90.0
    for ax, (law, res) in zip(axes[0], results.items(), strict=True):
        captured, t1 = captured_cells(res)
        grid_t = np.full((len(elevations), len(bearings)), np.nan)
        for i, (b, e) in enumerate(keys):
            r, c = elevations.index(e), bearings.index(b)
            if captured[i]:
                grid_t[r, c] = t1[i]
            else:
                code = int(res.status[i])
                ax.text(c, r, short.get(code, "-") if code else "-", ha="center", va="center", fontsize=8)
        im = ax.imshow(grid_t, origin="lower", cmap="viridis_r", vmin=0.0, vmax=vmax, aspect="auto")
        ax.set_xticks(range(len(bearings)), [str(b) for b in bearings], fontsize=7)
        ax.set_yticks(range(len(elevations)), [str(e) for e in elevations], fontsize=7)
        ax.set_xlabel("initial LOS bearing off the nose, deg")
        ax.set_title(f"{law}: {captured.sum()}/{len(keys)} captured")
    axes[0][0].set_ylabel("initial LOS elevation, deg")
    fig.colorbar(im, ax=axes[0].tolist(), label="LOS < 1 deg after, s")
    fig.suptitle(title, fontsize=9)
    fig.savefig(path, dpi=110)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("laws", help="comma-separated law names")
    ap.add_argument("--range-m", type=float, default=3000.0)
    ap.add_argument("--altitude-m", type=float, default=4000.0)
    ap.add_argument("--speed-mps", type=float, default=154.0)
    ap.add_argument("--duration-s", type=float, default=90.0)
    ap.add_argument("--turn-dps", type=float, default=0.0, help="target turn rate (0: straight)")
    ap.add_argument(
        "--range-keeper",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="a [range_keeper] value, e.g. max_delta_speed_mps=200 (repeatable)",
    )
    ap.add_argument("--figure", help="write the capture-time maps side by side to this image")
    args = ap.parse_args()
    keeper = {}
    for item in args.range_keeper:
        key, sep, value = item.partition("=")
        if not sep:
            ap.error(f"--range-keeper {item}: expected KEY=VALUE")
        keeper[key.strip()] = float(value)
    scenarios, keys = grid(args.range_m, args.altitude_m, args.speed_mps, args.duration_s, args.turn_dps, keeper)
    results = {}
    for law in args.laws.split(","):
        results[law] = batch.run(scenarios, controller=law)
        report(law, results[law], keys)
    if args.figure:
        target = f"turning {args.turn_dps:g} deg/s" if args.turn_dps else "straight"
        title = (
            f"target {target} at {args.range_m:g} m; "
            f"chaser {args.altitude_m:g} m, {args.speed_mps:g} m/s; {args.duration_s:g} s; "
            "failed: α/β out of tables, V too slow, G ground, C collision, A abeam, J singular, - not in time"
        )
        figure(results, keys, args.figure, title)


if __name__ == "__main__":
    main()
