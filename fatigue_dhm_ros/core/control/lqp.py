"""Weighted whole-body LQP (Salini, Padois & Bidaud 2011 style) on the floating human.

Decision vector ``x = [q̈ (nv), f (3 per contact point, world frame)]`` (the points of
``human.contacts``, core/model/contacts.py: by default the four corners of each sole); the joint torques
are eliminated, ``τ = S(M q̈ + h − Jcᵀ f − J_extᵀ w_ext)`` (TSID does the same), which makes
the problem smaller and keeps the torque bounds exact linear rows.

Hard constraints
    base rows of the equation of motion:   (M q̈ + h − Jcᵀ f − J_extᵀ w)_base = 0
    feet do not move:                        J_foot q̈ + J̇_foot q̇ = 0   (6 per foot)
    friction pyramid (inscribed, 4 faces):   |f_x|, |f_y| ≤ μ/√2 · f_z,  f_z ≥ fz_min
    torque bounds:                           −tau_neg_max ≤ τ ≤ tau_pos_max
    joint limits as acceleration bounds:     q̈ bounded so q stays in [lower, upper] and
                                             |q̇| ≤ velocity_limit over a horizon
Cost (weights and gains under ``controller.tasks.*``)
    frame tasks (right-hand grip position, optional orientation), centre of mass,
    reference posture, corner-force regularisation, torque regularisation.

If the hard problem is infeasible (e.g. fatigued bounds too low to stand), the solve is
repeated with slack: the foot-acceleration rows become a heavily weighted cost
(``controller.relax_weight``) and the joint-limit acceleration bounds are dropped; torque
bounds and friction stay hard, so this problem is always feasible. A warning is logged.

The reference paper solves the same LQP twice per step, with nominal bounds (τ_des) and
with τ_max(f) (the command). Here that is ``problem = controller.build(q, v, t, external)``
(everything that depends on the state: cost, equation of motion, contact rows, torque
map) and ``controller.solve(problem, tau_pos_max, tau_neg_max)`` for each set of bounds.
The problem keeps its last hard optimum: a solve with bounds that this optimum satisfies,
none of its binding bounds loosened, takes it unsolved (it is optimal for them too).
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass

import numpy as np
from scipy.linalg.blas import dgemm as _dgemm

from ..config.params import ParameterError, ParamReader
from ..model import names
from ..model.constants import G
from ..model.contacts import build_contacts
from .axis_task import (
    axis_indices,  # (importing axis_task registers the frame_axes task type)
)
from .posture_adaptation import AdaptationConfig
from .solvers import INF, DenseQP, make_solver
from .tasks import (
    TASK_TYPES,
    ComTask,
    ForceRegularizationTask,
    KinematicState,
    PostureTask,
    TorqueRegularizationTask,
)

log = logging.getLogger(__name__)

PREFIX = "controller"
# default controller.solver_tolerance per back end: daqp is exact (dual active set), OSQP
# (ADMM + polishing) reaches the active-set solution from 1e-5 (bench/bench_qp_solvers.py)
DEFAULT_TOLERANCE = {"daqp": 1e-9, "osqp": 1e-5, "proxqp": 1e-8}


@dataclass(frozen=True)
class FrameTaskConfig:
    frame: str
    weight: float
    kp: float
    kd: float
    target: tuple = ()                 # () = the initial position
    orientation_weight: float = 0.0
    axes: tuple = (0, 1, 2)            # world axes of the position rows (partial task: e.g. (2,))
    relative_to: str = ""              # a frame the partial task's target moves with ("" = world)
    type: str = "frame"                # the task class, tasks.TASK_TYPES (frame_axes: axes or relative_to set)


@dataclass(frozen=True)
class ControllerConfig:
    solver: str = "daqp"
    solver_interface: str = "native"       # native (daqp, osqp) | qpsolvers
    solver_tolerance: float = 1.0e-9       # daqp primal tol; osqp/proxqp eps_abs
    warm_start: bool = True
    friction: float = 0.6                  # μ assumed by the controller (≤ physics.friction)
    fz_min: float = 1.0                    # N, minimum normal force at each sole corner
    contact_kd: float = 0.0                # 1/s, damping of residual foot velocity
    joint_limit_horizon: float = 0.1       # s
    relax_weight: float = 1.0e4
    regularization: float = 1.0e-8         # Tikhonov on x
    bound_tolerance: float = 1.0e-3        # N·m, larger solver violations of τ bounds are logged
    frame_tasks: tuple = ("hand_r",)
    frame_task_configs: tuple = (FrameTaskConfig("grip_r", 10.0, 100.0, 20.0),)
    com_weight: float = 10.0
    com_kp: float = 50.0
    com_kd: float = 2.0 * np.sqrt(50.0)
    com_target: tuple = ()                 # () = the initial CoM (+ com_offset)
    com_offset: tuple = ()                 # m, world axes, from the CoM of the initial posture
    posture_weight: float = 0.1
    posture_kp: float = 20.0
    posture_kd: float = 2.0 * np.sqrt(20.0)
    posture_weight_of: tuple = ()          # ((coordinate, weight), ...) instead of posture_weight
    posture_yield_time: float = 0.0        # s; > 0: the constrained posture reference yields (posture_yield.py)
    force_weight: float = 1.0e-5
    torque_weight: float = 1.0e-3
    adaptation: AdaptationConfig = AdaptationConfig()   # controller.adaptation.* (posture_adaptation.py)

    @classmethod
    def from_params(cls, flat) -> "ControllerConfig":
        r = ParamReader(flat, PREFIX)
        d = cls
        frame_tasks = tuple(r.strings("frame_tasks", list(d.frame_tasks)))
        reserved = {"com", "posture", "contact_forces", "torque"}
        if reserved & set(frame_tasks):
            raise ParameterError(f"parameter '{PREFIX}.frame_tasks' may not use {sorted(reserved)}")
        defaults = {"hand_r": "grip_r", "hand_l": "grip_l", "head": names.HEAD_FRAME}
        ftc = []
        for t in frame_tasks:
            p = f"tasks.{t}."
            frame = r.string(p + "frame", defaults.get(t, ...))
            kp = r.number(p + "kp", 100.0, minimum=0.0)
            target = r.numbers(p + "target", [])
            if len(target) not in (0, 3):
                raise ParameterError(f"parameter '{PREFIX}.{p}target' must be [] or 3 numbers")
            try:
                axes = axis_indices(r.strings(p + "axes", ["x", "y", "z"]))
            except ValueError as exc:
                raise ParameterError(f"parameter '{PREFIX}.{p}axes': {exc}") from None
            orientation_weight = r.number(p + "orientation_weight", 0.0, minimum=0.0)
            relative_to = r.string(p + "relative_to", "")
            partial = axes != (0, 1, 2) or relative_to
            if partial and orientation_weight > 0:
                raise ParameterError(f"parameter '{PREFIX}.{p}orientation_weight' must be 0 for a task on "
                                     "some axes only (axes) or relative to a frame (relative_to)")
            kind = r.string(p + "type", "frame_axes" if partial else "frame", choices=sorted(TASK_TYPES))
            if kind == "frame" and partial:
                raise ParameterError(f"parameter '{PREFIX}.{p}type': a 'frame' task controls all three axes "
                                     "in the world; axes or relative_to need type 'frame_axes'")
            ftc.append(FrameTaskConfig(
                frame=frame, weight=r.number(p + "weight", 10.0, minimum=0.0), kp=kp,
                kd=r.number(p + "kd", 2.0 * np.sqrt(kp), minimum=0.0), target=tuple(target),
                orientation_weight=orientation_weight, axes=axes, relative_to=relative_to, type=kind))
        com_kp = r.number("tasks.com.kp", d.com_kp, minimum=0.0)
        post_kp = r.number("tasks.posture.kp", d.posture_kp, minimum=0.0)
        weight_of = []
        for key in sorted(k for k in flat if k.startswith(f"{PREFIX}.tasks.posture.weight_of.")):
            coord = key.rsplit(".", 1)[1]
            if coord not in names.COORDINATES:
                raise ParameterError(f"unknown parameter '{key}': not a coordinate name")
            weight_of.append((coord, r.number(f"tasks.posture.weight_of.{coord}", 0.0, minimum=0.0)))
        com_target = r.numbers("tasks.com.target", [])
        if len(com_target) not in (0, 3):
            raise ParameterError(f"parameter '{PREFIX}.tasks.com.target' must be [] or 3 numbers")
        # the operator-relative form: an offset from this operator's CoM in the initial posture
        com_offset = r.numbers("tasks.com.offset", [])
        if len(com_offset) not in (0, 3):
            raise ParameterError(f"parameter '{PREFIX}.tasks.com.offset' must be [] or 3 numbers")
        if com_offset and com_target:
            raise ParameterError(f"parameters '{PREFIX}.tasks.com.target' and '{PREFIX}.tasks.com.offset' "
                                 "exclude each other (a world point or an offset from the initial CoM)")
        solver = r.string("solver", d.solver)
        cfg = cls(
            solver=solver,
            solver_interface=r.string("solver_interface", d.solver_interface,
                                      choices=("native", "qpsolvers")),
            solver_tolerance=r.number("solver_tolerance", DEFAULT_TOLERANCE.get(solver, 1e-8),
                                      minimum=0.0, exclusive_minimum=True),
            warm_start=r.boolean("warm_start", d.warm_start),
            friction=r.number("friction", d.friction, minimum=0.0, exclusive_minimum=True),
            fz_min=r.number("fz_min", d.fz_min, minimum=0.0),
            contact_kd=r.number("contact_kd", d.contact_kd, minimum=0.0),
            joint_limit_horizon=r.number("joint_limit_horizon", d.joint_limit_horizon,
                                         minimum=0.0, exclusive_minimum=True),
            relax_weight=r.number("relax_weight", d.relax_weight, minimum=0.0, exclusive_minimum=True),
            regularization=r.number("regularization", d.regularization, minimum=0.0),
            bound_tolerance=r.number("bound_tolerance", d.bound_tolerance, minimum=0.0),
            frame_tasks=frame_tasks, frame_task_configs=tuple(ftc),
            com_weight=r.number("tasks.com.weight", d.com_weight, minimum=0.0),
            com_kp=com_kp, com_kd=r.number("tasks.com.kd", 2.0 * np.sqrt(com_kp), minimum=0.0),
            com_target=tuple(com_target), com_offset=tuple(com_offset),
            posture_weight=r.number("tasks.posture.weight", d.posture_weight, minimum=0.0),
            posture_kp=post_kp,
            posture_kd=r.number("tasks.posture.kd", 2.0 * np.sqrt(post_kp), minimum=0.0),
            posture_weight_of=tuple(weight_of),
            posture_yield_time=r.number("tasks.posture.yield_time", d.posture_yield_time, minimum=0.0),
            force_weight=r.number("tasks.contact_forces.weight", d.force_weight, minimum=0.0),
            torque_weight=r.number("tasks.torque.weight", d.torque_weight, minimum=0.0),
            adaptation=AdaptationConfig.from_params(flat),
        )
        r.read_elsewhere("adaptation")
        r.check_no_unknown()
        return cfg


@dataclass
class ControlOutput:
    tau: np.ndarray                 # (36,) N·m, names.COORDINATES, within the bounds
    task_errors: np.ndarray         # (nt, 3) m, current − target, world frame
    qdd: np.ndarray                 # (nv,) pinocchio accelerations of the solution
    contact_forces: np.ndarray      # (8, 3) N, corner forces, world frame (feet r, l)
    contact_wrenches: np.ndarray    # (2, 6) per foot at the sole origin, world frame
    relaxed: bool                   # the hard problem was infeasible; slack was used
    eom_residual: float             # max |M q̈ + h − Sτ − Jcᵀf − J_extᵀw| with the sent τ
    bound_violation: float = 0.0    # largest solver violation of the τ bounds before clipping
    solve_time: float = 0.0         # s, QP solver(s) only
    status: str = ""


@dataclass
class _Optimum:
    """A hard optimum x of a problem under the torque bounds ``bounds`` = [tau_pos_max;
    tau_neg_max] (N·m magnitudes), the torques it asks for before clipping as ``tau_pm`` =
    [τ; −τ] (so both sides of a bound test are one comparison), and ``binding`` (bool, the
    same order): the bound sides with a nonzero multiplier at x (all, when the solver
    reports no multipliers)."""
    x: np.ndarray
    bounds: np.ndarray
    tau_pm: np.ndarray
    binding: np.ndarray

    def optimal_under(self, bounds: np.ndarray) -> bool:
        """True when x is the optimum under ``bounds`` as well: it satisfies them (to 1e-9
        N·m) and no binding bound is looser. The KKT conditions at x then still hold with
        the same multipliers: a binding bound that x satisfies and that is not looser is
        the same bound (still active, its multiplier keeps its sign); every other bound
        has multiplier 0, which needs only feasibility, however far it moved. The LQP is
        strictly convex (Tikhonov term), so a KKT point is its one optimum."""
        return bool((self.tau_pm <= bounds + 1e-9).all()
                    and (bounds[self.binding] <= self.bounds[self.binding]).all())


@dataclass(eq=False)
class QPBackEnds:
    """The QPs a controller solves a problem with (hard; relaxed with slack), their
    warm-started solvers, and what the solves on them remember: the last torques sent (held
    when a solve fails) and the relaxed-solve count and last warning time."""
    qp_hard: DenseQP
    qp_relax: DenseQP
    solver_hard: object
    solver_relax: object
    last_tau: np.ndarray | None = None
    relaxed_count: int = 0
    last_relax_warning: float | None = None


@dataclass(eq=False)
class LQPProblem:
    """The LQP of one state (q, v, external wrenches) at time ``time``: everything of it
    that does not depend on the torque bounds. :meth:`LQPController.build` makes it,
    :meth:`LQPController.solve` solves it for bounds, as often as asked.

    The equation of motion is kept with its rows permuted to [actuated (names.COORDINATES);
    base]: ``TB x + tb0 = M q̈ + h − Jcᵀf − J_extᵀw``; its first na rows are the torque map
    τ = T x + t0, the base rows B x + b0 = 0 are hard. ``Jf`` q̈ + ``drift`` = 0 keeps the
    feet still; ``lo`` ≤ q̈_coordinates ≤ ``hi`` are the joint limits; ``gen`` maps the
    corner forces to the foot wrenches. ``optimum`` is the last hard optimum solved for it:
    a solve with bounds under which it is still optimal (:meth:`_Optimum.optimal_under`)
    takes it unsolved (the constrained controller while τ_max(f) does not bind)."""
    config: ControllerConfig
    time: float
    state: KinematicState           # the kinematics at (q, v), until its controller builds again
    H: np.ndarray                   # cost ½ xᵀHx + gᵀx
    g: np.ndarray
    TB: np.ndarray
    tb0: np.ndarray
    Jf: np.ndarray                  # (12, nv) sole Jacobians, LOCAL_WORLD_ALIGNED
    drift: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    task_errors: np.ndarray         # (nt, 3) m
    gen: np.ndarray                 # (12, 3nc) corner forces -> foot wrenches, world
    T: np.ndarray                   # views of TB, tb0: the torque map and the base rows
    t0: np.ndarray
    B: np.ndarray
    b0: np.ndarray
    optimum: _Optimum | None = None


class LQPController:
    """One weighted LQP: ``build`` the problem of a state, ``solve`` it for torque bounds.

    The nominal and the fatigued solves of a step solve the same problem on two sets of QP
    back ends (:meth:`new_back_ends`), each warm-started from its own previous solves
    (core/runtime/stages.py StepController: one build, two solves per step)."""

    def __init__(self, human, config: ControllerConfig, q0):
        self.human = human
        self.cfg = config
        self.model = human.model
        self.data = self.model.createData()
        m = self.model
        self.nv = m.nv
        self.nq = m.nq
        self.q_idx = np.asarray(human.coord_q_idx)
        self.v_idx = np.asarray(human.coord_v_idx)
        self.na = len(self.v_idx)
        self.base_idx = np.setdiff1d(np.arange(m.nv), self.v_idx)
        if len(self.base_idx) != 6:
            raise ValueError("the human model must have a 6-DoF free-flyer base")
        self.state = KinematicState(m, self.data)
        q0 = np.asarray(q0, dtype=float)
        self.state.update(q0, np.zeros(m.nv))
        try:
            self.soles = build_contacts(human.contacts, m, q0)     # the same points as the physics
        except ValueError as exc:
            raise ParameterError(f"controller: {exc}") from None
        self.nc = self.soles.n_corners
        self.n = self.nv + 3 * self.nc
        self.f_slice = slice(self.nv, self.n)
        self._make_tasks(human, config, q0)
        self.n_fric = 4 * self.nc
        self.back_ends = self.new_back_ends()     # of solve() unless it is given others
        self._frame_ids: dict[str, int] = {}
        self._sole_rot = np.empty((2, 3, 3))
        self._r_world = np.empty((self.nc, 3))
        self._r_world3 = self._r_world.reshape(2, self.soles.per_foot, 3)
        self._make_force_generator()
        # rows of the equation of motion in the order [actuated; base] (see LQPProblem)
        self._eom_rows = np.concatenate([self.v_idx, self.base_idx])
        # (2, na) position and velocity limits, rows (lower, upper)
        self._q_limits = np.array([human.lower, human.upper], dtype=float)
        vmax = np.asarray(human.velocity_limit, dtype=float)
        self._v_limits = np.array([-vmax, vmax])

    def _make_tasks(self, human, config, q0):
        """The frame, CoM, posture, corner-force and torque tasks; default targets from q0."""
        self.frame_tasks = []
        for tname, tc in zip(config.frame_tasks, config.frame_task_configs):
            if not self.model.existFrame(tc.frame):
                raise ParameterError(f"controller: the human model has no frame '{tc.frame}'")
            self.frame_tasks.append(TASK_TYPES[tc.type].from_config(tname, tc, self.model, self.data))
        com_target = np.array(config.com_target) if config.com_target else self.state.com.copy()
        if config.com_offset:
            com_target = com_target + np.asarray(config.com_offset)
        self.com_task = ComTask(com_target, config.com_weight, config.com_kp, config.com_kd)
        # per-coordinate weights (controller.tasks.posture.weight_of.<coord>), e.g. a stiff
        # posture task that holds the shoulder girdle; None = posture_weight for every row
        weights = None
        if config.posture_weight_of:
            weights = np.full(len(names.COORDINATES), float(config.posture_weight))
            for coord, w in config.posture_weight_of:
                weights[names.COORDINATES.index(coord)] = w
        self.posture_task = PostureTask(self.q_idx, self.v_idx, q0[self.q_idx],
                                        config.posture_weight, config.posture_kp, config.posture_kd,
                                        weights=weights)
        mg = float(sum(i.mass for i in self.model.inertias)) * G
        self.force_task = ForceRegularizationTask(self.f_slice, self.nc, mg / self.nc, config.force_weight)
        self.torque_task = TorqueRegularizationTask(config.torque_weight,
                                                    np.maximum(np.asarray(human.effort_limit), 1.0))
        self.task_names = tuple(config.frame_tasks) + ("com",)
        self.motion_tasks = list(self.frame_tasks) + [self.com_task]     # rows of task_errors
        self.diagonal_tasks = [self.posture_task, self.force_task]
        # rows of the stacked least-squares system: the torques, then the motion tasks
        self._lsq_R = np.zeros((self.na + 6 * len(self.frame_tasks) + 3, self.n))
        self._lsq_rho = np.zeros(len(self._lsq_R))

    def new_back_ends(self) -> "QPBackEnds":
        """A fresh hard and relaxed QP with their constant rows (friction pyramid, fz_min) and
        solvers: one set per kind of solve whose warm starts must not mix (core/control/step.py
        solves the nominal and the fatigued bounds of the same problem on two sets)."""
        config = self.cfg
        mi = self.n_fric + self.na
        qp_hard = DenseQP(self.n, 6 + 12, mi)
        qp_relax = DenseQP(self.n, 6, mi)
        mu = config.friction / np.sqrt(2.0)      # 4-face pyramid inscribed in the cone
        for qp in (qp_hard, qp_relax):
            C = qp.C
            for i in range(self.nc):
                fx = self.nv + 3 * i
                rows = 4 * i
                C[rows, [fx, fx + 2]] = (1.0, -mu)
                C[rows + 1, [fx, fx + 2]] = (-1.0, -mu)
                C[rows + 2, [fx + 1, fx + 2]] = (1.0, -mu)
                C[rows + 3, [fx + 1, fx + 2]] = (-1.0, -mu)
            qp.c_up[:self.n_fric] = 0.0
            qp.c_lo[:self.n_fric] = -INF
            qp.lb[self.nv + 2::3] = config.fz_min
        skw = dict(tolerance=config.solver_tolerance, warm_start=config.warm_start)
        return QPBackEnds(qp_hard, qp_relax, make_solver(config.solver, qp_hard, config.solver_interface, **skw),
                          make_solver(config.solver, qp_relax, config.solver_interface, **skw))

    # the default back ends by their old names (tests and bench/bench_qp_solvers.py reach in)
    @property
    def qp_hard(self):
        return self.back_ends.qp_hard

    @property
    def solver_hard(self):
        return self.back_ends.solver_hard

    @solver_hard.setter
    def solver_hard(self, solver):
        self.back_ends.solver_hard = solver

    def _make_force_generator(self):
        """Index arrays that fill the (12 × 3nc) force generator (foot wrenches at the sole
        origins = Gen · corner forces): block diagonal, Gen_i = [I; [r_i]×] per corner, the
        [r_i]× entries refreshed from the corners' world offsets every build. The corners
        of foot f are the contiguous range f·k … f·k + k − 1 (soles.corner_foot)."""
        k, nc = self.soles.per_foot, self.nc
        template = np.zeros((12, 3 * nc))
        idx, src, sign = [], [], []
        for f in (0, 1):
            for c in range(k):
                col = 3 * (f * k + c)
                template[6 * f:6 * f + 3, col:col + 3] = np.eye(3)
                # [r]× = [[0, -rz, ry], [rz, 0, -rx], [-ry, rx, 0]]
                for (row, dc, comp, sg) in ((0, 1, 2, -1), (0, 2, 1, 1), (1, 0, 2, 1),
                                             (1, 2, 0, -1), (2, 0, 1, -1), (2, 1, 0, 1)):
                    idx.append((6 * f + 3 + row) * 3 * nc + col + dc)
                    src.append(col + comp)
                    sign.append(sg)
        self._gen_template = template
        self._gen_idx, self._gen_src = np.array(idx), np.array(src)
        self._gen_sign = np.array(sign, dtype=float)

    @classmethod
    def from_params(cls, flat, human, q0=None) -> "LQPController":
        """Build from ``controller.*``; ``q0`` (default: standing) sets the default targets."""
        cfg = ControllerConfig.from_params(flat)
        if q0 is None:
            q0 = human.standing_configuration({})
        return cls(human, cfg, q0)

    # --------------------------------------------------------------------------- build
    def build(self, q, v, t, external=()) -> LQPProblem:
        """The LQP of state (q, v) at time t (s).

        ``external``: iterable of (frame name, world wrench at the frame origin) the body
        feels; the controller compensates it through the equation of motion.
        """
        q = np.asarray(q, dtype=float)
        v = np.asarray(v, dtype=float)
        if q.shape != (self.nq,) or v.shape != (self.nv,):
            raise ValueError(f"q/v must have shapes ({self.nq},)/({self.nv},)")
        # one finiteness test of the sums (a NaN/inf anywhere makes it fail); the per-array
        # test names the culprit (and passes when the sum merely overflowed)
        if not math.isfinite(float(q.sum()) + float(v.sum())):
            for nm, arr in (("q", q), ("v", v)):
                if not np.isfinite(arr).all():
                    raise ValueError(f"controller input {nm} is not finite")
        external = [(f, np.asarray(w, dtype=float)) for f, w in (external or ())]
        st = self.state
        st.update(q, v)
        nv, na = self.nv, self.na
        Jext_w = self._external_generalized(st, external)
        Jf, drift, JcT, gen = self._contact_terms(st)
        # equation of motion, rows [actuated; base]: TB x + tb0 = M q̈ + h − Jcᵀf − J_extᵀw
        rows = self._eom_rows
        TB = np.empty((nv, self.n))
        np.take(st.M, rows, axis=0, out=TB[:, :nv])
        np.negative(JcT[rows], out=TB[:, nv:])
        tb0 = (st.nle - Jext_w)[rows]
        T, B, t0, b0 = TB[:na], TB[na:], tb0[:na], tb0[na:]
        H, g, task_errors = self._cost(st, T, t0)
        lo, hi = self._acceleration_bounds(q[self.q_idx], v[self.v_idx])
        return LQPProblem(config=self.cfg, time=float(t), state=st, H=H, g=g, TB=TB, tb0=tb0,
                          Jf=Jf, drift=drift, lo=lo, hi=hi, task_errors=task_errors, gen=gen,
                          T=T, t0=t0, B=B, b0=b0)

    def _external_generalized(self, st, external):
        """Σ J_frameᵀ w over the external wrenches (LOCAL_WORLD_ALIGNED Jacobians)."""
        out = np.zeros(self.nv)
        for frame, w in external:
            if w.shape != (6,) or (not math.isfinite(float(w.sum())) and not np.isfinite(w).all()):
                raise ValueError(f"external wrench on '{frame}' must be 6 finite numbers")
            if not w.any():
                continue
            fid = self._frame_ids.get(frame)
            if fid is None:
                if not self.model.existFrame(frame):
                    raise ValueError(f"external wrench on unknown frame '{frame}'")
                fid = self._frame_ids[frame] = self.model.getFrameId(frame)
            out += st.frame_jacobian(fid).T @ w
        return out

    def _contact_terms(self, st):
        """Foot Jacobians/drifts (12 × nv, 12; LOCAL_WORLD_ALIGNED at the sole origins),
        Jcᵀ (nv × 3nc) mapping corner forces to joint space, and the force generator Gen
        (12 × 3nc), so Jcᵀ = J_feetᵀ · Gen is one product."""
        Jf = np.empty((12, self.nv))
        drift = np.empty(12)
        for foot, sid in enumerate(self.soles.sole_ids):
            rows = slice(6 * foot, 6 * foot + 6)
            Jf[rows] = st.frame_jacobian(sid)
            drift[rows] = st.frame_drift(sid)
            self._sole_rot[foot] = st.placement(sid).rotation
        if self.cfg.contact_kd > 0:
            drift += self.cfg.contact_kd * (Jf @ st.v)
        self.soles.world_offsets(self._sole_rot, out=self._r_world3)
        gen = self._gen_template.copy()
        gen.ravel()[self._gen_idx] = self._gen_sign * self._r_world.ravel()[self._gen_src]
        return Jf, drift, Jf.T @ gen, gen

    def _cost(self, st, T, t0):
        """H, g of ½ xᵀHx + gᵀx = Σ w‖A x − b‖² (up to a constant and a factor 2), fresh
        arrays owned by the problem, and the task errors (nt, 3) m, world frame.

        The torque regularisation and the motion tasks write the rows of one least-squares
        system ‖R x + ρ‖², so H = RᵀR and g = Rᵀρ are one product each; the diagonal tasks
        (posture, corner forces) and the regularisation are added after."""
        n = self.n
        R, rho = self._lsq_R, self._lsq_rho
        r = self.torque_task.write_rows(T, t0, R, rho)
        task_errors = np.empty((len(self.motion_tasks), 3))
        for i, task in enumerate(self.motion_tasks):
            task_errors[i] = err = task.compute_error(st)
            r += task.write_rows(st, err, R[r:], rho[r:])
        # H = RᵀR by BLAS gemm: numpy's dot/matmul take syrk for an array times its own
        # transpose, about twice as slow at this size (45 × 66) with OpenBLAS. gemm(Rᵀ, Rᵀ,
        # trans_b) is RᵀR in Fortran order (Rᵀ: a Fortran-ordered view of R); its transpose
        # is the same matrix, C-ordered
        H = _dgemm(1.0, R[:r].T, R[:r].T, trans_b=1).T
        g = np.dot(R[:r].T, rho[:r])
        diagonal = np.full(n, self.cfg.regularization)
        for task in self.diagonal_tasks:
            task.add_hessian_diagonal(diagonal)
        H.ravel()[::n + 1] += diagonal          # (ravel: a view; .flat is slow)
        for task in self.diagonal_tasks:
            task.add_gradient(st, g)
        return H, g, task_errors

    def _acceleration_bounds(self, qa, va):
        """Joint limits as bounds on the coordinates' q̈ (rad/s²): stop within the position
        limits and stay within the velocity limits over the horizon; (lo, hi), (na,) each.
        Where the two cannot both hold, both bounds take their midpoint."""
        hz = self.cfg.joint_limit_horizon
        pos = 2.0 * (self._q_limits - qa - va * hz) / hz ** 2      # rows (lower, upper)
        vel = (self._v_limits - va) / hz
        lo = np.maximum(pos[0], vel[0])
        hi = np.minimum(pos[1], vel[1])
        cross = lo > hi
        if cross.any():
            mid = 0.5 * (lo + hi)
            lo[cross] = hi[cross] = mid[cross]
        return lo, hi

    # --------------------------------------------------------------------------- solve
    def solve(self, problem: LQPProblem, tau_pos_max, tau_neg_max,
              back_ends: QPBackEnds | None = None) -> ControlOutput:
        """Torques of ``problem`` within −tau_neg_max ≤ τ ≤ tau_pos_max (N·m magnitudes),
        solved on ``back_ends`` (None: this controller's own, :attr:`back_ends`)."""
        if problem.config is not self.cfg and problem.config != self.cfg:
            raise ValueError("the problem was built by a controller with other parameters")
        cfg = self.cfg
        tau_pos_max = np.asarray(tau_pos_max, dtype=float)
        tau_neg_max = np.asarray(tau_neg_max, dtype=float)
        if tau_pos_max.shape != (self.na,) or tau_neg_max.shape != (self.na,):
            raise ValueError(f"torque bounds must have shape ({self.na},)")
        bounds = np.concatenate((tau_pos_max, tau_neg_max))
        if not math.isfinite(float(bounds.sum())):
            for nm, arr in (("tau_pos_max", tau_pos_max), ("tau_neg_max", tau_neg_max)):
                if not np.isfinite(arr).all():
                    raise ValueError(f"controller input {nm} is not finite")
        if bounds.min() < 0:
            raise ValueError("torque bound magnitudes must be >= 0")
        pb, t = problem, problem.time
        n, nv, na = self.n, self.nv, self.na
        be = self.back_ends if back_ends is None else back_ends

        t_start = time.perf_counter()
        reused = pb.optimum is not None and pb.optimum.optimal_under(bounds)
        if reused:          # (the paper's second solve, when τ_max(f) leaves τ_des optimal)
            x, relaxed, duals = pb.optimum.x, False, None
            status = "reused the problem's last optimum (still optimal under these bounds)"
        else:
            x, relaxed, status, duals = self._solve_hard(be, pb, tau_pos_max, tau_neg_max)
        hard = x is not None
        if not hard:
            be.relaxed_count += 1
            if be.last_relax_warning is None or t - be.last_relax_warning >= 1.0 \
                    or t < be.last_relax_warning:
                log.warning("controller: hard LQP infeasible at t = %.3f s (%s); relaxing the "
                            "foot contact and joint-limit rows through slack (%d relaxed solves "
                            "so far; warnings at most once per second)", t, status,
                            be.relaxed_count)
                be.last_relax_warning = t
            x, status2 = self._solve_relaxed(be, pb, tau_pos_max, tau_neg_max)
            relaxed = True
            status = f"{status}; relaxed: {status2}"
        solve_time = time.perf_counter() - t_start

        failed = x is None
        if failed:
            # the relaxed problem is feasible by construction; reaching here means the
            # solver failed numerically. Send the last (clipped) torques, never NaN.
            log.warning("controller: relaxed LQP failed too at t = %.3f s (%s); holding the "
                        "previous torques clipped to the bounds", t, status)
            x = np.zeros(n)
        # M q̈ + h − Jcᵀf − J_extᵀw of the solution, rows [actuated; base]: the actuated
        # rows are the torques the solution asks for (τ = T x + t0), the base rows ≈ 0
        eom_rows = pb.TB @ x
        eom_rows += pb.tb0
        if failed:
            tau_raw = np.zeros(na) if be.last_tau is None else be.last_tau.copy()
        else:
            tau_raw = eom_rows[:na].copy()
        neg = -tau_neg_max
        viol = float(max(0.0, (tau_raw - tau_pos_max).max(), (neg - tau_raw).max()))
        if viol > cfg.bound_tolerance:
            log.warning("controller: solver violated the torque bounds by %.3g N·m at t = %.3f s; "
                        "clipping (the equation-of-motion residual reports the cost)", viol, t)
        tau = np.minimum(np.maximum(tau_raw, neg), tau_pos_max)   # = np.clip, cheaper
        be.last_tau = tau.copy()
        qdd = x[:nv].copy()
        f = x[self.f_slice].reshape(self.nc, 3).copy()
        eom_rows[:na] -= tau                  # the residual with the torques actually sent
        eom = float(np.abs(eom_rows).max())
        wrenches = (pb.gen @ x[self.f_slice]).reshape(2, 6)
        if hard and not reused:
            pb.optimum = _Optimum(x.copy(), bounds, np.concatenate((tau_raw, -tau_raw)),
                                  self._binding(be, duals))
        return ControlOutput(tau=tau, task_errors=pb.task_errors.copy(), qdd=qdd, contact_forces=f,
                             contact_wrenches=wrenches, relaxed=relaxed,
                             eom_residual=eom, bound_violation=viol,
                             solve_time=solve_time, status=status)

    def _binding(self, be, duals) -> np.ndarray:
        """[upper; lower] torque-bound sides of the hard QP with a nonzero multiplier in
        ``duals`` (the solver's, DenseQP order); all of them when it reported none."""
        if duals is None:
            return np.ones(2 * self.na, dtype=bool)
        qp = be.qp_hard
        start = qp.n + qp.ne + self.n_fric                # the torque rows of C
        y = duals[start:start + self.na]
        return np.concatenate((y > 0.0, y < 0.0))

    def _fill_common(self, qp, H, g, pb, tau_pos_max, tau_neg_max):
        qp.H[:] = H
        qp.f[:] = g
        qp.A_eq[:6] = pb.B
        np.negative(pb.b0, out=qp.b_eq[:6])
        nf = self.n_fric
        t0 = pb.t0
        qp.C[nf:] = pb.T
        np.subtract(tau_pos_max, t0, out=qp.c_up[nf:])
        qp.c_lo[nf:] = -tau_neg_max - t0

    def _solve_hard(self, be, pb, tau_pos_max, tau_neg_max):
        qp = be.qp_hard
        self._fill_common(qp, pb.H, pb.g, pb, tau_pos_max, tau_neg_max)
        qp.A_eq[6:, :self.nv] = pb.Jf          # (the force columns of these rows stay 0)
        np.negative(pb.drift, out=qp.b_eq[6:])
        qp.lb[self.v_idx] = pb.lo
        qp.ub[self.v_idx] = pb.hi
        r = be.solver_hard.solve()
        return (r.x if r.ok else None), False, r.status, r.duals

    def _solve_relaxed(self, be, pb, tau_pos_max, tau_neg_max):
        """The foot rows as a cost of weight ``relax_weight``, no joint-limit bounds."""
        qp = be.qp_relax
        A = np.zeros((12, self.n))
        A[:, :self.nv] = pb.Jf
        w = self.cfg.relax_weight
        self._fill_common(qp, pb.H + w * (A.T @ A), pb.g + w * (A.T @ pb.drift), pb,
                          tau_pos_max, tau_neg_max)
        r = be.solver_relax.solve()
        return (r.x if r.ok else None), r.status
