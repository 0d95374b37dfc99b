"""The disturbance block: seeds, chunking, the 1−cosine gust, wind and shear, configs, the off switch."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numba import njit
from pydantic import ValidationError

from smigc import rng
from smigc.air import (
    AIR_OUT_SIZE,
    GustConfig,
    TurbulenceConfig,
    WindConfig,
    air_step,
    check_against_run,
    initial_state,
    pack,
    turbulence_seed,
)
from smigc.air import kernels as ak
from smigc.air.discretise import discretise
from smigc.rng import noise_normal, normal_draw

FT = 0.3048
STEP_S = 0.01
V_FPS = 500.0


def run(params, n, altitude_ft=3000.0, airspeed_fps=V_FPS, state=None, k0=0):
    state = initial_state(params) if state is None else state
    out = np.empty((n, AIR_OUT_SIZE))
    ak.air_sequence(params, state, k0, k0 + n, altitude_ft, airspeed_fps, out)
    return out, state


SPACING_M = V_FPS * STEP_S * FT
"""One field sample per call at the tests' airspeed, so that a call's output is a new sample."""


def turbulence(**kw):
    return pack(None, TurbulenceConfig(**{"sample_spacing_m": SPACING_M, **kw}), None, STEP_S)


# ---- seeds and chunking ---------------------------------------------------------------------
@pytest.mark.parametrize("model", ["dryden", "von-karman"])
def test_seed_reproduces_bit_for_bit_and_another_seed_differs(model):
    a, _ = run(turbulence(model=model, intensity="severe", seed=7), 5000)
    b, _ = run(turbulence(model=model, intensity="severe", seed=7), 5000)
    c, _ = run(turbulence(model=model, intensity="severe", seed=8), 5000)
    assert np.array_equal(a, b)
    assert np.all(np.abs(a[:, 3:] - c[:, 3:]).max(axis=0) > 0.0)
    assert np.all(np.isfinite(a))


@pytest.mark.parametrize("model", ["dryden", "von-karman"])
def test_independent_of_chunking(model):
    params = turbulence(model=model, intensity="moderate", seed=3)
    whole, _ = run(params, 3000)
    state = initial_state(params)
    parts, k = [], 0
    for size in (1, 136, 863, 1000, 999, 1):
        out, state = run(params, size, state=state, k0=k)
        parts.append(out)
        k += size
    assert np.array_equal(whole, np.vstack(parts))


def test_turbulence_stream_is_not_the_sensor_stream():
    """The same configured seed gives unrelated draws to sensors and turbulence."""
    assert turbulence_seed(0) != 0 and turbulence_seed(0) < 2**52
    assert float(turbulence_seed(5)) == turbulence_seed(5)
    params = turbulence(seed=0)
    assert params[ak.AIRP.turb_seed] == turbulence_seed(0)
    assert normal_draw(turbulence_seed(0), 4, 0) != noise_normal(0, 4, 0)


def test_normal_draw_is_standard_normal_and_counter_based():
    """Ziggurat draws are N(0, 1), uncorrelated across channels, Gaussian in their tails (the
    ziggurat's tail method and wedges included), and a function of the key only."""
    from scipy.stats import kstest

    assert normal_draw(99, 17, 5) == normal_draw(99, 17, 5)
    assert normal_draw(99, 17, 5) != normal_draw(99, 17, 6) != normal_draw(99, 18, 5)
    draws = _draws_grid(1, 100_000)
    assert np.abs(draws.mean(axis=0)).max() < 0.015  # 1-sigma 0.0032
    assert draws.std(axis=0) == pytest.approx([1.0, 1.0], abs=0.01)
    assert abs(np.corrcoef(draws.T)[0, 1]) < 0.015
    for column in draws.T:
        assert kstest(column, "norm").pvalue > 1e-3
    beyond_3 = np.mean(np.abs(draws) > 3.0)
    assert beyond_3 == pytest.approx(0.0026998, rel=0.15)  # 2.7e-3 of N(0, 1); 540 expected
    beyond_r = np.mean(np.abs(draws) > rng._ZIG_R)  # only the tail method makes these
    assert beyond_r == pytest.approx(2.0 * norm_sf(rng._ZIG_R), rel=0.5)  # 2.6e-4: 52 expected


def test_ziggurat_layers_have_equal_area():
    """Every strip of the ziggurat has the base strip's area (the construction is closed)."""
    X, F = rng._ZIG_X, rng._ZIG_F
    n = rng.ZIGGURAT_LAYERS
    areas = X[1:n] * (F[2 : n + 1] - F[1:n])  # strip i >= 1: width X[i], height f(X[i+1]) - f(X[i])
    base = X[0] * F[1]  # rectangle [0, r] plus the tail: v = X[0] f(r)
    assert np.allclose(areas, base, rtol=1e-9)
    assert X[n] == 0.0 and np.all(np.diff(X[: n + 1]) < 0.0)


@njit(cache=False)
def _draws_grid(seed, n):
    out = np.empty((n, 2))
    for k in range(n):
        out[k, 0] = rng.normal_draw(seed, k, 2)
        out[k, 1] = rng.normal_draw(seed, k, 3)
    return out


def norm_sf(x):
    return 0.5 * math.erfc(x / math.sqrt(2.0))


def test_starts_stationary():
    """The first samples already have the stationary spread (the filters start from P, not 0)."""
    firsts = np.array([run(turbulence(intensity="moderate", seed=s), 1)[0][0] for s in range(400)])
    sigma_fps = 9.6 + 1250.0 / 2000.0 * (10.6 - 9.6)  # moderate at 3000 ft
    assert firsts[:, 3:6].std(axis=0) == pytest.approx([sigma_fps] * 3, rel=0.12)  # 400 draws: 3.5 % 1-sigma


def test_low_altitude_variances_follow_the_standard():
    """300 ft, severe, Dryden: σ_w = 4.5 kt·1.6878 = 7.595 ft/s, σ_u = σ_w / 0.4239^0.4 = 10.21 ft/s."""
    out, _ = run(turbulence(intensity="severe", seed=1), 400_000, altitude_ft=300.0)
    d = 0.177 + 0.000823 * 300.0
    assert out[:, 5].std() == pytest.approx(7.5951, rel=0.04)
    assert out[:, 3].std() == pytest.approx(7.5951 / d**0.4, rel=0.04)
    assert out[:, 4].std() == pytest.approx(7.5951 / d**0.4, rel=0.04)


def test_explicit_sigma_and_length():
    params = pack(None, TurbulenceConfig(model="dryden", sigma_mps=2.0, length_m=300.0, seed=2), None, STEP_S)
    out, _ = run(params, 400_000, altitude_ft=100.0)  # altitude ignored with explicit σ, L
    assert out[:, 3:6].std(axis=0) == pytest.approx([2.0 / FT] * 3, rel=0.05)


def test_angular_switch():
    params = turbulence(angular=False, seed=4)
    out, _ = run(params, 2000)
    assert np.all(out[:, 6:9] == 0.0) and np.all(out[:, 3:6].std(axis=0) > 0.0)
    assert np.array_equal(out[:, 3], run(turbulence(seed=4), 2000)[0][:, 3])  # u does not depend on it


@pytest.mark.parametrize("model", ["dryden", "von-karman"])
def test_rotary_gusts_are_the_fields_gradients(model):
    """q_g = -(s/V)/(1 + 4bs/πV) w_g and r_g = +(s/V)/(1 + 3bs/πV) v_g (MIL-F-8785C, upper signs):
    against the same lag applied to the sequence's own derivative, correlations beyond ±0.9."""
    out, _ = run(turbulence(model=model, intensity="moderate", seed=3), 100_000, altitude_ft=5000.0)
    for column, gust, tau_s, sign in (
        (7, 5, 4.0 * 30.0 / (math.pi * V_FPS), -1.0),
        (8, 4, 3.0 * 30.0 / (math.pi * V_FPS), 1.0),
    ):
        rate = np.gradient(out[:, gust], STEP_S) / V_FPS
        a = math.exp(-STEP_S / tau_s)
        lagged = np.zeros_like(rate)
        for k in range(1, len(rate)):
            lagged[k] = a * lagged[k - 1] + (1.0 - a) * rate[k]
        assert sign * np.corrcoef(out[:, column], lagged)[0, 1] > 0.9


# ---- time-varying airspeed and altitude -------------------------------------------------------
def fly(params, speeds_fps, altitudes_ft, distance0_ft=0.0):
    """air_step along a flight of the given per-call airspeeds and altitudes (distance by the
    rectangle rule, as the engine does); returns the outputs, the distances and the state."""
    state = initial_state(params)
    out = np.empty(AIR_OUT_SIZE)
    outs, distances = [], []
    d = distance0_ft
    for k, (v, h) in enumerate(zip(speeds_fps, altitudes_ft, strict=True)):
        air_step(params, state, k, k * STEP_S, h, v, d, out)
        outs.append(out.copy())
        distances.append(d)
        d += v * STEP_S
    return np.array(outs), np.array(distances), state


def test_coefficients_refresh_when_the_altitude_changes_and_never_for_speed():
    params = turbulence(model="von-karman", intensity="moderate", seed=5)
    n = 3000
    speeds = 400.0 + 200.0 * np.arange(n) / n
    climb = 500.0 + 3000.0 * np.arange(n) / n  # across the low, medium and high altitude models
    out, _, state = fly(params, speeds, climb)
    assert np.all(np.isfinite(out))
    assert 20 < state[ak.AIRS.refreshes] < 400
    _, _, level = fly(params, speeds, np.full(n, 3000.0))
    assert level[ak.AIRS.refreshes] == 1  # the filters are stepped in distance: V never refreshes them
    params_every = params.copy()
    params_every[ak.AIRP.refresh_tol] = 0.0
    _, _, every = fly(params_every, np.full(50, 500.0), np.full(50, 3000.0))
    assert every[ak.AIRS.refreshes] == 50


@pytest.mark.parametrize("model", ["dryden", "von-karman"])
def test_the_field_is_frozen_whatever_the_speed(model):
    """Flown at 300, 700 and 1500 ft/s (3, 7 and 15 ft a call against a 10 ft spacing: calls
    that pass no sample, one, or two), the aircraft meets the same field at the same distance,
    bit for bit, rotary gusts included (they are gradients of the field in distance)."""
    params = pack(None, TurbulenceConfig(model=model, intensity="moderate", seed=9), None, STEP_S)
    spacing_ft = params[ak.AIRP.spacing_ft]
    assert spacing_ft == pytest.approx(10.0)  # a third of the F-16's 30 ft wingspan
    fields = []
    for v in (300.0, 700.0, 1500.0):
        n = int(6000.0 / (v * STEP_S))
        out, d, _ = fly(params, np.full(n, v), np.full(n, 4000.0), distance0_ft=123.0)
        sample = np.floor((d - 123.0) / spacing_ft + 1e-9).astype(int)
        first = np.unique(sample, return_index=True)[1]
        fields.append(dict(zip(sample[first], out[first, 3:9], strict=True)))
    slow, mid, fast = fields
    common = sorted(set(slow) & set(mid) & set(fast))
    assert len(common) > 250 and len(fast) < len(mid) == len(slow)  # 15 ft a call skips samples
    for j in common:
        assert np.array_equal(slow[j], mid[j]) and np.array_equal(slow[j], fast[j])
    assert len({tuple(v) for v in slow.values()}) == len(slow)  # every sample is a new draw


def test_sample_spacing_changes_the_field_but_not_its_statistics():
    """A 5 ft spacing samples the same spectrum twice as densely: another sequence with the
    standard's σ_w."""
    n = 200_000
    coarse = pack(None, TurbulenceConfig(intensity="moderate", seed=21), None, STEP_S)
    fine = pack(None, TurbulenceConfig(intensity="moderate", seed=21, sample_spacing_m=1.524), None, STEP_S)
    a, _, _ = fly(coarse, np.full(n, 1000.0), np.full(n, 5000.0))  # 10 ft a call: every sample
    b, _, _ = fly(fine, np.full(n, 500.0), np.full(n, 5000.0))  # 5 ft a call: every sample
    sigma_w = 10.6 + 1250.0 / 3750.0 * (10.1 - 10.6)
    assert a[:, 5].std() == pytest.approx(sigma_w, rel=0.08)
    assert b[:, 5].std() == pytest.approx(sigma_w, rel=0.08)
    assert not np.allclose(a[:1000, 5], b[:1000, 5])


def test_variance_holds_while_the_airspeed_varies():
    """V swept 350..650 ft/s (period 20 s): σ_w stays the standard's, with no refresh after the
    first (the field is stepped in distance).

    400 000 steps: the sample σ has a relative standard deviation of about 2 %; 8 % tolerance.
    """
    params = turbulence(intensity="moderate", seed=21)
    n = 400_000
    speeds = 500.0 + 150.0 * np.sin(2.0 * np.pi * np.arange(n) / 2000.0)
    out, _, state = fly(params, speeds, np.full(n, 5000.0))
    assert out[:, 5].std() == pytest.approx(10.6 + 1250.0 / 3750.0 * (10.1 - 10.6), rel=0.08)
    assert state[ak.AIRS.refreshes] == 1


def test_discretisation_is_exact_for_a_first_order_filter():
    """Φ = e^{-dt/τ} and Q_d = b² τ / 2 (1 − e^{-2 dt/τ}) for dx = -x/τ dt + b dW."""
    tau, b, dt = 0.37, 2.5, 0.05
    A = np.zeros((4, 4))
    A[0, 0] = -1.0 / tau
    B = np.zeros(4)
    B[0] = b
    Phi, Qd = np.zeros((4, 4)), np.zeros((4, 4))
    discretise(A, B, 1, dt, Phi, Qd)
    assert Phi[0, 0] == pytest.approx(math.exp(-dt / tau), rel=1e-14)
    assert Qd[0, 0] == pytest.approx(b * b * tau / 2.0 * (1.0 - math.exp(-2.0 * dt / tau)), rel=1e-13)


def test_discretisation_matches_van_loan():
    """A stiff 3-state system (needs squarings) against scipy's expm of Van Loan's block matrix."""
    from scipy.linalg import expm

    A3 = np.array([[-0.3, 1.0, 0.0], [0.0, -2.0, 1.0], [0.5, 0.0, -40.0]])
    B3 = np.array([0.0, 0.3, 7.0])
    dt = 0.05
    A = np.zeros((4, 4))
    A[:3, :3] = A3
    B = np.zeros(4)
    B[:3] = B3
    Phi, Qd = np.zeros((4, 4)), np.zeros((4, 4))
    discretise(A, B, 3, dt, Phi, Qd)
    M = np.zeros((6, 6))
    M[:3, :3] = -A3
    M[:3, 3:] = np.outer(B3, B3)
    M[3:, 3:] = A3.T
    F = expm(M * dt)
    phi_ref = F[3:, 3:].T
    assert Phi[:3, :3] == pytest.approx(phi_ref, rel=1e-11, abs=1e-14)
    assert Qd[:3, :3] == pytest.approx(phi_ref @ F[:3, 3:], rel=1e-9, abs=1e-14)


# ---- discrete gust ---------------------------------------------------------------------------
@pytest.mark.parametrize("shape", ["one-minus-cosine-bump", "one-minus-cosine"])
def test_one_minus_cosine_gust_shape_and_peak(shape):
    gust = GustConfig(start_s=1.0, length_m=120.0, amplitude_mps=-6.0, direction="w", shape=shape)
    params = pack(None, None, gust, STEP_S)
    out, _ = run(params, 300)
    t = np.arange(300) * STEP_S
    x_ft = np.clip((t - 1.0) * V_FPS, 0.0, None)
    length_ft = 120.0 / FT
    if shape == "one-minus-cosine-bump":
        expected = np.where(x_ft < length_ft, 0.5 * (1.0 - np.cos(2.0 * np.pi * x_ft / length_ft)), 0.0)
    else:
        expected = np.where(x_ft < length_ft, 0.5 * (1.0 - np.cos(np.pi * x_ft / length_ft)), 1.0)
    expected = np.where(t < 1.0 - 1e-12, 0.0, expected) * (-6.0 / FT)
    assert out[:, 5] == pytest.approx(expected, abs=1e-9)
    assert np.all(out[:, [0, 1, 2, 3, 4, 6, 7, 8]] == 0.0)
    assert out[:, 5].min() == pytest.approx(-6.0 / FT, rel=1e-3)  # the peak, sampled within 5 ft of it
    if shape == "one-minus-cosine-bump":
        peak_k = int(np.argmin(out[:, 5]))
        assert (peak_k * STEP_S - 1.0) * V_FPS == pytest.approx(length_ft / 2.0, abs=V_FPS * STEP_S)


def test_gust_on_a_frozen_aircraft_changes_alpha_by_atan_wg_over_v():
    """Level, α = 0: an updraft of 6 m/s (w_g = -6 m/s, air moving up) raises α by atan(6 / V) at the peak."""
    params = pack(None, None, GustConfig(start_s=0.0, length_m=100.0, amplitude_mps=-6.0), STEP_S)
    out, _ = run(params, 200)
    u_fps, w_fps = V_FPS, 0.0
    alpha = np.arctan2(w_fps - out[:, 5], u_fps - out[:, 3])
    assert alpha.max() == pytest.approx(math.atan(6.0 / FT / V_FPS), rel=1e-3)


def test_gust_along_a_vector_is_normalised():
    gust = GustConfig(start_s=0.0, length_m=50.0, amplitude_mps=3.0, direction=(0.0, 3.0, 4.0))
    out, _ = run(pack(None, None, gust, STEP_S), 200)
    peak = np.argmax(np.abs(out[:, 5]))
    assert out[peak, 3:6] / np.linalg.norm(out[peak, 3:6]) == pytest.approx([0.0, 0.6, 0.8])


# ---- steady wind and shear ------------------------------------------------------------------
def test_meteorological_direction_and_vertical():
    params = pack(WindConfig(speed_mps=10.0, from_deg=270.0, vertical_mps=2.0), None, None, STEP_S)
    out, _ = run(params, 3)
    assert out[0, :3] == pytest.approx([0.0, 10.0 / FT, -2.0 / FT], abs=1e-9)  # from the west: blows east
    params = pack(WindConfig(speed_mps=10.0, from_deg=45.0), None, None, STEP_S)
    out, _ = run(params, 1)
    assert out[0, :2] == pytest.approx([-10.0 / FT / math.sqrt(2.0)] * 2)
    assert np.all(out[:, 3:] == 0.0)


def test_log_and_power_shear_profiles():
    ref_m, z0_m = 6.096, 0.6096
    log = pack(WindConfig(speed_mps=10.0, from_deg=180.0, shear="log"), None, None, STEP_S)
    power = pack(WindConfig(speed_mps=10.0, from_deg=180.0, shear="power", shear_exponent=0.2), None, None, STEP_S)
    capped = pack(
        WindConfig(speed_mps=10.0, from_deg=180.0, shear="power", shear_exponent=0.2, shear_ceiling_m=300.0),
        None,
        None,
        STEP_S,
    )
    out = np.empty(3)
    for h_m in (0.3, 6.096, 30.0, 300.0, 3000.0):
        ak.wind_ned_fps(log, h_m / FT, out)
        expected = 10.0 * math.log(h_m / z0_m) / math.log(ref_m / z0_m) if h_m > z0_m else 0.0
        assert out[0] * FT == pytest.approx(expected, abs=1e-9), h_m  # north (from the south)
        ak.wind_ned_fps(power, h_m / FT, out)
        assert out[0] * FT == pytest.approx(10.0 * (h_m / ref_m) ** 0.2), h_m
        ak.wind_ned_fps(capped, h_m / FT, out)
        assert out[0] * FT == pytest.approx(10.0 * (min(h_m, 300.0) / ref_m) ** 0.2), h_m


def test_shear_gradient_is_the_profiles_derivative():
    params = pack(WindConfig(speed_mps=10.0, from_deg=200.0, shear="log"), None, None, STEP_S)
    grad, lo, hi = np.empty(3), np.empty(3), np.empty(3)
    for h in (30.0, 300.0, 3000.0):
        ak.wind_gradient_ned_per_s(params, h, grad)
        ak.wind_ned_fps(params, h - 0.01, lo)
        ak.wind_ned_fps(params, h + 0.01, hi)
        assert grad[:2] == pytest.approx((hi[:2] - lo[:2]) / 0.02, rel=1e-6)


# ---- everything off ---------------------------------------------------------------------------
def test_everything_off_is_a_flag_and_zeros():
    for params in (
        pack(None, None, None, STEP_S),
        pack(WindConfig(), TurbulenceConfig(model="none"), GustConfig(amplitude_mps=0.0), STEP_S),
    ):
        assert params[ak.AIRP.on] == 0.0
        state = initial_state(params)
        before = state.copy()
        out = np.full(AIR_OUT_SIZE, 7.0)
        air_step(params, state, 0, 0.0, 1000.0, 500.0, 0.0, out)
        assert np.all(out == 0.0) and np.array_equal(state, before)


# ---- configs ----------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("model", "data", "field"),
    [
        (WindConfig, {"speed_mps": -1.0}, "speed_mps"),
        (WindConfig, {"from_deg": float("nan")}, "from_deg"),
        (WindConfig, {"shear": "cubic"}, "shear"),
        (WindConfig, {"shear_exponent": 0.0}, "shear_exponent"),
        (WindConfig, {"reference_altitude_m": 0.0}, "reference_altitude_m"),
        (WindConfig, {"shear": "log", "roughness_length_m": 10.0}, "roughness_length_m"),
        (WindConfig, {"speed": 3.0}, "speed"),
        (TurbulenceConfig, {"model": "kolmogorov"}, "model"),
        (TurbulenceConfig, {"intensity": "extreme"}, "intensity"),
        (TurbulenceConfig, {"sigma_mps": 1.0}, "length_m"),
        (TurbulenceConfig, {"length_m": 100.0}, "sigma_mps"),
        (TurbulenceConfig, {"sigma_mps": 1.0, "length_m": 100.0, "intensity": "light"}, "intensity"),
        (TurbulenceConfig, {"sigma_mps": -1.0, "length_m": 100.0}, "sigma_mps"),
        (TurbulenceConfig, {"seed": -1}, "seed"),
        (TurbulenceConfig, {"angular": "sometimes"}, "angular"),
        (TurbulenceConfig, {"sample_spacing_m": 0.0}, "sample_spacing_m"),
        (TurbulenceConfig, {"sample_spacing_m": float("nan")}, "sample_spacing_m"),
        (TurbulenceConfig, {"sample_spacing_m": 12.0}, "sample_spacing_m"),  # beyond the 9.1 m wingspan
        (GustConfig, {"length_m": 0.0}, "length_m"),
        (GustConfig, {"start_s": -1.0}, "start_s"),
        (GustConfig, {"amplitude_mps": float("inf")}, "amplitude_mps"),
        (GustConfig, {"direction": "x"}, "direction"),
        (GustConfig, {"direction": (0.0, 0.0, 0.0)}, "direction"),
    ],
)
def test_bad_config_names_the_field(model, data, field):
    with pytest.raises(ValidationError) as info:
        model(**data)
    text = str(info.value)
    locs = [".".join(str(p) for p in e["loc"]) for e in info.value.errors()]
    assert any(field in loc for loc in locs) or field in text, text


