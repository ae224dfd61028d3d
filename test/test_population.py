"""Operator sampling (core/model/population.py) against the ANSUR II numbers it cites."""
import json
import math

import numpy as np
import pytest

from fatigue_dhm_ros.core.config.params import ParameterError
from fatigue_dhm_ros.core.model import names
from fatigue_dhm_ros.core.model.anthropometry import MASS_RANGE_KG, STATURE_RANGE_M
from fatigue_dhm_ros.core.model.between_subject import ENDURANCE_CV_OF, ENDURANCE_TIMES, HARBO_GROUPS, STRENGTH_CV_OF
from fatigue_dhm_ros.core.model.fatigue import DEFAULT_GROUPS, endurance_time
from fatigue_dhm_ros.core.model.population import ANSUR_II, ENDURANCE_CV, STRENGTH_CV, apply_operator, presets, sample

N = 10_000


@pytest.fixture(scope="module", params=["male", "female"])
def drawn(request):
    ops, resampled = sample(N, request.param, seed=7)
    return request.param, ops, resampled


def test_sample_reproduces_ansur_statistics(drawn):
    """Means, SDs and r(stature, log mass) of the cited table within 4 standard errors."""
    sex, ops, _ = drawn
    ref = ANSUR_II[sex]
    s = np.array([o.stature for o in ops]) * 1000.0
    m = np.array([o.mass for o in ops])
    mu_s, sd_s = ref["stature_mm"]
    mu_m, sd_m = ref["mass_kg"]
    assert all(o.sex == sex for o in ops)
    assert abs(s.mean() - mu_s) < 4 * sd_s / math.sqrt(N)
    assert abs(s.std() - sd_s) < 4 * sd_s / math.sqrt(2 * N)
    assert abs(m.mean() - mu_m) < 4 * sd_m / math.sqrt(N)
    # SE of the SD of a skewed (log-normal) variable is larger than σ/√(2n): allow 3 %
    assert abs(m.std() - sd_m) < 0.03 * sd_m
    r = np.corrcoef(s, np.log(m))[0, 1]
    assert abs(r - ref["r_log"]) < 4 * (1 - ref["r_log"] ** 2) / math.sqrt(N)


def test_every_operator_is_a_valid_human(drawn):
    _, ops, resampled = drawn
    assert all(STATURE_RANGE_M[0] <= o.stature <= STATURE_RANGE_M[1] for o in ops)
    assert all(MASS_RANGE_KG[0] <= o.mass <= MASS_RANGE_KG[1] for o in ops)
    assert resampled == sum(o.resampled for o in ops)
    assert resampled < N * 1e-3          # the range is wide: (almost) no draw falls outside


def _check_spread(values, cv):
    v = np.array(values)
    assert abs(v.mean() - 1.0) < 4 * cv / math.sqrt(N)
    assert abs(v.std() / v.mean() - cv) < 0.05 * cv


def test_between_subject_factors_have_the_cited_spread(drawn):
    sex, ops, _ = drawn
    _check_spread([o.strength_scale for o in ops], STRENGTH_CV)
    _check_spread([o.endurance_scale for o in ops], ENDURANCE_CV)
    for (coord, s), cv in STRENGTH_CV_OF.items():
        if s == sex:
            _check_spread([o.strength_factor(f"{coord}_r") for o in ops], cv)
            assert all(o.strength_factor(f"{coord}_l") == o.strength_factor(f"{coord}_r") for o in ops[:10])
    for (group, s), cv in ENDURANCE_CV_OF.items():
        if s == sex:
            _check_spread([o.endurance_factor(group) for o in ops], cv)
    # groups without a source of their own: the overall factors
    assert all(o.strength_factor("lumbar_rotation") == o.strength_scale for o in ops[:10])
    assert all(o.endurance_factor("shoulder") == o.endurance_scale for o in ops[:10])


def test_group_cvs_are_the_sources_numbers():
    """Harbo 2012 RSD / mean by hand (Tables 1-4), and the endurance-time SDs over means."""
    assert STRENGTH_CV_OF[("elbow_flex", "male")] == pytest.approx((12.3 / 50.9 + 8.92 / 46.7) / 2)
    assert STRENGTH_CV_OF[("knee_angle", "female")] == pytest.approx((10.3 / 59.3 + 30.1 / 166.6) / 2)
    assert ENDURANCE_CV_OF[("knee", "male")] == pytest.approx(51.0 / 180.0)
    assert ENDURANCE_CV_OF[("elbow", "female")] == pytest.approx(391.0 / 864.0)
    assert ENDURANCE_CV == pytest.approx(np.mean([sd / m for m, sd in ENDURANCE_TIMES.values()]), abs=5e-4)
    assert {g for g, _ in ENDURANCE_TIMES} <= set(DEFAULT_GROUPS)


