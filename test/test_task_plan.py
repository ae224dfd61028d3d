"""The task language: minimum-jerk paths, landmarks, the task section and its validation."""
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from fatigue_dhm_ros.cli import main as cli_main
from fatigue_dhm_ros.core.config.params import ParameterError, load_params
from fatigue_dhm_ros.core.control.min_jerk import min_jerk, min_jerk_rotation, min_jerk_scale
from fatigue_dhm_ros.core.control.task_plan import parse_task
from fatigue_dhm_ros.core.model.anthropometry import DE_LEVA_STATURE_MM, de_leva_table
from fatigue_dhm_ros.core.model.human import build_human
from fatigue_dhm_ros.core.model.landmarks import POINTS, landmarks
from fatigue_dhm_ros.core.runtime.config_tree import ScenarioConfig
from fatigue_dhm_ros.core.runtime.scenario import Scenario
from fatigue_dhm_ros.core.simulation.perturbation import PerturbationSchedule

ROOT = Path(__file__).resolve().parents[1]
FULLER = ROOT / "config" / "fuller_reaching.yaml"
RPR = ROOT / "config" / "reach_push_return.yaml"


@pytest.fixture(scope="module")
def human():
    return build_human(1.75, 75.0, "male")


# --------------------------------------------------------------------------- minimum jerk

def test_min_jerk_against_its_closed_form():
    """Flash & Hogan 1985: peak speed 1.875 D/T at mid-movement, peak acceleration
    10/√3 D/T² at s = 1/2 − √3/6, rest at both ends, and the path is the quintic."""
    p0, p1, T = np.array([0.1, -0.2, 1.0]), np.array([0.6, 0.1, 1.3]), 0.8
    D = p1 - p0
    p, v, a = min_jerk(p0, p1, T, T / 2)
    assert np.allclose(p, p0 + D / 2) and np.allclose(v, 1.875 * D / T) and np.allclose(a, 0, atol=1e-12)
    s_star = 0.5 - math.sqrt(3) / 6
    _, _, a = min_jerk(p0, p1, T, s_star * T)
    assert np.allclose(a, 10 / math.sqrt(3) * D / T ** 2)
    for t in (-0.1, 0.0):
        assert np.allclose(min_jerk(p0, p1, T, t)[0], p0) and not min_jerk(p0, p1, T, t)[1].any()
    for t in (T, T + 1):
        p, v, a = min_jerk(p0, p1, T, t)
        assert np.allclose(p, p1) and not v.any() and not a.any()
    # velocity and acceleration are the time derivatives of the path (central differences)
    h = 1e-6
    for t in np.linspace(0.05, 0.75, 8):
        s, ds, dds = min_jerk_scale(t, T)
        assert ds == pytest.approx((min_jerk_scale(t + h, T)[0] - min_jerk_scale(t - h, T)[0]) / (2 * h), rel=1e-6)
        assert dds == pytest.approx((min_jerk_scale(t + h, T)[1] - min_jerk_scale(t - h, T)[1]) / (2 * h),
                                    rel=1e-5, abs=1e-6)
        x = t / T
        assert s == pytest.approx(10 * x ** 3 - 15 * x ** 4 + 6 * x ** 5)
    with pytest.raises(ValueError):
        min_jerk_scale(0.1, 0.0)


def test_min_jerk_rotation_ends_on_the_target():
    R0 = pin.rpy.rpyToMatrix(0.1, -0.2, 0.3)
    R1 = pin.rpy.rpyToMatrix(-0.4, 0.5, 1.0)
    assert np.allclose(min_jerk_rotation(R0, R1, 1.0, 1.0)[0], R1)
    R, w, _ = min_jerk_rotation(R0, R1, 1.0, 0.5)
    assert np.allclose(pin.log3(R @ R0.T), 0.5 * pin.log3(R1 @ R0.T))
    assert np.allclose(w, 1.875 * pin.log3(R1 @ R0.T))


# --------------------------------------------------------------------------- landmarks

