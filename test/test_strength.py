"""Strength estimator Γ_max(q, q̇): every row against its published source, shapes, velocity,
coverage, scaling, parameters, and docs/reference/strength-table.md kept in sync."""
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from fatigue_dhm_ros.core.config.params import ParameterError
from fatigue_dhm_ros.core.model import names, strength
from fatigue_dhm_ros.core.model import strength_sources as src
from fatigue_dhm_ros.core.model import strength_table as table

IDX = names.COORDINATES.index
P50 = (84.6, 1.755)    # ANSUR II 50th percentile man (REFERENCES §2)
P50F = (66.8, 1.626)
ROOT = Path(__file__).resolve().parents[1]


def model(mass=P50[0], stature=P50[1], sex="male", **params):
    return strength.StrengthModel.from_params({f"strength.{k}": v for k, v in params.items()},
                                              mass, stature, sex)


def gamma_at(m, coord, angle, velocity=0.0):
    q, qd = np.zeros(36), np.zeros(36)
    q[IDX(coord)], qd[IDX(coord)] = angle, velocity
    return m.max_torque(q, qd)[IDX(coord)]


PRIMARY = [(r, c) for r in src.ROWS for c in r.checks if c.primary]


@pytest.mark.parametrize("row,check", PRIMARY,
                         ids=[f"{r.coord}-{src.DIRECTION_NAMES[r.coord][r.direction]}-{c.sex}-{c.condition}"
                              for r, c in PRIMARY])
def test_every_row_within_one_published_sd_of_its_source(row, check):
    """Γ_max of the P50 operator under the source's condition (isometric angle, or the peak
    over the isokinetic range at its speed) lies within the published SD / CI of the source."""
    res = table.evaluate_check(row, check)
    assert res.low <= res.model <= res.high, (res.model, res.low, res.high)


def test_every_direction_has_a_source_or_says_it_is_an_estimate():
    assert len(src.ROWS) == 2 * len(src.DIRECTION_NAMES) == 42
    for r in src.ROWS:
        assert r.source and r.population and r.scaling
        assert r.checks or r.estimate, (r.coord, r.direction)
    m = model()
    assert len(m.sources) == 72 and all(m.sources.values())


def test_harbo_transcription_against_the_articles_own_numbers():
    # worked example of the article: isokinetic knee extension, man, 40 y, 1.80 m, 80 kg -> 198 N·m
    assert src.harbo_predict("knee_ext_90", "male", 40, 1.80, 80) == pytest.approx(198.0, abs=0.5)
    # Table 5 age-group means at the groups' characteristics (as checked by the transcription)
    for key, sex, age, h, m, mean, tol in [("knee_ext_90", "male", 45, 1.79, 82, 192, 3),
                                           ("knee_ext_90", "female", 44, 1.67, 61, 127, 3),
                                           ("knee_ext_iso", "male", 64, 1.79, 81, 230, 5),
                                           ("hip_flex_60", "female", 63, 1.63, 63, 82, 5),
                                           ("elbow_flex_60", "male", 34, 1.80, 82, 55, 3)]:
        assert src.harbo_predict(key, sex, age, h, m) == pytest.approx(mean, abs=tol), key


def test_the_issue_numbers_shoulder_forearm_knee():
    m = model()
    # abduction, isometric at 45°: Harbo ≈ 60 N·m for men (sample mean 61.1), not 17.6
    assert 55 < gamma_at(m, "arm_add_r", math.radians(-45))[1] < 80
    # adduction, isokinetic 60°/s: Harbo men 83.1 ± 17.7 (sample); peak over 20-90° abduction
    iso = max(gamma_at(m, "arm_add_r", math.radians(a), math.radians(60))[0] for a in range(-90, -19))
    assert iso == pytest.approx(src.harbo_predict("shoulder_add_60", "male", 30, *P50[::-1]), rel=1e-3)
    # forearm: O'Sullivan & Gallwey 2002, 16.2 supination (75 % prone), 13.1 pronation (neutral)
    assert gamma_at(m, "pro_sup_r", math.radians(-60))[0] == pytest.approx(16.2)
    assert gamma_at(m, "pro_sup_r", 0.0)[1] == pytest.approx(13.1)
    # knee extended: Šarabon 2021 men 1.34-2.23 N·m/kg (not 30 N·m at 0°)
    for a in (0.0, 15.0):
        assert 1.34 * P50[0] <= gamma_at(m, "knee_angle_r", math.radians(a))[1] <= 2.23 * P50[0]
    # shoulder flexion strongest at 0°, lower at 45° (89.9 and 68.6 N·m)
    assert gamma_at(m, "arm_flex_r", 0.0)[0] == pytest.approx(89.9)
    assert gamma_at(m, "arm_flex_r", math.radians(45))[0] == pytest.approx(68.6)
    assert gamma_at(m, "arm_flex_r", math.radians(50))[0] < gamma_at(m, "arm_flex_r", 0.0)[0]


def test_ivey_ratios_and_order():
    S = model().isometric_peak()
    f, a, r = IDX("arm_flex_r"), IDX("arm_add_r"), IDX("arm_rot_r")
    # extension : flexion is no longer Ivey's 5:4: extension is Danneskiold-Samsøe 2009's (91.9 N·m
    # per 73.8 kg × 84.6 kg), flexion the dynamic-flexion study's 89.9 N·m
    assert S[f, 1] / S[f, 0] == pytest.approx(91.9 / 73.8 * 84.6 / 89.9)
    assert S[f, 1] > S[f, 0]                              # Ivey's order extension > flexion holds
    # IR : ER is the rotation source's own (54.6 : 39.6 for its men, both scaled by the same m·H),
    # not Ivey's 3:2: the published norm replaces the ratio
    assert S[r, 0] / S[r, 1] == pytest.approx(54.6 / 39.6)
    # Ivey's order flexion > abduction > IR > ER holds; adduction > abduction (Harbo 1.4:1)
    assert S[f, 0] > S[a, 1] > S[r, 0] > S[r, 1]
    assert S[a, 0] > S[a, 1]


def test_anderson_shapes_and_peak_angles():
    m = model()
    for coord, d, key in [("hip_flexion_r", 0, "hip_flex"), ("hip_flexion_r", 1, "hip_ext"),
                          ("knee_angle_r", 0, "knee_flex"), ("ankle_angle_l", 0, "ankle_df"),
                          ("ankle_angle_l", 1, "ankle_pf")]:
        _, C2, C3, *_ = src.ANDERSON[(key, "male")]
        peak = m.isometric_peak()[IDX(coord), d]
        assert gamma_at(m, coord, C3)[d] == pytest.approx(peak, rel=1e-12)
        # by hand: the cosine 0.3 rad away
        assert gamma_at(m, coord, C3 + 0.3)[d] == pytest.approx(peak * math.cos(C2 * 0.3), rel=1e-12)


