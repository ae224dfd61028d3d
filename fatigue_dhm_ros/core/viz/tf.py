"""The transforms RViz and Foxglove draw the operator from, as robot_state_publisher
computes them from a URDF: per joint, parent link -> child link = the joint's origin,
then (revolute joints) the rotation by the coordinate's angle about the joint axis.

``/tf`` carries, for one configuration q (pinocchio layout: pelvis position, quaternion
x y z w, then the coordinates), the world -> pelvis pose and the transform of every
revolute joint; ``/tf_static`` the fixed joints (grip, fingertip, sole, corner and head
frames), constant. Only the URDF and q's layout are used, so Pinocchio's forward
kinematics is a second implementation to test against. Frame ids are the URDF link
names with an optional prefix ("NS/" under a namespace); the world frame is not
prefixed, so the operators of several namespaces share it.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

WORLD_FRAME = "world"


@dataclass(frozen=True)
class Transform:
    """parent -> child: the child frame's origin and orientation in the parent frame."""

    parent: str
    child: str
    translation: np.ndarray        # (3,) m
    rotation: np.ndarray           # (4,) quaternion x y z w


@dataclass(frozen=True)
class UrdfJoint:
    name: str
    kind: str
    parent: str
    child: str
    xyz: np.ndarray
    rpy: np.ndarray
    axis: np.ndarray


def _vec(elem, attr: str, default: str) -> np.ndarray:
    return np.array([float(x) for x in (elem.get(attr, default) if elem is not None else default).split()])


def urdf_joints(urdf: str) -> list[UrdfJoint]:
    """Every joint of a URDF text, in file order."""
    out = []
    for j in ET.fromstring(urdf).iter("joint"):
        origin, axis = j.find("origin"), j.find("axis")
        out.append(UrdfJoint(j.get("name"), j.get("type"), j.find("parent").get("link"), j.find("child").get("link"),
                             _vec(origin, "xyz", "0 0 0"), _vec(origin, "rpy", "0 0 0"),
                             _vec(axis, "xyz", "1 0 0")))
    return out


def root_link(urdf: str) -> str:
    """The link no joint has as child (the pelvis)."""
    children = {j.child for j in urdf_joints(urdf)}
    return next(link.get("name") for link in ET.fromstring(urdf).iter("link") if link.get("name") not in children)


def quat_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton products of quaternions (n, 4) in x y z w order."""
    ax, ay, az, aw = a.T
    bx, by, bz, bw = b.T
    return np.stack([aw * bx + bw * ax + ay * bz - az * by,
                     aw * by + bw * ay + az * bx - ax * bz,
                     aw * bz + bw * az + ax * by - ay * bx,
                     aw * bw - ax * bx - ay * by - az * bz], axis=1)


class TfTree:
    """Transforms of one URDF: ``moving(q)`` for /tf, ``static()`` for /tf_static.

    ``q_index``: {revolute joint name: index of its angle in q}. ``pairs``: the
    (parent, child) frame ids of the rows ``moving`` returns, world -> root first.
    """

    def __init__(self, urdf: str, q_index: dict[str, int], prefix: str = "", world_frame: str = WORLD_FRAME):
        self.prefix, self.world_frame = prefix, world_frame
        self.root = root_link(urdf)
        joints = urdf_joints(urdf)
        unknown = [j.kind for j in joints if j.kind not in ("fixed", "revolute")]
        if unknown:
            raise ValueError(f"TfTree handles fixed and revolute joints, not {sorted(set(unknown))}")
        self._fixed = [j for j in joints if j.kind == "fixed"]
        moving = [j for j in joints if j.kind == "revolute"]
        self.pairs = [(world_frame, self.frame(self.root))] + [(self.frame(j.parent), self.frame(j.child))
                                                               for j in moving]
        self._q_index = np.array([q_index[j.name] for j in moving], dtype=int)
        self._trans = np.vstack([np.zeros(3)] + [j.xyz for j in moving])
        # URDF rpy: fixed-axis roll, pitch, yaw = scipy's extrinsic "xyz"
        self._origin_quat = Rotation.from_euler("xyz", np.array([j.rpy for j in moving])).as_quat()
        self._axis = np.array([a / np.linalg.norm(a) for a in (j.axis for j in moving)])

    @classmethod
    def of_human(cls, human, prefix: str = "", world_frame: str = WORLD_FRAME) -> "TfTree":
        """The tree of a :class:`~.human.HumanModel` (its URDF and pinocchio q layout)."""
        m = human.model
        index = {m.names[j]: m.joints[j].idx_q for j in range(1, m.njoints) if m.joints[j].nq == 1}
        return cls(human.urdf, index, prefix, world_frame)

    def frame(self, link: str) -> str:
        """The frame id of a link (prefixed)."""
        return self.prefix + link

    def moving(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Translations (n, 3) and quaternions x y z w (n, 4) of :attr:`pairs` for configuration q:
        world -> root link from q[0:7] (position, quaternion x y z w), then every revolute joint."""
        q = np.asarray(q, dtype=float)
        half = q[self._q_index, None] / 2
        quat = np.empty((len(self.pairs), 4))
        quat[0] = q[3:7]
        quat[1:] = quat_multiply(self._origin_quat, np.concatenate([self._axis * np.sin(half), np.cos(half)], 1))
        trans = self._trans.copy()
        trans[0] = q[:3]
        return trans, quat

    def transforms(self, q: np.ndarray) -> list[Transform]:
        """:meth:`moving` as :class:`Transform` objects."""
        trans, quat = self.moving(q)
        return [Transform(p, c, trans[i], quat[i]) for i, (p, c) in enumerate(self.pairs)]

    def static(self) -> list[Transform]:
        """parent -> child of every fixed joint (independent of q)."""
        return [Transform(self.frame(j.parent), self.frame(j.child), j.xyz, Rotation.from_euler("xyz", j.rpy).as_quat())
                for j in self._fixed]
