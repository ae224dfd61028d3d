"""Percent capable over time (core/analysis/capable.py): Kaplan–Meier against a hand calculation and a
second implementation, the bootstrap, and the exertion stop that plugs in."""
import numpy as np
import pytest

from fatigue_dhm_ros.core.analysis import capable
from fatigue_dhm_ros.core.analysis.capable import (
    BORG_STOP,
    CapableError,
    OperatorStop,
    bootstrap,
    capable_summary,
    kaplan_meier,
    operator_stop,
    share_at,
    time_below,
    time_to_stop_stats,
)

# six operators: stops at 2, 3, 5, 8 s; two reach their run's end (censored) at 3 s and 7 s
TIMES = np.array([2.0, 3.0, 3.0, 5.0, 7.0, 8.0])
STOPPED = np.array([True, True, False, True, False, True])


def product_limit(times, stopped):
    """The Kaplan–Meier product by hand: at each event time, × (1 − d / n at risk); an
    operator censored at an event time is still at risk there (the usual convention)."""
    out = []
    s = 1.0
    for t in sorted(set(times[stopped])):
        at_risk = np.sum(times >= t)
        d = np.sum((times == t) & stopped)
        s *= 1 - d / at_risk
        out.append((t, s))
    return out


def test_kaplan_meier_equals_the_hand_calculation():
    # by hand: 2 s: 5/6; 3 s: 5/6 · 4/5 = 2/3; (censored at 3: 3 at risk at 5 s) 5 s: 2/3 · 2/3 = 4/9;
    # (censored at 7) 8 s: 4/9 · 0 = 0
    t, s = kaplan_meier(TIMES, STOPPED)
    np.testing.assert_allclose(t, [2, 3, 5, 8])
    np.testing.assert_allclose(s, [5 / 6, 2 / 3, 4 / 9, 0.0], rtol=1e-12)
    np.testing.assert_allclose(s, [v for _, v in product_limit(TIMES, STOPPED)], rtol=1e-12)
    curve = (t, s)
    assert time_below(curve, 0.9) == 2.0 and time_below(curve, 0.75) == 3.0 and time_below(curve, 0.5) == 5.0
    assert share_at(curve, 1.99) == 1.0 and share_at(curve, 2.0) == pytest.approx(5 / 6)
    assert share_at(curve, 7.9) == pytest.approx(4 / 9)


def test_without_censoring_it_is_the_share_not_yet_stopped():
    rng = np.random.default_rng(3)
    times = rng.exponential(300.0, 57)
    t, s = kaplan_meier(times, np.ones(57, bool))
    for probe in (50.0, 200.0, 600.0):
        assert share_at((t, s), probe) == pytest.approx(np.mean(times > probe), abs=1e-12)


def test_a_random_censored_sample_agrees_with_the_product_limit():
    rng = np.random.default_rng(7)
    times = np.round(rng.exponential(200.0, 80), 0)     # rounded: ties between events and censorings
    stopped = rng.random(80) < 0.7
    t, s = kaplan_meier(times, stopped)
    hand = product_limit(times, stopped)
    np.testing.assert_allclose(t, [x for x, _ in hand])
    np.testing.assert_allclose(s, [v for _, v in hand], rtol=1e-10)
    # the bootstrap's numpy estimator is the same step function
    t2, s2 = capable.product_limit(times, stopped)
    np.testing.assert_array_equal(t2, t)
    np.testing.assert_allclose(s2, s, rtol=1e-12)


def test_nobody_stops_the_curve_stays_at_one_and_no_level_is_crossed():
    stops = [OperatorStop(f"r{i}", 60.0, False, "censored") for i in range(5)]
    cap = capable_summary(stops, n_resamples=50)
    assert cap["curve"] == {"time_s": [0.0], "share": [1.0]}
    assert cap["thresholds"]["90"]["time_s"] is None and cap["thresholds"]["90"]["ci_high_s"] is None
    assert cap["thresholds"]["90"]["resamples_beyond"] == 1.0


def test_bootstrap_is_seeded_and_brackets_the_estimate():
    rng = np.random.default_rng(11)
    times = rng.normal(450.0, 90.0, 40).clip(10)
    stopped = np.ones(40, bool)
    a = bootstrap(times, stopped, (0.9, 0.75), n_resamples=400, seed=5)
    b = bootstrap(times, stopped, (0.9, 0.75), n_resamples=400, seed=5)
    assert a == b
    curve = kaplan_meier(times, stopped)
    for lv in (0.9, 0.75):
        est = time_below(curve, lv)
        assert a[lv]["low"] <= est <= a[lv]["high"]
    # with no censoring the 90 % time is the 4th-lowest of 40 times (3/40 < 10 %, 4/40 is not below 90 %... )
    assert time_below(curve, 0.9) == np.sort(times)[4]
    # the 10 %-quantile's spread: the CI of 40 normal draws spans some SDs/sqrt(n), not zero, not all
    assert 10.0 < a[0.9]["high"] - a[0.9]["low"] < 300.0


