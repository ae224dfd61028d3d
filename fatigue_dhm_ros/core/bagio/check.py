"""Check a recorded bag against the topic and bag contract (docs/reference/contract.md).

``check_bag(path, strict=False, namespace=None) -> BagCheck`` reads the bag with rosbags
(:func:`.bag.open_bag`), deserializes every message of a contract topic with rosbags'
Jazzy typestore (not with this project's CDR templates, so a writer's bug is not read
back by the same code) and validates it with the decoders of ``messages.validation``
(labels, sizes, row-major strides, ``data_offset`` = 2, a finite sim time and integer step
in ``data[0:2]``, finite values, maxima >= 0, compartments in [0, 1] summing to 1, joint
names in the contract order). On top of the single messages it checks:

- every required topic is there with its type; optional and viewer topics have their
  type where present;
- per topic, stamps on the ``sim.dt`` grid, the bag time of each message equal to its
  sim time, the step index equal to ``round(t / dt)``, no step recorded twice and none
  going backwards; one step index per sim time across topics;
- the custom metadata: ``params`` a ``ros__parameters`` document, ``joint``/``contact``/
  ``task``/``body`` lists of names whose lengths are the sizes of those axes;
- ``strict``: the metadata keys above are present, every topic but /clock holds exactly the
  steps of /dhm/joint_states, and those are 0, 1, ..., N-1.

``namespace``: the run's topics live under /NS/ (and /clock under /NS/clock, as
``core.namespace.graph_name`` moves them); None takes the bag's ``namespace`` metadata,
else ``dhm``. An unreadable bag raises :class:`.bag.BagError`; contract violations are
collected in :attr:`BagCheck.problems`, the first of each topic with the count of the
others, so one broken field does not bury the rest.

Hand-written rather than taken from a library: no published checker knows this project's
layouts; the parts that exist elsewhere (bag reading, CDR) are rosbags'.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ... import messages
from ...messages.contract import EXTERNAL_WRENCH_OF, FOOT_WRENCH, VIEWER_TOPICS
from ...messages.types import typestore
from ..config.namespace import NAMESPACE, contract_name
from ..config.params import ParameterError, ParamReader, sim_dt
from ..model import names
from .bag import open_bag
from .rundata import RunDataError, parse_metadata

AXIS_METADATA = {"joint": names.COORDINATES, "contact": names.CONTACTS, "task": None, "body": None}
"""Custom metadata keys naming the order of an array axis -> the contract's fixed order (None:
fixed per run). Each is the axis label of the same name."""
REQUIRED_METADATA = ("params",) + tuple(AXIS_METADATA)
"""Custom metadata keys (without the ``fatigue_dhm.`` prefix) every run's bag carries; ``--strict`` requires them."""
_EXTERNAL_WRENCH_PREFIX = EXTERNAL_WRENCH_OF.split("{", 1)[0]


@dataclass
class TopicCount:
    """A contract topic as the bag has it: its recorded name, type and message count."""

    recorded_as: str
    msgtype: str
    count: int = 0


@dataclass
class BagCheck:
    """The verdict on one bag: ``problems`` empty means the contract holds."""

    path: str
    namespace: str
    strict: bool
    steps: int = 0
    topics: dict[str, TopicCount] = field(default_factory=dict)
    """contract topic -> how the bag has it (required and present optional topics)."""
    problems: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.problems

    def as_dict(self) -> dict[str, Any]:
        """What ``fatigue-dhm bag check --json`` prints."""
        return {"bag": self.path, "namespace": self.namespace, "strict": self.strict, "ok": self.ok,
                "steps": self.steps, "problems": list(self.problems),
                "topics": {t: {"recorded_as": c.recorded_as, "type": c.msgtype, "count": c.count}
                           for t, c in self.topics.items()}}

    def text(self) -> str:
        """One line per topic with its message count, then the verdict."""
        lines = [f"{topic:28s} {c.count:8d}" for topic, c in self.topics.items()]
        if self.problems:
            lines.append("contract broken:")
            lines += [f"  - {p}" for p in self.problems]
        else:
            lines.append(f"contract holds: {len(self.topics)} topics, {self.steps} steps")
        return "\n".join(lines)


class _TopicProblems:
    """The first problem of each topic and how many more messages of it were wrong."""

    def __init__(self):
        self.first: dict[str, str] = {}
        self.more: dict[str, int] = {}

    def add(self, topic: str, text: str) -> None:
        if topic in self.first:
            self.more[topic] = self.more.get(topic, 0) + 1
        else:
            self.first[topic] = text

    def lines(self) -> list[str]:
        return [text + (f" (and {self.more[t]} more problems on {t})" if self.more.get(t) else "")
                for t, text in self.first.items()]


