"""Every parameter a node declares has a real description and, where it is a number, a unit
(core/config/param_docs.py or the reader's own), which ``ros2 param describe`` shows; no entry of
the table is stale."""
from pathlib import Path

import pytest

from fatigue_dhm_ros.core.analysis.ergonomics.settings import ErgonomicsSettings
from fatigue_dhm_ros.core.config.param_docs import DIMENSIONLESS, PARAM_DOCS, doc_pattern
from fatigue_dhm_ros.core.config.params import RecordingParams
from fatigue_dhm_ros.nodes.constrained_controller_node import ConstrainedControllerNode
from fatigue_dhm_ros.nodes.declared import AUTO_PARAMS, description, documented
from fatigue_dhm_ros.nodes.dummy_controller_node import DummyControllerNode
from fatigue_dhm_ros.nodes.fatigue_node import FatigueNode
from fatigue_dhm_ros.nodes.physics_node import PhysicsNode
from fatigue_dhm_ros.nodes.recorder_node import RecorderNode
from fatigue_dhm_ros.nodes.strength_estimator_node import StrengthEstimatorNode
from fatigue_dhm_ros.nodes.viewer_node import ViewerNode

CONFIG = Path(__file__).resolve().parents[1] / "config"
NODES = (PhysicsNode, DummyControllerNode, StrengthEstimatorNode, FatigueNode, ConstrainedControllerNode,
         RecorderNode, ViewerNode)
# the reference run, a task with a force, and per-coordinate posture weights
CONFIGS = ("reference.yaml", "reach_push_return.yaml", "reference_girdle_locked.yaml")


@pytest.fixture(scope="module")
def declared(tmp_path_factory):
    """{key: ReadKey} of every parameter any node declares for the CONFIGS."""
    import os

    import rclpy

    os.environ.setdefault("ROS_DOMAIN_ID", "231")   # no node here spins or publishes
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    reads = {}
    try:
        for i, config in enumerate(CONFIGS):
            for cls in NODES:
                bag = tmp_path_factory.mktemp("bag") / f"b{i}"
                node = cls(context=ctx, cli_args=["--ros-args", "--params-file", str(CONFIG / config),
                                                  "-p", f"recorder.path:={bag}"])
                reads.update({k: r for k, r in node.flat.reads.items() if k in node.declared})
                node.close()
                node.destroy_node()
    finally:
        rclpy.try_shutdown(context=ctx)
    # and what analyze reads, which `fatigue-dhm params --describe` lists too (issue 23.11)
    ergonomics = RecordingParams()
    ErgonomicsSettings.from_params(ergonomics)
    return {**reads, **ergonomics.reads}


def test_every_declared_parameter_is_described_with_its_unit(declared):
    assert len(declared) > 200 and not set(AUTO_PARAMS) & set(declared)
    missing = []
    for key, read in sorted(declared.items()):
        text, unit = documented(read)
        words = text.split()
        if len(words) < 3 or text in (key, key.rsplit(".", 1)[-1]):
            missing.append(f"{key}: description {text!r}")
        if read.kind in ("number", "numbers") and not unit:
            missing.append(f"{key}: a number without a unit "
                           f"(core/config/param_docs.py; {DIMENSIONLESS!r} for pure numbers)")
    assert not missing, "add to core/config/param_docs.py PARAM_DOCS (or the reader call):\n" + "\n".join(missing)


def test_no_entry_of_the_table_is_stale(declared):
    used = {doc_pattern(k) for k in declared}
    # a target orientation and units of one's own: no config here sets one (the shipped ones use
    # the unit_map preset)
    optional = {"task.*.orientation_rpy", "fatigue.units.*.directions", "fatigue.units.*.row"}
    stale = [p for p, _, _ in PARAM_DOCS if p not in used | optional]
    assert not stale, f"patterns that document no declared key: {stale}"


def test_descriptions_name_the_unit(declared):
    assert description(declared["human.stature"]).startswith("stature of the operator")
    assert "number in m" in description(declared["human.stature"])
    assert "number in 1/s" in description(declared["fatigue.groups.shoulder.F"])
    assert "(dimensionless)" in description(declared["controller.tasks.com.weight"])
    assert "number in N·m" in description(declared["motor_noise.constant_of.arm_add_r"])
