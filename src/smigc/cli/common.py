"""What the commands share: number formatting, law names and order, compiling with a timer."""

from __future__ import annotations

import sys


def write_run(result, out) -> None:
    """A run's folder, as ``smigc run`` writes it: ``history.csv``, ``summary.json``, the figures."""
    from pathlib import Path

    from smigc.outputs.plots import write_figures

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    result.write_csv(out / "history.csv")
    result.write_summary(out / "summary.json")
    write_figures([("", result)], out)


def missing(value) -> bool:
    return value is None or value != value


def fmt(value, unit: str = "") -> str:
    """A metric to two decimals with its unit, or "n/a" (no unit) when there is none."""
    return "n/a" if missing(value) else f"{value:.2f}{unit}"


def after(value) -> str:
    """A settling time as "after 2.69 s", or "never" when the condition never settled."""
    return "never" if missing(value) else f"after {value:.2f} s"


def settling_cell(value) -> str:
    return "never" if missing(value) else f"{value:.2f}"


def progress() -> bool:
    return sys.stderr.isatty()


def law_title(name: str) -> str:
    """How tables and figures name a law (``PPG/DI``, ``SMIGC``; a user's law by its name)."""
    from smigc.outputs.plots import law_title as title

    return title(name)


def prepare(laws, scenario=None, *, batch: bool = False) -> None:
    """Compile (or load) the loop, the laws' steps, (in real air) the air model and (for a
    ``batch``) the loop's batch wrapper before any run, showing the time it takes."""
    from smigc.engine.compile import compile_with_progress
    from smigc.sim import pack_air

    air = scenario is not None and pack_air(scenario)[0].size > 1
    compile_with_progress(laws, air=air, batch=batch)


def split_laws(text: str) -> list[str]:
    laws = [part.strip() for part in text.split(",") if part.strip()]
    if not laws:
        raise ValueError(f"--controllers: expected LAW[,LAW...], got {text!r}")
    if len(set(laws)) != len(laws):
        raise ValueError(f"--controllers: a law is named twice in {text!r}")
    return laws


def paper_order(laws: list[str]) -> list[str]:
    """The laws in the given order, except that PPG/DI comes before SMIGC (the paper's a)/b))."""
    laws = list(laws)
    if "ppg-di" in laws and "smigc" in laws and laws.index("smigc") < laws.index("ppg-di"):
        i, j = laws.index("smigc"), laws.index("ppg-di")
        laws[i], laws[j] = laws[j], laws[i]
    return laws
