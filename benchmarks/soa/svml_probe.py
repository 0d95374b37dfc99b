"""Does Intel SVML vectorise the libm calls of the lane kernel with numba 0.68 / llvmlite 0.50?

numba's own SVML path needs an SVML-patched LLVM (llvmlite.binding.targets.has_svml()); the
stock llvmlite wheel is not patched, so numba reports "SVML Operational: False" even with
icc_rt's libsvml.so loadable. Upstream LLVM still has the SVML vector-library tables
(-vector-library=SVML): this probe sets that option by hand before numba compiles anything,
loads libsvml.so from an unpacked icc_rt wheel (SVML_DIR, default /tmp/iccrt/x/...), and
checks the asm for __svml_* calls, accuracy vs the scalar kernel and speed.

SVML_DIR=... PYTHONPATH=src python benchmarks/soa/svml_probe.py
"""

import os
import sys
import time

import llvmlite.binding as ll

libdir = os.environ.get("SVML_DIR", "/tmp/iccrt/x/icc_rt-2020.0.133.data/data/lib")
for _lib in ("libintlc.so.5", "libirng.so", "libimf.so", "libsvml.so"):
    if os.path.exists(os.path.join(libdir, _lib)):
        ll.load_library_permanently(os.path.join(libdir, _lib))
ll.set_option("", "-vector-library=SVML")

import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(__file__))
import bench  # noqa: E402
import common  # noqa: E402
from numba.core import config  # noqa: E402

print("numba config.USING_SVML", config.USING_SVML, "has_svml", ll.targets.has_svml())
N = bench.N
X, U, PP, AIR, T = common.lane_data(N)
XD = np.zeros((N, 13))
AUX = np.zeros((N, 14))
bench.drive_scalar(X, U, PP, AIR, T, XD, AUX, 1)
ref = np.hstack([XD, AUX])
vs = {
    "svml L=8 (field,lane)": bench.build("libm", 8, True, X, U, PP, AIR, T),
    "vmath L=8 (field,lane)": bench.build("vmath", 8, True, X, U, PP, AIR, T),
}
import re  # noqa: E402

for k, v in vs.items():
    st = common.asm_stats(v["asm"])
    svml = sorted(set(re.findall(r"__svml_\w+", v["asm"])))
    out = bench.outputs(v)
    r = bench.relerr(out, ref)
    print(f"{k}: zmm {st['zmm']} gathers {st['gathers']} calls {sum(st['calls'].values())} svml {svml}")
    print(
        f"   vs scalar kernel: max rel {r.max():.2e}, not bit-equal {np.mean(out != ref):.4f}, "
        + ", ".join(f"{bench.NAMES[j]} {r[:, j].max():.1e}" for j in np.argsort(r.max(axis=0))[::-1][:3])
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
    print(f"{k:26s} {t / (bench.REPS * N) * 1e9:6.1f} ns/eval  speed-up {best['scalar'] / t:4.2f}x")
print("load average", os.getloadavg())
