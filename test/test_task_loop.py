"""The task in the loop: the Fuller targets are reached without fatigue; the stop criterion."""
from pathlib import Path

import numpy as np
import pytest

from fatigue_dhm_ros.core.runtime.loop import Loop
from fatigue_dhm_ros.core.runtime.scenario import Scenario

ROOT = Path(__file__).resolve().parents[1]
FULLER = ROOT / "config" / "fuller_reaching.yaml"


@pytest.fixture(scope="module")
def fuller_unfatigued():
    sc = Scenario.from_file(FULLER, {"sim.duration": 4.0, "fatigue.coordinates": ["none"]})
    loop = Loop(sc)
    data = list(loop.run())
    return sc, loop, data


def test_the_fingertip_reaches_each_fuller_target_within_1_cm(fuller_unfatigued):
    sc, loop, data = fuller_unfatigued
    misses = loop.physics.task.runner.misses
    assert sorted(misses) == [(0, 0), (0, 1), (1, 0), (1, 1)]
    for key, m in misses.items():
        assert m["hand_r"] < 0.01, (key, m)
    assert loop.stop_reason is None and len(data) == 400


def test_feedforward_tracks_the_minimum_jerk_path(fuller_unfatigued):
    """Mid-movement the fingertip follows the moving reference to a few mm (the reference
    moves ~0.5 m in 1 s); the task error is measured from the moving reference."""
    _, loop, data = fuller_unfatigued
    i = loop.task_names.index("hand_r")
    err = np.array([np.linalg.norm(d.task_errors[i]) for d in data[200:400]])
    assert err.max() < 0.03


def test_the_miss_criterion_stops_the_run():
    """A tolerance no reach can meet stops the run after stop.cycles cycles, at the last
    step of the last cycle."""
    sc = Scenario.from_file(FULLER, {"sim.duration": 10.0, "fatigue.coordinates": ["none"],
                                     "task.stop.criterion": "target_miss", "task.stop.tolerance": 1e-4,
                                     "task.stop.cycles": 2})
    loop = Loop(sc)
    data = list(loop.run())
    assert loop.stop_reason is not None and "target_miss" in loop.stop_reason
    assert len(data) == 2 * sc.task.spec.cycle_steps


def test_the_elbow_stays_at_shoulder_height_without_fatigue(fuller_unfatigued):
    """The partial task elbow_r (controller.tasks.elbow_r.axes: [z]) holds the elbow centre
    at this operator's standing shoulder height (the shoulder_r landmark) through every
    movement after the first (which starts from the initial posture): within 1 cm, while
    the fingertip still reaches its targets (test above)."""
    sc, loop, data = fuller_unfatigued
    i = loop.task_names.index("elbow_r")
    err = np.array([d.task_errors[i] for d in data[100:]])
    assert not err[:, :2].any()                        # a height task: x, y errors are 0
    assert np.abs(err[:, 2]).max() < 0.01
    # independent of the task's own error: the elbow's height from the model's kinematics
    from fatigue_dhm_ros.core.analysis.indicators import pinocchio_configuration
    from fatigue_dhm_ros.core.model.landmarks import landmarks

    human = sc.human
    shoulder_z = landmarks(human).point("shoulder_r")[2]
    z = [human.frame_position(pinocchio_configuration(human, d.q, d.base), "forearm_r")[2] for d in data[100::20]]
    assert np.abs(np.array(z) - shoulder_z).max() < 0.01
    for key, m in loop.physics.task.runner.misses.items():
        assert m["elbow_r"] < 0.01, (key, m)
