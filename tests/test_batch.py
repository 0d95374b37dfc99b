"""The batch engine (``smigc.studies.batch.run``): members equal single runs, bounded memory.

Expected values come from flying each scenario alone with :func:`smigc.simulate` (the
single-run path), never from the batch itself.
"""

from __future__ import annotations

import copy
import json
import math
import os
import subprocess
import sys
import textwrap

import numba
import numpy as np
import pytest

import smigc
from smigc import engine as E
from smigc.engine.metrics import METRIC_NAMES
from smigc.result import Status
from smigc.scenario import load_scenario, scenario_from_dict
from smigc.studies import batch

PAPER = load_scenario("paper").model_dump(mode="python")


def make(**updates):
    """The paper scenario with ``section__field=value`` updates (dotted by ``__``)."""
    data = copy.deepcopy(PAPER)
    for key, value in updates.items():
        node = data
        parts = key.split("__")
        for part in parts[:-1]:
            node = node.setdefault(part, {})
        node[parts[-1]] = value
    return scenario_from_dict(data)


def same(a: float, b: float) -> bool:
    """Exact equality, NaN equal to NaN."""
    return (math.isnan(a) and math.isnan(b)) or a == b


def assert_metrics_equal(got: dict, want: dict, where=""):
    assert set(got) == set(want) == set(METRIC_NAMES), where
    bad = {k: (got[k], want[k]) for k in METRIC_NAMES if not same(float(got[k]), float(want[k]))}
    assert not bad, f"{where}: metrics differ {bad}"


# Varied engagements: laws, geometry, manoeuvres, step sizes and durations, tables,
# actuators, model error and sensor noise; one departs, one cannot be trimmed.
CASES = {
    "paper-smigc-30s": dict(simulation__duration_s=30.0),
    "paper-ppgdi-25s": dict(simulation__duration_s=25.0, controller__kind="ppg-di"),
    "departs-omega2.2": dict(simulation__duration_s=30.0, controller__smigc__omega_n_rps=2.2),
    "untrimmable-40mps": dict(simulation__duration_s=30.0, chaser__speed_mps=40.0),
    "turn-step0.02": dict(
        simulation__duration_s=20.0,
        simulation__step_s=0.02,
        target__maneuver__kind="turn",
        target__maneuver__turn_rate_dps=3.0,
        target__maneuver__start_s=5.0,
    ),
    "weave-ppgdi-step0.005": dict(
        simulation__duration_s=12.0,
        simulation__step_s=0.005,
        controller__kind="ppg-di",
        target__maneuver__kind="weave",
        target__maneuver__turn_rate_dps=4.0,
        target__maneuver__period_s=8.0,
    ),
    "geometry-heading": dict(
        simulation__duration_s=25.0,
        geometry__range_m=3000.0,
        geometry__los_bearing_deg=45.0,
        geometry__los_elevation_deg=15.0,
        chaser__heading_deg=10.0,
    ),
    "aerobench-tables": dict(simulation__duration_s=20.0, simulation__tables="aerobench"),
    "no-actuators": dict(simulation__duration_s=15.0, simulation__actuators=False),
    "model-error-noise": dict(
        simulation__duration_s=20.0,
        model__aero_scale=1.05,
        model__control_scale=0.9,
        model__mass_scale=1.1,
        model__inertia_scale=0.95,
        sensors__seed=7,
        sensors__attitude_deg=0.2,
        sensors__rates_dps=0.3,
        sensors__speed_mps=0.5,
    ),
    "ppgdi-noise-climb": dict(
        simulation__duration_s=22.0,
        controller__kind="ppg-di",
        chaser__altitude_m=1000.0,
        target__flight_path_deg=5.0,
        range_keeper__desired_range_m=300.0,
        sensors__seed=11,
        sensors__alpha_beta_deg=0.1,
        sensors__position_m=2.0,
    ),
    "tiny-0.05s": dict(simulation__duration_s=0.05),
    "model-error-ppgdi": dict(  # model error without noise: the observation's pair pass
        simulation__duration_s=20.0,
        controller__kind="ppg-di",
        model__aero_scale=0.95,
        model__control_scale=1.1,
        model__mass_scale=0.9,
        model__inertia_scale=1.05,
    ),
}
NAMES = list(CASES)
UNTRIMMABLE = NAMES.index("untrimmable-40mps")
DEPARTING = NAMES.index("departs-omega2.2")


