"""Command-line interface: ``mjfriction run | sweep | init | list | replay | schema`` and the papers' subcommands.

The paper packages add their own subcommands through :mod:`mjfriction.registry`.

Exit status: 0 on success, 2 on bad input (the message names the file, the
key and what was expected), 1 on a failed run (diverged or interrupted; its
log is kept and the message says where).
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
import time
import tomllib
from pathlib import Path

from .errors import ConfigError

__all__ = ["main"]


def _err(msg: str) -> None:
    print(f"mjfriction: error: {msg}", file=sys.stderr)


def run_warnings(r) -> list[str]:
    """What a finished run's line adds: commands that sat at their actuator's range too often, coordinates
    that chatter."""
    s, limit = r.summary, r.scenario.analysis.saturation_warn
    out = [f"command '{k.split('.', 1)[1]}' at its actuator's ctrlrange in {v:.1%} of the logged control periods "
           f"(above analysis.saturation_warn = {limit:.1%}); the log has it as asked (/command) and as applied "
           "(/command/applied)" for k, v in s.items() if k.startswith("saturation_fraction.") and v > limit]
    for k, v in s.items():
        if k.split(".", 1)[0] == "chatter" and v is True:
            who = f"coordinate {k.split('.', 1)[1]}" if "." in k else "the coordinate"
            rate = s.get(k.replace("chatter", "command_sign_changes_per_s_tail"), 0.0)
            out.append(f"{who} chatters over the tail window: its command changes sign {rate:.4g} times per second "
                       "(summary.json chatter; analysis.chatter_fraction and chatter_ratio)")
    return out


def _path_words(summary: dict) -> str:
    """Which path computed the run's friction, in the run's line."""
    path = summary.get("friction_path", "none")
    if path == "engine":
        return "on the engine plugin"
    if path == "python":
        return f"on MuJoCo's Python callbacks ({summary.get('friction_path_reason', '')}; slower per step)"
    return "none"


def _cmd_run(args) -> int:
    from .sinks.file_worker import FileWorker

    # first: it imports Rerun and Matplotlib while this process loads and runs
    worker = None if args.no_worker else FileWorker.start()
    try:
        return _cmd_run_with(args, worker)
    finally:
        if worker is not None:
            worker.close()
            if worker.failure:  # the files are whole: this process wrote them
                print(f"mjfriction: note: {worker.failure}; this process wrote the files", file=sys.stderr)


def _cmd_run_with(args, worker) -> int:
    from .paths import OutputFolder
    from .run.scenario import load_scenario

    # a file, or the name of a shipped scenario (`mjfriction run NAME` from any folder); validate all, and
    # check all their folders, before the first run
    plugins = _plugins(args.plugin)
    scenarios = [load_scenario(p, args.set, plugins=plugins) for p in args.scenario]
    outs = [OutputFolder.of(Path(args.out) / sc.info.name if args.out and len(scenarios) > 1
                            else Path(args.out) if args.out else Path("runs") / sc.info.name) for sc in scenarios]
    live = stack = None
    if args.live:
        stack = contextlib.ExitStack()
        live = stack.enter_context(_live_view(args.port, args.realtime))
        paced = ", paced to the wall clock" if args.realtime else ""
        print(f"live view: {live.url} (Foxglove: Open connection, Foxglove WebSocket){paced}", flush=True)
    elif args.realtime:
        raise ConfigError("--realtime", "--live too (it paces the live view to the wall clock)")
    try:
        return _run_all(args, scenarios, outs, live, worker)
    finally:
        if stack is not None:
            stack.close()


def _live_view(port: int, realtime: bool):
    """The live view (sinks/live.py), or one line: the SDK missing, the port taken."""
    try:
        from .sinks.live import LiveView
    except ImportError:
        raise ConfigError("--live", "foxglove-sdk installed (pip install foxglove-sdk)") from None
    if not 0 <= port <= 65535:
        raise ConfigError("--port", "a TCP port, 0-65535 (0: a free one)", got=port, has_got=True)
    try:
        return LiveView(port=port, realtime=realtime)
    except Exception as e:  # noqa: BLE001 - the SDK's own error for a port in use or not allowed
        raise ConfigError("--port", f"a free port on 127.0.0.1 ({e}; --port 0 takes a free one)", got=port,
                          has_got=True) from None


def _run_all(args, scenarios, outs, live, worker=None) -> int:
    from . import _STARTED
    from .run.runner import run_study

    failed = 0
    started = _STARTED  # the first scenario's time counts from the import: what the user waited for
    for sc, out in zip(scenarios, outs, strict=True):
        results = run_study(sc, out_dir=out, progress=not args.no_progress, live=live, file_worker=worker)
        total = time.perf_counter() - started
        started = time.perf_counter()
        for r in results:
            where = r.files.get("mcap") or r.out_dir
            if r.ok:  # wall_time_s counts the simulation loop; the rest is the imports, the model and the files
                print(f"{r.scenario.info.name}: ok, {r.summary['simulated_s']:.6g} s simulated in "
                      f"{r.summary['wall_time_s']:.3g} s of simulation loop ({total:.3g} s in all, with the "
                      f"imports, the set-up and the files{' of the whole study' if len(results) > 1 else ''}); "
                      f"friction {_path_words(r.summary)}; logs in {r.out_dir}")
                for line in run_warnings(r):
                    print(f"{r.scenario.info.name}: warning: {line}", file=sys.stderr)
            else:
                failed += 1
                print(f"{r.scenario.info.name}: {r.status}: {r.message}; log kept in {where}", file=sys.stderr)
        if any(r.stopped_by or r.status == "interrupted" for r in results):  # the first signal stops the command
            if not failed:
                print("mjfriction: stopped by a signal after a complete run; nothing further started", file=sys.stderr)
                failed = 1
            break
    return 1 if failed else 0


def _plugins(files: list[str]) -> list[str]:
    """The ``--plugin`` files, imported here first (a bad one: one line naming it), for the scenarios to record."""
    from .registry import load_plugin_file

    for f in files:
        load_plugin_file(f, key="--plugin", file="command line")
    return files


def _cmd_sweep(args) -> int:
    from .paths import resolve_file
    from .sweep import load_sweep, run_sweep

    sw = load_sweep(resolve_file(args.sweep), args.set, plugins=_plugins(args.plugin), axes_override=args.axis,
                    limit=args.limit)
    res = run_sweep(sw, executor=args.executor, workers=args.workers, address=args.address, out_dir=args.out,
                    progress=not args.no_progress)
    counts: dict[str, int] = {}
    for r in res.rows:
        counts[r["status"]] = counts.get(r["status"], 0) + 1
    tally = ", ".join(f"{n} {k}" for k, n in sorted(counts.items()))
    where = f"results in {res.files['results']}" if "results" in res.files else "nothing written"
    print(f"{sw.name}: {len(res.rows)} of {len(sw.tasks)} runs recorded ({tally}); this call ran {res.ran} "
          f"in {res.wall_s:.3g} s, {res.skipped} were already done; {where}")
    for r in res.failed[:5]:
        print(f"  run {r['index']} {r['status']}: {r['message']}", file=sys.stderr)
    if len(res.failed) > 5:
        print(f"  ... {len(res.failed) - 5} more failed runs (see the status column)", file=sys.stderr)
    if res.status != "complete":
        by = f" by {res.stopped_by}" if res.stopped_by else ""
        print(f"{sw.name}: interrupted{by}; run the same command again to resume", file=sys.stderr)
        return 1
    return 0


def _group_of(name: str) -> str:
    """The group of a shipped file: its name's prefix before the first ``_`` when that is a letter and digits
    (the shipped files' convention, one prefix per source), upper-cased; ``other`` for the rest."""
    head = name.split("_", 1)[0]
    return head.upper() if "_" in name and len(head) > 1 and head[0].isalpha() and head[1:].isdigit() else "other"


def _cmd_list(args) -> int:
    from .paths import scenarios_dir

    folder = Path(args.dir) if args.dir else scenarios_dir()
    if not folder.is_dir():
        raise ConfigError("--dir", "an existing folder of scenario and sweep files", got=str(folder), has_got=True)
    print("Scenarios (mjfriction run NAME):", flush=True)  # before the files are read: a reader sees it at once
    groups: dict[str, dict[str, list[str]]] = {"Scenarios": {}, "Sweeps": {}}
    for p in sorted(folder.glob("*.toml")):
        kind = "Scenarios"
        try:
            raw = tomllib.loads(p.read_text(encoding="utf-8"))
            kind = "Sweeps" if "sweep" in raw and "scenario" not in raw else "Scenarios"
            table = raw.get("scenario") or raw.get("sweep") or {}
            desc = str(table.get("description", "")) if isinstance(table, dict) else ""
        except tomllib.TOMLDecodeError as e:
            desc = f"(invalid TOML: {e})"
        except (UnicodeDecodeError, OSError) as e:
            desc = f"(unreadable: {'not a UTF-8 text file' if isinstance(e, UnicodeDecodeError) else e.strerror})"
        groups[kind].setdefault(_group_of(p.stem), []).append(f"  {p.stem:30s} {desc}")
    for kind, papers in groups.items():
        if kind == "Sweeps":
            print("Sweeps (mjfriction sweep NAME):")
        if not papers:
            print("  (none)")
        for paper in sorted(papers, key=lambda k: (k == "other", k)):
            print(f" {paper}")
            for line in papers[paper]:
                print(line)
    return 0


def _cmd_init(args) -> int:
    import shutil

    from .paths import shipped

    src = shipped(args.name)
    if src is None:
        raise ConfigError("NAME", "the name of a shipped scenario or sweep (mjfriction list)", got=args.name,
                          has_got=True)
    text = args.dest or "."
    # a folder: one that exists, a trailing slash, or a name that is no .toml file (created, parents too)
    folder = text.endswith(("/", os.sep)) or Path(text).is_dir() or Path(text).suffix != ".toml"
    dest = Path(text) / src.name if folder else Path(text)
    if folder and Path(text).exists() and not Path(text).is_dir():
        raise ConfigError("DEST", "a folder (or a .toml file name)", got=text, has_got=True)
    if dest.exists():
        raise ConfigError("DEST", "a file that does not exist yet (init never overwrites)", got=str(dest),
                          has_got=True)
    if not folder and not dest.parent.is_dir():
        raise ConfigError("DEST", "a .toml file in an existing folder (or a folder to create)", got=str(dest),
                          has_got=True)
    copies = [(src, dest)]
    raw = tomllib.loads(src.read_text(encoding="utf-8"))
    base = (raw.get("sweep") or {}).get("scenario") if "scenario" not in raw else None
    if base:  # a sweep names its base scenario relative to itself: copy it beside, unless one is there
        b = src.parent / base
        if b.is_file() and not (dest.parent / base).exists():
            copies.append((b, dest.parent / base))
    if folder:
        try:
            dest.parent.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise ConfigError("DEST", f"a folder that can be created ({e.strerror})", got=text, has_got=True) from None
    for a, b in copies:
        shutil.copyfile(a, b)
        print(f"wrote {b} (from {a.name})")
    return 0


def _cmd_replay(args) -> int:
    from .sinks.mcap_sink import read_mcap
    from .sinks.rerun_sink import write_rerun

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
        if not 1 <= args.web_port <= 65535:
            raise ConfigError("--web-port", "a TCP port from 1 to 65535", got=str(args.web_port), has_got=True)
        return _serve_web(data, args.web_port)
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


def _serve_web(data, port: int) -> int:
    """Serve the run to a web viewer until Ctrl-C or SIGTERM (exit 0)."""
    import signal
    import threading

    from .sinks.rerun_sink import write_rerun

    done = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: done.set())
    try:
        write_rerun(data, serve_web=True, web_port=port)
    except Exception as e:  # noqa: BLE001 - a port in use, a missing web viewer build: one line
        raise ConfigError("--serve-web", f"a free port for the web viewer ({type(e).__name__}: {e})",
                          got=str(port), has_got=True) from None
    print(f"serving the run at http://127.0.0.1:{port} (Ctrl-C to stop)", flush=True)
    done.wait()
    return 0


