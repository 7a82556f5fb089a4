#!/usr/bin/env bash
# Regenerates docs/RESULTS.md with one command, through `nbv compare`:
#   1. every strategy (nbv compare --list-strategies) on the three built-in scenes with seeds 1-6
#      (the paper's Table 1 protocol: 40 mm, 150 candidates, threshold 0.1 %, set by the configs),
#      into OUT/compare/ -- its paper and default strategies are Table 1's two modes;
#   2. the open scenes of issue 21 (scripts/open_scenes.sh: generated open layouts, their near-walls
#      twins and the built-in open_cell, seeds 1-3), into OUT/open_scenes/;
#   3. one ablation per configs/ablations/*.yaml: `nbv compare --strategies default --config
#      <ablation>` on shelf_cabinet and occluded_chair with the ablation seeds, into
#      OUT/ablation_<file stem>/;
# then writes docs/RESULTS.md with scripts/summarize_results.py.
#
# usage: scripts/results.sh [--force] [--jobs N] [--seeds 1-6] [--ablation-seeds 1-3] [--out DIR]
#                           [--strategies all] [--no-ablations] [--summarize-only] [--doc FILE]
#   --force           redo every run (removes OUT/compare and OUT/ablation_* first)
#   --jobs N          runs at a time (default: nbv compare's, one per core)
#   --seeds S         seeds of the strategy grid (default 1-6; nbv compare's syntax)
#   --ablation-seeds S  seeds of the ablations (default 1-3: each changes one departure, and three
#                     seeds per scene keep the page's runs within one session)
#   --out DIR         default runs/results
#   --strategies L    only these strategies (comma list; default all)
#   --no-ablations    skip step 2 (the summary still shows ablation runs on disk)
#   --summarize-only  no runs, only rewrite docs/RESULTS.md from what is on disk
#   --doc FILE        write FILE instead of docs/RESULTS.md
# nbv compare keeps every finished run (summary.json ok or failed, same effective config) and
# redoes anything else, so an interrupted invocation resumes where it stopped.
# NBV=path/to/nbv overrides ./build/apps/nbv/nbv.
set -euo pipefail
cd "$(dirname "$0")/.."

OUT=runs/results
SEEDS=1-6
ABL_SEEDS=1-3
JOBS=()
FORCE=0
STRATEGIES=all
ABLATIONS=1
SUMMARIZE_ONLY=0
DOC=docs/RESULTS.md
while [[ $# -gt 0 ]]; do
  case "$1" in
    --force) FORCE=1 ;;
    --jobs) JOBS=(--jobs "$2"); shift ;;
    --seeds) SEEDS=$2; shift ;;
    --ablation-seeds) ABL_SEEDS=$2; shift ;;
    --out) OUT=$2; shift ;;
    --strategies) STRATEGIES=$2; shift ;;
    --no-ablations) ABLATIONS=0 ;;
    --summarize-only) SUMMARIZE_ONLY=1 ;;
    --doc) DOC=$2; shift ;;
    -h|--help) sed -n '2,24p' "$0"; exit 0 ;;
    *) echo "results.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done
SCENES=shelf_cabinet,occluded_chair,bin_picking
ABL_SCENES=shelf_cabinet,occluded_chair
NBV=${NBV:-./build/apps/nbv/nbv}

if [[ $SUMMARIZE_ONLY == 0 ]]; then
  if [[ ! -x $NBV ]]; then
    echo "results.sh: no nbv binary at $NBV (build it: scripts/build.sh, or set NBV=...)" >&2
    exit 2
  fi
  if [[ $FORCE == 1 ]]; then rm -rf "$OUT/compare" "$OUT"/ablation_*; fi
  # A failed run (exit 1) is reported by nbv compare and still summarised; bad input stops here.
  rc=0
  "$NBV" compare --scenes "$SCENES" --strategies "$STRATEGIES" --seeds "$SEEDS" "${JOBS[@]}" \
    --config configs/default.yaml --out "$OUT/compare" || rc=$?
  [[ $rc == 2 ]] && exit 2
  if [[ $FORCE == 1 ]]; then rm -rf "$OUT/open_scenes"; fi
  NBV=$NBV bash scripts/open_scenes.sh --out "$OUT/open_scenes" >/dev/null || rc=$?
  if [[ $ABLATIONS == 1 ]]; then
    for f in configs/ablations/*.yaml; do
      [[ -e $f ]] || continue
      "$NBV" compare --scenes "$ABL_SCENES" --strategies default --seeds "$ABL_SEEDS" "${JOBS[@]}" \
        --config "$f" --out "$OUT/ablation_$(basename "$f" .yaml)" || rc=$?
      [[ $rc == 2 ]] && exit 2
    done
  fi
fi

python3 scripts/summarize_results.py "$OUT" --seeds "$SEEDS" --ablation-seeds "$ABL_SEEDS" --out "$DOC"
