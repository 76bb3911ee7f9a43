#!/bin/sh
# The service's flow-control measurements (docs/results/service/README.md), rerunnable:
#   bench/service_experiments.sh [OUT]      (about 65 minutes on 2 cores; run nothing else meanwhile)
# 1. time to a return, pse up (2 actors, the configs as shipped) against pse train, seeds 2-4
#    (seed 1 chose the settings: prefetch_batches 1 with decoupled PPO), navigation and formation
#    change, 240 s of pse train each (its returns at 60 s and 240 s are the targets), 1.25 times
#    that of pse up;
# 2. the stale-dropped share with 1, 2 and 4 actors (navigation, 40 s each);
# 3. scaling: learner (with replay and quantifier) on CPU 0, actors on CPU 1, 1, 2 and 4 actors,
#    mappo.batch FIXED and FRESH, 80 s each, time to -135 read from status.csv.
set -eu
OUT=${1:-docs/results/service}
PSE=${PSE:-build/bin/pse}
mkdir -p "$OUT/raw"

for config in navigation:240 formation_change:240; do
  "$PSE" bench pipeline --configs "configs/${config%:*}.pbtxt" --seeds 2,3,4 --seconds "${config#*:}" --actors 2 \
    --keep "$OUT/raw/pipeline_${config%:*}" | tee "$OUT/raw/pipeline_${config%:*}.txt"
done

for actors in 1 2 4; do
  "$PSE" up --config configs/navigation.pbtxt --actors "$actors" --duration 40 --out "$OUT/raw/stale-$actors" \
    --run "stale-$actors" > "$OUT/raw/stale-$actors.log"
done

for batch in FIXED FRESH; do
  sed "s/^mappo {/mappo {\n  batch: $batch/" configs/navigation.pbtxt > "$OUT/raw/navigation_$batch.pbtxt"
  for actors in 1 2 4; do
    "$PSE" up --config "$OUT/raw/navigation_$batch.pbtxt" --actors "$actors" --duration 80 \
      --learner-cpus 0 --actor-cpus 1 --out "$OUT/raw/scaling-$batch-$actors" --run "scaling-$batch-$actors" \
      > "$OUT/raw/scaling-$batch-$actors.log"
  done
done
# The scaling figure: mean return against wall time, one line per run.
mkdir -p docs/results/scaling
plot=""
for batch in FIXED FRESH; do
  for actors in 1 2 4; do
    plot="$plot${plot:+, }'$OUT/raw/scaling-$batch-$actors/status.csv' using 1:4 with lines title '$batch, $actors actor(s)'"
  done
done
gnuplot -e "set terminal pngcairo size 900,520; set output 'docs/results/scaling/navigation_return_vs_time.png';
  set datafile separator ','; set xlabel 'seconds (pse up, learner on CPU 0, actors on CPU 1)'; set ylabel 'mean return';
  set yrange [-200:-110]; set grid; set key bottom right; set arrow from graph 0, first -135 to graph 1, first -135 nohead dt 2;
  plot $plot"
# Keep the CSVs and logs of the runs, not their checkpoints.
find "$OUT/raw" -name checkpoints -type d -prune -exec rm -rf {} +
find "$OUT/raw" -name logs -type d -prune -exec rm -rf {} +