def _cmd_report(args) -> int:
    from .reporting.report import build_report

    out = Path(args.out) if args.out else Path("runs") / "report"
    if out.exists() and not out.is_dir():
        raise ConfigError("--out", "a folder for the report", got=str(out), has_got=True)
    if args.update_docs:
        from .paths import repo_docs_dir

        docs = repo_docs_dir()
        if docs is None:
            raise ConfigError("--update-docs", "a checkout of mjfriction (its docs/ folder beside src/)")
        if args.quick:
            raise ConfigError("--update-docs", "the full report (the docs quote the full forms), without --quick")
    files = build_report(out, quick=args.quick, force=args.force, only=args.only or None)
    from .reporting.report import terminal_summary

    print(terminal_summary(out, "quick" if args.quick else "full"))
    print(f"wrote {files['html']} and {files['md']}")
    if args.update_docs:
        from .reporting.report import update_docs

        changed = update_docs(out, docs)
        print("updated " + (", ".join(str(p) for p in changed) if changed else "nothing (the docs were current)"))
        from .reporting.report import write_full_checks

        print("kept the full form's criteria in " + ", ".join(str(p) for p in write_full_checks(out)))
    return 0


def _cmd_schema(args) -> int:
    from .reporting.schema_doc import schema_text

    print(schema_text(), end="")
    return 0


