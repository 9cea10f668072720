#!/bin/sh
# After run.sh: criterion scans and the T-maze trial-step, the build before RayWall::lower4
# (3688a26, in /tmp/base-target) and the current build alternating, two rounds; paper-scale
# ACES shards byte for byte; the quick T-maze's summary; three runs of `soda bench --map M` at
# the current build. Run from the repository; output goes beside this script.
D=launch/doc/runs-v2-2026-12/lower4
for round in 1 2; do
  for build in base new; do
    if [ $build = base ]; then T=/tmp/base-target/release/deps; else T=target/release/deps; fi
    echo "== round $round $build"
    $T/sim-1ffcc4471efbaada --bench 'scan_(exact|walk)/' 2>&1 | grep -E "^scan_|time:"
    $T/trial_step-0e085839df4e6323 --bench 'trial_step/(primitive|options)/tmaze/S64xP1' --noplot 2>&1 \
      | grep -E "^trial_step|time:" | grep -v "%"
  done
done > $D/criterion.txt
OUT=/tmp/lower4-shards launch/doc/runs-v2-2026-12/chunks/shards.sh 7 44 > $D/shards.txt
rm -rf /tmp/lower4-tmaze
s=$(date +%s.%N)
target/release/soda experiment tmaze --out /tmp/lower4-tmaze --quiet > /dev/null 2>&1
echo "tmaze quick $(echo "$(date +%s.%N) - $s" | bc) s" > $D/tmaze-quick.txt
if cmp -s /tmp/lower4-tmaze/summary.md launch/doc/runs-v2-2026-12/tmaze/summary.md; then
  echo "summary.md the same bytes as the committed one" >> $D/tmaze-quick.txt
else
  echo "summary.md DIFFERS from the committed one" >> $D/tmaze-quick.txt
fi
for run in 1 2 3; do
  for m in tmaze aces aces3; do
    target/release/soda bench --map $m --json > $D/final-$m-$run.json 2> /dev/null
  done
done
