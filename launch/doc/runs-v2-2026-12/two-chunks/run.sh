#!/bin/sh
for round in 1 2; do
  for build in base new; do
    if [ $build = base ]; then B=/tmp/base-target/release/soda; else B=/work/main/target/release/soda; fi
    for m in aces aces3; do
      $B bench --map $m --json > $build-$m-$round.json 2> /dev/null
      echo "$round $build $m $(python3 -c "import json,sys; d=json.load(open('$build-$m-$round.json')); print(d.get('in_process', d.keys()))" 2>&1 | head -c 300)"
    done
  done
done
