#!/bin/sh
# `soda bench --json --map M` on aces, aces3 and aces3 simplified within 0.1 m: the build before
# the sector index (311de99, built in a worktree into /tmp/base-target) and the current build
# alternating, two rounds (ROUNDS="3 4 5" for more). Run from this folder; REPO is the repository (default: four up). The
# simplified map is aces3.toml with `wall_tolerance = 0.1`, made under $REPO/target/maps.
REPO=${REPO:-$(cd "$(dirname "$0")/../../../.." && pwd)}
M=$REPO/target/maps
mkdir -p $M && cp $REPO/maps/aces3.pgm $REPO/maps/aces3.yaml $M/
sed 's/^grid = "aces3.yaml"/grid = "aces3.yaml"\nwall_tolerance = 0.1/' $REPO/maps/aces3.toml > $M/aces3-0.1.toml
for round in ${ROUNDS:-1 2}; do
  for build in base new; do
    if [ $build = base ]; then B=/tmp/base-target/release/soda; else B=$REPO/target/release/soda; fi
    for m in aces aces3 aces3-0.1; do
      map=$m; [ $m = aces3-0.1 ] && map=$M/aces3-0.1.toml
      uptime > $build-$m-$round.uptime
      $B bench --map $map --json > $build-$m-$round.json 2> /dev/null
    done
  done
done
