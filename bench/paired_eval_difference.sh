#!/bin/sh
# The paired difference of two variants' evaluations, seed by seed, from the eval.jsonl files that
# bench/formation_change_robot.sh writes (training terrain only): per measure, the mean of B − A, its
# sample sd (n − 1) and 95 % t-interval, and the per-seed differences.
#   bench/paired_eval_difference.sh A/eval.jsonl B/eval.jsonl
#   bench/paired_eval_difference.sh runs/claim-baseline/eval.jsonl runs/claim-pse/eval.jsonl
set -eu
A=$1
B=$2
awk '
  function field(name,   m) { if (match($0, "\"" name "\": [-0-9.e+]+")) { m = substr($0, RSTART, RLENGTH); sub(/.*: /, "", m); return m + 0 } return "nan" }
  function seed(   m) { match($0, "\"seed\": [0-9]+"); m = substr($0, RSTART, RLENGTH); sub(/.*: /, "", m); return m }
  BEGIN { split("12.71 4.303 3.182 2.776 2.571 2.447 2.365 2.306 2.262 2.228 2.201 2.179 2.160 2.145 2.131 2.120 2.110 2.101 2.093", t, " ")
          split("success_rate risky_state_rate collisions_per_episode mean_return", names, " ") }
  $0 !~ /"terrain": "train"/ { next }
  FNR == NR { for (k = 1; k <= 4; k++) a[seed(), k] = field(names[k]); next }
  { s = seed(); if (!((s, 1) in a)) next
    n++; order[n] = s
    for (k = 1; k <= 4; k++) d[n, k] = field(names[k]) - a[s, k] }
  END {
    if (n == 0) { print "no seed in both files" > "/dev/stderr"; exit 1 }
    printf "B - A over %d seeds paired by seed (", n; for (i = 1; i <= n; i++) printf "%s%s", (i > 1 ? " " : ""), order[i]; printf "):\n"
    for (k = 1; k <= 4; k++) { mean = 0; for (i = 1; i <= n; i++) mean += d[i, k]; mean /= n
      var = 0; for (i = 1; i <= n; i++) var += (d[i, k] - mean) ^ 2
      sd = n > 1 ? sqrt(var / (n - 1)) : 0; tq = (n - 1 in t) ? t[n - 1] : 1.96; half = n > 1 ? tq * sd / sqrt(n) : 0
      printf "  %-24s %10.4f ± %-8.4f 95%% CI [%.4f, %.4f]   per seed:", names[k], mean, sd, mean - half, mean + half
      for (i = 1; i <= n; i++) printf " %.4g", d[i, k]; printf "\n" } }' "$A" "$B"
