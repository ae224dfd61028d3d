"""Cycle envelopes of a task study (core/analysis/cycle_envelopes.py) on config/study_reaching_small.yaml.

The four runs (12 s of the pointing task each) are simulated in this process, as a Ray
worker would (fatigue_dhm_ros/study/runner.py execute_run), then summarised by tools/study.py.
"""
import json
import textwrap

import numpy as np
import pytest

from fatigue_dhm_ros.core.model import names
from fatigue_dhm_ros.study.runner import CONFIG_DIR, StudyError, execute_run, load_signals, load_study


@pytest.fixture(scope="module")
def study_dir(tmp_path_factory):
    from fatigue_dhm_ros.tools.study import write_summary

    out = tmp_path_factory.mktemp("reaching")
    study = load_study(CONFIG_DIR / "study_reaching_small.yaml")
    results = {s.id: execute_run(s.as_dict(), out / "runs") for s in study.runs}
    summary = write_summary(study, out, results, {}, skipped=0, workers=None, address=None, elapsed=0.0,
                            init_s=0.0, interrupted=False, plots=False)   # the cycle plots: below
    return study, out, summary


@pytest.mark.slow   # a Ray study
def test_cycle_envelopes_are_percentiles_of_the_runs_cycle_means(study_dir):
    """At 0 %, 50 % and 100 % of a cycle the normalised samples fall on stored samples: the
    envelope there equals the percentile over runs of the mean over cycles 1-2 (early) and
    3-4 (late) of the samples looked up by time (cycle c spans [c T, (c + 1) T), T the cycle)."""
    from fatigue_dhm_ros.core.runtime.config_tree import task_run_config

    study, out, summary = study_dir
    cycle_s = task_run_config(study.base).task.cycle_duration      # fuller_reaching: 1 s + 1 s
    assert all(r["status"] == "ok" for r in summary["runs"]), [r["error"] for r in summary["runs"]]
    cyc = summary["envelopes"]["cycles"]
    assert cyc["runs"] == 4 and cyc["runs_without_cycles"] == 0
    assert len(cyc["percent"]) == 101 and cyc["percent"][50] == 50.0
    signals = [load_signals(out / "runs", s.id) for s in study.runs]
    for label, cycles in (("early", (1, 2)), ("late", (3, 4))):
        assert cyc[label]["cycles"] == [list(cycles)] * 4
        for idx, frac in ((0, 0.0), (50, 0.5), (100, 1.0)):
            per_run_q, per_run_hand = [], []
            for s in signals:
                rows = [int(np.argmin(np.abs(s["time"] - (c + frac) * cycle_s))) for c in cycles]
                per_run_q.append(s["q"][rows].mean(axis=0))
                per_run_hand.append(s["hand"][rows].mean(axis=0))
            for key, per_run in (("angle", per_run_q), ("hand", per_run_hand)):
                want = np.percentile(per_run, (5, 50, 95), axis=0)
                labels = names.COORDINATES if key == "angle" else "xyz"
                for i, c in enumerate(labels):
                    got = [cyc[label][key][c][p][idx] for p in ("p5", "p50", "p95")]
                    np.testing.assert_allclose(got, want[:, i], atol=2e-6, err_msg=f"{label} {key} {c} {idx}")
    # the pointing itself: at 50 % (end of the distal phase) the hand is far in front of where
    # it is at 0 % (the proximal target): distal 100 %, proximal 30 % of arm length (~0.6 m)
    hand = cyc["early"]["hand"]["x"]
    assert 0.3 < hand["p50"][50] - hand["p50"][0] < 0.6
    for env in (cyc["early"], cyc["late"]):
        for b in (*env["angle"].values(), *env["moment"].values(), *env["hand"].values()):
            assert np.all(np.array(b["p5"]) <= np.array(b["p50"]) + 1e-12)
            assert np.all(np.array(b["p50"]) <= np.array(b["p95"]) + 1e-12)


@pytest.mark.slow   # a Ray study
def test_task_study_writes_cycle_arrays_and_plots(study_dir):
    from fatigue_dhm_ros.core.analysis.cycle_envelopes import cycle_envelopes
    from fatigue_dhm_ros.tools.study_plots import plot_study

    study, out, summary = study_dir
    with np.load(out / "envelopes.npz") as z:
        assert z["cycle_early_angle_p50"].shape == (101, len(names.COORDINATES))
        assert z["cycle_late_hand_p95"].shape == (101, 3)
        np.testing.assert_allclose(z["cycle_late_moment_p5"][:, names.COORDINATES.index("arm_flex_r")],
                                   summary["envelopes"]["cycles"]["late"]["moment"]["arm_flex_r"]["p5"], atol=1e-6)
    cycles = cycle_envelopes([load_signals(out / "runs", s.id) for s in study.runs], n=study.cycles)
    written = plot_study({}, [], out / "plots", cycles)
    assert sorted(p.name for p in written) == ["cycle_arm_angles.png", "cycle_hand_path.png", "cycle_torques.png"]
    assert all(p.stat().st_size > 10_000 for p in written)
    assert json.loads((out / "summary.json").read_text())["envelopes"]["cycles"]["runs"] == 4


def test_decimation_must_divide_the_cycle(tmp_path):
    p = tmp_path / "bad.yaml"
    p.write_text("/**:\n  ros__parameters:\n    study:\n" + textwrap.indent(textwrap.dedent("""\
        base: fuller_reaching.yaml
        duration: 4.0
        population: {source: presets, presets: [male-p50]}
        output: {decimation: 30}
        """), " " * 6))
    with pytest.raises(StudyError, match=r"study\.output\.decimation.*200 steps"):
        load_study(p)
