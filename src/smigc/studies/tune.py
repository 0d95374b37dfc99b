"""Tuning a law: an Optuna study whose every generation of candidates flies as one batch.

The method, and what it cannot do, is in ``docs/tune.md``. In short:

- **Common random numbers.** Every trial flies the same ``members`` engagements, drawn once from
  the campaign's dispersions and seed; ``validation_members`` more are drawn from a disjoint
  stream (:data:`smigc.studies.flyers.VALIDATION_STREAM`) and never shown to the sampler. Trial 0 is the law's
  defaults (its ``[controller.<law>]`` table in the campaign file, else its ``Params``).
- **The cost** of a trial is the mean over its members of :func:`member_costs` (seconds): the
  time after which the LOS error stays below 1 deg; a completed run that never settles costs
  ``never_settled_cost_s`` (default: the run's duration, more than any capture), a run that
  stops (or cannot be flown) ``stop_cost_s`` (default: twice the duration); alpha and load
  factor beyond the limits add a penalty in proportion to the excess.
- **A generation** of ``generation`` candidates is asked of the sampler at once and flown as
  one batch (candidates x members) through :func:`smigc.studies.batch.run`.
- **The study** lives in an Optuna storage (SQLite ``DIR/study.db`` by default), so it can be
  resumed, shared between machines (a PostgreSQL URL) and opened with ``optuna-dashboard``.
"""

from __future__ import annotations

import json
import math
import re
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import Field

from smigc.config_base import StrictModel
from smigc.engine.metrics import AIRFRAME_ALPHA_DEG, AIRFRAME_LOAD_FACTOR_G
from smigc.laws.interface import Law, LawError
from smigc.studies.dispersions import Dispersion
from smigc.studies.flyers import DaskFlyer, draw_members, fly, split_by_law
from smigc.studies.search import (
    default_generation,
    make_sampler,
    open_storage,
    parse_interval,
    write_json,
    write_scenario_toml,
)

STUDY_FILE = "study.db"
TRIALS_FILE = "trials.parquet"
BEST_FILE = "best.toml"
SUMMARY_FILE = "summary.json"
WITHIN_FRACTION = 0.05
"""``trials_to_within_5pct`` counts the trials until the best so far is within 5 % of the best."""

_PARAM = re.compile(r"^([A-Za-z_]\w*)(?:\[(\d+)\])?$")


class CostConfig(StrictModel):
    """The ``[tune]`` table: how a member's flight is scored, seconds (lower is better)."""

    settle_metric: Literal["los_below_1deg_after_s", "los_below_5deg_after_s", "los_below_0p2deg_after_s"] = (
        "los_below_1deg_after_s"
    )
    never_settled_cost_s: float | None = Field(
        None, gt=0.0, le=1e6, description="a completed run that never settles; default: the run's duration"
    )
    stop_cost_s: float | None = Field(
        None, gt=0.0, le=1e6, description="a run that stops early or is not flown; default: twice the duration"
    )
    alpha_limit_deg: float | None = Field(
        None, gt=0.0, le=90.0, description="default: the law's alpha_max_deg, else the airframe's 25 deg"
    )
    load_factor_limit_g: float | None = Field(
        None, gt=0.0, le=30.0, description="default: the law's load_factor_max_g, else the airframe's 9 g"
    )
    alpha_penalty_s_per_deg: float = Field(2.0, ge=0.0, le=1e6)
    load_factor_penalty_s_per_g: float = Field(10.0, ge=0.0, le=1e6)
    constraints: bool = Field(
        False, description="also give Optuna the limits as constraints (peak alpha, peak n); tpe only"
    )

    def resolved(self, law: Law, duration_s: float) -> dict:
        """Every number of the cost, with the defaults filled in for ``law`` and the run's duration."""
        params = law.params
        alpha = self.alpha_limit_deg or float(getattr(params, "alpha_max_deg", AIRFRAME_ALPHA_DEG))
        load = self.load_factor_limit_g or float(getattr(params, "load_factor_max_g", AIRFRAME_LOAD_FACTOR_G))
        return {
            "settle_metric": self.settle_metric,
            "never_settled_cost_s": self.never_settled_cost_s or float(duration_s),
            "stop_cost_s": self.stop_cost_s or 2.0 * float(duration_s),
            "alpha_limit_deg": alpha,
            "load_factor_limit_g": load,
            "alpha_penalty_s_per_deg": self.alpha_penalty_s_per_deg,
            "load_factor_penalty_s_per_g": self.load_factor_penalty_s_per_g,
            "constraints": self.constraints,
        }


