"""Code that runs is said to run: a law named by file or module is imported when the scenario is read.

A relative ``path/file.py`` in a scenario file is found beside that file (so that a scenario and
its law travel together); on the command line it stays relative to the working folder; ``smigc
replay`` says which file it is about to load before loading it.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from law_sources import level_law
from smigc import cli
from smigc.laws import LawError
from smigc.laws.registry import law_code, resolve_law_spec
from smigc.scenario import load_scenario


def _law(path: Path, tag: str, name: str = "level") -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(level_law(name, banner=f"LAW FILE {tag} RAN"))
    return path


def _scenario(path: Path, kind: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(f'name = "short"\n[controller]\nkind = "{kind}"\n[simulation]\nduration_s = 0.3\n')
    return path


def test_a_relative_law_file_is_found_beside_the_scenario_file(tmp_path, monkeypatch, capsys):
    law = _law(tmp_path / "project" / "laws" / "beside.py", "beside")
    toml = _scenario(tmp_path / "project" / "s.toml", "laws/beside.py:Level")
    monkeypatch.chdir(tmp_path)  # laws/beside.py is not there from here
    scenario = load_scenario("project/s.toml")
    assert scenario.controller.kind == f"{law}:Level"
    assert scenario.law().name == "level"
    assert "LAW FILE beside RAN" in capsys.readouterr().err  # reading the scenario ran the file
    assert load_scenario(str(toml)).controller.kind == f"{law}:Level"


def test_a_law_file_relative_to_the_working_folder_is_not_what_a_scenario_file_means(tmp_path, monkeypatch, capsys):
    _law(tmp_path / "laws" / "cwd_only.py", "cwd_only")
    toml = _scenario(tmp_path / "elsewhere" / "s.toml", "laws/cwd_only.py:Level")
    monkeypatch.chdir(tmp_path)
    with pytest.raises(LawError, match=r"no such file .*elsewhere/laws/cwd_only\.py"):
        load_scenario(str(toml))
    assert "LAW FILE cwd_only RAN" not in capsys.readouterr().err
    assert cli.main(["run", str(toml), "--out", "o"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("smigc: error: ") and len(err.strip().splitlines()) == 1 and "elsewhere/laws" in err


def test_controller_on_the_command_line_stays_relative_to_the_working_folder(tmp_path, monkeypatch, capsys):
    _law(tmp_path / "laws" / "cli_law.py", "cli_law")
    toml = _scenario(tmp_path / "elsewhere" / "s.toml", "smigc")
    monkeypatch.chdir(tmp_path)
    assert cli.main(["run", str(toml), "--controller", "laws/cli_law.py:Level", "--out", "o"]) == 0
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["controller"] == "level" and summary["scenario"]["controller"]["kind"] == "laws/cli_law.py:Level"
    capsys.readouterr()


def test_only_relative_file_paths_are_resolved(tmp_path):
    folder = tmp_path / "f"
    assert resolve_law_spec("x.py:Law", folder) == f"{folder / 'x.py'}:Law"
    assert resolve_law_spec("../laws/x.py:Law", folder) == f"{tmp_path / 'laws' / 'x.py'}:Law"
    for kept in ("smigc", "ppg_di", "my_pkg.laws:Law", "/abs/x.py:Law", "~/x.py:Law", "x.py"):
        assert resolve_law_spec(kept, folder) == kept
    assert law_code("smigc") is None and law_code("lead-pursuit") is None
    assert law_code("my_pkg.laws:Law") == "module 'my_pkg.laws'"
    assert law_code("/abs/x.py:Law") == "file /abs/x.py"


def test_replay_says_which_law_file_it_loads_before_loading_it(tmp_path, monkeypatch, capsys):
    from smigc.studies import montecarlo as mc

    law = _law(tmp_path / "laws" / "replayed.py", "replayed", name="../../replayed")
    base = load_scenario(str(_scenario(tmp_path / "s.toml", "laws/replayed.py:Level")))
    capsys.readouterr()
    campaign = tmp_path / "campaign"
    campaign.mkdir()
    spec = mc.Campaign(base, (), 1, 0, (base.controller.kind,), 1).to_json()
    (campaign / mc.CAMPAIGN_FILE).write_text(json.dumps(spec))
    # a fresh copy of the file, so that this process imports it (and runs its top level) again
    fresh = _law(tmp_path / "laws2" / "replayed.py", "fresh", name="../../replayed")
    text = (campaign / mc.CAMPAIGN_FILE).read_text().replace(str(law), str(fresh))
    (campaign / mc.CAMPAIGN_FILE).write_text(text)
    monkeypatch.chdir(tmp_path)
    assert cli.main(["replay", str(campaign), "--engagement", "0"]) == 0
    err = capsys.readouterr().err
    announced = f"smigc: {campaign / mc.CAMPAIGN_FILE} names the law in file {fresh}: loading it runs its code"
    assert announced in err and "LAW FILE fresh RAN" in err
    assert err.index(announced) < err.index("LAW FILE fresh RAN")
    assert err.count(announced) == 1  # named twice in campaign.json (base and controllers), said once
    assert (campaign / "replay-0-replayed" / "history.csv").is_file()  # the law's name made safe
