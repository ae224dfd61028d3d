"""core/model/contacts.py: contact classes registered by name, one support for physics and controller."""
import numpy as np
import pinocchio as pin
import pytest

from fatigue_dhm_ros.core.config.params import ParameterError
from fatigue_dhm_ros.core.control import LQPController
from fatigue_dhm_ros.core.model import names
from fatigue_dhm_ros.core.model.constants import G
from fatigue_dhm_ros.core.model.contacts import (
    CONTACT_TYPES,
    FootContacts,
    SoleCorners,
    build_contacts,
    corner_offsets,
    register_contact,
    sole_ids,
)
from fatigue_dhm_ros.core.model.human import build_human
from fatigue_dhm_ros.core.runtime.config_tree import ScenarioConfig
from fatigue_dhm_ros.core.runtime.loop import Loop
from fatigue_dhm_ros.core.runtime.scenario import Scenario
from fatigue_dhm_ros.core.simulation.physics import Physics


def test_corner_offsets_are_the_model_frames_and_shared():
    human = build_human()
    m = human.model
    q0 = human.standing_configuration({})
    soles = SoleCorners.from_model(m, q0)
    assert soles.n_corners == 8 and soles.per_foot == 4
    for i, c in enumerate(soles.corner_ids):
        # independent: the frames' placements on their common joint, no kinematics
        jMs, jMc = m.frames[soles.sole_ids[soles.corner_foot[i]]].placement, m.frames[c].placement
        np.testing.assert_allclose(soles.corner_local[i], jMs.rotation.T @ (jMc.translation - jMs.translation),
                                   atol=1e-15)
    # a bent configuration gives the same offsets, and their world images are the corners
    q = human.standing_configuration({"knee_angle_r": 0.6, "ankle_angle_r": 0.3, "hip_flexion_l": 0.4})
    np.testing.assert_allclose(SoleCorners.from_model(m, q).corner_local, soles.corner_local, atol=1e-15)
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


class ToeCornersHeelCentre(FootContacts):
    """A second contact class, registered by the test: three points per sole, the two toe
    corners and the midpoint of the heel corners (a tripod)."""

    @classmethod
    def from_model(cls, model, q):
        _, corners = corner_offsets(model, q)          # (feet, toe_lat toe_med heel_lat heel_med, 3)
        tripod = np.concatenate([corners[:, :2], corners[:, 2:].mean(axis=1, keepdims=True)], axis=1)
        return cls(sole_ids(model), tripod)


@pytest.fixture
def tripod_registered():
    register_contact("tripod")(ToeCornersHeelCentre)
    try:
        yield "tripod"
    finally:
        del CONTACT_TYPES["tripod"]


def test_a_registered_contact_class_is_used_by_physics_and_controller(tripod_registered):
    """human.contacts: tripod (a class the test registers) puts 3 points on each sole in the
    physics and in the controller; standing, the floor carries the body weight m·g (to 0.1 %
    at every step of 0.3 s) with every point loaded, and the trajectory is not that of the
    corners."""
    params = {"human.contacts": tripod_registered, "sim.duration": 0.3}
    loop = Loop(Scenario.from_params(params))
    physics, controller = loop.physics.physics, loop.controller.controller
    assert type(physics.soles) is type(controller.soles) is ToeCornersHeelCentre
    assert physics.soles.n_corners == controller.nc == 6
    steps = list(loop.run())
    weight = loop.scenario.human.mass * G
    fz = np.array([s.contact_wrenches[:, 2].sum() for s in steps[1:]])   # (state 0 has no step behind it)
    assert np.abs(fz - weight).max() < 1e-3 * weight
    assert physics.corner_forces().shape == (6, 3) and (physics.corner_forces()[:, 2] > 0).all()
    corners = list(Loop(Scenario.from_params({"sim.duration": 0.3})).run())
    assert loop.scenario.config.human.contacts == "tripod"
    assert not np.array_equal(steps[-1].tau_cmd, corners[-1].tau_cmd)


def test_an_unknown_contact_class_names_the_key_and_the_choices(tripod_registered):
    with pytest.raises(ParameterError) as err:
        ScenarioConfig.from_params({"human.contacts": "knees"})
    message = str(err.value)
    assert "human.contacts" in message and "'knees'" in message
    assert "sole_corners" in message and "tripod" in message
    with pytest.raises(ParameterError, match=r"human\.contacts.*sole_corners.*'knees'"):
        build_contacts("knees", build_human().model, build_human().standing_configuration({}))


def test_a_contact_name_registered_twice_fails():
    with pytest.raises(ValueError, match="registered twice"):
        register_contact("sole_corners")(ToeCornersHeelCentre)
