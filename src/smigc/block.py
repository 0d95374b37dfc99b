"""The lane-block engine: a batch flown eight engagements at a time, its RK4 stages in SIMD.

A batch member's step is the single run's (:func:`smigc.engine.step_front`: stops,
disturbance, observation, law, range keeper, metrics, history), one engagement after the
other. What differs is the integration: the chaser's three later RK4 stages (three of the
step's four plant evaluations, with their stage states, sines and cosines, actuators and
wind) are evaluated for :data:`LANES` engagements in one loop over lanes, which LLVM turns
into AVX-512 code: one instruction per operation for all eight lanes, the table look-ups as
gathers (docs/throughput.md).

The same bits as a single run, by construction and by test:

* every operation of a stage is an IEEE add, subtract, multiply, divide, square root, floor
  or compare, so the vector code rounds exactly as the scalar code (the kernels' fast-math
  set is ``nsz`` only: nothing is reordered or fused);
* the stage's sines, cosines and density come from the step start's by the series of
  :func:`smigc.f16.kernels.stage_trig_series`; a lane where a series is out of range (an
  angle moving more than 1/8 rad within a step, a climb of ~140 ft) is evaluated again by
  the single run's scalar code (libm), and so is the first stage, which reuses the
  observation's derivative;
* the target's stages and the weighted sum are the single run's code, per engagement.

Lanes are slots, not engagements: a slot whose engagement ends (a stop, or its last step)
takes the next one from the call's queue at once, so a batch whose members stop at
different times keeps its lanes busy. A slot without an engagement computes a copy of a
busy lane (never garbage, so never a NaN or denormal slow path) and its result is dropped.
"""

from __future__ import annotations

import numpy as np
from numba import njit, types
from numba.core.compiler import Compiler

from smigc import engine as E
from smigc.f16 import kernels
from smigc.f16.actuators import BANDWIDTH_RPS, actuator_rate
from smigc.laws.context import PLANT_SIZE, STATE_SIZE, observe_plant, observe_state
from smigc.laws.interface import LAW_FUNCTION, TABLES_TYPE

_CACHE = True
LANES = 8
"""Engagements per SIMD block: one AVX-512 register of float64. 16 measured no faster."""

SCALAR_BELOW = 2
"""With this many loaded lanes or fewer (a queue running dry), the stages run in scalar code,
lane by lane: the eight-lane stage costs about as much as three scalar ones. The same bits."""
NS = E.S_TGT
"""The chaser's part of the state vector (13 model states, 3 surfaces) that the lanes integrate."""
PO_SIZE = 26 + PLANT_SIZE + STATE_SIZE
"""Fields per lane of :func:`lane_plant`'s result."""

(
    B_S0,
    B_K0,
    B_K1,
    B_K2,
    B_K3,
    B_TRIG,
    B_U,
    B_PP,
    B_AIR,
    B_H,
    B_DT,
    B_FLAG,
    B_NTRIG,
    B_NEXT,
    B_SN,
    B_PO,
    B_END,
) = (
    int(o) for o in np.cumsum([0, NS, NS, NS, NS, NS, 11, 4, 6, kernels.AIR_SIZE, 1, 1, 1, 11, 1, NS, PO_SIZE]) * LANES
)
"""Offsets into the block scratch, field-major (field f of a lane at offset + f * LANES + lane):
the chaser at the step start, its four stage derivatives, the step start's sines, cosines and
density factor, (throttle, surface commands), (x_cg, the four model-error scales, actuators on),
the disturbance, the stage's step h, the lane's time step (0 when the slot does not integrate
this step), the lanes a series left out of range; then the integrated state's sines and
cosines (:func:`lane_trig`) and density factor, whether they are the slot's next step start,
the integrated chaser and the truth's plant evaluation there (:func:`lane_plant`: two
derivatives, the PLANT_SIZE values and the STATE_SIZE chaser-only values of the observation)."""
BLOCK_SCRATCH_SIZE = B_END
_INPUT_FIELDS = (B_H - B_TRIG) // LANES
"""Fields per lane from B_TRIG to B_H (sines and cosines, commands, parameters, disturbance)."""


