#!/bin/sh
# Does formation change's PPO learn more per update from more data? The shipped config's
# baseline (8 envs, 400 steps an iteration) against the same with 16 envs (800), level 0, the
# tuning seeds 1-3, 400 PPO iterations past the warm start each (200k and 400k steps), two runs
# at a time. ~5 min on 2 cores. docs/formation_change.md, "PSE past the warm start".
set -eu
OUT=${1:-runs/fc_data}
PSE=${PSE:-build/bin/pse}
mkdir -p "$OUT"
sed 's/num_envs: 8 /num_envs: 16/' configs/formation_change.pbtxt > "$OUT/envs16.pbtxt"
if cmp -s configs/formation_change.pbtxt "$OUT/envs16.pbtxt"; then echo "num_envs: 8 is not in the config" >&2; exit 1; fi
"$PSE" experiment --config configs/formation_change.pbtxt --variants baseline --levels 0 --seeds 3 --first-seed 1 \
  --steps 200000 --jobs 2 --out "$OUT/envs8"
"$PSE" experiment --config "$OUT/envs16.pbtxt" --variants baseline --levels 0 --seeds 3 --first-seed 1 \
  --steps 400000 --jobs 2 --out "$OUT/envs16"
