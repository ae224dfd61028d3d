"""Work tasks that move: phases, hand targets, force exertions, cycles and a stop criterion.

A ``task`` section of the scenario's ``ros__parameters`` file (flat names as everywhere)::

    task:
      phases: [reach, push, back]      # phase names; the index of a phase in this list is
                                       # the `phase` field of /dhm/task_state
      cycle: [reach, push, back]       # one cycle, phases by name (repeats allowed);
                                       # default: the phase list in order
      cycles: 0                        # cycles to run, 0 = until the stop criterion or sim.duration
      reach:
        duration: 2.0                  # s (> 0; rounded to whole control steps)
        hand_r:                        # a frame task of the controller (controller.frame_tasks)
          origin: elbow_r              # a landmark of the operator (core/model/landmarks.py) or world
          offset: [0.40, 0.0, 0.0]     # m, world axes, added to the origin
          scaled_offset: [0.0, 0.0, 0.0]   # in units of `scale`, world axes, added too
          scale: arm_length            # a length landmark; without _r/_l: the side of the frame
          orientation_rpy: [0, 0, 0]   # optional: target orientation (rad, roll pitch yaw, world);
                                       # tracked when controller.tasks.hand_r.orientation_weight > 0
          move_time: 2.0               # s of the minimum-jerk movement (default: the phase duration)
      push:
        duration: 3.0                  # hand_r not named: held at its last target
        force:                         # external force on a body during the phase
          frame: grip_r                # a frame of the human model (required)
          magnitude: 40.0              # N
          direction: [-1.0, 0.0, 0.0]  # world axes, the force ON the body: pushing forward
                                       # with the hand is a reaction force towards -x
          ramp: 0.3                    # s of linear rise at the phase start
          release: 0.3                 # s of linear fall before the phase end (default: ramp)
      stop:
        criterion: target_miss         # none | target_miss | exertion
        tolerance: 0.03                # m (target_miss)
        cycles: 3                      # consecutive cycles (target_miss)
        tasks: [hand_r]                # frame tasks whose misses count (default: all)
        threshold: 8.0                 # Borg CR-10 (exertion; default 8)

A phase that names a frame task moves its reference along a minimum-jerk path
(core/control/min_jerk.py) from wherever the frame is at the phase start to the target, in
``move_time``, then holds it; a phase that does not name it holds the last target (or the
initial position). Timing is on the step grid: step k is in the phase that contains
t = k·dt, ``phase_time`` = (k − first step of the phase)·dt.

Stop criterion ("exhaustion"). The Fuller et al. 2009 / Côté-lab protocols stop when the
subject rates Borg CR-10 = 8 (shared/research/tasks-variability-population.md §1); the
model has no perception, so the criterion is the one the 3CC literature uses for
endurance: the moment the task can no longer be performed as prescribed (Frey-Law, Looft &
Heitsman 2012, J Biomech 45:1803: endurance time = when the residual capacity falls below
the target load). In a movement task the constrained controller then cannot produce the
torques the reach needs and the hand falls short: ``target_miss`` stops the run when, in
``stop.cycles`` consecutive cycles, at the last step of some phase with a target the
controlled frame of one of ``stop.tasks`` is farther than ``stop.tolerance`` from it. Tolerance 3 cm and 3 cycles
are modelling choices (about the size of a pointing target; one bad cycle is not
exhaustion), parameters. It is evaluated from the state alone, so physics decides it in
the node graph exactly as the in-process loop does.

``exertion`` is the protocol's own rule on the model's Borg CR-10 proxy (core/model/exertion.py):
the run stops after the first step whose smoothed proxy is at least ``stop.threshold``
(default 8, the Fuller and Côté protocols). The fatigue stage computes the proxy of step k
after physics has published state k, so physics decides it when the command of step k
arrives (in the node graph it then waits for /dhm/exertion of the step as well): the run
has k + 1 steps, as when target_miss holds at state k.

Validation (:class:`~fatigue_dhm_ros.core.config.params.ParameterError` naming the key, before
anything runs): unknown keys, an empty or duplicated phase list, a cycle naming an unknown
phase, a non-positive duration or move time, an unknown frame task ("hand"), landmark or
body, a force without a frame or with a zero direction, a target farther from the shoulder
of its side than the arm can reach (the frame's distance from the shoulder with the arm
straight, core/model/landmarks.py).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from ..config.params import ParameterError, ParamReader
from ..model.exertion import EXERTION_STOP_BORG
from ..model.landmarks import LENGTHS, POINTS, Landmarks, landmarks, side_of
from .min_jerk import min_jerk, min_jerk_rotation

PREFIX = "task"
STOP_CRITERIA = ("none", "target_miss", "exertion")
STOP_TOLERANCE_M = 0.03
"""Default miss tolerance: about a pointing target's size (a modelling choice, module doc)."""
STOP_CYCLES = 3
"""Default number of consecutive missed cycles before the run stops (modelling choice)."""
TARGET_KEYS = ("origin", "offset", "scaled_offset", "scale", "orientation_rpy", "move_time")
FORCE_KEYS = ("frame", "magnitude", "direction", "ramp", "release")
_TOP_KEYS = ("phases", "cycle", "cycles", "stop.criterion", "stop.tolerance", "stop.cycles", "stop.tasks",
             "stop.threshold")


