"""Plots of an ergonomic assessment (core/analysis/ergonomics/assess.py), for analyze and the report."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..core.analysis import decimate
from ..core.analysis.ergonomics import assess as ea

PART_LABEL = ea.PART_NAMES


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _shade_nominal(ax, assessment):
    nom = assessment["nominal"]
    ax.axvspan(nom["t0"], nom["t1"], color="0.85", zorder=0, label=f"nominal: {nom['kind']}")


def figure_scores(assessment):
    """RULA/REBA final scores, their body parts and the EN 1005-4 zones over time."""
    plt = _plt()
    st = assessment["steps"]
    t = np.asarray(st["t"], dtype=float)
    fig, axes = plt.subplots(4, 1, figsize=(9, 9.5), sharex=True, constrained_layout=True)
    ax = axes[0]
    _shade_nominal(ax, assessment)
    ax.step(*decimate.line(t, np.asarray(st["rula"]["final"])), where="post", label="RULA final (1-7)")
    ax.step(*decimate.line(t, np.asarray(st["reba"]["final"])), where="post", label="REBA final (1-15)")
    ax.set_ylabel("score")
    ax.set_ylim(0.5, max(7.5, float(np.max(st["reba"]["final"])) + 0.5))
    ax.legend(fontsize=8, loc="upper left")
    ax.set_title("Final scores (higher = more urgent)", fontsize=10)
    for ax, m in ((axes[1], "rula"), (axes[2], "reba")):
        _shade_nominal(ax, assessment)
        parts = [p for p in ea.METHOD_PARTS[m] if p not in ("final", "action_level")]
        for i, p in enumerate(parts):
            ax.step(*decimate.line(t, np.asarray(st[m][p]) + 0.06 * (i - len(parts) / 2)), where="post",
                    label=PART_LABEL.get(p, p), lw=1.2)
        ax.set_ylabel(f"{ea.METHOD_NAMES[m]} part score")
        ax.set_ylim(0.5, 6.5)
        ax.legend(fontsize=7, ncol=4, loc="upper left")
    ax = axes[3]
    _shade_nominal(ax, assessment)
    for p in ("upper_arm_r", "upper_arm_l", "trunk"):
        ax.step(*decimate.line(t, np.asarray(st["en1005"][p])), where="post", label=PART_LABEL.get(p, p))
    ax.set_yticks([0, 1, 2], ["acceptable", "conditional", "not acceptable"])
    ax.set_ylim(-0.3, 2.3)
    ax.set_xlabel("time (s)")
    ax.legend(fontsize=7, loc="upper left")
    ax.set_title(f"EN 1005-4 at {assessment['task']['frequency_per_min']:.2g} movements/min", fontsize=10)
    return fig


def figure_angles(assessment):
    """The body-part angles behind the scores, with the band edges the methods use."""
    plt = _plt()
    st = assessment["steps"]
    t = np.asarray(st["t"], dtype=float)
    ang = st["angles_deg"]
    fig, axes = plt.subplots(2, 1, figsize=(9, 5.5), sharex=True, constrained_layout=True)
    ax = axes[0]
    _shade_nominal(ax, assessment)
    side = assessment["sides"][0]
    name = "right" if side == "r" else "left"
    for k, lab in ((f"upper_arm_flexion_{side}", f"{name} upper arm elevation (to trunk; RULA 20/45/90)"),
                   (f"upper_arm_elevation_world_{side}", f"{name} upper arm elevation (to vertical; EN 1005-4 20/60)"),
                   (f"upper_arm_abduction_{side}", f"{name} upper arm abduction (flag at 20)"),
                   (f"shoulder_raise_{side}", f"{name} shoulder raise (flag at 10)")):
        ax.plot(*decimate.line(t, np.asarray(ang[k])), label=lab)
    for edge in (10, 20, 45):
        ax.axhline(edge, color="0.5", ls=":", lw=0.8)
    ax.set_ylabel("degrees")
    ax.legend(fontsize=7, loc="upper left")
    ax = axes[1]
    _shade_nominal(ax, assessment)
    for k, lab in (("trunk_flexion", "trunk flexion"), ("trunk_side_bend", "trunk side-bend"),
                   ("trunk_twist", "trunk twist (flag at 10)"), ("neck_flexion", "neck flexion")):
        ax.plot(*decimate.line(t, np.asarray(ang[k])), label=lab)
    ax.set_ylabel("degrees")
    ax.set_xlabel("time (s)")
    ax.legend(fontsize=7, loc="upper left")
    return fig


def figure_cycles(assessment):
    """Per task cycle: the highest RULA and REBA score (None without cycles)."""
    cycles = assessment.get("cycles")
    if not cycles:
        return None
    plt = _plt()
    idx = [c["index"] for c in cycles]
    fig, ax = plt.subplots(figsize=(9, 3.2), constrained_layout=True)
    ax.plot(idx, [c["rula"]["final"] for c in cycles], "o-", label="RULA final, cycle max")
    ax.plot(idx, [c["reba"]["final"] for c in cycles], "s-", label="REBA final, cycle max")
    ax.set_xlabel("task cycle")
    ax.set_ylabel("score")
    ax.legend(fontsize=8)
    return fig


def save(fig, path: Path, written: list[Path]) -> None:
    if fig is None:
        return
    fig.savefig(path, dpi=110)
    _plt().close(fig)
    written.append(path)


def plot_assessment(assessment, out: Path, written: list[Path]) -> None:
    """ergonomics.png, ergonomics_angles.png and (with cycles) ergonomics_cycles.png into ``out``."""
    save(figure_scores(assessment), out / "ergonomics.png", written)
    save(figure_angles(assessment), out / "ergonomics_angles.png", written)
    save(figure_cycles(assessment), out / "ergonomics_cycles.png", written)
