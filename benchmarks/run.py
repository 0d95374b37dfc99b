"""Run the smigc benchmarks: ``python benchmarks/run.py [--quick] [--only NAME [NAME ...]] [--max-n N]``.

Every ``benchmarks/bench_*.py`` module is imported and registers its sections (see
``harness.py``). The selected sections run in registration order; the results are printed
as 100-column text (``--markdown``: a Markdown table; best of several repeats, median
alongside, ratios measured in this same run), followed by a goal check that states the load
average; they are also written to ``benchmarks/results.json`` (or ``--json PATH``).
"""

from __future__ import annotations

import argparse
import datetime as _dt
import hashlib
import importlib
import json
import math
import os
import platform
import sys
import textwrap
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))

from harness import SECTIONS, Context, Row, git, loadavg  # noqa: E402

MODULES = ("bench_f16", "bench_air", "bench_sim", "bench_throughput", "bench_laws", "bench_montecarlo", "bench_outputs")
"""The section modules in the order of the table; any other ``bench_*.py`` follows them."""


def measured_root() -> Path:
    """The tree whose ``src/smigc`` this process imports (this checkout, or another one put
    first on PYTHONPATH, e.g. an export of a commit while the working tree is being edited)."""
    import smigc

    return Path(smigc.__file__).resolve().parents[2]


def fingerprint() -> dict[str, str]:
    """A short content hash of every source and data file of the measured ``smigc`` (the tree
    is edited concurrently: this says exactly which version of the model was measured)."""
    package = measured_root() / "src" / "smigc"
    files = sorted(p for p in package.rglob("*") if p.suffix in (".py", ".json") and "__pycache__" not in p.parts)
    return {p.relative_to(package).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()[:12] for p in files}


def load_sections() -> None:
    others = sorted(p.stem for p in HERE.glob("bench_*.py") if p.stem not in MODULES)
    for name in (*MODULES, *others):
        importlib.import_module(name)


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def machine_facts() -> dict:
    import numba
    import numpy

    try:
        layer = numba.threading_layer()
    except ValueError:  # no parallel function has run yet
        layer = "not initialised"
    try:
        affinity = len(os.sched_getaffinity(0))
    except AttributeError:
        affinity = None
    dirty = git("status", "--porcelain", "--", "src")
    root = measured_root()
    return {
        "nproc": os.cpu_count(),
        "cpus_usable": affinity,
        "cpu_model": _cpu_model(),
        "numba_threads": numba.get_num_threads(),
        "numba_num_threads_config": numba.config.NUMBA_NUM_THREADS,
        "numba_threading_layer": layer,
        "numba_version": numba.__version__,
        "numpy_version": numpy.__version__,
        "python_version": platform.python_version(),
        "platform": platform.platform(),
        "git_commit": git("rev-parse", "--short", "HEAD"),
        "smigc_measured": str(root / "src" / "smigc"),
        "src_modified_files": len(dirty.splitlines()) if dirty else 0,
        "src_git_status": dirty.splitlines() if dirty else [],
        "sha256_12": fingerprint(),
    }


def _fmt(v: float | None) -> str:
    if v is None:
        return ""
    if isinstance(v, float) and (math.isnan(v) or math.isinf(v)):
        return str(v)
    a = abs(v)
    if a != 0 and (a < 1e-3 or a >= 1e6):
        return f"{v:.2e}"
    if a >= 100:
        return f"{v:.1f}"
    return f"{v:.3g}"


def markdown_table(rows: list[Row]) -> str:
    head = "| section | metric | best | median | unit | target | pass | ratio (same run) | note |"
    sep = "|---|---|---:|---:|---|---:|:---:|---|---|"
    lines = [head, sep]
    for r in rows:
        passed = {True: "yes", False: "**NO**", None: ""}[r.passed]
        bounds = [f">= {_fmt(r.target_min)}"] if r.target_min is not None else []
        bounds += [f"<= {_fmt(r.target)}"] if r.target is not None else []
        target = ", ".join(bounds)
        ratio = f"{_fmt(r.ratio)} ({r.ratio_desc})" if r.ratio is not None else ""
        reps = f" (n={r.repeats})" if r.repeats else ""
        median = _fmt(r.median) + reps if r.median is not None else ""
        cells = [r.section, r.metric, _fmt(r.value), median, r.unit, target, passed, ratio, r.note]
        lines.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
    return "\n".join(lines)


WIDTH = 100
"""Every line of the terminal table fits this many columns."""


