"""The CLI's file worker (sinks/file_worker.py): a second process writes run.mcap beside the loop, then the
column sidecar, the Rerun recording and the plot; the files are those one process writes, its errors are the
run's, and a killed run still leaves a finished MCAP."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import foxglove  # noqa: E402, F401 - a core dependency: an import that fails fails the tests
import numpy as np
import pytest
from test_writers import contents  # the sibling module (tests/system is on the path)

from mjfriction import run_scenario
from mjfriction.sinks.file_worker import FileWorker, cores
from mjfriction.sinks.mcap_sink import read_mcap


@pytest.fixture
def worker():
    w = FileWorker.start(min_cores=1)
    assert w is not None
    yield w
    w.close()


def _without_wall_time(summary: dict) -> dict:
    return {k: v for k, v in summary.items() if k not in ("wall_time_s", "realtime_factor")}


@pytest.mark.slow
@pytest.mark.parametrize("name", ["p1_observer", "p2_md"])
def test_the_worker_writes_the_files_one_process_writes(tmp_path, worker, name, monkeypatch):
    """A run with the worker and one without: the same MCAP records (channels, schemas, every message and its
    log time, metadata but the loop's wall time, attachments), the same sidecar arrays and plot bytes, the
    same summary, a Rerun file. The libraries count as not imported here, so the worker writes all of them.
    Mutation caught: a block lost or sent twice, the record the worker builds from its blocks missing the
    "run" record or ordering the columns otherwise than the recorder (the sidecar), a job's arguments
    shifted."""
    monkeypatch.setattr(FileWorker, "libraries_here", staticmethod(lambda: False))
    over = {"run.duration": 12.0}
    one = run_scenario(name, set=over, out=tmp_path / "one")
    two = run_scenario(name, set=over, out=tmp_path / "two", file_worker=worker)
    assert set(one.files) == set(two.files) == {"mcap", "columns", "summary", "rerun", "plot"}
    assert contents(one.files["mcap"]) == contents(two.files["mcap"])
    a, b = np.load(one.files["columns"]), np.load(two.files["columns"])
    assert sorted(a.files) == sorted(b.files)
    for k in a.files:
        if k == "__run__":
            ia, ib = json.loads(str(a[k])), json.loads(str(b[k]))
            ia["metadata"]["run"].pop("wall_time_s"), ib["metadata"]["run"].pop("wall_time_s")
            assert ia["units"] == ib["units"] and ia["order"] == ib["order"] and ia["metadata"] == ib["metadata"]
        else:
            np.testing.assert_array_equal(a[k], b[k])
    assert one.files["plot"].read_bytes() == two.files["plot"].read_bytes()
    assert two.files["rerun"].stat().st_size > 1000
    s1, s2 = (json.loads(r.files["summary"].read_text()) for r in (one, two))
    assert _without_wall_time(s1) == _without_wall_time(s2)


def test_a_worker_that_did_not_start_leaves_the_files_to_the_run(tmp_path):
    """A worker process that ends at its start (a broken environment): the run writes every file itself,
    whole and equal to a run without a worker, and the worker says why it was not used. Mutation caught:
    the run failing on the dead worker's pipe ("run.mcap is incomplete") rather than writing the files."""
    dead = FileWorker(subprocess.Popen([sys.executable, "-c", "import sys; sys.exit(3)"], stdin=subprocess.PIPE,
                                       stdout=subprocess.PIPE))
    try:
        over = {"run.duration": 2.0, "outputs.rerun": False}
        res = run_scenario("p1_pid", set=over, out=tmp_path / "r", file_worker=dead)
        assert res.status == "ok" and set(res.files) == {"mcap", "columns", "summary", "plot"}
        assert dead.failure == "the file worker ended at its start (exit code 3)"
        ref = run_scenario("p1_pid", set=over, out=tmp_path / "ref")
        assert contents(res.files["mcap"]) == contents(ref.files["mcap"])
    finally:
        dead.close()


@pytest.mark.slow
def test_an_error_in_the_worker_is_the_runs(tmp_path, worker):
    """The MCAP's error (its folder missing) is raised in the run at the next block, with its own type; a job
    the worker fails is missing from its results (the run then writes that file itself and reports its
    error). Mutation caught: an error in the worker swallowed (a run reported ok without its MCAP)."""
    sink = worker.mcap_sink(tmp_path / "missing" / "run.mcap", flush_every=1)
    sink.open({"/x": {"t": "s", "x": "m"}}, {"/x": [0, 1]}, {})
    with pytest.raises(FileNotFoundError):
        sink.write_block(np.zeros((1, 2)))
    data = run_scenario("p1_pid", set={"run.duration": 0.2}).data
    assert worker.submit(data, {"plot": (tmp_path / "missing" / "plot.png", "t", None),
                                "rerun": (tmp_path / "run.rrd",)})
    done = worker.results()
    assert "plot" not in done and done["rerun"] == tmp_path / "run.rrd" and (tmp_path / "run.rrd").exists()


_KILLED_RUN = Path(__file__).with_name("killed_run.py")


@pytest.mark.slow
def test_kill_9_of_the_run_leaves_the_worker_to_finish_the_mcap(tmp_path, scenario_path):
    """kill -9 of the run right after sample 537 (flush_every 50): the worker, its pipe closed, finishes
    run.mcap from the blocks it was handed, footer and summary section and all: 500 whole samples, equal to
    an uninterrupted run's. Mutation caught: the worker dying with the run (an MCAP without its footer), or
    a block handed over but not written."""
    out = tmp_path / "run"
    p = subprocess.run([sys.executable, str(_KILLED_RUN), str(scenario_path("p1_pid")), str(out), "537", "50",
                        "worker"],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == -signal.SIGKILL, p.stderr
    pid = int(p.stdout.split()[0])
    deadline = time.monotonic() + 120  # the worker ends once it has closed the file: wait for that, not a time
    while time.monotonic() < deadline:
        try:
            with open(f"/proc/{pid}/stat") as f:
                if f.read().split(")")[-1].split()[0] == "Z":
                    break
        except FileNotFoundError:
            break
        time.sleep(0.05)
    from mcap.reader import make_reader

    with open(out / "run.mcap", "rb") as f:
        assert make_reader(f).get_summary() is not None  # finished: footer and summary section
    d = read_mcap(out / "run.mcap")
    kept = {g: len(v["t"]) for g, v in d.signals.items()}
    assert set(kept.values()) == {500}, kept
    full = run_scenario(scenario_path("p1_pid"), ["run.duration=20.0"], write=False).data
    for g, sig in d.signals.items():
        for name, v in sig.items():
            np.testing.assert_array_equal(v, full.signals[g][name][:500])


@pytest.mark.slow
@pytest.mark.skipif(cores() < 2, reason="the CLI starts the worker where there are two cores")
def test_ctrl_c_to_the_process_group_leaves_whole_files(tmp_path):
    """SIGINT to the whole process group (Ctrl-C in a terminal) while the CLI runs with its worker: the worker
    ignores it, the run stops at the next period and its files are whole (the MCAP with its footer, the
    summary "interrupted"). Mutation caught: the worker killed by the SIGINT (an MCAP without its footer)."""
    out = tmp_path / "r"
    p = subprocess.Popen([sys.executable, "-m", "mjfriction", "run", "p1_observer", "--set", "run.duration=2000",
                          "--out", str(out), "--no-progress"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True, start_new_session=True)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and not (out / "run.mcap").exists():  # the run has started
        time.sleep(0.05)
    while time.monotonic() < deadline and (out / "run.mcap").stat().st_size < 200_000:  # and logs
        time.sleep(0.05)
    os.killpg(p.pid, signal.SIGINT)
    _, err = p.communicate(timeout=300)
    assert p.returncode == 1 and "interrupted" in err and "Traceback" not in err, err
    from mcap.reader import make_reader

    with open(out / "run.mcap", "rb") as f:
        assert make_reader(f).get_summary() is not None
    assert read_mcap(out / "run.mcap").metadata["run"]["status"] == "interrupted"
    assert json.loads((out / "summary.json").read_text())["status"] == "interrupted"
    assert (out / "plot.png").exists() and (out / "run.rrd").exists()


def test_without_a_worker_the_files_are_written_side_by_side_and_an_error_is_raised(tmp_path):
    """A run without a worker writes its files after the loop in threads (``run_jobs``), and a job that failed
    there is done again, alone, so that its error is the run's; the others are written. Mutation caught: a
    failed job left out silently (a run reported ok without its plot)."""
    from mjfriction.run.runner import _write

    data = run_scenario("p1_pid", set={"run.duration": 0.2}).data
    jobs = {"plot": (tmp_path / "missing" / "plot.png", "t", None), "rerun": (tmp_path / "run.rrd",)}
    with pytest.raises(FileNotFoundError):
        _write(tmp_path, data, {"status": "ok"}, jobs)
    assert (tmp_path / "run.rrd").stat().st_size > 0 and (tmp_path / "summary.json").exists()
    files = _write(tmp_path, data, {"status": "ok"}, {"plot": (tmp_path / "plot.png", "t", None)})
    assert files["plot"] == tmp_path / "plot.png" and (tmp_path / "plot.png").stat().st_size > 0
