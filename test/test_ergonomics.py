"""RULA, REBA and EN 1005-4: published tables, every band edge, the flags, the mapping from
the model's coordinates, a whole run and the ``fatigue-dhm ergonomics`` command.

Independent numbers: the tables' cells as printed on the RULA and REBA employee assessment
worksheets (scribd.com/document/36693774, scribd.com/document/731952909), the statements of
McAtamney & Corlett 1993 (Applied Ergonomics 24:91-99, p. 95: "for a grand score of 1 or 2,
the working posture would have scored 2 or less for both body segment groups A and B, and the
scores for muscle use and force would be 0"; p. 94: the force bands), the REBA example of
Hignett & McAtamney 2000 as two open implementations transcribed it, the last step of the REBA example
"Filing medical notes" of a REBA handbook chapter (2006, Figure 42.5), a published RULA case study
(and where it departs from the paper), worked RULA and REBA examples of theses and Spanish teaching
material with their pages (and where one departs from the method's knee rule), REBA Table C as printed by
INSHT (2015, p. 35), and hand geometry for the mapping (a coordinate rotates
a segment by its own angle about an anatomical axis). What was searched for the papers' own
worked examples: docs/guide/ergonomics.md, "Published worked examples".
"""

import json
import math

import numpy as np
import pytest

from fatigue_dhm_ros.core.analysis.ergonomics import assess, en1005, iso11226, reba, rula
from fatigue_dhm_ros.core.analysis.ergonomics import tables as tb
from fatigue_dhm_ros.core.analysis.ergonomics.mapping import KEYS, body_angles, posture_coordinates
from fatigue_dhm_ros.core.analysis.ergonomics.settings import ErgonomicsSettings
from fatigue_dhm_ros.core.config.params import ParameterError
from fatigue_dhm_ros.core.model import names

CFG = ErgonomicsSettings()
EPS = 1e-6


def neutral(**kw):
    """Body angles of an upright, balanced posture with the elbows at 80° (every part scores 1)."""
    a = {k: np.array([0.0]) for k in KEYS}
    a["foot_share_min"] = np.array([0.5])
    for s in names.SIDES:
        a[f"elbow_flexion_{s}"] = np.array([80.0])
        a[f"hand_past_midline_m_{s}"] = np.array([-0.15])
    for k, v in kw.items():
        a[k] = np.atleast_1d(np.asarray(v, dtype=float))
    return a


def rula_of(a, load=0.0, static=False, repeated=False, cfg=CFG, side="r"):
    return {k: int(v[0]) for k, v in rula.score(a, side, cfg, np.array([load]), static, repeated).items()}


def reba_of(a, load=0.0, static=False, repeated=False, cfg=CFG, side="r"):
    return {k: int(v[0]) for k, v in reba.score(a, side, cfg, np.array([load]), static, repeated).items()}


# --------------------------------------------------------------------------- tables

def test_table_corners_and_shapes():
    assert tb.RULA_TABLE_A.shape == (6, 3, 4, 2) and tb.RULA_TABLE_A[0, 0, 0, 0] == 1
    assert tb.RULA_TABLE_A[5, 2, 3, 1] == 9 and tb.RULA_TABLE_A[0, 0, 3, 1] == 3 and tb.RULA_TABLE_A[5, 0, 0, 0] == 7
    assert tb.RULA_TABLE_B.shape == (6, 6, 2) and tb.RULA_TABLE_B[0, 0, 0] == 1 and tb.RULA_TABLE_B[5, 5, 1] == 9
    assert tb.RULA_TABLE_B[0, 0, 1] == 3 and tb.RULA_TABLE_B[5, 0, 0] == 8
    assert tb.RULA_TABLE_C.shape == (8, 7) and tb.RULA_TABLE_C[0, 0] == 1 and tb.RULA_TABLE_C[7, 6] == 7
    assert tb.RULA_TABLE_C[0, 6] == 5 and tb.RULA_TABLE_C[7, 0] == 5
    assert tb.REBA_TABLE_A.shape == (3, 5, 4) and tb.REBA_TABLE_A[0, 0, 0] == 1 and tb.REBA_TABLE_A[2, 4, 3] == 9
    assert tb.REBA_TABLE_A[0, 4, 0] == 4 and tb.REBA_TABLE_A[2, 0, 0] == 3
    assert tb.REBA_TABLE_B.shape == (6, 2, 3) and tb.REBA_TABLE_B[0, 0, 0] == 1 and tb.REBA_TABLE_B[5, 1, 2] == 9
    assert tb.REBA_TABLE_C.shape == (12, 12) and tb.REBA_TABLE_C[0, 0] == 1 and tb.REBA_TABLE_C[11, 11] == 12
    assert tb.REBA_TABLE_C[0, 11] == 7 and tb.REBA_TABLE_C[11, 0] == 12


def test_worksheet_rows():
    # rows read off the worksheets (independent print of the same tables)
    assert tb.RULA_TABLE_A[0, 0].ravel().tolist() == [1, 2, 2, 2, 2, 3, 3, 3]          # UA 1, LA 1
    assert tb.RULA_TABLE_B[1].ravel().tolist() == [2, 3, 2, 3, 4, 5, 5, 5, 6, 7, 7, 7]   # neck 2
    assert tb.REBA_TABLE_A[:, 1].ravel().tolist() == [2, 3, 4, 5, 3, 4, 5, 6, 4, 5, 6, 7]  # trunk 2
    assert tb.REBA_TABLE_B[3].ravel().tolist() == [4, 5, 5, 5, 6, 7]                      # upper arm 4
    assert tb.REBA_TABLE_C[5].tolist() == [6, 6, 6, 7, 8, 8, 9, 9, 10, 10, 10, 10]


def test_rula_tables_b_and_c_as_reprinted_in_two_theses():
    # Independent full prints read as text: RULA Table B in an Indonesian thesis, p. 36, "Tabel 2.2
    # Skor B ... Sumber: Stanton, 2005" (text-id.123dok.com/document/7qvlnd5dy-faktor-pekerjaan-
    # faktor-resiko-nyeri-punggung-bawah.html), and Table C in another, p. lxxx, "Tabel 4.14
    # Penentuan skor grup C RULA" (text-id.123dok.com/document/nzw0r4ngy-fase-gerakan-5-penilaian-
    # postur-kerja-dengan-metode-rula.html), row by row as printed (neck 1..6, trunk 1..6 x legs 1..2;
    # score C 1..8+, score D 1..7+).
    table_b = [[1, 3, 2, 3, 3, 4, 5, 5, 6, 6, 7, 7], [2, 3, 2, 3, 4, 5, 5, 5, 6, 7, 7, 7],
               [3, 3, 3, 4, 4, 5, 5, 6, 6, 7, 7, 7], [5, 5, 5, 6, 6, 7, 7, 7, 7, 7, 8, 8],
               [7, 7, 7, 7, 7, 8, 8, 8, 8, 8, 8, 8], [8, 8, 8, 8, 8, 8, 8, 9, 9, 9, 9, 9]]
    table_c = [[1, 2, 3, 3, 4, 5, 5], [2, 2, 3, 4, 4, 5, 5], [3, 3, 3, 4, 4, 5, 6], [3, 3, 3, 4, 5, 6, 6],
               [4, 4, 4, 5, 6, 7, 7], [4, 4, 5, 6, 6, 7, 7], [5, 5, 6, 6, 7, 7, 7], [5, 5, 6, 7, 7, 7, 7]]
    assert tb.RULA_TABLE_B.reshape(6, 12).tolist() == table_b
    assert tb.RULA_TABLE_C.tolist() == table_c


