"""Population studies: a study file expanded into runs, one run executed, its compact result.

A study file is a ``ros__parameters`` YAML like every file of config/, with one section
``study`` (docs/reference/study-format.md). It names a base scenario and what varies: the operators
(an ANSUR II sample or presets, core/model/population.py), motor-noise seeds
(core/simulation/motor_noise.py) and a grid of scenario parameters. :func:`load_study` checks all of
it before any run starts and raises :class:`StudyError` naming the key.

Each run is an ordinary scenario (flat parameters); its id is a hash of those parameters
and of the output options, so a run that is already on disk is recognised and skipped.
:func:`simulate_run` simulates one run in-process (core/runtime/loop.py) and returns its compact
result; :func:`write_run` writes ``runs/<id>/result.json`` and ``runs/<id>/signals.npz``
(and the bag, if recorded) atomically: a directory appears complete or not at all. The
distributed driver is tools/study.py: workers simulate, the driver writes.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import os
import shutil
import time
import traceback
import uuid
from dataclasses import dataclass, field
from pathlib import Path
from types import SimpleNamespace
from typing import Any, Mapping, Sequence

import numpy as np

from .. import messages
from ..core.analysis.capable import BORG_STOP, operator_stop
from ..core.analysis.indicators import AnalysisError, binding_onsets, body_trajectories
from ..core.bagio.bag import BagError, BagWriter, open_bag
from ..core.bagio.rundata import RunDataError, parse_metadata
from ..core.config.params import ParameterError, ParamReader, load_params, sim_dt
from ..core.model import names
from ..core.model.anthropometry import ANSUR_II_PRESETS
from ..core.model.exertion import BORG_LEVELS
from ..core.model.fatigue import FatigueConfig
from ..core.model.population import (
    ENDURANCE_CV,
    SEX_CHOICES,
    STRENGTH_CV,
    Operator,
    apply_operator,
    presets,
    sample,
)
from ..core.runtime.config_tree import task_run_config
from ..core.runtime.loop import Loop
from ..core.runtime.provenance import run_metadata, software
from ..core.runtime.scenario import Scenario
from ..core.simulation.motor_noise import MotorNoiseConfig
from ..core.simulation.physics import SimulationDivergedError
from ..errors import FatigueDHMError
from ..share import config_dir

PREFIX = "study"
CONFIG_DIR = config_dir()
"""The shipped scenarios (share/fatigue_dhm_ros/config of the install, config/ of a checkout)."""
RESULT_FILE = "result.json"
SIGNALS_FILE = "signals.npz"
FORMAT_VERSION = 2
"""result.json format (2: signals.npz of a task run carries ``task_state``); part of every run id."""
# prefixes a grid may vary: the parameters of an in-process run (launch/recorder are not)
GRID_PREFIXES = ("sim", "scenario", "physics", "perturbations", "controller", "strength", "fatigue",
                 "motor_noise", "task")
POPULATION_KEYS = ("strength.scale",)                   # set per operator (core/model/population.py)
POPULATION_PREFIXES = ("human.", "fatigue.groups.")


class StudyError(FatigueDHMError, ValueError):
    """A study file is wrong; the message names the key."""


@dataclass
class RunSpec:
    """One run of a study: its operator, noise seed, grid point and full flat parameters."""

    id: str
    operator: dict
    seed: int | None
    grid: dict
    params: dict
    bag: bool = False
    storage: str = "mcap"
    decimation: int = 10

    def as_dict(self) -> dict:
        return {"id": self.id, "operator": self.operator, "seed": self.seed, "grid": self.grid,
                "params": self.params, "bag": self.bag, "storage": self.storage,
                "decimation": self.decimation}


@dataclass
class Study:
    """A checked study: what to run and how to write it."""

    name: str
    path: Path
    base_path: Path
    base: dict
    operators: list[Operator]
    resampled: int
    seeds: list[int | None]
    grid: list[tuple[str, list]]
    runs: list[RunSpec] = field(default_factory=list)
    envelope_period: float = 1.0
    cycles: int = 10            # early/late cycles per run of the cycle envelopes (task bases)


def run_id(params: Mapping[str, Any], decimation: int, bag: bool, storage: str) -> str:
    """Hash of a run's full parameters and output options (hex, 16 digits)."""
    text = json.dumps({"params": {k: params[k] for k in sorted(params)}, "decimation": decimation,
                       "bag": bag, "storage": storage if bag else None, "format": FORMAT_VERSION},
                      sort_keys=True, default=repr)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def resolve_base(base: str, study_path: Path) -> Path:
    """The base scenario file: as given, next to the study file, or in the package's config/."""
    candidates = [Path(base), study_path.parent / base, CONFIG_DIR / base, CONFIG_DIR / f"{base}.yaml"]
    for c in candidates:
        if c.is_file():
            return c.resolve()
    raise StudyError(f"parameter '{PREFIX}.base': unknown base scenario {base!r} (looked for "
                     f"{', '.join(str(c) for c in candidates[1:])})")


