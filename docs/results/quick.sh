#!/usr/bin/env bash
# The four experiments at quick scale, seed 1, as the README quotes them. Each is resumable.
#   SODA=target/release/soda OUT=DIR docs/results/quick.sh
set -euo pipefail
SODA=${SODA:-target/release/soda}
OUT=${OUT:-results/quick}
for e in aces tmaze tf hc; do
  [[ -f "$OUT/$e/summary.md" ]] && grep -q "Repeat" "$OUT/$e/summary.md" && continue
  resume=(); [[ -f "$OUT/$e/manifest.json" ]] && resume=(--resume)
  t0=$SECONDS
  "$SODA" experiment "$e" --out "$OUT/$e" ${BACKEND:+--backend $BACKEND} ${PIPELINES:+--pipelines $PIPELINES} "${resume[@]}"
  echo "$e $((SECONDS - t0)) s" >> "$OUT/times.txt"
done
