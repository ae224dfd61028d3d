"""What RViz and Foxglove draw for one state, from the contract arrays alone.

A :class:`Scene` maps the published state of step k (coordinates, base_state, contact and
external wrenches, task errors) to plain geometry: the /tf transforms (core/viz/tf.py), the
foot and external wrenches in their own frames (for geometry_msgs/WrenchStamped), the
task targets (position − task error, the error being current − target in world axes),
the recent path of each task point, the support polygon (convex hull of the sole corners
of the feet bearing weight) and the centre of pressure of the total ground reaction.
The messages module turns this into ROS messages; nothing here imports rclpy.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..config.params import ParamReader
from ..model import names
from ..model.state import pinocchio_state
from .tf import TfTree


@dataclass(frozen=True)
class VizConfig:
    """``viz.*``: whether runs publish and record the viewer topics, and how often.

    ``enabled`` (default true); ``decimation``: /tf, markers and wrenches every N-th step
    (default 10: 10 Hz at dt = 0.01 s, enough to watch a posture drift over minutes, a tenth
    of the per-step cost); ``path_length``: states kept in each task path marker; ``nice``:
    the CPU niceness (nice(2), 0-19) the viewer_node process gives itself, so that on a busy
    machine it takes only the CPU the lock-step loop leaves (default 10); ``wait_for_viewers``:
    live viewers (RViz, Foxglove, a test's watcher) the /tf and /dhm/markers publishers wait
    for, on top of the recorder, before the graph is connected, so those viewers see the run
    from step 0 (default 0: viewers may come any time).
    """

    enabled: bool = True
    decimation: int = 10
    path_length: int = 200
    nice: int = 10
    wait_for_viewers: int = 0

    @classmethod
    def from_params(cls, flat) -> "VizConfig":

        r = ParamReader(flat, "viz")
        r.check_no_unknown(("enabled", "decimation", "path_length", "nice", "wait_for_viewers"))
        return cls(enabled=r.boolean("enabled", cls.enabled,
                                     description="publish and record the viewer topics (/tf, markers, wrenches)"),
                   decimation=int(r.integer("decimation", cls.decimation, minimum=1, unit="steps",
                                            description="viewer topics every N-th physics step")),
                   path_length=int(r.integer("path_length", cls.path_length, minimum=0, unit="states",
                                             description="states kept in each task path marker")),
                   nice=int(r.integer("nice", cls.nice, minimum=0, maximum=19,
                                      description="CPU niceness of the viewer_node process (nice(2))")),
                   wait_for_viewers=int(r.integer(
                       "wait_for_viewers", cls.wait_for_viewers, minimum=0, unit="subscribers",
                       description="live viewers /tf and /dhm/markers wait for (besides the recorder) before "
                                   "the run starts")))


LOADED_FOOT_N = 1.0
"""A foot bears weight (its corners join the support polygon) when its normal force exceeds this, N."""


def centre_of_pressure(wrenches: np.ndarray, points: np.ndarray) -> np.ndarray | None:
    """Centre of pressure on the ground z = 0 of wrenches (n, 6) (force, torque about the
    matching ``points`` (n, 3), world axes): the point where the summed torque has no
    horizontal component. None when the total normal force is not positive."""
    f = wrenches[:, :3]
    torque_origin = (wrenches[:, 3:] + np.cross(points, f)).sum(axis=0)
    fz = f[:, 2].sum()
    if fz <= 1e-9:
        return None
    return np.array([-torque_origin[1] / fz, torque_origin[0] / fz, 0.0])


def convex_hull_2d(points: np.ndarray) -> np.ndarray:
    """Counter-clockwise hull vertices of points (n, 2) (Andrew's monotone chain); fewer
    than three distinct points are returned as they are."""
    pts = sorted({(float(x), float(y)) for x, y in points})
    if len(pts) < 3:
        return np.array(pts).reshape(-1, 2)

    def half(seq):
        out = []
        for p in seq:
            while len(out) >= 2 and ((out[-1][0] - out[-2][0]) * (p[1] - out[-2][1])
                                     - (out[-1][1] - out[-2][1]) * (p[0] - out[-2][0])) <= 0:
                out.pop()
            out.append(p)
        return out
    lower, upper = half(pts), half(reversed(pts))
    return np.array(lower[:-1] + upper[:-1])


@dataclass
class SceneFrame:
    """Geometry of one state (world frame unless said otherwise)."""

    time: float
    tf: tuple[np.ndarray, np.ndarray]             # TfTree.moving: translations, quaternions
    foot_wrenches: np.ndarray                     # (2, 6) in each sole frame (names.CONTACTS order)
    external_wrenches: np.ndarray                 # (nb, 6) in each body frame
    external_world: np.ndarray                    # (nb, 6) world axes (as published)
    external_points: np.ndarray                   # (nb, 3) body origins
    task_points: np.ndarray                       # (nt, 3) current position of each task point
    task_targets: np.ndarray                      # (nt, 3)
    task_paths: list[np.ndarray]                  # per task (≤ path_length, 3), oldest first
    support_polygon: np.ndarray                   # (k, 3) on z = 0, counter-clockwise
    cop: np.ndarray | None                        # (3,) or None when no foot is loaded


class Scene:
    """Per-run: ``frame(q36, base13, contact (2,6), external (nb,6), task_errors (nt,3), time)``.

    ``tasks``: task names in /dhm/task_errors order, ``task_frames``: {task: frame, or
    "com" for the centre of mass}; ``bodies``: /dhm/external_wrench order; ``path_length``:
    how many past states each task path keeps.
    """

    def __init__(self, human, tasks, task_frames: dict[str, str], bodies, prefix: str = "",
                 path_length: int = 200):
        self.human = human
        self.tree = TfTree.of_human(human, prefix)
        self.tasks = list(tasks)
        self.bodies = list(bodies)
        self._task_frame = [None if task_frames[t] == "com" else human.frame_id(task_frames[t]) for t in self.tasks]
        self._sole = [human.frame_id(f"sole_{s}") for s in names.SIDES]
        self._corners = [[human.frame_id(names.corner_frame(s, c)) for c in names.FOOT_CORNERS] for s in names.SIDES]
        self._body = [human.frame_id(b) for b in self.bodies]
        self._paths = [deque(maxlen=path_length) for _ in self.tasks]
        self._data = human.model.createData()

    @classmethod
    def from_scenario(cls, scenario, task_names, bodies, prefix: str = "", path_length: int = 200) -> "Scene":
        """Task frames from the run's controller configuration (frame tasks; "com");
        ``task_names`` None: the controller's order (its frame tasks, then "com")."""
        cfg = scenario.config.controller
        if task_names is None:
            task_names = tuple(cfg.frame_tasks) + ("com",)   # LQPController.task_names
        frames = {t: c.frame for t, c in zip(cfg.frame_tasks, cfg.frame_task_configs)}
        frames["com"] = "com"
        return cls(scenario.human, task_names, frames, bodies, prefix, path_length)

    def configuration(self, q36, base) -> np.ndarray:
        """Pinocchio's q of a published state (36 coordinates, base_state)."""
        return pinocchio_state(self.human, np.asarray(q36), np.zeros(len(q36)), np.asarray(base))[0]

    def transforms(self, q36, base) -> tuple[np.ndarray, np.ndarray]:
        """/tf of a published state alone (TfTree.moving), without the rest of :meth:`frame`."""
        return self.tree.moving(self.configuration(q36, base))

    def frame(self, q36, base, contact_wrenches, external_wrench, task_errors, time: float) -> SceneFrame:
        external_wrench = np.asarray(external_wrench, float).reshape(-1, 6)
        task_errors = np.asarray(task_errors, float).reshape(-1, 3)
        if len(external_wrench) != len(self.bodies) or len(task_errors) != len(self.tasks):
            raise ValueError(f"scene: state has {len(external_wrench)} external bodies and {len(task_errors)} "
                             f"tasks, the run's parameters {len(self.bodies)} and {len(self.tasks)}")
        model, data = self.human.model, self._data
        q = self.configuration(q36, base)
        pin.framesForwardKinematics(model, data, q)
        com = None
        points = []
        for fid in self._task_frame:
            if fid is None:
                com = pin.centerOfMass(model, data, q, False) if com is None else com
                points.append(np.array(com))
            else:
                points.append(np.array(data.oMf[fid].translation))
        points = np.array(points).reshape(-1, 3)
        for path, p in zip(self._paths, points):
            path.append(p)
        contact = np.asarray(contact_wrenches, float).reshape(-1, 6)
        soles = [data.oMf[f] for f in self._sole]
        external = np.asarray(external_wrench, float).reshape(-1, 6)
        bodies = [data.oMf[f] for f in self._body]
        loaded = [fz > LOADED_FOOT_N for fz in contact[:, 2]]
        corners = np.array([data.oMf[f].translation for side, ok in zip(self._corners, loaded) if ok for f in side])
        hull = convex_hull_2d(corners[:, :2]) if len(corners) else np.zeros((0, 2))
        return SceneFrame(
            time=time, tf=self.tree.moving(q),
            foot_wrenches=np.array([_local(w, m.rotation) for w, m in zip(contact, soles)]).reshape(-1, 6),
            external_wrenches=np.array([_local(w, m.rotation) for w, m in zip(external, bodies)]).reshape(-1, 6),
            external_world=external,
            external_points=np.array([m.translation for m in bodies]).reshape(-1, 3),
            task_points=points, task_targets=points - np.asarray(task_errors, float).reshape(-1, 3),
            task_paths=[np.array(p) for p in self._paths],
            support_polygon=np.c_[hull, np.zeros(len(hull))],
            cop=centre_of_pressure(contact, np.array([m.translation for m in soles])))


def _local(wrench: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """World-axes wrench (force, torque about the frame origin) in the frame's own axes."""
    return np.r_[rotation.T @ wrench[:3], rotation.T @ wrench[3:]]