def test_harbo_isometric_row_by_hand():
    # knee extension, isometric at 70°, man 84.6 kg, 1.755 m, 30 y:
    # -107.9 - 1.40·30 + 158·1.755 + 1.75·84.6 = 275.44 N·m (Harbo Table 2)
    assert gamma_at(model(), "knee_angle_r", math.radians(70))[1] == pytest.approx(275.44, abs=0.01)
    # elbow flexion, isometric at 90°, woman 66.8 kg, 1.626 m, 30 y: 6.9 - 3.9 + 14.634 + 12.024 = 29.658
    assert gamma_at(model(*P50F, "female"), "elbow_flex_r", math.pi / 2)[0] == pytest.approx(29.658, abs=0.01)
    # age enters through Harbo's age term: 20 years older -> -1.40·20 = -28 N·m
    older = model(age=50.0)
    assert gamma_at(older, "knee_angle_r", math.radians(70))[1] == pytest.approx(275.44 - 28.0, abs=0.01)


def test_velocity_factor_anderson_and_hill():
    C4, C5 = 1.578, 3.190  # hip extension ♂
    b, d = strength.anderson_velocity_coefficients(C4, C5)
    E, rho = strength.anderson_eccentric(0.242)
    V = lambda w: strength.velocity_factor(w, b, d, E, rho)  # noqa: E731
    assert V(0.0) == 1.0
    assert V(C4) == pytest.approx(0.75, abs=1e-12)
    assert V(C5) == pytest.approx(0.5, abs=1e-12)
    w = np.linspace(-30, 2 * C4 * C5 / (3 * C4 - C5), 4001)
    assert np.all(np.diff(V(w)) < 0)                          # monotonic
    assert 1.1 <= V(-1e4) <= 1.4 and V(-1e4) == pytest.approx(E, rel=1e-3)
    b, d = strength.hill_velocity_coefficients(18.1, 0.189909)
    H = lambda w: strength.velocity_factor(w, b, d, 1.37, 2.0)  # noqa: E731
    assert H(18.1 / 2) == pytest.approx(0.189909) and H(18.1) == pytest.approx(0.0, abs=1e-12)
    assert np.all(np.diff(H(np.linspace(-20, 18.1, 500))) < 0)


def test_velocity_in_the_model_concentric_and_eccentric():
    m = model()
    iso = gamma_at(m, "hip_flexion_r", 0.932)[1]
    # hip extension torque is concentric when hip_flexion decreases: qd = -C4 -> 0.75 iso
    assert gamma_at(m, "hip_flexion_r", 0.932, -1.578)[1] == pytest.approx(0.75 * iso)
    assert gamma_at(m, "hip_flexion_r", 0.932, -3.190)[1] == pytest.approx(0.5 * iso)
    ecc = gamma_at(m, "hip_flexion_r", 0.932, +3.0)[1]
    assert iso < ecc < 1.4 * iso
    off = model(velocity_dependence=False)
    assert gamma_at(off, "hip_flexion_r", 0.932, -3.19)[1] == pytest.approx(iso)


@pytest.mark.parametrize("sex,mass,stature", [("male", 84.6, 1.755), ("female", 51.3, 1.525)])
def test_every_coordinate_positive_and_finite_over_the_range(sex, mass, stature):
    m = model(mass, stature, sex)
    peak = m.isometric_peak()
    assert np.all(peak > 0) and np.all(np.isfinite(peak))
    for a in np.linspace(-math.pi, math.pi, 25):
        for v in (-20.0, -3.0, 0.0, 3.0, 20.0):
            g = m.max_torque(np.full(36, a), np.full(36, v))
            assert g.shape == (36, 2)
            assert np.all(np.isfinite(g)) and np.all(g >= 0.1 * peak - 1e-12), (a, v)
            assert np.all(g <= 1.4 * peak + 1e-9)


def test_floor_applies_far_from_the_peak():
    m = model(floor=0.2)
    k = IDX("knee_angle_r")
    iso = m.isometric_peak()[k, 0]
    assert gamma_at(m, "knee_angle_r", -2.5)[0] == pytest.approx(0.2 * iso)
    # knee extension (negative direction) is concentric for qd < 0; past ω_max -> floor
    assert gamma_at(m, "knee_angle_r", 1.0, -50.0)[1] == pytest.approx(0.2 * m.isometric_peak()[k, 1])
    h = IDX("hip_flexion_r")
    assert gamma_at(m, "hip_flexion_r", -2.9, -20.0)[1] == pytest.approx(0.2 * m.isometric_peak()[h, 1])


def test_scaling_rules():
    q = np.random.default_rng(0).uniform(-1, 1, 36)
    qd = np.zeros(36)
    base, heavy = model(70.0, 1.70).max_torque(q, qd), model(140.0, 1.70).max_torque(q, qd)
    # m·H rows (shoulder flexion, forearm, wrist deviation, girdle): proportional to mass
    for c, d in [("arm_flex_r", 0), ("pro_sup_r", 1), ("wrist_dev_l", 0), ("sc_elevation_r", 0)]:
        assert heavy[IDX(c), d] == pytest.approx(2.0 * base[IDX(c), d], rel=1e-12), c
    # neck: not scaled with size
    assert heavy[IDX("neck_rotation"), 0] == pytest.approx(base[IDX("neck_rotation"), 0])
    # Harbo rows follow the regression: +70 kg adds 70·0.38 N·m of isokinetic adduction, not ×2
    a = IDX("arm_add_r")
    assert (heavy[a, 0] - base[a, 0]) / base[a, 0] == pytest.approx(70 * 0.38 / src.harbo_predict(
        "shoulder_add_60", "male", 30, 1.70, 70.0), rel=1e-9)


