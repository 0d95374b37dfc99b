"""A campaign member is the scenario the documented recipe gives, computed here from scratch:
draws from ``default_rng(SeedSequence([seed, i]))`` in sorted path order, the engagement seed
from the same sequence, and the law set with :meth:`Scenario.with_controller`."""

from __future__ import annotations

import numpy as np
import pytest

from smigc.scenario import Scenario, load_scenario, scenario_from_dict
from smigc.studies import montecarlo as mc
from smigc.studies.dispersions import engagement_seed, parse_dispersions

TABLE = {
    "geometry.range_m": {"uniform": [2500.0, 3800.0]},
    "chaser.heading_deg": {"uniform": [-10.0, 10.0]},
    "chaser.speed_mps": {"choice": [154.0, 150.0, -5.0]},
    "target.maneuver.kind": {"choice": ["straight", "turn", "weave"]},
    "model.aero_scale": {"normal": [1.0, 0.03]},
    "controller.smigc.omega_n_rps": {"uniform": [0.8, 2.4]},
}
SEED = 21


def recipe(base: Scenario, index: int, law: str) -> tuple[dict, Scenario | str]:
    """The member as the module docstring and README describe it, without smigc's sampler."""
    rng = np.random.default_rng(np.random.SeedSequence([SEED, index]))
    values = {}
    for path in sorted(TABLE):
        ((kind, args),) = TABLE[path].items()
        if kind == "uniform":
            values[path] = float(rng.uniform(*args))
        elif kind == "normal":
            values[path] = float(rng.normal(*args))
        else:
            values[path] = args[int(rng.integers(len(args)))]
    data = base.model_dump(mode="python")
    for path, value in values.items():
        node = data
        *head, last = path.split(".")
        for part in head:
            if node.get(part) is None:
                node[part] = {}
            node = node[part]
        node[last] = value
    data["sensors"]["seed"] = int(
        np.random.SeedSequence([SEED, index]).generate_state(1, dtype=np.uint64)[0] >> np.uint64(12)
    )
    try:
        scenario = scenario_from_dict(data, source=f"engagement {index}")
    except ValueError as exc:
        return values, str(exc)
    return values, scenario.with_controller(law)


@pytest.fixture(scope="module")
def campaign():
    base = load_scenario("paper")
    return mc.Campaign(base, parse_dispersions(TABLE), 60, SEED, ("smigc", "ppg-di"), 7)


@pytest.mark.parametrize("law", ["smigc", "ppg-di", "ppg_di"])
def test_members_are_the_recipes_scenarios(campaign, law):
    invalid = 0
    for i in range(campaign.n):
        values, scenario = campaign.member(i, law)
        want_values, want = recipe(campaign.base, i, law)
        assert values == want_values, i
        if isinstance(want, str):
            invalid += 1
            assert scenario == want, i
            continue
        assert isinstance(scenario, Scenario)
        assert scenario == want, i
        assert scenario.sensors.seed == engagement_seed(SEED, i)
        assert scenario.controller.kind == ("ppg-di" if law == "ppg_di" else law)
    assert 0 < invalid < campaign.n  # the speed -5 m/s samples


def test_member_without_a_law_keeps_the_base_law(campaign):
    _, scenario = campaign.member(3)
    assert scenario.controller.kind == campaign.base.controller.kind
