#!/bin/sh
# A config's whole budget, the service against one process: for each seed, pse train and then
# pse up (the config's own actors) run CONFIG to its total_env_steps, one after the other; the
# wall time of each, from the command's start to its end, and each final checkpoint's mode over
# 100 episodes training never used (seeds 1000-1099). Summary: per measure, mean ± sample sd
# (n - 1) and the 95 % t-interval over the seeds, and the service / pse train time ratio.
# Every second seed runs pse up first (ORDER=train-first: pse train first every time): on a
# machine whose speed drifts, the command that always ran second would get the slower machine.
#   bench/service_budget.sh CONFIG SEEDS OUT
#   bench/service_budget.sh configs/formation_change.pbtxt "2 3 4" runs/budget   # about 2 minutes a seed
# Nothing else should run beside it: the times are the point.
set -eu
CONFIG=$1
SEEDS=$2
OUT=$3
PSE=${PSE:-build/bin/pse}
ORDER=${ORDER:-alternate}
mkdir -p "$OUT"
now() { date +%s.%N; }

: > "$OUT/runs.jsonl"
index=0
for seed in $SEEDS; do
  rm -rf "$OUT/train-$seed" "$OUT/up-$seed"
  run_train() { "$PSE" train --config "$CONFIG" --seed "$seed" --out "$OUT/train-$seed" > "$OUT/train-$seed.log" 2>&1; }
  run_up() { "$PSE" up --config "$CONFIG" --seed "$seed" --out "$OUT/up-$seed" > "$OUT/up-$seed.log" 2>&1; }
  if [ "$ORDER" = alternate ] && [ $((index % 2)) -eq 1 ]; then
    a=$(now); run_up; b=$(now); run_train; c=$(now)
    up_s=$(awk "BEGIN { print $b - $a }"); train_s=$(awk "BEGIN { print $c - $b }")
  else
    a=$(now); run_train; b=$(now); run_up; c=$(now)
    train_s=$(awk "BEGIN { print $b - $a }"); up_s=$(awk "BEGIN { print $c - $b }")
  fi
  index=$((index + 1))
  grep -q "training done" "$OUT/up-$seed.log" || { echo "pse up seed $seed did not reach its budget: $OUT/up-$seed.log" >&2; exit 1; }
  for run in train up; do
    weights=$(ls "$OUT/$run-$seed/checkpoints/"ckpt-*.pb | tail -1)
    if [ "$run" = train ]; then seconds=$train_s; else seconds=$up_s; fi
    line=$("$PSE" eval --weights "$weights" --config "$CONFIG" --episodes 100 --seed 1000 --json)
    echo "{\"seed\": $seed, \"run\": \"$run\", \"seconds\": $seconds, \"eval\": $line}" >> "$OUT/runs.jsonl"
  done
  echo "seed $seed: pse train $train_s s, pse up $up_s s"
done

awk '
  function field(name,   m) { if (match($0, "\"" name "\": [-0-9.e+]+")) { m = substr($0, RSTART, RLENGTH); sub(/.*: /, "", m); return m + 0 } return "nan" }
  function stats(label, a, k,   i, mean, sd) {
    mean = 0; for (i = 1; i <= k; i++) mean += a[i] / k
    sd = 0; for (i = 1; i <= k; i++) sd += (a[i] - mean) ^ 2; sd = k > 1 ? sqrt(sd / (k - 1)) : 0
    h = k > 1 ? t[k - 1] * sd / sqrt(k) : 0
    printf "%-34s %9.4f ± %.4f  [%.4f, %.4f]  (", label, mean, sd, mean - h, mean + h
    for (i = 1; i <= k; i++) printf "%s%.4f", (i > 1 ? " " : ""), a[i]; print ")"
  }
  BEGIN { split("12.71 4.303 3.182 2.776 2.571 2.447 2.365 2.306 2.262 2.228", t, " ")
          split("seconds success_rate risky_state_rate collisions_per_episode mean_return", names, " ") }
  { run = ($0 ~ /"run": "up"/) ? "up" : "train"; n[run]++
    for (j = 1; j <= 5; j++) v[run, j, n[run]] = field(names[j]) }
  END {
    for (r = 1; r <= 2; r++) { run = r == 1 ? "train" : "up"
      for (j = 1; j <= 5; j++) { delete a; for (i = 1; i <= n[run]; i++) a[i] = v[run, j, i]; stats(run " " names[j], a, n[run]) } }
    delete a; for (i = 1; i <= n["up"]; i++) a[i] = v["up", 1, i] / v["train", 1, i]
    stats("seconds, service / pse train", a, n["up"])
  }' "$OUT/runs.jsonl" | tee "$OUT/summary.txt"
