"""Seeing the operator: the URDF's visual shapes (no inertia changed, feet = contact soles) and the
/tf transforms (every link equals Pinocchio's placement; one chain composed by hand)."""
import math
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from fatigue_dhm_ros.core.model import names
from fatigue_dhm_ros.core.model.human import SEGMENT_DENSITY, build_human
from fatigue_dhm_ros.core.viz.tf import TfTree

VENV_BIN = Path(sys.executable).parent


@pytest.fixture(scope="module")
def human():
    return build_human(1.80, 80.0, "male")


def random_q(human, seed):
    rng = np.random.default_rng(seed)
    q = human.standing_configuration()
    q[:3] += rng.normal(0, 0.3, 3)
    quat = rng.normal(size=4)
    q[3:7] = quat / np.linalg.norm(quat)
    q[human.coord_q_idx] = rng.uniform(human.lower, human.upper)
    return q


def as_matrix(t, quat):
    m = np.eye(4)
    m[:3, :3] = pin.Quaternion(quat[3], *quat[:3]).toRotationMatrix()   # w x y z constructor
    m[:3, 3] = t
    return m


def world_placements(tree, q):
    """Every frame's pose in the world, chaining /tf and /tf_static as a TF listener would."""
    edges = {c: (p, as_matrix(t, r)) for (p, c), t, r in zip(tree.pairs, *tree.moving(q))}
    edges.update({s.child: (s.parent, as_matrix(s.translation, s.rotation)) for s in tree.static()})
    out = {tree.world_frame: np.eye(4)}

    def pose(frame):
        if frame not in out:
            parent, m = edges[frame]
            out[frame] = pose(parent) @ m
        return out[frame]
    for frame in edges:
        pose(frame)
    return out


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_tf_of_every_link_equals_pinocchio_placement(human, seed):
    q = random_q(human, seed)
    tree = TfTree.of_human(human, prefix="op1/")
    poses = world_placements(tree, q)
    pin.framesForwardKinematics(human.model, human.data, q)
    links = [link.get("name") for link in ET.fromstring(human.urdf).iter("link")]
    assert len(poses) == len(links) + 1
    for link in links:
        want = human.data.oMf[human.model.getFrameId(link, pin.BODY)].homogeneous
        np.testing.assert_allclose(poses["op1/" + link], want, atol=1e-12, err_msg=link)


def rot(axis, angle):
    """Rodrigues' formula."""
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


def test_right_leg_chain_composed_by_hand(human):
    """pelvis -> hip (3) -> knee -> ankle, subtalar -> sole: URDF origins and axes read from the text,
    each joint T(origin)·R(axis, q), multiplied out with numpy only."""
    q = random_q(human, 7)
    joints = {j.get("name"): j for j in ET.fromstring(human.urdf).iter("joint")}

    def xyz(j, tag, attr="xyz"):
        return np.array([float(v) for v in j.find(tag).get(attr).split()])
    m = np.eye(4)
    m[:3, :3] = pin.Quaternion(q[6], q[3], q[4], q[5]).toRotationMatrix()
    m[:3, 3] = q[:3]
    for name in [c + "_r" for c in names.LEG] + ["sole_weld_r"]:
        j = joints[name]
        step = np.eye(4)
        step[:3, 3] = xyz(j, "origin")
        if j.get("type") == "revolute":
            angle = q[human.coord_q_idx[names.COORDINATES.index(name)]]
            step[:3, :3] = rot(xyz(j, "axis"), angle)
        m = m @ step
    poses = world_placements(TfTree.of_human(human), q)
    np.testing.assert_allclose(poses["sole_r"], m, atol=1e-12)
    np.testing.assert_allclose(m[:3, 3], human.frame_position(q, "sole_r"), atol=1e-12)


def strip_visuals(urdf):
    return re.sub(r"<visual>.*?</visual>", "", urdf)


