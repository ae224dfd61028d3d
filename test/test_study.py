"""Population studies (fatigue_dhm_ros/study/runner.py, tools/study.py) on a local Ray with 2 workers.

One Ray session for the module (its start-up takes seconds); runs of 0.5 s of sim.
"""
import json
import textwrap
from types import SimpleNamespace

import numpy as np
import pytest

from fatigue_dhm_ros.core.config.params import dump_params
from fatigue_dhm_ros.study.runner import (
    RESULT_FILE,
    StudyError,
    compact_from_steps,
    execute_run,
    load_signals,
    load_study,
    write_run,
)

DURATION = 0.5


def _write(tmp_path, body: str, name="study.yaml"):
    p = tmp_path / name
    p.write_text("/**:\n  ros__parameters:\n    study:\n" + textwrap.indent(textwrap.dedent(body), " " * 6))
    return p


STUDY = f"""\
name: test
base: reference.yaml
duration: {DURATION}
population: {{source: sample, n: 2, sex: both, seed: 5}}
noise: {{seeds: [3]}}
grid:
  physics:
    max_base_velocity: [10.0, 1.0e-6]   # 1e-6 m/s: the first step diverges
  strength:
    scale_of:
      arm_add_r: [1.0, 0.02]            # 0.02: an adduction bound binds within the run (Γ_max of #10)
output: {{bags: true}}
"""


@pytest.fixture(scope="module")
def ray_session():
    ray = pytest.importorskip("ray")
    from fatigue_dhm_ros.tools.study import start_ray

    start_ray(2)
    yield ray
    ray.shutdown()


@pytest.fixture(scope="module")
def finished(ray_session, tmp_path_factory):
    from fatigue_dhm_ros.tools.study import run_study

    tmp = tmp_path_factory.mktemp("study")
    study = load_study(_write(tmp, STUDY))
    summary = run_study(study, tmp / "out", workers=2, progress=False)
    return study, tmp / "out", summary


@pytest.mark.slow   # a Ray study
def test_failing_runs_are_recorded_and_the_study_goes_on(finished):
    study, out, summary = finished
    assert summary["study"]["runs"] == 8 and len(summary["runs"]) == 8
    status = {r["id"]: r["status"] for r in summary["runs"]}
    for spec in study.runs:
        want = "diverged" if spec.grid["physics.max_base_velocity"] < 1 else "ok"
        assert status[spec.id] == want
    bad = [r for r in summary["runs"] if r["status"] == "diverged"]
    assert all("max_base_velocity" in r["error"] for r in bad)
    assert summary["study"]["ok"] == 4 and summary["study"]["failed"] == 4
    env = summary["envelopes"]
    assert env["runs"] == 4
    assert set(env["angle"]["arm_add_r"]) == {"p5", "p50", "p95"}
    lo, mid, hi = (np.array(env["moment"]["arm_add_r"][k]) for k in ("p5", "p50", "p95"))
    assert (lo <= mid).all() and (mid <= hi).all()
    assert sorted(p.name for p in (out / "plots").iterdir()) == [
        "binding_vs_operator.png", "percent_capable.png", "population_arm_angles.png", "population_hand_path.png",
        "population_torques.png", "time_to_stop.png"]
    # runs without a task stop criterion: every one right-censored at its end, the share stays 1
    assert summary["capable"]["censored"] == 4 and summary["capable"]["curve"]["share"] == [1.0]
    assert (out / "operators.csv").read_text().count("\n") == 1 + 8


@pytest.mark.slow   # a Ray study
def test_each_run_equals_simulate_of_its_parameters(finished, tmp_path):
    """The study's compact result = the same computation on the bag `simulate` records."""
    from fatigue_dhm_ros.core.analysis.indicators import human_from_params
    from fatigue_dhm_ros.core.bagio.rundata import load_run
    from fatigue_dhm_ros.tools.simulate import simulate

    study, out, summary = finished
    ok = [s for s in study.runs if s.grid["physics.max_base_velocity"] > 1]
    assert len(ok) == 4
    for spec in ok:
        cfg = tmp_path / f"{spec.id}.yaml"
        cfg.write_text(dump_params(spec.params))
        bag = tmp_path / f"{spec.id}-bag"
        simulate(str(cfg), None, str(bag))
        run = load_run(bag)
        rows = [SimpleNamespace(time=run.times[k], q=run.q[k], base=run.base[k], tau_cmd=run.tau_cmd[k],
                                effort=run.effort[k], tau_des=run.tau_des[k], max_torque=run.max_torque[k],
                                fatigued_max_torque=run.fatigued_max_torque[k],
                                fatigue_state=run.fatigue_state[k], contact_wrenches=run.contact_wrenches[k])
                for k in range(len(run.times))]
        binding, signals = compact_from_steps(rows, run.params, human_from_params(run.params), spec.decimation)
        result = json.loads((out / "runs" / spec.id / RESULT_FILE).read_text())
        assert result["binding_times"].keys() == binding.keys()
        for unit, t in binding.items():     # bag times are stamps (ns): equal to 1e-9 s
            assert (t is None) == (result["binding_times"][unit] is None)
            assert t is None or t == pytest.approx(result["binding_times"][unit], abs=1e-9)
        weak = spec.grid["strength.scale_of.arm_add_r"] < 1
        binds = any(binding[f"arm_add_r.{d}"] is not None for d in ("positive", "negative"))
        assert binds == weak, binding
        assert result["steps"] == len(run.times) == round(DURATION / 0.01)
        stored = load_signals(out / "runs", spec.id)
        assert sorted(stored) == sorted(signals)
        np.testing.assert_allclose(stored["time"], signals["time"], rtol=0, atol=1e-9)  # bag stamps: ns
        for k, v in signals.items():
            if k != "time":
                assert np.array_equal(stored[k], v), k
        assert not np.array_equal(stored["effort"][1:], stored["tau_cmd"][:-1])   # noise reached the body
        study_bag = load_run(out / "runs" / spec.id / "bag")                     # the optional bag
        assert np.array_equal(study_bag.q, run.q) and np.array_equal(study_bag.effort, run.effort)


