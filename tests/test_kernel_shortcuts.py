"""The engine's arithmetic shortcuts against the functions they replace (issue 12, 0.4).

RK4's stages take their sines, cosines and density factor from the step start's by angle
addition and short series (``kernels.stage_trig``); the LOS error is an ``atan2``; the loop and
the air block run without numba's reference counting on stack scratch (``smigc.stack``).
Each is checked here against an independent reference, with tolerances that a wrong series
coefficient, a sign slip or a wrong fallback would break.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numba import njit

from smigc.f16 import kernels, numerics
from smigc.laws.context import observe_into
from smigc.laws.observation import OBS, OBS_SIZE
from smigc.stack import stack_array

ULP = np.finfo(float).eps


@njit(cache=False)
def _shifted(s0, c0, a0, a):
    return kernels.shifted_trig(s0, c0, a0, a)


@njit(cache=False)
def _density(sigma0, alt0, alt):
    return kernels.shifted_density_factor(sigma0, alt0, alt)


@njit(cache=False)
def _stage(x0, x):
    return kernels.stage_trig(x0, kernels.state_trig(x0), x)


@njit(cache=False)
def _state(x):
    return kernels.state_trig(x)


def test_shifted_trig_matches_libm_within_2_ulp():
    rng = np.random.default_rng(12)
    a0 = rng.uniform(-100.0, 100.0, 20_000)  # headings accumulate: large angles too
    d = rng.uniform(-kernels.SMALL_ANGLE_RAD, kernels.SMALL_ANGLE_RAD, a0.size)
    worst = 0.0
    for x0, dx in zip(a0, d, strict=True):
        a = x0 + dx
        s, c = _shifted(math.sin(x0), math.cos(x0), x0, a)
        worst = max(worst, abs(s - math.sin(a)), abs(c - math.cos(a)))
    assert worst <= 2.5 * ULP, worst  # 2 ulp of a value <= 1 (a missing series term: ~1e-14)


def test_shifted_trig_falls_back_to_libm_beyond_the_series_range():
    a0, a = 0.3, 0.3 + 0.5
    s, c = _shifted(math.sin(a0), math.cos(a0), a0, a)
    assert (s, c) == (math.sin(a), math.cos(a))  # bit for bit: libm itself


def test_density_factor_series_matches_pow():
    rng = np.random.default_rng(3)
    alt0 = rng.uniform(0.0, 50_000.0, 5000)
    dalt = rng.uniform(-140.0, 140.0, alt0.size)  # |e| up to ~1e-3
    worst = 0.0
    for h0, dh in zip(alt0, dalt, strict=True):
        want = (1.0 - 0.703e-5 * (h0 + dh)) ** 4.14
        got = _density(kernels.density_factor(h0), h0, h0 + dh)
        worst = max(worst, abs(got - want) / want)
    # 8 ulp: the two round tfac differently and the exponent 4.14 amplifies that (libm's own
    # pow of the rounded tfac is ~2-3 ulp from the true value); a wrong binomial coefficient
    # shows at 1e-9 or worse (p e^2 at |e| = 1e-3)
    assert worst <= 8.0 * ULP, worst


def test_density_factor_falls_back_to_pow_for_large_climbs():
    h0, h = 10_000.0, 12_000.0
    assert _density(kernels.density_factor(h0), h0, h) == kernels.density_factor(h)


def test_stage_trig_equals_state_trig_to_round_off():
    x0 = np.array([600.0, 0.2, -0.05, 1.0, 0.3, 17.0, 1.0, 0.5, -0.2, 0.0, 0.0, 12_000.0, 60.0])
    x = x0.copy()
    x[1:6] += [0.004, -0.003, 0.02, -0.01, 0.008]
    x[11] += 2.5
    got, want = np.array(_stage(x0, x)), np.array(_state(x))
    np.testing.assert_allclose(got, want, rtol=0.0, atol=4.0 * ULP)
    assert _stage(x0, x0) == _state(x0)  # no increment: the values themselves


def _observe(x, target):
    """observe_into at state ``x`` (13 states, surfaces 0) against ``target`` (north, east, up, heading)."""
    from smigc.f16.tables import packed_tables

    obs, xd = np.zeros(OBS_SIZE), np.zeros(13)
    observe_into(
        x, np.zeros(3), 0.5, np.asarray(target, float), 0.0, 0.0, 0.35, packed_tables(), xd, obs,
        (1.0, 1.0, 1.0, 1.0), np.zeros(kernels.AIR_SIZE),
    )  # fmt: skip
    return obs


@pytest.mark.parametrize("angle_rad", [1e-12, 1e-9, 3e-7, 1e-3, 0.7, 2.5])
def test_los_error_is_exact_near_zero(angle_rad):
    """Chaser flying due north, level, wings level, alpha = beta = 0: its velocity axes are
    north-east-down, so a target at bearing ``angle_rad`` east of north has exactly that LOS
    error. acos(x_r / R) would give 0 (or ~1.5e-8) for the three small ones."""
    x = np.array([600.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 10_000.0, 50.0])
    R = 3000.0
    target = (R * math.cos(angle_rad), R * math.sin(angle_rad), 10_000.0, 0.0)
    got = _observe(x, target)[OBS.los_error_rad]
    assert got == pytest.approx(angle_rad, rel=1e-12, abs=0.0)


@njit(cache=False, _nrt=False)
def _stack_sum_nrt_free(x):
    a = stack_array(12)
    m = a.reshape((3, 4))
    for i in range(3):
        for j in range(4):
            m[i, j] = x[i] * (j + 1)
    s = 0.0
    for i in range(12):
        s += a[i]
    return s


@njit(cache=False)
def _stack_copy_counted(x):
    a = stack_array(3)
    a[:] = x[:3]
    return a.sum()


def test_stack_array_works_with_and_without_reference_counting():
    x = np.array([1.0, 2.0, 4.0, 8.0])
    assert _stack_sum_nrt_free(x) == 10.0 * 7.0  # (1 + 2 + 4) * (1 + 2 + 3 + 4)
    assert _stack_copy_counted(x) == 7.0


def test_stack_array_needs_a_constant_size():
    from numba.core.errors import TypingError

    @njit(cache=False)
    def bad(n):
        return stack_array(n)[0]

    with pytest.raises(TypingError, match="constant positive integer"):
        bad(3)


def test_run_steps_rejects_a_state_of_the_wrong_size():
    from smigc import engine as E
    from smigc import sim

    packed = sim.pack(sim._scenario("paper"))
    law = packed.controller
    sim.ensure_compiled(law)
    S = np.zeros(E.S_SIZE + 1)
    M = np.zeros(E.M_SIZE)
    with pytest.raises(ValueError, match="S_SIZE"):
        E.kernel()(
            type(law).compiled_step(), E.air_kernel(False), S, packed.controller_state.copy(), packed.params,
            __import__("smigc.f16.tables", fromlist=["packed_tables"]).packed_tables(), packed.law_params,
            packed.law_state.copy(), packed.air_params, packed.air_state.copy(), M, 0, 1, np.zeros((0, E.H_SIZE)),
        )  # fmt: skip


@njit(cache=False)
def _small_atan(t):
    return numerics._small_atan(t)


def test_small_atan_matches_libm_within_2_ulp():
    """The gust angles' arctangent series over its whole range |t| <= 1/16 (a wrong or missing
    term shows from t ~ 1e-3 on)."""
    for t in np.concatenate([np.linspace(-numerics.SMALL_TAN, numerics.SMALL_TAN, 20_001), [1e-300, -1e-9]]):
        assert abs(_small_atan(t) - math.atan(t)) <= 2.0 * ULP * abs(math.atan(t))


def _gust_reference(x, gust):
    """ΔV, Δα, Δβ straight from the definitions: u_a = u - u_g etc. then V, α, β of them."""
    vt, alpha, beta = x[0], x[1], x[2]
    u = vt * math.cos(alpha) * math.cos(beta) - gust[0]
    v = vt * math.sin(beta) - gust[1]
    w = vt * math.sin(alpha) * math.cos(beta) - gust[2]
    va = math.sqrt(u * u + v * v + w * w)
    return va - vt, math.remainder(math.atan2(w, u) - alpha, 2.0 * math.pi), math.asin(v / va) - beta


@pytest.mark.parametrize("scale_fps", [0.01, 5.0, 40.0, 300.0])
def test_gust_angles_equal_the_definitions(scale_fps):
    """Rotated into the velocity's axes and taken by series (small gusts) or libm (the 300 ft/s
    gusts, beyond 1/16): the same ΔV, Δα, Δβ as the definitions, to round-off of the angles
    themselves (the definitions lose digits subtracting two large angles; 1e-13 rad holds). Δα
    is the principal angle, in (-π, π]."""
    rng = np.random.default_rng(3)
    for _ in range(2000):
        x = np.zeros(13)
        x[0] = rng.uniform(200.0, 1000.0)
        x[1] = rng.uniform(-0.3, 0.8)
        x[2] = rng.uniform(-0.3, 0.3)
        gust = rng.normal(0.0, scale_fps, 3)
        air = np.zeros(kernels.AIR_SIZE)
        air[3:6] = gust
        kernels.gust_angles(x, air)
        dv, da, db = _gust_reference(x, gust)
        assert air[9] == pytest.approx(dv, abs=1e-11 * x[0])
        assert air[10] == pytest.approx(da, abs=1e-13)
        assert air[11] == pytest.approx(db, abs=1e-13)


def test_wrap_angle_is_exact_inside_and_reduces_by_whole_turns_outside():
    """laws.context.wrap_angle (PPG/DI's bank error): the identity on (-pi, pi], elsewhere the
    angle less the whole turns that bring it there, against a reference in exact rationals."""
    from fractions import Fraction

    from smigc.laws.context import wrap_angle

    rng = np.random.default_rng(3)
    inside = np.concatenate([rng.uniform(-math.pi, math.pi, 2000), [math.pi, np.nextafter(-math.pi, 0.0), 0.0, -0.0]])
    for a in inside:
        assert wrap_angle(a) == a
    two_pi = Fraction(2.0 * math.pi)  # the turn the reduction subtracts, as a double
    outside = np.concatenate([rng.uniform(-40.0, 40.0, 2000), [-math.pi, 3.0 * math.pi, -3.0 * math.pi, 7.0, -7.0]])
    for a in outside:
        w = wrap_angle(a)
        assert -math.pi < w <= math.pi
        turns = round((Fraction(a) - Fraction(w)) / two_pi)
        assert abs(Fraction(a) - turns * two_pi - Fraction(w)) <= 8 * ULP * max(abs(a), 1.0)
    assert math.isnan(wrap_angle(math.nan))
