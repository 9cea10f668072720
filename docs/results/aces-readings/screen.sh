#!/usr/bin/env bash
# Each unstated reading of the ACES task, alone and on top of each reading of Eq. 4's statistic,
# on the sensitive probe: the goal at the rotunda, 23 m from the start (options agent, quick
# scale, seed 1: one network, 3 trials × 300 episodes). One sweep per reading, each a grid of
# the three statistics; resumable (run it again to continue).
#   SODA=target/release/soda OUT=DIR docs/results/aces-readings/screen.sh
set -euo pipefail
SODA=${SODA:-target/release/soda}
OUT=${OUT:-results/aces-readings}
rule='agent.hc.stop_rule="mean_abs"|"abs_mean"|"mean"'
common=(--seeds 1 --backend in-process --quiet
  --set 'protocol.agents=["options"]'
  --goal -0.5,-17.6,1.2)
sweep() { # name, then the reading's --sets
  local name=$1; shift
  local resume=(); [[ -f "$OUT/$name/sweep.json" ]] && resume=(--resume)
  [[ -f "$OUT/$name/sweep.md" ]] && return 0
  local t0=$SECONDS
  "$SODA" sweep aces --vary "$rule" "${common[@]}" "$@" --out "$OUT/$name" "${resume[@]}"
  echo "$name $((SECONDS - t0)) s" >> "$OUT/times.txt"
}
sweep base
sweep width-half --set gng.feature_width=0.5
sweep babble-stall --set agent.babble.stall_ends_option=true
sweep hc-ends-outside --set agent.hc.ends_outside=true
sweep hc-q0-10 --set agent.hc.sarsa.q0=10
sweep hc-epsilon --set agent.hc.sarsa.epsilon_0=0.1 --set agent.hc.sarsa.epsilon_inf=0.01 --set agent.hc.sarsa.half_life=100000
sweep window-partial --set 'agent.hc.window_fill="partial"'
sweep keep-turn --set 'sim.collision="keep_turn"'
sweep radius-0.15 --set sim.robot_radius=0.15
sweep radius-0.25 --set sim.robot_radius=0.25
sweep tile-shift --set sim.tile_shift=0.5
sweep noise-half --set sim.motor_noise.k_vv=0.05 --set sim.motor_noise.k_vw=0.05 \
  --set sim.motor_noise.k_wv=0.1 --set sim.motor_noise.k_ww=0.05
