"""Benchmark sections for the engagement simulator (``smigc.sim``, ``smigc.studies.batch``).

* ``paper_run``: one paper engagement through :func:`smigc.simulate` per law (target
  <= 25 ms), with and without the history, and the whole ``smigc run paper`` command as a
  fresh process (target <= 6 s) with a per-phase breakdown.
* ``batch_throughput``: engagement-seconds per wall second of :func:`smigc.studies.batch.run` on
  1, 100 and 10,000 dispersed paper-like SMIGC engagements (goal >= 21,700 on 2 cores),
  and how the wall time splits into the serial Python packing and the compiled run.
* ``step_cost``: one engine step apportioned with small single-threaded compiled loops:
  RK4's plant evaluations, the rest of RK4, the observation (with its own plant
  evaluation), the law (through the function pointer) + range keeper, and the rest.
* ``jsbsim``: JSBSim's bare F-16 for the same 130 s at 100 Hz, simulated seconds per wall
  second against ours (skipped when the ``jsbsim`` package cannot be imported).
"""

from __future__ import annotations

import importlib
import inspect
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

import numba
import numpy as np
from numba import njit, types

from harness import Context, Row, Timing, best_of_interleaved, register, timing_row
from smigc import engine as E
from smigc.f16 import kernels
from smigc.f16.tables import packed_tables
from smigc.f16.trim import trim_level
from smigc.laws.interface import LAW_FUNCTION, TABLES_TYPE
from smigc.laws.observation import OBS, OBS_SIZE
from smigc.laws.range_keeper import range_keeper_throttle
from smigc.scenario import Scenario, load_scenario
from smigc.sim import pack, simulate
from smigc.studies import batch as B
from smigc.studies.dispersions import sample_member
from smigc.studies.montecarlo import load_campaign_spec

PAPER_TARGET_MS = 25.0
CLI_TARGET_S = 6.0
BATCH_GOAL = 21_700.0
"""engagement-s per wall second: 10,000 x 130 s in 60 s."""
BATCH_GOAL_N = 10_000
BATCH_GOAL_WALL_S = 60.0


class CpuMeter:
    """Context manager: wall time, this process's CPU time (all threads) and, on Linux, the
    CPU that the rest of the machine used meanwhile (``others_cores``, from /proc/stat) and
    hypervisor steal (``steal_cores``): the load a shared machine put on a measurement."""

    def __enter__(self):
        self._stat0 = _proc_stat()
        self._cpu0 = time.process_time()
        self._t0 = time.perf_counter()
        return self

    def __exit__(self, *exc):
        self.wall = time.perf_counter() - self._t0
        self.cpu = time.process_time() - self._cpu0
        stat1 = _proc_stat()
        self.others_cores = self.steal_cores = math.nan
        if self._stat0 is not None and stat1 is not None and self.wall > 0:
            hz = os.sysconf("SC_CLK_TCK")
            busy = (stat1[0] - self._stat0[0]) / hz
            steal = (stat1[1] - self._stat0[1]) / hz
            self.others_cores = max(0.0, busy - steal - self.cpu) / self.wall
            self.steal_cores = steal / self.wall
        return False

    def describe(self, threads: int) -> str:
        s = f"this process used {self.cpu / (self.wall * threads):.0%} of {threads} cores"
        if not math.isnan(self.others_cores):
            s += f", other processes {self.others_cores:.2f} cores, steal {self.steal_cores:.2f}"
        return s


def _proc_stat() -> tuple[int, int] | None:
    """(busy jiffies incl. steal, steal jiffies) of the whole machine, or None off Linux."""
    try:
        with open("/proc/stat") as f:
            v = [int(x) for x in f.readline().split()[1:9]]
    except (OSError, ValueError):
        return None
    user, nice, system, idle, iowait, irq, softirq, steal = v
    return user + nice + system + irq + softirq + steal, steal


def _engagement_s(scenario: Scenario) -> float:
    return scenario.simulation.n_steps * scenario.simulation.step_s


# --------------------------------------------------------------------------------------
# shared inputs
# --------------------------------------------------------------------------------------


def dispersed_members(ctx: Context, n: int) -> list[Scenario]:
    """The first ``n`` valid members of a paper-dispersed campaign with seed ``ctx.seed``.

    Sampled once per run and extended on demand; the sampling cost is kept in the cache.
    """
    st = ctx.shared("dispersed", lambda: {"spec": load_campaign_spec("paper-dispersed"), "scen": [], "next": 0})
    base, disp = st["spec"]
    t0 = time.perf_counter()
    grew = False
    while len(st["scen"]) < n:
        _, s = sample_member(base, disp, ctx.seed, st["next"])
        st["next"] += 1
        grew = True
        if isinstance(s, Scenario):
            st["scen"].append(s)
    if grew:
        st["sample_s"] = st.get("sample_s", 0.0) + time.perf_counter() - t0
        st["sampled"] = st["next"]
    return st["scen"][:n]


def _sample_ms(ctx: Context) -> float:
    st = ctx.cache["dispersed"]
    return st["sample_s"] / st["sampled"] * 1e3


# --------------------------------------------------------------------------------------
# paper_run
# --------------------------------------------------------------------------------------

# Mirrors `smigc run` (cli._cmd_run + _write_run) phase by phase in a fresh process.
_BREAKDOWN = r"""
import json, sys, time
t = [time.perf_counter()]
import numpy
t.append(time.perf_counter())
import numba
t.append(time.perf_counter())
import smigc.sim
t.append(time.perf_counter())
import smigc.cli
from smigc.scenario import load_scenario
scenario = load_scenario("paper")
t.append(time.perf_counter())
result = smigc.sim.simulate(scenario)
t.append(time.perf_counter())
from pathlib import Path
out = Path(sys.argv[1])
out.mkdir(parents=True, exist_ok=True)
result.write_csv(out / "history.csv")
result.write_summary(out / "summary.json")
t.append(time.perf_counter())
from smigc.outputs.plots import write_figures
t.append(time.perf_counter())
write_figures([("", result)], out)
t.append(time.perf_counter())
names = ["numpy", "numba", "smigc_sim", "cli_scenario", "simulate", "files", "matplotlib", "figures"]
d = {n: t[i + 1] - t[i] for i, n in enumerate(names)}
d["compiled_loop"] = result.wall_time_s
print(json.dumps(d))
"""

_PHASES = (
    ("numpy", "import numpy"),
    ("numba", "import numba (after numpy)"),
    ("smigc_sim", "import smigc.sim (the rest: scipy, pydantic, smigc)"),
    ("cli_scenario", "import smigc.cli + load_scenario('paper')"),
    ("simulate", "first simulate() (loads the cached compiled code, trims, flies)"),
    ("files", "history.csv + summary.json"),
    ("matplotlib", "import smigc.outputs.plots (matplotlib)"),
    ("figures", "Figures 2-5 as PNG"),
)


def _cli_command(out: str) -> tuple[list[str], str]:
    script = Path(sys.executable).with_name("smigc")
    if script.is_file():
        return [str(script), "run", "paper", "--out", out], "console script next to the interpreter"
    return [sys.executable, "-m", "smigc", "run", "paper", "--out", out], "python -m smigc"


def _stale_pyc() -> tuple[int, int]:
    """(modules of smigc without an up-to-date .pyc, modules): those compile at every start."""
    import importlib.util

    import smigc

    root = Path(smigc.__file__).parent
    stale = total = 0
    for src in root.rglob("*.py"):
        total += 1
        st = src.stat()
        try:
            head = Path(importlib.util.cache_from_source(str(src))).read_bytes()[:16]
        except OSError:
            stale += 1
            continue
        flags = int.from_bytes(head[4:8], "little")
        mtime, size = int.from_bytes(head[8:12], "little"), int.from_bytes(head[12:16], "little")
        if flags != 0 or mtime != int(st.st_mtime) & 0xFFFFFFFF or size != st.st_size & 0xFFFFFFFF:
            stale += 1
    return stale, total


