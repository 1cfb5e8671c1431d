"""A second process that writes a run's files while the first one runs the loop.

On the command line a run's files are ``run.mcap`` (written during the loop), and the column sidecar
(``run.npz``), the Rerun recording (``run.rrd``) and the plot (``plot.png``) after it, all from the
recorder's rows. Formatting and writing the MCAP took 10-15 µs of a 35-45 µs control period of
``p1_observer``, and Rerun and Matplotlib are slow to import (0.6 s together here) and slower still on
their first record. ``mjfriction run`` therefore starts this worker (``python -m
mjfriction.sinks.file_worker``) first, where it may use a second core. The worker imports the libraries and
draws a two-sample record with both in a thread while the run loads its scenario and loops; it writes the
MCAP from the blocks of rows the recorder hands it (the same :class:`~mjfriction.sinks.mcap_sink.McapSink`
on the same blocks), keeps the blocks, and when the run hands it the jobs it builds the run's record from
them (what ``Recorder.data()`` returns; sent whole where the MCAP was not the worker's) and writes the
three files side by side in threads, while the run writes ``summary.json``.

What it keeps:

* The files are those one process writes: the same functions on the same arrays
  (``tests/system/test_file_worker.py`` compares the MCAP records, the sidecar's arrays, the plot's bytes
  and the summary).
* An error in the worker (a full disk, a bad path) is the run's: the MCAP's is raised in the run at the next
  block or at the end, and a file the worker did not write the run writes itself, reporting its error. A
  worker that did not start (:meth:`FileWorker.ready`) is not used: the run writes every file itself.
* The recorder's sink waits for the worker to have written each block (its chunk closed every
  ``outputs.flush_every`` samples) before it hands over the next, so one block at most is in flight.
  ``kill -9`` of the run closes the worker's pipe: the worker finishes ``run.mcap`` (footer and summary
  section) from what it was handed, so fewer than ``flush_every`` samples are lost, as in one process;
  ``kill -9`` of both (the process group) loses fewer than ``2 * flush_every`` (the block in the worker and
  the one being filled). ``mjfriction run --no-worker`` writes everything in one process.
* SIGINT and SIGTERM are the run's to handle (Ctrl-C reaches the whole process group; the run's handler
  ends the loop and finishes the files); the worker ignores them and ends when its pipe closes.
* With a live view (``--live``) the MCAP stays in the run's process: the view and the file share the SDK's
  channels.
"""

from __future__ import annotations

import collections
import os
import signal
import subprocess
import sys
from multiprocessing.connection import Connection
from pathlib import Path

__all__ = ["JOBS", "FileWorker", "WorkerSink", "cores", "run_jobs"]


