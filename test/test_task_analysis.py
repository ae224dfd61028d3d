"""Cycle segmentation and per-cycle indicators of task runs."""
import numpy as np
import pytest

from fatigue_dhm_ros.core.analysis.indicators import AnalysisError
from fatigue_dhm_ros.core.analysis.task_analysis import (
    block_tubes,
    early_late_cycles,
    matched_phase_sd,
    normalised,
    segment_cycles,
    task_state_from_params,
)
from fatigue_dhm_ros.core.control.task_plan import parse_task
from fatigue_dhm_ros.tools.simulate import simulate

DT = 0.01


def spec_of(**over):
    flat = {"task.phases": ["out", "back"], "task.out.duration": 1.0, "task.back.duration": 0.5,
            "task.out.hand_r.origin": "shoulder_r"}
    flat.update(over)
    return parse_task(flat, DT, ["hand_r"])


def test_segmentation_of_a_synthetic_run():
    spec = spec_of()
    steps = np.arange(0, 400)                       # 2 full cycles of 150 steps + 100 steps
    times = steps * DT
    ts = task_state_from_params(spec, steps)
    segs = segment_cycles(times, ts)
    assert [s["cycle"] for s in segs] == [0, 1, 2]
    assert [(s["i0"], s["i1"]) for s in segs] == [(0, 150), (150, 300), (300, 400)]
    assert segs[1]["start_s"] == pytest.approx(1.5) and segs[1]["end_s"] == pytest.approx(3.0)
    assert [s["complete"] for s in segs] == [True, True, False]
    assert [(p["phase"], p["i0"], p["i1"]) for p in segs[0]["phases"]] == [(0, 0, 100), (1, 100, 150)]
    # a bag that starts mid-cycle: the first cycle is not complete
    segs = segment_cycles(times[40:], ts[40:])
    assert segs[0]["cycle"] == 0 and not segs[0]["complete"] and segs[1]["complete"]


def test_a_phase_repeated_back_to_back_is_two_phases():
    spec = spec_of(**{"task.cycle": ["out", "out", "back"]})
    steps = np.arange(spec.cycle_steps)
    segs = segment_cycles(steps * DT, task_state_from_params(spec, steps))
    assert [(p["phase"], p["i0"], p["i1"]) for p in segs[0]["phases"]] == [(0, 0, 100), (0, 100, 200), (1, 200, 250)]


def test_segmentation_refuses_mismatched_rows():
    with pytest.raises(AnalysisError):
        segment_cycles(np.arange(5) * DT, np.zeros((4, 3)))


def test_normalisation_and_tubes():
    x = np.arange(10.0)[:, None] * [1.0, 2.0]       # linear in time
    n = normalised(x, 2, 6)                          # samples 2..6 (the next cycle's first)
    assert n.shape == (101, 2) and n[0, 0] == 2 and n[-1, 0] == 6 and n[50, 1] == pytest.approx(8.0)
    paths = np.stack([np.full((101, 3), c, float) for c in range(5)])
    tubes = block_tubes(paths, 2)
    assert [(t["first"], t["last"]) for t in tubes] == [(0, 1), (2, 3), (4, 4)]
    assert np.allclose(tubes[0]["mean"], 0.5) and np.allclose(tubes[0]["sd"], 0.5) and np.allclose(tubes[2]["sd"], 0)
    assert np.allclose(matched_phase_sd(paths), np.std([0, 1, 2, 3, 4]))
    assert early_late_cycles([{"complete": True}] * 25, 10) == (list(range(1, 11)), list(range(15, 25)))
    assert early_late_cycles([{"complete": True}] * 5, 10, skip=0) == ([0, 1], [3, 4])


def test_segmentation_from_a_synthetic_bag(tmp_path):
    """/dhm/task_state written to a bag as physics publishes it, read back and cut into cycles."""
    from fatigue_dhm_ros import messages
    from fatigue_dhm_ros.core.analysis.task_analysis import read_task_state
    from fatigue_dhm_ros.core.bagio.bag import BagWriter

    spec = spec_of()
    steps = np.arange(0, 330)
    with BagWriter(tmp_path / "bag", "mcap", {}) as w:
        for k in steps:
            w.write(messages.TASK_STATE, messages.ARRAY_TYPE, messages.time_to_ns(k * DT),
                    messages.cdr_array(messages.TASK_STATE, k * DT, int(k), spec.task_state(int(k))))
    ts = read_task_state(tmp_path / "bag", steps)
    assert np.array_equal(ts, task_state_from_params(spec, steps))
    segs = segment_cycles(steps * DT, ts)
    assert [(s["cycle"], s["i0"], s["i1"], s["complete"]) for s in segs] == [
        (0, 0, 150, True), (1, 150, 300, True), (2, 300, 330, False)]
    with pytest.raises(AnalysisError, match="lacks steps"):
        read_task_state(tmp_path / "bag", np.arange(0, 340))


