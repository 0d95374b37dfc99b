"""Outputs of real air (issue 9, parts 4 and 5): the disturbance figure of a run, and the
Monte Carlo summary per turbulence intensity.

The figure must appear exactly when the run met a disturbance; the per-intensity statistics
must be those of the engagements that flew in that intensity, counted here from
results.parquet independently of the summary's code.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest

import smigc
from smigc.outputs.plots import DISTURBANCE_FILE, FIGURE_FILES, has_disturbance, write_figures
from smigc.scenario import load_scenario, scenario_from_dict
from smigc.studies import montecarlo as mc
from smigc.studies.dispersions import parse_dispersions

PAPER = load_scenario("paper").model_dump()
PNG = b"\x89PNG\r\n\x1a\n"


def scenario(duration_s: float = 10.0, **sections) -> smigc.Scenario:
    data = {key: dict(value) if isinstance(value, dict) else value for key, value in PAPER.items()}
    data["simulation"] = {**data["simulation"], "duration_s": duration_s}
    data.update(sections)
    return scenario_from_dict(data)


@pytest.fixture(scope="module")
def still():
    return smigc.simulate(scenario())


@pytest.fixture(scope="module")
def rough():
    return smigc.simulate(
        scenario(
            wind={"speed_mps": 8.0, "from_deg": 270.0},
            turbulence={"model": "dryden", "intensity": "moderate", "seed": 3},
        ),
        "ppg-di",
    )


def test_a_turbulent_run_writes_the_disturbance_figure(rough, tmp_path):
    assert rough.completed and np.std(rough["gust_w_mps"]) > 0.1
    assert has_disturbance(rough)
    paths = write_figures([("", rough)], tmp_path)
    assert [p.name for p in paths] == [*FIGURE_FILES.values(), DISTURBANCE_FILE]
    assert (tmp_path / DISTURBANCE_FILE).read_bytes().startswith(PNG)


def test_still_air_writes_no_disturbance_figure(still, tmp_path):
    assert still.completed and not has_disturbance(still)
    paths = write_figures([("", still)], tmp_path)
    assert [p.name for p in paths] == list(FIGURE_FILES.values())
    assert not (tmp_path / DISTURBANCE_FILE).exists()


def test_a_steady_wind_alone_or_a_gust_alone_is_a_disturbance():
    windy = smigc.simulate(scenario(duration_s=2.0, wind={"speed_mps": 5.0}))
    gusty = smigc.simulate(scenario(duration_s=4.0, gust={"start_s": 1.0, "length_m": 100.0, "amplitude_mps": 3.0}))
    assert has_disturbance(windy) and has_disturbance(gusty)


def test_compare_draws_one_column_per_law_sharing_y_per_row(still, rough, tmp_path):
    from smigc.outputs.plots import figure_disturbance

    fig = figure_disturbance([("a) ", still), ("b) ", rough)])
    axes = np.array(fig.axes).reshape(3, 2)
    for row in axes:
        assert row[0].get_ylim() == row[1].get_ylim()  # shared per row
    assert "SMIGC" in axes[0, 0].get_title(loc="left") and "PPG/DI" in axes[0, 1].get_title(loc="left")
    # the gust-w line of the rough run is its channel; the rates are drawn in deg/s
    w = [line for line in axes[1, 1].get_lines() if line.get_label() == "w"][0]
    np.testing.assert_array_equal(w.get_ydata(), rough["gust_w_mps"])
    q = [line for line in axes[2, 1].get_lines() if line.get_label() == "q"][0]
    np.testing.assert_allclose(q.get_ydata(), np.degrees(rough["gust_q_rps"]))
    # one of two runs in rough air is enough to write the figure (the still one shows zeros)
    paths = write_figures([("a) ", still), ("b) ", rough)], tmp_path)
    assert paths[-1].name == DISTURBANCE_FILE


INTENSITY_SPEC = {"turbulence.intensity": {"choice": ["light", "moderate", "severe"]}}


@pytest.fixture(scope="module")
def campaign_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("mc_intensity")
    base = scenario(duration_s=10.0)
    campaign = mc.Campaign(
        base=base,
        dispersions=parse_dispersions(
            {**INTENSITY_SPEC, "turbulence.seed": {"choice": [1, 2, 3, 4]}, "chaser.heading_deg": {"uniform": [-5, 5]}}
        ),
        n=6,
        seed=4,
        controllers=("smigc", "ppg-di"),
        chunk_size=3,
    )
    summary = mc.execute(campaign, out, workers=0)
    return campaign, out, summary


def test_the_summary_gives_each_law_per_intensity(campaign_run):
    campaign, out, summary = campaign_run
    on_disk = json.loads((out / mc.SUMMARY_FILE).read_text())
    frame = pd.read_parquet(out / mc.RESULTS_FILE)
    by = on_disk["by_turbulence_intensity"]
    assert set(by) == {"smigc", "ppg-di"}
    for law in ("smigc", "ppg-di"):
        mine = frame[frame["controller"] == law]
        counts = mine["turbulence.intensity"].value_counts().to_dict()
        assert {k: v["engagements"] for k, v in by[law].items()} == counts
        assert list(by[law]) == [k for k in ("light", "moderate", "severe") if k in counts]  # ordered
        for intensity, stats in by[law].items():
            group = mine[mine["turbulence.intensity"] == intensity]
            completed = group["status"] == "completed"
            converged = completed & group["los_below_1deg_after_s"].notna()
            assert stats["convergence_rate"] == pytest.approx(converged.mean())
            departed = group.loc[~completed, "status"].value_counts().to_dict()
            assert stats["departures_by_reason"] == departed
            settled = group.loc[completed, "los_below_5deg_after_s"].dropna()
            if len(settled):
                assert stats["los_below_5deg_after_s"]["p50"] == pytest.approx(float(np.median(settled)))
            else:
                assert stats["los_below_5deg_after_s"]["p50"] is None
    assert sum(v["engagements"] for v in by["smigc"].values()) == 6
    # the in-memory summary is what was written
    assert summary["by_turbulence_intensity"]["ppg-di"].keys() == by["ppg-di"].keys()


def _frame(n: int, **columns) -> pd.DataFrame:
    data = {
        "controller": ["smigc"] * n,
        "status": ["completed"] * n,
        "los_below_5deg_after_s": [1.0] * n,
        "los_below_1deg_after_s": [2.0] * n,
        "range_within_10m_after_s": [math.nan] * n,
        "peak_alpha_deg": [5.0] * n,
        "peak_abs_beta_deg": [0.1] * n,
        "peak_load_factor_g": [2.0] * n,
    }
    data.update(columns)
    return pd.DataFrame(data)


def _campaign(base, spec=None) -> mc.Campaign:
    return mc.Campaign(base=base, dispersions=parse_dispersions(spec or {}), n=3, seed=0, controllers=("smigc",))


def test_still_air_campaigns_have_no_intensity_statistics():
    assert mc.summarize_by_intensity(_campaign(scenario()), _frame(3)) is None


def test_a_base_scenario_with_turbulence_is_its_own_intensity():
    moderate = scenario(turbulence={"intensity": "moderate"})
    by = mc.summarize_by_intensity(_campaign(moderate), _frame(3))
    assert list(by["smigc"]) == ["moderate"] and by["smigc"]["moderate"]["engagements"] == 3
    unspecified = scenario(turbulence={"model": "von-karman"})  # the engine reads it as light
    assert list(mc.summarize_by_intensity(_campaign(unspecified), _frame(3))["smigc"]) == ["light"]
    explicit = scenario(turbulence={"sigma_mps": 2.0, "length_m": 300.0})
    assert list(mc.summarize_by_intensity(_campaign(explicit), _frame(3))["smigc"]) == ["explicit"]


def test_a_dispersed_model_none_counts_as_still():
    spec = {"turbulence.model": {"choice": ["none", "dryden"]}, **INTENSITY_SPEC}
    frame = _frame(
        4,
        **{
            "turbulence.model": ["none", "dryden", "dryden", "none"],
            "turbulence.intensity": ["severe", "severe", "light", "light"],
        },
    )
    by = mc.summarize_by_intensity(_campaign(scenario(), spec), frame)["smigc"]
    assert {k: v["engagements"] for k, v in by.items()} == {"none": 2, "light": 1, "severe": 1}
    assert list(by) == ["none", "light", "severe"]
