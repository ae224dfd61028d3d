"""Fatigue-aware posture adaptation (``controller.adaptation.model: static_effort``, issue #20).

The posture task's reference r (the 36 coordinates) drifts slowly, in the null space of the
feet and of the higher motion tasks (hand, elbow height, centre of mass), towards a posture
that costs the fatigued operator less static effort. Model:

- static torque of the coordinates at the state q: τ(q) = g(q) − Σ Jᵀ f_ext (gravity and the
  external loads, Pinocchio ``computeStaticTorque``), and its derivative G = ∂τ/∂q
  (``computeStaticTorqueDerivatives``);
- fatigue-weighted effort E_f(q) = Σ_i (τ_i / τ_max,i(f))², τ_max(f) the fatigued capacity in
  the direction τ_i acts (the (36, 2) /dhm/fatigued_max_torque);
- the operator chose the task's posture r0 when fresh, as the optimum of the unfatigued
  effort E_0 (τ_max = Γ_max, the unfatigued capacity of the same state) plus a preference for
  r0 (revealed preference: the preference's gradient cancels that of E_0 at r0). Modelled to
  second order, the posture the fatigued operator prefers minimises

      Φ(r) = Σ_i w_i τ_i(r)² + ‖r − r0‖² / θ²,   w_i = 1/τ_max,i(f)² − 1/Γ_max,i²  (≥ 0),

  the excess of the fatigued over the fresh effort plus the preference; θ (``preference_angle``)
  is the posture change that costs as much as one joint held at its full capacity. Fresh,
  w = 0 and r = r0 exactly: nothing moves before fatigue does;
- every ``period`` s one Gauss-Newton step of Φ, linearised at the state, restricted to the
  null space Z of the stacked Jacobians of the feet and the chosen motion tasks, gives the
  target r* = r + S Z z (S: the coordinates' rows of the pinocchio velocity), clipped to the
  joint range; r relaxes to r* with the time constant T (``time_constant``) every step.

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
        self.sole_ids = list(controller.soles.sole_ids)
        self._frame_ids: dict[str, int] = {}
        self._fext = pin.StdVec_Force()
        for _ in range(self.model.njoints):
            self._fext.append(pin.Force.Zero())
        self._loaded: list[int] = []     # joints of _fext holding a force
        self.updates = 0

    def advance(self, step: int, state, external, fatigued_max, gamma_max) -> np.ndarray:
        """The posture reference of step ``step`` (36,), from the arrays of step − 1;
        ``gamma_max``: a callable giving Γ_max (36, 2) (computed on update steps only)."""
        if step % self.every == 0:
            self.target = self._target(state, external, np.asarray(fatigued_max, float),
                                       np.asarray(gamma_max(), float))
            self.updates += 1
        self.reference += (self.target - self.reference) * self.rate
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

    def _target(self, state, external, fatigued_max, gamma_max) -> np.ndarray:
        q = state.q
        fext = self._external_forces(state, external)
        tau = pin.computeStaticTorque(self.model, self.data, q, fext)[self.v_idx]
        positive = tau >= 0.0
        cap = np.maximum(np.where(positive, fatigued_max[:, 0], fatigued_max[:, 1]), _MIN_CAPACITY)
        fresh = np.maximum(np.where(positive, gamma_max[:, 0], gamma_max[:, 1]), _MIN_CAPACITY)
        w = np.maximum(1.0 / cap ** 2 - 1.0 / fresh ** 2, 0.0)
        offset = self.reference - self.reference0
        if not w.any() and not offset.any():
            return self.reference.copy()                  # fresh and unmoved: Φ is at its minimum
        G = pin.computeStaticTorqueDerivatives(self.model, self.data, q, fext)[self.v_idx]
        Z = self._null_space(state)
        GZ = G @ Z
        SZ = Z[self.v_idx]
        H = (GZ.T * w) @ GZ + self.inv_theta2 * (SZ.T @ SZ)
        H.ravel()[::len(H) + 1] += 1e-12
        rhs = -(GZ.T @ (w * tau) + self.inv_theta2 * (SZ.T @ offset))
        z = np.linalg.solve(H, rhs)
        return np.clip(self.reference + SZ @ z, self.lower, self.upper)

    def _null_space(self, state) -> np.ndarray:
        """(nv, m) orthonormal basis of the motions that keep the feet still and the tasks' frames."""
        rows = [state.frame_jacobian(s) for s in self.sole_ids]
        rows += [t.jacobian(state) for t in self.tasks]
        A = np.vstack(rows)
        _, s, vt = np.linalg.svd(A)
        rank = int((s > 1e-10 * s[0]).sum())
        return vt[rank:].T
