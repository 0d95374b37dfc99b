"""Benchmark section for the law interface (issue 7, section 7): ``law_plugin``.

* A user's law with the built-in SMIGC's arithmetic (``user_smigc_copy.py``, loaded by path as
  a user would; ``tests/test_benchmarks_user_law.py`` holds it to the built-in's source) against
  the built-in ``smigc``: the paper run (130 s, history off),
  interleaved in this process; goal: within 10 %.
* Compile times, cold, in fresh processes: a new law's step (a temporary copy of the user
  law, fresh ``NUMBA_CACHE_DIR``), and then the same again with its cache; the whole
  ``smigc run paper`` with a fresh ``NUMBA_CACHE_DIR`` (wall and CPU seconds, load average;
  goal: <= 60 s on 2 cores).
"""

from __future__ import annotations

import json
import math
import os
import shutil
import sys
import tempfile
from pathlib import Path

from harness import Context, Row, best_of_interleaved, loadavg, paired_ratio, register, run_child
from smigc.laws.registry import law_class
from smigc.scenario import load_scenario
from smigc.sim import simulate

HERE = Path(__file__).resolve().parent
USER_LAW_FILE = HERE / "user_smigc_copy.py"
USER_LAW = f"{USER_LAW_FILE}:UserSMIGC"

USER_RATIO_GOAL = 1.10
COMPILE_GOAL_S = 60.0


# --------------------------------------------------------------------------------------
# compile times: fresh processes, fresh caches
# --------------------------------------------------------------------------------------

_STEP_COMPILE = r"""
import json, sys, time
t0 = time.perf_counter()
import smigc
from smigc.laws.registry import law_class
from smigc.scenario import load_scenario
t1 = time.perf_counter()
cls = law_class(sys.argv[1])
t2 = time.perf_counter()
cls.compiled_step()
t3 = time.perf_counter()
out = {"import": t1 - t0, "load": t2 - t1, "step": t3 - t2}
if sys.argv[2] == "fly":
    sc = load_scenario("paper")
    r = smigc.simulate(sc, cls(sc.law().params), record_history=False)
    out.update(first_run=time.perf_counter() - t3, status=str(r.status), loop=r.wall_time_s)
print(json.dumps(out))
"""


