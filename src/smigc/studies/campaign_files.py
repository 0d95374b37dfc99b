"""A campaign's files: the TOML that specifies it, its folder on disk, the chunks that identify
themselves, the lock, and whether its results fit in memory.

Each chunk carries its identity in its Parquet metadata (the campaign's fingerprint, its
engagement range, the seed, the laws); :func:`prepare` checks every chunk on resume and flies
again any that is unreadable or not the chunk its name says. Every file is written whole or not
at all (:mod:`smigc.outputs.atomic`); :func:`folder_lock` keeps a second campaign out of a folder
in use.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
from pathlib import Path

from smigc.outputs import atomic
from smigc.scenario import Scenario, read_toml, scenario_from_dict
from smigc.studies.dispersions import Dispersion, check_against, parse_dispersions

CAMPAIGN_FILE = "campaign.json"


RESULTS_FILE = "results.parquet"


SUMMARY_FILE = "summary.json"


CHUNK_DIR = "chunks"


LOCK_FILE = ".smigc.lock"
"""Held (``flock``) by the process running a campaign in the folder: a second one is refused."""


CHUNK_META_KEY = b"smigc.chunk"
"""Key of a chunk's identity (:func:`chunk_identity`, JSON) in its Parquet key-value metadata."""


_CHUNK_NAME = re.compile(r"chunk-(\d+)\.parquet")


ROW_BYTES = 2500
"""Memory one engagement of one law costs a campaign at its peak, bytes (see
:func:`check_fits`): its row of the results (~40 columns, three of text) held in its chunk's
frame, in the concatenation, the sorted copy and Arrow's table while results.parquet is
written. Measured: :func:`smigc.studies.montecarlo.aggregate`'s peak RSS over 100,000 and 300,000 rows of
paper-dispersed (11 dispersed columns) grows by 1.6 kB a row; 2.5 kB leaves room for ~25 more
dispersed columns (~32 bytes a row each)."""


SPARE_FRACTION = 0.8
"""Of the memory available, what a campaign may plan to use (the rest: the process itself,
numba's loops, the figures)."""


