"""Compiling the loop once per process (or loading it from numba's cache), thread-safely, with the
user told: the first run on a machine compiles the engagement loop and each law's step; numba
caches them, so later runs only load them. The Python API says so once through a warning
(:func:`ensure_compiled`); the command line shows a timer (:func:`compile_with_progress`)."""

from __future__ import annotations

import sys
import threading
import time
from collections.abc import Iterable
from typing import TYPE_CHECKING

import numpy as np

from smigc.engine.loop import AIR_SIGNATURE, ROWS_SIGNATURE, RUN_SIGNATURE, run_rows, run_steps, still_air

if TYPE_CHECKING:
    from smigc.laws.interface import Law

_LOADED: set = set()

_LOCK = threading.Lock()


def load_once(dispatcher, signature):
    """``dispatcher`` compiled once for ``signature`` (from numba's cache after the first time),
    then closed to other signatures. Thread-safe: threads that ask at once wait for the one
    that loads it (two loading one loop at once race in numba's ``disable_compile``)."""
    if id(dispatcher) not in _LOADED:
        with _LOCK:
            if id(dispatcher) not in _LOADED:
                dispatcher.compile(signature)
                dispatcher.disable_compile()
                _LOADED.add(id(dispatcher))
    return dispatcher


def is_loaded(dispatcher) -> bool:
    """True when :func:`load_once` has loaded ``dispatcher`` in this process."""
    return id(dispatcher) in _LOADED


def kernel():
    """:func:`run_steps` compiled once for :data:`RUN_SIGNATURE` (:func:`load_once`)."""
    return load_once(run_steps, RUN_SIGNATURE)


def rows_kernel():
    """:func:`run_rows` compiled once for :data:`ROWS_SIGNATURE` (:func:`load_once`)."""
    return load_once(run_rows, ROWS_SIGNATURE)


_AIR_READY: dict = {}


def air_kernel(air_on: bool):
    """The disturbance block to fly: :func:`still_air`, or the air model compiled for
    :data:`AIR_SIGNATURE` (compiled or loaded only when a run needs it)."""
    with _LOCK:
        return _air_kernel(air_on)


def _air_kernel(air_on: bool):
    if air_on not in _AIR_READY:
        if air_on:
            from smigc.air.kernels import air_block as fn
        else:
            fn = still_air
        fn.compile(AIR_SIGNATURE)
        _AIR_READY[air_on] = fn
    return _AIR_READY[air_on]


def is_compiled() -> bool:
    """True when this process has the loop compiled or loaded (so a call will not compile)."""
    return is_loaded(run_steps)


_COMPILE_NOTICE_GIVEN = False


def ensure_compiled(law: Law, *, notify: bool = True, batch: bool = False) -> None:
    """Compile (or load from numba's cache) the loop and ``law``'s step before timing a run,
    and with ``batch`` the batch's wrapper of the same loop (:func:`smigc.engine.run_rows`).

    The first time this process compiles anything it says so once, through the
    ``smigc`` logger and a warning, because a cold compile takes minutes.
    """
    global _COMPILE_NOTICE_GIVEN
    if notify and not _COMPILE_NOTICE_GIVEN and not is_compiled():
        _COMPILE_NOTICE_GIVEN = True
        if not loop_is_cached():
            import logging
            import warnings

            text = (
                "smigc is compiling its engagement loop (first run on this machine, about half a minute on 2 cores); "
                "numba caches it, so later runs start in about a second"
            )
            logging.getLogger("smigc").warning(text)
            warnings.warn(text, stacklevel=3)
    kernel()
    if batch:
        rows_kernel()
    type(law).compiled_step()


def loop_is_cached() -> bool:
    """True when numba's cache holds an up-to-date engagement loop (a run will load, not compile, it)."""
    return is_compiled() or _in_cache(run_steps)


def batch_is_cached() -> bool:
    """True when numba's cache holds an up-to-date batch wrapper of the loop (:func:`smigc.engine.run_rows`)."""
    return is_loaded(run_rows) or _in_cache(run_rows)


def _in_cache(dispatcher) -> bool:
    """True when numba's cache index for ``dispatcher`` has an entry."""
    try:
        return bool(dispatcher._cache._cache_file._load_index())
    except Exception:  # numba's internals changed: assume a compile
        return False


def packing_kernels() -> None:
    """Compile (or load) what packing a scenario and starting a flight compile: the chaser's
    trim, the metrics' start and the still-air block. Inside the timer, so that the first
    flight after it does not compile them (about 6 s from a cold cache)."""
    from smigc.engine.accumulate import init_metrics
    from smigc.engine.layout import M_SIZE
    from smigc.f16.trim import trim_level

    trim_level(150.0, 3000.0)
    init_metrics(np.zeros(M_SIZE))
    air_kernel(False)


def compile_with_progress(laws: Iterable, stream=None, *, air: bool = False, batch: bool = False) -> float:
    """Compile or load the loop and the laws' steps; returns the seconds it took.

    On a TTY a timer counts while it works (from the first second on); elsewhere a
    line says that it compiles and another how long it took, when it took over a second.
    """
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
            air_kernel(True)
        packing_kernels()
    finally:
        done.set()
        if timer is not None:
            timer.join()
    elapsed = time.perf_counter() - start
    if elapsed > 1.0 and (cold or tty):
        end = "\r" if tty else ""
        print(f"{end}smigc: kernels ready in {elapsed:.0f} s" + " " * 40, file=stream, flush=True)
    return elapsed
