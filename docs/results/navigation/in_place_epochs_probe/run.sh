#!/bin/sh
# Probes (learning experiments §14) on the tuning seeds 1-3, navigation, 500k steps, against the baseline as
# shipped: in-place PSE with fewer PPO epochs, with larger learning rates, the baseline with larger learning
# rates (variant BASELINE in the probe config; its runs are named pse-*), and symmetry.in_place_lr_scale 2 and 3
# at levels 0, 2, 4 and 8. Run from the repository root with nothing else running:
#   docs/results/navigation/in_place_epochs_probe/run.sh [OUT]   (about 30 minutes)
set -eu
P=docs/results/navigation/in_place_epochs_probe
OUT=${1:-runs/in_place_epochs_probe}
bench/pse_probe.sh configs/navigation.pbtxt 0 1 3 500000 "$OUT/l0" \
  "$P/in_place_e10.pbtxt" "$P/in_place_e7.pbtxt" "$P/in_place_e5.pbtxt" "$P/in_place_e3.pbtxt" "$P/in_place_e5m2.pbtxt" \
  "$P/in_place_lr1e-3.pbtxt" "$P/in_place_lr1.4e-3.pbtxt" "$P/in_place_lr2e-3.pbtxt" "$P/in_place_e7lr1e-3.pbtxt" \
  "$P/baseline_lr1e-3.pbtxt" "$P/baseline_lr1.4e-3.pbtxt" "$P/baseline_lr2e-3.pbtxt"
for level in 0 2 4 8; do
  bench/pse_probe.sh configs/navigation.pbtxt "$level" 1 3 500000 "$OUT/l$level" "$P/in_place_e10.pbtxt" "$P/orbit_scale2.pbtxt" "$P/orbit_scale3.pbtxt"
done