def test_reba_table_c_and_activity_as_printed_by_insht_2015():
    # INSHT (Instituto Nacional de Seguridad e Higiene en el Trabajo, Villar Fernández MF), "Posturas de
    # trabajo: evaluación del riesgo", Madrid, December 2015, NIPO 272-15-058-7, p. 35 (per-page copy at
    # yumpu.com/es/document/view/55311115/posturas-de-trabajo/35): "Tabla 6 Cálculo de la puntuación C",
    # score A 1..12 (rows) by score B 1..12, and "Tabla 7": +1 each for one or more body parts static
    # ("más de 1 min"), small-range actions repeated "más de 4 veces/min", rapid large-range changes.
    table_c = [[1, 1, 1, 2, 3, 3, 4, 5, 6, 7, 7, 7], [1, 2, 2, 3, 4, 4, 5, 6, 6, 7, 7, 8],
               [2, 3, 3, 3, 4, 5, 6, 7, 7, 8, 8, 8], [3, 4, 4, 4, 5, 6, 7, 8, 8, 9, 9, 9],
               [4, 4, 4, 5, 6, 7, 8, 8, 9, 9, 9, 9], [6, 6, 6, 7, 8, 8, 9, 9, 10, 10, 10, 10],
               [7, 7, 7, 8, 9, 9, 9, 10, 10, 11, 11, 11], [8, 8, 8, 9, 10, 10, 10, 10, 10, 11, 11, 11],
               [9, 9, 9, 10, 10, 10, 11, 11, 11, 12, 12, 12], [10, 10, 10, 11, 11, 11, 11, 12, 12, 12, 12, 12],
               [11, 11, 11, 11, 12, 12, 12, 12, 12, 12, 12, 12], [12] * 12]
    assert tb.REBA_TABLE_C.tolist() == table_c
    a = neutral()
    assert [reba_of(a, static=True)["activity"], reba_of(a, repeated=True)["activity"],
            reba_of(a, cfg=ErgonomicsSettings(rapid_changes=True))["activity"]] == [1, 1, 1]


@pytest.mark.parametrize("table", [tb.RULA_TABLE_A, tb.RULA_TABLE_B, tb.RULA_TABLE_C,
                                   tb.REBA_TABLE_A, tb.REBA_TABLE_B, tb.REBA_TABLE_C])
def test_tables_never_decrease_along_any_axis(table):
    for axis in range(table.ndim):
        assert (np.diff(table, axis=axis) >= 0).all()


def test_rula_grand_score_1_or_2_only_when_both_groups_score_2_or_less():
    # McAtamney & Corlett 1993, p. 95
    for c in range(1, 9):
        for d in range(1, 8):
            if tb.RULA_TABLE_C[c - 1, d - 1] <= 2:
                assert c <= 2 and d <= 2


def test_action_levels():
    assert [int(rula.action_level(s)) for s in range(1, 8)] == [1, 1, 2, 2, 3, 3, 4]
    assert [int(reba.action_level(s)) for s in (1, 2, 3, 4, 7, 8, 10, 11, 15)] == [0, 1, 1, 2, 2, 3, 3, 4, 4]
    assert reba.risk(4) == "very high" and reba.risk(0) == "negligible"


# --------------------------------------------------------------------------- band edges

@pytest.mark.parametrize("flexion,expected", [
    (-20 - EPS, 2), (-20, 2), (-20 + EPS, 1), (0, 1), (20 - EPS, 1), (20, 2),
    (45 - EPS, 2), (45, 3), (90 - EPS, 3), (90, 4), (170, 4)])
def test_upper_arm_bands(flexion, expected):
    a = neutral(upper_arm_flexion_r=flexion)
    assert rula_of(a)["upper_arm"] == expected and reba_of(a)["upper_arm"] == expected


@pytest.mark.parametrize("elbow,expected", [(0, 2), (60, 2), (60 + EPS, 1), (100 - EPS, 1), (100, 2), (140, 2)])
def test_lower_arm_bands(elbow, expected):
    a = neutral(elbow_flexion_r=elbow)
    assert rula_of(a)["lower_arm"] == expected and reba_of(a)["lower_arm"] == expected


@pytest.mark.parametrize("wrist,rula_score,reba_score", [
    (0, 1, 1), (5 - EPS, 1, 1), (5, 2, 1), (-5, 2, 1), (15 - EPS, 2, 1), (15, 3, 2), (-40, 3, 2)])
def test_wrist_bands(wrist, rula_score, reba_score):
    a = neutral(wrist_flexion_r=wrist)
    assert rula_of(a)["wrist"] == rula_score and reba_of(a)["wrist"] == reba_score


@pytest.mark.parametrize("neck,rula_score,reba_score", [
    (-5 - EPS, 4, 2), (-5, 4, 2), (-5 + EPS, 1, 1), (10 - EPS, 1, 1), (10, 2, 1), (20 - EPS, 2, 1), (20, 3, 2)])
def test_neck_bands(neck, rula_score, reba_score):
    a = neutral(neck_flexion=neck)
    assert rula_of(a)["neck"] == rula_score and reba_of(a)["neck"] == reba_score


@pytest.mark.parametrize("trunk,rula_score,reba_score", [
    (0, 1, 1), (5 - EPS, 1, 1), (5, 2, 2), (20 - EPS, 2, 2), (20, 3, 3), (60 - EPS, 3, 3), (60, 4, 4),
    (-5, 2, 2), (-20 + EPS, 2, 2), (-20, 2, 3), (-30, 2, 3)])
def test_trunk_bands(trunk, rula_score, reba_score):
    a = neutral(trunk_flexion=trunk)
    assert rula_of(a)["trunk"] == rula_score and reba_of(a)["trunk"] == reba_score


@pytest.mark.parametrize("knee,expected", [(0, 1), (30 - EPS, 1), (30, 2), (60 - EPS, 2), (60, 3), (100, 3)])
def test_reba_knee_bands(knee, expected):
    assert reba_of(neutral(knee_flexion=knee))["legs"] == expected


@pytest.mark.parametrize("share,rula_legs,reba_legs", [(0.5, 1, 1), (0.3, 1, 1), (0.3 - EPS, 2, 1),
                                                       (0.1, 2, 1), (0.1 - EPS, 2, 2), (0.0, 2, 2)])
def test_leg_support(share, rula_legs, reba_legs):
    a = neutral(foot_share_min=share)
    assert rula_of(a)["legs"] == rula_legs and reba_of(a)["legs"] == reba_legs


@pytest.mark.parametrize("kg,held,expected", [(0, False, 0), (2 - EPS, True, 0), (2, False, 1), (2, True, 2),
                                              (10 - EPS, False, 1), (10, False, 2), (10, True, 3)])
def test_rula_force_bands(kg, held, expected):
    assert int(rula.force_score(kg, held, False)) == expected
    assert int(rula.force_score(kg, held, True)) == 3


@pytest.mark.parametrize("kg,expected", [(0, 0), (5 - EPS, 0), (5, 1), (10 - EPS, 1), (10, 2), (30, 2)])
def test_reba_load_bands(kg, expected):
    assert int(reba.load_score(kg, False)) == expected and int(reba.load_score(kg, True)) == expected + 1


# --------------------------------------------------------------------------- flags

