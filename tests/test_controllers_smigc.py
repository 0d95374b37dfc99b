"""SMIGC (method.md eqs 17-30) recomputed independently from the context.

sigma, G_s, B_s and the time derivative of g_s are rebuilt here from the context vector
of ``smigc.control.common.observe``; the command of ``SMIGC.step`` is then applied to the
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
from smigc.control import common as cc
from smigc.f16.model import stevens_lewis_xdot
from smigc.f16.tables import packed_tables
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
        S[E.S_SURF : E.S_SURF + 3] = rng.uniform(-10.0, 10.0, 3)
        # target ahead of the chaser's velocity (a = -x_R/R < 0, G_s regular)
        v_dir = np.array([math.cos(S[5]), math.sin(S[5])])
        ahead = rng.uniform(2000.0, 8000.0)
        side = rng.uniform(-3000.0, 3000.0)
        S[E.S_TGT] = S[9] + ahead * v_dir[0] - side * v_dir[1]
        S[E.S_TGT + 1] = S[10] + ahead * v_dir[1] + side * v_dir[0]
        S[E.S_TGT + 2] = S[11] + rng.uniform(-1500.0, 1500.0)
        S[E.S_TGT + 3] = S[5] + math.radians(rng.uniform(-40.0, 40.0))
        P = packed.params.copy()
        P[E.P_TGT_SPEED] = rng.uniform(350.0, 600.0)
        P[E.P_TGT_GAMMA] = math.radians(rng.uniform(-10.0, 10.0))
        out.append((S, rng.uniform(0.1, 0.9), P))
    return out


@pytest.fixture(scope="module")
def samples():
    return states_along([0.0, 0.2, 0.6, 1.0, 1.6, 2.4, 3.5, 6.0, 15.0, 60.0]) + generic_states(15, seed=11)


def observe(S, throttle, P):
    return cc.observe(S, throttle, P[E.P_TGT_SPEED], P[E.P_TGT_GAMMA], P[E.P_XCG], T)


# ---------------------------------------------------------------------------------------
# Independent transcription of method.md
# ---------------------------------------------------------------------------------------
def b_s(alpha, beta):
    ca, sa, tb, cb = math.cos(alpha), math.sin(alpha), math.tan(beta), math.cos(beta)
    return np.array([[-ca * tb, 1.0, -sa * tb], [sa, 0.0, -ca], [ca / cb, 0.0, sa / cb]])


def surfaces(ctx, omega_n):
    """sigma, G_s and g_s-dot of method.md from the context."""
    R, V = ctx[cc.I_RANGE], ctx[cc.I_V]
    xr, yr, zr = ctx[cc.I_XR], ctx[cc.I_YR], ctx[cc.I_ZR]
    vtx, vty, vtz = ctx[cc.I_VTX], ctx[cc.I_VTY], ctx[cc.I_VTZ]
    gamma, mu, alpha, beta = ctx[cc.I_GAMMA], ctx[cc.I_MU], ctx[cc.I_ALPHA], ctx[cc.I_BETA]
    lam_dot = ctx[cc.I_LDOTCG] / math.cos(gamma)
    a = -xr / R
    K = xr * (vtx - V) + yr * vty + zr * vtz
    s = np.array([-zr / R, yr / R])
    b1 = -yr * lam_dot * math.sin(gamma) / R - vtz / R + zr * K / R**3
    b2 = -zr * lam_dot * math.sin(gamma) / R + vty / R - yr * K / R**3
    sp = np.array([a * ctx[cc.I_GDOT] + b1, a * ctx[cc.I_LDOTCG] + b2])
    ft = ctx[cc.I_THRUST]
    fn = ctx[cc.I_LIFT] + ft * math.sin(alpha)
    fa = ctx[cc.I_QS] * ctx[cc.I_CLA] + ft * math.cos(alpha)
    mv = MASS_SLUG * V
    c11, c12 = fa * math.cos(mu) / mv, -fn * math.sin(mu) / mv
    c21, c22 = fa * math.sin(mu) / mv, fn * math.cos(mu) / mv
    Gs = np.array([[a * c11, 0.0, a * c12], [a * c21, 0.0, a * c22], [0.0, 1.0, 0.0]])
    rates = np.array([ctx[cc.I_ADOT], ctx[cc.I_BDOT], ctx[cc.I_MUDOT]])
    spp = (Gs @ rates)[:2]
    tz, w2 = 2.0 * ZETA * omega_n, omega_n**2
    sigma = np.array([spp[0] + tz * sp[0] + w2 * s[0], spp[1] + tz * sp[1] + w2 * s[1], rates[1] + tz * beta])
    gsdot = np.array([tz * spp[0] + w2 * sp[0], tz * spp[1] + w2 * sp[1], tz * rates[1]])
    return sigma, Gs, gsdot


def elevator_cell(el):
    """Index of the elevator cell of the C_m table (breakpoints -24..24 by 12, edges extrapolated)."""
    return min(max(int(math.floor((el + 24.0) / 12.0)), 0), 3)


def command(law, ctx, Bf, state=None):
    out, new_state = law.step(ctx, Bf, state if state is not None else law.init())
    return np.array([out.aileron_deg, out.elevator_deg, out.rudder_deg]), np.array(out.diagnostics), new_state


# ---------------------------------------------------------------------------------------
# sigma
# ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("omega_n", [math.pi / 3.0, 0.4, 1.9])
def test_sigma_third_row_is_beta_dot_plus_2_zeta_omega_beta(samples, omega_n):
    law = SMIGC(omega_n_rps=omega_n)
    for S, thr, P in samples:
        ctx, Bf, xd = observe(S, thr, P)
        _, sigma, _ = command(law, ctx, Bf)
        expected = xd[2] + 2.0 * ZETA * omega_n * S[2]
        assert sigma[2] == pytest.approx(expected, rel=1e-12, abs=1e-15)


@pytest.mark.parametrize("omega_n", [math.pi / 3.0, 0.4, 1.9])
def test_sigma_matches_independent_transcription(samples, omega_n):
    law = SMIGC(omega_n_rps=omega_n)
    for S, thr, P in samples:
        ctx, Bf, _ = observe(S, thr, P)
        _, sigma, _ = command(law, ctx, Bf)
        expected, _, _ = surfaces(ctx, omega_n)
        np.testing.assert_allclose(sigma, expected, rtol=1e-10, atol=1e-13 * max(1.0, np.abs(expected).max()))


def test_sigma_max_is_fixed_at_the_first_step(samples):
    law = SMIGC()
    S, thr, P = samples[3]
    ctx, Bf, _ = observe(S, thr, P)
    _, sigma, st1 = command(law, ctx, Bf)
    assert st1.initialized is True
    np.testing.assert_array_equal(st1.sigma_max, np.maximum(np.abs(sigma), 0.05))
    S2, thr2, P2 = samples[5]
    ctx2, Bf2, _ = observe(S2, thr2, P2)
    _, _, st2 = command(law, ctx2, Bf2, st1)
    assert st2.sigma_max == st1.sigma_max


def test_initial_sigma_at_trim_has_zero_third_row():
    """At the trimmed initial condition beta = beta_dot = 0, so sigma_3(0) = 0 and the floor applies."""
    [(S, thr, P)] = states_along([0.0])
    ctx, Bf, _ = observe(S, thr, P)
    _, sigma, st = command(SMIGC(), ctx, Bf)
    assert abs(sigma[2]) < 1e-9
    assert st.sigma_max[2] == 0.05
    assert abs(sigma[0]) > 0.05 and abs(sigma[1]) > 0.05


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
            state = type(law.init())(sigma_max=tuple(rng.uniform(0.05, 3.0, 3)), initialized=True)
        S = S.copy()
        for _ in range(4):
            ctx, Bf, _ = observe(S, thr, P)
            u, _, _ = command(law, ctx, Bf, state)
            if elevator_cell(u[1]) == elevator_cell(S[E.S_SURF]):
                out.append((S.copy(), thr, P, ctx, Bf, state))
                break
            S[E.S_SURF] = min(max(u[1], -24.0), 24.0)
    return out


@pytest.mark.parametrize(
    "law", [SMIGC(), SMIGC(omega_n_rps=0.8, k_per_s=7.0), SMIGC(omega_n_rps=1.3, k_per_s=35.0, sigma_floor=0.2)]
)
@pytest.mark.parametrize("given_sigma_max", [False, True])
def test_command_makes_sigma_dot_the_reaching_law(samples, law, given_sigma_max):
    cases = _same_cell_states(samples, law, given_sigma_max)
    assert len(cases) >= 15
    for S, thr, P, ctx, Bf, state in cases:
        u, _, new_state = command(law, ctx, Bf, state)
        assert elevator_cell(u[1]) == elevator_cell(S[E.S_SURF])
        x = S[:13].copy()
        xd_new = stevens_lewis_xdot(x, [thr, u[1], u[0], u[2]], xcg=P[E.P_XCG])
        sigma_ref, Gs, gsdot = surfaces(ctx, law.omega_n_rps)
        sigma_dot = Gs @ b_s(ctx[cc.I_ALPHA], ctx[cc.I_BETA]) @ xd_new[6:9] + gsdot
        smax = np.array(new_state.sigma_max)
        if given_sigma_max:
            assert new_state.sigma_max == state.sigma_max
        else:
            np.testing.assert_allclose(smax, np.maximum(np.abs(sigma_ref), law.sigma_floor), rtol=1e-10)
        reaching = -law.k_per_s * smax * np.tanh(law.omega_n_rps * sigma_ref / smax)
        scale = max(np.abs(reaching).max(), np.abs(gsdot).max(), 1e-3)
        np.testing.assert_allclose(sigma_dot, reaching, rtol=0, atol=1e-9 * scale)


def test_reaching_law_is_exercised_in_both_regimes(samples):
    """Saturated (|omega_n sigma / sigma_max| > 1) and linear cases both occur above."""
    law = SMIGC()
    ratios = []
    st = None
    for S, thr, P in samples[:10]:
        ctx, Bf, _ = observe(S, thr, P)
        _, sigma, st = command(law, ctx, Bf, st)
        ratios.extend(np.abs(law.omega_n_rps * sigma / np.array(st.sigma_max)))
    assert max(ratios) > 0.9
    assert min(ratios) < 0.05


# ---------------------------------------------------------------------------------------
# B_f
# ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("xcg", [0.35, 0.30, 0.38])
def test_bf_makes_omega_dot_exactly_linear_in_aileron_and_rudder(samples, xcg):
    for S, thr, P in samples:
        P = P.copy()
        P[E.P_XCG] = xcg
        x = S[:13].copy()
        el, ail, rdr = S[E.S_SURF : E.S_SURF + 3]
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


def test_bf_structure_and_model_signs(samples):
    """Elevator moves only q; positive aileron rolls left, rudder yaws left, elevator pitches down."""
    for S, thr, P in samples:
        _, Bf, _ = observe(S, thr, P)
        assert Bf[1, 0] == 0.0 and Bf[1, 2] == 0.0
        assert Bf[0, 1] == 0.0 and Bf[2, 1] == 0.0
        assert Bf[0, 0] < 0.0
        assert Bf[1, 1] < 0.0
        assert Bf[2, 2] < 0.0


def test_diagonal_bf_option_differs_from_full_jacobian(samples):
    S, thr, P = samples[2]
    ctx, Bf, _ = observe(S, thr, P)
    u_full, _, _ = command(SMIGC(), ctx, Bf)
    u_diag, _, _ = command(SMIGC(full_jacobian=False), ctx, Bf)
    # with a diagonal B_f the off-diagonal roll/yaw coupling is ignored: a different command
    assert np.abs(u_full - u_diag).max() > 1e-3
    # ... and the same as the full law handed an explicitly diagonal B_f
    u_diag2, _, _ = command(SMIGC(), ctx, np.diag(np.diag(Bf)))
    np.testing.assert_allclose(u_diag, u_diag2, rtol=1e-12, atol=1e-12)


def test_singular_control_matrix_raises():
    """Target exactly abeam: a = -x_R/R = 0, G_s has zero rows, the step refuses."""
    [(S, thr, P)] = states_along([0.0])
    S = S.copy()
    S[E.S_TGT] = S[9]  # due east of the chaser, level
    S[E.S_TGT + 2] = S[11]
    ctx, Bf, _ = observe(S, thr, P)
    assert abs(ctx[cc.I_XR]) < 1e-9 * ctx[cc.I_RANGE]
    with pytest.raises(ValueError, match="singular"):
        SMIGC().step(ctx, Bf, SMIGC().init())


@pytest.mark.parametrize("field", ["omega_n_rps", "k_per_s", "sigma_floor"])
@pytest.mark.parametrize("value", [0.0, -1.0, float("nan"), float("inf")])
def test_smigc_rejects_bad_parameters(field, value):
    with pytest.raises(ValueError, match=field):
        SMIGC(**{field: value})
