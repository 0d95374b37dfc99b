"""The README and docs/laws.md document what a user can set and meets (issues 11 and 23): every
``[sensors]`` key, the ``--tables`` option, the settling rule that summary.json states, the
observation's size, the output commands' options, every built-in law, and what a partial TOML
inherits."""

from __future__ import annotations

import math
import re
import tomllib
from pathlib import Path

import numpy as np

from smigc.engine.metrics import SETTLING_WINDOW_FRACTION, SETTLING_WINDOW_MIN_S
from smigc.scenario import SensorConfig, scenario_from_dict

README = (Path(__file__).resolve().parents[1] / "README.md").read_text()


def _toml_blocks() -> list[str]:
    return re.findall(r"```toml\n(.*?)```", README, flags=re.DOTALL)


def test_readme_documents_every_sensors_key():
    blocks = [b for b in _toml_blocks() if b.lstrip().startswith("[sensors]")]
    assert len(blocks) == 1
    table = tomllib.loads(blocks[0])["sensors"]
    assert set(table) == set(SensorConfig.model_fields)
    scenario_from_dict({"sensors": table})  # and the example is valid


def test_readme_documents_tables_and_settling():
    assert "--tables aerobench" in README and "`aerobench`" in README
    flat = " ".join(README.split())
    assert f"max({SETTLING_WINDOW_MIN_S:g} s, {SETTLING_WINDOW_FRACTION:.0%} of the run)".replace("%", " %") in flat
    assert "settling_rule" in flat


FLAT = " ".join(README.split())
LAWS_MD = " ".join((Path(__file__).resolve().parents[1] / "docs" / "laws.md").read_text().split())


def test_readme_counts_the_observation_fields_from_the_code():
    from smigc.laws.observation import OBS, OBS_SIZE, describe

    assert OBS_SIZE == len(describe()) == max(OBS) + 1
    assert f"prints all {OBS_SIZE} fields" in FLAT
    assert f"{OBS_SIZE} fields in all (`OBS_SIZE`)" in LAWS_MD
    assert len(set(re.findall(r"prints all (\d+) fields", FLAT))) == 1


def _subcommands():
    import argparse

    from smigc.cli import build_parser

    parser = build_parser()
    (sub,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    return parser, sub.choices


def test_readme_synopsis_of_acmi_report_and_animate_lists_every_option():
    _, commands = _subcommands()
    for name in ("acmi", "report", "animate"):
        (line,) = [ln.strip() for ln in README.splitlines() if ln.strip().startswith(f"smigc {name} DIR")]
        for action in commands[name]._actions:
            longs = [o for o in action.option_strings if o.startswith("--") and o != "--help"]
            if longs:
                assert any(o in line for o in longs), (name, longs, line)


def test_every_built_in_law_is_named_in_the_help_and_docs_laws():
    from smigc.laws.registry import BUILTIN
    from smigc.outputs.plots import law_title

    parser, commands = _subcommands()
    for law in BUILTIN:
        assert law_title(law) in " ".join(parser.description.split()), law
        for command in ("run", "montecarlo"):
            (controller,) = [a for a in commands[command]._actions if "--controller" in a.option_strings]
            assert law in controller.help, (command, law)
    for before, after in (("The built-in laws (", ")"), ("built-ins by name:", "(")):
        listed = LAWS_MD.split(before)[1].split(after)[0]
        assert set(re.findall(r"`([a-z-]+)`", listed)) == set(BUILTIN), before


def test_a_partial_toml_inherits_the_paper_scenario_as_the_readme_says(tmp_path):
    from smigc.scenario import load_scenario

    assert "what a file leaves out is the paper scenario's, key by key" in FLAT
    path = tmp_path / "short.toml"
    path.write_text("[simulation]\nduration_s = 20.0\n[chaser]\naltitude_m = 1000.0\n")
    partial, paper = load_scenario(path), load_scenario("paper")
    mine, theirs = partial.model_dump(), paper.model_dump()
    assert mine.pop("name") == "short" and theirs.pop("name") == "paper"
    assert mine["simulation"].pop("duration_s") == 20.0 and theirs["simulation"].pop("duration_s") == 130.0
    assert mine["chaser"].pop("altitude_m") == 1000.0 and theirs["chaser"].pop("altitude_m") == 524.0
    mine_controller, theirs_controller = mine.pop("controller"), theirs.pop("controller")
    assert mine == theirs
    assert mine_controller["kind"] == theirs_controller["kind"]
    # paper.toml spells out its laws' parameters; the defaults are the same but for SMIGC's
    # omega_n, pi/3 by default and rounded to 1.0471976 in the file (the README says so)
    assert list(partial.law("ppg-di").pack()) == list(paper.law("ppg-di").pack())
    np.testing.assert_allclose(partial.law("smigc").pack(), paper.law("smigc").pack(), rtol=1e-7)
    assert partial.law("smigc").params.omega_n_rps == math.pi / 3.0
    assert "`omega_n_rps` is then pi/3 itself, where `paper.toml` writes it rounded, 1.0471976" in FLAT
