"""Benchmark section for Monte Carlo campaigns (``smigc.studies.montecarlo.execute``).

* ``workers_scaling``: a campaign of dispersed paper engagements on a local Dask cluster
  of 1 and of 2 worker processes, the 2-vs-1 speed-up (goal >= 1.8x), in-process
  (``workers=0``, numba threads) for reference, and the effect of the
  ``MALLOC_TRIM_THRESHOLD_`` that smigc gives the Dask workers against Dask's default.

The throughputs are timed on chunk completion: every chunk records when it started and
ended (after a one-off per-process warm-up: imports and loading the cached compiled
code), so the ratios exclude cluster start-up, worker warm-up and the final aggregation;
the whole ``execute`` wall time is reported alongside.
"""

from __future__ import annotations

import json
import os
import statistics
import tempfile
import time
from pathlib import Path

from harness import Context, Row, register
from smigc.studies import montecarlo as mc

SPEEDUP_GOAL = 1.8
DASK_DEFAULT_TRIM = "65536"
"""Dask's own distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_."""
TIMING_DIR = "bench-timing"
TRIM_ENV = "MALLOC_TRIM_THRESHOLD_"


def _make_timed_run_chunk():
    """A stand-in for ``montecarlo.run_chunk`` that records per-chunk start/end times.

    Defined as a closure so that Dask (cloudpickle) ships it by value: the workers need not
    import this module. On a worker it calls the worker's own (unpatched)
    ``smigc.studies.montecarlo.run_chunk``; in-process it calls the original kept aside.
    """

    def timed_run_chunk(campaign_json, c, out_dir, threads=None):
        import json
        import os
        import time
        from pathlib import Path

        import smigc.studies.montecarlo as m

        run_chunk = getattr(m, "_bench_original_run_chunk", m.run_chunk)
        warm = 0.0
        if not getattr(m, "_bench_warm", False):  # once per process: imports + cached compiled code
            t0 = time.perf_counter()
            import pandas  # noqa: F401
            import pyarrow.parquet  # noqa: F401

            from smigc.scenario import Scenario
            from smigc.studies import batch

            campaign = m.Campaign.from_json(campaign_json)
            _, s = campaign.member(0)
            if isinstance(s, Scenario):
                batch.run([s])
            m._bench_warm = True
            warm = time.perf_counter() - t0
        import numba

        start, cpu0 = time.time(), time.process_time()
        result = run_chunk(campaign_json, c, out_dir, threads)
        cpu, end = time.process_time() - cpu0, time.time()
        trim, pid, n_threads = os.environ.get("MALLOC_TRIM_THRESHOLD_"), os.getpid(), numba.get_num_threads()
        rec = {"start": start, "end": end, "warm_s": warm, "cpu_s": cpu, "pid": pid, "malloc_trim": trim}
        d = Path(out_dir) / "bench-timing"  # = TIMING_DIR
        d.mkdir(exist_ok=True)
        (d / f"{c}.json").write_text(json.dumps({**rec, "numba_threads": n_threads}))
        return result

    return timed_run_chunk


def _run(campaign: mc.Campaign, workers: int, trim: str) -> dict:
    """One execute() into a fresh folder; per-chunk records and the walls."""
    original_run, original_trim = mc.run_chunk, mc.DASK_MALLOC_TRIM_THRESHOLD
    mc._bench_original_run_chunk = original_run
    mc.run_chunk = _make_timed_run_chunk()
    mc.DASK_MALLOC_TRIM_THRESHOLD = trim
    # Dask's nanny copies pre-spawn-environ into *this* process's os.environ, and an
    # existing os.environ value beats the config: without this, the first cluster's
    # value would stick for every later cluster of the run.
    saved_env = os.environ.pop(TRIM_ENV, None)
    try:
        with tempfile.TemporaryDirectory(prefix="smigc-bench-mc-") as tmp:
            out = Path(tmp) / "campaign"
            t0 = time.perf_counter()
            summary = mc.execute(campaign, out, workers=workers)
            total = time.perf_counter() - t0
            recs = [json.loads(p.read_text()) for p in (out / TIMING_DIR).glob("*.json")]
    finally:
        mc.run_chunk, mc.DASK_MALLOC_TRIM_THRESHOLD = original_run, original_trim
        del mc._bench_original_run_chunk
        os.environ.pop(TRIM_ENV, None)
        if saved_env is not None:
            os.environ[TRIM_ENV] = saved_env
    if len(recs) != campaign.n_chunks:
        raise RuntimeError(f"{len(recs)} chunk records for {campaign.n_chunks} chunks")
    span = max(r["end"] for r in recs) - min(r["start"] for r in recs)
    return {
        "span": span,
        "total": total,
        "run_wall": summary["wall_time_s"],
        "warm": max(r["warm_s"] for r in recs),
        "pids": len({r["pid"] for r in recs}),
        "malloc": sorted({str(r["malloc_trim"]) for r in recs}),
        "threads": sorted({r["numba_threads"] for r in recs}),
        # CPU time / (wall x threads) of each chunk: < 1 when the chunk had to share its core(s)
        "cpu_share": [r["cpu_s"] / ((r["end"] - r["start"]) * r["numba_threads"]) for r in recs],
    }


