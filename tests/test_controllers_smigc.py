"""SMIGC (method.md eqs 17-30) recomputed independently from the observation.

sigma, G_s, B_s and the time derivative of g_s are rebuilt here from the observation vector
of ``smigc.laws.context.observe``; the command of ``SMIGC.step_once`` is then applied to the
model itself (``stevens_lewis_xdot`` with the surfaces at the command, no actuators), and
the resulting sigma-dot (without the neglected d5 term) must be the reaching law
-eta * tanh(omega_n sigma / sigma_max) to near machine precision.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from engagement_states import states_along
from smigc import SMIGC
from smigc import engine as E
from smigc import status as codes
from smigc.f16.model import stevens_lewis_xdot
from smigc.f16.tables import packed_tables
from smigc.laws import DIAG_SIZE, LawError, LawOutput
from smigc.laws import context as cc
from smigc.laws import smigc as sm
from smigc.laws.observation import BF, OBS
from smigc.scenario import load_scenario
from smigc.sim import pack

T = packed_tables("textbook")
ZETA = math.sqrt(2.0) / 2.0
MASS_SLUG = 1.0 / 1.57e-3  # Stevens & Lewis: 1/m = 1.57e-3 per slug


# ---------------------------------------------------------------------------------------
# States
# ---------------------------------------------------------------------------------------
def generic_states(n, seed):
    packed = pack(load_scenario("paper"))
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        S = packed.state.copy()
        S[0] = rng.uniform(400.0, 700.0)
        S[1] = math.radians(rng.uniform(-2.0, 20.0))
        S[2] = math.radians(rng.uniform(-8.0, 8.0))
        S[3] = math.radians(rng.uniform(-70.0, 70.0))
        S[4] = math.radians(rng.uniform(-20.0, 30.0))
        S[5] = math.radians(rng.uniform(-180.0, 180.0))
        S[6:9] = np.radians(rng.uniform(-30.0, 30.0, 3))
        S[11] = rng.uniform(1000.0, 15000.0)
        S[E.ST.surfaces : E.ST.surfaces + 3] = rng.uniform(-10.0, 10.0, 3)
        # target ahead of the chaser's velocity (a = -x_R/R < 0, G_s regular)
        v_dir = np.array([math.cos(S[5]), math.sin(S[5])])
        ahead = rng.uniform(2000.0, 8000.0)
        side = rng.uniform(-3000.0, 3000.0)
        S[E.ST.target_north_ft] = S[9] + ahead * v_dir[0] - side * v_dir[1]
        S[E.ST.target_east_ft] = S[10] + ahead * v_dir[1] + side * v_dir[0]
        S[E.ST.target_altitude_ft] = S[11] + rng.uniform(-1500.0, 1500.0)
        S[E.ST.target_heading_rad] = S[5] + math.radians(rng.uniform(-40.0, 40.0))
        P = packed.params.copy()
        P[E.PAR.target_speed_fps] = rng.uniform(350.0, 600.0)
        P[E.PAR.target_flight_path_rad] = math.radians(rng.uniform(-10.0, 10.0))
        out.append((S, rng.uniform(0.1, 0.9), P))
    return out


@pytest.fixture(scope="module")
def samples():
    return states_along([0.0, 0.2, 0.6, 1.0, 1.6, 2.4, 3.5, 6.0, 15.0, 60.0]) + generic_states(15, seed=11)


def observe(S, throttle, P):
    """(obs, B_f as a 3x3 copy, xd) of an engine state."""
    obs, xd = cc.observe(
        S, throttle, P[E.PAR.target_speed_fps], P[E.PAR.target_flight_path_rad], P[E.PAR.xcg], T, step_s=P[E.PAR.dt_s]
    )
    return obs, obs[BF : BF + 9].reshape(3, 3).copy(), xd


# ---------------------------------------------------------------------------------------
# Independent transcription of method.md
# ---------------------------------------------------------------------------------------
def b_s(alpha, beta):
    ca, sa, tb, cb = math.cos(alpha), math.sin(alpha), math.tan(beta), math.cos(beta)
    return np.array([[-ca * tb, 1.0, -sa * tb], [sa, 0.0, -ca], [ca / cb, 0.0, sa / cb]])


def surfaces(ctx, omega_n):
    """sigma, G_s and g_s-dot of method.md from the observation."""
    R, V = ctx[OBS.range_ft], ctx[OBS.speed_fps]
    xr, yr, zr = ctx[OBS.los_x_ft], ctx[OBS.los_y_ft], ctx[OBS.los_z_ft]
    vtx, vty, vtz = ctx[OBS.target_vx_fps], ctx[OBS.target_vy_fps], ctx[OBS.target_vz_fps]
    gamma, mu, alpha, beta = ctx[OBS.gamma_rad], ctx[OBS.bank_rad], ctx[OBS.alpha_rad], ctx[OBS.beta_rad]
    lam_dot = ctx[OBS.heading_dot_cos_gamma_rps] / math.cos(gamma)
    a = -xr / R
    K = xr * (vtx - V) + yr * vty + zr * vtz
    s = np.array([-zr / R, yr / R])
    b1 = -yr * lam_dot * math.sin(gamma) / R - vtz / R + zr * K / R**3
    b2 = -zr * lam_dot * math.sin(gamma) / R + vty / R - yr * K / R**3
    sp = np.array([a * ctx[OBS.gamma_dot_rps] + b1, a * ctx[OBS.heading_dot_cos_gamma_rps] + b2])
    ft = ctx[OBS.thrust_lbf]
    fn = ctx[OBS.lift_lbf] + ft * math.sin(alpha)
    fa = ctx[OBS.qbar_area_lbf] * ctx[OBS.lift_slope_per_rad] + ft * math.cos(alpha)
    mv = MASS_SLUG * V
    c11, c12 = fa * math.cos(mu) / mv, -fn * math.sin(mu) / mv
    c21, c22 = fa * math.sin(mu) / mv, fn * math.cos(mu) / mv
    Gs = np.array([[a * c11, 0.0, a * c12], [a * c21, 0.0, a * c22], [0.0, 1.0, 0.0]])
    rates = np.array([ctx[OBS.alpha_dot_rps], ctx[OBS.beta_dot_rps], ctx[OBS.bank_dot_rps]])
    spp = (Gs @ rates)[:2]
    tz, w2 = 2.0 * ZETA * omega_n, omega_n**2
    sigma = np.array([spp[0] + tz * sp[0] + w2 * s[0], spp[1] + tz * sp[1] + w2 * s[1], rates[1] + tz * beta])
    gsdot = np.array([tz * spp[0] + w2 * sp[0], tz * spp[1] + w2 * sp[1], tz * rates[1]])
    return sigma, Gs, gsdot


def elevator_cell(el):
    """Index of the elevator cell of the C_m table (breakpoints -24..24 by 12, edges extrapolated)."""
    return min(max(int(math.floor((el + 24.0) / 12.0)), 0), 3)


SIGMAS = ("sigma1", "sigma2", "sigma3")


def command(law, ctx, state=None):
    """(surface commands, sigma, new state) of one step; the step must succeed."""
    out, new_state = law.step_once(ctx, state if state is not None else law.initial_state(), T)
    assert isinstance(out, LawOutput)
    assert out.status == codes.OK
    assert tuple(out.diagnostics) == SIGMAS
    return (
        np.array([out.aileron_deg, out.elevator_deg, out.rudder_deg]),
        np.array([out.diagnostics[n] for n in SIGMAS]),
        new_state,
    )


def with_bf(ctx, Bf):
    """A copy of the observation carrying another B_f."""
    out = ctx.copy()
    out[BF : BF + 9] = np.asarray(Bf, dtype=float).ravel()
    return out


# ---------------------------------------------------------------------------------------
# sigma
# ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("omega_n", [math.pi / 3.0, 0.4, 1.9])
def test_sigma_third_row_is_beta_dot_plus_2_zeta_omega_beta(samples, omega_n):
    law = SMIGC(omega_n_rps=omega_n)
    for S, thr, P in samples:
        ctx, _, xd = observe(S, thr, P)
        _, sigma, _ = command(law, ctx)
        expected = xd[2] + 2.0 * ZETA * omega_n * S[2]
        assert sigma[2] == pytest.approx(expected, rel=1e-12, abs=1e-15)


@pytest.mark.parametrize("omega_n", [math.pi / 3.0, 0.4, 1.9])
def test_sigma_matches_independent_transcription(samples, omega_n):
    law = SMIGC(omega_n_rps=omega_n)
    for S, thr, P in samples:
        ctx, _, _ = observe(S, thr, P)
        _, sigma, _ = command(law, ctx)
        expected, _, _ = surfaces(ctx, omega_n)
        np.testing.assert_allclose(sigma, expected, rtol=1e-10, atol=1e-13 * max(1.0, np.abs(expected).max()))


@pytest.mark.parametrize("omega_n", [math.pi / 3.0, 0.4, 1.9])
def test_sliding_variables_match_independent_transcription(samples, omega_n):
    """The compiled helper's sigma, G_s and g_s-dot (eqs 17-18), and its s, s' (eqs 7-8)."""
    for S, thr, P in samples:
        ctx, _, _ = observe(S, thr, P)
        sigma, gdot, Gs = np.full(3, np.nan), np.full(3, np.nan), np.full((3, 3), np.nan)
        s1, s2, s1p, s2p = sm.sliding_variables(ctx, omega_n, ZETA, sigma, gdot, Gs)
        sigma_ref, Gs_ref, gdot_ref = surfaces(ctx, omega_n)
        np.testing.assert_allclose(sigma, sigma_ref, rtol=1e-10, atol=1e-13 * max(1.0, np.abs(sigma_ref).max()))
        np.testing.assert_allclose(gdot, gdot_ref, rtol=1e-10, atol=1e-13 * max(1.0, np.abs(gdot_ref).max()))
        np.testing.assert_allclose(Gs, Gs_ref, rtol=1e-12, atol=1e-15)
        R = ctx[OBS.range_ft]
        assert (s1, s2) == pytest.approx((-ctx[OBS.los_z_ft] / R, ctx[OBS.los_y_ft] / R), rel=1e-14, abs=1e-16)
        # s' from sigma's first rows: sigma_i = s_i'' + 2 zeta omega_n s_i' + omega_n^2 s_i
        spp = Gs_ref[:2] @ np.array([ctx[OBS.alpha_dot_rps], ctx[OBS.beta_dot_rps], ctx[OBS.bank_dot_rps]])
        sp_ref = (sigma_ref[:2] - spp - omega_n**2 * np.array([s1, s2])) / (2.0 * ZETA * omega_n)
        np.testing.assert_allclose([s1p, s2p], sp_ref, rtol=1e-8, atol=1e-12 * max(1.0, np.abs(sigma_ref).max()))


def test_sigma_max_is_fixed_at_the_first_step(samples):
    law = SMIGC()
    S, thr, P = samples[3]
    ctx, _, _ = observe(S, thr, P)
    st0 = law.initial_state()
    assert st0.shape == (4,)
    assert st0[3] == 0.0  # not initialised yet
    _, sigma, st1 = command(law, ctx, st0)
    assert st1[3] == 1.0  # initialised
    np.testing.assert_array_equal(st1[:3], np.maximum(np.abs(sigma), 0.05))
    S2, thr2, P2 = samples[5]
    ctx2, _, _ = observe(S2, thr2, P2)
    _, sigma2, st2 = command(law, ctx2, st1)
    assert np.any(np.maximum(np.abs(sigma2), 0.05) != st1[:3])  # a re-initialisation would show
    np.testing.assert_array_equal(st2, st1)


def test_initial_sigma_at_trim_has_zero_third_row():
    """At the trimmed initial condition beta = beta_dot = 0, so sigma_3(0) = 0 and the floor applies."""
    [(S, thr, P)] = states_along([0.0])
    ctx, _, _ = observe(S, thr, P)
    _, sigma, state = command(SMIGC(), ctx)
    assert abs(sigma[2]) < 1e-9
    assert state[2] == 0.05
    assert abs(sigma[0]) > 0.05 and abs(sigma[1]) > 0.05


def test_compiled_step_matches_step_once_and_updates_its_state_in_place(samples):
    """The law interface's compiled step (what the engine calls) against ``step_once``."""
    law = SMIGC(omega_n_rps=0.9, k_per_s=12.0, sigma_floor=0.1)
    params = law.pack()
    np.testing.assert_array_equal(params, [0.9, 12.0, ZETA, 0.1, 1.0])
    np.testing.assert_array_equal(SMIGC(full_jacobian=False).pack()[4], 0.0)
    state = law.initial_state()
    for S, thr, P in samples[:6]:
        ctx, _, _ = observe(S, thr, P)
        out, expected_state = law.step_once(ctx, state, T)
        obs = ctx.copy()
        cmd, diag = np.full(3, np.nan), np.full(DIAG_SIZE, np.nan)
        code = sm.smigc_step(obs, params, state, T, cmd, diag)
        assert code == codes.OK == out.status
        np.testing.assert_array_equal(obs, ctx)  # the observation is read only
        np.testing.assert_array_equal(cmd, [out.aileron_deg, out.elevator_deg, out.rudder_deg])
        np.testing.assert_array_equal(diag[:3], [out.diagnostics[n] for n in SIGMAS])
        assert np.all(np.isnan(diag[3:]))  # only its three channels are written
        np.testing.assert_array_equal(state, expected_state)  # updated in place


