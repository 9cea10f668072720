#!/usr/bin/env bash
# Paper-scale ACES shards with the current build, in process, each
# compared byte for byte with the kept shard of b1ee12b (launch/doc/aces-paper/). Wall
# seconds to stdout. Run from the repository with target/release/soda built.
set -uo pipefail
out=${OUT:-/tmp/chunk-shards}
for j in "$@"; do
  rm -rf "$out/shard-$j"
  s=$(date +%s.%N)
  target/release/soda experiment aces --scale paper --shard "$j/50" --backend in-process --quiet \
    --out "$out/shard-$j" >/dev/null 2>&1
  t=$(echo "$(date +%s.%N) - $s" | bc)
  if cmp -s "$out/shard-$j/episodes.csv" "launch/doc/aces-paper/shard-$j-of-50/episodes.csv"; then
    echo "shard $j/50 $t s, episodes.csv the same bytes"
  else
    echo "shard $j/50 $t s, episodes.csv DIFFERS"
  fi
done
