"""PPG/DI baseline (method.md, "Baseline PPG/DI"): each piece against an independent
transcription, and the fast-loop inversion against the model itself."""

from __future__ import annotations

import math

import numpy as np
import pytest

from engagement_states import states_along as _states_along
from smigc import PPGDI
from smigc import engine as E
from smigc import status as codes
from smigc.f16 import control_derivatives as derivatives
from smigc.f16 import kernels
from smigc.f16.model import stevens_lewis_xdot
from smigc.f16.tables import packed_tables
from smigc.laws import DIAG_SIZE, LawError, LawOutput
from smigc.laws import context as cc
from smigc.laws import ppg_di as pd
from smigc.laws.observation import BF, OBS
from smigc.scenario import load_scenario
from smigc.sim import pack

T = packed_tables("textbook")
G = 32.17  # ft/s^2, the model's gravity
MASS_SLUG = 1.0 / 1.57e-3


def states_along(times, controller="ppg-di"):
    return _states_along(times, controller)


def generic_states(n, seed):
    """Random flight states and target geometries (demands from gentle to saturating)."""
    packed = pack(load_scenario("paper"), "ppg-di")
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        S = packed.state.copy()
        S[0] = rng.uniform(400.0, 750.0)
        S[1] = math.radians(rng.uniform(0.0, 12.0))
        S[2] = math.radians(rng.uniform(-5.0, 5.0))
        S[3] = math.radians(rng.uniform(-60.0, 60.0))
        S[4] = math.radians(rng.uniform(-15.0, 25.0))
        S[5] = math.radians(rng.uniform(-180.0, 180.0))
        S[6:9] = np.radians(rng.uniform(-20.0, 20.0, 3))
        S[11] = rng.uniform(1000.0, 15000.0)
        S[E.ST.surfaces : E.ST.surfaces + 3] = rng.uniform(-8.0, 8.0, 3)
        dist = math.exp(rng.uniform(math.log(500.0), math.log(20000.0)))
        direction = rng.normal(size=3)
        direction[0] += 1.5 * math.cos(S[5])
        direction[1] += 1.5 * math.sin(S[5])
        direction /= np.linalg.norm(direction)
        S[E.ST.target_north_ft] = S[9] + dist * direction[0]
        S[E.ST.target_east_ft] = S[10] + dist * direction[1]
        S[E.ST.target_altitude_ft] = S[11] - 0.5 * dist * direction[2]
        S[E.ST.target_heading_rad] = rng.uniform(-math.pi, math.pi)
        out.append((S, rng.uniform(0.1, 0.9), packed.params))
    return out


@pytest.fixture(scope="module")
def samples():
    return states_along([0.0, 0.5, 2.0, 5.0, 12.0, 25.0, 40.0]) + generic_states(40, seed=21)


def observe(S, throttle, P):
    """(obs, B_f as a 3x3 copy, xd) of an engine state."""
    obs, xd = cc.observe(
        S, throttle, P[E.PAR.target_speed_fps], P[E.PAR.target_flight_path_rad], P[E.PAR.xcg], T, step_s=P[E.PAR.dt_s]
    )
    return obs, obs[BF : BF + 9].reshape(3, 3).copy(), xd


def run_law(law, ctx):
    """(surface commands, (alpha_c rad, alpha_c deg, mu_c rad)) of one step; the step must succeed.

    The law reports its alpha and bank commands in degrees; ``alpha_c deg`` is kept as
    reported, to compare it with the limits (also degrees) without a round trip.
    """
    state = law.initial_state()
    out, new_state = law.step_once(ctx, state, T)
    assert isinstance(out, LawOutput)
    assert out.status == codes.OK
    assert tuple(out.diagnostics) == ("alpha_cmd_deg", "bank_cmd_deg")
    assert state.shape == new_state.shape == (0,)  # memoryless
    u = np.array([out.aileron_deg, out.elevator_deg, out.rudder_deg])
    a_deg, mu_deg = out.diagnostics["alpha_cmd_deg"], out.diagnostics["bank_cmd_deg"]
    return u, (math.radians(a_deg), a_deg, math.radians(mu_deg))


def demands(ctx, nav):
    """Pure pursuit rates and the outer inversion of eqs (9)-(10), from the observation."""
    R, V, gamma = ctx[OBS.range_ft], ctx[OBS.speed_fps], ctx[OBS.gamma_rad]
    s1, s2 = -ctx[OBS.los_z_ft] / R, ctx[OBS.los_y_ft] / R
    gdot_c = nav * V / R * s1
    ldot_cg_c = nav * V / R * s2
    vert = V * gdot_c + G * math.cos(gamma)
    horiz = V * ldot_cg_c
    return math.atan2(horiz, vert), MASS_SLUG * math.hypot(vert, horiz)


