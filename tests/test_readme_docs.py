"""The README documents what a user can set (issue 11, section 6): every ``[sensors]`` key,
the ``--tables`` option, and the settling rule that summary.json states."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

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
