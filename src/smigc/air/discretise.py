"""Exact discretisation of a linear filter driven by white noise, for the small (≤ 4) orders of
the turbulence forming filters: compiled loops on 4×4 arrays, no BLAS calls, no allocation in
the per-matrix helpers.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from smigc.f16.numerics import INLINE

_CACHE = True

MAX_ORDER = 4
"""Largest forming-filter order of one chain (von Kármán v or w with its angular state)."""

MAX_TERMS = 30
"""Most terms of the power series: ‖A h‖ <= 1/8 reaches round-off long before."""
_INV = np.array([0.0] + [1.0 / m for m in range(1, MAX_TERMS + 1)])
"""1 / m: the series multiply by it (no division in their loops)."""


@njit(cache=_CACHE, **INLINE)
def _matmul(X, Y, n, Z):
    """Z = X Y on the leading n×n blocks (Z distinct from X and Y); no BLAS call for 4×4."""
    for i in range(n):
        for j in range(n):
            acc = 0.0
            for m in range(n):
                acc += X[i, m] * Y[m, j]
            Z[i, j] = acc


@njit(cache=_CACHE, **INLINE)
def _congruence(F, Q, n, W, Z):
    """Z = F Q Fᵀ on the leading n×n blocks (W work; Z distinct from F and Q)."""
    _matmul(F, Q, n, W)
    for i in range(n):
        for j in range(n):
            acc = 0.0
            for m in range(n):
                acc += W[i, m] * F[j, m]
            Z[i, j] = acc


@njit(cache=_CACHE, **INLINE)
def add_congruence(F, Q, n, W, Z):
    """Q ← Q + F Q Fᵀ on the leading n×n blocks (W, Z work)."""
    _congruence(F, Q, n, W, Z)
    for i in range(n):
        for j in range(n):
            Q[i, j] += Z[i, j]


@njit(cache=_CACHE, **INLINE)
def symmetrize(Q, n):
    """Q ← (Q + Qᵀ) / 2 on the leading n×n block (round-off in a covariance's two halves)."""
    for r in range(n):
        for q in range(r + 1, n):
            sym = 0.5 * (Q[r, q] + Q[q, r])
            Q[r, q] = sym
            Q[q, r] = sym


@njit(cache=_CACHE, **INLINE)
def square(F, n, W):
    """F ← F F on the leading n×n block (W work)."""
    _matmul(F, F, n, W)
    for i in range(n):
        for j in range(n):
            F[i, j] = W[i, j]


@njit(cache=_CACHE)
def discretise(A, B, n, dt, Phi, Qd):
    """Exact zero-order discretisation of dx = A x dt + B dW over ``dt``: see :func:`discretise_filter`."""
    work = np.empty((4, MAX_ORDER, MAX_ORDER))
    a = np.empty((MAX_TERMS, MAX_ORDER))
    discretise_filter(A, B, n, dt, Phi, Qd, work, a)


@njit(cache=_CACHE)
def discretise_filter(A, B, n, dt, Phi, Qd, work, a):
    """Exact zero-order discretisation of dx = A x dt + B dW over ``dt`` (W a unit Wiener process).

    Φ = e^{A dt} and Q_d = ∫_0^dt e^{Aτ} B Bᵀ e^{Aᵀτ} dτ (the covariance of the step's noise),
    by scaling and squaring: on h = dt / 2^j with ‖A h‖₁ ≤ 1/8 both come from their power series
    summed to round-off, Q_d(h) = h Σ_ij a_i a_jᵀ / (i + j + 1) with a_i = (A h)^i B / i!, then
    j doublings Q_d(2h) = Q_d(h) + Φ(h) Q_d(h) Φ(h)ᵀ, Φ(2h) = Φ(h)².

    Parameters
    ----------
    A : ndarray (MAX_ORDER, MAX_ORDER), 1/s
    B : ndarray (MAX_ORDER,), state units / sqrt(s)
    n : int
        The order actually used (the leading n×n block).
    dt : float
        Step, s.
    Phi, Qd : ndarray (MAX_ORDER, MAX_ORDER)
        Written (leading n×n block).
    work : ndarray (4, MAX_ORDER, MAX_ORDER), a : ndarray (MAX_TERMS, MAX_ORDER)
        Work space (a refresh allocates it once for all chains).
    """
    norm = 0.0
    for j in range(n):
        col = 0.0
        for i in range(n):
            col += abs(A[i, j])
        norm = max(norm, col)
    norm *= dt
    squarings = 0
    while norm > 0.125:
        norm *= 0.5
        squarings += 1
    h = dt / 2.0**squarings
    Ah = work[0]
    term = work[1]
    W = work[2]
    Z = work[3]
    for i in range(n):
        for j in range(n):
            Ah[i, j] = A[i, j] * h
            Phi[i, j] = 0.0
            Qd[i, j] = 0.0
            term[i, j] = 0.0
        term[i, i] = 1.0
        Phi[i, i] = 1.0
    for m in range(1, MAX_TERMS):
        _matmul(term, Ah, n, W)
        inv = _INV[m]
        biggest = 0.0
        for i in range(n):
            for j in range(n):
                t = W[i, j] * inv
                term[i, j] = t
                Phi[i, j] += t
                biggest = max(biggest, abs(t))
        if biggest <= 1e-18:
            break
    scale0 = 0.0
    for i in range(n):
        a[0, i] = B[i]
        scale0 = max(scale0, abs(B[i]))
    count = 1
    for m in range(1, MAX_TERMS):
        inv = _INV[m]
        biggest = 0.0
        for i in range(n):
            acc = 0.0
            for j in range(n):
                acc += Ah[i, j] * a[m - 1, j]
            a[m, i] = acc * inv
            biggest = max(biggest, abs(a[m, i]))
        count = m + 1
        if biggest <= 1e-18 * scale0:
            break
    for total in range(count):  # a_i a_jᵀ ~ ‖A h‖^(i+j) / (i! j!): past round-off beyond i + j = count
        c = h * _INV[total + 1]
        for i in range(total + 1):
            j = total - i
            for r in range(n):
                cr = c * a[i, r]
                for q in range(r, n):
                    Qd[r, q] += cr * a[j, q]
    for r in range(n):
        for q in range(r + 1, n):
            Qd[q, r] = Qd[r, q]
    for _ in range(squarings):
        add_congruence(Phi, Qd, n, W, Z)
        square(Phi, n, W)
    symmetrize(Qd, n)


@njit(cache=_CACHE)
def cholesky_psd(Q, n, G):
    """Lower Cholesky factor G of a positive semi-definite Q (n×n), G Gᵀ = Q.

    Pivots below 1e-13 of the largest diagonal entry (directions the exact discretisation makes
    smaller than double precision can hold) give a zero column instead of a failure.
    """
    dmax = 0.0
    for i in range(n):
        dmax = max(dmax, Q[i, i])
    tol = 1e-13 * dmax
    for i in range(n):
        for j in range(n):
            G[i, j] = 0.0
    for j in range(n):
        d = Q[j, j]
        for k in range(j):
            d -= G[j, k] * G[j, k]
        if d <= tol:
            continue
        g = math.sqrt(d)
        G[j, j] = g
        for i in range(j + 1, n):
            s = Q[i, j]
            for k in range(j):
                s -= G[i, k] * G[j, k]
            G[i, j] = s / g