def text_table(rows: list[Row], width: int = WIDTH) -> str:
    """The results as fixed-width text: one line of figures per row (metric wrapped on the
    left), then its ratio and note wrapped and indented below; no line exceeds ``width``."""
    metric_w = width - 60
    head = f"{'metric':<{metric_w}} {'best':>9} {'unit':<10} {'median (n)':>16} {'target':>14} {'pass':>5}"
    lines = [head, "-" * len(head)]
    section = None
    for r in rows:
        if r.section != section:
            section = r.section
            lines.append(f"[{section}]")
        passed = {True: "yes", False: "NO", None: ""}[r.passed]
        bounds = [f">={_fmt(r.target_min)}"] if r.target_min is not None else []
        bounds += [f"<={_fmt(r.target)}"] if r.target is not None else []
        median = (_fmt(r.median) + (f" ({r.repeats})" if r.repeats else "")) if r.median is not None else ""
        names = textwrap.wrap(r.metric, metric_w - 2) or [""]
        lines.append(
            f"  {names[0]:<{metric_w - 2}} {_fmt(r.value):>9} {r.unit[:10]:<10} {median:>16} "
            f"{', '.join(bounds)[:14]:>14} {passed:>5}"
        )
        lines += [f"    {n}" for n in names[1:]]
        if r.ratio is not None:
            lines += textwrap.wrap(
                f"ratio {_fmt(r.ratio)}: {r.ratio_desc}", width, initial_indent="    ", subsequent_indent="      "
            )
        if len(r.unit) > 10:
            lines.append(f"    unit: {r.unit}")
        if r.note:
            lines += textwrap.wrap(f"note: {r.note}", width, initial_indent="    ", subsequent_indent="      ")
    return "\n".join(line.rstrip() for line in lines)


def goal_check(rows: list[Row], facts: dict) -> str:
    """One paragraph: how many goals were met, the load average, and that ratios are what count."""
    goals = [r for r in rows if r.passed is not None]
    if not goals:
        return ""
    met = sum(r.passed for r in goals)
    cores = facts.get("cpus_usable") or facts.get("nproc") or 1
    text = (
        f"goals: {met} of {len(goals)} met. Load average (1, 5, 15 min) before {facts['loadavg_before']}, "
        f"after {facts['loadavg_after']} on {cores} usable core(s)"
    )
    try:
        busy = float(str(facts["loadavg_before"]).split()[0]) > 0.5 * cores
    except (ValueError, IndexError):
        busy = False
    text += (
        ": the machine was busy, so absolute timings are slower than on a quiet one. "
        if busy
        else ". Absolute timings move with the machine's load; "
    )
    text += "The ratios, measured between figures of this same run, are what count."
    return "\n".join(textwrap.wrap(text, WIDTH))


def jsbsim_drift(ctx: Context) -> str:
    """One paragraph: how far one JSBSim process's speed moved over the run (the brackets
    that the throughput sections measure around each of their figures)."""
    log = ctx.cache.get("jsbsim_brackets") or []
    if len(log) < 2:
        return ""
    rates = [rate for _, _, rate in log]
    lo, hi = min(rates), max(rates)
    slow = min(log, key=lambda e: e[2])
    fast = max(log, key=lambda e: e[2])
    text = (
        f"JSBSim drift: one JSBSim process was measured {len(log)} times around the throughput figures, "
        f"{lo:,.0f} to {hi:,.0f} sim-s/s ({hi / lo - 1:.0%} apart; slowest {slow[0]!r} at {slow[1]:.0f} s, "
        f"fastest {fast[0]!r} at {fast[1]:.0f} s). Each wall-time ratio to JSBSim (and its >= 25x goal row) "
        "uses the two measurements around its own figure; the per-CPU-second figures use the run's first JSBSim "
        "measurement, per CPU-second."
    )
    return "\n".join(textwrap.wrap(text, WIDTH))


