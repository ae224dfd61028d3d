"""The graph's failure paths in one process: a stage that stops answering is named by the
waiting stage downstream and physics fails naming /dhm/torque_command; the recorder
records a played bag byte for byte, finishes by itself, and finalises on SIGTERM."""
import signal
import subprocess
import sys

import rclpy
from rclpy.parameter import Parameter
from test_bag import write_bag
from test_nodes import CONFIG

from fatigue_dhm_ros import messages
from fatigue_dhm_ros.core.bagio.bag import open_bag
from fatigue_dhm_ros.core.config.params import load_params
from fatigue_dhm_ros.nodes.base import spin
from fatigue_dhm_ros.tools import launcher

DEADLINE = 120.0  # s: a guard against hangs, never a measured duration


def loop_graph(**overrides):
    """A fresh rclpy context and the five loop nodes in it (physics, dummy, strength, fatigue,
    constrained), with config/reference.yaml and ``overrides`` (dotted keys) as parameters."""
    from fatigue_dhm_ros.nodes.constrained_controller_node import ConstrainedControllerNode
    from fatigue_dhm_ros.nodes.dummy_controller_node import DummyControllerNode
    from fatigue_dhm_ros.nodes.fatigue_node import FatigueNode
    from fatigue_dhm_ros.nodes.physics_node import PhysicsNode
    from fatigue_dhm_ros.nodes.strength_estimator_node import StrengthEstimatorNode
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    over = [Parameter(k, value=v) for k, v in {**load_params(CONFIG), **overrides}.items()]
    nodes = [cls(context=ctx, parameter_overrides=over) for cls in
             (PhysicsNode, DummyControllerNode, StrengthEstimatorNode, FatigueNode, ConstrainedControllerNode)]
    return ctx, nodes


def test_silent_stage_is_named_and_physics_fails(ros_domain_id):
    ctx, nodes = loop_graph(**{"launch.timeout": 0.3, "sim.duration": 1.0})
    physics, fatigue, constrained = nodes[0], nodes[3], nodes[4]

    def silent_after_two(k, inputs, answer=fatigue.on_step):
        return answer(k, inputs) if k < 2 else {}   # the fatigue stage goes quiet at step 2

    fatigue.on_step = silent_after_two
    try:
        code = spin(nodes, "events")
    finally:
        rclpy.try_shutdown(context=ctx)
    assert code == 1
    assert physics.stage.step_index == 2
    assert str(physics.error).startswith(f"no {messages.TORQUE_COMMAND} for step 2 after 1.3 s")
    assert constrained.timeouts and constrained.timeouts[0].startswith(
        f"step 2: no {messages.FATIGUED_MAX_TORQUE} after 0.3 s (have {messages.JOINT_STATES}, {messages.BASE_STATE}, "
        f"{messages.EXTERNAL_WRENCH})")
    # physics' state of step 2 reached every reader: the failure says so, and the stage that went
    # quiet answered step 2 with nothing, so it waits for step 3 of which nothing came
    assert "its state acknowledged by every reader" in str(physics.error)
    assert f"step 3: nothing received after 0.3 s (waiting for every input: {messages.DESIRED_TORQUE}, " \
           f"{messages.MAX_TORQUE}; publishers matched: {messages.DESIRED_TORQUE} 1, {messages.MAX_TORQUE} 1; " \
           f"what this node published is acknowledged by every reader)" in fatigue.timeouts


def test_finished_physics_waits_for_its_readers_acknowledgments(ros_domain_id):
    """Physics is done after the last command, while the recorder (not in the loop) may still miss
    a sample of the last states that needs a repair: it flushes before it goes, as a stopped node."""
    ctx, nodes = loop_graph(**{"sim.duration": 0.05})
    physics = nodes[0]
    late = []

    def flush(timeout=5.0, flush=physics.flush):
        late.append(flush(timeout))
        return late[-1]

    physics.flush = flush
    try:
        code = spin(nodes, "events")
    finally:
        rclpy.try_shutdown(context=ctx)
    assert code == 0 and physics.done and physics.stage.step_index == 5
    assert late == [[]]       # flushed once, every sample acknowledged


