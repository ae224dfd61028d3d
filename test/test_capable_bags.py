"""``fatigue-dhm capable`` on recorded runs (issue 21, deliverable 3): a bag or a directory of bags
gives its stop from /dhm/exertion (fatigue_dhm_ros/study/runner.py ``bag_record``, ``run_stop``):
against a hand-computed Kaplan–Meier curve of synthetic bags, and the study directory against
the bags of the same runs."""

from __future__ import annotations

import json

import numpy as np
import pytest

from fatigue_dhm_ros import cli, messages
from fatigue_dhm_ros.core.bagio.bag import BagWriter
from fatigue_dhm_ros.core.config.params import dump_params
from fatigue_dhm_ros.tools.capable import capable_report

DT = 0.01


def write_exertion_bag(path, borg, params=None, task_stop=None):
    """A bag holding only /dhm/exertion, one message per step k = 0..len(borg)-1 at t_k = k dt,
    with the run's parameters (and the task's stop) as metadata."""
    meta = {"params": dump_params({"sim.dt": DT, "sim.duration": 10.0, "human.sex": "female", **(params or {})})}
    if task_stop is not None:
        meta["task_stop"] = task_stop
    spec = messages.SPECS[messages.EXERTION]
    with BagWriter(str(path), "mcap", meta) as w:
        for k, b in enumerate(borg):
            t = k * DT
            w.write(messages.EXERTION, spec.msgtype, messages.time_to_ns(t),
                    messages.cdr_array(messages.EXERTION, t, k, np.array([b, b, 0.0])))
    return path


def ramp(steps: int, reach8_at: int | None) -> np.ndarray:
    """Borg rising linearly to exactly 8 at step ``reach8_at`` (None: it stays at 5)."""
    k = np.arange(steps, dtype=float)
    if reach8_at is None:
        return np.full(steps, 5.0)
    return np.minimum(8.0 * k / reach8_at, 10.0)


@pytest.fixture
def bags(tmp_path):
    d = tmp_path / "recorded"
    d.mkdir()
    write_exertion_bag(d / "a", ramp(32, 30))                     # Borg 8 at step 30: stops at 0.31 s
    write_exertion_bag(d / "b", ramp(82, 80))                     # Borg 8 at step 80: stops at 0.81 s
    write_exertion_bag(d / "c", ramp(50, None))                   # never: censored at its end, 0.50 s
    write_exertion_bag(d / "d", ramp(40, None), {"human.preset": "male-p50"},   # the task's own stop: 0.40 s
                       task_stop={"steps": 40, "reason": "exhaustion: the target was missed"})
    return d


def test_bags_give_the_hand_computed_curve(bags):
    rep = capable_report(bags, resamples=50)
    stops = {s["run"]: s for s in rep["stops"]}
    assert {k: (round(s["time_s"], 12), s["stopped"]) for k, s in stops.items()} == {
        "a": (0.31, True), "b": (0.81, True), "c": (0.5, False), "d": (0.4, True)}
    assert stops["a"]["reason"].startswith("exertion") and stops["d"]["reason"].startswith("exhaustion")
    assert stops["a"]["sex"] == "female" and stops["d"]["sex"] == "male" and stops["d"]["operator"] == "male-p50"
    # by hand: 0.31 s: 1 of 4 at risk stops, 3/4; 0.40 s: 1 of 3, 3/4 · 2/3 = 1/2; (0.50 s censored)
    # 0.81 s: 1 of 1, 0
    np.testing.assert_allclose(rep["curve"]["time_s"], [0.0, 0.31, 0.40, 0.81], atol=1e-12)
    np.testing.assert_allclose(rep["curve"]["share"], [1.0, 0.75, 0.5, 0.0], atol=1e-12)
    assert rep["thresholds"]["90"]["time_s"] == pytest.approx(0.31)
    # one bag alone
    one = capable_report(bags / "b", resamples=10)
    assert one["operators"] == 1 and one["stops"][0]["time_s"] == pytest.approx(0.81)


def test_the_cli_prints_the_curve_of_bags(bags, capsys):
    assert cli.main(["capable", str(bags), "--json", "--resamples", "20"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["operators"] == 4 and doc["stopped"] == 3 and doc["censored"] == 1


def test_a_bag_without_exertion_or_no_bag_is_an_error_naming_it(tmp_path, capsys):
    d = tmp_path / "plain"
    spec = messages.SPECS[messages.TASK_STATE]
    with BagWriter(str(d / "run"), "mcap", {"params": dump_params({"sim.dt": DT})}) as w:
        w.write(messages.TASK_STATE, spec.msgtype, 0, messages.cdr_array(messages.TASK_STATE, 0.0, 0,
                                                                           np.zeros(3)))
    assert cli.main(["capable", str(d)]) == 2
    err = capsys.readouterr().err
    assert "has no /dhm/exertion" in err and str(d / "run") in err
    (tmp_path / "empty").mkdir()
    assert cli.main(["capable", str(tmp_path / "empty")]) == 2
    assert "neither a study directory" in capsys.readouterr().err