def check_simulation_params(flat: Mapping[str, Any]) -> None:
    """Every parameter of an in-process run, checked as the run reads it (ParameterError): the
    configuration tree (core/runtime/config_tree.py) and the operator's range of motion."""

    Scenario.from_params(flat)


def _grid(flat: Mapping[str, Any]) -> list[tuple[str, list]]:
    prefix = f"{PREFIX}.grid."
    out = []
    for key in sorted(k for k in flat if k.startswith(prefix)):
        name, values = key[len(prefix):], flat[key]
        if name.split(".", 1)[0] not in GRID_PREFIXES:
            raise StudyError(f"parameter '{key}': '{name}' is not a parameter of a run (a grid varies "
                             f"{', '.join(p + '.*' for p in GRID_PREFIXES)})")
        if name in POPULATION_KEYS or name.startswith(POPULATION_PREFIXES):
            raise StudyError(f"parameter '{key}': '{name}' is set per operator by {PREFIX}.population")
        if not isinstance(values, list) or not values:
            raise StudyError(f"parameter '{key}' must be a non-empty list of values, got {values!r}")
        out.append((name, list(values)))
    return out


def load_study(path: str | Path, overrides: Mapping[str, Any] | None = None) -> Study:
    """Read and check a study file; every run's parameters are valid when this returns.
    ``overrides``: study keys that replace the file's (``study.population.n``, ... : the
    command line's quick looks), checked as the file's are."""
    path = Path(path)
    try:
        flat = load_params(path)
    except ParameterError as exc:
        raise StudyError(str(exc)) from None
    flat.update(overrides or {})
    other = sorted({k.split(".", 1)[0] for k in flat} - {PREFIX})
    if other:
        raise StudyError(f"study file {path}: unknown section '{other[0]}' (a study file has only "
                         f"'{PREFIX}'; scenario parameters go in the base scenario or {PREFIX}.grid)")
    rd = ParamReader(flat, PREFIX)
    try:
        name = rd.string("name", path.stem)
        rd.string("description", "")
        base_path = resolve_base(rd.string("base"), path)
        base = load_params(base_path)
        if rd.has("duration"):
            base["sim.duration"] = rd.number("duration", minimum=0.0, exclusive_minimum=True)
        source = rd.string("population.source", "presets", choices=("sample", "presets"))
        preset_names = rd.strings("population.presets") if rd.has("population.presets") else None
        if source == "sample":
            n = rd.integer("population.n", minimum=1)
            operators, resampled = sample(
                n, rd.string("population.sex", "both", choices=SEX_CHOICES),
                rd.integer("population.seed", 0, minimum=0),
                rd.number("population.strength_cv", STRENGTH_CV, minimum=0.0, maximum=1.0),
                rd.number("population.endurance_cv", ENDURANCE_CV, minimum=0.0, maximum=1.0),
                rd.boolean("population.group_cvs", True))
        else:
            for key in ("n", "sex", "seed", "strength_cv", "endurance_cv", "group_cvs"):
                if rd.has(f"population.{key}"):
                    raise ParameterError(f"parameter '{PREFIX}.population.{key}' needs "
                                         f"'{PREFIX}.population.source: sample'")
            operators, resampled = presets(preset_names), 0
            if not operators:
                raise ParameterError(f"parameter '{PREFIX}.population.presets' must name at least one preset")
        seeds: list[int | None] = [None]
        if rd.has("noise.seeds"):
            raw = rd.raw("noise.seeds")
            if not isinstance(raw, list) or not all(isinstance(s, int) and not isinstance(s, bool) and s >= 0
                                                    for s in raw):
                raise ParameterError(f"parameter '{PREFIX}.noise.seeds' must be a list of integers >= 0, "
                                     f"got {raw!r}")
            seeds = list(raw) or [None]
        noise = {f"motor_noise.{k}": rd.number(f"noise.{k}") for k in ("signal_dependent", "constant",
                                                                        "time_constant")
                 if rd.has(f"noise.{k}")}
        bag = rd.boolean("output.bags", False)
        storage = rd.string("output.storage", "mcap", choices=("mcap", "sqlite3"))
        decimation = rd.integer("output.decimation", 10, minimum=1)
        period = rd.number("output.envelope_period", 1.0, minimum=0.0, exclusive_minimum=True)
        cycles = rd.integer("output.cycles", 10, minimum=1)
        grid = _grid(flat)
        for point in [{}] + [{k: v} for k, values in grid for v in values if k.startswith("task.")]:
            _check_cycle_sampling({**base, **point}, decimation)
        rd.read_elsewhere("grid")
        rd.check_no_unknown()
    except ParameterError as exc:
        raise StudyError(f"{path}: {exc}") from None
    study = Study(name, path, base_path, base, operators, resampled, seeds, grid, envelope_period=period,
                  cycles=cycles)
    _check_runs(study, noise)
    for op, seed, point in itertools.product(operators, seeds, _points(grid)):
        params = run_params(base, op, seed, noise, point)
        study.runs.append(RunSpec(run_id(params, decimation, bag, storage), op.as_dict(), seed, point,
                                  params, bag, storage, decimation))
    return study


