"""Tasks of the weighted LQP, each a small class (pink / TSID style).

Every task returns a least-squares residual over the decision vector
``x = [q̈ (nv), f (3·nc corner forces, world frame)]``::

    cost_i = weight_i · ‖A_i x − b_i‖²

Motion tasks follow a PD law on an error ``e = current − target``:
``desired acceleration = −kp e − kd ė`` and ``A_i = [J_i 0]``, ``b_i = desired − J̇_i q̇``.
``compute_error`` / ``compute_jacobian`` expose the pieces like pink does.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin


class KinematicState:
    """Everything the tasks and constraints need at one (q, v), computed once per solve."""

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

    def frame_velocity(self, fid):
        return pin.getFrameVelocity(self.model, self.data, fid, pin.LOCAL_WORLD_ALIGNED).vector

    def placement(self, fid):
        return self.data.oMf[fid]


class Task:
    """Base class: weight, gains, a residual over x."""

    name = "task"
    dim = 0

    def __init__(self, weight: float, kp: float = 0.0, kd: float | None = None):
        self.weight = float(weight)
        self.kp = float(kp)
        self.kd = 2.0 * np.sqrt(self.kp) if kd is None else float(kd)   # critical damping

    def residual(self, state: KinematicState, n: int, error=None):
        """(A, b) with cost weight·‖A x − b‖², A of width n; ``error``: the value of
        ``compute_error(state)`` when the caller has it already (motion tasks)."""
        raise NotImplementedError


class FramePositionTask(Task):
    """Position of a frame origin in the world (3 rows), optionally its orientation (3 more)."""

    def __init__(self, name, frame_id, target, weight, kp, kd=None,
                 orientation_weight=0.0, target_rotation=None):
        super().__init__(weight, kp, kd)
        self.name = name
        self.frame_id = frame_id
        self.target = np.asarray(target, dtype=float).copy()
        self.orientation_weight = float(orientation_weight)
        self.target_rotation = None if target_rotation is None else np.array(target_rotation)
        self.dim = 6 if self.orientation_weight > 0 else 3

    def compute_error(self, state):
        """Position error (current − target), world frame, m."""
        return state.placement(self.frame_id).translation - self.target

    def compute_rotation_error(self, state):
        """Rotation error log(R R_target^T), world frame, rad."""
        R = state.placement(self.frame_id).rotation
        return pin.log3(R @ self.target_rotation.T)

    def compute_jacobian(self, state):
        return state.frame_jacobian(self.frame_id)

    def residual(self, state, n, error=None):
        J = self.compute_jacobian(state)
        drift = state.frame_drift(self.frame_id)
        vel = J @ state.v
        if error is None:
            error = self.compute_error(state)
        if self.dim == 3 and n == state.nv:          # the controller's fast path: a view
            return J[:3], -self.kp * error - self.kd * vel[:3] - drift[:3]
        A = np.zeros((self.dim, n))
        b = np.empty(self.dim)
        A[:3, :state.nv] = J[:3]
        b[:3] = -self.kp * error - self.kd * vel[:3] - drift[:3]
        if self.dim == 6:
            s = np.sqrt(self.orientation_weight / self.weight) if self.weight > 0 else 0.0
            A[3:, :state.nv] = s * J[3:]
            b[3:] = s * (-self.kp * self.compute_rotation_error(state) - self.kd * vel[3:] - drift[3:])
        return A, b


class ComTask(Task):
    """Whole-body centre of mass in the world (3 rows)."""

    name = "com"
    dim = 3

    def __init__(self, target, weight, kp, kd=None):
        super().__init__(weight, kp, kd)
        self.target = np.asarray(target, dtype=float).copy()

    def compute_error(self, state):
        return state.com - self.target

    def compute_jacobian(self, state):
        return state.Jcom

    def residual(self, state, n, error=None):
        if error is None:
            error = self.compute_error(state)
        b = -self.kp * error - self.kd * state.vcom - state.acom_drift
        if n == state.nv:
            return state.Jcom, b
        A = np.zeros((3, n))
        A[:, :state.nv] = state.Jcom
        return A, b


class PostureTask(Task):
    """Reference values of the actuated coordinates (36 rows)."""

    name = "posture"

    def __init__(self, q_idx, v_idx, reference, weight, kp, kd=None):
        super().__init__(weight, kp, kd)
        self.q_idx = np.asarray(q_idx)
        self.v_idx = np.asarray(v_idx)
        self.reference = np.asarray(reference, dtype=float).copy()
        self.dim = len(self.v_idx)

    def compute_error(self, state):
        return state.q[self.q_idx] - self.reference

    def desired_acceleration(self, state):
        return -self.kp * self.compute_error(state) - self.kd * state.v[self.v_idx]

    def residual(self, state, n, error=None):
        A = np.zeros((self.dim, n))
        A[np.arange(self.dim), self.v_idx] = 1.0
        return A, self.desired_acceleration(state)


class ForceRegularizationTask(Task):
    """Corner forces close to an even share of the body weight (3·nc rows)."""

    name = "contact_forces"

    def __init__(self, n_contacts, reference_normal, weight):
        super().__init__(weight)
        self.nc = n_contacts
        self.ref = np.zeros(3 * n_contacts)
        self.ref[2::3] = reference_normal
        self.dim = 3 * n_contacts

    def residual(self, state, n, error=None):
        A = np.zeros((self.dim, n))
        A[:, n - self.dim:] = np.eye(self.dim)
        return A, self.ref.copy()


class TorqueRegularizationTask(Task):
    """Small joint torques: τ = T x + t0 is affine in x (τ eliminated from the QP).

    ``scale`` (36,) divides each torque, so the cost is Σ (τ_i / scale_i)² (scale = the
    nominal effort limit makes the regularisation dimensionless).
    """

    name = "torque"

    def __init__(self, weight, scale):
        super().__init__(weight)
        self.scale = np.asarray(scale, dtype=float)

    def residual_from(self, T, t0):
        return T / self.scale[:, None], -t0 / self.scale
