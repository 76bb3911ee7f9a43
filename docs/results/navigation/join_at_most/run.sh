#!/bin/sh
# The shipped navigation config (in place, scaled rates, join_at_most 1) against the baseline on
# the held-out seeds 4-8 at levels 4 and 8, where join_at_most changes anything (at levels 0 and 2
# two or more elements stay in C1 in every iteration: the runs of ../in_place_lr are unchanged,
# checked cell for cell). Settings chosen on seeds 1-3 (../join_at_most_probe) and frozen first.
# Two runs at a time, nothing else running, ~9 min. docs/learning_experiments.md §15.
set -eu
OUT=${1:-runs/join_heldout}
PSE=${PSE:-build/bin/pse}
"$PSE" experiment --config configs/navigation.pbtxt --variants baseline,config --levels 4,8 --seeds 5 --first-seed 4 \
  --tuned-on 1,2,3 --steps 500000 --jobs 2 --out "$OUT"
