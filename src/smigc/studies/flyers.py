"""Where a study's generations fly: this process's threads, or Dask workers.

A generation is every candidate law on every member (law-major order). Locally it is one
:func:`smigc.studies.batch.run`; on Dask (``--workers W`` or ``--scheduler ADDRESS``, the
machinery of Monte Carlo) the candidates are split into one group per worker thread, and each
worker draws the members itself from the campaign (once per process) and flies its group on
them, so only parameter tables and metrics cross the network.
"""

from __future__ import annotations

import hashlib
import json
import time

import numpy as np

from smigc.laws.interface import Law
from smigc.studies.dispersions import Dispersion, sample_member, stream_seed

VALIDATION_STREAM = 0x76616C
"""Validation members are drawn from the campaign seed mixed with this constant ("val"), a
stream disjoint from the training members' (which use the campaign seed alone)."""
_MEMBERS: dict[str, list] = {}
"""A worker's members, by campaign key: drawn once per process."""


def draw_members(base, dispersions: tuple[Dispersion, ...], seed: int, n: int, *, validation: bool = False) -> list:
    """``n`` members of the campaign (scenarios, in index order), training or validation stream;
    members whose sampled values make an invalid scenario are left out (see :func:`tune`)."""
    stream = stream_seed(seed, VALIDATION_STREAM) if validation else seed
    out = []
    for i in range(n):
        _, scenario = sample_member(base, dispersions, stream, i)
        if not isinstance(scenario, str):
            out.append(scenario)
    return out


def fly(members: list, laws: list[Law]) -> tuple[np.ndarray, dict[str, np.ndarray], float]:
    """Fly every law on every member as one batch: (status, metrics, wall s), law-major order."""
    from smigc.studies import batch

    scenarios = [m for _ in laws for m in members]
    controllers = [law for law in laws for _ in members]
    result = batch.run(scenarios, controller=controllers)
    return result.status, result.metrics, result.wall_time_s


def split_by_law(status, metrics, n_members: int, n_laws: int):
    """A generation's batch cut back into one (status, metrics) per law."""
    for j in range(n_laws):
        sl = slice(j * n_members, (j + 1) * n_members)
        yield status[sl], {name: values[sl] for name, values in metrics.items()}


def fly_on_worker(key: str, campaign: dict, seed: int, n: int, law_spec: str, tables: list[dict], threads):
    """A Dask task: the laws of ``tables`` on the campaign's first ``n`` members (seed ``seed``)."""
    import numba

    from smigc.laws.registry import law_class
    from smigc.scenario import scenario_from_dict
    from smigc.studies.dispersions import parse_dispersions

    if threads:
        numba.set_num_threads(threads)
    if key not in _MEMBERS:
        base = scenario_from_dict(campaign["base"], source="the study's campaign")
        dispersions = parse_dispersions(campaign["dispersions"], source="the study's campaign")
        _MEMBERS[key] = draw_members(base, dispersions, seed, n)
    cls = law_class(law_spec)
    return fly(_MEMBERS[key], [cls(table) for table in tables])


class DaskFlyer:
    """Fly generations on a Dask client's workers (see the module docstring)."""

    def __init__(self, client, campaign: dict, seed: int, n_members: int, law_spec: str, threads):
        self.client = client
        self.campaign = campaign
        self.seed, self.n_members, self.law_spec, self.threads = seed, n_members, law_spec, threads
        text = json.dumps(campaign, sort_keys=True)
        self.key = hashlib.sha256(f"{text}|{seed}|{n_members}".encode()).hexdigest()[:16]
        self.tasks = max(1, sum(client.nthreads().values()))

    def __call__(self, laws: list[Law]):
        start = time.perf_counter()
        tables = [law.params.model_dump(mode="python") for law in laws]
        size = -(-len(tables) // min(self.tasks, len(tables)))
        groups = [tables[i : i + size] for i in range(0, len(tables), size)]
        futures = [
            self.client.submit(
                fly_on_worker,
                self.key,
                self.campaign,
                self.seed,
                self.n_members,
                self.law_spec,
                group,
                self.threads,
                pure=False,
                retries=2,
            )
            for group in groups
        ]
        parts = self.client.gather(futures)
        status = np.concatenate([p[0] for p in parts])
        metrics = {name: np.concatenate([p[1][name] for p in parts]) for name in parts[0][1]}
        return status, metrics, time.perf_counter() - start
