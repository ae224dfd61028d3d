"""core/model/contacts.py: one sole geometry for physics and controller."""
import numpy as np
import pinocchio as pin

from fatigue_dhm_ros.core.control import LQPController
from fatigue_dhm_ros.core.model import names
from fatigue_dhm_ros.core.model.contacts import SoleGeometry
from fatigue_dhm_ros.core.model.human import build_human
from fatigue_dhm_ros.core.simulation.physics import Physics


def test_corner_offsets_are_the_model_frames_and_shared():
    human = build_human()
    m = human.model
    q0 = human.standing_configuration({})
    soles = SoleGeometry(m, q0)
    assert soles.n_corners == 8 and soles.per_foot == 4
    for i, c in enumerate(soles.corner_ids):
        # independent: the frames' placements on their common joint, no kinematics
        jMs, jMc = m.frames[soles.sole_ids[soles.corner_foot[i]]].placement, m.frames[c].placement
        np.testing.assert_allclose(soles.corner_local[i], jMs.rotation.T @ (jMc.translation - jMs.translation),
                                   atol=1e-15)
    # a bent configuration gives the same offsets, and their world images are the corners
    q = human.standing_configuration({"knee_angle_r": 0.6, "ankle_angle_r": 0.3, "hip_flexion_l": 0.4})
    np.testing.assert_allclose(SoleGeometry(m, q).corner_local, soles.corner_local, atol=1e-15)
    d = m.createData()
    pin.framesForwardKinematics(m, d, q)
    rot = np.array([d.oMf[s].rotation for s in soles.sole_ids])
    off = soles.world_offsets(rot, np.empty((2, 4, 3))).reshape(8, 3)
    for i, c in enumerate(soles.corner_ids):
        o = d.oMf[soles.sole_ids[soles.corner_foot[i]]].translation
        np.testing.assert_allclose(o + off[i], d.oMf[c].translation, atol=1e-12)
    assert [m.frames[c].name for c in soles.corner_ids] == [names.corner_frame(s, c) for s in names.SIDES
                                                             for c in names.FOOT_CORNERS]
    # physics and controller put their contacts at the same corners
    p = Physics.from_params({}, human, q0)
    ctrl = LQPController.from_params({}, human, q0)
    np.testing.assert_array_equal(p.soles.corner_local, ctrl.soles.corner_local)
    assert p.soles.sole_ids == ctrl.soles.sole_ids == soles.sole_ids
