"""When a report's reading of a run needs a warning next to it.

- :func:`limit_cycles` — a fatigued bound whose binding flag switches on and off more than
  :data:`LIMIT_CYCLE_SWITCHES_PER_MIN` times per minute: the constrained controller hits
  the bound, backs off and hits it again (a limit cycle of the on/off constraint, not a
  tremor of the operator); score escalations in that time may come from it. The rate is
  the switches of the flag (two per binding episode) over the time from the first binding
  to the run's end. The threshold is a choice: a posture change every 6 s at most, slower
  than the 1-2 s cycles of a repetitive task and far faster than fatigue (minutes).
- :func:`hand_misses` — the task cycles in which a hand (a ``stop.tasks`` frame) missed a
  target by more than the task's ``stop.tolerance``: the operator no longer did the task
  as prescribed there, whatever the stop criterion made of it.
- :func:`strength_row_caveat` — a unit whose Γ_max row (core/model/strength_sources.py) is an
  estimate (``Row.estimate``), or, for a woman, derived from a men-only source by the
  row's scaling rule (docs/strength-table.md says which).
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

from ..model import names
from ..model import strength_sources as src

LIMIT_CYCLE_SWITCHES_PER_MIN = 10.0
"""Binding-flag switches per minute above which a bound's binding is a controller limit cycle."""


def switch_rate(episodes: int, first_time: float, t_end: float) -> float:
    """Switches of the binding flag per minute: two per episode, from its first binding to the end."""
    span = max(float(t_end) - float(first_time), 1e-9) / 60.0
    return 2.0 * int(episodes) / span


def limit_cycles(binding: Sequence[Mapping[str, Any]], t_end: float,
                 threshold: float = LIMIT_CYCLE_SWITCHES_PER_MIN) -> list[dict[str, Any]]:
    """The units of ``binding`` (core/analysis/indicators.py ``binding_onsets`` entries) that switch
    faster than ``threshold``: [{unit, switches_per_min, episodes, from_s}], fastest first."""
    out = []
    for e in binding:
        if e.get("episodes", 0) < 2:
            continue
        rate = switch_rate(e["episodes"], e["first_time"], t_end)
        if rate > threshold:
            out.append({"unit": f"{e['coordinate']} {e['direction']}", "switches_per_min": rate,
                        "episodes": int(e["episodes"]), "from_s": float(e["first_time"])})
    return sorted(out, key=lambda x: -x["switches_per_min"])


def hand_misses(task: Mapping[str, Any]) -> dict[str, Any] | None:
    """{tolerance_m, cycles, worst_m, worst_cycle, task} of the cycles of a task summary
    (core/analysis/task_analysis.py) whose miss of a ``stop.tasks`` frame exceeds the tolerance; None when none does."""
    stop = task.get("stop_criterion") or {}
    tol = stop.get("tolerance_m")
    watched = set(stop.get("tasks") or ())
    if tol is None:
        return None
    bad, worst = [], (0.0, None, None)
    for c in task.get("cycles", []):
        over = [(m, t) for phase in c.get("miss_m", {}).values() for t, m in phase.items()
                if (not watched or t in watched) and m > tol]
        if over:
            bad.append(c["cycle"])
            m, t = max(over)
            if m > worst[0]:
                worst = (m, c["cycle"], t)
    if not bad:
        return None
    return {"tolerance_m": tol, "cycles": bad, "worst_m": worst[0], "worst_cycle": worst[1], "task": worst[2]}


def strength_row_caveat(coordinate: str, direction: str, sex: str) -> str | None:
    """Why the Γ_max of ``coordinate`` ``direction`` (names.DIRECTIONS) is not a measured
    value for this sex, or None when it is one."""

    base, d = names.base_name(coordinate), names.DIRECTIONS.index(direction)
    row = next((r for r in src.ROWS if r.coord == base and r.direction == d), None)
    if row is None:
        return f"no strength row for {base} {direction}"
    if row.estimate:
        return f"an estimate ({row.estimate})"
    primary = [c for c in row.checks if c.primary]
    if sex == "female" and primary and not any(c.sex == "female" for c in primary):
        return f"derived for women from a men-only source ({row.scaling})"
    return None
