"""One conformance test over every law (architecture.md, "Controllers"): deterministic,
pure (inputs untouched), state type preserved, parameter count declared, finite commands
at the paper's initial condition, and the Python step agrees with what the compiled loop
records at its first step."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from smigc import PPGDI, SMIGC, simulate
from smigc import engine as E
from smigc.control import common as cc
from smigc.control.output import ControlOutput
from smigc.f16.tables import packed_tables
from smigc.scenario import load_scenario, scenario_from_dict
from smigc.sim import pack

T = packed_tables("textbook")

LAWS = {
    "smigc": (SMIGC(), 2, "smigc"),
    "ppg-di": (PPGDI(), 7, "ppg-di"),
}


def step(law, ctx, Bf, state):
    """The laws' step: PPG/DI also needs the tables (its alpha command is found on them)."""
    if isinstance(law, PPGDI):
        return law.step(ctx, Bf, state, T)
    return law.step(ctx, Bf, state)


def observation_at(t, kind):
    """(ctx, Bf) of the paper's engagement at time t, flown by ``kind``."""
    packed = pack(load_scenario("paper"), kind)
    S, C, P = packed.state.copy(), packed.controller_state.copy(), packed.params
    M = np.zeros(E.M_SIZE)
    E.init_metrics(M)
    k = round(t / P[E.P_DT])
    E.run_steps(S, C, P, T, M, 0, k, np.zeros((0, E.H_SIZE)))
    ctx, Bf, _ = cc.observe(S, C[E.C_THROTTLE], P[E.P_TGT_SPEED], P[E.P_TGT_GAMMA], P[E.P_XCG], T)
    return ctx, Bf


@pytest.fixture(scope="module", params=list(LAWS))
def law_case(request):
    kind = request.param
    law, n_params, name = LAWS[kind]
    obs = [observation_at(t, kind) for t in (0.0, 0.7, 5.0)]
    return kind, law, n_params, name, obs


def test_tuning_parameters_and_name(law_case):
    kind, law, n_params, name, _ = law_case
    assert law.tuning_parameters == n_params
    assert law.name == name
    # the defaults are the paper's (the preset writes pi/3 to 8 digits)
    preset = dataclasses.asdict(load_scenario("paper").controller_params(kind))
    default = dataclasses.asdict(law)
    assert preset.keys() == default.keys()
    for key, value in default.items():
        flat = np.atleast_1d(np.asarray(value, dtype=float))
        assert np.atleast_1d(np.asarray(preset[key], dtype=float)) == pytest.approx(flat, rel=1e-7), key
    assert type(load_scenario("paper").controller_params(kind)) is type(law)


def test_deterministic(law_case):
    _, law, _, _, obs = law_case
    for ctx, Bf in obs:
        st0 = law.init()
        a, sa = step(law, ctx, Bf, st0)
        b, sb = step(law, ctx.copy(), Bf.copy(), law.init())
        assert a == b
        assert sa == sb
        # and along a chain of steps
        c, sc = step(law, ctx, Bf, sa)
        d, sd = step(law, ctx, Bf, sb)
        assert c == d and sc == sd


def test_step_does_not_mutate_its_inputs(law_case):
    _, law, _, _, obs = law_case
    for ctx, Bf in obs:
        ctx0, Bf0 = ctx.copy(), Bf.copy()
        st = law.init()
        st_fields = dataclasses.astuple(st)
        ctx.flags.writeable = False
        Bf.flags.writeable = False
        try:
            out, new = step(law, ctx, Bf, st)
        finally:
            ctx.flags.writeable = True
            Bf.flags.writeable = True
        np.testing.assert_array_equal(ctx, ctx0)
        np.testing.assert_array_equal(Bf, Bf0)
        assert dataclasses.astuple(st) == st_fields


def test_state_type_preserved_and_frozen(law_case):
    _, law, _, _, obs = law_case
    st = law.init()
    for ctx, Bf in obs:
        out, st2 = step(law, ctx, Bf, st)
        assert type(st2) is type(st)
        assert isinstance(out, ControlOutput)
        st = st2
    assert dataclasses.is_dataclass(st)
    for f in dataclasses.fields(st):
        with pytest.raises(dataclasses.FrozenInstanceError):
            setattr(st, f.name, None)
    with pytest.raises(dataclasses.FrozenInstanceError):  # parameters are frozen too
        setattr(law, dataclasses.fields(law)[0].name, 1.0)


def test_commands_finite_at_the_paper_initial_condition(law_case):
    kind, law, _, _, obs = law_case
    ctx, Bf = obs[0]
    out, _ = step(law, ctx, Bf, law.init())
    cmds = (out.aileron_deg, out.elevator_deg, out.rudder_deg)
    assert all(math.isfinite(c) for c in cmds)
    assert all(math.isfinite(d) for d in out.diagnostics)
    assert len(out.diagnostics) == 3
    # the very first command points the right way: the target is up and to the right,
    # so both laws start by rolling right (negative aileron on this model) ...
    assert out.aileron_deg < 0.0
    # ... and pulling (negative elevator = nose up)
    assert out.elevator_deg < 0.0


def test_python_step_matches_the_compiled_loop(law_case):
    """The first history row holds the clipped commands and diagnostics of the first step."""
    kind, law, _, _, obs = law_case
    ctx, Bf = obs[0]
    out, _ = step(law, ctx, Bf, law.init())
    res = simulate(scenario_from_dict({"simulation": {"duration_s": 0.05}}), kind)
    assert res["elevator_cmd_deg"][0] == pytest.approx(np.clip(out.elevator_deg, -25.0, 25.0), abs=1e-9)
    assert res["aileron_cmd_deg"][0] == pytest.approx(np.clip(out.aileron_deg, -21.5, 21.5), abs=1e-9)
    assert res["rudder_cmd_deg"][0] == pytest.approx(np.clip(out.rudder_deg, -30.0, 30.0), abs=1e-9)
    if kind == "smigc":
        for i in range(3):
            assert res[f"sigma{i + 1}"][0] == pytest.approx(out.diagnostics[i], rel=1e-9, abs=1e-12)
    else:
        assert res["alpha_cmd_deg"][0] == pytest.approx(math.degrees(out.diagnostics[0]), abs=1e-9)
        assert res["bank_cmd_deg"][0] == pytest.approx(math.degrees(out.diagnostics[2]), abs=1e-9)


def test_recorded_commands_stay_within_surface_limits(law_case):
    kind, *_ = law_case
    res = simulate(scenario_from_dict({"simulation": {"duration_s": 6.0}}), kind)
    for name, lim in (("elevator", 25.0), ("aileron", 21.5), ("rudder", 30.0)):
        assert np.all(np.abs(res[f"{name}_cmd_deg"]) <= lim)
        assert np.all(np.abs(res[f"{name}_deg"]) <= lim)


def test_context_trig_entries_match_their_angles(law_case):
    """The laws read cos/sin of alpha, beta, gamma and mu from the context: they must agree."""
    *_, obs = law_case
    for ctx, _ in obs:
        for angle, cos_i, sin_i in (
            (cc.I_ALPHA, cc.I_CA, cc.I_SA),
            (cc.I_BETA, cc.I_CB, cc.I_SB),
            (cc.I_GAMMA, cc.I_CG, cc.I_SG),
            (cc.I_MU, cc.I_CMU, cc.I_SMU),
        ):
            assert ctx[cos_i] == pytest.approx(math.cos(ctx[angle]), abs=1e-14)
            assert ctx[sin_i] == pytest.approx(math.sin(ctx[angle]), abs=1e-14)
