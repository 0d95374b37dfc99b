"""Benchmark sections for one engagement (``smigc.simulate``) and the engine's step.

* ``paper_run``: one paper engagement through :func:`smigc.simulate` per law, with its
  history (target <= 25 ms), and the whole ``smigc run paper`` command as a
  fresh process (target <= 6 s).
* ``step_cost``: one engine step apportioned with small single-threaded compiled loops over
  states of real flights: RK4's plant evaluations, the rest of RK4, the observation (with its
  own plant evaluation), the law (through the function pointer) + range keeper, and the rest.
  It calls the engine's blocks (``smigc.engine.rk4_step``, ``observe.observe_engagement``,
  ``run_steps``) as the
  engine is now: when their arguments change, change the loops below with them.
"""

from __future__ import annotations

import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from numba import njit, types

from harness import (
    Context,
    Row,
    best_of_interleaved,
    dispersed_members,
    engagement_s,
    one_thread,
    register,
    run_child,
    smigc_cmd,
    timing_row,
)
from smigc import engine as E
from smigc.engine.observe import observe_engagement
from smigc.f16 import kernels
from smigc.f16.tables import packed_tables
from smigc.laws.interface import LAW_FUNCTION, TABLES_TYPE
from smigc.laws.observation import OBS, OBS_SIZE
from smigc.laws.range_keeper import range_keeper_throttle
from smigc.scenario import load_scenario
from smigc.sim import pack, simulate
from smigc.studies import batch as B

PAPER_TARGET_MS = 25.0
CLI_TARGET_S = 6.0


@register("paper_run", "simulate(paper) per law (target <= 25 ms); `smigc run paper` end to end (target <= 6 s)")
def paper_run(ctx: Context) -> list[Row]:
    sec = "paper_run"
    sm = load_scenario("paper").with_controller("smigc")
    pd = sm.with_controller("ppg-di")
    sim_s = engagement_s(sm)
    compiled: dict[str, list[float]] = {}

    def run(scenario, key):
        return lambda: compiled.setdefault(key, []).append(simulate(scenario).wall_time_s)

    t = best_of_interleaved(
        {"smigc": run(sm, "smigc"), "ppgdi": run(pd, "ppgdi"), "pack": lambda: pack(sm)},
        ctx.pick(20, 5),
        number={"smigc": 1, "ppgdi": 1, "pack": 5},
        warmup=2,
    )
    ms = 1e3
    ctx.cache["paper_sim_rate"] = sim_s / t["smigc"].best
    rows = []
    for key, law in (("smigc", "SMIGC"), ("ppgdi", "PPG/DI")):
        rows.append(
            timing_row(
                sec,
                f"simulate(load_scenario('paper')), {law}, with history",
                t[key],
                ms,
                "ms/run",
                target=PAPER_TARGET_MS,
                ratio=t[key].best * ms / PAPER_TARGET_MS,
                ratio_desc="/ target",
                note=f"compiled loop {min(compiled[key]) * ms:.1f} ms (best Result.wall_time_s); trim + pack "
                f"{t['pack'].best * ms:.2f} ms; {sim_s / t[key].best:,.0f} sim-s per wall s",
            )
        )
    # The whole command in fresh processes, interleaved with a bare interpreter start; best of
    # the rounds after one untimed warm-up run.
    rounds = ctx.pick(3, 1)
    with tempfile.TemporaryDirectory(prefix="smigc-bench-run-") as tmp:
        cli, how = smigc_cmd("run", "paper", "--out", str(Path(tmp) / "cli"))
        run_child(cli)
        cli_t, bare_t = [], []
        for _ in range(rounds):
            cli_t.append(run_child(cli)[0])
            bare_t.append(run_child([sys.executable, "-c", "pass"])[0])
        written = sorted(p.name for p in (Path(tmp) / "cli").iterdir())
    rows.append(
        Row(
            sec,
            "`smigc run paper --out TMP` as a fresh process",
            min(cli_t),
            "s",
            median=float(np.median(cli_t)),
            repeats=rounds,
            target=CLI_TARGET_S,
            ratio=min(cli_t) / CLI_TARGET_S,
            ratio_desc="/ target",
            note=f"{how}; after 1 warm-up run (cached compile); wrote {len(written)} files: {', '.join(written)}; "
            f"a bare interpreter start (python -c pass) {min(bare_t):.2f} s of it",
        )
    )
    return rows


