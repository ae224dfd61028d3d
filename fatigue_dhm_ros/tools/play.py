"""``fatigue-dhm play BAG``: republish a recorded bag (the exact recorded bytes) with /clock.

Messages go out in bag-time order, paced by ``--rate`` (1 = real time, 0 = as fast as
possible), with the loop's QoS (reliable, keep_last, volatile; a reliable /clock also
reaches rclpy's best-effort TimeSource). /clock comes from the bag when recorded (and
selected); otherwise one Clock per distinct bag timestamp is published before its messages.
``--wait-for-subscribers N`` holds playback until every publisher has N subscribers.
"""

from __future__ import annotations

import time


def register(sub) -> None:
    p = sub.add_parser("play", help="republish a recorded bag with /clock",
                       description="Republish a rosbag2 bag's messages in time order with /clock.")
    p.add_argument("bag", help="bag directory (or .mcap file)")
    p.add_argument("--rate", type=float, default=1.0, help="playback speed (1 = real time, 0 = unpaced)")
    p.add_argument("--topics", nargs="+", action="extend", metavar="TOPIC", help="only these topics (default: all)")
    p.add_argument("--loop", action="store_true", help="start over at the end until interrupted")
    p.add_argument("--wait-for-subscribers", type=int, default=0, metavar="N",
                   help="wait until each publisher has N subscribers before playing")
    p.add_argument("--wait-timeout", type=float, default=60.0, metavar="S",
                   help="give up waiting for subscribers after S seconds")
    p.set_defaults(func=run)


def play(bag, rate: float = 1.0, topics=None, loop: bool = False, wait_for: int = 0,
         wait_timeout: float = 60.0, node=None, log=print) -> int:
    """Play ``bag`` on ``node`` (created when None); returns the number of messages published."""
    import rclpy
    from rclpy.duration import Duration
    from rosgraph_msgs.msg import Clock

    from .. import messages
    from ..core.bagio.bag import BagError, open_bag
    from ..core.config.namespace import graph_name
    from ..errors import UsageError
    from ..nodes.base import FLUSH_TIMEOUT, loop_qos, msg_class

    if rate < 0:
        raise UsageError(f"--rate {rate:g}: must be >= 0")
    reader = open_bag(bag)
    try:
        available = reader.topics
        wanted = list(available) if not topics else list(topics)
        unknown = [t for t in wanted if t not in available]
        if unknown:
            raise BagError(f"bag {bag} has no topics {unknown} (it has {sorted(available)})")
        own = node is None
        if own:
            node = rclpy.create_node("fatigue_dhm_player")
        qos = loop_qos()
        # topics as recorded: a bag of a run under a namespace plays under it (/NS/joint_states)
        pubs = {t: node.create_publisher(msg_class(available[t]), graph_name(t, reader.namespace), qos)
                for t in wanted}
        synth_clock = messages.CLOCK not in wanted
        clock_topic = graph_name(messages.CLOCK, reader.namespace)
        clock_pub = node.create_publisher(Clock, clock_topic, qos) if synth_clock else None
        if wait_for > 0:
            end = time.monotonic() + wait_timeout
            waiting = list(pubs.values()) + ([clock_pub] if clock_pub else [])
            while any(p.get_subscription_count() < wait_for for p in waiting):
                if time.monotonic() > end:
                    short = [p.topic_name for p in waiting if p.get_subscription_count() < wait_for]
                    raise BagError(f"no {wait_for} subscriber(s) on {short} after {wait_timeout:.0f} s")
                rclpy.spin_once(node, timeout_sec=0.05)
        n = 0
        while True:
            start_wall, start_bag, last_clock = time.monotonic(), None, None
            for topic, _type, t_ns, raw in reader.raw_messages(wanted):
                if start_bag is None:
                    start_bag = t_ns
                if rate > 0:
                    delay = (t_ns - start_bag) * 1e-9 / rate - (time.monotonic() - start_wall)
                    if delay > 0:
                        time.sleep(delay)  # pacing playback to the requested rate
                if synth_clock and t_ns != last_clock:
                    sec, nsec = divmod(t_ns, 1_000_000_000)
                    clock_pub.publish(messages.encode_clock(sec + nsec * 1e-9))
                    last_clock = t_ns
                pubs[topic].publish(bytes(raw))
                n += 1
            if not loop:
                break
        # reliable writers repair losses only while they exist: before the node goes, wait
        # until the subscribers acknowledged everything (bounded: a reader may have died)
        end = time.monotonic() + FLUSH_TIMEOUT
        for p in list(pubs.values()) + ([clock_pub] if clock_pub else []):
            p.wait_for_all_acked(Duration(seconds=max(0.0, end - time.monotonic())))
        log(f"played {n} messages of {len(wanted)} topics from {bag}")
        return n
    finally:
        reader.close()
        if node is not None and own:
            node.destroy_node()


def check_distinct(items, option: str) -> None:
    """A UsageError on the first item of a list option named twice (a typo more often than not;
    the repeats of an ``action="extend"`` option are one list)."""
    from ..errors import UsageError

    seen = set()
    for item in items or ():
        if item in seen:
            raise UsageError(f"{option} '{item}': given twice")
        seen.add(item)


def run(args) -> int:
    import rclpy

    check_distinct(args.topics, "--topics")
    rclpy.init()
    try:
        play(args.bag, args.rate, args.topics, args.loop, args.wait_for_subscribers, args.wait_timeout)
        return 0
    except KeyboardInterrupt:
        return 130
    finally:
        rclpy.try_shutdown()
