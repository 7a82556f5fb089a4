#!/usr/bin/env bash
# Issue 21's open scenes, default mode: generates the open-layout scenes with fixed seeds (and each
# one's `--walls near` twin, the same objects with the background inside the filter volume, the
# reference of the 1.25x views target), runs each with exploration seeds 1-3, runs the built-in
# open_cell likewise, and prints one line per run from summary.json (views, observable known,
# stop reason, pose distance, median chosen-view prediction precision) plus per-scene means.
#
# usage: scripts/open_scenes.sh [--out DIR] [--scene-seeds "1 2 3"] [--seeds "1 2 3"] [--no-near]
#                               [--config FILE]
# A run whose summary.json says "ok" is kept (delete its directory to redo it).
# NBV=path/to/nbv overrides ./build/apps/nbv/nbv.
set -euo pipefail
cd "$(dirname "$0")/.."

OUT=runs/open_scenes
SCENE_SEEDS="1 2 3"
SEEDS="1 2 3"
NEAR=1
CONFIG=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --out) OUT="$2"; shift ;;
    --scene-seeds) SCENE_SEEDS="$2"; shift ;;
    --seeds) SEEDS="$2"; shift ;;
    --no-near) NEAR=0 ;;
    --config) CONFIG=(--config "$2"); shift ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
  shift
done
NBV=${NBV:-./build/apps/nbv/nbv}
mkdir -p "$OUT/scenes"

scenes=()
for s in $SCENE_SEEDS; do
  "$NBV" generate-scene --layout open --seed "$s" --out "$OUT/scenes/open_$s.yaml" >/dev/null
  scenes+=("$OUT/scenes/open_$s.yaml")
  if [[ $NEAR == 1 ]]; then
    "$NBV" generate-scene --layout open --walls near --seed "$s" --out "$OUT/scenes/open_${s}_near.yaml" >/dev/null
    scenes+=("$OUT/scenes/open_${s}_near.yaml")
  fi
done
scenes+=(open_cell)

for sc in "${scenes[@]}"; do
  name=$(basename "$sc" .yaml)
  for seed in $SEEDS; do
    dir="$OUT/runs/$name/seed_$seed"
    if [[ -f $dir/summary.json ]] && grep -q '"status": "ok"' "$dir/summary.json"; then continue; fi
    rm -rf "$dir"
    mkdir -p "$(dirname "$dir")"
    echo "== $name seed $seed" >&2
    "$NBV" explore --scene "$sc" --seed "$seed" "${CONFIG[@]}" --out "$dir" --no-report >"$dir.log" 2>&1 ||
      echo "   exit $? (see $dir.log)" >&2
  done
done

# The same table and targets as docs/RESULTS.md's open-scenes section (one definition).
python3 -c 'import sys; sys.path.insert(0, "scripts"); import summarize_results as s; print("\n".join(s.open_scenes_section(sys.argv[1])))' "$OUT/runs"
