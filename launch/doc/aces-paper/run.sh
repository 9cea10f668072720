#!/usr/bin/env bash
# Fig. 9 at the paper's scale: `soda experiment aces --scale paper` (10 networks × 5 trials ×
# 1000 episodes for each agent, 30,000-step episodes), in shards one after another at the
# lowest priority. Each shard's folder (manifest, episodes.csv, networks, invocation with its
# wall time) is kept here when whole; once every unit is in a kept shard, they are merged into
# merged/.
#
# The run was split 10 ways; shard K of 10 is shards K, K+10, …, K+40 of 50, and a shard
# resumes only from its finished units (a unit is 1000 episodes of ~30 M steps), so shards
# not started as tenths run as those fiftieths: two units, minutes each, little lost when a
# session ends. The merge takes both kinds.
#
# The merge takes only shards of one build (it compares the commit in their manifests), so
# every shard runs the binary of commit $commit. When that binary is missing, the script builds
# it in a worktree of its own under target/. The merge itself needs a soda that merges shards
# of different counts: target/release/soda of this checkout. Run again to continue: a kept shard
# is skipped, an interrupted one resumes (its finished units are kept).
set -uo pipefail
cd "$(dirname "$0")/../../.."
here=launch/doc/aces-paper
commit=b1ee12be64b7a95a28dee3c348e5a2a9d660a52c
bins=target/aces-paper-${commit:0:7}
scratch=${SCRATCH:-/work/aces-paper}
mkdir -p "$scratch"
if [ ! -x "$bins/soda" ]; then
  src=target/aces-paper-src-${commit:0:7}
  [ -d "$src" ] || git worktree add --detach "$src" "$commit" || exit 1
  (cd "$src" && nice -n 19 cargo build --release -p soda-launch --bins) || exit 1
  mkdir -p "$bins"
  for b in soda soda-sim soda-perception soda-agent; do cp "$src/target/release/$b" "$bins/"; done
fi
"$bins/soda" --version | grep -q "${commit}" || { echo "$bins/soda is not commit $commit" >&2; exit 1; }
shard() { # K N: runs shard K/N unless kept, then keeps it
  local k=$1 n=$2 keep=$here/shard-$1-of-$2 out=$scratch/shard-$1-of-$2
  [ -f "$keep/manifest.json" ] && return 0
  [ "$n" = 10 ] && out=$scratch/shard-$k
  local resume=; [ -f "$out/manifest.json" ] && resume=--resume
  echo "== shard $k/$n $resume ($(date -u +%H:%M))" >&2
  nice -n 19 "$bins/soda" experiment aces --scale paper --shard "$k/$n" --backend in-process --quiet \
    --out "$out" $resume < /dev/null > "$out.log" 2>&1 || { echo "shard $k/$n failed: see $out.log" >&2; return 1; }
  mkdir -p "$keep"
  cp -r "$out"/{manifest.json,episodes.csv,invocation.json,gng,summary.md} "$keep/"
}
# The shards that make tenth K, a line "J N" each: the tenth itself if it was kept or started
# as one, else its five fiftieths.
parts_of() {
  local k=$1
  if [ -f "$here/shard-$k-of-10/manifest.json" ] || [ -f "$scratch/shard-$k/manifest.json" ]; then
    echo "$k 10"
  else
    for j in $k $((k + 10)) $((k + 20)) $((k + 30)) $((k + 40)); do echo "$j 50"; done
  fi
}
for k in $(seq 1 10); do
  while read -r j n; do shard "$j" "$n" || exit 1; done < <(parts_of "$k")
done
if [ ! -f "$here/merged/summary.md" ]; then
  parts=()
  for k in $(seq 1 10); do
    while read -r j n; do parts+=("$here/shard-$j-of-$n"); done < <(parts_of "$k")
  done
  nice -n 19 cargo build --release -p soda-launch --bin soda || exit 1
  target/release/soda experiment merge "$scratch/merged" "${parts[@]}" || exit 1
  mkdir -p "$here/merged"
  cp "$scratch/merged"/{manifest.json,summary.md,invocation.json,fig9_learning_curves.png,fig9_learning_curves.svg} "$here/merged/"
fi
