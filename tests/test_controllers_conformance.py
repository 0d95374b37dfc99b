"""One conformance test over every law (architecture.md, "Controllers"): every law that
``smigc.laws.known_laws()`` finds and whose module exists is held to the law interface
(``smigc.laws.interface``): deterministic, pure (inputs untouched, the observation read only
even by the compiled step), state shape preserved, tuning-parameter count and diagnostics
declared, parameters validated, finite commands at the paper's initial condition, and the
Python step agrees with what the compiled loop records."""

from __future__ import annotations

import dataclasses
import importlib.util
import math
import re

import numpy as np
import pydantic
import pytest

from engagement_states import fly
from smigc import engine as E
from smigc import simulate
from smigc import status as codes
from smigc.f16.tables import packed_tables
from smigc.laws import DIAG_SIZE, Law, LawError, LawOutput, LawParams, known_laws, law_class, make_law
from smigc.laws import context as cc
from smigc.laws.observation import OBS, OBS_SIZE
from smigc.laws.range_keeper import range_keeper_throttle
from smigc.result import CHANNELS
from smigc.scenario import load_scenario, scenario_from_dict
from smigc.sim import pack

T = packed_tables("textbook")

PAPER_TUNING_PARAMETERS = {"smigc": 2, "ppg-di": 7}
"""The paper's comparison: SMIGC tunes 2 parameters, PPG/DI 7."""

TIMES_S = (0.0, 0.7, 5.0)
"""Where along the paper's engagement each law is observed (and its state taken)."""

SCENARIO = scenario_from_dict({"simulation": {"duration_s": 6.0}})
"""The paper's engagement with the laws' default parameters, 6 s."""

LIMITS_DEG = {"elevator": 25.0, "aileron": 21.5, "rudder": 30.0}


def _module_of(target: str) -> str | None:
    """The module named by a registry target ``module:Class`` (None for a file path)."""
    where = target.rpartition(":")[0]
    if where.endswith(".py") or "/" in where or "\\" in where:
        return None
    return where


def registered_law_class(name: str) -> type[Law]:
    """The law class registered under ``name``. A law whose module is missing, does not import,
    validate or compile fails the test (never a skip: a registered law that cannot load is a bug)."""
    module = _module_of(known_laws()[name])
    if module is not None:
        try:
            found = importlib.util.find_spec(module) is not None
        except ModuleNotFoundError:
            found = False
        assert found, f"law '{name}' is registered, but its module '{module}' does not exist"
    return law_class(name)


def flat(value) -> list[float]:
    """A parameter model's values (or a model_dump) flattened to floats, in field order."""
    if isinstance(value, pydantic.BaseModel):
        value = value.model_dump()
    if isinstance(value, dict):
        return [v for item in value.values() for v in flat(item)]
    if isinstance(value, (list, tuple)):
        return [v for item in value for v in flat(item)]
    return [float(value)]


def commands(out: LawOutput) -> np.ndarray:
    return np.array([out.aileron_deg, out.elevator_deg, out.rudder_deg])


def assert_same_output(a: LawOutput, b: LawOutput) -> None:
    """Bit-for-bit the same output (a NaN diagnostic repeated counts as the same)."""
    assert a.status == b.status
    np.testing.assert_array_equal(commands(a), commands(b))
    assert list(a.diagnostics) == list(b.diagnostics)
    np.testing.assert_array_equal(list(a.diagnostics.values()), list(b.diagnostics.values()))


@dataclasses.dataclass(frozen=True)
class Case:
    name: str
    cls: type[Law]
    law: Law
    observations: list  # (t, obs, law state at t) along SCENARIO flown by the law
    result: object  # SCENARIO flown by simulate()


