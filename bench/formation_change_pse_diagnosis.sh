#!/bin/sh
# Why PSE falls behind the baseline when formation change trains past its warm start
# (docs/results/README.md, "Formation change, seeds 4-8"). On the tuning seeds, level 0, the
# budget of the held-out grid (200k steps: the 40k warm start, then 160k of PPO), each run is
# one `pse train` of configs/formation_change.pbtxt with one setting changed:
#   shipped      baseline and pse as configured
#   aug_only     pse with the consistency terms off after the first update (beta_loss 10)
#   loss_only    pse with the augmentation off after the first update (beta_augment 10)
#   sigma_0.3    baseline and pse with the held policy sigma 0.3 instead of 0.1
#   arena_frame  baseline and pse with the offsets in the arena's axes (body_frame false)
# Prints, per run, the final mean return and the mode's success and risky-state rate at the
# last evaluation; every run's train.csv stays in OUT/<setting>-<variant>-s<seed>.
#   bench/formation_change_pse_diagnosis.sh [OUT] [SEEDS]      # ~13 min for seeds 1-3 on 2 cores
set -eu
OUT=${1:-runs/fc_diagnosis}
SEEDS=${2:-"1 2 3"}
PSE=${PSE:-build/bin/pse}
CONFIG=configs/formation_change.pbtxt
mkdir -p "$OUT"
# One changed line of the shipped config; stops if the line is not there (the config moved on).
variant_config() {  # name sed-expression
  sed "$2" "$CONFIG" > "$OUT/$1.pbtxt"
  if cmp -s "$CONFIG" "$OUT/$1.pbtxt"; then echo "$1: '$2' changes nothing in $CONFIG" >&2; exit 1; fi
}
cp "$CONFIG" "$OUT/shipped.pbtxt"
variant_config aug_only 's/beta_loss: [0-9.e-]*/beta_loss: 10/'
variant_config loss_only 's/beta_augment: [0-9.e-]*/beta_augment: 10/'
variant_config sigma_0.3 's/action_std: [0-9.]*/action_std: 0.3/'
variant_config arena_frame 's/body_frame: true/body_frame: false/'
run() {  # setting variant seed
  dir="$OUT/$1-$2-s$3"
  [ -f "$dir/train.csv" ] && [ "$(tail -1 "$dir/train.csv" | cut -d, -f2)" -ge 200000 ] && return 0
  "$PSE" train --config "$OUT/$1.pbtxt" --variant "$2" --level 0 --seed "$3" --steps 200000 --quiet --out "$dir" \
    > "$dir.log" 2>&1 || { echo "$dir failed: $dir.log" >&2; return 1; }
}
# Two at a time (the grids' load); a failed run stops the script (run names its log).
pending=""
for seed in $SEEDS; do
  for pair in "shipped baseline" "shipped pse" "aug_only pse" "loss_only pse" "sigma_0.3 baseline" "sigma_0.3 pse" \
              "arena_frame baseline" "arena_frame pse"; do
    set -- $pair
    echo "[diagnosis] $1 $2 seed $seed" >&2
    run "$1" "$2" "$seed" &
    pending="$pending $!"
    if [ "$(echo $pending | wc -w)" -eq 2 ]; then
      for pid in $pending; do wait "$pid" || exit 1; done
      pending=""
    fi
  done
done
for pid in $pending; do wait "$pid" || exit 1; done
printf "%-12s %-9s %4s %10s %8s %7s\n" setting variant seed final success risky
for dir in "$OUT"/*-s*/; do
  name=$(basename "$dir")
  awk -F, -v name="$name" 'NR == 1 { for (i = 1; i <= NF; i++) h[$i] = i; next }
    $h["eval_success"] != "" { s = $h["eval_success"]; r = $h["eval_risky"] }
    { ret = $h["mean_return"] }
    END { n = split(name, p, "-"); printf "%-12s %-9s %4s %10.1f %8s %7s\n", p[1], p[2], substr(p[n], 2), ret, s, r }' \
    "$dir/train.csv"
done
