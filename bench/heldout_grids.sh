#!/bin/sh
# The experiment grids on seeds nobody tuned on (issues 28 and 32). Every setting the grids use
# (d_threshold 0.85, beta, copies, epochs; the off-policy configs' widths and learning rates) was
# chosen on seeds 1-3 (navigation, formation change) or 1-2 (predator-prey, QMIX, MADDPG) and is
# frozen in configs/; these runs use later seeds and record the tuning seeds in each summary.json:
#   bench/heldout_grids.sh navigation OUT       # seeds 4-8, 4 variants x 4 levels, 500k steps (~40 min, 2 cores)
#   bench/heldout_grids.sh formation_change OUT # seeds 4-8, 4 variants x 2 levels, 200k steps (~35 min)
#   bench/heldout_grids.sh predator_prey OUT    # seeds 4-8, 4 variants x 2 levels, 1M steps (~60 min: pse-d4 ~7 min a run)
#   bench/heldout_grids.sh qmix OUT             # seeds 3-7, baseline/se/pse x levels 0, 4, 1M steps (~70 min)
#   bench/heldout_grids.sh maddpg OUT           # seeds 3-7, as qmix (~6 h: two runs of 1M take ~25 min)
# (The times are with JOBS=2; JOBS=1 takes about twice as long.)
# Budgets are the earlier grids' (docs/results/README.md, "Budgets"), so the tuned and held-out seeds
# compare; the off-policy ones are the configs' own. Two jobs at a time and nothing else running, so wall
# times compare within a grid (JOBS=1 runs one at a time instead, e.g. pinned to one core with
# `taskset -c 1` while the other core does other work; keep one JOBS for a whole grid). A grid that
# stops part-way continues where it stopped when run again; an off-policy run cut short starts again
# from nothing (a resumed one would start with an empty replay). Reproduce one run with
# pse train --config configs/<task>.pbtxt --variant <v> --level <l> --seed <s> --steps <budget>.
set -eu
GRID=$1
OUT=${2:-runs/heldout}
PSE=${PSE:-build/bin/pse}
JOBS=${JOBS:-2}
grid() {  # config variants levels first_seed tuned_on steps
  "$PSE" experiment --config "configs/$1.pbtxt" --variants "$2" --levels "$3" --seeds 5 --first-seed "$4" \
    --tuned-on "$5" ${6:+--steps "$6"} --jobs "$JOBS" --out "$OUT/$GRID"
}
case "$GRID" in
  navigation) grid navigation baseline,se,pse,pse-d4 0,2,4,8 4 1,2,3 500000 ;;
  formation_change) grid formation_change baseline,se,pse,pse-d4 0,4 4 1,2,3 200000 ;;
  predator_prey) grid predator_prey baseline,se,pse,pse-d4 0,8 4 1,2 1000000 ;;
  qmix) grid navigation_qmix baseline,se,pse 0,4 3 1,2 "" ;;
  maddpg) grid navigation_maddpg baseline,se,pse 0,4 3 1,2 "" ;;
  *) echo "usage: bench/heldout_grids.sh navigation|formation_change|predator_prey|qmix|maddpg [OUT]" >&2; exit 2 ;;
esac
