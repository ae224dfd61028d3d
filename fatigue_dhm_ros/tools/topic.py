"""``fatigue-dhm topic list|info|echo|hz|push``: introspection through the rclpy graph API.

``echo`` decodes the contract layouts into named rows and columns (joint names,
directions, compartments, fields; task and body names from the graph's ready messages
when a constrained controller is running) and reports a message that breaks the
contract with the validation error instead. Discovery takes a few seconds here: ``list``
spins ``--spin-time`` seconds (or until ``--wait-for`` topics appear); ``info``, ``echo``
and ``hz`` wait until the topic has a publisher; ``echo --once`` / ``-n N`` also give up
when no message comes within ``--timeout`` (exit 1). ``push`` publishes one wrench input
(``ros2 topic pub`` of a WrenchStamped on a Jazzy install does the same) once the
physics node subscribes, and returns when physics has acknowledged it; it first checks the
wrench (finite numbers) and the frame against the run's bodies, which it asks the physics
node for (its parameters, through the rcl_interfaces services: the same
``PerturbationSchedule`` physics validates with), exit 2 on either. ``--namespace NS`` (every
action) addresses a graph started with ``launch --namespace NS``: a contract name
(/dhm/joint_states) or a relative one (joint_states) means /NS/joint_states there.
"""

from __future__ import annotations

import math
import statistics
import time

from ..core.config.namespace import NAMESPACE, graph_name
from ..errors import RunError, UsageError
from ..node_list import PHYSICS


class GraphTimeoutError(RunError):
    """What the command waits for on the graph did not come in time (no publisher; for push no
    subscriber or no acknowledgement): exit code 1."""


def add_namespace(q) -> None:
    q.add_argument("--namespace", default=None, metavar="NS",
                   help="namespace of the graph (launch --namespace; default: the contract's /dhm names)")


def graph_topic(topic: str, namespace: str | None) -> str:
    """The name ``topic`` has in the graph under ``namespace``: unchanged without one; else a
    contract name (/dhm/x, /clock) or a relative one (x) as that graph has it (/NS/x, /NS/clock)."""
    if namespace is None:
        return topic
    return graph_name(topic if topic.startswith("/") else f"/{NAMESPACE}/{topic}", namespace)


def register(sub) -> None:
    p = sub.add_parser("topic", help="list, inspect, echo and time the topics of a running graph")
    tsub = p.add_subparsers(dest="topic_command", metavar="ACTION", required=True)
    q = tsub.add_parser("list", help="topics with their types")
    q.add_argument("-t", "--show-types", action="store_true")
    q.add_argument("--spin-time", type=float, default=2.0, help="s of discovery (default 2)")
    q.add_argument("--wait-for", nargs="+", action="extend", default=[], metavar="TOPIC",
                   help="stop once these are seen (repeats add up)")
    add_namespace(q)
    q.set_defaults(func=cmd_list)
    q = tsub.add_parser("info", help="type, publishers and subscribers of a topic")
    q.add_argument("topic")
    q.add_argument("-v", "--verbose", action="store_true", help="every endpoint with node and QoS")
    q.add_argument("--timeout", type=float, default=10.0)
    add_namespace(q)
    q.set_defaults(func=cmd_info)
    q = tsub.add_parser("echo", help="print messages, contract layouts with named rows/columns")
    q.add_argument("topic")
    q.add_argument("-n", "--count", type=int, default=0, help="exit after N messages (0 = never)")
    q.add_argument("--once", action="store_true", help="same as -n 1")
    q.add_argument("--timeout", type=float, default=10.0,
                   help="s to wait for a publisher and, with --once or -n, for each message (then exit 1)")
    add_namespace(q)
    q.set_defaults(func=cmd_echo)
    q = tsub.add_parser("hz", help="message rate (wall clock, and per sim second for stamped topics)")
    q.add_argument("topic")
    q.add_argument("-w", "--window", type=int, default=100, help="messages per statistics window")
    q.add_argument("-n", "--count", type=int, default=0, help="exit after N messages (0 = never)")
    q.add_argument("--timeout", type=float, default=10.0, help="s to wait for a publisher")
    add_namespace(q)
    q.set_defaults(func=cmd_hz)
    q = tsub.add_parser("push", help="apply a wrench at a body of the running graph "
                                     "(/dhm/external_wrench_input, held until replaced; zeros remove it)")
    q.add_argument("frame", help="body frame of the run, e.g. grip_l (perturbations.input_frames)")
    q.add_argument("--force", type=float, nargs=3, default=(0.0, 0.0, 0.0), metavar=("FX", "FY", "FZ"),
                   help="N, world axes")
    q.add_argument("--torque", type=float, nargs=3, default=(0.0, 0.0, 0.0), metavar=("TX", "TY", "TZ"),
                   help="N·m about the frame origin, world axes")
    q.add_argument("--timeout", type=float, default=10.0, help="s to wait for the physics node")
    add_namespace(q)
    q.set_defaults(func=cmd_push)