@pytest.fixture(scope="module", params=list(known_laws()))
def case(request):
    name = request.param
    cls = registered_law_class(name)
    law = cls()
    packed = pack(SCENARIO, law)
    S, C, P = packed.state.copy(), packed.controller_state.copy(), packed.params
    LS = packed.law_state.copy()
    M = np.zeros(E.M_SIZE)
    E.init_metrics(M)
    dt = P[E.PAR.dt_s]
    observations, k = [], 0
    for t in TIMES_S:
        kt = round(t / dt)
        assert fly(packed, S, C, LS, M, k, kt) == E.STATUS_RUNNING, (name, t)
        k = kt
        obs, _ = cc.observe(
            S,
            C[E.LOOP.throttle],
            P[E.PAR.target_speed_fps],
            P[E.PAR.target_flight_path_rad],
            P[E.PAR.xcg],
            T,
            time_s=kt * dt,
            step_s=dt,
        )
        observations.append((kt * dt, obs, LS.copy()))
    return Case(name, cls, law, observations, simulate(SCENARIO, law))


def states_to_try(case):
    """(obs, state) pairs: each observation with the initial state and with the state flown to it."""
    out = []
    for _, obs, state in case.observations:
        out.append((obs, case.law.initial_state()))
        out.append((obs, state))
    return out


# ---------------------------------------------------------------------------------------
# Declarations
# ---------------------------------------------------------------------------------------
def test_registry_finds_the_law_under_its_name(case):
    assert case.cls.name == case.name
    assert law_class(case.name) is case.cls
    assert isinstance(make_law(case.name), case.cls)
    assert case.result.controller == case.name


def test_tuning_parameters_and_defaults(case):
    cls, name = case.cls, case.name
    n = cls.tuning_parameters
    assert isinstance(n, int) and not isinstance(n, bool)
    assert 0 <= n <= len(flat(cls().params)), "a law cannot tune more parameters than it has"
    if name in PAPER_TUNING_PARAMETERS:
        assert n == PAPER_TUNING_PARAMETERS[name]
    assert case.result.tuning_parameters == n
    # the defaults are the paper's (the preset writes pi/3 to 8 digits)
    preset = load_scenario("paper").law(name)
    assert type(preset) is cls
    assert list(preset.params.model_dump()) == list(cls().params.model_dump())
    assert flat(preset.params) == pytest.approx(flat(cls().params), rel=1e-7)


def test_declared_diagnostics_and_state(case):
    cls = case.cls
    names = cls.diagnostics
    assert isinstance(names, tuple) and all(isinstance(d, str) and d for d in names)
    assert len(names) <= DIAG_SIZE
    assert len(set(names)) == len(names), "diagnostic names must be unique"
    common = {channel for channel, *_ in CHANNELS}
    assert not common & set(names), "a diagnostic would overwrite a common history channel"
    assert len(cls.diagnostic_units) in (0, len(names))
    # the flown run records exactly these diagnostics
    assert set(case.result.channels) == common | set(names)
    assert isinstance(cls.state_size, int) and cls.state_size >= 0
    st0 = case.law.initial_state()
    assert isinstance(st0, np.ndarray) and st0.dtype == np.float64 and st0.shape == (cls.state_size,)
    for code in cls.stop_reasons:
        assert code >= codes.LAW_CUSTOM


def test_params_validation_rejects_unknown_keys(case):
    name, cls = case.name, case.cls
    assert issubclass(cls.Params, LawParams)
    with pytest.raises(LawError, match=rf"^controller\.{re.escape(name)}\.no_such_parameter: unknown parameter"):
        cls(no_such_parameter=1.0)
    with pytest.raises(LawError, match=rf"^controller\.{re.escape(name)}\.no_such_parameter\b"):
        make_law(name, {"no_such_parameter": 1.0})
    # ... and so does a scenario's [controller.<law>] table
    with pytest.raises(ValueError, match=rf"controller\.{re.escape(name)}\.no_such_parameter\b"):
        scenario_from_dict({"controller": {"kind": name, name: {"no_such_parameter": 1.0}}}).law()