@dataclass(frozen=True)
class TargetSpec:
    """A frame task's target in one phase, as written (resolved against an operator later)."""

    task: str
    origin: str = "world"
    offset: tuple = (0.0, 0.0, 0.0)
    scaled_offset: tuple = (0.0, 0.0, 0.0)
    scale: str = "arm_length"
    orientation_rpy: tuple | None = None
    move_time: float | None = None


@dataclass(frozen=True)
class PhaseForce:
    """External force on ``frame`` during a phase: trapezoid rise ``ramp``, fall ``release``."""

    frame: str
    magnitude: float
    direction: tuple            # unit vector, world
    ramp: float = 0.0
    release: float = 0.0

    def scale(self, phase_time: float, duration: float) -> float:
        """Fraction of the magnitude at ``phase_time`` into a phase of ``duration`` s."""
        if phase_time < 0.0 or phase_time >= duration:
            return 0.0
        up = 1.0 if self.ramp <= 0.0 else min(1.0, phase_time / self.ramp)
        left = duration - phase_time
        down = 1.0 if self.release <= 0.0 else min(1.0, left / self.release)
        return min(up, down)


@dataclass(frozen=True)
class Phase:
    name: str
    index: int                  # in the phase list (the `phase` field of /dhm/task_state)
    duration: float             # s, = steps · dt
    steps: int
    targets: tuple = ()         # TargetSpec per named frame task
    force: PhaseForce | None = None


@dataclass(frozen=True)
class StopCriterion:
    criterion: str = "none"
    tolerance: float = STOP_TOLERANCE_M
    cycles: int = STOP_CYCLES
    tasks: tuple = ()           # frame tasks whose misses count (default: every task with a target)
    threshold: float = EXERTION_STOP_BORG   # Borg CR-10 of the exertion criterion

    def exertion_reason(self, step: int, exertion, unit_names) -> str | None:
        """The stop reason when the criterion is ``exertion`` and the smoothed Borg proxy of
        ``exertion`` (a /dhm/exertion payload, names.EXERTION_FIELDS) reaches the threshold."""
        borg, _raw, limiting = (float(v) for v in exertion)
        if self.criterion != "exertion" or borg < self.threshold:
            return None
        i = int(limiting)
        unit = unit_names[i] if 0 <= i < len(unit_names) else f"unit {i}"
        return (f"exertion: the Borg CR-10 proxy reached {borg:.2f} >= {self.threshold:g} at step {step} "
                f"({LIMITING_UNIT} {unit})")


LIMITING_UNIT = "limiting unit"
"""What an exertion stop reason puts before the unit that set it (:meth:`StopCriterion.exertion_reason`)."""