def test_rula_flags_add_one_each():
    base = rula_of(neutral())
    assert all(base[p] == 1 for p in rula.PARTS) and base["final"] == 1
    assert rula_of(neutral(shoulder_raise_r=10))["upper_arm"] == 2
    assert rula_of(neutral(shoulder_raise_r=10 - EPS))["upper_arm"] == 1
    assert rula_of(neutral(shoulder_raise_r=-30))["upper_arm"] == 1          # depressed, not raised
    assert rula_of(neutral(upper_arm_abduction_r=20))["upper_arm"] == 2
    assert rula_of(neutral(upper_arm_abduction_r=20 - EPS))["upper_arm"] == 1
    assert rula_of(neutral(upper_arm_abduction_r=25, shoulder_raise_r=15, upper_arm_flexion_r=100))["upper_arm"] == 6
    supported = ErgonomicsSettings(arm_supported=True)
    assert rula_of(neutral(upper_arm_flexion_r=50), cfg=supported)["upper_arm"] == 2
    assert rula_of(neutral(), cfg=supported)["upper_arm"] == 1                # never below 1
    assert rula_of(neutral(hand_past_midline_m_r=0.01))["lower_arm"] == 2
    assert rula_of(neutral(hand_out_of_shoulder_m_r=0.10))["lower_arm"] == 2
    assert rula_of(neutral(hand_out_of_shoulder_m_r=0.10 - EPS))["lower_arm"] == 1
    both = neutral(hand_past_midline_m_r=0.01, hand_out_of_shoulder_m_r=0.2, elbow_flexion_r=0)
    assert rula_of(both)["lower_arm"] == 3
    assert rula_of(neutral(wrist_deviation_r=-10))["wrist"] == 2
    assert rula_of(neutral(wrist_deviation_r=10 - EPS))["wrist"] == 1
    assert rula_of(neutral(wrist_twist_r=60))["wrist_twist"] == 2
    assert rula_of(neutral(wrist_twist_r=-60 + EPS))["wrist_twist"] == 1
    assert rula_of(neutral(neck_twist=10, neck_side_bend=-10))["neck"] == 3
    assert rula_of(neutral(trunk_twist=-10, trunk_side_bend=10))["trunk"] == 3
    assert rula_of(neutral(trunk_twist=10 - EPS))["trunk"] == 1


def test_reba_flags_one_for_twist_or_side_bend():
    # Hignett & McAtamney 2000: "+1 if twisting or side flexed" (one point, so Table A's neck 1-3, trunk 1-5)
    assert reba_of(neutral(neck_twist=10, neck_side_bend=10))["neck"] == 2
    assert reba_of(neutral(trunk_twist=10, trunk_side_bend=10, trunk_flexion=70))["trunk"] == 5
    assert reba_of(neutral(upper_arm_rotation_r=45))["upper_arm"] == 2
    assert reba_of(neutral(upper_arm_rotation_r=45, upper_arm_abduction_r=30))["upper_arm"] == 2
    assert reba_of(neutral(upper_arm_rotation_r=45, shoulder_raise_r=12))["upper_arm"] == 3
    assert reba_of(neutral(wrist_deviation_r=12, wrist_twist_r=70))["wrist"] == 2
    assert reba_of(neutral(wrist_flexion_r=20, wrist_twist_r=70))["wrist"] == 3


def test_activity_coupling_muscle_use():
    a = neutral()
    assert rula_of(a, static=True)["muscle_use"] == 1 and rula_of(a, repeated=True, static=True)["muscle_use"] == 1
    assert rula_of(a, static=True)["final"] == 2   # score C 2, score D 2 -> Table C 2
    b = reba_of(a, static=True, repeated=True, cfg=ErgonomicsSettings(rapid_changes=True, coupling="poor"))
    assert b["activity"] == 3 and b["coupling"] == 2
    assert b["score_b"] == 1 + 2 and b["table_c"] == tb.REBA_TABLE_C[0, 2] and b["final"] == b["table_c"] + 3


def test_worked_example_trunk_twisted_and_bent():
    # trunk 20-60° flexed (3) + twist + side-bend = 5, standing on both legs (1), neck 0-10° (1):
    # Table B = 6 (case study "posture B", th4.ilovetranslation.com/quGn8IdUhfL=d; Table B row neck 1, trunk 5)
    r = rula_of(neutral(trunk_flexion=35, trunk_twist=15, trunk_side_bend=12, neck_flexion=5))
    assert (r["trunk"], r["legs"], r["neck"], r["posture_b"]) == (5, 1, 1, 6)
    # with a static posture (+1) and no load: score D 7 -> grand score row C
    r = rula_of(neutral(trunk_flexion=35, trunk_twist=15, trunk_side_bend=12, neck_flexion=5), static=True)
    assert r["score_d"] == 7 and r["final"] == tb.RULA_TABLE_C[r["score_c"] - 1, 6]


def test_worked_example_overhead_reach_with_load():
    # A hand calculation on the RULA worksheet: upper arm 100° flexed, abducted 25° (4 + 1 = 5),
    # elbow 40° (2), wrist 20° extended (3), mid twist (1): Table A = 6 (row UA 5, LA 2, W3, WT1);
    # neck 25° (3), trunk upright (1), legs balanced (1): Table B = 3; 5 kg held statically:
    # force 2, muscle 1 -> C = 9 (8+ row), D = 6 -> grand score 7, action level 4.
    r = rula_of(neutral(upper_arm_flexion_r=100, upper_arm_abduction_r=25, elbow_flexion_r=40, wrist_flexion_r=-20,
                  neck_flexion=25), load=5.0, static=True)
    assert (r["upper_arm"], r["lower_arm"], r["wrist"], r["wrist_twist"]) == (5, 2, 3, 1)
    assert (r["posture_a"], r["posture_b"], r["force"], r["muscle_use"]) == (6, 3, 2, 1)
    assert (r["score_c"], r["score_d"], r["final"], r["action_level"]) == (9, 6, 7, 4)
    # REBA of the same posture: neck 2, trunk 1, legs 1 -> A 1 + load 1 = 2; upper arm 4 + 1 = 5,
    # lower arm 2, wrist 2 -> B 8 + coupling 0; Table C[2, 8] = 6; static +1 -> 7, medium risk.
    b = reba_of(neutral(upper_arm_flexion_r=100, upper_arm_abduction_r=25, elbow_flexion_r=40, wrist_flexion_r=-20,
                  neck_flexion=25), load=5.0, static=True)
    assert (b["neck"], b["trunk"], b["legs"], b["posture_a"], b["load"], b["score_a"]) == (2, 1, 1, 1, 1, 2)
    assert (b["upper_arm"], b["lower_arm"], b["wrist"], b["posture_b"], b["score_b"]) == (5, 2, 2, 8, 8)
    assert (b["table_c"], b["final"], b["action_level"]) == (6, 7, 2)



def test_reba_example_of_hignett_and_mcatamney_2000():
    # The worked example of Hignett & McAtamney 2000 (Applied Ergonomics 31:201-205) as transcribed
    # in an open implementation's test ("Hignett & McAtamney 2000 example: A=8, B=5, C=10,
    # activity=1, final=11"; its inputs: trunk 70° flexed and twisted, neck 30° flexed, both legs
    # bearing with the knees 70° flexed, upper arm 70°, elbow 30°, wrist neutral, no load, fair
    # coupling, a static posture; the open implementation names it its "published physiotherapist
    # example"). The page of the paper was not readable here (docs/guide/ergonomics.md, "Published worked
    # examples"): the scores below are reproduced from the angles, through the project's bands and
    # tables, not looked up. The same end (Table C 10 + activity 1 = 11, action level 4) is printed
    # for the chapter example of the next test, there with the activity point for rapid changes.
    a = neutral(trunk_flexion=70, trunk_twist=15, neck_flexion=30, knee_flexion=70,
                upper_arm_flexion_r=70, elbow_flexion_r=30)
    b = reba_of(a, static=True, cfg=ErgonomicsSettings(coupling="fair"))
    assert (b["trunk"], b["neck"], b["legs"], b["posture_a"], b["load"], b["score_a"]) == (5, 2, 3, 8, 0, 8)
    assert (b["upper_arm"], b["lower_arm"], b["wrist"], b["posture_b"], b["coupling"], b["score_b"]) == \
        (3, 2, 1, 4, 1, 5)
    assert (b["table_c"], b["activity"], b["final"], b["action_level"]) == (10, 1, 11, 4)
    assert reba.risk(b["action_level"]) == "very high"