class NoAliasCompiler(Compiler):
    """numba's compiler with its ``noalias`` flag on: array arguments are declared not to
    overlap, which LLVM's loop vectoriser needs to widen a short loop (without it, it would
    need run-time overlap checks, and it does not add them to a loop of eight iterations).
    The flag exists in numba (parfors uses it) but has no ``njit`` option."""

    def __init__(self, typingctx, targetctx, library, args, return_type, flags, locals):
        flags = flags.copy()
        if hasattr(flags, "noalias"):  # a numba without the flag compiles the lanes unvectorised
            flags.noalias = True
        super().__init__(typingctx, targetctx, library, args, return_type, flags, locals)


LANE_KERNEL = dict(fastmath=kernels._FASTMATH, error_model="numpy", _nrt=False, pipeline_class=NoAliasCompiler)
"""How a loop over the lanes is compiled (besides the cache) so that LLVM vectorises it:
docs/throughput.md section 2 says why each option is needed."""


@njit(cache=_CACHE, **LANE_KERNEL)
def lane_stage(S0, KP, H, TRIG, U, PP, AIR, T, KO, FLAG):
    """One later RK4 stage of the chaser in every lane: ``KO`` at ``S0 + H KP``.

    Field-major blocks of :data:`LANES` lanes: ``S0``, ``KP``, ``KO`` (NS fields), ``TRIG``
    (11, :func:`smigc.f16.kernels.state_trig` at ``S0``), ``U`` (throttle 0..1, elevator,
    aileron, rudder commands deg), ``PP`` (x_cg, aero, control, mass, inertia scale,
    actuators on), ``AIR`` (:data:`smigc.f16.kernels.AIR_SIZE`), ``H`` (1, s). ``FLAG`` is
    set to 1 in a lane whose stage sines, cosines or density were out of their series' range
    (its ``KO`` is then to be evaluated again by the scalar code). The arithmetic is
    :func:`smigc.engine.rk4_chaser_stage`'s, operation for operation; compiled with
    ``error_model="numpy"`` (a division has no exception exit, which would stop the loop
    vectoriser) and without reference counting.
    """
    L = LANES
    for c in range(L):  # c: the lane
        h = H[c]
        x0 = (
            S0[0 * L + c], S0[1 * L + c], S0[2 * L + c], S0[3 * L + c], S0[4 * L + c], S0[5 * L + c],
            S0[6 * L + c], S0[7 * L + c], S0[8 * L + c], S0[9 * L + c], S0[10 * L + c], S0[11 * L + c],
            S0[12 * L + c],
        )  # fmt: skip
        x = (
            x0[0] + h * KP[0 * L + c], x0[1] + h * KP[1 * L + c], x0[2] + h * KP[2 * L + c],
            x0[3] + h * KP[3 * L + c], x0[4] + h * KP[4 * L + c], x0[5] + h * KP[5 * L + c],
            x0[6] + h * KP[6 * L + c], x0[7] + h * KP[7 * L + c], x0[8] + h * KP[8 * L + c],
            x0[9] + h * KP[9 * L + c], x0[10] + h * KP[10 * L + c], x0[11] + h * KP[11 * L + c],
            x0[12] + h * KP[12 * L + c],
        )  # fmt: skip
        el = S0[13 * L + c] + h * KP[13 * L + c]
        ail = S0[14 * L + c] + h * KP[14 * L + c]
        rdr = S0[15 * L + c] + h * KP[15 * L + c]
        trig0 = (
            TRIG[0 * L + c], TRIG[1 * L + c], TRIG[2 * L + c], TRIG[3 * L + c], TRIG[4 * L + c], TRIG[5 * L + c],
            TRIG[6 * L + c], TRIG[7 * L + c], TRIG[8 * L + c], TRIG[9 * L + c], TRIG[10 * L + c],
        )  # fmt: skip
        trig, beyond = kernels.stage_trig_series(x0, trig0, x)
        FLAG[c] = 1.0 if beyond else 0.0
        air = (
            AIR[0 * L + c], AIR[1 * L + c], AIR[2 * L + c], AIR[3 * L + c], AIR[4 * L + c], AIR[5 * L + c],
            AIR[6 * L + c], AIR[7 * L + c], AIR[8 * L + c], AIR[9 * L + c], AIR[10 * L + c], AIR[11 * L + c],
        )  # fmt: skip
        terms = kernels.plant_terms_trig(x, U[0 * L + c], el, ail, rdr, T, air, trig)
        d, _ = kernels.plant_derivative(
            x, terms, PP[0 * L + c], PP[1 * L + c], PP[2 * L + c], PP[3 * L + c], PP[4 * L + c]
        )
        KO[c], KO[L + c], KO[2 * L + c], KO[3 * L + c], KO[4 * L + c] = d[0], d[1], d[2], d[3], d[4]
        KO[5 * L + c], KO[6 * L + c], KO[7 * L + c], KO[8 * L + c] = d[5], d[6], d[7], d[8]
        KO[9 * L + c] = d[9] + air[0]
        KO[10 * L + c] = d[10] + air[1]
        KO[11 * L + c] = d[11] - air[2]
        KO[12 * L + c] = d[12]
        on = PP[5 * L + c] > 0.5
        r0 = actuator_rate(el, U[1 * L + c], BANDWIDTH_RPS, E.RATE_LIMITS[0], E.POSITION_LIMITS[0])
        r1 = actuator_rate(ail, U[2 * L + c], BANDWIDTH_RPS, E.RATE_LIMITS[1], E.POSITION_LIMITS[1])
        r2 = actuator_rate(rdr, U[3 * L + c], BANDWIDTH_RPS, E.RATE_LIMITS[2], E.POSITION_LIMITS[2])
        KO[13 * L + c] = r0 if on else 0.0
        KO[14 * L + c] = r1 if on else 0.0
        KO[15 * L + c] = r2 if on else 0.0


