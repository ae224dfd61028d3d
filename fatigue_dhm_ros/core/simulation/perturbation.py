"""External wrenches applied to named frames of the human: scheduled pushes plus an input.

A scheduled perturbation is a constant world-frame wrench (force, torque about the frame
origin) shaped by a trapezoid in time::

    0 ─────┐ start   /‾‾‾‾‾‾‾ hold ‾‾‾‾‾‾\\  release
           └──ramp──/                    \\──────> 0

Parameters (prefix ``perturbations``)::

    perturbations.names: [push]               # scheduled perturbations, in order
    perturbations.push.frame: grip_r          # frame the wrench acts on (origin)
    perturbations.push.force: [0.0, -15.0, 0.0]   # N, world frame
    perturbations.push.torque: [0.0, 0.0, 0.0]    # N·m, world frame, about the frame origin
    perturbations.push.start: 1.0             # s, the ramp begins
    perturbations.push.ramp: 0.5              # s, linear rise to the full wrench
    perturbations.push.hold: 1.0e9            # s at the full wrench (1e9: until the end)
    perturbations.push.release: 0.5           # s, linear fall back to zero
    perturbations.input_frames: [grip_r, grip_l]  # frames an input wrench may act on

The bodies of /dhm/external_wrench are the scheduled frames, then the frames of the task's
force phases (``task.<phase>.force``, core/control/task_plan.py), then the input frames, each once,
in that order (fixed for a run).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..config.params import ParameterError, ParamReader

PREFIX = "perturbations"


@dataclass(frozen=True)
class Perturbation:
    """One trapezoidal wrench pulse on one frame."""
    name: str
    frame: str
    force: tuple[float, float, float]
    torque: tuple[float, float, float] = (0.0, 0.0, 0.0)
    start: float = 0.0
    ramp: float = 0.0
    hold: float = 1.0e9
    release: float = 0.0

    def profile(self, t: float) -> float:
        """Scale in [0, 1] of the wrench at time ``t``."""
        s = t - self.start
        if s < 0.0:
            return 0.0
        if s < self.ramp:
            return s / self.ramp
        s -= self.ramp
        if s <= self.hold:
            return 1.0
        s -= self.hold
        if s < self.release:
            return 1.0 - s / self.release
        return 0.0

    def wrench(self, t: float) -> np.ndarray:
        """World-frame wrench (fx fy fz tx ty tz) at time ``t``."""
        return self.profile(t) * self._wrench6

    @property
    def _wrench6(self) -> np.ndarray:
        w = self.__dict__.get("_w6")
        if w is None:       # built once (np.r_ costs ~20 µs a call); the dataclass is frozen
            w = np.array(self.force + self.torque, dtype=float)
            w.flags.writeable = False
            object.__setattr__(self, "_w6", w)
        return w


@dataclass(frozen=True)
class PerturbationsConfig:
    """``perturbations.*``: the scheduled wrenches, in order, and the input frames."""

    perturbations: tuple = ()
    input_frames: tuple = ("grip_r", "grip_l")

    @classmethod
    def from_params(cls, flat) -> "PerturbationsConfig":
        r = ParamReader(flat, PREFIX)
        names = r.strings("names", [])
        if len(set(names)) != len(names):
            raise ParameterError(f"parameter '{PREFIX}.names' lists a name twice: {names}")
        if "names" in names or "input_frames" in names:
            raise ParameterError(f"parameter '{PREFIX}.names': 'names'/'input_frames' are reserved")
        items = []
        for n in names:
            p = Perturbation(
                name=n,
                frame=r.string(f"{n}.frame"),
                force=tuple(r.numbers(f"{n}.force", [0.0, 0.0, 0.0], length=3)),
                torque=tuple(r.numbers(f"{n}.torque", [0.0, 0.0, 0.0], length=3)),
                start=r.number(f"{n}.start", 0.0, minimum=0.0),
                ramp=r.number(f"{n}.ramp", 0.0, minimum=0.0),
                hold=r.number(f"{n}.hold", 1.0e9, minimum=0.0),
                release=r.number(f"{n}.release", 0.0, minimum=0.0),
            )
            items.append(p)
        inputs = r.strings("input_frames", list(cls.input_frames))
        r.check_no_unknown()
        return cls(tuple(items), tuple(inputs))


class PerturbationSchedule:
    """Scheduled perturbations plus an additive input wrench per body."""

    def __init__(self, perturbations=(), input_frames=(), sources=()):
        self.perturbations = list(perturbations)
        self.sources = list(sources)        # objects with .frame and .force(t) -> (3,) N, world
        bodies: list[str] = []
        for frame in [p.frame for p in self.perturbations] + [s.frame for s in self.sources] + list(input_frames):
            if frame not in bodies:
                bodies.append(frame)
        self.bodies = tuple(bodies)
        self._index = {b: i for i, b in enumerate(self.bodies)}
        self._row = [self._index[p.frame] for p in self.perturbations]
        self._source_row = [self._index[s.frame] for s in self.sources]
        self.input_frames = tuple(input_frames)
        self._input = np.zeros((len(self.bodies), 6))

    @classmethod
    def from_config(cls, config: "PerturbationsConfig", sources=()) -> "PerturbationSchedule":
        """The schedule of ``config`` plus force ``sources`` (a task's force phases,
        core/control/task_plan.py ``TaskSpec.forces``)."""
        return cls(config.perturbations, config.input_frames, sources)

    @classmethod
    def from_params(cls, flat, sources=()) -> "PerturbationSchedule":
        """The ``perturbations.*`` of ``flat`` plus ``sources`` (a run's schedule, with its
        task's forces: core/runtime/config_tree.py ``ScenarioConfig.perturbation_schedule``)."""
        return cls.from_config(PerturbationsConfig.from_params(flat), sources)

    def check_frames(self, frames) -> None:
        """A ParameterError naming the key of the first frame of the schedule that is not one
        of ``frames`` (the human model's body frames) and the valid ones: found with the
        scenario, before anything runs or is written, not as a crash of physics."""
        for key, frame in ([(f"{PREFIX}.{p.name}.frame", p.frame) for p in self.perturbations]
                           + [(f"{PREFIX}.input_frames", f) for f in self.input_frames]):
            if frame not in frames:
                raise ParameterError(f"parameter '{key}': '{frame}' is not a body frame of the human "
                                     f"model (one of {', '.join(frames)})")

    # --- input wrench (/dhm/external_wrench_input of the physics node) ---
    def set_input(self, frame: str, wrench) -> None:
        """Set the additive input wrench on ``frame`` (world frame, at its origin)."""
        if frame not in self._index:
            raise ValueError(f"input wrench on '{frame}': not an external body {self.bodies}")
        w = np.asarray(wrench, dtype=float).reshape(-1)
        if w.shape != (6,) or not np.all(np.isfinite(w)):
            raise ValueError(f"input wrench on '{frame}' must be 6 finite numbers, got {wrench!r}")
        self._input[self._index[frame]] = w

    def wrenches(self, t: float) -> np.ndarray:
        """All external wrenches at time ``t``: ``(nb, 6)`` world frame, bodies order."""
        out = self._input.copy()
        for row, p in zip(self._row, self.perturbations):
            scale = p.profile(t)
            if scale != 0.0:
                out[row] += scale * p._wrench6
        for row, s in zip(self._source_row, self.sources):
            out[row, :3] += s.force(t)
        return out
