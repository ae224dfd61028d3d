"""``fatigue-dhm simulate``: the five stages in one process, no DDS, recorded to a bag.

Same stamps and layouts as the node graph (messages.py encodes both), bag timestamps =
sim time. A progress bar shows sim time and speed when stdout is a terminal.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

from ..core.config.params import ParameterError
from ..errors import UsageError


def add_run_arguments(p) -> None:
    """CONFIG, --duration, --bag, --storage, --compression: the arguments of every command that runs a scenario."""
    from ..core.bagio.bag import COMPRESSIONS

    p.add_argument("config", help="scenario parameter file (ros__parameters YAML)")
    p.add_argument("--duration", type=float, help="sim seconds (default: sim.duration of the file)")
    p.add_argument("--bag", required=True, help="bag directory to create (must not exist)")
    p.add_argument("--storage", choices=("mcap", "sqlite3"), default="mcap")
    p.add_argument("--compression", choices=COMPRESSIONS, default=None,
                   help="compress the mcap chunks (default none; launch: recorder.compression of the file)")


def register(sub) -> None:
    p = sub.add_parser("simulate", help="run a scenario in one process (no DDS) and record a bag",
                       description="Run the dummy controller, strength estimator, fatigue model, "
                                   "constrained controller and physics in one process, lock-step, "
                                   "and record every contract topic to a rosbag2 bag.")
    add_run_arguments(p)
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def duration_problem(duration: float | None) -> str | None:
    """Why ``--duration`` is no run length (not finite, or not > 0: a run of 0 steps writes a bag
    ``analyze`` rejects), naming the option rather than the file's sim.duration it overrides; or None."""
    if duration is None or (math.isfinite(duration) and duration > 0):
        return None
    return f"--duration {duration:g}: must be a finite number of sim seconds > 0"


class Progress:
    """One-line progress bar on a terminal: sim time, steps/s, real-time factor."""

    def __init__(self, total_steps: int, dt: float, enabled: bool):
        self.total, self.dt, self.enabled = total_steps, dt, enabled
        self.start = time.perf_counter()
        self.last = 0.0

    def update(self, done: int) -> None:
        now = time.perf_counter()
        if not self.enabled or (now - self.last < 0.2 and done < self.total):
            return
        self.last = now
        rate = done / max(now - self.start, 1e-9)
        frac = done / max(self.total, 1)
        bar = "#" * int(30 * frac)
        sys.stdout.write(f"\r[{bar:<30}] t = {done * self.dt:7.2f} s / {self.total * self.dt:.2f} s  "
                         f"{rate:6.0f} steps/s  {rate * self.dt:5.1f}x real time")
        sys.stdout.flush()

    def close(self) -> None:
        if self.enabled:
            sys.stdout.write("\n")


def simulate(config: str, duration: float | None, bag: str, storage: str = "mcap",
             progress: bool = False, compression: str = "none") -> int:
    """Run and record; returns the number of steps written."""
    from .. import messages
    from ..core.bagio.bag import BagWriter
    from ..core.runtime.loop import Loop
    from ..core.runtime.provenance import run_metadata
    from ..core.runtime.scenario import Scenario
    from ..messages.scene import SceneWriter
    from .stop_signals import sigterm_as_exit

    overrides = {} if duration is None else {"sim.duration": float(duration)}
    scenario = Scenario.from_file(config, overrides)
    loop = Loop(scenario)
    meta = run_metadata(scenario.params, task=loop.task_names, body=loop.external_bodies,
                        scenario=scenario.name, source="fatigue-dhm simulate", **loop.fatigue.bag_metadata())
    viewer = SceneWriter(scenario, loop.task_names, loop.external_bodies)
    bar = Progress(scenario.steps, scenario.dt, progress)
    done = 0
    with sigterm_as_exit() as guard, BagWriter(bag, storage, meta, compression=compression, guard=guard) as writer:
        viewer.register(writer)
        for record in viewer.initial():
            writer.write(*record)
        for data in loop.run():
            messages.record_step(writer, data)
            for record in viewer.records(data):
                writer.write(*record)
            done += 1
            bar.update(done)
        if loop.stop_reason:
            writer.set_metadata("task_stop", {"steps": done, "reason": loop.stop_reason})
    bar.close()
    if loop.stop_reason:
        print(f"task stopped at t = {(done - 1) * scenario.dt:.2f} s: {loop.stop_reason}")
    return done


def run(args) -> int:
    from ..core.simulation.physics import SimulationDivergedError

    problem = duration_problem(args.duration)
    if problem:
        raise UsageError(problem)
    if Path(args.bag).exists():
        raise UsageError(f"bag {args.bag} already exists")
    t0 = time.perf_counter()
    try:
        steps = simulate(args.config, args.duration, args.bag, args.storage,
                         progress=sys.stdout.isatty() and not args.quiet,
                         compression=getattr(args, "compression", None) or "none")
    except ParameterError as exc:
        raise ParameterError(f"{args.config}: {exc}") from exc
    except SimulationDivergedError as exc:
        raise SimulationDivergedError(f"simulation diverged: {exc}; the steps so far are in {args.bag}") from exc
    wall = time.perf_counter() - t0
    print(f"recorded {steps} steps to {args.bag} in {wall:.1f} s ({steps / max(wall, 1e-9):.0f} steps/s)")
    return 0
