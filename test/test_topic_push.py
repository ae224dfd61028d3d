"""``topic push`` checks the wrench and the frame (against the bodies of the live run) before it
sends anything; ``--namespace`` reaches a graph under a namespace; ``echo --once --timeout``
gives up when no message comes (issue 23, items 2 and 3)."""
import subprocess
import sys
import threading
import time

import numpy as np
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from std_msgs.msg import String
from test_run_checks import CONFIG

from fatigue_dhm_ros import messages
from fatigue_dhm_ros.core.config.params import load_params
from fatigue_dhm_ros.nodes.physics_node import PhysicsNode

DEADLINE = 90.0  # s: a guard against hangs, never a measured duration


def topic(*argv, timeout=DEADLINE):
    return subprocess.run([sys.executable, "-m", "fatigue_dhm_ros.cli", "topic", *map(str, argv)],
                          capture_output=True, text=True, timeout=timeout)


@pytest.fixture
def physics(ros_domain_id):
    """A physics node under the namespace subject1 (waiting for its graph), whose run has the bodies
    grip_r (the scheduled push of reference.yaml) and head (the only input frame)."""
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    flat = {**load_params(CONFIG), "perturbations.input_frames": ["head"]}
    node = PhysicsNode(context=ctx, namespace="subject1", parameter_overrides=[Parameter(k, value=v)
                                                                             for k, v in flat.items()])
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    spinner = threading.Thread(target=ex.spin, daemon=True)
    spinner.start()
    yield node
    ex.shutdown()
    spinner.join(timeout=10)
    node.destroy_node()
    rclpy.try_shutdown(context=ctx)


@pytest.mark.parametrize("wrench, needle", [(["--force", "nan", 0, 0], "--force nan 0 0: must be 3 finite numbers"),
                                            (["--torque", 0, "inf", 0], "--torque 0 inf 0: must be 3 finite numbers")])
def test_push_refuses_a_non_finite_wrench_before_it_looks_for_the_graph(wrench, needle, ros_domain_id):
    """It used to wait for physics, send it and exit 0 (physics dropped it, in its own log)."""
    res = topic("push", "grip_l", *wrench, "--timeout", 0.5)
    assert res.returncode == 2 and needle in res.stderr, res.stderr


def test_push_checks_the_frame_against_the_bodies_of_the_live_run(physics):
    """grip_l is an input frame by default, but not of this run: physics would drop it, so push
    refuses it (exit 2, naming the run's bodies) and sends nothing; head is taken."""
    assert list(physics.stage.external_bodies) == ["grip_r", "head"]   # what the test is about
    res = topic("push", "grip_l", "--namespace", "subject1", "--force", 0, 0, -20, "--timeout", 60)
    assert res.returncode == 2, res.stderr
    assert "frame 'grip_l' is not a body of the run of /subject1/physics_node (valid: grip_r, head" in res.stderr
    res = topic("push", "head", "--namespace", "subject1", "--force", 0, 0, -20, "--timeout", 60)
    assert res.returncode == 0, res.stderr
    assert "/subject1/external_wrench_input" in res.stdout
    end = time.monotonic() + DEADLINE   # acknowledged = in physics' queue; its callback runs on the spinner
    row = physics.stage.external_bodies.index("head")
    while not physics.stage.physics.external_wrenches()[row].any() and time.monotonic() < end:
        time.sleep(0.01)
    np.testing.assert_array_equal(physics.stage.physics.external_wrenches()[row], [0, 0, -20, 0, 0, 0])
    assert physics.dropped[messages.EXTERNAL_WRENCH_INPUT] == 0


@pytest.fixture
def quiet_publisher(ros_domain_id):
    """/subject1/quiet has a publisher that never publishes (a graph that has ended, as seen by echo)."""
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = rclpy.create_node("quiet", context=ctx)
    node.create_publisher(String, "/subject1/quiet", 10)
    yield
    node.destroy_node()
    rclpy.try_shutdown(context=ctx)


@pytest.mark.parametrize("name", [["/subject1/quiet"], ["/dhm/quiet", "--namespace", "subject1"]])
def test_echo_once_times_out_when_no_message_comes(quiet_publisher, name):
    """The timeout covered only finding the publisher: echo --once then waited for ever (the
    guard of 30 s fails the old code with TimeoutExpired)."""
    res = topic("echo", *name, "--once", "--timeout", 3, timeout=30)
    assert res.returncode == 1, res.stderr
    assert "no message on /subject1/quiet within 3 s (0 of 1 received)" in res.stderr


def test_topic_list_under_a_namespace(quiet_publisher):
    res = topic("list", "--namespace", "subject1", "--wait-for", "quiet", "--spin-time", 60)
    assert res.returncode == 0, res.stderr
    assert res.stdout.split() == ["/subject1/quiet"]
