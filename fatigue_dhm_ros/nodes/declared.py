"""The declared ROS parameters of a loop node, derived from the configuration tree.

A node's parameters are the keys its configuration tree (core/runtime/config_tree.py, built once from
the node's flat parameters, a :class:`~..core.params.RecordingParams`) read: each with the value
in effect (the file's or ``-p``'s, else the reader's default) and a ParameterDescriptor built
from the key's documented ReadKey (config_tree ``documented``): the kind, unit, default, range
(FloatingPointRange/IntegerRange) or choices and the description.
Every one is read only: the nodes read their parameters once at start, and no change at run
time is supported, so ``ros2 param set`` is refused rather than ignored.
"""

from __future__ import annotations

import math
from typing import Any

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor

from ..core.config.param_docs import DIMENSIONLESS
from ..core.config.params import ReadKey, RecordingParams
from ..core.runtime.config_tree import documented as documented_read
from ..core.runtime.param_reference import KIND_TEXT

AUTO_PARAMS = ("use_sim_time", "start_type_description_service")
"""Parameters rclpy declares itself."""
INT64_MAX = 2 ** 63 - 1


def effective_value(read: ReadKey, flat: RecordingParams) -> Any:
    """The value the reader got, as the declared type (a YAML 30 of a number is 30.0)."""
    value = flat.get(read.key, read.default)
    if value is ... or value is None:
        return None
    if read.kind == "number":
        return float(value)
    if read.kind == "numbers":
        return [float(v) for v in value] or None
    if isinstance(value, (list, tuple)):
        return list(value) or None   # an empty list has no ROS type: declared dynamically typed
    return value


def documented(read: ReadKey) -> tuple[str, str]:
    """(description, unit) of a key: what its reader said, else core/config/param_docs.py's table."""
    read = documented_read(read)
    return read.description, read.unit


def description(read: ReadKey) -> str:
    text, unit = documented(read)
    shown = "" if unit == DIMENSIONLESS else unit
    kind = KIND_TEXT[read.kind] + (f" in {shown}" if shown else " (dimensionless)" if unit else "")
    parts = [text or read.key, kind]
    if read.default is not ...:
        parts.append(f"default {read.default!r}" + (f" {shown}" if shown else ""))
    else:
        parts.append("required")
    parts += bounds(read)
    parts.append("read at start (read only)")
    return "; ".join(parts)


def bounds(read: ReadKey) -> list[str]:
    """The range of a key as text: ['>= 0.0', '<= 1.0'] ([] when unbounded)."""
    out = []
    if read.minimum is not None:
        out.append(f"{'>' if read.exclusive_minimum else '>='} {read.minimum}")
    if read.maximum is not None:
        out.append(f"<= {read.maximum}")
    return out


def descriptor(read: ReadKey, value: Any) -> ParameterDescriptor:
    d = ParameterDescriptor(description=description(read), read_only=True,
                            dynamic_typing=value is None or read.kind == "any")
    if read.choices is not None:
        d.additional_constraints = f"one of: {', '.join(read.choices)}"
    if read.kind == "number" and (read.minimum is not None or read.maximum is not None):
        d.floating_point_range = [FloatingPointRange(
            from_value=-math.inf if read.minimum is None else float(read.minimum),
            to_value=math.inf if read.maximum is None else float(read.maximum), step=0.0)]
    if read.kind == "integer" and (read.minimum is not None or read.maximum is not None):
        d.integer_range = [IntegerRange(from_value=-INT64_MAX - 1 if read.minimum is None else int(read.minimum),
                                        to_value=INT64_MAX if read.maximum is None else int(read.maximum), step=1)]
    return d


def declare_read(node, flat: RecordingParams) -> list[str]:
    """Declare on ``node`` every key read from ``flat``; returns the names declared."""
    names = []
    for key, read in sorted(flat.reads.items()):
        if key in AUTO_PARAMS or node.has_parameter(key):
            continue
        value = effective_value(read, flat)
        # the value in effect is the reader's (overrides already applied, coerced to the type)
        node.declare_parameter(key, value, descriptor(read, value), ignore_override=True)
        names.append(key)
    return names
