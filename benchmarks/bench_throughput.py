"""Throughput sections of issue 12, each against one JSBSim process measured in the same run.

* ``kernel_rate``: :func:`smigc.studies.batch.run` on N = 10,000 dispersed ``paper-dispersed``
  members, histories off, 2 threads, for SMIGC and PPG/DI: engagement-seconds per wall
  second (goal >= 21,700) and as a multiple of one JSBSim process.
* ``end_to_end``: ``smigc montecarlo paper-dispersed --n N`` as a fresh process (compiled
  code cached, default workers), N = 2,000 (goal <= 12 s) and 10,000 (goal <= 60 s): wall
  time, engagement-s per s and the multiple of one JSBSim process.
* ``scaling``: the kernel rate over N = 100 ... 100,000 on 1 and 2 threads, written to the
  results JSON and drawn as ``benchmarks/scaling.png`` (log N); and the resident memory per
  engagement of a 100,000-engagement batch without histories (goal <= 1 kB), measured in a
  fresh process (``memory_probe.py``).
* ``jsbsim``: JSBSim's bare F-16 for 130 s at 100 Hz, simulated seconds per wall second,
  against one smigc paper run and the batch (skipped when ``jsbsim`` cannot be imported).

The host's speed drifts by tens of percent within minutes, and not alike for every program,
so each throughput figure is bracketed by two JSBSim measurements (:func:`jsbsim_bracket`)
and its ratio taken against their mean; ``run.py`` prints the drift over the run.

``--max-n N`` caps the flown batch sizes of these sections (a shared machine; the memory
probe, 2-s flights, keeps its N); ``--quick`` flies smaller batches. Members up to 10,000
are the run's shared list of sampled scenarios; larger batches sample their members on
demand (:class:`memory_probe.LazyMembers`), since a list of 100,000 validated scenarios
alone takes most of a gigabyte.
"""

from __future__ import annotations

import json
import math
import os
import statistics
import sys
import tempfile
import textwrap
import time
from pathlib import Path

import numba

from harness import (
    Context,
    CpuMeter,
    Row,
    best_of,
    dispersed_members,
    engagement_s,
    git,
    loadavg,
    register,
    run_child,
    smigc_cmd,
)
from memory_probe import LazyMembers
from smigc.scenario import load_scenario
from smigc.sim import simulate
from smigc.studies import batch as B

HERE = Path(__file__).resolve().parent

KERNEL_GOAL = 21_700.0
"""engagement-s per wall second: 10,000 x 130 s in 60 s."""
GOAL_N = 10_000
E2E_GOAL_S = {2_000: 12.0, 10_000: 60.0}
"""Wall-time goals of the whole `smigc montecarlo` command."""
SCALING_N = (100, 300, 1_000, 3_000, 10_000, 30_000, 100_000)
SCALING_N_QUICK = (100, 300, 1_000)
ONE_THREAD_MAX_N = 3_000
"""The 1-thread curve stops here in a full run: above it the per-core rate is flat, and 100,000
engagements on one core would take 20 min at the goal rate."""
LIST_MAX_N = 10_000
"""Up to this N the members are the run's shared list; above, a LazyMembers sequence."""
MEMORY_GOAL_B = 1024.0
MEMORY_DURATION_S = 2.0
LAWS = {"smigc": "SMIGC", "ppg-di": "PPG/DI"}
RATIO_GOAL = 25.0
"""Issue 12's yardstick: a rate of at least 25 times one JSBSim process (bare F-16, 100 Hz),
the JSBSim process measured right before and right after the figure (:func:`_vs_jsbsim`)."""


# --------------------------------------------------------------------------------------
# JSBSim: one process's rate, the reference of every ratio
# --------------------------------------------------------------------------------------

FT_PER_M = 1.0 / 0.3048
JSBSIM_S = 130.0
JSBSIM_DT = 0.01
BRACKET_ROUNDS = 5
"""JSBSim flights per measurement (best of): 130 s at 100 Hz, 0.13-0.25 s each."""


