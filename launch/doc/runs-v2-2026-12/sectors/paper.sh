#!/usr/bin/env bash
# The paper-scale ACES run's fiftieths at the current build (the sector index), in process, one
# after another, each compared with the kept run of b1ee12b (launch/doc/aces-paper/): with the
# kept fiftieth byte for byte, or, where that run kept the tenth instead, row for row with the
# tenth's rows of the same trials. Appends a line a shard to paper.txt beside this script and
# skips the shards already there, so running it again continues. Run from the repository with
# target/release/soda built; shards run in ${SCRATCH:-/tmp/sectors-paper} and are not kept.
set -uo pipefail
D=launch/doc/runs-v2-2026-12/sectors
K=launch/doc/aces-paper
out=${SCRATCH:-/tmp/sectors-paper}
mkdir -p "$out"
touch $D/paper.txt
for j in $(seq 1 50); do
  grep -q "^shard $j/50 " $D/paper.txt && continue
  rm -rf "$out/shard-$j"
  s=$(date +%s.%N)
  target/release/soda experiment aces --scale paper --shard "$j/50" --backend in-process --quiet \
    --out "$out/shard-$j" < /dev/null > /dev/null 2>&1 || { echo "shard $j/50 failed" >&2; exit 1; }
  t=$(echo "$(date +%s.%N) - $s" | bc)
  new=$out/shard-$j/episodes.csv
  if [ -f "$K/shard-$j-of-50/episodes.csv" ]; then
    if cmp -s "$new" "$K/shard-$j-of-50/episodes.csv"; then how="the kept fiftieth's bytes"; else how="DIFFERS from the kept fiftieth"; fi
  else
    tenth=$K/shard-$(( (j - 1) % 10 + 1 ))-of-10/episodes.csv
    ids=$(awk -F, 'NR > 1 { print $6 }' "$new" | sort -u | tr '\n' ' ')
    if diff -q <(tail -n +2 "$new" | sort) <(awk -F, -v ids="$ids" 'BEGIN { n = split(ids, a, " "); for (i = 1; i <= n; i++) want[a[i]] = 1 } NR > 1 && ($6 in want)' "$tenth" | sort) > /dev/null; then
      how="the kept tenth's rows of its trials"
    else
      how="DIFFERS from the kept tenth's rows"
    fi
  fi
  echo "shard $j/50 $t s, episodes.csv $how" >> $D/paper.txt
  rm -rf "$out/shard-$j"
done
