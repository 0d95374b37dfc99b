"""Messages a user can act on (issue 23, items 8 and 9): what a field or law takes, the value given,
the nearest valid name; a flight beyond the airframe says so; ``smigc laws X`` describes X only;
a campaign names a law as ``compare`` does; a refused ``--resume`` says which setting differs."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from law_sources import level_law
from smigc import cli
from smigc.engine.metrics import AIRFRAME_EXCURSION_S, airframe_warnings
from smigc.laws import LawError, make_law
from smigc.scenario import scenario_from_dict

NO_PARAMS_BANNER = "THIS LAW FILE RAN"

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "laws" / "lead_pursuit.py"


def one_line_error(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert err.startswith("smigc: error: ") and "\n" not in err and "Traceback" not in err, err
    return err


def _message(data: dict) -> str:
    with pytest.raises(ValueError) as info:
        scenario_from_dict(data)
    msg = str(info.value)
    assert "\n" not in msg
    return msg


# --- a law's parameters, a law's name, a file without its class --------------------------------


def test_unknown_law_parameter_lists_the_parameters_and_suggests_the_nearest(tmp_path, capsys):
    msg = _message({"controller": {"smigc": {"omega_n": 1.0}}})
    assert "controller.smigc.omega_n: unknown parameter; parameters of [controller.smigc]: omega_n_rps, k_per_s" in msg
    assert "(did you mean `omega_n_rps`?)" in msg
    path = tmp_path / "s.toml"
    path.write_text("[controller.smigc]\nomega_n = 1.0\n")
    assert cli.main(["run", str(path), "--out", str(tmp_path / "o")]) == 2
    assert "did you mean `omega_n_rps`?" in one_line_error(capsys)
    with pytest.raises(
        LawError, match=r"ppg-di\.navigation: unknown parameter; .*\(did you mean `navigation_constant`\?\)"
    ):
        make_law("ppg-di", {"navigation": 3.0})
    with pytest.raises(LawError) as info:
        make_law("smigc", {"zzzz": 1.0})
    assert "parameters of [controller.smigc]: omega_n_rps" in str(info.value) and "did you mean" not in str(info.value)


def test_a_law_without_parameters_says_so(tmp_path):
    path = tmp_path / "no_params.py"
    path.write_text(level_law(banner=NO_PARAMS_BANNER))
    with pytest.raises(LawError, match=r"^controller\.level\.gain: unknown parameter; \[controller\.level\] takes no "):
        make_law(f"{path}:Level", {"gain": 1.0})


@pytest.mark.parametrize(("given", "near"), [("SMIGC", "smigc"), ("Smigc-EP", "smigc-ep"), ("smgic", "smigc")])
def test_unknown_law_name_suggests_the_nearest_whatever_the_case(given, near, capsys):
    assert cli.main(["run", "paper", "--controller", given]) == 2
    err = one_line_error(capsys)
    assert f"unknown law '{given}' (did you mean '{near}'?); known: smigc, ppg-di, smigc-sta, smigc-ep" in err


def test_a_law_file_without_its_class_names_the_class_without_running_the_file(tmp_path, capsys):
    assert cli.main(["run", "paper", "--controller", str(EXAMPLE)]) == 2
    err = one_line_error(capsys)
    assert "name the class too, 'path/to/file.py:Class'; classes in lead_pursuit.py: LeadPursuit" in err
    assert f"(did you mean '{EXAMPLE}:LeadPursuit'?)" in err
    path = tmp_path / "no_params.py"
    path.write_text(level_law(banner=NO_PARAMS_BANNER))
    with pytest.raises(LawError, match=r"classes in no_params\.py: Level \(did you mean '.*no_params\.py:Level'\?\)"):
        make_law(str(path))
    assert NO_PARAMS_BANNER not in capsys.readouterr().err  # a suggestion reads the file, never runs it
    with pytest.raises(LawError, match=r"law 'nowhere/law\.py': no such file nowhere/law\.py \(a law in a file is"):
        make_law("nowhere/law.py")
    with pytest.raises(LawError, match=r"a law in a module is named 'module:Class' \(e\.g\. 'my_pkg\.laws:MyLaw'\)"):
        make_law("my_pkg.laws")


def test_a_table_for_a_misspelt_law_suggests_the_law():
    assert "controller.smgic: no such law (did you mean [controller.smigc]?)" in _message({"controller": {"smgic": {}}})


# --- one line for a field of two kinds; range errors echo the value --------------------------------


@pytest.mark.parametrize(
    ("given", "shown"),
    [
        ("x", "'x'"),
        ([1.0, 2.0], "[1, 2] (element 2: missing)"),
        ([1, "a", 3], "[1, 'a', 3] (element 1: Input should be a valid number)"),
    ],
)
def test_gust_direction_says_what_it_takes(given, shown):
    """One line: what the field takes, the value given and, for a list, what is wrong in it."""
    msg = _message({"gust": {"start_s": 1.0, "length_m": 50.0, "amplitude_mps": 3.0, "direction": given}})
    assert msg == f"scenario: gust.direction: 'u', 'v', 'w' or a body-axes vector [x, y, z]; got {shown}"


@pytest.mark.parametrize(
    ("data", "line"),
    [
        ({"chaser": {"speed_mps": -3}}, "chaser.speed_mps: must be > 0; got -3"),
        ({"chaser": {"speed_mps": -1.23456789}}, "chaser.speed_mps: must be > 0; got -1.23457"),
        ({"chaser": {"altitude_m": 99999.0}}, "chaser.altitude_m: must be <= 15240; got 99999"),
        ({"simulation": {"step_s": 0.5}}, "simulation.step_s: must be <= 0.05; got 0.5"),
        ({"target": {"flight_path_deg": 95.0}}, "target.flight_path_deg: must be < 90; got 95"),
        ({"sensors": {"seed": -1}}, "sensors.seed: must be >= 0; got -1"),
        (
            {"simulation": {"tables": "nasa"}},
            "simulation.tables: must be 'textbook', 'aerobench' or 'nasa-s119'; got 'nasa'",
        ),
        ({"turbulence": {"intensity": "extreme"}}, "must be 'light', 'moderate' or 'severe'; got 'extreme'"),
        ({"controller": {"smigc": {"k_per_s": -3.0}}}, "controller.smigc.k_per_s: must be > 0; got -3"),
        (
            {"controller": {"ppg-di": {"alpha_cmd_limits_deg": [1.0, 2.0, 3.0]}}},
            "controller.ppg-di.alpha_cmd_limits_deg: takes at most 2 values; got [1, 2, 3]",
        ),
        ({"chaser": 3}, "chaser: must be a table; got 3"),
    ],
)
def test_range_and_choice_errors_echo_the_value_given(data, line):
    msg = _message(data)
    assert line in msg and "Input should" not in msg, msg


# --- beyond the airframe ------------------------------------------------------------------------------


def _channels(load_g: list[float], alpha_deg: list[float] | None = None, dt: float = 0.1) -> dict:
    n = len(load_g)
    return {
        "time_s": np.arange(n) * dt,
        "load_factor_g": np.asarray(load_g, dtype=float),
        "alpha_deg": np.asarray(alpha_deg if alpha_deg is not None else [5.0] * n, dtype=float),
    }


def test_airframe_warning_needs_the_limit_passed_for_longer_than_a_moment():
    assert AIRFRAME_EXCURSION_S == 0.5
    assert airframe_warnings(_channels([1.0] * 20), 0.1) == []
    assert airframe_warnings(_channels([1.0] * 5 + [12.0] * 5 + [1.0] * 10), 0.1) == []  # 0.5 s: a moment
    assert airframe_warnings(_channels([1.0] * 5 + [9.0] * 10 + [1.0] * 5), 0.1) == []  # at 9 g, not above
    # two stretches of 0.4 s are not one of 0.8 s
    assert airframe_warnings(_channels([12.0] * 4 + [1.0] + [12.0] * 4 + [1.0] * 11), 0.1) == []
    (line,) = airframe_warnings(_channels([1.0] * 3 + [10.0, 14.0, 19.8, 12.0, 11.0, 9.5] + [1.0] * 11), 0.1)
    assert line.startswith("beyond the F-16's airframe: load factor above 9 g for 0.60 s from t = 0.30 s (peak 19.8 g)")
    lines = airframe_warnings(_channels([10.0] * 20, [30.0] * 8 + [5.0] * 12), 0.1)
    assert [w.split(" for ")[0] for w in lines] == [
        "beyond the F-16's airframe: load factor above 9 g",
        "beyond the F-16's airframe: alpha above 25 deg",
    ]
    assert (
        "for 2.00 s from t = 0.00 s (peak 10 g)" in lines[0] and "for 0.80 s from t = 0.00 s (peak 30 deg)" in lines[1]
    )


def test_a_run_beyond_the_airframe_warns_on_screen_and_in_the_summary(tmp_path, capsys):
    fast = tmp_path / "fast.toml"
    fast.write_text("[chaser]\nspeed_mps = 300.0\n[simulation]\nduration_s = 3.0\n")
    assert cli.main(["run", str(fast), "--out", str(tmp_path / "fast")]) == 0
    err = capsys.readouterr().err
    assert "smigc: warning: beyond the F-16's airframe: load factor above 9 g for" in err
    summary = json.loads((tmp_path / "fast" / "summary.json").read_text())
    assert summary["status"] == "completed" and summary["metrics"]["peak_load_factor_g"] > 9.0
    assert any(w.startswith("beyond the F-16's airframe: load factor") for w in summary["warnings"])
    calm = tmp_path / "calm.toml"
    calm.write_text("[simulation]\nduration_s = 3.0\n")
    assert cli.main(["run", str(calm), "--controller", "ppg-di", "--out", str(tmp_path / "calm")]) == 0
    assert "airframe" not in capsys.readouterr().err
    assert json.loads((tmp_path / "calm" / "summary.json").read_text())["warnings"] == []


def test_the_airframe_warning_does_not_depend_on_the_law(tmp_path, capsys):
    """A law of the user's own that pulls hard gets the same warning (the check reads the history)."""
    pull = tmp_path / "pull.py"
    pull.write_text(level_law("pull", banner=NO_PARAMS_BANNER, elevator_deg=-5.0, step="pull_step"))
    fast = tmp_path / "fast.toml"
    fast.write_text("[chaser]\nspeed_mps = 250.0\n[simulation]\nduration_s = 3.0\n")
    assert cli.main(["run", str(fast), "--controller", f"{pull}:Level", "--out", str(tmp_path / "pull")]) == 0
    summary = json.loads((tmp_path / "pull" / "summary.json").read_text())
    assert summary["controller"] == "pull" and summary["metrics"]["peak_load_factor_g"] > 9.0
    assert any(w.startswith("beyond the F-16's airframe: load factor above 9 g") for w in summary["warnings"])
    assert "smigc: warning: beyond the F-16's airframe" in capsys.readouterr().err


