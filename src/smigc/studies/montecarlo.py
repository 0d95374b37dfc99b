"""Monte Carlo campaigns: dispersed engagements in chunks, locally or on a Dask cluster.

A campaign is a base scenario, its dispersions, a seed, a size and the law(s) to fly.
It is cut into chunks of consecutive engagements; each chunk is one compiled batch call
(:func:`smigc.studies.batch.run`) and is written to ``DIR/chunks/`` as soon as it finishes, so an
interrupted campaign resumes without redoing or losing work. Engagement ``i`` depends
only on (seed, i), so results are identical whatever the chunking or the workers.
"""

from __future__ import annotations

import contextlib
import hashlib
import itertools
import json
import math
import os
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from smigc import __version__
from smigc.engine.metrics import SETTLING_RULE
from smigc.outputs import atomic
from smigc.scenario import Scenario, scenario_from_dict
from smigc.studies.campaign_files import (  # noqa: F401  (re-exported: a campaign's files, as in 0.5)
    CAMPAIGN_FILE,
    CHUNK_DIR,
    CHUNK_META_KEY,
    LOCK_FILE,
    RESULTS_FILE,
    ROW_BYTES,
    SCENARIO_SECTIONS,
    SUMMARY_FILE,
    available_memory_bytes,
    campaign_notes,
    check_chunk,
    check_memory,
    chunk_identity,
    chunk_path,
    folder_lock,
    load_campaign_spec,
    prepare,
    read_campaign_spec,
    read_chunk,
    what_differs,
    write_chunk,
)
from smigc.studies.dispersions import Dispersion, engagement_seed, parse_dispersions, sample_member

DEFAULT_CHUNK = 100
"""Engagements per chunk: ~2 s of work for paper-like engagements, so scheduling is < 1 %."""


DASK_MALLOC_TRIM_THRESHOLD = "134217728"
"""MALLOC_TRIM_THRESHOLD_ given to Dask workers (Dask's default, 65536, trims the heap
after every free; see benchmarks/bench_montecarlo.py for the measurement)."""


@dataclass(frozen=True)
class Campaign:
    """What to fly: a validated base scenario, its dispersions, size, seed and laws."""

    base: Scenario
    dispersions: tuple[Dispersion, ...]
    n: int
    seed: int
    controllers: tuple[str, ...]
    chunk_size: int = DEFAULT_CHUNK

    def to_json(self) -> dict:
        """Everything needed to rebuild the campaign (and replay any member)."""
        return {
            "smigc_version": __version__,
            "base": self.base.model_dump(mode="json"),
            "dispersions": {d.path: d.to_dict() for d in self.dispersions},
            "n": self.n,
            "seed": self.seed,
            "controllers": list(self.controllers),
            "chunk_size": self.chunk_size,
        }

    @classmethod
    def from_json(cls, data: dict) -> Campaign:
        return cls(
            base=scenario_from_dict(data["base"], source=CAMPAIGN_FILE),
            dispersions=parse_dispersions(data["dispersions"], source=CAMPAIGN_FILE),
            n=int(data["n"]),
            seed=int(data["seed"]),
            controllers=tuple(data["controllers"]),
            chunk_size=int(data["chunk_size"]),
        )

    def identity(self) -> str:
        """Hash of what determines the results (not the chunking): resume must match it."""
        d = self.to_json()
        d.pop("chunk_size")
        d.pop("smigc_version")
        return hashlib.sha256(json.dumps(d, sort_keys=True).encode()).hexdigest()[:16]

    @property
    def n_chunks(self) -> int:
        return math.ceil(self.n / self.chunk_size)

    def chunk_bounds(self, c: int) -> tuple[int, int]:
        return c * self.chunk_size, min((c + 1) * self.chunk_size, self.n)

    def law_name(self, spec: str) -> str:
        """The name the results give the law flown as ``spec``: its ``name``, as ``compare`` does."""
        from smigc.laws.registry import law_class

        return law_class(spec).name

    def member(self, index: int, controller: str | None = None) -> tuple[dict, Scenario | str]:
        """Sampled values and scenario of engagement ``index`` (flown by ``controller``)."""
        if not 0 <= index < self.n:
            raise ValueError(f"--engagement must be in 0..{self.n - 1}, got {index}")
        values, scenario = sample_member(self.base, self.dispersions, self.seed, index)
        if isinstance(scenario, Scenario) and controller is not None and controller != scenario.controller.kind:
            scenario = scenario.with_controller(controller)  # (a copy with the same law would equal it)
        return values, scenario


