"""Scenario files: every bad input is a one-line ValueError naming the field, and the
CLI turns it into exit status 2 with that line on stderr (no traceback)."""

from __future__ import annotations

import math
import resource
import subprocess
import sys

import pytest

from smigc import cli, load_scenario, simulate
from smigc.scenario import PRESETS, Scenario, scenario_from_dict

# (file text, words the message must contain)
BAD_FILES = {
    "typo_key": ("[chaser]\nsped_mps = 100.0\n", ["chaser.sped_mps", "unknown key"]),
    "typo_section": ("[chaserr]\nspeed_mps = 100.0\n", ["chaserr"]),
    "negative_speed": ("[chaser]\nspeed_mps = -100.0\n", ["chaser.speed_mps", "must be > 0; got -100"]),
    "zero_target_speed": ("[target]\nspeed_mps = 0.0\n", ["target.speed_mps"]),
    "unknown_controller": ('[controller]\nkind = "pid"\n', ["controller.kind", "smigc"]),
    "zero_step": ("[simulation]\nstep_s = 0.0\n", ["simulation.step_s"]),
    "huge_step": ("[simulation]\nstep_s = 0.5\n", ["simulation.step_s"]),
    "fractional_steps": ("[simulation]\nduration_s = 10.005\nstep_s = 0.01\n", ["duration_s", "whole number"]),
    "broken_toml": ("[chaser\nspeed_mps = 100.0\n", ["invalid TOML"]),
    "string_for_number": ('[chaser]\nspeed_mps = "fast"\n', ["chaser.speed_mps", "number"]),
    "nan_number": ("[chaser]\nnorth_m = nan\n", ["chaser.north_m"]),
    "negative_omega": ("[controller.smigc]\nomega_n_rps = -1.0\n", ["controller.smigc.omega_n_rps"]),
    "gains_wrong_length": (
        "[controller.ppg_di]\nslow_gains_rps = [1.0, 2.0]\n",
        ["controller.ppg-di.slow_gains_rps", "3 values"],
    ),
    "unknown_maneuver": ('[target.maneuver]\nkind = "loop"\n', ["target.maneuver.kind"]),
    "negative_start": ("[target.maneuver]\nstart_s = -1.0\n", ["target.maneuver.start_s"]),
    "vertical_target": ("[target]\nflight_path_deg = 90.0\n", ["target.flight_path_deg"]),
    "altitude_below_ground": ("[chaser]\naltitude_m = -5.0\n", ["chaser.altitude_m"]),
    "negative_range": ("[range_keeper]\ndesired_range_m = -200.0\n", ["range_keeper.desired_range_m"]),
    "unknown_tables": ('[simulation]\ntables = "nasa"\n', ["simulation.tables"]),
    "target_on_top": (
        "[chaser]\nnorth_m = 0.0\neast_m = 0.0\naltitude_m = 1000.0\n"
        "[target]\nnorth_m = 3.0\neast_m = 0.0\naltitude_m = 1000.0\n",
        ["target", "on top of the chaser"],
    ),
}


@pytest.mark.parametrize("case", list(BAD_FILES))
def test_load_scenario_names_the_field(tmp_path, case):
    text, words = BAD_FILES[case]
    path = tmp_path / f"{case}.toml"
    path.write_text(text)
    with pytest.raises(ValueError) as info:
        load_scenario(path)
    msg = str(info.value)
    assert "\n" not in msg
    assert str(path) in msg or path.name in msg
    for w in words:
        assert w in msg, (w, msg)


@pytest.mark.parametrize("case", list(BAD_FILES))
def test_cli_run_bad_file_exits_2_with_one_line(tmp_path, capsys, case):
    text, words = BAD_FILES[case]
    path = tmp_path / f"{case}.toml"
    path.write_text(text)
    out_dir = tmp_path / "out"
    rc = cli.main(["run", str(path), "--out", str(out_dir)])
    captured = capsys.readouterr()
    assert rc == 2
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1, captured.err
    assert lines[0].startswith("smigc: error: ")
    assert "Traceback" not in captured.err
    for w in words:
        assert w in lines[0]
    assert not out_dir.exists()


