"""The lines a designer acts on, first in the report: the verdict, what would change it, the caveats.

For a bag (one operator): how long it kept the task up and why it stopped, the unit that
limits it (the lowest remaining capacity at the end), the scores at the start (the nominal
movement) against the end (the last window). For a study: the time for which 90 % and 75 %
of the population keep the task up (core/analysis/capable.py, with bootstrap CIs), the unit that
limits most operators, the RULA action level at the end; what would change it (the
5th-percentile operator's time, and for a grid the values at which 90 % reach a duration);
the caveats of core/analysis/caveats.py where they apply.
"""

from __future__ import annotations

from collections import Counter
from typing import Any, Mapping, Sequence

import numpy as np

from ..core.analysis.caveats import (
    LIMIT_CYCLE_SWITCHES_PER_MIN,
    hand_misses,
    limit_cycles,
    strength_row_caveat,
)
from ..core.analysis.ergonomics import en1005, reba, rula
from ..core.model import names

NOT_STOPPED = ("cycles:", "duration:", "interrupted:")
"""Stop reasons of core/analysis/task_analysis.py that mean the run ended without its stop criterion."""


def operator_text(params: Mapping[str, Any]) -> str:
    """'preset female-p5 (female, 1.525 m, 51.3 kg)' or 'male, stature 1.75 m, mass 75.0 kg'."""
    from ..core.model.anthropometry import ANSUR_II_PRESETS

    h = {k.split(".", 1)[1]: v for k, v in params.items() if k.startswith("human.")}
    if h.get("preset"):
        stature, mass, _b, sex = ANSUR_II_PRESETS.get(h["preset"], (float("nan"), float("nan"), 0, "?"))
        return f"preset {h['preset']} ({sex}, stature {stature:.3f} m, mass {mass:.1f} kg; ANSUR II)"
    return (f"{h.get('sex', 'male')}, stature {float(h.get('stature', 1.75)):.2f} m, "
            f"mass {float(h.get('mass', 75.0)):.1f} kg")


def _sex(params: Mapping[str, Any]) -> str:
    from ..core.model.anthropometry import ANSUR_II_PRESETS

    preset = params.get("human.preset")
    return ANSUR_II_PRESETS[preset][3] if preset in ANSUR_II_PRESETS else str(params.get("human.sex", "male"))


def minutes(seconds: float) -> str:
    return f"{seconds / 60:.1f} min ({seconds:.0f} s)" if seconds >= 60 else f"{seconds:.1f} s"


def limiting_unit(final_capacity: Mapping[str, Mapping[str, float]], fatigued: Sequence[str]) -> tuple[str, str, float]:
    """(coordinate, direction, capacity) of the fatigued unit with the lowest capacity left."""
    cands = [(v, c, d) for c in fatigued for d, v in (final_capacity.get(c) or {}).items()]
    v, c, d = min(cands)
    return c, d, float(v)


def _scores(nominal: Mapping, end: Mapping) -> str:
    r0, r1 = nominal["rula"], end["rula"]
    b0, b1 = nominal["reba"], end["reba"]
    return (f"RULA {r0['final']} → {r1['final']} (action level {rula.action_level(r0['final'])} → "
            f"{rula.action_level(r1['final'])}: {rula.action_text(rula.action_level(r1['final']))}); "
            f"REBA {b0['final']} → {b1['final']} ({reba.risk(reba.action_level(b1['final']))} risk at the end); "
            f"EN 1005-4 '{en1005.zone_name(nominal['en1005']['overall'])}' → "
            f"'{en1005.zone_name(end['en1005']['overall'])}'")


def bag_verdict(summary: Mapping[str, Any], params: Mapping[str, Any]) -> list[str]:
    """The verdict lines of one run (module doc)."""
    out = []
    task = summary.get("task")
    if task:
        kept, reason = task["stopped_at_s"], task["stop_reason"]
        if reason.startswith(NOT_STOPPED):
            out.append(f"This operator kept the task up for the whole run, {minutes(kept)} ({reason}): "
                       "no stop criterion was met.")
        else:
            out.append(f"This operator kept the task up for {minutes(kept)}; then it stopped: {reason}.")
    else:
        out.append(f"A run of {minutes(summary['t_end'] - summary['t_start'])} without a task (no stop criterion).")
    fat = summary["fatigue"]
    if fat.get("fatigued_coordinates"):
        c, d, v = limiting_unit(fat["final_capacity"], fat["fatigued_coordinates"])
        binds = next((e for e in summary.get("binding", []) if e["coordinate"] == c and e["direction"] == d), None)
        when = (f", its bound binding from t = {binds['onset_time']:.1f} s"
                if binds and binds.get("onset_time") is not None else ", its bound never binding")
        out.append(f"The limiting unit is {c} {d} ({_unit_text(c, d)}): {100 * v:.0f} % of its capacity left at "
                   f"the end{when}.")
    asmt = summary["ergonomics"]
    out.append(f"Scores at the start (nominal movement) against the end (last {asmt['windows']['window_s']:g} s): "
               + _scores(asmt["nominal_max"], asmt["windows"]["max"][-1]) + ".")
    return out


