"""Shared wiring of the loop nodes: parameters, QoS, the graph table, input matching by
step, validation, the ready handshake, timeouts, executors and ``main``.

Parameters: every node reads what the params file (``--ros-args --params-file``, sections
``/**`` and ``<node_name>``) and ``-p`` give it as the same flat dotted keys as the library
(core/config/params.py readers), so a bad file fails at start with a ParameterError naming the key,
then declares every key its readers read, read only, with a descriptor (nodes/declared.py).
Node-graph keys (prefix ``launch``):

- ``launch.record`` (bool, false)  a recorder_node is part of the graph (one more
  subscriber to wait for on every topic)
- ``launch.viewer`` (bool, false)  a viewer_node is part of the graph (one more subscriber
  to wait for on the state topics and /dhm/task_errors; nodes/viewer_node.py)
- ``launch.timeout`` (s, 30)   wall time a stage may wait for an input of a step before
  reporting the missing topic (or, when nothing of the step came, every input, the publishers
  matched and whether its own output was acknowledged); physics fails the run after it
- ``launch.ready_timeout`` (s, 120)  wall time physics waits for the graph handshake
- ``launch.qos_depth`` (int, 1000)  keep_last depth of the loop topics. Lock-step keeps
  one message per topic in flight between stages, but the recorder is not in the loop:
  the depth is how many steps (10 s at 100 Hz) it may lag before samples are lost
- ``launch.executor`` (events|single, events)
- ``launch.state_bundle`` (bool, true)  physics also publishes each state as one message
  (:data:`STATE_BUNDLE`) that the controllers and the recorder read instead of the four state
  topics; false where another publisher of the contract topics feeds them (``fatigue-dhm play``)
- ``launch.clock_decimation`` (steps, 10)  physics publishes /clock every N-th step: the
  nodes' use_sim_time clocks serve their logs, and every loop message carries its step's
  stamp, so no stage waits for /clock; the recorder writes /clock of every step itself
- ``launch.progress_period`` (s, 5)  wall time between two progress lines and /diagnostics of physics

Namespaces: the nodes are created in ``dhm`` (the contract's /dhm/... names) unless given
another (``-r __ns:=/subject1``, ``fatigue-dhm launch --namespace``); every loop topic and the
ready topic are created relative, so they follow it.

Handshake (no sleeping for discovery): each node publishes its name once on
``ready`` (``/dhm/ready`` by default) (reliable, transient_local) when every publisher of it has matched the
subscribers the graph table says it has and every subscription has a publisher. The
physics node starts step 0 only when all expected nodes are ready, so no message of the
first step can meet an unmatched reader.

Stopping (SIGINT/SIGTERM, handled by :func:`spin`, not by rclpy's handlers, which would shut
the context down at once): a node publishes nothing after the request, waits until its
readers have acknowledged everything it did publish (:meth:`LoopNode.flush`, the writer
would otherwise take unsent or unrepaired samples with it), then closes; the recorder
drains what is still queued in its subscriptions before it finalises the bag. Stopping a
graph in data-flow order (physics, the stages, the recorder last: tools/launcher.py) so
leaves every published message in the bag.
"""

from __future__ import annotations

import importlib
import json
import os
import signal
import sys
import threading
import time
from functools import partial
from typing import Any, Iterable

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future
from std_msgs.msg import String

from .. import messages
from ..core.config.params import RecordingParams
from ..core.model.exertion import exertion_on
from ..core.runtime.config_tree import ScenarioConfig
from ..errors import FatigueDHMError, RunError
from ..messages.bundle import BUNDLE_TYPE, unpack_bundle
from ..messages.contract import NAMESPACE, frame_prefix, relative_name
from ..node_list import LAUNCHER_PID_ENV, RECORDER, STAGE_NODES, VIEWER
from .declared import AUTO_PARAMS, declare_read