@njit(cache=_CACHE, **LANE_KERNEL)
def lane_trig(ANG, TRIG):
    """The sines and cosines of :func:`smigc.f16.kernels.state_trig` (its first ten values)
    for the LANES states whose angles (alpha, beta, phi, theta, psi) are in ``ANG``, into
    ``TRIG``; both field-major. :func:`smigc.f16.kernels.sincos` is plain arithmetic, so the
    loop vectorises and each lane has the scalar code's bits."""
    L = LANES
    for c in range(L):
        t = kernels.state_trig_angles(ANG[c], ANG[L + c], ANG[2 * L + c], ANG[3 * L + c], ANG[4 * L + c], 0.0)
        TRIG[c], TRIG[L + c], TRIG[2 * L + c], TRIG[3 * L + c], TRIG[4 * L + c] = t[0], t[1], t[2], t[3], t[4]
        TRIG[5 * L + c], TRIG[6 * L + c], TRIG[7 * L + c] = t[5], t[6], t[7]
        TRIG[8 * L + c], TRIG[9 * L + c] = t[8], t[9]


@njit(cache=_CACHE, **LANE_KERNEL)
def lane_plant(SN, TRIG, U, PP, AIR, T, PO):
    """The truth's plant evaluation of the next observation (:func:`smigc.laws.context.observe_plant`,
    the flown and the nominal aircraft) for the LANES integrated chasers ``SN`` (16 fields),
    with their sines, cosines and density factor ``TRIG`` (11), throttle ``U[0]``, parameters
    ``PP`` and disturbance ``AIR`` (as :func:`lane_stage` takes them), into ``PO``: the two
    derivatives (13 fields each), the PLANT_SIZE values, then the observation's STATE_SIZE
    chaser-only values (:func:`smigc.laws.context.observe_state`: wind-axis angles and rates,
    lift-curve slope, B_f). Field-major; vectorises as the stage does, and gives the scalar
    code's bits."""
    L = LANES
    for c in range(L):
        x = (
            SN[c], SN[L + c], SN[2 * L + c], SN[3 * L + c], SN[4 * L + c], SN[5 * L + c], SN[6 * L + c],
            SN[7 * L + c], SN[8 * L + c], SN[9 * L + c], SN[10 * L + c], SN[11 * L + c], SN[12 * L + c],
        )  # fmt: skip
        surfaces = (SN[13 * L + c], SN[14 * L + c], SN[15 * L + c])
        trig = (
            TRIG[0 * L + c], TRIG[1 * L + c], TRIG[2 * L + c], TRIG[3 * L + c], TRIG[4 * L + c], TRIG[5 * L + c],
            TRIG[6 * L + c], TRIG[7 * L + c], TRIG[8 * L + c], TRIG[9 * L + c], TRIG[10 * L + c],
        )  # fmt: skip
        air = (
            AIR[0 * L + c], AIR[1 * L + c], AIR[2 * L + c], AIR[3 * L + c], AIR[4 * L + c], AIR[5 * L + c],
            AIR[6 * L + c], AIR[7 * L + c], AIR[8 * L + c], AIR[9 * L + c], AIR[10 * L + c], AIR[11 * L + c],
        )  # fmt: skip
        flown = (PP[1 * L + c], PP[2 * L + c], PP[3 * L + c], PP[4 * L + c])
        d, d2, v = observe_plant(x, U[c], surfaces, PP[c], T, air, trig, flown, (1.0, 1.0, 1.0, 1.0), True)
        PO[c], PO[L + c], PO[2 * L + c], PO[3 * L + c], PO[4 * L + c] = d[0], d[1], d[2], d[3], d[4]
        PO[5 * L + c], PO[6 * L + c], PO[7 * L + c], PO[8 * L + c] = d[5], d[6], d[7], d[8]
        PO[9 * L + c], PO[10 * L + c], PO[11 * L + c], PO[12 * L + c] = d[9], d[10], d[11], d[12]
        PO[13 * L + c], PO[14 * L + c], PO[15 * L + c], PO[16 * L + c] = d2[0], d2[1], d2[2], d2[3]
        PO[17 * L + c], PO[18 * L + c], PO[19 * L + c], PO[20 * L + c] = d2[4], d2[5], d2[6], d2[7]
        PO[21 * L + c], PO[22 * L + c], PO[23 * L + c], PO[24 * L + c] = d2[8], d2[9], d2[10], d2[11]
        PO[25 * L + c] = d2[12]
        PO[26 * L + c], PO[27 * L + c], PO[28 * L + c], PO[29 * L + c], PO[30 * L + c] = v[0], v[1], v[2], v[3], v[4]
        PO[31 * L + c], PO[32 * L + c], PO[33 * L + c], PO[34 * L + c], PO[35 * L + c] = v[5], v[6], v[7], v[8], v[9]
        w = observe_state(x, d, d2, surfaces[0], PP[c], T, trig, v, True)
        o = 26 + PLANT_SIZE
        PO[o * L + c], PO[(o + 1) * L + c], PO[(o + 2) * L + c], PO[(o + 3) * L + c] = w[0], w[1], w[2], w[3]
        PO[(o + 4) * L + c], PO[(o + 5) * L + c], PO[(o + 6) * L + c], PO[(o + 7) * L + c] = w[4], w[5], w[6], w[7]
        PO[(o + 8) * L + c], PO[(o + 9) * L + c], PO[(o + 10) * L + c] = w[8], w[9], w[10]
        PO[(o + 11) * L + c], PO[(o + 12) * L + c], PO[(o + 13) * L + c] = w[11], w[12], w[13]
        PO[(o + 14) * L + c], PO[(o + 15) * L + c], PO[(o + 16) * L + c] = w[14], w[15], w[16]
        PO[(o + 17) * L + c], PO[(o + 18) * L + c], PO[(o + 19) * L + c] = w[17], w[18], w[19]
        PO[(o + 20) * L + c] = w[20]


