"""Guidance geometry and wind-axis kinematics against finite differences (method.md).

The engine's observation (``smigc.laws.context.observe``) gives the LOS in velocity axes,
the wind-axis angles and their "exact" rates, and the inputs of the surfaces' primed
derivatives s1' = a gamma_dot + b1, s2' = a lambda_dot cos(gamma) + b2. Here every one of
those is recomputed with numpy from the raw engine state (positions, Euler angles, body
velocity), and every rate is compared against central finite differences of the angle or
surface: (1) 4th-order differences around states sampled along the paper's engagement
(flown by the engine), the chaser moved +-h by RK4 of the public model with the controls
held; (2) 2nd-order differences along a whole 1 kHz trajectory stepped by the engine.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from engagement_states import fly
from smigc import engine as E
from smigc import frames
from smigc.f16 import kernels
from smigc.f16.model import stevens_lewis_xdot
from smigc.f16.tables import packed_tables
from smigc.laws import context as cc
from smigc.laws.observation import OBS
from smigc.scenario import load_scenario, scenario_from_dict
from smigc.sim import pack

T = packed_tables("textbook")
H_FD = 2e-3  # s, finite-difference step (4th-order stencil)


# ---------------------------------------------------------------------------------------
# Independent numpy geometry (NED, flat Earth, model units)
# ---------------------------------------------------------------------------------------
def c_bn(phi, theta, psi):
    """Body-from-NED direction cosine matrix (3-2-1 Euler angles)."""
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    return np.array(
        [
            [ct * cp, ct * sp, -st],
            [sf * st * cp - cf * sp, sf * st * sp + cf * cp, sf * ct],
            [cf * st * cp + sf * sp, cf * st * sp - sf * cp, cf * ct],
        ]
    )


def c_wb(alpha, beta):
    """Wind-from-body direction cosine matrix."""
    ca, sa, cb, sb = math.cos(alpha), math.sin(alpha), math.cos(beta), math.sin(beta)
    return np.array([[ca * cb, sb, sa * cb], [-ca * sb, cb, -sa * sb], [-sa, 0.0, ca]])


def r2(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])


def r3(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])


def geometry(S, P):
    """Everything the guidance needs, from an engine state alone (numpy, model units)."""
    vt, alpha, beta, phi, theta, psi = S[0], S[1], S[2], S[3], S[4], S[5]
    v_body = vt * np.array([math.cos(alpha) * math.cos(beta), math.sin(beta), math.sin(alpha) * math.cos(beta)])
    cbn = c_bn(phi, theta, psi)
    v_ned = cbn.T @ v_body
    gamma = math.asin(-v_ned[2] / vt)
    lam = math.atan2(v_ned[1], v_ned[0])
    cwn = c_wb(alpha, beta) @ cbn
    mu = math.atan2(cwn[1, 2], cwn[2, 2])
    cvn = r2(gamma) @ r3(lam)
    p_c = np.array([S[9], S[10], -S[11]])
    tg = S[E.ST.target :]
    p_t = np.array([tg[0], tg[1], -tg[2]])
    vts, gt = P[E.PAR.target_speed_fps], P[E.PAR.target_flight_path_rad]
    v_t = vts * np.array([math.cos(gt) * math.cos(tg[3]), math.cos(gt) * math.sin(tg[3]), -math.sin(gt)])
    los = cvn @ (p_t - p_c)
    vt_v = cvn @ v_t
    rng = float(np.linalg.norm(p_t - p_c))
    return {
        "gamma": gamma,
        "lam": lam,
        "mu": mu,
        "xr": los[0],
        "yr": los[1],
        "zr": los[2],
        "range": rng,
        "vtx": vt_v[0],
        "vty": vt_v[1],
        "vtz": vt_v[2],
        "s1": -los[2] / rng,
        "s2": los[1] / rng,
        "los_err": math.acos(min(1.0, los[0] / rng)),
        "v_ned": v_ned,
        "vt_along_los": float(v_t @ (p_t - p_c)) / rng,
        "v_t_ned": v_t,
    }


def primed_rates(ctx, use_tan=False):
    """s1', s2' of method.md eqs (7)-(8) from the observation (the formula smigc.py uses)."""
    R, V = ctx[OBS.range_ft], ctx[OBS.speed_fps]
    xr, yr, zr = ctx[OBS.los_x_ft], ctx[OBS.los_y_ft], ctx[OBS.los_z_ft]
    vtx, vty, vtz = ctx[OBS.target_vx_fps], ctx[OBS.target_vy_fps], ctx[OBS.target_vz_fps]
    gamma = ctx[OBS.gamma_rad]
    lam_dot = ctx[OBS.heading_dot_cos_gamma_rps] / math.cos(gamma)
    tg = math.tan(gamma) if use_tan else math.sin(gamma)
    a = -xr / R
    K = xr * (vtx - V) + yr * vty + zr * vtz
    b1 = -yr * lam_dot * tg / R - vtz / R + zr * K / R**3
    b2 = -zr * lam_dot * tg / R + vty / R - yr * K / R**3
    return a * ctx[OBS.gamma_dot_rps] + b1, a * ctx[OBS.heading_dot_cos_gamma_rps] + b2


# ---------------------------------------------------------------------------------------
# States: along the paper's engagement, and generic (banked, sideslipping, climbing)
# ---------------------------------------------------------------------------------------
def states_along(scenario, times, controller=None):
    """Engine states (S, C) at the given times of an engagement flown by the engine."""
    packed = pack(scenario, controller)
    S = packed.state.copy()
    C = packed.controller_state.copy()
    LS = packed.law_state.copy()
    P = packed.params
    M = np.zeros(E.M_SIZE)
    E.init_metrics(M)
    dt = P[E.PAR.dt_s]
    out, k = [], 0
    for t in sorted(times):
        kt = round(t / dt)
        status = fly(packed, S, C, LS, M, k, kt)
        assert status == E.STATUS_RUNNING
        k = kt
        out.append((kt * dt, S.copy(), C.copy()))
    return P, out


def generic_states(n, seed):
    """Trimmed paper state with random attitude, sideslip, rates and target geometry."""
    packed = pack(load_scenario("paper"))
    P = packed.params.copy()
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        S = packed.state.copy()
        S[0] = rng.uniform(350.0, 700.0)
        S[1] = math.radians(rng.uniform(-5.0, 25.0))
        S[2] = math.radians(rng.uniform(-10.0, 10.0))
        S[3] = math.radians(rng.uniform(-80.0, 80.0))
        S[4] = math.radians(rng.uniform(-30.0, 40.0))
        S[5] = math.radians(rng.uniform(-180.0, 180.0))
        S[6:9] = np.radians(rng.uniform(-40.0, 40.0, 3))
        S[11] = rng.uniform(1000.0, 20000.0)
        S[E.ST.surfaces : E.ST.surfaces + 3] = rng.uniform(-15.0, 15.0, 3)
        rel = rng.uniform(-6000.0, 6000.0, 3)
        S[E.ST.target_north_ft] = S[9] + rel[0]
        S[E.ST.target_east_ft] = S[10] + rel[1]
        S[E.ST.target_altitude_ft] = S[11] + 0.5 * rel[2]
        S[E.ST.target_heading_rad] = math.radians(rng.uniform(-180.0, 180.0))
        Pi = P.copy()
        Pi[E.PAR.target_speed_fps] = rng.uniform(300.0, 600.0)
        Pi[E.PAR.target_flight_path_rad] = math.radians(rng.uniform(-20.0, 20.0))
        C = np.zeros(E.loop_state_size(0))
        C[E.LOOP.throttle] = 0.6
        out.append((0.0, S, C, Pi))
    return out


def _paper_samples():
    P, along = states_along(load_scenario("paper"), [0.0, 0.3, 0.8, 1.4, 2.0, 2.6, 4.0, 10.0])
    samples = [(t, S, C, P) for t, S, C in along]
    P2, along2 = states_along(load_scenario("paper"), [3.0, 12.0], controller="ppg-di")
    samples += [(t, S, C, P2) for t, S, C in along2]
    return samples


@pytest.fixture(scope="module")
def samples():
    return _paper_samples() + generic_states(12, seed=7)


def observe(S, C, P):
    """(obs, xd) of an engine state."""
    return cc.observe(
        S,
        C[E.LOOP.throttle],
        P[E.PAR.target_speed_fps],
        P[E.PAR.target_flight_path_rad],
        P[E.PAR.xcg],
        T,
        step_s=P[E.PAR.dt_s],
    )


def _rk4_plant(x, u, xcg, dt):
    """One RK4 step of the chaser's 13 states with the controls held (public model front)."""
    f = lambda y: stevens_lewis_xdot(y, u, xcg=xcg)  # noqa: E731
    k1 = f(x)
    k2 = f(x + 0.5 * dt * k1)
    k3 = f(x + 0.5 * dt * k2)
    k4 = f(x + dt * k3)
    return x + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def neighbours(t, S, C, P, h=H_FD):
    """Engagement states at t-2h, t-h, t+h, t+2h: the chaser flown by RK4 under held
    controls (steps of h), the straight-flying target moved along its velocity."""
    u = np.array([C[E.LOOP.throttle], *S[E.ST.surfaces : E.ST.surfaces + 3]])
    vts, gt, psi_t = P[E.PAR.target_speed_fps], P[E.PAR.target_flight_path_rad], S[E.ST.target_heading_rad]
    v_t = vts * np.array([math.cos(gt) * math.cos(psi_t), math.cos(gt) * math.sin(psi_t), math.sin(gt)])
    out = []
    for m in (-2, -1, 1, 2):
        x = S[:13].copy()
        for _ in range(abs(m)):
            x = _rk4_plant(x, u, P[E.PAR.xcg], math.copysign(h, m))
        Sm = S.copy()
        Sm[:13] = x
        Sm[E.ST.target : E.ST.target_heading_rad] += m * h * v_t
        out.append(Sm)
    return out


