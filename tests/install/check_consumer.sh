#!/usr/bin/env bash
# ctest install_consumer: builds tests/install/consumer against the installed nbv (PREFIX, from
# install_engine). Engine only with the simulator's packages made unfindable, so find_package(nbv)
# must not ask for them and the program must not link them; then with COMPONENTS simulation.
#   check_consumer.sh PREFIX WORK PACKAGE...   (the simulation set's own packages, from CMake)
set -euo pipefail
PREFIX=$1 WORK=$2
shift 2
HIDDEN=("$@")
[ ${#HIDDEN[@]} -gt 0 ] || { echo "FAIL: no simulation-only package given"; exit 1; }
# assimp reads URDF meshes in nbv::robot_meshes, never in the engine (issue 25).
[[ " ${HIDDEN[*]} " == *" assimp "* ]] || { echo "FAIL: assimp is not among the packages an engine-only user must not need"; exit 1; }
HERE=$(cd "$(dirname "$0")" && pwd)
rm -rf "$WORK" && mkdir -p "$WORK"
NO_SIM=()
LIBS=()
for p in "${HIDDEN[@]}"; do
  NO_SIM+=("-DCMAKE_DISABLE_FIND_PACKAGE_$p=ON")
  # The shared library a package's name stands for, as ldd shows it.
  case "$p" in
    OpenSSL) LIBS+=(libcrypto libssl) ;;
    ZLIB) LIBS+=('libz\.') ;;
    *) LIBS+=("lib$(echo "$p" | tr '[:upper:]' '[:lower:]')") ;;
  esac
done
echo "engine only, with these unfindable: ${HIDDEN[*]}"
GEN=(); command -v ninja >/dev/null && GEN=(-G Ninja)
if ! cmake -S "$HERE/consumer" -B "$WORK/engine" "${GEN[@]}" -DCMAKE_PREFIX_PATH="$PREFIX" "${NO_SIM[@]}" \
     >"$WORK/engine.log" 2>&1; then
  cat "$WORK/engine.log"; echo "FAIL: find_package(nbv) (engine only, with ${HIDDEN[*]} unfindable) failed"; exit 1
fi
cmake --build "$WORK/engine" >>"$WORK/engine.log" 2>&1 || { cat "$WORK/engine.log"; echo "FAIL: the engine consumer does not build"; exit 1; }
NBV_FR3="$PREFIX/share/nbv/robots/fr3.yaml" "$WORK/engine/engine_user" || { echo "FAIL: engine_user"; exit 1; }
# The engine's exported config names none of them either (a find_dependency or a link interface
# that only a component's targets may carry).
for p in "${HIDDEN[@]}"; do
  if grep -n -i -w "$p" "$PREFIX/lib/cmake/nbv/nbvTargets.cmake"; then
    echo "FAIL: the engine's exported targets reference $p (above)"; exit 1
  fi
done
# The program's own NEEDED entries (the engine's libraries are static, so every shared library they
# link is one of them), not ldd's whole closure: a library an engine dependency loads in turn is
# that dependency's (libz is assimp's; libccd, FCL's, is Debian's libompl.so's).
if readelf -d "$WORK/engine/engine_user" | grep NEEDED | grep -E "$(IFS='|'; echo "${LIBS[*]}")"; then
  echo "FAIL: an engine-only program links the simulator's libraries (above)"; exit 1
fi
cmake -S "$HERE/consumer" -B "$WORK/sim" "${GEN[@]}" -DCMAKE_PREFIX_PATH="$PREFIX" -DWITH_SIMULATION=ON >"$WORK/sim.log" 2>&1 \
  && cmake --build "$WORK/sim" >>"$WORK/sim.log" 2>&1 || { cat "$WORK/sim.log"; echo "FAIL: the simulation consumer"; exit 1; }
NBV_DATA_DIR="$PREFIX/share/nbv" NBV_FR3="$PREFIX/share/nbv/robots/fr3.yaml" "$WORK/sim/sim_user" \
  || { echo "FAIL: sim_user"; exit 1; }
echo "ok: engine-only and simulation consumers built against $PREFIX"
