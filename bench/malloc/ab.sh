#!/bin/sh
# Interleaved A/B of two builds' bin folders, glibc's malloc against tcmalloc
# (or any two): pse train for a fixed step budget, then a pse up run of fixed
# length, each pair in alternating order. Prints one line per run: pair, kind,
# build, trained env steps/s (pse train: its last row's steps_per_s; pse up:
# the mean of trained_per_s after the first 10 s).
#
# usage: bench/malloc/ab.sh PAIRS OUT BIN_A BIN_B [CONFIG] [UP_SECONDS] [TRAIN_STEPS]
#   e.g. bench/malloc/ab.sh 6 /tmp/ab.txt /tmp/bin_glibc build/bin   (from the repository's root)
set -eu
pairs=$1 out=$2 a=$3 b=$4
config=${5:-configs/navigation.pbtxt} up_s=${6:-50} steps=${7:-400000}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
: > "$out"
fail() { echo "ab.sh: $1 failed; its output is in $work/log" >&2; trap - EXIT; exit 1; }
i=0
while [ "$i" -lt "$pairs" ]; do
  if [ $((i % 2)) -eq 0 ]; then order="A B"; else order="B A"; fi
  for side in $order; do
    if [ "$side" = A ]; then bin=$a; else bin=$b; fi
    "$bin/pse" train --config "$config" --steps "$steps" --seed 2 --out "$work/train" --quiet > "$work/log" 2>&1 ||
      fail "$bin/pse train"
    echo "$i train $side $(tail -1 "$work/train/train.csv" | awk -F, '{print $19}')" | tee -a "$out"
  done
  for side in $order; do
    if [ "$side" = A ]; then bin=$a; else bin=$b; fi
    rm -rf "$work/up"
    "$bin/pse" up --config "$config" --actors 2 --duration "$up_s" --steps 0 --seed 2 --out "$work/up" > "$work/log" 2>&1 ||
      fail "$bin/pse up"
    echo "$i up $side $(awk -F, 'NR > 1 && $1 > 10 {s += $17; n++} END {printf "%.0f", n ? s / n : 0}' "$work/up/status.csv")" | tee -a "$out"
  done
  i=$((i + 1))
done
