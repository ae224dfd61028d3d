"""The wire: CDR bytes of the contract messages, written and read by templates.

An optimisation over rosbags' typestore serializer, which stays the reference: the
tests compare every byte these templates write with ``typestore().serialize_cdr`` of the
same message, and every value they read with the decoders of :mod:`.validation` on the
deserialized message.

Why: the nodes publish and take serialized bytes, and building an rclpy or rosbags
message object (36 joint-name strings, layout dimensions) costs more per message than a
whole fatigue step. The contract layouts are fixed, so the CDR bytes of a message are a
template (everything but the stamp and the doubles) built once per layout and byte order,
and filled per step. Received bytes that match the template of the expected layout, in
either byte order (the encapsulation header says which), are read in place; anything else
(extra JointState fields, a wrong layout, truncated bytes) is deserialized by rosbags and
goes through the decoders, which name the fault. Written bytes are little endian (what
rmw_fastrtps writes on the machines ROS 2 Jazzy supports).
"""

from __future__ import annotations

import functools
import math
import struct
import threading
from typing import Sequence

import numpy as np

from ..core.model.names import COORDINATES
from .contract import (
    ARRAY_TYPE,
    CLOCK_TYPE,
    DATA_OFFSET,
    JOINT_STATE_FIELDS,
    JOINT_STATE_TYPE,
    SPECS,
    TopicSpec,
    required_fields,
    row_major,
    sec_nsec,
    step_topics,
    time_to_ns,
)
from .ros import joint_values, stamped_data
from .types import typestore
from .validation import (
    JointStateData,
    MessageError,
    array_layout_check,
    array_spec,
    check_finite_field,
    checked_array,
    decode,
    decode_array,
    expected_shape,
    seconds_of,
)

LITTLE, BIG = "<", ">"


def encapsulation(endian: str) -> bytes:
    """The 4-byte CDR encapsulation header (plain CDR, options 0) of a byte order."""
    return b"\x00\x01\x00\x00" if endian == LITTLE else b"\x00\x00\x00\x00"


def endian_of(raw: bytes) -> str | None:
    """The byte order a CDR buffer's encapsulation header declares, None if it is not plain CDR."""
    if len(raw) < 4 or raw[0] != 0 or raw[1] > 1:
        return None
    return LITTLE if raw[1] else BIG


class CdrTemplate:
    """CDR bytes of one layout in one byte order: the fixed bytes, where the stamp and each
    run of doubles go, and the byte ranges a received message must repeat exactly
    (alignment padding and the encapsulation options excluded: their values are arbitrary)."""

    def __init__(self, endian: str = LITTLE):
        self.endian = endian
        self._buf = bytearray(encapsulation(endian))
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
        self._fixed(struct.pack(self.endian + "I", value))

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

    def finish(self) -> CdrTemplate:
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
        self._local = threading.local()     # fill's buffer, one per thread
        return self

    def fill(self, sec: int, nsec: int, *arrays: np.ndarray) -> bytes:
        """The bytes with this stamp and these doubles, filled into a buffer preallocated per
        thread (the template's bytes, with a numpy view on each run of doubles): one copy out."""
        work = getattr(self._local, "work", None)
        if work is None:
            buf = bytearray(self.bytes)
            views = [np.frombuffer(buf, self.endian + "f8", count, off) for off, count in self.doubles]
            work = self._local.work = (buf, views)
        buf, views = work
        if self.stamp is not None:
            struct.pack_into(self.endian + "iI", buf, self.stamp, sec, nsec)
        if len(arrays) != len(views):
            raise MessageError(f"CDR template: {len(arrays)} arrays for {len(views)} sequences")
        for view, a in zip(views, arrays):
            a = np.asarray(a, dtype=np.float64)
            if a.size != view.size:
                raise MessageError(f"CDR template: {a.size} values for a sequence of {view.size}")
            view[:] = a.ravel()
        return bytes(buf)

    def matches(self, raw: bytes) -> bool:
        """``raw`` has this layout: its length and every fixed byte (labels, names, sizes)."""
        if len(raw) != self.size:
            return False
        return (all(raw[a:b] == want for a, b, want in self._spans)
                or all(raw[a:b] == want for a, b, want in self._checks))

    def read(self, raw: bytes) -> tuple[int, int, list[np.ndarray]]:
        """(sec, nanosec, the runs of doubles) of a matching ``raw``: read-only views of
        little-endian bytes, native copies of big-endian ones."""
        sec, nsec = struct.unpack_from(self.endian + "iI", raw, self.stamp) if self.stamp is not None else (0, 0)
        runs = [np.frombuffer(raw, self.endian + "f8", count, off) for off, count in self.doubles]
        if self.endian != LITTLE:
            runs = [r.astype(np.float64) for r in runs]
        return sec, nsec, runs


