"""Nodes: invalid input is logged and dropped while the node keeps answering; answers equal
the core stage; waiting reports name the missing topic; bad parameters fail at start."""
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import rclpy
from rclpy.duration import Duration
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from fatigue_dhm_ros import messages
from fatigue_dhm_ros.core.config.params import load_params
from fatigue_dhm_ros.core.model import names
from fatigue_dhm_ros.core.runtime.scenario import Scenario
from fatigue_dhm_ros.core.runtime.stages import FatigueStage
from fatigue_dhm_ros.nodes.base import STATE_BUNDLE, expected_subscribers, loop_qos
from fatigue_dhm_ros.nodes.fatigue_node import FatigueNode

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "config" / "reference.yaml"
NJ = 36
DEADLINE = 60.0  # s: a guard against hangs, never a measured duration


def spin_until(executor, cond, what):
    end = time.monotonic() + DEADLINE
    while not cond():
        if time.monotonic() > end:
            raise AssertionError(f"gave up waiting for {what}")
        executor.spin_once(timeout_sec=0.05)


def overrides(**extra):
    flat = {**load_params(CONFIG), **extra}
    return [Parameter(k, value=v) for k, v in flat.items()]


class Harness:
    """A test node that feeds the fatigue node and collects its answers, connected by handshake."""

    def __init__(self, ctx, **params):
        self.node = FatigueNode(context=ctx, parameter_overrides=overrides(**params))
        self.io = rclpy.create_node("harness", context=ctx)
        self.pub = {t: self.io.create_publisher(JointState if t == messages.DESIRED_TORQUE else Float64MultiArray,
                                                t, loop_qos()) for t in self.node.inputs}
        self.got = {t: [] for t in self.node.outputs if t in messages.TOPICS}   # not the diagnostics feed
        for t in self.got:
            self.io.create_subscription(Float64MultiArray, t, self.got[t].append, loop_qos())
        self.ex = SingleThreadedExecutor(context=ctx)
        self.ex.add_node(self.node)
        self.ex.add_node(self.io)
        spin_until(self.ex, lambda: all(p.get_subscription_count() >= 1 for p in self.pub.values())
                   and self.node.ready, "the fatigue node's handshake")

    def send(self, topic, msg):
        self.pub[topic].publish(msg)

    def close(self):
        self.ex.shutdown()
        self.node.destroy_node()
        self.io.destroy_node()


def valid_inputs(k, dt=0.01, seed=0):
    rng = np.random.default_rng(seed + k)
    tau = rng.normal(scale=20.0, size=NJ)
    gamma = 50.0 + 100.0 * rng.random((NJ, 2))
    return (tau, gamma, messages.encode_joint_state(k * dt, effort=tau),
            messages.encode_array(messages.MAX_TORQUE, k * dt, k, gamma))


def bad_messages():
    """(topic, message, words of the error) for every kind of fault the contract names."""
    _, gamma, js, arr = valid_inputs(0)
    out = []
    m = messages.encode_array(messages.MAX_TORQUE, 0.0, 0, gamma)
    m.layout.dim[0].label = "joints"
    out.append((messages.MAX_TORQUE, m))
    m = messages.encode_array(messages.MAX_TORQUE, 0.0, 0, gamma)
    m.data = list(m.data)[:-2]
    out.append((messages.MAX_TORQUE, m))
    for value in (float("nan"), float("inf"), -1.0):
        m = messages.encode_array(messages.MAX_TORQUE, 0.0, 0, gamma)
        m.data[7] = value
        out.append((messages.MAX_TORQUE, m))
    m = messages.encode_joint_state(0.0, effort=np.ones(NJ))
    m.name[3] = "neck_flex"
    out.append((messages.DESIRED_TORQUE, m))
    m = messages.encode_joint_state(0.0, effort=np.ones(NJ))
    m.name = m.name[::-1]
    out.append((messages.DESIRED_TORQUE, m))
    m = messages.encode_joint_state(0.0, effort=np.ones(NJ - 1), names=names.COORDINATES[:-1])
    out.append((messages.DESIRED_TORQUE, m))
    m = messages.encode_joint_state(0.0, effort=np.ones(NJ))
    m.effort[0] = float("nan")
    out.append((messages.DESIRED_TORQUE, m))
    m = messages.encode_joint_state(0.005, effort=np.ones(NJ))  # off the dt grid
    out.append((messages.DESIRED_TORQUE, m))
    return out


