"""Sweeps: expansion, validation, local and Ray executors, failures, resume, outputs."""

from __future__ import annotations

import csv
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from mjfriction.errors import ConfigError
from mjfriction.run.runner import run_scenario
from mjfriction.run.scenario import apply_override, validate_raw
from mjfriction.sweep import load_sweep, read_results, run_sweep
from mjfriction.sweep.results import ResultsFile, columns

ROOT = Path(__file__).resolve().parents[2]
BASE = ROOT / "scenarios" / "p1_stickslip_pull.toml"

# Short runs: 4 s simulated, metrics over the last 2 s.
SMALL = f"""
[sweep]
name = "small"
scenario = "{BASE.as_posix()}"
metrics = ["regime", "spring_force_ptp_tail", "stick_fraction_tail", "velocity_ptp_tail"]
{{extra}}

[set]
"run.duration" = {{duration}}
"analysis.tail" = 2.0

[[axis]]
key = "plant.stiffness"
values = {{stiffness}}

[[axis]]
key = "plant.drive_velocity"
range = [0.1, 1.0]
num = 2
scale = "log"

[[plot]]
kind = "map"
x = "plant.drive_velocity"
y = "plant.stiffness"
metric = "spring_force_ptp_tail"

[[plot]]
kind = "line"
x = "plant.drive_velocity"
metric = "velocity_ptp_tail"
"""


def small(tmp_path, stiffness="[3.0, 30.0]", extra="", duration=4.0, name="small.toml") -> Path:
    p = tmp_path / name
    p.write_text(SMALL.format(stiffness=stiffness, extra=extra, duration=duration))
    return p


def strip(rows):
    """Rows without what legitimately differs between executions (timing, log folder)."""
    return [{k: v for k, v in r.items() if k not in ("run_wall_s", "log_dir")} for r in rows]


def test_expansion_order_ids_and_logs(tmp_path):
    sw = load_sweep(small(tmp_path, extra="seeds = [4, 5]"))
    assert len(sw.tasks) == 2 * 2 * 2
    assert [t.index for t in sw.tasks] == list(range(8))
    # grid axes in file order, seeds innermost
    assert [dict(t.overrides)["plant.stiffness"] for t in sw.tasks] == [3.0] * 4 + [30.0] * 4
    assert [t.seed for t in sw.tasks] == [4, 5] * 4
    v = sorted({dict(t.overrides)["plant.drive_velocity"] for t in sw.tasks})
    assert v == pytest.approx([0.1, 1.0], rel=1e-15)
    assert len({t.run_id for t in sw.tasks}) == 8
    assert all(t.log for t in sw.tasks)  # auto: 8 runs <= 20 are all logged
    again = load_sweep(small(tmp_path, extra="seeds = [4, 5]"))
    assert [t.run_id for t in again.tasks] == [t.run_id for t in sw.tasks]
    assert again.fingerprint == sw.fingerprint


def test_random_axes_are_seeded(tmp_path):
    text = small(tmp_path).read_text().replace(
        'range = [0.1, 1.0]\nnum = 2\nscale = "log"', 'sample = "loguniform"\nlow = 0.1\nhigh = 1.0')
    text = text.replace('[set]', 'samples = 5\nsample_seed = 7\nlogs = "none"\nlog_runs = [3]\n\n[set]')
    text = text.replace('kind = "map"\nx = "plant.drive_velocity"\ny = "plant.stiffness"',
                        'kind = "map"\nx = "plant.stiffness"\ny = "plant.drive_velocity"')
    p = tmp_path / "rand.toml"
    p.write_text(text)
    a, b = load_sweep(p), load_sweep(p)
    va = [dict(t.overrides)["plant.drive_velocity"] for t in a.tasks]
    assert len(a.tasks) == 2 * 5 and va == [dict(t.overrides)["plant.drive_velocity"] for t in b.tasks]
    assert all(0.1 <= x <= 1.0 for x in va) and len(set(va)) == 5  # the same 5 draws for each stiffness
    assert [t.log for t in a.tasks] == [i == 3 for i in range(10)]
    p.write_text(text.replace("sample_seed = 7", "sample_seed = 8"))
    assert [dict(t.overrides)["plant.drive_velocity"] for t in load_sweep(p).tasks] != va


