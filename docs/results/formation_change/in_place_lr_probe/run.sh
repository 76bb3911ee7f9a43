#!/bin/sh
# Probe (learning experiments §14) on the tuning seeds 1-3, formation change level 0, 200k steps (the grid's
# budget): the config's in-place PSE as shipped and with symmetry.in_place_lr_scale 2 and 3, against the baseline.
# Result (learning experiments §14): the shipped config +4.6 (formation_change_l0_summary.json); scale 2 diverged
# on seed 3 (policy loss 21, then a non-finite action at 167k steps: in_place_scale2_seed3_failed.log; seeds 1
# and 2 +10.3 and -52.0), so the script stops there and scale 3 was not run: formation change keeps mappo's rates.
# Seed 3 rerun with the learner's skipped-step guard (in_place_scale2_seed3_with_guard/): runs through, -114.4.
# Run from the repository root with nothing else running:
#   docs/results/formation_change/in_place_lr_probe/run.sh [OUT]   (about 8 minutes)
set -eu
P=docs/results/formation_change/in_place_lr_probe
OUT=${1:-runs/fc_in_place_lr_probe}
bench/pse_probe.sh configs/formation_change.pbtxt 0 1 3 200000 "$OUT" configs/formation_change.pbtxt "$P/in_place_scale2.pbtxt" "$P/in_place_scale3.pbtxt"