def central(f_m2, f_m1, f_p1, f_p2, h=H_FD):
    return (f_m2 - 8.0 * f_m1 + 8.0 * f_p1 - f_p2) / (12.0 * h)


def _ids(samples):
    return [f"t={s[0]:.1f}" for s in samples]


# ---------------------------------------------------------------------------------------
# The observation against the numpy geometry
# ---------------------------------------------------------------------------------------
def test_context_geometry_matches_numpy(samples):
    for t, S, C, P in samples:
        ctx, xd = observe(S, C, P)
        g = geometry(S, P)
        R = g["range"]
        assert ctx[OBS.range_ft] == pytest.approx(R, rel=1e-13)
        for key, idx in (("xr", OBS.los_x_ft), ("yr", OBS.los_y_ft), ("zr", OBS.los_z_ft)):
            assert ctx[idx] == pytest.approx(g[key], abs=1e-10 * R), (t, key)
        for key, idx in (("vtx", OBS.target_vx_fps), ("vty", OBS.target_vy_fps), ("vtz", OBS.target_vz_fps)):
            assert ctx[idx] == pytest.approx(g[key], abs=1e-10 * P[E.PAR.target_speed_fps]), (t, key)
        assert ctx[OBS.gamma_rad] == pytest.approx(g["gamma"], abs=1e-12)
        assert math.remainder(ctx[OBS.heading_rad] - g["lam"], 2 * math.pi) == pytest.approx(0.0, abs=1e-12)
        assert math.remainder(ctx[OBS.bank_rad] - g["mu"], 2 * math.pi) == pytest.approx(0.0, abs=1e-12)
        assert ctx[OBS.cos_gamma] == pytest.approx(math.cos(g["gamma"]), abs=1e-14)
        assert ctx[OBS.sin_gamma] == pytest.approx(math.sin(g["gamma"]), abs=1e-14)
        assert ctx[OBS.cos_bank] == pytest.approx(math.cos(g["mu"]), abs=1e-13)
        assert ctx[OBS.sin_bank] == pytest.approx(math.sin(g["mu"]), abs=1e-13)
        assert ctx[OBS.los_error_rad] == pytest.approx(g["los_err"], abs=1e-9)
        assert ctx[OBS.target_speed_along_los_fps] == pytest.approx(
            g["vt_along_los"], abs=1e-9 * P[E.PAR.target_speed_fps]
        )
        vt_ned = (ctx[OBS.target_vn_fps], ctx[OBS.target_ve_fps], ctx[OBS.target_vd_fps])
        np.testing.assert_allclose(vt_ned, g["v_t_ned"], rtol=0, atol=1e-12 * P[E.PAR.target_speed_fps])
        # the inertial velocity the observation used is the one the model integrates
        np.testing.assert_allclose(xd[9:12], [g["v_ned"][0], g["v_ned"][1], -g["v_ned"][2]], rtol=0, atol=1e-9)


