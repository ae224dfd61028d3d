"""``fatigue-dhm play``: republishes the recorded bytes in order, with /clock, to matched subscribers."""
import subprocess
import sys
import time

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray
from test_bag import write_bag

from fatigue_dhm_ros import messages
from fatigue_dhm_ros.core.bagio.bag import open_bag
from fatigue_dhm_ros.nodes.base import loop_qos

DEADLINE = 60.0  # s: a guard against hangs, never a measured duration


def cli(*argv):
    return [sys.executable, "-m", "fatigue_dhm_ros.cli", *map(str, argv)]


def test_play_republishes_exact_bytes_with_clock(tmp_path, ros_domain_id):
    bag = tmp_path / "run"
    write_bag(bag, steps=5)
    with open_bag(bag) as r:
        want = {t: [bytes(raw) for _, _, _, raw in r.raw_messages([t])]
                for t in (messages.MAX_TORQUE, messages.JOINT_STATES)}
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = rclpy.create_node("listener", context=ctx)
    got = {t: [] for t in (messages.MAX_TORQUE, messages.JOINT_STATES, messages.CLOCK)}
    for t, cls in ((messages.MAX_TORQUE, Float64MultiArray), (messages.JOINT_STATES, JointState),
                   (messages.CLOCK, Clock)):
        node.create_subscription(cls, t, got[t].append, loop_qos(), raw=True)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    proc = subprocess.Popen(cli("play", bag, "--rate", 0, "--topics", messages.MAX_TORQUE, messages.JOINT_STATES,
                                "--wait-for-subscribers", 1), stdout=subprocess.PIPE, text=True)
    try:
        end = time.monotonic() + DEADLINE
        while not all(len(v) == 5 for v in got.values()):
            assert time.monotonic() < end, f"received {[len(v) for v in got.values()]}"
            ex.spin_once(timeout_sec=0.05)
        assert proc.wait(timeout=DEADLINE) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
        ex.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)
    assert "played 10 messages of 2 topics" in proc.stdout.read()
    for t in want:
        assert [bytes(b)[:len(w)] for b, w in zip(got[t], want[t])] == want[t], t
    # /clock synthesised from the bag timestamps (the bag's /clock was not selected)
    stamps = [messages.stamp_ns_of_cdr(messages.CLOCK_TYPE, b) for b in got[messages.CLOCK]]
    assert stamps == [messages.time_to_ns(k * 0.01) for k in range(5)]


def test_play_unknown_topic_is_named(tmp_path):
    bag = tmp_path / "run"
    write_bag(bag, steps=1)
    res = subprocess.run(cli("play", bag, "--topics", "/nope"), capture_output=True, text=True, timeout=DEADLINE)
    assert res.returncode == 2 and "has no topics ['/nope']" in res.stderr


def test_play_missing_bag(tmp_path):
    res = subprocess.run(cli("play", tmp_path / "none"), capture_output=True, text=True, timeout=DEADLINE)
    assert res.returncode == 2 and "does not exist" in res.stderr
