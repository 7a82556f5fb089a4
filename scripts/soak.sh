#!/usr/bin/env bash
# Soak: 30 seeded runs of `nbv explore` with the default configuration over the three built-in
# scenes and two generated clutter scenes (nbv generate-scene --seed 101 / 102), seeds 1-6 each,
# plus one determinism pair (shelf_cabinet seed 1 with 1 and with 2 threads everywhere, whose
# summary.json must agree byte for byte once timings are removed). A run is clean when it exits
# 0, writes a finished summary.json with a named stop reason (not "error"), and the ground-truth
# judge saw 0 collisions.
#
# usage: scripts/soak.sh [--jobs N] [--seeds "1 2 3 4 5 6"] [--out DIR] [--doc FILE]
#   --jobs N     runs at a time (default 2: the machine has 2 cores)
#   --out DIR    run directories go to DIR/<scene>_seed<N>/ (default runs/soak)
#   --doc FILE   also write the table as markdown to FILE (default DIR/soak.md)
# NBV=path/to/nbv overrides ./build/apps/nbv/nbv. Exit code 1 when any run is not clean.
set -euo pipefail
cd "$(dirname "$0")/.."

OUT=runs/soak
SEEDS="1 2 3 4 5 6"
JOBS=2
DOC=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --jobs) JOBS=$2; shift ;;
    --seeds) SEEDS=$2; shift ;;
    --out) OUT=$2; shift ;;
    --doc) DOC=$2; shift ;;
    -h|--help) sed -n '2,15p' "$0"; exit 0 ;;
    *) echo "soak.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done
NBV=${NBV:-./build/apps/nbv/nbv}
DOC=${DOC:-$OUT/soak.md}
[[ -x $NBV ]] || { echo "soak.sh: $NBV not found (build first: bash scripts/build.sh)" >&2; exit 2; }
mkdir -p "$OUT/scenes"

SCENES=(shelf_cabinet occluded_chair bin_picking)
for g in 101 102; do
  "$NBV" generate-scene --seed "$g" --objects 10 --out "$OUT/scenes/clutter_$g.yaml" >/dev/null
  SCENES+=("$OUT/scenes/clutter_$g.yaml")
done

# Config with every thread count at 1, for the determinism pair.
"$NBV" explore --print-config --config configs/default.yaml | sed -E 's/^(  threads:) 0/\1 1/' > "$OUT/one_thread.yaml"
sed -E 's/^(  threads:) 1/\1 2/' "$OUT/one_thread.yaml" > "$OUT/two_threads.yaml"

jobs_file=$(mktemp)
trap 'rm -f "$jobs_file"' EXIT
for s in "${SCENES[@]}"; do
  name=$(basename "$s" .yaml)
  for seed in $SEEDS; do
    echo "$name|$s|$seed|configs/default.yaml" >> "$jobs_file"
  done
done
echo "determinism_1thread|shelf_cabinet|1|$OUT/one_thread.yaml" >> "$jobs_file"
echo "determinism_2threads|shelf_cabinet|1|$OUT/two_threads.yaml" >> "$jobs_file"

run_one() {
  IFS='|' read -r name scene seed config <<< "$1"
  local dir="$OUT/${name}_seed${seed}"
  rm -rf "$dir"
  local t0=$SECONDS rc=0
  "$NBV" explore --scene "$scene" --seed "$seed" --config "$config" --no-report --quiet --out "$dir" \
    > "$dir.log" 2>&1 || rc=$?
  echo "$rc $((SECONDS - t0))" > "$dir.rc"
  echo "soak: $name seed $seed: exit $rc ($((SECONDS - t0)) s)"
}
export -f run_one
export NBV OUT
xargs -P "$JOBS" -I{} bash -c 'run_one "$@"' _ {} < "$jobs_file"

python3 - "$OUT" "$DOC" "$jobs_file" <<'EOF'
import json, os, re, sys
out, doc, jobs = sys.argv[1], sys.argv[2], sys.argv[3]
TIMING = re.compile(r'(time|_s$|_ms$|wall|cpu)')
def strip(x):
    if isinstance(x, dict): return {k: strip(v) for k, v in x.items() if not TIMING.search(k) and k != 'config' and k != 'scene_file'}
    if isinstance(x, list): return [strip(v) for v in x]
    return x
rows, bad = [], 0
for line in open(jobs):
    name, scene, seed, config = line.strip().split('|')
    d = os.path.join(out, f'{name}_seed{seed}')
    rc, wall = open(d + '.rc').read().split()
    s = {}
    try: s = json.load(open(os.path.join(d, 'summary.json')))
    except Exception as e: s = {'status': f'no summary.json ({e.__class__.__name__})'}
    reason = s.get('stop_reason', '')
    clean = rc == '0' and s.get('status') == 'ok' and reason not in ('', 'none', 'error') and s.get('collisions') == 0
    bad += not clean
    cov = s.get('observable_known_fraction')
    rows.append((name, seed, rc, s.get('status'), reason, s.get('iterations'), s.get('views'), s.get('collisions'),
                 f'{100*cov:.2f}' if isinstance(cov, (int, float)) else '', wall, 'yes' if clean else 'NO'))
pair = [os.path.join(out, f'determinism_{t}_seed1', 'summary.json') for t in ('1thread', '2threads')]
try:
    same = strip(json.load(open(pair[0]))) == strip(json.load(open(pair[1])))
except Exception:
    same = False
bad += not same
lines = ['| scene | seed | exit | status | stop reason | iterations | views | collisions | observable known % | wall s | clean |',
         '|---|---|---|---|---|---|---|---|---|---|---|']
lines += ['| ' + ' | '.join(str(c) for c in r) + ' |' for r in rows]
n_clean = sum(r[-1] == 'yes' for r in rows)
lines += ['', f'{n_clean} of {len(rows)} runs clean; 1 vs 2 threads summary.json (timings excluded): '
          + ('identical' if same else 'DIFFERENT')]
text = '\n'.join(lines) + '\n'
open(doc, 'w').write(text)
print(text)
sys.exit(1 if bad else 0)
EOF
