#!/bin/sh
# `soda bench --json --map M` on tmaze, aces and aces3: the build before RayWall::lower4
# (3688a26, built in a worktree into /tmp/base-target) and the current build alternating,
# two rounds. Run from the folder the JSON should go to; REPO is the repository (default:
# four up).
REPO=${REPO:-$(cd "$(dirname "$0")/../../../.." && pwd)}
for round in 1 2; do
  for build in base new; do
    if [ $build = base ]; then B=/tmp/base-target/release/soda; else B=$REPO/target/release/soda; fi
    for m in tmaze aces aces3; do
      $B bench --map $m --json > $build-$m-$round.json 2> /dev/null
    done
  done
done
