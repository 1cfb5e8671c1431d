"""A live view of a run for the Foxglove app: ``mjfriction run NAME --live [--port N] [--realtime]``.

Foxglove's own WebSocket server (``foxglove-sdk``'s ``start_server``; the Foxglove WebSocket protocol,
subprotocol ``foxglove.sdk.v1``) on 127.0.0.1, Foxglove's usual port 8765 by default (``port=0``: a free
one, :attr:`LiveView.port` says which). It shares its SDK context with the run's MCAP writer
(:class:`~mjfriction.sinks.mcap_sink.McapSink`), so it serves the same channels (schemas, units) and the
same messages as the file, as the run logs them. The run does not wait for a client: one that connects
late sees the channels and the messages from then on.

With ``realtime`` the run is paced to the wall clock: a block of samples is logged no earlier than its
last sample's simulated time after the first block, so a person can watch it; without, it runs as fast as
it can. While live, samples reach the server every :data:`LIVE_PERIOD` of simulated time (the file's chunks
still close every ``outputs.flush_every`` samples).
"""

from __future__ import annotations

import time

__all__ = ["LiveView", "DEFAULT_PORT", "LIVE_PERIOD", "live_batch"]

DEFAULT_PORT = 8765
"""Foxglove's usual WebSocket port."""

LIVE_PERIOD = 0.05
"""s of simulated time between hand-overs to the live view (assumed: 20 updates a second at real time)."""


def live_batch(flush_every: int, log_period: float) -> int:
    """Samples per hand-over while live: about :data:`LIVE_PERIOD` of log, the largest divisor of
    ``flush_every`` not above it (chunks then still end exactly every ``flush_every`` samples)."""
    want = max(1, int(LIVE_PERIOD / log_period))
    return max(d for d in range(1, min(want, flush_every) + 1) if flush_every % d == 0)


class LiveView:
    """Foxglove's WebSocket server for one run (module docstring). Use as a context manager, or
    :meth:`close` it."""

    def __init__(self, port: int = DEFAULT_PORT, host: str = "127.0.0.1", realtime: bool = False,
                 server_listener=None):
        import foxglove

        self.context = foxglove.Context()
        self.server = foxglove.start_server(name="mjfriction", host=host, port=port, context=self.context,
                                            server_listener=server_listener)
        self.host, self.realtime = host, realtime
        self._t0: float | None = None  # wall time of the first block, less its simulated time

    @property
    def port(self) -> int:
        """The port the server took (the one asked, or a free one for 0)."""
        return int(self.server.port)

    @property
    def url(self) -> str:
        return f"ws://{self.host}:{self.port}"

    def pace(self, t_sim: float) -> None:
        """With ``realtime``, wait until the wall clock reaches simulated time ``t_sim`` (s) of the run."""
        if not self.realtime:
            return
        now = time.monotonic()
        if self._t0 is None:
            self._t0 = now - t_sim
            return
        wait = self._t0 + t_sim - now
        if wait > 0:
            time.sleep(wait)

    def close(self) -> None:
        self.server.stop()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