def test_upper_body_directions_and_sides():
    m = model()
    # abduction = negative arm_add: strongest with the arm at the side, adduction at 90° abduction
    assert gamma_at(m, "arm_add_r", 0.0)[1] > gamma_at(m, "arm_add_r", -1.2)[1]
    assert gamma_at(m, "arm_add_r", -math.pi / 2)[0] > gamma_at(m, "arm_add_r", 0.0)[0]
    # trunk: extensors stronger with the trunk flexed (lumbar_extension < 0)
    assert gamma_at(m, "lumbar_extension", -0.6)[0] > gamma_at(m, "lumbar_extension", 0.0)[0]
    # elbow flexion follows arm26's shape: 24.8/66.3 of the 90° value at full extension
    e90 = gamma_at(m, "elbow_flex_r", math.pi / 2)[0]
    assert gamma_at(m, "elbow_flex_r", 0.0)[0] == pytest.approx(e90 * 24.8 / 66.3)
    g = m.max_torque(np.zeros(36), np.zeros(36))
    for c in names.ARM + names.LEG:
        assert np.array_equal(g[IDX(c + "_r")], g[IDX(c + "_l")]), c


def test_female_operators_use_female_regressions_and_published_ratios():
    mm, mf = model(*P50F, "male"), model(*P50F, "female")
    pm, pf = mm.isometric_peak(), mf.isometric_peak()
    # Harbo rows: the female regression, not a body-size ratio
    k = IDX("knee_angle_r")
    assert gamma_at(mf, "knee_angle_r", math.radians(70))[1] == pytest.approx(
        src.harbo_predict("knee_ext_iso", "female", 30, P50F[1], P50F[0]))
    assert pf[k, 1] / pm[k, 1] != pytest.approx(1.0, abs=0.05)
    # men-only rows: the published raw sex ratio between the P50 man and the P50 woman
    fm, ff = model(), model(*P50F, "female")
    s = IDX("sc_elevation_r")
    assert ff.isometric_peak()[s, 0] == pytest.approx(src.HARBO_SEX_RATIO["shoulder"] * fm.isometric_peak()[s, 0])
    f = IDX("arm_flex_r")
    assert ff.isometric_peak()[f, 0] == pytest.approx(0.5 * fm.isometric_peak()[f, 0])
    n = IDX("neck_flexion")
    assert ff.isometric_peak()[n, 0] == pytest.approx(0.78 * 30.0, abs=0.05)


def test_scale_parameters():
    ref = model().isometric_peak()
    s = model(scale=2.0, **{"scale_of.neck_rotation": 0.5}).isometric_peak()
    n = IDX("neck_rotation")
    assert np.allclose(np.delete(s, n, 0), 2.0 * np.delete(ref, n, 0))
    assert np.allclose(s[n], ref[n])


@pytest.mark.parametrize("key,value", [("strength.florr", 0.1), ("strength.floor", 0.0),
                                       ("strength.floor", 1.5), ("strength.backend", "matlab"),
                                       ("strength.scale_of.knee", 1.0), ("strength.scale", -1.0),
                                       ("strength.female_factor.upper_limb", 0.9), ("strength.age", 10.0),
                                       ("strength.age", "old"), ("strength.population_factor", 0.9)])
def test_bad_parameters_name_the_key(key, value):
    with pytest.raises(ParameterError, match=key.replace(".", r"\.")):
        strength.StrengthModel.from_params({key: value}, 80.0, 1.8, "male")


def test_bad_operator_and_inputs():
    with pytest.raises(ParameterError, match="sex"):
        strength.StrengthModel.from_params({}, 80.0, 1.8, "robot")
    with pytest.raises(ParameterError, match="mass"):
        strength.StrengthModel.from_params({}, -1.0, 1.8, "male")
    human = SimpleNamespace(mass=84.6, stature=1.755, sex="male")
    m = strength.StrengthModel.from_params({}, human)
    assert gamma_at(m, "knee_angle_r", math.radians(70))[1] == pytest.approx(275.44, abs=0.01)
    with pytest.raises(ValueError):
        m.max_torque(np.zeros(35), np.zeros(35))


TABLE_DOC = ROOT / "docs" / "reference" / "strength-table.md"


def search_log() -> list[tuple[str, str]]:
    """(rows, text) of every entry of the strength table's hand-kept search-log appendix."""
    appendix = TABLE_DOC.read_text().split("\n" + table.APPENDIX_HEADING + "\n", 1)[1]
    entries = [ln[len("- **"):].split("**: ", 1) for ln in appendix.splitlines() if ln.startswith("- **")]
    return [(rows, text) for rows, text in entries]


def test_strength_table_document_is_current():
    doc = TABLE_DOC.read_text()
    assert doc == table.document(doc), (
        "regenerate: python -c 'import pathlib; from fatigue_dhm_ros.core.model import strength_table as t; "
        "p = pathlib.Path(\"docs/reference/strength-table.md\"); p.write_text(t.document(p.read_text()))'")
    # the generated table ends where the appendix begins; the appendix is the search log
    assert doc.startswith(table.markdown()) and table.APPENDIX_HEADING not in table.markdown()
    assert {rows.split(" ")[0] for rows, _ in search_log()} >= {
        "arm_rot", "arm_flex", "lumbar_extension,", "sc_elevation,", "hip_adduction", "pro_sup", "wrist_dev",
        "subtalar_angle"}


def test_strength_table_document_without_its_appendix_is_refused():
    with pytest.raises(ValueError, match="Appendix: search log"):
        table.document(table.markdown())


# ----------------------------------------------------------------------------- fatigue-dhm strength
def run_cli(capsys, *argv):
    from fatigue_dhm_ros import cli
    code = cli.main(["strength", *argv])
    out = capsys.readouterr()
    return code, out.out, out.err


def test_cli_json_every_coordinate_both_directions_with_names(capsys):
    import json
    code, out, _ = run_cli(capsys, "--preset", "male-p50", "--posture", "elbow_flex_r=90", "arm_add_r=-45",
                           "--json")
    assert code == 0
    data = json.loads(out)["coordinates"]
    assert list(data) == list(names.COORDINATES)
    for c, row in data.items():
        assert set(row) == {"positive", "negative", "positive_name", "negative_name"}
        assert row["positive"] > 0 and row["negative"] > 0
        assert (row["positive_name"], row["negative_name"]) == src.DIRECTION_NAMES[c.removesuffix("_r")
                                                                                   .removesuffix("_l")]
    assert data["arm_add_r"]["positive_name"] == "adduction" and data["arm_add_r"]["negative_name"] == "abduction"
    # the same numbers as the library at that posture (Harbo's abduction at 45°, elbow at 90°)
    m = model()
    assert data["arm_add_r"]["negative"] == pytest.approx(gamma_at(m, "arm_add_r", math.radians(-45))[1])
    assert data["elbow_flex_r"]["positive"] == pytest.approx(gamma_at(m, "elbow_flex_r", math.pi / 2)[0])
    assert data["elbow_flex_l"]["positive"] == pytest.approx(gamma_at(m, "elbow_flex_l", 0.0)[0])  # unnamed: 0


