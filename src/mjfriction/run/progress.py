"""Feedback on long work: a bar on a terminal, plain lines elsewhere.

:class:`Progress` is what ``mjfriction run``, ``sweep`` and ``identify`` show while they work. On a terminal
(``stream.isatty()``) it is a tqdm bar redrawn in place (done/total, rate, elapsed, ETA, and a caller's
postfix); written to a pipe or a file it is one plain line per tenth of the work (and at the end), never a
carriage return, so a CI log or ``| tee`` reads as text. ``fmt`` turns a count into words for both forms
(a run counts control periods and shows simulated seconds).
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from typing import TextIO

__all__ = ["Progress"]

LINES = 10
"""Plain lines a job prints when its output is not a terminal (one per tenth of the work)."""


class Progress:
    """Progress of ``total`` units of work named ``desc`` on ``stream`` (default stderr).

    ``unit`` names a unit for the bar (``step``, ``run``, ``eval``); ``scale`` converts a count into the
    quantity shown (e.g. a control period into simulated seconds, with ``unit="s"``); ``initial`` is work
    already done (a resumed sweep). Use :meth:`update` or :meth:`set`, and :meth:`close` (or ``with``).
    """

    def __init__(self, total: int, desc: str, unit: str = "it", *, scale: float = 1.0, initial: int = 0,
                 stream: TextIO | None = None, clock: Callable[[], float] = time.monotonic):
        self.total, self.desc, self.unit, self.scale = max(int(total), 0), desc, unit, scale
        self.stream = stream if stream is not None else sys.stderr
        self.n = int(initial)
        self._clock = clock
        self._t0 = clock()
        self._postfix = ""
        self._next_line = 1
        self._bar = None
        try:
            tty = self.stream.isatty()
        except (AttributeError, ValueError):
            tty = False
        if tty:
            import os

            from tqdm import tqdm

            try:
                cols = os.get_terminal_size(self.stream.fileno()).columns
            except (AttributeError, OSError, ValueError):
                cols = 0
            size = {"dynamic_ncols": True} if cols > 0 else {"ncols": 100, "nrows": 24}  # a terminal of no size
            self._bar = tqdm(total=self.total * scale, initial=self.n * scale, unit=unit, desc=desc,
                             file=self.stream, mininterval=0.25, smoothing=0.1, leave=False, **size,
                             bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.4g}/{total:.4g} {unit} "
                                        "[{elapsed}<{remaining}, {rate_fmt}{postfix}]")
        else:
            self._next_line = int(self.n * LINES / self.total) + 1 if self.total else LINES + 1

    def set(self, n: int, postfix: str | None = None) -> None:
        """The work done is ``n`` units (``postfix``: a short status shown after the rate)."""
        if postfix is not None:
            self._postfix = postfix
        self.n = min(int(n), self.total) if self.total else int(n)
        if self._bar is not None:
            self._bar.n = self.n * self.scale
            if postfix is not None:
                self._bar.set_postfix_str(postfix, refresh=False)
            self._bar.refresh()
            return
        if self.total and self.n * LINES >= self._next_line * self.total and self._next_line <= LINES:
            self._line()  # once, however many tenths this step crossed (6 runs cross 1.67 tenths each)
            while self._next_line <= LINES and self.n * LINES >= self._next_line * self.total:
                self._next_line += 1

    def update(self, k: int = 1, postfix: str | None = None) -> None:
        """Advance the count by ``k`` and show ``postfix`` beside it."""
        self.set(self.n + k, postfix)

    def _line(self) -> None:
        elapsed = self._clock() - self._t0
        frac = self.n / self.total
        eta = elapsed * (1 - frac) / frac if frac > 0 else float("nan")
        done, total = self.n * self.scale, self.total * self.scale
        post = f", {self._postfix}" if self._postfix else ""
        print(f"{self.desc}: {frac:4.0%} ({done:.4g} of {total:.4g} {self.unit}, {elapsed:.1f} s elapsed, "
              f"ETA {eta:.0f} s{post})", file=self.stream, flush=True)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
