"""What the campaign does around the compiled flights (issue 12, item 2): the chunk frames an
in-process campaign hands to the aggregation equal the files it wrote, the figures drawn on
threads are the files drawn one after another, the figures' fixed margins hold their titles,
the flights announce themselves once, and only the command line as a process touches the
garbage collector."""

from __future__ import annotations

import gc

import numpy as np
import pandas as pd
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg

from smigc import cli
from smigc.outputs import mc_plots
from smigc.result import Status
from smigc.scenario import load_scenario, scenario_from_dict
from smigc.studies import batch
from smigc.studies import montecarlo as mc

SPEC = """
[simulation]
duration_s = 3.0

[dispersions]
"geometry.range_m" = { uniform = [2500.0, 3800.0] }
"chaser.speed_mps" = { choice = [154.0, 40.0] }
"target.maneuver.kind" = { choice = ["straight", "weave"] }
"""


@pytest.fixture(scope="module")
def spec(tmp_path_factory):
    path = tmp_path_factory.mktemp("spec") / "overheads.toml"
    path.write_text(SPEC)
    base, dispersions, _ = mc.read_campaign_spec(path)
    return base, dispersions


def test_held_chunk_frames_equal_the_files_and_are_released(spec, tmp_path):
    base, dispersions = spec
    campaign = mc.Campaign(base, dispersions, 9, 5, ("smigc",), 4)
    out = tmp_path / "mc"
    held = {}
    original = mc.aggregate

    def spy(campaign, out, **kwargs):
        held.update(mc._IN_PROCESS[str(out)].frames)
        return original(campaign, out, **kwargs)

    mc.execute(campaign, out, workers=0, threads=2, finish=spy)
    assert sorted(held) == [0, 1, 2]  # every chunk reached the aggregation from memory
    assert mc._IN_PROCESS == {}  # and nothing is kept afterwards
    for c, frame in held.items():
        pd.testing.assert_frame_equal(frame, pd.read_parquet(out / mc.CHUNK_DIR / f"chunk-{c:06d}.parquet"))
    fresh = pd.read_parquet(out / mc.RESULTS_FILE)
    assert set(fresh["status"]) >= {"completed", "untrimmable"}
    (out / mc.RESULTS_FILE).unlink()
    mc.execute(campaign, out, workers=0, resume=True)  # everything read back from the files
    pd.testing.assert_frame_equal(pd.read_parquet(out / mc.RESULTS_FILE), fresh)


def test_a_failed_campaign_keeps_no_frames(spec, tmp_path):
    base, dispersions = spec
    campaign = mc.Campaign(base, dispersions, 4, 5, ("smigc",), 2)

    def fail(campaign, out, **kwargs):
        raise RuntimeError("aggregation failed")

    with pytest.raises(RuntimeError, match="aggregation failed"):
        mc.execute(campaign, tmp_path / "mc", workers=0, threads=2, finish=fail)
    assert mc._IN_PROCESS == {}


def _frame(laws=("smigc",), n=300):
    rng = np.random.default_rng(1)
    parts = []
    for law in laws:
        status = rng.choice(["completed", "completed", "alpha_out_of_tables", "ground", "untrimmable"], n)
        settle = np.where(status == "completed", rng.uniform(2.0, 20.0, n), np.nan)
        parts.append(
            pd.DataFrame(
                {
                    "controller": law,
                    "status": status,
                    "los_below_5deg_after_s": settle * 0.5,
                    "los_below_1deg_after_s": settle,
                    "range_within_10m_after_s": settle + 70.0,
                    "initial_los_error_deg": rng.uniform(30.0, 60.0, n),
                    "initial_chaser_heading_deg": rng.uniform(-10.0, 10.0, n),
                    "initial_los_bearing_deg": rng.uniform(35.0, 50.0, n),
                    "initial_los_elevation_deg": rng.uniform(12.0, 22.0, n),
                }
            )
        )
    return pd.concat(parts, ignore_index=True)


def test_figures_on_threads_are_the_figures_drawn_one_after_another(tmp_path):
    frame = _frame(("ppg-di", "smigc"))
    paths = mc_plots.write_campaign_figures(frame, tmp_path)
    assert [p.name for p in paths] == list(mc_plots.CAMPAIGN_FIGURES.values())
    for key, maker in (
        ("settling", mc_plots.figure_settling),
        ("los_vs_settling", mc_plots.figure_los_vs_settling),
        ("departures", mc_plots.figure_departures),
    ):
        alone = tmp_path / f"alone-{key}.png"
        maker(frame).savefig(alone, dpi=100, pil_kwargs=mc_plots.PNG_OPTIONS)
        assert alone.read_bytes() == (tmp_path / mc_plots.CAMPAIGN_FIGURES[key]).read_bytes(), key


@pytest.mark.parametrize("laws", [("smigc",), ("ppg-di", "smigc")])
def test_fixed_margins_hold_every_title_and_label(laws):
    """The margins replace tight_layout: each axes with its title, tick labels and axis labels
    stays inside the figure and clear of the others, also with 3-line titles."""
    for maker in (mc_plots.figure_settling, mc_plots.figure_los_vs_settling, mc_plots.figure_departures):
        fig = maker(_frame(laws))
        renderer = FigureCanvasAgg(fig).get_renderer()
        boxes = [ax.get_tightbbox(renderer) for ax in fig.axes]
        for b in boxes:
            assert fig.bbox.x0 - 1 <= b.x0 and b.x1 <= fig.bbox.x1 + 1, maker.__name__
            assert fig.bbox.y0 - 1 <= b.y0 and b.y1 <= fig.bbox.y1 + 1, maker.__name__
        for i, a in enumerate(boxes):
            for b in boxes[i + 1 :]:
                overlap_x = min(a.x1, b.x1) - max(a.x0, b.x0)
                overlap_y = min(a.y1, b.y1) - max(a.y0, b.y0)
                assert overlap_x <= 1 or overlap_y <= 1, maker.__name__
        if maker is mc_plots.figure_settling and len(laws) == 2:
            assert max(ax.title.get_text().count("\n") + 1 for ax in fig.axes) == 3  # the case to hold


def test_on_flight_is_called_once_before_the_first_flight_and_never_without_one():
    data = load_scenario("paper").model_dump(mode="python")
    data["simulation"]["duration_s"] = 0.5
    short = scenario_from_dict(data)
    calls = []
    flights = batch.run([short, short], on_flight=lambda: calls.append(len(calls)))
    assert calls == [0]
    assert [int(s) for s in flights.status] == [int(Status.COMPLETED)] * 2
    calls.clear()
    assert len(batch.run([], on_flight=lambda: calls.append(1))) == 0
    assert calls == []


def test_the_command_called_from_python_leaves_the_collector_alone(tmp_path):
    before = gc.get_freeze_count()
    assert cli.main(["laws", "--json"]) == 0
    out = tmp_path / "mc"
    assert cli.main(["montecarlo", "paper-dispersed", "--n", "1", "--chunk-size", "1", "--out", str(out)]) == 0
    assert (out / mc.RESULTS_FILE).is_file()
    assert gc.get_freeze_count() == before
    assert gc.isenabled()
    assert cli._PROCESS is False
