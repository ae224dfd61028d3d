"""3CC-r fatigue model: closed form, Fig. 2 shape, recovery, conservation, parameters, CLI."""
import json
import math

import numpy as np
import pytest

from fatigue_dhm_ros import cli
from fatigue_dhm_ros.core.config.params import ParameterError, load_params
from fatigue_dhm_ros.core.model import fatigue, names

SHOULDER = (0.01820, 0.00168)  # Frey-Law, Looft & Heitsman 2012 Table 1
IDX = names.COORDINATES.index


def euler_3cc(F, R, r, TL_of_t, duration, dt, LD=10.0, LR=10.0, rest_threshold=0.01):
    """Independent second implementation: explicit Euler of the published ODEs, literally."""
    ma, mr, mf = 0.0, 1.0, 0.0
    out = [(0.0, ma, mr, mf)]
    for k in range(int(round(duration / dt))):
        TL = TL_of_t(k * dt)
        if ma < TL:
            C = LD * (TL - ma) if mr > TL - ma else LD * mr
        else:
            C = LR * (TL - ma)
        Reff = r * R if TL <= rest_threshold else R
        ma, mr, mf = ma + dt * (C - F * ma), mr + dt * (-C + Reff * mf), mf + dt * (F * ma - Reff * mf)
        out.append(((k + 1) * dt, ma, mr, mf))
    return np.array(out)


def test_closed_form_shoulder_70_percent_is_24_s():
    # REFERENCES §1: shoulder at 70 % ≈ 24 s; by hand: -ln(1 - .00168*.3/(.0182*.7))/.00168 = 24.03 s
    assert fatigue.endurance_time(*SHOULDER, 0.7) == pytest.approx(24.03, abs=0.01)
    assert math.isinf(fatigue.endurance_time(*SHOULDER, 0.00168 / (0.0182 + 0.00168)))
    assert math.isinf(fatigue.endurance_time(*SHOULDER, 0.05))
    assert fatigue.endurance_time(0.01, 0.0, 0.5) == pytest.approx(100.0)
    with pytest.raises(ValueError):
        fatigue.endurance_time(*SHOULDER, 0.0)


@pytest.mark.parametrize("group,load", [("shoulder", 0.7), ("shoulder", 0.4), ("elbow", 0.5),
                                        ("knee", 0.8), ("hand", 0.6), ("trunk", 0.9)])
def test_simulated_endurance_matches_closed_form_within_1_percent(group, load):
    F, R, _ = fatigue.DEFAULT_GROUPS[group]
    closed = fatigue.endurance_time(F, R, load)
    sim = fatigue.simulated_endurance_time(F, R, load, dt=0.01)
    assert sim == pytest.approx(closed, rel=0.01)


def test_simulated_endurance_infinite_below_asymptote():
    F, R, _ = fatigue.DEFAULT_GROUPS["ankle"]
    assert math.isinf(fatigue.simulated_endurance_time(F, R, 0.05, dt=1.0, t_max=6000))


def test_fig2_shape_imposed_shoulder():
    flat = {"fatigue.imposed.coordinates": ["arm_add_r", "arm_rot_r"], "fatigue.imposed.load": 0.7,
            "fatigue.coordinates": ["none"]}
    model = fatigue.FatigueModel.from_params(flat, dt=0.01)
    i, j = IDX("arm_add_r"), IDX("elbow_flex_r")
    rows = []
    for k in range(12000):  # 120 s, τ_des = 0: the imposed coordinates ignore it
        model.step(np.zeros((36, 2)))
        rows.append(model.state[i, 0].copy())
        assert np.array_equal(model.state[j], [[0, 1, 0], [0, 1, 0]])
    s = np.array(rows)
    t = 0.01 * (1 + np.arange(len(s)))
    ma, mf = s[:, 0], s[:, 2]
    cap = 1 - mf
    assert np.all(ma[t >= 1.0][:100] > 0.99 * 0.7)              # reaches target within 1 s
    et = fatigue.endurance_time(*SHOULDER, 0.7)
    hold = (t >= 1.0) & (t < et - 1.0)
    assert np.all(np.abs(ma[hold] - 0.7) < 0.005)                  # holds the target
    after = t > et + 2.0
    assert np.all(cap[after] < 0.7) and np.all(np.diff(cap[after]) < 0)  # capacity falls below
    assert np.allclose(ma[after], cap[after], atol=2e-3)           # M_A follows the capacity
    assert np.array_equal(model.state[i, 0], model.state[i, 1])    # both directions imposed
    assert np.array_equal(model.state[IDX("arm_rot_r")], model.state[i])


