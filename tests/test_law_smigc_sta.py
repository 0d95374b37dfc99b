"""Super-twisting SMIGC (docs/smigc-sta.md): the discrete STA step, the law's wiring, the paper criteria.

The discrete reaching law is checked against its defining implicit equations and against what
the note claims for it on a scalar sliding variable: the layer is reached in finite time and z
then converges without a limit cycle, a horizon of one step is marginal, a constant
perturbation is compensated by v, a Lipschitz one leaves the stated |z| = H^2 |phi-dot|, and
explicit Euler chatters where the implicit step does not. The law is then flown on the paper scenario against the
issue's criteria and against SMIGC's command smoothness, from fresh runs.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as hs

import smigc
from smigc.f16.actuators import BANDWIDTH_RPS, RATE_LIMIT_DPS
from smigc.f16.tables import packed_tables
from smigc.laws import LawError
from smigc.laws.context import observe
from smigc.laws.observation import OBS
from smigc.laws.smigc import ZETA, equivalent_control, sliding_variables
from smigc.laws.smigc_sta import SMIGCSTA, sta_explicit, sta_implicit
from smigc.scenario import load_scenario, scenario_from_dict
from smigc.sim import pack

STEP_S = 0.01
HORIZON_S = 0.2  # the documented default horizon
L_PER_S2 = 20.0
K1, K2 = 1.5 * math.sqrt(L_PER_S2), 1.1 * L_PER_S2  # Levant's gains, written out here
SURFACES = ("elevator_cmd_deg", "aileron_cmd_deg", "rudder_cmd_deg")


# ---------------------------------------------------------------------------------------
# The discrete STA step on its own
# ---------------------------------------------------------------------------------------
@settings(max_examples=300, deadline=None)
@given(
    z=hs.floats(-5.0, 5.0),
    v=hs.floats(-50.0, 50.0),
    H=hs.sampled_from([STEP_S, 0.05, HORIZON_S]),
    L=hs.floats(0.5, 500.0),
)
def test_implicit_step_solves_its_implicit_equations(z, v, H, L):
    """z_H + H k1 |z_H|^1/2 sign(z_H) + H^2 k2 s = z with s in Sign(z_H); u = v + (z_H - z)/H; v+ = v - h k2 s."""
    k1, k2 = 1.5 * math.sqrt(L), 1.1 * L
    u, v_next = sta_implicit(z, v, STEP_S, H, k1, k2)
    s = (v - v_next) / (STEP_S * k2)  # the selection of Sign(z_H) the step took
    z_h = z + H * (u - v)
    tol = 1e-9 * (1.0 + abs(z) + H * abs(v))
    assert -1.0 - 1e-9 <= s <= 1.0 + 1e-9
    if abs(z_h) > tol:
        assert s == pytest.approx(math.copysign(1.0, z_h), abs=1e-12)
    # |z_h|^1/2 amplifies z_h's rounding near 0: allow for it
    residual = z_h + H * k1 * math.sqrt(abs(z_h)) * math.copysign(1.0, z_h) + H * H * k2 * s - z
    assert abs(residual) <= tol + H * k1 * math.sqrt(1e-15 * (1.0 + abs(z) + H * abs(v)))


def scalar_run(update, z0, v0, h, H, k1, k2, seconds, perturbation=None):
    """z_{k+1} = z_k + h (u_k + phi(t_k)): the ideal sliding-variable dynamics the note analyses."""
    n = round(seconds / h)
    z, v = z0, v0
    zs = np.empty(n + 1)
    us = np.empty(n)
    zs[0] = z
    for k in range(n):
        u, v = update(z, v, h, H, k1, k2) if update is sta_implicit else update(z, v, h, k1, k2)
        phi = 0.0 if perturbation is None else perturbation(k * h)
        z = z + h * (u + phi)
        zs[k + 1] = z
        us[k] = u
    return zs, us


def test_implicit_sta_reaches_the_layer_in_finite_time_and_converges_without_a_limit_cycle():
    """From z = 5 (outside the layer |z| <= H^2 k2) the layer is reached in finite time and never
    left; inside it z decays to zero (no limit cycle) and the rate command settles."""
    zs, us = scalar_run(sta_implicit, 5.0, 0.0, STEP_S, HORIZON_S, K1, K2, 12.0)
    inside = np.abs(zs) <= HORIZON_S * HORIZON_S * K2
    first = int(np.argmax(inside))
    assert 0 < first and first * STEP_S < 1.0
    assert np.all(inside[first:])
    t = np.arange(zs.size) * STEP_S
    assert np.max(np.abs(zs[t > 10.0])) < 1e-8
    assert np.max(np.abs(zs[t > 10.0])) < 1e-6 * np.max(np.abs(zs[(t > 2.0) & (t < 3.0)]))
    assert np.max(np.abs(us[t[:-1] > 10.0])) < 1e-6


def test_a_horizon_of_one_step_is_marginal():
    """The note: with H = h the layer's PI loop has its poles on the unit circle, so H must span steps."""
    zs, _ = scalar_run(sta_implicit, 1.0, 0.0, STEP_S, STEP_S, K1, K2, 10.0)
    t = np.arange(zs.size) * STEP_S
    late = zs[t > 6.0]
    assert np.count_nonzero(np.diff(np.sign(late))) > 100
    assert np.max(np.abs(late)) > 0.5 * np.max(np.abs(zs[(t > 2.0) & (t < 4.0)]))