@pytest.mark.slow   # a Ray study
def test_second_invocation_skips_every_finished_run(finished):
    from fatigue_dhm_ros.tools.study import run_study

    study, out, _ = finished
    stamps = {p: p.stat().st_mtime_ns for p in (out / "runs").glob(f"*/{RESULT_FILE}")}
    assert len(stamps) == 8
    again = run_study(load_study(study.path), out, workers=2, progress=False, plots=False)
    assert again["study"]["skipped_on_disk"] == 8 and again["study"]["new_runs"] == 0
    assert {p: p.stat().st_mtime_ns for p in stamps} == stamps
    assert [r["status"] for r in again["runs"]] == [r["status"] for r in json.loads(
        (out / "summary.json").read_text())["runs"]]


@pytest.mark.slow   # a Ray study
def test_a_duplicate_result_is_not_written_twice(finished):
    """What a second attempt of a finished run meets: the run on disk stays as it is."""
    study, out, _ = finished
    spec = study.runs[0]
    path = out / "runs" / spec.id / RESULT_FILE
    before = path.read_bytes(), path.stat().st_mtime_ns
    result = json.loads(before[0])
    assert not write_run(out / "runs", {**result, "status": "failed"}, {"time": np.zeros(0)})
    assert execute_run(spec.as_dict(), out / "runs") == result
    assert (path.read_bytes(), path.stat().st_mtime_ns) == before
    assert not list((out / "runs").glob(".tmp-*")) and not list((out / "runs").glob(".bag-*"))


@pytest.mark.parametrize("body, key", [
    ("base: no_such_scenario.yaml\n", "study.base"),
    ("base: reference.yaml\npopulation: {source: sample, n: 0}\n", "study.population.n"),
    ("base: reference.yaml\ngrid: {fatigue: {bogus: [1.0]}}\n", "fatigue.bogus"),
    ("base: reference.yaml\ngrid: {fatigue: {imposed: {load: [0.5, 1.5]}}}\n", "study.grid.fatigue.imposed.load"),
    ("base: reference.yaml\ngrid: {human: {mass: [70.0]}}\n", "study.grid.human.mass"),
    ("base: reference.yaml\npopulation: {size: 3}\n", "study.population.size"),
    ("base: reference.yaml\nnoise: {seeds: [-1]}\n", "study.noise.seeds"),
])
def test_bad_study_files_fail_before_any_run_naming_the_key(tmp_path, body, key):
    with pytest.raises(StudyError, match=key.replace(".", r"\.")):
        load_study(_write(tmp_path, body))


def test_study_cli_reports_a_bad_file_with_exit_2(tmp_path, capsys):
    from fatigue_dhm_ros.cli import main

    p = _write(tmp_path, "base: reference.yaml\npopulation: {source: sample, n: 0}\n")
    assert main(["study", str(p), "--out", str(tmp_path / "out")]) == 2
    assert "study.population.n" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_shipped_study_files_load():
    small = load_study("config/study_small.yaml")
    assert len(small.runs) == 8 and small.runs[0].params["sim.duration"] == 30.0
    presets = load_study("config/study_presets.yaml")
    assert [r.operator["preset"] for r in presets.runs] == ["male-p5", "male-p50", "male-p95", "female-p5",
                                                           "female-p50", "female-p95"]
    assert len({r.id for r in small.runs + presets.runs}) == 14


# --------------------------------------------------------------------------- a `ray start` cluster

def _free_ports(n: int) -> list[int]:
    import socket

    socks = [socket.socket() for _ in range(n)]
    try:
        for s in socks:
            s.bind(("127.0.0.1", 0))
        return [s.getsockname()[1] for s in socks]
    finally:
        for s in socks:
            s.close()