def available_memory_bytes() -> int | None:
    """Memory this process can still take, bytes: the system's available memory (Linux's
    ``MemAvailable``, else the free pages of ``os.sysconf``), less any ``ulimit -v``
    (RLIMIT_AS) or cgroup (``memory.max``) headroom that is smaller; None when unknown."""
    candidates = []
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    candidates.append(int(line.split()[1]) * 1024)
    except (OSError, ValueError, IndexError):
        pass
    if not candidates:
        with contextlib.suppress(ValueError, OSError, AttributeError):
            candidates.append(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    with contextlib.suppress(ImportError, ValueError, OSError):
        import resource

        soft = resource.getrlimit(resource.RLIMIT_AS)[0]
        if soft != resource.RLIM_INFINITY:
            with open("/proc/self/statm") as fh:
                used = int(fh.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
            candidates.append(max(0, soft - used))
    with contextlib.suppress(OSError, ValueError, IndexError):
        group = Path("/proc/self/cgroup").read_text().strip().splitlines()[0].split(":", 2)[2]
        folder = Path("/sys/fs/cgroup") / group.lstrip("/")
        limit = (folder / "memory.max").read_text().strip()
        if limit != "max":
            candidates.append(max(0, int(limit) - int((folder / "memory.current").read_text())))
    return min(candidates) if candidates else None


def check_memory(rows: int, what: str, row_bytes: int = ROW_BYTES) -> None:
    """``ValueError`` starting with ``what`` when ``rows`` result rows would not fit in the
    memory available (:func:`available_memory_bytes`, :data:`SPARE_FRACTION` of it)."""
    available = available_memory_bytes()
    if available is None:
        return
    budget = SPARE_FRACTION * available
    need = rows * row_bytes
    if need > budget:
        raise ValueError(
            f"{what}: {rows:,} result rows need about {_gigabytes(need)} of memory, more than the "
            f"{_gigabytes(budget)} this run can use ({_gigabytes(available)} available); at most "
            f"about {int(budget // row_bytes):,} rows fit"
        )


def _gigabytes(n: float) -> str:
    return f"{n / 1e9:.3g} GB"


def load_campaign_spec(spec: str | Path) -> tuple[Scenario, tuple[Dispersion, ...]]:
    """A scenario TOML with an optional ``[dispersions]`` table, or a preset."""
    base, dispersions, _ = read_campaign_spec(spec)
    return base, dispersions


SCENARIO_SECTIONS = ("chaser", "target", "controller", "range_keeper", "simulation", "geometry", "model", "sensors")


STUDY_SECTIONS = ("tune",)
"""Tables of a campaign file that belong to a study (``smigc tune``), not to the scenario."""


def read_campaign_spec(
    spec: str | Path, *, sections: dict | None = None
) -> tuple[Scenario, tuple[Dispersion, ...], list[str]]:
    """Like :func:`load_campaign_spec`, plus notes and warnings for the user (one line each).

    A study's own tables (:data:`STUDY_SECTIONS`: ``[tune]``) are not the scenario's and are set
    aside; ``sections``, when given, maps their names to ``{}`` and is filled with them.

    Returns
    -------
    base, dispersions, notes
        ``notes`` says what a file that holds only ``[dispersions]`` inherits, and warns
        about a dispersed ``target.maneuver.kind`` whose turn/weave would fly straight
        (turn rate 0 and not dispersed).
    """
    data, source, name = read_toml(spec)
    for key in STUDY_SECTIONS:
        table = data.pop(key, {})
        if sections is not None and key in sections:
            sections[key] = table
    table = data.pop("dispersions", {})
    base = scenario_from_dict(data, source=source, name=name)
    dispersions = parse_dispersions(table, source=source)
    check_against(base, dispersions, source=source)
    return base, dispersions, campaign_notes(base, dispersions, data, source)


def campaign_notes(base: Scenario, dispersions: tuple[Dispersion, ...], data: dict, source: str) -> list[str]:
    """Notes on what a campaign file leaves implicit (see :func:`read_campaign_spec`).

    Parameters
    ----------
    base
        The validated nominal scenario.
    dispersions
        Its dispersions.
    data
        The file's tables other than ``[dispersions]``, as parsed.
    source
        The file name (or preset) for the messages.
    """
    notes = []
    if not any(key in data for key in SCENARIO_SECTIONS):
        c, t = base.chaser, base.target
        sim = base.simulation
        north, east, alt = base.target_position_m()
        notes.append(
            f"note: {source} holds no scenario section, only dispersions: every other value is the paper "
            f"scenario's (`smigc run paper`): chaser at north {c.north_m:g} m, east {c.east_m:g} m, "
            f"{c.altitude_m:g} m, {c.speed_mps:g} m/s, heading {c.heading_deg:g} deg; target at north {north:g} m, "
            f"east {east:g} m, {alt:g} m, {t.speed_mps:g} m/s, {t.maneuver.kind}; {base.controller.kind}; "
            f"{sim.duration_s:g} s at {sim.step_s:g} s steps"
        )
    paths = {d.path: d for d in dispersions}
    kind = paths.get("target.maneuver.kind")
    if kind is not None and "target.maneuver.turn_rate_dps" not in paths and base.target.maneuver.turn_rate_dps == 0.0:
        moving = [k for k in kind.args if k in ("turn", "weave")]
        if moving:
            notes.append(
                f"warning: {source}: dispersions.target.maneuver.kind draws {' and '.join(moving)}, but "
                "target.maneuver.turn_rate_dps is 0 and not dispersed: those targets fly straight; set "
                "[target.maneuver] turn_rate_dps or disperse it"
            )
    return notes


def chunk_path(out: Path, c: int) -> Path:
    """Where chunk ``c`` of the campaign in ``out`` lies."""
    return out / CHUNK_DIR / f"chunk-{c:06d}.parquet"


def chunk_identity(campaign, c: int) -> dict:
    """What identifies chunk ``c`` of ``campaign`` (a :class:`Campaign` or an envelope grid):
    the campaign's fingerprint (:meth:`Campaign.identity`), the chunk, its engagements
    ``first`` to ``stop - 1``, the seed, the laws and the rows it holds. Written into the
    chunk's Parquet metadata and checked before a chunk on disk is used (:func:`check_chunk`)."""
    lo, hi = campaign.chunk_bounds(c)
    return {
        "campaign": campaign.identity(),
        "chunk": c,
        "first": lo,
        "stop": hi,
        "seed": getattr(campaign, "seed", None),
        "controllers": list(campaign.controllers),
        "rows": (hi - lo) * len(campaign.controllers),
    }


def write_chunk(frame, path: Path, identity: dict) -> None:
    """Write a chunk's frame to ``path`` whole (:mod:`smigc.outputs.atomic`), its ``identity`` in the
    Parquet metadata and a checksum on every page (so that a damaged page is caught)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.Table.from_pandas(frame, preserve_index=False)
    meta = {**(table.schema.metadata or {}), CHUNK_META_KEY: json.dumps(identity, sort_keys=True).encode()}
    with atomic.replacing(path) as tmp:
        pq.write_table(table.replace_schema_metadata(meta), tmp, write_page_checksum=True)


def read_chunk(path: Path, campaign, c: int):
    """Chunk ``c`` of ``campaign`` from ``path`` as a DataFrame, or ``ValueError`` saying, in one
    line naming the file, why that file is not it: unreadable (truncated, empty, a damaged
    page), without an identity, or another chunk's or another campaign's."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    try:
        table = pq.read_table(path, page_checksum_verification=True)
    except (OSError, ValueError, pa.ArrowException) as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise ValueError(f"{path} is not a readable Parquet file ({first})") from None
    raw = (table.schema.metadata or {}).get(CHUNK_META_KEY)
    try:
        found = json.loads(raw) if raw is not None else None
    except ValueError:
        found = None
    if not isinstance(found, dict):
        raise ValueError(f"{path} carries no chunk identity (not written by this version of smigc)")
    want = chunk_identity(campaign, c)
    if found.get("campaign") != want["campaign"]:
        raise ValueError(
            f"{path} belongs to another campaign (fingerprint {found.get('campaign')}, not {want['campaign']})"
        )
    if found != want:
        raise ValueError(
            f"{path} holds chunk {found.get('chunk')} (engagements {found.get('first')} to "
            f"{_last(found.get('stop'))}), not chunk {c} (engagements {want['first']} to {want['stop'] - 1})"
        )
    if table.num_rows != want["rows"]:
        raise ValueError(f"{path} holds {table.num_rows} rows, not {want['rows']}")
    return table.to_pandas()


def _last(stop) -> object:
    return stop - 1 if isinstance(stop, int) else "?"


def check_chunk(path: Path, campaign, c: int) -> str | None:
    """None when ``path`` is chunk ``c`` of ``campaign``, whole; else why not (one line)."""
    try:
        read_chunk(path, campaign, c)
    except ValueError as exc:
        return str(exc)
    return None


@contextlib.contextmanager
def folder_lock(out: Path):
    """Hold ``out``'s :data:`LOCK_FILE` for a campaign's lifetime (``fcntl.flock``, released
    when the process ends, however it ends); ``ValueError`` when another process holds it."""
    try:
        import fcntl
    except ImportError:  # (not on Windows: no lock)
        yield
        return
    fd = os.open(out / LOCK_FILE, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise ValueError(
                f"--out {out} is in use: another campaign is running into it (it holds {out / LOCK_FILE}); "
                "wait for it to end, or choose another folder"
            ) from None
        yield
    finally:
        os.close(fd)


_NOT_IDENTITY = ("chunk_size", "smigc_version")


def what_differs(old: dict, new: dict, most: int = 3) -> str:
    """The settings two campaigns' ``to_json`` differ in, as ``path was X, now Y`` (the first ``most``)."""
    from smigc.config_base import show_value

    found: list[str] = []

    def walk(a, b, path: str) -> None:
        if isinstance(a, dict) and isinstance(b, dict):
            for key in [*a, *(k for k in b if k not in a)]:
                if not path and key in _NOT_IDENTITY:
                    continue
                walk(a.get(key, "(not set)"), b.get(key, "(not set)"), f"{path}.{key}" if path else str(key))
        elif a != b:
            found.append(f"{path} was {show_value(a)}, now {show_value(b)}")

    walk(old, new, "")
    if not found:
        return "the scenario, dispersions, n, seed or laws differ"
    more = f" (and {len(found) - most} more)" if len(found) > most else ""
    return "; ".join(found[:most]) + more


def prepare(campaign, out: Path, *, resume: bool, report=None) -> set[int]:
    """Create (or check, on resume) the campaign folder; returns the chunks already done.

    Call it holding the folder's lock (:func:`folder_lock`). On resume every chunk file is
    read and checked (:func:`read_chunk`): one that is unreadable, or is not the chunk its
    name says of this campaign, is flown again, and ``report`` (a callable taking one line)
    hears which and why; a file whose name is no chunk of this campaign (``chunk-000031``
    of a 30-chunk campaign) is left alone and ignored, with a line saying so. A missing,
    empty or unreadable ``campaign.json`` does not block a fresh run, nor a resume of chunks
    that identify themselves as this campaign's.
    """
    chunks = out / CHUNK_DIR
    meta = out / CAMPAIGN_FILE
    say = report if report is not None else (lambda line: None)
    stored = _stored_campaign(meta)
    if resume:
        if stored is None:
            if not _chunk_files(chunks):
                raise ValueError(f"--resume: {out} holds no campaign to resume ({CAMPAIGN_FILE} missing)")
            say(f"--resume: {meta} is missing or unreadable; the chunks are checked against this campaign")
        else:
            try:
                old = type(campaign).from_json(stored)
            except (KeyError, ValueError, TypeError):
                raise ValueError(f"--resume: {out} holds a different kind of run") from None
            if old.identity() != campaign.identity():
                raise ValueError(
                    f"--resume: {out} holds a different campaign: {what_differs(old.to_json(), campaign.to_json())}"
                )
            if old.chunk_size != campaign.chunk_size:
                raise ValueError(
                    f"--resume: chunk size must stay {old.chunk_size} (was changed to {campaign.chunk_size})"
                )
    elif stored is not None or (chunks.exists() and any(chunks.iterdir())):
        raise ValueError(f"--out {out} already holds a campaign: pass --resume, or choose another folder")
    chunks.mkdir(parents=True, exist_ok=True)
    for folder in (out, chunks):
        atomic.remove_temporaries(folder)
    for tmp in chunks.glob("*.tmp"):  # (what smigc 0.5.2 and earlier left)
        tmp.unlink()
    atomic.write_text(meta, json.dumps(campaign.to_json(), indent=2) + "\n")
    done = set()
    for path in _chunk_files(chunks):
        match = _CHUNK_NAME.fullmatch(path.name)
        c = int(match.group(1)) if match else -1
        if not 0 <= c < campaign.n_chunks or path != chunk_path(out, c):
            say(
                f"warning: ignoring {path}: no chunk of this campaign has that name "
                f"(chunk-000000 to chunk-{campaign.n_chunks - 1:06d})"
            )
            continue
        reason = check_chunk(path, campaign, c)
        if reason is None:
            done.add(c)
        else:
            say(f"--resume: {reason}: flying chunk {c} again")
    return done


def _stored_campaign(meta: Path) -> dict | None:
    """The content of ``campaign.json``, or None when it is missing, empty or not JSON (a
    write cut short by smigc 0.5.2 and earlier, which did not write it atomically)."""
    try:
        data = json.loads(meta.read_text())
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def _chunk_files(chunks: Path) -> list[Path]:
    return sorted(chunks.glob("chunk-*.parquet")) if chunks.is_dir() else []
