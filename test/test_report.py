"""fatigue-dhm report: one self-contained HTML file of a run or a study, checked in a real
headless browser (Chromium; scripts/setup-browser installs it when the machine allows).

The run is a synthetic bag whose right arm rises from 10° to 50° of flexion at t = 0.5 s,
so RULA's upper arm goes from 1 to 3 after the nominal (first-window) movement: the report
must say so.
"""

import html
import re
import sys
from pathlib import Path

import numpy as np
import pytest

from fatigue_dhm_ros.core.model import names

sys.path.insert(0, str(Path(__file__).parent / "tools"))
from browser_check import check_page, find_browser, screenshot  # noqa: E402

SECTIONS = ("Scenario and operator", "Fatigue over time", "Movement variability",
            "Ergonomic scores: nominal versus fatigued", "Parameters that produced this report")


def _bag(path, lift_deg=50.0, T=100):
    from test_analysis import make_run, steps_of
    from test_rundata import write_bag
    r = make_run(T=T)
    r.q[:] = 0.0
    t = r.times
    i = names.COORDINATES.index("arm_flex_r")
    r.q[:, i] = np.radians(np.where(t < 0.5 - 1e-9, 10.0, lift_deg))
    r.q[:, names.COORDINATES.index("elbow_flex_r")] = np.radians(80.0)
    r.contact_wrenches[:, :, 2] = 360.0          # both feet carry half the weight
    params = {"human.stature": 1.75, "human.mass": 75.0, "human.sex": "male", "scenario.name": "lift test",
              "fatigue.coordinates": ["arm_add_r"]}
    return write_bag(path, steps_of(r), params=params, task=("hand_r",), body=("grip_r",))


def cli(argv):
    from fatigue_dhm_ros import cli as fatigue_dhm
    return fatigue_dhm.main(argv)   # errors reach the user through cli.main's one mapping


@pytest.fixture(scope="module")
def bag_report(tmp_path_factory):
    d = tmp_path_factory.mktemp("report")
    bag = _bag(d / "run")
    out = d / "report.html"
    assert cli(["report", str(bag), "--out", str(out)]) == 0
    return out


@pytest.mark.slow   # runs, analysis and report end to end
def test_report_is_self_contained_and_has_the_sections(bag_report):
    page = bag_report.read_text(encoding="utf-8")
    for s in SECTIONS:
        assert f"<h2>{s}</h2>" in page, s
    assert "<script" not in page and "<link" not in page
    assert not re.search(r'(src|href)="(?!data:)', page)          # every image inline, nothing fetched
    assert "url(" not in page and "@import" not in page              # nor by the styles
    assert page.count('src="data:image/png;base64,') >= 5
    assert "@media print" in page
    assert "RULA upper arm rises to 3 (nominal maximum 1) at t = 0.5 s" in page
    assert "lift test" in page and "human.stature" in page and "ergonomics.neutral_deg" in page


@pytest.mark.slow   # runs, analysis and report end to end
def test_report_in_a_headless_browser(bag_report):
    browser = find_browser()
    if browser is None:
        pytest.skip("no headless browser (chromium): run scripts/setup-browser as root to install it")
    res = check_page(bag_report, browser)
    assert res["images"] >= 5 and res["decoded"] == res["images"], res["images"]
    assert res["console"] == []
    text = re.sub(r"<[^>]+>", " ", res["text"])
    for s in SECTIONS:
        assert s in text
    png = screenshot(bag_report, bag_report.with_suffix(".png"), browser)
    assert png.is_file() and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 20000


def test_the_browser_check_is_offline(tmp_path):
    """A page whose image needs the network fails the check, whether or not the machine is online."""
    browser = find_browser()
    if browser is None:
        pytest.skip("no headless browser (chromium): run scripts/setup-browser as root to install it")
    page = tmp_path / "online.html"
    page.write_text('<!DOCTYPE html><html><body><img src="https://www.example.com/logo.png"></body></html>')
    res = check_page(page, browser)
    assert (res["images"], res["decoded"]) == (1, 0)


