"""``smigc montecarlo`` and ``smigc replay``: the files a campaign writes, summary.json
recomputed from results.parquet, replay = ``smigc run`` of the member, ``--compare``,
and bad input (exit 2, one line on stderr naming the problem)."""

from __future__ import annotations

import json
import math
import tomllib
from importlib import resources

import numpy as np
import pandas as pd
import pytest

from smigc import cli
from smigc.engine.metrics import METRIC_NAMES

PAPER_TOML = resources.files("smigc").joinpath("scenarios/paper.toml").read_text()
assert "duration_s = 130.0" in PAPER_TOML

DISPERSIONS = """
[dispersions]
"geometry.range_m" = { uniform = [300.0, 1000.0] }
"geometry.los_bearing_deg" = { uniform = [35.0, 50.0] }
"geometry.los_elevation_deg" = { uniform = [12.0, 22.0] }
"chaser.heading_deg" = { uniform = [-10.0, 10.0] }
"chaser.speed_mps" = { choice = [154.0, 40.0, 154.0, 154.0] }
"target.maneuver.kind" = { choice = ["straight", "turn", "weave"] }
"target.maneuver.turn_rate_dps" = { uniform = [-3.0, 3.0] }
"model.aero_scale" = { normal = [1.0, 0.03] }
"controller.smigc.omega_n_rps" = { uniform = [0.8, 2.0] }
"""
N, SEED = 24, 4
FIGURES = ("mc_settling_histograms.png", "mc_los_error_vs_settling.png", "mc_departed_geometries.png")
RUN_FILES = {
    "history.csv",
    "summary.json",
    "fig2_trajectory.png",
    "fig3_range_los.png",
    "fig4_alpha_roll_beta.png",
    "fig5_surface_commands.png",
}
PNG = b"\x89PNG\r\n\x1a\n"
PERCENTILES = (5, 25, 50, 75, 95)


DURATION_S = 40.0
"""Long enough that the range settles with the 5 s hold the settling rule asks for."""


def toml_text(duration_s=DURATION_S, dispersions=DISPERSIONS, extra="") -> str:
    return PAPER_TOML.replace("duration_s = 130.0", f"duration_s = {duration_s}") + extra + dispersions


def same(a, b) -> bool:
    if a is None or b is None:  # JSON null is NaN
        a = math.nan if a is None else a
        b = math.nan if b is None else b
    a, b = float(a), float(b)
    return (math.isnan(a) and math.isnan(b)) or a == b


