"""Score parameter files in BAM's own simulator, as BAM's fit scores a log (``bam/fit.py`` ``compute_score``):
the firmware loop closed on the simulated angle (``Simulator.rollout_log(simulate_control=True)``), each log's
mean |q_sim - q_log| over all its samples, the mean over logs. Runs inside BAM's source (Rhoban/bam; not
vendored here), with a Python that has numpy and colorama:

    python tools/bam_score.py --bam PATH/TO/bam-checkout --logs data/sts3215/logs FILE.json [FILE.json ...]

FILEs are BAM parameter files (BAM's published ones, or ours converted by tools/to_bam.py). Logs: BAM's
format, ``.json`` or ``.json.gz``, every log whole (BAM's fit cuts its batch to the shortest log; its scores
of whole logs are these). Prints one line per file (MAE in rad) and, with ``--json OUT``, writes them."""

import argparse
import gzip
import json
import sys
from pathlib import Path


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--bam", required=True, help="a checkout of Rhoban/bam (its folder holding bam/)")
    ap.add_argument("--logs", required=True, help="a folder of BAM logs (.json, .json.gz)")
    ap.add_argument("--json", help="write {file: mae} here")
    ap.add_argument("params", nargs="+", help="BAM parameter files")
    args = ap.parse_args()
    sys.path.insert(0, str(Path(args.bam).resolve()))
    import numpy as np
    from bam.model import load_model
    from bam.simulate import Simulator

    logs = []
    for p in sorted(Path(args.logs).iterdir()):
        if p.name.endswith((".json", ".json.gz")):
            raw = gzip.decompress(p.read_bytes()) if p.name.endswith(".gz") else p.read_bytes()
            log = json.loads(raw)
            log.setdefault("arm_mass", log.pop("arm-mass", 0.0))  # as bam.logs.Logs reads it
            logs.append(log)
    out = {}
    for f in args.params:
        model = load_model(f)
        errors = []
        for log in logs:
            q, _, _ = Simulator(model).rollout_log(log, simulate_control=True)
            errors.append(float(np.mean(np.abs(np.array(q) - [e["position"] for e in log["entries"]]))))
        out[f] = float(np.mean(errors))
        print(f"{f}: {out[f]:.5f} rad over {len(logs)} logs (BAM's simulator)")
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
