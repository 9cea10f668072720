#!/usr/bin/env bash
# Each unstated reading of the ACES task on the sensitive probe: the goal at the rotunda, 23 m
# from the start (options agent, quick scale, seed 1: one network, 3 trials × 300 episodes).
# First the three readings of Eq. 4's statistic on the old defaults (σ the mean edge length, no
# stall exit in the TF babbling walk), then with σ halved, then with σ halved and the stall exit;
# then each other reading on top of that last base (Eq. 4 as the signed mean). One sweep per
# reading; resumable (run it again to continue).
#   SODA=target/release/soda OUT=DIR docs/results/aces-readings/screen.sh
set -euo pipefail
SODA=${SODA:-target/release/soda}
OUT=${OUT:-results/aces-readings}
rules='agent.hc.stop_rule="mean_abs"|"abs_mean"|"mean"'
common=(--seeds 1 --backend in-process --quiet ${PIPELINES:+--pipelines $PIPELINES}
  --set 'protocol.agents=["options"]' --goal -0.5,-17.6,1.2)
sweep() { # name, the --vary, then the reading's --sets
  local name=$1 vary=$2; shift 2
  local resume=(); [[ -f "$OUT/$name/sweep.json" ]] && resume=(--resume)
  [[ -f "$OUT/$name/sweep.md" ]] && return 0
  local t0=$SECONDS
  "$SODA" sweep aces --vary "$vary" "${common[@]}" "$@" --out "$OUT/$name" "${resume[@]}"
  echo "$name $((SECONDS - t0)) s" >> "$OUT/times.txt"
}
old=(--set gng.feature_width=1.0 --set agent.babble.stall_ends_option=false)
sweep base "$rules" "${old[@]}"
sweep width-half "$rules" --set gng.feature_width=0.5 --set agent.babble.stall_ends_option=false
exit=(--set agent.babble.stall_ends_option=true)
sweep defaults "$rules" "${exit[@]}"
on='agent.hc.stop_rule="mean"'
# Under Eq. 1 alone (the paper's TF rule, `--scale paper`'s), where a TF option pinned against a
# wall ends only if its scan changes: Stage's collision response against one that keeps the turn.
sweep eq1-collision 'sim.collision="undo"|"keep_turn"' --set agent.tf.stall_terminates=false "${exit[@]}"
sweep hc-ends-outside "$on" --set agent.hc.ends_outside=true "${exit[@]}"
sweep window-partial "$on" --set 'agent.hc.window_fill="partial"' "${exit[@]}"
sweep hc-q0-10 "$on" --set agent.hc.sarsa.q0=10 "${exit[@]}"
sweep hc-epsilon "$on" --set agent.hc.sarsa.epsilon_0=0.1 --set agent.hc.sarsa.epsilon_inf=0.01 "${exit[@]}" \
  --set agent.hc.sarsa.half_life=100000
sweep keep-turn "$on" --set 'sim.collision="keep_turn"' "${exit[@]}"
sweep radius-0.15 "$on" --set sim.robot_radius=0.15 "${exit[@]}"
sweep radius-0.25 "$on" --set sim.robot_radius=0.25 "${exit[@]}"
sweep tile-shift "$on" --set sim.tile_shift=0.5 "${exit[@]}"
sweep noise-half "$on" --set sim.motor_noise.k_vv=0.05 --set sim.motor_noise.k_vw=0.05 "${exit[@]}" \
  --set sim.motor_noise.k_wv=0.1 --set sim.motor_noise.k_ww=0.05
