#!/usr/bin/env bash
# Keeping the turn of a colliding move, on the rotunda probe over three networks (seeds 1–3), at
# today's defaults (Eq. 4's signed mean, σ half the mean edge length, no stall exit). Its
# baseline, `undo`, is the stall-seeds sweep's `stall_ends_option=false` cells. Resumable.
#   SODA=target/release/soda OUT=DIR docs/results/aces-readings/keep-turn-seeds.sh
set -euo pipefail
SODA=${SODA:-target/release/soda}
OUT=${OUT:-results/aces-readings}
resume=(); [[ -f "$OUT/keep-turn-seeds/sweep.json" ]] && resume=(--resume)
"$SODA" sweep aces --vary 'sim.collision="keep_turn"' --seeds 3 --backend in-process --quiet \
  --set 'protocol.agents=["options"]' --goal -0.5,-17.6,1.2 --out "$OUT/keep-turn-seeds" "${resume[@]}"
