"""opensim_mot: header, columns, frame conversion of the pelvis, degrees; read back (and via OpenSim if present)."""
import math

import numpy as np
import pytest

from fatigue_dhm_ros.core.bagio import opensim_mot as mot
from fatigue_dhm_ros.core.model import names

NJ = len(names.COORDINATES)
C = mot.C_OURS_TO_OS


def matrix_to_quat(R):
    """Rotation matrix -> quaternion x y z w (test-local, Shepperd's method for w > 0)."""
    w = math.sqrt(max(0.0, 1 + R[0, 0] + R[1, 1] + R[2, 2])) / 2
    return np.array([(R[2, 1] - R[1, 2]) / (4 * w), (R[0, 2] - R[2, 0]) / (4 * w), (R[1, 0] - R[0, 1]) / (4 * w), w])


def base_row(pos, R):
    b = np.zeros(13)
    b[:3] = pos
    b[3:7] = matrix_to_quat(R)
    return b


def test_single_axis_rotations_map_to_pelvis_angles():
    th = 0.3
    # yaw about our z (up) is a rotation about OpenSim's y (up): pelvis_rotation
    # roll about our x (forward) is about OpenSim x: pelvis_list
    # pitch about our y (left) is about OpenSim -z: pelvis_tilt = -θ
    cases = [(mot.rot_z(th), (0, 0, th)), (mot.rot_x(th), (0, th, 0)), (mot.rot_y(th), (-th, 0, 0))]
    for R, (tilt, lst, rot) in cases:
        got = mot.pelvis_to_opensim(base_row((1.0, 2.0, 3.0), R)[None])[0]
        np.testing.assert_allclose(got[:3], (tilt, lst, rot), atol=1e-12)
        np.testing.assert_allclose(got[3:], (1.0, 3.0, -2.0), atol=1e-12)  # x, z, -y


def test_zxy_round_trip_of_combined_rotation():
    a, b, c = 0.4, -0.25, 1.1
    R_os = mot.rot_z(a) @ mot.rot_x(b) @ mot.rot_y(c)
    R_ours = C.T @ R_os @ C
    got = mot.pelvis_to_opensim(base_row((0, 0, 0), R_ours)[None])[0]
    np.testing.assert_allclose(got[:3], (a, b, c), atol=1e-12)
    np.testing.assert_allclose(mot.matrix_to_zxy(R_os), (a, b, c), atol=1e-12)


def test_unwrap_keeps_rotation_continuous():
    yaw = np.linspace(0, 4 * math.pi, 50)  # two full turns about the vertical
    base = np.array([base_row((0, 0, 1), mot.rot_z(y)) for y in yaw])
    got = mot.pelvis_to_opensim(base)
    np.testing.assert_allclose(got[:, 2], yaw, atol=1e-9)


def test_write_and_read_back(tmp_path):
    T = 5
    times = np.arange(T) * 0.01
    q = np.zeros((T, NJ))
    q[:, names.COORDINATES.index("elbow_flex_r")] = math.pi / 2
    q[:, names.COORDINATES.index("arm_add_r")] = -math.pi / 6 * np.arange(T) / (T - 1)
    base = np.array([base_row((0.1 * k, 0.2, 0.9), mot.rot_z(0.1 * k)) for k in range(T)])
    path = mot.write_mot(tmp_path / "out" / "reach.mot", times, q, base)
    lines = path.read_text().splitlines()
    assert lines[:6] == ["reach", "version=1", f"nRows={T}", f"nColumns={1 + 6 + NJ}", "inDegrees=yes", "endheader"]
    header, labels, data = mot.read_mot(path)
    assert labels == ["time", *mot.PELVIS_COLUMNS, *names.COORDINATES]
    assert header["nRows"] == str(T) and header["inDegrees"] == "yes"
    col = {lab: data[:, i] for i, lab in enumerate(labels)}
    np.testing.assert_allclose(col["time"], times)
    np.testing.assert_allclose(col["elbow_flex_r"], 90.0)
    np.testing.assert_allclose(col["arm_add_r"], [0, -7.5, -15, -22.5, -30], atol=1e-8)
    np.testing.assert_allclose(col["pelvis_rotation"], np.degrees(0.1 * np.arange(T)), atol=1e-7)
    np.testing.assert_allclose(col["pelvis_tilt"], 0, atol=1e-9)
    np.testing.assert_allclose(col["pelvis_tx"], 0.1 * np.arange(T), atol=1e-9)
    np.testing.assert_allclose(col["pelvis_ty"], 0.9)        # our z (up)
    np.testing.assert_allclose(col["pelvis_tz"], -0.2)       # -our y (left) = right
    np.testing.assert_allclose(col["lumbar_bending"], 0)


def test_without_base_has_no_pelvis_columns(tmp_path):
    _, labels, data = mot.read_mot(mot.write_mot(tmp_path / "a.mot", [0.0, 0.5], np.zeros((2, NJ))))
    assert labels == ["time", *names.COORDINATES] and data.shape == (2, 1 + NJ)


