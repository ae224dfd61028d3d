"""The digital human against independent numbers: de Leva fractions, hand statics, scaling."""
import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from conftest import fatigue_dhm_command

from fatigue_dhm_ros.cli import main as cli_main
from fatigue_dhm_ros.core.config.params import ParameterError
from fatigue_dhm_ros.core.model import names
from fatigue_dhm_ros.core.model.anthropometry import ANSUR_II_PRESETS, de_leva_table
from fatigue_dhm_ros.core.model.human import G, HumanModel, HumanModelError, build_human, build_preset, mass_pct_total

VENV_BIN = Path(sys.executable).parent


@pytest.fixture(scope="module")
def human():
    return build_human(1.80, 80.0, "male")


def body_mass_at(human, coordinate):
    """Mass of the body moved by a joint (pinocchio merges fixed frames into it)."""
    return human.model.inertias[human.model.getJointId(coordinate)].mass


def test_coordinates_and_counts(human):
    m = human.model
    assert m.nq == 7 + 36 and m.nv == 6 + 36
    assert {m.names[j] for j in range(2, m.njoints)} == set(names.COORDINATES)
    assert len(set(human.coord_v_idx)) == 36 and min(human.coord_v_idx) == 6
    assert np.all(human.lower < human.upper)
    assert np.all(human.effort_limit > 0) and np.all(human.velocity_limit > 0)


@pytest.mark.parametrize("sex", ["male", "female"])
def test_total_and_segment_masses_match_de_leva(sex):
    h = build_human(1.70, 68.0, sex)
    assert sum(i.mass for i in h.model.inertias) == pytest.approx(68.0, abs=1e-9)
    t = de_leva_table(sex)
    total = mass_pct_total(t)
    assert total == pytest.approx(100.0, abs=0.02)  # de Leva's fractions, both sides counted
    frac = {seg: t[seg].mass_pct / total for seg in t}
    expected = {
        "root_joint": frac["lower_trunk"],
        "arm_rot_r": frac["upper_arm"], "pro_sup_l": frac["forearm"], "wrist_dev_r": frac["hand"],
        "hip_rotation_l": frac["thigh"], "knee_angle_r": frac["shank"], "subtalar_angle_l": frac["foot"],
        "neck_rotation": frac["head"],
    }
    for joint, f in expected.items():
        assert h.model.inertias[h.model.getJointId(joint)].mass == pytest.approx(68.0 * f, rel=1e-12), joint
    # trunk: middle + upper trunk, the upper trunk shared with the two shoulder girdles
    torso = body_mass_at(h, "lumbar_rotation") + body_mass_at(h, "sc_protraction_r") + \
        body_mass_at(h, "sc_protraction_l")
    assert torso == pytest.approx(68.0 * (frac["middle_trunk"] + frac["upper_trunk"]), rel=1e-12)


def test_standing_com_height_and_feet_on_floor(human):
    q = human.standing_configuration()
    com = human.com(q)
    assert 0.53 <= com[2] / human.stature <= 0.58
    z = [human.frame_position(q, names.corner_frame(s, c))[2] for s in names.SIDES for c in names.FOOT_CORNERS]
    assert np.allclose(z, 0.0, atol=1e-12)
    # CoM above the support rectangle
    xs = [human.frame_position(q, names.corner_frame("r", c))[0] for c in names.FOOT_CORNERS]
    assert min(xs) < com[0] < max(xs)


def test_arm_span_within_five_percent_of_stature(human):
    q = human.standing_configuration({"arm_add_r": -math.pi / 2, "arm_add_l": -math.pi / 2})
    span = np.linalg.norm(human.frame_position(q, "fingertip_l") - human.frame_position(q, "fingertip_r"))
    assert abs(span / human.stature - 1) < 0.05


