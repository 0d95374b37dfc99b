"""Hand-written numerics of the engine: sines and cosines, atan2, and short series for the small
angle changes within an RK4 step, in plain arithmetic (docs/throughput.md says what each buys).

Compile recipe: :data:`FASTMATH` is the only fast-math flag any kernel takes.
"""

from __future__ import annotations

import math

import numpy as np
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
loop's 91-s cold compile. Inlined by LLVM the loop compiles in about 19 s, runs 5-8 % faster and
gives the same bits (docs/throughput.md). A kernel that returns a view of an argument still
needs numba's inlining (numba cannot return such a view from a call)."""

_INV_PIO2 = 6.36619772367581382433e-01
_PIO2_1 = 1.57079632673412561417e00
_PIO2_2 = 6.07710050630396597660e-11
_PIO2_2T = 2.02226624879595063154e-21
"""2/pi, and pi/2 in 33-bit parts (pi/2 = _PIO2_1 + _PIO2_2 + _PIO2_2T to 118 bits) for
:func:`sincos`'s reduction: n times a part is exact for |n| < 2^20."""
_S1, _S2, _S3 = -1.66666666666666324348e-01, 8.33333333332248946124e-03, -1.98412698298579493134e-04
_S4, _S5, _S6 = 2.75573137070700676789e-06, -2.50507602534068634195e-08, 1.58969099521155010221e-10
_C1, _C2, _C3 = 4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05
_C4, _C5, _C6 = -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11
"""The minimax polynomials of sin and cos on [-pi/4, pi/4] (fdlibm, Sun Microsystems 1993),
error below 2^-58 of the result."""


@njit(cache=_CACHE, fastmath=_FASTMATH, **INLINE)
def sincos(x):
    """(sin x, cos x) in plain arithmetic: within 1 ulp (libm's are within 0.5; 3 % of the
    results differ from glibc's, by one ulp), for |x| up to 2^19 pi/2 (8e5 rad).

    Written without a call or a branch (the quadrant is a select), for the lane-block engine
    of 0.5, which vectorised it (docs/throughput.md). The reduction is Cody
    and Waite's, x = n pi/2 + y with y in two doubles (y0 + y1) from a 118-bit pi/2, then
    fdlibm's kernels on |y| <= pi/4 and the quadrant n mod 4 picks and signs them.
    """
    fn = np.floor(x * _INV_PIO2 + 0.5)
    r = x - fn * _PIO2_1
    t = r
    w2 = fn * _PIO2_2
    r = t - w2
    w = fn * _PIO2_2T - ((t - r) - w2)
    y0 = r - w
    y1 = (r - y0) - w
    z = y0 * y0
    zz = z * z
    rs = _S2 + z * (_S3 + z * _S4) + z * zz * (_S5 + z * _S6)
    v = z * y0
    ks = y0 - ((z * (0.5 * y1 - v * rs) - y1) - v * _S1)
    rc = z * (_C1 + z * (_C2 + z * _C3)) + zz * zz * (_C4 + z * (_C5 + z * _C6))
    hz = 0.5 * z
    one_hz = 1.0 - hz
    kc = one_hz + (((1.0 - one_hz) - hz) + (z * rc - y0 * y1))
    q = np.int64(fn) & 3
    s = kc if q & 1 else ks
    c = ks if q & 1 else kc
    s = -s if q & 2 else s
    c = -c if (q + 1) & 2 else c
    return s, c


_ATAN_HI = (
    4.63647609000806093515e-01,
    7.85398163397448278999e-01,
    9.82793723247329054082e-01,
    1.57079632679489655800e00,
)
_ATAN_LO = (
    2.26987774529616870924e-17,
    3.06161699786838301793e-17,
    1.39033110312309984516e-17,
    6.12323399573676603587e-17,
)
"""atan(0.5), atan(1), atan(1.5), atan(inf) = pi/2, each as a double and the rest (fdlibm)."""
_AT = (
    3.33333333333329318027e-01,
    -1.99999999998764832476e-01,
    1.42857142725034663711e-01,
    -1.11111104054623557880e-01,
    9.09088713343650656196e-02,
    -7.69187620504482999495e-02,
    6.66107313738753120669e-02,
    -5.83357013379057348645e-02,
    4.97687799461593236017e-02,
    -3.65315727442169155270e-02,
    1.62858201153657823623e-02,
)
"""fdlibm's minimax polynomial of (atan(x) - x) / x^3 on |x| <= 7/16."""
_PI_HI = 3.1415926535897931160e00
_PI_LO = 1.2246467991473531772e-16
_ATAN_VERTICAL = 2.0**60
"""|y / x| above which atan2 is pi/2 to the last bit, whatever the sign of x (as glibc's and
FreeBSD's; Sun's fdlibm of 1993 gives the double above pi/2 there when x < 0)."""


@njit(cache=_CACHE, fastmath=_FASTMATH, **INLINE)
def atan2(y, x):
    """atan2(y, x) in (-pi, pi] in plain arithmetic, for finite arguments: fdlibm's atan2
    (Sun Microsystems 1993) with its branches as selects, within 1 ulp of libm's.

    Written, like :func:`sincos`, without a call or a branch (two divisions), for the
    lane-block engine of 0.5. t = |y / x| is reduced to |t'| <=
    7/16 around 0, 1/2, 1, 3/2 or infinity (atan t = atan c + atan((t - c) / (1 + c t))), and
    the polynomial's result goes to the quadrant of (x, y) as fdlibm does, signed zeros
    included (atan2(+-0, -0) = +-pi, atan2(+-0, +0) = +-0). Not for infinities or NaN (the
    observation's state is finite).
    """
    ax = abs(x)
    ay = abs(y)
    t = ay / (ax if ax > 0.0 else 1.0)
    big = t >= 2.4375
    mid = t >= 1.1875
    low = t >= 0.6875
    small = t < 0.4375
    num = -1.0 if big else (t - 1.5 if mid else (t - 1.0 if low else (2.0 * t - 1.0 if not small else t)))
    den = t if big else (1.0 + 1.5 * t if mid else (t + 1.0 if low else (2.0 + t if not small else 1.0)))
    r = num / den
    hi = _ATAN_HI[3] if big else (_ATAN_HI[2] if mid else (_ATAN_HI[1] if low else _ATAN_HI[0]))
    lo = _ATAN_LO[3] if big else (_ATAN_LO[2] if mid else (_ATAN_LO[1] if low else _ATAN_LO[0]))
    hi = 0.0 if small else hi
    lo = 0.0 if small else lo
    z = r * r
    w = z * z
    s1 = z * (_AT[0] + w * (_AT[2] + w * (_AT[4] + w * (_AT[6] + w * (_AT[8] + w * _AT[10])))))
    s2 = w * (_AT[1] + w * (_AT[3] + w * (_AT[5] + w * (_AT[7] + w * _AT[9]))))
    a = hi - ((r * (s1 + s2) - lo) - r)
    a = _PI_HI - (a - _PI_LO) if math.copysign(1.0, x) < 0.0 else a
    a = _ATAN_HI[3] if (ax == 0.0 and ay != 0.0) or t > _ATAN_VERTICAL else a
    return math.copysign(a, y)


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
