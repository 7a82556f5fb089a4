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

python3 - "$OUT/runs" <<'PY'
import json, pathlib, statistics, sys
root = pathlib.Path(sys.argv[1])
print(f"{'scene':<16} {'seed':>4} {'views':>5} {'obs. known':>10} {'stop reason':<22} {'pose dist m':>11} {'med. precision':>14}")
means = {}
for scene in sorted(p for p in root.iterdir() if p.is_dir()):
    for run in sorted(scene.glob("seed_*")):
        f = run / "summary.json"
        if not f.exists():
            continue
        s = json.loads(f.read_text())
        prec = [r["precision"] for r in s.get("per_iteration", []) if r.get("visited") and r.get("precision") is not None]
        med = statistics.median(prec) if prec else float("nan")
        ok = s.get("observable_known_fraction")
        print(f"{scene.name:<16} {s['seed']:>4} {s['views']:>5} {100 * (ok or 0):>9.1f}% {s['stop_reason']:<22} "
              f"{s.get('pose_distance_m', 0):>11.2f} {100 * med:>13.1f}%")
        means.setdefault(scene.name, []).append(s["views"])
print()
for name, v in means.items():
    line = f"{name:<16} mean views {statistics.mean(v):.2f}"
    near = means.get(name + "_near")
    if near:
        line += f"  ({statistics.mean(v) / statistics.mean(near):.2f}x the near-walls twin's {statistics.mean(near):.2f})"
    print(line)
PY
