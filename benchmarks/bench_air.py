"""Micro-benchmark of the disturbance block: ns per ``smigc.air.kernels.air_step`` in compiled code.

``python benchmarks/bench_air.py [--quick]`` prints one row per case (≤ 100 columns):
the bare loop, everything off, steady wind with log shear, Dryden and von Kármán turbulence (with the angular
gusts) at a fixed airspeed and altitude, called every 0.02 s as the engine does, the same with the
airspeed swept ±10 % (more or fewer field samples a call; no refresh: the filters are stepped in
distance), with a refresh forced every call, and the yardstick of one RK4 step's
plant work, four ``smigc.f16.kernels.xdot`` calls. Each figure is the best of interleaved
repeats in thread CPU time (the machine is shared), loop overhead included.

:func:`section` returns the same figures as ``harness.Row`` objects for ``benchmarks/run.py``;
it is not registered here (see the module's last lines for the one-line registration).
"""

from __future__ import annotations

import argparse
import gc
import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from numba import njit

HERE = Path(__file__).resolve().parent
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))

from harness import Context, Row, Timing, timing_row  # noqa: E402
from smigc.air import GustConfig, TurbulenceConfig, WindConfig, initial_state, pack  # noqa: E402
from smigc.air import kernels as ak  # noqa: E402
from smigc.f16 import kernels as f16  # noqa: E402
from smigc.f16.tables import packed_tables  # noqa: E402

STEP_S = 0.02
"""The interval between calls: the engine calls the block every 2 plant steps of 0.01 s (at 500 ft/s,
10 ft flown: one sample of the frozen turbulence field per call at its default spacing)."""
V_FPS = 500.0
ALT_FT = 5000.0
CHECK_X = np.array([500.0, 0.5, -0.2, -1.0, 1.0, -1.0, 0.7, -0.8, 0.9, 1000.0, 900.0, 10000.0, 90.0])
CHECK_U = np.array([0.9, 20.0, -15.0, -20.0])


@njit(cache=False)
def _air_loop(params, state, m, sweep, flown):
    """``m`` air_step calls at 500 ft/s, 5000 ft (airspeed swept ±sweep over 2000 calls); checksum.

    ``flown`` (1,) carries the distance (ft) from one call of this loop to the next, as the
    block's state carries its field samples: the repeats fly on.
    """
    out = np.empty(ak.AIR_OUT_SIZE)
    acc = 0.0
    d = flown[0]
    for k in range(m):
        v = V_FPS * (1.0 + sweep * math.sin(k * (2.0 * math.pi / 2000.0)))
        ak.air_step(params, state, k, k * STEP_S, ALT_FT, v, d, out)
        d += v * STEP_S
        for i in range(ak.AIR_OUT_SIZE):
            acc += out[i]
    flown[0] = d
    return acc


@njit(cache=False)
def _bare_loop(params, state, m, sweep):
    """:func:`_air_loop` without the call (the same airspeed and checksum arithmetic)."""
    out = np.zeros(ak.AIR_OUT_SIZE)
    acc = 0.0
    for k in range(m):
        v = V_FPS * (1.0 + sweep * math.sin(k * (2.0 * math.pi / 2000.0)))
        out[0] = v * params[ak.P_ON] + state[0]
        for i in range(ak.AIR_OUT_SIZE):
            acc += out[i]
    return acc


@njit(cache=False)
def _plant_loop(x0, u, T, m):
    """``m`` times four xdot calls (the plant evaluations of one RK4 step); checksum."""
    x = x0.copy()
    xd = np.zeros(13)
    acc = 0.0
    for i in range(m):
        for _ in range(4):
            x[1] = x0[1] + 1e-3 * (i & 255) / 255.0
            f16.xdot(x, u, 0.35, T, xd)
            acc += xd[0]
    return acc


def _cases() -> dict[str, tuple[np.ndarray, float]]:
    dryden = TurbulenceConfig(model="dryden", intensity="moderate", seed=1)
    karman = TurbulenceConfig(model="von-karman", intensity="moderate", seed=1)
    every = pack(None, dryden, None, STEP_S, refresh_tolerance=0.0)
    return {
        "off (all three sections absent)": (pack(None, None, None, STEP_S), 0.0),
        "wind, log shear": (pack(WindConfig(speed_mps=10.0, shear="log"), None, None, STEP_S), 0.0),
        "wind + gust (1-cosine)": (
            pack(WindConfig(speed_mps=10.0), None, GustConfig(start_s=0.0, length_m=1e9), STEP_S),
            0.0,
        ),
        "Dryden, fixed V": (pack(None, dryden, None, STEP_S), 0.0),
        "von Karman, fixed V": (pack(None, karman, None, STEP_S), 0.0),
        "Dryden, V swept +-10 %": (pack(None, dryden, None, STEP_S), 0.1),
        "von Karman, V swept +-10 %": (pack(None, karman, None, STEP_S), 0.1),
        "Dryden, refresh every call": (every, 0.0),
    }


