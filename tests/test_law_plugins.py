"""Laws as plug-ins: discovery, bad input, stop codes, and every law through every front end.

The laws written here are small files in a temporary folder, loaded the way a user loads
theirs (``path/to/file.py:Class``); each test says what the interface must do with them.
"""

from __future__ import annotations

import json
import math
import sys

import numpy as np
import pytest

import smigc
from smigc import cli
from smigc.laws import LawError, known_laws, law_class, make_law, registry
from smigc.scenario import load_scenario, scenario_from_dict
from smigc.studies import batch

SHORT = {"simulation": {"duration_s": 3.0}}

HOLD_LAW = """
import math
from numba import njit
from pydantic import Field
from smigc.laws import Law, LawParams, OBS, OK

class HoldParams(LawParams):
    elevator_deg: float = Field(-2.0, description="constant elevator command")
    stop_after_s: float = Field(1e9, description="return code 101 after this time")
    nan_after_s: float = Field(1e9, description="command NaN after this time")

@njit(cache=True)
def hold_step(obs, params, state, tables, cmd_deg, diag):
    t = obs[OBS.time_s]
    if t >= params[1]:
        return 101
    cmd_deg[0] = 0.0
    cmd_deg[1] = params[0] if t < params[2] else math.nan
    cmd_deg[2] = 0.0
    state[0] += 1.0
    diag[0] = obs[OBS.alpha_rad] * 180.0 / math.pi
    diag[1] = state[0]
    return OK

class Hold(Law):
    name = "hold"
    Params = HoldParams
    tuning_parameters = 1
    diagnostics = ("alpha_seen_deg", "steps_seen")
    state_size = 1
    stop_reasons = {101: "asked to stop by its parameters"}
    step = hold_step
"""


@pytest.fixture(scope="module")
def hold_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("laws") / "hold_law.py"
    path.write_text(HOLD_LAW)
    return path


def short(**extra) -> smigc.Scenario:
    data = {**SHORT, **extra}
    return scenario_from_dict(data)


