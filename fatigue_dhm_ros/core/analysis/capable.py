"""Percent capable over time: the share of a population that can still do a task as prescribed.

The fatigue-aware counterpart of 3DSSPP's static "percent capable" (the share of a
population whose strength covers a posture's moments, Chaffin et al. 2006, Occupational
Biomechanics, ch. 6): here an operator is *capable at time t* while no stop criterion of
the task has been met by t — the task's own (``task.stop``, core/control/task_plan.py) and, where
the run has a perceived-exertion signal, a Borg CR-10 rating below :data:`BORG_STOP`.

Each operator gives one time to stop and whether it stopped (an *event*) or reached the
end of its run without stopping (the run's duration or the task's cycles: *right-censored*
at that time, since it could have gone on). The share capable is the Kaplan–Meier
estimate of the survival function of the time to stop (Kaplan & Meier 1958, J Am Stat
Assoc 53:457), computed by ``scipy.stats.ecdf`` of a ``scipy.stats.CensoredData``; with
no censoring it is the empirical share of operators not yet stopped.

:func:`time_below` is the time at which the share first falls below a level (90 %, 75 %;
"90 % of the population keep the task up for t_90"); :func:`bootstrap` its percentile
bootstrap confidence interval over operators (Efron & Tibshirani 1993, ch. 13): the
operators are resampled with replacement :data:`N_RESAMPLES` times from a seeded
generator, the curve and the time re-estimated on each resample, and the CI is the
(α/2, 1 − α/2) quantiles of those times (each resample's curve by :func:`product_limit`,
the same estimator in numpy). A resample whose curve never falls below the level
within its runs has no such time (the level is reached after the longest run); it counts
as +∞, so an upper bound of None says "beyond the longest run". Hand-written rather than
``scipy.stats.bootstrap``, which needs a finite statistic for every resample.

The input is a list of :class:`OperatorStop`; :func:`operator_stop` makes one from a
run's task stop, its duration and an optional exertion series (times, Borg ratings): a
study whose runs carry exertion (``signals.npz`` ``exertion``) plugs in without other changes.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any, Mapping, Sequence

import numpy as np
from scipy import stats

BORG_STOP = 8.0
"""Borg CR-10 rating at which the Côté-lab pointing protocols stop (Fuller et al. 2009;
Savin 2019 thesis §5.1.1; Bouffard et al. 2018): an operator at or above it is no longer capable."""
LEVELS = (0.9, 0.75)
"""Shares whose crossing times the summary gives (90 % and 75 % capable)."""
P5_LEVEL = 0.95
"""The 5th-percentile operator's time to stop is when the share capable falls below 95 %."""
N_RESAMPLES = 2000
"""Bootstrap resamples of the confidence intervals (Efron & Tibshirani 1993 suggest >= 1000 for
percentile intervals)."""
CONFIDENCE = 0.95


class CapableError(ValueError):
    """Times to stop that do not make a curve (none, negative, not finite)."""


@dataclass(frozen=True)
class OperatorStop:
    """One operator's time to stop, s; ``stopped`` False: right-censored there (it had not stopped)."""

    run: str
    time_s: float
    stopped: bool
    reason: str
    sex: str = ""
    operator: str = ""

    def as_dict(self) -> dict:
        return asdict(self)


def exertion_stop(times: np.ndarray, exertion: np.ndarray, threshold: float = BORG_STOP) -> float | None:
    """First time the exertion rating reaches ``threshold``; None when it never does."""
    hit = np.flatnonzero(np.asarray(exertion, dtype=float) >= threshold)
    return float(np.asarray(times, dtype=float)[hit[0]]) if len(hit) else None


