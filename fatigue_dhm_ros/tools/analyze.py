"""``fatigue-dhm analyze BAG --out DIR``: summary.json and plots of one recorded run.

Plots (PNG, matplotlib Agg):

- ``fatigue_compartments.png``: MA, MR, MF and capacity (1 − MF) vs time for every
  fatigued coordinate and direction (cf. the paper's Fig. 2);
- ``arm_angles.png``: right arm abduction (−arm_add_r), rotation (arm_rot_r), elbow
  flexion and pronation (−pro_sup_r), degrees (Fig. 4);
- ``torques.png``: shoulder abduction torque (−τ arm_add_r) with the trunk lateral-tilt
  (lumbar_bending) and axial-rotation (lumbar_rotation) torques, applied and demanded (Fig. 5);
- ``bounds.png``: fatigued bound vs applied torque (and nominal bound and demand) for the
  fatigued coordinates, shaded where the bound binds;
- ``posture_ranges.png``: per coordinate min–max and 5–95 % range, early vs late window;
- ``hand_envelope.png``: grip_r trajectory in three projections with its 5–95 % box,
  and position vs time; ``com.png``: CoM trajectory (needs the human parameters in the bag).

``summary.json`` (angles in degrees where a key says ``_deg``, torques N·m, positions m;
"stats" = min, max, p5, p95, mean, std; NaN is written as null):

- ``bag``, ``n_samples``, ``t_start``, ``t_end``, ``dt``, ``window_s``, ``coordinates``,
  ``human`` (the bag's human.* parameters), ``incomplete_steps`` (if any), ``files``;
- ``posture_deg`` / ``moments_Nm``: ``overall.<coordinate>`` stats and
  ``windows`` {``t0``, ``t1``, ``coordinates.<coordinate>.<stat>``: one value per window};
- ``fatigue``: ``fatigued_coordinates`` (MF > 0.001 at some time),
  ``configured_coordinates`` (the bag's ``fatigue.coordinates``), ``final_capacity`` and
  ``min_capacity`` {coordinate: {positive, negative}};
- ``binding``: one entry per coordinate and direction whose fatigued bound binds —
  ``onset_time``, ``first_time``, ``fraction``, ``episodes``, ``capacity_at_onset``,
  ``bound_at_onset``, ``nominal_max_at_onset`` — sorted by onset;
- ``early_late``: first vs last window means: ``posture_deg``/``moments_Nm``
  {coordinate: {early, late, diff}}, ``most_changed_posture_deg``, ``most_changed_moment``
  (ranked by |diff| relative to the nominal maximum), ``capacity``
  {coordinate: {positive, negative}: {early, late}}, ``task_error_norm_m``;
- ``variability``: ``q_std_deg_early``/``late``, ``q_std_ratio`` (late/early),
  ``q_range_p5_p95_deg_windows``, ``task_error_rms_m_windows``, ``grip_r_std_norm_m`` and
  ``com_std_norm_m`` {early, late, windows};
- ``trajectories_m``: ``grip_r`` and ``com``: per-axis ``overall`` stats, ``extent``,
  ``extent_p5_p95``, ``path_length``, ``windows``, ``early_mean``, ``late_mean``, ``diff``
  (absent, with ``kinematics_error`` saying why, when the human model cannot be built);
- ``ergonomics``: RULA, REBA and EN 1005-4 per step (``steps``, run-length encoded), per window and per task
  cycle (``windows``, ``cycles``: the maximum of every body part), their distributions,
  the nominal (first cycle or first window) and run maxima, ``escalations`` (body parts and
  action levels that rise above the nominal) and a ``verdict``; plots ``ergonomics.png``,
  ``ergonomics_angles.png``, ``ergonomics_cycles.png`` (docs/guide/ergonomics.md).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from ..core.analysis import decimate
from ..core.analysis import indicators as analysis
from ..core.model import names

FALLBACK_FATIGUED = ("arm_add_r",)
"""Plotted in the fatigue figures when no coordinate fatigued (the shoulder is the task's target)."""


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _save(fig, path: Path, written: list[Path]) -> None:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    _plt().close(fig)
    written.append(path)


def _fatigue_pairs(run) -> list[tuple[int, int]]:
    """(coordinate, direction) pairs that fatigued, plus both directions of the configured
    ``fatigue.coordinates``; the shoulder fallback when there are none."""
    mf = run.fatigue_state[..., 2]
    pairs = {(int(i), int(j)) for i, j in zip(*np.nonzero((mf > 1e-3).any(axis=0)))}
    pairs |= {(run.coordinates.index(c), j) for c in analysis.configured_fatigue_coordinates(run) for j in range(2)}
    return sorted(pairs) or [(run.coordinates.index(c), j) for c in FALLBACK_FATIGUED for j in range(2)]


def _direction_label(coordinate: str, j: int) -> str:
    """'negative' / 'positive', with the anatomical name where the sign has a common one."""
    named = {"arm_add": ("adduction", "abduction"), "arm_flex": ("flexion", "extension"),
             "elbow_flex": ("flexion", "extension"), "pro_sup": ("supination", "pronation")}
    base = names.base_name(coordinate)
    extra = named.get(base)
    return f"{names.DIRECTIONS[j]} = {extra[j]}" if extra else names.DIRECTIONS[j]


def plot_compartments(run, path, written):
    plt = _plt()
    pairs = _fatigue_pairs(run)
    fig, axes = plt.subplots(len(pairs), 1, figsize=(8, 2.6 * len(pairs)), squeeze=False, sharex=True)
    for ax, (i, j) in zip(axes[:, 0], pairs):
        fs = run.fatigue_state[:, i, j]
        for c, name in enumerate(names.COMPARTMENTS):
            ax.plot(*decimate.line(run.times, fs[:, c]), label=name)
        ax.plot(*decimate.line(run.times, 1 - fs[:, 2]), "k--", label="capacity")
        ax.set_ylim(-0.02, 1.02)
        ax.set_ylabel("fraction")
        ax.set_title(f"{run.coordinates[i]} ({_direction_label(run.coordinates[i], j)})")
        ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=8)
    axes[-1, 0].set_xlabel("time (s)")
    _save(fig, path, written)


