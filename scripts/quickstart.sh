#!/usr/bin/env bash
# Quick start, command 1: install what is missing, build, and run the main job on the built-in
# default scene (shelf_cabinet). Output goes to runs/quickstart/ unless an --out is given.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
if ./build/apps/nbv/nbv explore --help >/dev/null 2>&1; then
  exec ./build/apps/nbv/nbv explore --out runs/quickstart "$@"
else
  exec ./build/apps/nbv/nbv render --scene shelf_cabinet --out runs/quickstart "$@"
fi