@pytest.mark.parametrize("edit, key", [
    (lambda s: s.replace('"regime"', '"regim"'), "sweep.metrics[0]"),
    (lambda s: s.replace('key = "plant.stiffness"', 'key = "plant.stifness"'), "axis[0].key"),
    (lambda s: s.replace('key = "plant.stiffness"', 'key = "outputs.mcap"'), "axis[0].key"),
    (lambda s: s.replace("num = 2", "num = 0"), "axis[1].num"),
    (lambda s: s.replace('range = [0.1, 1.0]', 'range = [0.0, 1.0]'), "axis[1].range"),
    (lambda s: s.replace('\ny = "plant.stiffness"', '\ny = "plant.damping"'), "plot[0].y"),
    (lambda s: s.replace('"analysis.tail" = 2.0', '"analysis.tail" = -2.0'), "set.analysis.tail"),
    (lambda s: s.replace('[[axis]]\nkey = "plant.drive_velocity"', '[[axis]]\nkey = "plant.stiffness"'), "axis[1].key"),
])
def test_bad_sweep_files_name_file_and_key(tmp_path, edit, key):
    p = tmp_path / "bad.toml"
    p.write_text(edit(small(tmp_path).read_text()))
    with pytest.raises(ConfigError) as e:
        load_sweep(p)
    assert e.value.key == key and e.value.file == str(p), str(e.value)


@pytest.mark.slow
def test_local_sweep_records_failures_and_goes_on(tmp_path):
    # -1 is out of range (invalid); 1e8 N/m makes the 1 ms explicit step unstable (diverged).
    sw = load_sweep(small(tmp_path, stiffness="[3.0, -1.0, 1e8]", extra='logs = "none"'))
    res = run_sweep(sw, workers=2, out_dir=tmp_path / "out", progress=False)
    assert res.status == "complete" and len(res.rows) == 6 and res.ran == 6
    by_k = {}
    for r in res.rows:
        by_k.setdefault(r["plant.stiffness"], []).append(r)
    assert {r["status"] for r in by_k[3.0]} == {"ok"}
    assert {r["status"] for r in by_k[-1.0]} == {"invalid"}
    assert all("plant.stiffness" in r["message"] and "> 0" in r["message"] for r in by_k[-1.0])
    assert {r["status"] for r in by_k[1e8]} == {"diverged"}
    assert all("diverged" in r["message"] for r in by_k[1e8])
    assert all(r["spring_force_ptp_tail"] is None for r in by_k[-1.0])
    # a worker's metrics are those of the same run made directly, bit for bit
    r0 = by_k[3.0][0]
    raw = dict(sw.base_raw)
    for k, v in sw.tasks[r0["index"]].overrides:
        apply_override(raw, k, v)
    direct = run_scenario(validate_raw(raw, sw.base.path), write=False)
    for m in sw.info.metrics:
        assert r0[m] == direct.summary[m], m
    assert res.rows[0]["log_dir"] == "" and not (tmp_path / "out" / "runs").exists()


@pytest.mark.slow
def test_outputs_parquet_summary_plots(tmp_path):
    sw = load_sweep(small(tmp_path, extra="seeds = [0, 1]\nlog_runs = [0]\nlogs = \"none\""))
    res = run_sweep(sw, workers=1, out_dir=tmp_path / "out", progress=False)
    out = tmp_path / "out"
    rows = read_results(out / "results.csv")
    assert strip(rows) == strip(res.rows) and len(rows) == 8
    assert read_results(out) == rows  # the folder too (was: IsADirectoryError)
    with pytest.raises(ConfigError, match="results.csv"):
        read_results(tmp_path)
    assert (Path(rows[0]["log_dir"]) / "run.mcap").is_file() and rows[1]["log_dir"] == ""
    import pyarrow.parquet as pa  # installed with the tests (.[test,ray])
    table = pa.read_table(out / "results.parquet").to_pylist()
    assert strip(table) == strip(rows)
    for key in ("plot_0", "plot_1"):
        assert res.files[key].stat().st_size > 10_000
    with open(out / "summary.csv", newline="") as f:
        summ = list(csv.DictReader(f))
    assert len(summ) == 4 and {s["runs"] for s in summ} == {"2"}
    # no sensor noise in this model: both seeds give the same numbers, so the spread is 0
    assert {float(s["spring_force_ptp_tail_std"]) for s in summ} == {0.0}
    md = (out / "summary.md").read_text()
    assert "| plant.stiffness | plant.drive_velocity | runs | ok |" in md


