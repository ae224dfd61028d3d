"""The topic contract (docs/reference/contract.md): names, types and layouts, owned here only.

Every other module (decoders, CDR templates, nodes, the bag loader, tools) takes topic
names, message types, axis labels and the StepData field a topic carries from
:data:`SPECS`. Adding a topic of the contract is one :class:`TopicSpec` line below
(optional topics with ``optional=True``: published and recorded where a run has them).

Stamps and step index: state k is stamped with sim time ``t_k = k * dt`` (by
multiplication, never accumulation). Float64MultiArray topics carry it in-band:
``data_offset = 2``, ``data[0] = t_k`` (s), ``data[1] = k``, payload row-major from
``data[2]``. JointState topics stay plain ``sensor_msgs/JointState`` (``header.stamp =
t_k``, empty frame_id): their step is derived, ``k = round(t / dt)``
(``validation.step_of``). Bag timestamps are ``t_k`` in nanoseconds (:func:`time_to_ns`).
"""

from __future__ import annotations

from dataclasses import dataclass

from ..core.config.namespace import (
    NAMESPACE,  # noqa: F401
    contract_name,  # noqa: F401
    frame_prefix,  # noqa: F401
    in_namespace,  # noqa: F401
    relative_name,  # noqa: F401
)
from ..core.model import names

CLOCK = "/clock"
JOINT_STATES = "/dhm/joint_states"
BASE_STATE = "/dhm/base_state"
DESIRED_TORQUE = "/dhm/desired_torque"
MAX_TORQUE = "/dhm/max_torque"
FATIGUE_STATE = "/dhm/fatigue_state"
FATIGUED_MAX_TORQUE = "/dhm/fatigued_max_torque"
TORQUE_COMMAND = "/dhm/torque_command"
CONTACT_WRENCHES = "/dhm/contact_wrenches"
EXTERNAL_WRENCH = "/dhm/external_wrench"
TASK_ERRORS = "/dhm/task_errors"
TASK_STATE = "/dhm/task_state"
EXERTION = "/dhm/exertion"
FATIGUE_UNITS = "/dhm/fatigue_units"

EXTERNAL_WRENCH_INPUT = "/dhm/external_wrench_input"
"""Not a contract topic: a user's wrench on a body of the human (geometry_msgs/WrenchStamped,
see ``validation.decode_wrench_input``); physics applies it from its next state on, and the
applied sum is what /dhm/external_wrench (and so the bag) carries."""

CLOCK_TYPE = "rosgraph_msgs/msg/Clock"
JOINT_STATE_TYPE = "sensor_msgs/msg/JointState"
ARRAY_TYPE = "std_msgs/msg/Float64MultiArray"
WRENCH_STAMPED_TYPE = "geometry_msgs/msg/WrenchStamped"

DATA_OFFSET = 2
"""Float64MultiArray stamp: data[0] = sim time (s), data[1] = step index."""

JOINT_STATE_FIELDS = ("position", "velocity", "effort")
"""The sequences of a sensor_msgs/JointState, in message order."""


@dataclass(frozen=True)
class TopicSpec:
    """Type and layout of one contract topic.

    ``labels``: axis labels of a Float64MultiArray (None for other types); ``axes``: the
    names along each axis, or None where the size is fixed per run (``body``, ``task``:
    those orders live in the bag's custom metadata). ``step_field``: the StepData field
    the topic carries (None: /clock carries the time, /dhm/joint_states q, qd and
    effort). ``required``: the JointState fields a message must fill. ``optional``: part
    of the contract only where a run publishes it (not in :data:`TOPICS`).
    """

    topic: str
    msgtype: str
    labels: tuple[str, ...] | None = None
    axes: tuple[tuple[str, ...] | None, ...] | None = None
    step_field: str | None = None
    required: tuple[str, ...] = ()
    optional: bool = False

    def shape(self) -> tuple[int | None, ...]:
        return tuple(None if a is None else len(a) for a in self.axes)


_JOINT_DIR = (names.COORDINATES, names.DIRECTIONS)

SPECS: dict[str, TopicSpec] = {s.topic: s for s in (
    TopicSpec(CLOCK, CLOCK_TYPE),
    TopicSpec(JOINT_STATES, JOINT_STATE_TYPE, required=JOINT_STATE_FIELDS),
    TopicSpec(BASE_STATE, ARRAY_TYPE, ("field",), (names.BASE_FIELDS,), "base"),
    TopicSpec(DESIRED_TORQUE, JOINT_STATE_TYPE, step_field="tau_des", required=("effort",)),
    TopicSpec(MAX_TORQUE, ARRAY_TYPE, ("joint", "direction"), _JOINT_DIR, "max_torque"),
    TopicSpec(FATIGUE_STATE, ARRAY_TYPE, ("joint", "direction", "compartment"),
              (names.COORDINATES, names.DIRECTIONS, names.COMPARTMENTS), "fatigue_state"),
    TopicSpec(FATIGUED_MAX_TORQUE, ARRAY_TYPE, ("joint", "direction"), _JOINT_DIR, "fatigued_max_torque"),
    TopicSpec(TORQUE_COMMAND, JOINT_STATE_TYPE, step_field="tau_cmd", required=("effort",)),
    TopicSpec(CONTACT_WRENCHES, ARRAY_TYPE, ("contact", "field"), (names.CONTACTS, names.WRENCH_FIELDS),
              "contact_wrenches"),
    TopicSpec(EXTERNAL_WRENCH, ARRAY_TYPE, ("body", "field"), (None, names.WRENCH_FIELDS), "external_wrench"),
    TopicSpec(TASK_ERRORS, ARRAY_TYPE, ("task", "field"), (None, names.TASK_FIELDS), "task_errors"),
    # optional topics (docs/reference/contract.md): published and recorded where the run has them
    TopicSpec(TASK_STATE, ARRAY_TYPE, ("field",), (names.TASK_STATE_FIELDS,), "task_state", optional=True),
    # with fatigue.exertion.enabled or task.stop.criterion exertion (core/model/exertion.py): the
    # Borg CR-10 proxy, and MA, MR, MF of each 3CC unit (unit names: the bag metadata 'unit')
    TopicSpec(EXERTION, ARRAY_TYPE, ("field",), (names.EXERTION_FIELDS,), "exertion", optional=True),
    TopicSpec(FATIGUE_UNITS, ARRAY_TYPE, ("unit", "compartment"), (None, names.COMPARTMENTS), "fatigue_units",
              optional=True),
)}
"""Every topic of the contract, required and optional -> its spec."""

