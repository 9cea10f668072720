#!/bin/sh
# Criterion scans, the build before the chunked sweep (c78c145, built in a worktree into
# /tmp/base-target) and the current build, alternating, two rounds. Run from the repository.
for round in 1 2; do
  for build in base new; do
    if [ $build = base ]; then B=/tmp/base-target/release/deps/sim-1ffcc4471efbaada; else B=target/release/deps/sim-1ffcc4471efbaada; fi
    echo "== round $round $build"
    $B --bench 'scan_(exact|walk)/' 2>&1 | grep -E "^scan_|time:"
  done
done
