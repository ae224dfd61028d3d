"""Scores of a whole run: every step, every task cycle, and where the run goes beyond its
nominal movement.

The nominal movement is the unfatigued start: the first task cycle when the run has
cycles (``run.task_state``, docs/reference/contract.md: cycle, phase, phase_time), otherwise the first
``nominal_s`` seconds. A body part *escalates* when its score rises above the highest score
it had in the nominal movement (designers assess the worst posture of the ideal movement,
so anything above that is what they would miss); the action level of the method's final
score is one more 'part'.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np

from ...config.params import ParameterError
from ...model import names
from ...model.constants import G  # kg-force of a hand force: the methods state loads in kg
from ..indicators import AnalysisError, default_window, human_from_params, windows
from ..task_analysis import task_state_from_params
from . import en1005, iso11226, reba, rula
from .mapping import body_angles
from .settings import ErgonomicsSettings, resolve_tristate
from .tables import RULA_REPEATED_PER_MIN, STATIC_HOLD_S

METHOD_PARTS = {
    "rula": rula.PARTS + ("final", "action_level"),
    "reba": reba.PARTS + ("final", "action_level"),
    "en1005": ("upper_arm_r", "upper_arm_l", "trunk", "overall"),
}


@dataclass(frozen=True)
class TaskFactors:
    """What the methods need from the task besides the posture."""

    frequency_per_min: float
    static: bool
    repeated: bool
    cycles: int
    source: str


def task_state_of(run, task=None) -> np.ndarray | None:
    """(T, 3) cycle, phase, phase_time: the bag's /dhm/task_state (``run.task_state``), or
    rebuilt from the run's ``task`` (its TaskSpec, from the configuration tree the caller
    parsed: core/runtime/config_tree.py task_run_config), or None without a task."""
    ts = getattr(run, "task_state", None)
    if ts is not None and np.asarray(ts).size:
        return np.asarray(ts, dtype=float)
    return None if task is None else task_state_from_params(task, run.steps)


def cycle_index(run, task=None) -> np.ndarray | None:
    """(T,) cycle of every step (task state column 0), or None without a task."""
    ts = task_state_of(run, task)
    if ts is None:
        return None
    ts = np.asarray(ts, dtype=float)
    if ts.size == 0 or ts.shape[0] != len(run.times):
        return None
    return (ts[:, 0] if ts.ndim == 2 else ts).astype(int)


def task_factors(times: np.ndarray, cycles: np.ndarray | None, cfg: ErgonomicsSettings) -> TaskFactors:
    """Movement frequency (cycles per minute), static and repeated flags, from the task's cycles
    (or ``cfg.frequency_per_min``); a run without cycles is a held posture."""
    duration = float(times[-1] - times[0]) if len(times) > 1 else 0.0
    n_cycles = 0 if cycles is None else int(len(np.unique(cycles)))
    if cfg.frequency_per_min >= 0:
        freq, source = cfg.frequency_per_min, "parameter ergonomics.frequency_per_min"
    elif cycles is not None and n_cycles > 1 and duration > 0:
        completed = n_cycles - 1      # cycle starts after the first one, per minute
        freq, source = completed / (duration / 60.0), "task cycles (/dhm/task_state)"
    else:
        freq, source = 0.0, "no task cycles: a held posture"
    static = resolve_tristate(cfg.static, n_cycles <= 1 and duration > STATIC_HOLD_S)
    repeated = resolve_tristate(cfg.repeated, freq >= RULA_REPEATED_PER_MIN)
    return TaskFactors(float(freq), bool(static), bool(repeated), n_cycles, source)


def hand_loads_kg(run) -> dict[str, np.ndarray]:
    """(T,) kg-force on each grip point from /dhm/external_wrench (bodies of the run)."""
    out = {s: np.zeros(len(run.times)) for s in names.SIDES}
    w = np.asarray(getattr(run, "external_wrench", np.zeros((len(run.times), 0, 6))), dtype=float)
    for b, body in enumerate(getattr(run, "bodies", ())):
        for s in names.SIDES:
            if body == names.grip_frame(s) and b < w.shape[1]:
                out[s] = out[s] + np.linalg.norm(w[:, b, :3], axis=1) / G
    return out


def working_sides(run, loads: Mapping[str, np.ndarray], cfg: ErgonomicsSettings) -> tuple[str, ...]:
    """The arms to assess: as set, or (auto) those with a hand task (``hand_r``, ``grip_l`` …)
    or a load on their grip point; both when no arm works (RULA: "only the right or left side
    is assessed at a time … if undecided, the observer would assess both sides", 1993)."""
    if cfg.sides != "auto":
        return names.SIDES if cfg.sides == "both" else (cfg.sides,)
    tasks = set(getattr(run, "tasks", ()))
    sides = tuple(s for s in names.SIDES
                  if {f"hand_{s}", names.grip_frame(s)} & tasks or float(np.max(loads[s], initial=0.0)) > 0.0)
    return sides or names.SIDES


def score_angles(a: Mapping[str, np.ndarray], cfg: ErgonomicsSettings, loads: Mapping[str, np.ndarray],
                 factors: TaskFactors, sides: tuple[str, ...] = names.SIDES) -> dict[str, dict[str, np.ndarray]]:
    """RULA and REBA for each side of ``sides``, the worse of them per step (``rula``, ``reba``;
    ``side`` 0 right, 1 left) and EN 1005-4.

    RULA scores each arm with its own hand load; REBA's load is both hands' together."""
    total = loads["r"] + loads["l"]
    out: dict[str, dict[str, np.ndarray]] = {}
    for s in sides:
        out[f"rula_{s}"] = rula.score(a, s, cfg, loads[s], factors.static, factors.repeated)
        out[f"reba_{s}"] = reba.score(a, s, cfg, total, factors.static, factors.repeated)
    for m in ("rula", "reba"):
        first, last = out[f"{m}_{sides[0]}"], out[f"{m}_{sides[-1]}"]
        pick_first = first["final"] >= last["final"]
        out[m] = {k: np.where(pick_first, first[k], last[k]) for k in first}
        out[m]["side"] = np.where(pick_first, names.SIDES.index(sides[0]), names.SIDES.index(sides[-1]))
    out["en1005"] = en1005.score(a, factors.frequency_per_min)
    return out


def nominal_mask(times: np.ndarray, cycles: np.ndarray | None, nominal_s: float) -> tuple[np.ndarray, str]:
    if cycles is not None and len(np.unique(cycles)) > 1:
        first = cycles[0]
        return cycles == first, f"first task cycle (cycle {int(first)})"
    mask = times < times[0] + nominal_s - 1e-9
    mask[0] = True
    return mask, f"first {nominal_s:g} s"


def escalations(times: np.ndarray, scores: Mapping[str, Mapping[str, np.ndarray]], nominal: np.ndarray,
                cycles: np.ndarray | None = None) -> list[dict[str, Any]]:
    """Body parts (and action levels) whose score rises above their nominal maximum."""
    out = []
    for method, parts in METHOD_PARTS.items():
        for part in parts:
            x = np.asarray(scores[method][part])
            ref = int(x[nominal].max())
            above = (x > ref) & ~nominal
            if not above.any():
                continue
            k = int(np.argmax(above))
            e = {"method": method, "part": part, "nominal_max": ref, "max": int(x.max()),
                 "first_time": float(times[k]), "fraction_above": float(above.mean())}
            if cycles is not None:
                e["first_cycle"] = int(cycles[k])
            out.append(e)
    out.sort(key=lambda e: (e["first_time"], e["method"]))
    return out


def distribution(x: np.ndarray) -> dict[str, float]:
    vals, counts = np.unique(np.asarray(x, dtype=int), return_counts=True)
    return {str(int(v)): float(c) / len(x) for v, c in zip(vals, counts)}


ANGLE_EDGES = {
    "trunk_flexion": "RULA 5/20/60, REBA ±5/20/60, −20 (extension); ISO 11226 20/60 (static postures)",
    "trunk_side_bend": "10 (RULA/REBA flag, EN 1005-4)", "trunk_twist": "10 (RULA/REBA flag, EN 1005-4)",
    "neck_flexion": "RULA −5/10/20, REBA −5/20", "neck_side_bend": "10", "neck_twist": "10",
    "upper_arm_flexion": "−20/20/45/90", "upper_arm_abduction": "20 (abducted)",
    "shoulder_raise": "10 (raised)", "upper_arm_rotation": "45 (REBA rotated)", "elbow_flexion": "60/100",
    "wrist_flexion": "5/15", "wrist_deviation": "10", "wrist_twist": "60 (end of range)",
    "upper_arm_elevation_world": "EN 1005-4 20/60", "knee_flexion": "REBA 30/60",
    "head_inclination": "ISO 11226 25/85 (static postures)",
}
"""The band edges (degrees) each angle is scored against, with the default settings."""


def angle_ranges(a: Mapping[str, np.ndarray], sides: tuple[str, ...], nominal: np.ndarray,
                 late: np.ndarray) -> dict[str, dict[str, Any]]:
    """[min, max] of every scored angle in the nominal movement, the last window and the run,
    with the band edges it is scored against: how close the movement comes to the next score."""
    out = {}
    for base, edges in ANGLE_EDGES.items():
        for key in ([base] if base in a else [f"{base}_{s}" for s in sides]):
            x = np.asarray(a[key])
            out[key] = {"nominal": [float(x[nominal].min()), float(x[nominal].max())],
                        "late": [float(x[late].min()), float(x[late].max())],
                        "run": [float(x.min()), float(x.max())], "edges": edges}
    return out


def per_group_max(scores, groups: np.ndarray) -> list[dict[str, Any]]:
    """Per group (cycle or window index) the maximum of every part."""
    out = []
    for g in np.unique(groups):
        sel = groups == g
        out.append({"index": int(g), "n": int(sel.sum()),
                    **{m: {p: int(np.asarray(scores[m][p])[sel].max()) for p in parts}
                       for m, parts in METHOD_PARTS.items()}})
    return out


def assess_run(run, cfg: ErgonomicsSettings | None = None, human=None, window: float | None = None,
               nominal_s: float | None = None, task=None) -> dict[str, Any]:
    """The ergonomic assessment of a run (JSON-ready after ``analysis.to_jsonable``); ``task``:
    the run's TaskSpec (None: none), whose cycles count when the run has no task_state."""

    try:
        cfg = cfg or ErgonomicsSettings.from_params(getattr(run, "params", {}))
    except ParameterError as exc:
        raise AnalysisError(f"ergonomics parameters of the run: {exc}") from None
    human = human if human is not None else human_from_params(run.params)
    times = np.asarray(run.times, dtype=float)
    window = default_window(times) if window is None else float(window)
    nominal_s = window if nominal_s is None else float(nominal_s)
    a = body_angles(human, run.q, run.base, getattr(run, "contact_wrenches", None))
    cycles = cycle_index(run, task)
    factors = task_factors(times, cycles, cfg)
    loads = hand_loads_kg(run)
    sides = working_sides(run, loads, cfg)
    sc = score_angles(a, cfg, loads, factors, sides)
    nominal, nominal_kind = nominal_mask(times, cycles, nominal_s)
    win_idx = np.zeros(len(times), dtype=int)
    wins = windows(times, window)
    for i, (i0, i1, _, _) in enumerate(wins):
        win_idx[i0:i1] = i
    out: dict[str, Any] = {
        "settings": cfg.to_params(),
        "sides": list(sides),
        "task": {"frequency_per_min": factors.frequency_per_min, "frequency_source": factors.source,
                 "static": factors.static, "repeated": factors.repeated, "cycles": factors.cycles,
                 "max_hand_load_kg": {s: float(loads[s].max()) for s in names.SIDES}},
        "nominal": {"kind": nominal_kind, "t0": float(times[nominal][0]), "t1": float(times[nominal][-1])},
        "steps": {"t": np.round(times, 6), **{m: {p: sc[m][p] for p in parts} for m, parts in METHOD_PARTS.items()},
                  "angles_deg": {k: np.round(a[k], 3) for k in (
                      "trunk_flexion", "trunk_side_bend", "trunk_twist", "neck_flexion", "head_inclination",
                      *(f"{q}_{s}" for s in sides for q in ("upper_arm_flexion", "upper_arm_abduction",
                                                            "upper_arm_elevation_world", "shoulder_raise",
                                                            "elbow_flexion")))}},
        "distribution": {m: {p: distribution(sc[m][p]) for p in ("final", "action_level")}
                         for m in ("rula", "reba")} | {"en1005": {"overall": distribution(sc["en1005"]["overall"])}},
        "nominal_max": {m: {p: int(np.asarray(sc[m][p])[nominal].max()) for p in parts}
                        for m, parts in METHOD_PARTS.items()},
        "run_max": {m: {p: int(np.asarray(sc[m][p]).max()) for p in parts} for m, parts in METHOD_PARTS.items()},
        "windows": {"window_s": window, "t0": [w[2] for w in wins], "t1": [w[3] for w in wins],
                    "max": per_group_max(sc, win_idx)},
        "escalations": escalations(times, sc, nominal, cycles),
        "angle_ranges_deg": angle_ranges(a, sides, nominal, times >= times[-1] - window + 1e-9),
        "iso11226": iso11226.summary(a, times, factors.static, cfg.neutral_deg),
    }
    if cycles is not None:
        out["cycles"] = per_group_max(sc, cycles)
    out["verdict"] = verdict(out)
    return out


def run_length(x) -> dict[str, list[int]]:
    """A per-step integer series as runs: ``value[k]`` holds from step ``index[k]`` to the next index."""
    x = np.asarray(x, dtype=int)
    idx = np.flatnonzero(np.r_[True, x[1:] != x[:-1]])
    return {"index": idx.tolist(), "value": x[idx].tolist()}


def expand_run_length(rle: Mapping[str, Sequence[int]], n: int) -> np.ndarray:
    """Inverse of :func:`run_length` for a series of ``n`` steps."""
    idx = np.asarray(rle["index"], dtype=int)
    counts = np.diff(np.r_[idx, n])
    return np.repeat(np.asarray(rle["value"], dtype=int), counts)


def for_summary(assessment: Mapping[str, Any]) -> dict[str, Any]:
    """The assessment as summary.json stores it: the per-step scores run-length encoded
    (``steps``: ``n``, ``t_start``, ``dt`` and per method and part ``{index, value}``), the
    per-step angles left out (their ranges are in ``angle_ranges_deg``)."""
    st = assessment["steps"]
    t = np.asarray(st["t"], dtype=float)
    steps = {"n": int(len(t)), "t_start": float(t[0]), "dt": float(np.median(np.diff(t))) if len(t) > 1 else 0.0,
             "encoding": "run-length: value[k] from step index[k] to the next index"}
    steps.update({m: {p: run_length(st[m][p]) for p in parts} for m, parts in METHOD_PARTS.items()})
    out = {**assessment, "steps": steps}
    iso = assessment.get("iso11226", {})
    if "steps" in iso:
        out["iso11226"] = {**iso, "steps": {p: run_length(v) for p, v in iso["steps"].items()}}
    return out


PART_NAMES = {"upper_arm": "upper arm", "lower_arm": "lower arm", "wrist_twist": "wrist twist",
              "final": "final score", "action_level": "action level", "upper_arm_r": "right upper arm",
              "upper_arm_l": "left upper arm", "overall": "worst zone"}
METHOD_NAMES = {"rula": "RULA", "reba": "REBA", "en1005": "EN 1005-4"}


def describe(e: Mapping[str, Any]) -> str:
    """One sentence for one escalation."""
    part = PART_NAMES.get(e["part"], e["part"])
    when = f"at t = {e['first_time']:.1f} s" + (f" (cycle {e['first_cycle']})" if "first_cycle" in e else "")
    if e["method"] == "en1005":
        lvl = f"zone '{en1005.zone_name(e['max'])}' (nominal: '{en1005.zone_name(e['nominal_max'])}')"
    else:
        lvl = f"{e['max']} (nominal maximum {e['nominal_max']})"
    return (f"{METHOD_NAMES[e['method']]} {part} rises to {lvl} {when}; above nominal "
            f"{100 * e['fraction_above']:.0f} % of the run")


def verdict(assessment: Mapping[str, Any]) -> list[str]:
    """Sentences for the report and the CLI: action levels first, then the body parts."""
    esc = assessment["escalations"]
    if not esc:
        return ["No body part scores higher than in the nominal movement "
                f"({assessment['nominal']['kind']}): the fatigued run stays at the nominal action levels."]
    levels = [e for e in esc if e["part"] in ("action_level", "overall")]
    parts = [e for e in esc if e["part"] not in ("action_level", "overall", "final")]
    return [describe(e) for e in levels] + [describe(e) for e in parts]
