"""analysis numerics on synthetic runs whose answers are computed by hand, and the analyze CLI."""
import json
import math
from pathlib import Path

import numpy as np
import pytest

from fatigue_dhm_ros.core.analysis import indicators as analysis
from fatigue_dhm_ros.core.bagio.rundata import RunData
from fatigue_dhm_ros.core.model import names
from fatigue_dhm_ros.core.runtime.stepdata import StepData

NJ = len(names.COORDINATES)
COL = {c: i for i, c in enumerate(names.COORDINATES)}
HUMAN = {"human.stature": 1.75, "human.mass": 75.0, "human.sex": "male"}
DT = 0.01
T = 200                      # t = 0.00 .. 1.99 s


def make_run(T=T, dt=DT, params=HUMAN):
    """Known signals (t = k dt):

    elbow_flex_r = t (ramp); arm_add_r = 0.5 sin(2πt); lumbar_bending = 0 before 1 s, 0.1 after;
    lumbar_rotation = a sin(2π·10 t), a = 0.01 before 1 s, 0.03 after.
    arm_add_r negative direction: demand τ_des = −(10 + 20t), fatigued bound 30.1 − 5t,
    applied τ_cmd = −min(demand, bound): binds from t = 0.804 s on, i.e. first at step 81.
    arm_flex_r positive direction: τ_des = 5, bound 4 from t ≥ 1.5 s (else 50) -> binds from step 150.
    MF of arm_add_r negative rises linearly 0 -> 0.3; everything else rests (MR = 1).
    """
    t = np.arange(T) * dt
    q = np.zeros((T, NJ))
    q[:, COL["elbow_flex_r"]] = t
    q[:, COL["arm_add_r"]] = 0.5 * np.sin(2 * np.pi * t)
    q[:, COL["lumbar_bending"]] = np.where(t < 1.0 - 1e-9, 0.0, 0.1)
    q[:, COL["lumbar_rotation"]] = np.where(t < 1.0 - 1e-9, 0.01, 0.03) * np.sin(2 * np.pi * 10 * t)
    base = np.zeros((T, 13))
    base[:, 2] = 0.95
    base[:, 6] = 1.0
    max_torque = np.full((T, NJ, 2), 100.0)
    bound = np.full((T, NJ, 2), 100.0)
    tau_des = np.zeros((T, NJ))
    tau_des[:, COL["arm_add_r"]] = -(10 + 20 * t)
    bound[:, COL["arm_add_r"], 1] = 30.1 - 5 * t
    tau_des[:, COL["arm_flex_r"]] = 5.0
    bound[:, COL["arm_flex_r"], 0] = np.where(t >= 1.5 - 1e-9, 4.0, 50.0)
    tau_cmd = np.clip(tau_des, -bound[..., 1], bound[..., 0])
    fat = np.zeros((T, NJ, 2, 3))
    fat[..., 1] = 1.0
    mf = 0.3 * t / t[-1]
    fat[:, COL["arm_add_r"], 1] = np.c_[np.full(T, 0.2), 0.8 - mf, mf]
    task_errors = np.zeros((T, 1, 3))
    task_errors[:, 0, 0] = np.where(t < 1.0 - 1e-9, 0.01, 0.02)
    return RunData(path=Path("synthetic"), times=t, steps=np.arange(T), coordinates=names.COORDINATES,
                   q=q, qd=np.gradient(q, dt, axis=0), effort=tau_cmd.copy(), base=base, tau_des=tau_des,
                   max_torque=max_torque, fatigue_state=fat, fatigued_max_torque=bound, tau_cmd=tau_cmd,
                   contact_wrenches=np.zeros((T, 2, 6)), external_wrench=np.zeros((T, 1, 6)),
                   task_errors=task_errors, params=dict(params), tasks=("hand_r",), bodies=("hand_r",))


@pytest.fixture(scope="module")
def run():
    return make_run()


# ----------------------------------------------------------------------------- ranges

