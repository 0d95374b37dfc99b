"""``smigc run`` and ``smigc compare``: exit codes, history.csv columns, summary.json,
the four figures, and metrics.md with one column per law."""

from __future__ import annotations

import csv
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from smigc import cli, load_scenario, simulate

ISSUE_COLUMNS = [
    "time_s",
    "north_m",
    "east_m",
    "altitude_m",
    "target_north_m",
    "target_east_m",
    "target_altitude_m",
    "speed_mps",
    "range_m",
    "los_error_deg",
    "alpha_deg",
    "beta_deg",
    "roll_deg",
    "bank_deg",
    "load_factor_g",
    "elevator_deg",
    "aileron_deg",
    "rudder_deg",
    "elevator_cmd_deg",
    "aileron_cmd_deg",
    "rudder_cmd_deg",
    "throttle",
]
FIGURES = ["fig2_trajectory.png", "fig3_range_los.png", "fig4_alpha_roll_beta.png", "fig5_surface_commands.png"]
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def read_csv(path):
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    header, body = rows[0], np.array(rows[1:], dtype=float)
    return header, {name: body[:, i] for i, name in enumerate(header)}


@pytest.fixture(scope="module")
def smigc_out(tmp_path_factory):
    out = tmp_path_factory.mktemp("run_smigc")
    rc = cli.main(["run", "paper", "--out", str(out)])
    return rc, out


@pytest.fixture(scope="module")
def ppgdi_out(tmp_path_factory):
    out = tmp_path_factory.mktemp("run_ppgdi")
    rc = cli.main(["run", "paper", "--controller", "ppg-di", "--out", str(out)])
    return rc, out


@pytest.fixture(scope="module")
def reference():
    return {"smigc": simulate(load_scenario("paper")), "ppg-di": simulate(load_scenario("paper"), "ppg-di")}


def test_run_paper_exit_0_and_files(smigc_out):
    rc, out = smigc_out
    assert rc == 0
    for name in ["history.csv", "summary.json", *FIGURES]:
        assert (out / name).is_file(), name
    for fig in FIGURES:
        data = (out / fig).read_bytes()
        assert data.startswith(PNG_MAGIC) and len(data) > 10_000, fig


def test_history_csv_columns_and_content(smigc_out, reference):
    _, out = smigc_out
    header, cols = read_csv(out / "history.csv")
    for name in ISSUE_COLUMNS + ["sigma1", "sigma2", "sigma3"]:
        assert name in header, name
    assert "alpha_cmd_deg" not in header  # PPG/DI's own channels are not in an SMIGC file
    assert len(header) == len(set(header))
    ref = reference["smigc"]
    assert len(cols["time_s"]) == len(ref.time_s) == 13001
    for name in header:
        np.testing.assert_allclose(cols[name], ref[name], rtol=1e-9, atol=1e-12, err_msg=name)
    # the CSV is in SI and degrees: 200 m, 154 m/s, 45.5 deg
    assert cols["speed_mps"][0] == pytest.approx(154.0, abs=1e-6)
    assert cols["los_error_deg"][0] == pytest.approx(45.5, abs=0.1)
    assert cols["altitude_m"][0] == pytest.approx(524.0, abs=1e-6)
    assert cols["range_m"][-1] == pytest.approx(200.0, abs=10.0)


def test_summary_json(smigc_out, reference):
    _, out = smigc_out
    s = json.loads((out / "summary.json").read_text())
    for key in ("status", "message", "controller", "tuning_parameters", "wall_time_s", "metrics"):
        assert key in s, key
    assert s["status"] == "completed"
    assert s["controller"] == "smigc"
    assert s["tuning_parameters"] == 2
    assert isinstance(s["wall_time_s"], float) and 0.0 < s["wall_time_s"] < 60.0
    assert s["message"] and "\n" not in s["message"]
    ref = reference["smigc"].metrics
    for key, value in ref.items():
        if isinstance(value, float) and math.isnan(value):
            assert s["metrics"][key] is None, key  # NaN written as null: valid JSON
        else:
            assert s["metrics"][key] == pytest.approx(value, rel=1e-12), key
    assert s["metrics"]["los_below_5deg_after_s"] <= 4.0


def test_run_prints_a_summary(tmp_path, capsys):
    rc = cli.main(["run", "paper", "--out", str(tmp_path / "o")])
    text = capsys.readouterr().out
    assert rc == 0
    assert "SMIGC" in text and "completed" in text and "LOS < 5 deg after" in text
    assert str(tmp_path / "o") in text


def test_run_ppgdi(ppgdi_out, reference):
    rc, out = ppgdi_out
    assert rc == 0
    header, cols = read_csv(out / "history.csv")
    for name in ISSUE_COLUMNS + ["alpha_cmd_deg", "bank_cmd_deg"]:
        assert name in header, name
    assert "sigma1" not in header
    s = json.loads((out / "summary.json").read_text())
    assert s["controller"] == "ppg-di" and s["tuning_parameters"] == 7 and s["status"] == "completed"
    np.testing.assert_allclose(cols["los_error_deg"], reference["ppg-di"]["los_error_deg"], rtol=1e-9, atol=1e-12)
    for fig in FIGURES:
        assert (out / fig).read_bytes().startswith(PNG_MAGIC)


def test_run_scenario_file(tmp_path):
    path = tmp_path / "short.toml"
    path.write_text('[controller]\nkind = "ppg-di"\n[simulation]\nduration_s = 3.0\n')
    out = tmp_path / "o"
    assert cli.main(["run", str(path), "--out", str(out)]) == 0
    header, cols = read_csv(out / "history.csv")
    assert len(cols["time_s"]) == 301
    assert cols["time_s"][-1] == pytest.approx(3.0)
    assert json.loads((out / "summary.json").read_text())["controller"] == "ppg-di"


