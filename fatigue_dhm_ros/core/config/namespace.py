"""Topic names of a run under a ROS namespace (pure: no rclpy).

The contract's names (messages/contract.py) are /dhm/...: the loop topics resolved in the
default namespace ``dhm``. A run under another namespace has them as /NS/...; its bag
says so in the custom metadata ``namespace``, and readers map the names back.
"""

from __future__ import annotations

NAMESPACE = "dhm"
"""Default namespace of the nodes: the contract's names (/dhm/...) are their topics resolved in it.
/clock, /robot_description, /tf, /tf_static and /diagnostics stay global, as ROS has them."""
_PREFIX = f"/{NAMESPACE}/"
PER_GRAPH_GLOBALS = ("/clock",)
"""Global names a graph under another namespace remaps into it (``-r /clock:=/NS/clock``, as
``fatigue-dhm launch --namespace`` and the launch file do): each graph has its own sim time,
and two physics nodes on one /clock would mix them in every recorder and use_sim_time clock."""


def relative_name(topic: str) -> str:
    """A contract name as a node creates it: /dhm/x -> x (resolved in the node's namespace);
    a global name unchanged."""
    return topic[len(_PREFIX):] if topic.startswith(_PREFIX) else topic


def in_namespace(topic: str, namespace: str = NAMESPACE) -> str:
    """A contract name (/dhm/...) under ``namespace`` ('subject1' or '/a/b'); global names unchanged."""
    ns = "/" + namespace.strip("/")
    return f"{ns}/{relative_name(topic)}" if topic.startswith(_PREFIX) else topic


def graph_name(topic: str, namespace: str = NAMESPACE) -> str:
    """A contract name as a graph under ``namespace`` has it: :func:`in_namespace`, and
    :data:`PER_GRAPH_GLOBALS` moved under a namespace other than the default."""
    ns = "/" + namespace.strip("/")
    if topic in PER_GRAPH_GLOBALS and ns != f"/{NAMESPACE}":
        return ns + topic
    return in_namespace(topic, namespace)


def contract_name(topic: str, namespace: str = NAMESPACE) -> str:
    """Inverse of :func:`graph_name`: a name of a run under ``namespace`` -> its contract name."""
    ns = "/" + namespace.strip("/") + "/"
    if not topic.startswith(ns):
        return topic
    rest = "/" + topic[len(ns):]
    return rest if rest in PER_GRAPH_GLOBALS else _PREFIX + rest[1:]


def frame_prefix(namespace: str = NAMESPACE) -> str:
    """TF frame prefix of a run (docs/reference/contract.md, Namespaces): none in the default namespace, else 'NS/'."""
    ns = namespace.strip("/")
    return "" if ns == NAMESPACE else f"{ns}/"
