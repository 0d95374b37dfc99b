"""Dispersions: distributions over dotted scenario paths, sampled reproducibly.

A ``[dispersions]`` table maps dotted paths into the scenario (``"chaser.heading_deg"``,
``"target.maneuver.kind"``, ``"model.aero_scale"``, ``"geometry.range_m"`` ...) to one
distribution each: ``{ uniform = [low, high] }``, ``{ normal = [mean, sigma] }`` or
``{ choice = [a, b, ...] }``. Engagement ``i`` of a campaign with seed ``s`` draws from
``numpy.random.default_rng(SeedSequence([s, i]))`` in sorted path order, so a member's
sample never depends on how the campaign was cut into chunks or spread over workers.
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass

import numpy as np
from pydantic import BaseModel

from smigc.scenario import Scenario, scenario_from_dict, section_model, section_type

KINDS = ("uniform", "normal", "choice")
NORMAL_REACH = 10.0
"""A normal's draws stay within this many sigmas of its mean (numpy's 64-bit draws reach about 9)."""


@dataclass(frozen=True)
class Dispersion:
    """One distribution over one scenario path."""

    path: str
    kind: str
    args: tuple

    def sample(self, rng: np.random.Generator):
        """One draw (a float, or an element of the choice list)."""
        if self.kind == "uniform":
            return float(rng.uniform(self.args[0], self.args[1]))
        if self.kind == "normal":
            return float(rng.normal(self.args[0], self.args[1]))
        return self.args[int(rng.integers(len(self.args)))]

    def to_dict(self) -> dict:
        return {self.kind: list(self.args)}


def field_exists(path: str) -> bool:
    parts = path.split(".")
    if len(parts) >= 2 and parts[0] == "controller" and parts[1] != "kind":
        return _law_field_exists(parts[1], parts[2:])
    model: type[BaseModel] | None = Scenario
    for part in parts:
        if model is None or part not in model.model_fields:
            return False
        model = section_type(model.model_fields[part].annotation)
    return model is None


def _law_field_exists(law_name: str, rest: list[str]) -> bool:
    """``controller.<law>.<param>``: a parameter of a law smigc can find."""
    from smigc.laws.interface import LawError
    from smigc.laws.registry import law_class

    if len(rest) != 1:
        return False
    try:
        cls = law_class(law_name)
    except LawError:
        return False
    return rest[0] in cls.Params.model_fields


def _path_hint(path: str) -> str:
    """Valid fields at the deepest section that ``path`` reaches, and the nearest one."""
    parts = path.split(".")
    if section_model(parts) is not None:
        names = [n for n in section_model(parts).model_fields]
        return f"; [{path}] is a section: disperse one of its fields ({', '.join(names)})"
    depth = 0
    while depth < len(parts) - 1 and section_model(parts[: depth + 1]) is not None:
        depth += 1
    model = section_model(parts[:depth])
    if model is None:
        return ""
    names = [n for n in model.model_fields if n != "name"]
    where = f"[{'.'.join(parts[:depth])}]" if depth else "the scenario"
    hint = f"; fields of {where}: {', '.join(names)}"
    near = difflib.get_close_matches(parts[depth], names, n=1, cutoff=0.6)
    if near:
        hint += f" (did you mean `{'.'.join([*parts[:depth], near[0], *parts[depth + 1 :]])}`?)"
    return hint


def _number(value, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"{where}: expected a finite number, got {value!r}")
    return float(value)


def parse_dispersions(table: dict, *, source: str = "dispersions") -> tuple[Dispersion, ...]:
    """Validate a ``[dispersions]`` table; every error names the offending key."""
    if not isinstance(table, dict):
        raise ValueError(f"{source}: [dispersions] must be a table of 'path = {{ kind = [...] }}'")
    out = []
    for path in sorted(table):
        spec = table[path]
        where = f"{source}: dispersions.{path}"
        if path == "name" or not field_exists(path):
            raise ValueError(f"{where}: unknown parameter (not a field of the scenario){_path_hint(path)}")
        if path == "controller.kind":
            raise ValueError(f"{where}: the law is not dispersed; use --controller or --compare")
        if not isinstance(spec, dict) or len(spec) != 1:
            raise ValueError(f"{where}: give exactly one distribution, e.g. {{ uniform = [low, high] }}")
        ((kind, args),) = spec.items()
        if kind not in KINDS:
            raise ValueError(f"{where}: unknown distribution {kind!r} (expected {', '.join(KINDS)})")
        if not isinstance(args, list):
            raise ValueError(f"{where}: {kind} takes a list, got {args!r}")
        if kind == "uniform":
            if len(args) != 2:
                raise ValueError(f"{where}: uniform takes [low, high]")
            lo, hi = (_number(a, where) for a in args)
            if lo > hi:
                raise ValueError(f"{where}: uniform low {lo:g} is greater than high {hi:g}")
            if not math.isfinite(hi - lo):
                raise ValueError(f"{where}: uniform [{lo:g}, {hi:g}] is wider than the largest float")
            args = (lo, hi)
        elif kind == "normal":
            if len(args) != 2:
                raise ValueError(f"{where}: normal takes [mean, sigma]")
            mu, sigma = (_number(a, where) for a in args)
            if sigma < 0.0:
                raise ValueError(f"{where}: normal sigma must be >= 0, got {sigma:g}")
            if not math.isfinite(abs(mu) + NORMAL_REACH * sigma):
                raise ValueError(f"{where}: normal [{mu:g}, {sigma:g}] draws beyond the largest float")
            args = (mu, sigma)
        else:
            if not args:
                raise ValueError(f"{where}: choice needs at least one value")
            args = tuple(args)
        out.append(Dispersion(path, kind, args))
    return tuple(out)


def set_path(data: dict, path: str, value) -> None:
    node = data
    parts = path.split(".")
    for part in parts[:-1]:
        if node.get(part) is None:  # an optional section that is off ([wind] = None)
            node[part] = {}
        node = node[part]
    node[parts[-1]] = value


def engagement_seed(campaign_seed: int, index: int) -> int:
    """The engagement's own seed (also its sensor-noise seed), from the campaign seed."""
    return _seed_of(np.random.SeedSequence([campaign_seed, index]))


