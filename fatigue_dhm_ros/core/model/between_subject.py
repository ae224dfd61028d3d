"""Between-subject spread of strength and fatigability per joint group, with their sources.

Used by core/model/population.py: an operator's strength factor of a coordinate and endurance
factor of a 3CC group are log-normal with mean 1 and the coefficient of variation (CV)
given here; groups the sources do not cover use the overall CVs of core/model/population.py.

Strength (Γ_max). The strength model (core/model/strength.py) already scales Γ_max with the
operator's sex, stature and mass, for most large groups by the regressions of Harbo,
Brincks & Andersen (2012, Eur J Appl Physiol 112:267, Tables 1-4; transcribed in
core/model/strength_sources.py ``HARBO``). What remains between subjects of the same sex, size
and age is the regression's residual: the CV of a group is Harbo's residual SD (RSD) over
the sample mean of that test, per sex; the two torque directions of a coordinate share one
factor (``strength.scale_of.<coordinate>`` acts on both), so their CV is the mean of the two
directions' CVs. Coordinates without a Harbo row (trunk, neck, shoulder girdle, shoulder
flexion and rotation, forearm, wrist deviation, hip ab/adduction and rotation, subtalar)
use the overall CV, 18.9 % (Stebbings et al. 2014, core/model/population.py).

Fatigability (3CC F, R). Dividing F and R of a unit by e multiplies every endurance time
(ET) at a constant relative load by e (core/model/population.py), so the CV of e is the
between-subject CV of ET at a fixed %MVC. Published means and SDs, per sex:

- knee extensors, 20 % MVC, 25 men and 25 women: 180 ± 51 s and 252 ± 56 s (Maughan,
  Harmon, Leiper, Sale & Delman 1986, Eur J Appl Physiol 55:395, abstract);
- elbow flexors, 20 % MVC, 10 men and 10 women matched for strength: 819 ± 306 s and
  864 ± 391 s (Hunter, Critchlow, Shin & Enoka 2004, J Appl Physiol 96:195, abstract).

These CVs (22-45 %) include each subject's day-to-day variability of ET, so they bound the
true between-subject spread from above. The other 3CC groups (shoulder, hand, trunk, ankle,
general, and trapezius, the girdle elevators' assumed row of core/model/fatigue.py) use the overall
endurance CV of core/model/population.py, the mean of these four CVs (33.3 %): no between-subject
SD of upper-trapezius endurance was retrieved (Hummel et al. 2005 give none in the abstract).
Mathiassen & Åhsberg (1999, Int J Ind Ergon 24:315) found that %MVC explained only
30 % of the between-subject variance of shoulder-flexion ET (40 subjects), but give no SD in
the abstract; Frey-Law & Avin (2010, Ergonomics 53:109) pool study means (no between-subject
spread) and Frey-Law, Looft & Heitsman (2012, J Biomech 45:1803) fit one F, R per joint to
those mean curves: neither gives a between-subject spread of F or R.

Strength and endurance factors are independent of each other; within one operator every
strength group shares one standard normal draw, and every endurance group another (a person
strong in one group is as strong, in SDs, in the others): an assumption, no inter-group
correlation was retrieved.
"""

from __future__ import annotations

from .strength_sources import HARBO

HARBO_GROUPS = {
    "arm_add": ("shoulder_add_60", "shoulder_abd_iso"),     # adduction 60°/s, abduction isometric 45°
    "elbow_flex": ("elbow_flex_iso", "elbow_ext_60"),
    "wrist_flex": ("wrist_flex_iso", "wrist_ext_90"),
    "hip_flexion": ("hip_flex_60", "hip_ext_60"),
    "knee_angle": ("knee_flex_90", "knee_ext_iso"),
    "ankle_angle": ("ankle_df_iso", "ankle_pf_60"),
}
"""Coordinate (both sides) -> Harbo et al. 2012 tests of its (positive, negative) direction:
the rows core/model/strength_sources.py builds Γ_max of that coordinate from."""


def harbo_residual_cv(key: str, sex: str) -> float:
    """Harbo et al. 2012: residual SD of the regression over the sample mean of ``key``."""
    *_, rsd, mean, _sd = HARBO[(key, sex)]
    return rsd / mean


STRENGTH_CV_OF = {(coord, sex): sum(harbo_residual_cv(k, sex) for k in keys) / len(keys)
                  for coord, keys in HARBO_GROUPS.items() for sex in ("male", "female")}
"""(coordinate base name, sex) -> CV of the operator's strength factor of that coordinate
(Harbo et al. 2012 RSD / mean, the mean of its two directions). E.g. elbow_flex: men 0.216
(12.3/50.9 and 8.92/46.7 N·m), women 0.182 (4.99/26.5, 4.78/27.2); knee_angle: men 0.215
(22.9/95.1, 46.7/246.6), women 0.177; wrist_flex the largest, men 0.277, women 0.255."""

ENDURANCE_TIMES = {
    ("knee", "male"): (180.0, 51.0),      # s, mean ± SD at 20 % MVC: Maughan et al. 1986 (25 men)
    ("knee", "female"): (252.0, 56.0),    # Maughan et al. 1986 (25 women)
    ("elbow", "male"): (819.0, 306.0),    # Hunter et al. 2004 (10 men, strength-matched to the women)
    ("elbow", "female"): (864.0, 391.0),  # Hunter et al. 2004 (10 women)
}
"""(3CC group, sex) -> published endurance time mean and SD (s) at a fixed %MVC."""

ENDURANCE_CV_OF = {key: sd / mean for key, (mean, sd) in ENDURANCE_TIMES.items()}
"""(3CC group, sex) -> CV of the operator's endurance factor of that group: knee 0.283 (men),
0.222 (women); elbow 0.374, 0.453."""

ENDURANCE_CV_POOLED = sum(ENDURANCE_CV_OF.values()) / len(ENDURANCE_CV_OF)
"""0.333: the mean of the four CVs above, the overall endurance CV of core/model/population.py."""
