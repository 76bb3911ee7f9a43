#!/bin/sh
# The robot loop's table (docs/robots.md): a formation-change policy from pse train, then, for each
# level, pse robots (8 pse-robot processes driving pse mocap's real-time world, 20 episodes) beside
# pse eval on the same weights and seeds. Each level takes about 6 minutes of real time.
#   bench/robot_loop.sh OUT [LEVELS]
#   bench/robot_loop.sh runs/robots "2 3"
# Nothing else should run beside it: the loop's timing (on time / late commands, latency) is measured.
set -eu
OUT=$1
LEVELS=${2:-"2 3"}
PSE=${PSE:-build/bin/pse}
CONFIG=configs/formation_change.pbtxt
mkdir -p "$OUT"
if [ ! -f "$OUT/train/checkpoints/ckpt-00000000.pb" ]; then
  "$PSE" train --config "$CONFIG" --out "$OUT/train" > "$OUT/train.log" 2>&1
fi
WEIGHTS=$(ls "$OUT"/train/checkpoints/ckpt-*.pb | tail -1)
for level in $LEVELS; do
  "$PSE" robots --config "$CONFIG" --level "$level" --weights "$WEIGHTS" --robots 8 --episodes 20 \
    --logs "$OUT/level-$level" --json | tail -1 > "$OUT/level-$level.json"
  echo "level $level: $(cat "$OUT/level-$level.json")"
done
