"""``fatigue-dhm topic list|info|echo|hz`` against a bag played in a loop."""
import signal
import subprocess
import sys

import pytest
from test_bag import write_bag

from fatigue_dhm_ros import messages

DEADLINE = 90.0  # s: a guard against hangs, never a measured duration


def cli(*argv):
    return [sys.executable, "-m", "fatigue_dhm_ros.cli", *map(str, argv)]


@pytest.fixture
def player(tmp_path, ros_domain_id):
    bag = tmp_path / "run"
    write_bag(bag, steps=5)
    proc = subprocess.Popen(cli("play", bag, "--loop", "--rate", 1), stdout=subprocess.DEVNULL)
    yield proc
    proc.send_signal(signal.SIGINT)
    try:
        proc.wait(timeout=20)
    except subprocess.TimeoutExpired:
        proc.kill()


def run(*argv):
    return subprocess.run(cli("topic", *argv), capture_output=True, text=True, timeout=DEADLINE)


def test_topic_tools(player):
    res = run("list", "-t", "--spin-time", 60, "--wait-for", messages.FATIGUE_STATE, messages.JOINT_STATES)
    assert res.returncode == 0 and f"{messages.FATIGUE_STATE} [std_msgs/msg/Float64MultiArray]" in res.stdout
    res = run("info", messages.MAX_TORQUE, "-v")
    assert res.returncode == 0, res.stderr
    assert "Type: std_msgs/msg/Float64MultiArray" in res.stdout and "Publisher count: 1" in res.stdout
    assert "fatigue_dhm_player  reliability=reliable durability=volatile" in res.stdout
    res = run("echo", messages.FATIGUE_STATE, "--once")
    assert res.returncode == 0, res.stderr
    assert "joint x direction x compartment (36, 2, 3)" in res.stdout
    assert "positive/MA" in res.stdout and "negative/MF" in res.stdout and "subtalar_angle_l" in res.stdout
    res = run("echo", messages.JOINT_STATES, "-n", 2)
    assert res.stdout.count("---") == 2 and "elbow_flex_r" in res.stdout
    res = run("hz", messages.JOINT_STATES, "-n", 30)
    assert res.returncode == 0 and "average rate:" in res.stdout and "msgs per sim s" in res.stdout


def test_topic_without_publisher_times_out_naming_it(ros_domain_id):
    res = run("echo", "/dhm/nothing", "--timeout", 0.5)
    assert res.returncode == 1 and "topic /dhm/nothing has no publisher" in res.stderr


def test_echo_reports_contract_violation(tmp_path, ros_domain_id):
    import numpy as np

    from fatigue_dhm_ros.core.bagio.bag import BagWriter

    bag = tmp_path / "bad"
    gamma = np.full((36, 2), 10.0)
    gamma[9, 1] = -3.0
    with BagWriter(bag) as w:
        raw = messages.serialize(messages.encode_array(messages.MAX_TORQUE, 0.0, 0, np.abs(gamma)))
        w.write(messages.MAX_TORQUE, messages.ARRAY_TYPE, 0, raw)
        bad = messages.encode_array(messages.MAX_TORQUE, 0.0, 0, np.abs(gamma))
        bad.data[2 + 9 * 2 + 1] = -3.0
        w.write(messages.MAX_TORQUE, messages.ARRAY_TYPE, 1, messages.serialize(bad))
    proc = subprocess.Popen(cli("play", bag, "--loop", "--rate", 1), stdout=subprocess.DEVNULL)
    try:
        res = run("echo", messages.MAX_TORQUE, "-n", 4)
    finally:
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=20)
    assert res.returncode == 0, res.stderr
    assert "INVALID: /dhm/max_torque: negative maximum -3.0 at joint=arm_add_r, direction=negative" in res.stdout
    assert "arm_add_r" in res.stdout and "positive" in res.stdout


