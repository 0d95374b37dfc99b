"""Results of an engagement: status, named channels in SI/deg, metrics, provenance."""

from __future__ import annotations

import csv
import enum
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from smigc import engine as E
from smigc import status as st
from smigc.engine.metrics import SETTLING_RULE
from smigc.laws.smigc import MIN_COS_LOS as SMIGC_MIN_COS_LOS
from smigc.outputs import atomic


class Status(enum.IntEnum):
    """Why a run ended. ``COMPLETED`` means it flew its whole duration.

    An integer enum inside (the compiled loop's codes), but it speaks like the CLI and the
    files: ``str(status)``, f-strings and ``repr`` show its label (``completed``,
    ``alpha_out_of_tables``), and a status compares equal to its label as well as to its
    code, so ``result.status == "completed"`` and ``result.status == 0`` are both True.
    Hashing stays the integer's, so a status is not a dict key for its label string.
    """

    RUNNING = E.STATUS_RUNNING
    COMPLETED = E.STATUS_COMPLETED
    ALPHA_OUT_OF_TABLES = E.STATUS_ALPHA
    BETA_OUT_OF_TABLES = E.STATUS_BETA
    SPEED_TOO_LOW = E.STATUS_SPEED
    GROUND = E.STATUS_GROUND
    SINGULAR_CONTROL = E.STATUS_SINGULAR
    NON_FINITE = E.STATUS_NONFINITE
    PITCH_SINGULAR = E.STATUS_PITCH
    COLLISION = E.STATUS_COLLISION
    TARGET_ABEAM = E.STATUS_TARGET_ABEAM
    LAW_ERROR = E.STATUS_LAW_ERROR
    """The law's step raised, or returned a code it may not (the message says which, and when)."""
    LAW_STOP = st.LAW_CUSTOM
    """The law stopped for a reason of its own (its ``stop_reasons`` name it in the message)."""

    @property
    def label(self) -> str:
        """Lower-case identifier used in files (``"alpha_out_of_tables"``)."""
        return self.name.lower()

    def __str__(self) -> str:
        return self.label

    def __format__(self, spec: str) -> str:
        return format(self.label, spec)

    def __repr__(self) -> str:
        return f"<Status.{self.name}: {self.label!r}>"

    def __eq__(self, other) -> bool:
        if isinstance(other, str):
            return self.label == other
        return int.__eq__(self, other)

    def __ne__(self, other) -> bool:
        result = self.__eq__(other)
        return result if result is NotImplemented else not result

    __hash__ = int.__hash__

    def describe(self, stop_time_s: float | None, limits: dict, los_error_deg: float | None = None) -> str:
        """A one-line human explanation.

        Parameters
        ----------
        stop_time_s
            When the run stopped, s (None: it did not).
        limits
            The stop limits (``smigc.sim.STOP_LIMITS``).
        los_error_deg
            The LOS error that stopped SMIGC (target abeam), deg, when known.
        """
        at = f" at t = {stop_time_s:.2f} s" if stop_time_s is not None else ""
        if self is Status.TARGET_ABEAM and los_error_deg is not None:
            return (
                f"the target is abeam or behind the chaser (LOS error {los_error_deg:.1f} deg, beyond "
                f"{limits['smigc_max_los_error_deg']:.0f} deg), where SMIGC is undefined{at}"
            )
        return {
            Status.COMPLETED: "flew the whole scenario",
            Status.RUNNING: "not finished",
            Status.ALPHA_OUT_OF_TABLES: f"angle of attack beyond the stop limits "
            f"({limits['alpha_min_deg']:g}..{limits['alpha_max_deg']:g} deg; the tables span -10..45 deg){at}",
            Status.BETA_OUT_OF_TABLES: f"sideslip left the tables' +-{limits['beta_max_deg']:g} deg{at}",
            Status.SPEED_TOO_LOW: f"speed fell below {limits['min_speed_mps']:g} m/s{at}",
            Status.GROUND: f"the chaser hit the ground{at}",
            Status.SINGULAR_CONTROL: f"the control matrix became singular{at} (target abeam, or lift slope ~0)",
            Status.NON_FINITE: f"a state or command became non-finite{at}",
            Status.PITCH_SINGULAR: f"pitch reached +-90 deg, where the Euler kinematics are singular{at}",
            Status.COLLISION: f"the chaser reached the target (range below {limits['collision_range_m']:g} m){at}",
            Status.TARGET_ABEAM: f"the target is abeam or behind the chaser (LOS error beyond "
            f"{limits['smigc_max_los_error_deg']:.0f} deg), where SMIGC is undefined{at}",
            Status.LAW_ERROR: f"the law's step failed{at}",
            Status.LAW_STOP: f"the law stopped for a reason of its own{at}",
        }[self]


def status_from_code(code: int) -> Status:
    """The :class:`Status` of an engine status code (a law's own codes are ``LAW_STOP``)."""
    code = int(code)
    return Status.LAW_STOP if code >= st.LAW_CUSTOM else Status(code)


SMIGC_MAX_LOS_ERROR_DEG = math.degrees(math.acos(SMIGC_MIN_COS_LOS))
"""SMIGC stops when the LOS error passes this (its surfaces are singular with the target abeam), deg."""