READY = "/dhm/ready"
READY_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                       history=HistoryPolicy.KEEP_LAST, durability=DurabilityPolicy.TRANSIENT_LOCAL)
READY_SUB_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                           history=HistoryPolicy.KEEP_LAST, durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""Ready messages of all nodes share one keyless topic: a reader of depth 1 would keep
only the last of several that arrive together, so readers keep 100."""
FLUSH_TIMEOUT = 5.0
"""s a stopping node waits for its readers' acknowledgments: a guard against a dead reader
(Fast DDS answers on its heartbeat, 3 s by default), never a measured duration."""

_STATE = (messages.JOINT_STATES, messages.BASE_STATE, messages.EXTERNAL_WRENCH)   # what a controller reads
VIEWER_FEED: dict[str, str] = {t: f"/dhm/viewer_feed/{relative_name(t)}" for t in (
    messages.JOINT_STATES, messages.BASE_STATE, messages.CONTACT_WRENCHES, messages.EXTERNAL_WRENCH,
    messages.TASK_ERRORS)}
"""Contract topic -> the feed the viewer reads it from: its publisher sends every
``viz.decimation``-th message a second time there (the same bytes), so the other steps never
leave the publisher for the viewer (a delivery costs both ends ~0.1 ms CPU on 2 cores)."""
BOUNDS_FEED = "/dhm/diagnostics_feed/fatigued_max_torque"
"""Every ``launch.clock_decimation``-th /dhm/fatigued_max_torque, for the bounds physics names
in its progress lines and /diagnostics (best effort, depth 1; not waited for)."""
FEED_SOURCE: dict[str, str] = {**{feed: t for t, feed in VIEWER_FEED.items()},
                               BOUNDS_FEED: messages.FATIGUED_MAX_TORQUE}
"""Feed topic -> the contract topic whose messages it repeats (its type and layout)."""
STATE_BUNDLE = "/dhm/bundle/state"
"""Physics' state of a step in one message (messages/bundle.py): the bytes of /dhm/joint_states,
base_state, contact_wrenches and external_wrench, which it also publishes as the contract has
them. With ``launch.state_bundle`` (default true) the controllers and the recorder read the
bundle instead of those four topics: one delivery to each instead of three or four."""
BUNDLED: dict[str, tuple[str, ...]] = {STATE_BUNDLE: (messages.JOINT_STATES, messages.BASE_STATE,
                                                      messages.CONTACT_WRENCHES, messages.EXTERNAL_WRENCH)}
"""Bundle topic -> the contract topics it carries, in order."""
BUNDLE_READERS = ("dummy_controller_node", "constrained_controller_node", RECORDER)
"""The roles that read :data:`STATE_BUNDLE` (with ``launch.state_bundle``): every input of theirs it carries."""
RECORDED = tuple(t for t in messages.TOPICS if t != messages.CLOCK)
"""What the recorder subscribes to: every contract topic but /clock, which it writes itself
for every step from the stamp of /dhm/joint_states (the same bytes physics would send), so
/clock itself may go at a decimated rate (``launch.clock_decimation``)."""
GRAPH: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "physics_node": ((messages.TORQUE_COMMAND,),
                     (STATE_BUNDLE,) + _STATE + (messages.CLOCK, messages.CONTACT_WRENCHES)
                     + tuple(VIEWER_FEED[t] for t in _STATE + (messages.CONTACT_WRENCHES,))),
    "dummy_controller_node": (_STATE, (messages.DESIRED_TORQUE,)),
    "strength_estimator_node": ((messages.JOINT_STATES,), (messages.MAX_TORQUE,)),
    "fatigue_node": ((messages.DESIRED_TORQUE, messages.MAX_TORQUE),
                     (messages.FATIGUED_MAX_TORQUE, messages.FATIGUE_STATE, BOUNDS_FEED)),
    "constrained_controller_node": (_STATE + (messages.FATIGUED_MAX_TORQUE,),
                                    (messages.TORQUE_COMMAND, messages.TASK_ERRORS,
                                     VIEWER_FEED[messages.TASK_ERRORS])),
    VIEWER: (tuple(VIEWER_FEED.values()), ()),
    RECORDER: (RECORDED, ()),
}
"""role -> (input topics, output topics): the lock-step graph of docs/reference/contract.md (the viewer and the
recorder read the loop and are not in it; the viewer's own topics are not loop topics). Outputs are
published in this order: first what the next stage of the loop waits for, then what only
the recorder reads (a publish to several readers costs about 0.1 ms on 2 cores), then the
decimated feeds (:data:`VIEWER_FEED`, :data:`BOUNDS_FEED`). /clock has no reader in the table:
the nodes' use_sim_time clocks (logs) follow it, nothing of a step waits for it."""

TASK_GRAPH: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "physics_node": ((), (messages.TASK_STATE,)),
    RECORDER: ((messages.TASK_STATE,), ()),
}
"""The optional topics of a run with a ``task`` section, added to :data:`GRAPH`."""

