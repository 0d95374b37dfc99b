"""Python front of the engagement simulator: scenario -> compiled loop -> Result.

:func:`pack` is the SI -> model-unit boundary for a whole engagement: it trims the chaser,
and fills the engine's state, loop-state and parameter vectors and the law's own
parameter and state vectors. :func:`simulate` runs the compiled loop (:mod:`smigc.engine`,
the same compiled function a batch member runs) in calls of :data:`STEPS_PER_CALL` steps, so
that Ctrl-C stops a long run and a progress bar can follow it, and unpacks history and
metrics into a :class:`~smigc.result.Result`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from smigc import __version__, units
from smigc import engine as E
from smigc import status as st
from smigc.engine import accumulate, sensors, targets
from smigc.engine.compile import ensure_compiled
from smigc.engine.metrics import airframe_warnings, metrics_from_accumulators
from smigc.engine.targets import MANEUVER_KINDS
from smigc.f16.tables import packed_tables
from smigc.f16.trim import trim_level
from smigc.laws.interface import Law, LawError
from smigc.laws.smigc import MIN_COS_LOS
from smigc.result import CHANNEL_UNITS, Result, Status, channels_from_history, status_from_code
from smigc.scenario import Scenario, load_scenario

LATE_WINDOW_START_S = 20.0
"""Start of the window in which chatter and the residual LOS error are judged, s."""

STOP_LIMITS = {
    "alpha_max_deg": 45.0,
    "alpha_min_deg": -45.0,
    "beta_max_deg": 30.0,
    "min_speed_mps": 60.0,
    "collision_range_m": 1.0,
    "smigc_max_los_error_deg": math.degrees(math.acos(MIN_COS_LOS)),
}
"""Stop conditions: alpha beyond +-45 deg (the tables end at -10 and 45; the lower stop is
wider because the law's negative-g answer to a target below dips to about -20 deg on the
extrapolated tables, method.md), |beta| beyond the tables' 30 deg, too slow, range ~0, and,
for SMIGC, a target abeam or behind."""

REVERSAL_DEADBAND_DPS = 0.5
"""A command reversal counts only between command moves faster than this, deg/s."""

STEPS_PER_CALL = 25_000
"""Steps of one compiled call of a single run (:func:`simulate`): between two calls Python
raises a pending Ctrl-C, so a run of any length stops within one call's time (measured: 0.1 s
in still air, 0.3 s for von Kármán turbulence at the finest spacing, updated every step). A
call costs 0.4-0.7 ms more than its steps (numba resolving the law's and the air block's
addresses; measured on a loaded host), under 1 % of 25,000 steps; the paper run (13,001 steps)
is one call. :func:`call_steps` rounds it down to a whole number of
``update_every_steps``: a call must begin at a step where the disturbance block runs, because
each call starts with the disturbance zero."""


@dataclass(frozen=True)
class Packed:
    """One engagement as the engine's arrays (model units) and the law that flies it."""

    state: np.ndarray
    controller_state: np.ndarray
    params: np.ndarray
    controller: Law
    law_params: np.ndarray
    law_state: np.ndarray
    trim_throttle: float
    air_params: np.ndarray
    air_state: np.ndarray


def _scenario(scenario: Scenario | str) -> Scenario:
    if isinstance(scenario, Scenario):
        return scenario
    if isinstance(scenario, str) or hasattr(scenario, "__fspath__"):
        return load_scenario(scenario)
    raise ValueError(f"expected a Scenario, a preset name or a TOML path, got {scenario!r}")


