#!/bin/sh
# Interleaved A/B of pse up on navigation (2 actors): learner ms/update, wait ms/update over a 40-s window.
# /tmp/bin_old and /tmp/bin_new hold the two builds' build/bin. The awk takes the metrics by position
# (update, prepare, wait, iteration: prometheus-cpp's order in this build); check it before trusting a rerun.
# Runs the old binary first in every pair: alternate the order if you rerun it.
cd /work/main
for i in $(seq 1 ${N:-4}); do for v in old new; do
  OUT=runs/ab_$v; rm -rf $OUT
  /tmp/bin_$v/pse up --config ${CONFIG:-configs/navigation.pbtxt} --actors 2 ${UPFLAGS} --duration 62 --out $OUT > runs/ab_$v.log 2>&1 &
  sleep 18; p=$(pgrep -f "pse-learner"); port=$(ss -ltnp | grep "pid=$p," | grep -o '127.0.0.1:[0-9]*' | head -1)
  a=$(curl -s $port/metrics | grep -E '^pse_learner_seconds_total|^pse_learner_iteration ' | awk '{print $2}' | tr '\n' ' ')
  sleep 40
  b=$(curl -s $port/metrics | grep -E '^pse_learner_seconds_total|^pse_learner_iteration ' | awk '{print $2}' | tr '\n' ' ')
  echo "$v $a | $b" | awk -F'|' '{split($1,x," "); split($2,y," "); printf "%s update %.2f wait %.2f s, its %d, ms/it %.1f, update ms %.1f, wait ms %.2f\n", x[1], y[1]-x[2], y[3]-x[4], y[4]-x[5], 40000/(y[4]-x[5]), 1000*(y[1]-x[2])/(y[4]-x[5]), 1000*(y[3]-x[4])/(y[4]-x[5])}'
  wait
done; done
