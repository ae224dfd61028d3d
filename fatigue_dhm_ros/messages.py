"""The one module that owns the topic layouts of the contract (../shared/DESIGN.md).

Encoders turn numpy arrays into rclpy messages; decoders validate a received message
and turn it back into numpy arrays, raising :class:`MessageError` naming what is wrong.
Decoders are duck-typed: they read only attributes that rclpy messages and
rosbags-deserialized messages share (``layout.dim[i].label``, ``data``, ``header.stamp``,
``name``, ``position`` ...), so the same code validates live topics and recorded bags.

Stamps and step index
---------------------
State k is stamped with sim time ``t_k = k * dt`` (computed by multiplication, never by
accumulation). Float64MultiArray topics carry it in-band: ``data_offset = 2``,
``data[0] = t_k`` (s), ``data[1] = k``, payload row-major from ``data[2]``. JointState
topics stay plain ``sensor_msgs/JointState`` (``header.stamp = t_k``, empty frame_id):
their step is *derived*, ``k = round(t / dt)``, by :func:`step_of`, which rejects a stamp
that is not on the dt grid. Bag timestamps are ``t_k`` in nanoseconds (:func:`time_to_ns`).
"""

from __future__ import annotations

import array
import math
import struct
from dataclasses import dataclass
from typing import Any, NamedTuple, Sequence

import numpy as np

from .core import names as N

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

EXTERNAL_WRENCH_INPUT = "/dhm/external_wrench_input"
"""Not a contract topic: a user's wrench on a body of the human (geometry_msgs/WrenchStamped,
see :func:`decode_wrench_input`); physics applies it from its next state on, and the
applied sum is what /dhm/external_wrench (and so the bag) carries."""

CLOCK_TYPE = "rosgraph_msgs/msg/Clock"
JOINT_STATE_TYPE = "sensor_msgs/msg/JointState"
ARRAY_TYPE = "std_msgs/msg/Float64MultiArray"

DATA_OFFSET = 2
"""Float64MultiArray stamp: data[0] = sim time (s), data[1] = step index."""

COMPARTMENT_TOLERANCE = 1e-6
"""Largest |MA + MR + MF - 1| a receiver accepts on /dhm/fatigue_state."""


class MessageError(ValueError):
    """A message does not match the contract layout; the text names the topic and the fault."""


@dataclass(frozen=True)
class TopicSpec:
    """Type and layout of one contract topic.

    ``labels``: axis labels of a Float64MultiArray (None for other types); ``axes``: the
    names along each axis, or None where the size is fixed per run (``body``, ``task``:
    those orders live in the bag's custom metadata).
    """

    topic: str
    msgtype: str
    labels: tuple[str, ...] | None = None
    axes: tuple[tuple[str, ...] | None, ...] | None = None

    def shape(self) -> tuple[int | None, ...]:
        return tuple(None if a is None else len(a) for a in self.axes)


TOPICS: dict[str, TopicSpec] = {s.topic: s for s in (
    TopicSpec(CLOCK, CLOCK_TYPE),
    TopicSpec(JOINT_STATES, JOINT_STATE_TYPE),
    TopicSpec(BASE_STATE, ARRAY_TYPE, ("field",), (N.BASE_FIELDS,)),
    TopicSpec(DESIRED_TORQUE, JOINT_STATE_TYPE),
    TopicSpec(MAX_TORQUE, ARRAY_TYPE, ("joint", "direction"), (N.COORDINATES, N.DIRECTIONS)),
    TopicSpec(FATIGUE_STATE, ARRAY_TYPE, ("joint", "direction", "compartment"),
              (N.COORDINATES, N.DIRECTIONS, N.COMPARTMENTS)),
    TopicSpec(FATIGUED_MAX_TORQUE, ARRAY_TYPE, ("joint", "direction"), (N.COORDINATES, N.DIRECTIONS)),
    TopicSpec(TORQUE_COMMAND, JOINT_STATE_TYPE),
    TopicSpec(CONTACT_WRENCHES, ARRAY_TYPE, ("contact", "field"), (N.CONTACTS, N.WRENCH_FIELDS)),
    TopicSpec(EXTERNAL_WRENCH, ARRAY_TYPE, ("body", "field"), (None, N.WRENCH_FIELDS)),
    TopicSpec(TASK_ERRORS, ARRAY_TYPE, ("task", "field"), (None, N.TASK_FIELDS)),
)}
"""Every contract topic -> its type and axis labels (the order here is publish order)."""

NONNEGATIVE = (MAX_TORQUE, FATIGUED_MAX_TORQUE)


# ----------------------------------------------------------------------------- time

def time_to_ns(t: float) -> int:
    """Sim time in s -> integer ns (the bag timestamp and header.stamp of step k)."""
    return int(round(float(t) * 1e9))


