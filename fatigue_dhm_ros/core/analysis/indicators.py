"""Numerics on a recorded run: what fatigue changed in posture, moments and the hand path.

Everything here works on plain arrays or a :class:`~fatigue_dhm_ros.core.bagio.rundata.RunData`
(duck-typed: ``times``, ``q``, ``tau_cmd``, ``tau_des``, ``max_torque``,
``fatigued_max_torque``, ``fatigue_state``, ``base``, ``task_errors``, ``coordinates``,
``tasks``, ``params``). No ROS imports.

Indicators follow what the literature on repetitive-work fatigue measures
(shared/REFERENCES.md §4): posture range and its drift (Fuller 2009: less shoulder
abduction, more girdle elevation, CoM shift away from the reaching arm; Dupuis 2021:
more trunk flexion/rotation), amplitude changes (Côté 2002), endpoint accuracy and
variability (Emery 2012).

Conventions: statistics over time use ``numpy.percentile`` with linear interpolation;
time windows are half-open ``[t0, t0 + length)`` from the first sample; angles are in
radians and torques in N·m unless a key says ``_deg``.
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

import numpy as np

from ...errors import FatigueDHMError
from ..config.params import ParameterError
from ..model import names
from ..model.human import HumanModel
from ..model.state import pinocchio_state

STAT_KEYS = ("min", "max", "p5", "p95", "mean", "std")
BIND_TOL = 0.01
"""|τ_cmd| within 1 % of the fatigued bound counts as binding."""
BIND_ATOL = 1e-9
"""Absolute slack (N·m) on the binding tests, so exact-zero bounds and round-off behave."""


class AnalysisError(FatigueDHMError, ValueError):
    """The run cannot be analysed as asked (too short, unknown coordinate, no human model)."""


# --------------------------------------------------------------------------- statistics

def range_stats(x: np.ndarray, axis: int = 0) -> dict[str, np.ndarray]:
    """min, max, 5th and 95th percentile, mean and std of ``x`` along ``axis``."""
    x = np.asarray(x, dtype=float)
    if x.shape[axis] == 0:
        raise AnalysisError("no samples to take statistics over")
    p5, p95 = np.percentile(x, [5.0, 95.0], axis=axis)
    return {"min": x.min(axis=axis), "max": x.max(axis=axis), "p5": p5, "p95": p95,
            "mean": x.mean(axis=axis), "std": x.std(axis=axis)}


def windows(times: np.ndarray, length: float) -> list[tuple[int, int, float, float]]:
    """Consecutive windows of ``length`` s: [(i0, i1, t0, t1)], samples ``i0:i1`` in [t0, t1).

    The last window may be shorter; empty windows (gaps in the bag) are skipped.
    """
    times = np.asarray(times, dtype=float)
    if not length > 0:
        raise AnalysisError(f"window length must be > 0 s, got {length}")
    if times.size == 0:
        return []
    t_start = times[0]
    # index of each sample's window; a tiny epsilon keeps k*dt on the boundary in window k
    idx = np.floor((times - t_start) / length + 1e-9).astype(int)
    out = []
    for k in np.unique(idx):
        sel = np.flatnonzero(idx == k)
        out.append((int(sel[0]), int(sel[-1]) + 1, float(t_start + k * length), float(t_start + (k + 1) * length)))
    return out


def windowed_stats(times: np.ndarray, x: np.ndarray, length: float) -> dict[str, Any]:
    """``range_stats`` of ``x`` (T, ...) per window: {"t0": (W,), "t1": (W,), "n": (W,), key: (W, ...)}."""
    wins = windows(times, length)
    out: dict[str, Any] = {"t0": np.array([w[2] for w in wins]), "t1": np.array([w[3] for w in wins]),
                           "n": np.array([w[1] - w[0] for w in wins])}
    per = [range_stats(np.asarray(x)[i0:i1]) for i0, i1, _, _ in wins]
    for key in STAT_KEYS:
        out[key] = np.array([p[key] for p in per])
    return out


def default_window(times: np.ndarray) -> float:
    """A tenth of the run's duration (at least one sample period)."""
    times = np.asarray(times, dtype=float)
    if times.size < 2:
        raise AnalysisError(f"a run needs at least 2 samples, has {times.size}")
    dt = float(np.median(np.diff(times)))
    return max((times[-1] - times[0] + dt) / 10.0, dt)


