"""``mjfriction replay``: a recorded run in Rerun (the viewer, a file, a web viewer, a running viewer)."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from .. import registry
from ..errors import ConfigError


def configure_replay(p: argparse.ArgumentParser) -> None:
    """The arguments of ``mjfriction replay``."""
    p.add_argument("run", help="run folder or .mcap file")
    way = p.add_mutually_exclusive_group()
    way.add_argument("--save", help="write this .rrd instead of opening the viewer")
    way.add_argument("--serve-web", action="store_true",
                     help="serve a web viewer on this machine (headless ones too) until Ctrl-C")
    way.add_argument("--connect", nargs="?", const="", metavar="URL",
                     help="send the run to a viewer already running (default rerun+http://127.0.0.1:9876/proxy)")
    p.add_argument("--web-port", type=int, default=9090, help="port of --serve-web's viewer (default 9090)")
    p.add_argument("--grpc-port", type=int, default=9876,
                   help="port of --serve-web's recording server, which the viewer's page reads (default 9876)")


@registry.commands.register(name="replay", help="open a recorded run in Rerun",
                  description=("Replay a run from its MCAP alone: open the Rerun viewer, write a .rrd (--save), "
                               "serve a web viewer (--serve-web) or send it to a running viewer (--connect)."),
                  configure=configure_replay)
def cmd_replay(args) -> int:
    """Replay a run's MCAP in Rerun: the viewer, a .rrd, a web viewer or a viewer elsewhere."""
    from ..sinks.mcap_sink import read_mcap
    from ..sinks.rerun_sink import write_rerun

    path = Path(args.run)
    if path.is_dir():
        path = path / "run.mcap"
    if not path.is_file():
        raise ConfigError("RUN", "a run folder holding run.mcap, or an .mcap file", file=str(path))
    try:
        data = read_mcap(path)
    except Exception as e:  # noqa: BLE001 - any malformed record: the file is not an mjfriction log
        raise ConfigError("RUN", f"an MCAP file with mjfriction messages ({type(e).__name__}: {e})",
                          file=str(path)) from None
    if not data.signals:
        raise ConfigError("RUN", "an MCAP file with mjfriction messages", file=str(path))
    if args.save:
        save = Path(args.save)
        if save.is_dir() or not save.parent.is_dir() or not os.access(save.parent, os.W_OK):
            raise ConfigError("--save", "a new .rrd file in an existing, writable folder", got=args.save, has_got=True)
        write_rerun(data, args.save)
        print(f"wrote {args.save}")
    elif args.serve_web:
        for key, port in (("--web-port", args.web_port), ("--grpc-port", args.grpc_port)):
            if not 1 <= port <= 65535:
                raise ConfigError(key, "a TCP port from 1 to 65535", got=str(port), has_got=True)
        return _serve_web(data, args.web_port, args.grpc_port)
    elif args.connect is not None:
        url = args.connect or "rerun+http://127.0.0.1:9876/proxy"
        _check_listening(url)
        write_rerun(data, connect=url)
        print(f"sent {path} to the Rerun viewer at {url}")
    else:
        if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
            raise ConfigError("replay", "a display for the Rerun viewer; on a headless machine use --save FILE.rrd, "
                              "--serve-web (a web viewer on this machine) or --connect URL (a viewer elsewhere)",
                              file=str(path))
        import shutil

        if shutil.which("rerun", path=f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}") is None:
            raise ConfigError("replay", "the rerun viewer executable (installed with rerun-sdk); or use --save",
                              file=str(path))
        write_rerun(data, spawn=True)
    return 0


def _check_listening(url: str) -> None:
    """A one-line error, not a gRPC timeout, when nothing listens at ``url``."""
    import socket
    from urllib.parse import urlparse

    u = urlparse(url.replace("rerun+http", "http", 1).replace("rerun+https", "https", 1))
    if not u.hostname:
        raise ConfigError("--connect", "a viewer address such as rerun+http://127.0.0.1:9876/proxy", got=url,
                          has_got=True)
    try:
        socket.create_connection((u.hostname, u.port or 9876), timeout=2.0).close()
    except OSError as e:
        raise ConfigError("--connect", f"a running Rerun viewer (start one with `rerun`; {e.strerror or e})",
                          got=url, has_got=True) from None


def _serve_web(data, port: int, grpc_port: int = 9876) -> int:
    """Serve the run to a web viewer until Ctrl-C or SIGTERM (exit 0)."""
    import signal
    import threading

    from ..sinks.rerun_sink import serve_web

    done = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: done.set())
    try:
        rec, url = serve_web(data, web_port=port, grpc_port=grpc_port)
    except Exception as e:  # noqa: BLE001 - a port in use, a missing web viewer build: one line
        raise ConfigError("--serve-web", f"a free port for the web viewer ({type(e).__name__}: {e})",
                          got=str(port), has_got=True) from None
    print(f"serving the run at {url} (Ctrl-C to stop)", flush=True)
    done.wait()  # the recording held: its gRPC server serves the page until here
    del rec
    return 0
