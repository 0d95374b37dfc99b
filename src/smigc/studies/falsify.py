"""Falsifying a law: search a box of scenario parameters for the engagement where a law does
worst against a specification, and the same budget spent on uniform random sampling beside it.

The method, the specifications' margins and what the search cannot do are in
``docs/falsify.md``. A specification's margin is signed robustness: positive when the run meets
it (larger is safer), negative when it violates it; the search minimises it. The box is given
as dispersions are (dotted scenario paths), so every path a campaign can disperse can be searched.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from smigc.engine.metrics import AIRFRAME_ALPHA_DEG, AIRFRAME_LOAD_FACTOR_G, settling_window_s
from smigc.studies.dispersions import Dispersion, check_against, parse_dispersions, set_path
from smigc.studies.search import (
    SAMPLERS,
    default_generation,
    make_sampler,
    parse_interval,
    write_json,
    write_scenario_toml,
)

SPECS = {
    "capture": "the run completes and the LOS error settles below 1 deg (and stays there to the end)",
    "envelope": "alpha and load factor stay within the law's limits at every step",
}
TRIALS_FILE = "trials.parquet"
WORST_FILE = "worst.toml"
SUMMARY_FILE = "summary.json"


def parse_range(text: str) -> tuple[str, dict]:
    """``PATH=LO:HI`` (a real interval) or ``PATH=a,b,c`` (choices) of ``--range``: (path, distribution)."""
    where = f"--range {text!r}"
    path, sep, rest = text.partition("=")
    path = path.strip()
    if not sep or not path or not rest.strip():
        raise ValueError(f"{where}: expected PATH=LO:HI or PATH=a,b,c")
    if ":" in rest:
        parts = rest.split(":")
        if len(parts) != 2:
            raise ValueError(f"{where}: expected PATH=LO:HI")
        low, high = parse_interval(parts[0], parts[1], where)
        return path, {"uniform": [low, high]}
    return path, {"choice": [_value(v.strip()) for v in rest.split(",")]}


def _value(text: str):
    try:
        return float(text)
    except ValueError:
        return text


def read_space(spec_path: str | Path) -> dict:
    """A ``SPACE.toml``: a ``[space]`` table of ``path = [lo, hi]`` or ``path = { choice = [...] }``."""
    import tomllib

    path = Path(spec_path)
    if not path.is_file():
        raise ValueError(f"--space {spec_path}: no such file")
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"--space {spec_path}: invalid TOML: {exc}") from None
    table = data.get("space")
    if not isinstance(table, dict) or not table or set(data) - {"space"}:
        raise ValueError(f"--space {spec_path}: expected one [space] table of path = [lo, hi] or {{ choice = [...] }}")
    out = {}
    for key, value in table.items():
        if isinstance(value, list) and len(value) == 2 and all(isinstance(v, (int, float)) for v in value):
            if not float(value[0]) < float(value[1]):
                raise ValueError(f"--space {spec_path}: {key}: the range is empty or reversed ({value[0]}, {value[1]})")
            out[key] = {"uniform": [float(v) for v in value]}
        elif isinstance(value, dict) and set(value) == {"choice"}:
            out[key] = value
        else:
            raise ValueError(f"--space {spec_path}: {key}: give [lo, hi] or {{ choice = [...] }}")
    return out


def build_box(base, table: dict, source: str = "--range") -> tuple[Dispersion, ...]:
    """The box as checked dispersions: each path must exist and each end fit its field."""
    if not table:
        raise ValueError("give the box to search: --range PATH=LO:HI (repeat) or --space SPACE.toml")
    box = parse_dispersions(table, source=source)
    check_against(base, box, source=source)
    return box


def margins(spec: str, status, metrics: dict, duration_s: float, limits: tuple[float, float]) -> np.ndarray:
    """Each run's signed margin to ``spec`` (negative: violated); see docs/falsify.md.

    ``capture``: (T - w - t_settle) / T when it settles (w the settling window), -e_final / 180 deg
    when it completes without settling (e_final the final LOS error, at least 0.01 deg), and
    -1 - (T - t_stop) / T when it stops early. ``envelope``: the smaller of the alpha and load-factor
    headrooms as fractions of their limits, (limit - peak) / limit.
    """
    status = np.asarray(status)
    if spec == "capture":
        settle = np.asarray(metrics["los_below_1deg_after_s"], dtype=float)
        final = np.asarray(metrics["final_los_error_deg"], dtype=float)
        stop = np.asarray(metrics["stop_time_s"], dtype=float)
        w = settling_window_s(duration_s)
        settled = (status == 0) & np.isfinite(settle)
        unsettled = -np.clip(np.nan_to_num(final, nan=180.0), 0.01, 180.0) / 180.0
        stopped = -1.0 - np.clip(duration_s - np.nan_to_num(stop, nan=0.0), 0.0, duration_s) / duration_s
        return np.where(
            settled, (duration_s - w - np.nan_to_num(settle)) / duration_s, np.where(status == 0, unsettled, stopped)
        )
    if spec == "envelope":
        alpha_lim, load_lim = limits
        alpha = np.asarray(metrics["peak_alpha_deg"], dtype=float)
        load = np.asarray(metrics["peak_load_factor_g"], dtype=float)
        return np.nan_to_num(np.minimum((alpha_lim - alpha) / alpha_lim, (load_lim - load) / load_lim), nan=-1.0)
    raise ValueError(f"--spec must be one of {', '.join(SPECS)}; got {spec!r}")


def law_limits(law) -> tuple[float, float]:
    """(alpha deg, load factor g) the envelope spec holds a law to: its own, else the airframe's."""
    params = law.params
    return (
        float(getattr(params, "alpha_max_deg", AIRFRAME_ALPHA_DEG)),
        float(getattr(params, "load_factor_max_g", AIRFRAME_LOAD_FACTOR_G)),
    )


