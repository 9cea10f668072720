#!/bin/sh
# `soda bench --json --map M` on aces and aces3, the build before the chunked sweep (c78c145,
# built in a worktree into /tmp/base-target) and the current build alternating, two rounds.
# Run from the folder the JSON should go to; REPO is the repository (default: three up).
REPO=${REPO:-$(cd "$(dirname "$0")/../../../.." && pwd)}
for round in 1 2; do
  for build in base new; do
    if [ $build = base ]; then B=/tmp/base-target/release/soda; else B=$REPO/target/release/soda; fi
    for m in aces aces3; do
      $B bench --map $m --json > $build-$m-$round.json 2> /dev/null
    done
  done
done
