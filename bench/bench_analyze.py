"""Reading a recorded run at disk speed: ``analyze`` of a 60 000-step bag and its parts.

Makes the bag with ``fatigue-dhm simulate config/reference.yaml --duration 600`` (or takes
``--bag``), then measures, in this process (CPU s: the machine is shared, see the load):

- reading the bytes: rosbags' time-ordered iteration (``BagReader.raw_messages``) against the
  chunk reader (``BagReader.raw_by_topic``);
- decoding: rosbags' deserializer + the per-message validating decoders (what ``load_run`` did,
  timed on the first ``--sample`` messages per topic) against ``messages.decode_columns``
  (every message), in messages/s and MB/s of CDR;
- ``load_run`` and the whole ``fatigue-dhm analyze`` (a subprocess: wall and CPU s), and with
  ``--against REV`` the same ``analyze`` of the package as of git revision REV, interleaved.

    .venv/bin/python bench/bench_analyze.py [--bag DIR] [--against REV] [--sample 5000]
"""
import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from revision import checkout  # noqa: E402 - bench/revision.py, beside this script

from fatigue_dhm_ros.threads import single_threaded_blas  # noqa: E402

single_threaded_blas()

from fatigue_dhm_ros import messages  # noqa: E402
from fatigue_dhm_ros.core.bagio import bag as bagmod  # noqa: E402
from fatigue_dhm_ros.core.bagio.rundata import TOPIC_FIELDS, load_run  # noqa: E402
from fatigue_dhm_ros.core.model import names  # noqa: E402
from fatigue_dhm_ros.messages.types import typestore  # noqa: E402


def cpu(fn):
    t0 = time.process_time()
    out = fn()
    return out, time.process_time() - t0


def make_bag(path: Path) -> None:
    print(f"making a 600 s bag: fatigue-dhm simulate config/reference.yaml --duration 600 --bag {path}", flush=True)
    subprocess.run([sys.executable, "-m", "fatigue_dhm_ros.cli", "simulate", str(ROOT / "config" / "reference.yaml"),
                    "--duration", "600", "--bag", str(path), "--quiet"], check=True, cwd=ROOT)


def per_message(topic, raws):
    """The loader before decode_columns: rosbags' deserializer and the validating decoders."""
    ts = typestore()
    msgtype = messages.SPECS[topic].msgtype
    for raw in raws:
        msg = ts.deserialize_cdr(raw, msgtype)
        if messages.SPECS[topic].labels is not None:
            messages.decode_array(topic, msg)
        else:
            messages.decode_joint_state(topic, msg, names.COORDINATES, messages.required_fields(topic))


def analyze_cli(bag: Path, pythonpath: Path | None) -> tuple[float, float]:
    """(wall s, CPU s of the child) of ``fatigue-dhm analyze BAG`` with the package at ``pythonpath``."""
    env = dict(os.environ)
    if pythonpath is not None:
        env["PYTHONPATH"] = str(pythonpath)
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    with tempfile.TemporaryDirectory() as out:
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "fatigue_dhm_ros.cli", "analyze", str(bag), "--out", out],
                       check=True, capture_output=True, env=env, cwd=tempfile.gettempdir())
        wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bag", help="a recorded run (default: simulate 600 s of config/reference.yaml)")
    ap.add_argument("--against", metavar="REV", help="also time analyze of the package at this git revision")
    ap.add_argument("--sample", type=int, default=5000, help="messages per topic of the per-message decoder")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        bag = Path(args.bag) if args.bag else Path(tmp) / "run600"
        if not args.bag:
            make_bag(bag)
        print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores (shared); CPU s of this process "
              f"unless marked wall\n")
        topics = list(TOPIC_FIELDS)
        with bagmod.open_bag(bag) as reader:
            n_all = sum(reader.counts[t] for t in topics)
            _, t_iter = cpu(lambda: sum(1 for _ in reader.raw_messages(set(topics))))
            raws, t_chunks = cpu(lambda: reader.raw_by_topic(topics))
        steps = len(raws[messages.JOINT_STATES])
        mb = sum(len(r) for rs in raws.values() for r in rs) / 1e6
        print(f"{steps} steps, {n_all} messages of {len(topics)} topics, {mb:.0f} MB of CDR\n")
        print("| part | before | now | speed-up |\n|---|---|---|---|")
        print(f"| read the bytes (all topics) | {t_iter:.2f} s (rosbags iteration) | {t_chunks:.2f} s (chunk reader) "
              f"| {t_iter / t_chunks:.1f}x |")
        sample = {t: r[:args.sample] for t, r in raws.items()}
        n_sample = sum(len(r) for r in sample.values())
        _, t_old = cpu(lambda: [per_message(t, r) for t, r in sample.items()])
        _, t_new = cpu(lambda: [messages.decode_columns(t, r) for t, r in raws.items()])
        old_rate, new_rate = n_sample / t_old, n_all / t_new
        print(f"| decode + validate | {1e6 / old_rate:.1f} µs/message ({old_rate:.0f} messages/s; "
              f"{n_all / old_rate:.1f} s for the bag) | {1e6 / new_rate:.2f} µs/message ({new_rate:.0f} messages/s, "
              f"{mb / t_new:.0f} MB/s; {t_new:.2f} s) | {new_rate / old_rate:.0f}x |")
        run, t_load = cpu(lambda: load_run(bag))
        print(f"| load_run | {t_iter + n_all / old_rate:.1f} s (estimated: iteration + decoding) | {t_load:.2f} s | "
              f"{(t_iter + n_all / old_rate) / t_load:.0f}x |")
        print()
        rows = [("now", None)]
        if args.against:
            rows.append((args.against, checkout(args.against, Path(tmp))))
        print("| analyze of the bag | wall s | CPU s |\n|---|---|---|")
        for label, pythonpath in rows:
            wall, cpu_s = analyze_cli(bag, pythonpath)
            print(f"| {label} | {wall:.1f} | {cpu_s:.1f} |", flush=True)
        print(f"\nload average at the end {os.getloadavg()[0]:.2f}; {len(run)} steps loaded")


if __name__ == "__main__":
    main()
