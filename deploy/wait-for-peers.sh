#!/bin/sh
# Entrypoint of the pse image: waits (bounded) until every name in
# PSE_DDS_PEERS resolves, then runs the command. Cyclone DDS resolves its peer
# list once, at start-up; a peer whose name does not resolve yet is never
# contacted from this side, so waiting here keeps discovery complete however
# the containers or pods are ordered.
#   PSE_DDS_PEERS="replay quantifier learner"   PSE_PEER_WAIT_S=120 (default)
set -eu
deadline=$(( $(date +%s) + ${PSE_PEER_WAIT_S:-120} ))
for peer in ${PSE_DDS_PEERS:-}; do
  until getent hosts "$peer" >/dev/null 2>&1; do
    if [ "$(date +%s)" -ge "$deadline" ]; then
      echo "wait-for-peers: $peer does not resolve after ${PSE_PEER_WAIT_S:-120} s; starting anyway" >&2
      break
    fi
    sleep 1
  done
done
exec "$@"