def _jsbsim_fdm(jsbsim):
    """JSBSim's F-16 at the paper chaser's initial condition, engine running, 100 Hz."""
    jsbsim.FGJSBBase().debug_lvl = 0  # no banner / console chatter on stdout
    fdm = jsbsim.FGFDMExec(None)
    fdm.set_debug_level(0)
    fdm.load_model("f16")
    fdm["ic/h-sl-ft"] = 524.0 * FT_PER_M
    fdm["ic/vt-fps"] = 154.0 * FT_PER_M
    fdm["ic/psi-true-deg"] = 0.0
    fdm["propulsion/set-running"] = -1
    fdm.set_dt(JSBSIM_DT)
    return fdm


def _jsbsim_flight(fdm) -> tuple[float, float, bool]:
    """One flight of 130 s from the trimmed initial condition: (wall s, CPU s, trimmed)."""
    fdm.run_ic()
    try:
        fdm["simulation/do_simple_trim"] = 1
        trimmed = True
    except Exception:  # trim failure: fly from the untrimmed IC
        trimmed = False
    c0, t0 = time.process_time(), time.perf_counter()
    for _ in range(round(JSBSIM_S / JSBSIM_DT)):
        fdm.run()
    return time.perf_counter() - t0, time.process_time() - c0, trimmed


def jsbsim_rates(ctx: Context) -> dict | None:
    """JSBSim's bare F-16 for 130 s at 100 Hz, measured once per run (cached in ``ctx``): the
    reference of one JSBSim process. None when the ``jsbsim`` package cannot be imported
    (``ctx.cache['jsbsim_error']`` says why)."""
    if "jsbsim" in ctx.cache:
        return ctx.cache["jsbsim"]
    try:
        import jsbsim
    except ImportError as exc:
        ctx.cache["jsbsim"] = None
        ctx.cache["jsbsim_error"] = str(exc)
        return None
    fdm = ctx.cache["jsbsim_fdm"] = _jsbsim_fdm(jsbsim)
    flights = [_jsbsim_flight(fdm) for _ in range(BRACKET_ROUNDS)]
    walls = [w for w, _, _ in flights]
    res = {
        "version": jsbsim.__version__,
        "walls": walls,
        "rate": {"100": JSBSIM_S / min(walls)},
        "median_rate": JSBSIM_S / statistics.median(walls),
        "cpu_rate": {"100": JSBSIM_S / min(c for _, c, _ in flights)},
        "trimmed": flights[-1][2],
        "end": (fdm["position/h-sl-ft"] / FT_PER_M, fdm["velocities/vt-fps"] / FT_PER_M),
    }
    ctx.cache["jsbsim"] = res
    return res


def jsbsim_bracket(ctx: Context, label: str) -> float | None:
    """JSBSim's rate (sim-s per wall s, best of BRACKET_ROUNDS flights) measured *now*, for a
    ratio against a figure measured right before or after it; kept in
    ``ctx.cache['jsbsim_brackets']`` as (label, seconds since the first, rate), the run's
    record of the drift. None without the ``jsbsim`` package."""
    if jsbsim_rates(ctx) is None:
        return None
    rate = JSBSIM_S / min(_jsbsim_flight(ctx.cache["jsbsim_fdm"])[0] for _ in range(BRACKET_ROUNDS))
    t0 = ctx.cache.setdefault("jsbsim_bracket_t0", time.perf_counter())
    ctx.cache.setdefault("jsbsim_brackets", []).append((label, time.perf_counter() - t0, rate))
    return rate


def jsbsim_cpu_reference(ctx: Context) -> float | None:
    """Sim-s per CPU second of one JSBSim process (F-16, 100 Hz): the load-robust reference."""
    j = jsbsim_rates(ctx)
    return None if j is None else j["cpu_rate"]["100"]


def jsbsim_reference(ctx: Context) -> tuple[float | None, str]:
    """(sim-s per wall s of one JSBSim process, F-16 at 100 Hz; a description) for ratios,
    or (None, why) without jsbsim."""
    j = jsbsim_rates(ctx)
    if j is None:
        return None, f"jsbsim unavailable ({ctx.cache.get('jsbsim_error')})"
    rate = j["rate"]["100"]
    return rate, f"one JSBSim {j['version']} process (bare F-16, 100 Hz, this run): {rate:,.0f} sim-s/s"


