"""HTML pieces the report pages share: tables, cells, rounding, the laws' colours."""

from __future__ import annotations

import html
import math

import numpy as np

COLORS = ("#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b", "#e377c2", "#7f7f7f")


def rounded(values: np.ndarray) -> list:
    """Five significant digits of the series' largest magnitude; NaN and inf become null."""
    v = np.asarray(values, dtype=float)
    finite = np.isfinite(v)
    if not finite.any():
        return [None] * len(v)
    peak = float(np.max(np.abs(v[finite])))
    decimals = 4 - math.floor(math.log10(peak)) if peak > 0 else 0
    r = np.round(v, max(0, min(decimals, 12)))
    out = r.tolist()
    if not finite.all():
        out = [x if f else None for x, f in zip(out, finite.tolist(), strict=True)]
    return out


def law_color(i: int) -> str:
    return COLORS[i % len(COLORS)]


def flatten(data: dict, prefix: str = "") -> dict[str, object]:
    out: dict[str, object] = {}
    for key, value in data.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(flatten(value, name + "."))
        else:
            out[name] = value
    return out


def cell(value) -> str:
    if value is None:
        return "n/a"
    if isinstance(value, float):
        return "n/a" if not math.isfinite(value) else f"{value:.6g}"
    if isinstance(value, (list, tuple)):
        return ", ".join(cell(v) for v in value)
    if isinstance(value, dict):
        return "; ".join(f"{k}: {cell(v)}" for k, v in value.items()) or "none"
    return str(value)


def table(header: list[str], rows: list[list[str]], cls: str = "") -> str:
    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in row) + "</tr>" for row in rows)
    return f'<table class="{cls}"><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>'


def scenario_table(scenarios: list[tuple[str, dict]]) -> str:
    """Scenario parameters, one row each; values that differ between laws get one column per law."""
    flat = [(name, flatten(s)) for name, s in scenarios]
    keys = list(dict.fromkeys(k for _, f in flat for k in f))
    differ = len(flat) > 1 and any(len({cell(f.get(k)) for _, f in flat}) > 1 for k in keys)
    if not differ:
        return table(["parameter", "value"], [[k, cell(flat[0][1].get(k))] for k in keys], "scenario")
    header = ["parameter"] + [name for name, _ in flat]
    return table(header, [[k] + [cell(f.get(k)) for _, f in flat] for k in keys], "scenario")
