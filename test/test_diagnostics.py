"""Progress and /diagnostics of a running graph: the line `launch` prints and the
DiagnosticArray physics publishes (rate, sim time, real-time factor, binding bounds, drops)."""
import subprocess
import sys
from pathlib import Path

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.executors import SingleThreadedExecutor

from fatigue_dhm_ros.core.model import names
from fatigue_dhm_ros.core.runtime.progress import Progress, binding_bounds

CONFIG = Path(__file__).resolve().parents[1] / "config" / "reference.yaml"
DEADLINE = 300.0


def test_progress_line_by_hand():
    p = Progress(done=3000, total=90000, dt=0.01, wall=10.0)
    assert p.rate == 300.0 and p.real_time_factor == 3.0 and p.left_s == 290.0
    assert p.line() == "t = 30.00 s of 900.00 s (3 %), 300 steps/s, 3.00x real time, 4 min 50 s left"
    assert Progress(0, 10, 0.01, 0.0).left_s is None


def test_binding_bounds_names_coordinate_and_direction():
    tau, bounds = np.zeros(36), np.full((36, 2), 50.0)
    i, j = names.COORDINATES.index("arm_add_r"), names.COORDINATES.index("elbow_flex_r")
    tau[i], bounds[i, 1] = -12.0, 12.0          # adduction bound reached from below
    tau[j] = 49.0                                # 1 N·m short of its bound: free
    assert binding_bounds(tau, bounds, tolerance=1e-3) == ["arm_add_r:negative"]
    assert binding_bounds(tau, bounds, tolerance=1.5) == ["arm_add_r:negative", "elbow_flex_r:positive"]


def test_running_graph_reports_progress_and_diagnostics(tmp_path, ros_domain_id):
    cfg = tmp_path / "fast_reports.yaml"
    cfg.write_text(CONFIG.read_text().replace("    sim:\n", "    launch:\n      progress_period: 0.5\n    sim:\n"))
    proc = subprocess.Popen([sys.executable, "-m", "fatigue_dhm_ros.cli", "launch", str(cfg), "--duration", "8",
                             "--bag", str(tmp_path / "run")], stderr=subprocess.PIPE, text=True)
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = rclpy.create_node("diagnostics_watcher", context=ctx)
    got = []
    node.create_subscription(DiagnosticArray, "/diagnostics", got.append, 10)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    try:
        while not got and proc.poll() is None:
            ex.spin_once(timeout_sec=0.1)
    finally:
        ex.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)
    _, err = proc.communicate(timeout=DEADLINE)
    assert proc.returncode == 0, err
    assert got, "no /diagnostics message during the run"
    (status,) = got[0].status
    values = {kv.key: kv.value for kv in status.values}
    keys = {"sim_time_s", "steps_per_s", "real_time_factor", "binding_fatigued_bounds", "messages_dropped"}
    assert keys <= set(values)
    assert 0 < float(values["sim_time_s"]) <= 8.0 and values["messages_dropped"] == "0"
    assert "s of 8.00 s" in err and "steps/s" in err and "left" in err
