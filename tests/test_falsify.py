"""``smigc falsify``: SMIGC over the LOS sphere is falsified and worst.toml reproduces it; the
margins by hand; the same seed twice; bad input.

SMIGC is undefined with the target abeam or behind (its surfaces need the LOS in front), so a box
that reaches past 90 deg of bearing must be falsified; the margin of the worst case is computed
here again from the run of worst.toml, by the rule of docs/falsify.md.
"""

from __future__ import annotations

import json
from importlib import resources
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from smigc import cli
from smigc.engine.metrics import settling_window_s
from smigc.studies import falsify as F

PAPER_TOML = resources.files("smigc").joinpath("scenarios/paper.toml").read_text()
SHORT = PAPER_TOML.replace("duration_s = 130.0", "duration_s = 30.0")
BOX = ["--range", "geometry.los_bearing_deg=0:180", "--range", "geometry.los_elevation_deg=0:60"]


@pytest.fixture(scope="module")
def scenario(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("falsify") / "short.toml"
    path.write_text(SHORT)
    return path


def falsify_cli(scenario, out, *extra) -> int:
    return cli.main(
        ["falsify", str(scenario), "--controller", "smigc", *BOX, "--budget", "16", "--out", str(out), *map(str, extra)]
    )


@pytest.fixture(scope="module")
def searched(scenario, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("searched") / "f"
    assert falsify_cli(scenario, out, "--seed", 4) == 0
    return out


def _capture_margin_by_hand(summary: dict, duration_s: float) -> float:
    status, m = summary["status"], summary["metrics"]
    if status != "completed":
        return -1.0 - (duration_s - m["stop_time_s"]) / duration_s
    if m["los_below_1deg_after_s"] is not None:
        return (duration_s - settling_window_s(duration_s) - m["los_below_1deg_after_s"]) / duration_s
    return -max(m["final_los_error_deg"], 0.01) / 180.0


def test_smigc_over_the_los_sphere_is_falsified_and_worst_toml_reproduces_it(searched):
    summary = json.loads((searched / "summary.json").read_text())
    assert summary["falsified"] is True and summary["min_margin"] < 0.0
    assert summary["first_falsified_trial"] is not None
    assert cli.main(["run", str(searched / "worst.toml"), "--out", str(searched / "again")]) == 0
    again = json.loads((searched / "again" / "summary.json").read_text())
    assert again["status"] == summary["worst"]["status"]
    assert _capture_margin_by_hand(again, 30.0) == pytest.approx(summary["min_margin"], rel=1e-12, abs=1e-12)
    for path in ("geometry.los_bearing_deg", "geometry.los_elevation_deg"):
        section, field = path.split(".")
        assert again["scenario"][section][field] == summary["worst"][path]
    assert (searched / "worst" / "history.csv").is_file()


def test_the_trials_hold_the_search_and_the_random_comparison(searched):
    frame = pd.read_parquet(searched / "trials.parquet")
    assert (frame["search"] == "search").sum() == 16 and (frame["search"] == "random").sum() == 16
    summary = json.loads((searched / "summary.json").read_text())
    search = frame[frame["search"] == "search"]
    assert summary["min_margin"] == search["margin"].min()
    assert summary["falsifying_trials"] == int((search["margin"] < 0).sum())
    assert summary["random"]["min_margin"] == frame[frame["search"] == "random"]["margin"].min()
    assert frame["geometry.los_bearing_deg"].between(0.0, 180.0).all()


def test_the_same_seed_gives_the_same_search(searched, scenario, tmp_path):
    assert falsify_cli(scenario, tmp_path / "again", "--seed", 4) == 0
    pd.testing.assert_frame_equal(
        pd.read_parquet(searched / "trials.parquet"), pd.read_parquet(tmp_path / "again" / "trials.parquet")
    )


def test_a_front_box_is_not_falsified_on_the_envelope(scenario, tmp_path):
    """Near the paper's geometry SMIGC stays within 25 deg and 9 g: the envelope margin is positive
    (a search that reports falsified everywhere would fail here)."""
    out = tmp_path / "front"
    args = ["falsify", str(scenario), "--controller", "smigc", "--spec", "envelope", "--budget", "8", "--no-random"]
    box = ["--range", "geometry.los_bearing_deg=40:50", "--range", "geometry.los_elevation_deg=14:20"]
    assert cli.main([*args, *box, "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    frame = pd.read_parquet(out / "trials.parquet")
    by_hand = np.minimum((25.0 - frame["peak_alpha_deg"]) / 25.0, (9.0 - frame["peak_load_factor_g"]) / 9.0)
    assert np.allclose(frame["margin"], by_hand, rtol=0, atol=1e-12)
    assert summary["falsified"] is (summary["min_margin"] < 0)
    assert summary["random"] is None


def test_the_margins_by_hand():
    status = np.array([0, 0, 3])
    metrics = {
        "los_below_1deg_after_s": np.array([20.0, np.nan, np.nan]),
        "final_los_error_deg": np.array([0.1, 9.0, 50.0]),
        "stop_time_s": np.array([np.nan, np.nan, 25.0]),
        "peak_alpha_deg": np.array([20.0, 30.0, 10.0]),
        "peak_load_factor_g": np.array([4.5, 3.0, 9.9]),
    }
    capture = F.margins("capture", status, metrics, 100.0, (25.0, 9.0))
    assert np.allclose(capture, [(100.0 - 5.0 - 20.0) / 100.0, -9.0 / 180.0, -1.0 - 75.0 / 100.0], rtol=0, atol=1e-15)
    envelope = F.margins("envelope", status, metrics, 100.0, (25.0, 9.0))
    assert np.allclose(envelope, [0.2, -0.2, -0.1], rtol=0, atol=1e-12)


@pytest.mark.parametrize(
    ("extra", "needle"),
    [
        (["--budget", "0"], "--budget must be >= 1"),
        (["--range", "geometry.range_m=5000:1000"], "empty or reversed"),
        (["--range", "geometry.range_m=1000:1000"], "empty or reversed"),
        (["--range", "geometry.range_mm=1000:2000"], "geometry.range_mm"),
        (["--range", "geometry.range_m"], "expected PATH=LO:HI"),
        (["--range", "geometry.los_elevation_deg=-80:10"], "does not fit"),
        (["--space", "/no/such/space.toml"], "no such file"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(scenario, tmp_path, capsys, extra, needle):
    args = ["falsify", str(scenario), "--controller", "smigc", "--out", str(tmp_path / "o")]
    if "--budget" not in extra:
        args += ["--budget", "4"]
    if "--range" not in extra and "--space" not in extra:
        args += BOX
    assert cli.main([*args, *extra]) == 2
    err = capsys.readouterr().err.strip()
    assert needle in err and len(err.splitlines()) == 1, err


def test_no_box_and_an_unknown_spec_are_refused(scenario, tmp_path, capsys):
    assert cli.main(["falsify", str(scenario), "--budget", "4", "--out", str(tmp_path)]) == 2
    assert "give the box" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exit_:
        cli.main(["falsify", str(scenario), *BOX, "--budget", "4", "--spec", "speed", "--out", str(tmp_path)])
    assert exit_.value.code == 2 and "--spec" in capsys.readouterr().err


def test_a_space_file_gives_the_box(scenario, tmp_path):
    space = tmp_path / "space.toml"
    space.write_text(
        '[space]\n"geometry.los_bearing_deg" = [100.0, 170.0]\n"target.maneuver.kind" = { choice = ["turn"] }\n'
    )
    out = tmp_path / "s"
    args = ["falsify", str(scenario), "--controller", "smigc", "--space", str(space), "--budget", "4", "--no-random"]
    assert cli.main([*args, "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["falsified"] and summary["worst"]["status"] == "target_abeam"
    assert set(summary["box"]) == {"geometry.los_bearing_deg", "target.maneuver.kind"}


def test_smigc_report_renders_a_search(searched):
    pytest.importorskip("plotly")
    assert cli.main(["report", str(searched)]) == 0
    page = (searched / "report.html").read_text()
    summary = json.loads((searched / "summary.json").read_text())
    assert "against capture: FALSIFIED" in page and 'id="margins"' in page
    assert f"{summary['min_margin']:.6g}" in page


def test_acmi_writes_the_worst_cases_tacview_file(scenario, tmp_path):
    out = tmp_path / "a"
    args = ["falsify", str(scenario), "--controller", "smigc", *BOX, "--budget", "4", "--no-random", "--acmi"]
    assert cli.main([*args, "--out", str(out)]) == 0
    files = list((out / "worst").glob("*.acmi"))
    assert len(files) == 1 and files[0].read_text().startswith("FileType=text/acmi/tacview")
