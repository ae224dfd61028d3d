"""The constrained controller's limit cycle when a shoulder bound binds (docs/limits.md).

    .venv/bin/python bench/limit_cycle.py [VARIANT ...] [--duration S] [--json]

Each variant is config/reference.yaml (the 1.75 m, 75 kg man, 15 N push, imposed 70 % MVC
curve on arm_add_r and arm_rot_r) with the shoulder's 3CC rates F and R both ×10: the
capacity floor R/(F+R) is the same 8.45 %, reached 10× sooner, so the internal-rotation
bound binds from 20.4 s instead of 200 s and a 40 s run shows the settled behaviour. Then
the parameter overrides of the variant. Printed per variant, over the last 10 s: the
peak-to-peak of arm_add_r, arm_rot_r and sc_elevation_r (deg), the period of the arm_add_r
swing, the share of samples at which each bound binds, the largest hand-task error, and
while the internal-rotation bound binds: its deficit τ_des − τ_cmd and the change the
constrained solution makes to the other torques (|τ_cmd − τ_des| of arm_add_r,
sc_elevation_r, lumbar_bending), mean and max.

In-process loop (core/runtime/loop.py), no bag; about 15 s CPU per variant.
"""
import argparse
import json
import sys

import numpy as np

from fatigue_dhm_ros.core.model import names
from fatigue_dhm_ros.core.runtime.loop import Loop
from fatigue_dhm_ros.core.runtime.scenario import Scenario

FAST = {"fatigue.groups.shoulder.F": 0.1820, "fatigue.groups.shoulder.R": 0.0168}   # shoulder row × 10
VARIANTS = {
    "ir_only": {},                                               # only the internal-rotation bound binds
    "both": {"strength.scale_of.arm_add_r": 0.6},                # adduction binds too
    "no_velocity": {"strength.velocity_dependence": False},
    "dt_5ms": {"sim.dt": 0.005},
    "girdle_held": {"controller.tasks.posture.weight_of.sc_elevation_r": 1000.0,
                    "controller.tasks.posture.weight_of.sc_protraction_r": 1000.0},
    "hand_kd_40": {"controller.tasks.hand_r.kd": 40.0},
    "hand_kp_25": {"controller.tasks.hand_r.kp": 25.0, "controller.tasks.hand_r.kd": 10.0},
    "posture_w_1": {"controller.tasks.posture.weight": 1.0},
    "torque_w_0.1": {"controller.tasks.torque.weight": 0.1},
    "joint_damping_0.1": {"physics.joint_damping": 0.1},
    "ir_half": {"strength.scale_of.arm_rot_r": 0.5},             # deep below the demand
    "yield_1s": {"controller.tasks.posture.yield_time": 1.0},    # the fix (core/control/posture_yield.py)
    "yield_1s_both": {"controller.tasks.posture.yield_time": 1.0, "strength.scale_of.arm_add_r": 0.6},
    # posture adaptation (core/control/posture_adaptation.py), its time constant scaled with the rates (60 s / 10)
    "adaptive": {"controller.adaptation.model": "static_effort", "controller.adaptation.time_constant": 6.0},
    "adaptive_both": {"controller.adaptation.model": "static_effort", "controller.adaptation.time_constant": 6.0,
                      "strength.scale_of.arm_add_r": 0.6},
}
WATCH = ("arm_add_r", "arm_rot_r", "sc_elevation_r", "lumbar_bending")


def run(overrides: dict, duration: float) -> dict:
    sc = Scenario.from_file("config/reference.yaml", {**FAST, "sim.duration": duration, **overrides})
    idx = [names.COORDINATES.index(c) for c in WATCH]
    t, q, des, cmd, fmax, err = [], [], [], [], [], []
    for d in Loop(sc).run():
        t.append(d.time)
        q.append(d.q[idx])
        des.append(d.tau_des[idx])
        cmd.append(d.tau_cmd[idx])
        fmax.append(d.fatigued_max_torque[idx])
        err.append(np.linalg.norm(d.task_errors[0]))
    t, q, des, cmd, fmax, err = map(np.asarray, (t, q, des, cmd, fmax, err))
    late = t >= t[-1] - 10.0
    bound = (np.abs(cmd - fmax[:, :, 0]) < 1e-6) | (np.abs(cmd + fmax[:, :, 1]) < 1e-6)   # (n, 4)
    swing = q[late, 0] - q[late, 0].mean()
    up = np.nonzero((swing[:-1] < 0) & (swing[1:] >= 0))[0]
    ir = late & bound[:, 1]
    out = {
        "p2p_deg": {c: float(np.degrees(np.ptp(q[late, i]))) for i, c in enumerate(WATCH[:3])},
        "period_s": float(np.diff(t[late][up]).mean()) if len(up) > 1 else None,
        "binds_share": {"arm_add_r": float(bound[late, 0].mean()), "arm_rot_r": float(bound[late, 1].mean())},
        "hand_error_max_mm": float(1000 * err[late].max()),
    }
    if ir.any():
        dev = np.abs(cmd[ir] - des[ir])
        out["while_ir_binds"] = {"ir_deficit": [float(np.mean(des[ir, 1] - cmd[ir, 1])),
                                                float(np.max(des[ir, 1] - cmd[ir, 1]))],
                                 **{c: [float(dev[:, i].mean()), float(dev[:, i].max())]
                                    for i, c in enumerate(WATCH) if i != 1}}
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("variants", nargs="*", default=list(VARIANTS), help=f"any of {', '.join(VARIANTS)}")
    ap.add_argument("--duration", type=float, default=40.0)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    unknown = [v for v in args.variants if v not in VARIANTS]
    if unknown:
        ap.error(f"unknown variant(s) {unknown}; choose from {list(VARIANTS)}")
    results = {}
    for v in args.variants:
        results[v] = r = run(VARIANTS[v], args.duration)
        if not args.json:
            p, w = r["p2p_deg"], r.get("while_ir_binds", {})
            period = "-" if r["period_s"] is None else f"{r['period_s']:.2f} s"
            print(f"{v:18s} p2p add {p['arm_add_r']:5.2f}° rot {p['arm_rot_r']:5.2f}° sc_elev "
                  f"{p['sc_elevation_r']:5.2f}°  period {period}  binds add {r['binds_share']['arm_add_r']:.2f} "
                  f"rot {r['binds_share']['arm_rot_r']:.2f}  hand ≤ {r['hand_error_max_mm']:.1f} mm  "
                  + "  ".join(f"{k} {a:.2f}/{b:.2f}" for k, (a, b) in w.items()), flush=True)
    if args.json:
        json.dump(results, sys.stdout, indent=1)
        print()
    return 0


if __name__ == "__main__":
    sys.exit(main())
