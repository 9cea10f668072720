#!/usr/bin/env bash
# ε-greedy for the HC options inside navigation (0.1 → 0.01, the navigation learner's schedule)
# on the rotunda probe over three networks (seeds 1–3), at today's defaults (Eq. 4's signed
# mean, σ half the mean edge length, no stall exit). Its baseline, §4.3's ε = 0, is the
# stall-seeds sweep's `stall_ends_option=false` cells. Resumable.
#   SODA=target/release/soda OUT=DIR docs/results/aces-readings/hc-epsilon-seeds.sh
set -euo pipefail
SODA=${SODA:-target/release/soda}
OUT=${OUT:-results/aces-readings}
resume=(); [[ -f "$OUT/hc-epsilon-seeds/sweep.json" ]] && resume=(--resume)
"$SODA" sweep aces --vary 'agent.hc.sarsa.epsilon_0=0.1' --set agent.hc.sarsa.epsilon_inf=0.01 --set agent.hc.sarsa.half_life=100000 --seeds 3 --backend in-process --quiet \
  --set 'protocol.agents=["options"]' --goal -0.5,-17.6,1.2 --out "$OUT/hc-epsilon-seeds" "${resume[@]}"