def _cmd_export(args) -> int:
    from .engine import BuildError
    from .engine.files import export_scenario, export_servo

    servo = (args.params, args.model, args.joint)
    if args.params is not None:
        if args.scenario or args.set or args.native:
            raise ConfigError("--params", "either a scenario (with --set, --native) or --params with --model and "
                              "--joint, not both")
        if None in servo or args.kp is None or args.period is None:
            raise ConfigError("--params", "--model MODEL.xml, --joint NAME, --kp and --period with it")
    elif not args.scenario:
        raise ConfigError("scenario", "a scenario to export (a TOML file or a shipped name), or --params")
    elif any(x is not None for x in (args.model, args.joint, args.kp, args.period, args.vin, args.actuator)):
        raise ConfigError("--model", "--params with --model, --joint, --kp, --period, --vin and --actuator (a "
                          "scenario's export takes none of them)")
    try:
        if args.params is not None:
            from .actuators import find

            _, notes = export_servo(args.params, args.model, args.joint, kp=args.kp, period=args.period,
                                    vin=args.vin, actuator=find(args.actuator) if args.actuator else None,
                                    out=args.out)
            what = f"{args.model} with the servo of {args.params} on joint {args.joint}"
        else:
            _, notes = export_scenario(args.scenario, args.set, out=args.out, plugins=args.plugin,
                                       native=args.native)
            what = "the model with its friction" + (" (MuJoCo's native equivalents)" if args.native else "")
    except BuildError as e:
        _err(f"the engine plugin is not available: {e}")
        return 2
    print(f"wrote {args.out}: {what} as mjfriction engine-plugin actuators (load the library first: "
          "mjfriction.load_plugin(), or mj_loadPluginLibrary on its path)")
    for n in notes:
        print(f"note: {n}")
    return 0


