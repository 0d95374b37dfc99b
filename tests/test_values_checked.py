"""Every value is checked as what it is (issue 23, item 7, and item 8's wind direction).

Text, booleans and floats are refused where a number, an integer or a boolean is meant, in
every section; every physical field is bounded by what the model can fly, so that no value
overflows into a traceback or a run that stops at t = 0 as ``non_finite``; dispersions and
envelope axes that would overflow are refused before anything is written. None of these
tests flies: the checks come before any compile.
"""

from __future__ import annotations

import json

import pytest

from smigc import cli, load_scenario
from smigc.scenario import scenario_from_dict

# (TOML text, the field the one-line message must name, a word of the reason)
REFUSED = {
    "latitude_text": ('[site]\nlatitude_deg = "30"\n', "site.latitude_deg", "number"),
    "latitude_bool": ("[site]\nlatitude_deg = true\n", "site.latitude_deg", "number"),
    "longitude_text": ('[site]\nlongitude_deg = "-86.5"\n', "site.longitude_deg", "number"),
    "shear_exponent_text": ('[wind]\nshear_exponent = "0.2"\n', "wind.shear_exponent", "number"),
    "turbulence_seed_text": ('[turbulence]\nseed = "7"\n', "turbulence.seed", "integer"),
    "turbulence_seed_float": ("[turbulence]\nseed = 7.0\n", "turbulence.seed", "integer"),
    "angular_text": ('[turbulence]\nangular = "yes"\n', "turbulence.angular", "true or false"),
    "angular_int": ("[turbulence]\nangular = 1\n", "turbulence.angular", "true or false"),
    "spacing_text": ('[turbulence]\nsample_spacing_m = "1.0"\n', "turbulence.sample_spacing_m", "number"),
    "update_every_float": ("[turbulence]\nupdate_every_steps = 2.0\n", "turbulence.update_every_steps", "integer"),
    "gust_start_text": ('[gust]\nstart_s = "1"\n', "gust.start_s", "number"),
    "gust_component_text": ('[gust]\ndirection = [0.0, "0", 1.0]\n', "gust.direction", "number"),
    "actuators_int": ("[simulation]\nactuators = 1\n", "simulation.actuators", "true or false"),
    "sensor_seed_float": ("[sensors]\nseed = 3.0\n", "sensors.seed", "integer"),
    "kind_number": ("[controller]\nkind = 1\n", "controller.kind", "string"),
    "both_table_spellings": (
        "[controller.ppg_di]\nnavigation_constant = 3.0\n[controller.ppg-di]\nnavigation_constant = 4.0\n",
        "[controller.ppg_di] and [controller.ppg-di]",
        "give one table",
    ),
    "duration_huge": ("[simulation]\nduration_s = 1e308\n", "simulation.duration_s", "100000"),
    "step_tiny": ("[simulation]\nduration_s = 1.0\nstep_s = 1e-308\n", "duration_s 1 at step_s 1e-308", "1e+308 steps"),
    "wind_huge": ("[wind]\nspeed_mps = 1e308\n", "wind.speed_mps", "100"),
    "updraft_huge": ("[wind]\nvertical_mps = -1e308\n", "wind.vertical_mps", "-50"),
    "wind_from_400": ("[wind]\nfrom_deg = 400.0\n", "wind.from_deg", "360"),
    "wind_from_minus_400": ("[wind]\nfrom_deg = -400.0\n", "wind.from_deg", "-360"),
    "ceiling_huge": ('[wind]\nshear = "power"\nshear_ceiling_m = 1e308\n', "wind.shear_ceiling_m", "15240"),
    "roughness_huge": ("[wind]\nroughness_length_m = 1e308\n", "wind.roughness_length_m", "10"),
    "gust_huge": ("[gust]\namplitude_mps = 1e308\n", "gust.amplitude_mps", "50"),
    "gust_vector_huge": ("[gust]\ndirection = [1e308, 1e308, 0.0]\n", "gust.direction", "1e+06"),
    "turbulence_sigma_huge": ("[turbulence]\nsigma_mps = 1e308\nlength_m = 500.0\n", "turbulence.sigma_mps", "30"),
    "turbulence_length_huge": ("[turbulence]\nsigma_mps = 1.0\nlength_m = 1e308\n", "turbulence.length_m", "10000"),
    "noise_speed_huge": ("[sensors]\nspeed_mps = 1e308\n", "sensors.speed_mps", "100"),
    "noise_angle_huge": ("[sensors]\nalpha_beta_deg = 1e308\n", "sensors.alpha_beta_deg", "45"),
    "noise_rates_huge": ("[sensors]\nrates_dps = 1e308\n", "sensors.rates_dps", "360"),
    "noise_position_huge": ("[sensors]\nposition_m = 1e308\n", "sensors.position_m", "10000"),
    "aero_scale_huge": ("[model]\naero_scale = 1e308\n", "model.aero_scale", "10"),
    "mass_scale_tiny": ("[model]\nmass_scale = 1e-308\n", "model.mass_scale", "0.1"),
    "target_speed_huge": ("[target]\nspeed_mps = 1e308\n", "target.speed_mps", "1000"),
    "chaser_speed_supersonic": ("[chaser]\nspeed_mps = 400.0\n", "chaser.speed_mps", "340"),
    "target_north_huge": ("[target]\nnorth_m = 1e308\n", "target.north_m", "1e+06"),
    "chaser_heading_huge": ("[chaser]\nheading_deg = 1e308\n", "chaser.heading_deg", "360"),
    "turn_rate_huge": ("[target.maneuver]\nturn_rate_dps = 1e308\n", "target.maneuver.turn_rate_dps", "90"),
    "weave_period_tiny": ("[target.maneuver]\nperiod_s = 1e-308\n", "target.maneuver.period_s", "1"),
    "bearing_huge": ("[geometry]\nlos_bearing_deg = 1e308\n", "geometry.los_bearing_deg", "360"),
    "range_huge": ("[geometry]\nrange_m = 1e308\n", "geometry.range_m", "1e+06"),
    "range_gain_huge": ("[range_keeper]\nrange_gain_per_s = 1e308\n", "range_keeper.range_gain_per_s", "100"),
    "braking_huge": ("[range_keeper]\nbraking_decel_mps2 = 1e308\n", "range_keeper.braking_decel_mps2", "100"),
}


