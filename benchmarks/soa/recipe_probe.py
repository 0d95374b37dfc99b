"""Which of the prototype's compile settings are needed for the lane loop to vectorise?
Compiles the vmath L=8 (field,lane) kernel with one setting dropped at a time and reports
the zmm / gather counts of its asm.  PYTHONPATH=src python benchmarks/soa/recipe_probe.py
"""

import math
import os
import sys

import numpy as np
from numba import njit, typeof

sys.path.insert(0, os.path.dirname(__file__))
import bench  # noqa: E402
import common  # noqa: E402
import lanes  # noqa: E402
import vmath  # noqa: E402

L = 8
X, U, PP, AIR, T = common.lane_data(L)
args = [bench.to_blocks(a, L, True)[0] for a in (X, U, PP, AIR)] + [T, np.zeros(13 * L), np.zeros(14 * L)]
sig = tuple(typeof(a) for a in args)


def report(name, kern, noalias=True):
    if noalias:
        lanes.compile_noalias(kern, *args)
    else:
        kern.compile(sig)
    st = common.asm_stats(kern.inspect_asm(kern.signatures[0]).split(".Lfunc_end0")[0])
    print(
        f"{name:52s} zmm {st['zmm']:5d} gathers {st['gathers']:3d} packed-pd {st['packed_pd_arith']:4d} "
        f"scalar-sd {st['scalar_sd_arith']:4d}"
    )


body = lanes.make_body(vmath.vsincos, vmath.vpow414)
report("all settings (flat, noalias, _nrt=False, numpy errors)", lanes._make(body, L, False, True))
report("without noalias", lanes._make(body, L, False, True), noalias=False)
report("with NRT (_nrt=True)", lanes._make(body, L, True, True))


@njit(inline="always", error_model="numpy")
def libm_sqrt(x):
    return math.sqrt(x)


report(
    "with math.sqrt (libm call) instead of llvm.sqrt",
    lanes._make(lanes.make_body(vmath.vsincos, vmath.vpow414, sqrt=libm_sqrt), L, False, True),
)


def make_pyerr(body):
    ix = njit(inline="always")(lambda nf, f, l: f * L + l)

    @njit(fastmath=lanes.FASTMATH, _nrt=False)  # error_model="python": 1/0 raises
    def kernel(X, U, PP, AIR, T, XD, AUX):
        for l in range(L):
            o = body(
                X[ix(13, 0, l)],
                X[ix(13, 1, l)],
                X[ix(13, 2, l)],
                X[ix(13, 3, l)],
                X[ix(13, 4, l)],
                X[ix(13, 5, l)],
                X[ix(13, 6, l)],
                X[ix(13, 7, l)],
                X[ix(13, 8, l)],
                X[ix(13, 11, l)],
                X[ix(13, 12, l)],
                U[ix(4, 0, l)],
                U[ix(4, 1, l)],
                U[ix(4, 2, l)],
                U[ix(4, 3, l)],
                PP[ix(5, 0, l)],
                PP[ix(5, 1, l)],
                PP[ix(5, 2, l)],
                PP[ix(5, 3, l)],
                PP[ix(5, 4, l)],
                AIR[ix(12, 6, l)],
                AIR[ix(12, 7, l)],
                AIR[ix(12, 8, l)],
                AIR[ix(12, 9, l)],
                AIR[ix(12, 10, l)],
                AIR[ix(12, 11, l)],
                T,
            )
            for i in range(13):
                XD[ix(13, i, l)] = o[i]
            for i in range(14):
                AUX[ix(14, i, l)] = o[13 + i]

    return kernel


report("error_model='python' (zero-division checks)", make_pyerr(body))