@pytest.mark.slow   # simulate and analyze
def test_analyze_a_task_bag(tmp_path):
    """`fatigue-dhm analyze` on a short reaching bag: summary.json `task` and the task plots."""
    import json
    import warnings
    from pathlib import Path

    from conftest import run_cli

    cfg = Path(__file__).resolve().parents[1] / "config" / "fuller_reaching.yaml"
    bag, out = tmp_path / "bag", tmp_path / "out"
    assert simulate(str(cfg), 4.5, str(bag)) == 450      # the command's function, in this process
    with warnings.catch_warnings(record=True) as caught:   # the command in this process too: every warning kept
        warnings.simplefilter("always")
        res = run_cli("analyze", bag, "--out", out)
    assert res.returncode == 0, res.stderr
    assert "Warning" not in res.stderr, res.stderr   # e.g. matplotlib's legend of an empty panel
    # what a fresh process would have printed (its default filters hide the deprecation kinds)
    shown = [w for w in caught if not issubclass(w.category, (DeprecationWarning, PendingDeprecationWarning))]
    assert not shown, [f"{w.category.__name__}: {w.message}" for w in shown]
    task = json.loads((out / "summary.json").read_text())["task"]
    assert task["task_state_source"] == "/dhm/task_state"
    assert [c["cycle"] for c in task["cycles"]] == [0, 1, 2] and task["n_complete_cycles"] == 2
    c1 = task["cycles"][1]
    assert c1["start_s"] == pytest.approx(2.0) and c1["end_s"] == pytest.approx(4.0)
    assert set(c1["miss_m"]) == {"0:distal", "1:proximal"} and c1["miss_m"]["0:distal"]["hand_r"] < 0.01
    assert c1["angle_range_deg"]["elbow_flex_r"] > 30 and c1["moment_range_Nm"]["arm_flex_r"] > 0
    assert task["stopped_at_s"] == pytest.approx(4.49) and task["stop_reason"].startswith("duration")
    for name in ("task_hand_paths.png", "task_ranges.png", "task_ranges_all.png", "task_phase_sd.png"):
        assert (out / name).is_file(), name
    # early vs late needs 3 complete cycles (cycle 0, one early, one late): not in 4.5 s
    assert not (out / "task_early_late.png").exists() and "early_late_cycles" in task


def test_the_task_configuration_comes_from_the_tree_not_from_the_analysis():
    """core/analysis/task_analysis.py parses no parameter: its caller passes the run's tree
    (core/runtime/config_tree.py task_run_config), whose task is the loop's, or None without a
    task section; a bad task key is an AnalysisError naming it."""
    import ast
    from pathlib import Path

    from fatigue_dhm_ros.core.config.params import load_params
    from fatigue_dhm_ros.core.runtime.config_tree import ScenarioConfig, task_run_config

    source = (Path(__file__).resolve().parents[1] / "fatigue_dhm_ros" / "core" / "analysis" / "task_analysis.py")
    called = {node.func.attr if isinstance(node.func, ast.Attribute) else getattr(node.func, "id", "")
              for node in ast.walk(ast.parse(source.read_text())) if isinstance(node, ast.Call)}
    assert not called & {"from_params", "ParamReader", "parse_task", "sim_dt"}, called
    flat = load_params(Path(__file__).resolve().parents[1] / "config" / "fuller_reaching.yaml")
    config = task_run_config(flat)
    assert config.task == ScenarioConfig.from_params(flat).task and config.task.phases[0].name == "distal"
    assert task_run_config({"human.stature": 1.8, "dt": 0.01}) is None      # no task: the rest is not read
    with pytest.raises(AnalysisError, match=r"task\.cycles"):
        task_run_config({**flat, "task.cycles": -1})