def _cpu_samples_interleaved(fns, repeats: int) -> dict[str, list[float]]:
    """Thread CPU seconds of each ``fn()``: one warm-up each, then ``repeats`` round-robin rounds.

    The machine is shared: wall-clock repeats include the time the thread waits for a core,
    CPU time does not. Round r of every case runs back to back, within ~0.1 s.
    """
    for fn in fns.values():
        fn()
    samples = {k: [] for k in fns}
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        for _ in range(repeats):
            for k, fn in fns.items():
                t0 = time.thread_time()
                fn()
                samples[k].append(time.thread_time() - t0)
    finally:
        if was_enabled:
            gc.enable()
    return samples


def _timing(samples: list[float]) -> Timing:
    """Best and median of one case's samples (seconds per call)."""
    return Timing(min(samples), statistics.median(samples), len(samples), 1)


def _best_cpu_interleaved(fns, repeats: int) -> dict[str, Timing]:
    """Like ``harness.best_of_interleaved`` (one warm-up, round-robin repeats) on the thread's CPU time."""
    return {k: _timing(v) for k, v in _cpu_samples_interleaved(fns, repeats).items()}


def paired_ratio(samples: list[float], reference: list[float]) -> tuple[float, float, float]:
    """Median and quartiles of the per-round ratios ``samples[r] / reference[r]``.

    This host's cores change speed by up to 1.6x for seconds to minutes at a time, so the
    best of each case may come from different phases. Two cases timed in the same round run
    in the same phase, and the median of their ratios over the rounds does not depend on
    which phases the rounds met.
    """
    q = statistics.quantiles([a / b for a, b in zip(samples, reference, strict=True)], n=4)
    return q[1], q[0], q[2]


def measure(quick: bool = False) -> list[tuple[str, Timing, float]]:
    """(case, seconds per step, refreshes per 1000 steps) for every case, the plant yardstick last."""
    m = 20_000 if quick else 200_000
    repeats = 3 if quick else 7
    T = packed_tables()
    fns = {}
    states = {}
    for name, (params, sweep) in _cases().items():
        states[name] = initial_state(params)
        _air_loop(params, initial_state(params), 10, sweep, np.zeros(1))  # compile
        flown = np.zeros(1)
        fns[name] = lambda p=params, s=sweep, n=name, f=flown: _air_loop(p, states[n], m, s, f)
    off = pack(None, None, None, STEP_S)
    off_state = initial_state(off)
    _bare_loop(off, off_state, 10, 0.0)
    fns["loop alone, no air_step (baseline)"] = lambda: _bare_loop(off, off_state, m, 0.0)
    _plant_loop(CHECK_X, CHECK_U, T, 10)
    m_plant = m // 4
    fns["plant: 4 x f16 xdot (one RK4 step)"] = lambda: _plant_loop(CHECK_X, CHECK_U, T, m_plant)
    times = _best_cpu_interleaved(fns, repeats)
    rows = []
    for name, t in times.items():
        per = m_plant if name.startswith("plant") else m
        steps = (repeats + 1) * m  # one warm-up call and the repeats, all on the same state
        refreshes = states[name][ak.S_REFRESHES] * 1000.0 / steps if name in states else float("nan")
        rows.append((name, Timing(t.best / per, t.median / per, t.repeats, per), refreshes))
    return rows


def run(quick: bool = False) -> list[tuple[str, Timing, float]]:
    """Measure and print the table (rows ≤ 100 columns); returns the rows."""
    rows = measure(quick)
    plant = rows[-1][1].best
    print(f"{'air_step case':<38} {'best ns':>9} {'median ns':>10} {'/ RK4 plant':>11} {'refresh/1k':>11}")
    for name, t, refreshes in rows:
        ref = "" if math.isnan(refreshes) else f"{refreshes:.2f}"
        print(f"{name:<38} {t.best * 1e9:>9.1f} {t.median * 1e9:>10.1f} {t.best / plant:>11.3f} {ref:>11}")
    return rows


