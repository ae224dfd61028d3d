"""ros2 launch fatigue_dhm_ros fatigue_dhm.launch.py [config:=FILE] [bag:=DIR] [duration:=S] [storage:=mcap]
    [compression:=none|zstd|lz4] [namespace:=dhm]

``config`` defaults to the installed reference scenario (share/fatigue_dhm_ros/config/reference.yaml),
``bag`` to bags/fatigue_dhm_YYYYmmdd_HHMMSS under the working directory (fatigue_dhm_ros/launch_defaults.py).

The same process list and parameters as ``fatigue-dhm launch`` (tools/launcher.py): the
five loop nodes, the viewer and the recorder (node_list.LAUNCHED), each with ``--params-file CONFIG``
and the overrides ``launch.record:=true``, ``launch.viewer:=true``, ``use_sim_time:=true``
(+ ``sim.duration`` when given; the viewer runs, idle, also where the file sets
``viz.enabled: false``, which the launcher reads to leave it out); the recorder also gets
``recorder.path`` / ``recorder.storage``. The graph connects by the nodes' ready
handshake, so start order does not matter. When physics finishes (or any node dies) the
whole launch shuts down; the recorder finalises the bag on SIGINT. ``namespace`` (default
``dhm``, the contract's /dhm/... names) holds the nodes and their topics, as
``fatigue-dhm launch --namespace``.
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, EmitEvent, LogInfo, OpaqueFunction, RegisterEventHandler
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from fatigue_dhm_ros.core.config.namespace import PER_GRAPH_GLOBALS, graph_name
from fatigue_dhm_ros.launch_defaults import launch_paths
from fatigue_dhm_ros.node_list import LAUNCHED, PHYSICS, RECORDER

PACKAGE = "fatigue_dhm_ros"


def _on_exit(name):
    def handler(event, context):
        if name == PHYSICS and event.returncode == 0:
            return []
        why = "finished" if name == RECORDER and event.returncode == 0 else f"exited with {event.returncode}"
        return [EmitEvent(event=Shutdown(reason=f"{name} {why}"))]
    return handler


def _nodes(context):
    config, bag = launch_paths(LaunchConfiguration("config").perform(context),
                               LaunchConfiguration("bag").perform(context))
    namespace = LaunchConfiguration("namespace").perform(context)
    # each graph its own sim time: /clock moves under a namespace other than the default
    remappings = [(t, graph_name(t, namespace)) for t in PER_GRAPH_GLOBALS if graph_name(t, namespace) != t]
    duration = LaunchConfiguration("duration").perform(context)
    # physics (the /clock source) turns use_sim_time off; the viewer node publishes the live markers
    common = {"launch.record": True, "use_sim_time": True, "launch.viewer": True}
    if duration:
        common["sim.duration"] = float(duration)
    recorder = {"recorder.path": bag,
                "recorder.storage": LaunchConfiguration("storage").perform(context)}
    compression = LaunchConfiguration("compression").perform(context)
    if compression:
        recorder["recorder.compression"] = compression
    actions = [LogInfo(msg=f"fatigue_dhm: scenario {config}, recording into {bag}")]
    for name in LAUNCHED:
        params = [config, common] + ([recorder] if name == RECORDER else [])
        node = Node(package=PACKAGE, executable=name, name=name, namespace=namespace, parameters=params,
                    remappings=remappings, output="screen")
        actions.append(node)
        # the recorder ends the run (after the last step is written); physics may exit
        # before it with 0; any other exit is a failure: shut everything down
        actions.append(RegisterEventHandler(OnProcessExit(target_action=node, on_exit=_on_exit(name))))
    return actions


def generate_launch_description():
    return LaunchDescription([
        DeclareLaunchArgument("config", default_value="",
                              description="scenario parameter file (ros__parameters YAML; default: the "
                                          "installed share/fatigue_dhm_ros/config/reference.yaml)"),
        DeclareLaunchArgument("bag", default_value="",
                              description="bag directory to create (default: "
                                          "bags/fatigue_dhm_YYYYmmdd_HHMMSS under the working directory)"),
        DeclareLaunchArgument("duration", default_value="", description="sim seconds (default: file)"),
        DeclareLaunchArgument("storage", default_value="mcap", description="mcap or sqlite3"),
        DeclareLaunchArgument("compression", default_value="",
                              description="mcap chunk compression none|zstd|lz4 (default: recorder.compression)"),
        DeclareLaunchArgument("namespace", default_value="dhm",
                              description="namespace of the nodes and topics (default: the contract's /dhm)"),
        OpaqueFunction(function=_nodes),
    ])
