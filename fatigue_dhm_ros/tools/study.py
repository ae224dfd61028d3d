"""``fatigue-dhm study STUDY.yaml --out DIR``: many runs of one task on Ray, and their envelopes.

    fatigue-dhm study config/study_small.yaml --out out/study_small --workers 2
    fatigue-dhm study config/study_presets.yaml --out out/presets --address auto   # a `ray start` cluster

The study file is checked first (fatigue_dhm_ros/study/runner.py; a wrong key fails naming it, exit 2). Each
run not yet on disk becomes a Ray task (``max_retries``: a task whose worker dies is run
again; results are keyed by run id, so a retried run counts once) that simulates in-process
and returns its compact result; the driver writes DIR/runs/<id>/ atomically (so a cluster
needs no shared file system, except for bags, which workers record under DIR/runs). Every
node of a cluster needs this package importable. A failing run is recorded with its error and the
study goes on; a second invocation skips the finished runs. SIGINT (Ctrl-C), SIGTERM and SIGHUP
keep the finished runs, write the summary of what finished, cancel the pending runs and exit
128 + the signal (tools/stop_signals.py); a dead Ray system process does the same with one line
and exit 1 (tools/ray_health.py). Then DIR/summary.json (with each run's time to stop, its
distribution by sex, percent capable over time and the compensations), DIR/operators.csv,
DIR/envelopes.npz and the plots (docs/reference/study-format.md, docs/reference/cli.md). ``--n``, ``--seed`` and
``--max-duration`` replace the file's sample size, sample seed and run length for a quick look.
"""

from __future__ import annotations

import json
import os
import shutil
import sys
import time
from pathlib import Path

from ..errors import RunError, UsageError
from .ray_health import (
    RayDiedError,
    check_ray_alive,
    hold_ray_core_log_lines,
    mute_raylet_death_dump,
    quiet_ray_shutdown,
)
from .stop_signals import Stopped, stop_on_signals

TASK_RETRIES = 3


class RayStartError(RunError, RuntimeError):
    """ray.init failed (no cluster at the address, or a node that timed out starting): exit code 1."""


def register(sub) -> None:
    p = sub.add_parser("study", help="run a population study (operators × noise seeds × grid) on Ray",
                       description="Expand a study file into runs, execute each as a Ray task "
                                   "(in-process simulation), write DIR/runs/<id>/ per run and "
                                   "DIR/summary.json with population envelopes and plots.")
    p.add_argument("study", help="study file (ros__parameters YAML with a 'study' section)")
    p.add_argument("--out", required=True, help="output directory (re-use it to resume a study)")
    p.add_argument("--workers", type=int, default=None,
                   help="Ray worker processes on this machine (default: the number of cores)")
    p.add_argument("--address", default=None,
                   help="join an existing Ray cluster (`ray start --head`; 'auto' to find it)")
    p.add_argument("--n", type=int, default=None, metavar="N",
                   help="operators to sample (replaces study.population.n; a sampled population only)")
    p.add_argument("--seed", type=int, default=None,
                   help="seed of the operator sample (replaces study.population.seed)")
    p.add_argument("--max-duration", type=float, default=None, metavar="SECONDS",
                   help="longest run, s (replaces study.duration: every run's sim.duration; a task "
                        "with a stop criterion stops earlier)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--no-plots", action="store_true", help="summary only")
    p.set_defaults(func=run)


def start_ray(workers: int, address: str | None = None, attempts: int = 3, logging_level: str = "WARNING"):
    """ray.init on this machine with ``workers`` CPUs, or joining ``address``; a start that
    times out (Ray waits 30 s for its raylet, which a loaded machine can miss) is tried again
    up to ``attempts`` times; RayStartError after the last."""
    import ray

    for attempt in range(1, attempts + 1):
        try:
            if address:
                return ray.init(address=address, logging_level=logging_level)
            return ray.init(num_cpus=workers, include_dashboard=False, logging_level=logging_level)
        except Exception as exc:  # noqa: BLE001 - Ray raises bare Exception/ConnectionError
            ray.shutdown()
            if attempt == attempts:
                raise RayStartError(f"Ray did not start ({'address ' + address if address else 'local'}, "
                                    f"{attempts} attempts): {exc}") from exc


