#!/bin/sh
# Probe (learning experiments §14) on the tuning seeds 1-3, navigation level 0, 500k steps: in-place PSE with
# fewer PPO epochs (the copies, new in every epoch, standing in for reuse), against the baseline as shipped.
# Run from the repository root with nothing else running:
#   docs/results/navigation/in_place_epochs_probe/run.sh [OUT]   (about 8 minutes)
set -eu
P=docs/results/navigation/in_place_epochs_probe
OUT=${1:-runs/in_place_epochs_probe}
bench/pse_probe.sh configs/navigation.pbtxt 0 1 3 500000 "$OUT" \
  "$P/in_place_e10.pbtxt" "$P/in_place_e5.pbtxt" "$P/in_place_e7.pbtxt" "$P/in_place_e3.pbtxt" "$P/in_place_e5m2.pbtxt"
