"""``fatigue-dhm report (BAG | STUDY_DIR) --out report.html``: one self-contained HTML report.

For a workstation designer: the scenario and operator(s), fatigue over time, the
movement-variability indicators (posture ranges, hand-path envelope, moment ranges; per
task cycle or per window for a run, per operator and percentile band for a study), the
ergonomic scores of the nominal movement against the fatigued one, and the parameters
that produced it. Images are inline base64 PNG (matplotlib), styles inline, no script
and no network access; readable on a laptop and printable (print CSS).
"""

from __future__ import annotations

import base64
import html
import tempfile
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from ..core.analysis import indicators as analysis
from ..core.analysis.ergonomics import assess as ea
from ..core.analysis.ergonomics import en1005, reba, rula
from ..core.model import names
from ..errors import FatigueDHMError, FileAccessError
from . import report_verdict as rv

CSS = """
body{font:15px/1.45 system-ui,-apple-system,"Segoe UI",Roboto,"DejaVu Sans",sans-serif;color:#1d2125;
 margin:0 auto;max-width:1040px;padding:1.2em 1.6em;background:#fff}
h1{font-size:1.6em;margin:.2em 0 .1em}h2{font-size:1.25em;border-bottom:2px solid #2b5d8a;padding-bottom:.15em;
 margin-top:1.6em;color:#163b5c}h3{font-size:1.05em;margin:1.1em 0 .3em}
.sub{color:#555;margin:0 0 1em}table{border-collapse:collapse;margin:.4em 0 1em;font-size:.9em}
th,td{border:1px solid #c8ced3;padding:.22em .55em;text-align:left;vertical-align:top}
th{background:#eef2f5}td.n{text-align:right;font-variant-numeric:tabular-nums}
.up{background:#fde3d6;font-weight:600}.ok{background:#e4f3e4}
figure{margin:.6em 0 1.2em}figure img{max-width:100%;height:auto;border:1px solid #dde}
figcaption{font-size:.85em;color:#444}.verdict{background:#fff6e0;border-left:4px solid #e0a100;
 padding:.5em 1em;margin:.6em 0}.verdict li{margin:.2em 0}.params{columns:2;font-size:.78em}
.params td{padding:.05em .4em}code{font-size:.9em}
@media print{body{max-width:none;padding:0;font-size:11pt}h2{break-after:avoid}
 figure,table,.verdict{break-inside:avoid}a{color:inherit;text-decoration:none}.params{columns:2}}
"""


class ReportError(FatigueDHMError, ValueError):
    """The input is neither a bag nor a study directory, or cannot be reported."""


def _esc(x: Any) -> str:
    return html.escape(str(x))


def _img(path: Path, caption: str) -> str:
    data = base64.b64encode(Path(path).read_bytes()).decode("ascii")
    return (f'<figure><img alt="{_esc(caption)}" src="data:image/png;base64,{data}">'
            f"<figcaption>{_esc(caption)}</figcaption></figure>")


def _fig(fig, caption: str, tmp: Path) -> str:
    from .ergonomics_plots import save
    path = tmp / f"fig{len(list(tmp.glob('fig*.png')))}.png"
    written: list[Path] = []
    save(fig, path, written)
    return _img(path, caption) if written else ""


