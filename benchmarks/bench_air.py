"""Benchmark sections for the disturbance block (``smigc.air``), in thread CPU time.

* ``air_step_ns``: ns per ``smigc.air.kernels.air_step`` in a compiled loop: the bare loop,
  everything off, steady wind with log shear, a gust, Dryden and von Kármán turbulence (with the
  angular gusts) at a fixed airspeed and altitude, called every 0.02 s as the engine does, the
  same with the airspeed swept ±10 % and with a refresh forced every call, against one RK4
  step's plant work (four ``smigc.f16.kernels.xdot`` calls); docs/air.md section 8.
* ``real_air_cost``: the paper run through the engine's compiled loop in still air (SMIGC and
  PPG/DI), steady wind, moderate Dryden and von Kármán: turbulence / still air (goal <= 1.15),
  the median of the per-round ratios (``harness.paired_ratio``).
* ``air_breakdown``: where turbulence's cost in a step goes: the same flight without
  coefficient refreshes, with the block replaced by a replay of its own outputs, the replay
  scaled by 1e-9 (real air's code paths on a still-air trajectory), and the block called but
  returning still air (docs/air.md section 8).

Every figure is the best of interleaved repeats in thread CPU time (the machine is shared),
loop overhead included.
"""

from __future__ import annotations

import math
import time

import numpy as np
from numba import njit

from bench_f16 import CHECK_U, CHECK_X, CHECK_XCG, SWEEP_DX, xdot_sweep
from harness import Context, Row, best_of_interleaved, paired_ratio, register, timing_of, timing_row
from smigc import engine as E
from smigc import sim
from smigc.air import GustConfig, TurbulenceConfig, WindConfig, initial_state, pack
from smigc.air import kernels as ak
from smigc.f16.tables import packed_tables
from smigc.scenario import load_scenario, scenario_from_dict

STEP_S = 0.02
"""The interval between calls: the engine calls the block every 2 plant steps of 0.01 s (at 500 ft/s,
10 ft flown: one sample of the frozen turbulence field per call at its default spacing)."""
V_FPS = 500.0
ALT_FT = 5000.0


@njit(cache=False)
def _air_loop(params, state, m, sweep, flown, call):
    """``m`` air_step calls at 500 ft/s, 5000 ft (airspeed swept ±sweep over 2000 calls); checksum.
    Without ``call``, the same loop with the block's output replaced by a stand-in (the baseline).

    ``flown`` (1,) carries the distance (ft) from one call of this loop to the next, as the
    block's state carries its field samples: the repeats fly on.
    """
    out = np.zeros(ak.AIR_OUT_SIZE)
    acc = 0.0
    d = flown[0]
    for k in range(m):
        v = V_FPS * (1.0 + sweep * math.sin(k * (2.0 * math.pi / 2000.0)))
        if call:
            ak.air_step(params, state, k, k * STEP_S, ALT_FT, v, d, out)
        else:
            out[0] = v * params[ak.AIRP.on] + state[0]
        d += v * STEP_S
        for i in range(ak.AIR_OUT_SIZE):
            acc += out[i]
    flown[0] = d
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


@register("air_step_ns", "ns per smigc.air air_step, turbulence on/off, against the RK4 plant")
def air_step_ns(ctx: Context) -> list[Row]:
    """ns per air_step (off, wind, Dryden, von Kármán, refreshes) against one RK4 step's plant work."""
    m = ctx.pick(200_000, 20_000)
    repeats = ctx.pick(7, 3)
    T = packed_tables()
    fns = {}
    states = {}
    for name, (params, sweep) in _cases().items():
        states[name] = initial_state(params)
        flown = np.zeros(1)
        fns[name] = lambda p=params, s=sweep, n=name, f=flown: _air_loop(p, states[n], m, s, f, True)
    off = pack(None, None, None, STEP_S)
    off_state, off_flown = initial_state(off), np.zeros(1)
    fns["loop alone, no air_step (baseline)"] = lambda: _air_loop(off, off_state, m, 0.0, off_flown, False)
    m_plant = m // 4
    fns["plant: 4 x f16 xdot (one RK4 step)"] = lambda: [
        xdot_sweep(CHECK_X, SWEEP_DX, CHECK_U, CHECK_XCG, T, m_plant) for _ in range(4)
    ]
    times = best_of_interleaved(fns, repeats, clock=time.thread_time)
    plant = times["plant: 4 x f16 xdot (one RK4 step)"].best / m_plant
    rows = []
    for name, t in times.items():
        per = m_plant if name.startswith("plant") else m
        steps = (repeats + 1) * m  # one warm-up call and the repeats, all on the same state
        note = (
            f"{states[name][ak.AIRS.refreshes] * 1000.0 / steps:.2f} refreshes / 1000 calls" if name in states else ""
        )
        t = timing_of([x / per for x in t.samples], per)
        rows.append(
            timing_row(
                "air_step_ns",
                name,
                t,
                1e9,
                "ns/step",
                ratio=t.best / plant,
                ratio_desc="/ 4 xdot (RK4 plant)",
                note=note,
            )
        )
    return rows