def scenario_at(base, values: dict):
    """The base scenario with ``values`` (``{path: value}``) set; ``ValueError`` when invalid."""
    from smigc.scenario import scenario_from_dict

    data = base.model_dump(mode="python")
    for path, value in values.items():
        set_path(data, path, value)
    return scenario_from_dict(data, source="falsify")


def _search(base, law, box, spec, budget, sampler, seed, generation, limits, progress, label):
    """One search: (rows, flights wall s); each row a trial's values, margin, status and metrics."""
    import optuna

    from smigc.result import status_from_code
    from smigc.studies import batch

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(direction="minimize", sampler=make_sampler(sampler, seed, False))
    distributions = {
        d.path: optuna.distributions.FloatDistribution(*d.args)
        if d.kind == "uniform"
        else optuna.distributions.CategoricalDistribution(list(d.args))
        for d in box
    }
    duration = base.simulation.duration_s
    rows, flights_s = [], 0.0
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=budget, unit="run", desc=label, leave=False)
    try:
        while len(rows) < budget:
            asked = [study.ask(distributions) for _ in range(min(generation, budget - len(rows)))]
            flown, scenarios = [], []
            for t in asked:
                try:
                    scenarios.append(scenario_at(base, t.params))
                    flown.append(t)
                except ValueError as exc:
                    study.tell(t, state=optuna.trial.TrialState.FAIL)
                    rows.append(
                        {
                            "number": t.number,
                            **t.params,
                            "margin": math.nan,
                            "status": "invalid",
                            "error": str(exc).splitlines()[0],
                        }
                    )
            if scenarios:
                result = batch.run(scenarios, controller=law)
                flights_s += result.wall_time_s
                m = margins(spec, result.status, result.metrics, duration, limits)
                for j, t in enumerate(flown):
                    code = int(result.status[j])
                    study.tell(t, float(m[j]))
                    rows.append(
                        {
                            "number": t.number,
                            **t.params,
                            "margin": float(m[j]),
                            "status": status_from_code(code).label if code >= -1 else "not_flown",
                            "error": result.messages[j] if code != 0 else "",
                            **{
                                k: float(result.metrics[k][j])
                                for k in (
                                    "los_below_1deg_after_s",
                                    "final_los_error_deg",
                                    "peak_alpha_deg",
                                    "peak_load_factor_g",
                                    "stop_time_s",
                                )
                            },
                        }
                    )
            if bar is not None:
                bar.update(len(asked))
                flown_margins = [r["margin"] for r in rows if r["margin"] == r["margin"]]
                if flown_margins:
                    bar.set_postfix_str(f"min margin {min(flown_margins):+.3f}")
    finally:
        if bar is not None:
            bar.close()
    return rows, flights_s