def normal_force(S, alpha, ctx):
    """qbar S C_L(alpha) + F_T sin(alpha), C_L = -CZ cos(alpha) + CX sin(alpha) from the tables."""
    vt, beta = S[0], S[2]
    el, ail, rdr = S[E.ST.surfaces : E.ST.surfaces + 3]
    rho = 2.377e-3 * (1.0 - 0.703e-5 * S[11]) ** 4.14
    qs = 0.5 * rho * vt * vt * 300.0
    cx, _, cz, _, _, _ = kernels.aero_coefficients(vt, alpha, beta, S[6], S[7], S[8], el, ail, rdr, 0.35, T)
    return qs * (-cz * math.cos(alpha) + cx * math.sin(alpha)) + ctx[OBS.thrust_lbf] * math.sin(alpha)


def elevator_cell(el):
    """Cell of the C_m table in elevator (breakpoints -24..24 deg by 12, edges extrapolated)."""
    return min(max(math.floor((el + 24.0) / 12.0), 0), 3)


def b_s(alpha, beta):
    ca, sa, tb, cb = math.cos(alpha), math.sin(alpha), math.tan(beta), math.cos(beta)
    return np.array([[-ca * tb, 1.0, -sa * tb], [sa, 0.0, -ca], [ca / cb, 0.0, sa / cb]])


LAWS = [
    PPGDI(),
    PPGDI(navigation_constant=3.5, slow_gains_rps=(1.0, 2.5, 4.0), fast_gains_rps=(7.0, 13.0, 17.0)),
    PPGDI(
        navigation_constant=0.7,
        slow_gains_rps=(3.0, 0.5, 1.5),
        fast_gains_rps=(20.0, 6.0, 9.0),
        alpha_cmd_limits_deg=(-2.0, 15.0),
    ),
]


@pytest.mark.parametrize("law", LAWS)
def test_alpha_command_solves_the_normal_force_equation(samples, law):
    lo_deg, hi_deg = law.alpha_cmd_limits_deg
    tol_deg = 1e-12  # the limits reach the report through radians and back
    inside = at_limit = 0
    for S, thr, P in samples:
        ctx, _, _ = observe(S, thr, P)
        _, (alpha_c, alpha_deg, _) = run_law(law, ctx)
        _, fn_req = demands(ctx, law.navigation_constant)
        assert lo_deg - tol_deg <= alpha_deg <= hi_deg + tol_deg
        if lo_deg + tol_deg < alpha_deg < hi_deg - tol_deg:
            inside += 1
            assert normal_force(S, alpha_c, ctx) == pytest.approx(fn_req, rel=1e-10)
        else:
            at_limit += 1
            f = normal_force(S, alpha_c, ctx) - fn_req
            # the request is out of reach in the direction of the limit taken
            assert (f < 0.0) if alpha_deg > hi_deg - tol_deg else (f > 0.0)
    assert inside >= 10
    assert at_limit >= 1


@pytest.mark.parametrize("law", LAWS)
def test_alpha_for_normal_force_solves_within_its_limits(samples, law):
    """The compiled Newton solve on its own: inside the limits it solves the equation, else it clips."""
    lo, hi = (math.radians(v) for v in law.alpha_cmd_limits_deg)
    for S, thr, P in samples[:12]:
        ctx, _, _ = observe(S, thr, P)
        qs, ft = ctx[OBS.qbar_area_lbf], ctx[OBS.thrust_lbf]
        for target_alpha in (lo + 0.3 * (hi - lo), lo + 0.7 * (hi - lo)):
            fn_req = normal_force(S, target_alpha, ctx)
            a = pd.alpha_for_normal_force(ctx, fn_req, lo, hi, T)
            assert lo <= a <= hi
            assert normal_force(S, a, ctx) == pytest.approx(fn_req, rel=1e-10, abs=1e-9 * (qs + ft))
        assert pd.alpha_for_normal_force(ctx, normal_force(S, hi, ctx) + 0.5 * qs, lo, hi, T) == hi
        assert pd.alpha_for_normal_force(ctx, normal_force(S, lo, ctx) - 0.5 * qs, lo, hi, T) == lo


@pytest.mark.parametrize("law", LAWS)
def test_bank_command_is_atan2_of_the_required_accelerations(samples, law):
    for S, thr, P in samples:
        ctx, _, _ = observe(S, thr, P)
        _, (_, _, mu_c) = run_law(law, ctx)
        mu_ref, _ = demands(ctx, law.navigation_constant)
        assert mu_c == pytest.approx(mu_ref, abs=1e-12)


