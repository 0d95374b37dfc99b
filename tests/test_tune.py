"""``smigc tune``: a small seeded study's files and summary, the same seed twice, --resume,
Ctrl-C, best.toml flown, common random numbers, the cost rule, and bad input.

Expected values are computed here independently of the study machinery: costs by hand from
the rule in docs/tune.md, members by flying them through the batch directly.
"""

from __future__ import annotations

import json
import math
import tomllib
from importlib import resources
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from smigc import cli
from smigc.laws import law_class
from smigc.scenario import load_scenario
from smigc.studies import batch
from smigc.studies import tune as T
from smigc.studies.campaign_files import read_campaign_spec

PAPER_TOML = resources.files("smigc").joinpath("scenarios/paper.toml").read_text()
assert "duration_s = 130.0" in PAPER_TOML

CAMPAIGN = (
    PAPER_TOML.replace("duration_s = 130.0", "duration_s = 25.0")
    + """
[dispersions]
"geometry.range_m" = { uniform = [2500.0, 3500.0] }
"geometry.los_bearing_deg" = { uniform = [20.0, 60.0] }
"geometry.los_elevation_deg" = { uniform = [5.0, 20.0] }
"""
)
MEMBERS, VALID, TRIALS = 4, 4, 10


@pytest.fixture(scope="module")
def campaign(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("tune") / "small.toml"
    path.write_text(CAMPAIGN)
    return path


def tune_cli(campaign: Path, out: Path, *extra) -> int:
    args = ["tune", str(campaign), "--controller", "smigc", "--members", str(MEMBERS), "--seed", "3", "--out", str(out)]
    if "--trials" not in extra:
        args += ["--trials", str(TRIALS)]
    return cli.main([*args, *map(str, extra)])


@pytest.fixture(scope="module")
def study(campaign, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("study") / "s"
    assert tune_cli(campaign, out, "--validation-members", VALID) == 0
    return out


def test_a_study_writes_its_files_and_summary(study, campaign):
    for name in ("study.db", "trials.parquet", "best.toml", "summary.json", "tune_best_so_far.png"):
        assert (study / name).is_file(), name
    summary = json.loads((study / "summary.json").read_text())
    for key in ("best_params", "best_cost", "validation_cost", "default_cost", "default_validation_cost"):
        assert summary[key] is not None, key
    assert summary["trials"] == TRIALS
    assert summary["best_cost"] <= summary["default_cost"]
    assert 1 <= summary["trials_to_within_5pct"] <= TRIALS
    frame = pd.read_parquet(study / "trials.parquet")
    done = frame[frame["state"] == "COMPLETE"].sort_values("number")
    assert len(done) == TRIALS
    assert summary["best_cost"] == pytest.approx(done["cost"].min(), rel=0, abs=0)
    assert np.allclose(summary["best_so_far"], np.minimum.accumulate(done["cost"].to_numpy()), rtol=0, atol=0)
    # trial 0 is the defaults: the law as the campaign file sets it
    defaults = read_campaign_spec(campaign)[0].law("smigc").params
    first = done.iloc[0]
    assert first["number"] == 0
    assert first["param_omega_n_rps"] == pytest.approx(defaults.omega_n_rps, rel=1e-15)
    assert first["param_k_per_s"] == pytest.approx(defaults.k_per_s, rel=1e-15)
    # each trial's status counts add up to its members
    status_cols = [c for c in done.columns if c.startswith("status_")]
    assert (done[status_cols].sum(axis=1) == MEMBERS).all()


def _independent_cost(scenarios, law, duration_s) -> float:
    """The cost rule of docs/tune.md computed here from a batch flown directly."""
    result = batch.run(scenarios, controller=law)
    costs = []
    for i in range(len(scenarios)):
        settle = result.metrics["los_below_1deg_after_s"][i]
        if int(result.status[i]) == 0:
            c = settle if math.isfinite(settle) else duration_s
        else:
            c = 2.0 * duration_s
        c += 2.0 * max(result.metrics["peak_alpha_deg"][i] - 25.0, 0.0)
        c += 10.0 * max(result.metrics["peak_load_factor_g"][i] - 9.0, 0.0)
        costs.append(c)
    return float(np.mean(costs))


def test_every_trial_flies_the_same_members_and_validation_is_held_out(study, campaign):
    base, dispersions, _ = read_campaign_spec(campaign)
    summary = json.loads((study / "summary.json").read_text())
    train = T.draw_members(base, dispersions, 3, MEMBERS)
    valid = T.draw_members(base, dispersions, 3, VALID, validation=True)
    assert {s.geometry.range_m for s in train}.isdisjoint({s.geometry.range_m for s in valid})
    frame = pd.read_parquet(study / "trials.parquet").set_index("number")
    smigc_cls = law_class("smigc")
    table = base.law("smigc").params.model_dump()
    for number in (0, int(summary["best_trial"])):
        row = frame.loc[number]
        law = smigc_cls(table, omega_n_rps=row["param_omega_n_rps"], k_per_s=row["param_k_per_s"])
        assert row["cost"] == pytest.approx(_independent_cost(train, law, 25.0), rel=1e-12)
    best = smigc_cls(table, **summary["best_params"])
    assert summary["validation_cost"] == pytest.approx(_independent_cost(valid, best, 25.0), rel=1e-12)
    defaults = smigc_cls(table)
    assert summary["default_validation_cost"] == pytest.approx(_independent_cost(valid, defaults, 25.0), rel=1e-12)


def test_the_same_seed_gives_the_same_study(study, campaign, tmp_path):
    assert tune_cli(campaign, tmp_path / "again", "--validation-members", VALID) == 0
    a = pd.read_parquet(study / "trials.parquet")
    b = pd.read_parquet(tmp_path / "again" / "trials.parquet")
    pd.testing.assert_frame_equal(a, b)


def test_the_database_holds_the_study_read_from_memory(study, campaign, tmp_path):
    """The default study reads from memory and writes through to DIR/study.db
    (studies.mirror): the same study as one that reads the database at every ask (--storage),
    and the database, opened by Optuna alone, holds every trial as the study had it."""
    import optuna

    url = f"sqlite:///{tmp_path / 'direct.db'}"
    assert tune_cli(campaign, tmp_path / "direct", "--validation-members", VALID, "--storage", url) == 0
    mirrored = pd.read_parquet(study / "trials.parquet")
    direct = pd.read_parquet(tmp_path / "direct" / "trials.parquet")
    pd.testing.assert_frame_equal(mirrored, direct)
    stored = optuna.load_study(study_name="smigc-tune", storage=f"sqlite:///{study / 'study.db'}").trials
    assert [t.number for t in stored] == mirrored["number"].tolist()
    assert [t.state.name for t in stored] == mirrored["state"].tolist()
    for t, (_, row) in zip(stored, mirrored.iterrows(), strict=True):
        assert t.value == row["cost"] or (t.value is None and math.isnan(row["cost"]))
        for name, value in t.params.items():
            assert value == row[f"param_{name}"]
        assert set(t.user_attrs) >= {"parts"} or t.state.name != "COMPLETE"


def test_resume_continues_with_the_first_trials_unchanged(study, campaign, tmp_path):
    out = tmp_path / "resumed"
    assert tune_cli(campaign, out, "--trials", 6) == 0
    first = pd.read_parquet(out / "trials.parquet")
    assert tune_cli(campaign, out, "--trials", 13, "--resume") == 0
    more = pd.read_parquet(out / "trials.parquet")
    assert (more["state"] == "COMPLETE").sum() == 13
    pd.testing.assert_frame_equal(more.iloc[: len(first)][first.columns], first, check_dtype=False)
    # the first six trials are those of an uninterrupted study with the same seed
    full = pd.read_parquet(study / "trials.parquet")
    pd.testing.assert_frame_equal(first, full.iloc[:6][first.columns], check_dtype=False)


def test_an_interrupted_study_resumes(campaign, tmp_path, monkeypatch):
    out = tmp_path / "cut"
    flights = {"n": 0}
    real = T.fly

    def cut_after_one(members, laws):
        flights["n"] += 1
        if flights["n"] == 2:
            raise KeyboardInterrupt
        return real(members, laws)

    monkeypatch.setattr(T, "fly", cut_after_one)
    assert tune_cli(campaign, out, "--trials", 12) == 130
    monkeypatch.setattr(T, "fly", real)
    assert tune_cli(campaign, out, "--trials", 12, "--resume") == 0
    frame = pd.read_parquet(out / "trials.parquet")
    assert (frame["state"] == "COMPLETE").sum() == 12
    assert (frame["state"] == "FAIL").sum() >= 1  # the generation the interrupt cut


def test_best_toml_is_a_scenario_flown_by_the_best_law(study):
    summary = json.loads((study / "summary.json").read_text())
    scenario = load_scenario(study / "best.toml")
    law = scenario.law()
    assert law.name == "smigc"
    for name, value in summary["best_params"].items():
        assert getattr(law.params, name) == value
    assert cli.main(["run", str(study / "best.toml"), "--out", str(study / "best-run")]) == 0
    flown = json.loads((study / "best-run" / "summary.json").read_text())
    assert flown["controller"] == "smigc"
    assert flown["scenario"]["controller"]["smigc"] == law.params.model_dump(mode="json")


def test_a_batch_flies_one_law_per_member_as_each_alone():
    base = load_scenario("paper").model_copy()
    scenario = base.model_copy(update={"simulation": base.simulation.model_copy(update={"duration_s": 8.0})})
    smigc_cls = law_class("smigc")
    laws = [smigc_cls(k_per_s=k) for k in (5.0, 20.0, 60.0)]
    mixed = batch.run([scenario] * 3, controller=laws)
    for i, law in enumerate(laws):
        alone = batch.run([scenario], controller=law)
        for name, values in mixed.metrics.items():
            assert np.array_equal(values[i], alone.metrics[name][0], equal_nan=True), name
    assert not np.array_equal(mixed.metrics["peak_alpha_deg"][0], mixed.metrics["peak_alpha_deg"][2])


def test_the_cost_rule_by_hand():
    cost = T.CostConfig().resolved(law_class("smigc")(), 100.0)
    status = np.array([0, 0, 3, batch.NOT_FLOWN])
    metrics = {
        "los_below_1deg_after_s": np.array([12.5, np.nan, 4.0, np.nan]),
        "peak_alpha_deg": np.array([27.0, 10.0, 40.0, np.nan]),
        "peak_load_factor_g": np.array([9.5, 3.0, 3.0, np.nan]),
    }
    parts = T.member_costs(status, metrics, cost)
    # settled 12.5 s + 2 s/deg x 2 deg + 10 s/g x 0.5 g; never settled: the duration;
    # stopped: twice the duration (+ 2 x 15 deg of alpha); not flown: twice the duration
    assert np.allclose(parts["cost_s"], [12.5 + 4.0 + 5.0, 100.0, 200.0 + 30.0, 200.0], rtol=0, atol=1e-12)
    summary = T.trial_summary(status, metrics, cost)
    assert summary["cost"] == pytest.approx((21.5 + 100.0 + 230.0 + 200.0) / 4, rel=1e-15)
    assert (summary["settled"], summary["never_settled"], summary["stopped"]) == (1, 1, 2)


def test_the_laws_limits_set_the_penalty():
    ep = law_class("smigc-ep")(alpha_max_deg=20.0)
    resolved = T.CostConfig().resolved(ep, 50.0)
    assert resolved["alpha_limit_deg"] == 20.0 and resolved["load_factor_limit_g"] == 9.0
    given = T.CostConfig(alpha_limit_deg=30.0, stop_cost_s=500.0).resolved(ep, 50.0)
    assert given["alpha_limit_deg"] == 30.0 and given["stop_cost_s"] == 500.0 and given["never_settled_cost_s"] == 50.0


def test_the_declared_search_spaces_are_inside_each_laws_constraints():
    for name in ("smigc", "ppg-di", "smigc-sta", "smigc-ep"):
        cls = law_class(name)
        space = T.search_space(cls)
        assert len(space) == cls.tuning_parameters, name
    assert set(T.search_space(law_class("ppg-di"))) == {
        "navigation_constant",
        *(f"slow_gains_rps[{i}]" for i in range(3)),
        *(f"fast_gains_rps[{i}]" for i in range(3)),
    }
    law = T.law_with(law_class("ppg-di"), {}, {"fast_gains_rps[1]": 7.0})
    assert tuple(law.params.fast_gains_rps) == (10.0, 7.0, 10.0)


@pytest.mark.parametrize(
    ("extra", "needle"),
    [
        (["--trials", "0"], "--trials must be >= 1"),
        (["--members", "0"], "--members must be >= 1"),
        (["--param", "k_per_s=50:5"], "empty or reversed"),
        (["--param", "k_per_s=5:5"], "empty or reversed"),
        (["--param", "k_per_s=5"], "expected NAME=LO:HI"),
        (["--param", "k_per_sec=5:50"], "did you mean 'k_per_s'"),
        (["--param", "k_per_s=-5:50"], "outside the law's constraints"),
        (["--param", "k_per_s=0:50:log"], "log range needs LO > 0"),
        (["--storage", "sqlite:////no/such/folder/study.db"], "--storage"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(campaign, tmp_path, capsys, extra, needle):
    args = ["tune", str(campaign), "--controller", "smigc", "--trials", "3", "--members", "2", "--out", str(tmp_path)]
    for i in range(0, len(extra), 2):  # the extra option replaces the one given above
        if extra[i] in args:
            j = args.index(extra[i])
            del args[j : j + 2]
    assert cli.main([*args, *extra]) == 2
    err = capsys.readouterr().err.strip()
    assert needle in err and len(err.splitlines()) == 1, err


def test_an_unknown_sampler_is_refused_by_the_parser(campaign, tmp_path, capsys):
    args = ["tune", str(campaign), "--controller", "smigc", "--trials", "3", "--members", "2", "--sampler", "grid"]
    with pytest.raises(SystemExit) as exit_:
        cli.main([*args, "--out", str(tmp_path)])
    assert exit_.value.code == 2 and "--sampler" in capsys.readouterr().err


def test_a_folder_with_a_study_needs_resume(study, campaign, capsys):
    assert tune_cli(campaign, study) == 2
    assert "--resume" in capsys.readouterr().err


def test_resume_without_a_study_and_with_other_options_is_refused(study, campaign, tmp_path, capsys):
    assert tune_cli(campaign, tmp_path / "none", "--resume") == 2
    assert "no study" in capsys.readouterr().err
    args = ["tune", str(campaign), "--controller", "smigc", "--members", "5", "--seed", "3", "--trials", "12"]
    assert cli.main([*args, "--out", str(study), "--resume"]) == 2
    assert "members" in capsys.readouterr().err


def test_a_tune_table_is_checked(tmp_path, capsys):
    path = tmp_path / "typo.toml"
    path.write_text(CAMPAIGN + "\n[tune]\nstop_cost = 10.0\n")
    args = ["tune", str(path), "--controller", "smigc", "--trials", "2", "--members", "2", "--out", str(tmp_path / "o")]
    assert cli.main(args) == 2
    assert "did you mean `stop_cost_s`" in capsys.readouterr().err
    path.write_text(CAMPAIGN + "\n[tune]\nalpha_limit_deg = -3.0\n")
    assert cli.main(args) == 2
    assert "must be > 0; got -3" in capsys.readouterr().err
    path.write_text(CAMPAIGN + "\n[tune]\nconstraints = true\n")
    assert cli.main([*args, "--sampler", "random"]) == 2
    assert "needs --sampler tpe" in capsys.readouterr().err


def test_a_tune_table_changes_the_cost(tmp_path):
    path = tmp_path / "cost.toml"
    path.write_text(CAMPAIGN + '\n[tune]\nsettle_metric = "los_below_5deg_after_s"\nconstraints = true\n')
    out = tmp_path / "o"
    args = ["tune", str(path), "--controller", "smigc", "--trials", "3", "--members", "2", "--out", str(out)]
    assert cli.main(args) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["setup"]["cost"]["settle_metric"] == "los_below_5deg_after_s"
    base, dispersions, _ = read_campaign_spec(path)
    train = T.draw_members(base, dispersions, 0, 2)
    result = batch.run(train, controller=base.law("smigc"))
    settle = result.metrics["los_below_5deg_after_s"]
    by_hand = [
        (s if math.isfinite(s) else 25.0) if code == 0 else 50.0 for code, s in zip(result.status, settle, strict=True)
    ]
    by_hand += 2.0 * np.maximum(result.metrics["peak_alpha_deg"] - 25.0, 0.0)
    by_hand += 10.0 * np.maximum(result.metrics["peak_load_factor_g"] - 9.0, 0.0)
    assert summary["default_cost"] == pytest.approx(float(np.mean(by_hand)), rel=1e-12)
    assert summary["best_cost"] <= summary["default_cost"]
    assert tomllib.loads((out / "best.toml").read_text())["controller"]["kind"] == "smigc"


def test_a_sampler_seed_changes_the_draws_not_the_members(study, campaign, tmp_path):
    assert tune_cli(campaign, tmp_path / "other", "--trials", 4, "--sampler-seed", 9) == 0
    a = pd.read_parquet(study / "trials.parquet").set_index("number")
    b = pd.read_parquet(tmp_path / "other" / "trials.parquet").set_index("number")
    assert a.loc[0, "cost"] == b.loc[0, "cost"]  # the defaults on the same members
    assert a.loc[1, "param_k_per_s"] != b.loc[1, "param_k_per_s"]
    summary = json.loads((tmp_path / "other" / "summary.json").read_text())
    assert summary["setup"]["seed"] == 3 and summary["setup"]["sampler_seed"] == 9


def test_smigc_report_renders_a_study(study):
    pytest.importorskip("plotly")
    assert cli.main(["report", str(study)]) == 0
    page = (study / "report.html").read_text()
    summary = json.loads((study / "summary.json").read_text())
    assert "tuning SMIGC" in page and 'id="best_so_far"' in page and 'id="pair"' in page
    assert f"{summary['best_cost']:.6g}" in page and f"{summary['validation_cost']:.6g}" in page


def test_a_study_on_dask_workers_is_the_study_on_threads(campaign, tmp_path):
    """--workers flies each generation on a local Dask cluster: the same trials, bit for bit."""
    pytest.importorskip("dask.distributed")
    assert tune_cli(campaign, tmp_path / "threads", "--trials", 9) == 0
    assert tune_cli(campaign, tmp_path / "dask", "--trials", 9, "--workers", 2) == 0
    pd.testing.assert_frame_equal(
        pd.read_parquet(tmp_path / "threads" / "trials.parquet"), pd.read_parquet(tmp_path / "dask" / "trials.parquet")
    )


def test_a_best_on_the_edge_of_its_range_is_said():
    space = {
        "k_per_s": T.SearchParam("k_per_s", 1.0, 100.0, True),
        "omega_n_rps": T.SearchParam("omega_n_rps", 0.2, 5.0),
    }
    assert T.at_range_edge({"k_per_s": 99.0, "omega_n_rps": 2.0}, space) == ["k_per_s"]  # log: 0.2 % from 100
    assert T.at_range_edge({"k_per_s": 90.0, "omega_n_rps": 0.22}, space) == ["omega_n_rps"]  # linear: 0.4 %
    assert T.at_range_edge({"k_per_s": 10.0, "omega_n_rps": 2.6}, space) == []
