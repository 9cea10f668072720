#!/usr/bin/env bash
# The options agent of the paper-scale ACES experiment with the variant tf-stall-ends (a stalled
# step also ends a TF option), on the same 2 networks as paper.sh (the TF babbling walk is the
# same with or without the variant, so the networks are the same bytes: compare gng/ with cmp).
# The primitive agent runs no TF option: its rows are paper.sh's. Resumable.
#   SODA=target/release/soda OUT=DIR docs/results/aces-readings/paper-stall.sh
set -euo pipefail
SODA=${SODA:-target/release/soda}
OUT=${OUT:-results/aces-paper-2-tf-stall-ends}
resume=(); [[ -f "$OUT/manifest.json" ]] && resume=(--resume)
"$SODA" experiment aces --scale paper --variant tf-stall-ends --set protocol.networks=2 \
  --set 'protocol.agents=["options"]' --backend in-process --out "$OUT" "${resume[@]}"
