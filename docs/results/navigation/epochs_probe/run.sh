#!/bin/sh
# Probe (learning experiments §12): pse-d4 with fewer PPO epochs, navigation level 0, tuning seeds 1-3, 500k
# steps, paired with the baseline trained on the shipped config. Run from the repository root with nothing else
# running: docs/results/navigation/epochs_probe/run.sh [OUT]
set -eu
P=docs/results/navigation/epochs_probe
exec env VARIANT=pse-d4 bench/pse_probe.sh configs/navigation.pbtxt 0 1 3 500000 "${1:-runs/epochs_probe}" \
  "$P/e1m32.pbtxt" "$P/e2m16.pbtxt"
