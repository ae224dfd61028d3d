"""Parametric digital human: (stature, mass, sex) -> URDF text and a pinocchio.Model.

Segments, masses, centres of mass and radii of gyration come from de Leva 1996
(core/model/anthropometry.py), lengths scaled by stature / reference stature, masses by body
mass. All link frames are parallel to the world frame in the zero posture (standing,
arms hanging, palms facing the thighs): x forward, y left, z up. Multi-DoF joints are
chains of revolute joints through massless links, in the order OpenSim's CustomJoints
use (e.g. shoulder: arm_flex, arm_add, arm_rot), with the axes mapped from OpenSim's
frame (X forward, Y up, Z right) to ours (x forward, z up, -y right); so signs are
OpenSim's (Rajagopal et al. 2016): arm_add > 0 is adduction, knee_angle > 0 flexion,
ankle_angle > 0 dorsiflexion, arm_rot > 0 internal rotation, pro_sup > 0 supination
(0 = neutral, thumb forward), sc_elevation > 0 elevation, sc_protraction > 0 protraction.
The pelvis (lower trunk, de Leva OMPH→MIDH) is the free-floating base; its frame
origin is the mid-point of the hip joint centres (MIDH).

Simplifications, as OpenSim's full-body models make them too: joint axes are the
anatomical axes of the zero posture; the subtalar axis is taken horizontal and forward
(Rajagopal's is oblique); the ankle and subtalar centres coincide. Collision shapes
are left out (contacts are the sole corner points).

Visual shapes (for RViz/Foxglove; they change no inertia): each limb segment is a cylinder
along its length with a sphere at its proximal joint, the radius that of a uniform
cylinder of the segment's mass and length at Dempster's (1955) segment density
(:data:`SEGMENT_DENSITY`); the head a sphere of its volume; trunk segments boxes of their
volume, the pelvis and middle trunk as wide as the hips (0.191 H, Winter 2009 Fig. 4.1),
the thorax as wide as the distance between the shoulder (GH) centres; each foot a box whose sole is
exactly the contact rectangle (its four corners are the contact corners), ankle high.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from ...errors import FatigueDHMError
from ..config.params import ParameterError, ParamReader
from . import names
from .anthropometry import (
    ANSUR_II_PRESETS,
    BILATERAL,
    DE_LEVA_STATURE_MM,
    MASS_RANGE_KG,
    SEXES,
    STATURE_RANGE_M,
    de_leva_table,
)
from .constants import G
from .contacts import CONTACT_TYPES, DEFAULT_CONTACTS
from .names import base_name

DEG = math.pi / 180.0


class HumanModelError(FatigueDHMError, ValueError):
    """Bad operator parameters (stature, mass, sex, preset); the message names the value."""


# Range of motion, degrees (lower, upper) in OpenSim signs. Source: American Academy of
# Orthopaedic Surgeons (1965) "Joint motion: method of measuring and recording", normal
# adult values as tabulated by Greene & Heckman (1994) "The Clinical Measurement of Joint
# Motion", AAOS. Shoulder girdle: clavicle elevation and retraction of some 10-30° during
# arm elevation (Ludewig et al. 2009, J Bone Joint Surg Am 91:378), widened to the active
# shrug and protraction ranges (a modelling choice).
ROM_DEG = {
    "lumbar_extension": (-80, 25),    # thoracolumbar flexion 80, extension 25
    "lumbar_bending": (-35, 35),      # lateral bending 35
    "lumbar_rotation": (-45, 45),     # rotation 45
    "neck_flexion": (-45, 45),        # cervical flexion 45, extension 45
    "neck_bending": (-45, 45),        # lateral bending 45
    "neck_rotation": (-60, 60),       # rotation 60
    "sc_elevation": (-10, 40),
    "sc_protraction": (-25, 25),
    "arm_flex": (-60, 180),           # extension 60, flexion 180
    "arm_add": (-180, 45),            # abduction 180, adduction 45
    "arm_rot": (-90, 70),             # external 90, internal 70
    "elbow_flex": (0, 150),           # flexion 150
    "pro_sup": (-80, 80),             # pronation 80, supination 80
    "wrist_flex": (-70, 80),          # extension 70, flexion 80
    "wrist_dev": (-20, 30),           # radial 20, ulnar 30
    "hip_flexion": (-30, 120),        # extension 30, flexion 120
    "hip_adduction": (-45, 30),       # abduction 45, adduction 30
    "hip_rotation": (-45, 45),        # external 45, internal 45
    "knee_angle": (0, 135),           # flexion 135
    "ankle_angle": (-50, 20),         # plantarflexion 50, dorsiflexion 20
    "subtalar_angle": (-15, 35),      # eversion 15, inversion 35
}

# Velocity limits, rad/s. Hip, knee, ankle: the zero-torque velocity of Anderson et al.
# 2007's concentric curve, ω_max = 2·C4·C5/(3·C4 − C5), young men (hip extension 6.5,
# knee extension 20.0 rad/s); where 3·C4 ≤ C5 (ankle) the curve has no zero and the
# knee value is used. Upper body: 20 rad/s, a modelling bound, not a measured maximum:
# far above what workstation tasks reach, below ballistic sport (shoulder internal rotation
# peaks near 120 rad/s in baseball pitching, Fleisig et al. 1996, Sports Med 21:421).
# Used as a divergence guard and a QP limit.
VELOCITY_LIMIT = {
    "hip": 6.5, "knee": 20.0, "ankle": 20.0, "upper": 20.0,
}

# Effort limits, as a fraction of m·g·H (the normalisation of Anderson et al. 2007).
# Largest published maxima of any direction, normalised by the source subject's m·g·H:
# hip/knee/ankle from Anderson 2007 C1 (hip ext .161, knee ext .163, ankle PF .095);
# upper body from the RBDL "Gymnast" set (69.6 kg, 1.732 m, m·g·H = 1182.6 N·m;
# REFERENCES.md §3): lumbar ext 687.9, shoulder ext 127.4, elbow flex 101.4, pro/sup
# 13.5, wrist flex 39.2 N·m. Neck, girdle and subtalar (no source found) take 2× the
# hand/forearm order of magnitude: stated modelling choices, not data.
EFFORT_FRACTION = {
    "lumbar": 0.582, "neck": 0.05, "sc": 0.05, "arm": 0.108, "elbow": 0.086,
    "pro_sup": 0.0114, "wrist": 0.0331, "hip": 0.161, "knee": 0.163, "ankle": 0.095,
    "subtalar": 0.04,
}

AXES = {
    # coordinate: (axis right side, axis left side), our frame
    "lumbar_extension": ((0, -1, 0),) * 2,
    "lumbar_bending": ((1, 0, 0),) * 2,
    "lumbar_rotation": ((0, 0, 1),) * 2,
    "neck_flexion": ((0, 1, 0),) * 2,
    "neck_bending": ((1, 0, 0),) * 2,
    "neck_rotation": ((0, 0, 1),) * 2,
    "sc_elevation": ((-1, 0, 0), (1, 0, 0)),
    "sc_protraction": ((0, 0, 1), (0, 0, -1)),
    "arm_flex": ((0, -1, 0),) * 2,
    "arm_add": ((1, 0, 0), (-1, 0, 0)),
    "arm_rot": ((0, 0, 1), (0, 0, -1)),
    "elbow_flex": ((0, -1, 0),) * 2,
    "pro_sup": ((0, 0, -1), (0, 0, 1)),
    "wrist_flex": ((1, 0, 0), (-1, 0, 0)),
    "wrist_dev": ((0, 1, 0),) * 2,
    "hip_flexion": ((0, -1, 0),) * 2,
    "hip_adduction": ((1, 0, 0), (-1, 0, 0)),
    "hip_rotation": ((0, 0, 1), (0, 0, -1)),
    "knee_angle": ((0, 1, 0),) * 2,
    "ankle_angle": ((0, -1, 0),) * 2,
    "subtalar_angle": ((1, 0, 0), (-1, 0, 0)),
}


def mass_pct_total(table) -> float:
    """Sum of the segment mass percentages, bilateral segments twice (≈ 100)."""
    return sum(s.mass_pct * (2 if k in BILATERAL else 1) for k, s in table.items())


def joint_family(coordinate: str) -> str:
    """Group used for effort and velocity limits ('arm', 'hip', 'lumbar', ...)."""
    b = base_name(coordinate)
    for prefix in ("lumbar", "neck", "sc", "arm", "elbow", "pro_sup", "wrist", "hip", "knee",
                   "ankle", "subtalar"):
        if b.startswith(prefix):
            return prefix
    raise KeyError(coordinate)


def _velocity_limit(coordinate: str) -> float:
    fam = joint_family(coordinate)
    if fam in ("hip", "knee", "ankle"):
        return VELOCITY_LIMIT[fam]
    if fam == "subtalar":
        return VELOCITY_LIMIT["ankle"]
    return VELOCITY_LIMIT["upper"]


@dataclass
class Body:
    """A rigid body of the tree: mass kg, CoM m and principal inertia kg·m² in its frame."""

    name: str
    mass: float
    com: tuple
    inertia: tuple  # Ixx, Iyy, Izz


@dataclass
class Geometry:
    """Joint centres and frames of the zero posture, metres, in the pelvis (MIDH) frame."""

    lengths: dict = field(default_factory=dict)
    points: dict = field(default_factory=dict)


# Segment densities, kg/m³: Dempster (1955) as tabulated by Winter (2009) "Biomechanics and
# Motor Control of Human Movement", 4th ed., Table 4.1 (hand 1.16, forearm 1.13, upper arm
# 1.07, foot 1.10, leg 1.09, thigh 1.05, head and neck 1.11, trunk 1.03 g/cm³). Used only to
# size the visual shapes from de Leva's masses and lengths.
SEGMENT_DENSITY = {
    "hand": 1160.0, "forearm": 1130.0, "upper_arm": 1070.0, "foot": 1100.0, "shank": 1090.0,
    "thigh": 1050.0, "head": 1110.0, "lower_trunk": 1030.0, "middle_trunk": 1030.0, "upper_trunk": 1030.0,
}
HIP_WIDTH_H = 0.191   # hip breadth / stature, Winter 2009 Fig. 4.1 (after Drillis & Contini 1966)
SKIN_RGBA = "0.86 0.70 0.58 1"
SOLE_RGBA = "0.25 0.25 0.30 1"


def cylinder_radius(mass: float, length: float, density: float) -> float:
    """Radius of a uniform cylinder of this mass, length and density, m."""
    return math.sqrt(mass / (density * math.pi * length))


def _visual(geometry: str, centre, rgba: str, material: str) -> str:
    return (f'<visual><origin xyz="{_fmt(centre)}" rpy="0 0 0"/><geometry>{geometry}</geometry>'
            f'<material name="{material}"><color rgba="{rgba}"/></material></visual>')


def visual_cylinder(length: float, radius: float, centre, rgba: str = SKIN_RGBA) -> str:
    """A cylinder along the link's z axis."""
    return _visual(f'<cylinder radius="{radius:.17g}" length="{length:.17g}"/>', centre, rgba, "skin")


