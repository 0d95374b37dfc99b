"""Real air in the engagement loop: wind, gusts, turbulence, sensor latency and sample rate.

Each test states a physical fact the flown engagement must obey (the ground track is the air
track plus the wind; a vertical gust tilts the relative wind by atan(w_g / V); a seed is a
flight; a delayed sensor reports the past), independent of how the loop computes it.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import smigc
from smigc import cli
from smigc.f16 import kernels
from smigc.f16.tables import packed_tables
from smigc.scenario import load_scenario, scenario_from_dict
from smigc.studies import batch

PAPER = load_scenario("paper").model_dump()


def scenario(**sections) -> smigc.Scenario:
    data = {key: dict(value) if isinstance(value, dict) else value for key, value in PAPER.items()}
    for key, value in sections.items():
        data[key] = {**data.get(key, {}), **value} if isinstance(data.get(key), dict) else value
    return scenario_from_dict(data)


def test_steady_wind_moves_the_ground_track_by_the_wind_and_nothing_else():
    """With the target drifting with the air mass, the engagement seen from the air mass is
    the still-air one, so the chaser's ground track is its still-air track plus wind * t."""
    wind_mps, from_deg = 12.0, 250.0  # blows towards 70 deg
    wn = -wind_mps * math.cos(math.radians(from_deg))
    we = -wind_mps * math.sin(math.radians(from_deg))
    short = {"duration_s": 40.0}
    still = smigc.simulate(scenario(simulation=short))
    vn, ve = 154.0 + wn, we  # the paper's target flies north at 154 m/s
    windy = smigc.simulate(
        scenario(
            simulation=short,
            wind={"speed_mps": wind_mps, "from_deg": from_deg},
            target={"speed_mps": math.hypot(vn, ve), "heading_deg": math.degrees(math.atan2(ve, vn))},
        )
    )
    assert still.completed and windy.completed
    t = still.time_s
    np.testing.assert_allclose(windy["north_m"] - still["north_m"], wn * t, atol=1e-6)
    np.testing.assert_allclose(windy["east_m"] - still["east_m"], we * t, atol=1e-6)
    np.testing.assert_allclose(windy["altitude_m"], still["altitude_m"], atol=1e-6)
    for name in ("speed_mps", "alpha_deg", "range_m", "los_error_deg", "elevator_cmd_deg"):
        np.testing.assert_allclose(windy[name], still[name], rtol=1e-9, atol=1e-9, err_msg=name)
    np.testing.assert_allclose(windy["wind_north_mps"], wn, atol=1e-12)
    np.testing.assert_allclose(windy["wind_east_mps"], we, atol=1e-12)
    ground = np.hypot(np.gradient(windy["north_m"], t), np.gradient(windy["east_m"], t))  # horizontal
    np.testing.assert_allclose(windy["ground_speed_mps"][5:-5], ground[5:-5], rtol=2e-3)
    assert not np.allclose(windy["ground_speed_mps"], windy["speed_mps"], rtol=1e-3)


def test_a_vertical_gust_tilts_the_relative_wind_by_atan_wg_over_v():
    """The plant evaluates the aerodynamics at the air-relative alpha: on a frozen aircraft the
    gust's w_g changes the aerodynamic alpha by -atan(w_g / V) (w_g > 0: air moving to the belly)."""
    T = packed_tables()
    vt, alpha = 500.0, math.radians(4.0)
    x = np.array([vt, alpha, 0.0, 0.0, alpha, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 5000.0, 40.0])
    for wg in (15.0, -30.0):
        air = np.zeros(kernels.AIR_SIZE)
        air[5] = wg
        kernels.gust_angles(x, air)
        xd = np.empty(13)
        got = kernels.xdot_scaled(x, 0.5, -2.0, 0.0, 0.0, 0.35, T, xd, 1.0, 1.0, 1.0, 1.0, air)
        u, w = vt * math.cos(alpha), vt * math.sin(alpha) - wg
        alpha_air = math.atan2(w, u)
        assert alpha_air - alpha == pytest.approx(-math.atan(wg * math.cos(alpha) / (vt - wg * math.sin(alpha))))
        x_air = x.copy()
        x_air[0], x_air[1] = math.hypot(u, w), alpha_air
        want = kernels.xdot_scaled(x_air, 0.5, -2.0, 0.0, 0.0, 0.35, T, np.empty(13), 1.0, 1.0, 1.0, 1.0)
        np.testing.assert_allclose(got[:6], want[:6], rtol=1e-12)
        still = kernels.xdot_scaled(x, 0.5, -2.0, 0.0, 0.0, 0.35, T, np.empty(13), 1.0, 1.0, 1.0, 1.0)
        assert abs(got[5] - still[5]) > 1e-3  # CZ really moved