def _check_cycle_sampling(base: Mapping[str, Any], decimation: int) -> None:
    """A task base's cycles must start on stored samples (every ``decimation``-th step) for
    the cycle envelopes (core/analysis/cycle_envelopes.py): ParameterError naming the key otherwise."""

    try:
        config = task_run_config(base)
    except AnalysisError:
        return      # the base's own check (_check_runs) names the wrong task key
    spec = None if config is None else config.task
    if spec is not None and spec.cycle_steps % decimation:
        raise ParameterError(f"parameter '{PREFIX}.output.decimation' ({decimation}) must divide the task's "
                             f"cycle of {spec.cycle_steps} steps ({spec.cycle_duration:g} s), so that every "
                             "cycle starts on a stored sample")


def _points(grid: Sequence[tuple[str, list]]) -> list[dict]:
    keys = [k for k, _ in grid]
    return [dict(zip(keys, combo)) for combo in itertools.product(*(v for _, v in grid))]


def run_params(base: Mapping, op: Operator, seed: int | None, noise: Mapping, point: Mapping) -> dict:
    """The flat parameters of one run: base, grid point, operator, noise (when seeded). The
    operator's factors multiply the gridded values (e.g. ``strength.scale_of.<c>``)."""

    flat = apply_operator({**base, **point}, op)
    if seed is not None:
        flat.update({"motor_noise.enabled": True, "motor_noise.seed": int(seed)})
        flat.update(noise)
        # every parameter of the law explicit: in result.json and in the bag's stored parameters
        flat.update(MotorNoiseConfig.from_params(flat).stored_params())
    return flat


def _check_runs(study: Study, noise: Mapping) -> None:
    """Check the base with the first operator, each grid value alone, and the first noise seed."""
    op = study.operators[0]
    seed = next((s for s in study.seeds if s is not None), None)
    try:
        check_simulation_params(run_params(study.base, op, seed, noise, {}))
    except ParameterError as exc:
        where = "noise" if seed is not None and noise else "base scenario"
        raise StudyError(f"{study.path}: {where} ({study.base_path.name}): {exc}") from None
    for key, values in study.grid:
        for v in values:
            try:
                check_simulation_params(run_params(study.base, op, None, {}, {key: v}))
            except ParameterError as exc:
                raise StudyError(f"{study.path}: parameter '{PREFIX}.grid.{key}' value {v!r}: {exc}") from None


