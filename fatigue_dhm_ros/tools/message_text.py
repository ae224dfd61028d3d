"""Human-readable text of contract messages, with named rows and columns (``topic echo``)."""

from __future__ import annotations

from typing import Sequence

import numpy as np

from .. import messages


def axis_names(topic: str, meta: dict[str, Sequence[str]] | None = None) -> list[list[str]]:
    """Names along each axis of a Float64MultiArray topic; per-run axes (``body``, ``task``)
    from ``meta`` ({"body": [...], "task": [...]}) or as indices when unknown."""
    spec = messages.array_spec(topic)
    out = []
    for label, axis in zip(spec.labels, spec.axes):
        out.append(list(axis) if axis is not None else list((meta or {}).get(label, [])))
    return out


def format_message(topic: str, msg, meta: dict[str, Sequence[str]] | None = None) -> str:
    """Human-readable text of a contract message with named rows and columns."""
    spec = messages.SPECS.get(topic)
    if spec is None:
        return str(msg)
    value = messages.decode(topic, msg)
    if spec.msgtype == messages.CLOCK_TYPE:
        return f"clock: {value:.6f} s"
    if spec.msgtype == messages.JOINT_STATE_TYPE:
        lines = [f"t = {value.time:.6f} s"]
        cols = [f for f in messages.JOINT_STATE_FIELDS if getattr(value, f).size]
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