# ---------------------------------------------------------------------------------------
# The closed loop of sigma on the model
# ---------------------------------------------------------------------------------------
def _same_cell_states(samples, law, given_sigma_max):
    """States whose elevator command lies in the elevator cell of the current position.

    Generic states are moved to (nearly) their own command by a few fixed-point passes, so
    that omega_dot is exactly affine between the position and the command. With
    ``given_sigma_max`` each case gets an initialized law state with a random sigma_max.
    """
    rng = np.random.default_rng(5)
    out = []
    for S, thr, P in samples:
        state = None
        if given_sigma_max:
            state = np.array([*rng.uniform(0.05, 3.0, 3), 1.0])
        S = S.copy()
        for _ in range(4):
            ctx, _, _ = observe(S, thr, P)
            u, _, _ = command(law, ctx, state)
            if elevator_cell(u[1]) == elevator_cell(S[E.ST.surfaces_elevator_deg]):
                out.append((S.copy(), thr, P, ctx, state))
                break
            S[E.ST.surfaces_elevator_deg] = min(max(u[1], -24.0), 24.0)
    return out


@pytest.mark.parametrize(
    "law", [SMIGC(), SMIGC(omega_n_rps=0.8, k_per_s=7.0), SMIGC(omega_n_rps=1.3, k_per_s=35.0, sigma_floor=0.2)]
)
@pytest.mark.parametrize("given_sigma_max", [False, True])
def test_command_makes_sigma_dot_the_reaching_law(samples, law, given_sigma_max):
    cases = _same_cell_states(samples, law, given_sigma_max)
    assert len(cases) >= 15
    for S, thr, P, ctx, state in cases:
        u, _, new_state = command(law, ctx, state)
        assert elevator_cell(u[1]) == elevator_cell(S[E.ST.surfaces_elevator_deg])
        x = S[:13].copy()
        xd_new = stevens_lewis_xdot(x, [thr, u[1], u[0], u[2]], xcg=P[E.PAR.xcg])
        sigma_ref, Gs, gsdot = surfaces(ctx, law.omega_n_rps)
        sigma_dot = Gs @ b_s(ctx[OBS.alpha_rad], ctx[OBS.beta_rad]) @ xd_new[6:9] + gsdot
        assert new_state.shape == (4,) and new_state[3] == 1.0
        smax = new_state[:3].copy()
        if given_sigma_max:
            np.testing.assert_array_equal(new_state, state)
        else:
            np.testing.assert_allclose(smax, np.maximum(np.abs(sigma_ref), law.sigma_floor), rtol=1e-10)
        reaching = -law.k_per_s * smax * np.tanh(law.omega_n_rps * sigma_ref / smax)
        scale = max(np.abs(reaching).max(), np.abs(gsdot).max(), 1e-3)
        np.testing.assert_allclose(sigma_dot, reaching, rtol=0, atol=1e-9 * scale)