def _run_task(spec: dict, runs_dir: str) -> tuple[dict, dict, str | None]:
    """The body of one Ray task (module level: workers import it by name): the run's result
    and signals go back to the driver, which writes them; a bag is recorded under DIR/runs."""
    from ..threads import single_threaded_blas

    single_threaded_blas()
    from ..study.runner import bag_scratch, simulate_run

    bag = bag_scratch(runs_dir, spec)
    if bag is not None:
        bag.parent.mkdir(parents=True)
    result, signals = simulate_run(spec, bag)
    return result, signals, None if bag is None else str(bag)


def _short(result: dict) -> dict:
    keys = ("id", "operator", "seed", "grid", "status", "error", "wall_s", "steps", "sim_time_s",
            "steps_per_s", "binding_times", "stop", "bag")
    return {k: result.get(k) for k in keys}


def run_study(study, out: str | Path, workers: int | None = None, address: str | None = None,
              progress: bool = True, plots: bool = True) -> dict:
    """Run the study's missing runs on Ray and write the summary; returns the summary."""
    out = Path(out)
    runs_dir = out / "runs"
    runs_dir.mkdir(parents=True, exist_ok=True)
    for stale in [*runs_dir.glob(".tmp-*"), *runs_dir.glob(".bag-*")]:   # left by an interrupted study
        shutil.rmtree(stale, ignore_errors=True)
    from ..study.runner import read_result, write_run

    results: dict[str, dict] = {}
    for spec in study.runs:
        r = read_result(runs_dir, spec.id)
        if r is not None:
            results[spec.id] = r
    skipped = len(results)
    pending = [s for s in study.runs if s.id not in results]
    lost: dict[str, str] = {}
    t_start = time.perf_counter()
    init_s = 0.0
    interrupted: KeyboardInterrupt | None = None
    ray_died: RayDiedError | None = None
    summary = None
    if pending:
        import ray
        from tqdm import tqdm

        workers = workers or os.cpu_count() or 1
        t0 = time.perf_counter()
        if not ray.is_initialized():
            start_ray(workers, address)
        mute_raylet_death_dump()
        init_s = time.perf_counter() - t0
        task = ray.remote(num_cpus=1, max_retries=TASK_RETRIES)(_run_task)
        refs = {task.remote(s.as_dict(), str(runs_dir.resolve())): s for s in pending}
        failed = sum(r["status"] != "ok" for r in results.values())
        bar = tqdm(total=len(study.runs), initial=skipped, disable=not progress, unit="run",
                   desc=study.name, dynamic_ncols=True)
        bar.set_postfix(failed=failed)
        waiting = list(refs)
        # SIGINT, SIGTERM, SIGHUP: stop, keep what finished, write its summary (tools/stop_signals.py;
        # after ray.init, which installs its own SIGTERM handler)
        with stop_on_signals() as stop, hold_ray_core_log_lines() as ray_log:
            try:
                while waiting:
                    try:
                        ready, waiting = ray.wait(waiting, num_returns=1, timeout=1.0)
                    except Exception:  # noqa: BLE001 - what a dying Ray raises: named by check_ray_alive
                        check_ray_alive()
                        raise
                    check_ray_alive()     # before what a dying Ray returns is taken
                    for ref in ready:
                        spec = refs[ref]
                        try:
                            r, signals, bag = ray.get(ref)
                        except Exception as exc:  # noqa: BLE001 - worker died TASK_RETRIES + 1 times
                            check_ray_alive()     # a run failed by the death of Ray stays pending
                            lost[spec.id] = f"{type(exc).__name__}: {exc}"
                            failed += 1
                        else:
                            if spec.id not in results:     # never double-counted
                                write_run(runs_dir, r, signals, bag)
                                results[spec.id] = r
                                failed += r["status"] != "ok"
                            if bag is not None:
                                shutil.rmtree(Path(bag).parent, ignore_errors=True)
                        bar.update(1)
                        bar.set_postfix(failed=failed)
            except KeyboardInterrupt as exc:
                interrupted = stop.stopped(exc)
            except RayDiedError as exc:
                ray_died = exc
            finally:
                stop.armed = False    # the cleanup below runs to its end; a signal now is only recorded
                bar.close()
            if stop.signum is not None:   # also a Ray killed by the same group signal: a stop, not a crash
                interrupted, ray_died = stop.stopped(interrupted or KeyboardInterrupt()), None
            summary = _summary(study, out, results, lost, skipped, workers, address, t_start, init_s,
                               interrupted or ray_died, plots)
            if ray_died is not None:
                ray_log.discard = True    # Ray's lines about its own death: the one line names its logs
                quiet_ray_shutdown(ray)
                raise ray_died
            if interrupted is not None:
                _cancel(ray, waiting)
    if summary is None:
        summary = _summary(study, out, results, lost, skipped, workers, address, t_start, init_s, None, plots)
    if interrupted is not None:
        raise interrupted
    return summary