@pytest.mark.slow
def test_resume_neither_loses_nor_redoes(tmp_path):
    sw = load_sweep(small(tmp_path, extra='logs = "none"'))
    out = tmp_path / "out"
    first = run_sweep(sw, workers=1, out_dir=out, progress=False, max_runs=3)
    assert first.status == "interrupted" and first.ran == 3
    before = (out / "results.csv").read_bytes()
    second = run_sweep(load_sweep(sw.path), workers=1, out_dir=out, progress=False)
    assert second.status == "complete" and second.skipped == 3 and second.ran == 1
    after = (out / "results.csv").read_bytes()
    assert after.startswith(before)  # earlier rows untouched
    rows = read_results(out / "results.csv")
    assert sorted(r["index"] for r in rows) == [0, 1, 2, 3]
    third = run_sweep(load_sweep(sw.path), workers=1, out_dir=out, progress=False)
    assert third.ran == 0 and third.skipped == 4 and (out / "results.csv").read_bytes() == after
    # another sweep into the same folder is refused
    other = load_sweep(small(tmp_path, stiffness="[3.0, 31.0]", extra='logs = "none"', name="other.toml"))
    with pytest.raises(ConfigError, match="another sweep"):
        run_sweep(other, out_dir=out, progress=False)


def test_cut_line_is_dropped_on_recovery(tmp_path):
    sw = load_sweep(small(tmp_path))
    cols = columns(sw)
    f = ResultsFile(tmp_path / "r.csv", cols)
    f.append({c: 1 for c in cols} | {"run_id": "a", "status": "ok", "message": "m,with \"comma\""})
    f.close()
    with open(tmp_path / "r.csv", "a") as g:
        g.write("1,b,3.0,0.1,0,ok")  # a kill in the middle of a line
    again = ResultsFile(tmp_path / "r.csv", cols)
    assert [r["run_id"] for r in again.rows] == ["a"] and again.rows[0]["message"] == "m,with \"comma\""
    again.close()
    assert (tmp_path / "r.csv").read_text().endswith("\n")


@pytest.mark.slow
def test_sigterm_then_same_command_resumes(tmp_path):
    """Kill the CLI after some runs with SIGTERM; the same command finishes the rest."""
    p = small(tmp_path, stiffness="[3.0, 5.0, 10.0, 30.0]", extra='logs = "none"', duration=20.0)
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "mjfriction", "sweep", str(p), "--workers", "1", "--out", str(out), "--no-progress"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    results = out / "results.csv"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        if results.exists() and len(results.read_text().splitlines()) >= 1 + 2:
            break
        time.sleep(0.05)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 1, err
    assert "resume" in err
    kept = read_results(results)
    assert 2 <= len(kept) < 8
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert f"{len(kept)} were already done" in done.stdout
    rows = read_results(results)
    assert sorted(r["index"] for r in rows) == list(range(8))
    assert len({r["run_id"] for r in rows}) == 8
    for r in kept:  # rows recorded before the kill are kept as they were (mutation caught: a resume that reruns them)
        assert strip([r]) == strip([next(x for x in rows if x["run_id"] == r["run_id"])])


@pytest.mark.slow
def test_ray_matches_local_bit_for_bit(tmp_path):
    import ray as _ray  # noqa: F401 - installed with the tests (.[test,ray]): an import that fails fails the test
    p = small(tmp_path, stiffness="[3.0, -1.0, 30.0]", extra='logs = "none"')
    local = run_sweep(load_sweep(p), executor="local", workers=2, out_dir=tmp_path / "local", progress=False)
    ray = run_sweep(load_sweep(p), executor="ray", workers=2, out_dir=tmp_path / "ray", progress=False)
    assert ray.status == local.status == "complete"
    assert strip(ray.rows) == strip(local.rows)
    assert [r["status"] for r in ray.rows].count("invalid") == 2
    oks = [r for r in ray.rows if r["status"] == "ok"]
    assert len(oks) == 4 and all(np.isfinite(r["spring_force_ptp_tail"]) for r in oks)


def test_cli_sweep_errors_write_nothing(tmp_path, monkeypatch, capsys):
    from mjfriction.cli import main

    monkeypatch.chdir(tmp_path)
    assert main(["sweep", str(tmp_path / "missing.toml")]) == 2
    p = small(tmp_path)
    assert main(["sweep", str(p), "--workers", "0"]) == 2
    assert "--workers" in capsys.readouterr().err
    assert main(["sweep", str(p), "--address", "1.2.3.4:6379"]) == 2  # an address needs --executor ray
    assert "--address" in capsys.readouterr().err
    assert not (tmp_path / "runs").exists()


