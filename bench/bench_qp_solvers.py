"""QP back ends on the whole-body LQP: speed, equation-of-motion residual, agreement.

States come from one closed-loop run of the reference push (standing, right elbow 90°,
15 N along −y on grip_r, ramped in over 0.5 s), so the problem sequence varies slowly,
as in use. Each back end then solves the same sequence with warm start where it has one.
Printed: a Markdown table (median/p90 of the QP solve alone and of the whole
``LQPController.solve``, EoM residual, max |τ − τ_daqp|, bound violation before clipping).

    .venv/bin/python bench/bench_qp_solvers.py [--states 150]
"""
import argparse
import os
import sys
import time
import warnings

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))
from fatigue_dhm_ros.threads import single_threaded_blas  # noqa: E402

single_threaded_blas()   # as the nodes and the fatigue-dhm tools run (fatigue_dhm_ros/threads.py)

import numpy as np  # noqa: E402

from fatigue_dhm_ros.core.control import LQPController  # noqa: E402
from fatigue_dhm_ros.core.control.solvers import OsqpSolver  # noqa: E402
from fatigue_dhm_ros.core.model.human import build_human  # noqa: E402
from fatigue_dhm_ros.core.simulation.physics import Physics  # noqa: E402

PUSH = {"perturbations.names": ["push"], "perturbations.push.frame": "grip_r",
        "perturbations.push.force": [0.0, -15.0, 0.0], "perturbations.push.start": 0.2,
        "perturbations.push.ramp": 0.5}

BACKENDS = [
    ("daqp", "native", 1e-9),
    ("daqp", "qpsolvers", 1e-9),
    ("osqp", "native-nopolish", 1e-3),
    ("osqp", "native-nopolish", 1e-5),
    ("osqp", "native", 1e-3),
    ("osqp", "native", 1e-5),
    ("osqp", "native", 1e-7),
    ("osqp", "qpsolvers", 1e-5),
    ("proxqp", "qpsolvers", 1e-9),
    ("quadprog", "qpsolvers", 1e-9),
]


def record_states(human, q0, n):
    p = Physics.from_params(PUSH, human, q0)
    c = LQPController.from_params(PUSH, human, q0)
    states = []
    for _ in range(n):
        ext = list(zip(p.external_bodies, p.external_wrenches()))
        states.append((p.q.copy(), p.v.copy(), p.t, ext))
        p.step(c.solve(c.build(p.q, p.v, p.t, ext), human.effort_limit, human.effort_limit).tau)
    return states


def main():
    warnings.filterwarnings("ignore", module="qpsolvers")
    warnings.filterwarnings("ignore", category=PendingDeprecationWarning)
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--states", type=int, default=150)
    args = ap.parse_args()
    load = os.getloadavg()[0]
    human = build_human()
    q0 = human.standing_configuration({"elbow_flex_r": np.pi / 2})
    states = record_states(human, q0, args.states)
    # a fatigued bound that binds: half the adduction demand of the right shoulder
    pos = human.effort_limit.copy()
    neg = human.effort_limit.copy()
    pos[9] = 2.0            # arm_add_r (names.COORDINATES index 9), demand ≈ 4.3 N·m
    ref = None
    rows = []
    for solver, iface, tol in BACKENDS:
        flat = {**PUSH, "controller.solver": solver,
                "controller.solver_interface": iface.split("-")[0],
                "controller.solver_tolerance": tol}
        c = LQPController.from_params(flat, human, q0)
        if iface == "native-nopolish":
            c.solver_hard = OsqpSolver(c.qp_hard, tolerance=tol, polishing=False)
        qp_t, tot_t, res, viol, taus, relaxed = [], [], [], [], [], 0
        for q, v, t, ext in states:
            t0 = time.perf_counter()
            out = c.solve(c.build(q, v, t, ext), pos, neg)
            tot_t.append(time.perf_counter() - t0)
            qp_t.append(out.solve_time)
            res.append(out.eom_residual)
            viol.append(out.bound_violation)
            taus.append(out.tau)
            relaxed += out.relaxed
        taus = np.array(taus)
        if ref is None:
            ref = taus
        label = iface.replace("native-nopolish", "native, no polish")
        rows.append((f"{solver} ({label}, tol {tol:g})", np.median(qp_t) * 1e6,
                     np.percentile(qp_t, 90) * 1e6, np.median(tot_t) * 1e6, np.max(res),
                     np.abs(taus - ref).max(), np.max(viol), relaxed))
    print(f"load average at start: {load:.2f} (2 vCPU shared)")
    print(f"{len(states)} states of the reference push, n = {c.n} variables "
          f"(q̈ {c.nv}, corner forces {3 * c.nc}), {c.qp_hard.ne} equalities, "
          f"{c.qp_hard.mi} two-sided rows + {c.n} bounds; arm_add_r bound 2 N·m active\n")
    print("| back end | QP median µs | QP p90 µs | solve() median µs | max EoM residual | "
          "max abs(τ − τ_daqp) N·m | max bound violation N·m | relaxed |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r[0]} | {r[1]:.0f} | {r[2]:.0f} | {r[3]:.0f} | {r[4]:.1e} | {r[5]:.1e} | "
              f"{r[6]:.1e} | {r[7]} |")


if __name__ == "__main__":
    main()
