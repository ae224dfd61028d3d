"""``fatigue-dhm param list|get|describe NODE``: a running node's declared parameters, without ros2cli.

Through the node's rcl_interfaces services (``<node>/list_parameters``, ``get_parameters``,
``describe_parameters``), what ``ros2 param list|get|describe`` print on a Jazzy install:

    fatigue-dhm param list fatigue_node
    fatigue-dhm param get physics_node sim.dt physics.friction
    fatigue-dhm param describe physics_node sim.dt --namespace subject1

NODE is a node name of the graph's namespace (``--namespace``, default the contract's ``dhm``)
or a full name (/subject1/physics_node). ``--timeout`` bounds the wait for the node's service
and for each answer. No such node: exit 2 naming the nodes found; a name the node does not
declare: exit 2 naming it; no answer in time: exit 1. ``get`` prints ``name: value`` lines (a
YAML mapping). For the parameters of a configuration without a running graph:
``fatigue-dhm params --describe CONFIG``.
"""

from __future__ import annotations

import json
import time

from ..errors import UsageError
from .topic import GraphTimeoutError, _with_graph

TYPE_NAMES = {1: "boolean", 2: "integer", 3: "double", 4: "string", 5: "byte array", 6: "boolean array",
              7: "integer array", 8: "double array", 9: "string array"}
"""rcl_interfaces/msg/ParameterType values, named as ``ros2 param describe`` names them (0: not set)."""


def register(sub) -> None:
    p = sub.add_parser("param", help="list, get and describe the declared parameters of a running node",
                       description="The parameters a running node declares, through its rcl_interfaces "
                                   "parameter services (what `ros2 param list|get|describe` print).")
    psub = p.add_subparsers(dest="param_command", metavar="ACTION", required=True)
    for name, helptext, names in (("list", "names of the node's parameters", False),
                                  ("get", "values of parameters (name: value lines)", True),
                                  ("describe", "type, description, range and read-only flag of parameters", True)):
        q = psub.add_parser(name, help=helptext)
        q.add_argument("node", help="node name (physics_node) or full name (/dhm/physics_node)")
        if names:
            q.add_argument("names", nargs="+", metavar="NAME", help="parameter names (e.g. sim.dt)")
        q.add_argument("--namespace", default=None, metavar="NS",
                       help="namespace of the graph (default dhm, as `fatigue-dhm launch --namespace`)")
        q.add_argument("--timeout", type=float, default=10.0,
                       help="s to wait for the node's parameter services and for each answer (default 10)")
        q.set_defaults(func=run, command_name=f"param {name}")


def full_name(node: str, namespace: str | None) -> str:
    """/NS/NODE of a node name (NS default the contract's dhm); a full name (/x/y) as given."""
    from ..core.config.namespace import NAMESPACE

    if node.startswith("/"):
        return node.rstrip("/")
    ns = (namespace if namespace is not None else NAMESPACE).strip("/")
    return f"/{ns}/{node}" if ns else f"/{node}"


def _check_timeout(timeout: float) -> None:
    import math

    if not (math.isfinite(timeout) and timeout > 0):
        raise UsageError(f"--timeout must be a number of seconds > 0, got {timeout}")


def _wait_for_node(g, name: str, timeout: float, service_type, service: str):
    """A ready client of the node's ``service``; UsageError naming the nodes found if there is no such node."""
    client = g.node.create_client(service_type, f"{name}/{service}")
    end = time.monotonic() + timeout
    while not client.service_is_ready():
        if time.monotonic() > end:
            found = sorted(f"{ns.rstrip('/')}/{n}" for n, ns in g.node.get_node_names_and_namespaces()
                           if n != g.node.get_name())
            if name in found:
                raise GraphTimeoutError(f"node {name} offers no parameter service {service} after {timeout:g} s")
            listed = ", ".join(found) if found else "none (is a graph running in this ROS_DOMAIN_ID?)"
            raise UsageError(f"no node {name} found after {timeout:g} s; nodes found: {listed}")
        g.spin(0.05)
    return client


def _call(g, client, request, timeout: float):
    future = client.call_async(request)
    end = time.monotonic() + timeout
    while not future.done():
        if time.monotonic() > end:
            raise GraphTimeoutError(f"no answer from {client.srv_name} within {timeout:g} s")
        g.spin(0.05)
    return future.result()


def _declared(g, name: str, timeout: float) -> list[str]:
    from rcl_interfaces.srv import ListParameters

    client = _wait_for_node(g, name, timeout, ListParameters, "list_parameters")
    return sorted(_call(g, client, ListParameters.Request(), timeout).result.names)


def _check_names(names: list[str], declared: list[str], node: str) -> None:
    unknown = [n for n in names if n not in declared]
    if unknown:
        raise UsageError(f"node {node} declares no parameter {', '.join(map(repr, unknown))} "
                         f"(`fatigue-dhm param list {node}` lists its {len(declared)} parameters)")


def value_text(value) -> str:
    """A ParameterValue as a YAML/JSON scalar or list (what a ros__parameters file would hold)."""
    from rclpy.parameter import parameter_value_to_python

    py = parameter_value_to_python(value)
    if isinstance(py, (bytes, bytearray)):
        py = list(py)
    elif not isinstance(py, (bool, int, float, str, type(None))):
        py = list(py)
    return json.dumps(py)


def describe_text(d) -> str:
    """One parameter's descriptor as ``ros2 param describe`` prints it."""
    lines = [f"Parameter name: {d.name}", f"  Type: {TYPE_NAMES.get(d.type, 'not set')}",
             f"  Description: {d.description}", "  Constraints:"]
    if d.read_only:
        lines.append("    Read only: true")
    if d.dynamic_typing:
        lines.append("    Dynamic typing: true")
    for r in d.floating_point_range:
        lines += [f"    Min value: {r.from_value}", f"    Max value: {r.to_value}"]
    for r in d.integer_range:
        lines += [f"    Min value: {r.from_value}", f"    Max value: {r.to_value}"]
    if d.additional_constraints:
        lines.append(f"    Additional constraints: {d.additional_constraints}")
    return "\n".join(lines)


def run(args) -> int:
    _check_timeout(args.timeout)
    return _run(args)


@_with_graph
def _run(args, g) -> int:
    from rcl_interfaces.srv import DescribeParameters, GetParameters

    name = full_name(args.node, args.namespace)
    declared = _declared(g, name, args.timeout)
    if args.param_command == "list":
        print("\n".join(declared))
        return 0
    _check_names(args.names, declared, name)
    if args.param_command == "get":
        client = _wait_for_node(g, name, args.timeout, GetParameters, "get_parameters")
        values = _call(g, client, GetParameters.Request(names=args.names), args.timeout).values
        for n, v in zip(args.names, values):
            print(f"{n}: {value_text(v)}")
        return 0
    client = _wait_for_node(g, name, args.timeout, DescribeParameters, "describe_parameters")
    descriptors = _call(g, client, DescribeParameters.Request(names=args.names), args.timeout).descriptors
    print("\n".join(describe_text(d) for d in descriptors))
    return 0
