"""Hand-written numerics of the engine: short series for the small angle changes within an RK4
step, in plain arithmetic (docs/throughput.md says what each buys).

Compile recipes: :data:`FASTMATH` is the only fast-math flag any kernel takes; :data:`INLINE` is
how a kernel the step calls is compiled and inlined.
"""

from __future__ import annotations

import math

from numba import njit

_CACHE = True
# Only "nsz": results must not depend on how a kernel was inlined or whether its callees came
# from numba's cache, so that a batch member reproduces the same engagement flown alone and a
# seed the same flight on every machine, bit for bit. "reassoc"/"contract" reorder or fuse
# arithmetic; "arcp" turned divisions into reciprocal products only where inlining exposed
# them (a run that compiled the kernels differed from later runs loading them, at 1e-16
# growing to 1e-10 over 130 s); "afn" bought nothing. Divisions by constants are written as
# products by the constant's reciprocal instead.
FASTMATH = {"nsz"}
_FASTMATH = FASTMATH

INLINE = {"forceinline": True, "_nrt": False}
"""The compile recipe of a kernel the step calls (``@njit(cache=True, **INLINE)``): compiled and
typed on its own, then inlined by LLVM into its caller (``forceinline``), and without numba's
reference counting, like the loop (``_nrt=False``: the views it takes of its arguments cost no
atomic increments, since every array it touches outlives the call; it cannot allocate).

0.7.0 inlined these kernels in numba's own IR (``inline="always"``), which copies the callee's
IR, and its whole variable scope once per block, at every call site of every level: 89 s of the
loop's 91-s cold compile. Inlined by LLVM the loop compiles in about 18 s, runs 3-10 % faster and
gives the same bits (docs/throughput.md). A kernel that returns a view of an argument still
needs numba's inlining (numba cannot return such a view from a call)."""


@njit(cache=_CACHE, fastmath=_FASTMATH, **INLINE)
def sincos(x):
    """(sin x, cos x), libm's: one name, so that every part of the step (the observation, the
    plant, the laws' inversions) takes a state's sines and cosines from the same function.

    0.5 to 0.7.0 computed them in plain arithmetic (fdlibm's kernels, within 1 ulp), and
    ``atan2`` likewise, for the lane engine of 0.5, which vectorised them. In the one engine
    they did not pay: libm's are as fast in a paired A/B (docs/throughput.md section 3)."""
    return math.sin(x), math.cos(x)


SMALL_ANGLE_RAD = 0.125
"""Largest increment :func:`shifted_trig` takes by its series (beyond it, libm at the angle)."""
_INV_FACT11 = 1.0 / 39916800.0
_INV_FACT12 = 1.0 / 479001600.0
"""1/11! and 1/12!: the series' last terms as products (a division by a constant stays a
division without "arcp", see ``_FASTMATH``)."""


@njit(cache=_CACHE, fastmath=_FASTMATH, **INLINE)
def small_sincos(d):
    """sin d, cos d for |d| <= 1/8 from their Taylor series through d^11 and d^12: the first
    term left out is below 1e-21, far under round-off."""
    d2 = d * d
    sd = d * (
        1.0 + d2 * (-1.0 / 6.0 + d2 * (1.0 / 120.0 + d2 * (-1.0 / 5040.0 + d2 * (1.0 / 362880.0 - d2 * _INV_FACT11))))
    )
    cd = 1.0 + d2 * (
        -0.5
        + d2 * (1.0 / 24.0 + d2 * (-1.0 / 720.0 + d2 * (1.0 / 40320.0 + d2 * (-1.0 / 3628800.0 + d2 * _INV_FACT12))))
    )
    return sd, cd


@njit(cache=_CACHE, fastmath=_FASTMATH, **INLINE)
def shifted_trig(s0, c0, a0, a):
    """sin a, cos a from sin a0, cos a0 by the angle-addition formulas, the increment's sine
    and cosine by series (within 2 ulp of libm); libm at ``a`` when |a - a0| > 1/8."""
    s, c, beyond = shifted_trig_series(s0, c0, a0, a)
    if beyond:
        return math.sin(a), math.cos(a)
    return s, c


@njit(cache=_CACHE, fastmath=_FASTMATH, **INLINE)
def shifted_trig_series(s0, c0, a0, a):
    """(sin a, cos a by :func:`shifted_trig`'s series, whether |a - a0| is beyond its range):
    the branch-free part."""
    d = a - a0
    sd, cd = small_sincos(d)
    return s0 * cd + c0 * sd, c0 * cd - s0 * sd, abs(d) > SMALL_ANGLE_RAD


SMALL_TAN = 0.0625
"""Largest |tan| of a gust's angle change that :func:`_small_atan` takes by its series."""


@njit(cache=_CACHE, fastmath=_FASTMATH, **INLINE)
def _small_atan(t):
    """atan t for |t| <= 1/16 from its Taylor series through t^15: the first term left out,
    t^17 / 17, is below 2e-19 |t| (under half an ulp)."""
    t2 = t * t
    return t * (
        1.0
        + t2
        * (
            -1.0 / 3.0
            + t2
            * (1.0 / 5.0 + t2 * (-1.0 / 7.0 + t2 * (1.0 / 9.0 + t2 * (-1.0 / 11.0 + t2 * (1.0 / 13.0 - t2 / 15.0)))))
        )
    )


@njit(cache=_CACHE, fastmath=_FASTMATH, **INLINE)
def angle_change(y, x):
    """atan2(y, x) for the small angle between two directions (x > 0 when it is small): the
    series for |y| <= x / 16, libm beyond."""
    if x > 0.0 and abs(y) <= SMALL_TAN * x:
        return _small_atan(y / x)
    return math.atan2(y, x)
