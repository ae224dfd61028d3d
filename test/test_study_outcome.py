"""A study's outcome (fatigue_dhm_ros/study/outcome.py, tools/study.py, tools/capable.py): times to stop,
percent capable, compensations and operators.csv, on a short task study whose runs stop at
different times (two sampled operators × a grid of the stop tolerance: 1 mm stops every run
after its first three cycles, 0.5 m none within the 12 s), simulated in this process."""
import csv
import json

import numpy as np
import pytest
from conftest import run_cli

from fatigue_dhm_ros.core.model import names
from fatigue_dhm_ros.study.runner import CONFIG_DIR, execute_run, load_signals, load_study

STUDY = f"""/**:
  ros__parameters:
    study:
      name: outcome_test
      base: {CONFIG_DIR / 'fuller_reaching.yaml'}
      duration: 12.0
      population: {{source: sample, n: 2, sex: both, seed: 2}}
      output: {{decimation: 5, cycles: 2}}
      grid:
        task: {{stop: {{criterion: [target_miss], tolerance: [0.001, 0.5]}}}}   # the base stops at Borg 8
"""


@pytest.fixture(scope="module")
def study_dir(tmp_path_factory):
    from fatigue_dhm_ros.tools.study import write_summary

    tmp = tmp_path_factory.mktemp("outcome")
    (tmp / "study.yaml").write_text(STUDY)
    study = load_study(tmp / "study.yaml")
    out = tmp / "out"
    results = {s.id: execute_run(s.as_dict(), out / "runs") for s in study.runs}
    summary = write_summary(study, out, results, {}, skipped=0, workers=None, address=None, elapsed=0.0,
                            init_s=0.0, interrupted=False, plots=False)
    return study, out, summary, results


def test_runs_stop_at_different_times_and_the_curve_is_the_hand_calculation(study_dir):
    study, out, summary, results = study_dir
    runs = summary["runs"]
    tight = [r for r in runs if r["grid"]["task.stop.tolerance"] == 0.001]
    loose = [r for r in runs if r["grid"]["task.stop.tolerance"] == 0.5]
    assert all(r["stopped"] and r["time_to_stop_s"] < 12.0 and r["stop_reason"].startswith("target_miss")
               for r in tight)
    assert all(not r["stopped"] and r["time_to_stop_s"] == pytest.approx(12.0) for r in loose)
    # by hand: 4 runs, 2 stop at t1 <= t2, 2 censored at 12 s: S = 3/4 after t1, 1/2 after t2
    t1, t2 = sorted(r["time_to_stop_s"] for r in tight)
    cap = summary["capable"]
    expected = [1.0, 0.75, 0.5] if t1 < t2 else [1.0, 0.5]
    assert cap["curve"]["share"] == pytest.approx(expected)
    assert cap["thresholds"]["90"]["time_s"] == t1 and cap["censored"] == 2 and cap["stopped"] == 2
    assert cap["thresholds"]["75"]["time_s"] == t2          # 3/4 is not below 75 %
    assert cap["bootstrap"]["resamples"] == 2000
    st = summary["time_to_stop"]
    assert st["all"]["n"] == 4 and {"male", "female"} <= set(st)
    assert st["male"]["mean_s"] == pytest.approx(np.mean([r["time_to_stop_s"] for r in runs
                                                          if r["operator"]["sex"] == "male"]))
    # per grid point: the tight tolerance stops everybody, the loose one nobody
    by = {g["grid"]["task.stop.tolerance"]: g for g in summary["capable_by_grid"]}
    assert by[0.001]["curve"]["share"][-1] == 0.0 and by[0.5]["curve"]["share"] == [1.0]


def test_compensations_are_late_minus_early_cycle_means(study_dir):
    """The girdle change of a censored run, recomputed here from its signals: mean
    sc_elevation_r over cycles 3-4 minus over cycles 1-2 (the study's output.cycles = 2)."""
    study, out, summary, results = study_dir
    loose = next(r for r in summary["runs"] if r["grid"]["task.stop.tolerance"] == 0.5)
    sig = load_signals(out / "runs", loose["id"])
    cyc = sig["task_state"][:, 0].astype(int)
    j = names.COORDINATES.index("sc_elevation_r")

    def mean_over(cycles):
        return np.mean([np.degrees(sig["q"][cyc == c, j]).mean() for c in cycles])

    with open(out / "operators.csv") as f:
        rows = {r["run"]: r for r in csv.DictReader(f)}
    assert len(rows) == 4
    row = rows[loose["id"]]
    assert float(row["girdle_elevation_deg"]) == pytest.approx(mean_over((3, 4)) - mean_over((1, 2)), abs=1e-9)
    assert row["stopped"] == "False" and float(row["stature_m"]) == loose["operator"]["stature"]
    assert {"strength_scale", "endurance_scale", "strength.arm_add", "time_to_stop_s", "stop_reason",
            "humerothoracic_elevation_deg", "com_lateral_mm", "trunk_range_deg"} <= set(row)
    comp = summary["compensations"]
    assert comp["runs"] == 2                 # the stopped runs have too few complete cycles
    assert 0.0 <= comp["girdle_elevation_deg"]["share_showing"] <= 1.0


def test_capable_cli_prints_the_curve_and_the_grid(study_dir):
    study, out, summary, _ = study_dir
    res = run_cli("capable", out, "--json", "--resamples", 200)    # the tools in this process: no fresh one needed
    assert res.returncode == 0, res.stderr
    rep = json.loads(res.stdout)
    assert rep["curve"] == summary["capable"]["curve"] and rep["bootstrap"]["resamples"] == 200
    g = rep["grid"]["task.stop.tolerance"]
    assert g["values"] == [[0.001, 0.0], [0.5, 1.0]] and g["reaching"] == [0.5]
    res = run_cli("capable", out)
    assert res.returncode == 0 and "90 % capable for" in res.stdout and "resamples" in res.stdout
    res = run_cli("capable", out / "runs")
    # runs/ of a study without bags: neither a study nor bags
    assert res.returncode == 2 and "neither a study directory" in res.stderr and "no metadata.yaml" in res.stderr


def test_quick_look_options_replace_the_file_keys(tmp_path):
    from fatigue_dhm_ros.tools.study import QUICK_LOOKS

    study = load_study(CONFIG_DIR / "study_reaching_small.yaml",
                       {"study.population.n": 3, "study.population.seed": 9, "study.duration": 4.0})
    assert len(study.runs) == 3 and all(r.params["sim.duration"] == 4.0 for r in study.runs)
    assert [k for _, k in QUICK_LOOKS] == ["study.population.n", "study.population.seed", "study.duration"]
    res = run_cli("study", CONFIG_DIR / "study_presets.yaml", "--out", tmp_path / "o", "--n", 3)
    assert res.returncode == 2 and "study.population.n" in res.stderr and "--n" in res.stderr
    res = run_cli("study", CONFIG_DIR / "study_small.yaml", "--out", tmp_path / "o", "--max-duration", 0)
    assert res.returncode == 2 and "--max-duration" in res.stderr
    assert not (tmp_path / "o").exists()
