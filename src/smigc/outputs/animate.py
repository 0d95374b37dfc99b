"""``smigc animate``: a 3-D replay of a run or a compare (trailing paths, the target) above a
LOS-error and an angle-of-attack strip, written as MP4 (ffmpeg) or GIF.

Frames are drawn with matplotlib's Agg canvas by blitting: the axes, the full faint paths
and the strips' curves are drawn once; each frame restores that background and draws only
the moving artists (trails, aircraft markers, time cursors, clock). Raw RGBA frames are piped
to ffmpeg when it is on the PATH; without it a GIF is written through pillow.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np

from smigc.outputs.rundir import RunFolder

DEFAULT_FPS = 10.0
MAX_FPS = 60.0
"""Highest ``--fps``: more frames a second than a screen shows only cost rendering time (and,
for a GIF, whose frame delays are whole hundredths of a second, memory: ~0.7 MB a frame)."""
TRAIL_S = 10.0
"""Length of the trailing path behind each aircraft, s."""
COLORS = ("tab:blue", "tab:green", "tab:purple", "tab:orange", "tab:cyan", "tab:brown", "tab:pink", "tab:gray")
FORMATS = (".mp4", ".gif")


def frame_times(time_s: np.ndarray, fps: float) -> np.ndarray:
    """Frame instants ``t0 + k / fps`` up to the last recorded time, s."""
    if len(time_s) == 0:
        return np.zeros(0)
    span = float(time_s[-1] - time_s[0])
    return time_s[0] + np.arange(int(np.floor(span * fps + 1e-9)) + 1) / fps


def expected_frames(run: RunFolder, fps: float = DEFAULT_FPS) -> int:
    """Number of frames :func:`write_animation` writes for ``run``."""
    longest = max(run.flights, key=len)
    return len(frame_times(longest.time_s, fps))


def check_fps(fps: float) -> None:
    """``ValueError`` naming ``--fps`` unless 0 < fps <= :data:`MAX_FPS`."""
    if not (0.0 < fps <= MAX_FPS):
        raise ValueError(f"--fps must be above 0 and at most {MAX_FPS:g} frames a second, got {fps:.6g}")


def check_format(path: str | Path) -> str:
    """The output's suffix (``.mp4`` or ``.gif``); ``ValueError`` for any other."""
    suffix = Path(path).suffix.lower()
    if suffix not in FORMATS:
        raise ValueError(f"{path}: unknown animation format {suffix or '(none)'!r} (expected .mp4 or .gif)")
    return suffix


class _FfmpegSink:
    def __init__(self, path: Path, width: int, height: int, fps: float, ffmpeg: str):
        codec = (
            ["-vf", "split[a][b];[a]palettegen=stats_mode=diff[p];[b][p]paletteuse=dither=bayer", "-loop", "0"]
            if path.suffix.lower() == ".gif"
            else ["-vcodec", "libx264", "-preset", "veryfast", "-crf", "23", "-pix_fmt", "yuv420p"]
        )
        cmd = [ffmpeg, "-loglevel", "error", "-y", "-f", "rawvideo", "-pix_fmt", "rgba", "-s", f"{width}x{height}"]
        cmd += ["-r", f"{fps:g}", "-i", "-", *codec, str(path)]
        self.proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stderr=subprocess.PIPE)

    def write(self, rgba: memoryview) -> None:
        self.proc.stdin.write(rgba)

    def close(self) -> None:
        _, err = self.proc.communicate()
        if self.proc.returncode != 0:
            raise OSError(f"ffmpeg failed: {err.decode(errors='replace').strip().splitlines()[-1:]}")


class _PillowGifSink:
    def __init__(self, path: Path, width: int, height: int, fps: float):
        self.path, self.size, self.fps, self.frames = path, (width, height), fps, []

    def write(self, rgba: memoryview) -> None:
        from PIL import Image

        im = Image.frombuffer("RGBA", self.size, bytes(rgba), "raw", "RGBA", 0, 1).convert("RGB")
        self.frames.append(im.quantize(colors=64, method=Image.Quantize.MEDIANCUT))

    def close(self) -> None:
        first, *rest = self.frames
        first.save(self.path, save_all=True, append_images=rest, duration=round(1000.0 / self.fps), loop=0)


