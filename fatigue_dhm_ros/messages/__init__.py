"""The message layer: the topic contract and its messages, in six layers.

- :mod:`.contract` — topic names, types, layouts and stamps (docs/reference/contract.md): the one
  place that owns them (``SPECS``: required and optional topics).
- :mod:`.validation` — decoders that validate a received message into numpy arrays, and
  :class:`MessageError` naming what is wrong.
- :mod:`.wire` — CDR bytes by templates, an optimisation over rosbags' typestore
  serializer (the reference the tests compare byte for byte), both byte orders alike.
- :mod:`.columns` — many messages of one topic decoded at once into column arrays (bags).
- :mod:`.bundle` — several serialized messages of one step in one message (the graph's state bundle).
- :mod:`.ros` — the same messages as rclpy objects (tools that publish through rclpy, tests).

Every name is importable from ``fatigue_dhm_ros.messages``. Text formatting for ``topic
echo`` is a tool's concern, in ``tools/message_text.py``: this package imports nothing above it.
"""

from .columns import ArrayColumns, JointStateColumns, decode_columns
from .contract import (
    ARRAY_TYPE,
    BASE_STATE,
    CLOCK,
    CLOCK_TYPE,
    CONTACT_WRENCHES,
    DATA_OFFSET,
    DESIRED_TORQUE,
    EXERTION,
    EXTERNAL_WRENCH,
    EXTERNAL_WRENCH_INPUT,
    FATIGUE_STATE,
    FATIGUE_UNITS,
    FATIGUED_MAX_TORQUE,
    JOINT_STATE_FIELDS,
    JOINT_STATE_TYPE,
    JOINT_STATES,
    MARKERS,
    MAX_TORQUE,
    NONNEGATIVE,
    OPTIONAL_TOPICS,
    ROBOT_DESCRIPTION,
    RUN_TOPICS,
    SPECS,
    STEP_FIELDS,
    TASK_ERRORS,
    TASK_STATE,
    TF,
    TF_STATIC,
    TOPICS,
    TORQUE_COMMAND,
    VIEWER_TOPICS,
    WRENCH_STAMPED_TYPE,
    TopicSpec,
    required_fields,
    row_major,
    sec_nsec,
    step_topics,
    time_to_ns,
)
from .ros import (
    array_layout,
    cdr_length,
    encode_array,
    encode_clock,
    encode_joint_state,
    encode_wrench_input,
    msgtype_of,
    serialize,
    step_messages,
)
from .validation import (
    COMPARTMENT_TOLERANCE,
    JointStateData,
    MessageError,
    Stamped,
    array_layout_check,
    array_spec,
    check_names,
    decode,
    decode_array,
    decode_clock,
    decode_joint_state,
    decode_wrench_input,
    step_of,
)
from .wire import (
    cdr_array,
    cdr_clock,
    cdr_joint_state,
    decode_cdr,
    record_step,
    stamp_ns_of_cdr,
    step_cdr,
)

__all__ = [
    "ARRAY_TYPE", "BASE_STATE", "CLOCK", "CLOCK_TYPE", "COMPARTMENT_TOLERANCE", "CONTACT_WRENCHES", "DATA_OFFSET",
    "DESIRED_TORQUE", "EXERTION", "EXTERNAL_WRENCH", "EXTERNAL_WRENCH_INPUT", "FATIGUED_MAX_TORQUE", "FATIGUE_STATE",
    "FATIGUE_UNITS", "ArrayColumns", "JointStateColumns", "decode_columns",
    "JOINT_STATES", "JOINT_STATE_FIELDS", "JOINT_STATE_TYPE", "MAX_TORQUE", "NONNEGATIVE", "OPTIONAL_TOPICS",
    "RUN_TOPICS", "SPECS", "STEP_FIELDS", "TASK_ERRORS", "TASK_STATE", "TOPICS", "TORQUE_COMMAND",
    "WRENCH_STAMPED_TYPE", "MARKERS", "ROBOT_DESCRIPTION", "TF", "TF_STATIC", "VIEWER_TOPICS", "JointStateData",
    "MessageError", "Stamped", "TopicSpec", "array_layout",
    "array_layout_check", "array_spec", "cdr_array", "cdr_clock", "cdr_joint_state", "cdr_length",
    "check_names", "decode", "decode_array", "decode_cdr", "decode_clock", "decode_joint_state",
    "decode_wrench_input", "encode_array", "encode_clock", "encode_joint_state", "encode_wrench_input",
    "msgtype_of", "record_step", "required_fields", "row_major", "sec_nsec", "serialize",
    "stamp_ns_of_cdr", "step_cdr", "step_messages", "step_of", "step_topics", "time_to_ns",
]

