"""Read a folder written by ``smigc run``, ``compare``, ``replay`` or ``montecarlo`` from its files.

Only the files are read (``history.csv``, ``summary.json``, ``metrics.md``,
``results.parquet``), never the code that wrote them, so an output can be made from any
folder on disk. A compare folder (a ``summary.json`` or ``metrics.md`` beside the laws'
subfolders) has its laws discovered from the subfolders that hold a ``history.csv``; the
laws' names come from their ``summary.json``.

Folder kinds (:attr:`RunFolder.kind`): ``"run"`` (one flight, also what ``replay`` writes),
``"compare"`` (one flight per law), ``"campaign"`` (a Monte Carlo campaign) and
``"envelope"`` (a capture-region map of ``smigc envelope``: ``envelope.parquet`` and its
``summary.json``). Writers dispatch on the kind.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

HISTORY_FILE = "history.csv"
SUMMARY_FILE = "summary.json"
METRICS_FILE = "metrics.md"
RESULTS_FILE = "results.parquet"
ENVELOPE_FILE = "envelope.parquet"
TRIALS_FILE = "trials.parquet"
"""A study's trials (``smigc tune``: ``"tune"`` folders; ``smigc falsify``: ``"falsify"``)."""
ENVELOPE_COLUMNS = ("cell", "controller", "status", "reason", "capture_time_s", "peak_alpha_deg", "peak_load_factor_g")
"""Columns of ``envelope.parquet`` the outputs read (plus one per axis, named by its path)."""
ENVELOPE_SUMMARY_KEYS = ("axes", "capture_criterion", "by_controller")

LAW_TITLES = {"smigc": "SMIGC", "ppg-di": "PPG/DI"}

POSITION_COLUMNS = ("time_s", "north_m", "east_m", "altitude_m", "target_north_m", "target_east_m", "target_altitude_m")


_UNSAFE_CHARS = re.compile(r"[^\w.+\- ]+")
_DOT_RUNS = re.compile(r"\.{2,}")
_FILLER_RUNS = re.compile(r"_{2,}")
FOLDER_NAME_CHARS = 80
"""Longest name :func:`safe_folder_name` returns (a file system takes 255 bytes a component)."""


def safe_folder_name(name: str, fallback: str = "unnamed") -> str:
    """One path component made from a scenario's or a law's ``name``, to build default outputs from.

    A name is the user's text, not a path: ``"../../x"``, ``"/tmp/x"`` or ``"a/b"`` must not
    lead a default output out of ``out/`` (or out of the folder named with ``--out``). Letters,
    digits, ``_ . + -`` and spaces are kept, so a readable name (``paper``, ``lead-pursuit``,
    ``My run 2``) is unchanged; any other run of characters, and any run of dots, becomes one
    ``_``; leading and trailing dots, spaces and ``_`` go (no hidden file, no ``..``), and the
    result is cut to :data:`FOLDER_NAME_CHARS`. ``fallback`` stands for a name with nothing left.
    """
    text = _DOT_RUNS.sub("_", _UNSAFE_CHARS.sub("_", str(name)))
    text = _FILLER_RUNS.sub("_", text).strip(" ._")[:FOLDER_NAME_CHARS].rstrip(" ._")
    return text or fallback


def law_title(law: str) -> str:
    """Display name of a law (``"ppg-di"`` -> ``"PPG/DI"``; unknown laws keep their name)."""
    return LAW_TITLES.get(law, law)


@dataclass(frozen=True)
class Flight:
    """One law's flight: its history columns (SI and degrees) and its summary.

    Attributes
    ----------
    law : str
        The law's identifier (``summary.json``'s ``controller``, else the folder's name).
    columns : dict of str to numpy.ndarray
        ``history.csv`` by column, one value per recorded step.
    summary : dict
        ``summary.json`` of this flight (status, message, metrics, scenario...).
    path : pathlib.Path
        The folder the flight was read from.
    """

    law: str
    columns: dict[str, np.ndarray]
    summary: dict
    path: Path

    @property
    def title(self) -> str:
        """Display name of the law."""
        return law_title(self.law)

    @property
    def time_s(self) -> np.ndarray:
        """Time of each row, s."""
        return self.columns["time_s"]

    @property
    def status(self) -> str:
        """Status label (``"completed"``, ``"alpha_out_of_tables"``...)."""
        return str(self.summary.get("status", "unknown"))

    @property
    def message(self) -> str:
        """One-line explanation of how the flight ended."""
        return str(self.summary.get("message", ""))

    def __len__(self) -> int:
        return len(self.time_s)