def _share(run: dict) -> str:
    sh = run["cpu_share"]
    return f"chunks got {min(sh):.0%}..{max(sh):.0%} of their cores (CPU / wall)"


@register("workers_scaling", "montecarlo.execute on 1 vs 2 Dask workers (goal >= 1.8x), in-process, malloc trim")
def workers_scaling(ctx: Context) -> list[Row]:
    sec = "workers_scaling"
    n = ctx.pick(400, 200)
    base, disp = mc.load_campaign_spec("paper-dispersed")
    campaign = mc.Campaign(base, disp, n, ctx.seed, ("smigc",), mc.DEFAULT_CHUNK)
    eng_s = base.simulation.n_steps * base.simulation.step_s
    ours = mc.DASK_MALLOC_TRIM_THRESHOLD
    env0 = os.environ.get(TRIM_ENV)
    configs = {"w1": (1, ours), "w2": (2, ours), "w2_dask_trim": (2, DASK_DEFAULT_TRIM), "w0": (0, ours)}
    runs: dict[str, list[dict]] = {k: [] for k in configs}
    for _ in range(ctx.pick(2, 1)):  # round-robin over the configurations
        for key, (workers, trim) in configs.items():
            runs[key].append(_run(campaign, workers, trim))
    best = {k: min(v, key=lambda r: r["span"]) for k, v in runs.items()}
    rate = {k: n * eng_s / b["span"] for k, b in best.items()}

    def med(key):
        return n * eng_s / statistics.median(r["span"] for r in runs[key])

    reps = len(runs["w1"])
    chunks = f"{campaign.n_chunks} chunks of {campaign.chunk_size}"
    rows = []
    for key, label in (("w1", "workers=1 (1 Dask worker process)"), ("w2", "workers=2 (2 Dask worker processes)")):
        b = best[key]
        rows.append(
            Row(
                sec,
                f"execute, {n} dispersed SMIGC engagements, {label}",
                rate[key],
                "eng-s/s",
                median=med(key),
                repeats=reps,
                ratio=b["span"] / b["total"],
                ratio_desc="chunk span / execute wall",
                note=f"{chunks}; chunk span {b['span']:.2f} s; execute {b['total']:.2f} s (cluster start + "
                f"worker warm-up {b['warm']:.1f} s + aggregate incl.); {b['pids']} process(es), numba threads "
                f"{b['threads']}, MALLOC_TRIM_THRESHOLD_ {b['malloc']}; {_share(b)}",
            )
        )
    sp = best["w1"]["span"] / best["w2"]["span"]
    sp_total = best["w1"]["total"] / best["w2"]["total"]
    sp_run = best["w1"]["run_wall"] / best["w2"]["run_wall"]
    rows.append(
        Row(
            sec,
            "speed-up 2 workers vs 1, on chunk completion",
            sp,
            "x",
            target_min=SPEEDUP_GOAL,
            ratio=sp / 2.0,
            ratio_desc="/ 2 (parallel efficiency)",
            note=f"including cluster start-up: {sp_run:.2f}x on summary wall_time_s, "
            f"{sp_total:.2f}x on the whole execute() (also aggregation + figures)",
        )
    )
    b = best["w0"]
    rows.append(
        Row(
            sec,
            "execute, workers=0 (in-process, numba threads)",
            rate["w0"],
            "eng-s/s",
            median=med("w0"),
            repeats=reps,
            ratio=rate["w0"] / rate["w2"],
            ratio_desc="/ 2 Dask workers",
            note=f"execute {b['total']:.2f} s; numba threads {b['threads']}; each chunk of "
            f"{campaign.chunk_size} flown on the thread pool of batch.fly_arrays; {_share(b)}",
        )
    )
    b = best["w2_dask_trim"]
    rows.append(
        Row(
            sec,
            f"execute, workers=2, Dask's default MALLOC_TRIM_THRESHOLD_ ({DASK_DEFAULT_TRIM})",
            rate["w2_dask_trim"],
            "eng-s/s",
            median=med("w2_dask_trim"),
            repeats=reps,
            ratio=rate["w2"] / rate["w2_dask_trim"],
            ratio_desc=f"ours ({ours}) / Dask default",
            note=f"{_share(b)}; workers saw MALLOC_TRIM_THRESHOLD_ {b['malloc']} (ours: {best['w2']['malloc']}); "
            "montecarlo.DASK_MALLOC_TRIM_THRESHOLD patched for this run"
            + (f"; NB: this shell sets {TRIM_ENV}={env0}, removed during the runs" if env0 else ""),
        )
    )
    return rows