def test_landmarks_against_the_model_definition(human):
    """Shoulder height 0.818 H (Winter 2009, the builder's definition) and the arm length
    = de Leva upper arm + forearm scaled to the stature + hand 0.108 H."""
    lm = landmarks(human)
    H = human.stature
    assert lm.length("shoulder_height") == pytest.approx(0.818 * H, abs=1e-9)
    t, scale = de_leva_table("male"), H * 1000 / DE_LEVA_STATURE_MM["male"]
    arm = (t["upper_arm"].length_mm + t["forearm"].length_mm) / 1000 * scale + 0.108 * H
    assert lm.length("arm_length_r") == pytest.approx(arm, abs=1e-9) == lm.length("arm_length_l")
    assert lm.point("shoulder_r")[1] < 0 < lm.point("shoulder_l")[1]
    assert lm.point("elbow_r")[2] == pytest.approx(lm.length("elbow_height"))
    assert set(lm.points) == set(POINTS)
    with pytest.raises(KeyError, match="unknown landmark 'nose'"):
        lm.point("nose")


def preset_scenario(path, preset):
    flat = {k: v for k, v in load_params(path).items() if not k.startswith("human.")}
    return Scenario.from_params({**flat, "human.preset": preset})


def test_landmark_targets_scale_with_the_operator():
    small, big = preset_scenario(FULLER, "female-p5"), preset_scenario(FULLER, "male-p95")
    assert small.human.stature < big.human.stature
    for sc in (small, big):
        lm = sc.task.landmarks
        distal = sc.task.targets[0]["hand_r"].position
        assert np.allclose(distal, lm.point("shoulder_r") + [lm.length("arm_length_r"), 0, 0])


def test_a_target_in_world_coordinates_is_that_point():
    """`origin: world` + `offset` (m): the same target as the landmark form names, for one operator."""
    sc = Scenario.from_file(FULLER)
    distal = sc.task.targets[0]["hand_r"].position
    flat = load_params(FULLER)
    flat.pop("task.distal.hand_r.scaled_offset")
    flat.update({"task.distal.hand_r.origin": "world", "task.distal.hand_r.offset": [float(x) for x in distal]})
    assert np.allclose(Scenario.from_params(flat).task.targets[0]["hand_r"].position, distal, atol=1e-12)


# --------------------------------------------------------------------------- task section

def flat_of(path, **over):
    flat = load_params(path)
    flat.update(over)
    return flat


def test_task_section_timing_and_state():
    sc = Scenario.from_file(RPR)
    spec = sc.task.spec
    assert [p.name for p in spec.phases] == ["reach", "push", "return", "rest"]
    assert spec.cycle_steps == 1000 and spec.end_step == 120000 and sc.steps == 120000
    assert spec.task_state(0).tolist() == [0, 0, 0]
    assert np.allclose(spec.task_state(1000 + 150 + 37), [1, 1, 0.37])
    assert spec.locate(999) == (0, 3, 3, 399)
    # the run ends with the cycles when they end before sim.duration
    assert Scenario.from_file(RPR, {"task.cycles": 2}).steps == 2000


def test_task_force_is_part_of_the_external_wrench():
    flat = flat_of(RPR)
    sched = ScenarioConfig.from_params(flat).perturbation_schedule()
    assert sched.bodies == ("grip_r", "grip_l")
    assert PerturbationSchedule.from_params(flat).bodies == ("grip_r", "grip_l")   # the same frames
    assert not PerturbationSchedule.from_params(flat).wrenches(3.0).any()   # perturbations.* alone: no task
    row = sched.bodies.index("grip_r")
    w = lambda t: sched.wrenches(t)[row]   # noqa: E731
    assert not w(1.0).any()                                 # reaching: no force
    assert w(1.5 + 0.15)[0] == pytest.approx(-20.0)         # half-way up the 0.3 s ramp
    assert np.allclose(w(3.0), [-40, 0, 0, 0, 0, 0])
    assert w(1.5 + 3.0 - 0.15)[0] == pytest.approx(-20.0)   # release
    assert np.allclose(w(10 + 3.0), w(3.0))                 # every cycle
    assert not sched.wrenches(1200.0 + 3.0).any()           # after the 120 cycles


