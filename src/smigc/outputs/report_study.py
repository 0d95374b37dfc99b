"""The study pages of ``report.html``: a ``smigc tune`` folder (costs, the best parameters, the
best cost so far, importances, the trials over the two most important parameters) and a
``smigc falsify`` folder (the verdict, the worst case, the margins of the search and of random
sampling run by run). Read from the folder's ``summary.json`` and ``trials.parquet`` only."""

from __future__ import annotations

import numpy as np

from smigc.outputs.html import cell, law_color, rounded, table
from smigc.outputs.rundir import RunFolder, law_title


def _layout(title: str, x: str, y: str, **extra) -> dict:
    return {
        "height": 380,
        "margin": {"l": 70, "r": 20, "t": 40, "b": 50},
        "title": {"text": title, "font": {"size": 14}},
        "xaxis": {"title": {"text": x}},
        "yaxis": {"title": {"text": y}},
        "legend": {"orientation": "h", "y": -0.25},
        **extra,
    }


def _best_so_far_figure(frame) -> dict:
    done = frame[frame["state"] == "COMPLETE"].sort_values("number")
    number, cost = done["number"].to_numpy(), done["cost"].to_numpy()
    data = [
        {
            "type": "scatter",
            "mode": "markers",
            "x": number.tolist(),
            "y": rounded(cost),
            "name": "trial",
            "marker": {"color": "#999", "size": 5},
        },
        {
            "type": "scatter",
            "mode": "lines",
            "x": number.tolist(),
            "y": rounded(np.minimum.accumulate(cost)),
            "name": "best so far",
            "line": {"shape": "hv", "color": law_color(0)},
        },
    ]
    return {"data": data, "layout": _layout("best cost so far", "trial", "cost [s]")}


def _importances_figure(values: dict) -> dict:
    names = list(values)[::-1]
    data = [
        {
            "type": "bar",
            "orientation": "h",
            "x": [values[n] for n in names],
            "y": names,
            "marker": {"color": law_color(0)},
        }
    ]
    return {"data": data, "layout": _layout("parameter importances (fANOVA)", "importance", "")}


def _pair_figure(frame, x: str, y: str, space: dict) -> dict:
    done = frame[frame["state"] == "COMPLETE"]
    cost = done["cost"].to_numpy()
    data = [
        {
            "type": "scatter",
            "mode": "markers",
            "x": rounded(done[f"param_{x}"].to_numpy()),
            "y": rounded(done[f"param_{y}"].to_numpy()),
            "text": [f"trial {n}" for n in done["number"]],
            "marker": {
                "color": rounded(cost),
                "colorscale": "Viridis",
                "reversescale": True,
                "size": 8,
                "colorbar": {"title": {"text": "cost [s]"}},
            },
            "name": "trials",
        }
    ]
    log = {name: "log" if space.get(name, {}).get("log") else "linear" for name in (x, y)}
    layout = _layout("cost over the two most important parameters", x, y)
    layout["xaxis"]["type"], layout["yaxis"]["type"] = log[x], log[y]
    return {"data": data, "layout": layout}