def test_run_stopped_scenario_still_writes_results(tmp_path):
    path = tmp_path / "departs.toml"
    path.write_text("[controller.smigc]\nomega_n_rps = 2.2\n[simulation]\nduration_s = 10.0\n")
    out = tmp_path / "o"
    rc = cli.main(["run", str(path), "--out", str(out)])
    assert rc == 0  # a physical outcome, not an input error (README: exits 0, says why)
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "alpha_out_of_tables"
    assert "angle of attack" in s["message"]
    _, cols = read_csv(out / "history.csv")
    assert len(cols["time_s"]) == round(s["metrics"]["stop_time_s"] / 0.01)


@pytest.fixture(scope="module")
def compare_out(tmp_path_factory):
    out = tmp_path_factory.mktemp("compare")
    rc = cli.main(["compare", "paper", "--out", str(out)])
    return rc, out


def test_compare(compare_out, smigc_out, reference):
    rc, out = compare_out
    assert rc == 0
    for fig in FIGURES:
        data = (out / fig).read_bytes()
        assert data.startswith(PNG_MAGIC), fig
    # side by side: the compare figures are wider than a single run's (Figure 2, at true scale,
    # stacks a full-width row per law: taller)
    import matplotlib.image as mpimg

    for fig in FIGURES:
        single = mpimg.imread(str(smigc_out[1] / fig))
        both = mpimg.imread(str(out / fig))
        across = 0 if fig == "fig2_trajectory.png" else 1
        assert both.shape[across] > 1.5 * single.shape[across], fig
    for kind in ("ppg-di", "smigc"):
        s = json.loads((out / kind / "summary.json").read_text())
        assert s["controller"] == kind
        assert (out / kind / "history.csv").is_file()
    table = (out / "metrics.md").read_text()
    lines = [ln for ln in table.splitlines() if ln.startswith("|")]
    assert "PPG/DI" in lines[0] and "SMIGC" in lines[0]
    assert lines[0].index("PPG/DI") < lines[0].index("SMIGC")
    rows = {ln.split("|")[1].strip(): [c.strip() for c in ln.split("|")[2:-1]] for ln in lines[2:]}
    assert rows["tuning parameters"] == ["7", "2"]
    assert rows["status"] == ["completed", "completed"]
    p5 = reference["ppg-di"].metrics["los_below_5deg_after_s"]
    s5 = reference["smigc"].metrics["los_below_5deg_after_s"]
    assert rows["LOS < 5 deg after [s]"] == [f"{p5:.2f}", f"{s5:.2f}"]
    assert float(rows["initial LOS error [deg]"][0]) == pytest.approx(45.5, abs=0.1)
    both_summary = json.loads((out / "summary.json").read_text())
    assert set(both_summary) == {"ppg-di", "smigc"}


def test_python_m_smigc_run(tmp_path):
    out = tmp_path / "sub"
    env = {**os.environ, "MPLBACKEND": "Agg"}
    proc = subprocess.run(
        [sys.executable, "-m", "smigc", "run", "paper", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=300,
        env=env,
    )
    assert proc.returncode == 0, proc.stderr
    assert (out / "history.csv").is_file() and (out / "summary.json").is_file()
    assert json.loads((out / "summary.json").read_text())["status"] == "completed"
    assert "Traceback" not in proc.stderr


def test_python_m_smigc_bad_file_exit_2(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("[chaser]\nsped_mps = 100.0\n")
    proc = subprocess.run(
        [sys.executable, "-m", "smigc", "run", str(path), "--out", str(tmp_path / "o")],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 2
    assert proc.stderr.strip().count("\n") == 0 and "chaser.sped_mps" in proc.stderr


def test_run_that_stops_at_the_first_step(tmp_path):
    """Target abeam at t = 0: SMIGC stops before any row; the files still say why."""
    path = tmp_path / "abeam.toml"
    path.write_text(
        "[chaser]\nnorth_m = 0.0\neast_m = 0.0\naltitude_m = 1000.0\n"
        "[target]\nnorth_m = 0.0\neast_m = 2000.0\naltitude_m = 1000.0\n"
    )
    out = tmp_path / "o"
    assert cli.main(["run", str(path), "--out", str(out)]) == 0
    lines = (out / "history.csv").read_text().splitlines()
    assert len(lines) == 1 and lines[0].startswith("time_s,")
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "target_abeam"
    assert s["metrics"]["stop_time_s"] == 0.0


def test_out_that_is_a_file_exits_2_before_flying(tmp_path, capsys):
    blocker = tmp_path / "taken"
    blocker.write_text("not a folder")
    assert cli.main(["run", "paper", "--out", str(blocker)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "taken" in err[0] and "Traceback" not in err[0]


def test_coarse_step_for_the_sliding_loop_warns(tmp_path, capsys):
    """k omega_n dt = 20 * pi/3 * 0.05 = 1.05 > 0.45 (method.md): flown, but with a warning."""
    path = tmp_path / "coarse.toml"
    path.write_text("[simulation]\nduration_s = 2.0\nstep_s = 0.05\n")
    assert cli.main(["run", str(path), "--out", str(tmp_path / "o")]) == 0
    err = capsys.readouterr().err
    assert "warning" in err and "step_s" in err
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert any("1.05" in w for w in summary["warnings"])
    fine = simulate(load_scenario("paper").model_copy(update={}), "smigc", record_history=False)
    assert fine.extra["warnings"] == []
