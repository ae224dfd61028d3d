"""``operators.csv`` of a study: one row per run (operator × noise seed × grid point).

Columns: the run and its operator (id, preset, sex, stature m, mass kg), the overall
strength and endurance factors and each group's own (core/model/population.py: ``strength.<group>``,
``endurance.<group>``), the noise seed and grid point, the run's status, its time to stop
(s), whether it stopped (false: right-censored at that time) and why, and the four
compensations of core/analysis/compensations.py (empty where not measured).
"""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any, Mapping, Sequence

from ..core.analysis.compensations import COMPENSATIONS

FIXED = ("run", "operator", "preset", "sex", "stature_m", "mass_kg", "strength_scale", "endurance_scale")
TAIL = ("seed", "status", "time_to_stop_s", "stopped", "stop_reason", *(k for k, _, _, _ in COMPENSATIONS))


def operator_rows(results: Sequence[Mapping[str, Any]], stops: Mapping[str, Any],
                  comps: Mapping[str, Mapping[str, Any] | None]) -> tuple[list[str], list[dict[str, Any]]]:
    """(header, rows) of the runs; ``stops``/``comps``: {run id: OperatorStop / compensations}."""
    groups = sorted({f"strength.{g}" for r in results for g in (r["operator"].get("strength_scale_of") or {})}
                    | {f"endurance.{g}" for r in results for g in (r["operator"].get("endurance_scale_of") or {})})
    grid = sorted({f"grid.{k}" for r in results for k in (r.get("grid") or {})})
    rows = []
    for r in results:
        op = r["operator"]
        row: dict[str, Any] = {"run": r["id"], "operator": op.get("id", ""), "preset": op.get("preset", ""),
                               "sex": op.get("sex", ""), "stature_m": op.get("stature"), "mass_kg": op.get("mass"),
                               "strength_scale": op.get("strength_scale"), "endurance_scale": op.get("endurance_scale"),
                               "seed": r.get("seed"), "status": r.get("status")}
        for g, v in (op.get("strength_scale_of") or {}).items():
            row[f"strength.{g}"] = v
        for g, v in (op.get("endurance_scale_of") or {}).items():
            row[f"endurance.{g}"] = v
        for k, v in (r.get("grid") or {}).items():
            row[f"grid.{k}"] = v
        stop = stops.get(r["id"])
        if stop is not None:
            row.update(time_to_stop_s=stop.time_s, stopped=stop.stopped, stop_reason=stop.reason)
        comp = comps.get(r["id"])
        for key, *_ in COMPENSATIONS:
            row[key] = None if comp is None else comp[key]
        rows.append(row)
    return [*FIXED, *groups, *grid, *TAIL], rows


def write_operators_csv(path: Path, header: Sequence[str], rows: Sequence[Mapping[str, Any]]) -> None:
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(header))
        w.writeheader()
        for row in rows:
            w.writerow({k: "" if row.get(k) is None else row[k] for k in header})