def test_reba_chapter_example_filing_medical_notes_final_step():
    # The REBA chapter (ch. 42) of "Fundamentals and Assessment Tools for Occupational Ergonomics"
    # (2006; the chapter's authors are not on the pages read), worked example
    # Figure 42.5 "Filing medical notes", its last lines as read at what-when-how.com/Tutorial/
    # topic-53604/Fundamentals-and-Assessment-Tools-for-Occupational-Ergonomics-827.html: "Activity
    # Score = +1 (rapid large change in posture) / REBA SCORE 11. Action level 4. Very high risk level,
    # action is necessary NOW"; p. 823 of the same transcription: Score A and Score B give Score C in
    # Table C, "the Activity Score is added" and "this gives a final REBA SCORE". So the example's
    # Score C is 10. Its body-part scores are on the score-sheet image, which could not be read: the
    # posture below is the transcribed example of the test above (Table C 10), scored with the
    # chapter's activity reason (rapid large changes) instead of a static posture.
    a = neutral(trunk_flexion=70, trunk_twist=15, neck_flexion=30, knee_flexion=70,
                upper_arm_flexion_r=70, elbow_flexion_r=30)
    b = reba_of(a, cfg=ErgonomicsSettings(coupling="fair", rapid_changes=True))
    assert (b["table_c"], b["activity"], b["final"], b["action_level"]) == (10, 1, 11, 4)
    assert reba.risk(b["action_level"]) == "very high" and reba.action_text(b["action_level"]) == "necessary now"
    # the activity point is the one for rapid changes: without it the same posture scores Table C alone
    still = reba_of(a, cfg=ErgonomicsSettings(coupling="fair"))
    assert (still["activity"], still["final"], still["action_level"]) == (0, 10, 3)


def test_reba_second_transcription_of_the_paper_example_reaches_the_same_scores():
    # A second open implementation transcribes "the original paper worked worksheet: A=8, B=5, C=10,
    # activity=1" (exact-string search, 2026-12-18) with other inputs than the test above: trunk 65°
    # flexed and twisted, neck 25°, unstable legs with the knees 35° flexed, upper arm 70° abducted or
    # rotated and supported, elbow 110°, wrist neutral, no load, fair coupling, rapid large changes.
    # No page either; two transcriptions reaching the same A 8, B 5, C 10 + 1 = 11 from different
    # postures show the scores, not the angles, are what they share with the paper and with the
    # chapter example (Table C 10 + 1 for rapid changes = 11, test above). Through the project's
    # bands: trunk 4 + 1, neck 2, legs 2 + 1 -> A 8; upper arm 3 + 1 - 1, lower arm 2, wrist 1 -> 4 + 1.
    a = neutral(trunk_flexion=65, trunk_twist=15, neck_flexion=25, foot_share_min=0.0, knee_flexion=35,
                upper_arm_flexion_r=70, upper_arm_abduction_r=25, elbow_flexion_r=110)
    b = reba_of(a, cfg=ErgonomicsSettings(coupling="fair", rapid_changes=True, arm_supported=True))
    assert (b["trunk"], b["neck"], b["legs"], b["posture_a"], b["score_a"]) == (5, 2, 3, 8, 8)
    assert (b["upper_arm"], b["lower_arm"], b["wrist"], b["posture_b"], b["score_b"]) == (3, 2, 1, 4, 5)
    assert (b["table_c"], b["activity"], b["final"], b["action_level"]) == (10, 1, 11, 4)


def test_reba_spanish_practical_example_worker_handling_a_load():
    # "Método R.E.B.A. Ejemplos prácticos", Ejemplo 1 "Trabajador manipulando carga"
    # (es.scribd.com/document/587736423/Metodo-REBA-Ejemplos-Reales; its first example, the page is not
    # marked in the stored text): neck flexed 0-20° -> 1; legs bilateral (+1) and flexed 30-60° (+1) -> 2;
    # trunk flexed "about 20°" -> 2; load over 10 kg -> +2; forearms flexed 60-100° -> 1; wrists at
    # about 0° -> 1; arms flexed "about 20°" -> 1, +1 abducted -> 2; Tables A, B and C (printed) give a
    # final score of 4, "medium risk". Its Table A and Table B values, coupling and activity are not in
    # the text: through the tables, A = 3 + 2 = 5, B = 1 (+ coupling 0), Table C 4, as printed. Its
    # knee point is the method's (and not the sand thesis's, next test). The "about 20°" of the trunk
    # and arms are placed in the lower bands by the example: 15° stands in for them; exactly on the
    # 20° edges the project takes the higher bands (trunk 3, upper arm 2 + 1), and the final is 6.
    a = neutral(neck_flexion=10, knee_flexion=45, trunk_flexion=15, upper_arm_flexion_r=15, upper_arm_abduction_r=25,
                elbow_flexion_r=80)
    b = reba_of(a, load=12.0)
    assert (b["neck"], b["legs"], b["trunk"], b["posture_a"], b["load"], b["score_a"]) == (1, 2, 2, 3, 2, 5)
    assert (b["lower_arm"], b["wrist"], b["upper_arm"], b["posture_b"], b["score_b"]) == (1, 1, 2, 1, 1)
    assert (b["table_c"], b["final"], reba.risk(b["action_level"])) == (4, 4, "medium")
    edge = reba_of(neutral(neck_flexion=10, knee_flexion=45, trunk_flexion=20, upper_arm_flexion_r=20,
                           upper_arm_abduction_r=25, elbow_flexion_r=80), load=12.0)
    assert (edge["trunk"], edge["upper_arm"], edge["score_a"], edge["score_b"], edge["final"]) == (3, 3, 6, 3, 6)


def test_reba_thesis_example_unloading_sand_where_it_departs_from_the_method():
    # A worked REBA example in an Indonesian thesis (pages headed "commit to user";
    # text-id.123dok.com/document/9yn6e58pq-leher-neck-kaki-legs-lengan-bawah-lower-arm.html),
    # p. IV-17 to IV-18, Gambar 4.4 (unloading sand): trunk bent 65° -> 4, neck 25° -> 2, "standing,
    # but the knees bend 48, so scored 1" -> legs 1; Table A (trunk 4, neck 2, legs 1) = 5 (Tabel 4.12);
    # load 2.5 kg -> 0; score A 5 + 0 = 5. (Its lookup sentence says to enter legs 2, but the 5 it
    # reads is the legs-1 cell.) The method adds one for knee(s) flexed 30-60° (REBA Group A
    # definitions, Table 42.2 of the 2006 handbook chapter: "+1 if knee(s) between 30 and 60° flexion",
    # what-when-how.com/Tutorial/topic-53604/Fundamentals-and-Assessment-Tools-for-Occupational-Ergonomics-823.html):
    # legs 2, Table A 6. The project follows the method; trunk, neck, load and the Table A cell agree.
    b = reba_of(neutral(trunk_flexion=65, neck_flexion=25, knee_flexion=48), load=2.5)
    assert (b["trunk"], b["neck"], b["load"]) == (4, 2, 0)                               # as printed
    assert (b["legs"], b["posture_a"], b["score_a"]) == (2, 6, 6)                        # the method, not 1, 5, 5
    assert tb.REBA_TABLE_A[2 - 1, 4 - 1, 1 - 1] == 5                                     # its Table A cell
    straight = reba_of(neutral(trunk_flexion=65, neck_flexion=25), load=2.5)             # knees < 30°: legs 1
    assert (straight["legs"], straight["posture_a"], straight["score_a"]) == (1, 5, 5)


