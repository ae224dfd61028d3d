"""Recorder node: every contract topic, as serialized bytes, straight into a rosbag2 bag.

Subscribes with ``raw=True`` (the bag holds the exact bytes the publishers sent), bag
time = sim time read from the message stamp, one connection per topic with the loop's
offered QoS. /clock is the exception: physics sends it every ``launch.clock_decimation``-th
step only, so the recorder writes the /clock of every step itself, with the stamp of
/dhm/joint_states (the bytes physics sends for that step: ``messages.cdr_clock``).
Custom metadata: the run's parameters, scenario name, joint/contact/body orders, and the task
order announced by the constrained controller's ready message.
It finishes by itself once every topic has ``sim.duration / sim.dt`` messages, and
finalises the bag on any stop (SIGINT, SIGTERM, a failing node, an exception), after
draining every message already delivered to its subscriptions: it is not in the loop and
may lag it, so a stop finds messages queued that it has not taken yet. Stopped after the
nodes it records (tools/launcher.py), which flush before they exit, it so loses nothing.

It also records the viewer topics (messages/scene.py: /robot_description and /tf_static once,
/tf, markers and wrenches every ``viz.decimation``-th step). With a viewer node in the graph
(``launch.viewer``, as ``fatigue-dhm launch`` and the launch file run it) it records the markers
and wrenches that node publishes and waits for them as for the loop topics; it writes
/robot_description, /tf_static and /tf itself, /tf from the state it records (only the
transforms, the cheap part of the scene: /tf is global, so a recorder that subscribed to it
would record every graph of the domain, and a venv without tf2_msgs has no live /tf). Without a
viewer node it computes all of them from the recorded state (the graphs the tests build).

Under a namespace the bag holds the resolved names (/NS/joint_states ...), TF frames prefixed
``NS/``, and the custom metadata ``namespace`` (absent in the default ``/dhm``) by which
core/bagio/bag.py reads them back as the contract names.

Parameters: ``recorder.path`` (bag directory to create), ``recorder.storage`` (mcap|sqlite3),
``recorder.compression`` (none|zstd|lz4: compressed mcap chunks; bench/bench_bag_write.py
measures what each costs the writer).
"""

from __future__ import annotations

import json
import sys
from functools import partial

from std_msgs.msg import String

from .. import messages
from ..core.bagio.bag import BagWriter
from ..core.runtime.provenance import run_metadata
from ..core.runtime.scenario import Scenario
from ..messages.contract import NAMESPACE, relative_name
from ..messages.scene import SceneWriter, StepAssembler, viewer_stamp_ns
from ..messages.wire import cdr_clock_ns
from .base import READY, READY_SUB_QOS, RUN_END, LoopNode, main_for, msg_class, ready_orders


