"""Where a sweep's runs execute: local worker processes (default) or Ray.

MuJoCo's actuator callbacks are global to a process, so runs never share a
process concurrently: the local executor uses a pool of *processes*
(``spawn``, so a worker starts from a clean interpreter exactly as a Ray
worker does), and the Ray executor gives each task one CPU.

Both hand out at most a bounded number of runs at a time and yield rows as
runs finish, so a stopped sweep loses only the runs in flight.
"""

from __future__ import annotations

import logging
import multiprocessing as mp
import os
import signal
import threading
import time
from collections import deque
from collections.abc import Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool

from ..errors import ConfigError
from .spec import Task
from .worker import execute, task_row, worker_versions

__all__ = ["Executor", "LocalExecutor", "RayExecutor", "RayConnection", "make_executor", "check_executor_args",
           "EXECUTORS"]

EXECUTORS = ("local", "ray")


POLL_S = 0.1  # how often an executor waiting for results looks at the stop flag (s)


class Executor:
    """Runs tasks; ``run(tasks, stop)`` yields result rows in completion order.

    ``stop`` is read every :data:`POLL_S` seconds while the executor waits for
    results (a :class:`~mjfriction.run.stopping.StopFlag`, or anything whose
    truth says "stop"): once it is set, ``run`` returns without yielding the
    runs still in flight (they are redone on resume).
    """

    name = "?"
    workers = 1

    def run(self, tasks: Iterable[Task], stop=None) -> Iterator[dict]:
        """Run ``tasks`` and yield each result row as it finishes (``stop``: a flag that ends the run early)."""
        raise NotImplementedError

    def close(self) -> None:
        """Stop at once: runs in flight are abandoned (they are redone on resume)."""


# ---------------------------------------------------------------- local ----
_BASE: tuple | None = None


def _init_worker(base_raw: dict, base_path: str, metrics: tuple[str, ...], log_root: str | None,
                 driver: int | None = None) -> None:
    global _BASE
    # The driver owns Ctrl-C and SIGTERM; a worker is simply terminated.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    _BASE = (base_raw, base_path, metrics, log_root)
    _die_with(driver if driver is not None else os.getppid())  # the driver's pid, taken in the driver: it may
    # already be dead when a slow start-up reaches this line


def _die_with(driver: int, every: float = 0.2) -> None:
    """End this worker when its driver is gone (kill -9 included: the worker is re-parented, its parent
    pid changes), at most ``every`` seconds later; the multiprocessing resource tracker then sees its
    pipes close and ends too. A daemon thread: it never keeps the worker alive."""
    def watch():
        while os.getppid() == driver:
            time.sleep(every)
        os._exit(1)

    threading.Thread(target=watch, name="die-with-driver", daemon=True).start()


def _run_local(task: Task) -> dict:
    return execute(task, *_BASE)


def crash_row(task: Task, what: str) -> dict:
    """Row of a run whose worker process died (a crash inside MuJoCo, the OOM killer, ...)."""
    return task_row(task, "error", f"{task.label()}: {what}")


