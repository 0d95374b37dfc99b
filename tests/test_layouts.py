"""Declared layouts (smigc.layouts): the engine's vectors are the blocks' declarations, whole.

Checks that every vector is tiled by its slots without gap or overlap, that sub-blocks appear
flattened at the right place, that packing refuses a missing, unknown or wrong-sized slot, that
the history's public channels are the 0.5 ones in their file order, and that no module keeps
a hand-written index family.
"""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest

import smigc
from smigc import air
from smigc import engine as E
from smigc.engine import accumulate, sensors, targets
from smigc.f16 import model as f16_model
from smigc.laws import range_keeper
from smigc.layouts import Layout, Slot
from smigc.result import CHANNELS, channels_from_history
from smigc.scenario import load_scenario
from smigc.sim import pack

ENGINE_LAYOUTS = (
    E.STATE,
    E.PARAMS,
    E.LOOP_STATE,
    E.HISTORY,
    E.METRICS,
    E.SCRATCH,
    air.AIR_PARAMS,
    air.AIR_STATE,
    air.AIR_OUT,
)


def test_slots_follow_the_declaration_order_and_sizes():
    inner = Layout("Inner", (Slot("a_ft", "ft"), Slot("b", "-", "", 3)))
    outer = Layout("Outer", (Slot("t_s", "s"), Slot.of("inner", inner), Slot("z_rad", "rad")))
    assert outer.size == 6
    assert outer.offsets() == {"t_s": 0, "inner": 1, "inner_a_ft": 1, "inner_b": 2, "z_rad": 5}
    assert int(outer.end.inner) == 5 and int(outer.end.inner_b) == 5 and int(outer.end.z_rad) == 6
    assert outer.span("inner") == slice(1, 5)
    assert [(name, start) for name, start, _ in outer.leaves()] == [
        ("t_s", 0),
        ("inner_a_ft", 1),
        ("inner_b", 2),
        ("z_rad", 5),
    ]


def test_a_name_declared_twice_is_refused():
    inner = Layout("Inner", (Slot("x"),))
    with pytest.raises(ValueError, match="'inner_x' is declared twice"):
        Layout("Outer", (Slot("inner_x"), Slot.of("inner", inner)))


def test_pack_fills_by_name_and_refuses_missing_unknown_or_wrong_sized_slots():
    layout = Layout("L", (Slot("a"), Slot("v", "-", "", 2), Slot("ring", "-", "", 0)))
    assert layout.pack({"a": 1.5, "v": (2.0, 3.0)}).tolist() == [1.5, 2.0, 3.0]
    with pytest.raises(KeyError, match="'v' has no value"):
        layout.pack({"a": 1.0})
    with pytest.raises(KeyError, match="no slot 'b'"):
        layout.pack({"a": 1.0, "v": (1.0, 2.0), "b": 0.0})
    with pytest.raises(ValueError, match="'v' takes 2 values, got 3"):
        layout.pack({"a": 1.0, "v": (1.0, 2.0, 3.0)})


@pytest.mark.parametrize("layout", ENGINE_LAYOUTS, ids=lambda lay: lay.name)
def test_every_engine_vector_is_tiled_by_its_slots(layout):
    covered = np.zeros(layout.size, dtype=int)
    for _, start, slot in layout.leaves():
        covered[start : start + slot.size] += 1
        assert slot.unit, slot.name
    assert covered.tolist() == [1] * layout.size


def test_sub_blocks_sit_where_the_engine_reads_them():
    for outer, name, inner in (
        (E.PARAMS, "sensors", sensors.PARAMS),
        (E.PARAMS, "target", targets.PARAMS),
        (E.PARAMS, "range_keeper", range_keeper.PARAMS),
        (E.PARAMS, "metrics", accumulate.PARAMS),
        (E.STATE, "chaser", f16_model.STATE),
        (E.STATE, "target", targets.STATE),
        (E.HISTORY, "air", air.AIR_OUT),
    ):
        start = int(outer.index[name])
        assert outer.span(name) == slice(start, start + inner.size)
        for sub, at in inner.offsets().items():
            assert int(outer.index[f"{name}_{sub}"]) == start + at
    # the chaser's 13 states come first: the plant kernels read S[:13]
    assert E.STATE.span("chaser") == slice(0, 13)
    assert [s.unit for s in f16_model.STATE.slots] == list(f16_model.STATE_UNITS)


def test_the_packed_paper_run_reads_back_by_name():
    sc = load_scenario("paper")
    p = pack(sc, "smigc")
    P, S = p.params, p.state
    assert P[E.PAR.dt_s] == sc.simulation.step_s
    assert P[E.PAR.n_steps] == sc.simulation.n_steps
    assert P[E.PAR.target_speed_fps] == pytest.approx(sc.target.speed_mps / 0.3048, rel=1e-15)
    assert P[E.PAR.range_keeper_desired_range_ft] == pytest.approx(200.0 / 0.3048, rel=1e-15)
    assert P[E.PAR.alpha_max_rad] == pytest.approx(math.radians(45.0), rel=1e-15)
    assert P[E.PAR.metrics_late_window_start_s] == 20.0
    assert P[E.PAR.sensors + sensors.SENSOR.seed] == P[E.PAR.sensors_seed]
    north_m, east_m, alt_m = sc.target_position_m()
    assert S[E.ST.target_north_ft] * 0.3048 == pytest.approx(north_m, abs=1e-9)
    assert S[E.ST.target_altitude_ft] * 0.3048 == pytest.approx(alt_m, abs=1e-9)
    assert S[E.ST.chaser_speed_fps] * 0.3048 == pytest.approx(sc.chaser.speed_mps, rel=1e-12)