def test_smigc_laws_lists_the_built_ins_with_parameters(capsys):
    assert cli.main(["laws", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    by_name = {r["name"]: r for r in rows}
    assert {"smigc", "ppg-di", "smigc-sta"} <= set(by_name)
    assert by_name["smigc"]["tuning_parameters"] == 2 and by_name["ppg-di"]["tuning_parameters"] == 7
    assert by_name["smigc-sta"]["tuning_parameters"] == 2
    params = {p["name"]: p["default"] for p in by_name["smigc"]["parameters"]}
    assert float(params["k_per_s"]) == 20.0 and math.isclose(float(params["omega_n_rps"]), math.pi / 3, rel_tol=1e-4)


def test_smigc_laws_lists_the_observation(capsys):
    assert cli.main(["laws", "--observation"]) == 0
    out = capsys.readouterr().out
    for name, unit in (("range_ft", "ft"), ("alpha_rad", "rad"), ("p_dot_rps2", "rad/s^2"), ("bf_q_elevator", "deg")):
        line = next(line for line in out.splitlines() if f" {name} " in line)
        assert unit in line


def test_a_users_law_flies_by_path_with_its_diagnostics_and_state(hold_file):
    result = smigc.simulate(short(), f"{hold_file}:Hold")
    assert result.status == "completed" and result.controller == "hold"
    np.testing.assert_allclose(result["alpha_seen_deg"], result["alpha_deg"], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(result["steps_seen"], np.arange(1, len(result.time_s) + 1))
    assert (result["elevator_cmd_deg"] == -2.0).all()
    assert "sigma1" not in result.channels


def test_a_users_law_by_module_name(hold_file, monkeypatch):
    monkeypatch.syspath_prepend(str(hold_file.parent))
    assert law_class("hold_law:Hold").name == "hold"


def test_law_parameters_come_from_the_scenario_table(hold_file):
    sc = short(controller={"kind": f"{hold_file}:Hold", "hold": {"elevator_deg": -4.0}})
    result = smigc.simulate(sc)
    assert (result["elevator_cmd_deg"] == -4.0).all()


def test_a_law_stop_code_of_its_own_is_named(hold_file):
    law = make_law(f"{hold_file}:Hold", {"stop_after_s": 1.0})
    result = smigc.simulate(short(), law)
    assert result.status == "law_stop"
    assert "asked to stop by its parameters" in result.message and "1.00 s" in result.message
    assert result.time_s[-1] == pytest.approx(0.99)


def test_a_law_that_returns_nan_stops_the_run_as_non_finite(hold_file):
    result = smigc.simulate(short(), make_law(f"{hold_file}:Hold", {"nan_after_s": 0.5}))
    assert result.status == "non_finite"
    assert result.metrics["stop_time_s"] == pytest.approx(0.5)
    assert np.isfinite(result["elevator_cmd_deg"]).all()


def test_batch_members_of_a_users_law_equal_single_runs(hold_file):
    spec = f"{hold_file}:Hold"
    scenarios = [short(chaser={"heading_deg": h}) for h in (0.0, 10.0, -20.0)]
    many = batch.run(scenarios, controller=spec, histories=True)
    for i, sc in enumerate(scenarios):
        alone = smigc.simulate(sc, spec)
        for name in ("los_error_deg", "alpha_deg", "steps_seen"):
            np.testing.assert_array_equal(many.histories[i][name], alone[name])


def test_simulate_accepts_a_preset_name():
    assert smigc.simulate("paper", record_history=False).metrics["los_below_5deg_after_s"] == pytest.approx(2.69)


def test_compare_flies_three_laws_with_a_panel_each(tmp_path, capsys):
    out = tmp_path / "cmp"
    path = tmp_path / "short.toml"
    path.write_text("[simulation]\nduration_s = 4.0\n")
    assert cli.main(["compare", str(path), "--controllers", "smigc,ppg-di,smigc-sta", "--out", str(out)]) == 0
    for law in ("ppg-di", "smigc", "smigc-sta"):
        assert (out / law / "history.csv").is_file()
    figures = sorted(p.name for p in out.glob("*.png"))
    assert len(figures) >= 4
    table = (out / "metrics.md").read_text()
    header = next(line for line in table.splitlines() if line.startswith("| metric"))
    assert header.index("PPG/DI") < header.index("| SMIGC |") < header.index("SMIGC-STA")


def test_controller_parameters_are_dispersible():
    from smigc.studies.dispersions import parse_dispersions, sample_member

    base = load_scenario("paper")
    spec = parse_dispersions({"controller.smigc.omega_n_rps": {"uniform": [0.9, 1.1]}})
    values, member = sample_member(base, spec, 3, 7)
    assert 0.9 <= values["controller.smigc.omega_n_rps"] <= 1.1
    assert member.law().omega_n_rps == values["controller.smigc.omega_n_rps"]
    with pytest.raises(ValueError, match=r"controller\.smigc\.omega_n"):
        parse_dispersions({"controller.smigc.omega_n": {"uniform": [0.9, 1.1]}})


BAD_LAWS = {
    "does_not_import": ("import not_a_module_anywhere\n", "does not import"),
    "not_a_law": ("class NotALaw:\n    name = 'x'\n", "is not a law"),
    "no_compile": (
        HOLD_LAW.replace("state[0] += 1.0", "state[0] += 'text'"),
        "does not compile",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD_LAWS))
def test_bad_laws_exit_2_with_one_line_naming_the_law(case, tmp_path, capsys):
    source, fragment = BAD_LAWS[case]
    path = tmp_path / f"{case}.py"
    path.write_text(source)
    cls = "NotALaw" if case == "not_a_law" else "Hold"
    spec = f"{path}:{cls}"
    assert cli.main(["run", "paper", "--controller", spec, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert fragment in err and (spec in err or "'hold'" in err), err
    assert "Traceback" not in err


def test_unknown_parameter_exits_2_naming_controller_law_param(hold_file, tmp_path, capsys):
    path = tmp_path / "s.toml"
    path.write_text(f'[controller]\nkind = "{hold_file}:Hold"\n[controller.hold]\nelevator = 1.0\n')
    assert cli.main(["run", str(path), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "controller.hold.elevator: unknown parameter" in err


def test_unknown_law_echoes_it_and_lists_the_known(capsys):
    assert cli.main(["run", "paper", "--controller", "smgic"]) == 2
    err = capsys.readouterr().err
    assert "unknown law 'smgic'" in err and "did you mean 'smigc'" in err
    assert "known: smigc, ppg-di, smigc-sta" in err


def test_laws_are_frozen():
    law = make_law("smigc")
    with pytest.raises(AttributeError):
        law.k_per_s = 3.0
    with pytest.raises(LawError, match=r"controller\.smigc\.k_per_s"):
        make_law("smigc", {"k_per_s": -1.0})


def test_installed_entry_points_are_found(tmp_path, monkeypatch):
    pkg = tmp_path / "site"
    (pkg / "myhold").mkdir(parents=True)
    (pkg / "myhold" / "__init__.py").write_text(HOLD_LAW)
    dist = pkg / "myhold-1.0.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: myhold\nVersion: 1.0\n")
    (dist / "entry_points.txt").write_text("[smigc.laws]\nmy-hold = myhold:Hold\n")
    monkeypatch.syspath_prepend(str(pkg))
    registry._entry_point_laws.cache_clear()
    registry._known.cache_clear()
    try:
        assert known_laws()["my-hold"] == "myhold:Hold"
        assert law_class("my-hold").name == "hold"
    finally:
        sys.modules.pop("myhold", None)
        registry._entry_point_laws.cache_clear()
        registry._known.cache_clear()


def test_step_once_never_mutates_and_matches_the_loop():
    sc = load_scenario("paper")
    law = sc.law()
    from smigc import engine as E
    from smigc.f16.tables import packed_tables
    from smigc.laws import context
    from smigc.sim import pack

    p = pack(sc, law)
    obs, _ = context.observe(
        p.state,
        p.trim_throttle,
        p.params[E.PAR.target_speed_fps],
        p.params[E.PAR.target_flight_path_rad],
        sc.simulation.xcg,
        packed_tables(),
    )
    state = law.initial_state()
    obs0, state0 = obs.copy(), state.copy()
    out, new_state = law.step_once(obs, state)
    np.testing.assert_array_equal(obs, obs0)
    np.testing.assert_array_equal(state, state0)
    assert new_state[3] == 1.0
    run = smigc.simulate(sc, law)
    for name, value, limit in (("elevator", out.elevator_deg, 25.0), ("aileron", out.aileron_deg, 21.5)):
        assert np.clip(value, -limit, limit) == pytest.approx(run[f"{name}_cmd_deg"][0], rel=1e-9, abs=1e-9)
    assert out.diagnostics["sigma1"] == pytest.approx(run["sigma1"][0], rel=1e-9)