def cores() -> int:
    """The processor cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # not on Linux
        return os.cpu_count() or 1


def _columns(data, mcap_path):
    from .columns import write_columns

    return write_columns(mcap_path, data)


def _rerun(data, path):
    from . import rerun_sink

    rerun_sink.write_rerun(data, path, application_id="mjfriction")
    return path


def _plot(data, path, title, contract):
    from ..analysis.plots import plot_run

    return plot_run(data, path, title, contract)


JOBS = {"columns": _columns, "rerun": _rerun, "plot": _plot}
"""The files drawn from a run's record after the loop, by name: ``JOBS[kind](data, *args)``; the run writes
one itself where the worker did not."""


class WorkerError(RuntimeError):
    """The worker ended before it answered (it crashed or was killed)."""


class FileWorker:
    """The worker process (see the module docstring). :meth:`start` returns ``None`` where the machine has
    one core or the process cannot start; :meth:`submit` hands it jobs of :data:`JOBS`, :meth:`results`
    collects them; :meth:`mcap_sink` is a recorder's sink that writes ``run.mcap`` there."""

    def __init__(self, proc: subprocess.Popen):
        self._proc = proc
        self._tx = Connection(os.dup(proc.stdin.fileno()), readable=False)
        self._rx = Connection(os.dup(proc.stdout.fileno()), writable=False)
        proc.stdin.close()
        proc.stdout.close()
        self._waiting: collections.deque[str] = collections.deque()  # the replies to come, in order: their kind
        self._sink_errors: list[BaseException] = []
        self._done: dict[str, object] = {}  # the files of the jobs answered, until results() takes them
        self._holds_record = False  # the worker has a finished run.mcap's blocks
        self._ready: bool | None = None  # its first message read: it runs (None: not read yet)
        self.failure = ""  # why it is not used, where it did not start

    @classmethod
    def start(cls, min_cores: int = 2) -> FileWorker | None:
        """The worker, started; ``None`` where this process may use fewer than ``min_cores`` cores (it would
        take the loop's) or the process cannot start."""
        if cores() < min_cores:
            return None
        env = dict(os.environ)
        src = str(Path(__file__).resolve().parents[2])  # this mjfriction, also where it is not installed
        env["PYTHONPATH"] = os.pathsep.join([src, *filter(None, [env.get("PYTHONPATH")])])
        try:
            proc = subprocess.Popen([sys.executable, "-m", "mjfriction.sinks.file_worker"], stdin=subprocess.PIPE,
                                    stdout=subprocess.PIPE, env=env)
        except OSError:
            return None
        return cls(proc)

    def ready(self, timeout: float = 120.0) -> bool:
        """Whether the worker started and can take work: its first message, sent once it has imported the MCAP
        writer, read here (waited for up to ``timeout`` s, generous: it is sent within a second of the start,
        while this process imports its own modules). A worker that ended instead (a broken environment) or
        did not answer is not used: the run writes its files itself, and :attr:`failure` says why."""
        if self._ready is None:
            msg, ended = None, False
            try:
                if self._rx.poll(timeout):
                    msg = self._rx.recv()
            except (EOFError, OSError):  # its pipe closed: it ended (its exit status follows at once)
                ended = True
            self._ready = msg == ("ready",)
            if ended:
                try:
                    code = self._proc.wait(timeout=timeout)
                except subprocess.TimeoutExpired:
                    code = None
                self.failure = f"the file worker ended at its start (exit code {code})"
            elif not self._ready:
                self._proc.kill()  # hung: not waited for again at close
                self.failure = f"the file worker did not answer within {timeout:g} s"
        return self._ready

    # -- the pipe ------------------------------------------------------------------------------------------
    def _read_reply(self) -> None:
        """Read the next reply (they come in the order of :attr:`_waiting`): a sink's error is kept for the
        run to raise, a job's files for :meth:`results`; a worker that ended answers with a WorkerError."""
        kind = self._waiting.popleft()
        try:
            ok, value = self._rx.recv()
        except (EOFError, OSError):
            ok, value = False, WorkerError("the file worker ended before it answered")
        if kind == "files":
            if ok:
                self._done.update(value)
        elif not ok:
            self._sink_errors.append(value)

    def _wait(self, sink_pending: int) -> None:
        """Read the replies until at most ``sink_pending`` of the sink's are outstanding."""
        while self._waiting.count("sink") > sink_pending:
            self._read_reply()

    # -- jobs ------------------------------------------------------------------------------------------
    @staticmethod
    def libraries_here() -> bool:
        """Whether this process has imported Rerun and Matplotlib already (a session that wrote files before):
        then it writes the files after the loop itself rather than wait for the worker's import."""
        return "rerun" in sys.modules and "matplotlib.figure" in sys.modules

    def submit(self, data, jobs: dict[str, tuple]) -> bool:
        """Hand the worker ``JOBS[kind](data, *args)`` for every ``kind, args`` of ``jobs`` (``data`` sent
        once; the worker does them side by side); ``False`` where it is gone or an argument does not pickle
        (a user's plant contract, say): the caller does them itself then."""
        import pickle

        if not self.ready():
            return False
        # the record the worker wrote to run.mcap is the run's (the same blocks): it builds it from them
        msg = ("files", None if self._holds_record else data, jobs)
        self._holds_record = False
        try:
            blob = pickle.dumps(msg, protocol=pickle.HIGHEST_PROTOCOL)  # refused here, before anything is sent
        except Exception:  # noqa: BLE001 - whatever pickling an argument raises
            return False
        try:
            self._tx.send_bytes(blob)
        except (OSError, ValueError):  # the worker is gone
            return False
        self._waiting.append("files")
        return True

    def results(self) -> dict[str, object]:
        """``{kind: what JOBS[kind] returned}`` of the jobs handed since the last call that the worker did
        (a job it failed or did not finish is missing: the caller does it itself, and reports its error)."""
        while self._waiting:
            self._read_reply()
        done, self._done = self._done, {}
        return done

    # -- the MCAP ---------------------------------------------------------------------------------------
    def mcap_sink(self, path, *, flush_every: int, attachments=()) -> WorkerSink | None:
        """A recorder's sink that writes ``run.mcap`` at ``path`` in the worker; ``None`` where the worker is
        not :meth:`ready` (the caller writes the MCAP itself)."""
        return WorkerSink(self, path, flush_every, list(attachments)) if self.ready() else None

    def _sink(self, msg: tuple, *, wait_for: int | None) -> None:
        self._raise_sink_error()
        try:
            self._tx.send(msg)
        except (OSError, ValueError):  # the worker is gone
            raise WorkerError("the file worker ended: run.mcap is incomplete (mjfriction run --no-worker writes it "
                              "in one process)") from None
        self._waiting.append("sink")
        if wait_for is not None:
            self._wait(wait_for)
            self._raise_sink_error()

    def _raise_sink_error(self) -> None:
        if self._sink_errors:
            raise self._sink_errors.pop(0)

    def close(self) -> None:
        """End the worker (it exits when its pipe closes) and wait for it."""
        for conn in (self._tx, self._rx):
            conn.close()
        try:
            self._proc.wait(timeout=60)  # it exits at once on EOF; a hung one is killed, not waited for
        except subprocess.TimeoutExpired:
            self._proc.kill()
            self._proc.wait()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class WorkerSink:
    """:class:`~mjfriction.sinks.mcap_sink.McapSink` in the worker: the recorder's sink interface (``open``,
    ``write_block``, ``finish``) sent through the pipe. ``write_block`` first waits for the worker to have
    taken the previous block (at most one in the pipe: see the module docstring); ``finish`` waits for the
    file to be closed."""

    def __init__(self, worker: FileWorker, path, flush_every: int, attachments: list):
        self.path = Path(path)
        self.flush_every = flush_every
        self._worker = worker
        self._attachments = attachments

    def open(self, units, columns, metadata=None) -> None:
        """Open the file in the worker process with the run's ``units``, ``columns`` and ``metadata``."""
        self._worker._holds_record = False
        self._worker._sink(("sink.open", str(self.path), self.flush_every, self._attachments, units, columns,
                            metadata), wait_for=None)

    def write_block(self, rows) -> None:
        """Hand a block of ``rows`` to the worker process."""
        self._worker._wait(0)  # the previous block (and the opening) taken and written
        self._worker._sink(("sink.block", rows), wait_for=None)

    def finish(self, run=None) -> None:
        """Finish the file in the worker process with the ``run``'s outcome."""
        self._worker._sink(("sink.finish", run), wait_for=0)
        self._worker._holds_record = True


