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
python3 - "$OUT" <<'PY'
import json, glob, statistics as st, sys, os
out = sys.argv[1]
print("| scene | runs | iterations | camera distance m | observable known % | known % | collisions | planning failures | stop reasons | compute s / iteration (max) |")
print("|---|---|---|---|---|---|---|---|---|---|")
for scene in ["shelf_cabinet", "occluded_chair"]:
    runs = [json.load(open(f)) for f in sorted(glob.glob(os.path.join(out, scene + "_seed*/summary.json")))]
    if not runs: continue
    def ms(k, scale=1.0):
        v = [r[k] * scale for r in runs]
        return f"{st.mean(v):.2f} +- {st.stdev(v) if len(v) > 1 else 0:.2f}"
    comp = max((p["sample_ms"] + p["eval_ms"] + p["plan_ms"]) / 1000 for r in runs for p in r["per_iteration"])
    reasons = {}
    for r in runs: reasons[r["stop_reason"]] = reasons.get(r["stop_reason"], 0) + 1
    print(f"| {scene} | {len(runs)} | {ms('iterations')} | {ms('camera_distance_m')} | {ms('observable_known_fraction', 100)} | "
          f"{ms('known_fraction', 100)} | {sum(r['collisions'] for r in runs)} | {sum(r['planning_failures'] for r in runs)} | "
          f"{', '.join(f'{k} x{v}' for k, v in reasons.items())} | {comp:.2f} |")
PY
