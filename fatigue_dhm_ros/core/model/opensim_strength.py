"""Elbow maximum moments from an OpenSim musculoskeletal model (optional: ``pip install opensim``).

The default model is OpenSim's arm26 (opensim-org/opensim-models Models/Arm26/arm26.osim),
rebuilt here in code from its published parameters (REFERENCES.md §3, research notes §3):
two bodies, the shoulder and elbow joint frames and axes, six Thelen2003 muscles with
their path points and the four wrap objects (without the TRI wrap cylinder the BRA
moment arm has the wrong sign). A user's ``.osim`` can be used instead: its elbow (and,
if present, shoulder) coordinate is found by name.

Maximum moments at full activation (a = 1), muscles in static equilibrium, at a given
elbow angle and shoulder elevation (StrengthModel passes arm_flex of the same side; the
biarticular BIClong and TRIlong depend on it): flexion = Σ r_k F_k over muscles with moment arm
r_k > 0, extension = Σ |r_k| F_k over r_k < 0 (N·m, tendon force × moment arm). Velocity
effects are left to the caller (StrengthModel applies its torque-velocity factor).
Results are cached on a grid of ``resolution`` rad; an uncached evaluation costs a few ms.
"""

from __future__ import annotations

import math
from pathlib import Path

ELBOW_NAMES = ("elbow_flex_r", "r_elbow_flex", "elbow_flex", "elbow_flex_l")
SHOULDER_NAMES = ("arm_flex_r", "r_shoulder_elev", "shoulder_elev", "arm_flex_l")

# arm26 (opensim-models Models/Arm26, commit 20a888b), values as in the research notes §3.
# Thelen2003Muscle: (name, Fmax N, optimal fibre length m, tendon slack length m, pennation rad)
ARM26_MUSCLES = (
    ("TRIlong", 798.5, 0.1340, 0.1430, 0.209),
    ("TRIlat", 624.3, 0.1138, 0.0980, 0.157),
    ("TRImed", 624.3, 0.1138, 0.0908, 0.157),
    ("BIClong", 624.3, 0.1157, 0.2723, 0.0),
    ("BICshort", 435.6, 0.1321, 0.1923, 0.0),
    ("BRA", 987.3, 0.0858, 0.0535, 0.0),
)
_TRI_DISTAL = (("hum", (-0.03184, -0.22637, -0.01217)), ("hum", (-0.01743, -0.26757, -0.01208)),
               ("ulna", (-0.0219, 0.01046, -0.00078)))
ARM26_PATHS = {
    "TRIlong": (("base", (-0.05365, -0.01373, 0.14723)), ("hum", (-0.02714, -0.11441, -0.00664))) + _TRI_DISTAL,
    "TRIlat": (("hum", (-0.00599, -0.12646, 0.00428)), ("hum", (-0.02344, -0.14528, 0.00928))) + _TRI_DISTAL,
    "TRImed": (("hum", (-0.00838, -0.13695, -0.00906)), ("hum", (-0.02601, -0.15139, -0.0108))) + _TRI_DISTAL,
    "BIClong": (("base", (-0.039235, 0.00347, 0.14795)), ("base", (-0.028945, 0.01391, 0.15639)),
                ("hum", (0.02131, 0.01793, 0.01028)), ("hum", (0.02378, -0.00511, 0.01201)),
                ("hum", (0.01345, -0.02827, 0.00136)), ("hum", (0.01068, -0.07736, -0.00165)),
                ("hum", (0.01703, -0.12125, 0.00024)), ("hum", (0.0228, -0.1754, -0.0063)),
                ("ulna", (0.00751, -0.04839, 0.02179))),
    "BICshort": (("base", (0.004675, -0.01231, 0.13475)), ("base", (-0.007075, -0.04004, 0.14507)),
                 ("hum", (0.01117, -0.07576, -0.01101)), ("hum", (0.01703, -0.12125, -0.01079)),
                 ("hum", (0.0228, -0.1754, -0.0063)), ("ulna", (0.00751, -0.04839, 0.02179))),
    "BRA": (("hum", (0.0068, -0.1739, -0.0036)), ("ulna", (-0.0032, -0.0239, 0.0009))),
}
ARM26_WRAPS_OF = {"TRIlong": ("TRIlonghh", "TRIlongglen", "TRI"), "TRIlat": ("TRI",), "TRImed": ("TRI",),
                  "BIClong": ("BIClonghh",), "BICshort": (), "BRA": ("TRI",)}