def stop_unit(reason: str | None) -> str | None:
    """The muscle-group unit an exertion stop ``reason`` names, None for any other reason."""
    if not reason or LIMITING_UNIT not in reason:
        return None
    return reason.split(LIMITING_UNIT, 1)[1].strip(" )") or None


@dataclass(frozen=True)
class TaskSpec:
    """The parsed ``task`` section (no operator needed): phases, cycle, timing, forces, stop."""

    phases: tuple
    cycle: tuple                # phase indices of one cycle
    cycles: int                 # 0 = unlimited
    dt: float
    stop: StopCriterion
    cycle_steps: int = field(init=False)
    _starts: tuple = field(init=False, repr=False)

    def __post_init__(self):
        starts, k = [], 0
        for j in self.cycle:
            starts.append(k)
            k += self.phases[j].steps
        object.__setattr__(self, "cycle_steps", k)
        object.__setattr__(self, "_starts", tuple(starts))

    @property
    def cycle_duration(self) -> float:
        return self.cycle_steps * self.dt

    @property
    def end_step(self) -> int | None:
        """Steps of the whole task (``cycles`` × cycle), None when unlimited."""
        return self.cycles * self.cycle_steps if self.cycles else None

    def locate(self, step: int) -> tuple[int, int, int, int]:
        """(cycle, position in the cycle, phase index, step within the phase) of ``step``."""
        c, k = divmod(int(step), self.cycle_steps)
        pos = len(self._starts) - 1
        while self._starts[pos] > k:
            pos -= 1
        return c, pos, self.cycle[pos], k - self._starts[pos]

    def task_state(self, step: int) -> np.ndarray:
        """(3,) cycle, phase, phase_time (s): the /dhm/task_state payload of ``step``."""
        c, _, j, ks = self.locate(step)
        return np.array([float(c), float(j), ks * self.dt])

    def phase_bounds(self, cycle: int, pos: int) -> tuple[int, int]:
        """First and one-past-last step of position ``pos`` of ``cycle``."""
        s0 = cycle * self.cycle_steps + self._starts[pos]
        return s0, s0 + self.phases[self.cycle[pos]].steps

    @property
    def force_frames(self) -> tuple:
        out: list[str] = []
        for p in self.phases:
            if p.force is not None and p.force.frame not in out:
                out.append(p.force.frame)
        return tuple(out)

    def forces(self) -> list["TaskForce"]:
        """One perturbation-like wrench source per force frame (core/simulation/perturbation.py)."""
        return [TaskForce(self, f) for f in self.force_frames]


class TaskForce:
    """The task's force on one frame as a function of time (``frame``, ``force(t)``): a wrench
    source of core/simulation/perturbation.py's schedule, added to the scheduled perturbations."""

    def __init__(self, spec: TaskSpec, frame: str):
        self.spec, self.frame, self.name = spec, frame, f"task:{frame}"
        self._per_phase = {p.index: p.force for p in spec.phases if p.force is not None and p.force.frame == frame}

    def force(self, t: float) -> np.ndarray:
        """World force (3,) N on the frame at time ``t``."""
        spec = self.spec
        step = int(round(t / spec.dt))
        if spec.end_step is not None and step >= spec.end_step:
            return np.zeros(3)
        _, _, j, ks = spec.locate(step)
        f = self._per_phase.get(j)
        if f is None:
            return np.zeros(3)
        s = f.scale(ks * spec.dt, spec.phases[j].duration)
        return s * f.magnitude * np.asarray(f.direction)


def _vec3(r: ParamReader, key: str, default) -> tuple:
    return tuple(r.numbers(key, default, length=3))


def has_task_section(flat) -> bool:
    """Whether the flat parameters ``flat`` hold a ``task`` section."""
    return any(k.startswith(PREFIX + ".") for k in flat)


