"""Foot-ground contacts as classes registered by name: the contact points of each sole.

A contact class gives the sole frames (names.SIDES order) and its points (feet r then l,
the same number on each foot) as offsets in their sole frame. ``human.contacts`` names the
class of a run (:data:`CONTACT_TYPES`, default ``sole_corners``: the four corners of each
sole); the physics (core/simulation/physics.py) puts its unilateral point contacts at these
points and the controller (core/control/lqp.py) its point forces, both through
:func:`build_contacts` of the same human, so both see the same support. A new contact is one
class decorated with :func:`register_contact`, built by ``from_model(model, q)``.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..config.params import ParameterError
from ..config.registry import register
from . import names

DEFAULT_CONTACTS = "sole_corners"

CONTACT_TYPES: dict[str, type] = {}
"""Contact classes by ``human.contacts``: :func:`register_contact` adds one."""


def register_contact(kind: str):
    """Class decorator: the contact class of ``human.contacts: kind`` (a :class:`FootContacts`
    with a ``from_model(model, q)`` class method)."""
    return register(CONTACT_TYPES, "contact type", kind)


def build_contacts(kind: str, model, q) -> "FootContacts":
    """The contacts of class ``kind`` on ``model`` at configuration ``q``; ParameterError
    naming ``human.contacts`` and the registered choices when no class has that name."""
    cls = CONTACT_TYPES.get(kind)
    if cls is None:
        raise ParameterError(f"parameter 'human.contacts' must be one of {sorted(CONTACT_TYPES)}, got {kind!r}")
    return cls.from_model(model, q)


def frame_id(model, name: str) -> int:
    """Id of frame ``name`` of ``model``; ValueError naming it when the model has none."""
    if not model.existFrame(name):
        raise ValueError(f"the human model has no frame '{name}'")
    return model.getFrameId(name)


def sole_ids(model) -> list[int]:
    """Frame ids of the soles, names.SIDES order."""
    return [frame_id(model, names.sole_frame(s)) for s in names.SIDES]


class FootContacts:
    """Point contacts on the two soles: ``sole_ids`` (names.SIDES order) and the points'
    offsets ``corner_local`` (n_corners, 3) in their sole frame, feet r then l, ``per_foot``
    points each (the corners of the default class; any points a subclass chooses).

    The points are welded to the body of their sole, so the offsets are constant."""

    kind = ""

    def __init__(self, sole_frame_ids, points_local):
        points = np.array(points_local, dtype=float)
        if points.ndim != 3 or points.shape[0] != len(names.SIDES) or points.shape[1] < 1 or points.shape[2] != 3:
            raise ValueError(f"contact points must be ({len(names.SIDES)}, points per foot, 3), got {points.shape}")
        self.sole_ids = list(sole_frame_ids)
        self.per_foot = points.shape[1]
        self.n_corners = len(names.SIDES) * self.per_foot
        self.corner_foot = np.repeat(np.arange(len(names.SIDES)), self.per_foot)
        self.corner_local = points.reshape(self.n_corners, 3)
        self.corner_local.flags.writeable = False
        self.corner_local3 = self.corner_local.reshape(len(names.SIDES), self.per_foot, 3)

    def world_offsets(self, sole_rotations: np.ndarray, out: np.ndarray) -> np.ndarray:
        """World offsets R_foot r_i of the points from their sole origins, (feet, points,
        3) into ``out``, from the sole rotations (feet, 3, 3): one product for both feet."""
        return np.matmul(self.corner_local3, sole_rotations.transpose(0, 2, 1), out=out)


def corner_offsets(model, q) -> tuple[list[int], np.ndarray]:
    """The corner frame ids (feet r then l, names.FOOT_CORNERS order) and their offsets
    (feet, corners, 3) in their sole frame, from the world placements at ``q``."""
    data = model.createData()
    pin.framesForwardKinematics(model, data, np.asarray(q, dtype=float))
    soles = sole_ids(model)
    ids = [frame_id(model, names.corner_frame(s, c)) for s in names.SIDES for c in names.FOOT_CORNERS]
    local = np.zeros((len(ids), 3))
    for i, c in enumerate(ids):
        sole = soles[i // len(names.FOOT_CORNERS)]
        if model.frames[c].parentJoint != model.frames[sole].parentJoint:
            raise ValueError(f"corner frame {model.frames[c].name} is not on the body of its sole frame")
        oMs = data.oMf[sole]
        local[i] = oMs.rotation.T @ (data.oMf[c].translation - oMs.translation)
    return ids, local.reshape(len(names.SIDES), len(names.FOOT_CORNERS), 3)


@register_contact(DEFAULT_CONTACTS)
class SoleCorners(FootContacts):
    """The four corners of each sole (names.FOOT_CORNERS order), the model's corner frames.

    The offsets are computed from the world placements at ``q`` (any configuration gives
    them; the initial one of the run is used so the numbers stay those of the previous
    releases)."""

    @classmethod
    def from_model(cls, model, q) -> "SoleCorners":
        ids, local = corner_offsets(model, q)
        contacts = cls(sole_ids(model), local)
        contacts.corner_ids = ids
        return contacts