# --------------------------------------------------------------------------------------
# step_cost: where one engine step goes (single-threaded compiled loops)
# --------------------------------------------------------------------------------------

SNAPSHOT_EVERY = 500
"""Steps between two snapshots of a flying engagement (the states the loops cycle through)."""
# The part loops are compiled as the engine's loop is, without numba's reference counting
# (``_nrt=False``): their scratch comes from the caller.


def _snapshots(packed, T):
    """States of real dispersed engagements every SNAPSHOT_EVERY steps while they fly, through
    the engine's loop: (S, C, P, LP, LS, t) stacked over the snapshots (the engine's state,
    loop state and parameters, the law's parameters and state, the time)."""
    run = E.kernel()
    hist0 = np.zeros((0, E.H_SIZE))
    snaps = []
    for p in packed:
        step_fn = type(p.controller).compiled_step()
        air_fn = E.air_kernel(p.air_params.size > 1)
        S, C, LS, AS = p.state.copy(), p.controller_state.copy(), p.law_state.copy(), p.air_state.copy()
        M = np.zeros(E.M_SIZE)
        E.init_metrics(M)
        n, dt = int(p.params[E.PAR.n_steps]), p.params[E.PAR.dt_s]
        for k0 in range(0, n, SNAPSHOT_EVERY):
            k1 = k0 + SNAPSHOT_EVERY
            code = run(step_fn, air_fn, S, C, p.params, T, p.law_params, LS, p.air_params, AS, M, k0, k1, hist0)
            if code != E.STATUS_RUNNING:
                break
            snaps.append((S.copy(), C.copy(), p.params, p.law_params, LS.copy(), k1 * dt))
    return tuple(np.ascontiguousarray(np.array(a)) for a in zip(*snaps, strict=True))


@njit(cache=False, inline="always")
def _perturbed(P):
    return not (P[E.PAR.aero_scale] == P[E.PAR.control_scale] == P[E.PAR.mass_scale] == P[E.PAR.inertia_scale] == 1.0)


@njit(cache=False, inline="always")
def _plant(S, throttle, P, T, xd, air):
    kernels.xdot_scaled(
        S[:13], throttle, S[E.ST.surfaces_elevator_deg], S[E.ST.surfaces_aileron_deg], S[E.ST.surfaces_rudder_deg],
        P[E.PAR.xcg], T, xd, P[E.PAR.aero_scale], P[E.PAR.control_scale], P[E.PAR.mass_scale],
        P[E.PAR.inertia_scale], air,
    )  # fmt: skip


@njit(cache=False, _nrt=False)
def _xdot_cycle(SS, CC, PP, T, m, XD, air):
    """``m`` plant evaluations (kernels.xdot_scaled, model error on, still air) on the snapshots;
    the first derivative at each snapshot is left in ``XD`` (what RK4's first stage reuses)."""
    acc = 0.0
    for i in range(m):
        j = i % SS.shape[0]
        _plant(SS[j], CC[j, E.LOOP.throttle], PP[j], T, XD[j], air)
        acc += XD[j, 0] + XD[j, 7]
    return acc


@njit(cache=False, _nrt=False)
def _rk4_cycle(SS, CC, PP, T, TT, XD0, m, S, work, air):
    """``m`` engine.rk4_step calls, each from one snapshot (cycled), surfaces held, the first
    stage reusing the derivative at the step start (XD0) as the engine's loop does."""
    acc = 0.0
    for i in range(m):
        j = i % SS.shape[0]
        for k in range(E.S_SIZE):
            S[k] = SS[j, k]
        P = PP[j]
        cmd = SS[j, E.ST.surfaces : E.ST_END.surfaces]
        E.rk4_step(S, cmd, CC[j, E.LOOP.throttle], P, T, TT[j], P[E.PAR.dt_s], work, XD0[j], air)
        acc += S[0] + S[1]
    return acc


