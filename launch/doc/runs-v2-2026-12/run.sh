#!/usr/bin/env bash
# The README's measurements after results version 2, one after another on an idle machine.
# Each step is skipped when its output exists, so a cut-off chain is resumed by running it again;
# ONLY=name runs that step alone.
set -uo pipefail
cd "$(dirname "$0")/../../.."
here=launch/doc/runs-v2-2026-12
scratch=${SCRATCH:-/work/scratch-v2}
mkdir -p "$scratch"
soda=target/release/soda
step() { # name, command...
  local name=$1; shift
  [ -e "$here/$name.time" ] && return
  [ -n "${ONLY:-}" ] && [ "$name" != "$ONLY" ] && return
  echo "== $name: $*" >&2
  local t0=$(date +%s.%N)
  "$@" > "$scratch/$name.log" 2>&1
  local rc=$?
  local t1=$(date +%s.%N)
  printf '%s\nexit %s, wall %.1f s, load before %s\n' "$*" "$rc" "$(echo "$t1 - $t0" | bc)" "$(cut -d' ' -f1-3 /proc/loadavg)" > "$here/$name.time"
}
keep() { # name: the folder's manifest and summary
  mkdir -p "$here/$1"
  cp "$scratch/$1"/{manifest.json,summary.md} "$here/$1/" 2>/dev/null
  [ -f "$scratch/$1/sweep.md" ] && cp "$scratch/$1"/sweep.{md,csv} "$here/$1/"
  true
}
for i in 1 2 3; do step bench-$i sh -c "$soda bench --json > $here/bench-$i.json"; done
step tf $soda experiment tf --out "$scratch/tf"; keep tf
step tmaze $soda experiment tmaze --out "$scratch/tmaze"; keep tmaze
step aces $soda experiment aces --out "$scratch/aces"; keep aces
step hc $soda experiment hc --out "$scratch/hc"; keep hc
# The criterion benches, built beforehand (`cargo bench -p soda-runner --bench trial_step --no-run`,
# `cargo bench -p soda-sim --bench sim --no-run`): the newest executable of each.
bin() { ls -t target/release/deps/$1-* | grep -v '\.d$' | head -1; }
step trial_step sh -c "$(bin trial_step) --bench > $here/trial_step.txt"
step scan sh -c "$(bin sim) --bench scan > $here/scan.txt"
# The paper's scale (issue: speed), ~45 minutes of the whole machine.
step tmaze-paper $soda experiment tmaze --scale paper --out "$scratch/tmaze-paper"; keep tmaze-paper
# The deviations table's rows that matter most (issue: fidelity II), at the paper's scale, run
# in kept shards across sessions: paper-variants.sh.
# The paper's scale again through the pipeline, each pipeline on its own core (issue: speed),
# then the bench three times right after; on a quiet machine.
step tmaze-paper-placed $soda experiment tmaze --scale paper --out "$scratch/tmaze-paper-placed"; keep tmaze-paper-placed
for i in 1 2 3; do step bench-placed-$i sh -c "$soda bench --json > $here/bench-placed-$i.json"; done
