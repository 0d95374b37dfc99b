"""A law that fails is a stop of its own (issue 23, item 6), with the flight so far.

The law here is a small file in a temporary folder, loaded as a user loads theirs
(``path/file.py:Class``). It holds an elevator command until ``fail_after_s``, then fails
the way its ``mode`` says: raise ZeroDivisionError (a float divided by zero in compiled code),
raise ValueError, or return ``code``. Each failure must end the run as ``law_error`` at that
time, with a message naming the law, what it did and the time, the history up to the step
before, and (for ``smigc run``) every file a stop writes.
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

import smigc
from smigc import cli
from smigc.laws import make_law
from smigc.scenario import scenario_from_dict
from smigc.studies import batch

FLAKY_LAW = """
from numba import njit
from pydantic import Field
from smigc.laws import Law, LawParams, OBS, OK

class FlakyParams(LawParams):
    fail_after_s: float = Field(0.5, description="fail from this time on")
    mode: int = Field(0, description="0 divide by zero, 1 raise ValueError, 2 return code")
    code: int = Field(0, description="the code returned in mode 2")

@njit(cache=True)
def flaky_step(obs, params, state, tables, cmd_deg, diag):
    t = obs[OBS.time_s]
    cmd_deg[0] = 0.0
    cmd_deg[1] = -2.0
    cmd_deg[2] = 0.0
    if t < params[0]:
        return OK
    mode = int(params[1])
    if mode == 0:
        return int(1.0 / (t - t))
    if mode == 1:
        raise ValueError("the gain left its range\\nsecond line")
    return int(params[2])

class Flaky(Law):
    name = "flaky"
    Params = FlakyParams
    stop_reasons = {101: "asked to stop"}
    step = flaky_step
"""

FAIL_AFTER_S = 0.5
DURATION_S = 1.0
STEP_S = 0.01

CASES = [
    pytest.param({"mode": 0}, "raised ZeroDivisionError: division by zero", id="zero-division"),
    pytest.param({"mode": 1}, "raised ValueError: the gain left its range", id="value-error"),
    pytest.param({"mode": 2, "code": 10}, "returned 10", id="code-10"),
    pytest.param({"mode": 2, "code": 50}, "returned 50, not a stop code", id="code-50"),
    pytest.param({"mode": 2, "code": 1}, "returned 1, the engine's code for alpha_out_of_tables", id="code-1"),
    pytest.param({"mode": 2, "code": -1}, "returned -1, the engine's code for running", id="code-minus-1"),
    pytest.param({"mode": 2, "code": 150}, "returned 150, a code its stop_reasons do not name", id="code-150"),
]


@pytest.fixture(scope="module")
def flaky_spec(tmp_path_factory):
    path = tmp_path_factory.mktemp("laws") / "flaky_law.py"
    path.write_text(FLAKY_LAW)
    return f"{path}:Flaky"


def scenario(**extra):
    return scenario_from_dict({"simulation": {"duration_s": DURATION_S, "step_s": STEP_S}, **extra})


def check_failure(status, message, expected):
    assert status == "law_error"
    assert message.startswith("law 'flaky' failed at t = 0.50 s: its step ")
    assert expected in message
    assert "\n" not in message and "second line" not in message


@pytest.mark.parametrize(("params", "expected"), CASES)
def test_a_failing_step_stops_the_run_as_law_error_with_the_flight_so_far(flaky_spec, params, expected):
    result = smigc.simulate(scenario(), make_law(flaky_spec, params))
    check_failure(result.status, result.message, expected)
    assert result.metrics["stop_time_s"] == pytest.approx(FAIL_AFTER_S)
    np.testing.assert_allclose(result.time_s, np.arange(0.0, FAIL_AFTER_S - STEP_S / 2, STEP_S), atol=1e-12)
    assert (result["elevator_cmd_deg"] == -2.0).all()


def test_a_declared_code_is_still_the_laws_own_stop(flaky_spec):
    result = smigc.simulate(scenario(), make_law(flaky_spec, {"mode": 2, "code": 101}))
    assert result.status == "law_stop" and result.message == "flaky stopped: asked to stop at t = 0.50 s"


def test_engine_codes_a_law_may_return_keep_their_meaning(flaky_spec):
    result = smigc.simulate(scenario(), make_law(flaky_spec, {"mode": 2, "code": 5}))
    assert result.status == "singular_control"


def test_batch_members_fail_alone_and_say_why(flaky_spec):
    """One batch of one law, each member with its own failure: the failing members stop as
    law_error with their single run's message and history; the member that does not fail flies on."""
    tables = [p.values[0] for p in CASES] + [{"fail_after_s": 1e9}]
    scenarios = [scenario(controller={"kind": flaky_spec, "flaky": t}) for t in tables]
    flown = batch.run(scenarios, histories=True)
    for i, case in enumerate(CASES):
        check_failure(flown.member(i).status, flown.messages[i], case.values[1])
        alone = smigc.simulate(scenarios[i])
        assert flown.messages[i] == alone.message
        np.testing.assert_array_equal(flown.histories[i]["alpha_deg"], alone["alpha_deg"])
    assert flown.member(len(CASES)).status == "completed"


def test_smigc_run_writes_every_file_of_a_law_error(flaky_spec, tmp_path, capsys):
    toml = tmp_path / "flaky.toml"
    toml.write_text(
        f'[simulation]\nduration_s = {DURATION_S}\n[controller]\nkind = "{flaky_spec}"\n[controller.flaky]\nmode = 1\n'
    )
    out = tmp_path / "out"
    assert cli.main(["run", str(toml), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "law_error - law 'flaky' failed at t = 0.50 s: its step raised ValueError" in printed
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "law_error" and "the gain left its range" in summary["message"]
    rows = (out / "history.csv").read_text().strip().splitlines()
    assert len(rows) == 1 + round(FAIL_AFTER_S / STEP_S)
    assert list(out.glob("*.png"))


def test_monte_carlo_members_that_fail_are_law_errors(flaky_spec, tmp_path):
    toml = tmp_path / "campaign.toml"
    toml.write_text(
        f'[simulation]\nduration_s = {DURATION_S}\n[controller]\nkind = "{flaky_spec}"\n'
        '[dispersions]\n"simulation.duration_s" = { choice = [0.3, 1.0] }\n'
    )
    out = tmp_path / "mc"
    assert cli.main(["montecarlo", str(toml), "--n", "6", "--out", str(out)]) == 0
    frame = pd.read_parquet(out / "results.parquet")
    failed = frame[frame["simulation.duration_s"] == 1.0]
    assert len(failed) > 0 and (frame["simulation.duration_s"] == 0.3).any()
    assert set(failed["status"]) == {"law_error"}
    expected = "law 'flaky' failed at t = 0.50 s: its step raised ZeroDivisionError"
    assert all(m.startswith(expected) for m in failed["message"])
    assert set(frame.loc[frame["simulation.duration_s"] == 0.3, "status"]) == {"completed"}