class _Graph:
    def __init__(self):
        import rclpy
        rclpy.init()
        self.rclpy = rclpy
        self.node = rclpy.create_node(f"fatigue_dhm_topic_{id(self) & 0xffff:x}")

    def spin(self, seconds: float = 0.05) -> None:
        self.rclpy.spin_once(self.node, timeout_sec=seconds)

    def types(self) -> dict[str, list[str]]:
        return {n: t for n, t in self.node.get_topic_names_and_types()}

    def wait_for_topic(self, topic: str, timeout: float) -> str:
        end = time.monotonic() + timeout
        while True:
            types = self.types().get(topic)
            if types and self.node.count_publishers(topic) > 0:
                return types[0]
            if time.monotonic() > end:
                raise GraphTimeoutError(f"topic {topic} has no publisher after {timeout:.0f} s")
            self.spin(0.05)

    def qos_for(self, topic: str):
        """Reliable unless a publisher offers only best effort (then best effort)."""
        from rclpy.qos import QoSProfile, ReliabilityPolicy

        from ..nodes.base import loop_qos

        infos = self.node.get_publishers_info_by_topic(topic)
        if any(i.qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT for i in infos):
            return QoSProfile(depth=100, reliability=ReliabilityPolicy.BEST_EFFORT)
        return loop_qos()

    def close(self) -> None:
        self.node.destroy_node()
        self.rclpy.try_shutdown()


def _with_graph(fn):
    def wrapper(args) -> int:
        g = _Graph()
        from rclpy.executors import ExternalShutdownException

        try:
            return fn(args, g)
        except (KeyboardInterrupt, ExternalShutdownException):
            # Ctrl-C, or SIGTERM: rclpy's own handlers shut the context down and the next spin
            # raises ExternalShutdownException (a traceback until now); stop quietly
            return 130
        except Exception:
            # the same shutdown landing between two spins: the next one fails to build its wait
            # set on the dead context (RCLError "context is not valid") instead; anything else
            # on a live context is a real error
            if g.rclpy.ok():
                raise
            return 130
        finally:
            g.close()
    return wrapper


@_with_graph
def cmd_list(args, g) -> int:
    wanted = {graph_topic(t, args.namespace) for t in args.wait_for}
    end = time.monotonic() + args.spin_time
    while time.monotonic() < end:
        if wanted and wanted <= set(g.types()):
            break
        g.spin(0.05)
    prefix = None if args.namespace is None else "/" + args.namespace.strip("/") + "/"
    for name, types in sorted(g.types().items()):
        if prefix is not None and not name.startswith(prefix):
            continue
        print(f"{name} [{', '.join(types)}]" if args.show_types else name)
    return 0


@_with_graph
def cmd_info(args, g) -> int:
    topic = graph_topic(args.topic, args.namespace)
    msgtype = g.wait_for_topic(topic, args.timeout)
    end = time.monotonic() + args.timeout
    while True:  # endpoints can be discovered before their node's name
        pubs = g.node.get_publishers_info_by_topic(topic)
        subs = g.node.get_subscriptions_info_by_topic(topic)
        if not any(i.node_name == "_NODE_NAME_UNKNOWN_" for i in pubs + subs) or time.monotonic() > end:
            break
        g.spin(0.05)
    subs = [s for s in subs if s.node_name != g.node.get_name()]
    print(f"Type: {msgtype}\nPublisher count: {len(pubs)}\nSubscription count: {len(subs)}")
    if args.verbose:
        for kind, infos in (("Publisher", pubs), ("Subscription", subs)):
            for i in infos:
                q = i.qos_profile
                print(f"  {kind}: {i.node_namespace.rstrip('/')}/{i.node_name}  "
                      f"reliability={q.reliability.name.lower()} durability={q.durability.name.lower()} "
                      f"history={q.history.name.lower()}")
    return 0


