"""``fatigue-dhm launch``: the five loop nodes, the viewer and the recorder, lock-step, for a duration.

Multi-process (default): one ``python -m fatigue_dhm_ros.nodes.<node> --ros-args
--params-file CONFIG -p ...`` per node, the same process list and parameters as
launch/fatigue_dhm.launch.py. ``--composed``: every node in this process on one executor.

The graph connects by the nodes' ready handshake (nodes/base.py): physics starts step 0
only when every publisher has matched its subscribers. The run ends when physics has
published ``duration / dt`` steps and the recorder has written them all. Ctrl-C, SIGTERM
or a node dying (named, with its exit code) stop every process cleanly; the bag is
always finalised by the recorder.

Stop order (processes): the nodes run in their own sessions, so only the launcher gets a
terminal's Ctrl-C and it stops them in data-flow order, each group exited before the next
is signalled: physics (no new step), the stages (they answer nothing more), the recorder
last. A stopping node flushes (waits for its readers' acknowledgments) before it exits and
the recorder drains its queues before it finalises, so the bag of a stopped run holds
every message any node published (nodes/base.py).
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

from ..core.config.namespace import PER_GRAPH_GLOBALS, graph_name
from ..core.runtime.progress import parse_line
from ..node_list import LAUNCHED, LAUNCHER_PID_ENV, PHYSICS, RECORDER, STAGE_NODES, VIEWER
from .simulate import add_run_arguments, duration_problem

STOP_GRACE = 15.0  # s a node gets to exit after SIGINT before SIGTERM, then SIGKILL
STOP_ORDER = ((PHYSICS,), STAGE_NODES[1:] + (VIEWER,), (RECORDER,))
"""Groups stopped one after the other: the producer first, the recorder last."""


def register(sub) -> None:
    p = sub.add_parser("launch", help="run the node graph (5 nodes + viewer + recorder) lock-step and record a bag",
                       description="Start physics, dummy controller, strength estimator, fatigue and "
                                   "constrained controller nodes plus the viewer (live markers and wrenches) "
                                   "and the recorder, run lock-step for the duration and stop everything; "
                                   "the bag is always finalised.")
    add_run_arguments(p)
    p.add_argument("--composed", action="store_true", help="all nodes in this process on one executor")
    p.add_argument("--executor", choices=("events", "single"), default=None,
                   help="rclpy executor (default: launch.executor of the file, else events)")
    p.add_argument("--timeout", type=float, default=None,
                   help="s a stage may wait for an input before the run fails (launch.timeout)")
    p.add_argument("--quiet", action="store_true", help="no progress bar (shown only on a terminal)")
    p.add_argument("--namespace", default=None, metavar="NAME",
                   help="ROS namespace of the nodes and their topics (default dhm: the contract's /dhm/... "
                        "names); two graphs in one ROS domain need two namespaces")
    p.set_defaults(func=run)


def overrides(args) -> dict:
    """Parameters the launcher sets on top of the file (same for every node)."""
    out = {"launch.record": True, "use_sim_time": True,    # physics (the /clock source) turns use_sim_time off
           "launch.viewer": getattr(args, "viewer", True)}  # False when the file says viz.enabled: false
    if args.duration is not None:
        out["sim.duration"] = float(args.duration)
    if args.executor is not None:
        out["launch.executor"] = args.executor
    if args.timeout is not None:
        out["launch.timeout"] = float(args.timeout)
    return out


def recorder_overrides(args) -> dict:
    out = {"recorder.path": str(Path(args.bag).absolute()), "recorder.storage": args.storage}
    if getattr(args, "compression", None) is not None:
        out["recorder.compression"] = args.compression
    return out


def ros_args(config: str, params: dict, namespace: str | None = None) -> list[str]:
    """``--ros-args``: the params file, ``-p`` overrides and, given a namespace, ``-r __ns:=/NAME``."""
    out = ["--ros-args", "--params-file", str(Path(config).absolute())]
    for k, v in params.items():
        value = ("true" if v else "false") if isinstance(v, bool) else repr(v) if isinstance(v, float) else str(v)
        out += ["-p", f"{k}:={value}"]
    if namespace is not None:
        out += ["-r", f"__ns:={absolute_namespace(namespace)}"]
        out += [x for topic in PER_GRAPH_GLOBALS for x in ("-r", f"{topic}:={graph_name(topic, namespace)}")]
    return out


def absolute_namespace(name: str) -> str:
    return "/" + name.strip("/")


def namespace_problem(name: str | None) -> str | None:
    """Why ``name`` is not a valid ROS namespace (rclpy's own check), or None."""
    if name is None:
        return None
    from rclpy.exceptions import InvalidNamespaceException
    from rclpy.validate_namespace import validate_namespace

    try:
        validate_namespace(absolute_namespace(name))
    except InvalidNamespaceException as exc:
        return f"--namespace {name!r} is not a valid ROS namespace: {str(exc).splitlines()[0]}"
    return None


def node_command(node: str, config: str, params: dict, namespace: str | None = None) -> list[str]:
    return [sys.executable, "-m", f"fatigue_dhm_ros.nodes.{node}", *ros_args(config, params, namespace)]


def _check_config(args) -> str | None:
    """Validate the file as the nodes will (every check they run, nodes/preflight.py; ~0.1 s,
    before any process starts)."""
    from ..core.config.params import ParameterError, load_params
    from ..nodes.preflight import check_node_params

    problem = duration_problem(args.duration) or namespace_problem(getattr(args, "namespace", None))
    if problem:
        return problem
    if getattr(args, "compression", None) not in (None, "none") and args.storage != "mcap":
        return f"--compression {args.compression} needs --storage mcap"

    try:
        sc = check_node_params({**load_params(args.config), **overrides(args), **recorder_overrides(args)})
        args.viewer = sc.config.viz.enabled    # no viewer process for a run without viz
    except ParameterError as exc:
        return f"error in {args.config}: {exc}"
    if Path(args.bag).exists():
        return f"bag {args.bag} already exists"
    return None


def run(args) -> int:
    from ..errors import UsageError

    problem = _check_config(args)
    if problem:
        raise UsageError(problem)
    t0 = time.perf_counter()
    code = run_composed(args) if args.composed else run_processes(args)
    wall = time.perf_counter() - t0
    if Path(args.bag, "metadata.yaml").is_file():
        print(f"fatigue-dhm launch: bag {args.bag} ({wall:.1f} s wall)")
    hint = unfinished_bag_hint(args.bag)
    if hint:
        print(f"fatigue-dhm launch: {hint}", file=sys.stderr)
    return code


# ---------------------------------------------------------------------------- processes

class LogBar:
    """A tqdm bar of the run's sim time, fed by the progress lines of physics' log
    (core/runtime/progress.py ``Progress.line``, every ``launch.progress_period`` s); every other
    line of that log is passed on to ``out`` above the bar."""

    def __init__(self, total_s: float | None, out=None):
        from tqdm import tqdm

        self.out = out or sys.stderr
        # the terminal's size, 80 x 24 where it reports none (a pty without a window size, as
        # under `script`): tqdm reads 0 rows as -1 and then draws nothing at all
        size = shutil.get_terminal_size()
        self.bar = tqdm(total=total_s, unit="sim s", file=self.out, ncols=size.columns, nrows=size.lines,
                        bar_format="{l_bar}{bar}| {n:.1f}/{total_fmt} sim s [{elapsed}<{remaining}]")

    def feed(self, line: str) -> None:
        progress = parse_line(line)
        if progress is None:
            self.bar.write(line.rstrip("\n"), file=self.out)
            return
        done, total = progress
        self.bar.total = total
        self.bar.update(done - self.bar.n)

    def follow(self, stream) -> threading.Thread:
        """Read ``stream`` (physics' stderr) line by line in a thread until it closes."""
        def run():
            for line in stream:
                self.feed(line)
        thread = threading.Thread(target=run, name="launch-progress", daemon=True)
        thread.start()
        return thread

    def close(self) -> None:
        self.bar.close()


class Graph:
    """The child processes of one run; stops them all on any exit path."""

    def __init__(self, args):
        self.args = args
        self.procs: dict[str, subprocess.Popen] = {}
        self.stopping = False
        # a progress bar only on a terminal: elsewhere physics' log goes through untouched
        self.bar = None if getattr(args, "quiet", False) or not sys.stderr.isatty() else LogBar(None)
        self._follower = None

    def start(self) -> None:
        base = overrides(self.args)
        for node in (n for n in LAUNCHED if n != VIEWER or base["launch.viewer"]):
            params = {**base, **(recorder_overrides(self.args) if node == RECORDER else {})}
            command = node_command(node, self.args.config, params, getattr(self.args, "namespace", None))
            piped = self.bar is not None and node == PHYSICS
            # the node stops itself if this process dies without stopping it (nodes/base.launcher_gone)
            env = {**os.environ, LAUNCHER_PID_ENV: str(os.getpid())}
            self.procs[node] = subprocess.Popen(command, start_new_session=True, env=env,
                                                **({"stderr": subprocess.PIPE, "text": True} if piped else {}))
            if piped:
                self._follower = self.bar.follow(self.procs[node].stderr)

    def stop(self, grace: float = STOP_GRACE) -> None:
        """Stop every running node group by group in :data:`STOP_ORDER`; a group is gone
        (exited, or escalated to SIGKILL) before the next one is signalled."""
        for group in STOP_ORDER:
            self._stop_group([n for n in group if n in self.procs], grace)
        if self._follower is not None:
            self._follower.join(timeout=5.0)
        if self.bar is not None:
            self.bar.close()

    def _stop_group(self, order: list[str], grace: float) -> None:
        """SIGINT the nodes of one group, escalate to SIGTERM, then SIGKILL if needed."""
        for sig, wait in ((signal.SIGINT, grace), (signal.SIGTERM, 5.0), (signal.SIGKILL, 5.0)):
            alive = [n for n in order if self.procs[n].poll() is None]
            if not alive:
                return
            for n in alive:
                try:
                    self.procs[n].send_signal(sig)
                except ProcessLookupError:
                    pass
            deadline = time.monotonic() + wait
            for n in alive:
                try:
                    self.procs[n].wait(timeout=max(0.0, deadline - time.monotonic()))
                except subprocess.TimeoutExpired:
                    print(f"fatigue-dhm launch: {n} (pid {self.procs[n].pid}) still running "
                          f"after {signal.Signals(sig).name}", file=sys.stderr)

    def watch(self, recorder_grace: float) -> int:
        """Wait for the end of the run; 0 = complete, 1 = a node failed, 130 = interrupted.

        Physics and the recorder both exit 0 at the end, in either order: the recorder is done
        once it holds every message of the last step, which may be before physics (flushing,
        closing) has exited. Each waits ``recorder_grace`` s for the other."""
        physics_done_at = None
        recorder_done_at = None
        while True:
            if self.stopping:
                return 130
            codes = {n: p.poll() for n, p in self.procs.items()}
            for n, c in codes.items():
                if c is None:
                    continue
                if c != 0:
                    print(f"fatigue-dhm launch: {n} {exit_text(c, self.procs[n].pid)}; stopping the graph",
                          file=sys.stderr)
                    return 1
                if n not in (PHYSICS, RECORDER):
                    print(f"fatigue-dhm launch: {n} exited before the end of the run; stopping the graph",
                          file=sys.stderr)
                    return 1
            if codes[PHYSICS] == 0:
                physics_done_at = physics_done_at or time.monotonic()
                if codes[RECORDER] == 0:
                    return 0
                if time.monotonic() - physics_done_at > recorder_grace:
                    print("fatigue-dhm launch: recorder did not receive every message of the last step; "
                          "stopping it (the bag is finalised with what it has)", file=sys.stderr)
                    return 1
            elif codes[RECORDER] == 0:
                recorder_done_at = recorder_done_at or time.monotonic()
                if time.monotonic() - recorder_done_at > recorder_grace:
                    print(f"fatigue-dhm launch: physics did not exit within {recorder_grace:.1f} s of the "
                          f"recorder, which had recorded every step; stopping it", file=sys.stderr)
                    return 1
            time.sleep(0.05)  # polling child processes, not waiting for discovery


def exit_text(code: int, pid: int) -> str:
    """How a node process ended, for the launcher's line: the signal that killed it (a negative
    return code) or its exit code, and where its log is (the terminal above; its ROS log file)."""
    log = node_log_file(pid)
    where = f"its ROS log: {log}" if log is not None else "no ROS log file of it"
    if code < 0:
        try:
            name = signal.Signals(-code).name
        except ValueError:
            name = f"signal {-code}"
        return (f"was killed by {name} (exit code {code}): it could not log an error of its own; "
                f"{where}")
    what = "bad parameters" if code == 2 else "failed"
    return f"exited with code {code} ({what}; its output is above, {where})"


def node_log_file(pid: int) -> Path | None:
    """The ROS log file of the node process ``pid`` (rcl's ``<executable>_<pid>_<ms>.log`` in
    rclpy's logging directory: ROS_LOG_DIR, else ROS_HOME/log, else ~/.ros/log), or None."""
    from rclpy.logging import get_logging_directory

    try:
        found = sorted(Path(get_logging_directory()).glob(f"*_{pid}_*.log"))
    except OSError:
        return None
    return found[-1] if found else None


def unfinished_bag_hint(bag: str | Path) -> str | None:
    """The advice for a bag the run left without metadata.yaml (a recorder killed by a signal
    cannot finalise), or None when the bag is finalised or was never created."""
    bag = Path(bag)
    if not bag.is_dir() or (bag / "metadata.yaml").is_file():
        return None
    return (f"bag {bag} was not finalised (no metadata.yaml: the recorder was stopped before it could "
            f"close the bag); `fatigue-dhm bag recover {bag}` rebuilds it from its complete messages")


def run_processes(args) -> int:
    graph = Graph(args)

    def _stop(signum, frame):
        graph.stopping = True

    old = {s: signal.signal(s, _stop) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        graph.start()
        code = graph.watch(recorder_grace=args.timeout or 30.0)
        if code == 130:
            print("fatigue-dhm launch: interrupted; stopping the graph", file=sys.stderr)
    finally:
        graph.stop()
        for s, h in old.items():
            signal.signal(s, h)
    return code


# ---------------------------------------------------------------------------- composed

def composed_nodes(args=None):
    """One instance of every node class (stages + recorder), as in the process graph."""
    from ..nodes.constrained_controller_node import ConstrainedControllerNode
    from ..nodes.dummy_controller_node import DummyControllerNode
    from ..nodes.fatigue_node import FatigueNode
    from ..nodes.physics_node import PhysicsNode
    from ..nodes.recorder_node import RecorderNode
    from ..nodes.strength_estimator_node import StrengthEstimatorNode
    from ..nodes.viewer_node import ViewerNode

    classes = [RecorderNode, PhysicsNode, DummyControllerNode, StrengthEstimatorNode, FatigueNode,
               ConstrainedControllerNode] + ([ViewerNode] if getattr(args, "viewer", True) else [])
    nodes = []
    try:
        for cls in classes:
            extra = {}
            if cls is RecorderNode:
                from rclpy.parameter import Parameter
                extra["parameter_overrides"] = [Parameter(k, value=v) for k, v in recorder_overrides(args).items()]
            nodes.append(cls(**extra))
    except BaseException:
        for n in nodes:
            n.close()
            n.destroy_node()
        raise
    return nodes


def run_composed(args) -> int:
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    from ..nodes.base import spin

    # SIGINT/SIGTERM are spin's: stop publishing, flush, drain into the bag, finalise
    rclpy.init(args=ros_args(args.config, overrides(args), getattr(args, "namespace", None)),
               signal_handler_options=SignalHandlerOptions.NO)
    try:
        nodes = composed_nodes(args)   # a ParameterError reaches cli.main (one line, exit 2)
        code = spin(nodes, nodes[0].cfg.executor)
        if code:
            failed = [f"{n.get_name()}: {n.error}" for n in nodes if n.error is not None]
            print(f"fatigue-dhm launch: {'; '.join(failed) or 'failed'}", file=sys.stderr)
        elif not all(n.done for n in nodes if n.FINISHES):
            print("fatigue-dhm launch: interrupted; bag finalised", file=sys.stderr)
            return 130
        return code
    finally:
        rclpy.try_shutdown()


if __name__ == "__main__":  # pragma: no cover - convenience: python -m fatigue_dhm_ros.tools.launcher launch ...
    from ..cli import main

    sys.exit(main(sys.argv[1:]))