def recorder_cmd(bag, duration):
    return [sys.executable, "-m", "fatigue_dhm_ros.nodes.recorder_node",
            # fed by play (the contract topics, no state bundle); use_sim_time as launched: play waits
            # for a /clock reader
            *launcher.ros_args(str(CONFIG), {"sim.duration": duration, "recorder.path": str(bag),
                                              "launch.state_bundle": False, "use_sim_time": True})]


def test_recorder_records_played_bag_byte_for_byte(tmp_path, ros_domain_id):
    src, dst = tmp_path / "src", tmp_path / "dst"
    write_bag(src, steps=20)
    rec = subprocess.Popen(recorder_cmd(dst, 0.2), stderr=subprocess.PIPE, text=True)
    try:
        play = subprocess.run([sys.executable, "-m", "fatigue_dhm_ros.cli", "play", str(src), "--rate", "0",
                               "--wait-for-subscribers", "1"], capture_output=True, text=True, timeout=DEADLINE)
        assert play.returncode == 0, play.stderr
        _, err = rec.communicate(timeout=DEADLINE)   # finishes by itself after 20 steps
    finally:
        if rec.poll() is None:
            rec.kill()
    assert rec.returncode == 0, err
    assert "recorded 20 steps of 11 topics" in err
    with open_bag(src) as a, open_bag(dst) as b:
        want = [(t, ts, bytes(raw)) for t, _, ts, raw in a.raw_messages()]
        got = [(t, ts, bytes(raw)) for t, _, ts, raw in b.raw_messages(list(messages.TOPICS))]   # + viewer topics
        assert b.metadata["params"] and b.metadata["scenario"] == "reference"
        assert b.metadata["body"] == ["grip_r", "grip_l"]
    key = lambda m: (m[1], list(messages.TOPICS).index(m[0]))  # noqa: E731 - order within a stamp is free
    assert sorted(got, key=key) == sorted(want, key=key)


def test_recorder_finalises_on_sigterm(tmp_path, ros_domain_id):
    src, dst = tmp_path / "src", tmp_path / "dst"
    write_bag(src, steps=10)
    rec = subprocess.Popen(recorder_cmd(dst, 100.0), stderr=subprocess.PIPE, text=True)
    try:
        play = subprocess.run([sys.executable, "-m", "fatigue_dhm_ros.cli", "play", str(src), "--rate", "0",
                               "--wait-for-subscribers", "1"], capture_output=True, text=True, timeout=DEADLINE)
        assert play.returncode == 0, play.stderr
        rec.send_signal(signal.SIGTERM)
        _, err = rec.communicate(timeout=DEADLINE)
    finally:
        if rec.poll() is None:
            rec.kill()
    assert rec.returncode == 0, err
    with open_bag(dst, require={t: s.msgtype for t, s in messages.TOPICS.items()}) as r:
        assert all(n <= 10 for n in r.counts.values())
        assert sum(1 for _ in r.messages()) == sum(r.counts.values())


