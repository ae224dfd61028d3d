"""Many serialized messages of one contract topic decoded at once into column arrays.

A recorded run holds one message per topic per step, every one in the layout of the first
(a 600 s run: 60 000 per topic). Deserializing each with rosbags and validating it (36
joint names compared per JointState) took over a minute; the bytes of a fixed layout
differ only in the stamp and the doubles. So:

1. the first message is deserialized by rosbags and validated by the full decoders of
   :mod:`.validation` (the reference path), and must equal the CDR template of its layout
   (:mod:`.wire`: labels, sizes, strides, data_offset, names, counts, zero padding);
2. every other message of the same length whose fixed bytes (everything but the stamp and
   the runs of doubles) equal the first's, compared as one numpy array of rows, is read
   in place: the stamp and the doubles are views at fixed offsets of one joined buffer;
3. the value checks of the decoders (stamps, finite values, non-negative maxima,
   compartments) run vectorised over all rows; a row that fails one goes through the full
   decoder, which raises the error naming the fault;
4. a message of another length or other fixed bytes (another layout, non-zero padding,
   big endian after little) goes through :func:`.wire.decode_cdr`, i.e. a template or the
   full decoders: nothing is taken unvalidated.

Hand-written rather than a library's: no CDR library reads a batch of one layout as arrays
(rosbags, the reference, decodes one message object at a time). Tests compare every array
with rosbags' deserialized messages (test/test_columns.py).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ..core.model.names import COORDINATES
from .contract import (
    ARRAY_TYPE,
    DATA_OFFSET,
    FATIGUE_STATE,
    JOINT_STATE_FIELDS,
    JOINT_STATE_TYPE,
    NONNEGATIVE,
    SPECS,
)
from .validation import (
    COMPARTMENT_TOLERANCE,
    JointStateData,
    MessageError,
    decode,
    decode_array,
)
from .wire import (
    CdrTemplate,
    _deserialize,
    array_template,
    decode_cdr,
    endian_of,
    joint_state_template,
)


@dataclass
class ArrayColumns:
    """Float64MultiArray messages as columns: sim time (N,), step (N,), payload (N, *shape)."""

    times: np.ndarray
    steps: np.ndarray
    array: np.ndarray


@dataclass
class JointStateColumns:
    """JointState messages as columns: sim time (N,) and each field (N, joints), (N, 0) when empty."""

    times: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    effort: np.ndarray


def decode_columns(topic: str, raws: Sequence[bytes], names: Sequence[str] = COORDINATES,
                   shape: Sequence[int | None] | None = None):
    """:class:`ArrayColumns` or :class:`JointStateColumns` of the serialized messages ``raws``
    of ``topic``, rows in the given order (see the module doc). MessageError as the
    per-message decoders raise it, for the first invalid message."""
    spec = SPECS.get(topic)
    if spec is None or spec.msgtype not in (ARRAY_TYPE, JOINT_STATE_TYPE):
        raise MessageError(f"{topic}: not a JointState or Float64MultiArray topic of the contract")
    if not raws:
        raise MessageError(f"{topic}: no messages")
    first = bytes(raws[0])
    value = _reference(topic, first, names, shape)
    endian = endian_of(first)
    if spec.msgtype == ARRAY_TYPE:
        template = array_template(topic, value.array.shape, endian) if endian else None
        shape = value.array.shape
    else:
        counts = tuple(getattr(value, f).size for f in JOINT_STATE_FIELDS)
        template = joint_state_template(tuple(names), counts, endian) if endian else None
    if template is None or not template.matches(first):
        template = None          # not the template's bytes: every message the per-message way
    n = len(raws)
    fast = np.zeros(n, dtype=bool)
    rows = None
    if template is not None:
        lengths = np.fromiter((len(r) for r in raws), dtype=np.int64, count=n)
        fast = lengths == template.size
        joined = b"".join(r for r, ok in zip(raws, fast) if ok)
        rows = np.frombuffer(joined, dtype=np.uint8).reshape(-1, template.size)
        ref = np.frombuffer(first, dtype=np.uint8)
        same = np.ones(len(rows), dtype=bool)
        for a, b in _fixed_spans(template):
            same &= (rows[:, a:b] == ref[a:b]).all(axis=1)
        fast[np.flatnonzero(fast)[~same]] = False
        rows = rows[same] if not same.all() else rows
    if spec.msgtype == ARRAY_TYPE:
        return _array_columns(topic, spec, raws, fast, rows, template, shape)
    return _joint_state_columns(topic, raws, names, fast, rows, template, value)


def _reference(topic, raw: bytes, names, shape):
    """The full decoder of one message: rosbags' deserializer and :mod:`.validation`."""
    msg = _deserialize(topic, raw)
    if SPECS[topic].labels is not None:
        return decode_array(topic, msg, shape)
    return decode(topic, msg, names)