def _tune_sections(run: RunFolder):
    s, frame = run.summary, run.results
    setup = s.get("setup", {})
    title = f"{run.path.name}: tuning {law_title(s.get('law', '?'))}"
    costs = table(
        ["", "training cost [s]", "validation cost [s]"],
        [
            ["defaults (trial 0)", cell(s.get("default_cost")), cell(s.get("default_validation_cost"))],
            [f"best (trial {s.get('best_trial')})", cell(s.get("best_cost")), cell(s.get("validation_cost"))],
        ],
        "metrics",
    )
    facts = table(
        ["", ""],
        [
            ["complete trials", cell(s.get("trials"))],
            ["failed trials", cell(s.get("failed_trials"))],
            ["trials to within 5 % of the best", cell(s.get("trials_to_within_5pct"))],
            ["training members", cell(setup.get("members"))],
            ["validation members", cell(setup.get("validation_members"))],
            ["sampler", f"{setup.get('sampler')} (seed {setup.get('sampler_seed', setup.get('seed'))})"],
            ["members' seed", cell(setup.get("seed"))],
            ["campaign", cell(setup.get("source"))],
        ],
    )
    space = setup.get("space", {})
    params = table(
        ["parameter", "range", "default", "best"],
        [
            [
                name,
                f"{r['low']:g}-{r['high']:g}{' (log)' if r.get('log') else ''}",
                cell(s.get("default_params", {}).get(name)),
                cell(s.get("best_params", {}).get(name)),
            ]
            for name, r in space.items()
        ],
    )
    cost_rule = f"<p>{s.get('cost_rule', '')}</p>" + table(
        ["", ""], [[k, cell(v)] for k, v in setup.get("cost", {}).items()]
    )
    body = [
        ("html", "Costs", costs + facts),
        ("html", "Parameters", params),
        ("plot", "best_so_far", _best_so_far_figure(frame)),
    ]
    importances = (s.get("figures") or {}).get("importances") or {}
    if importances:
        body.append(("plot", "importances", _importances_figure(importances)))
    ranked = list(importances) or list(space)
    if len(ranked) >= 2:
        body.append(("plot", "pair", _pair_figure(frame, ranked[0], ranked[1], space)))
    body.append(("html", "The cost", cost_rule))
    return title, body


def _margins_figure(frame) -> dict:
    data = []
    for i, search in enumerate(("search", "random")):
        part = frame[frame["search"] == search].reset_index(drop=True)
        if not len(part):
            continue
        margin = part["margin"].to_numpy(dtype=float)
        runs = (np.arange(len(part)) + 1).tolist()
        data.append(
            {
                "type": "scatter",
                "mode": "markers",
                "x": runs,
                "y": rounded(margin),
                "name": f"{search} runs",
                "marker": {"color": law_color(i), "size": 5, "opacity": 0.6},
            }
        )
        data.append(
            {
                "type": "scatter",
                "mode": "lines",
                "x": runs,
                "y": rounded(np.fmin.accumulate(margin)),
                "name": f"{search}: lowest so far",
                "line": {"color": law_color(i), "shape": "hv"},
            }
        )
    layout = _layout("margin run by run (negative: the specification is violated)", "run", "margin")
    layout["shapes"] = [
        {"type": "line", "xref": "paper", "x0": 0, "x1": 1, "y0": 0, "y1": 0, "line": {"color": "#c00", "dash": "dash"}}
    ]
    return {"data": data, "layout": layout}


def _falsify_sections(run: RunFolder):
    s, frame = run.summary, run.results
    verdict = "FALSIFIED" if s.get("falsified") else "not falsified"
    title = f"{run.path.name}: {law_title(s.get('law', '?'))} against {s.get('spec')}: {verdict}"
    random = s.get("random") or {}
    first, rfirst = s.get("first_falsified_trial"), random.get("first_falsified_trial")
    verdict_table = table(
        ["", "search", "random sampling"],
        [
            ["minimum margin", cell(s.get("min_margin")), cell(random.get("min_margin"))],
            [
                "first falsified at run",
                cell(None if first is None else first + 1),
                cell(None if rfirst is None else rfirst + 1),
            ],
            ["runs that violate it", cell(s.get("falsifying_trials")), cell(random.get("falsifying_trials"))],
        ],
        "metrics",
    )
    spec = (
        f"<p>{s.get('spec')}: {s.get('spec_text', '')}; limits {cell(s.get('limits'))}; budget {s.get('budget')} "
        f"runs, sampler {s.get('sampler')} (seed {s.get('seed')})</p>"
    )
    worst = table(["", "value"], [[k, cell(v)] for k, v in (s.get("worst") or {}).items()])
    box = table(["path", "range"], [[k, cell(v)] for k, v in (s.get("box") or {}).items()])
    body = [
        ("html", "Verdict", spec + verdict_table),
        ("html", "The worst case (worst.toml)", worst),
        ("plot", "margins", _margins_figure(frame)),
        ("html", "The box", box),
    ]
    return title, body


def study_sections(run: RunFolder):
    """(title, sections) of a study folder's page (``run.kind`` ``"tune"`` or ``"falsify"``)."""
    return _falsify_sections(run) if run.kind == "falsify" else _tune_sections(run)
