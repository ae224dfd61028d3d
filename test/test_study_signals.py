"""A study stopped by a signal, or by the death of a Ray system process, stops cleanly (issue 23,
item 7): the finished run is kept, summary.json says what finished, the exit code is 128 + the
signal (1 for a dead Ray), and stderr is one line with the resume advice.

The study has two runs on 2 workers: 0.5 s of sim (finishes first) and 1000 s (still running
when the test stops the study). Each test waits for the short run's result, then acts.
"""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from fatigue_dhm_ros.tools.stop_signals import Stopped, stop_on_signals

ROOT = Path(__file__).resolve().parents[1]
DEADLINE = 300.0   # s: guards against hangs (Ray's start takes ~30 s on a loaded machine), never measured
STOP_DEADLINE = 90.0   # s a stopped study may take to exit (the old code ignored a background SIGINT)
STUDY = f"""/**:
  ros__parameters:
    study:
      name: stopped
      base: {ROOT / 'config' / 'reference.yaml'}
      population: {{source: sample, n: 1, sex: both, seed: 5}}
      grid:
        sim:
          duration: [0.5, 1000.0]
      output: {{bags: false}}
"""


def study_command(tmp_path) -> list[str]:
    (tmp_path / "study.yaml").write_text(STUDY)
    return [sys.executable, "-m", "fatigue_dhm_ros.cli", "study", str(tmp_path / "study.yaml"), "--out",
            str(tmp_path / "out"), "--workers", "2", "--quiet", "--no-plots"]


def wait_for_first_result(tmp_path, alive) -> None:
    end = time.monotonic() + DEADLINE
    while not list((tmp_path / "out" / "runs").glob("*/result.json")):
        assert alive(), "the study exited before its first run finished"
        assert time.monotonic() < end, "no run finished in time"
        time.sleep(0.5)


def exit_code_within(wait, kill, tmp_path) -> int:
    try:
        return wait(STOP_DEADLINE)
    except subprocess.TimeoutExpired:
        kill()
        pytest.fail(f"the study did not stop within {STOP_DEADLINE:.0f} s; stderr: "
                    f"{(tmp_path / 'err.txt').read_text()[-3000:]}")


def check_stopped(tmp_path, stderr: str, code: int, want: int) -> None:
    assert code == want, stderr
    assert stderr.count("\n") == 1 and "run the same command again to finish the rest" in stderr, stderr
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())["study"]
    assert (summary["runs"], summary["ok"], summary["pending"], summary["interrupted"]) == (2, 1, 1, True), summary


def stop_study(tmp_path, stop) -> tuple[int, str, str]:
    """Run the study in a session of its own, ``stop(pid)`` it once a run finished; (exit code,
    stdout, stderr)."""
    with open(tmp_path / "out.txt", "w") as out_file, open(tmp_path / "err.txt", "w") as err_file:
        proc = subprocess.Popen(study_command(tmp_path), cwd=ROOT, stdout=out_file, stderr=err_file,
                                start_new_session=True)
    try:
        wait_for_first_result(tmp_path, lambda: proc.poll() is None)
        stop(proc.pid)
        code = exit_code_within(proc.wait, proc.kill, tmp_path)
    finally:
        if proc.poll() is None:
            proc.kill()
    return code, (tmp_path / "out.txt").read_text(), (tmp_path / "err.txt").read_text()


@pytest.mark.slow   # a Ray study in a second process
def test_sigterm_to_the_process_group_stops_the_study_cleanly(tmp_path):
    """What `timeout`, SLURM and systemd send, to the whole group (Ray's own processes too): it
    gave Ray's C++ 'SIGTERM received' dump, exit 134 and no summary.json."""
    code, _, err = stop_study(tmp_path, lambda pid: os.killpg(pid, signal.SIGTERM))
    check_stopped(tmp_path, err, code, 143)
    assert "stopped by SIGTERM" in err