def operator_stop(run: str, end_s: float, task_stop_reason: str | None, *, sex: str = "", operator: str = "",
                  exertion: tuple[np.ndarray, np.ndarray] | None = None,
                  exertion_at: float | None = None) -> OperatorStop:
    """The stop of one run that ended at ``end_s``: by the task's stop criterion when
    ``task_stop_reason`` is given, else right-censored at its end; an ``exertion`` series
    (times, Borg CR-10) that reaches :data:`BORG_STOP` earlier stops it there, as does
    ``exertion_at`` (the time it reached it, when known without a series)."""
    at = exertion_stop(*exertion) if exertion is not None else exertion_at
    if at is not None and (task_stop_reason is None or at < end_s):
        return OperatorStop(run, at, True, f"exertion: Borg CR-10 reached {BORG_STOP:g}", sex, operator)
    if task_stop_reason is not None:
        return OperatorStop(run, float(end_s), True, task_stop_reason, sex, operator)
    return OperatorStop(run, float(end_s), False, "censored: the run ended without a stop", sex, operator)


def _arrays(stops: Sequence[OperatorStop]) -> tuple[np.ndarray, np.ndarray]:
    if not stops:
        raise CapableError("no operator to make a curve of")
    t = np.array([s.time_s for s in stops], dtype=float)
    if not np.all(np.isfinite(t)) or np.any(t < 0):
        raise CapableError(f"times to stop must be finite and >= 0, got {t[~(np.isfinite(t) & (t >= 0))][:3]}")
    return t, np.array([s.stopped for s in stops], dtype=bool)