def viewer_type(topic: str) -> str | None:
    """The type of a viewer topic of the contract (contract name), None for any other name."""
    if topic in VIEWER_TOPICS:
        return VIEWER_TOPICS[topic]
    if topic.startswith(_EXTERNAL_WRENCH_PREFIX) and topic not in FOOT_WRENCH.values():
        return messages.WRENCH_STAMPED_TYPE
    return None


def check_metadata(meta: dict, strict: bool, problems: list[str]) -> tuple[dict, dict[str, int]]:
    """(flat params, {axis label: size}) of the bag's custom metadata; what is wrong goes to ``problems``."""
    if strict:
        missing = [k for k in REQUIRED_METADATA if k not in meta]
        if missing:
            problems.append(f"custom metadata: missing {', '.join('fatigue_dhm.' + k for k in missing)}")
    try:
        parsed = parse_metadata(meta)
    except RunDataError as exc:
        problems.append(f"custom metadata: {exc}")
        return {}, {}
    sizes = {}
    for key, fixed in AXIS_METADATA.items():
        order = parsed[key]
        if order is None:
            continue
        if fixed is not None and order != tuple(fixed):
            problems.append(f"custom metadata '{key}': {list(order)}, the contract's order is {list(fixed)}")
        sizes[key] = len(order)
    if isinstance(meta.get("unit"), list):     # the unit order of the optional /dhm/fatigue_units
        sizes["unit"] = len(meta["unit"])
    return parsed["params"], sizes


def run_dt(params: dict, problems: list[str]) -> float | None:
    """``sim.dt`` of the recorded parameters; None when the bag has none (steps then come from the arrays)."""
    if not any(k.startswith("sim.") for k in params):
        return None
    try:
        return sim_dt(ParamReader(params, "sim"))
    except ParameterError as exc:
        problems.append(f"custom metadata 'params': {exc}")
        return None


class _Stamps:
    """Per topic: the step of each sim time seen, checked for order, duplicates and the dt grid."""

    def __init__(self, dt: float | None):
        self.dt = dt
        self.last_ns: dict[str, int] = {}
        self.steps: dict[str, list[int]] = {}
        self.step_at_ns: dict[int, int] = {}

    def add(self, topic: str, t: float, step: int | None, bag_ns: int) -> str | None:
        """Record one message (sim time ``t`` s, its step if it carries one); a problem text or None."""
        t_ns = messages.time_to_ns(t)
        if self.dt is not None:
            try:
                on_grid = messages.step_of(t, self.dt, topic)
            except messages.MessageError as exc:
                return str(exc)
            if step is not None and step != on_grid:
                return f"{topic}: step data[1] = {step} at sim time {t!r} s, expected {on_grid} (t / dt)"
            step = on_grid
        if bag_ns != t_ns:
            return f"{topic}: bag time {bag_ns} ns, message stamp {t_ns} ns (bag time is sim time)"
        last = self.last_ns.get(topic)
        if last is not None and (t_ns < last or (t_ns == last and topic != messages.CLOCK)):
            what = "recorded twice" if t_ns == last else "recorded after a later one (stamps go backwards)"
            return f"{topic}: sim time {t!r} s" + (f" (step {step})" if step is not None else "") + f" {what}"
        self.last_ns[topic] = t_ns
        if step is not None and topic != messages.CLOCK:
            prev = self.step_at_ns.setdefault(t_ns, step)
            if prev != step:
                return f"{topic}: sim time {t!r} s carries step {step}, other topics step {prev}"
            self.steps.setdefault(topic, []).append(step)
        return None


def _decode(topic: str, msg, sizes: dict[str, int], shapes: dict[str, tuple]) -> tuple[float, int | None]:
    """(sim time, step or None) of one contract message; MessageError naming what is wrong."""
    spec = messages.SPECS[topic]
    if spec.msgtype == messages.CLOCK_TYPE:
        return messages.decode_clock(msg, topic), None
    if spec.msgtype == messages.JOINT_STATE_TYPE:
        return messages.decode_joint_state(topic, msg, names.COORDINATES, messages.required_fields(topic)).time, None
    shape = shapes.get(topic) or tuple(sizes.get(label) for label in spec.labels)
    st = messages.decode_array(topic, msg, shape)
    shapes.setdefault(topic, st.array.shape)
    return st.time, st.step