EXERTION_GRAPH: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "fatigue_node": ((), (messages.EXERTION, messages.FATIGUE_UNITS)),
    RECORDER: ((messages.EXERTION, messages.FATIGUE_UNITS), ()),
}
"""The optional topics of a run with the exertion proxy (core/model/exertion.py ``exertion_on``);
with ``task.stop.criterion: exertion`` physics also waits for /dhm/exertion of each step."""

RUN_END = "/dhm/run_end"
"""Not a contract topic (std_msgs/String, transient local, JSON ``{"steps": N, "reason": ...}``):
physics announces that a task's stop criterion ended the run after N states, so the
recorder knows how many steps to wait for."""


ADAPTATION_GRAPH: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "dummy_controller_node": ((messages.FATIGUED_MAX_TORQUE,), ()),
}
"""With posture adaptation (``controller.adaptation.model`` other than none) the dummy
controller reads τ_max(f) too: that of step k − 1 enters its step k (the posture reference
of step k, core/runtime/stages.py StepController; nodes/controller_node.py)."""
def topic_type(topic: str) -> str:
    """The message type of a contract, feed or bundle topic."""
    if topic in BUNDLED:
        return BUNDLE_TYPE
    return messages.SPECS[FEED_SOURCE.get(topic, topic)].msgtype


def subscribed(role: str, inputs: tuple[str, ...], bundle: bool = True) -> tuple[str, ...]:
    """The topics a role subscribes to for its ``inputs``: with ``bundle`` a reader of
    :data:`STATE_BUNDLE` takes the inputs it carries from it."""
    if not bundle or role not in BUNDLE_READERS:
        return inputs
    parts = set(BUNDLED[STATE_BUNDLE])
    return (STATE_BUNDLE,) + tuple(t for t in inputs if t not in parts)


def run_graph(flat) -> dict[str, tuple[tuple[str, ...], tuple[str, ...]]]:
    """:data:`GRAPH` of a run with the flat parameters ``flat`` (plus :data:`TASK_GRAPH` with a
    task, :data:`ADAPTATION_GRAPH` with posture adaptation, :data:`EXERTION_GRAPH` with the
    exertion proxy)."""
    extras = []
    if any(k.startswith("task.") for k in flat):
        extras.append(TASK_GRAPH)
    if flat.get("controller.adaptation.model", "none") != "none":
        extras.append(ADAPTATION_GRAPH)
    if exertion_on(flat):
        extras.append(EXERTION_GRAPH)
        if flat.get("task.stop.criterion") == "exertion":
            extras.append({"physics_node": ((messages.EXERTION,), ())})
    graph = GRAPH
    for extra in extras:
        graph = {role: (ins + extra.get(role, ((), ()))[0], outs + extra.get(role, ((), ()))[1])
                 for role, (ins, outs) in graph.items()}
    return graph


class StageError(RunError):
    """A node cannot go on (timeout, diverged simulation, solver failure); the run stops."""



def ready_orders(msg) -> dict:
    """The axis orders ('task', 'body', 'unit') a /dhm/ready message announces; {} if it has none."""
    try:
        info = json.loads(msg.data)
    except ValueError:
        return {}
    return {key: list(info[key]) for key in ("task", "body", "unit") if isinstance(info, dict) and key in info}

LATEST_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT, history=HistoryPolicy.KEEP_LAST,
                        durability=DurabilityPolicy.VOLATILE)
