"""Throughput of ``fatigue-dhm study`` on a local Ray with 1 and with 2 workers.

The same study (N sampled operators × D s of the reference task, no noise, no bags) runs
once per worker count, each in a fresh Ray session and a fresh output directory, after
one warm-up run per worker (imports, first model build). Reported per mode: wall time of
the runs (Ray start-up excluded, shown apart), runs/s and sim steps/s, the sum of the runs'
own wall times (measured inside the workers), and Ray's overhead per run:

    1 worker:  overhead per run = (wall − Σ run wall) / runs
    W workers: overhead per run = (W · wall − Σ run wall) / runs   (idle worker time included)

and the projection of 100 operators × 10 min (60 000 steps each) from the measured
per-worker rate: on this machine with 2 workers (measured speed-up), and per added core
(one worker per free core; with the measured 2-worker efficiency as a bound).
Prints markdown (bench/run collects it into bench/RESULTS.md).
Targets (#12): 2 workers ≥ 1.7 × 1 worker; overhead per run < 5 % of the run.

    PYTHONPATH=$PWD .venv/bin/python bench/bench_study.py [--runs 8] [--duration 60] [--workers 1,2]

Defaults: 8 runs of 6000 steps per mode, so that a run lasts seconds even at a quiet host's
~1500 steps/s (Ray's per-run overhead is a fixed ~0.1 s) and the 8 runs split evenly over 2
workers; about 1.5-3.5 min in all on a quiet 2-core host (at 1500-500 steps/s, Ray start-ups
included). ``--workers 1 --runs 1 --duration 0.2``: a smoke run of the script, no comparison.
"""
import argparse
import os
import shutil
import tempfile
import time
from pathlib import Path

from fatigue_dhm_ros.threads import single_threaded_blas

single_threaded_blas()

STUDY = """/**:
  ros__parameters:
    study:
      name: {name}
      base: reference.yaml
      duration: {duration}
      population: {{source: sample, n: {n}, sex: both, seed: {seed}}}
"""


def one_mode(workers: int, runs: int, duration: float, tmp: Path) -> dict:
    import ray

    from fatigue_dhm_ros.study.runner import load_study
    from fatigue_dhm_ros.tools.study import run_study, start_ray

    t0 = time.perf_counter()
    start_ray(workers, logging_level="ERROR")
    init_s = time.perf_counter() - t0
    try:
        warm = tmp / f"warm{workers}.yaml"
        warm.write_text(STUDY.format(name="warm", duration=0.1, n=workers, seed=1000 + workers))
        run_study(load_study(warm), tmp / f"warm{workers}", workers, progress=False, plots=False)
        path = tmp / f"bench{workers}.yaml"
        path.write_text(STUDY.format(name="bench", duration=duration, n=runs, seed=1))
        study = load_study(path)
        t = time.perf_counter()
        summary = run_study(study, tmp / f"out{workers}", workers, progress=False, plots=False)
        wall = time.perf_counter() - t
    finally:
        ray.shutdown()
    rs = summary["runs"]
    assert all(r["status"] == "ok" for r in rs), [r["error"] for r in rs]
    run_wall = sum(r["wall_s"] for r in rs)
    steps = sum(r["steps"] for r in rs)
    return {"workers": workers, "init_s": init_s, "wall": wall, "run_wall": run_wall, "steps": steps,
            "runs": len(rs), "overhead": (workers * wall - run_wall) / len(rs),
            "mean_run": run_wall / len(rs), "per_worker_rate": steps / run_wall}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=8)
    ap.add_argument("--duration", type=float, default=60.0, help="sim s per run")
    ap.add_argument("--workers", default="1,2", help="comma-separated worker counts, one mode each (default 1,2)")
    args = ap.parse_args()
    counts = [int(w) for w in args.workers.split(",")]
    load = os.getloadavg()[0]
    tmp = Path(tempfile.mkdtemp(prefix="bench_study_"))
    try:
        modes = [one_mode(w, args.runs, args.duration, tmp) for w in counts]
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print(f"{args.runs} sampled operators × {args.duration:g} s of the reference task per mode, load average "
          f"{load:.2f} at start on {os.cpu_count()} cores (shared with other tenants: figures are "
          "inflated and swing between runs)\n")
    print("| workers | Ray start s | wall s | runs/s | sim steps/s | Σ run wall s | run steps/s per worker "
          "| Ray overhead per run s | overhead % of a run |")
    print("|---|---|---|---|---|---|---|---|---|")
    for m in modes:
        print(f"| {m['workers']} | {m['init_s']:.1f} | {m['wall']:.2f} | {m['runs'] / m['wall']:.3f} | "
              f"{m['steps'] / m['wall']:.0f} | {m['run_wall']:.2f} | {m['per_worker_rate']:.0f} | "
              f"{m['overhead']:.3f} | {100 * m['overhead'] / m['mean_run']:.1f} |")
    by = {m["workers"]: m for m in modes}
    if 1 not in by:
        return
    one = by[1]
    speedup, efficiency = 1.0, 1.0
    if 2 in by:
        speedup = one["wall"] / by[2]["wall"]
        efficiency = speedup / 2
        print(f"\n- 2 workers / 1 worker throughput: {speedup:.2f}× (target ≥ 1.7×; parallel efficiency "
              f"{100 * efficiency:.0f} %)")
    print(f"- Ray overhead per run, 1 worker: {100 * one['overhead'] / one['mean_run']:.1f} % of the run "
          f"(target < 5 %)")
    steps_10min = 60_000
    run_s = steps_10min / one["per_worker_rate"] + max(one["overhead"], 0.0)
    total_1 = 100 * run_s
    print(f"- projection, 100 operators × 10 min (60 000 steps each) at the measured "
          f"{one['per_worker_rate']:.0f} steps/s per worker: one run ≈ {run_s / 60:.1f} min; "
          f"1 worker {total_1 / 3600:.2f} h; this machine, 2 workers at the measured speed-up "
          f"{total_1 / speedup / 3600:.2f} h")
    cores = (2, 4, 8, 16, 32)
    ideal = ", ".join(f"{c} cores {total_1 / c / 3600:.2f} h" for c in cores)
    print(f"- per added core (one worker per free core at the measured per-worker rate, overhead "
          f"included): {run_s * 100 / 3600:.2f} core-hours in all, i.e. {ideal}; at the 2-worker "
          f"efficiency measured here ({100 * efficiency:.0f} %) divide by {efficiency:.2f}")

if __name__ == "__main__":
    main()
