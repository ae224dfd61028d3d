"""The Borg CR-10 proxy (core/model/exertion.py) against hand computations, the exertion stop in
the in-process loop and in the node graph at the step a hand computation gives, the optional
topics /dhm/exertion and /dhm/fatigue_units in the bags of both and their validation, and
the matched-exertion cycle selection of the analysis."""
import math
from pathlib import Path

import numpy as np
import pytest
from conftest import check_contract, launch_overridden

from fatigue_dhm_ros import messages
from fatigue_dhm_ros.core.analysis.task_analysis import exertion_cycles, read_exertion
from fatigue_dhm_ros.core.bagio.bag import open_bag
from fatigue_dhm_ros.core.bagio.rundata import load_run
from fatigue_dhm_ros.core.config.params import ParameterError, dump_params, load_params
from fatigue_dhm_ros.core.model import fatigue
from fatigue_dhm_ros.core.model.exertion import Exertion
from fatigue_dhm_ros.core.runtime.loop import Loop
from fatigue_dhm_ros.core.runtime.scenario import Scenario
from fatigue_dhm_ros.nodes.base import run_graph
from fatigue_dhm_ros.tools.simulate import simulate
from fatigue_dhm_ros.tools.task_report import add_task

ROOT = Path(__file__).resolve().parents[1]
FULLER = ROOT / "config" / "fuller_reaching.yaml"
LOAD, THRESHOLD = 0.85, 9.0
# internal and external rotation of the right shoulder held at 85 % of their maximum from the
# start (imposed: whatever the reach asks), the raw proxy (no smoothing), stop at Borg 9:
# 10 · 0.85 / (1 − M_F) crosses 9 within 4 s, long before any unit of the reach gets there
FAST_STOP = {"fatigue.imposed.coordinates": ["arm_rot_r"], "fatigue.imposed.load": LOAD,
             "fatigue.exertion.smoothing": 0.0, "task.stop.threshold": THRESHOLD, "sim.duration": 10.0}


def expected_stop_steps(dt=0.01) -> int:
    """Hand computation with the single-unit integrator: step k's proxy uses the state after
    k + 1 steps (sample k + 1 of simulate_curve); the run has k* + 1 steps, k* the first step
    with 10 · TL / (1 − M_F) >= the threshold."""
    F, R, r = fatigue.DEFAULT_GROUPS["shoulder"]
    curve = fatigue.simulate_curve(F, R, r, LOAD, 10.0, dt)
    borg = 10.0 * LOAD / (1.0 - curve["MF"][1:])
    return int(np.flatnonzero(borg >= THRESHOLD)[0]) + 1


def test_the_proxy_is_ten_times_the_largest_load_over_the_remaining_capacity():
    ex = Exertion(0.01, 0.0, [True, True, False])
    row = ex.update([0.2, 0.3, 0.9], [0.5, 0.9, 0.1])   # ratios 0.4, 0.333; the third does not count
    assert row.tolist() == pytest.approx([4.0, 4.0, 0.0], abs=1e-12)
    row = ex.update([0.2, 0.6, 0.0], [0.5, 0.4, 1.0])   # 0.6 / 0.4 = 1.5: capped at 10
    assert row.tolist() == [10.0, 10.0, 1.0]


def test_the_smoothed_proxy_is_a_first_order_lag_from_rest():
    """Constant raw proxy 5 from B(−1) = 0: B(n − 1) = 5 (1 − e^{−n dt / T})."""
    ex = Exertion(0.01, 2.0, [True])
    for n in range(1, 401):
        row = ex.update([0.5], [1.0])
    assert row[0] == pytest.approx(5.0 * (1.0 - math.exp(-400 * 0.01 / 2.0)), rel=1e-12)
    assert row[1] == 5.0