def main(argv: list[str] | None = None) -> int:
    load_sections()
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0], formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="fewer evaluations and repeats (a smoke run)")
    # argparse %-formats help strings: a literal % in a description (e.g. "<= 10 %") must be doubled.
    ap.add_argument(
        "--only",
        action="extend",
        nargs="+",
        metavar="NAME",
        help="run only these sections (several: --only a b, --only a,b or --only a --only b). Sections:\n"
        + "\n".join(f"  {s.name}: {s.description}".replace("%", "%%") for s in SECTIONS.values()),
    )
    ap.add_argument("--json", type=Path, default=HERE / "results.json", help="where to write the results")
    ap.add_argument("--seed", type=int, default=Context.seed, help="seed of the random test states")
    ap.add_argument(
        "--max-n",
        type=int,
        metavar="N",
        help="cap the batch sizes of the throughput sections (kernel_rate, end_to_end, scaling) at N\n"
        "(a shared or slow machine: 100,000 engagements take 10 min at the goal rate)",
    )
    ap.add_argument("--strict", action="store_true", help="exit 2 if a row misses its target")
    ap.add_argument("--list", action="store_true", help="list the sections and exit")
    ap.add_argument("--markdown", action="store_true", help="print a Markdown table (wide) instead of 100-column text")
    args = ap.parse_args(argv)

    if args.list:
        for s in SECTIONS.values():
            print(f"{s.name}: {s.description}")
        return 0

    names = list(SECTIONS)
    if args.only:
        wanted = [n.strip() for item in args.only for n in item.split(",") if n.strip()]
        unknown = [n for n in wanted if n not in SECTIONS]
        if unknown:
            ap.error(f"unknown section(s) {', '.join(unknown)}; known: {', '.join(SECTIONS)}")
        names = [n for n in names if n in wanted]

    ctx = Context(quick=args.quick, seed=args.seed, max_n=args.max_n)
    load_before = loadavg()
    head_at_start = git("rev-parse", "--short", "HEAD")  # the tree may be committed to during a long run
    rows: list[Row] = []
    sections_out = {}
    failed = []
    t_start = time.perf_counter()
    for name in names:
        print(f"running {name} ...", file=sys.stderr, flush=True)
        t0 = time.perf_counter()
        try:
            sec_rows = SECTIONS[name].fn(ctx)
        except Exception as exc:  # report and carry on with the other sections
            failed.append(name)
            sections_out[name] = {"error": f"{type(exc).__name__}: {exc}"}
            print(f"  {name} FAILED: {type(exc).__name__}: {exc}", file=sys.stderr, flush=True)
            continue
        elapsed = time.perf_counter() - t0
        rows.extend(sec_rows)
        sections_out[name] = {
            "description": SECTIONS[name].description,
            "elapsed_s": elapsed,
            "rows": [r.to_dict() for r in sec_rows],
        }
        print(f"  done in {elapsed:.1f} s", file=sys.stderr, flush=True)

    facts = machine_facts()
    if head_at_start and head_at_start != facts["git_commit"]:
        facts["git_commit_at_end"] = facts["git_commit"]
        facts["git_commit"] = head_at_start
    facts["loadavg_before"] = load_before
    facts["loadavg_after"] = loadavg()

    print("## smigc benchmarks" + (" (--quick)" if args.quick else ""))
    print()
    for line in (
        f"- machine: nproc {facts['nproc']} (usable {facts['cpus_usable']}), {facts['cpu_model']}; "
        f"load avg before/after: {facts['loadavg_before']} / {facts['loadavg_after']}",
        f"- numba {facts['numba_version']} ({facts['numba_threads']} threads, "
        f"NUMBA_NUM_THREADS {facts['numba_num_threads_config']}, layer {facts['numba_threading_layer']}), "
        f"numpy {facts['numpy_version']}, Python {facts['python_version']}",
        f"- git {facts['git_commit']}, {facts['src_modified_files']} modified file(s) under src/; measured "
        f"smigc: {facts['smigc_measured']}",
        "- timings: best of n repeats (median alongside); ratios are between figures of this run",
    ):
        print("\n".join(textwrap.wrap(line, WIDTH, subsequent_indent="  ")))
    print()
    print(markdown_table(rows) if args.markdown else text_table(rows))
    check = goal_check(rows, facts)
    if check:
        print()
        print(check)
    drift = jsbsim_drift(ctx)
    if drift:
        print()
        print(drift)
    if failed:
        print(f"\nFAILED sections: {', '.join(failed)}")

    result = {
        "timestamp": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "command": " ".join([Path(sys.executable).name, *sys.argv]),
        "quick": args.quick,
        "seed": args.seed,
        "total_s": time.perf_counter() - t_start,
        "machine": facts,
        "sections": sections_out,
        "jsbsim_brackets": [
            {"label": label, "t_s": t, "sim_s_per_s": rate} for label, t, rate in ctx.cache.get("jsbsim_brackets", [])
        ],
    }
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(result, indent=2, allow_nan=True) + "\n")
    print(f"\nwrote {args.json}", file=sys.stderr)
    if failed:
        return 1
    missed = [r for r in rows if r.passed is False]
    return 2 if (args.strict and missed) else 0


if __name__ == "__main__":
    sys.exit(main())