def write_animation(
    run: RunFolder,
    path: str | Path,
    *,
    fps: float = DEFAULT_FPS,
    dpi: float = 80.0,
    progress: bool | None = None,
) -> Path:
    """Render the replay of a run or compare folder to ``path`` (``.mp4`` or ``.gif``).

    Parameters
    ----------
    run : RunFolder
        A ``"run"`` or ``"compare"`` folder.
    path : str or pathlib.Path
        Output file; without ffmpeg a ``.mp4`` request becomes a ``.gif`` beside it (with a warning).
    fps : float
        Frames per second of the video, one frame per ``1 / fps`` s of flight, Hz.
    dpi : float
        Resolution of the 12 x 9 in figure (80 dpi: 960 x 720 pixels).
    progress : bool or None
        Progress bar on stderr (None: only on a terminal).

    Returns
    -------
    pathlib.Path
        The file written.
    """
    if run.kind not in ("run", "compare"):
        raise ValueError(f"{run.path}: a {run.kind} folder has no flight to animate; replay one engagement first")
    check_fps(fps)
    path = Path(path)
    suffix = check_format(path)
    ffmpeg = shutil.which("ffmpeg")
    if ffmpeg is None and suffix == ".mp4":
        path = path.with_suffix(".gif")
        print(f"smigc: warning: ffmpeg not found: writing {path} through pillow instead", file=sys.stderr)
    flights = [f for f in run.flights if len(f)]
    if not flights:
        raise ValueError(f"{run.path}: no recorded step to animate")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from tqdm import tqdm

    longest = max(flights, key=len)
    times = frame_times(longest.time_s, fps)
    fig = plt.figure(figsize=(12.0, 9.0), dpi=dpi)
    grid = fig.add_gridspec(
        3, 1, height_ratios=(3.2, 1.0, 1.0), hspace=0.35, left=0.08, right=0.97, top=0.95, bottom=0.06
    )
    ax3 = fig.add_subplot(grid[0], projection="3d")
    ax_los = fig.add_subplot(grid[1])
    ax_alpha = fig.add_subplot(grid[2], sharex=ax_los)

    c = longest.columns
    all_e = np.concatenate([f.columns["east_m"] for f in flights] + [c["target_east_m"]])
    all_n = np.concatenate([f.columns["north_m"] for f in flights] + [c["target_north_m"]])
    all_h = np.concatenate([f.columns["altitude_m"] for f in flights] + [c["target_altitude_m"]])
    ax3.set_xlim(np.nanmin(all_e), np.nanmax(all_e) + 1.0)
    ax3.set_ylim(np.nanmin(all_n), np.nanmax(all_n) + 1.0)
    ax3.set_zlim(np.nanmin(all_h), np.nanmax(all_h) + 1.0)
    ax3.set_box_aspect((1.0, 1.6, 0.6), zoom=1.25)
    from matplotlib.ticker import MaxNLocator

    for axis in (ax3.xaxis, ax3.yaxis, ax3.zaxis):
        axis.set_major_locator(MaxNLocator(4))
    ax3.set_xlabel("east [m]")
    ax3.set_ylabel("north [m]")
    ax3.set_zlabel("altitude [m]")
    ax3.view_init(elev=22.0, azim=-60.0)
    ax3.plot(c["target_east_m"], c["target_north_m"], c["target_altitude_m"], color="tab:red", alpha=0.15, lw=1)

    moving = []
    tracks = []
    for i, flight in enumerate(flights):
        color = COLORS[i % len(COLORS)]
        f = flight.columns
        ax3.plot(f["east_m"], f["north_m"], f["altitude_m"], color=color, alpha=0.15, lw=1)
        (trail,) = ax3.plot([], [], [], color=color, lw=2.0, label=f"{flight.title} chaser")
        (head,) = ax3.plot([], [], [], "o", color=color, ms=6)
        ax_los.plot(
            flight.time_s, f.get("los_error_deg", np.full(len(flight), np.nan)), color=color, lw=1.0, label=flight.title
        )
        ax_alpha.plot(flight.time_s, f.get("alpha_deg", np.full(len(flight), np.nan)), color=color, lw=1.0)
        (los_dot,) = ax_los.plot([], [], "o", color=color, ms=5)
        (alpha_dot,) = ax_alpha.plot([], [], "o", color=color, ms=5)
        tracks.append((flight, trail, head, los_dot, alpha_dot))
        moving += [trail, head, los_dot, alpha_dot]
    (t_trail,) = ax3.plot([], [], [], "--", color="tab:red", lw=2.0, label="target")
    (t_head,) = ax3.plot([], [], [], "s", color="tab:red", ms=6)
    moving += [t_trail, t_head]
    ax3.legend(loc="upper left", fontsize="small")
    ax_los.set_ylabel("LOS error [deg]")
    ax_alpha.set_ylabel("α [deg]")
    ax_alpha.set_xlabel("time [s]")
    ax_los.set_xlim(times[0], times[-1] if times[-1] > times[0] else times[0] + 1.0)
    ax_los.legend(loc="upper right", fontsize="small")
    for ax in (ax_los, ax_alpha):
        ax.grid(alpha=0.3)
    cursors = [ax.axvline(times[0], color="k", lw=0.8) for ax in (ax_los, ax_alpha)]
    clock = fig.text(0.5, 0.975, "", ha="center", va="center", fontsize=12)
    moving += cursors + [clock]
    fig.suptitle("")
    for artist in moving:
        artist.set_animated(True)

    canvas = fig.canvas
    canvas.draw()
    background = canvas.copy_from_bbox(fig.bbox)
    width, height = canvas.get_width_height()
    sink = _FfmpegSink(path, width, height, fps, ffmpeg) if ffmpeg else _PillowGifSink(path, width, height, fps)
    title = f"{run.name}: " + " vs ".join(f.title for f in flights)
    lt, tt = longest.time_s, c
    try:
        for t in tqdm(times, desc="frames", unit="frame", disable=None if progress is None else not progress):
            canvas.restore_region(background)
            for flight, trail, head, los_dot, alpha_dot in tracks:
                f, ft = flight.columns, flight.time_s
                k = min(int(np.searchsorted(ft, t + 1e-9)), len(ft)) - 1
                k = max(k, 0)
                lo = max(int(np.searchsorted(ft, t - TRAIL_S)), 0)
                trail.set_data_3d(f["east_m"][lo : k + 1], f["north_m"][lo : k + 1], f["altitude_m"][lo : k + 1])
                head.set_data_3d(f["east_m"][k : k + 1], f["north_m"][k : k + 1], f["altitude_m"][k : k + 1])
                los = f.get("los_error_deg")
                alpha = f.get("alpha_deg")
                los_dot.set_data([ft[k]], [los[k] if los is not None else np.nan])
                alpha_dot.set_data([ft[k]], [alpha[k] if alpha is not None else np.nan])
            k = max(min(int(np.searchsorted(lt, t + 1e-9)), len(lt)) - 1, 0)
            lo = max(int(np.searchsorted(lt, t - TRAIL_S)), 0)
            t_trail.set_data_3d(
                tt["target_east_m"][lo : k + 1], tt["target_north_m"][lo : k + 1], tt["target_altitude_m"][lo : k + 1]
            )
            t_head.set_data_3d(
                tt["target_east_m"][k : k + 1], tt["target_north_m"][k : k + 1], tt["target_altitude_m"][k : k + 1]
            )
            for cursor in cursors:
                cursor.set_xdata([t, t])
            clock.set_text(f"{title}    t = {t:6.1f} s")
            for artist in moving:
                artist.axes.draw_artist(artist) if artist.axes is not None else fig.draw_artist(artist)
            sink.write(canvas.buffer_rgba())
    finally:
        plt.close(fig)
        sink.close()
    return path
