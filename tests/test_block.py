"""The lane-block engine (smigc.block): its SIMD integration equals the single run's, bit for bit.

Whole batches against single runs are in test_batch.py (members, histories, durations,
thread counts, order); here the integration step itself on states built to reach every
path: actuators on and off, model error, gusts and wind, a partial block, and rates high
enough that a stage's angle leaves the series' range (the scalar fallback).
"""

from __future__ import annotations

import platform
import re

import numpy as np
import pytest
from numba import njit

from smigc import block
from smigc import engine as E
from smigc.f16 import kernels
from smigc.f16.tables import packed_tables
from smigc.laws import context
from smigc.scenario import load_scenario
from smigc.sim import pack

T = packed_tables()
DT = 0.01
LIBM = r"\$(sin|cos|tan|atan2?|asin|acos|pow|exp|expm1|log|log1p|floor|sqrt|hypot|tanh)\b"
"""A libm function referenced in numba's assembly: it calls them through a register loaded
with the symbol's address (``movabsq $atan2, %r14; callq *%r14``), never as ``call atan2``."""


def _libm_calls(asm: str) -> list[str]:
    return sorted(set(re.findall(LIBM, asm)))


@njit(cache=True)
def _derivative_at(S, throttle, P, T, W):
    """The plant derivative at S (what the observation leaves in the scratch for RK4's first stage)."""
    o = E.W_XD_TRUTH
    E._plant_xdot(S, throttle, P, T, W[o : o + 13], W[3 : 3 + kernels.AIR_SIZE], kernels.state_trig(S))


def _lanes(n: int, seed: int, *, fast: bool = False):
    """``n`` engagements' states, throttles, parameters and scratch around the paper chaser."""
    p = pack(load_scenario("paper"))
    rng = np.random.default_rng(seed)
    S = np.tile(p.state, (n, 1))
    P = np.tile(p.params, (n, 1))
    W = np.zeros((n, E.SCRATCH_SIZE))
    S[:, 0] *= rng.uniform(0.7, 1.5, n)
    S[:, 1] = rng.uniform(-0.2, 0.6, n)
    S[:, 2] = rng.uniform(-0.2, 0.2, n)
    S[:, 3:6] = rng.uniform(-3.0, 3.0, (n, 3))
    S[:, 4] = rng.uniform(-1.2, 1.2, n)
    S[:, 6:9] = rng.uniform(-1.0, 1.0, (n, 3)) * (40.0 if fast else 1.0)
    S[:, 11] = rng.uniform(500.0, 30000.0, n)
    S[:, 12] = rng.uniform(0.0, 100.0, n)
    S[:, E.S_SURF : E.S_SURF + 3] = rng.uniform(-15.0, 15.0, (n, 3))
    S[:, E.S_TGT + 3] = rng.uniform(-3.0, 3.0, n)
    throttle = rng.uniform(0.0, 1.0, n)
    W[:, 0:3] = rng.uniform(-25.0, 25.0, (n, 3))
    P[::2, E.P_ACTUATORS] = 0.0
    P[1::3, E.P_AERO_SCALE] = rng.uniform(0.9, 1.1, len(range(1, n, 3)))
    P[1::3, E.P_MASS_SCALE] = rng.uniform(0.9, 1.1, len(range(1, n, 3)))
    P[2::3, E.P_TGT_KIND] = 1.0
    P[2::3, E.P_TGT_RATE] = 0.05
    W[1::2, 3:6] = rng.normal(0.0, 10.0, (len(range(1, n, 2)), 3))  # steady wind, ft/s
    W[1::2, 9:15] = rng.normal(0.0, 0.02, (len(range(1, n, 2)), 6))  # angular gust, dV/dalpha/dbeta
    for j in range(n):
        _derivative_at(S[j], throttle[j], P[j], T, W[j])
    return S, throttle, P, W


def _scalar_step(S, throttle, P, W, k):
    """Each row by the single run's integration (smigc.engine.rk4_step)."""
    out = S.copy()
    o = E.W_XD_TRUTH
    for j in range(S.shape[0]):
        work = np.zeros((5, E.S_SIZE))
        xd0 = W[j, o : o + 13].copy() if P[j, E.P_ACTUATORS] > 0.5 else np.zeros(0)
        E.rk4_step(
            out[j], W[j, 0:3].copy(), throttle[j], P[j], T, k * DT, DT, work, xd0, W[j, 3 : 3 + kernels.AIR_SIZE].copy()
        )
    return out


