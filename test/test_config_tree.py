"""The configuration tree (core/runtime/config_tree.py): every section read once per run, each
component built from its own config, every key documented once."""
from collections import Counter
from pathlib import Path

import pytest

from fatigue_dhm_ros.core.config import params
from fatigue_dhm_ros.core.config.params import ParameterError, RecordingParams, load_params
from fatigue_dhm_ros.core.control.lqp import ControllerConfig
from fatigue_dhm_ros.core.model.fatigue import FatigueConfig
from fatigue_dhm_ros.core.model.strength import StrengthConfig
from fatigue_dhm_ros.core.runtime.config_tree import ScenarioConfig, declarations
from fatigue_dhm_ros.core.runtime.loop import Loop
from fatigue_dhm_ros.core.runtime.scenario import Scenario
from fatigue_dhm_ros.core.simulation.physics import PhysicsConfig

CONFIG = Path(__file__).resolve().parents[1] / "config"


@pytest.fixture
def readers(monkeypatch):
    """Counter {prefix: ParamReaders made over it} (every section is read by one reader per parse)."""
    made = Counter()
    init = params.ParamReader.__init__

    def counting(self, flat, prefix):
        made[prefix] += 1
        init(self, flat, prefix)

    monkeypatch.setattr(params.ParamReader, "__init__", counting)
    return made


@pytest.mark.parametrize("config", ["reference.yaml", "reach_push_return.yaml"])
def test_building_a_loop_reads_every_section_once(readers, config):
    """Before the tree, one Loop of reach_push_return made 4 readers of controller.*, 2 of task.*
    and 3 of sim.*: the controller's config was parsed by both controllers, the task plan and
    the perturbations (through the task's forces)."""
    flat = load_params(CONFIG / config)
    Loop(Scenario.from_params(flat))
    assert readers["controller"] == 1 and readers["sim"] == 1 and readers["fatigue"] == 1
    assert readers["task"] == (1 if config == "reach_push_return.yaml" else 0)
    assert max(readers.values()) == 1, dict(readers)


def test_components_receive_their_own_config(monkeypatch):
    """The loop's stages are built from the tree's objects: no component parses the flat dict again."""
    tree = ScenarioConfig.from_params(load_params(CONFIG / "reach_push_return.yaml"))
    for cls in (ControllerConfig, FatigueConfig, PhysicsConfig, StrengthConfig):
        monkeypatch.setattr(cls, "from_params", classmethod(lambda *a, **k: pytest.fail("parsed again")))
    loop = Loop(Scenario.from_config(tree))
    assert loop.controller.controller.cfg is tree.controller
    assert loop.fatigue.model.config is tree.fatigue and loop.strength.model.config is tree.strength
    assert loop.physics.physics.cfg is tree.physics
    assert loop.scenario.task.spec is tree.task
    loop.step()


def test_physics_needs_no_controller_config():
    """The task's forces reach the physics through the tree; perturbation.py imports neither the
    task plan nor the controller."""
    import fatigue_dhm_ros.core.control.task_plan as task_plan
    import fatigue_dhm_ros.core.simulation.perturbation as perturbation

    schedule_code, plan_code = (Path(m.__file__).read_text() for m in (perturbation, task_plan))
    assert "ControllerConfig" not in schedule_code and "from .task_plan" not in schedule_code
    assert "ControllerConfig.from_params" not in plan_code
    tree = ScenarioConfig.from_params(load_params(CONFIG / "reach_push_return.yaml"))
    schedule = tree.perturbation_schedule()
    assert [s.frame for s in schedule.sources] == ["grip_r"]
    assert schedule.wrenches(3.0)[schedule.bodies.index("grip_r")][0] == pytest.approx(-40.0)


def test_the_tree_is_frozen_and_equal_for_equal_files():
    flat = load_params(CONFIG / "reference.yaml")
    a, b = ScenarioConfig.from_params(flat), ScenarioConfig.from_params(dict(flat))
    assert a == b
    with pytest.raises(AttributeError):
        a.sim = None
    assert a.controller == ControllerConfig.from_params(flat)


def test_keys_are_recorded_into_a_nodes_parameters():
    """A node's RecordingParams sees every key the tree read (what it declares)."""
    flat = RecordingParams(load_params(CONFIG / "reference.yaml"))
    tree = ScenarioConfig.from_params(flat)
    assert set(tree.keys) == set(flat.reads)
    assert {"sim.dt", "launch.timeout", "recorder.path", "viz.decimation", "ergonomics.coupling",
            "controller.solver", "fatigue.L_D"} <= set(tree.keys)


def test_every_key_is_described_in_one_place():
    """A key's description and unit come from its reader call or from core/config/param_docs.py's
    table, never from both (one place to change it)."""
    from fatigue_dhm_ros.core.config.param_docs import param_doc

    seen = {}
    for config in ("reference.yaml", "reach_push_return.yaml", "reference_girdle_locked.yaml"):
        flat = RecordingParams(load_params(CONFIG / config))
        ScenarioConfig.from_params(flat)
        seen.update(flat.reads)
    twice = [k for k, r in seen.items() if r.description and param_doc(k) is not None]
    assert not twice, f"described by the reader and by core/config/param_docs.py: {twice}"
    documented = declarations(load_params(CONFIG / "reach_push_return.yaml"))
    assert documented["fatigue.groups.shoulder.F"].unit == "1/s"
    assert documented["launch.timeout"].description == "wall time a stage waits for an input of a step"


@pytest.mark.parametrize("key, value, word", [
    ("controller.no_such_key", 1.0, "unknown parameter 'controller.no_such_key'"),
    ("task.phases", ["a"], "parameter 'task.a.duration' is required"),
    ("recorder.storage", "tar", "parameter 'recorder.storage' must be one of"),
    ("recorder.compression", "zstd", "needs recorder.storage mcap"),
    ("launch.qos_depth", 0, "parameter 'launch.qos_depth' must be >= 1"),
    ("ergonomics.coupling", "bad", "parameter 'ergonomics.coupling' must be one of"),
    ("bogus.key", 1, "unknown parameter 'bogus.key'"),
])
def test_errors_name_the_key(key, value, word):
    flat = {**load_params(CONFIG / "reference.yaml"), key: value}
    if key == "recorder.compression":
        flat["recorder.storage"] = "sqlite3"
    with pytest.raises(ParameterError, match=word.replace("(", r"\(")):
        ScenarioConfig.from_params(flat)
