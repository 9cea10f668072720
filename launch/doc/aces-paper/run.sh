#!/usr/bin/env bash
# Fig. 9 at the paper's scale: `soda experiment aces --scale paper` (10 networks × 5 trials ×
# 1000 episodes for each agent, 30,000-step episodes), in shards one after another at the
# lowest priority, through ../shards.sh (which keeps each whole shard here and merges them into
# merged/ once every unit is in a kept shard). Run again to continue.
#
# The run was split 10 ways; shard K of 10 is shards K, K+10, …, K+40 of 50, and a shard
# resumes only from its finished units (a unit is 1000 episodes of ~30 M steps), so shards
# not started as tenths run as those fiftieths: two units, minutes each, little lost when a
# session ends. The merge takes both kinds.
set -uo pipefail
cd "$(dirname "$0")/../../.."
commit=b1ee12be64b7a95a28dee3c348e5a2a9d660a52c
here=launch/doc/aces-paper
scratch=${SCRATCH:-/work/aces-paper}
exp=(experiment aces --scale paper)
source launch/doc/shards.sh
# The shards that make tenth K, a line "J N" each: the tenth itself if it was kept, else its
# five fiftieths.
parts_of() {
  local k=$1
  if [ -f "$here/shard-$k-of-10/manifest.json" ]; then
    echo "$k 10"
  else
    for j in $k $((k + 10)) $((k + 20)) $((k + 30)) $((k + 40)); do echo "$j 50"; done
  fi
}
parts=()
for k in $(seq 1 10); do
  while read -r j n; do
    shard "$j" "$n" || exit 1
    parts+=("$here/shard-$j-of-$n")
  done < <(parts_of "$k")
done
merge_kept "${parts[@]}"
