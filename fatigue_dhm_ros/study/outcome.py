"""What a study's runs say about the task: times to stop, percent capable, compensations.

:func:`study_outcome` takes the ``ok`` runs' results (result.json, with ``params``) and
signals (signals.npz) and gives the entries of summary.json that a designer reads
(docs/reference/study-format.md): ``time_to_stop`` (per sex), ``capable`` (core/analysis/capable.py, over
all runs; ``capable_by_grid`` per grid point when the study has a grid) and
``compensations`` (core/analysis/compensations.py), plus the per-run stops and compensations for
operators.csv. Runs stop at different times; each is used up to its own end.

:func:`grid_capable` answers "at which value of a gridded parameter (a force, a target
height) do 90 % of the operators keep the task up for a chosen duration"; :func:`levers`
picks the task's force and target height out of it, or says the grid lacks them.
"""

from __future__ import annotations

import json
import re
from typing import Any, Mapping, Sequence

from ..core.analysis.capable import (
    LEVELS,
    N_RESAMPLES,
    OperatorStop,
    capable_summary,
    kaplan_meier,
    share_at,
    time_to_stop_stats,
)
from ..core.analysis.compensations import compensation_shares, reaching_side, run_compensations
from ..core.analysis.indicators import human_from_params
from .runner import run_stop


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


def _number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _grid_numbers(values: Sequence[Any]) -> tuple[dict[str, float], str | None] | None:
    """{repr of a gridded value: the number it stands for}, and the component taken: the
    value itself when numeric, the z of 3-vectors that differ in z only (a target's
    ``offset``: its height); None for other values."""
    if all(_number(v) for v in values):
        return {json.dumps(v): float(v) for v in values}, None
    if all(isinstance(v, list) and len(v) == 3 and all(_number(x) for x in v) for v in values) \
            and len({(v[0], v[1]) for v in values}) == 1:
        return {json.dumps(v): float(v[2]) for v in values}, "z"
    return None


def grid_capable(grids: Mapping[str, Mapping[str, Any]], stops: Sequence[OperatorStop], duration_s: float,
                 level: float = 0.9) -> dict[str, Any]:
    """For each gridded parameter with numeric values, or with 3-vectors that differ in z
    only (``component`` 'z': a target's height), (``grids``: {run id: grid point}): the share
    capable at ``duration_s`` at each value (the other grid parameters pooled) and the
    values at which at least ``level`` reach it ({parameter: {values: [[value, share]],
    reaching: [values], level, duration_s, component}})."""
    out: dict[str, Any] = {}
    for key in sorted({k for g in grids.values() for k in g}):
        given = [g[key] for g in grids.values() if key in g]
        numbers = _grid_numbers(given)
        if numbers is None or len(set(numbers[0].values())) < 2:
            continue
        of, component = numbers
        rows = []
        for v in sorted(set(of.values())):
            at = [s for s in stops if key in grids.get(s.run, {}) and of[json.dumps(grids[s.run][key])] == v]
            rows.append([v, share_at(kaplan_meier([s.time_s for s in at], [s.stopped for s in at]), duration_s)])
        out[key] = {"values": rows, "reaching": [v for v, sh in rows if sh >= level], "level": level,
                    "duration_s": duration_s, "component": component}
    return out


LEVERS = (
    # name, what, the grid keys that set it, unit, the key to grid
    ("force", "the task's force", re.compile(r"^task\.[^.]+\.force\.magnitude$"), "N",
     "task.<phase>.force.magnitude"),
    ("target_height", "the target height", re.compile(r"^task\.[^.]+\.[^.]+\.(scaled_)?offset$"), "m",
     "task.<phase>.<frame task>.offset or scaled_offset (its z)"),
)
"""The task parameters whose grid answers "at which value do 90 % reach a chosen duration"."""


def levers(by_grid: Mapping[str, Mapping[str, Any]], duration_s: float, level: float = 0.9) -> dict[str, Any]:
    """What would change the verdict, from :func:`grid_capable`'s ``by_grid``: for the task's
    force and the target height, whether the study's grid holds it and, when it does, per
    gridded key the share at each value and the values at which ``level`` reach ``duration_s``;
    for the force also ``limit``, the largest force up to which every gridded force reaches
    it (None: not even the smallest), as the share falls with the force."""
    out: dict[str, Any] = {}
    for name, what, pattern, unit, hint in LEVERS:
        keys = [k for k in by_grid if pattern.match(k) and (name != "target_height" or by_grid[k]["component"])]
        entry: dict[str, Any] = {"what": what, "unit": unit, "in_grid": bool(keys), "duration_s": duration_s,
                                 "level": level, "grid_key": hint, "keys": {}}
        for k in keys:
            g = dict(by_grid[k], unit="× the target's scale" if k.endswith("scaled_offset") else unit)
            if name == "force":
                short = next((i for i, (_, sh) in enumerate(g["values"]) if sh < level), len(g["values"]))
                g["limit"] = g["values"][short - 1][0] if short else None
            entry["keys"][k] = g
        out[name] = entry
    return out
