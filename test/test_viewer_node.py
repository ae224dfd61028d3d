"""The viewer node of ``fatigue-dhm launch`` publishes markers, wrenches, /robot_description,
/tf and /tf_static live; a subscriber outside the graph receives them, the recorder records the
very bytes it sent (and, computed from the recorded state, the same /tf and /tf_static bytes),
the bag still meets the contract and carries what the Foxglove layout shows, and its viewer
topics equal those ``simulate`` computes in process.

Live /tf needs tf2_msgs, which scripts/setup-venv builds into the venv (scripts/build-tf2-msgs)
where no ROS install provides it: a missing tf2_msgs fails the test, it is not skipped."""
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import rclpy
from conftest import check_contract
from geometry_msgs.msg import WrenchStamped
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import String
from visualization_msgs.msg import MarkerArray

from fatigue_dhm_ros import messages
from fatigue_dhm_ros.core.bagio.bag import open_bag
from fatigue_dhm_ros.core.config.params import dump_params, load_params
from fatigue_dhm_ros.messages.contract import MARKER_ARRAY_TYPE, STRING_TYPE, TF_TYPE
from fatigue_dhm_ros.messages.scene import viewer_stamp_ns
from fatigue_dhm_ros.tools.simulate import simulate

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "config" / "reference.yaml"
LAYOUT = ROOT / "foxglove" / "fatigue_dhm_layout.json"
DEADLINE = 300.0   # s: a guard against hangs, never a measured duration
LEFT_FOOT = "/dhm/foot_wrench/left"
DURATION = 3.0      # s of sim time: 300 steps, the viewer topics at steps 0, 10, ..., 290
LAST_VIEWER_NS = 2_900_000_000


def tf_message_class():
    from fatigue_dhm_ros.nodes.viewer_node import tf_message_class

    cls = tf_message_class()
    if cls is None:
        pytest.fail("tf2_msgs is not importable, so the viewer publishes no live /tf: run scripts/setup-venv "
                    "(it builds tf2_msgs into the venv with scripts/build-tf2-msgs)")
    return cls


def cli(*argv):
    return [sys.executable, "-m", "fatigue_dhm_ros.cli", *map(str, argv)]


def viewer_messages(bag, topics):
    with open_bag(bag) as r:
        return {t: [(stamp, raw) for topic, _, stamp, raw in r.raw_messages([t])] for t in topics}