def plot_arm_angles(run, path, written):
    plt = _plt()
    c = run.coordinates.index
    series = [("abduction (−arm_add_r)", -run.q[:, c("arm_add_r")]),
              ("rotation (arm_rot_r)", run.q[:, c("arm_rot_r")]),
              ("elbow flexion (elbow_flex_r)", run.q[:, c("elbow_flex_r")]),
              ("pronation (−pro_sup_r)", -run.q[:, c("pro_sup_r")])]
    fig, axes = plt.subplots(len(series), 1, figsize=(8, 8), sharex=True)
    for ax, (label, v) in zip(axes, series):
        ax.plot(*decimate.line(run.times, np.degrees(v)))
        ax.set_ylabel("deg")
        ax.set_title(f"right {label}", fontsize=10)
    axes[-1].set_xlabel("time (s)")
    _save(fig, path, written)


def plot_torques(run, path, written):
    plt = _plt()
    c = run.coordinates.index
    series = [("shoulder abduction torque (−τ arm_add_r)", -1, "arm_add_r"),
              ("trunk lateral tilt torque (τ lumbar_bending)", 1, "lumbar_bending"),
              ("trunk axial rotation torque (τ lumbar_rotation)", 1, "lumbar_rotation")]
    fig, axes = plt.subplots(len(series), 1, figsize=(8, 7), sharex=True)
    for ax, (label, sign, coord) in zip(axes, series):
        ax.plot(*decimate.line(run.times, sign * run.tau_cmd[:, c(coord)]), label="applied τ_cmd")
        ax.plot(*decimate.line(run.times, sign * run.tau_des[:, c(coord)]), "--", label="demand τ_des", alpha=0.7)
        ax.set_ylabel("N·m")
        ax.set_title(label, fontsize=10)
        ax.legend(fontsize=8)
    axes[-1].set_xlabel("time (s)")
    _save(fig, path, written)


