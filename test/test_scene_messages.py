"""Viewer topics: template bytes equal rosbags' serializer, and a simulated bag holds the URDF,
/tf_static, and /tf, markers and wrenches at the decimated rate, matching the recorded state."""
from pathlib import Path

import numpy as np
import pytest

from fatigue_dhm_ros.core.bagio.bag import open_bag
from fatigue_dhm_ros.core.runtime.loop import Loop
from fatigue_dhm_ros.core.runtime.scenario import Scenario
from fatigue_dhm_ros.core.viz.tf import TfTree
from fatigue_dhm_ros.messages.scene import (
    MARKERS,
    TF,
    WRENCH,
    SceneWriter,
    _serialize,
    markers_cdr,
    tf_cdr,
    wrench_message,
)
from fatigue_dhm_ros.messages.types import typestore
from fatigue_dhm_ros.tools.simulate import simulate

CONFIG = Path(__file__).resolve().parents[1] / "config" / "reference.yaml"


@pytest.fixture(scope="module")
def written():
    sc = Scenario.from_file(CONFIG, {"sim.duration": 0.3, "viz.decimation": 1, "viz.path_length": 4})
    loop = Loop(sc)
    steps = list(loop.run())
    return sc, loop, steps, SceneWriter(sc, loop.task_names, loop.external_bodies, prefix="op/")


def test_templates_write_the_bytes_rosbags_serializes(written):
    sc, loop, steps, sw = written
    for s in steps[:6]:   # the path fills up over the first steps: padded, then full
        frame = sw.scene.frame(s.q, s.base, s.contact_wrenches, s.external_wrench, s.task_errors, s.time)
        t_ns = 10**9 * 3 + s.step * 10**7
        recs = sw.frame_records(frame, t_ns)
        assert recs[0][3] == tf_cdr(sw.scene.tree.pairs, *frame.tf, t_ns)
        assert recs[1][3] == markers_cdr(frame, sw.layout, t_ns)
        w = frame.foot_wrenches[1]
        assert recs[3][3] == _serialize(wrench_message("op/sole_l", w, 3, s.step * 10**7), WRENCH)
    ts = typestore()
    markers = ts.deserialize_cdr(recs[1][3], MARKERS).markers
    by_ns = {m.ns: m for m in markers}
    target = by_ns["target/hand_r"].pose.position
    np.testing.assert_allclose([target.x, target.y, target.z], frame.task_targets[0])
    assert len(by_ns["path/hand_r"].points) == 4
    assert by_ns["support_polygon"].points[0] == by_ns["support_polygon"].points[-1]   # closed
    tf = ts.deserialize_cdr(recs[0][3], TF).transforms
    assert tf[0].header.frame_id == "world" and tf[0].child_frame_id == "op/pelvis"
    assert (tf[0].header.stamp.sec, tf[0].header.stamp.nanosec) == (3, 5 * 10**7)


def test_viz_parameters_are_checked():
    from fatigue_dhm_ros.core.config.params import ParameterError
    from fatigue_dhm_ros.core.viz.scene import VizConfig
    assert VizConfig.from_params({"viz.decimation": 3}).decimation == 3
    with pytest.raises(ParameterError, match="viz.decimation"):
        VizConfig.from_params({"viz.decimation": 0})
    with pytest.raises(ParameterError, match="viz.rate"):
        VizConfig.from_params({"viz.rate": 2})


def test_simulated_bag_shows_the_operator(tmp_path):
    bag = tmp_path / "sim"
    assert simulate(str(CONFIG), 0.5, str(bag)) == 50      # the command's function, in this process
    sc = Scenario.from_file(CONFIG, {"sim.duration": 0.5})
    tree = TfTree.of_human(sc.human)
    with open_bag(bag) as r:
        assert r.counts["/robot_description"] == 1 and r.counts["/tf_static"] == 1
        assert r.counts["/tf"] == 5 and r.counts["/dhm/markers"] == 5     # viz.decimation 10 of 50 steps
        assert r.counts["/dhm/foot_wrench/left"] == 5 and r.counts["/dhm/external_wrench/grip_r"] == 5
        qos = {c.topic: c.ext.offered_qos_profiles[0] for c in r.connections}
        assert qos["/robot_description"].durability.name == "TRANSIENT_LOCAL"
        msgs = {}
        for topic, t, msg in r.messages(["/robot_description", "/tf", "/dhm/joint_states", "/dhm/base_state"]):
            msgs.setdefault(topic, []).append((t, msg))
    assert msgs["/robot_description"][0][1].data == sc.human.urdf
    # /tf at t equals the transforms of the state recorded at t
    states = {t: m for t, m in msgs["/dhm/joint_states"]}
    bases = {t: m for t, m in msgs["/dhm/base_state"]}
    for t, tf in msgs["/tf"]:
        q36, base = np.array(states[t].position), np.array(bases[t].data[2:])
        q = np.empty(sc.human.nq)
        q[:7] = base[:7]
        q[sc.human.coord_q_idx] = q36
        trans, quat = tree.moving(q)
        got = np.array([[x.transform.translation.x, x.transform.translation.y, x.transform.translation.z,
                         x.transform.rotation.x, x.transform.rotation.y, x.transform.rotation.z,
                         x.transform.rotation.w] for x in tf.transforms])
        np.testing.assert_array_equal(got, np.c_[trans, quat])
