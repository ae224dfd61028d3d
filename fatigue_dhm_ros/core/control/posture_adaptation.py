"""Fatigue-aware posture adaptation (``controller.adaptation.model: static_effort``, issue #20).

The posture task's reference r (the 36 coordinates) drifts slowly, in the null space of the
feet and of the higher motion tasks (hand, elbow height, centre of mass), towards a posture
that costs the fatigued operator less static effort. Model:

- static torque of the coordinates at the state q: τ(q) = g(q) − Σ Jᵀ f_ext (gravity and the
  external loads, Pinocchio ``computeStaticTorque``), and its derivative G = ∂τ/∂q
  (``computeStaticTorqueDerivatives``);
- fatigue-weighted effort E_f(q) = Σ_i (τ_i(q) / τ_max,i(f, q))², τ_max(f) = (1 − M_F) Γ_max(q)
  the fatigued capacity in the direction τ_i acts (the (36, 2) /dhm/fatigued_max_torque), and
  Γ_max(q) the unfatigued capacity, which depends on the joint angle through the strength
  curves (core/model/strength.py, core/model/strength_sources.py: the shoulder flexors and abductors are
  strongest with the arm at the side and weaker the more it is elevated, flexion 89.9 N·m at
  0° and 68.6 N·m at 45° in men; abduction a Gaussian peaked at 0°, RBDL "Gymnast" width);
- the operator chose the task's posture r0 when fresh, as the optimum of the unfatigued
  effort E_0 = Σ_i ρ_i², ρ_i = τ_i / Γ_max,i(q) the relative load, plus a preference for r0
  (revealed preference: the preference's gradient cancels that of E_0 at r0). Modelled to
  second order, the posture the fatigued operator prefers minimises

      Φ(r) = Σ_i c_i ρ_i(r)² + ‖r − r0‖² / θ²,   c_i = (Γ_max,i / τ_max,i(f))² − 1 = 1/(1 − M_F)² − 1 ≥ 0,

  the excess of the fatigued over the fresh effort plus the preference; θ (``preference_angle``)
  is the posture change that costs as much as one joint held at its full capacity. Fresh,
  c = 0 and r = r0 exactly: nothing moves before fatigue does. c_i depends on the fatigue
  state only, so the posture enters through ρ_i = τ_i(q)/Γ_max,i(q) alone, and its derivative
  holds both the static torque's (∂τ/∂q, ``computeStaticTorqueDerivatives``) and the strength
  curve's (∂Γ_max,i/∂q_i, StrengthModel.angle_slope; ``capacity_angle: false`` holds Γ_max at
  the state's value, the model's first form, which drifts the Fuller girdle down);
- every ``period`` s one Gauss-Newton step of Φ, linearised at the state, restricted to the
  null space Z of the stacked Jacobians of the feet and the chosen motion tasks, gives the
  target r* = r + S Z z (S: the coordinates' rows of the pinocchio velocity), clipped to the
  joint range; r relaxes to r* with the time constant T (``time_constant``) every step;
- with the CoM left out of the held tasks (``tasks`` without ``com``) the CoM task's target
  follows the drift's linear CoM change J_com Z z with the same time constant, kept
  ``support_margin`` inside the support polygon (the convex hull of the sole corners).

The Gauss-Newton step limits itself: however much a capacity falls, the step cannot exceed
the null-space move that zeroes the fatigued torques. The legs are children of the
free-flyer pelvis in the model's tree, so their static torque is that of a hanging leg
(small): the effort covers the trunk, the neck, the girdles and the arms.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from scipy.spatial import ConvexHull

from ..config.params import ParameterError, ParamReader

PREFIX = "controller.adaptation"
MODELS = ("none", "static_effort")
_MIN_CAPACITY = 1e-6   # N·m: a capacity below this counts as this (no division by 0)


@dataclass(frozen=True)
class AdaptationConfig:
    model: str = "none"
    time_constant: float = 60.0          # s
    preference_angle: float = 1.0        # rad
    period: float = 0.1                  # s
    tasks: tuple = ()                    # motion tasks whose null space it keeps (() = all)
    capacity_angle: bool = True          # the strength curves' slope ∂Γ_max/∂q enters the gradient
    support_margin: float = 0.03         # m: a free CoM target stays this far inside the support polygon

    @classmethod
    def from_params(cls, flat) -> "AdaptationConfig":
        r = ParamReader(flat, PREFIX)
        d = cls
        cfg = cls(
            model=r.string("model", d.model, choices=MODELS, description=(
                "posture adaptation to fatigue: none (the paper's bound-only behaviour) or static_effort "
                "(the posture reference drifts down the fatigue-weighted static effort)")),
            time_constant=r.number("time_constant", d.time_constant, minimum=0.0, exclusive_minimum=True,
                                   unit="s", description="time constant with which the posture reference "
                                   "follows the effort-reducing posture"),
            preference_angle=r.number("preference_angle", d.preference_angle, minimum=0.0,
                                      exclusive_minimum=True, unit="rad", description=(
                                          "posture change that costs as much as one joint held at its full "
                                          "capacity (larger: the posture moves further)")),
            period=r.number("period", d.period, minimum=0.0, exclusive_minimum=True, unit="s",
                            description="sim time between two updates of the adapted posture's target"),
            tasks=tuple(r.strings("tasks", list(d.tasks))),
            capacity_angle=r.boolean("capacity_angle", d.capacity_angle, description=(
                "the capacity's dependence on the joint angle (the strength curves' slope "
                "dΓ_max/dq) enters the effort's gradient; false: the capacity is held at the state's "
                "value (the model's first form, which drifts the Fuller girdle down)")),
            support_margin=r.number("support_margin", d.support_margin, minimum=0.0, unit="m", description=(
                "with 'com' left out of tasks, the CoM task's target follows the drift and stays this far "
                "inside the support polygon (the convex hull of the sole corners)")),
        )
        r.check_no_unknown()
        return cfg


class PostureAdaptation:
    """The adapted posture reference of one controller (see the module doc).

    :meth:`advance` is called before the build of step k with the kinematics of step k − 1
    (the controller's KinematicState, not yet updated), the external wrenches, τ_max(f) and
    Γ_max of step k − 1; :attr:`reference` is then the posture reference of step k. Only
    arrays of step k − 1 enter, so every controller that sees them computes the same bits."""

    def __init__(self, controller, config: AdaptationConfig, dt: float):
        if config.model != "static_effort":
            raise ValueError(f"PostureAdaptation needs model static_effort, got {config.model!r}")
        self.config = config
        self.model = controller.model
        self.data = self.model.createData()
        self.v_idx = np.asarray(controller.v_idx)
        self.reference0 = controller.posture_task.reference.copy()
        self.reference = self.reference0.copy()
        self.target = self.reference0.copy()
        self.rate = -math.expm1(-dt / config.time_constant)   # exact first-order step over dt
        self.every = max(1, round(config.period / dt))
        self.inv_theta2 = 1.0 / config.preference_angle ** 2
        human = controller.human
        self.lower = np.asarray(human.lower, float)
        self.upper = np.asarray(human.upper, float)
        names = [t.name for t in controller.motion_tasks]
        unknown = sorted(set(config.tasks) - set(names))
        if unknown:
            raise ParameterError(f"parameter '{PREFIX}.tasks': no motion task {unknown} (tasks: {names})")
        self.tasks = [t for t in controller.motion_tasks if not config.tasks or t.name in config.tasks]
        # the CoM left out of the held tasks: its target follows the drift (within the support polygon)
        self.com_task = None if controller.com_task in self.tasks else controller.com_task
        if self.com_task is not None:
            self.com_goal = self.com_task.target.copy()
        self.corner_ids = list(controller.soles.corner_ids)
        self.sole_ids = list(controller.soles.sole_ids)
        self._frame_ids: dict[str, int] = {}
        self._fext = pin.StdVec_Force()
        for _ in range(self.model.njoints):
            self._fext.append(pin.Force.Zero())
        self._loaded: list[int] = []     # joints of _fext holding a force
        self.updates = 0

    def advance(self, step: int, state, external, fatigued_max, gamma_max, gamma_slope=None) -> np.ndarray:
        """The posture reference of step ``step`` (36,), from the arrays of step − 1;
        ``gamma_max``: a callable giving Γ_max (36, 2), ``gamma_slope`` one giving its slope
        ∂Γ_max[i, d]/∂q_i (36, 2) N·m/rad (None: held), both called on update steps only."""
        if step % self.every == 0:
            slope = None if gamma_slope is None or not self.config.capacity_angle else gamma_slope()
            self.target = self._target(state, external, np.asarray(fatigued_max, float),
                                       np.asarray(gamma_max(), float), slope)
            self.updates += 1
        self.reference += (self.target - self.reference) * self.rate
        if self.com_task is not None:
            self.com_task.target += (self.com_goal - self.com_task.target) * self.rate
        return self.reference

    def _external_forces(self, state, external):
        """The world wrenches at frame origins as pinocchio joint-local forces (held fixed
        in the joint frames by the derivative)."""
        fext = self._fext
        for joint in self._loaded:
            fext[joint] = pin.Force.Zero()
        self._loaded = []
        for frame, w in external:
            if not w.any():
                continue
            fid = self._frame_ids.get(frame)
            if fid is None:
                fid = self._frame_ids[frame] = self.model.getFrameId(frame)
            joint = self.model.frames[fid].parentJoint
            p = state.placement(fid).translation
            world = pin.Force(w[:3], w[3:] + np.cross(p, w[:3]))    # about the world origin
            fext[joint] = fext[joint] + state.data.oMi[joint].actInv(world)
            self._loaded.append(joint)
        return fext

    def _target(self, state, external, fatigued_max, gamma_max, gamma_slope=None) -> np.ndarray:
        """r* of the state (module doc): one Gauss-Newton step of Φ from :meth:`linearise`."""
        offset = self.reference - self.reference0
        lin = self.linearise(state, external, fatigued_max, gamma_max, gamma_slope, need_jacobian=offset.any())
        if lin is None:
            return self.reference.copy()                  # fresh and unmoved: Φ is at its minimum
        rho, c, J, SZ, Z = lin
        H = (J.T * c) @ J + self.inv_theta2 * (SZ.T @ SZ)
        H.ravel()[::len(H) + 1] += 1e-12
        rhs = -(J.T @ (c * rho) + self.inv_theta2 * (SZ.T @ offset))
        z = np.linalg.solve(H, rhs)
        if self.com_task is not None:
            goal = self.com_task.target + state.Jcom @ (Z @ z)
            self.com_goal = self.within_support(state, self.com_task.target, goal)
        return np.clip(self.reference + SZ @ z, self.lower, self.upper)

    def within_support(self, state, start, goal) -> np.ndarray:
        """``goal`` moved back towards ``start`` along their line until its horizontal point is
        ``support_margin`` inside the support polygon (the convex hull of the sole corners);
        ``start`` itself if it is not inside (nothing moves further out)."""
        corners = np.array([state.placement(c).translation[:2] for c in self.corner_ids])
        hull = ConvexHull(corners)                        # equations: n·x + b <= 0 inside, |n| = 1
        n, b = hull.equations[:, :2], hull.equations[:, 2] + self.config.support_margin
        slack = -(n @ start[:2] + b)                      # >= 0 inside the shrunk polygon
        out = n @ (goal[:2] - start[:2])
        if (slack < 0.0).any():
            return start.copy()
        moving = out > 0.0
        s = min(1.0, float(np.min(slack[moving] / out[moving]))) if moving.any() else 1.0
        return start + s * (goal - start)

    def linearise(self, state, external, fatigued_max, gamma_max, gamma_slope=None, need_jacobian=True):
        """(ρ, c, J, SZ, Z) at the state: the relative loads ρ_i = τ_i / Γ_max,i(q) (36,), the
        weights c_i = (Γ_max,i / τ_max,i(f))² − 1 ≥ 0 (36,), in the direction each static torque
        acts, J = ∂ρ/∂z (36, m) over the null-space basis Z (velocity v = Z z) and SZ = Z's
        coordinate rows, so Φ_f = Σ c_i ρ_i² has the gradient 2 Jᵀ (c ρ). ∂ρ_i/∂q =
        (∂τ_i/∂q − ρ_i ∂Γ_max,i/∂q_i e_i) / Γ_max,i; ``gamma_slope`` None holds Γ_max at the
        state's value. None when no weight is positive and ``need_jacobian`` is false."""
        q = state.q
        fext = self._external_forces(state, external)
        tau = pin.computeStaticTorque(self.model, self.data, q, fext)[self.v_idx]
        side = (tau < 0.0).astype(int)                    # the direction the static torque acts
        rows = np.arange(len(tau))
        cap = np.maximum(fatigued_max[rows, side], _MIN_CAPACITY)
        fresh = np.maximum(gamma_max[rows, side], _MIN_CAPACITY)
        c = np.maximum((fresh / cap) ** 2 - 1.0, 0.0)
        if not c.any() and not need_jacobian:
            return None
        rho = tau / fresh
        G = pin.computeStaticTorqueDerivatives(self.model, self.data, q, fext)[self.v_idx]
        Z = self._null_space(state)
        SZ = Z[self.v_idx]
        J = G @ Z                                         # ∂τ/∂z, then ∂ρ/∂z
        if gamma_slope is not None:
            J -= (rho * np.asarray(gamma_slope, float)[rows, side])[:, None] * SZ
        J /= fresh[:, None]
        return rho, c, J, SZ, Z

    def _null_space(self, state) -> np.ndarray:
        """(nv, m) orthonormal basis of the motions that keep the feet still and the tasks' frames."""
        rows = [state.frame_jacobian(s) for s in self.sole_ids]
        rows += [t.jacobian(state) for t in self.tasks]
        A = np.vstack(rows)
        _, s, vt = np.linalg.svd(A)
        rank = int((s > 1e-10 * s[0]).sum())
        return vt[rank:].T