class LocalExecutor(Executor):
    """A pool of ``workers`` spawned processes on this machine.

    If a worker process dies, every run then in flight is redone alone in a
    fresh pool; the run that kills its worker again is recorded as ``error``
    and the sweep goes on.
    """

    name = "local"

    def __init__(self, base_raw: dict, base_path: str, metrics: tuple[str, ...], log_root: str | None,
                 workers: int | None = None, fn=_run_local):
        self.workers = max(1, workers or os.cpu_count() or 1)
        self._initargs = (base_raw, base_path, tuple(metrics), log_root)
        self._fn = fn
        self._pool = self._new_pool()

    def _new_pool(self) -> ProcessPoolExecutor:
        return ProcessPoolExecutor(self.workers, mp_context=mp.get_context("spawn"), initializer=_init_worker,
                                   initargs=(*self._initargs, os.getpid()))

    def _submit(self, task: Task):
        """``pool.submit``, with SIGINT blocked in this thread while it may spawn a worker: the worker inherits
        the mask through exec, so a Ctrl-C to the process group during its start-up (before its initializer
        ignores SIGINT) cannot print a KeyboardInterrupt traceback from inside the import; the driver gets the
        signal when the mask is restored, none is lost."""
        if threading.current_thread() is not threading.main_thread():
            return self._pool.submit(self._fn, task)
        old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
        try:
            return self._pool.submit(self._fn, task)
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, old)

    def _restart(self) -> None:
        self._kill()
        self._pool = self._new_pool()

    def run(self, tasks: Iterable[Task], stop=None) -> Iterator[dict]:
        """Run ``tasks`` in worker processes, yielding each result row as it finishes (``stop``: a flag that ends the
        run early)."""
        pending = deque(tasks)
        suspects: deque[Task] = deque()
        inflight: dict = {}
        while pending or suspects or inflight:
            if stop:
                return
            if suspects and not inflight:  # isolate: one suspect alone in a fresh pool
                t = suspects.popleft()
                f = self._submit(t)
                while not wait([f], timeout=POLL_S).done:
                    if stop:
                        return
                try:
                    yield f.result()
                except BrokenProcessPool:
                    yield crash_row(t, "its worker process died (run alone to confirm)")
                    self._restart()
                continue
            while pending and not suspects and len(inflight) < 2 * self.workers:
                t = pending.popleft()
                inflight[self._submit(t)] = t
            done, _ = wait(inflight, timeout=POLL_S, return_when=FIRST_COMPLETED)
            broken = False
            for f in done:
                t = inflight.pop(f)
                try:
                    yield f.result()
                except BrokenProcessPool:
                    broken = True
                    suspects.append(t)
            if broken:
                suspects.extend(inflight.values())
                inflight.clear()
                self._restart()

    def _kill(self) -> None:
        # ProcessPoolExecutor has no terminate() before Python 3.14: kill its processes, then shut it down.
        for proc in list((getattr(self._pool, "_processes", None) or {}).values()):
            if proc.is_alive():
                proc.kill()
        self._pool.shutdown(wait=True, cancel_futures=True)

    def close(self) -> None:
        self._kill()

    def finish(self) -> None:
        self._pool.shutdown(wait=True)


# ------------------------------------------------------------------ ray ----
class RayExecutor(Executor):
    """Ray tasks (one CPU each) on a local Ray instance or on the cluster at ``address``.

    Every node must have the same mjfriction, MuJoCo and NumPy as the driver
    (checked at start: same versions, same results bit for bit).
    """

    name = "ray"

    def __init__(self, base_raw: dict, base_path: str, metrics: tuple[str, ...], log_root: str | None,
                 workers: int | None = None, address: str | None = None):
        self._connection = RayConnection(workers, address)
        ray = self._ray = self._connection.ray
        self.workers = self._connection.workers
        self._exec = ray.remote(num_cpus=1, max_retries=0)(execute)
        # put once; Ray resolves a top-level ObjectRef argument in the worker
        self._args = (ray.put(base_raw), base_path, tuple(metrics), log_root)
        self._refs: list = []

    def run(self, tasks: Iterable[Task], stop=None) -> Iterator[dict]:
        """Run ``tasks`` on the Ray cluster, yielding each result row as it finishes (``stop``: a flag that ends the run
        early)."""
        ray = self._ray
        pending = list(tasks)[::-1]
        inflight = self.workers * 2
        task_of: dict = {}

        def submit():
            while pending and len(self._refs) < inflight:
                t = pending.pop()
                ref = self._exec.remote(t, *self._args)
                task_of[ref] = t
                self._refs.append(ref)

        submit()
        while self._refs:
            if stop:
                return
            done, self._refs = ray.wait(self._refs, num_returns=1, timeout=POLL_S)
            for r in done:
                t = task_of.pop(r)
                try:
                    yield ray.get(r)
                except ray.exceptions.RayError as e:  # the worker died or the node was lost
                    yield crash_row(t, f"Ray could not run it: {type(e).__name__}: {str(e).splitlines()[0]}")
            submit()

    def close(self) -> None:
        ray = self._ray
        for r in getattr(self, "_refs", []):
            try:
                ray.cancel(r, force=True)
            except Exception:  # noqa: BLE001 - best effort on shutdown
                pass
        self._refs = []
        self._connection.close()

    def finish(self) -> None:
        self.close()


