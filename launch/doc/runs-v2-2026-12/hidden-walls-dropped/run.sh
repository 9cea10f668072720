#!/bin/sh
# Hidden walls passed over, and an end's side of a beam from the end itself: the build before
# (fef06eb, built in a worktree into /tmp/base-target) and the current one alternating.
# `soda bench --json --map M` and criterion scans, two rounds each; then, with the current
# build, paper-scale ACES shards byte for byte with the kept ones, and the quick T-maze and
# ACES experiments against their committed summaries. Run from the repository; output
# beside this script.
D=launch/doc/runs-v2-2026-12/hidden
for round in 1 2; do
  for build in base new; do
    if [ $build = base ]; then T=/tmp/base-target/release; else T=target/release; fi
    for m in tmaze aces aces3; do
      $T/soda bench --map $m --json > $D/$build-$m-$round.json 2> /dev/null
    done
    echo "== round $round $build" >> $D/criterion.txt
    $T/deps/sim-1ffcc4471efbaada --bench 'scan_(exact|walk)/' 2>&1 | grep -E "^scan_|time:" >> $D/criterion.txt
  done
done
OUT=/tmp/hidden-shards launch/doc/runs-v2-2026-12/chunks/shards.sh 7 44 20 > $D/shards.txt
for e in tmaze aces; do
  rm -rf /tmp/hidden-$e
  s=$(date +%s.%N)
  target/release/soda experiment $e --out /tmp/hidden-$e --quiet > /dev/null 2>&1
  t=$(echo "$(date +%s.%N) - $s" | bc)
  if cmp -s /tmp/hidden-$e/summary.md launch/doc/runs-v2-2026-12/$e/summary.md; then
    echo "$e quick $t s, summary.md the same bytes as the committed one" >> $D/quick.txt
  else
    echo "$e quick $t s, summary.md DIFFERS from the committed one" >> $D/quick.txt
  fi
done
