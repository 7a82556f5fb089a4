#!/usr/bin/env bash
# The 7-DOF FR3-class arm (robots/fr3.yaml) on the three built-in scenes (scenes/fr3/*.yaml: the
# same scenes, the FR3 at the UR10e's base x, y with its own start joints; on a 0.3 m pedestal in
# shelf_cabinet, docs/ROBOT.md, Where the arm stands), the default config, or
# --config FILE (e.g. one with sampling.look_at: cluster_voxel, docs/ROBOT.md).
#   NBV=build/apps/nbv/nbv bash scripts/fr3_runs.sh [--out DIR] [--seeds "1 2 3"] [--scenes "..."] [--config FILE]
# Prints one line per run: observable known fraction (the target: >= 0.99), collisions counted by
# the judge on the original meshes (target 0), views and Table 1's metres. Runs that already have
# a summary.json are not rerun.
set -euo pipefail
cd "$(dirname "$0")/.."
NBV=${NBV:-build/apps/nbv/nbv}
OUT=runs/fr3
SEEDS="1 2 3"
SCENES="shelf_cabinet occluded_chair bin_picking"
CONFIG=configs/default.yaml
while [[ $# -gt 0 ]]; do
  case $1 in
    --out) OUT=$2; shift 2 ;;
    --seeds) SEEDS=$2; shift 2 ;;
    --scenes) SCENES=$2; shift 2 ;;
    --config) CONFIG=$2; shift 2 ;;
    *) echo "unknown argument $1" >&2; exit 2 ;;
  esac
done
printf "%-16s %4s %10s %10s %6s %8s\n" scene seed observable collisions views metres
for scene in $SCENES; do
  for seed in $SEEDS; do
    dir=$OUT/$scene/seed_$seed
    [[ -f $dir/summary.json ]] || "$NBV" explore --scene "scenes/fr3/$scene.yaml" --config "$CONFIG" --seed "$seed" --out "$dir" --quiet --no-report
    /usr/bin/python3 - "$dir/summary.json" "$scene" "$seed" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
print("%-16s %4s %10.4f %10d %6d %8.2f" % (sys.argv[2], sys.argv[3], s["observable_known_fraction"],
      s["collisions"], s["views"], s["pose_distance_m"]))
PY
  done
done