def test_reaching_law_is_exercised_in_both_regimes(samples):
    """Saturated (|omega_n sigma / sigma_max| > 1) and linear cases both occur above."""
    law = SMIGC()
    ratios = []
    state = None
    for S, thr, P in samples[:10]:
        ctx, _, _ = observe(S, thr, P)
        _, sigma, state = command(law, ctx, state)
        ratios.extend(np.abs(law.omega_n_rps * sigma / state[:3]))
    assert max(ratios) > 0.9
    assert min(ratios) < 0.05


# ---------------------------------------------------------------------------------------
# B_f
# ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("xcg", [0.35, 0.30, 0.38])
def test_bf_makes_omega_dot_exactly_linear_in_aileron_and_rudder(samples, xcg):
    for S, thr, P in samples:
        P = P.copy()
        P[E.PAR.xcg] = xcg
        x = S[:13].copy()
        el, ail, rdr = S[E.ST.surfaces : E.ST.surfaces + 3]
        _, Bf, xd = observe(S, thr, P)
        for d_ail, d_rdr in ((7.0, 0.0), (0.0, -11.0), (-15.0, 20.0), (30.0, 45.0)):
            xd2 = stevens_lewis_xdot(x, [thr, el, ail + d_ail, rdr + d_rdr], xcg=xcg)
            pred = xd[6:9] + Bf[:, 0] * d_ail + Bf[:, 2] * d_rdr
            np.testing.assert_allclose(xd2[6:9], pred, rtol=0, atol=1e-11 * (1.0 + np.abs(xd2[6:9]).max()))
        # elevator: piecewise linear, exact inside the current cell
        lo = -24.0 + 12.0 * elevator_cell(el)
        for el2 in (lo + 0.5, lo + 11.5):
            if elevator_cell(el2) != elevator_cell(el):
                continue
            xd2 = stevens_lewis_xdot(x, [thr, el2, ail, rdr], xcg=xcg)
            pred = xd[6:9] + Bf[:, 1] * (el2 - el)
            np.testing.assert_allclose(xd2[6:9], pred, rtol=0, atol=1e-11 * (1.0 + np.abs(xd2[6:9]).max()))