def visual_sphere(radius: float, centre=(0, 0, 0), rgba: str = SKIN_RGBA) -> str:
    return _visual(f'<sphere radius="{radius:.17g}"/>', centre, rgba, "skin")


def visual_box(size, centre, rgba: str = SKIN_RGBA, material: str = "skin") -> str:
    return _visual(f'<box size="{_fmt(size)}"/>', centre, rgba, material)


# MuJoCo reads this element of a URDF (other parsers ignore it): the massless links of the
# revolute chains get a 1e-6 kg floor there only; pinocchio keeps them massless.
MUJOCO_COMPILER = ('<mujoco><compiler boundmass="1e-6" boundinertia="1e-10" discardvisual="true" '
                   'fusestatic="false"/></mujoco>')


def _fmt(v) -> str:
    return " ".join(f"{x:.17g}" for x in v)


class HumanBuilder:
    """Builds the URDF of one operator from de Leva proportions."""

    def __init__(self, stature: float, mass: float, sex: str, biacromial: float | None = None):
        self.stature, self.mass, self.sex = stature, mass, sex
        self.table = de_leva_table(sex)
        self.scale = stature * 1000.0 / DE_LEVA_STATURE_MM[sex]
        self.biacromial = biacromial
        self.links: list[str] = []
        self.joints: list[str] = []
        self.segment_mass: dict[str, float] = {}

    def length(self, seg: str) -> float:
        return self.table[seg].length_mm / 1000.0 * self.scale

    def inertial(self, seg: str, mass: float, com, long_axis: str = "z") -> str:
        s = self.table[seg]
        L = self.length(seg)
        r_sag, r_trans, r_long = (s.r_sag_pct / 100 * L, s.r_trans_pct / 100 * L,
                                  s.r_long_pct / 100 * L)
        if long_axis == "z":   # upright segments: sag about x, trans about y, long about z
            ixx, iyy, izz = mass * r_sag ** 2, mass * r_trans ** 2, mass * r_long ** 2
        else:                  # foot: long axis x (forward)
            ixx, iyy, izz = mass * r_long ** 2, mass * r_trans ** 2, mass * r_sag ** 2
        return (f'<inertial><origin xyz="{_fmt(com)}" rpy="0 0 0"/><mass value="{mass:.17g}"/>'
                f'<inertia ixx="{ixx:.17g}" ixy="0" ixz="0" iyy="{iyy:.17g}" iyz="0" izz="{izz:.17g}"/>'
                f'</inertial>')

    def add_link(self, name: str, inertial: str = "", visual: str = "") -> None:
        self.links.append(f'<link name="{name}">{inertial}{visual}</link>')

    def limb_visual(self, seg: str, length: float, mass: float) -> str:
        """Cylinder from the proximal joint down -z over ``length``, and a sphere at the joint."""
        r = cylinder_radius(mass, length, SEGMENT_DENSITY[seg])
        return visual_cylinder(length, r, (0, 0, -length / 2)) + visual_sphere(r)

    def trunk_visual(self, seg: str, mass: float, height: float, width: float) -> str:
        """Box of the segment's volume (mass / density), ``width`` wide, from the frame up over ``height``."""
        depth = mass / SEGMENT_DENSITY[seg] / (width * height)
        return visual_box((depth, width, height), (0, 0, height / 2))

    def add_revolute(self, coord: str, parent: str, child: str, origin, axis) -> None:
        lo, hi = ROM_DEG[base_name(coord)]
        effort = EFFORT_FRACTION[joint_family(coord)] * self.mass * G * self.stature
        self.joints.append(
            f'<joint name="{coord}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="{_fmt(origin)}" rpy="0 0 0"/><axis xyz="{_fmt(axis)}"/>'
            f'<limit lower="{lo * DEG:.17g}" upper="{hi * DEG:.17g}" effort="{effort:.17g}" '
            f'velocity="{_velocity_limit(coord):.17g}"/></joint>')

    def add_fixed(self, name: str, parent: str, child: str, origin) -> None:
        self.joints.append(
            f'<joint name="{name}" type="fixed"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="{_fmt(origin)}" rpy="0 0 0"/></joint>')

    def chain(self, coords, side_index: int, parent: str, child: str, origin, child_inertial: str,
              child_visual: str = ""):
        """Revolute chain parent -> (massless links) -> child for a multi-DoF joint."""
        prev = parent
        for i, c in enumerate(coords):
            last = i == len(coords) - 1
            link = child if last else f"{c}_link"
            self.add_link(link, child_inertial if last else "", child_visual if last else "")
            self.add_revolute(c, prev, link, origin if i == 0 else (0, 0, 0),
                              AXES[base_name(c)][side_index])
            prev = link

    def seg_mass(self, seg: str) -> float:
        """Segment mass, kg: de Leva's fraction renormalised so the body sums to its mass
        (the published female fractions sum to 99.99 %, rounding)."""
        return self.table[seg].mass_pct / mass_pct_total(self.table) * self.mass

    def build(self) -> str:
        S, t = self.stature, self.table
        L = {k: self.length(k) for k in t}
        ankle_h = 0.039 * S   # ankle (malleolus) height 0.039 H, Winter 2009, Fig. 4.1
        # Hip joint centres ±0.0835 m for OpenSim gait2392's 1.80 m generic subject.
        hip_half = 0.0835 * S / 1.80
        # Shoulder (GH) centres: height 0.818 H (Winter 2009, Fig. 4.1); half-width chosen so
        # the fingertip arm span is 1.03 H (span/stature of adults ≈ 1.0-1.06, ANSUR II).
        hand_len = 0.108 * S   # wrist to fingertip, 0.108 H, Winter 2009, Fig. 4.1
        gh_half = 1.03 * S / 2 - (L["upper_arm"] + L["forearm"] + hand_len)
        # Sternoclavicular joints 0.012 H either side of the jugular notch (SUPR).
        sc_half = 0.012 * S
        z_hip = ankle_h + L["shank"] + L["thigh"]
        z_supr = z_hip + L["lower_trunk"] + L["middle_trunk"] + L["upper_trunk"]
        z_gh = 0.818 * S

        # Pelvis = de Leva lower trunk, origin MIDH; CoM at 61.15 % from OMPH (above) down.
        lt = t["lower_trunk"]
        m = self.seg_mass("lower_trunk")
        self.segment_mass["lower_trunk"] = m
        hip_width = HIP_WIDTH_H * S
        self.add_link("pelvis", self.inertial("lower_trunk", m,
                                              (0, 0, L["lower_trunk"] * (1 - lt.com_pct / 100))),
                      self.trunk_visual("lower_trunk", m, L["lower_trunk"], hip_width))
        # Lumbar joint at OMPH; torso = middle trunk + (fixed) thorax.
        mt, ut = t["middle_trunk"], t["upper_trunk"]
        m_mt = self.seg_mass("middle_trunk")
        self.segment_mass["middle_trunk"] = m_mt
        self.chain(names.AXIAL[:3], 0, "pelvis", "middle_trunk", (0, 0, L["lower_trunk"]),
                   self.inertial("middle_trunk", m_mt,
                                 (0, 0, L["middle_trunk"] * (1 - mt.com_pct / 100))),
                   self.trunk_visual("middle_trunk", m_mt, L["middle_trunk"], hip_width))
        # Shoulder girdle (clavicle + scapula) is not a de Leva segment: 5 % of the upper trunk
        # mass per side is moved to it (a modelling choice; the trunk total stays de Leva's).
        m_ut = self.seg_mass("upper_trunk")
        m_girdle = 0.05 * m_ut
        self.segment_mass["upper_trunk"] = m_ut - 2 * m_girdle
        self.segment_mass["shoulder_girdle"] = m_girdle
        self.add_link("thorax", self.inertial("upper_trunk", m_ut - 2 * m_girdle,
                                              (0, 0, L["upper_trunk"] * (1 - ut.com_pct / 100))),
                      self.trunk_visual("upper_trunk", m_ut, L["upper_trunk"], 2 * gh_half))
        self.add_fixed("thorax_weld", "middle_trunk", "thorax", (0, 0, L["middle_trunk"]))
        # Neck joint at SUPR; head+neck CoM 59.76 % of VERT→MIDG below the vertex.
        hd = t["head"]
        m_h = self.seg_mass("head")
        self.segment_mass["head"] = m_h
        z_head_com = S - hd.com_pct / 100 * L["head"] - z_supr
        r_head = (3 * m_h / (4 * math.pi * SEGMENT_DENSITY["head"])) ** (1 / 3)
        self.chain(names.AXIAL[3:], 0, "thorax", "head_neck", (0, 0, L["upper_trunk"]),
                   self.inertial("head", m_h, (0, 0, z_head_com)), visual_sphere(r_head, (0, 0, z_head_com)))
        self.points = {"head_com": (0, 0, z_supr - z_hip + z_head_com)}

        for si, side in enumerate(names.SIDES):
            sgn = -1.0 if side == "r" else 1.0
            sfx = names.suffix(side)
            arm = [c + sfx for c in names.ARM]
            # girdle: SC joint at (0, ±sc_half, SUPR) -> GH joint
            gh_rel = (0, sgn * (gh_half - sc_half), z_gh - z_supr)
            girdle_inertia = (f'<inertial><origin xyz="{_fmt(np.array(gh_rel) / 2)}" rpy="0 0 0"/>'
                              f'<mass value="{m_girdle:.17g}"/><inertia ixx="1e-4" ixy="0" ixz="0" '
                              f'iyy="1e-4" iyz="0" izz="1e-4"/></inertial>')
            self.chain(arm[0:2], si, "thorax", "shoulder_girdle" + sfx,
                       (0, sgn * sc_half, L["upper_trunk"]), girdle_inertia)
            ua, fa, hn = t["upper_arm"], t["forearm"], t["hand"]
            m_ua, m_fa, m_hn = self.seg_mass("upper_arm"), self.seg_mass("forearm"), self.seg_mass("hand")
            self.segment_mass.update(upper_arm=m_ua, forearm=m_fa, hand=m_hn)
            self.chain(arm[2:5], si, "shoulder_girdle" + sfx, "humerus" + sfx, gh_rel,
                       self.inertial("upper_arm", m_ua, (0, 0, -L["upper_arm"] * ua.com_pct / 100)),
                       self.limb_visual("upper_arm", L["upper_arm"], m_ua))
            self.chain(arm[5:7], si, "humerus" + sfx, "forearm" + sfx, (0, 0, -L["upper_arm"]),
                       self.inertial("forearm", m_fa, (0, 0, -L["forearm"] * fa.com_pct / 100)),
                       self.limb_visual("forearm", L["forearm"], m_fa))
            self.chain(arm[7:9], si, "forearm" + sfx, "hand" + sfx, (0, 0, -L["forearm"]),
                       self.inertial("hand", m_hn, (0, 0, -L["hand"] * hn.com_pct / 100)),
                       self.limb_visual("hand", hand_len, m_hn))
            # grip point: centre of the palm, at the hand CoM (79 % of WJC→MET3) on the long axis.
            self.add_link("grip" + sfx)
            self.add_fixed("grip_weld" + sfx, "hand" + sfx, "grip" + sfx,
                           (0, 0, -L["hand"] * hn.com_pct / 100))
            self.add_link("fingertip" + sfx)
            self.add_fixed("fingertip_weld" + sfx, "hand" + sfx, "fingertip" + sfx, (0, 0, -hand_len))

        for si, side in enumerate(names.SIDES):
            sgn = -1.0 if side == "r" else 1.0
            sfx = names.suffix(side)
            leg = [c + sfx for c in names.LEG]
            th, sh, ft = t["thigh"], t["shank"], t["foot"]
            m_th, m_sh, m_ft = self.seg_mass("thigh"), self.seg_mass("shank"), self.seg_mass("foot")
            self.segment_mass.update(thigh=m_th, shank=m_sh, foot=m_ft)
            self.chain(leg[0:3], si, "pelvis", "femur" + sfx, (0, sgn * hip_half, 0),
                       self.inertial("thigh", m_th, (0, 0, -L["thigh"] * th.com_pct / 100)),
                       self.limb_visual("thigh", L["thigh"], m_th))
            self.chain(leg[3:4], si, "femur" + sfx, "tibia" + sfx, (0, 0, -L["thigh"]),
                       self.inertial("shank", m_sh, (0, 0, -L["shank"] * sh.com_pct / 100)),
                       self.limb_visual("shank", L["shank"], m_sh))
            # Foot: heel 0.19 foot lengths behind the ankle (lateral malleolus), toe tip 0.81 ahead.
            lf = L["foot"]
            heel_x = -0.19 * lf
            foot_com = (heel_x + ft.com_pct / 100 * lf, 0, -0.5 * ankle_h)
            # Contact rectangle: heel at 0.17 lf behind the ankle, metatarsal heads 0.62 lf
            # ahead, half-width 0.16 lf (foot breadth ≈ 0.38 foot length).
            corners = {"toe": 0.62 * lf, "heel": -0.17 * lf}
            sole_box = visual_box((corners["toe"] - corners["heel"], 0.32 * lf, ankle_h),
                                  ((corners["toe"] + corners["heel"]) / 2, 0, -ankle_h / 2), SOLE_RGBA, "sole")
            self.chain(leg[4:6], si, "tibia" + sfx, "foot" + sfx, (0, 0, -L["shank"]),
                       self.inertial("foot", m_ft, foot_com, long_axis="x"), sole_box)
            self.add_link("sole" + sfx)
            self.add_fixed("sole_weld" + sfx, "foot" + sfx, "sole" + sfx, (0, 0, -ankle_h))
            for corner in names.FOOT_CORNERS:
                end, edge = corner.split("_")
                y = 0.16 * lf * (1 if (edge == "lat") == (side == "l") else -1)
                frame = names.corner_frame(side, corner)
                self.add_link(frame)
                self.add_fixed(frame + "_weld", "sole" + sfx, frame, (corners[end], y, 0))

        # "head" frame: at the head+neck centre of mass.
        self.add_link(names.HEAD_FRAME)
        self.add_fixed("head_weld", "head_neck", names.HEAD_FRAME, (0, 0, z_head_com))
        self.geometry = {"z_hip": z_hip, "ankle_height": ankle_h, "lengths": L,
                         "gh_half": gh_half, "hip_half": hip_half, "hand_length": hand_len}
        body = "\n  ".join(self.links + self.joints)
        return (f'<?xml version="1.0"?>\n<!-- fatigue_dhm_ros digital human: {self.sex}, stature '
                f'{S:.4f} m, mass {self.mass:.3f} kg; segments de Leva 1996 -->\n'
                f'<robot name="fatigue_dhm_human">\n  {MUJOCO_COMPILER}\n  {body}\n</robot>\n')