def parse_task(flat, dt: float, frame_tasks) -> TaskSpec | None:
    """The ``task`` section of ``flat`` (None when absent); ``frame_tasks``: names of the
    controller's frame tasks (the "hands" a phase may move). ParameterError naming the key."""
    if not has_task_section(flat):
        return None
    r = ParamReader(flat, PREFIX)
    frame_tasks = tuple(frame_tasks)
    names = r.strings("phases")
    if not names:
        raise ParameterError(f"parameter '{PREFIX}.phases' must list at least one phase")
    if len(set(names)) != len(names):
        raise ParameterError(f"parameter '{PREFIX}.phases' lists a phase twice: {names}")
    for n in names:
        if n in ("phases", "cycle", "cycles", "stop") or "." in n:
            raise ParameterError(f"parameter '{PREFIX}.phases': '{n}' is reserved or not a plain name")
    cycle_names = r.strings("cycle", list(names))
    if not cycle_names:
        raise ParameterError(f"parameter '{PREFIX}.cycle' must name at least one phase")
    for n in cycle_names:
        if n not in names:
            raise ParameterError(f"parameter '{PREFIX}.cycle': unknown phase '{n}' (phases: {', '.join(names)})")
    cycles = r.integer("cycles", 0, minimum=0)
    stop = StopCriterion(
        criterion=r.string("stop.criterion", "none", choices=STOP_CRITERIA),
        tolerance=r.number("stop.tolerance", STOP_TOLERANCE_M, minimum=0.0, exclusive_minimum=True),
        cycles=r.integer("stop.cycles", STOP_CYCLES, minimum=1),
        tasks=tuple(r.strings("stop.tasks", list(frame_tasks))),
        threshold=r.number("stop.threshold", EXERTION_STOP_BORG, minimum=0.0, maximum=10.0, exclusive_minimum=True))
    for t in stop.tasks:
        if t not in frame_tasks:
            raise ParameterError(f"parameter '{PREFIX}.stop.tasks': unknown hand '{t}' (the controller's "
                                 f"frame tasks, controller.frame_tasks: {', '.join(frame_tasks)})")
    known = list(_TOP_KEYS)
    phases = []
    for i, n in enumerate(names):
        duration = r.number(f"{n}.duration")
        if duration <= 0.0:
            raise ParameterError(f"parameter '{PREFIX}.{n}.duration' must be > 0 s, got {duration}")
        steps = int(round(duration / dt))
        if steps < 1:
            raise ParameterError(f"parameter '{PREFIX}.{n}.duration' = {duration} s is shorter than "
                                 f"one control step (sim.dt = {dt} s)")
        known.append(f"{n}.duration")
        targets = []
        sub = {k.split(".")[2] for k in flat if k.startswith(f"{PREFIX}.{n}.") and k.count(".") >= 3}
        for t in sorted(sub - {"force"}):
            if t not in frame_tasks:
                raise ParameterError(f"parameter '{PREFIX}.{n}.{t}': unknown hand '{t}' (the controller's "
                                     f"frame tasks, controller.frame_tasks: {', '.join(frame_tasks)})")
        for t in frame_tasks:
            if not any(k.startswith(f"{PREFIX}.{n}.{t}.") for k in flat):
                continue
            p = f"{n}.{t}."
            rpy = _vec3(r, p + "orientation_rpy", None) if r.has(p + "orientation_rpy") else None
            move = r.number(p + "move_time", duration)
            if not 0.0 < move <= duration + 1e-12:
                raise ParameterError(f"parameter '{PREFIX}.{p}move_time' must be in (0, {duration}] s, got {move}")
            origin = r.string(p + "origin", "world")
            if origin not in POINTS:
                raise ParameterError(f"parameter '{PREFIX}.{p}origin': unknown landmark '{origin}' "
                                     f"(landmarks: {', '.join(sorted(POINTS))})")
            scale = r.string(p + "scale", "arm_length")
            if scale not in LENGTHS and f"{scale}_r" not in LENGTHS:
                raise ParameterError(f"parameter '{PREFIX}.{p}scale': unknown landmark '{scale}' (lengths: "
                                     f"{', '.join(sorted(LENGTHS))}; per-side ones also without _r/_l)")
            targets.append(TargetSpec(t, origin, _vec3(r, p + "offset", [0.0] * 3),
                                      _vec3(r, p + "scaled_offset", [0.0] * 3), scale, rpy, move))
            known += [p + k for k in TARGET_KEYS]
        force = None
        if any(k.startswith(f"{PREFIX}.{n}.force.") for k in flat):
            p = f"{n}.force."
            if not r.has(p + "frame"):
                raise ParameterError(f"parameter '{PREFIX}.{p}frame' is required: a force needs the body "
                                     "frame it acts on")
            d = np.array(_vec3(r, p + "direction", None))
            norm = float(np.linalg.norm(d))
            if norm < 1e-9:
                raise ParameterError(f"parameter '{PREFIX}.{p}direction' must be a non-zero vector")
            ramp = r.number(p + "ramp", 0.0, minimum=0.0)
            force = PhaseForce(r.string(p + "frame"), r.number(p + "magnitude", minimum=0.0),
                               tuple(d / norm), ramp, r.number(p + "release", ramp, minimum=0.0))
            if force.ramp + force.release > steps * dt + 1e-12:
                raise ParameterError(f"parameter '{PREFIX}.{p}ramp' + release exceed the phase duration")
            known += [p + k for k in FORCE_KEYS]
        phases.append(Phase(n, i, steps * dt, steps, tuple(targets), force))
    r.check_no_unknown(known)
    return TaskSpec(tuple(phases), tuple(names.index(n) for n in cycle_names), cycles, float(dt), stop)


