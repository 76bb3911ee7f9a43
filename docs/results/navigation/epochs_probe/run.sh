#!/bin/sh
# Probe (learning experiments §12): pse-d4 with fewer PPO epochs, navigation level 0, tuning seeds 1-3, 500k
# steps, paired with the baseline trained on the shipped config (pse experiment reuses finished runs, so the
# baseline's runs are made first and copied in). Run from the repository root with nothing else running:
#   docs/results/navigation/epochs_probe/run.sh [OUT]
set -eu
P=docs/results/navigation/epochs_probe
OUT=${1:-runs/epochs_probe}
PSE=${PSE:-build/bin/pse}
"$PSE" experiment --config configs/navigation.pbtxt --variants baseline --levels 0 --seeds 3 --first-seed 1 \
  --steps 500000 --jobs 2 --out "$OUT/base"
for c in e1m32 e2m16; do
  mkdir -p "$OUT/$c"
  cp -r "$OUT"/base/baseline-l0-s* "$OUT/$c/"
  "$PSE" experiment --config "$P/$c.pbtxt" --variants baseline,pse-d4 --levels 0 --seeds 3 --first-seed 1 \
    --steps 500000 --jobs 2 --out "$OUT/$c"
done