def _cmd_identify(args) -> int:
    from .identification.cli import run

    return run(args)


def build_parser(argv: list[str] | None = None) -> argparse.ArgumentParser:
    """The parser. The plugins' subcommands are listed from their packages' command indexes (name, help,
    description) without importing them; the one ``argv`` names is loaded and configured."""
    p = argparse.ArgumentParser(
        prog="mjfriction", description="MuJoCo friction testbed: run scenarios and sweeps, list and replay them."
    )
    from . import __version__

    p.add_argument("--version", action="version", version=f"mjfriction {__version__}")
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run one or more scenarios", description="Run scenarios; write run.mcap, "
                       "run.rrd, summary.json and plot.png into the output folder.")
    r.add_argument("scenario", nargs="+", help="scenario TOML file(s), or names of shipped ones (mjfriction list)")
    r.add_argument("--set", action="append", default=[], metavar="KEY.PATH=VALUE",
                   help="override a scenario value (TOML literal), validated like the file; repeatable")
    r.add_argument("--out", help="output folder (default runs/<scenario name>)")
    r.add_argument("--plugin", action="append", default=[], metavar="FILE.py",
                   help="a Python file that registers laws, controllers or observers (recorded in the scenario's "
                   "[plugins] files); repeatable")
    r.add_argument("--no-progress", action="store_true", help="no progress bar")
    r.add_argument("--live", action="store_true", help="serve the run to the Foxglove app as it goes (Foxglove "
                   "WebSocket on 127.0.0.1; the same channels as run.mcap)")
    r.add_argument("--port", type=int, default=8765, help="the live view's port (default 8765, Foxglove's; 0: a "
                   "free one, printed)")
    r.add_argument("--realtime", action="store_true", help="with --live: pace the run to the wall clock")
    r.add_argument("--no-worker", action="store_true", help="write every file in this process (by default a "
                   "second process writes run.mcap, run.npz, run.rrd and plot.png beside the loop where there are two "
                   "cores; the same files)")
    r.set_defaults(func=_cmd_run, preload=("mjfriction.run.runner",))
    sw = sub.add_parser("sweep", help="run a parameter sweep", description="Run (or resume) a sweep: one run per "
                        "point of its axes and seed; results.csv (one row per run, appended as runs finish), "
                        "results.parquet, summary.csv/.md and plots in the output folder. Rerunning the same "
                        "command resumes.")
    sw.add_argument("sweep", help="sweep TOML file, or the name of a shipped one (mjfriction list)")
    sw.add_argument("--executor", choices=("local", "ray"), default="local",
                    help="local worker processes (default) or Ray (pip install 'mjfriction[ray]')")
    sw.add_argument("--address", help="Ray cluster address (default: start a local Ray instance)")
    sw.add_argument("--workers", type=int, help="parallel runs (default: all CPUs)")
    sw.add_argument("--out", help="output folder (default runs/<sweep name>)")
    sw.add_argument("--set", action="append", default=[], metavar="KEY.PATH=VALUE",
                    help="override a value of the base scenario; repeatable")
    sw.add_argument("--axis", action="append", default=[], metavar="KEY=V1,V2,...",
                    help="the values of the axis of KEY (TOML literals) instead of the file's; repeatable")
    sw.add_argument("--limit", type=int, help="run only the first N runs, in the sweep's order (recorded in "
                    "sweep.json; a larger limit later resumes)")
    sw.add_argument("--plugin", action="append", default=[], metavar="FILE.py",
                    help="a Python file of laws, controllers or observers, imported here and in every worker "
                    "(local or Ray); repeatable")
    sw.add_argument("--no-progress", action="store_true", help="no progress bar")
    sw.set_defaults(func=_cmd_sweep,
                    preload=("mjfriction.sweep", "mjfriction.run.runner"))
    from . import registry
    argv = sys.argv[1:] if argv is None else argv
    wanted = next((a for a in argv if not a.startswith("-")), None)  # the top level takes no option values
    for name, (help_, description, plugin) in registry.command_index().items():  # the plugins' subcommands
        sp = sub.add_parser(name, help=help_, description=description)
        if name == wanted:  # the one that runs: its plugin is imported, its arguments added
            registry.load_plugin(plugin)
            cmd = registry.commands(load=False)[name]
            cmd.configure(sp)
            sp.set_defaults(func=cmd.run)
    it = sub.add_parser("init", help="copy a shipped scenario or sweep out to edit",
                        description="Copy the shipped scenario or sweep NAME to DEST (a file, or a folder to put "
                        "NAME.toml in; default ./NAME.toml); a sweep's base scenario comes along. Never overwrites.")
    it.add_argument("name", metavar="NAME", help="a shipped scenario or sweep (mjfriction list)")
    it.add_argument("dest", metavar="DEST", nargs="?", help="where to write it (default ./NAME.toml)")
    it.set_defaults(func=_cmd_init)
    ls = sub.add_parser("list", help="list the shipped scenarios and sweeps",
                        description="List the scenarios and the sweeps, grouped by paper, with their one-line "
                        "descriptions; run one by its name.")
    ls.add_argument("--dir", help="folder to list (default: the shipped scenarios)")
    ls.set_defaults(func=_cmd_list)
    rp = sub.add_parser("replay", help="open a recorded run in Rerun", description="Replay a run from its MCAP "
                        "alone: open the Rerun viewer, write a .rrd (--save), serve a web viewer (--serve-web) or "
                        "send it to a running viewer (--connect).")
    rp.add_argument("run", help="run folder or .mcap file")
    way = rp.add_mutually_exclusive_group()
    way.add_argument("--save", help="write this .rrd instead of opening the viewer")
    way.add_argument("--serve-web", action="store_true",
                     help="serve a web viewer on this machine (headless ones too) until Ctrl-C")
    way.add_argument("--connect", nargs="?", const="", metavar="URL",
                     help="send the run to a viewer already running (default rerun+http://127.0.0.1:9876/proxy)")
    rp.add_argument("--web-port", type=int, default=9090, help="port of --serve-web's viewer (default 9090)")
    rp.set_defaults(func=_cmd_replay)
    rep = sub.add_parser("report", help="rerun every paper's reproductions into one HTML + Markdown page",
                         description="Rerun every paper's reproductions (with --quick their short forms, minutes) "
                         "and write one static page, index.html and report.md: each table beside the printed "
                         "numbers, each figure with its caption, every shape criterion passed or failed, the "
                         "versions and the wall time. A reproduction already done in the same mode is kept "
                         "(resume); --force reruns it.")
    rep.add_argument("--quick", action="store_true", help="the short regression forms (minutes)")
    rep.add_argument("--out", help="output folder (default runs/report)")
    rep.add_argument("--force", action="store_true", help="rerun the reproductions already done")
    rep.add_argument("--only", action="append", metavar="NAME", help="only this reproduction (repeatable)")
    rep.add_argument("--update-docs", action="store_true",
                     help="then rewrite the tables the docs pages quote (<!-- report:... --> sections) from it "
                          "and keep its criteria as what the quick form is checked against (full_checks.json)")
    rep.set_defaults(func=_cmd_report)
    idf = sub.add_parser("identify", help="identify friction from measured logs (fit, evaluate)",
                         description="Friction identification from measured logs of the servo-pendulum bench "
                         "(docs/identification.md): `identify fit` and `identify evaluate`.")
    from .identification.cli import configure as configure_identify  # argparse only: light
    configure_identify(idf)
    idf.set_defaults(func=_cmd_identify, preload=("mjfriction.identification.replay",))
    ex = sub.add_parser("export", help="write a scenario's model with its friction as MuJoCo engine-plugin elements",
                        description="Write the scenario's model (MJCF) with each friction actuator a "
                        "`mjfriction.friction` engine-plugin actuator configured with the scenario's law and "
                        "parameters: the file runs in any MuJoCo program that loaded the library "
                        "(mjfriction.load_plugin(); docs/engine-plugin.md).")
    ex.add_argument("scenario", nargs="?", help="scenario TOML file, or the name of a shipped one")
    ex.add_argument("--set", action="append", default=[], metavar="KEY.PATH=VALUE",
                    help="override a scenario value (TOML literal), validated like the file; repeatable")
    ex.add_argument("--plugin", action="append", default=[], metavar="FILE.py",
                    help="a Python file that registers laws, controllers or observers; repeatable")
    ex.add_argument("--native", action="store_true", help="MuJoCo's own equivalents instead of the plugin, where a "
                    "law has one (lugre: dcmotor's LuGre; Coulomb-viscous: frictionloss and damping); no library "
                    "needed to open the file, at the cost docs/engine-plugin.md measures")
    ex.add_argument("--params", help="an identified params.json (or a BAM file): put its servo (firmware and "
                    "friction) on --joint of --model")
    ex.add_argument("--model", help="with --params: your MJCF model")
    ex.add_argument("--joint", help="with --params: the hinge or slide joint the servo drives")
    ex.add_argument("--kp", type=float, help="with --params: the firmware gain the servo runs at")
    ex.add_argument("--period", type=float, help="with --params: the firmware's sample period (s; a whole number "
                    "of the model's steps)")
    ex.add_argument("--vin", type=float, help="with --params: the supply (V; default: the description's)")
    ex.add_argument("--actuator", metavar="NAME|FILE", help="with --params: the servo's description, in place of "
                    "the one the file names")
    ex.add_argument("--out", required=True, help="the MJCF file to write")
    ex.set_defaults(func=_cmd_export)
    sc = sub.add_parser("schema", help="print the scenario schema (Markdown)", description="Print the scenario schema.")
    sc.set_defaults(func=_cmd_schema)
    return p


