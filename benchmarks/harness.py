"""Benchmark plumbing: the section registry, timing helpers and the result rows.

A *section* is a function ``fn(ctx) -> list[Row]`` registered under a name with
:func:`register`. ``run.py`` imports every ``benchmarks/bench_*.py`` module (which registers
its sections on import) and runs the selected ones in registration order. To add a section,
write a function in a ``bench_*.py`` module and decorate it with ``@register("name")``.

The machine is shared and noisy, so every timing is the *best* (minimum) of several repeats,
with the median kept alongside as a noise indicator. Comparisons are reported as ratios of
figures measured in the same run, which survive a slow or busy machine far better than the
absolute numbers.
"""

from __future__ import annotations

import gc
import statistics
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any


@dataclass
class Timing:
    """Seconds per call over ``repeats`` repeats (each of ``number`` calls)."""

    best: float
    median: float
    repeats: int
    number: int

    @property
    def spread(self) -> float:
        """median / best - 1: how noisy the repeats were."""
        return self.median / self.best - 1.0 if self.best > 0 else float("nan")


def best_of(fn: Callable[[], Any], repeats: int, number: int = 1, warmup: int = 1) -> Timing:
    """Time ``fn()``: ``warmup`` untimed calls, then ``repeats`` timings of ``number`` calls.

    The garbage collector is off while timing. Returns seconds per call.
    """
    for _ in range(warmup):
        fn()
    samples = []
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        for _ in range(repeats):
            t0 = time.perf_counter()
            for _ in range(number):
                fn()
            samples.append((time.perf_counter() - t0) / number)
    finally:
        if was_enabled:
            gc.enable()
    return Timing(best=min(samples), median=statistics.median(samples), repeats=repeats, number=number)


def best_of_interleaved(
    fns: dict[str, Callable[[], Any]], repeats: int, number: dict[str, int] | int = 1, warmup: int = 1
) -> dict[str, Timing]:
    """Like :func:`best_of` for several functions, their repeats taken round-robin.

    On a shared machine a burst of load then hits all the compared functions alike, so
    the ratios of their best times stay meaningful. ``number`` may be given per function.
    """
    nums = {k: number[k] if isinstance(number, dict) else number for k in fns}
    for fn in fns.values():
        for _ in range(warmup):
            fn()
    samples: dict[str, list[float]] = {k: [] for k in fns}
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        for _ in range(repeats):
            for k, fn in fns.items():
                n = nums[k]
                t0 = time.perf_counter()
                for _ in range(n):
                    fn()
                samples[k].append((time.perf_counter() - t0) / n)
    finally:
        if was_enabled:
            gc.enable()
    return {
        k: Timing(best=min(v), median=statistics.median(v), repeats=repeats, number=nums[k]) for k, v in samples.items()
    }


@dataclass
class Row:
    """One line of the results table.

    ``value`` is the headline figure (the best of the repeats for a timing); ``median`` the
    median of the repeats when it is a timing. ``target`` is an upper bound (``value <=
    target`` passes) when given, ``target_min`` a lower bound (``value >= target_min``, for
    throughputs and speed-ups). ``ratio`` is a dimensionless figure measured in this same
    run, described by ``ratio_desc`` (for example ``"numpy / numba batch"``).
    """

    section: str
    metric: str
    value: float
    unit: str
    median: float | None = None
    repeats: int | None = None
    target: float | None = None
    ratio: float | None = None
    ratio_desc: str = ""
    note: str = ""
    extra: dict = field(default_factory=dict)
    target_min: float | None = None

    @property
    def passed(self) -> bool | None:
        if self.target is None and self.target_min is None:
            return None
        ok = True
        if self.target is not None:
            ok = ok and self.value <= self.target
        if self.target_min is not None:
            ok = ok and self.value >= self.target_min
        return bool(ok)

    def to_dict(self) -> dict:
        d = asdict(self)
        d["passed"] = self.passed
        return d


def timing_row(section: str, metric: str, t: Timing, scale: float, unit: str, **kw) -> Row:
    """A :class:`Row` from a :class:`Timing`, seconds multiplied by ``scale`` into ``unit``."""
    return Row(section, metric, t.best * scale, unit, median=t.median * scale, repeats=t.repeats, **kw)


@dataclass
class Context:
    """What a section gets: the run options and a per-run cache shared between sections."""

    quick: bool = False
    seed: int = 20240611
    cache: dict = field(default_factory=dict)
    max_n: int | None = None
    """``--max-n``: the largest batch the throughput sections may fly (None: no cap)."""

    def pick(self, full, quick):
        """``quick`` in a ``--quick`` run, else ``full``."""
        return quick if self.quick else full

    def cap(self, sizes):
        """The batch sizes ``sizes`` (an int or a list) that ``--max-n`` allows."""
        if isinstance(sizes, int):
            return sizes if self.max_n is None else min(sizes, self.max_n)
        return [n for n in sizes if self.max_n is None or n <= self.max_n]

    def shared(self, key: str, factory: Callable[[], Any]):
        """A value computed once per run (for example the random test states)."""
        if key not in self.cache:
            self.cache[key] = factory()
        return self.cache[key]


@dataclass
class Section:
    name: str
    fn: Callable[[Context], list[Row]]
    description: str


SECTIONS: dict[str, Section] = {}


def register(name: str, description: str = ""):
    """Decorator: register ``fn(ctx) -> list[Row]`` as benchmark section ``name``."""

    def deco(fn):
        if name in SECTIONS:
            raise ValueError(f"benchmark section {name!r} registered twice")
        SECTIONS[name] = Section(name, fn, description or (fn.__doc__ or "").strip().splitlines()[0])
        return fn

    return deco
