"""The 13-state Stevens & Lewis model (``smigc.f16.stevens_lewis_xdot``) and its kernels.

Golden values: the textbook check case printed in the data README (section 11.8) and the
independent pure-Python reference ``reference_f16.py`` written from the README's maths.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from smigc.f16 import CONTROL_NAMES, STATE_NAMES, stevens_lewis_xdot
from smigc.f16 import control_derivatives as derivatives
from smigc.f16.tables import packed_tables

# --- 1. textbook check case (3rd ed. Table 3.5-2, data README 11.8) ---------------------------

CHECK_X = [500, 0.5, -0.2, -1, 1, -1, 0.7, -0.8, 0.9, 1000, 900, 10000, 90]
CHECK_U = [0.9, 20, -15, -20]
CHECK_XDOT = np.array(
    [
        -75.23724,
        -0.8813491,
        -0.4759990,
        2.505734,
        0.3250820,
        2.145926,
        12.62679,
        0.9649671,
        0.5809759,
        342.4439,
        -266.7707,
        248.1241,
        -58.68999,
    ]
)


def test_check_case_textbook_tables_all_13_entries():
    xd = stevens_lewis_xdot(CHECK_X, CHECK_U, xcg=0.4)
    assert xd.shape == (13,)
    rel = np.abs(xd / CHECK_XDOT - 1.0)
    assert rel.max() < 5e-7, dict(zip(STATE_NAMES, rel, strict=True))


def test_check_case_default_table_set_is_textbook():
    np.testing.assert_array_equal(
        stevens_lewis_xdot(CHECK_X, CHECK_U, xcg=0.4), stevens_lewis_xdot(CHECK_X, CHECK_U, xcg=0.4, tables="textbook")
    )


def test_check_case_aerobench_tables_pdot_rdot_off():
    xd = stevens_lewis_xdot(CHECK_X, CHECK_U, xcg=0.4, tables="aerobench")
    rel = np.abs(xd / CHECK_XDOT - 1.0)
    # README 11.8: p-dot 1.6 % and r-dot 0.5 % off with the AeroBench CL/CZ entries.
    assert round(100 * rel[6], 1) == 1.6
    assert round(100 * rel[8], 1) == 0.5
    others = np.delete(rel, [6, 8])
    assert others.max() < 5e-7


def test_check_case_xcg_matters():
    # The check case is at xcg 0.4; the default 0.35 must not reproduce the printed q-dot.
    xd = stevens_lewis_xdot(CHECK_X, CHECK_U)
    assert abs(xd[7] / CHECK_XDOT[7] - 1.0) > 1e-3


# --- 2. independent reference over random and special states --------------------------------


def _close(model, ref, tol=1e-9):
    ref = np.asarray(ref, dtype=float)
    return np.abs(model - ref) <= tol * np.maximum(1.0, np.abs(ref))


def _speed_of_sound(h):
    tau = 1.0 - 0.703e-5 * h
    return math.sqrt(1.4 * 1716.3 * (519.0 * tau if h < 35000.0 else 390.0))


def _random_states(rng, n):
    X = np.empty((n, 13))
    U = np.empty((n, 4))
    for i in range(n):
        h = rng.uniform(-500.0, 60000.0)
        mach = rng.uniform(0.08, 1.2)
        X[i] = [
            mach * _speed_of_sound(h),
            math.radians(rng.uniform(-20.0, 55.0)),
            math.radians(rng.uniform(-40.0, 40.0)),
            rng.uniform(-math.pi, math.pi),
            rng.uniform(-1.4, 1.4),
            rng.uniform(-math.pi, math.pi),
            rng.uniform(-2.0, 2.0),
            rng.uniform(-1.5, 1.5),
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1e5, 1e5),
            rng.uniform(-1e5, 1e5),
            h,
            rng.uniform(0.0, 100.0),
        ]
        U[i] = [rng.uniform(0.0, 1.0), rng.uniform(-25.0, 25.0), rng.uniform(-21.5, 21.5), rng.uniform(-30.0, 30.0)]
    return X, U


@pytest.mark.parametrize("tables", ["textbook", "aerobench"])
@pytest.mark.parametrize("xcg", [0.2, 0.3, 0.35, 0.4, 0.45])
def test_random_states_match_reference(ref, tables, xcg):
    rng = np.random.default_rng(int(round(xcg * 1000)) + (0 if tables == "textbook" else 7919))
    X, U = _random_states(rng, 60)
    XD = stevens_lewis_xdot(X, U, xcg=xcg, tables=tables)
    for i in range(X.shape[0]):
        expected = ref.xdot(X[i], U[i], xcg, tables)
        ok = _close(XD[i], expected)
        assert ok.all(), (X[i], U[i], np.array(STATE_NAMES)[~ok], XD[i][~ok], np.asarray(expected)[~ok])


def _special_states():
    """States exactly at breakpoints, at beta = 0, below sea level, at the engine switches."""
    base = np.array([600.0, 0.1, 0.05, 0.3, 0.2, 0.4, 0.3, -0.2, 0.1, 10.0, -20.0, 12000.0, 40.0])
    ubase = np.array([0.5, -3.0, 4.0, -6.0])
    out = []
    for a in range(-10, 50, 5):  # every alpha breakpoint (and -10, 45 edges)
        x = base.copy()
        x[1] = a / 57.29578
        out.append((x, ubase))
    for b in (-30, -20, -10, -5, 0, 5, 10, 15, 20, 25, 30):  # beta and |beta| breakpoints, beta = 0
        for a in (-10, 7.3, 45):
            x = base.copy()
            x[1] = a / 57.29578
            x[2] = b / 57.29578
            out.append((x, ubase))
    for de in (-25.0, -24.0, -12.0, 0.0, 12.0, 24.0, 25.0):  # elevator breakpoints and limits
        u = ubase.copy()
        u[1] = de
        out.append((base.copy(), u))
    for h in (-500.0, -0.5, 0.0, 10000.0, 34999.0, 35000.0, 35001.0, 50000.0, 60000.0):
        for m in (0.0001, 0.2, 0.4, 1.0, 1.2):
            x = base.copy()
            x[11] = h
            x[0] = max(m * _speed_of_sound(h), 1.0)
            out.append((x, ubase))
    for pa in (0.0, 25.0, 49.999, 50.0, 60.0, 100.0):  # power-lag branches
        for th in (0.0, 0.3, 0.77, 0.7700001, 0.9, 1.0):
            x = base.copy()
            x[12] = pa
            u = ubase.copy()
            u[0] = th
            out.append((x, u))
    x = base.copy()
    x[2] = 0.0
    x[6:9] = 0.0
    out.append((x, np.array([0.2, 0.0, 0.0, 0.0])))  # symmetric flight: lateral derivatives vanish
    return out


SPECIAL = _special_states()


@pytest.mark.parametrize("tables", ["textbook", "aerobench"])
@pytest.mark.parametrize("xcg", [0.3, 0.35, 0.4])
def test_breakpoint_and_edge_states_match_reference(ref, tables, xcg):
    X = np.array([s[0] for s in SPECIAL])
    U = np.array([s[1] for s in SPECIAL])
    XD = stevens_lewis_xdot(X, U, xcg=xcg, tables=tables)
    for i in range(len(SPECIAL)):
        expected = ref.xdot(X[i], U[i], xcg, tables)
        ok = _close(XD[i], expected)
        assert ok.all(), (X[i], U[i], np.array(STATE_NAMES)[~ok], XD[i][~ok], np.asarray(expected)[~ok])


def test_symmetric_flight_has_zero_lateral_derivatives():
    # q = 0: with q != 0 the engine's angular momentum couples into p-dot and r-dot.
    x = np.array([600.0, 0.1, 0.0, 0.0, 0.1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 5000.0, 30.0])
    xd = stevens_lewis_xdot(x, [0.4, -2.0, 0.0, 0.0])
    for name in ("beta", "phi", "psi", "p", "r", "east"):
        assert xd[STATE_NAMES.index(name)] == 0.0, name


def test_rolling_and_yawing_moment_odd_in_beta(ref):
    # sign(beta) * CL(|beta|): Cl and Cn flip sign with beta; check via p-dot at zero rates.
    for bdeg in (0.5, 7.0, 22.0, 35.0):
        for sgn in (1, -1):
            x = np.array([600.0, 0.15, sgn * bdeg / 57.29578, 0, 0.1, 0, 0, 0, 0, 0, 0, 8000.0, 30.0])
            u = np.array([0.4, -2.0, 0.0, 0.0])
            assert _close(stevens_lewis_xdot(x, u), ref.xdot(x, u)).all()


def test_negative_altitude_thrust_uses_001_ft(ref):
    # Below sea level the thrust is looked up at 0.01 ft, the air data at the true altitude.
    x = np.array([400.0, 0.05, 0.0, 0.0, 0.05, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -400.0, 20.0])
    u = np.array([0.3, -1.0, 0.0, 0.0])
    xd = stevens_lewis_xdot(x, u)
    assert _close(xd, ref.xdot(x, u)).all()
    x2 = x.copy()
    x2[11] = -10.0
    xd2 = stevens_lewis_xdot(x2, u)
    assert _close(xd2, ref.xdot(x2, u)).all()


@settings(max_examples=150, deadline=None)
@given(
    vt=st.floats(80.0, 1400.0),
    alpha_deg=st.floats(-20.0, 55.0),
    beta_deg=st.floats(-40.0, 40.0),
    rates=st.tuples(st.floats(-2, 2), st.floats(-2, 2), st.floats(-2, 2)),
    h=st.floats(-500.0, 60000.0),
    power=st.floats(0.0, 100.0),
    u=st.tuples(st.floats(0, 1), st.floats(-25, 25), st.floats(-21.5, 21.5), st.floats(-30, 30)),
    xcg=st.floats(0.0, 1.0),
)
def test_property_matches_reference(ref, vt, alpha_deg, beta_deg, rates, h, power, u, xcg):
    x = np.array([vt, alpha_deg / 57.29578, beta_deg / 57.29578, 0.4, -0.3, 2.0, *rates, 0.0, 0.0, h, power])
    xd = stevens_lewis_xdot(x, np.array(u), xcg=xcg)
    assert _close(xd, ref.xdot(x, u, xcg)).all()


# --- 3. batches --------------------------------------------------------------------------------


def test_batch_equals_row_by_row_exactly():
    rng = np.random.default_rng(3)
    X, U = _random_states(rng, 40)
    XD = stevens_lewis_xdot(X, U, xcg=0.3)
    assert XD.shape == (40, 13)
    for i in range(40):
        np.testing.assert_array_equal(XD[i], stevens_lewis_xdot(X[i], U[i], xcg=0.3))


def test_single_control_broadcasts_over_batch():
    rng = np.random.default_rng(4)
    X, _ = _random_states(rng, 25)
    u = np.array([0.6, -4.0, 3.0, 5.0])
    XD = stevens_lewis_xdot(X, u, tables="aerobench")
    np.testing.assert_array_equal(XD, stevens_lewis_xdot(X, np.tile(u, (25, 1)), tables="aerobench"))
    for i in range(25):
        np.testing.assert_array_equal(XD[i], stevens_lewis_xdot(X[i], u, tables="aerobench"))


def test_batch_of_one_and_list_inputs():
    XD = stevens_lewis_xdot([CHECK_X], CHECK_U, xcg=0.4)
    assert XD.shape == (1, 13)
    np.testing.assert_array_equal(
        XD[0], stevens_lewis_xdot(np.array(CHECK_X, float), np.array(CHECK_U, float), xcg=0.4)
    )


def test_inputs_not_modified():
    X = np.array([CHECK_X, CHECK_X], dtype=float)
    U = np.array([CHECK_U, CHECK_U], dtype=float)
    X0, U0 = X.copy(), U.copy()
    stevens_lewis_xdot(X, U)
    np.testing.assert_array_equal(X, X0)
    np.testing.assert_array_equal(U, U0)


def test_names():
    assert STATE_NAMES[0] == "VT" and STATE_NAMES[12] == "power" and len(STATE_NAMES) == 13
    assert CONTROL_NAMES == ("throttle", "elevator", "aileron", "rudder")


# --- 4. bad input ------------------------------------------------------------------------------


def _bad(x, u, match, **kw):
    with pytest.raises(ValueError, match=match):
        stevens_lewis_xdot(x, u, **kw)


@pytest.mark.parametrize(
    "x",
    [np.zeros(12), np.zeros(14), np.zeros((3, 12)), np.zeros((2, 13, 1)), np.float64(500.0), np.zeros((13, 2))],
    ids=["12", "14", "3x12", "3d", "scalar", "13x2"],
)
def test_wrong_state_shape(x):
    _bad(x, CHECK_U, r"x must have shape \(13,\)")


@pytest.mark.parametrize(
    "u", [np.zeros(3), np.zeros(5), np.zeros((2, 3)), np.zeros((1, 1, 4))], ids=["3", "5", "2x3", "3d"]
)
def test_wrong_control_shape(u):
    _bad(CHECK_X, u, r"u must have shape \(4,\)")


def test_non_numeric_input():
    _bad(["a"] * 13, CHECK_U, "x must be numeric")
    _bad(CHECK_X, [0.5, "up", 0, 0], "u must be numeric")


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
@pytest.mark.parametrize("index", [0, 1, 4, 11, 12])
def test_non_finite_state(bad, index):
    x = np.array(CHECK_X, float)
    x[index] = bad
    _bad(x, CHECK_U, "x contains NaN or inf")
    X = np.array([CHECK_X, x])
    _bad(X, CHECK_U, "x contains NaN or inf")


@pytest.mark.parametrize("bad", [np.nan, np.inf])
@pytest.mark.parametrize("index", [0, 1, 2, 3])
def test_non_finite_control(bad, index):
    u = np.array(CHECK_U, float)
    u[index] = bad
    _bad(CHECK_X, u, "u contains NaN or inf")


@pytest.mark.parametrize("vt", [0.0, -1.0, -500.0])
def test_non_positive_airspeed(vt):
    x = np.array(CHECK_X, float)
    x[0] = vt
    _bad(x, CHECK_U, "VT")
    _bad(np.array([CHECK_X, x]), CHECK_U, "VT")


def test_pitch_at_90_deg():
    x = np.array(CHECK_X, float)
    x[4] = math.pi / 2
    _bad(x, CHECK_U, "theta")


@pytest.mark.parametrize("tables", ["Textbook", "nasa", "", "aero bench"])
def test_unknown_table_set(tables):
    _bad(CHECK_X, CHECK_U, "unknown table set", tables=tables)


@pytest.mark.parametrize("xcg", [-0.01, 1.01, 35.0, np.nan, np.inf])
def test_xcg_out_of_range(xcg):
    _bad(CHECK_X, CHECK_U, r"xcg must be .*\[0, 1\]", xcg=xcg)


@pytest.mark.parametrize("xcg", [0.0, 1.0])
def test_xcg_range_inclusive(xcg, ref):
    assert _close(stevens_lewis_xdot(CHECK_X, CHECK_U, xcg=xcg), ref.xdot(CHECK_X, CHECK_U, xcg)).all()


def test_xcg_none_is_value_error():
    _bad(CHECK_X, CHECK_U, "xcg", xcg=None)


def test_mismatched_row_counts():
    X = np.array([CHECK_X] * 3, float)
    U = np.array([CHECK_U] * 2, float)
    _bad(X, U, "x has 3 rows but u has 2")
    _bad(CHECK_X, U, "single state but u has 2 rows")


# --- 7. control-effectiveness Jacobian ------------------------------------------------------


def _away_from_elevator_breakpoints(de):
    return min(abs(de - b) for b in (-24.0, -12.0, 0.0, 12.0, 24.0)) > 0.1


def _jacobian_cases():
    rng = np.random.default_rng(7)
    X, U = _random_states(rng, 80)
    cases = []
    for i in range(len(X)):
        if _away_from_elevator_breakpoints(U[i, 1]):
            cases.append((X[i], U[i], float(rng.choice([0.25, 0.3, 0.35, 0.4]))))
    # plus the trim-like region
    cases.append(
        (np.array([502.0, 0.037, 0.0, 0, 0.037, 0, 0, 0, 0, 0, 0, 0.0, 9.0]), np.array([0.14, -0.76, 0, 0]), 0.35)
    )
    return cases


@pytest.mark.parametrize("tables", ["textbook", "aerobench"])
def test_moment_control_jacobian_vs_central_differences(tables):
    T = packed_tables(tables)
    for x, u, xcg in _jacobian_cases():
        B = np.full(9, np.nan)
        derivatives.moment_control_jacobian(x, float(u[1]), xcg, T, B, 0)
        B = B.reshape(3, 3)
        fd = np.empty((3, 3))
        h = 0.01
        for col, idx in enumerate((2, 1, 3)):  # aileron, elevator, rudder
            up, um = u.copy(), u.copy()
            up[idx] += h
            um[idx] -= h
            fd[:, col] = (
                stevens_lewis_xdot(x, up, xcg=xcg, tables=tables)[6:9]
                - stevens_lewis_xdot(x, um, xcg=xcg, tables=tables)[6:9]
            ) / (2 * h)
        scale = np.abs(fd).max()
        assert scale > 0
        np.testing.assert_allclose(B, fd, rtol=1e-6, atol=1e-6 * scale, err_msg=str((x, u, xcg)))


def test_moment_control_jacobian_structure():
    # q-dot does not depend on aileron/rudder; p-dot, r-dot do not depend on elevator.
    T = packed_tables()
    x = np.array([700.0, 0.2, 0.1, 0, 0, 0, 0.1, 0.1, 0.1, 0, 0, 10000.0, 50.0])
    B = np.full(9, np.nan)
    derivatives.moment_control_jacobian(x, 3.0, 0.3, T, B, 0)
    B = B.reshape(3, 3)
    assert B[0, 1] == B[2, 1] == B[1, 0] == B[1, 2] == 0.0
    # Model signs (method.md): +aileron rolls left, +elevator pitches nose down, +rudder yaws left.
    assert B[0, 0] < 0 and B[1, 1] < 0 and B[2, 2] < 0


# --- lift coefficient kernels (used by trim's alpha guess and by the plant) --------------------


@pytest.mark.parametrize("tables", ["textbook", "aerobench"])
def test_lift_coefficient_kernels_against_reference(ref, tables):
    T = packed_tables(tables)
    tb = ref.tables(tables)
    rng = np.random.default_rng(21)
    checked = 0
    for _ in range(60):
        vt = rng.uniform(150, 1200)
        alpha = math.radians(rng.uniform(-20, 55))
        beta = math.radians(rng.uniform(-40, 40))
        q = rng.uniform(-1, 1)
        el = rng.uniform(-25, 25)

        def cl(a, vt=vt, beta=beta, q=q, el=el):
            cx, _, cz, *_ = ref.coefficients(tb, vt, a, beta, 0.0, q, 0.0, el, 0.0, 0.0, 0.35)
            return -cz * math.cos(a) + cx * math.sin(a)

        assert derivatives.lift_coefficient(vt, alpha, beta, q, el, T) == pytest.approx(cl(alpha), rel=1e-9, abs=1e-12)
        if min(abs(math.degrees(alpha) - b) for b in range(-10, 50, 5)) > 0.05:
            h = 1e-5
            slope = (cl(alpha + h) - cl(alpha - h)) / (2 * h)
            got = derivatives.lift_curve_slope(vt, alpha, beta, q, el, T)
            assert got == pytest.approx(slope, rel=1e-6, abs=1e-6)
            checked += 1
    assert checked > 40
