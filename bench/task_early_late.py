"""Early vs late cycles of a long task bag (the measured task runs of CHANGELOG.md), reading only
the windows needed: cycles 1..N against the last N complete cycles (default N = 10): mean
angles, humerothoracic elevation, CoM, moment and angle ranges per cycle, the misses at
the end of each target phase, the lowest capacities at the end and the late binding.

    .venv/bin/python bench/task_early_late.py BAG [N] > numbers.json

``fatigue-dhm analyze BAG`` computes the per-cycle indicators over the whole bag; this
reader exists because a 20 min bag takes long to analyse on a loaded machine.
"""
import json
import sys

import numpy as np
import pinocchio as pin

from fatigue_dhm_ros import messages
from fatigue_dhm_ros.core.analysis.indicators import human_from_params, pinocchio_configuration
from fatigue_dhm_ros.core.bagio.bag import open_bag, params_from_metadata
from fatigue_dhm_ros.core.control import ControllerConfig
from fatigue_dhm_ros.core.model import names
from fatigue_dhm_ros.core.runtime.config_tree import task_run_config

TOPICS = {messages.JOINT_STATES: "js", messages.BASE_STATE: "base", messages.TORQUE_COMMAND: "tau",
          messages.DESIRED_TORQUE: "tau_des", messages.FATIGUE_STATE: "fs", messages.TASK_ERRORS: "err",
          messages.FATIGUED_MAX_TORQUE: "fmax", messages.MAX_TORQUE: "gmax"}
ANGLES = ("sc_elevation_r", "sc_protraction_r", "arm_flex_r", "arm_add_r", "arm_rot_r", "elbow_flex_r",
          "wrist_flex_r", "lumbar_extension", "lumbar_bending", "lumbar_rotation", "sc_elevation_l", "arm_add_l")
RANGES = ("arm_flex_r", "arm_add_r", "sc_elevation_r", "elbow_flex_r", "lumbar_bending", "lumbar_extension",
          "lumbar_rotation", "ankle_angle_r", "ankle_angle_l", "hip_flexion_r")


def read_window(bag, dt, s0, s1):
    """Arrays of the complete steps s0 <= k < s1."""
    conns = [c for c in bag._reader.connections if c.topic in TOPICS]
    rows = {}
    start, stop = int(round(s0 * dt * 1e9)), int(round(s1 * dt * 1e9))
    for conn, t, raw in bag._reader.messages(connections=conns, start=start, stop=stop):
        rows.setdefault(round(t * 1e-9 / dt), {})[TOPICS[conn.topic]] = messages.decode_cdr(conn.topic, raw)
    ks = sorted(k for k, r in rows.items() if len(r) == len(TOPICS))
    out = {"k": np.array(ks), "q": np.array([rows[k]["js"].position for k in ks])}
    for key in ("base", "fs", "err", "fmax", "gmax"):
        out[key] = np.array([rows[k][key].array for k in ks])
    for key in ("tau", "tau_des"):
        out[key] = np.array([rows[k][key].effort for k in ks])
    return out


def kinematics(human, w):
    """CoM (T, 3) and humerothoracic elevation of the right arm (T,) deg."""
    model = human.model
    data = model.createData()
    gh, el, th = model.getJointId("arm_flex_r"), model.getJointId("elbow_flex_r"), model.getFrameId("thorax")
    com, elev = [], []
    for q36, base in zip(w["q"], w["base"]):
        qp = pinocchio_configuration(human, q36, base)
        pin.framesForwardKinematics(model, data, qp)
        u = data.oMi[el].translation - data.oMi[gh].translation
        elev.append(np.degrees(np.arccos(u @ -data.oMf[th].rotation[:, 2] / np.linalg.norm(u))))
        com.append(pin.centerOfMass(model, data, qp, False))
    return np.array(com), np.array(elev)


