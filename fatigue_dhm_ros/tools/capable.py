"""``fatigue-dhm capable SOURCE [--json]``: percent capable over time of a study's population.

    fatigue-dhm capable out/study_fuller            # text: when 90 % and 75 % are still capable
    fatigue-dhm capable out/study_fuller --json     # the same as JSON (summary.json's ``capable``)
    fatigue-dhm capable runs/bags/                  # the same from recorded runs: a bag or a directory of bags

The share of operators who can still do the task as prescribed at each moment (no stop
criterion met; with an exertion signal, Borg CR-10 below 8): the Kaplan–Meier curve of the
runs' times to stop, the runs that reached their end right-censored (core/analysis/capable.py),
with percentile-bootstrap CIs over operators (``--resamples``, ``--seed``). ``--at
SECONDS``: the share still capable then, and for a study with a grid the values of each
gridded parameter at which 90 % are. The stops come from the runs' result.json (and
signals.npz for an exertion series), so a study summarised by an older version works too.

SOURCE may also be a bag or a directory holding bags (found at any depth, e.g. a study
with ``output.bags: true``): each bag's stop comes from its recorded /dhm/exertion (the end
of the first step whose smoothed Borg CR-10 reaches 8), its ``task_stop`` metadata, or
censoring at the end of its last step (fatigue_dhm_ros/study/runner.py ``bag_record``,
``run_stop``): the same curve as the study directory of the same runs. A bag without
/dhm/exertion is an error naming it.
"""

from __future__ import annotations

import json
from pathlib import Path

from ..errors import UsageError


def register(sub) -> None:
    p = sub.add_parser("capable", help="percent capable over time of a study's population (survival curve)",
                       description="The share of a study's operators still doing the task as prescribed at each "
                                   "moment (Kaplan-Meier of the times to stop), with the times at which it falls "
                                   "below 90 %% and 75 %% and their bootstrap confidence intervals.")
    p.add_argument("study_dir", metavar="SOURCE",
                   help="a directory written by fatigue-dhm study, a bag, or a directory of bags")
    p.add_argument("--json", action="store_true", help="print JSON instead of text")
    p.add_argument("--at", type=float, default=None, metavar="SECONDS",
                   help="also the share capable at this time (default: the longest run)")
    p.add_argument("--resamples", type=int, default=None, help="bootstrap resamples (default 2000)")
    p.add_argument("--seed", type=int, default=0, help="seed of the bootstrap (default 0)")
    p.set_defaults(func=run)


def bag_paths(source: Path) -> list[Path]:
    """The bags of ``source``: itself when it is one (a directory with metadata.yaml, or an
    .mcap file), else every bag directory below it; UsageError when there is none."""
    if (source.is_dir() and (source / "metadata.yaml").is_file()) or (source.is_file() and source.suffix == ".mcap"):
        return [source]
    if not source.exists():
        raise UsageError(f"{source} does not exist")
    found = sorted(p.parent for p in source.rglob("metadata.yaml")) if source.is_dir() else []
    if not found:
        raise UsageError(f"{source}: neither a study directory (summary.json of fatigue-dhm study) nor a bag "
                         "or a directory of bags (no metadata.yaml below it)")
    return found


def bag_stops(source: Path):
    """(a summary-like doc, the OperatorStops) of the bags of ``source``
    (fatigue_dhm_ros/study/runner.py ``bag_stop``)."""
    from ..study.runner import bag_record, run_stop

    records = [bag_record(p) for p in bag_paths(source)]
    stops = [run_stop(result, signals) for result, signals in records]
    runs = [{"id": result["id"], "status": "ok", "grid": result["grid"]} for result, _ in records]
    return {"study": {"name": f"{len(stops)} bag{'s' * (len(stops) != 1)} under {source}"}, "runs": runs}, stops


def study_stops(study_dir: Path):
    """(summary.json, the ok runs' OperatorStops) of a study directory, or of the bags of a
    bag or a directory of bags (:func:`bag_stops`)."""
    import numpy as np

    from ..study.ergonomics import is_study
    from ..study.runner import read_result, run_stop

    if not is_study(study_dir):
        return bag_stops(study_dir)
    doc = json.loads((study_dir / "summary.json").read_text())
    stops = []
    for r in doc["runs"]:
        if r.get("status") != "ok":
            continue
        result = read_result(study_dir / "runs", r["id"])
        if result is None:
            continue
        path = study_dir / "runs" / r["id"] / "signals.npz"
        with np.load(path) as z:
            signals = {k: z[k] for k in ("time", "exertion", "exertion_levels", "exertion_reached_s") if k in z.files}
        stops.append(run_stop(result, signals))
    if not stops:
        raise UsageError(f"{study_dir}: no finished ('ok') run to make a curve of")
    return doc, stops


