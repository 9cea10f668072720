#!/bin/sh
# The whole in-process trial-step on the T-maze, S 64 x P 1, the build before the chunked sweep
# (c78c145, in /tmp/base-target) and after, alternating, two rounds. Run from the repository.
for round in 1 2; do
  for build in base new; do
    if [ $build = base ]; then B=/tmp/base-target/release/deps/trial_step-0e085839df4e6323; else B=target/release/deps/trial_step-0e085839df4e6323; fi
    echo "== round $round $build"
    $B --bench 'trial_step/(primitive|options)/tmaze/S64xP1' --noplot 2>&1 | grep -E "^trial_step|time:" | grep -v "%"
  done
done
