"""Unit and description of the parameter keys whose reader call gives none, by key pattern.

The readers (core/config/params.py ``ParamReader``) are the one list of the keys a component
reads; a reader call may say its unit and description itself (``launch.*``, ``sim.*``,
``recorder.*``, ``viz.*`` do). For the others this table gives them, by key pattern
(``fnmatch``: ``*`` stands for any part of a key, e.g. a coordinate, a phase or a
perturbation name), first match wins, so specific patterns come before general ones. A key
is described in one place only: its reader call or this table (test/test_config_tree.py).

The configuration tree (core/runtime/config_tree.py ``documented``) joins the two into each key's
``ReadKey``, from which come the ROS parameter descriptors (nodes/declared.py, ``ros2 param
describe``), the generated reference docs/reference/parameters-generated.md and ``fatigue-dhm
params --describe``. test/test_param_docs.py requires a description for every key a node
declares and a unit for every number (:data:`DIMENSIONLESS` for ratios, weights and
fractions), and that no pattern here is stale.

Units as in the readers' code comments and docstrings (core/simulation/physics.py PhysicsConfig,
core/control/lqp.py ControllerConfig, core/model/fatigue.py, core/model/strength.py,
core/simulation/motor_noise.py, core/simulation/perturbation.py, core/control/task_plan.py, core/model/human.py).
"""

from __future__ import annotations

from fnmatch import fnmatchcase
from typing import NamedTuple

DIMENSIONLESS = "1"
"""The unit of a pure number (a ratio, a fraction, a cost weight), as in SI."""


class ParamDoc(NamedTuple):
    unit: str            # "" for non-numbers, DIMENSIONLESS for pure numbers
    description: str


