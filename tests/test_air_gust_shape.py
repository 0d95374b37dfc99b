"""The discrete gust's two shapes against their formulas (docs/air.md section 7).

MIL-F-8785C 3.7.3 (and MATLAB's Discrete Wind Gust Model): v = 0 for x < 0,
v = (v_m / 2)(1 − cos(π x / d_m)) for 0 ≤ x ≤ d_m, v = v_m beyond: the default,
``"one-minus-cosine"``. The full bump ``"one-minus-cosine-bump"``: (v_m / 2)(1 − cos(2π x / d_m))
on [0, d_m], zero beyond. The values below are the formulas worked by hand, at x = 0, d_m / 4,
d_m / 2, d_m and beyond, through the same path a scenario takes (config -> pack -> kernel).
"""

from __future__ import annotations

import math

import pytest

from smigc.air import kernels as ak
from smigc.air.block import pack
from smigc.air.config import GustConfig
from smigc.scenario import scenario_from_dict

D_M = 120.0
D_FT = D_M / 0.3048
STANDARD = {0.0: 0.0, 0.25: (1.0 - math.sqrt(0.5)) / 2.0, 0.5: 0.5, 1.0: 1.0, 1.5: 1.0, 10.0: 1.0}
BUMP = {0.0: 0.0, 0.25: 0.5, 0.5: 1.0, 1.0: 0.0, 1.5: 0.0, 10.0: 0.0}


def _factor(shape: str | None, x_over_d: float) -> float:
    gust = GustConfig(length_m=D_M) if shape is None else GustConfig(length_m=D_M, shape=shape)
    params = pack(None, None, gust, 0.01)
    return ak.gust_factor(params[ak.AIRP.gust_shape], x_over_d * D_FT, params[ak.AIRP.gust_length_ft])


@pytest.mark.parametrize(("shape", "expected"), [(None, STANDARD), ("one-minus-cosine", STANDARD),
                                                 ("ramp", STANDARD), ("one-minus-cosine-bump", BUMP)])  # fmt: skip
def test_gust_shape_against_its_formula(shape, expected):
    for x_over_d, value in expected.items():
        assert _factor(shape, x_over_d) == pytest.approx(value, abs=1e-12), (shape, x_over_d)
    assert _factor(shape, -0.1) == 0.0  # nothing before the gust


def test_the_default_shape_is_the_standards_rise_to_a_plateau():
    assert GustConfig().shape == "one-minus-cosine"
    assert scenario_from_dict({"gust": {"start_s": 1.0}}).gust.shape == "one-minus-cosine"
    # held at v_m from d_m on, not back to zero
    assert _factor(None, 1.0) == _factor(None, 3.0) == 1.0


def test_an_unknown_shape_is_refused_naming_the_field():
    with pytest.raises(ValueError, match="shape"):
        scenario_from_dict({"gust": {"shape": "cosine"}})
