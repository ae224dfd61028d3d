"""The operator as a stick figure: world positions of the model's joint frames (forward kinematics).

:func:`segments` gives, for one posture (36 coordinates and the base pose), the line
segments of the kinematic tree of the URDF model that core/model/human.py builds: from each
joint's parent joint to the joint (pinocchio ``forwardKinematics``, ``oMi``), and from the
last joint of a chain to the extremity frames (head, fingertips, toes and heels), so the
figure ends where the body does. :func:`posture_samples` picks the samples the report
compares: a task run's first and last complete cycles at the same moment (the end of the
cycle's first phase: the reach, where the stop criterion measures the miss), else the
first and last samples.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from .indicators import pinocchio_configuration
from .task_analysis import segment_cycles

EXTREMITIES = ("head", "fingertip_l", "fingertip_r", "sole_l_toe_med", "sole_r_toe_med", "sole_l_heel_med",
               "sole_r_heel_med")
"""Body frames the chains end at (when the model has them)."""


def segments(human, q36: np.ndarray, base: np.ndarray) -> np.ndarray:
    """(S, 2, 3) world-frame end points of the figure's segments, m (zero-length ones dropped:
    the joints of one anatomical joint share an origin)."""
    import pinocchio as pin

    model = human.model
    data = model.createData()
    q = pinocchio_configuration(human, np.asarray(q36, dtype=float), np.asarray(base, dtype=float))
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)
    out = []
    for j in range(2, model.njoints):            # 0: universe, 1: the floating pelvis
        out.append((data.oMi[model.parents[j]].translation, data.oMi[j].translation))
    for name in EXTREMITIES:
        if model.existFrame(name):
            f = model.frames[model.getFrameId(name)]
            parent = getattr(f, "parentJoint", None)
            parent = f.parent if parent is None else parent
            out.append((data.oMi[parent].translation, data.oMf[model.getFrameId(name)].translation))
    seg = np.array(out, dtype=float)
    keep = np.linalg.norm(seg[:, 1] - seg[:, 0], axis=1) > 1e-6
    return seg[keep]


def posture_samples(times: np.ndarray, task_state: np.ndarray | None) -> tuple[int, int, str]:
    """(nominal index, fatigued index, what they are) of a run's stored samples."""

    if task_state is not None and len(times) > 1:
        cycles = [c for c in segment_cycles(times, task_state) if c["complete"]]
        if len(cycles) >= 2:
            first, last = cycles[0], cycles[-1]
            return (first["phases"][0]["i1"] - 1, last["phases"][0]["i1"] - 1,
                    f"end of the first phase of cycle {first['cycle']} (nominal) and of cycle {last['cycle']} "
                    "(fatigued, the last complete cycle)")
    return 0, len(times) - 1, "first sample (nominal) and last sample (fatigued)"


def figure_pair(human, q: Sequence[np.ndarray], base: Sequence[np.ndarray], nominal: int,
                fatigued: int) -> tuple[np.ndarray, np.ndarray]:
    """The segments of the nominal and the fatigued posture."""
    return segments(human, q[nominal], base[nominal]), segments(human, q[fatigued], base[fatigued])
