"""The graph runs with use_sim_time: true: every stage's ROS clock follows physics' /clock
(sim time, not wall time), physics itself stays off it, and the run completes (the ready,
watchdog and deadline timers run on the steady clock, before /clock exists). /clock comes every
``launch.clock_decimation``-th step (10): no stage waits for it, and the bag still holds one
per step (the recorder writes them)."""
import argparse
from pathlib import Path

import rclpy
from rclpy.signals import SignalHandlerOptions

from fatigue_dhm_ros import messages
from fatigue_dhm_ros.core.bagio.bag import open_bag
from fatigue_dhm_ros.messages.bundle import unpack_bundle
from fatigue_dhm_ros.nodes.base import BUNDLED, STATE_BUNDLE, VIEWER_FEED, spin
from fatigue_dhm_ros.tools import launcher

CONFIG = Path(__file__).resolve().parents[1] / "config" / "reference.yaml"


def test_graph_runs_on_sim_time(tmp_path, ros_domain_id):
    args = argparse.Namespace(config=str(CONFIG), duration=0.3, bag=str(tmp_path / "run"), storage="mcap",
                              composed=True, executor="events", timeout=None)
    assert launcher.overrides(args)["use_sim_time"] is True
    rclpy.init(args=launcher.ros_args(args.config, launcher.overrides(args)),
               signal_handler_options=SignalHandlerOptions.NO)
    try:
        nodes = launcher.composed_nodes(args)
        on_sim_time = {n.ROLE: n.get_parameter("use_sim_time").value for n in nodes}
        assert on_sim_time.pop("physics_node") is False
        assert all(on_sim_time.values()), on_sim_time
        seen = {}   # role -> [(step, ROS time ns when answering it)]
        for n in nodes:
            if hasattr(n, "on_step") and n.ROLE not in ("physics_node", "recorder_node"):
                def traced(k, inputs, n=n, inner=n.on_step):
                    seen.setdefault(n.ROLE, []).append((k, n.get_clock().now().nanoseconds))
                    return inner(k, inputs)
                n.on_step = traced
        sent = {}         # what physics puts on the wire per topic: /clock every 10th step only
        physics = next(n for n in nodes if n.ROLE == "physics_node")
        for topic, pub in physics.pubs.items():
            pub.publish = lambda raw, topic=topic, inner=pub.publish: (sent.setdefault(topic, []).append(raw),
                                                                       inner(raw))
        viewer = next(n for n in nodes if n.ROLE == "viewer_node")
        recorder = next(n for n in nodes if n.ROLE == "recorder_node")
        assert set(viewer.subs) == set(VIEWER_FEED.values()) and "/clock" not in recorder.subs
        reads = {n.ROLE: set(n.subs) for n in nodes}   # the controllers and the recorder: the state bundle
        assert reads["dummy_controller_node"] == {STATE_BUNDLE}
        assert reads["constrained_controller_node"] == {STATE_BUNDLE, messages.FATIGUED_MAX_TORQUE}
        assert STATE_BUNDLE in reads["recorder_node"] and messages.JOINT_STATES not in reads["recorder_node"]
        assert reads["strength_estimator_node"] == {messages.JOINT_STATES}
        assert spin(nodes, "events") == 0
    finally:
        rclpy.try_shutdown()
    steps, dt_ns = 30, 10_000_000
    assert set(seen) == {"dummy_controller_node", "strength_estimator_node", "fatigue_node",
                         "constrained_controller_node", "viewer_node"}
    for role, trace in seen.items():   # the viewer answers every viz.decimation-th (10th) step
        assert [k for k, _ in trace] == list(range(0, steps, 10 if role == "viewer_node" else 1)), role
        for k, t in trace:   # the /clock of the last 10th step up to k, or the one before it (in flight)
            last = k - k % 10
            assert max(0, last - 10) * dt_ns <= t <= k * dt_ns, (role, k, t)
    assert [messages.stamp_ns_of_cdr(messages.CLOCK_TYPE, raw) for raw in sent[messages.CLOCK]] == \
        [k * dt_ns for k in range(0, steps, 10)]
    assert len(sent[messages.JOINT_STATES]) == steps and len(sent[VIEWER_FEED[messages.JOINT_STATES]]) == 3
    assert sent[VIEWER_FEED[messages.BASE_STATE]] == sent[messages.BASE_STATE][::10]   # the same bytes
    assert [unpack_bundle(raw) for raw in sent[STATE_BUNDLE]] == [
        {t: sent[t][k] for t in BUNDLED[STATE_BUNDLE]} for k in range(steps)]
    with open_bag(args.bag) as r:
        assert r.counts["/clock"] == steps
        clocks = [bytes(raw) for _, _, _, raw in r.raw_messages([messages.CLOCK])]
    assert clocks == [messages.cdr_clock(k * 0.01) for k in range(steps)]   # what physics would have sent