def test_recorder_drains_queued_messages_when_closed(tmp_path, ros_domain_id):
    """A stop ends spinning with messages still queued in the recorder's subscriptions (it
    lags the loop): closing drains them into the bag (the SIGTERM-launch 0-steps flake)."""
    import time

    from rclpy.duration import Duration
    from rclpy.executors import SingleThreadedExecutor

    from fatigue_dhm_ros.nodes.base import loop_qos, msg_class
    from fatigue_dhm_ros.nodes.recorder_node import RecorderNode

    src, dst = tmp_path / "src", tmp_path / "dst"
    write_bag(src, steps=7)
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    try:
        flat = {**load_params(CONFIG), "sim.duration": 100.0, "recorder.path": str(dst),
                "launch.state_bundle": False}     # fed the contract topics, as by a player
        rec = RecorderNode(context=ctx, parameter_overrides=[Parameter(k, value=v) for k, v in flat.items()])
        io = rclpy.create_node("feeder", context=ctx)
        pubs = {t: io.create_publisher(msg_class(s.msgtype), t, loop_qos()) for t, s in messages.TOPICS.items()
                if t != messages.CLOCK}   # the recorder writes /clock itself
        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(io)   # the feeder only: the recorder is never spun
        end = time.monotonic() + DEADLINE
        while not all(p.get_subscription_count() >= 1 for p in pubs.values()):  # matched: handshake
            assert time.monotonic() < end, "recorder never matched"
            ex.spin_once(timeout_sec=0.05)
        with open_bag(src) as b:
            for topic, _, _, raw in b.raw_messages(list(pubs)):
                pubs[topic].publish(bytes(raw))
        assert all(p.wait_for_all_acked(Duration(seconds=DEADLINE)) for p in pubs.values())
        assert sum(rec.counts.values()) == 0   # never spun: everything is still queued
        rec.close()
        ex.shutdown()
        io.destroy_node()
        rec.destroy_node()
    finally:
        rclpy.try_shutdown(context=ctx)
    with open_bag(dst) as r:
        assert {t: r.counts[t] for t in messages.TOPICS} == {t: 7 for t in messages.TOPICS}


def test_wrench_input_is_applied_from_the_next_state_and_bad_ones_dropped(ros_domain_id):
    """/dhm/external_wrench_input: two bad inputs are dropped, the run goes on; a valid one
    on grip_l is added from the next published state on, held, and compensated by the
    controllers (the hand task still holds)."""
    import numpy as np
    from geometry_msgs.msg import WrenchStamped

    from fatigue_dhm_ros.nodes.base import spin as spin_nodes
    from fatigue_dhm_ros.nodes.physics_node import INPUT_QOS
    ctx, nodes = loop_graph(**{"sim.duration": 0.6})
    physics, constrained = nodes[0], nodes[4]
    user = rclpy.create_node("user", context=ctx)
    pub = user.create_publisher(WrenchStamped, messages.EXTERNAL_WRENCH_INPUT, INPUT_QOS)
    seen, errors, sent = {}, [], []

    def on_step(k, inputs, step=physics.on_step):
        if k >= 10 and not sent and pub.get_subscription_count() >= 1:
            sent.append(k)
            pub.publish(messages.encode_wrench_input("pelvis_nowhere", (1.0, 0.0, 0.0)))
            pub.publish(messages.encode_wrench_input("grip_l", (float("nan"), 0.0, 0.0)))
            pub.publish(messages.encode_wrench_input("grip_l", (0.0, 0.0, -20.0)))
        out = step(k, inputs)
        seen[physics.stage.step_index] = physics.stage.physics.external_wrenches().copy()
        return out

    def on_constrained(k, inputs, step=constrained.on_step):
        out = step(k, inputs)
        controller = constrained.stage.controller
        errors.append(np.linalg.norm(controller.state.com - controller.com_task.target))
        return out

    physics.on_step = on_step
    constrained.on_step = on_constrained
    try:
        code = spin_nodes(nodes, "events")
    finally:
        user.destroy_node()
        rclpy.try_shutdown(context=ctx)
    assert code == 0 and physics.error is None and physics.stage.step_index == 60
    assert physics.dropped[messages.EXTERNAL_WRENCH_INPUT] == 2
    row = physics.stage.external_bodies.index("grip_l")
    first = min(k for k, w in seen.items() if w[row, 2] == -20.0)
    assert sent[0] < first < 60                                     # from a state after the input
    assert all(seen[k][row, 2] == -20.0 for k in seen if k >= first)  # held
    assert all(seen[k][row, 2] == 0.0 for k in seen if k < first)
    print(f"input sent at step {sent[0]}, applied from state {first}; CoM error max {max(errors) * 1e3:.2f} mm")
    assert max(errors) < 5e-3                                          # the CoM task holds (m)
