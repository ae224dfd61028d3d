"""The task part of ``fatigue-dhm analyze``: summary.json ``task`` and the cycle plots.

summary.json ``task`` has the early and late cycles compared (``early_late_cycles``) and, in
a bag with /dhm/exertion (core/model/exertion.py), the cycles during which the Borg CR-10 proxy
first reaches 2, 5 and 8 with the same means (``matched_exertion_cycles``).

Plots (PNG, matplotlib Agg), for a bag of a scenario with a ``task`` section:

- ``task_hand_paths.png``: the path of each moved frame (e.g. the fingertip) in every cycle,
  time-normalised to 0-100 % of the cycle, per world axis, with the mean ± SD tube of each
  block of cycles (colour: early to late);
- ``task_ranges.png``: per coordinate (the most varying ones) the angle range and the
  moment range of each cycle vs cycle number;
- ``task_ranges_all.png``: the same for every coordinate, one small panel each (angle range
  on the left axis, moment range on the right);
- ``task_phase_sd.png``: cycle-to-cycle SD of the joint angles at matched phase (0-100 %),
  early and late blocks (with fewer than 2 cycles in each: over all complete cycles);
- ``task_early_late.png``: early vs late cycles side by side (mean ± SD of the angles of
  the most changed coordinates over the normalised cycle); needs 3 complete cycles
  (cycle 0 starts from the initial posture and is left out).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..core.analysis import task_analysis as ta
from ..core.runtime.config_tree import task_run_config

BLOCK_CYCLES = 10
"""Cycles per block of the tubes and of the early/late comparison."""
TOP_COORDINATES = 8


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _save(fig, path: Path, written: list, rect=None) -> None:
    """Lay out (``rect``: the part of the figure the axes may fill, as ``tight_layout``'s), write, close."""
    fig.tight_layout(rect=rect)
    fig.savefig(path, dpi=100)
    _plt().close(fig)
    written.append(path)


def _normalised_cycles(x, segments):
    return np.stack([ta.normalised(x, s["i0"], s["i1"]) for s in segments])


def add_task(run, out: Path, written: list, summary: dict, plots: bool = True) -> None:
    """Put ``task`` into ``summary`` and write the task plots (``plots``; nothing for a run
    without a task)."""
    config = task_run_config(run.params)       # the run's configuration tree (None: no task)
    if config is None:
        return
    exertion = ta.read_exertion(run.path, run.steps)
    task = ta.task_summary(run, config, ta.read_task_state(run.path, run.steps), exertion=exertion)
    if task is None:
        return
    arrays = task.pop("_arrays")
    summary["task"] = task
    segs = [s for s in arrays["segments"] if s["complete"]]
    if len(segs) < 1:
        return
    pct = np.linspace(0, 100, ta.NORMALISED_POINTS)
    early, late = ta.early_late_cycles([{"complete": True}] * len(segs), BLOCK_CYCLES)
    qn = _normalised_cycles(run.q, segs)                     # (C, P, 36)
    task["early_late_cycles"] = _early_late_summary(run, task, qn, early, late, arrays, segs)
    if exertion is not None:
        task["matched_exertion_cycles"] = _matched_exertion_summary(run, task, qn, exertion, arrays, segs)
    if not plots:
        return
    plot_paths(arrays, segs, pct, out / "task_hand_paths.png", written)
    plot_ranges(run, task, out / "task_ranges.png", written)
    plot_ranges_all(run, task, out / "task_ranges_all.png", written)
    plot_phase_sd(run, qn, early, late, pct, out / "task_phase_sd.png", written)
    plot_early_late(run, qn, early, late, pct, out / "task_early_late.png", written)


def _early_late_summary(run, task, qn, early, late, arrays, segs) -> dict:
    """Means over the early and the late cycles: angles (deg), CoM (mm), ranges."""
    if not early:
        return {}
    e, la = (_cycle_means(run, task, qn, idx, arrays, segs) for idx in (early, late))
    out = {"early": [segs[i]["cycle"] for i in early], "late": [segs[i]["cycle"] for i in late]}
    for key, values in e.items():
        out[key] = {name: {"early": v, "late": la[key][name]} for name, v in values.items()}
        if key not in ("angle_range_deg", "moment_range_Nm"):
            for name, d in out[key].items():
                d["diff"] = d["late"] - d["early"]
    return out


def _matched_exertion_summary(run, task, qn, exertion, arrays, segs) -> dict:
    """The cycles during which the Borg CR-10 proxy (/dhm/exertion) first reaches 2, 5 and 8,
    with the same means as the early/late comparison (a level not reached: null). A level
    reached in an unfinished cycle (the exertion stop ends the run in the cycle that reaches
    its threshold) is compared on the last complete cycle before it (``cycle``;
    ``reached_in_cycle`` is the one where it was reached)."""
    out = {}
    for level, m in ta.matched_exertion_cycles(arrays["segments"], exertion[:, 0]).items():
        key = f"borg_{level:g}"
        if m is None:
            out[key] = None
            continue
        out[key] = {"cycle": m["cycle"], "reached_in_cycle": m["reached_in_cycle"],
                    "reached_at_s": float(run.times[m["reached_index"]]),
                    **_cycle_means(run, task, qn, [m["position"]], arrays, segs)}
    return out


def _cycle_means(run, task, qn, idx, arrays, segs) -> dict:
    """Means over the complete cycles ``idx`` (positions in ``segs``): cycle-mean angle (deg),
    CoM (mm), humeral elevation (deg), angle and moment ranges."""
    deg = np.degrees
    mean_q = qn.mean(axis=1)                                 # (C, 36) cycle-mean angle
    com = _normalised_cycles(arrays["positions"]["com"], segs).mean(axis=1)   # (C, 3)
    out = {"mean_angle_deg": {c: float(deg(mean_q[idx, j].mean())) for j, c in enumerate(run.coordinates)},
           "com_mean_mm": {axis: float(1000 * com[idx, k].mean()) for k, axis in enumerate("xyz")},
           "humeral_elevation_deg": {side: float(deg(_normalised_cycles(elev, segs).mean(axis=1))[idx].mean())
                                     for side, elev in arrays["humeral_elevation"].items()}}
    for key in ("angle_range_deg", "moment_range_Nm"):
        out[key] = {c: float(np.mean([task["cycles"][_cycle_pos(task, segs[i])][key][c] for i in idx]))
                    for c in run.coordinates}
    return out


def _cycle_pos(task, seg) -> int:
    for i, c in enumerate(task["cycles"]):
        if c["cycle"] == seg["cycle"]:
            return i
    raise KeyError(seg["cycle"])


def plot_paths(arrays, segs, pct, path, written):
    plt = _plt()
    frames = arrays["frames"]
    if not frames:
        return
    fig, axes = plt.subplots(len(frames), 3, figsize=(12, 3.2 * len(frames)), squeeze=False)
    cmap = plt.get_cmap("viridis")
    for r, (task, frame) in enumerate(frames.items()):
        paths = _normalised_cycles(arrays["positions"][frame], segs)     # (C, P, 3)
        tubes = ta.block_tubes(paths, BLOCK_CYCLES)
        for k in range(3):
            ax = axes[r, k]
            for c in range(len(paths)):
                ax.plot(pct, paths[c, :, k], color="0.8", lw=0.4)
            for b, tube in enumerate(tubes):
                col = cmap(b / max(len(tubes) - 1, 1))
                m, sd = tube["mean"][:, k], tube["sd"][:, k]
                ax.fill_between(pct, m - sd, m + sd, color=col, alpha=0.25)
                ax.plot(pct, m, color=col, lw=1,
                        label=f"cycles {segs[tube['first']]['cycle']}-{segs[tube['last']]['cycle']}"
                        if b in (0, len(tubes) - 1) else None)
            ax.set_xlabel("% of cycle")
            ax.set_ylabel(f"{frame} {'xyz'[k]} (m)")
        axes[r, 0].legend(fontsize=7)
    fig.suptitle(f"paths of every cycle (grey), mean ± SD over blocks of {BLOCK_CYCLES} cycles", fontsize=10)
    _save(fig, path, written)


def _top_coordinates(run, task, key):
    cyc = task["cycles"]
    spread = {c: np.ptp([x[key][c] for x in cyc]) + np.mean([x[key][c] for x in cyc]) for c in run.coordinates}
    return sorted(spread, key=lambda c: -spread[c])[:TOP_COORDINATES]


def plot_ranges(run, task, path, written):
    plt = _plt()
    cyc = task["cycles"]
    n = [c["cycle"] for c in cyc]
    fig, axes = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
    for ax, key, unit in ((axes[0], "angle_range_deg", "deg"), (axes[1], "moment_range_Nm", "N·m")):
        for c in _top_coordinates(run, task, key):
            ax.plot(n, [x[key][c] for x in cyc], lw=0.8, label=c)
        ax.set_ylabel(f"{key.split('_')[0]} range per cycle ({unit})")
        ax.legend(fontsize=7, ncol=2, loc="center left", bbox_to_anchor=(1.01, 0.5))
    axes[-1].set_xlabel("cycle")
    _save(fig, path, written)


def plot_ranges_all(run, task, path, written):
    plt = _plt()
    cyc = task["cycles"]
    n = [c["cycle"] for c in cyc]
    cols = 6
    rows = -(-len(run.coordinates) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(15, 2.0 * rows), sharex=True, squeeze=False)
    for ax, c in zip(axes.flat, run.coordinates):
        ax.plot(n, [x["angle_range_deg"][c] for x in cyc], lw=0.8, color="C0")
        moment = ax.twinx()
        moment.plot(n, [x["moment_range_Nm"][c] for x in cyc], lw=0.8, color="C1")
        ax.set_title(c, fontsize=8)
        ax.tick_params(labelsize=6, colors="C0", axis="y")
        moment.tick_params(labelsize=6, colors="C1")
        ax.tick_params(labelsize=6, axis="x")
    for ax in list(axes.flat)[len(run.coordinates):]:
        ax.set_visible(False)
    fig.suptitle("range per cycle vs cycle number, every coordinate: angle (deg, blue, left axis), "
                 "moment (N·m, orange, right axis)", fontsize=10)
    _save(fig, path, written, rect=(0, 0, 1, 0.97))   # one layout pass (72 axes), below the suptitle


def plot_phase_sd(run, qn, early, late, pct, path, written):
    plt = _plt()
    if len(qn) < 2:
        return
    sd_all = np.degrees(ta.matched_phase_sd(qn))                      # (P, 36)
    top = np.argsort(-sd_all.mean(axis=0))[:TOP_COORDINATES]
    fig, axes = plt.subplots(1, 2, figsize=(12, 4), sharey=True)
    panels = [(axes[0], early, "early cycles"), (axes[1], late, "late cycles")]
    if len(early) < 2 and len(late) < 2:
        # too few complete cycles for two blocks of >= 2: the SD over all of them, on the left
        panels = [(axes[0], list(range(len(qn))), f"all {len(qn)} complete cycles, cycle 0 included"),
                  (axes[1], [], "early/late: too few complete cycles")]
    for ax, sel, title in panels:
        if len(sel) >= 2:
            sd = np.degrees(ta.matched_phase_sd(qn[sel]))
            for j in top:
                ax.plot(pct, sd[:, j], lw=0.9, label=run.coordinates[j])
        ax.set_title(f"cycle-to-cycle SD at matched phase, {title}", fontsize=10)
        ax.set_xlabel("% of cycle")
    axes[0].set_ylabel("SD (deg)")
    labelled = [ax for ax in axes if ax.get_legend_handles_labels()[0]]
    labelled[-1].legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    _save(fig, path, written)


def plot_early_late(run, qn, early, late, pct, path, written):
    plt = _plt()
    if not early:
        return
    diff = np.abs(qn[late].mean(axis=(0, 1)) - qn[early].mean(axis=(0, 1)))
    top = np.argsort(-diff)[:6]
    fig, axes = plt.subplots(2, 3, figsize=(12, 6.5))
    for ax, j in zip(axes.ravel(), top):
        for sel, col, label in ((early, "tab:blue", "early"), (late, "tab:red", "late")):
            m, sd = np.degrees(qn[sel, :, j].mean(0)), np.degrees(qn[sel, :, j].std(0))
            ax.fill_between(pct, m - sd, m + sd, color=col, alpha=0.25)
            ax.plot(pct, m, color=col, label=f"{label} ({len(sel)} cycles)")
        ax.set_title(run.coordinates[j], fontsize=10)
        ax.set_xlabel("% of cycle")
        ax.set_ylabel("deg")
    axes[0, 0].legend(fontsize=7)
    fig.suptitle("early vs late cycles: mean ± SD over the cycles, most changed coordinates", fontsize=10)
    _save(fig, path, written)
