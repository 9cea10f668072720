#!/bin/sh
# The quick ACES experiment at the current build, through the pipeline (the default command), on
# the built-in aces3-traced, its summary and manifest kept here (quick-aces3-traced/), and on
# aces3, its summary compared byte for byte with the committed record (../aces/). Run from the
# repository. Appends to quick.txt.
D=launch/doc/runs-v2-2026-12/traced
for m in aces3-traced aces3; do
  rm -rf /tmp/traced-quick-$m
  s=$(date +%s.%N)
  target/release/soda experiment aces --map $m --out /tmp/traced-quick-$m --quiet > /dev/null 2>&1
  echo "aces quick on $m: exit $?, $(echo "$(date +%s.%N) - $s" | bc) s" >> $D/quick.txt
done
mkdir -p $D/quick-aces3-traced && cp /tmp/traced-quick-aces3-traced/summary.md /tmp/traced-quick-aces3-traced/manifest.json $D/quick-aces3-traced/
if cmp -s /tmp/traced-quick-aces3/summary.md launch/doc/runs-v2-2026-12/aces/summary.md; then
  echo "aces3: summary.md the same bytes as the committed one" >> $D/quick.txt
else
  echo "aces3: summary.md differs from the committed one:" >> $D/quick.txt
  diff /tmp/traced-quick-aces3/summary.md launch/doc/runs-v2-2026-12/aces/summary.md >> $D/quick.txt
fi
