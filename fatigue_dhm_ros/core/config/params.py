"""ROS 2 parameter files (``ros__parameters`` YAML) for the library, the launcher and nodes.

One format everywhere: a file loadable by ``--ros-args --params-file FILE``. Sections
``/**`` (every node) and ``<node_name>`` are merged, node section last; nested maps
become dotted names (``fatigue.groups.shoulder.F``), as rclpy does.

Each core component reads its own prefix through :class:`ParamReader`, which checks
types and ranges and names the offending key in :class:`ParameterError`.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Mapping

import yaml

from ...errors import FatigueDHMError


class _Loader(yaml.SafeLoader):
    """PyYAML's SafeLoader with YAML 1.2 floats: ``1e9`` and ``1.0e9`` are numbers, as they are
    for rcl's parameter parser (PyYAML's YAML 1.1 rules read them as strings)."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
                 |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
                 |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
                 |[-+]?\.(?:inf|Inf|INF)
                 |\.(?:nan|NaN|NAN))$""", re.X),
    list("-+0123456789."))


def parse_yaml(text: str):
    """YAML text -> Python objects, with the number rules of ROS 2 parameter files."""
    return yaml.load(text, Loader=_Loader)


class ParameterError(FatigueDHMError, ValueError):
    """A parameter is missing, unknown, of the wrong type or out of range; the message names it."""


def flatten(tree: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Nested mapping -> {dotted.name: value}."""
    flat: dict[str, Any] = {}
    for key, value in tree.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            flat.update(flatten(value, name + "."))
        else:
            flat[name] = value
    return flat


def load_params(path: str | Path, node_name: str | None = None) -> dict[str, Any]:
    """Read a ``ros__parameters`` file; return the flat parameters that apply to ``node_name``.

    With ``node_name=None`` every section is merged (``/**`` first), which is what the
    in-process library uses.
    """
    path = Path(path)
    if not path.exists():
        raise ParameterError(f"parameter file {path} does not exist")
    try:
        text = path.read_text()
    except OSError as exc:   # a directory, no permission...
        raise ParameterError(f"parameter file {path} cannot be read: {exc.strerror or exc}") from exc
    try:
        doc = parse_yaml(text)
    except yaml.YAMLError as exc:
        raise ParameterError(f"parameter file {path} is not valid YAML: {exc}") from exc
    if not isinstance(doc, Mapping) or not doc:
        raise ParameterError(f"parameter file {path}: expected a map of node sections")
    merged: dict[str, Any] = {}
    sections = sorted(doc.items(), key=lambda kv: kv[0] != "/**")
    for section, body in sections:
        wanted = node_name is None or section == "/**" or section.lstrip("/") == node_name
        if not wanted:
            continue
        if not isinstance(body, Mapping) or "ros__parameters" not in body:
            raise ParameterError(f"parameter file {path}: section '{section}' has no 'ros__parameters'")
        params = body["ros__parameters"]
        if not isinstance(params, Mapping):
            raise ParameterError(f"parameter file {path}: '{section}.ros__parameters' must be a map")
        merged.update(flatten(params))
    return merged


def dump_params(flat: Mapping[str, Any], section: str = "/**") -> str:
    """Flat parameters -> ``ros__parameters`` YAML text (inverse of :func:`load_params`)."""
    tree: dict[str, Any] = {}
    for name, value in sorted(flat.items()):
        node = tree
        *parents, leaf = name.split(".")
        for part in parents:
            node = node.setdefault(part, {})
        node[leaf] = list(value) if isinstance(value, tuple) else value
    return yaml.safe_dump({section: {"ros__parameters": tree}}, sort_keys=True)


def unknown_keys(flat: Mapping[str, Any], prefix: str, known: Iterable[str]) -> list[str]:
    """Keys under ``prefix.`` whose remainder is not in ``known`` (exact or as a sub-tree)."""
    known = tuple(known)
    out = []
    for name in flat:
        if not name.startswith(prefix + "."):
            continue
        rest = name[len(prefix) + 1:]
        if not any(rest == k or rest.startswith(k + ".") for k in known):
            out.append(name)
    return out


