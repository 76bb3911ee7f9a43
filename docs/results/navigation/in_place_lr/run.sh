#!/bin/sh
# Held-out seeds 4-8 (settings chosen on seeds 1-3, learning experiments §14, and frozen in
# configs/navigation.pbtxt first): the config's own PSE (in place, in_place_lr_scale 3; `pse train` without
# --variant) against the baseline at levels 0, 2, 4 and 8, 500k steps, two runs at a time. Run from the
# repository root with nothing else running:
#   docs/results/navigation/in_place_lr/run.sh [OUT]   (about 15 minutes)
# OUT/navigation/summary.json pairs every level; its "pse" cells are the config's PSE, not the grid's C4 pse.
set -eu
OUT=${1:-runs/in_place_lr}
PSE=${PSE:-build/bin/pse}
# The config as it was then: since §15 it also joins a lone element's copy (join_at_most), which changes
# levels 4 and 8 (docs/results/navigation/join_at_most).
mkdir -p "$OUT"
grep -v 'join_at_most' configs/navigation.pbtxt > "$OUT/navigation_in_place.pbtxt"
for level in 0 2 4 8; do
  TUNED=1,2,3 bench/pse_probe.sh "$OUT/navigation_in_place.pbtxt" "$level" 4 5 500000 "$OUT" "$OUT/navigation_in_place.pbtxt"
done
"$PSE" experiment --config "$OUT/navigation_in_place.pbtxt" --variants baseline,pse --levels 0,2,4,8 --seeds 5 --first-seed 4 \
  --tuned-on 1,2,3 --steps 500000 --jobs 2 --out "$OUT/navigation"