def test_sign_conventions_follow_opensim(human):
    q0 = human.standing_configuration()
    hand0 = human.frame_position(q0, "grip_r")

    def moved(coord, angle, frame="grip_r"):
        return human.frame_position(human.standing_configuration({coord: angle}), frame) - \
            human.frame_position(q0, frame)

    assert moved("arm_flex_r", 0.5)[0] > 0.05          # flexion: hand forward
    assert moved("arm_add_r", -0.5)[1] < -0.05         # abduction (negative adduction): right hand to the right
    assert moved("arm_add_l", -0.5, "grip_l")[1] > 0.05  # left abduction: to the left
    assert moved("elbow_flex_r", 1.0)[0] > 0.05        # elbow flexion: hand forward
    assert moved("hip_flexion_r", 0.5, "sole_r")[0] > 0.05
    assert moved("knee_angle_r", 0.5, "sole_r")[0] < -0.05   # knee flexion positive (Rajagopal)
    assert moved("lumbar_extension", 0.3, "head")[0] < -0.05
    qe = human.standing_configuration({"elbow_flex_r": math.pi / 2})
    qi = human.standing_configuration({"elbow_flex_r": math.pi / 2, "arm_rot_r": 0.5})
    # internal rotation: medial
    assert (human.frame_position(qi, "grip_r") - human.frame_position(qe, "grip_r"))[1] > 0.05
    assert np.allclose(hand0[2], human.frame_position(q0, "grip_r")[2])


def test_gravity_torque_at_shoulder_equals_hand_calculation(human):
    """Arm abducted to horizontal: shoulder abduction torque = Σ m g d from the de Leva table."""
    q = human.standing_configuration({"arm_add_r": -math.pi / 2})
    g = pin.computeGeneralizedGravity(human.model, human.data, q)
    t = de_leva_table("male")
    scale = 1800.0 / 1741.0
    L = {k: t[k].length_mm / 1000 * scale for k in ("upper_arm", "forearm", "hand")}
    m = {k: t[k].mass_pct / mass_pct_total(t) * 80.0 for k in L}
    lever = {
        "upper_arm": t["upper_arm"].com_pct / 100 * L["upper_arm"],
        "forearm": L["upper_arm"] + t["forearm"].com_pct / 100 * L["forearm"],
        "hand": L["upper_arm"] + L["forearm"] + t["hand"].com_pct / 100 * L["hand"],
    }
    expected = sum(m[k] * G * lever[k] for k in L)
    i = names.COORDINATES.index("arm_add_r")
    # holding the arm up needs abduction, i.e. a negative arm_add torque
    assert g[human.coord_v_idx[i]] == pytest.approx(-expected, rel=1e-9)


def test_segment_lengths_scale_with_stature():
    small, tall = build_human(1.60, 70.0, "male"), build_human(1.90, 70.0, "male")

    def joint_distance(h, a, b):
        q = h.standing_configuration()
        pin.forwardKinematics(h.model, h.data, q)
        return np.linalg.norm(h.data.oMi[h.model.getJointId(a)].translation -
                              h.data.oMi[h.model.getJointId(b)].translation)

    for a, b in [("arm_flex_r", "elbow_flex_r"), ("hip_flexion_l", "knee_angle_l"),
                 ("knee_angle_r", "ankle_angle_r"), ("elbow_flex_l", "wrist_flex_l")]:
        assert joint_distance(tall, a, b) / joint_distance(small, a, b) == pytest.approx(1.90 / 1.60, rel=1e-12)


@pytest.mark.parametrize("preset", sorted(ANSUR_II_PRESETS))
def test_presets(preset):
    h = build_preset(preset)
    stature, mass, _b, sex = ANSUR_II_PRESETS[preset]
    assert (h.stature, h.mass, h.sex) == (stature, mass, sex)


