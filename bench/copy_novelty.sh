#!/bin/sh
# What PSE's copies add to a batch, per task (symmetry/copy_novelty.h; docs/formation_change.md,
# "PSE past the warm start"): for each seed, a policy trained briefly on the shipped config at
# level 0 (formation change: its warm start, the shipped budget; navigation 320k steps;
# predator-prey 100k), then `pse quantify --copy-novelty` on one batch of its own rollouts.
# Prints one line per task, seed and element: copy / fresh distance to the batch (~1: as new
# as more data; ~0: already there), and fresh distance / the spread between rows (how dense the
# batch is). Runs and outputs stay in OUT.
#   bench/copy_novelty.sh [OUT] [SEEDS]     # ~3 min for seeds 1-3 on 2 cores
set -eu
OUT=${1:-runs/copy_novelty}
SEEDS=${2:-"1 2 3"}
PSE=${PSE:-build/bin/pse}
mkdir -p "$OUT"
probe() {  # task steps seed group
  dir="$OUT/$1-s$3"
  if [ ! -d "$dir/checkpoints" ]; then
    "$PSE" train --config "configs/$1.pbtxt" --level 0 --seed "$3" ${2:+--steps "$2"} --out "$dir" > "$dir.log" 2>&1
  fi
  ckpt=$(ls "$dir/checkpoints" | tail -1)
  "$PSE" quantify --config "configs/$1.pbtxt" --level 0 --seed "$3" --group "$4" --policy "$dir/checkpoints/$ckpt" \
    --copy-novelty --json > "$dir.novelty.txt"
  tail -1 "$dir.novelty.txt" | python3 -c '
import json, sys
task, seed = sys.argv[1], sys.argv[2]
for e in json.load(sys.stdin)["copy_novelty"]:
    print("%-17s seed %s %-11s copy/fresh %.3f  fresh/spread %.3f  nearest in the copied state %.1f %%" % (
        task, seed, e["element"], e["ratio"], e["fresh_distance"] / e["spread"], 100 * e["same_state_share"]))
' "$1" "$3"
}
for seed in $SEEDS; do
  probe formation_change "" "$seed" c4
  probe navigation 320000 "$seed" d4
  probe predator_prey 100000 "$seed" c4
done
