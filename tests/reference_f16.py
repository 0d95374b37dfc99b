"""Independent pure-Python reference of the Stevens & Lewis F-16 model.

Written straight from the maths in the shared data README (sections 2-7 and 9), scalar
``math`` only, reading nothing from ``smigc`` except the package's JSON data file (the
numbers themselves). It deliberately does not import any ``smigc`` code, so the tests
compare the compiled model against a second, separately written implementation.
"""

from __future__ import annotations

import json
import math
from functools import cache, lru_cache
from importlib import resources

RTOD = 57.29578
G = 32.17
FT = 0.3048  # m per ft (README 10)
TEXTBOOK_SPEED_MPS = 502.0 * FT  # the textbook's trim speed, 502 ft/s
TEXTBOOK_TURN_DPS = math.degrees(0.3)  # the textbook's turn rate, 0.3 rad/s


@lru_cache(maxsize=1)
def data() -> dict:
    text = resources.files("smigc.f16").joinpath("data/f16_stevens_lewis.json").read_text()
    return json.loads(text)


class Tables:
    """One table set as nested Python lists plus its uniform axes (first, spacing, count)."""

    def __init__(self, table_set: str = "textbook"):
        d = data()
        tabs = d["tables"]
        self.values = {name: tabs[name]["values"] for name in tabs}
        if table_set == "aerobench":
            var = d["known_table_variants"]["aerobench_lineage"]
            self.values["CL"] = var["CL_values"]
            self.values["CZ_ALPHA"] = var["CZ_ALPHA_values"]
        elif table_set != "textbook":
            raise KeyError(table_set)
        self.axes = {}
        for name in tabs:
            axes = []
            for ax in tabs[name]["axes"]:
                bp = ax.get("breakpoints")
                if bp is None:
                    axes.append(None)
                else:
                    axes.append((bp[0], bp[1] - bp[0], len(bp)))
            self.axes[name] = axes
        c = d["constants"]
        self.S = c["S_ft2"]
        self.b = c["b_ft"]
        self.cbar = c["cbar_ft"]
        self.rm = c["inv_mass_per_slug"]
        self.xcgr = c["xcg_ref"]
        self.he = c["he_slugft2ps"]
        self.g = c["g_ftps2"]
        self.c = [d["inertia_coefficients"]["values_used_by_reference"][f"c{i}"] for i in range(1, 10)]


def _axis(x, axis):
    x0, dx, n = axis
    s = (x - x0) / dx
    k = min(max(math.floor(s), 0), n - 2)
    return k, s - k


def lookup1(F, axis, x, col=None):
    k, t = _axis(x, axis)
    if col is None:
        return (1.0 - t) * F[k] + t * F[k + 1]
    return (1.0 - t) * F[k][col] + t * F[k + 1][col]


def lookup2(F, ax0, ax1, x, y):
    k, t = _axis(x, ax0)
    j, u = _axis(y, ax1)
    return (1 - t) * (1 - u) * F[k][j] + t * (1 - u) * F[k + 1][j] + (1 - t) * u * F[k][j + 1] + t * u * F[k + 1][j + 1]


def tab(tb: Tables, name, x, y=None):
    ax = tb.axes[name]
    if y is None:
        return lookup1(tb.values[name], ax[0], x)
    return lookup2(tb.values[name], ax[0], ax[1], x, y)


def damp(tb: Tables, alpha_deg):
    F = tb.values["DAMP"]
    ax = tb.axes["DAMP"][0]
    return [lookup1(F, ax, alpha_deg, col=i) for i in range(9)]


def atmosphere(vt, h):
    tau = 1.0 - 0.703e-5 * h
    temp = 519.0 * tau if h < 35000.0 else 390.0
    rho = 2.377e-3 * tau**4.14
    a = math.sqrt(1.4 * 1716.3 * temp)
    return vt / a, 0.5 * rho * vt * vt


def pcmd(th):
    return 64.94 * th if th <= 0.77 else 217.38 * th - 117.38


def rtau(dp):
    if dp <= 25.0:
        return 1.0
    if dp >= 50.0:
        return 0.1
    return 1.9 - 0.036 * dp


def pdot(pa, pc):
    if pc >= 50.0:
        if pa >= 50.0:
            p2, rate = pc, 5.0
        else:
            p2, rate = 60.0, rtau(60.0 - pa)
    else:
        if pa >= 50.0:
            p2, rate = 40.0, 5.0
        else:
            p2, rate = pc, rtau(pc - pa)
    return rate * (p2 - pa)


def thrust(tb: Tables, pa, h, mach):
    hh = 0.01 if h < 0.0 else h
    ti = tab(tb, "THRUST_IDLE", hh, mach)
    tm = tab(tb, "THRUST_MIL", hh, mach)
    tx = tab(tb, "THRUST_MAX", hh, mach)
    if pa < 50.0:
        return ti + (tm - ti) * 0.02 * pa
    return tm + (tx - tm) * 0.02 * (pa - 50.0)


