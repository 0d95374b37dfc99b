"""The README's capture table is what ``examples/capture_grid.py`` flies now (issue 24's note:
0.7.0's README quoted SMIGC-EP's 117/117 from an earlier state of the law while the code flew
112). Each row's captured cells, front-hemisphere cells, median capture time and peak alpha /
load factor over the grid are flown again here and compared at the README's printed precision."""

from __future__ import annotations

import importlib.util
import math
import re
from pathlib import Path

import numpy as np
import pytest

from smigc.studies import batch

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
ROW = re.compile(
    r"^\| `(?P<law>[a-z-]+)` \| (?P<cap>\d+)/(?P<cells>\d+) \| (?P<front>\d+)/(?P<fcells>\d+) \| "
    r"(?P<median>[\d.]+) s \| (?P<alpha>[\d.]+) deg / (?P<load>[\d.]+) g \|",
    flags=re.MULTILINE,
)


def _capture_grid():
    spec = importlib.util.spec_from_file_location("capture_grid", ROOT / "examples" / "capture_grid.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def grid():
    module = _capture_grid()
    scenarios, keys = module.grid(3000.0, 4000.0, 154.0, 90.0, 0.0)  # the script's defaults
    return module, scenarios, keys


ROWS = {m["law"]: m for m in ROW.finditer(README)}


def test_the_readme_has_the_capture_table_of_three_laws():
    assert set(ROWS) == {"smigc-ep", "ppg-di", "smigc"}


@pytest.mark.parametrize("law", sorted(ROWS))
def test_readme_capture_row_is_what_the_grid_flies(grid, law):
    module, scenarios, keys = grid
    row = ROWS[law]
    res = batch.run(scenarios, controller=law)
    captured, t1 = module.captured_cells(res)
    front = np.array([math.cos(math.radians(b)) * math.cos(math.radians(e)) >= -1e-9 for b, e in keys])
    assert len(keys) == int(row["cells"]) and front.sum() == int(row["fcells"])
    assert captured.sum() == int(row["cap"]), f"README says {row['cap']}/{row['cells']} captured for {law}"
    assert captured[front].sum() == int(row["front"])
    assert f"{np.median(t1[captured]):.1f}" == row["median"]
    digits = len(row["alpha"].split(".")[1])
    assert f"{np.nanmax(res.metrics['peak_alpha_deg']):.{digits}f}" == row["alpha"]
    digits = len(row["load"].split(".")[1])
    assert f"{np.nanmax(res.metrics['peak_load_factor_g']):.{digits}f}" == row["load"]