class RayConnection:
    """Ray for this process: a local instance of ``workers`` CPUs, or the cluster at ``address`` (or the
    instance already initialised, left running on :meth:`close`), its workers checked to have the driver's
    mjfriction, MuJoCo and NumPy (the same results bit for bit). ``workers``: the CPUs to use, at most the
    cluster's."""

    def __init__(self, workers: int | None = None, address: str | None = None):
        import ray

        self.ray = ray
        self._own = not ray.is_initialized()
        if self._own:
            kw = dict(include_dashboard=False, log_to_driver=False, logging_level=logging.ERROR)
            try:
                if address:
                    ray.init(address=address, **kw)
                else:
                    ray.init(num_cpus=workers or os.cpu_count() or 1, **kw)
            except (ConnectionError, RuntimeError, ValueError) as e:  # an address that answers but is no Ray GCS
                if ray.is_initialized():
                    ray.shutdown()
                if not address:
                    raise RuntimeError(f"a local Ray instance did not start: {str(e).splitlines()[0]}") from None
                raise ConfigError("--address", f"a Ray cluster at {address} (ray.init failed: "
                                  f"{str(e).splitlines()[0]})", file="command line") from None
        cpus = int(ray.cluster_resources().get("CPU", 1))
        self.workers = max(1, min(workers or cpus, cpus))
        theirs = ray.get(ray.remote(num_cpus=1)(worker_versions).remote())
        from ..run.runner import versions

        ours = versions()
        if theirs != ours:
            diff = {k: (ours.get(k), theirs.get(k)) for k in ours if ours.get(k) != theirs.get(k)}
            self.close()
            raise ConfigError("--address", f"Ray workers with the driver's versions (driver, worker differ: {diff})",
                              file="command line")

    def close(self) -> None:
        if self._own and self.ray.is_initialized():
            self.ray.shutdown()


def check_executor_args(kind: str, workers: int | None, address: str | None) -> None:
    """Reject bad executor arguments before anything is written."""
    if kind not in EXECUTORS:
        raise ConfigError("--executor", "local or ray", got=kind, has_got=True, file="command line")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise ConfigError("--workers", "a number of workers >= 1", got=workers, has_got=True, file="command line")
    if address and kind != "ray":
        raise ConfigError("--address", "no address with --executor local (it is for --executor ray)",
                          file="command line")
    if kind == "ray":
        try:
            import ray  # noqa: F401
        except ImportError:
            raise ConfigError("--executor", "Ray installed for --executor ray (pip install 'mjfriction[ray]')",
                              file="command line") from None
        if address:
            check_ray_address(address)


def check_ray_address(address: str, timeout: float = 5.0) -> None:
    """A Ray address answers before ``ray.init`` is asked to join it.

    ``ray.init`` retries an address where nothing listens for minutes (the
    GCS reconnect timeout) without a word; here a TCP connection to the
    address's host and port must open within ``timeout`` seconds, or the
    sweep stops with exit 2 before it writes anything. ``auto`` and
    ``local`` are left to Ray (it answers them at once).
    """
    if address in ("auto", "local"):
        return
    hostport = address.split("://", 1)[-1].rstrip("/")
    host, sep, port = hostport.rpartition(":")
    host = host.strip("[]")
    if not sep or not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise ConfigError("--address", "a Ray cluster address host:port (or ray://host:port, auto)", got=address,
                          has_got=True, file="command line")
    import socket

    try:
        with socket.create_connection((host, int(port)), timeout=timeout):
            pass
    except OSError as e:
        raise ConfigError("--address", f"a running Ray cluster at {host}:{port} (connecting failed within "
                          f"{timeout:g} s: {e.strerror or type(e).__name__})", file="command line") from None


def make_executor(kind: str, base_raw: dict, base_path: str, metrics, log_root, *, workers=None,
                  address=None) -> Executor:
    """The executor ``kind`` ("local" or "ray") with the sweep's base scenario handed to its workers."""
    check_executor_args(kind, workers, address)
    if kind == "local":
        return LocalExecutor(base_raw, base_path, metrics, log_root, workers)
    return RayExecutor(base_raw, base_path, metrics, log_root, workers, address)
