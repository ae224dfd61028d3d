"""Names shared by every layer: coordinates, axes of the stamped arrays, frames.

Coordinate names and signs follow OpenSim's full-body models (Rajagopal et al. 2016,
J Biomech 49:3034 style): angles in radians, ``arm_add`` > 0 is adduction, knee and
elbow flexion positive, ankle dorsiflexion positive. The order of ``COORDINATES`` is
the ``name`` order of /dhm/joint_states and the ``joint`` axis of every array (contract).
"""

AXIAL = (
    "lumbar_extension", "lumbar_bending", "lumbar_rotation",
    "neck_flexion", "neck_bending", "neck_rotation",
)
ARM = (
    "sc_elevation", "sc_protraction", "arm_flex", "arm_add", "arm_rot",
    "elbow_flex", "pro_sup", "wrist_flex", "wrist_dev",
)
LEG = (
    "hip_flexion", "hip_adduction", "hip_rotation",
    "knee_angle", "ankle_angle", "subtalar_angle",
)
SIDES = ("r", "l")


def suffix(side: str) -> str:
    """The suffix of every coordinate, link and frame name of one side: '_r' or '_l'."""
    return f"_{side}"


def sided(base: str, side: str) -> str:
    """The name on one side: ``sided('arm_add', 'r')`` is 'arm_add_r'."""
    return base + suffix(side)


def base_name(coordinate: str) -> str:
    """'arm_add_r' -> 'arm_add'; axial coordinates are returned unchanged."""
    side = side_of(coordinate)
    return coordinate if side is None else coordinate[:-len(side) - 1]


def side_of(coordinate: str) -> str | None:
    """'r' or 'l' for a coordinate of one side, None for an axial one."""
    return next((s for s in SIDES if coordinate.endswith(suffix(s))), None)


COORDINATES = (
    AXIAL
    + tuple(sided(c, s) for s in SIDES for c in ARM)
    + tuple(sided(c, s) for s in SIDES for c in LEG)
)
"""The 36 actuated coordinates, in joint_states order (contract)."""

DIRECTIONS = ("positive", "negative")
"""Torque directions: index 0 is τ > 0, index 1 is τ < 0 (contract)."""

COMPARTMENTS = ("MA", "MR", "MF")
"""Three-compartment fatigue model: active, resting, fatigued (contract)."""

BASE_FIELDS = ("x", "y", "z", "qx", "qy", "qz", "qw", "vx", "vy", "vz", "wx", "wy", "wz")
"""Pelvis pose and twist in the world frame, linear velocity of the pelvis origin (contract)."""

WRENCH_FIELDS = ("fx", "fy", "fz", "tx", "ty", "tz")
"""A wrench in the world frame (contract)."""

TASK_FIELDS = ("x", "y", "z")
"""Task error components in the world frame, m (contract)."""

TASK_STATE_FIELDS = ("cycle", "phase", "phase_time")
"""/dhm/task_state (optional topic): cycle (0-based), phase (index into the task's phase
list), phase_time (s since the phase began) (contract)."""

EXERTION_FIELDS = ("borg", "borg_raw", "limiting_unit")
"""/dhm/exertion (optional topic): the Borg CR-10 proxy, smoothed and raw (0-10), and the
index of the unit that sets it, into the ``unit`` order of /dhm/fatigue_units (core/model/exertion.py)."""

FOOT_CORNERS = ("toe_lat", "toe_med", "heel_lat", "heel_med")
"""The four sole corner points of each foot."""

CONTACTS = ("foot_r", "foot_l")
"""Contact rows of /dhm/contact_wrenches, one wrench per foot at its sole frame origin."""


def grip_frame(side):
    """Name of the grip point frame in the palm of ``side`` ('r' or 'l')."""
    return sided("grip", side)


def sole_frame(side):
    """Name of the sole frame of ``side``: origin below the ankle, z normal to the sole."""
    return sided("sole", side)


def corner_frame(side, corner):
    """Name of one sole corner frame, e.g. ``corner_frame('r', 'toe_lat')``."""
    return f"sole_{side}_{corner}"


HEAD_FRAME = "head"
