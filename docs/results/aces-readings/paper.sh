#!/usr/bin/env bash
# The ACES experiment at the paper's scale and rules (no variant) with the chosen defaults, on
# 2 of the 10 networks: 2 networks × 5 trials × 1000 episodes per agent. Resumable.
#   SODA=target/release/soda OUT=DIR docs/results/aces-readings/paper.sh
set -euo pipefail
SODA=${SODA:-target/release/soda}
OUT=${OUT:-results/aces-paper-2}
resume=(); [[ -f "$OUT/manifest.json" ]] && resume=(--resume)
"$SODA" experiment aces --scale paper --set protocol.networks=2 --backend in-process --out "$OUT" "${resume[@]}"
