"""The benchmark runner's terminal output: rows fit 100 columns, and the goal check states
the load average and that the ratios are what count (``benchmarks/run.py``)."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))

import run as bench_run  # noqa: E402
from harness import Row  # noqa: E402

LONG = "x" * 30 + " with a long description of exactly what was timed, and under which conditions"


def _rows():
    return [
        Row("derivative_ns", "xdot, check-case state swept (alpha +0..0.01 rad, all inputs perturbed)", 204.2,
            "ns/eval", median=282.7, repeats=3, target=150.0, ratio=1.36, ratio_desc="/ target", note=LONG),
        Row("kernel_rate", LONG, 13_400.0, "engagement-s per wall s", target_min=21_700.0, ratio=0.62,
            ratio_desc=LONG + " " + LONG),
        Row("jsbsim", "short", 1.0, "x", note=LONG * 3),
    ]  # fmt: skip


def test_every_line_fits_100_columns():
    text = bench_run.text_table(_rows())
    lines = text.splitlines()
    assert max(len(line) for line in lines) <= 100, max(lines, key=len)
    assert "204" in text and "NO" in text and "[kernel_rate]" in text
    assert "unit: engagement-s per wall s" in text  # a long unit is not cut off, it moves below
    assert text.count("note:") == 2 and "ratio 1.36" in text


@pytest.mark.parametrize(("load", "busy"), [("3.90 3.10 2.00", True), ("0.20 0.30 0.10", False)])
def test_goal_check_states_the_load_and_that_ratios_count(load, busy):
    facts = {"loadavg_before": load, "loadavg_after": "1.00 1.00 1.00", "cpus_usable": 2, "nproc": 2}
    text = bench_run.goal_check(_rows(), facts)
    flat = " ".join(text.split())
    assert max(len(line) for line in text.splitlines()) <= 100
    assert "goals: 0 of 2 met" in flat
    assert f"Load average (1, 5, 15 min) before {load}" in flat
    assert "ratios, measured between figures of this same run, are what count" in flat
    assert ("machine was busy" in flat) is busy


def test_no_goal_no_check():
    assert bench_run.goal_check([Row("s", "m", 1.0, "x")], {"loadavg_before": "1", "loadavg_after": "1"}) == ""


def test_throughput_ratio_is_against_the_jsbsim_measured_around_the_figure():
    """A kernel or end-to-end rate is divided by the mean of the two JSBSim measurements that
    bracket it, not by the run's first one: the host's speed drifts within a run."""
    import bench_throughput as bt
    from harness import Context

    ctx = Context()
    ctx.cache["jsbsim"] = {"rate": {"100": 1_000.0}, "version": "x", "cpu_rate": {"100": 1_000.0}}
    assert bt._vs_jsbsim(ctx, 20_000.0)["ratio"] == pytest.approx(20.0)
    fields = bt._vs_jsbsim(ctx, 20_000.0, [600.0, 1_000.0])
    assert fields["ratio"] == pytest.approx(25.0)
    assert "600" in fields["ratio_desc"] and "1,000" in fields["ratio_desc"]
    assert bt._vs_jsbsim(ctx, 20_000.0, [None, 800.0])["ratio"] == pytest.approx(25.0)
    ok = bt._ratio_row(ctx, "kernel_rate", "SMIGC kernel rate", 20_000.0, [790.0, 810.0])
    short = bt._ratio_row(ctx, "kernel_rate", "SMIGC kernel rate", 20_000.0, [810.0, 830.0])
    assert ok.value == pytest.approx(25.0) and ok.passed is True and ok.unit == "x"
    assert short.passed is False and "20.0x" in short.note  # the run-start figure stays in the note
    assert bt._ratio_row(ctx, "kernel_rate", "SMIGC", 20_000.0, [None, None]) is None


def test_jsbsim_drift_paragraph_names_the_extremes():
    from harness import Context

    ctx = Context()
    assert bench_run.jsbsim_drift(ctx) == ""
    ctx.cache["jsbsim_brackets"] = [("before smigc", 0.0, 600.0), ("after smigc", 70.0, 900.0), ("e2e", 90.0, 700.0)]
    text = bench_run.jsbsim_drift(ctx)
    flat = " ".join(text.split())
    assert max(len(line) for line in text.splitlines()) <= 100
    assert "measured 3 times" in flat and "600 to 900 sim-s/s (50% apart" in flat
    assert "slowest 'before smigc' at 0 s" in flat and "fastest 'after smigc' at 70 s" in flat
