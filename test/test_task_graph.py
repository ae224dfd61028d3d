"""The task in the node graph: the graph equals the in-process loop on the reaching task
(to 1e-9 over 10 s, /dhm/task_state included), and the stop criterion ends both at the
same step."""
import subprocess
import sys
from pathlib import Path

import numpy as np
from conftest import check_contract, launch_overridden

from fatigue_dhm_ros import messages
from fatigue_dhm_ros.core.bagio.bag import open_bag
from fatigue_dhm_ros.core.runtime.loop import Loop
from fatigue_dhm_ros.core.runtime.scenario import Scenario

ROOT = Path(__file__).resolve().parents[1]
FULLER = ROOT / "config" / "fuller_reaching.yaml"
DEADLINE = 900.0   # s: a guard against hangs on a loaded machine, never a measured duration
FIELDS = {
    messages.JOINT_STATES: ("q", "qd", "effort"), messages.BASE_STATE: ("base",), messages.DESIRED_TORQUE: ("tau_des",),
    messages.MAX_TORQUE: ("max_torque",), messages.FATIGUE_STATE: ("fatigue_state",),
    messages.FATIGUED_MAX_TORQUE: ("fatigued_max_torque",), messages.TORQUE_COMMAND: ("tau_cmd",),
    messages.CONTACT_WRENCHES: ("contact_wrenches",), messages.EXTERNAL_WRENCH: ("external_wrench",),
    messages.TASK_ERRORS: ("task_errors",), messages.TASK_STATE: ("task_state",),
}


def bag_arrays(path):
    out = {}
    with open_bag(path) as r:
        for topic, _t, msg in r.messages(set(FIELDS)):     # (the bag also has viewer topics)
            v = messages.decode(topic, msg)
            a = (v.array if isinstance(v, messages.Stamped) else
                 np.r_[v.position, v.velocity, v.effort] if topic == messages.JOINT_STATES else v.effort)
            out.setdefault(topic, []).append(np.ravel(a))
    return {k: np.array(v) for k, v in out.items()}


def loop_arrays(overrides):
    steps = list(Loop(Scenario.from_file(FULLER, overrides)).run())
    return {t: np.array([np.concatenate([np.ravel(getattr(s, f)) for f in fs]) for s in steps])
            for t, fs in FIELDS.items()}


def test_graph_equals_loop_on_the_reaching_task(tmp_path, ros_domain_id):
    bag = tmp_path / "run"
    res = subprocess.run([sys.executable, "-m", "fatigue_dhm_ros.cli", "launch", str(FULLER), "--duration", "10",
                          "--bag", str(bag)], capture_output=True, text=True, timeout=DEADLINE)
    assert res.returncode == 0, res.stderr
    assert "contract holds: 14 topics, 1000 steps" in check_contract(bag)
    got, want = bag_arrays(bag), loop_arrays({"sim.duration": 10.0})
    assert set(got) == set(want)
    for topic in want:
        assert got[topic].shape == want[topic].shape, topic
        assert np.abs(got[topic] - want[topic]).max() <= 1e-9, topic
    assert got[messages.TASK_STATE][-1].tolist() == [4.0, 1.0, 0.99]


def test_the_stop_criterion_ends_graph_and_loop_at_the_same_step(tmp_path, ros_domain_id):
    """A tolerance no reach meets: both stop at the last step of cycle 0 (200 states)."""
    over = {"sim.duration": 5.0, "task.stop.criterion": "target_miss", "task.stop.tolerance": 1e-4,
            "task.stop.cycles": 1}
    bag = launch_overridden(tmp_path, FULLER, over)
    assert "contract holds: 14 topics, 200 steps" in check_contract(bag)
    with open_bag(bag) as r:
        assert "target_miss" in r.metadata["task_stop"]["reason"] and r.metadata["task_stop"]["steps"] == 200
    got, want = bag_arrays(bag), loop_arrays(over)
    assert len(want[messages.TASK_STATE]) == 200
    for topic in want:
        assert np.abs(got[topic] - want[topic]).max() <= 1e-9, topic