def test_the_exertion_stop_ends_the_loop_at_the_hand_computed_step():
    loop = Loop(Scenario.from_file(FULLER, FAST_STOP))
    data = list(loop.run())
    n = expected_stop_steps()
    assert 300 < n < 400 and len(data) == n
    assert loop.stop_reason.startswith("exertion") and "internal_rotators_r" in loop.stop_reason
    assert data[-1].exertion[0] >= THRESHOLD > data[-2].exertion[0]
    units = loop.fatigue.unit_names
    assert units[int(data[-1].exertion[2])] == "internal_rotators_r"
    # the unit state is what /dhm/fatigue_state shows for the unit's direction
    assert np.array_equal(data[-1].fatigue_units[units.index("internal_rotators_r")],
                          data[-1].fatigue_state[fatigue.names.COORDINATES.index("arm_rot_r"), 0])


def bag_rows(path, topic):
    with open_bag(path) as r:
        meta = r.metadata
        rows = [messages.decode(topic, msg).array for _t, _ns, msg in r.messages({topic})]
    return np.array(rows), meta


def test_simulate_records_the_optional_topics_and_they_pass_validation(tmp_path):
    bag = tmp_path / "run"
    assert simulate(str(FULLER), 1.0, str(bag)) == 100
    assert "contract holds: 14 topics, 100 steps" in check_contract(bag)
    ex, meta = bag_rows(bag, messages.EXERTION)
    units, _ = bag_rows(bag, messages.FATIGUE_UNITS)
    assert ex.shape == (100, 3) and units.shape == (100, len(meta["unit"]), 3)
    assert "deltoid_ant_mid_r" in meta["unit"] and "upper_trapezius_r" in meta["unit"]
    assert np.array_equal(read_exertion(bag, np.arange(100)), ex)
    assert 0.0 < ex[-1, 0] < ex[-1, 1] < 10.0      # smoothed from rest: below the raw proxy


def test_the_exertion_stop_ends_the_graph_at_the_same_step(tmp_path, ros_domain_id):
    bag = launch_overridden(tmp_path, FULLER, FAST_STOP)
    n = expected_stop_steps()
    assert f"contract holds: 14 topics, {n} steps" in check_contract(bag)
    ex, meta = bag_rows(bag, messages.EXERTION)
    assert meta["task_stop"]["steps"] == n and meta["task_stop"]["reason"].startswith("exertion")
    want = [d.exertion for d in Loop(Scenario.from_file(FULLER, FAST_STOP)).run()]
    assert np.abs(ex - np.array(want)).max() <= 1e-9
    assert meta["unit"][int(ex[-1, 2])] == "internal_rotators_r"


def stamped(topic, payload):
    return messages.encode_array(topic, 0.5, 50, np.asarray(payload, float))


@pytest.mark.parametrize("topic,payload,words", [
    (messages.EXERTION, [10.5, 3.0, 1.0], "borg 10.5 outside"),
    (messages.EXERTION, [3.0, -0.1, 1.0], "borg_raw -0.1 outside"),
    (messages.EXERTION, [3.0, 3.0, 1.5], "limiting_unit 1.5"),
    (messages.FATIGUE_UNITS, [[0.1, 0.8, 0.1], [0.2, 0.2, 0.2]], "sum to 0.6"),
])
def test_bad_exertion_messages_are_rejected_naming_the_fault(topic, payload, words):
    with pytest.raises(messages.MessageError, match=words):
        messages.decode(topic, stamped(topic, payload))


def test_the_matched_exertion_cycle_is_the_one_during_which_the_level_is_first_reached():
    segments = [{"cycle": c, "i0": 10 * c, "i1": 10 * c + 10} for c in range(5)]
    borg = np.concatenate([np.linspace(0, 4.9, 25), np.full(20, 6.0), np.array([7.9, 8.0, 8.1, 9.0, 9.5])])
    assert len(borg) == 50
    assert exertion_cycles(segments, borg) == {2.0: 1, 5.0: 2, 8.0: 4}
    assert exertion_cycles(segments, np.full(50, 3.0)) == {2.0: 0, 5.0: None, 8.0: None}


