"""Python front of the engagement simulator: scenario -> compiled loop -> Result.

:func:`pack` is the SI -> model-unit boundary for a whole engagement: it trims the chaser,
and fills the engine's state, controller-state and parameter vectors. :func:`simulate`
runs the compiled loop (:mod:`smigc.engine`; the batch kernel with one engagement, so that
a single run and a Monte Carlo member are the same code) in chunks, so that a progress
bar can follow a long run, and unpacks history and metrics into a :class:`~smigc.result.Result`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from smigc import __version__, units
from smigc import engine as E
from smigc.control.ppg_di import PPGDI
from smigc.control.smigc import SMIGC
from smigc.f16.tables import packed_tables
from smigc.f16.trim import trim_level
from smigc.metrics import metrics_from_accumulators
from smigc.result import Result, Status, channels_from_history
from smigc.scenario import Scenario
from smigc.targets import MANEUVER_KINDS

LATE_WINDOW_START_S = 20.0
"""Start of the window in which chatter and the residual LOS error are judged, s."""

STOP_LIMITS = {
    "alpha_max_deg": 45.0,
    "alpha_min_deg": -45.0,
    "beta_max_deg": 30.0,
    "min_speed_mps": 60.0,
    "collision_range_m": 1.0,
    "smigc_max_los_error_deg": math.degrees(math.acos(E.SMIGC_MIN_COS_LOS)),
}
"""Stop conditions: alpha beyond +-45 deg (the tables end at -10 and 45; the lower stop is
wider because the law's negative-g answer to a target below dips to about -20 deg on the
extrapolated tables, method.md), |beta| beyond the tables' 30 deg, too slow, range ~0, and,
for SMIGC, a target abeam or behind."""

SMIGC_STEP_BOUND = 0.45
"""method.md: the discrete sliding loop needs k omega_n dt below about 0.45."""

REVERSAL_DEADBAND_DPS = 0.5
"""A command reversal counts only between command moves faster than this, deg/s."""


@dataclass(frozen=True)
class Packed:
    """One engagement as the engine's arrays (model units)."""

    state: np.ndarray
    controller_state: np.ndarray
    params: np.ndarray
    controller: SMIGC | PPGDI
    trim_throttle: float


def _controller(scenario: Scenario, controller) -> SMIGC | PPGDI:
    if controller is None:
        return scenario.controller_params()
    if isinstance(controller, str):
        return scenario.controller_params(controller)
    if isinstance(controller, (SMIGC, PPGDI)):
        return controller
    raise ValueError(f"controller must be 'smigc', 'ppg-di', a SMIGC or a PPGDI, got {controller!r}")


def pack(scenario: Scenario, controller=None) -> Packed:
    """Trim the chaser and pack the engagement into the engine's arrays.

    Raises ``ValueError`` when the chaser cannot be trimmed at its initial condition.
    """
    law = _controller(scenario, controller)
    ch, tg, sim = scenario.chaser, scenario.target, scenario.simulation
    try:
        tr = trim_level(ch.speed_mps, ch.altitude_m, xcg=sim.xcg, tables=sim.tables)
    except ValueError as exc:
        raise ValueError(f"chaser: cannot be trimmed at {ch.speed_mps} m/s, {ch.altitude_m} m: {exc}") from None
    S = np.zeros(E.S_SIZE)
    S[:13] = tr.state
    S[5] = math.radians(ch.heading_deg)
    S[9] = units.m_to_ft(ch.north_m)
    S[10] = units.m_to_ft(ch.east_m)
    S[E.S_SURF] = tr.elevator_deg
    S[E.S_SURF + 1] = tr.aileron_deg
    S[E.S_SURF + 2] = tr.rudder_deg
    tgt_north_m, tgt_east_m, tgt_alt_m = scenario.target_position_m()
    S[E.S_TGT] = units.m_to_ft(tgt_north_m)
    S[E.S_TGT + 1] = units.m_to_ft(tgt_east_m)
    S[E.S_TGT + 2] = units.m_to_ft(tgt_alt_m)
    S[E.S_TGT + 3] = math.radians(tg.heading_deg)

    P = np.zeros(E.P_SIZE)
    P[E.P_DT] = sim.step_s
    P[E.P_N_STEPS] = sim.n_steps
    P[E.P_XCG] = sim.xcg
    P[E.P_ACTUATORS] = 1.0 if sim.actuators else 0.0
    P[E.P_TGT_SPEED] = units.m_to_ft(tg.speed_mps)
    P[E.P_TGT_GAMMA] = math.radians(tg.flight_path_deg)
    P[E.P_TGT_KIND] = MANEUVER_KINDS.index(tg.maneuver.kind)
    P[E.P_TGT_RATE] = math.radians(tg.maneuver.turn_rate_dps)
    P[E.P_TGT_START] = tg.maneuver.start_s
    P[E.P_TGT_PERIOD] = tg.maneuver.period_s
    P[E.P_RD : E.P_RD + 6] = scenario.range_keeper_params().pack()
    if isinstance(law, SMIGC):
        P[E.P_CONTROLLER] = E.CONTROLLER_SMIGC
        P[E.P_SM_OMEGA : E.P_SM_OMEGA + 5] = law.pack()
    else:
        P[E.P_CONTROLLER] = E.CONTROLLER_PPGDI
        P[E.P_PD_N : E.P_PD_N + 9] = law.pack()
    P[E.P_ALPHA_MAX] = math.radians(STOP_LIMITS["alpha_max_deg"])
    P[E.P_ALPHA_MIN] = math.radians(STOP_LIMITS["alpha_min_deg"])
    P[E.P_BETA_MAX] = math.radians(STOP_LIMITS["beta_max_deg"])
    P[E.P_VMIN] = units.m_to_ft(STOP_LIMITS["min_speed_mps"])
    P[E.P_COLLISION] = units.m_to_ft(STOP_LIMITS["collision_range_m"])
    P[E.P_CHATTER_START] = LATE_WINDOW_START_S
    P[E.P_REV_RATE] = REVERSAL_DEADBAND_DPS
    err, sens = scenario.model, scenario.sensors
    P[E.P_AERO_SCALE] = err.aero_scale
    P[E.P_CONTROL_SCALE] = err.control_scale
    P[E.P_MASS_SCALE] = err.mass_scale
    P[E.P_INERTIA_SCALE] = err.inertia_scale
    P[E.P_NOISE_SEED] = sens.seed
    P[E.P_NOISE_SPEED] = units.m_to_ft(sens.speed_mps)
    P[E.P_NOISE_AB] = math.radians(sens.alpha_beta_deg)
    P[E.P_NOISE_ATT] = math.radians(sens.attitude_deg)
    P[E.P_NOISE_RATE] = math.radians(sens.rates_dps)
    P[E.P_NOISE_POS] = units.m_to_ft(sens.position_m)

    C = np.zeros(E.C_SIZE)
    C[E.C_THROTTLE] = tr.throttle
    return Packed(S, C, P, law, tr.throttle)