def test_cli_velocity_operator_and_text(capsys):
    import json
    # 60°/s shoulder adduction (q̇ > 0 along +q: concentric for the positive direction) at 90° abduction
    code, out, _ = run_cli(capsys, "--stature", "1.755", "--mass", "84.6", "--sex", "male", "--posture",
                           "arm_add_r=-90", "--velocity", "arm_add_r=60", "--json")
    assert code == 0
    add = json.loads(out)["coordinates"]["arm_add_r"]["positive"]
    assert add == pytest.approx(src.harbo_predict("shoulder_add_60", "male", 30.0, 1.755, 84.6), rel=1e-9)
    code, out, _ = run_cli(capsys, "--preset", "female-p5", "--age", "50")
    assert code == 0
    line = next(x for x in out.splitlines() if x.startswith("knee_angle_r "))
    assert "flexion" in line and "extension" in line and "age 50 y" in out


@pytest.mark.parametrize("argv,needle", [
    (["--preset", "male-p50", "--posture", "knee_r=10"], "knee_r"),
    (["--preset", "male-p50", "--posture", "arm_add_r=60"], "arm_add_r=60"),
    (["--preset", "male-p50", "--posture", "elbow_flex_r=ninety"], "elbow_flex_r=ninety"),
    (["--preset", "male-p50", "--posture", "elbow_flex_r"], "elbow_flex_r"),
    (["--preset", "male-p50", "--velocity", "elbow_flex_r=fast"], "--velocity"),
    (["--preset", "male-p50", "--velocity", "hand_r=10"], "hand_r"),
    (["--preset", "male-p55"], "--preset"),
    (["--stature", "1.8", "--mass", "heavy", "--sex", "male"], "--mass"),
    (["--stature", "3.0", "--mass", "80", "--sex", "male"], "--stature"),
    (["--stature", "1.8", "--mass", "80", "--sex", "robot"], "--sex"),
    (["--stature", "1.8", "--mass", "80"], "--sex"),
    (["--preset", "male-p50", "--mass", "80"], "--preset"),
    (["--preset", "male-p50", "--age", "nan"], "--age"),
    (["--preset", "male-p50", "--age", "5"], "--age 5 y is outside"),
])
def test_cli_bad_input_exits_2_naming_the_argument(capsys, argv, needle):
    code, out, err = run_cli(capsys, *argv)
    assert code == 2 and out == ""
    assert needle in err


def test_a_check_with_the_sources_sample_size_is_evaluated_at_that_size():
    """Lo et al. 2013's internal-rotation cross-check (66 kg, 1.74 m men, concentric 45°/s) at
    neutral rotation: by hand, the rotation source's men's 54.6 N·m × the m·H ratio to its sample
    (85.4 kg, 1.785 m) × the angle factor 30° from the peak (width from the 31 % drop between
    15° and 75° past the peak) × the Gymnast Hill factor at 45°/s."""
    row = next(r for r in src.ROWS if (r.coord, r.direction) == ("arm_rot", 0))
    check = next(c for c in row.checks if c.subject == (66.0, 1.74))
    _, wmax, _, _, _, half = src.GYM["shoulder_ir"]
    k = 0.5 * half / (0.5 - half)
    w = math.radians(45.0)
    v = (1 - w / wmax) / (1 + w / (k * wmax))
    sigma2 = (75.0 ** 2 - 15.0 ** 2) / (-2.0 * math.log(0.69))      # deg²
    a = math.exp(-0.5 * 30.0 ** 2 / sigma2)
    by_hand = 54.6 * 66.0 * 1.74 / (85.4 * 1.785) * a * v
    res = table.evaluate_check(row, check)
    assert res.model == pytest.approx(by_hand, rel=1e-9)
    assert not check.primary and not res.passes      # a reported disagreement, not a row's source
    assert not row.estimate and any("arm_rot" in rows for rows, _ in search_log())


def test_subtalar_rows_are_kruger_1995_by_hand():
    """Kruger et al. 1995 (306 men, Cybex II, concentric 30°/s): 0.43 ± 0.12 (inversion) and
    0.31 ± 0.09 N·m/kg (eversion). The P50 man's Γ_max at 30°/s is that × 84.6 kg; his
    isometric peak is it over Anderson's dorsiflexor velocity factor at 30°/s; the P50 woman
    gets Harbo's raw ankle ratio 27.5/43.5 of the P50 man's torque at 30°/s."""
    w = math.radians(30.0)
    man, woman = model(), model(*P50F, "female")
    _, _, _, C4, C5, _ = src.ANDERSON[("ankle_df", "male")]
    v = (2 * C4 * C5 + w * (C5 - 3 * C4)) / (2 * C4 * C5 + w * (2 * C5 - 4 * C4))   # Anderson T_ω
    i = IDX("subtalar_angle_r")
    for j, per_kg in ((0, 0.43), (1, 0.31)):
        qd = w if j == 0 else -w                      # concentric in the direction's sense
        assert gamma_at(man, "subtalar_angle_r", 0.0, qd)[j] == pytest.approx(per_kg * 84.6, rel=1e-9)
        assert man.isometric_peak()[i, j] == pytest.approx(per_kg * 84.6 / v, rel=1e-9)
        assert gamma_at(woman, "subtalar_angle_r", 0.0, qd)[j] == pytest.approx(
            27.5 / 43.5 * per_kg * 84.6, rel=1e-9)
    # the source's SD, in N·m for the P50 man: inversion 0.12 × 84.6 = 10.2
    row = next(r for r in src.ROWS if (r.coord, r.direction) == ("subtalar_angle", 0))
    res = table.evaluate_check(row, next(c for c in row.checks if c.primary))
    assert res.high - res.centre == pytest.approx(0.12 * 84.6)


def test_new_cross_checks_are_reported_with_their_numbers():
    """Cross-checks added in the 2026-12-18 search: the Indian 2021 trunk means with an SD
    derived from the 95th percentile, and the Clinics 2011 athletes' shoulder rotation; they
    are cross-checks (never a row's source)."""
    rows = {(r.coord, r.direction): r for r in src.ROWS}
    ext = next(c for c in rows[("lumbar_extension", 0)].checks if c.citation == src.TRUNK_INDIA_2021_CITATION)
    assert not ext.primary and ext.value == 118.1 and ext.spread == pytest.approx((278.8 - 118.1) / 1.645)
    right = next(c for c in rows[("lumbar_rotation", 1)].checks if c.citation == src.TRUNK_INDIA_2021_CITATION)
    assert right.value == 39.9 and not right.primary   # right rotation = −lumbar_rotation
    ir = [c for c in rows[("arm_rot", 0)].checks if c.citation == src.CLINICS_2011]
    assert sorted(c.value for c in ir) == [59.5, 65.3] and all(c.speed_deg_s == 60.0 for c in ir)
    assert not any(c.primary for r in (rows[("arm_rot", 0)], rows[("arm_rot", 1)]) for c in r.checks
                   if c.citation == src.CLINICS_2011)


