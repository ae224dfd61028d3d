"""``fatigue-dhm bag info BAG``, ``fatigue-dhm bag check BAG`` and ``fatigue-dhm bag recover BAG``.

    fatigue-dhm bag info bags/reference            # what `ros2 bag info` prints, QoS and custom metadata too
    fatigue-dhm bag check bags/reference --strict  # the topic and bag contract (docs/reference/contract.md)
    fatigue-dhm bag recover bags/killed            # -> bags/killed_recovered, finalised
    fatigue-dhm analyze bags/killed_recovered --out out/killed
"""

from __future__ import annotations

import json

from ..core.bagio.check import check_bag


def register(sub) -> None:
    p = sub.add_parser("bag", help="inspect a bag, or rebuild one whose recording was not finalised",
                       description="Bag tools without rosbag2: 'info' prints what `ros2 bag info` does; "
                                   "'check' checks a bag against the topic and bag contract; "
                                   "'recover' rebuilds a killed recording's bag from every complete message "
                                   "in it (like `mcap recover` / `ros2 bag reindex`): an mcap cut short, "
                                   "or the committed messages of an sqlite3 .db3.")
    cmds = p.add_subparsers(dest="bag_command", metavar="ACTION")
    cmds.required = True
    info = cmds.add_parser("info", help="storage, duration, start/end, topics with counts, types and QoS, "
                                        "custom metadata")
    info.add_argument("bag", help="rosbag2 directory, or a single .mcap file")
    info.add_argument("--full", action="store_true", help="print multi-line custom metadata in full")
    info.set_defaults(func=run_info, command_name="bag info")
    chk = cmds.add_parser("check", help="check a bag against the topic and bag contract (docs/reference/contract.md): "
                                        "exit 0 holds, 1 broken (each violation listed), 2 unreadable",
                          description="Check a recorded bag against the contract: every topic with its type, "
                                      "labels, sizes, strides, the 2-value stamp header, finite values, maxima >= 0, "
                                      "compartments summing to 1, stamps on the dt grid, no step twice, and the "
                                      "custom metadata. Exit 0: the contract holds; 1: violations (listed); "
                                      "2: the bag cannot be read.")
    chk.add_argument("bag", help="rosbag2 directory, or a single .mcap file")
    chk.add_argument("--strict", action="store_true",
                     help="also one message per topic per physics step (steps 0 .. N-1) and the run's custom metadata")
    chk.add_argument("--namespace", default=None, metavar="NS",
                     help="namespace the run's topics live under (/NS/..., /clock as /NS/clock); "
                          "default: the bag's 'namespace' metadata, else dhm")
    chk.add_argument("--json", action="store_true", help="print the verdict as one JSON object")
    chk.set_defaults(func=run_check, command_name="bag check")
    rec = cmds.add_parser("recover", help="rebuild an unfinalised bag (an mcap without footer, a killed sqlite3 "
                                              "recording, or no metadata.yaml)")
    rec.add_argument("bag", help="the damaged bag directory (or its .mcap/.db3 file); left untouched. A finalised "
                                 "mcap with damaged chunks (CRC mismatch) is copied without them")
    rec.add_argument("-o", "--output", default=None, help="bag directory to create (default: BAG_recovered)")
    rec.set_defaults(func=run_recover, command_name="bag recover")


def run_info(args) -> int:
    from ..core.bagio.info import bag_info, format_info

    print(format_info(bag_info(args.bag), full=args.full))
    return 0


def run_check(args) -> int:
    result = check_bag(args.bag, strict=args.strict, namespace=args.namespace)
    print(json.dumps(result.as_dict(), indent=1) if args.json else result.text())
    return 0 if result.ok else 1


def run_recover(args) -> int:
    from ..core.bagio.recover import recover_bag

    rec = recover_bag(args.bag, args.output)
    if rec.finalised:
        state = (f"finalised, {len(rec.skipped)} damaged chunks" if rec.skipped else
                 "finalised, only metadata.yaml was missing")
    else:
        state = f"unfinalised ({rec.stopped_at})"
    print(f"{args.bag}: {state}")
    for span in rec.skipped:
        print(f"left out a damaged chunk: {span}")
    meta = (f"custom metadata from {rec.metadata_source}" if rec.metadata_source else
            "no custom metadata found: `fatigue-dhm params` cannot re-create the run from it")
    print(f"wrote {rec.output}: {sum(rec.counts.values())} messages on {len(rec.counts)} topics, "
          f"{rec.complete_steps} complete steps; {meta}")
    return 0