def kaplan_meier(times: np.ndarray, stopped: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(event times, share capable just after each): the Kaplan–Meier step function, which
    is 1 before the first event time (scipy.stats.ecdf, sf)."""
    times, stopped = np.asarray(times, dtype=float), np.asarray(stopped, dtype=bool)
    if not stopped.any():
        return np.zeros(0), np.zeros(0)
    data = stats.CensoredData(uncensored=times[stopped], right=times[~stopped])
    sf = stats.ecdf(data).sf
    t, share = np.asarray(sf.quantiles, dtype=float), np.asarray(sf.probabilities, dtype=float)
    events = np.isin(t, times[stopped])          # scipy also lists the censoring times (no step there)
    return t[events], share[events]


def product_limit(times: np.ndarray, stopped: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The same step function by the product-limit formula in numpy, S(t) = Π (1 − d_i / n_i)
    over the event times t_i <= t (n_i at risk: time >= t_i, so a run censored at t_i is
    still at risk there): the bootstrap's estimator (some 30 times faster than scipy's for
    40 operators), checked against :func:`kaplan_meier` in test/test_capable.py."""
    times, stopped = np.asarray(times, dtype=float), np.asarray(stopped, dtype=bool)
    t = np.unique(times[stopped])
    if not len(t):
        return np.zeros(0), np.zeros(0)
    ordered = np.sort(times)
    at_risk = len(times) - np.searchsorted(ordered, t, side="left")
    events = np.sort(times[stopped])
    d = np.searchsorted(events, t, side="right") - np.searchsorted(events, t, side="left")
    return t, np.cumprod(1.0 - d / at_risk)


def share_at(curve: tuple[np.ndarray, np.ndarray], t: float) -> float:
    """The share capable at time ``t`` (right-continuous: an operator stopping at t is not)."""
    times, share = curve
    k = np.searchsorted(times, t, side="right")
    return 1.0 if k == 0 else float(share[k - 1])


def time_below(curve: tuple[np.ndarray, np.ndarray], level: float, *, strict: bool = True) -> float | None:
    """The first time the share capable is below ``level`` (``strict`` False: at or below it,
    as the Kaplan–Meier median is defined); None when it never is."""
    times, share = curve
    hit = np.flatnonzero(share < level - 1e-12 if strict else share <= level + 1e-12)
    return float(times[hit[0]]) if len(hit) else None


def bootstrap(times: np.ndarray, stopped: np.ndarray, levels: Sequence[float], *, n_resamples: int = N_RESAMPLES,
              seed: int = 0, confidence: float = CONFIDENCE) -> dict[float, dict[str, Any]]:
    """Percentile bootstrap CI of :func:`time_below` for each level (module doc): {level:
    {low, high (None: beyond the longest run), beyond_fraction}}."""
    rng = np.random.default_rng(seed)
    n = len(times)
    draws = {lv: np.empty(n_resamples) for lv in levels}
    for b in range(n_resamples):
        idx = rng.integers(0, n, n)
        curve = product_limit(times[idx], stopped[idx])
        for lv in levels:
            t = time_below(curve, lv)
            draws[lv][b] = np.inf if t is None else t
    alpha = 1.0 - confidence
    out = {}
    for lv, d in draws.items():
        lo, hi = np.quantile(d, [alpha / 2, 1 - alpha / 2], method="inverted_cdf")
        out[lv] = {"low": None if np.isinf(lo) else float(lo), "high": None if np.isinf(hi) else float(hi),
                   "beyond_fraction": float(np.mean(np.isinf(d)))}
    return out


def _pct(level: float) -> str:
    return f"{100 * level:g}"


def capable_summary(stops: Sequence[OperatorStop], *, levels: Sequence[float] = LEVELS, n_resamples: int = N_RESAMPLES,
                    seed: int = 0, confidence: float = CONFIDENCE) -> dict[str, Any]:
    """The JSON of percent capable over time (docs/reference/study-format.md ``capable``).
    The stops are taken in order of time and run id, so the same runs give the same
    bootstrap intervals in whatever order they come (a study's runs, its bags)."""
    stops = sorted(stops, key=lambda s: (s.time_s, s.run))
    times, stopped = _arrays(stops)
    curve = kaplan_meier(times, stopped)
    all_levels = sorted({*levels, P5_LEVEL}, reverse=True)
    ci = bootstrap(times, stopped, all_levels, n_resamples=n_resamples, seed=seed, confidence=confidence)
    thresholds = {}
    for lv in all_levels:
        thresholds[_pct(lv)] = {"level": lv, "time_s": time_below(curve, lv), "ci_low_s": ci[lv]["low"],
                                "ci_high_s": ci[lv]["high"], "resamples_beyond": ci[lv]["beyond_fraction"]}
    return {
        "operators": len(stops), "stopped": int(stopped.sum()), "censored": int((~stopped).sum()),
        "longest_run_s": float(times.max()),
        "curve": {"time_s": [0.0, *curve[0].tolist()], "share": [1.0, *curve[1].tolist()]},
        "thresholds": thresholds,
        "p5_operator_s": thresholds[_pct(P5_LEVEL)],
        "bootstrap": {"method": "percentile bootstrap over operators", "resamples": n_resamples, "seed": seed,
                      "confidence": confidence},
        "estimator": "Kaplan-Meier (scipy.stats.ecdf of CensoredData); runs that ended without a stop are "
                     "right-censored at their end",
        "stop_rule": f"the task's stop criterion; with an exertion signal also Borg CR-10 >= {BORG_STOP:g}",
        "stops": [s.as_dict() for s in stops],
    }


def time_to_stop_stats(stops: Sequence[OperatorStop]) -> dict[str, Any]:
    """Per sex ('all' too): n, stopped, censored, mean, SD, p5/p25/p50/p75/p95 of the times to
    stop (a censored run counts with its end: a lower bound, said by ``censored``), and the
    Kaplan–Meier median (None: half the group never stopped)."""
    out: dict[str, Any] = {}
    groups = {"all": list(stops)}
    for s in stops:
        groups.setdefault(s.sex or "unknown", []).append(s)
    for name, group in groups.items():
        t, ev = _arrays(group)
        pct = np.percentile(t, (5, 25, 50, 75, 95))
        out[name] = {"n": len(t), "stopped": int(ev.sum()), "censored": int((~ev).sum()),
                     "mean_s": float(t.mean()), "sd_s": float(t.std(ddof=1)) if len(t) > 1 else None,
                     **{f"p{q}_s": float(v) for q, v in zip((5, 25, 50, 75, 95), pct)},
                     "km_median_s": time_below(kaplan_meier(t, ev), 0.5, strict=False)}
    return out


def stops_of_summary(doc: Mapping[str, Any]) -> list[OperatorStop]:
    """The stops a summary.json holds (``capable.stops``)."""
    return [OperatorStop(**s) for s in doc.get("capable", {}).get("stops", [])]
