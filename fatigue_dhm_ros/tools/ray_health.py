"""Whether the Ray system processes this driver started (``ray.init`` of a local Ray: GCS,
raylet, log monitor...) are still alive, for ``fatigue-dhm study``.

A system process that dies (the OOM killer, a SIGKILL, a crash) leaves the driver waiting for
results that never come; Ray notices only after its heartbeat timeouts (minutes on a loaded
machine here: a killed raylet gave 220 s of waiting and 48 lines of Ray's state dump). The driver
polls its own child processes instead, each second, and stops with one line; the dump itself
(the raylet's last log lines, which Ray's error listener prints on the driver's stdout once per
agent that saw the raylet go) is dropped by :func:`mute_raylet_death_dump`, the one line names
the log directory instead.

Ray has no public API for this: ``ray._private.worker._global_node.dead_processes()`` is the
check Ray's own tests use (it leaves out processes Ray killed on purpose). A driver that joined a
cluster (``--address``) holds no such processes; there only Ray's own errors tell.
"""

from __future__ import annotations

import os
import re
import signal
import threading
from contextlib import contextmanager

from ..errors import RunError


class RayDiedError(RunError):
    """A Ray system process died under the study: exit code 1."""


RAYLET_DEATH_DUMP = "Raylet is terminated"
"""How the message of ray/_private/process_watcher.py (report_raylet_error_logs) starts."""


def dead_ray_process() -> str | None:
    """"Ray's raylet process died (killed by SIGKILL; its logs: DIR)" for the first dead system
    process of the local Ray, else None."""
    try:
        from ray._private import worker
        node = worker._global_node
        dead = node.dead_processes() if node is not None else []
        logs = node.get_logs_dir_path() if dead else ""
    except Exception:  # noqa: BLE001 - a Ray without this internal API: rely on Ray's own errors
        return None
    if not dead:
        return None
    kind, process = dead[0]
    code = process.returncode
    try:
        how = f"killed by {signal.Signals(-code).name}" if code is not None and code < 0 else f"exit code {code}"
    except ValueError:
        how = f"exit code {code}"
    return f"Ray's {kind} process died ({how}; its logs: {logs})"


def check_ray_alive() -> None:
    """RayDiedError naming the first dead system process of the local Ray, if one died."""
    dead = dead_ray_process()
    if dead:
        raise RayDiedError(dead)


def mute_raylet_death_dump() -> None:
    """Drop the raylet-death dump from what Ray's driver prints (module doc); every other message
    of Ray is printed as before. Idempotent."""
    from ray._private import worker

    show = worker.print_to_stdstream
    if getattr(show, "mutes_raylet_death", False):
        return

    def filtered(data, ignore_prefix):
        if data.get("pid") == "raylet" and any(str(line).startswith(RAYLET_DEATH_DUMP)
                                               for line in data.get("lines", ())):
            return
        show(data, ignore_prefix)

    filtered.mutes_raylet_death = True
    worker.print_to_stdstream = filtered      # looked up by name at each call of the error listener


RAY_CORE_LOG_LINE = re.compile(rb"^\[\d{4}-\d\d-\d\d \d\d:\d\d:\d\d,\d+ [DIWEF] \d+ \d+\] ")
"""How a line of Ray's C++ logging starts on the driver's stderr, e.g.
``[2026-12-22 10:13:51,752 E 3574 3723] task_manager.cc:1562: Failed to push error to driver``."""


class HeldRayLogLines:
    """What :func:`hold_ray_core_log_lines` held back; ``discard`` drops it (a dead Ray: the study's
    one line names the log directory, where Ray's processes wrote the same)."""

    def __init__(self):
        self.lines: list[bytes] = []
        self.discard = False


@contextmanager
def hold_ray_core_log_lines():
    """Route the process's stderr (file descriptor 2) through a filter while Ray runs: Ray's C++
    log lines (the driver's core worker writes them straight to fd 2, bypassing Python, e.g. its
    'Failed to push error to driver' when the raylet dies) are held back and written at the end,
    unless ``held.discard`` was set; every other line passes at once. Hand-written: Ray has no
    switch for the driver's own C++ log level that leaves its processes' log files as they are."""
    held = HeldRayLogLines()
    read_end, write_end = os.pipe()
    original = os.dup(2)
    os.dup2(write_end, 2)
    os.close(write_end)

    def pump():
        with os.fdopen(read_end, "rb", buffering=0) as source:
            pending = b""
            while chunk := source.read(65536):
                *parts, pending = re.split(rb"(?<=[\n\r])", pending + chunk)   # ends kept: tqdm's \r too
                for part in parts:
                    if RAY_CORE_LOG_LINE.match(part):
                        held.lines.append(part)
                    else:
                        os.write(original, part)
                if pending and not pending.startswith(b"["):    # no Ray log line: pass it at once
                    os.write(original, pending)
                    pending = b""
            if pending:
                os.write(original, pending)

    thread = threading.Thread(target=pump, name="ray-stderr-filter", daemon=True)
    thread.start()
    try:
        yield held
    finally:
        import sys

        sys.stderr.flush()
        os.dup2(original, 2)      # the filter keeps what Ray's children still write to the pipe
        thread.join(timeout=0.5)
        if not held.discard:
            for line in list(held.lines):
                os.write(2, line)


def quiet_ray_shutdown(ray) -> None:
    """Shut a broken Ray down without its screens of text: its loggers (the error listener
    prints the dead process's last log lines) are silenced first."""
    import logging

    logging.getLogger("ray").setLevel(logging.CRITICAL + 1)
    try:
        ray.shutdown()
    except Exception:  # noqa: BLE001 - whatever the dead processes make shutdown raise
        pass