@functools.lru_cache(maxsize=None)
def clock_template(endian: str = LITTLE) -> CdrTemplate:
    """rosgraph_msgs/Clock: the stamp only."""
    tpl = CdrTemplate(endian)
    tpl.time()
    return tpl.finish()


@functools.lru_cache(maxsize=None)
def joint_state_template(names: tuple[str, ...], counts: tuple[int, int, int], endian: str = LITTLE) -> CdrTemplate:
    """sensor_msgs/JointState: header (stamp, empty frame_id), names, position, velocity,
    effort with ``counts`` values each."""
    tpl = CdrTemplate(endian)
    tpl.time()
    tpl.string("")
    tpl.u32(len(names))
    for n in names:
        tpl.string(n)
    for c in counts:
        tpl.float64_sequence(c)
    return tpl.finish()


@functools.lru_cache(maxsize=None)
def array_template(topic: str, shape: tuple[int, ...], endian: str = LITTLE) -> CdrTemplate:
    """std_msgs/Float64MultiArray of ``topic``: labelled row-major dims, data_offset 2,
    [t, k, payload]; the stamp is data[0], so the template has no header stamp."""
    spec = array_spec(topic)
    tpl = CdrTemplate(endian)
    tpl.u32(len(shape))
    for label, size, stride in zip(spec.labels, shape, row_major(shape)):
        tpl.string(label)
        tpl.u32(size)
        tpl.u32(stride)
    tpl.u32(DATA_OFFSET)
    tpl.float64_sequence(DATA_OFFSET + math.prod(shape))
    return tpl.finish()


# ----------------------------------------------------------------------------- write

def cdr_clock(t: float) -> bytes:
    """CDR bytes of the rosgraph_msgs/Clock at sim time ``t`` (= serialize(encode_clock(t)))."""
    return clock_template().fill(*sec_nsec(t))


def cdr_clock_ns(t_ns: int) -> bytes:
    """:func:`cdr_clock` of a stamp in integer ns (= cdr_clock(t) where time_to_ns(t) == t_ns)."""
    return clock_template().fill(*divmod(int(t_ns), 1_000_000_000))


def cdr_joint_state(t: float, position=None, velocity=None, effort=None,
                    names: Sequence[str] = COORDINATES) -> bytes:
    """CDR bytes of ``ros.encode_joint_state`` (same arguments, same checks)."""
    values = joint_values(names, position, velocity, effort)
    counts = tuple(0 if v is None else v.size for v in values)
    filled = [v for v in values if v is not None and v.size]
    return joint_state_template(tuple(names), counts).fill(*sec_nsec(t), *filled)


def cdr_array(topic: str, t: float, step: int, array) -> bytes:
    """CDR bytes of ``ros.encode_array`` (same layout checks)."""
    a = np.asarray(array, dtype=np.float64)
    array_layout_check(topic, a.shape)
    return array_template(topic, a.shape).fill(0, 0, stamped_data(t, step, a))


def step_cdr(sd, names: Sequence[str] = COORDINATES) -> dict[str, bytes]:
    """StepData -> {topic: CDR bytes} for every contract topic, in TOPICS (publish) order."""
    return step_topics(sd, names, cdr_clock, cdr_joint_state, cdr_array)


def record_step(writer, sd, names: Sequence[str] = COORDINATES) -> None:
    """Write every contract topic of one StepData to a ``core.bag.BagWriter`` at sim time."""
    t_ns = time_to_ns(sd.time)
    writer.write_many([(topic, SPECS[topic].msgtype, t_ns, raw) for topic, raw in step_cdr(sd, names).items()])


# ----------------------------------------------------------------------------- read

def stamp_ns_of_cdr(msgtype: str, raw: bytes) -> int:
    """Sim time (ns) of a serialized contract message, read without deserializing: the
    stamp of Clock/JointState (first field), data[0] of a Float64MultiArray."""
    if msgtype in (CLOCK_TYPE, JOINT_STATE_TYPE):
        if len(raw) < 12:
            raise MessageError(f"{msgtype}: {len(raw)} bytes, too short for a stamp")
        sec, nsec = struct.unpack_from(_endian_bit(raw) + "iI", raw, 4)
        return sec * 1_000_000_000 + nsec
    if msgtype == ARRAY_TYPE:
        t = _array_first_value(raw)
        if t is None or not math.isfinite(t):
            raise MessageError(f"{msgtype}: no sim time in data[0]")
        return time_to_ns(t)
    raise MessageError(f"{msgtype}: not a contract type")


def _endian_bit(raw: bytes) -> str:
    """The byte order of the encapsulation's endianness bit (the recorder's stamp peek
    reads it alone, as rmw does)."""
    return LITTLE if raw[1] & 1 else BIG


