"""Realistic lane data: the trimmed paper chaser, perturbed within the model's ranges."""

from __future__ import annotations

import re

import numpy as np

from smigc import engine as E
from smigc.f16.tables import packed_tables
from smigc.scenario import load_scenario
from smigc.sim import pack


def lane_data(n, seed=1, gust=True):
    """(lane, field) arrays X (n,13), U (n,4), PP (n,5), AIR (n,12) and the tables T."""
    p = pack(load_scenario("paper"))
    rng = np.random.default_rng(seed)
    x0 = np.array(p.state[:13], dtype=np.float64)
    surf = np.array(p.state[13:16], dtype=np.float64)
    X = np.tile(x0, (n, 1))
    X[:, 0] = x0[0] * rng.uniform(0.6, 1.6, n)  # VT 300..800 ft/s
    X[:, 1] = rng.uniform(-0.35, 1.0, n)  # alpha (tables: -10..45 deg, extrapolated beyond)
    X[:, 2] = rng.uniform(-1.0, 1.0, n) * 0.5  # beta
    X[:, 3] = rng.uniform(-np.pi, np.pi, n)  # phi
    X[:, 4] = rng.uniform(-1.4, 1.4, n)  # theta (away from +-90 deg)
    X[:, 5] = rng.uniform(-100.0, 100.0, n)  # psi
    X[:, 6:9] = rng.uniform(-1.0, 1.0, (n, 3))  # p q r
    X[:, 11] = rng.uniform(0.0, 28000.0, n)  # altitude: tfac in [0.8, 1.0]
    X[:, 12] = rng.uniform(0.0, 100.0, n)  # power
    U = np.empty((n, 4))
    U[:, 0] = rng.uniform(0.0, 1.0, n)
    U[:, 1] = surf[0] + rng.uniform(-20.0, 20.0, n)
    U[:, 2] = surf[1] + rng.uniform(-20.0, 20.0, n)
    U[:, 3] = surf[2] + rng.uniform(-30.0, 30.0, n)
    PP = np.empty((n, 5))
    PP[:, 0] = p.params[E.P_XCG]
    PP[:, 1:5] = 1.0
    PP[n // 2 :, 1:5] = rng.uniform(0.9, 1.1, (n - n // 2, 4))  # half the lanes with model error
    AIR = np.zeros((n, 12))
    if gust:
        AIR[::2, 6:9] = rng.normal(0.0, 0.02, (len(range(0, n, 2)), 3))
        AIR[::2, 9] = rng.normal(0.0, 3.0, len(range(0, n, 2)))
        AIR[::2, 10:12] = rng.normal(0.0, 0.01, (len(range(0, n, 2)), 2))
    return X, U, PP, AIR, packed_tables()


def asm_stats(asm):
    """Counts of the instructions that tell whether the kernel was vectorised."""
    lines = asm.splitlines()
    ins = [l.strip() for l in lines if l.startswith("\t") and not l.strip().startswith(".")]
    calls = [l for l in ins if l.startswith("call") or l.startswith("jmp\t") and "@PLT" in l]
    callees = {}
    for l in calls:
        m = re.search(r"(call|jmp)\w*\s+\*?(.+)", l)
        k = m.group(2) if m else l
        callees[k] = callees.get(k, 0) + 1
    return {
        "instructions": len(ins),
        "zmm": sum("zmm" in l for l in ins),
        "ymm": sum("ymm" in l for l in ins),
        "xmm_only": sum(("xmm" in l and "ymm" not in l and "zmm" not in l) for l in ins),
        "gathers": sum("gather" in l for l in ins),
        "packed_pd_arith": sum(bool(re.match(r"v(add|sub|mul|div|sqrt)pd", l)) for l in ins),
        "scalar_sd_arith": sum(bool(re.match(r"v(add|sub|mul|div|sqrt)sd", l)) for l in ins),
        "calls": callees,
    }