@dataclass
class HumanModel:
    """One operator: URDF, pinocchio model, coordinate maps, limits and named frames.

    Arrays over coordinates follow ``names.COORDINATES``; ``coord_q_idx[i]`` and
    ``coord_v_idx[i]`` locate coordinate i in pinocchio's q and v.
    """

    stature: float
    mass: float
    sex: str
    urdf: str
    model: pin.Model
    segment_mass: dict
    geometry: dict
    contacts: str = DEFAULT_CONTACTS     # the foot contact class (core/model/contacts.py)
    coord_q_idx: np.ndarray = field(init=False)
    coord_v_idx: np.ndarray = field(init=False)
    lower: np.ndarray = field(init=False)
    upper: np.ndarray = field(init=False)
    effort_limit: np.ndarray = field(init=False)
    velocity_limit: np.ndarray = field(init=False)

    def __post_init__(self):
        m = self.model
        jid = [m.getJointId(c) for c in names.COORDINATES]
        self.coord_q_idx = np.array([m.joints[j].idx_q for j in jid])
        self.coord_v_idx = np.array([m.joints[j].idx_v for j in jid])
        self.lower = np.array(m.lowerPositionLimit[self.coord_q_idx])
        self.upper = np.array(m.upperPositionLimit[self.coord_q_idx])
        self.effort_limit = np.array(m.effortLimit[self.coord_v_idx])
        self.velocity_limit = np.array(m.velocityLimit[self.coord_v_idx])
        self.data = m.createData()

    @classmethod
    def from_params(cls, flat, prefix: str = "human") -> "HumanModel":
        """Build from ``human.preset`` or ``human.stature`` / ``human.mass`` / ``human.sex``."""
        return HumanConfig.from_params(flat, prefix).build()

    @property
    def nq(self) -> int:
        return self.model.nq

    @property
    def nv(self) -> int:
        return self.model.nv

    @property
    def body_frames(self) -> tuple[str, ...]:
        """Names of the model's body frames (pinocchio BODY frames: segments, soles, grips,
        fingertips), the frames a wrench of the scenario may act on, in model order."""
        return tuple(f.name for f in self.model.frames if f.type == pin.FrameType.BODY)

    def frame_id(self, name: str) -> int:
        if not self.model.existFrame(name):
            raise KeyError(f"frame '{name}' is not in the human model")
        return self.model.getFrameId(name)

    def coordinates_of(self, q: np.ndarray) -> np.ndarray:
        """The 36 coordinate values of a pinocchio configuration."""
        return np.asarray(q)[self.coord_q_idx]

    def standing_configuration(self, overrides: dict | None = None) -> np.ndarray:
        """q with the given coordinate values (rad) and the feet on the floor (soles at z=0).

        The pelvis is placed so that the mean height of the eight sole corners is 0 and
        their mean x, y is the origin of the world.
        """
        q = pin.neutral(self.model)
        for name, value in (overrides or {}).items():
            if name not in names.COORDINATES:
                raise KeyError(f"unknown coordinate '{name}'")
            q[self.coord_q_idx[names.COORDINATES.index(name)]] = value
        pin.framesForwardKinematics(self.model, self.data, q)
        pts = np.array([self.data.oMf[self.frame_id(names.corner_frame(s, c))].translation
                        for s in names.SIDES for c in names.FOOT_CORNERS])
        q[:3] -= pts.mean(axis=0)
        return q

    def com(self, q: np.ndarray) -> np.ndarray:
        """Whole-body centre of mass, world frame, m."""
        return np.array(pin.centerOfMass(self.model, self.data, q))

    def frame_position(self, q: np.ndarray, frame: str) -> np.ndarray:
        pin.framesForwardKinematics(self.model, self.data, q)
        return np.array(self.data.oMf[self.frame_id(frame)].translation)


