#!/usr/bin/env bash
# Configures and builds into build/ (Release; NBV_BUILD_DIR=DIR for another). Extra arguments go to
# cmake's configure step (a later -D overrides the Release build type).
# NBV_BUILD_ROS=ON also builds the ROS 1 packages of ros/ (docs/ROS.md); catkin's generators need
# Debian's python3 (with catkin_pkg), not whichever python3 is first on PATH.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${NBV_BUILD_DIR:-build}
JOBS=${NBV_JOBS:-$(nproc)}
ROS_ARGS=()
if [ -n "${NBV_BUILD_ROS:-}" ]; then
  ROS_ARGS=(-DNBV_BUILD_ROS="$NBV_BUILD_ROS")
  if [ "$NBV_BUILD_ROS" = ON ]; then ROS_ARGS+=(-DPYTHON_EXECUTABLE=/usr/bin/python3); fi
fi
# NBV_BUILD_ROS2=ON builds the ROS 2 front end of ros2/ (docs/ROS2.md).
if [ -n "${NBV_BUILD_ROS2:-}" ]; then ROS_ARGS+=(-DNBV_BUILD_ROS2="$NBV_BUILD_ROS2"); fi
# The Python module whenever pybind11 is installed (scripts/setup.sh installs it), for Debian's
# python3 rather than the first python3 on PATH.
PY_ARGS=()
if [ -f /usr/lib/cmake/pybind11/pybind11Config.cmake ]; then
  PY_ARGS=(-DNBV_BUILD_PYTHON=ON -DPYTHON_EXECUTABLE=/usr/bin/python3)
fi
# CMake's file API records every CMake file configure reads (scripts/check_setup.py checks them).
mkdir -p "$BUILD_DIR/.cmake/api/v1/query" && touch "$BUILD_DIR/.cmake/api/v1/query/cmakeFiles-v1"
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release "${ROS_ARGS[@]}" "${PY_ARGS[@]}" "$@" >/dev/null
cmake --build "$BUILD_DIR" -j "$JOBS"