def test_reba_thesis_example_pushing_a_gallon_group_b_and_table_c():
    # A worked REBA example in an Indonesian thesis (text-id.123dok.com/document/wyeokwv4q-kode-reba-
    # adalah-lengan-atas-upper-arm-2.html), p. cxxviii to cxxix, Gambar 4.33 (pushing phase): wrist
    # flexed 27° -> 2; upper arm 2, lower arm 1 -> Table B 2 (Tabel 4.24); fair coupling ("the gallon's
    # handhold is acceptable though not ideal") +1 -> score B 3; with score A 5, Table C gives 4
    # (Tabel 4.25). The upper-arm and lower-arm angles and the Group A postures are on earlier pages,
    # which were not readable: the upper arm 30° and elbow 80° below are stand-ins inside the bands
    # that score 2 and 1, and Group A is the trunk 65° / neck 25° / straight legs of the test above
    # (Table A 5, no load). Its activity step is past the readable text.
    a = neutral(trunk_flexion=65, neck_flexion=25, upper_arm_flexion_r=30, elbow_flexion_r=80, wrist_flexion_r=27)
    b = reba_of(a, cfg=ErgonomicsSettings(coupling="fair"))
    assert (b["upper_arm"], b["lower_arm"], b["wrist"], b["posture_b"], b["coupling"], b["score_b"]) == \
        (2, 1, 2, 2, 1, 3)
    assert (b["score_a"], b["table_c"]) == (5, 4)
    assert tb.REBA_TABLE_B[2 - 1, 1 - 1, 2 - 1] == 2 and tb.REBA_TABLE_C[5 - 1, 3 - 1] == 4


def test_rula_thesis_example_lifting_phases():
    # A worked RULA example in an Indonesian thesis (text-id.123dok.com/document/nzw0r4ngy-fase-
    # gerakan-5-penilaian-postur-kerja-dengan-metode-rula.html), p. lxxx: motion phase 4, "group A
    # score 4 + muscle 1 + load 0 = 5; group B score 4 + muscle 1 + load 0 = 5", Table C gives 6,
    # "medium risk level, corrective action needed soon"; p. lxxxi, phase 5 (lifting a product):
    # upper arm flexed 58° -> 3 (45-90°), lower arm flexed 65° -> 1, wrist flexed more than 15° -> 3,
    # wrist twist mid-range -> 1 (its Table A lookup for phase 5 is beyond the readable text).
    # Phase 4 from its printed scores (its angles are on an earlier page): a posture whose Table A
    # and Table B are 4 (upper arm 3, lower arm 1, wrist 3; neck 2, trunk 3, legs 1), static, no load.
    a = neutral(upper_arm_flexion_r=58, elbow_flexion_r=65, wrist_flexion_r=20, neck_flexion=15, trunk_flexion=30)
    r = rula_of(a, static=True)
    assert (r["posture_a"], r["posture_b"], r["muscle_use"], r["force"]) == (4, 4, 1, 0)
    assert (r["score_c"], r["score_d"], r["final"], r["action_level"]) == (5, 5, 6, 3)
    assert rula.action_text(r["action_level"]) == "investigation and changes are required soon"
    # phase 5 body parts from the printed angles (wrist 20° stands for "more than 15°")
    r = rula_of(neutral(upper_arm_flexion_r=58, elbow_flexion_r=65, wrist_flexion_r=20))
    assert (r["upper_arm"], r["lower_arm"], r["wrist"], r["wrist_twist"]) == (3, 1, 3, 1)


def test_rula_solved_exercise_cardboard_factory():
    # "EJERCICIO resuelto Método RULA" (a solved exercise in Spanish, deploy.studylib.es/doc/9445509/rula),
    # pp. 1-2: to grasp a piece of cardboard the worker flexes the right shoulder "about 45°, without
    # separating it from the body, with the elbow semi-extended and the wrist in neutral position".
    # Group A: shoulder "between 20° and 45°" -> 2, elbow "flexion less than 60°" -> 2, wrist neutral
    # -> 1, mid twist -> 1; Table A 3. Neck 1, trunk 1, legs straight with room to change posture 1;
    # Table B 1. One piece of 250 g every 10 s: "Puntuación C = 3 + 0 + 1 = 4, Puntuación D =
    # 1 + 0 + 1 = 2"; grand score 3, action level 2. (250 g is force 0; 6 pieces a minute is the
    # muscle-use point for actions repeated 4 times a minute or more.) The elbow angle is not given:
    # 40° stands in for "less than 60°". The upper arm at 40° is inside the band the exercise names;
    # at exactly 45° the project takes the higher band (3, band edges in docs/guide/ergonomics.md), and
    # Table A is 3 there too, so the grand score is the same.
    a = neutral(upper_arm_flexion_r=40, elbow_flexion_r=40)
    r = rula_of(a, load=0.25, repeated=True)
    assert (r["upper_arm"], r["lower_arm"], r["wrist"], r["wrist_twist"], r["posture_a"]) == (2, 2, 1, 1, 3)
    assert (r["neck"], r["trunk"], r["legs"], r["posture_b"]) == (1, 1, 1, 1)
    assert (r["force"], r["muscle_use"], r["score_c"], r["score_d"]) == (0, 1, 4, 2)
    assert (r["final"], r["action_level"]) == (3, 2)
    edge = rula_of(neutral(upper_arm_flexion_r=45, elbow_flexion_r=40), load=0.25, repeated=True)
    assert (edge["upper_arm"], edge["posture_a"], edge["final"]) == (3, 3, 3)


def test_rula_case_study_where_it_departs_from_the_1993_paper():
    # A published RULA case study (th4.ilovetranslation.com/DsSxNUJLbj6=d and /quGn8IdUhfL=d)
    # scores a worker's upper arm 2 + shoulder raised + abducted = 4 (the project agrees) and the
    # lower arm 2 + across the midline + out to the side = 4, and a muscle use of 2 "as work is
    # mainly static and it is repetitive" (posture B 6 + 2 + 0 = 8). The paper gives one point for
    # either (Table A has lower-arm rows 1-3 only, McAtamney & Corlett 1993 Table 1; the worksheets:
    # "if either arm is working across midline or out to side of body: add +1") and one muscle-use
    # box per group, 0 or 1 ("+1 if posture mainly static ... or if action repeatedly occurs 4 times
    # per minute or more", scribd 265074411): the project follows them, so the lower arm is 3 and
    # score D is 7, not 8.
    a = neutral(upper_arm_flexion_r=30, shoulder_raise_r=15, upper_arm_abduction_r=25,
                elbow_flexion_r=40, hand_past_midline_m_r=0.05, hand_out_of_shoulder_m_r=0.2,
                trunk_flexion=35, trunk_twist=15, trunk_side_bend=12, neck_flexion=5)
    r = rula_of(a, static=True, repeated=True)
    assert (r["upper_arm"], r["trunk"], r["legs"], r["posture_b"]) == (4, 5, 1, 6)       # as published
    assert (r["lower_arm"], r["muscle_use"], r["score_d"]) == (3, 1, 7)                 # the paper, not 4, 2, 8

