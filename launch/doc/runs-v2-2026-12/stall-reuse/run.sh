#!/usr/bin/env bash
# A/B of keeping a stalled robot's exact ranges (e97129a) against the commit before (c10845c),
# the two builds alternating, on ACES under Eq. 1 alone (where options run on pressed against
# walls). BASE and NEW are folders holding soda, soda-sim, soda-perception and soda-agent of
# each build. Wall seconds go to stdout; each run's files must match the other build's.
set -euo pipefail
: "${BASE:?folder of the c10845c binaries}" "${NEW:?folder of the e97129a binaries}"
out=${OUT:-/tmp/stall-reuse}
cd "$(dirname "$0")/../../../.."
for round in 1 2 3; do
  for b in BASE NEW; do
    dir=${!b}
    rm -rf "$out/quick-$b"
    s=$(date +%s.%N)
    "$dir/soda" experiment aces --set agent.tf.stall_terminates=false --set protocol.episodes=60 \
      --out "$out/quick-$b" >/dev/null 2>&1
    echo "quick $round $b $(echo "$(date +%s.%N) - $s" | bc)"
  done
  cmp "$out/quick-BASE/summary.md" "$out/quick-NEW/summary.md"
done
for round in 1 2; do
  for b in BASE NEW; do
    dir=${!b}
    rm -rf "$out/shard-$b"
    s=$(date +%s.%N)
    "$dir/soda" experiment aces --scale paper --shard 20/50 --backend in-process --quiet --out "$out/shard-$b" >/dev/null 2>&1
    echo "shard $round $b $(echo "$(date +%s.%N) - $s" | bc)"
    cmp "$out/shard-$b/episodes.csv" launch/doc/aces-paper/shard-20-of-50/episodes.csv
  done
done