def _names_from_ready(g, meta: dict, namespace: str | None = None):
    """Subscribe to /dhm/ready (transient local; /NS/ready under a namespace) to learn
    task/body orders for echo."""
    from std_msgs.msg import String

    from ..nodes.base import READY, READY_SUB_QOS, ready_orders

    def on_ready(msg):
        meta.update(ready_orders(msg))

    return g.node.create_subscription(String, graph_topic(READY, namespace), on_ready, READY_SUB_QOS)


def contract_topic(topic: str) -> str:
    """The contract name of a topic of a graph in any namespace (/subject1/x -> /dhm/x, /subject1/clock
    -> /clock); other names unchanged."""
    from ..core.config.namespace import contract_name

    return contract_name(topic, topic.rsplit("/", 1)[0] or "/")


def echo_text(topic: str, msg, meta: dict) -> str:
    """What ``topic echo`` prints for one message: named rows and columns for every topic of the
    contract, the optional ones (/dhm/task_state) included, also under another namespace
    (/subject1/fatigue_state); the message's own text otherwise."""
    from .. import messages
    from .message_text import format_message

    contract = contract_topic(topic)
    if contract not in messages.SPECS:
        return str(msg)
    try:
        return format_message(contract, msg, meta)
    except messages.MessageError as exc:
        return f"INVALID: {exc}"


@_with_graph
def cmd_echo(args, g) -> int:
    from ..nodes.base import msg_class

    topic = graph_topic(args.topic, args.namespace)
    # with a count, --timeout bounds the whole wait for the first message (publisher included)
    # and then each wait for the next one: a graph that ended does not hold echo forever
    deadline = time.monotonic() + args.timeout
    msgtype = g.wait_for_topic(topic, args.timeout)
    limit = 1 if args.once else args.count
    meta: dict = {}
    _names_from_ready(g, meta, args.namespace)
    seen = [0]

    def on_msg(msg):
        print(echo_text(topic, msg, meta) + "\n---", flush=True)
        seen[0] += 1

    g.node.create_subscription(msg_class(msgtype), topic, on_msg, g.qos_for(topic))
    while not limit or seen[0] < limit:
        before = seen[0]
        g.spin(0.1)
        if seen[0] > before:
            deadline = time.monotonic() + args.timeout
        elif limit and time.monotonic() > deadline:
            raise GraphTimeoutError(f"no message on {topic} within {args.timeout:g} s "
                                    f"({seen[0]} of {limit} received)")
    return 0


@_with_graph
def cmd_hz(args, g) -> int:
    from .. import messages
    from ..nodes.base import msg_class

    topic = graph_topic(args.topic, args.namespace)
    msgtype = g.wait_for_topic(topic, args.timeout)
    wall: list[float] = []
    sim: list[int] = []
    seen = [0]

    def on_raw(raw):
        wall.append(time.monotonic())
        if contract_topic(topic) in messages.SPECS:
            try:
                sim.append(messages.stamp_ns_of_cdr(msgtype, raw))
            except messages.MessageError:
                pass
        seen[0] += 1
        del wall[:-args.window - 1], sim[:-args.window - 1]

    g.node.create_subscription(msg_class(msgtype), topic, on_raw, g.qos_for(topic), raw=True)
    last_print = time.monotonic()
    while not args.count or seen[0] < args.count:
        g.spin(0.1)
        if time.monotonic() - last_print >= 1.0 and len(wall) > 1:
            last_print = time.monotonic()
            print(hz_report(wall, sim), flush=True)
    if len(wall) > 1:
        print(hz_report(wall, sim), flush=True)
    return 0


def hz_report(wall: list[float], sim: list[int]) -> str:
    """'average rate: ... Hz' over the window; plus messages per sim second when stamped."""
    gaps = [b - a for a, b in zip(wall, wall[1:])]
    rate = 1.0 / max(statistics.fmean(gaps), 1e-12)
    text = (f"average rate: {rate:.3f} Hz  min: {min(gaps):.4f} s  max: {max(gaps):.4f} s  "
            f"std dev: {statistics.pstdev(gaps):.5f} s  window: {len(gaps) + 1}")
    steps = [b - a for a, b in zip(sim, sim[1:]) if b > a]  # a replayed bag jumps back: skip it
    if steps:
        text += f"  sim rate: {1.0 / (statistics.fmean(steps) * 1e-9):.3f} msgs per sim s"
    return text