"""The latest message only, off the loop's reliable path (:data:`BOUNDS_FEED`)."""


def loop_qos(depth: int = 1000) -> QoSProfile:
    """Contract QoS of the loop topics: reliable, keep_last(depth), volatile."""
    return QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE,
                      history=HistoryPolicy.KEEP_LAST, durability=DurabilityPolicy.VOLATILE)


def msg_class(msgtype: str):
    """'pkg/msg/Name' -> the rclpy message class."""
    pkg, _, name = msgtype.split("/")
    return getattr(importlib.import_module(f"{pkg}.msg"), name)


def expected_subscribers(topic: str, record: bool, graph=GRAPH, viewer: bool = False, bundle: bool = True) -> int:
    """Subscribers a publisher of ``topic`` must match before the graph is connected."""
    return sum(1 for role, (ins, _) in graph.items()
               if topic in subscribed(role, ins, bundle)
               and (record or role != RECORDER) and (viewer or role != VIEWER))


def expected_nodes(record: bool, viewer: bool = False) -> set[str]:
    return set(STAGE_NODES) | ({RECORDER} if record else set()) | ({VIEWER} if viewer else set())


def override_values(node: Node) -> dict[str, Any]:
    """The parameters the params file / ``-p`` / ``parameter_overrides`` gave the node, as the
    flat dict of core/config/params.py (arrays as lists, a PARAMETER_NOT_SET value — YAML ``[]`` or
    ``~`` — as [], the empty list the library's ``load_params`` sees).

    rclpy (Jazzy) has no public reader of the overrides, hence the one private attribute read
    here; the node then declares what its readers read (nodes/declared.py).
    """
    flat = {}
    for name, p in node._parameter_overrides.items():
        if name in AUTO_PARAMS:
            continue
        value = p.value
        if value is None:
            value = []
        elif not isinstance(value, (bool, int, float, str)):
            value = list(value)
        flat[name] = value
    return flat


class _DeclaredAfterInit(type):
    """Metaclass of the loop nodes: once a node's ``__init__`` (base and subclass: every reader
    has run) is done, it declares the parameters the readers read."""

    def __call__(cls, *args, **kwargs):
        node = super().__call__(*args, **kwargs)
        node.declared = declare_read(node, node.flat)
        return node