@pytest.mark.parametrize("value", [0.0, 10.5, "high"])
def test_a_bad_exertion_threshold_is_an_error_naming_the_key(value):
    with pytest.raises(ParameterError, match="task.stop.threshold"):
        Scenario.from_file(FULLER, {"task.stop.threshold": value})


def test_the_analysis_compares_the_cycles_at_borg_2_5_and_8(tmp_path):
    """A smoothed run from rest to Borg 9 (the imposed 85 % load): summary.json's
    matched_exertion_cycles names the cycle (2 s each) in which each level is first reached,
    and the stop reason is the exertion criterion's."""
    over = {**FAST_STOP, "fatigue.exertion.smoothing": 2.0}
    cfg = tmp_path / "smoothed.yaml"
    cfg.write_text(dump_params({**load_params(FULLER), **over}))
    bag = tmp_path / "run"
    steps = simulate(str(cfg), None, str(bag))
    run = load_run(bag)
    ex = read_exertion(bag, run.steps)
    summary: dict = {}
    add_task(run, tmp_path, [], summary, plots=False)
    task = summary["task"]
    assert task["stop_reason"].startswith("exertion") and len(run.steps) == steps
    matched = task["matched_exertion_cycles"]
    last_complete = int(run.times[-1] // 2.0) - 1        # the stop cuts the last cycle short
    for level in (2, 5, 8):
        first = int(np.flatnonzero(ex[:, 0] >= level)[0])
        got = matched[f"borg_{level}"]
        reached = int(first * 0.01 // 2.0)
        assert got["reached_in_cycle"] == reached and got["reached_at_s"] == pytest.approx(first * 0.01)
        assert got["cycle"] == min(reached, last_complete)
        assert set(got["mean_angle_deg"]) == set(run.coordinates) and "r" in got["humeral_elevation_deg"]
    assert matched["borg_2"]["cycle"] == 0 < matched["borg_8"]["reached_in_cycle"]


def test_the_graph_carries_the_exertion_topics_where_the_run_has_the_proxy():
    fat, rec, phys = "fatigue_node", "recorder_node", "physics_node"
    off = run_graph({"task.phases": ["a"]})
    assert messages.EXERTION not in off[fat][1] and messages.FATIGUE_UNITS not in off[rec][0]
    on = run_graph({"fatigue.exertion.enabled": True})
    assert on[fat][1][-2:] == (messages.EXERTION, messages.FATIGUE_UNITS)
    assert {messages.EXERTION, messages.FATIGUE_UNITS} <= set(on[rec][0]) and messages.EXERTION not in on[phys][0]
    stop = run_graph({"task.phases": ["a"], "task.stop.criterion": "exertion"})
    assert stop[phys][0] == (messages.TORQUE_COMMAND, messages.EXERTION)
    assert messages.TASK_STATE in stop[rec][0] and messages.EXERTION in stop[fat][1]


def test_only_the_rated_units_set_the_proxy():
    """fatigue.exertion.units: a unit loaded more than the rated one does not count."""
    cfg = fatigue.FatigueConfig.from_params({"fatigue.unit_map": "upper_limb",
                                             "fatigue.exertion.units": ["deltoid_ant_mid_r"]})
    rated = cfg.exertion_rated()
    assert rated.sum() == 1 and cfg.unit_map.names[int(np.flatnonzero(rated)[0])] == "deltoid_ant_mid_r"
    ex = Exertion(0.01, 0.0, rated)
    tl = np.zeros(rated.size)
    tl[rated] = 0.2
    tl[~rated] = 0.9
    assert ex.update(tl, np.ones(rated.size))[:2].tolist() == pytest.approx([2.0, 2.0])


@pytest.mark.parametrize("units", [["deltoid"], ["arm_rot_r+"], []])
def test_an_unknown_rated_unit_is_an_error_naming_the_key(units):
    with pytest.raises(ParameterError, match="fatigue.exertion.units"):
        fatigue.FatigueConfig.from_params({"fatigue.unit_map": "upper_limb", "fatigue.exertion.units": units})
