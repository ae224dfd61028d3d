"""Forward dynamics of the human with a floating pelvis and foot-ground contacts.

Two contact models (``physics.contact_model``):

``point`` (default)
    Unilateral frictional point contacts at the contact points of each foot
    (``human.contacts``, core/model/contacts.py; by default the four sole corners) against
    the ground plane z = 0. Time stepping at velocity level (Stewart-Trinkle /
    Anitescu): each substep computes the free velocity ``v_f = v + h M⁻¹(τ - nle)``, the
    Delassus matrix ``G = J M⁻¹ Jᵀ`` of the corner points and solves the convex contact
    problem ``min ½ λᵀ(G + εI)λ + gᵀλ`` over an inscribed friction pyramid
    (``friction_faces`` faces, ``λ_n ≥ 0``) with DAQP, ``g = J v_f`` plus the gap/Baumgarte
    term on the normal rows. Corners above the ground take no force, so a controller that
    leaves the support polygon really tips the body over. Semi-implicit Euler on the
    Lie group (``pinocchio.integrate``).

``rigid6d``
    Bilateral 6D foot contacts at the sole frames (``pinocchio.constraintDynamics``) with
    Baumgarte stabilisation; the feet can neither lift nor slip.

Two back ends (``physics.backend``) compute the point model: ``python`` (this module, the
reference) and ``compiled``, the same equations in C++ (native/, the extension module
``fatigue_dhm_step_core``; docs/reference/compiled-core.md). When the extension is not
importable the python back end runs, with a one-line notice in the log.

Joint torques and external wrenches are held over the loop step (zero-order hold: the
wrench of state k, as published and as given to the controllers, acts during step k).
``contact_wrenches()`` averages the substeps of the last step, so over a step the
momentum balance holds with the reported wrenches.

Parameters (prefix ``physics``; the loop period is ``sim.dt``): see ``PhysicsConfig`` and
docs/reference/control-params.md.
"""

from __future__ import annotations

import importlib
import logging
import math
from dataclasses import dataclass
from typing import NamedTuple

import daqp
import numpy as np
import pinocchio as pin

from ...errors import RunError
from ..config.params import ParameterError, ParamReader, sim_dt
from ..model import names
from ..model.contacts import build_contacts, frame_id
from .perturbation import PerturbationSchedule

PREFIX = "physics"
_INF = 1.0e30
COMPILED_MODULE = "fatigue_dhm_step_core"     # built from native/ by scripts/setup-venv
BACKENDS = ("python", "compiled")
log = logging.getLogger(__name__)


class SimulationDivergedError(RunError, RuntimeError):
    """The simulated state left the physically meaningful range; the message says how
    (``fatigue-dhm simulate`` exits 3)."""

    exit_code = 3



