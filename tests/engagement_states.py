"""Engagement states along the paper's run, shared by the controller tests."""

from __future__ import annotations

import numpy as np

from smigc import engine as E
from smigc import load_scenario
from smigc.f16.tables import packed_tables
from smigc.sim import pack

T = packed_tables("textbook")
NO_HISTORY = np.zeros((0, E.H_SIZE))


def fly(packed, S, C, LS, M, k0, k1, hist=NO_HISTORY, AS=None):
    """Fly steps ``k0`` .. ``k1 - 1`` of a packed engagement with the compiled loop (in place).

    ``S``, ``C``, ``LS`` (the law's state), ``M`` and ``AS`` (the air block's state; a fresh
    copy when None, fine in still air) are the caller's copies; returns the status.
    """
    run = E.kernel()
    step_fn = type(packed.controller).compiled_step()
    AS = packed.air_state.copy() if AS is None else AS
    air_fn = E.air_kernel(packed.air_params.size > 1)
    args = (S, C, packed.params, T, packed.law_params, LS, packed.air_params, AS, M, k0, k1, hist)
    return int(run(step_fn, air_fn, *args))


def states_along(times, controller=None, scenario=None):
    """(engine state, throttle, parameters) at each of ``times`` (s) along a scenario's flight."""
    packed = pack(scenario or load_scenario("paper"), controller)
    S, C, P = packed.state.copy(), packed.controller_state.copy(), packed.params
    LS = packed.law_state.copy()
    M = np.zeros(E.M_SIZE)
    E.init_metrics(M)
    dt = P[E.PAR.dt_s]
    out, k = [], 0
    for t in sorted(times):
        kt = round(t / dt)
        assert fly(packed, S, C, LS, M, k, kt) == E.STATUS_RUNNING
        k = kt
        out.append((S.copy(), C[E.LOOP.throttle], P))
    return out
