#!/usr/bin/env bash
# The options agent of the paper-scale ACES experiment with the variant tf-stall-ends (a stalled
# step also ends a TF option), on 2 networks. The variant also ends the babbling walk's TF options
# at a stall, so these networks are not paper.sh's (other bytes). The primitive agent on the same
# networks is a run of its own (docs/results/aces-paper-2-tf-stall-ends-primitive-v3): the same
# command with protocol.agents=["primitive"]. Resumable.
#   SODA=target/release/soda OUT=DIR docs/results/aces-readings/paper-stall.sh
set -euo pipefail
SODA=${SODA:-target/release/soda}
OUT=${OUT:-results/aces-paper-2-tf-stall-ends}
resume=(); [[ -f "$OUT/manifest.json" ]] && resume=(--resume)
"$SODA" experiment aces --scale paper --variant tf-stall-ends --set protocol.networks=2 \
  --set 'protocol.agents=["options"]' --backend in-process --out "$OUT" "${resume[@]}"