@njit(cache=False, _nrt=False)
def _observe_cycle(SS, CC, PP, T, TT, m, OO, W):
    """``m`` calls of the engine's observation block (``engine.observe.observe_engagement``: the observation, the
    closest approach, the finiteness check; still air, no sensor noise) on the snapshots, the
    sines and cosines and the target heading's computed afresh each call; ``W`` is the loop's
    scratch (its air slot zero); the law's observations are left in ``OO`` (one row per snapshot)."""
    truth, obs = W[E.SCR.truth : E.SCR_END.truth], W[E.SCR.obs : E.SCR_END.obs]
    acc = 0.0
    for i in range(m):
        j = i % SS.shape[0]
        S, P = SS[j], PP[j]
        perturbed = _perturbed(P)
        o = obs if perturbed else truth
        W[E.SCR.perturbed] = 1.0 if perturbed else 0.0
        W[E.SCR.target_vh_fps] = P[E.PAR.target_speed_fps] * math.cos(P[E.PAR.target_flight_path_rad])
        W[E.SCR.target_vv_fps] = P[E.PAR.target_speed_fps] * math.sin(P[E.PAR.target_flight_path_rad])
        W[E.SCR.memo] = math.nan
        trig = kernels.state_trig(S)
        code = observe_engagement(S, CC[j], P, T, W, o, 0, TT[j], trig)
        acc += truth[OBS.los_error_rad] + o[OBS.bf_q_elevator] + code
        if i < SS.shape[0]:
            for k in range(OBS_SIZE):
                OO[j, k] = o[k]
    return acc


_M2 = types.float64[:, ::1]
_V = types.float64[::1]


def _make_law_cycle():
    """The law loop, compiled (when step_cost runs) for the law as a first-class function
    pointer, as the engine calls it."""
    sig = types.float64(LAW_FUNCTION, _M2, _M2, _M2, TABLES_TYPE, _M2, types.int64, _V, _V, _V, types.boolean)

    @njit(sig, cache=False, _nrt=False)
    def law_cycle(law, OO, LPP, LSS, T, PP, m, state, cmd, diag, call):
        """``m`` law steps + range keeper on the snapshots' observations, the law's state copied
        in first; without ``call`` only the bookkeeping (state copy, checksum), the baseline."""
        acc = 0.0
        for i in range(m):
            j = i % OO.shape[0]
            P = PP[j]
            for k in range(state.shape[0]):
                state[k] = LSS[j, k]
            if call:
                code = law(OO[j], LPP[j], state, T, cmd, diag)
                rk = (
                    P[E.PAR.range_keeper_desired_range_ft],
                    P[E.PAR.range_keeper_range_gain_per_s],
                    P[E.PAR.range_keeper_speed_gain_per_s],
                    P[E.PAR.range_keeper_braking_decel_fps2],
                    P[E.PAR.range_keeper_min_delta_speed_fps],
                    P[E.PAR.range_keeper_max_delta_speed_fps],
                )
                th = range_keeper_throttle(OO[j], rk[0], rk[1], rk[2], rk[3], rk[4], rk[5], T)
                acc += cmd[0] + cmd[1] + cmd[2] + th + code
            else:
                acc += OO[j, 0] + P[0]
        return acc

    return law_cycle


class _CompiledFlight:
    """``smigc.studies.batch.run`` of ``scenarios`` (histories off), returning the CPU seconds (all
    threads) of its compiled flight alone (``batch.fly_arrays``); ``steps`` counts the steps flown."""

    def __init__(self, scenarios):
        self.scenarios = scenarios
        self.steps = 0

    def __call__(self) -> float:
        orig, spent = B.fly_arrays, [0.0]

        def timed(*args):
            t0 = time.process_time()
            orig(*args)
            spent[0] += time.process_time() - t0

        B.fly_arrays = timed
        try:
            res = B.run(self.scenarios, histories=False)
        finally:
            B.fly_arrays = orig
        flown = zip(res.metrics["flown_s"], self.scenarios, strict=True)
        self.steps = int(sum(round(f / s.simulation.step_s) for f, s in flown if f == f))
        return spent[0]