def sign(v):
    return 1.0 if v > 0 else (-1.0 if v < 0 else 0.0)


def coefficients(tb: Tables, vt, alpha, beta, p, q, r, de, da, dr, xcg):
    """(CX, CY, CZ, Cl, Cm, Cn) totals, README section 6."""
    ad = RTOD * alpha
    bd = RTOD * beta
    dah = da / 20.0
    drh = dr / 30.0
    cx0 = tab(tb, "CX", ad, de)
    cy0 = -0.02 * bd + 0.021 * dah + 0.086 * drh
    cz0 = tab(tb, "CZ_ALPHA", ad) * (1.0 - (bd / 57.3) ** 2) - 0.19 * (de / 25.0)
    cl0 = sign(bd) * tab(tb, "CL", ad, abs(bd)) + tab(tb, "DLDA", ad, bd) * dah + tab(tb, "DLDR", ad, bd) * drh
    cm0 = tab(tb, "CM", ad, de)
    cn0 = sign(bd) * tab(tb, "CN", ad, abs(bd)) + tab(tb, "DNDA", ad, bd) * dah + tab(tb, "DNDR", ad, bd) * drh
    cxq, cyr, cyp, czq, clr, clp, cmq, cnr, cnp = damp(tb, ad)
    qh = tb.cbar * q / (2.0 * vt)
    ph = tb.b * p / (2.0 * vt)
    rh = tb.b * r / (2.0 * vt)
    cx = cx0 + qh * cxq
    cy = cy0 + rh * cyr + ph * cyp
    cz = cz0 + qh * czq
    cl = cl0 + rh * clr + ph * clp
    cm = cm0 + qh * cmq + cz * (tb.xcgr - xcg)
    cn = cn0 + rh * cnr + ph * cnp - cy * (tb.xcgr - xcg) * tb.cbar / tb.b
    return cx, cy, cz, cl, cm, cn


def xdot(x, u, xcg=0.35, tables="textbook"):
    """13-entry state derivative as a list (README section 7)."""
    tb = tables if isinstance(tables, Tables) else _tables(tables)
    vt, alpha, beta, phi, theta, psi, p, q, r, _n, _e, h, pa = (float(v) for v in x)
    th, de, da, dr = (float(v) for v in u)
    c1, c2, c3, c4, c5, c6, c7, c8, c9 = tb.c
    mach, qbar = atmosphere(vt, h)
    T = thrust(tb, pa, h, mach)
    cx, cy, cz, cl, cm, cn = coefficients(tb, vt, alpha, beta, p, q, r, de, da, dr, xcg)
    uu = vt * math.cos(alpha) * math.cos(beta)
    vv = vt * math.sin(beta)
    ww = vt * math.sin(alpha) * math.cos(beta)
    qS = qbar * tb.S
    g = tb.g
    ud = r * vv - q * ww - g * math.sin(theta) + tb.rm * (qS * cx + T)
    vd = p * ww - r * uu + g * math.cos(theta) * math.sin(phi) + tb.rm * qS * cy
    wd = q * uu - p * vv + g * math.cos(theta) * math.cos(phi) + tb.rm * qS * cz
    vtd = (uu * ud + vv * vd + ww * wd) / vt
    ad = (uu * wd - ww * ud) / (uu * uu + ww * ww)
    bd = (vt * vd - vv * vtd) * math.cos(beta) / (uu * uu + ww * ww)
    sphi, cphi = math.sin(phi), math.cos(phi)
    sth, cth = math.sin(theta), math.cos(theta)
    spsi, cpsi = math.sin(psi), math.cos(psi)
    phid = p + math.tan(theta) * (q * sphi + r * cphi)
    thd = q * cphi - r * sphi
    psid = (q * sphi + r * cphi) / cth
    L = qS * tb.b * cl
    M = qS * tb.cbar * cm
    N = qS * tb.b * cn
    pd = (c2 * p + c1 * r + c4 * tb.he) * q + c3 * L + c4 * N
    qd = (c5 * p - c7 * tb.he) * r + c6 * (r * r - p * p) + c7 * M
    rd = (c8 * p - c2 * r + c9 * tb.he) * q + c4 * L + c9 * N
    nd = uu * cth * cpsi + vv * (sphi * sth * cpsi - cphi * spsi) + ww * (cphi * sth * cpsi + sphi * spsi)
    ed = uu * cth * spsi + vv * (sphi * sth * spsi + cphi * cpsi) + ww * (cphi * sth * spsi - sphi * cpsi)
    hd = uu * sth - vv * sphi * cth - ww * cphi * cth
    pad = pdot(pa, pcmd(th))
    return [vtd, ad, bd, phid, thd, psid, pd, qd, rd, nd, ed, hd, pad]


@cache
def _tables(name):
    return Tables(name)


def tables(name="textbook") -> Tables:
    return _tables(name)
