"""Open-loop replay of recorded engagements through an independent integrator.

The compiled loop flies an engagement closed loop (:func:`smigc.simulate`). Here every
history row k is taken as an initial condition: the chaser's 13 model states rebuilt from
the SI channels, the three surface positions, the target's position and heading, and the
commands recorded at that row (surfaces and throttle). From it this file advances ONE step
with its own fixed-step RK4 at the scenario's step, through

* the independent pure-Python F-16 of ``reference_f16.py`` (the engine's power lag is the
  13th state of that model), perturbed here by the scenario's ``[model]`` scales,
* a first-order actuator written from the data README section 8 (20.2 rad/s, rate limits
  60/80/120 deg/s, position limits 25/21.5/30 deg for elevator/aileron/rudder), with the
  surface positions held inside their limits after the step,
* the target's point-mass kinematics (targets.py docstring: constant speed and flight-path
  angle, a heading rate that starts when the step's midpoint reaches ``start_s``),

with the commands held (zero-order hold) over the step, and compares the result with row
k + 1. With ``simulation.actuators = false`` the surfaces equal the commands.

Nothing of the engine is reused: none of its constants, kernels or integrator, only the public
``simulate`` and the recorded channels. The engine compares itself with itself everywhere
else (the batch kernel *is* ``simulate``), so this is the test that notices a wrong actuator
bandwidth, swapped rate limits, a stale first RK4 stage or a wrong RK4 weight.

Tolerances: one step of the engine and of this replay start from the same numbers, so they
differ only by rounding (the engine's kernels use fast-math) and by the ~1e-16 relative
round trip of the SI channels; after one step that is below 1e-12 of each state's size.
The tolerances below are 1e-9 of a per-state scale, far above rounding and far below the
smallest effect of the mutations listed above (the smallest, a first stage that reuses the
previous step's power-lag derivative, moves the power by ~1e-5 % in a step).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import reference_f16 as ref
import smigc
from smigc.scenario import scenario_from_dict

FT = 0.3048  # m per ft (data README section 10)
D2R = math.pi / 180.0

# Data README section 8, elevator, aileron, rudder; deliberately not read from smigc.
BANDWIDTH_RPS = 20.2
RATE_LIMIT_DPS = (60.0, 80.0, 120.0)
POSITION_LIMIT_DEG = (25.0, 21.5, 30.0)

STATE_CHANNELS = (
    ("speed_mps", 1.0 / FT),
    ("alpha_deg", D2R),
    ("beta_deg", D2R),
    ("roll_deg", D2R),
    ("pitch_deg", D2R),
    ("yaw_deg", D2R),
    ("p_dps", D2R),
    ("q_dps", D2R),
    ("r_dps", D2R),
    ("north_m", 1.0 / FT),
    ("east_m", 1.0 / FT),
    ("altitude_m", 1.0 / FT),
    ("power_pct", 1.0),
)
SURFACES = ("elevator_deg", "aileron_deg", "rudder_deg")
COMMANDS = ("elevator_cmd_deg", "aileron_cmd_deg", "rudder_cmd_deg")
TARGET_CHANNELS = (
    ("target_north_m", 1.0 / FT),
    ("target_east_m", 1.0 / FT),
    ("target_altitude_m", 1.0 / FT),
    ("target_heading_deg", D2R),
)
# Absolute size of one unit of error per state (model units): speeds ft/s, angles rad,
# rates rad/s, positions ft, power %; surfaces deg; target ft and rad.
STATE_SCALE = np.array([1000.0, 1.0, 1.0, 10.0, 1.0, 10.0, 1.0, 1.0, 1.0, 1e4, 1e4, 1e4, 100.0])
SURFACE_SCALE = np.array([30.0, 30.0, 30.0])
TARGET_SCALE = np.array([1e4, 1e4, 1e4, 10.0])
RTOL = 1e-9


# --- the one internal entry point; repoint here when the engine is rewritten -----------------
def engine_surfaces_after_one_step(scenario, law, surfaces_deg, commands_deg):
    """Internal: the engine's own RK4 step from the trimmed start with the surfaces moved to
    ``surfaces_deg``; returns the surface positions after it (elevator, aileron, rudder, deg).

    Only for the post-step position clip, which no trimmed start can reach (see
    :func:`test_a_surface_outside_its_limits_is_held_inside`).
    """
    from smigc import engine as E
    from smigc.f16.tables import packed_tables
    from smigc.sim import pack

    p = pack(scenario, law)
    S = p.state.copy()
    S[E.ST.surfaces : E.ST.surfaces + 3] = surfaces_deg
    work = np.empty((5, S.shape[0]))
    T = packed_tables(scenario.simulation.tables)
    E.rk4_step(
        S,
        np.array(commands_deg, dtype=float),
        p.trim_throttle,
        p.params,
        T,
        0.0,
        scenario.simulation.step_s,
        work,
        np.empty(0),
        np.zeros(12),  # still air
    )
    return S[E.ST.surfaces : E.ST.surfaces + 3].copy()


# --- the independent plant: reference F-16 flown with the scenario's model error ---------------
def flown_xdot(x, throttle, surfaces, xcg, scales):
    """13-state derivative of the aircraft actually flown (reference model, README 6-7).

    ``scales`` = (aero, control, mass, inertia) of ``[model]``: aero multiplies the six total
    coefficients, control the moment control derivatives (aileron/rudder terms of Cl and Cn,
    elevator part CM(alpha, de) - CM(alpha, 0) of Cm), mass the mass, inertia all inertias
    (so the terms divided by an inertia scale as 1/inertia; the engine's angular momentum
    is fixed). Kinematics and the power lag do not depend on them.
    """
    de, da, dr = surfaces
    u = (throttle, de, da, dr)
    aero, control, mass, inertia = scales
    if scales == (1.0, 1.0, 1.0, 1.0):
        return ref.xdot(x, u, xcg=xcg)
    tb = ref.tables("textbook")
    vt, alpha, beta, phi, theta, _psi, p, q, r, _n, _e, h, pa = x
    cx, cy, cz, cl, cm, cn = ref.coefficients(tb, vt, alpha, beta, p, q, r, de, da, dr, xcg)
    ad, bd = ref.RTOD * alpha, ref.RTOD * beta  # the model's own deg per rad
    roll_ctl = ref.tab(tb, "DLDA", ad, bd) * da / 20.0 + ref.tab(tb, "DLDR", ad, bd) * dr / 30.0
    yaw_ctl = ref.tab(tb, "DNDA", ad, bd) * da / 20.0 + ref.tab(tb, "DNDR", ad, bd) * dr / 30.0
    pitch_ctl = ref.tab(tb, "CM", ad, de) - ref.tab(tb, "CM", ad, 0.0)
    cl += (control - 1.0) * roll_ctl
    cm += (control - 1.0) * pitch_ctl
    cn += (control - 1.0) * yaw_ctl
    cx, cy, cz, cl, cm, cn = (aero * c for c in (cx, cy, cz, cl, cm, cn))
    mach, qbar = ref.atmosphere(vt, h)
    thrust = ref.thrust(tb, pa, h, mach)
    rm = tb.rm / mass
    c1, c2, c3, c4, c5, c6, c7, c8, c9 = tb.c
    c3, c4, c7, c9 = c3 / inertia, c4 / inertia, c7 / inertia, c9 / inertia
    g = tb.g
    uu = vt * math.cos(alpha) * math.cos(beta)
    vv = vt * math.sin(beta)
    ww = vt * math.sin(alpha) * math.cos(beta)
    qs = qbar * tb.S
    ud = r * vv - q * ww - g * math.sin(theta) + rm * (qs * cx + thrust)
    vd = p * ww - r * uu + g * math.cos(theta) * math.sin(phi) + rm * qs * cy
    wd = q * uu - p * vv + g * math.cos(theta) * math.cos(phi) + rm * qs * cz
    vtd = (uu * ud + vv * vd + ww * wd) / vt
    alpha_d = (uu * wd - ww * ud) / (uu * uu + ww * ww)
    beta_d = (vt * vd - vv * vtd) * math.cos(beta) / (uu * uu + ww * ww)
    L, M, N = qs * tb.b * cl, qs * tb.cbar * cm, qs * tb.b * cn
    pd = (c2 * p + c1 * r + c4 * tb.he) * q + c3 * L + c4 * N
    qd = (c5 * p - c7 * tb.he) * r + c6 * (r * r - p * p) + c7 * M
    rd = (c8 * p - c2 * r + c9 * tb.he) * q + c4 * L + c9 * N
    nominal = ref.xdot(x, u, xcg=xcg)  # kinematics (Euler angles, position) and power lag
    return [vtd, alpha_d, beta_d, *nominal[3:6], pd, qd, rd, *nominal[9:13]]


def surface_rate(delta, cmd, i):
    """First-order lag toward the command, rate-limited (README 8), deg/s."""
    rate = BANDWIDTH_RPS * (cmd - delta)
    return min(max(rate, -RATE_LIMIT_DPS[i]), RATE_LIMIT_DPS[i])


def target_rate(tgt, t, active, sc):
    """(north, east, altitude, heading) rates of the point-mass target, ft/s and rad/s."""
    tg = sc.target
    v = tg.speed_mps / FT
    gam = tg.flight_path_deg * D2R
    m = tg.maneuver
    if not active or m.kind == "straight":
        turn = 0.0
    elif m.kind == "turn":
        turn = m.turn_rate_dps * D2R
    else:
        turn = m.turn_rate_dps * D2R * math.sin(2.0 * math.pi * (t - m.start_s) / m.period_s)
    return [v * math.cos(gam) * math.cos(tgt[3]), v * math.cos(gam) * math.sin(tgt[3]), v * math.sin(gam), turn]


def replay_step(x, surf, tgt, cmd, throttle, t, dt, sc):
    """One RK4 step of (chaser 13 states, surfaces, target) under held commands."""
    actuators = sc.simulation.actuators
    xcg = sc.simulation.xcg
    m = sc.model
    scales = (m.aero_scale, m.control_scale, m.mass_scale, m.inertia_scale)
    active = t + 0.5 * dt >= sc.target.maneuver.start_s
    y0 = np.concatenate([x, surf if actuators else cmd, tgt])

    def f(y, tau):
        xs, ds, ts = y[:13], y[13:16], y[16:]
        dx = flown_xdot(list(xs), throttle, tuple(ds), xcg, scales)
        dd = [surface_rate(ds[i], cmd[i], i) for i in range(3)] if actuators else [0.0, 0.0, 0.0]
        return np.array([*dx, *dd, *target_rate(ts, tau, active, sc)])

    k1 = f(y0, t)
    k2 = f(y0 + 0.5 * dt * k1, t + 0.5 * dt)
    k3 = f(y0 + 0.5 * dt * k2, t + 0.5 * dt)
    k4 = f(y0 + dt * k3, t + dt)
    y = y0 + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    for i in range(3):
        y[13 + i] = min(max(y[13 + i], -POSITION_LIMIT_DEG[i]), POSITION_LIMIT_DEG[i])
    return y[:13], y[13:16], y[16:]


def recorded(res):
    """(states, surfaces, target, commands, throttle) per row, in model units."""
    x = np.column_stack([res[name] * s for name, s in STATE_CHANNELS])
    surf = np.column_stack([res[name] for name in SURFACES])
    tgt = np.column_stack([res[name] * s for name, s in TARGET_CHANNELS])
    cmd = np.column_stack([res[name] for name in COMMANDS])
    return x, surf, tgt, cmd, res["throttle"]


# --- the cases -------------------------------------------------------------------------------
MODEL_ERROR = {"aero_scale": 1.06, "control_scale": 0.85, "mass_scale": 1.12, "inertia_scale": 0.9}
WEAVE = {"maneuver": {"kind": "weave", "turn_rate_dps": 6.0, "start_s": 2.004, "period_s": 4.0}}
TURN = {"maneuver": {"kind": "turn", "turn_rate_dps": -4.0, "start_s": 1.5}}

CASES = {
    "smigc": ("smigc", {}),
    "ppg-di": ("ppg-di", {}),
    "smigc-no-actuators": ("smigc", {"simulation": {"actuators": False}}),
    "ppg-di-no-actuators": ("ppg-di", {"simulation": {"actuators": False}}),
    "smigc-model-error-weave": ("smigc", {"model": MODEL_ERROR, "target": WEAVE}),
    "ppg-di-model-error-turn": ("ppg-di", {"model": MODEL_ERROR, "target": TURN}),
    "smigc-model-error-no-actuators-turn": (
        "smigc",
        {"model": MODEL_ERROR, "target": TURN, "simulation": {"actuators": False}},
    ),
    "ppg-di-step-0.02-weave": ("ppg-di", {"target": WEAVE, "simulation": {"step_s": 0.02}}),
}
DURATION_S = 8.0


def _scenario(updates):
    sim = {"duration_s": DURATION_S, **updates.get("simulation", {})}
    return scenario_from_dict({**updates, "simulation": sim})


@pytest.fixture(scope="module", params=list(CASES))
def replay(request):
    """A flown case and its one-step replays: (name, scenario, result, worst errors, stats)."""
    law, updates = CASES[request.param]
    sc = _scenario(updates)
    res = smigc.simulate(sc, law)
    x, surf, tgt, cmd, thr = recorded(res)
    dt = sc.simulation.step_s
    t = res.time_s
    n = len(t)
    err_x = np.zeros((n - 1, 13))
    err_s = np.zeros((n - 1, 3))
    err_t = np.zeros((n - 1, 4))
    for k in range(n - 1):
        xn, sn, tn = replay_step(x[k], surf[k], tgt[k], cmd[k], thr[k], t[k], dt, sc)
        err_x[k] = np.abs(xn - x[k + 1]) / STATE_SCALE
        err_s[k] = np.abs(sn - (surf[k + 1] if sc.simulation.actuators else cmd[k])) / SURFACE_SCALE
        err_t[k] = np.abs(tn - tgt[k + 1]) / TARGET_SCALE
    rate = BANDWIDTH_RPS * np.abs(cmd - surf)
    stats = {
        "throttle_moves": int((np.abs(np.diff(thr)) > 1e-6).sum()),
        "ail_rud_rate_limited": int(((rate[:, 1] > RATE_LIMIT_DPS[1]) | (rate[:, 2] > RATE_LIMIT_DPS[1])).sum()),
        "at_position_limit": int((np.abs(cmd) >= np.array(POSITION_LIMIT_DEG) - 1e-9).any(axis=1).sum()),
    }
    return request.param, sc, res, (err_x, err_s, err_t), stats


def test_the_case_flew(replay):
    """Every case completes its 8 s, so every row but the last has a successor to replay."""
    name, sc, res, _, _ = replay
    assert res.completed, (name, res.message)
    assert len(res.time_s) == sc.simulation.n_steps + 1


def test_one_step_replay_matches_the_states(replay):
    """The 13 chaser states of row k+1 equal one independent RK4 step from row k (1e-9 of scale)."""
    name, _, _, (err_x, _, _), _ = replay
    worst = err_x.max(axis=0)
    bad = [(i, float(worst[i]), int(err_x[:, i].argmax())) for i in range(13) if worst[i] > RTOL]
    assert not bad, f"{name}: (state, error/scale, row) {bad}"


def test_one_step_replay_matches_the_surfaces(replay):
    """The surface positions of row k+1 follow the README's rate- and position-limited lag."""
    name, sc, res, (_, err_s, _), _ = replay
    assert err_s.max() <= RTOL, (name, err_s.max(axis=0), err_s.argmax(axis=0))
    if not sc.simulation.actuators:  # actuators off: the surfaces are the commands
        for s, c in zip(SURFACES, COMMANDS, strict=True):
            np.testing.assert_array_equal(res[s], res[c])