def step_of(t: float, dt: float, topic: str = "message") -> int:
    """Step index of a stamp on the dt grid; MessageError if it lies off the grid."""
    k = round(t / dt)
    if k < 0 or abs(t - k * dt) > 1e-6 * dt + 1e-9:
        raise MessageError(f"{topic}: stamp {t!r} s is not on the dt = {dt} s grid")
    return int(k)


def _stamp(t: float):
    from builtin_interfaces.msg import Time
    sec, nsec = divmod(time_to_ns(t), 1_000_000_000)
    return Time(sec=sec, nanosec=nsec)


def _stamp_seconds(stamp, topic: str) -> float:
    sec, nsec = int(stamp.sec), int(stamp.nanosec)
    if sec < 0 or not 0 <= nsec < 1_000_000_000:
        raise MessageError(f"{topic}: invalid stamp sec={sec} nanosec={nsec}")
    return sec + nsec * 1e-9


# ----------------------------------------------------------------------------- encode

def _vec(x) -> np.ndarray:
    return np.ascontiguousarray(x, dtype=np.float64).ravel()


def _doubles(v: np.ndarray) -> array.array:
    """float64 ndarray -> array('d') (rclpy's setters take it as is: ~20x faster than numpy)."""
    out = array.array("d")
    out.frombytes(np.ascontiguousarray(v, dtype=np.float64).tobytes())
    return out


def _row_major(shape) -> list[int]:
    strides, acc = [], 1
    for s in reversed(shape):
        acc *= s
        strides.append(acc)
    return strides[::-1]


def encode_clock(t: float):
    """rosgraph_msgs/Clock at sim time ``t``."""
    from rosgraph_msgs.msg import Clock
    return Clock(clock=_stamp(t))


def encode_joint_state(t: float, position=None, velocity=None, effort=None,
                       names: Sequence[str] = N.COORDINATES):
    """sensor_msgs/JointState stamped ``t``; omitted fields stay empty (torque topics: effort only)."""
    from sensor_msgs.msg import JointState
    msg = JointState()
    msg.header.stamp = _stamp(t)
    msg.name = list(names)
    for field, value in (("position", position), ("velocity", velocity), ("effort", effort)):
        if value is None:
            continue
        v = _vec(value)
        if v.size != len(names):
            raise MessageError(f"{field}: {v.size} values for {len(names)} joint names")
        setattr(msg, field, _doubles(v))
    return msg


def array_layout(topic: str, shape: Sequence[int]):
    """MultiArrayLayout of ``topic`` for a payload of ``shape`` (row-major, data_offset 2)."""
    from std_msgs.msg import MultiArrayDimension, MultiArrayLayout
    spec = _array_spec(topic)
    shape = array_layout_check(topic, shape)
    dims = [MultiArrayDimension(label=label, size=size, stride=stride)
            for label, size, stride in zip(spec.labels, shape, _row_major(shape))]
    return MultiArrayLayout(dim=dims, data_offset=DATA_OFFSET)


def array_layout_check(topic: str, shape: Sequence[int]) -> tuple[int, ...]:
    """``shape`` as a tuple of ints, or MessageError if ``topic``'s layout cannot hold it."""
    spec = _array_spec(topic)
    shape = tuple(int(s) for s in shape)
    if len(shape) != len(spec.labels):
        raise MessageError(f"{topic}: payload has {len(shape)} axes, layout {list(spec.labels)}")
    for label, want, got in zip(spec.labels, spec.shape(), shape):
        if want is not None and want != got:
            raise MessageError(f"{topic}: axis '{label}' has size {got}, expected {want}")
    return shape


def encode_array(topic: str, t: float, step: int, array) -> Any:
    """Stamped std_msgs/Float64MultiArray of a contract topic: [t, step, payload row-major]."""
    from std_msgs.msg import Float64MultiArray
    a = np.asarray(array, dtype=np.float64)
    msg = Float64MultiArray()
    msg.layout = array_layout(topic, a.shape)
    data = np.empty(DATA_OFFSET + a.size)
    data[0], data[1] = t, step
    data[DATA_OFFSET:] = a.ravel()
    msg.data = _doubles(data)
    return msg


STEP_FIELDS = {
    BASE_STATE: "base", DESIRED_TORQUE: "tau_des", MAX_TORQUE: "max_torque",
    FATIGUE_STATE: "fatigue_state", FATIGUED_MAX_TORQUE: "fatigued_max_torque",
    TORQUE_COMMAND: "tau_cmd", CONTACT_WRENCHES: "contact_wrenches",
    EXTERNAL_WRENCH: "external_wrench", TASK_ERRORS: "task_errors",
}
"""Contract topic -> the StepData field it carries (/clock: time; joint_states: q, qd, effort)."""


