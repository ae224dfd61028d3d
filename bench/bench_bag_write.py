"""What chunk size and compression (zstd, lz4) cost the bag writer (the recorder's per-message work).

Records a short run with ``fatigue-dhm simulate`` (or takes ``--bag``), then rewrites its
messages, in one process, with every (chunk size, compression) pair through
``core.bag.BagWriter`` and prints the writer's CPU time per step, the bag size per step
and, for each, how many steps a SIGKILL could lose at most (one unflushed chunk).

``--sqlite3``: instead, what the periodic commits of an sqlite3 bag cost (A/B in one process,
the settings alternating): the same messages written, paced at ``--rate`` steps/s as a
recorder receives them, with ``commit_seconds`` = inf (rosbags alone: one commit at close)
and the writer's 0.5 s; the wall and CPU time inside ``write`` per step, and the commits.
Then, unpaced, a commit after every message, for the cost of one commit.

    .venv/bin/python bench/bench_bag_write.py [--duration 10] [--repeat 3]
    .venv/bin/python bench/bench_bag_write.py --sqlite3 --duration 10 --rate 200 --repeat 3
"""
import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from fatigue_dhm_ros.core.bagio.bag import COMPRESSIONS, SQLITE3_COMMIT_SECONDS, BagWriter, open_bag

ROOT = Path(__file__).resolve().parents[1]


def rewrite(messages, path: Path, compression: str, chunk_bytes: int) -> float:
    t0 = time.process_time()
    with BagWriter(path, "mcap", {"bench": "1"}, compression=compression, chunk_bytes=chunk_bytes) as w:
        for topic, msgtype, t, raw in messages:
            w.write(topic, msgtype, t, raw)
    return time.process_time() - t0


def rewrite_sqlite3(messages, path: Path, commit_seconds: float, rate: float | None):
    """(wall s, CPU s) inside the writer (its writes and close), and its commits; with ``rate``,
    one step's messages (those up to each /clock) every 1/rate s."""
    wall = cpu = 0.0
    t_next = time.perf_counter()
    with BagWriter(path, "sqlite3", {"bench": "1"}, commit_seconds=commit_seconds) as w:
        for topic, msgtype, t, raw in messages:
            if rate and topic == "/clock":
                t_next += 1.0 / rate
                time.sleep(max(0.0, t_next - time.perf_counter()))
            w0, c0 = time.perf_counter(), time.process_time()
            w.write(topic, msgtype, t, raw)
            wall += time.perf_counter() - w0
            cpu += time.process_time() - c0
        w0, c0 = time.perf_counter(), time.process_time()
        w.close()
        wall += time.perf_counter() - w0
        cpu += time.process_time() - c0
    return wall, cpu, w.commits


def bench_sqlite3(messages, steps: int, tmp: str, rate: float, repeat: int) -> None:
    n = len(messages)
    print(f"paced at {rate:g} steps/s ({steps / rate:.1f} s per bag), best of {repeat}, settings alternating")
    print(f"{'commit every':>12} {'commits':>7} {'wall us/step':>12} {'CPU us/step':>11} {'wall us/msg':>11}")
    best: dict[float, tuple[float, float, int]] = {}
    for i in range(repeat):
        for commit in (float("inf"), SQLITE3_COMMIT_SECONDS):
            wall, cpu, commits = rewrite_sqlite3(messages, Path(tmp) / f"paced_{commit}_{i}", commit, rate)
            old = best.get(commit)
            best[commit] = (min(wall, old[0]), min(cpu, old[1]), commits) if old else (wall, cpu, commits)
    for commit, (wall, cpu, commits) in best.items():
        label = "close only" if commit == float("inf") else f"{commit:g} s"
        print(f"{label:>12} {commits:>7} {wall / steps * 1e6:>12.1f} {cpu / steps * 1e6:>11.1f} "
              f"{wall / n * 1e6:>11.2f}")
    (w_a, c_a, _), (w_b, c_b, k) = best[float("inf")], best[SQLITE3_COMMIT_SECONDS]
    print(f"periodic commits: {(w_b - w_a) / steps * 1e6:+.1f} us wall, {(c_b - c_a) / steps * 1e6:+.1f} us CPU "
          f"per step ({(w_b - w_a) / max(k, 1) * 1e3:.2f} ms wall per commit); the recorder's step budget at "
          f"{rate:g} steps/s is {1e6 / rate:.0f} us")
    few = messages[: min(n, 300)]
    per_commit = []
    for i in range(repeat):
        w_a, _, _ = rewrite_sqlite3(few, Path(tmp) / f"none_{i}", float("inf"), None)
        w_b, _, k = rewrite_sqlite3(few, Path(tmp) / f"each_{i}", 0.0, None)
        per_commit.append((w_b - w_a) / k)
    print(f"a commit after every message ({len(few)} messages): {min(per_commit) * 1e3:.3f} ms wall per commit "
          f"(best of {repeat})")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=10.0, help="sim s of the recorded run")
    ap.add_argument("--bag", default=None, help="rewrite this bag instead of recording one")
    ap.add_argument("--repeat", type=int, default=3, help="rewrites per setting (the fastest counts)")
    ap.add_argument("--sqlite3", action="store_true", help="the cost of the sqlite3 writer's periodic commits")
    ap.add_argument("--rate", type=float, default=200.0, help="--sqlite3: steps/s the writes are paced at")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        src = Path(args.bag) if args.bag else Path(tmp) / "src"
        if not args.bag:
            config = ROOT / "config" / "reference.yaml"
            subprocess.run([sys.executable, "-m", "fatigue_dhm_ros.cli", "simulate", str(config),
                            "--duration", str(args.duration), "--bag", str(src)],
                           check=True, env=dict(os.environ), stdout=subprocess.DEVNULL)
        with open_bag(src) as r:
            messages = list(r.raw_messages())
            steps = max(r.counts.values())
        print(f"{len(messages)} messages, {steps} steps, {len(messages) / steps:.0f} topics per step")
        if args.sqlite3:
            bench_sqlite3(messages, steps, tmp, args.rate, args.repeat)
            return 0
        print(f"{'compression':>11} {'chunk KiB':>9} {'CPU us/step':>11} {'KiB/step':>8} {'lost on kill <=':>15}")
        for compression in COMPRESSIONS:
            for chunk in (16 * 1024, 64 * 1024, 1024 * 1024):
                best, size = float("inf"), 0
                for i in range(args.repeat):
                    out = Path(tmp) / f"{compression}_{chunk}_{i}"
                    best = min(best, rewrite(messages, out, compression, chunk))
                    size = sum(p.stat().st_size for p in out.glob("*.mcap"))
                per_step = size / steps
                raw_per_step = sum(len(m[3]) for m in messages) / steps
                lost = chunk / raw_per_step
                print(f"{compression:>11} {chunk // 1024:>9} {best / steps * 1e6:>11.0f} {per_step / 1024:>8.2f} "
                      f"{lost:>10.0f} steps")
    return 0


if __name__ == "__main__":
    sys.exit(main())
