#!/usr/bin/env bash
# Train the three compared policies on one dataset, then evaluate them (and `heading` when it is
# installed) on the single-obstacle layouts. Every step is resumable or skipped when its output exists.
#   [TRAIN_FLAGS="..."] tools/learning_pipeline.sh DATASET.h5 OUTDIR [STEPS] [LAYOUTS] [PERIODS]
# TRAIN_FLAGS go to every `jellymission train` (for the shipped settings: "--recipe missions/recipes/baseline12.yaml").
set -euo pipefail
data=$1; out=$2; steps=${3:-50000}; layouts=${4:-10}; periods=${5:-60}
py=${PYTHON:-python}
mkdir -p "$out/policies"
train() {  # name state sensor
  [ -f "$out/policies/$1.pt" ] || $py -m jellymission.cli train "$data" --state "$2" --sensor "$3" \
    --sac.steps "$steps" --out "$out/policies/$1.pt" --no-progress ${TRAIN_FLAGS:-}
}
train baseline12 baseline12 pressure_skin
train force15-pressure_skin force15 pressure_skin
train force15-lagrangian force15 lagrangian
controllers=("$out/policies/baseline12.pt" "$out/policies/force15-pressure_skin.pt" "$out/policies/force15-lagrangian.pt")
controllers+=(heading)
$py -m jellymission.cli evaluate "${controllers[@]}" --layouts "$layouts" --periods "$periods" \
  --out "$out/evaluation" --workers 1 --no-progress