@pytest.fixture(scope="module")
def scenarios():
    return [make(**CASES[name]) for name in NAMES]


@pytest.fixture(scope="module")
def singles(scenarios):
    """Each scenario flown alone (None where it cannot be flown, with the reason)."""
    out = []
    for s in scenarios:
        try:
            out.append(smigc.simulate(s))
        except ValueError as exc:
            out.append(str(exc))
    return out


@pytest.fixture(scope="module")
def batched(scenarios):
    return batch.run(scenarios, histories=True)


def test_cases_cover_completed_departed_and_unflown(singles):
    assert isinstance(singles[UNTRIMMABLE], str) and "trim" in singles[UNTRIMMABLE]
    flown = [r for r in singles if not isinstance(r, str)]
    assert len(flown) == len(NAMES) - 1
    assert any(r.status == Status.COMPLETED for r in flown)
    assert singles[DEPARTING].status == Status.ALPHA_OUT_OF_TABLES
    assert {r.controller for r in flown} == {"smigc", "ppg-di"}


def test_members_equal_single_runs(batched, singles):
    assert len(batched) == len(NAMES)
    for i, (name, single) in enumerate(zip(NAMES, singles, strict=True)):
        if isinstance(single, str):
            continue
        assert batched.status[i] == int(single.status), name
        assert batched.messages[i] == single.message, name
        assert batched.controllers[i] == single.controller, name
        assert batched.tuning_parameters[i] == single.tuning_parameters, name
        got = {k: float(v[i]) for k, v in batched.metrics.items()}
        assert_metrics_equal(got, single.metrics, name)
        member = batched.member(i)
        assert member.status == single.status and member.message == single.message
        assert_metrics_equal(member.metrics, single.metrics, name)


def test_member_histories_bit_identical(batched, singles):
    for i, (name, single) in enumerate(zip(NAMES, singles, strict=True)):
        if isinstance(single, str):
            assert batched.histories[i] == {}
            continue
        hist = batched.histories[i]
        assert set(hist) == set(single.channels), name
        n = len(single.channels["time_s"])
        for ch, values in single.channels.items():
            assert hist[ch].shape == (n,), (name, ch)
            np.testing.assert_array_equal(hist[ch], values, err_msg=f"{name}: {ch}")


def test_different_steps_and_durations_keep_their_own_length(batched, scenarios):
    for i, s in enumerate(scenarios):
        if i == UNTRIMMABLE:
            continue
        t = batched.histories[i]["time_s"]
        dt = s.simulation.step_s
        assert t[0] == 0.0
        assert np.allclose(np.diff(t), dt, rtol=1e-9, atol=1e-12), NAMES[i]
        if batched.status[i] == int(Status.COMPLETED):
            assert len(t) == s.simulation.n_steps + 1, NAMES[i]
            assert t[-1] == pytest.approx(s.simulation.duration_s, abs=1e-9)
            assert batched.metrics["flown_s"][i] == pytest.approx(s.simulation.duration_s, abs=1e-9)


def test_untrimmable_member_is_not_flown_with_a_reason(batched, singles):
    i = UNTRIMMABLE
    assert batched.status[i] == batch.NOT_FLOWN
    assert i in batched.errors and batched.errors[i] == singles[i]
    assert "40" in batched.errors[i] and "trim" in batched.errors[i]
    assert batched.messages[i] == batched.errors[i]
    assert all(math.isnan(batched.metrics[name][i]) for name in METRIC_NAMES)
    assert set(batched.errors) == {i}
    frame = batched.to_dataframe()
    assert len(frame) == len(NAMES)
    assert frame["status"][i] == "not_flown"
    assert frame["status"][DEPARTING] == "alpha_out_of_tables"
    assert frame["status"][0] == "completed"
    assert set(METRIC_NAMES) <= set(frame.columns)


