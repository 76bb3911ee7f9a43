#!/bin/sh
# Probes (learning experiments §13) on the tuning seeds 1-3, formation change level 0, 200k steps (the grid's
# budget: PPO past the warm start): copies in place with the ratio at the copy (c4_in_place.pbtxt, now the
# shipped config's setting) or at the sample (Eq. 5), one joined copy with the ratio at the copy, and the
# pse-in-place variant (D4, Eq. 5). Run from the repository root with nothing else running:
#   docs/results/formation_change/in_place_probe/run.sh [OUT]  (about 10 minutes)
set -eu
P=docs/results/formation_change/in_place_probe
OUT=${1:-runs/fc_in_place_probe}
bench/pse_probe.sh configs/formation_change.pbtxt 0 1 3 200000 "$OUT" "$P/c4_in_place.pbtxt" \
  "$P/c4_in_place_sample_anchor.pbtxt" "$P/c4_join_copy_anchor.pbtxt"
VARIANT=pse-in-place bench/pse_probe.sh configs/formation_change.pbtxt 0 1 3 200000 "$OUT" configs/formation_change.pbtxt