class LoopNode(Node, metaclass=_DeclaredAfterInit):
    """Base of the loop nodes: ``on_step(k, inputs) -> {topic: msg}`` answers step k once
    every input topic of the role has a valid message for k (matched by step index).

    Invalid messages are logged with the MessageError text and dropped (``self.dropped``
    counts them per topic); the node keeps running.
    """

    ROLE = ""
    FINISHES = False  # the run is over when every FINISHES node is done
    IN_LOOP = True    # answers every step: a step of which nothing arrives is reported (the recorder
                      # and the viewer are not in the loop: they may lag it, or skip steps)

    def __init__(self, node_name: str | None = None, namespace: str = NAMESPACE, **kwargs):
        # topics are created relative (/dhm/x -> 'x'): resolved in the node's namespace, 'dhm'
        # unless given or remapped (-r __ns:=/subject1), so the contract names are the defaults
        super().__init__(node_name or self.ROLE, namespace=namespace, **kwargs)
        # the configuration tree, read once (core/runtime/config_tree.py); its readers (and any of the
        # subclass's) record what they read: declared after __init__
        self.flat = RecordingParams(override_values(self))
        self.config = ScenarioConfig.from_params(self.flat)
        self.cfg = self.config.launch
        self.dt = self.config.sim.dt
        self.graph = run_graph(self.flat)
        self.inputs, outputs = self.graph[self.ROLE]
        # the viewer feeds exist where a viewer is part of the graph
        self.outputs = tuple(t for t in outputs if (self.cfg.viewer or t not in VIEWER_FEED.values())
                             and (self.cfg.state_bundle or t not in BUNDLED))
        self.qos = loop_qos(self.cfg.qos_depth)
        self.feed_every = {t: self.cfg.clock_decimation if t == BOUNDS_FEED else self.config.viz.decimation
                           for t in self.outputs if t in FEED_SOURCE}
        self.pubs = {t: self.create_publisher(msg_class(topic_type(t)), relative_name(t),
                                              LATEST_QOS if t == BOUNDS_FEED else self.qos)
                     for t in self.outputs}
        # inputs arrive as serialized bytes (messages.decode_cdr reads the contract layouts
        # in place) and outputs are published as bytes (messages.cdr_*): no message objects
        self.subs = {t: self.create_subscription(msg_class(topic_type(t)), relative_name(t),
                                                 partial(self._on_input, t), self.qos, raw=True)
                     for t in subscribed(self.ROLE, self.inputs, self.cfg.state_bundle)}
        self.dropped: dict[str, int] = {t: 0 for t in (*self.inputs, *self.subs)}
        self.shapes: dict[str, tuple] = {}
        self.next_step = 0
        self.done = False
        self.stop_requested = False
        self.error: BaseException | None = None
        self.ready = False
        self._pending: dict[int, dict[str, Any]] = {}
        self._since: dict[int, float] = {}
        self._reported: set[int] = set()
        self._idle_reported: set[int] = set()
        self._answered_at: float | None = None   # monotonic time of the last answer (the handshake's before)
        self.run_steps: int | None = None   # steps of the run (sim.duration / sim.dt), set by the stages
        self.timeouts: list[str] = []  # the waiting reports logged so far
        self._started = time.monotonic()
        self._last_wait_log = 0.0
        self.ready_pub = self.create_publisher(String, relative_name(READY), READY_QOS)
        # internal timers run on the steady clock: with use_sim_time the node's ROS clock
        # follows /clock, which physics starts only after the handshake these timers drive
        self.steady_clock = Clock(clock_type=ClockType.STEADY_TIME)
        self._ready_timer = self.create_timer(0.02, self._check_ready, clock=self.steady_clock)
        self._watchdog = self.create_timer(0.5, self._check_waiting, clock=self.steady_clock)

    def resolved(self, topic: str) -> str:
        """The name a contract topic has in this node's graph (/dhm/x -> /NS/x, remaps applied)."""
        return self.resolve_topic_name(relative_name(topic))

    @property
    def frame_prefix(self) -> str:
        """TF frame prefix of the run: '' in the default namespace, else 'NS/' (docs/reference/contract.md)."""
        return frame_prefix(self.get_namespace())

    # ------------------------------------------------------------------ handshake
    def ready_info(self) -> dict:
        return {"node": self.get_name(), "role": self.ROLE}

    def unmatched(self) -> list[str]:
        want = {t: self.expected_subscribers(t) for t in self.pubs}
        out = [f"{t} (publisher: {p.get_subscription_count()}/{want[t]} subscribers)"
               for t, p in self.pubs.items() if p.get_subscription_count() < want[t]]
        out += [f"{t} (no publisher)" for t, s in self.subs.items() if s.get_publisher_count() < 1]
        return out

    def expected_subscribers(self, topic: str) -> int:
        """Subscribers this node's publisher of ``topic`` waits for before it is ready."""
        return expected_subscribers(topic, self.cfg.record, self.graph, self.cfg.viewer, self.cfg.state_bundle)

    def _check_ready(self) -> None:
        missing = self.unmatched()
        if missing:
            now = time.monotonic()
            if now - self._last_wait_log > 10.0 and now - self._started > 5.0:
                self._last_wait_log = now
                self.get_logger().info(f"waiting for the graph: {', '.join(missing)}")
            return
        self._ready_timer.cancel()
        self.ready = True
        self._answered_at = time.monotonic()
        self.ready_pub.publish(String(data=json.dumps(self.ready_info())))
        self.on_ready()

    def on_ready(self) -> None:
        """Called once the node's own edges are matched."""

    # ------------------------------------------------------------------ inputs
    def decode(self, topic: str, raw: bytes) -> tuple[int, Any]:
        """(step, decoded value) of serialized bytes; ``self.shapes[topic]`` pins per-run
        array sizes."""
        topic = FEED_SOURCE.get(topic, topic)
        value = messages.decode_cdr(topic, raw, shape=self.shapes.get(topic))
        if isinstance(value, messages.Stamped):
            if abs(value.time - value.step * self.dt) > 1e-6 * self.dt + 1e-9:
                raise messages.MessageError(f"{topic}: sim time {value.time} s does not match step "
                                     f"{value.step} × dt {self.dt} s")
            return value.step, value
        return messages.step_of(value.time if hasattr(value, "time") else value, self.dt, topic), value

    def split(self, topic: str, msg) -> list[tuple[str, bytes]]:
        """[(topic, bytes)] of a received message: a bundle's parts that are inputs of this node
        (an invalid bundle is logged and dropped), any other message as it came."""
        if topic not in BUNDLED:
            return [(topic, msg)]
        try:
            parts = unpack_bundle(msg, topic)
        except messages.MessageError as exc:
            self.dropped[topic] += 1
            self.get_logger().error(f"dropped invalid message: {exc}")
            return []
        return [(t, raw) for t, raw in parts.items() if t in self.dropped]

    def _on_input(self, topic: str, msg) -> None:
        for part, raw in self.split(topic, msg):
            self._on_message(part, raw)

    def _on_message(self, topic: str, msg) -> None:
        if self.error is not None or self.done:
            return
        try:
            k, value = self.decode(topic, msg)
        except messages.MessageError as exc:
            self.dropped[topic] += 1
            self.get_logger().error(f"dropped invalid message: {exc}")
            return
        if k < self.next_step:
            self.dropped[topic] += 1
            self.get_logger().error(f"dropped {topic} of step {k}: step {self.next_step} expected")
            return
        slot = self._pending.setdefault(k, {})
        self._since.setdefault(k, time.monotonic())
        if topic in slot:
            self.get_logger().warning(f"{topic}: second message for step {k}; keeping the newer")
        slot[topic] = value
        if len(slot) == len(self.inputs):
            del self._pending[k]
            self._since.pop(k, None)
            self.next_step = k + 1
            self._answered_at = time.monotonic()
            self._answer(k, {FEED_SOURCE.get(t, t): v for t, v in slot.items()})
        elif k == self.next_step and not self.stop_requested:
            self.on_partial(k, slot)

    def on_partial(self, k: int, inputs: dict) -> None:
        """Called when an input of step ``k`` arrived but others are missing: a stage may
        start work that needs only what it has (the constrained controller does)."""

    def _answer(self, k: int, inputs: dict) -> None:
        try:
            out = self.on_step(k, inputs)
        except Exception as exc:  # noqa: BLE001 - core failures stop the run, named
            self.fail(StageError(f"{self.get_name()}: step {k} failed: {type(exc).__name__}: {exc}"))
            return
        self.publish_all(out, k)

    def publish_all(self, out: dict, k: int) -> None:
        """Publish the outputs of step ``k`` in :data:`GRAPH` order; a feed repeats its source's
        bytes on every ``feed_every``-th step."""
        if self.stop_requested:
            return  # stopping: what is published now is what flush() waits for
        for topic in self.outputs:
            raw = out.get(topic)
            if raw is None and topic in self.feed_every and k % self.feed_every[topic] == 0:
                raw = out.get(FEED_SOURCE[topic])
            if raw is not None:
                self.pubs[topic].publish(raw)

    def on_step(self, k: int, inputs: dict) -> dict:
        raise NotImplementedError

    def _check_waiting(self) -> None:
        now = time.monotonic()
        for k, since in list(self._since.items()):
            if now - since > self.cfg.timeout and k not in self._reported:
                self._reported.add(k)
                missing = [t for t in self.inputs if t not in self._pending.get(k, {})]
                queued = self.take_queued(missing)
                text = (f"step {k}: no {', '.join(missing)} after {self.cfg.timeout:.1f} s "
                        f"(have {', '.join(self._pending.get(k, {})) or 'nothing'}"
                        + _queued_note(queued))
                self._report_waiting(text, queued)
        self._check_idle(now)

    def idle_since(self) -> float | None:
        """Monotonic time from which an input of ``next_step`` is due (None: none is due yet):
        for a stage, the handshake or its last answer."""
        return self._answered_at if self.IN_LOOP and self.ready else None

    def _check_idle(self, now: float) -> None:
        """Report a step of which not one input arrived within ``launch.timeout`` (the
        partial-step report above needs one): which inputs the node waits for and how many
        publishers each subscription has matched. Not after the last step of the run (a task's
        stop criterion may end it earlier: physics then stops first, the graph after it)."""
        k = self.next_step
        since = self.idle_since()
        if (since is None or self.done or self.error is not None or self.stop_requested or k in self._since
                or k in self._idle_reported or now - since <= self.cfg.timeout
                or (self.run_steps is not None and k >= self.run_steps)):    # the run is over
            return
        self._idle_reported.add(k)
        matched = ", ".join(f"{t} {s.get_publisher_count()}" for t, s in self.subs.items())
        unacked = self.unacknowledged()
        queued = self.take_queued(self.inputs)
        text = (f"step {k}: nothing received after {self.cfg.timeout:.1f} s (waiting for every input: "
                f"{', '.join(self.inputs)}; publishers matched: {matched}; what this node published "
                + (f"is not acknowledged by every reader on {', '.join(unacked)}" if unacked else
                   "is acknowledged by every reader")
                + _queued_note(queued))
        self._report_waiting(text, queued)

    def _report_waiting(self, text: str, queued: dict[str, list]) -> None:
        """Log a waiting report, keep it in ``timeouts``, then handle the messages found queued."""
        self.timeouts.append(text)
        self.get_logger().error(text)
        for topic, raws in queued.items():
            for raw in raws:
                self._on_input(topic, raw)

    def take_queued(self, topics) -> dict[str, list]:
        """The messages waiting in the subscriptions of ``topics`` (taken, not handled): the
        executor takes them as they come, so any found here were never delivered."""
        out: dict[str, list] = {}
        for topic in dict.fromkeys(t if t in self.subs else STATE_BUNDLE for t in topics):
            sub = self.subs[topic]
            while True:
                with sub.handle:
                    taken = sub.handle.take_message(sub.msg_type, sub.raw)
                if taken is None:
                    break
                out.setdefault(topic, []).append(taken[0])
        return out

    # ------------------------------------------------------------------ end
    def fail(self, exc: BaseException) -> None:
        if self.error is None:
            self.error = exc
            self.get_logger().error(str(exc))
        self._notify()

    def finish(self) -> None:
        self.done = True
        self._notify()

    def request_stop(self) -> None:
        """SIGINT/SIGTERM: publish nothing more; ``spin`` then flushes and closes."""
        self.stop_requested = True
        self._notify()

    def unacknowledged(self) -> list[str]:
        """Output topics with a sample some matched reader has not acknowledged (reliable QoS:
        an acknowledged sample is in that reader's queue), checked without waiting."""
        return [t for t, p in self.pubs.items() if not p.wait_for_all_acked(Duration(seconds=0))]

    def flush(self, timeout: float = FLUSH_TIMEOUT) -> list[str]:
        """Wait until every reader acknowledged what this node published (reliable QoS: an
        acknowledged sample is in the reader's queue, so the writer may go); returns the
        topics still unacknowledged after ``timeout`` s."""
        end = time.monotonic() + timeout
        late = [t for t, p in self.pubs.items()
                if not p.wait_for_all_acked(Duration(seconds=max(0.0, end - time.monotonic())))]
        if late:
            self.get_logger().warning(f"stopping with unacknowledged messages on {', '.join(late)} "
                                      f"after {timeout:.1f} s (a reader gone?)")
        return late

    def _notify(self) -> None:
        """Wake ``spin`` (it waits on a future, not by polling) when the run may be over."""
        hook = getattr(self, "on_state_change", None)
        if hook is not None:
            hook()

    def close(self) -> None:
        """Release resources (the recorder finalises its bag here)."""


