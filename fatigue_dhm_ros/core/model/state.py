"""Conversions between pinocchio's (q, v) and the contract's joint_states + base_state.

Pinocchio's free-flyer velocity is expressed in the pelvis (LOCAL) frame; the contract's
/dhm/base_state twist is in the world frame (names.BASE_FIELDS). Every stage that needs
(q, v) rebuilds it from the published arrays with :func:`pinocchio_state`, and the
in-process loop does the same, so the multi-process graph and the library see the same
bits.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin


def base_state(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """(13,) x y z qx qy qz qw vx vy vz wx wy wz, world frame, from pinocchio q, v."""
    R = pin.Quaternion(q[3:7]).normalized().toRotationMatrix()
    out = np.empty(13)
    out[:7] = q[:7]
    out[7:10] = R @ v[0:3]
    out[10:13] = R @ v[3:6]
    return out


def pinocchio_state(human, coords_q: np.ndarray, coords_qd: np.ndarray,
                    base: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pinocchio (q, v) of ``human`` from the 36 coordinates, their rates and base_state."""
    q = np.empty(human.nq)
    v = np.empty(human.nv)
    q[:7] = base[:7]
    R = pin.Quaternion(base[3:7]).normalized().toRotationMatrix()
    v[0:3] = R.T @ base[7:10]
    v[3:6] = R.T @ base[10:13]
    q[human.coord_q_idx] = coords_q
    v[human.coord_v_idx] = coords_qd
    return q, v
