#!/bin/sh
# Probe (learning experiments §12): PSE's copies in place of environment steps — fewer envs per update, the
# update's rows as the baseline's — navigation level 0, tuning seeds 1-3, 500k steps. Run from the repository
# root with nothing else running: docs/results/navigation/copies_for_envs_probe/run.sh [OUT]
set -eu
P=docs/results/navigation/copies_for_envs_probe
exec bench/pse_probe.sh configs/navigation.pbtxt 0 1 3 500000 "${1:-runs/copies_for_envs_probe}" \
  "$P/pse_e64.pbtxt" "$P/psed4_e16.pbtxt"