def test_hip_rotation_rows_are_danneskiold_samsoe_2009_by_hand():
    """Danneskiold-Samsøe et al. 2009, 20-29 y, isometric prone: internal rotation 72.7 (men,
    73.8 kg) and 40.6 N·m (women, 62.8 kg), external rotation 49.7 and 36.6 N·m. The P50
    operator's isometric Γ_max is that per kg × his or her mass (each sex its own values); the
    check's ±20 % stand-in is marked. Their side-lying abduction and adduction (185 / 114 and
    217 / 124 N·m) and Goncalves 2021's pooled sample are cross-checks only, and adduction
    stays an estimate equal to abduction."""
    man, woman = model(), model(*P50F, "female")
    for j, (men, women) in ((0, (72.7, 40.6)), (1, (49.7, 36.6))):
        assert gamma_at(man, "hip_rotation_r", 0.0)[j] == pytest.approx(men / 73.8 * 84.6, rel=1e-9)
        assert gamma_at(woman, "hip_rotation_r", 0.0)[j] == pytest.approx(women / 62.8 * 66.8, rel=1e-9)
    rows = {(r.coord, r.direction): r for r in src.ROWS}
    for j in (0, 1):
        row = rows[("hip_rotation", j)]
        assert not row.estimate
        primary = [c for c in row.checks if c.primary]
        assert sorted(c.sex for c in primary) == ["female", "male"]
        assert all("stand-in" in c.citation and c.spread == pytest.approx(0.2 * c.value) for c in primary)
    add, abd = rows[("hip_adduction", 0)], rows[("hip_adduction", 1)]
    assert add.estimate and not any(c.primary for c in add.checks)
    assert gamma_at(man, "hip_adduction_r", 0.0)[0] == pytest.approx(gamma_at(man, "hip_adduction_r", 0.0)[1])
    ds = [c for c in abd.checks if c.citation == src.DS2009_CITATION]
    assert sorted(c.value for c in ds) == [pytest.approx(114 / 62.8), pytest.approx(185 / 73.8)]
    assert not any(c.primary for c in ds)


def test_hip_adduction_casartelli_2011_cross_checks_by_hand():
    """Casartelli et al. 2011's healthy controls (via Diamond et al. 2015 Table 3): isometric
    adduction 2.17 ± 0.49 and abduction 2.03 ± 0.31 N·m/kg, sexes pooled, so cross-checks of
    both rows at each P50 operator's mass (84.6 and 66.8 kg). The rows stay as built (adduction
    an estimate = abduction, Sugimoto 2014 primary) and both sit below the controls' band:
    model/source 124.9 / (2.17 × 84.6) ≈ 0.68 for the man."""
    rows = {(r.coord, r.direction): r for r in src.ROWS}
    man, woman = model(), model(*P50F, "female")
    for j, (v, sd) in ((0, (2.17, 0.49)), (1, (2.03, 0.31))):
        row = rows[("hip_adduction", j)]
        cs = [c for c in row.checks if c.citation == src.CASARTELLI_2011_CITATION]
        assert sorted(c.sex for c in cs) == ["female", "male"]
        assert all(c.per_kg and not c.primary and c.value == v and c.spread == sd for c in cs)
        for c in cs:
            res = table.evaluate_check(row, c)
            mass, m = (P50[0], man) if c.sex == "male" else (P50F[0], woman)
            assert (res.centre, res.low, res.high) == pytest.approx((v * mass, (v - sd) * mass, (v + sd) * mass))
            assert res.model == pytest.approx(gamma_at(m, "hip_adduction_r", 0.0)[j], rel=1e-9)
            assert not res.passes and res.model < res.low
    add = rows[("hip_adduction", 0)]
    assert add.estimate and not any(c.primary for c in add.checks)
    assert 1 - 1.57 / 2.17 == pytest.approx(0.28, abs=0.005)     # the abstract's 28 % adduction deficit
    assert src.CASARTELLI_2011["adduction"][0] / src.CASARTELLI_2011["abduction"][0] == pytest.approx(1.07, abs=0.005)


def test_girdle_rows_are_garner_and_shim_by_hand():
    """The shoulder-girdle rows: Garner & Shim's greatest bilateral hand force, half of it per
    side, × the model's own SC-to-shoulder lateral distance, the pooled (10 M + 9 F) mean taken
    to men with Harbo's shoulder ratio; the lever is the builder's geometry of the P50 man."""
    from fatigue_dhm_ros.core.model.human import HumanBuilder
    b = HumanBuilder(P50[1], P50[0], "male")
    gh_half = 1.03 * P50[1] / 2 - (b.length("upper_arm") + b.length("forearm") + 0.108 * P50[1])
    assert src.GIRDLE_LEVER_P50 == pytest.approx(gh_half - 0.012 * P50[1], abs=5e-5)
    r = src.HARBO_SEX_RATIO["shoulder"]
    men = 19 / (10 + 9 * r)
    assert (10 * men + 9 * men * r) / 19 == pytest.approx(1.0)        # the pooled mean is recovered
    m = model().isometric_peak()
    for coord, j, force in (("sc_elevation_r", 0, 1101.0), ("sc_elevation_r", 1, 810.0),
                            ("sc_protraction_r", 0, 1117.0), ("sc_protraction_r", 1, 914.0)):
        assert m[IDX(coord), j] == pytest.approx(force * men / 2 * 0.1382, rel=1e-9), (coord, j)
    assert m[IDX("sc_elevation_r"), 0] == pytest.approx(92.7, abs=0.05)
    rows = {(r_.coord, r_.direction): r_ for r_ in src.ROWS}
    assert not rows[("sc_elevation", 0)].estimate and all(c.primary for c in rows[("sc_elevation", 0)].checks)


