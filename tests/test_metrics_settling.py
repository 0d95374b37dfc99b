"""Settling that means settled (issue 11, section 10): a settling time counts only if the run
then continued for at least max(5 s, 5 % of the run); otherwise it is "never"."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from smigc import engine as E
from smigc.engine.metrics import SETTLING_RULE, metrics_from_accumulators, settling_window_s

DT = 0.01


def _metrics(duration_s: float, last_bad_los1_s: float, completed: bool = True) -> dict:
    M = np.zeros(E.M_SIZE)
    E.init_metrics(M)
    M[E.MET.rows] = round(duration_s / DT) + 1
    M[E.MET.status] = E.STATUS_COMPLETED if completed else E.STATUS_GROUND
    M[E.MET.last_bad_los1_s] = last_bad_los1_s
    return metrics_from_accumulators(M, DT, 20.0)


def test_window_is_max_of_5_s_and_5_percent():
    assert settling_window_s(30.0) == 5.0
    assert settling_window_s(100.0) == 5.0
    assert settling_window_s(130.0) == pytest.approx(6.5)
    assert settling_window_s(1000.0) == pytest.approx(50.0)


@pytest.mark.parametrize(
    ("duration", "last_bad", "want"),
    [
        (130.0, 129.04, math.nan),  # the case: first below at 129.05 s of 130 s
        (130.0, 123.50, math.nan),  # settled at 123.51 s: held 6.49 s, 0.01 s short of 6.5 s
        (130.0, 123.49, 123.5),  # exactly 6.5 s held
        (130.0, 5.96, 5.97),  # the paper's SMIGC
        (30.0, 24.99, 25.0),  # 5 s floor
        (30.0, 25.0, math.nan),
        (130.0, -1.0, 0.0),  # never violated: settled from the start
        (3.0, -1.0, math.nan),  # a 3 s run is shorter than the window
    ],
)
def test_settling_needs_the_window(duration, last_bad, want):
    got = _metrics(duration, last_bad)["los_below_1deg_after_s"]
    if math.isnan(want):
        assert math.isnan(got), got
    else:
        assert got == pytest.approx(want, abs=1e-9)


def test_stopped_run_never_settles():
    assert math.isnan(_metrics(130.0, 5.0, completed=False)["los_below_1deg_after_s"])


def test_rule_is_stated_in_summary_json(tmp_path):
    from smigc import cli

    path = tmp_path / "short.toml"
    path.write_text("[simulation]\nduration_s = 2.0\n")
    assert cli.main(["run", str(path), "--out", str(tmp_path / "o")]) == 0
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["settling_rule"] == SETTLING_RULE
    assert "max(5 s, 5% of the run)" in SETTLING_RULE and "never" in SETTLING_RULE
    # 2 s is shorter than the 5 s window: nothing can count as settled
    assert summary["metrics"]["los_below_5deg_after_s"] is None