def _encode_step(sd, names, clock, joint_state, array) -> dict[str, Any]:
    """Every contract topic of one StepData, in TOPICS (publish) order, by the given encoders."""
    t, k = sd.time, sd.step
    out = {CLOCK: clock(t), JOINT_STATES: joint_state(t, sd.q, sd.qd, sd.effort, names)}
    for topic in TOPICS:
        if topic in out:
            continue
        value = getattr(sd, STEP_FIELDS[topic])
        out[topic] = (joint_state(t, effort=value, names=names) if TOPICS[topic].labels is None
                      else array(topic, t, k, value))
    return {topic: out[topic] for topic in TOPICS}


def step_messages(sd, names: Sequence[str] = N.COORDINATES) -> dict[str, Any]:
    """StepData -> {topic: rclpy message} for every contract topic, in TOPICS (publish) order."""
    return _encode_step(sd, names, encode_clock, encode_joint_state, encode_array)


def record_step(writer, sd, names: Sequence[str] = N.COORDINATES) -> None:
    """Write every contract topic of one StepData to a ``core.bag.BagWriter`` at sim time."""
    t_ns = time_to_ns(sd.time)
    for topic, raw in step_cdr(sd, names).items():
        writer.write(topic, TOPICS[topic].msgtype, t_ns, raw)


# ----------------------------------------------------------------------------- decode

class Stamped(NamedTuple):
    """A decoded Float64MultiArray: sim time (s), step index, payload of the layout's shape."""

    time: float
    step: int
    array: np.ndarray


class JointStateData(NamedTuple):
    """A decoded JointState; fields that were not required may be empty arrays."""

    time: float
    position: np.ndarray
    velocity: np.ndarray
    effort: np.ndarray


def _expected_shape(spec: TopicSpec, shape: Sequence[int | None] | None) -> list[int | None]:
    """The layout's axis sizes with the per-run ``shape`` pinned in (None: any size)."""
    want = list(spec.shape())
    if shape is not None:
        want = [s if s is not None else w for s, w in zip(shape, want)]
    return want


def _array_spec(topic: str) -> TopicSpec:
    spec = TOPICS.get(topic)
    if spec is None or spec.labels is None:
        raise MessageError(f"{topic}: not a Float64MultiArray topic of the contract")
    return spec


def decode_array(topic: str, msg, shape: Sequence[int | None] | None = None) -> Stamped:
    """Validate a stamped Float64MultiArray of ``topic`` and return (time, step, array).

    ``shape`` pins the per-run sizes (e.g. ``(n_tasks, 3)``); None entries accept any size.
    Checks labels, data_offset, sizes, row-major strides, data length, a finite stamp on
    a non-negative integer step, finite payload, non-negative maxima and, for
    /dhm/fatigue_state, compartments in [0, 1] summing to 1.
    """
    spec = _array_spec(topic)
    try:
        dims = list(msg.layout.dim)
        labels = [str(d.label) for d in dims]
        sizes = [int(d.size) for d in dims]
        strides = [int(d.stride) for d in dims]
        offset = int(msg.layout.data_offset)
        data = np.asarray(msg.data, dtype=np.float64)
    except (AttributeError, TypeError, ValueError) as exc:
        raise MessageError(f"{topic}: not a Float64MultiArray ({exc})") from None
    if labels != list(spec.labels):
        raise MessageError(f"{topic}: labels {labels}, expected {list(spec.labels)}")
    for label, w, got in zip(labels, _expected_shape(spec, shape), sizes):
        if w is not None and w != got:
            raise MessageError(f"{topic}: axis '{label}' has size {got}, expected {w}")
    rowmajor = _row_major(sizes)
    if strides != rowmajor:
        raise MessageError(f"{topic}: strides {strides}, expected row-major {rowmajor}")
    if offset != DATA_OFFSET:
        raise MessageError(f"{topic}: data_offset {offset}, expected {DATA_OFFSET} (sim time, step)")
    if data.size != offset + rowmajor[0]:
        raise MessageError(f"{topic}: data length {data.size}, expected {offset} + {rowmajor[0]}")
    return _checked_array(topic, spec, data, sizes)