# -- the worker's side ------------------------------------------------------------------------------------
def _serve(rx: Connection, tx: Connection) -> None:
    """The worker's loop: import the libraries, then answer every message in order until the pipe closes."""
    for sig in (signal.SIGINT, signal.SIGTERM):  # the run's to handle (see the module docstring)
        signal.signal(sig, signal.SIG_IGN)
    import threading

    from .mcap_sink import McapSink  # first: the run's first block waits for the file to be open

    try:
        tx.send(("ready",))  # FileWorker.ready: this process runs and can write
    except (OSError, ValueError):  # the run has ended already (a bad input, say)
        return

    # Rerun and Matplotlib imported beside the blocks (the jobs wait for it). A thread waiting for the GIL
    # gets it after the switch interval (5 ms by default) and a block takes a few hand-overs: at 0.1 ms
    # the blocks are not held up behind the imports (the run's loop waits for each block to be taken)
    sys.setswitchinterval(1e-4)
    warm = threading.Thread(target=_import_libraries, daemon=True)
    warm.start()

    sink = None
    record = None  # (units, columns, metadata, blocks) of the MCAP being written: the run's record
    while True:
        try:
            msg = rx.recv()
        except (EOFError, OSError):  # the run ended (or was killed): finish the file from what it handed over
            if sink is not None:
                sink.finish(None)
            return
        try:
            if msg[0] == "sink.open":
                _, path, flush_every, attachments, units, columns, metadata = msg
                record = (units, columns, dict(metadata or {}), [])
                sink = McapSink(path, flush_every=flush_every, attachments=attachments)
                sink.open(units, columns, metadata)
                reply = (True, None)
            elif msg[0] == "sink.block":
                sink.write_block(msg[1])
                record[3].append(msg[1])
                reply = (True, None)
            elif msg[0] == "sink.finish":
                s, sink = sink, None
                s.finish(msg[1])
                if msg[1] is not None:
                    record[2]["run"] = msg[1]
                reply = (True, None)
            else:  # "files", on the run's record as sent or (None) as written to run.mcap
                warm.join()  # the warm-up done: one thread draws at a time
                data = msg[1] if msg[1] is not None else _record(*record)
                record = None
                reply = (True, run_jobs(data, msg[2]))
        except Exception as e:  # noqa: BLE001 - the run raises the sink's error
            reply = (False, e)
        try:
            tx.send(reply)
        except (OSError, ValueError):  # the run is gone
            if sink is not None:
                sink.finish(None)
            return