def _summary(study, out, results, lost, skipped, workers, address, t_start, init_s, interrupted, plots) -> dict:
    """The summary of what finished (on a stop, before the pending runs are cancelled)."""
    return write_summary(study, out, results, lost, skipped=skipped, workers=workers, address=address,
                         elapsed=time.perf_counter() - t_start, init_s=init_s, interrupted=interrupted is not None,
                         plots=plots)


def _cancel(ray, refs) -> None:
    """Cancel the runs still pending; a Ray whose system processes a group signal already
    stopped cannot, and need not: its workers are gone with it."""
    for ref in refs:
        try:
            ray.cancel(ref, force=True)
        except Exception:  # noqa: BLE001 - Ray raises what its dead raylet/GCS gives
            return


def write_summary(study, out: Path, results: dict, lost: dict, *, skipped: int, workers, address,
                  elapsed: float, init_s: float, interrupted: bool, plots: bool) -> dict:
    import numpy as np

    from ..core.analysis.cycle_envelopes import (
        cycle_envelope_arrays,
        cycle_envelope_json,
        cycle_envelopes,
        exertion_cycle_envelopes,
        exertion_envelope_arrays,
        exertion_envelope_json,
    )
    from ..study.operators_table import operator_rows, write_operators_csv
    from ..study.outcome import study_outcome
    from ..study.runner import envelope_json, envelopes, load_signals

    runs_dir = out / "runs"
    ordered = []
    for spec in study.runs:
        if spec.id in results:
            ordered.append(_short(results[spec.id]))
        else:
            ordered.append({"id": spec.id, "operator": spec.operator, "seed": spec.seed, "grid": spec.grid,
                            "status": "lost" if spec.id in lost else "pending", "error": lost.get(spec.id),
                            "wall_s": None, "steps": 0, "binding_times": {}})
    ok = [r for r in ordered if r["status"] == "ok"]
    signals = [load_signals(runs_dir, r["id"]) for r in ok]
    env = envelopes(signals)
    cyc = cycle_envelopes(signals, n=study.cycles)
    matched = exertion_cycle_envelopes(signals)
    outcome = study_outcome([results[r["id"]] for r in ok], signals, cycles=study.cycles)
    del signals
    for r in ordered:
        if r["id"] in outcome["stops"]:
            stop = outcome["stops"][r["id"]]
            r["time_to_stop_s"], r["stopped"], r["stop_reason"] = stop.time_s, stop.stopped, stop.reason
    ran = [r for r in ordered if r.get("wall_s") is not None]
    run_wall = sum(r["wall_s"] for r in results.values()) if results else 0.0
    new = len(results) - skipped
    summary = {
        "format": 1,
        "study": {"name": study.name, "file": str(study.path), "base": str(study.base_path),
                  "runs": len(study.runs), "ok": len(ok),
                  "failed": sum(r["status"] in ("failed", "diverged") for r in ordered),
                  "lost": len(lost), "pending": sum(r["status"] == "pending" for r in ordered),
                  "skipped_on_disk": skipped, "operators": len(study.operators),
                  "operators_resampled": study.resampled, "workers": workers, "address": address,
                  "elapsed_s": elapsed, "ray_init_s": init_s, "interrupted": interrupted,
                  "new_runs": new, "run_wall_s_sum": run_wall if ran else 0.0},
        "runs": ordered,
        **outcome["summary"],
        "envelopes": envelope_json(env, study.envelope_period),
    }
    if cyc:
        summary["envelopes"]["cycles"] = cycle_envelope_json(cyc)
    if matched:
        summary["envelopes"]["exertion_cycles"] = exertion_envelope_json(matched)
    if env:
        np.savez_compressed(out / "envelopes.npz", time=env["time"],
                            **{f"{k}_{p}": v for k in ("angle", "moment", "hand", "hand_displacement", "com")
                               for p, v in env[k].items()}, **cycle_envelope_arrays(cyc),
                            **exertion_envelope_arrays(matched))
    (out / "summary.json").write_text(json.dumps(summary, indent=1))
    header, rows = operator_rows([results.get(r["id"], r) for r in ordered], outcome["stops"],
                                 outcome["compensations"])
    write_operators_csv(out / "operators.csv", header, rows)
    if plots:
        from .study_plots import plot_study

        plot_study(env, [r for r in ordered if r["status"] == "ok"], out / "plots", cyc, summary, matched)
    return summary


