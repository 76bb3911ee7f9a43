#!/bin/sh
# pse up against pse train, the runs `pse bench pipeline --keep DIR` kept, as two panels: mean return against
# trained env steps (do they learn alike per step?) and against wall seconds (which is faster?), one line per
# run and seed:
#   bench/service_vs_train_plot.sh DIR OUT.png TITLE
set -eu
DIR=$1
OUT=$2
TITLE=$3
steps="" wall=""
for seed_dir in "$DIR"/0-*; do
  seed=${seed_dir##*/0-}
  [ -f "$seed_dir/train/train.csv" ] && [ -f "$seed_dir/up2/status.csv" ] || continue
  # train.csv: env_steps (2), mean_return (4), wall_s (20); status.csv: seconds (1), mean_return (4), trained_steps (16).
  steps="$steps${steps:+, }'$seed_dir/train/train.csv' every ::1 using (\$2 / 1000):4 with lines lc rgb '#1f77b4' dt $seed title 'pse train, seed $seed', '$seed_dir/up2/status.csv' every ::1 using (\$16 / 1000):(\$16 > 0 ? \$4 : 1/0) with lines lc rgb '#d62728' dt $seed title 'pse up (2 actors), seed $seed'"
  wall="$wall${wall:+, }'$seed_dir/train/train.csv' every ::1 using 20:4 with lines lc rgb '#1f77b4' dt $seed notitle, '$seed_dir/up2/status.csv' every ::1 using 1:(\$16 > 0 ? \$4 : 1/0) with lines lc rgb '#d62728' dt $seed notitle"
done
gnuplot -e "set terminal pngcairo size 1200,480 noenhanced; set output '$OUT'; set datafile separator ',';
  set multiplot layout 1,2 title '$TITLE'; set grid; set ylabel 'mean return';
  set xlabel 'thousand trained env steps'; set key bottom right font ',8'; plot $steps;
  set xlabel 'wall seconds'; plot $wall; unset multiplot"
