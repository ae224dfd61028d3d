"""Steps per second of the node graph, lock-step, against the in-process loop.

Runs a scenario (``--config``, default config/reference.yaml) for ``--duration`` sim seconds:

- ``loop``: core.loop.Loop in this process, no DDS, no bag (the numerical floor);
- ``simulate``: ``fatigue-dhm simulate`` (loop + encoding + bag writing);
- ``composed/<executor>``: ``fatigue-dhm launch --composed`` (6 nodes, one process, one executor);
- ``processes/<executor>``: ``fatigue-dhm launch`` (6 processes).

For the graph the rate is physics' own count (``done: N steps in W s``, from step 0 to
the last command, so discovery and start-up are excluded and reported apart as
"connect"). The machine is shared (see the load average). Every recorded bag is checked
with ``fatigue-dhm bag check --strict`` (docs/reference/contract.md). The CPU column sums user + system time of every
process of the mode (all threads, DDS included) from "graph connected" to "done", per
step: the graph's cost independent of waiting. Where cores × 1000 / (CPU ms per
step) is well above the measured rate, the lock-step chain is bound by latency (four
hops per step), not by the CPU.

A/B in one run: ``--against REV`` runs every graph mode also with the package as of git
revision REV (``git archive``, on PYTHONPATH), alternating the two ``--rounds`` times, so both
see the same load; the rows say which code ran ("now" or REV) and the last lines the median
ratio per mode.

    .venv/bin/python bench/bench_graph.py [--duration 3] [--modes loop simulate composed/events ...] [--config F]
                                          [--against REV --rounds 3]
"""
import argparse
import os
import random
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "config" / "reference.yaml"
MODES = ("loop", "simulate", "composed/events", "composed/single", "processes/events", "processes/single")
sys.path.insert(0, str(ROOT))
from revision import checkout  # noqa: E402 - bench/revision.py, beside this script

from fatigue_dhm_ros.threads import single_threaded_blas  # noqa: E402

single_threaded_blas()   # the loop mode runs here: as the nodes and the fatigue-dhm tools run


def run_loop(duration):
    from fatigue_dhm_ros.core.runtime.loop import Loop
    from fatigue_dhm_ros.core.runtime.scenario import Scenario

    loop = Loop(Scenario.from_file(CONFIG, {"sim.duration": duration}))
    t0, c0 = time.perf_counter(), time.process_time()
    n = sum(1 for _ in loop.run())
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    return n, wall, None, "-", {"loop": cpu}


def node_cpu(pid: int) -> dict[str, float]:
    """CPU s (user + system, all threads) of process ``pid`` and its live descendants, per
    process: a node process by its node name (``python -m fatigue_dhm_ros.nodes.<name>``),
    the others as "launcher"."""
    tick = os.sysconf("SC_CLK_TCK")
    out: dict[str, float] = {}
    todo = [pid]
    while todo:
        p = todo.pop()
        try:
            fields = Path(f"/proc/{p}/stat").read_text().rpartition(")")[2].split()
            argv = Path(f"/proc/{p}/cmdline").read_bytes().split(b"\0")
            node = next((a.decode().rsplit(".", 1)[1] for a in argv if a.startswith(b"fatigue_dhm_ros.nodes.")),
                        "launcher")
            out[node] = out.get(node, 0.0) + (int(fields[11]) + int(fields[12])) / tick
            for task in Path(f"/proc/{p}/task").iterdir():
                todo += [int(c) for c in (task / "children").read_text().split()]
        except (FileNotFoundError, ProcessLookupError):
            continue
    return out


def run_cli(argv, bag, marks=(), pythonpath=None):
    """Run a CLI command (with the package at ``pythonpath``, default this tree); returns (output,
    wall s, bag verdict, CPU s per process of the tree between the output lines containing
    ``marks[0]`` and ``marks[1]``, or None)."""
    env = dict(os.environ)
    env.setdefault("ROS_DOMAIN_ID", str(random.randint(150, 230)))
    if pythonpath is not None:
        env["PYTHONPATH"] = str(pythonpath)
    t0 = time.perf_counter()
    proc = subprocess.Popen([sys.executable, "-m", "fatigue_dhm_ros.cli", *argv], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, env=env)
    lines, cpu = [], {}
    for line in proc.stdout:
        lines.append(line)
        for mark in marks:
            if mark in line and mark not in cpu:
                cpu[mark] = node_cpu(proc.pid)
    code = proc.wait(timeout=3600)
    total = time.perf_counter() - t0
    out = "".join(lines)
    if code != 0:
        raise RuntimeError(f"{' '.join(argv)} failed ({code}):\n{out[-2000:]}")
    chk = subprocess.run([sys.executable, "-m", "fatigue_dhm_ros.cli", "bag", "check", str(bag), "--strict"],
                         capture_output=True, text=True)
    verdict = "holds" if chk.returncode == 0 else "BROKEN"
    stepping_cpu = None
    if len(cpu) == 2:
        a, b = cpu[marks[0]], cpu[marks[1]]
        stepping_cpu = {n: b[n] - a.get(n, 0.0) for n in b}
    return out, total, verdict, stepping_cpu