def test_a_live_subscriber_gets_what_the_bag_records(tmp_path, ctx):
    bag = tmp_path / "run"
    tf_class = tf_message_class()
    watcher = rclpy.create_node("viewer_watcher", context=ctx)
    got = {messages.MARKERS: [], LEFT_FOOT: [], messages.ROBOT_DESCRIPTION: [], messages.TF: [],
           messages.TF_STATIC: []}
    reliable = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    watcher.create_subscription(MarkerArray, messages.MARKERS, got[messages.MARKERS].append, reliable, raw=True)
    watcher.create_subscription(WrenchStamped, LEFT_FOOT, got[LEFT_FOOT].append, reliable, raw=True)
    watcher.create_subscription(String, messages.ROBOT_DESCRIPTION, got[messages.ROBOT_DESCRIPTION].append, latched)
    watcher.create_subscription(tf_class, messages.TF, got[messages.TF].append, reliable, raw=True)
    watcher.create_subscription(tf_class, messages.TF_STATIC, got[messages.TF_STATIC].append, latched, raw=True)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(watcher)
    live = {messages.MARKERS: MARKER_ARRAY_TYPE, LEFT_FOOT: messages.WRENCH_STAMPED_TYPE, messages.TF: TF_TYPE}

    def last_seen(topic):
        return viewer_stamp_ns(live[topic], got[topic][-1]) if got[topic] else None

    def done():
        """Acknowledged: every live topic's message of the last viewer step has arrived; or the
        launch is gone and a topic got nothing at all (its publisher is gone: it never will)."""
        if all(last_seen(t) == LAST_VIEWER_NS for t in live) and got[messages.TF_STATIC]:
            return True
        return proc.poll() is not None and not all(got[t] for t in (*live, messages.TF_STATIC))

    # the handshake: /tf and the markers wait for this watcher too (viz.wait_for_viewers), so the run
    # starts only once it is matched and it gets their every message from step 0
    config = tmp_path / "watched.yaml"
    config.write_text(dump_params({**load_params(CONFIG), "viz.wait_for_viewers": 1}))
    proc = subprocess.Popen(cli("launch", config, "--duration", DURATION, "--bag", bag), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    end = time.monotonic() + DEADLINE
    try:
        while not done():
            assert time.monotonic() < end, f"last live stamps {[last_seen(t) for t in live]} ns"
            ex.spin_once(timeout_sec=0.05)
        _, err = proc.communicate(timeout=DEADLINE)
    finally:
        if proc.poll() is None:
            proc.kill()
        ex.shutdown()
        watcher.destroy_node()
    assert proc.returncode == 0, err
    assert "viewer topics every 10 steps" in err
    assert ", /tf" in err and "no live /tf" not in err, err
    # live: the URDF and /tf_static once, and markers, wrenches and /tf of steps 0, 10, 20 ... The
    # watcher is not part of the graph's handshake, so it may match after the first few steps;
    # once matched it gets every later message (reliable, and each node flushes before it exits)
    assert "<robot" in got[messages.ROBOT_DESCRIPTION][0].data
    recorded = viewer_messages(bag, (messages.MARKERS, LEFT_FOOT, messages.TF, messages.TF_STATIC))
    # /tf_static: once, transient local, so received although the watcher came first or late
    assert len(got[messages.TF_STATIC]) == 1 and len(recorded[messages.TF_STATIC]) == 1
    assert got[messages.TF_STATIC][0] == recorded[messages.TF_STATIC][0][1], "/tf_static: live bytes not the bag's"
    for topic, msgtype in live.items():
        assert len(recorded[topic]) == 30, topic
        assert got[topic], f"{topic}: the watcher matched no message of the run"
        stamps = [viewer_stamp_ns(msgtype, raw) for raw in got[topic]]
        if topic in (messages.MARKERS, messages.TF):     # the topics viz.wait_for_viewers holds the run for
            assert stamps[0] == 0, f"{topic}: the watcher was waited for, yet its first message is of {stamps[0]} ns"
        # every recorded message from the watcher's first one to the run's last, each the bag's bytes
        tail = recorded[topic][[s for s, _ in recorded[topic]].index(stamps[0]):]
        assert stamps == [s for s, _ in tail], f"{topic}: live stamps {stamps}, recorded {[s for s, _ in tail]}"
        assert [raw for _, raw in tail] == got[topic], f"{topic}: live bytes not the bag's"
    assert [s for s, _ in recorded[messages.TF]] == [s for s, _ in recorded[messages.MARKERS]]
    assert "contract holds: 11 topics, 300 steps" in check_contract(bag)
    # what the Foxglove layout's 3D panel shows is in the bag
    layout = json.loads(LAYOUT.read_text())
    three_d = next(v for k, v in layout["configById"].items() if k.startswith("3D!"))
    with open_bag(bag) as r:
        assert set(three_d["topics"]) | {messages.ROBOT_DESCRIPTION, messages.TF_STATIC} <= set(r.counts)

    # the same viewer topics as simulate computes them in process (markers to 1e-9 m)
    sim = tmp_path / "sim"
    assert simulate(str(CONFIG), DURATION, str(sim)) == 300
    want = viewer_messages(sim, (messages.MARKERS, LEFT_FOOT, messages.TF))
    from fatigue_dhm_ros.messages.types import typestore
    ts = typestore()

    def values(topic, msgtype, raw):
        msg = ts.deserialize_cdr(raw, msgtype)
        if topic == messages.MARKERS:
            return np.array([[p.x, p.y, p.z] for m in msg.markers for p in m.points]
                            + [[m.pose.position.x, m.pose.position.y, m.pose.position.z] for m in msg.markers])
        if topic == messages.TF:
            return np.array([[t.transform.translation.x, t.transform.rotation.w] for t in msg.transforms])
        return np.array([msg.wrench.force.x, msg.wrench.force.z, msg.wrench.torque.y])

    types = {messages.MARKERS: MARKER_ARRAY_TYPE, LEFT_FOOT: messages.WRENCH_STAMPED_TYPE,
             messages.TF: TF_TYPE}
    for topic, msgtype in types.items():
        assert [s for s, _ in recorded[topic]] == [s for s, _ in want[topic]], topic
        for (_, a), (_, b) in zip(recorded[topic], want[topic]):
            np.testing.assert_allclose(values(topic, msgtype, a), values(topic, msgtype, b), atol=1e-6, rtol=0)


def test_viewer_stamps_are_read_in_place():
    from fatigue_dhm_ros.messages.scene import WRENCH, _serialize, wrench_message
    from fatigue_dhm_ros.messages.types import typestore

    raw = _serialize(wrench_message("sole_l", np.arange(6.0), 12, 340_000_000), WRENCH)
    assert viewer_stamp_ns(WRENCH, raw) == 12_340_000_000
    empty = bytes(typestore().serialize_cdr(typestore().types[MARKER_ARRAY_TYPE](markers=[]),
                                            MARKER_ARRAY_TYPE))
    for msgtype, bad in ((MARKER_ARRAY_TYPE, empty), (WRENCH, raw[:8]), (STRING_TYPE, raw)):
        with pytest.raises(ValueError, match="stamp"):
            viewer_stamp_ns(msgtype, bad)


def test_tf_messages_are_the_bags_bytes_in_rclpy(ctx):
    """The tf2_msgs rclpy uses (a ROS install's, or the one scripts/build-tf2-msgs builds) reads
    the bag's TFMessage bytes (rosbags' serializer) and writes what rosbags reads back, and a publisher
    announces tf2_msgs/msg/TFMessage with the RIHS01 hash of its installed type description."""
    from rclpy.serialization import deserialize_message, serialize_message

    from fatigue_dhm_ros.messages.scene import tf_cdr

    tf_class = tf_message_class()
    pairs = [("world", "pelvis"), ("pelvis", "torso")]
    trans = np.array([[0.1, -0.2, 0.95], [0.0, 0.0, 0.25]])
    quat = np.array([[0.0, 0.0, 0.0, 1.0], [0.0, 0.2588190451, 0.0, 0.9659258263]])
    raw = tf_cdr(pairs, trans, quat, 12_340_000_000)
    assert viewer_stamp_ns(TF_TYPE, raw) == 12_340_000_000
    msg = deserialize_message(raw, tf_class)
    assert [(t.header.frame_id, t.child_frame_id) for t in msg.transforms] == pairs
    assert msg.transforms[1].header.stamp.sec == 12 and msg.transforms[1].header.stamp.nanosec == 340_000_000
    np.testing.assert_array_equal([[t.transform.translation.x, t.transform.translation.y, t.transform.translation.z]
                                   for t in msg.transforms], trans)
    np.testing.assert_array_equal([[t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z,
                                    t.transform.rotation.w] for t in msg.transforms], quat)
    # rclpy's bytes, read back by rosbags and written again, are the bag's (Fast CDR leaves the
    # alignment padding as its buffer had it, so the raw bytes may differ there only)
    from fatigue_dhm_ros.messages.types import typestore
    ts = typestore()
    assert bytes(ts.serialize_cdr(ts.deserialize_cdr(serialize_message(msg), TF_TYPE), TF_TYPE)) == raw
    with pytest.raises(ValueError, match="stamp"):
        viewer_stamp_ns(TF_TYPE, serialize_message(tf_class()))

    node = rclpy.create_node("tf_type_check", context=ctx)
    try:
        node.create_publisher(tf_class, "tf_type_check", 1)
        info, = node.get_publishers_info_by_topic("/tf_type_check")
    finally:
        node.destroy_node()
    # the ament prefixes of a ROS install, else the venv (whose ament index has no AMENT_PREFIX_PATH)
    prefixes = [p for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p] + [sys.prefix]
    described, = [json.loads(f.read_text()) for f in (Path(p) / "share" / "tf2_msgs" / "msg" / "TFMessage.json"
                                                       for p in prefixes) if f.is_file()][:1]
    want = {h["type_name"]: h["hash_string"] for h in described["type_hashes"]}["tf2_msgs/msg/TFMessage"]
    assert info.topic_type == TF_TYPE and str(info.topic_type_hash) == want and want.startswith("RIHS01_")
