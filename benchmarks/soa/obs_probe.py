"""Scalar cost of the observation (smigc.laws.context.observe_into) vs its plant call, to
estimate what a SoA step leaves on the table. One thread, process_time, interleaved, best of 7.

PYTHONPATH=src python benchmarks/soa/obs_probe.py
"""

import os
import sys
import time

import numpy as np
from numba import njit

sys.path.insert(0, os.path.dirname(__file__))
import common  # noqa: E402
import lanes  # noqa: E402

from smigc.laws import context  # noqa: E402
from smigc.laws.observation import OBS_SIZE  # noqa: E402

N, REPS = 1024, 200


@njit
def drive_obs(X, U, PP, AIR, T, XD, OBSA, TGT, reps):
    scales = np.ones(4)
    for _ in range(reps):
        for l in range(X.shape[0]):
            context.observe_into(
                X[l], U[l, 1:4], U[l, 0], TGT[l], 700.0, 0.05, PP[l, 0], T, XD[l], OBSA[l], scales, AIR[l]
            )


@njit
def drive_plant(X, U, PP, AIR, T, XD, AUX, reps):
    for _ in range(reps):
        lanes.scalar_loop(X, U, PP, AIR, T, XD, AUX)


X, U, PP, AIR, T = common.lane_data(N)
TGT = np.column_stack([X[:, 9] + 6000.0, X[:, 10] + 3000.0, X[:, 11] + 500.0, np.full(N, 0.3)])
XD = np.zeros((N, 13))
AUX = np.zeros((N, 14))
OBSA = np.zeros((N, OBS_SIZE))
drive_obs(X, U, PP, AIR, T, XD, OBSA, TGT, 1)
drive_plant(X, U, PP, AIR, T, XD, AUX, 1)
print("load average", os.getloadavg())
b_obs = b_pl = 1e9
for _ in range(7):
    t0 = time.process_time()
    drive_obs(X, U, PP, AIR, T, XD, OBSA, TGT, REPS)
    b_obs = min(b_obs, time.process_time() - t0)
    t0 = time.process_time()
    drive_plant(X, U, PP, AIR, T, XD, AUX, REPS)
    b_pl = min(b_pl, time.process_time() - t0)
k = 1e9 / (REPS * N)
print(
    f"observe_into {b_obs * k:6.1f} ns/engagement, of which its xdot_scaled ~{b_pl * k:6.1f} ns; rest {(b_obs - b_pl) * k:6.1f} ns"
)
print("load average", os.getloadavg())