def step_warnings(law, step_s: float) -> list[str]:
    """Warnings about a law and step that are valid but likely to misbehave."""
    if isinstance(law, SMIGC):
        product = law.k_per_s * law.omega_n_rps * step_s
        if product > SMIGC_STEP_BOUND:
            return [
                f"k * omega_n * step_s = {product:.2f} exceeds ~{SMIGC_STEP_BOUND}: the discrete sliding loop "
                "may limit-cycle (method.md); use a smaller simulation.step_s"
            ]
    return []


def stop_message(status: Status, stop_time_s: float | None) -> str:
    """The one-line explanation of a status."""
    return status.describe(stop_time_s, STOP_LIMITS)


def simulate(scenario: Scenario, controller=None, *, record_history: bool = True, progress: bool = False) -> Result:
    """Fly one engagement and return its :class:`~smigc.result.Result`.

    Parameters
    ----------
    scenario
        A validated scenario (:func:`smigc.load_scenario`).
    controller
        ``None`` (the scenario's law), ``"smigc"``, ``"ppg-di"``, or a parameter object.
    record_history
        Keep the per-step channels (metrics are computed either way).
    progress
        Show a progress bar on stderr.
    """
    packed = pack(scenario, controller)
    warnings = step_warnings(packed.controller, scenario.simulation.step_s)
    T = packed_tables(scenario.simulation.tables)
    n = scenario.simulation.n_steps
    S = packed.state.copy()
    C = packed.controller_state.copy()
    M = np.zeros(E.M_SIZE)
    E.init_metrics(M)
    hist = np.zeros((n + 1 if record_history else 0, E.H_SIZE))
    start = time.perf_counter()
    chunk = max(1, n // 100) if progress else n + 1
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=scenario.simulation.duration_s, unit="sim-s", desc=packed.controller.name, leave=False)
    k = 0
    status = E.STATUS_RUNNING
    S2, C2, P2, M2 = S[None, :], C[None, :], packed.params[None, :], M[None, :]
    hist2 = hist[None, :, :]
    while status == E.STATUS_RUNNING and k <= n:
        k1 = min(k + chunk, n + 1)
        E.run_batch(S2, C2, P2, T, M2, k, k1, hist2)
        status = int(M[E.M_STATUS])
        if bar is not None:
            bar.update(min(k1, n) * scenario.simulation.step_s - bar.n)
        k = k1
    if bar is not None:
        bar.close()
    wall = time.perf_counter() - start
    st = Status(int(M[E.M_STATUS]))
    rows = int(M[E.M_ROWS])
    dt = scenario.simulation.step_s
    stop_time = None if st == Status.COMPLETED else float(M[E.M_STOP_TIME])
    law = packed.controller
    return Result(
        status=st,
        message=stop_message(st, stop_time),
        controller=law.name,
        tuning_parameters=law.tuning_parameters,
        metrics=metrics_from_accumulators(M, dt, LATE_WINDOW_START_S),
        channels=channels_from_history(hist[:rows], law.name) if record_history else {},
        scenario=scenario,
        wall_time_s=wall,
        version=__version__,
        extra={"step_s": dt, "rows": rows, "trim_throttle": packed.trim_throttle, "warnings": warnings},
    )