@njit(cache=_CACHE, inline="always")
def _give_plant(B, lane, W):
    """Lane ``lane``'s :func:`lane_plant` results into its slot's scratch for the next
    observation (:func:`smigc.engine.step_front` uses them unless the air block runs first)."""
    L = LANES
    for f in range(26):  # the truth's derivative, then the nominal one's as the observation's
        W[E.W_XD_TRUTH + f] = B[B_PO + f * L + lane]
    for f in range(PLANT_SIZE + STATE_SIZE):
        W[E.W_PLANT + f] = B[B_PO + (26 + f) * L + lane]
    W[E.W_GIVEN] = 1.0


@njit(cache=_CACHE, inline="always")
def _step_trig(B, lane, S):
    """``kernels.state_trig(S)`` for the slot of ``lane``: the lanes' when its last step was
    integrated in the block, else computed here; the same bits either way."""
    if B[B_NEXT + lane] == 0.0:
        return kernels.state_trig(S)
    L = LANES
    n = B_NTRIG + lane
    return (
        B[n], B[n + L], B[n + 2 * L], B[n + 3 * L], B[n + 4 * L], B[n + 5 * L], B[n + 6 * L], B[n + 7 * L],
        B[n + 8 * L], B[n + 9 * L], B[n + 10 * L],
    )  # fmt: skip


