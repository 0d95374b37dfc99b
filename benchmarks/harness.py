"""Benchmark plumbing: the section registry, the one timing harness, the result rows and the
inputs that several sections share.

A *section* is a function ``fn(ctx) -> list[Row]`` registered under a name with
:func:`register`. ``run.py`` imports the ``benchmarks/bench_*.py`` modules (each registers its
sections on import) and runs the selected ones in registration order.

The machine is shared and noisy, so every timing is the *best* (minimum) of several repeats,
with the median kept alongside as a noise indicator, and compared cases are timed round-robin
(:func:`best_of_interleaved`): a burst of load then hits them alike, and their ratios, or the
median of their per-round ratios (:func:`paired_ratio`), survive a slow or busy machine far
better than the absolute numbers.
"""

from __future__ import annotations

import gc
import os
import resource
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any


@dataclass
class Timing:
    """Seconds per call over ``repeats`` repeats (each of ``number`` calls); ``samples`` holds
    every repeat's seconds per call, in the order they were taken."""

    best: float
    median: float
    repeats: int
    number: int
    samples: tuple[float, ...] = ()


def timing_of(samples: list[float], number: int = 1) -> Timing:
    """The :class:`Timing` of per-call seconds ``samples``."""
    return Timing(min(samples), statistics.median(samples), len(samples), number, tuple(samples))


def best_of_interleaved(
    fns: dict[str, Callable[[], Any]],
    repeats: int,
    number: dict[str, int] | int = 1,
    warmup: int = 1,
    clock: Callable[[], float] = time.perf_counter,
    self_timed: bool = False,
) -> dict[str, Timing]:
    """Time each ``fn()``: ``warmup`` untimed calls each, then ``repeats`` rounds, each round
    timing every function once (``number`` calls, which may be given per function).

    ``clock`` is the wall clock by default; ``time.thread_time`` counts only this thread's CPU
    (what a single-threaded loop costs, whatever else the machine runs). With ``self_timed``
    each ``fn()`` returns the seconds to record itself (the compiled part of a call, say). The
    garbage collector is off while timing.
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
                t0 = clock()
                returned = [fn() for _ in range(nums[k])]
                elapsed = sum(returned) if self_timed else clock() - t0
                samples[k].append(elapsed / nums[k])
    finally:
        if was_enabled:
            gc.enable()
    return {k: timing_of(v, nums[k]) for k, v in samples.items()}


def best_of(fn: Callable[[], Any], repeats: int, number: int = 1, warmup: int = 1) -> Timing:
    """:func:`best_of_interleaved` for one function."""
    return best_of_interleaved({"fn": fn}, repeats, number, warmup)["fn"]


def paired_ratio(samples, reference) -> tuple[float, float, float]:
    """Median and quartiles of the per-round ratios ``samples[r] / reference[r]``.

    This host's cores change speed by up to 1.6x for seconds to minutes at a time, so the best
    of each case may come from different phases. Two cases timed in the same round run in the
    same phase, and the median of their ratios over the rounds does not depend on which
    phases the rounds met.
    """
    ratios = [a / b for a, b in zip(samples, reference, strict=True)]
    if len(ratios) < 2:
        return ratios[0], ratios[0], ratios[0]
    q = statistics.quantiles(ratios, n=4)
    return q[1], q[0], q[2]


def one_thread(fn: Callable[[], Any]) -> Callable[[], Any]:
    """``fn`` run with numba limited to one thread."""
    import numba

    def wrapped():
        threads = numba.get_num_threads()
        numba.set_num_threads(1)
        try:
            return fn()
        finally:
            numba.set_num_threads(threads)

    return wrapped


class CpuMeter:
    """Context manager: the wall time and this process's CPU time (all threads) of its block."""

    def __enter__(self):
        self._cpu0 = time.process_time()
        self._t0 = time.perf_counter()
        return self

    def __exit__(self, *exc):
        self.wall = time.perf_counter() - self._t0
        self.cpu = time.process_time() - self._cpu0
        return False

    def describe(self, threads: int) -> str:
        return f"this process used {self.cpu / (self.wall * threads):.0%} of {threads} cores"


def loadavg() -> str:
    """The load average (1, 5, 15 min) as text."""
    try:
        return " ".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:
        return "n/a"


def git(*args: str) -> str:
    """The output of ``git args`` in this checkout ("" when git cannot say)."""
    try:
        out = subprocess.run(["git", *args], cwd=Path(__file__).parent, capture_output=True, text=True, timeout=10)
        return out.stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return ""


def smigc_cmd(*args: str) -> tuple[list[str], str]:
    """The ``smigc`` command with ``args`` as a user runs it, and how it is run."""
    script = Path(sys.executable).with_name("smigc")
    if script.is_file():
        return [str(script), *args], "console script next to the interpreter"
    return [sys.executable, "-m", "smigc", *args], "python -m smigc"


def run_child(cmd: list[str], env: dict | None = None, cwd: str | None = None):
    """Run ``cmd`` to completion: (wall s, CPU s of the child and the children it waited for,
    the CompletedProcess). A failure raises, naming the command and its last output line."""
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    out = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=cwd)
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    if out.returncode != 0:
        tail = (out.stderr or out.stdout).strip().splitlines()[-1:] or ["no output"]
        raise RuntimeError(f"{' '.join(cmd[:4])} ... exited {out.returncode}: {tail[0]}")
    return wall, (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime), out


@dataclass
class Row:
    """One line of the results table: ``value`` is the headline figure (the best of the repeats
    for a timing), ``median`` the repeats' median. ``target`` is an upper bound (``value <=
    target`` passes), ``target_min`` a lower one (throughputs, speed-ups); ``ratio`` is a
    dimensionless figure measured in this same run, described by ``ratio_desc``."""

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


def engagement_s(scenario) -> float:
    """The simulated seconds of one engagement of ``scenario`` (flown to its end)."""
    return scenario.simulation.n_steps * scenario.simulation.step_s


def dispersed_members(ctx: Context, n: int) -> list:
    """The first ``n`` valid members of a ``paper-dispersed`` campaign with seed ``ctx.seed``,
    sampled once per run and extended on demand."""
    from smigc.scenario import Scenario
    from smigc.studies.dispersions import sample_member
    from smigc.studies.montecarlo import load_campaign_spec

    st = ctx.shared("dispersed", lambda: {"spec": load_campaign_spec("paper-dispersed"), "scen": [], "next": 0})
    base, disp = st["spec"]
    while len(st["scen"]) < n:
        _, s = sample_member(base, disp, ctx.seed, st["next"])
        st["next"] += 1
        if isinstance(s, Scenario):
            st["scen"].append(s)
    return st["scen"][:n]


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