def refine_stop(status: Status, message: str, metrics: dict, scenario) -> str:
    """Complete what the compiled loop cannot know of a run that stopped before its first row.

    Fills ``metrics["initial_los_error_deg"]`` from the scenario's geometry when no row was
    recorded (:meth:`smigc.scenario.Scenario.initial_los_error_deg`), and returns the stop
    message with the actual LOS error when SMIGC stopped with the target abeam.

    Parameters
    ----------
    status, message
        The run's status and the loop's message.
    metrics
        The run's metrics (updated in place).
    scenario
        The scenario flown (anything without ``initial_los_error_deg`` is left alone).
    """
    if not hasattr(scenario, "initial_los_error_deg"):
        return message
    initial = metrics.get("initial_los_error_deg", math.nan)
    if initial is None or initial != initial:
        initial = scenario.initial_los_error_deg()
        metrics["initial_los_error_deg"] = initial
        at_start = True
    else:
        at_start = metrics.get("flown_s", math.nan) == 0.0
    if status == Status.TARGET_ABEAM:
        stop = metrics.get("stop_time_s")
        limits = {"smigc_max_los_error_deg": SMIGC_MAX_LOS_ERROR_DEG}
        if at_start:
            return status.describe(stop if stop == stop else 0.0, limits, initial)
        at_stop = metrics.get("los_error_at_stop_deg")
        if at_stop is not None and at_stop == at_stop:
            return message + f" (LOS error {at_stop:.1f} deg at the stop)"
        last = metrics.get("final_los_error_deg")
        if last is not None and last == last:
            return message + f" (LOS error {last:.1f} deg at the last recorded step)"
    return message


CHANNELS: tuple[tuple[str, int, float, str], ...] = tuple(
    (slot.channel, start, slot.scale, slot.channel_unit) for _, start, slot in E.HISTORY.leaves() if slot.channel
)
"""(name, engine index, scale to SI/deg, unit) of the channels every run records, from the
history's declaration; the law's diagnostics follow under the law's own names."""


def channels_from_history(hist: np.ndarray, law) -> dict[str, np.ndarray]:
    """Convert raw engine history rows (model units) into named SI/deg channels.

    ``law`` (a :class:`~smigc.laws.Law`) names its diagnostic channels, recorded as it wrote them.
    """
    out = {name: hist[:, idx] * scale for name, idx, scale, _ in CHANNELS}
    for i, name in enumerate(type(law).diagnostics):
        out[name] = hist[:, E.HIS.diag + i].copy()
    return out


CHANNEL_UNITS = {name: unit for name, _, _, unit in CHANNELS}


def channel_units(law) -> dict[str, str]:
    """Units of every channel a run with ``law`` records."""
    cls = type(law)
    units_ = dict(CHANNEL_UNITS)
    for i, name in enumerate(cls.diagnostics):
        units_[name] = cls.diagnostic_units[i] if i < len(cls.diagnostic_units) else "-"
    return units_


@dataclass
class Result:
    """One engagement: time history, status, metrics and where it came from.

    ``channels`` maps names such as ``"los_error_deg"`` to arrays over the recorded steps;
    rows stop before the step at which a stop condition was met, so nothing invalid is kept.
    """

    status: Status
    message: str
    controller: str
    tuning_parameters: int
    metrics: dict
    channels: dict[str, np.ndarray]
    scenario: object
    wall_time_s: float
    seed: int | None = None
    version: str = ""
    extra: dict = field(default_factory=dict)

    def __post_init__(self):
        self.message = refine_stop(self.status, self.message, self.metrics, self.scenario)

    @property
    def completed(self) -> bool:
        """True when the run flew its whole duration."""
        return self.status == Status.COMPLETED

    @property
    def time_s(self) -> np.ndarray:
        """Time of each recorded row, s."""
        return self.channels["time_s"]

    def __getitem__(self, name: str) -> np.ndarray:
        return self.channels[name]

    def to_dataframe(self):
        """The history as a pandas DataFrame (needs pandas)."""
        import pandas as pd

        return pd.DataFrame(self.channels)

    def write_csv(self, path: str | Path) -> None:
        """Write the history, one row per step, with a header of channel names."""
        names = list(self.channels)
        data = np.column_stack([self.channels[n] for n in names]) if names else np.empty((0, 0))
        with atomic.replacing(path) as tmp, open(tmp, "w", newline="") as fh:
            writer = csv.writer(fh)
            writer.writerow(names)
            for row in data:
                writer.writerow([f"{v:.10g}" for v in row])

    def summary(self) -> dict:
        """The summary.json content: status, message, controller, metrics and provenance."""
        return {
            "status": self.status.label,
            "message": self.message,
            "controller": self.controller,
            "tuning_parameters": self.tuning_parameters,
            "wall_time_s": self.wall_time_s,
            "metrics": self.metrics,
            "settling_rule": SETTLING_RULE,
            "seed": self.seed,
            "smigc_version": self.version,
            "scenario": self.scenario.model_dump(mode="json") if hasattr(self.scenario, "model_dump") else None,
            **self.extra,
        }

    def write_summary(self, path: str | Path) -> None:
        """Write :meth:`summary` as JSON (NaN written as null)."""
        atomic.write_text(path, json.dumps(jsonable(self.summary()), indent=2) + "\n")


def jsonable(obj):
    if isinstance(obj, dict):
        return {k: jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, (float, np.floating)):
        return float(obj) if np.isfinite(obj) else None
    if isinstance(obj, np.integer):
        return int(obj)
    return obj
