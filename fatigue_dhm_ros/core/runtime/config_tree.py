"""The configuration tree of a run: one frozen config per component, parsed once.

:meth:`ScenarioConfig.from_params` reads the flat ``ros__parameters`` of a run (core/config/params.py)
exactly once, section by section, with the component's own reader (its ``XConfig.from_params``,
a :class:`~.params.ParamReader` that checks type and range and names the key in a
:class:`~.params.ParameterError`), and the components then receive their own config object:

- ``human``          :class:`~.human.HumanConfig`           operator size or preset
- ``sim``            :class:`SimConfig`                     control period, run length
- ``scenario``       :class:`ScenarioInfo`                  name, description, initial posture
- ``physics``        :class:`~.physics.PhysicsConfig`       contact physics
- ``perturbations``  :class:`~.perturbation.PerturbationsConfig`  scheduled and input wrenches
- ``controller``     :class:`~.controller.lqp.ControllerConfig`  LQP tasks, weights, solver
- ``task``           :class:`~.task_plan.TaskSpec` or None  phases, targets, forces, stop
- ``strength``       :class:`~.strength.StrengthConfig`     Γ_max model
- ``fatigue``        :class:`~.fatigue.FatigueConfig`       3CC-r model
- ``motor_noise``    :class:`~.motor_noise.MotorNoiseConfig`
- ``viz``            :class:`~.scene.VizConfig`             viewer topics
- ``ergonomics``     :class:`~.ergonomics.settings.ErgonomicsSettings`  (read by analyze)
- ``launch``         :class:`LaunchConfig`                  the node graph
- ``recorder``       :class:`RecorderConfig`                the recorder node's bag

Cross-section checks live here, not in a component: the task's hands are the controller's
frame tasks (``controller.frame_tasks``), the task's forces join the external wrenches of the
physics. So physics needs no controller configuration, and perturbation and task_plan get
only what they use.

Every key the tree reads is in :attr:`ScenarioConfig.keys`: a :class:`~.params.ReadKey` with
kind, default, range or choices, unit and description (:func:`documented`: the reader's own,
else core/config/param_docs.py's table by key pattern; never both). From it come the ROS parameter
descriptors of the nodes (nodes/declared.py), the generated parameter reference
(scripts/param_reference.py, docs/reference/parameters-generated.md) and
:func:`declarations` (``fatigue-dhm params --describe``).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import Any, Mapping

from ..analysis.ergonomics.settings import ErgonomicsSettings
from ..analysis.indicators import AnalysisError
from ..bagio.formats import COMPRESSIONS, STORAGE_NAMES
from ..config.param_docs import param_doc
from ..config.params import ParameterError, ParamReader, ReadKey, RecordingParams, sim_dt
from ..control.lqp import ControllerConfig
from ..control.task_plan import TaskSpec, finite_duration, has_task_section, parse_task
from ..model import names
from ..model.fatigue import FatigueConfig
from ..model.human import HumanConfig
from ..model.strength import StrengthConfig
from ..simulation.motor_noise import MotorNoiseConfig
from ..simulation.perturbation import PerturbationSchedule, PerturbationsConfig
from ..simulation.physics import PhysicsConfig
from ..viz.scene import VizConfig
from .progress import PROGRESS_PERIOD_S

TOP_LEVEL = ("human", "sim", "scenario", "physics", "perturbations", "controller", "strength",
             "fatigue", "motor_noise", "task", "launch", "recorder", "viz", "ergonomics", "use_sim_time")
"""The top-level sections of a run's parameters (``use_sim_time``: rclpy's own)."""


def check_top_level(flat: Mapping[str, Any]) -> None:
    """Raise naming the first key whose first component no part of the project reads."""
    for key in flat:
        if key.split(".", 1)[0] not in TOP_LEVEL:
            raise ParameterError(f"unknown parameter '{key}' (top-level sections: {', '.join(TOP_LEVEL)})")


@dataclass(frozen=True)
class SimConfig:
    """``sim.*``: the control period and the run length the file asks for (s)."""

    dt: float
    duration: float

    @classmethod
    def from_params(cls, flat) -> "SimConfig":
        r = ParamReader(flat, "sim")
        dt = sim_dt(r)
        duration = r.number("duration", 60.0, minimum=0.0, exclusive_minimum=True, unit="s",
                            description="simulated time of the run")
        r.check_no_unknown()
        return cls(dt, duration)


@dataclass(frozen=True)
class ScenarioInfo:
    """``scenario.*``: name, free description and initial posture ({coordinate: rad}; the
    range of motion is the operator's, checked when the scenario builds its human)."""

    name: str = "unnamed"
    description: str = ""
    initial_posture: tuple = ()          # ((coordinate, rad), ...) in the file's order

    @classmethod
    def from_params(cls, flat) -> "ScenarioInfo":
        r = ParamReader(flat, "scenario")
        name = r.string("name", cls.name)
        description = r.string("description", cls.description)
        posture = []
        for key in flat:
            if key.startswith("scenario.initial_posture."):
                coord = key.rsplit(".", 1)[1]
                if coord not in names.COORDINATES:
                    raise ParameterError(f"parameter '{key}': '{coord}' is not a coordinate "
                                         f"(names as in OpenSim, e.g. elbow_flex_r)")
                posture.append((coord, r.number(f"initial_posture.{coord}")))
        r.check_no_unknown()
        return cls(name, description, tuple(posture))


@dataclass(frozen=True)
class LaunchConfig:
    """``launch.*``: the node graph (nodes/base.py module doc)."""

    record: bool = False
    viewer: bool = False
    timeout: float = 30.0
    ready_timeout: float = 120.0
    qos_depth: int = 1000
    executor: str = "events"
    progress_period: float = PROGRESS_PERIOD_S
    state_bundle: bool = True
    clock_decimation: int = 10

    @classmethod
    def from_params(cls, flat) -> "LaunchConfig":
        r = ParamReader(flat, "launch")
        d = cls
        cfg = cls(
            record=r.boolean("record", d.record, description="a recorder_node is part of the graph"),
            viewer=r.boolean("viewer", d.viewer, description="a viewer_node is part of the graph "
                             "(live markers and wrenches; the recorder records them)"),
            timeout=r.number("timeout", d.timeout, minimum=0.0, exclusive_minimum=True, unit="s",
                             description="wall time a stage waits for an input of a step"),
            ready_timeout=r.number("ready_timeout", d.ready_timeout, minimum=0.0, exclusive_minimum=True,
                                   unit="s", description="wall time physics waits for the graph handshake"),
            qos_depth=r.integer("qos_depth", d.qos_depth, minimum=1, unit="messages",
                                description="keep_last depth of the loop topics"),
            executor=r.string("executor", d.executor, choices=("events", "single"),
                              description="rclpy executor of the node (events or single-threaded)"),
            progress_period=r.number("progress_period", d.progress_period, minimum=0.0, exclusive_minimum=True,
                                     unit="s", description="wall time between two progress lines"),
            state_bundle=r.boolean(
                "state_bundle", d.state_bundle,
                description="physics also sends each state as one bundle, which the controllers and the recorder "
                            "read instead of the four state topics (false: they read the contract topics, as "
                            "when a bag player or another node publishes them)"),
            clock_decimation=r.integer(
                "clock_decimation", d.clock_decimation, minimum=1, unit="steps",
                description="/clock every N-th step (the nodes' sim-time clocks serve logs; every message carries "
                            "its step's stamp); the fatigued bounds physics reports come at the same rate"))
        r.check_no_unknown()
        return cfg


@dataclass(frozen=True)
class RecorderConfig:
    """``recorder.*``: the bag of the recorder node (``path`` is required there, '' elsewhere)."""

    path: str = ""
    storage: str = "mcap"
    compression: str = "none"

    @classmethod
    def from_params(cls, flat) -> "RecorderConfig":
        r = ParamReader(flat, "recorder")
        cfg = cls(path=r.string("path", cls.path, description="bag directory the recorder node creates "
                                "(required by the recorder node)"),
                  storage=r.string("storage", cls.storage, choices=STORAGE_NAMES,
                                   description="rosbag2 storage plugin of the bag"),
                  compression=r.string("compression", cls.compression, choices=COMPRESSIONS,
                                       description="compression of the bag's mcap chunks"))
        r.check_no_unknown()
        if cfg.compression != "none" and cfg.storage != "mcap":
            raise ParameterError(f"parameter 'recorder.compression' = {cfg.compression} needs recorder.storage "
                                 f"mcap, got {cfg.storage}")
        return cfg

    def require_path(self) -> str:
        """The bag directory; ParameterError naming ``recorder.path`` when none is given."""
        if not self.path:
            raise ParameterError("parameter 'recorder.path' is required")
        return self.path


def documented(read: ReadKey) -> ReadKey:
    """``read`` with its description and unit: the reader's own, else those of
    core/config/param_docs.py's table (the first pattern that matches the key)."""
    if read.description and read.unit:
        return read
    doc = param_doc(read.key)
    if doc is None:
        return read
    return replace(read, description=read.description or doc.description, unit=read.unit or doc.unit)


@dataclass(frozen=True)
class ScenarioConfig:
    """The typed configuration of a run (module doc): built once by :meth:`from_params`."""

    params: Mapping[str, Any] = field(repr=False)   # the flat parameters read (a bag stores them)
    sim: SimConfig
    scenario: ScenarioInfo
    human: HumanConfig
    physics: PhysicsConfig
    perturbations: PerturbationsConfig
    controller: ControllerConfig
    task: TaskSpec | None
    strength: StrengthConfig
    fatigue: FatigueConfig
    motor_noise: MotorNoiseConfig
    viz: VizConfig
    ergonomics: ErgonomicsSettings
    launch: LaunchConfig
    recorder: RecorderConfig
    keys: Mapping[str, ReadKey] = field(repr=False, compare=False)   # every key read, documented

    @classmethod
    def from_params(cls, flat: Mapping[str, Any]) -> "ScenarioConfig":
        """Read every section of ``flat`` once (ParameterError naming the first bad key).

        A :class:`~.params.RecordingParams` (a node's) records what is read into its own
        ``reads``, so the node declares exactly the keys of the tree.
        """
        rec = flat.copy() if isinstance(flat, RecordingParams) else RecordingParams(flat)
        check_top_level(rec)
        sim = SimConfig.from_params(rec)
        scenario = ScenarioInfo.from_params(rec)
        human = HumanConfig.from_params(rec)
        controller = ControllerConfig.from_params(rec)
        task = parse_task(rec, sim.dt, controller.frame_tasks)   # its hands: the controller's frame tasks
        physics = PhysicsConfig.from_params(rec, sim.dt)
        perturbations = PerturbationsConfig.from_params(rec)
        strength = StrengthConfig.from_params(rec)
        fatigue = FatigueConfig.from_params(rec)
        motor_noise = MotorNoiseConfig.from_params(rec)
        viz = VizConfig.from_params(rec)
        ergonomics = ErgonomicsSettings.from_params(rec)
        launch = LaunchConfig.from_params(rec)
        recorder = RecorderConfig.from_params(rec)
        keys = MappingProxyType({k: documented(r) for k, r in sorted(rec.reads.items())})
        return cls(rec, sim, scenario, human, physics, perturbations, controller, task, strength, fatigue,
                   motor_noise, viz, ergonomics, launch, recorder, keys)

    @property
    def duration(self) -> float:
        """The run length, s: ``sim.duration`` cut at the task's end when it counts its cycles."""
        return finite_duration(self.task, self.sim.duration)

    def perturbation_schedule(self) -> PerturbationSchedule:
        """A fresh schedule of the run's external wrenches: the scheduled ones, the task's
        force phases, the input frames (core/simulation/perturbation.py; a schedule holds the input state)."""
        return PerturbationSchedule.from_config(self.perturbations, [] if self.task is None else self.task.forces())

    @property
    def external_bodies(self) -> tuple[str, ...]:
        """The body axis of /dhm/external_wrench (PerturbationSchedule.bodies)."""
        return self.perturbation_schedule().bodies


def task_run_config(params: Mapping[str, Any]) -> ScenarioConfig | None:
    """The configuration tree of a recorded run's parameters (a bag's metadata, a study run's
    result) for the analysis of its task (core/analysis/task_analysis.py takes it from here),
    None when they hold no ``task`` section (then the analysis needs none of the tree, and a bag
    written by other means may hold any parameters); AnalysisError naming the key when they do
    not parse."""
    if not has_task_section(params):
        return None
    try:
        return ScenarioConfig.from_params(params)
    except ParameterError as exc:
        raise AnalysisError(f"the run's parameters do not parse: {exc}") from None


def declarations(flat: Mapping[str, Any]) -> dict[str, ReadKey]:
    """{key: documented ReadKey} of every parameter a run of ``flat`` reads (what every node
    declares, plus ``ergonomics.*`` of analyze): ``fatigue-dhm params --describe`` lists them.
    ParameterError naming the key for a bad file."""
    return dict(ScenarioConfig.from_params(flat).keys)
