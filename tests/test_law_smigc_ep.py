"""smigc-ep, the envelope-protected SMIGC (docs/smigc-ep.md): the paper's criteria inside the
alpha and load-factor limits, capture from abeam and behind, defined for any LOS, and
parameter validation."""

from __future__ import annotations

import math

import numpy as np
import pytest

import smigc
from smigc import engine as E
from smigc import status as st
from smigc.f16.tables import packed_tables
from smigc.laws import LawError
from smigc.laws.context import observe
from smigc.laws.registry import make_law
from smigc.laws.smigc_ep import SMIGCEP
from smigc.sim import pack
from smigc.studies.batch import run as run_batch

ALPHA_LIMIT_DEG = 25.0
LOAD_LIMIT_G = 9.0


def grid_cell(
    bearing_deg: float,
    elevation_deg: float,
    range_m: float = 3000.0,
    duration_s: float = 90.0,
    speed_mps: float = 154.0,
    turn_dps: float = 0.0,
):
    """The issue's grid: straight target at ``range_m``, chaser at 4,000 m and 154 m/s.

    ``speed_mps`` sets both aircraft's speed; ``turn_dps`` makes the target turn from the start.
    """
    base = smigc.load_scenario("paper")
    data = base.model_dump()
    data["geometry"] = {"range_m": range_m, "los_bearing_deg": bearing_deg, "los_elevation_deg": elevation_deg}
    data["chaser"].update(altitude_m=4000.0, speed_mps=speed_mps)
    data["target"]["speed_mps"] = speed_mps
    if turn_dps:
        data["target"]["maneuver"].update(kind="turn", turn_rate_dps=turn_dps, start_s=0.0)
    data["simulation"]["duration_s"] = duration_s
    return type(base).model_validate(data)


@pytest.fixture(scope="module")
def paper_run():
    return smigc.simulate(smigc.load_scenario("paper"), controller="smigc-ep")


def test_registered_and_counts_its_tuning():
    law = make_law("smigc-ep")
    assert isinstance(law, SMIGCEP)
    assert SMIGCEP.tuning_parameters == 3
    assert law.alpha_max_deg == ALPHA_LIMIT_DEG and law.load_factor_max_g == LOAD_LIMIT_G


def test_paper_scenario_keeps_smigc_speed_inside_the_limits(paper_run):
    m = paper_run.metrics
    assert paper_run.status == 0
    assert m["los_below_5deg_after_s"] <= 4.0
    assert m["los_below_1deg_after_s"] <= 8.0
    assert math.isfinite(m["range_within_10m_after_s"])
    assert m["peak_alpha_deg"] <= ALPHA_LIMIT_DEG
    assert m["peak_load_factor_g"] <= LOAD_LIMIT_G


def test_diagnostics_do_not_shadow_the_standard_channels():
    from smigc.result import CHANNEL_UNITS

    assert not set(SMIGCEP.diagnostics) & set(CHANNEL_UNITS)


def test_paper_histories_stay_inside_the_limits(paper_run):
    h = paper_run.to_dataframe()
    assert np.all(np.isfinite(h["alpha_deg"])) and np.all(np.isfinite(h["load_factor_g"]))
    assert h["alpha_deg"].max() <= ALPHA_LIMIT_DEG
    assert h["load_factor_g"].max() <= LOAD_LIMIT_G
    late = h[h["time_s"] >= 8.0]
    assert late["los_error_deg"].max() < 1.0


CELLS = [
    (45.0, 15.0, {}),
    (90.0, 0.0, {}),
    (90.0, -30.0, {}),
    (180.0, 0.0, {}),
    (180.0, -30.0, {}),
    (165.0, 0.0, {"speed_mps": 220.0}),  # a 9 g pull-up at 220 m/s that used to zoom to the speed stop
    (90.0, 15.0, {"turn_dps": 3.0}),
    (180.0, 45.0, {"range_m": 1500.0}),
]


def test_grid_cells_abeam_and_behind_capture_within_the_limits():
    scenarios = [grid_cell(b, e, **kw) for b, e, kw in CELLS]
    res = run_batch(scenarios, controller="smigc-ep", histories=True)
    for i, cell in enumerate(CELLS):
        assert int(res.status[i]) == 0, (cell, res.messages[i])
        assert math.isfinite(res.metrics["los_below_1deg_after_s"][i]), cell
        assert res.metrics["peak_alpha_deg"][i] <= ALPHA_LIMIT_DEG + 1.0, cell
        assert res.metrics["peak_load_factor_g"][i] <= LOAD_LIMIT_G + 0.5, cell
        h = res.histories[i]
        assert np.max(h["alpha_deg"]) <= ALPHA_LIMIT_DEG + 1.0, cell
        assert np.max(h["load_factor_g"]) <= LOAD_LIMIT_G + 0.5, cell


def _observation(scenario):
    packed = pack(scenario, "smigc-ep")
    P = packed.params
    obs, _ = observe(
        packed.state,
        packed.trim_throttle,
        P[E.PAR.target_speed_fps],
        P[E.PAR.target_flight_path_rad],
        P[E.PAR.xcg],
        packed_tables(),
    )
    return obs


@pytest.mark.parametrize(
    "bearing_deg, elevation_deg",
    [(180.0, 0.0), (180.0, 0.001), (179.0, -60.0), (90.0, 0.0), (90.0, 89.0), (135.0, -89.0), (0.0, 0.0)],
)
def test_defined_for_any_los(bearing_deg, elevation_deg):
    """The target exactly behind, abeam, overhead or dead ahead: OK and finite commands."""
    obs = _observation(grid_cell(bearing_deg, elevation_deg))
    out, _ = SMIGCEP().step_once(obs)
    assert out.status == st.OK
    assert all(math.isfinite(c) for c in (out.aileron_deg, out.elevator_deg, out.rudder_deg))
    assert all(math.isfinite(v) for v in out.diagnostics.values())
    assert out.diagnostics["pull_cmd_g"] <= LOAD_LIMIT_G


def test_the_paper_law_is_undefined_where_smigc_ep_is_not():
    obs = _observation(grid_cell(180.0, 0.0))
    out, _ = make_law("smigc").step_once(obs)
    assert out.status == st.TARGET_ABEAM


@pytest.mark.parametrize(
    "param, value",
    [
        ("omega_n_rps", 0.0),
        ("k_per_s", -1.0),
        ("bank_gain_rps", 0.0),
        ("alpha_max_deg", 50.0),
        ("load_factor_max_g", 0.5),
        ("roll_rate_max_dps", 0.0),
        ("min_speed_mps", -10.0),
        ("closure_decel_mps2", 0.0),
        ("separation_m", 0.0),
        ("gain", 1.0),
    ],
)
def test_bad_parameters_name_the_parameter(param, value):
    with pytest.raises(LawError, match=rf"^controller\.smigc-ep\.{param}: "):
        make_law("smigc-ep", {param: value})
