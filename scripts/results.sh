#!/usr/bin/env bash
# Reproduces docs/RESULTS.md: explores each scene with several seeds at the default configuration
# and prints mean +- sd of the Table 1 figures. Usage: scripts/results.sh [OUT_DIR] [SEEDS...]
# Needs a built nbv (scripts/build.sh) and python3 for the aggregation.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-runs/results}
shift || true
SEEDS=${*:-1 2 3 4 5 6}
NBV=${NBV:-./build/apps/nbv/nbv}
for scene in shelf_cabinet occluded_chair; do
  for seed in $SEEDS; do
    "$NBV" explore --scene "$scene" --seed "$seed" --out "$OUT/${scene}_seed$seed" --quiet --no-report || true
  done
done
python3 scripts/summarize_results.py "$OUT"