def plot_bounds(run, path, written):
    plt = _plt()
    coords = sorted({i for i, _ in _fatigue_pairs(run)})
    mask = analysis.binding_mask(run.tau_cmd, run.tau_des, run.fatigued_max_torque)
    fig, axes = plt.subplots(len(coords), 1, figsize=(8, 3 * len(coords)), squeeze=False, sharex=True)
    for ax, i in zip(axes[:, 0], coords):
        t = run.times
        ax.plot(*decimate.line(t, run.fatigued_max_torque[:, i, 0]), "r", label="fatigued bound +")
        ax.plot(*decimate.line(t, -run.fatigued_max_torque[:, i, 1]), "m", label="fatigued bound −")
        ax.plot(*decimate.line(t, run.max_torque[:, i, 0]), "r:", label="nominal bound +", alpha=0.6)
        ax.plot(*decimate.line(t, -run.max_torque[:, i, 1]), "m:", label="nominal bound −", alpha=0.6)
        ax.plot(*decimate.line(t, run.tau_cmd[:, i]), "k", label="applied τ_cmd")
        ax.plot(*decimate.line(t, run.tau_des[:, i]), "b--", label="demand τ_des", alpha=0.7)
        bound = mask[:, i].any(axis=1)
        if bound.any():
            kept = decimate.envelope_indices(bound.astype(np.int8))    # every start and end of a run, per slice
            ax.fill_between(t[kept], 0, 1, where=bound[kept], transform=ax.get_xaxis_transform(), color="orange",
                            alpha=0.2, label="bound binds")
        ax.set_ylabel("N·m")
        ax.set_title(run.coordinates[i], fontsize=10)
        ax.legend(fontsize=7, ncol=3)
    axes[-1, 0].set_xlabel("time (s)")
    _save(fig, path, written)


def plot_posture_ranges(run, window, path, written):
    plt = _plt()
    st = analysis.range_stats(run.q)
    early, late = analysis.early_late_masks(run.times, window)
    pe = np.percentile(run.q[early], [5, 95], axis=0)
    pl = np.percentile(run.q[late], [5, 95], axis=0)
    n = len(run.coordinates)
    y = np.arange(n)
    fig, ax = plt.subplots(figsize=(8, 0.28 * n + 1.5))
    d = np.degrees
    ax.barh(y, d(st["max"] - st["min"]), left=d(st["min"]), height=0.8, color="0.85", label="min–max")
    ax.barh(y, d(st["p95"] - st["p5"]), left=d(st["p5"]), height=0.8, color="0.55", label="5–95 %")
    ax.barh(y - 0.2, d(pe[1] - pe[0]), left=d(pe[0]), height=0.3, color="tab:blue", label="5–95 % early")
    ax.barh(y + 0.2, d(pl[1] - pl[0]), left=d(pl[0]), height=0.3, color="tab:red", label="5–95 % late")
    ax.scatter(d(run.q[early].mean(0)), y - 0.2, s=6, color="navy", zorder=3)
    ax.scatter(d(run.q[late].mean(0)), y + 0.2, s=6, color="darkred", zorder=3)
    ax.set_yticks(y, run.coordinates, fontsize=7)
    ax.invert_yaxis()
    ax.set_xlabel("angle (deg)")
    ax.set_title(f"posture range over the run; early/late windows of {window:.3g} s")
    ax.legend(fontsize=7, loc="lower right")
    _save(fig, path, written)


