"""A run that kills itself (SIGKILL) right after sample ``argv[3]``: the kill -9 tests' subject.

``python killed_run.py SCENARIO OUT KILL_AFTER FLUSH_EVERY [worker]``: with ``worker`` the MCAP is written in
a :class:`~mjfriction.sinks.file_worker.FileWorker`, whose pid is printed first.
"""

import os
import signal
import sys

from mjfriction.run import recorder
from mjfriction.run.runner import run_scenario
from mjfriction.sinks.file_worker import FileWorker

_orig, _n = recorder.Recorder.sample, {"k": 0}


def _sample(self, *a):
    _orig(self, *a)
    _n["k"] += 1
    if _n["k"] == int(sys.argv[3]):
        os.kill(os.getpid(), signal.SIGKILL)


recorder.Recorder.sample = _sample
worker = None
if sys.argv[5:] == ["worker"]:
    worker = FileWorker.start(min_cores=1)
    print(worker._proc.pid, flush=True)
run_scenario(sys.argv[1], ["run.duration=20.0", "outputs.flush_every=" + sys.argv[4]], out_dir=sys.argv[2],
             file_worker=worker)