def _compile_rows(ctx: Context, sec: str) -> list[Row]:
    rows = []
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    with tempfile.TemporaryDirectory(prefix="smigc-bench-compile-") as tmp:
        tmp = Path(tmp)
        # A new law: a copy of the user law under a new name, nothing of it cached anywhere.
        law_file = tmp / "laws" / "brand_new_law.py"
        law_file.parent.mkdir()
        shutil.copy(USER_LAW_FILE, law_file)
        env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp / "numba-cache-law"))
        cmd = [sys.executable, "-c", _STEP_COMPILE, f"{law_file}:UserSMIGC", "step-only"]
        load0 = loadavg()
        wall, cpu, out = run_child(cmd, env)
        cold = json.loads(out.stdout.strip().splitlines()[-1])
        wall2, cpu2, out2 = run_child(cmd, env)
        warm = json.loads(out2.stdout.strip().splitlines()[-1])
        rows.append(
            Row(
                sec,
                "compile a new law's step, cold (copy of the user law, fresh NUMBA_CACHE_DIR)",
                cold["step"],
                "s",
                target=COMPILE_GOAL_S,
                ratio=warm["step"] / cold["step"],
                ratio_desc="same step from its cache, next process / cold",
                note=f"Law.compiled_step() in a fresh process (its two helpers compile with it, nothing "
                f"of the engine); process {wall:.1f} s wall, {cpu:.1f} s CPU; the next process loads the step "
                f"from the cache in {warm['step']:.3f} s (process {wall2:.1f} s); load avg before {load0}",
            )
        )
        # The same new law with the engine already cached (the usual case): only its step is new.
        law_file2 = tmp / "laws" / "another_new_law.py"
        shutil.copy(USER_LAW_FILE, law_file2)
        cmd2 = [sys.executable, "-c", _STEP_COMPILE, f"{law_file2}:UserSMIGC", "fly"]
        env2 = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
        wall3, cpu3, out3 = run_child(cmd2, env2)
        usual = json.loads(out3.stdout.strip().splitlines()[-1])
        rows.append(
            Row(
                sec,
                "  a new law's step with the engine cached (the usual case)",
                usual["step"],
                "s",
                target=COMPILE_GOAL_S,
                note=f"a second copy of the user law, never compiled, numba's default cache (the loop cached); "
                f"its first simulate() then takes {usual['first_run']:.2f} s ({usual['status']}); process "
                f"{wall3:.1f} s wall, {cpu3:.1f} s CPU",
            )
        )

        # The whole first `smigc run paper`, nothing cached.
        env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp / "numba-cache-run"))
        cmd = [sys.executable, "-m", "smigc", "run", "paper", "--out", str(tmp / "out-run")]
        before = loadavg()
        wall, cpu, _ = run_child(cmd, env, cwd=str(tmp))
        after = loadavg()
        rows.append(
            Row(
                sec,
                "cold `smigc run paper` (fresh NUMBA_CACHE_DIR): wall",
                wall,
                "s",
                target=COMPILE_GOAL_S,
                note=f"{cpu:.1f} s of CPU, all threads (what the compile costs; the wall includes waiting for a "
                f"core); python -m smigc run paper, fresh process: compiles the loop, the law, trim, then flies "
                f"and writes the figures; load avg (1, 5, 15 min) before {before}, after {after} on {cores} cores",
            )
        )
    return rows


@register("law_plugin", "user law vs built-in (<= 10 %), cold compile times (<= 60 s)")
def law_plugin(ctx: Context) -> list[Row]:
    sec = "law_plugin"
    rows: list[Row] = []
    sc = load_scenario("paper")
    user_cls = law_class(USER_LAW)
    user = user_cls(sc.law().params)  # the paper's [controller.smigc] values for both
    compiled: dict[str, list[float]] = {"builtin": [], "user": []}
    results = {}

    def run(key, controller):
        def fn():
            r = simulate(sc, controller, record_history=False)
            compiled[key].append(r.wall_time_s)
            results[key] = r

        return fn

    t = best_of_interleaved({"builtin": run("builtin", None), "user": run("user", user)}, ctx.pick(21, 7), warmup=2)
    mb, mu = results["builtin"].metrics, results["user"].metrics
    same = all(mb[k] == mu[k] or (math.isnan(mb[k]) and math.isnan(mu[k])) for k in mb)
    lb, lu = min(compiled["builtin"]), min(compiled["user"])
    # The calls alternate builtin, user, builtin, user...: the median of each pair's ratio of
    # compiled-loop times is robust to a burst of load that hits one of the two.
    paired = paired_ratio(compiled["user"], compiled["builtin"])[0]
    rows.append(
        Row(
            sec,
            f"user law ({USER_LAW_FILE.name}:UserSMIGC, by path) / built-in smigc, best paper run, history off",
            t["user"].best / t["builtin"].best,
            "x",
            median=t["user"].median / t["builtin"].median,
            repeats=t["user"].repeats,
            target=USER_RATIO_GOAL,
            note=f"user {t['user'].best * 1e3:.1f} ms, built-in {t['builtin'].best * 1e3:.1f} ms, interleaved in "
            f"this process; compiled loop alone {lu * 1e3:.1f} / {lb * 1e3:.1f} ms, the median of the paired "
            f"ratios {paired:.3f}; metrics {'bit-identical' if same else 'DIFFER'} (its step is a verbatim copy of "
            "the built-in's: tests/test_benchmarks_user_law.py)",
        )
    )
    rows += _compile_rows(ctx, sec)
    return rows