def pack(scenario: Scenario, controller=None) -> Packed:
    """Trim the chaser and pack the engagement into the engine's arrays.

    ``controller`` is ``None`` (the scenario's law) or anything :meth:`Scenario.law` takes.
    Raises ``ValueError`` when the chaser cannot be trimmed at its initial condition or
    the law cannot be had.
    """
    law = scenario.law(controller)
    clash = sorted(set(type(law).diagnostics) & set(CHANNEL_UNITS))
    if clash:
        raise LawError(
            f"law '{law.name}': its diagnostics {clash} would overwrite the run's own channels of that name; "
            "rename them"
        )
    ch, tg, sim = scenario.chaser, scenario.target, scenario.simulation
    try:
        tr = trim_level(ch.speed_mps, ch.altitude_m, xcg=sim.xcg, tables=sim.tables)
    except ValueError as exc:
        raise ValueError(f"chaser: cannot be trimmed at {ch.speed_mps} m/s, {ch.altitude_m} m: {exc}") from None
    tgt_north_m, tgt_east_m, tgt_alt_m = scenario.target_position_m()
    S = E.STATE.pack(
        {
            "chaser": tr.state,
            "surfaces": (tr.elevator_deg, tr.aileron_deg, tr.rudder_deg),
            "target": targets.STATE.pack(
                {
                    "north_ft": units.m_to_ft(tgt_north_m),
                    "east_ft": units.m_to_ft(tgt_east_m),
                    "altitude_ft": units.m_to_ft(tgt_alt_m),
                    "heading_rad": math.radians(tg.heading_deg),
                }
            ),
        }
    )
    S[E.ST.chaser_yaw_rad] = math.radians(ch.heading_deg)
    S[E.ST.chaser_north_ft] = units.m_to_ft(ch.north_m)
    S[E.ST.chaser_east_ft] = units.m_to_ft(ch.east_m)
    err, sens = scenario.model, scenario.sensors
    P = E.PARAMS.pack(
        {
            "dt_s": sim.step_s,
            "xcg": sim.xcg,
            "actuators": 1.0 if sim.actuators else 0.0,
            "target": targets.PARAMS.pack(
                {
                    "speed_fps": units.m_to_ft(tg.speed_mps),
                    "flight_path_rad": math.radians(tg.flight_path_deg),
                    "kind": MANEUVER_KINDS.index(tg.maneuver.kind),
                    "turn_rate_rps": math.radians(tg.maneuver.turn_rate_dps),
                    "start_s": tg.maneuver.start_s,
                    "period_s": tg.maneuver.period_s,
                }
            ),
            "range_keeper": scenario.range_keeper_params().pack(),
            "alpha_max_rad": math.radians(STOP_LIMITS["alpha_max_deg"]),
            "alpha_min_rad": math.radians(STOP_LIMITS["alpha_min_deg"]),
            "beta_max_rad": math.radians(STOP_LIMITS["beta_max_deg"]),
            "min_speed_fps": units.m_to_ft(STOP_LIMITS["min_speed_mps"]),
            "metrics": accumulate.PARAMS.pack(
                {"late_window_start_s": LATE_WINDOW_START_S, "reversal_deadband_dps": REVERSAL_DEADBAND_DPS}
            ),
            "collision_range_ft": units.m_to_ft(STOP_LIMITS["collision_range_m"]),
            "n_steps": sim.n_steps,
            "aero_scale": err.aero_scale,
            "control_scale": err.control_scale,
            "mass_scale": err.mass_scale,
            "inertia_scale": err.inertia_scale,
            "latency_steps": scenario.latency_steps,
            "sample_steps": scenario.sample_steps,
            "air_steps": air_every_steps(scenario),
            "sensors": sensors.PARAMS.pack(
                {
                    "seed": sens.seed,
                    "speed_fps": units.m_to_ft(sens.speed_mps),
                    "alpha_beta_rad": math.radians(sens.alpha_beta_deg),
                    "attitude_rad": math.radians(sens.attitude_deg),
                    "rates_rps": math.radians(sens.rates_dps),
                    "position_ft": units.m_to_ft(sens.position_m),
                }
            ),
        }
    )

    C = np.zeros(E.loop_state_size(scenario.latency_steps))
    C[E.LOOP.throttle] = tr.throttle
    C[E.LOOP_STATE.span("diag")] = np.nan
    LP = np.ascontiguousarray(law.pack(), dtype=np.float64)
    LS = np.ascontiguousarray(law.initial_state(), dtype=np.float64)
    AP, AS = pack_air(scenario)
    return Packed(S, C, P, law, LP, LS, tr.throttle, AP, AS)


_NO_AIR_PARAMS = np.zeros(1)


