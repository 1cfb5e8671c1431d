"""``mjfriction run``: run scenarios, each into its folder, with a live view and a file worker."""

from __future__ import annotations

import argparse
import contextlib
import sys
import time
from pathlib import Path

from .. import registry
from ..errors import ConfigError, RunFailed
from ._common import plugin_files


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


def configure_run(p: argparse.ArgumentParser) -> None:
    """The arguments of ``mjfriction run``."""
    p.add_argument("scenario", nargs="+", help="scenario TOML file(s), or names of shipped ones (mjfriction list)")
    p.add_argument("--set", action="append", default=[], metavar="KEY.PATH=VALUE",
                   help="override a scenario value (TOML literal), validated like the file; repeatable")
    p.add_argument("--out", help="output folder (default runs/<scenario name>)")
    p.add_argument("--plugin", action="append", default=[], metavar="FILE.py",
                   help="a Python file that registers laws, controllers or observers (recorded in the scenario's "
                   "[plugins] files); repeatable")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--live", action="store_true", help="serve the run to the Foxglove app as it goes (Foxglove "
                   "WebSocket on 127.0.0.1; the same channels as run.mcap)")
    p.add_argument("--port", type=int, default=8765, help="the live view's port (default 8765, Foxglove's; 0: a "
                   "free one, printed)")
    p.add_argument("--realtime", action="store_true", help="with --live: pace the run to the wall clock")
    p.add_argument("--no-worker", action="store_true", help="write every file in this process (by default a "
                   "second process writes run.mcap, run.npz, run.rrd and plot.png beside the loop where there are two "
                   "cores; the same files)")


@registry.commands.register(name="run", help="run one or more scenarios",
                  description=("Run scenarios; write run.mcap, run.rrd, summary.json and plot.png into the output "
                               "folder."),
                  configure=configure_run, preload=("mjfriction.run.runner",))
def cmd_run(args) -> int:
    """Run the scenarios given, each into its folder (a second process writes the files where it can)."""
    from ..sinks.file_worker import FileWorker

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
    from ..paths import OutputFolder
    from ..run.scenario import load_scenario

    # a file, or the name of a shipped scenario (`mjfriction run NAME` from any folder); validate all, and
    # check all their folders, before the first run
    plugins = plugin_files(args.plugin)
    loaded = [load_scenario(p, args.set, plugins=plugins, with_plant=True) for p in args.scenario]
    scenarios = [sc for sc, _ in loaded]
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
        return _run_all(args, loaded, outs, live, worker)
    finally:
        if stack is not None:
            stack.close()


def _live_view(port: int, realtime: bool):
    """The live view (sinks/live.py), or one line: the SDK missing, the port taken."""
    try:
        from ..sinks.live import LiveView
    except ImportError:
        raise ConfigError("--live", "foxglove-sdk installed (pip install foxglove-sdk)") from None
    if not 0 <= port <= 65535:
        raise ConfigError("--port", "a TCP port, 0-65535 (0: a free one)", got=port, has_got=True)
    try:
        return LiveView(port=port, realtime=realtime)
    except Exception as e:  # noqa: BLE001 - the SDK's own error for a port in use or not allowed
        raise ConfigError("--port", f"a free port on 127.0.0.1 ({e}; --port 0 takes a free one)", got=port,
                          has_got=True) from None


def _run_all(args, loaded, outs, live, worker=None) -> int:
    from .. import _STARTED
    from ..run.runner import run_study

    failed = 0
    started = _STARTED  # the first scenario's time counts from the import: what the user waited for
    for (sc, plant), out in zip(loaded, outs, strict=True):  # each on the plant its validation compiled
        try:
            results = run_study(sc, out_dir=out, progress=not args.no_progress, live=live, file_worker=worker,
                                plant=plant)
        except RunFailed as e:  # a part raised: the same line as any other failure, the traceback in the summary
            results = [e.result]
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
                kept = f"log kept in {where}" if where is not None else "nothing written"
                tb = " (its traceback in summary.json)" if r.status == "error" and r.out_dir is not None else ""
                print(f"{r.scenario.info.name}: {r.status}: {r.message}; {kept}{tb}", file=sys.stderr)
        if any(r.stopped_by or r.status == "interrupted" for r in results):  # the first signal stops the command
            if not failed:
                print("mjfriction: stopped by a signal after a complete run; nothing further started", file=sys.stderr)
                failed = 1
            break
    return 1 if failed else 0
