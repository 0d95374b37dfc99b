"""Tacview ACMI 2.2 export of a run or a compare folder.

One text file (``.acmi``), or the same text in a zip archive (``.zip.acmi``). The chaser of
each law is an F-16 in its own colour, the target a red aircraft. Every frame writes
``T=lon|lat|alt|roll|pitch|yaw`` (longitude and latitude as offsets from the header's
``ReferenceLongitude``/``ReferenceLatitude``) and, for a chaser, the standard numeric
properties ``AOA``, ``AOS``, ``TAS``, ``Mach``, ``Throttle``, ``VerticalGForce`` and the
custom ones ``LOSError`` (deg) and ``Range`` (m). A flight that stopped early gets a
``Destroyed`` (ground, collision) or ``Message`` event and leaves the recording.

Positions: :mod:`smigc.outputs.geodesy` (exact tangent-plane conversion, WGS-84).
Frames: the history rows nearest to ``k / rate_hz``, plus the last row; their times are the
history's own times.
"""

from __future__ import annotations

import datetime as dt
import io
import zipfile
from pathlib import Path

import numpy as np

from smigc.outputs import atomic
from smigc.outputs.geodesy import ned_to_geodetic
from smigc.outputs.rundir import Flight, RunFolder, safe_folder_name, site_of

DEFAULT_RATE_HZ = 20.0
MAX_RATE_HZ = 1000.0
"""Highest ``--acmi-rate``: a frame a millisecond, ten times the history's rows at the default
0.01 s step (a rate above the history's writes every row; the bound keeps the frame instants
an array that fits in memory)."""
CHASER_COLORS = ("Blue", "Green", "Cyan", "Violet", "Orange", "Yellow")
"""Tacview colours of the chasers, law by law (the target is Red)."""
TARGET_ID = "200"
DESTROYING_STOPS = ("ground", "collision")
G0_MPS2 = 9.80665
_FT = 0.3048


def chaser_id(index: int) -> str:
    """Hexadecimal ACMI object id of the chaser of law ``index``."""
    return f"{0x101 + index:x}"


def speed_of_sound_mps(altitude_m: np.ndarray) -> np.ndarray:
    """Speed of sound of the plant's atmosphere (Stevens & Lewis ``adc``: 519 R at sea level,
    lapse 0.703e-5 per ft, 390 R above 35,000 ft), m/s."""
    h_ft = np.asarray(altitude_m) / _FT
    temp_r = np.where(h_ft < 35000.0, 519.0 * (1.0 - 0.703e-5 * h_ft), 390.0)
    return np.sqrt(1.4 * 1716.3 * temp_r) * _FT


def sample_rows(time_s: np.ndarray, rate_hz: float) -> np.ndarray:
    """Indices of the rows nearest to ``k / rate_hz`` (unique, increasing), always with the last row."""
    if len(time_s) == 0:
        return np.zeros(0, dtype=int)
    t0, t1 = float(time_s[0]), float(time_s[-1])
    instants = t0 + np.arange(0.0, (t1 - t0) * rate_hz + 1e-9) / rate_hz
    idx = np.searchsorted(time_s, instants)
    idx = np.clip(idx, 1, len(time_s) - 1) if len(time_s) > 1 else np.zeros_like(idx)
    if len(time_s) > 1:
        left = idx - 1
        idx = np.where(np.abs(time_s[left] - instants) <= np.abs(time_s[idx] - instants), left, idx)
    return np.unique(np.append(idx, len(time_s) - 1))


