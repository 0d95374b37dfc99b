"""report.html without a browser: self-contained, decimated, every law and diagnostic shown,
the campaign page, speed, and bad input. (tests/test_outputs_browser.py opens it in Chromium.)"""

from __future__ import annotations

import json
import re
import time

import numpy as np
import pytest

from smigc import cli
from smigc.cli import outputs as outputs_cli
from smigc.outputs.acmi import write_acmi
from smigc.outputs.report import STANDARD_COLUMNS, minmax_decimate, write_report
from smigc.outputs.rundir import read_history, read_run_folder

pytest_plugins = ("outputs_fixtures",)
pytest.importorskip("plotly", reason="plotly is a test dependency: pip install -e '.[test]'")


def figures(path):
    text = path.read_text()
    match = re.search(r"const FIGURES=(\{.*?\});const CONFIG=", text, re.S)
    return text, json.loads(match.group(1).replace("<\\/", "</"))


def test_report_is_self_contained(short_compare):
    assert cli.main(["report", str(short_compare)]) == 0
    text, figs = figures(short_compare / "report.html")
    assert not re.search(r"<script[^>]+src=", text), "no external script"
    assert not re.search(r"<link[^>]+href=", text), "no external style sheet"
    assert "Plotly.newPlot" in text and "plotly.js" in text[:200_000].lower()
    assert set(figs) == {"timeseries", "trajectory"}


def test_every_law_and_every_diagnostic_is_plotted(short_compare):
    assert cli.main(["report", str(short_compare)]) == 0
    text, figs = figures(short_compare / "report.html")
    laws = [p for p in sorted(short_compare.iterdir()) if (p / "history.csv").is_file()]
    names = {tr["name"] for tr in figs["timeseries"]["data"]}
    titles = {v["title"]["text"] for k, v in figs["timeseries"]["layout"].items() if k.startswith("yaxis")}
    for folder in laws:
        law = json.loads((folder / "summary.json").read_text())["controller"]
        title = {"smigc": "SMIGC", "ppg-di": "PPG/DI"}.get(law, law)
        assert title in names
        for col in read_history(folder / "history.csv"):
            if col not in STANDARD_COLUMNS:
                assert any(t.startswith(col) for t in titles), col
                assert f"{title} {col}" in names
        assert f"{title} chaser" in {tr["name"] for tr in figs["trajectory"]["data"]}
    for needle in ("LOS error", "range", "α", "β", "roll, bank", "load factor", "elevator", "throttle"):
        assert any(needle in t for t in titles), needle
    assert "<h2>Scenario</h2>" in text and "site.latitude_deg" in text
    assert "<h2>Metrics</h2>" in text and "LOS &lt; 1 deg after [s]" in text  # metrics.md's label


def test_minmax_decimation_keeps_the_extremes():
    rng = np.random.default_rng(3)
    y = np.cumsum(rng.normal(size=13_001))
    y[7777] = 1e3
    keep = minmax_decimate(len(y), y, buckets=500)
    assert len(keep) <= 1002
    assert keep[0] == 0 and keep[-1] == len(y) - 1 and np.all(np.diff(keep) > 0)
    assert 7777 in keep and np.argmin(y) in keep
    assert np.array_equal(minmax_decimate(50, y[:50], buckets=500), np.arange(50))


def test_paper_compare_report_is_small_and_acmi_plus_report_is_fast(paper_compare):
    """The 130 s compare: under 10 MB, and reading, ACMI and report in at most 3 s."""
    best = np.inf
    for _ in range(2):
        start = time.perf_counter()
        run = read_run_folder(paper_compare)
        write_acmi(run, paper_compare / "paper.acmi")
        path = write_report(run)
        best = min(best, time.perf_counter() - start)
    assert path.stat().st_size < 10e6, path.stat().st_size
    assert best <= 3.0, best
    header = (paper_compare / "paper.acmi").read_text()[:2000]
    assert "0,ReferenceLongitude=-86.5000000\n0,ReferenceLatitude=30.0000000\n" in header  # the default [site]


def test_campaign_report(small_campaign):
    assert cli.main(["report", str(small_campaign)]) == 0
    text, figs = figures(small_campaign / "report.html")
    assert {"rates", "departures", "hist-los_below_1deg_after_s", "hist-peak_alpha_deg"} <= set(figs)
    rates = {tr["name"]: tr["y"] for tr in figs["rates"]["data"]}
    summary = json.loads((small_campaign / "summary.json").read_text())
    laws = summary["controllers"]
    assert rates["LOS < 1 deg for good"] == [summary["by_controller"][law]["convergence_rate"] for law in laws]
    assert "Campaign summary" in text and "Dispersions" in text


def test_montecarlo_report_flag(tmp_path):
    out = tmp_path / "mc"
    args = ["montecarlo", "paper-dispersed", "--n", "2", "--workers", "0", "--out", str(out), "--report"]
    assert cli.main(args) == 0
    assert (out / "report.html").stat().st_size > 1e6


def one_error_line(capsys):
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    return err[0]


def test_missing_plotly_is_one_line_and_exit_2(short_run, monkeypatch, capsys, tmp_path):
    real = outputs_cli.importlib.util.find_spec
    monkeypatch.setattr(outputs_cli.importlib.util, "find_spec", lambda n, *a: None if n == "plotly" else real(n, *a))
    assert cli.main(["report", str(short_run)]) == 2
    assert "pip install smigc[viz]" in one_error_line(capsys)
    with pytest.raises(SystemExit) as exc:
        cli.main(["run", "paper", "--out", str(tmp_path / "never"), "--report"])
    assert exc.value.code == 2
    assert "pip install smigc[viz]" in one_error_line(capsys)
    assert not (tmp_path / "never").exists(), "stopped before flying"


def test_report_bad_input_exits_2(tmp_path, short_run, capsys):
    assert cli.main(["report", str(tmp_path)]) == 2
    assert "holds no run" in one_error_line(capsys)
    assert cli.main(["report", str(short_run), "--out", str(tmp_path / "r.pdf")]) == 2
    assert "unknown format" in one_error_line(capsys)
    (tmp_path / "summary.json").write_text("{not json")
    (tmp_path / "history.csv").write_text("a,b\n1,2\n")
    assert cli.main(["report", str(tmp_path)]) == 2
    one_error_line(capsys)


def test_compare_and_replay_take_the_output_flags(tmp_path, short_toml, small_campaign):
    out = tmp_path / "cmp"
    assert (
        cli.main(["compare", str(short_toml(tmp_path, duration_s=2.0)), "--out", str(out), "--acmi", "--report"]) == 0
    )
    assert (out / "short.acmi").is_file() and (out / "report.html").is_file()
    rep = tmp_path / "replay"
    args = ["replay", str(small_campaign), "--engagement", "1", "--out", str(rep), "--acmi", "--zip", "--report"]
    assert cli.main(args) == 0
    assert (rep / "paper-dispersed.zip.acmi").is_file() and (rep / "report.html").is_file()