def test_the_discrete_gust_bump_peaks_at_its_amplitude_halfway_through_it():
    gust = {"start_s": 10.0, "length_m": 600.0, "amplitude_mps": 8.0, "direction": "w"}
    gust["shape"] = "one-minus-cosine-bump"
    r = smigc.simulate(scenario(simulation={"duration_s": 20.0}, gust=gust))
    w = r["gust_w_mps"]
    assert w.max() == pytest.approx(8.0, rel=1e-3)
    t = r.time_s
    t_peak = t[np.argmax(w)]
    flown = np.cumsum(np.where(t >= 10.0, r["speed_mps"], 0.0)) * 0.01  # distance through the air since the start
    t_half = t[np.searchsorted(flown, 300.0)]
    assert abs(t_peak - t_half) <= 0.02  # half the gust's length flown at the chaser's airspeed
    assert (w[r.time_s < 10.0] == 0.0).all()
    assert r.completed


@pytest.mark.parametrize("model", ["dryden", "von-karman"])
def test_a_turbulence_seed_is_a_flight(model):
    short = {"duration_s": 20.0}
    a = smigc.simulate(scenario(simulation=short, turbulence={"model": model, "intensity": "moderate", "seed": 5}))
    b = smigc.simulate(scenario(simulation=short, turbulence={"model": model, "intensity": "moderate", "seed": 5}))
    c = smigc.simulate(scenario(simulation=short, turbulence={"model": model, "intensity": "moderate", "seed": 6}))
    for name in ("gust_u_mps", "gust_w_mps", "gust_q_rps", "alpha_deg", "los_error_deg"):
        np.testing.assert_array_equal(a[name], b[name])
    assert not np.array_equal(a["gust_w_mps"], c["gust_w_mps"])
    assert np.std(a["gust_w_mps"]) > 0.5
    many = batch.run(
        [scenario(simulation=short, turbulence={"model": model, "intensity": "moderate", "seed": 5})] * 2,
        histories=True,
    )
    np.testing.assert_array_equal(many.histories[1]["alpha_deg"], a["alpha_deg"])


def test_stronger_turbulence_disturbs_more():
    short = {"duration_s": 30.0}
    spread = []
    for intensity in ("light", "moderate", "severe"):
        r = smigc.simulate(scenario(simulation=short, turbulence={"intensity": intensity, "seed": 2}), "ppg-di")
        spread.append(float(np.std(r["gust_w_mps"])))
    assert spread[0] < spread[1] < spread[2]


RECORDER = """
from numba import njit
from smigc.laws import Law, LawParams, OBS, OK

@njit(cache=True)
def record_step(obs, params, state, tables, cmd_deg, diag):
    cmd_deg[0] = 0.0
    cmd_deg[1] = -2.0 + 0.001 * obs[OBS.time_s]
    cmd_deg[2] = 0.0
    diag[0] = obs[OBS.time_s]
    diag[1] = obs[OBS.alpha_rad]
    diag[2] = obs[OBS.step_s]
    return OK

class Recorder(Law):
    name = "recorder"
    Params = LawParams
    diagnostics = ("seen_time_s", "seen_alpha_rad", "seen_step_s")
    step = record_step
"""


@pytest.fixture(scope="module")
def recorder(tmp_path_factory):
    path = tmp_path_factory.mktemp("laws") / "recorder.py"
    path.write_text(RECORDER)
    return f"{path}:Recorder"


def test_under_latency_the_law_sees_the_state_of_latency_s_ago(recorder):
    r = smigc.simulate(scenario(simulation={"duration_s": 3.0}, sensors={"latency_s": 0.05}), recorder)
    t, seen = r.time_s, r["seen_time_s"]
    late = t >= 0.05 - 1e-9
    np.testing.assert_allclose(seen[late], t[late] - 0.05, atol=1e-9)
    assert (seen[~late] == 0.0).all()
    alpha_rad = np.radians(r["alpha_deg"])
    np.testing.assert_allclose(r["seen_alpha_rad"][5:], alpha_rad[:-5], rtol=0, atol=1e-12)