def test_exertion_stops_an_operator_where_borg_reaches_8():
    t = np.linspace(0, 100, 101)
    borg = t / 10.0                                      # reaches 8 at t = 80 s
    s = operator_stop("r", 100.0, None, exertion=(t, borg))
    assert s.stopped and s.time_s == 80.0 and "Borg" in s.reason and BORG_STOP == 8.0
    s = operator_stop("r", 50.0, "exhaustion: target missed", exertion=(t, borg))   # the task stopped first
    assert s.time_s == 50.0 and s.reason.startswith("exhaustion")
    s = operator_stop("r", 100.0, None, exertion=(t, np.full(101, 7.9)))
    assert not s.stopped and s.time_s == 100.0


def test_time_to_stop_statistics_by_sex():
    stops = [OperatorStop(f"m{i}", t, True, "x", "male") for i, t in enumerate((100.0, 200.0, 300.0))]
    stops += [OperatorStop(f"f{i}", t, i < 1, "x", "female") for i, t in enumerate((50.0, 150.0))]
    st = time_to_stop_stats(stops)
    assert st["male"]["mean_s"] == 200.0 and st["male"]["sd_s"] == pytest.approx(100.0)
    assert st["male"]["p50_s"] == 200.0 and st["male"]["km_median_s"] == 200.0
    assert st["female"]["censored"] == 1 and st["all"]["n"] == 5


def test_bad_times_are_refused():
    with pytest.raises(CapableError, match="no operator"):
        capable_summary([])
    with pytest.raises(CapableError, match="finite"):
        capable_summary([OperatorStop("r", float("nan"), True, "x")])


def _grid_stops():
    """Ten operators at each of three forces and two target heights (grid points crossed):
    at 10 N nobody stops within 600 s; at 20 N one in ten of each height (at 300 s); at 40 N
    half of them (at 200 s); at the higher target (z 0.2 m) one more at 40 N."""
    grids, stops = {}, []
    for force, stopping in ((10.0, 0), (20.0, 1), (40.0, 5)):
        for z in (0.0, 0.2):
            extra = 1 if (force == 40.0 and z == 0.2) else 0
            for i in range(10):
                run = f"f{force:g}-z{z:g}-{i}"
                grids[run] = {"task.distal.force.magnitude": force, "task.distal.hand_r.offset": [0.3, 0.0, z],
                              "task.proximal.hand_r.offset": [0.1 * (i % 2), 0.0, 0.0]}
                stopped = i < stopping + extra
                stops.append(OperatorStop(run, 200.0 if force == 40.0 and stopped else 300.0 if stopped else 600.0,
                                          stopped, "x"))
    return grids, stops


def test_levers_give_the_force_and_the_heights_at_which_90_percent_reach_a_duration():
    from fatigue_dhm_ros.study.outcome import grid_capable, levers

    grids, stops = _grid_stops()
    by_grid = grid_capable(grids, stops, 600.0)
    # by hand (no censoring before 600 s): share at 600 s = 1 - stopped / n per value
    assert by_grid["task.distal.force.magnitude"]["values"] == [[10.0, 1.0], [20.0, 0.9], [40.0, 0.45]]
    h = by_grid["task.distal.hand_r.offset"]
    assert h["component"] == "z" and h["values"] == [[0.0, pytest.approx(24 / 30)], [0.2, pytest.approx(23 / 30)]]
    assert "task.proximal.hand_r.offset" not in by_grid          # varies in x: not a height
    lv = levers(by_grid, 600.0)
    force = lv["force"]["keys"]["task.distal.force.magnitude"]
    assert lv["force"]["in_grid"] and force["limit"] == 20.0 and force["reaching"] == [10.0, 20.0]
    assert lv["target_height"]["in_grid"] and lv["target_height"]["keys"]["task.distal.hand_r.offset"]["reaching"] == []
    # only forces the whole grid cannot carry: no limit
    heavy = {r: {"task.distal.force.magnitude": g["task.distal.force.magnitude"]} for r, g in grids.items()
             if g["task.distal.force.magnitude"] == 40.0 or r.startswith("f20")}
    lv2 = levers(grid_capable(heavy, [s for s in stops if s.run in heavy], 600.0), 600.0)
    assert lv2["force"]["keys"]["task.distal.force.magnitude"]["limit"] == 20.0
    lv3 = levers(grid_capable({r: g for r, g in heavy.items() if r.startswith("f40")} |
                              {f"x{i}": {"task.distal.force.magnitude": 50.0} for i in range(2)},
                              [s for s in stops if s.run.startswith("f40")] +
                              [OperatorStop(f"x{i}", 10.0, True, "x") for i in range(2)], 600.0), 600.0)
    assert lv3["force"]["keys"]["task.distal.force.magnitude"]["limit"] is None