def _number_shown(word: str) -> list[str]:
    """pydantic prints a bound as Python does (1e6 as 1000000.0): accept either spelling."""
    return {"1e+06": ["1e+06", "1000000"]}.get(word, [word])


@pytest.mark.parametrize("case", list(REFUSED))
def test_bad_values_are_refused_naming_the_field(tmp_path, case):
    text, field, word = REFUSED[case]
    path = tmp_path / f"{case}.toml"
    path.write_text(text)
    with pytest.raises(ValueError) as info:
        load_scenario(path)
    msg = str(info.value)
    assert "\n" not in msg and field in msg and any(w in msg for w in _number_shown(word)), msg


@pytest.mark.parametrize("case", ["latitude_text", "turbulence_seed_float", "both_table_spellings", "duration_huge"])
def test_the_cli_exits_2_with_one_line(tmp_path, capsys, case):
    text, field, _ = REFUSED[case]
    path = tmp_path / f"{case}.toml"
    path.write_text(text)
    assert cli.main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("smigc: error: ") and field in err[0]
    assert not (tmp_path / "out").exists()


ACCEPTED = [
    ({"site": {"latitude_deg": 30}}, lambda s: s.site.latitude_deg == 30.0),  # an int is a number
    ({"wind": {"from_deg": 360.0}}, lambda s: s.wind.from_deg == 360.0),
    ({"wind": {"from_deg": -360.0}}, lambda s: s.wind.from_deg == -360.0),
    ({"gust": {"direction": [0, 0, 1]}}, lambda s: s.gust.direction == (0.0, 0.0, 1.0)),  # a TOML list
    ({"turbulence": {"seed": 7, "angular": False}}, lambda s: s.turbulence.seed == 7 and not s.turbulence.angular),
    ({"chaser": {"speed_mps": 340.0}}, lambda s: s.chaser.speed_mps == 340.0),
    ({"model": {"aero_scale": 0.1, "mass_scale": 10.0}}, lambda s: s.model.aero_scale == 0.1),
    ({"controller": {"ppg_di": {"navigation_constant": 3.0}}}, lambda s: "ppg-di" in s.controller.tables()),
]


@pytest.mark.parametrize(("data", "check"), ACCEPTED)
def test_good_values_at_and_inside_the_bounds_are_kept(data, check):
    assert check(scenario_from_dict(data))