def test_at_a_lower_sample_rate_the_law_runs_every_n_steps_and_holds_its_command(recorder):
    r = smigc.simulate(scenario(simulation={"duration_s": 2.0}, sensors={"sample_rate_hz": 25.0}), recorder)
    k = np.arange(len(r.time_s))
    np.testing.assert_allclose(r["seen_time_s"], (k // 4) * 4 * 0.01, atol=1e-12)
    assert r["seen_step_s"] == pytest.approx(0.04)
    el = r["elevator_cmd_deg"]
    changes = np.flatnonzero(np.diff(el) != 0.0) + 1
    assert (changes % 4 == 0).all() and len(changes) > 10


BAD = [
    ("[wind]\nspeed_mps = -3.0\n", "wind.speed_mps"),
    ('[turbulence]\nmodel = "kolmogorov"\n', "turbulence.model"),
    ('[turbulence]\nintensity = "extreme"\n', "turbulence.intensity"),
    ("[turbulence]\nsample_spacing_m = -1.0\n", "turbulence.sample_spacing_m"),
    ("[turbulence]\nsample_spacing_m = 20.0\n", "turbulence.sample_spacing_m"),
    ("[gust]\nstart_s = 120.0\nlength_m = 5000.0\namplitude_mps = 5.0\n", "gust.length_m"),
    ("[sensors]\nlatency_s = -0.01\n", "sensors.latency_s"),
    ("[sensors]\nlatency_s = 500.0\n", "sensors.latency_s"),
    ("[sensors]\nsample_rate_hz = 400.0\n", "sensors.sample_rate_hz"),
]


@pytest.mark.parametrize("text, field", BAD)
def test_bad_air_and_sensor_settings_exit_2_naming_the_field(text, field, tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    assert cli.main(["run", str(path), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and field in err, err


def test_air_settings_are_dispersible():
    from smigc.studies.dispersions import parse_dispersions, sample_member

    base = load_scenario("paper")
    spec = parse_dispersions(
        {
            "wind.speed_mps": {"uniform": [0.0, 20.0]},
            "turbulence.intensity": {"choice": ["light", "moderate", "severe"]},
        }
    )
    values, member = sample_member(base, spec, 1, 3)
    assert member.wind.speed_mps == values["wind.speed_mps"]
    assert member.turbulence.intensity == values["turbulence.intensity"]


def test_each_campaign_member_flies_its_own_turbulence_unless_the_seed_is_dispersed():
    from smigc.studies.dispersions import parse_dispersions, sample_member

    base = scenario(turbulence={"intensity": "moderate", "seed": 4})
    spec = parse_dispersions({"wind.speed_mps": {"uniform": [0.0, 5.0]}})
    seeds = {sample_member(base, spec, 9, i)[1].turbulence.seed for i in range(5)}
    assert len(seeds) == 5
    assert sample_member(base, spec, 9, 2)[1].turbulence.seed == sample_member(base, spec, 9, 2)[1].turbulence.seed
    fixed = parse_dispersions({"turbulence.seed": {"choice": [11]}})
    assert {sample_member(base, fixed, 9, i)[1].turbulence.seed for i in range(3)} == {11}


def test_a_batch_in_real_air_flies_each_member_as_its_single_run():
    """Each member of a batch (several to a thread's queue) equals its single run's history, bit
    for bit, in steady wind, in turbulence updated every 1, 2 and 3 steps (both models), and in
    turbulence with model error and sensor noise."""
    short = {"duration_s": 8.0}
    turb = {"intensity": "moderate"}
    members = [
        scenario(simulation=short, wind={"speed_mps": 9.0, "from_deg": 200.0}),
        scenario(simulation=short, turbulence={**turb, "model": "dryden", "seed": 1}),
        scenario(simulation=short, turbulence={**turb, "model": "von-karman", "seed": 2, "update_every_steps": 3}),
        scenario(simulation=short, turbulence={**turb, "model": "dryden", "seed": 3, "update_every_steps": 1}),
        scenario(
            simulation=short,
            turbulence={**turb, "model": "dryden", "seed": 4},
            model={"aero_scale": 1.04, "control_scale": 0.95},
            sensors={"seed": 5, "attitude_deg": 0.1, "rates_dps": 0.2},
        ),
        scenario(simulation=short, turbulence={**turb, "model": "von-karman", "seed": 6}, model={"aero_scale": 0.97}),
    ]
    many = batch.run(members, histories=True)
    for i, member in enumerate(members):
        single = smigc.simulate(member)
        assert set(many.histories[i]) == set(single.channels)
        for name, values in single.channels.items():
            np.testing.assert_array_equal(many.histories[i][name], values, err_msg=f"member {i}: {name}")