def test_configs_are_frozen():
    wind = WindConfig(speed_mps=3.0)
    with pytest.raises(ValidationError):
        wind.speed_mps = 4.0


def test_run_dependent_rules_name_the_field():
    gust = GustConfig(start_s=10.0, length_m=2000.0)
    check_against_run(gust, duration_s=30.0, airspeed_mps=150.0)  # 3000 m flown after the start
    with pytest.raises(ValueError, match=r"^gust\.length_m: "):
        check_against_run(gust, duration_s=20.0, airspeed_mps=150.0)
    with pytest.raises(ValueError, match=r"^gust\.start_s: "):
        check_against_run(GustConfig(start_s=40.0), duration_s=30.0, airspeed_mps=150.0)
    with pytest.raises(ValueError, match=r"^wind\.shear_ceiling_m: "):
        check_against_run(None, 30.0, 150.0, wind=WindConfig(shear="power", shear_ceiling_m=3.0))
    check_against_run(None, 30.0, 150.0)


def test_pack_rejects_a_bad_step():
    with pytest.raises(ValueError, match="^step_s:"):
        pack(None, None, None, 0.0)
    with pytest.raises(ValueError, match="^air_params:"):
        initial_state(np.zeros(3))


@njit(cache=False)
def _stream_grid(seed, n):
    out = np.empty((n, 3))
    for k in range(n):
        key = rng.draw_key(seed, k, 0)
        out[k, 0] = rng.stream_normal(key, 0)
        out[k, 1] = rng.stream_normal(key, 1)
        out[k, 2] = rng.stream_normal(key, 10)
    return out


def test_stream_draws_are_standard_normal_and_independent():
    """The turbulence's draws (one key per field sample, then SplitMix64's stream from it):
    N(0, 1) within the estimate's spread, uncorrelated across the stream and across keys, with
    the ziggurat's tail; one hash a draw where :func:`normal_draw`'s channels take two."""
    from scipy.stats import kstest

    draws = _stream_grid(5, 100_000)
    assert np.abs(draws.mean(axis=0)).max() < 0.015
    assert draws.std(axis=0) == pytest.approx([1.0, 1.0, 1.0], abs=0.01)
    c = np.corrcoef(draws.T)
    assert np.abs(c[np.triu_indices(3, 1)]).max() < 0.015
    assert abs(np.corrcoef(draws[1:, 0], draws[:-1, 0])[0, 1]) < 0.015  # key k against k - 1
    for column in draws.T:
        assert kstest(column, "norm").pvalue > 1e-3
    assert np.mean(np.abs(draws) > 3.0) == pytest.approx(0.0026998, rel=0.15)
    assert draws[7, 0] == normal_draw(5, 7, 0)  # the stream's draw 0 is channel 0's draw
    assert draws[7, 1] != normal_draw(5, 7, 1)  # later draws follow the key's stream, not the channels