@njit(cache=_CACHE, inline="always")
def _load_lane(B, lane, S, W, work0, P, throttle, trig):
    """Lane ``lane`` of the block scratch from an engagement at its step start: state ``S``, its
    scratch ``W`` (clipped commands, disturbance, first stage in the work rows) and ``P``."""
    L = LANES
    for f in range(NS):
        B[B_S0 + f * L + lane] = S[f]
        B[B_K0 + f * L + lane] = work0[f]
    for f in range(11):
        B[B_TRIG + f * L + lane] = trig[f]
    B[B_U + lane] = throttle
    for f in range(3):
        B[B_U + (f + 1) * L + lane] = W[f]
    B[B_PP + lane] = P[E.P_XCG]
    B[B_PP + 1 * L + lane] = P[E.P_AERO_SCALE]
    B[B_PP + 2 * L + lane] = P[E.P_CONTROL_SCALE]
    B[B_PP + 3 * L + lane] = P[E.P_MASS_SCALE]
    B[B_PP + 4 * L + lane] = P[E.P_INERTIA_SCALE]
    B[B_PP + 5 * L + lane] = P[E.P_ACTUATORS]
    for f in range(kernels.AIR_SIZE):
        B[B_AIR + f * L + lane] = W[3 + f]


@njit(cache=_CACHE, inline="always")
def _copy_lane(B, dst, src):
    """A slot without an engagement takes a copy of a busy lane's inputs (its step start, first
    stage, sines and cosines, commands, parameters and disturbance)."""
    _copy_fields(B, dst, src, B_S0, 2 * NS)
    _copy_fields(B, dst, src, B_TRIG, _INPUT_FIELDS)


@njit(cache=_CACHE, inline="always")
def _copy_fields(B, dst, src, offset, n):
    """Fields ``offset`` .. ``offset + n`` of lane ``src`` into lane ``dst`` (field-major)."""
    L = LANES
    for f in range(n):
        B[offset + f * L + dst] = B[offset + f * L + src]


@njit(cache=_CACHE, inline="always")
def _redo_stage_scalar(B, lane, stage, S, W, work, P, T):
    """Stage ``stage`` (1..3) of lane ``lane`` by the single run's scalar code (libm where a
    series is out of range), over the lane's vector result."""
    L = LANES
    prev, k, tmp = work[1], work[2], work[4]
    po = B_K0 + (stage - 1) * NS * L
    for f in range(NS):
        prev[f] = B[po + f * L + lane]
    cmd = W[0:3]
    air = W[3 : 3 + kernels.AIR_SIZE]
    t = B_TRIG + lane
    trig0 = (
        B[t], B[t + L], B[t + 2 * L], B[t + 3 * L], B[t + 4 * L], B[t + 5 * L], B[t + 6 * L], B[t + 7 * L],
        B[t + 8 * L], B[t + 9 * L], B[t + 10 * L],
    )  # fmt: skip
    E.rk4_chaser_stage(S, cmd, B[B_U + lane], P, T, B[B_H + lane], prev, k, tmp, air, trig0, P[E.P_ACTUATORS] > 0.5)
    ko = po + NS * L
    for f in range(NS):
        B[ko + f * L + lane] = k[f]


