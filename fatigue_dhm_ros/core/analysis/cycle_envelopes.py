"""Population envelopes over task cycles: early and late cycles of every run, time-normalised.

For a study whose base scenario has a ``task`` (core/control/task_plan.py), each run's compact
signals carry the /dhm/task_state rows of their samples (``task_state``, fatigue_dhm_ros/study/runner.py).
Per run, the cycles are cut by core/analysis/task_analysis.py (:func:`segment_cycles`), the early
and late ones picked by :func:`early_late_cycles` (the first and last ``n`` complete cycles
after the first, which starts from the initial posture), each resampled on 0-100 % of its
duration (:func:`normalised`, 101 points) and averaged: one early and one late curve per
run. The envelope is the 5th/50th/95th percentile of those curves over the runs, at each %
of the cycle: the joint angle and the moment (τ_cmd) of every coordinate and the hand path
(grip point, world frame). Runs stop at different times (the task's stop criterion), so
"late" is each run's own last cycles.
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np

from fatigue_dhm_ros.core.analysis.task_analysis import NORMALISED_POINTS, early_late_cycles, normalised, segment_cycles
from fatigue_dhm_ros.core.model import names

PERCENTILES = (5, 50, 95)
SIGNALS = {"angle": "q", "moment": "tau_cmd", "hand": "hand"}
"""Envelope -> compact signal (fatigue_dhm_ros/study/runner.py signals.npz) it is computed from."""


def run_cycle_means(signals: Mapping[str, np.ndarray], n: int, skip: int = 1) -> dict[str, Any] | None:
    """Per-run early/late cycle means: {"early"|"late": {"cycles": [...], angle, moment, hand:
    (points, ...)}}, None when the run has no task state or too few complete cycles."""
    ts = signals.get("task_state")
    if ts is None or len(ts) < 2:
        return None
    segments = segment_cycles(signals["time"], ts)
    early, late = early_late_cycles(segments, n=n, skip=skip)
    if not early:
        return None
    out: dict[str, Any] = {}
    for label, picked in (("early", early), ("late", late)):
        entry: dict[str, Any] = {"cycles": [segments[i]["cycle"] for i in picked]}
        for key, sig in SIGNALS.items():
            curves = [normalised(signals[sig], segments[i]["i0"], segments[i]["i1"]) for i in picked]
            entry[key] = np.mean(curves, axis=0)
        out[label] = entry
    return out


def cycle_envelopes(signals: Sequence[Mapping[str, np.ndarray]], n: int = 10, skip: int = 1) -> dict[str, Any]:
    """Percentile bands over the runs of their early and late cycle means ({} when no run has
    cycles): {"percent": (P,), "runs", "runs_without_cycles", "early"|"late": {"cycles":
    [[cycle numbers] per run], angle|moment|hand: {"p5","p50","p95"}: (P, ...)}}."""
    means = [run_cycle_means(s, n, skip) for s in signals]
    have = [m for m in means if m is not None]
    if not have:
        return {}
    out: dict[str, Any] = {"percent": np.linspace(0.0, 100.0, NORMALISED_POINTS), "runs": len(have),
                           "runs_without_cycles": len(means) - len(have), "n": n, "skip": skip}
    for label in ("early", "late"):
        entry: dict[str, Any] = {"cycles": [m[label]["cycles"] for m in have]}
        for key in SIGNALS:
            p = np.percentile(np.stack([m[label][key] for m in have]), PERCENTILES, axis=0)
            entry[key] = {f"p{q}": p[i] for i, q in enumerate(PERCENTILES)}
        out[label] = entry
    return out


def cycle_envelope_json(env: Mapping[str, Any]) -> dict[str, Any]:
    """The cycle envelopes as the JSON of summary.json ``envelopes.cycles``."""
    if not env:
        return {}

    def per_coord(b):
        return {c: {k: np.round(v[:, i], 6).tolist() for k, v in b.items()} for i, c in enumerate(names.COORDINATES)}

    def per_axis(b):
        return {ax: {k: np.round(v[:, i], 6).tolist() for k, v in b.items()} for i, ax in enumerate("xyz")}

    out: dict[str, Any] = {
        "runs": env["runs"], "runs_without_cycles": env["runs_without_cycles"],
        "percent": np.round(env["percent"], 6).tolist(),
        "over": (f"runs: per run the mean of its first (early) and last (late) {env['n']} complete cycles after "
                 f"the first {env['skip']}, each on 0-100 % of its duration; then percentiles over the runs"),
        "units": {"angle": "rad", "moment": "N m (torque command)", "hand": "m, grip_r, world frame"}}
    for label in ("early", "late"):
        e = env[label]
        out[label] = {"cycles": e["cycles"], "angle": per_coord(e["angle"]), "moment": per_coord(e["moment"]),
                      "hand": per_axis(e["hand"])}
    return out


def cycle_envelope_arrays(env: Mapping[str, Any]) -> dict[str, np.ndarray]:
    """The cycle envelopes as flat arrays for envelopes.npz (``cycle_percent``,
    ``cycle_<early|late>_<angle|moment|hand>_<p5|p50|p95>``)."""
    if not env:
        return {}
    out = {"cycle_percent": np.asarray(env["percent"])}
    for label in ("early", "late"):
        for key in SIGNALS:
            for p, v in env[label][key].items():
                out[f"cycle_{label}_{key}_{p}"] = np.asarray(v)
    return out
