#!/bin/sh
# symmetry.join_at_most on the tuning seeds (1-3), navigation levels 4 and 8, 500k steps: the
# shipped config (in place, scaled rates) with join_at_most 1 against the config as it was,
# pse-d4 and the baseline, all in one session, two runs at a time, nothing else running (~8 min;
# the 3M-step runs at the end ~20 min more).
# docs/learning_experiments.md §15.
set -eu
OUT=${1:-runs/join_at_most_probe}
PSE=${PSE:-build/bin/pse}
mkdir -p "$OUT"
# The config as it was before join_at_most (0: always in place), and with it.
grep -v 'join_at_most' configs/navigation.pbtxt > "$OUT/in_place.pbtxt"
sed 's/^  in_place_lr_scale: 3$/  in_place_lr_scale: 3\n  join_at_most: 1/' "$OUT/in_place.pbtxt" > "$OUT/join1.pbtxt"
if cmp -s "$OUT/in_place.pbtxt" "$OUT/join1.pbtxt"; then echo "in_place_lr_scale: 3 is not in the config" >&2; exit 1; fi
grid() {  # config variants out
  "$PSE" experiment --config "$1" --variants "$2" --levels 4,8 --seeds 3 --first-seed 1 --steps 500000 --jobs 2 \
    --tuned-on 1,2,3 --out "$3"
}
grid "$OUT/in_place.pbtxt" baseline,config,pse-d4 "$OUT/in_place"
# The same baseline runs (reused: their train.csv reaches the budget) against join_at_most 1.
mkdir -p "$OUT/join1"
for r in "$OUT"/in_place/baseline-*; do [ -e "$OUT/join1/$(basename "$r")" ] || cp -r "$r" "$OUT/join1/"; done
grid "$OUT/join1.pbtxt" baseline,config "$OUT/join1"
# The shipped budget (3M steps), level 4, the same seeds: how the trade looks at equal wall time
# over a whole run (~17 min).
long() {  # config variants out
  "$PSE" experiment --config "$1" --variants "$2" --levels 4 --seeds 3 --first-seed 1 --steps 3000000 --jobs 2 \
    --tuned-on 1,2,3 --out "$3"
}
long "$OUT/join1.pbtxt" baseline,config "$OUT/long_join1"
mkdir -p "$OUT/long_in_place"
for r in "$OUT"/long_join1/baseline-*; do [ -e "$OUT/long_in_place/$(basename "$r")" ] || cp -r "$r" "$OUT/long_in_place/"; done
long "$OUT/in_place.pbtxt" baseline,config "$OUT/long_in_place"
