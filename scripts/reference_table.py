#!/usr/bin/env python3
"""The reference-experiment table of CHANGELOG.md, measured from recorded runs (issue #10).

    python scripts/reference_table.py BAG [BAG ...] [--json]

For each bag of a reference-type run (15 N push on grip_r, imposed 70 % MVC curve on
arm_add_r and arm_rot_r): the operator; Γ_max of arm_add_r and arm_rot_r in the direction
the push loads and the demand τ_des, both at t = 2 s (push at full value since 1.5 s); the
imposed-capacity floor R/(F+R)·Γ_max (= 1 − F/(F+R) of the sustained 70 % curve, shoulder
row); the measured onset of binding of each bound (core/analysis.binding_onsets, or
"never"); the applied lumbar_rotation / lumbar_bending torques in the first and last 30 s
after the push, the girdle (sc_elevation_r, sc_protraction_r) change, and the hand error.
Also the capacity, Γ_max and bound at the end. A closed-loop run (no imposed curve on a
coordinate, config/reference_closed_loop.yaml) has no computed onset ("never" in brackets).
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from fatigue_dhm_ros.core.analysis import indicators as an
from fatigue_dhm_ros.core.bagio.rundata import load_run
from fatigue_dhm_ros.core.model import fatigue

T_REF = 2.0
WINDOW = 30.0


def _operator(params: dict) -> str:
    if params.get("human.preset"):
        return str(params["human.preset"])
    sex, h, m = params.get("human.sex", "male"), params.get("human.stature", 1.75), params.get("human.mass", 75)
    return f"{sex} {h:g} m {m:g} kg"


def measure(bag: str) -> dict:
    run = load_run(bag)
    t = run.times
    k = int(np.argmin(np.abs(t - T_REF)))
    F, R, _ = fatigue.DEFAULT_GROUPS["shoulder"]
    F = float(run.params.get("fatigue.groups.shoulder.F", F))
    R = float(run.params.get("fatigue.groups.shoulder.R", R))
    floor_frac = R / (F + R)
    onsets = {(b["coordinate"], b["direction"]): b for b in an.binding_onsets(run)}
    load = float(run.params.get("fatigue.imposed.load", 0.7))
    imposed = [c for c in run.params.get("fatigue.imposed.coordinates", ["none"]) if c != "none"]
    curve = fatigue.simulate_curve(F, R, 15.0, load, float(t[-1]), 0.01)
    cap = an.capacity(run.fatigue_state)
    out = {"bag": bag, "operator": _operator(run.params), "t_end": float(t[-1]), "floor_fraction": floor_frac,
           "imposed": imposed}
    for c in ("arm_add_r", "arm_rot_r"):
        i = run.index(c)
        demand = float(run.tau_des[k, i])
        j = 0 if demand >= 0 else 1
        gmax = float(run.max_torque[k, i, j])
        b = onsets.get((c, ("positive", "negative")[j]))
        # computed onset: the imposed curve's capacity × Γ_max(2 s) below the demand at 2 s (closed
        # loop: none, the capacity follows the task's own load)
        below = np.nonzero(curve["capacity"] * gmax < abs(demand))[0] if c in imposed else []
        out[c] = {"direction": ("positive", "negative")[j], "gamma_max": gmax, "demand": demand,
                  "demand_fraction": abs(demand) / gmax, "floor": floor_frac * gmax,
                  "onset": None if b is None or b["onset_time"] is None else b["onset_time"],
                  "computed_onset": float(curve["t"][below[0]]) if len(below) else None,
                  "bound_fraction": 0.0 if b is None else b["fraction"],
                  "applied_end": float(run.tau_cmd[-1, i]), "demand_end": float(run.tau_des[-1, i]),
                  "capacity_end": float(cap[-1, i, j]), "gamma_max_end": float(run.max_torque[-1, i, j]),
                  "bound_end": float(run.fatigued_max_torque[-1, i, j])}
    early = (t >= T_REF) & (t < T_REF + WINDOW)
    late = t > t[-1] - WINDOW
    for c in ("lumbar_rotation", "lumbar_bending", "lumbar_extension", "sc_elevation_r", "sc_protraction_r"):
        i = run.index(c)
        out[c] = {"tau_early": float(run.tau_cmd[early, i].mean()), "tau_late": float(run.tau_cmd[late, i].mean()),
                  "q_early_deg": float(np.degrees(run.q[early, i].mean())),
                  "q_late_deg": float(np.degrees(run.q[late, i].mean()))}
    err = np.linalg.norm(run.task_errors[:, 0, :], axis=1)
    out["hand_error_mm"] = {"max_before_2s": float(err[t <= T_REF].max() * 1e3), "final": float(err[-1] * 1e3),
                            "max": float(err.max() * 1e3)}
    return out


def _when(x) -> str:
    return "never" if x is None else f"{x:.1f} s"


def markdown(rows: list[dict]) -> str:
    lines = ["| operator | Γ_max adduction N·m | demand N·m | floor N·m | binds from (computed) | "
             "Γ_max internal rotation N·m | demand N·m | floor N·m | binds from (computed) |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        a, o = r["arm_add_r"], r["arm_rot_r"]
        lines.append(f"| {r['operator']} | {a['gamma_max']:.1f} | {a['demand']:.2f} | {a['floor']:.2f} | "
                     f"{_when(a['onset'])} ({_when(a['computed_onset'])}) | {o['gamma_max']:.1f} | "
                     f"{o['demand']:.2f} | {o['floor']:.2f} | {_when(o['onset'])} ({_when(o['computed_onset'])}) |")
    return "\n".join(lines)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("bags", nargs="+")
    p.add_argument("--json", action="store_true")
    args = p.parse_args(argv)
    rows = [measure(b) for b in args.bags]
    print(json.dumps(rows, indent=1) if args.json else markdown(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
