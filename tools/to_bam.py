"""Convert identified models (params.json of `mjfriction identify fit`) to BAM's parameter-file format, so that
BAM's own simulator scores them (tools/bam_score.py):

    .venv/bin/python tools/to_bam.py runs/fit_m6/params.json --out runs/bam/m6.json [more.json --out ...]

Each input is read as `identify evaluate` reads it; the output is what BAM's `load_model` takes
(`mjfriction.identification.bam_format.to_bam`: M1-M6 only; a constant BAM holds fixed must be the
description's)."""

import argparse

from mjfriction.errors import ConfigError
from mjfriction.identification.bam_format import write_bam
from mjfriction.identification.model import read_model


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("params", help="a params.json (or BAM file) to convert")
    ap.add_argument("--out", required=True, help="the BAM parameter file to write")
    args = ap.parse_args()
    try:
        print(write_bam(args.out, read_model(args.params)))
    except ConfigError as e:
        print(f"to_bam: error: {e}")
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
