#!/usr/bin/env bash
# Quick start, command 1: install what is missing, build, and explore the built-in default scene
# (shelf_cabinet) with the documented defaults. Writes runs/quickstart/ (summary.json,
# iterations.csv, final.bt, report.html, ...), replacing the quick start's earlier run (--force).
# Extra arguments go to `nbv explore`.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
exec ./build/apps/nbv/nbv explore --out runs/quickstart --force "$@"