def test_imposed_start_delays_the_load():
    flat = {"fatigue.imposed.coordinates": ["arm_add_r"], "fatigue.imposed.start": 2.0}
    model = fatigue.FatigueModel.from_params(flat, dt=0.01)
    for _ in range(200):
        model.step(np.zeros((36, 2)))
    assert model.state[IDX("arm_add_r"), 0, 0] == 0.0
    model.step(np.zeros((36, 2)))
    assert model.state[IDX("arm_add_r"), 0, 0] > 0.05


def test_intermittent_work_recovers_faster_with_r():
    F, R, _ = fatigue.DEFAULT_GROUPS["shoulder"]
    kw = dict(work=10.0, rest=5.0)
    with_r = fatigue.simulate_curve(F, R, 15.0, 0.5, 300.0, 0.05, **kw)
    without = fatigue.simulate_curve(F, R, 1.0, 0.5, 300.0, 0.05, **kw)
    assert with_r["capacity"][-1] > without["capacity"][-1] + 0.05
    # same work phase history until the first rest, then r = 15 recovers faster
    k_rest_end = int(round(15.0 / 0.05))
    assert with_r["MF"][200] == pytest.approx(without["MF"][200], abs=1e-12)
    assert with_r["MF"][k_rest_end] < without["MF"][k_rest_end]


def test_rest_rules_differ():
    F, R, r = fatigue.DEFAULT_GROUPS["elbow"]
    a = fatigue.ThreeCompartment(1, F, R, r, 0.01, rest_rule="target_zero")
    b = fatigue.ThreeCompartment(1, F, R, r, 0.01, rest_rule="active_above_target")
    for _ in range(3000):
        a.step(0.8), b.step(0.8)
    assert a.mf[0] == b.mf[0]
    # the load drops to 0.3: M_A >= TL for the first steps, only the old rule boosts recovery
    a.step(0.3), b.step(0.3)
    assert b.mf[0] < a.mf[0] - 1e-6
    # a light hold (TL = 0.005 <= rest_threshold, M_A settles just below TL): only target_zero rests
    a.reset(), b.reset()
    for _ in range(3000):
        a.step(0.8), b.step(0.8)
    for _ in range(3000):
        a.step(0.005), b.step(0.005)
    assert a.mf[0] < b.mf[0] - 0.05