def _queued_note(queued: dict[str, list]) -> str:
    """The end of a waiting report: the messages found queued in the subscriptions, if any."""
    if not queued:
        return ")"
    return (f"; queued but never delivered by the executor: "
            f"{', '.join(f'{t} {len(m)}' for t, m in queued.items())}, handled now)")


def make_executor(kind: str, context=None):
    if kind == "events":
        from rclpy.experimental import EventsExecutor
        return EventsExecutor(context=context)
    return SingleThreadedExecutor(context=context)


def launcher_gone() -> bool:
    """True when ``fatigue-dhm launch`` started this process (:data:`LAUNCHER_PID_ENV`) and has
    exited since without stopping it (SIGKILL, or its own parent killed): the process has been
    re-parented. Such a node would otherwise wait for a loop that never comes, forever, and answer
    the next graph of its ROS_DOMAIN_ID (transient-local topics). Under ``ros2 launch`` the
    variable is not set and this is always False."""
    pid = os.environ.get(LAUNCHER_PID_ENV, "")
    return pid.isdigit() and os.getppid() != int(pid)


def spin(nodes: Iterable[LoopNode], kind: str = "events") -> int:
    """Spin ``nodes`` on one executor until every FINISHES node is done (0), a node fails
    (1) or the process is asked to stop (SIGINT/SIGTERM: 0, handled here when called on the
    main thread). Then flushes every node, finished or not (a stopped or failed run keeps what
    it published; physics, done after the last command, waits until the recorder, which lags
    the loop, has acknowledged its last states: a sample that needs a repair is lost once its
    writer is gone) and closes the nodes (the recorder drains its queues and finalises its bag)."""
    nodes = list(nodes)
    context = nodes[0].context
    ex = make_executor(kind, context)
    for n in nodes:
        ex.add_node(n)
    code = 0
    over = Future()

    def check() -> None:
        finishing = [n for n in nodes if n.FINISHES]
        if not over.done() and (any(n.error is not None or n.stop_requested for n in nodes)
                                or (finishing and all(n.done for n in finishing))):
            over.set_result(True)

    def stop(signum, frame) -> None:
        for n in nodes:
            n.request_stop()

    for n in nodes:
        n.on_state_change = check
    old_handlers = {}
    if threading.current_thread() is threading.main_thread():
        old_handlers = {s: signal.signal(s, stop) for s in (signal.SIGINT, signal.SIGTERM)}
    check()
    try:
        while rclpy.ok(context=context) and not over.done():
            ex.spin_until_future_complete(over, timeout_sec=1.0)
            if not over.done() and launcher_gone():
                print(f"[{nodes[0].get_name()}] the launcher (pid {os.environ[LAUNCHER_PID_ENV]}) is gone: "
                      "stopping", file=sys.stderr)
                stop(None, None)
        code = 1 if any(n.error is not None for n in nodes) else 0
    except (KeyboardInterrupt, ExternalShutdownException):
        code = 0
    finally:
        for n in nodes:
            n.stop_requested = True  # nothing is published any more
        if context.ok():
            for n in nodes:   # finished or not: a sample a reader has not acknowledged may need a repair
                n.flush()
        for n in nodes:
            try:
                n.close()
            except Exception as exc:  # noqa: BLE001 - keep closing the others
                print(f"[{n.get_name()}] error while closing: {exc}", file=sys.stderr)
                code = code or 1
        ex.shutdown()
        for n in nodes:
            n.destroy_node()
        for s, handler in old_handlers.items():
            signal.signal(s, handler)
    return code


def main_for(node_cls, args=None) -> int:
    """Console-script body: init, build the node (exit 2 naming a bad parameter), spin.

    SIGINT/SIGTERM are ``spin``'s (not rclpy's, which would shut the context down with
    messages still queued): the node stops publishing, flushes and closes (the recorder
    drains its queues and finalises its bag)."""
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    try:
        try:
            node = node_cls()
        except FatigueDHMError as exc:   # a bad parameter (exit 2), model or input file
            print(f"[{node_cls.ROLE}] bad parameters: {exc}", file=sys.stderr)
            return exc.exit_code
        return spin([node], node.cfg.executor)
    finally:
        rclpy.try_shutdown()