def test_ramp_and_sine_ranges(run):
    r = analysis.posture_ranges(run)["overall"]
    e = COL["elbow_flex_r"]           # ramp 0 .. 1.99 on 200 evenly spaced samples
    assert r["min"][e] == pytest.approx(0.0)
    assert r["max"][e] == pytest.approx(1.99)
    assert r["p5"][e] == pytest.approx(0.05 * 1.99)
    assert r["p95"][e] == pytest.approx(0.95 * 1.99)
    assert r["mean"][e] == pytest.approx(0.995)
    s = COL["arm_add_r"]              # 0.5 sin over two whole periods, samples hit the peaks
    assert r["min"][s] == pytest.approx(-0.5) and r["max"][s] == pytest.approx(0.5)
    # uniform phase: P(sin < x) = 1/2 + asin(x)/π  ->  5th percentile at -sin(0.45π)
    assert r["p5"][s] == pytest.approx(-0.5 * math.sin(0.45 * math.pi), abs=5e-3)
    assert r["p95"][s] == pytest.approx(0.5 * math.sin(0.45 * math.pi), abs=5e-3)
    assert r["mean"][s] == pytest.approx(0.0, abs=1e-12)
    z = COL["neck_flexion"]
    assert r["min"][z] == r["max"][z] == r["p5"][z] == 0.0


def test_windowed_ranges(run):
    w = analysis.posture_ranges(run, window=0.5)["windows"]
    np.testing.assert_allclose(w["t0"], [0, 0.5, 1.0, 1.5])
    np.testing.assert_array_equal(w["n"], [50, 50, 50, 50])
    e = COL["elbow_flex_r"]
    np.testing.assert_allclose(w["min"][:, e], [0, 0.5, 1.0, 1.5], atol=1e-12)
    np.testing.assert_allclose(w["max"][:, e], [0.49, 0.99, 1.49, 1.99], atol=1e-12)
    np.testing.assert_allclose(w["p5"][:, e], np.array([0, 0.5, 1.0, 1.5]) + 0.05 * 0.49, atol=1e-12)
    b = COL["lumbar_bending"]
    np.testing.assert_allclose(w["mean"][:, b], [0, 0, 0.1, 0.1])


def test_moment_ranges(run):
    m = analysis.moment_ranges(run)["overall"]
    a = COL["arm_add_r"]   # τ_cmd = -min(10 + 20t, 30.1 - 5t): largest magnitude at the first bound step
    assert m["max"][a] == pytest.approx(-10.0)
    # t = 0.80: demand 26.0 < bound 26.1; t = 0.81: demand 26.2 > bound 26.05 -> |τ| peaks at 26.05
    assert m["min"][a] == pytest.approx(-(30.1 - 5 * 0.81), abs=1e-9)
    assert m["min"][COL["arm_flex_r"]] == pytest.approx(4.0) and m["max"][COL["arm_flex_r"]] == pytest.approx(5.0)


def test_windows_cover_samples_once():
    t = np.arange(0, 1.05, 0.1)  # 11 samples, windows of 0.3 s
    w = analysis.windows(t, 0.3)
    assert [(i0, i1) for i0, i1, *_ in w] == [(0, 3), (3, 6), (6, 9), (9, 11)]
    with pytest.raises(analysis.AnalysisError):
        analysis.windows(t, 0.0)


# ----------------------------------------------------------------------------- binding

def test_binding_mask_tolerance_and_demand():
    bound = np.array([[[10.0, 10.0]]] * 5)           # (T=5, n=1, 2)
    tau_cmd = np.array([[9.95], [9.85], [10.0], [-9.95], [-10.0]])
    tau_des = np.array([[12.0], [12.0], [10.0], [-12.0], [3.0]])
    m = analysis.binding_mask(tau_cmd, tau_des, bound)
    # within 1 % and demand exceeds -> bound; 1.5 % below -> not; demand met -> not;
    # negative side likewise; at the negative bound while the demand is positive -> not
    np.testing.assert_array_equal(m[:, 0, 0], [True, False, False, False, False])
    np.testing.assert_array_equal(m[:, 0, 1], [False, False, False, True, False])


def test_binding_onset_of_ramped_torque(run):
    b = {(e["coordinate"], e["direction"]): e for e in analysis.binding_onsets(run)}
    assert set(b) == {("arm_add_r", "negative"), ("arm_flex_r", "positive")}
    add = b[("arm_add_r", "negative")]
    # demand 10 + 20t meets bound 30.1 - 5t at t = 0.804 s: first bound sample is t = 0.81
    assert add["onset_time"] == pytest.approx(0.81)
    assert add["first_time"] == pytest.approx(0.81)
    assert add["fraction"] == pytest.approx((200 - 81) / 200)
    assert add["episodes"] == 1
    assert add["bound_at_onset"] == pytest.approx(30.1 - 5 * 0.81)
    assert add["capacity_at_onset"] == pytest.approx(1 - 0.3 * 0.81 / 1.99)
    flex = b[("arm_flex_r", "positive")]
    assert flex["onset_time"] == pytest.approx(1.5) and flex["fraction"] == pytest.approx(0.25)


