"""What a study's runs say about the task: times to stop, percent capable, compensations.

:func:`study_outcome` takes the ``ok`` runs' results (result.json, with ``params``) and
signals (signals.npz) and gives the entries of summary.json that a designer reads
(docs/reference/study-format.md): ``time_to_stop`` (per sex), ``capable`` (core/analysis/capable.py, over
all runs; ``capable_by_grid`` per grid point when the study has a grid) and
``compensations`` (core/analysis/compensations.py), plus the per-run stops and compensations for
operators.csv. Runs stop at different times; each is used up to its own end.

:func:`grid_capable` answers "at which value of a gridded parameter (a force, a target
height) do 90 % of the operators keep the task up for a chosen duration".
"""

from __future__ import annotations

import json
from typing import Any, Mapping, Sequence

from fatigue_dhm_ros.core.analysis.capable import (
    LEVELS,
    N_RESAMPLES,
    OperatorStop,
    capable_summary,
    kaplan_meier,
    share_at,
    time_to_stop_stats,
)
from fatigue_dhm_ros.core.analysis.compensations import compensation_shares, reaching_side, run_compensations
from fatigue_dhm_ros.core.analysis.indicators import human_from_params
from fatigue_dhm_ros.study.runner import run_stop


def _point_key(grid: Mapping[str, Any]) -> str:
    return json.dumps(grid or {}, sort_keys=True)


def study_outcome(results: Sequence[Mapping[str, Any]], signals: Sequence[Mapping[str, Any]], *, cycles: int = 10,
                  n_resamples: int = N_RESAMPLES, seed: int = 0) -> dict[str, Any]:
    """{stops: {run id: OperatorStop}, compensations: {run id: dict | None}, summary: {...}}."""
    stops: dict[str, OperatorStop] = {}
    comps: dict[str, Any] = {}
    for r, s in zip(results, signals):
        stops[r["id"]] = run_stop(r, s)
        params = r.get("params") or {}
        measurable = reaching_side(params) is not None and "task_state" in s
        comps[r["id"]] = run_compensations(s, params, human_from_params(params), cycles) if measurable else None
    summary: dict[str, Any] = {}
    if stops:
        listed = list(stops.values())
        summary["time_to_stop"] = time_to_stop_stats(listed)
        summary["capable"] = capable_summary(listed, levels=LEVELS, n_resamples=n_resamples, seed=seed)
        points: dict[str, list[OperatorStop]] = {}
        grids = {}
        for r in results:
            key = _point_key(r.get("grid"))
            points.setdefault(key, []).append(stops[r["id"]])
            grids[key] = r.get("grid") or {}
        if len(points) > 1:
            summary["capable_by_grid"] = [
                {"grid": grids[k], **{x: v for x, v in capable_summary(p, levels=LEVELS, n_resamples=n_resamples,
                                                                        seed=seed).items() if x != "stops"}}
                for k, p in points.items()]
    if any(c is not None for c in comps.values()):
        summary["compensations"] = compensation_shares(list(comps.values()))
    return {"stops": stops, "compensations": comps, "summary": summary}


def grid_capable(grids: Mapping[str, Mapping[str, Any]], stops: Sequence[OperatorStop], duration_s: float,
                 level: float = 0.9) -> dict[str, Any]:
    """For each gridded parameter with numeric values (``grids``: {run id: grid point}): the
    share capable at ``duration_s`` at each value (the other grid parameters pooled) and the
    values at which at least ``level`` reach it ({parameter: {values: [[value, share]],
    reaching: [values], level, duration_s}})."""
    out: dict[str, Any] = {}
    for key in sorted({k for g in grids.values() for k in g}):
        values = sorted({g[key] for g in grids.values() if isinstance(g.get(key), (int, float))})
        if len(values) < 2:
            continue
        rows = []
        for v in values:
            at = [s for s in stops if grids.get(s.run, {}).get(key) == v]
            rows.append([v, share_at(kaplan_meier([s.time_s for s in at], [s.stopped for s in at]), duration_s)])
        out[key] = {"values": rows, "reaching": [v for v, sh in rows if sh >= level], "level": level,
                    "duration_s": duration_s}
    return out
