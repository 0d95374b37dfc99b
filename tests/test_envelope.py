"""`smigc envelope`: axis parsing, bad input, and small grids flown end to end.

The geometry checks recompute the target's bearing and elevation from the positions the
scenario places it at, and compare the engine's own initial LOS error; the capture counts
are recomputed from the table's raw status and settling metric, not from its ``reason``.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest

from smigc.cli import main
from smigc.outputs.envelope_plots import ENVELOPE_FIGURES
from smigc.scenario import scenario_from_dict
from smigc.sim import STOP_LIMITS
from smigc.studies.envelope import (
    BEARING_PATH,
    ELEVATION_PATH,
    PARQUET_FILE,
    SUMMARY_FILE,
    Axis,
    axes_from,
    build_grid,
    parse_axis,
    parse_values,
    reason_of,
    run_envelope,
)

FIGURES = [name for name, _, _ in ENVELOPE_FIGURES.values()]


# --------------------------------------------------------------------------------------
# Axis specs


@pytest.mark.parametrize(
    ("spec", "expected"),
    [
        ("0:180:15", tuple(float(15 * i) for i in range(13))),
        ("-60:60:15", tuple(float(-60 + 15 * i) for i in range(9))),
        ("0:1:0.1", tuple(round(0.1 * i, 10) for i in range(11))),
        ("0:0.3:0.1", (0.0, 0.1, 0.2, 0.3)),
        ("0.5:2.5:0.1", tuple(round(0.5 + 0.1 * i, 10) for i in range(21))),
        ("0:10:3", (0.0, 3.0, 6.0, 9.0)),
        ("5:5:1", (5.0,)),
        ("1000, 2000,4000", (1000.0, 2000.0, 4000.0)),
        ("straight,turn", ("straight", "turn")),
        ("7", (7.0,)),
    ],
)
def test_axis_values(spec, expected):
    values = parse_values(spec, "--axis x")
    assert values == expected
    assert all(type(v) is type(e) for v, e in zip(values, expected, strict=True))


def test_range_ends_exactly_at_stop():
    values = parse_values("0:1:0.1", "--axis x")
    assert values[-1] == 1.0 and values[3] == 0.3


def test_axis_path_and_law_spelling():
    a = parse_axis("controller.ppg_di.navigation_constant=2,3")
    assert a.path == "controller.ppg-di.navigation_constant" and a.values == (2.0, 3.0)
    assert axes_from({"geometry.range_m": "1000:2000:500"})[0].values == (1000.0, 1500.0, 2000.0)
    assert axes_from([Axis("geometry.range_m", (1000, 2000))])[0].values == (1000.0, 2000.0)


BAD = [
    (["--axis", "geometry.no_such_field=1:2:1"], "geometry.no_such_field"),
    (["--axis", "controller.smigc.no_such_gain=1,2"], "controller.smigc.no_such_gain"),
    (["--bearing", "0:180:0"], "--bearing"),
    (["--elevation", "60:-60:15"], "--elevation"),
    (["--axis", "geometry.range_m=1000:2000:-100"], "geometry.range_m"),
    (["--axis", "geometry.range_m="], "geometry.range_m"),
    (["--axis", "geometry.range_m=,"], "geometry.range_m"),
    (["--axis", "geometry.range_m=1000,,2000"], "geometry.range_m"),
    (["--axis", "geometry.range_m=1000:2000"], "geometry.range_m"),
    (["--axis", "geometry.range_m"], "geometry.range_m"),
    (["--axis", "geometry.range_m=a:2000:100"], "geometry.range_m"),
    (["--axis", "geometry.range_m=nan,1000"], "geometry.range_m"),
    (["--axis", "chaser.speed_mps=fast,slow"], "chaser.speed_mps"),
    (["--axis", "controller.smigc.omega_n_rps=1,x"], "controller.smigc.omega_n_rps"),
    (["--axis", "target.maneuver.kind=straight,loop"], "target.maneuver.kind"),
    (["--axis", "controller.kind=smigc,ppg-di"], "controller.kind"),
    (["--bearing", "0:90:45", "--elevation", "0,10", "--axis", "geometry.range_m=1000,2000"], "geometry.range_m"),
    (["--bearing", "0:90:45", "--axis", "geometry.los_bearing_deg=0,10"], "geometry.los_bearing_deg"),
    (["--controllers", "no-such-law"], "--controllers"),
    (["--axis", "geometry.range_m=1000:2000:0.01", "--axis", "chaser.speed_mps=100:200:0.01"], "cells"),
    (["--duration-s", "0.0123"], "--duration-s"),
    (["--range-m", "-5"], "--range-m"),
]


@pytest.mark.parametrize(("argv", "named"), BAD, ids=[" ".join(a) for a, _ in BAD])
def test_bad_input_exits_2_with_one_line(argv, named, capsys, tmp_path):
    rc = main(["envelope", *argv, "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert rc == 2
    assert err.startswith("smigc: error: ") and err.count("\n") == 1, err
    assert named in err
    assert not (tmp_path / "out").exists()


# --------------------------------------------------------------------------------------
# A small grid end to end

BEARINGS = (0.0, 90.0, 180.0)
ELEVATIONS = (-15.0, 15.0)
LAWS = ("ppg-di", "smigc")


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    out = tmp_path_factory.mktemp("envelope")
    argv = ["envelope", "paper", "--controllers", "smigc,ppg-di", "--bearing", "0:180:90", "--elevation", "-15,15"]
    rc = main([*argv, "--duration-s", "20", "--out", str(out)])
    assert rc == 0
    frame = pd.read_parquet(out / PARQUET_FILE)
    summary = json.loads((out / SUMMARY_FILE).read_text())
    return out, frame, summary


def test_small_grid_writes_table_summary_and_figures(small):
    out, frame, summary = small
    for name in FIGURES:
        assert (out / name).stat().st_size > 10_000, name
    assert summary["figures"] == FIGURES
    assert len(frame) == len(BEARINGS) * len(ELEVATIONS) * len(LAWS)
    assert not frame.duplicated(["cell", "controller"]).any()
    for law in LAWS:
        sub = frame[frame["controller"] == law]
        cells = set(zip(sub[BEARING_PATH], sub[ELEVATION_PATH], strict=True))
        assert cells == {(b, e) for b in BEARINGS for e in ELEVATIONS}
    for column in ("status", "reason", "message", "capture_time_s", "peak_alpha_deg", "peak_load_factor_g"):
        assert column in frame.columns
    assert (frame["message"].str.len() > 0).all()


def test_axis_values_are_the_flown_geometry(small):
    _, frame, summary = small
    base = summary["base_scenario"]
    assert base["chaser"]["altitude_m"] == 4000.0 and base["chaser"]["speed_mps"] == 154.0
    assert base["simulation"]["duration_s"] == 20.0 and base["target"]["maneuver"]["kind"] == "straight"
    for _, row in frame.iterrows():
        bearing, elevation = row[BEARING_PATH], row[ELEVATION_PATH]
        data = json.loads(json.dumps(base))
        data["geometry"]["los_bearing_deg"] = data["chaser"]["heading_deg"] + bearing
        data["geometry"]["los_elevation_deg"] = elevation
        scenario = scenario_from_dict(data).with_controller(row.controller)
        rng, b, e = scenario.initial_geometry()
        assert (rng, b - scenario.chaser.heading_deg, e) == pytest.approx((3000.0, bearing, elevation), abs=1e-9)
        # independently: where the target really is, seen from the chaser
        tn, te, ta = scenario.target_position_m()
        c = scenario.chaser
        dn, de, dh = tn - c.north_m, te - c.east_m, ta - c.altitude_m
        assert math.dist((0, 0, 0), (dn, de, dh)) == pytest.approx(3000.0, abs=1e-6)
        assert math.degrees(math.atan2(de, dn)) - c.heading_deg == pytest.approx(bearing, abs=1e-6)
        assert math.degrees(math.atan2(dh, math.hypot(dn, de))) == pytest.approx(elevation, abs=1e-6)
        assert row.initial_los_bearing_rel_deg == pytest.approx(bearing, abs=1e-9)
        assert row.initial_los_elevation_deg == pytest.approx(elevation, abs=1e-9)
        # and the engine's own LOS error at t = 0 (level trimmed flight: velocity along the heading)
        off_nose = math.degrees(math.acos(math.cos(math.radians(elevation)) * math.cos(math.radians(bearing))))
        if np.isfinite(row.initial_los_error_deg):
            assert row.initial_los_error_deg == pytest.approx(off_nose, abs=0.05)


def test_summary_counts_match_the_table(small):
    _, frame, summary = small
    assert summary["capture_criterion"]["los_error_below_deg"] == 1.0
    assert summary["stop_limits"] == pytest.approx(STOP_LIMITS)
    assert [a["path"] for a in summary["axes"]] == [BEARING_PATH, ELEVATION_PATH]
    assert summary["cells"] == len(BEARINGS) * len(ELEVATIONS)
    assert "4000 m" in summary["base"] and "3 km" in summary["base"]
    for law in LAWS:
        sub = frame[frame["controller"] == law]
        stats = summary["by_controller"][law]
        captured = (sub["status"] == "completed") & sub["los_below_1deg_after_s"].notna()
        assert stats["captured"] == int(captured.sum())
        assert stats["capture_fraction"] == pytest.approx(captured.mean())
        assert sum(stats["failures_by_reason"].values()) == len(sub) - int(captured.sum())
        times = sub.loc[captured, "los_below_1deg_after_s"]
        if len(times):
            assert stats["median_capture_time_s"] == pytest.approx(float(times.median()))
        else:
            assert stats["median_capture_time_s"] is None


def test_target_behind_is_abeam_for_smigc(small):
    _, frame, _ = small
    behind = frame[(frame["controller"] == "smigc") & (frame[BEARING_PATH] == 180.0)]
    assert len(behind) == len(ELEVATIONS)
    assert (behind["status"] == "target_abeam").all()
    assert (behind["reason"] == "abeam").all()
    assert not behind["captured"].any()


def test_target_on_the_nose_level_is_captured_by_both():
    result = run_envelope("paper", LAWS, {BEARING_PATH: [0.0], ELEVATION_PATH: [0.0]}, duration_s=5.0)
    assert result.frame["captured"].all()
    assert (result.frame["capture_time_s"] == 0.0).all()


# --------------------------------------------------------------------------------------
# Generic axes, one-axis figures, chunked runs


def test_generic_law_parameter_axis(tmp_path):
    out = tmp_path / "omega"
    argv = ["envelope", "--controllers", "smigc", "--axis", "controller.smigc.omega_n_rps=0.6,1.4"]
    assert main([*argv, "--duration-s", "10", "--out", str(out)]) == 0
    frame = pd.read_parquet(out / PARQUET_FILE)
    summary = json.loads((out / SUMMARY_FILE).read_text())
    assert list(frame["controller.smigc.omega_n_rps"]) == [0.6, 1.4]
    for name in FIGURES:
        assert (out / name).is_file()
    # the value reached the law: rebuilt, it is the law's parameter, and the flights differ
    base = summary["base_scenario"]
    for value in (0.6, 1.4):
        data = json.loads(json.dumps(base))
        data["controller"].setdefault("smigc", {})["omega_n_rps"] = value
        assert scenario_from_dict(data).law("smigc").params.omega_n_rps == value
    assert frame["peak_alpha_deg"].iloc[0] != frame["peak_alpha_deg"].iloc[1]
    assert frame["initial_los_bearing_deg"].nunique() == 1  # off the axes: the paper's LOS


def test_grid_cells_in_c_order():
    grid = build_grid("paper", ["smigc"], ["geometry.range_m=1000,2000", "chaser.speed_mps=150:160:5"])
    assert grid.n == 6 and grid.shape == (2, 3)
    assert grid.values(0) == {"geometry.range_m": 1000.0, "chaser.speed_mps": 150.0}
    assert grid.values(5) == {"geometry.range_m": 2000.0, "chaser.speed_mps": 160.0}
    assert grid.scenario(4).chaser.speed_mps == 155.0


def test_invalid_cells_are_reported_not_flown():
    # target 3 km at -60 deg from a chaser at 1000 m would be below the ground
    result = run_envelope(
        "paper", ["ppg-di"], {"chaser.altitude_m": [1000.0], ELEVATION_PATH: [-60.0, 0.0]}, duration_s=2.0
    )
    rows = result.frame.set_index(ELEVATION_PATH)
    assert rows.loc[-60.0, "status"] == "invalid_cell" and rows.loc[-60.0, "reason"] == "not_flown"
    assert "below the ground" in rows.loc[-60.0, "message"]
    assert rows.loc[0.0, "status"] == "completed"


def test_chunked_run_equals_batch_and_resumes(tmp_path):
    axes = {BEARING_PATH: [0.0, 45.0, 135.0]}
    direct = run_envelope("paper", ["smigc"], axes, duration_s=5.0)
    out = tmp_path / "chunked"
    chunked = run_envelope("paper", ["smigc"], axes, duration_s=5.0, out=out, workers=0, chunk_size=2, figures=False)
    assert (out / "chunks").is_dir() and chunked.summary["runner"] == "chunks in this process"
    columns = list(direct.frame.columns)
    pd.testing.assert_frame_equal(direct.frame[columns], chunked.frame[columns])
    (out / "chunks" / "chunk-000001.parquet").unlink()
    with pytest.raises(ValueError, match="already holds an envelope"):
        run_envelope("paper", ["smigc"], axes, duration_s=5.0, out=out, workers=0, chunk_size=2)
    resumed = run_envelope(
        "paper", ["smigc"], axes, duration_s=5.0, out=out, workers=0, chunk_size=2, resume=True, figures=False
    )
    pd.testing.assert_frame_equal(direct.frame[columns], resumed.frame[columns])
    with pytest.raises(ValueError, match="different"):
        run_envelope("paper", ["ppg-di"], axes, duration_s=5.0, out=out, workers=0, chunk_size=2, resume=True)


@pytest.mark.parametrize(
    ("status", "capture", "reason"),
    [
        ("completed", 3.0, "captured"),
        ("completed", math.nan, "too_slow"),
        ("alpha_out_of_tables", math.nan, "departure"),
        ("beta_out_of_tables", math.nan, "departure"),
        ("speed_too_low", math.nan, "departure"),
        ("pitch_singular", math.nan, "departure"),
        ("non_finite", math.nan, "departure"),
        ("target_abeam", math.nan, "abeam"),
        ("ground", math.nan, "ground"),
        ("collision", math.nan, "collision"),
        ("singular_control", math.nan, "singular"),
        ("law_stop", math.nan, "law_stop"),
        ("law_error", math.nan, "law_stop"),
        ("untrimmable", math.nan, "not_flown"),
    ],
)
def test_reasons(status, capture, reason):
    assert reason_of(status, capture) == reason


def test_big_grids_run_in_chunks_and_draw_without_letters(tmp_path, monkeypatch):
    import smigc.outputs.envelope_plots as plots
    import smigc.studies.envelope.run as env_run

    monkeypatch.setattr(env_run, "BIG_GRID_CELLS", 3)
    monkeypatch.setattr(plots, "MAX_LETTERED", 2)
    axes = {BEARING_PATH: [0.0, 45.0, 180.0], ELEVATION_PATH: [0.0, 10.0]}
    with pytest.raises(ValueError, match="needs an output folder"):
        run_envelope("paper", ["smigc"], axes, duration_s=3.0)
    result = run_envelope("paper", ["smigc"], axes, duration_s=3.0, out=tmp_path / "big", chunk_size=4)
    assert result.summary["runner"] == "chunks in this process"
    assert sorted(p.name for p in (tmp_path / "big" / "chunks").iterdir()) == [
        "chunk-000000.parquet",
        "chunk-000001.parquet",
    ]
    assert len(result.frame) == 6 and set(result.frame["cell"]) == set(range(6))
    for name in FIGURES:
        assert (tmp_path / "big" / name).stat().st_size > 10_000
