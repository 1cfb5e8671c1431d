"""Signals as a clean stop: an exception for the sweep driver, a flag for a run.

* :func:`sigterm_raises` turns SIGTERM into :class:`Terminated` (the sweep driver, which stops between
  whole runs).
* :class:`StopFlag` turns SIGINT and SIGTERM into a flag that the sampled-data loop reads between two
  control periods, so a signal never lands inside the MCAP writer or the post-processing: the run
  ends at the next sample boundary, writes its footer, summary and files, and reports which signal
  stopped it. A second signal during that orderly stop only sets the flag again (deferred).
"""

from __future__ import annotations

import contextlib
import signal
import threading

__all__ = ["Terminated", "sigterm_raises", "StopFlag"]


class Terminated(Exception):
    """Raised in the main thread when SIGTERM arrives inside :func:`sigterm_raises`."""


@contextlib.contextmanager
def sigterm_raises(enabled: bool = True):
    """Turn SIGTERM into :class:`Terminated` for the duration of the block (main thread only)."""
    if not enabled or threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum, frame):
        raise Terminated()

    old = signal.signal(signal.SIGTERM, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old)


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

    def __enter__(self) -> "StopFlag":
        if self.enabled:
            for s in (signal.SIGINT, signal.SIGTERM):
                self._old[s] = signal.signal(s, self._handler)
        return self

    def __exit__(self, *exc) -> None:
        for s, old in self._old.items():
            signal.signal(s, old)
        self._old.clear()
