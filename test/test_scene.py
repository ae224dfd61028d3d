"""core/viz/scene.py: centre of pressure and support polygon against hand calculations and statics,
task targets and wrenches in their frames from the loop's published state."""
import itertools
from pathlib import Path

import numpy as np
import pytest

from fatigue_dhm_ros.core.model.state import pinocchio_state
from fatigue_dhm_ros.core.runtime.loop import Loop
from fatigue_dhm_ros.core.runtime.scenario import Scenario
from fatigue_dhm_ros.core.viz.scene import Scene, centre_of_pressure, convex_hull_2d

CONFIG = Path(__file__).resolve().parents[1] / "config" / "reference.yaml"


def test_cop_of_two_pure_forces_is_their_weighted_mean():
    points = np.array([[0.1, -0.1, 0.0], [0.3, 0.1, 0.0]])
    wrenches = np.array([[0, 0, 300.0, 0, 0, 0], [0, 0, 100.0, 0, 0, 0]])
    np.testing.assert_allclose(centre_of_pressure(wrenches, points), [0.15, -0.05, 0.0], atol=1e-15)


def test_cop_shifts_by_torque_over_normal_force():
    # one foot at the origin, 700 N, and a torque about y of -35 N·m: the CoP is 5 cm forward
    cop = centre_of_pressure(np.array([[0, 0, 700.0, 0, -35.0, 0]]), np.zeros((1, 3)))
    np.testing.assert_allclose(cop, [0.05, 0.0, 0.0], atol=1e-15)
    # lateral: tau_x = +fz * y
    cop = centre_of_pressure(np.array([[10.0, 0, 700.0, 14.0, 0, 3.0]]), np.zeros((1, 3)))
    np.testing.assert_allclose(cop[:2], [0.0, 0.02], atol=1e-15)
    assert centre_of_pressure(np.zeros((2, 6)), np.zeros((2, 3))) is None


def test_convex_hull_is_ccw_and_drops_interior_points():
    square = [(0, 0), (1, 0), (1, 1), (0, 1)]
    hull = convex_hull_2d(np.array(square + [(0.5, 0.5), (0.2, 0.7), (1, 0.5)]))
    assert {tuple(p) for p in hull} == set(square)
    x, y = hull[:, 0], hull[:, 1]
    area = 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)
    assert area == pytest.approx(1.0)   # positive: counter-clockwise


@pytest.fixture(scope="module")
def run():
    sc = Scenario.from_file(CONFIG, {"sim.duration": 0.3})
    loop = Loop(sc)
    steps = list(loop.run())
    return sc, loop, steps


def test_scene_of_standing_operator(run):
    sc, loop, steps = run
    scene = Scene.from_scenario(sc, loop.task_names, loop.external_bodies, path_length=5)
    frames = [scene.frame(s.q, s.base, s.contact_wrenches, s.external_wrench, s.task_errors, s.time) for s in steps]
    last, s = frames[-1], steps[-1]
    # both feet flat: support polygon = hull of the 8 sole corners, CoP inside it
    assert len(last.support_polygon) >= 4 and np.all(last.support_polygon[:, 2] == 0)
    poly = last.support_polygon[:, :2]
    edges = np.roll(poly, -1, axis=0) - poly
    rel = last.cop[:2] - poly
    assert np.all(edges[:, 0] * rel[:, 1] - edges[:, 1] * rel[:, 0] > 0)
    # quasi-static standing: the CoP lies under the centre of mass (|a_com| small), within 2 cm
    com = sc.human.com(pinocchio_state(sc.human, s.q, s.qd, s.base)[0])
    assert np.linalg.norm(last.cop[:2] - com[:2]) < 0.02
    # task targets: current − error; fixed targets do not move while the body does
    for a, b in itertools.pairwise(frames):
        np.testing.assert_allclose(a.task_targets, b.task_targets, atol=1e-9)
    assert [len(p) for p in last.task_paths] == [5] * len(loop.task_names)
    # wrenches in sole axes keep their magnitude (a rotation), and the z force is the weight share
    for local, world in zip(last.foot_wrenches, s.contact_wrenches):
        assert np.linalg.norm(local[:3]) == pytest.approx(np.linalg.norm(world[:3]))
    assert last.foot_wrenches[:, 2].sum() == pytest.approx(sc.human.mass * 9.81, rel=0.05)