def air_every_steps(scenario: Scenario) -> int:
    """Plant steps between two runs of the disturbance block (1 without turbulence)."""
    turb = scenario.turbulence
    return 1 if turb is None or turb.model == "none" else turb.update_every_steps


def pack_air(scenario: Scenario) -> tuple[np.ndarray, np.ndarray]:
    """The disturbance block's parameter and state vectors (a one-float "off" when still air)."""
    from smigc import air

    step_s = scenario.simulation.step_s * air_every_steps(scenario)
    AP = air.pack(scenario.wind, scenario.turbulence, scenario.gust, step_s)
    if AP[air.kernels.AIRP.on] == 0.0:
        return _NO_AIR_PARAMS.copy(), np.zeros(1)
    return AP, air.initial_state(AP)


def step_warnings(law: Law, step_s: float) -> list[str]:
    """Warnings about a law and step that are valid but likely to misbehave."""
    return list(law.warnings(step_s))


def stop_message(status, stop_time_s: float | None, law: Law | None = None, code: int | None = None) -> str:
    """The one-line explanation of a status (a law's own stop codes named by the law)."""
    if code is not None and law is not None and code in type(law).stop_reasons:
        at = f" at t = {stop_time_s:.2f} s" if stop_time_s is not None else ""
        return f"{law.name} stopped: {type(law).stop_reasons[code]}{at}"
    return status.describe(stop_time_s, STOP_LIMITS)


def outcome(packed: Packed, M: np.ndarray, T: np.ndarray) -> tuple[int, str]:
    """A flown engagement's status code and one-line message, from its metrics vector ``M``.

    A law's failure is a stop of its own, ``LAW_ERROR``: its step raised (the message gives the
    exception's first line, from :func:`law_error_detail`), returned an engine code a law may not
    return, or returned a code from ``LAW_CUSTOM`` up that its ``stop_reasons`` do not name.
    """
    law = packed.controller
    code = int(M[E.MET.status])
    stop = None if code == E.STATUS_COMPLETED else float(M[E.MET.stop_time_s])
    if code >= st.LAW_CUSTOM and code not in type(law).stop_reasons:
        detail = f"returned {code}, a code its stop_reasons do not name"
    elif code == E.STATUS_LAW_ERROR:
        detail = law_error_detail(packed, M, T)
    else:
        return code, stop_message(status_from_code(code), stop, law, code)
    return st.LAW_ERROR, f"law '{law.name}' failed at t = {stop:.2f} s: its step {detail}"


def _returnable() -> str:
    names = {st.SINGULAR: "SINGULAR", st.NON_FINITE: "NON_FINITE", st.TARGET_ABEAM: "TARGET_ABEAM"}
    codes = ", ".join(f"{names[c]} ({c})" for c in st.LAW_RETURNABLE)
    return f"a step returns OK (0), {codes} or a code of its own from {st.LAW_CUSTOM} named in stop_reasons"


def law_error_detail(packed: Packed, M: np.ndarray, T: np.ndarray) -> str:
    """What the law's step did at a ``LAW_ERROR`` stop: the code it returned, or the exception it
    raised. The compiled loop keeps only that it raised; the exception's type and first line come
    from flying the engagement once more (the same arrays, so the same flight) with the step's
    exception let out of the loop (``MET.law_raise``)."""
    value = float(M[E.MET.law_code])
    if not math.isnan(value):
        code = int(value)
        what = f"the engine's code for {Status(code).label}" if code in set(Status) else "not a stop code"
        return f"returned {code}, {what} ({_returnable()})"
    from smigc.laws.interface import first_line

    M2 = np.zeros(E.M_SIZE)
    E.init_metrics(M2)
    M2[E.MET.law_raise] = 1.0
    n = int(packed.params[E.PAR.n_steps])
    air_fn = E.air_kernel(packed.air_params.size > 1)
    try:
        E.kernel()(
            type(packed.controller).compiled_step(), air_fn, packed.state.copy(), packed.controller_state.copy(),
            packed.params, T, packed.law_params, packed.law_state.copy(), packed.air_params,
            packed.air_state.copy(), M2, 0, n + 1, np.zeros((0, E.H_SIZE)),
        )  # fmt: skip
    except Exception as exc:  # whatever the law raised
        return f"raised {type(exc).__name__}: {first_line(exc)}"
    return "raised an exception (flown once more, it did not: its step is not deterministic)"


