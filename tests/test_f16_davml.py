"""NASA's DAVE-ML (ANSI/AIAA S-119) F-16 as a second opinion on our tables.

NASA's NESC check-case package (nasa/simupy-flight) publishes the Stevens & Lewis F-16 as
DAVE-ML with static check shots: 16 of the six aerodynamic coefficients (F16_aero.dml) and 9 of
the thrust (F16_prop.dml). Only those shots are vendored, in tests/data/nasa_f16_s119/ (its
README gives provenance and licence). Every shot is run through our kernels with each table
set. ``nasa-s119`` reproduces every value to NASA's own tolerance; ``textbook`` (the default)
differs in exactly one coefficient and one thrust, by amounts worked out below by hand from
the differing table entries; ``aerobench`` differs in CZ.

Mapping (checked against the units the files declare, see ``test_the_units_are_the_ones_we_map``):
DAVE-ML alpha, beta, surfaces in deg, rates in rad/s, airspeed ft/s; our kernel takes alpha and
beta in rad (converted back to deg with the model's own 57.29578), the rest as given. The
DAVE-ML coefficients are body-axis (X forward, Y right, Z down; roll right wing down, pitch
nose up, yaw nose right, as ours) about the moment reference centre at 0.35 chord, so ours
are taken with the c.g. there (xcg = 0.35: no moment transfer). Thrust: PWR in percent is our
engine power state, altitude ft, Mach.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from smigc.f16 import kernels
from smigc.f16.tables import TABLE_SETS, packed_tables

DATA = json.loads((Path(__file__).parent / "data" / "nasa_f16_s119" / "checkcases.json").read_text())
AERO = DATA["F16_aero.dml"]
PROP = DATA["F16_prop.dml"]
GEOMETRY = ("referenceWingChord", "referenceWingSpan", "referenceWingArea")
SKEWED = "Skewed inputs"
CORNER = "lower RIGHT corner of envelope, max power"

# DAVE-ML output name -> our coefficient, in the order kernels.aero_coefficients returns them.
COEFFICIENTS = {
    "aeroBodyForceCoefficient_X": "CX",
    "aeroBodyForceCoefficient_Y": "CY",
    "aeroBodyForceCoefficient_Z": "CZ",
    "aeroBodyMomentCoefficient_Roll": "Cl",
    "aeroBodyMomentCoefficient_Pitch": "Cm",
    "aeroBodyMomentCoefficient_Yaw": "Cn",
}
# Units and sign conventions the mapping assumes (ours: data README sections 1 and 6).
AERO_UNITS = {
    "trueAirspeed": ("ft_s", None),
    "angleOfAttack": ("deg", None),
    "angleOfSideslip": ("deg", "wind in right ear"),
    "bodyAngularRate_Roll": ("rad_s", "right wing down"),
    "bodyAngularRate_Pitch": ("rad_s", "aircraft nose up"),
    "bodyAngularRate_Yaw": ("rad_s", "aircraft nose right"),
    "elevatorDeflection": ("deg", "trailing edge down"),
    "aileronDeflection": ("deg", "left roll"),
    "rudderDeflection": ("deg", "TEL"),
    "aeroBodyForceCoefficient_X": ("nd", "FWD"),
    "aeroBodyForceCoefficient_Y": ("nd", "RIGHT"),
    "aeroBodyForceCoefficient_Z": ("nd", "DOWN"),
    "aeroBodyMomentCoefficient_Roll": ("nd", "RWD"),
    "aeroBodyMomentCoefficient_Pitch": ("nd", "ANU"),
    "aeroBodyMomentCoefficient_Yaw": ("nd", "ANR"),
    "referenceWingChord": ("ft", None),
    "referenceWingSpan": ("ft", None),
    "referenceWingArea": ("ft2", None),
}
PROP_UNITS = {"powerLeverAngle": "pct", "altitudeMSL": "ft", "mach": "nd", "thrustBodyForce_X": "lbf"}

# The textbook set's one differing coefficient, by hand. At alpha 16.2 deg (cell 15..20, t = 0.24)
# and |beta| 3.24 deg (cell 0..5, u = 0.648) the basic roll table is interpolated between
# CL(15, 5), CL(20, 5) and the zero |beta| = 0 column; textbook - NASA is +0.003 at (15, 5) and
# +0.002 at (20, 5); beta < 0 flips the sign.
SKEWED_CL_TEXTBOOK_MINUS_NASA = -((1 - 0.24) * 0.648 * 0.003 + 0.24 * 0.648 * 0.002)  # -0.00178848
# The textbook set's one differing thrust: Mach 1 exactly, sea level, max power is the entry
# THRUST_MAX(0 ft, Mach 1): 28886 lbf in the textbook set, 28885 in F16_prop.dml.
CORNER_THRUST_TEXTBOOK_MINUS_NASA_LBF = 1.0


def _ours(shot: dict, table_set: str) -> dict[str, float]:
    """Our six total coefficients at a shot's inputs, keyed by the DAVE-ML output names."""
    v = {name: s["value"] for name, s in shot["inputs"].items()}
    coefficients = kernels.aero_coefficients(
        v["trueAirspeed"],
        v["angleOfAttack"] / kernels.RTOD,
        v["angleOfSideslip"] / kernels.RTOD,
        v["bodyAngularRate_Roll"],
        v["bodyAngularRate_Pitch"],
        v["bodyAngularRate_Yaw"],
        v["elevatorDeflection"],
        v["aileronDeflection"],
        v["rudderDeflection"],
        kernels.XCG_REF,
        packed_tables(table_set),
    )
    return dict(zip(COEFFICIENTS, coefficients, strict=True))


