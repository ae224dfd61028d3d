"""Validate received contract messages and turn them into numpy arrays.

Decoders raise :class:`MessageError` naming the topic and the fault (labels, sizes,
strides, stamps, names, non-finite values, negative maxima, compartments off 1). They are
duck-typed: they read only attributes that rclpy messages and rosbags-deserialized messages
share (``layout.dim[i].label``, ``data``, ``header.stamp``, ``name``, ``position`` ...), so
the same code validates live topics and recorded bags.
"""

from __future__ import annotations

import math
from typing import NamedTuple, Sequence

import numpy as np

from ..core.model.names import COORDINATES
from ..errors import FatigueDHMError
from .contract import (
    CLOCK,
    CLOCK_TYPE,
    DATA_OFFSET,
    EXERTION,
    EXTERNAL_WRENCH_INPUT,
    FATIGUE_STATE,
    FATIGUE_UNITS,
    JOINT_STATE_FIELDS,
    JOINT_STATE_TYPE,
    NONNEGATIVE,
    SPECS,
    TopicSpec,
    required_fields,
    row_major,
)

COMPARTMENT_TOLERANCE = 1e-6
"""Largest |MA + MR + MF - 1| a receiver accepts on /dhm/fatigue_state and /dhm/fatigue_units."""


class MessageError(FatigueDHMError, ValueError):
    """A message does not match the contract layout; the text names the topic and the fault."""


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


# ----------------------------------------------------------------------------- stamps

def stamp_seconds(stamp, topic: str) -> float:
    """Sim time in s of a builtin_interfaces/Time (anything with ``sec``, ``nanosec``)."""
    return seconds_of(stamp.sec, stamp.nanosec, topic)


def seconds_of(sec: int, nsec: int, topic: str) -> float:
    """Sim time in s of a stamp's (sec, nanosec); MessageError if it is not a valid time."""
    sec, nsec = int(sec), int(nsec)
    if sec < 0 or not 0 <= nsec < 1_000_000_000:
        raise MessageError(f"{topic}: invalid stamp sec={sec} nanosec={nsec}")
    return sec + nsec * 1e-9


def step_of(t: float, dt: float, topic: str = "message") -> int:
    """Step index of a stamp on the dt grid; MessageError if it lies off the grid."""
    k = round(t / dt)
    if k < 0 or abs(t - k * dt) > 1e-6 * dt + 1e-9:
        raise MessageError(f"{topic}: stamp {t!r} s is not on the dt = {dt} s grid")
    return int(k)


# ----------------------------------------------------------------------------- arrays

def array_spec(topic: str) -> TopicSpec:
    """The spec of a Float64MultiArray topic of the contract; MessageError for any other."""
    spec = SPECS.get(topic)
    if spec is None or spec.labels is None:
        raise MessageError(f"{topic}: not a Float64MultiArray topic of the contract")
    return spec


def array_layout_check(topic: str, shape: Sequence[int]) -> tuple[int, ...]:
    """``shape`` as a tuple of ints, or MessageError if ``topic``'s layout cannot hold it."""
    spec = array_spec(topic)
    shape = tuple(int(s) for s in shape)
    if len(shape) != len(spec.labels):
        raise MessageError(f"{topic}: payload has {len(shape)} axes, layout {list(spec.labels)}")
    for label, want, got in zip(spec.labels, spec.shape(), shape):
        if want is not None and want != got:
            raise MessageError(f"{topic}: axis '{label}' has size {got}, expected {want}")
    return shape


def expected_shape(spec: TopicSpec, shape: Sequence[int | None] | None) -> list[int | None]:
    """The layout's axis sizes with the per-run ``shape`` pinned in (None: any size)."""
    want = list(spec.shape())
    if shape is not None:
        want = [s if s is not None else w for s, w in zip(shape, want)]
    return want


def decode_array(topic: str, msg, shape: Sequence[int | None] | None = None) -> Stamped:
    """Validate a stamped Float64MultiArray of ``topic`` and return (time, step, array).

    ``shape`` pins the per-run sizes (e.g. ``(n_tasks, 3)``); None entries accept any size.
    Checks labels, data_offset, sizes, row-major strides, data length, a finite stamp on
    a non-negative integer step, finite payload, non-negative maxima, for
    /dhm/fatigue_state and /dhm/fatigue_units compartments in [0, 1] summing to 1, and for
    /dhm/exertion Borg values in [0, 10] and an integer unit index.
    """
    spec = array_spec(topic)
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
    for label, w, got in zip(labels, expected_shape(spec, shape), sizes):
        if w is not None and w != got:
            raise MessageError(f"{topic}: axis '{label}' has size {got}, expected {w}")
    rowmajor = row_major(sizes)
    if strides != rowmajor:
        raise MessageError(f"{topic}: strides {strides}, expected row-major {rowmajor}")
    if offset != DATA_OFFSET:
        raise MessageError(f"{topic}: data_offset {offset}, expected {DATA_OFFSET} (sim time, step)")
    if data.size != offset + rowmajor[0]:
        raise MessageError(f"{topic}: data length {data.size}, expected {offset} + {rowmajor[0]}")
    return checked_array(topic, spec, data, sizes)