def test_every_scenario_field_is_strict_and_bounded():
    """No number field of any section may be lax (text converted) or unbounded (a finite float
    with no bound overflows somewhere): a new field must say what it accepts."""
    from pydantic import BaseModel

    from smigc.scenario import Scenario, section_type

    relative = {  # bounded by a rule that needs the run (check_against_run, sample-rate rules)
        "GustConfig.start_s",
        "GustConfig.length_m",
        "SensorConfig.sample_rate_hz",
        "TurbulenceConfig.sample_spacing_m",
    }
    lax, unbounded = [], []

    def walk(model: type[BaseModel]):
        for name, field in model.model_fields.items():
            sub = section_type(field.annotation)
            if sub is not None:
                walk(sub)
                continue
            text = repr(field.annotation) + repr(field.metadata)
            if not any(kind in text for kind in ("float", "int", "bool")):
                continue  # text fields (names, literals)
            bounded = any(f"{b}({b.lower()}=" in text for b in ("Gt", "Ge", "Lt", "Le"))
            if "float" in text and not bounded and f"{model.__name__}.{name}" not in relative:
                unbounded.append(f"{model.__name__}.{name}")
            try:
                model.model_validate({name: "1"})
            except ValueError:
                continue
            lax.append(f"{model.__name__}.{name}")

    walk(Scenario)
    assert not lax, f"text accepted for {lax}"
    assert not unbounded, f"no bound on {unbounded}"


def _campaign(tmp_path, spec: str) -> tuple[list[str], object]:
    toml = tmp_path / "c.toml"
    toml.write_text(f"[simulation]\nduration_s = 1.0\n[dispersions]\n{spec}\n")
    out = tmp_path / "mc"
    return ["montecarlo", str(toml), "--n", "4", "--out", str(out)], out


@pytest.mark.parametrize(
    ("spec", "words"),
    [
        ('"turbulence.seed" = { uniform = [0.0, 100.0] }', ["dispersions.turbulence.seed", "choice"]),
        ('"turbulence.seed" = { normal = [5, 1] }', ["dispersions.turbulence.seed", "integer"]),
        ('"chaser.heading_deg" = { uniform = [-1e308, 1e308] }', ["dispersions.chaser.heading_deg"]),
        ('"gust.start_s" = { uniform = [-1e308, 1e308] }', ["dispersions.gust.start_s", "largest float"]),
        ('"model.aero_scale" = { normal = [1.0, 1e308] }', ["dispersions.model.aero_scale", "largest float"]),
        ('"wind.from_deg" = { choice = [0.0, 400.0] }', ["dispersions.wind.from_deg", "400"]),
    ],
)
def test_dispersions_that_cannot_fit_are_refused_before_anything_is_written(tmp_path, capsys, spec, words):
    argv, out = _campaign(tmp_path, spec)
    assert cli.main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("smigc: error: "), err
    assert all(w in err[0] for w in words), err[0]
    assert not (out / "campaign.json").exists()


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["--duration-s", "1e308"], ["--duration-s", "100000"]),
        (["--axis", "chaser.heading_deg=0:1e308:1e-308"], ["--axis chaser.heading_deg", "at most 1,000,000"]),
        (["--axis", "chaser.heading_deg=-1e308:1e308:1"], ["--axis chaser.heading_deg", "at most 1,000,000"]),
    ],
)
def test_envelope_values_that_overflow_exit_2(tmp_path, capsys, argv, words):
    assert cli.main(["envelope", "paper", "--out", str(tmp_path / "env"), *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and all(w in err[0] for w in words), err


def test_replay_of_a_campaign_file_without_its_base_is_one_line(tmp_path, capsys):
    folder = tmp_path / "campaign"
    folder.mkdir()
    (folder / "campaign.json").write_text(json.dumps({"n": 3, "seed": 1, "controllers": ["smigc"]}))
    assert cli.main(["replay", str(folder), "--engagement", "0"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "campaign.json" in err[0] and "'base'" in err[0], err


def test_envelope_bearings_from_a_turned_nose_stay_within_the_bounds():
    """The bearing axis is relative to the chaser's nose: from a heading of 270 deg, 180 off the
    nose is 450 deg from north, stored as the same direction, 90 deg (not refused)."""
    from smigc.studies.envelope import BEARING_PATH, build_grid

    base = scenario_from_dict({"chaser": {"heading_deg": 270.0}, "simulation": {"duration_s": 1.0}})
    grid = build_grid(base, ["smigc"], {BEARING_PATH: [0.0, 90.0, 180.0]})
    stored = [grid.scenario(i).geometry.los_bearing_deg for i in range(3)]
    assert stored == [270.0, 360.0, 90.0]