def test_observation_copies_the_state_and_its_derivative(samples):
    """The entries read straight off the state, its derivative and the caller (model units)."""
    for t, S, C, P in samples:
        obs, xd = cc.observe(
            S,
            C[E.LOOP.throttle],
            P[E.PAR.target_speed_fps],
            P[E.PAR.target_flight_path_rad],
            P[E.PAR.xcg],
            T,
            time_s=t + 0.25,
            step_s=0.004,
        )
        S0 = S.copy()
        for idx, value in (
            (OBS.speed_fps, S[0]),
            (OBS.alpha_rad, S[1]),
            (OBS.beta_rad, S[2]),
            (OBS.p_rps, S[6]),
            (OBS.q_rps, S[7]),
            (OBS.r_rps, S[8]),
            (OBS.altitude_ft, S[11]),
            (OBS.elevator_deg, S[E.ST.surfaces_elevator_deg]),
            (OBS.aileron_deg, S[E.ST.surfaces_aileron_deg]),
            (OBS.rudder_deg, S[E.ST.surfaces_rudder_deg]),
            (OBS.alpha_dot_rps, xd[1]),
            (OBS.beta_dot_rps, xd[2]),
            (OBS.p_dot_rps2, xd[6]),
            (OBS.q_dot_rps2, xd[7]),
            (OBS.r_dot_rps2, xd[8]),
            (OBS.time_s, t + 0.25),
            (OBS.step_s, 0.004),
            (OBS.throttle, C[E.LOOP.throttle]),
            (OBS.mass_slug, 1.0 / 1.57e-3),
        ):
            assert obs[idx] == pytest.approx(value, rel=1e-15, abs=0.0), (t, idx.name)
        # xd is the model's derivative at the state, the surfaces and the throttle
        u = [C[E.LOOP.throttle], *S[E.ST.surfaces : E.ST.surfaces + 3]]
        np.testing.assert_allclose(xd, stevens_lewis_xdot(S[:13].copy(), u, xcg=P[E.PAR.xcg]), rtol=1e-13, atol=1e-12)
        assert np.all(np.isfinite(obs))
        np.testing.assert_array_equal(S, S0)  # nothing passed in is modified


