#!/bin/sh
# RayWall's end test from the ends themselves: paper-scale ACES shards byte for byte with the
# kept ones, and the quick T-maze's summary against the committed one, with the current
# build. Run from the repository; output beside this script.
D=launch/doc/runs-v2-2026-12/ends
OUT=/tmp/ends-shards launch/doc/runs-v2-2026-12/chunks/shards.sh 7 44 20 > $D/shards.txt
rm -rf /tmp/ends-tmaze
s=$(date +%s.%N)
target/release/soda experiment tmaze --out /tmp/ends-tmaze --quiet > /dev/null 2>&1
t=$(echo "$(date +%s.%N) - $s" | bc)
if cmp -s /tmp/ends-tmaze/summary.md launch/doc/runs-v2-2026-12/tmaze/summary.md; then
  echo "tmaze quick $t s, summary.md the same bytes as the committed one" > $D/quick.txt
else
  echo "tmaze quick $t s, summary.md DIFFERS from the committed one" > $D/quick.txt
fi
