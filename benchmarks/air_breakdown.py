"""Where turbulence's cost in a whole engine step goes: the paper run taken apart.

``python benchmarks/air_breakdown.py [--rounds N]`` flies the paper scenario (SMIGC, 130 s,
history off) through the engine's compiled loop in these variants, interleaved, best of N
rounds in thread CPU time, and prints each against still air:

* still air;
* moderate Dryden and von Kármán turbulence as shipped (the block every 2 steps);
* the same without coefficient refreshes (refresh tolerance set huge): the refreshes' share;
* the same flight with the block replaced by a replay of the outputs it recorded (a copy of 9
  numbers per update): what follows the flight itself and the gust angles, not the block;
* the same with the block called but still air (the call and the loop's air branch).

Nothing here is a goal check (``real_air_cost`` in ``run.py`` is); it is the breakdown that
``docs/air.md`` section 8 quotes.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from numba import njit

from smigc import engine as E
from smigc import sim
from smigc.air import kernels as ak
from smigc.f16.tables import packed_tables
from smigc.scenario import load_scenario, scenario_from_dict


@njit(E.AIR_SIGNATURE, cache=False)
def _replay(AP, AS, k, t, alt, v, d, out):
    """The block's outputs as recorded by :func:`_record` (AS holds them, 9 per update)."""
    for i in range(ak.AIR_OUT_SIZE):
        out[i] = AS[k * ak.AIR_OUT_SIZE + i]
    return 0


@njit(E.AIR_SIGNATURE, cache=False)
def _record(AP, AS, k, t, alt, v, d, out):
    """The real block, its outputs appended after its state in AS."""
    ak.air_step(AP, AS[: ak.S_SIZE], k, t, alt, v, d, out)
    base = ak.S_SIZE + k * ak.AIR_OUT_SIZE
    for i in range(ak.AIR_OUT_SIZE):
        AS[base + i] = out[i]
    return 0


def _fly(scenario, air_fn, air_state, tol=None):
    """Thread CPU seconds of one flight (pack and trim outside the timing), and the final air state."""
    packed = sim.pack(scenario)
    law = packed.controller
    sim.ensure_compiled(law)
    AP = packed.air_params.copy()
    if tol is not None:
        AP[ak.P_REFRESH_TOL] = tol
    S, C, LS = packed.state.copy(), packed.controller_state.copy(), packed.law_state.copy()
    AS = air_state.copy()
    M = np.zeros(E.M_SIZE)
    E.init_metrics(M)
    n = scenario.simulation.n_steps
    T = packed_tables(scenario.simulation.tables)
    run, step = E.kernel(), type(law).compiled_step()
    t0 = time.thread_time()
    run(step, air_fn, S, C, packed.params, T, packed.law_params, LS, AP, AS, M, 0, n + 1, np.zeros((0, E.H_SIZE)))
    return time.thread_time() - t0, AS


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=10)
    rounds = ap.parse_args().rounds
    paper = load_scenario("paper")
    data = paper.model_dump(mode="json")
    still_fn, block_fn = E.air_kernel(False), E.air_kernel(True)
    cases = {"still air": (paper, still_fn, sim.pack(paper).air_state, None)}
    for label, model in (("Dryden", "dryden"), ("von Karman", "von-karman")):
        sc = scenario_from_dict({**data, "turbulence": {"model": model, "intensity": "moderate", "seed": 1}})
        AS0 = sim.pack(sc).air_state
        _, recorded = _fly(sc, _record, np.concatenate([AS0, np.zeros(8000 * ak.AIR_OUT_SIZE)]))
        cases[f"{label}, as shipped"] = (sc, block_fn, AS0, None)
        cases[f"{label}, no refreshes"] = (sc, block_fn, AS0, 1e9)
        cases[f"{label}, block replayed"] = (sc, _replay, recorded[ak.S_SIZE :].copy(), None)
        cases[f"{label}, block call, still air"] = (sc, still_fn, AS0, None)
    for case in cases.values():
        _fly(*case)
    best = dict.fromkeys(cases, float("inf"))
    for _ in range(rounds):
        for name, case in cases.items():
            best[name] = min(best[name], _fly(*case)[0])
    still = best["still air"]
    steps = paper.simulation.n_steps
    print(
        f"{'paper run, SMIGC, thread CPU (best of ' + str(rounds) + ')':44s} {'ms':>7s} {'/ still':>8s} {'ns/step':>8s}"
    )
    for name, t in best.items():
        print(f"{name:44s} {t * 1e3:7.2f} {t / still:8.3f} {(t - still) / steps * 1e9:+8.0f}")


if __name__ == "__main__":
    main()
