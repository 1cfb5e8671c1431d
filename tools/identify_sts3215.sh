#!/usr/bin/env bash
# Reproduces the shipped identified models of the STS3215 bench (models/servo_pendulum/identified/*.json)
# and the cross-validation tables of docs/identification.md, from the 180 logs of data/sts3215/logs.
#   bash tools/identify_sts3215.sh            everything (about 2 hours with 2 workers on 2 cores)
#   STEP=fits bash tools/identify_sts3215.sh  one step only: fits (M1-M6 on all logs), laws (the other laws on
#                                             all logs), mass (CV of M1, M3, M6 by mass), laws_mass (CV of
#                                             Stribeck, LuGre, classical by mass), trajectory (CV of M1, M3 by
#                                             trajectory type)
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