def _table(header: Sequence[str] | None, rows: Sequence[Sequence[Any]],
           classes: Sequence[Sequence[str]] | None = None) -> str:
    head = "".join(f"<th>{_esc(h)}</th>" for h in header) if header else ""
    body = []
    for i, row in enumerate(rows):
        cells = []
        for j, v in enumerate(row):
            cls = classes[i][j] if classes else ""
            num = isinstance(v, (int, float)) and not isinstance(v, bool)
            c = " ".join(x for x in (cls, "n" if num else "") if x)
            txt = f"{v:.3g}" if isinstance(v, float) else v
            cells.append(f'<td class="{c}">{_esc(txt)}</td>' if c else f"<td>{_esc(txt)}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    thead = f"<thead><tr>{head}</tr></thead>" if head else ""
    return f"<table>{thead}<tbody>{''.join(body)}</tbody></table>"


def _is_bag(path: Path) -> bool:
    return path.is_dir() and (path / "metadata.yaml").is_file()


def _study_bags(path: Path) -> list[Path]:
    return sorted(p.parent for p in path.rglob("metadata.yaml") if p.parent != path)


EXPECTED_SOURCE = ("a bag directory (holding metadata.yaml), a study directory of `fatigue-dhm study` "
                   "(holding summary.json and runs/) or a directory of bag directories")


def _found(path: Path) -> str:
    """What ``path`` is, in a few words, for the error of a source that cannot be reported."""
    if path.is_file():
        hint = "; pass the bag directory that holds it" if path.suffix in (".mcap", ".db3", ".yaml") else ""
        return f"a file ({path.stat().st_size} bytes){hint}"
    entries = sorted(path.iterdir())
    if not entries:
        return "an empty directory"
    shown = ", ".join(p.name + ("/" if p.is_dir() else "") for p in entries[:6])
    more = f" and {len(entries) - 6} more" if len(entries) > 6 else ""
    notes = []
    if (path / "summary.json").is_file():
        notes.append("its summary.json is not a study summary (no 'study' and 'runs' entries)")
    storage = [p.name for p in entries if p.suffix in (".mcap", ".db3")]
    if storage:
        notes.append(f"{', '.join(storage)} without metadata.yaml: an unfinished recording? "
                     f"`fatigue-dhm bag recover {path}` rebuilds it")
    return f"a directory holding {shown}{more}, and no */metadata.yaml" + "".join(f"; {n}" for n in notes)


def not_reportable(path: Path) -> str:
    """The error text of a source that is neither a bag nor a study: what was expected, what was found."""
    return f"{path}: expected {EXPECTED_SOURCE}; found {_found(path)}"


# --------------------------------------------------------------------------- sections

def _operator(params: Mapping[str, Any]) -> str:
    return rv.operator_text(params)


def _software(run) -> Mapping[str, Any] | None:
    """The ``software`` record of a run's bag (core/runtime/provenance.py), None for an older bag."""
    from ..core.bagio.bag import META_PREFIX, decode_meta

    raw = (getattr(run, "metadata", None) or {}).get(META_PREFIX + "software")
    return decode_meta(raw) if isinstance(raw, str) else raw


def _software_rows(made_by: Mapping[str, Any] | None) -> list[tuple[str, str]]:
    from ..core.runtime.provenance import describe_software, software

    return [("made by", describe_software(made_by)), ("report by", describe_software(software()))]


def _verdict_block(verdict: Sequence[str], changes: Sequence[str], caveats: Sequence[str]) -> str:
    """The report's first section: the verdict, what would change it, the caveats that apply."""
    def items(lines):
        return "".join(f"<li>{_esc(x)}</li>" for x in lines)

    out = f'<h2>Verdict</h2><div class="verdict"><ul>{items(verdict)}</ul></div>'
    if changes:
        out += f"<h3>What would change it</h3><ul>{items(changes)}</ul>"
    if caveats:
        out += f'<h3>Caveats</h3><ul class="caveats">{items(caveats)}</ul>'
    return out


def _stick_section(human, times, q, base, task_state, tmp: Path, title: str) -> str:
    from .stick_figure_plot import stick_figure

    fig, what = stick_figure(human, times, q, base, task_state, title)
    return ("<h2>Posture: nominal against fatigued</h2>"
            + _fig(fig, f"The operator as a stick figure (the model's joint frames by forward kinematics), front "
                        f"and side views: {what}", tmp))


def _scenario_section(run, summary) -> str:
    p = run.params
    pert = [n for n in p.get("perturbations.names", [])] if isinstance(p.get("perturbations.names"), list) else []
    rows = [("scenario", p.get("scenario.name", "unnamed")),
            ("description", p.get("scenario.description", "")),
            ("operator", _operator(p)),
            ("run", f"{summary['n_samples']} steps, {summary['t_start']:.2f}–{summary['t_end']:.2f} s "
                    f"(dt {summary['dt']:.3g} s)"),
            ("bag", str(run.path)),
            *_software_rows(_software(run)),
            ("fatigued coordinates (configured)", ", ".join(summary["fatigue"]["configured_coordinates"]) or "none")]
    for n in pert:
        f = p.get(f"perturbations.{n}.force")
        rows.append((f"external force '{n}'", f"{f} N on {p.get(f'perturbations.{n}.frame')} from "
                                               f"t = {p.get(f'perturbations.{n}.start', 0)} s"))
    cycles = summary.get("ergonomics", {}).get("task", {}).get("cycles", 0)
    if cycles:
        rows.append(("task cycles", str(cycles)))
    return "<h2>Scenario and operator</h2>" + _table(None, rows)


def _verdict(lines: Sequence[str], title: str = "What fatigue changes in the ergonomic assessment") -> str:
    items = "".join(f"<li>{_esc(x)}</li>" for x in lines)
    return f'<h2>{_esc(title)}</h2><div class="verdict"><ul>{items}</ul></div>'


def _score_rows(nominal: Mapping, late: Mapping, run_max: Mapping) -> tuple[list, list]:
    rows, classes = [], []
    for m, parts in ea.METHOD_PARTS.items():
        for p in parts:
            n, la, mx = nominal[m][p], late[m][p], run_max[m][p]
            if m == "en1005":
                n, la, mx = (en1005.zone_name(v) for v in (n, la, mx))
            up = run_max[m][p] > nominal[m][p]
            rows.append((ea.METHOD_NAMES[m], ea.PART_NAMES.get(p, p), n, la, mx))
            classes.append(("", "", "ok", "up" if late[m][p] > nominal[m][p] else "", "up" if up else ""))
    return rows, classes


def _ergonomics_section(asmt: Mapping, files: Mapping[str, Path]) -> str:
    late = asmt["windows"]["max"][-1]
    rows, classes = _score_rows(asmt["nominal_max"], late, asmt["run_max"])
    nom = asmt["nominal"]
    t = asmt["task"]
    out = ["<h2>Ergonomic scores: nominal versus fatigued</h2>",
           f"<p>Nominal movement: {_esc(nom['kind'])} ({nom['t0']:.2f}–{nom['t1']:.2f} s). Arms assessed: "
           f"{_esc(', '.join('right' if s == 'r' else 'left' for s in asmt['sides']))}. Movement frequency "
           f"{t['frequency_per_min']:.3g}/min ({_esc(t['frequency_source'])}); posture held &gt; 1 min: "
           f"{'yes' if t['static'] else 'no'}; repeated ≥ 4/min: {'yes' if t['repeated'] else 'no'}; largest hand "
           f"load {max(t['max_hand_load_kg'].values()):.2f} kg. Scores are the highest of each period; "
           "a shaded cell rises above the nominal.</p>",
           _table(("method", "body part", "nominal", f"last window ({asmt['windows']['window_s']:.3g} s)",
                   "whole run"), rows, classes),
           "<h3>The scored angles: nominal, last window and whole run (degrees)</h3>",
           _table(("angle", "nominal", "last window", "whole run", "band edges"),
                  [(k.replace("_", " "), *(f"{v[p][0]:.1f} … {v[p][1]:.1f}" for p in ("nominal", "late", "run")),
                    v["edges"]) for k, v in asmt["angle_ranges_deg"].items()]),
           "<h3>Score distribution over the run (share of time)</h3>"]
    dist_rows = []
    for m in ("rula", "reba"):
        for score, frac in sorted(asmt["distribution"][m]["final"].items(), key=lambda kv: int(kv[0])):
            lvl = rula.action_level(int(score)) if m == "rula" else reba.action_level(int(score))
            meaning = rula.action_text(int(lvl)) if m == "rula" else reba.risk(int(lvl)) + " risk"
            dist_rows.append((ea.METHOD_NAMES[m], int(score), f"{100 * frac:.1f} %", meaning))
    for z, frac in sorted(asmt["distribution"]["en1005"]["overall"].items()):
        dist_rows.append(("EN 1005-4", en1005.zone_name(int(z)), f"{100 * frac:.1f} %", "worst zone"))
    iso = asmt.get("iso11226", {})
    if iso.get("applies"):          # a static posture: ISO 11226 holding times (docs/guide/ergonomics.md)
        for zone, frac in iso["share"].items():
            if frac > 0:
                dist_rows.append(("ISO 11226 (static posture)", zone, f"{100 * frac:.1f} %",
                                  "worst of trunk, head and neck"))
    out.append(_table(("method", "final score", "time", "meaning"), dist_rows))
    for name, cap in (("ergonomics.png", "RULA, REBA and EN 1005-4 over time; grey: the nominal movement"),
                      ("ergonomics_angles.png", "The body-part angles behind the scores (dotted: the band "
                                                "edges 10°, 20° and 45°)"),
                      ("ergonomics_cycles.png", "Highest score of every task cycle")):
        if name in files:
            out.append(_img(files[name], cap))
    if asmt.get("cycles"):
        header = ["cycle", "steps"] + [f"{ea.METHOD_NAMES[m]} {ea.PART_NAMES.get(p, p)}"
                                       for m in ("rula", "reba") for p in ("final", "upper_arm", "trunk")]
        crow = [[c["index"], c["n"]] + [c[m][p] for m in ("rula", "reba") for p in ("final", "upper_arm", "trunk")]
                for c in asmt["cycles"]]
        out.append("<h3>Per task cycle (maxima)</h3>" + _table(header, crow))
    return "".join(out)


def _variability_section(summary: Mapping, files: Mapping[str, Path]) -> str:
    out = ["<h2>Movement variability</h2>"]
    if "posture_ranges.png" in files:
        out.append(_img(files["posture_ranges.png"], "Posture ranges (min–max and 5–95 %), first and last window"))
    el = summary["early_late"]
    rows = [(e["coordinate"], round(e["diff"], 2)) for e in el["most_changed_posture_deg"]]
    out.append("<h3>Most changed joint angles, last − first window (degrees)</h3>"
               + _table(("coordinate", "change (°)"), rows))
    mom = summary["moments_Nm"]["overall"]
    top = [e["coordinate"] for e in el["most_changed_moment"]]
    mrows = [(c, el["moments_Nm"][c]["early"], el["moments_Nm"][c]["late"], mom[c]["p5"], mom[c]["p95"])
             for c in top]
    out.append("<h3>Joint moment ranges of the most changed moments (N·m)</h3>"
               + _table(("coordinate", "first window mean", "last window mean", "p5 (run)", "p95 (run)"), mrows))
    if "hand_envelope.png" in files:
        tr = summary.get("trajectories_m", {}).get("grip_r")
        cap = "Right hand path envelope (grip point), three projections and time"
        if tr:
            ext = ", ".join(f"{1000 * v:.2f}" for v in tr["extent"])
            cap += f"; extent x, y, z: {ext} mm; path length {1000 * tr['path_length']:.1f} mm"
        out.append(_img(files["hand_envelope.png"], cap))
    if "torques.png" in files:
        out.append(_img(files["torques.png"], "Shoulder and trunk moments, applied and demanded"))
    return "".join(out)


TASK_FIGURES = (
    ("task_hand_paths.png", "Hand path of every task cycle (grey), time-normalised to 0–100 % of the cycle, "
                            "with the mean ± SD tube of each block of cycles"),
    ("task_early_late.png", "Early vs late cycles: mean ± SD of the most changed joint angles over the cycle"),
    ("task_phase_sd.png", "Cycle-to-cycle SD of the joint angles at matched phase, early and late cycles"),
    ("task_ranges.png", "Angle and moment range per cycle vs cycle number, most varying coordinates"),
    ("task_ranges_all.png", "Angle and moment range per cycle vs cycle number, every coordinate"),
)
"""The task figures of ``fatigue-dhm analyze`` (tools/task_report.py), in the report's order."""


def _task_section(task: Mapping, files: Mapping[str, Path], top: int = 8) -> str:
    """Movement variability over the task's cycles: how it stopped, early vs late cycles, the figures."""
    el = task.get("early_late_cycles", {})
    stop = task.get("stop_criterion") or {}
    rows = [("cycles", f"{task['n_cycles']} ({task['n_complete_cycles']} complete), "
                       f"{task['cycle_duration_s']:g} s each"),
            ("stopped at", f"{task['stopped_at_s']:.2f} s: {task['stop_reason']}")]
    if stop:
        rows.append(("stop criterion", ", ".join(f"{k} {v}" for k, v in stop.items())))
    out = ["<h2>Movement variability over the task cycles</h2>", _table(None, rows)]
    if el.get("early") and el.get("late") and el.get("mean_angle_deg"):
        ang = el["mean_angle_deg"]
        changed = sorted(ang, key=lambda c: -abs(ang[c]["diff"]))[:top]
        rng, mom = el.get("angle_range_deg", {}), el.get("moment_range_Nm", {})
        trows = [(c, round(ang[c]["early"], 2), round(ang[c]["late"], 2), round(ang[c]["diff"], 2),
                  *(round(d[c][k], 2) if c in d else "—" for d in (rng, mom) for k in ("early", "late")))
                 for c in changed]
        out.append(f"<h3>Early (cycles {el['early'][0]}–{el['early'][-1]}) vs late (cycles {el['late'][0]}–"
                   f"{el['late'][-1]}): the most changed joint angles</h3>"
                   + _table(("coordinate", "mean angle early (°)", "late (°)", "change (°)", "angle range early (°)",
                             "late (°)", "moment range early (N·m)", "late (N·m)"), trows))
        com = el.get("com_mean_mm")
        if com:
            out.append("<p>Centre of mass, late − early cycles: "
                       + ", ".join(f"{k} {com[k]['diff']:+.1f} mm" for k in ("x", "y", "z") if k in com) + "</p>")
    for name, cap in TASK_FIGURES:
        if name in files:
            out.append(_img(files[name], cap))
    return "".join(out)


def _fatigue_section(summary: Mapping, files: Mapping[str, Path]) -> str:
    out = ["<h2>Fatigue over time</h2>"]
    b = summary["binding"]
    if b:
        rows = [(e["coordinate"], e["direction"], "—" if e["onset_time"] is None else round(e["onset_time"], 2),
                 f"{100 * e['fraction']:.0f} %") for e in b]
        out.append("<p>Where the fatigued capacity limits the joint torque:</p>"
                   + _table(("coordinate", "direction", "binds from (s)", "of the run"), rows))
    else:
        out.append("<p>The fatigued torque bounds never bind in this run.</p>")
    for name, cap in (("fatigue_compartments.png", "Three-compartment fatigue state (active, resting, fatigued) and "
                                                    "remaining capacity of the fatigued joints"),
                      ("bounds.png", "Applied torque against the nominal and fatigued bounds")):
        if name in files:
            out.append(_img(files[name], cap))
    return "".join(out)


def _param_rows(items, prefix: str = "") -> str:
    """Table rows ``<code>prefix+name</code> | value`` of (name, value) pairs."""
    return "".join(f"<tr><td><code>{_esc(prefix + str(k))}</code></td><td>{_esc(v)}</td></tr>" for k, v in items)


def _params_section(params: Mapping[str, Any], settings: Mapping[str, Any]) -> str:
    rows = _param_rows(sorted({**params, **settings}.items()))
    return ("<h2>Parameters that produced this report</h2><p>The run's full <code>ros__parameters</code> "
            "(re-run it with <code>fatigue-dhm params BAG -o rerun.yaml</code>) and the ergonomic "
            "assessment's settings (<code>ergonomics.*</code>, docs/guide/ergonomics.md).</p>"
            f'<div class="params"><table>{rows}</table></div>')


def _study_params_section(params_of_runs: Sequence[Mapping[str, Any]], settings: Mapping[str, Any],
                          study: Mapping[str, Any] | None = None) -> str:
    """A study's parameters: what every run shares, and the names of those that differ between
    runs (the operators' sizes, strength and endurance scales, seeds: their values are per run),
    never one run's values presented as the study's."""
    keys = sorted(set().union(*params_of_runs)) if params_of_runs else []
    shared = {k: params_of_runs[0][k] for k in keys
              if all(k in p and p[k] == params_of_runs[0][k] for p in params_of_runs)}
    varied = [k for k in keys if k not in shared]
    info = _param_rows(((k, v) for k, v in (study or {}).items() if k in STUDY_INFO_KEYS), "study.")
    rows = _param_rows(sorted({**shared, **settings}.items()))
    differ = (f"<p>Different between runs ({len(varied)} parameters; each run's own values: its "
              f"<code>ros__parameters</code>, <code>fatigue-dhm params BAG</code> or its result.json): "
              + ", ".join(f"<code>{_esc(k)}</code>" for k in varied) + ".</p>") if varied else ""
    return ("<h2>Parameters that produced this report</h2><p>The study, the <code>ros__parameters</code> "
            f"all {len(params_of_runs)} runs share, and the ergonomic assessment's settings "
            "(<code>ergonomics.*</code>, docs/guide/ergonomics.md).</p>" + differ
            + f'<div class="params"><table>{info}{rows}</table></div>')


def _shared_scenario(params_of_runs: Sequence[Mapping[str, Any]]) -> list[tuple[str, str]]:
    """The scenario's name and description rows when every run has the same (the study's task)."""
    out = []
    for key, label in (("scenario.name", "scenario"), ("scenario.description", "scenario description")):
        values = {str(p.get(key, "")) for p in params_of_runs}
        if len(values) == 1 and next(iter(values)):
            out.append((label, next(iter(values))))
    return out


STUDY_INFO_KEYS = ("name", "file", "description", "base", "runs", "ok", "failed", "operators", "workers")
"""The keys of a study summary's ``study`` record the report lists with the parameters."""


def _page(title: str, subtitle: str, sections: Sequence[str]) -> str:
    stamp = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    return ("<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\">"
            "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"
            f"<title>{_esc(title)}</title><style>{CSS}</style></head><body>"
            f"<h1>{_esc(title)}</h1><p class=\"sub\">{_esc(subtitle)} — written {stamp} by fatigue-dhm report</p>"
            + "".join(sections) + "</body></html>\n")


# --------------------------------------------------------------------------- bag / study

def _analyse(bag: Path, tmp: Path, plots: bool = True):
    from ..core.bagio.rundata import load_run
    from .analyze import analyze_run

    run = load_run(bag)
    out = tmp / f"{len(list(tmp.iterdir()))}-{bag.name}"
    summary, written = analyze_run(run, out, plots=plots)
    if "ergonomics" not in summary:
        raise ReportError(f"bag {bag}: no ergonomic assessment ({summary.get('kinematics_error', 'no kinematics')})")
    return run, summary, {p.name: p for p in written}


def _from_analysis(bag: Path, analysis_dir: Path):
    """(run-like, summary, files) from what ``fatigue-dhm analyze`` wrote for ``bag`` into
    ``analysis_dir`` (no second analysis); ReportError when it is not that bag's."""
    import json
    from types import SimpleNamespace

    from ..core.bagio.bag import META_PREFIX, open_bag
    from ..core.bagio.rundata import parse_metadata

    path = analysis_dir / "summary.json"
    if not path.is_file():
        raise ReportError(f"--analysis {analysis_dir}: no summary.json (run fatigue-dhm analyze first)")
    summary = json.loads(path.read_text())
    if Path(summary.get("bag", "")).resolve() != bag.resolve():
        raise ReportError(f"--analysis {analysis_dir}: its summary.json is of bag {summary.get('bag')}, not {bag}")
    if "ergonomics" not in summary:
        raise ReportError(f"--analysis {analysis_dir}: summary.json has no 'ergonomics' (analysed without "
                          f"kinematics, or by an older version)")
    reader = open_bag(bag)
    try:
        params = parse_metadata(reader.metadata)["params"]
    finally:
        reader.close()
    files = {n: analysis_dir / n for n in summary.get("files", []) if (analysis_dir / n).is_file()}
    meta = {META_PREFIX + k: v for k, v in reader.metadata.items()}
    return SimpleNamespace(params=params, path=bag, task_state=None, metadata=meta), summary, files


def report_bag(bag: Path, tmp: Path, analysis_dir: Path | None = None) -> str:
    if analysis_dir is None:
        run, summary, files = _analyse(bag, tmp)
    else:
        run, summary, files = _from_analysis(bag, analysis_dir)
    asmt = summary["ergonomics"]
    sections = [_verdict_block(rv.bag_verdict(summary, run.params),
                               ["For a population: a study (fatigue-dhm study) gives the share of operators that keep "
                                "the task up over time, and the 5th-percentile operator's time."],
                               rv.bag_caveats(summary, run.params))]
    if getattr(run, "q", None) is not None:
        from ..core.analysis.indicators import human_from_params
        from ..core.analysis.task_analysis import read_task_state
        from ..core.runtime.config_tree import task_run_config

        ts = read_task_state(run.path, run.steps) if task_run_config(run.params) is not None else None
        sections.append(_stick_section(human_from_params(run.params), run.times, run.q, run.base, ts, tmp,
                                       _operator(run.params)))
    sections += [_scenario_section(run, summary), _verdict(asmt["verdict"]), _fatigue_section(summary, files),
                 _variability_section(summary, files)]
    if summary.get("task"):
        sections.append(_task_section(summary["task"], files))
    sections += [_ergonomics_section(asmt, files), _params_section(run.params, asmt["settings"])]
    name = run.params.get("scenario.name", bag.name)
    return _page(f"Ergonomic report: {name}", f"one operator ({_operator(run.params)})", sections)


def report_study(study: Path, tmp: Path) -> str:
    """The report of a directory of bags, one per operator."""
    from ..study.ergonomics import bands

    bags = _study_bags(study)
    if not bags:
        raise ReportError(not_reportable(study))
    runs = [_analyse(b, tmp, plots=False) for b in bags]
    rows, classes, lines = [], [], []
    for (run, summary, _files), bag in zip(runs, bags):
        a = summary["ergonomics"]
        r = [bag.name, _operator(run.params)]
        c = ["", ""]
        for m in ("rula", "reba"):
            r += [a["nominal_max"][m]["final"], a["run_max"][m]["final"]]
            c += ["ok", "up" if a["run_max"][m]["final"] > a["nominal_max"][m]["final"] else ""]
        r.append(en1005.zone_name(a["run_max"]["en1005"]["overall"]))
        c.append("up" if a["run_max"]["en1005"]["overall"] > a["nominal_max"]["en1005"]["overall"] else "")
        rows.append(r)
        classes.append(c)
        lines += [f"{bag.name}: {x}" for x in a["verdict"]]
    head = _population_verdict([s["ergonomics"] for _, s, _ in runs])
    st0 = runs[0][1]["ergonomics"]["steps"]
    t = st0["t_start"] + st0["dt"] * np.arange(st0["n"])
    figs = []
    for m in ("rula", "reba"):
        b = bands([ea.expand_run_length(s["ergonomics"]["steps"][m]["final"], s["ergonomics"]["steps"]["n"])
                   for _, s, _ in runs])
        figs.append(_fig(_band_plot(t[:b["n"]], b, f"{ea.METHOD_NAMES[m]} final", scores=SCORE_RANGES[m]),
                         f"{ea.METHOD_NAMES[m]} over the study's operators (percentile band)", tmp))
    b = bands([np.min(analysis.capacity(r.fatigue_state), axis=(1, 2)) for r, _, _ in runs])
    fatigue = [_fig(_band_plot(t[:b["n"]], b, "lowest capacity", worst="min"),
                    "Lowest remaining capacity (1 − M_F) of any joint, over the operators", tmp)]
    sway = []
    for r, s, _ in runs:
        tr = s.get("trajectories_m", {}).get("grip_r")
        rng = s["variability"]["q_std_ratio"]
        extent = [1000 * v for v in tr["extent"]] if tr else ["—"] * 3
        sway.append((r.path.name, *extent, max((v for v in rng.values() if v is not None), default=float("nan"))))
    sections = [
        f"<h2>Scenario and operator(s)</h2><p>Study directory {_esc(study)}: {len(runs)} operator runs.</p>",
        _table(("run", "operator", "RULA nominal", "RULA run", "REBA nominal", "REBA run", "EN 1005-4 worst"),
               rows, classes),
        _verdict(head + lines, "What fatigue and the population change in the ergonomic assessment"),
        "<h2>Fatigue over time</h2>", *fatigue,
        "<h2>Movement variability</h2>",
        _table(("run", "hand extent x (mm)", "y (mm)", "z (mm)", "largest joint-angle SD ratio late/early"), sway),
        "<h2>Ergonomic scores: nominal versus fatigued</h2>", *figs,
        _study_params_section([r.params for r, _, _ in runs], runs[0][1]["ergonomics"]["settings"]),
    ]
    return _page(f"Ergonomic report: study {study.name}", f"{len(runs)} operators", sections)


def _envelope_figure(env: dict, keys: Sequence[str], group: str, scale: float, unit: str):
    from .ergonomics_plots import _plt
    plt = _plt()
    t = np.asarray(env["time"], dtype=float)
    fig, axes = plt.subplots(len(keys), 1, figsize=(9, 1.9 * len(keys) + 0.6), sharex=True, squeeze=False,
                             constrained_layout=True)
    for ax, k in zip(axes[:, 0], keys):
        b = env[group][k]
        n = min(len(t), len(b["p50"]))
        ax.fill_between(t[:n], scale * np.asarray(b["p5"][:n], dtype=float),
                        scale * np.asarray(b["p95"][:n], dtype=float), alpha=0.3, label="5–95 %")
        ax.plot(t[:n], scale * np.asarray(b["p50"][:n], dtype=float), label="median")
        ax.set_ylabel(f"{k} ({unit})", fontsize=8)
    axes[0, 0].legend(fontsize=8)
    axes[-1, 0].set_xlabel("time (s)")
    return fig


def _widest(env_group: Mapping[str, Any], top: int) -> list[str]:
    spread = {k: float(np.nanmax(np.asarray(v["p95"], dtype=float) - np.asarray(v["p5"], dtype=float)))
              for k, v in env_group.items() if len(v["p95"])}
    return sorted(spread, key=lambda k: -spread[k])[:top]


def _limiting_of(run) -> tuple[str, str] | None:
    """(coordinate, direction) of a study run's fatigued unit with the least capacity at its end."""
    from ..core.config.params import ParameterError
    from ..core.model.fatigue import FatigueConfig

    if run.capacity is None or not len(run.capacity):
        return None
    try:
        fatigued = [i for i, f in enumerate(FatigueConfig.from_params(run.params).fatigued) if f]
    except ParameterError:
        fatigued = list(range(len(names.COORDINATES)))
    if not fatigued:
        return None
    last = np.asarray(run.capacity[-1])
    i, j = min(((i, j) for i in fatigued for j in range(2)), key=lambda ij: last[ij])
    return names.COORDINATES[i], names.DIRECTIONS[j]


def _study_caveats(runs: Sequence[Mapping], limiting: Sequence[tuple[str, str]]) -> list[str]:
    from ..core.analysis.caveats import LIMIT_CYCLE_SWITCHES_PER_MIN, limit_cycles

    out = []
    cycling = [r for r in runs if limit_cycles(r["result"].get("binding_episodes") or [],
                                               float(r["run"].times[-1]))]
    if cycling:
        out.append(f"Controller limit cycles: in {len(cycling)} of {len(runs)} runs a fatigued bound switches on and "
                   f"off more than {LIMIT_CYCLE_SWITCHES_PER_MIN:g} times per minute; their score changes may be the "
                   "controller hitting and leaving the bound.")
    sexes = sorted({r["result"]["operator"].get("sex", "male") for r in runs})
    if limiting:
        from collections import Counter

        unit = Counter(limiting).most_common(1)[0][0]
        for sex in sexes:
            out += [f"{sex}: {x}" for x in rv.strength_caveats([unit], sex)]
    return out


def _capable_section(rep: Mapping[str, Any], doc: Mapping[str, Any], tmp: Path) -> str:
    from .ergonomics_plots import _plt
    from .study_plots import capable_axes

    plt = _plt()
    fig, ax = plt.subplots(figsize=(9, 3.6), constrained_layout=True)
    capable_axes(ax, rep)
    out = ["<h2>Percent capable over time</h2>",
           f"<p>{_esc(rep['estimator'])}; stop rule: {_esc(rep['stop_rule'])}. Confidence intervals: "
           f"{_esc(rep['bootstrap']['method'])}, {rep['bootstrap']['resamples']} resamples, seed "
           f"{rep['bootstrap']['seed']}.</p>",
           _fig(fig, "Share of the operators still doing the task as prescribed (step curve), with the 90 % and "
                     "75 % crossing times and their 95 % bootstrap intervals", tmp)]
    rows = [(sex, st["n"], st["stopped"], st["mean_s"], st["sd_s"] if st["sd_s"] is not None else "—", st["p5_s"],
             st["p50_s"], st["p95_s"]) for sex, st in rep["time_to_stop"].items()]
    out.append("<h3>Time to stop by sex (s; a run that reached its end counts with its end)</h3>"
               + _table(("group", "runs", "stopped", "mean", "SD", "p5", "p50", "p95"), rows))
    comp = doc.get("compensations")
    if comp:
        from ..core.analysis.compensations import COMPENSATIONS

        crow = [(comp[k]["label"], f"{comp[k]['fuller_sign']} (≥ {comp['min_change'][k]:g} {unit})",
                 "—" if comp[k]["share_showing"] is None else f"{100 * comp[k]['share_showing']:.0f} %",
                 "—" if comp[k]["median_change"] is None else round(comp[k]["median_change"], 2))
                for k, _, unit, _ in COMPENSATIONS]
        out.append(f"<h3>Fatigue compensations, late against early cycles ({comp['runs']} runs with enough "
                   "cycles)</h3>" + _table(("compensation", "Fuller et al. 2009's sign", "runs showing it",
                                            "median change"), crow))
    return "".join(out)


def report_study_dir(study: Path, tmp: Path, at: float | None = None) -> str:
    """The report of a study directory of ``fatigue-dhm study`` (docs/reference/study-format.md, format 1)."""
    from ..core.analysis.indicators import human_from_params
    from ..core.control.task_plan import stop_unit
    from ..study.ergonomics import assess_study, bands
    from .capable import capable_report

    st = assess_study(study)
    doc, runs = st["summary"], st["runs"]
    info = doc["study"]
    rep = capable_report(study, at)
    limiting = [u for u in (_limiting_of(r["run"]) for r in runs) if u is not None]
    end_levels = [int(r["assessment"]["windows"]["max"][-1]["rula"]["action_level"]) for r in runs]
    stop_units = [u for u in (stop_unit((r["result"].get("stop") or {}).get("reason")) for r in runs) if u]
    first = sorted(rep["stops"], key=lambda x: (x["time_s"], not x["stopped"]))[0]["run"]
    worst = next((r for r in runs if r["result"]["id"] == first), runs[0])
    w = worst["run"]
    head_sections = [
        _verdict_block(rv.study_verdict(rep, end_levels, limiting, stop_units),
                       rv.study_changes(rep, rep.get("grid"), rep.get("levers")), _study_caveats(runs, limiting)),
        _capable_section(rep, doc, tmp),
        _stick_section(human_from_params(w.params), w.times, w.q, w.base, w.task_state, tmp,
                       f"the first operator to stop ({rv.operator_text(w.params)})")]
    rows, classes, lines = [], [], []
    for r in runs:
        a, op = r["assessment"], r["result"]["operator"]
        row = [r["result"]["id"][:8], op.get("preset") or op.get("id", ""), op.get("sex", ""),
               float(op.get("stature", float("nan"))), float(op.get("mass", float("nan"))),
               float(op.get("strength_scale", 1.0)), float(op.get("endurance_scale", 1.0))]
        cls = [""] * len(row)
        for m in ("rula", "reba"):
            row += [a["nominal_max"][m]["final"], a["run_max"][m]["final"]]
            cls += ["ok", "up" if a["run_max"][m]["final"] > a["nominal_max"][m]["final"] else ""]
        row.append(en1005.zone_name(a["run_max"]["en1005"]["overall"]))
        cls.append("up" if a["run_max"]["en1005"]["overall"] > a["nominal_max"]["en1005"]["overall"] else "")
        rows.append(row)
        classes.append(cls)
        lines += [f"operator {row[1] or row[0]}: {x}" for x in a["verdict"] if not x.startswith("No body part")]
    head = _population_verdict([r["assessment"] for r in runs])
    t = np.asarray(runs[0]["run"].times, dtype=float)
    figs = []
    for m in ("rula", "reba"):
        b = bands([np.asarray(r["assessment"]["steps"][m]["final"]) for r in runs])
        figs.append(_fig(_band_plot(t[:b["n"]], b, f"{ea.METHOD_NAMES[m]} final", scores=SCORE_RANGES[m]),
                         f"{ea.METHOD_NAMES[m]} final score over the operators: 5–95 % band, median, worst", tmp))
    sections = [
        *head_sections,
        "<h2>Scenario and operator(s)</h2>",
        _table(None, [("study", info.get("name", study.name)), ("description", info.get("description", "")),
                      ("base scenario", info.get("base", "")),
                      *_shared_scenario([r["run"].params for r in runs]),
                      ("runs", f"{info.get('runs')} ({info.get('ok')} ok, {info.get('failed')} failed)"),
                      ("directory", str(study)), *_software_rows(_study_software(runs))]),
        _table(("run", "operator", "sex", "stature (m)", "mass (kg)", "strength ×", "endurance ×", "RULA nominal",
                "RULA run", "REBA nominal", "REBA run", "EN 1005-4 worst"), rows, classes),
        _verdict(head + lines[:40], "What fatigue and the population change in the ergonomic assessment"),
        "<h2>Fatigue over time</h2>"]
    caps = [np.min(r["run"].capacity, axis=(1, 2)) for r in runs if r["run"].capacity is not None]
    if caps:
        b = bands(caps)
        sections.append(_fig(_band_plot(t[:b["n"]], b, "lowest capacity 1 − M_F", worst="min"),
                             "Lowest remaining capacity of any joint, over the operators (worst: the least left)",
                             tmp))
    bind = [(r["result"]["id"][:8], k, round(float(v), 2))
            for r in runs for k, v in (r["result"].get("binding_times") or {}).items() if v is not None]
    if bind:        # the units that bind; a unit that never binds has no row
        sections.append("<p>Where the fatigued bound binds first, per operator (units that never bind left "
                        "out):</p>" + _table(("run", "unit", "binds from (s)"), bind))
    else:
        sections.append("<p>No fatigued bound binds in any run.</p>")
    sections.append("<h2>Movement variability</h2><p>Per percentile band of the operators (the study's "
                    "envelopes: 5th, 50th and 95th percentile at each time).</p>")
    env = doc.get("envelopes") or {}
    if env.get("angle"):
        keys = _widest(env["angle"], 4)
        sections.append(_fig(_envelope_figure(env, keys, "angle", 180 / np.pi, "°"),
                             "Joint angles with the widest population band", tmp))
    if env.get("hand_displacement"):
        sections.append(_fig(_envelope_figure(env, list(env["hand_displacement"]), "hand_displacement", 1000, "mm"),
                             "Hand-path envelope: right grip point displacement from each run's start", tmp))
    if env.get("moment"):
        mrows = []
        for k in _widest(env["moment"], 6):
            b = env["moment"][k]
            mrows.append((k, float(b["p5"][0]), float(b["p95"][0]), float(b["p5"][-1]), float(b["p95"][-1])))
        sections.append("<h3>Moment ranges of the operators (N·m), start and end</h3>"
                        + _table(("coordinate", "p5 start", "p95 start", "p5 end", "p95 end"), mrows))
    sections += _cycle_sections(env, tmp)
    sections += ["<h2>Ergonomic scores: nominal versus fatigued</h2>", *figs,
                 _study_params_section([r["run"].params for r in runs], runs[0]["assessment"]["settings"], info)]
    return _page(f"Ergonomic report: study {info.get('name', study.name)}", f"{len(runs)} operator runs", sections)


def _cycle_sections(env: Mapping[str, Any], tmp: Path) -> list[str]:
    """The study's cycle envelopes over normalised cycle time (summary.json ``envelopes.cycles``
    and ``exertion_cycles``): early against late cycles, and the cycles at Borg 2 against
    Borg 8; a sentence where the runs do not allow the comparison."""
    from ..core.analysis.cycle_envelopes import envelopes_from_json
    from .study_plots import AT_EXERTION, EARLY_LATE

    out: list[str] = []
    cycles, matched = env.get("cycles") or {}, env.get("exertion_cycles") or {}
    if not cycles and not matched:
        return out
    out.append("<h2>Cycles over normalised cycle time</h2><p>Per run the cycles are time-normalised to 0–100 % "
               "of their duration; the bands are the 5th–95th percentiles over the runs, the lines the "
               "medians.</p>")
    if cycles:
        out += [f"<h3>Early against late cycles ({cycles['runs']} runs)</h3>",
                *_cycle_figures(envelopes_from_json(cycles, ("early", "late")), EARLY_LATE, "Early against late", tmp)]
    out.append("<h3>At matched exertion: the cycle at Borg 2 against the cycle at Borg 8</h3>")
    if not matched:
        out.append("<p>No run of this study stored the exertion proxy's signal (a study run before it was stored, "
                   "or a scenario without the exertion proxy): no comparison at matched exertion.</p>")
        return out
    out.append(f"<p>{matched['runs']} runs reach Borg CR-10 8 and are compared; {matched['runs_not_reaching']} do "
               "not reach it within their run"
               + (f"; {matched['runs_without_exertion']} have no exertion signal" if matched["runs_without_exertion"]
                  else "") + ".</p>")
    if matched["runs"]:
        out += _cycle_figures(envelopes_from_json(matched, ("borg_2", "borg_8")), AT_EXERTION, "Borg 2 against 8",
                              tmp)
    return out


def _cycle_figures(arrays: Mapping[str, Any], pairs, title: str, tmp: Path) -> list[str]:
    from .study_plots import CYCLE_ANGLES, CYCLE_TORQUES, cycle_figure, cycle_hand_figure

    return [_fig(cycle_figure(arrays, "angle", CYCLE_ANGLES, "deg", 180.0 / np.pi, pairs),
                 f"{title}: right-arm and trunk angles over the cycle", tmp),
            _fig(cycle_figure(arrays, "moment", CYCLE_TORQUES, "N·m", 1.0, pairs),
                 f"{title}: shoulder and elbow torque commands over the cycle", tmp),
            _fig(cycle_hand_figure(arrays, pairs), f"{title}: right-hand path over the cycle (side and top view)",
                 tmp)]


def _study_software(runs: Sequence[Mapping]) -> Mapping[str, Any] | None:
    """The software record of the study's runs (result.json ``software``; None when written
    before it was recorded)."""
    return next((r["result"]["software"] for r in runs if r["result"].get("software")), None)


def _population_verdict(assessments: Sequence[Mapping]) -> list[str]:
    """Per method: the highest level the population reaches against its nominal movements."""
    out = []
    for m in ("rula", "reba", "en1005"):
        part = "overall" if m == "en1005" else "action_level"
        nominal = max(a["nominal_max"][m][part] for a in assessments)
        env = max(a["run_max"][m][part] for a in assessments)
        if m == "en1005":
            what, shown = "zone", (lambda v: f"'{en1005.zone_name(v)}'")
        else:
            what, shown = "action level", str
        out.append(f"{ea.METHOD_NAMES[m]}: the population envelope reaches {what} {shown(env)} against "
                   f"{shown(nominal)} in the operators' nominal movements"
                   + (" — higher than any nominal movement" if env > nominal else " — no higher"))
    return out


SCORE_RANGES = {"rula": (1, 7), "reba": (1, 15)}
"""Integer axes of the score plots: RULA grand scores 1-7, REBA 1-15 (McAtamney & Corlett 1993;
Hignett & McAtamney 2000)."""


def _band_plot(t, b, label: str, worst: str = "max", scores: tuple[int, int] | None = None):
    """Percentile band, median and worst operator over time. ``worst``: 'max' for a score
    (the highest is the worst), 'min' for a capacity (the least left is the worst);
    ``scores``: an integer score axis over that range."""
    from .ergonomics_plots import _plt
    plt = _plt()
    fig, ax = plt.subplots(figsize=(9, 3.2), constrained_layout=True)
    ax.fill_between(t, b["p5"], b["p95"], step="post", alpha=0.3, label="5–95 % of operators")
    ax.step(t, b["p50"], where="post", label="median operator")
    ax.step(t, b[worst], where="post", ls=":", label="worst operator")
    if scores is not None:
        ax.set_ylim(scores[0] - 0.5, scores[1] + 0.5)
        ax.set_yticks(range(scores[0], scores[1] + 1))
    ax.set_xlabel("time (s)")
    ax.set_ylabel(label)
    ax.legend(fontsize=8)
    return fig


def write_report(source: str | Path, out: str | Path, analysis_dir: str | Path | None = None,
                 at: float | None = None) -> Path:
    """Write the report of a bag or a study directory to ``out``; ``analysis_dir``: reuse what
    ``fatigue-dhm analyze`` wrote for the bag there instead of analysing it again; ``at``:
    for a study, the duration (s) the grid's "90 % reach it" refers to (default: the longest run)."""
    source, out = Path(source), Path(out)
    if not source.exists():
        raise ReportError(f"{source} does not exist")
    if analysis_dir is not None and not _is_bag(source):
        raise ReportError(f"--analysis is for a bag; {source} is not one")
    with tempfile.TemporaryDirectory(prefix="fatigue-dhm-report-") as tmp:
        from ..study.ergonomics import is_study
        if _is_bag(source):
            page = report_bag(source, Path(tmp), None if analysis_dir is None else Path(analysis_dir))
        elif is_study(source):
            page = report_study_dir(source, Path(tmp), at)
        elif source.is_dir():
            page = report_study(source, Path(tmp))
        else:
            raise ReportError(not_reportable(source))
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(page, encoding="utf-8")
    return out


def run_report(args) -> int:
    try:
        path = write_report(args.source, args.out, args.analysis, args.at)
    except OSError as exc:
        raise FileAccessError.of(exc) from exc
    print(f"wrote {path}")
    return 0


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "report", help="one self-contained HTML report of a run or a study",
        description="Write one self-contained HTML file (inline images and styles, no network) with the "
                    "scenario and operator(s), fatigue over time, movement variability, ergonomic scores "
                    "nominal versus fatigued and the parameters.")
    p.add_argument("source", help="a run's bag directory, or a study directory of bags")
    p.add_argument("--out", required=True, help="the HTML file to write")
    p.add_argument("--analysis", default=None, metavar="DIR",
                   help="for a bag: use the summary.json and plots 'fatigue-dhm analyze BAG --out DIR' wrote "
                        "(no second analysis)")
    p.add_argument("--at", type=float, default=None, metavar="SECONDS",
                   help="for a study: the duration at which the share capable per grid value is given "
                        "(default: the longest run)")
    p.set_defaults(func=run_report)