@pytest.mark.parametrize("kwargs, word", [
    ({"stature": 2.5, "mass": 80, "sex": "male"}, "stature 2.5"),
    ({"stature": 1.75, "mass": 20, "sex": "male"}, "mass 20"),
    ({"stature": 1.75, "mass": 80, "sex": "robot"}, "sex 'robot'"),
])
def test_bad_operator_is_named(kwargs, word):
    with pytest.raises(HumanModelError, match=word):
        build_human(**kwargs)
    with pytest.raises(HumanModelError, match="preset 'male-p99'"):
        build_preset("male-p99")


def test_from_params_names_bad_keys():
    with pytest.raises(ParameterError, match="human.height"):
        HumanModel.from_params({"human.height": 1.8})
    with pytest.raises(ParameterError, match="stature 3"):
        HumanModel.from_params({"human.stature": 3.0})
    assert HumanModel.from_params({"human.preset": "female-p50"}).sex == "female"


def test_cli_writes_urdf_that_urdfdom_pinocchio_and_mujoco_load(tmp_path):
    out = tmp_path / "human.urdf"
    r = subprocess.run([*fatigue_dhm_command(), "model", "--stature", "1.80", "--mass", "80",
                        "--sex", "male", "-o", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    check = shutil.which("check_urdf", path=str(VENV_BIN)) or shutil.which("check_urdf")
    assert check, "urdfdom's check_urdf is installed with pin"
    r = subprocess.run([check, str(out)], capture_output=True, text=True)
    assert r.returncode == 0 and "Successfully Parsed XML" in r.stdout, r.stdout + r.stderr
    model = pin.buildModelFromUrdf(str(out), pin.JointModelFreeFlyer())
    assert model.nv == 42
    assert sum(i.mass for i in model.inertias) == pytest.approx(80.0, abs=1e-9)
    mujoco = pytest.importorskip("mujoco")
    mj = mujoco.MjModel.from_xml_path(str(out))
    assert mj.njnt == 36
    assert mj.body_mass.sum() == pytest.approx(80.0, abs=1e-4)  # MuJoCo floors massless links at 1e-6 kg


def test_cli_preset_and_bad_input_write_nothing(tmp_path, capsys):
    exe = fatigue_dhm_command()
    out = tmp_path / "p.urdf"
    assert subprocess.run([*exe, "model", "--preset", "female-p95", "-o", str(out)]).returncode == 0
    assert out.read_text().count('type="revolute"') == 36
    for bad in (["--stature", "0.5"], ["--mass", "400"], ["--sex", "x"], ["--preset", "giant"]):
        target = tmp_path / "bad.urdf"     # the same command, in this process (an interpreter start costs 2-4 s)
        try:
            code = cli_main(["model", *bad, "-o", str(target)])
        except SystemExit as stop:       # argparse's own errors (a --sex outside its choices)
            code = stop.code
        assert code == 2 and "error" in capsys.readouterr().err and not target.exists(), bad


def test_model_states_the_defaults_it_used(tmp_path, capsys):
    """Issue 23.13: `model` silently built a man when --sex was not given. The help and the
    output now name every default used; --sex beside --preset is refused (the preset has its own)."""
    from fatigue_dhm_ros import cli
    out = tmp_path / "h.urdf"
    assert cli.main(["model", "--stature", "1.62", "-o", str(out)]) == 0
    assert ": male, 1.620 m, 75.0 kg, 36 actuated coordinates (defaults: mass 75.0, sex male)" in \
        capsys.readouterr().out
    assert cli.main(["model", "--stature", "1.62", "--mass", "60", "--sex", "female", "-o", str(out)]) == 0
    assert "(defaults:" not in capsys.readouterr().out
    assert cli.main(["model", "-o", "-"]) == 0
    captured = capsys.readouterr()
    assert "<robot" in captured.out
    assert "(defaults: stature 1.75, mass 75.0, sex male)" in captured.err
    assert cli.main(["model", "--preset", "female-p50", "--sex", "male", "-o", str(out)]) == 2
    assert "give either --preset or --sex" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        cli.main(["model", "--help"])
    assert "(default male)" in " ".join(capsys.readouterr().out.split())