def stream_seed(campaign_seed: int, stream: int) -> int:
    """A campaign seed for a second, disjoint stream of members (a tuner's validation set)."""
    return _seed_of(np.random.SeedSequence([campaign_seed, stream]))


def _seed_of(sequence: np.random.SeedSequence) -> int:
    # generate_state does not change the sequence: the generator drawn from it is the same
    return int(sequence.generate_state(1, dtype=np.uint64)[0] >> np.uint64(12))


def sample_member(
    base: Scenario, dispersions: tuple[Dispersion, ...], campaign_seed: int, index: int
) -> tuple[dict, Scenario | str]:
    """Engagement ``index``: its sampled values and its scenario (or why it is invalid)."""
    sequence = np.random.SeedSequence([campaign_seed, index])
    rng = np.random.default_rng(sequence)
    values = {d.path: d.sample(rng) for d in dispersions}
    data = base.model_dump(mode="python")
    for path, value in values.items():
        set_path(data, path, value)
    own_seed = _seed_of(sequence)
    if "sensors.seed" not in values:
        data["sensors"]["seed"] = own_seed
    if data.get("turbulence") is not None and "turbulence.seed" not in values:
        data["turbulence"]["seed"] = own_seed  # every member its own air
    try:
        return values, scenario_from_dict(data, source=f"engagement {index}")
    except ValueError as exc:
        return values, str(exc)


def check_against(base: Scenario, dispersions: tuple[Dispersion, ...], *, source: str = "dispersions") -> None:
    """Reject dispersions whose values cannot fit their field (e.g. text for a number).

    Each choice value, the uniform bounds and the normal mean are tried on the nominal
    scenario; a value that fails validation is a bad spec, named by its key.
    """
    for d in dispersions:
        trial = d.args if d.kind == "choice" else (d.args[0],) if d.kind == "normal" else d.args
        for value in trial:
            data = base.model_dump(mode="python")
            set_path(data, d.path, value)
            try:
                scenario_from_dict(data)
            except ValueError as exc:
                msg = str(exc).split(": ", 1)[-1]
                if d.kind != "choice" and "expected an integer" in msg:
                    msg += f"; {d.kind} draws real numbers: give an integer field a choice = [...]"
                shown = f"{value:g}" if isinstance(value, float) else repr(value)
                raise ValueError(f"{source}: dispersions.{d.path}: value {shown} does not fit: {msg}") from None