@pytest.mark.slow   # runs, analysis and report end to end
def test_report_of_a_study_directory(tmp_path):
    study = tmp_path / "study"
    _bag(study / "op1", lift_deg=50.0)
    _bag(study / "op2", lift_deg=100.0)
    out = tmp_path / "study.html"
    assert cli(["report", str(study), "--out", str(out)]) == 0
    page = out.read_text(encoding="utf-8")
    for s in SECTIONS:
        assert s in page, s
    assert "2 operator runs" in page and "op1" in page and "op2" in page
    assert "all 2 runs share" in page and "Different between runs" not in page   # the same parameters
    # the population envelope (op2: upper arm 4 + EN 1005-4 > 60°) beyond the nominal movements
    assert "population envelope reaches" in page and "higher than any nominal movement" in page


def test_report_bad_inputs(tmp_path, capsys):
    assert cli(["report", str(tmp_path / "missing"), "--out", str(tmp_path / "r.html")]) == 2
    assert "missing" in capsys.readouterr().err
    (tmp_path / "empty").mkdir()
    assert cli(["report", str(tmp_path / "empty"), "--out", str(tmp_path / "r.html")]) == 2
    assert "expected a bag directory (holding metadata.yaml)" in capsys.readouterr().err
    assert not (tmp_path / "r.html").exists()


