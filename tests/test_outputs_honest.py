"""Outputs never lost and figures that compare honestly (issue 11, sections 4, 5 and 9):
``compare`` writes every file before stdout and survives a closed stdout; a run that stops
at t = 0 says the actual LOS error, fills the initial LOS error from the geometry and draws
the geometry and the reason; compare's panels share each row's y axis."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import matplotlib.pyplot as plt
import pytest

from smigc import load_scenario, simulate
from smigc.outputs.plots import FIGURE_FILES, figure_attitude, figure_range_los, figure_surfaces, figure_trajectory
from smigc.scenario import scenario_from_dict

ABEAM = {  # the target 2 km due east of a chaser heading north: LOS error 90 deg at t = 0
    "chaser": {"north_m": 0.0, "east_m": 0.0, "altitude_m": 1000.0},
    "target": {"north_m": 0.0, "east_m": 2000.0, "altitude_m": 1000.0},
    "simulation": {"duration_s": 20.0},
}
ABEAM_TOML = (
    "[chaser]\nnorth_m = 0.0\neast_m = 0.0\naltitude_m = 1000.0\n"
    "[target]\nnorth_m = 0.0\neast_m = 2000.0\naltitude_m = 1000.0\n[simulation]\nduration_s = 20.0\n"
)


@pytest.fixture(scope="module")
def abeam_runs():
    scenario = scenario_from_dict(ABEAM, name="abeam")
    return [("a) ", simulate(scenario, "ppg-di")), ("b) ", simulate(scenario, "smigc"))]


@pytest.fixture(scope="module")
def paper_runs():
    scenario = load_scenario("paper")
    return [("a) ", simulate(scenario, "ppg-di")), ("b) ", simulate(scenario, "smigc"))]


def _rows(fig) -> list[list]:
    """The figure's axes by row of its grid, left to right."""
    rows: dict[int, list] = {}
    for ax in fig.axes:
        spec = ax.get_subplotspec()
        rows.setdefault(spec.rowspan.start, []).append((spec.colspan.start, ax))
    return [[ax for _, ax in sorted(row, key=lambda ca: ca[0])] for _, row in sorted(rows.items())]


def _texts(ax) -> str:
    return " ".join(t.get_text() for t in ax.texts) + " " + ax.get_title()


