"""Steps per second of the in-process loop on the reaching task (config/fuller_reaching.yaml)
against the reference scenario, A/B in one process (the machine is shared: only the ratio
of two interleaved measurements is robust to the other tenants' load).

Each scenario runs ``--chunks`` chunks of ``--steps`` steps, alternating, after one
warm-up chunk each; wall and CPU time per chunk; the reported rate is the median chunk.
Target (issue #11): the loop on the reaching task ≥ 1000 steps/s on an idle machine.
The graph on the reaching task: ``bench/bench_graph.py --config config/fuller_reaching.yaml``.

    .venv/bin/python bench/bench_task.py [--steps 300] [--chunks 3]
"""
import argparse
import os
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from fatigue_dhm_ros.threads import single_threaded_blas  # noqa: E402

single_threaded_blas()

SCENARIOS = {"reaching task": ROOT / "config" / "fuller_reaching.yaml", "reference": ROOT / "config" / "reference.yaml"}


def main():
    from fatigue_dhm_ros.core.runtime.loop import Loop
    from fatigue_dhm_ros.core.runtime.scenario import Scenario

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--chunks", type=int, default=3)
    args = ap.parse_args()
    loops = {name: Loop(Scenario.from_file(path, {"sim.duration": 1e4})) for name, path in SCENARIOS.items()}
    runs = {name: iter(loop.run()) for name, loop in loops.items()}
    wall = {n: [] for n in loops}
    cpu = {n: [] for n in loops}
    print(f"load average at start: {os.getloadavg()[0]:.2f} ({os.cpu_count()} vCPU shared); "
          f"{args.chunks} chunks of {args.steps} steps per scenario, interleaved\n")
    for chunk in range(args.chunks + 1):
        for name, it in runs.items():
            t0, c0 = time.perf_counter(), time.process_time()
            for _ in range(args.steps):
                next(it)
            if chunk:                      # chunk 0 warms up
                wall[name].append(time.perf_counter() - t0)
                cpu[name].append(time.process_time() - c0)
    print("| scenario | steps/s wall (median chunk) | steps/s CPU | ms CPU per step |")
    print("|---|---|---|---|")
    for name in loops:
        w, c = statistics.median(wall[name]), statistics.median(cpu[name])
        print(f"| {name} | {args.steps / w:.0f} | {args.steps / c:.0f} | {c / args.steps * 1e3:.2f} |")
    ratio = statistics.median(cpu["reference"]) / statistics.median(cpu["reaching task"])
    print(f"\nreaching task / reference CPU rate: {ratio:.2f}")


if __name__ == "__main__":
    main()