# --------------------------------------------------------------------------------------
# kernel points: batch.run, timed, shared by the sections
# --------------------------------------------------------------------------------------


def max_threads() -> int:
    return max(1, min(2, numba.config.NUMBA_NUM_THREADS))


def _timed_batch(scen, law: str) -> dict:
    """``batch.run`` of ``scen`` with ``law``, histories off: wall, CPU (all threads), early stops."""
    with CpuMeter() as meter:
        res = B.run(scen, controller=law, histories=False)
    return {
        "wall_s": meter.wall,
        "cpu_s": meter.cpu,
        "stopped": int(sum(1 for s in res.status if int(s) != 0)),
        "not_flown": len(res.errors),
        "cpu_note": meter.describe(B.threads()),
    }


def kernel_point(ctx: Context, n: int, threads: int, law: str = "smigc", repeats: int = 1) -> dict:
    """``batch.run`` of ``n`` dispersed members with law ``law`` on ``threads`` numba threads,
    histories off, between two JSBSim brackets: best of ``repeats``; cached per run (sections
    share the points)."""
    points = ctx.cache.setdefault("kernel_points", {})
    key = (law, n, threads)
    if key in points and points[key]["repeats"] >= repeats:
        return points[key]
    scen, kind = (
        (dispersed_members(ctx, n), "list") if n <= LIST_MAX_N else (LazyMembers(n, ctx.seed), "sampled on demand")
    )
    eng_s = n * engagement_s(scen[0])
    saved = numba.get_num_threads()
    numba.set_num_threads(threads)
    try:
        B.run([scen[0]], controller=law)  # loads the cached compiled code
        before = jsbsim_bracket(ctx, f"before {law} N={n} {threads}t")
        runs = [_timed_batch(scen, law) for _ in range(repeats)]
        after = jsbsim_bracket(ctx, f"after {law} N={n} {threads}t")
    finally:
        numba.set_num_threads(saved)
    best = min(runs, key=lambda r: r["wall_s"])
    point = {
        **best,
        "law": law,
        "n": n,
        "threads": threads,
        "members": kind,
        "eng_s": eng_s,
        "rate": eng_s / best["wall_s"],
        "cpu_rate": eng_s / best["cpu_s"],
        "median_rate": eng_s / statistics.median(r["wall_s"] for r in runs),
        "repeats": repeats,
        "jsbsim_bracket": [before, after],
    }
    points[key] = point
    return point


def _sim_rate(v: float | None) -> str:
    return "n/a" if v is None else f"{v:,.0f}"


def _bracket_mean(bracket) -> float | None:
    vals = [v for v in (bracket or ()) if v is not None]
    return sum(vals) / len(vals) if vals else None


def _vs_jsbsim(ctx: Context, rate: float, bracket=None) -> dict:
    """The ratio fields of a row: ``rate`` as a multiple of one JSBSim process (none without
    jsbsim): of the mean of the two JSBSim measurements bracketing the figure when given
    (the host's speed at that time), else of the run's first JSBSim measurement."""
    mid = _bracket_mean(bracket)
    if mid is not None:
        before, after = (_sim_rate(v) for v in bracket)
        return {
            "ratio": rate / mid,
            "ratio_desc": f"x one JSBSim process measured just before and after ({before} and {after} sim-s/s)",
        }
    ref, _ = jsbsim_reference(ctx)
    if ref is None:
        return {}
    return {"ratio": rate / ref, "ratio_desc": "x one JSBSim process (this run)"}


def _ratio_row(ctx: Context, sec: str, label: str, rate: float, bracket) -> Row | None:
    """The goal row of issue 12's yardstick: ``rate`` / the bracketing JSBSim rate >= 25."""
    mid = _bracket_mean(bracket)
    if mid is None:
        return None
    ref, _ = jsbsim_reference(ctx)
    start = f"; against the run's first JSBSim measurement ({ref:,.0f} sim-s/s) {rate / ref:.1f}x" if ref else ""
    return Row(
        sec,
        f"  {label} / one JSBSim process measured around it",
        rate / mid,
        "x",
        target_min=RATIO_GOAL,
        note=f"JSBSim bare F-16 at 100 Hz, best of {BRACKET_ROUNDS} flights of 130 s just before "
        f"({_sim_rate(bracket[0])} sim-s/s) and just after ({_sim_rate(bracket[1])}); their mean {mid:,.0f}{start}",
    )


