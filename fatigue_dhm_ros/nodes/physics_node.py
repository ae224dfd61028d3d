"""Physics node: publishes state k (joint_states, base_state, contact_wrenches,
external_wrench; /clock every ``launch.clock_decimation``-th step; the viewer feeds every
``viz.decimation``-th, nodes/base.py), advances to k+1 when /dhm/torque_command of step k arrives.

It starts step 0 only after the ready handshake of every node of the graph, and stops
after ``sim.duration`` (``sim.duration / sim.dt`` published states). It fails the run
when no torque command arrives within ``launch.timeout + max(1 s, launch.timeout)``
(after the waiting stages have named their missing input) or the simulation diverges.

It also takes a user's wrench on ``/dhm/external_wrench_input`` (geometry_msgs/WrenchStamped,
``header.frame_id`` = a body of the run, force and torque in world axes; messages.py
``decode_wrench_input``), at any time: the wrench is added from the next state it publishes
on (so the controllers know it, zero-order hold as the scheduled perturbations) and held
until replaced; /dhm/external_wrench and the bag carry the applied sum. A bad input is
logged and dropped.

Every ``launch.progress_period`` s (wall, default 5) it logs the progress (sim time of total,
steps/s, real-time factor, time left; ``launch`` shows it) and publishes a
diagnostic_msgs/DiagnosticArray on /diagnostics: those numbers, the fatigued bounds the
last torque command reaches, and the messages dropped.
"""

from __future__ import annotations

import json
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import WrenchStamped
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import String

from .. import messages
from ..core.runtime.progress import Progress, binding_bounds, status_values
from ..core.runtime.scenario import Scenario
from ..core.runtime.stages import PhysicsStage
from ..messages.bundle import pack_bundle
from ..messages.contract import relative_name
from .base import (
    BOUNDS_FEED,
    LATEST_QOS,
    READY,
    READY_QOS,
    READY_SUB_QOS,
    RUN_END,
    STATE_BUNDLE,
    LoopNode,
    StageError,
    expected_nodes,
    main_for,
    msg_class,
)

INPUT_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                       history=HistoryPolicy.KEEP_LAST, durability=DurabilityPolicy.VOLATILE)


