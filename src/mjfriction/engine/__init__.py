"""mjfriction's friction laws as a native MuJoCo engine plugin, usable by any MuJoCo program.

The library (the C files of this folder, built at install against the installed MuJoCo, :mod:`.build`) registers
the actuator plugin ``mjfriction.friction``: one per frictional joint, its ``<config>`` the law and its
parameters under the scenario's names and units, its internal state the actuator's activation. Documented in
``docs/engine-plugin.md``.

* :func:`load_plugin` -- load the library into this process (once); returns its path, which a C program
  passes to ``mj_loadPluginLibrary``;
* :func:`plugin_config` -- the ``<config>`` keys and values of a law (what the exporter writes);
* :func:`library` -- the library opened with ctypes (its introspection functions and the bare stick solve).
"""

from __future__ import annotations

import ctypes
import threading
from pathlib import Path

from .build import BuildError

__all__ = ["load_plugin", "plugin_config", "library", "PLUGIN", "BuildError", "laws", "engine_serves", "has_kernel"]

PLUGIN = "mjfriction.friction"
"""The registered name of the friction actuator plugin."""

_lock = threading.Lock()
_loaded: Path | None = None
_laws: dict | None = None


def load_plugin() -> str:
    """Load the engine plugin library into this process and return its path (a string).

    Call it once before compiling a model that uses ``mjfriction.friction`` (``MjModel.from_xml_path``,
    ``MjSpec.compile``); later calls return the same path. The library is the one built at install when it
    matches this MuJoCo; otherwise it is built now (:func:`.build.ensure`), which needs a C compiler.

    Raises
    ------
    BuildError
        If no library matches and none can be built (the message says why).
    """
    global _loaded
    with _lock:
        if _loaded is None:
            import mujoco

            from .build import ensure

            path = ensure()
            mujoco.mj_loadPluginLibrary(str(path))
            _hand_over_lapack(ctypes.CDLL(str(path)))
            _loaded = path
        return str(_loaded)


_available: bool | None = None


def engine_serves(friction_laws) -> bool:
    """Whether the engine plugin can carry every one of ``friction_laws``: the library loads here (built, or
    buildable) and each law is a shipped law with a kernel in it (a law written in Python is not)."""
    global _available
    if _available is None:
        try:
            load_plugin()
            _available = True
        except BuildError:
            _available = False
    if not _available:
        return False
    return all(has_kernel(law) for law in friction_laws)


def has_kernel(law) -> bool:
    """Whether ``law`` is a shipped law with a kernel in the library (a law written in Python, even one
    deriving from a shipped class, is not)."""
    return law.name in laws() and type(law).__module__.startswith("mjfriction.friction.")


def _hand_over_lapack(lib: ctypes.CDLL) -> None:
    """Give the library SciPy's LAPACK ``dgesv`` (``scipy.linalg.cython_lapack``, the routine the Python
    reference's ``np.linalg.solve`` calls) for the stuck set's linear system, so that the testbed's coupled
    runs keep their numbers to the last bit; without SciPy the library's own LU serves (about 1e-15 apart)."""
    try:
        from scipy.linalg import cython_lapack
    except ImportError:
        return
    capsule = cython_lapack.__pyx_capi__["dgesv"]
    api = ctypes.pythonapi
    api.PyCapsule_GetName.restype, api.PyCapsule_GetName.argtypes = ctypes.c_char_p, [ctypes.py_object]
    api.PyCapsule_GetPointer.restype = ctypes.c_void_p
    api.PyCapsule_GetPointer.argtypes = [ctypes.py_object, ctypes.c_char_p]
    lib.mjfriction_set_gesv(ctypes.c_void_p(api.PyCapsule_GetPointer(capsule, api.PyCapsule_GetName(capsule))))


def library() -> ctypes.CDLL:
    """The loaded library opened with ctypes (the same handle MuJoCo loaded)."""
    lib = ctypes.CDLL(load_plugin())
    lib.mjfriction_law_name.restype = ctypes.c_char_p
    lib.mjfriction_law_param.restype = ctypes.c_char_p
    lib.mjfriction_servo_key.restype = ctypes.c_char_p
    return lib


def laws() -> dict[str, tuple[int, int, tuple[str, ...]]]:
    """The library's law table: name -> (code, number of states, parameter names in the kernel's order)."""
    global _laws
    if _laws is None:
        lib = library()
        out = {}
        for q in range(lib.mjfriction_law_count()):
            names = tuple(lib.mjfriction_law_param(q, j).decode() for j in range(lib.mjfriction_law_nparam(q)))
            out[lib.mjfriction_law_name(q).decode()] = (lib.mjfriction_law_code(q), lib.mjfriction_law_nstate(q),
                                                        names)
        _laws = out
    return dict(_laws)


def plugin_config(law) -> dict[str, str]:
    """The ``<config>`` of a law for ``mjfriction.friction``: ``law`` and each parameter, numbers written with
    ``repr`` (the shortest text that reads back as the same double). A law without a kernel raises TypeError."""
    table = laws()
    if law.name not in table:
        raise TypeError(f"the law {type(law).__name__} has no kernel in the engine plugin (a law written in "
                        "Python runs through the Python callbacks only)")
    names = table[law.name][2]
    out = {"law": law.name}
    for n in names:
        v = getattr(law, n)
        out[n] = ("true" if v else "false") if isinstance(v, bool) else v if isinstance(v, str) else repr(float(v))
    return out
