"""Which actuator description a command runs: the one the logs and the parameter files name, never a default.

A log names its servo in its ``motor`` field (BAM's; CSV ``# motor:``), a parameter file in its ``actuator``
field; both are resolved through the shipped descriptions and their aliases
(:func:`mjfriction.actuators.find`). They must agree; a set of logs that names none, where no parameter file
names one either, is refused (every bench has more than one description that could apply). ``--actuator
NAME|FILE`` overrides them all (the command then says which names it overrode).
"""

from __future__ import annotations

from ..actuators.description import Description, find, known_names, same_name
from ..errors import ConfigError
from .logs import MeasuredLog
from .model import BenchModel

__all__ = ["choose_description", "override_note"]


def choose_description(logs: list[MeasuredLog], models: list[tuple[str, BenchModel]],
                       override: Description | None = None) -> Description:
    """The description of ``logs`` and of ``models`` (``(file, model)`` pairs); ``override``: ``--actuator``'s."""
    if override is not None:
        return override
    named: dict[str, tuple[str, str, Description]] = {}  # description name -> (file, key, description)
    for file, m in models:
        d = find(m.actuator.file or m.actuator.name, key="actuator", file=file)
        named.setdefault(d.name, (file, "actuator", d))
    files = [d for _, _, d in named.values()]  # a user's description a parameter file names: the logs' too
    for log in logs:
        if log.motor is not None:
            d = next((f for f in files if same_name(log.motor, f)), None) or find(log.motor, key="motor",
                                                                                    file=log.path)
            named.setdefault(d.name, (log.path, "motor", d))
    if len(named) > 1:
        (f1, k1, d1), (f2, k2, d2) = list(named.values())[:2]
        raise ConfigError(k2, f"the actuator {d1.name} that {f1} names in '{k1}' (logs and parameter files of one "
                          "servo; --actuator NAME|FILE runs them all on one)", got=d2.name, has_got=True, file=f2)
    if not named:
        where = logs[0].path if logs else None
        raise ConfigError("--actuator", f"the servo of these logs, which name none (no 'motor' field; CSV: a "
                          f"'# motor:' line): one of {known_names()}, or a description FILE.toml of your own "
                          "(docs/your-own-servo.md)", file=where)
    return next(iter(named.values()))[2]


def override_note(logs: list[MeasuredLog], models: list[tuple[str, BenchModel]], d: Description) -> str | None:
    """A line saying which names ``--actuator`` overrode (None where every name was ``d``'s already)."""
    others = sorted({lg.motor for lg in logs if lg.motor is not None and not same_name(lg.motor, d)}
                    | {m.actuator.name for _, m in models if m.actuator.name != d.name})
    if not others:
        return None
    return f"--actuator {d.name}: overrides {', '.join(others)} named by the logs or parameter files"
