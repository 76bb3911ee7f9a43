#!/bin/sh
# A probe of PSE settings against the baseline (docs/learning_experiments.md §12-13): the baseline's runs by
# `pse experiment`, then each probe config's runs by `pse train`, two seeds at a time as the baseline's ran, in
# folders named as `pse experiment` names its pse runs; `pse experiment` (which reuses finished runs) then pairs
# them with the baseline's and writes OUT/<probe>/summary.json (steps and wall time to the baseline's final
# return, the paired difference's mean, sample sd and 95 % interval). Run from the repository root with nothing
# else running:
#
#   [VARIANT=pse-d4] [TUNED=1,2,3] bench/pse_probe.sh BASE_CONFIG LEVEL FIRST_SEED SEEDS STEPS OUT PROBE.pbtxt...
#
# TUNED names the seeds the probes' settings were chosen on (summary.json's tuned_on_seeds), for held-out runs.
# Without VARIANT each probe trains as its config says (its own `variant: PSE` settings); with it, `pse train
# --variant VARIANT` overrides them as the grid's cells do.
# Rerunning reuses finished runs; one stopped part-way starts again from nothing.
set -eu
[ $# -ge 7 ] || { sed -n 2,16p "$0" >&2; exit 2; }
BASE=$1 LEVEL=$2 FIRST=$3 SEEDS=$4 STEPS=$5 OUT=$6
shift 6
PSE=${PSE:-build/bin/pse}
CELL=${VARIANT:-pse}
"$PSE" experiment --config "$BASE" --variants baseline --levels "$LEVEL" --seeds "$SEEDS" --first-seed "$FIRST" \
  --steps "$STEPS" --jobs 2 --out "$OUT/base"

# pse train on probe $1, seed $2, into run folder $3 (log beside it); a run whose train.csv reached the
# budget is kept, as pse experiment keeps its own (so a changed probe config needs a fresh OUT).
train() {
  if [ -f "$3/train.csv" ] && [ "$(tail -n 1 "$3/train.csv" | cut -d, -f2)" -ge "$STEPS" ] 2>/dev/null; then return 0; fi
  "$PSE" train --config "$1" ${VARIANT:+--variant "$VARIANT"} --level "$LEVEL" --seed "$2" --steps "$STEPS" --out "$3" > "$3.log" 2>&1 ||
    { echo "seed $2 failed: $3.log" >&2; return 1; }
}

for probe in "$@"; do
  name=$(basename "$probe" .pbtxt)
  mkdir -p "$OUT/$name"
  cp -r "$OUT"/base/baseline-l"$LEVEL"-s* "$OUT/$name/"
  s=$FIRST
  last=$((FIRST + SEEDS - 1))
  while [ "$s" -le "$last" ]; do
    if [ "$s" -lt "$last" ]; then
      train "$probe" "$s" "$OUT/$name/$CELL-l$LEVEL-s$s" &
      first=$!
      failed=0
      train "$probe" $((s + 1)) "$OUT/$name/$CELL-l$LEVEL-s$((s + 1))" || failed=1
      wait "$first" || failed=1
      [ "$failed" = 0 ] || exit 1
      s=$((s + 2))
    else
      train "$probe" "$s" "$OUT/$name/$CELL-l$LEVEL-s$s"
      s=$((s + 1))
    fi
  done
  "$PSE" experiment --config "$BASE" --variants baseline,"$CELL" --levels "$LEVEL" --seeds "$SEEDS" --first-seed "$FIRST" \
    --steps "$STEPS" --jobs 2 ${TUNED:+--tuned-on "$TUNED"} --out "$OUT/$name"
done
