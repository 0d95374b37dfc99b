"""256-bit (ymm, VF=4) vs 512-bit (zmm, VF=8) code for the vmath lane kernel on Zen 4.

Zen 4 executes 512-bit ops as two 256-bit halves; this checks whether the zmm code wins.
-force-vector-width is a process-wide LLVM option, so each width runs in its own process:
FVW=4 PYTHONPATH=src python benchmarks/soa/width_probe.py ; FVW=8 ... (unset = LLVM's choice)
"""

import hashlib
import os
import sys
import time

import llvmlite.binding as ll

if os.environ.get("FVW"):
    ll.set_option("", "-force-vector-width=" + os.environ["FVW"])
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(__file__))
import bench  # noqa: E402
import common  # noqa: E402

N = bench.N
X, U, PP, AIR, T = common.lane_data(N)
XD = np.zeros((N, 13))
AUX = np.zeros((N, 14))
bench.drive_scalar(X, U, PP, AIR, T, XD, AUX, 1)
ref = np.hstack([XD, AUX])
vs = {
    f"vmath L={L} (field,lane) FVW={os.environ.get('FVW', 'auto')}": bench.build("vmath", L, True, X, U, PP, AIR, T)
    for L in (8, 16)
}
out0 = None
for k, v in vs.items():
    st = common.asm_stats(v["asm"])
    out = bench.outputs(v)
    if out0 is None:
        out0 = out
    print(
        f"{k}: zmm {st['zmm']} ymm {st['ymm']} gathers {st['gathers']} packed-pd {st['packed_pd_arith']} "
        f"outputs sha1 {hashlib.sha1(np.ascontiguousarray(out).tobytes()).hexdigest()[:12]} (compare across widths)"
    )
print("load average", os.getloadavg())
best = {"scalar": 1e9, **{k: 1e9 for k in vs}}
for _ in range(bench.ROUNDS):
    t0 = time.process_time()
    bench.drive_scalar(X, U, PP, AIR, T, XD, AUX, bench.REPS)
    best["scalar"] = min(best["scalar"], time.process_time() - t0)
    for k, v in vs.items():
        t0 = time.process_time()
        v["drive"](*v["B"], T, v["XDb"], v["AUXb"], bench.REPS)
        best[k] = min(best[k], time.process_time() - t0)
for k, t in best.items():
    print(f"{k:36s} {t / (bench.REPS * N) * 1e9:6.1f} ns/eval  speed-up {best['scalar'] / t:4.2f}x")
print("load average", os.getloadavg())
