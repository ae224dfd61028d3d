"""The strength table: every row of core/model/strength_sources.py against its source.

:func:`evaluate_check` computes Γ_max the way the source measured it (isometric at the
source's angle, or the largest Γ_max over the isokinetic range at the source's speed)
for the ANSUR II 50th-percentile man or woman, and compares it with the published value.
:func:`markdown` renders docs/reference/strength-table.md up to its hand-kept search-log appendix
(:func:`document` keeps the appendix; test/test_strength.py keeps the file equal to it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import names
from . import strength_sources as src
from .strength import StrengthModel


@dataclass(frozen=True)
class CheckResult:
    row: src.Row
    check: src.Check
    model: float          # N·m
    low: float            # N·m: source value − spread (or the range's low end)
    high: float
    centre: float         # N·m: the source's value (range: its midpoint)

    @property
    def passes(self) -> bool:
        return self.low - 1e-9 <= self.model <= self.high + 1e-9

    @property
    def ratio(self) -> float:
        return self.model / self.centre


def p50_model(sex: str, params: dict | None = None) -> StrengthModel:
    m, h = src.ANSUR_P50[sex]
    return StrengthModel.from_params(params or {}, m, h, sex)


def measured_torque(model: StrengthModel, coord: str, direction: int, check: src.Check) -> float:
    """Γ_max of ``coord``'s right side (or the axial coordinate) under the check's condition,
    through :meth:`StrengthModel.max_torque` (all other coordinates at 0)."""
    name = coord if coord in names.COORDINATES else f"{coord}_r"
    i = names.COORDINATES.index(name)
    w = math.radians(check.speed_deg_s) * (1.0 if direction == 0 else -1.0)
    if check.rom_deg is not None:
        angles = np.radians(np.arange(check.rom_deg[0], check.rom_deg[1] + 0.5, 1.0))
    else:
        angles = [math.radians(check.angle_deg or 0.0)]
    best = 0.0
    for a in angles:
        q, qd = np.zeros(36), np.zeros(36)
        q[i], qd[i] = a, w
        best = max(best, float(model.max_torque(q, qd)[i, direction]))
    return best


def evaluate_check(row: src.Row, check: src.Check, model: StrengthModel | None = None) -> CheckResult:
    """The check's published value against Γ_max of ``model`` (default: the ANSUR P50 operator of
    the check's sex, or an operator of the source's sample size when the check names one)."""
    if model is None:
        model = (p50_model(check.sex) if check.subject is None else
                 StrengthModel.from_params({}, check.subject[0], check.subject[1], check.sex))
    mass, stature = model.mass, model.stature
    if check.harbo:
        centre = src.harbo_predict(check.harbo, check.sex, model.config.age, stature, mass)
        spread = src.HARBO[(check.harbo, check.sex)][4]
        low, high = centre - spread, centre + spread
    elif check.kind == "range":
        k = mass if check.per_kg else 1.0
        low, high = check.value[0] * k, check.value[1] * k
        centre = 0.5 * (low + high)
    else:
        k = mass if check.per_kg else 1.0
        centre = check.value * k
        low, high = centre - check.spread * k, centre + check.spread * k
    value = measured_torque(model, row.coord, row.direction, check)
    return CheckResult(row, check, value, low, high, centre)


def all_results() -> list[CheckResult]:
    models = {s: p50_model(s) for s in ("male", "female")}
    return [evaluate_check(r, c, models[c.sex] if c.subject is None else None) for r in src.ROWS for c in r.checks]


def _source_text(res: CheckResult) -> str:
    c = res.check
    if c.harbo:
        return f"{res.centre:.1f} ± {res.high - res.centre:.1f} (regression ± RSD)"
    if c.kind == "range":
        return f"{res.low:.1f}–{res.high:.1f} ({c.range_note})"
    return f"{res.centre:.1f} ± {res.high - res.centre:.1f}"


def _women_of_men_only_source(row: src.Row, dname: str, woman: StrengthModel) -> list[str]:
    """The P50 woman's value at each primary condition of a row whose source tested men only
    (no female primary check): there is no source value to compare, the scaling rule says how
    the women's row is made."""
    primary = [c for c in row.checks if c.primary]
    if not primary or any(c.sex == "female" for c in primary):
        return []
    return [f"| {row.coord} | {dname} | {c.condition} | ♀ | "
            f"{measured_torque(woman, row.coord, row.direction, c):.1f} | – (men only) | – | "
            f"no female source: {row.scaling} | {c.citation} |" for c in primary if c.subject is None]