@njit(cache=_CACHE, inline="always")
def _finish_lane(B, lane, S, W, work, P, t, dt):
    """The target's stages and RK4's weighted sum for lane ``lane`` (the single run's code)."""
    L = LANES
    memo = W[E.W_MEMO : E.W_MEMO + 3]
    E.rk4_target_stages(S, P, t, dt, work, W[E.W_CONST], W[E.W_CONST + 1], memo)
    for f in range(NS):
        o = f * L + lane
        S[f] += E.rk4_increment(dt, B[B_K0 + o], B[B_K1 + o], B[B_K2 + o], B[B_K3 + o])
    k1, k2, k3, k4 = work[0], work[1], work[2], work[3]
    for i in range(NS, E.S_SIZE):
        S[i] += E.rk4_increment(dt, k1[i], k2[i], k3[i], k4[i])
    if P[E.P_ACTUATORS] > 0.5:
        E.clip_surfaces(S)
    B[B_NTRIG + 10 * L + lane] = kernels.density_factor(S[11])
    for f in range(NS):
        B[B_SN + f * L + lane] = S[f]
    B[B_NEXT + lane] = 1.0


@njit(cache=_CACHE, nogil=True, _nrt=False)
def _fly_lanes(law, air_fn, S, C, P, T, LP, LS, AP, AS, M, queue, k1, hist, W, WK, B, slot):
    """:func:`run_lanes` given its scratch: ``W`` (LANES, SCRATCH_SIZE) the slots' engine
    scratch (whose RK4 rows are unused here), ``WK`` (LANES, 5, S_SIZE) their RK4 rows,
    ``B`` (:data:`BLOCK_SCRATCH_SIZE`) the lanes, ``slot`` (2 LANES int64) each slot's
    engagement (-1: none) and step. Compiled without reference counting, as
    :func:`smigc.engine._fly` is (every array is an argument or a view of one)."""
    L = LANES
    n_queue = queue.shape[0]
    taken = 0
    for lane in range(L):
        slot[lane] = -1
    while True:
        busy = -1
        for lane in range(L):
            j = slot[lane]
            while j < 0 or slot[L + lane] >= min(k1, int(P[j, E.P_N_STEPS]) + 1):
                if j >= 0 and k1 >= int(P[j, E.P_N_STEPS]) + 1:
                    M[j, E.M_STATUS] = E.STATUS_COMPLETED
                if taken == n_queue:
                    j = -1
                    break
                j = queue[taken]
                taken += 1
                slot[L + lane] = 0
                B[B_NEXT + lane] = 0.0
                E.start_scratch(W[lane], P[j])
            slot[lane] = j
            B[B_DT + lane] = 0.0
            if j < 0:
                continue
            k = slot[L + lane]
            Pj = P[j]
            trig = _step_trig(B, lane, S[j])
            B[B_NEXT + lane] = 0.0
            status = E.step_front(
                law, air_fn, S[j], C[j], Pj, T, LP[j], LS[j], AP[j], AS[j], M[j], k, hist[j], W[lane],
                k % int(Pj[E.P_AIR_STEPS]) == 0, k % int(Pj[E.P_SAMPLE_STEPS]) == 0, trig,
            )  # fmt: skip
            if status != E.STATUS_RUNNING:
                slot[lane] = -1
                continue
            slot[L + lane] = k + 1
            if k >= int(Pj[E.P_N_STEPS]):
                continue
            _start_lane(B, lane, S[j], C[j], W[lane], WK[lane], Pj, T, trig)
            busy = lane
        if busy < 0:
            if taken == n_queue:
                idle = True
                for lane in range(L):
                    idle &= slot[lane] < 0
                if idle:
                    return
            continue
        _integrate(B, slot, busy, S, W, WK, P, T)