def _point_note(p: dict, ref_cpu: float | None = None) -> str:
    vs = f" = {p['cpu_rate'] / ref_cpu:.1f}x one JSBSim process per CPU-s" if ref_cpu else ""
    return (
        f"per CPU-s (all threads, load-robust) {p['cpu_rate']:,.0f} eng-s{vs}; "
        f"wall {p['wall_s']:.3g} s for {p['n']:,} x {p['eng_s'] / p['n']:.0f} s (packing included); "
        f"{p['stopped']} stopped early; {p['cpu_note']}"
    )


# --------------------------------------------------------------------------------------
# kernel_rate
# --------------------------------------------------------------------------------------


@register("kernel_rate", "batch.run, N = 10,000, 2 threads, SMIGC and PPG/DI: eng-s/s (goal >= 21,700) vs JSBSim")
def kernel_rate(ctx: Context) -> list[Row]:
    sec = "kernel_rate"
    n = ctx.cap(ctx.pick(GOAL_N, 1_000))
    threads = max_threads()
    ref, ref_desc = jsbsim_reference(ctx)
    rows = []
    for law, label in LAWS.items():
        p = kernel_point(ctx, n, threads, law)
        size = f"N = {n:,}" + (" (reduced from 10,000 by --quick/--max-n)" if n != GOAL_N else "")
        rows.append(
            Row(
                sec,
                f"kernel: batch.run, {size} dispersed {label} engagements, {threads} threads, no histories",
                p["rate"],
                "eng-s/s",
                repeats=p["repeats"],
                target_min=KERNEL_GOAL,
                note=f"{_point_note(p, jsbsim_cpu_reference(ctx))}; goal 21,700 = 10,000 x 130 s in 60 s; "
                f"the run's first JSBSim measurement: {ref_desc}",
                extra={k: v for k, v in p.items() if k != "cpu_note"},
                **_vs_jsbsim(ctx, p["rate"], p.get("jsbsim_bracket")),
            )
        )
        goal_row = _ratio_row(ctx, sec, f"{label} kernel rate", p["rate"], p.get("jsbsim_bracket"))
        if goal_row is not None:
            rows.append(goal_row)
    sm, pd = (ctx.cache["kernel_points"][(law, n, threads)] for law in LAWS)
    rows.append(
        Row(
            sec,
            "  PPG/DI / SMIGC kernel rate",
            pd["rate"] / sm["rate"],
            "x",
            note="same members, same run; the laws' cost per step differs, and so do their early stops",
        )
    )
    return rows


# --------------------------------------------------------------------------------------
# end_to_end
# --------------------------------------------------------------------------------------


