"""The ergonomic assessment of a population study directory (docs/reference/study-format.md, format 1).

A study directory holds ``summary.json`` (runs, envelopes) and, per run, ``runs/<id>/
result.json`` (operator, status, full parameters) and ``runs/<id>/signals.npz`` (decimated
time, q, base, capacity, tau_cmd, hand, com, foot_fz). Each ``ok`` run is scored like a bag
(:func:`assess.assess_run`) from its own operator's model; what the signals do not carry
is rebuilt from the run's parameters: the hand loads from its ``perturbations`` schedule,
the task cycles from its task when ``task_state`` was not stored. The legs are scored from
each foot's stored vertical force (``foot_fz``); a study written before it was stored has
none, and both feet then count as evenly loaded (RULA/REBA legs 1).
"""

from __future__ import annotations

import json
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np

from ..core.analysis.ergonomics.assess import assess_run
from ..core.analysis.indicators import AnalysisError, human_from_params
from ..core.model import names
from ..core.runtime.config_tree import ScenarioConfig, task_run_config

FORMAT = 1


def is_study(path: Path) -> bool:
    p = Path(path) / "summary.json"
    if not p.is_file():
        return False
    try:
        doc = json.loads(p.read_text())
    except (OSError, ValueError):
        return False
    return isinstance(doc, dict) and "study" in doc and "runs" in doc


def _loads(params, times: np.ndarray) -> tuple[np.ndarray, tuple[str, ...]]:

    sched = ScenarioConfig.from_params(params).perturbation_schedule()   # with the task's forces
    return np.array([sched.wrenches(float(t)) for t in times]).reshape(len(times), -1, 6), sched.bodies


def _contacts(sig) -> np.ndarray | None:
    """(T, 2, 6) contact wrenches holding only the stored vertical forces (all the legs
    score reads, mapping.foot_share); None for a study stored without them."""
    if "foot_fz" not in sig:
        return None
    fz = np.asarray(sig["foot_fz"], dtype=float)
    out = np.zeros((len(fz), len(names.CONTACTS), len(names.WRENCH_FIELDS)))
    out[:, :, names.WRENCH_FIELDS.index("fz")] = fz
    return out


def run_of(run_dir: Path, result: dict) -> SimpleNamespace:
    """A run-like object (the fields assess_run reads) from a study run's files."""
    sig = np.load(run_dir / "signals.npz")
    times = np.asarray(sig["time"], dtype=float)
    if times.size < 2:
        raise AnalysisError(f"{run_dir}: fewer than 2 stored samples")
    params = result.get("params") or {}
    wrench, bodies = _loads(params, times)
    tasks = tuple(f"hand_{s}" for s in names.SIDES if names.grip_frame(s) in bodies)
    run = SimpleNamespace(path=run_dir, times=times, q=np.asarray(sig["q"], dtype=float),
                          base=np.asarray(sig["base"], dtype=float), contact_wrenches=_contacts(sig),
                          external_wrench=wrench, bodies=bodies, tasks=tasks, params=params,
                          steps=np.rint(times / float(params.get("sim.dt", 0.01))).astype(int),
                          capacity=np.asarray(sig["capacity"], dtype=float) if "capacity" in sig else None,
                          tau_cmd=np.asarray(sig["tau_cmd"], dtype=float) if "tau_cmd" in sig else None,
                          # stored since result format 2; else assess rebuilds it from the run's task
                          task_state=np.asarray(sig["task_state"], dtype=float) if "task_state" in sig else None)
    return run


def assess_study(study: Path, window: float | None = None) -> dict[str, Any]:
    """{"summary": the study's summary.json, "runs": [{"result", "run", "assessment"}]} of the ok runs."""

    study = Path(study)
    doc = json.loads((study / "summary.json").read_text())
    if doc.get("format") != FORMAT:
        raise AnalysisError(f"{study}/summary.json: format {doc.get('format')!r}, this reader knows {FORMAT}")
    out = []
    for entry in doc["runs"]:
        if entry.get("status") != "ok":
            continue
        rd = study / "runs" / entry["id"]
        result = json.loads((rd / "result.json").read_text())
        run = run_of(rd, result)
        config = task_run_config(run.params)
        out.append({"result": result, "run": run,
                    "assessment": assess_run(run, human=human_from_params(run.params), window=window,
                                             task=None if config is None else config.task)})
    if not out:
        raise AnalysisError(f"{study}: the study has no finished ('ok') run")
    return {"summary": doc, "runs": out}


def bands(series: list[np.ndarray]) -> dict[str, np.ndarray]:
    """p5, p50, p95, min and max over runs of equally sampled series, truncated to the shortest."""
    n = min(len(s) for s in series)
    x = np.array([np.asarray(s)[:n] for s in series], dtype=float)
    p5, p50, p95 = np.percentile(x, [5, 50, 95], axis=0)
    return {"p5": p5, "p50": p50, "p95": p95, "min": x.min(axis=0), "max": x.max(axis=0), "n": n}