# --------------------------------------------------------------------------- operator


@dataclass(frozen=True)
class Target:
    """A resolved target: world position (m), optional rotation, of one frame task in a phase."""

    task: str
    frame: str
    position: np.ndarray
    rotation: np.ndarray | None
    move_time: float


@dataclass(frozen=True)
class TaskPlan:
    """A :class:`TaskSpec` resolved against one operator: world targets per phase."""

    spec: TaskSpec
    frames: dict                # frame task -> controlled frame
    targets: dict               # phase index -> {frame task: Target}
    landmarks: Landmarks
    axes: dict = field(default_factory=dict)   # frame task -> world axes it controls (absent: all three)

    @classmethod
    def build(cls, spec: TaskSpec, human, frames: dict, key_prefix: str = PREFIX,
              axes: dict | None = None) -> "TaskPlan":
        """Resolve the targets against ``human``; ParameterError for an unknown frame or body
        and for a target out of reach. ``axes``: frame task -> axis indices of a partial task
        (controller.tasks.<name>.axes): its miss is measured along those axes only."""
        lm = landmarks(human)
        model = human.model
        for p in spec.phases:
            if p.force is not None and not model.existFrame(p.force.frame):
                raise ParameterError(f"parameter '{key_prefix}.{p.name}.force.frame': the human model "
                                     f"has no body or frame '{p.force.frame}'")
        out: dict[int, dict] = {}
        for p in spec.phases:
            out[p.index] = {}
            for ts in p.targets:
                frame = frames[ts.task]
                key = f"{key_prefix}.{p.name}.{ts.task}"
                if not model.existFrame(frame):
                    raise ParameterError(f"parameter '{key}': the frame task's frame '{frame}' is not in "
                                         "the human model")
                pos = lm.point(ts.origin) + np.asarray(ts.offset)
                if any(ts.scaled_offset):
                    length = ts.scale
                    if length not in lm.lengths:
                        side = side_of(frame) or side_of(ts.origin)
                        if side is None:
                            raise ParameterError(f"parameter '{key}.scale': '{length}' needs a side and neither "
                                                 f"the frame '{frame}' nor the origin '{ts.origin}' has one")
                        length = f"{length}_{side}"
                    pos = pos + lm.length(length) * np.asarray(ts.scaled_offset)
                _check_reach(lm, human, frame, pos, key)
                rot = None
                if ts.orientation_rpy is not None:
                    rot = pin.rpy.rpyToMatrix(*ts.orientation_rpy)
                pos.flags.writeable = False
                out[p.index][ts.task] = Target(ts.task, frame, pos, rot, ts.move_time)
        partial = {t: tuple(a) for t, a in (axes or {}).items() if tuple(a) != (0, 1, 2)}
        return cls(spec, dict(frames), out, lm, partial)

    def miss(self, task: str, position: np.ndarray, target: np.ndarray) -> float:
        """Distance (m) of a frame task's frame from its target, along the axes it controls."""
        d = np.asarray(position) - target
        axes = self.axes.get(task)
        return float(np.linalg.norm(d if axes is None else d[list(axes)]))


