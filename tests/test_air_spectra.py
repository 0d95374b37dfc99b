"""The generated turbulence against the MIL-F-8785C / MIL-HDBK-1797 spectra (Welch PSD, variance).

The reference spectra are written here from the standards, independently of the kernels'
filters: one-sided in ω (rad/s), ∫_0^∞ Φ dω = σ². One sequence of 2^21 steps of 0.01 s (5.8
flight hours at 500 ft/s, 5000 ft, moderate: σ = 10.43 ft/s, L = 1750 ft Dryden / 2500 ft von
Kármán) per model.

Tolerances and why:
- Welch, Hann segments of 2^15 samples (327.7 s), 50 % overlap: 127 segments, so one bin's
  estimate has a relative standard deviation of about 9 %. Bands of at least 32 bins bring it
  to 2-2.6 % in the lowest bands and 0.3 % at the top (measured over 12 seeds; their mean band
  ratio was within 0.5 % of 1), and a band is compared with the reference averaged over the
  same bins.
- Dryden: the discretisation is exact, so the sampled sequence has the aliased continuous
  spectrum Σ_m Φ(|f + m f_s|) exactly; bands within 10 % up to 0.4 f_s (4 σ of the estimate).
- von Kármán: the forming filters are MIL-HDBK-1797's rational approximation. Against the
  approximation's own |H|² (the discretisation's check): 10 % up to 0.4 f_s. Against the true
  von Kármán spectrum: 15 % over L ω / V ≤ 10, the range where the approximation is within 5 %
  of it (4 σ of the estimate, plus that).
- Variances: the estimate's relative standard deviation is about sqrt(2 τ_c / T) ≈ 1.8 % for
  u (τ_c = L / V = 3.5 s, T = 20 972 s); 6 % is over 3 σ. The rational von Kármán filters have
  3-4 % less variance than σ² by construction (their high-frequency roll-off is steeper), so
  they are held to 8 % of σ². The von Kármán q_g, r_g variances are checked against the
  approximation's; against the true spectrum they are about 45 % low (docs/air.md).
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.signal import welch

from smigc.air import TurbulenceConfig, initial_state, pack
from smigc.air import kernels as ak

STEP_S = 0.01
FS_HZ = 1.0 / STEP_S
N_STEPS = 2**21
NPERSEG = 2**15
V_FPS = 500.0
ALT_FT = 5000.0
B_FT = 30.0
SIGMA_FPS = 10.6 + (5000.0 - 3750.0) / (7500.0 - 3750.0) * (10.1 - 10.6)
"""MIL-F-8785C fig. 7, probability of exceedance 1e-3, between its 3750 and 7500 ft points."""
COLUMNS = {
    "u": ak.OUT.gust_u_fps,
    "v": ak.OUT.gust_v_fps,
    "w": ak.OUT.gust_w_fps,
    "p": ak.OUT.gust_p_rps,
    "q": ak.OUT.gust_q_rps,
    "r": ak.OUT.gust_r_rps,
}


# ---- the standards' spectra, one-sided in ω (rad/s) -----------------------------------------
def dryden(axis: str, omega, sigma=SIGMA_FPS, length=1750.0, v=V_FPS, b=B_FT):
    """MIL-F-8785C 3.7.2.1 Dryden spectra (and 3.7.2.2 rotary gusts, upper signs)."""
    x = length * omega / v
    if axis == "u":
        return sigma**2 * 2.0 * length / (math.pi * v) / (1.0 + x**2)
    lateral = sigma**2 * length / (math.pi * v) * (1.0 + 3.0 * x**2) / (1.0 + x**2) ** 2
    if axis in ("v", "w"):
        return lateral
    if axis == "p":
        spatial = 0.8 * (math.pi * length / (4.0 * b)) ** (1.0 / 3.0)
        return sigma**2 / (v * length) * spatial / (1.0 + (4.0 * b * omega / (math.pi * v)) ** 2)
    c = 4.0 if axis == "q" else 3.0
    return (omega / v) ** 2 / (1.0 + (c * b * omega / (math.pi * v)) ** 2) * lateral


def von_karman(axis: str, omega, sigma=SIGMA_FPS, length=2500.0, v=V_FPS, b=B_FT):
    """The true von Kármán spectra, MIL-F-8785C 3.7.2.1 (L_u = L_v = L_w = 2500 ft at altitude)."""
    x = 1.339 * length * omega / v
    if axis == "u":
        return sigma**2 * 2.0 * length / (math.pi * v) / (1.0 + x**2) ** (5.0 / 6.0)
    lateral = sigma**2 * length / (math.pi * v) * (1.0 + 8.0 / 3.0 * x**2) / (1.0 + x**2) ** (11.0 / 6.0)
    if axis in ("v", "w"):
        return lateral
    if axis == "p":
        return dryden("p", omega, sigma, length, v, b)
    c = 4.0 if axis == "q" else 3.0
    return (omega / v) ** 2 / (1.0 + (c * b * omega / (math.pi * v)) ** 2) * lateral


def von_karman_rational(axis: str, omega, sigma=SIGMA_FPS, length=2500.0, v=V_FPS, b=B_FT):
    """MIL-HDBK-1797's rational approximation of :func:`von_karman` (2 L_v, 2 L_w there = L here)."""
    z = 1j * length * omega / v
    if axis == "u":
        h = (1.0 + 0.25 * z) / (1.0 + 1.357 * z + 0.1987 * z**2)
        return sigma**2 * 2.0 * length / (math.pi * v) * np.abs(h) ** 2
    h = (1.0 + 2.7478 * z + 0.3398 * z**2) / (1.0 + 2.9958 * z + 1.9754 * z**2 + 0.1539 * z**3)
    lateral = sigma**2 * length / (math.pi * v) * np.abs(h) ** 2
    if axis in ("v", "w"):
        return lateral
    if axis == "p":
        return dryden("p", omega, sigma, length, v, b)
    c = 4.0 if axis == "q" else 3.0
    return (omega / v) ** 2 / (1.0 + (c * b * omega / (math.pi * v)) ** 2) * lateral


