"""The message types of the contract for rosbags: the ROS 2 Jazzy typestore and the offered QoS.

The bag writer, the readers, the CDR reference and the recorder all take the types and QoS
profiles from here, so one package owns what a message of the contract is (core/bagio writes
and reads bags with them).
"""

from __future__ import annotations

import functools

from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
from rosbags.typesys import Stores, get_typestore


@functools.cache
def typestore():
    """The ROS 2 Jazzy typestore: the one the whole package uses (bags, CDR reference), built once."""
    return get_typestore(Stores.ROS2_JAZZY)


def loop_qos(depth: int = 1000) -> Qos:
    """The contract QoS of the loop topics: reliable, keep_last(depth), volatile."""
    zero = QosTime(sec=0, nsec=0)
    return Qos(history=QosHistory.KEEP_LAST, depth=depth, reliability=QosReliability.RELIABLE,
               durability=QosDurability.VOLATILE, deadline=zero, lifespan=zero,
               liveliness=QosLiveliness.AUTOMATIC, liveliness_lease_duration=zero,
               avoid_ros_namespace_conventions=False)


def latched_qos() -> Qos:
    """QoS of a once-published topic (/robot_description, /tf_static): reliable, keep_last(1),
    transient local, so a late subscriber (or ``ros2 bag play``) still gets it."""
    zero = QosTime(sec=0, nsec=0)
    return Qos(history=QosHistory.KEEP_LAST, depth=1, reliability=QosReliability.RELIABLE,
               durability=QosDurability.TRANSIENT_LOCAL, deadline=zero, lifespan=zero,
               liveliness=QosLiveliness.AUTOMATIC, liveliness_lease_duration=zero,
               avoid_ros_namespace_conventions=False)
