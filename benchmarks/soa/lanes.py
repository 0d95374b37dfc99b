"""Lane-block (structure-of-arrays) version of smigc.f16.kernels.xdot_scaled.

One call evaluates the plant of L engagements. The per-lane body is the scalar kernel's
code (its inline helpers are reused: _cell, _interp1/2, power_dot, thrust,
aero_coefficients_scaled) on scalars loaded from the lane arrays, so the LLVM loop
vectoriser sees one loop of L iterations whose body it can widen. Only the transcendental
functions are pluggable: libm (math.sin/cos, **4.14) or vmath's branch-free versions.

Arrays (flat 1-D, see _make): X 13 state fields, U 4 throttle/el/ail/rdr, PP 5
xcg/aero/control/mass/inertia scale, AIR 12, out XD 13 derivatives, AUX 14 (the scalar
kernel's 14 returned values), each for L lanes; layout "fl" (field, lane) or "lf"
(lane, field). See REPORT.md for the compile settings that vectorisation needs.
"""

from __future__ import annotations

from numba import njit

from smigc.f16 import kernels as K

FASTMATH = K._FASTMATH

# numba has numba.core.compiler.Flags.noalias (used by parfors) but no njit option for it.
# Without noalias the loop vectoriser needs run-time pointer checks between X.. and XD..,
# and for a known trip count < 16 it runs "optimise for size", which forbids them: an
# L = 8 block is then never vectorised. This hook sets the flag while NOALIAS[0] is on
# (around the first compilation of a lane kernel only).
from numba.core import cpu as _cpu

NOALIAS = [False]
_orig_finalize = _cpu.CPUTargetOptions.finalize


def _finalize(self, flags, options):
    _orig_finalize(self, flags, options)
    if NOALIAS[0]:
        flags.noalias = True


_cpu.CPUTargetOptions.finalize = _finalize


def compile_noalias(dispatcher, *args):
    """Compile ``dispatcher`` for ``args`` with noalias pointer arguments."""
    NOALIAS[0] = True
    try:
        dispatcher.compile(tuple(__import__("numba").typeof(a) for a in args))
    finally:
        NOALIAS[0] = False
    return dispatcher


def make_body(sincos, pow414, sqrt=None):
    if sqrt is None:
        from vmath import vsqrt as sqrt

    @njit(fastmath=FASTMATH, inline="always", error_model="numpy")
    def body(
        vt,
        alpha,
        beta,
        phi,
        theta,
        psi,
        p,
        q,
        r,
        alt,
        power,
        throttle,
        el,
        ail,
        rdr,
        xcg,
        aero_scale,
        control_scale,
        mass_scale,
        inertia_scale,
        a6,
        a7,
        a8,
        a9,
        a10,
        a11,
        T,
    ):
        sbta, cbta = sincos(beta)
        salp, calp = sincos(alpha)
        uu = vt * calp * cbta
        vv = vt * sbta
        ww = vt * salp * cbta
        # the scalar kernel's "air is not None" branch (the engine always passes air)
        vt_a, alpha_a, beta_a = vt, alpha, beta
        if a9 != 0.0 or a10 != 0.0 or a11 != 0.0:
            vt_a = vt + a9
            alpha_a = alpha + a10
            beta_a = beta + a11
        p_a = p - a6
        q_a = q - a7
        r_a = r - a8
        # air_data with the pluggable pow
        tfac = 1.0 - 0.703e-5 * alt
        temp = 519.0 * tfac if alt < 35000.0 else 390.0
        rho = 2.377e-3 * pow414(tfac)
        mach = vt_a / sqrt(1.4 * 1716.3 * temp)
        qbar = 0.5 * rho * vt_a * vt_a
        power_cmd = K.throttle_gearing(throttle)
        pdot = K.power_dot(power, power_cmd)
        t = K.thrust(power, alt, mach, T)
        cxt, cyt, czt, clt, cmt, cnt = K.aero_coefficients_scaled(
            vt_a, alpha_a, beta_a, p_a, q_a, r_a, el, ail, rdr, xcg, T, aero_scale, control_scale
        )
        rm = K.RM_PER_SLUG / mass_scale
        ri = 1.0 / inertia_scale
        sth, cth = sincos(theta)
        sph, cph = sincos(phi)
        spsi, cpsi = sincos(psi)
        qs = qbar * K.S_FT2
        gcth = K.G_FTPS2 * cth

        udot = r * vv - q * ww - K.G_FTPS2 * sth + rm * (qs * cxt + t)
        vdot = p * ww - r * uu + gcth * sph + rm * qs * cyt
        wdot = q * uu - p * vv + gcth * cph + rm * qs * czt
        dum = uu * uu + ww * ww
        vtdot = (uu * udot + vv * vdot + ww * wdot) / vt
        d1 = (uu * wdot - ww * udot) / dum
        d2 = (vt * vdot - vv * vtdot) * cbta / dum

        qsph = q * sph
        rcph = r * cph
        d3 = p + (sth / cth) * (qsph + rcph)
        d4 = q * cph - r * sph
        d5 = (qsph + rcph) / cth

        roll = qs * K.B_FT * clt
        pitch = qs * K.CBAR_FT * cmt
        yaw = qs * K.B_FT * cnt
        c3, c4, c7, c9 = K.C3 * ri, K.C4 * ri, K.C7 * ri, K.C9 * ri
        d6 = (K.C2 * p + K.C1 * r + c4 * K.HE) * q + c3 * roll + c4 * yaw
        d7 = (K.C5 * p - c7 * K.HE) * r + K.C6 * (r * r - p * p) + c7 * pitch
        d8 = (K.C8 * p - K.C2 * r + c9 * K.HE) * q + c4 * roll + c9 * yaw

        t1 = sph * cpsi
        t2 = cph * sth
        t3 = sph * spsi
        s1 = cth * cpsi
        s2 = cth * spsi
        s3 = t1 * sth - cph * spsi
        s4 = t3 * sth + cph * cpsi
        s5 = sph * cth
        s6 = t2 * cpsi + t3
        s7 = t2 * spsi - t1
        s8 = cph * cth
        d9 = uu * s1 + vv * s3 + ww * s6
        d10 = uu * s2 + vv * s4 + ww * s7
        d11 = uu * sth - vv * s5 - ww * s8
        return (
            vtdot,
            d1,
            d2,
            d3,
            d4,
            d5,
            d6,
            d7,
            d8,
            d9,
            d10,
            d11,
            pdot,
            qbar,
            mach,
            t,
            cxt,
            cyt,
            czt,
            calp,
            salp,
            cbta,
            sbta,
            cph,
            sph,
            cth,
            sth,
        )

    return body