COST_RULE = (
    "per member: the settling time of settle_metric (s) if the run completed and settled; never_settled_cost_s "
    "if it completed and never settled; stop_cost_s if it stopped early or was not flown; plus "
    "alpha_penalty_s_per_deg x (peak alpha - alpha_limit_deg)+ and load_factor_penalty_s_per_g x "
    "(peak load factor - load_factor_limit_g)+. A trial's cost is the mean over its members."
)
"""The cost in words, written into summary.json."""


def member_costs(status: np.ndarray, metrics: dict[str, np.ndarray], cost: dict) -> dict[str, np.ndarray]:
    """Each member's cost and its parts (arrays over members), from a batch's status and metrics.

    Parameters
    ----------
    status
        Status codes (0 completed; the batch's ``NOT_FLOWN`` for a member that could not fly).
    metrics
        The batch's metrics (``settle_metric``, ``peak_alpha_deg``, ``peak_load_factor_g``).
    cost
        :meth:`CostConfig.resolved`.
    """
    from smigc.result import Status

    completed = np.asarray(status) == int(Status.COMPLETED)
    settle = np.asarray(metrics[cost["settle_metric"]], dtype=float)
    settled = completed & np.isfinite(settle)
    base = np.where(
        settled, np.nan_to_num(settle), np.where(completed, cost["never_settled_cost_s"], cost["stop_cost_s"])
    )
    alpha_excess = np.nan_to_num(np.maximum(np.asarray(metrics["peak_alpha_deg"]) - cost["alpha_limit_deg"], 0.0))
    load_excess = np.nan_to_num(
        np.maximum(np.asarray(metrics["peak_load_factor_g"]) - cost["load_factor_limit_g"], 0.0)
    )
    alpha_pen = cost["alpha_penalty_s_per_deg"] * alpha_excess
    load_pen = cost["load_factor_penalty_s_per_g"] * load_excess
    return {
        "cost_s": base + alpha_pen + load_pen,
        "settled": settled,
        "completed": completed,
        "alpha_penalty_s": alpha_pen,
        "load_factor_penalty_s": load_pen,
    }


def trial_summary(status: np.ndarray, metrics: dict[str, np.ndarray], cost: dict) -> dict:
    """A trial's cost (mean over members, s) and its parts, as plain numbers for the study's files."""
    from smigc.result import status_from_code

    parts = member_costs(status, metrics, cost)
    n = len(status)
    settle = np.asarray(metrics[cost["settle_metric"]], dtype=float)[parts["settled"]]
    counts: dict[str, int] = {}
    for code in status:
        label = status_from_code(int(code)).label if code >= -1 else "not_flown"
        counts[label] = counts.get(label, 0) + 1
    peak_alpha = np.asarray(metrics["peak_alpha_deg"], dtype=float)
    peak_load = np.asarray(metrics["peak_load_factor_g"], dtype=float)
    return {
        "cost": float(np.mean(parts["cost_s"])),
        "settled": int(parts["settled"].sum()),
        "never_settled": int((parts["completed"] & ~parts["settled"]).sum()),
        "stopped": int(n - parts["completed"].sum()),
        "median_settle_s": float(np.median(settle)) if settle.size else math.nan,
        "alpha_penalty_s": float(np.mean(parts["alpha_penalty_s"])),
        "load_factor_penalty_s": float(np.mean(parts["load_factor_penalty_s"])),
        "peak_alpha_deg": float(np.nanmax(peak_alpha)) if np.isfinite(peak_alpha).any() else math.nan,
        "peak_load_factor_g": float(np.nanmax(peak_load)) if np.isfinite(peak_load).any() else math.nan,
        "status": counts,
    }


