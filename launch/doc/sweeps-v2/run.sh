#!/usr/bin/env bash
# The deviations table's sweeps (quick scale, seeds 1-3, in-process; the T-maze unless `exp=`
# says otherwise), one after another at the lowest priority. Each sweep resumes where it stopped; its tables are copied here when it is
# whole. Run again to continue. `REDRAW=1` runs every kept sweep again over its finished cells
# (nothing is simulated), to refresh its tables and figure after a change to how they are drawn.
set -uo pipefail
cd "$(dirname "$0")/../../.."
here=launch/doc/sweeps-v2
out=${SWEEPS:-/work/sweeps-v2}
soda=target/release/soda
sweep() { # name, sweep args...
  local name=$1; shift
  local redraw=${REDRAW:-}
  [ -f "$here/$name/sweep.md" ] && [ -z "$redraw" ] && return
  [ -n "$redraw" ] && [ ! -f "$out/$name/sweep.md" ] && { echo "$name: no finished sweep in $out to redraw" >&2; return; }
  echo "== $name: $*" >&2
  local t0=$(date +%s)
  local resume=; [ -d "$out/$name" ] && resume=--resume
  local exp=${exp:-tmaze}
  nice -n 19 $soda sweep $exp --seeds 3 --backend in-process --quiet --out "$out/$name" $resume "$@" > "$out/$name.log" 2>&1 || { echo "$name failed" >&2; return; }
  mkdir -p "$here/$name"
  cp "$out/$name"/sweep.{md,csv,json} "$here/$name/" && cp "$out/$name"/sweep.png "$here/$name/" 2>/dev/null
  [ -z "$redraw" ] && echo "soda sweep $exp --seeds 3 --backend in-process $* ($(( $(date +%s) - t0 )) s this invocation, $resume)" >> "$here/$name/command.txt"
}
mkdir -p "$out"
sweep hc-cap --set 'protocol.agents=["options"]' --vary 'agent.hc.max_steps=none|50|100'
sweep trace-decay --set 'protocol.agents=["macros","options"]' --vary 'agent.nav.sarsa.trace_decay="per_decision"|"per_step"'
sweep tf-stall --set 'protocol.agents=["macros","options"]' --vary 'agent.tf.stall_terminates=true|false'
sweep macro-gain --set 'protocol.agents=["macros"]' --vary 'agent.hc.macro_min_gain=0.0|0.005'
sweep stall-reward --set 'protocol.agents=["macros","options"]' --vary 'agent.nav.reward_stall=-6.0|-7.0'
sweep gng-size --vary 'gng.max_units=35|60|100'
sweep babble --vary 'protocol.babble_steps=10000|30000|100000'
sweep nav-tf-top-n --set 'protocol.agents=["options"]' --vary 'agent.tf.top_n=2|3|4'
sweep nav-hc-top-n --set 'protocol.agents=["options"]' --vary 'agent.hc.top_n=3|4|5'
sweep trace-threshold --set 'protocol.agents=["macros","options"]' --vary 'agent.nav.sarsa.trace_threshold=1e-4|1e-6'
exp=tf sweep laser-noise-tf --vary 'sim.laser.noise=[]|[{sigma=0.005,round_to=0.001},{sigma=0.01,round_to=0.01}]|[{sigma=0.02,round_to=0.01},{sigma=0.04,round_to=0.01}]'
