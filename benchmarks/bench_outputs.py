"""Outputs: ACMI + report of the paper's 130 s compare (goal <= 3 s together), and the paper
run's animation at 10 fps (goal <= 60 s on 2 cores)."""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

from harness import Context, Row, best_of, register, run_child, timing_row


def _folder(ctx: Context, command: str) -> Path:
    def make():
        out = Path(tempfile.mkdtemp(prefix=f"bench-outputs-{command}-")) / command
        run_child([sys.executable, "-m", "smigc", command, "paper", "--out", str(out)])
        return out

    return ctx.shared(f"outputs-{command}", make)


@register("outputs", "ACMI + report of the 130 s compare (<= 3 s); animation of the paper run at 10 fps (<= 60 s)")
def outputs(ctx: Context) -> list[Row]:
    sec = "outputs"
    from smigc.outputs.acmi import write_acmi
    from smigc.outputs.animate import write_animation
    from smigc.outputs.report import write_report
    from smigc.outputs.rundir import read_run_folder

    cmp_dir = _folder(ctx, "compare")

    def both():
        run = read_run_folder(cmp_dir)
        write_acmi(run, cmp_dir / "paper.acmi")
        write_report(run)

    t = best_of(both, ctx.pick(5, 2))
    rows = [timing_row(sec, "read + ACMI + report, 130 s compare, in-process", t, 1.0, "s", target=3.0)]
    cmd = [sys.executable, "-m", "smigc", "report", str(cmp_dir), "--acmi"]
    t = best_of(lambda: run_child(cmd), ctx.pick(3, 1), warmup=0)
    rows.append(
        timing_row(
            sec,
            "`smigc report DIR --acmi`, fresh process",
            t,
            1.0,
            "s",
            target=3.0,
            note="about 1 s of it is `import smigc` (numba, scipy)",
        )
    )
    rows.append(
        Row(sec, "report.html size, 130 s compare", (cmp_dir / "report.html").stat().st_size / 1e6, "MB", target=10.0)
    )
    if not ctx.quick:
        run_dir = _folder(ctx, "run")
        start = time.perf_counter()
        write_animation(read_run_folder(run_dir), run_dir / "paper.mp4", fps=10.0, progress=False)
        rows.append(
            Row(sec, "animation of the paper run, 10 fps, 1,301 frames", time.perf_counter() - start, "s", target=60.0)
        )
    return rows