# --------------------------------------------------------------------------- one run

class CompactRecorder:
    """Keeps what a compact result needs while a run streams its steps.

    Full rate, fatigued coordinates only: τ_cmd, τ_des, τ_max(f), Γ_max and the compartments
    (binding times are computed at the control rate). Every ``decimation``-th step, all 36
    coordinates: angle q, moment τ_cmd (the command), effort (the torque the body received
    before this state: τ_cmd plus motor noise), τ_des, capacity, the base pose for the
    hand path, and each foot's vertical contact force (RULA/REBA legs: how the weight is
    shared between the feet); in a run with a task also its /dhm/task_state row (cycle,
    phase, phase_time), from which the cycle envelopes cut the cycles. In a run with the
    exertion proxy, the smoothed Borg CR-10 (the ``borg`` of /dhm/exertion): per sample the
    highest of the ``decimation`` steps it stands for (``exertion``: the sample during which
    a level is first reached is the one whose steps reach it, so the cycle at matched
    exertion is exact, core/analysis/cycle_envelopes.py), and at the control rate the time of the
    first step at each of core/model/exertion.py BORG_LEVELS (``exertion_reached_s``, NaN: not
    reached; ``exertion_levels``), from which the time to stop is taken (:func:`run_stop`).
    """

    def __init__(self, fatigued: Sequence[int], decimation: int, steps: int):
        self.idx = np.asarray(fatigued, int)
        self.decimation = int(decimation)
        nf, cap = len(self.idx), max(int(steps), 1)
        self.full = {"time": np.zeros(cap), "tau_cmd": np.zeros((cap, nf)), "tau_des": np.zeros((cap, nf)),
                     "bound": np.zeros((cap, nf, 2)), "gamma": np.zeros((cap, nf, 2)),
                     "fatigue_state": np.zeros((cap, nf, 2, 3))}
        self.rows: dict[str, list] = {k: [] for k in ("time", "q", "base", "tau_cmd", "effort", "tau_des",
                                                  "capacity", "foot_fz")}
        self.exertion_reached: np.ndarray | None = None
        self.n = 0

    def add(self, d) -> None:
        k, f, i = self.n, self.full, self.idx
        if k == len(f["time"]):   # more steps than announced: grow
            for key, arr in f.items():
                f[key] = np.concatenate([arr, np.zeros_like(arr)])
        f["time"][k] = d.time
        f["tau_cmd"][k] = d.tau_cmd[i]
        f["tau_des"][k] = d.tau_des[i]
        f["bound"][k] = d.fatigued_max_torque[i]
        f["gamma"][k] = d.max_torque[i]
        f["fatigue_state"][k] = d.fatigue_state[i]
        if k % self.decimation == 0:
            r = self.rows
            r["time"].append(d.time)
            r["q"].append(np.array(d.q))
            r["base"].append(np.array(d.base))
            r["tau_cmd"].append(np.array(d.tau_cmd))
            r["effort"].append(np.array(d.effort))
            r["tau_des"].append(np.array(d.tau_des))
            r["capacity"].append(1.0 - np.asarray(d.fatigue_state)[..., 2])
            r["foot_fz"].append(np.asarray(d.contact_wrenches)[:, names.WRENCH_FIELDS.index("fz")])
            task_state = getattr(d, "task_state", None)
            if task_state is not None:
                r.setdefault("task_state", []).append(np.array(task_state, float))
        exertion = getattr(d, "exertion", None)
        if exertion is not None:
            self._add_exertion(k, float(d.time), float(exertion[0]))
        self.n += 1

    def _add_exertion(self, k: int, t: float, borg: float) -> None:
        """The smoothed Borg CR-10 of step ``k``: into its sample's maximum and the first times
        at the levels (full rate)."""
        rows = self.rows.setdefault("exertion", [])
        if k % self.decimation == 0:
            rows.append(borg)
        elif rows:
            rows[-1] = max(rows[-1], borg)
        if self.exertion_reached is None:
            self.exertion_reached = np.full(len(BORG_LEVELS), np.nan)
        for j, level in enumerate(BORG_LEVELS):
            if np.isnan(self.exertion_reached[j]) and borg >= level:
                self.exertion_reached[j] = t

    def signals(self, human) -> dict[str, np.ndarray]:
        """The decimated signals of the run (signals.npz), hand and CoM path included."""

        r = {k: np.array(v, float) for k, v in self.rows.items()}
        if not len(r["time"]):
            return {k: np.zeros((0,)) for k in ("time",)}
        run = SimpleNamespace(times=r["time"], q=r["q"], base=r["base"])
        grip = names.grip_frame("r")
        paths = body_trajectories(run, human, frames=(grip,))
        r["hand"] = paths[grip]
        r["com"] = paths["com"]
        if self.exertion_reached is not None:
            r["exertion_levels"] = np.array(BORG_LEVELS)
            r["exertion_reached_s"] = self.exertion_reached.copy()
        return r

    def binding(self, coordinates: Sequence[str]) -> list[dict[str, Any]]:
        """core/analysis/indicators.py ``binding_onsets`` of the fatigued units (at the control rate)."""

        n, f = self.n, self.full
        if not n:
            return []
        run = SimpleNamespace(times=f["time"][:n], tau_cmd=f["tau_cmd"][:n], tau_des=f["tau_des"][:n],
                              fatigued_max_torque=f["bound"][:n], max_torque=f["gamma"][:n],
                              fatigue_state=f["fatigue_state"][:n], coordinates=tuple(coordinates))
        return binding_onsets(run)

    def binding_times(self, coordinates: Sequence[str], entries: Sequence[Mapping[str, Any]] | None = None
                      ) -> dict[str, float | None]:
        """Onset of binding (s) per fatigued unit ``<coordinate>.<direction>``; None: never binds.
        ``entries``: :meth:`binding`'s, when already computed."""
        out: dict[str, float | None] = {f"{c}.{d}": None for c in coordinates for d in names.DIRECTIONS}
        for e in self.binding(coordinates) if entries is None else entries:
            out[f"{e['coordinate']}.{e['direction']}"] = e["onset_time"]
        return out


