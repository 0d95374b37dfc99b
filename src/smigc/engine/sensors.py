"""The sensor block: what the law sees of the chaser (compiled).

Today: seeded 1-sigma Gaussian noise on the 12 kinematic states (speed, alpha/beta,
attitude, body rates, position), drawn from :func:`smigc.rng.noise_normal` keyed by the
seed, the step and the channel, so that it does not depend on threads or chunking.
Parameters (model units): :data:`SENSOR_PARAMS` = (seed, speed ft/s, alpha/beta rad,
attitude rad, rates rad/s, position ft).
"""

from __future__ import annotations

from numba import njit

from smigc.rng import noise_normal

_CACHE = True

MIN_SAMPLE_RATE_HZ = 1.0
"""Slowest law rate, ``sensors.sample_rate_hz`` (a sample every second of flight at least):
below it the law's held command outlasts the F-16's rigid-body motions it steers, so the
aircraft flies open loop between samples. Linearised at the paper's trim (154 m/s, 524 m):
the roll mode's time constant is 0.29 s, the pitch modes' 0.54 and 1.0 s, and the Dutch roll
oscillates at 0.48 Hz, which 1 Hz samples only just twice a period."""

N_SENSOR_PARAMS = 6
(SEED, SPEED, ALPHA_BETA, ATTITUDE, RATES, POSITION) = range(N_SENSOR_PARAMS)

CHANNEL_STATES = (0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11)
"""Noise channel i perturbs model state i (VT, alpha, beta, phi, theta, psi, p, q, r, north, east, altitude)."""


@njit(cache=_CACHE)
def has_noise(SP):
    """True when any noise is on (``SP`` the sensor parameters)."""
    return (SP[SPEED] + SP[ALPHA_BETA] + SP[ATTITUDE] + SP[RATES] + SP[POSITION]) > 0.0


@njit(cache=_CACHE)
def measure(x, SP, k, out):
    """The chaser state (13) the law's sensors report at step ``k``: truth plus seeded noise."""
    for i in range(13):
        out[i] = x[i]
    seed = int(SP[SEED])
    sig = (
        SP[SPEED],
        SP[ALPHA_BETA],
        SP[ALPHA_BETA],
        SP[ATTITUDE],
        SP[ATTITUDE],
        SP[ATTITUDE],
        SP[RATES],
        SP[RATES],
        SP[RATES],
        SP[POSITION],
        SP[POSITION],
        SP[POSITION],
    )
    for i in range(12):
        if sig[i] > 0.0:
            out[i] += sig[i] * noise_normal(seed, k, i)
