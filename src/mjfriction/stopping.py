"""SIGTERM as an exception, so that a run or a sweep can stop cleanly and keep its log."""

from __future__ import annotations

import contextlib
import signal
import threading

__all__ = ["Terminated", "sigterm_raises"]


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