def _first_falsified(rows) -> int | None:
    return next((i for i, r in enumerate(rows) if r["margin"] < 0.0), None)


def falsify(
    base,
    law_spec: str,
    box: tuple[Dispersion, ...],
    *,
    spec: str,
    budget: int,
    out: str | Path,
    sampler: str = "cmaes",
    seed: int = 0,
    generation: int | None = None,
    compare_random: bool = True,
    progress: bool = False,
    report: Callable[[str], None] | None = None,
) -> dict:
    """Search ``box`` for ``law_spec``'s smallest ``spec`` margin; write trials, worst.toml and the summary.

    Returns the summary (also ``out/summary.json``); ``worst`` holds the worst case's values.
    The same ``budget`` on uniform random sampling (``compare_random``) is reported beside it.
    """
    import pandas as pd

    if spec not in SPECS:
        raise ValueError(f"--spec must be one of {', '.join(SPECS)}; got {spec!r}")
    if budget < 1:
        raise ValueError(f"--budget must be >= 1, got {budget}")
    if sampler not in SAMPLERS:
        raise ValueError(f"--sampler must be one of {', '.join(SAMPLERS)}; got {sampler!r}")
    if seed < 0:
        raise ValueError(f"--seed must be >= 0, got {seed}")
    law = base.law(law_spec)
    limits = law_limits(law)
    generation = generation or default_generation(sampler, len(box))
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    rows, flights_s = _search(base, law, box, spec, budget, sampler, seed, generation, limits, progress, "search")
    flown = [r for r in rows if r["margin"] == r["margin"]]
    if not flown:
        raise ValueError("every scenario the search tried was invalid: narrow the box")
    worst = min(flown, key=lambda r: (r["margin"], r["number"]))
    random_rows: list = []
    if compare_random:
        random_rows, random_s = _search(
            base, law, box, spec, budget, "random", seed, generation, limits, progress, "random"
        )
        flights_s += random_s
    frame = pd.DataFrame([{"search": "search", **r} for r in rows] + [{"search": "random", **r} for r in random_rows])
    frame.to_parquet(out / TRIALS_FILE, index=False)
    worst_values = {d.path: worst[d.path] for d in box}
    write_scenario_toml(
        out / WORST_FILE,
        scenario_at(base, worst_values),
        f"{base.name}-worst",
        law_spec,
        law,
        "written by smigc falsify: the worst case found, flown by the law searched",
    )
    random_flown = [r["margin"] for r in random_rows if r["margin"] == r["margin"]]
    summary = {
        "law": law.name,
        "spec": spec,
        "spec_text": SPECS[spec],
        "limits": {"alpha_deg": limits[0], "load_factor_g": limits[1]},
        "box": {d.path: d.to_dict() for d in box},
        "budget": budget,
        "sampler": sampler,
        "seed": seed,
        "falsified": worst["margin"] < 0.0,
        "min_margin": worst["margin"],
        "first_falsified_trial": _first_falsified(rows),
        "falsifying_trials": sum(r["margin"] < 0.0 for r in flown),
        "worst": {**worst_values, "status": worst["status"], "margin": worst["margin"], "message": worst["error"]},
        "random": {
            "min_margin": min(random_flown) if random_flown else None,
            "first_falsified_trial": _first_falsified(random_rows),
            "falsifying_trials": sum(m < 0.0 for m in random_flown),
        }
        if compare_random
        else None,
        "invalid_trials": sum(r["status"] == "invalid" for r in rows),
        "wall_time_s": time.perf_counter() - start,
        "flights_wall_time_s": flights_s,
    }
    write_json(out / SUMMARY_FILE, summary)
    return summary
