"""Guidance and control laws: SMIGC, PPG/DI and the shared range keeper."""

from smigc.control.ppg_di import PPGDI
from smigc.control.range_keeper import RangeKeeper
from smigc.control.smigc import SMIGC

__all__ = ["PPGDI", "SMIGC", "RangeKeeper"]