def test_binding_min_steps_skips_short_episodes():
    r = make_run(T=50)
    # a 2-step blip binds the positive side of wrist_flex_r at t = 0.10, 0.11, then from t = 0.30 on
    i = COL["wrist_flex_r"]
    r.tau_des[:, i] = 2.0
    blip = np.zeros(50, dtype=bool)
    blip[[10, 11]] = True
    blip[30:] = True
    r.fatigued_max_torque[:, i, 0] = np.where(blip, 1.0, 50.0)
    r.tau_cmd[:, i] = np.minimum(2.0, r.fatigued_max_torque[:, i, 0])
    e = [x for x in analysis.binding_onsets(r, min_steps=5) if x["coordinate"] == "wrist_flex_r"][0]
    assert e["first_time"] == pytest.approx(0.10) and e["onset_time"] == pytest.approx(0.30)
    assert e["episodes"] == 2


def test_fatigued_coordinates(run):
    assert analysis.fatigued_coordinates(run) == [COL["arm_add_r"]]
    cap = analysis.capacity(run.fatigue_state)
    assert cap[-1, COL["arm_add_r"], 1] == pytest.approx(0.7)


# ----------------------------------------------------------------------------- early vs late

def test_early_late_changes(run):
    c = analysis.fatigue_changes(run, window=0.5)
    e, b = COL["elbow_flex_r"], COL["lumbar_bending"]
    assert c["q"]["early"][e] == pytest.approx(0.245)     # mean of 0.00 .. 0.49
    assert c["q"]["late"][e] == pytest.approx(1.745)      # mean of 1.50 .. 1.99
    assert c["q"]["diff"][e] == pytest.approx(1.5)
    assert c["q"]["diff"][b] == pytest.approx(0.1)
    # sine: first half period is positive, the last half period (1.5 .. 2 s) negative
    assert c["q"]["diff"][COL["arm_add_r"]] < -0.5
    order = [x["coordinate"] for x in c["most_changed_posture"]]
    assert order[:3] == ["elbow_flex_r", "arm_add_r", "lumbar_bending"]
    assert c["capacity"]["late"][COL["arm_add_r"], 1] < c["capacity"]["early"][COL["arm_add_r"], 1]
    assert c["task_error_norm"]["early"][0] == pytest.approx(0.01)
    assert c["task_error_norm"]["late"][0] == pytest.approx(0.02)
    # moments ranked by change relative to the nominal maximum (100 N·m everywhere)
    top = c["most_changed_moment"][0]
    assert top["coordinate"] == "arm_add_r" and top["score"] == pytest.approx(abs(top["diff"]) / 100)


def test_ranked_leaves_out_unchanged():
    assert analysis.ranked(np.array([0.0, -2.0, 1.0]), ["a", "b", "c"]) == [
        {"coordinate": "b", "diff": -2.0, "score": 2.0}, {"coordinate": "c", "diff": 1.0, "score": 1.0}]


# ----------------------------------------------------------------------------- variability

def test_variability_of_growing_oscillation(run):
    v = analysis.variability(run, window=0.5)
    r = COL["lumbar_rotation"]
    # a sin sampled 10 times per period over whole periods has SD a/√2 exactly
    np.testing.assert_allclose(v["q_std"][:, r], np.array([0.01, 0.01, 0.03, 0.03]) / math.sqrt(2), atol=1e-12)
    assert v["q_std_ratio"][r] == pytest.approx(3.0)
    assert np.isnan(v["q_std_ratio"][COL["neck_flexion"]])   # never moved: no ratio
    np.testing.assert_allclose(v["task_error_rms"][:, 0], [0.01, 0.01, 0.02, 0.02])