def early_late_masks(times: np.ndarray, window: float) -> tuple[np.ndarray, np.ndarray]:
    """Boolean masks of the first ``window`` s and the last ``window`` s of the run."""
    times = np.asarray(times, dtype=float)
    eps = 1e-9 * max(1.0, abs(times[-1]))
    early = times < times[0] + window - eps
    late = times > times[-1] - window + eps
    if not early.any():
        early[0] = True
    if not late.any():
        late[-1] = True
    return early, late


# --------------------------------------------------------------------------- posture / moments

def coordinate_ranges(times: np.ndarray, x: np.ndarray, window: float | None = None) -> dict[str, Any]:
    """Over the run and per window: {"overall": stats (36,), "windows": windowed stats (W, 36)}."""
    out = {"overall": range_stats(x)}
    if window is not None:
        out["windows"] = windowed_stats(times, x, window)
    return out


def posture_ranges(run, window: float | None = None) -> dict[str, Any]:
    """Ranges of the joint angles q (rad) over the run and per window."""
    return coordinate_ranges(run.times, run.q, window)


def moment_ranges(run, window: float | None = None) -> dict[str, Any]:
    """Ranges of the applied joint moments τ_cmd (N·m) over the run and per window."""
    return coordinate_ranges(run.times, run.tau_cmd, window)


# --------------------------------------------------------------------------- fatigue

def capacity(fatigue_state: np.ndarray) -> np.ndarray:
    """(T, 36, 2, 3) compartments -> (T, 36, 2) remaining capacity 1 − MF."""
    return 1.0 - np.asarray(fatigue_state)[..., 2]


def fatigued_coordinates(run, threshold: float = 1e-3) -> list[int]:
    """Indices of coordinates whose MF exceeds ``threshold`` in either direction at some time."""
    mf = np.asarray(run.fatigue_state)[..., 2]
    return [int(i) for i in np.flatnonzero((mf > threshold).any(axis=(0, 2)))]


def configured_fatigue_coordinates(run) -> list[str]:
    """The run's ``fatigue.coordinates`` parameter (known coordinate names only), or []."""
    val = getattr(run, "params", {}).get("fatigue.coordinates", [])
    if isinstance(val, str):
        val = [val]
    return [c for c in val if c in run.coordinates]


def binding_mask(tau_cmd: np.ndarray, tau_des: np.ndarray, bound: np.ndarray,
                 tol: float = BIND_TOL, atol: float = BIND_ATOL) -> np.ndarray:
    """(T, n, 2) where the fatigued bound binds, per direction (positive, negative).

    Direction d (+1 or −1) binds at a sample when the applied torque is within ``tol``
    of the fatigued bound, ``d·τ_cmd ≥ (1 − tol)·bound_d``, while the nominal demand
    asks for more, ``d·τ_des > d·τ_cmd``.
    """
    tau_cmd = np.asarray(tau_cmd, dtype=float)
    tau_des = np.asarray(tau_des, dtype=float)
    bound = np.asarray(bound, dtype=float)
    out = np.zeros(bound.shape, dtype=bool)
    for j, d in enumerate((1.0, -1.0)):
        at_bound = d * tau_cmd >= (1.0 - tol) * bound[..., j] - atol
        wants_more = d * tau_des > d * tau_cmd + atol
        out[..., j] = at_bound & wants_more
    return out


def _first_sustained(mask: np.ndarray, min_steps: int) -> int | None:
    """Index of the first sample that starts ``min_steps`` consecutive True samples."""
    run = 0
    for i, m in enumerate(mask):
        run = run + 1 if m else 0
        if run >= min_steps:
            return i - min_steps + 1
    return None