def _walk_array_layout(raw: bytes, endian: str) -> tuple[list[int], int]:
    """(dim sizes, byte offset of the data sequence's count) of a CDR Float64MultiArray,
    walking its labels; struct.error when the bytes end early (so a garbage ``ndim`` ends
    the walk within ``len(raw) / 12`` dims)."""
    (ndim,) = struct.unpack_from(endian + "I", raw, 4)
    pos, sizes = 8, []
    for _ in range(ndim):
        (n,) = struct.unpack_from(endian + "I", raw, pos)
        pos = 4 + ((pos - 4 + 4 + n + 3) & ~3)          # label bytes, 4-aligned in the body
        sizes.append(struct.unpack_from(endian + "I", raw, pos)[0])
        pos += 8                                        # size, stride
    return sizes, pos + 4                               # data_offset


def _array_first_value(raw: bytes) -> float | None:
    """data[0] of a CDR Float64MultiArray, walking the layout (dims, data_offset) by hand:
    ~20x cheaper than deserializing, which matters to the recorder at full rate."""
    try:
        endian = _endian_bit(raw)
        _, pos = _walk_array_layout(raw, endian)
        (count,) = struct.unpack_from(endian + "I", raw, pos)
        if count == 0:
            return None
        pos = 4 + ((pos + 7) & ~7)                      # after the count, 8-aligned in the body
        return struct.unpack_from(endian + "d", raw, pos)[0]
    except (struct.error, IndexError):
        return None


def _array_shape_of_cdr(raw: bytes, endian: str) -> tuple[int, ...] | None:
    """The dim sizes of a CDR Float64MultiArray; None when the bytes end early (the full
    deserialization then names the fault)."""
    try:
        return tuple(_walk_array_layout(raw, endian)[0])
    except struct.error:
        return None


def _deserialize(topic: str, raw: bytes):
    """The reference path: rosbags' typestore deserializer (MessageError for any bytes it rejects)."""
    from rosbags.serde import SerdeError


    msgtype = SPECS[topic].msgtype
    try:
        return typestore().deserialize_cdr(raw, msgtype)
    except SerdeError as exc:
        raise MessageError(f"{topic}: not a valid CDR {msgtype} ({type(exc).__name__}: {exc})") from None


def decode_cdr(topic: str, raw: bytes, names: Sequence[str] = COORDINATES,
               shape: Sequence[int | None] | None = None):
    """``validation.decode`` (with ``shape`` as in ``decode_array``) of a serialized message.

    Bytes in the contract's own layout (either byte order) are checked against its template
    and read in place; other bytes (extra JointState fields, a wrong layout) are deserialized
    and go through the full decoders. Both paths give the same values and the same errors.
    """
    raw = bytes(raw)
    spec = SPECS.get(topic)
    if spec is None:
        raise MessageError(f"{topic}: not a contract topic")
    endian = endian_of(raw)
    if endian is not None:
        value = _read_in_place(topic, spec, raw, endian, tuple(names), shape)
        if value is not None:
            return value
    msg = _deserialize(topic, raw)
    if spec.labels is not None:
        return decode_array(topic, msg, shape)
    return decode(topic, msg, names)


def _read_in_place(topic, spec: TopicSpec, raw, endian, names, shape):
    """The template path of :func:`decode_cdr`; None when no template matches."""
    if spec.msgtype == CLOCK_TYPE:
        tpl = clock_template(endian)
        if tpl.matches(raw):
            sec, nsec, _ = tpl.read(raw)
            return seconds_of(sec, nsec, topic)
    elif spec.msgtype == JOINT_STATE_TYPE:
        return _joint_state_in_place(topic, raw, names, endian)
    elif spec.labels is not None:
        sizes = _array_shape_of_cdr(raw, endian)
        if sizes is not None and len(sizes) == len(spec.labels) and _array_sizes_ok(spec, sizes, shape):
            tpl = array_template(topic, sizes, endian)
            if tpl.matches(raw):
                _, _, (data,) = tpl.read(raw)
                return checked_array(topic, spec, data, sizes)
    return None


def _array_sizes_ok(spec: TopicSpec, sizes, shape) -> bool:
    return all(w is None or w == s for w, s in zip(expected_shape(spec, shape), sizes))


def _joint_state_in_place(topic, raw, names, endian) -> JointStateData | None:
    """The template path of :func:`decode_cdr` for JointState, None if no template matches."""
    required = required_fields(topic)
    counts = tuple(len(names) if f in required else 0 for f in JOINT_STATE_FIELDS)
    tpl = joint_state_template(names, counts, endian)
    if not tpl.matches(raw):
        return None
    sec, nsec, arrays = tpl.read(raw)
    t = seconds_of(sec, nsec, topic)
    values = iter(arrays)
    fields = [next(values).copy() if c else np.zeros(0) for c in counts]
    for f, v in zip(JOINT_STATE_FIELDS, fields):
        if v.size and not math.isfinite(float(v.sum())):   # the culprit only when it fails
            check_finite_field(topic, f, v, names)
    return JointStateData(t, *fields)
