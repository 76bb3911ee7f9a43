#!/bin/sh
# Formation change as a robot would run it (docs/formation_change.md, "Reported seeds"):
# trains one config on several seeds, two at a time, then measures each run's newest
# weights' mode policy over 100 episodes on seeds training never used (1000-1099), on the
# training terrain and on an unseen one (terrain seed 2), and summarises over the seeds
# (mean, sample sd, 95 % t-interval) per measure.
#   bench/formation_change_robot.sh CONFIG SEEDS OUT [LEVEL]
#   bench/formation_change_robot.sh configs/formation_change.pbtxt "11 12 13 14 15" runs/fcr
# Two trainings at a time on 2 cores; JOBS=1 trains one at a time, so that each training's wall
# time (OUT/sSEED.seconds, the "seconds" of its eval lines) is its own. One OUT per level: a seed
# with OUT/sSEED.done is not trained again, only evaluated. VARIANT=pse-d4 (any of pse train's
# --variant) overrides the config's variant.
set -eu
CONFIG=$1
SEEDS=$2
OUT=$3
LEVEL=${4:-}
PSE=${PSE:-build/bin/pse}
mkdir -p "$OUT"
level_flag=""
[ -n "$LEVEL" ] && level_flag="--level $LEVEL"
variant_flag=""
[ -n "${VARIANT:-}" ] && variant_flag="--variant $VARIANT"

train() {
  seed=$1
  [ -f "$OUT/s$seed.done" ] && return 0  # Trained by an earlier call: rerun the evaluation only.
  # shellcheck disable=SC2086
  t0=$(date +%s.%N)
  "$PSE" train --config "$CONFIG" --seed "$seed" $level_flag $variant_flag --out "$OUT/s$seed" > "$OUT/s$seed.log" 2>&1
  awk "BEGIN { print $(date +%s.%N) - $t0 }" > "$OUT/s$seed.seconds"
  touch "$OUT/s$seed.done"
}

# Two trainings at a time (JOBS=1: one); a failed one stops the script (its log names the cause).
JOBS=${JOBS:-2}
set -- $SEEDS
while [ $# -gt 0 ]; do
  train "$1" & first=$!
  second=""
  if [ $# -gt 1 ] && [ "$JOBS" -gt 1 ]; then train "$2" & second=$!; fi
  wait "$first" || { echo "training seed $1 failed: $OUT/s$1.log" >&2; exit 1; }
  [ -z "$second" ] || wait "$second" || { echo "training seed $2 failed: $OUT/s$2.log" >&2; exit 1; }
  shift; [ -n "$second" ] && shift
done

: > "$OUT/eval.jsonl"
for seed in $SEEDS; do
  weights=$(ls "$OUT/s$seed/checkpoints/"ckpt-*.pb 2>/dev/null | tail -1)
  [ -n "$weights" ] || { echo "no checkpoint in $OUT/s$seed/checkpoints" >&2; exit 1; }
  for terrain in train unseen; do
    t_flag=""
    [ "$terrain" = unseen ] && t_flag="--terrain-seed 2"
    # shellcheck disable=SC2086
    line=$("$PSE" eval --weights "$weights" --config "$CONFIG" $level_flag $t_flag --episodes 100 --seed 1000 --json)
    seconds=$(cat "$OUT/s$seed.seconds" 2>/dev/null || echo null)
    echo "{\"seed\": $seed, \"terrain\": \"$terrain\", \"seconds\": $seconds, \"eval\": $line}" >> "$OUT/eval.jsonl"
  done
done

# Summary: per terrain and measure, mean ± sample sd and the 95 % t-interval over seeds.
awk '
  function field(name,   m) { if (match($0, "\"" name "\": [-0-9.e+]+")) { m = substr($0, RSTART, RLENGTH); sub(/.*: /, "", m); return m + 0 } return "nan" }
  BEGIN { split("12.71 4.303 3.182 2.776 2.571 2.447 2.365 2.306 2.262 2.228 2.201 2.179 2.160 2.145 2.131 2.120 2.110 2.101 2.093", t, " ") }
  { terrain = ($0 ~ /"terrain": "unseen"/) ? "unseen" : "train"; n[terrain]++
    for (k = 1; k <= 4; k++) { split("success_rate risky_state_rate collisions_per_episode mean_return", names, " ");
      v = field(names[k]); s[terrain, k] += v; q[terrain, k] += v * v; x[terrain, k, n[terrain]] = v } }
  END { split("train unseen", order, " ")
    for (o = 1; o <= 2; o++) { terrain = order[o]; m = n[terrain]; if (m == 0) continue
      printf "%s terrain, %d seeds:\n", terrain, m
      for (k = 1; k <= 4; k++) { mean = s[terrain, k] / m; var = 0
        for (i = 1; i <= m; i++) var += (x[terrain, k, i] - mean) ^ 2
        tq = (m - 1 in t) ? t[m - 1] : 1.96  # Beyond 20 seeds: the normal quantile.
        sd = m > 1 ? sqrt(var / (m - 1)) : 0; half = m > 1 ? tq * sd / sqrt(m) : 0
        printf "  %-24s %10.4f ± %-8.4f 95%% CI [%.4f, %.4f]   per seed:", names[k], mean, sd, mean - half, mean + half
        for (i = 1; i <= m; i++) printf " %.4g", x[terrain, k, i]; printf "\n" } } }' "$OUT/eval.jsonl" | tee "$OUT/summary.txt"
