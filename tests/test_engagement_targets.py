"""Target kinematics as flown by the engine, against closed-form trajectories.

straight: constant velocity along heading and flight-path angle; turn: heading grows at
turn_rate_dps from start_s (positive right, i.e. heading increasing, turning from north
towards east); weave: turn rate turn_rate_dps * sin(2 pi (t - start_s) / period_s).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from smigc import simulate
from smigc.scenario import scenario_from_dict


def run(target, duration=20.0, step=0.01):
    sc = scenario_from_dict({"target": target, "simulation": {"duration_s": duration, "step_s": step}})
    res = simulate(sc)
    assert res.completed, res.message
    return res


@pytest.fixture(scope="module")
def straight():
    target = {
        "north_m": 300.0,
        "east_m": -150.0,
        "altitude_m": 1600.0,
        "speed_mps": 140.0,
        "heading_deg": 25.0,
        "flight_path_deg": 4.0,
    }
    return target, run(target)


def test_straight_target_moves_at_speed_along_heading_and_flight_path(straight):
    target, res = straight
    t = res.time_s
    v, psi, gam = target["speed_mps"], math.radians(target["heading_deg"]), math.radians(target["flight_path_deg"])
    np.testing.assert_allclose(
        res["target_north_m"], target["north_m"] + v * math.cos(gam) * math.cos(psi) * t, rtol=0, atol=1e-7
    )
    np.testing.assert_allclose(
        res["target_east_m"], target["east_m"] + v * math.cos(gam) * math.sin(psi) * t, rtol=0, atol=1e-7
    )
    np.testing.assert_allclose(
        res["target_altitude_m"], target["altitude_m"] + v * math.sin(gam) * t, rtol=0, atol=1e-7
    )
    np.testing.assert_allclose(res["target_heading_deg"], target["heading_deg"], rtol=0, atol=1e-12)
    assert t[-1] == pytest.approx(20.0, abs=1e-12)
    assert len(t) == 2001


def test_time_channel_is_integer_step_counting(straight):
    _, res = straight
    np.testing.assert_array_equal(res.time_s, np.arange(len(res.time_s)) * 0.01)


def test_turn_from_time_zero_follows_the_circle():
    target = {
        "heading_deg": 10.0,
        "speed_mps": 150.0,
        "maneuver": {"kind": "turn", "turn_rate_dps": 3.0, "start_s": 0.0},
    }
    res = run(target)
    t = res.time_s
    w = math.radians(3.0)
    psi = math.radians(10.0) + w * t
    np.testing.assert_allclose(np.radians(res["target_heading_deg"]), psi, rtol=0, atol=1e-9)
    radius = 150.0 / w
    psi0 = math.radians(10.0)
    north = 200.0 + radius * (np.sin(psi) - math.sin(psi0))
    east = 0.0 - radius * (np.cos(psi) - math.cos(psi0))
    np.testing.assert_allclose(res["target_north_m"], north, rtol=0, atol=1e-6)
    np.testing.assert_allclose(res["target_east_m"], east, rtol=0, atol=1e-6)
    np.testing.assert_allclose(res["target_altitude_m"], 1524.0, rtol=0, atol=1e-9)


@pytest.mark.parametrize("rate_dps", [3.0, -2.0])
def test_turn_rate_after_start_positive_right(rate_dps):
    """The heading grows at turn_rate after start_s; positive turns right (towards east)."""
    target = {"maneuver": {"kind": "turn", "turn_rate_dps": rate_dps, "start_s": 5.0}}
    res = run(target)
    t, hdg = res.time_s, np.radians(res["target_heading_deg"])
    before, after = t <= 5.0 - 1e-9, t >= 5.0
    np.testing.assert_allclose(hdg[before], 0.0, rtol=0, atol=1e-12)
    rate = np.diff(hdg[after]) / np.diff(t[after])
    np.testing.assert_allclose(rate, math.radians(rate_dps), rtol=1e-9)
    # right turn from north: east grows; left: east decreases
    assert math.copysign(1.0, res["target_east_m"][-1]) == math.copysign(1.0, rate_dps)
    assert abs(res["target_east_m"][-1]) > 100.0


def test_turn_heading_after_start_matches_the_analytic_heading():
    target = {"maneuver": {"kind": "turn", "turn_rate_dps": 3.0, "start_s": 5.0}}
    res = run(target)
    t, hdg = res.time_s, np.radians(res["target_heading_deg"])
    expected = math.radians(3.0) * np.clip(t - 5.0, 0.0, None)
    np.testing.assert_allclose(hdg, expected, rtol=0, atol=1e-9)


@pytest.mark.parametrize("start_s, period_s, rate_dps", [(0.0, 8.0, 6.0), (4.0, 5.0, -4.0), (2.5, 12.5, 9.0)])
def test_weave_heading_integrates_the_sine_schedule(start_s, period_s, rate_dps):
    target = {
        "heading_deg": -15.0,
        "maneuver": {"kind": "weave", "turn_rate_dps": rate_dps, "start_s": start_s, "period_s": period_s},
    }
    res = run(target)
    t = res.time_s
    w = math.radians(rate_dps)
    om = 2.0 * math.pi / period_s
    tau = np.clip(t - start_s, 0.0, None)
    expected = math.radians(-15.0) + w / om * (1.0 - np.cos(om * tau))
    np.testing.assert_allclose(np.radians(res["target_heading_deg"]), expected, rtol=0, atol=1e-9)
    # the heading really weaves: amplitude 2 w / om
    assert np.ptp(res["target_heading_deg"]) == pytest.approx(math.degrees(2.0 * abs(w) / om), rel=1e-3)


def test_weave_position_integrates_the_heading():
    """Speed along the weaving path stays the target's speed (level, constant speed)."""
    target = {"speed_mps": 130.0, "maneuver": {"kind": "weave", "turn_rate_dps": 8.0, "period_s": 6.0}}
    res = run(target, duration=12.0, step=0.005)
    t = res.time_s
    dn = np.gradient(res["target_north_m"], t, edge_order=2)
    de = np.gradient(res["target_east_m"], t, edge_order=2)
    np.testing.assert_allclose(np.hypot(dn, de), 130.0, rtol=1e-5)
    hdg = np.degrees(np.arctan2(de, dn))
    np.testing.assert_allclose(hdg[1:-1], res["target_heading_deg"][1:-1], atol=2e-3)
