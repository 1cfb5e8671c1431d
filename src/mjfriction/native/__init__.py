"""Compiled friction path (Numba): the friction laws, the stick solve and MuJoCo's bias callback.

* :mod:`.memory` -- the one module that turns addresses into arrays and calls MuJoCo's C functions;
* :mod:`.laws` -- each friction law's kernel, transcribed from :mod:`mjfriction.friction` (the
  readable reference) and tested against it bit for bit;
* :mod:`.stick` -- the coupled stick solve of :mod:`mjfriction.friction.stick`;
* :mod:`.callback` -- ``Dispatcher._solve`` of :mod:`mjfriction.injection` as a C callback.

:func:`available` says whether the path can be used here (Numba importable); the injection falls
back to the Python callbacks otherwise, or when a scenario sets ``run.injection = "python"``.
"""

from __future__ import annotations

__all__ = ["available"]


def available() -> bool:
    """Numba and the MuJoCo library are importable (the compiled path can be used)."""
    try:
        from . import callback  # noqa: F401 - compiles or loads the kernels
    except ImportError:
        return False
    return True