def binding_onsets(run, tol: float = BIND_TOL, min_steps: int = 1,
                   coordinates: Sequence[int] | None = None) -> list[dict[str, Any]]:
    """When each fatigued bound starts to bind, per coordinate and direction.

    Returns one entry per (coordinate, direction) that binds at least once (restricted to
    ``coordinates`` indices when given): coordinate, direction, ``onset_time`` (first
    sample of the first run of ≥ ``min_steps`` binding samples, None if there is none),
    ``first_time``, ``fraction`` of samples bound, ``episodes`` (runs of binding samples),
    and capacity and bound at onset.
    """
    mask = binding_mask(run.tau_cmd, run.tau_des, run.fatigued_max_torque, tol)
    cap = capacity(run.fatigue_state)
    idx = range(mask.shape[1]) if coordinates is None else coordinates
    out: list[dict[str, Any]] = []
    for i in idx:
        for j, direction in enumerate(names.DIRECTIONS):
            m = mask[:, i, j]
            if not m.any():
                continue
            onset = _first_sustained(m, max(1, int(min_steps)))
            first = int(np.argmax(m))
            episodes = int(m[0]) + int(np.count_nonzero(m[1:] & ~m[:-1]))
            k = first if onset is None else onset
            out.append({
                "coordinate": run.coordinates[i], "direction": direction,
                "onset_time": None if onset is None else float(run.times[onset]),
                "first_time": float(run.times[first]),
                "fraction": float(m.mean()), "episodes": episodes,
                "capacity_at_onset": float(cap[k, i, j]),
                "bound_at_onset": float(run.fatigued_max_torque[k, i, j]),
                "nominal_max_at_onset": float(run.max_torque[k, i, j]),
            })
    out.sort(key=lambda e: (e["onset_time"] is None, e["onset_time"] or 0.0, e["first_time"]))
    return out


# --------------------------------------------------------------------------- kinematics

def human_from_params(params: Mapping[str, Any]):
    """Build the run's human model from its ``human.*`` parameters (stature, mass, sex or preset).

    AnalysisError when the bag recorded none: the analysis never guesses the operator.
    """
    human = {k: v for k, v in params.items() if k.startswith("human.")}
    if not human:
        raise AnalysisError("bag parameters have no human.stature/human.mass/human.sex: "
                            "cannot build the human model for forward kinematics")
    try:
        return HumanModel.from_params(human)
    except ParameterError as exc:
        raise AnalysisError(f"cannot build the human model from the bag parameters: {exc}") from None


def pinocchio_configuration(human, q36: np.ndarray, base: np.ndarray) -> np.ndarray:
    """Pinocchio q (nq,) of ``human`` from the 36 coordinates and the base pose (x y z qx qy qz qw ...)."""

    return pinocchio_state(human, q36, np.zeros(len(q36)), base)[0]


def body_trajectories(run, human=None, frames: Sequence[str] = (names.grip_frame("r"),)) -> dict[str, np.ndarray]:
    """World positions (T, 3) of ``frames`` and of the whole-body CoM (key ``"com"``).

    Forward kinematics with pinocchio on the model built from the run's parameters
    (or ``human`` when given).
    """
    import pinocchio as pin

    human = human if human is not None else human_from_params(run.params)
    model = human.model
    data = model.createData()
    fids = {}
    for f in frames:
        if not model.existFrame(f):
            raise AnalysisError(f"human model has no frame '{f}'")
        fids[f] = model.getFrameId(f)
    out = {f: np.zeros((len(run.times), 3)) for f in frames}
    out["com"] = np.zeros((len(run.times), 3))
    for k in range(len(run.times)):
        qp = pinocchio_configuration(human, run.q[k], run.base[k])
        pin.framesForwardKinematics(model, data, qp)
        for f, fid in fids.items():
            out[f][k] = data.oMf[fid].translation
        out["com"][k] = pin.centerOfMass(model, data, qp, False)
    return out


