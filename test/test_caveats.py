"""The caveats of a report (core/analysis/caveats.py) against hand calculations and the strength table."""
from fatigue_dhm_ros.core.analysis.caveats import hand_misses, limit_cycles, strength_row_caveat, switch_rate
from fatigue_dhm_ros.core.model import strength_sources as src


def test_switch_rate_and_limit_cycles():
    # 30 episodes from t = 30 s to 90 s: 60 switches in 1 min
    assert switch_rate(30, 30.0, 90.0) == 60.0
    binding = [{"coordinate": "arm_add_r", "direction": "negative", "first_time": 30.0, "episodes": 30},
               {"coordinate": "sc_elevation_r", "direction": "positive", "first_time": 0.0, "episodes": 5}]
    # the second: 10 switches in 1.5 min = 6.7/min, below 10/min
    assert [x["unit"] for x in limit_cycles(binding, 90.0)] == ["arm_add_r negative"]
    assert limit_cycles(binding, 90.0)[0]["switches_per_min"] == 60.0


def test_hand_misses_above_the_stop_tolerance():
    task = {"stop_criterion": {"tolerance_m": 0.03, "tasks": ["hand_r"]},
            "cycles": [{"cycle": 0, "miss_m": {"0:distal": {"hand_r": 0.01, "elbow_r": 0.2}}},
                       {"cycle": 1, "miss_m": {"0:distal": {"hand_r": 0.05}, "1:proximal": {"hand_r": 0.04}}},
                       {"cycle": 2, "miss_m": {"0:distal": {"hand_r": 0.031}}}]}
    m = hand_misses(task)
    assert m == {"tolerance_m": 0.03, "cycles": [1, 2], "worst_m": 0.05, "worst_cycle": 1, "task": "hand_r"}
    task["stop_criterion"]["tolerance_m"] = 0.1
    assert hand_misses(task) is None            # the elbow's 0.2 m is not a watched task


def test_strength_rows_that_are_estimates_or_derived():
    est = [r for r in src.ROWS if r.estimate]
    assert est, "the table has estimated rows"
    r = est[0]
    assert strength_row_caveat(f"{r.coord}_r" if r.coord.startswith("hip") else r.coord,
                               ("positive", "negative")[r.direction], "male").startswith("an estimate")
    # a men-only source: women's row derived, men's measured
    assert strength_row_caveat("neck_flexion", "positive", "female").startswith("derived for women")
    assert strength_row_caveat("neck_flexion", "positive", "male") is None
    assert strength_row_caveat("elbow_flex_r", "positive", "female") is None     # Harbo 2012, both sexes