def test_the_verdict_says_what_would_change_it_or_that_the_grid_lacks_it():
    from fatigue_dhm_ros.study.outcome import grid_capable, levers
    from fatigue_dhm_ros.tools.report_verdict import study_changes

    grids, stops = _grid_stops()
    cap = capable_summary(stops, n_resamples=50)
    by_grid = grid_capable(grids, stops, 600.0)
    text = " ".join(study_changes(cap, by_grid, levers(by_grid, 600.0)))
    assert "maximum duration for the 5th-percentile operator" in text
    assert ("The task's force at which 90 % keep the task up for 10.0 min (600 s), by the grid of "
            "task.distal.force.magnitude: up to 20 N; share capable per value: 10 N: 100 %, 20 N: 90 %, "
            "40 N: 45 %.") in text
    assert ("The target height at which 90 % keep the task up for 10.0 min (600 s), by the grid of "
            "task.distal.hand_r.offset (its z): none of the grid's heights") in text
    bare = " ".join(study_changes(cap, {}, levers({}, 600.0)))
    assert "The task's force at which 90 % keep the task up for 10.0 min (600 s): not in this study's grid" in bare
    assert "The target height at which 90 % keep the task up for 10.0 min (600 s): not in this study's grid" in bare


def test_a_study_grid_of_target_heights_is_read_as_heights(tmp_path):
    """A grid over a target's scaled_offset whose values differ in z only is a target-height
    lever (the loader accepts vector grid values; no simulation)."""
    from fatigue_dhm_ros.study.outcome import grid_capable, levers
    from fatigue_dhm_ros.study.runner import load_study

    path = tmp_path / "heights.yaml"
    path.write_text("/**:\n  ros__parameters:\n    study:\n      base: fuller_reaching.yaml\n"
                    "      duration: 4.0\n      population: {source: presets, presets: [male-p50, female-p50]}\n"
                    "      grid:\n        task:\n          distal:\n"
                    "            hand_r: {scaled_offset: [[0.9, 0.0, 0.0], [0.9, 0.0, 0.1]]}\n")
    study = load_study(path)
    grids = {r.id: r.grid for r in study.runs}
    assert sorted(g["task.distal.hand_r.scaled_offset"][2] for g in grids.values()) == [0.0, 0.0, 0.1, 0.1]
    stops = [OperatorStop(r.id, 2.0 if r.grid["task.distal.hand_r.scaled_offset"][2] > 0 else 4.0,
                          r.grid["task.distal.hand_r.scaled_offset"][2] > 0, "x") for r in study.runs]
    lv = levers(grid_capable(grids, stops, 4.0), 4.0)["target_height"]
    key = lv["keys"]["task.distal.hand_r.scaled_offset"]
    assert lv["in_grid"] and key["values"] == [[0.0, 1.0], [0.1, 0.0]] and key["reaching"] == [0.0]
    assert "scale" in key["unit"]


def test_the_verdict_names_the_unit_whose_exertion_set_the_stops():
    """The study verdict names the muscle-group unit the exertion stops name (parsed from the stop
    reason task_plan writes), not the coordinate with the least capacity, when runs stopped that way."""
    from fatigue_dhm_ros.core.control.task_plan import StopCriterion, stop_unit
    from fatigue_dhm_ros.tools.report_verdict import study_verdict

    rule = StopCriterion(criterion="exertion")
    units = ("upper_trapezius_r", "deltoid_ant_mid_r")
    reasons = [rule.exertion_reason(100, (8.2, 8.5, 1), units), rule.exertion_reason(90, (8.0, 8.1, 1), units),
               rule.exertion_reason(80, (8.1, 8.3, 0), units), "target_miss: hand_r off by 0.05 m"]
    parsed = [stop_unit(r) for r in reasons]
    assert parsed == ["deltoid_ant_mid_r", "deltoid_ant_mid_r", "upper_trapezius_r", None]
    cap = capable_summary(_grid_stops()[1], n_resamples=50)
    text = " ".join(study_verdict(cap, [], [("arm_flex_r", "positive")], [u for u in parsed if u]))
    assert "muscle-group unit deltoid_ant_mid_r: its exertion set the stop in 2 of 3 stopped runs" in text
    assert "arm_flex_r" not in text
    fallback = " ".join(study_verdict(cap, [], [("arm_flex_r", "positive")]))
    assert "The limiting unit is arm_flex_r positive" in fallback