def test_envelope_of_known_path():
    t = np.arange(11) * 0.1
    pts = np.c_[np.linspace(0, 1, 11), np.zeros(11), np.full(11, 2.0)]
    env = analysis.envelope(t, pts, window=0.5)
    np.testing.assert_allclose(env["overall"]["min"], [0, 0, 2])
    np.testing.assert_allclose(env["overall"]["max"], [1, 0, 2])
    np.testing.assert_allclose(env["extent_p5_p95"], [0.9, 0, 0])
    assert env["path_length"] == pytest.approx(1.0)
    np.testing.assert_allclose(env["windows"]["path_length"], [0.4, 0.4, 0.0], atol=1e-12)


# ----------------------------------------------------------------------------- kinematics

@pytest.fixture(scope="module")
def human():
    from fatigue_dhm_ros.core.model.human import build_human
    return build_human(1.75, 75.0, "male")


def test_body_trajectories_follow_the_base(human):
    r = make_run(T=3)
    r.q[:] = 0.0
    r.q[:, COL["elbow_flex_r"]] = 1.0
    r.base[1, 0] += 0.2                            # step 1: pelvis 20 cm forward
    yaw = math.pi / 2                              # step 2: pelvis turned 90° to the left
    r.base[2, 3:7] = (0, 0, math.sin(yaw / 2), math.cos(yaw / 2))
    tr = analysis.body_trajectories(r, human)
    grip, com = tr["grip_r"], tr["com"]
    qp = analysis.pinocchio_configuration(human, r.q[0], r.base[0])
    np.testing.assert_allclose(grip[0], human.frame_position(qp, "grip_r"), atol=1e-12)
    np.testing.assert_allclose(com[0], human.com(qp), atol=1e-12)
    np.testing.assert_allclose(grip[1] - grip[0], [0.2, 0, 0], atol=1e-12)
    np.testing.assert_allclose(com[1] - com[0], [0.2, 0, 0], atol=1e-12)
    # a left turn about the vertical through the pelvis maps (x, y) -> (-y, x) relative to it
    rel0 = grip[0] - r.base[0, :3]
    rel2 = grip[2] - r.base[2, :3]
    np.testing.assert_allclose(rel2, [-rel0[1], rel0[0], rel0[2]], atol=1e-12)
    assert grip[0, 1] < 0 < grip[0, 0]             # right hand: to the right (−y), in front of the pelvis


def test_elbow_flexion_moves_the_hand_up_and_forward(human):
    r = make_run(T=2)
    r.q[:] = 0.0
    r.q[1, COL["elbow_flex_r"]] = math.pi / 2
    g = analysis.body_trajectories(r, human)["grip_r"]
    assert g[1, 2] > g[0, 2] + 0.1 and g[1, 0] > g[0, 0] + 0.1


def test_human_needs_params():
    with pytest.raises(analysis.AnalysisError, match="human"):
        analysis.human_from_params({"controller.dt": 0.01})
    with pytest.raises(analysis.AnalysisError, match="stature"):
        analysis.human_from_params({"human.stature": 9.0})


# ----------------------------------------------------------------------------- summary / CLI

def test_summary_is_json_and_consistent(run):
    s = analysis.summarize(run, window=0.5)
    text = json.dumps(s, allow_nan=False)          # no NaN/inf leaks
    s = json.loads(text)
    assert s["posture_deg"]["overall"]["elbow_flex_r"]["max"] == pytest.approx(math.degrees(1.99))
    assert s["fatigue"]["fatigued_coordinates"] == ["arm_add_r"]
    assert s["fatigue"]["final_capacity"]["arm_add_r"]["negative"] == pytest.approx(0.7)
    cap = s["early_late"]["capacity"]["arm_add_r"]
    assert cap["positive"] == {"early": 1.0, "late": 1.0}
    assert cap["negative"]["late"] < cap["negative"]["early"] < 1.0
    assert {(b["coordinate"], b["direction"]) for b in s["binding"]} == {("arm_add_r", "negative"),
                                                                        ("arm_flex_r", "positive")}
    assert s["early_late"]["most_changed_posture_deg"][0]["coordinate"] == "elbow_flex_r"
    assert s["early_late"]["most_changed_posture_deg"][0]["diff"] == pytest.approx(math.degrees(1.5))
    assert s["variability"]["q_std_ratio"]["lumbar_rotation"] == pytest.approx(3.0)
    assert s["variability"]["q_std_ratio"]["neck_flexion"] is None
    assert s["n_samples"] == T and s["window_s"] == 0.5


