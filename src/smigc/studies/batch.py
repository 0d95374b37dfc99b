"""Batch engine: many engagements through the same compiled loop, in parallel over cores.

A batch is the single-run picture with a leading engagement axis: every scenario is packed
by :func:`smigc.sim.pack` (the same boundary a single run uses), and each engagement is
flown by the very compiled function a single run calls (:func:`smigc.engine.run_steps`,
which releases the GIL), on a pool of threads, one per numba thread. A member therefore
equals the same scenario flown alone bit for bit, by construction. Metrics are
accumulated online, so a batch without histories needs about 1 kB per engagement.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numba
import numpy as np

from smigc import engine as E
from smigc.engine.metrics import METRIC_NAMES, metrics_from_accumulators
from smigc.f16.tables import packed_tables
from smigc.result import Result, channels_from_history, status_from_code
from smigc.scenario import Scenario
from smigc.sim import LATE_WINDOW_START_S, ensure_compiled, outcome, pack

SUB_BATCH = 512
"""Engagements per compiled call: bounds history memory and paces the progress bar."""
QUEUES_PER_THREAD = 4
"""Guided scheduling: a thread takes the next 1 / (QUEUES_PER_THREAD x threads) of the rows not
yet taken (at least one), so that the calls start long and end one engagement long. The last
thread to finish waits for at most one engagement's flight, however unequal the flights are
(0.7.0 split the rows into fixed queues, four per thread: a 240-row tuning generation left a
thread idle for up to a queue, 30 flights)."""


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
            status=status_from_code(self.status[i]),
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
            "status": [status_from_code(s).label if s >= -1 else "not_flown" for s in self.status],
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
    on_flight: Callable[[], None] | None = None,
) -> BatchResult:
    """Fly ``scenarios`` as one batch and return per-engagement metrics.

    Parameters
    ----------
    scenarios
        Validated scenarios; they may differ in everything (durations and steps too). Any
        sequence works (``len`` and indexing): the batch reads SUB_BATCH of them at a time, so
        a lazy sequence that builds each scenario on demand keeps a batch of 10^5 at ~300 bytes
        an engagement (a list of validated scenarios costs ~6 kB each).
    controller
        Override every scenario's law (a name, ``module:Class``, a Law class or instance), or
        a list of laws, one per scenario (a tuner flies candidates x members as one batch).
    histories
        Also keep each engagement's time history (memory grows with N x steps).
    progress
        Progress bar (engagements) on stderr.
    overrides
        Optional per-engagement ``{engine parameter index: value}`` applied after
        packing (used by Monte Carlo for model error and sensor noise).

    on_flight
        Called once, just before the first compiled flight (after the first packing): Monte
        Carlo starts its own Python work only then, so that it does not hold the GIL while
        the threads pack.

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
    per_member = isinstance(controller, (list, tuple))
    if per_member and len(controller) != n:
        raise ValueError(f"controller: {len(controller)} laws given for {n} scenarios")

    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=n, unit="eng", desc="engagements", leave=False)
    for lo in range(0, n, SUB_BATCH):
        idx = list(range(lo, min(lo + SUB_BATCH, n)))
        packed = {}
        for i in idx:
            try:
                p = pack(scenarios[i], controller[i] if per_member else controller)
            except ValueError as exc:
                errors[i] = str(exc)
                messages[i] = str(exc)
                continue
            if overrides is not None and overrides[i]:
                for key, value in overrides[i].items():
                    p.params[key] = value
            packed[i] = p
        groups: dict[tuple, list[int]] = {}
        for i, p in packed.items():
            key = (
                scenarios[i].simulation.tables,
                type(p.controller),
                p.law_params.size,
                p.law_state.size,
                p.controller_state.size,
                p.air_params.size,
                p.air_state.size,
            )
            groups.setdefault(key, []).append(i)
        for (tables, *_), members in groups.items():
            if on_flight is not None:
                on_flight()
                on_flight = None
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


def threads() -> int:
    """Engagements flown at once: numba's thread count (``NUMBA_NUM_THREADS``)."""
    return max(1, numba.get_num_threads())


def fly_arrays(step_fn, S, C, P, T, LP, LS, AP, AS, M, rows: int, hist) -> None:
    """Fly every row of the stacked arrays (one engagement a row) through the single run's
    loop (:func:`smigc.engine.run_rows`), on numba's number of threads.

    Each thread takes contiguous runs of rows that shrink as the batch drains
    (:data:`QUEUES_PER_THREAD`), so that a thread that draws short engagements takes more.
    Rows are independent, so which thread flies a row changes none of its bits. All rows fly
    in real air or all in still air (``AP`` one float wide): the batch groups them. ``rows``
    is the history's row count (unused here: ``hist`` carries it).
    """
    run = E.rows_kernel()
    air_fn = E.air_kernel(AP.shape[1] > 1)
    m = S.shape[0]
    n_threads = min(threads(), m)
    order = np.arange(m, dtype=np.int64)
    if n_threads <= 1:
        run(step_fn, air_fn, S, C, P, T, LP, LS, AP, AS, M, order, hist)
        return
    lock = threading.Lock()
    taken = [0]
    parts = QUEUES_PER_THREAD * n_threads

    def worker() -> None:
        while True:
            with lock:
                i = taken[0]
                if i >= m:
                    return
                j = i + max(1, (m - i) // parts)
                taken[0] = j
            run(step_fn, air_fn, S, C, P, T, LP, LS, AP, AS, M, order[i:j], hist)

    with ThreadPoolExecutor(max_workers=n_threads) as pool:
        for future in [pool.submit(worker) for _ in range(n_threads)]:
            future.result()


def _fly(members, packed, scenarios, T, histories, status, messages, controllers, tuning, metrics, hist_out):
    m = len(members)
    law0 = packed[members[0]].controller
    ensure_compiled(law0, batch=True)
    S = np.stack([packed[i].state for i in members])
    C = np.stack([packed[i].controller_state for i in members])
    P = np.stack([packed[i].params for i in members])
    LP = np.ascontiguousarray(np.stack([packed[i].law_params for i in members]).reshape(m, -1))
    LS = np.ascontiguousarray(np.stack([packed[i].law_state for i in members]).reshape(m, -1))
    AP = np.ascontiguousarray(np.stack([packed[i].air_params for i in members]))
    AS = np.ascontiguousarray(np.stack([packed[i].air_state for i in members]))
    M = np.zeros((m, E.M_SIZE))
    for j in range(m):
        E.init_metrics(M[j])
    rows = int(P[:, E.PAR.n_steps].max()) + 1
    hist = np.zeros((m, rows if histories else 0, E.H_SIZE))
    fly_arrays(type(law0).compiled_step(), S, C, P, T, LP, LS, AP, AS, M, rows, hist)
    for j, i in enumerate(members):
        law = packed[i].controller
        status[i], messages[i] = outcome(packed[i], M[j], T)
        controllers[i] = law.name
        tuning[i] = law.tuning_parameters
        dt = scenarios[i].simulation.step_s
        for name, value in metrics_from_accumulators(M[j], dt, LATE_WINDOW_START_S).items():
            metrics[name][i] = value
        if hist_out is not None:
            hist_out[i] = channels_from_history(hist[j, : int(M[j, E.MET.rows])], law)