def test_member_of_unflown_engagement_reports_its_reason(batched):
    try:
        batched.member(UNTRIMMABLE)
    except ValueError as exc:
        assert "trim" in str(exc)
    else:  # returning a Result is fine too, as long as it says why
        assert "trim" in batched.member(UNTRIMMABLE).message


def test_batch_without_histories_gives_the_same_metrics(scenarios, singles):
    flat = batch.run(scenarios)
    assert flat.histories is None
    for i, single in enumerate(singles):
        if isinstance(single, str):
            assert flat.status[i] == batch.NOT_FLOWN
            continue
        assert flat.status[i] == int(single.status)
        assert_metrics_equal({k: float(v[i]) for k, v in flat.metrics.items()}, single.metrics, NAMES[i])


def test_batch_order_does_not_matter(scenarios, batched):
    order = list(reversed(range(len(scenarios))))
    rev = batch.run([scenarios[i] for i in order])
    for j, i in enumerate(order):
        assert rev.status[j] == batched.status[i]
        got = {k: float(v[j]) for k, v in rev.metrics.items()}
        assert_metrics_equal(got, {k: float(v[i]) for k, v in batched.metrics.items()}, NAMES[i])


def test_controller_override_equals_single_override(scenarios):
    picks = [NAMES.index("paper-smigc-30s"), NAMES.index("weave-ppgdi-step0.005"), NAMES.index("no-actuators")]
    subset = [scenarios[i] for i in picks]
    flown = batch.run(subset, controller="ppg-di")
    for j, s in enumerate(subset):
        single = smigc.simulate(s, "ppg-di")
        assert flown.controllers[j] == "ppg-di"
        assert flown.status[j] == int(single.status)
        assert_metrics_equal({k: float(v[j]) for k, v in flown.metrics.items()}, single.metrics, str(j))


def test_overrides_act_like_the_scenario_fields():
    base = make(simulation__duration_s=20.0)
    want = smigc.simulate(make(simulation__duration_s=20.0, model__aero_scale=1.07, model__mass_scale=0.93))
    nominal = smigc.simulate(base)
    flown = batch.run([base, base], overrides=[{E.PAR.aero_scale: 1.07, E.PAR.mass_scale: 0.93}, {}])
    assert_metrics_equal({k: float(v[0]) for k, v in flown.metrics.items()}, want.metrics, "override")
    assert_metrics_equal({k: float(v[1]) for k, v in flown.metrics.items()}, nominal.metrics, "no override")
    assert want.metrics["peak_alpha_deg"] != nominal.metrics["peak_alpha_deg"]


def test_across_the_sub_batch_boundary_and_thread_counts():
    """More members than one compiled call takes; result independent of numba's threads."""
    n = batch.SUB_BATCH + 20
    headings = np.linspace(-20.0, 20.0, n)
    scenarios = [make(simulation__duration_s=0.4, chaser__heading_deg=float(h)) for h in headings]
    flown = batch.run(scenarios)
    old = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one_thread = batch.run(scenarios)
    finally:
        numba.set_num_threads(old)
    for name in METRIC_NAMES:
        np.testing.assert_array_equal(flown.metrics[name], one_thread.metrics[name], err_msg=name)
    np.testing.assert_array_equal(flown.status, one_thread.status)
    for i in (0, 1, batch.SUB_BATCH - 1, batch.SUB_BATCH, n - 1):
        single = smigc.simulate(scenarios[i])
        assert flown.status[i] == int(single.status)
        assert_metrics_equal({k: float(v[i]) for k, v in flown.metrics.items()}, single.metrics, str(i))
    # members really differ (the heading reached each one)
    assert len(set(flown.metrics["initial_los_error_deg"].tolist())) > n // 2


