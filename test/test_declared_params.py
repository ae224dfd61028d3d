"""Declared parameters (issue 14): a node declares every key its readers read, with the value in
effect and a read-only descriptor, seen through rclpy's parameter services; set is refused."""
import time
from pathlib import Path

import pytest
import rclpy
from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.msg import ParameterType, ParameterValue
from rcl_interfaces.srv import DescribeParameters, GetParameters, ListParameters, SetParameters
from rclpy.executors import SingleThreadedExecutor

from fatigue_dhm_ros.core.config.params import ParamReader, RecordingParams, load_params
from fatigue_dhm_ros.nodes.fatigue_node import FatigueNode
from fatigue_dhm_ros.nodes.recorder_node import RecorderNode

CONFIG = Path(__file__).resolve().parents[1] / "config" / "reference.yaml"
DEADLINE = 60.0  # s: a guard against hangs (service discovery), never a measured duration


def test_reader_records_kind_default_range_unit():
    flat = RecordingParams({"a.x": 2})
    r = ParamReader(flat, "a")
    assert r.number("x", 1.0, minimum=0.0, exclusive_minimum=True, unit="s") == 2.0
    r.integer("n", 3, minimum=1)
    r.string("s", "p", choices=("p", "q"))
    copy = flat.copy()
    ParamReader(copy, "b").boolean("on", False)
    x = flat.reads["a.x"]
    assert (x.kind, x.default, x.minimum, x.exclusive_minimum, x.unit) == ("number", 1.0, 0.0, True, "s")
    assert flat.reads["a.n"].minimum == 1 and flat.reads["a.s"].choices == ("p", "q")
    assert "b.on" in flat.reads and type(copy) is RecordingParams   # a copy records into the same table


def call(executor, client, request):
    assert client.wait_for_service(timeout_sec=DEADLINE), client.srv_name
    future = client.call_async(request)
    end = time.monotonic() + DEADLINE
    while not future.done():
        assert time.monotonic() < end, f"no answer from {client.srv_name}"
        executor.spin_once(timeout_sec=0.1)
    return future.result()


def test_parameters_through_services(ctx, tmp_path):
    node = RecorderNode(context=ctx, cli_args=["--ros-args", "--params-file", str(CONFIG),
                                               "-p", f"recorder.path:={tmp_path / 'bag'}",
                                               "-p", "launch.timeout:=12"])   # an int for a number key
    client = rclpy.create_node("param_client", context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    ex.add_node(client)
    srv = "/dhm/recorder_node"
    try:
        names = call(ex, client.create_client(ListParameters, f"{srv}/list_parameters"),
                     ListParameters.Request()).result.names
        file_keys = set(load_params(CONFIG))
        for key in ("launch.timeout", "launch.qos_depth", "recorder.path", "recorder.storage", "sim.dt",
                    "sim.duration", "viz.decimation"):
            assert key in names, key
        assert set(node.declared) <= set(names) and len(node.declared) > 20
        # keys the file leaves out are declared too, with the reader's default
        assert "launch.ready_timeout" in names and "launch.ready_timeout" not in file_keys

        got = call(ex, client.create_client(GetParameters, f"{srv}/get_parameters"),
                   GetParameters.Request(names=["launch.timeout", "launch.ready_timeout", "recorder.storage"])).values
        assert got[0].type == ParameterType.PARAMETER_DOUBLE and got[0].double_value == 12.0
        assert got[1].double_value == 120.0 and got[2].string_value == "mcap"

        desc = {d.name: d for d in call(ex, client.create_client(DescribeParameters, f"{srv}/describe_parameters"),
                                        DescribeParameters.Request(names=["launch.timeout", "launch.qos_depth",
                                                                          "sim.dt", "recorder.storage"])).descriptors}
        t = desc["launch.timeout"]
        assert t.read_only and t.type == ParameterType.PARAMETER_DOUBLE
        assert "s" in t.description.split("; ")[1] and "default 30.0" in t.description
        assert t.floating_point_range[0].from_value == 0.0
        dt = desc["sim.dt"]
        assert (dt.floating_point_range[0].from_value, dt.floating_point_range[0].to_value) == (1e-4, 0.1)
        assert desc["launch.qos_depth"].integer_range[0].from_value == 1
        assert desc["recorder.storage"].additional_constraints.startswith("one of:")

        setter = client.create_client(SetParameters, f"{srv}/set_parameters")
        value = ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=5.0)
        res = call(ex, setter, SetParameters.Request(parameters=[ParameterMsg(name="launch.timeout", value=value)]))
        assert not res.results[0].successful and "read-only" in res.results[0].reason
        assert node.get_parameter("launch.timeout").value == 12.0 and node.cfg.timeout == 12.0
    finally:
        ex.shutdown()
        node.close()
        node.destroy_node()
        client.destroy_node()


def test_unknown_key_still_fails_naming_it(ctx, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(CONFIG.read_text().replace("    fatigue:\n", "    fatigue:\n      bogus_key: 1\n", 1))
    with pytest.raises(Exception, match="fatigue.bogus_key"):
        FatigueNode(context=ctx, cli_args=["--ros-args", "--params-file", str(bad)])