@dataclass(frozen=True)
class SearchParam:
    """One tuned parameter: ``name`` (``field`` or ``field[i]``), its range and scale."""

    name: str
    low: float
    high: float
    log: bool = False

    def to_dict(self) -> dict:
        return {"low": self.low, "high": self.high, "log": self.log}


def parse_param(text: str) -> SearchParam:
    """``NAME=LO:HI[:log]`` (``--param``), checked as a range: ``ValueError`` naming it."""
    where = f"--param {text!r}"
    name, sep, rest = text.partition("=")
    parts = rest.split(":")
    if not sep or len(parts) not in (2, 3) or not name.strip():
        raise ValueError(f"{where}: expected NAME=LO:HI or NAME=LO:HI:log")
    if len(parts) == 3 and parts[2].strip() not in ("log", "linear"):
        raise ValueError(f"{where}: the scale is 'log' or 'linear', got {parts[2]!r}")
    low, high = parse_interval(parts[0], parts[1], where)
    log = len(parts) == 3 and parts[2].strip() == "log"
    if log and low <= 0.0:
        raise ValueError(f"{where}: a log range needs LO > 0, got {low:g}")
    return SearchParam(name.strip(), low, high, log)


def law_with(law_cls: type[Law], table: dict, values: dict[str, float]) -> Law:
    """``law_cls`` with ``table`` (its ``[controller.<law>]`` parameters) and the tuned ``values``
    (``{"k_per_s": 12.0, "slow_gains_rps[1]": 3.0}``) set; ``LawError`` names a bad value."""
    data = dict(table)
    defaults = law_cls.Params()
    for name, value in values.items():
        field, index = _split(name)
        if index is None:
            data[field] = float(value)
        else:
            vector = list(data.get(field, getattr(defaults, field)))
            vector[index] = float(value)
            data[field] = vector
    return law_cls(data)


def _split(name: str) -> tuple[str, int | None]:
    m = _PARAM.match(name)
    if m is None:
        return name, None
    return m.group(1), None if m.group(2) is None else int(m.group(2))


def tunable_names(law_cls: type[Law]) -> list[str]:
    """Every parameter ``--param`` may name: each number, and each element of a vector of numbers."""
    defaults = law_cls.Params()
    names = []
    for field in law_cls.Params.model_fields:
        value = getattr(defaults, field)
        if isinstance(value, bool):
            continue
        if isinstance(value, (int, float)):
            names.append(field)
        elif isinstance(value, (list, tuple)) and all(isinstance(v, (int, float)) for v in value):
            names += [f"{field}[{i}]" for i in range(len(value))]
    return names


def search_space(law_cls: type[Law], given: list[str] | tuple[str, ...] = ()) -> dict[str, SearchParam]:
    """The parameters a study varies: the law's declared ``search_space``, or exactly those given
    as ``--param`` (which override the declared ranges). Each range's ends are checked against
    the law's ``Params`` constraints; ``ValueError`` names the parameter at fault."""
    import difflib

    if given:
        space = {}
        names = tunable_names(law_cls)
        for text in given:
            p = parse_param(text)
            if p.name not in names:
                near = difflib.get_close_matches(p.name, names, n=1, cutoff=0.5)
                hint = f"; did you mean {near[0]!r}?" if near else ""
                raise ValueError(
                    f"--param {p.name}: not a tunable parameter of law {law_cls.name}{hint} "
                    f"(its parameters: {', '.join(names)})"
                )
            if p.name in space:
                raise ValueError(f"--param {p.name}: given twice")
            space[p.name] = p
    else:
        space = {name: SearchParam(name, *spec) for name, spec in law_cls.search_space.items()}
        if not space:
            raise ValueError(
                f"--controller {law_cls.name}: the law declares no search space; give --param NAME=LO:HI[:log] "
                f"(its parameters: {', '.join(tunable_names(law_cls))})"
            )
    for p in space.values():
        for end in (p.low, p.high):
            try:
                law_with(law_cls, {}, {p.name: end})
            except LawError as exc:
                raise ValueError(
                    f"--param {p.name}={p.low:g}:{p.high:g}: {end:g} is outside the law's constraints ({exc})"
                ) from None
    return space