def test_invalid_input_dropped_and_node_keeps_answering(ctx):
    h = Harness(ctx)
    try:
        bad = bad_messages()
        for topic, msg in bad:
            h.send(topic, msg)
        n_bad = {t: sum(1 for tt, _ in bad if tt == t) for t in h.node.inputs}
        spin_until(h.ex, lambda: h.node.dropped == n_bad, f"{n_bad} dropped messages")
        assert all(not v for v in h.got.values()) and h.node.error is None
        stage = FatigueStage(Scenario.from_params(load_params(CONFIG)))
        for k in range(3):
            tau, gamma, js, arr = valid_inputs(k)
            h.send(messages.MAX_TORQUE, arr)
            h.send(messages.DESIRED_TORQUE, js)
            comp, fmax = stage(tau, gamma)
            spin_until(h.ex, lambda: all(len(v) == k + 1 for v in h.got.values()), f"answers of step {k}")
            t, step, got_comp = messages.decode(messages.FATIGUE_STATE, h.got[messages.FATIGUE_STATE][k])
            assert (t, step) == (k * 0.01, k)
            np.testing.assert_array_equal(got_comp, comp)
            got = messages.decode(messages.FATIGUED_MAX_TORQUE, h.got[messages.FATIGUED_MAX_TORQUE][k])
            np.testing.assert_array_equal(got.array, fmax)
        # a late duplicate of an answered step is dropped too
        h.send(messages.MAX_TORQUE, valid_inputs(1)[3])
        spin_until(h.ex, lambda: h.node.dropped[messages.MAX_TORQUE] == n_bad[messages.MAX_TORQUE] + 1, "stale drop")
        assert h.node.next_step == 3 and h.node.error is None
    finally:
        h.close()


def test_waiting_report_names_missing_topic(ctx):
    h = Harness(ctx, **{"launch.timeout": 0.2})
    try:
        h.send(messages.DESIRED_TORQUE, valid_inputs(0)[2])
        partial = "step 0: no /dhm/max_torque after 0.2 s (have /dhm/desired_torque)"
        spin_until(h.ex, lambda: any(t.startswith(partial) for t in h.node.timeouts), "the waiting report")
    finally:
        h.close()


def test_idle_report_names_every_input_and_the_matched_publishers(ctx):
    """Not one input of the step arrives (a loss before any part of it): the node names what it
    waits for, how many publishers each input has matched, and whether its own output was
    acknowledged; the partial-step report above would say nothing."""
    h = Harness(ctx, **{"launch.timeout": 0.2})
    try:
        spin_until(h.ex, lambda: h.node.timeouts, "the idle report")
        assert h.node.timeouts == [
            f"step 0: nothing received after 0.2 s (waiting for every input: {messages.DESIRED_TORQUE}, "
            f"{messages.MAX_TORQUE}; publishers matched: {messages.DESIRED_TORQUE} 1, {messages.MAX_TORQUE} 1; "
            f"what this node published is acknowledged by every reader)"]
        h.ex.spin_once(timeout_sec=0.6)          # reported once per step
        assert len(h.node.timeouts) == 1 and h.node.error is None
    finally:
        h.close()


def test_no_idle_report_after_the_last_step(ctx):
    """A stage that answered the last step of the run waits for nothing: no report."""
    h = Harness(ctx, **{"launch.timeout": 0.2, "sim.duration": 0.02})     # 2 steps
    try:
        for k in range(2):
            _, _, js, arr = valid_inputs(k)
            h.send(messages.MAX_TORQUE, arr)
            h.send(messages.DESIRED_TORQUE, js)
            spin_until(h.ex, lambda: h.node.next_step == k + 1, f"the answer of step {k}")
        end = time.monotonic() + 0.8
        while time.monotonic() < end:
            h.ex.spin_once(timeout_sec=0.05)
        assert h.node.run_steps == 2 and not [t for t in h.node.timeouts if t.startswith("step 2")]
    finally:
        h.close()