@register(
    "end_to_end", "`smigc montecarlo paper-dispersed --n N` fresh process: wall (<= 12 s at 2,000, <= 60 s at 10,000)"
)
def end_to_end(ctx: Context) -> list[Row]:
    sec = "end_to_end"
    sizes = ctx.cap(list(ctx.pick((2_000, 10_000), (200,))))
    if not sizes:
        return [Row(sec, f"skipped: --max-n {ctx.max_n} is below the smallest N", math.nan, "-")]
    ref, ref_desc = jsbsim_reference(ctx)
    rows = []
    with tempfile.TemporaryDirectory(prefix="smigc-bench-e2e-") as tmp:
        warm, how = smigc_cmd("montecarlo", "paper-dispersed", "--n", "20", "--out", str(Path(tmp) / "warm"))
        run_child(warm)  # compiled code cached, files in the page cache
        for n in sizes:
            out = Path(tmp) / f"n{n}"
            cmd, _ = smigc_cmd("montecarlo", "paper-dispersed", "--n", str(n), "--out", str(out))
            before = jsbsim_bracket(ctx, f"before e2e N={n}")
            load = os.getloadavg()[0]
            wall, cpu, _ = run_child(cmd)
            bracket = [before, jsbsim_bracket(ctx, f"after e2e N={n}")]
            summary = json.loads((out / "summary.json").read_text())
            eng_s = n * 130.0
            fly = summary.get("wall_time_s") or math.nan
            goal = E2E_GOAL_S.get(n)
            rate = eng_s / wall
            files = sorted(p.name for p in out.iterdir())
            rows.append(
                Row(
                    sec,
                    f"`smigc montecarlo paper-dispersed --n {n:,}`, fresh process, default workers",
                    wall,
                    "s",
                    repeats=1,
                    target=goal,
                    ratio=wall / goal if goal else None,
                    ratio_desc="/ goal" if goal else "",
                    note=f"{how}; after one warm-up --n 20 run; execute (cluster + chunks) {fly:.1f} s, the rest "
                    f"(interpreter, imports, aggregation, figures) {wall - fly:.1f} s; CPU of the command and its "
                    f"workers {cpu:.1f} s = {cpu / wall:.2f} cores; load avg at start {load:.2f}; wrote "
                    f"{', '.join(files)}",
                )
            )
            rows.append(
                Row(
                    sec,
                    f"  as a rate: N = {n:,} x 130 s / wall",
                    rate,
                    "eng-s/s",
                    note=f"the run's first JSBSim measurement: {ref_desc}",
                    **_vs_jsbsim(ctx, rate, bracket),
                )
            )
            goal_row = _ratio_row(ctx, sec, f"--n {n:,} end to end", rate, bracket)
            if goal_row is not None:
                rows.append(goal_row)
    return rows


# --------------------------------------------------------------------------------------
# scaling
# --------------------------------------------------------------------------------------


def _memory_probe(ctx: Context, n: int, threads: int) -> dict:
    """``memory_probe.py`` in a fresh process: its JSON answer."""
    args = (str(n), "--seed", str(ctx.seed), "--duration-s", str(MEMORY_DURATION_S), "--threads", str(threads))
    _, _, out = run_child([sys.executable, str(HERE / "memory_probe.py"), *args])
    return json.loads(out.stdout.strip().splitlines()[-1])