@dataclass(frozen=True)
class PhysicsConfig:
    dt: float = 0.01                 # s, loop period (sim.dt)
    substeps: int = 1                # internal steps per loop step
    contact_model: str = "point"     # point | rigid6d
    friction: float = 0.8            # Coulomb coefficient shoe-floor (0.8 dry rubber/wood)
    friction_faces: int = 8          # faces of the inscribed pyramid (point model)
    contact_erp: float = 0.2         # fraction of a penetration removed per substep (point)
    contact_regularization: float = 1.0e-8  # ε on the Delassus diagonal, relative to its mean
    contact_distance: float = 0.05   # m, corners higher than this are not considered
    baumgarte_kp: float = 400.0      # 1/s², rigid6d position correction
    baumgarte_kd: float = 40.0       # 1/s, rigid6d velocity correction
    joint_damping: float = 0.0       # N·m·s/rad, passive viscous damping of the 36 coordinates
    velocity_limit_factor: float = 5.0   # diverged if |q̇_i| > factor × velocity_limit_i
    max_base_velocity: float = 10.0      # m/s or rad/s of the pelvis
    min_pelvis_height_ratio: float = 0.5  # diverged if pelvis z < ratio × initial z
    backend: str = "python"          # python | compiled (point model: the C++ step of native/)

    @classmethod
    def from_params(cls, flat, dt: float | None = None) -> "PhysicsConfig":
        """``physics.*`` of ``flat``; ``dt`` the control period (None: read ``sim.dt`` here)."""
        dt = sim_dt(ParamReader(flat, "sim")) if dt is None else dt
        r = ParamReader(flat, PREFIX)
        cfg = cls(
            dt=dt,
            substeps=r.integer("substeps", cls.substeps, minimum=1),
            contact_model=r.string("contact_model", cls.contact_model, choices=("point", "rigid6d")),
            friction=r.number("friction", cls.friction, minimum=0.0),
            friction_faces=r.integer("friction_faces", cls.friction_faces, minimum=3),
            contact_erp=r.number("contact_erp", cls.contact_erp, minimum=0.0, maximum=1.0),
            contact_regularization=r.number("contact_regularization", cls.contact_regularization,
                                            minimum=0.0),
            contact_distance=r.number("contact_distance", cls.contact_distance, minimum=0.0),
            baumgarte_kp=r.number("baumgarte_kp", cls.baumgarte_kp, minimum=0.0),
            baumgarte_kd=r.number("baumgarte_kd", cls.baumgarte_kd, minimum=0.0),
            joint_damping=r.number("joint_damping", cls.joint_damping, minimum=0.0),
            velocity_limit_factor=r.number("velocity_limit_factor", cls.velocity_limit_factor,
                                           minimum=0.0, exclusive_minimum=True),
            max_base_velocity=r.number("max_base_velocity", cls.max_base_velocity,
                                       minimum=0.0, exclusive_minimum=True),
            min_pelvis_height_ratio=r.number("min_pelvis_height_ratio",
                                             cls.min_pelvis_height_ratio, minimum=0.0, maximum=1.0),
            backend=r.string("backend", cls.backend, choices=BACKENDS,
                             description="the code that steps the point-contact physics: python (the "
                                         "reference) or compiled (the same equations in C++, "
                                         "docs/reference/compiled-core.md; python with a notice when "
                                         "the extension is not built)"),
        )
        r.check_no_unknown()
        if cfg.backend == "compiled" and cfg.contact_model != "point":
            raise ParameterError("parameter 'physics.backend': compiled steps the point contact model only "
                                 f"(physics.contact_model is {cfg.contact_model!r}); use backend python")
        return cfg


def compiled_core():
    """The extension module of the compiled step (None, after a one-line notice in the log,
    when it cannot be imported: not built, or built against another pin)."""
    try:
        return importlib.import_module(COMPILED_MODULE)
    except ImportError as exc:
        reason = " ".join(str(exc).split())          # one line whatever the loader said
        log.warning("physics.backend: compiled, but the extension %s cannot be imported (%s); the python "
                    "physics runs instead (build it with scripts/setup-venv)", COMPILED_MODULE, reason)
        return None


class _ContactTerms(NamedTuple):
    """Torque-independent terms of one point-contact substep (see Physics._state_terms):
    M⁻¹, bias forces, Σ Jᵀw of the external wrenches (None: none act) and, when a corner
    is within reach of the floor, the active corners (None: all), their twist map, corner
    Jacobian, M⁻¹Jcᵀ, the regularised Delassus matrix and the normal gap velocities."""
    Minv: np.ndarray
    nle: np.ndarray
    ext_gen: np.ndarray | None
    active: np.ndarray | None = None
    C: np.ndarray | None = None
    Jc: np.ndarray | None = None
    MJ: np.ndarray | None = None
    G: np.ndarray | None = None
    gap: np.ndarray | None = None