@register("step_cost", "one engine step by part: RK4 plant, rest of RK4, observation, law + range keeper, rest")
def step_cost(ctx: Context) -> list[Row]:
    sec = "step_cost"
    members = dispersed_members(ctx, ctx.pick(16, 8))
    T = packed_tables()
    packed = [pack(s) for s in members]
    law = packed[0].controller
    SS, CC, PP, LPP, LSS, TT = _snapshots(packed, T)
    air = np.zeros(kernels.AIR_SIZE)
    XD0, XD = np.zeros((len(SS), 13)), np.zeros((len(SS), 13))
    _xdot_cycle(SS, CC, PP, T, len(SS), XD0, air)
    OO = np.zeros((len(SS), OBS_SIZE))
    W = np.zeros(E.SCRATCH_SIZE)
    S, work = np.zeros(E.S_SIZE), np.zeros((5, E.S_SIZE))
    state, cmd, diag = np.zeros(LSS.shape[1]), np.zeros(3), np.zeros(E.DIAG_SIZE)
    step_fn, law_cycle = type(law).compiled_step(), _make_law_cycle()
    _observe_cycle(SS, CC, PP, T, TT, len(SS), OO, W)  # fills OO
    m = ctx.pick(100_000, 20_000)
    whole = _CompiledFlight(members)
    t = best_of_interleaved(
        {
            "rk4": lambda: _rk4_cycle(SS, CC, PP, T, TT, XD0, m, S, work, air),
            "xdot": lambda: _xdot_cycle(SS, CC, PP, T, m, XD, air),
            "observe": lambda: _observe_cycle(SS, CC, PP, T, TT, m, OO, W),
            "law": lambda: law_cycle(step_fn, OO, LPP, LSS, T, PP, m, state, cmd, diag, True),
            "copy": lambda: law_cycle(step_fn, OO, LPP, LSS, T, PP, m, state, cmd, diag, False),
        },
        ctx.pick(5, 3),
        clock=time.thread_time,
    )
    t["whole"] = best_of_interleaved({"whole": one_thread(whole)}, ctx.pick(5, 3), self_timed=True)["whole"]
    ns = 1e9 / m
    per_step = 1e9 / whole.steps
    step_ns = t["whole"].best * per_step
    rk4_ns, xdot_ns, obs_ns = t["rk4"].best * ns, t["xdot"].best * ns, t["observe"].best * ns
    law_ns = (t["law"].best - t["copy"].best) * ns
    n_rk4_plant = 3 if PP[0, E.PAR.actuators] > 0.5 else 4
    rk4_plant_ns = n_rk4_plant * xdot_ns
    rk4_rest_ns = rk4_ns - rk4_plant_ns
    rest_ns = step_ns - rk4_ns - obs_ns - law_ns

    def part(metric, value, note=""):
        return Row(sec, metric, value, "ns/step", ratio=value / step_ns, ratio_desc="share of step", note=note)

    dt = members[0].simulation.step_s
    return [
        timing_row(
            sec,
            f"whole step: batch.run's compiled flight, {len(members)} dispersed {law.name} engagements, 1 thread",
            t["whole"],
            per_step,
            "ns/step",
            note=f"{whole.steps:,} steps, CPU time; = {1e9 / step_ns * dt:,.0f} sim-s/s per core; the loops "
            f"below cycle through {len(SS)} states of these flights (every {SNAPSHOT_EVERY} steps), thread CPU",
        ),
        part(
            f"  RK4's plant evaluations ({n_rk4_plant} x xdot_scaled)",
            rk4_plant_ns,
            note="the first stage reuses the observation's derivative at the step start (actuators on)"
            if n_rk4_plant == 3
            else "no first-stage reuse (actuators off)",
        ),
        part(
            "  rest of RK4 (power lag, actuators, target, stage sums, state copy)",
            rk4_rest_ns,
            note=f"engine.rk4_step {rk4_ns:.0f} ns - the plant evaluations; it takes the step start's sines "
            "and cosines itself, which the loop shares with the observation",
        ),
        part(
            "  observation: engine.observe.observe_engagement (observation + checks)",
            obs_ns,
            note=f"one plant evaluation in it ({xdot_ns:.0f} ns; with model error one pass gives the flown and "
            "the nominal aircraft's derivatives); plus wind axes, LOS, C_L,alpha, B_f",
        ),
        part(
            f"  law ({law.name}, through the function pointer) + range keeper",
            law_ns,
            note="law cycle - the same loop without the law (state copy, checksum)",
        ),
        part(
            "  rest: status checks, metrics, clipping, latency ring, bookkeeping (by difference)",
            rest_ns,
            note="whole step - the parts; small or negative: the isolated loops lose the overlap the fused loop gets",
        ),
        timing_row(
            sec,
            "  one kernels.xdot_scaled (the physics unit)",
            t["xdot"],
            ns,
            "ns/eval",
            ratio=(n_rk4_plant + 1) * xdot_ns / step_ns,
            ratio_desc=f"{n_rk4_plant + 1} evals / step",
            note=f"{n_rk4_plant} in RK4 + 1 in the observation: the plant's share of a step",
        ),
    ]