def test_idle_report_handles_what_the_executor_left_queued(ctx):
    """Inputs that reached the subscriptions while the executor did not run (a stuck or lost
    wake-up) are found by the idle report, named, and answered."""
    h = Harness(ctx, **{"launch.timeout": 0.2})
    try:
        time.sleep(0.3)                          # step 0 is overdue; the executor is not spun
        _, _, js, arr = valid_inputs(0)
        h.send(messages.MAX_TORQUE, arr)
        h.send(messages.DESIRED_TORQUE, js)
        assert all(p.wait_for_all_acked(Duration(seconds=DEADLINE)) for p in h.pub.values())   # in the queues
        h.node._check_waiting()                 # the watchdog's tick, without the executor
        assert len(h.node.timeouts) == 1 and h.node.timeouts[0].endswith(
            f"; queued but never delivered by the executor: {messages.DESIRED_TORQUE} 1, {messages.MAX_TORQUE} 1, "
            f"handled now)")
        assert h.node.next_step == 1
        spin_until(h.ex, lambda: all(len(v) == 1 for v in h.got.values()), "the answers of step 0")
        assert h.node.dropped == {t: 0 for t in h.node.inputs}
    finally:
        h.close()


def test_graph_table_counts():
    # the controllers (and the recorder) read the state bundle; without it the contract topics
    assert expected_subscribers(messages.JOINT_STATES, record=False) == 1
    assert expected_subscribers(messages.JOINT_STATES, record=True) == 1
    assert expected_subscribers(STATE_BUNDLE, record=False) == 2
    assert expected_subscribers(STATE_BUNDLE, record=True) == 3
    assert expected_subscribers(messages.JOINT_STATES, record=False, bundle=False) == 3
    assert expected_subscribers(messages.JOINT_STATES, record=True, bundle=False) == 4
    assert expected_subscribers(STATE_BUNDLE, record=True, bundle=False) == 0
    assert expected_subscribers(messages.CLOCK, record=True) == 0      # decimated; the recorder writes its own
    assert expected_subscribers(messages.TORQUE_COMMAND, record=False) == 1
    assert expected_subscribers(messages.TASK_ERRORS, record=False) == 0


@pytest.mark.parametrize("node, line, key", [
    ("fatigue_node", "    fatigue:\n      bogus: 1\n", "fatigue.bogus"),
    ("physics_node", "    launch:\n      timeout: -1.0\n", "launch.timeout"),
    ("recorder_node", "    recorder:\n      storage: rosbag1\n", "recorder.storage"),
    ("strength_estimator_node", "    sim:\n      dtt: 0.01\n", "sim.dtt"),
])
def test_bad_params_file_fails_at_start_naming_key(tmp_path, ros_domain_id, node, line, key):
    cfg = tmp_path / "bad.yaml"
    cfg.write_text("/**:\n  ros__parameters:\n" + line)
    res = subprocess.run([sys.executable, "-m", f"fatigue_dhm_ros.nodes.{node}", "--ros-args",
                          "--params-file", str(cfg), "-p", f"recorder.path:={tmp_path / 'bag'}"],
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 2, res.stderr
    assert f"[{node}] bad parameters" in res.stderr and f"'{key}'" in res.stderr


def test_node_params_equal_library_params(ctx, tmp_path):
    """What a node reads through --params-file equals what the library's load_params reads,
    including a YAML [] (which rclpy's automatic declaration would refuse)."""
    cfg = tmp_path / "with_empty.yaml"
    text = CONFIG.read_text()
    start = text.index("    perturbations:")
    end = text.index("    fatigue:")
    cfg.write_text(text[:start] + "    perturbations:\n      names: []\n" + text[end:])
    node = FatigueNode(context=ctx, cli_args=["--ros-args", "--params-file", str(cfg)])
    try:
        assert node.flat == load_params(cfg)
        assert node.flat["perturbations.names"] == []
    finally:
        node.destroy_node()