def run_mode(mode, duration, tmp, pythonpath=None):
    """(steps, stepping wall s, connect s or None, bag verdict, {process: CPU s while stepping} or None)."""
    bag = Path(tempfile.mkdtemp(dir=tmp)) / mode.replace("/", "_")
    if mode == "loop":
        return run_loop(duration)
    if mode == "simulate":
        out, total, verdict, _ = run_cli(["simulate", str(CONFIG), "--duration", str(duration), "--bag",
                                          str(bag), "--quiet"], bag, pythonpath=pythonpath)
        m = re.search(r"recorded (\d+) steps .* in ([\d.]+) s", out)
        return int(m.group(1)), float(m.group(2)), None, verdict, None
    kind, executor = mode.split("/")
    argv = ["launch", str(CONFIG), "--duration", str(duration), "--bag", str(bag), "--executor", executor]
    if kind == "composed":
        argv.append("--composed")
    out, total, verdict, cpu = run_cli(argv, bag, marks=("graph connected", "done: "), pythonpath=pythonpath)
    done = re.search(r"done: (\d+) steps in ([\d.]+) s", out)
    conn = re.search(r"graph connected after ([\d.]+) s", out)
    return int(done.group(1)), float(done.group(2)), float(conn.group(1)), verdict, cpu


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=5.0, help="sim seconds per mode")
    ap.add_argument("--modes", nargs="+", default=MODES, choices=MODES)
    ap.add_argument("--config", default=str(CONFIG),
                    help="scenario file (default config/reference.yaml), e.g. one with viz.enabled: false "
                         "to see what the viewer topics cost")
    ap.add_argument("--per-process", action="store_true",
                    help="also print the CPU ms per step of each node process (where the viewer work goes)")
    ap.add_argument("--against", metavar="REV", help="A/B: also run the modes with the package at git revision REV")
    ap.add_argument("--rounds", type=int, default=1, help="with --against: alternations of the two codes per mode")
    args = ap.parse_args()
    globals()["CONFIG"] = Path(args.config)   # the modes read the module's CONFIG
    print(f"{CONFIG.name}, {args.duration} sim s per mode, load average {os.getloadavg()[0]:.2f} "
          f"on {os.cpu_count()} cores (shared)\n")
    print("| mode | code | steps | stepping wall s | steps/s | x real time | CPU ms/step, all processes "
          "| connect s | bag contract |")
    print("|---|---|---|---|---|---|---|---|---|")
    rates: dict[tuple[str, str], list[float]] = {}
    cpus: dict[tuple[str, str], list[float]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        codes = [("now", None)]
        if args.against:
            codes.append((args.against, checkout(args.against, Path(tempfile.mkdtemp(dir=tmp)))))
        for mode in args.modes:
            ab = codes if mode != "loop" else codes[:1]
            for _ in range(args.rounds if len(ab) > 1 else 1):
                for label, pythonpath in ab:
                    n, wall, conn, verdict, cpu = run_mode(mode, args.duration, tmp, pythonpath)
                    rate = n / max(wall, 1e-9)
                    rates.setdefault((mode, label), []).append(rate)
                    if cpu is not None:
                        cpus.setdefault((mode, label), []).append(sum(cpu.values()) / n * 1e3)
                    dt = 0.01
                    cpu_ms = "-" if cpu is None else f"{sum(cpu.values()) / n * 1e3:.2f}"
                    print(f"| {mode} | {label} | {n} | {wall:.2f} | {rate:.0f} | {rate * dt:.2f} | {cpu_ms} | "
                          f"{'-' if conn is None else f'{conn:.2f}'} | {verdict} |", flush=True)
                    if args.per_process and cpu is not None and len(cpu) > 1:
                        print("|   CPU ms/step per process: " + ", ".join(
                            f"{name} {s / n * 1e3:.2f}" for name, s in sorted(cpu.items())) + " |", flush=True)
    if args.against:
        print()
        for mode in args.modes:
            if (mode, args.against) in rates:
                now, then = statistics.median(rates[mode, "now"]), statistics.median(rates[mode, args.against])
                line = (f"- {mode}: {now:.0f} steps/s now, {then:.0f} at {args.against} (medians of "
                        f"{len(rates[mode, 'now'])}): {now / then:.2f}x")
                if (mode, "now") in cpus:
                    c_now, c_then = statistics.median(cpus[mode, "now"]), statistics.median(cpus[mode, args.against])
                    line += f"; CPU {c_now:.2f} against {c_then:.2f} ms/step ({c_now / c_then - 1:+.0%})"
                print(line)
    print(f"\nload average at the end {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