def test_context_forces_match_the_model(samples):
    """Lift, drag, side force, thrust, qbar*S, C_L_alpha and load factor from the tables."""
    for _, S, C, P in samples:
        ctx, _ = observe(S, C, P)
        vt, alpha, beta = S[0], S[1], S[2]
        el, ail, rdr = S[E.ST.surfaces : E.ST.surfaces + 3]
        rho = 2.377e-3 * (1.0 - 0.703e-5 * S[11]) ** 4.14
        qs = 0.5 * rho * vt * vt * 300.0
        assert ctx[OBS.qbar_area_lbf] == pytest.approx(qs, rel=1e-12)
        cx, cy, cz, _, _, _ = kernels.aero_coefficients(
            vt, alpha, beta, S[6], S[7], S[8], el, ail, rdr, P[E.PAR.xcg], T
        )
        f_body = qs * np.array([cx, cy, cz])
        f_wind = c_wb(alpha, beta) @ f_body
        assert ctx[OBS.lift_lbf] == pytest.approx(-f_wind[2], rel=1e-11, abs=1e-9)
        assert ctx[OBS.drag_lbf] == pytest.approx(-f_wind[0], rel=1e-11, abs=1e-9)
        assert ctx[OBS.side_force_lbf] == pytest.approx(f_wind[1], rel=1e-11, abs=1e-9)
        mach = vt / math.sqrt(1.4 * 1716.3 * 519.0 * (1.0 - 0.703e-5 * S[11]))
        assert ctx[OBS.mach] == pytest.approx(mach, rel=1e-12)
        assert ctx[OBS.thrust_lbf] == pytest.approx(kernels.thrust(S[12], S[11], mach, T), rel=1e-12)

        h = math.radians(0.01)
        cl = []
        for a in (alpha + h, alpha - h):
            cxa, _, cza, _, _, _ = kernels.aero_coefficients(
                vt, a, beta, S[6], S[7], S[8], el, ail, rdr, P[E.PAR.xcg], T
            )
            cl.append(-cza * math.cos(a) + cxa * math.sin(a))
        assert ctx[OBS.lift_slope_per_rad] == pytest.approx((cl[0] - cl[1]) / (2 * h), rel=1e-9)
        load = (ctx[OBS.lift_lbf] + ctx[OBS.thrust_lbf] * math.sin(alpha)) / (kernels.MASS_SLUG * 32.17)
        assert ctx[OBS.load_factor_g] == pytest.approx(load, rel=1e-12)