@pytest.mark.parametrize("n", [1, 3, 8])
@pytest.mark.parametrize("seed", [1, 2])
def test_lane_integration_equals_the_single_run_bit_for_bit(n, seed):
    S, throttle, P, W = _lanes(n, seed)
    expected = _scalar_step(S, throttle, P, W, 7)
    lanes = S.copy()
    redone = block.rk4_lanes(lanes, throttle, P, T, W.copy(), 7)
    assert redone == 0
    assert np.array_equal(lanes, expected), np.abs(lanes - expected).max()
    assert not np.array_equal(lanes[:, :13], S[:, :13])  # it did integrate


def test_lanes_out_of_the_series_range_take_the_scalar_code_and_still_agree():
    S, throttle, P, W = _lanes(8, 3, fast=True)  # 40 rad/s: 0.2 rad in half a step
    expected = _scalar_step(S, throttle, P, W, 0)
    lanes = S.copy()
    redone = block.rk4_lanes(lanes, throttle, P, T, W.copy(), 0)
    assert redone > 0
    assert np.array_equal(lanes, expected, equal_nan=True)


def test_a_lane_does_not_depend_on_its_neighbours():
    S, throttle, P, W = _lanes(8, 4)
    together = S.copy()
    block.rk4_lanes(together, throttle, P, T, W.copy(), 3)
    order = np.array([5, 2, 7, 0, 3, 6, 1, 4])
    shuffled = S[order].copy()
    block.rk4_lanes(shuffled, throttle[order].copy(), P[order].copy(), T, W[order].copy(), 3)
    assert np.array_equal(shuffled, together[order])
    alone = S[6:7].copy()
    block.rk4_lanes(alone, throttle[6:7].copy(), P[6:7].copy(), T, W[6:7].copy(), 3)
    assert np.array_equal(alone[0], together[6])


@pytest.mark.skipif(platform.machine() not in ("x86_64", "AMD64"), reason="checks x86 SIMD instructions")
def test_the_lane_stage_is_vectorised():
    """The lane stage compiles to packed double arithmetic and calls no libm function: the
    compile recipe (noalias arguments, numpy error model, no reference counting, flat arrays
    with a compile-time lane count) is what the loop vectoriser needs; lose one and the
    engine silently falls back to one lane at a time."""
    fresh = njit(**block.LANE_KERNEL)(block.lane_stage.py_func)
    L = block.LANES
    v = lambda n: np.zeros(n * L)  # noqa: E731
    fresh(v(block.NS), v(block.NS), v(1), v(11), v(4), v(6), v(kernels.AIR_SIZE), T, v(block.NS), v(1))
    asm = next(iter(fresh.inspect_asm().values()))
    packed = sum(asm.count(op) for op in ("vmulpd", "vaddpd", "vsubpd", "vdivpd"))
    scalar = sum(asm.count(op) for op in ("vmulsd", "vaddsd", "vsubsd", "vdivsd"))
    assert packed > 200, (packed, scalar)
    assert packed > 5 * scalar, (packed, scalar)
    assert _libm_calls(asm) == []


def test_the_lanes_sines_and_cosines_are_the_scalar_codes_and_vectorised():
    """block.lane_trig gives, lane for lane, the bits of kernels.state_trig (which the single
    run computes at every step start), and compiles to packed arithmetic without libm."""
    rng = np.random.default_rng(11)
    L = block.LANES
    for _ in range(50):
        S = rng.uniform(-4.0, 4.0, (L, E.S_SIZE))
        S[:, 5] = rng.uniform(-30.0, 30.0, L)  # a heading that has wound up
        S[:, 11] = rng.uniform(0.0, 40000.0, L)
        ANG = np.ascontiguousarray(S[:, 1:6].T).ravel()
        TRIG = np.zeros(10 * L)
        block.lane_trig(ANG, TRIG)
        for c in range(L):
            want = kernels.state_trig(S[c])
            assert tuple(TRIG[c::L]) == want[:10]
    fresh = njit(**block.LANE_KERNEL)(block.lane_trig.py_func)
    fresh(np.zeros(5 * L), np.zeros(10 * L))
    asm = next(iter(fresh.inspect_asm().values()))
    packed = sum(asm.count(op) for op in ("vmulpd", "vaddpd", "vsubpd"))
    scalar = sum(asm.count(op) for op in ("vmulsd", "vaddsd", "vsubsd"))
    assert packed > 50, (packed, scalar)
    assert packed > 5 * scalar, (packed, scalar)
    assert _libm_calls(asm) == []