@njit(cache=_CACHE, inline="always")
def _integrate(B, slot, busy, S, W, WK, P, T):
    """RK4 for every lane loaded this step (``B[B_DT + lane]`` > 0; ``busy`` is one of them):
    the three later stages in SIMD, lanes out of the series' range again in scalar code,
    then each engagement's target stages and weighted sum. Returns how many lane stages
    were evaluated again. With :data:`SCALAR_BELOW` loaded lanes or fewer, all stages are
    the scalar code's."""
    L = LANES
    redone = 0
    live = 0
    for lane in range(L):
        live += B[B_DT + lane] != 0.0
    if live <= SCALAR_BELOW:
        for stage in range(1, 4):
            for lane in range(L):
                if B[B_DT + lane] != 0.0:
                    dt = B[B_DT + lane]
                    B[B_H + lane] = dt if stage == 3 else 0.5 * dt
                    j = slot[lane]
                    _redo_stage_scalar(B, lane, stage, S[j], W[lane], WK[lane], P[j], T)
        _finish_lanes(B, slot, S, W, WK, P, T, False)
        return redone
    for lane in range(L):
        if B[B_DT + lane] == 0.0:
            _copy_lane(B, lane, busy)
    for stage in range(1, 4):
        for lane in range(L):
            dt = B[B_DT + lane] if B[B_DT + lane] != 0.0 else B[B_DT + busy]
            B[B_H + lane] = dt if stage == 3 else 0.5 * dt
        lane_stage(
            B[B_S0 : B_S0 + NS * L],
            B[B_K0 + (stage - 1) * NS * L : B_K0 + stage * NS * L],
            B[B_H : B_H + L],
            B[B_TRIG : B_TRIG + 11 * L],
            B[B_U : B_U + 4 * L],
            B[B_PP : B_PP + 6 * L],
            B[B_AIR : B_AIR + kernels.AIR_SIZE * L],
            T,
            B[B_K0 + stage * NS * L : B_K0 + (stage + 1) * NS * L],
            B[B_FLAG : B_FLAG + L],
        )
        for lane in range(L):
            if B[B_DT + lane] != 0.0 and B[B_FLAG + lane] != 0.0:
                j = slot[lane]
                _redo_stage_scalar(B, lane, stage, S[j], W[lane], WK[lane], P[j], T)
                redone += 1
    _finish_lanes(B, slot, S, W, WK, P, T, True)
    return redone


@njit(cache=_CACHE, inline="always")
def _finish_lanes(B, slot, S, W, WK, P, T, vector):
    """:func:`_finish_lane` for every lane loaded this step, then for their next step start the
    sines and cosines of their new states (:func:`lane_trig`, all lanes at once) and, with
    ``vector``, the truth's plant evaluation there (:func:`lane_plant`)."""
    L = LANES
    for lane in range(L):
        if B[B_DT + lane] != 0.0:
            j = slot[lane]
            dt = B[B_DT + lane]
            _finish_lane(B, lane, S[j], W[lane], WK[lane], P[j], (slot[L + lane] - 1) * dt, dt)
    lane_trig(B[B_SN + L : B_SN + 6 * L], B[B_NTRIG : B_NTRIG + 10 * L])  # angles: fields 1-5
    if vector:
        src = 0
        while B[B_DT + src] == 0.0:
            src += 1
        for lane in range(L):
            if B[B_DT + lane] == 0.0:  # an idle lane evaluates a copy of a busy one (finite inputs)
                _copy_fields(B, lane, src, B_SN, NS)
                _copy_fields(B, lane, src, B_NTRIG, 11)
        lane_plant(B[B_SN:B_PO], B[B_NTRIG:B_NEXT], B[B_U : B_U + L], B[B_PP:B_AIR], B[B_AIR:B_H], T, B[B_PO:B_END])
        for lane in range(L):
            if B[B_DT + lane] != 0.0:
                _give_plant(B, lane, W[lane])


