#!/bin/sh
# Three runs of `soda bench --json --map M` at the current build, each map in turn. Run from
# the repository; JSON beside this script.
D=launch/doc/runs-v2-2026-12/ends
for run in 1 2 3; do
  for m in tmaze aces aces3; do
    uptime > $D/final-$m-$run.uptime
    target/release/soda bench --map $m --json > $D/final-$m-$run.json 2> /dev/null
  done
done