@dataclass(frozen=True)
class HumanConfig:
    """``human.*``: an ANSUR II ``preset`` or ``stature`` (m), ``mass`` (kg) and ``sex``; the
    foot ``contacts`` (a class registered in core/model/contacts.py)."""

    preset: str = ""
    stature: float = 1.75
    mass: float = 75.0
    sex: str = "male"
    prefix: str = "human"
    contacts: str = DEFAULT_CONTACTS

    @classmethod
    def from_params(cls, flat, prefix: str = "human") -> "HumanConfig":
        r = ParamReader(flat, prefix)
        preset = r.string("preset", cls.preset)
        contacts = r.string("contacts", cls.contacts, choices=tuple(CONTACT_TYPES),
                            description="foot-ground contact points of physics and controller, by the name "
                                        "of their registered class (core/model/contacts.py)")
        if preset:      # a preset fixes stature, mass and sex: none of them is read (nor resolved)
            if r.has("stature") or r.has("mass"):
                raise ParameterError(f"give either '{prefix}.preset' or stature/mass, not both")
            if r.has("sex"):
                raise ParameterError(f"give either '{prefix}.preset' or sex, not both (the preset fixes the sex)")
            r.check_no_unknown()
            return cls(preset, prefix=prefix, contacts=contacts)
        stature, mass, sex = r.number("stature", cls.stature), r.number("mass", cls.mass), r.string("sex", cls.sex)
        r.check_no_unknown()
        return cls(preset, stature, mass, sex, prefix, contacts)

    def build(self) -> HumanModel:
        """The human model of this operator (ParameterError naming the section)."""
        try:
            human = build_preset(self.preset) if self.preset else build_human(self.stature, self.mass, self.sex)
        except HumanModelError as exc:
            raise ParameterError(f"parameter '{self.prefix}': {exc}") from exc
        human.contacts = self.contacts
        return human


