#!/usr/bin/env bash
# Fig. 9 at the paper's scale: `soda experiment aces --scale paper` (10 networks × 5 trials ×
# 1000 episodes for each agent, 30,000-step episodes), run as 10 shards one after another at
# the lowest priority. Each shard's folder (manifest, episodes.csv, networks, invocation with
# its wall time) is kept here when whole; once all ten are, they are merged into merged/.
#
# The merge takes only shards of one build (it compares the commit in their manifests), so
# every shard runs the binary of commit $commit. When that binary is missing, the script builds
# it in a worktree of its own under target/. Run again to continue: a kept shard is skipped, an
# interrupted one resumes (its finished units are kept).
set -uo pipefail
cd "$(dirname "$0")/../../.."
here=launch/doc/aces-paper
commit=b1ee12be64b7a95a28dee3c348e5a2a9d660a52c
bins=target/aces-paper-${commit:0:7}
scratch=${SCRATCH:-/work/aces-paper}
shards=10
mkdir -p "$scratch"
if [ ! -x "$bins/soda" ]; then
  src=target/aces-paper-src-${commit:0:7}
  [ -d "$src" ] || git worktree add --detach "$src" "$commit" || exit 1
  (cd "$src" && nice -n 19 cargo build --release -p soda-launch --bins) || exit 1
  mkdir -p "$bins"
  for b in soda soda-sim soda-perception soda-agent; do cp "$src/target/release/$b" "$bins/"; done
fi
"$bins/soda" --version | grep -q "${commit}" || { echo "$bins/soda is not commit $commit" >&2; exit 1; }
for k in $(seq 1 $shards); do
  keep=$here/shard-$k-of-$shards
  [ -f "$keep/manifest.json" ] && continue
  out=$scratch/shard-$k
  resume=; [ -f "$out/manifest.json" ] && resume=--resume
  echo "== shard $k/$shards $resume ($(date -u +%H:%M))" >&2
  nice -n 19 "$bins/soda" experiment aces --scale paper --shard "$k/$shards" --backend in-process --quiet \
    --out "$out" $resume > "$scratch/shard-$k.log" 2>&1 || { echo "shard $k failed: see $scratch/shard-$k.log" >&2; exit 1; }
  mkdir -p "$keep"
  cp -r "$out"/{manifest.json,episodes.csv,invocation.json,gng,summary.md} "$keep/"
done
if [ ! -f "$here/merged/summary.md" ]; then
  "$bins/soda" experiment merge "$scratch/merged" $(for k in $(seq 1 $shards); do echo "$here/shard-$k-of-$shards"; done) || exit 1
  mkdir -p "$here/merged"
  cp "$scratch/merged"/{manifest.json,summary.md,invocation.json,fig9_learning_curves.png,fig9_learning_curves.svg} "$here/merged/"
fi
