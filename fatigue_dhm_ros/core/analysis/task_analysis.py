"""Cycle-by-cycle movement variability of a task run (a bag of a scenario with ``task``).

- :func:`segment_cycles` cuts a run into cycles and phases from its /dhm/task_state rows
  (``cycle``, ``phase``, ``phase_time``; docs/reference/contract.md), so a bag alone is enough;
  :func:`task_state_from_params` rebuilds those rows from the task parameters for a bag
  recorded without the topic (they are a function of the step index).
- :func:`task_summary` (of a run and its configuration tree, core/runtime/config_tree.py
  ``task_run_config``, which the caller parses: the analysis reads no parameter itself) gives,
  per cycle, its start and end time, the angle range and the
  moment range of every coordinate and the controlled frames' miss distance at each
  target (at the last step of the phase, as the stop criterion measures it,
  core/control/task_plan.py), and the run's ``stopped_at_s`` and ``stop_reason``;
  :func:`exertion_cycles` picks the cycles during which the Borg CR-10 proxy
  (/dhm/exertion, core/model/exertion.py) first reaches 2, 5 and 8, to compare cycles at matched
  exertion besides early and late (:func:`early_late_cycles`); :func:`matched_exertion_cycles`
  the complete cycle compared at each level. These are the
  movement-variability indicators of the reference paper: range of postures, trajectory
  envelopes, range of joint moments (Srinivasan & Mathiassen 2012 review the same measures
  for repetitive work).
- :func:`normalised` resamples a cycle on 0-100 % of its duration (101 points) so cycles
  of a run can be averaged at matched phase; :func:`block_tubes` gives the mean ± SD tube
  over blocks of consecutive cycles; :func:`matched_phase_sd` the cycle-to-cycle SD of
  each coordinate at each % of the cycle.

Pure numpy on arrays or a RunData (core/bagio/rundata.py); no ROS imports.
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np

from ... import messages
from ..bagio.bag import BagError, open_bag
from ..control.task_plan import TaskPlan, TaskRunner, frame_tasks_of
from ..model.exertion import BORG_LEVELS, first_reaching
from .indicators import (
    AnalysisError,
    body_trajectories,
    human_from_params,
    pinocchio_configuration,
)

NORMALISED_POINTS = 101
"""Samples of a time-normalised cycle: 0, 1, ..., 100 % of its duration."""


def task_state_from_params(spec, steps: np.ndarray) -> np.ndarray:
    """(T, 3) cycle, phase, phase_time of the recorded ``steps`` (as physics publishes them)."""
    return np.array([spec.task_state(int(k)) for k in steps]).reshape(-1, 3)


def segment_cycles(times: np.ndarray, task_state: np.ndarray) -> list[dict[str, Any]]:
    """Cycles of a run from its task-state rows (T, 3): one dict per cycle that has samples,
    in order: ``cycle``, ``i0``, ``i1`` (samples i0:i1), ``start_s``, ``end_s`` (time of
    its last sample + one sample period), ``complete`` (it ends where the next cycle begins
    and starts at phase_time 0) and ``phases``: [{``phase``, ``i0``, ``i1``}] in order.

    A new phase segment begins wherever the (cycle, phase) pair changes or phase_time falls
    (a cycle that visits the same phase twice in a row)."""
    times = np.asarray(times, dtype=float)
    ts = np.asarray(task_state, dtype=float)
    if ts.ndim != 2 or ts.shape[1] != 3 or len(ts) != len(times):
        raise AnalysisError(f"task state must be (T, 3) rows matching {len(times)} samples, got {ts.shape}")
    if len(times) == 0:
        return []
    cyc = ts[:, 0].astype(int)
    ph = ts[:, 1].astype(int)
    dt = float(np.median(np.diff(times))) if len(times) > 1 else 0.0
    new = np.ones(len(ts), dtype=bool)
    new[1:] = (cyc[1:] != cyc[:-1]) | (ph[1:] != ph[:-1]) | (ts[1:, 2] < ts[:-1, 2])
    starts = np.flatnonzero(new)
    ends = np.append(starts[1:], len(ts))
    out: list[dict[str, Any]] = []
    for i0, i1 in zip(starts, ends):
        c = int(cyc[i0])
        if not out or out[-1]["cycle"] != c:
            out.append({"cycle": c, "i0": int(i0), "i1": int(i1), "phases": []})
        out[-1]["i1"] = int(i1)
        out[-1]["phases"].append({"phase": int(ph[i0]), "i0": int(i0), "i1": int(i1)})
    for k, seg in enumerate(out):
        seg["start_s"] = float(times[seg["i0"]])
        seg["end_s"] = float(times[seg["i1"] - 1] + dt)
        nxt = out[k + 1] if k + 1 < len(out) else None
        seg["complete"] = bool(ts[seg["i0"], 2] == 0.0 and nxt is not None and nxt["cycle"] == seg["cycle"] + 1)
    return out


def normalised(x: np.ndarray, i0: int, i1: int, points: int = NORMALISED_POINTS) -> np.ndarray:
    """Samples ``x[i0:i1]`` (and the first sample after, when there is one) resampled
    linearly on 0-100 % of the cycle: (points, ...)."""
    x = np.asarray(x, dtype=float)
    end = min(i1 + 1, len(x))
    seg = x[i0:end]
    n = i1 - i0                      # the cycle spans n sample periods when the next exists
    span = n if end == i1 + 1 else max(n - 1, 1)
    src = np.arange(len(seg)) / span
    dst = np.linspace(0.0, 1.0, points)
    flat = seg.reshape(len(seg), -1)
    out = np.stack([np.interp(dst, src, flat[:, j]) for j in range(flat.shape[1])], axis=1)
    return out.reshape((points,) + x.shape[1:])


def block_tubes(paths: np.ndarray, block: int) -> list[dict[str, Any]]:
    """Mean and SD over blocks of ``block`` consecutive cycles of time-normalised ``paths``
    (C, P, ...): [{``first``, ``last`` (cycle positions), ``mean``, ``sd``}]."""
    paths = np.asarray(paths, dtype=float)
    out = []
    for b0 in range(0, len(paths), max(int(block), 1)):
        blk = paths[b0:b0 + block]
        out.append({"first": b0, "last": b0 + len(blk) - 1, "mean": blk.mean(axis=0), "sd": blk.std(axis=0)})
    return out


def matched_phase_sd(normalised_cycles: np.ndarray) -> np.ndarray:
    """Cycle-to-cycle SD at each % of the cycle: (C, P, ...) -> (P, ...) (population SD)."""
    return np.asarray(normalised_cycles, dtype=float).std(axis=0)


def humeral_elevation(run, human, side: str = "r") -> np.ndarray:
    """(T,) humerothoracic elevation, rad: the angle between the humerus (shoulder centre to
    elbow centre) and the thorax's downward axis, 0 with the arm hanging, π/2 horizontal,
    whatever the plane of elevation (the "shoulder abduction/elevation angle" of Fuller et
    al. 2009; ISB: Wu et al. 2005, J Biomech 38:981, elevation of the humerus)."""
    import pinocchio as pin

    model = human.model
    data = model.createData()
    gh = model.getJointId(f"arm_flex_{side}")
    el = model.getJointId(f"elbow_flex_{side}")
    th = model.getFrameId("thorax")
    out = np.empty(len(run.times))
    for k in range(len(run.times)):
        pin.framesForwardKinematics(model, data, pinocchio_configuration(human, run.q[k], run.base[k]))
        u = data.oMi[el].translation - data.oMi[gh].translation
        down = -data.oMf[th].rotation[:, 2]
        out[k] = np.arccos(np.clip(u @ down / np.linalg.norm(u), -1.0, 1.0))
    return out


def replay_stop(run, plan, human):
    """The physics stage's TaskRunner fed the recorded states at every phase end: its
    ``misses`` {(cycle, position in cycle): {task: m}} and ``stop_reason`` are the run's."""

    q0 = pinocchio_configuration(human, run.q[0], run.base[0])
    runner = TaskRunner(plan, human, q0)
    spec = plan.spec
    for k, step in enumerate(run.steps):
        _, _, j, ks = spec.locate(int(step))
        if ks == spec.phases[j].steps - 1:
            runner.check_stop(int(step), pinocchio_configuration(human, run.q[k], run.base[k]))
    return runner


