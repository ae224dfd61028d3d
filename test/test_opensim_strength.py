"""OpenSim arm26 elbow backend (optional extra: skipped without the opensim package)."""
import math

import numpy as np
import pytest

osim = pytest.importorskip("opensim")

from fatigue_dhm_ros.core.model import names, strength  # noqa: E402
from fatigue_dhm_ros.core.model import strength_sources as src  # noqa: E402
from fatigue_dhm_ros.core.model.opensim_strength import OpenSimElbow  # noqa: E402

# arm26 maxima at a = 1 computed with OpenSim 4.6 on the original arm26.osim (REFERENCES §3)
PUBLISHED = {0: (24.8, 32.6), 30: (40.7, 42.7), 60: (58.7, 40.0), 90: (66.3, 38.8),
             120: (50.8, 39.0), 130: (41.8, 38.6)}


@pytest.fixture(scope="module")
def elbow():
    return OpenSimElbow()


def test_elbow_flexion_at_90_deg_matches_arm26(elbow):
    flex, ext = elbow.compute(math.radians(90))
    assert flex == pytest.approx(66.3, rel=0.05)
    assert ext == pytest.approx(38.8, rel=0.05)


def test_whole_arm26_table(elbow):
    for deg, (flex, ext) in PUBLISHED.items():
        f, e = elbow.compute(math.radians(deg))
        assert f == pytest.approx(flex, rel=0.05, abs=0.5), deg
        assert e == pytest.approx(ext, rel=0.05, abs=0.5), deg


def test_wrap_cylinder_gives_brachialis_a_flexion_moment_arm(elbow):
    # without the TRI wrap cylinder BRA's moment arm is -0.0025 m at 0° (research notes §3)
    r = elbow.moment_arms(0.0)
    assert r["BRA"] == pytest.approx(0.0153, abs=0.002)
    assert all(r[m] < 0 for m in ("TRIlong", "TRIlat", "TRImed"))
    assert r["BIClong"] > 0 and r["BICshort"] > 0


def test_cache_and_clamping(elbow):
    a = elbow.max_moments(math.radians(90.2))
    assert a == elbow.max_moments(math.radians(90.4))         # same 1° cell
    assert elbow.max_moments(-0.5) == elbow.max_moments(0.0)  # clamped to the model's range


def test_user_osim_file_maps_by_coordinate_name(tmp_path, elbow):
    path = tmp_path / "arm.osim"
    elbow.model.printToXML(str(path))
    user = OpenSimElbow(str(path))
    assert user.elbow == "r_elbow_flex"
    assert user.compute(math.radians(60)) == pytest.approx(elbow.compute(math.radians(60)), rel=1e-6)
    bad = tmp_path / "no_elbow.osim"
    bad.write_text(path.read_text().replace("r_elbow_flex", "knee_angle_r"))
    with pytest.raises(ValueError, match="elbow"):
        OpenSimElbow(str(bad))
    with pytest.raises(FileNotFoundError):
        OpenSimElbow(str(tmp_path / "missing.osim"))


def test_strength_backend_opensim_for_the_elbows_only():
    analytic = strength.StrengthModel.from_params({}, 84.6, 1.755, "male")
    backed = strength.StrengthModel.from_params({"strength.backend": "opensim"}, 84.6, 1.755, "male")
    q = np.zeros(36)
    q[[names.COORDINATES.index("elbow_flex_r"), names.COORDINATES.index("elbow_flex_l")]] = [1.0, 2.0]
    qd = np.zeros(36)
    a, b = analytic.max_torque(q, qd), backed.max_torque(q, qd)
    elbows = [names.COORDINATES.index(f"elbow_flex_{s}") for s in "rl"]
    others = [i for i in range(36) if i not in elbows]
    assert np.array_equal(a[others], b[others])
    # the analytic flexion row has arm26's shape scaled to Harbo's regression: the ratio
    # backend/analytic is arm26's 90° moment over Harbo's P50 man (66.3 / 54.1, docs/reference/strength-table.md)
    harbo = src.harbo_predict("elbow_flex_iso", "male", 30.0, 1.755, 84.6)
    assert np.allclose(b[elbows, 0] / a[elbows, 0], 66.3 / harbo, rtol=0.03)
    # operator scaling applies to the OpenSim moments too: Harbo's regression ratio
    small = strength.StrengthModel.from_params({"strength.backend": "opensim"}, 42.3, 1.755, "male")
    ratio = src.harbo_predict("elbow_flex_iso", "male", 30.0, 1.755, 42.3) / harbo
    assert np.allclose(small.max_torque(q, qd)[elbows], ratio * b[elbows])


def test_shoulder_posture_reaches_the_biarticular_muscles(elbow):
    # BIClong and TRIlong cross the shoulder: arm26's moments change with shoulder elevation
    assert elbow.compute(math.pi / 2, 1.5)[1] > 1.1 * elbow.compute(math.pi / 2, 0.0)[1]
    m = strength.StrengthModel.from_params({"strength.backend": "opensim"}, 84.6, 1.755, "male")
    q = np.zeros(36)
    e, s = names.COORDINATES.index("elbow_flex_r"), names.COORDINATES.index("arm_flex_r")
    q[e] = math.pi / 2
    before = m.max_torque(q, np.zeros(36))[e]
    q[s] = 1.5
    after = m.max_torque(q, np.zeros(36))[e]
    assert after[1] > 1.1 * before[1]
