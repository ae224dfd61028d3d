"""Tasks of the weighted LQP, each a small class that computes its own part of the cost
(pink / TSID style) over the decision vector ``x = [q̈ (nv), f (3·nc corner forces)]``.

Two kinds, by how their cost enters ½ xᵀHx + gᵀx (core/control/lqp.py adds them up):

- least-squares tasks, cost ``weight · ‖A x − b‖²``: ``write_rows`` writes the weighted
  rows ``√w A`` and ``−√w b`` of one stacked system ``‖R x + ρ‖²`` (H = RᵀR, g = Rᵀρ);
- diagonal tasks (posture, corner forces), whose A selects entries of x:
  ``add_hessian_diagonal`` and ``add_gradient``.

Motion tasks follow a PD law on an error ``e = x − x_ref``: desired acceleration
``a* = a_ref − kp e − kd (ẋ − v_ref)`` = ``a_ref − kp e − kd ė`` (v_ref, a_ref: velocity
and acceleration of a moving reference, zero by default), ``A = [J 0]``, ``b = a* − J̇ q̇``.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from fatigue_dhm_ros.core.config.registry import register


class KinematicState:
    """Everything the tasks and constraints need at one (q, v), computed once per build."""

    def __init__(self, model, data):
        self.model = model
        self.data = data
        self.nv = model.nv
        self.M = None
        self._lmask = np.tril(np.ones((model.nv, model.nv), dtype=bool), -1)
        self.q = None
        self.v = None
        self._jacobians: dict[int, np.ndarray] = {}

    def update(self, q, v):
        m, d = self.model, self.data
        self.q, self.v = q, v
        self._jacobians.clear()
        # M, nle, joint Jacobians, com, vcom, Jcom, and the spatial accelerations of the
        # bodies at q̈ = 0 (its RNEA pass), which J̇q̇ of the frames and of the CoM need
        pin.computeAllTerms(m, d, q, v)
        self.M = d.M                                     # crba fills the upper triangle
        np.copyto(self.M, self.M.T, where=self._lmask)   # mirror it (pinocchio reads only the upper)
        pin.centerOfMass(m, d, pin.KinematicLevel.ACCELERATION, True)   # a_com at q̈ = 0
        # views into data (valid until the next update)
        self.nle = d.nle
        self.Jcom = d.Jcom
        self.com = d.com[0]
        self.vcom = d.vcom[0]
        self.acom_drift = d.acom[0]
        pin.updateFramePlacements(m, d)

    def frame_jacobian(self, fid):
        """6×nv Jacobian, LOCAL_WORLD_ALIGNED (linear velocity of the origin, angular).

        Computed once per state (a frame can be a task and carry an external wrench);
        callers share the array, which is read-only."""
        J = self._jacobians.get(fid)
        if J is None:
            J = self._jacobians[fid] = pin.getFrameJacobian(self.model, self.data, fid,
                                                            pin.LOCAL_WORLD_ALIGNED)
            J.flags.writeable = False
        return J

    def frame_drift(self, fid):
        """J̇ q̇ for the frame: classical linear acceleration of the origin and angular, q̈ = 0."""
        return pin.getFrameClassicalAcceleration(self.model, self.data, fid,
                                                 pin.LOCAL_WORLD_ALIGNED).vector

    def placement(self, fid):
        return self.data.oMf[fid]


TASK_TYPES: dict[str, type] = {}
"""Frame task classes by ``controller.tasks.<name>.type``: :func:`register_task` adds one."""


def register_task(kind: str):
    """Class decorator: the frame task class of ``controller.tasks.<name>.type: kind``.

    The class computes its own error, Jacobian and cost rows and builds itself from its
    parameters with ``from_config(name, config, model, data)`` (config: lqp.FrameTaskConfig;
    model, data: pinocchio at the initial posture); a ParameterError names a bad key."""
    return register(TASK_TYPES, "task type", kind)


class Task:
    """Base class: name, weight, PD gains (kd defaults to critical damping 2√kp)."""

    name = "task"

    def __init__(self, weight: float, kp: float = 0.0, kd: float | None = None):
        self.weight = float(weight)
        self.kp = float(kp)
        self.kd = 2.0 * np.sqrt(self.kp) if kd is None else float(kd)


def _vector3(value, what: str) -> np.ndarray:
    out = np.array(value, dtype=float).reshape(-1)
    # (a finite sum of the three is the cheap test; the element test where it is not)
    if out.shape != (3,) or (not math.isfinite(out[0] + out[1] + out[2]) and not np.isfinite(out).all()):
        raise ValueError(f"{what} must be 3 finite numbers, got {value!r}")
    return out


def _is_rotation(R) -> bool:
    """R Rᵀ = I as ``np.allclose(R @ R.T, np.eye(3), atol=1e-9)`` decides it (its default
    rtol 1e-5 widens the diagonal's tolerance), in a few array operations: it runs with
    every reference, every step."""
    if R.shape != (3, 3):
        return False
    deviation = np.abs(R @ R.T - _EYE3)
    deviation.ravel()[::4] -= 1e-5
    return bool(deviation.max() <= 1e-9)       # (False for NaN)


_EYE3 = np.eye(3)
_EYE3.flags.writeable = False


@register_task("frame")
class FramePositionTask(Task):
    """Position of a frame origin in the world (3 rows), optionally its orientation (3 more).

    The reference is a point (the default: fixed) or a trajectory sample set each step by
    :meth:`set_reference` (position, velocity and acceleration feed-forward, orientation).
    """

    @classmethod
    def from_config(cls, name, tc, model, data) -> "FramePositionTask":
        """The task ``name`` of a FrameTaskConfig; target default: the frame's initial position."""
        f = model.getFrameId(tc.frame)
        pl = data.oMf[f]
        target = np.array(tc.target) if tc.target else pl.translation.copy()
        return cls(name, f, target, tc.weight, tc.kp, tc.kd, tc.orientation_weight, pl.rotation.copy())

    def __init__(self, name, frame_id, target, weight, kp, kd=None,
                 orientation_weight=0.0, target_rotation=None):
        super().__init__(weight, kp, kd)
        self.name = name
        self.frame_id = frame_id
        self.orientation_weight = float(orientation_weight)
        self.target_rotation = None if target_rotation is None else np.array(target_rotation, dtype=float)
        self.dim = 6 if self.orientation_weight > 0 else 3
        self.target = _vector3(target, f"task '{name}': target")
        self.target_velocity = None       # None: 0 (a fixed point)
        self.target_acceleration = None

    def set_reference(self, position, velocity=None, acceleration=None, rotation=None) -> None:
        """The reference of the coming builds: world position (3,) m, its velocity (3,) m/s
        and acceleration (3,) m/s² as feed-forward (None: 0), and optionally the target
        orientation (3, 3) (used when orientation_weight > 0)."""
        self.target = _vector3(position, f"task '{self.name}': reference position")
        self.target_velocity = None if velocity is None else _vector3(
            velocity, f"task '{self.name}': reference velocity")
        self.target_acceleration = None if acceleration is None else _vector3(
            acceleration, f"task '{self.name}': reference acceleration")
        if rotation is not None:
            R = np.array(rotation, dtype=float)
            if not _is_rotation(R):
                raise ValueError(f"task '{self.name}': reference rotation must be a 3×3 rotation matrix")
            self.target_rotation = R

    def compute_error(self, state):
        """Position error (current − target), world frame, m."""
        return state.placement(self.frame_id).translation - self.target

    def jacobian(self, state) -> np.ndarray:
        """(dim, nv): the rows of the frame's world Jacobian the task controls (position, then
        orientation when it has orientation rows)."""
        J = state.frame_jacobian(self.frame_id)
        return J if self.dim == 6 else J[:3]

    def compute_rotation_error(self, state):
        """Rotation error log(R R_target^T), world frame, rad."""
        R = state.placement(self.frame_id).rotation
        return pin.log3(R @ self.target_rotation.T)

    def desired_acceleration(self, error, velocity):
        """a* of the origin (3,) from the position error and the origin's velocity."""
        if self.target_velocity is None and self.target_acceleration is None:
            return -self.kp * error - self.kd * velocity
        v_ref = 0.0 if self.target_velocity is None else self.target_velocity
        a_ref = 0.0 if self.target_acceleration is None else self.target_acceleration
        return a_ref - self.kp * error - self.kd * (velocity - v_ref)

    def write_rows(self, state, error, R, rho) -> int:
        """Rows √w [J 0] and −√w (a* − J̇q̇) into ``R``, ``rho`` (from row 0); their number."""
        if self.weight <= 0:
            return 0
        nv = state.nv
        J = state.frame_jacobian(self.frame_id)
        drift = state.frame_drift(self.frame_id)
        vel = J @ state.v
        sw = math.sqrt(self.weight)
        np.multiply(J[:3], sw, out=R[:3, :nv])          # (the force columns stay 0)
        np.multiply(self.desired_acceleration(error, vel[:3]) - drift[:3], -sw, out=rho[:3])
        if self.dim == 6:
            # orientation rows, relative weight orientation_weight / weight
            s = np.sqrt(self.orientation_weight / self.weight)
            np.multiply(s * J[3:], sw, out=R[3:6, :nv])
            b = s * (-self.kp * self.compute_rotation_error(state) - self.kd * vel[3:] - drift[3:])
            np.multiply(b, -sw, out=rho[3:6])
        return self.dim


class ComTask(Task):
    """Whole-body centre of mass in the world (3 rows)."""

    name = "com"
    dim = 3

    def __init__(self, target, weight, kp, kd=None):
        super().__init__(weight, kp, kd)
        self.target = _vector3(target, "task 'com': target")

    def compute_error(self, state):
        return state.com - self.target

    def jacobian(self, state) -> np.ndarray:
        """(3, nv): the centre of mass Jacobian."""
        return state.Jcom

    def write_rows(self, state, error, R, rho) -> int:
        """Rows √w [J_com 0] and −√w (a* − J̇_com q̇) into ``R``, ``rho``; their number."""
        if self.weight <= 0:
            return 0
        sw = math.sqrt(self.weight)
        np.multiply(state.Jcom, sw, out=R[:3, :state.nv])
        np.multiply(-self.kp * error - self.kd * state.vcom - state.acom_drift, -sw, out=rho[:3])
        return 3


class PostureTask(Task):
    """Reference values of the actuated coordinates: a* on their q̈ (36 diagonal rows)."""

    name = "posture"

    def __init__(self, q_idx, v_idx, reference, weight, kp, kd=None, weights=None):
        super().__init__(weight, kp, kd)
        self.q_idx = np.asarray(q_idx)
        self.v_idx = np.asarray(v_idx)
        self.reference = np.asarray(reference, dtype=float).copy()
        # optional per-row weights (one per coordinate) instead of ``weight`` for all
        self.weights = None if weights is None else np.maximum(np.asarray(weights, dtype=float), 0.0)

    def compute_error(self, state):
        return state.q[self.q_idx] - self.reference

    def desired_acceleration(self, state):
        return -self.kp * self.compute_error(state) - self.kd * state.v[self.v_idx]

    def add_hessian_diagonal(self, diagonal) -> None:
        diagonal[self.v_idx] += max(self.weight, 0.0) if self.weights is None else self.weights

    def add_gradient(self, state, g) -> None:
        if self.weights is not None:
            g[self.v_idx] -= self.weights * self.desired_acceleration(state)
        elif self.weight > 0:
            g[self.v_idx] -= self.weight * self.desired_acceleration(state)


class ForceRegularizationTask(Task):
    """Corner forces close to an even share of the body weight (3·nc diagonal rows)."""

    name = "contact_forces"

    def __init__(self, columns: slice, n_contacts, reference_normal, weight):
        super().__init__(weight)
        self.columns = columns            # the corner forces in x
        self.ref = np.zeros(3 * n_contacts)
        self.ref[2::3] = reference_normal

    def add_hessian_diagonal(self, diagonal) -> None:
        diagonal[self.columns] += max(self.weight, 0.0)

    def add_gradient(self, state, g) -> None:
        if self.weight > 0:
            g[self.columns] -= self.weight * self.ref


class TorqueRegularizationTask(Task):
    """Small joint torques: w Σ (τ_i / scale_i)², with τ = T x + t0 affine in x (τ is
    eliminated from the QP, so its rows come from the equation of motion, not the state).

    ``scale`` (36,): the nominal effort limits make the regularisation dimensionless.
    """

    name = "torque"

    def __init__(self, weight, scale):
        super().__init__(weight)
        self.scale = np.asarray(scale, dtype=float)

    def write_rows(self, T, t0, R, rho) -> int:
        """Rows W^½ T and W^½ t0 (W = diag(w / scale²)) into ``R``, ``rho``; their number."""
        sw = np.sqrt(self.weight) / self.scale
        np.multiply(T, sw[:, None], out=R[:len(sw)])
        np.multiply(t0, sw, out=rho[:len(sw)])
        return len(sw)