@pytest.mark.parametrize("law", LAWS)
def test_fast_loop_inversion_reproduces_kf_times_rate_error(samples, law):
    """Applying the commanded surfaces to the model gives omega_dot = K_f (omega_c - omega),
    with omega_c = B_s^-1 [K_s (alpha_c - alpha, -beta, wrap(mu_c - mu)) - d_s] (beta_c = 0)."""
    ks, kf = np.array(law.slow_gains_rps), np.array(law.fast_gains_rps)
    checked = 0
    for S, thr, P in samples:
        S = S.copy()
        for _ in range(4):  # move the elevator to (nearly) its command: C_m is piecewise linear in it
            ctx, _, _ = observe(S, thr, P)
            u, (alpha_c, _, mu_c) = run_law(law, ctx)
            if elevator_cell(u[1]) == elevator_cell(S[E.ST.surfaces_elevator_deg]):
                break
            S[E.ST.surfaces_elevator_deg] = min(max(u[1], -24.0), 24.0)
        else:
            continue
        checked += 1
        alpha, beta = ctx[OBS.alpha_rad], ctx[OBS.beta_rad]
        omega = np.array([ctx[OBS.p_rps], ctx[OBS.q_rps], ctx[OBS.r_rps]])
        Bs = b_s(alpha, beta)
        d_s = np.array([ctx[OBS.alpha_dot_rps], ctx[OBS.beta_dot_rps], ctx[OBS.bank_dot_rps]]) - Bs @ omega
        err = np.array([alpha_c - alpha, -beta, math.remainder(mu_c - ctx[OBS.bank_rad], 2.0 * math.pi)])
        omega_c = np.linalg.solve(Bs, ks * err - d_s)
        xd_new = stevens_lewis_xdot(S[:13].copy(), [thr, u[1], u[0], u[2]], xcg=P[E.PAR.xcg])
        expected = kf * (omega_c - omega)
        np.testing.assert_allclose(xd_new[6:9], expected, rtol=0, atol=1e-9 * (1.0 + np.abs(expected).max()))
    assert checked >= 20


def test_bank_error_is_wrapped():
    """A bank command across +-180 deg from the bank angle asks for the short way round."""
    [(S, thr, P)] = states_along([0.0])
    S = S.copy()
    S[3] = math.radians(179.0)  # inverted, nearly; the pursuit asks for a bank near -180 - ...
    S[E.ST.target_east_ft] = S[10] - 2000.0  # target to the left and below
    S[E.ST.target_altitude_ft] = S[11] - 500.0
    ctx, Bf, _ = observe(S, thr, P)
    law = PPGDI()
    _, (_, _, mu_c) = run_law(law, ctx)
    raw = mu_c - ctx[OBS.bank_rad]
    assert abs(raw) > math.pi  # the unwrapped error would be the long way round
    wrapped = math.remainder(raw, 2.0 * math.pi)
    omega = np.array([ctx[OBS.p_rps], ctx[OBS.q_rps], ctx[OBS.r_rps]])
    Bs = b_s(ctx[OBS.alpha_rad], ctx[OBS.beta_rad])
    d_s = np.array([ctx[OBS.alpha_dot_rps], ctx[OBS.beta_dot_rps], ctx[OBS.bank_dot_rps]]) - Bs @ omega
    err = np.array([0.0, -ctx[OBS.beta_rad], wrapped])
    _, (alpha_c, _, _) = run_law(law, ctx)
    err[0] = alpha_c - ctx[OBS.alpha_rad]
    omega_c = np.linalg.solve(Bs, 2.0 * err - d_s)
    u, _ = run_law(law, ctx)
    df = np.array([ctx[OBS.p_dot_rps2], ctx[OBS.q_dot_rps2], ctx[OBS.r_dot_rps2]]) - Bf @ np.array(
        [ctx[OBS.aileron_deg], ctx[OBS.elevator_deg], ctx[OBS.rudder_deg]]
    )
    np.testing.assert_allclose(Bf @ u + df, 10.0 * (omega_c - omega), rtol=1e-9, atol=1e-9)


def test_compiled_step_matches_step_once(samples):
    """The law interface's compiled step (what the engine calls): same command, obs untouched."""
    law = LAWS[1]
    params = law.pack()
    lo, hi = law.alpha_cmd_limits_deg
    np.testing.assert_array_equal(params, [3.5, 1.0, 2.5, 4.0, 7.0, 13.0, 17.0, math.radians(lo), math.radians(hi)])
    for S, thr, P in samples[:6]:
        ctx, _, _ = observe(S, thr, P)
        out, _ = law.step_once(ctx, None, T)
        obs, state = ctx.copy(), law.initial_state()
        cmd, diag = np.full(3, np.nan), np.full(DIAG_SIZE, np.nan)
        assert pd.ppg_di_step(obs, params, state, T, cmd, diag) == codes.OK == out.status
        np.testing.assert_array_equal(obs, ctx)
        np.testing.assert_array_equal(cmd, [out.aileron_deg, out.elevator_deg, out.rudder_deg])
        np.testing.assert_array_equal(diag[:2], [out.diagnostics["alpha_cmd_deg"], out.diagnostics["bank_cmd_deg"]])
        assert np.all(np.isnan(diag[2:]))