def checked_array(topic: str, spec: TopicSpec, data: np.ndarray, sizes) -> Stamped:
    """The value checks of :func:`decode_array` on ``data`` = [t, k, payload] whose layout
    (labels, sizes, strides, offset, length) is already known to be right."""
    t, k = float(data[0]), float(data[1])
    if not (math.isfinite(t) and t >= 0):
        raise MessageError(f"{topic}: sim time data[0] = {t!r} is not a finite time >= 0")
    if not (math.isfinite(k) and k >= 0 and k == int(k)):
        raise MessageError(f"{topic}: step data[1] = {k!r} is not a non-negative integer")
    payload = data[DATA_OFFSET:].reshape(sizes).copy()
    if not payload.size:
        return Stamped(t, int(k), payload)
    # the valid case in a few reductions; the culprit is searched only when one fails
    if not math.isfinite(float(payload.sum())):
        _check_finite(topic, payload, spec)
    low = float(payload.min())
    if topic in NONNEGATIVE and low < 0:
        idx = tuple(int(i) for i in np.argwhere(payload < 0)[0])
        raise MessageError(f"{topic}: negative maximum {payload[idx]} at {_where(spec, idx)}")
    if topic in (FATIGUE_STATE, FATIGUE_UNITS):
        _check_compartments(topic, spec, payload, low)
    if topic == EXERTION:
        _check_exertion(topic, payload)
    return Stamped(t, int(k), payload)


def _check_exertion(topic: str, payload: np.ndarray) -> None:
    """Borg values in [0, 10], the limiting unit a non-negative integer index."""
    borg, raw, unit = (float(v) for v in payload)
    for name, v in (("borg", borg), ("borg_raw", raw)):
        if not 0.0 <= v <= 10.0 + COMPARTMENT_TOLERANCE:
            raise MessageError(f"{topic}: {name} {v} outside the Borg CR-10 range [0, 10]")
    if unit < 0 or unit != int(unit):
        raise MessageError(f"{topic}: limiting_unit {unit} is not a unit index (an integer >= 0)")


def _check_compartments(topic: str, spec: TopicSpec, payload: np.ndarray, low: float) -> None:
    tol = COMPARTMENT_TOLERANCE
    if low < -tol or float(payload.max()) > 1 + tol:
        idx = tuple(int(i) for i in np.argwhere((payload < -tol) | (payload > 1 + tol))[0])
        raise MessageError(f"{topic}: compartment {payload[idx]} outside [0, 1] at {_where(spec, idx)}")
    sums = payload.sum(axis=-1)
    err = np.abs(sums - 1.0)
    if err.max() > tol:
        idx = tuple(int(i) for i in np.unravel_index(err.argmax(), err.shape))
        raise MessageError(f"{topic}: compartments sum to {sums[idx]:.9g}, not 1, at "
                           f"{_where(spec, idx)}")


def _where(spec: TopicSpec, idx: tuple[int, ...]) -> str:
    parts = []
    for label, axis, i in zip(spec.labels, spec.axes, idx):
        parts.append(f"{label}={axis[i] if axis is not None and i < len(axis) else i}")
    return ", ".join(parts)


def _check_finite(topic, payload, spec):
    bad = ~np.isfinite(payload)
    if bad.any():
        idx = tuple(int(i) for i in np.argwhere(bad)[0])
        raise MessageError(f"{topic}: non-finite value {payload[idx]} at {_where(spec, idx)}")


# ----------------------------------------------------------------------------- JointState, Clock

def check_names(topic: str, got: Sequence[str], names: Sequence[str] = COORDINATES) -> None:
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


def decode_joint_state(topic: str, msg, names: Sequence[str] = COORDINATES,
                       require: Sequence[str] = JOINT_STATE_FIELDS) -> JointStateData:
    """Validate a JointState (stamp, names in ``names`` order, required fields sized and finite).

    Fields not in ``require`` must be empty or of the right size; they are returned as is.
    /dhm/desired_torque and /dhm/torque_command are decoded with ``require=("effort",)``.
    """
    try:
        stamp = msg.header.stamp
        got = list(msg.name)
        fields = {f: np.asarray(getattr(msg, f), dtype=np.float64) for f in JOINT_STATE_FIELDS}
    except (AttributeError, TypeError, ValueError) as exc:
        raise MessageError(f"{topic}: not a JointState ({exc})") from None
    t = stamp_seconds(stamp, topic)
    check_names(topic, got, names)
    for f, v in fields.items():
        if v.size == 0 and f not in require:
            continue
        if v.size != len(names):
            raise MessageError(f"{topic}: {f} has {v.size} values for {len(names)} joint names")
        check_finite_field(topic, f, v, names)
    return JointStateData(t, *(fields[f].copy() for f in JOINT_STATE_FIELDS))


def check_finite_field(topic: str, field: str, v: np.ndarray, names: Sequence[str]) -> None:
    """MessageError naming the first non-finite value of a JointState field and its joint."""
    bad = ~np.isfinite(v)
    if bad.any():
        i = int(np.argmax(bad))
        raise MessageError(f"{topic}: non-finite {field} {v[i]} at joint {names[i]}")


def decode_clock(msg, topic: str = CLOCK) -> float:
    """Sim time in s of a rosgraph_msgs/Clock."""
    try:
        return stamp_seconds(msg.clock, topic)
    except AttributeError as exc:
        raise MessageError(f"{topic}: not a Clock ({exc})") from None


def decode(topic: str, msg, names: Sequence[str] = COORDINATES):
    """Validate any contract message: float (clock), JointStateData, or Stamped."""
    spec = SPECS.get(topic)
    if spec is None:
        raise MessageError(f"{topic}: not a contract topic")
    if spec.msgtype == CLOCK_TYPE:
        return decode_clock(msg, topic)
    if spec.msgtype == JOINT_STATE_TYPE:
        return decode_joint_state(topic, msg, names, required_fields(topic))
    return decode_array(topic, msg)


# ----------------------------------------------------------------------------- wrench input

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
