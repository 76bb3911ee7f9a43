#!/bin/sh
# Probe (learning experiments §12): PSE's copies in place of environment steps — fewer envs per update, the
# update's rows as the baseline's — navigation level 0, tuning seeds 1-3, 500k steps. Run from the repository
# root with nothing else running: docs/results/navigation/copies_for_envs_probe/run.sh [OUT]
# The pse runs are pse train with the probe's config, in folders named as pse experiment names them, so that
# pse experiment (which reuses finished runs) pairs them with the baseline's and writes the summary. A run
# stopped part-way starts again from nothing: delete its folder, or the whole OUT, before rerunning.
set -eu
P=docs/results/navigation/copies_for_envs_probe
OUT=${1:-runs/copies_for_envs_probe}
PSE=${PSE:-build/bin/pse}
"$PSE" experiment --config configs/navigation.pbtxt --variants baseline --levels 0 --seeds 3 --first-seed 1 \
  --steps 500000 --jobs 2 --out "$OUT/base"
for c in pse_e64 psed4_e16; do
  mkdir -p "$OUT/$c"
  cp -r "$OUT"/base/baseline-l0-s* "$OUT/$c/"
  # Seeds 1 and 2 side by side, then 3: the pattern the baseline's three runs, two at a time, had.
  "$PSE" train --config "$P/$c.pbtxt" --level 0 --seed 1 --steps 500000 --out "$OUT/$c/pse-l0-s1" > "$OUT/$c/s1.log" 2>&1 &
  p1=$!
  "$PSE" train --config "$P/$c.pbtxt" --level 0 --seed 2 --steps 500000 --out "$OUT/$c/pse-l0-s2" > "$OUT/$c/s2.log" 2>&1 &
  p2=$!
  wait $p1 || { echo "seed 1 failed: $OUT/$c/s1.log" >&2; kill $p2 2>/dev/null; exit 1; }
  wait $p2 || { echo "seed 2 failed: $OUT/$c/s2.log" >&2; exit 1; }
  "$PSE" train --config "$P/$c.pbtxt" --level 0 --seed 3 --steps 500000 --out "$OUT/$c/pse-l0-s3" > "$OUT/$c/s3.log" 2>&1 ||
    { echo "seed 3 failed: $OUT/$c/s3.log" >&2; exit 1; }
  "$PSE" experiment --config configs/navigation.pbtxt --variants baseline,pse --levels 0 --seeds 3 --first-seed 1 \
    --steps 500000 --jobs 2 --out "$OUT/$c"
done