def _check(stature: float, mass: float, sex: str) -> None:
    lo, hi = STATURE_RANGE_M
    if not isinstance(stature, (int, float)) or not (lo <= stature <= hi):
        raise HumanModelError(f"stature {stature!r} m is outside the plausible adult range "
                              f"[{lo}, {hi}] m")
    lo, hi = MASS_RANGE_KG
    if not isinstance(mass, (int, float)) or not (lo <= mass <= hi):
        raise HumanModelError(f"mass {mass!r} kg is outside the plausible adult range [{lo}, {hi}] kg")
    if sex not in SEXES:
        raise HumanModelError(f"sex {sex!r} is unknown; accepted: {', '.join(SEXES)}")


def build_urdf(stature: float, mass: float, sex: str) -> tuple[str, dict, dict]:
    """URDF text, segment masses and geometry of an operator (validated)."""
    _check(stature, mass, sex)
    b = HumanBuilder(float(stature), float(mass), sex)
    urdf = b.build()
    return urdf, dict(b.segment_mass), b.geometry


def build_human(stature: float = 1.75, mass: float = 75.0, sex: str = "male") -> HumanModel:
    """The digital human of one operator: stature m, mass kg, sex 'male' or 'female'."""
    urdf, seg_mass, geometry = build_urdf(stature, mass, sex)
    model = pin.buildModelFromXML(urdf, pin.JointModelFreeFlyer())
    model.gravity = pin.Motion(np.array([0, 0, -G, 0, 0, 0]))
    return HumanModel(float(stature), float(mass), sex, urdf, model, seg_mass, geometry)


def build_preset(preset: str) -> HumanModel:
    """An ANSUR II percentile operator, e.g. 'male-p50', 'female-p5'."""
    if preset not in ANSUR_II_PRESETS:
        raise HumanModelError(f"preset {preset!r} is unknown; accepted: {', '.join(ANSUR_II_PRESETS)}")
    stature, mass, _biacromial, sex = ANSUR_II_PRESETS[preset]
    return build_human(stature, mass, sex)