def _record(units, columns, metadata, blocks):
    """The run's record from the blocks of rows it was handed: what ``Recorder.data()`` returns in the run."""
    import numpy as np

    from .record import record_of

    ncol = 1 + max((max(c) for c in columns.values()), default=0)
    return record_of(np.concatenate(blocks) if blocks else np.empty((0, ncol)), units, columns, metadata)


def run_jobs(data, jobs: dict[str, tuple]) -> dict[str, object]:
    """``{kind: JOBS[kind](data, *args)}`` of the jobs that succeeded, side by side in threads (Rerun's
    encoder and Agg's renderer let go of the GIL: 0.3 s for the three files of a 1000 s run here, 0.55 s one
    after the other); a job that failed is left out (the caller runs it again to report its error). The
    worker's, and a run's own where it has no worker."""
    import threading

    done: dict[str, object] = {}

    def one(kind, args):
        try:
            done[kind] = JOBS[kind](data, *args)
        except Exception:  # noqa: BLE001 - left out: the run does this job itself and reports its error
            pass

    threads = [threading.Thread(target=one, args=item) for item in jobs.items()]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    return done


def _import_libraries() -> None:
    """Rerun and Matplotlib imported, and a two-sample record written by both, while the run loads and loops
    rather than after it: the imports took 0.6 s here, a first recording and a first figure 0.14 s and 0.3 s
    more than the next ones (Rerun's stream and blueprint, Matplotlib's fonts)."""
    import io

    import numpy as np

    from ..analysis import plots
    from . import rerun_sink
    from .record import RunData

    t = np.array([0.0, 0.01])
    tiny = RunData(signals={"/state/true": {"t": t, "x": t}, "/command": {"t": t, "u": t}},
                   units={"/state/true": {"t": "s", "x": "m"}, "/command": {"t": "s", "u": "N"}}, metadata={})
    rerun_sink.write_rerun(tiny, os.devnull, application_id="mjfriction-warm-up")
    fig = plots.plot_run(tiny, None, "warm-up")
    fig.savefig(io.BytesIO(), format="png", dpi=110)


if __name__ == "__main__":
    _replies = os.dup(1)  # the pipe to the run; what libraries print goes to stderr instead
    os.dup2(2, 1)
    _serve(Connection(os.dup(0), writable=False), Connection(_replies, readable=False))
    os._exit(0)  # every file it wrote is closed (write_rerun flushes and disconnects); skip the 0.4 s teardown