# --------------------------------------------------------------------------- EN 1005-4

@pytest.mark.parametrize("elev,freq,zone", [(0, 0, 0), (20 - EPS, 5, 0), (20, 0, 0), (20, 2 - EPS, 0), (20, 2, 1),
                                            (60 - EPS, 3, 1), (60, 0, 2), (120, 0, 2)])
def test_en1005_upper_arm_zones(elev, freq, zone):
    assert int(en1005.upper_arm_zone(elev, freq)) == zone


@pytest.mark.parametrize("bend,twist,freq,zone", [(0, 0, 5, 0), (10 - EPS, 0, 5, 0), (10, 0, 0, 1), (0, -10, 1.9, 1),
                                                  (0, 12, 2, 2)])
def test_en1005_trunk_zones(bend, twist, freq, zone):
    assert int(en1005.trunk_zone(bend, twist, freq)) == zone


# --------------------------------------------------------------------------- ISO 11226 (static postures)
# Numbers as read on ergonomiesite.be/iso11226 (tables "Romp" and "Hoofd", NBN ISO 11226):
# trunk "20° : max. 4 minuten, 30° : max. 3'15, 40° : max. 2'30, 50° : max. 1'45, 60° : max. 1'",
# "> 60° niet aanvaardbaar"; head "25° : max. 8minuten, 35° : max. 6'50, 45° : max. 5'40,
# 55° : max. 4'30, 65° : max. 3'20, 75° : max. 2″10, 85° : max. 1'", "> 85° niet aanvaardbaar";
# neck flexion "0 – 25° OK", "> 25 niet aanvaardbaar", extension "niet aanvaardbaar".

@pytest.mark.parametrize("points,expected", [
    (tb.ISO11226_TRUNK_HOLD_S, {20: 4 * 60, 30: 3 * 60 + 15, 40: 2 * 60 + 30, 50: 60 + 45, 60: 60}),
    (tb.ISO11226_HEAD_HOLD_S, {25: 8 * 60, 35: 6 * 60 + 50, 45: 5 * 60 + 40, 55: 4 * 60 + 30, 65: 3 * 60 + 20,
                               75: 2 * 60 + 10, 85: 60})])
def test_iso11226_maximum_holding_times_as_read(points, expected):
    for deg, sec in expected.items():
        assert float(iso11226.max_holding_time_s(deg, points)) == pytest.approx(sec)
    lo, hi = min(expected), max(expected)
    assert float(iso11226.max_holding_time_s(lo - EPS, points)) == np.inf      # acceptable zone: no limit
    assert float(iso11226.max_holding_time_s(hi + EPS, points)) == 0.0         # not acceptable
    mid = (lo + 5, (expected[lo] + expected[lo + 10]) / 2)                     # halfway: on the line
    assert float(iso11226.max_holding_time_s(mid[0], points)) == pytest.approx(mid[1])


@pytest.mark.parametrize("trunk,zone", [(0, 0), (20 - EPS, 0), (20, 1), (45, 1), (60, 1), (60 + EPS, 2), (90, 2),
                                        (-CFG.neutral_deg + EPS, 0), (-CFG.neutral_deg, 2), (-20, 2)])
def test_iso11226_trunk_zone_edges(trunk, zone):
    a = neutral(trunk_flexion=trunk)
    assert int(iso11226.score(a, np.zeros(1), CFG.neutral_deg)["trunk"][0]) == zone


@pytest.mark.parametrize("head,zone", [(25 - EPS, 0), (25, 1), (85, 1), (85 + EPS, 2), (-CFG.neutral_deg, 2)])
def test_iso11226_head_zone_edges(head, zone):
    a = neutral(head_inclination=head)
    assert int(iso11226.score(a, np.zeros(1), CFG.neutral_deg)["head"][0]) == zone


@pytest.mark.parametrize("neck,zone", [(0, 0), (25, 0), (25 + EPS, 2), (-CFG.neutral_deg + EPS, 0),
                                       (-CFG.neutral_deg, 2)])
def test_iso11226_neck_zone_edges(neck, zone):
    assert int(iso11226.neck_zone(neck, CFG.neutral_deg)) == zone


@pytest.mark.parametrize("part,deg,limit_s", [("trunk_flexion", 20, 240), ("trunk_flexion", 60, 60),
                                              ("trunk_flexion", 40, 150), ("head_inclination", 25, 480),
                                              ("head_inclination", 85, 60)])
def test_iso11226_a_hold_becomes_not_acceptable_after_its_limit(part, deg, limit_s):
    t = np.arange(0.0, 600.0, 1.0)
    a = neutral(**{part: np.full(len(t), float(deg))})
    a = {k: (v if len(v) == len(t) else np.full(len(t), v[0])) for k, v in a.items()}
    z = iso11226.score(a, t, CFG.neutral_deg)["trunk" if part == "trunk_flexion" else "head"]
    assert z[t == limit_s][0] == 1 and z[t == limit_s + 1][0] == 2      # held exactly the limit: still acceptable
    assert (z[t <= limit_s] == 1).all() and (z[t > limit_s] == 2).all()


def test_iso11226_hold_restarts_after_leaving_the_band():
    t = np.arange(0.0, 400.0, 1.0)
    trunk = np.where((t >= 150) & (t < 160), 10.0, 30.0)          # 30° (limit 195 s), 10 s upright, 30° again
    held = iso11226.held_s((trunk >= 20) & (trunk <= 60), t)
    assert held[149] == 149 and held[150] == 0 and held[160] == 0 and held[399] == 239
    z = iso11226.score({**{k: np.zeros(len(t)) for k in KEYS}, "trunk_flexion": trunk}, t, CFG.neutral_deg)["trunk"]
    assert (z[:150] == 1).all() and (z[150:160] == 0).all()
    assert z[160 + 195] == 1 and z[160 + 196] == 2                # 195 s after it came back, not before


# --------------------------------------------------------------------------- mapping

@pytest.fixture(scope="module")
def human():
    from fatigue_dhm_ros.core.model.human import build_human
    return build_human()


def angles(human, base=None, **deg):
    return {k: float(v[0]) for k, v in body_angles(human, posture_coordinates(deg), base).items()}


def test_mapping_zero_posture(human):
    a = angles(human)
    for k in ("trunk_flexion", "trunk_side_bend", "neck_flexion", "upper_arm_flexion_r", "upper_arm_abduction_l",
              "upper_arm_elevation_world_r", "elbow_flexion_r"):
        assert a[k] == pytest.approx(0.0, abs=1e-9)
    assert a["foot_share_min"] == 0.5 and a["hand_past_midline_m_r"] < 0


