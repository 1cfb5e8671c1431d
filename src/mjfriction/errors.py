"""Error types shared by the package.

`ConfigError` is raised for bad user input (scenario files, ``--set``
overrides, parameter values).  It carries the file, the key path and what was
expected so that the CLI can print one clear line and exit with status 2.
`DivergenceError` is raised by the sampled-data loop when the simulated state
stops being finite; the run's log is kept.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["ConfigError", "DivergenceError", "RunInterrupted", "RunFailed", "where_raised", "close_names", "disk_full"]


class ConfigError(ValueError):
    """Invalid configuration: names the file, the key and what was expected."""

    def __init__(self, key: str, expected: str, *, file: str | None = None, got: object = None,
                 has_got: bool = False, also: tuple[str, ...] = ()):
        self.file = file
        self.key = key
        self.also = tuple(also)  # other keys the error depends on (an override of one of them is to blame)
        self.expected = expected
        self.got = got
        self.has_got = has_got
        super().__init__(self._text())

    def _text(self) -> str:
        where = f"{self.file}: " if self.file else ""
        key = f"key '{self.key}': " if self.key else ""
        got = f" (got {self.got!r})" if self.has_got else ""
        return f"{where}{key}expected {self.expected}{got}"

    def __reduce__(self):  # picklable across worker processes (the default would call __init__ with the text only)
        return (_config_error, (self.key, self.expected, self.file, self.got, self.has_got, self.also))

    def with_file(self, file: str) -> ConfigError:
        """The same error, attributed to ``file`` (if it has no file yet)."""
        if self.file is None:
            return ConfigError(self.key, self.expected, file=file, got=self.got, has_got=self.has_got, also=self.also)
        return self


def _config_error(key, expected, file, got, has_got, also=()) -> ConfigError:
    return ConfigError(key, expected, file=file, got=got, has_got=has_got, also=also)


class DivergenceError(RuntimeError):
    """The simulated state became non-finite (or left its declared bounds)."""

    def __init__(self, time: float, what: str):
        self.time = time
        self.what = what
        super().__init__(f"run diverged at t = {time:.6g} s: {what}")


class RunInterrupted(RuntimeError):
    """The run was stopped by SIGINT/SIGTERM; the log up to ``time`` is kept."""

    def __init__(self, time: float, signal_name: str):
        self.time = time
        self.signal_name = signal_name
        super().__init__(f"run interrupted by {signal_name} at t = {time:.6g} s")


def where_raised(e: BaseException) -> str:
    """``file:line`` of the innermost frame an exception was raised in (the user's part, typically)."""
    import traceback

    frames = traceback.extract_tb(e.__traceback__)
    return f"{Path(frames[-1].filename).name}:{frames[-1].lineno}" if frames else "?"


class RunFailed(RuntimeError):
    """A run that ended in an error of one of its parts (a controller, observer, law or plugin raising or calling
    ``sys.exit``): its log and ``summary.json`` were finished first. ``result`` is the run's
    :class:`~mjfriction.run.runner.RunResult` (status ``"error"``), ``log_dir`` its folder (None when nothing was
    written); the part's exception is the ``__cause__``."""

    def __init__(self, message: str, result):
        self.result = result
        self.log_dir = result.out_dir
        where = f"; log kept in {self.log_dir}" if self.log_dir is not None else ""
        super().__init__(f"{message}{where}")


def close_names(name, names) -> str:
    """``"; did you mean 'x' or 'y'?"`` for a misspelt ``name`` among ``names`` (``""`` where none is close): the
    one hint every unknown-name error gives (a key, a law, a part's type, a metric, a scenario)."""
    import difflib

    if not isinstance(name, str):
        return ""
    close = difflib.get_close_matches(name, [str(n) for n in names], n=2, cutoff=0.7)
    return "; did you mean " + " or ".join(f"'{c}'" for c in close) + "?" if close else ""


def disk_full(e: BaseException | None) -> OSError | None:
    """The ENOSPC or EDQUOT OSError behind ``e`` (itself or one of its causes), or None: a full disk or quota."""
    import errno

    seen = set()
    while e is not None and id(e) not in seen:
        if isinstance(e, OSError) and e.errno in (errno.ENOSPC, errno.EDQUOT):
            return e
        seen.add(id(e))
        e = e.__cause__ or e.__context__
    return None