# (type, frame, xyz body rotation rad, translation m, size, quadrant)
ARM26_WRAPS = {
    "TRI": ("cylinder", "hum", (-0.14015, -0.00628, 0.15499), (0.0028, -0.2919, -0.0069), (0.016, 0.05), "all"),
    "TRIlonghh": ("ellipsoid", "hum", (3.00162, -0.85347, 2.57419), (-0.0078, -0.0041, -0.0014),
                  (0.035, 0.02, 0.02), "z"),
    "BIClonghh": ("ellipsoid", "hum", (-2.00434, -1.00164, 0.97547), (0.0033, 0.0073, 0.0003),
                  (0.025, 0.02, 0.02), "-y"),
    "TRIlongglen": ("cylinder", "base", (1.37532, -0.29461, 2.43596), (-0.043905, -0.0039, 0.1478),
                    (0.003, 0.03), "x"),
}
SHOULDER_IN_BASE = (-0.017545, -0.007, 0.17)
SHOULDER_AXIS = (-0.0589, 0.0023, 0.9983)
ELBOW_IN_HUMERUS = (0.0061, -0.2904, -0.0123)
ELBOW_AXIS = (0.0494, 0.0366, 0.9981)
BASE_HEIGHT = 0.8  # base welded to ground 0.8 m up


def _import_opensim():
    try:
        import opensim
    except ImportError as exc:  # pragma: no cover - depends on the optional extra
        raise ImportError("strength.backend 'opensim' needs the opensim package "
                          "(pip install 'opensim==4.6')") from exc
    opensim.Logger.setLevelString("error")
    return opensim


def _axis_orientation(axis):
    """Body-fixed XYZ angles (rad) of a frame whose z axis is ``axis`` (unit after normalising)."""
    n = math.sqrt(sum(a * a for a in axis))
    ax, ay, az = (a / n for a in axis)
    return math.atan2(-ay, az), math.asin(ax), 0.0


def build_arm26(osim):
    """The arm26 model in code: (model, elbow coordinate name, shoulder coordinate name)."""
    V = osim.Vec3
    model = osim.Model()
    model.setName("arm26_fatigue_dhm")
    ground = model.getGround()
    base = osim.PhysicalOffsetFrame("base", ground, osim.Transform(V(0, BASE_HEIGHT, 0)))
    model.addComponent(base)
    hum = osim.Body("r_humerus", 1.864572, V(0, -0.180496, 0), osim.Inertia(0.01481, 0.004551, 0.013193))
    ulna = osim.Body("r_ulna_radius_hand", 1.534315, V(0, -0.181479, 0),
                     osim.Inertia(0.019281, 0.001571, 0.020062))
    model.addBody(hum)
    model.addBody(ulna)
    sh_or = V(*_axis_orientation(SHOULDER_AXIS))
    el_or = V(*_axis_orientation(ELBOW_AXIS))
    shoulder = osim.PinJoint("r_shoulder", base, V(*SHOULDER_IN_BASE), sh_or, hum, V(0, 0, 0), sh_or)
    elbow = osim.PinJoint("r_elbow", hum, V(*ELBOW_IN_HUMERUS), el_or, ulna, V(0, 0, 0), el_or)
    model.addJoint(shoulder)
    model.addJoint(elbow)
    shoulder.updCoordinate().setName("r_shoulder_elev")
    shoulder.updCoordinate().setRangeMin(math.radians(-90.0))  # arm26 r_shoulder_elev range
    shoulder.updCoordinate().setRangeMax(math.radians(180.0))
    elbow.updCoordinate().setName("r_elbow_flex")
    elbow.updCoordinate().setRangeMin(0.0)
    elbow.updCoordinate().setRangeMax(math.radians(130.0))
    frames = {"base": base, "hum": hum, "ulna": ulna}
    wraps = {}
    for name, (kind, frame, rot, trans, size, quadrant) in ARM26_WRAPS.items():
        if kind == "cylinder":
            w = osim.WrapCylinder()
            w.set_radius(size[0])
            w.set_length(size[1])
        else:
            w = osim.WrapEllipsoid()
            w.set_dimensions(V(*size))
        w.setName(name)
        w.set_xyz_body_rotation(V(*rot))
        w.set_translation(V(*trans))
        w.set_quadrant(quadrant)
        frames[frame].addWrapObject(w)
        wraps[name] = w
    for name, fmax, lopt, lts, alpha in ARM26_MUSCLES:
        m = osim.Thelen2003Muscle(name, fmax, lopt, lts, alpha)
        # arm26 muscle constants (research notes §3)
        m.set_FmaxTendonStrain(0.033)
        m.set_FmaxMuscleStrain(0.6)
        m.set_KshapeActive(0.5)
        m.set_KshapePassive(4.0)
        m.set_Af(0.3)
        m.set_Flen(1.8)
        m.set_activation_time_constant(0.01)
        m.set_deactivation_time_constant(0.04)
        m.set_max_contraction_velocity(10.0)
        for k, (frame, p) in enumerate(ARM26_PATHS[name]):
            m.addNewPathPoint(f"{name}-P{k + 1}", frames[frame], V(*p))
        for wname in ARM26_WRAPS_OF[name]:
            m.updGeometryPath().addPathWrap(wraps[wname])
        model.addForce(m)
    return model, "r_elbow_flex", "r_shoulder_elev"