def test_harbo_groups_are_the_strength_tables_rows():
    """Each coordinate given a Harbo CV is built from those Harbo tests in the strength table."""
    from fatigue_dhm_ros.core.model.strength_sources import ROWS

    harbo_rows = {(r.coord, r.direction): r.peak[1] for r in ROWS if r.peak[0] == "harbo"}
    assert {c for c, _ in harbo_rows} == set(HARBO_GROUPS)
    for coord, keys in HARBO_GROUPS.items():
        assert (harbo_rows[(coord, 0)], harbo_rows[(coord, 1)]) == keys


def test_one_cv_for_all_without_group_cvs():
    ops, _ = sample(50, "male", seed=7, group_cvs=False)
    with_groups, _ = sample(50, "male", seed=7)
    assert all(not o.strength_scale_of and not o.endurance_scale_of for o in ops)
    assert [o.strength_scale for o in ops] == [o.strength_scale for o in with_groups]   # same draws


def test_same_seed_same_sample_and_prefix_stable():
    a, _ = sample(20, "both", seed=3)
    b, _ = sample(20, "both", seed=3)
    c, _ = sample(5, "both", seed=3)
    d, _ = sample(20, "both", seed=4)
    assert a == b
    assert a[:5] == c
    assert a != d
    assert {o.sex for o in a} == {"male", "female"}


@pytest.mark.parametrize("n", [1, 2, 7, 8, 25])
def test_both_sexes_balanced(n):
    """Issue 23.13: --sex both --n 8 drew 7 men and 1 woman (a coin toss per operator). Now
    balanced at every seed, the extra operator of an odd n a man, each operator the same person
    as in its sex's own sample."""
    for seed in range(6):
        ops, _ = sample(n, "both", seed=seed)
        men = [o for o in ops if o.sex == "male"]
        assert len(men) == (n + 1) // 2 and len(ops) - len(men) == n // 2
        own = {s: sample(n, s, seed=seed)[0] for s in ("male", "female")}
        assert all(o == own[o.sex][i] for i, o in enumerate(ops))


def test_population_cli_says_how_both_samples(capsys):
    from fatigue_dhm_ros import cli
    assert cli.main(["population", "--sex", "both", "--n", "8", "--seed", "0"]) == 0
    assert "8 operators (4 men, 4 women; --sex both)" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        cli.main(["population", "--help"])
    help_text = " ".join(capsys.readouterr().out.split())
    assert "balanced, the sexes alternate" in help_text and "odd --n has one man more" in help_text


def test_endurance_factor_scales_every_endurance_time():
    """F and R divided by e multiply the closed-form endurance time by e (REFERENCES.md §1),
    each 3CC group by its own factor; Γ_max of each coordinate by its strength factor."""
    op = sample(1, "male", seed=11)[0][0]
    flat = apply_operator({"human.stature": 1.7, "strength.scale_of.elbow_flex_r": 0.5}, op)
    for g, (F, R, _r) in DEFAULT_GROUPS.items():
        F2, R2 = flat[f"fatigue.groups.{g}.F"], flat[f"fatigue.groups.{g}.R"]
        for tl in (0.3, 0.7):
            assert endurance_time(F2, R2, tl) == pytest.approx(op.endurance_factor(g) * endurance_time(F, R, tl),
                                                                rel=1e-12)
    assert op.endurance_factor("knee") != op.endurance_factor("shoulder")
    assert flat["human.stature"] == op.stature and flat["strength.scale"] == 1.0
    for c in names.COORDINATES:
        base = 0.5 if c == "elbow_flex_r" else 1.0
        assert flat[f"strength.scale_of.{c}"] == pytest.approx(base * op.strength_factor(c), rel=1e-12)


def test_presets_and_bad_inputs():
    assert [o.id for o in presets()] == ["male-p5", "male-p50", "male-p95", "female-p5", "female-p50",
                                         "female-p95"]
    with pytest.raises(ParameterError, match="preset"):
        presets(["male-p99"])
    with pytest.raises(ParameterError, match=">= 1"):
        sample(0)
    with pytest.raises(ParameterError, match="sex"):
        sample(3, "other")


def test_population_cli_json(capsys):
    from fatigue_dhm_ros.cli import main

    assert main(["population", "--sex", "female", "--n", "3", "--seed", "2", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    ops = out["operators"]
    assert len(ops) == 3 and all(o["sex"] == "female" for o in ops)
    assert {"sex", "stature", "mass", "strength_scale", "endurance_scale"} <= set(ops[0])
    assert ops == [o.as_dict() for o in sample(3, "female", 2)[0]]
    assert main(["population", "--n", "0"]) == 2
