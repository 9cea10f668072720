#!/usr/bin/env bash
# The ACES task itself (59 m, the map's goal) at quick scale, seed 1, both agents, 1000
# episodes (the paper's count), for Eq. 4's readings on the version-3 defaults; resumable (run
# it again to continue).
#   SODA=target/release/soda OUT=DIR docs/results/aces-readings/task.sh
set -euo pipefail
SODA=${SODA:-target/release/soda}
OUT=${OUT:-results/aces-readings}
sweep() { # name, then the sweep's flags
  local name=$1; shift
  local resume=(); [[ -f "$OUT/$name/sweep.json" ]] && resume=(--resume)
  [[ -f "$OUT/$name/sweep.md" ]] && return 0
  local t0=$SECONDS
  "$SODA" sweep aces --seeds 1 --backend in-process --quiet "$@" --out "$OUT/$name" "${resume[@]}"
  echo "$name $((SECONDS - t0)) s" >> "$OUT/times.txt"
}
sweep task-1000 --vary 'agent.hc.stop_rule="mean_abs"|"mean"' --set protocol.episodes=1000
