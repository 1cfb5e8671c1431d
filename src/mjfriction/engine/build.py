"""Building the engine plugin library: its C files compiled against the installed MuJoCo wheel.

The wheel ships what a plugin needs (``mujoco.HEADERS_DIR`` with ``mjplugin.h``, and ``libmujoco.so.*`` beside
the bindings), so the build is one compiler call over the files of :data:`SOURCES` (laid out as MuJoCo's own
``plugin/actuator``: ``plugin.h`` says which file holds what). It runs at install (the hatch build hook
``hatch_build.py``, for ``pip install`` and ``pip install -e``) and again, on first use, wherever the library
found does not match these sources and this MuJoCo (:func:`ensure`): the library is linked to one MuJoCo release
by its soname, so a library built for another release would not load.

Flags: ``-O2`` without fast-math, and ``-ffp-contract=off`` so no compiler fuses a multiply and an add (the
kernels must give the doubles of the Python reference, which rounds each operation); ``-fvisibility=hidden``, so
that only the functions marked ``MJF_API`` leave the library (an internal ``solve`` or ``step`` can bind to no
other library's symbol).
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import sys
import sysconfig
import tempfile
from pathlib import Path

__all__ = ["SOURCES", "LIBRARY_NAME", "LIBRARY_DIR", "build", "ensure", "stamp", "BuildError"]

HERE = Path(__file__).parent
SOURCES = tuple(HERE / f for f in ("config.c", "laws.c", "stick.c", "actuator.c", "friction.c", "firmware.c",
                                   "servo.c", "bench.c", "register.c"))
"""The library's C files, compiled in one call."""
HEADERS = (HERE / "plugin.h", HERE / "generated" / "params.h")
"""What they include: the internals' header and the tables written from the Python declarations (:mod:`.tables`)."""
LIBRARY_NAME = "libmjfriction_plugin" + (".dylib" if sys.platform == "darwin" else ".so")
LIBRARY_DIR = Path(__file__).with_name("lib")
"""Where the install puts the library: a folder that is not a package, so no module walk takes the shared
library for an extension module."""
FLAGS = ["-O2", "-std=c11", "-fPIC", "-shared", "-ffp-contract=off", "-fno-fast-math", "-fvisibility=hidden", "-Wall",
         "-Wno-unused-function"]


class BuildError(RuntimeError):
    """The plugin library could not be built (no C compiler, or the compiler failed): one line saying why."""


def _mujoco():
    import mujoco

    return mujoco


def _libmujoco(mujoco) -> Path:
    folder = Path(mujoco.__file__).parent
    found = sorted(folder.glob("libmujoco.so.*")) + sorted(folder.glob("libmujoco*.dylib"))
    if not found:
        raise BuildError(f"the MuJoCo library beside the bindings ({folder}/libmujoco.so.*) was not found")
    return found[0]


def stamp() -> dict:
    """What a library must have been built from to be used here: this source's digest and this MuJoCo."""
    mujoco = _mujoco()
    sources = b"".join(f.read_bytes() for f in (*SOURCES, *HEADERS))
    digest = hashlib.sha256(sources + " ".join(FLAGS).encode()).hexdigest()
    return {"source_sha256": digest, "mujoco": mujoco.__version__,
            "libmujoco": _libmujoco(mujoco).name}


def _compiler() -> list[str]:
    for name in (os.environ.get("CC"), sysconfig.get_config_var("CC"), "cc", "gcc", "clang"):
        if name:
            exe = shutil.which(name.split()[0])
            if exe:
                return [exe, *name.split()[1:]]
    raise BuildError("no C compiler found (set CC, or install gcc or clang: the engine plugin is compiled against "
                     "the installed MuJoCo)")


def build(out_dir: str | Path) -> Path:
    """Compile the library into ``out_dir`` (atomically: a temporary file renamed) with its stamp beside it
    (``<library>.json``); returns the library's path. Raises :class:`BuildError`."""
    mujoco = _mujoco()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    lib = _libmujoco(mujoco)
    target = out_dir / LIBRARY_NAME
    fd, tmp = tempfile.mkstemp(prefix=".build-", suffix=LIBRARY_NAME, dir=out_dir)
    os.close(fd)
    cmd = [*_compiler(), *FLAGS, f"-I{Path(mujoco.HEADERS_DIR).parent}", f"-I{HERE}", *map(str, SOURCES), "-o", tmp,
           f"-L{lib.parent}", f"-l:{lib.name}" if sys.platform != "darwin" else f"{lib}",
           f"-Wl,-rpath,$ORIGIN/../../mujoco:{lib.parent}", "-lm", "-lpthread"]  # the wheel's layout, then here
    try:
        r = subprocess.run(cmd, capture_output=True, text=True, check=False)
        if r.returncode != 0:
            raise BuildError(f"compiling the engine plugin failed: {' '.join(cmd)}\n{r.stderr.strip()}")
        os.replace(tmp, target)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    side = target.with_name(target.name + ".json")
    side.with_suffix(".tmp").write_text(json.dumps(stamp(), indent=2) + "\n", encoding="utf-8")
    os.replace(side.with_suffix(".tmp"), side)
    return target


def _current(lib: Path) -> bool:
    try:
        return lib.is_file() and json.loads(lib.with_name(lib.name + ".json").read_text()) == stamp()
    except (OSError, ValueError):
        return False


def cache_dir() -> Path:
    """Where a library is built when the package's own folder is read-only: the user's cache, one folder per
    stamp (``$XDG_CACHE_HOME`` or ``~/.cache``, ``mjfriction/engine/<digest>``)."""
    root = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    key = hashlib.sha256(json.dumps(stamp(), sort_keys=True).encode()).hexdigest()[:16]
    return root / "mjfriction" / "engine" / key


def ensure() -> Path:
    """The path of a library built from this source for this MuJoCo: the one installed in :data:`LIBRARY_DIR` if
    its stamp matches, else one in the user's cache, built there now if needed."""
    here = LIBRARY_DIR / LIBRARY_NAME
    if _current(here):
        return here
    cached = cache_dir() / LIBRARY_NAME
    if _current(cached):
        return cached
    if os.access(LIBRARY_DIR if LIBRARY_DIR.is_dir() else LIBRARY_DIR.parent, os.W_OK):
        return build(LIBRARY_DIR)
    return build(cached.parent)
