"""Counter-based random numbers for the compiled loop (no generator state to carry).

A draw depends only on ``(seed, step, channel)``, so a seeded engagement gives the same
noise whatever the threads, the chunking or the Dask workers. Sensor noise uses channels
0..63 of a step; other blocks (turbulence) take their own seed streams.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from smigc.f16.numerics import INLINE

_CACHE = True

CHANNELS_PER_STEP = 64
"""Channels available to one seed at one step."""


@njit(cache=_CACHE, **INLINE)
def splitmix64(z):
    """One round of SplitMix64 (Steele, Lea & Flood 2014) on a uint64."""
    z = z + np.uint64(0x9E3779B97F4A7C15)
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))


@njit(cache=_CACHE)
def noise_normal(seed, step, channel):
    """Standard normal draw that depends only on (seed, step, channel): Box-Muller on a hash.

    ``channel`` must be below :data:`CHANNELS_PER_STEP`.
    """
    a = splitmix64(draw_key(seed, step, channel))
    b = splitmix64(a)
    u1 = ((a >> np.uint64(11)) + np.uint64(1)) * (1.0 / 9007199254740993.0)
    u2 = (b >> np.uint64(11)) * (1.0 / 9007199254740992.0)
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)


ZIGGURAT_LAYERS = 256


def _ziggurat_tables(n: int = ZIGGURAT_LAYERS) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
    """The layers of Marsaglia & Tsang's ziggurat (J. Stat. Softw. 5(8), 2000) for exp(-x²/2).

    ``n`` strips of equal area v cover the half-density: strip 0 is the base (width
    X[0] = v / f(r), the rectangle [0, r] plus the tail beyond r), strip i >= 1 spans
    f(X[i]) .. f(X[i+1]) with width X[i]; X[1] = r, X[n] = 0. r solves the closing condition
    f(X[n-1]) + v / X[n-1] = 1 (bisection here, to round-off). Returns (r, X, ratio, F) with
    ratio[i] = X[i+1] / X[i] (the fast path's bound) and F[i] = f(X[i]).
    """

    def f(x):
        return math.exp(-0.5 * x * x)

    def close(r):
        v = r * f(r) + math.sqrt(math.pi / 2.0) * math.erfc(r / math.sqrt(2.0))
        x = r
        for _ in range(n - 2):
            y = f(x) + v / x
            if y >= 1.0:
                return 1.0, v  # the strips reach the top too early: r too small
            x = math.sqrt(-2.0 * math.log(y))
        return f(x) + v / x - 1.0, v

    lo, hi = 1.0, 10.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if close(mid)[0] > 0.0:
            lo = mid
        else:
            hi = mid
    r = hi
    v = close(r)[1]
    X = np.empty(n + 1)
    X[0] = v / f(r)
    X[1] = r
    for i in range(1, n - 1):
        X[i + 1] = math.sqrt(-2.0 * math.log(f(X[i]) + v / X[i]))
    X[n] = 0.0
    F = np.array([f(x) for x in X])
    F[n] = 1.0
    ratio = X[1:] / X[:-1]
    return r, X, ratio, F


_ZIG_R, _ZIG_X, _ZIG_RATIO, _ZIG_F = _ziggurat_tables()


@njit(cache=_CACHE, **INLINE)
def _unit(h):
    """Uniform in [0, 1) from the top 53 bits of a uint64."""
    return (h >> np.uint64(11)) * (1.0 / 9007199254740992.0)


@njit(cache=_CACHE, **INLINE)
def draw_key(seed, step, channel):
    """The uint64 key of (seed, step, channel) that :func:`noise_normal` and
    :func:`normal_draw` hash their words from."""
    return splitmix64(splitmix64(np.uint64(seed)) + np.uint64(step) * np.uint64(64) + np.uint64(channel))


GOLDEN64 = 0x9E3779B97F4A7C15
"""SplitMix64's increment: word j of the stream from a key is ``splitmix64(key + j GOLDEN64)``."""


@njit(cache=_CACHE, **INLINE)
def normal_draw(seed, step, channel):
    """Standard normal draw that depends only on (seed, step, channel): the ziggurat.

    The key is :func:`noise_normal`'s; the uint64 words are the SplitMix64 chain from it. A
    word's low 8 bits pick the layer, its top 53 bits the signed abscissa; about 99 % of
    draws end there (no transcendental function); the wedges and the tail (beyond r ≈ 3.65,
    Marsaglia's exponential method) take more words. Exact in distribution up to round-off.
    """
    return ziggurat(draw_key(seed, step, channel))


@njit(cache=_CACHE, **INLINE)
def stream_normal(key, j):
    """Draw ``j`` (0, 1, ...) of the stream keyed by ``key`` (:func:`draw_key`): the ziggurat
    started from word j of SplitMix64's own stream from the key, ``splitmix64(key + (j + 1)
    GOLDEN64)``. One hash a draw where :func:`normal_draw` takes two (a key of its own per draw):
    the blocks that make many draws per step (turbulence) key a step once."""
    return ziggurat(key + np.uint64(j) * np.uint64(GOLDEN64))


@njit(cache=_CACHE, **INLINE)
def ziggurat(h):
    """A standard normal from the SplitMix64 chain after the uint64 ``h`` (Marsaglia & Tsang's
    ziggurat on :data:`ZIGGURAT_LAYERS` strips; see :func:`normal_draw`)."""
    for _ in range(1000):  # a retry has probability ~1 %: the loop never runs out in practice
        h = splitmix64(h)
        i = int(h & np.uint64(ZIGGURAT_LAYERS - 1))
        u = 2.0 * _unit(h) - 1.0
        if abs(u) < _ZIG_RATIO[i]:
            return u * _ZIG_X[i]
        if i == 0:
            while True:
                h = splitmix64(h)
                a = -math.log(1.0 - _unit(h)) / _ZIG_R
                h = splitmix64(h)
                b = -math.log(1.0 - _unit(h))
                if b + b > a * a:
                    return _ZIG_R + a if u > 0.0 else -(_ZIG_R + a)
        x = u * _ZIG_X[i]
        h = splitmix64(h)
        if _ZIG_F[i] + _unit(h) * (_ZIG_F[i + 1] - _ZIG_F[i]) < math.exp(-0.5 * x * x):
            return x
    return 0.0
