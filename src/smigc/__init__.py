"""smigc: sliding-mode integrated guidance and control of a chasing UAV (F-16)."""

__version__ = "0.1.0"