class RecorderNode(LoopNode):
    ROLE = "recorder_node"
    IN_LOOP = False
    FINISHES = True

    def __init__(self, node_name: str | None = None, **kwargs):
        super().__init__(node_name, **kwargs)
        recorder = self.config.recorder
        path, storage, compression = recorder.require_path(), recorder.storage, recorder.compression
        scenario = Scenario.from_config(self.config)
        self.steps = scenario.steps
        namespace = self.get_namespace()
        extra = {} if namespace == f"/{NAMESPACE}" else {"namespace": namespace}   # default bags unchanged
        meta = run_metadata(self.flat, body=self.config.external_bodies,
                            scenario=scenario.name, source="fatigue-dhm launch (recorder_node)", **extra)
        self.writer = BagWriter(path, storage, meta, qos_depth=self.cfg.qos_depth, compression=compression).open()
        # the bag holds the names as resolved in this graph (/NS/joint_states under a namespace)
        self.names = {topic: self.resolved(topic) for topic in (messages.CLOCK, *self.inputs)}
        for topic in self.names:
            self.writer.add_topic(self.names[topic], messages.SPECS[topic].msgtype)
        # viewer topics (/tf, markers, wrenches; viz.*) derived from the recorded state
        self.viewer = SceneWriter(scenario, None, self.config.external_bodies,
                                  namespace=namespace, prefix=self.frame_prefix)
        self.viewer.register(self.writer)
        for record in self.viewer.initial():
            self.writer.write(*record)
        # a viewer node publishes markers and wrenches: recorded as published; /tf computed here
        live = self.viewer.live_topics if self.cfg.viewer and self.viewer.config.enabled else {}
        self.live_types = dict(live)
        for topic, msgtype in live.items():
            self.writer.add_topic(topic, msgtype)
            self.subs[topic] = self.create_subscription(msg_class(msgtype), topic, partial(self._on_input, topic),
                                                        self.qos, raw=True)
        self.assembler = StepAssembler(scenario.dt, self.viewer.config.decimation,
                                       needed=StepAssembler.TF_NEEDED if live else None)
        self.counts = {t: 0 for t in self.names}
        self.live_counts = {t: 0 for t in live}
        self.create_subscription(String, relative_name(READY), self._on_ready_msg, READY_SUB_QOS)
        self.create_subscription(String, relative_name(RUN_END), self._on_run_end, READY_SUB_QOS)
        if self.steps == 0:
            self.finish()

    def _on_ready_msg(self, msg: String) -> None:
        for key, order in ready_orders(msg).items():
            self.writer.set_metadata(key, order)

    def _on_run_end(self, msg: String) -> None:
        """Physics ended the run early (a task's stop criterion): wait for that many steps."""
        try:
            info = json.loads(msg.data)
            self.steps = int(info["steps"])
        except (ValueError, KeyError, TypeError):
            self.get_logger().error(f"{RUN_END}: not a run-end message: {msg.data!r}")
            return
        self.writer.set_metadata("task_stop", info)
        self._maybe_finish()

    def _maybe_finish(self) -> None:
        viewer_steps = self.viewer.expected_count(self.steps)
        if (not self.done and all(c >= self.steps for c in self.counts.values())
                and all(c >= viewer_steps for c in self.live_counts.values())):
            self.get_logger().info(f"recorded {self.steps} steps of {len(self.counts)} topics")
            self.finish()

    def _on_message(self, topic: str, raw: bytes) -> None:
        if topic in self.live_types:
            self._on_viewer_topic(topic, raw)
            return
        msgtype = messages.SPECS[topic].msgtype
        try:
            t_ns = messages.stamp_ns_of_cdr(msgtype, raw)
        except messages.MessageError as exc:   # bytes without a readable stamp: log and drop
            self.dropped[topic] += 1
            self.get_logger().error(f"{topic}: dropped, no sim time in the message ({exc})")
            return
        if topic == messages.JOINT_STATES:    # with /clock of the step: nothing waits for the live one
            self.writer.write_many(((self.names[messages.CLOCK], messages.CLOCK_TYPE, t_ns, cdr_clock_ns(t_ns)),
                                    (self.names[topic], msgtype, t_ns, raw)))
            self.counts[messages.CLOCK] += 1
        else:
            self.writer.write(self.names[topic], msgtype, t_ns, raw)
        self.counts[topic] += 1
        if self.viewer.config.enabled:
            self._record_viewer(topic, t_ns, raw)
        if self.counts[topic] >= self.steps:
            self._maybe_finish()

    def _on_viewer_topic(self, topic: str, raw: bytes) -> None:
        """A marker or wrench message of the viewer node: into the bag at its own stamp."""
        try:
            t_ns = viewer_stamp_ns(self.live_types[topic], raw)
        except ValueError as exc:
            self.get_logger().error(f"{topic}: dropped, {exc}")
            return
        self.writer.write(topic, self.live_types[topic], t_ns, raw)
        self.live_counts[topic] += 1
        self._maybe_finish()

    def _record_viewer(self, topic: str, t_ns: int, raw: bytes) -> None:
        try:
            state = self.assembler.add(topic, t_ns, raw)
            if state is None:
                records = ()
            else:
                records = self.viewer.tf_records(state) if self.live_types else self.viewer.records(state)
        except (ValueError, messages.MessageError) as exc:   # a state the run's parameters do not describe
            self.get_logger().warning(f"viewer topics off for the rest of the run: {exc}")
            self.viewer.config = type(self.viewer.config)(enabled=False)
            return
        for record in records:
            self.writer.write(*record)

    def drain(self) -> int:
        """Write every message still queued in the subscriptions; returns how many."""
        n = 0
        for topic, sub in self.subs.items():
            while True:
                with sub.handle:
                    taken = sub.handle.take_message(sub.msg_type, sub.raw)
                if taken is None:
                    break
                self._on_input(topic, taken[0])
                n += 1
        return n

    def close(self) -> None:
        try:
            if self.context.ok():
                n = self.drain()
                self.get_logger().info(f"closing: drained {n} queued messages; the bag holds "
                                       f"{min(self.counts.values())} complete steps")
        finally:
            self.writer.close()


def main(args=None) -> int:
    return main_for(RecorderNode, args)


if __name__ == "__main__":
    sys.exit(main())