def _check_reach(lm: Landmarks, human, frame: str, pos: np.ndarray, key: str) -> None:
    """ParameterError when ``pos`` is farther from the shoulder of the frame's side than the
    frame is with the arm straight (frames on an arm only; other frames are not checked)."""
    side = side_of(frame)
    if side is None:
        return
    model = human.model
    fid = model.getFrameId(frame)
    arm = [model.getJointId(f"{c}_{side}") for c in ("arm_flex", "elbow_flex", "wrist_flex")]
    joint = model.frames[fid].parentJoint
    on_arm = any(joint >= j for j in arm) and _descends(model, joint, arm[0])
    if not on_arm:
        return
    data = model.createData()
    pin.framesForwardKinematics(model, data, human.standing_configuration({}))
    shoulder = lm.point(f"shoulder_{side}")
    reach = float(np.linalg.norm(data.oMf[fid].translation - shoulder))
    dist = float(np.linalg.norm(pos - shoulder))
    if dist > reach + 1e-6:
        raise ParameterError(f"parameter '{key}': target {np.round(pos, 3).tolist()} m is out of reach for this "
                             f"operator: {dist:.3f} m from the shoulder_{side} landmark, the frame '{frame}' "
                             f"reaches {reach:.3f} m with the arm straight")


def _descends(model, joint: int, ancestor: int) -> bool:
    while joint > 0:
        if joint == ancestor:
            return True
        joint = model.parents[joint]
    return False


# --------------------------------------------------------------------------- runtime