def main(argv: list[str] | None = None) -> int:
    import importlib

    from .run.stopping import StopFlag, signals_raise

    # Start-up is covered too. While the parser is built (the paper packages' subcommands load here) and
    # the command's heavy modules (MuJoCo, NumPy) are imported, a signal only sets a flag, read once they
    # are in: a signal inside a C extension's import would otherwise surface as any exception at all.
    # Afterwards SIGINT and SIGTERM raise until a run's or sweep's own stop flag takes over.
    try:
        with StopFlag() as startup:
            parser = build_parser(argv)
            args = parser.parse_args(argv)
            for module in getattr(args, "preload", ()):
                try:
                    importlib.import_module(module)
                except ImportError:  # an optional part (the compiled path without Numba): used without it
                    pass
        if startup:
            raise KeyboardInterrupt(startup.signal_name)
        with signals_raise():
            code = args.func(args)
            sys.stdout.flush()  # a closed pipe shows here, inside the handler below, not at interpreter exit
            return code
    except ConfigError as e:
        _err(str(e))
        return 2
    except BrokenPipeError:  # `mjfriction list | head`: the reader left; say nothing more (Python docs' recipe)
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 1
    except Exception as e:  # a signal inside a C extension's import surfaces as its ImportError, caused by it
        name = _interrupting_signal(e)
        if name is None:
            raise
        _err(f"interrupted by {name}")
        return 1
    except KeyboardInterrupt as e:
        _err(f"interrupted by {_interrupting_signal(e)}")
        return 1


def _interrupting_signal(e: BaseException) -> str | None:
    """The signal that raised ``e`` or one of its causes ("SIGINT", "SIGTERM"), or None."""
    seen = set()
    while e is not None and id(e) not in seen:
        if isinstance(e, KeyboardInterrupt):
            return getattr(e, "signal_name", None) or (e.args[0] if e.args else "SIGINT")
        seen.add(id(e))
        e = e.__cause__ or e.__context__
    return None


if __name__ == "__main__":
    sys.exit(main())