class Physics:
    """Steps the human forward in time under joint torques, contacts and external wrenches."""

    def __init__(self, human, config: PhysicsConfig, schedule: PerturbationSchedule,
                 q0=None, v0=None):
        self.human = human
        self.cfg = config
        self.schedule = schedule
        self.model = human.model
        self.data = self.model.createData()
        m = self.model
        q0 = pin.neutral(m) if q0 is None else np.array(q0, dtype=float)
        v0 = np.zeros(m.nv) if v0 is None else np.array(v0, dtype=float)
        if q0.shape != (m.nq,) or v0.shape != (m.nv,):
            raise ValueError(f"q0/v0 must have shapes ({m.nq},)/({m.nv},), got {q0.shape}/{v0.shape}")
        self.q = q0
        self.v = v0
        self.t = 0.0
        self.step_index = 0
        self.h = config.dt / config.substeps
        self._vidx = np.asarray(human.coord_v_idx, dtype=int)
        self._vel_limit = config.velocity_limit_factor * np.asarray(human.velocity_limit, dtype=float)
        self._z0 = float(q0[2])
        # |v| bound of every velocity entry: pelvis twist (the first 6), then coordinates
        self._v_bound = np.full(m.nv, config.max_base_velocity)
        self._v_bound[self._vidx] = self._vel_limit
        self._tau_gen = np.zeros(m.nv)

        self.soles = build_contacts(human.contacts, m, q0)     # human.contacts: the contact points
        self._sole_ids = self.soles.sole_ids
        self._corner_foot = self.soles.corner_foot
        self.external_bodies = schedule.bodies
        self._ext_ids = [frame_id(m, b) for b in self.external_bodies]

        # friction pyramid rows for one contact, variables ordered (λn, λx, λy)
        k = config.friction_faces
        ang = 2 * np.pi * np.arange(k) / k
        mu_in = config.friction * np.cos(np.pi / k)   # inscribed polygon of the cone section
        self._cone = np.c_[-mu_in * np.ones(k), np.cos(ang), np.sin(ang)]
        self._corner_force = np.zeros((self.soles.n_corners, 3))
        self._wrench_acc = np.zeros((2, 6))
        self._prepared = None      # (q, v, wrenches, _ContactTerms) of prepare()
        self._cone_cache: dict[int, tuple] = {}
        nc8, k_foot = self.soles.n_corners, self.soles.per_foot
        # corner positions/offsets (world, m) as (foot, corner, xyz) views of (8, 3) buffers
        self._corner_pos = np.zeros((nc8, 3))
        self._corner_off = np.zeros((nc8, 3))
        self._corner_pos3 = self._corner_pos.reshape(2, k_foot, 3)
        self._corner_off3 = self._corner_off.reshape(2, k_foot, 3)
        self._sole_pos = np.zeros((2, 3))
        self._sole_rot = np.zeros((2, 3, 3))
        self._lower = np.tril(np.ones((m.nv, m.nv), dtype=bool), -1)
        self._Jfoot = np.zeros((12, m.nv))     # both sole Jacobians, LOCAL_WORLD_ALIGNED
        self._Ct, self._ct_idx, self._ct_src, self._ct_sign = self._corner_map_template()
        self._rows_cache: dict[bytes, np.ndarray] = {}
        self._wrenches = np.zeros((2, 6))

        if config.contact_model == "rigid6d":
            self._rcm = []
            pin.framesForwardKinematics(m, self.data, q0)
            for sid in self._sole_ids:
                f = m.frames[sid]
                # anchor: the sole's initial world placement (joint 0 = the world)
                cm = pin.RigidConstraintModel(pin.ContactType.CONTACT_6D, m, f.parentJoint,
                                              f.placement, 0, self.data.oMf[sid].copy(),
                                              pin.ReferenceFrame.LOCAL)
                cm.setBaumgarteCorrectorParameters(
                    pin.BaumgarteCorrectorParameters(config.baumgarte_kp, config.baumgarte_kd))
                self._rcm.append(cm)
            self._rcd = [cm.createData() for cm in self._rcm]
            pin.initConstraintDynamics(m, self.data, self._rcm, self._rcd)
            self._prox = pin.ProximalSettings(1e-12, 1e-12, 0.0, 5)
        self._core = self._compiled_step() if config.backend == "compiled" else None
        self._check("initial state")

    def _compiled_step(self):
        """The C++ point-contact step of this model and configuration (None: not importable)."""
        if self.cfg.contact_model != "point":
            raise ValueError(f"physics backend compiled steps the point contact model only, not "
                             f"{self.cfg.contact_model!r}")
        core = compiled_core()
        if core is None:
            return None
        c = self.cfg
        return core.PointContactStep(
            self.model.saveToString(), list(self._sole_ids), np.array(self.soles.corner_local),
            [int(f) for f in self._corner_foot], list(self._ext_ids), [int(i) for i in self._vidx],
            self.h, c.substeps, c.friction, c.friction_faces, c.contact_erp, c.contact_regularization,
            c.contact_distance, c.joint_damping)

    @property
    def backend(self) -> str:
        """The back end that steps this physics: python or compiled (after a fallback: python)."""
        return "python" if self._core is None else "compiled"

    @classmethod
    def from_params(cls, flat, human, q0=None, v0=None) -> "Physics":
        """Build from flat parameters (``physics.*``, ``sim.dt``, ``perturbations.*``; a run's
        physics, with the forces of its task, comes from core/runtime/config_tree.py instead).

        ``q0`` defaults to ``human.standing_configuration({})``, ``v0`` to zero.
        """
        cfg = PhysicsConfig.from_params(flat)
        schedule = PerturbationSchedule.from_params(flat)
        if q0 is None:
            q0 = human.standing_configuration({})
        return cls(human, cfg, schedule, q0, v0)

    # ------------------------------------------------------------------ inputs/outputs
    def set_input_wrench(self, frame: str, wrench) -> None:
        """Additive input wrench (world frame, at the frame origin), held until changed."""
        self.schedule.set_input(frame, wrench)

    def external_wrenches(self) -> np.ndarray:
        """External wrenches applied at the current time, ``(nb, 6)`` world frame."""
        return self.schedule.wrenches(self.t)

    def contact_wrenches(self) -> np.ndarray:
        """Ground reaction wrench per foot (``names.CONTACTS``), ``(2, 6)`` world frame at
        the sole frame origin, averaged over the substeps of the last step."""
        return self._wrenches.copy()

    def corner_forces(self) -> np.ndarray:
        """World-frame force at each sole corner (feet r then l, ``FOOT_CORNERS`` order) in
        the last substep, ``(8, 3)``; zero in the rigid6d model."""
        return self._corner_force.copy()

    # ------------------------------------------------------------------ stepping
    def step(self, tau36) -> None:
        """Advance by ``sim.dt`` holding the joint torques ``tau36`` (names.COORDINATES)."""
        tau36 = np.asarray(tau36, dtype=float).reshape(-1)
        if tau36.shape != (len(names.COORDINATES),) or (
                not math.isfinite(float(tau36.sum())) and not np.isfinite(tau36).all()):
            raise ValueError(f"tau must be {len(names.COORDINATES)} finite numbers, got shape {tau36.shape}")
        self._tau_gen[self._vidx] = tau36          # the base rows stay 0 (unactuated)
        self._wrench_acc[:] = 0.0
        # zero-order hold over the step: the wrench of state k (published on
        # /dhm/external_wrench and known to the controllers) acts during step k
        ext = self.schedule.wrenches(self.t)
        if self._core is not None:
            self._step_compiled(ext)
            return
        terms = self._take_prepared(ext)
        for _ in range(self.cfg.substeps):
            tau = self._tau_gen                    # read only by the substeps
            if self.cfg.joint_damping > 0.0:
                tau = tau.copy()
                tau[self._vidx] -= self.cfg.joint_damping * self.v[self._vidx]
            if self.cfg.contact_model == "point":
                self._substep_point(tau, ext, terms)
                terms = None
            else:
                self._substep_rigid(tau, ext)
            self.t += self.h
            self._wrench_acc += self._wrench_sub
        self.step_index += 1
        # keep t an exact multiple of dt despite float accumulation
        self.t = self.step_index * self.cfg.dt
        self._wrenches = self._wrench_acc / self.cfg.substeps
        self._check()

    def _step_compiled(self, ext) -> None:
        """:meth:`step` by the C++ core: all substeps in one call, then the same checks."""
        self._prepared = None
        q, v, wrenches, corners, (failed, flag, nc) = self._core.step(self.q, self.v, self._tau_gen, ext)
        self.q, self.v = q, v
        if failed >= 0:
            self.t += failed * self.h
            raise SimulationDivergedError(f"physics: contact problem unsolved at t = {self.t:.4f} s "
                                          f"(daqp exit flag {flag}, {nc} active corners)")
        self.step_index += 1
        self.t = self.step_index * self.cfg.dt
        self._wrenches = wrenches
        self._corner_force[:] = corners
        self._check()

    def _external_generalized(self, ext) -> np.ndarray:
        """Σ Jᵀw (nv,) of the external wrenches ``ext`` (nb, 6), world frame at the frame
        origins (LOCAL_WORLD_ALIGNED Jacobians of the current joint placements)."""
        out = np.zeros(self.model.nv)
        for fid, w, on in zip(self._ext_ids, ext, ext.any(axis=1)):
            if on:
                pin.updateFramePlacement(self.model, self.data, fid)
                J = pin.getFrameJacobian(self.model, self.data, fid, pin.LOCAL_WORLD_ALIGNED)
                out += J.T @ w
        return out

    def _corner_map_template(self):
        """The (24, 12) map from the two foot twists (LOCAL_WORLD_ALIGNED at the sole
        origins: v, ω per foot) to the corner velocities, rows in the contact problem's
        order [normals z (8); tangents x, y interleaved (16)]: Cᵢ = [I, −[rᵢ]×]. The
        identity entries are fixed; returns it with (flat index, source component of
        ``_corner_off``, sign) of the −[rᵢ]× entries, refreshed every substep."""
        nc8 = self.soles.n_corners
        row_of = [lambda i: nc8 + 2 * i, lambda i: nc8 + 2 * i + 1, lambda i: i]   # x, y, z
        Ct = np.zeros((3 * nc8, 12))
        idx, src, sign = [], [], []
        for i in range(nc8):
            col0 = 6 * int(self._corner_foot[i])
            for a_ in range(3):
                Ct[row_of[a_](i), col0 + a_] = 1.0
            # −[r]× = [[0, rz, −ry], [−rz, 0, rx], [ry, −rx, 0]]
            for row, col, comp, sg in ((0, 1, 2, 1), (0, 2, 1, -1), (1, 0, 2, -1),
                                       (1, 2, 0, 1), (2, 0, 1, 1), (2, 1, 0, -1)):
                idx.append(row_of[row](i) * 12 + col0 + 3 + col)
                src.append(3 * i + comp)
                sign.append(sg)
        return Ct, np.array(idx), np.array(src), np.array(sign, dtype=float)

    def _update_corners(self) -> np.ndarray:
        """Sole placements -> corner world offsets and positions (``_corner_off``,
        ``_corner_pos``, m) and the sole Jacobians ``_Jfoot`` (12 × nv); needs the joint
        placements and Jacobians of the current q. Returns the corner heights z (8,), m."""
        m, d, Jfoot = self.model, self.data, self._Jfoot
        for foot, sid in enumerate(self._sole_ids):
            oMs = pin.updateFramePlacement(m, d, sid)
            self._sole_rot[foot] = oMs.rotation
            self._sole_pos[foot] = oMs.translation
            Jfoot[6 * foot:6 * foot + 6] = pin.getFrameJacobian(m, d, sid, pin.LOCAL_WORLD_ALIGNED)
        self.soles.world_offsets(self._sole_rot, out=self._corner_off3)
        np.add(self._corner_off3, self._sole_pos[:, None], out=self._corner_pos3)
        return self._corner_pos[:, 2]

    def prepare(self) -> None:
        """Compute the torque-independent terms of the next step's first substep now (mass
        matrix inverse, bias forces, contact geometry and Delassus matrix of the current
        state): the physics node does it while it waits for the torque command, so the
        step itself only applies τ. Point contacts only; :meth:`step` gives the same bits
        with or without it."""
        if self.cfg.contact_model != "point" or self._core is not None:
            return
        ext = self.schedule.wrenches(self.t)
        self._prepared = (self.q, self.v, ext, self._state_terms(ext))

    def _take_prepared(self, ext):
        """The terms :meth:`prepare` computed for this very state and wrench, else None."""
        prepared, self._prepared = self._prepared, None
        if prepared is not None and prepared[0] is self.q and prepared[1] is self.v \
                and np.array_equal(prepared[2], ext):
            return prepared[3]
        return None

    def _state_terms(self, ext) -> "_ContactTerms":
        """Everything of a point-contact substep that (q, v) and the external wrenches fix."""
        m, d, h = self.model, self.data, self.h
        Minv = pin.computeMinverse(m, d, self.q)      # a fresh array; upper triangle valid
        np.copyto(Minv, Minv.T, where=self._lower)
        pin.computeJointJacobians(m, d)               # at the placements computeMinverse left
        pin.nonLinearEffects(m, d, self.q, self.v)
        nle = d.nle.copy()
        ext_gen = self._external_generalized(ext) if ext.any() else None
        heights = self._update_corners()
        in_reach = heights < self.cfg.contact_distance
        if in_reach.all():                 # the usual case: every corner on or near the floor
            active, C, phi = None, self._corner_map(None), heights
        elif in_reach.any():
            active = np.flatnonzero(in_reach)
            C, phi = self._corner_map(active), heights[active]
        else:
            return _ContactTerms(Minv, nle, ext_gen)
        nc = phi.size
        # corner Jacobian (3nc × nv) = C · sole Jacobians; rows [normals; tangents x, y]
        Jc = C @ self._Jfoot
        MJ = Minv @ Jc.T                                 # (nv, 3nc)
        G = Jc @ MJ
        G.ravel()[::3 * nc + 1] += self.cfg.contact_regularization * (np.trace(G) / (3 * nc) + 1e-12)
        gap = np.where(phi > 0.0, phi, self.cfg.contact_erp * phi) / h
        return _ContactTerms(Minv, nle, ext_gen, active, C.copy(), Jc, MJ, G, gap)

    def _substep_point(self, tau, ext, terms=None) -> None:
        m, h = self.model, self.h
        t = self._state_terms(ext) if terms is None else terms
        rhs = tau - t.nle
        if t.ext_gen is not None:
            rhs += t.ext_gen
        v_free = t.Minv @ rhs                 # contact-free velocity v + h M⁻¹(τ − nle + Jᵀw)
        v_free *= h
        v_free += self.v
        f = self._corner_force
        if t.C is None:                       # no corner within reach of the floor
            f[:] = 0.0
            self._wrench_sub = np.zeros((2, 6))
            self.v = v_free
            self.q = pin.integrate(m, self.q, self.v * h)
            return
        nc = t.gap.size
        g = t.Jc @ v_free
        g[:nc] += t.gap
        A, bu, bl, sense = self._cone_rows(nc)
        lam, _, flag, _ = daqp.solve(t.G, g, A, bu, bl, sense, primal_tol=1e-9)
        if flag < 1 or not math.isfinite(lam.sum()):
            raise SimulationDivergedError(f"physics: contact problem unsolved at t = {self.t:.4f} s "
                                     f"(daqp exit flag {flag}, {nc} active corners)")
        impulse = t.C.T @ lam                            # foot wrenches × h, world, sole origins
        self.v = v_free + t.MJ @ lam
        self.q = pin.integrate(m, self.q, self.v * h)
        self._wrench_sub = impulse.reshape(2, 6) / h
        if t.active is None:
            f[:, 2] = lam[:nc]
            f[:, :2] = lam[nc:].reshape(nc, 2)
        else:
            f[:] = 0.0
            f[t.active, 2] = lam[:nc]
            f[t.active, :2] = lam[nc:].reshape(nc, 2)
        f /= h

    def _corner_map(self, active):
        """(3nc, 12) map from the two foot twists to the velocities of the corners
        ``active`` (None: all), rows [normals; tangents x, y interleaved]."""
        Ct = self._Ct
        Ct.ravel()[self._ct_idx] = self._ct_sign * self._corner_off.ravel()[self._ct_src]
        if active is None:
            return Ct
        key = active.tobytes()
        rows = self._rows_cache.get(key)
        if rows is None:
            nc8 = self.soles.n_corners
            rows = np.concatenate([active, (nc8 + 2 * active[:, None] + np.arange(2)).ravel()])
            self._rows_cache[key] = rows
        return Ct[rows]

    def _cone_rows(self, nc):
        """Friction pyramid rows for ``nc`` contacts, variables (λn (nc), λx λy interleaved)."""
        cached = self._cone_cache.get(nc)
        if cached is not None:
            return cached
        k = self._cone.shape[0]
        A = np.zeros((k * nc, 3 * nc))
        for i in range(nc):
            rows = slice(k * i, k * (i + 1))
            A[rows, i] = self._cone[:, 0]
            A[rows, nc + 2 * i] = self._cone[:, 1]
            A[rows, nc + 2 * i + 1] = self._cone[:, 2]
        bu = np.r_[np.full(nc, _INF), np.zeros(k * nc)]
        bl = np.r_[np.zeros(nc), np.full(k * nc, -_INF)]
        sense = np.zeros(nc + k * nc, dtype=np.int32)
        self._cone_cache[nc] = (A, bu, bl, sense)
        return self._cone_cache[nc]

    def _substep_rigid(self, tau, ext) -> None:
        m, d, h = self.model, self.data, self.h
        pin.computeJointJacobians(m, d, self.q)
        pin.updateFramePlacements(m, d)
        tau = tau + self._external_generalized(ext)
        a = pin.constraintDynamics(m, d, self.q, self.v, tau, self._rcm, self._rcd, self._prox)
        lam = np.array(d.lambda_c).reshape(2, 6)
        self._wrench_sub = np.zeros((2, 6))
        for foot, sid in enumerate(self._sole_ids):
            R = d.oMf[sid].rotation   # constraint frame = sole frame (same joint & placement)
            self._wrench_sub[foot, :3] = R @ lam[foot, :3]
            self._wrench_sub[foot, 3:] = R @ lam[foot, 3:]
        self.v = self.v + h * a
        self.q = pin.integrate(m, self.q, self.v * h)

    # ------------------------------------------------------------------ checks
    def _check(self, when: str | None = None) -> None:
        def where():
            return when or f"t = {self.t:.4f} s"
        # one test of the sums first (NaN/inf anywhere makes it fail), then per array (a
        # merely overflowing sum passes there and meets the velocity bounds below)
        if not math.isfinite(float(self.q.sum()) + float(self.v.sum())) and not (
                np.isfinite(self.q).all() and np.isfinite(self.v).all()):
            raise SimulationDivergedError(f"physics diverged at {where()}: NaN/inf in the state")
        if (np.abs(self.v) > self._v_bound).any():      # one test for all velocities
            self._raise_velocity(where())
        z = self.q[2]
        if z < self.cfg.min_pelvis_height_ratio * self._z0:
            raise SimulationDivergedError(
                f"physics diverged at {where()}: the pelvis fell to z = {z:.3f} m (below "
                f"{self.cfg.min_pelvis_height_ratio} × initial {self._z0:.3f} m)")

    def _raise_velocity(self, where: str) -> None:
        """Name the velocity over its bound (a coordinate first, else the pelvis) and raise."""
        vj = np.abs(self.v[self._vidx])
        if (vj > self._vel_limit).any():
            i = int(np.argmax(vj > self._vel_limit))
            raise SimulationDivergedError(
                f"physics diverged at {where}: |velocity| of {names.COORDINATES[i]} = "
                f"{vj[i]:.1f} rad/s exceeds {self._vel_limit[i]:.1f} "
                f"(physics.velocity_limit_factor × velocity limit)")
        vb = np.abs(self.v[:6]).max()
        raise SimulationDivergedError(f"physics diverged at {where}: pelvis velocity {vb:.1f} "
                                 f"exceeds physics.max_base_velocity = {self.cfg.max_base_velocity}")

    # ------------------------------------------------------------------ diagnostics
    def momentum(self) -> np.ndarray:
        """Centroidal momentum (linear, angular about the CoM), world frame."""
        pin.computeCentroidalMomentum(self.model, self.data, self.q, self.v)
        return np.array(self.data.hg.vector)

    def com(self) -> np.ndarray:
        return np.array(pin.centerOfMass(self.model, self.data, self.q))