def test_initial_los_error_is_the_tables_45_5_deg():
    """Paper Table 1 geometry, both heading north: acos(2200 / |(2200, 2000, -1000)|)."""
    P, [(_, S, C)] = states_along(load_scenario("paper"), [0.0])
    ctx, _ = observe(S, C, P)
    expected = math.degrees(math.acos(2200.0 / math.sqrt(2200.0**2 + 2000.0**2 + 1000.0**2)))
    assert expected == pytest.approx(45.5, abs=0.05)
    assert math.degrees(ctx[OBS.los_error_rad]) == pytest.approx(expected, abs=1e-6)


# ---------------------------------------------------------------------------------------
# Rates against finite differences
# ---------------------------------------------------------------------------------------
def test_primed_surface_rates_match_finite_differences(samples):
    """s1' = a gamma_dot + b1 and s2' = a lambda_dot cos(gamma) + b2 (with sin gamma)."""
    worst = 0.0
    for t, S, C, P in samples:
        ctx, _ = observe(S, C, P)
        s1p, s2p = primed_rates(ctx)
        nb = [geometry(Sm, P) for Sm in neighbours(t, S, C, P)]
        fd1 = central(*[g["s1"] for g in nb])
        fd2 = central(*[g["s2"] for g in nb])
        scale = ctx[OBS.speed_fps] / ctx[OBS.range_ft]  # 1/s, the natural size of these rates
        assert s1p == pytest.approx(fd1, abs=1e-7 * scale), t
        assert s2p == pytest.approx(fd2, abs=1e-7 * scale), t
        worst = max(worst, abs(s1p - fd1) / scale, abs(s2p - fd2) / scale)
    assert worst < 1e-7