def test_visuals_change_no_inertia_in_pinocchio_and_mujoco(human, tmp_path):
    assert human.urdf.count("<visual>") >= 20
    bare = pin.buildModelFromXML(strip_visuals(human.urdf), pin.JointModelFreeFlyer())
    for a, b in zip(human.model.inertias, bare.inertias):
        np.testing.assert_array_equal(a.matrix(), b.matrix())
    mujoco = pytest.importorskip("mujoco")
    paths = {}
    for key, text in (("visual", human.urdf), ("bare", strip_visuals(human.urdf))):
        paths[key] = tmp_path / f"{key}.urdf"
        paths[key].write_text(text)
    with_visual, without = (mujoco.MjModel.from_xml_path(str(paths[k])) for k in ("visual", "bare"))
    np.testing.assert_array_equal(with_visual.body_mass, without.body_mass)
    np.testing.assert_array_equal(with_visual.body_inertia, without.body_inertia)
    check = shutil.which("check_urdf", path=str(VENV_BIN)) or shutil.which("check_urdf")
    if check:
        res = subprocess.run([check, str(paths["visual"])], capture_output=True, text=True)
        assert res.returncode == 0 and "Successfully Parsed XML" in res.stdout, res.stdout + res.stderr


def visuals(human, link):
    elem = next(e for e in ET.fromstring(human.urdf).iter("link") if e.get("name") == link)
    out = []
    for v in elem.iter("visual"):
        origin = np.array([float(x) for x in v.find("origin").get("xyz").split()])
        geom = v.find("geometry")[0]
        out.append((geom.tag, {k: np.array([float(x) for x in val.split()]) for k, val in geom.attrib.items()},
                    origin))
    return out


@pytest.mark.parametrize("side", names.SIDES)
def test_foot_box_sole_is_the_contact_rectangle(human, side):
    ((tag, attrs, centre),) = visuals(human, f"foot_{side}")
    assert tag == "box"
    half = attrs["size"] / 2
    bottom = {(sx, sy): centre + np.array([sx * half[0], sy * half[1], -half[2]]) for sx in (-1, 1) for sy in (-1, 1)}
    q = human.standing_configuration()
    pin.framesForwardKinematics(human.model, human.data, q)
    foot = human.data.oMf[human.model.getFrameId(f"foot_{side}", pin.BODY)]
    corners = [foot.actInv(human.data.oMf[human.frame_id(names.corner_frame(side, c))]).translation
               for c in names.FOOT_CORNERS]
    for corner in corners:   # each contact corner is a bottom corner of the box
        assert min(np.linalg.norm(corner - b) for b in bottom.values()) < 1e-12, corner
    assert len({tuple(np.round(c, 12)) for c in corners}) == 4


def test_visual_sizes_hold_the_segment_mass(human):
    """Cylinder and head-sphere volumes times Dempster's density give back de Leva's masses."""
    for link, seg in (("humerus_r", "upper_arm"), ("forearm_l", "forearm"), ("femur_r", "thigh"), ("tibia_l", "shank")):
        cyl = next(a for tag, a, _ in visuals(human, link) if tag == "cylinder")
        volume = math.pi * cyl["radius"][0] ** 2 * cyl["length"][0]
        assert volume * SEGMENT_DENSITY[seg] == pytest.approx(human.segment_mass[seg], rel=1e-12), link
        np.testing.assert_allclose(cyl["length"][0], human.geometry["lengths"][seg], rtol=1e-12)
    ((tag, sphere, _),) = visuals(human, "head_neck")
    assert 4 / 3 * math.pi * sphere["radius"][0] ** 3 * SEGMENT_DENSITY["head"] == pytest.approx(
        human.segment_mass["head"], rel=1e-12)
    ((tag, box, _),) = visuals(human, "pelvis")
    assert box["size"][1] == pytest.approx(0.191 * 1.80)      # Winter's hip breadth 0.191 H
    assert np.prod(box["size"]) * SEGMENT_DENSITY["lower_trunk"] == pytest.approx(human.segment_mass["lower_trunk"])