TOPICS: dict[str, TopicSpec] = {t: s for t, s in SPECS.items() if not s.optional}
"""The contract topics every run publishes and records (the order here is publish order)."""

OPTIONAL_TOPICS: dict[str, TopicSpec] = {t: s for t, s in SPECS.items() if s.optional}
"""Optional contract topics: part of the contract where a run has them."""

ROBOT_DESCRIPTION = "/robot_description"
TF = "/tf"
TF_STATIC = "/tf_static"
MARKERS = "/dhm/markers"
FOOT_WRENCH = {"r": "/dhm/foot_wrench/right", "l": "/dhm/foot_wrench/left"}
EXTERNAL_WRENCH_OF = "/dhm/external_wrench/{body}"
STRING_TYPE = "std_msgs/msg/String"
TF_TYPE = "tf2_msgs/msg/TFMessage"
MARKER_ARRAY_TYPE = "visualization_msgs/msg/MarkerArray"

VIEWER_TOPICS: dict[str, str] = {
    ROBOT_DESCRIPTION: STRING_TYPE, TF_STATIC: TF_TYPE, TF: TF_TYPE, MARKERS: MARKER_ARRAY_TYPE,
    **{topic: WRENCH_STAMPED_TYPE for topic in FOOT_WRENCH.values()},
    EXTERNAL_WRENCH_OF: WRENCH_STAMPED_TYPE,
}
"""Optional viewer topics (docs/reference/contract.md) -> type: drawn by RViz/Foxglove, built by
:mod:`.scene`, recorded where the run has them (``viz.enabled``), never decoded by the
loop. /robot_description and /tf_static are transient local and sent once; the others
every ``viz.decimation``-th step. ``EXTERNAL_WRENCH_OF`` stands for one topic per body of
/dhm/external_wrench. Under a namespace /dhm/ becomes /NS/ (:func:`.scene.SceneTopics`)."""


STEP_FIELDS: dict[str, str] = {t: s.step_field for t, s in TOPICS.items() if s.step_field}
"""Contract topic -> the StepData field it carries (/clock: time; joint_states: q, qd, effort)."""

RUN_TOPICS: tuple[str, ...] = tuple(t for t in TOPICS if t != CLOCK)
"""The topics a recorded run needs (/clock is not needed: every array carries its stamp)."""

NONNEGATIVE = (MAX_TORQUE, FATIGUED_MAX_TORQUE)
"""Topics whose every value is a torque maximum, >= 0."""


def step_topics(sd, names, clock, joint_state, array) -> dict:
    """Every contract topic of one StepData, in :data:`TOPICS` (publish) order, then the
    optional topics whose StepData field is not None, made by the given encoders:
    ``clock(t)``, ``joint_state(t, position, velocity, effort, names)``, ``array(topic, t, step, value)``."""
    t, k = sd.time, sd.step
    out = {CLOCK: clock(t), JOINT_STATES: joint_state(t, sd.q, sd.qd, sd.effort, names)}
    for topic, spec in TOPICS.items():
        if topic in out:
            continue
        value = getattr(sd, spec.step_field)
        out[topic] = (joint_state(t, effort=value, names=names) if spec.labels is None
                      else array(topic, t, k, value))
    ordered = {topic: out[topic] for topic in TOPICS}
    for topic, spec in OPTIONAL_TOPICS.items():
        value = getattr(sd, spec.step_field, None)
        if value is not None:
            ordered[topic] = array(topic, t, k, value)
    return ordered


def required_fields(topic: str) -> tuple[str, ...]:
    """The JointState fields a contract topic must fill: all three on /dhm/joint_states,
    ``effort`` on the torque topics."""
    spec = SPECS.get(topic)
    return spec.required if spec is not None and spec.required else ("effort",)


def time_to_ns(t: float) -> int:
    """Sim time in s -> integer ns (the bag timestamp and header.stamp of step k)."""
    return int(round(float(t) * 1e9))


def sec_nsec(t: float) -> tuple[int, int]:
    """Sim time in s -> (sec, nanosec) of a builtin_interfaces/Time."""
    return divmod(time_to_ns(t), 1_000_000_000)


def row_major(shape) -> list[int]:
    """The ``stride`` of each MultiArrayDimension of a row-major payload of ``shape``."""
    strides, acc = [], 1
    for s in reversed(shape):
        acc *= s
        strides.append(acc)
    return strides[::-1]