def plot_trajectory(times, pts, name, path, written):
    """Displacement from the first sample in mm (readable for sub-mm drift and for reaches),
    three projections with the 5–95 % box, and each axis vs time."""
    plt = _plt()
    origin = pts[0]
    d = (pts - origin) * 1000.0
    st = analysis.range_stats(d)
    cloud = decimate.points(*d.T)          # the envelope of each axis: the extent of every projection
    fig, axes = plt.subplots(2, 3, figsize=(11, 6.5))
    for ax, (a, b) in zip(axes[0], ((0, 1), (0, 2), (1, 2))):
        sc = ax.scatter(d[cloud, a], d[cloud, b], c=times[cloud], s=3, cmap="viridis")
        lo, hi = st["p5"], st["p95"]
        ax.add_patch(plt.Rectangle((lo[a], lo[b]), hi[a] - lo[a], hi[b] - lo[b], fill=False, ls="--",
                                   ec="r", label="5–95 %"))
        ax.set_xlabel(f"Δ{'xyz'[a]} (mm)")
        ax.set_ylabel(f"Δ{'xyz'[b]} (mm)")
        ax.ticklabel_format(useOffset=False)
        ax.set_aspect("equal", adjustable="datalim")
    axes[0, 0].legend(fontsize=7)
    fig.colorbar(sc, ax=axes[0, -1], label="time (s)")
    for k, ax in enumerate(axes[1]):
        ax.plot(*decimate.line(times, d[:, k]))
        ax.ticklabel_format(useOffset=False)
        ax.set_xlabel("time (s)")
        ax.set_ylabel(f"{name} Δ{'xyz'[k]} (mm)")
    fig.suptitle(f"{name} displacement from its start ({origin[0]:.3f}, {origin[1]:.3f}, {origin[2]:.3f}) m; "
                 "world frame x forward, y left, z up", fontsize=10)
    _save(fig, path, written)


def analyze(bag: str | Path, out: str | Path, window: float | None = None, kinematics: bool = True,
            mot: bool = False, min_bind_steps: int = 1, plots: bool = True) -> tuple[dict, list[Path]]:
    """Load ``bag``, write ``out/summary.json`` and (``plots``) the plots; return (summary, files written)."""
    from ..core.bagio.rundata import load_run

    return analyze_run(load_run(bag), out, window, kinematics, mot, min_bind_steps, plots)


def analyze_run(run, out: str | Path, window: float | None = None, kinematics: bool = True,
                mot: bool = False, min_bind_steps: int = 1, plots: bool = True) -> tuple[dict, list[Path]]:
    """:func:`analyze` of a loaded run (core/bagio/rundata.py); ``plots=False``: summary.json only."""
    if len(run) < 2:
        raise analysis.AnalysisError(f"bag {run.path}: {len(run)} complete step(s); need at least 2 to analyse")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    window = analysis.default_window(run.times) if window is None else float(window)
    trajectories, kin_error = None, None
    if kinematics:
        try:
            trajectories = analysis.body_trajectories(run)
        except analysis.AnalysisError as exc:
            kin_error = str(exc)
            print(f"warning: {exc}; hand and CoM analysis skipped", file=sys.stderr)
    summary = analysis.summarize(run, window, trajectories, min_bind_steps=min_bind_steps)
    if run.incomplete_steps:
        summary["incomplete_steps"] = list(run.incomplete_steps)
    if kin_error:
        summary["kinematics_error"] = kin_error
    written: list[Path] = []
    if plots:
        plot_compartments(run, out / "fatigue_compartments.png", written)
        plot_arm_angles(run, out / "arm_angles.png", written)
        plot_torques(run, out / "torques.png", written)
        plot_bounds(run, out / "bounds.png", written)
        plot_posture_ranges(run, window, out / "posture_ranges.png", written)
    if trajectories is not None:
        if plots:
            plot_trajectory(run.times, trajectories[names.grip_frame("r")], "grip_r", out / "hand_envelope.png",
                            written)
            plot_trajectory(run.times, trajectories["com"], "CoM", out / "com.png", written)
        _ergonomics(run, window, summary, out, written, plots)
    if kinematics:
        from .task_report import add_task
        add_task(run, out, written, summary, plots)
    if mot:
        from ..core.bagio.opensim_mot import write_run_mot
        written.append(write_run_mot(out / "run.mot", run))
    summary["files"] = [p.name for p in written]
    path = out / "summary.json"
    path.write_text(json.dumps(summary, indent=1, allow_nan=False))
    written.insert(0, path)
    return summary, written