QUICK_LOOKS = (("n", "study.population.n"), ("seed", "study.population.seed"), ("max_duration", "study.duration"))
"""Command-line options that replace a study-file key: (option attribute, key)."""
QUICK_LOOK_MINIMUM = {"n": (1, False), "seed": (0, False), "max_duration": (0.0, True)}
"""(least value, exclusive) of each quick-look option."""


def study_overrides(args) -> dict:
    """The study keys the command line replaces (UsageError for an option out of range)."""
    out = {}
    for attr, key in QUICK_LOOKS:
        value = getattr(args, attr, None)
        if value is None:
            continue
        option = "--" + attr.replace("_", "-")
        least, strict = QUICK_LOOK_MINIMUM[attr]
        if value < least or (strict and value == least):
            raise UsageError(f"{option} {value:g}: must be {'>' if strict else '>='} {least:g}")
        out[key] = value
    return out


def run(args) -> int:
    from ..study.runner import StudyError, load_study

    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers {args.workers}: must be >= 1")
    overrides = study_overrides(args)
    try:
        study = load_study(args.study, overrides)
    except StudyError as exc:
        given = [f"--{a.replace('_', '-')}" for a, k in QUICK_LOOKS if k in overrides and k in str(exc)]
        raise StudyError(f"{exc}{' (given by ' + ', '.join(given) + ')' if given else ''}") from None
    try:
        summary = run_study(study, args.out, args.workers, args.address,
                            progress=not args.quiet and sys.stderr.isatty(), plots=not args.no_plots)
    except RayStartError as exc:
        raise RayStartError(f"{exc}; nothing was run") from exc
    except RayDiedError as exc:
        raise RayDiedError(f"{exc}; finished runs are kept in {args.out}/runs and summarised in "
                           f"{args.out}/summary.json, run the same command again to finish the rest") from exc
    except KeyboardInterrupt as exc:
        why = f"stopped by {exc.args[0]}" if isinstance(exc, Stopped) else "interrupted"
        print(f"fatigue-dhm study: {why}; finished runs are kept in {args.out}/runs and summarised in "
              f"{args.out}/summary.json, run the same command again to finish the rest", file=sys.stderr)
        return exc.exit_code if isinstance(exc, Stopped) else 130
    s = summary["study"]
    print(f"{s['name']}: {s['runs']} runs, {s['ok']} ok, {s['failed']} failed, {s['lost']} lost, "
          f"{s['skipped_on_disk']} already on disk; {s['elapsed_s']:.1f} s -> {args.out}/summary.json")
    if summary.get("capable"):
        from .capable import threshold_text

        cap = summary["capable"]
        print(f"90 % capable for {threshold_text(cap['thresholds']['90'], cap['longest_run_s'])} "
              f"(fatigue-dhm capable {args.out})")
    return 0 if s["lost"] == 0 else 1
