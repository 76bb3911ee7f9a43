#!/bin/sh
# Interleaved A/B of two service set-ups on this machine: `pse up` of each for SECONDS, and its trained
# env steps/s from status.csv between 20 s and the end (the start-up left out). A set-up is a build's
# bin folder and a config; each pair runs both, the first one alternating from pair to pair (the
# machine's speed drifts within a session: only a pair's ratio compares). Prints one line per run and
# per pair (B / A), then mean ± sample sd (n - 1) and Student's 95 % interval of the pairs' ratios.
#   bench/service_ab.sh PAIRS OUT SECONDS BIN_A CONFIG_A BIN_B CONFIG_B
#   bench/service_ab.sh 4 runs/ab 70 /tmp/old/bin configs/navigation.pbtxt build/bin configs/navigation.pbtxt
# CPUS=0 runs every process on core 0 (`taskset -c`): CPU per trained step, nothing overlapping.
# UP_ARGS_A / UP_ARGS_B: more `pse up` flags for one side (e.g. UP_ARGS_B=--background-idle with one build).
# Nothing else should run on the cores it uses.
set -eu
[ $# -eq 7 ] || { sed -n '2,10p' "$0" >&2; exit 2; }
PAIRS=$1
OUT=$2
SECONDS_EACH=$3
BIN_A=$4
CONFIG_A=$5
BIN_B=$6
CONFIG_B=$7
CPUS=${CPUS:-}
[ "$PAIRS" -ge 1 ] || { echo "PAIRS must be at least 1" >&2; exit 1; }
[ "$SECONDS_EACH" -gt 30 ] || { echo "SECONDS must be above 30 (the rate is read after 20 s)" >&2; exit 1; }
for b in "$BIN_A" "$BIN_B"; do [ -x "$b/pse" ] || { echo "$b/pse is not an executable" >&2; exit 1; }; done
for c in "$CONFIG_A" "$CONFIG_B"; do [ -r "$c" ] || { echo "cannot read $c" >&2; exit 1; }; done
mkdir -p "$OUT"

# Trained env steps/s between the first status row at or after 20 s and the row
# with the most trained steps (a row whose scrape failed reads 0; a restarted
# learner counts again from its checkpoint: neither moves the maximum back).
rate() {
  awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) if ($i == "trained_steps") c = i; next }
           $1 >= 20 && t0 == "" && $c > 0 { t0 = $1; s0 = $c; t = $1; s = $c; next }
           t0 != "" && $c > s { t = $1; s = $c }
           END { if (c == "" || t0 == "" || t <= t0) print "none"; else printf "%.1f\n", (s - s0) / (t - t0) }' "$1"
}

: > "$OUT/ratios.txt"
pair=0
while [ "$pair" -lt "$PAIRS" ]; do
  pair=$((pair + 1))
  if [ $((pair % 2)) -eq 1 ]; then order="A B"; else order="B A"; fi
  for side in $order; do
    if [ "$side" = A ]; then bin=$BIN_A; config=$CONFIG_A; extra=${UP_ARGS_A:-}; else bin=$BIN_B; config=$CONFIG_B; extra=${UP_ARGS_B:-}; fi
    run="$OUT/pair$pair-$side"
    rm -rf "$run"
    # --steps 0: no budget, the run lasts its seconds.
    # shellcheck disable=SC2086 # $extra: flags, split on spaces.
    set -- "$bin/pse" up --config "$config" --steps 0 --duration "$SECONDS_EACH" --out "$run" $extra
    if [ -n "$CPUS" ]; then set -- taskset -c "$CPUS" "$@"; fi
    "$@" > "$run.log" 2>&1 || { echo "pse up failed (pair $pair, $side): see $run.log" >&2; exit 1; }
    [ -f "$run/status.csv" ] || { echo "no status.csv in $run (pair $pair, $side): see $run.log" >&2; exit 1; }
    r=$(rate "$run/status.csv")
    [ "$r" != none ] || { echo "no trained steps after 20 s in $run/status.csv" >&2; exit 1; }
    eval "rate$side=$r"
    echo "pair $pair $side: $r trained env steps/s"
  done
  ratio=$(awk "BEGIN { printf \"%.4f\", $rateB / $rateA }")
  echo "$ratio" >> "$OUT/ratios.txt"
  echo "pair $pair ($order): B / A = $ratio"
done
# Student's t at 0.975 for n - 1 = 1 … 9 degrees of freedom (more pairs: 2.26, a little wide).
awk 'BEGIN { split("12.71 4.30 3.18 2.78 2.57 2.45 2.36 2.31 2.26", t, " ") }
     { x[NR] = $1; s += $1 }
     END { m = s / NR; for (i = 1; i <= NR; ++i) v += (x[i] - m) ^ 2
           if (NR < 2) { printf "B / A, trained env steps/s: %.3f (one pair)\n", m; exit }
           sd = sqrt(v / (NR - 1)); h = t[NR - 1 < 9 ? NR - 1 : 9] * sd / sqrt(NR)
           printf "B / A, trained env steps/s: %.3f ± %.3f (sample sd, %d pairs; 95 %% interval %.3f … %.3f)\n", m, sd, NR, m - h, m + h }' \
  "$OUT/ratios.txt"