def check_fits(campaign) -> None:
    """Refuse, up front, a campaign whose results would not fit in memory (``--n``
    named); an envelope grid checks its own in :func:`smigc.studies.envelope.build_grid`."""
    if isinstance(campaign, Campaign):
        laws = len(campaign.controllers)
        check_memory(campaign.n * laws, f"--n {campaign.n:,}" + (f" x {laws} laws" if laws > 1 else ""))


def run_chunk(campaign_json: dict, c: int, out_dir: str, threads: int | None = None) -> tuple[int, int]:
    """Fly chunk ``c`` of a campaign and write it to ``out_dir/chunks`` (atomically).

    Runs on a Dask worker or in-process; returns (chunk, engagements flown).
    """
    if threads is not None:
        import numba

        numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))
    from smigc.studies import batch

    campaign = Campaign.from_json(campaign_json)
    local = _IN_PROCESS.get(out_dir)
    lo, hi = campaign.chunk_bounds(c)
    frames = []
    for law in campaign.controllers:
        rows = [campaign.member(i, law) for i in range(lo, hi)]
        scenarios = [s for _, s in rows if isinstance(s, Scenario)]
        flown = batch.run(scenarios, on_flight=None if local is None else local.flying)
        frames.append(_chunk_frame(campaign, lo, hi, law, rows, flown))
    if local is not None:
        local.flying()  # (a chunk with nothing to fly)
    import pandas as pd  # after the flight: a first chunk's import overlaps the other threads' flights

    frame = pd.concat(frames, ignore_index=True)
    write_chunk(frame, chunk_path(Path(out_dir), c), chunk_identity(campaign, c))
    if local is not None:
        local.frames[c] = frame
    return c, hi - lo


class _Local:
    """What the chunks of an in-process campaign share with :func:`execute` (see ``_IN_PROCESS``)."""

    def __init__(self) -> None:
        self.frames: dict[int, object] = {}
        self._started = 0
        self._cond = threading.Condition()

    def flying(self) -> None:
        """A chunk's first compiled flight begins (or the chunk had nothing to fly)."""
        with self._cond:
            self._started += 1
            self._cond.notify_all()

    def wait_flying(self, count: int, timeout: float) -> None:
        """Until ``count`` chunks are flying (at most ``timeout`` seconds)."""
        with self._cond:
            self._cond.wait_for(lambda: self._started >= count, timeout)


_IN_PROCESS: dict[str, _Local] = {}
"""The campaigns flying in this process's threads, by output folder. Their chunk frames
(chunk -> frame) go to :func:`aggregate` instead of being read back from their files (the
100 files of --n 10000: 0.25 s), and the threads say when their flights begin, so that this
thread's own work (importing the figures) waits until they no longer need the GIL to pack.
Only :func:`execute`'s in-process path registers a folder: a Dask worker keeps nothing, and
the files stay the record (resume reads them)."""


def in_process_campaigns() -> tuple[str, ...]:
    """The output folders of the in-process campaigns running now (empty when none is)."""
    return tuple(_IN_PROCESS)


def held_frames(out) -> dict:
    """The chunk frames an in-process campaign into ``out`` holds in memory for its aggregation
    (chunk -> DataFrame; empty when none)."""
    local = _IN_PROCESS.get(str(out))
    return dict(local.frames) if local is not None else {}


