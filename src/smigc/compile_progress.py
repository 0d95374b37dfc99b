"""Compiling the kernels with the user told: elapsed time on a TTY, one line each way otherwise.

The first run on a machine compiles the engagement loop (about a minute on 2 cores) and each
law's step (seconds); numba caches them, so later runs only load them. The Python API says
so once through a warning (:func:`smigc.sim.ensure_compiled`); the command line shows a timer.
"""

from __future__ import annotations

import sys
import threading
import time
from collections.abc import Iterable


def loop_is_cached() -> bool:
    """True when numba's cache holds an up-to-date engagement loop (a run will load, not compile, it)."""
    from smigc import engine as E

    return E.is_compiled() or _in_cache(E.run_steps)


def batch_is_cached() -> bool:
    """True when numba's cache holds an up-to-date batch wrapper of the loop (:func:`smigc.engine.run_rows`)."""
    from smigc import engine as E

    return E.is_loaded(E.run_rows) or _in_cache(E.run_rows)


def _in_cache(dispatcher) -> bool:
    """True when numba's cache index for ``dispatcher`` has an entry."""
    try:
        return bool(dispatcher._cache._cache_file._load_index())
    except Exception:  # numba's internals changed: assume a compile
        return False


def compile_with_progress(laws: Iterable, stream=None, *, air: bool = False, batch: bool = False) -> float:
    """Compile or load the loop and the laws' steps; returns the seconds it took.

    On a TTY a timer counts while it works (from the first second on); elsewhere a
    line says that it compiles and another how long it took, when it took over a second.
    """
    from smigc.sim import ensure_compiled

    stream = sys.stderr if stream is None else stream
    laws = list(laws)
    tty = hasattr(stream, "isatty") and stream.isatty()
    cold = not loop_is_cached() or (batch and not batch_is_cached())
    done = threading.Event()
    start = time.perf_counter()
    what = "compiling the engagement loop (first run on this machine; numba caches it)" if cold else "loading kernels"

    def tick() -> None:
        if done.wait(1.0):
            return
        while not done.is_set():
            stream.write(f"\rsmigc: {what}... {time.perf_counter() - start:5.0f} s")
            stream.flush()
            done.wait(0.5)

    timer = threading.Thread(target=tick, daemon=True) if tty else None
    if timer is not None:
        timer.start()
    elif cold:
        print(f"smigc: {what}...", file=stream, flush=True)
    try:
        for law in laws:
            ensure_compiled(law, notify=False, batch=batch)
        if air:
            from smigc import engine

            engine.air_kernel(True)
    finally:
        done.set()
        if timer is not None:
            timer.join()
    elapsed = time.perf_counter() - start
    if elapsed > 1.0 and (cold or tty):
        end = "\r" if tty else ""
        print(f"{end}smigc: kernels ready in {elapsed:.0f} s" + " " * 40, file=stream, flush=True)
    return elapsed
