#!/usr/bin/env bash
# The deviations table's rows that matter most (issue: fidelity II) at the paper's scale: the
# paper-scale T-maze under each variant, in tenths (15 trials each), in process (the same bits
# as through the pipeline), at the lowest priority, with the binary of the paper-scale ACES run
# (results version 2, as every number in the README). Each tenth is kept in
# tmaze-paper-VARIANT/shard-K-of-10/ as it lands; the merge goes to tmaze-paper-VARIANT/merged/.
# Run again to continue; VARIANT=name runs that one alone.
set -uo pipefail
cd "$(dirname "$0")/../../.."
commit=b1ee12be64b7a95a28dee3c348e5a2a9d660a52c
for v in ${VARIANT:-tf-stall-ends hc-cap-50}; do
  (
    here=launch/doc/runs-v2-2026-12/tmaze-paper-$v
    scratch=${SCRATCH:-/work/scratch-v2}/tmaze-paper-$v
    exp=(experiment tmaze --scale paper --variant "$v")
    source launch/doc/shards.sh
    parts=()
    for k in $(seq 1 10); do
      shard "$k" 10 || exit 1
      parts+=("$here/shard-$k-of-10")
    done
    merge_kept "${parts[@]}"
  ) || exit 1
done