def envelope(times: np.ndarray, points: np.ndarray, window: float | None = None) -> dict[str, Any]:
    """Envelope of a (T, 3) trajectory: per-axis stats, extent (max − min), p5–p95 extent,
    path length, and per-window stats and path length."""
    points = np.asarray(points, dtype=float)
    st = range_stats(points)
    out: dict[str, Any] = {"overall": st, "extent": st["max"] - st["min"], "extent_p5_p95": st["p95"] - st["p5"],
                           "path_length": float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())}
    if window is not None:
        w = windowed_stats(times, points, window)
        w["path_length"] = np.array([
            np.linalg.norm(np.diff(points[i0:i1], axis=0), axis=1).sum() for i0, i1, _, _ in windows(times, window)])
        out["windows"] = w
    return out


# --------------------------------------------------------------------------- early vs late

def early_late(times: np.ndarray, x: np.ndarray, window: float) -> dict[str, np.ndarray]:
    """Means of ``x`` (T, ...) in the first and last ``window`` s and their difference late − early."""
    early, late = early_late_masks(times, window)
    x = np.asarray(x, dtype=float)
    e, la = x[early].mean(axis=0), x[late].mean(axis=0)
    return {"early": e, "late": la, "diff": la - e, "early_std": x[early].std(axis=0), "late_std": x[late].std(axis=0)}


def ranked(diff: np.ndarray, labels: Sequence[str], top: int = 5, scale: np.ndarray | None = None,
           min_abs: float = 1e-9) -> list[dict]:
    """Labels sorted by |diff| (or |diff| / scale), largest first, at most ``top``; changes with
    |diff| ≤ ``min_abs`` (round-off, unchanged coordinates) are left out."""
    diff = np.asarray(diff, dtype=float)
    key = np.abs(diff) if scale is None else np.abs(diff) / np.maximum(np.asarray(scale, dtype=float), 1e-12)
    order = [i for i in np.argsort(-key, kind="stable") if abs(diff[i]) > min_abs]
    return [{"coordinate": labels[i], "diff": float(diff[i]), "score": float(key[i])} for i in order[:top]]


def fatigue_changes(run, window: float, trajectories: Mapping[str, np.ndarray] | None = None,
                    top: int = 5) -> dict[str, Any]:
    """Early-versus-late comparison of what fatigue changed.

    Posture (q), moments (τ_cmd), capacity per coordinate and direction, task errors,
    and (with ``trajectories`` from :func:`body_trajectories`) hand and CoM positions.
    Moments are ranked by change relative to the early mean nominal maximum of the
    coordinate (sum of both directions / 2), so large and small joints compare.
    """
    t = run.times
    out: dict[str, Any] = {"window_s": float(window)}
    out["q"] = early_late(t, run.q, window)
    out["tau_cmd"] = early_late(t, run.tau_cmd, window)
    out["capacity"] = early_late(t, capacity(run.fatigue_state), window)
    out["fatigued_max_torque"] = early_late(t, run.fatigued_max_torque, window)
    nominal = early_late(t, run.max_torque, window)["early"].mean(axis=1)
    out["most_changed_posture"] = ranked(out["q"]["diff"], run.coordinates, top)
    out["most_changed_moment"] = ranked(out["tau_cmd"]["diff"], run.coordinates, top, scale=nominal)
    if np.asarray(run.task_errors).size:
        err = np.linalg.norm(run.task_errors, axis=-1)  # (T, nt)
        out["task_error_norm"] = early_late(t, err, window)
    for key, pts in (trajectories or {}).items():
        out[key] = early_late(t, pts, window)
    return out


# --------------------------------------------------------------------------- variability