def _fixed_spans(template: CdrTemplate) -> list[tuple[int, int]]:
    """Byte ranges of a template that are neither the stamp nor a run of doubles."""
    variable = sorted(([(template.stamp, template.stamp + 8)] if template.stamp is not None else [])
                      + [(off, off + 8 * count) for off, count in template.doubles])
    spans, start = [], 0
    for a, b in variable:
        spans.append((start, a))
        start = b
    spans.append((start, template.size))
    return [(a, b) for a, b in spans if b > a]


def _doubles(rows: np.ndarray, template: CdrTemplate, run: int) -> np.ndarray:
    """(rows, count) float64 of the template's ``run``-th sequence of doubles, native order."""
    off, count = template.doubles[run]
    dtype = np.dtype(template.endian + "f8")
    out = np.ndarray((len(rows), count), dtype=dtype, buffer=rows, offset=off,
                     strides=(rows.strides[0], 8)) if len(rows) else np.zeros((0, count), dtype)
    return out.astype(np.float64)      # a contiguous native copy


def _array_columns(topic, spec, raws, fast, rows, template, shape) -> ArrayColumns:
    n = len(raws)
    times = np.empty(n)
    steps = np.empty(n, dtype=np.int64)
    payload = np.empty((n, *shape))
    idx = np.flatnonzero(fast)
    if len(idx):
        data = _doubles(rows, template, 0)
        t, k, values = data[:, 0], data[:, 1], data[:, DATA_OFFSET:].reshape(-1, *shape)
        bad = ~_array_values_ok(topic, t, k, values)
        for j in np.flatnonzero(bad)[:1]:        # the full decoder names the fault
            decode_cdr(topic, raws[idx[j]], shape=shape)
            raise MessageError(f"{topic}: message {idx[j]} fails the batch checks but not the decoder")
        times[idx], steps[idx], payload[idx] = t, k.astype(np.int64), values
    for i in np.flatnonzero(~fast):
        st = decode_cdr(topic, raws[i], shape=shape)
        times[i], steps[i], payload[i] = st.time, st.step, st.array
    return ArrayColumns(times, steps, payload)


def _array_values_ok(topic, t, k, values) -> np.ndarray:
    """Per row: the value checks of ``validation.checked_array``."""
    axes = tuple(range(1, values.ndim))
    ok = np.isfinite(t) & (t >= 0) & np.isfinite(k) & (k >= 0) & (k == np.trunc(k))
    if values[0].size:
        ok &= np.isfinite(values).all(axis=axes)
        if topic in NONNEGATIVE:
            ok &= (values >= 0).all(axis=axes)
        if topic == FATIGUE_STATE:
            tol = COMPARTMENT_TOLERANCE
            ok &= ((values >= -tol) & (values <= 1 + tol)).all(axis=axes)
            ok &= (np.abs(values.sum(axis=-1) - 1.0) <= tol).all(axis=tuple(range(1, values.ndim - 1)))
    return ok


def _joint_state_columns(topic, raws, names, fast, rows, template, first) -> JointStateColumns:
    n = len(raws)
    counts = [getattr(first, f).size for f in JOINT_STATE_FIELDS]
    times = np.empty(n)
    fields = [np.empty((n, c)) for c in counts]
    idx = np.flatnonzero(fast)
    if len(idx):
        stamp = np.ndarray((len(rows), 2), dtype=np.dtype(template.endian + "u4"), buffer=rows,
                           offset=template.stamp, strides=(rows.strides[0], 4))
        sec = stamp[:, 0].astype(np.uint32).view(np.int32).astype(np.int64)
        nsec = stamp[:, 1].astype(np.int64)
        ok = (sec >= 0) & (nsec < 1_000_000_000)
        runs = iter(range(len(template.doubles)))
        values = [_doubles(rows, template, next(runs)) if c else np.zeros((len(rows), 0)) for c in counts]
        for v in values:
            if v.shape[1]:
                ok &= np.isfinite(v).all(axis=1)
        for j in np.flatnonzero(~ok)[:1]:
            decode_cdr(topic, raws[idx[j]], names)
            raise MessageError(f"{topic}: message {idx[j]} fails the batch checks but not the decoder")
        times[idx] = sec.astype(np.float64) + nsec.astype(np.float64) * 1e-9    # as validation.seconds_of
        for out, v in zip(fields, values):
            out[idx] = v
    for i in np.flatnonzero(~fast):
        js: JointStateData = decode_cdr(topic, raws[i], names)
        times[i] = js.time
        for out, f in zip(fields, JOINT_STATE_FIELDS):
            v = getattr(js, f)
            if v.size != out.shape[1]:
                raise MessageError(f"{topic}: message {i} has {v.size} {f} values, the first {out.shape[1]}")
            out[i] = v
    return JointStateColumns(times, *fields)

