#!/bin/sh
# Re-summarise and re-plot the committed experiment grids with this build's `pse experiment --replot`
# (nothing is trained: each grid's summary.json, summary.csv and plots are rewritten from the runs'
# train.csv), after a change to how a grid is summarised. Run from the repository root:
#   bench/replot_grids.sh [RESULTS]     (RESULTS defaults to docs/results; a few seconds a grid)
# Then `git diff --stat RESULTS` shows which summaries moved. The commands are the grids' own
# (docs/results/README.md), with --replot.
set -eu
R=${1:-docs/results}
PSE=${PSE:-build/bin/pse}
replot() {  # folder config variants levels first_seed tuned_on [steps: the grid's budget, if not the config's]
  [ -d "$R/$1" ] || { echo "replot_grids: no $R/$1, skipped" >&2; return 0; }
  echo "== $1"
  "$PSE" experiment --config "$2" --variants "$3" --levels "$4" --seeds 5 --first-seed "$5" --tuned-on "$6" \
    ${7:+--steps "$7"} --replot --out "$R/$1" | grep -v "^\[experiment\] plots:"
}
replot navigation configs/navigation.pbtxt baseline,se,pse,pse-d4 0,2,4,8 4 1,2,3 500000
replot navigation/in_place configs/navigation.pbtxt baseline,pse-in-place 0,2,4,8 4 1,2,3 500000
replot navigation/in_place_lr configs/navigation.pbtxt baseline,pse 0,2,4,8 4 1,2,3 500000
replot navigation/join_at_most configs/navigation.pbtxt baseline,config 4,8 4 1,2,3 500000
replot formation_change configs/formation_change.pbtxt baseline,se,pse,pse-d4 0,4 4 1,2,3 200000
replot formation_change/in_place configs/formation_change.pbtxt baseline,pse 0 4 1,2,3 200000
replot predator_prey configs/predator_prey.pbtxt baseline,se,pse,pse-d4 0,8 4 1,2 1000000
replot qmix configs/navigation_qmix.pbtxt baseline,se,pse 0,4 3 1,2
replot maddpg configs/navigation_maddpg.pbtxt baseline,se,pse 0,4 3 1,2
replot wildlife configs/wildlife.pbtxt mpn,eq-mpn,mpn-pse 0,4,8 3 1,2
