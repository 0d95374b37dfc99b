"""Each ``[sensors]`` noise field, set alone, moves exactly its own states, at its own scale.

The controller sees truth plus seeded white noise (scenario.py ``SensorConfig``): speed
(m/s), alpha/beta (deg), attitude (deg), body rates (deg/s) and position (m), each a
1-sigma. The engine works in the model's units, so the noise that reaches the 13-state
vector must be in ft/s, rad, rad, rad/s and ft. For each field on its own this checks that

* exactly the states of that channel move (the others, and the engine power, stay bit-equal),
* the spread over many steps is the field's sigma converted to model units (5 %; a units
  slip is a factor 3.28 or 57.3, a wrong channel a zero),
* the noise is linear in the sigma (twice the sigma, exactly twice the offsets),
* the entries of one channel are independent draws (not one draw copied to alpha and beta).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from smigc.scenario import scenario_from_dict


# --- the one internal entry point; repoint here when the engine's interface changes -----------
def measured_minus_truth(scenario, steps):
    """(seen - true) chaser state (13, model units) at each step in ``steps``, and the true state.

    Uses the sensor block's ``measure`` (what the controller sees) on the packed initial state.
    """
    from smigc import engine
    from smigc.engine import sensors
    from smigc.sim import pack

    packed = pack(scenario, "smigc")
    S, P = packed.state.copy(), packed.params.copy()
    out = np.empty(13)
    rows = []
    for k in steps:
        sensors.measure(S, P[engine.PARAMS.span("sensors")], k, out)
        rows.append(out - S[:13])
    return np.array(rows), S[:13].copy()


# ----------------------------------------------------------------------------------------------
FT = 0.3048
D2R = math.pi / 180.0
CHANNELS = {
    # field: (1-sigma in the scenario's unit, factor to model units, state indices it moves)
    "speed_mps": (2.0, 1.0 / FT, [0]),
    "alpha_beta_deg": (0.5, D2R, [1, 2]),
    "attitude_deg": (0.8, D2R, [3, 4, 5]),
    "rates_dps": (1.5, D2R, [6, 7, 8]),
    "position_m": (3.0, 1.0 / FT, [9, 10, 11]),
}
STEPS = range(0, 4000)


def _scenario(**sensors):
    return scenario_from_dict({"sensors": {"seed": 7, **sensors}})


def test_no_noise_sees_the_truth():
    """All sigmas 0: the controller sees the true state bit for bit."""
    diff, _ = measured_minus_truth(_scenario(), range(50))
    assert np.all(diff == 0.0)


@pytest.mark.parametrize("field", list(CHANNELS))
def test_each_field_moves_only_its_states(field):
    """Only the channel's states move; every other state (and the power) stays exact."""
    sigma, _, moved = CHANNELS[field]
    diff, _ = measured_minus_truth(_scenario(**{field: sigma}), STEPS)
    others = [i for i in range(13) if i not in moved]
    assert np.all(diff[:, others] == 0.0), (field, np.abs(diff[:, others]).max(axis=0))
    for i in moved:
        assert np.count_nonzero(diff[:, i]) == len(STEPS), (field, i)


@pytest.mark.parametrize("field", list(CHANNELS))
def test_each_field_has_its_sigma_in_model_units(field):
    """Zero mean and the sigma converted to ft/s, rad, rad/s or ft, over 4000 steps (5 %)."""
    sigma, to_model, moved = CHANNELS[field]
    diff, _ = measured_minus_truth(_scenario(**{field: sigma}), STEPS)
    want = sigma * to_model
    for i in moved:
        x = diff[:, i]
        assert abs(x.mean()) < 4.0 * want / math.sqrt(len(x)), (field, i, x.mean(), want)
        assert x.std() == pytest.approx(want, rel=0.05), (field, i)


@pytest.mark.parametrize("field", list(CHANNELS))
def test_noise_is_linear_in_the_sigma(field):
    """The same seed with twice the sigma gives twice the offsets (same draws), to the rounding
    of truth + noise (positions are ~6000 ft, so 1e-14 of the truth)."""
    sigma, _, moved = CHANNELS[field]
    one, truth = measured_minus_truth(_scenario(**{field: sigma}), range(200))
    two, _ = measured_minus_truth(_scenario(**{field: 2.0 * sigma}), range(200))
    atol = 1e-14 * (np.abs(truth[moved]).max() + 1.0)
    np.testing.assert_allclose(two[:, moved], 2.0 * one[:, moved], rtol=1e-12, atol=atol)


@pytest.mark.parametrize("field", [f for f, (_, _, moved) in CHANNELS.items() if len(moved) > 1])
def test_states_of_one_channel_get_independent_draws(field):
    """alpha and beta (or the three attitudes, rates, positions) are not one draw repeated."""
    sigma, _, moved = CHANNELS[field]
    diff, _ = measured_minus_truth(_scenario(**{field: sigma}), STEPS)
    corr = np.corrcoef(diff[:, moved].T)
    off = corr[~np.eye(len(moved), dtype=bool)]
    assert np.abs(off).max() < 0.1, (field, corr)


def test_seed_changes_the_draws_and_steps_differ():
    """Another seed gives other noise; successive steps are not the same draw."""
    a, _ = measured_minus_truth(_scenario(speed_mps=1.0), range(100))
    b, _ = measured_minus_truth(scenario_from_dict({"sensors": {"seed": 8, "speed_mps": 1.0}}), range(100))
    assert not np.allclose(a[:, 0], b[:, 0])
    assert abs(np.corrcoef(a[:-1, 0], a[1:, 0])[0, 1]) < 0.3