def test_finite_differences_reject_the_papers_tan_gamma(samples):
    """The check is sharp enough to tell the paper's tan(gamma) from sin(gamma)."""
    rejected = 0
    for t, S, C, P in samples:
        ctx, _ = observe(S, C, P)
        if abs(ctx[OBS.gamma_rad]) < math.radians(10.0):
            continue
        s1p_tan, s2p_tan = primed_rates(ctx, use_tan=True)
        nb = [geometry(Sm, P) for Sm in neighbours(t, S, C, P)]
        fd1 = central(*[g["s1"] for g in nb])
        fd2 = central(*[g["s2"] for g in nb])
        scale = ctx[OBS.speed_fps] / ctx[OBS.range_ft]
        if max(abs(s1p_tan - fd1), abs(s2p_tan - fd2)) > 1e-5 * scale:
            rejected += 1
    assert rejected >= 3


def test_wind_axis_rates_match_finite_differences(samples):
    """gamma_dot, lambda_dot cos(gamma) and mu_dot of frames.wind_axis_angles."""
    for t, S, C, P in samples:
        ctx, xd = observe(S, C, P)
        x = S[:13].copy()
        gamma, lam, mu, gdot, ldot_cg, mudot = frames.wind_axis_angles(x, xd)[:6]
        # the observation carries the same numbers
        assert (ctx[OBS.gamma_dot_rps], ctx[OBS.heading_dot_cos_gamma_rps], ctx[OBS.bank_dot_rps]) == (
            gdot,
            ldot_cg,
            mudot,
        )
        nb = [geometry(Sm, P) for Sm in neighbours(t, S, C, P)]
        fd_g = central(*[g["gamma"] for g in nb])
        lams = np.unwrap([g["lam"] for g in nb])
        mus = np.unwrap([g["mu"] for g in nb])
        fd_l = central(*lams)
        fd_m = central(*mus)
        assert gdot == pytest.approx(fd_g, abs=1e-7), t
        assert ldot_cg == pytest.approx(fd_l * math.cos(gamma), abs=1e-7), t
        assert mudot == pytest.approx(fd_m, abs=1e-7), t


def test_rates_are_exercised(samples):
    """The samples include real manoeuvring: otherwise the FD checks above prove little."""
    ctxs = [observe(S, C, P)[0] for _, S, C, P in samples]
    assert max(abs(c[OBS.gamma_dot_rps]) for c in ctxs) > 0.1
    assert max(abs(c[OBS.heading_dot_cos_gamma_rps]) for c in ctxs) > 0.1
    assert max(abs(c[OBS.bank_dot_rps]) for c in ctxs) > 0.5
    assert max(abs(math.degrees(c[OBS.gamma_rad])) for c in ctxs) > 15.0
    assert max(abs(math.degrees(c[OBS.beta_rad])) for c in ctxs) > 5.0


def test_velocity_axes_rotation_is_r2_gamma_r3_lambda():
    rng = np.random.default_rng(3)
    for _ in range(20):
        gamma, lam = rng.uniform(-1.4, 1.4), rng.uniform(-3.1, 3.1)
        v = rng.normal(size=3)
        got = frames.to_velocity_axes(math.cos(gamma), math.sin(gamma), math.cos(lam), math.sin(lam), *v)
        np.testing.assert_allclose(got, r2(gamma) @ r3(lam) @ v, atol=1e-14)


def test_trajectory_history_angles_agree_with_positions():
    """Along a recorded run, d(position)/dt from the history matches the heading/gamma channels."""
    sc = scenario_from_dict({"simulation": {"duration_s": 6.0, "step_s": 0.002}})
    from smigc.sim import simulate

    res = simulate(sc)
    t, n, e, h = res["time_s"], res["north_m"], res["east_m"], res["altitude_m"]
    dt = t[1] - t[0]
    vn = (n[2:] - n[:-2]) / (2 * dt)
    ve = (e[2:] - e[:-2]) / (2 * dt)
    vu = (h[2:] - h[:-2]) / (2 * dt)
    heading = np.degrees(np.arctan2(ve, vn))
    gamma = np.degrees(np.arctan2(vu, np.hypot(vn, ve)))
    speed = np.sqrt(vn**2 + ve**2 + vu**2)
    np.testing.assert_allclose(heading, res["heading_deg"][1:-1], atol=2e-3)
    np.testing.assert_allclose(gamma, res["gamma_deg"][1:-1], atol=2e-3)
    np.testing.assert_allclose(speed, res["speed_mps"][1:-1], rtol=1e-4)
    assert np.ptp(res["heading_deg"]) > 30.0  # the run really turns


