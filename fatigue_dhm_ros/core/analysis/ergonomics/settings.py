"""``ergonomics.*`` parameters: the judgement thresholds the methods leave to the observer,
the activity and coupling scores, read and checked like every other section.

Every key, its default and the reason for it: docs/guide/ergonomics.md ("Parameters").
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any, Mapping

from ...config.params import ParamReader
from .tables import REBA_COUPLING

PREFIX = "ergonomics"
TRISTATE = ("auto", "true", "false")


@dataclass(frozen=True)
class ErgonomicsSettings:
    """Thresholds (degrees, metres, fractions) and task factors of one assessment."""

    neutral_deg: float = 5.0          # |angle| within this counts as neutral / upright / not extended
    flag_deg: float = 10.0            # twist, side-bend, wrist deviation "clearly visible" (EN 1005-4)
    abduction_deg: float = 20.0       # upper arm abducted: arm out of the trunk's sagittal plane
    shoulder_raise_deg: float = 10.0  # shoulder raised: sternoclavicular elevation above this
    arm_rotation_deg: float = 45.0    # REBA "arm rotated": |humeral rotation| above this
    wrist_twist_end_deg: float = 60.0  # wrist twist "at or near the end of range": |pro_sup| above
    out_to_side_m: float = 0.10       # lower arm "out to the side": hand lateral of the shoulder by this
    balanced_fraction: float = 0.3    # RULA legs balanced: each foot carries at least this share
    support_fraction: float = 0.1     # REBA bilateral weight bearing: each foot at least this share
    arm_supported: bool = False       # upper arm supported or person leaning (−1)
    coupling: str = "good"            # REBA coupling: good, fair, poor, unacceptable
    static: str = "auto"              # posture held > 1 min: auto (no task cycles and run > 60 s)
    repeated: str = "auto"            # action repeated ≥ 4/min: auto (task cycles per minute)
    rapid_changes: bool = False       # REBA: rapid large-range changes or unstable base (+1)
    shock: bool = False               # load with shock or rapid build-up
    frequency_per_min: float = -1.0   # movement frequency for EN 1005-4; < 0: from the task cycles
    sides: str = "auto"               # arms assessed: auto (those with a hand task or load), r, l, both

    @classmethod
    def from_params(cls, flat: Mapping[str, Any]) -> "ErgonomicsSettings":
        r = ParamReader(flat, PREFIX)
        d = cls()
        kw: dict[str, Any] = {}
        for name in ("neutral_deg", "flag_deg", "abduction_deg", "shoulder_raise_deg", "arm_rotation_deg",
                     "wrist_twist_end_deg"):
            kw[name] = r.number(name, getattr(d, name), minimum=0.0, maximum=180.0)
        kw["out_to_side_m"] = r.number("out_to_side_m", d.out_to_side_m, minimum=0.0, maximum=2.0)
        for name in ("balanced_fraction", "support_fraction"):
            kw[name] = r.number(name, getattr(d, name), minimum=0.0, maximum=0.5)
        for name in ("arm_supported", "rapid_changes", "shock"):
            kw[name] = r.boolean(name, getattr(d, name))
        kw["coupling"] = r.string("coupling", d.coupling, choices=tuple(REBA_COUPLING))
        for name in ("static", "repeated"):
            kw[name] = str(_tristate(r, name, getattr(d, name)))
        kw["sides"] = r.string("sides", d.sides, choices=("auto", "r", "l", "both"))
        kw["frequency_per_min"] = r.number("frequency_per_min", d.frequency_per_min, minimum=-1.0, maximum=1000.0)
        r.check_no_unknown()       # the known keys are those read above
        return cls(**kw)

    def to_params(self) -> dict[str, Any]:
        """The settings as flat ``ergonomics.*`` parameters (what produced a report)."""
        return {f"{PREFIX}.{f.name}": getattr(self, f.name) for f in fields(self)}


def _tristate(r: ParamReader, name: str, default: str) -> str:
    if r.has(name) and isinstance(r.raw(name), bool):
        return "true" if r.boolean(name) else "false"
    return r.string(name, default, choices=TRISTATE)


def resolve_tristate(value: str, auto: bool) -> bool:
    """'true'/'false' as given, 'auto' -> ``auto``."""
    return auto if value == "auto" else value == "true"