def _chunk_frame(campaign, lo, hi, law, rows, flown):
    import pandas as pd

    from smigc.engine.metrics import METRIC_NAMES
    from smigc.result import refine_stop, status_from_code

    n = hi - lo
    records: dict[str, list] = {
        "engagement": list(range(lo, hi)),
        "seed": [engagement_seed(campaign.seed, i) for i in range(lo, hi)],
        "controller": [campaign.law_name(law)] * n,
    }
    for d in campaign.dispersions:
        records[d.path] = [values[d.path] for values, _ in rows]
    geometry = [s.initial_geometry() if isinstance(s, Scenario) else (math.nan,) * 3 for _, s in rows]
    records["initial_range_m"] = [g[0] for g in geometry]
    records["initial_los_bearing_deg"] = [g[1] for g in geometry]
    records["initial_los_elevation_deg"] = [g[2] for g in geometry]
    records["initial_chaser_heading_deg"] = [
        s.chaser.heading_deg if isinstance(s, Scenario) else math.nan for _, s in rows
    ]
    status, message = [], []
    metrics = {name: [] for name in METRIC_NAMES}
    j = 0
    for _, s in rows:
        if not isinstance(s, Scenario):
            status.append("invalid_sample")
            message.append(s)
            for name in METRIC_NAMES:
                metrics[name].append(math.nan)
            continue
        member = {name: float(flown.metrics[name][j]) for name in METRIC_NAMES}
        if j in flown.errors:
            status.append("untrimmable")
            message.append(flown.messages[j])
        else:
            st = status_from_code(flown.status[j])
            status.append(st.label)
            message.append(refine_stop(st, flown.messages[j], member, s))
        for name in METRIC_NAMES:
            metrics[name].append(member[name])
        j += 1
    records["status"] = status
    records["message"] = message
    records.update(metrics)
    return pd.DataFrame(records)


def execute(
    campaign: Campaign,
    out: Path,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    resume: bool = False,
    progress: bool = False,
    report=None,
    chunk_fn=None,
    finish=None,
    threads: int | None = None,
) -> dict:
    """Run (or resume) a campaign into ``out`` and aggregate it; returns the summary.

    ``workers=None`` (the default) or ``0`` flies the chunks in this process, one chunk per
    thread and one thread per core (:func:`in_process_threads`); ``workers >= 1`` starts a
    local Dask cluster with that many processes; ``scheduler`` uses an existing cluster.
    ``threads`` sets how many chunks fly at once in this process (default: one per core).
    ``report`` (a callable taking one line) hears what a resume found: nothing left to fly,
    or how many chunks remain.

    Other chunked studies (:mod:`smigc.studies.envelope`) reuse this machinery: ``campaign`` is then
    any object with :class:`Campaign`'s ``n``, ``controllers``, ``chunk_size``, ``n_chunks``,
    ``chunk_bounds``, ``to_json``, ``from_json`` and ``identity``; ``chunk_fn(spec, c, out,
    threads)`` (a module-level function, so that Dask can ship it) flies and writes chunk
    ``c``, and ``finish(campaign, out, wall_time_s=...)`` aggregates the chunks and gives
    what this returns (default: :func:`run_chunk` and :func:`aggregate`).
    """
    if threads is not None and threads < 1:
        raise ValueError(f"threads must be >= 1, got {threads}")
    chunk_fn = run_chunk if chunk_fn is None else chunk_fn
    finish = aggregate if finish is None else finish
    check_fits(campaign)
    if resume and not out.is_dir():
        raise ValueError(f"--resume: {out} holds no campaign to resume ({CAMPAIGN_FILE} missing)")
    out.mkdir(parents=True, exist_ok=True)
    with folder_lock(out):
        return _execute(campaign, out, workers, scheduler, resume, progress, report, chunk_fn, finish, threads)


def _execute(campaign, out, workers, scheduler, resume, progress, report, chunk_fn, finish, threads) -> dict:
    """:func:`execute` once the folder is locked."""
    done = prepare(campaign, out, resume=resume, report=report)
    todo = [c for c in range(campaign.n_chunks) if c not in done]
    if resume and report is not None and todo:
        report(f"--resume: {len(done)} of {campaign.n_chunks} chunks already done; flying the other {len(todo)}")
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=campaign.n * len(campaign.controllers), unit="eng", desc="engagements", smoothing=0.1)
        bar.update(
            sum(campaign.chunk_bounds(c)[1] - campaign.chunk_bounds(c)[0] for c in done) * len(campaign.controllers)
        )
    start = time.perf_counter()
    spec = campaign.to_json()
    local = None
    if todo and not workers and scheduler is None and chunk_fn is run_chunk:
        local = _IN_PROCESS[str(out)] = _Local()
    try:
        try:
            if todo and not workers and scheduler is None:
                meanwhile = _import_figures if finish is aggregate else None
                _run_in_process(spec, todo, out, bar, len(campaign.controllers), chunk_fn, threads, meanwhile, local)
            elif todo:
                _run_dask(spec, todo, out, workers, scheduler, bar, len(campaign.controllers), chunk_fn)
        finally:
            if bar is not None:
                bar.close()
        wall = time.perf_counter() - start
        result = finish(campaign, out, wall_time_s=wall)
    finally:
        if local is not None:
            _IN_PROCESS.pop(str(out), None)
    if resume and report is not None and not todo:
        rewritten = "; summary.json, results.parquet and the figures were written again" if finish is aggregate else ""
        report(
            f"--resume: nothing to do: all {campaign.n_chunks} chunks of this campaign were already in "
            f"{out / CHUNK_DIR}{rewritten}"
        )
    return result