def _ergonomics(run, window, summary, out: Path, written: list[Path], plots: bool = True) -> None:
    """summary["ergonomics"] (core/analysis/ergonomics/assess.py) and its plots."""
    from ..core.analysis.ergonomics.assess import assess_run, for_summary
    from ..core.runtime.config_tree import task_run_config
    from .ergonomics_plots import plot_assessment

    config = task_run_config(run.params)
    assessment = assess_run(run, window=window, task=None if config is None else config.task)
    if plots:
        plot_assessment(assessment, out, written)
    summary["ergonomics"] = analysis.to_jsonable(for_summary(assessment))


def run_analyze(args) -> int:
    from ..errors import FileAccessError

    try:
        summary, written = analyze(args.bag, args.out, args.window, not args.no_kinematics, args.mot,
                                   args.min_bind_steps, not args.no_plots)
    except OSError as exc:
        raise FileAccessError.of(exc) from exc
    print(f"analysed {summary['n_samples']} steps ({summary['t_start']:.3f}–{summary['t_end']:.3f} s) of {args.bag}")
    fat = summary["fatigue"]["fatigued_coordinates"]
    print(f"fatigued coordinates: {', '.join(fat) if fat else 'none'}")
    if not summary["binding"]:
        print("fatigued bounds never bind (τ_cmd never within 1 % of τ_max(f) while τ_des asks for more)")
    for b in summary["binding"]:
        onset = "never sustained" if b["onset_time"] is None else f"{b['onset_time']:.3f} s"
        print(f"  bound binds: {b['coordinate']} {b['direction']} from {onset} "
              f"({100 * b['fraction']:.0f} % of the run)")
    for line in summary.get("ergonomics", {}).get("verdict", []):
        print(f"ergonomics: {line}")
    top = summary["early_late"]["most_changed_posture_deg"]
    if top:
        print("most changed posture (late − early): "
              + ", ".join(f"{e['coordinate']} {e['diff']:+.1f}°" for e in top))
    print(f"wrote to {Path(args.out)}:")
    for p in written:
        print(f"  {p}")
    return 0


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "analyze", help="summary.json and plots of a recorded run",
        description="Analyse one recorded run: posture and moment ranges, fatigue and bound binding, "
                    "early-vs-late changes, movement variability, hand and CoM envelopes; writes "
                    "summary.json and PNG plots into --out.")
    p.add_argument("bag", help="rosbag2 directory of a run")
    p.add_argument("--out", required=True, help="directory for summary.json and the plots")
    p.add_argument("--window", type=float, default=None,
                   help="window length in s for per-window ranges and early/late comparison "
                        "(default: a tenth of the run)")
    p.add_argument("--min-bind-steps", type=int, default=1,
                   help="a bound counts as binding from the first run of this many consecutive bound steps")
    p.add_argument("--no-kinematics", action="store_true", help="skip the hand and CoM forward kinematics")
    p.add_argument("--mot", action="store_true", help="also write the joint trajectories as out/run.mot (OpenSim)")
    p.add_argument("--no-plots", action="store_true",
                   help="write summary.json (and --mot's file) only, no PNG plots: what a study run keeps, in seconds")
    p.set_defaults(func=run_analyze)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="fatigue-dhm")
    register(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(["analyze", *(sys.argv[1:] if argv is None else argv)])
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