def fatigued_indices(params: Mapping[str, Any]) -> list[int]:
    """Coordinates whose units the run fatigues (``fatigue.coordinates`` or imposed)."""

    return [i for i, f in enumerate(FatigueConfig.from_params(params).fatigued) if f]


def compact_from_steps(steps, params: Mapping[str, Any], human, decimation: int, n_steps: int = 0):
    """(binding times, signals) of a sequence of StepData-like rows (the bag path of tests)."""
    idx = fatigued_indices(params)
    rec = CompactRecorder(idx, decimation, n_steps)
    for d in steps:
        rec.add(d)
    return rec.binding_times([names.COORDINATES[i] for i in idx]), rec.signals(human)


def write_run(runs_dir: str | Path, result: Mapping[str, Any], signals: Mapping[str, np.ndarray],
              bag: str | Path | None = None) -> bool:
    """Write runs/<id>/ (result.json, signals.npz, the bag moved in) atomically: built in a
    ``.tmp-*`` directory and renamed into place. False, writing nothing, when the run is
    already on disk (a duplicate never replaces or doubles a finished run)."""
    runs_dir = Path(runs_dir)
    final = runs_dir / result["id"]
    if (final / RESULT_FILE).exists():
        return False
    tmp = runs_dir / f".tmp-{result['id']}-{uuid.uuid4().hex[:8]}"
    tmp.mkdir(parents=True)
    np.savez_compressed(tmp / SIGNALS_FILE, **signals)
    (tmp / RESULT_FILE).write_text(json.dumps(result, indent=1, default=_json_default))
    if bag is not None and Path(bag).exists():
        os.rename(bag, tmp / "bag")
    try:
        os.rename(tmp, final)            # atomic on one file system
    except OSError:
        shutil.rmtree(tmp, ignore_errors=True)
        if (final / RESULT_FILE).exists():   # written meanwhile by another attempt
            return False
        raise
    return True


