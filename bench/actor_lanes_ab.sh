#!/bin/sh
# Interleaved A/B of services.actor_lanes 1 against 2 on this machine's two cores: pse up with the
# config's own actors for SECONDS, and its trained env steps/s from status.csv between 20 s and the
# end (the start-up left out). Each pair runs both settings, the first one alternating from pair to
# pair (the machine's speed drifts within a session: only a pair's ratio compares). Prints one line per
# run and per pair (lanes 2 / lanes 1), then mean ± sample sd (n - 1) of the pairs' ratios.
#   bench/actor_lanes_ab.sh PAIRS CONFIG OUT [SECONDS]
#   bench/actor_lanes_ab.sh 4 configs/navigation.pbtxt runs/lanes 80    # about 11 minutes
# Nothing else should run beside it.
set -eu
PAIRS=$1
CONFIG=$2
OUT=$3
SECONDS_EACH=${4:-80}
PSE=${PSE:-build/bin/pse}
mkdir -p "$OUT"

[ "$PAIRS" -ge 1 ] || { echo "PAIRS must be at least 1" >&2; exit 1; }
[ "$SECONDS_EACH" -gt 30 ] || { echo "SECONDS must be above 30 (the rate is read after 20 s)" >&2; exit 1; }

# The config with services.actor_lanes set: any setting of its own dropped, the
# field added on the line after "services {" (a block written over several lines).
lanes_config() {
  grep -v '^[[:space:]]*actor_lanes:' "$CONFIG" |
    awk -v lanes="$1" '{ print } /^services \{[[:space:]]*$/ { print "  actor_lanes: " lanes }' > "$OUT/lanes$1.pbtxt"
  grep -q "actor_lanes: $1" "$OUT/lanes$1.pbtxt" ||
    { echo "$CONFIG has no 'services {' line to add actor_lanes to (a block over several lines)" >&2; exit 1; }
}
lanes_config 1
lanes_config 2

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
  if [ $((pair % 2)) -eq 1 ]; then order="1 2"; else order="2 1"; fi
  for lanes in $order; do
    run="$OUT/pair$pair-lanes$lanes"
    rm -rf "$run"
    # --steps 0: no budget, the run lasts its seconds.
    "$PSE" up --config "$OUT/lanes$lanes.pbtxt" --steps 0 --duration "$SECONDS_EACH" --out "$run" > "$run.log" 2>&1 ||
      { echo "pse up failed (pair $pair, lanes $lanes): see $run.log" >&2; exit 1; }
    r=$(rate "$run/status.csv")
    [ "$r" != none ] || { echo "no trained steps after 20 s in $run/status.csv" >&2; exit 1; }
    eval "rate$lanes=$r"
    echo "pair $pair lanes $lanes: $(eval echo \$rate$lanes) trained env steps/s"
  done
  ratio=$(awk "BEGIN { printf \"%.4f\", $rate2 / $rate1 }")
  echo "$ratio" >> "$OUT/ratios.txt"
  echo "pair $pair (lanes $order): lanes 2 / lanes 1 = $ratio"
done
awk '{ x[NR] = $1; s += $1 } END { m = s / NR; for (i = 1; i <= NR; ++i) v += (x[i] - m) ^ 2;
      sd = NR > 1 ? sqrt(v / (NR - 1)) : 0; printf "lanes 2 / lanes 1, trained env steps/s: %.3f ± %.3f (sample sd, %d pairs)\n", m, sd, NR }' \
  "$OUT/ratios.txt"