def variability(run, window: float, trajectories: Mapping[str, np.ndarray] | None = None) -> dict[str, Any]:
    """Movement-variability indicators, early versus late and per window.

    - ``q_std``: per-coordinate SD of the joint angle in each window (W, 36); the
      ``q_std_ratio`` late/early (1 = unchanged; NaN where the early SD is 0).
    - ``q_range``: per-coordinate p95 − p5 amplitude per window (W, 36) (Côté 2002:
      amplitude redistribution across joints).
    - per trajectory (``grip_r``, ``com``): the SD of the position per window (W, 3), its
      norm (W,) (endpoint variability, Emery 2012), and early/late values.
    - ``task_error_rms``: RMS of each task error norm per window (W, nt) (accuracy).
    """
    t = run.times
    wins = windows(t, window)
    out: dict[str, Any] = {"window_s": float(window), "t0": np.array([w[2] for w in wins]),
                           "t1": np.array([w[3] for w in wins])}
    q = np.asarray(run.q)
    q_std = np.array([q[i0:i1].std(axis=0) for i0, i1, _, _ in wins])
    q_rng = np.array([np.subtract(*np.percentile(q[i0:i1], [95, 5], axis=0)) for i0, i1, _, _ in wins])
    out["q_std"], out["q_range"] = q_std, q_rng
    early, late = early_late_masks(t, window)
    e_sd, l_sd = q[early].std(axis=0), q[late].std(axis=0)
    with np.errstate(divide="ignore", invalid="ignore"):
        out["q_std_ratio"] = np.where(e_sd > 0, l_sd / np.where(e_sd > 0, e_sd, 1.0), np.nan)
    out["q_std_early"], out["q_std_late"] = e_sd, l_sd
    for key, pts in (trajectories or {}).items():
        pts = np.asarray(pts)
        sd = np.array([pts[i0:i1].std(axis=0) for i0, i1, _, _ in wins])
        out[f"{key}_std"] = sd
        out[f"{key}_std_norm"] = np.linalg.norm(sd, axis=1)
        out[f"{key}_std_norm_early"] = float(np.linalg.norm(pts[early].std(axis=0)))
        out[f"{key}_std_norm_late"] = float(np.linalg.norm(pts[late].std(axis=0)))
    if np.asarray(run.task_errors).size:
        err = np.linalg.norm(run.task_errors, axis=-1)
        out["task_error_rms"] = np.array([np.sqrt((err[i0:i1] ** 2).mean(axis=0)) for i0, i1, _, _ in wins])
    return out


# --------------------------------------------------------------------------- summary

def _per_coord(stats: Mapping[str, np.ndarray], labels: Sequence[str], deg: bool = False) -> dict[str, dict]:
    f = (lambda v: math.degrees(v)) if deg else (lambda v: v)
    return {lab: {k: f(float(stats[k][i])) for k in STAT_KEYS} for i, lab in enumerate(labels)}


def _windows_per_coord(w: Mapping[str, np.ndarray], labels: Sequence[str], deg: bool = False) -> dict[str, Any]:
    conv = np.degrees if deg else (lambda a: a)
    return {"t0": w["t0"], "t1": w["t1"],
            "coordinates": {lab: {k: conv(w[k][:, i]) for k in STAT_KEYS} for i, lab in enumerate(labels)}}


