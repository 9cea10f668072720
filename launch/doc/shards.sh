# Sourced by a run script (it is not run itself): one long experiment in shards run one after
# another at the lowest priority, each whole shard's folder kept in the repository as it lands,
# so that a run spread over sessions, or machines, loses at most the shard under way.
#
# The caller sets, before sourcing:
#   commit   the 40-digit commit whose binary runs every shard (the merge takes only shards of
#            one build); when target/pinned-<7 digits>/soda is missing it is built in a worktree
#            of its own, target/pinned-src-<7 digits>
#   here     where kept shards go (shard-K-of-N/) and the merged folder (merged/)
#   scratch  where shards run
#   exp      an array: soda's arguments naming the experiment, e.g.
#            (experiment tmaze --scale paper --variant tf-stall-ends)
# and then calls `shard K N [OUT]` for each shard and `merge_kept PART…` once all are kept.
# Run the caller again to continue: a kept shard is skipped, an interrupted one resumes from its
# finished units.
set -uo pipefail
bins=target/pinned-${commit:0:7}
mkdir -p "$scratch"
if [ ! -x "$bins/soda" ]; then
  src=target/pinned-src-${commit:0:7}
  [ -d "$src" ] || git worktree add --detach "$src" "$commit" || exit 1
  (cd "$src" && nice -n 19 cargo build --release -p soda-launch --bins) || exit 1
  mkdir -p "$bins"
  # Older commits built the workers as binaries of their own; later ones are `soda worker`.
  for b in soda soda-sim soda-perception soda-agent; do [ ! -e "$src/target/release/$b" ] || cp "$src/target/release/$b" "$bins/"; done
fi
"$bins/soda" --version | grep -q "${commit}" || { echo "$bins/soda is not commit $commit" >&2; exit 1; }

# shard K N [OUT]: runs shard K of N in OUT (default $scratch/shard-K-of-N) unless it is kept,
# then keeps it: its manifest, rows, invocation (with the wall time) and summary, and each
# network no kept shard of this run holds yet (the merge needs one copy of each).
shard() {
  local k=$1 n=$2 keep=$here/shard-$1-of-$2 out=${3:-$scratch/shard-$1-of-$2}
  [ -f "$keep/manifest.json" ] && return 0
  local resume=; [ -f "$out/manifest.json" ] && resume=--resume
  echo "== shard $k/$n $resume ($(date -u +%H:%M))" >&2
  nice -n 19 "$bins/soda" "${exp[@]}" --shard "$k/$n" --backend in-process --quiet \
    --out "$out" $resume < /dev/null > "$out.log" 2>&1 || { echo "shard $k/$n failed: see $out.log" >&2; return 1; }
  mkdir -p "$keep/gng"
  local g
  for g in "$out"/gng/*.gng; do
    held "$g" || cp "$g" "$keep/gng/"
  done
  cp "$out"/{manifest.json,episodes.csv,invocation.json,summary.md} "$keep/"
}

# held FILE: whether a kept shard of this run already holds this network, byte for byte.
held() {
  local other
  for other in "$here"/shard-*/gng/"$(basename "$1")"; do
    [ -f "$other" ] && cmp -s "$1" "$other" && return 0
  done
  return 1
}

# merge_kept PART…: merges the kept shard folders PART… (with this checkout's soda, which merges
# shards of different counts) into $here/merged, unless that is done.
merge_kept() {
  [ -f "$here/merged/summary.md" ] && return 0
  nice -n 19 cargo build --release -p soda-launch --bin soda || exit 1
  rm -rf "$scratch/merged"
  target/release/soda experiment merge "$scratch/merged" "$@" || exit 1
  mkdir -p "$here/merged"
  cp "$scratch/merged"/{manifest.json,summary.md,invocation.json,*.png,*.svg} "$here/merged/"
}
