#!/bin/sh
# Probes (learning experiments §13) on the tuning seeds 1-3, navigation, 500k steps: copies in place of samples
# (in_place.pbtxt, now the shipped config) at levels 0 and 2, the same with the copies' ratio at the copy
# (in_place_copy_anchor.pbtxt), and pse-d4 without its consistency terms. Run from the repository root with
# nothing else running: docs/results/navigation/in_place_probe/run.sh [OUT]  (about 15 minutes)
set -eu
P=docs/results/navigation/in_place_probe
OUT=${1:-runs/in_place_probe}
for level in 0 2; do
  bench/pse_probe.sh configs/navigation.pbtxt "$level" 1 3 500000 "$OUT/l$level" "$P/in_place.pbtxt" "$P/in_place_copy_anchor.pbtxt"
done
VARIANT=pse-d4 bench/pse_probe.sh configs/navigation.pbtxt 0 1 3 500000 "$OUT/l0" "$P/psed4_no_consistency.pbtxt"
