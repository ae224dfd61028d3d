"""ros__parameters files: sections, dotted names, number rules, errors naming the key."""
import pytest

from fatigue_dhm_ros.core.config.params import ParameterError, ParamReader, dump_params, load_params, parse_yaml
from fatigue_dhm_ros.core.runtime.scenario import Scenario

TEXT = """
/**:
  ros__parameters:
    sim: {dt: 0.01}
    human: {stature: 1.8, mass: 80.0}
physics_node:
  ros__parameters:
    sim: {dt: 0.02}
    physics: {friction: 0.7}
fatigue_node:
  ros__parameters:
    fatigue: {L_D: 10.0}
"""


def test_sections_merge_node_last(tmp_path):
    f = tmp_path / "p.yaml"
    f.write_text(TEXT)
    assert load_params(f, "physics_node") == {"sim.dt": 0.02, "human.stature": 1.8, "human.mass": 80.0,
                                              "physics.friction": 0.7}
    assert "physics.friction" not in load_params(f, "fatigue_node")
    assert load_params(f)["fatigue.L_D"] == 10.0


def test_numbers_follow_ros_rules_not_yaml_1_1():
    doc = parse_yaml("a: 1.0e9\nb: 1e-3\nc: 7\nd: .inf\ne: text\nf: [1.5e2, 2]")
    assert doc == {"a": 1e9, "b": 1e-3, "c": 7, "d": float("inf"), "e": "text", "f": [150.0, 2]}
    assert isinstance(doc["c"], int)


def test_dump_and_load_round_trip(tmp_path):
    flat = {"a.b.c": 1.5, "a.d": [1.0, 2.0], "x": "y", "big": 1e9}
    f = tmp_path / "d.yaml"
    f.write_text(dump_params(flat))
    assert load_params(f) == flat


@pytest.mark.parametrize("text, word", [
    ("just: text", "no 'ros__parameters'"),
    ("/**:\n  ros__parameters: [1, 2]", "must be a map"),
    ("/**: {ros__parameters: {sim: {dt: 0.5}}}", "'sim.dt' must be <= 0.1"),
    ("/**: {ros__parameters: {sim: {dt: -1}}}", "'sim.dt' must be >= "),
    ("/**: {ros__parameters: {simulation: {dt: 0.01}}}", "unknown parameter 'simulation.dt'"),
    ("/**: {ros__parameters: {sim: {dtt: 0.01}}}", "unknown parameter 'sim.dtt'"),
    ("/**: {ros__parameters: {scenario: {initial_posture: {elbow_r: 1.0}}}}", "'elbow_r' is not a coordinate"),
    ("/**: {ros__parameters: {scenario: {initial_posture: {elbow_flex_r: 4.0}}}}", "outside the range of motion"),
    ("/**: {ros__parameters: {human: {stature: 1.0}}}", "stature 1.0"),
    ("/**: {ros__parameters: {sim: {dt: '0.01'}}}", "'sim.dt' must be a finite number"),
])
def test_bad_files_fail_naming_the_key(tmp_path, text, word):
    f = tmp_path / "bad.yaml"
    f.write_text(text)
    with pytest.raises(ParameterError) as err:
        Scenario.from_file(f)
    assert word in str(err.value)


def test_missing_file_and_bad_yaml(tmp_path):
    with pytest.raises(ParameterError, match="does not exist"):
        load_params(tmp_path / "nope.yaml")
    (tmp_path / "b.yaml").write_text("a: [1, 2")
    with pytest.raises(ParameterError, match="not valid YAML"):
        load_params(tmp_path / "b.yaml")


def test_reader_types():
    r = ParamReader({"p.n": 3, "p.b": True, "p.s": "x", "p.l": [1, 2]}, "p")
    assert r.integer("n") == 3 and r.boolean("b") is True and r.string("s", choices=["x"]) == "x"
    assert r.numbers("l", length=2) == [1.0, 2.0]
    with pytest.raises(ParameterError, match="'p.b' must be a finite number"):
        r.number("b")
    with pytest.raises(ParameterError, match="'p.s' must be one of"):
        r.string("s", choices=["y"])
    with pytest.raises(ParameterError, match="'p.missing' is required"):
        r.number("missing")


def test_known_keys_are_what_the_reader_read():
    r = ParamReader({"a.x": 1.0, "a.sub.y": 2, "a.typo": 3, "b.z": 0}, "a")
    assert r.number("x") == 1.0 and r.integer("sub.y") == 2 and r.string("w", "d") == "d"
    with pytest.raises(ParameterError) as err:
        r.check_no_unknown()
    assert str(err.value) == "unknown parameter 'a.typo' (known under 'a': sub.y, w, x)"
    r.number("typo")                        # read now: known
    r.check_no_unknown()
    r.check_no_unknown(("x", "sub", "typo"))    # the explicit form (sub-trees) still works


def _configs():
    from fatigue_dhm_ros.core.control.lqp import ControllerConfig
    from fatigue_dhm_ros.core.model.fatigue import FatigueConfig
    from fatigue_dhm_ros.core.model.human import HumanModel
    from fatigue_dhm_ros.core.model.strength import StrengthConfig
    from fatigue_dhm_ros.core.runtime.config_tree import LaunchConfig, RecorderConfig
    from fatigue_dhm_ros.core.simulation.motor_noise import MotorNoiseConfig
    from fatigue_dhm_ros.core.simulation.perturbation import PerturbationSchedule
    from fatigue_dhm_ros.core.simulation.physics import PhysicsConfig
    return [("fatigue", FatigueConfig.from_params, {"fatigue.L_D": 10.0, "fatigue.groups.knee.F": 0.01}),
            ("strength", StrengthConfig.from_params, {"strength.opensim.resolution": 0.02,
                                                      "strength.scale_of.knee_angle_r": 0.9}),
            ("human", HumanModel.from_params, {"human.preset": "female-p50"}),
            ("perturbations", PerturbationSchedule.from_params,
             {"perturbations.names": ["push"], "perturbations.push.frame": "grip_r",
              "perturbations.push.force": [0.0, -10.0, 0.0]}),
            ("launch", LaunchConfig.from_params, {"launch.qos_depth": 10, "launch.executor": "single"}),
            ("recorder", RecorderConfig.from_params, {"recorder.path": "b", "recorder.storage": "sqlite3"}),
            ("physics", PhysicsConfig.from_params, {"physics.friction": 0.8, "sim.dt": 0.005}),
            ("controller", ControllerConfig.from_params, {"controller.frame_tasks": ["hand_l"],
                                                          "controller.tasks.hand_l.kp": 50.0}),
            ("motor_noise", MotorNoiseConfig.from_params, {"motor_noise.constant_of.knee_angle_r": 0.1}),
            ("sim", Scenario.from_params, {"sim.duration": 1.0}),
            ("scenario", Scenario.from_params, {"scenario.description": "d",
                                                "scenario.initial_posture.elbow_flex_r": 0.5})]


@pytest.mark.parametrize("prefix, build, good", _configs(), ids=lambda v: v if isinstance(v, str) else "")
def test_every_reader_knows_what_it_reads_and_names_an_unknown_key(prefix, build, good):
    """Known keys derived from the reads: every key a config reads is accepted, any other
    key under its prefix fails naming it."""
    build(dict(good))
    with pytest.raises(ParameterError, match=f"unknown parameter '{prefix}.no_such_key'"):
        build({**good, f"{prefix}.no_such_key": 1.0})
