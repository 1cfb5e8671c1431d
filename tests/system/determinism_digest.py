"""Run every shipped scenario in this process and print one digest per scenario (JSON on stdout).

The digest covers every logged signal's doubles and every summary value except the wall-clock ones, so two
processes agree only if they computed the same logs and results bit for bit. Used by test_determinism.py
in fresh processes (different hash seeds and thread counts); not a test module itself.
"""

import hashlib
import json
import sys

import numpy as np

from mjfriction import run_scenario
from mjfriction.paths import scenarios_dir

VOLATILE = {"wall_time_s", "realtime_factor"}


def digest(res) -> str:
    h = hashlib.sha256()
    for group in sorted(res.data.signals):
        for key in sorted(res.data.signals[group]):
            h.update(f"{group}/{key}".encode())
            h.update(np.ascontiguousarray(res.data.signals[group][key], dtype=float).tobytes())
    summary = {k: v for k, v in res.summary.items() if k not in VOLATILE}
    h.update(json.dumps(summary, sort_keys=True, default=str).encode())
    h.update(res.status.encode())
    return h.hexdigest()


def main() -> None:
    out = {}
    for path in sorted(scenarios_dir().glob("*.toml")):
        if path.read_text(encoding="utf-8").lstrip().startswith(("[sweep]",)) or "\n[sweep]" in path.read_text():
            continue  # a sweep file: the sweep test covers those
        out[path.stem] = digest(run_scenario(path, write=False))
        print(path.stem, file=sys.stderr, flush=True)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