# --- smigc laws X, campaign law names, --resume ---------------------------------------------------


def test_laws_describes_only_the_laws_asked_for(capsys):
    assert cli.main(["laws", "smigc-ep", "--json"]) == 0
    assert [row["name"] for row in json.loads(capsys.readouterr().out)] == ["smigc-ep"]
    assert cli.main(["laws", "smigc-ep"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("smigc-ep  (") and "\nsmigc  (" not in out and "\nppg-di  (" not in out
    assert cli.main(["laws", f"{EXAMPLE}:LeadPursuit", "ppg-di", "--json"]) == 0
    assert [row["name"] for row in json.loads(capsys.readouterr().out)] == ["lead-pursuit", "ppg-di"]
    assert cli.main(["laws", "--json"]) == 0
    assert {"smigc", "ppg-di", "smigc-sta", "smigc-ep"} <= {r["name"] for r in json.loads(capsys.readouterr().out)}


@pytest.fixture(scope="module")
def user_law_campaign(tmp_path_factory):
    folder = tmp_path_factory.mktemp("campaign_law")
    law = folder / "no_params.py"
    law.write_text(level_law(banner=NO_PARAMS_BANNER))
    spec = folder / "short.toml"
    spec.write_text('[simulation]\nduration_s = 0.3\n[dispersions]\n"chaser.heading_deg" = { uniform = [-5.0, 5.0] }\n')
    out = folder / "mc"
    args = ["montecarlo", str(spec), "--n", "3", "--chunk-size", "2", "--workers", "0", "--out", str(out)]
    rc = cli.main([*args, "--controllers", f"smigc,{law}:Level"])
    return rc, spec, out, law, args


def test_a_campaign_names_a_users_law_by_its_name_as_compare_does(user_law_campaign, capsys):
    rc, _, out, law, _ = user_law_campaign
    assert rc == 0
    frame = pd.read_parquet(out / "results.parquet")
    assert set(frame["controller"]) == {"smigc", "level"} and len(frame) == 6
    summary = json.loads((out / "summary.json").read_text())
    assert list(summary["by_controller"]) == ["smigc", "level"]
    assert summary["controllers"] == ["smigc", f"{law}:Level"]  # what was flown, as it was named
    assert cli.main(["replay", str(out), "--engagement", "1", "--controller", "level", "--out", str(out / "r")]) == 0
    assert json.loads((out / "r" / "summary.json").read_text())["controller"] == "level"
    assert cli.main(["replay", str(out), "--engagement", "1", "--controller", "ppg-di"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1] == "smigc: error: --controller ppg-di: the campaign flew smigc, level"
    assert all("names the law in file" in line for line in err[:-1])


def test_a_refused_resume_says_which_setting_differs(user_law_campaign, capsys):
    rc, spec, out, law, args = user_law_campaign
    assert rc == 0
    laws = ["--controllers", f"smigc,{law}:Level"]
    assert cli.main([*args, *laws, "--resume", "--seed", "7"]) == 2
    assert one_line_error(capsys).endswith(f"--resume: {out} holds a different campaign: seed was 0, now 7")
    assert cli.main([*args, "--resume", "--n", "4", "--controller", "smigc"]) == 2
    err = one_line_error(capsys)
    assert "n was 3, now 4" in err and f"controllers was ['smigc', '{law}:Level'], now ['smigc']" in err
    spec.write_text(spec.read_text().replace("duration_s = 0.3", "duration_s = 0.4"))
    assert cli.main([*args, *laws, "--resume"]) == 2
    assert "base.simulation.duration_s was 0.3, now 0.4" in one_line_error(capsys)
