"""Batch engine: many engagements through the same compiled loop, in parallel over cores.

A batch is the single-run picture with a leading engagement axis: every scenario is packed
by :func:`smigc.sim.pack` (the same boundary a single run uses), and
:func:`smigc.engine.run_batch` flies them with ``prange``. Metrics are accumulated online,
so a batch without histories needs about 1 kB per engagement while it runs.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from smigc import engine as E
from smigc.f16.tables import packed_tables
from smigc.metrics import METRIC_NAMES, metrics_from_accumulators
from smigc.result import Result, Status, channels_from_history
from smigc.scenario import Scenario
from smigc.sim import LATE_WINDOW_START_S, pack, stop_message

SUB_BATCH = 512
"""Engagements per compiled call: bounds history memory and paces the progress bar."""


@dataclass
class BatchResult:
    """Per-engagement outcomes of a batch, in input order.

    ``status`` holds :class:`~smigc.result.Status` values; ``metrics`` maps each metric
    name to an array over engagements; ``histories`` (when requested) holds each
    engagement's channels. ``errors`` maps the index of an engagement that could not be
    flown at all (e.g. an untrimmable chaser) to the reason.
    """

    status: np.ndarray
    messages: list[str]
    controllers: list[str]
    tuning_parameters: list[int]
    metrics: dict[str, np.ndarray]
    histories: list[dict[str, np.ndarray]] | None
    wall_time_s: float
    errors: dict[int, str] = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.status)

    def member(self, i: int, scenario: Scenario | None = None) -> Result:
        """Engagement ``i`` as a :class:`~smigc.result.Result`.

        Raises ``ValueError`` with the reason when the engagement was not flown.
        """
        if i in self.errors:
            raise ValueError(f"engagement {i} was not flown: {self.errors[i]}")
        return Result(
            status=Status(int(self.status[i])),
            message=self.messages[i],
            controller=self.controllers[i],
            tuning_parameters=self.tuning_parameters[i],
            metrics={name: float(values[i]) for name, values in self.metrics.items()},
            channels=self.histories[i] if self.histories is not None else {},
            scenario=scenario,
            wall_time_s=math.nan,
        )

    def to_dataframe(self):
        """One row per engagement: status, message, controller and every metric (pandas)."""
        import pandas as pd

        data = {
            "status": [Status(int(s)).label if s >= -1 else "not_flown" for s in self.status],
            "message": self.messages,
            "controller": self.controllers,
            **{name: values for name, values in self.metrics.items()},
        }
        return pd.DataFrame(data)


NOT_FLOWN = -2
"""Status code of an engagement rejected before flight (its reason is in ``errors``)."""


def run(
    scenarios: Sequence[Scenario],
    *,
    controller=None,
    histories: bool = False,
    progress: bool = False,
    overrides: Sequence[dict] | None = None,
) -> BatchResult:
    """Fly ``scenarios`` as one batch and return per-engagement metrics.

    Parameters
    ----------
    scenarios
        Validated scenarios; they may differ in everything (durations and steps too).
    controller
        Override every scenario's law (``"smigc"``, ``"ppg-di"`` or a parameter object).
    histories
        Also keep each engagement's time history (memory grows with N x steps).
    progress
        Progress bar (engagements) on stderr.
    overrides
        Optional per-engagement ``{engine parameter index: value}`` applied after
        packing (used by Monte Carlo for model error and sensor noise).

    A scenario whose chaser cannot be trimmed is not flown: its status is ``NOT_FLOWN``
    and ``errors`` says why; the others fly.
    """
    n = len(scenarios)
    start = time.perf_counter()
    status = np.full(n, NOT_FLOWN, dtype=np.int64)
    messages = [""] * n
    controllers = [""] * n
    tuning = [0] * n
    metrics = {name: np.full(n, math.nan) for name in METRIC_NAMES}
    hist_out: list | None = [{} for _ in range(n)] if histories else None
    errors: dict[int, str] = {}

    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=n, unit="eng", desc="engagements", leave=False)
    for lo in range(0, n, SUB_BATCH):
        idx = list(range(lo, min(lo + SUB_BATCH, n)))
        packed = {}
        for i in idx:
            try:
                p = pack(scenarios[i], controller)
            except ValueError as exc:
                errors[i] = str(exc)
                messages[i] = str(exc)
                continue
            if overrides is not None and overrides[i]:
                for key, value in overrides[i].items():
                    p.params[key] = value
            packed[i] = p
        by_tables: dict[str, list[int]] = {}
        for i in packed:
            by_tables.setdefault(scenarios[i].simulation.tables, []).append(i)
        for tables, members in by_tables.items():
            _fly(
                members,
                packed,
                scenarios,
                packed_tables(tables),
                histories,
                status,
                messages,
                controllers,
                tuning,
                metrics,
                hist_out,
            )
        if bar is not None:
            bar.update(len(idx))
    if bar is not None:
        bar.close()
    return BatchResult(status, messages, controllers, tuning, metrics, hist_out, time.perf_counter() - start, errors)


def _fly(members, packed, scenarios, T, histories, status, messages, controllers, tuning, metrics, hist_out):
    m = len(members)
    S = np.stack([packed[i].state for i in members])
    C = np.stack([packed[i].controller_state for i in members])
    P = np.stack([packed[i].params for i in members])
    M = np.zeros((m, E.M_SIZE))
    for j in range(m):
        E.init_metrics(M[j])
    rows = int(P[:, E.P_N_STEPS].max()) + 1
    hist = np.zeros((m, rows if histories else 0, E.H_SIZE))
    E.run_batch(S, C, P, T, M, 0, rows, hist)
    for j, i in enumerate(members):
        st = Status(int(M[j, E.M_STATUS]))
        law = packed[i].controller
        status[i] = int(st)
        stop = None if st == Status.COMPLETED else float(M[j, E.M_STOP_TIME])
        messages[i] = stop_message(st, stop)
        controllers[i] = law.name
        tuning[i] = law.tuning_parameters
        dt = scenarios[i].simulation.step_s
        for name, value in metrics_from_accumulators(M[j], dt, LATE_WINDOW_START_S).items():
            metrics[name][i] = value
        if hist_out is not None:
            hist_out[i] = channels_from_history(hist[j, : int(M[j, E.M_ROWS])], law.name)
