"""What a law's compiled step may call: 3x3 linear algebra, the kinematics of eq. (19), the
angle wrap, the control Jacobian out of the observation, and stack scratch.

All are numba ``njit`` functions, inlined into the caller (no call overhead in a step):

* ``solve3(M, rhs, out) -> bool``: ``M out = rhs`` for a (3, 3) ``M`` by Cramer's rule; False
  (``out`` untouched) when ``M`` is singular relative to its row norms (:data:`SINGULAR_TOL`);
* ``matmul3(A, B, out)``: ``out = A @ B`` for (3, 3) arrays;
* ``stability_to_rates(alpha, beta, Bs)``, ``stability_to_rates_trig(ca, sa, cb, sb, Bs)``:
  B_s of eq. (19), (alpha, beta, mu)-dot = B_s (p, q, r) + d_s, into a (3, 3) ``Bs``;
* ``wrap_angle(a) -> float``: ``a`` (rad) wrapped to (-pi, pi];
* ``control_jacobian(obs, out)``: B_f (eq. 21) out of the observation into a (3, 3) ``out``;
* ``stack_buffer(n)``: a pointer to ``n`` doubles on the step's stack (for ``numba.carray``).
"""

from __future__ import annotations

import math

from numba import njit

from smigc.f16.numerics import INLINE
from smigc.laws.observation import BF
from smigc.stack import stack_buffer  # noqa: F401  (the law interface's name for it)

SINGULAR_TOL = 1e-9
""":func:`solve3`'s singularity test: |det M| below this times the product of M's row norms."""

_CACHE = True


@njit(cache=_CACHE, **INLINE)
def stability_to_rates(alpha, beta, Bs):
    """B_s of eq. (19): (alpha, beta, mu)-dot = B_s (p, q, r) + d_s."""
    stability_to_rates_trig(math.cos(alpha), math.sin(alpha), math.cos(beta), math.sin(beta), Bs)


@njit(cache=_CACHE, **INLINE)
def stability_to_rates_trig(ca, sa, cb, sb, Bs):
    """:func:`stability_to_rates` from the cosines and sines of alpha and beta."""
    tb = sb / cb
    Bs[0, 0] = -ca * tb
    Bs[0, 1] = 1.0
    Bs[0, 2] = -sa * tb
    Bs[1, 0] = sa
    Bs[1, 1] = 0.0
    Bs[1, 2] = -ca
    Bs[2, 0] = ca / cb
    Bs[2, 1] = 0.0
    Bs[2, 2] = sa / cb


@njit(cache=_CACHE, **INLINE)
def solve3(M, rhs, out):
    """Solve the 3x3 system M out = rhs by Cramer's rule; False when M is singular.

    Singular means |det M| below ``SINGULAR_TOL`` times the product of its row norms
    (Hadamard's bound), a scale-free test that is 1 for orthogonal rows.
    """
    a, b, c = M[0, 0], M[0, 1], M[0, 2]
    d, e, f = M[1, 0], M[1, 1], M[1, 2]
    g, h, i = M[2, 0], M[2, 1], M[2, 2]
    A = e * i - f * h
    B = -(d * i - f * g)
    C = d * h - e * g
    det = a * A + b * B + c * C
    n0 = math.sqrt(a * a + b * b + c * c)
    n1 = math.sqrt(d * d + e * e + f * f)
    n2 = math.sqrt(g * g + h * h + i * i)
    scale = n0 * n1 * n2
    if not (abs(det) > SINGULAR_TOL * scale) or not math.isfinite(det):
        return False
    D = -(b * i - c * h)
    E = a * i - c * g
    F = -(a * h - b * g)
    G = b * f - c * e
    H = -(a * f - c * d)
    K = a * e - b * d
    r0, r1, r2 = rhs[0], rhs[1], rhs[2]
    out[0] = (A * r0 + D * r1 + G * r2) / det
    out[1] = (B * r0 + E * r1 + H * r2) / det
    out[2] = (C * r0 + F * r1 + K * r2) / det
    return True


@njit(cache=_CACHE, **INLINE)
def matmul3(A, B, out):
    """out = A @ B for 3x3 arrays (no temporaries)."""
    for i in range(3):
        for j in range(3):
            out[i, j] = A[i, 0] * B[0, j] + A[i, 1] * B[1, j] + A[i, 2] * B[2, j]


@njit(cache=_CACHE, **INLINE)
def wrap_angle(a):
    """Angle ``a`` (rad) wrapped to (-pi, pi]: ``a`` itself when it is in that range (no
    trigonometry: exact, where atan2(sin a, cos a) is within an ulp or two), otherwise less
    the nearest multiple of 2 pi."""
    if -math.pi < a <= math.pi:
        return a
    w = a - 2.0 * math.pi * math.floor((a + math.pi) / (2.0 * math.pi))
    if w <= -math.pi:
        w += 2.0 * math.pi
    elif w > math.pi:
        w -= 2.0 * math.pi
    return w


@njit(cache=_CACHE, **INLINE)
def control_jacobian(obs, out):
    """Copy B_f out of the observation into a (3, 3) array."""
    for i in range(3):
        for j in range(3):
            out[i, j] = obs[BF + 3 * i + j]