def steps_of(run):
    return [StepData(step=int(run.steps[k]), time=float(run.times[k]), q=run.q[k], qd=run.qd[k],
                     effort=run.effort[k], base=run.base[k], tau_des=run.tau_des[k], max_torque=run.max_torque[k],
                     fatigue_state=run.fatigue_state[k], fatigued_max_torque=run.fatigued_max_torque[k],
                     tau_cmd=run.tau_cmd[k], contact_wrenches=run.contact_wrenches[k],
                     external_wrench=run.external_wrench[k], task_errors=run.task_errors[k])
            for k in range(len(run.times))]


def cli(argv):
    from fatigue_dhm_ros import cli as fatigue_dhm
    return fatigue_dhm.main(argv)   # errors reach the user through cli.main's one mapping


@pytest.fixture(scope="module")
def synthetic_bag(tmp_path_factory):
    from test_rundata import write_bag
    r = make_run(T=100)
    r.q[:] = 0.0                                   # fixed posture, so the hand and CoM move with the pelvis only
    r.base[:, 1] = 0.05 * np.arange(100) * DT      # pelvis drifts left at 5 cm/s
    return write_bag(tmp_path_factory.mktemp("bags") / "run", steps_of(r),
                     metadata={"task": ["hand_r"], "body": ["hand_r"]})