def _make(body, L, NRT, fl):
    """Kernel over flat 1-D arrays: X (13*L), U (4*L), PP (5*L), AIR (12*L), XD (13*L),
    AUX (14*L). fl: element (field f, lane l) at f*L + l, else at l*NF + f.

    Flat arrays and a compile-time L make every offset a constant, so that LLVM can prove
    that the rows of XD/AUX do not overlap (with 2-D arrays the row stride is a run-time
    value and the vectoriser needs run-time overlap checks, which it refuses here)."""
    if fl:

        def ix(nf, f, l):
            return f * L + l
    else:

        def ix(nf, f, l):
            return l * nf + f

    ix = njit(inline="always")(ix)

    @njit(fastmath=FASTMATH, error_model="numpy", _nrt=NRT)
    def kernel(X, U, PP, AIR, T, XD, AUX):
        for l in range(L):
            o = body(
                X[ix(13, 0, l)],
                X[ix(13, 1, l)],
                X[ix(13, 2, l)],
                X[ix(13, 3, l)],
                X[ix(13, 4, l)],
                X[ix(13, 5, l)],
                X[ix(13, 6, l)],
                X[ix(13, 7, l)],
                X[ix(13, 8, l)],
                X[ix(13, 11, l)],
                X[ix(13, 12, l)],
                U[ix(4, 0, l)],
                U[ix(4, 1, l)],
                U[ix(4, 2, l)],
                U[ix(4, 3, l)],
                PP[ix(5, 0, l)],
                PP[ix(5, 1, l)],
                PP[ix(5, 2, l)],
                PP[ix(5, 3, l)],
                PP[ix(5, 4, l)],
                AIR[ix(12, 6, l)],
                AIR[ix(12, 7, l)],
                AIR[ix(12, 8, l)],
                AIR[ix(12, 9, l)],
                AIR[ix(12, 10, l)],
                AIR[ix(12, 11, l)],
                T,
            )
            XD[ix(13, 0, l)] = o[0]
            XD[ix(13, 1, l)] = o[1]
            XD[ix(13, 2, l)] = o[2]
            XD[ix(13, 3, l)] = o[3]
            XD[ix(13, 4, l)] = o[4]
            XD[ix(13, 5, l)] = o[5]
            XD[ix(13, 6, l)] = o[6]
            XD[ix(13, 7, l)] = o[7]
            XD[ix(13, 8, l)] = o[8]
            XD[ix(13, 9, l)] = o[9]
            XD[ix(13, 10, l)] = o[10]
            XD[ix(13, 11, l)] = o[11]
            XD[ix(13, 12, l)] = o[12]
            AUX[ix(14, 0, l)] = o[13]
            AUX[ix(14, 1, l)] = o[14]
            AUX[ix(14, 2, l)] = o[15]
            AUX[ix(14, 3, l)] = o[16]
            AUX[ix(14, 4, l)] = o[17]
            AUX[ix(14, 5, l)] = o[18]
            AUX[ix(14, 6, l)] = o[19]
            AUX[ix(14, 7, l)] = o[20]
            AUX[ix(14, 8, l)] = o[21]
            AUX[ix(14, 9, l)] = o[22]
            AUX[ix(14, 10, l)] = o[23]
            AUX[ix(14, 11, l)] = o[24]
            AUX[ix(14, 12, l)] = o[25]
            AUX[ix(14, 13, l)] = o[26]

    return kernel


def make_fl(body, L, NRT=False):
    """Layout (field, lane), flat."""
    return _make(body, L, NRT, True)


def make_lf(body, L, NRT=False):
    """Layout (lane, field), flat."""
    return _make(body, L, NRT, False)


@njit(fastmath=FASTMATH)
def scalar_loop(X, U, PP, AIR, T, XD, AUX):
    """Reference: the project's scalar kernel once per lane, (lane, field) arrays."""
    for l in range(X.shape[0]):
        o = K.xdot_scaled(
            X[l], U[l, 0], U[l, 1], U[l, 2], U[l, 3], PP[l, 0], T, XD[l], PP[l, 1], PP[l, 2], PP[l, 3], PP[l, 4], AIR[l]
        )
        AUX[l, 0] = o[0]
        AUX[l, 1] = o[1]
        AUX[l, 2] = o[2]
        AUX[l, 3] = o[3]
        AUX[l, 4] = o[4]
        AUX[l, 5] = o[5]
        AUX[l, 6] = o[6]
        AUX[l, 7] = o[7]
        AUX[l, 8] = o[8]
        AUX[l, 9] = o[9]
        AUX[l, 10] = o[10]
        AUX[l, 11] = o[11]
        AUX[l, 12] = o[12]
        AUX[l, 13] = o[13]
