"""Range keeper (method.md, "Range keeping"): the thrust-table inversion and the braking
profile, checked with the forward engine model (``kernels.thrust``, ``throttle_gearing``)
and an SI transcription of the profile."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from smigc import RangeKeeper
from smigc import engine as E
from smigc.f16 import kernels
from smigc.f16.tables import packed_tables
from smigc.laws import context as cc
from smigc.laws.observation import OBS, OBS_SIZE
from smigc.laws.range_keeper import range_keeper_throttle, throttle_for_thrust
from smigc.scenario import load_scenario
from smigc.sim import pack

T = packed_tables("textbook")
FT = 0.3048
MASS_SLUG = 1.0 / 1.57e-3
G = 32.17


def steady_thrust(throttle, alt, mach):
    """Thrust (lbf) once the engine has settled at the power this throttle commands."""
    return kernels.thrust(kernels.throttle_gearing(throttle), alt, mach, T)


def levels(alt, mach):
    return tuple(kernels.thrust(p, alt, mach, T) for p in (0.0, 50.0, 100.0))


envelope = dict(alt=st.floats(0.0, 45000.0), mach=st.floats(0.1, 1.0))


@settings(max_examples=300, deadline=None)
@given(frac=st.floats(0.0, 1.0), **envelope)
def test_throttle_for_thrust_inverts_the_thrust_tables(frac, alt, mach):
    idle, mil, mx = levels(alt, mach)
    assert idle < mil < mx
    request = idle + frac * (mx - idle)
    thr = throttle_for_thrust(request, alt, mach, T)
    assert 0.0 <= thr <= 1.0
    assert steady_thrust(thr, alt, mach) == pytest.approx(request, rel=1e-10, abs=1e-7)


@settings(max_examples=100, deadline=None)
@given(excess=st.floats(1e-3, 1e5), **envelope)
def test_throttle_for_thrust_limits_to_0_and_1(excess, alt, mach):
    idle, _, mx = levels(alt, mach)
    assert throttle_for_thrust(idle - excess, alt, mach, T) == 0.0
    assert throttle_for_thrust(mx + excess, alt, mach, T) == 1.0


def test_throttle_for_thrust_is_monotonic_and_continuous_across_military():
    alt, mach = 1719.0, 0.45
    idle, mil, mx = levels(alt, mach)
    req = np.linspace(idle - 100.0, mx + 100.0, 4001)
    thr = np.array([throttle_for_thrust(r, alt, mach, T) for r in req])
    assert np.all(np.diff(thr) >= 0.0)
    assert np.max(np.diff(thr)) < 2e-3  # no jump at military power (throttle 0.77)
    assert throttle_for_thrust(mil, alt, mach, T) == pytest.approx(50.0 / 64.94, abs=1e-6)


# ---------------------------------------------------------------------------------------
# The braking profile
# ---------------------------------------------------------------------------------------
def delta_speed_mps(e_m, rk: RangeKeeper):
    """dV = sign(e) min(k_R |e|, sqrt(2 a_d |e|)), limited to [-40, +60] m/s (SI)."""
    mag = min(rk.range_gain_per_s * abs(e_m), math.sqrt(2.0 * rk.braking_decel_mps2 * abs(e_m)))
    dv = math.copysign(mag, e_m) if e_m != 0.0 else 0.0
    return min(max(dv, rk.min_delta_speed_mps), rk.max_delta_speed_mps)


@pytest.fixture(scope="module")
def base_ctx():
    packed = pack(load_scenario("paper"))
    obs, _ = cc.observe(
        packed.state,
        packed.trim_throttle,
        packed.params[E.PAR.target_speed_fps],
        packed.params[E.PAR.target_flight_path_rad],
        0.35,
        T,
    )
    assert obs.shape == (OBS_SIZE,)
    return obs


RANGE_KEEPERS = [
    RangeKeeper(),
    RangeKeeper(desired_range_m=350.0, range_gain_per_s=0.3, speed_gain_per_s=1.2, braking_decel_mps2=2.0),
    RangeKeeper(desired_range_m=9000.0, range_gain_per_s=0.05, speed_gain_per_s=0.2, braking_decel_mps2=0.5),
]
# errors e = R - R_d in m: linear and square-root branches, both signs, and both limits
ERRORS_M = [3.0, 15.0, 120.0, 500.0, 2000.0, 20000.0, -5.0, -60.0, -150.0, -190.0, -8000.0]


@pytest.mark.parametrize("rk", RANGE_KEEPERS)
@pytest.mark.parametrize("gamma_deg, alpha_deg, beta_deg", [(0.0, 2.0, 0.0), (8.0, 6.0, 1.5), (-5.0, 1.0, -3.0)])
def test_braking_profile_and_speed_inversion(base_ctx, rk, gamma_deg, alpha_deg, beta_deg):
    """Thrust at the returned throttle = (m Vdot_c + D + m g sin(gamma)) / (cos(alpha) cos(beta))."""
    rd, k_r, k_v, a_d, dv_min, dv_max = rk.pack()
    branches = set()
    for e_m in ERRORS_M:
        if rk.desired_range_m + e_m <= 1.0:
            continue
        dv = delta_speed_mps(e_m, rk)
        branches.add(
            "max"
            if dv == rk.max_delta_speed_mps
            else "min"
            if dv == rk.min_delta_speed_mps
            else "lin"
            if abs(dv) == pytest.approx(rk.range_gain_per_s * abs(e_m))
            else "sqrt"
        )
        ctx = base_ctx.copy()
        ctx[OBS.range_ft] = (rk.desired_range_m + e_m) / FT
        ctx[OBS.target_speed_along_los_fps] = 140.0 / FT
        ctx[OBS.gamma_rad] = math.radians(gamma_deg)
        ctx[OBS.alpha_rad] = math.radians(alpha_deg)
        ctx[OBS.beta_rad] = math.radians(beta_deg)
        # the observation carries the cosines and sines of these angles too (the laws reuse them)
        ctx[OBS.sin_gamma], ctx[OBS.cos_gamma] = math.sin(ctx[OBS.gamma_rad]), math.cos(ctx[OBS.gamma_rad])
        ctx[OBS.sin_alpha], ctx[OBS.cos_alpha] = math.sin(ctx[OBS.alpha_rad]), math.cos(ctx[OBS.alpha_rad])
        ctx[OBS.sin_beta], ctx[OBS.cos_beta] = math.sin(ctx[OBS.beta_rad]), math.cos(ctx[OBS.beta_rad])
        ctx[OBS.drag_lbf] = 2500.0
        idle, _, mx = levels(ctx[OBS.altitude_ft], ctx[OBS.mach])
        ca_cb = math.cos(ctx[OBS.alpha_rad]) * math.cos(ctx[OBS.beta_rad])
        for wanted in (idle + 0.3 * (mx - idle), idle + 0.8 * (mx - idle)):
            v_cmd = (140.0 + dv) / FT
            vdot = (wanted * ca_cb - ctx[OBS.drag_lbf] - MASS_SLUG * G * math.sin(ctx[OBS.gamma_rad])) / MASS_SLUG
            ctx[OBS.speed_fps] = v_cmd - vdot / rk.speed_gain_per_s  # so that the request is ``wanted``
            thr = range_keeper_throttle(ctx, rd, k_r, k_v, a_d, dv_min, dv_max, T)
            got = steady_thrust(thr, ctx[OBS.altitude_ft], ctx[OBS.mach])
            assert got == pytest.approx(wanted, rel=1e-9), (e_m, wanted)
        # far too fast / far too slow for the profile: idle / full throttle
        ctx[OBS.speed_fps] = v_cmd + 400.0
        assert range_keeper_throttle(ctx, rd, k_r, k_v, a_d, dv_min, dv_max, T) == 0.0
        ctx[OBS.speed_fps] = v_cmd - 400.0
        assert range_keeper_throttle(ctx, rd, k_r, k_v, a_d, dv_min, dv_max, T) == 1.0
    if rk is RANGE_KEEPERS[0]:
        assert {"lin", "sqrt", "max"} <= branches
    if rk is RANGE_KEEPERS[2]:
        assert "min" in branches


def test_range_keeper_packs_si_into_model_units():
    rk = RangeKeeper(desired_range_m=200.0, braking_decel_mps2=0.8)
    rd, k_r, k_v, a_d, dv_min, dv_max = rk.pack()
    assert rd == pytest.approx(200.0 / FT, rel=1e-14)
    assert (k_r, k_v) == (0.1, 0.5)
    assert a_d == pytest.approx(0.8 / FT, rel=1e-14)
    assert dv_min == pytest.approx(-40.0 / FT, rel=1e-14)
    assert dv_max == pytest.approx(60.0 / FT, rel=1e-14)
    assert rk.tuning_parameters == 0
