"""The outputs of an envelope: ``smigc envelope ... --report`` and ``smigc report ENVELOPE_DIR`` in
a real headless Chromium, ``--acmi --cell`` read back by an independent parser (pyacmi) and
converted back by an independent geodesy library (pymap3d), and the bad input.

The grids are small (2 x 2 and 3 x 1 cells, 10 s): the point is the outputs, not the laws.
The re-flown cell is checked against a flight of the envelope's own cell scenario
(:meth:`smigc.studies.envelope.Grid.scenario`), flown here with its history.
"""

from __future__ import annotations

import contextlib
import io
import json
import shutil

import numpy as np
import pandas as pd
import pytest

from smigc import cli
from smigc.studies.envelope import BEARING_PATH, ELEVATION_PATH, PARQUET_FILE, SUMMARY_FILE, build_grid
from test_outputs_browser import PLOT_STATE, browser, not_blank, open_report  # noqa: F401 (browser: a fixture)

LAWS = ["ppg-di", "smigc"]
GRID_ARGS = ["--controllers", ",".join(LAWS), "--bearing", "0,30", "--elevation", "0,15", "--duration-s", "10"]
CELL_ROW = 5
"""Row 5 of envelope.parquet: laws go first, so cell 1 (bearing 0, elevation 15) of SMIGC."""

HEATMAP_STATE = """() => [...document.querySelectorAll('.plot')].map(g => ({
    id: g.id,
    heatmaps: g._fullData.filter(t => t.type === 'heatmap').length,
    images: [...g.querySelectorAll('.heatmaplayer image')].filter(i =>
        (i.getAttribute('href') || i.getAttribute('xlink:href') || '').startsWith('data:image')
        && i.getBoundingClientRect().width > 50 && i.getBoundingClientRect().height > 50).length,
    letters: [...g.querySelectorAll('.scatterlayer .textpoint text')].map(t => t.textContent),
    markers: g.querySelectorAll('.scatterlayer .point').length,
    coloraxis: g._fullLayout.coloraxis ? [g._fullLayout.coloraxis.cmin, g._fullLayout.coloraxis.cmax] : null,
}))"""


@pytest.fixture(scope="module")
def envelope_dir(tmp_path_factory):
    """A 2 x 2 envelope of both laws, 10 s, with its report and the ACMI of row 5."""
    out = tmp_path_factory.mktemp("envelope") / "env"
    rc = cli.main(["envelope", *GRID_ARGS, "--out", str(out), "--report", "--acmi", "--cell", str(CELL_ROW)])
    assert rc == 0
    return out


@pytest.fixture(scope="module")
def line_envelope_dir(tmp_path_factory):
    """A one-axis envelope (3 bearings) of both laws, 10 s; its report written by `smigc report`."""
    out = tmp_path_factory.mktemp("envelope1") / "env"
    argv = ["envelope", "--controllers", ",".join(LAWS), "--bearing", "0,30,60", "--duration-s", "10"]
    assert cli.main([*argv, "--out", str(out)]) == 0
    assert not (out / "report.html").exists()
    assert cli.main(["report", str(out)]) == 0
    return out


# --------------------------------------------------------------------------------------
# The report in a browser


def test_envelope_report_renders_heat_maps_offline(browser, envelope_dir):  # noqa: F811
    frame = pd.read_parquet(envelope_dir / PARQUET_FILE)
    page, events, url = open_report(browser, envelope_dir / "report.html")
    try:
        assert events["errors"] == []
        assert events["requests"] == [url], "the page asked for nothing but itself"
        plots = page.evaluate(PLOT_STATE)
        assert [p["id"] for p in plots] == [
            "envelope-capture-time-s",
            "envelope-peak-alpha-deg",
            "envelope-peak-load-factor-g",
        ]
        for p in plots:
            assert p["traces"] > 0 and p["points"] > 0 and p["height"] > 300, p
        failing = int((frame["reason"] != "captured").sum())
        assert failing > 0, "the grid should have a failing cell to mark"
        for h in page.evaluate(HEATMAP_STATE):
            assert h["heatmaps"] == len(LAWS) and h["images"] == len(LAWS), h  # side by side, each drawn
            assert len(h["letters"]) == failing, h  # every failing cell marked by its letter
            assert set(h["letters"]) <= set("DAGSCXLN")
            lo, hi = h["coloraxis"]  # one colour scale shared by the laws
            assert lo < hi
        not_blank(page.screenshot(full_page=True))
        not_blank(page.locator("#envelope-capture-time-s").screenshot(), min_colours=10)
        text = page.inner_text("body")
        for law in ("PPG/DI", "SMIGC"):
            assert law in text
        summary = json.loads((envelope_dir / SUMMARY_FILE).read_text())
        assert "stop limit: alpha_max_deg" in text and "los_below_1deg_after_s" in text
        for law, s in summary["by_controller"].items():
            assert f"{100 * s['capture_fraction']:.1f} %" in text, law
    finally:
        page.close()


