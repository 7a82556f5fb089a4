#!/usr/bin/env bash
# Installs every Debian package nbv-explorer needs. Idempotent: when everything is present it
# only checks and returns. Run as root (CI and the quick start do); otherwise it uses sudo.
#   bash scripts/setup.sh --list    prints the list, one package a line, and installs nothing
# This list is the one place that names the project's packages: scripts/check_setup.py (the set-up
# guard, run by scripts/test.sh after each build) proves it complete against what the build read
# and what the tests run; the README and docs point here and repeat none of it.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libembree-dev libassimp-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev
  libspdlog-dev libfmt-dev liburdfdom-dev liburdfdom-headers-dev liborocos-kdl-dev
  liboctomap-dev libompl-dev libfcl-dev libccd-dev libboost-dev libboost-serialization-dev
  libboost-filesystem-dev libboost-system-dev libboost-program-options-dev libtbb-dev libpng-dev
  zlib1g-dev libssl-dev libgtest-dev libgmock-dev libbenchmark-dev
  # `nbv human`'s local page (apps/nbv/cmd_human.cpp): cpp-httplib, compiled (Debian's 0.11).
  libcpp-httplib-dev
  # clang and its runtimes build the fuzzers; llvm carries llvm-ar and llvm-ranlib, which CMake
  # takes for a clang build whenever they exist, so every machine builds the fuzzers alike.
  clang libclang-rt-dev llvm
  # The Python module (python/, NBV_BUILD_PYTHON, docs/PYTHON.md) for Debian's python3: pybind11 and
  # the headers, numpy, pytest for its tests and matplotlib for examples/python.
  pybind11-dev python3-pybind11 python3-dev python3-numpy python3-pytest python3-matplotlib
)
# The ROS 1 front end (ros/, NBV_BUILD_ROS=ON, docs/ROS.md): Debian 12's ROS Noetic-era packages.
# The *-msgs packages carry the .msg definitions genmsg needs next to the lib*-dev headers; xvfb
# runs rviz headless for the screenshot; the python3-*-msgs are the message classes the ros tests
# (rospy) publish and subscribe with.
PACKAGES+=(
  ros-core libroscpp-dev libactionlib-dev libtf2-ros-dev libtf2-eigen-dev libtf2-sensor-msgs-dev
  libtf2-geometry-msgs-dev libmessage-filters-dev librostest-dev python3-rostest catkin python3-catkin-pkg
  ros-message-generation ros-message-runtime ros-std-msgs ros-actionlib-msgs ros-geometry-msgs ros-sensor-msgs
  ros-visualization-msgs ros-trajectory-msgs libtrajectory-msgs-dev ros-rosgraph-msgs ros-tf2-msgs ros-std-srvs ros-nav-msgs
  libnav-msgs-dev librobot-state-publisher-dev ros-robot-state-publisher rviz librviz-dev xvfb python3-rospy
  python3-tf2-ros python3-actionlib
  python3-sensor-msgs python3-trajectory-msgs python3-visualization-msgs python3-std-srvs
)
# The ROS 2 front end (ros2/, NBV_BUILD_ROS2=ON, docs/ROS2.md): Cyclone DDS and its idlc, and ROS 2's
# interface tool chain (the rosidl CLI, its Python generators with empy and lark, the C runtime,
# the introspection type support and rcutils), which turn the vendored definitions into types.
PACKAGES+=(
  cyclonedds-dev cyclonedds-tools rosidl-tools python3-rosidl python3-empy python3-lark
  rosidl-generator-c-cpp librosidl-runtime-c-cpp-dev librosidl-typesupport-interface-dev
  librosidl-typesupport-introspection-c-cpp-dev librcutils-dev
  # tf2's BufferCore (the node's /tf buffer): ROS's transform cache, middleware-free.
  libtf2-dev libgeometry-msgs-dev libroscpp-core-dev
)
# Browser tests (the report) need chromium, node and npm. The image may already carry a Node.js
# package that bundles npm and conflicts with Debian's npm package, so Debian's npm is added only
# when npm is absent; nodejs (whichever build of it is installed) is always listed.
PACKAGES+=(chromium nodejs)
if ! command -v npm >/dev/null 2>&1; then PACKAGES+=(npm); fi
# `nbv compare --emit slurm` (docs/COMPARE.md): the slurm_grid test starts a one-node Slurm cluster
# (slurmctld, slurmd, sbatch from slurm-wlm) authenticated by munge.
PACKAGES+=(slurm-wlm munge)
# scripts/ros_screenshot.sh: xwd grabs the Xvfb screen with RViz, netpbm turns it into a PNG.
PACKAGES+=(x11-apps netpbm)

if [[ "${1:-}" == --list ]]; then
  printf '%s\n' "${PACKAGES[@]}"
  exit 0
fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "setup: done"
