"""Messages and help a new user meets first (issue 11, sections 6 and 8): unknown keys name
the valid keys and the nearest one, numbers must be numbers, bare ``smigc`` prints the
command list, ``run --help`` says what it flies by default and where it writes, and a
condition that never settled reads "never"."""

from __future__ import annotations

import re
import subprocess
import sys

import pytest

from smigc import cli
from smigc.scenario import scenario_from_dict
from smigc.studies.dispersions import parse_dispersions

# (scenario dict, field, the section's valid keys that must be listed, suggestion)
UNKNOWN = [
    ({"sensors": {"alpha_beta": 1.0}}, "sensors.alpha_beta", ["speed_mps", "rates_dps"], "alpha_beta_deg"),
    ({"chaser": {"sped_mps": 100.0}}, "chaser.sped_mps", ["north_m", "heading_deg"], "speed_mps"),
    ({"chaserr": {}}, "chaserr", ["target", "simulation"], "chaser"),
    ({"target": {"maneuver": {"turnrate_dps": 3.0}}}, "target.maneuver.turnrate_dps", ["kind"], "turn_rate_dps"),
    ({"simulation": {"zzz": 1}}, "simulation.zzz", ["duration_s", "step_s", "actuators"], None),
]


@pytest.mark.parametrize(("data", "field", "valid", "near"), UNKNOWN)
def test_unknown_key_lists_valid_keys_and_suggests(data, field, valid, near):
    with pytest.raises(ValueError) as info:
        scenario_from_dict(data)
    msg = str(info.value)
    assert "\n" not in msg and f"{field}: unknown key" in msg
    assert all(k in msg for k in valid), msg
    if near is None:
        assert "did you mean" not in msg
    else:
        assert f"did you mean `{near}`?" in msg


def test_unknown_dispersion_path_suggests_the_nearest():
    with pytest.raises(ValueError, match=r"did you mean `chaser\.heading_deg`\?"):
        parse_dispersions({"chaser.heading": {"uniform": [0.0, 1.0]}})
    with pytest.raises(ValueError, match=r"did you mean `sensors\.alpha_beta_deg`\?"):
        parse_dispersions({"sensor.alpha_beta_deg": {"uniform": [0.0, 1.0]}})
    with pytest.raises(ValueError, match=r"\[target\.maneuver\] is a section"):
        parse_dispersions({"target.maneuver": {"choice": ["turn"]}})


@pytest.mark.parametrize(
    ("data", "field"),
    [
        ({"simulation": {"step_s": "0.01"}}, "simulation.step_s"),
        ({"chaser": {"speed_mps": "154"}}, "chaser.speed_mps"),
        ({"controller": {"ppg_di": {"slow_gains_rps": [2.0, "2.0", 2.0]}}}, "controller.ppg-di.slow_gains_rps"),
        ({"sensors": {"seed": "3"}}, "sensors.seed"),
        ({"simulation": {"actuators": "yes"}}, "simulation.actuators"),
        ({"simulation": {"actuators": 1}}, "simulation.actuators"),
    ],
)
def test_numbers_must_be_numbers(data, field):
    with pytest.raises(ValueError) as info:
        scenario_from_dict(data)
    msg = str(info.value)
    assert f"{field}: expected" in msg and "\n" not in msg, msg


def test_ints_are_fine_for_floats():
    s = scenario_from_dict({"simulation": {"duration_s": 2, "step_s": 0.01}, "chaser": {"speed_mps": 154}})
    assert s.simulation.duration_s == 2.0 and isinstance(s.chaser.speed_mps, float)


def test_string_number_in_a_file_exits_2_naming_the_field(tmp_path, capsys):
    path = tmp_path / "quoted.toml"
    path.write_text('[simulation]\nstep_s = "0.01"\n')
    assert cli.main(["run", str(path), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "simulation.step_s" in err and "without quotes" in err


def test_bare_smigc_prints_usage_and_commands():
    proc = subprocess.run([sys.executable, "-m", "smigc"], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("usage: smigc")
    for command in ("trim", "run", "compare", "montecarlo", "replay"):
        assert re.search(rf"^    {command}\s", proc.stdout, re.MULTILINE), command
    assert "error" not in proc.stderr


def test_run_help_says_paper_is_the_default_and_where_it_writes(capsys):
    with pytest.raises(SystemExit) as info:
        cli.main(["run", "--help"])
    assert info.value.code == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "default: paper" in text
    assert "out/<scenario>-<controller>" in text and "out/paper-smigc" in text
    for name in ("history.csv", "summary.json", "Figures 2-5"):
        assert name in text


def test_never_settled_reads_never(tmp_path, capsys):
    """A 3 s run cannot hold anything for the 5 s window: every settling time is "never"."""
    path = tmp_path / "short.toml"
    path.write_text("[simulation]\nduration_s = 3.0\n")
    assert cli.main(["run", str(path), "--out", str(tmp_path / "o")]) == 0
    out = capsys.readouterr().out
    assert "LOS < 5 deg never, < 1 deg never; range within 10 m of R_d never" in out
    assert "n/a s" not in out
    assert cli.main(["compare", str(path), "--out", str(tmp_path / "c")]) == 0
    table = (tmp_path / "c" / "metrics.md").read_text()
    row = next(line for line in table.splitlines() if line.startswith("| LOS < 1 deg after"))
    assert row == "| LOS < 1 deg after [s] | never | never |"
    assert "n/a s" not in capsys.readouterr().out


def test_turn_with_zero_rate_warns(tmp_path, capsys):
    path = tmp_path / "turn.toml"
    path.write_text('[target.maneuver]\nkind = "weave"\n[simulation]\nduration_s = 1.0\n')
    assert cli.main(["run", str(path), "--out", str(tmp_path / "o")]) == 0
    err = capsys.readouterr().err
    assert "smigc: warning: target.maneuver.kind = 'weave' with turn_rate_dps = 0" in err
    path.write_text('[target.maneuver]\nkind = "weave"\nturn_rate_dps = 2.0\n[simulation]\nduration_s = 1.0\n')
    assert cli.main(["run", str(path), "--out", str(tmp_path / "p")]) == 0
    assert "warning" not in capsys.readouterr().err
