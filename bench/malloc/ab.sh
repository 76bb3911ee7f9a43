#!/bin/sh
# Interleaved A/B of two builds' bin folders (glibc's malloc against tcmalloc,
# or any two) on both kinds of run: pse train for a fixed step budget, each
# pair's order alternating (its last row's steps_per_s, in OUT/train.txt as
# "pair train side rate" lines, summarised by bench/malloc/summary.sh), then
# the service by bench/service_ab.sh (pse up for UP_SECONDS, trained env
# steps/s after 20 s, in OUT/up/).
#
# usage: bench/malloc/ab.sh PAIRS OUT BIN_A BIN_B [CONFIG] [UP_SECONDS] [TRAIN_STEPS]
#   e.g. bench/malloc/ab.sh 6 runs/malloc /tmp/bin_glibc build/bin   (from the repository's root)
# The results in docs/results/service ("malloc") were made by this script's
# first version (git show e4f8c4f:bench/malloc/ab.sh), which ran each pair's
# pse up runs right after its pse train runs and read the service's rate after 10 s.
set -eu
[ $# -ge 4 ] || { sed -n '2,12p' "$0" >&2; exit 2; }
pairs=$1 out=$2 a=$3 b=$4
config=${5:-configs/navigation.pbtxt} up_s=${6:-50} steps=${7:-400000}
mkdir -p "$out"
: > "$out/train.txt"
i=0
while [ "$i" -lt "$pairs" ]; do
  if [ $((i % 2)) -eq 0 ]; then order="A B"; else order="B A"; fi
  for side in $order; do
    if [ "$side" = A ]; then bin=$a; else bin=$b; fi
    "$bin/pse" train --config "$config" --steps "$steps" --seed 2 --out "$out/train-run" --quiet > "$out/train-run.log" 2>&1 ||
      { echo "ab.sh: $bin/pse train failed: see $out/train-run.log" >&2; exit 1; }
    echo "$i train $side $(tail -1 "$out/train-run/train.csv" | awk -F, '{print $19}')" | tee -a "$out/train.txt"
  done
  i=$((i + 1))
done
bench/malloc/summary.sh "$out/train.txt"
bench/service_ab.sh "$pairs" "$out/up" "$up_s" "$a" "$config" "$b" "$config"