def test_singular_inversion_is_reported():
    """A B_f without roll authority cannot be inverted: the step reports SINGULAR instead of raising."""
    [(S, thr, P)] = states_along([0.0])
    ctx, Bf, _ = observe(S, thr, P)
    bad = ctx.copy()
    bad[BF : BF + 3] = 0.0  # the p row of B_f
    out, _ = PPGDI().step_once(bad, None, T)
    assert out.status == codes.SINGULAR == 5
    out, _ = PPGDI().step_once(ctx, None, T)
    assert out.status == codes.OK


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"navigation_constant": 0.0}, "navigation_constant"),
        ({"navigation_constant": float("nan")}, "navigation_constant"),
        ({"slow_gains_rps": (1.0, -1.0, 1.0)}, "slow_gains_rps"),
        ({"fast_gains_rps": (1.0, 1.0)}, "fast_gains_rps"),
        ({"fast_gains_rps": (1.0, float("inf"), 1.0)}, "fast_gains_rps"),
        ({"alpha_cmd_limits_deg": (10.0, -5.0)}, "alpha_cmd_limits_deg"),
    ],
)
def test_ppg_di_rejects_bad_parameters(kwargs, field):
    with pytest.raises(LawError, match=rf"^controller\.ppg-di\b.*\b{field}\b"):
        PPGDI(**kwargs)


def test_ppg_di_rejects_unknown_parameters():
    with pytest.raises(LawError, match=r"^controller\.ppg-di\.navigation_const\b.*unknown"):
        PPGDI(navigation_const=2.0)


def _newton_afresh(ctx, fn_req, lo, hi):
    """alpha_for_normal_force as it was before it took its first iterate's cos, sin and
    lift-curve slope from the observation: every iterate evaluated (the reference)."""
    qs, ft = ctx[OBS.qbar_area_lbf], ctx[OBS.thrust_lbf]
    vt, beta, q, el = ctx[OBS.speed_fps], ctx[OBS.beta_rad], ctx[OBS.q_rps], ctx[OBS.elevator_deg]
    a = min(max(ctx[OBS.alpha_rad], lo), hi)
    for _ in range(8):
        sa, ca = kernels.sincos(a)  # the state's sine and cosine function
        f = qs * derivatives.lift_coefficient_trig(vt, a, beta, q, el, T, ca, sa) + ft * sa - fn_req
        df = qs * derivatives.lift_curve_slope_trig(vt, a, beta, q, el, T, ca, sa) + ft * ca
        if not df > 1e-9:
            break
        a_new = min(max(a - f / df, lo), hi)
        if abs(a_new - a) < pd.NEWTON_DONE_RAD:
            return a_new
        a = a_new
    return a


@pytest.mark.parametrize("law", LAWS)
def test_newton_first_iterate_from_the_observation_is_bit_identical(samples, law):
    """The first Newton iterate reuses the observation's cos, sin and lift-curve slope at the
    observed alpha; the solve must equal, bit for bit, the one that evaluates them afresh, at
    demands that converge inside the limits and at ones that clip (where the start is clipped
    too, and nothing may be reused)."""
    lo0, hi = (math.radians(v) for v in law.alpha_cmd_limits_deg)
    reused = 0
    for S, thr, P in samples:
        ctx, _, _ = observe(S, thr, P)
        assert ctx[OBS.lift_slope_per_rad] == derivatives.lift_curve_slope_trig(
            ctx[OBS.speed_fps], ctx[OBS.alpha_rad], ctx[OBS.beta_rad], ctx[OBS.q_rps], ctx[OBS.elevator_deg], T,
            *kernels.sincos(ctx[OBS.alpha_rad])[::-1],
        )  # fmt: skip
        # the law's limits, and a lower limit above the observed alpha (the start is clipped)
        for lo in (lo0, ctx[OBS.alpha_rad] + 0.01):
            reused += lo <= ctx[OBS.alpha_rad] <= hi
            for target_alpha in (lo + 0.2 * (hi - lo), ctx[OBS.alpha_rad] + 0.01, lo + 0.9 * (hi - lo), hi + 0.1):
                fn_req = normal_force(S, min(max(target_alpha, lo), hi), ctx) + (
                    0.5 * ctx[OBS.qbar_area_lbf] if target_alpha > hi else 0.0
                )
                assert pd.alpha_for_normal_force(ctx, fn_req, lo, hi, T) == _newton_afresh(ctx, fn_req, lo, hi)
    assert reused >= 10
