#!/bin/sh
# After run.sh: criterion scans, the build before the sector index (311de99, in
# /tmp/base-target) and the current build alternating, two rounds; then paper-scale ACES shards
# 7 and 44 of 50 byte for byte with the kept ones; then the peak memory of `soda bench --map
# aces3` for each build. Run from the repository; output goes beside this script.
D=launch/doc/runs-v2-2026-12/sectors
for round in 1 2; do
  for build in base new; do
    if [ $build = base ]; then T=/tmp/base-target/release/deps; else T=target/release/deps; fi
    echo "== round $round $build"
    $T/sim-1ffcc4471efbaada --bench 'scan_(exact|walk)/' 2>&1 | grep -E "^scan_|time:"
  done
done > $D/criterion.txt
OUT=/tmp/sectors-shards launch/doc/runs-v2-2026-12/chunks/shards.sh 7 44 > $D/shards.txt
for build in base new; do
  if [ $build = base ]; then B=/tmp/base-target/release/soda; else B=target/release/soda; fi
  /usr/bin/time -f "$build: peak RSS %M KB, %e s" $B bench --map aces3 --json > /dev/null 2>> $D/memory.txt
done