def markdown() -> str:
    """docs/reference/strength-table.md."""
    models = {s: p50_model(s) for s in ("male", "female")}
    out = [
        "# Strength table: every Γ_max row against its source",
        "",
        "Generated from `fatigue_dhm_ros/core/model/strength_sources.py` by",
        "`fatigue_dhm_ros.core.model.strength_table.markdown()`; `test/test_strength.py` keeps this file",
        "equal to it and asserts every **primary** check. Model values are Γ_max of the ANSUR II",
        "50th-percentile man (84.6 kg, 1.755 m) or woman (66.8 kg, 1.626 m), age 30 y",
        "(`strength.age`), under the source's condition: isometric at the source's angle (other",
        "coordinates at 0), or isokinetic: the largest Γ_max over the source's range of motion",
        "at its speed, concentric, as a dynamometer reports peak torque. Harbo rows are",
        "compared with Harbo's regression for that subject ± its residual SD (RSD, the spread of",
        "individuals around the prediction); Šarabon rows with the pooled 95 % CI × body mass.",
        "Where the source gives no SD, a ±20 % stand-in (Harbo's RSD/mean for the shoulder) is",
        "used and marked. Cross-checks (not primary) compare a row with a second condition or",
        "source; a ✗ there is a disagreement between sources or shapes, reported, not hidden.",
        "",
        "Directions follow OpenSim signs: the positive name is the torque along +q.",
        "",
        "| coordinate | direction | condition | sex | model N·m | source N·m | model/source | "
        "check | source |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for row in src.ROWS:
        dname = src.DIRECTION_NAMES[row.coord][row.direction]
        if not any(c.primary for c in row.checks):
            pm = models["male"].isometric_peak()[models["male"].index[(row.coord, row.direction)], row.direction]
            pf = models["female"].isometric_peak()[models["female"].index[(row.coord, row.direction)],
                                                   row.direction]
            out.append(f"| {row.coord} | {dname} | peak (S) | ♂ / ♀ | {pm:.1f} / {pf:.1f} | – | – | "
                       f"**estimate**: {row.estimate} | {row.source} |")
        for c in row.checks:
            res = evaluate_check(row, c, models[c.sex] if c.subject is None else None)
            verdict = ("✓" if res.passes else "✗") + (" primary" if c.primary else " cross-check")
            sym = "♂" if c.sex == "male" else "♀"
            out.append(f"| {row.coord} | {dname} | {c.condition} | {sym} | {res.model:.1f} | "
                       f"{_source_text(res)} | {res.ratio:.2f} | {verdict} | {c.citation} |")
        out += _women_of_men_only_source(row, dname, models["female"])
    out += ["", "## Rows: source, population, scaling to the operator", "",
            "| coordinate | direction | built from | source population | scaling rule | estimate? |",
            "|---|---|---|---|---|---|"]
    for row in src.ROWS:
        dname = src.DIRECTION_NAMES[row.coord][row.direction]
        out.append(f"| {row.coord} | {dname} | {row.source} | {row.population} | {row.scaling} | "
                   f"{row.estimate or 'no'} |")
    out += _transcription_section(models) + _opensim_section(models["male"]) + _ivey_section(models["male"])
    return "\n".join(out) + "\n"


APPENDIX_HEADING = "## Appendix: search log"
"""The first line of the hand-kept appendix of docs/reference/strength-table.md: what was searched
for the estimated rows (not generated; it follows the generated table)."""


def document(current: str) -> str:
    """docs/reference/strength-table.md: :func:`markdown`, then the search-log appendix of ``current``
    (the file's present text) from its :data:`APPENDIX_HEADING` line on, unchanged."""
    start = current.find("\n" + APPENDIX_HEADING + "\n")
    if start < 0:
        raise ValueError(f"no line {APPENDIX_HEADING!r} in the strength-table document")
    return markdown() + current[start:]


def _transcription_section(models: dict) -> list[str]:
    """The cross-checks from the auto-rpg transcription (``src.TRANSCRIPTION_CHECKS``) that fail."""
    lines = ["", "## Cross-checks from the auto-rpg transcription: disagreements", "",
             "Danneskiold-Samsøe 2009 (shoulder, elbow at 60°, wrist, hip abduction/adduction, knee, ankle),",
             "Axelsson 2018 (forearm),",
             "Peleg 2025 (wrist deviation, concentric 90°/s), Vasavada, Li & Delp 2001 (neck, at C7-T1) and",
             "da Fonseca 2025 (foot inversion/eversion, concentric 30°/s), per kg of each cohort's mass, ±20 %",
             "stand-in; where no test angle is transcribed, at the row's peak. Failing (✗), model/source",
             "(reported, not tuned away):", ""]
    failed = []
    for row in src.ROWS:
        for c in row.checks:
            if c.primary or not ("auto-rpg" in c.citation or c.citation == src.DS2009_CITATION):
                continue
            res = evaluate_check(row, c, models[c.sex])
            if not res.passes:
                failed.append(f"- {row.coord} {src.DIRECTION_NAMES[row.coord][row.direction]} "
                              f"{'♂' if c.sex == 'male' else '♀'}: {res.model:.1f} against {res.centre:.1f} "
                              f"N·m ({res.ratio:.2f}), {c.condition}; {c.citation.split(' (')[0]}")
    return lines + (failed or ["- none."])


def _opensim_section(male: StrengthModel) -> list[str]:
    """Where the arm26 backend (``strength.backend: opensim``) and the analytic elbow differ,
    for the P50 man (arm26's own size: its moments are used unscaled there)."""
    i = male.index[("elbow_flex", 0)]
    lines = ["", "## Elbow: OpenSim arm26 backend against the analytic rows", "",
             "`strength.backend: opensim` replaces both elbow rows by arm26's maximum moments",
             "(six Thelen2003 muscles, a = 1, computed with OpenSim 4.6, shoulder at 0; scaled to",
             "the operator by Harbo's elbow-flexion regression). For the P50 man (factor 1):", "",
             "| elbow ° | flexion arm26 | flexion analytic (Harbo) | extension arm26 | extension analytic |",
             "|---|---|---|---|---|"]
    for a, fl, ex in zip(src.ARM26_ANGLES_DEG, src.ARM26_FLEX, src.ARM26_EXT):
        q = np.zeros(36)
        q[i] = math.radians(a)
        g = male.max_torque(q, np.zeros(36))[i]
        lines.append(f"| {a:g} | {fl:.1f} | {g[0]:.1f} | {ex:.1f} | {g[1]:.1f} |")
    q = np.zeros(36)
    q[i] = math.pi / 2
    g90 = male.max_torque(q, np.zeros(36))[i]
    fl90, ex90 = src.ARM26_FLEX[3], src.ARM26_EXT[3]
    rsd = src.HARBO[("elbow_flex_iso", "male")][4]
    lines += ["", f"At 90° arm26's flexion is {fl90 / g90[0] - 1:+.0%} of Harbo's regression for the same man",
              f"({fl90:.1f} against {g90[0]:.1f} N·m; Harbo's RSD {rsd:.1f}) and its extension",
              f"{ex90 / g90[1] - 1:+.0%} of the analytic row ({ex90:.1f} against {g90[1]:.1f} N·m). The analytic",
              "extension row converts Harbo's isokinetic 60°/s value to isometric with the Gymnast",
              "elbow velocity factor (0.79 at 60°/s); Harbo's own flexion pair (isometric 50.9, isokinetic",
              "51.0 N·m, sample means) suggests a factor near 1 at that speed (the flexion cross-check",
              "above fails for that reason), so the analytic extension may be high by up to 25 %.",
              "arm26's moments also change with shoulder elevation (biarticular biceps and triceps",
              "long heads), which the analytic rows ignore."]
    return lines


def _ivey_section(male: StrengthModel) -> list[str]:
    peaks = {(c, j): male.isometric_peak()[male.index[(c, j)], j]
             for c in ("arm_flex", "arm_add", "arm_rot") for j in (0, 1)}
    order = sorted(peaks, key=peaks.get, reverse=True)
    named = ", ".join(f"{src.DIRECTION_NAMES[c][j]} {peaks[(c, j)]:.0f}" for c, j in order)
    return ["", "## Shoulder ranking (Ivey et al. 1985)", "",
            "Ivey: adduction > extension > flexion > abduction > internal > external rotation",
            "(isokinetic), IR:ER 3:2, extension:flexion 5:4, adduction:abduction 2:1.",
            f"Model peaks S (P50 man, N·m): {named}. Extension comes from Danneskiold-Samsøe 2009",
            "(isometric, whose own ext:flex is 91.9:63.0 = 1.46 in men, 43.5:30.0 = 1.45 in women),",
            "flexion from the dynamic-flexion study: the model's ext:flex is "
            f"{peaks[('arm_flex', 1)] / peaks[('arm_flex', 0)]:.2f}, not Ivey's 5:4; internal and external",
            "rotation come from the isometric strength-curve abstract (IR:ER 54.6:39.6 = 1.38:1 in its",
            "men, 24.7:20.4 = 1.21:1 in its women), not Ivey's isokinetic 3:2; adduction and abduction",
            "come from Harbo, whose own ratio is 83.1:59.5 = 1.4:1 isokinetic, not 2:1."]