def in_process_threads() -> int:
    """Chunks flown at once in this process: numba's thread count (``NUMBA_NUM_THREADS``,
    by default one per core)."""
    import numba

    return max(1, int(numba.config.NUMBA_NUM_THREADS))


def _import_figures() -> None:
    """Import matplotlib for :func:`aggregate` (0.3 s), while the chunks fly instead of after."""
    with contextlib.suppress(ImportError):  # aggregate says so
        import smigc.outputs.mc_plots  # noqa: F401


def _run_in_process(
    spec, todo, out, bar, laws, chunk_fn, threads: int | None = None, meanwhile=None, local: _Local | None = None
) -> None:
    """Fly ``todo`` on a pool of threads in this process, one whole chunk per thread.

    The kernel releases the GIL, so ``threads`` chunks fly at once and one chunk's Python
    work (sampling, packing, the Parquet write) overlaps the others' flights; no worker
    processes start and nothing is imported or loaded twice. Each chunk flies on one numba
    thread, except the last ``threads`` chunks to start, which take all of them (a core
    whose last chunk finished helps the others finish theirs instead of idling).
    ``meanwhile`` (a callable) runs on this thread once the chunks are under way (once
    ``local`` heard every thread's first flight begin: before that the threads pack and need
    the GIL, and an import here would hold them back, 0.1 s for the first chunks).
    """
    import itertools
    from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait

    threads = in_process_threads() if threads is None else max(1, threads)
    if threads == 1 or len(todo) == 1:
        for c in todo:
            _, count = chunk_fn(spec, c, str(out), threads)
            if bar is not None:
                bar.update(count * laws)
        return
    from smigc import engine

    engine.kernel()  # load the loops here: two threads loading one at once race in numba's disable_compile
    engine.rows_kernel()
    started = itertools.count()  # next() on a count is atomic under the GIL
    final_wave = len(todo) - threads

    def fly(c: int):
        return chunk_fn(spec, c, str(out), threads if next(started) >= final_wave else 1)

    pool = ThreadPoolExecutor(max_workers=threads, thread_name_prefix="smigc-chunk")
    try:
        pending = {pool.submit(fly, c) for c in todo}
        if meanwhile is not None:
            if local is not None:
                local.wait_flying(min(threads, len(todo)), timeout=2.0)
            meanwhile()
        while pending:
            finished, pending = wait(pending, return_when=FIRST_COMPLETED)
            for fut in finished:
                _, count = fut.result()
                if bar is not None:
                    bar.update(count * laws)
    finally:
        # On an error or Ctrl-C the chunks not started are dropped; those in flight finish
        # (a compiled flight cannot be interrupted: at most one chunk's time) and are
        # written whole before this returns, so nothing writes to ``out`` afterwards.
        pool.shutdown(wait=True, cancel_futures=True)


WINDOW_PER_THREAD = 4


WINDOW_MIN = 16
"""Chunks submitted to Dask at once: this many per worker thread (at least WINDOW_MIN)."""


def dask_client(workers: int | None, scheduler: str | None):
    """A Dask client: of the scheduler at ``scheduler``, else of a local cluster of ``workers``
    processes (all cores when 0 or None), one thread each, started with Ctrl-C ignored.

    Returns ``(client, cluster, threads)``: ``cluster`` is None for a scheduler of the user's
    own, ``threads`` the numba threads a task should use (1 locally; None: the worker's own).
    """
    import dask
    from dask.distributed import Client, LocalCluster

    if scheduler is not None:
        return Client(scheduler, timeout="20s"), None, None
    n = workers or os.cpu_count() or 1
    with (
        dask.config.set({"distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": DASK_MALLOC_TRIM_THRESHOLD}),
        _workers_ignore_ctrl_c(),
    ):
        cluster = LocalCluster(
            n_workers=n,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            env={"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"},
        )
    return Client(cluster), cluster, 1