def summarize(run, window: float | None = None, trajectories: Mapping[str, np.ndarray] | None = None,
              top: int = 5, min_bind_steps: int = 1) -> dict[str, Any]:
    """A JSON-ready summary of a run (see :func:`to_jsonable`); angles in degrees (``*_deg``)."""
    window = default_window(run.times) if window is None else float(window)
    labels = list(run.coordinates)
    post = posture_ranges(run, window)
    mom = moment_ranges(run, window)
    fat_idx = fatigued_coordinates(run)
    cap = capacity(run.fatigue_state)
    changes = fatigue_changes(run, window, trajectories, top)
    var = variability(run, window, trajectories)
    s: dict[str, Any] = {
        "bag": str(getattr(run, "path", "")),
        "n_samples": int(len(run.times)),
        "t_start": float(run.times[0]), "t_end": float(run.times[-1]),
        "dt": float(np.median(np.diff(run.times))) if len(run.times) > 1 else None,
        "window_s": window,
        "coordinates": labels,
        "human": {k.split(".", 1)[1]: v for k, v in getattr(run, "params", {}).items() if k.startswith("human.")},
        "posture_deg": {"overall": _per_coord(post["overall"], labels, deg=True),
                        "windows": _windows_per_coord(post["windows"], labels, deg=True)},
        "moments_Nm": {"overall": _per_coord(mom["overall"], labels),
                       "windows": _windows_per_coord(mom["windows"], labels)},
        "fatigue": {
            "fatigued_coordinates": [labels[i] for i in fat_idx],
            "configured_coordinates": configured_fatigue_coordinates(run),
            "final_capacity": {labels[i]: dict(zip(names.DIRECTIONS, map(float, cap[-1, i]))) for i in fat_idx},
            "min_capacity": {labels[i]: dict(zip(names.DIRECTIONS, map(float, cap[:, i].min(axis=0))))
                             for i in fat_idx},
        },
        "binding": binding_onsets(run, min_steps=min_bind_steps),
        "early_late": {
            "window_s": window,
            "posture_deg": {lab: {"early": math.degrees(changes["q"]["early"][i]),
                                  "late": math.degrees(changes["q"]["late"][i]),
                                  "diff": math.degrees(changes["q"]["diff"][i])} for i, lab in enumerate(labels)},
            "moments_Nm": {lab: {"early": float(changes["tau_cmd"]["early"][i]),
                                 "late": float(changes["tau_cmd"]["late"][i]),
                                 "diff": float(changes["tau_cmd"]["diff"][i])} for i, lab in enumerate(labels)},
            "most_changed_posture_deg": [dict(e, diff=math.degrees(e["diff"]), score=math.degrees(e["score"]))
                                         for e in changes["most_changed_posture"]],
            "most_changed_moment": changes["most_changed_moment"],
            "capacity": {labels[i]: {d: {"early": changes["capacity"]["early"][i, j],
                                         "late": changes["capacity"]["late"][i, j]}
                                     for j, d in enumerate(names.DIRECTIONS)} for i in fat_idx},
        },
        "variability": {
            "window_s": window, "t0": var["t0"], "t1": var["t1"],
            "q_std_deg_early": dict(zip(labels, np.degrees(var["q_std_early"]))),
            "q_std_deg_late": dict(zip(labels, np.degrees(var["q_std_late"]))),
            "q_std_ratio": dict(zip(labels, var["q_std_ratio"])),
            "q_range_p5_p95_deg_windows": {lab: np.degrees(var["q_range"][:, i]) for i, lab in enumerate(labels)},
        },
    }
    if "task_error_norm" in changes:
        tasks = list(getattr(run, "tasks", [])) or [f"task{i}" for i in range(run.task_errors.shape[1])]
        s["early_late"]["task_error_norm_m"] = {
            n: {"early": changes["task_error_norm"]["early"][i], "late": changes["task_error_norm"]["late"][i]}
            for i, n in enumerate(tasks)}
        s["variability"]["task_error_rms_m_windows"] = {n: var["task_error_rms"][:, i] for i, n in enumerate(tasks)}
    for key, pts in (trajectories or {}).items():
        env = envelope(run.times, pts, window)
        s.setdefault("trajectories_m", {})[key] = {
            "axes": list(names.TASK_FIELDS),
            "overall": {k: env["overall"][k] for k in STAT_KEYS},
            "extent": env["extent"], "extent_p5_p95": env["extent_p5_p95"], "path_length": env["path_length"],
            "windows": {"t0": env["windows"]["t0"], "t1": env["windows"]["t1"],
                        **{k: env["windows"][k] for k in ("min", "max", "p5", "p95", "mean")},
                        "path_length": env["windows"]["path_length"]},
            "early_mean": changes[key]["early"], "late_mean": changes[key]["late"], "diff": changes[key]["diff"],
        }
        s["variability"][f"{key}_std_norm_m"] = {"early": var[f"{key}_std_norm_early"],
                                                 "late": var[f"{key}_std_norm_late"],
                                                 "windows": var[f"{key}_std_norm"]}
    return to_jsonable(s)


def to_jsonable(obj: Any) -> Any:
    """numpy arrays/scalars -> lists/floats; NaN and inf -> None (JSON has neither)."""
    if isinstance(obj, Mapping):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, (np.bool_, bool)):
        return bool(obj)
    if isinstance(obj, (np.integer, int)):
        return int(obj)
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if math.isfinite(v) else None
    return obj
