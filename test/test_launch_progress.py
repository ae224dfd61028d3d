"""``launch`` progress bar (issue 14): the bar follows physics' progress lines, other lines pass."""
import io

from fatigue_dhm_ros.core.runtime.progress import Progress, parse_line
from fatigue_dhm_ros.tools.launcher import LogBar


def test_progress_line_parses_back():
    line = Progress(done=3000, total=30000, dt=0.01, wall=10.0).line()
    assert parse_line(f"[INFO] [1.2] [dhm.physics_node]: {line}; binding: arm_add_r:negative") == (30.0, 300.0)
    assert parse_line("[INFO] [1.2] [dhm.physics_node]: graph connected after 2.1 s") is None


def test_bar_follows_physics_log():
    out = io.StringIO()
    bar = LogBar(None, out=out)
    log = io.StringIO("[INFO] graph connected after 2.00 s\n"
                      + "".join(f"[INFO] {Progress(done=k, total=900, dt=0.01, wall=k / 300).line()}\n"
                                for k in (300, 600, 900))
                      + "[INFO] done: 900 steps\n")
    bar.follow(log).join(timeout=10.0)
    assert bar.bar.n == 9.0 and bar.bar.total == 9.0
    bar.close()
    text = out.getvalue()
    assert "graph connected after 2.00 s" in text and "done: 900 steps" in text
    assert "t = 3.00 s of 9.00 s" not in text   # progress lines become the bar, not log lines
    assert "9.0/9.0 sim s" in text


def test_bar_renders_on_a_pseudo_terminal(tmp_path, ros_domain_id):
    """``launch`` on a terminal (a pty: stderr is a tty) draws the tqdm bar of sim time, which
    ends at 100 % (physics' last progress line), and still prints the other log lines. The
    pty has no window size (0 x 0, as under `script`), where tqdm alone draws nothing."""
    import os
    import re
    import subprocess
    import sys
    import time
    from pathlib import Path

    config = Path(__file__).resolve().parents[1] / "config" / "reference.yaml"
    master, slave = os.openpty()
    proc = subprocess.Popen([sys.executable, "-m", "fatigue_dhm_ros.cli", "launch", str(config), "--duration", "0.5",
                             "--bag", str(tmp_path / "run")], stdin=slave, stdout=slave, stderr=slave,
                            start_new_session=True)
    os.close(slave)
    chunks, end = [], time.monotonic() + 300.0    # a guard against a hang, not a measured time
    while time.monotonic() < end:
        try:
            data = os.read(master, 65536)
        except OSError:    # EIO: every writer closed the terminal
            break
        if not data:
            break
        chunks.append(data)
    os.close(master)
    text = b"".join(chunks).decode(errors="replace")
    assert proc.wait(timeout=60) == 0, text[-3000:]
    frames = [re.sub(r"\x1b\[[0-9;?]*[A-Za-z]", "", f) for f in re.split(r"[\r\n]", text)]
    bars = [f for f in frames if "sim s [" in f]
    assert bars, text[-3000:]
    assert re.search(r"100%\|[#█]+\| 0\.5/0\.5 sim s \[", bars[-1]), bars[-1]   # full bar: "#" or "█"
    assert "graph connected" in text and "done: 50 steps" in text     # other lines pass above the bar