def test_report_of_a_file_or_a_non_bag_directory_says_what_it_expected_and_found(tmp_path, capsys):
    """Issue 23.9: a file or a directory of other things was 'no bags in the study directory'."""
    out = tmp_path / "r.html"
    notes = tmp_path / "notes.txt"
    notes.write_text("hello")
    assert cli(["report", str(notes), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "study directory" in err and "no bags in the study directory" not in err
    assert "expected a bag directory (holding metadata.yaml)" in err and "found a file (5 bytes)" in err
    other = tmp_path / "other"
    (other / "sub").mkdir(parents=True)
    (other / "a.csv").write_text("x")
    (other / "summary.json").write_text("{}")
    assert cli(["report", str(other), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "found a directory holding a.csv, sub/, summary.json" in err
    assert "summary.json is not a study summary" in err
    killed = tmp_path / "killed"
    killed.mkdir()
    (killed / "killed_0.mcap").write_bytes(b"\x89MCAP0\r\n")
    assert cli(["report", str(killed), "--out", str(out)]) == 2
    assert f"`fatigue-dhm bag recover {killed}`" in capsys.readouterr().err
    assert not out.exists()


def _study_dir(root: Path, lifts=(50.0, 100.0), T=60, dt=0.05):
    """A study directory as docs/reference/study-format.md (format 1) describes it, written by hand."""
    import json
    t = np.arange(T) * dt
    runs, angles = [], []
    for k, lift in enumerate(lifts):
        rid = f"{k:016x}"
        q = np.zeros((T, len(names.COORDINATES)))
        q[:, names.COORDINATES.index("arm_flex_r")] = np.radians(np.where(t < 1.5 - 1e-9, 10.0, lift))
        q[:, names.COORDINATES.index("elbow_flex_r")] = np.radians(80.0)
        base = np.zeros((T, 13))
        base[:, 6] = 1.0
        cap = np.ones((T, len(names.COORDINATES), 2))
        cap[:, names.COORDINATES.index("arm_add_r"), 0] = 1.0 - 0.5 * t / t[-1]
        d = root / "runs" / rid
        d.mkdir(parents=True)
        np.savez(d / "signals.npz", time=t, q=q, base=base, capacity=cap, tau_cmd=np.zeros_like(q),
                 effort=np.zeros_like(q), tau_des=np.zeros_like(q), hand=np.zeros((T, 3)), com=np.zeros((T, 3)))
        params = {"human.stature": 1.6 + 0.2 * k, "human.mass": 60.0 + 20 * k, "human.sex": "male", "sim.dt": 0.01,
                  "scenario.name": "lift study", "perturbations.names": ["push"], "perturbations.push.frame": "grip_r",
                  "perturbations.push.force": [0.0, -15.0, 0.0], "perturbations.push.start": 1.0}
        op = {"id": k, "sex": "male", "stature": params["human.stature"], "mass": params["human.mass"],
              "strength_scale": 1.0, "endurance_scale": 1.0, "preset": "", "resampled": 0}
        result = {"id": rid, "operator": op, "seed": None, "grid": {}, "status": "ok", "error": None,
                  "binding_times": {"arm_add_r.positive": 2.0 + k}, "params": params, "bag": None, "format": 1}
        (d / "result.json").write_text(json.dumps(result))
        runs.append({k2: result[k2] for k2 in ("id", "operator", "seed", "grid", "status", "error", "binding_times")})
        angles.append(q)
    a = np.array(angles)
    env = {"runs": len(lifts), "time": t.tolist(), "period_s": dt, "over": "runs", "units": {},
           "angle": {c: {p: np.percentile(a[:, :, i], v, axis=0).tolist() for p, v in (("p5", 5), ("p50", 50),
                                                                                       ("p95", 95))}
                     for i, c in enumerate(names.COORDINATES)},
           "moment": {c: {p: [0.0] * T for p in ("p5", "p50", "p95")} for c in names.COORDINATES},
           "hand_displacement": {x: {p: [0.0] * T for p in ("p5", "p50", "p95")} for x in "xyz"}}
    summary = {"format": 1, "study": {"name": "lift study", "description": "two operators", "base": "reference.yaml",
                                      "runs": len(lifts), "ok": len(lifts), "failed": 0},
               "runs": runs, "envelopes": env}
    (root / "summary.json").write_text(json.dumps(summary))
    return root


@pytest.mark.slow   # runs, analysis and report end to end
def test_report_of_a_study_of_the_study_format(tmp_path):
    study = _study_dir(tmp_path / "study")
    out = tmp_path / "study.html"
    assert cli(["report", str(study), "--out", str(out)]) == 0
    page = out.read_text(encoding="utf-8")
    for s in SECTIONS:
        assert f"<h2>{s}" in page, s
    assert "lift study" in page and "2 operator runs" in page
    scenario = page[:page.index("What fatigue and the population change")]
    assert "<td>scenario</td><td>lift study</td>" in scenario      # the task every run shares
    # operator 1 lifts to 100°: EN 1005-4 'not acceptable', above every nominal movement (10°)
    text = html.unescape(page)
    assert "EN 1005-4: the population envelope reaches zone 'not acceptable' against 'acceptable'" in text
    assert "RULA upper arm rises to 4 (nominal maximum 1) at t = 1.5 s" in page
    assert "arm_add_r.positive" in page and page.count('src="data:image/png;base64,') >= 5
    # the parameters: what the runs share, and the names (not one run's values) of what differs
    params = page[page.index("<h2>Parameters that produced this report"):]
    assert "all 2 runs share" in params and "Different between runs (2 parameters" in params
    assert "<code>human.mass</code>, <code>human.stature</code>." in params
    assert "<td><code>human.mass</code></td>" not in params and "<td><code>sim.dt</code></td><td>0.01" in params
    assert "<td><code>study.name</code></td><td>lift study" in params


def test_report_from_an_existing_analysis(tmp_path, capsys):
    from fatigue_dhm_ros.core.bagio.rundata import load_run
    from fatigue_dhm_ros.tools.analyze import analyze_run
    bag = _bag(tmp_path / "run")
    analyze_run(load_run(bag), tmp_path / "out", plots=False)      # summary.json only: quick
    out = tmp_path / "r.html"
    assert cli(["report", str(bag), "--out", str(out), "--analysis", str(tmp_path / "out")]) == 0
    page = out.read_text(encoding="utf-8")
    assert "RULA upper arm rises to 3 (nominal maximum 1) at t = 0.5 s" in page
    assert all(f"<h2>{s}</h2>" in page for s in SECTIONS)
    other = _bag(tmp_path / "other")
    assert cli(["report", str(other), "--out", str(tmp_path / "x.html"), "--analysis", str(tmp_path / "out")]) == 2
    assert "not" in capsys.readouterr().err and not (tmp_path / "x.html").exists()


@pytest.mark.slow   # runs, analysis and report end to end
def test_report_of_a_task_bag_has_the_cycle_section(tmp_path):
    """A 9 s run of the Fuller reaching task (4 cycles of 2 s, the 5th cut): the report shows how
    the task stopped, the early vs late cycles (cycle 1 vs cycle 3: cycle 0 starts from the initial
    posture) and every task figure of analyze, each an inline image the browser decodes."""
    root = Path(__file__).resolve().parents[1]
    bag = tmp_path / "fuller"
    assert cli(["simulate", str(root / "config" / "fuller_reaching.yaml"), "--bag", str(bag),
                "--duration", "9", "--quiet"]) == 0
    out = tmp_path / "fuller.html"
    assert cli(["report", str(bag), "--out", str(out)]) == 0
    page = out.read_text(encoding="utf-8")
    assert "<h2>Movement variability over the task cycles</h2>" in page
    assert re.findall(r"<h2>([^<]+)</h2>", page)[:2] == ["Verdict", "Posture: nominal against fatigued"]
    text = html.unescape(page)
    assert "This operator kept the task up for the whole run, 9.0 s (duration: sim.duration reached)" in text
    assert "The limiting unit is " in text and "Scores at the start (nominal movement) against the end" in text
    assert "end of the first phase of cycle 0 (nominal) and of cycle 3" in text
    assert "made by</td><td>fatigue_dhm_ros 0.1.0" in text
    assert "5 (4 complete), 2 s each" in page and "8.99 s: duration: sim.duration reached" in page
    assert "Early (cycles 1–1) vs late (cycles 3–3): the most changed joint angles" in page
    assert "Centre of mass, late − early cycles: x " in page
    from fatigue_dhm_ros.tools.report import TASK_FIGURES
    for _, caption in TASK_FIGURES:
        assert f'alt="{html.escape(caption)}"' in page, caption
    browser = find_browser()
    if browser is not None:
        res = check_page(out, browser)
        assert res["decoded"] == res["images"] and res["console"] == []


def test_study_report_verdict_first_and_its_three_faults_fixed(tmp_path):
    """The study report opens with the verdict (percent capable); the worst operator of the
    capacity plot is the least capacity (the old report drew the most); score axes are
    integer RULA 1-7 / REBA 1-15 (the old ones spanned 1.9-2.1); a binding table with no
    binding unit is left out (the old one listed every unit with '—')."""
    import json
    study = _study_dir(tmp_path / "study")
    for res in (study / "runs").glob("*/result.json"):          # no unit binds in any run
        doc = json.loads(res.read_text())
        doc["binding_times"] = {"arm_add_r.positive": None, "arm_add_r.negative": None}
        res.write_text(json.dumps(doc))
    out = tmp_path / "study.html"
    assert cli(["report", str(study), "--out", str(out)]) == 0
    page = html.unescape(out.read_text(encoding="utf-8"))
    first = re.findall(r"<h2>([^<]+)</h2>", page)
    assert first[:3] == ["Verdict", "Percent capable over time", "Posture: nominal against fatigued"]
    assert "90 % of this population can keep this task up for at least 3.0 s (the longest run" in page
    assert "The limiting unit is arm_add_r positive (the right shoulder adductors)" in page and "in 2 of 2 runs" in page
    assert "binds from (s)" not in page and "No fatigued bound binds in any run." in page
    assert "made by" in page and "report by fatigue_dhm_ros 0.1.0" in re.sub(r"</?td>", " ", page).replace("  ", " ")
    browser = find_browser()
    if browser is not None:            # the new figures (percent capable, stick figure) decode offline
        res = check_page(out, browser)
        assert res["images"] >= 7 and res["decoded"] == res["images"] and res["console"] == []


def test_band_plot_worst_and_score_axes():
    from fatigue_dhm_ros.study.ergonomics import bands
    from fatigue_dhm_ros.tools.report import SCORE_RANGES, _band_plot
    t = np.arange(5.0)
    b = bands([np.array([1.0, 0.9, 0.8, 0.7, 0.6]), np.array([1.0, 0.95, 0.9, 0.85, 0.8])])
    fig = _band_plot(t, b, "capacity", worst="min")
    worst = next(ln for ln in fig.axes[0].lines if ln.get_label() == "worst operator")
    np.testing.assert_allclose(worst.get_ydata(), [1.0, 0.9, 0.8, 0.7, 0.6])     # the least left
    s = bands([np.full(5, 2.0), np.full(5, 2.0)])
    ax = _band_plot(t, s, "RULA final", scores=SCORE_RANGES["rula"]).axes[0]
    assert ax.get_ylim() == (0.5, 7.5) and list(ax.get_yticks()) == [1, 2, 3, 4, 5, 6, 7]
    assert SCORE_RANGES["reba"] == (1, 15)


def test_preset_operator_is_described_with_stature_and_mass():
    from fatigue_dhm_ros.core.model.anthropometry import ANSUR_II_PRESETS
    from fatigue_dhm_ros.tools.report_verdict import operator_text
    stature, mass, _, sex = ANSUR_II_PRESETS["female-p5"]
    text = operator_text({"human.preset": "female-p5"})
    assert text == f"preset female-p5 (female, stature {stature:.3f} m, mass {mass:.1f} kg; ANSUR II)"
    assert (stature, mass) == (1.525, 51.3)          # config/reference_binding.yaml's comment