def test_push_applies_a_wrench_input_to_a_waiting_physics_node(ros_domain_id):
    """`topic push` reaches a physics node (here one waiting for its graph, so the wrench is
    part of its first state); a frame that is not a body of the run is refused by push itself
    (exit 2, nothing sent: physics drops nothing)."""
    import threading

    import numpy as np
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter
    from test_nodes import CONFIG

    from fatigue_dhm_ros.core.config.params import load_params
    from fatigue_dhm_ros.nodes.physics_node import PhysicsNode

    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    over = [Parameter(k, value=v) for k, v in load_params(CONFIG).items()]
    physics = PhysicsNode(context=ctx, parameter_overrides=over)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(physics)
    spinner = threading.Thread(target=ex.spin, daemon=True)
    spinner.start()
    try:
        res = run("push", "grip_l", "--force", 0, 0, -20, "--timeout", 60)
        assert res.returncode == 0, res.stderr
        assert "on 'grip_l'" in res.stdout
        res = run("push", "no_such_frame", "--force", 1, 0, 0, "--timeout", 60)
        assert res.returncode == 2 and "frame 'no_such_frame' is not a body of the run" in res.stderr
        # acknowledged = in physics' queue; its callback runs on the spinner thread
        import time
        end = time.monotonic() + DEADLINE
        while not physics.stage.physics.external_wrenches().any() and time.monotonic() < end:
            time.sleep(0.01)
    finally:
        ex.shutdown()
        spinner.join(timeout=10)
        physics.destroy_node()
        rclpy.try_shutdown(context=ctx)
    row = physics.stage.external_bodies.index("grip_l")
    np.testing.assert_array_equal(physics.stage.physics.external_wrenches()[row], [0, 0, -20, 0, 0, 0])
    assert physics.dropped[messages.EXTERNAL_WRENCH_INPUT] == 0


def test_push_without_physics_times_out_naming_the_topic(ros_domain_id):
    res = run("push", "grip_l", "--force", 0, 0, -20, "--timeout", 0.5)
    assert res.returncode == 1 and "no subscriber of /dhm/external_wrench_input" in res.stderr


@pytest.mark.parametrize("topic", [messages.TASK_STATE, "/subject1/task_state"])
def test_echo_names_the_fields_of_optional_and_namespaced_topics(topic):
    """/dhm/task_state is an optional contract topic: echo names its fields as for the required
    ones (it printed the bare Float64MultiArray), also in a graph under another namespace."""
    from fatigue_dhm_ros.messages.ros import encode_array
    from fatigue_dhm_ros.tools.topic import echo_text

    text = echo_text(topic, encode_array(messages.TASK_STATE, 12.7, 1270, [6.0, 0.0, 0.7]), {})
    assert text.startswith("t = 12.700000 s  step = 1270  field (3,)"), text
    assert [ln.split() for ln in text.splitlines()[1:]] == [["cycle", "6"], ["phase", "0"], ["phase_time", "0.7"]]
    assert echo_text("/diagnostics", "raw", {}) == "raw"


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_echo_stops_quietly_on_ctrl_c_and_sigterm(ros_domain_id, sig):
    """`topic echo` runs until stopped. SIGTERM (`timeout`, a supervisor), or SIGINT where Python's
    own handler is not installed (a background job of a script), shut rclpy's context down and the
    next spin raised ExternalShutdownException: a traceback and exit 1. Ctrl-C on a terminal gave
    KeyboardInterrupt and 130; both are 130 now, quietly."""
    import time

    import rclpy

    proc = subprocess.Popen(cli("topic", "echo", "/dhm/nothing", "--timeout", DEADLINE), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = rclpy.create_node("echo_watcher", context=ctx)
    try:   # signal it once its node is in the graph, i.e. while it spins waiting for a publisher
        end = time.monotonic() + DEADLINE
        while not any(n.startswith("fatigue_dhm_topic_") for n in node.get_node_names()):
            assert time.monotonic() < end and proc.poll() is None, "the echo node never appeared"
            time.sleep(0.1)
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)
    time.sleep(0.5)
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=DEADLINE)
    assert proc.returncode == 130 and "Traceback" not in err, err


def test_a_shutdown_between_two_spins_is_a_quiet_stop_and_other_errors_are_not(ros_domain_id):
    """A signal that lands between two spins shuts the context down outside spin_once: the next
    spin fails to build its wait set on the dead context (RCLError, not ExternalShutdownException;
    seen once in CI as a traceback and exit 1). The command stops quietly with 130 all the same;
    an error on a live context still propagates."""
    import pytest
    import rclpy

    from fatigue_dhm_ros.tools.topic import _with_graph

    def shut_down_then_spin(args, g):
        rclpy.shutdown()            # what rclpy's signal handler does
        g.spin(0.01)
        return 0

    assert _with_graph(shut_down_then_spin)(None) == 130

    def fails(args, g):
        raise ValueError("a real error")

    with pytest.raises(ValueError, match="a real error"):
        _with_graph(fails)(None)
