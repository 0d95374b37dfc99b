"""Engagement states along the paper's run, shared by the controller tests."""

from __future__ import annotations

import numpy as np

from smigc import engine as E
from smigc import load_scenario
from smigc.f16.tables import packed_tables
from smigc.sim import pack

T = packed_tables("textbook")


def states_along(times, controller=None, scenario=None):
    """(engine state, throttle, parameters) at each of ``times`` (s) along a scenario's flight."""
    packed = pack(scenario or load_scenario("paper"), controller)
    S, C, P = packed.state.copy(), packed.controller_state.copy(), packed.params
    M = np.zeros(E.M_SIZE)
    E.init_metrics(M)
    dt = P[E.P_DT]
    out, k = [], 0
    for t in sorted(times):
        kt = round(t / dt)
        assert E.run_steps(S, C, P, T, M, k, kt, np.zeros((0, E.H_SIZE))) == E.STATUS_RUNNING
        k = kt
        out.append((S.copy(), C[E.C_THROTTLE], P))
    return out
