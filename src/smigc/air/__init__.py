"""The disturbance block (issue 9): steady wind with shear, Dryden / von Kármán turbulence, 1−cosine gust.

Python side: :class:`WindConfig`, :class:`TurbulenceConfig`, :class:`GustConfig`,
:func:`check_against_run`, :func:`pack`, :func:`initial_state`. Compiled side:
:func:`air_step` and the block's declared vectors :data:`AIR_PARAMS`, :data:`AIR_STATE` and
:data:`AIR_OUT` (:mod:`smigc.air.layout`; :mod:`smigc.air.kernels`' docstring is the interface
the engine calls). Method note: ``docs/air.md``.
"""

from smigc.air.block import HISTORY_CHANNELS, initial_state, pack, turbulence_seed
from smigc.air.config import GustConfig, TurbulenceConfig, WindConfig, check_against_run
from smigc.air.kernels import air_step
from smigc.air.layout import AIR_OUT, AIR_OUT_SIZE, AIR_PARAMS, AIR_STATE, OUT, P_SIZE, S_SIZE
from smigc.air.milspec import sigma_and_length

# The 0.5 names of the outputs' indices, from the declaration.
OUT_WIND_N_FPS = int(OUT.wind_n_fps)
OUT_WIND_E_FPS = int(OUT.wind_e_fps)
OUT_WIND_D_FPS = int(OUT.wind_d_fps)
OUT_GUST_U_FPS = int(OUT.gust_u_fps)
OUT_GUST_V_FPS = int(OUT.gust_v_fps)
OUT_GUST_W_FPS = int(OUT.gust_w_fps)
OUT_GUST_P_RPS = int(OUT.gust_p_rps)
OUT_GUST_Q_RPS = int(OUT.gust_q_rps)
OUT_GUST_R_RPS = int(OUT.gust_r_rps)

__all__ = [
    "AIR_OUT",
    "AIR_OUT_SIZE",
    "AIR_PARAMS",
    "AIR_STATE",
    "OUT",
    "HISTORY_CHANNELS",
    "OUT_GUST_P_RPS",
    "OUT_GUST_Q_RPS",
    "OUT_GUST_R_RPS",
    "OUT_GUST_U_FPS",
    "OUT_GUST_V_FPS",
    "OUT_GUST_W_FPS",
    "OUT_WIND_D_FPS",
    "OUT_WIND_E_FPS",
    "OUT_WIND_N_FPS",
    "P_SIZE",
    "S_SIZE",
    "GustConfig",
    "TurbulenceConfig",
    "WindConfig",
    "air_step",
    "check_against_run",
    "initial_state",
    "pack",
    "sigma_and_length",
    "turbulence_seed",
]
