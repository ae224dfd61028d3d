"""The parameter reference as Markdown, from the configuration tree's documented keys.

:func:`reference_page` renders docs/reference/parameters-generated.md (scripts/param_reference.py
writes it; test/test_param_reference.py checks the committed page is current): one table per
top-level section, one row per key with its type, default, unit, range or choices and
description (core/runtime/config_tree.py ``ScenarioConfig.keys``). Keys of one family (one per
coordinate, phase, task or perturbation name: a ``*`` pattern of core/config/param_docs.py) are one
row under their pattern. :func:`key_table` is the same table for any set of keys, with the
values of a file (``fatigue-dhm params --describe``). :func:`fill_generated_blocks` writes the
defaults of some sections as a ``ros__parameters`` file into a marked block of a hand-written
page (docs/reference/control-params.md, physiology-params.md), so no page repeats a key,
default, unit or range by hand.
"""

from __future__ import annotations

import json
import re
from typing import Any, Iterable, Mapping

from ..config.param_docs import DIMENSIONLESS, doc_pattern
from ..config.params import ReadKey
from ..model import names
from .config_tree import TOP_LEVEL, ScenarioConfig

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


GENERATED_BLOCK = re.compile(r"(<!-- generated by scripts/param_reference.py: (defaults|table) of ([a-z_. ]+) -->\n)"
                             r"(.*?)(<!-- end of generated block -->)", re.S)
"""A block of a docs page that :func:`fill_generated_blocks` writes: ``defaults of S ...`` the
defaults of the sections S as a ``ros__parameters`` file, ``table of P ...`` the table of the
keys under the prefixes P (:func:`key_table`)."""


def yaml_value(value: Any) -> str:
    """``value`` as a YAML scalar or flow list that load_params reads back as the same value
    (floats always with a dot, strings quoted: YAML 1.1 reads ``1e-08`` and ``on`` otherwise)."""
    if hasattr(value, "item"):
        value = value.item()
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        text = repr(value)
        mantissa, e, exponent = text.partition("e")
        return mantissa + ("" if "." in mantissa or "n" in mantissa else ".0") + e + exponent
    if isinstance(value, int):
        return str(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(yaml_value(v) for v in value) + "]"
    return json.dumps(str(value), ensure_ascii=False)


def _comment(read: ReadKey) -> str:
    unit = "" if read.unit in ("", DIMENSIONLESS) else read.unit
    extra = "; ".join(p for p in (unit, bounds_text(read)) if p)
    return read.description + (f" ({extra})" if extra else "")


def defaults_block(keys: Mapping[str, ReadKey], sections: Iterable[str]) -> str:
    """The keys of ``sections`` with their defaults as a ``ros__parameters`` file, each with
    its description, unit and range as a comment. A family of more than
    :data:`LISTED_INSTANCES` keys (one per coordinate) is one comment line; a key without a
    value a file can hold (required, an empty list, which the ROS 2 parser cannot type) is
    commented out."""
    tree: dict = {}
    for name, reads in families(keys).items():
        if name.split(".", 1)[0] not in sections:
            continue
        if "*" in name and len(reads) > LISTED_INSTANCES:
            head, _, tail = name.partition("*")
            parent, _, member = head.rstrip(".").rpartition(".")
            node = tree
            for part in parent.split("."):
                node = node.setdefault(part, {})
            placeholder = ("<coordinate>" if all(_member(name, r.key) in names.COORDINATES for r in reads)
                           else "<name>")
            node[f"# {member}.{placeholder}{tail}"] = (_family_default(name, reads, set()), reads[0])
            continue
        for read in reads:
            node = tree
            *parents, leaf = read.key.split(".")
            for part in parents:
                node = node.setdefault(part, {})
            value = read.default
            commented = value is ... or (isinstance(value, (list, tuple)) and not value)
            node[("# " if commented else "") + leaf] = (
                "required" if value is ... else yaml_value(value), read)
    lines = ["/**:", "  ros__parameters:"]

    def emit(items, depth: int) -> None:
        pad = "  " * depth
        for name, item in items:
            if isinstance(item, dict):       # a section: its keys, then its commented-out keys, by name
                lines.append(f"{pad}{name}:")
                emit(sorted(item.items(), key=lambda kv: (kv[0].startswith("#"), kv[0].lstrip("# "))), depth + 1)
            else:
                value, read = item
                lines.append(f"{pad}{name}: {value}  # {_comment(read)}")

    emit([(s, tree[s]) for s in sections if s in tree], 2)      # the sections in the marker's order
    return "```yaml\n" + "\n".join(lines) + "\n```\n"


def fill_generated_blocks(text: str, keys: Mapping[str, ReadKey]) -> str:
    """``text`` (a docs page) with every generated block (:data:`GENERATED_BLOCK`) rewritten
    from ``keys``."""
    def block(match) -> str:
        form, names_ = match.group(2), match.group(3).split()
        if form == "defaults":
            body = defaults_block(keys, names_)
        else:
            body = key_table({k: r for k, r in keys.items()
                              if any(k == p or k.startswith(p + ".") for p in names_)})
        return match.group(1) + body + match.group(5)
    return GENERATED_BLOCK.sub(block, text)


def default_keys() -> Mapping[str, ReadKey]:
    """Every key the tree reads from an empty file, documented: the defaults of a run."""
    return ScenarioConfig.from_params({}).keys