@dataclass(frozen=True)
class ReadKey:
    """What a reader read of one key: its kind (number, integer, boolean, string, strings,
    numbers, any), default (``...`` = required), range or choices, unit and description."""

    key: str
    kind: str
    default: Any = ...
    minimum: float | None = None
    maximum: float | None = None
    exclusive_minimum: bool = False
    choices: tuple[str, ...] | None = None
    unit: str = ""
    description: str = ""


class RecordingParams(dict):
    """Flat parameters that remember, in ``reads`` ({key: ReadKey}), what every ParamReader
    over them (or over a ``copy()``) read: the one list of the keys a component takes, from
    which a ROS node declares its parameters (nodes/declared.py)."""

    def __init__(self, *args, reads: dict[str, ReadKey] | None = None, **kwargs):
        super().__init__(*args, **kwargs)
        self.reads: dict[str, ReadKey] = {} if reads is None else reads

    def copy(self) -> "RecordingParams":
        return RecordingParams(self, reads=self.reads)


class ParamReader:
    """Typed, range-checked access to the parameters under one prefix.

    >>> r = ParamReader({"fatigue.dt": 0.01}, "fatigue")
    >>> r.number("dt", 0.02, minimum=0.0)
    0.01
    """

    def __init__(self, flat: Mapping[str, Any], prefix: str):
        self.flat = flat
        self.prefix = prefix
        self.read: set[str] = set()   # names read so far: what check_no_unknown() knows

    def key(self, name: str) -> str:
        return f"{self.prefix}.{name}" if self.prefix else name

    def _note(self, name: str, kind: str, default: Any, **info: Any) -> None:
        """Tell a :class:`RecordingParams` what is read (the first reader of a key describes it)."""
        reads = getattr(self.flat, "reads", None)
        if reads is not None and self.key(name) not in reads:
            reads[self.key(name)] = ReadKey(self.key(name), kind, default, **info)

    def has(self, name: str) -> bool:
        return self.key(name) in self.flat

    def read_elsewhere(self, name: str) -> None:
        """``name`` (a key or a sub-tree) is read by other code from the flat parameters:
        known to :meth:`check_no_unknown`."""
        self.read.add(name)

    def raw(self, name: str, default: Any = ...) -> Any:
        key = self.key(name)
        self._note(name, "any", default)
        self.read.add(name)
        if key in self.flat:
            return self.flat[key]
        if default is ...:
            raise ParameterError(f"parameter '{key}' is required")
        return default

    def number(self, name: str, default: Any = ..., *, minimum: float | None = None,
               maximum: float | None = None, exclusive_minimum: bool = False, unit: str = "",
               description: str = "") -> float:
        self._note(name, "number", default, minimum=minimum, maximum=maximum,
                   exclusive_minimum=exclusive_minimum, unit=unit, description=description)
        value = self.raw(name, default)
        key = self.key(name)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise ParameterError(f"parameter '{key}' must be a finite number, got {value!r}")
        if minimum is not None and (value < minimum or (exclusive_minimum and value == minimum)):
            op = ">" if exclusive_minimum else ">="
            raise ParameterError(f"parameter '{key}' must be {op} {minimum}, got {value}")
        if maximum is not None and value > maximum:
            raise ParameterError(f"parameter '{key}' must be <= {maximum}, got {value}")
        return float(value)

    def integer(self, name: str, default: Any = ..., *, minimum: int | None = None, maximum: int | None = None,
                unit: str = "", description: str = "") -> int:
        self._note(name, "integer", default, minimum=minimum, maximum=maximum, unit=unit, description=description)
        value = self.raw(name, default)
        key = self.key(name)
        if isinstance(value, bool) or not isinstance(value, int):
            raise ParameterError(f"parameter '{key}' must be an integer, got {value!r}")
        if minimum is not None and value < minimum:
            raise ParameterError(f"parameter '{key}' must be >= {minimum}, got {value}")
        if maximum is not None and value > maximum:
            raise ParameterError(f"parameter '{key}' must be <= {maximum}, got {value}")
        return value

    def boolean(self, name: str, default: Any = ..., *, description: str = "") -> bool:
        self._note(name, "boolean", default, description=description)
        value = self.raw(name, default)
        if not isinstance(value, bool):
            raise ParameterError(f"parameter '{self.key(name)}' must be true or false, got {value!r}")
        return value

    def string(self, name: str, default: Any = ..., *, choices: Iterable[str] | None = None,
               description: str = "") -> str:
        choices = None if choices is None else tuple(choices)
        self._note(name, "string", default, choices=choices, description=description)
        value = self.raw(name, default)
        key = self.key(name)
        if not isinstance(value, str):
            raise ParameterError(f"parameter '{key}' must be a string, got {value!r}")
        if choices is not None and value not in tuple(choices):
            raise ParameterError(f"parameter '{key}' must be one of {sorted(choices)}, got {value!r}")
        return value

    def strings(self, name: str, default: Any = ...) -> list[str]:
        self._note(name, "strings", default)
        value = self.raw(name, default)
        if not isinstance(value, (list, tuple)) or not all(isinstance(v, str) for v in value):
            raise ParameterError(f"parameter '{self.key(name)}' must be a list of strings, got {value!r}")
        return list(value)

    def numbers(self, name: str, default: Any = ..., *, length: int | None = None, unit: str = "") -> list[float]:
        self._note(name, "numbers", default, unit=unit)
        value = self.raw(name, default)
        key = self.key(name)
        ok = isinstance(value, (list, tuple)) and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in value)
        if not ok:
            raise ParameterError(f"parameter '{key}' must be a list of finite numbers, got {value!r}")
        if length is not None and len(value) != length:
            raise ParameterError(f"parameter '{key}' must have {length} values, got {len(value)}")
        return [float(v) for v in value]

    def check_no_unknown(self, known: Iterable[str] | None = None) -> None:
        """Raise naming the first key under the prefix that no component reads.

        Without ``known``, the known keys are the names this reader has read so far (call
        it after the reads: the reader is the one list of its keys); ``known`` (names,
        exact or as a sub-tree) is the older form, kept for readers not converted yet.
        """
        known = sorted(self.read if known is None else known)
        bad = unknown_keys(self.flat, self.prefix, known)
        if bad:
            raise ParameterError(f"unknown parameter '{bad[0]}' (known under '{self.prefix}': "
                                 f"{', '.join(_abbreviated(known))})")


DT_DEFAULT = 0.01
"""s, the default control period ``sim.dt``."""


def sim_dt(sim: ParamReader) -> float:
    """``sim.dt``, the control period in s, read and validated here only (1e-4 to 0.1 s)
    from the reader of the ``sim`` prefix (the scenario's and every node's)."""
    if sim.prefix != "sim":
        raise ValueError(f"sim_dt reads the 'sim' prefix, not '{sim.prefix}'")
    return sim.number("dt", DT_DEFAULT, minimum=1e-4, maximum=0.1, unit="s",
                      description="control period: one physics step of the loop")


def _abbreviated(known: Iterable[str]) -> list[str]:
    """Known names for a message: a family of more than 3 (``scale_of.<36 coordinates>``) as ``scale_of.*``."""
    families: dict[str, list[str]] = {}
    for k in known:
        families.setdefault(k.split(".", 1)[0] if "." in k else k, []).append(k)
    out: list[str] = []
    for head, ks in families.items():
        out += [f"{head}.*"] if len(ks) > 3 else ks
    return out
