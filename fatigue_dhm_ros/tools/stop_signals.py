"""SIGINT, SIGTERM and SIGHUP as one clean stop of a long command (``fatigue-dhm study``).

Inside :func:`stop_on_signals` each of the three raises :class:`Stopped` in the main thread (a
KeyboardInterrupt, so the code that already stops cleanly on Ctrl-C does the same for all
three); the command exits with ``128 + signal number`` (130, 143, 129), as a shell reports a
process killed by it. The handlers are installed explicitly, SIGINT included:

- ``ray.init`` installs its own SIGTERM handler (``sys.exit``), and Ray's C++ core worker a
  failure-signal handler that printed a stack dump and aborted (exit 134) with no summary;
- a job started with ``&`` from a non-interactive shell starts with SIGINT ignored (POSIX), so
  ``kill -INT`` of a backgrounded study did nothing; Python installs its handler only where
  SIGINT is not ignored at start.

Ray's ``ray.wait`` turns any exception of a signal handler into a plain KeyboardInterrupt (its
C++ loop polls ``PyErr_CheckSignals`` and re-raises "interrupted"), so the context also records
the signal: ``stop.stopped(exc)`` gives the :class:`Stopped` of a caught interrupt. A second
signal during the cleanup ends the process at once (the same exit code). ``stop.armed = False``
ends the raising (the cleanup has begun): a first signal after it is only recorded.

:func:`sigterm_as_exit` is the recording commands' (``simulate``): SIGTERM raises
SystemExit(143) and SIGINT KeyboardInterrupt, each deferred until the bag call in progress
returns (the :class:`SignalDeferral` it yields is the writer's ``guard``, core/bagio/bag.py).
"""

from __future__ import annotations

import os
import signal
import threading
from contextlib import contextmanager

SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


class Stopped(KeyboardInterrupt):
    """A stop signal arrived; ``signum`` says which, ``exit_code`` is ``128 + signum``."""

    def __init__(self, signum: int):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum

    @property
    def exit_code(self) -> int:
        return 128 + self.signum


class StopState:
    """The first stop signal of a :func:`stop_on_signals` block (None: none yet)."""

    def __init__(self):
        self.signum: int | None = None
        self.armed = True          # raise Stopped on the first signal (else only record it)

    def stopped(self, exc: KeyboardInterrupt) -> KeyboardInterrupt:
        """``exc`` as the :class:`Stopped` of the signal that caused it (``exc`` itself if none did)."""
        return Stopped(self.signum) if self.signum is not None and not isinstance(exc, Stopped) else exc


@contextmanager
def stop_on_signals():
    """Raise :class:`Stopped` on the first stop signal; the next one exits at once. Yields the
    :class:`StopState`."""
    state = StopState()

    def handler(signum, frame):
        if state.signum is not None:
            os._exit(128 + state.signum)   # the user insists: no more cleanup
        state.signum = signum
        if state.armed:
            raise Stopped(signum)

    old = {s: signal.signal(s, handler) for s in SIGNALS}
    try:
        yield state
    finally:
        for s, h in old.items():
            signal.signal(s, h)


class SignalDeferral(threading.local):
    """A bag writer's guard (core/bagio/bag.py ``WriteGuard``): per thread, the depth of the bag calls
    in progress and the exception a signal raised meanwhile, delivered when the outermost ends."""

    depth = 0
    pending: BaseException | None = None

    def enter(self) -> None:
        self.depth += 1

    def leave(self) -> None:
        self.depth -= 1
        if self.depth == 0 and self.pending is not None:
            exc, self.pending = self.pending, None
            raise exc

    def raise_or_defer(self, exc: BaseException) -> None:
        """Signal-handler body (the main thread): raise now, or after the current bag call."""
        if self.depth > 0:
            self.pending = self.pending or exc
        else:
            raise exc


@contextmanager
def sigterm_as_exit(code: int = 143):
    """While active (main thread only), SIGTERM raises SystemExit(code) and SIGINT
    KeyboardInterrupt, so ``with`` blocks close, each after the bag call in progress. Yields the
    :class:`SignalDeferral` to pass as the writers' ``guard``."""
    guard = SignalDeferral()
    if threading.current_thread() is not threading.main_thread():
        yield guard
        return

    def _term(signum, frame):
        guard.raise_or_defer(SystemExit(code))

    def _int(signum, frame):
        guard.raise_or_defer(KeyboardInterrupt())

    old = {signal.SIGTERM: signal.signal(signal.SIGTERM, _term),
           signal.SIGINT: signal.signal(signal.SIGINT, _int)}
    try:
        yield guard
    finally:
        for sig, handler in old.items():
            signal.signal(sig, handler)
