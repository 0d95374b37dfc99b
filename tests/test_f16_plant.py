"""The SI-facing plant (``PlantState``, ``derived``) and the surface actuators.

Wind-axis quantities are checked against an independent construction: direction cosine
matrices built here from elementary rotations, the forces from the reference model's
coefficients, and the wind-axis rates by differencing the angles along the reference
model's own state derivative.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from reference_f16 import FT
from smigc.f16 import ActuatorModel, Derived, PlantState, derived, trim
from smigc.f16.actuators import actuator_rate

LBF = 4.44822
PSF = 4.4482216152605 / FT**2  # lbf/ft^2 -> Pa (README 10: 47.8802)


# --- independent wind-axis geometry ------------------------------------------------------------


def _r1(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, s], [0, -s, c]])


def _r2(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, -s], [0, 1, 0], [s, 0, c]])


def _r3(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, s, 0], [-s, c, 0], [0, 0, 1]])


def _wind_angles(x):
    """(gamma, heading, mu) in rad from C_wn = C_wb(alpha, beta) C_bn(phi, theta, psi)."""
    c_bn = _r1(x[3]) @ _r2(x[4]) @ _r3(x[5])
    c_wb = _r3(x[2]) @ _r2(-x[1])
    c_wn = c_wb @ c_bn
    gamma = -math.asin(c_wn[0, 2])
    heading = math.atan2(c_wn[0, 1], c_wn[0, 0])
    mu = math.atan2(c_wn[1, 2], c_wn[2, 2])
    return np.array([gamma, heading, mu])


def _wind_rates(ref, x, u, xcg):
    """d/dt of (gamma, heading, mu) along the reference trajectory (central difference)."""
    xd = np.array(ref.xdot(x, u, xcg))
    h = 1e-6
    d = _wind_angles(x + h * xd) - _wind_angles(x - h * xd)
    d = (d + math.pi) % (2 * math.pi) - math.pi
    return d / (2 * h)


def _wind_forces(ref, x, u, xcg):
    """(lift, drag, side, thrust) in lbf: body aero force projected on the wind axes."""
    tb = ref.tables()
    vt, alpha, beta = x[0], x[1], x[2]
    cx, cy, cz, *_ = ref.coefficients(tb, vt, alpha, beta, x[6], x[7], x[8], u[1], u[2], u[3], xcg)
    mach, qbar = ref.atmosphere(vt, x[11])
    f = qbar * tb.S * np.array([cx, cy, cz])
    x_w = np.array([math.cos(alpha) * math.cos(beta), math.sin(beta), math.sin(alpha) * math.cos(beta)])
    z_w = np.array([-math.sin(alpha), 0.0, math.cos(alpha)])
    y_w = np.cross(z_w, x_w)
    thrust = ref.thrust(tb, x[12], x[11], mach)
    return -f @ z_w, -f @ x_w, f @ y_w, thrust, mach, qbar


def _derived_of(x, u, xcg=0.35):
    s = PlantState.from_model(x)
    return derived(s, throttle=u[0], elevator_deg=u[1], aileron_deg=u[2], rudder_deg=u[3], xcg=xcg)


def _states():
    rng = np.random.default_rng(11)
    out = []
    for _ in range(25):
        x = np.array(
            [
                rng.uniform(250, 1000),
                math.radians(rng.uniform(-8, 40)),
                math.radians(rng.uniform(-15, 15)),
                rng.uniform(-1.2, 1.2),
                rng.uniform(-0.8, 0.8),
                rng.uniform(-2.5, 2.5),
                rng.uniform(-1, 1),
                rng.uniform(-0.5, 0.5),
                rng.uniform(-0.5, 0.5),
                rng.uniform(-5e3, 5e3),
                rng.uniform(-5e3, 5e3),
                rng.uniform(0, 40000),
                rng.uniform(0, 100),
            ]
        )
        u = np.array([rng.uniform(0, 1), rng.uniform(-20, 20), rng.uniform(-20, 20), rng.uniform(-25, 25)])
        out.append((x, u, float(rng.choice([0.3, 0.35, 0.4]))))
    return out


STATES = _states()


# --- 8. PlantState ------------------------------------------------------------------------------


def test_plant_state_to_model_units():
    s = PlantState(
        north_m=100.0,
        east_m=-50.0,
        altitude_m=1524.0,
        speed_mps=154.0,
        alpha_deg=3.0,
        beta_deg=-1.0,
        roll_deg=10.0,
        pitch_deg=4.0,
        yaw_deg=-30.0,
        p_dps=5.0,
        q_dps=-2.0,
        r_dps=1.0,
        power_pct=42.0,
    )
    x = s.to_model()
    assert x.shape == (13,)
    expected = [
        154.0 / FT,
        math.radians(3.0),
        math.radians(-1.0),
        math.radians(10.0),
        math.radians(4.0),
        math.radians(-30.0),
        math.radians(5.0),
        math.radians(-2.0),
        math.radians(1.0),
        100.0 / FT,
        -50.0 / FT,
        5000.0,
        42.0,
    ]
    np.testing.assert_allclose(x, expected, rtol=1e-13)
    assert x[0] == pytest.approx(505.249, abs=1e-3)  # README 10: 154 m/s = 505.249 ft/s


def test_plant_state_round_trip():
    for x, _, _ in STATES:
        s = PlantState.from_model(x)
        np.testing.assert_allclose(s.to_model(), x, rtol=1e-14, atol=1e-14)
        s2 = PlantState.from_model(s.to_model())
        for name in s.__dataclass_fields__:
            assert getattr(s2, name) == pytest.approx(getattr(s, name), rel=1e-14, abs=1e-12), name
    s = PlantState.from_model(STATES[0][0])
    assert s.speed_mps == pytest.approx(STATES[0][0][0] * FT, rel=1e-15)
    assert s.altitude_m == pytest.approx(STATES[0][0][11] * FT, rel=1e-15)


@pytest.mark.parametrize("shape", [(12,), (14,), (1, 13), (13, 1)])
def test_plant_state_from_model_shape(shape):
    with pytest.raises(ValueError, match="13 entries"):
        PlantState.from_model(np.zeros(shape))


# --- 8. derived quantities --------------------------------------------------------------------


@pytest.mark.parametrize("i", range(len(STATES)))
def test_derived_air_data_forces_against_reference(ref, i):
    x, u, xcg = STATES[i]
    d = _derived_of(x, u, xcg)
    assert isinstance(d, Derived)
    lift, drag, side, thrust, mach, qbar = _wind_forces(ref, x, u, xcg)
    assert d.mach == pytest.approx(mach, rel=1e-12)
    assert d.dynamic_pressure_pa == pytest.approx(qbar * PSF, rel=1e-6)
    assert d.lift_n == pytest.approx(lift * LBF, rel=1e-9, abs=1e-6)
    assert d.drag_n == pytest.approx(drag * LBF, rel=1e-9, abs=1e-6)
    assert d.side_force_n == pytest.approx(side * LBF, rel=1e-9, abs=1e-6)
    assert d.thrust_n == pytest.approx(thrust * LBF, rel=1e-9, abs=1e-6)
    tb = ref.tables()
    assert d.lift_coefficient == pytest.approx(lift / (qbar * tb.S), rel=1e-9, abs=1e-12)
    weight = tb.g / tb.rm
    assert d.load_factor_g == pytest.approx((lift + thrust * math.sin(x[1])) / weight, rel=1e-9, abs=1e-12)


@pytest.mark.parametrize("i", range(len(STATES)))
def test_derived_wind_angles_and_rates_against_reference(ref, i):
    x, u, xcg = STATES[i]
    d = _derived_of(x, u, xcg)
    gamma, heading, mu = np.degrees(_wind_angles(x))
    assert d.gamma_deg == pytest.approx(gamma, abs=1e-9)
    assert d.heading_deg == pytest.approx(heading, abs=1e-9)
    assert d.mu_deg == pytest.approx(mu, abs=1e-9)
    g_rate, h_rate, mu_rate = np.degrees(_wind_rates(ref, x, u, xcg))
    assert d.gamma_rate_dps == pytest.approx(g_rate, abs=1e-5)
    assert d.heading_rate_dps == pytest.approx(h_rate, abs=1e-5)
    assert d.mu_rate_dps == pytest.approx(mu_rate, abs=1e-5)


def test_derived_lift_curve_slope(ref):
    tb = ref.tables()
    for x, u, xcg in STATES:
        a_deg = math.degrees(x[1])
        if min(abs(a_deg - b) for b in range(-10, 50, 5)) < 0.05:
            continue
        d = _derived_of(x, u, xcg)
        h = 1e-5

        def cl(a, x=x, u=u, xcg=xcg):
            cx, _, cz, *_ = ref.coefficients(tb, x[0], a, x[2], x[6], x[7], x[8], u[1], u[2], u[3], xcg)
            return -cz * math.cos(a) + cx * math.sin(a)

        slope = (cl(x[1] + h) - cl(x[1] - h)) / (2 * h)
        assert d.lift_curve_slope_per_rad == pytest.approx(slope, rel=1e-6, abs=1e-6)


def test_derived_control_jacobian_matches_finite_differences():
    from smigc.f16 import stevens_lewis_xdot

    x, u, xcg = STATES[3]
    if min(abs(u[1] - b) for b in (-24, -12, 0, 12, 24)) < 0.1:
        u = u.copy()
        u[1] += 0.5
    d = _derived_of(x, u, xcg)
    assert d.control_jacobian.shape == (3, 3)
    fd = np.empty((3, 3))
    for col, idx in enumerate((2, 1, 3)):
        up, um = u.copy(), u.copy()
        up[idx] += 0.01
        um[idx] -= 0.01
        fd[:, col] = (stevens_lewis_xdot(x, up, xcg=xcg)[6:9] - stevens_lewis_xdot(x, um, xcg=xcg)[6:9]) / 0.02
    np.testing.assert_allclose(d.control_jacobian, fd, rtol=1e-6, atol=1e-9)


def _derived_of_trim(t):
    return derived(
        PlantState.from_model(t.state),
        throttle=t.throttle,
        elevator_deg=t.elevator_deg,
        aileron_deg=t.aileron_deg,
        rudder_deg=t.rudder_deg,
        xcg=t.xcg,
    )


@pytest.mark.parametrize("speed, alt, gamma", [(153.0096, 0.0, 0.0), (200.0, 3000.0, 0.0), (180.0, 5000.0, 8.0)])
def test_derived_at_level_and_climb_trim(speed, alt, gamma):
    t = trim(speed, alt, gamma_deg=gamma)
    d = _derived_of_trim(t)
    # Steady wings-level flight: normal force = weight cos(gamma); nothing rotates.
    assert d.load_factor_g == pytest.approx(math.cos(math.radians(gamma)), abs=1e-7)
    assert d.gamma_deg == pytest.approx(gamma, abs=1e-7)
    assert abs(d.gamma_rate_dps) < 1e-6 and abs(d.heading_rate_dps) < 1e-6 and abs(d.mu_rate_dps) < 1e-6
    assert d.mu_deg == 0.0 and d.heading_deg == 0.0 and d.side_force_n == 0.0
    # Along the path thrust balances drag and the weight component.
    weight_n = 32.17 / 1.57e-3 * LBF
    a = math.radians(t.alpha_deg)
    assert d.thrust_n * math.cos(a) - d.drag_n == pytest.approx(weight_n * math.sin(math.radians(gamma)), abs=1e-3)


def test_derived_at_turn_trim(textbook_turn):
    t = textbook_turn
    d = _derived_of_trim(t)
    assert d.heading_rate_dps == pytest.approx(t.turn_rate_dps, abs=1e-6)
    assert abs(d.gamma_rate_dps) < 1e-6 and abs(d.mu_rate_dps) < 1e-6
    assert abs(d.gamma_deg) < 1e-7
    # beta ~ 0.03 deg: the wind-axis bank is close to (not equal to) the Euler roll.
    assert abs(t.beta_deg) < 0.1
    assert d.mu_deg == pytest.approx(t.roll_deg, abs=1.0)
    # Level turn: load factor ~ sqrt(1 + (turn_rate V / g)^2) (exact only for beta = 0).
    G = 0.3 * 502.0 / 32.17
    assert d.load_factor_g == pytest.approx(math.sqrt(1 + G * G), rel=2e-3)


@pytest.mark.parametrize("w", [3.0, -5.0])
def test_derived_heading_rate_equals_turn_rate(w):
    t = trim(200.0, 2000.0, turn_rate_dps=w, gamma_deg=3.0)
    d = _derived_of_trim(t)
    assert d.heading_rate_dps == pytest.approx(w, abs=1e-6)
    assert d.gamma_deg == pytest.approx(3.0, abs=1e-7)
    assert abs(d.gamma_rate_dps) < 1e-6 and abs(d.mu_rate_dps) < 1e-6
    assert d.mu_deg * w > 0


def test_derived_runs_on_valid_state():
    d = derived(PlantState(0, 0, 1000, 150, 3, 0, 0, 3, 0), throttle=0.3, elevator_deg=0, aileron_deg=0, rudder_deg=0)
    assert isinstance(d, Derived) and math.isfinite(d.lift_n)


def test_derived_rejects_bad_state():
    good = PlantState(0, 0, 1000, 150, 3, 0, 0, 3, 0)
    kw = dict(throttle=0.3, elevator_deg=0.0, aileron_deg=0.0, rudder_deg=0.0)
    for bad in (
        PlantState(0, 0, 1000, 0.0, 3, 0, 0, 3, 0),
        PlantState(0, 0, 1000, -5.0, 3, 0, 0, 3, 0),
        PlantState(0, 0, float("nan"), 150, 3, 0, 0, 3, 0),
        PlantState(0, 0, 1000, 150, float("inf"), 0, 0, 3, 0),
    ):
        with pytest.raises(ValueError, match="speed_mps > 0|finite"):
            derived(bad, **kw)
    with pytest.raises(ValueError, match="xcg"):
        derived(good, xcg=2.0, **kw)
    with pytest.raises(ValueError, match="unknown table set"):
        derived(good, tables="x", **kw)


def test_derived_rejects_non_finite_controls():
    good = PlantState(0, 0, 1000, 150, 3, 0, 0, 3, 0)
    with pytest.raises(ValueError, match="elevator|finite|NaN"):
        derived(good, throttle=0.3, elevator_deg=float("nan"), aileron_deg=0.0, rudder_deg=0.0)


# --- 9. actuators -------------------------------------------------------------------------------

ELEV = (20.2, 60.0, 25.0)  # README 8: bandwidth rad/s, rate limit deg/s, position limit deg


def test_actuator_linear_region():
    assert actuator_rate(0.0, 1.0, *ELEV) == pytest.approx(20.2, rel=1e-15)
    assert actuator_rate(2.0, 1.5, *ELEV) == pytest.approx(-10.1, rel=1e-15)
    assert actuator_rate(-3.0, -3.0, *ELEV) == 0.0


def test_actuator_rate_limit():
    assert actuator_rate(0.0, 10.0, *ELEV) == 60.0
    assert actuator_rate(0.0, -10.0, *ELEV) == -60.0
    assert actuator_rate(0.0, 10.0, 20.2, 120.0, 30.0) == 120.0
    assert actuator_rate(0.0, 5.0, 20.2, 120.0, 30.0) == pytest.approx(101.0)
    assert actuator_rate(0.0, 10.0, 20.2, 80.0, 21.5) == 80.0


def test_actuator_position_limit_on_command():
    # The command is held inside the position limit first.
    assert actuator_rate(24.9, 40.0, *ELEV) == pytest.approx(20.2 * 0.1)
    assert actuator_rate(25.0, 40.0, *ELEV) == 0.0
    assert actuator_rate(-25.0, -90.0, *ELEV) == 0.0
    assert actuator_rate(21.5, 30.0, 20.2, 80.0, 21.5) == 0.0


def test_actuator_first_order_lag_response():
    # Small step: never rate-limited, delta(t) = c (1 - exp(-20.2 t)). RK4, dt = 1e-4 s.
    delta, c, dt = 0.0, 1.0, 1e-4
    f = lambda d: actuator_rate(d, c, *ELEV)  # noqa: E731
    for _ in range(1000):
        k1 = f(delta)
        k2 = f(delta + 0.5 * dt * k1)
        k3 = f(delta + 0.5 * dt * k2)
        k4 = f(delta + dt * k3)
        delta += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    assert delta == pytest.approx(c * (1 - math.exp(-20.2 * 0.1)), abs=1e-9)


def test_actuator_rate_limited_step_response():
    # 20 deg step on the elevator: 60 deg/s ramp until 20.2 (20 - delta) = 60, then the lag.
    delta, dt = 0.0, 1e-4
    t_switch = (20.0 - 60.0 / 20.2) / 60.0
    n = int(round(0.2 / dt))
    for _ in range(n):
        delta += dt * actuator_rate(delta, 20.0, *ELEV)
    assert 0.2 < t_switch
    assert delta == pytest.approx(12.0, abs=1e-9)  # still on the ramp at 0.2 s
    t = 0.2
    while t < 1.0:
        delta += dt * actuator_rate(delta, 20.0, *ELEV)
        t += dt
    expected = 20.0 - 60.0 / 20.2 * math.exp(-20.2 * (1.0 - t_switch))
    assert delta == pytest.approx(expected, abs=2e-3)


def test_actuator_model_defaults_match_readme():
    m = ActuatorModel()
    assert m.enabled
    assert m.bandwidth_rps == 20.2
    assert tuple(m.rate_limit_dps) == (60.0, 80.0, 120.0)
    assert tuple(m.position_limit_deg) == (25.0, 21.5, 30.0)


def test_actuator_model_rates():
    m = ActuatorModel()
    r = m.rates([0.0, 0.0, 0.0], [1.0, 10.0, -50.0])
    assert r.shape == (3,)
    np.testing.assert_allclose(r, [20.2, 80.0, -120.0])
    r = m.rates(np.array([25.0, -21.5, 29.0]), np.array([30.0, -30.0, 29.5]))
    np.testing.assert_allclose(r, [0.0, 0.0, 20.2 * 0.5])
    m2 = ActuatorModel(bandwidth_rps=10.0, rate_limit_dps=(5.0, 5.0, 5.0))
    np.testing.assert_allclose(m2.rates([0, 0, 0], [0.2, -0.2, 3.0]), [2.0, -2.0, 5.0])


@pytest.mark.parametrize(
    "delta, cmd",
    [([0, 0], [0, 0, 0]), ([0, 0, 0], [0, 0, 0, 0]), ([[0, 0, 0]], [0, 0, 0]), (0.0, [0, 0, 0]), ([0, 0, 0], 1.0)],
)
def test_actuator_model_rates_shape_errors(delta, cmd):
    with pytest.raises(ValueError, match="elevator, aileron, rudder"):
        ActuatorModel().rates(delta, cmd)
