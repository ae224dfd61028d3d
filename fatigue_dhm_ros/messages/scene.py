"""The viewer topics (contract.VIEWER_TOPICS, optional topics of docs/reference/contract.md) as CDR bytes.

Built with the rosbags Jazzy typestore (no rclpy), so ``simulate`` writes them into its
bag and the nodes publish the same bytes: /robot_description (std_msgs/String, transient
local, once), /tf and /tf_static (tf2_msgs/TFMessage), /dhm/markers
(visualization_msgs/MarkerArray: task targets and paths, external force arrows, support
polygon, centre of pressure), /dhm/foot_wrench/{left,right} and
/dhm/external_wrench/{body} (geometry_msgs/WrenchStamped, in the foot's sole frame and
the body's frame). Topic names follow the run's namespace (``/dhm`` by default).
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

import numpy as np

from ..core.model.names import SIDES
from ..core.viz.scene import Scene, SceneFrame
from .contract import (
    EXTERNAL_WRENCH_OF,
    FOOT_WRENCH,
    MARKER_ARRAY_TYPE,
    ROBOT_DESCRIPTION,
    STRING_TYPE,
    TF_STATIC,
    TF_TYPE,
    WRENCH_STAMPED_TYPE,
    in_namespace,
)
from .contract import MARKERS as MARKERS_TOPIC
from .contract import TF as TF_TOPIC
from .types import latched_qos, typestore
from .wire import decode_cdr

STRING, TF, MARKERS, WRENCH = STRING_TYPE, TF_TYPE, MARKER_ARRAY_TYPE, WRENCH_STAMPED_TYPE
FORCE_ARROW_M_PER_N = 0.005      # external force arrows: 5 mm per N (15 N -> 7.5 cm)


@dataclass(frozen=True)
class SceneTopics:
    """Topic names of one run's viewer topics under ``namespace`` (default ``dhm``)."""

    namespace: str = "dhm"

    def name(self, topic: str) -> str:
        """A contract name (/dhm/...) under this run's namespace."""
        return in_namespace(topic, self.namespace)

    @property
    def markers(self) -> str:
        return self.name(MARKERS_TOPIC)

    def foot(self, side: str) -> str:
        return self.name(FOOT_WRENCH[side])

    def external(self, body: str) -> str:
        return self.name(EXTERNAL_WRENCH_OF.format(body=body))


def _types():
    return typestore().types