def _errors(table_set: str) -> dict[tuple[str, str], float]:
    """(shot, coefficient) -> ours - NASA, for every one of the 96 values."""
    out = {}
    for shot in AERO["static_shots"]:
        ours = _ours(shot, table_set)
        for name, coefficient in COEFFICIENTS.items():
            out[shot["name"], coefficient] = ours[name] - shot["outputs"][name]["value"]
    return out


def _tolerance(shot_name: str, coefficient: str) -> float:
    shot = next(s for s in AERO["static_shots"] if s["name"] == shot_name)
    name = next(n for n, c in COEFFICIENTS.items() if c == coefficient)
    return shot["outputs"][name]["tol"]


def test_the_check_data_is_complete():
    assert len(AERO["static_shots"]) == 16 and len(PROP["static_shots"]) == 9
    assert len({s["name"] for s in AERO["static_shots"]}) == 16
    for shot in AERO["static_shots"]:
        assert set(shot["outputs"]) == set(COEFFICIENTS) | set(GEOMETRY)
        # NASA's tolerance is tight enough to catch a wrong table entry (entries are given to 1e-3).
        assert all(s["tol"] <= 1e-6 for s in shot["outputs"].values())


def test_the_units_are_the_ones_we_map():
    for name, (units, sign) in AERO_UNITS.items():
        declared = AERO["variables"][name]
        assert declared["units"] == units and declared.get("sign") == sign, name
        for shot in AERO["static_shots"]:
            part = shot["inputs"] if name in shot["inputs"] else shot["outputs"]
            assert part[name]["units"] == units, (shot["name"], name)
    for name, units in PROP_UNITS.items():
        assert PROP["variables"][name]["units"] == units
        for shot in PROP["static_shots"]:
            part = shot["inputs"] if name in shot["inputs"] else shot["outputs"]
            assert part[name]["units"] == units


def test_reference_geometry_is_ours():
    for shot in AERO["static_shots"]:
        out = shot["outputs"]
        assert out["referenceWingChord"]["value"] == kernels.CBAR_FT
        assert out["referenceWingSpan"]["value"] == kernels.B_FT
        assert out["referenceWingArea"]["value"] == kernels.S_FT2


@pytest.mark.parametrize("table_set", TABLE_SETS)
def test_every_static_shot_against_each_table_set(table_set):
    """Which of the 96 values each set misses, with NASA's tolerance (1e-6)."""
    missed = {key for key, error in _errors(table_set).items() if abs(error) > _tolerance(*key)}
    expected = {
        "textbook": {(SKEWED, "Cl")},
        "aerobench": {(shot["name"], "CZ") for shot in AERO["static_shots"]},
        "nasa-s119": set(),
    }[table_set]
    assert missed == expected


