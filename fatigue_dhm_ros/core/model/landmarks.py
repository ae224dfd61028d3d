"""The operator's own landmarks: joint centres, heights and lengths, for task targets.

A task file places its targets relative to these (``task.<phase>.<hand>.origin``, with
offsets in metres and in arm lengths, core/control/task_plan.py), so one file fits every operator
built by core/model/human.py (any stature, mass, sex or ANSUR II preset). Public API, used by the
task language and by the population tools:

- :func:`landmarks` ``(human) -> Landmarks``: every landmark of one operator;
- ``Landmarks.point(name)`` -> (3,) world position, m; ``Landmarks.length(name)`` -> m;
- :data:`POINTS` and :data:`LENGTHS`: the names, with what each one is.

All landmarks are taken in the anatomical reference posture of the model: standing upright,
arms hanging, palms facing the thighs (every coordinate 0), feet on the floor with the mean
of the sole corners at the world origin (``HumanModel.standing_configuration({})``); world
frame x forward, y left, z up. They do not move with the operator during a run: a target at
"shoulder height" is the standing shoulder height of this operator, as a workstation
designer would measure it. Points are joint centres of the model (de Leva 1996 landmarks,
scaled to the stature, core/model/human.py), so "shoulder" is the glenohumeral centre, not the
acromion: ANSUR's acromial height is some 3-4 cm higher.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from . import names

_JOINT_POINTS = {
    # landmark (per side): (joint whose origin it is, description)
    "shoulder": ("arm_flex", "glenohumeral joint centre"),
    "sternoclavicular": ("sc_elevation", "sternoclavicular joint centre"),
    "elbow": ("elbow_flex", "elbow joint centre"),
    "wrist": ("wrist_flex", "wrist joint centre"),
    "hip": ("hip_flexion", "hip joint centre"),
    "knee": ("knee_angle", "knee joint centre"),
    "ankle": ("ankle_angle", "ankle joint centre"),
}
_FRAME_POINTS = {
    "grip": ("grip", "grip point in the palm (hand centre of mass)"),
    "fingertip": ("fingertip", "tip of the index finger (wrist + hand length)"),
    "sole": ("sole", "sole frame origin, on the floor below the ankle"),
}

POINTS: dict[str, str] = {}
"""Point landmark name -> what it is. Per-side names end in ``_r`` / ``_l``."""
for _side in names.SIDES:
    for _name, (_j, _what) in {**_JOINT_POINTS, **_FRAME_POINTS}.items():
        POINTS[f"{_name}_{_side}"] = f"{_what}, {'right' if _side == 'r' else 'left'}"
POINTS.update({
    "head": "head and neck centre of mass",
    "com": "whole-body centre of mass",
    "feet": "mid-point between the feet on the floor (the world origin)",
    "world": "the world origin (targets in world coordinates)",
})

LENGTHS: dict[str, str] = {}
"""Length landmark name -> what it is (m)."""
for _side in names.SIDES:
    _s = "right" if _side == "r" else "left"
    LENGTHS.update({
        f"arm_length_{_side}": f"{_s} shoulder centre to index fingertip, arm straight",
        f"upper_arm_length_{_side}": f"{_s} shoulder to elbow centre",
        f"forearm_length_{_side}": f"{_s} elbow to wrist centre",
        f"hand_length_{_side}": f"{_s} wrist centre to index fingertip",
        f"clavicle_length_{_side}": f"{_s} sternoclavicular to shoulder centre",
    })
for _name in ("shoulder", "elbow", "wrist", "hip", "knee", "fingertip", "grip"):
    LENGTHS[f"{_name}_height"] = f"height of the {_name} landmark above the floor (mean of both sides)"
LENGTHS["stature"] = "stature of the operator"


@dataclass(frozen=True)
class Landmarks:
    """Landmarks of one operator (see the module doc): ``points`` name -> (3,), ``lengths`` name -> m."""

    points: dict
    lengths: dict

    def point(self, name: str) -> np.ndarray:
        """World position (m) of a point landmark; KeyError naming the known ones."""
        if name not in self.points:
            raise KeyError(f"unknown landmark '{name}' (points: {', '.join(sorted(self.points))})")
        return self.points[name].copy()

    def length(self, name: str) -> float:
        """A length landmark (m); KeyError naming the known ones."""
        if name not in self.lengths:
            raise KeyError(f"unknown length '{name}' (lengths: {', '.join(sorted(self.lengths))})")
        return self.lengths[name]


def landmarks(human) -> Landmarks:
    """Every landmark of ``human`` (a core.human.HumanModel) in the reference posture."""
    model = human.model
    data = model.createData()
    q = human.standing_configuration({})
    pin.framesForwardKinematics(model, data, q)
    pts: dict[str, np.ndarray] = {}
    for side in names.SIDES:
        for name, (joint, _) in _JOINT_POINTS.items():
            pts[f"{name}_{side}"] = np.array(data.oMi[model.getJointId(f"{joint}_{side}")].translation)
        for name, (frame, _) in _FRAME_POINTS.items():
            pts[f"{name}_{side}"] = np.array(data.oMf[model.getFrameId(f"{frame}_{side}")].translation)
    pts["head"] = np.array(data.oMf[model.getFrameId(names.HEAD_FRAME)].translation)
    pts["com"] = np.array(pin.centerOfMass(model, data, q, False))
    pts["feet"] = 0.5 * (pts["sole_r"] + pts["sole_l"])
    pts["world"] = np.zeros(3)
    for p in pts.values():
        p.flags.writeable = False
    lengths: dict[str, float] = {"stature": float(human.stature)}

    def dist(a, b):
        return float(np.linalg.norm(pts[a] - pts[b]))

    for s in names.SIDES:
        lengths[f"upper_arm_length_{s}"] = dist(f"shoulder_{s}", f"elbow_{s}")
        lengths[f"forearm_length_{s}"] = dist(f"elbow_{s}", f"wrist_{s}")
        lengths[f"hand_length_{s}"] = dist(f"wrist_{s}", f"fingertip_{s}")
        lengths[f"arm_length_{s}"] = dist(f"shoulder_{s}", f"fingertip_{s}")
        lengths[f"clavicle_length_{s}"] = dist(f"sternoclavicular_{s}", f"shoulder_{s}")
    for name in ("shoulder", "elbow", "wrist", "hip", "knee", "fingertip", "grip"):
        lengths[f"{name}_height"] = float(0.5 * (pts[f"{name}_r"][2] + pts[f"{name}_l"][2]))
    return Landmarks(pts, lengths)


def side_of(name: str) -> str | None:
    """'r' / 'l' for a per-side name (``shoulder_r``, ``grip_l``, ``hand_r``), else None."""
    return name[-1] if name[-2:] in ("_r", "_l") else None