@dataclass(frozen=True)
class TuneSetup:
    """What determines a study (checked again on ``--resume``)."""

    source: str
    law: str
    members: int
    validation_members: int
    seed: int
    sampler: str
    sampler_seed: int
    space: dict
    cost: dict
    campaign: dict

    def to_json(self) -> dict:
        return {
            "source": self.source,
            "law": self.law,
            "members": self.members,
            "validation_members": self.validation_members,
            "seed": self.seed,
            "sampler": self.sampler,
            "sampler_seed": self.sampler_seed,
            "space": self.space,
            "cost": self.cost,
            "campaign": self.campaign,
        }


def tune(
    base,
    dispersions: tuple[Dispersion, ...],
    law_spec: str,
    *,
    trials: int,
    members: int,
    validation_members: int = 0,
    params: list[str] | tuple[str, ...] = (),
    sampler: str = "tpe",
    seed: int = 0,
    sampler_seed: int | None = None,
    cost: CostConfig | None = None,
    out: str | Path,
    storage: str | None = None,
    resume: bool = False,
    generation: int | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    source: str = "",
    progress: bool = False,
    report: Callable[[str], None] | None = None,
) -> dict:
    """Tune ``law_spec`` on ``members`` engagements of a campaign; write the study's files into ``out``.

    ``seed`` draws the members; ``sampler_seed`` (default: ``seed``) seeds the sampler, so studies
    of one set of members can differ only in the sampler's draws. Returns the summary (also
    ``out/summary.json``). ``trials`` counts completed trials in
    all, trial 0 (the defaults) included: with ``resume`` the study goes on to that count.
    Raises ``ValueError`` naming the option at fault; ``KeyboardInterrupt`` leaves a study that
    resumes (its unfinished trials are marked failed). With ``workers`` (a local Dask cluster of
    that many processes; 0: one per core) or ``scheduler`` (a Dask scheduler's address) the
    generations fly on Dask (:class:`smigc.studies.flyers.DaskFlyer`), else on this process's threads.
    """
    import optuna

    from smigc.studies.campaign_files import folder_lock

    if trials < 1:
        raise ValueError(f"--trials must be >= 1, got {trials}")
    if members < 1:
        raise ValueError(f"--members must be >= 1, got {members}")
    if validation_members < 0:
        raise ValueError(f"--validation-members must be >= 0, got {validation_members}")
    if seed < 0:
        raise ValueError(f"--seed must be >= 0, got {seed}")
    sampler_seed = seed if sampler_seed is None else sampler_seed
    if sampler_seed < 0:
        raise ValueError(f"--sampler-seed must be >= 0, got {sampler_seed}")
    if generation is not None and generation < 1:
        raise ValueError(f"--generation must be >= 1, got {generation}")
    if workers is not None and workers < 0:
        raise ValueError(f"--workers must be >= 0, got {workers}")
    if workers is not None and scheduler is not None:
        raise ValueError("give --workers or --scheduler, not both")
    cost = cost or CostConfig()
    say = report or (lambda message: None)
    defaults_law = base.law(law_spec)
    law_cls = type(defaults_law)
    table = defaults_law.params.model_dump(mode="python")
    space = search_space(law_cls, params)
    resolved = cost.resolved(defaults_law, base.simulation.duration_s)
    sampler_obj = make_sampler(sampler, sampler_seed, cost.constraints)
    generation = generation or default_generation(sampler, len(space))

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    setup = TuneSetup(
        source=source,
        law=law_cls.name,
        members=members,
        validation_members=validation_members,
        seed=seed,
        sampler=sampler,
        sampler_seed=sampler_seed,
        space={name: p.to_dict() for name, p in space.items()},
        cost=resolved,
        campaign={
            "base": base.model_dump(mode="json"),
            "dispersions": {d.path: d.to_dict() for d in dispersions},
        },
    )
    url = storage or f"sqlite:///{(out / STUDY_FILE).resolve()}"
    with folder_lock(out):
        study_name = "smigc-tune"
        store = open_storage(url)
        if storage is None:  # this process owns DIR/study.db: read it from memory
            from smigc.studies.mirror import MirroredStorage

            store = MirroredStorage(store)
        existing = [s.study_name for s in optuna.study.get_all_study_summaries(store, include_best_trial=False)]
        if study_name in existing and not resume:
            raise ValueError(
                f"--out {out}: it already holds a study ({url}); continue it with --resume, or choose another folder"
            )
        if resume and study_name not in existing:
            raise ValueError(f"--resume: there is no study in {url} to resume")
        optuna.logging.set_verbosity(optuna.logging.WARNING)
        study = optuna.create_study(
            study_name=study_name, storage=store, direction="minimize", sampler=sampler_obj, load_if_exists=True
        )
        if resume:
            _check_same(study.user_attrs.get("setup"), setup.to_json())
            for t in study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.RUNNING,)):
                study.tell(t.number, state=optuna.trial.TrialState.FAIL)  # an interrupted generation
            done = len(study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,)))
            study.sampler = make_sampler(sampler, sampler_seed + done, cost.constraints)
        else:
            study.set_user_attr("setup", setup.to_json())
            study.set_user_attr("smigc_version", _version())

        train = draw_members(base, dispersions, seed, members)
        if not train:
            raise ValueError("--members: every sampled member is an invalid scenario (see `smigc montecarlo`)")
        if len(train) < members:
            say(f"{members - len(train)} of {members} training members are invalid scenarios and are left out")
        start = time.perf_counter()
        if workers is not None or scheduler is not None:
            from smigc.laws.registry import resolve_law_spec
            from smigc.studies.montecarlo import close_dask, dask_client

            client, cluster, threads = dask_client(workers, scheduler)
            remote = DaskFlyer(client, setup.campaign, seed, members, resolve_law_spec(law_spec, Path.cwd()), threads)
            interrupted = False
            try:
                flights_s = _run_trials(
                    study, law_cls, table, space, train, resolved, trials, generation, defaults_law, progress, remote
                )
            except KeyboardInterrupt:
                interrupted = True
                raise
            finally:
                close_dask(client, cluster, interrupted)
        else:
            flights_s = _run_trials(
                study, law_cls, table, space, train, resolved, trials, generation, defaults_law, progress
            )
        summary = _finish(
            study,
            law_spec,
            law_cls,
            table,
            space,
            base,
            dispersions,
            seed,
            validation_members,
            resolved,
            setup,
            out,
            url,
        )
        summary["wall_time_s"] = time.perf_counter() - start
        summary["flights_wall_time_s"] = flights_s + summary.pop("_validation_flight_s")
        write_json(out / SUMMARY_FILE, summary)
    return summary