@pytest.mark.parametrize("kwargs, match", [
    (dict(times=[0.0, 0.01], q=np.zeros((3, NJ))), "shape"),
    (dict(times=[0.0, 0.0], q=np.zeros((2, NJ))), "increase"),
    (dict(times=[0.0, 0.01], q=np.full((2, NJ), np.nan)), "NaN"),
    (dict(times=[0.0, 0.01], q=np.zeros((2, NJ)), base=np.zeros((2, 13))), "quaternion"),
])
def test_bad_input(tmp_path, kwargs, match):
    with pytest.raises(mot.MotError, match=match):
        mot.write_mot(tmp_path / "bad.mot", **kwargs)


def test_read_rejects_inconsistent_header(tmp_path):
    p = mot.write_mot(tmp_path / "x.mot", [0.0, 0.5], np.zeros((2, NJ)))
    p.write_text(p.read_text().replace("nRows=2", "nRows=3"))
    with pytest.raises(mot.MotError, match="nRows=3"):
        mot.read_mot(p)
    with pytest.raises(mot.MotError, match="no such file"):
        mot.read_mot(tmp_path / "none.mot")


def test_opensim_reads_it(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # OpenSim writes opensim.log into the working directory
    opensim = pytest.importorskip("opensim")
    times = np.array([0.0, 0.01, 0.02])
    q = np.tile(np.radians(np.arange(NJ, dtype=float)), (3, 1))
    base = np.array([base_row((0, 0, 1), np.eye(3))] * 3)
    path = mot.write_mot(tmp_path / "os.mot", times, q, base)
    table = opensim.TimeSeriesTable(str(path))
    assert table.getNumRows() == 3
    assert list(table.getColumnLabels()) == [*mot.PELVIS_COLUMNS, *names.COORDINATES]
    col = table.getDependentColumn("neck_rotation")
    assert col[0] == pytest.approx(names.COORDINATES.index("neck_rotation"))
    storage = opensim.Storage(str(path))
    assert storage.isInDegrees() and storage.getSize() == 3


def _opensim_pelvis_model(opensim):
    """Minimal OpenSim model: ground_pelvis CustomJoint as in gait2392/Rajagopal (Z-X-Y, then tx ty tz)."""
    model = opensim.Model()
    body = opensim.Body("pelvis", 10.0, opensim.Vec3(0), opensim.Inertia(1, 1, 1))
    st = opensim.SpatialTransform()
    keep = []
    axes = [(0, 0, 1), (1, 0, 0), (0, 1, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
    for i, (axis, name) in enumerate(zip(axes, [*mot.PELVIS_COLUMNS])):
        ta = st.updTransformAxis(i)
        arr = opensim.ArrayStr()
        arr.append(name)
        ta.setCoordinateNames(arr)
        ta.setAxis(opensim.Vec3(*axis))
        fn = opensim.LinearFunction(1.0, 0.0)
        ta.set_function(fn)
        keep += [arr, fn]
    joint = opensim.CustomJoint("ground_pelvis", model.getGround(), opensim.Vec3(0), opensim.Vec3(0),
                                body, opensim.Vec3(0), opensim.Vec3(0), st)
    model.addBody(body)
    model.addJoint(joint)
    return model, body


def test_opensim_pelvis_pose_matches_our_base(tmp_path, monkeypatch):
    """Angles/translations from the .mot put OpenSim's pelvis where our base is (frames converted)."""
    monkeypatch.chdir(tmp_path)  # OpenSim writes opensim.log into the working directory
    opensim = pytest.importorskip("opensim")
    R_ours = mot.rot_z(0.7) @ mot.rot_y(-0.3) @ mot.rot_x(0.2)
    p_ours = np.array([0.3, -0.4, 0.95])
    path = mot.write_mot(tmp_path / "p.mot", [0.0], np.zeros((1, NJ)), base_row(p_ours, R_ours)[None])
    _, labels, data = mot.read_mot(path)
    row = dict(zip(labels, data[0]))
    model, body = _opensim_pelvis_model(opensim)
    state = model.initSystem()
    for i, name in enumerate(mot.PELVIS_COLUMNS):
        value = math.radians(row[name]) if i < 3 else row[name]
        model.getCoordinateSet().get(name).setValue(state, value)
    model.realizePosition(state)
    X = body.getTransformInGround(state)
    R = np.array([[X.R().get(i, j) for j in range(3)] for i in range(3)])
    p = np.array([X.p().get(i) for i in range(3)])
    np.testing.assert_allclose(R, C @ R_ours @ C.T, atol=1e-8)
    np.testing.assert_allclose(p, C @ p_ours, atol=1e-8)
    # a point 10 cm to the pelvis' left in our frame is 10 cm along OpenSim's -z
    np.testing.assert_allclose(R @ np.array([0, 0, -0.1]) + p, C @ (R_ours @ np.array([0, 0.1, 0]) + p_ours), atol=1e-8)