def test_one_step_replay_matches_the_target(replay):
    """The target's position and heading follow its scheduled turn rate (1e-9 of scale)."""
    name, _, _, (_, _, err_t), _ = replay
    assert err_t.max() <= RTOL, (name, err_t.max(axis=0), err_t.argmax(axis=0))


def test_the_replay_exercises_what_it_checks(replay):
    """Each case reaches the behaviour its replay must be able to tell apart: with actuators,
    the throttle moves between steps (a stale power-lag derivative in RK4's first stage shows
    only then); SMIGC's roll-and-pull also demands aileron or rudder rates beyond 80 deg/s
    (where swapped aileron/rudder rate limits differ) and commands at the position limits."""
    name, sc, _, _, stats = replay
    if sc.simulation.actuators:
        assert stats["throttle_moves"] >= 20, (name, stats)
        if CASES[name][0] == "smigc":
            assert stats["ail_rud_rate_limited"] >= 10, (name, stats)
            assert stats["at_position_limit"] >= 10, (name, stats)


def test_a_surface_outside_its_limits_is_held_inside():
    """README 8: the surface is "held inside its position limits" after every step.

    From any start inside the limits the lag cannot leave them (the command is clipped, and
    one RK4 step of a rate-limited lag with dt * 20.2 <= 1.01 covers at most 0.84 of the gap),
    so the engine's post-step clip is unreachable in a flown engagement and the replay above
    cannot see it. This white-box step starts the surfaces 2-3 deg beyond their limits with
    commands at the limits: the unclipped lag would stay outside (about 0.2 of the gap closes
    in a step); held inside, each surface sits exactly on its limit.
    """
    sc = _scenario({})
    start = (27.0, -24.0, 33.0)
    cmd = (POSITION_LIMIT_DEG[0], -POSITION_LIMIT_DEG[1], POSITION_LIMIT_DEG[2])
    got = engine_surfaces_after_one_step(sc, "smigc", start, cmd)
    # one Euler step of the lag (it moves further than RK4 would) without the hold: still outside
    free = [start[i] + sc.simulation.step_s * surface_rate(start[i], cmd[i], i) for i in range(3)]
    assert all(abs(free[i]) > POSITION_LIMIT_DEG[i] + 0.5 for i in range(3)), free
    np.testing.assert_array_equal(got, cmd)
