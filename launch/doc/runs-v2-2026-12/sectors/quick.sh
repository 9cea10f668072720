#!/bin/sh
# The quick ACES experiment at the current build, through the pipeline (the default command):
# on aces3 as it is, its summary.md compared byte for byte with the committed one
# (launch/doc/runs-v2-2026-12/aces/), and on aces3 traced within 0.1 m (what the ACES results
# would become with `wall_tolerance = 0.1`), its summary.md kept here. Run from the repository
# after run.sh (which makes target/maps/aces3-0.1.toml).
D=launch/doc/runs-v2-2026-12/sectors
rm -rf /tmp/sectors-aces /tmp/sectors-aces-0.1
s=$(date +%s.%N)
target/release/soda experiment aces --out /tmp/sectors-aces --quiet > /dev/null 2>&1
echo "aces quick on aces3: exit $?, $(echo "$(date +%s.%N) - $s" | bc) s" > $D/quick.txt
if cmp -s /tmp/sectors-aces/summary.md launch/doc/runs-v2-2026-12/aces/summary.md; then
  echo "summary.md the same bytes as the committed one" >> $D/quick.txt
else
  echo "summary.md DIFFERS from the committed one" >> $D/quick.txt
fi
s=$(date +%s.%N)
target/release/soda experiment aces --map target/maps/aces3-0.1.toml --out /tmp/sectors-aces-0.1 --quiet > /dev/null 2>&1
echo "aces quick on aces3 within 0.1 m: exit $?, $(echo "$(date +%s.%N) - $s" | bc) s" >> $D/quick.txt
mkdir -p $D/aces-0.1 && cp /tmp/sectors-aces-0.1/summary.md /tmp/sectors-aces-0.1/manifest.json $D/aces-0.1/