@pytest.mark.parametrize("dt", [pytest.param(0.01, marks=pytest.mark.slow), 1.0])   # 360 000 steps at 0.01 s
def test_conservation_over_one_hour(dt):
    rng = np.random.default_rng(3)
    n = int(round(3600 / dt))
    units = fatigue.ThreeCompartment(6, [0.0182, 0.5, 0.0182, 0.00589, 0.05, 0.1],
                                     [0.00168, 0.1, 0.0, 0.00058, 0.05, 0.0], 15.0, dt)
    # piecewise-constant random loads changing every 2 s, including 0 and 1
    levels = rng.choice([0.0, 0.005, 0.2, 0.7, 1.0, 1.3], size=(n // max(1, int(2 / dt)) + 1, 6))
    per = max(1, int(round(2 / dt)))
    worst_sum, lo, hi = 0.0, 1.0, 0.0
    for k in range(n):
        units.step(levels[k // per])
        if k % 10 and k != n - 1:  # drift would accumulate, so sampling every 10th step suffices
            continue
        s = np.stack([units.ma, units.mr, units.mf])
        worst_sum = max(worst_sum, np.abs(s.sum(0) - 1).max())
        lo, hi = min(lo, s.min()), max(hi, s.max())
    assert worst_sum <= 1e-12
    assert lo >= 0.0 and hi <= 1.0


def test_large_dt_agrees_with_small_dt():
    # exact recruitment step: dt = 1 s stays close to dt = 0.01 s (explicit Euler diverges at L dt = 10)
    F, R, r = fatigue.DEFAULT_GROUPS["shoulder"]
    fine = fatigue.simulate_curve(F, R, r, 0.5, 200.0, 0.01, work=20.0, rest=10.0)
    coarse = fatigue.simulate_curve(F, R, r, 0.5, 200.0, 1.0, work=20.0, rest=10.0)
    assert np.max(np.abs(fine["MF"][::100] - coarse["MF"])) < 0.01
    euler = euler_3cc(F, R, r, lambda t: 0.5, 20.0, 1.0)
    assert np.max(np.abs(euler[:, 1:])) > 1.5  # the naive scheme blows up at this dt


@pytest.mark.slow   # 600 000 Euler steps
def test_explicit_euler_agrees_at_small_dt():
    F, R, r = fatigue.DEFAULT_GROUPS["shoulder"]
    profile = fatigue.load_profile(0.6, 8.0, 4.0)
    ref = euler_3cc(F, R, r, profile, 60.0, 1e-4)[::100]
    ours = fatigue.simulate_curve(F, R, r, 0.6, 60.0, 0.01, work=8.0, rest=4.0)
    for name, col in (("MA", 1), ("MR", 2), ("MF", 3)):  # measured ≈ 1.5e-4 at worst
        assert np.max(np.abs(ours[name] - ref[:, col])) < 1e-3, name


def test_target_load_directions_and_clipping():
    gmax = np.c_[np.full(36, 100.0), np.full(36, 50.0)]
    tau = np.zeros(36)
    tau[0], tau[1], tau[2] = 30.0, -30.0, 500.0
    gmax[3] = 0.0
    tau[3] = 1.0
    tl = fatigue.target_load(tau, gmax)
    assert tl.shape == (36, 2)
    assert tl[0].tolist() == [0.3, 0.0]
    assert tl[1].tolist() == [0.0, 0.6]
    assert tl[2].tolist() == [1.0, 0.0]
    assert tl[3].tolist() == [1.0, 0.0]
    assert np.all(tl[4:] == 0.0)


def test_model_directions_and_unfatigued_coordinates():
    flat = {"fatigue.coordinates": ["elbow_flex_r", "knee_angle_l"]}
    model = fatigue.FatigueModel.from_params(flat, dt=0.1)
    tl = np.zeros((36, 2))
    tl[:, 0] = 0.9  # everything is loaded positively, only two coordinates fatigue
    for _ in range(300):
        model.step(tl)
    cap = model.capacity
    e, k = IDX("elbow_flex_r"), IDX("knee_angle_l")
    assert cap[e, 0] < 0.95 and cap[k, 0] < cap[e, 0]   # knee F > elbow F
    assert cap[e, 1] == 1.0                              # negative unit unloaded
    others = [i for i in range(36) if i not in (e, k)]
    assert np.array_equal(model.state[others], np.tile([0.0, 1.0, 0.0], (34, 2, 1)))
    gmax = np.full((36, 2), 80.0)
    assert np.allclose(model.fatigued_max_torque(gmax), 80.0 * cap)
    assert model.time == pytest.approx(30.0)


def test_group_mapping_defaults_and_override():
    cfg = fatigue.FatigueConfig.from_params({"fatigue.group_of.hip_flexion_r": "general",
                                             "fatigue.groups.knee.F": 0.02})
    g = dict(zip(names.COORDINATES, cfg.group_of))
    assert g["neck_flexion"] == g["lumbar_rotation"] == "trunk"
    assert g["sc_elevation_l"] == g["arm_rot_r"] == "shoulder"
    assert g["pro_sup_r"] == g["elbow_flex_l"] == "elbow"
    assert g["wrist_dev_l"] == "hand"
    # no hip row in Frey-Law 2012: the hip takes the knee row by default (the override wins)
    assert g["hip_flexion_r"] == "general" and g["hip_flexion_l"] == g["hip_rotation_r"] == "knee"
    # the shoulder row is the most fatigable published one (Frey-Law 2012 Table 1)
    published = {k: v for k, v in fatigue.DEFAULT_GROUPS.items() if k != "general"}
    assert max(published, key=lambda k: published[k][0]) == "shoulder"
    assert g["subtalar_angle_r"] == g["ankle_angle_l"] == "ankle"
    assert cfg.groups["knee"] == (0.02, 0.00149, 15.0)
    assert cfg.groups["hand"][2] == 30.0


@pytest.mark.parametrize("key,value", [
    ("fatigue.groups.shoulder.F", -0.01),
    ("fatigue.groups.knee.R", -1e-3),
    ("fatigue.groups.hand.r", 0.5),
    ("fatigue.groups.shouldr.F", 0.01),
    ("fatigue.group_of.hip_flexion_r", "hip"),
    ("fatigue.group_of.hip_flex_r", "knee"),
    ("fatigue.coordinates", ["elbow"]),
    ("fatigue.rest_rule", "sometimes"),
    ("fatigue.L_D", 0.0),
    ("fatigue.imposed.load", 1.5),
    ("fatigue.typo", 1),
])
def test_bad_parameter_file_names_the_key(tmp_path, key, value):
    import yaml
    tree = {}
    parts = key.split(".")
    node = tree
    for p in parts[:-1]:
        node = node.setdefault(p, {})
    node[parts[-1]] = value
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump({"/**": {"ros__parameters": tree}}))
    with pytest.raises(ParameterError, match=key.replace(".", r"\.")):
        fatigue.FatigueModel.from_params(load_params(path), dt=0.01)


def test_step_rejects_bad_shapes_and_values():
    model = fatigue.FatigueModel.from_params({}, dt=0.01)
    with pytest.raises(ValueError):
        model.step(np.zeros(36))
    with pytest.raises(ValueError):
        model.step(np.full((36, 2), np.nan))
    with pytest.raises(ParameterError):
        fatigue.FatigueModel.from_params({}, dt=0.0)


# ---- CLI -------------------------------------------------------------------------

def run_cli(argv):
    return cli.main(argv)   # errors reach the user through cli.main's one mapping


def test_cli_endurance_text_and_json(capsys):
    assert run_cli(["endurance", "--joint", "shoulder", "--load", "0.7"]) == 0
    assert float(capsys.readouterr().out) == pytest.approx(24.03, abs=0.01)
    assert run_cli(["endurance", "--joint", "arm_add_r", "--load", "0.7", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["joint"] == "arm_add_r" and doc["group"] == "shoulder" and doc["load"] == 0.7
    assert doc["endurance_time_s"] == pytest.approx(24.03, abs=0.01)
    assert run_cli(["endurance", "--joint", "ankle", "--load", "0.05", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["endurance_time_s"] is None
    assert run_cli(["endurance", "--joint", "ankle", "--load", "0.05"]) == 0
    assert capsys.readouterr().out.strip() == "inf"


@pytest.mark.parametrize("argv", [
    ["endurance", "--joint", "hip", "--load", "0.7"],
    ["endurance", "--joint", "shoulder", "--load", "0"],
    ["endurance", "--joint", "shoulder", "--load", "1.2"],
])
def test_cli_endurance_bad_input(capsys, argv):
    assert run_cli(argv) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and "error" in captured.err


def test_cli_fatigue_curve_writes_csv_and_png(tmp_path, capsys):
    out = tmp_path / "curve"
    assert run_cli(["fatigue-curve", "--joint", "shoulder", "--load", "0.7", "--duration", "60",
                    "--out", str(out), "--work", "10", "--rest", "5", "--dt", "0.05"]) == 0
    data = np.genfromtxt(out / "fatigue_curve.csv", delimiter=",", names=True)
    assert data.dtype.names == ("t", "MA", "MR", "MF", "capacity", "target_load")
    assert len(data) == 1201 and data["t"][-1] == pytest.approx(60.0)
    assert np.allclose(data["MA"] + data["MR"] + data["MF"], 1.0, atol=1e-5)
    assert set(np.unique(data["target_load"])) == {0.0, 0.7}
    png = (out / "fatigue_curve.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10000


@pytest.mark.parametrize("extra", [["--joint", "wing", "--load", "0.7"],
                                   ["--joint", "knee", "--load", "-0.1"],
                                   ["--joint", "knee", "--load", "0.5", "--work", "5"],
                                   ["--joint", "knee", "--load", "0.5", "--dt", "0"]])
def test_cli_fatigue_curve_bad_input_writes_nothing(tmp_path, capsys, extra):
    out = tmp_path / "never"
    assert run_cli(["fatigue-curve", "--out", str(out), "--duration", "10"] + extra) == 2
    assert not out.exists()
    assert "error" in capsys.readouterr().err


def test_documented_parameter_block_is_valid(tmp_path):
    """The YAML block of docs/reference/physiology-params.md builds both models with the defaults."""
    from pathlib import Path

    from fatigue_dhm_ros.core.model import strength

    text = (Path(__file__).resolve().parents[1] / "docs" / "reference" / "physiology-params.md").read_text()
    block = text.split("```yaml\n", 1)[1].split("```", 1)[0]
    path = tmp_path / "physiology.yaml"
    path.write_text(block)
    flat = load_params(path)
    documented = fatigue.FatigueConfig.from_params(flat)
    assert documented == fatigue.FatigueConfig.from_params({})
    s_doc = strength.StrengthModel.from_params(flat, 80.0, 1.8, "female")
    s_def = strength.StrengthModel.from_params({}, 80.0, 1.8, "female")
    assert np.array_equal(s_doc.isometric_peak(), s_def.isometric_peak())


def test_fatigue_dhm_entry_point_runs_endurance(capsys):
    assert cli.main(["endurance", "--joint", "knee", "--load", "0.5"]) == 0
    assert float(capsys.readouterr().out) == pytest.approx(fatigue.endurance_time(0.015, 0.00149, 0.5), abs=1e-3)
