#!/bin/sh
# Three runs of `soda bench --json --map M` at the current build, each map in turn. Run from
# the repository; JSON goes to the folder given (default: this script's).
D=${1:-$(dirname "$0")}
for run in 1 2 3; do
  for m in tmaze aces aces3; do
    uptime > $D/final-$m-$run.uptime
    target/release/soda bench --map $m --json > $D/final-$m-$run.json 2> /dev/null
  done
done
