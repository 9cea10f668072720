#!/bin/sh
# The collision change's results against the kept ones, at the current release build: paper-scale
# ACES fiftieths 7 and 44 (in process; robots under Eq. 1 press against walls) byte for byte with
# the kept ones, and the quick ACES run's summary with the committed record. Run from the
# repository; writes bits.txt beside this script.
D=launch/doc/runs-v2-2026-12/collide
K=launch/doc/aces-paper
: > $D/bits.txt
for j in 7 44; do
  rm -rf /tmp/collide-$j
  s=$(date +%s.%N)
  target/release/soda experiment aces --scale paper --shard $j/50 --backend in-process --quiet --out /tmp/collide-$j < /dev/null > /dev/null 2>&1
  t=$(echo "$(date +%s.%N) - $s" | bc)
  if cmp -s /tmp/collide-$j/episodes.csv $K/shard-$j-of-50/episodes.csv; then how="the kept bytes"; else how="DIFFERS"; fi
  echo "shard $j/50 $t s, episodes.csv $how" >> $D/bits.txt
  rm -rf /tmp/collide-$j
done
rm -rf /tmp/collide-quick
s=$(date +%s.%N)
target/release/soda experiment aces --out /tmp/collide-quick --quiet > /dev/null 2>&1
t=$(echo "$(date +%s.%N) - $s" | bc)
if cmp -s /tmp/collide-quick/summary.md launch/doc/runs-v2-2026-12/aces/summary.md; then how="the committed bytes"; else how="DIFFERS"; fi
echo "quick aces $t s, summary.md $how" >> $D/bits.txt
rm -rf /tmp/collide-quick