def _checked_array(topic: str, spec: TopicSpec, data: np.ndarray, sizes) -> Stamped:
    """The value checks of :func:`decode_array` on ``data`` = [t, k, payload] whose layout
    (labels, sizes, strides, offset, length) is already known to be right."""
    offset = DATA_OFFSET
    labels = spec.labels
    t, k = float(data[0]), float(data[1])
    if not (math.isfinite(t) and t >= 0):
        raise MessageError(f"{topic}: sim time data[0] = {t!r} is not a finite time >= 0")
    if not (math.isfinite(k) and k >= 0 and k == int(k)):
        raise MessageError(f"{topic}: step data[1] = {k!r} is not a non-negative integer")
    payload = data[offset:].reshape(sizes).copy()
    if not payload.size:
        return Stamped(t, int(k), payload)
    # the valid case in a few reductions; the culprit is searched only when one fails
    if not math.isfinite(float(payload.sum())):
        _check_finite(topic, payload, labels, spec)
    low = float(payload.min())
    if topic in NONNEGATIVE and low < 0:
        idx = tuple(int(i) for i in np.argwhere(payload < 0)[0])
        raise MessageError(f"{topic}: negative maximum {payload[idx]} at {_where(spec, idx)}")
    if topic == FATIGUE_STATE:
        if low < -COMPARTMENT_TOLERANCE or float(payload.max()) > 1 + COMPARTMENT_TOLERANCE:
            idx = tuple(int(i) for i in np.argwhere((payload < -COMPARTMENT_TOLERANCE)
                                                    | (payload > 1 + COMPARTMENT_TOLERANCE))[0])
            raise MessageError(f"{topic}: compartment {payload[idx]} outside [0, 1] at {_where(spec, idx)}")
        err = np.abs(payload.sum(axis=-1) - 1.0)
        if payload.size and err.max() > COMPARTMENT_TOLERANCE:
            idx = tuple(int(i) for i in np.unravel_index(err.argmax(), err.shape))
            raise MessageError(f"{topic}: compartments sum to {1 + err[idx]:.9g}, not 1, at "
                               f"{_where(spec, idx)}")
    return Stamped(t, int(k), payload)


def _where(spec: TopicSpec, idx: tuple[int, ...]) -> str:
    parts = []
    for label, axis, i in zip(spec.labels, spec.axes, idx):
        parts.append(f"{label}={axis[i] if axis is not None and i < len(axis) else i}")
    return ", ".join(parts)


def _check_finite(topic, payload, labels, spec):
    bad = ~np.isfinite(payload)
    if bad.any():
        idx = tuple(int(i) for i in np.argwhere(bad)[0])
        raise MessageError(f"{topic}: non-finite value {payload[idx]} at {_where(spec, idx)}")


def check_names(topic: str, got: Sequence[str], names: Sequence[str] = N.COORDINATES) -> None:
    """MessageError naming unknown, missing or reordered joint names."""
    got = [str(n) for n in got]
    if got == list(names):
        return
    known = set(names)
    unknown = [n for n in got if n not in known]
    if unknown:
        raise MessageError(f"{topic}: unknown joint names {unknown}")
    missing = [n for n in names if n not in set(got)]
    if missing:
        raise MessageError(f"{topic}: missing joint names {missing}")
    if len(got) != len(names):
        raise MessageError(f"{topic}: {len(got)} joint names (duplicates), expected {len(names)}")
    i = next(i for i, (a, b) in enumerate(zip(got, names)) if a != b)
    raise MessageError(f"{topic}: joint name order differs at index {i}: '{got[i]}', expected '{names[i]}'")


def decode_joint_state(topic: str, msg, names: Sequence[str] = N.COORDINATES,
                       require: Sequence[str] = ("position", "velocity", "effort")) -> JointStateData:
    """Validate a JointState (stamp, names in ``names`` order, required fields sized and finite).

    Fields not in ``require`` must be empty or of the right size; they are returned as is.
    /dhm/desired_torque and /dhm/torque_command are decoded with ``require=("effort",)``.
    """
    try:
        stamp = msg.header.stamp
        got = list(msg.name)
        fields = {f: np.asarray(getattr(msg, f), dtype=np.float64) for f in ("position", "velocity", "effort")}
    except (AttributeError, TypeError, ValueError) as exc:
        raise MessageError(f"{topic}: not a JointState ({exc})") from None
    t = _stamp_seconds(stamp, topic)
    check_names(topic, got, names)
    for f, v in fields.items():
        if v.size == 0 and f not in require:
            continue
        if v.size != len(names):
            raise MessageError(f"{topic}: {f} has {v.size} values for {len(names)} joint names")
        _check_finite_field(topic, f, v, names)
    return JointStateData(t, *(fields[f].copy() for f in ("position", "velocity", "effort")))


def _check_finite_field(topic: str, field: str, v: np.ndarray, names: Sequence[str]) -> None:
    """MessageError naming the first non-finite value of a JointState field and its joint."""
    bad = ~np.isfinite(v)
    if bad.any():
        i = int(np.argmax(bad))
        raise MessageError(f"{topic}: non-finite {field} {v[i]} at joint {names[i]}")


def required_fields(topic: str) -> tuple[str, ...]:
    """The JointState fields a contract topic must fill: all three on /dhm/joint_states,
    ``effort`` on the torque topics."""
    return ("position", "velocity", "effort") if topic == JOINT_STATES else ("effort",)


def decode_clock(msg, topic: str = CLOCK) -> float:
    """Sim time in s of a rosgraph_msgs/Clock."""
    try:
        return _stamp_seconds(msg.clock, topic)
    except AttributeError as exc:
        raise MessageError(f"{topic}: not a Clock ({exc})") from None