@pytest.fixture(scope="module")
def fine_trajectory():
    """The paper's engagement flown by the engine at dt = 1 ms, every state recorded."""
    sc = scenario_from_dict({"simulation": {"duration_s": 4.0, "step_s": 0.001}})
    packed = pack(sc)
    S, C, P = packed.state.copy(), packed.controller_state.copy(), packed.params
    LS = packed.law_state.copy()
    M = np.zeros(E.M_SIZE)
    E.init_metrics(M)
    states, throttles = [S.copy()], [C[E.LOOP.throttle]]
    for k in range(4000):
        assert fly(packed, S, C, LS, M, k, k + 1) == E.STATUS_RUNNING
        states.append(S.copy())
        throttles.append(C[E.LOOP.throttle])
    return P, states, throttles


def test_primed_rates_along_the_engine_trajectory(fine_trajectory):
    """Central differences of s1, s2, gamma, lambda, mu along the recorded 1 kHz trajectory."""
    P, states, throttles = fine_trajectory
    dt = P[E.PAR.dt_s]
    geo = [geometry(S, P) for S in states]
    s1 = np.array([g["s1"] for g in geo])
    s2 = np.array([g["s2"] for g in geo])
    gam = np.array([g["gamma"] for g in geo])
    lam = np.unwrap([g["lam"] for g in geo])
    mu = np.unwrap([g["mu"] for g in geo])
    worst = {"s1": 0.0, "s2": 0.0, "tan": 0.0, "gdot": 0.0, "ldot": 0.0, "mudot": 0.0}
    for k in range(1, len(states) - 1, 7):
        ctx, _ = cc.observe(
            states[k], throttles[k], P[E.PAR.target_speed_fps], P[E.PAR.target_flight_path_rad], P[E.PAR.xcg], T
        )
        scale = ctx[OBS.speed_fps] / ctx[OBS.range_ft]
        s1p, s2p = primed_rates(ctx)
        t1, t2 = primed_rates(ctx, use_tan=True)
        fd1 = (s1[k + 1] - s1[k - 1]) / (2 * dt)
        fd2 = (s2[k + 1] - s2[k - 1]) / (2 * dt)
        worst["s1"] = max(worst["s1"], abs(s1p - fd1) / scale)
        worst["s2"] = max(worst["s2"], abs(s2p - fd2) / scale)
        worst["tan"] = max(worst["tan"], abs(t1 - fd1) / scale, abs(t2 - fd2) / scale)
        worst["gdot"] = max(worst["gdot"], abs(ctx[OBS.gamma_dot_rps] - (gam[k + 1] - gam[k - 1]) / (2 * dt)))
        worst["ldot"] = max(
            worst["ldot"],
            abs(ctx[OBS.heading_dot_cos_gamma_rps] - math.cos(gam[k]) * (lam[k + 1] - lam[k - 1]) / (2 * dt)),
        )
        worst["mudot"] = max(worst["mudot"], abs(ctx[OBS.bank_dot_rps] - (mu[k + 1] - mu[k - 1]) / (2 * dt)))
    # second-order differences across the zero-order-hold kinks of the 1 ms commands: ~1e-4
    assert worst["s1"] < 3e-4 and worst["s2"] < 3e-4, worst
    assert worst["tan"] > 3e-3, worst  # the paper's tan(gamma) would not pass
    assert worst["gdot"] < 1e-4 and worst["ldot"] < 1e-4 and worst["mudot"] < 1e-4, worst