class TaskRunner:
    """The task as one stage sees it, step by step: frame references and the stop decision.

    Each stage that needs the task (the controllers for the references, physics for the
    stop) owns one runner and calls :meth:`update` with every state in step order; the
    runner's outputs depend on the step index and the state only, so every stage, in one
    process or in the node graph, computes the same bits.
    """

    def __init__(self, plan: TaskPlan, human, q0):
        self.plan = plan
        self.spec = plan.spec
        self.model = human.model
        self.data = self.model.createData()
        self.fids = {t: self.model.getFrameId(f) for t, f in plan.frames.items()}
        pin.framesForwardKinematics(self.model, self.data, np.asarray(q0, float))
        # per frame task: (p0, R0, target, start step, phase key) of the current segment
        self._hold = {t: (self.data.oMf[fid].translation.copy(), self.data.oMf[fid].rotation.copy())
                      for t, fid in self.fids.items()}
        self._segment: dict[str, tuple] = {}
        self._phase_key = None
        self.misses: dict[tuple[int, int], dict[str, float]] = {}   # (cycle, pos) -> {task: m}
        self._missed_run = 0
        self._checked = -1          # last step check_stop evaluated (it is idempotent per step)
        self.stop_reason: str | None = None

    def _placements(self, q):
        pin.framesForwardKinematics(self.model, self.data, q)
        return self.data.oMf

    def update(self, step: int, q) -> dict[str, tuple]:
        """References at ``step`` for the frame tasks the task moves or holds:
        {task: (p (3,), v (3,), a (3,), R or None)}, world frame. ``q``: pinocchio q of the state."""
        spec = self.spec
        c, pos, j, ks = spec.locate(step)
        key = (c, pos)
        phase_targets = self.plan.targets[j]
        if key != self._phase_key:
            # a new phase: the previous segments' targets become the holds, moving tasks
            # start where the frame is now
            for t, seg in self._segment.items():
                self._hold[t] = (seg[2].position, seg[2].rotation if seg[2].rotation is not None else seg[1])
            self._segment = {}
            if phase_targets:
                oMf = self._placements(q)
                for t, target in phase_targets.items():
                    pl = oMf[self.fids[t]]
                    self._segment[t] = (pl.translation.copy(), pl.rotation.copy(), target)
            self._phase_key = key
        out = {}
        tt = ks * spec.dt
        for t in self.fids:
            seg = self._segment.get(t)
            if seg is None:
                p, R = self._hold[t]
                z = np.zeros(3)
                out[t] = (p, z, z, R)
                continue
            p0, R0, target = seg
            p, v, a = min_jerk(p0, target.position, target.move_time, tt)
            R = None
            if target.rotation is not None:
                R = min_jerk_rotation(R0, target.rotation, target.move_time, tt)[0]
            out[t] = (p, v, a, R)
        return out

    def check_stop(self, step: int, q) -> str | None:
        """At the last step of a phase with targets, record the misses; at the last step of
        a cycle, decide the stop criterion. The reason (str) once it stops, else None."""
        if self.stop_reason is not None or step <= self._checked:
            return self.stop_reason
        self._checked = step
        spec = self.spec
        c, pos, j, ks = spec.locate(step)
        phase = spec.phases[j]
        if ks != phase.steps - 1:
            return None
        targets = self.plan.targets[j]
        if targets:
            oMf = self._placements(q)
            self.misses[(c, pos)] = {t: self.plan.miss(t, oMf[self.fids[t]].translation, tg.position)
                                     for t, tg in targets.items()}
        if pos != len(spec.cycle) - 1 or spec.stop.criterion != "target_miss":
            return None
        worst = max((m for p in range(len(spec.cycle)) for t, m in self.misses.get((c, p), {}).items()
                     if t in spec.stop.tasks), default=0.0)
        self._missed_run = self._missed_run + 1 if worst > spec.stop.tolerance else 0
        if self._missed_run >= spec.stop.cycles:
            self.stop_reason = (f"target_miss: a target missed by more than {spec.stop.tolerance} m in "
                                f"{spec.stop.cycles} consecutive cycles (cycles {c - spec.stop.cycles + 1}-{c}; "
                                f"worst miss of the last {worst * 1000:.1f} mm)")
        return self.stop_reason


def task_plan(spec: TaskSpec | None, human, controller) -> TaskPlan | None:
    """Resolve the parsed task ``spec`` (:func:`parse_task`; None: no task) for ``human``;
    ``controller``: the run's ControllerConfig, whose frame tasks are the hands."""
    if spec is None:
        return None
    frames, axes = frame_tasks_of(controller)
    return TaskPlan.build(spec, human, frames, axes=axes)


def frame_tasks_of(cfg) -> tuple[dict, dict]:
    """({frame task: controlled frame}, {frame task: world axes}) of a ControllerConfig."""
    frames = {t: tc.frame for t, tc in zip(cfg.frame_tasks, cfg.frame_task_configs)}
    axes = {t: tc.axes for t, tc in zip(cfg.frame_tasks, cfg.frame_task_configs)}
    return frames, axes


def finite_duration(spec: TaskSpec | None, duration: float) -> float:
    """The run length: ``duration`` (sim.duration) cut at the task's end when it has a cycle count."""
    if spec is None or spec.end_step is None:
        return duration
    return min(duration, spec.end_step * spec.dt)


__all__ = ["TaskSpec", "TaskPlan", "TaskRunner", "TaskForce", "Phase", "PhaseForce", "TargetSpec",
           "StopCriterion", "parse_task", "task_plan", "frame_tasks_of", "finite_duration"]