def wrench_problem(force, torque) -> str | None:
    """Why ``--force``/``--torque`` is no wrench physics takes (a non-finite number), or None."""
    for option, values in (("--force", force), ("--torque", torque)):
        if not all(math.isfinite(v) for v in values):
            return f"{option} {' '.join(f'{v:g}' for v in values)}: must be 3 finite numbers"
    return None


def physics_node_name(namespace: str | None) -> str:
    return f"/{(namespace or NAMESPACE).strip('/')}/{PHYSICS}"


def run_bodies(g, namespace: str | None, timeout: float) -> tuple[str, ...]:
    """The external bodies of the running graph, as its physics node validates an input wrench:
    ``PerturbationSchedule.from_params`` of the node's own parameters (scheduled frames, task
    force frames, ``perturbations.input_frames``), read through its rcl_interfaces services."""
    from rcl_interfaces.srv import GetParameters, ListParameters
    from rclpy.parameter import parameter_value_to_python

    from ..core.config.params import ParameterError
    from ..core.simulation.perturbation import PerturbationSchedule

    node = physics_node_name(namespace)
    end = time.monotonic() + timeout

    def call(srv_type, service, request):
        client = g.node.create_client(srv_type, f"{node}/{service}")
        try:
            if not client.wait_for_service(timeout_sec=max(0.0, end - time.monotonic())):
                raise GraphTimeoutError(f"{node}/{service}: no parameter service of the physics node "
                                        f"after {timeout:.0f} s")
            future = client.call_async(request)
            while not future.done():
                if time.monotonic() > end:
                    raise GraphTimeoutError(f"{node}/{service} did not answer within {timeout:.0f} s")
                g.spin(0.05)
            return future.result()
        finally:
            g.node.destroy_client(client)

    names = list(call(ListParameters, "list_parameters", ListParameters.Request()).result.names)
    values = call(GetParameters, "get_parameters", GetParameters.Request(names=names)).values
    # a declared empty list has no ROS type (PARAMETER_NOT_SET): [] as the node read it
    flat = {n: [] if (v := parameter_value_to_python(value)) is None else v for n, value in zip(names, values)}
    try:
        return PerturbationSchedule.from_params(flat).bodies
    except ParameterError as exc:
        raise RunError(f"the parameters of {node} do not give the run's bodies: {exc}") from exc


def cmd_push(args) -> int:
    problem = wrench_problem(args.force, args.torque)
    if problem:
        raise UsageError(problem)
    return _push(args)


@_with_graph
def _push(args, g) -> int:
    from geometry_msgs.msg import WrenchStamped

    from .. import messages
    from ..nodes.physics_node import INPUT_QOS

    topic = graph_topic(messages.EXTERNAL_WRENCH_INPUT, args.namespace)
    msg = messages.encode_wrench_input(args.frame, args.force, args.torque)
    pub = g.node.create_publisher(WrenchStamped, topic, INPUT_QOS)
    end = time.monotonic() + args.timeout
    while pub.get_subscription_count() < 1:
        if time.monotonic() > end:
            raise GraphTimeoutError(f"no subscriber of {topic} (a running physics node) after {args.timeout:.0f} s")
        g.spin(0.05)
    bodies = run_bodies(g, args.namespace, max(0.0, end - time.monotonic()))
    if args.frame not in bodies:
        raise UsageError(f"frame '{args.frame}' is not a body of the run of {physics_node_name(args.namespace)} "
                         f"(valid: {', '.join(bodies)}; perturbations.input_frames adds more); nothing sent")
    pub.publish(msg)
    from rclpy.duration import Duration
    if not pub.wait_for_all_acked(Duration(seconds=max(0.0, end - time.monotonic()))):
        raise GraphTimeoutError(f"physics did not acknowledge the wrench within {args.timeout:.0f} s")
    print(f"{topic}: force {list(args.force)} N, torque {list(args.torque)} N·m "
          f"on '{args.frame}' (world axes), from physics' next step; physics logs whether it took it")
    return 0