def _json_default(obj):
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    return repr(obj)


def read_result(runs_dir: Path, run_id_: str) -> dict | None:
    """A finished run's result.json, or None when the run is not on disk (complete)."""
    p = Path(runs_dir) / run_id_ / RESULT_FILE
    if not p.is_file():
        return None
    try:
        return json.loads(p.read_text())
    except (OSError, ValueError):
        return None


def simulate_run(spec: Mapping[str, Any], bag: str | Path | None = None) -> tuple[dict, dict]:
    """Simulate one run in-process; (result, decimated signals). Never raises for a failing
    simulation: status 'diverged' or 'failed' with the error. ``bag``: record the run's
    rosbag2 bag there (a directory that must not exist)."""

    t0 = time.perf_counter()
    status, error, steps = "ok", None, 0
    params = dict(spec["params"])
    rec, human, sc, loop = None, None, None, None
    try:
        sc = Scenario.from_params(params)
        human = sc.human
        rec = CompactRecorder(fatigued_indices(params), spec.get("decimation", 10), sc.steps)
        loop = Loop(sc)
        writer = None
        if bag is not None:
            meta = run_metadata(params, task=loop.task_names, body=loop.external_bodies,
                                scenario=sc.name, source="fatigue-dhm study", study_run=spec["id"],
                                operator=spec["operator"], study_grid=spec["grid"], **loop.fatigue.bag_metadata())
            writer = BagWriter(str(bag), spec.get("storage", "mcap"), meta)
            writer.__enter__()
        try:
            for data in loop.run():
                rec.add(data)
                if writer is not None:
                    messages.record_step(writer, data)
                steps += 1
            if writer is not None and loop.stop_reason:     # as fatigue-dhm simulate records it
                writer.set_metadata("task_stop", {"steps": steps, "reason": loop.stop_reason})
        finally:
            if writer is not None:
                writer.__exit__(None, None, None)
    except SimulationDivergedError as exc:
        status, error = "diverged", str(exc)
    except Exception as exc:  # noqa: BLE001 - a study records any failure of a run and goes on
        status, error = "failed", f"{type(exc).__name__}: {exc}\n{traceback.format_exc(limit=8)}"
    wall = time.perf_counter() - t0
    binding, episodes, signals = {}, [], {"time": np.zeros(0)}
    if rec is not None and rec.n:
        coords = [names.COORDINATES[i] for i in rec.idx]
        entries = rec.binding(coords)
        binding = rec.binding_times(coords, entries)
        episodes = [{k: e[k] for k in ("coordinate", "direction", "first_time", "episodes", "fraction")}
                    for e in entries]
        signals = rec.signals(human)
    result = {"id": spec["id"], "operator": spec["operator"], "seed": spec["seed"], "grid": spec["grid"],
              "status": status, "error": error, "wall_s": wall, "steps": steps,
              "sim_time_s": steps * (sc.dt if sc is not None else float(params.get("sim.dt", 0.01))),
              "steps_per_s": steps / wall if wall > 0 else None, "binding_times": binding,
              "binding_episodes": episodes,
              "stop": {"reason": getattr(loop, "stop_reason", None),
                       "planned_s": sc.steps * sc.dt if sc is not None else None},
              "params": params, "format": FORMAT_VERSION, "software": software(),
              "bag": "bag" if bag is not None and Path(bag).exists() else None, "worker_pid": os.getpid()}
    return result, signals


def bag_scratch(runs_dir: str | Path, spec: Mapping[str, Any]) -> Path | None:
    """Where a worker records a run's bag before the driver moves it into runs/<id>/bag
    (under DIR/runs: on a cluster DIR must be on a file system every node shares)."""
    if not spec.get("bag"):
        return None
    return Path(runs_dir) / f".bag-{spec['id']}-{uuid.uuid4().hex[:8]}" / "bag"


def execute_run(spec: Mapping[str, Any], runs_dir: str | Path) -> dict:
    """Simulate one run and write runs/<id>/ (in one process); the run on disk if it is there."""
    done = read_result(Path(runs_dir), spec["id"])
    if done is not None:
        return done
    bag = bag_scratch(runs_dir, spec)
    if bag is not None:
        bag.parent.mkdir(parents=True)
    result, signals = simulate_run(spec, bag)
    write_run(runs_dir, result, signals, bag)
    if bag is not None:
        shutil.rmtree(bag.parent, ignore_errors=True)
    return result