def _version() -> str:
    from smigc import __version__

    return __version__


def _check_same(old: dict | None, new: dict) -> None:
    if old is None:
        raise ValueError("--resume: the study holds no smigc setup (was it written by smigc tune?)")
    differs = [key for key in new if old.get(key) != json.loads(json.dumps(new[key]))]
    if differs:
        raise ValueError(
            f"--resume: the study was started with other {', '.join(differs)}; give the same options, "
            "or start a new study in another --out"
        )


def _run_trials(
    study, law_cls, table, space, train, cost, trials, generation, defaults_law, progress, remote=None
) -> float:
    """Ask, fly and tell generations until ``trials`` trials are complete; returns the flights' wall s.

    Generations are pipelined: generation k + 1 is asked (TPE counts the k-th's running trials
    with its constant liar) while generation k flies on a worker thread (the compiled loop
    releases the GIL), and generation k is told before k + 2 is asked. The order of asks and
    tells is fixed, so a seed still gives the same study.
    """
    from concurrent.futures import ThreadPoolExecutor

    import optuna

    complete = optuna.trial.TrialState.COMPLETE
    done = len(study.get_trials(deepcopy=False, states=(complete,)))
    if done == 0:
        study.enqueue_trial({name: _value_of(defaults_law.params, name) for name in space}, skip_if_exists=False)
    distributions = {
        name: optuna.distributions.FloatDistribution(p.low, p.high, log=p.log) for name, p in space.items()
    }

    def ask(count: int):
        laws, flown = [], []
        for t in [study.ask(distributions) for _ in range(count)]:
            try:
                laws.append(law_with(law_cls, table, t.params))
                flown.append(t)
            except LawError as exc:  # a combination the law's own checks refuse
                t.set_user_attr("error", str(exc))
                study.tell(t, state=optuna.trial.TrialState.FAIL)
        return flown, laws

    def tell(flown, laws, result) -> float:
        status, metrics, wall = result
        for t, (st, me) in zip(flown, split_by_law(status, metrics, len(train), len(laws)), strict=True):
            s = trial_summary(st, me, cost)
            t.set_user_attr("parts", s)  # (one write: each attribute is a database round trip)
            if cost["constraints"]:  # feasible when <= 0: the worst member within the limits
                alpha, load = np.nan_to_num((s["peak_alpha_deg"], s["peak_load_factor_g"]), nan=1e3)
                t.set_constraint("alpha_excess_deg", float(alpha) - cost["alpha_limit_deg"])
                t.set_constraint("load_factor_excess_g", float(load) - cost["load_factor_limit_g"])
            study.tell(t, s["cost"])
        return wall

    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=trials, initial=min(done, trials), unit="trial", desc="trials", leave=False)
    flights_s = 0.0
    try:
        with ThreadPoolExecutor(max_workers=1, thread_name_prefix="smigc-tune") as flyer:
            pending = None
            while True:
                in_flight = len(pending[0]) if pending is not None else 0
                upcoming = None
                if done + in_flight < trials:
                    flown, laws = ask(min(generation, trials - done - in_flight))
                    if laws:
                        upcoming = (flown, laws, flyer.submit(remote or (lambda laws: fly(train, laws)), laws))
                if pending is not None:
                    flights_s += tell(pending[0], pending[1], pending[2].result())
                    done = len(study.get_trials(deepcopy=False, states=(complete,)))
                    if bar is not None:
                        bar.n = min(done, trials)
                        bar.set_postfix_str(f"best {study.best_value:.3f} s")
                        bar.refresh()
                pending = upcoming
                if pending is None and done >= trials:
                    break
    except KeyboardInterrupt:
        for t in study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.RUNNING,)):
            study.tell(t.number, state=optuna.trial.TrialState.FAIL)
        raise
    finally:
        if bar is not None:
            bar.close()
    return flights_s