def task_summary(run, config, task_state: np.ndarray | None = None, human=None,
                 exertion: np.ndarray | None = None) -> dict[str, Any] | None:
    """The ``task`` entry of summary.json (module doc), plus the arrays the plots need
    under ``_arrays`` (removed before writing); None for a run without a task section.
    ``config``: the run's configuration tree (core/runtime/config_tree.py ScenarioConfig: its
    ``task``, ``controller``, ``fatigue`` and ``sim`` configs; None: no task).
    ``exertion``: the run's /dhm/exertion rows (T, 3), which decide an exertion stop."""

    spec = None if config is None else config.task
    if spec is None:
        return None
    human = human if human is not None else human_from_params(run.params)
    frames, axes = frame_tasks_of(config.controller)
    plan = TaskPlan.build(spec, human, frames, axes=axes)
    source = "/dhm/task_state"
    if task_state is None:
        task_state = task_state_from_params(spec, run.steps)
        source = "rebuilt from the task parameters (no /dhm/task_state in the bag)"
    segments = segment_cycles(run.times, task_state)
    runner = replay_stop(run, plan, human)
    moved = [t for t in frames if any(t in plan.targets[p.index] for p in spec.phases)]
    pos = body_trajectories(run, human, [frames[t] for t in moved])
    deg = np.degrees
    cycles = []
    for seg in segments:
        i0, i1 = seg["i0"], seg["i1"]
        q, tau = run.q[i0:i1], run.tau_cmd[i0:i1]
        misses = {}
        for p_pos, ph in enumerate(spec.cycle):
            m = runner.misses.get((seg["cycle"], p_pos))
            if m is not None:
                misses[f"{p_pos}:{spec.phases[ph].name}"] = m
        cycles.append({
            "cycle": seg["cycle"], "start_s": seg["start_s"], "end_s": seg["end_s"], "complete": seg["complete"],
            "angle_range_deg": dict(zip(run.coordinates, deg(q.max(0) - q.min(0)).tolist())),
            "moment_range_Nm": dict(zip(run.coordinates, (tau.max(0) - tau.min(0)).tolist())),
            "miss_m": misses,
        })
    planned_end = run.steps[-1] + 1 >= (spec.end_step or np.inf)
    sim_end = round(config.sim.duration / spec.dt) if "sim.duration" in config.params else None
    exertion_reason = None
    if spec.stop.criterion == "exertion" and exertion is not None and len(exertion):
        exertion_reason = spec.stop.exertion_reason(int(run.steps[-1]), exertion[-1],
                                                    config.fatigue.unit_map.names)
    if runner.stop_reason is not None:
        reason = runner.stop_reason
    elif exertion_reason is not None:
        reason = exertion_reason
    elif planned_end:
        reason = f"cycles: the {spec.cycles} cycles of the task are done"
    elif sim_end is not None and run.steps[-1] + 1 >= sim_end:
        reason = "duration: sim.duration reached"
    else:
        reason = "interrupted: the bag ends before the task's end and no stop criterion held"
    sides = sorted({side for side in (f[-1] for f in frames.values() if f[-2:] in ("_r", "_l"))})
    elevation = {side: humeral_elevation(run, human, side) for side in sides}
    arrays = {"segments": segments, "positions": pos, "frames": {t: frames[t] for t in moved},
              "humeral_elevation": elevation}
    return {
        "task_state_source": source,
        "phases": [p.name for p in spec.phases], "cycle": [spec.phases[j].name for j in spec.cycle],
        "cycle_duration_s": spec.cycle_duration, "n_cycles": len(cycles),
        "n_complete_cycles": sum(c["complete"] for c in cycles),
        "stop_criterion": {"criterion": spec.stop.criterion, "tolerance_m": spec.stop.tolerance,
                           "cycles": spec.stop.cycles, "tasks": list(spec.stop.tasks),
                           "threshold_borg": spec.stop.threshold},
        "targets_m": {f"{p.name}.{t}": tg.position.tolist() for p in spec.phases
                      for t, tg in plan.targets[p.index].items()},
        "stopped_at_s": float(run.times[-1]), "stop_reason": reason,
        "cycles": cycles,
        "_arrays": arrays,
    }