def _stamp(t_ns: int):
    T = _types()
    return T["builtin_interfaces/msg/Time"](sec=int(t_ns // 1_000_000_000), nanosec=int(t_ns % 1_000_000_000))


def _header(t_ns: int, frame: str):
    return _types()["std_msgs/msg/Header"](stamp=_stamp(t_ns), frame_id=frame)


def _vec(v):
    return _types()["geometry_msgs/msg/Vector3"](x=float(v[0]), y=float(v[1]), z=float(v[2]))


def _point(v):
    return _types()["geometry_msgs/msg/Point"](x=float(v[0]), y=float(v[1]), z=float(v[2]))


def _serialize(msg, msgtype: str) -> bytes:
    return bytes(typestore().serialize_cdr(msg, msgtype))


STAMP_SENTINEL = (0x5EC5EC51, 0x1EC5EC52)     # sec, nanosec of a template (nanosec < 1e9)


class CdrTemplate:
    """CDR bytes of a message whose strings and sequence lengths are fixed, filled per step.

    ``build(values, sec, nanosec)`` makes the rosbags message from n doubles and a stamp.
    It is serialized once with distinct sentinel doubles and the sentinel stamp; their
    byte offsets are found, and :meth:`fill` writes new doubles and stamp there: the bytes
    equal rosbags' serialization of the same message (tested), some hundred times faster.
    """

    def __init__(self, build, n: int, msgtype: str):
        sentinels = 7.0e200 * (1.0 + np.arange(n) * 1e-6)
        self._buf = bytearray(_serialize(build(sentinels, *STAMP_SENTINEL), msgtype))
        raw = bytes(self._buf)
        index = []
        for v in sentinels:
            pat = np.float64(v).tobytes()
            at = raw.find(pat)
            if at < 0 or raw.find(pat, at + 1) >= 0 or (at - 4) % 8:
                raise ValueError(f"{msgtype}: template value not found once at an aligned offset")
            index.append((at - 4) // 8)
        self._index = np.array(index, dtype=int)
        stamp = np.array(STAMP_SENTINEL, dtype="<u4").tobytes()
        self._stamps, at = [], raw.find(stamp)
        while at >= 0:
            self._stamps.append(at)
            at = raw.find(stamp, at + 1)
        self._doubles = np.ndarray(((len(raw) - 4) // 8,), dtype="<f8", buffer=self._buf, offset=4)

    def fill(self, values: np.ndarray, t_ns: int) -> bytes:
        self._doubles[self._index] = values
        stamp = np.array(divmod(int(t_ns), 1_000_000_000), dtype="<u4").tobytes()
        for at in self._stamps:
            self._buf[at:at + 8] = stamp
        return bytes(self._buf)


def string_cdr(text: str) -> bytes:
    return _serialize(_types()[STRING](data=text), STRING)


def tf_message(pairs, values: np.ndarray, sec: int, nanosec: int):
    """TFMessage of (parent, child) pairs; ``values`` (n, 7): translation, quaternion x y z w."""
    T = _types()
    ts_cls, tr_cls, q_cls = (T["geometry_msgs/msg/TransformStamped"], T["geometry_msgs/msg/Transform"],
                             T["geometry_msgs/msg/Quaternion"])
    stamp = T["builtin_interfaces/msg/Time"](sec=int(sec), nanosec=int(nanosec))
    out = []
    for (parent, child), v in zip(pairs, np.asarray(values, float).reshape(-1, 7)):
        out.append(ts_cls(header=T["std_msgs/msg/Header"](stamp=stamp, frame_id=parent), child_frame_id=child,
                          transform=tr_cls(translation=_vec(v[:3]),
                                           rotation=q_cls(x=float(v[3]), y=float(v[4]), z=float(v[5]),
                                                          w=float(v[6])))))
    return T[TF](transforms=out)


def tf_cdr(pairs, translations: np.ndarray, rotations: np.ndarray, t_ns: int) -> bytes:
    """TFMessage bytes (rosbags serializer; :class:`SceneWriter` uses a template of it)."""
    return _serialize(tf_message(pairs, np.c_[translations, rotations], *divmod(int(t_ns), 1_000_000_000)), TF)


def wrench_message(frame: str, wrench: np.ndarray, sec: int, nanosec: int):
    T = _types()
    stamp = T["builtin_interfaces/msg/Time"](sec=int(sec), nanosec=int(nanosec))
    return T[WRENCH](header=T["std_msgs/msg/Header"](stamp=stamp, frame_id=frame),
                     wrench=T["geometry_msgs/msg/Wrench"](force=_vec(wrench[:3]), torque=_vec(wrench[3:])))


def _color(r, g, b, a=1.0):
    return _types()["std_msgs/msg/ColorRGBA"](r=float(r), g=float(g), b=float(b), a=float(a))


def _marker(t_ns: int, frame: str, ns: str, ident: int, kind: int, scale, color, points=(), position=(0, 0, 0)):
    T = _types()
    M = T["visualization_msgs/msg/Marker"]
    pose = T["geometry_msgs/msg/Pose"](position=_point(position),
                                       orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0))
    empty = np.zeros(0, dtype=np.uint8)
    return M(header=_header(t_ns, frame), ns=ns, id=ident, type=kind, action=M.ADD, pose=pose, scale=_vec(scale),
             color=color, lifetime=T["builtin_interfaces/msg/Duration"](sec=0, nanosec=0), frame_locked=False,
             points=[_point(p) for p in points], colors=[], texture_resource="",
             texture=T["sensor_msgs/msg/CompressedImage"](header=_header(0, ""), format="", data=empty),
             uv_coordinates=[], text="", mesh_resource="",
             mesh_file=T["visualization_msgs/msg/MeshFile"](filename="", data=empty), mesh_use_embedded_materials=False)


POLYGON_POINTS = 9     # the hull of 8 sole corners, closed; shorter hulls repeat their last vertex


class MarkerLayout:
    """The MarkerArray of a run as a fixed-size vector of doubles (a :class:`CdrTemplate`):
    per task its target (3) and path (``path_length`` points, the oldest repeated until the
    path is full), per body the force arrow's start and tip (6), the closed support
    polygon (9 points) and the centre-of-pressure disc (position 3, diameters 2: 0 hides it)."""

    def __init__(self, tasks, bodies, path_length: int, world: str = "world"):
        self.tasks, self.bodies, self.world = list(tasks), list(bodies), world
        self.path_length = max(int(path_length), 2)
        self.size = len(self.tasks) * (3 + 3 * self.path_length) + 6 * len(self.bodies) + 3 * POLYGON_POINTS + 5

    def values(self, frame: SceneFrame) -> np.ndarray:
        out = []
        for i in range(len(self.tasks)):
            path = frame.task_paths[i][-self.path_length:] if len(frame.task_paths[i]) else frame.task_points[i:i + 1]
            pad = np.repeat(path[:1], self.path_length - len(path), axis=0)
            out += [frame.task_targets[i], pad.ravel(), path.ravel()]
        for i in range(len(self.bodies)):
            start = frame.external_points[i]
            out += [start, start + FORCE_ARROW_M_PER_N * frame.external_world[i, :3]]
        poly = frame.support_polygon[:POLYGON_POINTS - 1]
        if len(poly) == 0:
            poly = np.zeros((1, 3))
        poly = np.vstack([poly, np.repeat(poly[-1:], POLYGON_POINTS - 1 - len(poly), axis=0), poly[:1]])
        out += [poly.ravel()]
        d = 0.03 if frame.cop is not None else 0.0
        out += [frame.cop if frame.cop is not None else np.zeros(3), [d, d]]
        return np.concatenate([np.ravel(x) for x in out])

    def message(self, values: np.ndarray, sec: int, nanosec: int):
        T = _types()
        M = T["visualization_msgs/msg/Marker"]
        t_ns = int(sec) * 1_000_000_000 + int(nanosec)
        values = np.asarray(values, float)
        pos = [0]

        def take(n):
            out = values[pos[0]:pos[0] + n]
            pos[0] += n
            return out
        out = []
        target, path, force = _color(0.1, 0.8, 0.2), _color(0.2, 0.5, 1.0), _color(0.9, 0.2, 0.1)
        for i, name in enumerate(self.tasks):
            out.append(_marker(t_ns, self.world, f"target/{name}", i, M.SPHERE, (0.04, 0.04, 0.04), target,
                               position=take(3)))
            out.append(_marker(t_ns, self.world, f"path/{name}", i, M.LINE_STRIP, (0.005, 0, 0), path,
                               points=take(3 * self.path_length).reshape(-1, 3)))
        for i, body in enumerate(self.bodies):
            out.append(_marker(t_ns, self.world, f"external_force/{body}", i, M.ARROW, (0.01, 0.02, 0.03), force,
                               points=take(6).reshape(2, 3)))
        out.append(_marker(t_ns, self.world, "support_polygon", 0, M.LINE_STRIP, (0.008, 0, 0),
                           _color(1.0, 0.8, 0.1), points=take(3 * POLYGON_POINTS).reshape(-1, 3)))
        cop, (dx, dy) = take(3), take(2)
        out.append(_marker(t_ns, self.world, "centre_of_pressure", 0, M.CYLINDER, (dx, dy, 0.002),
                           _color(1.0, 0.4, 0.0), position=cop))
        return T[MARKERS](markers=out)


def markers_cdr(frame: SceneFrame, layout: MarkerLayout, t_ns: int) -> bytes:
    """MarkerArray bytes (rosbags serializer; :class:`SceneWriter` uses a template of it)."""
    return _serialize(layout.message(layout.values(frame), *divmod(int(t_ns), 1_000_000_000)), MARKERS)


class SceneWriter:
    """The viewer topics of one run, for a bag: ``initial()`` once (robot_description,
    tf_static; transient local), then ``records(step)`` per StepData (every
    ``viz.decimation``-th step, nothing when ``viz.enabled`` is false)."""

    def __init__(self, scenario, task_names, bodies, namespace: str = "dhm", prefix: str = ""):

        self.config = scenario.config.viz
        self.topics = SceneTopics(namespace)
        self.prefix = prefix
        self.scene = Scene.from_scenario(scenario, task_names, list(bodies), prefix, self.config.path_length)
        self.tasks, self.bodies = self.scene.tasks, self.scene.bodies
        self.urdf = scenario.human.urdf
        pairs = self.scene.tree.pairs
        self._tf = CdrTemplate(lambda v, sec, ns: tf_message(pairs, v, sec, ns), 7 * len(pairs), TF)
        self.layout = MarkerLayout(self.tasks, self.bodies, self.config.path_length)
        self._markers = CdrTemplate(self.layout.message, self.layout.size, MARKERS)
        frames = [(self.topics.foot(s), f"{prefix}sole_{s}") for s in SIDES]
        frames += [(self.topics.external(b), f"{prefix}{b}") for b in self.bodies]
        self._wrench_templates = [
            (topic, CdrTemplate(lambda v, sec, ns, f=f: wrench_message(f, v, sec, ns), 6, WRENCH))
            for topic, f in frames]

    @property
    def latched_topics(self) -> dict[str, str]:
        return {ROBOT_DESCRIPTION: STRING, TF_STATIC: TF}

    def initial(self) -> list[tuple[str, str, int, bytes]]:
        if not self.config.enabled:
            return []
        static = self.scene.tree.static()
        return [(ROBOT_DESCRIPTION, STRING, 0, string_cdr(self.urdf)),
                (TF_STATIC, TF, 0, tf_cdr([(s.parent, s.child) for s in static],
                                                np.array([s.translation for s in static]),
                                                np.array([s.rotation for s in static]), 0))]

    def records(self, step) -> list[tuple[str, str, int, bytes]]:
        if not self.config.enabled or step.step % self.config.decimation:
            return []
        frame = self.scene.frame(step.q, step.base, step.contact_wrenches, step.external_wrench,
                                 step.task_errors, step.time)
        t_ns = getattr(step, "t_ns", None)   # the state's own stamp, where known
        return self.frame_records(frame, int(round(float(step.time) * 1e9)) if t_ns is None else t_ns)

    def tf_records(self, step) -> list[tuple[str, str, int, bytes]]:
        """/tf alone of a StepData-like step (q, base, step, t_ns or time), every
        ``viz.decimation``-th step: what the recorder writes itself when a viewer node sends the rest."""
        if not self.config.enabled or step.step % self.config.decimation:
            return []
        t_ns = getattr(step, "t_ns", None)
        t_ns = int(round(float(step.time) * 1e9)) if t_ns is None else t_ns
        trans, quat = self.scene.transforms(step.q, step.base)
        return [(TF_TOPIC, TF, t_ns, self._tf.fill(np.c_[trans, quat].ravel(), t_ns))]

    @property
    def live_topics(self) -> dict[str, str]:
        """The per-step viewer topics other than /tf (markers, wrenches) -> type, under the
        writer's namespace: what a viewer node publishes on any machine (no tf2_msgs needed)."""
        return {self.topics.markers: MARKERS, **{topic: WRENCH for topic, _ in self._wrench_templates}}

    def expected_count(self, steps: int) -> int:
        """Messages per per-step viewer topic in a run of ``steps`` states (steps 0, N, 2N ...)."""
        if not self.config.enabled or steps <= 0:
            return 0
        return (steps + self.config.decimation - 1) // self.config.decimation

    def frame_records(self, frame: SceneFrame, t_ns: int) -> list[tuple[str, str, int, bytes]]:
        """(topic, msgtype, bag time ns, CDR) of one state's /tf, markers and wrenches."""
        recs = [(TF_TOPIC, TF, t_ns, self._tf.fill(np.c_[frame.tf[0], frame.tf[1]].ravel(), t_ns)),
                (self.topics.markers, MARKERS, t_ns, self._markers.fill(self.layout.values(frame), t_ns))]
        wrenches = np.r_[frame.foot_wrenches, frame.external_wrenches]
        for (topic, template), w in zip(self._wrench_templates, wrenches):
            recs.append((topic, WRENCH, t_ns, template.fill(w, t_ns)))
        return recs

    def register(self, writer) -> None:
        """Offer the once-published topics transient local in ``writer`` (a BagWriter)."""

        for topic, msgtype in self.latched_topics.items():
            writer.add_topic(topic, msgtype, latched_qos())


def viewer_stamp_ns(msgtype: str, raw: bytes) -> int:
    """Stamp (ns) of serialized viewer bytes, read in place: WrenchStamped's header comes
    first (offset 4, after the encapsulation), the first header of a MarkerArray's markers or
    a TFMessage's transforms follows the sequence length (offset 8). ValueError for other
    types or bytes too short."""
    offset = {WRENCH: 4, MARKERS: 8, TF: 8}.get(msgtype)
    if offset is None or len(raw) < offset + 8:
        raise ValueError(f"{msgtype}: no viewer stamp in {len(raw)} bytes")
    order = "<" if raw[1] & 1 else ">"      # the encapsulation's endianness bit
    if msgtype in (MARKERS, TF) and struct.unpack_from(order + "I", raw, 4)[0] == 0:
        raise ValueError(f"{msgtype}: an empty array has no stamp")
    sec, nsec = struct.unpack_from(order + "iI", raw, offset)
    return sec * 1_000_000_000 + nsec


class StepAssembler:
    """The recorder's view of a state: collects, for every ``decimation``-th step, the five
    topics a :class:`SceneWriter` needs from their serialized bytes, and hands back the
    step once all have arrived (messages of other steps are not decoded)."""

    NEEDED = {"/dhm/joint_states": "q", "/dhm/base_state": "base", "/dhm/contact_wrenches": "contact_wrenches",
              "/dhm/external_wrench": "external_wrench", "/dhm/task_errors": "task_errors"}

    TF_NEEDED = {"/dhm/joint_states": "q", "/dhm/base_state": "base"}
    """What /tf alone needs (:meth:`SceneWriter.tf_records`)."""

    def __init__(self, dt: float, decimation: int, namespace: str = "dhm", needed: dict[str, str] | None = None):
        self.dt_ns = int(round(dt * 1e9))
        self.decimation = decimation
        self.needed = dict(self.NEEDED if needed is None else needed)
        topics = SceneTopics(namespace)
        self._field = {topics.name(t): f for t, f in self.needed.items()}
        self._contract = {topics.name(t): t for t in self.needed}
        self._pending: dict[int, dict] = {}

    def add(self, topic: str, t_ns: int, raw: bytes):
        """A SimpleNamespace step (step, time, q, base, contact_wrenches, external_wrench,
        task_errors) when ``raw`` completes one, else None."""
        from types import SimpleNamespace


        field = self._field.get(topic)
        k = int(round(t_ns / self.dt_ns))
        if field is None or k % self.decimation:
            return None
        value = decode_cdr(self._contract[topic], raw)
        entry = self._pending.setdefault(k, {})
        entry[field] = value.position if field == "q" else value.array
        if len(entry) < len(self.needed):
            return None
        del self._pending[k]
        return SimpleNamespace(step=k, time=t_ns / 1e9, t_ns=t_ns, **entry)
