"""Dispersions (parsing, sampling, geometry), model error and sensor noise.

Expected values are computed here from the spec (statistics, trigonometry) or from the
independent reference model in ``reference_f16.py``, never taken from ``smigc``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import smigc
from smigc import engine as E
from smigc.engine import sensors
from smigc.f16 import kernels
from smigc.f16.tables import packed_tables
from smigc.rng import noise_normal
from smigc.scenario import Scenario, load_scenario, scenario_from_dict
from smigc.sim import pack
from smigc.studies.dispersions import check_against, engagement_seed, parse_dispersions, sample_member

FT = 0.3048
BASE = load_scenario("paper")


def _scenario(**updates) -> Scenario:
    data = BASE.model_dump(mode="python")
    for key, value in updates.items():
        node = data
        parts = key.split(".")
        for part in parts[:-1]:
            node = node.setdefault(part, {})
        node[parts[-1]] = value
    return scenario_from_dict(data)


# --- parsing ---------------------------------------------------------------------------------

BAD_SPECS = [
    # (table, dotted key that the message must name, fragment of the reason)
    ({"chaser.speed_mps": {"gaussian": [154.0, 5.0]}}, "chaser.speed_mps", "gaussian"),
    ({"chaser.speed_mps": {"uniform": [200.0, 100.0]}}, "chaser.speed_mps", "greater"),
    ({"target.speed_mps": {"normal": [154.0, -1.0]}}, "target.speed_mps", "sigma"),
    ({"chaser.wingspan_m": {"uniform": [1.0, 2.0]}}, "chaser.wingspan_m", "unknown parameter"),
    ({"foo.bar": {"uniform": [1.0, 2.0]}}, "foo.bar", "unknown parameter"),
    ({"chaser": {"uniform": [1.0, 2.0]}}, "chaser", "unknown parameter"),
    ({"target.maneuver": {"choice": ["turn"]}}, "target.maneuver", "unknown parameter"),
    ({"name": {"choice": ["a", "b"]}}, "name", "unknown parameter"),
    ({"chaser.speed_mps": 154.0}, "chaser.speed_mps", "distribution"),
    ({"chaser.speed_mps": {"uniform": [1.0, 2.0], "normal": [1.0, 2.0]}}, "chaser.speed_mps", "exactly one"),
    ({"chaser.speed_mps": {"uniform": 5.0}}, "chaser.speed_mps", "list"),
    ({"chaser.speed_mps": {"uniform": [1.0]}}, "chaser.speed_mps", "[low, high]"),
    ({"chaser.speed_mps": {"normal": [1.0, 2.0, 3.0]}}, "chaser.speed_mps", "[mean, sigma]"),
    ({"chaser.speed_mps": {"uniform": [1.0, "x"]}}, "chaser.speed_mps", "number"),
    ({"chaser.speed_mps": {"uniform": [1.0, math.nan]}}, "chaser.speed_mps", "finite"),
    ({"chaser.speed_mps": {"normal": [True, 1.0]}}, "chaser.speed_mps", "number"),
    ({"chaser.speed_mps": {"choice": []}}, "chaser.speed_mps", "at least one"),
]


@pytest.mark.parametrize("table, key, fragment", BAD_SPECS, ids=[f"{k}-{f}" for _, k, f in BAD_SPECS])
def test_bad_spec_names_the_key(table, key, fragment):
    with pytest.raises(ValueError) as info:
        parse_dispersions(table, source="camp.toml")
    msg = str(info.value)
    assert f"dispersions.{key}:" in msg, msg
    assert fragment in msg, msg
    assert msg.startswith("camp.toml") and "\n" not in msg


def test_bad_spec_among_good_ones_is_named():
    table = {
        "chaser.heading_deg": {"uniform": [-5.0, 5.0]},
        "target.speed_mps": {"normal": [154.0, -0.5]},
        "model.aero_scale": {"normal": [1.0, 0.03]},
    }
    with pytest.raises(ValueError, match=r"dispersions\.target\.speed_mps: .*sigma"):
        parse_dispersions(table)


@pytest.mark.parametrize("table", [[1, 2], 3.0, "uniform", None])
def test_non_table_spec(table):
    with pytest.raises(ValueError) as info:
        parse_dispersions(table, source="camp.toml")
    assert "dispersions" in str(info.value) and str(info.value).startswith("camp.toml")


CHOICE_MISFITS = [
    ({"target.maneuver.kind": {"choice": ["straight", "loop"]}}, "target.maneuver.kind", "'loop'"),
    ({"chaser.speed_mps": {"choice": [154.0, "fast"]}}, "chaser.speed_mps", "'fast'"),
    ({"simulation.tables": {"choice": ["textbook", "nasa"]}}, "simulation.tables", "'nasa'"),
    ({"chaser.altitude_m": {"uniform": [-100.0, 500.0]}}, "chaser.altitude_m", "-100"),
    ({"geometry.los_elevation_deg": {"normal": [100.0, 1.0]}}, "geometry.los_elevation_deg", "100"),
]


@pytest.mark.parametrize("table, key, fragment", CHOICE_MISFITS, ids=[k for _, k, _ in CHOICE_MISFITS])
def test_value_that_does_not_fit_the_field_is_named(table, key, fragment):
    dispersions = parse_dispersions(table)  # well-formed ...
    with pytest.raises(ValueError) as info:  # ... but a value cannot be that field
        check_against(BASE, dispersions, source="camp.toml")
    msg = str(info.value)
    assert f"dispersions.{key}:" in msg and fragment in msg, msg


def test_good_spec_parses_in_sorted_order():
    table = {
        "target.maneuver.kind": {"choice": ["straight", "turn", "weave"]},
        "chaser.heading_deg": {"uniform": [-10.0, 10.0]},
        "model.aero_scale": {"normal": [1.0, 0.0]},
        "geometry.range_m": {"uniform": [3000.0, 3000.0]},
    }
    ds = parse_dispersions(table)
    assert [d.path for d in ds] == sorted(table)
    assert [d.kind for d in ds] == ["uniform", "uniform", "normal", "choice"]
    check_against(BASE, ds)
    values, s = sample_member(BASE, ds, 0, 0)
    assert isinstance(s, Scenario)
    assert values["model.aero_scale"] == 1.0 and s.model.aero_scale == 1.0  # sigma 0
    assert values["geometry.range_m"] == 3000.0  # low == high


# --- sampling --------------------------------------------------------------------------------

SPEC = parse_dispersions(
    {
        "chaser.heading_deg": {"normal": [3.0, 2.0]},
        "target.maneuver.turn_rate_dps": {"uniform": [-2.0, 6.0]},
        "target.maneuver.kind": {"choice": ["straight", "turn", "weave"]},
        "model.aero_scale": {"normal": [1.0, 0.05]},
    }
)


def test_sampling_is_deterministic_per_seed_and_index():
    a = sample_member(BASE, SPEC, 42, 17)
    b = sample_member(BASE, SPEC, 42, 17)
    assert a[0] == b[0] and a[1] == b[1]
    # the same index, computed after many others, alone, or in another order
    sequence = [sample_member(BASE, SPEC, 42, i)[0] for i in range(30)]
    assert sequence[17] == a[0]
    assert [sample_member(BASE, SPEC, 42, i)[0] for i in reversed(range(30))][::-1] == sequence
    assert sample_member(BASE, SPEC, 43, 17)[0] != a[0]
    assert len({v["chaser.heading_deg"] for v in sequence}) == 30


def test_sampled_values_land_in_the_scenario():
    for i in range(20):
        values, s = sample_member(BASE, SPEC, 1, i)
        assert s.chaser.heading_deg == values["chaser.heading_deg"]
        assert s.target.maneuver.turn_rate_dps == values["target.maneuver.turn_rate_dps"]
        assert s.target.maneuver.kind == values["target.maneuver.kind"]
        assert s.model.aero_scale == values["model.aero_scale"]
        # everything that is not dispersed stays the base's
        assert s.chaser.speed_mps == BASE.chaser.speed_mps and s.target.north_m == BASE.target.north_m
        assert s.controller == BASE.controller and s.simulation == BASE.simulation


def test_every_engagement_gets_its_own_recorded_seed():
    seeds = [engagement_seed(5, i) for i in range(200)]
    assert len(set(seeds)) == 200
    assert all(0 <= s < 2**52 for s in seeds)
    assert seeds == [engagement_seed(5, i) for i in range(200)]
    assert engagement_seed(6, 0) != seeds[0]
    for i in (0, 1, 199):
        _, s = sample_member(BASE, SPEC, 5, i)
        assert s.sensors.seed == seeds[i]  # the sensor-noise seed is the engagement's seed
    # a dispersed sensors.seed wins over the engagement seed
    ds = parse_dispersions({"sensors.seed": {"choice": [123]}})
    assert sample_member(BASE, ds, 5, 0)[1].sensors.seed == 123


def test_sample_statistics_match_the_spec():
    n = 2000
    draws = [sample_member(BASE, SPEC, 2024, i)[0] for i in range(n)]
    heading = np.array([d["chaser.heading_deg"] for d in draws])
    rate = np.array([d["target.maneuver.turn_rate_dps"] for d in draws])
    aero = np.array([d["model.aero_scale"] for d in draws])
    kinds = [d["target.maneuver.kind"] for d in draws]
    se = 1.0 / math.sqrt(n)
    # normal(3, 2)
    assert abs(heading.mean() - 3.0) < 4 * 2.0 * se
    assert abs(heading.std(ddof=1) - 2.0) < 4 * 2.0 * se / math.sqrt(2)
    assert abs(aero.mean() - 1.0) < 4 * 0.05 * se
    assert abs(aero.std(ddof=1) - 0.05) < 4 * 0.05 * se / math.sqrt(2)
    # the normal's tails: about 4.55 % beyond 2 sigma
    beyond = np.mean(np.abs(heading - 3.0) > 4.0)
    assert abs(beyond - 0.0455) < 4 * math.sqrt(0.0455 * 0.9545 / n)
    # uniform(-2, 6): inside the bounds, mean 2, std 8/sqrt(12), flat quartiles
    assert rate.min() >= -2.0 and rate.max() <= 6.0
    sd = 8.0 / math.sqrt(12.0)
    assert abs(rate.mean() - 2.0) < 4 * sd * se
    assert abs(rate.std(ddof=1) - sd) < 4 * 0.9 * sd * se  # var of a uniform's sd estimate < normal's
    for q in (0.25, 0.5, 0.75):
        frac = np.mean(rate < -2.0 + 8.0 * q)
        assert abs(frac - q) < 4 * math.sqrt(q * (1 - q) / n)
    # choice: every option, each about 1/3
    for option in ("straight", "turn", "weave"):
        frac = kinds.count(option) / n
        assert abs(frac - 1 / 3) < 4 * math.sqrt((1 / 3) * (2 / 3) / n)
    # the parameters are drawn independently of one another
    for a, b in ((heading, rate), (heading, aero), (rate, aero)):
        assert abs(np.corrcoef(a, b)[0, 1]) < 4 * se


def test_choice_of_one_value_and_non_float_values():
    ds = parse_dispersions(
        {"simulation.actuators": {"choice": [False]}, "simulation.tables": {"choice": ["textbook", "aerobench"]}}
    )
    seen = set()
    for i in range(40):
        values, s = sample_member(BASE, ds, 3, i)
        assert s.simulation.actuators is False and values["simulation.actuators"] is False
        seen.add(s.simulation.tables)
    assert seen == {"textbook", "aerobench"}


# --- geometry --------------------------------------------------------------------------------


def _offset(s: Scenario) -> np.ndarray:
    north, east, alt = s.target_position_m()
    c = s.chaser
    return np.array([north - c.north_m, east - c.east_m, alt - c.altitude_m])


def test_geometry_places_the_target_at_range_bearing_elevation():
    ds = parse_dispersions(
        {
            "geometry.range_m": {"uniform": [2500.0, 3800.0]},
            "geometry.los_bearing_deg": {"uniform": [-180.0, 180.0]},
            "geometry.los_elevation_deg": {"uniform": [-20.0, 25.0]},
            "chaser.north_m": {"uniform": [-3000.0, 3000.0]},
            "chaser.east_m": {"uniform": [-3000.0, 3000.0]},
            "chaser.altitude_m": {"uniform": [3000.0, 4000.0]},
        }
    )
    for i in range(40):
        values, s = sample_member(BASE, ds, 9, i)
        assert isinstance(s, Scenario), s
        d = _offset(s)
        rng = np.linalg.norm(d)
        bearing = math.degrees(math.atan2(d[1], d[0]))  # from north, positive east
        elevation = math.degrees(math.atan2(d[2], math.hypot(d[0], d[1])))  # positive up
        assert rng == pytest.approx(values["geometry.range_m"], rel=1e-12)
        assert bearing == pytest.approx(values["geometry.los_bearing_deg"], abs=1e-9)
        assert elevation == pytest.approx(values["geometry.los_elevation_deg"], abs=1e-9)
        g = s.initial_geometry()
        assert g == pytest.approx(
            (values["geometry.range_m"], values["geometry.los_bearing_deg"], values["geometry.los_elevation_deg"])
        )
        # the engine's target state (ft) is that point
        p = pack(s)
        np.testing.assert_allclose(
            p.state[E.ST.target : E.ST.target_heading_rad] * FT,
            [s.chaser.north_m + d[0], s.chaser.east_m + d[1], s.chaser.altitude_m + d[2]],
            rtol=1e-12,
            atol=1e-9,
        )


def test_flown_initial_range_is_the_dispersed_range():
    s = _scenario(**{"geometry.range_m": 2750.0, "geometry.los_bearing_deg": 40.0, "simulation.duration_s": 0.1})
    r = smigc.simulate(s)
    assert r.channels["range_m"][0] == pytest.approx(2750.0, rel=1e-9)
    north, east, alt = s.target_position_m()
    assert r.channels["target_north_m"][0] == pytest.approx(north, abs=1e-6)
    assert r.channels["target_east_m"][0] == pytest.approx(east, abs=1e-6)
    assert r.channels["target_altitude_m"][0] == pytest.approx(alt, abs=1e-6)


def test_range_alone_keeps_the_nominal_direction():
    s = _scenario(**{"geometry.range_m": 5000.0})
    c, t = BASE.chaser, BASE.target
    nominal = np.array([t.north_m - c.north_m, t.east_m - c.east_m, t.altitude_m - c.altitude_m])
    d = _offset(s)
    assert np.linalg.norm(d) == pytest.approx(5000.0, rel=1e-12)
    np.testing.assert_allclose(d / 5000.0, nominal / np.linalg.norm(nominal), rtol=1e-12, atol=1e-12)
    assert BASE.target_position_m() == (t.north_m, t.east_m, t.altitude_m)  # no geometry: as given


# --- model error -----------------------------------------------------------------------------


def _reference_perturbed(ref, x, u, xcg, aero, ctrl, mass, inertia, tables="textbook"):
    """The reference F-16 with the coefficients, mass and inertias of another aircraft.

    aero scales all six coefficients; ctrl the aileron/rudder terms of Cl and Cn and the
    elevator part CM(alpha, de) - CM(alpha, 0) of Cm; mass the mass; inertia all inertias
    (the engine's angular momentum stays, so every inertia-divided term scales 1/inertia).
    """
    tb = ref.tables(tables)
    vt, alpha, beta, phi, theta, psi, p, q, r, _n, _e, h, pa = (float(v) for v in x)
    th, de, da, dr = (float(v) for v in u)
    c1, c2, c3, c4, c5, c6, c7, c8, c9 = tb.c
    c3, c4, c7, c9 = c3 / inertia, c4 / inertia, c7 / inertia, c9 / inertia
    rm = tb.rm / mass
    mach, qbar = ref.atmosphere(vt, h)
    T = ref.thrust(tb, pa, h, mach)
    cx, cy, cz, cl, cm, cn = ref.coefficients(tb, vt, alpha, beta, p, q, r, de, da, dr, xcg)
    ad, bd = ref.RTOD * alpha, ref.RTOD * beta
    dl = ref.tab(tb, "DLDA", ad, bd) * da / 20.0 + ref.tab(tb, "DLDR", ad, bd) * dr / 30.0
    dn = ref.tab(tb, "DNDA", ad, bd) * da / 20.0 + ref.tab(tb, "DNDR", ad, bd) * dr / 30.0
    dm = ref.tab(tb, "CM", ad, de) - ref.tab(tb, "CM", ad, 0.0)
    cl, cm, cn = cl + (ctrl - 1.0) * dl, cm + (ctrl - 1.0) * dm, cn + (ctrl - 1.0) * dn
    cx, cy, cz, cl, cm, cn = (aero * c for c in (cx, cy, cz, cl, cm, cn))
    uu = vt * math.cos(alpha) * math.cos(beta)
    vv = vt * math.sin(beta)
    ww = vt * math.sin(alpha) * math.cos(beta)
    qS = qbar * tb.S
    g = tb.g
    ud = r * vv - q * ww - g * math.sin(theta) + rm * (qS * cx + T)
    vd = p * ww - r * uu + g * math.cos(theta) * math.sin(phi) + rm * qS * cy
    wd = q * uu - p * vv + g * math.cos(theta) * math.cos(phi) + rm * qS * cz
    vtd = (uu * ud + vv * vd + ww * wd) / vt
    ald = (uu * wd - ww * ud) / (uu * uu + ww * ww)
    btd = (vt * vd - vv * vtd) * math.cos(beta) / (uu * uu + ww * ww)
    L, M, N = qS * tb.b * cl, qS * tb.cbar * cm, qS * tb.b * cn
    pd = (c2 * p + c1 * r + c4 * tb.he) * q + c3 * L + c4 * N
    qd = (c5 * p - c7 * tb.he) * r + c6 * (r * r - p * p) + c7 * M
    rd = (c8 * p - c2 * r + c9 * tb.he) * q + c4 * L + c9 * N
    return [vtd, ald, btd, pd, qd, rd], (cx, cy, cz)


def _random_state(rng):
    h = rng.uniform(0.0, 40000.0)
    vt = rng.uniform(350.0, 900.0)
    x = np.array(
        [
            vt,
            math.radians(rng.uniform(-8.0, 40.0)),
            math.radians(rng.uniform(-25.0, 25.0)),
            rng.uniform(-math.pi, math.pi),
            rng.uniform(-1.2, 1.2),
            rng.uniform(-math.pi, math.pi),
            rng.uniform(-1.5, 1.5),
            rng.uniform(-1.0, 1.0),
            rng.uniform(-0.8, 0.8),
            0.0,
            0.0,
            h,
            rng.uniform(0.0, 100.0),
        ]
    )
    u = np.array([rng.uniform(0, 1), rng.uniform(-25, 25), rng.uniform(-21.5, 21.5), rng.uniform(-30, 30)])
    return x, u


@pytest.mark.parametrize(
    "scales",
    [
        (1.0, 1.0, 1.0, 1.0),
        (1.1, 1.0, 1.0, 1.0),
        (1.0, 0.8, 1.0, 1.0),
        (1.0, 1.0, 1.3, 1.0),
        (1.0, 1.0, 1.0, 0.7),
        (0.95, 1.15, 1.08, 1.2),
    ],
)
def test_perturbed_plant_matches_independently_scaled_reference(ref, scales):
    T = packed_tables("textbook")
    rng = np.random.default_rng(int(sum(scales) * 1000))
    for _ in range(40):
        x, u = _random_state(rng)
        xd = np.empty(13)
        out = kernels.xdot_scaled(x, u[0], u[1], u[2], u[3], 0.35, T, xd, *scales)
        want, (cx, cy, cz) = _reference_perturbed(ref, x, u, 0.35, *scales)
        got = xd[[0, 1, 2, 6, 7, 8]]
        scale = np.maximum(1.0, np.abs(want))
        assert (np.abs(got - want) <= 1e-9 * scale).all(), (scales, x, u, got, want)
        assert out[3:6] == pytest.approx((cx, cy, cz), rel=1e-9, abs=1e-12)
        # kinematics and the engine do not depend on the aircraft's aero, mass or inertia
        xd0 = np.empty(13)
        kernels.xdot_scaled(x, u[0], u[1], u[2], u[3], 0.35, T, xd0, 1.0, 1.0, 1.0, 1.0)
        np.testing.assert_array_equal(xd[[3, 4, 5, 9, 10, 11, 12]], xd0[[3, 4, 5, 9, 10, 11, 12]])


def _body_accelerations(x, xd):
    """udot, vdot, wdot recovered from (VT, alpha, beta)-dot."""
    vt, alpha, beta = x[0], x[1], x[2]
    ca, sa, cb, sb = math.cos(alpha), math.sin(alpha), math.cos(beta), math.sin(beta)
    # u = vt ca cb, v = vt sb, w = vt sa cb: differentiate
    J = np.array(
        [
            [ca * cb, -vt * sa * cb, -vt * ca * sb],
            [sb, 0.0, vt * cb],
            [sa * cb, vt * ca * cb, -vt * sa * sb],
        ]
    )
    return J @ xd[:3]


def test_mass_scale_divides_the_specific_forces_and_inertia_scale_the_moment_terms(ref):
    T = packed_tables("textbook")
    rng = np.random.default_rng(11)
    g = ref.G
    for _ in range(25):
        x, u = _random_state(rng)
        vt, alpha, beta, phi, theta = x[:5]
        p, q, r = x[6:9]
        uu, vv, ww = vt * math.cos(alpha) * math.cos(beta), vt * math.sin(beta), vt * math.sin(alpha) * math.cos(beta)
        kin = np.array(
            [
                r * vv - q * ww - g * math.sin(theta),
                p * ww - r * uu + g * math.cos(theta) * math.sin(phi),
                q * uu - p * vv + g * math.cos(theta) * math.cos(phi),
            ]
        )
        forces = {}
        pqr = {}
        for s in (1.0, 2.0, 0.8):
            xd = np.empty(13)
            kernels.xdot_scaled(x, u[0], u[1], u[2], u[3], 0.35, T, xd, 1.0, 1.0, s, 1.0)
            forces[s] = _body_accelerations(x, xd) - kin
            xd = np.empty(13)
            kernels.xdot_scaled(x, u[0], u[1], u[2], u[3], 0.35, T, xd, 1.0, 1.0, 1.0, s)
            pqr[s] = xd[6:9].copy()
        f1 = forces[1.0]
        for s in (2.0, 0.8):
            np.testing.assert_allclose(forces[s], f1 / s, rtol=1e-9, atol=1e-9 * np.abs(f1).max())
        # pqr-dot = inertial coupling (independent of the scale) + moment terms / scale
        c = ref.tables("textbook").c
        coupling = np.array(
            [(c[1] * p + c[0] * r) * q, c[4] * p * r + c[5] * (r * r - p * p), (c[7] * p - c[1] * r) * q]
        )
        moment1 = pqr[1.0] - coupling
        for s in (2.0, 0.8):
            np.testing.assert_allclose(pqr[s] - coupling, moment1 / s, rtol=1e-8, atol=1e-10 * np.abs(moment1).max())


def _short(**updates):
    return _scenario(**{"simulation.duration_s": 10.0, **updates})


def test_model_error_changes_the_plant_not_the_controller():
    nominal = smigc.simulate(_short())
    for field, value in (
        ("model.aero_scale", 1.2),
        ("model.control_scale", 0.7),
        ("model.mass_scale", 1.15),
        ("model.inertia_scale", 1.3),
    ):
        perturbed = smigc.simulate(_short(**{field: value}))
        # at step 0 the controller sees the same (true) state and assumes the nominal model
        for ch in (
            "elevator_cmd_deg",
            "aileron_cmd_deg",
            "rudder_cmd_deg",
            "throttle",
            "sigma1",
            "sigma2",
            "sigma3",
            "alpha_deg",
            "speed_mps",
            "los_error_deg",
        ):
            assert perturbed.channels[ch][0] == nominal.channels[ch][0], (field, ch)
        # ... but the aircraft responds differently
        k = 50
        moved = [
            ch
            for ch in ("alpha_deg", "q_dps", "p_dps", "speed_mps", "beta_deg")
            if perturbed.channels[ch][k] != nominal.channels[ch][k]
        ]
        assert moved, field
    ppg = smigc.simulate(_short(**{"controller.kind": "ppg-di"}))
    ppg_err = smigc.simulate(_short(**{"controller.kind": "ppg-di", "model.aero_scale": 0.85}))
    for ch in ("elevator_cmd_deg", "aileron_cmd_deg", "rudder_cmd_deg", "alpha_cmd_deg", "bank_cmd_deg"):
        assert ppg_err.channels[ch][0] == ppg.channels[ch][0], ch
    assert ppg_err.metrics["peak_alpha_deg"] != ppg.metrics["peak_alpha_deg"]


def test_recorded_load_factor_is_the_real_aircrafts():
    nominal = smigc.simulate(_short())
    heavy = smigc.simulate(_short(**{"model.mass_scale": 2.0}))
    # same state at step 0, twice the mass: the same forces give half the load factor
    assert heavy.channels["alpha_deg"][0] == nominal.channels["alpha_deg"][0]
    assert heavy.channels["load_factor_g"][0] == pytest.approx(0.5 * nominal.channels["load_factor_g"][0], rel=1e-9)


# --- sensor noise ----------------------------------------------------------------------------

NOISY = {
    "sensors.attitude_deg": 0.3,
    "sensors.rates_dps": 0.5,
    "sensors.alpha_beta_deg": 0.2,
    "sensors.speed_mps": 1.0,
    "sensors.position_m": 3.0,
}


def test_sensor_noise_is_reproducible_and_seeded():
    a = smigc.simulate(_short(**NOISY, **{"sensors.seed": 3}))
    b = smigc.simulate(_short(**NOISY, **{"sensors.seed": 3}))
    c = smigc.simulate(_short(**NOISY, **{"sensors.seed": 4}))
    clean = smigc.simulate(_short())
    for ch in a.channels:
        np.testing.assert_array_equal(a.channels[ch], b.channels[ch], err_msg=ch)
    assert all(
        (a.metrics[m] == b.metrics[m]) or (math.isnan(a.metrics[m]) and math.isnan(b.metrics[m])) for m in a.metrics
    )
    assert not np.array_equal(a.channels["elevator_cmd_deg"], c.channels["elevator_cmd_deg"])
    # recorded channels are the truth: step 0 state is the same with or without noise ...
    for ch in ("alpha_deg", "speed_mps", "roll_deg", "los_error_deg", "range_m"):
        assert a.channels[ch][0] == clean.channels[ch][0], ch
    # ... but the controller saw a noisy state (its sliding variables and commands differ)
    for ch in ("sigma1", "sigma2", "sigma3"):
        assert a.channels[ch][0] != clean.channels[ch][0], ch
    for ch in ("elevator_cmd_deg", "aileron_cmd_deg", "rudder_cmd_deg"):
        assert not np.array_equal(a.channels[ch], clean.channels[ch]), ch
    # without noise the seed has no effect
    s1 = smigc.simulate(_short(**{"sensors.seed": 1}))
    s2 = smigc.simulate(_short(**{"sensors.seed": 2}))
    for ch in s1.channels:
        np.testing.assert_array_equal(s1.channels[ch], s2.channels[ch], err_msg=ch)


def test_noise_sigmas_are_packed_in_model_units():
    s = _short(**NOISY, **{"sensors.seed": 99})
    P = pack(s).params
    assert P[E.PAR.sensors_seed] == 99
    assert P[E.PAR.sensors_speed_fps] == pytest.approx(1.0 / FT, rel=1e-12)
    assert P[E.PAR.sensors_position_ft] == pytest.approx(3.0 / FT, rel=1e-12)
    assert P[E.PAR.sensors_attitude_rad] == pytest.approx(math.radians(0.3), rel=1e-12)
    assert P[E.PAR.sensors_alpha_beta_rad] == pytest.approx(math.radians(0.2), rel=1e-12)
    assert P[E.PAR.sensors_rates_rps] == pytest.approx(math.radians(0.5), rel=1e-12)


def test_measure_adds_noise_of_the_given_sigma_to_the_right_channels():
    P = np.zeros(E.P_SIZE)
    P[E.PAR.sensors_seed] = 12345
    P[E.PAR.sensors_attitude_rad] = 0.01
    P[E.PAR.sensors_position_ft] = 5.0
    S = np.arange(1.0, E.S_SIZE + 1.0)
    out = np.empty(13)
    n = 4000
    err = np.empty((n, 13))
    for k in range(n):
        sensors.measure(S, P[E.PAR.sensors :], k, out)
        err[k] = out - S[:13]
    # untouched: speed, alpha, beta, rates, power
    assert (err[:, [0, 1, 2, 6, 7, 8, 12]] == 0.0).all()
    for cols, sigma in (([3, 4, 5], 0.01), ([9, 10, 11], 5.0)):
        z = err[:, cols] / sigma
        assert np.abs(z.mean(axis=0)).max() < 4 / math.sqrt(n)
        assert np.abs(z.std(axis=0) - 1.0).max() < 4 / math.sqrt(2 * n)
        c = np.corrcoef(z.T)
        assert np.abs(c - np.eye(3)).max() < 4 / math.sqrt(n)


def test_noise_normal_is_standard_normal_and_uncorrelated():
    seeds, steps, channels = 10, 834, 12
    z = np.array([[[noise_normal(s, k, c) for c in range(channels)] for k in range(steps)] for s in range(seeds)])
    flat = z.ravel()
    n = flat.size
    assert n >= 100_000
    assert abs(flat.mean()) < 4 / math.sqrt(n)
    assert abs(flat.std() - 1.0) < 4 / math.sqrt(2 * n)
    kurt = np.mean(flat**4) / np.mean(flat**2) ** 2
    assert abs(kurt - 3.0) < 4 * math.sqrt(24 / n)
    for t, p in ((1.0, 0.3173), (1.96, 0.05), (3.0, 0.0027)):
        frac = np.mean(np.abs(flat) > t)
        assert abs(frac - p) < 4 * math.sqrt(p * (1 - p) / n) + 1e-4
    # no correlation between channels at the same (seed, step), nor between steps or seeds
    rows = z.reshape(seeds * steps, channels)
    c = np.corrcoef(rows.T)
    assert np.abs(c - np.eye(channels)).max() < 5 / math.sqrt(rows.shape[0])
    lag = np.corrcoef(z[:, :-1, :].ravel(), z[:, 1:, :].ravel())[0, 1]
    assert abs(lag) < 5 / math.sqrt(n)
    between_seeds = np.corrcoef(z[:-1].ravel(), z[1:].ravel())[0, 1]
    assert abs(between_seeds) < 5 / math.sqrt(n)
    # deterministic
    assert noise_normal(3, 17, 5) == noise_normal(3, 17, 5)


def test_noise_streams_of_neighbouring_seeds_do_not_repeat():
    # a 20 s engagement at a 1 ms step needs 20,000 steps
    values = {}
    for seed in (0, 1):
        for k in range(0, 20_000):
            for c in range(12):
                v = noise_normal(seed, k, c)
                assert v not in values, f"seed {seed} step {k} channel {c} repeats {values.get(v)}"
                values[v] = (seed, k, c)


def test_distinct_accepted_seeds_give_distinct_noise():
    big = 7 + 2**52
    try:
        s_big = _short(**NOISY, **{"sensors.seed": big})
    except ValueError as exc:  # rejecting it is fine too, if the message names the field
        assert "sensors.seed" in str(exc)
        return
    a = smigc.simulate(s_big)
    b = smigc.simulate(_short(**NOISY, **{"sensors.seed": 7}))
    assert not np.array_equal(a.channels["elevator_cmd_deg"], b.channels["elevator_cmd_deg"])