MUSCLE_GROUPS = {
    # base coordinate: (positive direction, negative direction), signs as README and core/model/names.py use them
    "sc_elevation": ("shoulder-girdle elevators", "shoulder-girdle depressors"),
    "arm_flex": ("shoulder flexors", "shoulder extensors"),
    "arm_add": ("shoulder adductors", "shoulder abductors"),
    "arm_rot": ("shoulder internal rotators", "shoulder external rotators"),
    "elbow_flex": ("elbow flexors", "elbow extensors"),
    "lumbar_extension": ("trunk extensors", "trunk flexors"),
}
"""The muscle group of a unit in words, where the sign convention is stated in the project."""


def _unit_text(coordinate: str, direction: str) -> str:
    """'the right shoulder abductors', or 'right sc_protraction, negative direction'."""
    side = names.side_of(coordinate)
    where = {"r": "right", "l": "left"}.get(side or "", "")
    group = MUSCLE_GROUPS.get(names.base_name(coordinate))
    if group:
        return f"the {where + ' ' if where else ''}{group[names.DIRECTIONS.index(direction)]}"
    return f"{where + ' ' if where else ''}{names.base_name(coordinate)}, {direction} direction"


def bag_caveats(summary: Mapping[str, Any], params: Mapping[str, Any]) -> list[str]:
    out = []
    for lc in limit_cycles(summary.get("binding", []), summary["t_end"])[:5]:
        out.append(f"Controller limit cycle: the bound of {lc['unit']} switches on and off "
                   f"{lc['switches_per_min']:.0f} times per minute from t = {lc['from_s']:.1f} s ({lc['episodes']} "
                   f"binding episodes; > {LIMIT_CYCLE_SWITCHES_PER_MIN:g}/min): score changes after then may be the "
                   "controller hitting and leaving the bound, not the operator's strategy.")
    miss = hand_misses(summary["task"]) if summary.get("task") else None
    if miss:
        out.append(f"Hand error above tolerance: in {len(miss['cycles'])} cycles a target was missed by more than "
                   f"{1000 * miss['tolerance_m']:.0f} mm (worst {1000 * miss['worst_m']:.1f} mm, {miss['task']}, "
                   f"cycle {miss['worst_cycle']}): there the task was no longer done as prescribed.")
    fat = summary["fatigue"]
    units = [(e["coordinate"], e["direction"]) for e in summary.get("binding", [])]
    if fat.get("fatigued_coordinates"):
        c, d, _ = limiting_unit(fat["final_capacity"], fat["fatigued_coordinates"])
        units.insert(0, (c, d))
    out += strength_caveats(units, _sex(params))
    return out


def strength_caveats(units: Sequence[tuple[str, str]], sex: str) -> list[str]:
    seen, out = set(), []
    for c, d in units:
        key = (names.base_name(c), d)
        if key in seen:
            continue
        seen.add(key)
        why = strength_row_caveat(c, d, sex)
        if why:
            out.append(f"Strength of {c} {d} (limiting or binding here) is {why.split(';')[0]}: "
                       "docs/strength-table.md.")
    return out


# --------------------------------------------------------------------------- study

def _threshold(th: Mapping[str, Any], longest: float) -> str:
    if th["time_s"] is None:
        return f"at least {minutes(longest)} (the longest run: the share does not fall below it within the runs)"
    lo = "—" if th["ci_low_s"] is None else minutes(th["ci_low_s"])
    hi = f"beyond the longest run ({minutes(longest)})" if th["ci_high_s"] is None else minutes(th["ci_high_s"])
    return f"{minutes(th['time_s'])} (95 % CI {lo} to {hi})"