def test_bf_layout_in_the_observation_is_row_major_rates_by_surfaces():
    """obs[bf_<rate>_<surface>] is B_f[rate, surface], starting at BF."""
    assert BF == OBS.bf_p_aileron
    for i, rate in enumerate(("p", "q", "r")):
        for j, surface in enumerate(("aileron", "elevator", "rudder")):
            assert OBS[f"bf_{rate}_{surface}"] == BF + 3 * i + j


def test_bf_structure_and_model_signs(samples):
    """Elevator moves only q; positive aileron rolls left, rudder yaws left, elevator pitches down."""
    for S, thr, P in samples:
        _, Bf, _ = observe(S, thr, P)
        assert Bf[1, 0] == 0.0 and Bf[1, 2] == 0.0
        assert Bf[0, 1] == 0.0 and Bf[2, 1] == 0.0
        assert Bf[0, 0] < 0.0
        assert Bf[1, 1] < 0.0
        assert Bf[2, 2] < 0.0


def test_paper_bf_option_differs_from_full_jacobian(samples):
    S, thr, P = samples[2]
    ctx, Bf, _ = observe(S, thr, P)
    u_full, _, _ = command(SMIGC(), ctx)
    u_paper, _, _ = command(SMIGC(full_jacobian=False), ctx)
    # the paper's B_f drops the cross-control derivatives: a different command
    assert np.abs(u_full - u_paper).max() > 1e-3
    # ... and the same as the full law handed the paper's B_f (tests/test_law_paper_bf.py
    # checks that matrix against I^-1 computed independently)
    paper = Bf.copy()
    sm.paper_control_jacobian(paper)
    assert paper[0, 2] != 0.0 and paper[2, 0] != 0.0  # the I_xz coupling is kept
    u_paper2, _, _ = command(SMIGC(), with_bf(ctx, paper))
    np.testing.assert_allclose(u_paper, u_paper2, rtol=1e-12, atol=1e-12)


