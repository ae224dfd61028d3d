"""Steps per second of the in-process loop (2 LQP solves + physics + strength + fatigue).

Two measurements on the reference scenario (config/reference.yaml: standing, right elbow
90°, 15 N push on the right hand, imposed fatigue of the right shoulder), or on the
scenario of ``--config`` (e.g. config/fuller_reaching.yaml, as it is: no push added):

1. ``core.loop.Loop`` as shipped (contract arrays between stages, StepData per step).
2. The same stages called directly, timed one by one (physics, dummy LQP, strength,
   fatigue, constrained LQP), so the budget per step is visible.

Both wall clock and process CPU time are printed: the machine is shared, and CPU time is
the better estimate of what one core delivers. Short runs by default.

    .venv/bin/python bench/bench_loop_core.py [--steps 300] [--solver daqp]
        [--substeps N (default: the physics default)] [--config config/fuller_reaching.yaml]

``--baseline DIR`` (a checkout of this repository at another commit, e.g. made with
``git worktree add /tmp/base HEAD~3``) compares against it in the same process: the two
loops run alternately in chunks of ``--chunk`` steps, so load changes of a shared host
hit both alike; per stage the median of the chunk means is printed for each and their
ratio. The baseline's package is imported under the name ``baseline_fdr`` (its
``core`` must use relative imports only, as this one does).
"""
import argparse
import atexit
import importlib
import os
import shutil
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))
from fatigue_dhm_ros.threads import single_threaded_blas  # noqa: E402

single_threaded_blas()   # as the nodes and the fatigue-dhm tools run (fatigue_dhm_ros/threads.py)

import numpy as np  # noqa: E402

from fatigue_dhm_ros.core.runtime.loop import Loop  # noqa: E402
from fatigue_dhm_ros.core.runtime.scenario import Scenario  # noqa: E402

ROOT = os.path.join(os.path.dirname(__file__), "..")


STAGES = ("physics.state", "dummy LQP", "strength", "fatigue", "constrained LQP",
          "physics.apply (step)")


def scenario(args, scenario_module=None, root=ROOT):
    """The benchmark's scenario, read from ``root`` (this tree or the baseline's)."""
    Sc = Scenario if scenario_module is None else scenario_module.Scenario
    over = {"controller.solver": args.solver, "sim.duration": 1e4}
    if args.substeps is not None:
        over["physics.substeps"] = args.substeps
    push = args.push and args.config is None
    if push:
        over.update({"perturbations.names": ["push"], "perturbations.push.frame": "grip_r",
                     "perturbations.push.force": [0.0, -15.0, 0.0],
                     "perturbations.push.start": 0.0, "perturbations.push.ramp": 0.5})
    flat = Sc.from_file(os.path.join(root, args.config or os.path.join("config", "reference.yaml"))).params
    flat = {k: v for k, v in flat.items() if not (push and k.startswith("perturbations."))}
    flat.update(over)
    return Sc.from_params(flat)


def staged_step(loop, args):
    """One step of ``loop`` with its stages called directly: (CPU s per stage, reused)."""
    t = [time.process_time()]
    k = loop.physics.step_index
    s = loop.physics.state()
    t.append(time.process_time())
    state = (k, s["q"], s["qd"], s["base"], s["external_wrench"])
    if hasattr(loop, "controller"):        # one step controller (#19)
        problem = loop.controller.build(*state)
        desired = loop.controller.nominal(problem)
    elif hasattr(loop.dummy, "build"):     # a baseline: one problem per state, two stages
        problem = loop.dummy.build(*state)
        desired = loop.dummy.solve(problem)
    else:                                  # a baseline before the problem value (#9)
        desired = loop.dummy.solve(*state)
    t.append(time.process_time())
    gamma = loop.strength(s["q"], s["qd"])
    t.append(time.process_time())
    _, fatigued = loop.fatigue(desired.tau, gamma)
    if args.binding:
        fatigued = fatigued.copy()
        fatigued[9, 0] = min(fatigued[9, 0], 2.0)      # arm_add_r, positive direction
    t.append(time.process_time())
    if hasattr(loop, "controller"):
        command = loop.controller.bounded(problem, fatigued)
    elif hasattr(loop.constrained, "build"):
        command = loop.constrained.solve(problem, fatigued)
    else:
        command = loop.constrained.solve(*state, fatigued)
    t.append(time.process_time())
    loop.physics.apply(command.tau)
    t.append(time.process_time())
    return np.diff(t), "reused" in command.status