def test_explicit_euler_sta_chatters_where_the_implicit_step_does_not():
    zs_exp, _ = scalar_run(sta_explicit, 1.0, 0.0, STEP_S, STEP_S, K1, K2, 10.0)
    t = np.arange(zs_exp.size) * STEP_S
    late = zs_exp[t > 6.0]
    assert np.count_nonzero(np.diff(np.sign(late)) != 0) > 100, "explicit Euler STA should limit-cycle"
    assert np.max(np.abs(late)) > 1e-4
    zs_imp, _ = scalar_run(sta_implicit, 1.0, 0.0, STEP_S, HORIZON_S, K1, K2, 10.0)
    assert np.max(np.abs(zs_imp[t > 6.0])) < 1e-6


def test_v_compensates_a_constant_perturbation():
    """Integral action inside the layer: a constant phi leaves no error (v -> -phi)."""
    phi = 1.5
    zs, _ = scalar_run(sta_implicit, 1.0, 0.0, STEP_S, HORIZON_S, K1, K2, 20.0, lambda t: phi)
    t = np.arange(zs.size) * STEP_S
    assert np.max(np.abs(zs[t > 15.0])) < 1e-9  # a proportional layer would leave H phi = 0.3


@pytest.mark.parametrize(("amp", "w_rps"), [(2.0, 1.0), (0.8, 0.5)])
def test_accuracy_under_a_lipschitz_perturbation(amp, w_rps):
    """phi = A sin(w t), |phi-dot| <= A w: for w H << 1 the layer leaves |z| = H^2 A w (the note)."""
    zs, _ = scalar_run(sta_implicit, 1.0, 0.0, STEP_S, HORIZON_S, K1, K2, 30.0, lambda t: amp * math.sin(w_rps * t))
    t = np.arange(zs.size) * STEP_S
    late = np.max(np.abs(zs[t > 12.0]))
    bound = HORIZON_S * HORIZON_S * amp * w_rps
    assert 0.9 * bound < late <= 1.1 * bound


# ---------------------------------------------------------------------------------------
# The law's wiring: one step on a real observation
# ---------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def paper_observation():
    scenario = load_scenario("paper")
    packed = pack(scenario)
    obs, _ = observe(
        packed.state,
        packed.trim_throttle,
        packed.params[smigc.engine.PAR.target_speed_fps],
        packed.params[smigc.engine.PAR.target_flight_path_rad],
        scenario.simulation.xcg,
        packed_tables(),
        step_s=STEP_S,
    )
    return obs


def test_step_realises_the_sta_rate_of_each_normalised_axis(paper_observation):
    """M delta - rhs = sigma_max * u_STA axis by axis (M, rhs from SMIGC's own helpers)."""
    obs = paper_observation.copy()
    law = SMIGCSTA(commands_in_rate_band=False, hold_v_when_saturated=False)
    omega_n = law.params.omega_n_rps
    sigma, gdot, Gs = np.empty(3), np.empty(3), np.empty((3, 3))
    sliding_variables(obs, omega_n, ZETA, sigma, gdot, Gs)
    scratch, rhs = np.empty((6, 3, 3)), np.empty(3)
    equivalent_control(obs, 1.0, gdot, Gs, scratch, rhs)
    M = scratch[4].copy()
    sigma_max = np.maximum(np.abs(sigma), law.params.sigma_floor)
    # a non-zero v, as after some steps: state = (sigma_max, initialised, v)
    v0 = np.array([0.3, -0.2, 0.1])
    state = np.concatenate([sigma_max, [1.0], v0])
    out, new_state = law.step_once(obs, state)
    assert out.status == smigc.status.OK
    cmd = np.array([out.aileron_deg, out.elevator_deg, out.rudder_deg])
    k1, k2 = law.gains()
    for i in range(3):
        u, v_next = sta_implicit(sigma[i] / sigma_max[i], v0[i], STEP_S, HORIZON_S, k1, k2)
        assert (M @ cmd - rhs)[i] == pytest.approx(sigma_max[i] * u, rel=1e-9, abs=1e-12)
        assert new_state[4 + i] == pytest.approx(v_next, rel=1e-12)
        assert out.diagnostics[f"sigma{i + 1}"] == pytest.approx(sigma[i], rel=1e-12)
    assert np.all(new_state[:3] == sigma_max)


