"""Where turbulence's cost in a whole engine step goes: the paper run taken apart.

``python benchmarks/air_breakdown.py [--rounds N]`` flies the paper scenario (SMIGC, 130 s,
history off) through the engine's compiled loop in these variants, interleaved over N rounds in
thread CPU time, and prints each against still air as the median of the per-round ratios
(``bench_air.paired_ratio``: robust to this host's cores changing speed between rounds):

* still air;
* moderate Dryden and von Kármán turbulence as shipped (the block every 2 steps);
* the same without coefficient refreshes (refresh tolerance set huge): the refreshes' share;
* the same flight with the block replaced by a replay of the outputs it recorded (a copy of 9
  numbers per update): what follows the flight itself and the gust angles, not the block;
* that replay scaled by 1e-9: the loop's code paths in real air, on a still-air trajectory;
* the same with the block called but still air (the call and the loop's air branch).

Nothing here is a goal check (``real_air_cost`` in ``run.py`` is); it is the breakdown that
``docs/air.md`` section 8 quotes.
"""

from __future__ import annotations

import argparse

import numpy as np
from numba import njit

from bench_air import fly_loop, paired_ratio
from smigc import engine as E
from smigc import sim
from smigc.air import kernels as ak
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
        _, recorded = fly_loop(sc, _record, np.concatenate([AS0, np.zeros(8000 * ak.AIR_OUT_SIZE)]))
        cases[f"{label}, as shipped"] = (sc, block_fn, AS0, None)
        cases[f"{label}, no refreshes"] = (sc, block_fn, AS0, 1e9)
        cases[f"{label}, block replayed"] = (sc, _replay, recorded[ak.S_SIZE :].copy(), None)
        cases[f"{label}, replay x 1e-9"] = (sc, _replay, recorded[ak.S_SIZE :] * 1e-9, None)
        cases[f"{label}, block call, still air"] = (sc, still_fn, AS0, None)
    for case in cases.values():
        fly_loop(*case)
    samples = {name: [] for name in cases}
    for _ in range(rounds):
        for name, case in cases.items():
            samples[name].append(fly_loop(*case)[0])
    still = samples["still air"]
    steps = paper.simulation.n_steps
    title = f"paper run, SMIGC, thread CPU ({rounds} rounds)"
    print(f"{title:44s} {'best ms':>8s} {'/ still':>8s} {'ns/step':>8s}")
    for name, ts in samples.items():
        ratio = paired_ratio(ts, still)[0]
        print(f"{name:44s} {min(ts) * 1e3:8.2f} {ratio:8.3f} {(ratio - 1.0) * min(still) / steps * 1e9:+8.0f}")


if __name__ == "__main__":
    main()
