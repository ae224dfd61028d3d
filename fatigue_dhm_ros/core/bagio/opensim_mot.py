"""Write joint trajectories as an OpenSim motion (.mot) file.

Format (OpenSim Storage / STO file adapter, version 1)::

    <name>
    version=1
    nRows=<rows>
    nColumns=<columns incl. time>
    inDegrees=yes
    endheader
    time<TAB>pelvis_tilt<TAB>...

Frames. Our world is x forward, y left, z up; OpenSim's ground is x forward, y up,
z right. A vector maps as ``(x, y, z)_os = (x, z, -y)_ours``, i.e. ``v_os = C v`` with
``C = [[1,0,0],[0,0,1],[0,-1,0]]`` (a proper rotation). The pelvis body frame follows
the same conventions as the world in each system at neutral posture (ours: x forward,
y left, z up; OpenSim's pelvis: x forward, y up, z right), so the pelvis orientation in
OpenSim is ``R_os = C R C^T``.

OpenSim's full-body models (gait2392, Rajagopal 2016) have the ground_pelvis
CustomJoint with rotation1 = pelvis_tilt about Z, rotation2 = pelvis_list about X,
rotation3 = pelvis_rotation about Y, body-fixed (intrinsic) Z-X-Y:
``R_os = Rz(tilt) Rx(list) Ry(rotation)``. Translations pelvis_tx/ty/tz are the pelvis
origin in OpenSim ground, metres (OpenSim never converts translations to degrees).

The 36 actuated coordinates already carry OpenSim names and signs (contract), so they
are only converted from radians to degrees. Note that our pelvis origin is the model's
pelvis frame, not necessarily at the same anatomical point as a given OpenSim model's.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Sequence

import numpy as np

from ...errors import FatigueDHMError
from ..model import names

# v_os = C @ v_ours: x forward stays, our z (up) is OpenSim y, our -y (right) is OpenSim z.
C_OURS_TO_OS = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])

PELVIS_COLUMNS = ("pelvis_tilt", "pelvis_list", "pelvis_rotation", "pelvis_tx", "pelvis_ty", "pelvis_tz")
ROTATIONAL_PELVIS = PELVIS_COLUMNS[:3]


class MotError(FatigueDHMError, ValueError):
    """Input to the .mot writer/reader is inconsistent; the message names what is wrong."""


def quat_to_matrix(quat_xyzw: np.ndarray) -> np.ndarray:
    """(..., 4) quaternions x y z w (normalised here) -> (..., 3, 3) rotation matrices."""
    q = np.asarray(quat_xyzw, dtype=float)
    n = np.linalg.norm(q, axis=-1, keepdims=True)
    if np.any(n < 1e-12) or not np.all(np.isfinite(q)):
        raise MotError("base quaternion is zero or not finite")
    x, y, z, w = np.moveaxis(q / n, -1, 0)
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
    ], -2)


def rot_x(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def rot_y(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rot_z(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def matrix_to_zxy(R: np.ndarray) -> np.ndarray:
    """(..., 3, 3) -> (..., 3) angles (a, b, c) with R = Rz(a) Rx(b) Ry(c), radians.

    R = [[ca cc - sa sb sc, -sa cb, ca sc + sa sb cc],
         [sa cc + ca sb sc,  ca cb, sa sc - ca sb cc],
         [-cb sc,            sb,    cb cc          ]]
    """
    R = np.asarray(R, dtype=float)
    b = np.arcsin(np.clip(R[..., 2, 1], -1.0, 1.0))
    a = np.arctan2(-R[..., 0, 1], R[..., 1, 1])
    c = np.arctan2(-R[..., 2, 0], R[..., 2, 2])
    return np.stack([a, b, c], -1)


def pelvis_to_opensim(base: np.ndarray) -> np.ndarray:
    """(T, >=7) base rows (x y z qx qy qz qw ...) -> (T, 6) in PELVIS_COLUMNS order.

    Angles in radians, unwrapped over time so a trajectory never jumps by 2π;
    translations in metres in OpenSim ground.
    """
    base = np.atleast_2d(np.asarray(base, dtype=float))
    if base.shape[1] < 7:
        raise MotError(f"base has {base.shape[1]} columns, need at least 7 (x y z qx qy qz qw)")
    pos = base[:, 0:3] @ C_OURS_TO_OS.T
    R = quat_to_matrix(base[:, 3:7])
    R_os = C_OURS_TO_OS @ R @ C_OURS_TO_OS.T
    ang = np.unwrap(matrix_to_zxy(R_os), axis=0)
    return np.column_stack([ang, pos])


def write_mot(path: str | Path, times: np.ndarray, q: np.ndarray, base: np.ndarray | None = None,
              coordinates: Sequence[str] = names.COORDINATES, name: str | None = None) -> Path:
    """Write a .mot file: time, pelvis tilt/list/rotation (deg) and tx/ty/tz (m), then ``q`` in degrees.

    ``times`` (T,), ``q`` (T, n) radians in ``coordinates`` order, ``base`` (T, >=7)
    pelvis pose in our world frame (or None: pelvis columns are omitted).
    """
    path = Path(path)
    times = np.asarray(times, dtype=float).reshape(-1)
    q = np.atleast_2d(np.asarray(q, dtype=float))
    coordinates = list(coordinates)
    if q.shape != (times.size, len(coordinates)):
        raise MotError(f"q has shape {q.shape}, expected ({times.size}, {len(coordinates)}) "
                       f"for {times.size} times and {len(coordinates)} coordinates")
    if times.size == 0:
        raise MotError("no rows to write")
    if not (np.all(np.isfinite(times)) and np.all(np.isfinite(q))):
        raise MotError("times or q contain NaN/inf")
    if times.size > 1 and np.any(np.diff(times) <= 0):
        raise MotError("times must increase strictly")
    columns = ["time"]
    blocks = [times[:, None]]
    if base is not None:
        base = np.atleast_2d(np.asarray(base, dtype=float))
        if base.shape[0] != times.size:
            raise MotError(f"base has {base.shape[0]} rows, times {times.size}")
        pel = pelvis_to_opensim(base)
        pel[:, :3] = np.degrees(pel[:, :3])
        columns += list(PELVIS_COLUMNS)
        blocks.append(pel)
    columns += coordinates
    blocks.append(np.degrees(q))
    table = np.hstack(blocks)
    name = name or path.stem
    header = (f"{name}\nversion=1\nnRows={table.shape[0]}\nnColumns={table.shape[1]}\n"
              f"inDegrees=yes\nendheader\n")
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w") as fh:
        fh.write(header)
        fh.write("\t".join(columns) + "\n")
        for row in table:
            fh.write("\t".join(f"{v:.10g}" for v in row) + "\n")
    return path


def read_mot(path: str | Path) -> tuple[dict[str, str], list[str], np.ndarray]:
    """Read a .mot/.sto file -> (header dict, column labels, (nRows, nColumns) array).

    Checks that the header's nRows/nColumns match the table.
    """
    path = Path(path)
    if not path.is_file():
        raise MotError(f"{path}: no such file")
    lines = path.read_text().splitlines()
    header: dict[str, str] = {}
    try:
        end = next(i for i, line in enumerate(lines) if line.strip() == "endheader")
    except StopIteration:
        raise MotError(f"{path}: no 'endheader' line") from None
    for i, line in enumerate(lines[:end]):
        if "=" in line:
            k, v = line.split("=", 1)
            header[k.strip()] = v.strip()
        elif i == 0:
            header["name"] = line.strip()
    if end + 1 >= len(lines):
        raise MotError(f"{path}: no column labels after endheader")
    labels = lines[end + 1].split("\t")
    rows = [line.split("\t") for line in lines[end + 2:] if line.strip()]
    try:
        data = np.array(rows, dtype=float).reshape(len(rows), len(labels))
    except ValueError as exc:
        raise MotError(f"{path}: rows do not match the {len(labels)} column labels ({exc})") from None
    for key, want in (("nRows", data.shape[0]), ("nColumns", data.shape[1])):
        if key in header and int(header[key]) != want:
            raise MotError(f"{path}: header {key}={header[key]} but table has {want}")
    return header, labels, data


def write_run_mot(path: str | Path, run, name: str | None = None) -> Path:
    """Write a :class:`~fatigue_dhm_ros.core.bagio.rundata.RunData` as a .mot file."""
    return write_mot(path, run.times, run.q, run.base, coordinates=run.coordinates, name=name)