def _value_of(params, name: str) -> float:
    field, index = _split(name)
    value = getattr(params, field)
    return float(value if index is None else value[index])


def _finish(
    study, law_spec, law_cls, table, space, base, dispersions, seed, n_validation, cost, setup, out, url
) -> dict:
    """Fly the defaults and the best on the validation members; write trials, best.toml, figures.

    The validation batch flies on a worker thread (the compiled loop releases the GIL) while
    this thread writes the files and draws the figures, which need only the study."""
    from concurrent.futures import ThreadPoolExecutor

    import optuna

    from smigc.outputs.tune_plots import write_figures

    complete = study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))
    best = min(complete, key=lambda t: (t.value, t.number))
    default = next(t for t in complete if t.number == min(c.number for c in complete))
    best_law = law_with(law_cls, table, best.params)
    default_law = law_with(law_cls, table, default.params)
    validation_cost = default_validation_cost = None
    validation_s = 0.0
    valid = draw_members(base, dispersions, seed, n_validation, validation=True) if n_validation else []
    with ThreadPoolExecutor(max_workers=1, thread_name_prefix="smigc-validation") as flyer:
        flight = flyer.submit(fly, valid, [default_law, best_law]) if valid else None
        frame = trials_frame(study, space)
        figures = write_figures(study, frame, space, out)
        if flight is not None:
            status, metrics, validation_s = flight.result()
            (s0, m0), (s1, m1) = split_by_law(status, metrics, len(valid), 2)
            default_validation_cost = trial_summary(s0, m0, cost)["cost"]
            validation_cost = trial_summary(s1, m1, cost)["cost"]
    frame.to_parquet(out / TRIALS_FILE, index=False)
    write_scenario_toml(
        out / BEST_FILE,
        base,
        f"{base.name}-tuned",
        law_spec,
        best_law,
        "written by smigc tune: the campaign's nominal scenario, flown by the best trial's law",
    )
    curve = best_so_far(frame)
    summary = {
        "law": law_cls.name,
        "storage": url,
        "trials": len(complete),
        "failed_trials": int((frame["state"] == "FAIL").sum()),
        "best_trial": best.number,
        "best_params": dict(best.params),
        "best_cost": best.value,
        "default_params": dict(default.params),
        "default_cost": default.value,
        "validation_cost": validation_cost,
        "default_validation_cost": default_validation_cost,
        "trials_to_within_5pct": trials_to_within(curve, WITHIN_FRACTION),
        "best_at_range_edge": at_range_edge(best.params, space),
        "best_so_far": curve,
        "best_parts": dict(best.user_attrs.get("parts", {})),
        "cost_rule": COST_RULE,
        "setup": {k: v for k, v in setup.to_json().items() if k != "campaign"},
        "_validation_flight_s": validation_s,
        "figures": figures,
    }
    return summary


