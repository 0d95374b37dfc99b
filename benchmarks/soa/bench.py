"""SoA plant prototype: correctness, determinism, vmath accuracy and single-thread timing.

cd /work/wt-soa && PYTHONPATH=/work/wt-soa/src python benchmarks/soa/bench.py
"""

from __future__ import annotations

import math
import os
import sys
import time

import numpy as np
from numba import njit

sys.path.insert(0, os.path.dirname(__file__))
os.environ.setdefault("OMP_NUM_THREADS", "1")

import common  # noqa: E402
import lanes  # noqa: E402
import vmath  # noqa: E402

N = 1024  # engagements per timed pass (= N/L blocks)
REPS = 200  # passes per timing sample
ROUNDS = 7  # interleaved rounds; best is kept
NAMES = [
    "vtdot",
    "alphadot",
    "betadot",
    "phidot",
    "thetadot",
    "psidot",
    "pdot",
    "qdot",
    "rdot",
    "ndot",
    "edot",
    "hdot",
    "powdot",
    "qbar",
    "mach",
    "thrust",
    "cx",
    "cy",
    "cz",
    "ca",
    "sa",
    "cb",
    "sb",
    "cphi",
    "sphi",
    "cth",
    "sth",
]


def to_blocks(a, L, fl):
    n, nf = a.shape
    b = a.reshape(n // L, L, nf)
    if fl:
        b = b.transpose(0, 2, 1)
    return np.ascontiguousarray(b).reshape(n // L, nf * L)


def from_blocks(b, L, nf, fl):
    nb = b.shape[0]
    if fl:
        return b.reshape(nb, nf, L).transpose(0, 2, 1).reshape(nb * L, nf)
    return b.reshape(nb * L, nf)


def make_driver(kern):
    @njit
    def drive(Xb, Ub, PPb, AIRb, T, XDb, AUXb, reps):
        for _ in range(reps):
            for b in range(Xb.shape[0]):
                kern(Xb[b], Ub[b], PPb[b], AIRb[b], T, XDb[b], AUXb[b])

    return drive


@njit
def drive_scalar(X, U, PP, AIR, T, XD, AUX, reps):
    for _ in range(reps):
        lanes.scalar_loop(X, U, PP, AIR, T, XD, AUX)


def build(var, L, fl, X, U, PP, AIR, T):
    sc = {"libm": (vmath.lsincos, vmath.lpow414), "vmath": (vmath.vsincos, vmath.vpow414)}[var]
    kern = lanes._make(lanes.make_body(*sc), L, False, fl)
    B = [to_blocks(a, L, fl) for a in (X, U, PP, AIR)]
    XDb = np.zeros((N // L, 13 * L))
    AUXb = np.zeros((N // L, 14 * L))
    lanes.compile_noalias(kern, B[0][0], B[1][0], B[2][0], B[3][0], T, XDb[0], AUXb[0])
    drive = make_driver(kern)
    drive(*B, T, XDb, AUXb, 1)
    asm = kern.inspect_asm(kern.signatures[0]).split(".Lfunc_end0")[0]
    return dict(kern=kern, drive=drive, B=B, XDb=XDb, AUXb=AUXb, asm=asm, L=L, fl=fl)


def outputs(v):
    return np.hstack([from_blocks(v["XDb"], v["L"], 13, v["fl"]), from_blocks(v["AUXb"], v["L"], 14, v["fl"])])


def relerr(a, b):
    d = np.abs(a - b)
    s = np.maximum(np.abs(b), 1e-300)
    return np.where(d == 0, 0.0, d / s)


@njit(fastmath=vmath._FASTMATH, error_model="numpy")
def _sc_lib(x, out):
    for i in range(x.shape[0]):
        out[0, i] = math.sin(x[i])
        out[1, i] = math.cos(x[i])


@njit(fastmath=vmath._FASTMATH, error_model="numpy")
def _sc_v(x, out):
    for i in range(x.shape[0]):
        s, c = vmath.vsincos(x[i])
        out[0, i] = s
        out[1, i] = c


@njit(fastmath=vmath._FASTMATH, error_model="numpy")
def _pw(x, out):
    for i in range(x.shape[0]):
        out[0, i] = x[i] ** 4.14
        out[1, i] = vmath.vpow414(x[i])


def ulp_err(a, ref):
    return np.max(np.abs(a - ref) / np.spacing(np.abs(ref)))


def accuracy():
    rng = np.random.default_rng(7)
    rows = []
    for name, lo, hi in [("alpha/beta", -1.0, 1.0), ("phi/theta", -math.pi, math.pi), ("psi", -100.0, 100.0)]:
        x = rng.uniform(lo, hi, 2_000_000)
        a = np.empty((2, x.size))
        b = np.empty((2, x.size))
        _sc_lib(x, a)
        _sc_v(x, b)
        rows.append((f"sin {name} [{lo:g},{hi:g}]", ulp_err(b[0], a[0]), np.mean(b[0] != a[0])))
        rows.append((f"cos {name} [{lo:g},{hi:g}]", ulp_err(b[1], a[1]), np.mean(b[1] != a[1])))
    # near multiples of pi/2 (worst case for the reduction)
    k = rng.integers(-63, 64, 200_000)
    x = k * (math.pi / 2) + rng.uniform(-1e-6, 1e-6, k.size)
    a = np.empty((2, x.size))
    b = np.empty((2, x.size))
    _sc_lib(x, a)
    _sc_v(x, b)
    rows.append(("sin near k*pi/2, |k|<64", ulp_err(b[0], a[0]), np.mean(b[0] != a[0])))
    rows.append(("cos near k*pi/2, |k|<64", ulp_err(b[1], a[1]), np.mean(b[1] != a[1])))
    for lo, hi in [(0.8, 1.0), (0.6, 1.05)]:
        t = rng.uniform(lo, hi, 2_000_000)
        o = np.empty((2, t.size))
        _pw(t, o)
        rows.append((f"tfac**4.14 [{lo},{hi}]", ulp_err(o[1], o[0]), np.mean(o[1] != o[0])))
    return rows


def main():
    print(f"start {time.strftime('%H:%M:%S')} load average {os.getloadavg()}")
    X, U, PP, AIR, T = common.lane_data(N)
    # reference: the scalar kernel
    XD = np.zeros((N, 13))
    AUX = np.zeros((N, 14))
    drive_scalar(X, U, PP, AIR, T, XD, AUX, 1)
    ref = np.hstack([XD, AUX])
    variants = {}
    for var in ("libm", "vmath"):
        for L in (1, 8, 16):
            for fl in (True,) if L == 1 else (True, False):
                variants[f"{var} L={L} {'(field,lane)' if fl else '(lane,field)'}"] = build(
                    var, L, fl, X, U, PP, AIR, T
                )

    print("\n## asm of the lane kernel (function body only)")
    for k, v in variants.items():
        st = common.asm_stats(v["asm"])
        print(
            f"{k:28s} instr {st['instructions']:5d} zmm {st['zmm']:5d} ymm {st['ymm']:4d} gathers {st['gathers']:3d} "
            f"packed-pd {st['packed_pd_arith']:4d} scalar-sd {st['scalar_sd_arith']:4d} calls {sum(st['calls'].values())}"
        )

    print("\n## agreement with the scalar xdot_scaled (max relative difference per output; fraction not bit-equal)")
    for k, v in variants.items():
        out = outputs(v)
        r = relerr(out, ref)
        worst = np.argsort(r.max(axis=0))[::-1][:4]
        print(
            f"{k:28s} max rel {r.max():.2e}  not-bit-equal {np.mean(out != ref):.4f}  worst: "
            + ", ".join(f"{NAMES[j]} {r[:, j].max():.1e}" for j in worst)
        )

    print("\n## determinism")
    # (a) a lane's result vs its position: permute the engagements, re-run, compare per engagement
    perm = np.random.default_rng(3).permutation(N)
    for k in ("vmath L=8 (field,lane)", "libm L=8 (field,lane)"):
        v = variants[k]
        base = outputs(v).copy()
        vp = build(k.split()[0], v["L"], v["fl"], X[perm], U[perm], PP[perm], AIR[perm], T)
        vp["drive"](*vp["B"], T, vp["XDb"], vp["AUXb"], 1)
        print(f"{k}: permuted lanes bit-equal per engagement: {np.array_equal(outputs(vp), base[perm])}")
    for var in ("vmath", "libm"):
        a = outputs(variants[f"{var} L=8 (field,lane)"])
        b = outputs(variants[f"{var} L=16 (field,lane)"])
        c = outputs(variants[f"{var} L=8 (lane,field)"])
        print(
            f"{var}: L=8 vs L=16 bit-equal {np.array_equal(a, b)}; (field,lane) vs (lane,field) bit-equal {np.array_equal(a, c)}"
        )
    # (b) vector body vs scalar code of the same body: L=1 is not vectorised
    sc1 = lanes._make(lanes.make_body(vmath.vsincos, vmath.vpow414), 1, False, True)
    o1 = np.zeros((N, 27))
    xd1 = np.zeros(13)
    aux1 = np.zeros(14)
    for i in range(N):
        sc1(X[i].copy(), U[i].copy(), PP[i].copy(), AIR[i].copy(), T, xd1, aux1)
        o1[i, :13] = xd1
        o1[i, 13:] = aux1
    st1 = common.asm_stats(sc1.inspect_asm(sc1.signatures[0]).split(".Lfunc_end0")[0])
    print(
        f"vmath L=1 (scalar code: zmm {st1['zmm']}, packed-pd {st1['packed_pd_arith']}) vs vmath L=8 vector: "
        f"bit-equal {np.array_equal(o1, outputs(variants['vmath L=8 (field,lane)']))}"
    )

    print("\n## vmath accuracy vs glibc (max ulp, fraction not bit-equal)")
    for name, u, f in accuracy():
        print(f"{name:34s} max {u:.2f} ulp   differ {f:.4f}")

    print(f"\n## timing: one thread, process_time, best of {ROUNDS} interleaved rounds, {REPS} x {N} evaluations")
    print(f"load average before timing {os.getloadavg()}")
    best = {"scalar xdot_scaled loop": math.inf, **{k: math.inf for k in variants}}
    for _ in range(ROUNDS):
        t0 = time.process_time()
        drive_scalar(X, U, PP, AIR, T, XD, AUX, REPS)
        dt = time.process_time() - t0
        best["scalar xdot_scaled loop"] = min(best["scalar xdot_scaled loop"], dt)
        for k, v in variants.items():
            t0 = time.process_time()
            v["drive"](*v["B"], T, v["XDb"], v["AUXb"], REPS)
            dt = time.process_time() - t0
            best[k] = min(best[k], dt)
    s0 = best["scalar xdot_scaled loop"]
    for k, t in best.items():
        print(f"{k:28s} {t / (REPS * N) * 1e9:7.1f} ns/eval   speed-up {s0 / t:5.2f}x")
    print(f"load average after timing {os.getloadavg()}  end {time.strftime('%H:%M:%S')}")


if __name__ == "__main__":
    main()
