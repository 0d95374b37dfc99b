"""report.html as a newcomer reads it (issue 23, item 9): the metric table has metrics.md's labels
and rounding (read back from the compare's own metrics.md and the HTML, parsed), and the 3-D view
keeps its whole box in the frame."""

from __future__ import annotations

import math
import re
from html.parser import HTMLParser

import pytest

from smigc.engine.metrics import METRIC_NAMES
from smigc.outputs import report
from smigc.outputs.report import write_report
from smigc.outputs.rundir import read_run_folder

pytest_plugins = ("outputs_fixtures",)
pytest.importorskip("plotly", reason="plotly is a test dependency: pip install -e '.[test]'")


class _Tables(HTMLParser):
    """Every <table>'s class and rows of cell texts."""

    def __init__(self):
        super().__init__()
        self.tables: list[tuple[str, list[list[str]]]] = []
        self._cell: list[str] | None = None

    def handle_starttag(self, tag, attrs):
        if tag == "table":
            self.tables.append((dict(attrs).get("class", ""), []))
        elif tag == "tr" and self.tables:
            self.tables[-1][1].append([])
        elif tag in ("td", "th"):
            self._cell = []

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._cell is not None:
            self.tables[-1][1][-1].append("".join(self._cell).strip())
            self._cell = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell.append(data)


def _metrics_md_rows(text: str) -> list[list[str]]:
    rows = [[c.strip() for c in line.strip("|").split("|")] for line in text.splitlines() if line.startswith("| ")]
    return rows[1:]  # after the header


@pytest.fixture(scope="module")
def report_tables(short_compare, tmp_path_factory):
    path = write_report(read_run_folder(short_compare), tmp_path_factory.mktemp("report") / "report.html")
    parser = _Tables()
    parser.feed(path.read_text(encoding="utf-8"))
    (metrics,) = [rows for cls, rows in parser.tables if cls == "metrics"]
    return metrics, (short_compare / "metrics.md").read_text()


def test_report_metric_table_has_metrics_md_labels_and_values(report_tables):
    rows, md = report_tables
    by_label = {row[0]: row[1:] for row in rows[1:]}
    md_rows = _metrics_md_rows(md)
    assert len(md_rows) >= 14
    for label, *cells in md_rows:
        assert by_label[label] == cells, label  # same label, same rounded text, same law order
    raw = set(METRIC_NAMES) & set(by_label)
    assert not raw, f"raw metric keys shown as labels: {sorted(raw)}"


def test_report_metric_values_are_rounded(report_tables):
    rows, _ = report_tables
    for label, *cells in rows[1:]:
        if label in ("status", "message", "tuning parameters"):
            continue
        for cell in cells:
            assert re.fullmatch(r"-?\d+\.\d\d|never|n/a", cell), (label, cell)


def test_report_metric_table_labels_every_metric():
    from smigc.engine.metrics import METRIC_TABLE, MORE_METRICS

    keys = [key for _, key in (*METRIC_TABLE, *MORE_METRICS)]
    assert sorted(keys) == sorted(METRIC_NAMES) and len(set(keys)) == len(keys)


def test_report_3d_view_frames_its_whole_box(short_compare):
    scene = report.trajectory_figure(list(read_run_folder(short_compare).flights))["layout"]["scene"]
    aspect, eye = scene["aspectratio"], scene["camera"]["eye"]
    # plotly's default eye (1.25, 1.25, 1.25) frames a unit box; a box stretched by s needs the
    # camera s times farther along the same direction to be framed alike (closer, it is cropped)
    stretch = max(aspect.values())
    assert stretch > 1.0
    distance = math.dist((0.0, 0.0, 0.0), (eye["x"], eye["y"], eye["z"]))
    assert distance >= stretch * math.dist((0.0, 0.0, 0.0), (1.25, 1.25, 1.25)) - 1e-12
    assert eye["x"] == eye["y"] == eye["z"]  # the default direction, only farther