@njit(cache=_CACHE)
def rk4_lanes(S, throttle, P, T, W, k):
    """One RK4 step, at step ``k``, of the engagements in the rows of ``S`` (at most LANES)
    by the lane engine's integration, as :func:`smigc.engine.rk4_step` takes it for one:
    row j's scratch ``W[j]`` (:data:`smigc.engine.SCRATCH_SIZE`) holds its clipped surface
    commands, its disturbance and, when its actuators are on, the plant derivative at
    ``S[j]`` (where the observation leaves it); ``throttle[j]`` is its throttle. Returns how
    many lane stages the scalar code evaluated again. For tests and benchmarks."""
    n = S.shape[0]
    WK = np.zeros((LANES, 5, E.S_SIZE))
    B = np.zeros(BLOCK_SCRATCH_SIZE)
    slot = np.full(2 * LANES, -1, np.int64)
    C = np.zeros((n, E.C_RING))
    for j in range(n):
        C[j, E.C_THROTTLE] = throttle[j]
        E.scratch_constants(W[j], P[j])
        slot[j] = j
        slot[LANES + j] = k + 1
        _start_lane(B, j, S[j], C[j], W[j], WK[j], P[j], T, kernels.state_trig(S[j]))
    return _integrate(B, slot, 0, S, W, WK, P, T)


@njit(cache=_CACHE, inline="always")
def _start_lane(B, lane, S, C, W, work, P, T, trig):
    """An engagement's step start into lane ``lane``: its first RK4 stage (the single run's code)
    and everything :func:`lane_stage` reads; ``B[B_DT + lane]`` = its step marks it integrating."""
    xd_truth = W[E.W_XD_TRUTH : E.W_XD_TRUTH + 13]
    throttle = C[E.C_THROTTLE]
    actuators = P[E.P_ACTUATORS] > 0.5
    air = W[3 : 3 + kernels.AIR_SIZE]
    if actuators:
        E.rk4_first_stage(S, W[0:3], throttle, actuators, work[0], xd_truth, air)
    else:
        E.rk4_chaser_stage(S, W[0:3], throttle, P, T, 0.0, work[0], work[0], work[4], air, trig, actuators)
    _load_lane(B, lane, S, W, work[0], P, throttle, trig)
    B[B_DT + lane] = P[E.P_DT]


RUN_SIGNATURE = types.void(
    LAW_FUNCTION,
    E.AIR_FUNCTION,
    types.float64[:, ::1],
    types.float64[:, ::1],
    types.float64[:, ::1],
    TABLES_TYPE,
    types.float64[:, ::1],
    types.float64[:, ::1],
    types.float64[:, ::1],
    types.float64[:, ::1],
    types.float64[:, ::1],
    types.int64[::1],
    types.int64,
    types.float64[:, :, ::1],
)
"""``run_lanes(law, air, S, C, P, T, LP, LS, AP, AS, M, queue, k1, hist)``: the stacked arrays
of :func:`smigc.engine.run_steps`, one row per engagement."""


@njit(cache=_CACHE, nogil=True)
def run_lanes(law, air_fn, S, C, P, T, LP, LS, AP, AS, M, queue, k1, hist):
    """Fly the engagements (rows of the stacked arrays) listed in ``queue``, steps 0 ..
    ``k1 - 1``, :data:`LANES` at a time; each row ends as :func:`smigc.engine.run_steps`
    would leave it (state, loop and law state, metrics with the status, history rows).
    Releases the GIL: threads may fly disjoint queues of the same arrays."""
    W = np.zeros((LANES, E.SCRATCH_SIZE))
    WK = np.zeros((LANES, 5, E.S_SIZE))
    B = np.zeros(BLOCK_SCRATCH_SIZE)
    slot = np.empty(2 * LANES, np.int64)
    _fly_lanes(law, air_fn, S, C, P, T, LP, LS, AP, AS, M, queue, k1, hist, W, WK, B, slot)


def kernel():
    """:func:`run_lanes` compiled once for :data:`RUN_SIGNATURE` (:func:`smigc.engine.load_once`)."""
    return E.load_once(run_lanes, RUN_SIGNATURE)


def is_compiled() -> bool:
    """True when this process has the lane engine compiled or loaded."""
    return E.is_loaded(run_lanes)
