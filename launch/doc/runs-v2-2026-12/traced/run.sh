#!/bin/sh
# `soda bench --json --map M` on the hand-drawn floor and both SLAM maps of the real building,
# in turn, three rounds (ROUNDS="4 5" for more), at the current release build. Run from this
# folder; REPO is the repository (default: four up).
REPO=${REPO:-$(cd "$(dirname "$0")/../../../.." && pwd)}
for round in ${ROUNDS:-1 2 3}; do
  for m in aces aces3 aces3-traced; do
    uptime > $m-$round.uptime
    $REPO/target/release/soda bench --map $m --json > $m-$round.json 2> /dev/null
  done
done