def test_mapping_single_coordinates(human):
    assert angles(human, arm_flex_r=50)["upper_arm_flexion_r"] == pytest.approx(50)
    assert angles(human, arm_flex_l=-30)["upper_arm_flexion_l"] == pytest.approx(-30)   # extension
    abd = angles(human, arm_add_r=-90)
    assert abd["upper_arm_abduction_r"] == pytest.approx(90) and abd["upper_arm_flexion_r"] == pytest.approx(90)
    assert angles(human, arm_add_l=-40)["upper_arm_abduction_l"] == pytest.approx(40)
    assert angles(human, arm_add_r=20)["upper_arm_abduction_r"] == pytest.approx(-20)   # adducted: inward
    assert angles(human, lumbar_extension=-30)["trunk_flexion"] == pytest.approx(30)
    assert angles(human, lumbar_extension=15)["trunk_flexion"] == pytest.approx(-15)
    assert abs(angles(human, lumbar_bending=12)["trunk_side_bend"]) == pytest.approx(12)
    assert angles(human, neck_flexion=25)["neck_flexion"] == pytest.approx(25)
    assert abs(angles(human, neck_bending=-11)["neck_side_bend"]) == pytest.approx(11)
    assert angles(human, elbow_flex_r=95)["elbow_flexion_r"] == pytest.approx(95)
    assert angles(human, knee_angle_l=40)["knee_flexion"] == pytest.approx(40)
    assert angles(human, sc_elevation_r=12)["shoulder_raise_r"] == pytest.approx(12)


def test_mapping_head_inclination_is_trunk_plus_neck(human):
    a = angles(human, lumbar_extension=-30, neck_flexion=20)
    assert a["trunk_flexion"] == pytest.approx(30) and a["neck_flexion"] == pytest.approx(20)
    assert a["head_inclination"] == pytest.approx(50)
    assert angles(human)["head_inclination"] == pytest.approx(0.0, abs=1e-9)


def test_mapping_upper_arm_is_relative_to_the_trunk(human):
    # trunk flexed 30°, arm along the trunk: 0° to the trunk, 30° (backward) to the vertical
    a = angles(human, lumbar_extension=-30)
    assert a["upper_arm_flexion_r"] == pytest.approx(0, abs=1e-9)
    assert a["upper_arm_elevation_world_r"] == pytest.approx(30)
    # arm flexed 30° in a 30°-flexed trunk: 30° to the trunk, hanging plumb in the world
    a = angles(human, lumbar_extension=-30, arm_flex_r=30)
    assert a["upper_arm_flexion_r"] == pytest.approx(30) and a["upper_arm_elevation_world_r"] == pytest.approx(0)
    a = angles(human, lumbar_extension=-30, arm_flex_r=80)
    assert a["upper_arm_flexion_r"] == pytest.approx(80) and a["upper_arm_elevation_world_r"] == pytest.approx(50)
    # the neck is measured against the trunk too
    assert angles(human, lumbar_extension=-30, neck_flexion=10)["neck_flexion"] == pytest.approx(10)


def test_mapping_pelvis_tilt_enters_the_trunk(human):
    base = np.zeros((1, 13))
    th = math.radians(20) / 2   # pelvis pitched 20° forward: rotation about +y
    base[0, 4], base[0, 6] = math.sin(th), math.cos(th)
    a = angles(human, base=base)
    assert a["trunk_flexion"] == pytest.approx(20) and a["upper_arm_flexion_r"] == pytest.approx(0, abs=1e-9)


def test_mapping_hand_across_the_midline(human):
    # right arm flexed 90°, adducted 40°, elbow flexed: the hand crosses to the left
    a = angles(human, arm_flex_r=60, arm_add_r=40, elbow_flex_r=100, arm_rot_r=60)
    assert a["hand_past_midline_m_r"] > 0
    b = angles(human, arm_add_r=-60)
    assert b["hand_out_of_shoulder_m_r"] > 0.2


# --------------------------------------------------------------------------- task factors, escalation