def import_baseline(path):
    """(core.loop, core.scenario) of the checkout at ``path``, as package ``baseline_fdr``."""
    link_dir = tempfile.mkdtemp(prefix="bench_baseline_")
    atexit.register(shutil.rmtree, link_dir, True)      # the link only, not the checkout
    os.symlink(os.path.abspath(os.path.join(path, "fatigue_dhm_ros")),
               os.path.join(link_dir, "baseline_fdr"))
    sys.path.insert(0, link_dir)
    return (importlib.import_module("baseline_fdr.core.loop"),
            importlib.import_module("baseline_fdr.core.scenario"))


def run_single(args):
    print(f"load average at start: {os.getloadavg()[0]:.2f} (2 vCPU shared); "
          f"physics.substeps={Loop(scenario(args)).physics.physics.cfg.substeps}, "
          f"controller.solver={args.solver}, {args.steps} steps\n")

    # 1. the shipped loop
    loop = Loop(scenario(args))
    for _ in range(10):
        loop.step()
    w0, c0 = time.perf_counter(), time.process_time()
    for _ in range(args.steps):
        loop.step()
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    print(f"core.loop.Loop: {args.steps / wall:.0f} steps/s wall, {args.steps / cpu:.0f} steps/s "
          f"CPU ({wall / args.steps * 1e3:.2f} ms/step wall)\n")

    # 2. stage by stage
    loop = Loop(scenario(args))
    for _ in range(10):
        loop.step()
    parts = []
    reused = 0
    for _ in range(args.steps):
        dt, r = staged_step(loop, args)
        parts.append(dt)
        reused += r
    means = np.mean(parts, axis=0) * 1e3
    print("| stage | mean CPU ms/step |")
    print("|---|---|")
    for name, m in zip(STAGES, means):
        print(f"| {name} | {m:.3f} |")
    total = float(means.sum())
    print(f"| total | {total:.3f} ({1e3 / total:.0f} steps/s) |")
    print(f"\nconstrained LQP reused the dummy optimum (still optimal under the fatigued bounds) "
          f"in {reused}/{args.steps} steps")


def run_baseline(args):
    base_loop, base_scenario = import_baseline(args.baseline)
    chunks = max(1, args.steps // args.chunk)
    print(f"load average at start: {os.getloadavg()[0]:.2f} (2 vCPU shared); baseline "
          f"{args.baseline} vs this tree, {chunks} alternating chunks of {args.chunk} steps\n")

    def loops():
        return (base_loop.Loop(scenario(args, base_scenario, args.baseline)), Loop(scenario(args)))

    def median_chunks(run_chunk, pair):
        for lp in pair:
            for _ in range(10):
                lp.step()
        out = ([], [])
        for _ in range(chunks):
            for i, lp in enumerate(pair):
                out[i].append(run_chunk(lp))
        return [np.median(o, axis=0) * 1e3 for o in out]

    def shipped_chunk(lp):
        c0 = time.process_time()
        for _ in range(args.chunk):
            lp.step()
        return (time.process_time() - c0) / args.chunk

    def staged_chunk(lp):
        return np.mean([staged_step(lp, args)[0] for _ in range(args.chunk)], axis=0)

    base, this = median_chunks(shipped_chunk, loops())
    print(f"core.loop.Loop CPU ms/step (median of chunks): baseline {base:.3f}, this "
          f"{this:.3f} ({base / this:.2f}x; {1e3 / base:.0f} -> {1e3 / this:.0f} steps/s)\n")
    base, this = median_chunks(staged_chunk, loops())
    print("| stage | baseline CPU ms/step | this CPU ms/step | speed-up |")
    print("|---|---|---|---|")
    for name, b, t in zip(STAGES, base, this):
        print(f"| {name} | {b:.3f} | {t:.3f} | {b / t:.2f}x |")
    print(f"| total | {base.sum():.3f} | {this.sum():.3f} | {base.sum() / this.sum():.2f}x |")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--substeps", type=int, default=None,
                    help="physics.substeps (default: the scenario's, i.e. the physics default)")
    ap.add_argument("--solver", default="daqp")
    ap.add_argument("--binding", action="store_true",
                    help="stage-by-stage part: cap the fatigued arm_add_r bound at 2 N·m so the "
                         "constrained LQP must re-solve (demand ≈ 4.3 N·m)")
    ap.add_argument("--no-push", dest="push", action="store_false",
                    help="keep the scenario's own perturbations instead of the 15 N push")
    ap.add_argument("--config", metavar="FILE",
                    help="a scenario file relative to the repository root (and to --baseline's), "
                         "run as it is, e.g. config/fuller_reaching.yaml (default: the reference)")
    ap.add_argument("--baseline", metavar="DIR",
                    help="a checkout of this repository to compare with, chunk by chunk")
    ap.add_argument("--chunk", type=int, default=10,
                    help="--baseline: steps per chunk (default 10)")
    args = ap.parse_args()
    (run_baseline if args.baseline else run_single)(args)


if __name__ == "__main__":
    main()