def test_envelope_hover_names_the_reason(browser, envelope_dir):  # noqa: F811
    page, events, _ = open_report(browser, envelope_dir / "report.html")
    try:
        page.locator("#envelope-capture-time-s").scroll_into_view_if_needed()
        box = page.locator("#envelope-capture-time-s .nsewdrag").first.bounding_box()
        assert box is not None
        page.mouse.move(box["x"] + 0.75 * box["width"], box["y"] + 0.75 * box["height"])  # a bearing-30 cell
        page.mouse.move(box["x"] + 0.76 * box["width"], box["y"] + 0.75 * box["height"])
        page.wait_for_function(
            "() => document.querySelectorAll('#envelope-capture-time-s .hoverlayer .hovertext').length > 0",
            timeout=10_000,
        )
        hover = page.evaluate("() => document.querySelector('#envelope-capture-time-s .hoverlayer').textContent")
        frame = pd.read_parquet(envelope_dir / PARQUET_FILE)
        reason = frame[(frame["controller"] == "ppg-di") & (frame["cell"] == 2)]["reason"].item()
        assert "cell 2" in hover and reason.replace("_", " ") in hover, hover  # PPG/DI at bearing 30, elevation 0
        assert events["errors"] == []
    finally:
        page.close()


def test_one_axis_envelope_report_draws_lines(browser, line_envelope_dir):  # noqa: F811
    page, events, url = open_report(browser, line_envelope_dir / "report.html")
    try:
        assert events["errors"] == [] and events["requests"] == [url]
        plots = page.evaluate(PLOT_STATE)
        assert len(plots) == 3
        for p in plots:
            assert p["traces"] >= len(LAWS) and p["points"] > 0, p
        state = {h["id"]: h for h in page.evaluate(HEATMAP_STATE)}
        for pid in ("envelope-peak-alpha-deg", "envelope-peak-load-factor-g"):
            assert next(p for p in plots if p["id"] == pid)["lines"] >= len(LAWS)  # one line a law
        for h in state.values():
            assert h["heatmaps"] == 0 and h["markers"] > 0, h
        not_blank(page.screenshot(full_page=True))
    finally:
        page.close()


# --------------------------------------------------------------------------------------
# The ACMI of one cell


def _load_acmi(path):
    pyacmi = pytest.importorskip("pyacmi", reason="pyacmi is a test dependency: pip install -e '.[test]'")
    acmi = pyacmi.Acmi()
    with contextlib.redirect_stdout(io.StringIO()):  # pyacmi prints every custom property it meets
        acmi.load_acmi(str(path))
    return acmi


def _series(obj, field):
    data = obj.data[field]
    return np.array(list(data.keys()), dtype=float), np.array([float(v) for v in data.values()])


def test_cell_acmi_matches_the_cell_flown_again(envelope_dir):
    pm = pytest.importorskip("pymap3d", reason="pymap3d is a test dependency: pip install -e '.[test]'")
    from smigc.outputs.acmi import sample_rows
    from smigc.sim import simulate

    path = envelope_dir / f"cell-{CELL_ROW}.acmi"
    assert path.is_file()
    frame = pd.read_parquet(envelope_dir / PARQUET_FILE)
    row = frame.iloc[CELL_ROW]
    assert row["controller"] == "smigc" and int(row["cell"]) == 1
    assert (row[BEARING_PATH], row[ELEVATION_PATH]) == (0.0, 15.0)
    # the envelope's own cell -> scenario function, on a grid built as the command built it
    grid = build_grid("paper", LAWS, [f"{BEARING_PATH}=0,30", f"{ELEVATION_PATH}=0,15"], duration_s=10.0)
    flown = simulate(grid.scenario(1, "smigc"))
    assert flown.status.label == row["status"]
    assert flown.metrics["peak_alpha_deg"] == row["peak_alpha_deg"]  # the same flight, bit for bit
    np.testing.assert_equal(flown.metrics["los_below_1deg_after_s"], row["los_below_1deg_after_s"])
    hist = flown.channels
    site = grid.base.site
    lat0, lon0, h0 = site.latitude_deg, site.longitude_deg, site.ground_elevation_m

    acmi = _load_acmi(path)
    assert (acmi.reference_latitude, acmi.reference_longitude) == (lat0, lon0)
    chasers = [o for o in acmi.objects.values() if o.name == "F-16C"]
    targets = [o for o in acmi.objects.values() if o.name == "Target"]
    assert len(chasers) == 1 and len(targets) == 1
    assert chasers[0].get_value("Pilot") == "SMIGC"
    rows = sample_rows(hist["time_s"], 20.0)
    assert len(rows) == 201  # 10 s at 20 Hz, both ends
    for obj, prefix in ((chasers[0], ""), (targets[0], "target_")):
        t, lat = _series(obj, "Latitude")
        _, lon = _series(obj, "Longitude")
        _, alt = _series(obj, "Altitude")
        np.testing.assert_allclose(t, hist["time_s"][rows], atol=1e-9)
        n, e, d = pm.geodetic2ned(lat, lon, alt, lat0, lon0, h0)
        err = np.sqrt(
            (n - hist[prefix + "north_m"][rows]) ** 2
            + (e - hist[prefix + "east_m"][rows]) ** 2
            + (-d - hist[prefix + "altitude_m"][rows]) ** 2
        )
        assert err.max() < 1.0, (prefix, err.max())
    _, los = _series(chasers[0], "LOSError")
    np.testing.assert_allclose(los, hist["los_error_deg"][rows], atol=6e-4)