# --------------------------------------------------------------------------- aggregation

PERCENTILES = (5, 50, 95)


def _bands(x: np.ndarray) -> dict[str, np.ndarray]:
    """(runs, T, ...) -> {'p5','p50','p95'}: percentiles over runs at each sample."""
    p = np.percentile(x, PERCENTILES, axis=0)
    return {f"p{q}": p[i] for i, q in enumerate(PERCENTILES)}


def envelopes(signals: Sequence[Mapping[str, np.ndarray]]) -> dict[str, Any]:
    """Population envelopes at the stored sample times over the runs given (same dt, same
    decimation; truncated to the shortest run): per coordinate angle and applied moment,
    the hand path (world position and displacement from its start) and the CoM."""
    if not signals:
        return {}
    n = min(len(s["time"]) for s in signals)
    if n == 0:
        return {}
    times = np.asarray(signals[0]["time"][:n])
    stack = {k: np.stack([np.asarray(s[k][:n]) for s in signals]) for k in ("q", "tau_cmd", "hand", "com")}
    hand_disp = stack["hand"] - stack["hand"][:, :1, :]
    return {"time": times, "angle": _bands(stack["q"]), "moment": _bands(stack["tau_cmd"]),
            "hand": _bands(stack["hand"]), "hand_displacement": _bands(hand_disp),
            "com": _bands(stack["com"]), "runs": len(signals)}


def envelope_json(env: Mapping[str, Any], period: float) -> dict[str, Any]:
    """The envelopes resampled every ``period`` s, as the JSON of summary.json."""
    if not env:
        return {}
    t = np.asarray(env["time"])
    dt = float(np.median(np.diff(t))) if len(t) > 1 else period
    stride = max(1, int(round(period / dt)))
    sel = slice(0, len(t), stride)

    def per_coord(b):
        return {c: {k: np.round(v[sel, i], 6).tolist() for k, v in b.items()}
                for i, c in enumerate(names.COORDINATES)}

    def per_axis(b):
        return {ax: {k: np.round(v[sel, i], 6).tolist() for k, v in b.items()} for i, ax in enumerate("xyz")}

    return {"runs": env["runs"], "time": np.round(t[sel], 6).tolist(), "period_s": stride * dt,
            "over": "runs (operators x noise seeds x grid points) at each sample time",
            "units": {"angle": "rad", "moment": "N m (torque command)", "hand": "m, world frame"},
            "angle": per_coord(env["angle"]), "moment": per_coord(env["moment"]),
            "hand": per_axis(env["hand"]), "hand_displacement": per_axis(env["hand_displacement"]),
            "com": per_axis(env["com"])}


def load_signals(runs_dir: Path, run_id_: str) -> dict[str, np.ndarray]:
    with np.load(Path(runs_dir) / run_id_ / SIGNALS_FILE) as z:
        return {k: z[k] for k in z.files}


