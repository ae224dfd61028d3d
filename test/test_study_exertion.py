"""A study's envelopes at matched exertion (Borg 2 against 8) and its percent capable from its bags
(issue 21, deliverables 2 and 3).

Four runs of the Fuller task, in this process as a Ray worker would run them (fatigue_dhm_ros/study/runner.py
``execute_run``), with bags: two operators × the right shoulder's rotators held at 70 % or 55 %
of their maximum (``fatigue.imposed``), so that Borg CR-10 8 comes within seconds in some runs
and not in others. Checked against the bags (every step), an independent record of the runs.
"""

from __future__ import annotations

import textwrap

import numpy as np
import pytest

from fatigue_dhm_ros.core.analysis.task_analysis import matched_exertion_cycles, read_exertion
from fatigue_dhm_ros.core.bagio.rundata import load_run
from fatigue_dhm_ros.core.model import names
from fatigue_dhm_ros.core.model.exertion import BORG_LEVELS
from fatigue_dhm_ros.study.runner import execute_run, load_signals, load_study
from fatigue_dhm_ros.tools.capable import capable_report

CYCLE_S = 2.0       # fuller_reaching.yaml: distal 1 s + proximal 1 s
DURATION = 12.5

STUDY = textwrap.dedent(f"""\
    /**:
      ros__parameters:
        study:
          base: fuller_reaching.yaml
          duration: {DURATION}
          population: {{source: sample, n: 2, sex: both}}
          output: {{bags: true, cycles: 2}}
          grid:
            fatigue.imposed.coordinates: [[arm_rot_r]]
            fatigue.imposed.load: [0.7, 0.55]
    """)


@pytest.fixture(scope="module")
def study_dir(tmp_path_factory):
    from fatigue_dhm_ros.tools.study import write_summary

    out = tmp_path_factory.mktemp("exertion_study")
    path = out / "study.yaml"
    path.write_text(STUDY)
    study = load_study(path)
    results = {s.id: execute_run(s.as_dict(), out / "runs") for s in study.runs}
    summary = write_summary(study, out, results, {}, skipped=0, workers=None, address=None, elapsed=0.0,
                            init_s=0.0, interrupted=False, plots=False)
    bags = {s.id: out / "runs" / s.id / "bag" for s in study.runs}
    return study, out, summary, bags


def test_compact_exertion_is_the_bags_at_the_control_rate(study_dir):
    """signals.npz ``exertion``: per sample the highest Borg of its 10 steps; ``exertion_reached_s``:
    the first step at each level; both read back against the bag's every-step /dhm/exertion."""
    study, out, summary, bags = study_dir
    assert all(r["status"] == "ok" for r in summary["runs"]), [r["error"] for r in summary["runs"]]
    for spec in study.runs:
        run = load_run(bags[spec.id])
        borg = read_exertion(bags[spec.id], run.steps)[:, 0]
        s = load_signals(out / "runs", spec.id)
        dec = spec.decimation
        want = [borg[i:i + dec].max() for i in range(0, len(borg), dec)]
        np.testing.assert_allclose(s["exertion"], want, rtol=0, atol=1e-12)
        for level, got in zip(BORG_LEVELS, s["exertion_reached_s"]):
            hit = np.flatnonzero(borg >= level)
            assert (np.isnan(got) and not len(hit)) or got == pytest.approx(run.times[hit[0]], abs=1e-12)


def test_the_study_and_its_bags_give_the_same_curve(study_dir):
    study, out, summary, bags = study_dir
    from_dir = capable_report(out, resamples=200)
    from_bags = capable_report(out / "runs", resamples=200)
    assert from_bags["operators"] == from_dir["operators"] == 4
    assert 0 < from_dir["stopped"] < 4          # some runs reach Borg 8 within 12.5 s, some do not
    key = lambda s: s["run"]                    # noqa: E731
    for a, b in zip(sorted(from_dir["stops"], key=key), sorted(from_bags["stops"], key=key)):
        assert (a["run"], a["time_s"], a["stopped"], a["reason"], a["sex"]) == \
               (b["run"], b["time_s"], b["stopped"], b["reason"], b["sex"])
    assert from_dir["curve"] == from_bags["curve"] and from_dir["thresholds"] == from_bags["thresholds"]
    assert from_dir["grid"] == from_bags["grid"]          # the bags carry their grid point
    # a run stopped by its exertion criterion at step k lasts k + 1 steps: its first step at Borg 8 + dt
    for st in from_bags["stops"]:
        run = load_run(bags[st["run"]])
        borg = read_exertion(bags[st["run"]], run.steps)[:, 0]
        hit = np.flatnonzero(borg >= 8.0)
        assert st["stopped"] == bool(len(hit))
        assert st["time_s"] == pytest.approx((hit[0] + 1) * 0.01 if len(hit) else DURATION, abs=1e-9)