def _kill_cluster(proc, temp_dir: str) -> None:
    """Stop the `ray start --block` process group this test started, then any process of
    that cluster (its unique temp dir on the command line) still alive: ours, by pid."""
    import os
    import signal
    import subprocess
    import time
    from pathlib import Path

    for sig, wait in ((signal.SIGTERM, 10.0), (signal.SIGKILL, 10.0)):
        try:
            os.killpg(proc.pid, sig)
        except ProcessLookupError:
            break
        try:
            proc.wait(timeout=wait)
            break
        except subprocess.TimeoutExpired:
            continue
    deadline = time.monotonic() + 10.0
    while time.monotonic() < deadline:
        left = []
        for p in Path("/proc").iterdir():
            if p.name.isdigit():
                try:
                    if temp_dir.encode() in (p / "cmdline").read_bytes():
                        left.append(int(p.name))
                except OSError:
                    pass
        if not left:
            return
        for pid in left:
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        time.sleep(0.5)


@pytest.fixture(scope="module")
def ray_cluster(tmp_path_factory):
    """A one-node Ray cluster started with `ray start --head --block` on ports of its own and
    a temp dir of its own (short: Ray's socket paths must fit 107 bytes); stopped at the end."""
    import os
    import shutil
    import subprocess
    import sys
    import tempfile
    import time
    from pathlib import Path

    pytest.importorskip("ray")
    ray_cli = Path(sys.executable).parent / "ray"
    ray_cli = str(ray_cli) if ray_cli.is_file() else shutil.which("ray")
    if ray_cli is None:
        pytest.skip("no `ray` command beside this Python or on PATH: `ray start` is impossible here")
    temp_dir = tempfile.mkdtemp(prefix="ray", dir="/tmp")
    gcs, node, obj, agent, agent_grpc, env_agent, metrics = _free_ports(7)
    log = tmp_path_factory.mktemp("ray_cluster") / "ray_start.log"
    cmd = [ray_cli, "start", "--head", "--block", "--node-ip-address", "127.0.0.1", "--port", str(gcs),
           "--node-manager-port", str(node), "--object-manager-port", str(obj),
           "--dashboard-agent-listen-port", str(agent), "--dashboard-agent-grpc-port", str(agent_grpc),
           "--runtime-env-agent-port", str(env_agent), "--metrics-export-port", str(metrics),
           "--num-cpus", "2", "--include-dashboard", "false",
           "--disable-usage-stats", "--temp-dir", temp_dir]
    with open(log, "wb") as out:
        proc = subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT, start_new_session=True,
                                env={**os.environ, "RAY_USAGE_STATS_ENABLED": "0"})
    address = f"127.0.0.1:{gcs}"
    try:
        deadline = time.monotonic() + 180.0      # Ray waits up to 30 s per raylet start; a busy host is slow
        while True:
            if proc.poll() is not None:
                pytest.fail(f"`ray start --head` exited with {proc.returncode}:\n{log.read_text()[-3000:]}")
            status = subprocess.run([ray_cli, "status", "--address", address], capture_output=True, text=True)
            if status.returncode == 0 and "CPU" in status.stdout:
                break
            if time.monotonic() > deadline:
                pytest.fail(f"the `ray start` cluster was not up within 180 s:\n{log.read_text()[-3000:]}")
            time.sleep(2.0)
        yield address
    finally:
        _kill_cluster(proc, temp_dir)
        shutil.rmtree(temp_dir, ignore_errors=True)


@pytest.mark.slow   # a Ray study
def test_address_joins_a_ray_start_cluster_with_the_local_results(finished, ray_cluster, tmp_path):
    """`fatigue-dhm study ... --address` on a cluster of `ray start --head`: every run's result
    and signals equal those of the local mode (the `finished` study above)."""
    import subprocess
    import sys

    study, local_out, local = finished
    out = tmp_path / "cluster"
    proc = subprocess.run([sys.executable, "-m", "fatigue_dhm_ros.cli", "study", str(study.path), "--out", str(out),
                           "--address", ray_cluster, "--quiet", "--no-plots"],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    remote = json.loads((out / "summary.json").read_text())
    assert remote["study"]["address"] == ray_cluster and remote["study"]["new_runs"] == 8
    assert [r["id"] for r in remote["runs"]] == [r["id"] for r in local["runs"]]
    pids = set()
    for spec in study.runs:
        a = json.loads((local_out / "runs" / spec.id / RESULT_FILE).read_text())
        b = json.loads((out / "runs" / spec.id / RESULT_FILE).read_text())
        pids.add(b.pop("worker_pid"))
        for r in (a, b):
            for k in ("wall_s", "steps_per_s", "worker_pid"):
                r.pop(k, None)
        assert a == b, spec.id
        sa, sb = load_signals(local_out / "runs", spec.id), load_signals(out / "runs", spec.id)
        assert sorted(sa) == sorted(sb)
        for k in sa:
            assert np.array_equal(sa[k], sb[k]), (spec.id, k)
        assert (b["bag"] is None) == (a["bag"] is None)
    assert remote["envelopes"] == local["envelopes"]
    import os
    assert os.getpid() not in pids          # the runs ran in the cluster's workers, not in this process