def test_task_factors_from_cycles():
    t = np.arange(0, 120, 0.01)
    cycles = (t // 10).astype(int)           # 12 cycles of 10 s: 11 new cycles in 2 min = 5.5/min
    f = assess.task_factors(t, cycles, CFG)
    assert f.frequency_per_min == pytest.approx(11 / (t[-1] / 60)) and f.repeated and not f.static
    f = assess.task_factors(t, None, CFG)
    assert f.frequency_per_min == 0 and f.static and not f.repeated
    f = assess.task_factors(t, None, ErgonomicsSettings(frequency_per_min=3.0, static="false"))
    assert f.frequency_per_min == 3.0 and not f.static


def test_escalations_name_part_and_time():
    t = np.arange(10) * 1.0
    sc = {m: {p: np.ones(10, dtype=int) for p in parts} for m, parts in assess.METHOD_PARTS.items()}
    sc["en1005"] = {p: np.zeros(10, dtype=int) for p in assess.METHOD_PARTS["en1005"]}
    sc["rula"]["upper_arm"][6:] = 3
    sc["en1005"]["trunk"][8:] = 1
    nominal = t < 3
    esc = assess.escalations(t, sc, nominal)
    assert [(e["method"], e["part"], e["first_time"], e["max"]) for e in esc] == [
        ("rula", "upper_arm", 6.0, 3), ("en1005", "trunk", 8.0, 1)]
    assert esc[0]["fraction_above"] == pytest.approx(0.4)


def test_settings_errors_name_the_key():
    with pytest.raises(ParameterError, match="ergonomics.coupling"):
        ErgonomicsSettings.from_params({"ergonomics.coupling": "great"})
    with pytest.raises(ParameterError, match="ergonomics.nonsense"):
        ErgonomicsSettings.from_params({"ergonomics.nonsense": 1})
    with pytest.raises(ParameterError, match="ergonomics.flag_deg"):
        ErgonomicsSettings.from_params({"ergonomics.flag_deg": -1.0})
    assert ErgonomicsSettings.from_params({"ergonomics.static": True}).static == "true"


# --------------------------------------------------------------------------- command line

def test_cli_json(capsys):
    from fatigue_dhm_ros.cli import main
    assert main(["ergonomics", "--posture", "arm_flex_r=100", "arm_add_r=-25", "elbow_flex_r=40",
                 "wrist_flex_r=-20", "neck_flexion=25", "--load-kg", "5", "--static", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["rula"]["final"] == 7 and out["rula"]["action_level"] == 4 and out["rula"]["side"] == "r"
    assert out["rula"]["upper_arm"] == 5 and out["reba"]["final"] == 7 and out["reba"]["risk"] == "medium"
    assert out["en1005"]["upper_arm_r"] == "not acceptable"


def test_cli_static_posture_reports_iso11226(capsys):
    from fatigue_dhm_ros.cli import main
    assert main(["ergonomics", "--posture", "lumbar_extension=-30", "--static", "--json"]) == 0
    iso = json.loads(capsys.readouterr().out)["iso11226"]
    assert iso["trunk"] == "conditionally acceptable" and iso["trunk_max_hold_s"] == pytest.approx(195)
    assert iso["head"] == "conditionally acceptable" and iso["head_max_hold_s"] == pytest.approx(445)  # 30°
    assert iso["neck"] == "acceptable" and iso["overall"] == "conditionally acceptable"
    assert main(["ergonomics", "--posture", "lumbar_extension=-30", "--static"]) == 0
    assert "ISO 11226 (static posture): trunk conditionally acceptable (held at most 195 s)" in capsys.readouterr().out
    assert main(["ergonomics", "--json"]) == 0
    assert "iso11226" not in json.loads(capsys.readouterr().out)            # not static: not applied


def test_cli_rapid_changes_and_reba_action(capsys):
    from fatigue_dhm_ros.cli import main
    assert main(["ergonomics", "--json"]) == 0
    calm = json.loads(capsys.readouterr().out)["reba"]
    assert main(["ergonomics", "--rapid-changes", "--json"]) == 0
    rapid = json.loads(capsys.readouterr().out)["reba"]
    assert (calm["activity"], rapid["activity"]) == (0, 1)
    assert rapid["final"] == rapid["table_c"] + 1 == calm["final"] + 1
    assert calm["action"] == "none necessary" and rapid["action"] == reba.action_text(rapid["action_level"])


def test_cli_text_and_bad_args(capsys):
    from fatigue_dhm_ros.cli import main
    assert main(["ergonomics"]) == 0
    text = capsys.readouterr().out
    assert "RULA" in text and "final score 1" in text and "REBA" in text and "EN 1005-4" in text
    for bad, word in ((["--posture", "elbow=10"], "elbow"), (["--posture", "elbow_flex_r"], "COORD=VALUE in degrees"),
                      (["--posture", "elbow_flex_r=abc"], "abc"), (["--load-kg", "-1"], "--load-kg")):
        assert main(["ergonomics", *bad]) == 2
        assert word in capsys.readouterr().err


# --------------------------------------------------------------------------- a whole run

def _run_with_lift(T=300, lift_from=1.5, cycles_of=None):
    from test_analysis import make_run
    r = make_run(T=T)
    r.q[:] = 0.0
    t = r.times
    r.q[:, names.COORDINATES.index("arm_flex_r")] = np.radians(np.where(t < lift_from - 1e-9, 10.0, 50.0))
    r.q[:, names.COORDINATES.index("elbow_flex_r")] = np.radians(80.0)
    r.contact_wrenches[:, :, 2] = 360.0
    r.tasks, r.bodies = ("hand_r",), ("grip_r",)
    r.external_wrench = np.zeros((T, 1, 6))
    r.external_wrench[:, 0, 1] = -15.0                    # 15 N on the right grip: 1.53 kg
    if cycles_of is not None:
        r.task_state = np.c_[(t // cycles_of).astype(float), np.zeros(T), t % cycles_of]
    return r


def test_assess_run_without_cycles_compares_with_the_first_window():
    run = _run_with_lift()
    a = assess.assess_run(run, window=0.5)
    assert a["sides"] == ["r"] and a["nominal"]["kind"] == "first 0.5 s"
    assert a["task"]["max_hand_load_kg"]["r"] == pytest.approx(15 / 9.81)
    assert a["task"]["frequency_per_min"] == 0 and not a["task"]["static"]   # 3 s: not held > 1 min
    ua = next(e for e in a["escalations"] if e["method"] == "rula" and e["part"] == "upper_arm")
    assert (ua["nominal_max"], ua["max"], ua["first_time"]) == (1, 3, pytest.approx(1.5))
    assert ua["fraction_above"] == pytest.approx(0.5)
    assert a["steps"]["rula"]["upper_arm"][0] == 1 and a["steps"]["rula"]["upper_arm"][-1] == 3
    assert any("RULA upper arm rises to 3" in v for v in a["verdict"])
    assert a["angle_ranges_deg"]["upper_arm_flexion_r"]["nominal"] == pytest.approx([10, 10])
    assert a["angle_ranges_deg"]["upper_arm_flexion_r"]["run"] == pytest.approx([10, 50])
    assert len(a["windows"]["max"]) == 6 and "cycles" not in a


def test_assess_run_per_task_cycle():
    run = _run_with_lift(cycles_of=0.5)                   # 6 cycles in 3 s: 5 new cycles in 2.99 s
    a = assess.assess_run(run, window=1.0)
    assert a["nominal"]["kind"] == "first task cycle (cycle 0)"
    assert a["task"]["frequency_per_min"] == pytest.approx(5 / (2.99 / 60)) and a["task"]["repeated"]
    assert [c["rula"]["upper_arm"] for c in a["cycles"]] == [1, 1, 1, 3, 3, 3]
    ua = next(e for e in a["escalations"] if e["method"] == "rula" and e["part"] == "upper_arm")
    assert ua["first_cycle"] == 3
    # ≥ 2 movements/min: the 20-60° upper arm is conditionally acceptable (EN 1005-4)
    z = next(e for e in a["escalations"] if e["method"] == "en1005" and e["part"] == "upper_arm_r")
    assert (z["nominal_max"], z["max"]) == (0, 1)


def test_summary_steps_are_run_length_encoded():
    x = np.array([1, 1, 3, 3, 3, 2, 2, 1])
    rle = assess.run_length(x)
    assert rle == {"index": [0, 2, 5, 7], "value": [1, 3, 2, 1]}
    assert assess.expand_run_length(rle, len(x)).tolist() == x.tolist()
    a = assess.assess_run(_run_with_lift(), window=0.5)
    s = assess.for_summary(a)
    assert s["steps"]["n"] == 300 and s["steps"]["dt"] == pytest.approx(0.01)
    assert s["steps"]["rula"]["upper_arm"] == {"index": [0, 150], "value": [1, 3]}
    for m, parts in assess.METHOD_PARTS.items():
        for p in parts:
            assert assess.expand_run_length(s["steps"][m][p], 300).tolist() == a["steps"][m][p].tolist()


def test_assess_run_scores_iso11226_only_for_a_static_posture():
    run = _run_with_lift()
    run.q[:, names.COORDINATES.index("lumbar_extension")] = np.radians(-70.0)   # trunk 70°: beyond 60°
    assert assess.assess_run(run, window=0.5)["iso11226"]["applies"] is False       # 3 s, no cycles: not static
    cfg = ErgonomicsSettings.from_params({"ergonomics.static": "true"})
    a = assess.assess_run(run, cfg, window=0.5)
    iso = a["iso11226"]
    assert iso["applies"] and iso["max"]["trunk"] == 2 and iso["max_zone"]["overall"] == "not acceptable"
    assert iso["share"]["not acceptable"] == pytest.approx(1.0) and iso["longest_hold_s"]["trunk"] == 0.0
    s = assess.for_summary(a)
    assert s["iso11226"]["steps"]["trunk"] == {"index": [0], "value": [2]}
    assert a["angle_ranges_deg"]["head_inclination"]["run"] == pytest.approx([70, 70])
    from fatigue_dhm_ros.core.analysis.indicators import to_jsonable
    from fatigue_dhm_ros.tools import report
    html = report._ergonomics_section(to_jsonable(s), {})
    assert "<td>ISO 11226 (static posture)</td><td>not acceptable</td><td>100.0 %</td>" in html


def test_study_runs_score_the_legs_from_the_stored_foot_forces(tmp_path):
    from fatigue_dhm_ros.study.ergonomics import run_of

    T = 20
    q, base = np.zeros((T, len(names.COORDINATES))), np.zeros((T, 13))
    base[:, 6] = 1.0
    fz = np.tile([160.0, 640.0], (T, 1))            # the right foot carries 20 % of the weight
    fz[:10] = 400.0                                 # evenly loaded first
    signals = {"time": np.arange(T) * 0.1, "q": q, "base": base}
    params = {"human.stature": 1.75, "human.mass": 75.0, "sim.dt": 0.01}
    (tmp_path / "old").mkdir()
    np.savez(tmp_path / "old" / "signals.npz", **signals)                  # a study stored without them
    (tmp_path / "new").mkdir()
    np.savez(tmp_path / "new" / "signals.npz", **signals, foot_fz=fz)
    old = assess.assess_run(run_of(tmp_path / "old", {"params": params}))
    new = assess.assess_run(run_of(tmp_path / "new", {"params": params}))
    assert set(old["steps"]["rula"]["legs"]) == {1} and set(old["steps"]["reba"]["legs"]) == {1}
    # share 0.2: below RULA's 'balanced' (0.3) -> 2, above REBA's bilateral support (0.1) -> 1
    assert new["steps"]["rula"]["legs"].tolist() == [1] * 10 + [2] * 10
    assert set(new["steps"]["reba"]["legs"]) == {1}
