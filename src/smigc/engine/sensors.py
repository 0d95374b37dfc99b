"""The sensor block: what the law sees of the chaser (compiled).

Today: seeded 1-sigma Gaussian noise on the 12 kinematic states (speed, alpha/beta,
attitude, body rates, position), drawn from :func:`smigc.rng.noise_normal` keyed by the
seed, the step and the channel, so that it does not depend on threads or chunking.
Parameters (model units): :data:`PARAMS`.
"""

from __future__ import annotations

from numba import njit

from smigc.layouts import Layout, Slot
from smigc.rng import noise_normal

_CACHE = True

MIN_SAMPLE_RATE_HZ = 1.0
"""Slowest law rate, ``sensors.sample_rate_hz`` (a sample every second of flight at least):
below it the law's held command outlasts the F-16's rigid-body motions it steers, so the
aircraft flies open loop between samples. Linearised at the paper's trim (154 m/s, 524 m):
the roll mode's time constant is 0.29 s, the pitch modes' 0.54 and 1.0 s, and the Dutch roll
oscillates at 0.48 Hz, which 1 Hz samples only just twice a period."""

PARAMS = Layout(
    "SensorParams",
    (
        Slot("seed", "-", "noise seed (with the step and the channel it keys every draw)"),
        Slot("speed_fps", "ft/s", "1-sigma noise on the airspeed"),
        Slot("alpha_beta_rad", "rad", "1-sigma noise on alpha and beta"),
        Slot("attitude_rad", "rad", "1-sigma noise on roll, pitch and yaw"),
        Slot("rates_rps", "rad/s", "1-sigma noise on the body rates"),
        Slot("position_ft", "ft", "1-sigma noise on north, east and altitude"),
    ),
    "the sensor block's parameters",
)
SENSOR = PARAMS.index

CHANNEL_STATES = (0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11)
"""Noise channel i perturbs model state i (VT, alpha, beta, phi, theta, psi, p, q, r, north, east, altitude)."""


@njit(cache=_CACHE)
def has_noise(SP):
    """True when any noise is on (``SP`` the sensor parameters)."""
    return (
        SP[SENSOR.speed_fps]
        + SP[SENSOR.alpha_beta_rad]
        + SP[SENSOR.attitude_rad]
        + SP[SENSOR.rates_rps]
        + SP[SENSOR.position_ft]
    ) > 0.0


@njit(cache=_CACHE)
def measure(x, SP, k, out):
    """The chaser state (13) the law's sensors report at step ``k``: truth plus seeded noise."""
    for i in range(13):
        out[i] = x[i]
    seed = int(SP[SENSOR.seed])
    sig = (
        SP[SENSOR.speed_fps],
        SP[SENSOR.alpha_beta_rad],
        SP[SENSOR.alpha_beta_rad],
        SP[SENSOR.attitude_rad],
        SP[SENSOR.attitude_rad],
        SP[SENSOR.attitude_rad],
        SP[SENSOR.rates_rps],
        SP[SENSOR.rates_rps],
        SP[SENSOR.rates_rps],
        SP[SENSOR.position_ft],
        SP[SENSOR.position_ft],
        SP[SENSOR.position_ft],
    )
    for i in range(12):
        if sig[i] > 0.0:
            out[i] += sig[i] * noise_normal(seed, k, i)