def test_law_and_indices_name_the_same_cell_from_the_folder(envelope_dir, tmp_path, capsys):
    """`smigc acmi ENVELOPE_DIR --cell smigc:0,1` (value indices) is row 5 again, flown from the folder."""
    out = tmp_path / "again.acmi"
    assert cli.main(["acmi", str(envelope_dir), "--cell", "smigc:0,1", "--out", str(out)]) == 0
    assert "smigc: warning" not in capsys.readouterr().err  # the flight ended as the table says

    def body(p):
        return [line for line in p.read_text().splitlines() if not line.startswith("0,RecordingTime=")]

    assert body(out) == body(envelope_dir / f"cell-{CELL_ROW}.acmi")


# --------------------------------------------------------------------------------------
# Bad input: one line, exit 2


def _one_line_error(capsys, argv, *needles):
    capsys.readouterr()
    assert cli.main(argv) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("smigc: error: "), captured.err
    for needle in needles:
        assert needle in lines[0], lines[0]
    return lines[0]


@pytest.mark.parametrize(
    ("cell", "needle"),
    [
        ("8", "no such row"),  # 4 cells x 2 laws: rows 0..7
        ("-1", "no such row"),
        ("smigc:2,0", "outside geometry.los_bearing_deg"),
        ("smigc:0", "2 axes"),
        ("nolaw:0,0", "not on this envelope"),
        ("five", "expected K"),
    ],
)
def test_unknown_cell_stops_before_flying(tmp_path, capsys, cell, needle):
    out = tmp_path / "env"
    _one_line_error(capsys, ["envelope", *GRID_ARGS, "--out", str(out), "--acmi", "--cell", cell], needle)
    assert not out.exists(), "nothing is flown for a bad cell"


def test_acmi_and_cell_go_together(tmp_path, capsys):
    out = tmp_path / "env"
    _one_line_error(capsys, ["envelope", *GRID_ARGS, "--out", str(out), "--acmi"], "--cell")
    _one_line_error(capsys, ["envelope", *GRID_ARGS, "--out", str(out), "--cell", "1"], "--acmi")
    assert not out.exists()


def test_unknown_cell_of_a_folder(envelope_dir, capsys):
    _one_line_error(capsys, ["acmi", str(envelope_dir), "--cell", "99"], "no such row")
    _one_line_error(capsys, ["acmi", str(envelope_dir)], "--cell")
    _one_line_error(
        capsys, ["report", str(envelope_dir), "--acmi", "--cell", "smigc:9,9", "--out", "x.html"], "outside"
    )


@pytest.mark.parametrize("keep", [SUMMARY_FILE, PARQUET_FILE])
def test_envelope_folder_missing_a_file(envelope_dir, tmp_path, capsys, keep):
    folder = tmp_path / "broken"
    folder.mkdir()
    shutil.copy(envelope_dir / keep, folder / keep)
    missing = PARQUET_FILE if keep == SUMMARY_FILE else SUMMARY_FILE
    _one_line_error(capsys, ["report", str(folder)], missing, "missing")
    _one_line_error(capsys, ["acmi", str(folder), "--cell", "1"], missing)
    assert not (folder / "report.html").exists()


def test_envelope_table_without_its_columns(envelope_dir, tmp_path, capsys):
    folder = tmp_path / "damaged"
    folder.mkdir()
    shutil.copy(envelope_dir / SUMMARY_FILE, folder / SUMMARY_FILE)
    pd.read_parquet(envelope_dir / PARQUET_FILE).drop(columns=["reason"]).to_parquet(folder / PARQUET_FILE)
    _one_line_error(capsys, ["report", str(folder)], "no column reason")