def simulate(
    scenario: Scenario | str, controller=None, *, record_history: bool = True, progress: bool = False
) -> Result:
    """Fly one engagement and return its :class:`~smigc.result.Result`.

    Parameters
    ----------
    scenario
        A validated scenario (:func:`smigc.load_scenario`), or a preset name / TOML path.
    controller
        ``None`` (the scenario's law), a law's name (``"smigc"``, ``"ppg-di"``,
        ``"smigc-sta"``, ``"module:Class"``, ``"path/file.py:Class"``), a :class:`~smigc.laws.Law`
        class or an instance with its parameters.
    record_history
        Keep the per-step channels (metrics are computed either way).
    progress
        Show a progress bar on stderr.

    ``wall_time_s`` counts the flight only, never the compile.
    """
    scenario = _scenario(scenario)
    packed = pack(scenario, controller)
    law = packed.controller
    warnings = step_warnings(law, scenario.simulation.step_s)
    ensure_compiled(law)
    run = E.kernel()
    step_fn = type(law).compiled_step()
    air_fn = E.air_kernel(packed.air_params.size > 1)
    T = packed_tables(scenario.simulation.tables)
    n = scenario.simulation.n_steps
    S = packed.state.copy()
    C = packed.controller_state.copy()
    LS = packed.law_state.copy()
    AS = packed.air_state.copy()
    M = np.zeros(E.M_SIZE)
    E.init_metrics(M)
    hist = np.zeros((n + 1 if record_history else 0, E.H_SIZE))
    chunk = call_steps(n, air_every_steps(scenario), progress)
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=scenario.simulation.duration_s, unit="sim-s", desc=law.name, leave=False)
    start = time.perf_counter()
    k = 0
    code = E.STATUS_RUNNING
    while code == E.STATUS_RUNNING and k <= n:
        k1 = min(k + chunk, n + 1)
        code = int(
            run(step_fn, air_fn, S, C, packed.params, T, packed.law_params, LS, packed.air_params, AS, M, k, k1, hist)
        )
        if bar is not None:
            bar.update(min(k1, n) * scenario.simulation.step_s - bar.n)
        k = k1
    wall = time.perf_counter() - start
    if bar is not None:
        bar.close()
    return make_result(scenario, packed, M, hist if record_history else None, wall, warnings)


def call_steps(n_steps: int, air_every: int, progress: bool) -> int:
    """Steps per compiled call of a run of ``n_steps``: :data:`STEPS_PER_CALL` (a hundredth of
    the run for a progress bar, if smaller), a whole number of disturbance updates."""
    chunk = min(STEPS_PER_CALL, max(1, n_steps // 100)) if progress else STEPS_PER_CALL
    return air_every * max(1, chunk // air_every)


def make_result(scenario: Scenario, packed: Packed, M: np.ndarray, hist, wall_time_s: float, warnings) -> Result:
    """A :class:`Result` from a flown engagement's metrics vector and history rows."""
    law = packed.controller
    code = int(M[E.MET.status])
    status_code, message = outcome(packed, M, packed_tables(scenario.simulation.tables))
    rows = int(M[E.MET.rows])
    dt = scenario.simulation.step_s
    channels = channels_from_history(hist[:rows], law) if hist is not None else {}
    return Result(
        status=status_from_code(status_code),
        message=message,
        controller=law.name,
        tuning_parameters=law.tuning_parameters,
        metrics=metrics_from_accumulators(M, dt, LATE_WINDOW_START_S),
        channels=channels,
        scenario=scenario,
        wall_time_s=wall_time_s,
        version=__version__,
        extra={
            "step_s": dt,
            "rows": rows,
            "trim_throttle": packed.trim_throttle,
            "warnings": [*warnings, *airframe_warnings(channels, dt)],
            "law_parameters": law.params.model_dump(mode="json"),
            **({"law_stop_code": code} if code >= st.LAW_CUSTOM else {}),
        },
    )
