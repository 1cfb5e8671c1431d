"""MuJoCo called from compiled code (Numba), for the identification's replay of measured logs.

* :mod:`.memory` -- the one module that turns addresses into arrays and calls MuJoCo's C functions
  (``mj_step`` and the warning hook), for :mod:`mjfriction.identification.replay`.

The friction itself is computed by the engine plugin (:mod:`mjfriction.engine`, inside ``mj_step``), or by the
Python callbacks for a law written in Python. :func:`available` says whether Numba is importable here.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

__all__ = ["available", "drop_stale_cache"]


def drop_stale_cache(folder: Path | None = None, depends_on: Path | None = None) -> bool:
    """Remove Numba's cached kernels of ``folder`` (this package) when any of its sources, or of the folder
    ``depends_on`` (a package whose kernels ``folder``'s call), changed.

    Numba checks only the file that defines a cached function, not the files of the functions it calls
    (documented limitation): after an edit of ``laws.py`` the cached ``stick.solve`` and callback would
    still embed the old law. So the cache is keyed here by the digest of every source of the package
    and emptied when it differs. (An installed package is rewritten whole by pip, which changes every
    file's stamp: there Numba's own check suffices.) Returns whether files were removed.
    """
    folder = Path(__file__).parent if folder is None else Path(folder)
    cache = folder / "__pycache__"
    sources = sorted(folder.glob("*.py")) + (sorted(Path(depends_on).glob("*.py")) if depends_on else [])
    digest = hashlib.sha256(b"".join(p.read_bytes() for p in sources)).hexdigest()
    stamp = cache / "native-sources.sha256"
    try:
        if stamp.read_text() == digest:
            return False
    except OSError:
        pass
    stale = list(cache.glob("*.nbi")) + list(cache.glob("*.nbc"))
    try:
        for f in stale:
            f.unlink(missing_ok=True)
        cache.mkdir(exist_ok=True)
        stamp.write_text(digest)
    except OSError:  # a read-only install: Numba caches elsewhere and checks stamps itself
        return False
    return bool(stale)


drop_stale_cache()  # before any kernel module is imported (they load their cached code at import)


def available() -> bool:
    """Numba and the MuJoCo library are importable (the compiled replay can be used)."""
    try:
        from . import memory  # noqa: F401 - compiles or loads the helpers
    except ImportError:
        return False
    return True