BAD = [
    ("out of reach", {"task.distal.hand_r.scaled_offset": [1.05, 0.0, 0.0]}, "task.distal.hand_r",
     "out of reach"),
    ("zero duration", {"task.proximal.duration": 0.0}, "task.proximal.duration", "> 0"),
    ("negative duration", {"task.distal.duration": -1.0}, "task.distal.duration", "> 0"),
    ("unknown hand", {"task.distal.hand_x.origin": "shoulder_r"}, "task.distal.hand_x", "unknown hand"),
    ("unknown landmark", {"task.distal.hand_r.origin": "nose"}, "task.distal.hand_r.origin", "unknown landmark"),
    ("unknown body", {"task.distal.force.frame": "tail", "task.distal.force.magnitude": 5.0,
                      "task.distal.force.direction": [0, 0, -1]}, "task.distal.force.frame", "no body"),
    ("force without frame", {"task.distal.force.magnitude": 5.0, "task.distal.force.direction": [0, 0, -1]},
     "task.distal.force.frame", "required"),
    ("unknown phase in cycle", {"task.cycle": ["distal", "middle"]}, "task.cycle", "unknown phase 'middle'"),
    ("unknown key", {"task.distal.speed": 2.0}, "task.distal.speed", "unknown parameter"),
    ("unknown axis", {"controller.tasks.elbow_r.axes": ["up"]}, "controller.tasks.elbow_r.axes", "axes must be"),
    ("axis twice", {"controller.tasks.elbow_r.axes": ["z", "z"]}, "controller.tasks.elbow_r.axes", "distinct"),
    ("no axis", {"controller.tasks.elbow_r.axes": []}, "controller.tasks.elbow_r.axes", "axes must be"),
    ("orientation of a partial task", {"controller.tasks.elbow_r.orientation_weight": 1.0},
     "controller.tasks.elbow_r.orientation_weight", "some axes only"),
    ("CoM target and offset", {"controller.tasks.com.target": [0.0, 0.0, 1.0],
                               "controller.tasks.com.offset": [0.03, 0.0, 0.0]},
     "controller.tasks.com.target", "exclude each other"),
    ("CoM offset of 2 numbers", {"controller.tasks.com.offset": [0.03, 0.0]}, "controller.tasks.com.offset",
     "3 numbers"),
]


@pytest.mark.parametrize("label, over, key, what", BAD, ids=[b[0] for b in BAD])
def test_bad_task_files_fail_naming_the_key(label, over, key, what):
    with pytest.raises(ParameterError) as err:
        Scenario.from_params(flat_of(FULLER, **over))
    assert f"'{key}" in str(err.value) and what in str(err.value)


def test_a_task_without_phases_is_refused():
    with pytest.raises(ParameterError, match="task.phases"):
        parse_task({"task.cycles": 3}, 0.01, ["hand_r"])