def sampled_psd_hz(spectrum, axis, f_hz, aliases=60):
    """One-sided PSD per Hz of the continuous process sampled at FS_HZ (aliases folded in)."""
    total = np.zeros_like(f_hz)
    for m in range(-aliases, aliases + 1):
        total += 2.0 * math.pi * spectrum(axis, 2.0 * math.pi * np.abs(f_hz + m * FS_HZ))
    return total


def variance(spectrum, axis):
    return quad(lambda w: spectrum(axis, w), 0.0, np.inf, limit=2000)[0]


def band_ratios(f_hz, measured, reference, f_max_hz, min_bins=32):
    """Measured / reference, each averaged over log-spaced bands of >= min_bins bins from bin 2."""
    ratios, centres = [], []
    i = 2
    top = np.searchsorted(f_hz, f_max_hz)
    while i + min_bins <= top:
        j = max(i + min_bins, int(i * 1.6))
        j = min(j, top)
        ratios.append(measured[i:j].mean() / reference[i:j].mean())
        centres.append(f_hz[i:j].mean())
        i = j
    return np.array(centres), np.array(ratios)


@functools.cache
def generated(model: str) -> np.ndarray:
    """The long sequence of one model (computed once per test session)."""
    spacing_m = V_FPS * STEP_S * 0.3048  # one field sample a step: the sequence is sampled at FS_HZ
    config = TurbulenceConfig(model=model, intensity="moderate", seed=11, sample_spacing_m=spacing_m)
    params = pack(None, config, None, STEP_S)
    state = initial_state(params)
    out = np.empty((N_STEPS, ak.AIR_OUT_SIZE))
    ak.air_sequence(params, state, 0, N_STEPS, ALT_FT, V_FPS, out)
    return out


@pytest.fixture(params=["dryden", "von-karman"])
def sequence(request):
    return request.param, generated(request.param)


def _welch(x):
    return welch(x, fs=FS_HZ, window="hann", nperseg=NPERSEG, noverlap=NPERSEG // 2, detrend=False)


@pytest.mark.parametrize("axis", list(COLUMNS))
def test_psd_matches_the_exact_sampled_model_spectrum(sequence, axis):
    """Dryden against its spectrum, von Kármán against its rational filters' |H|²: 10 % per band."""
    model, out = sequence
    f_hz, measured = _welch(out[:, COLUMNS[axis]])
    spectrum = dryden if model == "dryden" else von_karman_rational
    centres, ratios = band_ratios(f_hz, measured, sampled_psd_hz(spectrum, axis, f_hz), 0.4 * FS_HZ)
    assert len(ratios) >= 8
    worst = np.argmax(np.abs(ratios - 1.0))
    assert np.all(np.abs(ratios - 1.0) <= 0.10), f"{model} {axis}: {ratios[worst]:.3f} at {centres[worst]:.3g} Hz"


@pytest.mark.parametrize("axis", list(COLUMNS))
def test_von_karman_psd_matches_the_true_spectrum_where_the_approximation_holds(axis):
    """Against the true (irrational) von Kármán spectra, 15 % per band over L ω / V ≤ 10."""
    out = generated("von-karman")
    f_hz, measured = _welch(out[:, COLUMNS[axis]])
    f_max_hz = 0.4 * FS_HZ if axis == "p" else 10.0 * V_FPS / 2500.0 / (2.0 * math.pi)
    centres, ratios = band_ratios(f_hz, measured, sampled_psd_hz(von_karman, axis, f_hz), f_max_hz)
    assert len(ratios) >= 3
    worst = np.argmax(np.abs(ratios - 1.0))
    assert np.all(np.abs(ratios - 1.0) <= 0.15), f"{axis}: {ratios[worst]:.3f} at {centres[worst]:.3g} Hz"


@pytest.mark.parametrize("axis", list(COLUMNS))
def test_variance(sequence, axis):
    """u, v, w: σ² (6 % Dryden, 8 % von Kármán); p, q, r: the integral of their spectrum (6 %)."""
    model, out = sequence
    measured = out[:, COLUMNS[axis]].var()
    if axis in ("u", "v", "w"):
        expected, tol = SIGMA_FPS**2, (0.06 if model == "dryden" else 0.08)
    else:
        expected, tol = variance(dryden if model == "dryden" else von_karman_rational, axis), 0.06
    assert measured == pytest.approx(expected, rel=tol)


def test_von_karman_reference_spectra_integrate_to_sigma_squared():
    """The test's own reference spectra are normalised (guards the references themselves)."""
    for axis in ("u", "v", "w"):
        assert variance(von_karman, axis) == pytest.approx(SIGMA_FPS**2, rel=1e-4)
        assert variance(dryden, axis) == pytest.approx(SIGMA_FPS**2, rel=1e-6)


def test_roll_gust_sigma_matches_yeager():
    """σ_p = 1.9 σ_w / sqrt(L_w b) (Yeager, NASA CR-206937 eq. 8) is the Dryden p_g integral within 2 %."""
    assert math.sqrt(variance(dryden, "p")) == pytest.approx(1.9 * SIGMA_FPS / math.sqrt(1750.0 * B_FT), rel=0.02)
