#!/usr/bin/env bash
# ctest install_engine (fixture nbv_install): `cmake --install BUILD --component nbv` into a fresh
# PREFIX, what install_consumer and ros_catkin_workspace build against.
set -euo pipefail
BUILD=$1 PREFIX=$2
rm -rf "$PREFIX"
cmake --install "$BUILD" --prefix "$PREFIX" --component nbv >/dev/null
for f in lib/cmake/nbv/nbvConfig.cmake lib/cmake/nbv/nbvTargets.cmake lib/cmake/nbv/nbvSimulationTargets.cmake \
         lib/cmake/nbv/nbvRobotMeshesTargets.cmake lib/libnbv_robot_meshes.a \
         lib/libnbv_core.a include/nbv/exploration/explorer.hpp share/nbv/robots/ur10e.yaml \
         share/nbv/configs/default.yaml share/nbv/scenes/shelf_cabinet.yaml; do
  [ -e "$PREFIX/$f" ] || { echo "FAIL: the install lacks $f"; exit 1; }
done
echo "installed into $PREFIX"