# ---------------------------------------------------------------------------------------
# Where the law is undefined: it reports a status instead of a command
# ---------------------------------------------------------------------------------------
def _initial_with_target(north_ft=None, alt_ft=None):
    [(S, thr, P)] = states_along([0.0])
    S = S.copy()
    if north_ft is not None:
        S[E.ST.target_north_ft] = S[9] + north_ft
    if alt_ft is not None:
        S[E.ST.target_altitude_ft] = S[11] + alt_ft
    return S, thr, P


@pytest.mark.parametrize("law", [SMIGC(), SMIGC(full_jacobian=False)])
def test_target_abeam_is_refused(law):
    """Target exactly abeam: a = -x_R/R = 0, G_s has zero rows, the step refuses."""
    S, thr, P = _initial_with_target(north_ft=0.0, alt_ft=0.0)  # due east of the chaser, level
    ctx, _, _ = observe(S, thr, P)
    assert abs(ctx[OBS.los_x_ft]) < 1e-9 * ctx[OBS.range_ft]
    state = law.initial_state()
    out, new_state = law.step_once(ctx, state, T)
    assert out.status == codes.TARGET_ABEAM == 9
    np.testing.assert_array_equal(state, law.initial_state())  # untouched
    assert new_state.shape == state.shape


@pytest.mark.parametrize(
    "cos_los, expected",
    [
        (0.3, codes.OK),
        (0.051, codes.OK),
        (0.049, codes.TARGET_ABEAM),
        (0.0, codes.TARGET_ABEAM),
        (-0.5, codes.TARGET_ABEAM),
        (-1.0, codes.TARGET_ABEAM),
    ],
)
def test_target_abeam_threshold_is_x_r_below_0_05_range(cos_los, expected):
    """SMIGC is defined while x_R >= 0.05 R (LOS error below about 87 deg), behind included."""
    assert sm.MIN_COS_LOS == 0.05
    [(S, thr, P)] = states_along([0.0])
    ctx, _, _ = observe(S, thr, P)
    R = ctx[OBS.range_ft]
    ctx = ctx.copy()
    ctx[OBS.los_x_ft] = cos_los * R
    ctx[OBS.los_y_ft] = math.sqrt(1.0 - cos_los**2) * R * 0.8
    ctx[OBS.los_z_ft] = -math.sqrt(1.0 - cos_los**2) * R * 0.6
    out, _ = SMIGC().step_once(ctx, None, T)
    assert out.status == expected
    if expected == codes.OK:
        assert all(math.isfinite(c) for c in (out.aileron_deg, out.elevator_deg, out.rudder_deg))


