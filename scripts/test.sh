#!/usr/bin/env bash
# Quick start, command 2: install what is missing, build, and run the whole test suite:
#   1. Release build with the ROS 1 packages (NBV_BUILD_ROS=ON) and the ROS 2 front end
#      (NBV_BUILD_ROS2=ON), every ctest test (unit, integration, browser), then the ROS tests
#      (labels ros and ros2: ctest's -L is a regular expression) one at a time;
#   2. a second build under AddressSanitizer + UndefinedBehaviorSanitizer running the unit tests;
#   3. the libFuzzer targets (clang) for 30 s each under ASan + UBSan; a crash fails the suite.
# After each build the set-up guard (scripts/check_setup.py) proves that every file the build read
# and every program and Python module its tests need comes from setup.sh's package list.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
JOBS=${NBV_JOBS:-$(nproc)}

echo "== release build (with ROS)"
# The ROS 2 front end whenever Cyclone DDS is installed (setup.sh installs it).
ROS2=OFF
if [ -f /usr/lib/x86_64-linux-gnu/cmake/CycloneDDS/CycloneDDSConfig.cmake ]; then ROS2=ON; fi
NBV_BUILD_ROS=ON NBV_BUILD_ROS2=$ROS2 bash scripts/build.sh
echo "== set-up guard (release build)"
/usr/bin/python3 scripts/check_setup.py build
echo "== release tests"
(cd build && ctest --output-on-failure -j "$JOBS" --timeout 600 -LE ros)
# Serial, after the rest: each ROS test runs its own rosmaster and launches, and checks that
# trajectories execute on time, which a machine busy with other tests could skew.
echo "== ROS tests"
(cd build && ctest --output-on-failure -L ros --timeout 600)

echo "== sanitizer build (ASan + UBSan)"
NBV_BUILD_DIR=build-asan bash scripts/build.sh -DCMAKE_BUILD_TYPE=RelWithDebInfo -DNBV_SANITIZE=ON \
  -DNBV_BUILD_BENCHMARKS=OFF -DNBV_BUILD_APPS=OFF
/usr/bin/python3 scripts/check_setup.py build-asan
echo "== sanitizer tests (unit)"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
(cd build-asan && ctest --output-on-failure -j "$JOBS" -L unit --timeout 900)

echo "== fuzz (libFuzzer, ASan + UBSan, 30 s per target)"
CC=clang CXX=clang++ NBV_BUILD_DIR=build-fuzz bash scripts/build.sh -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DNBV_SANITIZE=ON -DNBV_BUILD_FUZZ=ON -DNBV_BUILD_TESTS=OFF -DNBV_BUILD_BENCHMARKS=OFF -DNBV_BUILD_APPS=OFF
/usr/bin/python3 scripts/check_setup.py build-fuzz
NBV_FUZZ_NICE=0 bash scripts/fuzz.sh 30 build-fuzz