def test_parameters_are_frozen(case):
    law = case.law
    fields = list(type(law.params).model_fields)
    before = law.pack().copy()
    for field in fields:
        with pytest.raises(pydantic.ValidationError):
            setattr(law.params, field, getattr(law.params, field))
    np.testing.assert_array_equal(law.pack(), before)
    assert case.cls(law.params) == law and hash(case.cls(law.params)) == hash(law)


def test_law_parameters_cannot_be_reassigned_through_the_law(case):
    """``law.<parameter> = value`` must not succeed silently: the law reads its parameters
    through attributes, so a shadowing attribute would say one value while it flies another."""
    law = case.cls()
    before = law.pack().copy()
    for field in type(law.params).model_fields:
        value = getattr(law, field)
        with pytest.raises((AttributeError, TypeError, ValueError)):
            setattr(law, field, value)
        assert getattr(law, field) == getattr(law.params, field)
    np.testing.assert_array_equal(law.pack(), before)
    assert law == case.cls()


# ---------------------------------------------------------------------------------------
# The step
# ---------------------------------------------------------------------------------------
def test_deterministic(case):
    law = case.law
    for obs, state in states_to_try(case):
        a, sa = law.step_once(obs, state, T)
        b, sb = law.step_once(obs.copy(), state.copy(), T)
        assert_same_output(a, b)
        np.testing.assert_array_equal(sa, sb)
        # and along a chain of steps
        c, sc = law.step_once(obs, sa, T)
        d, sd = law.step_once(obs, sb, T)
        assert_same_output(c, d)
        np.testing.assert_array_equal(sc, sd)
        # the compiled step itself, on fresh copies
        step = type(law).compiled_step()
        runs = []
        for _ in range(2):
            st, cmd, diag = state.copy(), np.full(3, np.nan), np.full(DIAG_SIZE, np.nan)
            code = step(obs.copy(), law.pack(), st, T, cmd, diag)
            runs.append((code, cmd, diag, st))
        assert runs[0][0] == runs[1][0] == a.status
        for x, y in zip(runs[0][1:], runs[1][1:], strict=True):
            np.testing.assert_array_equal(x, y)
        np.testing.assert_array_equal(runs[0][1], commands(a))
        np.testing.assert_array_equal(runs[0][3], sa)


def test_step_does_not_mutate_its_inputs(case):
    law = case.law
    for obs, state in states_to_try(case):
        obs0, state0 = obs.copy(), state.copy()
        obs, state = obs.copy(), state.copy()
        obs.flags.writeable = False
        state.flags.writeable = False
        out, new = law.step_once(obs, state, T)
        np.testing.assert_array_equal(obs, obs0)
        np.testing.assert_array_equal(state, state0)
        assert new is not state
        # the compiled step may update its state in place, never the observation or the parameters
        obs_c, params, params0 = obs0.copy(), law.pack(), law.pack().copy()
        cmd, diag = np.zeros(3), np.zeros(DIAG_SIZE)
        type(law).compiled_step()(obs_c, params, state0.copy(), T, cmd, diag)
        np.testing.assert_array_equal(obs_c, obs0)
        np.testing.assert_array_equal(params, params0)


def test_state_shape_preserved_and_output_frozen(case):
    law = case.law
    state = law.initial_state()
    shape = state.shape
    for _, obs, _ in case.observations:
        out, state2 = law.step_once(obs, state, T)
        assert isinstance(out, LawOutput)
        assert out.status == codes.OK
        assert isinstance(state2, np.ndarray) and state2.dtype == np.float64
        assert state2.shape == shape
        state = state2
    with pytest.raises(dataclasses.FrozenInstanceError):
        out.elevator_deg = 0.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        out.status = codes.SINGULAR


