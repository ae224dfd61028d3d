"""From the model's coordinates to the body-part angles RULA, REBA and EN 1005-4 define.

The mapping, with its reasons, is written down in docs/guide/ergonomics.md. In short (degrees):

- trunk: the thorax long axis against the world vertical, in the pelvis's heading frame
  (forward = pelvis x projected on the floor): flexion > 0 forward, side-bend; twist = the
  axial rotation of the thorax on the pelvis (``lumbar_rotation``, the last joint of the
  lumbar chain, so exactly the twist about the thorax axis);
- neck: the head long axis in the thorax frame (flexion > 0 forward, side-bend); twist =
  ``neck_rotation``;
- head inclination (ISO 11226): the head long axis against the world vertical, in the
  pelvis's heading frame, as the trunk;
- upper arm: the humerus axis (shoulder → elbow) in the thorax frame; elevation = its angle
  to the trunk's downward axis, signed negative (extension) when the arm points behind the
  frontal plane more than it points outward; abduction = its angle out of the trunk's
  sagittal plane (outward > 0); ``upper_arm_elevation_world`` = its angle to the world
  vertical (EN 1005-4); shoulder raise = ``sc_elevation``; rotation = ``arm_rot``;
- lower arm: ``elbow_flex``; the grip point's position in the thorax frame gives how far
  the hand is past the midline and outward of the shoulder joint centre;
- wrist: ``wrist_flex`` (flexion/extension), ``wrist_dev`` (deviation), ``pro_sup`` (twist);
- legs: the smaller foot's share of the total vertical contact force; knee flexion = the
  larger ``knee_angle``.

Orientations come from pinocchio's forward kinematics of the run's own model.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from ...model import names
from ...model.state import pinocchio_state

SIDES = names.SIDES
KEYS = (
    "trunk_flexion", "trunk_side_bend", "trunk_twist", "neck_flexion", "neck_side_bend", "neck_twist",
    "head_inclination", "foot_share_min", "knee_flexion",
    *(f"{k}_{s}" for s in SIDES for k in (
        "upper_arm_flexion", "upper_arm_elevation", "upper_arm_abduction", "upper_arm_elevation_world",
        "upper_arm_rotation", "shoulder_raise", "elbow_flexion", "hand_past_midline_m", "hand_out_of_shoulder_m",
        "wrist_flexion", "wrist_deviation", "wrist_twist")),
)
"""Every body-part quantity the scores read (angles in degrees, distances in m, shares 0-0.5)."""

_FRAMES = ("pelvis", "thorax", "head_neck", *(f"{b}_{s}" for s in SIDES for b in ("humerus", "grip")))


def _deg(x):
    return np.degrees(x)


def coordinate_angles(q36: np.ndarray) -> dict[str, np.ndarray]:
    """The body-part quantities that are one coordinate each (degrees)."""
    q = np.degrees(np.atleast_2d(np.asarray(q36, dtype=float)))
    col = {c: q[:, i] for i, c in enumerate(names.COORDINATES)}
    out = {"trunk_twist": col["lumbar_rotation"], "neck_twist": col["neck_rotation"],
           "knee_flexion": np.maximum(col["knee_angle_r"], col["knee_angle_l"])}
    for s in SIDES:
        out[f"upper_arm_rotation_{s}"] = col[f"arm_rot_{s}"]
        out[f"shoulder_raise_{s}"] = col[f"sc_elevation_{s}"]
        out[f"elbow_flexion_{s}"] = col[f"elbow_flex_{s}"]
        out[f"wrist_flexion_{s}"] = col[f"wrist_flex_{s}"]
        out[f"wrist_deviation_{s}"] = col[f"wrist_dev_{s}"]
        out[f"wrist_twist_{s}"] = col[f"pro_sup_{s}"]
    return out


def foot_share(contact_wrenches: np.ndarray | None, n: int) -> np.ndarray:
    """The smaller foot's share of the total vertical contact force (0.5 = evenly balanced);
    0.5 when no contact forces are given (a standing posture scored alone)."""
    if contact_wrenches is None:
        return np.full(n, 0.5)
    fz = np.maximum(np.asarray(contact_wrenches, dtype=float)[:, :, 2], 0.0)
    total = fz.sum(axis=1)
    share = fz.min(axis=1) / np.where(total > 0, total, 1.0)
    known = np.flatnonzero(total > 0)
    if known.size == 0:
        return np.zeros(n)
    # the steps before physics has solved a contact (the initial state) take the first solved
    # share; a foot-less step later in the run is unsupported (share 0)
    share = np.where(total > 0, share, 0.0)
    share[:known[0]] = share[known[0]]
    return share


def body_angles(human, q36: np.ndarray, base: np.ndarray | None = None,
                contact_wrenches: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """Body-part quantities (KEYS) over T steps from the 36 coordinates (T, 36) rad, the
    base state (T, 13) (None: pelvis upright at the origin) and the contact wrenches (T, 2, 6)."""

    q36 = np.atleast_2d(np.asarray(q36, dtype=float))
    n = len(q36)
    if base is None:
        base = np.zeros((n, 13))
        base[:, 6] = 1.0
    base = np.atleast_2d(np.asarray(base, dtype=float))
    model, data = human.model, human.model.createData()
    fid = {f: human.frame_id(f) for f in _FRAMES}
    R = {f: np.empty((n, 3, 3)) for f in _FRAMES}
    p = {f: np.empty((n, 3)) for f in _FRAMES}
    zeros = np.zeros(q36.shape[1])
    for k in range(n):
        qp = pinocchio_state(human, q36[k], zeros, base[k])[0]
        pin.framesForwardKinematics(model, data, qp)
        for f, i in fid.items():
            R[f][k] = data.oMf[i].rotation
            p[f][k] = data.oMf[i].translation
    out = coordinate_angles(q36)
    out["foot_share_min"] = foot_share(contact_wrenches, n)
    # trunk against the vertical, in the pelvis heading frame
    trunk = R["thorax"][:, :, 2]
    fwd = R["pelvis"][:, :, 0].copy()
    fwd[:, 2] = 0.0
    fwd /= np.maximum(np.linalg.norm(fwd, axis=1, keepdims=True), 1e-12)
    left = np.cross(np.array([0.0, 0.0, 1.0]), fwd)
    out["trunk_flexion"] = _deg(np.arctan2(np.einsum("ij,ij->i", trunk, fwd), trunk[:, 2]))
    out["trunk_side_bend"] = _deg(np.arctan2(np.einsum("ij,ij->i", trunk, left), trunk[:, 2]))
    # neck: head axis in the thorax frame
    Rt = R["thorax"]
    head = np.einsum("kji,kj->ki", Rt, R["head_neck"][:, :, 2])
    out["neck_flexion"] = _deg(np.arctan2(head[:, 0], head[:, 2]))
    out["neck_side_bend"] = _deg(np.arctan2(head[:, 1], head[:, 2]))
    # head against the vertical, in the pelvis heading frame (ISO 11226 head inclination)
    head_w = R["head_neck"][:, :, 2]
    out["head_inclination"] = _deg(np.arctan2(np.einsum("ij,ij->i", head_w, fwd), head_w[:, 2]))
    for s in SIDES:
        outward = -1.0 if s == "r" else 1.0      # y is left: the right arm's outward is −y
        u_world = -R[f"humerus_{s}"][:, :, 2]    # shoulder → elbow
        u = np.einsum("kji,kj->ki", Rt, u_world)
        elev = _deg(np.arccos(np.clip(-u[:, 2], -1.0, 1.0)))
        out_comp = outward * u[:, 1]
        behind = (u[:, 0] < 0) & (-u[:, 0] > out_comp)
        out[f"upper_arm_elevation_{s}"] = elev
        out[f"upper_arm_flexion_{s}"] = np.where(behind, -elev, elev)
        out[f"upper_arm_abduction_{s}"] = _deg(np.arcsin(np.clip(out_comp, -1.0, 1.0)))
        out[f"upper_arm_elevation_world_{s}"] = _deg(np.arccos(np.clip(-u_world[:, 2], -1.0, 1.0)))
        grip = np.einsum("kji,kj->ki", Rt, p[f"grip_{s}"] - p["thorax"])
        gh = np.einsum("kji,kj->ki", Rt, p[f"humerus_{s}"] - p["thorax"])
        out[f"hand_past_midline_m_{s}"] = -outward * grip[:, 1]
        out[f"hand_out_of_shoulder_m_{s}"] = outward * (grip[:, 1] - gh[:, 1])
    return {k: np.asarray(out[k], dtype=float) for k in KEYS}


def posture_coordinates(posture_deg: dict[str, float]) -> np.ndarray:
    """(1, 36) rad from {coordinate: degrees}; unnamed coordinates at 0. KeyError names an unknown one."""
    q = np.zeros((1, len(names.COORDINATES)))
    for c, v in posture_deg.items():
        if c not in names.COORDINATES:
            raise KeyError(c)
        q[0, names.COORDINATES.index(c)] = math.radians(v)
    return q