def test_trunk_cross_checks_of_session_2():
    """Nordin 1987's range of 101 women and Chaffin 1999 Table 4.5 (secondary) are cross-checks of
    the trunk rows, never their source (the rows are Pan 2025's since session 3); the range is
    printed as a range of individuals."""
    rows = {(r.coord, r.direction): r for r in src.ROWS}
    ext, flex = rows[("lumbar_extension", 0)], rows[("lumbar_extension", 1)]
    nordin = [c for r in (ext, flex) for c in r.checks if c.citation == src.NORDIN_1987_CITATION]
    assert [c.value for c in nordin] == [(38.0, 168.0), (19.0, 109.0)]
    assert all(c.kind == "range" and c.sex == "female" and not c.primary for c in nordin)
    chaffin = [c for c in ext.checks if c.citation == src.CHAFFIN_TORSO_EXT_CITATION]
    assert [(c.angle_deg, c.value) for c in chaffin] == [(-20.0, 288.0), (-40.0, 232.0), (-60.0, 171.0)]
    assert not any(c.primary for c in nordin + chaffin)
    assert all(c.citation == src.PAN_2025_CITATION for c in ext.checks + flex.checks if c.primary)
    res = table.evaluate_check(ext, nordin[0])
    assert (res.low, res.high) == (38.0, 168.0)          # N·m, not per kg
    assert "38.0–168.0 (range of 101 women)" in table.markdown()


def test_delp_1996_sds_and_the_second_search_cross_checks():
    """Delp et al. 1996 (10 men; abstract): radial 11.0 ± 2.0, ulnar 9.5 ± 2.2 N·m build the
    wrist_dev rows with the published SDs (no stand-in); the same men's flexion 12.2 ± 3.7 and
    extension 7.1 ± 2.1 N·m and the DAS3 'Otis' rotation curve (47.8 / 43.3 N·m) are
    cross-checks only."""
    rows = {(r.coord, r.direction): r for r in src.ROWS}
    for j, v, sd in ((0, 9.5, 2.2), (1, 11.0, 2.0)):
        (c,) = [x for x in rows[("wrist_dev", j)].checks if x.primary]
        assert c.primary and (c.value, c.spread) == (v, sd)
        res = table.evaluate_check(rows[("wrist_dev", j)], c)
        assert res.model == pytest.approx(v) and res.high - res.centre == pytest.approx(sd)
    delp = [c for j in (0, 1) for c in rows[("wrist_flex", j)].checks if c.citation == src.DELP_1996_CITATION]
    assert [(c.value, c.spread, c.primary) for c in delp] == [(12.2, 3.7, False), (7.1, 2.1, False)]
    # Harbo-built wrist flexion is more than twice Delp's (a reported disagreement)
    assert all(table.evaluate_check(rows[("wrist_flex", j)], c).ratio > 2.0 for j, c in enumerate(delp))
    otis = [c for j in (0, 1) for c in rows[("arm_rot", j)].checks if c.citation == src.OTIS_DAS3_CITATION]
    assert [c.value for c in otis] == [47.8, 43.3] and not any(c.primary for c in otis)
    searched = [k for k, _ in search_log()]
    assert any(k.startswith("wrist_dev") for k in searched) and any(k.startswith("pro_sup") for k in searched)


def test_shoulder_rotation_rows_are_the_strength_curve_abstract_by_hand():
    """'Strength curve comparisons between gender for shoulder IR and ER' (abstract): isometric,
    arm at the side, elbow 90°; men (85.4 kg, 1.785 m) IR 54.6 ± 16.0, ER 39.6 ± 15.5, women
    (70.1 kg, 1.685 m) IR 24.7 ± 6.5, ER 20.4 ± 3.7 N·m; peak IR at 30° of external rotation
    (its 60°), ER at 45° of internal rotation (its 135°); IR fell 31 % (♀ 19 %) from its 75° to
    135°, ER 16 % (♀ 1 %) from 135° to 75°. Each sex is scaled by m·H from its own sample."""
    man, woman = model(), model(*P50F, "female")
    r = IDX("arm_rot_r")
    mh_m, mh_f = 84.6 * 1.755 / (85.4 * 1.785), 66.8 * 1.626 / (70.1 * 1.685)
    for m, mh, ir, er, d_ir, d_er in ((man, mh_m, 54.6, 39.6, 0.31, 0.16), (woman, mh_f, 24.7, 20.4, 0.19, 0.01)):
        assert m.isometric_peak()[r, 0] == pytest.approx(ir * mh, rel=1e-9)
        assert m.isometric_peak()[r, 1] == pytest.approx(er * mh, rel=1e-9)
        assert gamma_at(m, "arm_rot_r", math.radians(-30))[0] == pytest.approx(ir * mh, rel=1e-9)
        assert gamma_at(m, "arm_rot_r", math.radians(45))[1] == pytest.approx(er * mh, rel=1e-9)
        # the reported drops, by the angle factor: IR from -15° to +45°, ER from +45° to -15°
        assert gamma_at(m, "arm_rot_r", math.radians(45))[0] / gamma_at(m, "arm_rot_r", math.radians(-15))[0] \
            == pytest.approx(1 - d_ir)
        assert gamma_at(m, "arm_rot_r", math.radians(-15))[1] / gamma_at(m, "arm_rot_r", math.radians(45))[1] \
            == pytest.approx(1 - d_er)
    rows = {(x.coord, x.direction): x for x in src.ROWS}
    for j in (0, 1):
        prim = [c for c in rows[("arm_rot", j)].checks if c.primary]
        assert {c.sex for c in prim} == {"male", "female"} and not rows[("arm_rot", j)].estimate
        assert all(c.subject == src.SHOULDER_ROT_SC_SUBJECT[c.sex] for c in prim)