def test_stickslip_map_corners_regression(scenario_path):
    """Short form of the shipped map: its slow, soft corner sticks and slips, its fast corner slides steadily.

    The reference amplitude 5.197 N is this testbed's own full-map value (docs/sweeps.md), a regression check;
    the steady corner is beyond the linear-stability bound c + F'(v) = 0 (0.122 m/s) as it must be.
    """
    base = scenario_path("p1_stickslip_pull")
    slow = run_scenario(base, ["plant.stiffness=1.0", "plant.drive_velocity=0.1"], write=False)
    fast = run_scenario(base, ["plant.stiffness=1.0", "plant.drive_velocity=2.0"], write=False)
    assert slow.summary["regime"] == "stick-slip"
    assert slow.summary["spring_force_ptp_tail"] == pytest.approx(5.197, abs=0.01)
    assert fast.summary["regime"] == "steady sliding"
    assert fast.summary["velocity_ptp_tail"] < 0.01 * 2.0


def crash_on_index_1(task):
    """Worker function for the crash test (importable by the spawned workers)."""
    if task.index == 1:
        os._exit(3)  # as a segfault would: the process is gone without a word
    from mjfriction.sweep.executors import _run_local

    return _run_local(task)


@pytest.mark.slow
def test_worker_crash_is_recorded_and_the_rest_runs(tmp_path):
    from mjfriction.sweep.executors import LocalExecutor

    sw = load_sweep(small(tmp_path, extra='logs = "none"'))
    ex = LocalExecutor(sw.base_raw, sw.base.path, sw.info.metrics, None, workers=2, fn=crash_on_index_1)
    try:
        rows = sorted(ex.run(sw.tasks), key=lambda r: r["index"])
    finally:
        ex.close()
    assert [r["index"] for r in rows] == [0, 1, 2, 3]
    assert [r["status"] for r in rows] == ["ok", "error", "ok", "ok"]
    assert "worker process died" in rows[1]["message"]


def test_results_cells_round_trip_exactly():
    """results.csv reads back what was written: a resumed sweep's report sees the same rows (booleans included)."""
    from mjfriction.sweep.results import _cell, parse_cell

    for v in (True, False, 3, 0.1 + 0.2, "aec2", None):
        back = parse_cell(_cell(v))
        assert back == v and type(back) is type(v), (v, back)


@pytest.mark.slow
def test_workers_die_with_a_killed_driver(tmp_path):
    """kill -9 of the sweep driver: its worker processes end within seconds (no orphans holding its stdout).

    Mutation caught: the workers' parent watch left out (they would run their task and idle for good)."""
    p = small(
        tmp_path, stiffness="[3.0, 5.0, 10.0, 30.0]", extra='logs = "none"', duration=400.0
    )  # runs of ~25 s: the workers are busy when the driver dies
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "mjfriction", "sweep", str(p), "--workers", "2", "--out", str(out), "--no-progress"]
    log = open(tmp_path / "driver.err", "w")
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=log)
    deadline = time.monotonic() + 60
    workers: list[int] = []
    while time.monotonic() < deadline and not workers:
        r = subprocess.run(["ps", "-ww", "-o", "pid=,args=", "--ppid", str(proc.pid)], capture_output=True, text=True)
        workers = [int(line.split()[0]) for line in r.stdout.splitlines() if "spawn_main" in line
                   and "resource_tracker" not in line]
        time.sleep(0.1)
    assert workers, f"the driver (exit {proc.poll()}) did not start its workers: " + \
        (tmp_path / "driver.err").read_text()[-1000:]
    proc.kill()
    proc.wait(timeout=10)
    deadline = time.monotonic() + 10
    alive = workers
    while alive and time.monotonic() < deadline:
        alive = [w for w in alive if os.path.exists(f"/proc/{w}") and "Z" not in _state(w)]
        time.sleep(0.1)
    assert not alive, f"workers {alive} outlived their driver"


def _state(pid: int) -> str:
    try:
        return open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()[0]
    except OSError:
        return "gone"


