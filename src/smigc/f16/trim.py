"""Steady-state trim of the F-16 (data README section 9): level flight, climbs, turns.

All six force and moment equations (VT, alpha, beta, p, q, r derivatives) are driven to
zero over throttle, elevator, alpha, aileron, rudder and beta, with the Euler angles and
body rates fixed by the flight-path angle and the coordinated-turn constraints of Stevens &
Lewis. A trim that does not exist raises ``ValueError`` naming the reason.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from smigc import units
from smigc.f16 import kernels
from smigc.f16.actuators import POSITION_LIMIT_DEG, SURFACES
from smigc.f16.model import check_xcg
from smigc.f16.tables import packed_tables
from smigc.f16.trim_kernel import alpha_for_weight, trim_level_newton

LIMITS = {
    "throttle": (0.0, 1.0),
    **{f"{name}_deg": (-float(lim), float(lim)) for name, lim in zip(SURFACES, POSITION_LIMIT_DEG, strict=True)},
}
"""Control ranges a trim may use: the throttle's, and the actuators' position limits."""
ALPHA_TABLE_DEG = (-10.0, 45.0)
BETA_TABLE_DEG = 30.0
MACH_TABLE_MAX = 1.0
RESIDUAL_TOL = 1e-9


@dataclass(frozen=True)
class TrimResult:
    """A converged trim. Angles in deg, SI elsewhere; ``state``/``control`` in model units."""

    speed_mps: float
    altitude_m: float
    gamma_deg: float
    turn_rate_dps: float
    xcg: float
    throttle: float
    elevator_deg: float
    aileron_deg: float
    rudder_deg: float
    alpha_deg: float
    beta_deg: float
    roll_deg: float
    pitch_deg: float
    power_pct: float
    state: tuple[float, ...]
    control: tuple[float, ...]
    residual: tuple[float, ...]
    tables: str = "textbook"

    @property
    def residual_norm(self) -> float:
        """Largest |derivative| among VT, alpha, beta, p, q, r at the trim (model units)."""
        return float(np.max(np.abs(self.residual)))

    def to_dict(self) -> dict:
        """Plain-Python dict for JSON output: SI and degrees, every field named with its unit.

        ``state``, ``control`` and ``residual`` become dicts keyed by SI names
        (:data:`STATE_SI_FIELDS`: ``speed_mps``, ``alpha_deg``, ..., ``altitude_m``); the
        model-unit vectors stay available as the attributes :attr:`state` / :attr:`control`.
        """
        d = asdict(self)
        d["state"] = state_to_si(self.state)
        d["control"] = dict(zip(CONTROL_SI_FIELDS, self.control, strict=True))
        d["residual"] = {
            name: float(value * scale) for (name, scale), value in zip(RESIDUAL_SI_FIELDS, self.residual, strict=True)
        }
        d["residual_max_model_units"] = self.residual_norm
        return d


STATE_SI_FIELDS: tuple[tuple[str, float], ...] = (
    ("speed_mps", units.FT_TO_M),
    ("alpha_deg", units.DEG_PER_RAD),
    ("beta_deg", units.DEG_PER_RAD),
    ("roll_deg", units.DEG_PER_RAD),
    ("pitch_deg", units.DEG_PER_RAD),
    ("yaw_deg", units.DEG_PER_RAD),
    ("p_dps", units.DEG_PER_RAD),
    ("q_dps", units.DEG_PER_RAD),
    ("r_dps", units.DEG_PER_RAD),
    ("north_m", units.FT_TO_M),
    ("east_m", units.FT_TO_M),
    ("altitude_m", units.FT_TO_M),
    ("power_pct", 1.0),
)
"""The 13 model states as (SI/degree name, factor from the model's unit)."""
CONTROL_SI_FIELDS = ("throttle", "elevator_deg", "aileron_deg", "rudder_deg")
RESIDUAL_SI_FIELDS: tuple[tuple[str, float], ...] = (
    ("speed_rate_mps2", units.FT_TO_M),
    ("alpha_rate_dps", units.DEG_PER_RAD),
    ("beta_rate_dps", units.DEG_PER_RAD),
    ("p_rate_dps2", units.DEG_PER_RAD),
    ("q_rate_dps2", units.DEG_PER_RAD),
    ("r_rate_dps2", units.DEG_PER_RAD),
)
"""The trim residual (VT, alpha, beta, p, q, r derivatives) as (SI name, factor)."""


def state_to_si(state) -> dict[str, float]:
    """A 13-state model vector (ft/s, rad, ft) as a dict of SI/degree fields (:data:`STATE_SI_FIELDS`)."""
    return {name: float(value * scale) + 0.0 for (name, scale), value in zip(STATE_SI_FIELDS, state, strict=True)}


def state_from_si(fields: dict) -> np.ndarray:
    """Inverse of :func:`state_to_si`: the model vector (ft/s, rad, ft) from SI/degree fields."""
    return np.array([fields[name] / scale for name, scale in STATE_SI_FIELDS])


def _attitude(vt, alpha, beta, gamma, turn_rate):
    """Roll, pitch and body rates of a steady (turning) flight (data README section 9)."""
    G = turn_rate * vt / kernels.G_FTPS2
    if G != 0.0:
        a = 1.0 - G * math.tan(alpha) * math.sin(beta)
        b = math.sin(gamma) / math.cos(beta)
        c = 1.0 + G * G * math.cos(beta) ** 2
        num = (a - b * b) + b * math.tan(alpha) * math.sqrt(c * (1.0 - b * b) + G * G * math.sin(beta) ** 2)
        den = a * a - b * b * (1.0 + c * math.tan(alpha) ** 2)
        phi = math.atan(G * math.cos(beta) / math.cos(alpha) * num / den)
    else:
        phi = 0.0
    a = math.cos(alpha) * math.cos(beta)
    b = math.sin(phi) * math.sin(beta) + math.cos(phi) * math.sin(alpha) * math.cos(beta)
    sg = math.sin(gamma)
    theta = math.atan((a * b + sg * math.sqrt(a * a - sg * sg + b * b)) / (a * a - sg * sg))
    p = -turn_rate * math.sin(theta)
    q = turn_rate * math.sin(phi) * math.cos(theta)
    r = turn_rate * math.cos(phi) * math.cos(theta)
    return phi, theta, p, q, r


def _state(z, vt, alt, gamma, turn_rate):
    throttle, el, alpha, ail, rdr, beta = z
    phi, theta, p, q, r = _attitude(vt, alpha, beta, gamma, turn_rate)
    x = np.array([vt, alpha, beta, phi, theta, 0.0, p, q, r, 0.0, 0.0, alt, kernels.throttle_gearing(throttle)])
    u = np.array([throttle, el, ail, rdr])
    return x, u


_RESIDUAL_INDEX = np.array([0, 1, 2, 6, 7, 8])


def _alpha_guess(vt, alt, load_factor, T):
    alpha = alpha_for_weight(vt, alt, load_factor, T)
    return None if math.isnan(alpha) else float(alpha)


def _solve(vt, alt, gamma, turn_rate, xcg, T):
    xd = np.empty(kernels.N_STATES)

    def residual(z):
        x, u = _state(z, vt, alt, gamma, turn_rate)
        kernels.xdot(x, u, xcg, T, xd)
        return xd[_RESIDUAL_INDEX] * np.array([1.0, 100.0, 100.0, 100.0, 100.0, 100.0])

    load = math.sqrt(1.0 + (turn_rate * vt / kernels.G_FTPS2) ** 2)
    alpha0 = _alpha_guess(vt, alt, load, T)
    if alpha0 is None:
        raise ValueError(
            f"no trim: the lift at {units.ft_to_m(vt):.1f} m/s and {units.ft_to_m(alt):.0f} m cannot carry "
            f"{load:.2f} g below the tables' 45 deg angle of attack (too slow or too high)"
        )
    if turn_rate == 0.0:
        z = np.empty(3)
        if trim_level_newton(vt, alt, gamma, xcg, T, alpha0, z):
            zz = np.array([z[0], z[1], z[2], 0.0, 0.0, 0.0])
            x, u = _state(zz, vt, alt, gamma, turn_rate)
            kernels.xdot(x, u, xcg, T, xd)
            res = xd[_RESIDUAL_INDEX].copy()
            if float(np.max(np.abs(res))) < RESIDUAL_TOL:
                return zz, x, u, res
    from scipy.optimize import root  # only turns and the rare level trim Newton misses need it (0.3 s to import)

    best = None
    for throttle0 in (0.3, 0.7, 0.1, 0.95):
        for el0 in (-2.0, -8.0, 3.0):
            z0 = np.array([throttle0, el0, alpha0, 0.0, 0.0, 0.0])
            with np.errstate(all="ignore"):
                sol = root(residual, z0, method="hybr", options={"xtol": 1e-14, "maxfev": 4000})
            if not np.all(np.isfinite(sol.x)):
                continue
            x, u = _state(sol.x, vt, alt, gamma, turn_rate)
            kernels.xdot(x, u, xcg, T, xd)
            res = xd[_RESIDUAL_INDEX].copy()
            norm = float(np.max(np.abs(res)))
            if best is None or norm < best[0]:
                best = (norm, sol.x.copy(), x, u, res)
            if norm < RESIDUAL_TOL and abs(sol.x[2]) < 0.8:
                return best[1:]
    norm = best[0] if best else float("nan")
    raise ValueError(
        f"no trim: the six force and moment equations could not be solved (best residual {norm:.3g}); "
        "the flight condition is likely outside the aircraft's envelope"
    )


def _validate(speed_mps, altitude_m, gamma_deg, turn_rate_dps):
    for name, value in (
        ("speed_mps", speed_mps),
        ("altitude_m", altitude_m),
        ("gamma_deg", gamma_deg),
        ("turn_rate_dps", turn_rate_dps),
    ):
        if not isinstance(value, (int, float, np.floating, np.integer)) or not math.isfinite(value):
            raise ValueError(f"{name} must be a finite number, got {value!r}")
    if speed_mps <= 0.0:
        raise ValueError(f"speed_mps must be > 0, got {speed_mps}")
    if altitude_m < 0.0:
        raise ValueError(f"altitude_m must be >= 0 (above the ground), got {altitude_m}")
    if altitude_m > 15240.0:
        raise ValueError(f"altitude_m {altitude_m} is above the thrust tables' 50,000 ft (15,240 m)")
    if abs(gamma_deg) >= 60.0:
        raise ValueError(f"gamma_deg must be within +-60 deg for a steady trim, got {gamma_deg}")


def trim(
    speed_mps: float,
    altitude_m: float,
    *,
    gamma_deg: float = 0.0,
    turn_rate_dps: float = 0.0,
    xcg: float = 0.35,
    tables: str = "textbook",
) -> TrimResult:
    """Trim for steady flight at a speed, altitude, flight-path angle and turn rate.

    Parameters
    ----------
    speed_mps, altitude_m
        True airspeed (m/s) and altitude (m).
    gamma_deg
        Flight-path angle, deg, positive climbing.
    turn_rate_dps
        Heading rate, deg/s, positive to the right; 0 for wings-level flight.
    xcg
        Centre of gravity, fraction of the mean chord.
    tables
        Table set, ``"textbook"``, ``"aerobench"`` or ``"nasa-s119"``.

    Raises
    ------
    ValueError
        If no trim exists: too slow, beyond the tables, or a control outside its range.
    """
    _validate(speed_mps, altitude_m, gamma_deg, turn_rate_dps)
    xcg = check_xcg(xcg)
    T = packed_tables(tables)
    vt = units.m_to_ft(float(speed_mps))
    alt = units.m_to_ft(float(altitude_m))
    gamma = units.deg_to_rad(float(gamma_deg))
    turn_rate = units.deg_to_rad(float(turn_rate_dps))
    mach, _ = kernels.air_data(vt, alt)
    if mach > MACH_TABLE_MAX:
        raise ValueError(
            f"no trim: Mach {mach:.3f} at {speed_mps} m/s and {altitude_m} m is beyond the thrust tables' Mach 1.0"
        )
    z, x, u, res = _solve(vt, alt, gamma, turn_rate, xcg, T)
    throttle, el, alpha, ail, rdr, beta = (float(v) for v in z)
    alpha_deg, beta_deg = units.rad_to_deg(alpha), units.rad_to_deg(beta)
    if not ALPHA_TABLE_DEG[0] <= alpha_deg <= ALPHA_TABLE_DEG[1]:
        raise ValueError(f"no trim: it needs alpha {alpha_deg:.2f} deg, outside the tables' -10..45 deg")
    if abs(beta_deg) > BETA_TABLE_DEG:
        raise ValueError(f"no trim: it needs beta {beta_deg:.2f} deg, outside the tables' +-30 deg")
    values = {"throttle": throttle, "elevator_deg": el, "aileron_deg": ail, "rudder_deg": rdr}
    for name, value in values.items():
        lo, hi = LIMITS[name]
        if not lo <= value <= hi:
            raise ValueError(f"no trim: it needs {name} = {value:.4g}, outside its range [{lo}, {hi}]")
    return TrimResult(
        speed_mps=float(speed_mps),
        altitude_m=float(altitude_m),
        gamma_deg=float(gamma_deg),
        turn_rate_dps=float(turn_rate_dps),
        xcg=xcg,
        throttle=throttle,
        elevator_deg=el,
        aileron_deg=ail,
        rudder_deg=rdr,
        alpha_deg=alpha_deg,
        beta_deg=beta_deg,
        roll_deg=units.rad_to_deg(float(x[3])),
        pitch_deg=units.rad_to_deg(float(x[4])),
        power_pct=float(x[12]),
        state=tuple(float(v) for v in x),
        control=tuple(float(v) for v in u),
        residual=tuple(float(v) for v in res),
        tables=tables,
    )


def trim_level(
    speed_mps: float, altitude_m: float, *, gamma_deg: float = 0.0, xcg: float = 0.35, tables: str = "textbook"
) -> TrimResult:
    """Trim for wings-level steady flight (climbing if ``gamma_deg`` > 0). See :func:`trim`."""
    return trim(speed_mps, altitude_m, gamma_deg=gamma_deg, turn_rate_dps=0.0, xcg=xcg, tables=tables)


def trim_turn(
    speed_mps: float,
    altitude_m: float,
    turn_rate_dps: float,
    *,
    gamma_deg: float = 0.0,
    xcg: float = 0.35,
    tables: str = "textbook",
) -> TrimResult:
    """Trim for a steady coordinated turn, ``turn_rate_dps`` positive right. See :func:`trim`."""
    return trim(speed_mps, altitude_m, gamma_deg=gamma_deg, turn_rate_dps=turn_rate_dps, xcg=xcg, tables=tables)