def test_simulate_refuses_a_bad_task_file_with_exit_2_and_writes_nothing(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(FULLER.read_text().replace("scaled_offset: [1.0, 0.0, 0.0]\n",
                                              "scaled_offset: [1.2, 0.0, 0.0]\n", 1))
    bag = tmp_path / "bag"
    res = subprocess.run([sys.executable, "-m", "fatigue_dhm_ros.cli", "simulate", str(bad), "--bag", str(bag),
                          "--quiet"], capture_output=True, text=True, timeout=120)
    assert res.returncode == 2 and "task.distal.hand_r" in res.stderr and "out of reach" in res.stderr
    assert not bag.exists()


def _nested_file(path, flat_overrides):
    """FULLER as a ros__parameters file with dotted keys set (the file a user would write)."""
    import yaml

    doc = yaml.safe_load(FULLER.read_text())
    params = doc["/**"]["ros__parameters"]
    for key, value in flat_overrides.items():
        node = params
        *parents, leaf = key.split(".")
        for p in parents:
            node = node.setdefault(p, {})
        node[leaf] = value
    path.write_text(yaml.safe_dump(doc))
    return path


ISSUE_CLASSES = ("out of reach", "zero duration", "negative duration", "unknown hand", "unknown landmark",
                 "unknown body", "force without frame", "unknown phase in cycle")


@pytest.mark.parametrize("command", ["simulate", "launch"])
def test_every_bad_task_class_exits_2_before_anything_runs(tmp_path, command, capsys):
    """Issue #11's classes of bad task files, through the command line a user runs: exit 2, one
    line naming the key, no bag (launch checks the file before it starts a process)."""
    cases = [b for b in BAD if b[0] in ISSUE_CLASSES]
    assert len(cases) == len(ISSUE_CLASSES)
    for i, (label, over, key, what) in enumerate(cases):
        bad = _nested_file(tmp_path / f"{label.replace(' ', '_')}.yaml", over)
        bag = tmp_path / f"bag_{bad.stem}"
        argv = [command, str(bad), "--duration", "0.2", "--bag", str(bag)]
        if i == 0:    # the console command once; the others through its main() in this process (3-6 s less each)
            res = subprocess.run([sys.executable, "-m", "fatigue_dhm_ros.cli", *argv], capture_output=True, text=True,
                                 timeout=120)
            code, err = res.returncode, res.stderr
        else:
            code, err = cli_main(argv), capsys.readouterr().err
        assert code == 2, (label, err)
        lines = err.strip().splitlines()
        assert len(lines) == 1 and f"'{key}" in lines[0] and what in lines[0], (label, err)
        assert not bag.exists(), label


def test_runner_references_follow_the_minimum_jerk_path_and_hold(human):
    """References from where the frame is at the phase start to the target (position and
    orientation), then held by a phase that does not name the frame."""
    from fatigue_dhm_ros.core.control.task_plan import TaskPlan, TaskRunner

    flat = {"task.phases": ["go", "stay"], "task.go.duration": 1.0, "task.stay.duration": 0.5,
            "task.go.hand_r.origin": "shoulder_r", "task.go.hand_r.scaled_offset": [0.5, 0.0, 0.0],
            "task.go.hand_r.orientation_rpy": [0.0, -1.2, 0.0], "task.go.hand_r.move_time": 0.8}
    plan = TaskPlan.build(parse_task(flat, 0.01, ["hand_r"]), human, {"hand_r": "grip_r"})
    q0 = human.standing_configuration({})
    runner = TaskRunner(plan, human, q0)
    start = human.frame_position(q0, "grip_r")
    target = plan.targets[0]["hand_r"]
    p, v, a, R = runner.update(0, q0)["hand_r"]
    assert np.allclose(p, start) and not v.any()
    p, v, a, R = runner.update(40, q0)["hand_r"]            # mid-movement: s = 1/2, peak speed
    assert np.allclose(p, (start + target.position) / 2) and np.allclose(v, 1.875 * (target.position - start) / 0.8)
    p, v, a, R = runner.update(90, q0)["hand_r"]            # after move_time: at the target
    assert np.allclose(p, target.position) and not v.any() and np.allclose(R, target.rotation)
    p, v, a, R = runner.update(120, q0)["hand_r"]           # the next phase holds it
    assert np.allclose(p, target.position) and np.allclose(R, target.rotation)


def test_the_com_offset_is_relative_to_this_operators_standing_com():
    """controller.tasks.com.offset: the CoM target is the operator's own CoM in the initial
    posture (the `com` landmark when standing) plus the offset, for any stature."""
    from fatigue_dhm_ros.core.control import LQPController

    for stature, mass in ((1.75, 75.0), (1.55, 52.0)):
        h = build_human(stature, mass, "male")
        ctl = LQPController.from_params({"controller.tasks.com.offset": [0.035, 0.0, -0.01]}, h)
        want = landmarks(h).point("com") + np.array([0.035, 0.0, -0.01])
        np.testing.assert_allclose(ctl.com_task.target, want, atol=1e-12)