def decode(topic: str, msg, names: Sequence[str] = N.COORDINATES):
    """Validate any contract message: float (clock), JointStateData, or Stamped."""
    spec = TOPICS.get(topic)
    if spec is None:
        raise MessageError(f"{topic}: not a contract topic")
    if spec.msgtype == CLOCK_TYPE:
        return decode_clock(msg, topic)
    if spec.msgtype == JOINT_STATE_TYPE:
        return decode_joint_state(topic, msg, names, required_fields(topic))
    return decode_array(topic, msg)


def encode_wrench_input(frame: str, force=(0.0, 0.0, 0.0), torque=(0.0, 0.0, 0.0)):
    """geometry_msgs/WrenchStamped for /dhm/external_wrench_input: applied at ``frame`` (a
    body frame of the human), force (N) and torque (N·m, about the frame origin) in world axes."""
    from geometry_msgs.msg import WrenchStamped
    msg = WrenchStamped()
    msg.header.frame_id = frame
    (msg.wrench.force.x, msg.wrench.force.y, msg.wrench.force.z) = map(float, force)
    (msg.wrench.torque.x, msg.wrench.torque.y, msg.wrench.torque.z) = map(float, torque)
    return msg


def decode_wrench_input(msg, frames: Sequence[str], topic: str = EXTERNAL_WRENCH_INPUT) -> tuple[str, np.ndarray]:
    """(frame, wrench (6,) fx fy fz tx ty tz) of a /dhm/external_wrench_input message.

    ``header.frame_id`` names the point of application, one of ``frames`` (the run's
    external bodies); force and torque are in world axes, as the scenario file's
    perturbations and /dhm/external_wrench. The stamp is not used: the wrench acts from
    the next step physics publishes and is held until replaced (zeros remove it).
    """
    try:
        frame = str(msg.header.frame_id)
        f, m = msg.wrench.force, msg.wrench.torque
        w = np.array([f.x, f.y, f.z, m.x, m.y, m.z], dtype=float)
    except (AttributeError, TypeError, ValueError) as exc:
        raise MessageError(f"{topic}: not a WrenchStamped ({exc})") from None
    if frame not in frames:
        raise MessageError(f"{topic}: frame_id '{frame}' is not an external body of this run "
                           f"{list(frames)} (perturbations.input_frames)")
    if not np.isfinite(w).all():
        raise MessageError(f"{topic}: non-finite wrench {w.tolist()} on '{frame}'")
    return frame, w


# ----------------------------------------------------------------------------- raw CDR

def stamp_ns_of_cdr(msgtype: str, raw: bytes) -> int:
    """Sim time (ns) of a serialized contract message, read without deserializing: the
    stamp of Clock/JointState (first field), data[0] of a Float64MultiArray."""
    if msgtype in (CLOCK_TYPE, JOINT_STATE_TYPE):
        if len(raw) < 12:
            raise MessageError(f"{msgtype}: {len(raw)} bytes, too short for a stamp")
        endian = "<" if raw[1] & 1 else ">"
        sec, nsec = struct.unpack_from(endian + "iI", raw, 4)
        return sec * 1_000_000_000 + nsec
    if msgtype == ARRAY_TYPE:
        t = _array_first_value(raw)
        if t is None or not math.isfinite(t):
            raise MessageError(f"{msgtype}: no sim time in data[0]")
        return time_to_ns(t)
    raise MessageError(f"{msgtype}: not a contract type")


def _array_first_value(raw: bytes) -> float | None:
    """data[0] of a CDR Float64MultiArray, walking the layout (dims, data_offset) by hand:
    ~20x cheaper than deserializing, which matters to the recorder at full rate."""
    try:
        e = "<" if raw[1] & 1 else ">"
        body = memoryview(raw)[4:]
        pos = 0
        (ndim,) = struct.unpack_from(e + "I", body, pos)
        pos += 4
        for _ in range(ndim):
            (n,) = struct.unpack_from(e + "I", body, pos)
            pos += 4 + n
            pos = (pos + 3) & ~3
            pos += 8  # size, stride
        pos += 4  # data_offset
        (count,) = struct.unpack_from(e + "I", body, pos)
        pos += 4
        if count == 0:
            return None
        pos = (pos + 7) & ~7
        return struct.unpack_from(e + "d", body, pos)[0]
    except (struct.error, IndexError):
        return None


# ----------------------------------------------------------------------------- wire (CDR)
#
# The nodes publish and take serialized bytes: building an rclpy message object (36
# joint-name strings, layout dimensions) and converting it costs more per message than a
# whole fatigue step. The contract layouts are fixed, so the CDR bytes of a message are a
# template (everything but the stamp and the doubles) that is built once per layout and
# filled per step. Received bytes that match the template of the expected layout are read
# in place (numpy views of the doubles); anything else goes through a full
# deserialization and the decoders above, which name the fault.

_ENCAPSULATION = b"\x00\x01\x00\x00"
"""CDR little endian, options 0 (what rmw_fastrtps writes)."""