def test_envelopes_at_borg_2_and_8_are_the_runs_matched_cycles(study_dir):
    """Per run the cycle at each level is the one the single-run analysis compares (hand
    rule: the cycle, of 2 s, in which the level is first reached, or the one before when
    the stop cuts it short; cycle 1 for a level reached in cycle 0, which starts from the
    initial posture); at 0 % of the cycle the envelope is the percentile over the runs of
    the bag's angle at the cycle's first step."""
    study, out, summary, bags = study_dir
    env = summary["envelopes"]["exertion_cycles"]
    reaching, cycles, start_q = [], {2: [], 8: []}, {2: [], 8: []}
    for spec in study.runs:
        run = load_run(bags[spec.id])
        borg = read_exertion(bags[spec.id], run.steps)[:, 0]
        if not (borg >= 8.0).any():
            continue
        reaching.append(spec.id)
        last_complete = int(round(run.times[-1] + 0.01, 6) // CYCLE_S) - 1
        for level in (2, 8):
            reached = int(run.times[np.flatnonzero(borg >= level)[0]] // CYCLE_S)
            c = max(1, min(reached, last_complete))      # cycle 0 (from the initial posture) left out
            cycles[level].append(c)
            start_q[level].append(run.q[int(round(c * CYCLE_S / 0.01))])
    assert env["runs"] == len(reaching) > 0 and env["runs_not_reaching"] == 4 - len(reaching)
    assert env["runs_without_exertion"] == 0 and env["levels"] == [2.0, 8.0]
    for level in (2, 8):
        e = env[f"borg_{level}"]
        assert sorted(e["cycles"]) == sorted(cycles[level])
        want = np.percentile(start_q[level], (5, 50, 95), axis=0)
        for i, c in enumerate(names.COORDINATES):
            got = [e["angle"][c][p][0] for p in ("p5", "p50", "p95")]
            np.testing.assert_allclose(got, want[:, i], atol=2e-6, err_msg=f"Borg {level} {c}")
    assert all(c8 > c2 for c2, c8 in zip(sorted(cycles[2]), sorted(cycles[8])))
    with np.load(out / "envelopes.npz") as z:
        assert z["exertion_cycle_borg_8_angle_p50"].shape == (101, len(names.COORDINATES))
        np.testing.assert_allclose(z["exertion_cycle_borg_2_hand_p95"][:, 0], env["borg_2"]["hand"]["x"]["p95"],
                                   atol=1e-6)


def test_the_matched_cycle_is_the_last_complete_one_when_the_stop_cuts_it_short():
    # five cycles of 10 samples, the last unfinished (the exertion stop ends the run in it)
    segs = [{"cycle": c, "i0": 10 * c, "i1": 10 * c + 10, "complete": c < 4} for c in range(5)]
    borg = np.concatenate([np.linspace(0.0, 4.0, 20), np.linspace(4.0, 7.9, 25), [8.0, 8.2, 8.4, 8.6, 8.8]])
    got = matched_exertion_cycles(segs, borg)
    assert got[2.0] == {"position": 1, "cycle": 1, "reached_in_cycle": 1, "reached_index": 10}
    assert got[8.0] == {"position": 3, "cycle": 3, "reached_in_cycle": 4, "reached_index": 45}
    assert matched_exertion_cycles(segs, np.full(50, 1.0))[8.0] is None
    # cycle 0 left out (skip 1): a level reached in it is compared on cycle 1; later ones as before
    early = np.concatenate([np.linspace(0.0, 4.0, 5), np.linspace(4.0, 7.9, 40), [8.0, 8.2, 8.4, 8.6, 8.8]])
    assert matched_exertion_cycles(segs, early)[2.0]["cycle"] == 0
    skipped = matched_exertion_cycles(segs, early, skip=1)
    assert skipped[2.0] == {"position": 1, "cycle": 1, "reached_in_cycle": 0, "reached_index": 2}
    assert skipped[8.0]["cycle"] == 3 and matched_exertion_cycles(segs, np.full(50, 1.0), skip=1)[8.0] is None
    assert matched_exertion_cycles(segs[:1], np.full(50, 9.0)[:10], skip=1)[8.0] is None   # nothing after cycle 0


def test_the_study_report_draws_both_comparisons_and_says_what_would_change_it(study_dir, tmp_path):
    """The study report draws the early/late and the Borg 2/8 cycle envelopes (each figure an
    inline image that headless Chromium decodes offline) and says that this study's grid holds
    neither the task's force nor the target height."""
    import html
    import re
    import sys
    from pathlib import Path

    from fatigue_dhm_ros import cli

    sys.path.insert(0, str(Path(__file__).parent / "tools"))
    from browser_check import check_page, find_browser

    study, out, summary, bags = study_dir
    page_path = tmp_path / "study.html"
    assert cli.main(["report", str(out), "--out", str(page_path)]) == 0
    page = html.unescape(page_path.read_text(encoding="utf-8"))
    heads = re.findall(r"<h[23]>([^<]+)</h[23]>", page)
    assert heads[:2] == ["Verdict", "What would change it"]
    assert "Early against late cycles (4 runs)" in heads
    assert "At matched exertion: the cycle at Borg 2 against the cycle at Borg 8" in heads
    env = summary["envelopes"]["exertion_cycles"]
    assert f"{env['runs']} runs reach Borg CR-10 8 and are compared; {env['runs_not_reaching']} do not" in page
    for title in ("Early against late", "Borg 2 against 8"):
        for what in ("right-arm and trunk angles", "shoulder and elbow torque commands", "right-hand path"):
            assert f'alt="{title}: {what}' in page, (title, what)
    assert "The task's force at which 90 % keep the task up for 12.5 s: not in this study's grid" in page
    assert "The target height at which 90 % keep the task up for 12.5 s: not in this study's grid" in page
    assert "fatigue.imposed.load = 0.55" in page                 # the other gridded parameter, share per value
    browser = find_browser()
    if browser is not None:
        res = check_page(page_path, browser)
        assert res["images"] >= 13 and res["decoded"] == res["images"] and res["console"] == []