_1 = DIMENSIONLESS
PARAM_DOCS: tuple[tuple[str, str, str], ...] = (
    # human (core/model/human.py, core/model/anthropometry.py)
    ("human.preset", "", "ANSUR II preset operator (e.g. male-p50; empty: stature, mass and sex)"),
    ("human.stature", "m", "stature of the operator (segment lengths scale with it, de Leva 1996)"),
    ("human.mass", "kg", "body mass of the operator (segment masses scale with it, de Leva 1996)"),
    ("human.sex", "", "sex of the operator: segment parameters and strength regressions (male|female)"),
    # scenario (core/runtime/scenario.py)
    ("scenario.name", "", "name of the scenario, written into the bag metadata"),
    ("scenario.description", "", "free text describing the scenario, written into the bag metadata"),
    ("scenario.initial_posture.*", "rad", "initial angle of this coordinate (within its range of motion)"),
    # physics (core/simulation/physics.py PhysicsConfig)
    ("physics.substeps", "", "internal physics steps per control step"),
    ("physics.contact_model", "", "foot contact model: point (corner points, friction pyramid) or rigid6d"),
    ("physics.friction", _1, "Coulomb friction coefficient shoe-floor of the physics"),
    ("physics.friction_faces", "", "faces of the friction pyramid inscribed in the cone (point model)"),
    ("physics.contact_erp", _1, "fraction of a penetration removed per substep (point model)"),
    ("physics.contact_regularization", _1, "regularisation on the Delassus diagonal, relative to its mean"),
    ("physics.contact_distance", "m", "sole corners higher than this above the floor are not in contact"),
    ("physics.baumgarte_kp", "1/s²", "Baumgarte position gain of the rigid6d contact"),
    ("physics.baumgarte_kd", "1/s", "Baumgarte velocity gain of the rigid6d contact"),
    ("physics.joint_damping", "N·m·s/rad", "passive viscous damping of every coordinate (unknown to the controller)"),
    ("physics.velocity_limit_factor", _1, "the run diverged when a joint speed exceeds this times its limit"),
    ("physics.max_base_velocity", "m/s", "the run diverged when the pelvis moves faster (linear m/s, angular rad/s)"),
    ("physics.min_pelvis_height_ratio", _1, "the run diverged when the pelvis falls below this times its start height"),
    # controller (core/control/lqp.py ControllerConfig)
    ("controller.solver", "", "QP solver of the LQP (daqp, osqp, proxqp)"),
    ("controller.solver_interface", "", "call the solver natively or through qpsolvers"),
    ("controller.solver_tolerance", _1, "solver tolerance (daqp primal tolerance; osqp/proxqp eps_abs)"),
    ("controller.warm_start", "", "start each QP from the previous solution"),
    ("controller.friction", _1, "friction coefficient the controller assumes (at most physics.friction)"),
    ("controller.fz_min", "N", "minimum normal force at each contact point (sole corner)"),
    ("controller.contact_kd", "1/s", "damping of residual foot velocity in the contact rows"),
    ("controller.joint_limit_horizon", "s", "horizon over which joint limits bound the acceleration"),
    ("controller.relax_weight", _1, "weight of the slack that relaxes an infeasible hard problem"),
    ("controller.regularization", _1, "Tikhonov regularisation on the QP variables"),
    ("controller.bound_tolerance", "N·m", "solver violations of the torque bounds above this are logged"),
    ("controller.frame_tasks", "", "names of the frame position tasks (hands, head) of the LQP"),
    ("controller.tasks.com.target", "m", "centre-of-mass target in world axes ([] = the initial CoM)"),
    ("controller.tasks.posture.weight_of.*", _1, "posture task weight of this coordinate"),
    ("controller.tasks.com.offset", "m", "CoM target as an offset from this operator's initial CoM, world axes"),
    ("controller.tasks.posture.yield_time", "s", "time constant with which the constrained controller's "
     "posture reference follows the reached posture while a fatigued bound binds (0 = off)"),
    ("controller.adaptation.tasks", "", "motion tasks whose null space the posture adaptation keeps "
     "([] = every motion task; the feet are always kept)"),
    ("controller.tasks.*.type", "", "task class (core/control/tasks.py TASK_TYPES): frame, or frame_axes "
     "(the default when axes or relative_to are set)"),
    ("controller.tasks.*.frame", "", "model frame the task moves (e.g. grip_r)"),
    ("controller.tasks.*.axes", "", "world axes the task controls ([] = all three; e.g. [z] for a height)"),
    ("controller.tasks.*.relative_to", "", "frame whose motion the target follows ('' = fixed in the world)"),
    ("controller.tasks.*.target", "m", "target position in world axes ([] = the initial position)"),
    ("controller.tasks.*.orientation_weight", _1, "cost weight of the task frame's orientation error"),
    ("controller.tasks.contact_forces.weight", _1, "cost weight pulling the contact forces towards an even share "
     "of m·g; keep it at most 1e-4: larger weights resist the CoP shifts balance needs (at 1e-3 the body falls "
     "under the 15 N push)"),
    ("controller.tasks.torque.weight", _1, "cost weight of the torque regularisation Σ (τ_i / effort_limit_i)²"),
    ("controller.tasks.*.weight", _1, "cost weight of this task in the LQP"),
    ("controller.tasks.*.kp", "1/s²", "stiffness of the task's PD acceleration reference"),
    ("controller.tasks.*.kd", "1/s", "damping of the task's PD acceleration reference"),
    # fatigue (core/model/fatigue.py FatigueConfig: 3CC, Xia & Frey-Law 2008; Looft et al. 2018)
    ("fatigue.groups.trapezius.F", "1/s", "3CC fatigue rate F of the girdle elevators: no published fit, the "
     "shoulder row scaled to the endurance time of Hummel et al. 2005 (360 s at 30 % MVC); unit map only"),
    ("fatigue.groups.trapezius.R", "1/s", "3CC recovery rate R of the girdle elevators: the shoulder row scaled "
     "like F (keeps its fatigue threshold R/(F+R))"),
    ("fatigue.groups.general.[FR]", "1/s", "3CC rate of MyoSuite's pooled row (not in Frey-Law et al. 2012, "
     "not traceable to a publication; no coordinate uses it by default)"),
    ("fatigue.groups.*.F", "1/s", "3CC fatigue rate F of this joint group (Frey-Law et al. 2012)"),
    ("fatigue.groups.*.R", "1/s", "3CC recovery rate R of this joint group (Frey-Law et al. 2012)"),
    ("fatigue.groups.*.r", _1, "rest recovery multiplier r of this joint group (Looft et al. 2018; "
     "values: Looft & Frey-Law 2020)"),
    ("fatigue.group_of.*", "", "3CC joint group whose rates this coordinate uses"),
    ("fatigue.units.*.directions", "", "coordinate directions (e.g. arm_flex_r+) this muscle-group unit serves"),
    ("fatigue.units.*.row", "", "3CC group whose F, R, r this unit uses (default: its first coordinate's)"),
    ("fatigue.exertion.units", "", "3CC units the Borg CR-10 proxy rates (unit names, e.g. deltoid_ant_mid_r, "
     "or arm_rot_r+ for a direction in no unit; or 'all')"),
    ("fatigue.coordinates", "", "coordinates whose capacity fatigues (names, 'all' or 'none')"),
    ("fatigue.imposed.coordinates", "", "coordinates whose capacity follows the imposed 3CC curve"),
    ("fatigue.imposed.load", _1, "constant target load of the imposed curve, fraction of MVC"),
    ("fatigue.imposed.start", "s", "sim time at which the imposed exertion starts"),
    ("fatigue.rest_rule", "", "when a direction counts as resting (target_zero|active_above_target)"),
    ("fatigue.rest_threshold", _1, "target load below which a direction rests, fraction of MVC"),
    ("fatigue.L_D", "1/s", "3CC controller gain L_D, development of activation (Xia & Frey-Law 2008)"),
    ("fatigue.L_R", "1/s", "3CC controller gain L_R, relaxation of activation (Xia & Frey-Law 2008)"),
    # strength (core/model/strength.py StrengthConfig)
    ("strength.backend", "", "maximum torque model: analytic table or an OpenSim model"),
    ("strength.floor", _1, "maximum torque never below this fraction of its peak, any angle or speed"),
    ("strength.scale_of.*", _1, "factor on this coordinate's maximum torque"),
    ("strength.scale", _1, "factor on every maximum torque"),
    ("strength.velocity_dependence", "", "maximum torque depends on joint speed (torque-velocity curve)"),
    ("strength.eccentric_slope_ratio", _1, "eccentric over concentric slope of the torque-velocity curve at 0"),
    ("strength.age", "years", "age of the operator (Harbo et al. 2012 regressions)"),
    ("strength.opensim.model", "", "OpenSim .osim file of the opensim backend"),
    ("strength.opensim.resolution", "rad", "angle grid of the tabulated OpenSim torque"),
    ("strength.opensim.scale_to_operator", "", "scale the OpenSim model's torques to the operator"),
    # motor noise (core/simulation/motor_noise.py)
    ("motor_noise.enabled", "", "add signal-dependent motor noise where the body receives the torque (false: the "
     "body receives the command bit for bit)"),
    ("motor_noise.seed", "", "seed of the noise generator (same seed, same run)"),
    ("motor_noise.signal_dependent", _1, "k: noise SD per unit |torque| of the command (Harris & Wolpert 1998; "
     "coefficient of Fischer et al. 2021 after van Beers et al. 2004)"),
    ("motor_noise.constant_of.*", "N·m", "constant noise SD of this coordinate"),
    ("motor_noise.constant", "N·m", "c: constant noise SD of every coordinate (a choice, unverified)"),
    ("motor_noise.time_constant", "s", "T of the first-order muscle-like low-pass of the noise (Thelen 2003: "
     "activation 0.015, deactivation 0.05 s)"),
    ("motor_noise.coordinates", "", "coordinates that get noise (names, 'all' or 'none')"),
    # perturbations (core/simulation/perturbation.py)
    ("perturbations.names", "", "names of the scheduled external wrenches"),
    ("perturbations.input_frames", "", "bodies that accept wrenches on /dhm/external_wrench_input"),
    ("perturbations.*.frame", "", "body frame the wrench acts on"),
    ("perturbations.*.force", "N", "force of the wrench in world axes"),
    ("perturbations.*.torque", "N·m", "torque of the wrench in world axes"),
    ("perturbations.*.start", "s", "sim time the wrench starts"),
    ("perturbations.*.ramp", "s", "time the wrench takes to reach its full value"),
    ("perturbations.*.hold", "s", "time the wrench is held at its full value"),
    ("perturbations.*.release", "s", "time the wrench takes to fall back to zero"),
    # task (core/control/task_plan.py)
    ("task.phases", "", "names of the task's phases"),
    ("task.cycle", "", "phases of one cycle, in order"),
    ("task.cycles", "", "cycles to run (0: until sim.duration or the stop criterion)"),
    ("task.stop.criterion", "", "when the task ends early (none|target_miss|exertion)"),
    ("task.stop.threshold", _1, "Borg CR-10 proxy at which the exertion criterion ends the task"),
    ("task.stop.tolerance", "m", "a target counts as missed beyond this distance"),
    ("task.stop.cycles", "", "consecutive missed cycles that end the task"),
    ("task.stop.tasks", "", "hands whose targets the stop criterion checks"),
    ("task.*.duration", "s", "duration of this phase"),
    ("task.*.force.frame", "", "body frame the phase's force acts on"),
    ("task.*.force.magnitude", "N", "magnitude of the phase's force"),
    ("task.*.force.direction", _1, "direction of the phase's force in world axes (normalised)"),
    ("task.*.force.ramp", "s", "time the phase's force takes to rise"),
    ("task.*.force.release", "s", "time the phase's force takes to fall back at the phase end"),
    ("task.*.move_time", "s", "time the hand takes to reach this target (minimum jerk)"),
    ("task.*.origin", "", "landmark the target is relative to (world, shoulder_r ...)"),
    ("task.*.offset", "m", "target offset from its origin in world axes"),
    ("task.*.scaled_offset", _1, "target offset in units of the scale length"),
    ("task.*.scale", "", "body length (landmark) the scaled offset is measured in"),
    ("task.*.orientation_rpy", "rad", "target orientation of the hand, roll pitch yaw"),
    # ergonomics (core/analysis/ergonomics/settings.py; used by analyze and report; docs/guide/ergonomics.md)
    ("ergonomics.neutral_deg", "deg", "within this angle a joint counts as neutral / upright / not extended (wrist "
     "neutral, trunk erect, neck in extension): an observer's resolution; a continuous model is never exactly at 0"),
    ("ergonomics.flag_deg", "deg", "twist, side-bend and wrist deviation count from this angle: EN 1005-4's "
     "\"clearly visible\" threshold for trunk side-bend and twist"),
    ("ergonomics.abduction_deg", "deg", "upper arm abducted from this angle out of the sagittal plane: the width "
     "of RULA's neutral upper-arm band"),
    ("ergonomics.shoulder_raise_deg", "deg", "shoulder raised from this sternoclavicular elevation: a quarter of "
     "the model's elevation range (a modelling choice; no published threshold)"),
    ("ergonomics.arm_rotation_deg", "deg", "REBA arm rotated from this humeral rotation: half the "
     "external-rotation range (a modelling choice)"),
    ("ergonomics.wrist_twist_end_deg", "deg", "wrist twist at or near the end of range from this angle: three "
     "quarters of the model's pronation/supination range"),
    ("ergonomics.out_to_side_m", "m", "lower arm out to the side when the hand is this far outward of the shoulder"),
    ("ergonomics.balanced_fraction", _1, "RULA legs balanced when each foot carries at least this weight fraction"),
    ("ergonomics.support_fraction", _1, "REBA bilateral weight bearing when each foot carries at least this "
     "fraction (less: feather weight-bearing, unilateral)"),
    ("ergonomics.arm_supported", "", "upper arm supported or person leaning (RULA/REBA -1)"),
    ("ergonomics.coupling", "", "REBA coupling of the load: good 0, fair 1, poor 2, unacceptable 3"),
    ("ergonomics.static", "", "posture held (RULA muscle use, REBA static +1, ISO 11226 applied): auto = the run "
     "has no task cycles and lasts more than 1 min, true or false"),
    ("ergonomics.repeated", "", "action repeated 4/min or more (RULA muscle use, REBA +1): auto = task cycles at "
     "4/min or more, true or false"),
    ("ergonomics.rapid_changes", "", "REBA rapid large-range changes or unstable base (+1); fatigue-dhm ergonomics "
     "--rapid-changes"),
    ("ergonomics.shock", "", "load with shock or rapid build-up (RULA force 3, REBA load +1)"),
    ("ergonomics.frequency_per_min", "1/min", "EN 1005-4 movement frequency; < 0: from the task cycles "
     "(/dhm/task_state), 0 without cycles"),
    ("ergonomics.sides", "", "arms assessed: auto (those with a hand task or load), r, l or both"),
)
"""(key pattern, unit, description), first match wins."""


def doc_pattern(key: str) -> str | None:
    """The pattern of :data:`PARAM_DOCS` that documents ``key`` (the first that matches), or None."""
    return next((pattern for pattern, _, _ in PARAM_DOCS if fnmatchcase(key, pattern)), None)


def param_doc(key: str) -> ParamDoc | None:
    """The unit and description of ``key`` from :data:`PARAM_DOCS`, or None."""
    pattern = doc_pattern(key)
    return None if pattern is None else next(ParamDoc(u, d) for p, u, d in PARAM_DOCS if p == pattern)