@pytest.mark.parametrize("m", [2, 3, 7, 8, 9, 31, 240, 1001])
def test_guided_scheduling_flies_every_row_once_and_ends_on_single_rows(monkeypatch, m):
    """fly_arrays hands each row to exactly one call, the calls shrink as the batch drains,
    and the last ones are one row long (so the last thread waits for at most one flight)."""
    calls = []

    def fake_run(step_fn, air_fn, S, C, P, T, LP, LS, AP, AS, M, rows, hist):
        assert rows.dtype == np.int64 and rows.flags.c_contiguous
        calls.append(rows.copy())
        M[rows, 0] += 1.0

    monkeypatch.setattr(batch.E, "rows_kernel", lambda: fake_run)
    monkeypatch.setattr(batch.E, "air_kernel", lambda air_on: None)
    monkeypatch.setattr(batch, "threads", lambda: 2)
    S, M = np.zeros((m, 3)), np.zeros((m, 1))
    AP = np.zeros((m, 1))
    batch.fly_arrays(None, S, S, S, None, S, S, AP, AP, M, 0, None)
    np.testing.assert_array_equal(M[:, 0], np.ones(m))
    sizes = sorted((len(c) for c in calls), reverse=True)
    assert sizes[-1] == 1
    assert sizes[0] <= max(1, m // (batch.QUEUES_PER_THREAD * 2))
    assert all(np.array_equal(c, np.arange(c[0], c[0] + len(c))) for c in calls)  # contiguous runs


_MEMORY_SCRIPT = textwrap.dedent(
    """
    import copy, json, resource, sys
    from smigc.studies import batch
    from smigc.scenario import load_scenario, scenario_from_dict

    n = int(sys.argv[1])
    base = load_scenario("paper").model_dump(mode="python")
    variants = []
    for j in range(16):
        d = copy.deepcopy(base)
        d["simulation"]["duration_s"] = 0.5
        d["chaser"]["heading_deg"] = float(j)
        variants.append(scenario_from_dict(d))
    scenarios = [variants[i % len(variants)] for i in range(n)]
    batch.run(scenarios[:600])  # warm up: compiled code, threads, first sub-batches
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    result = batch.run(scenarios)
    after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    arrays = result.status.nbytes + sum(v.nbytes for v in result.metrics.values())
    strings = sum(sys.getsizeof(m) for m in result.messages)
    print(json.dumps({
        "growth_kib": after - before,
        "array_bytes": arrays,
        "string_bytes": strings,
        "n": len(result),
        "histories": result.histories is None,
        "completed": int((result.status == 0).sum()),
        "rows": float(result.metrics["flown_s"].min()),
    }))
    """
)


def test_memory_of_a_large_batch_without_histories_is_bounded():
    """20,000 engagements of 50 steps without histories: the peak RSS growth, scaled to
    100,000, stays far below a few hundred MB, and the kept arrays are O(1 kB) each.

    Histories of these 50-step engagements would need ~15 kB each (300 MB here), so a
    batch that allocated them anyway would fail the bound."""
    n = 20_000
    env = {**os.environ, "PYTHONHASHSEED": "0"}
    proc = subprocess.run(
        [sys.executable, "-c", _MEMORY_SCRIPT, str(n)], capture_output=True, text=True, timeout=300, env=env
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    info = json.loads(proc.stdout.strip().splitlines()[-1])
    assert info["n"] == n and info["histories"] is True
    assert info["completed"] == n and info["rows"] == pytest.approx(0.5)
    growth_mb = info["growth_kib"] / 1024.0
    assert growth_mb * (100_000 / n) < 300.0, f"peak RSS grew {growth_mb:.1f} MB for {n} engagements"
    assert growth_mb < 60.0
    per_engagement = (info["array_bytes"] + info["string_bytes"]) / n
    assert per_engagement < 1024, per_engagement
