"""Plots of a population study: bands of the Fig. 4/5 quantities, the hand path, binding times,
and for a task study the cycle envelopes over normalised cycle time, early against late
cycles and, with the exertion proxy, the cycles at Borg 2 against Borg 8.

Not a subcommand: tools/study.py calls :func:`plot_study` after the runs.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from ..core.model import names
from ..study.runner import first_binding
from .analyze import _plt, _save

ARM_ANGLES = (("abduction (−arm_add_r)", -1, "arm_add_r"), ("rotation (arm_rot_r)", 1, "arm_rot_r"),
              ("elbow flexion (elbow_flex_r)", 1, "elbow_flex_r"), ("pronation (−pro_sup_r)", -1, "pro_sup_r"))
TORQUES = (("shoulder abduction torque (−τ arm_add_r)", -1, "arm_add_r"),
           ("trunk lateral tilt torque (τ lumbar_bending)", 1, "lumbar_bending"),
           ("trunk axial rotation torque (τ lumbar_rotation)", 1, "lumbar_rotation"))

CYCLE_ANGLES = (("flexion (arm_flex_r)", 1, "arm_flex_r"), ("abduction (−arm_add_r)", -1, "arm_add_r"),
                ("elbow flexion (elbow_flex_r)", 1, "elbow_flex_r"), ("trunk rotation (lumbar_rotation)", 1,
                                                                     "lumbar_rotation"))
CYCLE_TORQUES = (("shoulder flexion torque (τ arm_flex_r)", 1, "arm_flex_r"),
                 ("shoulder abduction torque (−τ arm_add_r)", -1, "arm_add_r"),
                 ("elbow flexion torque (τ elbow_flex_r)", 1, "elbow_flex_r"))
EARLY_LATE = (("early", "tab:blue"), ("late", "tab:red"))
AT_EXERTION = (("borg_2", "tab:blue"), ("borg_8", "tab:red"))
"""The compared pairs of cycle envelopes (core/analysis/cycle_envelopes.py labels) and their colours."""


def pair_label(label: str) -> str:
    """'early', 'late', 'Borg 2', 'Borg 8'."""
    return label.replace("borg_", "Borg ")


def pair_title(cyc: Mapping[str, Any], pairs) -> str:
    """The figure title of the cycle envelopes of ``pairs`` (early/late, or Borg 2/8)."""
    if pairs is EARLY_LATE:
        n = f" {cyc['n']}" if cyc.get("n") else ""
        return f"population over {cyc['runs']} runs: mean of each run's first and last{n} cycles"
    return (f"population over the {cyc['runs']} runs that reach Borg CR-10 8: each run's cycle at Borg 2 "
            "and at Borg 8")


def _band(ax, t, bands, i, sign, scale, label):
    lo, hi = sign * scale * bands["p5"][:, i], sign * scale * bands["p95"][:, i]
    ax.fill_between(t, np.minimum(lo, hi), np.maximum(lo, hi), alpha=0.3, label="5th–95th percentile")
    ax.plot(t, sign * scale * bands["p50"][:, i], label="median")
    ax.set_title(label, fontsize=10)


def _series_plot(env, key, series, unit, scale, path, written):
    plt = _plt()
    fig, axes = plt.subplots(len(series), 1, figsize=(8, 2.1 * len(series) + 0.6), sharex=True)
    for ax, (label, sign, coord) in zip(axes, series):
        _band(ax, env["time"], env[key], names.COORDINATES.index(coord), sign, scale, label)
        ax.set_ylabel(unit)
    axes[0].legend(fontsize=8)
    axes[-1].set_xlabel("time (s)")
    fig.suptitle(f"population over {env['runs']} runs", fontsize=10)
    _save(fig, path, written)


def plot_hand(env, path, written):
    plt = _plt()
    fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    b = env["hand_displacement"]
    for i, (ax, axis) in enumerate(zip(axes, "xyz")):
        ax.fill_between(env["time"], 1e3 * b["p5"][:, i], 1e3 * b["p95"][:, i], alpha=0.3,
                        label="5th–95th percentile")
        ax.plot(env["time"], 1e3 * b["p50"][:, i], label="median")
        ax.set_ylabel("mm")
        ax.set_title(f"right hand (grip_r) displacement from its start, {axis} (world)", fontsize=10)
    axes[0].legend(fontsize=8)
    axes[-1].set_xlabel("time (s)")
    _save(fig, path, written)


def plot_binding(results: Sequence[Mapping[str, Any]], path, written):
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    colors = {"male": "tab:blue", "female": "tab:red"}
    for r in results:
        op, t = r["operator"], first_binding(r)
        for ax, x in zip(axes, (op["stature"], op["strength_scale"])):
            if t is None:
                ax.scatter([x], [r.get("sim_time_s", 0.0)], marker="^", facecolors="none",
                           edgecolors=colors.get(op["sex"], "k"))
            else:
                ax.scatter([x], [t], color=colors.get(op["sex"], "k"))
    axes[0].set_xlabel("stature (m)")
    axes[1].set_xlabel("strength factor")
    axes[0].set_ylabel("first binding time of a fatigued bound (s)")
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.suptitle("per run: filled = binds (blue male, red female); open triangle = does not bind "
                 "within the run (plotted at its end)", fontsize=9)
    _save(fig, path, written)


def _cycle_band(ax, pct, bands, i, sign, scale, color, label):
    lo, hi = sign * scale * bands["p5"][:, i], sign * scale * bands["p95"][:, i]
    ax.fill_between(pct, np.minimum(lo, hi), np.maximum(lo, hi), color=color, alpha=0.25,
                    label=f"{label}: 5th–95th percentile")
    ax.plot(pct, sign * scale * bands["p50"][:, i], color=color, label=f"{label}: median")


def cycle_figure(cyc, key, series, unit, scale, pairs=EARLY_LATE):
    """The figure of one envelope (``key``: angle or moment) of the ``pairs`` of cycle labels."""
    plt = _plt()
    fig, axes = plt.subplots(len(series), 1, figsize=(8, 2.1 * len(series) + 0.8), sharex=True)
    for ax, (label, sign, coord) in zip(axes, series):
        for phase, color in pairs:
            _cycle_band(ax, cyc["percent"], cyc[phase][key], names.COORDINATES.index(coord), sign, scale, color,
                        pair_label(phase))
        ax.set_title(label, fontsize=10)
        ax.set_ylabel(unit)
    axes[0].legend(fontsize=7, ncol=2)
    axes[-1].set_xlabel("cycle time (% of the cycle)")
    fig.suptitle(pair_title(cyc, pairs), fontsize=10)
    return fig


def _cycle_plot(cyc, key, series, unit, scale, path, written, pairs=EARLY_LATE):
    _save(cycle_figure(cyc, key, series, unit, scale, pairs), path, written)


def cycle_hand_figure(cyc, pairs=EARLY_LATE):
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    for phase, color in pairs:
        b = cyc[phase]["hand"]
        for ax, (i, j) in zip(axes, ((0, 2), (0, 1))):       # side view x-z, top view x-y
            for q, style in (("p5", ":"), ("p50", "-"), ("p95", "--")):
                ax.plot(1e3 * b[q][:, i], 1e3 * b[q][:, j], style, color=color, label=f"{pair_label(phase)} {q}")
    for ax, (xl, yl) in zip(axes, (("x", "z"), ("x", "y"))):
        ax.set_xlabel(f"{xl} (mm, world)")
        ax.set_ylabel(f"{yl} (mm, world)")
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, ncol=2)
    fig.suptitle("right hand (grip_r) path over one cycle: percentiles over the runs of each coordinate "
                 "at each % of the cycle", fontsize=9)
    return fig


def plot_cycle_hand(cyc, path, written, pairs=EARLY_LATE):
    _save(cycle_hand_figure(cyc, pairs), path, written)


SEX_COLORS = {"male": "tab:blue", "female": "tab:red"}


def time_unit(longest_s: float) -> tuple[float, str]:
    """(seconds per unit, unit) of a time axis: minutes from a 2 min study on, else seconds."""
    return (60.0, "min") if longest_s >= 120 else (1.0, "s")


def capable_axes(ax, capable: Mapping[str, Any], label: str = "all operators", color: str = "k") -> None:
    """The percent-capable step curve, its 90 % and 75 % crossings with their bootstrap CIs."""
    c = capable["curve"]
    scale, unit = time_unit(capable["longest_run_s"])
    t = np.asarray(c["time_s"] + [capable["longest_run_s"]]) / scale
    share = 100 * np.asarray(c["share"] + [c["share"][-1]])
    ax.step(t, share, where="post", color=color, label=label)
    for key, style in (("90", "--"), ("75", ":")):
        th = capable["thresholds"].get(key)
        if th and th["time_s"] is not None:
            hi = th["ci_high_s"] if th["ci_high_s"] is not None else capable["longest_run_s"]
            ax.errorbar([th["time_s"] / scale], [float(key)], xerr=[[(th["time_s"] - (th["ci_low_s"] or 0)) / scale],
                                                                     [(hi - th["time_s"]) / scale]],
                        fmt="o", color=color, capsize=3, ms=4)
        ax.axhline(float(key), color="0.6", ls=style, lw=0.8)
    ax.set_ylim(0, 102)
    ax.set_xlim(left=0)
    ax.set_xlabel(f"time on task ({unit})")
    ax.set_ylabel("operators capable (%)")
    ax.grid(alpha=0.3)


def plot_capable(summary: Mapping[str, Any], path, written) -> None:
    plt = _plt()
    cap = summary["capable"]
    fig, ax = plt.subplots(figsize=(8, 4))
    capable_axes(ax, cap)
    n = cap["operators"]
    ax.set_title(f"percent capable over time: {n} runs, {cap['stopped']} stopped, {cap['censored']} reached the end "
                 f"(Kaplan–Meier; bars: {100 * cap['bootstrap']['confidence']:g} % bootstrap CI)", fontsize=9)
    _save(fig, path, written)


def plot_time_to_stop(summary: Mapping[str, Any], path, written) -> None:
    """Each run's time to stop by sex (filled: stopped; open: reached the end of its run)."""
    plt = _plt()
    stops = summary["capable"]["stops"]
    sexes = sorted({s["sex"] or "unknown" for s in stops})
    scale, unit = time_unit(summary["capable"]["longest_run_s"])
    fig, ax = plt.subplots(figsize=(6, 4))
    rng = np.random.default_rng(0)            # horizontal jitter only
    for i, sex in enumerate(sexes):
        group = [s for s in stops if (s["sex"] or "unknown") == sex]
        t = np.array([s["time_s"] for s in group]) / scale
        x = i + rng.uniform(-0.12, 0.12, len(t))
        col = SEX_COLORS.get(sex, "k")
        ev = np.array([s["stopped"] for s in group])
        ax.scatter(x[ev], t[ev], color=col)
        ax.scatter(x[~ev], t[~ev], facecolors="none", edgecolors=col, marker="^")
        if len(t) > 1:
            ax.boxplot([t], positions=[i], widths=0.4, showfliers=False)
    ax.set_xticks(range(len(sexes)), sexes)
    ax.set_ylabel(f"time to stop ({unit})")
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3, axis="y")
    ax.set_title("time to stop per run (filled: stopped; open triangle: reached the end of its run)", fontsize=9)
    _save(fig, path, written)


