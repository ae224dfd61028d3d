"""Load a recorded run (rosbag2 bag of the contract topics) into numpy arrays.

``load_run(bag) -> RunData``: one row per physics step that has a message on every
contract topic, rows in step order, every layout validated by the decoders of
:mod:`fatigue_dhm_ros.messages` (the one module that owns layouts). Steps recorded only
partly (the tail of a run that was cut off) are left out and listed in
``RunData.incomplete_steps``.

Errors are :class:`RunDataError` and name the bag and what is missing or wrong: a path
that does not exist, a directory that is not a bag, a truncated storage file, a bag
without the contract topics (the message lists them), a topic of the wrong type, a
message that breaks its layout (topic, step and the decoder's reason).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from ... import messages
from ...errors import FatigueDHMError
from ..config.params import flatten
from ..model import names
from .bag import BagError, open_bag, params_from_metadata

TOPIC_FIELDS = {t: messages.STEP_FIELDS.get(t) for t in messages.RUN_TOPICS}
"""Contract topics a run needs -> the RunData field they fill (joint_states: q, qd, effort)."""


class RunDataError(FatigueDHMError, ValueError):
    """A bag cannot be loaded as a run; the message names the bag and what is missing."""


@dataclass
class RunData:
    """A run as arrays over T steps (rows in step order)."""

    path: Path
    times: np.ndarray                # (T,) sim time, s
    steps: np.ndarray                # (T,) step index
    coordinates: tuple[str, ...]     # 36 names, the joint axis of every array
    q: np.ndarray                    # (T, 36) rad
    qd: np.ndarray                   # (T, 36) rad/s
    effort: np.ndarray               # (T, 36) N·m applied torque that led to this state
    base: np.ndarray                 # (T, 13) names.BASE_FIELDS
    tau_des: np.ndarray              # (T, 36)
    max_torque: np.ndarray           # (T, 36, 2)
    fatigue_state: np.ndarray        # (T, 36, 2, 3)
    fatigued_max_torque: np.ndarray  # (T, 36, 2)
    tau_cmd: np.ndarray              # (T, 36)
    contact_wrenches: np.ndarray     # (T, 2, 6)
    external_wrench: np.ndarray      # (T, nb, 6)
    task_errors: np.ndarray          # (T, nt, 3)
    params: dict[str, Any] = field(default_factory=dict)   # flat scenario/model parameters
    contacts: tuple[str, ...] = names.CONTACTS
    tasks: tuple[str, ...] = ()
    bodies: tuple[str, ...] = ()
    metadata: dict[str, str] = field(default_factory=dict)  # the bag's raw custom metadata
    incomplete_steps: tuple[int, ...] = ()                  # steps missing some topic, left out

    @property
    def dt(self) -> float:
        """Median sample period, s."""
        return float(np.median(np.diff(self.times))) if len(self.times) > 1 else float("nan")

    @property
    def capacity(self) -> np.ndarray:
        """(T, 36, 2) remaining capacity 1 − MF."""
        return 1.0 - self.fatigue_state[..., 2]

    def index(self, coordinate: str) -> int:
        """Column of ``coordinate``; RunDataError naming it if unknown."""
        try:
            return self.coordinates.index(coordinate)
        except ValueError:
            raise RunDataError(f"{self.path}: no coordinate '{coordinate}'") from None

    def __len__(self) -> int:
        return len(self.times)


# --------------------------------------------------------------------------- metadata

def parse_metadata(meta: Mapping[str, Any] | None) -> dict[str, Any]:
    """This project's custom metadata (``BagReader.metadata``: prefix removed, JSON decoded)
    -> {"params": flat dict, "joint", "contact", "task", "body": tuples or None}.

    ``params`` is the ``ros__parameters`` YAML text that ``provenance.run_metadata`` writes (a
    map is accepted too and flattened). A bag without it analyses with empty params.
    """
    import yaml


    meta = dict(meta or {})
    p = meta.get("params")
    if isinstance(p, str):
        try:
            params = params_from_metadata(meta)
        except BagError as exc:
            raise RunDataError(str(exc)) from None
        except (yaml.YAMLError, AttributeError, TypeError, ValueError) as exc:  # syntax, or a wrong shape
            raise RunDataError(f"custom metadata 'params' is not a ros__parameters document: {exc}") from None
    elif isinstance(p, Mapping):
        params = flatten(p)
    else:
        params = {}
    out: dict[str, Any] = {"params": params}
    for key in ("joint", "contact", "task", "body"):
        val = meta.get(key)
        if val is not None and not (isinstance(val, (list, tuple)) and all(isinstance(v, str) for v in val)):
            raise RunDataError(f"custom metadata '{key}' must be a list of names, got {val!r}")
        out[key] = None if val is None else tuple(val)
    return out


# --------------------------------------------------------------------------- reading

def load_run(bag_path: str | Path) -> RunData:
    """Read every contract topic of ``bag_path`` into a :class:`RunData` (see module doc)."""

    path = Path(bag_path)
    try:
        bag = open_bag(path)
    except BagError as exc:
        raise RunDataError(str(exc)) from None
    try:
        topics = bag.topics
        missing = [t for t in TOPIC_FIELDS if t not in topics]
        if missing:
            raise RunDataError(f"bag {path} lacks contract topics: {', '.join(missing)}"
                               + (f" (it has {', '.join(sorted(topics))})" if topics else " (it has no topics)"))
        wrong = [f"{t} is {topics[t]}, expected {messages.TOPICS[t].msgtype}"
                 for t in TOPIC_FIELDS if topics[t] != messages.TOPICS[t].msgtype]
        if wrong:
            raise RunDataError(f"bag {path}: wrong topic types: {'; '.join(wrong)}")
        custom = dict(bag.custom_data)
        try:
            meta = parse_metadata(bag.metadata)
        except RunDataError as exc:
            raise RunDataError(f"bag {path}: {exc}") from None
        if meta["joint"] is not None and meta["joint"] != tuple(names.COORDINATES):
            raise RunDataError(f"bag {path}: metadata joint order {list(meta['joint'])} is not the "
                               f"contract's coordinate order")
        try:
            raws = bag.raw_by_topic(TOPIC_FIELDS)
        except BagError as exc:  # storage unreadable mid-way: truncated or corrupt
            raise RunDataError(str(exc)) from None
    finally:
        bag.close()
    empty = [t for t, r in raws.items() if not r]
    if empty:
        raise RunDataError(f"bag {path}: no usable messages on {', '.join(empty)}")
    try:
        columns = {t: messages.decode_columns(t, r) for t, r in raws.items()}
    except messages.MessageError as exc:
        raise RunDataError(f"bag {path}: {exc}") from None
    complete, incomplete, times, row_of = _align_steps(path, columns)

    def stack(topic, attr):
        return getattr(columns[topic], attr)[row_of[topic]]

    shapes = {t: c.array.shape[1:] for t, c in columns.items() if isinstance(c, messages.ArrayColumns)}
    nb = shapes[messages.EXTERNAL_WRENCH][0]
    nt = shapes[messages.TASK_ERRORS][0]
    for key, n in (("body", nb), ("task", nt)):
        if meta[key] is not None and len(meta[key]) != n:
            raise RunDataError(f"bag {path}: metadata lists {len(meta[key])} {key} names {list(meta[key])}, "
                               f"the arrays have {n}")
    contacts = meta["contact"] or names.CONTACTS
    if len(contacts) != shapes[messages.CONTACT_WRENCHES][0]:
        raise RunDataError(f"bag {path}: metadata lists contacts {list(contacts)}, the arrays have "
                           f"{shapes[messages.CONTACT_WRENCHES][0]}")
    return RunData(
        path=path, times=times, steps=complete,
        coordinates=tuple(names.COORDINATES),
        q=stack(messages.JOINT_STATES, "position"), qd=stack(messages.JOINT_STATES, "velocity"),
        effort=stack(messages.JOINT_STATES, "effort"),
        **{f: stack(t, "effort" if messages.SPECS[t].labels is None else "array")
           for t, f in messages.STEP_FIELDS.items()},
        params=meta["params"], contacts=tuple(contacts),
        tasks=meta["task"] or tuple(f"task{i}" for i in range(nt)),
        bodies=meta["body"] or tuple(f"body{i}" for i in range(nb)),
        metadata={str(k): v for k, v in custom.items()}, incomplete_steps=incomplete,
    )



def _align_steps(path: Path, columns: Mapping[str, Any]):
    """(complete steps, incomplete steps, their times, {topic: row of each complete step}).

    The array topics carry their step (data[1]) beside the stamp; every stamp must carry one
    step on every topic. JointState topics carry no step: their stamp is mapped onto the
    steps of the array topics or (a stamp no array has: an incomplete step) onto the dt grid
    those steps define."""
    arrays = {t: c for t, c in columns.items() if isinstance(c, messages.ArrayColumns)}
    ns_of = {t: _ns(c.times) for t, c in columns.items()}
    step_of: dict[str, np.ndarray] = {}
    for topic, c in arrays.items():
        _no_duplicates(path, topic, c.steps)
        step_of[topic] = c.steps
    pairs = _unique_pairs(np.concatenate([ns_of[t] for t in arrays]), np.concatenate([step_of[t] for t in arrays]))
    clash = np.flatnonzero(np.diff(pairs[:, 0]) == 0)
    if len(clash):
        ns, a, b = pairs[clash[0], 0], pairs[clash[0], 1], pairs[clash[0] + 1, 1]
        topic = next(t for t in arrays if ((ns_of[t] == ns) & (step_of[t] == b)).any())
        raise RunDataError(f"bag {path}: {topic}: sim time {ns * 1e-9} s carries step {b}, other topics step {a}")
    grid = pairs[pairs[:, 1] > 0]
    dt = float(np.median(grid[:, 0] / grid[:, 1])) * 1e-9 if len(grid) else None
    for topic in columns:
        if topic in arrays:
            continue
        pos = np.searchsorted(pairs[:, 0], ns_of[topic])
        known = pos < len(pairs)
        known[known] = pairs[pos[known], 0] == ns_of[topic][known]
        steps = np.full(len(pos), -1, dtype=np.int64)
        steps[known] = pairs[pos[known], 1]
        for i in np.flatnonzero(~known):
            if dt is None:
                continue
            try:
                steps[i] = messages.step_of(ns_of[topic][i] * 1e-9, dt, topic)
            except messages.MessageError as exc:
                raise RunDataError(f"bag {path}: {exc}") from None
        keep = steps >= 0
        _no_duplicates(path, topic, steps[keep])
        step_of[topic] = steps
    present = [np.unique(s[s >= 0]) for s in step_of.values()]
    complete = present[0]
    for s in present[1:]:
        complete = np.intersect1d(complete, s, assume_unique=True)
    if not len(complete):
        raise RunDataError(f"bag {path}: no step has a message on every contract topic")
    everything = np.unique(np.concatenate(present))
    incomplete = tuple(int(s) for s in np.setdiff1d(everything, complete, assume_unique=True))
    row_of = {}
    for topic, s in step_of.items():
        order = np.argsort(s, kind="stable")
        row_of[topic] = order[np.searchsorted(s[order], complete)]
    first = next(iter(arrays))
    times = ns_of[first][row_of[first]] * 1e-9
    return complete.astype(int), incomplete, times, row_of


def _unique_pairs(ns: np.ndarray, steps: np.ndarray) -> np.ndarray:
    """The distinct (ns, step) rows, sorted by ns then step (np.unique(axis=0) without its
    structured-array sort, 100x slower here)."""
    order = np.lexsort((steps, ns))
    ns, steps = ns[order], steps[order]
    keep = np.r_[True, (np.diff(ns) != 0) | (np.diff(steps) != 0)]
    return np.c_[ns[keep], steps[keep]]


def _ns(times: np.ndarray) -> np.ndarray:
    """Sim times (s) -> integer ns as messages.time_to_ns rounds them."""
    return np.rint(times * 1e9).astype(np.int64)


def _no_duplicates(path: Path, topic: str, steps: np.ndarray) -> None:
    values, counts = np.unique(steps, return_counts=True)
    if (counts > 1).any():
        raise RunDataError(f"bag {path}: {topic}: two messages for step {int(values[counts > 1][0])}")