def _paper_scenarios() -> dict:
    """The paper scenario in still air, in steady wind, and in moderate Dryden and von Kármán
    turbulence (defaults otherwise: rotary gusts on, the block every 2 steps)."""
    paper = load_scenario("paper")
    data = paper.model_dump(mode="json")

    def variant(**sections):
        return scenario_from_dict({**data, **sections})

    return {
        "still air": paper,
        "still air, PPG/DI": paper.with_controller("ppg-di"),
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
    packed = sim.pack(scenario)
    law = packed.controller
    sim.ensure_compiled(law)
    AP = packed.air_params.copy()
    if refresh_tolerance is not None:
        AP[ak.AIRP.refresh_tol] = refresh_tolerance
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


def _against_still_air(sec: str, cases: dict, rounds: int) -> list[Row]:
    """Every case (:func:`fly_loop`'s arguments) flown in ``rounds`` interleaved rounds, thread
    CPU: a row each, its ratio to the case ``still air`` the median of the per-round ratios
    (:func:`harness.paired_ratio`), their quartiles in ``extra``."""
    fns = {name: (lambda c=case: fly_loop(*c)[0]) for name, case in cases.items()}
    times = best_of_interleaved(fns, rounds, self_timed=True)
    still = times["still air"].samples
    steps = cases["still air"][0].simulation.n_steps
    rows = []
    for name, timing in times.items():
        ratio, lo, hi = paired_ratio(timing.samples, still)
        rows.append(
            timing_row(
                sec,
                f"paper run, {name} (thread CPU)",
                timing,
                1e3,
                "ms/run",
                ratio=ratio,
                ratio_desc="/ still air (SMIGC), median of rounds",
                note=f"{(ratio - 1.0) * min(still) / steps * 1e9:+.0f} ns per step against still air",
                extra={"quartiles": (lo, hi), "best_over_best": min(timing.samples) / min(still)},
            )
        )
    return rows


@register("real_air_cost", "paper run in wind and Dryden / von Karman turbulence vs still air (<= 1.15)")
def real_air_cost(ctx: Context) -> list[Row]:
    """The paper run (130 s, SMIGC unless named, history off) per case through the engine's
    compiled loop, thread CPU time, interleaved rounds: what turbulence costs a step (issue goal:
    <= 1.15 x still air, the median of the per-round ratios)."""
    rounds = ctx.pick(40, 8)
    cases = _paper_scenarios()
    measured = _against_still_air("real_air_cost", {k: (sc,) for k, sc in cases.items()}, rounds)
    rows = []
    for name, row in zip(cases, measured, strict=True):
        rows.append(row)
        if name.startswith(("Dryden", "von")):
            lo, hi = row.extra["quartiles"]
            rows.append(
                Row(
                    "real_air_cost",
                    f"  {name} / still air (the goal)",
                    row.ratio,
                    "x",
                    repeats=rounds,
                    target=1.15,
                    note=f"median of {rounds} per-round ratios (quartiles {lo:.3f}-{hi:.3f}); "
                    f"best / best {row.extra['best_over_best']:.3f}",
                )
            )
    return rows


def _replay_and_record():
    """Two air blocks, compiled when air_breakdown runs: a replay of the outputs the other, the
    real block, recorded after its state in AS (9 per update)."""

    @njit(E.AIR_SIGNATURE, cache=False)
    def replay(AP, AS, k, t, alt, v, d, out):
        for i in range(ak.AIR_OUT_SIZE):
            out[i] = AS[k * ak.AIR_OUT_SIZE + i]
        return 0

    @njit(E.AIR_SIGNATURE, cache=False)
    def record(AP, AS, k, t, alt, v, d, out):
        ak.air_step(AP, AS[: ak.S_SIZE], k, t, alt, v, d, out)
        base = ak.S_SIZE + k * ak.AIR_OUT_SIZE
        for i in range(ak.AIR_OUT_SIZE):
            AS[base + i] = out[i]
        return 0

    return replay, record


@register("air_breakdown", "where turbulence's cost in the paper run goes: refreshes, the block, the flight")
def air_breakdown(ctx: Context) -> list[Row]:
    """The paper run (SMIGC, history off) in moderate Dryden and von Kármán turbulence as shipped,
    without refreshes, with the block replayed, the replay x 1e-9 and the block returning still air,
    each against still air (median of the per-round ratios, thread CPU). Not a goal check."""
    paper = load_scenario("paper")
    data = paper.model_dump(mode="json")
    still_fn, block_fn = E.air_kernel(False), E.air_kernel(True)
    _replay, _record = _replay_and_record()
    cases = {"still air": (paper, still_fn, sim.pack(paper).air_state, None)}
    for label, model in (("Dryden", "dryden"), ("von Karman", "von-karman")):
        sc = scenario_from_dict({**data, "turbulence": {"model": model, "intensity": "moderate", "seed": 1}})
        AS0 = sim.pack(sc).air_state
        _, recorded = fly_loop(
            sc, _record, np.concatenate([AS0, np.zeros((sc.simulation.n_steps + 1) * ak.AIR_OUT_SIZE)])
        )
        cases[f"{label}, as shipped"] = (sc, block_fn, AS0, None)
        cases[f"{label}, no refreshes"] = (sc, block_fn, AS0, 1e9)
        cases[f"{label}, block replayed"] = (sc, _replay, recorded[ak.S_SIZE :].copy(), None)
        cases[f"{label}, replay x 1e-9"] = (sc, _replay, recorded[ak.S_SIZE :] * 1e-9, None)
        cases[f"{label}, block called, still air"] = (sc, still_fn, AS0, None)
    return _against_still_air("air_breakdown", cases, ctx.pick(20, 4))