def capable_report(study_dir: Path, at: float | None = None, resamples: int | None = None, seed: int = 0) -> dict:
    from ..core.analysis.capable import (
        N_RESAMPLES,
        capable_summary,
        kaplan_meier,
        share_at,
        time_to_stop_stats,
    )
    from ..study.outcome import grid_capable, levers

    doc, stops = study_stops(study_dir)
    n = N_RESAMPLES if resamples is None else resamples
    out = {"study": doc["study"].get("name"), **capable_summary(stops, n_resamples=n, seed=seed),
           "time_to_stop": time_to_stop_stats(stops)}
    at = out["longest_run_s"] if at is None else at
    out["at"] = {"time_s": at, "share": share_at(kaplan_meier([s.time_s for s in stops], [s.stopped for s in stops]),
                                                 at)}
    grids = {r["id"]: r.get("grid") or {} for r in doc["runs"]}
    by_grid = grid_capable(grids, stops, at)
    if by_grid:
        out["grid"] = by_grid
    out["levers"] = levers(by_grid, at)
    excluded = [r["id"] for r in doc["runs"] if r.get("status") != "ok"]
    out["excluded_runs"] = excluded
    return out


def minutes(t: float | None) -> str:
    return "—" if t is None else f"{t / 60:.1f} min ({t:.0f} s)"


def threshold_text(th: dict, longest: float) -> str:
    """'7.5 min (450 s); 95 % CI 6.3 to 8.7 min', or 'at least 1200 s (the longest run) ...'."""
    if th["time_s"] is None:
        return f"at least {longest:.0f} s (the longest run): the share does not fall below it within the runs"
    lo = "—" if th["ci_low_s"] is None else f"{th['ci_low_s'] / 60:.1f}"
    hi = f"> {longest / 60:.1f} (beyond the longest run)" if th["ci_high_s"] is None else f"{th['ci_high_s'] / 60:.1f}"
    return f"{minutes(th['time_s'])}; 95 % CI {lo} to {hi} min"


def text_report(rep: dict) -> str:
    b = rep["bootstrap"]
    lines = [f"study {rep['study']}: {rep['operators']} runs, {rep['stopped']} stopped, {rep['censored']} reached the "
             f"end of their run (longest {rep['longest_run_s']:.0f} s)"
             + (f"; {len(rep['excluded_runs'])} not ok, left out" if rep["excluded_runs"] else ""),
             f"percent capable: {rep['estimator']}",
             f"confidence intervals: {b['method']}, {b['resamples']} resamples, seed {b['seed']}"]
    for key in ("90", "75"):
        lines.append(f"  {key} % capable for {threshold_text(rep['thresholds'][key], rep['longest_run_s'])}")
    lines.append("  the 5th-percentile operator keeps the task up for "
                 f"{threshold_text(rep['p5_operator_s'], rep['longest_run_s'])}")
    lines.append(f"  at {rep['at']['time_s']:.0f} s: {100 * rep['at']['share']:.0f} % capable")
    lines.append("time to stop (s; censored runs count with their end):")
    for sex, st in rep["time_to_stop"].items():
        sd = "—" if st["sd_s"] is None else f"{st['sd_s']:.1f}"
        lines.append(f"  {sex}: n {st['n']} ({st['stopped']} stopped), mean {st['mean_s']:.1f}, SD {sd}, "
                     f"p5 {st['p5_s']:.1f}, p50 {st['p50_s']:.1f}, p95 {st['p95_s']:.1f}")
    for key, g in rep.get("grid", {}).items():
        vals = ", ".join(f"{v:g}: {100 * sh:.0f} %" for v, sh in g["values"])
        reach = ", ".join(f"{v:g}" for v in g["reaching"]) or "none"
        lines.append(f"grid {key}, share capable at {g['duration_s']:.0f} s: {vals}; "
                     f"{100 * g['level']:g} % reach it at: {reach}")
    from .report_verdict import lever_lines

    lines += [f"what would change it: {x}" for x in lever_lines(rep["levers"])]
    lines.append("curve (time s: share capable):")
    c = rep["curve"]
    lines += [f"  {t:9.2f}  {100 * s:5.1f} %" for t, s in zip(c["time_s"], c["share"])]
    return "\n".join(lines) + "\n"


def run(args) -> int:
    if args.resamples is not None and args.resamples < 1:
        raise UsageError(f"--resamples {args.resamples}: must be >= 1")
    if args.at is not None and args.at < 0:
        raise UsageError(f"--at {args.at:g}: must be >= 0")
    rep = capable_report(Path(args.study_dir), args.at, args.resamples, args.seed)
    if args.json:
        print(json.dumps(rep, indent=1))
    else:
        print(text_report(rep), end="")
    return 0