def test_untrimmable_chaser_fails_at_simulate_time(tmp_path, capsys):
    path = tmp_path / "slow.toml"
    path.write_text("[chaser]\nspeed_mps = 40.0\n")
    sc = load_scenario(path)  # a valid file ...
    with pytest.raises(ValueError, match=r"chaser.*40(\.0)? m/s"):
        simulate(sc)  # ... describing a chaser that cannot fly
    rc = cli.main(["run", str(path), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert rc == 2
    assert len(err.strip().splitlines()) == 1
    assert "chaser" in err and "trim" in err
    assert "Traceback" not in err


def test_missing_file_or_preset(tmp_path, capsys):
    with pytest.raises(ValueError, match="no such preset or file"):
        load_scenario(tmp_path / "nope.toml")
    with pytest.raises(ValueError, match="paper"):
        load_scenario("papr")
    rc = cli.main(["run", str(tmp_path / "nope.toml"), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert rc == 2 and len(err.strip().splitlines()) == 1


def test_cli_unknown_controller_option_exits_2(capsys):
    assert cli.main(["run", "paper", "--controller", "pid"]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1
    assert "unknown law 'pid'" in err and "known: smigc, ppg-di" in err


def test_with_controller_rejects_unknown_kind():
    with pytest.raises(ValueError, match="controller"):
        load_scenario("paper").with_controller("pid")


def test_scenario_from_dict_errors_name_nested_fields():
    with pytest.raises(ValueError, match=r"target\.maneuver\.period_s"):
        scenario_from_dict({"target": {"maneuver": {"kind": "weave", "period_s": 0.0}}})
    with pytest.raises(ValueError, match=r"simulation\.xcg"):
        scenario_from_dict({"simulation": {"xcg": 1.5}})
    # several errors are all reported, still on one line
    with pytest.raises(ValueError) as info:
        scenario_from_dict({"chaser": {"speed_mps": -1.0, "heading_dgr": 3.0}})
    msg = str(info.value)
    assert "chaser.speed_mps" in msg and "chaser.heading_dgr" in msg and "\n" not in msg


# ---------------------------------------------------------------------------------------
# The preset
# ---------------------------------------------------------------------------------------
def test_paper_preset_is_table_1():
    assert "paper" in PRESETS
    sc = load_scenario("paper")
    assert isinstance(sc, Scenario)
    assert sc.name == "paper"
    c, t = sc.chaser, sc.target
    assert (c.north_m, c.east_m, c.altitude_m, c.speed_mps, c.heading_deg) == (-2000.0, -2000.0, 524.0, 154.0, 0.0)
    assert (t.north_m, t.east_m, t.altitude_m, t.speed_mps, t.heading_deg) == (200.0, 0.0, 1524.0, 154.0, 0.0)
    assert t.flight_path_deg == 0.0 and t.maneuver.kind == "straight"
    assert sc.controller.kind == "smigc"
    assert sc.law("smigc").omega_n_rps == pytest.approx(math.pi / 3.0, rel=1e-7)
    assert sc.law("smigc").k_per_s == 20.0
    assert sc.law("ppg-di").navigation_constant == 2.0
    assert sc.range_keeper.desired_range_m == 200.0
    assert (sc.simulation.duration_s, sc.simulation.step_s, sc.simulation.n_steps) == (130.0, 0.01, 13000)
    assert sc.simulation.actuators is True


def test_file_name_becomes_the_scenario_name(tmp_path):
    path = tmp_path / "my_case.toml"
    path.write_text("[chaser]\nspeed_mps = 160.0\n")
    sc = load_scenario(path)
    assert sc.name == "my_case"
    assert sc.chaser.speed_mps == 160.0
    path.write_text('name = "given"\n[chaser]\nspeed_mps = 160.0\n')
    assert load_scenario(path).name == "given"


def test_scenarios_are_frozen():
    sc = load_scenario("paper")
    with pytest.raises(Exception):  # noqa: B017 - pydantic's frozen-instance error
        sc.chaser.speed_mps = 1.0
    assert load_scenario("paper").chaser.speed_mps == 154.0


def test_geometry_section_places_the_target():
    """[geometry] range/bearing/elevation override the target position, relative to the chaser."""
    sc = scenario_from_dict({"geometry": {"range_m": 3000.0, "los_bearing_deg": 30.0, "los_elevation_deg": 10.0}})
    north, east, alt = sc.target_position_m()
    c = sc.chaser
    horiz = 3000.0 * math.cos(math.radians(10.0))
    assert north == pytest.approx(c.north_m + horiz * math.cos(math.radians(30.0)), abs=1e-9)
    assert east == pytest.approx(c.east_m + horiz * math.sin(math.radians(30.0)), abs=1e-9)
    assert alt == pytest.approx(c.altitude_m + 3000.0 * math.sin(math.radians(10.0)), abs=1e-9)
    res = simulate(sc.model_copy(update={"simulation": sc.simulation.model_copy(update={"duration_s": 0.02})}))
    assert res["range_m"][0] == pytest.approx(3000.0, rel=1e-9)
    assert res["target_north_m"][0] == pytest.approx(north, abs=1e-6)
    # chaser heads north, level: the LOS error is the angle between north and the LOS
    expected = math.degrees(math.acos(math.cos(math.radians(10.0)) * math.cos(math.radians(30.0))))
    assert res["los_error_deg"][0] == pytest.approx(expected, abs=1e-6)


def test_geometry_putting_the_target_underground_is_rejected():
    with pytest.raises(ValueError, match="geometry"):
        scenario_from_dict({"geometry": {"range_m": 5000.0, "los_elevation_deg": -30.0}})


def test_cli_absurd_duration_exits_2_with_one_line(tmp_path):
    path = tmp_path / "long.toml"
    path.write_text("[simulation]\nduration_s = 1.0e7\n")

    def limit_memory():  # never let an overcommitting OS hand out the 276 GiB
        resource.setrlimit(resource.RLIMIT_AS, (16 * 2**30, 16 * 2**30))

    proc = subprocess.run(
        [sys.executable, "-m", "smigc", "run", str(path), "--out", str(tmp_path / "o")],
        capture_output=True,
        text=True,
        timeout=120,
        preexec_fn=limit_memory,
    )
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1
    assert any(word in proc.stderr for word in ("duration", "steps", "memory"))
