"""config/study_fuller_population.yaml: the Fuller task across a population (issue 21, deliverable 1).

Loaded and expanded by the study loader only (fatigue_dhm_ros/study/runner.py ``load_study``); no simulation.
"""

from __future__ import annotations

import math

import pytest

from fatigue_dhm_ros.core.model.fatigue import DEFAULT_GROUPS, FatigueConfig, FatigueModel
from fatigue_dhm_ros.core.runtime.scenario import Scenario
from fatigue_dhm_ros.study.runner import CONFIG_DIR, load_study

STUDY = CONFIG_DIR / "study_fuller_population.yaml"


@pytest.fixture(scope="module")
def study():
    return load_study(STUDY)


def test_forty_operators_twenty_of_each_sex(study):
    assert len(study.runs) == 40
    sexes = [r.operator["sex"] for r in study.runs]
    assert sexes.count("male") == 20 and sexes.count("female") == 20
    assert len({r.id for r in study.runs}) == 40
    # sampled bodies, not one body 40 times
    assert len({(r.params["human.stature"], r.params["human.mass"]) for r in study.runs}) == 40


def test_every_run_is_the_fuller_task_to_the_exertion_stop_or_20_min(study):
    assert study.base_path.name == "fuller_reaching.yaml"
    for r in study.runs:
        p = r.params
        assert p["sim.duration"] == 1200.0
        assert p["task.stop.criterion"] == "exertion" and p["task.stop.threshold"] == 8.0
        assert p["fatigue.unit_map"] == "upper_limb"
        assert p["controller.adaptation.model"] == "static_effort"
        sc = Scenario.from_params(p)          # every run resolves through the configuration tree
        assert sc.steps * sc.dt == pytest.approx(1200.0)


def test_between_subject_spread_applies_to_strength_and_endurance(study):
    strength = {r.params["strength.scale_of.elbow_flex_r"] for r in study.runs}
    shoulder_F = {r.params["fatigue.groups.shoulder.F"] for r in study.runs}
    assert len(strength) == 40 and len(shoulder_F) == 40
    # the endurance factor divides F and R: F/(F+R) (the residual-capacity floor) is kept
    F0, R0, _ = DEFAULT_GROUPS["shoulder"]
    for r in study.runs:
        F, R = r.params["fatigue.groups.shoulder.F"], r.params["fatigue.groups.shoulder.R"]
        assert F / (F + R) == pytest.approx(F0 / (F0 + R0), rel=1e-12)


def test_trapezius_units_carry_the_operators_endurance_factor(study):
    """The assumed upper-trapezius row (fatigue.groups.trapezius) gets the population's pooled
    endurance factor, and the unit map's upper_trapezius units run on that scaled row."""
    F0, R0, _ = DEFAULT_GROUPS["trapezius"]
    factors = []
    for r in study.runs[:4]:
        e = r.operator["endurance_scale"]          # the pooled factor: trapezius has no CV of its own
        assert "trapezius" not in r.operator["endurance_scale_of"]
        config = FatigueConfig.from_params(r.params)
        model = FatigueModel(config, dt=0.01)
        for side in ("r", "l"):
            k = config.unit_map.names.index(f"upper_trapezius_{side}")
            assert config.unit_map.rows[k] == "trapezius"
            assert model.units.F[k] == pytest.approx(F0 / e, rel=1e-12)
            assert model.units.R[k] == pytest.approx(R0 / e, rel=1e-12)
        factors.append(e)
    assert len(set(factors)) == 4 and all(not math.isclose(e, 1.0) for e in factors)


def test_quick_look_overrides(study):
    quick = load_study(STUDY, {"study.population.n": 4, "study.duration": 60.0})
    assert len(quick.runs) == 4 and [r.operator["sex"] for r in quick.runs] == ["male", "female"] * 2
    assert all(r.params["sim.duration"] == 60.0 for r in quick.runs)
    # the first operators of the quick look are those of the full study
    assert [r.operator for r in quick.runs] == [r.operator for r in study.runs[:4]]
