"""Benchmark sections for the Stevens & Lewis F-16 derivative (``smigc.f16``).

* ``derivative_ns``: one :func:`smigc.f16.kernels.xdot` inside compiled code, ns/eval.
* ``batch_100k``: :func:`smigc.f16.stevens_lewis_xdot` on 100,000 random valid states, its
  compiled batch kernel alone, and a pure-numpy evaluation written independently from the data
  README (``numpy_f16.py``), checked against the kernel and timed against it.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import njit

from harness import Context, Row, best_of_interleaved, one_thread, register, timing_row
from numpy_f16 import NumpyF16
from smigc.f16 import kernels, stevens_lewis_xdot
from smigc.f16.tables import packed_tables

N_BATCH = 100_000
XCG = 0.35

# Textbook check case (data README 11.8): exercises every table and term.
CHECK_X = np.array([500.0, 0.5, -0.2, -1.0, 1.0, -1.0, 0.7, -0.8, 0.9, 1000.0, 900.0, 10000.0, 90.0])
CHECK_U = np.array([0.9, 20.0, -15.0, -20.0])
CHECK_XCG = 0.4

# Ranges of the random valid states, textbook units (README section 1 tables).
STATE_LO = np.array([300.0, -0.1, -0.3, -math.pi, -1.3, -math.pi, -1.0, -1.0, -1.0, -1e4, -1e4, 0.0, 0.0])
STATE_HI = np.array([900.0, 0.6, 0.3, math.pi, 1.3, math.pi, 1.0, 1.0, 1.0, 1e4, 1e4, 45_000.0, 100.0])
CONTROL_LO = np.array([0.0, -25.0, -21.5, -30.0])
CONTROL_HI = np.array([1.0, 25.0, 21.5, 30.0])


def random_states(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """``n`` uniformly random valid states (n, 13) and controls (n, 4), C-contiguous."""
    rng = np.random.default_rng(seed)
    X = rng.uniform(STATE_LO, STATE_HI, size=(n, 13))
    U = rng.uniform(CONTROL_LO, CONTROL_HI, size=(n, 4))
    return np.ascontiguousarray(X), np.ascontiguousarray(U)


# --------------------------------------------------------------------------------------
# derivative_ns: compiled loops around kernels.xdot
# --------------------------------------------------------------------------------------

# Per-entry perturbation amplitudes for the sweep loop. Alpha moves the most (0.01 rad, within
# one table cell at the check case's 28.6 deg); the other inputs move by tiny amounts so that
# no part of the derivative (air data, thrust look-up, Euler-angle trig, ...) is
# loop-invariant and could be hoisted out of the loop by LLVM.
SWEEP_DX = np.array([1.0, 0.01, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 0.0, 0.0, 10.0, 1e-2])
SWEEP_STEPS = 1024


@njit(cache=False)
def xdot_sweep(x0, dx, u, xcg, T, m):
    """``m`` kernels.xdot calls at x0 + s*dx, s sweeping 0..1; every entry of every derivative
    goes into the returned checksum, so nothing is dead."""
    x = x0.copy()
    xd = np.zeros(13)
    acc = 0.0
    for i in range(m):
        s = (i & (SWEEP_STEPS - 1)) * (1.0 / (SWEEP_STEPS - 1))
        for j in range(13):
            x[j] = x0[j] + s * dx[j]
        kernels.xdot(x, u, xcg, T, xd)
        for j in range(13):
            acc += xd[j]
    return acc


@register("derivative_ns", "ns per kernels.xdot call inside an njit loop (target <= 150 ns)")
def derivative_ns(ctx: Context) -> list[Row]:
    sec = "derivative_ns"
    T = packed_tables()
    m = ctx.pick(2_000_000, 200_000)

    # Checksum sanity (also compiles): the compiled loop really computes the derivative.
    xd = np.empty(13)
    kernels.xdot(CHECK_X.copy(), CHECK_U, CHECK_XCG, T, xd)
    loop_mean = xdot_sweep(CHECK_X, SWEEP_DX * 0.0, CHECK_U, CHECK_XCG, T, 10) / 10
    if not math.isclose(float(xd.sum()), loop_mean, rel_tol=1e-12):
        raise RuntimeError(f"sweep loop checksum {loop_mean} != {xd.sum()}")

    t = best_of_interleaved({"sweep": lambda: xdot_sweep(CHECK_X, SWEEP_DX, CHECK_U, CHECK_XCG, T, m)}, ctx.pick(7, 3))
    ns = 1e9 / m
    sweep_ns = t["sweep"].best * ns
    return [
        timing_row(
            sec,
            "xdot, check-case state swept (alpha +0..0.01 rad, all inputs perturbed)",
            t["sweep"],
            ns,
            "ns/eval",
            target=150.0,
            ratio=sweep_ns / 150.0,
            ratio_desc="/ target",
            note=f"M = {m:.0e} evals per repeat, 1 thread, loop overhead included",
        ),
    ]


# --------------------------------------------------------------------------------------
# batch_100k: the Python front, its compiled batch kernel and an independent numpy evaluation
# --------------------------------------------------------------------------------------

REL_TOL = 1e-9
STATE_SYMBOLS = ("VT", "alpha", "beta", "phi", "theta", "psi", "p", "q", "r", "north", "east", "alt", "power")


def relative_error(a: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """Elementwise |a - ref| / |ref|, the denominator floored at 1e-12 of the column's max
    magnitude (so an exact zero in ``ref`` does not divide by zero)."""
    floor = 1e-12 * np.abs(ref).max(axis=0)
    return np.abs(a - ref) / np.maximum(np.abs(ref), np.maximum(floor, np.finfo(float).tiny))


@register("batch_100k", "stevens_lewis_xdot on 100k states (target <= 15 ms); the numpy reference against it")
def batch_100k(ctx: Context) -> list[Row]:
    sec = "batch_100k"
    X, U = random_states(N_BATCH, ctx.seed)
    T = packed_tables()
    ref = NumpyF16("textbook")
    out = np.empty_like(X)
    threads = numba.get_num_threads()

    def kernel():
        kernels.xdot_batch(X, U, XCG, T, out)

    kernel()
    rel = relative_error(ref.xdot(X, U, XCG), out)
    worst_col = int(np.unravel_index(rel.argmax(), rel.shape)[1])
    check = stevens_lewis_xdot(CHECK_X, CHECK_U, xcg=CHECK_XCG)
    check_rel = float(relative_error(ref.xdot(CHECK_X[None], CHECK_U[None], CHECK_XCG), check[None]).max())
    t = best_of_interleaved(
        {
            "front": lambda: stevens_lewis_xdot(X, U, xcg=XCG),
            "kernel": kernel,
            "serial": one_thread(kernel),
            "numpy": lambda: ref.xdot(X, U, XCG),
        },
        ctx.pick(10, 3),
        warmup=2,
    )
    front, kern = t["front"].best, t["kernel"].best
    return [
        timing_row(
            sec,
            f"stevens_lewis_xdot(X, U), N = {N_BATCH:,} random valid states",
            t["front"],
            1e3,
            "ms/call",
            target=15.0,
            ratio=front / kern,
            ratio_desc="/ kernel alone",
            note=f"{front * 1e9 / N_BATCH:.0f} ns/row: validation + output + kernels.xdot_batch ({threads} "
            f"numba threads, {kern * 1e3:.2f} ms alone with the output preallocated; 1 thread "
            f"{t['serial'].best * 1e3:.2f} ms)",
        ),
        timing_row(
            sec,
            f"NumpyF16.xdot(X, U) (numpy_f16.py, pure numpy), N = {N_BATCH:,}",
            t["numpy"],
            1e3,
            "ms/call",
            ratio=t["numpy"].best / kern,
            ratio_desc=f"numpy / numba batch ({threads} threads)",
            note=f"{t['numpy'].best * 1e9 / N_BATCH:.0f} ns/row; numpy / 1-thread numba "
            f"{t['numpy'].best / t['serial'].best:.2f}",
        ),
        Row(
            sec,
            f"  max relative difference numpy vs kernel, {N_BATCH:,} random states",
            float(rel.max()),
            "rel",
            target=REL_TOL,
            note=f"worst entry: d{STATE_SYMBOLS[worst_col]}/dt; textbook check case {check_rel:.1e}",
            extra={"per_state_max_rel": {n: float(v) for n, v in zip(STATE_SYMBOLS, rel.max(axis=0), strict=True)}},
        ),
    ]
