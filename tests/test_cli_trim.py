"""The ``smigc trim`` command (``smigc.cli.main``)."""

from __future__ import annotations

import json
import math

import pytest

from reference_f16 import FT
from smigc.cli import main

# SI field -> factor to the model's unit, by hand (not through smigc): ft = m / 0.3048
_TO_MODEL = {
    "speed_mps": 1.0 / FT, "alpha_deg": math.pi / 180.0, "beta_deg": math.pi / 180.0, "roll_deg": math.pi / 180.0,
    "pitch_deg": math.pi / 180.0, "yaw_deg": math.pi / 180.0, "p_dps": math.pi / 180.0, "q_dps": math.pi / 180.0,
    "r_dps": math.pi / 180.0, "north_m": 1.0 / FT, "east_m": 1.0 / FT, "altitude_m": 1.0 / FT, "power_pct": 1.0,
}  # fmt: skip


def model_state(fields: dict) -> list[float]:
    """The JSON's SI state as the reference model's 13-vector (ft/s, rad, ft)."""
    assert list(fields) == list(_TO_MODEL)
    return [fields[k] * _TO_MODEL[k] for k in _TO_MODEL]


def test_trim_table(capsys, ref):
    assert main(["trim", "--speed", "154", "--altitude", "524"]) == 0
    out, err = capsys.readouterr()
    assert err == ""
    assert "wings-level flight" in out and "textbook" in out
    rows = {}
    for line in out.splitlines()[1:]:
        parts = line.split()
        rows[" ".join(parts[:-2])] = (parts[-2], parts[-1])
    for name in ("throttle", "elevator", "aileron", "rudder", "angle of attack", "sideslip", "roll", "pitch"):
        assert name in rows, name
    throttle = float(rows["throttle"][0])
    elevator = float(rows["elevator"][0])
    alpha = math.radians(float(rows["angle of attack"][0]))
    pitch = math.radians(float(rows["pitch"][0]))
    assert 0.0 < throttle < 1.0
    assert float(rows["aileron"][0]) == 0.0 and float(rows["rudder"][0]) == 0.0
    assert float(rows["speed"][0]) == 154.0 and rows["speed"][1] == "m/s"
    # The printed (6-decimal) trim is an equilibrium of the reference model to print precision.
    x = [154.0 / FT, alpha, 0, 0, pitch, 0, 0, 0, 0, 0, 0, 524.0 / FT, ref.pcmd(throttle)]
    xd = ref.xdot(x, [throttle, elevator, 0.0, 0.0])
    assert abs(xd[0]) < 1e-2 and abs(xd[1]) < 1e-4 and abs(xd[7]) < 1e-4


def test_trim_json(capsys, ref):
    assert main(["trim", "--speed", "154", "--altitude", "524", "--turn-rate", "3", "--xcg", "0.3", "--json"]) == 0
    out, err = capsys.readouterr()
    assert err == ""
    d = json.loads(out)
    for key in ("throttle", "elevator_deg", "aileron_deg", "rudder_deg", "alpha_deg", "beta_deg", "roll_deg", "state"):
        assert key in d, key
    assert d["speed_mps"] == 154.0 and d["altitude_m"] == 524.0 and d["turn_rate_dps"] == 3.0 and d["xcg"] == 0.3
    assert len(d["state"]) == 13 and len(d["control"]) == 4
    assert d["control"] == {k: d[k] for k in ("throttle", "elevator_deg", "aileron_deg", "rudder_deg")}
    x = model_state(d["state"])
    u = list(d["control"].values())
    xd = ref.xdot(x, u, 0.3)
    assert max(abs(xd[i]) for i in (0, 1, 2, 6, 7, 8)) < 1e-8
    assert math.degrees(xd[5]) == pytest.approx(3.0, abs=1e-6)


def test_trim_json_tables_and_gamma(capsys, ref):
    args = ["trim", "--speed", "180", "--altitude", "1524", "--gamma", "5", "--tables", "aerobench", "--json"]
    assert main(args) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["tables"] == "aerobench" and d["gamma_deg"] == 5.0
    x = model_state(d["state"])
    xd = ref.xdot(x, list(d["control"].values()), 0.35, "aerobench")
    assert math.degrees(math.asin(xd[11] / x[0])) == pytest.approx(5.0, abs=1e-6)


def test_trim_json_names_every_field_with_an_si_unit(capsys):
    assert main(["trim", "--speed", "154", "--altitude", "524", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["state"]["speed_mps"] == pytest.approx(154.0, rel=1e-12)  # not 505.2 ft/s
    assert d["state"]["altitude_m"] == pytest.approx(524.0, rel=1e-12)  # not 1719 ft
    assert d["state"]["alpha_deg"] == pytest.approx(d["alpha_deg"], rel=1e-12)  # not rad
    units = ("_mps", "_deg", "_dps", "_m", "_pct")
    for section in ("state", "control", "residual"):
        for key in d[section]:
            assert key == "throttle" or key.endswith(units + ("_mps2", "_dps2")), (section, key)


def test_trim_help_explains_tables(capsys):
    with pytest.raises(SystemExit) as info:
        main(["trim", "--help"])
    assert info.value.code == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "--tables {textbook,aerobench,nasa-s119}" in out
    assert "AeroBench" in out and "textbook" in out and "default" in out


@pytest.mark.parametrize(
    "args",
    [
        ["--speed", "40", "--altitude", "0"],
        ["--speed", "154", "--altitude", "20000"],
        ["--speed", "0", "--altitude", "524"],
        ["--speed", "nan", "--altitude", "524"],
        ["--speed", "154", "--altitude", "524", "--xcg", "3"],
        ["--speed", "154", "--altitude", "524", "--turn-rate", "60"],
    ],
)
def test_impossible_trim_exit_2_one_line(capsys, args):
    assert main(["trim", *args]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("smigc: error: ")
    assert "Traceback" not in err


def test_bad_arguments_exit_2(capsys):
    with pytest.raises(SystemExit) as info:
        main(["trim", "--speed", "fast", "--altitude", "0"])
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and "smigc: error:" in err
    with pytest.raises(SystemExit) as info:
        main(["trim", "--altitude", "0"])
    assert info.value.code == 2
