"""Where the package finds its models and scenarios (source checkout or installed wheel)."""

from __future__ import annotations

import contextlib
import fcntl
import os
import re
from dataclasses import dataclass
from pathlib import Path

from .errors import ConfigError, close_names

__all__ = ["models_dir", "scenarios_dir", "model_xml", "check_name", "check_output_dir", "output_lock", "OutputFolder",
           "LOCK_NAME",
           "shipped", "resolve_file", "repo_docs_dir", "repo_data_dir"]

LOCK_NAME = ".mjfriction.lock"
"""The lock file of an output folder (held with ``flock`` while a run or sweep writes the folder)."""

_PKG = Path(__file__).resolve().parent
_NAME = re.compile(r"[A-Za-z0-9_+=.-]+")


def _data(name: str) -> Path:
    checkout = _PKG.parent.parent / name  # src/mjfriction -> repository root
    if checkout.is_dir():
        return checkout
    return _PKG / "_data" / name


def repo_docs_dir() -> Path | None:
    """The checkout's ``docs/`` (``None`` in an installed wheel, which has no docs to update)."""
    d = _PKG.parent.parent / "docs"
    return d if d.is_dir() and (_PKG.parent.parent / "pyproject.toml").is_file() else None


def repo_data_dir() -> Path | None:
    """The checkout's ``data/`` (measured logs kept with the repository, not in the wheel; ``None`` elsewhere)."""
    d = _PKG.parent.parent / "data"
    return d if d.is_dir() and (_PKG.parent.parent / "pyproject.toml").is_file() else None


def check_name(name: str, key: str) -> None:
    """A name (of a scenario or sweep: the default output folder) is a name, never a path."""
    if not _NAME.fullmatch(name) or name in (".", ".."):
        raise ConfigError(key, "a name of letters, digits and . _ + = - (not a path: no / or \\, not . or ..)",
                          got=name, has_got=True)


def check_output_dir(path: str | Path, key: str = "--out") -> Path:
    """``path`` as an output folder this process can create or write, or a ConfigError (nothing created)."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise ConfigError(key, "a folder (this is an existing file)", got=str(p), has_got=True)
    probe = p
    while not probe.exists():
        probe = probe.parent
    if not probe.is_dir():
        raise ConfigError(key, f"a folder path (its parent '{probe}' is a file)", got=str(p), has_got=True)
    if not os.access(probe, os.W_OK | os.X_OK):
        raise ConfigError(key, f"a folder this user can write ('{probe}' is not writable)", got=str(p), has_got=True)
    return p


@dataclass(frozen=True)
class OutputFolder:
    """An output folder, checked once (:func:`check_output_dir`) where it enters: the CLI, or the runner for
    a path given to the Python API. Passed on in place of the path, nobody checks it again."""

    path: Path
    key: str = "--out"

    @classmethod
    def of(cls, path: str | Path | OutputFolder, key: str = "--out") -> OutputFolder:
        """``path`` as a checked folder (an :class:`OutputFolder` is returned as it is)."""
        return path if isinstance(path, OutputFolder) else cls(check_output_dir(path, key), key)

    def child(self, name: str) -> OutputFolder:
        """The sub-folder ``name`` (a study's variant), checked (a file of that name is refused)."""
        return OutputFolder.of(self.path / name, self.key)

    def lock(self):
        """:func:`output_lock` of this folder (it is created if it is not there)."""
        return output_lock(self.path, self.key)


@contextlib.contextmanager
def output_lock(path: Path, key: str = "--out"):
    """Hold ``path``'s lock while the block writes the folder; a second writer gets a ConfigError.

    The lock is an advisory ``flock`` on ``<path>/.mjfriction.lock``; the kernel releases it when the
    process ends, however it ends (kill -9 included), so a stale lock file never blocks a later run. The file
    is removed when the block ends (a folder a run finished holds the run's files only); a writer that locked
    a file removed meanwhile locks the new one instead.
    """
    created = not path.exists()
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as e:  # a path the checks could not rule out (/proc/x: writable for root, yet no folder)
        raise ConfigError(key, f"a folder that can be created ({e.strerror})", got=str(path), has_got=True) from None
    lock = path / LOCK_NAME
    fd = _locked(lock, key, path)
    try:
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        try:
            yield path
        except BaseException:  # refused before writing anything (e.g. a Ray cluster not joined): leave no trace
            if [p.name for p in path.iterdir()] == [LOCK_NAME]:
                lock.unlink(missing_ok=True)
                if created:
                    path.rmdir()
            raise
        lock.unlink(missing_ok=True)  # still held: a writer waiting on this file retries on the new one
    finally:
        os.close(fd)  # closing the descriptor releases the lock


def _locked(lock: Path, key: str, path: Path) -> int:
    """A descriptor of ``lock`` holding its ``flock``, the file still the one at that path (not one a finished
    writer removed after this process opened it); a ConfigError where another process holds it."""
    while True:
        fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = os.pread(fd, 64, 0).decode(errors="replace").strip() or "?"
            os.close(fd)
            raise ConfigError(key, f"a folder no other run or sweep is writing (process {holder} holds it)",
                              got=str(path), has_got=True) from None
        try:
            same = os.fstat(fd).st_ino == os.stat(lock).st_ino
        except FileNotFoundError:
            same = False
        if same:
            return fd
        os.close(fd)


def models_dir() -> Path:
    """Folder holding one sub-folder per model."""
    return _data("models")


def scenarios_dir() -> Path:
    """Folder holding the shipped scenario files."""
    return _data("scenarios")


def model_xml(name: str) -> Path:
    """Path of the MJCF of model ``name`` (``models/<name>/<name>.xml``)."""
    return models_dir() / name / f"{name}.xml"


def shipped(name: str) -> Path | None:
    """The shipped scenario or sweep file called ``name`` (``<name>`` or ``<name>.toml``), or ``None``."""
    if not name or "/" in name or "\\" in name or name in (".", ".."):
        return None
    p = scenarios_dir() / (name if name.endswith(".toml") else f"{name}.toml")
    return p if p.is_file() else None


def did_you_mean(arg: str) -> str:
    """``"; did you mean 'p1_observer'?"`` for a misspelt shipped name (``""`` when nothing is close)."""
    name = Path(arg).name.removesuffix(".toml")
    return close_names(name, sorted(p.stem for p in scenarios_dir().glob("*.toml")))


def resolve_file(arg: str | Path) -> Path:
    """A scenario or sweep argument: an existing file as given, else the shipped file of that name (from any
    folder, an installed wheel included), else the path as given (its loader then names it as missing)."""
    p = Path(arg)
    if p.is_file():
        return p
    return shipped(str(arg)) or p
