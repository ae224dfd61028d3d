"""rclpy message objects of the contract topics, and their serialization.

The nodes publish CDR bytes (:mod:`.wire`); these encoders build the same messages as
rclpy objects, for tools that publish through rclpy (``topic pub``, ``play``'s clock)
and for the tests, which check the bytes of :mod:`.wire` against them. rclpy is imported
inside the functions: the rest of the package works without a ROS install.
"""

from __future__ import annotations

import array
from typing import Any, Sequence

import numpy as np

from ..core.model.names import COORDINATES
from .contract import DATA_OFFSET, JOINT_STATE_FIELDS, row_major, sec_nsec, step_topics
from .types import typestore
from .validation import MessageError, array_layout_check, array_spec


def _stamp(t: float):
    from builtin_interfaces.msg import Time
    sec, nsec = sec_nsec(t)
    return Time(sec=sec, nanosec=nsec)


def as_vector(x) -> np.ndarray:
    """``x`` as a contiguous flat float64 array."""
    return np.ascontiguousarray(x, dtype=np.float64).ravel()


def _doubles(v: np.ndarray) -> array.array:
    """float64 ndarray -> array('d') (rclpy's setters take it as is: ~20x faster than numpy)."""
    out = array.array("d")
    out.frombytes(np.ascontiguousarray(v, dtype=np.float64).tobytes())
    return out


def joint_values(names: Sequence[str], position=None, velocity=None, effort=None) -> list[np.ndarray | None]:
    """The JointState fields as flat arrays (None where omitted); MessageError naming a
    field whose size is not one value per joint name."""
    out = []
    for field, value in zip(JOINT_STATE_FIELDS, (position, velocity, effort)):
        v = None if value is None else as_vector(value)
        if v is not None and v.size != len(names):
            raise MessageError(f"{field}: {v.size} values for {len(names)} joint names")
        out.append(v)
    return out


def encode_clock(t: float):
    """rosgraph_msgs/Clock at sim time ``t``."""
    from rosgraph_msgs.msg import Clock
    return Clock(clock=_stamp(t))


def encode_joint_state(t: float, position=None, velocity=None, effort=None,
                       names: Sequence[str] = COORDINATES):
    """sensor_msgs/JointState stamped ``t``; omitted fields stay empty (torque topics: effort only)."""
    from sensor_msgs.msg import JointState
    values = joint_values(names, position, velocity, effort)
    msg = JointState()
    msg.header.stamp = _stamp(t)
    msg.name = list(names)
    for field, v in zip(JOINT_STATE_FIELDS, values):
        if v is not None:
            setattr(msg, field, _doubles(v))
    return msg


def array_layout(topic: str, shape: Sequence[int]):
    """MultiArrayLayout of ``topic`` for a payload of ``shape`` (row-major, data_offset 2)."""
    from std_msgs.msg import MultiArrayDimension, MultiArrayLayout
    spec = array_spec(topic)
    shape = array_layout_check(topic, shape)
    dims = [MultiArrayDimension(label=label, size=size, stride=stride)
            for label, size, stride in zip(spec.labels, shape, row_major(shape))]
    return MultiArrayLayout(dim=dims, data_offset=DATA_OFFSET)


def stamped_data(t: float, step: int, payload: np.ndarray) -> np.ndarray:
    """[t, step, payload row-major]: the ``data`` of a stamped Float64MultiArray."""
    data = np.empty(DATA_OFFSET + payload.size)
    data[0], data[1] = t, step
    data[DATA_OFFSET:] = payload.ravel()
    return data


def encode_array(topic: str, t: float, step: int, array) -> Any:
    """Stamped std_msgs/Float64MultiArray of a contract topic: [t, step, payload row-major]."""
    from std_msgs.msg import Float64MultiArray
    a = np.asarray(array, dtype=np.float64)
    msg = Float64MultiArray()
    msg.layout = array_layout(topic, a.shape)
    msg.data = _doubles(stamped_data(t, step, a))
    return msg


def step_messages(sd, names: Sequence[str] = COORDINATES) -> dict[str, Any]:
    """StepData -> {topic: rclpy message} for every contract topic, in TOPICS (publish) order."""
    return step_topics(sd, names, encode_clock, encode_joint_state, encode_array)


def encode_wrench_input(frame: str, force=(0.0, 0.0, 0.0), torque=(0.0, 0.0, 0.0)):
    """geometry_msgs/WrenchStamped for /dhm/external_wrench_input: applied at ``frame`` (a
    body frame of the human), force (N) and torque (N·m, about the frame origin) in world axes."""
    from geometry_msgs.msg import WrenchStamped
    msg = WrenchStamped()
    msg.header.frame_id = frame
    (msg.wrench.force.x, msg.wrench.force.y, msg.wrench.force.z) = map(float, force)
    (msg.wrench.torque.x, msg.wrench.torque.y, msg.wrench.torque.z) = map(float, torque)
    return msg


def msgtype_of(msg) -> str:
    """'pkg/msg/Name' of an rclpy message instance."""
    mod = type(msg).__module__.split(".")
    return f"{mod[0]}/msg/{type(msg).__name__}"


def cdr_length(msgtype: str, raw: bytes | memoryview) -> int:
    """Exact CDR length (encapsulation header included) of the message at the start of ``raw``.

    With rosbags' public API only: its ``deserialize_cdr`` accepts a buffer of the message's
    length up to 3 bytes more (tail alignment), so exactly one prefix length in steps of 4
    from the end deserializes; the length of rosbags' own serialization of that message
    (same byte order) is the answer.
    """
    from rosbags.serde import SerdeError


    ts = typestore()
    raw = bytes(raw)
    for n in range(len(raw), 3, -4):
        try:
            msg = ts.deserialize_cdr(raw[:n], msgtype)
        except SerdeError:
            continue
        return len(ts.serialize_cdr(msg, msgtype, little_endian=bool(raw[1])))
    raise MessageError(f"{msgtype}: no CDR message at the start of {len(raw)} bytes")


def serialize(msg, msgtype: str | None = None) -> bytes:
    """CDR bytes of an rclpy message, exactly as a publisher puts them on the wire.

    ``rclpy.serialization.serialize_message`` (rmw_fastrtps) returns a buffer of the
    *estimated* size, with uninitialised bytes after the payload when a message has
    empty sequences; rosbags (and so our bag checks) rejects those. The payload is
    kept byte for byte and only the tail is cut.
    """
    from rclpy.serialization import serialize_message
    raw = bytes(serialize_message(msg))
    n = cdr_length(msgtype or msgtype_of(msg), raw)
    return raw[:n]
