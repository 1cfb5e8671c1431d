"""Signals as a clean stop: a flag, never an exception thrown into a writer.

:class:`StopFlag` turns SIGINT and SIGTERM into a flag. The sampled-data loop reads it between two
control periods, so a signal never lands inside the MCAP writer or the post-processing: the run ends
at the next sample boundary, writes its footer, summary and files, and reports which signal stopped
it. The sweep driver's executors read it while they wait for results, so a sweep stops between two
rows of ``results.csv`` and still writes the summary of what it recorded. A second signal during that
orderly stop only sets the flag again (deferred).
"""

from __future__ import annotations

import contextlib
import signal
import threading

__all__ = ["StopFlag", "Interrupted", "signals_raise"]


class Interrupted(KeyboardInterrupt):
    """A signal outside a run's or a sweep's loop (start-up, argument parsing): ``signal_name`` says which."""

    def __init__(self, signal_name: str):
        super().__init__(signal_name)
        self.signal_name = signal_name


RETRY_S = 0.01
"""How long a signal that landed inside an import waits before it is delivered again (s)."""


def _in_import(frame) -> bool:
    """Whether ``frame`` runs inside Python's import system (a module's top level, or its lock's callbacks)."""
    while frame is not None:
        if frame.f_code.co_filename.startswith("<frozen importlib"):
            return True
        frame = frame.f_back
    return False


@contextlib.contextmanager
def signals_raise():
    """SIGINT and SIGTERM raise :class:`Interrupted` (a KeyboardInterrupt) for the block: a command's start-up,
    before a :class:`StopFlag` takes over, ends with one line instead of a silent death.

    A signal that lands inside an import is delivered again once the import is done (every :data:`RETRY_S`):
    raised there, the exception may land in the import lock's weakref callback, where Python prints it as
    ignored and drops it (the Ctrl-C lost, the command going on), or leave a module half imported."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum, frame):
        if _in_import(frame):
            threading.Timer(RETRY_S, signal.raise_signal, (signum,)).start()
            return
        raise Interrupted(signal.Signals(signum).name)

    old = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)


class StopFlag:
    """Within ``with StopFlag(enabled):`` SIGINT and SIGTERM set :attr:`signal_name` instead of raising.

    Outside the main thread, or with ``enabled`` false, nothing is installed (the flag stays unset).
    """

    def __init__(self, enabled: bool = True):
        self.enabled = enabled and threading.current_thread() is threading.main_thread()
        self.signal_name: str | None = None
        self._old: dict = {}

    def __bool__(self) -> bool:
        return self.signal_name is not None

    def _handler(self, signum, frame):
        if self.signal_name is None:
            self.signal_name = signal.Signals(signum).name

    def __enter__(self) -> StopFlag:
        if self.enabled:
            for s in (signal.SIGINT, signal.SIGTERM):
                self._old[s] = signal.signal(s, self._handler)
        return self

    def __exit__(self, *exc) -> None:
        for s, old in self._old.items():
            signal.signal(s, old)
        self._old.clear()