class _CdrTemplate:
    """CDR bytes of one layout: the fixed bytes, where the stamp and each run of doubles
    go, and the byte ranges a received message must repeat exactly (alignment padding
    and the encapsulation options excluded: their values are arbitrary)."""

    def __init__(self):
        self._buf = bytearray(_ENCAPSULATION)
        self._checked: list[tuple[int, int]] = [(0, 2)]
        self.doubles: list[tuple[int, int]] = []    # (byte offset, count)
        self.stamp: int | None = None               # byte offset of sec, nanosec

    def _align(self, n: int) -> None:
        pad = -(len(self._buf) - 4) % n             # CDR aligns relative to the body
        self._buf += bytes(pad)

    def _fixed(self, data: bytes) -> None:
        start = len(self._buf)
        self._buf += data
        if self._checked[-1][1] == start:
            self._checked[-1] = (self._checked[-1][0], start + len(data))
        else:
            self._checked.append((start, start + len(data)))

    def u32(self, value: int) -> None:
        self._align(4)
        self._fixed(struct.pack("<I", value))

    def string(self, text: str) -> None:
        data = text.encode() + b"\0"
        self.u32(len(data))
        self._fixed(data)

    def time(self) -> None:
        self._align(4)
        self.stamp = len(self._buf)
        self._buf += bytes(8)

    def float64_sequence(self, count: int) -> None:
        self.u32(count)
        if count:
            self._align(8)
            self.doubles.append((len(self._buf), count))
            self._buf += bytes(8 * count)

    def finish(self) -> "_CdrTemplate":
        self.bytes = bytes(self._buf)
        self.size = len(self.bytes)
        self._checks = [(a, b, self.bytes[a:b]) for a, b in self._checked]
        # the same bytes in a few spans with zero padding (what cdr_* write): tried first
        variable = sorted([(self.stamp, self.stamp + 8)] if self.stamp is not None else []) \
            + [(off, off + 8 * count) for off, count in self.doubles]
        spans, start = [(0, 2)], 4
        for a, b in variable:
            spans.append((start, a))
            start = b
        spans.append((start, self.size))
        self._spans = [(a, b, self.bytes[a:b]) for a, b in spans if b > a]
        return self

    def fill(self, sec: int, nsec: int, *arrays: np.ndarray) -> bytes:
        buf = bytearray(self.bytes)
        if self.stamp is not None:
            struct.pack_into("<iI", buf, self.stamp, sec, nsec)
        if len(arrays) != len(self.doubles):
            raise MessageError(f"CDR template: {len(arrays)} arrays for {len(self.doubles)} sequences")
        for (off, count), a in zip(self.doubles, arrays):
            data = np.ascontiguousarray(a, dtype="<f8").tobytes()
            if len(data) != 8 * count:      # a slice of another length would resize the buffer
                raise MessageError(f"CDR template: {len(data) // 8} values for a sequence of {count}")
            buf[off:off + 8 * count] = data
        return bytes(buf)

    def matches(self, raw: bytes) -> bool:
        """``raw`` has this layout: its length and every fixed byte (labels, names, sizes)."""
        if len(raw) != self.size:
            return False
        return (all(raw[a:b] == want for a, b, want in self._spans)
                or all(raw[a:b] == want for a, b, want in self._checks))

    def read(self, raw: bytes) -> tuple[int, int, list[np.ndarray]]:
        """(sec, nanosec, the runs of doubles as read-only arrays) of a matching ``raw``."""
        sec, nsec = struct.unpack_from("<iI", raw, self.stamp) if self.stamp is not None else (0, 0)
        return sec, nsec, [np.frombuffer(raw, "<f8", count, off) for off, count in self.doubles]


_TEMPLATES: dict[tuple, _CdrTemplate] = {}


def _clock_template() -> _CdrTemplate:
    tpl = _TEMPLATES.get(("clock",))
    if tpl is None:
        tpl = _CdrTemplate()
        tpl.time()
        tpl = _TEMPLATES[("clock",)] = tpl.finish()
    return tpl


def _joint_state_template(names: tuple[str, ...], counts: tuple[int, int, int]) -> _CdrTemplate:
    """sensor_msgs/JointState: header (stamp, empty frame_id), names, position, velocity,
    effort with ``counts`` values each."""
    key = ("joint_state", names, counts)
    tpl = _TEMPLATES.get(key)
    if tpl is None:
        tpl = _CdrTemplate()
        tpl.time()
        tpl.string("")
        tpl.u32(len(names))
        for n in names:
            tpl.string(n)
        for c in counts:
            tpl.float64_sequence(c)
        tpl = _TEMPLATES[key] = tpl.finish()
    return tpl


