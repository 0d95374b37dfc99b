"""What the searches share (``smigc tune``, ``smigc falsify``): Optuna samplers seeded, the
size of a generation, storages opened with a clear error, and JSON written whole."""

from __future__ import annotations

import json
import math
from pathlib import Path

SAMPLERS = ("tpe", "cmaes", "random")


def parse_interval(low_text: str, high_text: str, where: str) -> tuple[float, float]:
    """``LO`` and ``HI`` of a range given on the command line (``--param``, ``--range``): finite
    numbers with LO < HI, else ``ValueError`` naming ``where``."""
    try:
        low, high = float(low_text), float(high_text)
    except ValueError:
        raise ValueError(f"{where}: LO and HI must be numbers") from None
    if not (math.isfinite(low) and math.isfinite(high)):
        raise ValueError(f"{where}: LO and HI must be finite")
    if not low < high:
        raise ValueError(f"{where}: the range is empty or reversed (LO must be < HI; got {low:g}:{high:g})")
    return low, high


def make_sampler(name: str, seed: int, constraints: bool):
    """An Optuna sampler: ``tpe`` (multivariate), ``cmaes`` or ``random``, seeded.

    ``constraints``: the trials carry constraints (``Trial.set_constraint``), which only TPE
    models; another sampler is refused."""
    import optuna

    if name not in SAMPLERS:
        raise ValueError(f"--sampler must be one of {', '.join(SAMPLERS)}; got {name!r}")
    if constraints and name != "tpe":
        raise ValueError(f"[tune] constraints = true needs --sampler tpe (the {name} sampler takes no constraints)")
    if name == "tpe":
        return optuna.samplers.TPESampler(seed=seed, multivariate=True, n_startup_trials=10)
    if name == "cmaes":
        return optuna.samplers.CmaEsSampler(seed=seed, warn_independent_sampling=False)
    return optuna.samplers.RandomSampler(seed=seed)


def default_generation(sampler: str, n_params: int) -> int:
    """Candidates asked at once: CMA-ES's population (4 + 3 ln d), else 8."""
    if sampler == "cmaes":
        return 4 + int(3 * math.log(max(n_params, 1)))
    return 8


def open_storage(url: str):
    """An Optuna storage from a URL; ``ValueError`` naming ``--storage`` when it cannot be opened."""
    import optuna

    try:
        return optuna.storages.RDBStorage(url, engine_kwargs={"pool_pre_ping": True} if "sqlite" not in url else {})
    except Exception as exc:  # (sqlalchemy and drivers raise many kinds)
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise ValueError(f"--storage {url}: cannot be opened ({first})") from None


def without_none(value):
    """``value`` with every ``None`` left out of its tables (TOML has no null: an absent key is "off")."""
    if isinstance(value, dict):
        return {k: without_none(v) for k, v in value.items() if v is not None}
    if isinstance(value, list):
        return [without_none(v) for v in value]
    return value


def write_scenario_toml(path: Path, scenario, name: str, law_spec: str, law, header: str) -> None:
    """``scenario`` flown by ``law`` as a complete scenario file named ``name`` (``smigc run``
    takes it): ``best.toml`` of a study, ``worst.toml`` of a falsification. A law file is named
    by its absolute path, so that the file may move."""
    import tomli_w

    from smigc.laws.registry import resolve_law_spec
    from smigc.outputs import atomic

    data = without_none(scenario.model_dump(mode="json"))
    data["name"] = name
    kind = resolve_law_spec(law_spec, Path.cwd())
    data["controller"] = {"kind": kind, type(law).name: law.params.model_dump(mode="json")}
    atomic.write_text(path, f"# {header}\n" + tomli_w.dumps(data))


def write_json(path: Path, data: dict) -> None:
    """``data`` as indented JSON, NaN and infinities as ``null``, written atomically."""
    from smigc.outputs import atomic

    def clean(v):
        if isinstance(v, float) and not math.isfinite(v):
            return None
        if isinstance(v, dict):
            return {k: clean(x) for k, x in v.items()}
        if isinstance(v, (list, tuple)):
            return [clean(x) for x in v]
        return v

    atomic.write_text(path, json.dumps(clean(data), indent=2) + "\n")
