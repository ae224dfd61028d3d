"""Published anthropometric tables: de Leva 1996 segments and ANSUR II presets.

Sources (cited again next to each table):
- de Leva P. (1996) Adjustments to Zatsiorsky-Seluyanov's segment inertia parameters.
  J Biomech 29:1223-1230, Table 4 (BMClab/BMC data/BSPmale_ZdeLeva.txt, BSPfemale_ZdeLeva.txt).
- ANSUR II public data (US Army 2012; Gordon et al. 2014), percentiles computed from the
  public CSV files (n = 4082 men, 1986 women).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Segment:
    """One de Leva segment: length in mm for the reference stature, fractions in %.

    ``com`` is measured from the origin landmark; radii of gyration are about the
    sagittal (antero-posterior), transverse (medio-lateral) and longitudinal axes.
    """

    length_mm: float
    mass_pct: float
    com_pct: float
    r_sag_pct: float
    r_trans_pct: float
    r_long_pct: float


# de Leva 1996, Table 4 (male). Origin→end landmarks in comments.
DE_LEVA_MALE = {
    "head": Segment(203.3, 6.94, 59.76, 36.2, 37.6, 31.2),          # VERT→MIDG
    "upper_trunk": Segment(170.7, 15.96, 29.99, 71.6, 45.4, 65.9),  # SUPR→XYPH
    "middle_trunk": Segment(215.5, 16.33, 45.02, 48.2, 38.3, 46.8),  # XYPH→OMPH
    "lower_trunk": Segment(145.7, 11.17, 61.15, 61.5, 55.1, 58.7),  # OMPH→MIDH
    "upper_arm": Segment(281.7, 2.71, 57.72, 28.5, 26.9, 15.8),     # SJC→EJC
    "forearm": Segment(268.9, 1.62, 45.74, 27.6, 26.5, 12.1),       # EJC→WJC
    "hand": Segment(86.2, 0.61, 79.00, 62.8, 51.3, 40.1),           # WJC→MET3
    "thigh": Segment(422.2, 14.16, 40.95, 32.9, 32.9, 14.9),        # HJC→KJC
    "shank": Segment(434.0, 4.33, 44.59, 25.5, 24.9, 10.3),         # KJC→LMAL
    "foot": Segment(258.1, 1.37, 44.15, 25.7, 24.5, 12.4),          # HEEL→TTIP
}
# de Leva 1996, Table 4 (female).
DE_LEVA_FEMALE = {
    "head": Segment(200.2, 6.68, 58.94, 33.0, 35.9, 31.8),
    "upper_trunk": Segment(142.5, 15.45, 20.77, 74.6, 50.2, 71.8),
    "middle_trunk": Segment(205.3, 14.65, 45.12, 43.3, 35.4, 41.5),
    "lower_trunk": Segment(181.5, 12.47, 49.20, 43.3, 40.2, 44.4),
    "upper_arm": Segment(275.1, 2.55, 57.54, 27.8, 26.0, 14.8),
    "forearm": Segment(264.3, 1.38, 45.59, 26.1, 25.7, 9.4),
    "hand": Segment(78.0, 0.56, 74.74, 53.1, 45.4, 33.5),
    "thigh": Segment(368.5, 14.78, 36.12, 36.9, 36.4, 16.2),
    "shank": Segment(432.3, 4.81, 44.16, 27.1, 26.7, 9.3),
    "foot": Segment(228.3, 1.29, 40.14, 29.9, 27.9, 13.9),
}
# Reference statures of the de Leva tables, mm (male 1741; female 1735, unverified
# per REFERENCES.md §2).
DE_LEVA_STATURE_MM = {"male": 1741.0, "female": 1735.0}

BILATERAL = ("upper_arm", "forearm", "hand", "thigh", "shank", "foot")


def de_leva_table(sex: str) -> dict[str, Segment]:
    """The de Leva 1996 segment table for ``sex`` ('male' or 'female')."""
    return DE_LEVA_MALE if sex == "male" else DE_LEVA_FEMALE


# ANSUR II public data (US Army 2012): stature m, mass kg, biacromial breadth m.
ANSUR_II_PRESETS = {
    "male-p5": (1.648, 64.4, 0.384, "male"),
    "male-p50": (1.755, 84.6, 0.415, "male"),
    "male-p95": (1.870, 110.7, 0.447, "male"),
    "female-p5": (1.525, 51.3, 0.335, "female"),
    "female-p50": (1.626, 66.8, 0.365, "female"),
    "female-p95": (1.740, 87.1, 0.396, "female"),
}

# Plausible adult ranges accepted by the builder: ANSUR II P5-P95 (above) with a wide margin.
STATURE_RANGE_M = (1.40, 2.10)
MASS_RANGE_KG = (35.0, 160.0)
SEXES = ("male", "female")