def _catches_sigterm(pid: int, timeout: float = 120.0) -> bool:
    """Wait (polling /proc, up to ``timeout`` s) until process ``pid`` has a SIGTERM handler installed
    (``SigCgt`` in /proc/PID/status): before it, Python's start-up, a signal kills it with no chance to
    clean up, whatever the program does. False if it ended or the wait timed out."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            status = open(f"/proc/{pid}/status").read()
        except OSError:
            return False
        line = next((ln for ln in status.splitlines() if ln.startswith("SigCgt:")), "SigCgt: 0")
        if int(line.split()[1], 16) & (1 << (signal.SIGTERM - 1)):
            return True
        time.sleep(0.01)
    return False


def _descendants(pid: int) -> dict[int, str]:
    """Every living descendant of ``pid`` (from /proc), with its command name."""
    children: dict[int, list[int]] = {}
    names = {}
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                stat = open(f"/proc/{d}/stat").read()
            except OSError:
                continue
            name, rest = stat[stat.index("(") + 1:stat.rindex(")")], stat.rsplit(")", 1)[1].split()
            children.setdefault(int(rest[1]), []).append(int(d))
            names[int(d)] = name
    out, todo = {}, [pid]
    while todo:
        for c in children.get(todo.pop(), []):
            out[c] = names[c]
            todo.append(c)
    return out


@pytest.mark.slow
def test_ray_workers_and_raylet_die_with_a_killed_driver(tmp_path):
    """kill -9 of a driver that started its own Ray instance: the Ray task workers, the raylet and the GCS
    end within 30 s (Ray fate-shares them with the driver). Ray's two per-node agents (dashboard and
    runtime-env) are not checked here: they exit on their own about 60-90 s later, when their raylet watch
    gives up reporting to the dead GCS (measured with Ray 2.61)."""
    import ray  # noqa: F401 - installed with the tests (.[test,ray]): an import that fails fails the test
    p = small(tmp_path, stiffness="[3.0, 5.0, 10.0, 30.0]", extra='logs = "none"', duration=400.0)
    cmd = [sys.executable, "-m", "mjfriction", "sweep", str(p), "--executor", "ray", "--workers", "2",
           "--out", str(tmp_path / "out"), "--no-progress"]
    log = open(tmp_path / "driver.err", "w")
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=log)
    deadline = time.monotonic() + 120
    tree: dict[int, str] = {}
    while time.monotonic() < deadline and "ray::execute" not in tree.values() and proc.poll() is None:
        tree = _descendants(proc.pid)
        time.sleep(0.2)
    assert "ray::execute" in tree.values(), f"the driver (exit {proc.poll()}) started no Ray task: " + \
        (tmp_path / "driver.err").read_text()[-1000:]
    watched = {k: v for k, v in tree.items() if v not in ("ray::DashboardA", "ray::RuntimeEnv")}  # comm: 15 chars
    assert {"raylet", "gcs_server"} <= set(watched.values()), watched
    proc.kill()
    proc.wait(timeout=10)
    deadline = time.monotonic() + 30
    alive = list(watched)
    while alive and time.monotonic() < deadline:
        alive = [w for w in alive if os.path.exists(f"/proc/{w}") and "Z" not in _state(w)]
        time.sleep(0.2)
    assert not alive, f"Ray processes {[watched[a] for a in alive]} outlived their driver"


@pytest.mark.slow
def test_random_signals_never_corrupt_a_sweep(tmp_path):
    """SIGINT to the whole process group (as Ctrl-C in a terminal) or SIGTERM to the driver, at random
    moments (start-up, runs, post-processing), five times into one folder, then the same command once more:
    no traceback; exit 1 naming the signal (or 0 if the sweep was done); results.csv is whole lines after
    every stop, no worker outlives its driver; the rows at the end are those of an uninterrupted sweep,
    each once. Mutation caught: a signal raised as an exception inside ResultsFile.append (a cut line the
    next resume drops, a run redone) or a stop flag the executor never reads (the sweep runs to the end)."""
    p = small(tmp_path, stiffness="[3.0, 5.0, 10.0, 30.0]", extra='logs = "none"', duration=4.0)
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "mjfriction", "sweep", str(p), "--workers", "2", "--out", str(out), "--no-progress"]
    rng = np.random.default_rng(3)
    stopped = mid = 0
    for i in range(5):
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                start_new_session=True)
        # the random moment counts from the command's own handler being in place (an event, not a time: on a
        # busy machine Python's start-up alone can outlast a fixed wait, and a signal then kills it bare)
        assert _catches_sigterm(proc.pid), "the sweep command never installed its SIGTERM handler"
        wait = float(rng.uniform(0.0, 3.5))
        if i == 0:  # the first stop in the middle by an event, not a time (a busy machine may still be starting)
            deadline = time.monotonic() + 120.0
            while time.monotonic() < deadline and proc.poll() is None and not (
                    (out / "results.csv").exists() and (out / "results.csv").read_bytes().count(b"\n") >= 2):
                time.sleep(0.01)
        else:
            time.sleep(wait)
        tree = _descendants(proc.pid)
        if i % 2 == 0:
            os.killpg(proc.pid, signal.SIGINT)
        else:
            proc.send_signal(signal.SIGTERM)
        out_text, err = proc.communicate(timeout=120)
        assert "Traceback" not in err, err
        finished = "8 of 8 runs recorded" in out_text
        # a signal that lands after the command returned (the interpreter's exit, the handlers restored) ends it
        # by the default action, -15 or -2: allowed only when the sweep had finished and said so (seen once in a
        # fresh-clone CI run: SIGINT to the group just after "8 of 8 runs recorded")
        assert proc.returncode in (0, 1) or (proc.returncode in (-signal.SIGTERM, -signal.SIGINT) and finished), \
            (proc.returncode, out_text, err)
        if proc.returncode == 1 and not finished:
            stopped += 1
            assert f"interrupted by {'SIGINT' if i % 2 == 0 else 'SIGTERM'}" in err, err
        if (out / "results.csv").exists():
            assert (out / "results.csv").read_bytes().endswith(b"\n")
        if proc.returncode == 1 and (out / "results.csv").exists():
            # it stopped, not ran on to the end -- unless the signal came after the last run (post-processing:
            # a legitimate stop with every row recorded), which a fast machine reaches within the random wait
            rows = len(read_results(out / "results.csv"))
            assert rows <= 8
            mid += rows < 8
        deadline = time.monotonic() + 60.0  # the workers die with their driver within 0.2 s (executors._die_with);
        alive = list(tree)                   # wait for that event, generously, not for a fixed time
        while alive and time.monotonic() < deadline:
            alive = [w for w in alive if os.path.exists(f"/proc/{w}") and "Z" not in _state(w)]
            time.sleep(0.05)
        assert not alive, f"orphans: {alive}"
    assert stopped >= 2 and mid >= 1  # the random moments did stop sweeps, at least one in the middle
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    rows = read_results(out / "results.csv")
    ref = run_sweep(load_sweep(p), workers=2, out_dir=tmp_path / "ref", progress=False)
    assert len(rows) == 8 and strip(rows) == strip(ref.rows)


@pytest.mark.slow
def test_seeds_on_a_scenario_with_no_random_part_are_said(tmp_path, capsys):
    """Two seeds of the noise-free stick-slip wagon: the sweep says on stderr and in summary.md that they give
    the same run (was: identical rows, std 0, silently); with a sensor's noise on, it says nothing. A study of
    run.seed on a noise-free scenario is refused naming study.key. Mutation caught: the note given whatever the
    sensors, a study of seeds run as if they differed."""
    from mjfriction.cli import main
    from mjfriction.run.scenario import load_scenario

    sw = load_sweep(small(tmp_path, stiffness="[3.0]", extra="seeds = [4, 5]"))
    assert len(sw.notes) == 1 and "same run" in sw.notes[0]
    noisy = tmp_path / "noisy.toml"
    noisy.write_text(SMALL.format(stiffness="[3.0]", extra="seeds = [4, 5]", duration=4.0).replace(
        '"analysis.tail" = 2.0', '"analysis.tail" = 2.0\n"sensors.x.noise_std" = 1e-4'))
    assert load_sweep(noisy).notes == ()
    assert main(["sweep", str(tmp_path / "small.toml"), "--out", str(tmp_path / "o"), "--no-progress"]) == 0
    assert "same run" in capsys.readouterr().err
    assert "same run" in (tmp_path / "o" / "summary.md").read_text()
    with pytest.raises(ConfigError, match="study.key"):
        load_scenario(str(ROOT / "scenarios" / "p1_pid.toml"), ['study.key="run.seed"', "study.values=[1.0, 2.0]",
                                                              'sensors.x.noise_std=0.0'])


def test_the_same_point_of_two_sweeps_has_two_run_ids(tmp_path):
    """A run's id hashes its base scenario too: the same axis point and seed under two different [set] tables
    has two ids (was: equal across sweeps), and the same sweep loaded twice the same ids (resume). Mutation
    caught: the base left out of the hash."""
    a = load_sweep(small(tmp_path, stiffness="[3.0]"))
    b = load_sweep(small(tmp_path, stiffness="[3.0]", duration=5.0, name="other.toml"))
    assert [t.run_id for t in a.tasks] == [t.run_id for t in load_sweep(small(tmp_path, stiffness="[3.0]")).tasks]
    assert not {t.run_id for t in a.tasks} & {t.run_id for t in b.tasks}