EDGE_FRACTION = 0.01
"""A best value within 1 % of its range (in the range's own scale) is said to sit on its edge."""


def at_range_edge(values: dict[str, float], space: dict) -> list[str]:
    """The parameters whose best value sits on an edge of its range (the optimum may lie beyond)."""
    out = []
    for name, p in space.items():
        v = values.get(name)
        if v is None:
            continue
        lo, hi, x = (math.log(p.low), math.log(p.high), math.log(v)) if p.log else (p.low, p.high, v)
        if min(x - lo, hi - x) <= EDGE_FRACTION * (hi - lo):
            out.append(name)
    return out


def trials_frame(study, space: dict):
    """One row per trial (pandas): number, state, each parameter, cost and its parts, status counts."""
    import pandas as pd

    rows = []
    for t in study.get_trials(deepcopy=False):
        row = {"number": t.number, "state": t.state.name, "cost": t.value if t.value is not None else math.nan}
        for name in space:
            row[f"param_{name}"] = t.params.get(name, math.nan)
        for key, value in t.user_attrs.get("parts", {}).items():
            if key == "status":
                for label, count in value.items():
                    row[f"status_{label}"] = count
            elif key != "cost":
                row[key] = value
        if "error" in t.user_attrs:
            row["error"] = t.user_attrs["error"]
        rows.append(row)
    frame = pd.DataFrame(rows)
    status_cols = [c for c in frame.columns if c.startswith("status_")]
    frame[status_cols] = frame[status_cols].fillna(0).astype("int64")
    return frame


def best_so_far(frame) -> list[float]:
    """The best cost among the complete trials up to each complete trial, in trial order."""
    done = frame[frame["state"] == "COMPLETE"].sort_values("number")
    return [float(v) for v in np.minimum.accumulate(done["cost"].to_numpy())]


def trials_to_within(curve: list[float], fraction: float) -> int:
    """Complete trials until the best so far is within ``fraction`` of the final best (1 = the defaults)."""
    best = curve[-1]
    limit = best + fraction * abs(best)
    return next(i + 1 for i, v in enumerate(curve) if v <= limit)
