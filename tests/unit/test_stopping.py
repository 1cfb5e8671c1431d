"""Signals outside a run's loop (run/stopping.py): one clean KeyboardInterrupt, never one lost in an import."""

import importlib
import signal
import sys
import time

import pytest

from mjfriction.run.stopping import Interrupted, signals_raise


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_inside_an_import_is_delivered_once_the_import_is_done(tmp_path, monkeypatch, sig):
    """A signal that arrives while a module is being imported does not interrupt the import (raised there it
    may land in the import lock's weakref callback, where Python prints it as ignored and drops it: seen as
    a traceback and a Ctrl-C that did nothing in a CLI run); it is raised just after, naming the signal.
    Mutation caught: the handler raising wherever it lands (the module half imported, the import raising)."""
    (tmp_path / "mjf_signal_probe.py").write_text(
        f"import signal\nsignal.raise_signal({int(sig)})\ndone = True\n", encoding="utf-8")
    monkeypatch.syspath_prepend(str(tmp_path))
    imported = False
    before = signal.getsignal(signal.SIGINT)  # Python's default, or SIG_IGN in a process started in the background
    with pytest.raises(Interrupted) as e:
        with signals_raise():
            imported = importlib.import_module("mjf_signal_probe").done  # the import ran to its end
            deadline = time.monotonic() + 30
            while time.monotonic() < deadline:  # the signal is delivered again once out of the import
                time.sleep(0.005)
    assert imported and e.value.signal_name == signal.Signals(sig).name
    sys.modules.pop("mjf_signal_probe", None)
    assert signal.getsignal(signal.SIGINT) is before  # the handler the process had, restored


def test_a_signal_outside_an_import_raises_at_once():
    with pytest.raises(Interrupted, match="SIGTERM"):
        with signals_raise():
            signal.raise_signal(signal.SIGTERM)
            time.sleep(5)  # not reached: the handler raises at the next bytecode
