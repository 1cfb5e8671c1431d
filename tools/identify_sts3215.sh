#!/usr/bin/env bash
# Reproduces the shipped identified models of the STS3215 bench (models/servo_pendulum/identified/*.json)
# and the cross-validation tables of docs/identification.md, from the 180 logs of data/sts3215/logs.
#   bash tools/identify_sts3215.sh            everything (about 11 minutes with 2 workers on 2 cores)
#   STEP=fits bash tools/identify_sts3215.sh  one step only: fits (M1-M6 on all logs), laws (the other laws on
#                                             all logs), mass (CV of M1, M3, M6 by mass), laws_mass (CV of
#                                             Stribeck, LuGre, classical by mass), trajectory (CV of M1, M3 by
#                                             trajectory type); vs_bam (not in all: against BAM's own fit, with
#                                             BAM's source, see the step)
# Every fit is resumable: run the same command again after a stop and it goes on. Settings (env):
# WORKERS (2), BUDGET (1000 evaluations per fit of M1-M6), LAW_BUDGET (600, the other laws), TRAJ_BUDGET (600,
# the CV by trajectory type), LAW_CV_BUDGET (300, the CV by mass of Stribeck, LuGre and the
# directional classical law), OUT (runs/identify_sts3215), MJ (.venv/bin/mjfriction).
set -euo pipefail
cd "$(dirname "$0")/.."
MJ=${MJ:-.venv/bin/mjfriction}
W=${WORKERS:-2}
B=${BUDGET:-1000}
LB=${LAW_BUDGET:-600}
TB=${TRAJ_BUDGET:-600}
LCB=${LAW_CV_BUDGET:-300}
CV_LAWS=(stribeck lugre classical)
LAWS=(stribeck lugre classical dahl karnopp)
OUT=${OUT:-runs/identify_sts3215}
STEP=${STEP:-all}
LOGS=data/sts3215/logs
PUB=data/sts3215/published
fit() { "$MJ" identify fit --logs "$LOGS" --workers "$W" --budget "$B" --seed 1 "$@"; }
if [ "$STEP" = all ] || [ "$STEP" = fits ]; then
  # each richer model starts from a simpler one it contains (M5/M6 take M3 in the directional form)
  fit --model m1 --out "$OUT/m1"
  fit --model m2 --start "$OUT/m1/params.json" --out "$OUT/m2"
  fit --model m3 --start "$OUT/m1/params.json" --out "$OUT/m3"
  fit --model m4 --start "$OUT/m3/params.json" --out "$OUT/m4"
  fit --model m5 --start "$OUT/m3/params.json" --out "$OUT/m5"
  fit --model m6 --start "$OUT/m5/params.json" --out "$OUT/m6"
  # the firmware's goal rate and error-gain ratio freed, each from the fit with them held
  fit --model m1 --free error_gain_ratio goal_rate --start "$OUT/m1/params.json" --out "$OUT/m1_firmware"
  fit --model m3 --free error_gain_ratio goal_rate --start "$OUT/m1_firmware/params.json" --out "$OUT/m3_firmware"
  fit --model m4 --free error_gain_ratio goal_rate --start "$OUT/m3_firmware/params.json" --out "$OUT/m4_firmware" --budget 2000
  "$MJ" identify compare --logs "$LOGS" --workers "$W" --out "$OUT/compare" \
    --params "$PUB"/m{1,2,3,4,5,6}.json "$OUT"/m{1,2,3,4,5,6}/params.json
fi
if [ "$STEP" = all ] || [ "$STEP" = laws ]; then
  for law in "${LAWS[@]}"; do
    "$MJ" identify fit --logs "$LOGS" --workers "$W" --budget "$LB" --seed 1 --model "$law" --out "$OUT/$law"
  done
fi
if [ "$STEP" = all ] || [ "$STEP" = mass ]; then
  "$MJ" identify crossval --logs "$LOGS" --workers "$W" --budget "$B" --model m1 m3 m6 --chain --by mass \
    --baseline "$PUB"/m{1,3,6}.json --out "$OUT/cv_mass"
fi
if [ "$STEP" = all ] || [ "$STEP" = laws_mass ]; then
  "$MJ" identify crossval --logs "$LOGS" --workers "$W" --budget "$LCB" --model "${CV_LAWS[@]}" --by mass \
    --baseline "$PUB"/m{1,6}.json --out "$OUT/cv_mass_laws"
fi
if [ "$STEP" = all ] || [ "$STEP" = trajectory ]; then
  "$MJ" identify crossval --logs "$LOGS" --workers "$W" --budget "$TB" --model m1 m3 --chain --by trajectory \
    --baseline "$PUB"/m{1,3,6}.json --out "$OUT/cv_trajectory"
fi
if [ "$STEP" = vs_bam ]; then
  # Against BAM's own fit (docs/identification.md, "Against BAM's own fit"): both fitted on the 0.535 and
  # 1.168 kg logs, scored on the 0.969 kg ones in both simulators. Needs BAM's source (BAM=path, a checkout of
  # Rhoban/bam) and a Python that runs it with numpy, colorama, optuna, cmaes and wandb (BAM_PY); SEED (1).
  : "${BAM:?set BAM to a checkout of Rhoban/bam}" "${BAM_PY:?set BAM_PY to the Python that runs BAM}"
  S=${SEED:-1}
  V="$OUT/vs_bam"
  mkdir -p "$V/train" "$V/held" "$V/bam"
  "${MJ%mjfriction}python" - "$LOGS" "$V" <<'PY'
import gzip, json, sys
from pathlib import Path
for p in sorted(Path(sys.argv[1]).glob("*.json.gz")):
    d = json.loads(gzip.decompress(p.read_bytes()))
    where = "held" if abs(d["mass"] - 0.969) < 1e-3 else "train"
    (Path(sys.argv[2]) / where / p.name[:-3]).write_text(json.dumps(d))  # BAM reads .json only
PY
  fitv() { "$MJ" identify fit --logs "$LOGS" --exclude-mass 0.969 --workers "$W" --budget "$B" --seed "$S" \
           --no-progress "$@"; }
  fitv --model m1 --out "$V/m1"
  fitv --model m1 --free error_gain_ratio goal_rate --start "$V/m1/params.json" --out "$V/m1_free"
  fitv --model m3 --free error_gain_ratio goal_rate --start "$V/m1_free/params.json" --out "$V/m3_free"
  fitv --model m4 --free error_gain_ratio goal_rate --start "$V/m3_free/params.json" --out "$V/m4_free" --budget 2000
  (cd "$BAM" && "$BAM_PY" -m bam.fit --logdir "$OLDPWD/$V/train" --actuator sts3215 --model m1 --trials 4300 \
     --output "$OLDPWD/$V/bam/bam_m1.json" > /dev/null)
  (cd "$BAM" && "$BAM_PY" -m bam.fit --logdir "$OLDPWD/$V/train" --actuator sts3215 --model m6 --trials 4000 \
     --output "$OLDPWD/$V/bam/bam_m6.json" > /dev/null)
  for f in m1 m1_free m3_free m4_free; do "${MJ%mjfriction}python" tools/to_bam.py "$V/$f/params.json" --out "$V/bam/ours_$f.json"; done
  "$BAM_PY" tools/bam_score.py --bam "$BAM" --logs "$V/held" "$V"/bam/*.json
  "$MJ" identify compare --logs "$V/held" --out "$V/compare" --params "$V"/bam/bam_m{1,6}.json \
    "$V"/{m1,m1_free,m3_free,m4_free}/params.json
fi