def plot_study(env: Mapping[str, Any], results: Sequence[Mapping[str, Any]], out: Path,
               cycles: Mapping[str, Any] | None = None, summary: Mapping[str, Any] | None = None,
               exertion_cycles: Mapping[str, Any] | None = None) -> list[Path]:
    """Write the study's figures into ``out``; returns the files written. ``cycles``: the
    cycle envelopes of a task study (core/analysis/cycle_envelopes.py); ``summary``: summary.json
    (its ``capable``: the percent-capable and time-to-stop plots); ``exertion_cycles``: the
    envelopes at matched exertion (drawn when some run reaches Borg 8)."""
    written: list[Path] = []
    out.mkdir(parents=True, exist_ok=True)
    if env:
        _series_plot(env, "angle", ARM_ANGLES, "deg", 180.0 / np.pi, out / "population_arm_angles.png", written)
        _series_plot(env, "moment", TORQUES, "N·m", 1.0, out / "population_torques.png", written)
        plot_hand(env, out / "population_hand_path.png", written)
    if cycles:
        _cycle_plot(cycles, "angle", CYCLE_ANGLES, "deg", 180.0 / np.pi, out / "cycle_arm_angles.png", written)
        _cycle_plot(cycles, "moment", CYCLE_TORQUES, "N·m", 1.0, out / "cycle_torques.png", written)
        plot_cycle_hand(cycles, out / "cycle_hand_path.png", written)
    if exertion_cycles and exertion_cycles.get("runs"):
        m = exertion_cycles
        _cycle_plot(m, "angle", CYCLE_ANGLES, "deg", 180.0 / np.pi, out / "exertion_cycle_arm_angles.png", written,
                    AT_EXERTION)
        _cycle_plot(m, "moment", CYCLE_TORQUES, "N·m", 1.0, out / "exertion_cycle_torques.png", written, AT_EXERTION)
        plot_cycle_hand(m, out / "exertion_cycle_hand_path.png", written, AT_EXERTION)
    if results:
        plot_binding(results, out / "binding_vs_operator.png", written)
    if summary and summary.get("capable"):
        plot_capable(summary, out / "percent_capable.png", written)
        plot_time_to_stop(summary, out / "time_to_stop.png", written)
    return written
