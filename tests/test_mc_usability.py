"""Monte Carlo output a user can read (issue 11, section 3): a colour and legend entry per
status, histogram titles that count every member, warnings for turn/weave draws that fly
straight and for a file that inherits the paper scenario, departures as a table, --resume
on a finished campaign, and Ctrl-C without Dask's noise."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import matplotlib.colors as mcolors
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from smigc import cli
from smigc.outputs.mc_plots import figure_los_vs_settling, settling_title
from smigc.outputs.status_colors import STATUS_COLORS, STATUS_ORDER, status_colors
from smigc.result import Status
from smigc.studies import montecarlo as mc


def _frame() -> pd.DataFrame:
    statuses = ["completed"] * 6 + ["alpha_out_of_tables"] * 3 + ["ground", "untrimmable"]
    settle = [5.0, 6.0, 7.0, 8.0, np.nan, np.nan] + [np.nan] * 5
    return pd.DataFrame(
        {
            "controller": ["smigc"] * len(statuses),
            "status": statuses,
            "los_below_1deg_after_s": settle,
            "initial_los_error_deg": np.linspace(30.0, 60.0, len(statuses)),
        }
    )


def test_every_status_has_its_own_colour():
    assert set(STATUS_ORDER) >= {s.label for s in Status} | {"invalid_sample", "untrimmable"}
    rgb = [mcolors.to_rgb(c) for c in STATUS_COLORS.values()]
    assert len(set(rgb)) == len(rgb)
    colors = status_colors(["completed", "alpha_out_of_tables", "made_up"])
    assert len({mcolors.to_rgb(c) for c in colors.values()}) == 3
    assert mcolors.to_rgb(colors["completed"]) != mcolors.to_rgb(colors["alpha_out_of_tables"])


def test_los_vs_settling_legend_has_one_entry_per_status():
    fig = figure_los_vs_settling(_frame())
    ax = fig.axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels == ["completed (6)", "alpha_out_of_tables (3)", "ground (1)", "untrimmable (1)"]
    colours = [tuple(c.get_facecolor()[0][:3]) for c in ax.collections]
    assert len(set(colours)) == len(colours) == 4
    plt.close(fig)


def test_settling_title_counts_every_member():
    title = settling_title("smigc", _frame(), "los_below_1deg_after_s")
    assert title == (
        "SMIGC: 4 settled, 2 never, 4 departed (3 alpha_out_of_tables, 1 ground), 1 not flown (1 untrimmable)"
    )
    only = _frame()[_frame()["status"] == "completed"]
    assert settling_title("smigc", only, "los_below_1deg_after_s") == "SMIGC: 4 settled, 2 never, 0 departed"


def test_departures_print_as_a_table():
    rows = cli.departures_table({"ground": 2, "alpha_out_of_tables": 43})
    assert rows == ["    alpha_out_of_tables      43", "    ground                    2"]
    assert cli.departures_table({}) == ["    none"]


def _write(tmp_path, text: str):
    path = tmp_path / "campaign.toml"
    path.write_text(text)
    return path


HEADING = '[dispersions]\n"chaser.heading_deg" = { normal = [0, 1] }\n'
SHORT = "[simulation]\nduration_s = 2.0\n"
KIND_ONLY = '[dispersions]\n"target.maneuver.kind" = { choice = ["straight", "turn", "weave"] }\n'


def test_dispersions_only_file_says_what_it_inherits(tmp_path):
    _, _, notes = mc.read_campaign_spec(_write(tmp_path, HEADING))
    assert len(notes) == 1
    assert notes[0].startswith("note:") and "paper scenario" in notes[0] and "smigc run paper" in notes[0]
    assert "north -2000 m" in notes[0] and "130 s" in notes[0]
    _, _, notes = mc.read_campaign_spec(_write(tmp_path, SHORT + HEADING))
    assert notes == []


def test_turn_and_weave_with_zero_rates_warn(tmp_path):
    _, _, notes = mc.read_campaign_spec(_write(tmp_path, "[simulation]\nduration_s = 2.0\n" + KIND_ONLY))
    assert len(notes) == 1 and notes[0].startswith("warning:")
    assert "turn and weave" in notes[0] and "turn_rate_dps is 0" in notes[0] and "fly straight" in notes[0]
    rates = '"target.maneuver.turn_rate_dps" = { uniform = [-3.0, 3.0] }\n'
    assert mc.read_campaign_spec(_write(tmp_path, "[simulation]\nduration_s = 2.0\n" + KIND_ONLY + rates))[2] == []
    nominal = "[target.maneuver]\nturn_rate_dps = 2.0\n"
    assert mc.read_campaign_spec(_write(tmp_path, nominal + KIND_ONLY))[2] == []
    straight = '[simulation]\nduration_s = 2.0\n[dispersions]\n"target.maneuver.kind" = { choice = ["straight"] }\n'
    assert mc.read_campaign_spec(_write(tmp_path, straight))[2] == []


def test_cli_prints_notes_departures_and_resume(tmp_path, capsys):
    spec = _write(tmp_path, "[simulation]\nduration_s = 2.0\n" + KIND_ONLY)
    out = tmp_path / "mc"
    args = ["montecarlo", str(spec), "--n", "4", "--chunk-size", "2", "--workers", "0", "--out", str(out)]
    assert cli.main(args) == 0
    captured = capsys.readouterr()
    assert "smigc: warning:" in captured.err and "fly straight" in captured.err
    assert "  departures:\n    none\n" in captured.out and "{" not in captured.out
    assert cli.main([*args, "--resume"]) == 0
    err = capsys.readouterr().err
    assert "--resume: nothing to do: all 2 chunks" in err
    (out / "chunks" / "chunk-000001.parquet").unlink()
    assert cli.main([*args, "--resume"]) == 0
    assert "--resume: 1 of 2 chunks already done; flying the other 1" in capsys.readouterr().err


def test_ctrl_c_on_a_dask_campaign_prints_only_our_message(tmp_path):
    """SIGINT to the whole process group, as a terminal's Ctrl-C does, while chunks fly."""
    out = tmp_path / "mc"
    cmd = [sys.executable, "-m", "smigc", "montecarlo", "paper-dispersed", "--n", "400", "--chunk-size", "10"]
    proc = subprocess.Popen(
        [*cmd, "--workers", "2", "--out", str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        start_new_session=True,
    )
    deadline = time.time() + 240
    chunks = out / "chunks"
    while time.time() < deadline and not (chunks.is_dir() and any(chunks.glob("*.parquet"))):
        if proc.poll() is not None:
            break
        time.sleep(0.2)
    assert proc.poll() is None, proc.stderr.read().decode()
    time.sleep(0.5)  # more chunks under way on both workers
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    err = err.decode()
    assert proc.returncode == 130, err
    assert "CancelledError" not in err and "Traceback" not in err and "WARNING" not in err, err
    assert err.strip().endswith("continue with --resume"), err
    assert err.strip().splitlines()[-1].startswith("smigc: interrupted;")


def test_resume_report_needs_resume(tmp_path):
    """Without --resume nothing is reported about chunks."""
    heard = []
    base, disp, _ = mc.read_campaign_spec(_write(tmp_path, SHORT + HEADING))
    campaign = mc.Campaign(base, disp, 2, 0, ("smigc",), 2)
    mc.execute(campaign, tmp_path / "o", workers=0, report=heard.append)
    assert heard == []