def run_stop(result: Mapping[str, Any], signals: Mapping[str, np.ndarray] | None = None):
    """The run's :class:`~.capable.OperatorStop`: stopped by its task's stop criterion
    (``stop.reason``), or right-censored at its end; a Borg CR-10 of 8 reached at step k
    (t_k) stops it at the end of that step, t_k + dt (the time a run stopped by its exertion
    criterion at step k lasts: k + 1 steps): ``signals`` ``exertion_reached_s`` (a study
    run's, at the control rate) or else an ``exertion`` series of every step (a bag's). A
    result written before ``stop`` existed counts as stopped when it ended before its
    duration. A bag's stop is this of :func:`bag_record`'s (the same curve from a study's bags)."""

    params = result.get("params") or {}
    dt = float(params.get("sim.dt", 0.01))
    end = result.get("sim_time_s")
    if end is None:         # a result without it: the last stored sample's time, + one step
        times = (signals or {}).get("time", [])
        end = float(times[-1]) + dt if len(times) else 0.0
    end = float(end)
    stop = result.get("stop")
    if stop is None:
        planned = float(params.get("sim.duration", end))
        reason = "stopped before its duration (reason not recorded)" if end < planned - dt / 2 else None
    else:
        reason = stop.get("reason")
    exertion, exertion_at = None, None
    signals = signals or {}
    if "exertion_reached_s" in signals and BORG_STOP in list(signals["exertion_levels"]):
        reached = float(signals["exertion_reached_s"][list(signals["exertion_levels"]).index(BORG_STOP)])
        exertion_at = None if np.isnan(reached) else _step_end(reached, dt)
    elif "exertion" in signals and len(signals["exertion"]):
        exertion = (_step_end(np.asarray(signals["time"], dtype=float), dt), signals["exertion"])
    op = result.get("operator") or {}
    return operator_stop(result["id"], end, reason, sex=op.get("sex", ""),
                         operator=op.get("preset") or str(op.get("id", "")), exertion=exertion,
                         exertion_at=exertion_at)


def _step_end(t, dt: float):
    """The end of the step at sim time ``t``: (k + 1) dt, k = round(t / dt) (times are
    multiplied, never accumulated: docs/reference/contract.md), so it equals a run's length."""
    return (np.round(np.asarray(t) / dt) + 1.0) * dt


def bag_record(bag_path: str | Path) -> tuple[dict, dict]:
    """(a result.json-like dict, signals) of a recorded run: the parameters of its metadata,
    the task's stop (metadata ``task_stop``: reason and steps, which fatigue-dhm simulate,
    the recorder and a study's runs write; without it the run stopped on no task criterion),
    the end of its last recorded step ((k + 1) dt), its study run id, operator and grid point
    where a study recorded it, and the smoothed Borg CR-10 of every /dhm/exertion message
    (``time``, ``exertion``). BagError naming the bag when it has no /dhm/exertion (recorded
    without the exertion proxy) or no message on it."""

    path = Path(bag_path)
    with open_bag(path) as bag:
        try:
            params = parse_metadata(bag.metadata)["params"]
        except RunDataError as exc:
            raise BagError(f"bag {path}: {exc}") from None
        if messages.EXERTION not in bag.topics:
            raise BagError(f"bag {path} has no {messages.EXERTION}: it was recorded without the exertion proxy "
                           "(fatigue.exertion.enabled or task.stop.criterion: exertion), so its time to Borg "
                           "CR-10 = 8 is unknown")
        raws = bag.raw_by_topic({messages.EXERTION})[messages.EXERTION]
        meta = dict(bag.metadata)
    if not raws:
        raise BagError(f"bag {path}: {messages.EXERTION} has no message")
    try:
        cols = messages.decode_columns(messages.EXERTION, raws)
        dt = sim_dt(ParamReader(params, "sim"))
    except (messages.MessageError, ParameterError) as exc:
        raise BagError(f"bag {path}: {exc}") from None
    order = np.argsort(cols.steps, kind="stable")
    steps, borg = cols.steps[order], cols.array[order, 0]
    task_stop = meta.get("task_stop") if isinstance(meta.get("task_stop"), dict) else None
    preset = params.get("human.preset")
    op = meta.get("operator") if isinstance(meta.get("operator"), dict) else {
        "sex": ANSUR_II_PRESETS[preset][3] if preset in ANSUR_II_PRESETS else params.get("human.sex", ""),
        "preset": preset or "", "id": path.name}
    grid = meta.get("study_grid") if isinstance(meta.get("study_grid"), dict) else {}
    result = {"id": str(meta.get("study_run") or path.name), "params": params, "operator": op, "grid": grid,
              "sim_time_s": (int(steps[-1]) + 1) * dt,
              "stop": {"reason": task_stop.get("reason")} if task_stop else {"reason": None}}
    return result, {"time": steps * dt, "exertion": borg}


def first_binding(result: Mapping[str, Any]) -> float | None:
    """Earliest binding onset over the run's fatigued units, None when none binds."""
    times = [t for t in (result.get("binding_times") or {}).values() if t is not None]
    return min(times) if times else None