def _array_template(topic: str, shape: tuple[int, ...]) -> _CdrTemplate:
    """std_msgs/Float64MultiArray of ``topic``: labelled row-major dims, data_offset 2,
    [t, k, payload]; the stamp is data[0], so the template has no header stamp."""
    key = ("array", topic, shape)
    tpl = _TEMPLATES.get(key)
    if tpl is None:
        spec = _array_spec(topic)
        tpl = _CdrTemplate()
        tpl.u32(len(shape))
        for label, size, stride in zip(spec.labels, shape, _row_major(shape)):
            tpl.string(label)
            tpl.u32(size)
            tpl.u32(stride)
        tpl.u32(DATA_OFFSET)
        tpl.float64_sequence(DATA_OFFSET + math.prod(shape))
        tpl = _TEMPLATES[key] = tpl.finish()
    return tpl


def _sec_nsec(t: float) -> tuple[int, int]:
    return divmod(time_to_ns(t), 1_000_000_000)


def cdr_clock(t: float) -> bytes:
    """CDR bytes of the rosgraph_msgs/Clock at sim time ``t`` (= serialize(encode_clock(t)))."""
    return _clock_template().fill(*_sec_nsec(t))


def cdr_joint_state(t: float, position=None, velocity=None, effort=None,
                    names: Sequence[str] = N.COORDINATES) -> bytes:
    """CDR bytes of :func:`encode_joint_state` (same arguments, same checks)."""
    values = []
    for field, value in (("position", position), ("velocity", velocity), ("effort", effort)):
        v = np.zeros(0) if value is None else _vec(value)
        if value is not None and v.size != len(names):
            raise MessageError(f"{field}: {v.size} values for {len(names)} joint names")
        values.append(v)
    tpl = _joint_state_template(tuple(names), tuple(v.size for v in values))
    return tpl.fill(*_sec_nsec(t), *(v for v in values if v.size))


def cdr_array(topic: str, t: float, step: int, array) -> bytes:
    """CDR bytes of :func:`encode_array` (same layout checks)."""
    a = np.asarray(array, dtype=np.float64)
    array_layout_check(topic, a.shape)
    data = np.empty(DATA_OFFSET + a.size)
    data[0], data[1] = t, step
    data[DATA_OFFSET:] = a.ravel()
    return _array_template(topic, a.shape).fill(0, 0, data)


def step_cdr(sd, names: Sequence[str] = N.COORDINATES) -> dict[str, bytes]:
    """StepData -> {topic: CDR bytes} for every contract topic, in TOPICS (publish) order."""
    return _encode_step(sd, names, cdr_clock, cdr_joint_state, cdr_array)


def _array_shape_of_cdr(raw: bytes) -> tuple[int, ...] | None:
    """The dim sizes of a little-endian CDR Float64MultiArray, walking its labels; None
    when the bytes end early (the full deserialization then names the fault)."""
    try:
        (ndim,) = struct.unpack_from("<I", raw, 4)
        if ndim > 16:
            return None
        pos, sizes = 8, []
        for _ in range(ndim):
            (n,) = struct.unpack_from("<I", raw, pos)
            pos = 4 + ((pos - 4 + 4 + n + 3) & ~3)
            sizes.append(struct.unpack_from("<I", raw, pos)[0])
            pos += 8
        return tuple(sizes)
    except struct.error:
        return None


def _deserialize(topic: str, raw: bytes):
    msgtype = TOPICS[topic].msgtype
    try:
        return _rosbags_store().deserialize_cdr(raw, msgtype)
    except Exception as exc:  # noqa: BLE001 - any malformed bytes: named, never a crash
        raise MessageError(f"{topic}: not a valid CDR {msgtype} ({type(exc).__name__}: {exc})") from None


def decode_cdr(topic: str, raw: bytes, names: Sequence[str] = N.COORDINATES,
               shape: Sequence[int | None] | None = None):
    """:func:`decode` (with ``shape`` as in :func:`decode_array`) of a serialized message.

    Bytes in the contract's own layout are checked against its template and read in place;
    other bytes (big endian, extra JointState fields, a wrong layout) are deserialized and
    go through the full decoders. Both paths give the same values and the same errors.
    """
    raw = bytes(raw)
    spec = TOPICS.get(topic)
    if spec is None:
        raise MessageError(f"{topic}: not a contract topic")
    if spec.msgtype == CLOCK_TYPE:
        tpl = _clock_template()
        if tpl.matches(raw):
            sec, nsec, _ = tpl.read(raw)
            return _stamp_seconds(_Stamp(sec, nsec), topic)
    elif spec.msgtype == JOINT_STATE_TYPE:
        value = _decode_joint_state_cdr(topic, raw, tuple(names))
        if value is not None:
            return value
    else:
        sizes = _array_shape_of_cdr(raw) if raw[:2] == _ENCAPSULATION[:2] else None
        if sizes is not None and len(sizes) == len(spec.labels) and _array_sizes_ok(spec, sizes, shape):
            tpl = _array_template(topic, sizes)
            if tpl.matches(raw):
                _, _, (data,) = tpl.read(raw)
                return _checked_array(topic, spec, data, sizes)
    msg = _deserialize(topic, raw)
    if spec.labels is not None:
        return decode_array(topic, msg, shape)
    return decode(topic, msg, names)


