"""The paper's B_f (``full_jacobian = false`` of SMIGC and SMIGC-STA) against the paper's formula.

Paper eq. (22): B_f = I_m^-1 qbar S diag(b Cl_da, cbar Cm_de, b Cn_dr), with the full inertia
matrix I_m = [[Ix, 0, -Ixz], [0, Iy, 0], [-Ixz, 0, Iz]]. Here I_m^-1 is inverted with numpy from
the data file's inertias, and the three control derivatives come from the independent reference
model (tests/reference_f16.py) by finite differences, not from smigc. The model itself uses the
textbook's rounded c3, c4, c7, c9 (data README section 2), within 3e-4 of the exact inverse.
"""

from __future__ import annotations

import numpy as np

import reference_f16 as ref
from smigc.f16 import control_derivatives as derivatives
from smigc.f16 import kernels
from smigc.f16.tables import packed_tables
from smigc.laws import smigc as sm

T = packed_tables("textbook")
RTOD = 57.29578


def _inertia_inverse() -> np.ndarray:
    c = ref.data()["constants"]
    ixx, iyy, izz, ixz = (c[f"{k}_slugft2"] for k in ("Ixx", "Iyy", "Izz", "Ixz"))
    return np.linalg.inv(np.array([[ixx, 0.0, -ixz], [0.0, iyy, 0.0], [-ixz, 0.0, izz]]))


def _states(n: int, seed: int):
    """(alpha rad, beta rad, elevator deg, xcg, qbar lbf/ft^2), elevator 0.05 deg or more off a breakpoint."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        el = rng.uniform(-22.0, 22.0)
        if abs(el / 12.0 - round(el / 12.0)) * 12.0 < 0.05:
            continue
        alpha, beta = rng.uniform(-5.0, 40.0) / RTOD, rng.uniform(-20.0, 20.0) / RTOD
        out.append((alpha, beta, el, rng.choice([0.30, 0.35, 0.38]), rng.uniform(50.0, 900.0)))
    return out


def _paper_bf_reference(alpha, beta, el, xcg, qbar) -> np.ndarray:
    """I_m^-1 qbar S diag(b Cl_da, cbar Cm_de, b Cn_dr), the derivatives per deg by finite differences."""
    tb = ref.tables("textbook")

    def coefficients(de, da, dr):
        return ref.coefficients(tb, 500.0, alpha, beta, 0.0, 0.0, 0.0, de, da, dr, xcg)

    base = coefficients(el, 0.0, 0.0)
    cl_da = coefficients(el, 1.0, 0.0)[3] - base[3]  # Cl and Cn are linear in the aileron and rudder
    cn_dr = coefficients(el, 0.0, 1.0)[5] - base[5]
    step = 1e-3  # Cm is piecewise linear in the elevator: stay in the cell
    cm_de = (coefficients(el + step, 0.0, 0.0)[4] - coefficients(el - step, 0.0, 0.0)[4]) / (2.0 * step)
    moments = qbar * tb.S * np.diag([tb.b * cl_da, tb.cbar * cm_de, tb.b * cn_dr])
    return _inertia_inverse() @ moments


def _full_bf(alpha, beta, el, xcg, qbar) -> np.ndarray:
    b0, b2, b4, b6, b8 = derivatives.moment_control_jacobian_values(alpha, beta, el, xcg, T, qbar)
    return np.array([[b0, 0.0, b2], [0.0, b4, 0.0], [b6, 0.0, b8]])


def test_paper_bf_is_inertia_inverse_times_the_diagonal_derivatives():
    for alpha, beta, el, xcg, qbar in _states(40, seed=3):
        paper = _full_bf(alpha, beta, el, xcg, qbar)
        sm.paper_control_jacobian(paper)
        expected = _paper_bf_reference(alpha, beta, el, xcg, qbar)
        for i, j in ((0, 1), (1, 0), (1, 2), (2, 1)):
            assert paper[i, j] == 0.0 and expected[i, j] == 0.0
        # the four roll-yaw entries, the I_xz coupling (0, 2) and (2, 0) included, and q-dot's
        for i, j in ((0, 0), (0, 2), (1, 1), (2, 0), (2, 2)):
            assert expected[i, j] != 0.0
            np.testing.assert_allclose(paper[i, j], expected[i, j], rtol=1e-3, err_msg=f"B_f[{i}, {j}]")


def test_paper_bf_off_diagonal_terms_are_the_inertia_coupling():
    """B_f[0, 2] / B_f[2, 2] = (I^-1)[0, 2] / (I^-1)[2, 2] = Ixz / Ixx and B_f[2, 0] / B_f[0, 0] = Ixz / Izz:
    the coupling that a diagonal B_f would zero."""
    inv = _inertia_inverse()
    for alpha, beta, el, xcg, qbar in _states(10, seed=5):
        paper = _full_bf(alpha, beta, el, xcg, qbar)
        sm.paper_control_jacobian(paper)
        np.testing.assert_allclose(paper[0, 2] / paper[2, 2], inv[0, 2] / inv[2, 2], rtol=1e-3)
        np.testing.assert_allclose(paper[2, 0] / paper[0, 0], inv[2, 0] / inv[0, 0], rtol=1e-3)


def test_paper_bf_keeps_the_full_jacobians_direct_terms_when_cross_derivatives_vanish():
    """With Cl_dr = Cn_da = 0 the full Jacobian is the paper's: the function must leave it unchanged."""
    inv = _inertia_inverse()
    roll, pitch, yaw = -2.0e4, -3.0e4, -1.5e4  # ft lbf per deg
    moments = np.diag([roll, pitch, yaw])
    full = np.array([[kernels.C3 * roll, 0.0, kernels.C4 * yaw], [0.0, kernels.C7 * pitch, 0.0],
                     [kernels.C4 * roll, 0.0, kernels.C9 * yaw]])  # fmt: skip
    paper = full.copy()
    sm.paper_control_jacobian(paper)
    np.testing.assert_allclose(paper, full, rtol=1e-13, atol=0.0)
    np.testing.assert_allclose(paper, inv @ moments, rtol=1e-3)
