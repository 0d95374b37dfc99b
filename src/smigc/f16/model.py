"""Python front of the Stevens & Lewis 13-state model, in the textbook's units."""

from __future__ import annotations

import numpy as np

from smigc.f16 import kernels
from smigc.f16.tables import packed_tables
from smigc.layouts import Layout, Slot

STATE_NAMES = ("VT", "alpha", "beta", "phi", "theta", "psi", "p", "q", "r", "north", "east", "altitude", "power")
STATE_UNITS = ("ft/s", "rad", "rad", "rad", "rad", "rad", "rad/s", "rad/s", "rad/s", "ft", "ft", "ft", "%")
STATE = Layout(
    "ChaserState",
    (
        Slot("speed_fps", "ft/s", "true airspeed VT"),
        Slot("alpha_rad", "rad", "angle of attack"),
        Slot("beta_rad", "rad", "sideslip"),
        Slot("roll_rad", "rad", "Euler roll phi"),
        Slot("pitch_rad", "rad", "Euler pitch theta"),
        Slot("yaw_rad", "rad", "Euler yaw psi"),
        Slot("p_rps", "rad/s", "body roll rate"),
        Slot("q_rps", "rad/s", "body pitch rate"),
        Slot("r_rps", "rad/s", "body yaw rate"),
        Slot("north_ft", "ft", "position, north"),
        Slot("east_ft", "ft", "position, east"),
        Slot("altitude_ft", "ft", "altitude"),
        Slot("power_pct", "%", "engine power"),
    ),
    "the Stevens & Lewis 13-state model's state (:data:`STATE_NAMES`, :data:`STATE_UNITS`)",
)
CONTROL_NAMES = ("throttle", "elevator", "aileron", "rudder")
CONTROL_UNITS = ("-", "deg", "deg", "deg")


_INPUT_ERRORS = {
    1: "x contains NaN or inf",
    2: "u contains NaN or inf",
    3: "x: airspeed VT (entry 0) must be > 0 ft/s",
    4: "x: pitch angle theta (entry 4) at +-90 deg, where the Euler kinematics are singular",
}


def _as_batch(value, width: int, name: str) -> tuple[np.ndarray, bool]:
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be numeric, shape ({width},) or (N, {width}): {exc}") from None
    if arr.ndim == 1 and arr.shape[0] == width:
        return arr.reshape(1, width), True
    if arr.ndim == 2 and arr.shape[1] == width:
        return arr, False
    raise ValueError(f"{name} must have shape ({width},) or (N, {width}), got {arr.shape}")


def check_xcg(xcg: float) -> float:
    """Validate a c.g. position (fraction of the mean chord)."""
    try:
        xcg = float(xcg)
    except (TypeError, ValueError):
        raise ValueError(f"xcg must be a number (fraction of the mean chord), got {xcg!r}") from None
    if not np.isfinite(xcg) or not 0.0 <= xcg <= 1.0:
        raise ValueError(f"xcg must be a fraction of the mean chord in [0, 1], got {xcg}")
    return xcg


def stevens_lewis_xdot(x, u, *, xcg: float = 0.35, tables: str = "textbook") -> np.ndarray:
    """State derivative of the Stevens & Lewis F-16 (data README sections 3-7).

    Parameters
    ----------
    x
        State, shape (13,) or (N, 13), in the textbook's units and order: VT ft/s,
        alpha, beta, phi, theta, psi rad, p, q, r rad/s, north, east, altitude ft,
        engine power %.
    u
        Control, shape (4,) or (N, 4): throttle 0..1, elevator, aileron, rudder deg.
        With a batch ``x``, ``u`` may be a single (4,) control applied to every row.
    xcg
        Centre of gravity as a fraction of the mean chord (0.35 reference).
    tables
        ``"textbook"``, ``"aerobench"`` or ``"nasa-s119"`` table set (:func:`smigc.f16.tables.packed_tables`).

    Returns
    -------
    numpy.ndarray
        dx/dt, (13,) for a single state or (N, 13) for a batch, each entry in its
        state's units per second.
    """
    T = packed_tables(tables)
    xcg = check_xcg(xcg)
    X, single_x = _as_batch(x, kernels.N_STATES, "x")
    U, single_u = _as_batch(u, kernels.N_CONTROLS, "u")
    if single_u and not single_x:
        U = np.broadcast_to(U, (X.shape[0], kernels.N_CONTROLS))
    elif single_x and not single_u:
        raise ValueError(f"x is a single state but u has {U.shape[0]} rows")
    elif U.shape[0] != X.shape[0]:
        raise ValueError(f"x has {X.shape[0]} rows but u has {U.shape[0]}")
    X = np.ascontiguousarray(X)
    U = np.ascontiguousarray(U)
    code, row = kernels.check_inputs(X, U)
    if code:
        where = "" if single_x else f" (row {row})"
        raise ValueError(_INPUT_ERRORS[code] + where)
    out = np.empty_like(X)
    if X.shape[0] == 1:
        kernels.xdot(X[0], U[0], xcg, T, out[0])
    else:
        kernels.xdot_batch(X, U, xcg, T, out)
    return out[0] if single_x else out
