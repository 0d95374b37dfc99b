"""Pure-numpy, vectorised Stevens & Lewis F-16 derivative: the benchmarks' reference.

Written straight from the data README (``/work/shared/data/f16/README.md``, sections 3-7)
and the data JSON, independently of :mod:`smigc.f16.kernels`: it reads the tables *by name*
from the JSON shipped with the package (:func:`smigc.f16.tables.raw_data`, identical to the
shared copy), takes each grid (first breakpoint, spacing, count) from the table's own
``axes`` and the constants from ``constants`` / ``inertia_coefficients``. It does not use the
packed vector or its offsets, so agreeing with the kernel also checks the packing.

Units as in the README: state (N, 13) in ft, ft/s, rad, rad/s, %; control (N, 4) throttle
0..1 and surfaces in deg. No validation: the inputs are assumed finite and valid.
"""

from __future__ import annotations

import numpy as np

from smigc.f16.tables import raw_data

AERO_2D = ("CX", "CM", "CL", "CN", "DLDA", "DLDR", "DNDA", "DNDR")
THRUST = ("THRUST_IDLE", "THRUST_MIL", "THRUST_MAX")


class NumpyF16:
    """The 13-state derivative of README sections 3-7, vectorised over rows with numpy."""

    def __init__(self, table_set: str = "textbook", data: dict | None = None):
        data = raw_data() if data is None else data
        tables = data["tables"]
        self.F = {name: np.asarray(t["values"], dtype=np.float64) for name, t in tables.items()}
        if table_set == "aerobench":
            variant = data["known_table_variants"]["aerobench_lineage"]
            self.F["CL"] = np.asarray(variant["CL_values"], dtype=np.float64)
            self.F["CZ_ALPHA"] = np.asarray(variant["CZ_ALPHA_values"], dtype=np.float64)
        elif table_set != "textbook":
            raise ValueError(f"unknown table set {table_set!r}")
        # Grids from the JSON axes: (x0, dx, n) per numeric axis.
        self.grid = {}
        for name, t in tables.items():
            axes = []
            for ax in t["axes"]:
                if "spacing" not in ax:  # DAMP's second axis is a list of coefficients
                    continue
                bp = ax["breakpoints"]
                axes.append((float(bp[0]), float(ax["spacing"]), len(bp)))
            self.grid[name] = axes
        self.damp_labels = tables["DAMP"]["axes"][1]["labels"]
        c = data["constants"]
        self.S = c["S_ft2"]
        self.b = c["b_ft"]
        self.cbar = c["cbar_ft"]
        self.rm = c["inv_mass_per_slug"]
        self.g = c["g_ftps2"]
        self.he = c["he_slugft2ps"]
        self.xcg_ref = c["xcg_ref"]
        self.rtod = c["rtod"]
        self.c = data["inertia_coefficients"]["values_used_by_reference"]

    # -- README section 5: uniform grids, clamped cell, unclamped fraction ---------------
    @staticmethod
    def _cell(x, axis):
        x0, dx, n = axis
        s = (x - x0) / dx
        k = np.clip(np.floor(s), 0, n - 2)
        return k.astype(np.intp), s - k

    @staticmethod
    def _lin1(F, k, t):
        return (1.0 - t) * F[k] + t * F[k + 1]

    @staticmethod
    def _lin2(F, k, t, j, u):
        ncols = F.shape[1]
        flat = F.ravel()
        i00 = k * ncols + j
        i10 = i00 + ncols
        return (
            (1.0 - t) * (1.0 - u) * flat[i00]
            + t * (1.0 - u) * flat[i10]
            + (1.0 - t) * u * flat[i00 + 1]
            + t * u * flat[i10 + 1]
        )

    def xdot(self, X, U, xcg: float = 0.35) -> np.ndarray:
        """dx/dt of every row of ``X`` (N, 13) under ``U`` (N, 4); returns (N, 13)."""
        X = np.asarray(X, dtype=np.float64)
        U = np.asarray(U, dtype=np.float64)
        F, G, c = self.F, self.grid, self.c
        vt, alpha, beta, phi, theta, psi, p, q, r = (X[:, i] for i in range(9))
        alt, power = X[:, 11], X[:, 12]
        thr, el, ail, rdr = (U[:, i] for i in range(4))

        # -- 3. air data
        tau = 1.0 - 0.703e-5 * alt
        temp = np.where(alt < 35000.0, 519.0 * tau, 390.0)
        rho = 2.377e-3 * tau**4.14
        mach = vt / np.sqrt(1.4 * 1716.3 * temp)
        qbar = 0.5 * rho * vt * vt

        # -- 4. engine: gearing, power lag, thrust
        pc = np.where(thr <= 0.77, 64.94 * thr, 217.38 * thr - 117.38)
        cmd_hi = pc >= 50.0
        pow_hi = power >= 50.0
        target = np.where(cmd_hi, np.where(pow_hi, pc, 60.0), np.where(pow_hi, 40.0, pc))
        dp = target - power
        rtau = np.where(dp <= 25.0, 1.0, np.where(dp >= 50.0, 0.1, 1.9 - 0.036 * dp))
        rate = np.where(pow_hi, 5.0, rtau)
        pdot = rate * (target - power)

        h = np.where(alt >= 0.0, alt, 0.01)
        kh, th = self._cell(h, G["THRUST_IDLE"][0])
        km, tm = self._cell(mach, G["THRUST_IDLE"][1])
        t_idle, t_mil, t_max = (self._lin2(F[n], kh, th, km, tm) for n in THRUST)
        thrust = np.where(
            power < 50.0,
            t_idle + (t_mil - t_idle) * 0.02 * power,
            t_mil + (t_max - t_mil) * 0.02 * (power - 50.0),
        )

        # -- 6. aerodynamic build-up
        ad = alpha * self.rtod
        bd = beta * self.rtod
        da = ail / 20.0
        dr = rdr / 30.0
        ka, ta = self._cell(ad, G["CX"][0])
        ke, te = self._cell(el, G["CX"][1])
        kab, tab = self._cell(np.abs(bd), G["CL"][1])
        kb, tb = self._cell(bd, G["DLDA"][1])
        sgn = np.sign(bd)

        cx0 = self._lin2(F["CX"], ka, ta, ke, te)
        cy0 = -0.02 * bd + 0.021 * da + 0.086 * dr
        cz0 = self._lin1(F["CZ_ALPHA"], ka, ta) * (1.0 - (bd / 57.3) ** 2) - 0.19 * (el / 25.0)
        cl0 = (
            sgn * self._lin2(F["CL"], ka, ta, kab, tab)
            + self._lin2(F["DLDA"], ka, ta, kb, tb) * da
            + self._lin2(F["DLDR"], ka, ta, kb, tb) * dr
        )
        cm0 = self._lin2(F["CM"], ka, ta, ke, te)
        cn0 = (
            sgn * self._lin2(F["CN"], ka, ta, kab, tab)
            + self._lin2(F["DNDA"], ka, ta, kb, tb) * da
            + self._lin2(F["DNDR"], ka, ta, kb, tb) * dr
        )

        damp = (1.0 - ta)[:, None] * F["DAMP"][ka] + ta[:, None] * F["DAMP"][ka + 1]  # (N, 9)
        d = {label: damp[:, i] for i, label in enumerate(self.damp_labels)}
        qh = self.cbar * q / (2.0 * vt)
        ph = self.b * p / (2.0 * vt)
        rh = self.b * r / (2.0 * vt)
        cx = cx0 + qh * d["CXq"]
        cy = cy0 + rh * d["CYr"] + ph * d["CYp"]
        cz = cz0 + qh * d["CZq"]
        cl = cl0 + rh * d["Clr"] + ph * d["Clp"]
        cm = cm0 + qh * d["Cmq"] + cz * (self.xcg_ref - xcg)
        cn = cn0 + rh * d["Cnr"] + ph * d["Cnp"] - cy * (self.xcg_ref - xcg) * self.cbar / self.b

        # -- 7. equations of motion
        sa, ca = np.sin(alpha), np.cos(alpha)
        sb, cb = np.sin(beta), np.cos(beta)
        sph, cph = np.sin(phi), np.cos(phi)
        sth, cth = np.sin(theta), np.cos(theta)
        sps, cps = np.sin(psi), np.cos(psi)
        u_ = vt * ca * cb
        v_ = vt * sb
        w_ = vt * sa * cb
        qs = qbar * self.S
        g = self.g
        udot = r * v_ - q * w_ - g * sth + self.rm * (qs * cx + thrust)
        vdot = p * w_ - r * u_ + g * cth * sph + self.rm * qs * cy
        wdot = q * u_ - p * v_ + g * cth * cph + self.rm * qs * cz
        uw2 = u_ * u_ + w_ * w_
        vtdot = (u_ * udot + v_ * vdot + w_ * wdot) / vt

        out = np.empty((X.shape[0], 13))
        out[:, 0] = vtdot
        out[:, 1] = (u_ * wdot - w_ * udot) / uw2
        out[:, 2] = (vt * vdot - v_ * vtdot) * cb / uw2

        qr = q * sph + r * cph
        out[:, 3] = p + np.tan(theta) * qr
        out[:, 4] = q * cph - r * sph
        out[:, 5] = qr / cth

        L = qs * self.b * cl
        M = qs * self.cbar * cm
        N = qs * self.b * cn
        he = self.he
        out[:, 6] = (c["c2"] * p + c["c1"] * r + c["c4"] * he) * q + c["c3"] * L + c["c4"] * N
        out[:, 7] = (c["c5"] * p - c["c7"] * he) * r + c["c6"] * (r * r - p * p) + c["c7"] * M
        out[:, 8] = (c["c8"] * p - c["c2"] * r + c["c9"] * he) * q + c["c4"] * L + c["c9"] * N

        out[:, 9] = u_ * cth * cps + v_ * (sph * sth * cps - cph * sps) + w_ * (cph * sth * cps + sph * sps)
        out[:, 10] = u_ * cth * sps + v_ * (sph * sth * sps + cph * cps) + w_ * (cph * sth * sps - sph * cps)
        out[:, 11] = u_ * sth - v_ * sph * cth - w_ * cph * cth
        out[:, 12] = pdot
        return out