CHANNELS_05 = (
    "time_s north_m east_m altitude_m target_north_m target_east_m target_altitude_m target_heading_deg speed_mps "
    "ground_speed_mps range_m los_error_deg alpha_deg beta_deg roll_deg pitch_deg yaw_deg bank_deg gamma_deg "
    "heading_deg p_dps q_dps r_dps load_factor_g elevator_deg aileron_deg rudder_deg elevator_cmd_deg aileron_cmd_deg "
    "rudder_cmd_deg throttle power_pct thrust_n wind_north_mps wind_east_mps wind_down_mps gust_u_mps gust_v_mps "
    "gust_w_mps gust_p_rps gust_q_rps gust_r_rps"
).split()


def test_the_history_channels_are_the_declared_ones_in_the_files_order():
    assert [name for name, *_ in CHANNELS] == CHANNELS_05
    hist = np.zeros((2, E.H_SIZE))
    hist[:, E.HIS.range_ft] = 1000.0
    hist[:, E.HIS.air_wind_n_fps] = 10.0
    hist[:, E.HIS.los_error_rad] = math.pi / 2
    out = channels_from_history(hist, smigc.make_law("smigc"))
    assert out["range_m"][0] == pytest.approx(304.8, rel=1e-15)
    assert out["wind_north_mps"][0] == pytest.approx(3.048, rel=1e-15)
    assert out["los_error_deg"][0] == pytest.approx(90.0, rel=1e-15)


def test_air_history_channels_are_read_from_the_declaration():
    assert [name for name, _, _ in air.HISTORY_CHANNELS] == CHANNELS_05[-9:]
    assert air.OUT_GUST_R_RPS == int(air.OUT.gust_r_rps) == air.AIR_OUT_SIZE - 1


def _index_families(tree: ast.Module) -> list[str]:
    """Module-level ``A, B, ... = range(n)``: a hand-kept index family."""
    found = []
    for node in tree.body:
        if isinstance(node, ast.Assign) and isinstance(node.value, ast.Call):
            func = node.value.func
            if isinstance(func, ast.Name) and func.id == "range" and isinstance(node.targets[0], ast.Tuple):
                found.append(", ".join(t.id for t in node.targets[0].elts if isinstance(t, ast.Name))[:60])
    return found


def test_no_module_keeps_a_hand_written_index_family():
    root = Path(smigc.__file__).parent
    offenders = {}
    for path in sorted(root.rglob("*.py")):
        families = _index_families(ast.parse(path.read_text(encoding="utf-8")))
        if families:
            offenders[str(path.relative_to(root))] = families
    assert offenders == {}


def test_the_range_keepers_speed_band_is_configured_and_packed_in_model_units():
    d = load_scenario("paper").model_dump()
    d["range_keeper"].update(min_delta_speed_mps=-25.0, max_delta_speed_mps=200.0)
    sc = type(load_scenario("paper")).model_validate(d)
    P = pack(sc, "smigc").params
    assert P[E.PAR.range_keeper_max_delta_speed_fps] == pytest.approx(200.0 / 0.3048, rel=1e-15)
    assert P[E.PAR.range_keeper_min_delta_speed_fps] == pytest.approx(-25.0 / 0.3048, rel=1e-15)
    default = pack(load_scenario("paper"), "smigc").params
    assert default[E.PAR.range_keeper_max_delta_speed_fps] == pytest.approx(60.0 / 0.3048, rel=1e-15)
    for key, value in (("min_delta_speed_mps", 5.0), ("max_delta_speed_mps", -1.0), ("max_delta_speed_mps", 1e4)):
        bad = load_scenario("paper").model_dump()
        bad["range_keeper"][key] = value
        with pytest.raises(Exception, match=key):
            type(load_scenario("paper")).model_validate(bad)


def test_the_default_speed_band_is_left_out_of_the_dump_as_0_7_1_wrote_it():
    """A campaign's and a study's fingerprint hash the scenario's dump: at the default band it
    must keep 0.7.1's keys, so that their campaigns and studies resume."""
    sc = load_scenario("paper")
    assert set(sc.model_dump(mode="json")["range_keeper"]) == {
        "desired_range_m",
        "range_gain_per_s",
        "speed_gain_per_s",
        "braking_decel_mps2",
    }
    d = sc.model_dump()
    d["range_keeper"]["max_delta_speed_mps"] = 75.0
    again = type(sc).model_validate(type(sc).model_validate(d).model_dump(mode="json"))
    assert again.range_keeper.max_delta_speed_mps == 75.0
    assert again.range_keeper.min_delta_speed_mps == -40.0


def test_slot_indices_pickle_as_plain_integers():
    import pickle

    assert pickle.loads(pickle.dumps(E.PAR.aero_scale)) == int(E.PAR.aero_scale)
    assert pickle.loads(pickle.dumps(air.OUT.gust_r_rps)) == int(air.OUT.gust_r_rps)