@dataclass(frozen=True)
class RunFolder:
    """What a run folder holds.

    Attributes
    ----------
    kind : str
        ``"run"``, ``"compare"``, ``"campaign"``, ``"envelope"``, ``"tune"`` or ``"falsify"``.
    path : pathlib.Path
        The folder.
    summary : dict
        The folder's ``summary.json`` (for a compare: one entry per law).
    scenario : dict
        The scenario as stored in ``summary.json`` (a campaign's base scenario), or ``{}``.
    flights : tuple of Flight
        The flights of a run or compare, in folder order; empty for a campaign.
    metrics_md : str or None
        ``metrics.md`` of a compare, if present.
    results : pandas.DataFrame or None
        ``results.parquet`` of a campaign (one row per engagement and law), or
        ``envelope.parquet`` of an envelope (one row per cell and law), or ``trials.parquet`` of a
        study (one row per trial).
    """

    kind: str
    path: Path
    summary: dict
    scenario: dict
    flights: tuple[Flight, ...] = ()
    metrics_md: str | None = None
    results: object = None
    extra: dict = field(default_factory=dict)

    @property
    def name(self) -> str:
        """The scenario's name, else the folder's."""
        return str(self.scenario.get("name") or self.path.name)


def _read_json(path: Path) -> dict:
    try:
        data = json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: not valid JSON ({exc.msg} at line {exc.lineno})") from None
    if not isinstance(data, dict):
        raise ValueError(f"{path}: expected a JSON object")
    return data


def read_history(path: Path) -> dict[str, np.ndarray]:
    """``history.csv`` as float columns; raises ``ValueError`` naming the file when unreadable.

    numpy's C reader, not pandas: importing pandas alone costs more than reading the file.
    """
    with open(path) as fh:
        header = [name.strip() for name in fh.readline().strip().split(",")]
        missing = [c for c in POSITION_COLUMNS if c not in header]
        if missing:
            raise ValueError(f"{path}: not a history file (no column {', '.join(missing)})")
        body = fh.read()
    if body.strip():
        try:
            data = np.loadtxt(body.splitlines(), delimiter=",", dtype=np.float64, ndmin=2)
        except ValueError as exc:
            raise ValueError(f"{path}: not a history file ({str(exc).splitlines()[0]})") from None
        if data.shape[1] != len(header):
            raise ValueError(f"{path}: {data.shape[1]} values a row for {len(header)} columns")
    else:
        data = np.zeros((0, len(header)))
    return {name: np.ascontiguousarray(data[:, i]) for i, name in enumerate(header)}


def _read_flight(folder: Path, fallback_law: str) -> Flight:
    summary_path = folder / SUMMARY_FILE
    summary = _read_json(summary_path) if summary_path.is_file() else {}
    law = str(summary.get("controller") or fallback_law)
    return Flight(law=law, columns=read_history(folder / HISTORY_FILE), summary=summary, path=folder)


def read_run_folder(path: str | Path) -> RunFolder:
    """Read a run, compare, campaign or envelope folder.

    Raises
    ------
    ValueError
        One line naming the folder when it holds no run (no ``history.csv``, no law
        subfolder with one, no ``results.parquet``, no ``envelope.parquet``), when an envelope
        folder lacks one of its two files, or when a file cannot be read.
    """
    folder = Path(path)
    if not folder.is_dir():
        raise ValueError(f"{folder}: no such folder")
    if (folder / HISTORY_FILE).is_file():
        flight = _read_flight(folder, folder.name)
        return RunFolder("run", folder, flight.summary, dict(flight.summary.get("scenario") or {}), (flight,))
    if (folder / ENVELOPE_FILE).is_file() or _is_envelope_summary(folder / SUMMARY_FILE):
        return read_envelope_folder(folder)
    if (folder / TRIALS_FILE).is_file():
        return read_study_folder(folder)
    if (folder / RESULTS_FILE).is_file():
        import pandas as pd

        summary = _read_json(folder / SUMMARY_FILE) if (folder / SUMMARY_FILE).is_file() else {}
        campaign = _read_json(folder / "campaign.json") if (folder / "campaign.json").is_file() else {}
        try:
            results = pd.read_parquet(folder / RESULTS_FILE)
        except Exception as exc:  # pyarrow raises several types for a damaged file
            raise ValueError(f"{folder / RESULTS_FILE}: not readable ({str(exc).splitlines()[0]})") from None
        scenario = dict(campaign.get("base") or {})
        return RunFolder("campaign", folder, summary, scenario, results=results, extra={"campaign": campaign})
    subs = sorted(p for p in folder.iterdir() if p.is_dir() and (p / HISTORY_FILE).is_file())
    if subs and ((folder / SUMMARY_FILE).is_file() or (folder / METRICS_FILE).is_file()):
        flights = tuple(_read_flight(p, p.name) for p in subs)
        summary = _read_json(folder / SUMMARY_FILE) if (folder / SUMMARY_FILE).is_file() else {}
        scenario = dict(flights[0].summary.get("scenario") or {})
        metrics = (folder / METRICS_FILE).read_text() if (folder / METRICS_FILE).is_file() else None
        return RunFolder("compare", folder, summary, scenario, flights, metrics_md=metrics)
    raise ValueError(
        f"{folder}: holds no run (no {HISTORY_FILE}, no law subfolders with one beside a {SUMMARY_FILE}, "
        f"no {RESULTS_FILE}, no {ENVELOPE_FILE}, no {TRIALS_FILE})"
    )