def _find(model, candidates):
    coords = model.getCoordinateSet()
    for name in candidates:
        if coords.contains(name):
            return name
    return None


class OpenSimElbow:
    """Max elbow flexion/extension moments (N·m) of an OpenSim model at a posture, cached."""

    def __init__(self, model_path: str | None = None, resolution: float = math.radians(1.0)):
        osim = _import_opensim()
        if model_path:
            path = Path(model_path)
            if not path.is_file():
                raise FileNotFoundError(f"OpenSim model {path} does not exist")
            self.model = osim.Model(str(path))
            self.elbow = _find(self.model, ELBOW_NAMES)
            if self.elbow is None:
                raise ValueError(f"{path}: no elbow coordinate named one of {ELBOW_NAMES}")
            self.shoulder = _find(self.model, SHOULDER_NAMES)
        else:
            self.model, self.elbow, self.shoulder = build_arm26(osim)
        self.state = self.model.initSystem()
        self._coord = self.model.getCoordinateSet().get(self.elbow)
        self._shoulder = self.model.getCoordinateSet().get(self.shoulder) if self.shoulder else None
        muscles = self.model.getMuscles()
        self._muscles = [muscles.get(k) for k in range(muscles.getSize())]
        if not self._muscles:
            raise ValueError("the OpenSim model has no muscles")
        self.resolution = float(resolution)
        self._cache: dict = {}
        lo, hi = self._coord.getRangeMin(), self._coord.getRangeMax()
        self.range = (lo, hi) if hi > lo else (0.0, math.radians(130.0))
        self.shoulder_range = (-math.pi, math.pi)
        if self._shoulder is not None and self._shoulder.getRangeMax() > self._shoulder.getRangeMin():
            self.shoulder_range = (self._shoulder.getRangeMin(), self._shoulder.getRangeMax())

    def compute(self, elbow: float, shoulder: float = 0.0) -> tuple[float, float]:
        """(max flexion, max extension) moments N·m at elbow/shoulder angles (rad), uncached."""
        s = self.state
        self._coord.setValue(s, float(elbow), False)
        self._coord.setSpeedValue(s, 0.0)
        if self._shoulder is not None:
            self._shoulder.setValue(s, float(shoulder), False)
        self.model.assemble(s)
        for m in self._muscles:
            m.setActivation(s, 1.0)
        self.model.equilibrateMuscles(s)
        self.model.realizeDynamics(s)
        flex = ext = 0.0
        for m in self._muscles:
            r = m.computeMomentArm(s, self._coord)
            f = m.getTendonForce(s)
            if r > 0:
                flex += r * f
            else:
                ext -= r * f
        return flex, ext

    def moment_arms(self, elbow: float, shoulder: float = 0.0) -> dict:
        """{muscle name: moment arm about the elbow coordinate, m} at a posture (rad)."""
        self.compute(elbow, shoulder)
        return {m.getName(): m.computeMomentArm(self.state, self._coord) for m in self._muscles}

    def max_moments(self, elbow: float, shoulder: float = 0.0) -> tuple[float, float]:
        """Cached :meth:`compute` on a ``resolution`` grid; the elbow is clamped to the model's range."""
        e = min(max(float(elbow), self.range[0]), self.range[1])
        sh = min(max(float(shoulder), self.shoulder_range[0]), self.shoulder_range[1])
        key = (round(e / self.resolution), round(sh / self.resolution))
        hit = self._cache.get(key)
        if hit is None:
            hit = self.compute(key[0] * self.resolution, key[1] * self.resolution)
            self._cache[key] = hit
        return hit
