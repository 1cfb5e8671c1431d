"""Results worth keeping between processes (tuned gains), on disk, keyed by everything that determines them.

A key is the SHA-256 of the function's name, its arguments (exact float reprs), the SHA-256 of the
source files that compute it and the versions of the libraries it calls; an entry is one JSON file
written atomically (a sweep's workers may race to write the same one: the last complete write wins,
every reader sees a whole file). The folder is ``$MJFRICTION_CACHE_DIR`` or ``~/.cache/mjfriction``;
``MJFRICTION_CACHE_DIR=off`` disables the cache. A file that does not parse is recomputed.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from collections.abc import Callable
from pathlib import Path

__all__ = ["cache_dir", "cached_json"]


def cache_dir() -> Path | None:
    """The cache folder (None when the cache is off)."""
    env = os.environ.get("MJFRICTION_CACHE_DIR", "")
    if env.lower() == "off":
        return None
    return Path(env) if env else Path.home() / ".cache" / "mjfriction"


def _key(name: str, args: dict, sources: tuple[str, ...], versions: dict[str, str]) -> str:
    h = hashlib.sha256()
    h.update(json.dumps({"name": name, "args": {k: repr(v) for k, v in sorted(args.items())},
                         "versions": versions}, sort_keys=True).encode())
    for s in sources:
        h.update(hashlib.sha256(Path(s).read_bytes()).digest())
    return h.hexdigest()


def cached_json(name: str, args: dict, compute: Callable[[], dict], *, sources: tuple[str, ...],
                versions: dict[str, str]) -> tuple[dict, Path | None, bool]:
    """``(value, file, hit)``: the cached value of ``compute()`` for ``args``, computing and storing it
    on a miss. ``value`` is a JSON object of numbers (floats round-trip exactly through ``repr``)."""
    folder = cache_dir()
    if folder is None:
        return compute(), None, False
    path = folder / name / f"{_key(name, args, sources, versions)}.json"
    try:
        return json.loads(path.read_text())["value"], path, True
    except (OSError, ValueError, KeyError, TypeError):
        pass
    value = compute()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
        with os.fdopen(fd, "w") as f:
            json.dump({"name": name, "args": {k: repr(v) for k, v in sorted(args.items())}, "value": value}, f)
        os.replace(tmp, path)
    except OSError:  # a read-only home: the value is still returned, just not kept
        return value, None, False
    return value, path, False