def test_singular_control_matrix_is_reported():
    """G_s B_s B_f singular with the target ahead (no roll authority in B_f): SINGULAR, no raise."""
    [(S, thr, P)] = states_along([0.0])
    ctx, Bf, _ = observe(S, thr, P)
    Bf0 = Bf.copy()
    Bf0[0, :] = 0.0
    out, _ = SMIGC().step_once(with_bf(ctx, Bf0), None, T)
    assert out.status == codes.SINGULAR == 5
    # the same observation with its B_f is regular
    out, _ = SMIGC().step_once(ctx, None, T)
    assert out.status == codes.OK


@pytest.mark.parametrize("field", ["omega_n_rps", "k_per_s", "sigma_floor"])
@pytest.mark.parametrize("value", [0.0, -1.0, float("nan"), float("inf")])
def test_smigc_rejects_bad_parameters(field, value):
    with pytest.raises(LawError, match=rf"^controller\.smigc\.{field}\b"):
        SMIGC(**{field: value})
    with pytest.raises(ValueError, match=field):  # LawError is a ValueError
        SMIGC({field: value})


def test_smigc_rejects_unknown_parameters():
    with pytest.raises(LawError, match=r"^controller\.smigc\.omega_n\b.*unknown"):
        SMIGC(omega_n=1.0)
