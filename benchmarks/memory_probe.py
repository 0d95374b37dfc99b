"""Resident memory of a large ``smigc.studies.batch.run`` without histories, in a fresh process.

``python benchmarks/memory_probe.py N [--seed S] [--duration-s D] [--threads T]`` flies the
first ``N`` members of the ``paper-dispersed`` campaign through :func:`smigc.studies.batch.run`
(histories off) and prints one JSON line: the wall and CPU time, and how much the process's
resident set grew while the batch ran (``peak_rss_growth_b``: the peak of VmRSS, sampled every
5 ms by a thread, minus VmRSS just before).

The members are a :class:`LazyMembers` sequence: each is sampled when the batch asks for it,
so the inputs (a validated ``Scenario`` is several kB) do not count as the batch's memory.
``--duration-s`` shortens every engagement: without histories the batch's memory does not
depend on the duration (the metrics accumulate online, the history arrays have 0 rows), so
a short flight measures the memory of a 100,000-engagement batch in the time of its packing.
"""

from __future__ import annotations

import argparse
import json
import sys
import threading
import time
from collections.abc import Sequence
from functools import lru_cache


def rss_bytes() -> int:
    """The current resident set (VmRSS) of this process, bytes (Linux; 0 elsewhere)."""
    try:
        with open("/proc/self/statm") as f:
            pages = int(f.read().split()[1])
    except (OSError, ValueError, IndexError):
        return 0
    import os

    return pages * os.sysconf("SC_PAGE_SIZE")


class RssSampler:
    """Context manager: a thread samples VmRSS every ``every_s``; ``peak - before`` is the growth."""

    def __init__(self, every_s: float = 0.005):
        self.every_s = every_s

    def __enter__(self):
        self.before = rss_bytes()
        self.peak = self.before
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()
        return self

    def _run(self):
        while not self._stop.wait(self.every_s):
            self.peak = max(self.peak, rss_bytes())

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()
        self.after = rss_bytes()
        self.peak = max(self.peak, self.after)
        self.growth = self.peak - self.before
        return False


class LazyMembers(Sequence):
    """The first ``n`` members of a campaign, sampled on access (a cache keeps one sub-batch's
    worth, ``batch.SUB_BATCH``, which :func:`smigc.studies.batch.run` indexes three times).

    Member ``i`` is the campaign's sample ``i``; an invalid sample (the dispersions can draw
    an unflyable scenario) is replaced by sample ``i + n``, ``i + 2n``, ...
    ``duration_s`` (optional) shortens every engagement.
    """

    def __init__(self, n: int, seed: int, spec: str = "paper-dispersed", duration_s: float | None = None):
        from smigc.studies.montecarlo import load_campaign_spec

        self.n = n
        self.seed = seed
        self.duration_s = duration_s
        self.base, self.dispersions = load_campaign_spec(spec)
        from smigc.studies.batch import SUB_BATCH

        self._get = lru_cache(maxsize=SUB_BATCH + 8)(self._sample)

    def __len__(self) -> int:
        return self.n

    def _sample(self, i: int):
        from smigc.scenario import Scenario
        from smigc.studies.dispersions import sample_member

        k = i
        while True:
            _, s = sample_member(self.base, self.dispersions, self.seed, k)
            if isinstance(s, Scenario):
                break
            k += self.n
        if self.duration_s is not None:
            s = s.model_copy(update={"simulation": s.simulation.model_copy(update={"duration_s": self.duration_s})})
        return s

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self._get(j) for j in range(*i.indices(self.n))]
        if i < 0:
            i += self.n
        if not 0 <= i < self.n:
            raise IndexError(i)
        return self._get(i)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("n", type=int)
    ap.add_argument("--seed", type=int, default=20240611)
    ap.add_argument("--duration-s", type=float, default=None, help="fly each engagement this long (default: 130 s)")
    ap.add_argument("--threads", type=int, default=None)
    args = ap.parse_args(argv)

    import numba

    from smigc.studies import batch

    if args.threads:
        numba.set_num_threads(args.threads)
    members = LazyMembers(args.n, args.seed, duration_s=args.duration_s)
    batch.run([members[0], members[1]])  # loads the cached compiled code
    members._get.cache_clear()
    cpu0 = time.process_time()
    with RssSampler() as rss:
        t0 = time.perf_counter()
        res = batch.run(members, histories=False)
        wall = time.perf_counter() - t0
    cpu = time.process_time() - cpu0
    flown = res.metrics["flown_s"]
    out = {"n": args.n, "threads": batch.threads(), "duration_s": args.duration_s, "wall_s": wall, "cpu_s": cpu}
    out.update(flown_s=float(flown[flown == flown].sum()), not_flown=len(res.errors), sub_batch=batch.SUB_BATCH)
    out.update(rss_before_b=rss.before, peak_rss_growth_b=rss.growth, rss_growth_after_b=rss.after - rss.before)
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