def one_line_error(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert err.startswith("smigc: error:"), err
    assert "\n" not in err, err
    assert "Traceback" not in err
    return err


@pytest.fixture(scope="module")
def spec(tmp_path_factory):
    path = tmp_path_factory.mktemp("cli-spec") / "mc.toml"
    path.write_text(toml_text())
    return path


@pytest.fixture(scope="module")
def campaign(spec, tmp_path_factory):
    out = tmp_path_factory.mktemp("cli-camp") / "mc"
    rc = cli.main(
        [
            "montecarlo",
            str(spec),
            "--n",
            str(N),
            "--seed",
            str(SEED),
            "--workers",
            "0",
            "--chunk-size",
            "10",
            "--out",
            str(out),
        ]
    )
    assert rc == 0
    return out


@pytest.fixture(scope="module")
def frame(campaign):
    return pd.read_parquet(campaign / "results.parquet")


@pytest.fixture(scope="module")
def paths(spec):
    return sorted(tomllib.loads(spec.read_text())["dispersions"])


# --- what a campaign writes ------------------------------------------------------------------


def test_results_parquet_has_one_row_per_engagement(frame, paths):
    assert len(frame) == N
    assert frame["engagement"].tolist() == list(range(N))
    for col in ("seed", "status", *paths, *METRIC_NAMES):
        assert col in frame.columns, col
    assert frame["seed"].nunique() == N
    assert (frame["controller"] == "smigc").all()
    assert set(frame["status"]) <= {
        "completed",
        "untrimmable",
        "invalid_sample",
        "alpha_out_of_tables",
        "beta_out_of_tables",
        "speed_too_low",
        "ground",
        "singular_control",
        "non_finite",
        "pitch_singular",
        "collision",
    }
    assert frame["status"].eq("completed").any() and frame["status"].eq("untrimmable").any()


def test_sampled_columns_follow_the_spec(frame):
    for path, lo, hi in (
        ("geometry.range_m", 300, 1000),
        ("geometry.los_bearing_deg", 35, 50),
        ("geometry.los_elevation_deg", 12, 22),
        ("chaser.heading_deg", -10, 10),
        ("target.maneuver.turn_rate_dps", -3, 3),
        ("controller.smigc.omega_n_rps", 0.8, 2.0),
    ):
        col = frame[path]
        assert col.between(lo, hi).all(), path
        assert col.nunique() == N, path
    assert set(frame["target.maneuver.kind"]) <= {"straight", "turn", "weave"}
    assert set(frame["chaser.speed_mps"]) <= {154.0, 40.0}
    # the untrimmable rows are exactly the 40 m/s chasers, and they were not flown
    slow = frame["chaser.speed_mps"] == 40.0
    assert (frame.loc[slow, "status"] == "untrimmable").all()
    assert (frame.loc[~slow, "status"] != "untrimmable").all()
    assert frame.loc[slow, "message"].str.contains("trim").all()
    assert frame.loc[slow, ["peak_alpha_deg", "min_range_m", "los_below_1deg_after_s"]].isna().all().all()
    # initial geometry columns are the dispersed geometry
    np.testing.assert_allclose(frame["initial_range_m"], frame["geometry.range_m"], rtol=1e-12)
    np.testing.assert_allclose(frame["initial_los_bearing_deg"], frame["geometry.los_bearing_deg"], rtol=1e-12)
    np.testing.assert_allclose(frame["initial_los_elevation_deg"], frame["geometry.los_elevation_deg"], rtol=1e-12)


def test_departed_and_completed_rows_are_consistent(frame):
    completed = frame["status"] == "completed"
    assert frame.loc[completed, "stop_time_s"].isna().all()
    assert (frame.loc[completed, "flown_s"] == DURATION_S).all()
    departed = ~completed & ~frame["status"].isin(["untrimmable", "invalid_sample"])
    assert departed.any(), "expected departures with omega_n up to 2 rad/s"
    assert (frame.loc[departed, "stop_time_s"] < DURATION_S).all()
    assert (frame.loc[departed, "los_below_1deg_after_s"].isna()).all()


def test_summary_json_matches_the_parquet(campaign, frame, paths):
    summary = json.loads((campaign / "summary.json").read_text())
    assert summary["engagements"] == N and summary["seed"] == SEED
    assert summary["controllers"] == ["smigc"]
    assert set(summary["dispersions"]) == set(paths)
    stats = summary["by_controller"]["smigc"]
    completed = frame["status"] == "completed"
    settled1 = completed & frame["los_below_1deg_after_s"].notna()
    settled5 = completed & frame["los_below_5deg_after_s"].notna()
    assert stats["engagements"] == N
    assert stats["completed"] == int(completed.sum())
    assert stats["convergence_rate"] == pytest.approx(settled1.sum() / N, abs=1e-15)
    assert stats["convergence_rate_5deg"] == pytest.approx(settled5.sum() / N, abs=1e-15)
    for name in (
        "los_below_5deg_after_s",
        "los_below_1deg_after_s",
        "range_within_10m_after_s",
        "peak_alpha_deg",
        "peak_load_factor_g",
    ):
        values = np.sort(frame.loc[completed, name].dropna().to_numpy())
        assert len(values) >= 2, name  # the campaign is chosen so that each has values
        for p in PERCENTILES:
            # linear interpolation between order statistics, computed by hand
            pos = p / 100 * (len(values) - 1)
            lo = int(math.floor(pos))
            hi = min(lo + 1, len(values) - 1)
            want = values[lo] + (pos - lo) * (values[hi] - values[lo])
            assert stats[name][f"p{p}"] == pytest.approx(want, rel=1e-12, abs=1e-12), (name, p)
    not_flown = frame["status"].isin(["invalid_sample", "untrimmable"])
    want_departures = frame.loc[~completed & ~not_flown, "status"].value_counts().to_dict()
    want_not_flown = frame.loc[not_flown, "status"].value_counts().to_dict()
    assert stats["departures_by_reason"] == {k: int(v) for k, v in want_departures.items()}
    assert stats["not_flown_by_reason"] == {k: int(v) for k, v in want_not_flown.items()}
    assert sum(stats["departures_by_reason"].values()) + sum(stats["not_flown_by_reason"].values()) == (
        N - stats["completed"]
    )
    assert "untrimmable" in stats["not_flown_by_reason"]


def test_figures_and_campaign_file_are_written(campaign):
    for name in FIGURES:
        data = (campaign / name).read_bytes()
        assert data.startswith(PNG) and len(data) > 5000, name
    meta = json.loads((campaign / "campaign.json").read_text())
    assert meta["n"] == N and meta["seed"] == SEED and meta["controllers"] == ["smigc"]


def test_stdout_reports_the_campaign(spec, tmp_path, capsys):
    out = tmp_path / "small"
    assert cli.main(["montecarlo", str(spec), "--n", "3", "--workers", "0", "--out", str(out)]) == 0
    stdout = capsys.readouterr().out
    assert "SMIGC: 3 engagements" in stdout and "convergence rate" in stdout and str(out) in stdout


def test_invalid_samples_are_recorded_not_fatal(tmp_path):
    spec = tmp_path / "invalid.toml"
    spec.write_text(
        toml_text(duration_s=2.0, dispersions='[dispersions]\n"sensors.position_m" = { normal = [0.0, 1.0] }\n')
    )
    out = tmp_path / "inv"
    assert cli.main(["montecarlo", str(spec), "--n", "12", "--workers", "0", "--out", str(out)]) == 0
    df = pd.read_parquet(out / "results.parquet")
    negative = df["sensors.position_m"] < 0
    assert negative.any() and (~negative).any()
    assert (df.loc[negative, "status"] == "invalid_sample").all()
    assert df.loc[negative, "message"].str.contains("sensors.position_m").all()
    assert (df.loc[~negative, "status"] == "completed").all()
    summary = json.loads((out / "summary.json").read_text())
    assert summary["by_controller"]["smigc"]["not_flown_by_reason"] == {"invalid_sample": int(negative.sum())}
    assert summary["by_controller"]["smigc"]["departures_by_reason"] == {}
    # 2 s is too short to settle the range: no values, so no percentiles (null, not NaN or 0)
    assert df["range_within_10m_after_s"].isna().all()
    assert summary["by_controller"]["smigc"]["range_within_10m_after_s"] == {f"p{p}": None for p in PERCENTILES}
    assert summary["by_controller"]["smigc"]["convergence_rate"] == 0.0


def test_dispersed_controller_kind_is_flown_or_rejected(tmp_path, capsys):
    spec = tmp_path / "kind.toml"
    spec.write_text(
        toml_text(duration_s=5.0, dispersions='[dispersions]\n"controller.kind" = { choice = ["smigc", "ppg-di"] }\n')
    )
    out = tmp_path / "kind"
    rc = cli.main(["montecarlo", str(spec), "--n", "8", "--workers", "0", "--out", str(out)])
    if rc == 2:  # rejecting the spec is fine, if the message names the key
        assert "controller.kind" in one_line_error(capsys)
        return
    df = pd.read_parquet(out / "results.parquet")
    assert set(df["controller.kind"]) == {"smigc", "ppg-di"}
    assert (df["controller"] == df["controller.kind"]).all()


# --- replay ----------------------------------------------------------------------------------


def _toml(data: dict, prefix: str = "") -> str:
    """A small TOML writer for a scenario dict (no nulls, nested tables, lists)."""

    def value(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, (int, float)):
            return repr(v)
        if isinstance(v, str):
            return json.dumps(v)
        if isinstance(v, (list, tuple)):
            return "[" + ", ".join(value(x) for x in v) + "]"
        raise TypeError(v)

    lines, tables = [], []
    for k, v in data.items():
        if v is None:
            continue
        if isinstance(v, dict):
            tables.append((k, v))
        else:
            lines.append(f"{k} = {value(v)}")
    text = ("\n".join(lines) + "\n") if lines else ""
    for k, v in tables:
        name = f"{prefix}{k}"
        text += f"\n[{name}]\n" + _toml(v, prefix=f"{name}.")
    return text


def _row(frame, k, law="smigc"):
    rows = frame[(frame["engagement"] == k) & (frame["controller"] == law)]
    assert len(rows) == 1
    return rows.iloc[0]


@pytest.mark.parametrize("pick", ["completed", "departed"])
def test_replay_flies_the_member_as_smigc_run_would(campaign, frame, tmp_path, pick, paths):
    completed = frame["status"] == "completed"
    untrimmable = frame["status"] == "untrimmable"
    candidates = frame[completed] if pick == "completed" else frame[~completed & ~untrimmable]
    k = int(candidates["engagement"].iloc[-1])
    row = _row(frame, k)
    out = tmp_path / "replay"
    assert cli.main(["replay", str(campaign), "--engagement", str(k), "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == row["status"]
    bad = {m: (summary["metrics"][m], row[m]) for m in METRIC_NAMES if not same(summary["metrics"][m], row[m])}
    assert not bad, bad
    assert summary["seed"] == int(row["seed"])
    assert summary["engagement"] == k
    for path in paths:  # the scenario flown carries the sampled values
        node = summary["scenario"]
        for part in path.split("."):
            node = node[part]
        assert node == row[path], path
    assert summary["scenario"]["sensors"]["seed"] == int(row["seed"])
    # `smigc run` of that scenario writes the same files, the same history and metrics
    scenario_file = tmp_path / "member.toml"
    scenario_file.write_text(_toml(summary["scenario"]))
    run_out = tmp_path / "run"
    assert cli.main(["run", str(scenario_file), "--out", str(run_out)]) == 0
    assert {p.name for p in out.iterdir()} == {p.name for p in run_out.iterdir()} == RUN_FILES
    assert (out / "history.csv").read_bytes() == (run_out / "history.csv").read_bytes()
    ran = json.loads((run_out / "summary.json").read_text())
    assert ran["metrics"] == summary["metrics"]
    assert ran["status"] == summary["status"] and ran["message"] == summary["message"]
    assert ran["scenario"] == summary["scenario"]


def test_replay_default_folder(campaign, frame):
    k = int(frame.loc[frame["status"] == "completed", "engagement"].iloc[0])
    assert cli.main(["replay", str(campaign), "--engagement", str(k)]) == 0
    out = campaign / f"replay-{k}-smigc"
    assert RUN_FILES <= {p.name for p in out.iterdir()}


def test_replay_of_an_untrimmable_member_fails_cleanly(campaign, frame, tmp_path, capsys):
    k = int(frame.loc[frame["status"] == "untrimmable", "engagement"].iloc[0])
    capsys.readouterr()
    assert cli.main(["replay", str(campaign), "--engagement", str(k), "--out", str(tmp_path / "r")]) == 2
    assert "trim" in one_line_error(capsys)


# --- --compare -------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def compared(spec, tmp_path_factory):
    out = tmp_path_factory.mktemp("cmp") / "cmp"
    rc = cli.main(
        [
            "montecarlo",
            str(spec),
            "--n",
            "8",
            "--seed",
            str(SEED),
            "--compare",
            "--workers",
            "0",
            "--chunk-size",
            "3",
            "--out",
            str(out),
        ]
    )
    assert rc == 0
    return out


def test_compare_flies_the_same_samples_with_both_laws(compared, frame, paths):
    df = pd.read_parquet(compared / "results.parquet")
    assert len(df) == 16
    assert sorted(set(df["controller"])) == ["ppg-di", "smigc"]
    sampled = ["engagement", "seed", *paths, "initial_range_m", "initial_los_bearing_deg", "initial_los_elevation_deg"]
    a = df[df["controller"] == "ppg-di"].sort_values("engagement")[sampled].reset_index(drop=True)
    b = df[df["controller"] == "smigc"].sort_values("engagement")[sampled].reset_index(drop=True)
    assert a["engagement"].tolist() == list(range(8))
    pd.testing.assert_frame_equal(a, b)
    # the SMIGC half is the SMIGC campaign of the same seed (first 8 engagements)
    smigc_rows = df[df["controller"] == "smigc"].sort_values("engagement").reset_index(drop=True)
    pd.testing.assert_frame_equal(smigc_rows, frame.head(8).reset_index(drop=True))
    # and the laws really differ where both flew
    flown = df[df["status"] != "untrimmable"]
    pp = flown[flown["controller"] == "ppg-di"].set_index("engagement")["peak_alpha_deg"]
    sm = flown[flown["controller"] == "smigc"].set_index("engagement")["peak_alpha_deg"]
    assert (pp != sm.loc[pp.index]).all()
    summary = json.loads((compared / "summary.json").read_text())
    assert set(summary["by_controller"]) == {"ppg-di", "smigc"}
    for law in ("ppg-di", "smigc"):
        sub = df[df["controller"] == law]
        stats = summary["by_controller"][law]
        assert stats["engagements"] == 8
        assert stats["completed"] == int((sub["status"] == "completed").sum())


def test_replay_of_the_ppgdi_half(compared, tmp_path):
    df = pd.read_parquet(compared / "results.parquet")
    flown = df[(df["controller"] == "ppg-di") & (df["status"] != "untrimmable")]
    k = int(flown["engagement"].iloc[0])
    row = _row(df, k, "ppg-di")
    out = tmp_path / "rp"
    assert cli.main(["replay", str(compared), "--engagement", str(k), "--controller", "ppg-di", "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["controller"] == "ppg-di" and summary["status"] == row["status"]
    assert all(same(summary["metrics"][m], row[m]) for m in METRIC_NAMES)


# --- bad input -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "args, fragment",
    [
        (["--n", "0"], "--n"),
        (["--n", "-3"], "--n"),
        (["--chunk-size", "0"], "--chunk-size"),
        (["--workers", "-1"], "--workers"),
    ],
)
def test_bad_montecarlo_values_exit_2(spec, tmp_path, capsys, args, fragment):
    out = tmp_path / "bad"
    assert cli.main(["montecarlo", str(spec), *args, "--out", str(out)]) == 2
    assert fragment in one_line_error(capsys)
    assert not out.exists()


@pytest.mark.parametrize(
    "args, fragment",
    [
        (["--workers", "1", "--scheduler", "tcp://127.0.0.1:1"], "--scheduler"),
        (["--n", "ten"], "--n"),
    ],
)
def test_bad_montecarlo_options_exit_2(spec, tmp_path, capsys, args, fragment):
    out = tmp_path / "bad"
    with pytest.raises(SystemExit) as info:  # argparse's exit
        cli.main(["montecarlo", str(spec), *args, "--out", str(out)])
    assert info.value.code == 2
    assert fragment in one_line_error(capsys)
    assert not out.exists()


def test_unknown_law_exits_2_naming_it_and_the_known_laws(spec, tmp_path, capsys):
    out = tmp_path / "bad"
    assert cli.main(["montecarlo", str(spec), "--controller", "pid", "--out", str(out)]) == 2
    line = one_line_error(capsys)
    assert "unknown law 'pid'" in line and "smigc, ppg-di" in line
    assert not out.exists()


BAD_FILES = [
    ('"chaser.speed_mps" = { gaussian = [154.0, 5.0] }', "dispersions.chaser.speed_mps", "gaussian"),
    ('"chaser.speed_mps" = { uniform = [200.0, 100.0] }', "dispersions.chaser.speed_mps", "greater"),
    ('"target.speed_mps" = { normal = [154.0, -5.0] }', "dispersions.target.speed_mps", "sigma"),
    ('"chaser.wingspan_m" = { uniform = [1.0, 2.0] }', "dispersions.chaser.wingspan_m", "unknown parameter"),
    ('"target.maneuver.kind" = { choice = ["straight", "loop"] }', "dispersions.target.maneuver.kind", "loop"),
    ('"chaser.speed_mps" = 154.0', "dispersions.chaser.speed_mps", "distribution"),
]


@pytest.mark.parametrize("line, key, fragment", BAD_FILES, ids=[k for _, k, _ in BAD_FILES])
def test_bad_dispersion_file_exits_2_naming_the_key(tmp_path, capsys, line, key, fragment):
    spec = tmp_path / "bad.toml"
    spec.write_text(toml_text(dispersions=f"[dispersions]\n{line}\n"))
    out = tmp_path / "out"
    assert cli.main(["montecarlo", str(spec), "--n", "2", "--workers", "0", "--out", str(out)]) == 2
    err = one_line_error(capsys)
    assert key in err and fragment in err and str(spec) in err
    assert not out.exists()


def test_non_table_dispersions_exit_2(tmp_path, capsys):
    spec = tmp_path / "bad.toml"
    spec.write_text("dispersions = [1, 2]\n" + toml_text(dispersions=""))
    assert cli.main(["montecarlo", str(spec), "--n", "2", "--workers", "0", "--out", str(tmp_path / "o")]) == 2
    assert "dispersions" in one_line_error(capsys)


def test_missing_scenario_file_exits_2(tmp_path, capsys):
    assert cli.main(["montecarlo", str(tmp_path / "nope.toml"), "--n", "2", "--workers", "0"]) == 2
    assert "nope.toml" in one_line_error(capsys)


def test_replay_of_a_folder_that_is_not_a_campaign(tmp_path, capsys):
    (tmp_path / "folder").mkdir()
    assert cli.main(["replay", str(tmp_path / "folder"), "--engagement", "0"]) == 2
    assert "not a campaign" in one_line_error(capsys)
    assert cli.main(["replay", str(tmp_path / "missing"), "--engagement", "0"]) == 2
    assert "campaign" in one_line_error(capsys)


@pytest.mark.parametrize("k", [N, N + 100, -1])
def test_replay_engagement_out_of_range(campaign, tmp_path, capsys, k):
    capsys.readouterr()
    assert cli.main(["replay", str(campaign), "--engagement", str(k), "--out", str(tmp_path / "r")]) == 2
    err = one_line_error(capsys)
    assert "--engagement" in err and str(N - 1) in err
    assert not (tmp_path / "r").exists()


def test_replay_with_a_law_the_campaign_did_not_fly(campaign, tmp_path, capsys):
    capsys.readouterr()
    assert (
        cli.main(["replay", str(campaign), "--engagement", "0", "--controller", "ppg-di", "--out", str(tmp_path / "r")])
        == 2
    )
    err = one_line_error(capsys)
    assert "ppg-di" in err and "smigc" in err


def test_replay_without_engagement_is_an_argparse_error(campaign, capsys):
    with pytest.raises(SystemExit) as info:
        cli.main(["replay", str(campaign)])
    assert info.value.code == 2
    assert "--engagement" in one_line_error(capsys)


# --- presets ---------------------------------------------------------------------------------


def test_paper_preset_without_dispersions_repeats_the_paper_engagement(tmp_path, capsys):
    from smigc import load_scenario, simulate

    out = tmp_path / "paper"
    assert cli.main(["montecarlo", "paper", "--n", "2", "--workers", "0", "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert "warning" in err and "dispersions" in err
    df = pd.read_parquet(out / "results.parquet")
    single = simulate(load_scenario("paper"))
    for _, row in df.iterrows():
        assert row["status"] == "completed"
        assert all(same(row[m], single.metrics[m]) for m in METRIC_NAMES)
    assert df["seed"].nunique() == 2


def test_paper_dispersed_preset(tmp_path):
    from smigc.studies import montecarlo as mc

    base, dispersions = mc.load_campaign_spec("paper-dispersed")
    toml = tomllib.loads(resources.files("smigc").joinpath("scenarios/paper-dispersed.toml").read_text())
    assert [d.path for d in dispersions] == sorted(toml["dispersions"])
    assert base.simulation.duration_s == 130.0
    out = tmp_path / "pd"
    assert cli.main(["montecarlo", "paper-dispersed", "--n", "3", "--workers", "0", "--out", str(out)]) == 0
    df = pd.read_parquet(out / "results.parquet")
    assert len(df) == 3 and set(toml["dispersions"]) <= set(df.columns)
    assert df["geometry.range_m"].between(2500.0, 3800.0).all()


def test_negative_seed_exits_2_before_writing(tmp_path, capsys):
    out = tmp_path / "neg"
    assert cli.main(["montecarlo", "paper", "--n", "2", "--seed", "-1", "--workers", "0", "--out", str(out)]) == 2
    assert "--seed" in capsys.readouterr().err
    assert not out.exists()