def _is_envelope_summary(path: Path) -> bool:
    """True when ``path`` is the ``summary.json`` of an envelope (its capture criterion and axes)."""
    if not path.is_file():
        return False
    try:
        data = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError):
        return False
    return isinstance(data, dict) and "capture_criterion" in data and "axes" in data


def read_study_folder(folder: str | Path) -> RunFolder:
    """Read a ``smigc tune`` or ``smigc falsify`` folder (``trials.parquet`` + ``summary.json``).

    Raises ``ValueError`` naming the file that is missing or cannot be read.
    """
    import pandas as pd

    folder = Path(folder)
    if not (folder / SUMMARY_FILE).is_file():
        raise ValueError(f"{folder}: a study folder needs its {SUMMARY_FILE} beside {TRIALS_FILE}")
    summary = _read_json(folder / SUMMARY_FILE)
    try:
        trials = pd.read_parquet(folder / TRIALS_FILE)
    except Exception as exc:  # pyarrow raises several types for a damaged file
        raise ValueError(f"{folder / TRIALS_FILE}: not readable ({str(exc).splitlines()[0]})") from None
    kind = "falsify" if "min_margin" in summary else "tune"
    return RunFolder(kind, folder, summary, {}, results=trials)


def read_envelope_folder(folder: str | Path) -> RunFolder:
    """Read an envelope folder (``envelope.parquet`` + ``summary.json`` of ``smigc envelope``).

    ``extra["axes"]`` holds the axes as ``[{"path", "values"}, ...]`` (from ``summary.json``).

    Raises
    ------
    ValueError
        One line naming the folder and the missing or unreadable file (or column).
    """
    folder = Path(folder)
    parquet, summary_path = folder / ENVELOPE_FILE, folder / SUMMARY_FILE
    for have, missing, other in ((parquet, summary_path, parquet), (summary_path, parquet, summary_path)):
        if have.is_file() and not missing.is_file():
            raise ValueError(f"{folder}: an envelope folder needs {missing.name} beside {other.name}; it is missing")
    summary = _read_json(summary_path)
    absent = [k for k in ENVELOPE_SUMMARY_KEYS if k not in summary]
    if absent:
        raise ValueError(f"{summary_path}: not an envelope summary (no {', '.join(absent)})")
    axes = summary["axes"]
    if not (isinstance(axes, list) and 1 <= len(axes) <= 2 and all(isinstance(a, dict) for a in axes)):
        raise ValueError(f"{summary_path}: 'axes' must list one or two axes")
    if not all(isinstance(a.get("path"), str) and isinstance(a.get("values"), list) and a["values"] for a in axes):
        raise ValueError(f"{summary_path}: every axis needs a 'path' and a non-empty list of 'values'")
    import pandas as pd

    try:
        frame = pd.read_parquet(parquet)
    except Exception as exc:  # pyarrow raises several types for a damaged file
        raise ValueError(f"{parquet}: not readable ({str(exc).splitlines()[0]})") from None
    missing_cols = [c for c in (*ENVELOPE_COLUMNS, *(a["path"] for a in axes)) if c not in frame.columns]
    if missing_cols:
        raise ValueError(f"{parquet}: not an envelope table (no column {', '.join(missing_cols)})")
    n_cells = 1
    for a in axes:
        n_cells *= len(a["values"])
    cells = frame["cell"].to_numpy()
    if len(cells) and (cells.min() < 0 or cells.max() >= n_cells):
        raise ValueError(f"{parquet}: cell indices outside the {n_cells} cells of the axes in {SUMMARY_FILE}")
    scenario = dict(summary.get("base_scenario") or {})
    return RunFolder("envelope", folder, summary, scenario, results=frame, extra={"axes": axes})


def site_of(scenario: dict, source: str = "summary.json"):
    """The scenario's validated ``[site]`` (defaults when the folder predates it).

    Raises
    ------
    ValueError
        ``SOURCE: site.latitude_deg: ...`` when a stored site is out of range.
    """
    from pydantic import ValidationError

    from smigc.scenario import SiteConfig

    try:
        return SiteConfig.model_validate(scenario.get("site") or {})
    except ValidationError as exc:
        parts = []
        for err in exc.errors():
            loc = ".".join(str(p) for p in err["loc"])
            parts.append(f"site.{loc}: " + err["msg"].removeprefix("Value error, "))
        raise ValueError(f"{source}: " + "; ".join(parts)) from None
