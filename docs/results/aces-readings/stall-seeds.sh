#!/usr/bin/env bash
# The TF babbling walk's stall exit on the rotunda probe over three networks (seeds 1–3), with
# Eq. 4's signed mean and σ half the mean edge length: on one network its effect cannot be told
# from the network's. Resumable.
#   SODA=target/release/soda OUT=DIR docs/results/aces-readings/stall-seeds.sh
set -euo pipefail
SODA=${SODA:-target/release/soda}
OUT=${OUT:-results/aces-readings}
resume=(); [[ -f "$OUT/stall-seeds/sweep.json" ]] && resume=(--resume)
"$SODA" sweep aces --vary 'agent.babble.stall_ends_option=false|true' --seeds 3 --backend in-process \
  --quiet ${PIPELINES:+--pipelines $PIPELINES} --set 'protocol.agents=["options"]' --goal -0.5,-17.6,1.2 \
  --set 'agent.hc.stop_rule="mean"' --set gng.feature_width=0.5 --out "$OUT/stall-seeds" "${resume[@]}"
