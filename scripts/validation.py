"""docs/validation.md and its figures from named runs: the Fuller task's four signs and the
reference with and without posture adaptation (issue #20).

    .venv/bin/python scripts/validation.py [--simulate] [--runs DIR] [--jobs N]

``--simulate`` first records the named runs of :data:`RUNS` into DIR (default bags/validation;
an existing run is run again): by the in-process loop into ``<name>.npz`` (:func:`record`), or
with ``--bags`` as full bags of ``fatigue-dhm simulate``; without it the runs in DIR are read
(a bag, or a ``<name>.npz`` alone). Then docs/validation.md and docs/figures/validation_*.png
are written. Re-run after any change of the model: every number of the page comes from the
runs.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor
from pathlib import Path
from types import SimpleNamespace

import matplotlib
import numpy as np
import pinocchio as pin

from fatigue_dhm_ros import messages
from fatigue_dhm_ros.core.analysis.indicators import human_from_params, pinocchio_configuration
from fatigue_dhm_ros.core.analysis.task_analysis import segment_cycles
from fatigue_dhm_ros.core.bagio.bag import open_bag, params_from_metadata
from fatigue_dhm_ros.core.config.params import dump_params, load_params
from fatigue_dhm_ros.core.model import names
from fatigue_dhm_ros.core.model.anthropometry import ANSUR_II_PRESETS
from fatigue_dhm_ros.core.model.fatigue import DEFAULT_GROUPS
from fatigue_dhm_ros.core.model.strength import StrengthModel
from fatigue_dhm_ros.core.runtime.loop import Loop
from fatigue_dhm_ros.core.runtime.provenance import software
from fatigue_dhm_ros.core.runtime.scenario import Scenario

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402 - after the back end is chosen

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "validation.md"
FIGURES = ROOT / "docs" / "figures"
NONE = {"controller.adaptation.model": "none"}
TRAPEZIUS = DEFAULT_GROUPS["trapezius"]  # (F, R, r) of the girdle elevators' assumed row
GIRDLE_FACTORS = (0.8, 1.2)  # issue #20: sensitivity of the signs to the girdle row ±20 %
PRESETS = tuple(ANSUR_II_PRESETS)  # issue #20: sensitivity across the six operator presets
HELD_CAPACITY = {"controller.adaptation.capacity_angle": False}
COM_FREE = {"controller.adaptation.tasks": ["hand_r", "elbow_r"]}
RUNS = {
    "fuller_none": ("config/fuller_reaching.yaml", NONE),
    "fuller_adaptive": ("config/fuller_reaching.yaml", {}),
    "reference_none": ("config/reference.yaml", {}),
    "reference_adaptive": ("config/reference_adaptive.yaml", {}),
    **{f"fuller_adaptive_girdle_x{k}": ("config/fuller_reaching.yaml", {
        "fatigue.groups.trapezius.F": k * TRAPEZIUS[0], "fatigue.groups.trapezius.R": k * TRAPEZIUS[1]})
       for k in GIRDLE_FACTORS},
    **{f"fuller_adaptive_{p}": ("config/fuller_reaching.yaml", {"human.preset": p}) for p in PRESETS},
    "fuller_adaptive_held_capacity": ("config/fuller_reaching.yaml", HELD_CAPACITY),
    "fuller_adaptive_com_free": ("config/fuller_reaching.yaml", COM_FREE),
}
"""name -> (configuration, overrides): the bound-only baseline and the adapted run of each
scenario, the girdle row and the presets (sensitivity), and the adapted Fuller run without
each of its two choices (the strength curves' slope, the CoM held)."""
ABLATIONS = {"fuller_adaptive_held_capacity": "`capacity_angle: false` (Γ_max held at the state's value)",
             "fuller_adaptive_com_free": "`tasks: [hand_r, elbow_r]` (the CoM target follows the drift)"}
OPTIONAL_RUNS = (*(f"fuller_adaptive_{p}" for p in PRESETS), "fuller_adaptive_com_free")
"""Runs ``--partial`` may leave out of the page (it names them as not recorded)."""
BODY_KEYS = ("human.stature", "human.mass", "human.sex")
"""Dropped from a configuration when a run's overrides name ``human.preset`` (they exclude each other)."""
FULLER_MAIN = ("fuller_none", "fuller_adaptive")
FULLER_TORQUES = ("sc_elevation_r", "sc_protraction_r", "arm_flex_r", "arm_add_r", "arm_rot_r", "elbow_flex_r",
                  "lumbar_extension", "lumbar_bending")
FULLER_ANGLES = ("sc_elevation_r", "arm_flex_r", "arm_add_r", "elbow_flex_r", "lumbar_bending")
TORQUE_WINDOW_S = 40.0      # s: the early (after 2 s) and late windows of the Fuller torque means
BLOCK = 10                  # cycles per block of the Fuller curves (20 s)
LAST_S = 20.0               # s: the window of the limit-cycle measure
LIMIT_CYCLE = ("arm_add_r", "arm_rot_r", "sc_elevation_r")
CYCLE_LIMIT_DEG = 0.5       # issue #20: peak to peak below this with adaptation
BORG_LEVELS = (2.0, 5.0, 8.0)  # issue #20: cycles compared at matched exertion
BORG_STOP = 8.0             # Borg CR-10 of the Fuller / Côté protocol stop (task.stop.threshold)
DRIFT = 0.02                # deg or mm: a block mean this far from the first block has moved
SIGNS = (                   # (measure, expected sign of late − early, source)
    ("girdle elevation (sc_elevation_r) mean, deg", +1, "Fuller et al. 2009"),
    ("humerothoracic elevation mean, deg", -1, "Fuller et al. 2009"),
    ("CoM y (towards the left, the non-reaching side) mean, mm", +1, "Fuller et al. 2009"),
    ("trunk (thorax) angular range per cycle, deg", +1, "Bouffard et al. 2018"),
)


# ----------------------------------------------------------------------------- runs
def simulate(name: str, runs: Path) -> str:
    config, over = RUNS[name]
    bag = runs / name
    if bag.exists():
        shutil.rmtree(bag)
    with tempfile.TemporaryDirectory() as tmp:
        cfg = Path(tmp) / f"{name}.yaml"
        flat = {**load_params(ROOT / config), **over}
        if "human.preset" in over:
            flat = {k: v for k, v in flat.items() if k not in BODY_KEYS}
        cfg.write_text(dump_params(flat))
        t0 = time.monotonic()
        res = subprocess.run([sys.executable, "-m", "fatigue_dhm_ros.cli", "simulate", str(cfg), "--bag", str(bag),
                              "--quiet"], capture_output=True, text=True)
    if res.returncode != 0:
        raise SystemExit(f"{name}: fatigue-dhm simulate failed:\n{res.stderr}")
    return f"{name}: {time.monotonic() - t0:.0f} s wall"


def record(name: str, runs: Path) -> str:
    """The run ``name`` by the in-process loop (core/runtime/loop.py, the computation of ``fatigue-dhm
    simulate`` without its recorder), kept as ``<name>.npz`` in :func:`read_run`'s format:
    only the arrays the measures need, with the parameters, the task and unit names, the stop
    and the code's provenance (core/runtime/provenance.py). Writing the full bag costs most of a
    simulate run's time (13 kB a step); the page needs six topics."""
    config, over = RUNS[name]
    flat = {**load_params(ROOT / config), **over}
    if "human.preset" in over:
        flat = {k: v for k, v in flat.items() if k not in BODY_KEYS}
    for stale in (runs / name, runs / f"{name}.npz"):
        if stale.is_dir():
            shutil.rmtree(stale)
        elif stale.exists():
            stale.unlink()
    t0 = time.monotonic()
    made_by = software()             # the code as the run starts (cached per process)
    loop = Loop(Scenario.from_params(flat))
    keys = ("q", "base", "tau_cmd", "task_errors", "task_state", "exertion")
    rows: dict[str, list] = {k: [] for k in keys}
    steps = []
    for data in loop.run():
        steps.append(data.step)
        for k in keys:
            v = getattr(data, k)
            rows[k].append(np.full(len(names.EXERTION_FIELDS), np.nan) if v is None else np.array(v, float))
    dt = loop.scenario.dt
    metadata = {"software": made_by, "task": list(loop.task_names), "source": "scripts/validation.py record",
                **loop.fatigue.bag_metadata()}
    if loop.stop_reason:
        metadata["task_stop"] = {"steps": len(steps), "reason": loop.stop_reason}
    meta = {"metadata": metadata, "params": flat, "dt": dt, "tasks": list(loop.task_names)}
    arrays = {k: np.array(v) for k, v in rows.items()}
    np.savez(runs / f"{name}.npz", meta=json.dumps(meta, default=str), times=np.array(steps) * dt,
             steps=np.array(steps), **arrays)
    return f"{name}: {len(steps)} steps, {time.monotonic() - t0:.0f} s wall"


# ----------------------------------------------------------------------------- reading
READ = {messages.JOINT_STATES: "q", messages.BASE_STATE: "base", messages.TORQUE_COMMAND: "tau_cmd",
        messages.TASK_ERRORS: "task_errors", messages.TASK_STATE: "task_state", messages.EXERTION: "exertion"}
OPTIONAL = {"exertion"}
"""Keys a complete step may lack (NaN there): /dhm/exertion is on only with fatigue.exertion.enabled."""


def read_run(path: Path) -> SimpleNamespace:
    """:func:`read_bag`, cached in ``<bag>.npz`` beside the bag (read again when the bag is newer)."""
    cache = path.parent / f"{path.name}.npz"   # not with_suffix: a run name may hold a dot (x0.8)
    if cache.exists() and (not path.exists()            # recorded in process (:func:`record`)
                           or cache.stat().st_mtime > (path / "metadata.yaml").stat().st_mtime):
        with np.load(cache, allow_pickle=False) as z:
            meta = json.loads(str(z["meta"]))
            run = SimpleNamespace(path=path, **{k: z[k] for k in z.files if k != "meta"})
        run.metadata, run.params = meta["metadata"], meta["params"]
        run.dt, run.tasks = meta["dt"], meta["tasks"]
        return run
    run = read_bag(path)
    arrays = {k: v for k, v in vars(run).items() if isinstance(v, np.ndarray)}
    meta = {"metadata": run.metadata, "params": run.params, "dt": run.dt, "tasks": run.tasks}
    np.savez(cache, meta=json.dumps(meta, default=str), **arrays)
    return run


def read_bag(path: Path) -> SimpleNamespace:
    """The arrays the measures need (not every contract topic: a 20 min bag is large),
    complete steps only, in step order."""
    rows: dict[int, dict] = {}
    with open_bag(path) as bag:
        meta = dict(bag.metadata)
        topics = [t for t in READ if t in bag.topics]
        for topic, _type, t_ns, raw in bag.raw_messages(topics):
            v = messages.decode_cdr(topic, raw)
            key = READ[topic]
            value = (v.position if key == "q" else v.effort if key == "tau_cmd" else v.array)
            rows.setdefault(int(round(t_ns * 1e-9 * 1e4)), {})[key] = np.array(value)
    params = params_from_metadata(meta)
    dt = float(params.get("sim.dt", 0.01))
    needed = {READ[t] for t in topics} - OPTIONAL
    stamps = sorted(k for k, r in rows.items() if needed <= r.keys())
    run = SimpleNamespace(path=path, params=params, metadata=meta, dt=dt, tasks=list(meta.get("task", [])),
                          times=np.array(stamps) * 1e-4)
    for key in (READ[t] for t in topics):
        width = next(len(r[key]) for r in rows.values() if key in r)
        setattr(run, key, np.array([rows[k].get(key, np.full(width, np.nan)) for k in stamps]))
    if not hasattr(run, "exertion"):
        run.exertion = np.full((len(stamps), len(names.EXERTION_FIELDS)), np.nan)
    run.steps = np.round(run.times / dt).astype(int)
    return run


# ----------------------------------------------------------------------------- measures
def kinematics(run, human):
    """(T,) humerothoracic elevation deg, (T, 3) CoM m, (T, 3) thorax roll, pitch, yaw deg."""
    model = human.model
    data = model.createData()
    gh, el, th = model.getJointId("arm_flex_r"), model.getJointId("elbow_flex_r"), model.getFrameId("thorax")
    elev, com, rpy = np.empty(len(run.times)), np.empty((len(run.times), 3)), np.empty((len(run.times), 3))
    for k in range(len(run.times)):
        qp = pinocchio_configuration(human, run.q[k], run.base[k])
        pin.framesForwardKinematics(model, data, qp)
        u = data.oMi[el].translation - data.oMi[gh].translation
        R = data.oMf[th].rotation
        elev[k] = np.degrees(np.arccos(np.clip(u @ -R[:, 2] / np.linalg.norm(u), -1.0, 1.0)))
        com[k] = pin.centerOfMass(model, data, qp, False)
        rpy[k] = np.degrees(pin.rpy.matrixToRpy(R))
    return elev, com, rpy


def fuller_blocks(run) -> dict:
    """The four measures and the Borg proxy per block of :data:`BLOCK` complete cycles (cycle
    0, from the initial posture, left out), at matched exertion (the first cycle that reaches
    each of :data:`BORG_LEVELS`), the time to Borg 8, the limiting unit, the stop time and reason."""
    human = human_from_params(run.params)
    elev, com, rpy = kinematics(run, human)
    cycles = [c for c in segment_cycles(run.times, run.task_state) if c["complete"]][1:]
    sc = run.q[:, names.COORDINATES.index("sc_elevation_r")]
    per_cycle = {
        SIGNS[0][0]: [np.degrees(sc[c["i0"]:c["i1"]].mean()) for c in cycles],
        SIGNS[1][0]: [elev[c["i0"]:c["i1"]].mean() for c in cycles],
        SIGNS[2][0]: [1000.0 * com[c["i0"]:c["i1"], 1].mean() for c in cycles],
        SIGNS[3][0]: [float(np.linalg.norm(np.ptp(rpy[c["i0"]:c["i1"]], axis=0))) for c in cycles],
    }
    units = list(run.metadata.get("unit") or [])
    borg, limiting = run.exertion[:, 0], run.exertion[:, 2]
    cycle_borg = [float(np.nanmax(borg[c["i0"]:c["i1"]])) if np.isfinite(borg[c["i0"]:c["i1"]]).any() else np.nan
                  for c in cycles]
    n = len(cycles) // BLOCK
    blocks_of = [range(b * BLOCK, (b + 1) * BLOCK) for b in range(n)]
    t = [np.mean([cycles[i]["start_s"] for i in idx]) for idx in blocks_of]
    blocks = {m: [float(np.mean([v[i] for i in idx])) for idx in blocks_of] for m, v in per_cycle.items()}
    block_borg = [float(np.mean([cycle_borg[i] for i in idx])) for idx in blocks_of]
    block_unit = [unit_name(units, limiting[cycles[idx[0]]["i0"]:cycles[idx[-1]]["i1"]]) for idx in blocks_of]
    matched = {}
    for level in BORG_LEVELS:
        hit = [i for i, v in enumerate(cycle_borg) if v >= level]
        if hit or (level == BORG_STOP and cycles):   # the stop cycle is cut short: its last complete one
            i = hit[0] if hit else len(cycles) - 1
            matched[level] = {"cycle": int(cycles[i]["cycle"]), "t": float(cycles[i]["start_s"]),
                              "borg": cycle_borg[i],
                              **{m: float(v[i] - v[0]) for m, v in per_cycle.items()}}
    reached = np.flatnonzero(borg >= BORG_STOP)
    stop = run.metadata.get("task_stop")
    reason = stop.get("reason", str(stop)) if isinstance(stop, dict) else (str(stop) if stop else "")
    end = int(reached[0]) if len(reached) else len(run.times) - 1
    early = (run.times > 2.0) & (run.times < 2.0 + TORQUE_WINDOW_S)
    late = run.times > run.times[-1] - TORQUE_WINDOW_S
    ci = names.COORDINATES.index
    torque = {c: (float(run.tau_cmd[early, ci(c)].mean()), float(run.tau_cmd[late, ci(c)].mean()))
              for c in FULLER_TORQUES}
    angle = {c: (float(np.degrees(run.q[early, ci(c)].mean())), float(np.degrees(run.q[late, ci(c)].mean())))
             for c in FULLER_ANGLES}
    return {"t": np.array(t), "blocks": blocks, "borg": block_borg, "torque": torque, "angle": angle,
            "strength_slopes": shoulder_strength_slopes(run.params, human, angle), "unit": block_unit,
            "matched": matched,
            "borg_end": float(borg[-1]) if len(borg) else np.nan,
            "time_to_borg8_s": float(run.times[reached[0]]) if len(reached) else None,
            "limiting_unit": unit_name(units, limiting[end:end + 1]),
            "stopped_at_s": float(run.times[-1] + run.dt), "stop_reason": reason or "sim.duration reached",
            "software": run.metadata.get("software") or {}}


def fuller_measures(path: Path) -> dict:
    """:func:`fuller_blocks` of the run at ``path`` (one process of the page's pool)."""
    return fuller_blocks(read_run(path))


def unit_name(units: list, indices: np.ndarray) -> str:
    """The unit that limits most often among the /dhm/exertion ``limiting_unit`` indices."""
    idx = indices[np.isfinite(indices)].astype(int)
    if len(idx) == 0:
        return "—"
    i = int(np.bincount(idx).argmax())
    return units[i] if i < len(units) else f"unit {i}"


def detrended_p2p(t, x) -> float:
    """Peak to peak of ``x`` after its least-squares line over ``t`` is removed."""
    return float(np.ptp(x - np.polyval(np.polyfit(t, x, 1), t)))


def reference_measures(run) -> dict:
    ci = names.COORDINATES.index
    late = run.times >= run.times[-1] - LAST_S
    p2p = {c: float(np.degrees(detrended_p2p(run.times[late], run.q[late, ci(c)]))) for c in LIMIT_CYCLE}
    early = run.times < 10.0
    tail = run.times >= run.times[-1] - 30.0
    change = np.abs(run.tau_cmd[tail]).mean(0) - np.abs(run.tau_cmd[early]).mean(0)
    hand = np.linalg.norm(run.task_errors[:, list(run.tasks).index("hand_r")], axis=1)
    watched = [ci(c) for c in ("arm_add_r", "arm_rot_r")]
    others = [i for i in np.argsort(-change) if i not in watched][:3]
    return {"p2p_deg": p2p, "torque_change": {c: float(change[ci(c)]) for c in ("arm_add_r", "arm_rot_r")},
            "takes_over": [(names.COORDINATES[i], float(change[i])) for i in others],
            "hand_error_max_mm": float(1000 * hand[run.times > 2.0].max()),
            "hand_error_last_mm": float(1000 * hand[tail].max()), "software": run.metadata.get("software") or {}}


# ----------------------------------------------------------------------------- page
def figure_fuller(res: dict) -> str:
    fig, axes = plt.subplots(2, 2, figsize=(10, 6.5), sharex=True)
    for ax, (measure, sign, source) in zip(axes.ravel(), SIGNS):
        for name, style in (("fuller_none", "k--"), ("fuller_adaptive", "C0-"),
                            ("fuller_adaptive_held_capacity", "C3--"),
                            *((f"fuller_adaptive_girdle_x{k}", f"C{i + 1}:") for i, k in enumerate(GIRDLE_FACTORS))):
            r = res[name]
            ax.plot(r["t"], r["blocks"][measure], style, marker=".", label=name)
        ax.set_title(f"{measure}\n(expected {'up' if sign > 0 else 'down'}, {source})", fontsize=9)
        ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("time, s (mean start of the block's cycles)")
    axes[0, 0].legend(fontsize=8)
    fig.tight_layout()
    path = FIGURES / "validation_fuller_signs.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path.name


def figure_reference(runs: dict) -> str:
    ci = names.COORDINATES.index
    fig, axes = plt.subplots(3, 1, figsize=(10, 8), sharex=True)
    for name, style in (("reference_none", "k"), ("reference_adaptive", "C0")):
        run = runs[name]
        for c, ls in (("arm_add_r", "-"), ("arm_rot_r", "--")):
            axes[0].plot(run.times, run.tau_cmd[:, ci(c)], color=style, ls=ls, lw=0.7, label=f"{name} {c}")
        for c, ls in zip(LIMIT_CYCLE, ("-", "--", ":")):
            axes[1].plot(run.times, np.degrees(run.q[:, ci(c)]), color=style, ls=ls, lw=0.7, label=f"{name} {c}")
        hand = np.linalg.norm(run.task_errors[:, list(run.tasks).index("hand_r")], axis=1)
        axes[2].plot(run.times, 1000 * hand, color=style, lw=0.7, label=name)
    axes[0].set_ylabel("τ_cmd, N·m")
    axes[1].set_ylabel("angle, deg")
    axes[2].set_ylabel("hand error, mm")
    axes[2].set_xlabel("time, s")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    path = FIGURES / "validation_reference.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path.name


def sign_rows(res: dict, runs=("fuller_none", "fuller_adaptive")) -> list[tuple]:
    rows = []
    for measure, sign, source in SIGNS:
        cells = []
        for name in runs:
            v = res[name]["blocks"][measure]
            d = v[-1] - v[0] if len(v) > 1 else float("nan")
            cells.append((d, None if abs(d) < DRIFT else bool(np.sign(d) == sign)))
        rows.append((measure, "up" if sign > 0 else "down", source, *cells))
    return rows


def commit_of(software: dict) -> str:
    """The code a run was made by, from its bag's ``software`` metadata."""
    commit = str(software.get("commit") or "unknown")[:10]
    return f"`{commit}`" + (" (dirty)" if software.get("dirty") else "")


def same_model_code(res: dict) -> str:
    """Whether the runs' commits hold the same model code and configurations (git diff of
    fatigue_dhm_ros/ and config/ between them), so runs made at different commits compare."""
    commits = sorted({str(r["software"].get("commit") or "") for r in res.values()} - {""})
    if len(commits) < 2:
        return "Every run was made at the same commit."
    changed = set()
    for other in commits[1:]:
        out = subprocess.run(["git", "diff", "--name-only", commits[0], other, "--", "fatigue_dhm_ros", "config"],
                             cwd=ROOT, capture_output=True, text=True)
        if out.returncode != 0:
            return f"The runs were made at {len(commits)} commits; git could not compare them ({out.stderr.strip()})."
        changed |= set(out.stdout.split())
    listed = ", ".join(f"`{c[:10]}`" for c in commits)
    if not changed:
        return (f"The runs were made at the commits {listed}; fatigue_dhm_ros/ and config/ are the same at all "
                "of them (`git diff` between them is empty there), so the runs compare.")
    return f"The runs were made at the commits {listed}, which differ in: {', '.join(sorted(changed))}."


def mark(ok) -> str:
    """✓ the expected sign, ✗ the opposite one, — no change (below :data:`DRIFT`)."""
    return "—" if ok is None else "✓" if ok else "✗"


def fmt_time(t) -> str:
    return f"{t:.0f} s" if t is not None else "not reached"


def write_page(res: dict, figs: list[str], runs_dir: Path) -> None:
    fuller = sign_rows(res)
    lines = ["# Validation: posture adaptation to fatigue", "",
             "Generated by `scripts/validation.py` from the named runs below (do not edit by hand; re-run "
             "`.venv/bin/python scripts/validation.py --simulate` after a change of the model).", "",
             "| run | configuration | overrides | code commit |", "|---|---|---|---|"]
    for name, (config, over) in RUNS.items():
        if name not in res:
            continue
        given = ", ".join(f"`{k}: {v:.6g}`" if isinstance(v, float) else f"`{k}: {v}`" for k, v in over.items())
        lines.append(f"| `{name}` | `{config}` | {given or '—'} | {commit_of(res[name]['software'])} |")
    absent = [n for n in RUNS if n not in res]
    if absent:
        lines += ["", "Not recorded: " + ", ".join(f"`{n}`" for n in absent) + " (the page was written with "
                  "`--partial` before these runs ended; they are left out of every table and figure)."]
    lines += ["", same_model_code(res)]
    where = runs_dir.relative_to(ROOT) if runs_dir.is_relative_to(ROOT) else runs_dir
    bags = sorted(n for n in RUNS if (runs_dir / n).is_dir())
    lines += ["", f"Runs: `{where}`. "
              + (f"Bags of `fatigue-dhm simulate` (in process): {', '.join(f'`{n}`' for n in bags)}; the others "
                 if bags else "Every run ")
              + "recorded by the in-process loop into `<name>.npz` (`scripts/validation.py` `record`: the "
              "computation of `fatigue-dhm simulate` without its recorder, only the arrays the measures read; on a "
              "3 s Fuller run they equal the bag's bit for bit). The bound-only behaviour of the reference paper "
              "(`controller.adaptation.model: none`) is the baseline of every comparison; the adapted runs use "
              "`static_effort` (core/control/posture_adaptation.py, "
              "[posture adaptation](guide/posture-adaptation.md)). "
              "`fuller_none` and `fuller_adaptive` are the same file and differ only in "
              "`controller.adaptation.model`: both use the muscle-group units (`fatigue.unit_map: upper_limb`, "
              "[fatigue units](guide/fatigue-units.md)) and stop at Borg CR-10 = 8 of the exertion proxy "
              "(`task.stop.criterion: exertion`).", "",
              "## (a) The Fuller task: the four signs", "",
              f"Per block of {BLOCK} complete cycles ({2 * BLOCK} s), the first cycle left out; "
              f"late − early is the last block minus the first; ✓ the expected sign, ✗ the opposite, — a "
              f"change below {DRIFT} (deg or mm): no change.", "",
              f"![Fuller signs](figures/{figs[0]})", "",
              "| measure | expected | source | none: late − early | sign | static_effort: late − early | sign |",
              "|---|---|---|---|---|---|---|"]
    for measure, exp, source, (d0, ok0), (d1, ok1) in fuller:
        lines.append(f"| {measure} | {exp} | {source} | {d0:+.2f} | {mark(ok0)} | {d1:+.2f} | {mark(ok1)} |")
    lines += ["", "Time to Borg 8 (the smoothed Borg CR-10 proxy of /dhm/exertion first at 8 or above) and the "
              "unit that sets the rating then (`limiting_unit`):", "",
              "| run | time to Borg 8 | limiting unit | stopped at | reason |", "|---|---|---|---|---|"]
    for name in FULLER_MAIN:
        r = res[name]
        lines.append(f"| `{name}` | {fmt_time(r['time_to_borg8_s'])} | `{r['limiting_unit']}` | "
                     f"{r['stopped_at_s']:.1f} s | {r['stop_reason']} |")
    lines += ["", f"Mean τ_cmd (N·m) over {TORQUE_WINDOW_S:.0f} s after the first 2 s and over the last "
              f"{TORQUE_WINDOW_S:.0f} s (early → late):", "",
              "| run | " + " | ".join(FULLER_TORQUES) + " |", "|---|" + "---|" * len(FULLER_TORQUES)]
    for name in FULLER_MAIN:
        tq = res[name]["torque"]
        lines.append(f"| `{name}` | " + " | ".join(f"{tq[c][0]:+.2f} → {tq[c][1]:+.2f}" for c in FULLER_TORQUES) + " |")
    angle_runs = (*FULLER_MAIN, "fuller_adaptive_held_capacity")
    lines += ["", "Mean coordinate angles (deg) over the same windows (early → late); arm_add < 0 is abduction:", "",
              "| run | " + " | ".join(FULLER_ANGLES) + " |", "|---|" + "---|" * len(FULLER_ANGLES)]
    for name in angle_runs:
        an = res[name]["angle"]
        lines.append(f"| `{name}` | " + " | ".join(f"{an[c][0]:+.2f} → {an[c][1]:+.2f}" for c in FULLER_ANGLES) + " |")
    lines += ["", f"When each measure first leaves the first block by more than {DRIFT} (its unit): "
              "the posture changes over minutes, or only at the end.", "",
              "| measure | none | static_effort |", "|---|---|---|"]
    for measure, _sign, _source in SIGNS:
        cells = []
        for name in FULLER_MAIN:
            v = np.asarray(res[name]["blocks"][measure])
            moved = np.flatnonzero(np.abs(v - v[0]) > DRIFT)
            cells.append(f"{res[name]['t'][moved[0]]:.0f} s" if len(moved) else "never")
        lines.append(f"| {measure} | {cells[0]} | {cells[1]} |")
    lines += ["", "### At matched exertion", "",
              "Change from the first cycle to the first cycle whose Borg proxy reaches 2, 5 and 8 "
              "(deg, deg, mm, deg; the columns in the order of the table above).", "",
              f"The run stops within the cycle that reaches Borg {BORG_STOP:g}, so that row is the last "
              "complete cycle (its Borg maximum in the third column).", "",
              "| run | Borg | Borg max of the cycle | cycle | time | girdle | humerothoracic | CoM y | trunk range |",
              "|---|---|---|---|---|---|---|---|---|"]
    for name in FULLER_MAIN:
        for level in BORG_LEVELS:
            m = res[name]["matched"].get(level)
            if m is None:
                lines.append(f"| `{name}` | {level:g} | not reached | | | | | | |")
                continue
            lines.append(f"| `{name}` | {level:g} | {m['borg']:.2f} | {m['cycle']} | {m['t']:.0f} s | "
                         + " | ".join(f"{m[s[0]]:+.2f}" for s in SIGNS) + " |")
    for name in FULLER_MAIN:
        r = res[name]
        lines += ["", f"### `{name}` per block of {BLOCK} cycles", "",
                  "| block start, s | Borg (mean of cycle maxima) | limiting unit | girdle, deg | "
                  "humerothoracic, deg | CoM y, mm | trunk range, deg |", "|---|---|---|---|---|---|---|"]
        for b, t in enumerate(r["t"]):
            lines.append(f"| {t:.0f} | {r['borg'][b]:.2f} | `{r['unit'][b]}` | "
                         + " | ".join(f"{r['blocks'][s[0]][b]:.2f}" for s in SIGNS) + " |")
    lines += ["", "## (b) The reference with and without adaptation", "",
              f"![reference](figures/{figs[1]})", "",
              f"Limit cycle: peak to peak over the last {LAST_S:.0f} s, linear trend removed (deg); "
              f"the target with adaptation is below {CYCLE_LIMIT_DEG}°.", "",
              "| run | " + " | ".join(LIMIT_CYCLE) + " | shoulder torque change (arm_add_r, arm_rot_r), N·m "
              "| takes over (change of mean abs τ, N·m) | hand error max after 2 s / last 30 s, mm |",
              "|---|" + "---|" * (len(LIMIT_CYCLE) + 3)]
    for name in ("reference_none", "reference_adaptive"):
        m = res[name]
        tc = m["torque_change"]
        lines.append(f"| `{name}` | " + " | ".join(f"{m['p2p_deg'][c]:.2f}" for c in LIMIT_CYCLE)
                     + f" | {tc['arm_add_r']:+.2f}, {tc['arm_rot_r']:+.2f} | "
                     + ", ".join(f"{c} {v:+.2f}" for c, v in m["takes_over"])
                     + f" | {m['hand_error_max_mm']:.2f} / {m['hand_error_last_mm']:.2f} |")
    lines += ["", "Torque changes: mean |τ_cmd| over the last 30 s minus that of the first 10 s.", ""]
    lines += sensitivity_section(res)
    lines += ["", "## (d) Where a sign does not come out", ""]
    lines += explain(fuller, res)
    PAGE.write_text("\n".join(lines) + "\n")


def sensitivity_section(res: dict) -> list[str]:
    """The signs of the adapted Fuller run with the girdle row (fatigue.groups.trapezius F and R) ×0.8, ×1, ×1.2."""
    low, high = (f"fuller_adaptive_girdle_x{k}" for k in GIRDLE_FACTORS)
    runs = [low, "fuller_adaptive", high]
    rows = sign_rows(res, runs)
    out = ["## (c) Sensitivity to the girdle row", "",
           "The upper trapezius row (`fatigue.groups.trapezius`) has no published 3CC fit "
           "(core/model/fatigue.py states "
           "its assumption); its F and R are scaled together by "
           + ", ".join(f"×{k}" for k in GIRDLE_FACTORS) + " on the adapted Fuller run. Late − early per measure "
           "(✓: the expected sign):", ""]
    out += sign_table(res, runs, rows, [f"`{n}`" for n in runs])
    survive = [m for m, _e, _s, *cells in rows if all(ok for _d, ok in cells)]
    same = [m for m, _e, _s, *cells in rows if len({ok for _d, ok in cells}) == 1]
    limiting = {res[n]["limiting_unit"] for n in runs}
    out += ["", "Signs that come out at every factor: " + (", ".join(survive) if survive else "none") + ". "
            f"Measures whose mark is the same at every factor: {len(same)} of {len(SIGNS)}."]
    if len(limiting) == 1 and not next(iter(limiting)).startswith("upper_trapezius"):
        out[-1] += (f" The limiting unit at Borg {BORG_STOP:g} is `{next(iter(limiting))}` at every factor, not "
                    "the girdle elevators: the girdle row changes neither the stop nor the limiting unit, and "
                    "late − early changes by at most "
                    f"{max(np.ptp([d for d, _ok in cells]) for _m, _e, _s, *cells in rows):.2f} (deg or mm) "
                    "between the factors.")
    out += ["", "Not run: the girdle row ±20 % without adaptation (without adaptation nothing moves before "
            "Borg 8 at ×1, section (d), and the girdle row is not the limiting one)."]
    out += preset_section(res)
    out += ablation_section(res)
    return out


def preset_section(res: dict) -> list[str]:
    """The signs of the adapted Fuller run for each ANSUR II preset (``human.preset``)."""
    presets = [p for p in PRESETS if f"fuller_adaptive_{p}" in res]
    runs = [f"fuller_adaptive_{p}" for p in presets]
    rows = sign_rows(res, runs)
    out = ["", f"### Across the operator presets ({len(presets)} of {len(PRESETS)} recorded)", "",
           "The adapted Fuller run for each ANSUR II preset "
           "(`human.preset`, core/model/anthropometry.py: stature, mass "
           "and sex of the 5th, 50th and 95th percentile man and woman; average strength and fatigability), "
           "the configuration otherwise unchanged (the targets scale with each operator's landmarks):", ""]
    out += sign_table(res, runs, rows, [f"`{p}`" for p in presets])
    survive = [m for m, _e, _s, *cells in rows if all(ok for _d, ok in cells)]
    out += ["", "Signs that come out for every preset: " + (", ".join(survive) if survive else "none") + "."]
    for measure, _exp, _source, *cells in rows:
        bad = [p for p, (_d, ok) in zip(presets, cells) if not ok]
        if bad and len(bad) < len(presets):
            out[-1] += f" {measure}: all but {', '.join(bad)}."
    return out


def ablation_section(res: dict) -> list[str]:
    """The adapted Fuller run without each of its choices (ABLATIONS)."""
    runs = ["fuller_adaptive", *(n for n in ABLATIONS if n in res)]
    out = ["", "## (c2) The adapted run without each of its choices", "",
           "`fuller_adaptive` against the same run with one choice of `controller.adaptation` undone: "
           + "; ".join(f"`{n}`: {what}" + ("" if n in res else " (not recorded)") for n, what in ABLATIONS.items())
           + ".", ""]
    return out + sign_table(res, runs, sign_rows(res, runs), [f"`{n}`" for n in runs])


def sign_table(res: dict, runs: list, rows: list, heads: list) -> list[str]:
    """Late − early of each measure with its mark, the time to Borg 8 and the limiting unit, one column a run."""
    out = ["| measure | expected | " + " | ".join(heads) + " |", "|---|---|" + "---|" * len(runs)]
    for measure, exp, _source, *cells in rows:
        out.append(f"| {measure} | {exp} | " + " | ".join(f"{d:+.2f} {mark(ok)}" for d, ok in cells) + " |")
    out.append("| time to Borg 8 | | " + " | ".join(fmt_time(res[n]["time_to_borg8_s"]) for n in runs) + " |")
    out.append("| limiting unit | | " + " | ".join(f"`{res[n]['limiting_unit']}`" for n in runs) + " |")
    return out


def explain(fuller, res) -> list[str]:
    """What the page says about each sign that does not come out, the sizes and the limit cycle:
    the facts from the runs, and the reason each fact has in the model."""
    none, adapt = res["fuller_none"], res["fuller_adaptive"]
    out = []
    still = [m for m, _e, _s, (_d0, ok0), _c1 in fuller if ok0 is None]
    if still:
        out.append(f"- **Without adaptation nothing moves before Borg {BORG_STOP:g}** ({len(still)} of the "
                   f"{len(SIGNS)} measures change by less than {DRIFT} over the run, which stops at "
                   f"{none['stopped_at_s']:.0f} s). This follows from the two definitions: the proxy is "
                   "10 · TL/(1 − M_F) of the most exerted unit, smoothed over 2 s, and in the bound-only model the "
                   "posture changes only where a fatigued bound τ_max(f) = (1 − M_F)·Γ_max binds, that is where TL "
                   f"reaches 1 − M_F, at a raw Borg of 10. At a smoothed Borg {BORG_STOP:g} the most exerted unit's "
                   f"load is {BORG_STOP * 10:.0f} % of its current capacity; the four measures do not move, as they "
                   "would once a bound binds. The bound-only model gives none of Fuller's compensations on the "
                   "protocol's time scale.")
    blocks = min(len(none["borg"]), len(adapt["borg"]))
    borg_gap = float(np.max(np.abs(np.subtract(none["borg"][:blocks], adapt["borg"][:blocks]))))
    sizes = ", ".join(f"{m.split(' mean')[0].split(' per')[0]} {d1:+.2f}" for m, _e, _s, _n, (d1, _ok) in fuller)
    delay = (adapt["time_to_borg8_s"] or np.nan) - (none["time_to_borg8_s"] or np.nan)
    out.append(f"- **Sizes.** With adaptation, late − early: {sizes} (deg, deg, mm, deg). Only the "
               "directions are compared: Fuller et al. 2009's numeric results were not retrieved (they are not in "
               "the paper's searchable text), so no size is checked against theirs. Borg "
               f"{BORG_STOP:g} comes at {fmt_time(none['time_to_borg8_s'])} (none) and "
               f"{fmt_time(adapt['time_to_borg8_s'])} (static_effort), limited by `{none['limiting_unit']}` and "
               f"`{adapt['limiting_unit']}`: the adaptation "
               + (f"delays the stop by {delay:.0f} s" if abs(delay) >= 1.0 else "does not change the stop")
               + f" (the Borg proxy per block differs between the runs by at most {borg_gap:.3f}).")
    held = res.get("fuller_adaptive_held_capacity")
    if held is not None:
        g, h = SIGNS[0][0], SIGNS[1][0]
        dg, dh = (held["blocks"][m][-1] - held["blocks"][m][0] for m in (g, h))
        dg1, dh1 = (adapt["blocks"][m][-1] - adapt["blocks"][m][0] for m in (g, h))
        slope = adapt["strength_slopes"]
        out.append(
            "- **Why the girdle rises and the humerus falls.** The drift goes down the excess of the fatigued over "
            "the fresh effort, Σ c_i ρ_i², ρ_i = τ_i/Γ_max,i(q) the relative load of each coordinate direction and "
            "c_i = 1/(1 − M_F)² − 1 its fatigue weight, with the fingertip, the elbow height and the CoM held. The "
            "static torques hardly depend on the posture in that null space (the torque table above: arm_add_r "
            f"{adapt['torque']['arm_add_r'][0]:+.2f} → {adapt['torque']['arm_add_r'][1]:+.2f} N·m as the posture "
            "drifts), but the shoulder's capacity does: at the early mean posture of `fuller_adaptive` the "
            "strength model's Γ_max changes by "
            + ", ".join(f"{v:+.2f} %/deg of {k}" for k, v in slope.items())
            + " (core/model/strength_sources.py: flexion 89.9 N·m at 0° and 68.6 N·m at 45°). Lowering the humerus "
            "(less flexion and abduction) therefore raises the fatigued deltoid's capacity and lowers its relative "
            "load, and with the elbow held at shoulder height the shoulder must rise for the humerus to drop: the "
            f"girdle goes up ({dg1:+.2f}°) and humerothoracic elevation down ({dh1:+.2f}°). With Γ_max held at the "
            f"state's value (`fuller_adaptive_held_capacity`, the model's first form) only the small torque "
            f"changes remain and they point the other way: girdle {dg:+.2f}°, humerothoracic {dh:+.2f}°. The "
            "model has no scapular upward rotation, so the girdle elevation here is the sternoclavicular "
            "elevation alone.")
    free = res.get("fuller_adaptive_com_free")
    com_free = ""
    if free is not None:
        v = free["blocks"][SIGNS[2][0]]
        com_free = (f" Measured: with the CoM freed (`fuller_adaptive_com_free`) it moves {v[-1] - v[0]:+.2f} mm "
                    f"({'towards the non-reaching side' if v[-1] > v[0] else 'towards the reaching side'}).")
    for measure, exp, _source, _c0, (d1, ok1) in fuller:
        reason = REASONS[measure] + (com_free if measure == SIGNS[2][0] else "")
        if ok1 is None:
            out.append(f"- **{measure}** does not change with adaptation ({d1:+.2f}), expected {exp}. " + reason)
        elif not ok1:
            out.append(f"- **{measure}** goes {'up' if d1 > 0 else 'down'} ({d1:+.2f}) with adaptation, "
                       f"expected {exp}. " + reason)
        elif measure == SIGNS[2][0]:
            out.append(f"- **{measure}** has the expected sign with adaptation but its size ({d1:+.2f} mm) "
                       "is far below anything a force plate or motion capture resolves. " + reason)
    lim = res["reference_adaptive"]["p2p_deg"]
    bad = [c for c in LIMIT_CYCLE if lim[c] >= CYCLE_LIMIT_DEG]
    if bad:
        out.append(f"- **Limit cycle**: {', '.join(f'{c} {lim[c]:.2f}°' for c in bad)} peak to peak with adaptation, "
                   f"not below {CYCLE_LIMIT_DEG}°.")
    return out


REASONS = {
    SIGNS[0][0]: ("The drift follows the relative loads of the fatigued units (above, \"Why the girdle rises\"); in "
                  "this run the girdle's own load and the other units' weights outweigh the deltoid's capacity "
                  "gain from a lower arm. Not isolated further."),
    SIGNS[1][0]: ("The elbow height is held (`elbow_r` in `controller.adaptation.tasks`), so humerothoracic "
                  "elevation follows the girdle with the opposite sign: as the girdle drops the humerus must "
                  "elevate more relative to the thorax to keep the elbow at shoulder height."),
    SIGNS[2][0]: ("The drift keeps the CoM task (`controller.adaptation.tasks` includes `com`), so the reference "
                  "cannot move the CoM; it moves only through the compromise of the weighted tasks of the LQP, by "
                  "fractions of a millimetre. Freed (`tasks` without `com`, run `fuller_adaptive_com_free`: the "
                  "CoM task's target follows the drift within the support polygon), its direction is the model's, "
                  "not Fuller's: the stance legs' effort is not in the static effort (the "
                  "legs are children of the free-floating pelvis in the model's tree, so their static torque is "
                  "that of a hanging leg), so moving the CoM costs only the posture change and the drift moves it "
                  "wherever that relieves the arm. A shift to the non-reaching side needs the stance's load "
                  "(ankle and hip torques of the standing legs) or a balance criterion in the effort."),
    SIGNS[3][0]: ("The reference is one posture for the whole 2 s cycle (T = 60 s), so the drift changes the mean "
                  "posture, not the movement within a cycle, and the trunk task (`controller.tasks.trunk`, "
                  "orientation weight 10) holds the thorax where it starts: the drift cannot widen the trunk's "
                  "range per cycle. In this model the range per cycle grows only when a bound binds within the "
                  f"cycle, which does not happen before Borg {BORG_STOP:g} (above)."),
}


def shoulder_strength_slopes(params, human, angle: dict) -> dict:
    """(1/Γ_max) ∂Γ_max/∂q in %/deg of the right deltoid's directions (towards more flexion and
    more abduction) at the early mean posture ``angle`` (the other coordinates at 0), from the
    strength model of the run's operator (core/model/strength.py)."""
    strength = StrengthModel.from_params(params, human.mass, human.stature, human.sex)
    q = np.zeros(len(names.COORDINATES))
    for c, (early, _late) in angle.items():
        q[names.COORDINATES.index(c)] = np.radians(early)
    gamma, slope = strength.max_torque(q, 0 * q), strength.angle_slope(q, 0 * q)
    out = {}
    for label, c, d, sign in (("shoulder flexion (arm_flex_r+)", "arm_flex_r", 0, 1.0),
                              ("abduction (arm_add_r−)", "arm_add_r", 1, -1.0)):
        i = names.COORDINATES.index(c)
        out[label] = float(100.0 * np.radians(1.0) * sign * slope[i, d] / gamma[i, d])
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--simulate", action="store_true", help="record the named runs first")
    ap.add_argument("--runs", type=Path, default=ROOT / "bags" / "validation", help="bag directory")
    ap.add_argument("--jobs", type=int, default=2, help="runs simulated at the same time")
    ap.add_argument("--only", nargs="+", choices=list(RUNS), default=list(RUNS), help="the runs --simulate records")
    ap.add_argument("--partial", action="store_true", help="write the page without the optional runs that are "
                    "missing (presets, CoM free; the page names them as not recorded)")
    ap.add_argument("--bags", action="store_true", help="--simulate records full bags with fatigue-dhm simulate "
                    "(default: the measures' arrays by the in-process loop, several times faster)")
    args = ap.parse_args(argv)
    args.runs.mkdir(parents=True, exist_ok=True)
    if args.simulate and args.bags:
        with ThreadPoolExecutor(args.jobs) as pool:
            for line in pool.map(lambda n: simulate(n, args.runs), args.only):
                print(line, flush=True)
    elif args.simulate:
        with ProcessPoolExecutor(args.jobs) as pool:
            for line in pool.map(record, args.only, [args.runs] * len(args.only)):
                print(line, flush=True)
    missing = [name for name in RUNS if not ((args.runs / name).exists() or (args.runs / f"{name}.npz").exists())]
    required = [name for name in missing if name not in OPTIONAL_RUNS or not args.partial]
    if required:
        print(f"no page: runs missing in {args.runs}: {', '.join(required)} (record them with --simulate --only"
              + ("" if args.partial else "; --partial writes the page without missing optional runs") + ")")
        return 1
    fuller = [name for name in RUNS if name.startswith("fuller_") and name not in missing]
    with ProcessPoolExecutor(args.jobs) as pool:       # the kinematics of every step: a minute a run
        res = dict(zip(fuller, pool.map(fuller_measures, [args.runs / n for n in fuller])))
    reference = {name: read_run(args.runs / name) for name in ("reference_none", "reference_adaptive")}
    res.update({name: reference_measures(run) for name, run in reference.items()})
    FIGURES.mkdir(parents=True, exist_ok=True)
    figs = [figure_fuller(res), figure_reference(reference)]
    write_page(res, figs, args.runs)
    print(f"wrote {os.path.relpath(PAGE)} and {', '.join(figs)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
