"""A timing worker that runs in its own process against either engine.

``python benchmarks/engine_probe.py`` reads one JSON request per line on stdin and answers
one JSON line on stdout. It uses only the public API that the engine before the law
interface (``PYTHONPATH=/tmp/old/src``) and the current one share, :func:`smigc.sim.simulate`
and :func:`smigc.studies.batch.run`, so the same requests time both engines. Keeping one warm
worker per engine lets the caller interleave old and new rounds (old, new, old, new, ...)
without paying an interpreter start or a cache load per round.

Requests (``op``):

* ``hello``: versions, where ``smigc`` was imported from, numba threads;
* ``paper``: ``number`` paper runs of law ``law`` (histories off unless ``history``),
  answering the wall of each ``simulate`` call and its ``Result.wall_time_s``;
* ``batch``: ``smigc.studies.batch.run`` on the first ``n`` valid members of ``paper-dispersed``
  (seed ``seed``; ``model_error`` false drops its model-error dispersions) with ``threads``
  numba threads, answering the wall and a checksum of the
  metrics (so the caller can check that both engines flew the same engagements);
* ``quit``.
"""

from __future__ import annotations

import json
import math
import sys
import time


def _members(cache: dict, seed: int, n: int, model_error: bool = True):
    """The first ``n`` valid members; without ``model_error`` the campaign's ``model.*``
    dispersions are left out (the chaser flies the nominal model, the law's)."""
    from smigc.scenario import Scenario
    from smigc.studies.dispersions import sample_member
    from smigc.studies.montecarlo import load_campaign_spec

    def spec():
        base, disp = load_campaign_spec("paper-dispersed")
        return base, disp if model_error else tuple(d for d in disp if not d.path.startswith("model."))

    st = cache.setdefault((seed, model_error), {"spec": spec(), "scen": [], "next": 0})
    base, disp = st["spec"]
    while len(st["scen"]) < n:
        _, s = sample_member(base, disp, seed, st["next"])
        st["next"] += 1
        if isinstance(s, Scenario):
            st["scen"].append(s)
    return st["scen"][:n]


def main() -> int:
    import numba

    import smigc
    from smigc.scenario import load_scenario
    from smigc.sim import simulate
    from smigc.studies import batch

    paper = load_scenario("paper")
    scenarios: dict[str, object] = {}
    members: dict = {}
    out = sys.stdout
    for line in sys.stdin:
        req = json.loads(line)
        op = req["op"]
        if op == "quit":
            break
        if op == "hello":
            ans = {"smigc": smigc.__file__, "numba": numba.__version__, "threads": numba.get_num_threads()}
        elif op == "paper":
            law = req["law"]
            if law not in scenarios:
                scenarios[law] = paper.with_controller(law) if ":" not in law else paper
            sc = scenarios[law]
            args = (law,) if ":" in law else ()
            walls, loops = [], []
            for _ in range(int(req.get("number", 1))):
                t0 = time.perf_counter()
                r = simulate(sc, *args, record_history=bool(req.get("history", False)))
                walls.append(time.perf_counter() - t0)
                loops.append(r.wall_time_s)
            ans = {
                "walls": walls,
                "loops": loops,
                "status": str(r.status),
                "final_range_m": r.metrics["final_range_m"],
                "flown_s": r.metrics["flown_s"],
                "sim_s": sc.simulation.n_steps * sc.simulation.step_s,
            }
        elif op == "batch":
            scen = _members(members, int(req["seed"]), int(req["n"]), bool(req.get("model_error", True)))
            saved = numba.get_num_threads()
            numba.set_num_threads(int(req.get("threads", saved)))
            try:
                t0 = time.perf_counter()
                res = batch.run(scen)
                wall = time.perf_counter() - t0
                used = numba.get_num_threads()
            finally:
                numba.set_num_threads(saved)
            fr = [float(v) for v in res.metrics["final_range_m"]]
            ans = {
                "wall": wall,
                "threads": used,
                "eng_s": float(sum(s.simulation.n_steps * s.simulation.step_s for s in scen)),
                "flown_s": float(sum(v for v in res.metrics["flown_s"] if math.isfinite(v))),
                "final_range_m": fr,
                "completed": int(sum(1 for v in res.status if int(v) == 0)),
            }
        else:
            ans = {"error": f"unknown op {op!r}"}
        out.write(json.dumps(ans) + "\n")
        out.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