def _target_attitude_deg(c: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Roll, pitch, yaw of the point-mass target from its path: coordinated-turn bank, flight-path angle, heading."""
    t = c["time_s"]
    n, e, h = c["target_north_m"], c["target_east_m"], c["target_altitude_m"]
    if "target_heading_deg" in c:
        yaw = c["target_heading_deg"]
    else:
        yaw = np.degrees(np.arctan2(np.gradient(e, t), np.gradient(n, t))) if len(t) > 1 else np.zeros_like(t)
    if len(t) < 2:
        return np.zeros_like(t), np.zeros_like(t), yaw
    dn, de, dh = np.gradient(n, t), np.gradient(e, t), np.gradient(h, t)
    ground_speed = np.hypot(dn, de)
    pitch = np.degrees(np.arctan2(dh, ground_speed))
    turn_rate = np.gradient(np.unwrap(np.radians(yaw)), t)
    roll = np.degrees(np.arctan2(np.hypot(ground_speed, dh) * turn_rate, G0_MPS2))
    return roll, pitch, yaw


def _fmt(values: np.ndarray, digits: int) -> list[str]:
    return [f"{v:.{digits}f}" for v in values]


def _object_lines(c: dict[str, np.ndarray], rows: np.ndarray, site, *, target: bool) -> list[str]:
    """The per-frame property strings of one object at ``rows``."""
    prefix = "target_" if target else ""
    lat, lon, alt = ned_to_geodetic(
        c[prefix + "north_m"][rows],
        c[prefix + "east_m"][rows],
        c[prefix + "altitude_m"][rows],
        site.latitude_deg,
        site.longitude_deg,
        site.ground_elevation_m,
    )
    dlon = (lon - site.longitude_deg + 180.0) % 360.0 - 180.0
    dlat = lat - site.latitude_deg
    if target:
        roll, pitch, yaw = (a[rows] for a in _target_attitude_deg(c))
    else:
        roll, pitch, yaw = c["roll_deg"][rows], c["pitch_deg"][rows], c["yaw_deg"][rows]
    cols = [
        _fmt(dlon, 7),
        _fmt(dlat, 7),
        _fmt(alt, 2),
        _fmt(roll, 2),
        _fmt(pitch, 2),
        _fmt(np.mod(np.round(yaw, 2), 360.0), 2),
    ]
    lines = ["T=" + "|".join(parts) for parts in zip(*cols, strict=True)]
    if target:
        return lines
    props = []
    if "alpha_deg" in c:
        props.append(("AOA", _fmt(c["alpha_deg"][rows], 2)))
    if "beta_deg" in c:
        props.append(("AOS", _fmt(c["beta_deg"][rows], 2)))
    if "speed_mps" in c:
        props.append(("TAS", _fmt(c["speed_mps"][rows], 2)))
        props.append(("Mach", _fmt(c["speed_mps"][rows] / speed_of_sound_mps(c["altitude_m"][rows]), 4)))
    if "throttle" in c:
        props.append(("Throttle", _fmt(c["throttle"][rows], 4)))
    if "load_factor_g" in c:
        props.append(("VerticalGForce", _fmt(c["load_factor_g"][rows], 3)))
    if "los_error_deg" in c:
        props.append(("LOSError", _fmt(c["los_error_deg"][rows], 3)))
    if "range_m" in c:
        props.append(("Range", _fmt(c["range_m"][rows], 2)))
    for name, values in props:
        lines = [f"{line},{name}={v}" for line, v in zip(lines, values, strict=True)]
    return lines


def _escape(text: str) -> str:
    return text.replace("\\", "\\\\").replace(",", "\\,").replace("\n", " ")


def reference_time(longitude_deg: float) -> str:
    """Fixed ``ReferenceTime``: the June solstice of 2000 at local solar noon at the site
    (a simulation has no calendar date; noon keeps the replay lit)."""
    hour = 12.0 - longitude_deg / 15.0
    base = dt.datetime(2000, 6, 21, tzinfo=dt.UTC) + dt.timedelta(hours=round(hour * 4) / 4)
    return base.strftime("%Y-%m-%dT%H:%M:%SZ")


def acmi_text(run: RunFolder, rate_hz: float = DEFAULT_RATE_HZ) -> str:
    """The ACMI 2.2 text of a run or compare folder.

    Parameters
    ----------
    run : RunFolder
        A ``"run"`` or ``"compare"`` folder (a campaign has no flight: replay one first).
    rate_hz : float
        Frame rate, Hz (frames are history rows; a rate above the history's gives every row).

    Raises
    ------
    ValueError
        For a campaign folder, a non-positive rate, or a stored site out of range.
    """
    if run.kind not in ("run", "compare"):
        raise ValueError(
            f"{run.path}: a {run.kind} folder has no flight to export; "
            "fly one engagement with `smigc replay DIR --engagement K --acmi`"
        )
    if not (0.0 < rate_hz <= MAX_RATE_HZ):
        raise ValueError(f"--acmi-rate must be above 0 and at most {MAX_RATE_HZ:g} Hz, got {rate_hz:.6g}")
    site = site_of(run.scenario, source=str(run.flights[0].path / "summary.json") if run.flights else str(run.path))
    flights = [f for f in run.flights]
    frames: dict[float, list[str]] = {}

    def put(t: float, line: str) -> None:
        frames.setdefault(round(t, 9), []).append(line)

    for i, flight in enumerate(flights):
        if len(flight) == 0:
            continue
        rows = sample_rows(flight.time_s, rate_hz)
        oid = chaser_id(i)
        lines = _object_lines(flight.columns, rows, site, target=False)
        color = CHASER_COLORS[i % len(CHASER_COLORS)]
        first = (
            f"{oid},{lines[0]},Type=Air+FixedWing,Name=F-16C,ShortName=F-16,Pilot={_escape(flight.title)},"
            f"CallSign={_escape(flight.title)},Group=chasers,Coalition=Allies,Color={color}"
        )
        put(flight.time_s[rows[0]], first)
        for r, line in zip(rows[1:], lines[1:], strict=True):
            put(flight.time_s[r], f"{oid},{line}")
        if flight.status not in ("completed", "unknown"):
            t_stop = float(flight.time_s[-1])
            kind = "Destroyed" if flight.status in DESTROYING_STOPS else "Message"
            text = _escape(f"{flight.title} stopped: {flight.status} - {flight.message}")
            put(t_stop, f"0,Event={kind}|{oid}|{text}")
            if kind != "Destroyed":
                put(t_stop, f"0,Event=LeftArea|{oid}|")
            put(t_stop, f"-{oid}")
    longest = max(flights, key=len)
    if len(longest):
        rows = sample_rows(longest.time_s, rate_hz)
        lines = _object_lines(longest.columns, rows, site, target=True)
        put(
            longest.time_s[rows[0]],
            f"{TARGET_ID},{lines[0]},Type=Air+FixedWing,Name=Target,ShortName=TGT,Coalition=Enemies,Color=Red",
        )
        for r, line in zip(rows[1:], lines[1:], strict=True):
            put(longest.time_s[r], f"{TARGET_ID},{line}")
    title = f"{run.name}: " + " vs ".join(f.title for f in flights)
    now = dt.datetime.now(dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")
    out = io.StringIO()
    out.write("FileType=text/acmi/tacview\nFileVersion=2.2\n")
    out.write(f"0,ReferenceTime={reference_time(site.longitude_deg)}\n0,RecordingTime={now}\n")
    out.write(f"0,Title={_escape(title)}\n0,DataSource=smigc\n0,DataRecorder=smigc acmi\n0,Author=smigc\n")
    out.write(f"0,ReferenceLongitude={site.longitude_deg:.7f}\n0,ReferenceLatitude={site.latitude_deg:.7f}\n")
    out.write(
        "0,Comments=Flat-earth simulation placed on the WGS-84 tangent plane at the site "
        f"(ground elevation {site.ground_elevation_m:g} m); LOSError in deg; Range in m\n"
    )
    for t in sorted(frames):
        out.write(f"#{t:.10g}\n")
        out.write("\n".join(frames[t]))
        out.write("\n")
    return out.getvalue()


def write_acmi(run: RunFolder, path: str | Path, rate_hz: float = DEFAULT_RATE_HZ) -> Path:
    """Write :func:`acmi_text` to ``path``; a name ending in ``.zip.acmi`` is written as a zip archive.

    Returns
    -------
    pathlib.Path
        The file written.
    """
    path = Path(path)
    text = acmi_text(run, rate_hz)
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.name.endswith(".zip.acmi"):
        with atomic.replacing(path) as tmp, zipfile.ZipFile(tmp, "w", compression=zipfile.ZIP_DEFLATED) as zf:
            zf.writestr(path.name[: -len(".zip.acmi")] + ".txt.acmi", text.encode("utf-8"))
    else:
        atomic.write_text(path, text)
    return path


def default_acmi_path(run: RunFolder, zipped: bool = False) -> Path:
    """``DIR/<scenario>.acmi`` (``.zip.acmi`` when zipped), the name made safe as a file name."""
    name = safe_folder_name(run.name)
    return run.path / (f"{name}.zip.acmi" if zipped else f"{name}.acmi")


__all__ = ["DEFAULT_RATE_HZ", "Flight", "acmi_text", "default_acmi_path", "sample_rows", "write_acmi"]