@njit(cache=True)
def _observe_plant_scalar(S, throttle, P, T, air, pair):
    """The single run's plant evaluation of an observation (engine._observe's truth pass)."""
    flown = (P[E.P_AERO_SCALE], P[E.P_CONTROL_SCALE], P[E.P_MASS_SCALE], P[E.P_INERTIA_SCALE])
    trig = kernels.state_trig(S)
    return context.observe_plant(
        S[:13], throttle, S[E.S_SURF : E.S_SURF + 3], P[E.P_XCG], T, air, trig, flown, (1.0, 1.0, 1.0, 1.0), pair
    )


def _field_major(rows):
    return np.ascontiguousarray(np.asarray(rows, dtype=float).T).ravel()


def test_the_lanes_plant_evaluation_is_the_observations_bit_for_bit():
    """block.lane_plant, the truth's plant evaluation of the next observation for eight
    integrated chasers, equals the scalar observe_plant the single run's observation makes,
    lane for lane and bit for bit: both derivatives (flown and nominal), the plant values and
    the observation's chaser-only part (observe_state: wind-axis angles and rates, lift-curve
    slope, B_f), with model error, gusts and wind, and actuators on and off."""
    L = block.LANES
    S, throttle, P, W = _lanes(L, seed=17)
    air = W[:, 3 : 3 + kernels.AIR_SIZE]
    trig = np.array([kernels.state_trig(S[j]) for j in range(L)])
    PP = np.stack(
        [P[:, E.P_XCG], P[:, E.P_AERO_SCALE], P[:, E.P_CONTROL_SCALE], P[:, E.P_MASS_SCALE], P[:, E.P_INERTIA_SCALE],
         P[:, E.P_ACTUATORS]], axis=1,
    )  # fmt: skip
    PO = np.zeros(block.PO_SIZE * L)
    block.lane_plant(
        _field_major(S[:, : block.NS]), _field_major(trig), throttle.copy(), _field_major(PP), _field_major(air), T, PO
    )
    got = PO.reshape(-1, L)
    for c in range(L):
        d, d2, plant = _observe_plant_scalar(S[c], throttle[c], P[c], T, air[c].copy(), True)
        assert tuple(got[:13, c]) == d
        assert tuple(got[13:26, c]) == d2
        assert tuple(got[26 : 26 + context.PLANT_SIZE, c]) == plant
        ws = context.observe_state(S[c, :13], d, d2, S[c, E.S_SURF], P[c, E.P_XCG], T, trig[c], plant, True)
        assert tuple(got[26 + context.PLANT_SIZE :, c]) == ws
        assert ws[12:15] != (0.0, 0.0, 0.0) and ws[16] != 0.0  # the nominal rates and B_f are there
        if P[c, E.P_AERO_SCALE] != 1.0:
            assert d != d2
        single, _, _ = _observe_plant_scalar(S[c], throttle[c], P[c], T, air[c].copy(), False)
        assert single == d


def test_the_lanes_plant_evaluation_is_vectorised():
    L = block.LANES
    fresh = njit(**block.LANE_KERNEL)(block.lane_plant.py_func)
    v = lambda n: np.zeros(n * L)  # noqa: E731
    fresh(v(block.NS), v(11), v(1), v(6), v(kernels.AIR_SIZE), T, v(block.PO_SIZE))
    asm = next(iter(fresh.inspect_asm().values()))
    packed = sum(asm.count(op) for op in ("vmulpd", "vaddpd", "vsubpd", "vdivpd"))
    scalar = sum(asm.count(op) for op in ("vmulsd", "vaddsd", "vsubsd", "vdivsd"))
    assert packed > 150, (packed, scalar)
    assert packed > 5 * scalar, (packed, scalar)
    assert _libm_calls(asm) == []


def test_the_libm_detector_sees_a_call():
    """The assembly checks above can fail: a lane loop that calls libm's atan2 is caught."""
    import math

    def loop(A, B):
        for c in range(block.LANES):
            B[c] = math.atan2(A[c], A[block.LANES + c])

    fresh = njit(**block.LANE_KERNEL)(loop)
    fresh(np.ones(2 * block.LANES), np.zeros(block.LANES))
    assert _libm_calls(next(iter(fresh.inspect_asm().values()))) == ["atan2"]
