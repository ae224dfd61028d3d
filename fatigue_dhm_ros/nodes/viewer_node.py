"""Viewer node: what RViz and Foxglove draw of the operator, live, off the lock-step loop.

Reads the state (/dhm/joint_states, base_state, contact_wrenches, external_wrench) and
/dhm/task_errors of every ``viz.decimation``-th step (core/viz/scene.py ``VizConfig``) from their
viewer feeds (nodes/base.py ``VIEWER_FEED``: physics and the constrained controller send those
messages a second time there, so the other steps never reach this node), builds the scene of
that state (core/viz/scene.py, core/viz/tf.py) and publishes, as CDR bytes (messages/scene.py templates,
byte-equal to rosbags' serializer):

- ``/robot_description`` (std_msgs/String, transient local) once, at start;
- ``/dhm/markers`` (visualization_msgs/MarkerArray) and ``/dhm/foot_wrench/{right,left}``,
  ``/dhm/external_wrench/<body>`` (geometry_msgs/WrenchStamped);
- ``/tf`` and ``/tf_static`` (tf2_msgs/TFMessage; /tf_static transient local, once) when the
  ``tf2_msgs`` package is importable: a ROS 2 Jazzy install has it; PyPI has no wheel of it, so
  scripts/setup-venv builds it into the venv (scripts/build-tf2-msgs). Without it, no live TF.

The node so costs the loop one more reader per feed and per ``viz.decimation`` steps. The
recorder records the markers and wrenches it publishes; /tf it computes itself from the
recorded state (the cheap part of the scene, and a global topic: the /tf publisher waits for
no subscriber), so bags look the same with or without tf2_msgs; the live /tf bytes equal the
bag's (test/test_viewer_node.py).

It is in the graph with ``launch.viewer: true`` (``fatigue-dhm launch`` and the launch file set
it): physics then waits for it in the ready handshake, so it sees step 0. As a process
(``main``) it lowers its CPU priority to ``viz.nice`` (default 10): on a busy machine it takes
the CPU the loop leaves. With ``viz.enabled: false`` it subscribes but publishes nothing.
"""

from __future__ import annotations

import os
import sys
from types import SimpleNamespace

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import String

from .. import messages
from ..core.runtime.scenario import Scenario
from ..messages.contract import TF_TYPE, relative_name
from ..messages.scene import SceneWriter
from ..node_list import VIEWER
from .base import LoopNode, main_for, msg_class

LATCHED_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""/robot_description and /tf_static: sent once, kept for late subscribers (as robot_state_publisher)."""
TF_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST,
                    durability=DurabilityPolicy.VOLATILE)
"""/tf as tf2_ros' TransformBroadcaster offers it."""


def tf_message_class():
    """tf2_msgs' TFMessage, or None where the package is not installed (no PyPI wheel: scripts/setup-venv
    builds it, scripts/build-tf2-msgs)."""
    try:
        from tf2_msgs.msg import TFMessage
    except ImportError:
        return None
    return TFMessage


class ViewerNode(LoopNode):
    ROLE = VIEWER
    IN_LOOP = False

    def __init__(self, node_name: str | None = None, **kwargs):
        super().__init__(node_name, **kwargs)
        scenario = Scenario.from_config(self.config)
        bodies = self.config.external_bodies
        # contract names (/dhm/...), published relative: they follow the node's namespace
        self.scene = SceneWriter(scenario, None, bodies, prefix=self.frame_prefix)
        self.config = self.scene.config
        self.viewer_topics = dict(self.scene.live_topics) if self.config.enabled else {}
        tf_class = tf_message_class() if self.config.enabled else None
        if tf_class is not None:
            self.viewer_topics[messages.TF] = TF_TYPE
        for topic, msgtype in self.viewer_topics.items():
            qos = TF_QOS if topic == messages.TF else self.qos
            self.pubs[topic] = self.create_publisher(msg_class(msgtype), relative_name(topic), qos)
        if self.config.enabled:
            description = self.create_publisher(String, relative_name(messages.ROBOT_DESCRIPTION), LATCHED_QOS)
            description.publish(String(data=self.scene.urdf))
            self.latched = [description]
            if tf_class is not None:
                static = self.create_publisher(tf_class, relative_name(messages.TF_STATIC), LATCHED_QOS)
                (_, _, _, raw), = [r for r in self.scene.initial() if r[0] == messages.TF_STATIC]
                static.publish(raw)
                self.latched.append(static)
        self.get_logger().info(
            f"viewer topics every {self.config.decimation} steps: {', '.join(self.viewer_topics) or 'none'}"
            + ("" if tf_class is not None or not self.config.enabled else " (no live /tf: tf2_msgs not installed)"))

    def expected_subscribers(self, topic: str) -> int:
        # live viewers on /tf and the markers, what every viewer draws (viz.wait_for_viewers; default 0)
        viewers = self.config.wait_for_viewers if topic in (messages.TF, messages.MARKERS) else 0
        if topic == messages.TF:              # the recorder writes /tf itself (module docstring)
            return viewers
        if topic in self.viewer_topics:       # the recorder records them; other live viewers may come any time
            return (1 if self.cfg.record else 0) + viewers
        return super().expected_subscribers(topic)

    def _on_input(self, topic: str, msg) -> None:
        if self.config.enabled:
            super()._on_input(topic, msg)

    def on_step(self, k: int, inputs: dict) -> dict:
        base = inputs[messages.BASE_STATE]
        step = SimpleNamespace(step=k, time=base.time, t_ns=messages.time_to_ns(base.time),
                               q=inputs[messages.JOINT_STATES].position, base=base.array,
                               contact_wrenches=inputs[messages.CONTACT_WRENCHES].array,
                               external_wrench=inputs[messages.EXTERNAL_WRENCH].array,
                               task_errors=inputs[messages.TASK_ERRORS].array)
        if not self.stop_requested:
            for topic, _, _, raw in self.scene.records(step):
                if topic in self.pubs:
                    self.pubs[topic].publish(raw)
        return {}


class ViewerProcessNode(ViewerNode):
    """The viewer as a process of its own: it lowers the process's CPU priority to ``viz.nice``
    (never raises it). Composed into one process with the loop (``launch --composed``) the
    viewer is a :class:`ViewerNode` and the process keeps its priority."""

    def __init__(self, node_name: str | None = None, **kwargs):
        super().__init__(node_name, **kwargs)
        # Linux keeps a niceness per thread: DDS's threads exist already, so each is set
        tids = [int(t) for t in os.listdir("/proc/self/task")] if os.path.isdir("/proc/self/task") else [0]
        for tid in tids:
            try:
                if self.config.nice > os.getpriority(os.PRIO_PROCESS, tid):
                    os.setpriority(os.PRIO_PROCESS, tid, self.config.nice)
            except ProcessLookupError:   # a thread that ended meanwhile
                pass


def main(args=None) -> int:
    return main_for(ViewerProcessNode, args)


if __name__ == "__main__":
    sys.exit(main())