class PhysicsNode(LoopNode):
    ROLE = "physics_node"
    FINISHES = True

    def __init__(self, node_name: str | None = None, **kwargs):
        super().__init__(node_name, **kwargs)
        self.scenario = Scenario.from_config(self.config)
        self.stage = PhysicsStage(self.scenario)
        self.steps = self.scenario.steps
        self.bound_tolerance = self.config.controller.bound_tolerance
        self.ready_roles: set[str] = set()
        self.running = False
        self.rate = None
        self._sent_at = None
        self.create_subscription(String, relative_name(READY), self._on_ready_msg, READY_SUB_QOS)
        self.run_end_pub = (self.create_publisher(String, relative_name(RUN_END), READY_QOS)
                            if self.stage.task else None)
        self._stop_announced = False
        self.create_subscription(WrenchStamped, relative_name(messages.EXTERNAL_WRENCH_INPUT), self._on_wrench_input,
                                 INPUT_QOS)
        self.dropped[messages.EXTERNAL_WRENCH_INPUT] = 0
        self._pending_wrenches: dict[str, object] = {}
        # the stages report a missing input after launch.timeout (checked every 0.5 s);
        # physics gives them time to do so before it fails the run
        self.fail_after = self.cfg.timeout + max(1.0, self.cfg.timeout)
        self._deadline = self.create_timer(0.25, self._check_deadline, clock=self.steady_clock)
        # progress lines and /diagnostics every launch.progress_period s of wall time; the latest
        # fatigued bounds (every launch.clock_decimation-th, best effort: off the loop's reliable path)
        # tell which bind
        self.diagnostics = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self._last_bounds = None      # raw bytes of the latest fatigued bounds, decoded when reported
        self._last_command = None
        self.create_subscription(msg_class(messages.ARRAY_TYPE), relative_name(BOUNDS_FEED),
                                 self._on_bounds, LATEST_QOS, raw=True)
        self._last_report = time.monotonic()
        # physics is the clock source: its own clock never follows /clock (use_sim_time off)
        self.set_parameters([Parameter("use_sim_time", Parameter.Type.BOOL, False)])

    # ------------------------------------------------------------------ handshake
    def _on_ready_msg(self, msg: String) -> None:
        try:
            self.ready_roles.add(json.loads(msg.data)["role"])
        except (ValueError, KeyError, TypeError):
            self.get_logger().error(f"{READY}: not a ready message: {msg.data!r}")
            return
        self._maybe_start()

    def on_ready(self) -> None:
        self._maybe_start()

    def missing_nodes(self) -> list[str]:
        return sorted(expected_nodes(self.cfg.record, self.cfg.viewer) - self.ready_roles)

    def _maybe_start(self) -> None:
        if self.running or not self.ready or self.missing_nodes():
            return
        self.running = True
        self.get_logger().info(f"graph connected after {time.monotonic() - self._started:.2f} s; "
                               f"running {self.steps} steps of {self.dt} s")
        self._t0 = time.perf_counter()
        self._last_report = time.monotonic()
        if self.steps == 0:
            self.finish()
        else:
            self.publish_state()

    def _on_bounds(self, raw: bytes) -> None:
        self._last_bounds = raw

    def progress(self) -> Progress:
        wall = time.perf_counter() - self._t0 if self.running else 0.0
        return Progress(self.stage.step_index, self.steps, self.dt, wall)

    def report(self) -> None:
        """A progress line in the log and a DiagnosticArray on /diagnostics."""
        p = self.progress()
        binding = []
        if self._last_bounds is not None and self._last_command is not None:
            try:
                bounds = messages.decode_cdr(messages.FATIGUED_MAX_TORQUE, self._last_bounds).array
                binding = binding_bounds(self._last_command, bounds, self.bound_tolerance)
            except messages.MessageError:
                pass
        self.get_logger().info(p.line() + (f"; binding: {', '.join(binding)}" if binding else ""))
        values = status_values(p, self.dropped, binding)
        level = DiagnosticStatus.WARN if int(values["messages_dropped"]) else DiagnosticStatus.OK
        who = self.get_fully_qualified_name() if self.frame_prefix else self.get_name()   # /diagnostics is global
        status = DiagnosticStatus(level=level, name=f"{who}: run", hardware_id="fatigue_dhm",
                                  message=p.line(), values=[KeyValue(key=k, value=v) for k, v in values.items()])
        msg = DiagnosticArray(status=[status])
        msg.header.stamp.sec, msg.header.stamp.nanosec = messages.sec_nsec(p.done * self.dt)
        self.diagnostics.publish(msg)

    def _check_deadline(self) -> None:
        if self.done or self.error is not None:
            return
        now = time.monotonic()
        if self.running and now - self._last_report >= self.cfg.progress_period:
            self._last_report = now
            self.report()
        if not self.running and now - self._started > self.cfg.ready_timeout:
            parts = [f"nodes not ready: {', '.join(self.missing_nodes()) or 'none'}"]
            if self.unmatched():
                parts.append(f"own topics unmatched: {', '.join(self.unmatched())}")
            self.fail(StageError(f"graph not connected after {self.cfg.ready_timeout:.0f} s ({'; '.join(parts)})"))
        elif self.running and self._sent_at is not None and now - self._sent_at > self.fail_after:
            unacked = self.unacknowledged()
            delivery = (f"its state not acknowledged by every reader on {', '.join(unacked)}" if unacked
                        else "its state acknowledged by every reader")
            self.fail(StageError(f"no {messages.TORQUE_COMMAND} for step {self.stage.step_index} after "
                                 f"{self.fail_after:.1f} s ({delivery}; the waiting stages above name their "
                                 f"missing input)"))

    def idle_since(self) -> float | None:
        """The command of the step is due from the publication of its state."""
        return self._sent_at if self.running else None

    # ------------------------------------------------------------------ input wrench
    def _on_wrench_input(self, msg: WrenchStamped) -> None:
        try:
            frame, wrench = messages.decode_wrench_input(msg, self.stage.external_bodies)
        except messages.MessageError as exc:
            self.dropped[messages.EXTERNAL_WRENCH_INPUT] += 1
            self.get_logger().error(f"dropped invalid message: {exc}")
            return
        self._pending_wrenches[frame] = wrench
        if not self.running:            # before step 0: part of the first state
            self._apply_pending_wrenches()

    def _apply_pending_wrenches(self) -> None:
        for frame, wrench in self._pending_wrenches.items():
            self.stage.set_input_wrench(frame, wrench)
            self.get_logger().info(f"{messages.EXTERNAL_WRENCH_INPUT}: {wrench.tolist()} on '{frame}' from "
                                   f"step {self.stage.step_index} (t = {self.stage.time:.2f} s)")
        self._pending_wrenches.clear()

    # ------------------------------------------------------------------ loop
    def publish_state(self) -> None:
        k = self.stage.step_index
        t = k * self.dt
        s = self.stage.state()
        self._sent_at = time.monotonic()
        state = {
            messages.JOINT_STATES: messages.cdr_joint_state(t, s["q"], s["qd"], s["effort"]),
            messages.BASE_STATE: messages.cdr_array(messages.BASE_STATE, t, k, s["base"]),
            messages.CONTACT_WRENCHES: messages.cdr_array(messages.CONTACT_WRENCHES, t, k, s["contact_wrenches"]),
            messages.EXTERNAL_WRENCH: messages.cdr_array(messages.EXTERNAL_WRENCH, t, k, s["external_wrench"]),
        }
        self.publish_all({
            **({STATE_BUNDLE: pack_bundle(state)} if STATE_BUNDLE in self.pubs else {}),
            **({messages.CLOCK: messages.cdr_clock(t)} if k % self.cfg.clock_decimation == 0 else {}),
            **state,
            **({messages.TASK_STATE: messages.cdr_array(messages.TASK_STATE, t, k, s["task_state"])}
               if "task_state" in s else {}),
        }, k)
        if self.stage.stop_reason is not None:
            self._end_run_after(k)     # the task's stop criterion holds at this state
        self.stage.prepare()   # while the command of step k is on its way

    def _end_run_after(self, k: int) -> None:
        """The task's stop criterion holds at step ``k``: the run ends after its command."""
        if self.run_end_pub is None or self._stop_announced:
            return
        self._stop_announced = True
        self.get_logger().info(f"task stopped at t = {k * self.dt:.2f} s: {self.stage.stop_reason}")
        self.run_end_pub.publish(String(data=json.dumps({"steps": k + 1, "reason": self.stage.stop_reason})))
        self.steps = k + 1

    def on_step(self, k: int, inputs: dict) -> dict:
        if k != self.stage.step_index:
            raise StageError(f"torque command of step {k} while at step {self.stage.step_index}")
        if messages.EXERTION in inputs:        # task.stop.criterion exertion: the proxy of step k
            if self.stage.note_exertion(k, inputs[messages.EXERTION].array) is not None:
                self._end_run_after(k)
        self._last_command = inputs[messages.TORQUE_COMMAND].effort
        self.stage.apply(self._last_command)
        self._apply_pending_wrenches()      # from the state published next
        if self.stage.step_index >= self.steps:
            wall = time.perf_counter() - self._t0
            self.rate = self.steps / max(wall, 1e-9)
            self.report()     # the last progress line and /diagnostics: the run at 100 %
            self.get_logger().info(f"done: {self.steps} steps in {wall:.2f} s ({self.rate:.1f} steps/s, "
                                   f"{self.rate * self.dt:.2f}x real time)")
            self._sent_at = None
            self.finish()
        else:
            self.publish_state()
        return {}


def main(args=None) -> int:
    return main_for(PhysicsNode, args)


if __name__ == "__main__":
    sys.exit(main())