def _plot(curve: dict, path: Path, title: str) -> None:
    """The scaling curve: wall rates (solid) and CPU-time estimates (dashed) over log N; the
    right axis in units of one JSBSim process per CPU second (the load-robust reference)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ref = curve.get("jsbsim_cpu_rate")
    fig, ax = plt.subplots(figsize=(7.5, 5.5), dpi=120)
    for i, (th, pts) in enumerate(sorted(curve["threads"].items(), key=lambda kv: int(kv[0]))):
        th = int(th)
        ns = [p["n"] for p in pts]
        colour = f"C{i}"
        plural = "s" if th > 1 else ""
        ax.plot(ns, [p["rate"] for p in pts], marker="o", color=colour, label=f"{th} thread{plural}, wall")
        ax.plot(
            ns,
            [p["eng_s"] / p["cpu_s"] * th for p in pts],
            marker=".",
            ls="--",
            color=colour,
            alpha=0.6,
            label=f"{th} thread{plural}, per CPU-s x {th} (idle-machine estimate)",
        )
    ax.axhline(KERNEL_GOAL, color="tab:red", ls="--", lw=1, label="goal 21,700 (10,000 x 130 s in 60 s)")
    if ref:
        ax.axhline(ref, color="0.4", ls=":", lw=1, label=f"one JSBSim process, per CPU-s ({ref:,.0f})")
    ax.set_xscale("log")
    ax.set_ylim(bottom=0)
    ax.set_xlabel("engagements per batch, N")
    ax.set_ylabel("engagement-s per wall s")
    ax.set_title("\n".join(textwrap.wrap(title, 110)), fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    if ref:
        sec = ax.secondary_yaxis("right", functions=(lambda y: y / ref, lambda x: x * ref))
        sec.set_ylabel("x one JSBSim process (per CPU-s)")
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2, frameon=False)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def replot(results_json: Path, png: Path) -> None:
    """Draw the scaling curve of a results.json (a run with the ``scaling`` section) again."""
    data = json.loads(Path(results_json).read_text())
    rows = data["sections"]["scaling"]["rows"]
    curve = next(r["extra"]["curve"] for r in rows if "curve" in r.get("extra", {}))
    _plot(curve, png, curve.get("title", "smigc batch.run scaling"))


@register("scaling", "kernel rate over N = 100 ... 100,000 on 1 and 2 threads (scaling.png); memory per engagement")
def scaling(ctx: Context) -> list[Row]:
    sec = "scaling"
    sizes = ctx.cap(list(ctx.pick(SCALING_N, SCALING_N_QUICK)))
    top = max_threads()
    thread_counts = sorted({1, top})
    one_max = ctx.pick(ONE_THREAD_MAX_N, max(SCALING_N_QUICK))
    ref, ref_desc = jsbsim_reference(ctx)
    rows = []
    curve = {"n": sizes, "law": "smigc", "unit": "eng-s/s", "threads": {th: [] for th in thread_counts}}
    for n in sizes:
        for th in thread_counts:  # 1 thread first: the 2-thread row states the speed-up
            if th == 1 and top > 1 and n > one_max:
                continue
            p = kernel_point(ctx, n, th, "smigc", repeats=ctx.pick(3, 2) if n <= 300 else 1)
            curve["threads"][th].append(dict(p))
            one = [q for q in curve["threads"][1] if q["n"] == n] if th > 1 else []
            speedup = f"speed-up over 1 thread {p['rate'] / one[0]['rate']:.2f}x; " if one else ""
            rows.append(
                Row(
                    sec,
                    f"N = {n:,}, {th} thread{'s' if th > 1 else ''}",
                    p["rate"],
                    "eng-s/s",
                    median=p["median_rate"] if p["repeats"] > 1 else None,
                    repeats=p["repeats"],
                    note=f"{speedup}{_point_note(p)}; members: {p['members']}",
                    **_vs_jsbsim(ctx, p["rate"], p.get("jsbsim_bracket")),
                )
            )

    # Memory: a fresh process, members sampled on demand, N and N/10 for the slope. The
    # engagements fly 2 s, so this costs the packing of N members (~1.5 ms each), and --max-n
    # (which caps the flown batches) does not apply.
    n_mem = ctx.pick(100_000, 10_000)
    small = max(n_mem // 10, 100)
    probes = {m: _memory_probe(ctx, m, top) for m in sorted({small, n_mem})}
    big = probes[n_mem]
    per_eng = big["peak_rss_growth_b"] / n_mem
    slope = (
        (big["peak_rss_growth_b"] - probes[small]["peak_rss_growth_b"]) / (n_mem - small) if small < n_mem else math.nan
    )
    curve["memory"] = probes
    rows.append(
        Row(
            sec,
            f"memory: peak RSS growth / N, batch.run of N = {n_mem:,} without histories",
            per_eng,
            "B/eng",
            target=MEMORY_GOAL_B,
            note=f"fresh process (memory_probe.py), {top} threads, sub-batches of {big['sub_batch']}; peak growth "
            f"{big['peak_rss_growth_b'] / 1e6:.1f} MB (VmRSS sampled every 5 ms) over "
            f"{big['rss_before_b'] / 1e6:.0f} MB after imports; "
            f"members sampled on demand, each flown {MEMORY_DURATION_S:g} s (without histories the memory does "
            f"not depend on the duration: metrics accumulate online); wall {big['wall_s']:.1f} s",
            extra=big,
        )
    )
    if small < n_mem:
        rows.append(
            Row(
                sec,
                f"  per extra engagement: growth(N = {n_mem:,}) - growth(N = {small:,}), / difference",
                slope,
                "B/eng",
                target=MEMORY_GOAL_B,
                note="the cost that scales with N (status, message, metrics of each member); the rest is a fixed "
                f"{(probes[small]['peak_rss_growth_b'] - slope * small) / 1e6:.1f} MB (one sub-batch's packed "
                "members and arrays, the sampler's cache of one sub-batch of scenarios)",
            )
        )
    name = "scaling.png" if not ctx.quick else "scaling-quick.png"
    path = HERE / name
    curve["jsbsim_rate"] = ref
    curve["jsbsim_cpu_rate"] = jsbsim_cpu_reference(ctx)
    curve["title"] = (
        f"smigc batch.run, paper-dispersed SMIGC, no histories{' (--quick)' if ctx.quick else ''}"
        f"{f', N <= {ctx.max_n:,} (--max-n)' if ctx.max_n else ''}; git {git('rev-parse', '--short', 'HEAD')}; "
        f"load avg after {loadavg()} on {os.cpu_count()} cores"
    )
    _plot(curve, path, curve["title"])
    rows.append(
        Row(
            sec,
            f"scaling curve drawn: benchmarks/{name}",
            float(len(sizes)),
            "points",
            note=f"log N axis; the curve is in results.json (this row's extra); JSBSim: {ref_desc}",
            extra={"curve": curve, "png": str(path)},
        )
    )
    return rows


# --------------------------------------------------------------------------------------
# jsbsim
# --------------------------------------------------------------------------------------


@register("jsbsim", "JSBSim bare F-16, 130 s at 100 Hz: sim-s per wall s vs one smigc run and the batch")
def jsbsim_section(ctx: Context) -> list[Row]:
    sec = "jsbsim"
    j = jsbsim_rates(ctx)
    if j is None:
        why = ctx.cache["jsbsim_error"]
        return [Row(sec, "skipped: jsbsim cannot be imported", math.nan, "-", note=f"{why}; `pip install jsbsim`")]
    rate = j["rate"]["100"]
    paper_rate = ctx.cache.get("paper_sim_rate")
    if paper_rate is None:  # paper_run did not run: measure a paper run quickly
        s = load_scenario("paper")
        paper_rate = engagement_s(s) / best_of(lambda: simulate(s), 5).best
    threads = max_threads()
    points = [p for (law, _, th), p in ctx.cache.get("kernel_points", {}).items() if law == "smigc" and th == threads]
    batch = max(points, key=lambda p: p["n"]) if points else kernel_point(ctx, ctx.pick(1_000, 100), threads)
    alt, vt = j["end"]
    return [
        Row(
            sec,
            f"JSBSim {j['version']} f16, 130 s at 100 Hz, no controller",
            rate,
            "sim-s/s",
            median=j["median_rate"],
            repeats=len(j["walls"]),
            ratio=paper_rate / rate,
            ratio_desc="one smigc paper run (SMIGC, simulate with its history) / JSBSim",
            note=f"{min(j['walls']) / (JSBSIM_S / JSBSIM_DT) * 1e6:.1f} us/step; {j['cpu_rate']['100']:,.0f} sim-s "
            f"per CPU-s; {'trimmed' if j['trimmed'] else 'untrimmed'} level at 524 m, 154 m/s; after 130 s: "
            f"{alt:.0f} m, {vt:.0f} m/s; its FCS on, autopilot off; smigc paper run {paper_rate:,.0f} sim-s/s",
        ),
        Row(
            sec,
            f"  smigc batch, N = {batch['n']:,} SMIGC, {threads} threads, / JSBSim",
            batch["rate"] / rate,
            "x",
            ratio=batch["rate"] / threads / rate,
            ratio_desc="per thread / JSBSim",
            note=f"smigc batch {batch['rate']:,.0f} eng-s/s (the kernel point of this run); a smigc step: RK4 "
            "(4 derivatives) + guidance & control + metrics; a JSBSim step: 1 FCS + FDM pass",
        ),
    ]


if __name__ == "__main__":  # python benchmarks/bench_throughput.py --replot RESULTS.json [PNG]
    if len(sys.argv) >= 3 and sys.argv[1] == "--replot":
        replot(Path(sys.argv[2]), Path(sys.argv[3]) if len(sys.argv) > 3 else HERE / "scaling.png")
    else:
        sys.exit("usage: python benchmarks/bench_throughput.py --replot RESULTS.json [PNG]")