def test_nasa_s119_reproduces_all_96_coefficients():
    errors = _errors("nasa-s119")
    assert len(errors) == 96
    for key, error in errors.items():
        assert abs(error) <= _tolerance(*key), (key, error)


def test_textbook_differs_only_in_the_skewed_roll_moment_by_its_table_entries():
    errors = _errors("textbook")
    assert errors.pop((SKEWED, "Cl")) == pytest.approx(SKEWED_CL_TEXTBOOK_MINUS_NASA, abs=1e-12)
    assert len(errors) == 95
    for key, error in errors.items():
        assert abs(error) <= _tolerance(*key), (key, error)


def test_skewed_shot_roll_moment_follows_aerobench_and_cz_follows_textbook():
    """NASA's roll table is the AeroBenchVVPython lineage; its CZ_ALPHA is the textbook's."""
    aerobench, textbook = _errors("aerobench"), _errors("textbook")
    assert abs(aerobench[SKEWED, "Cl"]) <= 1e-12
    assert abs(textbook[SKEWED, "CZ"]) <= _tolerance(SKEWED, "CZ")
    assert abs(aerobench[SKEWED, "CZ"]) > 1e-3


def _thrust_errors(table_set: str) -> dict[str, tuple[float, float]]:
    """shot -> (ours - NASA in lbf, NASA's tolerance)."""
    out = {}
    for shot in PROP["static_shots"]:
        v = {name: s["value"] for name, s in shot["inputs"].items()}
        ours = kernels.thrust(v["powerLeverAngle"], v["altitudeMSL"], v["mach"], packed_tables(table_set))
        expected = shot["outputs"]["thrustBodyForce_X"]
        out[shot["name"]] = (ours - expected["value"], expected["tol"])
    return out


def test_thrust_acts_along_body_x_through_the_cg_as_ours():
    for shot in PROP["static_shots"]:
        for name in ("thrustBodyForce_Y", "thrustBodyForce_Z", "thrustBodyMoment_Roll", "thrustBodyMoment_Pitch",
                     "thrustBodyMoment_Yaw"):  # fmt: skip
            assert shot["outputs"][name]["value"] == 0.0


def test_nasa_s119_reproduces_all_9_thrusts():
    for name, (error, tol) in _thrust_errors("nasa-s119").items():
        assert abs(error) <= tol, (name, error)


@pytest.mark.parametrize("table_set", ["textbook", "aerobench"])
def test_textbook_thrust_differs_only_at_the_mach_1_sea_level_corner(table_set):
    errors = _thrust_errors(table_set)
    error, _ = errors.pop(CORNER)
    assert error == pytest.approx(CORNER_THRUST_TEXTBOOK_MINUS_NASA_LBF, abs=1e-9)
    assert len(errors) == 8
    for name, (error, tol) in errors.items():
        assert abs(error) <= tol, (name, error)


def test_nasa_s119_is_the_textbook_set_but_25_entries():
    assert np.count_nonzero(packed_tables("nasa-s119") != packed_tables("textbook")) == 25


def test_a_scenario_selects_nasa_s119(tmp_path):
    from smigc import load_scenario

    path = tmp_path / "nasa.toml"
    path.write_text('[simulation]\ntables = "nasa-s119"\n')
    assert load_scenario(path).simulation.tables == "nasa-s119"


def test_trim_with_nasa_s119_needs_more_throttle(capsys):
    """At 154 m/s, 524 m the level trim runs below military power, where thrust interpolates
    towards THRUST_IDLE(10,000 ft, Mach 0.6): -710 lbf in NASA's file, -170 in the textbook
    set. Less idle thrust, more throttle, the same aerodynamics (alpha 2 deg touches no other
    differing entry): the choice reaches the model."""
    from smigc.cli import main

    trims = {}
    for table_set in ("textbook", "nasa-s119"):
        assert main(["trim", "--speed", "154", "--altitude", "524", "--tables", table_set, "--json"]) == 0
        trims[table_set] = json.loads(capsys.readouterr().out)
    assert trims["nasa-s119"]["tables"] == "nasa-s119"
    assert trims["nasa-s119"]["throttle"] > trims["textbook"]["throttle"] + 1e-4
    assert math.isclose(trims["nasa-s119"]["alpha_deg"], trims["textbook"]["alpha_deg"], abs_tol=1e-3)