def test_compare_with_a_closed_stdout_writes_everything_and_exits_0(tmp_path):
    path = tmp_path / "short.toml"
    path.write_text("[simulation]\nduration_s = 3.0\n")
    out = tmp_path / "c"
    proc = subprocess.Popen(
        [sys.executable, "-m", "smigc", "compare", str(path), "--out", str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    proc.stdout.close()  # the reader is gone before anything is printed (like `| head -0`)
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=300) == 0, err
    assert "Traceback" not in err and "Broken pipe" not in err and "BrokenPipe" not in err
    for name in (*FIGURE_FILES.values(), "metrics.md", "summary.json"):
        assert (out / name).is_file(), name
    for law in ("ppg-di", "smigc"):
        assert (out / law / "history.csv").is_file() and (out / law / "summary.json").is_file()


def test_compare_piped_to_head_exits_0(tmp_path):
    path = tmp_path / "short.toml"
    path.write_text("[simulation]\nduration_s = 3.0\n")
    out = tmp_path / "h"
    cmd = f"{sys.executable} -m smigc compare {path} --out {out} | head -1; echo rc=${{PIPESTATUS[0]}}"
    proc = subprocess.run(["bash", "-c", cmd], capture_output=True, text=True, timeout=300)
    assert proc.stdout.strip().endswith("rc=0"), proc.stdout + proc.stderr
    assert "Traceback" not in proc.stderr
    assert (out / "metrics.md").is_file() and (out / "fig2_trajectory.png").is_file()


def test_abeam_stop_says_the_actual_error(abeam_runs):
    res = abeam_runs[1][1]
    assert res.status == "target_abeam"
    assert "LOS error 90.0 deg, beyond 87 deg" in res.message and "t = 0.00 s" in res.message
    assert res.metrics["initial_los_error_deg"] == pytest.approx(90.0, abs=1e-9)


def test_initial_los_error_from_geometry_matches_the_engine(abeam_runs):
    """The Python-side geometry gives what the engine measures at its first row."""
    flown = abeam_runs[0][1]  # PPG/DI flies this one, so the engine recorded t = 0
    scenario = flown.scenario
    assert flown.metrics["initial_los_error_deg"] == pytest.approx(scenario.initial_los_error_deg(), abs=1e-9)
    paper = load_scenario("paper")
    res = simulate(paper, record_history=False)
    assert paper.initial_los_error_deg() == pytest.approx(res.metrics["initial_los_error_deg"], abs=1e-9)
    assert paper.initial_los_error_deg() == pytest.approx(45.47, abs=0.01)
    # by hand: bearing 45.7 deg (2200 m north, 2000 m east), elevation atan(1000 / 2973)
    dn, de, dh = 2200.0, 2000.0, 1000.0
    want = math.degrees(math.acos(dn / math.sqrt(dn * dn + de * de + dh * dh)))
    assert paper.initial_los_error_deg() == pytest.approx(want, abs=1e-9)


def test_metrics_md_has_the_initial_los_error(tmp_path):
    from smigc import cli

    path = tmp_path / "abeam.toml"
    path.write_text(ABEAM_TOML)
    assert cli.main(["compare", str(path), "--out", str(tmp_path / "c")]) == 0
    table = (tmp_path / "c" / "metrics.md").read_text()
    row = next(line for line in table.splitlines() if line.startswith("| initial LOS error"))
    assert row == "| initial LOS error [deg] | 90.00 | 90.00 |"
    smigc = json.loads((tmp_path / "c" / "smigc" / "summary.json").read_text())
    assert "LOS error 90.0 deg" in smigc["message"]


def test_stopped_run_draws_the_geometry_and_the_reason(abeam_runs):
    fig = figure_trajectory(abeam_runs)
    ax_flown, ax_stopped = fig.axes
    title = " ".join(ax_stopped.get_title().split())
    assert "nothing flew" in title and "LOS error 90.0 deg" in title
    assert len(ax_stopped.collections) >= 2  # the two start points
    assert len(ax_stopped.lines) >= 3  # two headings and the line of sight
    labels = [t.get_text() for t in ax_stopped.get_legend().get_texts()]
    assert "line of sight" in labels
    plt.close(fig)
    for maker in (figure_range_los, figure_attitude, figure_surfaces):
        fig = maker(abeam_runs)
        rows = _rows(fig)
        per_run = len(rows[0]) // 2  # Figures 4 and 5 add a zoomed column to each run's
        ppg, smigc = [row[:per_run] for row in rows], [row[per_run:] for row in rows]
        assert "nothing flew" in _texts(smigc[0][0]), maker.__name__
        assert all(not ax.lines for row in smigc for ax in row), maker.__name__
        assert all(ax.lines for row in ppg for ax in row), maker.__name__  # PPG/DI flew
        plt.close(fig)


def test_single_stopped_run_writes_figures_that_say_so(abeam_runs, tmp_path):
    from smigc.outputs.plots import write_figures

    paths = write_figures([("", abeam_runs[1][1])], tmp_path)
    assert [p.name for p in paths] == list(FIGURE_FILES.values())
    fig = figure_surfaces([("", abeam_runs[1][1])])
    assert "nothing flew" in _texts(fig.axes[0])
    plt.close(fig)


@pytest.mark.parametrize("maker", [figure_range_los, figure_attitude, figure_surfaces])
def test_compare_panels_share_each_rows_y_axis(paper_runs, maker):
    fig = maker(paper_runs)
    fig.canvas.draw()
    for i, row in enumerate(_rows(fig)):
        assert len({ax.get_ylim() for ax in row}) == 1, (maker.__name__, i)
    plt.close(fig)


def test_trajectory_panels_share_their_limits(paper_runs):
    fig = figure_trajectory(paper_runs)
    a, b = fig.axes
    assert a.get_xlim() == b.get_xlim() and a.get_ylim() == b.get_ylim() and a.get_zlim() == b.get_zlim()
    plt.close(fig)


def test_in_flight_abeam_stop_gives_the_last_recorded_error():
    from smigc.result import Status, refine_stop

    scenario = load_scenario("paper")
    metrics = {"initial_los_error_deg": 45.5, "flown_s": 12.0, "stop_time_s": 12.0, "final_los_error_deg": 86.94}
    message = "the target is abeam or behind the chaser (LOS error beyond 87 deg), where SMIGC is undefined at t = 12 s"
    got = refine_stop(Status.TARGET_ABEAM, message, metrics, scenario)
    assert got == message + " (LOS error 86.9 deg at the last recorded step)"
    assert metrics["initial_los_error_deg"] == 45.5  # the engine's own value is kept
    assert refine_stop(Status.GROUND, "the chaser hit the ground", dict(metrics), scenario) == (
        "the chaser hit the ground"
    )
    assert refine_stop(Status.TARGET_ABEAM, message, dict(metrics), None) == message