def test_commands_finite_at_the_paper_initial_condition(case):
    law = case.law
    t, obs, _ = case.observations[0]
    assert t == 0.0
    out, _ = law.step_once(obs, law.initial_state(), T)
    assert out.status == codes.OK
    assert all(math.isfinite(c) for c in commands(out))
    assert tuple(out.diagnostics) == case.cls.diagnostics
    assert all(math.isfinite(d) for d in out.diagnostics.values())
    # the very first command points the right way: the target is up and to the right,
    # so the laws start by rolling right (negative aileron on this model) ...
    assert out.aileron_deg < 0.0
    # ... and pulling (negative elevator = nose up)
    assert out.elevator_deg < 0.0


def test_commands_finite_along_the_engagement(case):
    for obs, state in states_to_try(case):
        out, _ = case.law.step_once(obs, state, T)
        assert out.status == codes.OK
        assert all(math.isfinite(c) for c in commands(out))
        assert all(math.isfinite(d) for d in out.diagnostics.values())


# ---------------------------------------------------------------------------------------
# The step in the compiled loop
# ---------------------------------------------------------------------------------------
def test_python_step_matches_the_compiled_loop(case):
    """History row k holds the clipped commands and diagnostics of step k (the law's state
    threaded through the loop), and the range keeper's throttle on the same observation."""
    res, law = case.result, case.law
    rk = SCENARIO.range_keeper_params().pack()
    for t, obs, state in case.observations:
        k = round(t / SCENARIO.simulation.step_s)
        assert res["time_s"][k] == pytest.approx(t, abs=1e-12)
        out, _ = law.step_once(obs, state, T)
        for surface, lim in LIMITS_DEG.items():
            expected = np.clip(getattr(out, f"{surface}_deg"), -lim, lim)
            assert res[f"{surface}_cmd_deg"][k] == pytest.approx(expected, abs=1e-9), (t, surface)
        for name, value in out.diagnostics.items():
            assert res[name][k] == pytest.approx(value, rel=1e-9, abs=1e-12), (t, name)
        assert res["throttle"][k] == pytest.approx(range_keeper_throttle(obs, *rk, T), abs=1e-12), t


def test_recorded_commands_are_the_raw_commands_clipped_to_the_surface_limits(case):
    """The loop records the law's raw command clipped to the position limits: where a raw command
    (the Python step's, on the same observation and state) is beyond a limit, the record is the
    limit exactly; inside, the raw command itself. Surface positions stay inside the limits."""
    res, law = case.result, case.law
    assert len(res["time_s"]) > 100
    for t, obs, state in case.observations:
        k = round(t / SCENARIO.simulation.step_s)
        out, _ = law.step_once(obs, state, T)
        for surface, lim in LIMITS_DEG.items():
            raw = getattr(out, f"{surface}_deg")
            recorded = res[f"{surface}_cmd_deg"][k]
            if abs(raw) >= lim:
                assert recorded == math.copysign(lim, raw), (t, surface, raw)
            else:
                assert recorded == pytest.approx(raw, abs=1e-9), (t, surface, raw)
    for name, lim in LIMITS_DEG.items():
        assert np.all(np.abs(res[f"{name}_cmd_deg"]) <= lim)
        assert np.all(np.abs(res[f"{name}_deg"]) <= lim)


def test_observation_trig_entries_match_their_angles(case):
    """The laws read cos/sin of alpha, beta, gamma and mu from the observation: they must agree."""
    for _, obs, _ in case.observations:
        assert obs.shape == (OBS_SIZE,)
        for angle, cos_i, sin_i in (
            (OBS.alpha_rad, OBS.cos_alpha, OBS.sin_alpha),
            (OBS.beta_rad, OBS.cos_beta, OBS.sin_beta),
            (OBS.gamma_rad, OBS.cos_gamma, OBS.sin_gamma),
            (OBS.bank_rad, OBS.cos_bank, OBS.sin_bank),
        ):
            assert obs[cos_i] == pytest.approx(math.cos(obs[angle]), abs=1e-14)
            assert obs[sin_i] == pytest.approx(math.sin(obs[angle]), abs=1e-14)