@pytest.mark.slow   # every plot of analyze
def test_analyze_cli_writes_summary_and_plots(synthetic_bag, tmp_path, capsys):
    out = tmp_path / "report"
    assert cli(["analyze", str(synthetic_bag), "--out", str(out), "--window", "0.25", "--mot"]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["n_samples"] == 100 and s["bag"] == str(synthetic_bag)
    assert s["fatigue"]["fatigued_coordinates"] == ["arm_add_r"]
    assert s["binding"][0]["onset_time"] == pytest.approx(0.81)
    tr = s["trajectories_m"]
    assert set(tr) == {"grip_r", "com"}
    # late window t = 0.75 .. 0.99, early 0 .. 0.24: mean pelvis y differs by 0.05 · 0.75 m
    assert tr["com"]["diff"] == pytest.approx([0, 0.05 * 0.75, 0], abs=1e-9)
    assert tr["grip_r"]["diff"] == pytest.approx([0, 0.05 * 0.75, 0], abs=1e-9)
    assert tr["grip_r"]["extent"][1] == pytest.approx(0.05 * 0.99, abs=1e-9)
    printed = capsys.readouterr().out
    for name in ("fatigue_compartments", "arm_angles", "torques", "bounds", "posture_ranges",
                 "hand_envelope", "com"):
        png = out / f"{name}.png"
        assert png.is_file() and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
        assert str(png) in printed
    assert (out / "run.mot").is_file()


def test_analyze_no_plots_writes_the_same_summary_and_no_png(synthetic_bag, tmp_path, capsys):
    """--no-plots (what the tests that only need a bag to be analysable use): the summary of
    analyze_run(plots=False) with this window (the hand-made onset of the test above), an empty
    file list, no PNG written or printed."""
    from fatigue_dhm_ros.core.bagio.rundata import load_run
    from fatigue_dhm_ros.tools.analyze import analyze_run
    out = tmp_path / "quick"
    assert cli(["analyze", str(synthetic_bag), "--out", str(out), "--window", "0.25", "--no-plots"]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["fatigue"]["fatigued_coordinates"] == ["arm_add_r"]
    assert s["binding"][0]["onset_time"] == pytest.approx(0.81)
    assert s["files"] == [] and not list(out.glob("*.png")) and ".png" not in capsys.readouterr().out
    want, _ = analyze_run(load_run(synthetic_bag), tmp_path / "ref", window=0.25, plots=False)
    assert {k: v for k, v in s.items() if k != "files"} == json.loads(json.dumps(
        {k: v for k, v in want.items() if k != "files"}))


def test_analyze_cli_bad_bags(tmp_path, capsys):
    assert cli(["analyze", str(tmp_path / "missing"), "--out", str(tmp_path / "o")]) != 0
    err = capsys.readouterr().err
    assert "missing" in err and "does not exist" in err
    from test_rundata import synthetic_step, write_bag

    from fatigue_dhm_ros import messages
    bag = write_bag(tmp_path / "nofatigue", [synthetic_step(k) for k in range(3)],
                    topics=set(messages.TOPICS) - {messages.FATIGUE_STATE})
    assert cli(["analyze", str(bag), "--out", str(tmp_path / "o2")]) != 0
    err = capsys.readouterr().err
    assert "nofatigue" in err and "/dhm/fatigue_state" in err
    assert not (tmp_path / "o2" / "summary.json").exists()


def test_analyze_cli_without_human_params_skips_kinematics(tmp_path, capsys):
    from test_rundata import write_bag
    bag = write_bag(tmp_path / "nohuman", steps_of(make_run(T=20)), metadata={"params": {"dt": 0.01},
                                                                            "task": ["hand_r"]})
    assert cli(["analyze", str(bag), "--out", str(tmp_path / "o")]) == 0
    s = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert "trajectories_m" not in s and "human" in s["kinematics_error"]
    assert "human" in capsys.readouterr().err
    assert not (tmp_path / "o" / "hand_envelope.png").exists()


def test_ranked_drops_round_off_even_with_tiny_scale():
    got = analysis.ranked(np.array([1e-15, 0.5]), ["noise", "real"], scale=np.array([1e-14, 100.0]))
    assert [g["coordinate"] for g in got] == ["real"]


def test_configured_fatigue_coordinates():
    r = make_run(T=20, params={**HUMAN, "fatigue.coordinates": ["arm_add_r", "arm_rot_r", "not_a_joint"]})
    assert analysis.configured_fatigue_coordinates(r) == ["arm_add_r", "arm_rot_r"]
    s = analysis.summarize(r, window=0.05)
    assert s["fatigue"]["configured_coordinates"] == ["arm_add_r", "arm_rot_r"]
    assert analysis.configured_fatigue_coordinates(make_run(T=20)) == []
    from fatigue_dhm_ros.tools.analyze import _fatigue_pairs
    assert _fatigue_pairs(r) == [(COL["arm_add_r"], 0), (COL["arm_add_r"], 1),
                                 (COL["arm_rot_r"], 0), (COL["arm_rot_r"], 1)]


def test_fatigue_dhm_command_exit_code(tmp_path):
    import subprocess
    import sys
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "metadata.yaml").write_text("not: a rosbag2 metadata file\n")
    for bag, needle in ((tmp_path / "nope", "does not exist"), (foreign, "foreign")):
        p = subprocess.run([sys.executable, "-m", "fatigue_dhm_ros.cli", "analyze", str(bag), "--out",
                            str(tmp_path / "out")], capture_output=True, text=True, timeout=120)
        assert p.returncode == 2, p.stderr
        assert needle in p.stderr and str(bag) in p.stderr


@pytest.mark.slow   # simulate, then analyze with every plot
def test_analyze_a_simulated_run(tmp_path):
    """End to end on a real (short) recording of the reference scenario: metadata as simulate
    writes it, every plot, and the .mot readable back."""
    from fatigue_dhm_ros.core.bagio.opensim_mot import read_mot
    from fatigue_dhm_ros.tools.analyze import analyze
    from fatigue_dhm_ros.tools.simulate import simulate
    root = Path(__file__).resolve().parents[1]
    bag = tmp_path / "ref"
    assert simulate(str(root / "config" / "reference.yaml"), 0.2, str(bag)) == 20
    summary, written = analyze(bag, tmp_path / "out", mot=True)
    assert summary["n_samples"] == 20 and summary["human"]["stature"] == 1.75
    assert summary["fatigue"]["configured_coordinates"] == ["arm_add_r", "arm_rot_r"]
    assert {p.name for p in written} >= {"summary.json", "hand_envelope.png", "com.png", "run.mot"}
    # the hand is in front of the body, to the right, between hip and head height
    x, y, z = summary["trajectories_m"]["grip_r"]["overall"]["mean"]
    assert 0.1 < x < 0.6 and y < 0 and 0.8 < z < 1.6
    _, labels, data = read_mot(tmp_path / "out" / "run.mot")
    assert data.shape == (20, 1 + 6 + NJ)
    col = dict(zip(labels, data.T))
    assert col["elbow_flex_r"][0] == pytest.approx(90.0, abs=1.0)   # reference initial posture