def test_trunk_rows_are_pan_2025_by_hand():
    """Pan et al. 2025 (61 men, 73.4 kg; 61 women, 55.1 kg; isometric from neutral, seated, pelvis
    fixed; medians, secondary transcription): the P50 operator's upright Γ_max is the median per kg
    of the sex's mean mass × his or her mass, e.g. extension 118.1 / 73.4 × 84.6 = 136.1 N·m (man)
    and 88.1 / 55.1 × 66.8 = 106.8 N·m (woman). The extension row keeps the Gymnast Gaussian (peak
    at 89° of flexion), anchored at neutral: S = that / exp(−½ (1.5506 / 1.14543)²). Directions in
    OpenSim signs, checked on the model's own kinematics: +lumbar_bending bends to the right,
    +lumbar_rotation turns the chest to the left."""
    from fatigue_dhm_ros.core.model.human import build_human
    h = build_human(P50[1], P50[0], "male")
    q0 = h.standing_configuration()
    head = h.frame_position(h.standing_configuration({"lumbar_bending": 0.3}), "head") - h.frame_position(q0, "head")
    assert head[1] < -0.1                                    # y is left: the head goes to the right
    grip = (h.frame_position(h.standing_configuration({"lumbar_rotation": 0.3}), "grip_r")
            - h.frame_position(q0, "grip_r"))
    assert grip[0] > 0.03                                    # the right hand comes forward: left rotation
    man, woman = model(), model(*P50F, "female")
    by_hand = {("lumbar_extension", 0): (118.1, 88.1), ("lumbar_extension", 1): (87.3, 56.9),
               ("lumbar_bending", 0): (63.2, 46.2), ("lumbar_bending", 1): (71.3, 49.5),
               ("lumbar_rotation", 0): (47.7, 34.1), ("lumbar_rotation", 1): (49.2, 35.2)}
    for (coord, j), (men, women) in by_hand.items():
        assert gamma_at(man, coord, 0.0)[j] == pytest.approx(men / 73.4 * 84.6, rel=1e-9), (coord, j)
        assert gamma_at(woman, coord, 0.0)[j] == pytest.approx(women / 55.1 * 66.8, rel=1e-9), (coord, j)
    assert gamma_at(man, "lumbar_extension", 0.0)[0] == pytest.approx(136.1, abs=0.05)
    a0 = math.exp(-0.5 * (1.5506 / 1.14543) ** 2)
    assert man.isometric_peak()[IDX("lumbar_extension"), 0] == pytest.approx(118.1 / 73.4 * 84.6 / a0, rel=1e-9)
    # shape kept: 36° of flexion gives exp(-½((1.5506 - 0.6283)/1.14543)²) / a0 ≈ 1.81 × upright
    f36 = math.exp(-0.5 * ((1.5506 - math.radians(36)) / 1.14543) ** 2) / a0
    assert gamma_at(man, "lumbar_extension", -math.radians(36))[0] == pytest.approx(f36 * 136.1, rel=1e-3)
    # the velocity factor is still the Gymnast's Hill curve: concentric flexion at 30°/s
    _, wmax, _, _, _, half = src.GYM["lumbar_flex"]
    k = 0.5 * half / (0.5 - half)
    w = math.radians(30.0)
    v = (1 - w / wmax) / (1 + w / (k * wmax))
    assert gamma_at(man, "lumbar_extension", 0.0, -w)[1] == pytest.approx(87.3 / 73.4 * 84.6 * v, rel=1e-9)
    rows = {(r.coord, r.direction): r for r in src.ROWS}
    for key in by_hand:
        row = rows[key]
        assert not row.estimate
        primary = [c for c in row.checks if c.primary]
        assert sorted(c.sex for c in primary) == ["female", "male"]
        assert all(c.citation == src.PAN_2025_CITATION and c.angle_deg == 0.0 and c.per_kg
                   and c.spread == pytest.approx(0.2 * c.value) for c in primary)
    # the Indian 2021 means and Nordin's range now hold; Chaffin's 20° and 60° values do not
    results = {(r.row.coord, r.row.direction, r.check.citation, r.check.angle_deg): r for r in table.all_results()}
    assert results[("lumbar_extension", 0, src.TRUNK_INDIA_2021_CITATION, 0.0)].passes
    assert results[("lumbar_extension", 1, src.NORDIN_1987_CITATION, 0.0)].passes
    assert not results[("lumbar_extension", 0, src.CHAFFIN_TORSO_EXT_CITATION, -60.0)].passes


def test_shoulder_extension_row_is_danneskiold_samsoe_2009_by_hand():
    """Danneskiold-Samsøe et al. 2009 (20-29 y, isometric; auto-rpg transcription): shoulder
    extension 91.9 N·m (10 men, 73.8 kg) and 43.5 N·m (18 women, 62.8 kg). The P50 operator's
    isometric peak S is that per kg × his or her mass, at the Gymnast extension peak (arm_flex
    2.14675 rad, width 1.83085 rad, unchanged); no longer 1.25 × flexion (Ivey)."""
    man, woman = model(), model(*P50F, "female")
    f = IDX("arm_flex_r")
    s_m, s_f = 91.9 / 73.8 * 84.6, 43.5 / 62.8 * 66.8              # 105.35 and 46.27 N·m
    assert man.isometric_peak()[f, 1] == pytest.approx(s_m, rel=1e-9)
    assert woman.isometric_peak()[f, 1] == pytest.approx(s_f, rel=1e-9)
    assert s_m == pytest.approx(105.35, abs=0.01) and s_f == pytest.approx(46.27, abs=0.01)
    assert gamma_at(man, "arm_flex_r", 2.14675)[1] == pytest.approx(s_m, rel=1e-9)
    # the Gaussian shape by hand: at 0° of flexion exp(-0.5 (2.14675 / 1.83085)^2) of the peak
    assert gamma_at(man, "arm_flex_r", 0.0)[1] == pytest.approx(s_m * math.exp(-0.5 * (2.14675 / 1.83085) ** 2))
    assert gamma_at(woman, "arm_flex_r", 0.0)[1] == pytest.approx(s_f * math.exp(-0.5 * (2.14675 / 1.83085) ** 2))
    # concentric extension (negative velocity) is weaker than isometric
    assert gamma_at(man, "arm_flex_r", 2.14675, -1.0)[1] < s_m
    row = next(r for r in src.ROWS if (r.coord, r.direction) == ("arm_flex", 1))
    assert not row.estimate and "1.46" in row.source and "Ivey" in row.source
    primary = [c for c in row.checks if c.primary]
    assert sorted(c.sex for c in primary) == ["female", "male"]
    assert all(c.spread == pytest.approx(0.2 * c.value) and "stand-in" in c.citation for c in primary)
    assert all(c.angle_deg == pytest.approx(math.degrees(2.14675)) for c in primary)
    assert any(k == "arm_flex (extension)" and "91.9:63.0 = 1.46" in t for k, t in search_log())


