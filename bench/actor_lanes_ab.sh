#!/bin/sh
# Interleaved A/B of services.actor_lanes 1 (A) against 2 (B) on this machine's two cores: the config
# with each setting, run by bench/service_ab.sh (pse up with the config's own actors for SECONDS,
# trained env steps/s after 20 s, the first setting alternating from pair to pair; B / A is
# lanes 2 / lanes 1).
#   bench/actor_lanes_ab.sh PAIRS CONFIG OUT [SECONDS]
#   bench/actor_lanes_ab.sh 4 configs/navigation.pbtxt runs/lanes 80    # about 11 minutes
# BIN=DIR runs another build's binaries (default build/bin).
# Nothing else should run beside it.
set -eu
PAIRS=$1
CONFIG=$2
OUT=$3
SECONDS_EACH=${4:-80}
BIN=${BIN:-build/bin}  # The build whose pse, pse-learner, … run.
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

# A = lanes 1, B = lanes 2, on the same build.
exec "$(dirname "$0")/service_ab.sh" "$PAIRS" "$OUT" "$SECONDS_EACH" "$BIN" "$OUT/lanes1.pbtxt" "$BIN" "$OUT/lanes2.pbtxt"