@pytest.mark.slow   # a Ray study in a second process
def test_sigint_stops_a_study_started_in_the_background_of_a_script(tmp_path):
    """`study ... &` in a non-interactive shell starts with SIGINT ignored: kill -INT did nothing."""
    cmd = " ".join(f"'{a}'" for a in study_command(tmp_path))
    script = f"{cmd} 2> '{tmp_path / 'err.txt'}' > /dev/null & echo $! > '{tmp_path / 'pid'}'; wait $!"
    shell = subprocess.Popen(["bash", "-c", script], cwd=ROOT)
    try:
        end = time.monotonic() + DEADLINE
        while not (tmp_path / "pid").is_file() or not (tmp_path / "pid").read_text().strip():
            assert time.monotonic() < end
            time.sleep(0.1)
        pid = int((tmp_path / "pid").read_text())
        wait_for_first_result(tmp_path, lambda: shell.poll() is None)
        os.kill(pid, signal.SIGINT)
        code = exit_code_within(shell.wait, lambda: os.kill(pid, signal.SIGKILL), tmp_path)
    finally:
        if shell.poll() is None:
            shell.kill()
    err = (tmp_path / "err.txt").read_text()
    check_stopped(tmp_path, err, code, 130)
    assert "stopped by SIGINT" in err


def child_pids(pid: int, name: str) -> list[int]:
    out = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)
        except OSError:
            continue
        comm = fields[0].split("(", 1)[1]
        if comm == name and int(fields[1].split()[1]) == pid:
            out.append(int(stat.parent.name))
    return out


@pytest.mark.slow   # a Ray study in a second process
def test_a_dead_raylet_gives_one_line_with_the_resume_advice(tmp_path):
    """It gave 48 lines of Ray's raylet dump, then waited minutes for Ray's heartbeat timeout."""
    def kill_raylet(pid):
        (raylet,) = child_pids(pid, "raylet")
        os.kill(raylet, signal.SIGKILL)

    code, out, err = stop_study(tmp_path, kill_raylet)
    check_stopped(tmp_path, err, code, 1)
    assert "Ray's raylet process died (killed by SIGKILL; its logs: " in err
    assert "Raylet is terminated" not in out + err


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM, signal.SIGHUP])
def test_each_stop_signal_raises_stopped_with_its_exit_code(sig):
    """In process: the handler is installed even where the signal was ignored (SIG_IGN, as a
    background job's SIGINT), and the previous handler is back afterwards."""
    before = signal.signal(sig, signal.SIG_IGN)
    try:
        with pytest.raises(Stopped) as caught:
            with stop_on_signals() as stop:
                os.kill(os.getpid(), sig)
                time.sleep(5)      # interrupted by the handler at once
        assert caught.value.exit_code == 128 + sig and stop.signum == sig
        assert isinstance(caught.value, KeyboardInterrupt)
        assert signal.getsignal(sig) == signal.SIG_IGN
        # an interrupt another layer re-raised plainly (ray.wait does) is mapped back to its signal
        assert stop.stopped(KeyboardInterrupt()).exit_code == 128 + sig
    finally:
        signal.signal(sig, before)


def test_a_signal_during_the_cleanup_is_recorded_not_raised():
    """Once the study writes its summary (``armed`` off), a first signal must not cut that short."""
    with stop_on_signals() as stop:
        stop.armed = False
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(0.1)         # the handler has run: nothing was raised
        assert stop.signum == signal.SIGTERM


HOLD = """
import os
from fatigue_dhm_ros.tools.ray_health import hold_ray_core_log_lines
with hold_ray_core_log_lines() as held:
    os.write(2, b"[2026-12-22 10:13:51,752 E 3574 3723] task_manager.cc:1562: Failed to push error\\n")
    os.write(2, b"progress 1\\rprogress 2\\rplain line\\n")
    held.discard = {discard}
print(len(held.lines))
"""


@pytest.mark.parametrize("discard", [True, False])
def test_ray_core_log_lines_are_held_and_dropped_only_when_ray_died(discard):
    """The driver's C++ log lines bypass Python (a dead raylet gave 'Failed to push error to driver'
    besides the study's one line): held while Ray runs, dropped only when Ray died; the rest passes."""
    res = subprocess.run([sys.executable, "-c", HOLD.format(discard=discard)], capture_output=True, timeout=60)
    assert res.returncode == 0 and res.stdout == b"1\n", res.stderr
    assert res.stderr.startswith(b"progress 1\rprogress 2\rplain line\n")
    assert (b"task_manager.cc" in res.stderr) is (not discard)