def section(ctx: Context) -> list[Row]:
    """ns per air_step (off, wind, Dryden, von Kármán, refreshes) against one RK4 step's plant work."""
    rows = measure(ctx.quick)
    plant = rows[-1][1].best
    return [
        timing_row("air_step_ns", name, t, 1e9, "ns/step", ratio=t.best / plant, ratio_desc="/ 4 xdot (RK4 plant)")
        for name, t, _ in rows
    ]


def _paper_scenarios() -> dict:
    """The paper scenario in still air, in steady wind, and in moderate Dryden and von Kármán
    turbulence (defaults otherwise: rotary gusts on, the block every 2 steps)."""
    from smigc.scenario import load_scenario

    paper = load_scenario("paper")
    data = paper.model_dump(mode="json")

    def variant(**sections):
        from smigc.scenario import scenario_from_dict

        return scenario_from_dict({**data, **sections})

    return {
        "still air": paper,
        "steady wind 10 m/s": variant(wind={"speed_mps": 10.0, "from_deg": 30.0}),
        "Dryden, moderate": variant(turbulence={"model": "dryden", "intensity": "moderate", "seed": 1}),
        "von Karman, moderate": variant(turbulence={"model": "von-karman", "intensity": "moderate", "seed": 1}),
    }


def fly_loop(scenario, air_fn=None, air_state=None, refresh_tolerance=None):
    """Thread CPU seconds of one flight of ``scenario`` through the engine's compiled loop
    (packing and trimming outside the timing, history off), and the air state after it.

    ``air_fn`` defaults to the block the scenario needs, ``air_state`` to its initial state;
    ``refresh_tolerance`` overrides the turbulence's.
    """
    from smigc import engine as E
    from smigc import sim

    packed = sim.pack(scenario)
    law = packed.controller
    sim.ensure_compiled(law)
    AP = packed.air_params.copy()
    if refresh_tolerance is not None:
        AP[ak.P_REFRESH_TOL] = refresh_tolerance
    if air_fn is None:
        air_fn = E.air_kernel(AP.size > 1)
    AS = (packed.air_state if air_state is None else air_state).copy()
    S, C, LS = packed.state.copy(), packed.controller_state.copy(), packed.law_state.copy()
    M = np.zeros(E.M_SIZE)
    E.init_metrics(M)
    n = scenario.simulation.n_steps
    T = packed_tables(scenario.simulation.tables)
    run, step = E.kernel(), type(law).compiled_step()
    t0 = time.thread_time()
    run(step, air_fn, S, C, packed.params, T, packed.law_params, LS, AP, AS, M, 0, n + 1, np.zeros((0, E.H_SIZE)))
    return time.thread_time() - t0, AS


def real_air_cost(ctx: Context) -> list[Row]:
    """The paper run (130 s, SMIGC, history off) per case through the engine's compiled loop,
    thread CPU time, interleaved rounds: what turbulence costs a step (issue goal: <= 1.15 x
    still air). The goal's figure is the median of the per-round ratios (:func:`paired_ratio`)."""
    cases = _paper_scenarios()
    fns = {name: (lambda sc=sc: fly_loop(sc)) for name, sc in cases.items()}
    samples = _cpu_samples_interleaved(fns, ctx.pick(40, 8))
    still = samples["still air"]
    steps = cases["still air"].simulation.n_steps
    rows = []
    for name, ts in samples.items():
        timing = _timing(ts)
        ratio, lo, hi = paired_ratio(ts, still)
        rows.append(
            timing_row(
                "real_air_cost",
                f"paper run, {name} (thread CPU)",
                timing,
                1e3,
                "ms/run",
                ratio=ratio,
                ratio_desc="/ still air, median of rounds",
                note=f"{(ratio - 1.0) * min(still) / steps * 1e9:+.0f} ns per step against still air",
            )
        )
        if name.startswith(("Dryden", "von")):
            rows.append(
                Row(
                    "real_air_cost",
                    f"  {name} / still air (the goal)",
                    ratio,
                    "x",
                    repeats=len(ts),
                    target=1.15,
                    note=(
                        f"median of {len(ts)} per-round ratios (quartiles {lo:.3f}-{hi:.3f}); "
                        f"best / best {min(ts) / min(still):.3f}"
                    ),
                )
            )
    return rows


# To add this section to ``benchmarks/run.py`` (which imports every bench_*.py), uncomment:
# from harness import register
# register("air_step_ns", "ns per smigc.air air_step, turbulence on/off, against the RK4 plant")(section)

if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    run(ap.parse_args().quick)
