"""Branch-free, vectorisable sin/cos and tfac**4.14 for the lane-block (SoA) prototype.

Only IEEE + - * /, floor and selects: LLVM's loop vectoriser turns them into zmm code, and a
lane's result is the same operation sequence whether it runs in the vector body or in a
scalar remainder (no FMA contraction, no reassociation: the project's fastmath set).

sin/cos: musl/fdlibm. Cody-Waite reduction by pi/2 with the three-part constant of
__rem_pio2 (pi/2 to ~152 bits, all three steps always executed, so no cancellation branch),
the quadrant by selects, __sin/__cos kernels with the double-double tail y1.
Valid for |x| < 2**20 * pi/2 (fn * pio2_1 exact); the model needs |x| <= ~100 rad.

pow414(t) = t**4.14 = (t*t)*(t*t) * exp(0.14*log t) for t in [0.6, 1.05] (air_data's
tfac: altitude -7000 .. 57000 ft), log by the atanh series, exp by Taylor; no range
reduction, so no bit manipulation is needed.
"""

from __future__ import annotations

import math

from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic

_FASTMATH = {"nsz", "arcp", "afn"}

INVPIO2 = 6.36619772367581382433e-01
PIO2_1 = 1.57079632673412561417e00
PIO2_2 = 6.07710050630396597660e-11
PIO2_2T = 2.02226624879595063154e-21
PIO2_3 = 2.02226624871116645580e-21
PIO2_3T = 8.47842766036889956997e-32

S1 = -1.66666666666666324348e-01
S2 = 8.33333333332248946124e-03
S3 = -1.98412698298579493134e-04
S4 = 2.75573137070700676789e-06
S5 = -2.50507602534068634195e-08
S6 = 1.58969099521155010221e-10

C1 = 4.16666666666666019037e-02
C2 = -1.38888888888741095749e-03
C3 = 2.48015872894767294178e-05
C4 = -2.75573143513906633035e-07
C5 = 2.08757232129817482790e-09
C6 = -1.13596475577881948265e-11


@intrinsic
def vsqrt(typingctx, x):
    """llvm.sqrt.f64. Turned out unnecessary: LLVM widens numba's libm ``sqrt`` call too
    (recipe_probe.py); both are correctly rounded, so the results are identical."""
    sig = types.float64(types.float64)

    def codegen(context, builder, signature, args):
        fn = builder.module.declare_intrinsic("llvm.sqrt", [ir.DoubleType()])
        return builder.call(fn, [args[0]])

    return sig, codegen


@njit(fastmath=_FASTMATH, inline="always", error_model="numpy")
def _ksin(x, y):
    z = x * x
    w = z * z
    r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6)
    v = z * x
    return x - ((z * (0.5 * y - v * r) - y) - v * S1)


@njit(fastmath=_FASTMATH, inline="always", error_model="numpy")
def _kcos(x, y):
    z = x * x
    w = z * z
    r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6))
    hz = 0.5 * z
    w = 1.0 - hz
    return w + (((1.0 - w) - hz) + (z * r - x * y))


@njit(fastmath=_FASTMATH, inline="always", error_model="numpy")
def vsincos(x):
    """(sin x, cos x), branch-free."""
    fn = math.floor(x * INVPIO2 + 0.5)
    r = x - fn * PIO2_1
    # step 2 (musl's first cancellation fix-up), always
    t = r
    w = fn * PIO2_2
    r = t - w
    w = fn * PIO2_2T - ((t - r) - w)
    # step 3, always
    t = r
    w2 = fn * PIO2_3
    r = t - w2
    w = fn * PIO2_3T - ((t - r) - w2)
    # note: step 3 restarts from r, the tail of step 2 is superseded as in musl
    y0 = r - w
    y1 = (r - y0) - w
    s = _ksin(y0, y1)
    c = _kcos(y0, y1)
    # quadrant by selects and exact multiplications by +-1 (a chain of == tests would
    # become a switch, which the loop vectoriser rejects)
    n = int(fn)
    odd = (n & 1) != 0
    sgn_s = 1.0 - float(n & 2)
    sgn_c = 1.0 - float((n + 1) & 2)
    sn = sgn_s * (c if odd else s)
    cs = sgn_c * (s if odd else c)
    return sn, cs


@njit(fastmath=_FASTMATH, inline="always", error_model="numpy")
def vpow414(t):
    """t**4.14 for t in [0.6, 1.05]."""
    s = (t - 1.0) / (t + 1.0)
    z = s * s
    # 2 atanh(s) = 2 s (1 + z/3 + z^2/5 + ...), 14 terms: |z| <= 1/16
    p = 1.0 / 27.0
    p = 1.0 / 25.0 + z * p
    p = 1.0 / 23.0 + z * p
    p = 1.0 / 21.0 + z * p
    p = 1.0 / 19.0 + z * p
    p = 1.0 / 17.0 + z * p
    p = 1.0 / 15.0 + z * p
    p = 1.0 / 13.0 + z * p
    p = 1.0 / 11.0 + z * p
    p = 1.0 / 9.0 + z * p
    p = 1.0 / 7.0 + z * p
    p = 1.0 / 5.0 + z * p
    p = 1.0 / 3.0 + z * p
    lg = 2.0 * s + 2.0 * s * (z * p)
    y = 0.14 * lg  # in [-0.072, 0.007]
    # exp(y) = 1 + y + y^2/2! + ... + y^12/12!
    e = 1.0 / 479001600.0
    e = 1.0 / 39916800.0 + y * e
    e = 1.0 / 3628800.0 + y * e
    e = 1.0 / 362880.0 + y * e
    e = 1.0 / 40320.0 + y * e
    e = 1.0 / 5040.0 + y * e
    e = 1.0 / 720.0 + y * e
    e = 1.0 / 120.0 + y * e
    e = 1.0 / 24.0 + y * e
    e = 1.0 / 6.0 + y * e
    e = 0.5 + y * e
    ex = 1.0 + (y + y * (y * e))
    t2 = t * t
    return (t2 * t2) * ex


@njit(fastmath=_FASTMATH, inline="always", error_model="numpy")
def lsincos(x):
    """(sin x, cos x) from libm (the scalar kernel's functions)."""
    return math.sin(x), math.cos(x)


@njit(fastmath=_FASTMATH, inline="always", error_model="numpy")
def lpow414(t):
    return t**4.14