def close_dask(client, cluster, interrupted: bool = False) -> None:
    """Close what :func:`dask_client` opened; after Ctrl-C, quietly (Dask's shutdown warnings
    say nothing the user needs)."""
    if interrupted:
        quiet_dask()
        if cluster is not None:
            with contextlib.suppress(Exception):
                client.run(quiet_dask, wait=True)
    client.close()
    if cluster is not None:
        cluster.close()


def _run_dask(spec, todo, out, workers, scheduler, bar, laws, chunk_fn=None):
    chunk_fn = run_chunk if chunk_fn is None else chunk_fn
    from dask.distributed import as_completed

    client, cluster, threads = dask_client(workers, scheduler)
    interrupted = False
    try:
        # A bounded window of chunks in flight, refilled as they finish: the scheduler never
        # holds the whole campaign (10^5+ chunks), and a chunk's result is only its count.
        pending = iter(todo)
        window = max(WINDOW_MIN, WINDOW_PER_THREAD * max(1, sum(client.nthreads().values())))

        def submit(c):
            return client.submit(
                chunk_fn, spec, c, str(out.resolve()), threads, key=f"smigc-chunk-{c}", retries=3, pure=False
            )

        running = as_completed([submit(c) for c in itertools.islice(pending, window)])
        for fut in running:
            _, count = fut.result()
            if bar is not None:
                bar.update(count * laws)
            nxt = next(pending, None)
            if nxt is not None:
                running.add(submit(nxt))
    except KeyboardInterrupt:
        # Cancelling the chunks under way makes Dask log CancelledError warnings here and in
        # our own worker processes while it shuts down; the caller's message says what
        # happened and how to resume. (Workers of a cluster of the user's own are left alone.)
        interrupted = True
        raise
    finally:
        close_dask(client, cluster, interrupted)