class _Stamp(NamedTuple):
    sec: int
    nanosec: int


def _array_sizes_ok(spec: TopicSpec, sizes, shape) -> bool:
    return all(w is None or w == s for w, s in zip(_expected_shape(spec, shape), sizes))


def _decode_joint_state_cdr(topic, raw, names) -> JointStateData | None:
    """The template path of :func:`decode_cdr` for JointState, None if no template matches."""
    required = required_fields(topic)
    counts = tuple(len(names) if f in required else 0 for f in ("position", "velocity", "effort"))
    tpl = _joint_state_template(names, counts)
    if not tpl.matches(raw):
        return None
    sec, nsec, arrays = tpl.read(raw)
    t = _stamp_seconds(_Stamp(sec, nsec), topic)
    values = iter(arrays)
    fields = [next(values).copy() if c else _EMPTY.copy() for c in counts]
    for f, v in zip(("position", "velocity", "effort"), fields):
        if v.size and not math.isfinite(float(v.sum())):   # the culprit only when it fails
            _check_finite_field(topic, f, v, names)
    return JointStateData(t, *fields)


_EMPTY = np.zeros(0)


# ----------------------------------------------------------------------------- display

def axis_names(topic: str, meta: dict[str, Sequence[str]] | None = None) -> list[list[str]]:
    """Names along each axis of a Float64MultiArray topic; per-run axes (``body``, ``task``)
    from ``meta`` ({"body": [...], "task": [...]}) or as indices when unknown."""
    spec = _array_spec(topic)
    out = []
    for label, axis in zip(spec.labels, spec.axes):
        out.append(list(axis) if axis is not None else list((meta or {}).get(label, [])))
    return out


def format_message(topic: str, msg, meta: dict[str, Sequence[str]] | None = None) -> str:
    """Human-readable text of a contract message with named rows and columns."""
    spec = TOPICS.get(topic)
    if spec is None:
        return str(msg)
    value = decode(topic, msg)
    if spec.msgtype == CLOCK_TYPE:
        return f"clock: {value:.6f} s"
    if spec.msgtype == JOINT_STATE_TYPE:
        lines = [f"t = {value.time:.6f} s"]
        cols = [f for f in ("position", "velocity", "effort") if getattr(value, f).size]
        lines.append(f"{'joint':24s}" + "".join(f"{c:>14s}" for c in cols))
        for i, n in enumerate(msg.name):
            lines.append(f"{n:24s}" + "".join(f"{getattr(value, c)[i]:14.6g}" for c in cols))
        return "\n".join(lines)
    names = axis_names(topic, meta)
    a = value.array
    lines = [f"t = {value.time:.6f} s  step = {value.step}  {' x '.join(spec.labels)} {a.shape}"]
    if a.ndim == 1:
        lines += [f"{names[0][i] if i < len(names[0]) else i!s:24s}{a[i]:14.6g}" for i in range(a.shape[0])]
        return "\n".join(lines)
    flat = a.reshape(a.shape[0], -1)
    inner = [list(map(str, range(s))) if len(nm) != s else nm for nm, s in zip(names[1:], a.shape[1:])]
    cols = ["/".join(c) for c in np.array(np.meshgrid(*inner, indexing="ij")).reshape(len(inner), -1).T] \
        if inner else []
    lines.append(f"{spec.labels[0]:24s}" + "".join(f"{c:>14s}" for c in cols))
    for i in range(flat.shape[0]):
        row = names[0][i] if i < len(names[0]) else str(i)
        lines.append(f"{row:24s}" + "".join(f"{v:14.6g}" for v in flat[i]))
    return "\n".join(lines)


# ----------------------------------------------------------------------------- serialize

_RB_STORE = None


def _rosbags_store():
    global _RB_STORE
    if _RB_STORE is None:
        from rosbags.typesys import Stores, get_typestore
        _RB_STORE = get_typestore(Stores.ROS2_JAZZY)
    return _RB_STORE


def cdr_length(msgtype: str, raw: bytes | memoryview) -> int:
    """Exact CDR length (encapsulation header included) of the message at the start of ``raw``."""
    ts = _rosbags_store()
    md = ts.get_msgdef(msgtype)
    view = memoryview(raw)
    little = bool(view[1])
    func = md.deserialize_cdr_le if little else md.deserialize_cdr_be
    _, pos = func(view[4:], 0, md.cls, ts)
    return 4 + pos


def msgtype_of(msg) -> str:
    """'pkg/msg/Name' of an rclpy message instance."""
    mod = type(msg).__module__.split(".")
    return f"{mod[0]}/msg/{type(msg).__name__}"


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
