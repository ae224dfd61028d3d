"""The parameter reference as Markdown, from the configuration tree's documented keys.

:func:`reference_page` renders docs/reference/parameters-generated.md (scripts/param_reference.py
writes it; test/test_param_reference.py checks the committed page is current): one table per
top-level section, one row per key with its type, default, unit, range or choices and
description (core/runtime/config_tree.py ``ScenarioConfig.keys``). Keys of one family (one per
coordinate, phase, task or perturbation name: a ``*`` pattern of core/config/param_docs.py) are one
row under their pattern. :func:`key_table` is the same table for any set of keys, with the
values of a file (``fatigue-dhm params --describe``).
"""

from __future__ import annotations

from typing import Any, Iterable, Mapping

from fatigue_dhm_ros.core.config.param_docs import DIMENSIONLESS, doc_pattern
from fatigue_dhm_ros.core.config.params import ReadKey
from fatigue_dhm_ros.core.runtime.config_tree import TOP_LEVEL, ScenarioConfig

KIND_TEXT = {"number": "number", "integer": "integer", "boolean": "true/false", "string": "string",
             "strings": "list of strings", "numbers": "list of numbers", "any": "value"}
"""How a reader's kind is named in a description."""
LISTED_INSTANCES = 8
"""A family row lists its members' defaults when they differ and are at most this many."""


def shown(value: Any) -> str:
    """A value as the parameter file would hold it (numpy scalars as plain numbers)."""
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(shown(v) for v in value) + "]"
    if hasattr(value, "item"):
        value = value.item()
    return repr(value)


def bounds_text(read: ReadKey) -> str:
    """Range or choices of a key: '> 0.0; <= 1.0', 'one of a, b' or ''."""
    parts = []
    if read.minimum is not None:
        parts.append(f"{'>' if read.exclusive_minimum else '>='} {read.minimum}")
    if read.maximum is not None:
        parts.append(f"<= {read.maximum}")
    if read.choices is not None:
        parts.append("one of " + ", ".join(read.choices))
    return "; ".join(parts)


def default_text(read: ReadKey) -> str:
    return "required" if read.default is ... else shown(read.default)


def _cell(text: Any) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _row(cells: Iterable[Any]) -> str:
    return "| " + " | ".join(_cell(c) for c in cells) + " |"


def families(keys: Mapping[str, ReadKey], joined: bool = True) -> dict[str, list[ReadKey]]:
    """{row name: its keys}: a key documented by a ``*`` pattern of core/config/param_docs.py joins
    the pattern's row, any other key is its own row (every key is, when not ``joined``)."""
    rows: dict[str, list[ReadKey]] = {}
    for key, read in sorted(keys.items()):
        pattern = doc_pattern(key) if joined else None
        rows.setdefault(pattern if pattern is not None and "*" in pattern else key, []).append(read)
    return rows


def _member(pattern: str, key: str) -> str:
    """The part of ``key`` that the ``*`` of ``pattern`` stands for (``a.*.b``, ``a.x.y.b`` -> ``x.y``)."""
    head, _, tail = pattern.partition("*")
    tail = tail.rsplit("*", 1)[-1]
    return key[len(head):len(key) - len(tail)] if key.startswith(head) and key.endswith(tail) else key


def _family_default(name: str, reads: list[ReadKey], varying: set[str]) -> str:
    if any(r.key in varying for r in reads):
        return "depends on the file"
    values = [default_text(r) for r in reads]
    if len(set(values)) == 1:
        return values[0]
    if len(reads) <= LISTED_INSTANCES:
        return ", ".join(f"{_member(name, r.key)}: {v}" for r, v in zip(reads, values))
    return f"per key ({len(reads)} keys)"


def key_table(keys: Mapping[str, ReadKey], values: Mapping[str, Any] | None = None, joined: bool = True,
              varying: Iterable[str] = ()) -> str:
    """A Markdown table of ``keys`` (documented ReadKeys), families ``joined`` into one row;
    with ``values`` (a file's flat parameters) a column with the value each key has in it.
    Keys in ``varying`` have a default derived from other keys of the file (the task's phases,
    the controller's frame tasks): "depends on the file"."""
    varying = set(varying)
    head = ["key", "type", "default", "unit", "range / choices", "description"]
    if values is not None:
        head.insert(2, "value")
    lines = [_row(head), _row(["---"] * len(head))]
    for name, reads in families(keys, joined).items():
        read = reads[0]
        unit = "1" if read.unit == DIMENSIONLESS else read.unit
        cells = [f"`{name}`", KIND_TEXT[read.kind], _family_default(name, reads, varying), unit, bounds_text(read),
                 read.description]
        if values is not None:
            given = [shown(values[r.key]) for r in reads if r.key in values]
            cells.insert(2, ", ".join(given) if given else "(default)")
        lines.append(_row(cells))
    return "\n".join(lines) + "\n"


HEADER = """# Parameter reference (generated)

Generated by `python scripts/param_reference.py` from the configuration tree
(`core/runtime/config_tree.py`: every key it reads, with the kind, default, range or choices of its
reader and the unit and description of `core/config/param_docs.py` or of the reader call) over the
shipped scenarios of `config/` listed below. Do not edit by hand: `test/test_param_reference.py`
fails when this page is not what the script writes. The nodes declare the same keys with the
same descriptions (`ros2 param describe`, `fatigue-dhm param describe NODE KEY`).

A row whose key holds `*` stands for a family (one key per coordinate, phase, task or
perturbation name); its default lists the members' defaults when they differ. A default that
"depends on the file" is derived from other keys and differs between the scenarios read (a
cycle defaults to the phases, the stop criterion's hands to the controller's frame tasks); a
family's defaults listed per member are those of these scenarios (a task's kd is 2√kp). Unit `1`: a pure
number (ratio, fraction, cost weight). Every key is optional unless its default is "required";
an unknown key or a value of the wrong type or out of range fails at start, naming the key.

Scenarios read: {configs}.
"""


def reference_page(flats: Mapping[str, Mapping[str, Any]]) -> str:
    """The generated reference of the keys the tree reads over the files ``flats``
    ({file name: flat parameters}), one section per top-level section."""
    keys: dict[str, ReadKey] = {}
    varying: set[str] = set()
    for flat in flats.values():
        for key, read in ScenarioConfig.from_params(flat).keys.items():
            if key in keys and keys[key].default != read.default:
                varying.add(key)
            keys.setdefault(key, read)
    out = [HEADER.format(configs=", ".join(f"`{n}`" for n in flats))]
    for section in TOP_LEVEL:
        part = {k: r for k, r in keys.items() if k.split(".", 1)[0] == section}
        if part:
            out.append(f"## `{section}.*`\n\n" + key_table(part, varying=varying))
    return "\n".join(out)
