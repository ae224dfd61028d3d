"""A partial frame task: the position of a frame origin along some world axes only.

"The elbow stays at shoulder height" (Fuller et al. 2009's pointing protocol, #11) fixes
one coordinate of the elbow, its height, and leaves where the elbow is in the horizontal
plane to the rest of the task: a full position target would also prescribe the other two
coordinates and fight the fingertip task. :class:`FrameAxesTask` is that constraint as a
cost (pink / TSID style: the task computes its own error and Jacobian, core/control/tasks.py):
the rows ``S J`` of the frame's world Jacobian selected by the axes ``S`` and the PD law of
:class:`~fatigue_dhm_ros.core.control.tasks.FramePositionTask` on the selected components,

    cost  w ‖S (J q̈ + J̇ q̇ − a*)‖²,   a* = a_ref − kp (x − x_ref) − kd (ẋ − v_ref).

Configured as a frame task with ``controller.tasks.<name>.axes`` (e.g. ``[z]``); the
reference (``set_reference``, core/runtime/task_control.py) is a full point, whose other components
are ignored.

With ``relative_to`` (``controller.tasks.<name>.relative_to``, a frame such as ``thorax``) the
reference moves with that frame: the target is ``x_ref + (p_rel − p_rel0)`` (p_rel0: where the
frame was when the task was built) and the rows are ``S (J − J_rel)``, ``S (J̇q̇ − J̇_rel q̇)``.
"The elbow at shoulder height" is then a height relative to the trunk: leaning or rolling the
whole body does not serve it (a world height can be served by rolling the body onto the other
foot, which in a fatigued run tips the operator over, docs/guide/tasks.md), raising the shoulder girdle does.

``compute_error`` keeps the (3,) layout of /dhm/task_errors: the unselected
components are 0, so a bag's task error is the height error alone.
"""

from __future__ import annotations

import math

import numpy as np

from ..config.params import ParameterError
from .tasks import FramePositionTask, register_task

AXES = ("x", "y", "z")
"""World axes by name: x forward, y left, z up (core/model/landmarks.py)."""


def axis_indices(axes) -> tuple[int, ...]:
    """World axis names (a subset of x, y, z, each once) -> their indices, sorted; ValueError."""
    axes = list(axes)
    bad = [a for a in axes if a not in AXES]
    if bad or not axes or len(set(axes)) != len(axes):
        raise ValueError(f"axes must be distinct names out of {list(AXES)}, got {axes}")
    return tuple(sorted(AXES.index(a) for a in axes))


@register_task("frame_axes")
class FrameAxesTask(FramePositionTask):
    """Position of a frame origin along the world ``axes`` (indices, e.g. (2,) for the height)."""

    @classmethod
    def from_config(cls, name, tc, model, data) -> "FrameAxesTask":
        """The task ``name`` of a FrameTaskConfig (its axes, relative_to); target default: the
        frame's initial position."""
        f = model.getFrameId(tc.frame)
        target = np.array(tc.target) if tc.target else data.oMf[f].translation.copy()
        rel = None
        if tc.relative_to:
            if not model.existFrame(tc.relative_to):
                raise ParameterError(f"parameter 'controller.tasks.{name}.relative_to': the human model "
                                     f"has no frame '{tc.relative_to}'")
            rel = model.getFrameId(tc.relative_to)
        return cls(name, f, target, tc.weight, tc.kp, tc.kd, tc.axes, relative_frame_id=rel,
                   relative_origin=None if rel is None else data.oMf[rel].translation.copy())

    def __init__(self, name, frame_id, target, weight, kp, kd=None, axes=(2,), relative_frame_id=None,
                 relative_origin=None):
        super().__init__(name, frame_id, target, weight, kp, kd)
        self.relative_frame_id = relative_frame_id
        self.relative_origin = None if relative_frame_id is None else np.array(relative_origin, dtype=float)
        self.axes = np.array(sorted(set(int(a) for a in axes)), dtype=int)
        if len(self.axes) == 0 or self.axes.min() < 0 or self.axes.max() > 2:
            raise ValueError(f"task '{name}': axes must be indices out of 0, 1, 2, got {axes!r}")
        self.dim = len(self.axes)
        self._unselected = np.setdiff1d(np.arange(3), self.axes)

    def compute_error(self, state):
        """Position error (current − target) along the selected axes, m, as a (3,) world
        vector whose unselected components are 0."""
        err = state.placement(self.frame_id).translation - self.target
        if self.relative_frame_id is not None:
            err -= state.placement(self.relative_frame_id).translation - self.relative_origin
        err[self._unselected] = 0.0
        return err

    def jacobian(self, state) -> np.ndarray:
        """(dim, nv): d(selected error components)/dq along the pinocchio velocity."""
        J = state.frame_jacobian(self.frame_id)[self.axes]
        if self.relative_frame_id is not None:
            J = J - state.frame_jacobian(self.relative_frame_id)[self.axes]
        return J

    def write_rows(self, state, error, R, rho) -> int:
        """Rows √w [S J 0] and −√w S (a* − J̇q̇) into ``R``, ``rho``; their number (dim)."""
        if self.weight <= 0:
            return 0
        J = state.frame_jacobian(self.frame_id)[:3]
        drift = state.frame_drift(self.frame_id)[:3]
        if self.relative_frame_id is not None:
            J = J - state.frame_jacobian(self.relative_frame_id)[:3]
            drift = drift - state.frame_drift(self.relative_frame_id)[:3]
        vel = J @ state.v
        sw = math.sqrt(self.weight)
        k = self.dim
        np.multiply(J[self.axes], sw, out=R[:k, :state.nv])
        b = self.desired_acceleration(error, vel) - drift
        np.multiply(b[self.axes], -sw, out=rho[:k])
        return k
