"""Contact geometry of the two feet: the sole frames and the four corners of each sole.

Built once per human model from its frames (names.sole_frame, names.corner_frame); the
physics (core/simulation/physics.py) puts its unilateral point contacts at these corners and the
controller (core/control/lqp.py) its corner forces, so both see the same support.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from . import names


def frame_id(model, name: str) -> int:
    """Id of frame ``name`` of ``model``; ValueError naming it when the model has none."""
    if not model.existFrame(name):
        raise ValueError(f"the human model has no frame '{name}'")
    return model.getFrameId(name)


class SoleGeometry:
    """Sole frames (names.SIDES order) and their corners (feet r then l, names.FOOT_CORNERS
    order in each), with each corner's offset in its sole frame.

    The corners are welded to the body of their sole, so the offsets are constant; they
    are computed from the world placements at ``q`` (any configuration gives them; the
    initial one of the run is used so the numbers stay those of the previous releases)."""

    def __init__(self, model, q):
        data = model.createData()
        pin.framesForwardKinematics(model, data, np.asarray(q, dtype=float))
        self.sole_ids = [frame_id(model, names.sole_frame(s)) for s in names.SIDES]
        self.corner_ids = [frame_id(model, names.corner_frame(s, c))
                           for s in names.SIDES for c in names.FOOT_CORNERS]
        self.per_foot = len(names.FOOT_CORNERS)
        self.n_corners = len(self.corner_ids)
        self.corner_foot = np.repeat(np.arange(len(names.SIDES)), self.per_foot)
        self.corner_local = np.zeros((self.n_corners, 3))
        for i, c in enumerate(self.corner_ids):
            sole = self.sole_ids[self.corner_foot[i]]
            if model.frames[c].parentJoint != model.frames[sole].parentJoint:
                raise ValueError(f"corner frame {model.frames[c].name} is not on the body of its sole frame")
            oMs = data.oMf[sole]
            self.corner_local[i] = oMs.rotation.T @ (data.oMf[c].translation - oMs.translation)
        self.corner_local.flags.writeable = False
        self.corner_local3 = self.corner_local.reshape(len(names.SIDES), self.per_foot, 3)

    def world_offsets(self, sole_rotations: np.ndarray, out: np.ndarray) -> np.ndarray:
        """World offsets R_foot r_i of the corners from their sole origins, (feet, corners,
        3) into ``out``, from the sole rotations (feet, 3, 3): one product for both feet."""
        return np.matmul(self.corner_local3, sole_rotations.transpose(0, 2, 1), out=out)