def test_first_step_fixes_sigma_max_and_commands_stay_in_the_rate_band(paper_observation):
    obs = paper_observation.copy()
    law = SMIGCSTA()
    out, state = law.step_once(obs)
    sigma = np.array([out.diagnostics[f"sigma{i}"] for i in (1, 2, 3)])
    assert np.allclose(state[:3], np.maximum(np.abs(sigma), law.params.sigma_floor))
    assert state[3] == 1.0
    positions = (obs[OBS.aileron_deg], obs[OBS.elevator_deg], obs[OBS.rudder_deg])
    rates = (RATE_LIMIT_DPS[1], RATE_LIMIT_DPS[0], RATE_LIMIT_DPS[2])
    cmds = (out.aileron_deg, out.elevator_deg, out.rudder_deg)
    for cmd, pos, rate in zip(cmds, positions, rates, strict=True):
        assert abs(cmd - pos) <= rate / BANDWIDTH_RPS + 1e-9
    # the paper's first step asks for more than the band: the law is conditioned, v is held at 0
    assert np.all(state[4:] == 0.0)


def test_target_behind_is_reported_as_target_abeam(paper_observation):
    obs = paper_observation.copy()
    obs[OBS.los_x_ft] = -abs(obs[OBS.los_x_ft])
    out, _ = SMIGCSTA().step_once(obs)
    assert out.status == smigc.status.TARGET_ABEAM


# ---------------------------------------------------------------------------------------
# Parameters
# ---------------------------------------------------------------------------------------
def test_gains_follow_levant_from_one_bound():
    k1, k2 = SMIGCSTA(lipschitz_bound_per_s2=16.0).gains()
    assert (k1, k2) == pytest.approx((6.0, 17.6))
    assert SMIGCSTA.tuning_parameters == 2


@pytest.mark.parametrize(
    ("values", "where"),
    [
        ({"lipschitz_bound_per_s2": 0.0}, "controller.smigc-sta.lipschitz_bound_per_s2"),
        ({"omega_n_rps": -1.0}, "controller.smigc-sta.omega_n_rps"),
        ({"implicit_horizon_s": 0.0}, "controller.smigc-sta.implicit_horizon_s"),
        ({"lipschitz_bound_per_s2": float("nan")}, "controller.smigc-sta.lipschitz_bound_per_s2"),
        ({"k_per_s": 20.0}, "controller.smigc-sta.k_per_s: unknown parameter"),
    ],
)
def test_bad_parameters_are_named(values, where):
    with pytest.raises(LawError, match=f"^{where}".replace(".", r"\.")):
        SMIGCSTA(**values)


def test_bad_parameter_in_a_scenario_is_named():
    data = {"controller": {"kind": "smigc-sta", "smigc-sta": {"lipschitz_bound_per_s2": -3.0}}}
    with pytest.raises(LawError, match=r"controller\.smigc-sta\.lipschitz_bound_per_s2"):
        scenario_from_dict(data)


# ---------------------------------------------------------------------------------------
# The paper scenario, fresh runs
# ---------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def paper_runs():
    scenario = load_scenario("paper")
    return smigc.simulate(scenario, "smigc"), smigc.simulate(scenario, "smigc-sta")


def max_step_after(result, name, t0=1.0):
    t = np.asarray(result["time_s"])
    steps = np.abs(np.diff(np.asarray(result[name])))
    return float(steps[t[1:] > t0].max())


def test_paper_criteria(paper_runs):
    _, sta = paper_runs
    assert sta.status.name == "COMPLETED", sta.message
    m = sta.metrics
    assert m["los_below_5deg_after_s"] <= 4.0
    assert m["los_below_1deg_after_s"] <= 8.0
    assert math.isfinite(m["range_within_10m_after_s"])
    assert m["min_range_m"] > 190.0
    assert m["peak_alpha_deg"] <= 35.0
    assert m["command_reversals_per_s_after_20s"] == 0.0
    assert m["final_los_error_deg"] < 0.05


def test_commands_at_least_as_smooth_as_smigc(paper_runs):
    smigc_run, sta = paper_runs
    for name in SURFACES:
        assert max_step_after(sta, name) <= max_step_after(smigc_run, name), name


def test_no_limit_cycle_after_reaching(paper_runs):
    """sigma stays on the surface: after 20 s each |sigma_i| is far below its initial value and the
    surface commands move by less than 0.01 deg per step."""
    _, sta = paper_runs
    t = np.asarray(sta["time_s"])
    late = t >= 20.0
    for i in (1, 2):
        s = np.asarray(sta[f"sigma{i}"])
        assert np.max(np.abs(s[late])) < 1e-3 * abs(s[0])
    for name in SURFACES:
        assert np.max(np.abs(np.diff(np.asarray(sta[name])[late]))) < 0.01


def test_diagnostics_land_under_their_names(paper_runs):
    _, sta = paper_runs
    for name in SMIGCSTA.diagnostics:
        assert np.all(np.isfinite(np.asarray(sta[name])))
    assert SMIGCSTA.diagnostic_units[:3] == ("1/s^2", "1/s^2", "rad/s")