@contextlib.contextmanager
def _workers_ignore_ctrl_c():
    """Start worker processes with SIGINT ignored (they inherit it): Ctrl-C in a terminal
    reaches the whole process group, and only this process should answer it (by closing
    the cluster), not every worker with a traceback."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def quiet_dask() -> None:
    """Silence Dask's (and its event loop's) logging for the rest of this process."""
    import logging

    for name in ("distributed", "tornado", "asyncio"):
        logger = logging.getLogger(name)
        logger.setLevel(logging.CRITICAL + 1)
        for handler in logger.handlers:
            handler.setLevel(logging.CRITICAL + 1)


PERCENTILES = (5, 25, 50, 75, 95)


NOT_FLOWN_STATUSES = ("invalid_sample", "untrimmable")


SETTLING = ("los_below_5deg_after_s", "los_below_1deg_after_s", "range_within_10m_after_s")


PEAKS = ("peak_alpha_deg", "peak_abs_beta_deg", "peak_load_factor_g")


def summarize(frame) -> dict:
    """Campaign statistics of one law: rates, percentiles, departures by reason."""
    n = len(frame)
    completed = frame["status"] == "completed"
    conv5 = completed & frame["los_below_5deg_after_s"].notna()
    conv1 = completed & frame["los_below_1deg_after_s"].notna()
    flown = ~frame["status"].isin(NOT_FLOWN_STATUSES)
    out = {
        "engagements": n,
        "completed": int(completed.sum()),
        "convergence_rate": float(conv1.mean()) if n else math.nan,
        "convergence_rate_5deg": float(conv5.mean()) if n else math.nan,
        "percentiles": list(PERCENTILES),
        "percentiles_over": "completed engagements in which the condition settled (peaks: all completed)",
        "settling_rule": SETTLING_RULE,
    }
    for name in SETTLING + PEAKS:
        values = frame.loc[completed, name].dropna().to_numpy()
        out[name] = (
            {f"p{p}": float(v) for p, v in zip(PERCENTILES, np.percentile(values, PERCENTILES), strict=True)}
            if len(values)
            else {f"p{p}": None for p in PERCENTILES}
        )
    out["departures_by_reason"] = {k: int(v) for k, v in frame.loc[~completed & flown, "status"].value_counts().items()}
    out["not_flown_by_reason"] = {k: int(v) for k, v in frame.loc[~flown, "status"].value_counts().items()}
    return out


INTENSITY_ORDER = ("none", "light", "moderate", "severe", "explicit")
"""How ``by_turbulence_intensity`` orders its keys (``explicit``: ``sigma_mps`` and ``length_m``
given instead of an intensity; ``none``: ``model = "none"``)."""


def turbulence_intensities(campaign: Campaign, frame):
    """Each engagement's turbulence intensity label, or None when the campaign has no turbulence.

    A campaign has turbulence when its base scenario has a ``[turbulence]`` section or it
    disperses a ``turbulence.*`` field. The label comes from the sampled value when
    ``turbulence.intensity`` (or ``.model``, ``.sigma_mps``) is dispersed, else from the base
    scenario: ``light``/``moderate``/``severe`` (``light`` when neither an intensity nor σ is
    given, as the engine reads it), ``explicit`` for an explicit σ and L, ``none`` for
    ``model = "none"``.

    Parameters
    ----------
    campaign
        The campaign (its base scenario and dispersions).
    frame
        The engagements, with a column per dispersed path.

    Returns
    -------
    pandas.Series or None
        One label per row of ``frame``.
    """
    import pandas as pd

    base = campaign.base.turbulence
    paths = {d.path for d in campaign.dispersions}
    if base is None and not any(p.startswith("turbulence.") for p in paths):
        return None

    def column(path, default):
        if path in paths:
            return frame[path].reset_index(drop=True)
        return pd.Series([default] * len(frame))

    intensity = column("turbulence.intensity", None if base is None else base.intensity)
    model = column("turbulence.model", "dryden" if base is None else base.model)
    sigma = column("turbulence.sigma_mps", None if base is None else base.sigma_mps)
    labels = []
    for i, m, s in zip(intensity, model, sigma, strict=True):
        if m == "none":
            labels.append("none")
        elif s is not None and s == s:
            labels.append("explicit")
        else:
            labels.append(i if isinstance(i, str) else "light")
    return pd.Series(labels, index=frame.index)


def summarize_by_intensity(campaign: Campaign, frame) -> dict | None:
    """Per law, :func:`summarize` of the engagements of each turbulence intensity (see
    :func:`turbulence_intensities`), ordered none, light, moderate, severe, explicit; None
    when the campaign has no turbulence."""
    labels = turbulence_intensities(campaign, frame)
    if labels is None:
        return None
    present = set(labels)
    order = [k for k in INTENSITY_ORDER if k in present] + sorted(present - set(INTENSITY_ORDER))
    out = {}
    for law in map(campaign.law_name, campaign.controllers):
        mine = frame["controller"] == law
        out[law] = {k: summarize(frame[mine & (labels == k)]) for k in order}
    return out


def read_chunks(campaign, out: Path) -> list:
    """Every chunk's frame, in order: those this process flew from memory, the others read
    from their files and checked (:func:`read_chunk`; ``ValueError`` naming a missing or
    wrong file). Files that are no chunk of the campaign are not read."""
    held = _IN_PROCESS[str(out)].frames if str(out) in _IN_PROCESS else {}
    frames = []
    for c in range(campaign.n_chunks):
        if c in held:
            frames.append(held[c])
            continue
        path = chunk_path(out, c)
        if not path.is_file():
            raise ValueError(f"{path} is missing; fly it with --resume")
        frames.append(read_chunk(path, campaign, c))
    return frames


def aggregate(campaign: Campaign, out: Path, *, wall_time_s: float | None = None) -> dict:
    """Concatenate the chunks into results.parquet, write summary.json and the figures."""
    import pandas as pd

    from smigc.outputs.mc_plots import write_campaign_figures

    frames = read_chunks(campaign, out)
    frame = pd.concat(frames, ignore_index=True)
    frame = frame.sort_values(["controller", "engagement"], kind="stable").reset_index(drop=True)
    with atomic.replacing(out / RESULTS_FILE) as tmp:
        frame.to_parquet(tmp, index=False)
    summary = {
        "engagements": campaign.n,
        "seed": campaign.seed,
        "controllers": list(campaign.controllers),
        "dispersions": {d.path: d.to_dict() for d in campaign.dispersions},
        "wall_time_s": wall_time_s,
        "smigc_version": __version__,
        "by_controller": {
            law: summarize(frame[frame["controller"] == law]) for law in map(campaign.law_name, campaign.controllers)
        },
    }
    by_intensity = summarize_by_intensity(campaign, frame)
    if by_intensity is not None:
        summary["by_turbulence_intensity"] = by_intensity
    from smigc.result import jsonable

    atomic.write_text(out / SUMMARY_FILE, json.dumps(jsonable(summary), indent=2) + "\n")
    write_campaign_figures(frame, out)
    return summary
