#!/bin/sh
# `soda bench --maps aces,aces3,aces3-traced --repeats 5 --json`, the build before the collision
# tests' box rejection (built in a worktree into /tmp/base-target) and the current build
# alternating, three rounds (ROUNDS="4 5" for more). Run from this folder; REPO is the
# repository (default: four up).
REPO=${REPO:-$(cd "$(dirname "$0")/../../../.." && pwd)}
for round in ${ROUNDS:-1 2 3}; do
  for build in base new; do
    if [ $build = base ]; then B=/tmp/base-target/release/soda; else B=$REPO/target/release/soda; fi
    uptime > $build-$round.uptime
    $B bench --maps aces,aces3,aces3-traced --repeats 5 --json > $build-$round.json 2> /dev/null
  done
done