def early_late_cycles(cycles: Sequence[Mapping[str, Any]], n: int = 10, skip: int = 1) -> tuple[list[int], list[int]]:
    """Positions of the first and last ``n`` complete cycles after the first ``skip`` ones
    (cycle 0 starts from the initial posture, not from the previous cycle), fewer when the
    run is short; the two sets never overlap."""
    complete = [i for i, c in enumerate(cycles) if c["complete"]][skip:]
    n = min(n, len(complete) // 2)
    return complete[:n], complete[len(complete) - n:] if n else []


def exertion_cycles(segments: Sequence[Mapping[str, Any]], borg: np.ndarray,
                    levels=None) -> dict[float, int | None]:
    """{Borg level: position in ``segments`` of the cycle during which the (smoothed) Borg
    proxy ``borg`` (T,), one value per sample, first reaches the level}; None for a level
    the run never reaches (or reaches outside every segment). Default levels: 2, 5, 8
    (core/model/exertion.py BORG_LEVELS)."""

    out: dict[float, int | None] = {}
    for level, i in first_reaching(borg, BORG_LEVELS if levels is None else levels).items():
        out[level] = None if i is None else next(
            (p for p, seg in enumerate(segments) if seg["i0"] <= i < seg["i1"]), None)
    return out


def matched_exertion_cycles(segments: Sequence[Mapping[str, Any]], borg: np.ndarray,
                            levels=None, skip: int = 0) -> dict[float, dict[str, int] | None]:
    """The complete cycle compared at each Borg level (default 2, 5, 8): {level: {``position``
    (in the complete segments, in order), ``cycle`` (its number), ``reached_in_cycle``,
    ``reached_index`` (first sample at or above the level)}}, None for a level not reached.

    The cycle is the one during which the level is first reached (:func:`exertion_cycles`)
    or, when that cycle is unfinished (the exertion stop ends the run in the cycle that
    reaches its threshold), the last complete cycle before it. ``skip``: the first complete
    cycles not compared (cycle 0 starts from the initial posture, as in
    :func:`early_late_cycles`); a level reached in one of them is compared on the first
    cycle after them. Used by the single-run analysis (tools/task_report.py, skip 0) and the
    study's envelopes at matched exertion (core/analysis/cycle_envelopes.py, skip 1)."""

    borg = np.asarray(borg, dtype=float)
    complete = [seg for seg in segments if seg["complete"]]
    first = first_reaching(borg, BORG_LEVELS if levels is None else levels)
    out: dict[float, dict[str, int] | None] = {}
    for level, pos in exertion_cycles(segments, borg, levels).items():
        reached = None if pos is None else segments[pos]["cycle"]
        done = [i for i, seg in enumerate(complete) if reached is not None and seg["cycle"] <= reached]
        if skip:
            done = ([i for i in done if i >= skip] or [skip]) if reached is not None and len(complete) > skip else []
        out[level] = None if not done else {"position": done[-1], "cycle": complete[done[-1]]["cycle"],
                                            "reached_in_cycle": reached, "reached_index": first[level]}
    return out


def read_task_state(bag_path, steps: np.ndarray) -> np.ndarray | None:
    """(T, 3) /dhm/task_state rows of the recorded ``steps`` (a RunData's), None when the
    bag has no such topic; AnalysisError when a step lacks its message or one is malformed."""

    return read_optional_rows(bag_path, messages.TASK_STATE, steps)


def read_exertion(bag_path, steps: np.ndarray) -> np.ndarray | None:
    """(T, 3) /dhm/exertion rows (borg, borg_raw, limiting_unit) of the recorded ``steps``,
    None when the bag has no such topic (a run without the exertion proxy)."""

    return read_optional_rows(bag_path, messages.EXERTION, steps)


def read_optional_rows(bag_path, topic: str, steps: np.ndarray) -> np.ndarray | None:
    """(T, ...) rows of an optional array topic for the recorded ``steps`` (a RunData's), None
    when the bag has no such topic; AnalysisError when a step lacks its message or one is
    malformed."""

    try:
        bag = open_bag(bag_path)
    except BagError as exc:
        raise AnalysisError(str(exc)) from None
    try:
        if topic not in bag.topics:
            return None
        rows: dict[int, np.ndarray] = {}
        for _topic, _t, msg in bag.messages({topic}):
            try:
                st = messages.decode_array(topic, msg)
            except messages.MessageError as exc:
                raise AnalysisError(f"bag {bag_path}: {exc}") from None
            rows[st.step] = st.array
    finally:
        bag.close()
    missing = [int(k) for k in steps if int(k) not in rows]
    if missing:
        raise AnalysisError(f"bag {bag_path}: {topic} lacks steps {missing[:5]}"
                            f"{' ...' if len(missing) > 5 else ''}")
    return np.array([rows[int(k)] for k in steps])