TRANSCRIBED = [   # (coord, direction, men N·m, men kg, women N·m, women kg, angle ° (None: row peak), speed)
    ("neck_flexion", 0, 30.0, 77.0, 15.0, 65.0, 0.0, 0.0), ("neck_flexion", 1, 52.0, 77.0, 21.0, 65.0, 0.0, 0.0),
    ("neck_bending", 0, 36.0, 77.0, 16.0, 65.0, 0.0, 0.0), ("neck_bending", 1, 36.0, 77.0, 16.0, 65.0, 0.0, 0.0),
    ("neck_rotation", 0, 15.0, 77.0, 6.0, 65.0, 0.0, 0.0), ("neck_rotation", 1, 15.0, 77.0, 6.0, 65.0, 0.0, 0.0),
    ("arm_flex", 0, 63.0, 73.8, 30.0, 62.8, None, 0.0),
    ("arm_add", 0, 89.6, 73.8, 42.0, 62.8, None, 0.0), ("arm_add", 1, 60.2, 73.8, 30.9, 62.8, None, 0.0),
    ("arm_rot", 0, 59.4, 73.8, 26.3, 62.8, None, 0.0), ("arm_rot", 1, 35.9, 73.8, 19.4, 62.8, None, 0.0),
    ("elbow_flex", 0, 70.3, 73.8, 36.2, 62.8, 60.0, 0.0), ("elbow_flex", 1, 53.2, 73.8, 28.2, 62.8, 60.0, 0.0),
    ("pro_sup", 0, 9.2, 84.0, 5.7, 66.0, None, 0.0), ("pro_sup", 1, 7.8, 84.0, 4.4, 66.0, None, 0.0),
    ("wrist_flex", 0, 23.9, 73.8, 14.3, 62.8, None, 0.0), ("wrist_flex", 1, 13.1, 73.8, 6.9, 62.8, None, 0.0),
    ("wrist_dev", 0, 26.5, 74.3, 20.0, 59.1, None, 90.0), ("wrist_dev", 1, 14.9, 74.3, 8.5, 59.1, None, 90.0),
    ("knee_angle", 0, 132.0, 73.8, 88.6, 62.8, None, 0.0), ("knee_angle", 1, 242.0, 73.8, 160.0, 62.8, 65.0, 0.0),
    ("ankle_angle", 0, 40.2, 73.8, 25.4, 62.8, None, 0.0), ("ankle_angle", 1, 142.0, 73.8, 94.6, 62.8, None, 0.0),
    ("subtalar_angle", 0, 37.0, 77.1, 30.0, 77.1, None, 30.0),
    ("subtalar_angle", 1, 33.4, 77.1, 22.3, 77.1, None, 30.0),
]


@pytest.mark.parametrize("coord,j,men,kg_m,women,kg_f,angle,speed", TRANSCRIBED,
                         ids=[f"{t[0]}-{t[1]}" for t in TRANSCRIBED])
def test_transcription_cross_checks_exist_with_their_numbers(coord, j, men, kg_m, women, kg_f, angle, speed):
    """The auto-rpg transcription's DS2009 (shoulder, elbow at 60°, wrist, knee extension at 65°,
    ankle), Axelsson 2018, Peleg 2025 (90°/s), Vasavada 2001 (C7-T1) and da Fonseca 2025 (30°/s)
    values, per kg of each cohort's mass, ±20 % stand-in, one cross-check per sex, never primary;
    evaluated by hand against the P50 operator's Γ_max at the stated angle (or the row's peak)."""
    row = next(r for r in src.ROWS if (r.coord, r.direction) == (coord, j))
    checks = [c for c in row.checks if "auto-rpg" in c.citation or
              (c.citation == src.DS2009_CITATION and not c.primary)]
    assert [c.sex for c in checks] == ["male", "female"]
    for c, v, kg, (mass, stature) in zip(checks, (men, women), (kg_m, kg_f), (P50, P50F)):
        assert not c.primary and c.per_kg and c.speed_deg_s == speed
        assert c.value == pytest.approx(v / kg) and c.spread == pytest.approx(0.2 * v / kg)
        a = src.row_peak_deg(row, c.sex) if angle is None else angle
        assert c.angle_deg == pytest.approx(a)
        assert ("not in the transcription" in c.condition) == (angle is None)
        res = table.evaluate_check(row, c)
        m = model(mass, stature, c.sex)
        w = math.radians(speed) * (1 if j == 0 else -1)
        assert res.model == pytest.approx(gamma_at(m, f"{coord}_r" if f"{coord}_r" in names.COORDINATES else coord,
                                                   math.radians(a), w)[j], rel=1e-9)
        assert res.centre == pytest.approx(v / kg * mass) and res.passes == (abs(res.model - res.centre)
                                                                              <= 0.2 * v / kg * mass + 1e-9)


def test_row_peak_angles_of_the_unnamed_angle_checks():
    """The 'row's peak' used where the transcription names no angle, by hand: Gaussian θ0, Anderson
    C3, the largest table entry, 0 for a flat row."""
    rows = {(r.coord, r.direction): r for r in src.ROWS}
    assert src.row_peak_deg(rows[("arm_flex", 0)], "male") == 0.0
    assert src.row_peak_deg(rows[("arm_add", 0)], "male") == pytest.approx(-90.0)
    assert src.row_peak_deg(rows[("wrist_flex", 0)], "female") == pytest.approx(40.0)
    assert src.row_peak_deg(rows[("knee_angle", 0)], "male") == pytest.approx(math.degrees(0.522))
    assert src.row_peak_deg(rows[("knee_angle", 0)], "female") == pytest.approx(math.degrees(0.635))
    assert src.row_peak_deg(rows[("ankle_angle", 1)], "male") == pytest.approx(math.degrees(0.408))
    assert src.row_peak_deg(rows[("elbow_flex", 0)], "male") == pytest.approx(90.0)    # arm26 66.3 at 90°
    assert src.row_peak_deg(rows[("subtalar_angle", 0)], "male") == 0.0
    m = model()
    for key in (("knee_angle", 0), ("ankle_angle", 1), ("arm_add", 0)):
        a = math.radians(src.row_peak_deg(rows[key], "male"))
        g = [gamma_at(m, f"{key[0]}_r", a + d)[key[1]] for d in (-0.05, 0.0, 0.05)]
        assert g[1] >= max(g[0], g[2])


def test_the_table_gives_the_p50_woman_of_every_men_only_source():
    """docs/reference/strength-table.md gives the P50 woman's value at the source's condition for every
    row whose primary source tested men only (the issue's "a male and a female P50"), and says
    how the women's row is made; the value is Γ_max of the P50 woman at that condition."""
    doc = table.markdown()
    woman = table.p50_model("female")
    men_only = [r for r in src.ROWS if any(c.primary for c in r.checks)
                and not any(c.primary and c.sex == "female" for c in r.checks)]
    assert {r.coord for r in men_only} >= {"neck_flexion", "pro_sup", "wrist_dev", "subtalar_angle"}
    for r in men_only:
        for c in (c for c in r.checks if c.primary and c.subject is None):
            v = table.measured_torque(woman, r.coord, r.direction, c)
            line = (f"| {r.coord} | {src.DIRECTION_NAMES[r.coord][r.direction]} | {c.condition} | ♀ | {v:.1f} | "
                    f"– (men only) | – | no female source: {r.scaling} |")
            assert line in doc, line