def check_bag(path: str | Path, strict: bool = False, namespace: str | None = None) -> BagCheck:
    """The contract check of the bag at ``path`` (see module doc); BagError if it cannot be read."""
    with open_bag(path) as bag:
        recorded_ns = bag.metadata.get("namespace")     # written by a recorder under a namespace other than dhm
        ns = "/" + str(namespace if namespace is not None else recorded_ns or NAMESPACE).strip("/")
        out = BagCheck(str(path), ns, strict)
        if recorded_ns is not None and ns != "/" + str(recorded_ns).strip("/"):
            out.problems.append(f"custom metadata 'namespace': {recorded_ns}, checked as {ns} (--namespace)")
        params, sizes = check_metadata(dict(bag.metadata), strict, out.problems)
        dt = run_dt(params, out.problems)
        conns = {}
        for c in bag.connections:
            conns.setdefault(contract_name(c.topic, ns), c)
        for topic, c in conns.items():
            want = messages.SPECS[topic].msgtype if topic in messages.SPECS else viewer_type(topic)
            if want is not None and c.msgtype != want:
                out.problems.append(f"{topic}: type {c.msgtype}, expected {want}")
        for topic, spec in messages.SPECS.items():
            if topic in conns:
                out.topics[topic] = TopicCount(conns[topic].topic, conns[topic].msgtype)
            elif not spec.optional:
                out.problems.append(f"{topic}: missing" + (f" (looked for it under {ns})" if ns != f"/{NAMESPACE}"
                                                           else ""))
        checked = {t for t, c in out.topics.items() if c.msgtype == messages.SPECS[t].msgtype}
        _check_messages(bag, checked, sizes, dt, out)
        if out.steps:
            out.problems += [f"{t}: recorded, but holds no message" for t, c in out.topics.items()
                             if c.count == 0 and not messages.SPECS[t].optional]
    return out


def _check_messages(bag, checked: set[str], sizes: dict[str, int], dt: float | None, out: BagCheck) -> None:
    """Decode every message of the ``checked`` topics, then the per-step rules (see module doc)."""
    ts = typestore()
    stamps, bad, shapes = _Stamps(dt), _TopicProblems(), {}
    recorded = {c.recorded_as: t for t, c in out.topics.items() if t in checked}
    for name, msgtype, bag_ns, raw in bag.raw_messages():
        topic = recorded.get(name)
        if topic is None:
            continue
        out.topics[topic].count += 1
        try:
            msg = ts.deserialize_cdr(raw, msgtype)
        except Exception as exc:  # noqa: BLE001 - rosbags' deserializer: any failure is a malformed message
            bad.add(topic, f"{topic}: message at bag time {bag_ns / 1e9:g} s cannot be deserialized as {msgtype} "
                           f"({exc})")
            continue
        try:
            t, step = _decode(topic, msg, sizes, shapes)
        except messages.MessageError as exc:
            bad.add(topic, f"{exc} (message at bag time {bag_ns / 1e9:g} s)")
            continue
        problem = stamps.add(topic, t, step, bag_ns)
        if problem:
            bad.add(topic, problem)
    out.problems += bad.lines()
    steps = stamps.steps.get(messages.JOINT_STATES, [])
    out.steps = len(steps) if dt is not None else out.topics.get(messages.JOINT_STATES, TopicCount("", "")).count
    if out.strict:
        _check_one_per_step(stamps, steps, dt, out)


def _check_one_per_step(stamps: _Stamps, steps: list[int], dt: float | None, out: BagCheck) -> None:
    """``strict``: every topic but /clock holds the steps of /dhm/joint_states, which are 0 .. N-1."""
    if dt is not None and steps != list(range(len(steps))):
        first = next(i for i, k in enumerate(steps) if k != i)
        out.problems.append(f"{messages.JOINT_STATES}: steps are not 0 .. {len(steps) - 1}: step {first} "
                            f"is missing")
    for topic, c in out.topics.items():
        if topic in (messages.CLOCK, messages.JOINT_STATES):
            continue
        have = stamps.steps.get(topic, []) if dt is not None else None
        if c.count == out.steps and (have is None or have == steps):
            continue
        text = f"{topic}: {c.count} messages for {out.steps} steps"
        if have is not None:
            missing, extra = sorted(set(steps) - set(have)), sorted(set(have) - set(steps))
            text += (f" (first step missing: {missing[0]})" if missing else
                     f" (first step not on {messages.JOINT_STATES}: {extra[0]})" if extra else "")
        out.problems.append(text)