def study_verdict(capable: Mapping[str, Any], end_levels: Sequence[int],
                  limiting: Sequence[tuple[str, str]], stop_units: Sequence[str] = ()) -> list[str]:
    """``capable``: core/analysis/capable.py's summary; ``end_levels``: each run's RULA action level in
    its last window; ``limiting``: each run's (coordinate, direction) with the least capacity left;
    ``stop_units``: the muscle-group unit each exertion-stopped run's stop names (it sets the stop,
    so it is the limiting unit when there is one)."""
    longest = capable["longest_run_s"]
    th = capable["thresholds"]
    out = [f"90 % of this population can keep this task up for {_threshold(th['90'], longest)}; "
           f"75 % for {_threshold(th['75'], longest)} ({capable['operators']} runs, {capable['stopped']} stopped, "
           f"{capable['censored']} reached the end of their run)."]
    if stop_units:
        unit, k = Counter(stop_units).most_common(1)[0]
        out.append(f"The limiting unit is the muscle-group unit {unit}: its exertion set the stop in {k} of "
                   f"{len(stop_units)} stopped runs (Borg CR-10 proxy, fatigue.unit_map).")
    elif limiting:
        (c, d), k = Counter(limiting).most_common(1)[0]
        out.append(f"The limiting unit is {c} {d} ({_unit_text(c, d)}): the lowest capacity left at the end in "
                   f"{k} of {len(limiting)} runs.")
    if end_levels:
        med = int(np.median(end_levels))
        out.append(f"At the end RULA reaches action level {max(end_levels)} at worst, {med} for the median operator "
                   f"({rula.action_text(max(end_levels))}).")
    return out


def _value(v: float, unit: str) -> str:
    return f"{v:g} {unit}"


def lever_lines(lv: dict) -> list[str]:
    """One sentence per lever of fatigue_dhm_ros/study/outcome.py ``levers``: the force (the largest
    gridded value at which the level still reaches the duration) and the target height (the
    gridded heights at which it does), or 'not in this study's grid'."""
    out = []
    for name, e in lv.items():
        pct, dur = f"{100 * e['level']:g} %", minutes(e["duration_s"])
        if not e["in_grid"]:
            out.append(f"{e['what']} at which {pct} keep the task up for {dur}: not in this study's grid "
                       f"(a study.grid over {e['grid_key']} would give it)")
            continue
        for key, g in e["keys"].items():
            shares = ", ".join(f"{_value(v, g['unit'])}: {100 * sh:.0f} %" for v, sh in g["values"])
            if name == "force":
                verdict = (f"up to {_value(g['limit'], g['unit'])}" if g["limit"] is not None else
                           f"none of the grid's forces (the smallest, {_value(g['values'][0][0], g['unit'])}, "
                           "is already too much)")
            else:
                verdict = (", ".join(_value(v, g["unit"]) for v in g["reaching"]) if g["reaching"]
                           else "none of the grid's heights")
            out.append(f"{e['what']} at which {pct} keep the task up for {dur}, by the grid of {key}"
                       f"{' (its z)' if g.get('component') else ''}: {verdict}; share capable per value: {shares}")
    return out


def study_changes(capable: Mapping[str, Any], grid: Mapping[str, Any] | None,
                  levers: Mapping[str, Any] | None = None) -> list[str]:
    """The 5th-percentile operator's maximum duration; the force and the target height at
    which 90 % reach the chosen duration, or that the grid lacks them (``levers``:
    fatigue_dhm_ros/study/outcome.py's); the share per value of every other gridded parameter."""
    longest = capable["longest_run_s"]
    out = [f"The task's maximum duration for the 5th-percentile operator (95 % of the population still capable): "
           f"{_threshold(capable['p5_operator_s'], longest)}."]
    out += [x[0].upper() + x[1:] + "." for x in lever_lines(levers or {})]
    lever_keys = {k for e in (levers or {}).values() for k in e["keys"]}
    for key, g in ((k, g) for k, g in (grid or {}).items() if k not in lever_keys):
        vals = "; ".join(f"{key} = {v:g}: {100 * sh:.0f} %" for v, sh in g["values"])
        reach = ", ".join(f"{v:g}" for v in g["reaching"])
        out.append(f"Share capable at {minutes(g['duration_s'])} per value of the grid ({vals}): "
                   + (f"{100 * g['level']:g} % reach it at {key} = {reach}." if reach else
                      f"no value of the grid lets {100 * g['level']:g} % reach it."))
    return out
