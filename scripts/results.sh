#!/usr/bin/env bash
# Regenerates docs/RESULTS.md with one command: explores shelf_cabinet and occluded_chair with
# seeds 1-6 (the paper's Table 1 protocol: 40 mm, 150 candidates, threshold 0.1 %, set by the
# configs) in every mode -- paper (configs/paper.yaml), default (configs/default.yaml) and one
# ablation per configs/ablations/*.yaml -- then writes docs/RESULTS.md with
# scripts/summarize_results.py.
#
# usage: scripts/results.sh [--force] [--jobs N] [--seeds "1 2 3 4 5 6"] [--out DIR]
#                           [--modes "paper default ..."] [--summarize-only]
#   --force           redo runs that are already finished
#   --jobs N          runs at a time (default 2: the machine has 2 cores)
#   --seeds "..."     seeds of the paper and default modes (default 1 2 3 4 5 6)
#   --ablation-seeds "..."  seeds of the ablation modes (default 1 2 3: each ablation changes one
#                     departure, and three seeds per scene keep the whole page within ~35 min)
#   --out DIR         run directories go to DIR/<mode>/<scene>_seed<N>/ (default runs/results)
#   --modes "..."     only these modes (paper, default, ablation_<file stem>); the summary still
#                     covers every mode with runs on disk
#   --summarize-only  no runs, only rewrite docs/RESULTS.md from what is on disk
#   --doc FILE        write FILE instead of docs/RESULTS.md
# A run directory holding a finished run (summary.json status not "running") whose config.yaml is
# the effective configuration this invocation would use is kept; anything else is redone.
# NBV=path/to/nbv overrides ./build/apps/nbv/nbv. Each run's console output goes to
# DIR/<mode>/<scene>_seed<N>.log.
set -euo pipefail
cd "$(dirname "$0")/.."

OUT=runs/results
SEEDS="1 2 3 4 5 6"
ABL_SEEDS="1 2 3"
JOBS=2
FORCE=0
ONLY=""
SUMMARIZE_ONLY=0
DOC=docs/RESULTS.md
while [[ $# -gt 0 ]]; do
  case "$1" in
    --force) FORCE=1 ;;
    --jobs) JOBS=$2; shift ;;
    --seeds) SEEDS=$2; shift ;;
    --ablation-seeds) ABL_SEEDS=$2; shift ;;
    --out) OUT=$2; shift ;;
    --modes) ONLY=$2; shift ;;
    --summarize-only) SUMMARIZE_ONLY=1 ;;
    --doc) DOC=$2; shift ;;
    -h|--help) sed -n '2,21p' "$0"; exit 0 ;;
    *) echo "results.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done
SCENES="shelf_cabinet occluded_chair"
NBV=${NBV:-./build/apps/nbv/nbv}

# Modes: name and config file.
MODES=("paper configs/paper.yaml" "default configs/default.yaml")
for f in configs/ablations/*.yaml; do
  [[ -e $f ]] || continue
  MODES+=("ablation_$(basename "$f" .yaml) $f")
done

if [[ $SUMMARIZE_ONLY == 0 ]]; then
  if [[ ! -x $NBV ]]; then
    echo "results.sh: no nbv binary at $NBV (build it: scripts/build.sh, or set NBV=...)" >&2
    exit 2
  fi
  jobs_file=$(mktemp)
  trap 'rm -f "$jobs_file"' EXIT
  for entry in "${MODES[@]}"; do
    read -r mode cfg <<<"$entry"
    if [[ -n $ONLY && " $ONLY " != *" $mode "* ]]; then continue; fi
    if [[ ! -f $cfg ]]; then
      echo "results.sh: $cfg does not exist (mode $mode)" >&2
      exit 2
    fi
    # Seeds outermost so that an interrupted invocation has covered every mode and scene a bit.
    mode_seeds=$SEEDS
    [[ $mode == ablation_* ]] && mode_seeds=$ABL_SEEDS
    for seed in $mode_seeds; do
      for scene in $SCENES; do
        echo "$mode $cfg $scene $seed" >>"$jobs_file"
      done
    done
  done

  run_one() {
    local mode=$1 cfg=$2 scene=$3 seed=$4
    local dir="$OUT/$mode/${scene}_seed$seed"
    local want
    want=$("$NBV" explore --config "$cfg" --seed "$seed" --print-config) || {
      echo "$mode $scene seed $seed: cannot read $cfg" >&2
      return 0
    }
    if [[ $FORCE == 0 && -f $dir/summary.json && -f $dir/config.yaml ]]; then
      local status
      status=$(python3 -c 'import json, sys; print(json.load(open(sys.argv[1])).get("status"))' "$dir/summary.json" 2>/dev/null || echo unreadable)
      if [[ $status != running && $status != unreadable && "$(cat "$dir/config.yaml")" == "$want" ]]; then
        echo "$mode $scene seed $seed: kept ($status)"
        return 0
      fi
    fi
    rm -rf "$dir"
    mkdir -p "$(dirname "$dir")"
    local t0=$SECONDS rc=0
    "$NBV" explore --scene "$scene" --config "$cfg" --seed "$seed" --out "$dir" --quiet --no-report \
      >"$dir.log" 2>&1 || rc=$?
    echo "$mode $scene seed $seed: exit $rc after $((SECONDS - t0)) s"
  }
  export -f run_one
  export OUT NBV FORCE
  echo "results.sh: $(wc -l <"$jobs_file") runs, $JOBS at a time, into $OUT/"
  xargs -P "$JOBS" -L 1 bash -c 'run_one "$@"' _ <"$jobs_file"
fi

python3 scripts/summarize_results.py "$OUT" --seeds "$SEEDS" --ablation-seeds "$ABL_SEEDS" --out "$DOC"