def per_cycle(w, cycle_steps, cycles, f):
    return float(np.mean([f(np.flatnonzero(w["k"] // cycle_steps == c)) for c in cycles]))


def main():
    path, n = sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else 10
    with open_bag(path) as bag:
        params = params_from_metadata(bag.metadata)
        spec, human = task_run_config(params).task, human_from_params(params)
        dt, cs = spec.dt, spec.cycle_steps
        last = round(bag.end_ns * 1e-9 / dt)
        complete = (last + 1) // cs
        sets = {"early": list(range(1, 1 + n)), "late": list(range(complete - n, complete))}
        win = {lab: read_window(bag, dt, c[0] * cs, (c[-1] + 1) * cs) for lab, c in sets.items()}
        tasks = list(bag.metadata["task"])
    for w in win.values():
        w["com"], w["elev"] = kinematics(human, w)
    ci = names.COORDINATES.index
    values = {}

    def put(key, f, scale=1.0):
        e, la = (f(win[lab], sets[lab]) * scale for lab in ("early", "late"))
        values[key] = {"early": round(e, 3), "late": round(la, 3), "diff": round(la - e, 3)}

    for c in ANGLES:
        put(f"{c} mean deg", lambda w, _, c=c: float(np.degrees(w["q"][:, ci(c)].mean())))
    put("humeral elevation r mean deg", lambda w, _: float(w["elev"].mean()))
    put("humeral elevation r peak per cycle deg", lambda w, cyc: per_cycle(w, cs, cyc, lambda i: w["elev"][i].max()))
    for a, ax in enumerate("xyz"):
        put(f"CoM {ax} mean mm", lambda w, _, a=a: float(w["com"][:, a].mean()), 1000.0)
    for c in RANGES:
        j = ci(c)
        put(f"{c} moment range per cycle Nm",
            lambda w, cyc, j=j: per_cycle(w, cs, cyc, lambda i: np.ptp(w["tau"][i, j])))
        put(f"{c} angle range per cycle deg",
            lambda w, cyc, j=j: per_cycle(w, cs, cyc, lambda i: np.degrees(np.ptp(w["q"][i, j]))))
    for pos, j in enumerate(spec.cycle):
        for target in spec.phases[j].targets:
            ti = tasks.index(target.task)

            def miss(w, cyc, pos=pos, ti=ti):
                ends = [spec.phase_bounds(c, pos)[1] - 1 for c in cyc]
                return float(np.mean([np.linalg.norm(w["err"][np.flatnonzero(w["k"] == k)[0], ti]) for k in ends]))
            put(f"miss {spec.phases[j].name}.{target.task} mm", miss, 1000.0)
    late = win["late"]
    cap = 1.0 - late["fs"][-1, :, :, 2]
    bound = np.where(late["tau"] >= 0, late["fmax"][..., 0], late["fmax"][..., 1])
    binding = (np.abs(late["tau"]) >= 0.99 * bound) & (np.abs(late["tau_des"]) > np.abs(late["tau"]) + 1e-6)
    frac = binding.mean(axis=0)
    # relative load of each unit (coordinate, direction) in the early cycles: the share of
    # its unfatigued strength the command uses, mean over the samples (0 when it pulls the
    # other way); with one 3CC row for the shoulder, the unit with the highest load drains first
    early = win["early"]
    tau_e = early["tau"][..., None] * np.array([1.0, -1.0])
    rel = (np.maximum(tau_e, 0.0) / early["gmax"]).mean(axis=0)
    top = np.dstack(np.unravel_index(np.argsort(-rel, axis=None)[:8], rel.shape))[0]
    print(json.dumps({
        "bag": path, "last_step": last, "t_end_s": last * dt, "complete_cycles": complete,
        "early_cycles": sets["early"][::n - 1], "late_cycles": sets["late"][::n - 1],
        "frame_tasks": list(ControllerConfig.from_params(params).frame_tasks),
        "lowest_capacity_at_end": {names.COORDINATES[i]: cap[i].round(3).tolist()
                                   for i in np.argsort(cap.min(axis=1))[:8]},
        "early_relative_load": {f"{names.COORDINATES[i]}{'+-'[j]}": round(float(rel[i, j]), 3) for i, j in top},
        "late_binding_fraction": {names.COORDINATES[i]: round(float(frac[i]), 3)
                                  for i in np.argsort(-frac)[:6] if frac[i] > 0},
        "values": values}, indent=1))


if __name__ == "__main__":
    main()