def _wall(cmd: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    return time.perf_counter() - t0


@register("paper_run", "simulate(paper) per law (target <= 25 ms); `smigc run paper` end to end (target <= 6 s)")
def paper_run(ctx: Context) -> list[Row]:
    sec = "paper_run"
    sm = load_scenario("paper").with_controller("smigc")
    pd = sm.with_controller("ppg-di")
    sim_s = _engagement_s(sm)
    compiled: dict[str, list[float]] = {}

    def run(scenario, history, key):
        def fn():
            r = simulate(scenario, record_history=history)
            compiled.setdefault(key, []).append(r.wall_time_s)

        return fn

    t = best_of_interleaved(
        {
            "smigc": run(sm, True, "smigc"),
            "ppgdi": run(pd, True, "ppgdi"),
            "smigc_nh": run(sm, False, "smigc_nh"),
            "ppgdi_nh": run(pd, False, "ppgdi_nh"),
            "pack": lambda: pack(sm),
        },
        ctx.pick(20, 5),
        number={"smigc": 1, "ppgdi": 1, "smigc_nh": 1, "ppgdi_nh": 1, "pack": 5},
        warmup=2,
    )
    ms = 1e3
    ctx.cache["paper_sim_rate"] = sim_s / t["smigc"].best
    rows = []
    for key, law in (("smigc", "SMIGC"), ("ppgdi", "PPG/DI")):
        tt, c = t[key].best, min(compiled[key])
        rows.append(
            timing_row(
                sec,
                f"simulate(load_scenario('paper')), {law}, with history",
                t[key],
                ms,
                "ms/run",
                target=PAPER_TARGET_MS,
                ratio=tt * ms / PAPER_TARGET_MS,
                ratio_desc="/ target",
                note=f"compiled loop {c * ms:.1f} ms (best Result.wall_time_s); trim + pack "
                f"{t['pack'].best * ms:.2f} ms; {sim_s / tt:,.0f} sim-s per wall s",
            )
        )
    for key, law in (("smigc_nh", "SMIGC"), ("ppgdi_nh", "PPG/DI")):
        full = key.removesuffix("_nh")
        rows.append(
            timing_row(
                sec,
                f"simulate(paper, record_history=False), {law}",
                t[key],
                ms,
                "ms/run",
                target=PAPER_TARGET_MS,
                ratio=t[key].best / t[full].best,
                ratio_desc="/ with history",
                note=f"compiled loop {min(compiled[key]) * ms:.1f} ms",
            )
        )
    rows.append(
        timing_row(
            sec,
            "of which sim.pack (trim + pack), SMIGC",
            t["pack"],
            ms,
            "ms/call",
            ratio=t["pack"].best / t["smigc"].best,
            ratio_desc="share of SMIGC run",
        )
    )

    # The whole command in fresh processes: interleaved with the phase breakdown and a bare
    # interpreter start, best of the rounds; one untimed warm-up round first.
    rounds = ctx.pick(3, 1)
    with tempfile.TemporaryDirectory(prefix="smigc-bench-run-") as tmp:
        cli, how = _cli_command(str(Path(tmp) / "cli"))
        bd_cmd = [sys.executable, "-c", _BREAKDOWN, str(Path(tmp) / "bd")]
        bare = [sys.executable, "-c", "pass"]
        _wall(cli)
        cli_t, bare_t, phases = [], [], []
        for _ in range(rounds):
            cli_t.append(_wall(cli))
            bare_t.append(_wall(bare))
            out = subprocess.run(bd_cmd, check=True, capture_output=True, text=True)
            phases.append(json.loads(out.stdout.strip().splitlines()[-1]))
        written = sorted(p.name for p in (Path(tmp) / "cli").iterdir())
    best_cli = min(cli_t)
    stale, total = _stale_pyc()
    pyc = f"{stale} of {total} smigc modules have no up-to-date .pyc (compiled from source at each start)" + (
        ", PYTHONDONTWRITEBYTECODE is set so they stay so; " if os.environ.get("PYTHONDONTWRITEBYTECODE") else "; "
    )
    rows.append(
        Row(
            sec,
            "`smigc run paper --out TMP` as a fresh process",
            best_cli,
            "s",
            median=float(np.median(cli_t)),
            repeats=rounds,
            target=CLI_TARGET_S,
            ratio=best_cli / CLI_TARGET_S,
            ratio_desc="/ target",
            note=f"{how}; after 1 warm-up run (cached compile); wrote {len(written)} files: {', '.join(written)}",
        )
    )
    rows.append(
        Row(
            sec,
            "  breakdown: bare interpreter start (python -c pass)",
            min(bare_t),
            "s",
            median=float(np.median(bare_t)),
            repeats=rounds,
            ratio=min(bare_t) / best_cli,
            ratio_desc="share of command",
        )
    )
    for key, label in _PHASES:
        vals = [p[key] for p in phases]
        rows.append(
            Row(
                sec,
                f"  breakdown: {label}",
                min(vals),
                "s",
                median=float(np.median(vals)),
                repeats=rounds,
                ratio=min(vals) / best_cli,
                ratio_desc="share of command",
                note=(pyc if key == "smigc_sim" else "")
                + (
                    f"compiled loop alone {min(p['compiled_loop'] for p in phases) * 1e3:.0f} ms"
                    if key == "simulate"
                    else ""
                ),
            )
        )
    return rows


# --------------------------------------------------------------------------------------
# batch_throughput
# --------------------------------------------------------------------------------------


class _Probe:
    """Time spent in sim.pack and in the compiled flight (batch.fly_arrays) inside smigc.studies.batch.run."""

    def __init__(self):
        self.pack_s = 0.0
        self.run_s = 0.0
        self.flown_s = 0.0
        self.steps = 0
        self.engagements = 0
        self.stopped = 0
        self.critical_steps = 0
        self.meter: CpuMeter | None = None


def _critical_steps(steps: np.ndarray, threads: int) -> int:
    """Steps of the busiest thread when ``batch.fly_arrays`` hands out its chunks.

    ``fly_arrays`` maps the engagements onto a pool of ``threads`` threads in chunks of
    ``max(1, m // (8 threads))`` consecutive engagements; each chunk goes to the first thread
    that is free (greedy list scheduling, cost = steps).
    """
    m = len(steps)
    threads = max(1, min(threads, m))
    if threads == 1:
        return int(steps.sum())
    size = max(1, m // (8 * threads))
    loads = [0] * threads
    for lo in range(0, m, size):
        i = loads.index(min(loads))
        loads[i] += int(steps[lo : lo + size].sum())
    return max(loads)


@contextmanager
def _probed(probe: _Probe):
    """Wrap batch.pack and batch.fly_arrays (looked up at call time by smigc.studies.batch) with timers."""
    orig_pack, orig_fly = B.pack, B.fly_arrays

    def timed_pack(*args, **kw):
        t0 = time.perf_counter()
        try:
            return orig_pack(*args, **kw)
        finally:
            probe.pack_s += time.perf_counter() - t0

    def timed_fly(*args):  # (step_fn, S, C, P, T, LP, LS, [AP, AS,] M, rows, hist)
        P, M = args[3], args[-3]
        t0 = time.perf_counter()
        orig_fly(*args)
        probe.run_s += time.perf_counter() - t0
        done = M[:, E.M_STATUS] == E.STATUS_COMPLETED
        steps = M[:, E.M_ROWS] - done  # the last row of a completed run only records
        probe.steps += int(steps.sum())
        probe.flown_s += float((steps * P[:, E.P_DT]).sum())
        probe.engagements += len(M)
        probe.stopped += int((~done).sum())
        probe.critical_steps += _critical_steps(steps, B.threads())

    B.pack, B.fly_arrays = timed_pack, timed_fly
    try:
        yield probe
    finally:
        B.pack, B.fly_arrays = orig_pack, orig_fly


def _timed_batch(scenarios) -> tuple[float, _Probe]:
    probe = _Probe()
    with _probed(probe), CpuMeter() as meter:
        t0 = time.perf_counter()
        B.run(scenarios)
        wall = time.perf_counter() - t0
    probe.meter = meter
    return wall, probe


@register("batch_throughput", "batch.run engagement-s per wall s at N = 1, 100, 10,000 (goal >= 21,700 on 2 cores)")
def batch_throughput(ctx: Context) -> list[Row]:
    sec = "batch_throughput"
    n_big = ctx.pick(BATCH_GOAL_N, 1_000)
    scen = dispersed_members(ctx, n_big)
    eng_s = _engagement_s(scen[0])
    threads = numba.get_num_threads()
    B.run(scen[:2])  # loads the cached compiled code

    # N = 1 and N = 100 interleaved, best of the rounds; the big batch once.
    samples: dict[int, list[tuple[float, _Probe]]] = {1: [], 100: []}
    for _ in range(ctx.pick(5, 3)):
        for _ in range(3):
            samples[1].append(_timed_batch(scen[:1]))
        samples[100].append(_timed_batch(scen[:100]))
    samples[n_big] = [_timed_batch(scen)]

    rows = []
    results = {}
    for n, runs in samples.items():
        walls = [w for w, _ in runs]
        wall, probe = min(runs, key=lambda r: r[0])
        rate = n * eng_s / wall
        results[n] = (wall, probe, rate)
        label = f"N = {n:,}" + (" (--quick: 1,000 instead of 10,000)" if ctx.quick and n == n_big else "")
        rows.append(
            Row(
                sec,
                f"batch.run, {label} dispersed SMIGC engagements",
                rate,
                "eng-s/s",
                median=n * eng_s / float(np.median(walls)),
                repeats=len(runs),
                target_min=BATCH_GOAL if n == n_big else None,
                ratio=rate / BATCH_GOAL,
                ratio_desc="/ goal 21,700",
                note=f"wall {wall:.3g} s for {n:,} x {eng_s:.0f} s; actually flown {probe.flown_s / wall:,.0f} "
                f"sim-s/s ({probe.stopped} of {n} stopped early); {probe.meter.describe(threads)}",
            )
        )
    wall, probe, rate = results[n_big]
    goal_wall = BATCH_GOAL_WALL_S * n_big / BATCH_GOAL_N
    # bench_throughput's kernel_rate/scaling reuse this point instead of flying it again.
    ctx.cache.setdefault("kernel_points", {})[("smigc", n_big, threads)] = {
        "wall_s": wall,
        "cpu_s": probe.meter.cpu,
        "others_cores": probe.meter.others_cores,
        "steal_cores": probe.meter.steal_cores,
        "compiled_s": probe.run_s,
        "pack_s": probe.pack_s,
        "stopped": probe.stopped,
        "not_flown": n_big - probe.engagements,
        "rss_growth_b": math.nan,
        "cpu_note": probe.meter.describe(threads),
        "law": "smigc",
        "n": n_big,
        "threads": threads,
        "members": "list",
        "eng_s": n_big * eng_s,
        "rate": rate,
        "median_rate": rate,
        "repeats": 1,
        "measured_by": "batch_throughput",
    }
    ctx.cache["batch_rate"] = rate
    ctx.cache["batch_threads"] = threads
    ctx.cache["batch_ns_per_step_core"] = probe.run_s * threads / probe.steps * 1e9
    other = wall - probe.pack_s - probe.run_s
    rows.append(
        Row(
            sec,
            f"wall time of the N = {n_big:,} batch",
            wall,
            "s",
            repeats=1,
            target=goal_wall,
            ratio=wall / goal_wall,
            ratio_desc="/ target",
            note=f"target {goal_wall:.0f} s = 60 s x N / 10,000"
            + (" (scaled for --quick)" if ctx.quick else "")
            + f"; during it {probe.meter.describe(threads)}",
        )
    )

    # Trim vs the rest of pack, interleaved on the same 50 scenarios.
    few = scen[:50]
    tp = best_of_interleaved(
        {
            "pack": lambda: [pack(s) for s in few],
            "trim": lambda: [
                trim_level(s.chaser.speed_mps, s.chaser.altitude_m, xcg=s.simulation.xcg, tables=s.simulation.tables)
                for s in few
            ],
        },
        ctx.pick(5, 3),
    )
    rows.append(
        Row(
            sec,
            f"  N = {n_big:,}: Python packing (sim.pack: trim + pack), serial",
            probe.pack_s / n_big * 1e3,
            "ms/eng",
            ratio=probe.pack_s / wall,
            ratio_desc="share of batch wall",
            note=f"{probe.pack_s:.2f} s in all; trim_level is {tp['trim'].best / tp['pack'].best:.0%} of pack "
            f"(best of {tp['pack'].repeats}, 50 members: {tp['pack'].best / 50 * 1e3:.3f} ms/eng)",
        )
    )
    rows.append(
        Row(
            sec,
            f"  N = {n_big:,}: compiled flight, batch.fly_arrays ({threads} threads)",
            probe.run_s,
            "s",
            ratio=probe.run_s / wall,
            ratio_desc="share of batch wall",
            note=f"compiled part alone: {n_big * eng_s / probe.run_s:,.0f} eng-s/s; "
            f"{ctx.cache['batch_ns_per_step_core']:.0f} ns per RK4 step per thread ({probe.steps:,} steps); "
            f"the chunked thread pool over uneven engagements caps the efficiency at "
            f"{probe.steps / (threads * probe.critical_steps):.1%}",
        )
    )
    rows.append(
        Row(
            sec,
            f"  N = {n_big:,}: other Python (stacking, metrics, messages)",
            other,
            "s",
            ratio=other / wall,
            ratio_desc="share of batch wall",
            note=f"not in batch.run: sampling the members, {_sample_ms(ctx):.3f} ms/eng "
            f"(= {_sample_ms(ctx) * n_big / 1e3 / wall:.1%} of this wall)",
        )
    )
    w1, p1, _ = results[1]
    rows.append(
        Row(
            sec,
            "  N = 1: Python share (pack + rest) of the wall",
            (w1 - p1.run_s) * 1e3,
            "ms",
            ratio=(w1 - p1.run_s) / w1,
            ratio_desc="share of batch wall",
            note=f"a single engagement flies on 1 thread; compiled {p1.run_s * 1e3:.1f} ms",
        )
    )
    return rows


# --------------------------------------------------------------------------------------
# step_cost: where one engine step goes (single-threaded compiled loops)
# --------------------------------------------------------------------------------------

SNAPSHOT_EVERY = 500
"""Steps between two snapshots of a flying engagement (the states the loops cycle through)."""


class EngineInternalsChanged(RuntimeError):
    """smigc.engine no longer has a name, or a signature, that ``step_cost`` reaches into."""


# What step_cost uses of the engine beyond the public API (simulate, batch.run): one private
# block, _observe (the observation has no public single-call entry point), the public-but-
# internal blocks it times, and the layout constants of the packed arrays. Each function is
# listed with the parameter lists the wrappers below know how to call (newest first).
ENGINE_FUNCTIONS = {
    "rk4_step": (
        ("S", "cmd_surf", "throttle", "P", "T", "t", "dt", "work", "xd0", "air"),
        ("S", "cmd_surf", "throttle", "P", "T", "t", "dt", "work", "xd0"),
    ),
    "_observe": (
        (
            *("S", "C", "P", "T", "k", "t", "truth", "xd_truth", "obs", "xd_obs", "x_meas", "noisy", "perturbed"),
            *("air", "vh", "vv", "trig0", "memo", "given", "R"),
        ),
        (
            *("S", "C", "P", "T", "k", "t", "truth", "xd_truth", "obs", "xd_obs", "x_meas", "noisy", "perturbed"),
            *("air", "vh", "vv", "trig0"),
        ),
        (
            *("S", "C", "P", "T", "k", "t", "truth", "xd_truth", "obs", "xd_obs", "x_meas", "noisy", "perturbed"),
            *("air", "vh", "vv"),
        ),
        ("S", "C", "P", "T", "k", "t", "truth", "xd_truth", "obs", "xd_obs", "x_meas", "noisy", "perturbed", "air"),
        ("S", "C", "P", "T", "k", "t", "truth", "xd_truth", "obs", "xd_obs", "x_meas", "noisy", "perturbed"),
    ),
    "run_steps": (("law", "air_fn", "S", "C", "P", "T", "LP", "LS", "AP", "AS", "M", "k0", "k1", "hist"),),
    "init_metrics": (("M",),),
}
ENGINE_CALLABLES = ("kernel", "air_kernel")
ENGINE_CONSTANTS = (
    "S_SURF",
    "C_THROTTLE",
    "P_DT",
    "P_N_STEPS",
    "P_XCG",
    "P_ACTUATORS",
    "P_AERO_SCALE",
    "P_CONTROL_SCALE",
    "P_MASS_SCALE",
    "P_INERTIA_SCALE",
    "P_RD",
    "P_KR",
    "P_KV",
    "P_AD",
    "P_DVMIN",
    "P_DVMAX",
    "P_TGT_SPEED",
    "P_TGT_GAMMA",
    "M_SIZE",
    "H_SIZE",
    "STATUS_RUNNING",
)
XDOT_PARAMS = (
    "x",
    "throttle",
    "el",
    "ail",
    "rdr",
    "xcg",
    "T",
    "xd",
    "aero_scale",
    "control_scale",
    "mass_scale",
    "inertia_scale",
)
"""kernels.xdot_scaled's leading parameters (an optional ``air`` may follow)."""


def _params(fn) -> tuple[str, ...] | None:
    try:
        return tuple(inspect.signature(getattr(fn, "py_func", fn)).parameters)
    except (TypeError, ValueError):
        return None


def engine_contract_problems() -> list[str]:
    """What step_cost needs from smigc.engine / smigc.f16.kernels and no longer finds (empty: all there)."""
    problems = []
    for name, known in ENGINE_FUNCTIONS.items():
        fn = getattr(E, name, None)
        if fn is None:
            problems.append(f"smigc.engine.{name} is gone")
            continue
        got = _params(fn)
        if got not in known:
            want = " or ".join(f"({', '.join(k)})" for k in known)
            problems.append(f"smigc.engine.{name} now takes ({', '.join(got or ('?',))}); step_cost calls it as {want}")
    problems += [f"smigc.engine.{n}() is gone" for n in ENGINE_CALLABLES if not callable(getattr(E, n, None))]
    missing = [n for n in ENGINE_CONSTANTS if not isinstance(getattr(E, n, None), int)]
    if missing:
        problems.append(f"smigc.engine lost the layout constant(s) {', '.join(missing)}")
    got = _params(getattr(kernels, "xdot_scaled", None)) if hasattr(kernels, "xdot_scaled") else None
    if got is None or got[: len(XDOT_PARAMS)] != XDOT_PARAMS:
        problems.append(
            f"smigc.f16.kernels.xdot_scaled now takes ({', '.join(got or ('gone',))}); step_cost calls it as "
            f"({', '.join(XDOT_PARAMS)}[, air])"
        )
    return problems


def check_engine_contract() -> None:
    """Raise :class:`EngineInternalsChanged` naming every engine internal step_cost can no longer use."""
    problems = engine_contract_problems()
    if problems:
        raise EngineInternalsChanged(
            "step_cost reaches into engine internals that changed: "
            + "; ".join(problems)
            + ". Update the wrappers in benchmarks/bench_sim.py (ENGINE_FUNCTIONS, _rk4_*, _observe_*, the cycles)."
        )


@contextmanager
def _compiling(what: str, engine_fn: str):
    """Turn a numba typing/lowering error while compiling a cycle into EngineInternalsChanged."""
    try:
        yield
    except numba.core.errors.NumbaError as exc:
        first = next((line for line in str(exc).splitlines() if line.strip()), type(exc).__name__)
        raise EngineInternalsChanged(
            f"step_cost: compiling {what}, which inlines smigc.engine.{engine_fn}, failed ({first.strip()[:300]}); "
            "the engine's internals changed in a way the signature check does not see"
        ) from exc


def _snapshots(packed, T):
    """States of real dispersed engagements every SNAPSHOT_EVERY steps while they fly.

    Returns (S, C, P, LP, LS, t) stacked over the snapshots: the engine's state, loop
    state, parameters, the law's parameters and state, and the time.
    """
    run = E.kernel()
    hist0 = np.zeros((0, E.H_SIZE))
    S_, C_, P_, LP_, LS_, t_ = [], [], [], [], [], []
    for p in packed:
        step_fn = type(p.controller).compiled_step()
        S, C, LS = p.state.copy(), p.controller_state.copy(), p.law_state.copy()
        air_fn = E.air_kernel(p.air_params.size > 1)
        AS = p.air_state.copy()
        M = np.zeros(E.M_SIZE)
        E.init_metrics(M)
        n = int(p.params[E.P_N_STEPS])
        dt = p.params[E.P_DT]
        for k0 in range(0, n, SNAPSHOT_EVERY):
            code = run(
                step_fn,
                air_fn,
                S,
                C,
                p.params,
                T,
                p.law_params,
                LS,
                p.air_params,
                AS,
                M,
                k0,
                k0 + SNAPSHOT_EVERY,
                hist0,
            )
            if code != E.STATUS_RUNNING:
                break
            S_.append(S.copy())
            C_.append(C.copy())
            P_.append(p.params)
            LP_.append(p.law_params)
            LS_.append(LS.copy())
            t_.append((k0 + SNAPSHOT_EVERY) * dt)
    return tuple(np.ascontiguousarray(np.array(a)) for a in (S_, C_, P_, LP_, LS_, t_))


_HAS_AIR = "air" in (_params(getattr(E, "rk4_step", None)) or ("air",)) if hasattr(E, "rk4_step") else True
"""The engine flies the disturbance block (smigc.air): its kernels take the air vector. (Read
safely at import: a renamed block is reported by :func:`check_engine_contract`, not here.)"""
_AIR_SIZE = getattr(kernels, "AIR_SIZE", 1)
_AIR_SIZE_EARLY = _AIR_SIZE


try:  # 0.4: the loop runs without numba's reference counting; time the parts the same way
    from smigc.stack import stack_array as _scratch

    _NO_NRT = {"_nrt": False}
except ImportError:  # an older tree: heap scratch, counted (what its own loop did)
    _NO_NRT = {}

    @njit(cache=False, inline="always")
    def _scratch(n):
        return np.empty(n)


_WORK, _S, _AIR, _OBS, _DIAG, _LAW_STATE = 5 * E.S_SIZE, E.S_SIZE, max(_AIR_SIZE_EARLY, 1), OBS_SIZE, 8, 32
"""Scratch sizes of the part loops (the law state: up to 32 floats)."""


@njit(cache=False, inline="always")
def _zeros(a):
    for i in range(a.shape[0]):
        a[i] = 0.0
    return a


@njit(cache=False, inline="always")
def _plant_air(S, throttle, P, T, xd, air):
    kernels.xdot_scaled(
        S[:13],
        throttle,
        S[E.S_SURF],
        S[E.S_SURF + 1],
        S[E.S_SURF + 2],
        P[E.P_XCG],
        T,
        xd,
        P[E.P_AERO_SCALE],
        P[E.P_CONTROL_SCALE],
        P[E.P_MASS_SCALE],
        P[E.P_INERTIA_SCALE],
        air,
    )


@njit(cache=False, inline="always")
def _plant_no_air(S, throttle, P, T, xd, air):
    kernels.xdot_scaled(
        S[:13],
        throttle,
        S[E.S_SURF],
        S[E.S_SURF + 1],
        S[E.S_SURF + 2],
        P[E.P_XCG],
        T,
        xd,
        P[E.P_AERO_SCALE],
        P[E.P_CONTROL_SCALE],
        P[E.P_MASS_SCALE],
        P[E.P_INERTIA_SCALE],
    )


@njit(cache=False, inline="always")
def _rk4_air(S, cmd, throttle, P, T, t, dt, work, xd0, air):
    E.rk4_step(S, cmd, throttle, P, T, t, dt, work, xd0, air)


@njit(cache=False, inline="always")
def _rk4_no_air(S, cmd, throttle, P, T, t, dt, work, xd0, air):
    E.rk4_step(S, cmd, throttle, P, T, t, dt, work, xd0)


@njit(cache=False, inline="always")
def _observe_air(S, C, P, T, t, truth, xd_truth, obs, xd_obs, x_meas, perturbed, air):
    return E.observe_engagement(S, C, P, T, 0, t, truth, xd_truth, obs, xd_obs, x_meas, False, perturbed, air)


@njit(cache=False, inline="always")
def _observe_no_air(S, C, P, T, t, truth, xd_truth, obs, xd_obs, x_meas, perturbed, air):
    return E.observe_engagement(S, C, P, T, 0, t, truth, xd_truth, obs, xd_obs, x_meas, False, perturbed, np.zeros(1))


@njit(cache=False, inline="always")
def _observe_air_speeds(S, C, P, T, t, truth, xd_truth, obs, xd_obs, x_meas, perturbed, air):
    # the target's horizontal and vertical speeds, V cos(gamma), V sin(gamma), as run_steps passes them
    vh = P[E.P_TGT_SPEED] * math.cos(P[E.P_TGT_GAMMA])
    vv = P[E.P_TGT_SPEED] * math.sin(P[E.P_TGT_GAMMA])
    return E.observe_engagement(S, C, P, T, 0, t, truth, xd_truth, obs, xd_obs, x_meas, False, perturbed, air, vh, vv)


@njit(cache=False, inline="always")
def _observe_air_speeds_trig(S, C, P, T, t, truth, xd_truth, obs, xd_obs, x_meas, perturbed, air):
    # as run_steps calls it since 0.4: the state's sines and cosines computed once per step
    vh = P[E.P_TGT_SPEED] * math.cos(P[E.P_TGT_GAMMA])
    vv = P[E.P_TGT_SPEED] * math.sin(P[E.P_TGT_GAMMA])
    trig = kernels.state_trig(S)
    return E.observe_engagement(S, C, P, T, 0, t, truth, xd_truth, obs, xd_obs, x_meas, False, perturbed, air, vh, vv, trig)


@njit(cache=False, inline="always")
def _observe_given(S, C, P, T, t, truth, xd_truth, obs, xd_obs, x_meas, perturbed, air):
    # as run_steps calls it since 0.5.1: the target heading's memo (a fresh one: computed every
    # call, as for a turning target) and no plant evaluation given (the single run's case: R unread)
    vh = P[E.P_TGT_SPEED] * math.cos(P[E.P_TGT_GAMMA])
    vv = P[E.P_TGT_SPEED] * math.sin(P[E.P_TGT_GAMMA])
    trig = kernels.state_trig(S)
    memo = _scratch(3)
    memo[0] = math.nan
    return E.observe_engagement(
        S, C, P, T, 0, t, truth, xd_truth, obs, xd_obs, x_meas, False, perturbed, air, vh, vv, trig, memo, False, memo
    )


_OBSERVE_GIVEN = (_params(getattr(E, "_observe", None)) or ())[-3:] == ("memo", "given", "R")
_OBSERVE_TRIG = _OBSERVE_GIVEN or (_params(getattr(E, "_observe", None)) or ())[-1:] == ("trig0",)
_OBSERVE_SPEEDS = _OBSERVE_TRIG or (_params(getattr(E, "_observe", None)) or ())[-2:] == ("vh", "vv")
"""The observation takes the target's speeds precomputed by the loop (the kernel work of issue 12)."""
_PLANT = _plant_air if _HAS_AIR else _plant_no_air
_RK4 = _rk4_air if _HAS_AIR else _rk4_no_air
_OBSERVE = (
    _observe_given
    if _OBSERVE_GIVEN
    else _observe_air_speeds_trig
    if _OBSERVE_TRIG
    else _observe_air_speeds
    if _OBSERVE_SPEEDS
    else _observe_air
    if _HAS_AIR
    else _observe_no_air
)
"""The engine's blocks as this tree's engine spells them (still air: a zero disturbance). The
flown aircraft's derivative is the public kernels.xdot_scaled (what engine.plant_xdot wraps;
its steady-wind term is zero in still air)."""


@njit(cache=False)
def _plant_at_snapshots(SS, CC, PP, T):
    """The flown aircraft's derivative at each snapshot (what RK4's first stage reuses)."""
    XD = np.empty((SS.shape[0], 13))
    air = np.zeros(_AIR_SIZE)
    for j in range(SS.shape[0]):
        _PLANT(SS[j], CC[j, E.C_THROTTLE], PP[j], T, XD[j], air)
    return XD


@njit(cache=False, **_NO_NRT)
def _rk4_cycle(SS, CC, PP, T, TT, XD0, m):
    """``m`` rk4_step calls, each from one snapshot (cycled), surfaces held, as the engine calls
    it: the first stage reuses the derivative at the step start (XD0), so 3 plant evaluations."""
    n = SS.shape[0]
    work = _scratch(_WORK).reshape((5, E.S_SIZE))
    S = _scratch(_S)
    air = _zeros(_scratch(_AIR))
    acc = 0.0
    for i in range(m):
        j = i % n
        for k in range(E.S_SIZE):
            S[k] = SS[j, k]
        P = PP[j]
        _RK4(S, SS[j, E.S_SURF : E.S_SURF + 3], CC[j, E.C_THROTTLE], P, T, TT[j], P[E.P_DT], work, XD0[j], air)
        acc += S[0] + S[1]
    return acc


def _lanes_inputs(SS, CC, PP, XD0):
    """The snapshots as the lane engine's integration takes them (block.rk4_lanes): throttles
    and per-row scratch holding the held surfaces as commands, still air and the first stage."""
    n = SS.shape[0]
    W = np.zeros((n, E.SCRATCH_SIZE))
    W[:, 0:3] = SS[:, E.S_SURF : E.S_SURF + 3]
    o = getattr(E, "W_XD_TRUTH", 3 + _AIR_SIZE + 5 * E.S_SIZE)
    W[:, o : o + 13] = XD0
    return np.ascontiguousarray(CC[:, E.C_THROTTLE]), W


def _make_lanes_cycle():
    from smigc import block

    rk4_lanes, L = block.rk4_lanes, block.LANES

    @njit(cache=False)
    def lanes_cycle(SS, TH, PP, T, W, m):
        """``m`` engagement-steps of the lane engine's RK4 (block.rk4_lanes on 8 snapshots at a
        time, cycled), the same states, commands and first stages as _rk4_cycle."""
        n = (SS.shape[0] // L) * L
        S = np.empty((L, SS.shape[1]))
        Wl = np.empty((L, W.shape[1]))
        acc = 0.0
        for i in range(0, m, L):
            j0 = i % n
            for r in range(L):
                for k in range(SS.shape[1]):
                    S[r, k] = SS[j0 + r, k]
                for k in range(W.shape[1]):
                    Wl[r, k] = W[j0 + r, k]
            rk4_lanes(S, TH[j0 : j0 + L], PP[j0 : j0 + L], T, Wl, 0)
            acc += S[0, 0] + S[L - 1, 1]
        return acc

    return lanes_cycle


def _has_lanes() -> bool:
    try:
        from smigc import block  # noqa: F401
    except ImportError:  # a tree before 0.5.0: no lane engine
        return False
    return True


class _RunStepsTimer:
    """The same members flown one at a time through engine.run_steps (how batch.run flew them
    before the lane engine, 0.5.0), one thread, compiled flight only."""

    def __init__(self, packed, T):
        self.packed, self.T = packed, T
        self.samples: list[float] = []

    def __call__(self):
        run, hist = E.kernel(), np.zeros((0, E.H_SIZE))
        spent = 0.0
        for p in self.packed:
            step_fn = type(p.controller).compiled_step()
            air_fn = E.air_kernel(p.air_params.size > 1)
            S, C, LS, AS = p.state.copy(), p.controller_state.copy(), p.law_state.copy(), p.air_state.copy()
            M = np.zeros(E.M_SIZE)
            E.init_metrics(M)
            rows = int(p.params[E.P_N_STEPS]) + 1
            t0 = time.perf_counter()
            run(step_fn, air_fn, S, C, p.params, self.T, p.law_params, LS, p.air_params, AS, M, 0, rows, hist)
            spent += time.perf_counter() - t0
        self.samples.append(spent)


@njit(cache=False, **_NO_NRT)
def _xdot_cycle(SS, CC, PP, T, m):
    """``m`` kernels.xdot_scaled calls (one RK4 stage's plant, model error on, still air as the
    engine passes it) on the snapshots."""
    n = SS.shape[0]
    xd = _scratch(13)
    air = _zeros(_scratch(_AIR))
    acc = 0.0
    for i in range(m):
        j = i % n
        _PLANT(SS[j], CC[j, E.C_THROTTLE], PP[j], T, xd, air)
        for k in range(13):
            acc += xd[k]
    return acc


def _make_observe_cycle(model_error=True):
    """A compiled loop over the engine's observation block (still air); without
    ``model_error`` the block is told the chaser flies the nominal model."""

    @njit(cache=False, **_NO_NRT)
    def observe_cycle(SS, CC, PP, T, TT, m, OO):
        n = SS.shape[0]
        xd_truth, xd_obs, x_meas = _scratch(13), _scratch(13), _scratch(13)
        truth = _scratch(_OBS)
        obs = _scratch(_OBS)
        air = _zeros(_scratch(_AIR))
        acc = 0.0
        for i in range(m):
            j = i % n
            S = SS[j]
            P = PP[j]
            perturbed = model_error and not (
                P[E.P_AERO_SCALE] == P[E.P_CONTROL_SCALE] == P[E.P_MASS_SCALE] == P[E.P_INERTIA_SCALE] == 1.0
            )
            o = obs if perturbed else truth
            code = _OBSERVE(S, CC[j], P, T, TT[j], truth, xd_truth, o, xd_obs, x_meas, perturbed, air)
            acc += truth[OBS.los_error_rad] + o[OBS.bf_q_elevator] + xd_truth[1] + code
            if i < n:
                for k in range(o.shape[0]):
                    OO[j, k] = o[k]
        return acc

    return observe_cycle


_observe_cycle = _make_observe_cycle()
"""``m`` calls of the engine's observation block (``engine.observe.observe_engagement``: the observation(s),
the closest approach, the finiteness check) on the snapshots; the law's observations are
left in ``OO`` (one row per snapshot)."""
_observe_cycle_nominal = _make_observe_cycle(model_error=False)
"""The same block told the chaser flies the nominal model (one pass, as without model error)."""


@njit(
    types.float64(
        LAW_FUNCTION,
        types.float64[:, ::1],
        types.float64[:, ::1],
        types.float64[:, ::1],
        TABLES_TYPE,
        types.float64[:, ::1],
        types.int64,
    ),
    cache=False,
    **_NO_NRT,
)
def _law_cycle(law, OO, LPP, LSS, T, PP, m):
    """``m`` law steps + range keeper on the snapshots' observations, the law called through a
    first-class function pointer exactly as ``run_steps`` calls it (its state copied in first)."""
    n = OO.shape[0]
    cmd = _scratch(3)
    diag = _scratch(_DIAG)
    state = _scratch(_LAW_STATE)[: LSS.shape[1]]
    acc = 0.0
    for i in range(m):
        j = i % n
        P = PP[j]
        for k in range(LSS.shape[1]):
            state[k] = LSS[j, k]
        code = law(OO[j], LPP[j], state, T, cmd, diag)
        th = range_keeper_throttle(OO[j], P[E.P_RD], P[E.P_KR], P[E.P_KV], P[E.P_AD], P[E.P_DVMIN], P[E.P_DVMAX], T)
        acc += cmd[0] + cmd[1] + cmd[2] + th + code
    return acc


@njit(
    types.float64(types.float64[:, ::1], types.float64[:, ::1], types.float64[:, ::1], types.int64),
    cache=False,
    **_NO_NRT,
)
def _copy_cycle(LSS, OO, PP, m):
    """The bookkeeping of :func:`_law_cycle` without the law (state copy + checksum)."""
    n = OO.shape[0]
    state = _scratch(_LAW_STATE)[: LSS.shape[1]]
    acc = 0.0
    for i in range(m):
        j = i % n
        for k in range(LSS.shape[1]):
            state[k] = LSS[j, k]
        acc += state[0] + OO[j, 0] + PP[j, 0]
    return acc


class _CompiledTimer:
    """Fly scenarios through the public smigc.studies.batch.run, timing only the compiled flight
    (batch.fly_arrays, wrapped whatever its arguments); the steps come from the results'
    ``flown_s`` metric. No engine internals: this is the reference the parts add up to."""

    def __init__(self, scenarios):
        self.scenarios = scenarios
        self.samples: list[float] = []
        self.steps = 0

    def __call__(self):
        orig = B.fly_arrays
        spent = [0.0]

        def timed(*args, **kw):
            t0 = time.perf_counter()
            try:
                return orig(*args, **kw)
            finally:
                spent[0] += time.perf_counter() - t0

        B.fly_arrays = timed
        try:
            res = B.run(self.scenarios)
        finally:
            B.fly_arrays = orig
        flown = res.metrics["flown_s"]
        self.steps = int(
            sum(round(f / s.simulation.step_s) for f, s in zip(flown, self.scenarios, strict=True) if f == f)
        )
        self.samples.append(spent[0])


@register("step_cost", "one engine step by part: RK4 plant, rest of RK4, observation, law + range keeper, rest")
def step_cost(ctx: Context) -> list[Row]:
    sec = "step_cost"
    check_engine_contract()  # a clear message instead of a TypeError when the engine's internals moved
    members = dispersed_members(ctx, ctx.pick(16, 8))
    T = packed_tables()
    packed = [pack(s) for s in members]
    law = packed[0].controller
    step_fn = type(law).compiled_step()
    with _compiling("the snapshot flights", "run_steps"):
        SS, CC, PP, LPP, LSS, TT = _snapshots(packed, T)
    XD0 = _plant_at_snapshots(SS, CC, PP, T)
    OO = np.zeros((len(SS), OBS_SIZE))
    m = ctx.pick(100_000, 20_000)
    OO1 = np.zeros_like(OO)
    with _compiling("_rk4_cycle", "rk4_step"):
        _rk4_cycle(SS, CC, PP, T, TT, XD0, 1)
    with _compiling("_observe_cycle", "_observe"):
        _observe_cycle(SS, CC, PP, T, TT, len(SS), OO)  # fills OO
        _observe_cycle_nominal(SS, CC, PP, T, TT, 1, OO1)
    threads = numba.get_num_threads()
    whole1, whole = _CompiledTimer(members), _CompiledTimer(members)
    lanes = _has_lanes()
    extra_cases = {}
    if lanes:
        single = _RunStepsTimer(packed, T)
        TH, WL = _lanes_inputs(SS, CC, PP, XD0)
        with _compiling("the lanes cycle", "rk4_step"):
            lanes_cycle = _make_lanes_cycle()
            lanes_cycle(SS, TH, PP, T, WL, 8)
        extra_cases = {
            "single": single,
            "rk4_lanes": lambda: lanes_cycle(SS, TH, PP, T, WL, m),
        }

    t = best_of_interleaved(
        {
            **extra_cases,
            "whole1": _one_thread(whole1),
            "whole": whole,
            "rk4": lambda: _rk4_cycle(SS, CC, PP, T, TT, XD0, m),
            "xdot": lambda: _xdot_cycle(SS, CC, PP, T, m),
            "observe": lambda: _observe_cycle(SS, CC, PP, T, TT, m, OO),
            "observe1": lambda: _observe_cycle_nominal(SS, CC, PP, T, TT, m, OO1),
            "law": lambda: _law_cycle(step_fn, OO, LPP, LSS, T, PP, m),
            "copy": lambda: _copy_cycle(LSS, OO, PP, m),
        },
        ctx.pick(5, 3),
    )
    ns = 1e9 / m
    steps = [whole1.steps]
    per_step = 1e9 / steps[0]
    # the compiled flight only (batch.run's packing excluded), best of the repeats after the warm-up
    t["whole1"] = _timing_of(whole1.samples[1:] or whole1.samples)
    t["whole"] = _timing_of(whole.samples[1:] or whole.samples)
    if lanes:
        t["single"] = _timing_of(single.samples[1:] or single.samples)
    step_ns = t["whole1"].best * per_step
    batch_ns = t["whole"].best * threads * per_step
    rk4_ns = t["rk4"].best * ns
    xdot_ns = t["xdot"].best * ns
    obs_ns = t["observe"].best * ns
    obs1_ns = t["observe1"].best * ns
    law_ns = (t["law"].best - t["copy"].best) * ns
    n_rk4_plant = 3 if PP[0, E.P_ACTUATORS] > 0.5 else 4
    perturbed = bool(np.any(PP[:, E.P_AERO_SCALE : E.P_INERTIA_SCALE + 1] != 1.0))
    # an engine whose observation evaluates the flown and the nominal model in one shared pass
    # (laws.context.observe_pair_into) counts as one plant evaluation there
    paired = hasattr(importlib.import_module("smigc.laws.context"), "observe_pair_into")
    n_obs_plant = 2 if perturbed and not paired else 1
    rk4_plant_ns = n_rk4_plant * xdot_ns
    # the parts are the one-engagement loop's: apportion its step (the lanes' is below)
    ref_ns = t["single"].best * per_step if lanes else step_ns
    rest_ns = ref_ns - rk4_ns - obs_ns - law_ns
    dt = members[0].simulation.step_s
    parts = {
        "rk4_plant_ns": rk4_plant_ns,
        "rk4_rest_ns": rk4_ns - rk4_plant_ns,
        "observation_ns": obs_ns,
        "law_and_range_keeper_ns": law_ns,
        "rest_ns": rest_ns,
        "step_ns": step_ns,
        "xdot_ns": xdot_ns,
    }
    ctx.cache["step_profile"] = parts

    def part(metric, value, note=""):
        desc = "share of the run_steps step" if lanes else "share of step"
        return Row(sec, metric, value, "ns/step", ratio=value / ref_ns, ratio_desc=desc, note=note)

    rows = [
        timing_row(
            sec,
            f"whole step: batch.run's compiled flight, {len(packed)} dispersed {law.name} engagements, 1 thread",
            t["whole1"],
            per_step,
            "ns/step",
            note=f"{steps[0]:,} steps; = {1e9 / step_ns * dt:,.0f} sim-s/s per core; the loops below cycle "
            f"through {len(SS)} states of these flights (every {SNAPSHOT_EVERY} steps), 1 thread",
            extra=parts,
        ),
        timing_row(
            sec,
            f"  same engagements, {threads} threads, per step per thread",
            t["whole"],
            threads * per_step,
            "ns/step",
            ratio=step_ns / batch_ns,
            ratio_desc="parallel efficiency",
            note="1-thread cost / (wall x threads / steps); a small batch: the engagements are uneven"
            + (
                f"; the big batch of batch_throughput: {ctx.cache['batch_ns_per_step_core']:.0f} ns per step per thread"
                if "batch_ns_per_step_core" in ctx.cache
                else ""
            ),
        ),
        part(
            f"  RK4's plant evaluations ({n_rk4_plant} x xdot_scaled)",
            rk4_plant_ns,
            note="the first stage reuses the derivative at the step start (actuators on)"
            if n_rk4_plant == 3
            else "no first-stage reuse (actuators off)",
        ),
        part(
            "  rest of RK4 (power lag, actuators, target, stage sums, state copy)",
            rk4_ns - rk4_plant_ns,
            note=f"engine.rk4_step {rk4_ns:.0f} ns (best of {t['rk4'].repeats}) - the plant evaluations",
        ),
        part(
            "  observation: engine.observe.observe_engagement (observation + checks)",
            obs_ns,
            note=f"includes {n_obs_plant} plant evaluation(s) ({n_obs_plant * xdot_ns:.0f} ns): "
            + (
                "one shared pass for the flown (perturbed) aircraft's truth and the nominal model the law observes"
                if perturbed and paired
                else "the flown (perturbed) aircraft's for the truth and the nominal one the law observes"
                if perturbed
                else "one for truth and observation alike"
            )
            + "; plus wind axes, LOS, C_L,alpha, B_f",
        ),
        part(
            "    of which model error (truth and the law's nominal view differ)",
            obs_ns - obs1_ns,
            note=f"observation block - the same block told the model is nominal ({obs1_ns:.0f} ns); "
            f"a plant evaluation alone is {xdot_ns:.0f} ns",
        ),
        part(
            f"  law ({law.name}, through the function pointer) + range keeper",
            law_ns,
            note="law cycle - the same loop without the law (state copy, checksum)",
        ),
        part(
            "  rest: status checks, metrics, clipping, air block, latency ring (by difference)",
            rest_ns,
            note=("run_steps' step" if lanes else "whole step")
            + " - the parts; small or negative: the isolated loops lose the overlap the fused loop gets",
        ),
        *(_lanes_rows(sec, t, per_step, ns, step_ns, rk4_ns) if lanes else []),
        timing_row(
            sec,
            "  one kernels.xdot_scaled (the physics unit)",
            t["xdot"],
            ns,
            "ns/eval",
            ratio=(n_rk4_plant + n_obs_plant) * xdot_ns / step_ns,
            ratio_desc=f"{n_rk4_plant + n_obs_plant} evals / step",
            note=f"{n_rk4_plant} in RK4 + {n_obs_plant} in the observation: the plant's share of a step",
        ),
    ]
    return rows


def _lanes_rows(sec, t, per_step, ns, step_ns, rk4_ns) -> list[Row]:
    """The lane engine (0.5.0) against the one-engagement loop, in the same run."""
    single_ns = t["single"].best * per_step
    lanes_rk4_ns = t["rk4_lanes"].best * ns
    return [
        timing_row(
            sec,
            "  the same members one at a time through engine.run_steps (before 0.5.0), 1 thread",
            t["single"],
            per_step,
            "ns/step",
            ratio=single_ns / step_ns,
            ratio_desc="lane engine speed-up",
            note=f"{single_ns - step_ns:.0f} ns a step saved by the lanes; both bit-identical",
        ),
        timing_row(
            sec,
            "  RK4 in lanes: block.rk4_lanes, 8 engagements a call, per engagement",
            t["rk4_lanes"],
            ns,
            "ns/step",
            ratio=rk4_ns / lanes_rk4_ns,
            ratio_desc="engine.rk4_step / lanes",
            note=f"engine.rk4_step {rk4_ns:.0f} ns on the same states and commands; includes loading the lanes",
        ),
    ]


def _timing_of(samples: list[float]) -> Timing:
    return Timing(best=min(samples), median=float(np.median(samples)), repeats=len(samples), number=1)


def _one_thread(fn):
    """``fn`` run with numba limited to one thread."""

    def wrapped():
        threads = numba.get_num_threads()
        numba.set_num_threads(1)
        try:
            return fn()
        finally:
            numba.set_num_threads(threads)

    return wrapped


# --------------------------------------------------------------------------------------
# jsbsim
# --------------------------------------------------------------------------------------

FT_PER_M = 1.0 / 0.3048


def _jsbsim_fdm(jsbsim, dt):
    """JSBSim's F-16 at the paper chaser's initial condition, engine running, trimmed level."""
    jsbsim.FGJSBBase().debug_lvl = 0  # no banner / console chatter on stdout
    fdm = jsbsim.FGFDMExec(None)
    fdm.set_debug_level(0)
    fdm.load_model("f16")
    fdm["ic/h-sl-ft"] = 524.0 * FT_PER_M
    fdm["ic/vt-fps"] = 154.0 * FT_PER_M
    fdm["ic/psi-true-deg"] = 0.0
    fdm["propulsion/set-running"] = -1
    fdm.set_dt(dt)
    return fdm


def _jsbsim_flight(fdm, n: int) -> tuple[float, float, bool]:
    """One flight of ``n`` steps from the trimmed initial condition: (wall s, CPU s, trimmed)."""
    trimmed = _jsbsim_reset(fdm)
    c0 = time.process_time()
    t0 = time.perf_counter()
    for _ in range(n):
        fdm.run()
    return time.perf_counter() - t0, time.process_time() - c0, trimmed


def _jsbsim_reset(fdm) -> bool:
    fdm.run_ic()
    try:
        fdm["simulation/do_simple_trim"] = 1
        return True
    except Exception:  # trim failure: fly from the untrimmed IC
        return False


def jsbsim_rates(ctx: Context) -> dict | None:
    """JSBSim's bare F-16 for 130 s at 100 Hz and at 120 Hz, measured once per run (cached in
    ``ctx``): the reference of one JSBSim process for the throughput sections. None when the
    ``jsbsim`` package cannot be imported (``ctx.cache['jsbsim_error']`` says why)."""
    if "jsbsim" in ctx.cache:
        return ctx.cache["jsbsim"]
    try:
        import jsbsim
    except ImportError as exc:
        ctx.cache["jsbsim"] = None
        ctx.cache["jsbsim_error"] = str(exc)
        return None
    duration = 130.0
    out = {}
    rounds = ctx.pick(5, 2)
    cases = {"100": 0.01, "120": 1.0 / 120.0}
    fdms = {k: _jsbsim_fdm(jsbsim, dt) for k, dt in cases.items()}
    samples = {k: [] for k in cases}
    cpu = {k: [] for k in cases}
    call_s = []
    trimmed = {}
    for _ in range(rounds):
        for k, fdm in fdms.items():
            n = round(duration / cases[k])
            wall, used, trimmed[k] = _jsbsim_flight(fdm, n)
            samples[k].append(wall)
            cpu[k].append(used)
            out[k] = (fdm["position/h-sl-ft"] / FT_PER_M, fdm["velocities/vt-fps"] / FT_PER_M, n)
        fdm = fdms["100"]
        t0 = time.perf_counter()
        for _ in range(13_000):
            fdm.get_sim_time()
        call_s.append(time.perf_counter() - t0)
    best = {k: min(v) for k, v in samples.items()}
    res = {
        "version": jsbsim.__version__,
        "duration": duration,
        "rounds": rounds,
        "samples": samples,
        "best": best,
        "rate": {k: duration / best[k] for k in cases},
        "cpu": cpu,
        "cpu_rate": {k: duration / min(v) for k, v in cpu.items()},
        "out": out,
        "trimmed": trimmed,
        "call_s": call_s,
    }
    ctx.cache["jsbsim"] = res
    return res


BRACKET_ROUNDS = 5
"""JSBSim flights per bracket measurement (best of): 130 s at 100 Hz, 0.13-0.25 s each."""


def jsbsim_bracket(ctx: Context, label: str) -> float | None:
    """JSBSim's bare F-16 rate (sim-s per wall s, 100 Hz, best of BRACKET_ROUNDS flights of
    130 s) measured *now*, for a ratio against a figure measured right before or after it.

    The host's speed drifts by tens of percent within minutes, and not alike for every
    program, so a JSBSim figure from the start of a run does not describe a kernel point
    measured ten minutes later. Each throughput point is therefore bracketed by two of
    these; every measurement is also kept in ``ctx.cache['jsbsim_brackets']`` as
    (label, seconds since the first, rate), the run's record of the drift. None without
    the ``jsbsim`` package."""
    if jsbsim_rates(ctx) is None:
        return None
    import jsbsim

    fdm = ctx.cache.get("jsbsim_bracket_fdm")
    if fdm is None:
        fdm = ctx.cache["jsbsim_bracket_fdm"] = _jsbsim_fdm(jsbsim, 0.01)
    best = min(_jsbsim_flight(fdm, 13_000)[0] for _ in range(BRACKET_ROUNDS))
    rate = 130.0 / best
    log = ctx.cache.setdefault("jsbsim_brackets", [])
    t0 = ctx.cache.setdefault("jsbsim_bracket_t0", time.perf_counter())
    log.append((label, time.perf_counter() - t0, rate))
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
    return j["rate"][
        "100"
    ], f"one JSBSim {j['version']} process (bare F-16, 100 Hz, this run): {j['rate']['100']:,.0f} sim-s/s"


@register("jsbsim", "JSBSim bare F-16, 130 s at 100 Hz: sim-s per wall s vs the smigc engine")
def jsbsim_section(ctx: Context) -> list[Row]:
    sec = "jsbsim"
    j = jsbsim_rates(ctx)
    if j is None:
        return [
            Row(
                sec,
                "skipped: jsbsim cannot be imported",
                math.nan,
                "-",
                note=f"{ctx.cache['jsbsim_error']}; `pip install jsbsim`",
            )
        ]
    duration, rounds, samples, best, rate, out = (
        j[k] for k in ("duration", "rounds", "samples", "best", "rate", "out")
    )
    trimmed, call_s = j["trimmed"], j["call_s"]

    paper_rate = ctx.cache.get("paper_sim_rate")
    batch_rate = ctx.cache.get("batch_rate")
    threads = ctx.cache.get("batch_threads", numba.get_num_threads())
    if paper_rate is None:  # section run alone: measure a paper run quickly
        s = load_scenario("paper")
        tp = best_of_interleaved({"p": lambda: simulate(s, record_history=False)}, 5, warmup=2)["p"]
        paper_rate = _engagement_s(s) / tp.best
    if batch_rate is None:  # section run alone: a 100-engagement batch
        scen = dispersed_members(ctx, 100)
        B.run(scen[:2])
        w, _ = _timed_batch(scen)
        batch_rate = 100 * _engagement_s(scen[0]) / w
    alt, vt, n100 = out["100"]
    rows = [
        Row(
            sec,
            f"JSBSim {j['version']} f16, {duration:.0f} s at 100 Hz, no controller",
            rate["100"],
            "sim-s/s",
            median=duration / float(np.median(samples["100"])),
            repeats=rounds,
            ratio=rate["100"] / paper_rate,
            ratio_desc="/ one smigc paper run",
            note=f"{best['100'] / n100 * 1e6:.1f} us/step; {j['cpu_rate']['100']:,.0f} sim-s per CPU-s; "
            f"{'trimmed' if trimmed['100'] else 'untrimmed'} level at "
            f"524 m, 154 m/s; after 130 s: {alt:.0f} m, {vt:.0f} m/s; its FCS on, autopilot off",
        ),
        Row(
            sec,
            "  vs smigc batch per core",
            rate["100"],
            "sim-s/s",
            ratio=rate["100"] / (batch_rate / threads),
            ratio_desc="JSBSim / (batch / threads)",
            note=f"smigc batch {batch_rate:,.0f} eng-s/s on {threads} threads = {batch_rate / threads:,.0f} per core",
        ),
        Row(
            sec,
            f"  vs smigc batch on {threads} cores",
            rate["100"],
            "sim-s/s",
            ratio=rate["100"] / batch_rate,
            ratio_desc="JSBSim / batch",
            note="smigc step: RK4 (4 derivatives) + guidance & control + metrics; JSBSim: 1 FCS + FDM pass",
        ),
        Row(
            sec,
            "JSBSim f16 at its default rate, 120 Hz",
            rate["120"],
            "sim-s/s",
            median=duration / float(np.median(samples["120"])),
            repeats=rounds,
            ratio=rate["120"] / rate["100"],
            ratio_desc="/ 100 Hz",
            note=f"{best['120'] / out['120'][2] * 1e6:.1f} us/step",
        ),
        Row(
            sec,
            "  Python call overhead, 13,000 fdm.get_sim_time()",
            min(call_s) * 1e3,
            "ms",
            repeats=rounds,
            ratio=min(call_s) / best["100"],
            ratio_desc="/ 100 Hz run",
            note="the Python loop around fdm.run() is negligible",
        ),
    ]
    return rows
