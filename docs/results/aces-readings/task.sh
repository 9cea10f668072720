#!/usr/bin/env bash
# The ACES task itself (the map's goal) at quick scale, seed 1, 1000 episodes (the paper's count),
# at the version-3 defaults: Eq. 6's constants halved and a 40-unit network (options only), and
# the hand-drawn 40 m floor (both agents). The defaults' own run is docs/results/aces-quick-1000-v3.
# Each run is resumable: run the script again to continue.
#   SODA=target/release/soda OUT=DIR docs/results/aces-readings/task.sh
set -euo pipefail
SODA=${SODA:-target/release/soda}
OUT=${OUT:-results/aces-readings}
run() { # folder, then the experiment's flags
  local name=$1; shift
  [[ -f "$OUT/$name/summary.md" ]] && return 0
  local resume=(); [[ -f "$OUT/$name/manifest.json" ]] && resume=(--resume)
  "$SODA" experiment aces --scale quick --seed 1 --set protocol.episodes=1000 --backend in-process \
    "$@" --out "$OUT/$name" "${resume[@]}"
}
options=(--set 'protocol.agents=["options"]')
run task-1000-noise-half --variant motor-noise-half "${options[@]}"
run task-1000-units-40 --set gng.max_units=40 "${options[@]}"
run task-1000-hand-drawn --map aces
